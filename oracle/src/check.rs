//! `sans check`: every fixture × every pair of implementations that must agree, with a report
//! folder of plots.

use std::path::{Path, PathBuf};

use anyhow::Context as _;

use crate::compare::{compare_runs, context, metrics, Metrics, PairResult};
use crate::gains::Gains;
use crate::implementations::{lookup, Run, RunOptions};
use crate::manifest::{discover_fixtures, Manifest};
use crate::mission::{read_mission, Mission};
use crate::negative::{run_controls, Control};
use crate::plots::{line_plot, Series};
use crate::states::column;
use crate::tolerance::MUST_AGREE;
use crate::truth::Truth;

/// One fixture's results.
pub struct FixtureResult {
    pub name: String,
    pub manifest_path: PathBuf,
    pub pairs: Vec<PairResult>,
    /// Every implementation's run and navigation metrics, by id.
    pub runs: Vec<(String, Run, Metrics)>,
    /// Each negative control against each port: (port, control, result); every one must
    /// disagree.
    pub controls: Vec<(String, Control, PairResult)>,
    /// What the navigation errors are measured against.
    pub truth: Truth,
}

impl FixtureResult {
    /// Negative controls that were not rejected.
    pub fn controls_passed(&self) -> impl Iterator<Item = &(String, Control, PairResult)> {
        self.controls.iter().filter(|c| c.2.agrees())
    }
}

/// The implementations `check` runs: both sides of every must-agree pair.
pub fn checked_ids() -> Vec<&'static str> {
    let mut ids = vec![];
    for (a, b, _) in MUST_AGREE {
        for id in [a, b] {
            if !ids.contains(&id) {
                ids.push(id);
            }
        }
    }
    ids
}

/// Checks one mission: every must-agree pair with each side's default gains.
pub fn check_mission(name: &str, manifest_path: &Path, mission: &Mission, truth: Truth) -> anyhow::Result<FixtureResult> {
    let gains = Gains::default();
    let ctx = context(&gains);
    let mut runs: Vec<(String, Run, Metrics)> = vec![];
    for id in checked_ids() {
        let run = lookup(id)?.run(mission, &gains, RunOptions::default())?;
        let m = metrics(&run, mission, &truth);
        runs.push((id.to_string(), run, m));
    }
    let get = |id: &str| &runs.iter().find(|r| r.0 == id).expect("ran").1;
    let pairs = MUST_AGREE.iter().map(|(a, b, class)| compare_runs(a, get(a), b, get(b), *class, ctx, mission)).collect();
    let mut controls = vec![];
    for port in ["lisp-new", "lisp-old", "cpp-new", "cpp-old"] {
        for (control, result) in run_controls(port, get(port), mission, &gains, ctx)? {
            controls.push((port.to_string(), control, result));
        }
    }
    Ok(FixtureResult { name: name.to_string(), manifest_path: manifest_path.to_path_buf(), pairs, runs, controls, truth })
}

/// Checks every fixture under `dir`.
pub fn check_fixtures(dir: &Path, progress: &dyn Fn(&str)) -> anyhow::Result<Vec<FixtureResult>> {
    let fixtures = discover_fixtures(dir)?;
    anyhow::ensure!(!fixtures.is_empty(), "no fixture.toml under {}", dir.display());
    let mut out = vec![];
    for (path, manifest) in fixtures {
        progress(&manifest.name);
        out.push(check_fixture(&path, &manifest)?);
    }
    Ok(out)
}

/// Checks one fixture.
pub fn check_fixture(path: &Path, manifest: &Manifest) -> anyhow::Result<FixtureResult> {
    let mission = read_mission(&manifest.mission_path(path)?)?;
    let truth = Truth::of_fixture(path, manifest, &mission)?;
    check_mission(&manifest.name, path, &mission, truth)
}

/// Writes the plots of one fixture into `dir`.
pub fn write_plots(result: &FixtureResult, mission: &Mission, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut files = vec![];
    let truth: Vec<(f64, f64)> = result.truth.positions.iter().flatten().map(|(n, e)| (*e, *n)).collect();
    for (id, run, _) in &result.runs {
        let estimated: Vec<(f64, f64)> = run.states.rows.iter().filter_map(|r| Some((r.values[column::EAST]?, r.values[column::NORTH]?))).collect();
        let path = dir.join(format!("{}-track-{}.svg", result.name, id.replace(':', "-")));
        line_plot(&path, &format!("{}: {id}, true and estimated track", result.name), "east (ft)", "north (ft)", &[Series { name: "true", points: truth.clone() }, Series { name: id, points: estimated }], true)?;
        files.push(path);
    }
    let times: Vec<f64> = mission.records.iter().map(|r| r.time()).collect();
    let errors: Vec<Series> = result
        .runs
        .iter()
        .map(|(id, _, m)| Series { name: id, points: times.iter().copied().zip(m.error.iter().copied()).filter_map(|(t, e)| Some((t, e?))).collect() })
        .collect();
    let path = dir.join(format!("{}-error.svg", result.name));
    line_plot(&path, &format!("{}: horizontal position error", result.name), "time (s)", "error (ft)", &errors, false)?;
    files.push(path);
    let names: Vec<String> = result.pairs.iter().map(|p| format!("{} − {}", p.a, p.b)).collect();
    let differences: Vec<Series> = result
        .pairs
        .iter()
        .zip(&names)
        .map(|(p, name)| {
            let get = |id: &str| &result.runs.iter().find(|r| r.0 == id).expect("ran").1;
            let (a, b) = (get(&p.a), get(&p.b));
            let points = a
                .states
                .rows
                .iter()
                .zip(&b.states.rows)
                .filter_map(|(x, y)| {
                    let d = (x.values[column::NORTH]? - y.values[column::NORTH]?).hypot(x.values[column::EAST]? - y.values[column::EAST]?);
                    Some((x.time(), d))
                })
                .collect();
            Series { name, points }
        })
        .collect();
    let path = dir.join(format!("{}-divergence.svg", result.name));
    line_plot(&path, &format!("{}: position difference between implementations that must agree", result.name), "time (s)", "difference (ft)", &differences, false)?;
    files.push(path);
    Ok(files)
}
