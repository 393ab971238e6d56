#!/usr/bin/env bash
# Cross-check of the literal ports against the thesis's own code, compiled (g++) and run
# (SBCL), on missions and gains for which no executed originals are stored. Part of the gate:
# `cargo test` runs it (tests/it/cross_check.rs) when `g++`, `sbcl` and `python3` are installed
# (.ci/run installs them). By hand, from the repository root after `cargo build --release`:
#   bash tools/cross-check/run.sh        (SANS=path/to/sans to use another binary)
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
SANS="${SANS:-$(pwd)/target/release/sans}"
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
cd "$W"
cp "$HERE"/*.lisp "$HERE"/*.traj "$HERE"/*.csv .
fail=0
say() { printf '%-60s %s\n' "$1" "$2"; case "$2" in *"bad 0"*|ok*) ;; *) fail=1 ;; esac; }
# Missions: the thesis fixtures with noise, a sim-ref mission, a steep turn (inclination error).
"$SANS" simulate --generator sim-ref --noise-model "$HERE/../../examples/noise-model.toml" --current-east 3 --out ref.dat 2>/dev/null
"$SANS" simulate --trajectory steep.csv --noise thesis --seed 9 --out steep.dat 2>/dev/null
missions="$HERE/../../fixtures/thesis/drift-noisy/mission.dat $HERE/../../fixtures/thesis/calm-noisy/mission.dat ref.dat steep.dat"
# C++: toetypes.h recompiled with other gains.
for v in new old; do for g in "1.0 1.0 0.5 0.7" "0.6 0.3 0.2 0.9"; do
  set -- $g; flags="-DK1=$1 -DK2=$2 -DK3=$3 -DK4=$4"; [ $v = old ] && flags="$flags -DOLD"
  g++ -O0 -ffp-contract=off $flags -o "cpp_${v}_$1_$2" "$HERE/postfish-all.cpp"
  for m in $missions; do
    rm -f dump.txt ours.csv  # never compare a stale output of an earlier run
    "./cpp_${v}_$1_$2" "$m" > /dev/null 2>&1
    "$SANS" run --impl cpp-$v --mission "$m" --gains k1=$1,k2=$2,k3=$3,k4=$4 --out ours.csv > /dev/null 2>&1
    say "cpp-$v k=$g $(basename "$(dirname "$m")")/$(basename "$m")" "$(python3 "$HERE/cmp_cpp.py" dump.txt ours.csv | tail -1)"
  done
done; done
# LISP filter with other gains.
for v in new old; do for g in ".6 0 .7 .5" ".3 .2 .9 .2"; do
  set -- $g
  for m in $missions; do
    rm -f out.txt ours.csv
    sbcl --script run-filter.lisp "$m" out.txt $1 $2 $3 $4 $v > /dev/null 2>&1
    "$SANS" run --impl lisp-$v --mission "$m" --gains k1=$1,kb=$2,k4=$3,k3=$4 --out ours.csv > /dev/null 2>&1
    say "lisp-$v angle,kb,k4,k3=$g $(basename "$(dirname "$m")")/$(basename "$m")" "$(python3 "$HERE/cmp_lisp.py" out.txt ours.csv | tr '\n' ' ')"
  done
done; done
# LISP simulation with other trajectories and currents.
for c in "steep.traj steep.csv -0.3 2.5" "odd.traj odd.csv 1.7 -0.9"; do
  set -- $c
  rm -f l.txt o.dat
  sbcl --script run-simulation.lisp $1 $3 $4 l.txt 2>/dev/null
  "$SANS" simulate --trajectory $2 --current-north $3 --current-east $4 --out o.dat 2>/dev/null
  say "sim-lisp $1 current $3 $4" "$(python3 "$HERE/cmp_traject.py" o.dat l.txt)"
done
exit $fail
