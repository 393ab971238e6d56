#!/usr/bin/env bash
# An outside implementation (docs/guide/outside.md): the thesis's own C++
# (tools/cross-check/postfish-all.cpp, Appendix C as a current g++ compiles it), built with the
# gains as recompiling toetypes.h would (`-DK1=…`), run on the suite's mission, its per-step dump
# turned into the common state CSV. Declared in implementations.toml beside it.
#   cpp-original.sh VARIANT MISSION GAINS OUT     (VARIANT: new | original)
set -euo pipefail
variant=$1 mission=$2 gains=$3 out=$4
here="$(cd "$(dirname "$0")" && pwd)"
flags=""
IFS=',' read -ra items <<< "$gains"
for item in "${items[@]}"; do
  name=${item%%=*} value=${item#*=}
  case $name in
    k1|k2|k3|k4) flags="$flags -D${name^^}=$value" ;;
    *) echo "cpp-original: the C++ has no gain \`$name\`" >&2; exit 2 ;;
  esac
done
[ "$variant" = original ] && flags="$flags -DOLD"
# Built in this run's folder, or kept in SANS_CPP_CACHE when that is set (build-cpp.sh).
# shellcheck disable=SC2086 # the flags are words
postfish=$(bash "$here/../cross-check/build-cpp.sh" . $flags)
"$postfish" "$mission" > console.txt
# dump.txt: time, posture (x y z phi theta psi), velocities (6), current (3), step; all %.17g.
awk 'BEGIN { print "time,north,east,depth,roll,pitch,heading,v_north,v_east,v_down,current_north,current_east,bias_p,bias_q,bias_r,step" }
     { printf "%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,,,,%s\n", $1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $14, $15, $17 }' dump.txt > "$out"
