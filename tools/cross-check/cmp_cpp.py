"""The compiled C++'s per-step dump (`dump.txt`) against `sans run`'s state CSV, bit for bit
(every value printed with %.17g). Usage: cmp_cpp.py DUMP OURS_CSV."""
import sys
from states_csv import columns

COLS = ['north','east','depth','roll','pitch','heading','v_north','v_east','v_down','current_north','current_east']

def same(a, b):
    return all((x == y) or (x != x and y != y) for x, y in zip(a, b))

def compare(dump, ours):
    D = [l.split() for l in open(dump)]
    R = columns(ours, COLS + ['step'])
    out = []
    # A missing or extra row is a mismatch too (zip alone would hide it).
    bad = abs(len(D) - len(R))
    if len(D) != len(R): out.append(f"count {len(D)} {len(R)}")
    for k, (d, r) in enumerate(zip(D, R)):
        vals = [float(x) for x in d[1:10] + d[13:15]]
        ours = [float(x) for x in r[:-1]]
        ok = len(vals) == len(ours) and same(vals[:9], ours[:9]) and vals[9:] == ours[9:] and d[16] == r[-1]
        if not ok:
            bad += 1
            if bad < 3: out.append(f"row {k} {d[:4]} {d[16:17]} {r[:3]} {r[-1]}")
    out.append(f"rows {len(R)} bad {bad}")
    return out

if __name__ == '__main__':
    print('\n'.join(compare(*sys.argv[1:3])))
