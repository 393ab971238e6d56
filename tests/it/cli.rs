//! The `sans` command line: contracts of docs/DESIGN.md and the issues, and clear errors with a
//! non-zero exit and no clobbered output for every kind of bad input.

use crate::common;

use common::{originals, sans};
use std::path::{Path, PathBuf};

fn run_sans(args: &[&str]) -> (i32, String, String) {
    let out = sans().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn simulate_then_run_every_filter() {
    let dir = tempfile::tempdir().unwrap();
    let mission = dir.path().join("m.csv");
    let (code, _, err) = run_sans(&[
        "simulate",
        "--generator",
        "sim-lisp",
        "--current-east",
        "5.0",
        "--noise",
        "thesis",
        "--seed",
        "3",
        "--out",
        p(&mission),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&mission).unwrap().starts_with(
        "time,ax,ay,az,p,q,r,heading,water_speed,north,east,depth,roll,pitch,yaw,gps_fix\n"
    ));
    for id in ["lisp-new", "lisp-old", "cpp-new", "cpp-old"] {
        let out = dir.path().join(format!("{id}.csv"));
        let (code, _, err) = run_sans(&[
            "run",
            "--impl",
            id,
            "--mission",
            p(&mission),
            "--out",
            p(&out),
        ]);
        assert_eq!(code, 0, "{id}: {err}");
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(text.starts_with("time,north,east,depth,roll,pitch,heading,v_north,v_east,v_down,current_north,current_east,bias_p,bias_q,bias_r,step\n"));
        assert!(text.lines().count() > 3000);
    }
}

#[test]
fn run_writes_the_originals_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let mission = originals().join("traject.dat");
    let (est, states) = (dir.path().join("estimate.dat"), dir.path().join("s.csv"));
    let (code, _, err) = run_sans(&[
        "run",
        "--impl",
        "lisp-new",
        "--mission",
        p(&mission),
        "--gains",
        "k1=0.6,k2=0.6,k3=0.5,k4=0.7,kb=0",
        "--out",
        p(&states),
        "--estimate",
        p(&est),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read(&est).unwrap(),
        std::fs::read(originals().join("lisp-new/estimate.dat")).unwrap()
    );
    let script = dir.path().join("postScrp");
    let (code, stdout, err) = run_sans(&[
        "run",
        "--impl",
        "cpp-new",
        "--mission",
        p(&mission),
        "--gains",
        "k1=1,k2=1,k3=0.5,k4=0.7",
        "--out",
        p(&states),
        "--script",
        p(&script),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read(&script).unwrap(),
        std::fs::read(originals().join("cpp-new/postScrp")).unwrap()
    );
    assert_eq!(
        stdout.as_bytes(),
        std::fs::read(originals().join("cpp-new/stdout.txt")).unwrap()
    );
    assert!(
        err.contains("C9"),
        "the read past the end is reported: {err}"
    );
}

#[test]
fn bad_arguments_fail_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let mission = originals().join("traject.dat");
    let out = dir.path().join("s.csv");
    let cases: Vec<(Vec<&str>, i32, &str)> = vec![
        (vec!["simulate", "--noise", "loud", "--out", p(&out)], 2, "invalid value 'loud'"),
        (vec!["simulate", "--current-north", "x", "--out", "a.dat"], 2, "--current-north: expected a current"),
        (vec!["simulate", "--generator", "sim-x", "--out", "a.dat"], 2, "invalid value 'sim-x' for '--generator <GENERATOR>'\n  [possible values: sim-lisp, sim-ref]"),
        (vec!["simulate", "--generator", "sim-ref", "--clock", "sundial", "--out", "a.dat"], 2, "[possible values: exact, lisp]"),
        (vec!["run", "--impl", "ref-new", "--profile", "fortran", "--mission", p(&mission), "--out", p(&out)], 2, "[possible values: lisp, cpp, clean]"),
        (vec!["ladder", "--mission", p(&mission), "--variant", "mid"], 2, "invalid value 'mid' for '--variant <VARIANT>'\n  [possible values: new, old]"),
        (vec!["sweep", "--impls", "lisp-new", "--generator", "sim-x", "--out", "-"], 2, "[possible values: sim-lisp, sim-ref]"),
        (vec!["simulate", "--out", "a.txt"], 2, "expected a `.dat` or `.csv`"),
        (vec!["run", "--impl", "fortran", "--mission", p(&mission), "--out", p(&out)], 2, "unknown implementation `fortran`"),
        (vec!["run", "--impl", "cpp-new", "--mission", p(&mission), "--gains", "kb=1", "--out", p(&out)], 2, "cpp-new has no gain `kb`"),
        (vec!["run", "--impl", "lisp-new", "--mission", p(&mission), "--gains", "k1=99", "--out", p(&out)], 2, "out of range"),
        (vec!["run", "--impl", "lisp-new", "--mission", p(&mission), "--gains", "k7=1", "--out", p(&out)], 2, "unknown gain `k7`"),
        (vec!["run", "--impl", "cpp-new", "--mission", p(&mission), "--estimate", "e.dat", "--out", p(&out)], 2, "only the LISP"),
        (vec!["run", "--impl", "lisp-new", "--mission", "nowhere.dat", "--out", p(&out)], 2, "nowhere.dat: cannot read"),
        (vec!["run", "--impl", "lisp-new"], 2, "--mission"),
    ];
    for (args, expected_code, message) in cases {
        let (code, _, err) = run_sans(&args);
        assert_eq!(code, expected_code, "{args:?}: {err}");
        assert!(
            err.contains(message),
            "{args:?}: expected `{message}` in: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!out.exists());
}

#[test]
fn bad_mission_files_name_file_line_and_field_and_never_clobber() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(originals().join("traject.dat")).unwrap();
    let out = dir.path().join("s.csv");
    std::fs::write(&out, "precious").unwrap();
    let mut lines: Vec<String> = good.lines().map(str::to_string).collect();
    lines[4] = lines[4].replacen("1.9683", "1.9683e", 1);
    let cases = [
        (
            "non-numeric",
            lines.join("\n") + "\n",
            ":5: field `ax`: expected a number, found `1.9683e`",
        ),
        (
            "nan",
            good.replacen("2.7 ", "nan ", 1),
            ":2: field `ax`: expected a finite number",
        ),
        (
            "count",
            good.replacen("0.3   0.080000006", "0.3", 1),
            ":2: expected 16 fields, found 15",
        ),
        (
            "gps",
            good.replacen("   0   1 \n", "   0   7 \n", 1),
            ":1: field `gps_fix`: expected 0 or 1, found `7`",
        ),
        (
            "backwards",
            good.replacen("\n0.2 ", "\n0.05 ", 1),
            ":3: field `time`: time goes backwards",
        ),
        ("empty", String::new(), "empty mission"),
        (
            "truncated",
            good[..good.len() - 40].to_string(),
            ":3000: truncated last line",
        ),
    ];
    for (name, text, message) in cases {
        let path = dir.path().join(format!("{name}.dat"));
        std::fs::write(&path, text).unwrap();
        for id in ["lisp-new", "cpp-new"] {
            let (code, _, err) =
                run_sans(&["run", "--impl", id, "--mission", p(&path), "--out", p(&out)]);
            assert_eq!(code, 2, "{name}: {err}");
            assert!(
                err.contains(&format!("{name}.dat")) && err.contains(message),
                "{name}: expected `{message}` in: {err}"
            );
        }
    }
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "precious",
        "a failed run leaves the output alone"
    );
}

#[test]
fn bad_trajectory_files_fail_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let t = dir.path().join("t.csv");
    std::fs::write(
        &t,
        "time,speed,heading_rate,depth,roll_rate\n0,3,0,0,0\n5,3,zero,0,0\n10,,,,\n",
    )
    .unwrap();
    let (code, _, err) = run_sans(&[
        "simulate",
        "--trajectory",
        p(&t),
        "--out",
        p(&dir.path().join("m.dat")),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("t.csv:3: field `heading_rate`: expected a finite number, found `zero`"),
        "{err}"
    );
    assert!(!dir.path().join("m.dat").exists());
}

#[test]
fn a_custom_trajectory_runs_through_simulate() {
    let dir = tempfile::tempdir().unwrap();
    let t = dir.path().join("t.csv");
    std::fs::write(
        &t,
        "time,speed,heading_rate,depth,roll_rate\n0,2,0,0,0\n5,2,0.05,0,0\n10,,,,\n",
    )
    .unwrap();
    let m = dir.path().join("m.dat");
    let (code, _, err) = run_sans(&[
        "simulate",
        "--trajectory",
        p(&t),
        "--current-north",
        "-0.5",
        "--out",
        p(&m),
    ]);
    assert_eq!(code, 0, "{err}");
    let mission = sans_oracle::io::mission::read_mission(&m).unwrap();
    assert_eq!(mission.records.len(), 100);
}

#[test]
fn lisp_complex_asin_stops_the_run_with_a_typed_event() {
    // QUIRK(L8): ax beyond g makes `(asin (/ ax *gravity*))` complex in Lisp.
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(originals().join("traject.dat")).unwrap();
    let path = dir.path().join("steep.dat");
    std::fs::write(&path, good.replacen("\n0.2   2.4299998", "\n0.2   40.0", 1)).unwrap();
    let out = dir.path().join("s.csv");
    let (code, _, err) = run_sans(&[
        "run",
        "--impl",
        "lisp-new",
        "--mission",
        p(&path),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains(&format!("record 3 ({}:3), t = 0.2", path.display()))
            && err.contains("asin of ax/g = 1.241"),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn sim_ref_with_a_noise_model_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.csv");
    let model = common::root().join("examples/noise-model.toml");
    let (code, _, err) = run_sans(&[
        "simulate",
        "--generator",
        "sim-ref",
        "--noise-model",
        p(&model),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let m = sans_oracle::io::mission::read_mission(&out).unwrap();
    assert_eq!(m.records.len(), 3000);
    let fixes = m.records.iter().filter(|r| r.gps_fix()).count();
    assert!(fixes > 40 && fixes < 91, "20 % dropouts: {fixes} fixes");
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[ax]\ngaussian = -1\n").unwrap();
    let (code, _, err) = run_sans(&[
        "simulate",
        "--generator",
        "sim-ref",
        "--noise-model",
        p(&bad),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("bad.toml: ax.gaussian: expected a value in [0, 1e6], found -1"),
        "{err}"
    );
    std::fs::write(&bad, "[ax]\ngausian = 1\n").unwrap();
    let (code, _, err) = run_sans(&[
        "simulate",
        "--generator",
        "sim-ref",
        "--noise-model",
        p(&bad),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("not a valid noise model"), "{err}");
    let (code, _, err) = run_sans(&[
        "simulate",
        "--generator",
        "sim-lisp",
        "--noise-model",
        p(&model),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("apply only to --generator sim-ref"), "{err}");
}

/// The thesis mission with a nose-up specific force beyond g at record `k` (0-based): the
/// LISP stops there (L8), the C++ takes asin of it as NaN (C8).
fn steep_mission(dir: &Path, k: usize) -> std::path::PathBuf {
    let text = std::fs::read_to_string(originals().join("traject.dat")).unwrap();
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i != k {
                return l.to_string();
            }
            let mut t: Vec<&str> = l.split_whitespace().collect();
            t[1] = "40.0";
            t.join("   ")
        })
        .collect();
    let path = dir.join("steep.dat");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    path
}

#[test]
fn failed_runs_write_nothing_and_outputs_never_overwrite_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let mission = steep_mission(dir.path(), 1500);
    let out = dir.path().join("out.csv");
    std::fs::write(&out, "precious").unwrap();
    // NaN states (C8): an error naming implementation, 1-based record, file:line and column.
    let (code, _, err) = run_sans(&[
        "run",
        "--impl",
        "cpp-new",
        "--mission",
        p(&mission),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("cpp-new: state column `")
            && err.contains(&format!("record 1501 ({}:1501)", mission.display()))
            && err.contains("nothing written"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    // A LISP stop (L8): 1-based, with the mission's file and line.
    let (code, _, err) = run_sans(&[
        "run",
        "--impl",
        "lisp-new",
        "--mission",
        p(&mission),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains(&format!(
            "lisp-new stopped at record 1501 ({}:1501)",
            mission.display()
        )),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    // An unwritable second output: the first is not replaced either.
    let good = originals().join("traject.dat");
    let (code, _, err) = run_sans(&[
        "run",
        "--impl",
        "cpp-new",
        "--mission",
        p(&good),
        "--out",
        p(&out),
        "--script",
        p(&dir.path().join("no/such/dir/postScrp")),
    ]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "precious",
        "all outputs or none"
    );
    // An output naming an input, through another spelling of the path, is refused up front.
    let copy = dir.path().join("m.dat");
    std::fs::copy(&good, &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    let same = dir.path().join(".").join("m.dat");
    for args in [
        vec![
            "run",
            "--impl",
            "lisp-new",
            "--mission",
            p(&copy),
            "--out",
            p(&same),
        ],
        vec![
            "run",
            "--impl",
            "lisp-new",
            "--mission",
            p(&copy),
            "--out",
            p(&out),
            "--estimate",
            p(&same),
        ],
        vec![
            "run",
            "--impl",
            "cpp-new",
            "--mission",
            p(&copy),
            "--out",
            p(&out),
            "--script",
            p(&out),
        ],
    ] {
        let (code, _, err) = run_sans(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("refusing to overwrite an input")
                || err.contains("each output needs its own file"),
            "{err}"
        );
        assert_eq!(std::fs::read(&copy).unwrap(), before);
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
    }
    let trajectory = dir.path().join("t.csv");
    std::fs::write(
        &trajectory,
        "time,speed,heading_rate,depth,roll_rate\n0,2,0,0,0\n10,,,,\n",
    )
    .unwrap();
    let (code, _, err) = run_sans(&[
        "simulate",
        "--trajectory",
        p(&trajectory),
        "--out",
        p(&dir.path().join("./t.csv")),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--out") && err.contains("--trajectory"),
        "{err}"
    );
}

#[test]
fn limits_are_checked_up_front_and_named() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.csv");
    let model = dir.path().join("noise.toml");
    std::fs::write(&model, "seed = 1\n[ax]\nuniform = 1e308\n").unwrap();
    let (code, _, err) = run_sans(&[
        "simulate",
        "--generator",
        "sim-ref",
        "--noise-model",
        p(&model),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("ax.uniform: expected a value in [0, 1e6], found 1e308"),
        "{err}"
    );
    let trajectory = dir.path().join("t.csv");
    for (text, expected) in [
        (
            "time,speed,heading_rate,depth,roll_rate\n0,2,0,0,0\n1e9,,,,\n",
            "t.csv:3: field `time`: 1000000000 s is beyond the longest mission, 1000000 s",
        ),
        (
            "time,speed,heading_rate,depth,roll_rate\n0,1e39,0,0,0\n10,,,,\n",
            "t.csv:2: field `speed`: 1e39 is beyond the single-float range",
        ),
    ] {
        std::fs::write(&trajectory, text).unwrap();
        for generator in ["sim-lisp", "sim-ref"] {
            let (code, _, err) = run_sans(&[
                "simulate",
                "--generator",
                generator,
                "--trajectory",
                p(&trajectory),
                "--out",
                p(&out),
            ]);
            assert_eq!(code, 2, "{generator}: {err}");
            assert!(
                err.contains(expected),
                "{generator}: expected `{expected}` in {err}"
            );
            assert!(!out.exists(), "nothing written");
        }
    }
}

#[test]
fn run_out_dash_writes_the_states_to_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let mission = originals().join("traject.dat");
    let file = dir.path().join("s.csv");
    let (code, _, err) = run_sans(&[
        "run",
        "--impl",
        "cpp-new",
        "--mission",
        p(&mission),
        "--out",
        p(&file),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, stdout, err) = run_sans(&[
        "run",
        "--impl",
        "cpp-new",
        "--mission",
        p(&mission),
        "--out",
        "-",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        stdout,
        std::fs::read_to_string(&file).unwrap(),
        "the same states, on standard output"
    );
    assert!(
        err.contains("Total fixes: 3000"),
        "the C++'s console output goes to standard error: {err}"
    );
    assert!(!Path::new("-").exists(), "no file named `-`");
}

#[test]
fn help_documents_the_exit_codes() {
    let (code, stdout, _) = run_sans(&["--help"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("Exit codes: 0")
            && stdout.contains("1 a disagreement")
            && stdout.contains("2 bad input"),
        "{stdout}"
    );
}

#[test]
fn a_lisp_division_by_zero_is_named_as_such() {
    // QUIRK(L14): two fixes with no time between them: `gps-reset` divides by zero. A mission
    // file cannot hold them (its reader refuses a repeated time), so the mission is built here.
    let text = std::fs::read_to_string(originals().join("traject.dat")).unwrap();
    let mut mission = sans_oracle::io::mission::read_mission_from(
        std::path::Path::new("traject.dat"),
        text.as_bytes(),
    )
    .unwrap();
    for k in [20, 21] {
        let mut wide = mission.records[k].wide;
        wide[sans_oracle::io::mission::field::TIME] = 2.0;
        wide[sans_oracle::io::mission::field::GPS_FIX] = 1.0;
        mission.records[k] = sans_oracle::io::mission::MissionRecord::from_wide(wide);
    }
    let run = sans_oracle::registry::lookup("lisp-new")
        .unwrap()
        .run(
            &mission,
            &Default::default(),
            sans_oracle::implementations::RunOptions::default(),
        )
        .unwrap();
    let message = run.failure.expect("the LISP stops").message;
    assert!(
        message.contains("L14") && !message.contains("complex arithmetic"),
        "{message}"
    );
}

#[test]
fn a_repeated_time_in_a_mission_file_is_refused_at_its_line() {
    // Issue 45: a filter cannot step by 0 s, and the ports would each do something else
    // (the LISP divides by zero at a fix, L14): one meaning, a refusal naming file, line, field.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(originals().join("traject.dat")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut t: Vec<String> = lines[21].split_whitespace().map(str::to_string).collect();
    t[0] = lines[20].split_whitespace().next().unwrap().to_string();
    lines[21] = t.join("   ");
    let path = dir.path().join("twice.dat");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    for impl_id in ["lisp-new", "cpp-new", "ref-new:clean"] {
        let out = dir.path().join("s.csv");
        let (code, _, err) = run_sans(&[
            "run",
            "--impl",
            impl_id,
            "--mission",
            p(&path),
            "--out",
            p(&out),
        ]);
        assert_eq!(code, 2, "{impl_id}: {err}");
        assert!(
            err.contains("twice.dat:22: field `time`") && err.contains("does not advance"),
            "{impl_id}: {err}"
        );
        assert!(!out.exists(), "{impl_id}: nothing written");
    }
}

#[test]
fn run_says_how_accurate_it_was_unless_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let mission = originals().join("traject.dat");
    let out = dir.path().join("s.csv");
    let (code, _, err) = run_sans(&[
        "run",
        "--impl",
        "lisp-new",
        "--mission",
        p(&mission),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("accuracy against the mission's position fields, submerged: rms "))
        .unwrap_or_else(|| panic!("{err}"));
    assert_eq!(
        line.matches(" s)").count(),
        3,
        "the thesis mission's three surfacings: {line}"
    );
    let (code, _, err) = run_sans(&[
        "run",
        "--impl",
        "lisp-new",
        "--mission",
        p(&mission),
        "--out",
        p(&out),
        "--quiet",
    ]);
    assert_eq!(code, 0);
    assert!(!err.contains("accuracy"), "{err}");
}

#[test]
fn a_killed_runs_temporaries_are_removed_by_the_next_run_and_by_clean() {
    let dir = tempfile::tempdir().unwrap();
    let hour_ago = std::time::SystemTime::now() - std::time::Duration::from_secs(3700);
    let leftover = |name: &str, old: bool| {
        let path = dir.path().join(name);
        std::fs::write(&path, "half a state file").unwrap();
        if old {
            std::fs::File::options()
                .write(true)
                .open(&path)
                .unwrap()
                .set_modified(hour_ago)
                .unwrap();
        }
        path
    };
    let (old, young) = (
        leftover(".sans-tmp-killed", true),
        leftover(".sans-tmp-running", false),
    );
    let out = dir.path().join("s.csv");
    let mission = originals().join("traject.dat");
    let (code, _, err) = run_sans(&[
        "run",
        "--impl",
        "cpp-new",
        "--mission",
        p(&mission),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        !old.exists() && young.exists(),
        "the run removes only the temporaries older than an hour"
    );

    let (code, text, err) = run_sans(&["clean", p(dir.path())]);
    assert_eq!(code, 0, "{err}");
    assert!(
        young.exists() && text.contains("0 temporaries removed"),
        "{text}"
    );
    let (code, text, err) = run_sans(&["clean", "--min-age", "0", p(dir.path())]);
    assert_eq!(code, 0, "{err}");
    assert!(
        !young.exists() && out.exists(),
        "every temporary removed, nothing else"
    );
    assert!(
        text.contains(&format!("removed {}", young.display()))
            && text.contains("1 temporaries removed (17 bytes)"),
        "{text}"
    );

    let missing = dir.path().join("nowhere");
    let (code, _, err) = run_sans(&["clean", p(&missing)]);
    assert_eq!(code, 2);
    assert!(err.contains("nowhere: not a folder"), "{err}");
}

/// `check`'s tables fit the terminal (`COLUMNS`): columns as wide as their widest entry, the
/// prose and each row's divergence wrapped below it; `check.txt` keeps every row on one line.
#[test]
fn check_tables_wrap_to_the_terminal_and_the_report_does_not() {
    let (_, manifest) = common::fixture_with_fewest_gain_sets();
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("report");
    let fixtures = common::fixture_dir();
    let out = sans()
        .args([
            "check",
            "--no-plots",
            "--fixture",
            &manifest.name,
            "--fixtures",
            p(&fixtures),
            "--report",
            p(&report),
        ])
        .env("COLUMNS", "72")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    let longest = stdout.lines().map(|l| l.chars().count()).max().unwrap();
    let pairs = (1 + manifest.gains.len()) * sans_oracle::registry::must_agree_pairs().len();
    assert_eq!(
        stdout
            .lines()
            .filter(|l| l.starts_with(&manifest.name) && l.contains("agree"))
            .count(),
        pairs,
        "one row a pair:\n{stdout}"
    );
    // The widest unbreakable row is the columns themselves; nothing else goes past 72.
    let columns = stdout
        .lines()
        .find(|l| l.starts_with("fixture"))
        .unwrap()
        .chars()
        .count();
    assert!(
        longest <= columns.max(72),
        "{longest} > {columns}:\n{stdout}"
    );
    assert!(
        stdout.lines().any(|l| l.trim() == "first divergence"),
        "the header's tail wrapped below it:\n{stdout}"
    );
    let text = std::fs::read_to_string(report.join("check.txt")).unwrap();
    assert!(
        text.lines()
            .any(|l| l.starts_with("fixture") && l.ends_with("first divergence")),
        "{text}"
    );
    assert!(
        text.lines()
            .any(|l| l.starts_with("worst/tol") && l.ends_with("TOLERANCES.md)")),
        "{text}"
    );
}

/// A `run` hands its rows to the writer a block at a time while it runs: over several blocks
/// the file is exactly the states of the run in process, and a run that fails after blocks
/// were written leaves the old output as it was and no temporary file behind.
#[test]
fn long_runs_stream_their_states_in_order_and_a_late_failure_writes_nothing() {
    use sans_oracle::implementations::RunOptions;
    use sans_oracle::io::gains::GainOverrides;
    use sans_oracle::io::mission::{level_record, write_records, Format, Mission};
    let dir = tempfile::tempdir().unwrap();
    let records = 2 * sans_oracle::io::states::ROWS_PER_BLOCK + 7_000;
    let write = |mission: &Mission, name: &str| {
        let path = dir.path().join(name);
        let mut text = vec![];
        write_records(Format::Dat, &mission.records, &mut text).unwrap();
        std::fs::write(&path, text).unwrap();
        path
    };
    // A fix period every 300 s, records every 0.1 s.
    let good = Mission::from_fn(records, |k| level_record(k as f64 * 0.1, k % 3000 < 20));
    let path = write(&good, "long.dat");
    let mission = sans_oracle::io::mission::read_mission(&path).unwrap();
    let out = dir.path().join("out.csv");
    for id in ["lisp-new", "cpp-old"] {
        let (code, _, err) = run_sans(&[
            "run",
            "--quiet",
            "--impl",
            id,
            "--mission",
            p(&path),
            "--out",
            p(&out),
        ]);
        assert_eq!(code, 0, "{id}: {err}");
        let run = sans_oracle::registry::lookup(id)
            .unwrap()
            .run(&mission, &GainOverrides::default(), RunOptions::default())
            .unwrap();
        assert!(
            run.states.rows.len() > 2 * sans_oracle::io::states::ROWS_PER_BLOCK,
            "{id}: several blocks"
        );
        let mut expected = vec![];
        sans_oracle::io::states::write_states(&run.states, &mut expected).unwrap();
        assert!(
            std::fs::read(&out).unwrap() == expected,
            "{id}: the streamed file is the run's states"
        );
    }
    // An output folder that is not there: the writer fails at once, the run's own verdict
    // would come first, and the error names the folder.
    let missing = dir.path().join("no-such-folder/out.csv");
    let (code, _, err) = run_sans(&[
        "run",
        "--quiet",
        "--impl",
        "cpp-new",
        "--mission",
        p(&path),
        "--out",
        p(&missing),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains(&format!(
            "cannot create a temporary file in {}",
            missing.parent().unwrap().display()
        )),
        "{err}"
    );
    // Beyond g nose-up two blocks in: the LISP stops (L8), the C++ goes NaN (C8).
    let late = records - 100;
    let steep = Mission::from_fn(records, |k| {
        let mut w = level_record(k as f64 * 0.1, k % 3000 < 20);
        w[1] = if k == late { 40.0 } else { 0.0 };
        w
    });
    let path = write(&steep, "steep.dat");
    for id in ["lisp-new", "cpp-new"] {
        std::fs::write(&out, "precious").unwrap();
        let (code, _, err) = run_sans(&[
            "run",
            "--quiet",
            "--impl",
            id,
            "--mission",
            p(&path),
            "--out",
            p(&out),
        ]);
        assert_eq!(code, 1, "{id}: {err}");
        assert!(
            err.contains(&format!(
                "record {} ({}:{})",
                late + 1,
                path.display(),
                late + 1
            )) && err.contains("nothing written"),
            "{id}: {err}"
        );
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious", "{id}");
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .filter(|n| n.to_string_lossy().starts_with(".sans-tmp-"))
            .collect();
        assert!(left.is_empty(), "{id}: {left:?}");
    }
}

/// A mission read from a pipe (a named FIFO: `sans run --mission <(…)` and the like) is read
/// as the file is — by the streaming reader from the start, as the fast path reads only
/// regular files and looks before it opens —, and the states are the file's, byte for byte. Skipped, saying so, where
/// `mkfifo` is missing.
#[test]
fn a_mission_read_from_a_pipe_runs_as_from_its_file() {
    let dir = tempfile::tempdir().unwrap();
    let mission = originals().join("traject.dat");
    for id in ["cpp-new", "lisp-new"] {
        let fifo = dir.path().join(format!("{id}.dat"));
        match std::process::Command::new("mkfifo").arg(&fifo).status() {
            Ok(status) if status.success() => {}
            other => {
                eprintln!("SKIPPED a_mission_read_from_a_pipe_runs_as_from_its_file: mkfifo failed ({other:?})");
                return;
            }
        }
        let text = std::fs::read(&mission).unwrap();
        let writer = {
            let fifo = fifo.clone();
            // Opening a FIFO for writing waits for its reader: `sans run` below.
            std::thread::spawn(move || std::fs::write(fifo, text))
        };
        let (from_pipe, from_file) = (
            dir.path().join(format!("{id}-pipe.csv")),
            dir.path().join(format!("{id}-file.csv")),
        );
        // Under a deadline: a reader that opens the pipe twice waits for ever the second time
        // (the fast path once did, when its writer had finished before it).
        let mut child = sans()
            .args([
                "run",
                "--quiet",
                "--impl",
                id,
                "--mission",
                p(&fifo),
                "--out",
                p(&from_pipe),
            ])
            .spawn()
            .unwrap();
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break status;
            }
            if std::time::Instant::now() > deadline {
                child.kill().unwrap();
                panic!("{id}: `sans run` on a FIFO did not end within 60 s");
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        };
        assert!(status.success(), "{id}: {status}");
        writer.join().unwrap().unwrap();
        let (code, _, err) = run_sans(&[
            "run",
            "--quiet",
            "--impl",
            id,
            "--mission",
            p(&mission),
            "--out",
            p(&from_file),
        ]);
        assert_eq!(code, 0, "{id}: {err}");
        let (pipe, file) = (
            std::fs::read(&from_pipe).unwrap(),
            std::fs::read(&from_file).unwrap(),
        );
        assert!(
            pipe == file && file.len() > 1000,
            "{id}: the states from the pipe are not the file's"
        );
    }
}

/// Every leaf command of the tree (`sweep` is one and has one), with its words.
fn leaf_commands() -> Vec<(Vec<String>, clap::Command)> {
    fn walk(
        words: Vec<String>,
        command: &clap::Command,
        out: &mut Vec<(Vec<String>, clap::Command)>,
    ) {
        if command.get_arguments().any(|a| !a.is_global_set()) || !command.has_subcommands() {
            out.push((words.clone(), command.clone()));
        }
        for sub in command.get_subcommands() {
            walk(
                [words.clone(), vec![sub.get_name().to_string()]].concat(),
                sub,
                out,
            );
        }
    }
    let mut out = vec![];
    let root = <sans_oracle::cli::Cli as clap::CommandFactory>::command();
    for sub in root.get_subcommands().filter(|s| s.get_name() != "help") {
        walk(vec![sub.get_name().to_string()], sub, &mut out);
    }
    out
}

/// How an argument is named in messages and in the plan: `--long`, or a positional's name.
fn label(arg: &clap::Arg) -> String {
    arg.get_long()
        .map(|l| format!("--{l}"))
        .unwrap_or_else(|| arg.get_id().as_str().to_uppercase())
}

fn is_path(arg: &clap::Arg) -> bool {
    arg.get_value_parser().type_id() == clap::builder::ValueParser::path_buf().type_id()
}

/// A command line of `words` with every path argument given its own file under `dir` (or
/// the path `set` gives it) and every other required argument a value clap accepts.
fn command_line(
    words: &[String],
    command: &clap::Command,
    dir: &Path,
    set: &dyn Fn(&str) -> Option<PathBuf>,
) -> Vec<String> {
    let mut argv: Vec<String> = [
        "sans".to_string(),
        "--implementations".into(),
        p(&dir.join("implementations.toml")).into(),
    ]
    .into_iter()
    .chain(words.iter().cloned())
    .collect();
    for arg in command
        .get_arguments()
        .filter(|a| a.get_id() != "help" && a.get_id() != "version" && !a.is_global_set())
    {
        let value = if is_path(arg) {
            let path =
                set(&label(arg)).unwrap_or_else(|| dir.join(format!("{}.file", arg.get_id())));
            p(&path).to_string()
        } else if arg.is_required_set() {
            arg.get_possible_values()
                .first()
                .map(|v| v.get_name().to_string())
                .unwrap_or_else(|| "x".into())
        } else {
            continue;
        };
        match arg.get_long() {
            Some(long) => argv.extend([format!("--{long}"), value]),
            None => argv.push(value),
        }
    }
    argv
}

fn parse(argv: &[String]) -> sans_oracle::cli::Cli {
    <sans_oracle::cli::Cli as clap::Parser>::try_parse_from(argv)
        .unwrap_or_else(|e| panic!("{argv:?}: {e}"))
}

/// Issue 31: every path a command takes is declared in its plan, which refuses, for every
/// command, an output that names one of its inputs and a folder output pointed at a folder
/// of someone else's files, at a file or at the current folder — found from clap's command
/// tree, so a command or a path flag added later is covered or fails here.
#[test]
fn every_path_argument_of_every_command_goes_through_the_io_plan() {
    use sans_oracle::io::io_plan::Role;
    let dir = tempfile::tempdir().unwrap();
    let leaves = leaf_commands();
    assert!(
        leaves.iter().any(|(w, _)| w == &["sweep", "merge"]),
        "the walk reaches nested commands"
    );
    let mut tried = std::collections::BTreeMap::<String, usize>::new();
    for (words, command) in &leaves {
        let name = words.join(" ");
        let plan =
            sans_oracle::cli::io_plan(&parse(&command_line(words, command, dir.path(), &|_| None)));
        let flags = plan.flags();
        for arg in command.get_arguments().filter(|a| is_path(a)) {
            assert!(
                flags.contains(&label(arg).as_str()),
                "`sans {name}`: {} is not in the command's io plan ({flags:?})",
                label(arg)
            );
        }
        assert!(
            flags.contains(&"--implementations"),
            "`sans {name}`: the global --implementations"
        );
        let inputs: Vec<String> = plan
            .declared
            .iter()
            .filter(|d| d.role == Role::Input)
            .map(|d| d.flag.clone())
            .collect();
        for output in plan
            .declared
            .iter()
            .filter(|d| matches!(d.role, Role::Output | Role::OutputFolder(_)))
        {
            let arg_named = command.get_arguments().any(|a| label(a) == output.flag);
            // A derived output (the truth beside --manifest, FIXTURES/recorded/NAME) is the
            // flag's path only when given directly; the derived cases have their own tests.
            if !arg_named
                || !plan.declared.iter().any(|d| {
                    d.flag == output.flag
                        && d.path.ends_with(format!(
                            "{}.file",
                            output.flag.trim_start_matches("--").replace('-', "_")
                        ))
                })
            {
                continue;
            }
            *tried.entry(name.clone()).or_default() += 1;
            for input in &inputs {
                let target = plan
                    .declared
                    .iter()
                    .find(|d| &d.flag == input)
                    .unwrap()
                    .path
                    .clone();
                let argv = command_line(words, command, dir.path(), &|flag| {
                    (flag == output.flag).then(|| target.clone())
                });
                let e = sans_oracle::cli::io_plan(&parse(&argv))
                    .check()
                    .expect_err(&format!(
                        "`sans {name}`: {} = {input} accepted",
                        output.flag
                    ));
                assert!(
                    format!("{e:#}").contains("refusing to overwrite an input"),
                    "`sans {name}`: {e:#}"
                );
            }
            if let Role::OutputFolder(_) = output.role {
                let foreign = dir.path().join(format!("{}-foreign", words.join("-")));
                std::fs::create_dir_all(&foreign).unwrap();
                std::fs::write(foreign.join("thesis.tex"), "mine").unwrap();
                let notes = dir.path().join("notes.txt");
                std::fs::write(&notes, "mine").unwrap();
                for target in [
                    foreign.clone(),
                    notes.clone(),
                    PathBuf::from("."),
                    PathBuf::from(".."),
                ] {
                    let argv = command_line(words, command, dir.path(), &|flag| {
                        (flag == output.flag).then(|| target.clone())
                    });
                    let plan = sans_oracle::cli::io_plan(&parse(&argv));
                    assert!(
                        plan.check().is_err(),
                        "`sans {name}`: {} {} accepted",
                        output.flag,
                        target.display()
                    );
                }
                assert_eq!(
                    std::fs::read_to_string(foreign.join("thesis.tex")).unwrap(),
                    "mine"
                );
            }
        }
    }
    let with_outputs = leaves
        .iter()
        .filter(|(_, c)| {
            c.get_arguments()
                .any(|a| is_path(a) && ["--out", "--report"].contains(&label(a).as_str()))
        })
        .count();
    assert!(
        tried.len() >= with_outputs,
        "every command with --out or --report was tried: {tried:?}"
    );
}

/// The issue's reproducers end to end: refused with exit 2, nothing touched.
#[test]
fn outputs_never_replace_inputs_or_foreign_folders() {
    let dir = tempfile::tempdir().unwrap();
    let mywork = dir.path().join("mywork");
    std::fs::create_dir(&mywork).unwrap();
    std::fs::write(mywork.join("thesis.tex"), "chapter 1").unwrap();
    let fx = dir.path().join("fx");
    std::fs::create_dir(&fx).unwrap();
    let thesis = common::fixture_dir().join("thesis/calm-clean");
    std::fs::copy(thesis.join("mission.dat"), fx.join("mission.dat")).unwrap();
    std::fs::copy(thesis.join("fixture.toml"), fx.join("fixture.toml")).unwrap();
    let notes = dir.path().join("notes.txt");
    std::fs::write(&notes, "my notes").unwrap();
    let before = |d: &Path| {
        std::fs::read_dir(d)
            .unwrap()
            .map(|e| std::fs::read(e.unwrap().path()).unwrap())
            .collect::<Vec<_>>()
    };
    let (work, fixture) = (before(&mywork), before(&fx));
    for args in [
        vec!["check", "--no-plots", "--report", p(&mywork)],
        vec![
            "check",
            "--no-plots",
            "--fixtures",
            p(&fx),
            "--report",
            p(&fx),
        ],
        vec!["reproduce", "--seeds", "0..1", "--out", p(&notes)],
        vec![
            "sweep",
            "--impls",
            "lisp-new",
            "--fixture",
            p(&fx.join("fixture.toml")),
            "--out",
            p(&fx.join("mission.dat")),
        ],
        vec![
            "sweep",
            "--impls",
            "lisp-new",
            "--fixture",
            p(&fx.join("fixture.toml")),
            "--out",
            p(&fx.join("fixture.toml")),
        ],
        vec!["check", "--no-plots", "--fixtures", p(&fx), "--report", "."],
    ] {
        let (code, _, err) = run_sans(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("refusing"), "{args:?}: {err}");
    }
    assert_eq!(before(&mywork), work);
    assert_eq!(before(&fx), fixture);
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "my notes");
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().starts_with(".sans-tmp-"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    // A report folder sans made is replaced by the next check; an empty one is filled.
    let report = dir.path().join("report");
    std::fs::create_dir(&report).unwrap();
    for _ in 0..2 {
        let (code, _, err) = run_sans(&[
            "check",
            "--no-plots",
            "--fixtures",
            p(&fx),
            "--report",
            p(&report),
        ]);
        assert_eq!(code, 0, "{err}");
    }
    assert!(report.join("check.txt").exists() && report.join(".sans-output").exists());
}

/// An output that exists and is not a regular file is written into, never replaced:
/// `/dev/null` stays the device, a FIFO stays a FIFO and its reader gets the states.
#[cfg(unix)]
#[test]
fn devices_and_fifos_are_written_in_place() {
    use std::os::unix::fs::FileTypeExt;
    let mission = originals().join("traject.dat");
    let (code, _, err) = run_sans(&[
        "run",
        "--quiet",
        "--impl",
        "lisp-new",
        "--mission",
        p(&mission),
        "--out",
        "/dev/null",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device(),
        "/dev/null is still a device"
    );
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("states.fifo");
    match std::process::Command::new("mkfifo").arg(&fifo).status() {
        Ok(s) if s.success() => {}
        other => {
            eprintln!("SKIPPED the FIFO half of devices_and_fifos_are_written_in_place: mkfifo failed ({other:?})");
            return;
        }
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let (code, _, err) = run_sans(&[
        "run",
        "--quiet",
        "--impl",
        "lisp-new",
        "--mission",
        p(&mission),
        "--out",
        p(&fifo),
    ]);
    assert_eq!(code, 0, "{err}");
    let through = reader.join().unwrap();
    let file = dir.path().join("states.csv");
    let (code, _, err) = run_sans(&[
        "run",
        "--quiet",
        "--impl",
        "lisp-new",
        "--mission",
        p(&mission),
        "--out",
        p(&file),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        through == std::fs::read(&file).unwrap(),
        "the FIFO's reader got the states"
    );
    assert!(
        std::fs::metadata(&fifo).unwrap().file_type().is_fifo(),
        "the FIFO is still a FIFO"
    );
}

/// A CSV mission's header may have spaces or tabs around its commas, as its rows may.
#[test]
fn a_csv_header_with_spaces_and_tabs_around_its_commas_is_the_header() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("m.csv");
    let (code, _, err) = run_sans(&["simulate", "--out", p(&csv)]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let (header, rows) = text.split_once('\n').unwrap();
    let spaced = dir.path().join("spaced.csv");
    std::fs::write(&spaced, format!("{}\n{rows}", header.replace(',', " ,\t"))).unwrap();
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    for (mission, out) in [(&csv, &a), (&spaced, &b)] {
        let (code, _, err) = run_sans(&[
            "run",
            "--quiet",
            "--impl",
            "lisp-new",
            "--mission",
            p(mission),
            "--out",
            p(out),
        ]);
        assert_eq!(code, 0, "{err}");
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

/// Standard output that cannot be written is an error before any output file is replaced.
#[cfg(target_os = "linux")]
#[test]
fn a_failed_standard_output_replaces_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    std::fs::write(&out, "precious").unwrap();
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        eprintln!("SKIPPED a_failed_standard_output_replaces_no_file: no /dev/full here");
        return;
    };
    // The C++ port prints the original's console lines on standard output.
    let mission = originals().join("traject.dat");
    let result = sans()
        .args([
            "run",
            "--quiet",
            "--impl",
            "cpp-new",
            "--mission",
            p(&mission),
            "--out",
            p(&out),
        ])
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(
        result.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(String::from_utf8_lossy(&result.stderr)
        .contains("cannot write to standard output; nothing written"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious");
}

/// Without `--implementations`, the current folder's `implementations.toml` is read where an
/// `exec:` id is named: an output naming it is refused like any input's.
#[test]
fn the_default_declarations_are_an_input_where_an_outside_id_is_named() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("implementations.toml"), "# mine\n").unwrap();
    let mission = originals().join("traject.dat");
    let out = sans()
        .current_dir(dir.path())
        .args([
            "run",
            "--impl",
            "exec:x",
            "--mission",
            p(&mission),
            "--out",
            "implementations.toml",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("refusing to overwrite an input"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(dir.path().join("implementations.toml")).unwrap(),
        "# mine\n"
    );
}

/// A negative number for a numeric option is refused naming the option, not taken for a flag.
#[test]
fn negative_numbers_for_options_are_named() {
    for (args, flag) in [
        (
            vec![
                "tune", "--impl", "lisp-new", "--grid", "k1=0", "--rounds", "-1",
            ],
            "--rounds",
        ),
        (vec!["clean", "--min-age", "-5"], "--min-age"),
        (vec!["simulate", "--seed", "-3", "--out", "x.dat"], "--seed"),
        (
            vec![
                "sweep",
                "--impls",
                "lisp-new",
                "--threads",
                "-2",
                "--out",
                "-",
            ],
            "--threads",
        ),
    ] {
        let (code, _, err) = run_sans(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("invalid value '-") && err.contains(flag),
            "{args:?}: {err}"
        );
    }
}

/// Words of a shell line: whitespace-separated, with '…' and "…" quoting (no expansion).
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut word, mut quote, mut started) = (vec![], String::new(), None, false);
    for c in line.chars() {
        match (quote, c) {
            (None, '\'' | '"') => (quote, started) = (Some(c), true),
            (Some(q), c) if c == q => quote = None,
            (None, c) if c.is_whitespace() => {
                if started {
                    words.push(std::mem::take(&mut word));
                    started = false;
                }
            }
            (_, c) => (word, started) = (word + &c.to_string(), true),
        }
    }
    if started {
        words.push(word);
    }
    words
}

/// Issue 33: every `sans` command line the README shows to be run (in its `sh` blocks, or
/// after a `$ ` prompt) parses with the command line as it is — a renamed flag or command
/// fails here, not in a reader's terminal.
#[test]
fn every_sans_command_line_in_the_readme_parses() {
    // The README and every guide under docs/guide/.
    let mut pages = vec![common::root().join("README.md")];
    pages.extend(
        std::fs::read_dir(common::root().join("docs/guide"))
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|e| e == "md")),
    );
    let mut checked = 0;
    for page in &pages {
        checked += command_lines_parse(page);
    }
    eprintln!("{checked} command lines in {} pages parse", pages.len());
    assert!(checked > 0, "the README shows sans command lines");
    let readme = std::fs::read_to_string(&pages[0]).unwrap();
    assert!(
        readme.lines().count() <= 300,
        "the README is a guide, at most 300 lines: {}",
        readme.lines().count()
    );
}

/// Every `sans …` (or `cargo run --release -- …`) line of `page`'s `sh` blocks and `$ `
/// prompts parses with clap; how many there were.
fn command_lines_parse(page: &std::path::Path) -> usize {
    let readme = std::fs::read_to_string(page).unwrap();
    let mut checked = 0;
    for (k, block) in readme.split("```").enumerate().filter(|(k, _)| k % 2 == 1) {
        let (tag, body) = block.split_once('\n').unwrap_or((block, ""));
        for line in body.replace("\\\n", " ").lines() {
            let prompted = line.trim_start().strip_prefix("$ ");
            let line = match prompted {
                Some(l) => l,
                None if tag.trim() == "sh" => line.trim(),
                None => continue,
            };
            let line = line.split(" # ").next().unwrap_or(line).trim();
            let args = if let Some(rest) = line.strip_prefix("cargo run --release -- ") {
                rest
            } else if let Some(rest) = line.strip_prefix("sans ") {
                rest
            } else {
                continue;
            };
            let argv: Vec<String> = std::iter::once("sans".to_string())
                .chain(shell_words(args))
                .collect();
            if let Err(e) = <sans_oracle::cli::Cli as clap::Parser>::try_parse_from(&argv) {
                panic!("{} block {k}: `{line}` does not parse: {e}", page.display());
            }
            checked += 1;
        }
    }
    checked
}

/// Every argument of every command says what it is in `--help` (the tree walked, so a flag
/// added later is held to it too).
#[test]
fn every_argument_has_its_help() {
    let mut bare = vec![];
    for (words, command) in leaf_commands() {
        for arg in command
            .get_arguments()
            .filter(|a| a.get_id() != "help" && a.get_id() != "version")
        {
            if arg.get_help().is_none() && arg.get_long_help().is_none() {
                bare.push(format!("sans {} {}", words.join(" "), label(arg)));
            }
        }
    }
    assert!(bare.is_empty(), "without help: {bare:?}");
}

/// `sans run --out - | head`: the reader leaving is not a failure to report; `sans` ends as
/// a program stopped by SIGPIPE does, quietly, 141.
#[test]
fn a_reader_that_leaves_standard_output_ends_the_command_quietly() {
    use std::io::BufRead as _;
    let mission = originals().join("traject.dat");
    let mut child = sans()
        .args([
            "run",
            "--quiet",
            "--impl",
            "lisp-new",
            "--mission",
            p(&mission),
            "--out",
            "-",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with("time,north"), "{first}");
    // The reader is gone (dropped above); the rest of the 3 000 rows meet a closed pipe.
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "{stderr}");
    assert!(!stderr.contains("error"), "{stderr}");
}

/// The outside implementations' flags are on the commands that run implementations (and
/// before any command), not in the help of the others: derived from the command tree, every
/// leaf command that takes an implementation id (`--impl`, `--impls`) has both, no other has.
#[test]
fn the_outside_flags_are_on_the_commands_that_run_implementations() {
    for (words, command) in leaf_commands() {
        let has = |id: &str| command.get_arguments().any(|a| a.get_id() == id);
        let runs = has("implementation") || has("impls") || has("outside");
        for flag in ["implementations", "exec_timeout"] {
            assert_eq!(has(flag), runs, "sans {}: {flag}", words.join(" "));
        }
    }
    let (code, _, err) = run_sans(&["review", "--exec-timeout", "5"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--exec-timeout"), "{err}");
    // After the command or before it; the command's own wins.
    let mission = originals().join("traject.dat");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let base = [
        "--impl",
        "lisp-new",
        "--mission",
        p(&mission),
        "--out",
        p(&out),
        "--quiet",
    ];
    for args in [
        [&["run", "--exec-timeout", "5"][..], &base[..]].concat(),
        [&["--exec-timeout", "5", "run"][..], &base[..]].concat(),
        [
            &["--exec-timeout", "-1", "run", "--exec-timeout", "5"][..],
            &base[..],
        ]
        .concat(),
    ] {
        let (code, _, err) = run_sans(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
    }
    let (code, _, err) = run_sans(
        &[
            &["--exec-timeout", "5", "run", "--exec-timeout", "-1"][..],
            &base[..],
        ]
        .concat(),
    );
    assert_eq!(
        code, 2,
        "the command's own value is the one in effect: {err}"
    );
}

/// A standard output that cannot be written (a full disk: `/dev/full`) is the command's
/// failure, named, with exit 2 — never a panic — for every command that prints.
#[test]
fn a_full_standard_output_is_an_error_not_a_panic() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        return common::skip_or_fail_in_ci("no /dev/full on this machine");
    }
    let dir = tempfile::tempdir().unwrap();
    let mission = dir.path().join("m.dat");
    let made = sans()
        .args(["simulate", "--out", p(&mission)])
        .output()
        .unwrap();
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let out = dir.path().join("reproduce");
    for args in [
        vec![
            "compare",
            "--mission",
            p(&mission),
            "--impls",
            "lisp-new,ref-new:lisp",
        ],
        vec!["reproduce", "--seeds", "0..1", "--out", p(&out)],
        vec!["ladder", "--mission", p(&mission)],
    ] {
        let o = sans()
            .args(&args)
            .stdout(std::fs::File::create(full).unwrap())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains("error: cannot write to standard output")
                && !stderr.contains("panicked"),
            "{args:?}: {stderr}"
        );
    }
}
