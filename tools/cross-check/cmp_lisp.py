import csv, sys, struct
f32 = lambda x: struct.unpack('f', struct.pack('f', float(x)))[0]
O = [l.split() for l in open(sys.argv[1]) if l.strip()]
P = list(csv.DictReader(open(sys.argv[2]))) if len(sys.argv) > 2 else []
cols = ['time','bias_p','bias_q','bias_r','roll','pitch','heading','v_north','v_east','north','east','current_north','current_east']
bad = 0
for k,(o,p) in enumerate(zip(O,P)):
    if any(x.startswith('#C') for x in o): print("complex at", k); break
    if any(f32(o[i]) != f32(p[c]) for i,c in enumerate(cols)):
        bad += 1
        if bad < 3: print("row", k, o[:3], [p[c] for c in cols[:3]])
print("rows", len(O), len(P), "bad", bad)
