#!/usr/bin/env python3
"""The second pass of a mutation run: every mutant that survived its own crate's tests in a
`cargo mutants --test-workspace=false` run, applied in turn to a clean checkout of the commit
measured and put through the whole gate (`cargo test --workspace`, the cross-check against
the compiled originals skipped). cargo-mutants 27.1 runs only the mutated package's tests
even with `--test-workspace=true`, so the gate's integration tests are taken here.

    python3 tools/mutants/second-pass.py MUTANTS_OUT CHECKOUT [--timeout 600] [--skip LOG]

MUTANTS_OUT is the run's `mutants.out` folder; CHECKOUT a clean worktree of the commit it
measured (it is restored after each mutant). `--skip LOG` leaves out the mutants an earlier,
interrupted pass already judged (its output). Prints a line per mutant, `caught`, `missed` or
`timeout`, then the tally; exits 1 if any was missed."""

import json
import os
import subprocess
import sys
from pathlib import Path


CARGO = ["cargo", "test", "--workspace", "--profile", "mutants"]


def gate(checkout: Path, timeout: int) -> str:
    """`caught` if a test fails, `missed` if all pass, `unviable` if it does not build."""
    quiet = {"cwd": checkout, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    if subprocess.run(CARGO + ["--no-run"], **quiet).returncode != 0:
        return "unviable"
    try:
        r = subprocess.run(
            CARGO + ["--no-fail-fast", "--", "--skip",
                     "ports_match_the_compiled_and_interpreted_originals"],
            timeout=timeout, env={**os.environ, "CI": ""}, **quiet)
    except subprocess.TimeoutExpired:
        return "timeout"
    return "missed" if r.returncode == 0 else "caught"


def main() -> int:
    out, checkout = Path(sys.argv[1]), Path(sys.argv[2])
    timeout = int(sys.argv[sys.argv.index("--timeout") + 1]) if "--timeout" in sys.argv else 600
    outcomes = json.loads((out / "outcomes.json").read_text())["outcomes"]
    missed = [o for o in outcomes if o["summary"] == "MissedMutant"]
    if "--skip" in sys.argv:
        done = Path(sys.argv[sys.argv.index("--skip") + 1]).read_text()
        missed = [o for o in missed if f' {o["scenario"]["Mutant"]["name"]}\n' not in done]
    # The unmutated gate must pass here, or every mutant would look caught.
    if gate(checkout, timeout) != "missed":
        sys.exit(f"the gate does not pass on the unmutated {checkout}: fix that first")
    tally = {"caught": 0, "missed": 0, "timeout": 0, "unviable": 0}
    for o in missed:
        name = o["scenario"]["Mutant"]["name"]
        file = o["scenario"]["Mutant"]["file"]
        # The diff's `+++` line names the mutation, not a file: patch the mutant's own file.
        subprocess.run(["patch", "-s", file, "-i", str((out / o["diff_path"]).resolve())],
                       cwd=checkout, check=True)
        try:
            verdict = gate(checkout, timeout)
        finally:
            subprocess.run(["git", "checkout", "--", "."], cwd=checkout, check=True)
        tally[verdict] += 1
        print(f"{verdict:8} {name}", flush=True)
    print(f"{len(missed)} survivors of the crates' own tests: "
          + ", ".join(f"{n} {k}" for k, n in tally.items()))
    return 1 if tally["missed"] else 0


if __name__ == "__main__":
    sys.exit(main())
