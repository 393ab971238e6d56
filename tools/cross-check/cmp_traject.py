"""`sans simulate`'s mission against the LISP simulation's (`run-simulation.lisp`), record by
record as single-floats, 16 fields each. Usage: cmp_traject.py OURS LISP."""
import sys
from array import array

def compare(ours, lisp):
    A = [l.split() for l in open(ours) if l.strip()]
    B = [l.split() for l in open(lisp) if l.strip()]
    f32 = lambda r: array('f', map(float, r))
    same = sum(len(a) == len(b) == 16 and f32(a) == f32(b) for a, b in zip(A, B))
    return [("ok" if same == len(A) == len(B) else "FAIL") + f" {len(A)} vs {len(B)} records, {same} identical"]

if __name__ == '__main__':
    print('\n'.join(compare(*sys.argv[1:3])))
