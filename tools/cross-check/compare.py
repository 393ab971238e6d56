"""Every comparison of one cross-check run in one process (run.sh): reads the requests the
jobs left in FOLDER (`cmp.N`: kind, label, the two files, tab-separated) for N = 1..COUNT and
prints one verdict line per job, in job order: the label and the comparer's verdict.
Usage: compare.py FOLDER COUNT"""
import os, sys
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cmp_cpp, cmp_lisp, cmp_traject

# The LISP comparer's lines are all kept (a complex value is named before the count); the
# others' verdict is their last line.
COMPARERS = {'cpp': (cmp_cpp.compare, False), 'lisp': (cmp_lisp.compare, True), 'sim': (cmp_traject.compare, False)}

def verdict(request):
    kind, label, a, b = open(request).read().rstrip('\n').split('\t')
    compare, every_line = COMPARERS[kind]
    try:
        lines = compare(a, b)
    except Exception as e:  # a missing or malformed output is a mismatch, named
        lines = [f"{type(e).__name__}: {e}"]
    return f"{label:<60} {' '.join(lines) + ' ' if every_line else lines[-1]}"

folder, count = sys.argv[1], int(sys.argv[2])
for n in range(1, count + 1):
    request = os.path.join(folder, f"cmp.{n}")
    print(verdict(request) if os.path.exists(request) else f"job {n}: no verdict")
