//! Helpers shared by the conformance tests: every test that runs an implementation on a
//! fixture goes through [`run`], every test that lists fixtures through [`fixtures`].
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use sans_oracle::implementations::{Run, RunOptions};
use sans_oracle::io::gains::GainOverrides;
use sans_oracle::io::manifest::Manifest;
use sans_oracle::io::mission::{read_mission, Mission};
use sans_oracle::registry::lookup;

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn fixture_dir() -> PathBuf {
    root().join("fixtures")
}

/// The originals' folder inside the fixtures.
pub fn originals() -> PathBuf {
    fixture_dir().join("originals/thesis-calm-clean")
}

/// Every fixture manifest under `fixtures/`, sorted.
pub fn fixtures() -> Vec<(PathBuf, Manifest)> {
    let out = sans_oracle::io::manifest::discover_fixtures(&fixture_dir()).unwrap();
    assert!(!out.is_empty(), "no fixture.toml under fixtures/");
    out
}

/// The fixture with the fewest gain sets, at least one where some fixture has one (the
/// cheapest to check that still checks a gain set): for the tests that need one fixture's
/// check, not every fixture's.
pub fn fixture_with_fewest_gain_sets() -> (PathBuf, Manifest) {
    fixtures()
        .into_iter()
        .min_by_key(|(_, m)| (m.gains.is_empty(), m.gains.len()))
        .expect("fixtures() finds at least one")
}

pub fn mission_of(manifest_path: &Path, manifest: &Manifest) -> Mission {
    read_mission(&manifest.mission_path(manifest_path).unwrap()).unwrap()
}

/// A fixture's truth (its truth file, or the mission's fields, or the GPS fixes).
pub fn truth_of(
    manifest_path: &Path,
    manifest: &Manifest,
    mission: &Mission,
) -> sans_oracle::io::truth::Truth {
    sans_oracle::io::truth::Truth::of_fixture(manifest_path, manifest, mission).unwrap()
}

/// Runs `id` with `gains` (e.g. `"k1=0.5"`) and every artifact requested.
pub fn run(id: &str, mission: &Mission, gains: &str) -> Run {
    let implementation = lookup(id).unwrap();
    implementation
        .run(
            mission,
            &GainOverrides::parse(gains).unwrap(),
            RunOptions {
                script: true,
                estimate: id.starts_with("lisp"),
                gps_log: id.starts_with("lisp"),
            },
        )
        .unwrap()
}

/// Writes `(name, text)` files into `dir`; their paths, in order.
pub fn write_files(dir: &Path, files: &[(&str, String)]) -> Vec<PathBuf> {
    files
        .iter()
        .map(|(name, text)| {
            let p = dir.join(name);
            std::fs::write(&p, text).unwrap();
            p
        })
        .collect()
}

/// Whitespace-separated numbers of a text file, line by line.
pub fn table(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(str::to_string).collect())
        .collect()
}

/// The `sans` binary built for the tests.
pub fn sans() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_sans"))
}

/// One row of a snapshot report: every 100th state and each surfacing (the error just before
/// a GPS fix period), rounded so that the report is stable across platforms and libms. Every
/// state column is there, each at the rounding its size calls for (positions 0.01 ft,
/// attitude 10⁻⁴ rad, velocities and currents 10⁻³ ft/s, rate biases 10⁻⁶ rad/s).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct ReportRow {
    pub kind: &'static str,
    pub time: String,
    pub step: String,
    pub north: String,
    pub east: String,
    pub depth: String,
    pub roll: String,
    pub pitch: String,
    pub heading: String,
    pub v_north: String,
    pub v_east: String,
    pub v_down: String,
    pub current_north: String,
    pub current_east: String,
    pub bias_p: String,
    pub bias_q: String,
    pub bias_r: String,
    pub error: String,
}

fn round(x: Option<f64>, decimals: usize) -> String {
    match x {
        None => String::new(),
        Some(x) if x.is_nan() => "NaN".into(),
        Some(x) => {
            let s = format!("{x:.decimals$}");
            // -0.000 and 0.000 are the same report.
            if s.trim_start_matches('-')
                .chars()
                .all(|c| c == '0' || c == '.')
            {
                s.trim_start_matches('-').to_string()
            } else {
                s
            }
        }
    }
}

/// The snapshot row of one state.
fn sample_row(row: &sans_oracle::io::states::StateRow, error: Option<f64>) -> ReportRow {
    use sans_oracle::io::states::column as c;
    let v = |column: usize, decimals: usize| round(row.values[column], decimals);
    ReportRow {
        kind: "sample",
        time: round(Some(row.time()), 1),
        step: row.step.to_string(),
        north: v(c::NORTH, 2),
        east: v(c::EAST, 2),
        depth: v(c::DEPTH, 2),
        roll: v(c::ROLL, 4),
        pitch: v(c::PITCH, 4),
        heading: v(c::HEADING, 4),
        v_north: v(c::V_NORTH, 3),
        v_east: v(c::V_EAST, 3),
        v_down: v(c::V_DOWN, 3),
        current_north: v(c::CURRENT_NORTH, 3),
        current_east: v(c::CURRENT_EAST, 3),
        bias_p: v(c::BIAS_P, 6),
        bias_q: v(c::BIAS_Q, 6),
        bias_r: v(c::BIAS_R, 6),
        error: round(error, 2),
    }
}

/// The snapshot report of a run on its mission.
pub fn report(
    run: &Run,
    mission: &Mission,
    truth: &sans_oracle::io::truth::Truth,
) -> Vec<ReportRow> {
    let metrics = sans_oracle::judge::compare::metrics(run, mission, truth);
    // A summary first, so that a review shows at a glance how the accuracy moved: RMS, max
    // and CEP95 (ft), then the error just before each surfacing; then the decimated states.
    let mut rows = vec![];
    for (what, value) in [
        ("rms", Some(metrics.rms)),
        ("max", Some(metrics.max)),
        ("cep95", metrics.cep95),
    ] {
        rows.push(ReportRow {
            kind: "summary",
            step: what.into(),
            error: round(value, 2),
            ..Default::default()
        });
    }
    for (time, error) in &metrics.before_fix_periods {
        rows.push(ReportRow {
            kind: "surfacing",
            time: round(Some(*time), 1),
            error: round(Some(*error), 2),
            ..Default::default()
        });
    }
    for (k, row) in run.states.rows.iter().enumerate() {
        if k % 100 == 0 || k + 1 == run.states.rows.len() {
            rows.push(sample_row(row, metrics.error.get(k).copied().flatten()));
        }
    }
    if let Some(f) = &run.failure {
        rows.push(ReportRow {
            kind: "failure",
            time: round(Some(f.time), 1),
            step: f.message.clone(),
            ..Default::default()
        });
    }
    rows
}

/// The report as the CSV text insta stores in a snapshot.
pub fn report_csv(rows: &[ReportRow]) -> String {
    let mut w = csv::Writer::from_writer(vec![]);
    for r in rows {
        w.serialize(r).unwrap();
    }
    String::from_utf8(w.into_inner().unwrap()).unwrap()
}

/// Whether an earlier fixture (in path order) has the same mission: its snapshots would be
/// the same, so only the first gets them.
pub fn repeats_an_earlier_mission(manifest_path: &Path, mission: &Mission) -> Option<String> {
    let this = manifest_path.canonicalize().unwrap();
    for (path, manifest) in fixtures() {
        if path.canonicalize().unwrap() >= this {
            return None;
        }
        if mission_of(&path, &manifest) == *mission {
            return Some(manifest.name);
        }
    }
    None
}

/// The implementations that get snapshots.
pub fn snapshot_ids() -> impl Iterator<Item = &'static str> {
    sans_oracle::registry::ids()
}

/// The body of a committed snapshot file (after insta's header).
pub fn snapshot_body(name: &str) -> Option<String> {
    let text = std::fs::read_to_string(root().join("tests/it/snapshots").join(name)).ok()?;
    let body = text.splitn(3, "---\n").nth(2)?;
    Some(body.to_string())
}

/// Two missions agree field by field within single-float tolerance: a running single-float sum
/// of n steps is within `8·ε·S·√(n+1)` of the exact one (ε = 2⁻²⁴; about 14σ of the random
/// walk of half-ulp roundings), with `S = max(1, |x|max)`; for the positions the heading and
/// pitch errors (of the same form) turn every step's increment, so their `S` adds the path
/// length travelled times the largest angle. Times and GPS flags must be equal.
pub fn assert_missions_agree(a: &Mission, b: &Mission) -> Result<(), String> {
    use sans_oracle::io::mission::field as f;
    let e = f32::EPSILON as f64 / 2.0;
    let mut max = [0.0f64; 16];
    let mut path = 0.0f64;
    for (n, (x, y)) in a.records.iter().zip(&b.records).enumerate() {
        if x.single[0] != y.single[0] || x.gps_fix() != y.gps_fix() {
            return Err(format!(
                "record {n}: time {} vs {}, gps {} vs {}",
                x.single[0],
                y.single[0],
                x.gps_fix(),
                y.gps_fix()
            ));
        }
        if n > 0 {
            let p = &a.records[n - 1];
            path += ((x.wide[f::NORTH] - p.wide[f::NORTH]).powi(2)
                + (x.wide[f::EAST] - p.wide[f::EAST]).powi(2)
                + (x.wide[f::DEPTH] - p.wide[f::DEPTH]).powi(2))
            .sqrt();
        }
        for (m, v) in max.iter_mut().zip(&x.single).take(15).skip(1) {
            *m = m.max(v.abs() as f64);
        }
        let angle = max[f::HEADING]
            .max(max[f::PITCH])
            .max(max[f::ROLL])
            .max(1.0);
        for (k, m) in max.iter().enumerate().take(15).skip(1) {
            let mut scale = m.max(1.0);
            if [f::NORTH, f::EAST, f::DEPTH].contains(&k) {
                scale += path * angle;
            }
            let tol = 8.0 * e * scale * ((n + 1) as f64).sqrt();
            let d = (x.single[k] as f64 - y.single[k] as f64).abs();
            if d > tol {
                return Err(format!(
                    "record {n} field {}: {} vs {} (tolerance {tol:e})",
                    sans_oracle::io::mission::FIELDS[k],
                    x.single[k],
                    y.single[k]
                ));
            }
        }
    }
    Ok(())
}

/// A test that cannot run here says so; under CI (`CI=true`, as `.ci/run` runs) it fails
/// instead, so that the gate never passes on a check it did not make.
pub fn skip_or_fail_in_ci(reason: &str) {
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("CI=true and {reason}: this check must run in CI");
    }
    eprintln!("SKIPPED: {reason}");
}

/// What `sans check` says it compared on the fixtures `found`: each fixture under the defaults
/// and each of its gain sets, every must-agree pair.
pub fn check_summary(found: &[(PathBuf, Manifest)]) -> String {
    let sets: usize = found.iter().map(|(_, m)| m.gains.len()).sum();
    let pairs = (found.len() + sets) * sans_oracle::registry::must_agree_pairs().len();
    format!(
        "{} fixtures ({sets} gain sets besides the defaults), {pairs} pairs compared, 0 disagree",
        found.len()
    )
}

/// Every file under `dir`, by path, with its bytes.
pub fn tree_bytes(dir: &std::path::Path) -> Vec<(std::path::PathBuf, Vec<u8>)> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for path in std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().path()) {
            if path.is_dir() {
                stack.push(path);
            } else {
                out.push((path.clone(), std::fs::read(&path).unwrap()));
            }
        }
    }
    out.sort();
    out
}

/// The folder for what the tests of this process share, under cargo's `target/tmp`; the
/// folders of test processes that have ended are removed when a new one starts.
fn shared_dir() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("it-shared");
        std::fs::create_dir_all(&base).unwrap();
        for entry in std::fs::read_dir(&base).unwrap().flatten() {
            let pid = entry.file_name().to_string_lossy().parse::<u32>().ok();
            let ended = pid.is_some_and(|p| !Path::new(&format!("/proc/{p}")).exists());
            if ended && Path::new("/proc/self").exists() {
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
        let dir = base.join(std::process::id().to_string());
        std::fs::create_dir_all(&dir).unwrap();
        dir
    })
}

/// Where the thesis's C++ programs are kept between test runs (`SANS_CPP_CACHE`,
/// tools/cross-check/build-cpp.sh): the cross-check and the outside implementation build
/// eight programs, about 0.9 s of g++ each, that change only with their source.
pub fn cpp_cache() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("cpp")
}

/// One `sans` command's outcome: the folder it wrote, its exit code and its printed text.
#[derive(Debug)]
pub struct Shared {
    pub out: PathBuf,
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

fn shared_run(name: &str, args: &[&str]) -> Shared {
    let out = shared_dir().join(name);
    let o = sans().args(args).arg(&out).output().unwrap();
    Shared {
        out,
        code: o.status.code(),
        stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

/// `sans check --report DIR` on `fixtures/`, plots included, made once per test process: the
/// tests that only read a full check's report and table share it (a full check is the
/// suite's most expensive command). A test that changes a report works on its own copy.
pub fn checked() -> &'static Shared {
    static CHECKED: std::sync::OnceLock<Shared> = std::sync::OnceLock::new();
    CHECKED.get_or_init(|| {
        let fixtures = fixture_dir();
        shared_run(
            "report",
            &[
                "check",
                "--fixtures",
                fixtures.to_str().unwrap(),
                "--report",
            ],
        )
    })
}

/// `sans reproduce --seeds 0..19 --out DIR`, made once per test process and shared as
/// [`checked`] is.
pub fn reproduced() -> &'static Shared {
    static REPRODUCED: std::sync::OnceLock<Shared> = std::sync::OnceLock::new();
    REPRODUCED.get_or_init(|| shared_run("reproduce", &["reproduce", "--seeds", "0..19", "--out"]))
}

/// A copy of the folder `from` at `to` (made).
pub fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// `mission` as a fast vehicle's: its body rates ×40 and its water speed ×12, where at
/// K1 = K2 = 0 the attitude runs free and the reference's own rounding soon parts its runs.
pub fn fast_vehicle(mut mission: Mission) -> Mission {
    use sans_oracle::io::mission::{field, MissionRecord};
    for record in &mut mission.records {
        let mut wide = record.wide;
        for f in [field::P, field::Q, field::R] {
            wide[f] *= 40.0;
        }
        wide[field::WATER_SPEED] *= 12.0;
        *record = MissionRecord::from_wide(wide);
    }
    mission
}
