//! Fixtures from trial data: `sans fixture add` validates before it writes, and the real
//! recording in `../shared/trials` (present in CI, third-party, never committed) goes through
//! every implementation and every agreement the suite claims.

use crate::common;

use approx::assert_abs_diff_eq;
use std::path::{Path, PathBuf};

use common::{root, sans};
use sans_oracle::judge::check::check_mission;

use sans_oracle::io::manifest::Manifest;
use sans_oracle::io::mission::read_mission;

fn output(args: &[&str]) -> (i32, String) {
    let out = sans().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn trials() -> Option<PathBuf> {
    let dir = root().join("../shared/trials/comma2k19-example1");
    dir.join("imu.csv").exists().then_some(dir)
}

const FILES: [&str; 5] = [
    "imu.csv",
    "can_speed.csv",
    "magnetometer.csv",
    "gnss_ublox.csv",
    "global_pose.csv",
];

#[test]
fn the_real_recording_runs_through_every_implementation() {
    let Some(trials) = trials() else {
        common::skip_or_fail_in_ci("../shared/trials/comma2k19-example1 is not here; the recorded fixture is checked where it is (CI has it)");
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let mapping = root().join("fixtures/recorded/comma2k19-example1.mapping.toml");
    let mut args = vec![
        "fixture".to_string(),
        "add".into(),
        "--name".into(),
        "comma2k19-example1".into(),
        "--mapping".into(),
        mapping.display().to_string(),
        "--fixtures".into(),
        dir.path().display().to_string(),
    ];
    args.extend(FILES.iter().map(|f| trials.join(f).display().to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, err) = output(&args);
    assert_eq!(code, 0, "{err}");
    let fixture = dir.path().join("recorded/comma2k19-example1");
    let manifest = Manifest::read(&fixture.join("fixture.toml")).unwrap();
    assert_eq!(manifest.sources.len(), 5);
    assert!(manifest.heading.as_deref().unwrap().contains("unwrapped"));
    assert!(manifest.mapping.as_deref().unwrap().contains("[gps]"));
    assert!(manifest.licence.as_deref().unwrap().contains("MIT"));
    let mission = read_mission(&fixture.join("mission.csv")).unwrap();
    assert!(
        mission.records.len() > 550,
        "{} records",
        mission.records.len()
    );
    // Fixes only inside the declared windows, once a second.
    let fixes: Vec<f64> = mission
        .records
        .iter()
        .filter(|r| r.gps_fix())
        .map(|r| r.time())
        .collect();
    assert!(
        fixes.iter().all(|t| *t < 10.0 || (30.0..35.0).contains(t)),
        "{fixes:?}"
    );
    // Once a second in [0, 10) and [30, 35), except t = 0: the first u-blox fix comes 45 ms
    // after the streams' common start, so there is no GPS position to use yet.
    assert_eq!(fixes.len(), 14, "{fixes:?}");
    assert!(!fixes.contains(&0.0));
    // Every implementation runs, every claimed agreement holds, every wrong filter is caught.
    let truth = sans_oracle::io::truth::Truth::of_fixture(
        &fixture.join("fixture.toml"),
        &manifest,
        &mission,
    )
    .unwrap();
    assert!(
        matches!(truth.source, sans_oracle::io::truth::TruthSource::File(_)),
        "errors against truth.csv, not the GPS"
    );
    let result = check_mission(
        &manifest.name,
        &fixture.join("fixture.toml"),
        &mission,
        truth,
        &sans_oracle::judge::check::pairs_to_check(&[]).unwrap(),
    )
    .unwrap();
    for p in &result.pairs {
        assert!(p.agrees(), "{} vs {}: {:?}", p.a, p.b, p.outcome);
    }
    assert_eq!(result.controls_passed().count(), 0);
    for id in sans_oracle::registry::ids() {
        let run = common::run(id, &mission, "");
        assert!(run.failure.is_none(), "{id}: {:?}", run.failure);
    }
    // Other spans of the same recording (start_s/end_s): each imports or is refused clearly,
    // never a panic (12 of 154 spans once hit a sample time one rounding step past the data).
    let mapping_text = std::fs::read_to_string(&mapping).unwrap();
    let first_line = std::fs::read_to_string(trials.join("imu.csv"))
        .unwrap()
        .lines()
        .nth(1)
        .unwrap()
        .to_string();
    let header = std::fs::read_to_string(trials.join("imu.csv"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    let column = header
        .split(',')
        .position(|h| h == "t_boot_s")
        .expect("the clock column");
    let t0: f64 = first_line.split(',').nth(column).unwrap().parse().unwrap();
    for (k, (from, length)) in [
        (0.0, 3.0),
        (2.5, 7.3),
        (5.05, 10.05),
        (11.0, 20.0),
        (17.3, 1.7),
        (29.9, 13.33),
        (40.0, 15.0),
        (44.44, 9.99),
    ]
    .into_iter()
    .enumerate()
    {
        let text = mapping_text
            .replace(
                "max_gap_s = 0.5",
                &format!(
                    "max_gap_s = 0.5\nstart_s = {}\nend_s = {}",
                    t0 + from,
                    t0 + from + length
                ),
            )
            .replace(
                "windows = [[0.0, 10.0], [30.0, 35.0]]",
                "windows = [[0.0, 100.0]]",
            );
        let span = dir.path().join(format!("span{k}.toml"));
        std::fs::write(&span, text).unwrap();
        let mut args = vec![
            "fixture".to_string(),
            "add".into(),
            "--name".into(),
            format!("span{k}"),
            "--mapping".into(),
            span.display().to_string(),
            "--fixtures".into(),
            dir.path().display().to_string(),
        ];
        args.extend(FILES.iter().map(|f| trials.join(f).display().to_string()));
        let (code, err) = output(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(
            code == 0 || code == 2,
            "span {from} + {length} s: exit {code}: {err}"
        );
        if code == 0 {
            let m =
                read_mission(&dir.path().join(format!("recorded/span{k}/mission.csv"))).unwrap();
            // The streams may start a little after start_s (the span is their common part).
            let most = (length * 10.0 + 1e-6).floor() as usize + 1;
            assert!(
                m.records.len() <= most && m.records.len() + 10 >= most,
                "span {from} + {length} s: {} records",
                m.records.len()
            );
        }
    }
    let mean_heading =
        mission.records.iter().map(|r| r.wide[7]).sum::<f64>() / mission.records.len() as f64;
    eprintln!("comma2k19-example1: mean magnetometer heading {:.1}° (the reference pose's course is about 2°)", mean_heading.to_degrees());
    assert!(
        (55.0..=70.0).contains(&mean_heading.to_degrees()),
        "mean heading {:.1}°",
        mean_heading.to_degrees()
    );
    // Position error against the reference pose in the dead-reckoning windows.
    let truth = sans_oracle::io::truth::read_truth(&fixture.join("truth.csv")).unwrap();
    assert_eq!(truth.len(), mission.records.len());
    eprintln!("comma2k19-example1: horizontal error against the reference pose (ft), dead reckoning 10–30 s and 35 s–end:");
    for id in sans_oracle::registry::ids() {
        let run = common::run(id, &mission, "");
        let error = |t0: f64, t1: f64| {
            run.states
                .rows
                .iter()
                .zip(&truth)
                .filter(|(_, (t, _, _))| (t0..t1).contains(t))
                .map(|(r, (_, n, e))| (r.values[1].unwrap() - n).hypot(r.values[2].unwrap() - e))
                .fold(0.0f64, f64::max)
        };
        let (a, b) = (error(10.0, 30.0), error(35.0, 1e9));
        eprintln!("  {id:<14} max {a:>9.1} ft (10–30 s)  max {b:>9.1} ft (35 s–end)");
        // The bands docs/guide/trial-data.md states (measured 2026-12-15, about ±25 %): the windscreen
        // magnetometer's 60° heading error dominates; the original variant, whose current is
        // inside the velocity loop, drifts further after the second window.
        let (first, second) = if id.contains("-new") {
            (100.0..=180.0, 150.0..=250.0)
        } else {
            (120.0..=280.0, 300.0..=600.0)
        };
        assert!(
            first.contains(&a) && second.contains(&b),
            "{id}: {a:.1} ft (10–30 s), {b:.1} ft (35 s–end) outside {first:?}, {second:?}"
        );
    }
}

/// A tiny recording in `dir`: `n` rows at 100 Hz of everything the mapping needs.
fn tiny(dir: &Path, n: usize, edit: impl Fn(usize, &mut Vec<String>)) -> Vec<PathBuf> {
    let mut imu = String::from("t,ax,ay,az,p,q,r\n");
    let mut speed = String::from("t,v\n");
    let mut gps = String::from("t,lat,lon\n");
    let mut compass = String::from("t,yaw\n");
    for k in 0..n {
        let t = k as f64 * 0.01;
        let mut row = vec![
            format!("{t}"),
            "0.1".into(),
            "0".into(),
            "-9.8".into(),
            "0".into(),
            "0".into(),
            "0.01".into(),
        ];
        edit(k, &mut row);
        imu += &(row.join(",") + "\n");
        speed += &format!("{t},2.0\n");
        compass += &format!("{t},{}\n", 350.0 + k as f64 * 0.2);
        if k % 10 == 0 {
            gps += &format!("{t},{},{}\n", 37.0 + k as f64 * 1e-7, -122.0);
        }
    }
    let files = [
        ("imu.csv", imu),
        ("speed.csv", speed),
        ("gps.csv", gps),
        ("compass.csv", compass),
    ];
    common::write_files(dir, &files)
}

const TINY_MAPPING: &str = r#"
origin = "test"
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
"#;

fn add(dir: &Path, mapping: &str, sources: &[PathBuf], extra: &[&str]) -> (i32, String) {
    let mapping_path = dir.join("map.toml");
    std::fs::write(&mapping_path, mapping).unwrap();
    let fixtures = dir.join("fixtures");
    let mut args: Vec<String> = vec![
        "fixture".into(),
        "add".into(),
        "--name".into(),
        "tiny".into(),
        "--mapping".into(),
        mapping_path.display().to_string(),
        "--fixtures".into(),
        fixtures.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    args.extend(sources.iter().map(|p| p.display().to_string()));
    output(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn fixture_add_converts_units_and_unwraps_the_heading() {
    let dir = tempfile::tempdir().unwrap();
    let sources = tiny(dir.path(), 400, |_, _| {});
    let (code, err) = add(dir.path(), TINY_MAPPING, &sources, &[]);
    assert_eq!(code, 0, "{err}");
    let fixture = dir.path().join("fixtures/recorded/tiny");
    let mission = read_mission(&fixture.join("mission.csv")).unwrap();
    assert_eq!(mission.records.len(), 40);
    let r = &mission.records[10];
    assert_abs_diff_eq!(r.wide[8], 2.0 * 1852.0 / 3600.0 / 0.3048, epsilon = 1e-9);
    assert_abs_diff_eq!(r.wide[1], 0.1 / 0.3048, epsilon = 1e-9);
    // The compass crosses north (350° + 0.2°/sample): unwrapped, continuous, above 2π.
    let headings: Vec<f64> = mission.records.iter().map(|r| r.wide[7]).collect();
    assert!(
        headings.windows(2).all(|w| (w[1] - w[0]).abs() < 0.1),
        "{headings:?}"
    );
    assert!(headings.last().unwrap() > &std::f64::consts::TAU);
    assert!(mission
        .records
        .iter()
        .filter(|r| r.gps_fix())
        .all(|r| r.time() < 2.0));
    // Never overwritten without --force.
    let (code, err) = add(dir.path(), TINY_MAPPING, &sources, &[]);
    assert_eq!(code, 2);
    assert!(err.contains("already exists; pass --force"), "{err}");
    let (code, err) = add(dir.path(), TINY_MAPPING, &sources, &["--force"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn fixture_add_validates_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let good = tiny(dir.path(), 400, |_, _| {});
    let cases: Vec<(String, Vec<PathBuf>, &str)> = vec![
        (
            TINY_MAPPING.replace(
                r#"columns = ["ax", "ay", "az"]"#,
                r#"columns = ["ax", "ay", "accel_z"]"#,
            ),
            good.clone(),
            "imu.csv:1: column `accel_z` is missing",
        ),
        (
            TINY_MAPPING.replace(r#"unit = "knots""#, r#"unit = "furlongs/fortnight""#),
            good.clone(),
            "speed unit `furlongs/fortnight` is not known",
        ),
        (
            TINY_MAPPING.replace(r#"file = "gps.csv""#, r#"file = "../gps.csv""#),
            good.clone(),
            "must be the plain name",
        ),
        (
            TINY_MAPPING.replace(r#"file = "gps.csv""#, r#"file = "other.csv""#),
            good.clone(),
            "is not among the sources",
        ),
        (
            TINY_MAPPING.replace(r#"frame = "forward-right-down""#, r#"frame = "up-down""#),
            good.clone(),
            "unknown variant `up-down`, expected one of `forward-right-down`",
        ),
    ];
    for (mapping, sources, message) in cases {
        let (code, err) = add(dir.path(), &mapping, &sources, &[]);
        assert_eq!(code, 2, "{message}: {err}");
        assert!(err.contains(message), "expected `{message}` in {err}");
    }
    type Edit = Box<dyn Fn(usize, &mut Vec<String>)>;
    let bad_data: Vec<(Edit, &str)> = vec![
        (
            Box::new(|k, row: &mut Vec<String>| {
                if k == 50 {
                    row[0] = "0.1".into()
                }
            }),
            "imu.csv:52: column `t`: time goes backwards",
        ),
        (
            Box::new(|k, row: &mut Vec<String>| {
                if k == 60 {
                    row[1] = "500".into()
                }
            }),
            "imu.csv:62: column `ax`: 500 is physically implausible (|a| > 10 g)",
        ),
        (
            Box::new(|k, row: &mut Vec<String>| {
                if k == 70 {
                    row[6] = "12".into()
                }
            }),
            "imu.csv:72: column `r`: 12 is physically implausible (|ω| > 10 rad/s)",
        ),
        (
            Box::new(|k, row: &mut Vec<String>| {
                if k == 80 {
                    row[2] = "x".into()
                }
            }),
            "imu.csv:82: column `ay`: expected a finite number, found `x`",
        ),
        (
            Box::new(|k, row: &mut Vec<String>| {
                if k >= 100 {
                    row[0] = format!("{}", k as f64 * 0.01 + 1.0)
                }
            }),
            "imu.csv:102: column `ax`: a gap of 1.010 s after 0.99",
        ),
    ];
    for (edit, message) in bad_data {
        let sub = tempfile::tempdir().unwrap();
        let sources = tiny(sub.path(), 400, edit);
        let (code, err) = add(sub.path(), TINY_MAPPING, &sources, &[]);
        assert_eq!(code, 2, "{message}: {err}");
        assert!(err.contains(message), "expected `{message}` in {err}");
        assert!(
            !sub.path().join("fixtures").exists(),
            "nothing written on error"
        );
    }
    // Latitude out of range.
    let sub = tempfile::tempdir().unwrap();
    let sources = tiny(sub.path(), 400, |_, _| {});
    let gps = std::fs::read_to_string(&sources[2])
        .unwrap()
        .replacen("\n0,37,", "\n0,97,", 1);
    std::fs::write(&sources[2], gps).unwrap();
    let (code, err) = add(sub.path(), TINY_MAPPING, &sources, &[]);
    assert_eq!(code, 2);
    assert!(
        err.contains("gps.csv:2: latitude/longitude (97, -122) out of range"),
        "{err}"
    );
    let (code, err) = output(&[
        "fixture",
        "add",
        "--name",
        "../escape",
        "--mapping",
        "m.toml",
        "x.csv",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("plain folder name"), "{err}");
}

#[test]
fn fixture_add_failure_paths_keep_the_old_fixture_and_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let sources = tiny(dir.path(), 400, |_, _| {});
    let (code, err) = add(dir.path(), TINY_MAPPING, &sources, &[]);
    assert_eq!(code, 0, "{err}");
    let fixture = dir.path().join("fixtures/recorded/tiny");
    let before = common::tree_bytes(&fixture);
    // --force with a mapping that fails leaves the old fixture byte for byte; so do a NaN
    // declination or origin, an origin out of range, and two sources with one file name.
    let nan_declination = TINY_MAPPING.replace(
        "convention = \"compass\"",
        "convention = \"compass\"\ndeclination_deg = nan",
    );
    let nan_origin = TINY_MAPPING.replace(
        "unit = \"deg\"\nwindows",
        "unit = \"deg\"\norigin = [nan, nan]\nwindows",
    );
    let far_origin = TINY_MAPPING.replace(
        "unit = \"deg\"\nwindows",
        "unit = \"deg\"\norigin = [95.0, 0.0]\nwindows",
    );
    let cases: Vec<(String, Vec<PathBuf>, &str)> = vec![
        (
            TINY_MAPPING.replace("unit = \"knots\"", "unit = \"parsecs\""),
            sources.clone(),
            "speed unit `parsecs` is not known",
        ),
        (
            nan_declination,
            sources.clone(),
            "declination_deg and offset_deg must be finite",
        ),
        (
            nan_origin,
            sources.clone(),
            "gps.origin must be two finite numbers",
        ),
        (
            far_origin,
            sources.clone(),
            "gps.origin [95, 0] is out of range",
        ),
        (
            TINY_MAPPING.to_string(),
            [
                sources.clone(),
                vec![dir.path().join("fixtures/recorded/tiny/../../../imu.csv")],
            ]
            .concat(),
            "two sources are named `imu.csv`",
        ),
        (
            TINY_MAPPING.to_string(),
            [sources.clone(), vec![fixture.join("mission.csv")]].concat(),
            "refusing to overwrite an input",
        ),
    ];
    for (mapping, sources, message) in cases {
        let (code, err) = add(dir.path(), &mapping, &sources, &["--force"]);
        assert_eq!(code, 2, "{message}: {err}");
        assert!(err.contains(message), "expected `{message}` in {err}");
        assert_eq!(
            common::tree_bytes(&fixture),
            before,
            "{message}: the old fixture is unchanged"
        );
    }
    // Every stream ends at 1.7 s from a clock at 0 (the last sample time was one rounding
    // step past the data and panicked): imported, or a clear error, never a panic.
    let sub = tempfile::tempdir().unwrap();
    let short = tiny(sub.path(), 171, |_, _| {});
    let (code, err) = add(sub.path(), TINY_MAPPING, &short, &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        read_mission(&sub.path().join("fixtures/recorded/tiny/mission.csv"))
            .unwrap()
            .records
            .len(),
        18,
        "0.0 … 1.7 s at 10 Hz"
    );
    // A file name with two dots is a plain name, not a path.
    let named = sub.path().join("can..speed.csv");
    std::fs::copy(&short[1], &named).unwrap();
    let mapping = TINY_MAPPING.replace("file = \"speed.csv\"", "file = \"can..speed.csv\"");
    let (code, err) = add(
        sub.path(),
        &mapping,
        &[short.clone(), vec![named]].concat(),
        &["--force"],
    );
    assert_eq!(code, 0, "{err}");
}

/// Issue 31: a truth read from the GPS's own file drops what the GPS's validity rules drop
/// (here a no-fix placeholder, status 0 at 0/0), refuses a 0/0 row they let through, and
/// takes the per-stream keys every stream takes; a source's errors name its file's line.
#[test]
fn a_truth_from_the_gps_file_obeys_the_gps_validity_rules() {
    let dir = tempfile::tempdir().unwrap();
    let sources = tiny(dir.path(), 400, |_, _| {});
    let gps = std::fs::read_to_string(&sources[2]).unwrap();
    let mut lines: Vec<String> = gps.lines().map(String::from).collect();
    lines[0] += ",status";
    for line in lines.iter_mut().skip(1) {
        *line += ",3";
    }
    // A placeholder before the first real fix: no fix, at 0/0.
    lines.insert(1, "-0.05,0,0,0".into());
    std::fs::write(&sources[2], lines.join("\n") + "\n").unwrap();
    let truth = "[truth]\nfile = \"gps.csv\"\nkind = \"latlon\"\ncolumns = [\"lat\", \"lon\"]\nunit = \"deg\"\nmax_gap_s = 5.0\nvalid_range = [-180.0, 180.0]\n";
    let mapping = TINY_MAPPING.replace(
        "windows = [[0.0, 2.0]]",
        "windows = [[0.0, 2.0]]\nstatus_column = \"status\"\nstatus_min = 3",
    ) + truth;
    let (code, err) = add(dir.path(), &mapping, &sources, &[]);
    assert_eq!(code, 0, "{err}");
    let written =
        std::fs::read_to_string(dir.path().join("fixtures/recorded/tiny/truth.csv")).unwrap();
    let north: Vec<f64> = written
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(
        north.iter().all(|n| n.abs() < 100.0),
        "the truth stays near the track: {:?}",
        &north[..3]
    );
    // Without the status rule the GPS stream refuses the placeholder, naming its line (2).
    let (code, err) = add(
        dir.path(),
        &(TINY_MAPPING.to_string() + truth),
        &sources,
        &["--force"],
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("gps.csv:2: a fix at latitude 0, longitude 0"),
        "{err}"
    );
    // A gap in the truth longer than its own max_gap_s is named with the line after it.
    let gappy: Vec<String> = lines
        .iter()
        .enumerate()
        .filter(|(k, _)| !(5..=30).contains(k))
        .map(|(_, l)| l.clone())
        .collect();
    std::fs::write(&sources[2], gappy.join("\n") + "\n").unwrap();
    let (code, err) = add(
        dir.path(),
        &mapping.replace("max_gap_s = 5.0", "max_gap_s = 1.0"),
        &sources,
        &["--force"],
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("gps.csv:6: column `lat`: a gap of"), "{err}");
}

/// A bad value on a CSV source's third line (the header first) is named as line 3.
#[test]
fn recording_errors_name_the_files_own_line() {
    let dir = tempfile::tempdir().unwrap();
    let sources = tiny(dir.path(), 400, |_, _| {});
    let gps = std::fs::read_to_string(&sources[2]).unwrap();
    let mut lines: Vec<String> = gps.lines().map(String::from).collect();
    lines[2] = "0.1,x,-122.0".into();
    std::fs::write(&sources[2], lines.join("\n") + "\n").unwrap();
    let (code, err) = add(dir.path(), TINY_MAPPING, &sources, &[]);
    assert_eq!(code, 2);
    assert!(
        err.contains("gps.csv:3: column `lat`: expected a finite number, found `x`"),
        "{err}"
    );
    // The same on a file written with `\r\n` (as Windows tools write ArduPilot logs) or `\r`
    // alone, and a receiver's 0/0 no-fix row on line 2: each named by the file's own line.
    let original: Vec<String> = gps.lines().map(String::from).collect();
    for ending in ["\r\n", "\r"] {
        let mut bad = original.clone();
        bad[2] = "0.1,x,-122.0".into();
        std::fs::write(&sources[2], bad.join(ending) + ending).unwrap();
        let (code, err) = add(dir.path(), TINY_MAPPING, &sources, &[]);
        assert_eq!(code, 2, "{ending:?}");
        assert!(
            err.contains("gps.csv:3: column `lat`: expected a finite number, found `x`"),
            "{ending:?}: {err}"
        );
        let mut null = original.clone();
        let time = null[1].split(',').next().unwrap().to_string();
        null[1] = format!("{time},0,0");
        std::fs::write(&sources[2], null.join(ending) + ending).unwrap();
        let (code, err) = add(dir.path(), TINY_MAPPING, &sources, &[]);
        assert_eq!(code, 2, "{ending:?}");
        assert!(
            err.contains("gps.csv:2: a fix at latitude 0, longitude 0"),
            "{ending:?}: {err}"
        );
    }
}

/// Issue 31's smaller mapping cases: each error names the mapping file (or the data file)
/// and the key, and what was expected.
#[test]
fn mapping_values_that_cannot_work_are_named_with_their_key() {
    let dir = tempfile::tempdir().unwrap();
    let sources = tiny(dir.path(), 400, |_, _| {});
    let gps_section = TINY_MAPPING.find("[gps]").unwrap();
    let degrees_as_1e7 = format!(
        "{}{}",
        &TINY_MAPPING[..gps_section],
        TINY_MAPPING[gps_section..].replacen("unit = \"deg\"", "unit = \"1e-7deg\"", 1)
    );
    for (mapping, expected) in [
        (TINY_MAPPING.replace("licence = \"CC0\"", "licence = \"CC0\"\nrate_hz = 1e-9"), "map.toml: rate_hz = 0.000000001: the common span"),
        (TINY_MAPPING.replace("windows = [[0.0, 2.0]]", "windows = [[0.0, 2.0]]\nhdop_column = \"lat\"\nhdop_max = -1"), "map.toml: [gps] hdop_max = -1: expected a finite number ≥ 0"),
        (TINY_MAPPING.replace("column = \"t\"", "column = \"t\"\nunit = \"fortnight\""), "map.toml: clock unit `fortnight` is not known"),
        (degrees_as_1e7, "gps.csv: every latitude and longitude is within ±180, as degrees are, but [gps] unit = \"1e-7deg\""),
    ] {
        let (code, err) = add(dir.path(), &mapping, &sources, &[]);
        assert_eq!(code, 2, "{expected}: {err}");
        assert!(err.contains(expected), "expected `{expected}` in {err}");
    }
}

/// `fixture add` replaces only an imported fixture, and only with `--force`: a folder of other
/// files at the fixture's place is kept; a source that never ends (`/dev/zero`) is refused at
/// once, naming it.
#[test]
fn fixture_add_replaces_only_an_imported_fixture_and_refuses_endless_sources() {
    let dir = tempfile::tempdir().unwrap();
    let sources = tiny(dir.path(), 400, |_, _| {});
    let place = dir.path().join("fixtures/recorded/tiny");
    std::fs::create_dir_all(&place).unwrap();
    std::fs::write(place.join("mission.csv"), "my own mission").unwrap();
    for force in [&[][..], &["--force"][..]] {
        let (code, err) = add(dir.path(), TINY_MAPPING, &sources, force);
        assert_eq!(code, 2, "{force:?}: {err}");
        assert!(
            err.contains("is not a fixture `sans fixture add` made"),
            "{err}"
        );
        assert_eq!(
            std::fs::read_to_string(place.join("mission.csv")).unwrap(),
            "my own mission"
        );
    }
    #[cfg(target_os = "linux")]
    {
        let other = tempfile::tempdir().unwrap();
        let started = std::time::Instant::now();
        let (code, err) = add(
            other.path(),
            TINY_MAPPING,
            &[sources.clone(), vec![PathBuf::from("/dev/zero")]].concat(),
            &[],
        );
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("/dev/zero: not a regular file (a FIFO or a device)"),
            "{err}"
        );
        // A FIFO nobody writes into: refused at once, not waited on.
        let fifo = other.path().join("gps.fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        assert!(
            made.is_ok_and(|s| s.success()),
            "mkfifo (coreutils) makes the FIFO"
        );
        let (code, err) = add(
            other.path(),
            TINY_MAPPING,
            &[sources.clone(), vec![fifo.clone()]].concat(),
            &[],
        );
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains(&format!("{}: not a regular file", fifo.display())),
            "{err}"
        );
        assert!(started.elapsed() < std::time::Duration::from_secs(30));
    }
}
