//! `sans reproduce`: the thesis's Appendix A regenerated from the literal ports (each figure
//! with its caption's mission, language, variant and gains), and `CLAIMS.md`, one row per
//! claim of chapter IV with its figures, the measured evidence, a verdict and the rule that
//! gave it. Noise claims are judged over many seeds (medians and order-statistic 95 %
//! intervals), never one draw.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context as _;
use rayon::prelude::*;

use crate::implementations::{Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::mission::{field, Mission};
use crate::io::segments::thesis_trajectory;
use crate::io::simulate::{sim_lisp, Current, ThesisNoise};
use crate::io::states::column;
use crate::io::truth::Truth;
use crate::registry::lookup;
use crate::render::plots::{line_plot, Series};

/// One figure of Appendix A (A-5 … A-40): a filter run on one of the thesis missions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figure {
    pub id: &'static str,
    /// `lisp-new`, `lisp-old`, `cpp-new` or `cpp-old`.
    pub implementation: &'static str,
    /// K1 … K4 as the caption gives them.
    pub gains: [f64; 4],
    /// East current, ft/s: 1.0 or 5.0 (A-2, "high current").
    pub current_east: f64,
    pub noise: bool,
}

const fn f(id: &'static str, implementation: &'static str, gains: [f64; 4], current_east: f64, noise: bool) -> Figure {
    Figure { id, implementation, gains, current_east, noise }
}

/// The captions of Appendix A. repeat with the high
/// current (chapter IV compares "Figure with Figure A-11 and A-12" for the
/// current's intensity); the captions themselves do not say which mission each used.
pub const FIGURES: [Figure; 36] = [
    f("A-5", "lisp-new", [0.0, 0.0, 0.5, 0.7], 1.0, false),
    f("A-6", "lisp-old", [0.0, 0.0, 0.5, 0.7], 1.0, false),
    f("A-7", "cpp-new", [0.0, 0.0, 0.5, 0.7], 1.0, false),
    f("A-8", "lisp-new", [0.0, 0.0, 0.1, 0.7], 1.0, false),
    f("A-9", "lisp-new", [0.0, 0.0, 0.1, 0.7], 5.0, false),
    f("A-10", "cpp-new", [0.0, 0.0, 0.1, 0.7], 1.0, false),
    f("A-11", "lisp-old", [0.0, 0.0, 0.1, 0.7], 1.0, false),
    f("A-12", "lisp-old", [0.0, 0.0, 0.1, 0.7], 5.0, false),
    f("A-13", "cpp-old", [0.0, 0.0, 0.1, 0.7], 1.0, false),
    f("A-14", "cpp-old", [0.0, 0.0, 0.1, 0.7], 5.0, false),
    f("A-15", "lisp-new", [0.0, 0.0, 0.7, 0.7], 1.0, false),
    f("A-16", "lisp-old", [0.0, 0.0, 0.7, 0.7], 1.0, false),
    f("A-17", "cpp-new", [0.0, 0.0, 0.7, 0.7], 1.0, false),
    f("A-18", "cpp-old", [0.0, 0.0, 0.7, 0.7], 1.0, false),
    f("A-19", "lisp-new", [0.0, 0.0, 0.5, 0.3], 1.0, false),
    f("A-20", "lisp-old", [0.0, 0.0, 0.5, 0.3], 1.0, false),
    f("A-21", "cpp-new", [0.0, 0.0, 0.5, 0.3], 1.0, false),
    f("A-22", "cpp-old", [0.0, 0.0, 0.5, 0.3], 1.0, false),
    f("A-23", "lisp-new", [0.4, 0.8, 0.5, 0.7], 1.0, false),
    f("A-24", "lisp-new", [0.4, 0.1, 0.5, 0.7], 1.0, false),
    f("A-25", "cpp-new", [0.4, 0.8, 0.5, 0.7], 1.0, false),
    f("A-26", "cpp-new", [0.4, 0.1, 0.5, 0.7], 1.0, false),
    f("A-27", "lisp-new", [0.1, 0.1, 0.5, 0.7], 1.0, false),
    f("A-28", "lisp-old", [0.1, 0.1, 0.5, 0.7], 1.0, false),
    f("A-29", "cpp-new", [0.1, 0.1, 0.5, 0.7], 1.0, false),
    f("A-30", "cpp-old", [0.1, 0.1, 0.5, 0.7], 1.0, false),
    f("A-31", "lisp-new", [0.0, 0.0, 0.5, 0.7], 1.0, true),
    f("A-32", "lisp-new", [0.1, 0.1, 0.5, 0.7], 1.0, true),
    f("A-33", "lisp-new", [0.2, 0.2, 0.5, 0.7], 1.0, true),
    f("A-34", "lisp-new", [0.4, 0.4, 0.5, 0.7], 1.0, true),
    f("A-35", "lisp-new", [0.8, 0.8, 0.5, 0.7], 1.0, true),
    f("A-36", "cpp-new", [0.0, 0.0, 0.5, 0.7], 1.0, true),
    f("A-37", "cpp-new", [0.1, 0.1, 0.5, 0.7], 1.0, true),
    f("A-38", "cpp-new", [0.2, 0.2, 0.5, 0.7], 1.0, true),
    f("A-39", "cpp-new", [0.4, 0.4, 0.5, 0.7], 1.0, true),
    f("A-40", "cpp-new", [0.8, 0.8, 0.5, 0.7], 1.0, true),
];

impl Figure {
    /// The caption in the thesis's words.
    pub fn caption(&self) -> String {
        let variant = if self.implementation.ends_with("new") { "New" } else { "Original" };
        let language = if self.implementation.starts_with("lisp") { "LISP" } else { "C++" };
        let [k1, k2, k3, k4] = self.gains;
        format!("{variant} filter version, {}{language}, K1: {k1:.1}; K2: {k2:.1}; K3: {k3:.1}; K4: {k4:.1} (current 0.5 N, {:.1} E)", if self.noise { "added noise, " } else { "" }, self.current_east)
    }

    pub fn gains(&self) -> GainOverrides {
        let [k1, k2, k3, k4] = self.gains;
        GainOverrides::parse(&format!("k1={k1},k2={k2},k3={k3},k4={k4}")).expect("the captions' gains are valid")
    }
}

/// The thesis mission with a current and, optionally, the thesis's noise drawn with `seed`.
pub fn mission(current_east: f64, noise: bool, seed: u64) -> anyhow::Result<Mission> {
    let current = Current { north: "0.5".into(), east: format!("{current_east:?}") };
    sim_lisp(&thesis_trajectory(), &current, if noise { ThesisNoise::Thesis } else { ThesisNoise::None }, seed)
}

/// The error just before each surfacing (ft), for `implementation` with `gains` on `mission`.
pub fn surfacing_errors(implementation: &str, gains: &GainOverrides, mission: &Mission) -> anyhow::Result<(Vec<f64>, Run)> {
    let run = lookup(implementation)?.run(mission, gains, RunOptions::default())?;
    let errors = crate::studies::sweep::periods_until_stop(&run, mission, &Truth::mission_fields(mission)).iter().map(|p| p.error).collect();
    Ok((errors, run))
}

/// Median and the spread of the values: their 2.5 % and 97.5 % sample quantiles (where 95 %
/// of the runs fall, not an interval of the median: see `tune::median_with_interval`). The
/// median is the same statistic as there (the mean of the middle two of an even count).
pub fn median_and_spread(values: &[f64]) -> (f64, f64, f64) {
    let values: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let q = |p: f64| crate::judge::compare::quantile(&values, p).unwrap_or(f64::NAN);
    (crate::studies::tune::median_with_interval(&values).0, q(0.025), q(0.975))
}

/// The verdict of a claim and the rule that gave it.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    pub quote: &'static str,
    pub figures: &'static str,
    pub evidence: String,
    pub verdict: &'static str,
    pub rule: &'static str,
}

/// The steps `reproduce` reports to its progress bar: the figures, the noise study's settings
/// and chapter V's grid points.
pub fn steps() -> u64 {
    (FIGURES.len() + NOISY_PORTS.len() * NOISY_KS.len() + crate::studies::chapter_five::LEVELS.len() * crate::studies::chapter_five::POINTS) as u64
}

/// Writes the figures, CLAIMS.md and index.html into `dir` (a fresh folder swapped in as a
/// whole); `progress` advances by [`steps`].
pub fn reproduce(dir: &Path, seeds: &[u64], progress: &indicatif::ProgressBar) -> anyhow::Result<Vec<Claim>> {
    let staging = crate::io::atomic::StagedDir::new(dir, crate::io::atomic::Replaces::Made("reproduce"))?;
    mission_figures(staging.path())?;
    progress.set_message("Appendix A's figures");
    let runs: Vec<(Figure, Vec<f64>)> = FIGURES
        .par_iter()
        .map(|fig| {
            let m = mission(fig.current_east, fig.noise, 0)?;
            let (errors, run) = surfacing_errors(fig.implementation, &fig.gains(), &m)?;
            track_figure(staging.path(), fig, &m, &run)?;
            progress.inc(1);
            Ok((*fig, errors))
        })
        .collect::<anyhow::Result<_>>()?;
    progress.set_message(format!("the noise study over {} seeds", seeds.len()));
    let (noisy, bands) = noise_study(seeds, progress)?;
    distribution_figures(staging.path(), &noisy, &bands, seeds.len())?;
    let claims = crate::studies::claims::judge(&runs, &noisy, seeds.len())?;
    progress.set_message("chapter V's question");
    let next_question = crate::studies::chapter_five::study(seeds, progress)?;
    let five = crate::studies::chapter_five::markdown(&next_question, seeds.len());
    let text = format!(
        "{}{five}\n## The figures\n\nEach `A-N.svg` beside this file, with the error just before each surfacing (noise-free, or seed 0 for A-31 … A-40; `A-N-seeds.svg` shows A-31 … A-40 over every seed):\n\n{}",
        crate::studies::claims::markdown(&claims, seeds),
        figure_table(&runs)
    );
    crate::io::atomic::write_bytes(&staging.path().join("CLAIMS.md"), text.as_bytes())?;
    let page = crate::render::reproduce_page::index_html(&claims, seeds, &five, staging.path())?;
    crate::io::atomic::write_bytes(&staging.path().join("index.html"), page.as_bytes())?;
    staging.commit()?;
    Ok(claims)
}

/// Over `seeds`: the error before the first and second surfacing for `lisp-new` and `cpp-new`
/// with K1 = K2 ∈ {0, 0.1, 0.2, 0.4, 0.8} (A-31 … A-40), by (implementation, K1).
pub type NoiseStudy = Vec<((&'static str, f64), [Vec<f64>; 2])>;

/// The ports and gains of the noise study (A-31 … A-40).
pub const NOISY_PORTS: [&str; 2] = ["lisp-new", "cpp-new"];
pub const NOISY_KS: [f64; 5] = [0.0, 0.1, 0.2, 0.4, 0.8];

/// The position error against time over the seeds, per setting of the noise study (same order):
/// (time, 5 %, median, 95 %) at each record.
pub type ErrorBands = Vec<Vec<(f64, f64, f64, f64)>>;

fn noise_study(seeds: &[u64], progress: &indicatif::ProgressBar) -> anyhow::Result<(NoiseStudy, ErrorBands)> {
    let missions: Vec<Mission> = seeds.par_iter().map(|s| mission(1.0, true, *s)).collect::<anyhow::Result<_>>()?;
    let (mut out, mut bands) = (vec![], vec![]);
    for implementation in NOISY_PORTS {
        for k in NOISY_KS {
            let gains = GainOverrides::parse(&format!("k1={k},k2={k},k3=0.5,k4=0.7"))?;
            let runs: Vec<(Vec<f64>, Vec<f64>)> = missions
                .par_iter()
                .map(|m| {
                    let (errors, run) = surfacing_errors(implementation, &gains, m)?;
                    Ok((errors, position_errors(&run, m)))
                })
                .collect::<anyhow::Result<_>>()?;
            // One value per seed, NaN where the run did not reach the period: the seeds stay
            // paired across gain sets.
            let period = |p: usize| runs.iter().map(|e| e.0.get(p).copied().unwrap_or(f64::NAN)).collect::<Vec<f64>>();
            out.push(((implementation, k), [period(0), period(1)]));
            bands.push(band_over_seeds(&missions[0], &runs.iter().map(|r| r.1.as_slice()).collect::<Vec<_>>()));
            progress.inc(1);
        }
    }
    Ok((out, bands))
}

/// Each record's horizontal position error against the mission's truth (NaN past a stop).
fn position_errors(run: &Run, m: &Mission) -> Vec<f64> {
    let truth = Truth::mission_fields(m);
    (0..m.records.len())
        .map(|k| {
            let row = run.states.rows.get(k).map(|r| (r.values[column::NORTH], r.values[column::EAST]));
            match (row, truth.positions.get(k).copied().flatten()) {
                (Some((Some(n), Some(e))), Some((tn, te))) => (n - tn).hypot(e - te),
                _ => f64::NAN,
            }
        })
        .collect()
}

/// Per record, the 5 %, 50 % and 95 % of the errors over the seeds (the missions share their
/// clock: the trajectory is the same, only the noise differs).
fn band_over_seeds(m: &Mission, errors: &[&[f64]]) -> Vec<(f64, f64, f64, f64)> {
    let q = |v: &[f64], p: f64| crate::judge::compare::quantile(v, p).unwrap_or(f64::NAN);
    (0..m.records.len())
        .map(|k| {
            let at: Vec<f64> = errors.iter().filter_map(|e| e.get(k).copied()).collect();
            (m.records[k].time(), q(&at, 0.05), crate::studies::tune::median_with_interval(&at.iter().copied().filter(|v| v.is_finite()).collect::<Vec<_>>()).0, q(&at, 0.95))
        })
        .collect()
}

/// `A-N-seeds.svg` for A-31 … A-40 (the error against time over the seeds) and
/// `surfacing-<port>.svg` (the error before each surfacing against K, as box plots).
fn distribution_figures(dir: &Path, noisy: &NoiseStudy, bands: &ErrorBands, seeds: usize) -> anyhow::Result<()> {
    let m = mission(1.0, true, 0)?;
    let fixes: Vec<f64> = m.records.iter().filter(|r| r.gps_fix()).map(|r| r.time()).collect();
    for (((id, k), _), band) in noisy.iter().zip(bands) {
        let fig = FIGURES.iter().find(|f| f.noise && f.implementation == *id && f.gains[0] == *k).expect("every noisy setting is a figure");
        let name = format!("median, 5–95 % of {seeds} seeds");
        let title = format!("Figure {} over {seeds} seeds: position error, {id}, K1 = K2 = {k}", fig.id);
        crate::render::plots::band_plot(
            &dir.join(format!("{}-seeds.svg", fig.id)),
            &title,
            "time (s)",
            "position error (ft)",
            &[crate::render::plots::Band { name: &name, points: band.clone() }],
            crate::render::plots::surfaced_spans(&fixes),
        )?;
    }
    for id in NOISY_PORTS {
        let mut groups = vec![];
        for p in 0..2 {
            for k in NOISY_KS {
                let v = noisy.iter().find(|((i, kk), _)| *i == id && *kk == k).map(|(_, v)| v[p].clone()).unwrap_or_default();
                groups.push((format!("s{} K={k}", p + 1), v));
            }
        }
        let title = format!("{id}: error before the 1st (s1) and 2nd (s2) surfacing against K1 = K2, {seeds} seeds");
        crate::render::plots::box_plot(&dir.join(format!("surfacing-{id}.svg")), &title, "surfacing and K1 = K2", "error (ft)", &groups)?;
    }
    Ok(())
}

/// A-1 … A-4: the mission's track (both currents), depth and roll.
fn mission_figures(dir: &Path) -> anyhow::Result<()> {
    for (id, east) in [("A-1", 1.0), ("A-2", 5.0)] {
        let m = mission(east, false, 0)?;
        let track: Vec<(f64, f64)> = m.records.iter().map(|r| (r.wide[field::EAST], r.wide[field::NORTH])).collect();
        line_plot(
            &dir.join(format!("{id}.svg")),
            &format!("Figure {id}: Plot of test mission, current set to 0.5 north, {east:.1} east"),
            "east (ft)",
            "north (ft)",
            &[Series { name: "track", points: track }],
            true,
        )?;
    }
    let m = mission(1.0, false, 0)?;
    let against_time = |i: usize, sign: f64| m.records.iter().map(|r| (r.time(), sign * r.wide[i])).collect::<Vec<_>>();
    line_plot(
        &dir.join("A-3.svg"),
        "Figure A-3: Depth profile of test mission, depth plotted as positive number",
        "time (s)",
        "depth (ft)",
        &[Series { name: "depth", points: against_time(field::DEPTH, 1.0) }],
        false,
    )?;
    line_plot(
        &dir.join("A-4.svg"),
        "Figure A-4: Plot of the test mission, roll attitude, angle in radians, time in seconds",
        "time (s)",
        "roll (rad)",
        &[Series { name: "roll", points: against_time(field::ROLL, 1.0) }],
        false,
    )?;
    Ok(())
}

/// A-5 … A-40: the true against the estimated track.
fn track_figure(dir: &Path, fig: &Figure, m: &Mission, run: &Run) -> anyhow::Result<()> {
    let truth: Vec<(f64, f64)> = m.records.iter().map(|r| (r.wide[field::EAST], r.wide[field::NORTH])).collect();
    let estimate: Vec<(f64, f64)> = run.states.rows.iter().filter_map(|r| Some((r.values[column::EAST]?, r.values[column::NORTH]?))).collect();
    let title = format!("Figure {}: {}", fig.id, fig.caption());
    line_plot(&dir.join(format!("{}.svg", fig.id)), &title, "east (ft)", "north (ft)", &[Series { name: "true", points: truth }, Series { name: fig.implementation, points: estimate }], true)
        .with_context(|| format!("figure {}", fig.id))
}

/// The figures' surfacing errors as a Markdown table (the evidence behind the claims).
pub fn figure_table(runs: &[(Figure, Vec<f64>)]) -> String {
    let mut t = String::from("| figure | caption | error before each surfacing (ft) |\n|---|---|---|\n");
    for (fig, errors) in runs {
        let e: Vec<String> = errors.iter().map(|e| format!("{e:.1}")).collect();
        let _ = writeln!(t, "| {} | {} | {} |", fig.id, fig.caption(), e.join(", "));
    }
    t
}
