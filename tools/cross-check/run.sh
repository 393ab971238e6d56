#!/usr/bin/env bash
# Cross-check of the literal ports against the thesis's own code, compiled (g++) and run
# (SBCL), on missions and gains for which no executed originals are stored. Part of the gate:
# `cargo test` runs it (tests/it/cross_check.rs) when `g++`, `sbcl` and `python3` are installed
# (.ci/run installs them). By hand, from the repository root after `cargo build --release`:
#   bash tools/cross-check/run.sh        (SANS=path/to/sans to use another binary)
# The 34 comparisons run JOBS at a time (default: the number of cores), each in its own folder;
# the verdicts are printed in the order below whatever order they finish in, compared in one
# Python process (compare.py) after the runs.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
SANS="${SANS:-$(pwd)/target/release/sans}"
JOBS="${JOBS:-$(nproc 2>/dev/null || echo 2)}"
# The interpreter itself, not a version manager's shim (pyenv's costs 0.1 s a call).
PY="$(python3 -c 'import sys; print(sys.executable)')"
# KEEP=1 keeps the work folder (named on stderr) for a look at the outputs.
W=$(mktemp -d); if [ -n "${KEEP:-}" ]; then echo "cross-check: work folder $W" >&2; else trap 'rm -rf "$W"' EXIT; fi
cd "$W"
cp "$HERE"/*.lisp "$HERE"/*.traj "$HERE"/*.csv .
# Missions: the thesis fixtures with noise, a sim-ref mission, a steep turn (inclination error).
"$SANS" simulate --generator sim-ref --noise-model "$HERE/../../examples/noise-model.toml" --current-east 3 --out ref.dat 2>/dev/null
"$SANS" simulate --trajectory steep.csv --noise thesis --seed 9 --out steep.dat 2>/dev/null
missions="$HERE/../../fixtures/thesis/drift-noisy/mission.dat $HERE/../../fixtures/thesis/calm-noisy/mission.dat $W/ref.dat $W/steep.dat"
name() { case "$1" in "$W"/*) basename "$1" ;; *) echo "$(basename "$(dirname "$1")")/$(basename "$1")" ;; esac; }
# C++: toetypes.h recompiled with other gains, the four programs at once (build-cpp.sh: kept
# in SANS_CPP_CACHE when that is set).
cpp_gains=("1.0 1.0 0.5 0.7" "0.6 0.3 0.2 0.9")
for v in new old; do for g in "${cpp_gains[@]}"; do
  set -- $g; flags="-DK1=$1 -DK2=$2 -DK3=$3 -DK4=$4"; [ $v = old ] && flags="$flags -DOLD"
  # shellcheck disable=SC2086 # the flags are words
  { ln -s "$(bash "$HERE/build-cpp.sh" "$W" $flags)" "cpp_${v}_$1_$2"; } &
done; done
wait
# One comparison's runs (each original under a 120-s limit: a wrong argument must not hang the
# gate): `job N KIND ARGS...` leaves in cmp.N what compare.py compares (kind, label, two files).
job() {
  local n=$1 kind=$2; shift 2
  mkdir "job.$n" && cd "job.$n"
  case $kind in
    cpp) # variant, k1..k4, mission
      timeout 120 "../cpp_$1_$2_$3" "$6" < /dev/null > /dev/null 2>&1 || true
      "$SANS" run --impl "cpp-$1" --mission "$6" --gains "k1=$2,k2=$3,k3=$4,k4=$5" --out ours.csv > /dev/null 2>&1 || true
      request cpp "cpp-$1 k=$2 $3 $4 $5 $(name "$6")" dump.txt ours.csv ;;
    lisp) # variant, angle, kb, k4, k3, mission (the LISP itself runs in the batch below)
      "$SANS" run --impl "lisp-$1" --mission "$6" --gains "k1=$2,kb=$3,k4=$4,k3=$5" --out ours.csv > /dev/null 2>&1 || true
      request lisp "lisp-$1 angle,kb,k4,k3=$2 $3 $4 $5 $(name "$6")" "$W/lisp.$n.txt" ours.csv ;;
    sim) # trajectory (LISP), trajectory (CSV), current north, current east
      cp ../*.lisp ../*.traj ../*.csv .
      timeout 120 sbcl --script run-simulation.lisp "$1" "$3" "$4" l.txt 2> /dev/null || true
      "$SANS" simulate --trajectory "$2" --current-north "$3" --current-east "$4" --out o.dat 2> /dev/null || true
      request sim "sim-lisp $1 current $3 $4" o.dat l.txt ;;
  esac > "../cmp.$n"
}
request() { printf '%s\t%s\t%s\t%s\n' "$1" "$2" "$(abs "$3")" "$(abs "$4")"; }
abs() { case "$1" in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
export -f job name request abs; export HERE SANS W
# The job list, one per line, in the order the verdicts are printed.
{
  for v in new old; do for g in "${cpp_gains[@]}"; do for m in $missions; do echo "cpp $v $g $m"; done; done; done
  for v in new old; do for g in ".6 0 .7 .5" ".3 .2 .9 .2"; do for m in $missions; do echo "lisp $v $g $m"; done; done; done
  echo "sim steep.traj steep.csv -0.3 2.5"
  echo "sim odd.traj odd.csv 1.7 -0.9"
} | awk '{print NR, $0}' > jobs.txt
# The LISP filter runs in one SBCL (run-filters.lisp: loaded once, not once a run), beside the
# other jobs, under one limit; each writes lisp.N.txt for job N.
awk -v OFS='\t' -v w="$W" '$2 == "lisp" { print $8, w "/lisp." $1 ".txt", $4, $5, $6, $7, $3 }' jobs.txt > lisp-jobs.tsv
timeout 300 sbcl --script run-filters.lisp lisp-jobs.tsv > /dev/null 2> lisp-errors.txt &
lisp=$!
xargs -P "$JOBS" -L 1 bash -c 'cd "$0" && job "$@"' "$W" < jobs.txt || true
wait "$lisp" || true
# The comparers in one Python process (its start-up is most of a comparison's cost).
"$PY" "$HERE/compare.py" "$W" "$(wc -l < jobs.txt)" > verdicts.txt || true
cat verdicts.txt
fail=0
[ "$(wc -l < verdicts.txt)" = "$(wc -l < jobs.txt)" ] || fail=1
while read -r line; do
  case "$line" in *"bad 0"*|*" ok "*) ;; *) fail=1 ;; esac
done < verdicts.txt
# What SBCL said besides its compiler notes, when something failed (a LISP error names its job).
[ $fail = 0 ] || grep -v '^;' lisp-errors.txt | grep . >&2 || true
exit $fail
