"""The LISP filter's printed states (`run-filter.lisp`) against `sans run`'s state CSV, as
single-floats. Usage: cmp_lisp.py LISP_OUT OURS_CSV (compare.py runs many in one process)."""
import sys
from states_csv import columns
from array import array

COLS = ['time','bias_p','bias_q','bias_r','roll','pitch','heading','v_north','v_east','north','east','current_north','current_east']

def compare(lisp, ours):
    O = [l.split() for l in open(lisp) if l.strip()]
    P = columns(ours, COLS)
    out = []
    # Rows after a complex value (L8: the original stops there) are not compared; any other
    # missing or extra row is a mismatch.
    n = next((k for k, o in enumerate(O) if any(x.startswith('#C') for x in o)), len(O))
    if n < len(O): out.append(f"complex at {n}")
    bad = abs(n - len(P))
    for k, (o, p) in enumerate(zip(O[:n], P)):
        # array('f') rounds each double to the nearest single-float, as struct's 'f' does.
        if array('f', map(float, o[:len(COLS)])) != array('f', map(float, p)):
            bad += 1
            if bad < 3: out.append(f"row {k} {o[:3]} {p[:3]}")
    out.append(f"rows {len(O)} {len(P)} bad {bad}")
    return out

if __name__ == '__main__':
    print('\n'.join(compare(*sys.argv[1:3])))
