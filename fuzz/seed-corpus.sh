#!/usr/bin/env bash
# Seeds each target's corpus from the repository's own valid inputs (run from fuzz/).
set -euo pipefail
cd "$(dirname "$0")"
R=..
mkdir -p corpus/{mission,states,trajectory,gains,noise_model,mapping,import,stream}
head -c 4000 $R/fixtures/thesis/calm-noisy/mission.dat > corpus/mission/calm-noisy-head.dat
head -c 4000 $R/fixtures/originals/thesis-calm-clean/traject.dat > corpus/mission/traject-head.dat
cp corpus/mission/*.dat corpus/stream/
(cd $R && cargo run --release -q -- run --impl cpp-new --mission fixtures/originals/thesis-calm-clean/traject.dat --out fuzz/corpus/states/cpp-new-full.csv >/dev/null 2>&1) && head -n 60 corpus/states/cpp-new-full.csv > corpus/states/cpp-new.csv && rm corpus/states/cpp-new-full.csv
printf 'time,speed,heading_rate,depth,roll_rate\n0,2,0,0,0\n5,2,0.05,3,0\n12,2,0,0,0.1\n20,,,,\n' > corpus/trajectory/short.csv
printf 'k1=0.6,k2=0.6,k3=0.5,k4=0.7,kb=0' > corpus/gains/default
printf 'k1=1,k2=1,k3=0.5,k4=0.7' > corpus/gains/cpp
cp $R/examples/noise-model.toml corpus/noise_model/
cp $R/fixtures/recorded/comma2k19-example1.mapping.toml corpus/mapping/
{ echo "t,ax,ay,az,p,q,r"; for k in $(seq 0 200); do echo "$(echo "$k*0.01" | bc -l),0.1,0.0,-9.8,0.0,0.0,0.01"; done; } > corpus/import/imu.csv
mkdir -p corpus/{sweep_part,declarations,sweep_flags}
(cd $R && cargo run --release -q -- sweep --impls lisp-new,cpp-new --grid 'k1=0,0.4;k2=k1' --out - 2>/dev/null) > corpus/sweep_part/small.csv
cp $R/tools/outside/implementations.toml corpus/declarations/
printf 'k1=0,0.1,0.2;k2=k1;k4=0.7' > corpus/sweep_flags/grid
printf '0..199' > corpus/sweep_flags/seeds
printf '1/4' > corpus/sweep_flags/shard
mkdir -p corpus/{truth,manifest}
{ echo "time,north,east"; for k in $(seq 0 19); do echo "$(echo "$k*0.1" | bc -l),$k,0"; done; } > corpus/truth/short.csv
for f in $R/fixtures/*/*/fixture.toml; do cp "$f" "corpus/manifest/$(basename "$(dirname "$f")").toml"; done
mkdir -p corpus/outside_result
head -n 21 corpus/states/cpp-new.csv > corpus/outside_result/cpp-new-head.csv
