//! Outside implementations (`exec:NAME`): the protocol of docs/guide/outside.md,
//! with tiny script-based implementations, the executed C++ original (bit for bit with
//! `cpp-new`), and every way a program can fail.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{root, sans};

/// A declarations file in `dir` with one implementation per (name, shell script, profile,
/// variant, float class); each script sees the protocol's environment and `$SANS`.
pub fn declare(dir: &Path, implementations: &[(&str, &str, &str, &str, &str)]) -> PathBuf {
    let mut text = String::new();
    for (name, script, profile, variant, float) in implementations {
        let script_path = dir.join(format!("{name}.sh"));
        std::fs::write(&script_path, script).unwrap();
        // An empty class leaves the key out: the claimed profile implies it.
        let float = if float.is_empty() {
            String::new()
        } else {
            format!("float = \"{float}\"\n")
        };
        text += &format!("[[implementation]]\nname = \"{name}\"\ncommand = [\"sh\", \"{{here}}/{name}.sh\", \"{{mission}}\", \"{{gains}}\", \"{{out}}\"]\nprofile = \"{profile}\"\nvariant = \"{variant}\"\n{float}\n");
    }
    let path = dir.join("implementations.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `sans --implementations FILE ARGS…` with `$SANS` set for the scripts (and the C++
/// programs kept between runs, `common::cpp_cache`).
pub fn sans_with(declarations: &Path, args: &[&str]) -> Output {
    sans()
        .arg("--implementations")
        .arg(declarations)
        .args(args)
        .env("SANS", env!("CARGO_BIN_EXE_sans"))
        .env("SANS_CPP_CACHE", common::cpp_cache())
        .output()
        .unwrap()
}

pub fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The mission of the first fixture found.
fn a_mission() -> PathBuf {
    let (path, manifest) = common::fixtures().into_iter().next().expect("a fixture");
    manifest.mission_path(&path).unwrap()
}

/// The reference in the clean profile, run by the protocol's arguments: `$1` mission, `$2`
/// gains, `$3` out.
const CLEAN_COPY: &str = "exec \"$SANS\" run --quiet --impl ref-new:clean --mission \"$1\" --gains \"$2\" --out \"$3\"\n";

#[test]
fn a_script_claiming_a_profile_agrees_with_it_and_a_perturbed_one_does_not() {
    let dir = tempfile::tempdir().unwrap();
    // Row 100's north moved by 1 ft: far beyond any tolerance.
    let perturbed = CLEAN_COPY.replace("exec ", "") + "awk -F, 'BEGIN {OFS=\",\"} NR == 101 { $2 = $2 + 1 } { print }' \"$3\" > \"$3.x\" && mv \"$3.x\" \"$3\"\n";
    let file = declare(
        dir.path(),
        &[
            ("clean-copy", CLEAN_COPY, "clean", "new", "double"),
            ("perturbed", &perturbed, "clean", "new", "double"),
        ],
    );
    let mission = a_mission();
    let m = mission.to_str().unwrap();
    let good = sans_with(
        &file,
        &[
            "compare",
            "--mission",
            m,
            "--impls",
            "exec:clean-copy,ref-new:clean",
            "--gains",
            "k1=0.3,k3=0.2",
        ],
    );
    assert_eq!(good.status.code(), Some(0), "{}", text(&good));
    assert!(
        text(&good).contains("agree") && text(&good).contains(" 0.000e0 "),
        "identical: {}",
        text(&good)
    );
    let bad = sans_with(
        &file,
        &[
            "compare",
            "--mission",
            m,
            "--impls",
            "exec:perturbed,ref-new:clean",
        ],
    );
    assert_eq!(bad.status.code(), Some(1), "{}", text(&bad));
    assert!(
        text(&bad).contains("DIVERGED") && text(&bad).contains("must agree"),
        "{}",
        text(&bad)
    );
    // `run` writes its states like any implementation's; `--script` is not among its outputs.
    let out = dir.path().join("states.csv");
    let run = sans_with(
        &file,
        &[
            "run",
            "--impl",
            "exec:clean-copy",
            "--mission",
            m,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(run.status.success(), "{}", text(&run));
    assert_eq!(
        std::fs::read(&out).unwrap(),
        std::fs::read(out_of(
            &["run", "--impl", "ref-new:clean", "--mission", m],
            dir.path()
        ))
        .unwrap()
    );
    let script = sans_with(
        &file,
        &[
            "run",
            "--impl",
            "exec:clean-copy",
            "--mission",
            m,
            "--out",
            "x.csv",
            "--script",
            "s.txt",
        ],
    );
    assert_eq!(script.status.code(), Some(2));
    assert!(
        text(&script).contains("--script: only the C++"),
        "{}",
        text(&script)
    );
}

/// The states file `sans ARGS --out F` writes.
fn out_of(args: &[&str], dir: &Path) -> PathBuf {
    let out = dir.join("direct.csv");
    let status = sans()
        .args(args)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .status()
        .unwrap();
    assert!(status.success());
    out
}

#[test]
fn check_takes_an_outside_implementation_on_every_fixture_and_gain_set() {
    let dir = tempfile::tempdir().unwrap();
    let file = declare(
        dir.path(),
        &[("clean-copy", CLEAN_COPY, "clean", "new", "double")],
    );
    let (path, manifest) = common::fixture_with_fewest_gain_sets();
    let fixtures = path.parent().unwrap().to_str().unwrap().to_string();
    let report = dir.path().join("report");
    let out = sans_with(
        &file,
        &[
            "check",
            "--fixtures",
            &fixtures,
            "--impl",
            "exec:clean-copy",
            "--no-plots",
            "--report",
            report.to_str().unwrap(),
            "--format",
            "json",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let pairs = json["fixtures"][0]["pairs"].as_array().unwrap();
    let ours: Vec<_> = pairs
        .iter()
        .filter(|p| p["a"] == "exec:clean-copy")
        .collect();
    assert_eq!(ours.len(), 1, "{json}");
    assert_eq!(ours[0]["b"], "ref-new:clean");
    assert_eq!(ours[0]["verdict"], "agree", "{}", ours[0]);
    let sets = json["fixtures"][0]["gain_sets"]
        .as_array()
        .map_or(0, |s| s.len());
    assert_eq!(sets, manifest.gains.len());
    // Named twice, or not declared: refused before anything runs.
    let twice = sans_with(
        &file,
        &[
            "check",
            "--fixtures",
            &fixtures,
            "--impl",
            "exec:clean-copy,exec:clean-copy",
            "--no-plots",
            "--report",
            report.to_str().unwrap(),
        ],
    );
    assert_eq!(twice.status.code(), Some(2), "{}", text(&twice));
    let unknown = sans_with(
        &file,
        &[
            "check",
            "--fixtures",
            &fixtures,
            "--impl",
            "exec:nobody",
            "--no-plots",
            "--report",
            report.to_str().unwrap(),
        ],
    );
    assert_eq!(unknown.status.code(), Some(2));
    assert!(
        text(&unknown)
            .contains("no outside implementation `nobody` is declared (declared: exec:clean-copy)"),
        "{}",
        text(&unknown)
    );
}

#[test]
fn a_failing_program_is_an_error_that_names_it_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let file = declare(
        dir.path(),
        &[
            (
                "crashes",
                "echo 'segmentation fault (pretend)' >&2; exit 3\n",
                "cpp",
                "new",
                "double-with-float-matrices",
            ),
            ("silent", "exit 0\n", "cpp", "new", ""),
            (
                "garbled",
                "printf 'time,north\\n1,2\\n' > \"$3\"\n",
                "lisp",
                "new",
                "single",
            ),
            (
                "bad-row",
                &(CLEAN_COPY.replace("exec ", "") + "echo '1,2,3' >> \"$3\"\n"),
                "clean",
                "new",
                "double",
            ),
        ],
    );
    let mission = a_mission();
    let out = dir.path().join("kept.csv");
    std::fs::write(&out, "precious").unwrap();
    for (name, expected) in [
        ("crashes", "exec:crashes: `sh {here}/crashes.sh {mission} {gains} {out}` failed (exit status: 3); its error output ends:\n  segmentation fault (pretend)"),
        ("silent", "exited 0 but wrote no state CSV"),
        ("garbled", "exec:garbled's states:1: expected the header"),
        ("bad-row", "expected 16 fields, found 3"),
    ] {
        let run = sans_with(&file, &["run", "--impl", &format!("exec:{name}"), "--mission", mission.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(run.status.code(), Some(2), "{name}: {}", text(&run));
        assert!(text(&run).contains(expected), "{name}: {}", text(&run));
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious", "{name}");
    }
    // A C++-profile program takes only the C++'s gains.
    let kb = sans_with(
        &file,
        &[
            "run",
            "--impl",
            "exec:crashes",
            "--mission",
            mission.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--gains",
            "kb=0.1",
        ],
    );
    assert_eq!(kb.status.code(), Some(2));
    assert!(
        text(&kb).contains("exec:crashes has no gain `kb`"),
        "{}",
        text(&kb)
    );
}

#[test]
fn bad_declarations_are_errors_that_name_the_file_and_what_was_expected() {
    let dir = tempfile::tempdir().unwrap();
    let mission = a_mission();
    let m = mission.to_str().unwrap();
    let entry = |fields: &str| {
        format!("[[implementation]]\nname = \"x\"\ncommand = [\"true\"]\n{fields}\n")
    };
    for (text_of_file, expected) in [
        (entry("profile = \"fortran\"\nvariant = \"new\"\nfloat = \"double\""), "profile: expected lisp, cpp or clean, found `fortran`"),
        (entry("profile = \"cpp\"\nvariant = \"newest\"\nfloat = \"double\""), "variant: expected new or original, found `newest`"),
        (entry("profile = \"cpp\"\nvariant = \"new\"\nfloat = \"half\""), "float: expected single, double or double-with-float-matrices, found `half`"),
        (entry("profile = \"cpp\"\nvariant = \"new\"\nfloat = \"double-with-float-matrices\"\nspeed = 1"), "implementations.toml:7: unknown field `speed`"),
        (entry("profile = \"cpp\"\nvariant = \"new\"\nfloat = \"single\""), "float: the cpp profile implies `double-with-float-matrices`"),
        (entry("profile = \"clean\"\nvariant = \"new\"\ncolumns = [\"time\", \"north\"]"), "columns: the clean profile keeps time, north, east, depth, roll, pitch, heading, v_north, v_east, v_down, current_north, current_east, bias_p, bias_q, bias_r; a program that does not write them cannot be judged against it (missing: east, depth,"),
        (entry("profile = \"cpp\"\nvariant = \"new\"").repeat(2), "implementation 2 (`x`): declared twice"),
        ("[[implementation]]\nname = \"x\"\ncommand = []\nprofile = \"cpp\"\nvariant = \"new\"\n".to_string(), "command: expected the program and its arguments"),
    ] {
        let file = dir.path().join("implementations.toml");
        std::fs::write(&file, &text_of_file).unwrap();
        let out = sans_with(&file, &["run", "--impl", "exec:x", "--mission", m, "--out", "never.csv"]);
        assert_eq!(out.status.code(), Some(2), "{text_of_file}");
        let said = text(&out);
        assert!(said.contains(&file.display().to_string()) && said.contains(expected), "expected `{expected}`:\n{said}");
        assert!(!Path::new("never.csv").exists());
    }
    // No declarations at all, in a folder without implementations.toml.
    let empty = tempfile::tempdir().unwrap();
    let out = sans()
        .current_dir(empty.path())
        .args([
            "run",
            "--impl",
            "exec:x",
            "--mission",
            m,
            "--out",
            "never.csv",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out).contains("no implementations.toml in the current folder"),
        "{}",
        text(&out)
    );
}

fn installed(tool: &str) -> bool {
    std::process::Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Every value of two state CSVs, parsed: equal bit for bit (NaN equal to NaN).
fn same_bits(a: &Path, b: &Path) -> Result<usize, String> {
    let read = |p: &Path| sans_oracle::io::states::read_states(p).map_err(|e| e.to_string());
    let (a, b) = (read(a)?, read(b)?);
    if a.len() != b.len() {
        return Err(format!("{} rows vs {}", a.len(), b.len()));
    }
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        let bits = |r: &sans_oracle::io::states::StateRow| {
            r.values
                .map(|v| v.map(|v| if v.is_nan() { u64::MAX } else { v.to_bits() }))
        };
        if bits(x) != bits(y) || x.step != y.step {
            return Err(format!("row {}: {x:?} vs {y:?}", k + 1));
        }
    }
    Ok(a.len())
}

#[test]
fn the_executed_cpp_original_as_an_outside_implementation_is_cpp_new_bit_for_bit() {
    if !installed("g++") {
        common::skip_or_fail_in_ci(
            "g++ not installed; the executed C++ original needs it (.ci/run installs it)",
        );
        return;
    }
    let file = root().join("tools/outside/implementations.toml");
    let dir = tempfile::tempdir().unwrap();
    let mission = a_mission();
    for (outside, port) in [
        ("exec:cpp-original", "cpp-new"),
        ("exec:cpp-original-old", "cpp-old"),
    ] {
        for gains in ["", "k1=0.6,k2=0.3,k3=0.2,k4=0.9"] {
            let (a, b) = (dir.path().join("outside.csv"), dir.path().join("port.csv"));
            let run = |id: &str, out: &Path| {
                sans_with(
                    &file,
                    &[
                        "run",
                        "--quiet",
                        "--impl",
                        id,
                        "--mission",
                        mission.to_str().unwrap(),
                        "--gains",
                        gains,
                        "--out",
                        out.to_str().unwrap(),
                    ],
                )
            };
            let (x, y) = (run(outside, &a), run(port, &b));
            assert!(
                x.status.success() && y.status.success(),
                "{}\n{}",
                text(&x),
                text(&y)
            );
            let rows = same_bits(&a, &b)
                .unwrap_or_else(|e| panic!("{outside} vs {port} with `{gains}`: {e}"));
            assert!(rows > 1);
        }
    }
}

/// Whether the processes with this marker in their command line are gone within 10 s (a
/// killed process leaves /proc a moment after the signal).
fn gone(marker: &str) -> bool {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while alive(marker) {
        if std::time::Instant::now() > deadline {
            return false;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    true
}

/// Whether a process with this command line (a marker argument) is still alive.
fn alive(marker: &str) -> bool {
    std::fs::read_dir("/proc")
        .into_iter()
        .flatten()
        .flatten()
        .any(|e| {
            std::fs::read(e.path().join("cmdline"))
                .is_ok_and(|c| String::from_utf8_lossy(&c).contains(marker))
        })
}

/// Issue 45: a grandchild that leaves its program's process group and session (`setsid`) is
/// stopped with the command all the same (`sans` adopts the orphans of its programs), in
/// `run` and in `check`.
#[cfg(target_os = "linux")]
#[test]
fn a_grandchild_in_a_session_of_its_own_ends_with_the_command() {
    if !installed("setsid") {
        eprintln!("SKIPPED: `setsid` is not installed here");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for command in ["run", "check"] {
        let marker = format!("303.{}.{}", std::process::id(), command.len());
        let script = format!("setsid sleep {marker} > /dev/null 2>&1 < /dev/null &\n{CLEAN_COPY}");
        let file = declare(dir.path(), &[("away", &script, "clean", "new", "double")]);
        let mission = a_mission();
        let args: Vec<String> = match command {
            "run" => ["run", "--quiet", "--impl", "exec:away", "--mission"]
                .map(String::from)
                .into_iter()
                .chain([mission.to_str().unwrap().to_string(), "--out".into()])
                .chain([dir.path().join("s.csv").to_str().unwrap().to_string()])
                .collect(),
            _ => {
                let (fewest, _) = common::fixture_with_fewest_gain_sets();
                let fixtures = fewest.parent().unwrap();
                ["check", "--no-plots", "--impl", "exec:away", "--fixtures"]
                    .map(String::from)
                    .into_iter()
                    .chain([fixtures.to_str().unwrap().to_string(), "--report".into()])
                    .chain([dir.path().join("report").to_str().unwrap().to_string()])
                    .collect()
            }
        };
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = sans_with(&file, &args);
        assert_eq!(out.status.code(), Some(0), "{command}: {}", text(&out));
        assert!(
            gone(&marker),
            "{command}: the `setsid` grandchild outlived the command"
        );
    }
}

/// Issue 31: a program that hangs ends at its time limit with everything it started; one that
/// exits 0 leaving a child holding its output is not waited for; a wrong row count is refused
/// by `run`; nothing is left behind on any path.
#[cfg(target_os = "linux")]
#[test]
fn an_outside_program_runs_under_limits_and_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    // Each sleep's own argument tells it apart in /proc.
    let (hanging, leftover) = (
        format!("300.{}", std::process::id()),
        format!("301.{}", std::process::id()),
    );
    let hang = format!("sleep {hanging}\n");
    let leave = format!("sleep {leftover} &\n{CLEAN_COPY}");
    let short = "\"$SANS\" run --quiet --impl ref-new:clean --mission \"$1\" --out \"$3.x\" && head -n 100 \"$3.x\" > \"$3\"\n";
    let file = declare(
        dir.path(),
        &[
            ("hang", &hang, "clean", "new", "double"),
            ("leave", &leave, "clean", "new", "double"),
            ("short", short, "clean", "new", "double"),
        ],
    );
    let mission = a_mission();
    let m = mission.to_str().unwrap();
    let out = dir.path().join("states.csv");
    std::fs::write(&out, "precious").unwrap();
    // The scratch folders go to a temporary folder of this test's own (other tests run
    // outside programs beside it).
    let scratch = tempfile::tempdir().unwrap();
    let sans_with = |file: &Path, args: &[&str]| {
        sans()
            .env("TMPDIR", scratch.path())
            .arg("--implementations")
            .arg(file)
            .args(args)
            .env("SANS", env!("CARGO_BIN_EXE_sans"))
            .output()
            .unwrap()
    };
    let started = std::time::Instant::now();
    let hung = sans_with(
        &file,
        &[
            "--exec-timeout",
            "1.5",
            "run",
            "--impl",
            "exec:hang",
            "--mission",
            m,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let took = started.elapsed();
    assert_eq!(hung.status.code(), Some(2), "{}", text(&hung));
    assert!(
        text(&hung).contains("did not finish within 1.5 s")
            && took < std::time::Duration::from_secs(60),
        "{took:?}: {}",
        text(&hung)
    );
    assert!(gone(&hanging), "the hanging program was stopped");
    let started = std::time::Instant::now();
    let left = sans_with(
        &file,
        &[
            "run",
            "--quiet",
            "--impl",
            "exec:leave",
            "--mission",
            m,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(left.status.code(), Some(0), "{}", text(&left));
    assert!(
        started.elapsed() < std::time::Duration::from_secs(60),
        "not waiting for the child holding stderr"
    );
    assert!(gone(&leftover), "the child it left was stopped");
    std::fs::write(&out, "precious").unwrap();
    let rows = sans_with(
        &file,
        &[
            "run",
            "--impl",
            "exec:short",
            "--mission",
            m,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(rows.status.code(), Some(1), "{}", text(&rows));
    assert!(
        text(&rows).contains("gave 99 rows for the") && text(&rows).contains("nothing written"),
        "{}",
        text(&rows)
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    for bad in ["0", "-1", "nan", "1e9"] {
        let refused = sans_with(
            &file,
            &[
                "--exec-timeout",
                bad,
                "run",
                "--impl",
                "exec:hang",
                "--mission",
                m,
                "--out",
                out.to_str().unwrap(),
            ],
        );
        assert_eq!(refused.status.code(), Some(2), "{bad}: {}", text(&refused));
        assert!(
            text(&refused).contains("--exec-timeout"),
            "{}",
            text(&refused)
        );
    }
    let mut declared = std::fs::read_to_string(&file).unwrap();
    declared = declared.replacen(
        "float = \"double\"\n",
        "float = \"double\"\ntimeout_s = -3\n",
        1,
    );
    std::fs::write(&file, declared).unwrap();
    let refused = sans_with(
        &file,
        &[
            "run",
            "--impl",
            "exec:leave",
            "--mission",
            m,
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(
        refused.status.code() == Some(2)
            && text(&refused).contains("timeout_s: expected seconds above 0"),
        "{}",
        text(&refused)
    );
    let left: Vec<_> = std::fs::read_dir(scratch.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(left.is_empty(), "no scratch folder left: {left:?}");
}

/// SIGTERM, SIGINT or SIGHUP while an outside program runs: the program and its scratch
/// folder go, the staged outputs too, and `sans` exits 128 + the signal.
#[cfg(target_os = "linux")]
#[test]
fn an_interrupted_command_stops_its_programs_and_removes_what_it_staged() {
    let dir = tempfile::tempdir().unwrap();
    let marker = format!("302.{}", std::process::id());
    let file = declare(
        dir.path(),
        &[(
            "hang",
            &format!("sleep {marker}\n"),
            "clean",
            "new",
            "double",
        )],
    );
    let fixtures = common::fixture_dir();
    let report = dir.path().join("report");
    for (signal, code) in [("TERM", 143), ("INT", 130), ("HUP", 129)] {
        let mut child = sans()
            .arg("--implementations")
            .arg(&file)
            .args([
                "check",
                "--no-plots",
                "--impl",
                "exec:hang",
                "--fixtures",
                fixtures.to_str().unwrap(),
                "--report",
                report.to_str().unwrap(),
            ])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        while !alive(&marker) {
            assert!(
                std::time::Instant::now() < deadline,
                "the program never started"
            );
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let staged = || {
            std::fs::read_dir(dir.path())
                .unwrap()
                .flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with(".sans-tmp-"))
                .count()
        };
        assert_eq!(staged(), 1, "the report is being staged");
        assert!(std::process::Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap()
            .success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{signal}");
        assert_eq!(staged(), 0, "SIG{signal}: the staged report was removed");
        assert!(gone(&marker), "SIG{signal}: the program was stopped");
        assert!(!report.exists());
    }
}
