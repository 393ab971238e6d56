"""Issue 45's findings, one process-level case each, for `run.py` (outside `cargo test`).

    python3 tools/battery/findings.py [path/to/sans]   # these cases alone

Each case rebuilds what the issue's battery found — a wrong result from valid input, a hang, an
unbounded resource or something left behind — and states what `sans` must do instead. Run on a
build of `e839ef3` (where the findings were measured) every case but the one the issue did not
find fails; run on today's build every case passes (docs/testing.md has both tallies). The
`cargo test` regression test of each finding is named in docs/testing.md's table.
"""

import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FIXTURE = os.path.join(ROOT, "fixtures/thesis/calm-clean")
LIMIT_S = 60
MEMORY = 4 << 30


def limit():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


class Case:
    """A case's folder and its runs of `sans`."""

    def __init__(self, sans, folder):
        self.sans, self.folder = sans, folder
        self.env = dict(os.environ, COLUMNS="100", TMPDIR=folder, BATTERY_SANS=sans)

    def path(self, *parts):
        return os.path.join(self.folder, *parts)

    def write(self, name, text, mode=0o644):
        with open(self.path(name), "w") as f:
            f.write(text)
        os.chmod(self.path(name), mode)
        return self.path(name)

    def sans_run(self, *args, timeout=LIMIT_S):
        """(exit code or None on the limit, stdout, stderr, the children's peak RSS in MiB)."""
        try:
            p = subprocess.run([self.sans, *args], cwd=self.folder, env=self.env, capture_output=True,
                               timeout=timeout, preexec_fn=limit)
        except subprocess.TimeoutExpired:
            return None, "", "", 0
        rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
        return p.returncode, p.stdout.decode("utf-8", "replace"), p.stderr.decode("utf-8", "replace"), rss

    def fixture(self, name="fx", extra="", mission_edit=None):
        """A copy of the calm-clean thesis fixture under `fixtures/NAME`, its manifest extended."""
        place = self.path("fixtures", name)
        os.makedirs(place)
        shutil.copy(os.path.join(FIXTURE, "mission.dat"), place)
        with open(os.path.join(FIXTURE, "fixture.toml")) as f:
            manifest = f.read()
        top, _, rest = manifest.partition("\n[")
        with open(os.path.join(place, "fixture.toml"), "w") as f:
            f.write(top + "\n" + extra + "\n[" + rest)
        return place

    def outside(self, name, script, profile="lisp"):
        """An outside program `exec:NAME` (a shell script given the mission, gains and output)
        declared in `implementations.toml`: `$REF` runs the profile's reference into `$3.ref`."""
        float_class = {"lisp": "single", "cpp": "double-with-float-matrices"}[profile]
        body = ('#!/bin/sh\nset -e\nG=""; [ -n "$2" ] && G="--gains $2"\n'
                f'REF="$BATTERY_SANS run --quiet --impl ref-new:{profile} --mission $1 --out $3.ref $G"\n'
                + script + "\n")
        program = self.write(f"{name}.sh", body, 0o755)
        with open(self.path("implementations.toml"), "a") as f:
            f.write(f'[[implementation]]\nname = "{name}"\ncommand = ["sh", "{program}", "{{mission}}", '
                    f'"{{gains}}", "{{out}}"]\nprofile = "{profile}"\nvariant = "new"\nfloat = "{float_class}"\n')


def expect(problems, condition, text):
    if not condition:
        problems.append(text)


def ended(code):
    return f"did not end within {LIMIT_S} s" if code is None else f"exit {code}"


# --- 1. a partial gain override means one thing ------------------------------------------------

def k1_alone_in_compare(c):
    code, out, err, _ = c.sans_run("compare", "--mission", os.path.join(FIXTURE, "mission.dat"),
                                   "--impls", "lisp-new,ref-new:lisp", "--gains", "k1=0.3")
    return [] if code == 0 else [f"a LISP pair at k1=0.3 alone: {ended(code)}, expected agreement (0)"]


def k1_alone_in_sweep_rows(c):
    code, _, err, _ = c.sans_run("sweep", "--impls", "lisp-new,ref-new:lisp", "--grid", "k1=0.3",
                                 "--noise", "thesis", "--seeds", "0..1", "--out", c.path("s.csv"))
    if code != 0:
        return [f"sweep: {ended(code)}: {err.strip()[-200:]}"]
    rows = open(c.path("s.csv")).read().splitlines()
    header = rows[0].split(",")
    k2 = {r.split(",")[header.index("impl")]: r.split(",")[header.index("k2")] for r in rows[1:]}
    return [] if k2 == {"lisp-new": "0.3", "ref-new:lisp": "0.3"} else [f"rows carry K2 {k2}, not the 0.3 that ran"]


def k1_alone_in_a_fixture_gain_set(c):
    c.fixture(extra='[[gains]]\nname = "k1-alone"\nimpls = ["lisp-new"]\nk1 = 0.3\n')
    code, _, err, _ = c.sans_run("check", "--fixtures", c.path("fixtures"), "--no-plots", "--report", c.path("r"))
    return [] if code == 0 else [f"check of a gain set naming k1 alone: {ended(code)}: {err.strip()[-200:]}"]


# --- 2.–5. inputs the run cannot be judged on are refused --------------------------------------

def a_truth_shorter_than_the_mission(c):
    place = c.fixture(extra='truth = "truth.csv"')
    # The first 99 of the mission's 3 000 records, at their own times.
    times = [line.split()[0] for line in open(os.path.join(place, "mission.dat")).read().splitlines()[:99]]
    with open(os.path.join(place, "truth.csv"), "w") as f:
        f.write("time,north,east\n" + "".join(f"{t},0,0\n" for t in times))
    code, _, err, _ = c.sans_run("check", "--fixtures", c.path("fixtures"), "--no-plots", "--report", c.path("r"))
    return [] if code == 2 and "truth.csv" in err else [f"{ended(code)}, expected a refusal (2) naming truth.csv"]


def a_short_outside_result_in_sweep(c):
    c.outside("short", '$REF\nhead -n 100 "$3.ref" > "$3"')
    code, _, err, _ = c.sans_run("sweep", "--impls", "exec:short", "--fixture",
                                 os.path.join(FIXTURE, "fixture.toml"), "--out", c.path("s.csv"))
    if code is None or code > 2:
        return [f"sweep: {ended(code)}"]
    text = open(c.path("s.csv")).read() if os.path.exists(c.path("s.csv")) else ""
    return [] if ",true," in text else [f"sweep: {ended(code)}; no row says the 99-row run stopped"]


def a_row_at_another_time_in_run(c):
    c.outside("late", '$REF\nawk -F, \'BEGIN { OFS = "," } NR == 51 { $1 = "999" } { print }\' "$3.ref" > "$3"')
    code, _, err, _ = c.sans_run("--implementations", c.path("implementations.toml"), "run", "--quiet", "--impl",
                                 "exec:late", "--mission", os.path.join(FIXTURE, "mission.dat"), "--out", c.path("s.csv"))
    return [] if code == 2 and not os.path.exists(c.path("s.csv")) else [f"{ended(code)}, expected a refusal (2), nothing written"]


def tune_with_no_finite_evaluation(c):
    code, out, err, _ = c.sans_run("tune", "--impl", "lisp-new", "--grid", "k1=19,20;k2=k1;k3=20;k4=20",
                                   "--seeds", "0..2")
    return [] if code == 1 and "non-finite" in err + out else [f"{ended(code)}, expected 1 saying every evaluation was non-finite"]


def sweep_merge_of_a_nan(c):
    code, _, err, _ = c.sans_run("sweep", "--impls", "lisp-new", "--noise", "thesis", "--seeds", "0..2",
                                 "--out", c.path("a.csv"))
    if code != 0:
        return [f"sweep: {ended(code)}"]
    rows = open(c.path("a.csv")).read().splitlines()
    header = rows[0].split(",")
    cells = rows[1].split(",")
    cells[header.index("error")] = "NaN"
    with open(c.path("a.csv"), "w") as f:
        f.write("\n".join([rows[0], ",".join(cells)] + rows[2:]) + "\n")
    code, _, err, _ = c.sans_run("sweep", "merge", "--out", c.path("m.csv"), c.path("a.csv"))
    return [] if code == 2 and not os.path.exists(c.path("m.csv")) else [f"{ended(code)}, expected a refusal (2) of the NaN"]


TINY_MAPPING = """origin = "battery"
licence = "CC0"
[clock]
column = "t"
[accelerations]
file = "imu.csv"
columns = ["ax", "ay", "az"]
unit = "m/s2"
frame = "forward-right-down"
[rates]
file = "imu.csv"
columns = ["p", "q", "r"]
unit = "rad/s"
frame = "forward-right-down"
[speed]
file = "speed.csv"
column = "v"
unit = "knots"
[heading]
source = "compass"
file = "compass.csv"
column = "yaw"
unit = "deg"
convention = "compass"
[gps]
file = "gps.csv"
latitude = "lat"
longitude = "lon"
unit = "deg"
windows = [[0.0, 2.0]]
"""


def tiny_recording(c, n=400):
    """A four-second recording at 100 Hz (the one `tests/it/recorded.rs` builds) and its ECEF truth."""
    files = {"imu.csv": "t,ax,ay,az,p,q,r\n", "speed.csv": "t,v\n", "gps.csv": "t,lat,lon\n",
             "compass.csv": "t,yaw\n", "truth.csv": "t,x,y,z\n"}
    for k in range(n):
        t = k * 0.01
        files["imu.csv"] += f"{t},0.1,0,-9.8,0,0,0.01\n"
        files["speed.csv"] += f"{t},2.0\n"
        files["compass.csv"] += f"{t},{350.0 + k * 0.2}\n"
        files["truth.csv"] += f"{t},-2706000.0,-4261000.0,{3817000.0 + k * 0.01}\n"
        if k % 10 == 0:
            files["gps.csv"] += f"{t},{37.0 + k * 1e-7},-122.0\n"
    return [c.write(name, text) for name, text in files.items()]


def an_ecef_truth_at_the_earths_centre(c):
    sources = tiny_recording(c)
    truth = c.path("truth.csv")
    lines = open(truth).read().splitlines()
    lines[50] = lines[50].split(",")[0] + ",0,0,0"
    c.write("truth.csv", "\n".join(lines) + "\n")
    mapping = c.write("map.toml", TINY_MAPPING + '[truth]\nfile = "truth.csv"\nkind = "ecef"\ncolumns = ["x", "y", "z"]\n')
    code, _, err, _ = c.sans_run("fixture", "add", "--name", "tiny", "--mapping", mapping,
                                 "--fixtures", c.path("fixtures"), *sources)
    return [] if code == 2 and "truth.csv:51" in err else [f"{ended(code)}, expected a refusal (2) naming truth.csv:51"]


# --- 6. no value hangs a drawing, no source hangs a read ----------------------------------------

def check_plots_of_a_run_that_blew_up(c):
    c.fixture()
    c.outside("blows", '$REF\nawk -F, \'BEGIN { OFS = "," } NR == 2000 { $2 = "1e300" } { print }\' "$3.ref" > "$3"')
    code, _, err, _ = c.sans_run("--implementations", c.path("implementations.toml"), "check", "--fixtures",
                                 c.path("fixtures"), "--impl", "exec:blows", "--report", c.path("r"))
    return [] if code == 1 else [f"check with plots of a 1e300 state: {ended(code)}, expected 1 (diverged) within the limit"]


def review_of_a_huge_pending_value(c):
    snapshots = c.path("snapshots")
    os.makedirs(snapshots)
    name = "it__snapshots__trajectory_reports@thesis-drift-clean.ref-new-lisp.snap"
    source = os.path.join(ROOT, "tests/it/snapshots", name)
    shutil.copy(source, snapshots)
    text = open(source).read()
    c.write(os.path.join("snapshots", name + ".new"), re.sub(r"(?m)^(sample,10\.0,IG,)28\.75", r"\g<1>9.5e307", text))
    code, _, err, _ = c.sans_run("review", "--snapshots", snapshots, "--out", c.path("r"))
    return [] if code is not None and code <= 2 else [f"review of a 9.5e307 pending value: {ended(code)}"]


def fixture_add_from_a_fifo(c):
    sources = tiny_recording(c)[:4]
    os.remove(c.path("gps.csv"))
    os.mkfifo(c.path("gps.csv"))
    mapping = c.write("map.toml", TINY_MAPPING)
    code, _, err, _ = c.sans_run("fixture", "add", "--name", "tiny", "--mapping", mapping,
                                 "--fixtures", c.path("fixtures"), *sources, timeout=20)
    return [] if code == 2 and "gps.csv" in err else [f"a FIFO source: {ended(code)}, expected a refusal (2) naming it"]


# --- 7.–9. every size bounded up front ----------------------------------------------------------

def reproduce_with_a_million_seeds(c):
    started = time.monotonic()
    code, _, err, _ = c.sans_run("reproduce", "--seeds", "0..999999", "--out", c.path("r"))
    quick = time.monotonic() - started < 5
    return [] if code == 2 and "--seeds" in err and quick else [f"{ended(code)}, expected an up-front refusal (2) naming --seeds"]


def a_gigantic_stream(c, name, script, expected_code, stream):
    """`run` of a program writing 256 MiB without a newline to its `stream`: the code the case
    names, under 1 MiB of it passed on, and a peak RSS under 200 MiB."""
    c.outside(name, script)
    code, out, err, rss = c.sans_run("--implementations", c.path("implementations.toml"), "run", "--impl",
                                     f"exec:{name}", "--mission", os.path.join(FIXTURE, "mission.dat"), "--out", c.path("s.csv"))
    passed_on = {"stderr": err, "stdout": out}[stream]
    problems = []
    expect(problems, code == expected_code, f"{ended(code)}, expected {expected_code}: {err.strip()[-200:]}")
    expect(problems, len(passed_on) < 1 << 20, f"{len(passed_on)} bytes of the program's {stream} passed on")
    expect(problems, rss < 200, f"a peak RSS of {rss:.0f} MiB for a 256-MiB {stream}")
    return problems


def a_gigantic_stderr(c):
    # Then a failure: its message is the stderr's last bytes.
    return a_gigantic_stream(c, "noisy", 'head -c 268435456 /dev/zero | tr "\\0" x >&2\nexit 3', 2, "stderr")


def a_gigantic_stdout(c):
    return a_gigantic_stream(c, "chatty", '$REF\nhead -c 268435456 /dev/zero | tr "\\0" x\ncp "$3.ref" "$3"', 0, "stdout")


def a_manifest_of_fifty_thousand_gain_sets(c):
    sets = "".join(f'[[gains]]\nname = "g{k}"\nimpls = ["lisp-new"]\nk1 = 0.1\n' for k in range(50000))
    c.fixture(extra=sets)
    started = time.monotonic()
    code, _, err, _ = c.sans_run("check", "--fixtures", c.path("fixtures"), "--no-plots", "--report", c.path("r"))
    quick = time.monotonic() - started < 10
    return [] if code == 2 and "fixture.toml" in err and quick else [f"{ended(code)} after {time.monotonic() - started:.0f} s, expected an up-front refusal (2) naming fixture.toml"]


def a_hundred_thousand_threads(c):
    code, _, err, _ = c.sans_run("sweep", "--impls", "lisp-new", "--noise", "thesis", "--seeds", "0..2",
                                 "--threads", "100000", "--out", c.path("s.csv"))
    return [] if code == 2 and "--threads" in err else [f"{ended(code)}, expected a refusal (2) naming --threads: {err.strip()[-160:]}"]


# --- 10. nothing left behind ---------------------------------------------------------------------

def alive(marker):
    return subprocess.run(["pgrep", "-f", marker], capture_output=True).returncode == 0


def kill(marker):
    subprocess.run(["pkill", "-f", marker], capture_output=True)


def a_grandchild_in_a_session_of_its_own(c):
    marker = f"sleep 300.{os.getpid()}{int(time.monotonic() * 1000) % 100000}"
    c.outside("daemon", f'setsid {marker} > /dev/null 2>&1 < /dev/null &\n$REF\ncp "$3.ref" "$3"')
    code, _, err, _ = c.sans_run("--implementations", c.path("implementations.toml"), "run", "--quiet", "--impl",
                                 "exec:daemon", "--mission", os.path.join(FIXTURE, "mission.dat"), "--out", c.path("s.csv"))
    time.sleep(0.3)
    left = alive(marker)
    kill(marker)
    return [] if code == 0 and not left else [f"{ended(code)}; the setsid grandchild {'outlived' if left else 'did not outlive'} run"]


def sighup_during_an_outside_run(c):
    marker = f"sleep 200.{os.getpid()}{int(time.monotonic() * 1000) % 100000}"
    c.outside("slow", marker)
    p = subprocess.Popen([c.sans, "--implementations", c.path("implementations.toml"), "run", "--impl", "exec:slow",
                          "--mission", os.path.join(FIXTURE, "mission.dat"), "--out", c.path("s.csv")],
                         cwd=c.folder, env=c.env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, preexec_fn=limit)
    time.sleep(1.5)
    p.send_signal(signal.SIGHUP)
    try:
        p.wait(timeout=20)
    except subprocess.TimeoutExpired:
        p.kill()
    time.sleep(0.3)
    left_running = alive(marker)
    kill(marker)
    left_files = [n for n in os.listdir(c.folder) if n.startswith(".sans-")]
    problems = []
    expect(problems, not left_running, "the outside program outlived a SIGHUP")
    expect(problems, not left_files, f"left {left_files}")
    expect(problems, not os.path.exists(c.path("s.csv")), "an output after the signal")
    return problems


def a_dangling_symlink_output(c):
    os.symlink(c.path("target.csv"), c.path("link.csv"))
    code, _, err, _ = c.sans_run("run", "--quiet", "--impl", "lisp-new", "--mission", os.path.join(FIXTURE, "mission.dat"),
                                 "--out", c.path("link.csv"))
    problems = []
    expect(problems, code == 0, f"{ended(code)}: {err.strip()[-160:]}")
    expect(problems, os.path.islink(c.path("link.csv")), "the link was replaced by a file")
    expect(problems, os.path.isfile(c.path("target.csv")), "the link's target was not written")
    return problems


# (issue item, case): in the order.
FINDINGS = [
    ("1", k1_alone_in_compare), ("1", k1_alone_in_sweep_rows), ("1", k1_alone_in_a_fixture_gain_set),
    ("2", a_truth_shorter_than_the_mission), ("3", a_short_outside_result_in_sweep),
    ("3", a_row_at_another_time_in_run), ("4", tune_with_no_finite_evaluation), ("4", sweep_merge_of_a_nan),
    ("5", an_ecef_truth_at_the_earths_centre), ("6", check_plots_of_a_run_that_blew_up),
    ("6", review_of_a_huge_pending_value), ("6", fixture_add_from_a_fifo),
    ("7", reproduce_with_a_million_seeds), ("8", a_gigantic_stderr), ("8", a_gigantic_stdout),
    ("9", a_manifest_of_fifty_thousand_gain_sets), ("9", a_hundred_thousand_threads),
    ("10", a_grandchild_in_a_session_of_its_own), ("10", sighup_during_an_outside_run),
    ("10", a_dangling_symlink_output),
]


def run_findings(sans):
    """Runs every case; returns (lines to print, how many failed)."""
    lines, failed = [], 0
    for item, case in FINDINGS:
        with tempfile.TemporaryDirectory() as folder:
            # Each case in a process of its own, so a child's peak RSS is the case's own.
            problems = run_isolated(case, sans, folder)
        failed += bool(problems)
        name = f"finding {item}: {case.__name__.replace('_', ' ')}"
        lines.append(f"{'FAIL' if problems else 'ok  '}            {name}" + (f": {'; '.join(problems)}" if problems else ""))
    return lines, failed


def run_isolated(case, sans, folder):
    read, write = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read)
        try:
            problems = case(Case(sans, folder))
        except Exception as e:  # a case's own failure is a failed case, not a crashed battery
            problems = [f"the case raised {e!r}"]
        os.write(write, "\n".join(problems).encode())
        os._exit(0)
    os.close(write)
    with os.fdopen(read) as f:
        text = f.read()
    os.waitpid(pid, 0)
    return [line for line in text.split("\n") if line]


if __name__ == "__main__":
    sans = os.path.abspath(sys.argv[1]) if len(sys.argv) > 1 else os.path.join(ROOT, "target/release/sans")
    lines, failed = run_findings(sans)
    print("\n".join(lines))
    print(f"{len(FINDINGS)} findings, {failed} failed")
    sys.exit(1 if failed else 0)
