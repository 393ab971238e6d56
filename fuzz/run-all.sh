#!/usr/bin/env bash
# Runs every fuzz target for SECONDS (default 600) each, two at a time, and prints each
# target's last libFuzzer status line (executions, coverage). Run from fuzz/.
set -uo pipefail
cd "$(dirname "$0")"
S="${1:-600}"
mkdir -p logs
run() { cargo +nightly fuzz run "$1" -O -- -max_total_time="$S" -rss_limit_mb=4096 -timeout=20 > "logs/$1.log" 2>&1; echo "$1 exit $?"; }
pairs=("mission states" "trajectory gains" "noise_model mapping" "import stream" "sweep_part declarations" "sweep_flags truth" "manifest outside_result")
for p in "${pairs[@]}"; do
  for t in $p; do run "$t" & done
  wait
done
for t in mission states trajectory gains noise_model mapping import stream sweep_part declarations sweep_flags truth manifest outside_result; do
  echo "$t: $(grep -E '^#[0-9]+' "logs/$t.log" | tail -1)"
  grep -E "^==[0-9]+== ERROR|panicked|SUMMARY" "logs/$t.log" | head -3
done
