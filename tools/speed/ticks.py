#!/usr/bin/env python3
"""When each stage of one `sans run` ends, from before the process is started (docs/performance.md,
"Measured facts"). Needs a `sans` built with tools/speed/stage-ticks.patch, which prints
`TICK <microseconds since the epoch> <stage>` to standard error when TIMING is set:

    git worktree add /tmp/ticks HEAD && cd /tmp/ticks && git apply tools/speed/stage-ticks.patch
    cargo build --release && python3 tools/speed/ticks.py target/release/sans MISSION [IMPL] [RUNS]

Prints each stage's median over RUNS runs (default 25), in milliseconds from the moment before
the process was started, and how much of the two cores' time the host stole meanwhile.
"""
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict


def cpu_ticks():
    fields = open("/proc/stat").readline().split()
    return sum(int(x) for x in fields[1:9]), int(fields[8])


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    sans, mission = sys.argv[1], sys.argv[2]
    implementation = sys.argv[3] if len(sys.argv) > 3 else "lisp-new"
    runs = int(sys.argv[4]) if len(sys.argv) > 4 else 25
    stages = defaultdict(list)
    (total0, stolen0) = cpu_ticks()
    with tempfile.TemporaryDirectory() as work:
        for _ in range(runs):
            start = time.time_ns() // 1000
            done = subprocess.run([sans, "run", "--quiet", "--impl", implementation, "--mission", mission, "--out", f"{work}/states.csv"],
                                  env={"TIMING": "1"}, capture_output=True, text=True, check=True)
            stages["process exited"].append((time.time_ns() // 1000 - start) / 1000)
            for line in done.stderr.splitlines():
                if line.startswith("TICK "):
                    _, at, stage = line.split(" ", 2)
                    stages[stage].append((int(at) - start) / 1000)
    (total1, stolen1) = cpu_ticks()
    if len(stages) == 1:
        sys.exit("no TICK lines: build sans with tools/speed/stage-ticks.patch")
    for stage, times in sorted(stages.items(), key=lambda st: statistics.median(st[1])):
        print(f"{stage:<22} {statistics.median(times):6.2f} ms")
    print(f"stolen {100 * (stolen1 - stolen0) / max(1, total1 - total0):.0f} %")


if __name__ == "__main__":
    main()
