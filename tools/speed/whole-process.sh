#!/usr/bin/env bash
# Whole-process speed of `sans run` against the executed originals (docs/performance.md):
#   cpp-new on a 300 000-record mission vs the thesis's C++ compiled with g++ -O2 (its own
#   output, postScrp; the dump the cross-check adds is compiled out), sans writing the state
#   CSV; lisp-new on a 30 000-record mission vs SBCL running the thesis's LISP, both writing the
#   states. The missions are the LISP simulation's (`sim-lisp`, thesis noise), the form the
#   originals read. Each is run RUNS times (default 5), alternating with the original and with
#   the floor (below), the median wall time of each reported; the outputs are checked identical
#   first (tools/cross-check's comparers, with the dump build).
# From the repository root after `cargo build --release`:
#   bash tools/speed/whole-process.sh          (SANS=path/to/sans to use another binary)
set -euo pipefail
[ -n "${EPOCHREALTIME:-}" ] || { echo "whole-process.sh: needs bash 5 (EPOCHREALTIME)" >&2; exit 2; }
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
SANS="${SANS:-$ROOT/target/release/sans}"
RUNS="${RUNS:-5}"
CC="$ROOT/tools/cross-check"
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
cd "$W"
# A trajectory of `cycles` 300-s dives: down to 10 ft, a turn, straight, surfaced for fixes.
trajectory() {
  echo "time,speed,heading_rate,depth,roll_rate"
  awk -v n="$1" 'BEGIN { for (k = 0; k < n; k++) { t = 300 * k;
    printf "%d,5,0,10,0\n%d,5,0.02,10,0\n%d,5,0,10,0\n%d,5,0,0,0\n", t, t + 100, t + 150, t + 250 }
    printf "%d,,,,\n", 300 * n }'
}
trajectory 100 > long.csv    # 30 000 s: 300 000 records
trajectory 10 > short.csv    #  3 000 s:  30 000 records
"$SANS" simulate --generator sim-lisp --trajectory long.csv --noise thesis --seed 1 --out long.dat 2>/dev/null
"$SANS" simulate --generator sim-lisp --trajectory short.csv --noise thesis --seed 1 --out short.dat 2>/dev/null
g++ -O2 -ffp-contract=off -o postfish "$CC/postfish-all.cpp"
sed -e 's/dumpf = fopen("dump.txt", "w");//' -e 's/dump(ins1, newSample.time, [^;]*);//' \
    -e "s/dump(nav1.ins1, 0, 'S');//" -e 's/fclose(dumpf);//' "$CC/postfish-all.cpp" > original.cpp
g++ -O2 -ffp-contract=off -o original original.cpp
cp "$CC"/*.lisp .
median() { sort -n | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'; }
# The clock is bash's own EPOCHREALTIME (bash 5, checked above): timing with `$(date +%s.%N)`, as this script
# did up to the sixth stop, counted the start of one more process (about 2 ms here) into every time.
export LC_ALL=C
seconds() { local s e; s=$EPOCHREALTIME; "$@" > /dev/null 2>&1; e=$EPOCHREALTIME; echo "$e - $s" | bc -l; }
# The original, `sans run` and the floor alternate, run by run, so that a drift in this
# machine's speed (seen: ±20 % within minutes) falls on all three; each one's median is reported.
# The floor is one process writing the states' bytes (zeros) over its previous output, as
# `sans run` replaces its own: no reading, parsing, filtering or formatting. No program that
# writes those states can be faster, so the original's time over it bounds every ratio.
# This machine is a virtual one: when its host is busy, time is stolen from it (the `steal`
# column of /proc/stat), which is what made one hour up to three times slower than the next
# (2026-12-21: 175 ticks stolen against 68 run). Each pair of medians says how much of the
# two cores' time was stolen while it was measured, so a slow hour shows as one.
cpu_ticks() {  # all cores' ticks so far (user … steal; guest time is inside user) and the stolen ones
  [ -r /proc/stat ] || { echo "0 0"; return; }
  awk '/^cpu / { t = 0; for (i = 2; i <= 9; i++) t += $i; print t, $9; exit }' /proc/stat
}
paired() {  # paired "original command" "sans command" "floor command": prints the three medians and the stolen %
  local a b f t0 s0 t1 s1; a=$(mktemp); b=$(mktemp); f=$(mktemp)
  read -r t0 s0 < <(cpu_ticks)
  for _ in $(seq "$RUNS"); do seconds $1 >> "$a"; seconds $2 >> "$b"; seconds $3 >> "$f"; done
  read -r t1 s1 < <(cpu_ticks)
  local stolen; stolen=$(awk -v t="$((t1 - t0))" -v s="$((s1 - s0))" 'BEGIN { if (t > 0) printf "%.0f", 100 * s / t; else print "n/a" }')
  echo "$(median < "$a") $(median < "$b") $(median < "$f") $stolen"; rm -f "$a" "$b" "$f"
}
# Identical outputs first.
./postfish long.dat > /dev/null
"$SANS" run --quiet --impl cpp-new --mission long.dat --out ours.csv --script ours.scrp > /dev/null 2>&1
# The verification build skips the pass past the end of file that the executed original made
# (C9): the port's postScrp has that line more, numbered one on.
same_script=$(head -n -1 ours.scrp | cmp -s - postScrp && [ "$(tail -n 1 ours.scrp | cut -d' ' -f2-)" = "$(tail -n 1 postScrp | cut -d' ' -f2-)" ] && echo "identical (but for C9's extra last line)" || echo DIFFERENT)
echo "cpp-new   identical: $(python3 "$CC/cmp_cpp.py" dump.txt ours.csv | tail -1); postScrp $same_script"
floor_cpp="dd if=/dev/zero of=floor.csv bs=64K iflag=count_bytes status=none count=$(stat -c %s ours.csv)"
sbcl --script run-filter.lisp short.dat out.txt .6 0 .7 .5 new > /dev/null 2>&1
"$SANS" run --quiet --impl lisp-new --mission short.dat --out ours.csv > /dev/null 2>&1
echo "lisp-new  identical: $(python3 "$CC/cmp_lisp.py" out.txt ours.csv | tr '\n' ' ')"
floor_lisp="dd if=/dev/zero of=floor.csv bs=64K iflag=count_bytes status=none count=$(stat -c %s ours.csv)"
# From 5 % stolen on, a pair is flagged: the two-threaded `sans run` loses more to a busy host
# than the single-threaded originals (2026-12-21, 10 - 13 % stolen: the C++ original 2.11 -
# 2.21 s against 1.34 - 1.99 s that morning, `sans run` 0.41 - 0.45 s against 0.19 - 0.21 s),
# so such ratios say more about the host than about the code.
report() {  # report NAME RECORDS ORIGINAL-NAME original sans floor stolen
  local note=""; [ "$7" != n/a ] && [ "$7" -ge 5 ] && note=" (contended: measure again in a quiet hour)"
  printf '%-9s %s records: original (%s) %.3f s, sans run %.3f s: %.1fx; floor %.3f s: at most %.1fx; stolen %s %%%s\n' \
    "$1" "$2" "$3" "$4" "$5" "$(echo "$4 / $5" | bc -l)" "$6" "$(echo "$4 / $6" | bc -l)" "$7" "$note"
}
read -r c r f st < <(paired "./original long.dat" "$SANS run --quiet --impl cpp-new --mission long.dat --out ours.csv" "$floor_cpp")
report cpp-new "300 000" "g++ -O2" "$c" "$r" "$f" "$st"
read -r l r f st < <(paired "sbcl --script run-filter.lisp short.dat out.txt .6 0 .7 .5 new" "$SANS run --quiet --impl lisp-new --mission short.dat --out ours.csv" "$floor_lisp")
report lisp-new " 30 000" SBCL "$l" "$r" "$f" "$st"
