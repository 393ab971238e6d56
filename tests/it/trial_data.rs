//! Trial data as it comes: recordings of the common layouts, made by hand here with every
//! expected value worked out, import truthfully; the README's fixture workflow, followed on a
//! copy of `fixtures/`, keeps `sans check` green; a sim-ref fixture's errors are against its
//! truth, not its noisy GPS.

use crate::common;

use approx::assert_abs_diff_eq;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use common::{root, sans};
use sans_oracle::io::manifest::Manifest;
use sans_oracle::io::mission::{field, read_mission};

const G: f64 = 9.80665;
const FEET: f64 = 1.0 / 0.3048;
/// Metres per degree of latitude near 47° N (WGS-84 meridian radius ≈ 6 367 km): used only
/// to lay the hand-made GPS track; the assertions allow 1 %.
const METRES_PER_DEGREE: f64 = 111_200.0;

fn output(args: &[&str]) -> (i32, String) {
    let out = sans().args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout),
    )
}

/// A phone logger's recording of a vehicle driving due east at 2 m/s for `seconds`, the
/// phone lying flat, screen up, its top towards the bow: phone axes x = right (south),
/// y = forward (east), z = up. The clock is in ns from 1.7e18 (boot time of a logger).
/// The orientation is Android's rotation vector: phone → ENU, here a −90° turn about up,
/// (w, x, y, z) = (cos 45°, 0, 0, −sin 45°). GPS at 1 Hz with a hole of 4 s (no samples at t = 5, 6, 7 s), and a
/// first row that is a no-fix placeholder at 0/0 with fix type 0.
fn phone_recording(dir: &Path, seconds: usize) -> Vec<PathBuf> {
    let t0: u64 = 1_700_000_000_000_000_000;
    let ns = |t: f64| t0 + (t * 1e9).round() as u64;
    let mut imu = String::from("time_ns,ax,ay,az,gx,gy,gz\n");
    for k in 0..=seconds * 100 {
        let t = k as f64 * 0.01;
        // At rest on a level road the accelerometer reads +g along phone up (z); a small
        // forward (y) acceleration of 0.1 m/s² and a yaw rate of 0.01 rad/s about up.
        writeln!(imu, "{},0.0,0.1,{G},0.0,0.0,0.01", ns(t)).unwrap();
    }
    let mut orientation = String::from("time_ns,qw,qx,qy,qz\n");
    let h = std::f64::consts::FRAC_1_SQRT_2;
    for k in 0..=seconds * 50 {
        writeln!(orientation, "{},{h},0.0,0.0,{}", ns(k as f64 * 0.02), -h).unwrap();
    }
    let mut speed = String::from("time_ns,speed_mps\n");
    for k in 0..=seconds * 10 {
        writeln!(speed, "{},2.0", ns(k as f64 * 0.1)).unwrap();
    }
    let mut gps = String::from("time_ns,lat,lon,fix_type\n");
    writeln!(gps, "{},0.0,0.0,0", ns(0.0)).unwrap();
    let (lat0, lon0) = (47.0f64, 8.0f64);
    for s in 1..=seconds {
        if (5..8).contains(&s) {
            continue;
        }
        let east = 2.0 * s as f64;
        let lon = lon0 + east / (METRES_PER_DEGREE * lat0.to_radians().cos());
        writeln!(gps, "{},{lat0},{lon},3", ns(s as f64)).unwrap();
    }
    let files = [
        ("imu.csv", imu),
        ("orientation.csv", orientation),
        ("speed.csv", speed),
        ("gps.csv", gps),
    ];
    common::write_files(dir, &files)
}

const PHONE_MAPPING: &str = r#"
origin = "hand-made phone recording (tests/it/trial_data.rs)"
licence = "CC0"
rate_hz = 10.0
max_gap_s = 0.5
start_s = 1700000000.5

[clock]
column = "time_ns"
unit = "ns"

[accelerations]
file = "imu.csv"
columns = ["ax", "ay", "az"]
unit = "m/s2"
# body forward = phone +y, right = phone +x, down = phone −z
axes = ["+y", "+x", "-z"]

[rates]
file = "imu.csv"
columns = ["gx", "gy", "gz"]
unit = "rad/s"
axes = ["+y", "+x", "-z"]

[speed]
file = "speed.csv"
column = "speed_mps"
unit = "m/s"
kind = "ground"

[heading]
source = "quaternion"
file = "orientation.csv"
columns = ["qw", "qx", "qy", "qz"]
order = "wxyz"
reference = "enu"
axes = ["+y", "+x", "-z"]
declination_deg = 2.0

[gps]
file = "gps.csv"
latitude = "lat"
longitude = "lon"
unit = "deg"
status_column = "fix_type"
status_min = 2
max_gap_s = 3.5
windows = [[0.0, 100.0]]
interval_s = 1.0
"#;

fn add(fixtures: &Path, name: &str, mapping: &Path, sources: &[PathBuf]) -> (i32, String) {
    let mut args: Vec<String> = ["fixture", "add", "--name", name, "--mapping"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.push(mapping.display().to_string());
    args.push("--fixtures".into());
    args.push(fixtures.display().to_string());
    args.extend(sources.iter().map(|s| s.display().to_string()));
    output(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

#[test]
fn a_phone_recording_imports_with_a_truthful_mapping() {
    let dir = tempfile::tempdir().unwrap();
    let sources = phone_recording(dir.path(), 12);
    let mapping = dir.path().join("phone.mapping.toml");
    std::fs::write(&mapping, PHONE_MAPPING).unwrap();
    let fixtures = dir.path().join("fixtures");
    let (code, err) = add(&fixtures, "phone", &mapping, &sources);
    assert_eq!(code, 0, "{err}");
    // The speed is over ground: said on screen and recorded.
    assert!(err.contains("warning: the speed is ground speed"), "{err}");
    assert!(
        err.contains("preflight: span: recording clock 1700000000.500"),
        "{err}"
    );
    assert!(
        err.contains("preflight: GPS:") && err.contains("1 dropped as invalid"),
        "{err}"
    );
    let manifest = Manifest::read(&fixtures.join("recorded/phone/fixture.toml")).unwrap();
    assert_eq!(manifest.speed.as_deref(), Some("ground"));
    assert_eq!(manifest.dropped.get("gps"), Some(&1), "the 0/0 no-fix row");
    let mission = read_mission(&fixtures.join("recorded/phone/mission.csv")).unwrap();
    // start_s cuts the first 0.5 s: 12 − 0.5 = 11.5 s at 10 Hz.
    assert_eq!(mission.records.len(), 116);
    let r = &mission.records[20];
    // Axes: forward = +y (0.1 m/s²), right = +x (0), down = −z (−g), in ft/s².
    assert_abs_diff_eq!(r.wide[field::AX], 0.1 * FEET, epsilon = 1e-9);
    assert!(r.wide[field::AY].abs() < 1e-12);
    assert!((r.wide[field::AZ] + G * FEET).abs() < 1e-9);
    // The yaw rate about phone up is −r about body down.
    assert!((r.wide[field::R] + 0.01).abs() < 1e-12);
    // Quaternion → heading: the bow points east, 90°, plus 2° declination.
    assert_abs_diff_eq!(r.wide[field::HEADING].to_degrees(), 92.0, epsilon = 1e-9);
    assert_abs_diff_eq!(r.wide[field::WATER_SPEED], 2.0 * FEET, epsilon = 1e-9);
    // The 0/0 row is dropped by its fix type, so the origin is the first real fix (recording
    // t = 1 s, 2 m east of the start). Mission time t is recording time t + 0.5 s; a fix
    // record once a mission second, where the GPS has a sample on both sides no more than
    // 3.5 s apart: recording 1.5, 2.5, 3.5 s (fixes at 1…4 s), none in the 4-s hole between
    // the fixes at 4 and 8 s, then 8.5 … 11.5 s; recording 0.5 s is before the first fix.
    let fixes: Vec<&_> = mission.records.iter().filter(|r| r.gps_fix()).collect();
    let times: Vec<f64> = fixes
        .iter()
        .map(|r| (r.time() * 10.0).round() / 10.0)
        .collect();
    assert_eq!(times, vec![1.0, 2.0, 3.0, 8.0, 9.0, 10.0, 11.0]);
    for f in &fixes {
        let expected_east = 2.0 * (f.time() + 0.5 - 1.0) * FEET;
        assert!(
            (f.wide[field::EAST] - expected_east).abs() < 0.01 * expected_east.abs().max(1.0),
            "{} vs {expected_east}",
            f.wide[field::EAST]
        );
        assert!(f.wide[field::NORTH].abs() < 0.5);
    }
}

#[test]
fn bad_gps_and_mappings_are_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let sources = phone_recording(dir.path(), 12);
    let fixtures = dir.path().join("fixtures");
    let cases = [
        // Without its validity column the 0/0 row would be used: an error naming its line.
        (
            PHONE_MAPPING.replace("status_column = \"fix_type\"\nstatus_min = 2\n", ""),
            "gps.csv:2: a fix at latitude 0, longitude 0",
        ),
        (
            PHONE_MAPPING.replace("unit = \"ns\"", "unit = \"fortnights\""),
            "clock unit `fortnights` is not known; expected s, ms, us or ns",
        ),
        (
            PHONE_MAPPING.replace(
                "axes = [\"+y\", \"+x\", \"-z\"]\n\n[rates]",
                "axes = [\"+y\", \"+x\", \"+z\"]\n\n[rates]",
            ),
            "left-handed",
        ),
        (
            PHONE_MAPPING.replace("order = \"wxyz\"", "order = \"zyxw\""),
            "unknown variant `zyxw`, expected `wxyz` or `xyzw`",
        ),
        (
            PHONE_MAPPING.replace("windows = [[0.0, 100.0]]", "windows = [[50.0, 100.0]]"),
            "no GPS fix falls inside the declared windows",
        ),
        (
            PHONE_MAPPING.replace("max_gap_s = 0.5", "max_gap_s = 0.001"),
            "longer than max_gap_s = 0.001",
        ),
        (
            PHONE_MAPPING.replace("kind = \"ground\"", "kind = \"warp\""),
            "unknown variant `warp`, expected one of `water`, `ground`, `air`",
        ),
        (
            PHONE_MAPPING.replace(
                "start_s = 1700000000.5",
                "start_s = 1700000000.5\nend_s = 1700000000.0",
            ),
            "end_s",
        ),
        (
            PHONE_MAPPING.replace("status_min = 2\n", ""),
            "status_column and status_min go together",
        ),
    ];
    for (text, expected) in cases {
        let mapping = dir.path().join("bad.mapping.toml");
        std::fs::write(&mapping, &text).unwrap();
        let (code, err) = add(&fixtures, "bad", &mapping, &sources);
        assert_eq!(code, 2, "{expected}: {err}");
        assert!(err.contains(expected), "expected `{expected}` in: {err}");
        assert!(
            err.contains("bad.mapping.toml: ") || err.contains(".csv:"),
            "the error names the mapping or the data file: {err}"
        );
        assert!(
            !fixtures.join("recorded/bad").exists(),
            "{expected}: nothing is written"
        );
    }
}

/// An NMEA marine log (GPS, gyro compass, water-speed log) with a leading receive time, and
/// the IMU as CSV on the same logger clock (s).
fn marine_recording(dir: &Path, seconds: usize, corrupt_line: Option<usize>) -> Vec<PathBuf> {
    let sentence = |body: String| format!("${body}*{:02X}", body.bytes().fold(0u8, |a, b| a ^ b));
    let mut imu = String::from("t,ax,ay,az,p,q,r\n");
    for k in 0..=seconds * 50 {
        writeln!(imu, "{},0.0,0.0,-1.0,0.0,0.0,0.0", 100.0 + k as f64 * 0.02).unwrap();
    }
    let mut nmea = String::new();
    for k in 0..=seconds * 10 {
        let t = 100.0 + k as f64 * 0.1;
        // Due north at 3 knots through the water; heading 0.5° true from the gyro.
        writeln!(nmea, "{t:.1},{}", sentence("HEHDT,0.5,T".into())).unwrap();
        writeln!(
            nmea,
            "{t:.1},{}",
            sentence("VWVHW,0.5,T,,M,3.0,N,5.6,K".into())
        )
        .unwrap();
        if k % 10 == 0 {
            let north_m = 3.0 * 1852.0 / 3600.0 * (k as f64 / 10.0);
            let minutes = 30.0 + north_m / METRES_PER_DEGREE * 60.0;
            writeln!(
                nmea,
                "{t:.1},{}",
                sentence(format!(
                    "GPGGA,1200{:02}.00,50{minutes:09.6},N,00100.0000,W,1,08,0.9,0.0,M,45.0,M,,",
                    k / 10
                ))
            )
            .unwrap();
        }
    }
    if let Some(line) = corrupt_line {
        let mut lines: Vec<String> = nmea.lines().map(str::to_string).collect();
        lines[line] = lines[line].replacen("HEHDT,0.5", "HEHDT,9.5", 1);
        nmea = lines.join("\n") + "\n";
    }
    let files = [("imu.csv", imu), ("bridge.nmea", nmea)];
    common::write_files(dir, &files)
}

const MARINE_MAPPING: &str = r#"
origin = "hand-made marine log (tests/it/trial_data.rs)"
licence = "CC0"

[clock]
column = "t"
unit = "s"

[accelerations]
file = "imu.csv"
columns = ["ax", "ay", "az"]
unit = "g"
frame = "forward-right-down"

[rates]
file = "imu.csv"
columns = ["p", "q", "r"]
unit = "deg/s"
frame = "forward-right-down"

[speed]
file = "bridge.nmea"
format = "nmea"
time_column = "receive"
column = "VHW.speed_knots"
unit = "knots"

[heading]
source = "compass"
file = "bridge.nmea"
format = "nmea"
time_column = "receive"
column = "HDT.heading_deg"
unit = "deg"
convention = "compass"

[gps]
file = "bridge.nmea"
format = "nmea"
time_column = "receive"
latitude = "GGA.latitude"
longitude = "GGA.longitude"
status_column = "GGA.quality"
status_min = 1
hdop_column = "GGA.hdop"
hdop_max = 2.0
unit = "deg"
max_gap_s = 1.5
windows = [[0.0, 3.0]]
"#;

#[test]
fn an_nmea_marine_log_imports_and_a_bad_checksum_is_dropped_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    // Line 4 (0-based 3) is an HDT whose heading was altered after its checksum was made.
    let sources = marine_recording(dir.path(), 10, Some(3));
    let mapping = dir.path().join("marine.mapping.toml");
    std::fs::write(&mapping, MARINE_MAPPING).unwrap();
    let fixtures = dir.path().join("fixtures");
    let (code, err) = add(&fixtures, "marine", &mapping, &sources);
    assert_eq!(code, 0, "{err}");
    let manifest = Manifest::read(&fixtures.join("recorded/marine/fixture.toml")).unwrap();
    assert_eq!(
        manifest.dropped.get("heading"),
        Some(&1),
        "the corrupted HDT, never read: {:?}",
        manifest.dropped
    );
    let mission = read_mission(&fixtures.join("recorded/marine/mission.csv")).unwrap();
    assert_eq!(mission.records.len(), 101);
    for r in &mission.records {
        assert_abs_diff_eq!(r.wide[field::HEADING].to_degrees(), 0.5, epsilon = 1e-9);
        assert_abs_diff_eq!(
            r.wide[field::WATER_SPEED],
            3.0 * 1852.0 / 3600.0 * FEET,
            epsilon = 1e-9
        );
        assert!(
            (r.wide[field::AZ] + 32.2185).abs() < 1e-9,
            "1 g in the thesis's g"
        );
    }
    // Fixes at 0, 1, 2 s (the window), each 3 knots × 1 s further north.
    let fixes: Vec<_> = mission.records.iter().filter(|r| r.gps_fix()).collect();
    assert_eq!(fixes.len(), 3);
    for (k, f) in fixes.iter().enumerate() {
        let north = 3.0 * 1852.0 / 3600.0 * k as f64 * FEET;
        assert_abs_diff_eq!(f.wide[field::NORTH], north, epsilon = 0.01 * north.max(1.0));
    }
}

#[test]
fn the_readme_fixture_workflow_keeps_the_gate_green_on_a_copy_of_the_fixtures() {
    // The guide's commands, as written there.
    let guide = std::fs::read_to_string(root().join("docs/guide/trial-data.md")).unwrap();
    let section = guide
        .split("# Adding a fixture from trial data")
        .nth(1)
        .unwrap();
    let section = &section[..section.find("\n## ").unwrap_or(section.len())];
    assert!(
        section.contains("sans fixture add") || section.contains("-- fixture add"),
        "the guide shows `fixture add`"
    );
    assert!(
        section.contains("sans review --accept"),
        "the guide's review step accepts the new snapshots"
    );
    assert!(
        section.contains("sans check --fixtures") || section.contains("-- check --fixtures"),
        "the guide checks the fixtures"
    );
    // Followed on a copy of fixtures/ with a short hand-made recording.
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("fixtures");
    common::copy_tree(&common::fixture_dir(), &copy);
    let recording = dir.path().join("recording");
    std::fs::create_dir(&recording).unwrap();
    let sources = phone_recording(&recording, 30);
    let mapping = recording.join("phone.mapping.toml");
    std::fs::write(
        &mapping,
        PHONE_MAPPING.replace(
            "windows = [[0.0, 100.0]]",
            "windows = [[0.0, 10.0], [25.0, 30.0]]",
        ),
    )
    .unwrap();
    let (code, err) = add(&copy, "phone-trial", &mapping, &sources);
    assert_eq!(code, 0, "{err}");
    let report = dir.path().join("report");
    let (code, out) = output(&[
        "check",
        "--fixtures",
        &copy.display().to_string(),
        "--report",
        &report.display().to_string(),
        "--no-plots",
    ]);
    assert_eq!(code, 0, "{out}");
    let found = sans_oracle::io::manifest::discover_fixtures(&copy).unwrap();
    assert!(out.contains(&common::check_summary(&found)), "{out}");
    let records = read_mission(&copy.join("recorded/phone-trial/mission.csv"))
        .unwrap()
        .records
        .len();
    let rows: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("phone-trial "))
        .collect();
    assert_eq!(
        rows.len(),
        sans_oracle::registry::must_agree_pairs().len(),
        "{out}"
    );
    for row in rows {
        assert!(
            row.split_whitespace().any(|w| w == records.to_string()),
            "every pair on all {records} rows: {row}"
        );
    }
    // The snapshot step: the new fixture's reports build (the snapshot test globs every
    // fixture.toml), as `.snap.new` for `sans review --accept` (tested end to end in
    // `snapshots::sans_review_accepts_and_rejects_as_insta_expects`).
    let manifest_path = copy.join("recorded/phone-trial/fixture.toml");
    let manifest = Manifest::read(&manifest_path).unwrap();
    let mission = common::mission_of(&manifest_path, &manifest);
    let truth = common::truth_of(&manifest_path, &manifest, &mission);
    assert_eq!(
        truth.source,
        sans_oracle::io::truth::TruthSource::GpsFixesOnly,
        "no reference pose: measured against the fixes"
    );
    for id in common::snapshot_ids() {
        let rows = common::report(&common::run(id, &mission, ""), &mission, &truth);
        assert!(
            rows.iter().any(|r| r.kind == "surfacing"),
            "{id}: the error before the second period of fixes is reported"
        );
    }
}

#[test]
fn a_sim_ref_fixture_with_gps_noise_is_measured_against_its_truth() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("noisy");
    std::fs::create_dir(&f).unwrap();
    let (out, manifest_path) = (f.join("mission.csv"), f.join("fixture.toml"));
    let model = root().join("examples/noise-model.toml");
    let (code, err) = output(&[
        "simulate",
        "--generator",
        "sim-ref",
        "--noise-model",
        &model.display().to_string(),
        "--out",
        &out.display().to_string(),
        "--manifest",
        &manifest_path.display().to_string(),
    ]);
    assert_eq!(code, 0, "{err}");
    let manifest = Manifest::read(&manifest_path).unwrap();
    assert_eq!(manifest.truth.as_deref(), Some("truth.csv"));
    let mission = read_mission(&out).unwrap();
    let truth = common::truth_of(&manifest_path, &manifest, &mission);
    // On fix records the mission's position fields are the noisy GPS; the truth differs.
    let differs = mission
        .records
        .iter()
        .zip(&truth.positions)
        .filter(|(r, t)| {
            r.gps_fix()
                && t.is_some_and(|(n, e)| n != r.wide[field::NORTH] || e != r.wide[field::EAST])
        })
        .count();
    assert!(differs > 0, "the GPS noise shows on fix records");
    let run = common::run("ref-new:clean", &mission, "");
    let against_truth = sans_oracle::judge::compare::metrics(&run, &mission, &truth);
    let against_gps = sans_oracle::judge::compare::metrics(
        &run,
        &mission,
        &sans_oracle::io::truth::Truth::mission_fields(&mission),
    );
    assert_ne!(
        against_truth.error, against_gps.error,
        "check's errors are against the truth"
    );
}

#[test]
fn velocity_speed_euler_yaw_own_time_columns_and_valid_ranges() {
    let dir = tempfile::tempdir().unwrap();
    let mut sources = phone_recording(dir.path(), 12);
    // A velocity log on its own millisecond clock (the same instant as the ns clock), with
    // one invalid-marker row; a yaw output in the ENU convention (0 = east).
    let ms0: u64 = 1_700_000_000_000;
    let mut vel = String::from("stamp_ms,vn,ve\n");
    for k in 0..=120u64 {
        let ve = if k == 60 { -999.0 } else { 2.0 };
        writeln!(vel, "{},0.0,{ve}", ms0 + k * 100).unwrap();
    }
    let mut yaw = String::from("time_ns,yaw_deg\n");
    for k in 0..=120u64 {
        writeln!(
            yaw,
            "{},0.0",
            1_700_000_000_000_000_000u64 + k * 100_000_000
        )
        .unwrap();
    }
    // |ax| > g for half a second (recording 2.0–2.5 s): the preflight names it.
    let imu = std::fs::read_to_string(&sources[0]).unwrap();
    let imu: String = imu
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if (201..251).contains(&i) {
                l.replacen(",0.0,0.1,", ",0.0,10.5,", 1) + "\n"
            } else {
                l.to_string() + "\n"
            }
        })
        .collect();
    std::fs::write(&sources[0], imu).unwrap();
    for (name, text) in [("velocity.csv", vel), ("yaw.csv", yaw)] {
        std::fs::write(dir.path().join(name), text).unwrap();
        sources.push(dir.path().join(name));
    }
    let speed = "[speed]\nfile = \"speed.csv\"\ncolumn = \"speed_mps\"\nunit = \"m/s\"\nkind = \"ground\"\n";
    let velocity = "[speed]\nfile = \"velocity.csv\"\nsource = \"velocity\"\ncolumns = [\"vn\", \"ve\"]\nunit = \"m/s\"\ntime_column = \"stamp_ms\"\ntime_unit = \"ms\"\nvalid_range = [-50.0, 50.0]\nmax_gap_s = 0.25\n";
    let heading_start = PHONE_MAPPING.find("[heading]").unwrap();
    let gps_start = PHONE_MAPPING.find("[gps]").unwrap();
    let euler = "[heading]\nsource = \"euler\"\nfile = \"yaw.csv\"\ncolumn = \"yaw_deg\"\nunit = \"deg\"\nconvention = \"enu-yaw\"\noffset_deg = 1.0\n\n";
    let text = format!(
        "{}{euler}{}",
        &PHONE_MAPPING[..heading_start],
        &PHONE_MAPPING[gps_start..]
    )
    .replace(speed, velocity);
    assert!(text.contains("source = \"velocity\"") && text.contains("source = \"euler\""));
    let mapping = dir.path().join("velocity.mapping.toml");
    std::fs::write(&mapping, text).unwrap();
    let fixtures = dir.path().join("fixtures");
    let (code, err) = add(&fixtures, "velocity", &mapping, &sources);
    assert_eq!(code, 0, "{err}");
    assert!(
        !err.contains("warning: the speed"),
        "water speed by default: {err}"
    );
    assert!(
        err.contains("preflight: |ax| > g on") && err.contains("lisp-* stop there"),
        "{err}"
    );
    let manifest = Manifest::read(&fixtures.join("recorded/velocity/fixture.toml")).unwrap();
    assert_eq!(manifest.dropped.get("speed"), Some(&1), "the −999 row");
    let mission = read_mission(&fixtures.join("recorded/velocity/mission.csv")).unwrap();
    for r in &mission.records {
        // |(0, 2)| m/s, bridged across the dropped row (0.2 s, within 0.25 s).
        assert_abs_diff_eq!(r.wide[field::WATER_SPEED], 2.0 * FEET, epsilon = 1e-9);
        // ENU yaw 0 is east: 90° clockwise from north, plus the 1° offset.
        assert_abs_diff_eq!(r.wide[field::HEADING].to_degrees(), 91.0, epsilon = 1e-9);
    }
}
