import csv, sys
dump = [l.split() for l in open(sys.argv[1])]
rows = list(csv.DictReader(open(sys.argv[2])))
cols = ['north','east','depth','roll','pitch','heading','v_north','v_east','v_down']
# A missing or extra row is a mismatch too (zip alone would hide it).
bad = abs(len(dump) - len(rows))
if len(dump) != len(rows): print("count", len(dump), len(rows))
for k,(d,r) in enumerate(zip(dump, rows)):
    vals = [float(x) for x in d[1:13]]
    ours = [float(r[c]) for c in cols]
    cur = [float(d[13]), float(d[14])]
    oc = [float(r['current_north']), float(r['current_east'])]
    kind = d[16]
    ok = all((a == b) or (a != a and b != b) for a, b in zip(vals[:9], ours)) and cur == oc and kind == r['step']
    if not ok:
        bad += 1
        if bad < 3: print("row", k, d[:4], kind, [r[c] for c in cols[:3]], r['step'])
print("rows", len(rows), "bad", bad)
