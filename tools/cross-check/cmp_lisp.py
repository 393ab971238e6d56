import csv, sys, struct
f32 = lambda x: struct.unpack('f', struct.pack('f', float(x)))[0]
O = [l.split() for l in open(sys.argv[1]) if l.strip()]
P = list(csv.DictReader(open(sys.argv[2]))) if len(sys.argv) > 2 else []
cols = ['time','bias_p','bias_q','bias_r','roll','pitch','heading','v_north','v_east','north','east','current_north','current_east']
# Rows after a complex value (L8: the original stops there) are not compared; any other
# missing or extra row is a mismatch.
n = next((k for k, o in enumerate(O) if any(x.startswith('#C') for x in o)), len(O))
if n < len(O): print("complex at", n)
bad = abs(n - len(P))
for k,(o,p) in enumerate(zip(O[:n],P)):
    if any(f32(o[i]) != f32(p[c]) for i,c in enumerate(cols)):
        bad += 1
        if bad < 3: print("row", k, o[:3], [p[c] for c in cols[:3]])
print("rows", len(O), len(P), "bad", bad)
