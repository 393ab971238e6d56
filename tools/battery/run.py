#!/usr/bin/env python3
"""A battery of bad, odd and hostile inputs over `sans`'s commands (issue 45), outside `cargo test`.

    python3 tools/battery/run.py [path/to/sans]      # default target/release/sans

Each case runs in a folder of its own under a 60-s limit and a 4-GiB address-space cap, with a
copy of one thesis mission. A case passes when `sans` exits 0, 1 or 2 (never a signal, a panic
or the limit) — the code the case names where it names one (a mission that cannot be judged
on is refused, 2) —, a refusal says `error:` and names what is at fault (the mission's file and line, or
the flag, value or file of a flag case), every input file is unchanged (hashes before and
after), no `.sans-tmp-*` is left anywhere in the case folder, and a refused command wrote no
output. Then the process cases: `sweep`, `check` and `reproduce` interrupted by SIGINT, SIGTERM
and SIGHUP at three moments (no `.sans-tmp-*`, no partial output, an end within the limit),
and two of `run`, `sweep` and `check` at once on one output (both end, the output whole).
Last, issue 45's findings, one case each (`findings.py`).
Prints one line per case and a summary; exits 1 if any case failed.
"""

import hashlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import findings  # noqa: E402  (issue 45's findings, one case each)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SANS = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.join(ROOT, "target/release/sans")
MISSION = os.path.join(ROOT, "fixtures/thesis/calm-clean/mission.dat")
LIMIT_S = 60
MEMORY = 4 << 30


def mission_lines():
    with open(MISSION) as f:
        return f.read().splitlines()


def variant(lines, edit):
    """The mission's text with `edit` applied to its list of lines."""
    out = list(lines)
    edit(out)
    return "\n".join(out) + "\n"


def set_field(k, i, value):
    def edit(lines):
        t = lines[k].split()
        t[i] = value
        lines[k] = "   ".join(t)
    return edit


def missions():
    """Named mission texts: the odd and the hostile."""
    lines = mission_lines()
    first_time = lines[20].split()[0]
    return {
        "good": variant(lines, lambda l: None),
        "empty": "",
        "one-record": lines[0] + "\n",
        "nan": variant(lines, set_field(5, 1, "nan")),
        "inf": variant(lines, set_field(5, 2, "inf")),
        "huge": variant(lines, set_field(5, 1, "1e300")),
        "subnormal": variant(lines, set_field(5, 1, "4e-320")),
        "repeated-time": variant(lines, set_field(21, 0, first_time)),
        "backwards-time": variant(lines, set_field(21, 0, "0")),
        "all-zero-time": "".join(
            "   ".join(["0"] + l.split()[1:]) + "\n" for l in lines[:50]),
        "bad-gps-flag": variant(lines, set_field(5, 15, "2")),
        "short-line": variant(lines, lambda l: l.__setitem__(7, "0 1 2")),
        "binary": "\x00\xff\x7f garbage \x01\n" * 10,
        "long-line": "1 " * 200000 + "\n",
        "crlf": variant(lines, lambda l: None).replace("\n", "\r\n"),
        "no-final-newline": variant(lines, lambda l: None).rstrip("\n"),
        "steep-roll": variant(lines, set_field(30, 2, "400")),
    }


# The exit code each mission must give every command: a refusal (2) where the file cannot be
# judged on; none listed, any of 0, 1, 2.
REFUSED = {"empty", "nan", "inf", "huge", "repeated-time", "backwards-time", "all-zero-time",
           "bad-gps-flag", "short-line", "binary", "long-line", "no-final-newline"}
READ = {"good", "crlf", "subnormal"}
# What each flag case's refusal must name (the flag, value or file at fault).
NAMES = {'gains k1=nan': '--gains', 'gains k1=1e308': 'k1', 'gains unknown': 'kb', 'out is the mission': '--out', 'out is a folder': '--out', 'out in a missing folder': 'no/such/dir', 'missing mission': 'none.dat', 'unknown impl': 'lisp-newer', 'exec without declarations': 'implementations.toml', 'exec-timeout negative': '--exec-timeout', 'sweep seeds huge': '--seeds', 'sweep threads huge': '--threads', 'sweep grid nan': '--grid', 'sweep shard 3/2': '--shard', 'tune gain out of range': 'k3', 'reproduce seeds huge': '--seeds', 'simulate current nan': '--current-north', 'simulate bad out': 'out.xyz', 'review missing folder': 'none', 'review outside flag': '--exec-timeout', 'clean negative age': '--min-age', 'check missing fixtures': 'none', 'check unseen huge': '--unseen', 'check unseen without impl': '--unseen', 'fixture add missing mapping': 'none.toml', 'fixture add bad name': '--name'}
# The flag cases that are not refusals.
ACCEPTED = {"gains k1 alone": 0, "review accept empty": 0}


def cases():
    """(name, mission name, arguments with {m} for the mission and {o} for an output, the exit
    code it must give or None)."""
    out = []
    for m in missions():
        expect = 2 if m in REFUSED else None
        out.append((f"run lisp-new / {m}", m, ["run", "--quiet", "--impl", "lisp-new", "--mission", "{m}", "--out", "{o}"], 0 if m in READ else expect))
        out.append((f"run cpp-old / {m}", m, ["run", "--quiet", "--impl", "cpp-old", "--mission", "{m}", "--out", "{o}"], 0 if m in READ else expect))
        out.append((f"compare / {m}", m, ["compare", "--mission", "{m}", "--impls", "lisp-new,ref-new:lisp"], 0 if m in READ else expect))
        out.append((f"ladder / {m}", m, ["ladder", "--mission", "{m}"], expect))
    flags = [
        ("gains k1=nan", ["run", "--impl", "lisp-new", "--mission", "{m}", "--out", "{o}", "--gains", "k1=nan"]),
        ("gains k1=1e308", ["run", "--impl", "lisp-new", "--mission", "{m}", "--out", "{o}", "--gains", "k1=1e308"]),
        ("gains unknown", ["run", "--impl", "cpp-new", "--mission", "{m}", "--out", "{o}", "--gains", "kb=0.1"]),
        ("gains k1 alone", ["compare", "--mission", "{m}", "--impls", "lisp-new,ref-new:lisp", "--gains", "k1=0.3"]),
        ("out is the mission", ["run", "--impl", "lisp-new", "--mission", "{m}", "--out", "{m}"]),
        ("out is a folder", ["run", "--impl", "lisp-new", "--mission", "{m}", "--out", "."]),
        ("out in a missing folder", ["run", "--impl", "lisp-new", "--mission", "{m}", "--out", "no/such/dir/s.csv"]),
        ("missing mission", ["run", "--impl", "lisp-new", "--mission", "none.dat", "--out", "{o}"]),
        ("unknown impl", ["run", "--impl", "lisp-newer", "--mission", "{m}", "--out", "{o}"]),
        ("exec without declarations", ["run", "--impl", "exec:x", "--mission", "{m}", "--out", "{o}"]),
        ("exec-timeout negative", ["run", "--exec-timeout", "-1", "--impl", "lisp-new", "--mission", "{m}", "--out", "{o}"]),
        ("sweep seeds huge", ["sweep", "--impls", "lisp-new", "--seeds", "0..100000000000", "--out", "{o}"]),
        ("sweep threads huge", ["sweep", "--impls", "lisp-new", "--noise", "thesis", "--seeds", "0..2", "--threads", "100000", "--out", "{o}"]),
        ("sweep grid nan", ["sweep", "--impls", "lisp-new", "--seeds", "0..2", "--grid", "k1=nan", "--out", "{o}"]),
        ("sweep shard 3/2", ["sweep", "--impls", "lisp-new", "--seeds", "0..2", "--shard", "3/2", "--out", "{o}"]),
        ("tune gain out of range", ["tune", "--impl", "lisp-new", "--grid", "k3=1e30", "--seeds", "0..2"]),
        ("reproduce seeds huge", ["reproduce", "--seeds", "0..100000000", "--out", "{o}"]),
        ("simulate current nan", ["simulate", "--current-north", "nan", "--out", "{o}.dat"]),
        ("simulate bad out", ["simulate", "--out", "{o}.xyz"]),
        ("review missing folder", ["review", "--snapshots", "none", "--out", "{o}"]),
        ("review accept empty", ["review", "--snapshots", ".", "--accept"]),
        ("review outside flag", ["review", "--exec-timeout", "5"]),
        ("clean negative age", ["clean", "--min-age", "-5"]),
        ("check missing fixtures", ["check", "--fixtures", "none", "--no-plots", "--report", "{o}"]),
        ("check unseen huge", ["check", "--fixtures", os.path.join(ROOT, "fixtures"), "--unseen", "100000", "--no-plots", "--report", "{o}"]),
        ("check unseen without impl", ["check", "--fixtures", os.path.join(ROOT, "fixtures"), "--unseen", "4", "--no-plots", "--report", "{o}"]),
        ("fixture add missing mapping", ["fixture", "add", "--name", "x", "--mapping", "none.toml", "{m}"]),
        ("fixture add bad name", ["fixture", "add", "--name", "../x", "--mapping", "{m}", "{m}"]),
    ]
    for name, args in flags:
        out.append((name, "good", args, ACCEPTED.get(name, 2)))
    return out


def named(name, mission):
    """The text a refusal of this case must contain: the mission's file and line for a mission
    case, the flag, value or file for a flag case."""
    return NAMES.get(name, "mission.dat:" if mission != "good" else None)


def digest(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        h.update(f.read())
    return h.hexdigest()


def leftovers(folder):
    found = []
    for dirpath, dirnames, filenames in os.walk(folder):
        found += [os.path.join(dirpath, n) for n in dirnames + filenames if n.startswith(".sans-tmp-")]
    return found


def limit():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def run_case(name, mission_text, args, expect, must_name):
    """The case's problems (empty when it passed) and its exit code."""
    with tempfile.TemporaryDirectory() as folder:
        m = os.path.join(folder, "mission.dat")
        with open(m, "w", encoding="latin-1") as f:
            f.write(mission_text)
        o = os.path.join(folder, "out")
        argv = [SANS] + [a.replace("{m}", m).replace("{o}", o) for a in args]
        before = digest(m)
        env = dict(os.environ, COLUMNS="100", TMPDIR=folder)
        try:
            p = subprocess.run(argv, cwd=folder, env=env, capture_output=True, timeout=LIMIT_S, preexec_fn=limit)
        except subprocess.TimeoutExpired:
            return [f"did not end within {LIMIT_S} s"], None
        problems = []
        err = p.stderr.decode("utf-8", "replace")
        if p.returncode not in (0, 1, 2):
            problems.append(f"exit {p.returncode}")
        elif expect is not None and p.returncode != expect:
            problems.append(f"exit {p.returncode}, expected {expect}: {err.strip()[-200:]}")
        if "panicked" in err or "RUST_BACKTRACE" in err:
            problems.append("a panic")
        if p.returncode == 2 and "error:" not in err:
            problems.append("a refusal without `error:`")
        if p.returncode == 2 and must_name and must_name not in err:
            problems.append(f"a refusal that does not name `{must_name}`: {err.strip()[-200:]}")
        if os.path.exists(m) and digest(m) != before:
            problems.append("the mission was changed")
        if p.returncode == 2 and any(os.path.exists(o + s) for s in ("", ".dat")):
            problems.append("a refused command wrote its output")
        left = leftovers(folder)
        if left:
            problems.append(f"left {', '.join(os.path.relpath(x, folder) for x in left)}")
        return problems, p.returncode


# Commands that run long enough to be interrupted, each with the output it would write.
LONG = [
    ("sweep", ["sweep", "--impls", "lisp-new,cpp-new", "--noise", "thesis", "--seeds", "0..400", "--out", "{o}"]),
    ("check", ["check", "--fixtures", os.path.join(ROOT, "fixtures"), "--report", "{o}"]),
    ("reproduce", ["reproduce", "--seeds", "0..40", "--out", "{o}"]),
]
SIGNALS = [("SIGINT", signal.SIGINT), ("SIGTERM", signal.SIGTERM), ("SIGHUP", signal.SIGHUP)]
DELAYS = [0.02, 0.3, 1.0]


def signal_case(args, sig, delay):
    """A long command interrupted after `delay` s: it must end within the limit, by the signal
    or with a non-zero exit, leaving no `.sans-tmp-*` and no partial output (a command writes
    all its outputs or none; a signal after the commit finds them whole)."""
    with tempfile.TemporaryDirectory() as folder:
        o = os.path.join(folder, "out")
        argv = [SANS] + [a.replace("{o}", o) for a in args]
        env = dict(os.environ, COLUMNS="100", TMPDIR=folder)
        p = subprocess.Popen(argv, cwd=folder, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, preexec_fn=limit)
        time.sleep(delay)
        finished_first = p.poll() is not None
        if not finished_first:
            p.send_signal(sig)
        try:
            _, err = p.communicate(timeout=LIMIT_S)
        except subprocess.TimeoutExpired:
            p.kill()
            return [f"did not end within {LIMIT_S} s of the signal"], ""
        problems = []
        err = err.decode("utf-8", "replace")
        if "panicked" in err:
            problems.append("a panic")
        if finished_first:
            return problems, " (ended before the signal)"  # an ordinary run, judged elsewhere
        if p.returncode == 0:
            problems.append("exit 0 after the signal")
        if os.path.exists(o) and not whole(o, argv, folder, env):
            problems.append("a partial output after the signal")
        left = leftovers(folder)
        if left:
            problems.append(f"left {', '.join(os.path.relpath(x, folder) for x in left)}")
        return problems, f" (exit {p.returncode})"


def whole(o, argv, folder, env):
    """Whether an output found after a signal is whole (the signal came after the command
    committed it): a report folder with its main file and nothing staged in it, or a file
    byte for byte what the same command writes uninterrupted."""
    if os.path.isdir(o):
        main_file = any(os.path.exists(os.path.join(o, f)) for f in ("check.json", "CLAIMS.md"))
        return main_file and not leftovers(o)
    alone = os.path.join(folder, "alone")
    subprocess.run([a.replace(o, alone) for a in argv], cwd=folder, env=env, capture_output=True, timeout=LIMIT_S * 2)
    return os.path.isfile(alone) and digest(o) == digest(alone)


def concurrent_case(args):
    """Two of the same command at once on one output: both end, each 0 or a refusal (2), and the
    output is whole — byte for byte what one run alone writes (a file), or a report whose JSON
    reads (a folder) —, with no `.sans-tmp-*` left."""
    with tempfile.TemporaryDirectory() as folder:
        o = os.path.join(folder, "out")
        argv = [SANS] + [a.replace("{o}", o) for a in args]
        env = dict(os.environ, COLUMNS="100", TMPDIR=folder)
        ps = [subprocess.Popen(argv, cwd=folder, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, preexec_fn=limit) for _ in range(2)]
        problems, codes = [], []
        for p in ps:
            try:
                _, err = p.communicate(timeout=LIMIT_S * 2)
            except subprocess.TimeoutExpired:
                p.kill()
                return ["did not end"], ""
            codes.append(p.returncode)
            if p.returncode not in (0, 2) or b"panicked" in err:
                problems.append(f"exit {p.returncode}: {err.decode('utf-8', 'replace').strip()[-160:]}")
        if not any(p.returncode == 0 for p in ps):
            problems.append("neither wrote its output")
        if os.path.isdir(o):
            try:
                json.load(open(os.path.join(o, "check.json")))
            except (OSError, ValueError) as e:
                problems.append(f"a report without a whole check.json: {e}")
        elif os.path.isfile(o):
            alone = os.path.join(folder, "alone")
            subprocess.run([a.replace(o, alone) for a in argv], cwd=folder, env=env, capture_output=True, timeout=LIMIT_S * 2)
            if digest(o) != digest(alone):
                problems.append("the output is not what one run alone writes")
        else:
            problems.append("no output")
        left = leftovers(folder)
        if left:
            problems.append(f"left {', '.join(os.path.relpath(x, folder) for x in left)}")
        return problems, f" (exits {codes})"


def process_cases():
    """(name, a function giving the case's problems and a note): the signal and concurrency
    cases."""
    out = []
    for name, args in LONG:
        for sig_name, sig in SIGNALS:
            for delay in DELAYS:
                out.append((f"{name} / {sig_name} after {delay} s", lambda a=args, s=sig, d=delay: signal_case(a, s, d)))
    concurrent = [
        ("two runs, one --out", ["run", "--quiet", "--impl", "lisp-new", "--mission", MISSION, "--out", "{o}"]),
        ("two sweeps, one --out", ["sweep", "--impls", "lisp-new", "--noise", "thesis", "--seeds", "0..8", "--out", "{o}"]),
        ("two checks, one --report", ["check", "--fixtures", os.path.join(ROOT, "fixtures"), "--no-plots", "--report", "{o}"]),
    ]
    for name, args in concurrent:
        out.append((name, lambda a=args: concurrent_case(a)))
    return out


def main():
    if not os.access(SANS, os.X_OK):
        sys.exit(f"battery: no sans binary at {SANS} (cargo build --release first)")
    texts = missions()
    failed = 0
    all_cases = cases()
    for name, mission, args, expect in all_cases:
        problems, code = run_case(name, texts[mission], args, expect, named(name, mission))
        failed += bool(problems)
        print(f"{'FAIL' if problems else 'ok  '} exit {code!s:>4}  {name}" + (f": {'; '.join(problems)}" if problems else ""))
    processes = process_cases()
    for name, case in processes:
        problems, note = case()
        failed += bool(problems)
        print(f"{'FAIL' if problems else 'ok  '}            {name}{note}" + (f": {'; '.join(problems)}" if problems else ""))
    lines, failed_findings = findings.run_findings(SANS)
    print("\n".join(lines))
    failed += failed_findings
    print(f"{len(all_cases) + len(processes) + len(findings.FINDINGS)} cases, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
