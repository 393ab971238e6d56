//! `sans sweep`: the same rows whatever the thread count and however it is sharded; the
//! fix-period metrics on a hand-worked mission; a run that stops is a row saying so; bad
//! parameters are refused before anything runs.

use crate::common;

use approx::assert_abs_diff_eq;
use std::path::Path;

use common::sans;
use sans_oracle::implementations::{Failure, Run};
use sans_oracle::io::mission::{field, Mission, MissionRecord};
use sans_oracle::io::states::{column, Precision, StateRow, StateTrajectory, StepKind};
use sans_oracle::io::truth::Truth;
use sans_oracle::studies::sweep::{fix_periods, merge, Grid};

fn output(args: &[&str]) -> (i32, String, String) {
    let out = sans().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const STUDY: [&str; 12] = [
    "sweep",
    "--impls",
    "lisp-new,cpp-old,ref-new:clean",
    "--generator",
    "sim-lisp",
    "--noise",
    "thesis",
    "--seeds",
    "0..2",
    "--grid",
    "k1=0,0.1;k2=k1",
    "--out",
];

/// As a Slurm or Kubernetes array job runs it: every shard its own process, all at once, one
/// thread each; `sweep merge` of their parts is the unsharded sweep, byte for byte.
#[test]
fn an_array_job_of_shard_processes_merges_to_the_unsharded_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).display().to_string();
    let whole = path("whole.csv");
    let (code, _, err) = output(&[STUDY.as_slice(), &[whole.as_str()]].concat());
    assert_eq!(code, 0, "{err}");
    let shards = 3;
    let parts: Vec<String> = (0..shards)
        .map(|k| path(&format!("part-{k}.csv")))
        .collect();
    let running: Vec<std::process::Child> = parts
        .iter()
        .enumerate()
        .map(|(k, part)| {
            let shard = format!("{k}/{shards}");
            let extra = ["--shard", shard.as_str(), "--threads", "1"];
            let args = [STUDY.as_slice(), &[part.as_str()], extra.as_slice()].concat();
            sans()
                .args(&args)
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for (k, child) in running.into_iter().enumerate() {
        let done = child.wait_with_output().unwrap();
        assert!(
            done.status.success(),
            "shard {k}: {}",
            String::from_utf8_lossy(&done.stderr)
        );
    }
    let merged = path("merged.csv");
    let mut args = vec!["sweep", "merge"];
    args.extend(parts.iter().rev().map(String::as_str));
    args.extend(["--out", merged.as_str()]);
    let (code, _, err) = output(&args);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&whole).unwrap(),
        "merged = unsharded, byte for byte"
    );
}

#[test]
fn the_rows_do_not_depend_on_threads_or_shards() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).display().to_string();
    let run = |extra: &[&str], out: &str| {
        let mut args: Vec<&str> = STUDY.to_vec();
        args.push(out);
        args.extend_from_slice(extra);
        let (code, _, err) = output(&args);
        assert_eq!(code, 0, "{err}");
        std::fs::read_to_string(out).unwrap()
    };
    let one = run(&["--threads", "1"], &path("one.csv"));
    let two = run(&["--threads", "2"], &path("two.csv"));
    assert_eq!(one, two, "the same rows on 1 and 2 threads");
    // 3 seeds × 2 gain sets × 3 implementations = 18 runs, three fix periods each.
    assert_eq!(one.lines().count() - 1, 18 * 3);
    let parts: Vec<String> = (0..4)
        .map(|k| {
            run(
                &["--shard", &format!("{k}/4")],
                &path(&format!("part{k}.csv")),
            )
        })
        .collect();
    let part_rows: usize = parts.iter().map(|p| p.lines().count() - 1).sum();
    assert_eq!(part_rows, 18 * 3, "the shards partition the runs");
    let (code, _, err) = output(&[
        "sweep",
        "merge",
        &path("part2.csv"),
        &path("part0.csv"),
        &path("part3.csv"),
        &path("part1.csv"),
        "--out",
        &path("merged.csv"),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read_to_string(path("merged.csv")).unwrap(),
        one,
        "merged parts are the whole sweep"
    );
    // Merging parts of different sweeps, a missing or a repeated shard: refused, nothing written.
    let other = run(
        &["--shard", "1/4", "--current-east", "5.0"],
        &path("other.csv"),
    );
    assert!(!other.is_empty());
    for (files, expected) in [
        (
            vec!["part0.csv", "other.csv", "part2.csv", "part3.csv"],
            "parts of different sweeps cannot be merged",
        ),
        (
            vec!["part0.csv", "part1.csv", "part2.csv"],
            "shards missing: 3/4",
        ),
        (
            vec![
                "part0.csv",
                "part1.csv",
                "part1.csv",
                "part2.csv",
                "part3.csv",
            ],
            "given twice",
        ),
    ] {
        let mut args = vec!["sweep".to_string(), "merge".into()];
        args.extend(files.iter().map(|f| path(f)));
        args.extend(["--out".to_string(), path("bad.csv")]);
        let (code, _, err) = output(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(code, 2, "{expected}: {err}");
        assert!(err.contains(expected), "expected `{expected}` in {err}");
        assert!(!Path::new(&path("bad.csv")).exists());
    }
}

#[test]
fn bad_parameters_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv").display().to_string();
    for (args, expected) in [
        (
            vec![
                "sweep", "--impls", "lisp-new", "--grid", "k1=", "--out", &out,
            ],
            "empty value",
        ),
        (
            vec![
                "sweep", "--impls", "lisp-new", "--grid", "k1=0,30", "--out", &out,
            ],
            "out of range",
        ),
        (
            vec![
                "sweep", "--impls", "lisp-new", "--grid", "k2=k1", "--out", &out,
            ],
            "copies `k1`, which the grid does not list",
        ),
        (
            vec![
                "sweep", "--impls", "lisp-new", "--noise", "thesis", "--seeds", "9..3", "--out",
                &out,
            ],
            "the range 9..3 is reversed",
        ),
        (
            vec![
                "sweep", "--impls", "lisp-new", "--seeds", "0..3", "--out", &out,
            ],
            "every seed makes the same mission",
        ),
        (
            vec![
                "sweep", "--impls", "lisp-new", "--shard", "4/4", "--out", &out,
            ],
            "K must be below N",
        ),
        (
            vec![
                "sweep", "--impls", "cpp-new", "--grid", "kb=0,0.1", "--out", &out,
            ],
            "cpp-new has no gain `kb`",
        ),
        (
            vec!["sweep", "--impls", "lisp-nu", "--out", &out],
            "lisp-nu",
        ),
        (vec!["sweep", "--impls", "lisp-new"], "--out"),
    ] {
        let (code, _, err) = output(&args);
        assert_eq!(code, 2, "{expected}: {err}");
        assert!(err.contains(expected), "expected `{expected}` in {err}");
        assert!(!Path::new(&out).exists(), "nothing written");
    }
    assert_eq!(
        Grid::parse("").unwrap().sets().unwrap().len(),
        1,
        "no grid: the defaults"
    );
    assert_eq!(
        Grid::parse("k1=0,0.1,0.2;k2=k1;k4=0.5,0.7")
            .unwrap()
            .sets()
            .unwrap()
            .len(),
        6
    );
}

/// A mission of 10 records at 1 s, fixes at records 0, 1 and 8 (two periods: the start, and
/// the one at t = 8 s after a leg of 6 submerged records); the truth runs north at 1 ft/s.
fn hand_worked() -> (Mission, Truth, Run) {
    let records = (0..10)
        .map(|k| {
            let mut w = [0.0; 16];
            w[field::TIME] = k as f64;
            w[field::NORTH] = k as f64;
            w[field::GPS_FIX] = [0, 1, 8].contains(&k) as u8 as f64;
            MissionRecord::from_wide(w)
        })
        .collect();
    let mission = Mission { records };
    let truth = Truth::mission_fields(&mission);
    // The estimate drifts east by 0.5 ft a record from record 2 on, and 0.1 ft north of truth.
    let rows = (0..10)
        .map(|k| {
            let mut values = [Some(0.0); 15];
            values[column::TIME] = Some(k as f64);
            values[column::NORTH] = Some(k as f64 + if k >= 2 { 0.1 } else { 0.0 });
            values[column::EAST] = Some(if k >= 2 { 0.5 * (k - 1) as f64 } else { 0.0 });
            StateRow {
                values,
                step: StepKind::Integrated,
            }
        })
        .collect();
    let run = Run {
        states: StateTrajectory {
            precision: Precision::Double,
            rows,
        },
        events: vec![],
        failure: None,
        artifacts: Default::default(),
    };
    (mission, truth, run)
}

#[test]
fn fix_period_metrics_by_hand() {
    let (mission, truth, run) = hand_worked();
    let periods = fix_periods(&run, &mission, &truth);
    // The first period (t = 0) has no leg before it; the second starts at t = 8.
    assert_eq!(periods.len(), 1, "{periods:?}");
    let p = &periods[0];
    assert_eq!((p.period, p.fix_time), (1, 8.0));
    // Just before it, record 7: 0.1 ft north, 0.5·6 = 3 ft east.
    assert!((p.north - 0.1).abs() < 1e-12 && (p.east - 3.0).abs() < 1e-12);
    assert_abs_diff_eq!(p.error, 0.1f64.hypot(3.0), epsilon = 1e-12);
    // The leg, records 2…7: east 0.5, 1.0, … 3.0 with 0.1 north.
    let leg: Vec<f64> = (1..=6).map(|j| 0.1f64.hypot(0.5 * j as f64)).collect();
    let rms = (leg.iter().map(|e| e * e).sum::<f64>() / 6.0).sqrt();
    assert!((p.rms - rms).abs() < 1e-12 && (p.max - leg[5]).abs() < 1e-12);
    // Where the mission dives, the leg is its records below the fix depth, as `compare`
    // counts submerged records: records 2 and 3 at 0.1 ft are left out, 4…7 at 5 ft taken.
    let mut diving = mission.clone();
    for k in 2..8 {
        let mut w = diving.records[k].wide;
        w[field::DEPTH] = if k < 4 { 0.1 } else { 5.0 };
        diving.records[k] = MissionRecord::from_wide(w);
    }
    let p = &fix_periods(&run, &diving, &truth)[0];
    let deep = &leg[2..];
    let rms = (deep.iter().map(|e| e * e).sum::<f64>() / 4.0).sqrt();
    assert_abs_diff_eq!(p.rms, rms, epsilon = 1e-12);
    assert_abs_diff_eq!(p.max, leg[5], epsilon = 1e-12);
    // And they are `compare`'s RMS and max over the same records (the run up to the fix).
    let positions: Vec<_> = run.states.rows[..8]
        .iter()
        .map(sans_oracle::judge::compare::position)
        .collect();
    let fixes: Vec<_> = diving.records[..8]
        .iter()
        .map(sans_oracle::judge::compare::fix)
        .collect();
    let m = sans_oracle::judge::compare::metrics_of(&positions, &fixes, &truth);
    assert_eq!(
        (m.rms, m.max),
        (p.rms, p.max),
        "one definition of submerged"
    );
    // A run that stopped at record 5 reaches no period: the sweep writes one row saying so.
    let mut stopped = run.clone();
    stopped.states.rows.truncate(5);
    stopped.failure = Some(Failure {
        index: 5,
        time: 5.0,
        message: "asin".into(),
    });
    assert!(fix_periods(&stopped, &mission, &truth).is_empty());
}

#[test]
fn a_run_that_stops_is_a_row_saying_so() {
    // The calm mission with a nose-up specific force beyond g at record 1500 (0-based): the
    // LISP stops there (L8); its periods before the stop are rows, each saying it stopped.
    let dir = tempfile::tempdir().unwrap();
    let from = common::fixture_dir().join("thesis/calm-clean");
    std::fs::copy(from.join("fixture.toml"), dir.path().join("fixture.toml")).unwrap();
    let text = std::fs::read_to_string(from.join("mission.dat")).unwrap();
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 1500 {
                let mut t: Vec<&str> = l.split_whitespace().collect();
                t[1] = "40.0";
                t.join("   ")
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(dir.path().join("mission.dat"), lines.join("\n") + "\n").unwrap();
    let out = dir.path().join("s.csv");
    let fixture = dir.path().join("fixture.toml");
    let (code, _, err) = output(&[
        "sweep",
        "--impls",
        "lisp-new,ref-new:clean",
        "--fixture",
        fixture.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let lisp: Vec<&str> = text.lines().filter(|l| l.contains(",lisp-new,")).collect();
    let stop = |l: &str| {
        (
            field(l, "stopped"),
            field(l, "stopped_record"),
            field(l, "stop_reason"),
        )
    };
    assert!(
        !lisp.is_empty()
            && lisp
                .iter()
                .all(|l| stop(l).0 == "true" && stop(l).1 == "1501" && stop(l).2.contains("asin")),
        "every lisp-new row says where it stopped (record 1501, 1-based) and why: {lisp:?}"
    );
    assert!(
        lisp.iter().all(|l| l
            .split(',')
            .nth(12)
            .is_some_and(|t| t.parse::<f64>().unwrap() < 150.0)),
        "only the periods before the stop: {lisp:?}"
    );
    let reference: Vec<&str> = text
        .lines()
        .filter(|l| l.contains(",ref-new:clean,"))
        .collect();
    assert!(
        reference
            .iter()
            .all(|l| stop(l) == ("false".into(), String::new(), String::new())),
        "{reference:?}"
    );
    merge(&[("whole".into(), text)]).unwrap();
}

/// The field of a sweep row named `name` in the header.
fn field(line: &str, name: &str) -> String {
    let k = sans_oracle::studies::sweep::HEADER
        .split(',')
        .position(|h| h == name)
        .expect("a column of the header");
    line.split(',').nth(k).unwrap_or_default().to_string()
}

/// `sans tune`'s CSV as (stage, gains, median, missions).
fn tune_rows(text: &str) -> Vec<(String, String, f64, usize)> {
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].to_string(),
                f[1].to_string(),
                f[2].parse().unwrap(),
                f[5].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn tune_refines_the_grids_best_and_its_objective_is_the_sweeps() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tune.csv");
    let args = [
        "tune",
        "--impl",
        "lisp-new",
        "--seeds",
        "0..9",
        "--holdout",
        "10..19",
        "--grid",
        "k1=0,0.4;k2=k1",
        "--rounds",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    let (code, report, err) = output(&args);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let (again, _, _) = output(&args);
    assert_eq!(
        (again, std::fs::read_to_string(&out).unwrap()),
        (0, text.clone()),
        "the same tuning on every run"
    );
    let rows = tune_rows(&text);
    let coarse: Vec<f64> = rows
        .iter()
        .filter(|r| r.0 == "coarse")
        .map(|r| r.2)
        .collect();
    assert_eq!(coarse.len(), 2);
    let best = rows.iter().find(|r| r.0 == "best").unwrap();
    assert!(
        coarse.iter().all(|c| best.2 <= *c),
        "the optimum is no worse than the grid: {best:?} {coarse:?}"
    );
    assert!(rows
        .iter()
        .filter(|r| r.0 == "refine")
        .all(|r| best.2 <= r.2));
    assert!(
        rows.iter()
            .filter(|r| r.0.starts_with("holdout"))
            .all(|r| r.3 == 10),
        "ten held-out missions"
    );
    assert!(
        report.contains("held out (10 missions)")
            && report.contains(&format!("best: {}", best.1.replace(';', ","))),
        "{report}"
    );
    // The objective, recomputed from `sans sweep`'s rows: the median over the seeds of each
    // run's mean error before its fix periods.
    let k1 = best.1.strip_prefix("k1=").unwrap();
    let (code, sweep, err) = output(&[
        "sweep",
        "--impls",
        "lisp-new",
        "--noise",
        "thesis",
        "--seeds",
        "0..9",
        "--grid",
        &format!("k1={k1};k2=k1"),
        "--out",
        "-",
    ]);
    assert_eq!(code, 0, "{err}");
    let mut per_seed: std::collections::BTreeMap<u64, Vec<f64>> = Default::default();
    for line in sweep.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        per_seed
            .entry(f[5].parse().unwrap())
            .or_default()
            .push(f[13].parse().unwrap());
    }
    let mut means: Vec<f64> = per_seed
        .values()
        .map(|v| v.iter().sum::<f64>() / v.len() as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let median = (means[4] + means[5]) / 2.0;
    assert_abs_diff_eq!(median, best.2, epsilon = 1e-5);
}

#[test]
fn tune_refuses_bad_parameters_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tune.csv");
    let o = out.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (
            &[
                "--grid",
                "k1=0,0.1",
                "--seeds",
                "0..9",
                "--holdout",
                "5..14",
            ],
            "--holdout: seeds 5..14 overlap the training seeds 0..9",
        ),
        (
            &["--grid", "k1=0,0.1", "--noise", "none"],
            "without noise every seed makes the same mission",
        ),
        (&["--grid", ""], "--grid: name at least one gain to tune"),
        (&["--grid", "k1=0,25"], "out of range"),
        (&["--grid", "k1=0,0.1", "--seeds", "9..0"], "--seeds"),
    ];
    for (extra, message) in cases {
        let mut args = vec!["tune", "--impl", "lisp-new", "--out", o];
        args.extend_from_slice(extra);
        let (code, _, err) = output(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(
            err.contains(message),
            "{extra:?}: expected `{message}` in {err}"
        );
        assert!(!out.exists(), "{extra:?}: nothing written");
    }
}

/// Issue 31: one failure rule for every study command. Gains the grid accepts but the filter
/// cannot follow: where `run` stops (exit 1, naming the record), the sweep's rows say the run
/// stopped there and why, and no row carries a non-finite number.
#[test]
fn a_non_finite_state_is_a_stop_in_a_sweep_as_in_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let grid = "k1=20;k2=20;k3=20;k4=20";
    let (code, _, err) = output(&[
        "sweep",
        "--impls",
        "lisp-new,cpp-new,ref-new:lisp",
        "--grid",
        grid,
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    for line in text.lines().skip(1) {
        for name in [
            "error",
            "error_north",
            "error_east",
            "rms_submerged",
            "max_submerged",
        ] {
            let v = field(line, name);
            assert!(
                v.is_empty() || v.parse::<f64>().is_ok_and(f64::is_finite),
                "{name} = {v}: {line}"
            );
        }
    }
    let mission = common::fixture_dir().join("thesis/calm-clean/mission.dat");
    let mut stopped_somewhere = false;
    for id in ["lisp-new", "cpp-new", "ref-new:lisp"] {
        let (code, _, err) = output(&[
            "run",
            "--impl",
            id,
            "--mission",
            mission.to_str().unwrap(),
            "--gains",
            &grid.replace(';', ","),
            "--out",
            dir.path().join("r.csv").to_str().unwrap(),
        ]);
        let rows: Vec<&str> = text.lines().filter(|l| field(l, "impl") == id).collect();
        assert!(!rows.is_empty(), "{id}");
        if code == 1 {
            stopped_somewhere = true;
            let record = field(rows[0], "stopped_record");
            assert!(
                rows.iter()
                    .all(|l| field(l, "stopped") == "true" && !field(l, "stop_reason").is_empty()),
                "{id}: {rows:?}"
            );
            assert!(
                err.contains(&format!("record {record} (")),
                "{id}: `run` names record {record}: {err}"
            );
        } else {
            assert_eq!(code, 0, "{id}: {err}");
            assert!(
                rows.iter().all(|l| field(l, "stopped") == "false"),
                "{id}: {rows:?}"
            );
        }
    }
    assert!(stopped_somewhere, "these gains stop at least one filter");
}

/// Sizes are refused before anything runs, naming the flag: a grid counted before it is
/// expanded, tune's rounds and held missions.
#[test]
fn sizes_are_refused_up_front() {
    let values: Vec<String> = (0..40).map(|k| format!("{}", k as f64 * 0.25)).collect();
    let huge = ["k1", "k2", "k3", "k4", "kb"]
        .map(|k| format!("{k}={}", values.join(",")))
        .join(";");
    for (args, expected) in [
        (
            vec![
                "sweep",
                "--impls",
                "lisp-new",
                "--grid",
                huge.as_str(),
                "--out",
                "-",
            ],
            "--grid: 102400000 gain sets is more than",
        ),
        (
            vec![
                "tune", "--impl", "lisp-new", "--grid", "k1=0,0.1", "--rounds", "100000",
            ],
            "--rounds: 100000 is more than",
        ),
        (
            vec![
                "tune",
                "--impl",
                "lisp-new",
                "--grid",
                "k1=0,0.1",
                "--seeds",
                "0..999999",
                "--holdout",
                "none",
            ],
            "--seeds and --holdout: 1000000 missions",
        ),
        (
            vec!["sweep", "--impls", "lisp-new,lisp-new", "--out", "-"],
            "--impls: `lisp-new` is named twice",
        ),
        (
            vec![
                "sweep",
                "--impls",
                "lisp-new",
                "--threads",
                "100000",
                "--out",
                "-",
            ],
            "--threads: 100000: expected 1 to 1024",
        ),
        (
            vec![
                "reproduce",
                "--seeds",
                "0..999999",
                "--out",
                "/nonexistent/never-written",
            ],
            "--seeds: 1000000 seeds is more than 5000",
        ),
    ] {
        let started = std::time::Instant::now();
        let (code, _, err) = output(&args);
        assert_eq!(code, 2, "{expected}: {err}");
        assert!(err.contains(expected), "expected `{expected}` in {err}");
        assert!(
            started.elapsed() < std::time::Duration::from_secs(30),
            "{expected}: refused before anything ran"
        );
    }
}

/// `sweep merge` refuses parts that are not the whole sweep: a row deleted, a row repeated,
/// a part with no rows (naming its file).
#[test]
fn merge_checks_that_the_parts_are_the_whole_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).display().to_string();
    let mut parts = vec![];
    for k in 0..2 {
        let mut args: Vec<&str> = STUDY.to_vec();
        let out = path(&format!("p{k}.csv"));
        let shard = format!("{k}/2");
        args.extend([out.as_str(), "--shard", shard.as_str()]);
        let (code, _, err) = output(&args);
        assert_eq!(code, 0, "{err}");
        parts.push((out.clone(), std::fs::read_to_string(&out).unwrap()));
    }
    assert!(merge(&parts).is_ok());
    let lines: Vec<&str> = parts[1].1.lines().collect();
    for k in 1..lines.len() {
        let deleted = [&lines[..k], &lines[k + 1..]].concat().join("\n") + "\n";
        let e = format!(
            "{:#}",
            merge(&[parts[0].clone(), ("p1.csv".into(), deleted)]).unwrap_err()
        );
        assert!(
            e.contains("missing") || e.contains("a row deleted or repeated"),
            "row {k} deleted: {e}"
        );
    }
    let repeated = parts[1].1.clone() + lines[1] + "\n";
    assert!(format!(
        "{:#}",
        merge(&[parts[0].clone(), ("p1.csv".into(), repeated)]).unwrap_err()
    )
    .contains("a row deleted or repeated"));
    let empty = format!("{}\n", sans_oracle::studies::sweep::HEADER);
    let e = format!(
        "{:#}",
        merge(&[
            parts[0].clone(),
            parts[1].clone(),
            ("empty.csv".into(), empty)
        ])
        .unwrap_err()
    );
    assert!(e.contains("empty.csv: no rows"), "{e}");
    // A measure that is not a finite number (`NaN`, `inf`, text) is refused by line and field.
    let header = sans_oracle::studies::sweep::HEADER;
    let error = header.split(',').position(|h| h == "error").unwrap();
    for bad in ["NaN", "inf", "x"] {
        let mut fields: Vec<&str> = lines[1].split(',').collect();
        fields[error] = bad;
        let edited = [lines[0].to_string(), fields.join(",")]
            .into_iter()
            .chain(lines[2..].iter().map(|l| l.to_string()))
            .collect::<Vec<_>>()
            .join("\n")
            + "\n";
        let e = format!(
            "{:#}",
            merge(&[parts[0].clone(), ("p1.csv".into(), edited)]).unwrap_err()
        );
        assert!(
            e.contains(&format!(
                "p1.csv:2: field `error`: expected a finite number or nothing, found `{bad}`"
            )),
            "{e}"
        );
    }
}

/// A K1 given alone is the LISP's K2 too (its `angle-error-gain`), for the port and its
/// reference alike: their rows say `k2` = K1, the C++'s (which reads each gain alone) its
/// default; the rows carry the gains that ran.
#[test]
fn a_row_carries_the_gains_that_ran() {
    let (path, _) = common::fixture_with_fewest_gain_sets();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let (code, _, err) = output(&[
        "sweep",
        "--impls",
        "lisp-new,ref-new:lisp,cpp-new",
        "--fixture",
        path.to_str().unwrap(),
        "--grid",
        "k1=0.3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    for (id, k2) in [
        ("lisp-new", "0.3"),
        ("ref-new:lisp", "0.3"),
        ("cpp-new", "default"),
    ] {
        let rows: Vec<&str> = text
            .lines()
            .filter(|l| l.contains(&format!(",{id},")))
            .collect();
        assert!(!rows.is_empty(), "{id}: rows");
        for row in rows {
            assert_eq!(
                (field(row, "k1"), field(row, "k2")),
                ("0.3".into(), k2.into()),
                "{id}: {row}"
            );
        }
    }
}

/// Gains at which every run stops or goes non-finite give `tune` nothing to choose: exit 1,
/// saying so, and nothing written (it reported `best: … median inf ft` and exited 0).
#[test]
fn tune_with_no_finite_evaluation_says_so_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("tune.csv");
    let (code, stdout, err) = output(&[
        "tune",
        "--impl",
        "lisp-new",
        "--grid",
        "k1=19,20;k2=k1;k3=20;k4=20",
        "--seeds",
        "0..2",
        "--holdout",
        "none",
        "--rounds",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{stdout}{err}");
    assert!(
        err.contains(
            "every evaluation of --grid k1=19,20;k2=k1;k3=20;k4=20 on lisp-new was non-finite"
        ),
        "{err}"
    );
    assert!(!stdout.contains("best:") && !out.exists());
}
