#!/usr/bin/env python3
"""Every must-agree pair on noisy draws and a real recording, at five gain sets (TOLERANCES.md,
"Measured"): prints the comparisons made, the disagreements (none expected), the largest
observed/tolerance per mission kind and pair (and its step check's), and each pair's largest
tolerances (and its step check's).

    cargo build --release
    python3 tools/tolerance/noisy-draws.py SEEDS [RECORDED_MISSION]

SEEDS noisy missions from each generator (`sans simulate --noise thesis --seed N`);
RECORDED_MISSION a recording's mission (e.g. from `sans fixture add` of comma2k19-example1).
Scratch files go to /tmp/noisy.
"""
import os
import json, subprocess, sys
S=os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../target/release/sans")
os.makedirs("/tmp/noisy", exist_ok=True)
pairs=[("lisp-new","ref-new:lisp"),("lisp-old","ref-old:lisp"),("cpp-new","ref-new:cpp"),("cpp-old","ref-old:cpp")]
gains=["", "k1=0,k2=0", "k1=0.1,k2=0.1", "k1=0.8,k2=0.8", "k1=0,k2=0,k3=0.2,k4=0.3"]
missions=[]
for gen in ["sim-lisp","sim-ref"]:
    for seed in range(int(sys.argv[1])):
        m=f"/tmp/noisy/{gen}-{seed}.dat"
        subprocess.run([S,"simulate","--generator",gen,"--noise","thesis","--seed",str(seed),"--out",m],check=True,capture_output=True)
        missions.append(m)
if len(sys.argv) > 2:
    missions.append(sys.argv[2])
worst={}; fails=0; n=0; tol={}; step_worst={}; step_tol={}
for m in missions:
    for g in gains:
        for a,b in pairs:
            if g and "kb" in g and a.startswith("cpp"): continue
            r=subprocess.run([S,"compare","--mission",m,"--impls",f"{a},{b}","--gains",g,"--format","json"],capture_output=True,text=True)
            d=json.loads(r.stdout); p=d["pairs"][0]; n+=1
            if not p["agrees"]: fails+=1; print("DISAGREE",m,g,a,b,p["verdict"],p.get("detail"))
            key=("recording" if len(sys.argv) > 2 and m == sys.argv[2] else m.split("/")[-1].split("-")[0]+"-"+m.split("/")[-1].split("-")[1], a)
            worst[key]=max(worst.get(key,0),p["worst_ratio"])
            lt=p["largest_tolerance"]
            t=tol.setdefault(a,[0,0,0,0])
            for i,k in enumerate(["position_ft","velocity_ft_s","current_ft_s","attitude_rad"]): t[i]=max(t[i],lt[k])
            sc=p.get("step_check")
            if sc:
                step_worst[key]=max(step_worst.get(key,0),sc["worst_ratio"])
                st=step_tol.setdefault(a,[0,0,0,0])
                for i,k in enumerate(["position_ft","velocity_ft_s","current_ft_s","attitude_rad"]): st[i]=max(st[i],sc["largest_tolerance"][k])
print("comparisons",n,"disagreements",fails)
for k in sorted(worst): print(k, round(worst[k],4))
for a in tol: print(a, ["%.3g"%x for x in tol[a]])
print("step check: worst ratio")
for k in sorted(step_worst): print(k, round(step_worst[k],4))
print("step check: largest tolerances")
for a in step_tol: print(a, ["%.3g"%x for x in step_tol[a]])
