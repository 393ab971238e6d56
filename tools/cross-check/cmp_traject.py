import struct, sys
f32 = lambda x: struct.unpack('f', struct.pack('f', float(x)))[0]
A = [l.split() for l in open(sys.argv[1]) if l.strip()]
B = [l.split() for l in open(sys.argv[2]) if l.strip()]
same = sum(all(f32(x) == f32(y) for x, y in zip(a, b)) and len(a) == len(b) == 16 for a, b in zip(A, B))
print(("ok" if same == len(A) == len(B) else "FAIL") + f" {len(A)} vs {len(B)} records, {same} identical")
