//! `sans tune`: the gains that minimise a declared objective over a set of missions, by a
//! coarse grid and then a local refinement, reported with a confidence interval of the
//! objective, its sensitivity around the optimum, and the same objective on held-out seeds
//! (so that an optimum fitted to the draws shows).
//!
//! The objective of a gain set is the median over the missions of a per-mission score (default:
//! the mean over the GPS-fix periods of the error just before the period's first fix, the
//! thesis's yardstick, against the truth). A run that stops scores +∞: such gains are never
//! chosen. The interval is the order-statistic 95 % CI of that median (ranks
//! n/2 ± 1.96·√n/2, distribution-free).

use rayon::prelude::*;

use crate::implementations::RunOptions;
use crate::io::gains::{GainOverrides, MAX_GAIN};
use crate::judge::negative::lookup;
use crate::studies::sweep::{fix_periods, Grid, SweepMission};

impl Objective {
    /// The name `--objective` takes (clap's, so the two cannot drift).
    pub fn name(self) -> String {
        clap::ValueEnum::to_possible_value(&self)
            .expect("no variant is skipped")
            .get_name()
            .to_string()
    }
}

/// What a mission's run is scored by (smaller is better).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Objective {
    /// The mean over fix periods of the error just before each period's first fix.
    MeanFix,
    /// The error just before the first fix period.
    FirstFix,
    /// The RMS error over every submerged leg.
    Rms,
    /// The largest error over the submerged legs.
    Max,
}

/// One gain set's objective over a mission set.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The tuned gains' values, in the grid's order of names.
    pub values: Vec<(String, f64)>,
    /// Each mission's score.
    pub scores: Vec<f64>,
    pub median: f64,
    /// The order-statistic 95 % CI of the median.
    pub low: f64,
    pub high: f64,
}

/// The outcome of a tuning.
#[derive(Debug, Clone, PartialEq)]
pub struct Tuning {
    pub coarse: Vec<Evaluation>,
    /// The refinement's accepted steps, from the grid's best to the optimum.
    pub path: Vec<Evaluation>,
    pub best: Evaluation,
    /// For each tuned gain: the objective one grid spacing below and above the optimum
    /// (`None` outside 0 … MAX_GAIN).
    pub sensitivity: Vec<(String, f64, Option<Evaluation>, Option<Evaluation>)>,
    /// The optimum and the implementation's defaults on the held-out missions.
    pub holdout: Option<(Evaluation, Evaluation)>,
}

/// What to tune: the implementation, the grid (its axes are the tuned gains, its ties follow
/// them), the objective and how many refinement rounds.
/// The most refinement rounds `--rounds` takes: each halves the step, so 60 reach a double's
/// resolution.
pub const MAX_ROUNDS: usize = 60;
/// The most mission records a tuning holds at once (training and held-out missions: about
/// 4 GB).
pub const MAX_HELD_RECORDS: u64 = 20_000_000;

pub struct Study<'a> {
    pub implementation: &'a str,
    pub grid: &'a Grid,
    pub objective: Objective,
    pub rounds: usize,
}

/// A run's score on one mission.
fn score(
    objective: Objective,
    implementation: &str,
    gains: &GainOverrides,
    m: &SweepMission,
) -> anyhow::Result<f64> {
    let run = lookup(implementation)?.run(&m.mission, gains, RunOptions::default())?;
    // A run that stopped, or whose state went non-finite, is never chosen.
    if crate::studies::sweep::stop_of(&run).is_some() {
        return Ok(f64::INFINITY);
    }
    let periods = fix_periods(&run, &m.mission, &m.truth);
    let mean = |v: Vec<f64>| {
        if v.is_empty() {
            f64::INFINITY
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    Ok(match objective {
        Objective::MeanFix => mean(periods.iter().map(|p| p.error).collect()),
        Objective::FirstFix => periods.first().map_or(f64::INFINITY, |p| p.error),
        Objective::Rms => mean(periods.iter().map(|p| p.rms * p.rms).collect()).sqrt(),
        Objective::Max => periods.iter().map(|p| p.max).fold(f64::NEG_INFINITY, f64::max).max(0.0),
    })
}

/// The median and its order-statistic 95 % interval.
pub fn median_with_interval(values: &[f64]) -> (f64, f64, f64) {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let median = if n % 2 == 1 { v[n / 2] } else { (v[n / 2 - 1] + v[n / 2]) / 2.0 };
    let half = 1.96 * (n as f64).sqrt() / 2.0;
    let low = ((n as f64 / 2.0 - half).floor() as usize).clamp(1, n);
    let high = ((n as f64 / 2.0 + half).ceil() as usize + 1).clamp(1, n);
    (median, v[low - 1], v[high - 1])
}

/// GainOverrides with the tuned values and the grid's ties.
fn gains_of(grid: &Grid, values: &[(String, f64)]) -> anyhow::Result<GainOverrides> {
    let mut text: Vec<String> = values.iter().map(|(n, v)| format!("{n}={v}")).collect();
    for (name, source) in &grid.ties {
        let v = values.iter().find(|(n, _)| n == source).expect("a tie copies a tuned gain").1;
        text.push(format!("{name}={v}"));
    }
    GainOverrides::parse(&text.join(","))
}

/// The objective of `values` over `missions`.
pub fn evaluate(
    study: &Study,
    values: &[(String, f64)],
    missions: &[SweepMission],
) -> anyhow::Result<Evaluation> {
    let gains = gains_of(study.grid, values)?;
    let scores = missions
        .par_iter()
        .map(|m| score(study.objective, study.implementation, &gains, m))
        .collect::<anyhow::Result<Vec<f64>>>()?;
    let (median, low, high) = median_with_interval(&scores);
    Ok(Evaluation { values: values.to_vec(), scores, median, low, high })
}

/// The grid's points as tuned values.
fn grid_points(grid: &Grid) -> anyhow::Result<Vec<Vec<(String, f64)>>> {
    let mut points: Vec<Vec<(String, f64)>> = vec![vec![]];
    for (name, values) in &grid.axes {
        let parsed: Vec<f64> = values
            .iter()
            .map(|v| {
                v.parse::<f64>()
                    .map_err(|_| anyhow::anyhow!("--grid: `{name}`: expected numbers, found `{v}`"))
            })
            .collect::<anyhow::Result<_>>()?;
        points = points
            .into_iter()
            .flat_map(|p| {
                parsed.iter().map(move |v| [p.clone(), vec![(name.clone(), *v)]].concat())
            })
            .collect();
    }
    Ok(points)
}

/// The first refinement step of each axis: its smallest spacing in the grid (0.1 for an
/// axis of one value).
fn initial_steps(grid: &Grid) -> Vec<f64> {
    grid.axes
        .iter()
        .map(|(_, values)| {
            let mut v: Vec<f64> = values.iter().filter_map(|x| x.parse().ok()).collect();
            v.sort_by(f64::total_cmp);
            v.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).fold(f64::INFINITY, f64::min)
        })
        .map(|d| if d.is_finite() { d } else { 0.1 })
        .collect()
}

/// `values` with axis `k` moved by `delta`, rounded to 10⁻⁶; `None` outside 0 … MAX_GAIN.
fn moved(values: &[(String, f64)], k: usize, delta: f64) -> Option<Vec<(String, f64)>> {
    let v = ((values[k].1 + delta) * 1e6).round() / 1e6;
    (0.0..=MAX_GAIN).contains(&v).then(|| {
        let mut out = values.to_vec();
        out[k].1 = v;
        out
    })
}

/// Coordinate search from the grid's best: along each axis, steps in the direction that
/// improves for as long as it improves; then the steps are halved for the next round.
fn refine(
    study: &Study,
    start: &Evaluation,
    missions: &[SweepMission],
) -> anyhow::Result<Vec<Evaluation>> {
    let mut steps = initial_steps(study.grid);
    let (mut best, mut path) = (start.clone(), vec![]);
    for _ in 0..study.rounds {
        for (k, &step) in steps.iter().enumerate() {
            for delta in [step, -step] {
                let mut moved_here = false;
                while let Some(values) = moved(&best.values, k, delta) {
                    let candidate = evaluate(study, &values, missions)?;
                    if candidate.median >= best.median {
                        break;
                    }
                    best = candidate;
                    path.push(best.clone());
                    moved_here = true;
                }
                if moved_here {
                    break;
                }
            }
        }
        steps.iter_mut().for_each(|s| *s /= 2.0);
    }
    Ok(path)
}

/// A grid names at least one gain to tune (checked before any mission is simulated).
pub fn tunable(grid: &Grid) -> anyhow::Result<()> {
    anyhow::ensure!(
        !grid.axes.is_empty(),
        "--grid: name at least one gain to tune (e.g. `k1=0,0.1,0.2;k2=k1`)"
    );
    Ok(())
}

/// Tunes on `missions` and checks the optimum on `holdout` (if any).
pub fn tune(
    study: &Study,
    missions: &[SweepMission],
    holdout: &[SweepMission],
) -> anyhow::Result<Tuning> {
    tunable(study.grid)?;
    anyhow::ensure!(!missions.is_empty(), "no mission to tune on");
    let coarse = grid_points(study.grid)?
        .iter()
        .map(|p| evaluate(study, p, missions))
        .collect::<anyhow::Result<Vec<_>>>()?;
    // The first of equal medians: the grid's order decides ties, so a tuning is reproducible.
    let start =
        coarse.iter().fold(&coarse[0], |b, e| if e.median < b.median { e } else { b }).clone();
    let path = refine(study, &start, missions)?;
    let steps = initial_steps(study.grid);
    let best = path.last().cloned().unwrap_or(start);
    let mut sensitivity = vec![];
    for (k, (name, _)) in best.values.iter().enumerate() {
        let at = |delta: f64| {
            moved(&best.values, k, delta).map(|v| evaluate(study, &v, missions)).transpose()
        };
        sensitivity.push((name.clone(), steps[k], at(-steps[k])?, at(steps[k])?));
    }
    let holdout = if holdout.is_empty() {
        None
    } else {
        let defaults = Study { grid: &Grid { axes: vec![], ties: vec![] }, ..*study };
        Some((evaluate(study, &best.values, holdout)?, evaluate(&defaults, &[], holdout)?))
    };
    Ok(Tuning { coarse, path, best, sensitivity, holdout })
}

/// Why an optimum is suspect: a gain at or beyond K·Δt ≥ 1 (it over-corrects every step of
/// `dt` s), at or beyond the grid's edge, or a gain whose neighbours one step away fall inside
/// the optimum's 95 % CI of the median (flat: the missions do not determine it).
pub fn warnings(t: &Tuning, grid: &Grid, dt: f64) -> Vec<String> {
    let mut out = vec![];
    for (name, value) in &t.best.values {
        if name.starts_with('k') && value * dt >= 1.0 {
            out.push(format!("{name} = {value}: K·Δt = {:.2} ≥ 1 at Δt = {dt} s, a gain that over-corrects on every step; the optimum lies outside the range the filter was designed for", value * dt));
        }
        let values: Vec<f64> = grid
            .axes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.iter().filter_map(|x| x.parse().ok()).collect())
            .unwrap_or_default();
        let (low, high) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
        if values.len() > 1 && (*value <= low || *value >= high) {
            let (edge, bound) = if *value <= low { ("lower", low) } else { ("upper", high) };
            out.push(format!("{name} = {value} is at or beyond the grid's {edge} edge ({bound}): the optimum may lie further out; widen the grid"));
        }
    }
    for (name, step, below, above) in &t.sensitivity {
        let inside = |e: &Option<Evaluation>| {
            e.as_ref().is_none_or(|e| (t.best.low..=t.best.high).contains(&e.median))
        };
        if inside(below) && inside(above) && (below.is_some() || above.is_some()) {
            out.push(format!("flat in {name}: one step ({step}) either way stays inside the optimum's 95 % CI of the median; these missions do not determine {name}"));
        }
    }
    out
}

/// The optimum and the defaults on the held-out missions, when there are any.
fn held_out(t: &Tuning, line: &dyn Fn(&Evaluation) -> String) -> String {
    let Some((best, defaults)) = &t.holdout else {
        return String::new();
    };
    let overlap = best.low <= t.best.high && t.best.low <= best.high;
    let mut out = format!(
        "\nheld out ({} missions):\n  optimum  {}\n  defaults {}\n",
        best.scores.len(),
        line(best),
        line(defaults)
    );
    out += &format!(
        "  the optimum's held-out CI {} its training CI{}\n",
        if overlap { "overlaps" } else { "does NOT overlap" },
        if overlap { "" } else { ": fitted to the training draws" }
    );
    out
}

/// The tuning as a table a reviewer reads; `dt` the missions' time step.
pub fn report(t: &Tuning, grid: &Grid, objective: Objective, training: usize, dt: f64) -> String {
    let ties: String =
        grid.ties.iter().map(|(name, source)| format!(" ({name} = {source})")).collect();
    let gains = |e: &Evaluation| {
        if e.values.is_empty() {
            "the defaults".to_string()
        } else {
            e.values.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(",") + &ties
        }
    };
    let line = |e: &Evaluation| {
        format!(
            "{:<28} median {:>9.3} ft  95 % CI of the median [{:.3}, {:.3}]",
            gains(e),
            e.median,
            e.low,
            e.high
        )
    };
    let mut out = format!(
        "objective: {} (median over {training} missions; smaller is better)\n\ncoarse grid:\n",
        objective.name()
    );
    for e in &t.coarse {
        out += &format!("  {}\n", line(e));
    }
    out += &format!(
        "refinement: {} accepted steps{}\n",
        t.path.len(),
        if t.path.len() > 5 { " (the last 5; all in --out)" } else { "" }
    );
    for e in &t.path[t.path.len().saturating_sub(5)..] {
        out += &format!("  {}\n", line(e));
    }
    out += &format!("\nbest: {}\n", line(&t.best));
    for w in warnings(t, grid, dt) {
        out += &format!("  suspect: {w}\n");
    }
    out += "\nsensitivity (the objective one grid spacing away):\n";
    for (name, step, below, above) in &t.sensitivity {
        let show = |e: &Option<Evaluation>| {
            e.as_ref()
                .map(|e| format!("{:.3} ({:+.3})", e.median, e.median - t.best.median))
                .unwrap_or_else(|| "out of range".into())
        };
        out += &format!("  {name} ∓ {step}: {} / {}\n", show(below), show(above));
    }
    out + &held_out(t, &line)
}

/// Every evaluation as CSV rows: stage, gains, median, interval, missions.
pub fn csv(t: &Tuning) -> String {
    let mut out = String::from("stage,gains,median,low,high,missions\n");
    let row = |stage: &str, e: &Evaluation| {
        let gains = e.values.iter().map(|(n, v)| format!("{n}={v}")).collect::<Vec<_>>().join(";");
        format!("{stage},{gains},{:.6},{:.6},{:.6},{}\n", e.median, e.low, e.high, e.scores.len())
    };
    t.coarse.iter().for_each(|e| out += &row("coarse", e));
    t.path.iter().for_each(|e| out += &row("refine", e));
    out += &row("best", &t.best);
    for (_, _, below, above) in &t.sensitivity {
        below.iter().chain(above).for_each(|e| out += &row("sensitivity", e));
    }
    if let Some((best, defaults)) = &t.holdout {
        out += &row("holdout-best", best);
        out += &row("holdout-defaults", defaults);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evaluation(k1: f64, median: f64, (low, high): (f64, f64)) -> Evaluation {
        Evaluation { values: vec![("k1".into(), k1)], scores: vec![median], median, low, high }
    }

    /// Each reason an optimum is suspect, by hand: K·Δt ≥ 1, the grid's edge, flat; none
    /// for an interior optimum whose neighbours are clearly worse.
    #[test]
    fn a_suspect_optimum_says_why() {
        let grid = Grid::parse("k1=0,0.4,0.8;k2=k1").unwrap();
        let tuning = |best: f64, neighbours: f64| {
            let b = evaluation(best, 8.0, (7.5, 8.5));
            let n = Some(evaluation(best, neighbours, (neighbours - 0.5, neighbours + 0.5)));
            Tuning {
                coarse: vec![b.clone()],
                path: vec![],
                best: b,
                sensitivity: vec![("k1".into(), 0.4, n.clone(), n)],
                holdout: None,
            }
        };
        let w = warnings(&tuning(12.0, 8.1), &grid, 0.1);
        assert_eq!(w.len(), 3, "{w:?}");
        assert!(
            w[0].starts_with("k1 = 12: K·Δt = 1.20 ≥ 1")
                && w[1].contains("grid's upper edge (0.8)")
                && w[2].starts_with("flat in k1"),
            "{w:?}"
        );
        assert!(warnings(&tuning(0.4, 12.0), &grid, 0.1).is_empty());
        assert!(warnings(&tuning(0.0, 12.0), &grid, 0.1)[0].contains("lower edge (0)"));
        let text = report(&tuning(0.4, 12.0), &grid, Objective::MeanFix, 1, 0.1);
        assert!(
            text.contains("best: k1=0.4 (k2 = k1)")
                && text.contains("95 % CI of the median")
                && !text.contains("suspect"),
            "{text}"
        );
    }

    #[test]
    fn the_median_and_its_order_statistic_interval_by_hand() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        // n = 100: ranks 50 ± 9.8 → 40 and 61.
        assert_eq!(median_with_interval(&v), (50.5, 40.0, 61.0));
        assert_eq!(median_with_interval(&[3.0, 1.0, 2.0]), (2.0, 1.0, 3.0));
        assert_eq!(median_with_interval(&[7.0]), (7.0, 7.0, 7.0));
        assert!(median_with_interval(&[]).0.is_nan());
        assert_eq!(
            (Objective::MeanFix.name(), Objective::FirstFix.name()),
            ("mean-fix".to_string(), "first-fix".to_string())
        );
    }

    #[test]
    fn steps_are_the_grids_spacing_and_moves_stay_in_range() {
        let grid = Grid::parse("k1=0,0.2,0.1;k2=k1;k3=0.5").unwrap();
        assert_eq!(initial_steps(&grid), vec![0.1, 0.1]);
        let v = vec![("k1".to_string(), 0.0), ("k3".to_string(), 0.5)];
        assert_eq!(moved(&v, 0, -0.1), None, "below 0");
        assert_eq!(moved(&v, 1, 0.1).unwrap()[1].1, 0.6);
        assert_eq!(moved(&v, 1, 0.1 + 1e-9).unwrap()[1].1, 0.6, "rounded to 10⁻⁶");
        assert_eq!(gains_of(&grid, &v).unwrap().wide("k2"), Some(0.0), "the tie follows k1");
        assert_eq!(grid_points(&grid).unwrap().len(), 3);
    }

    #[test]
    fn one_median_convention_with_compare() {
        for v in [vec![1.0, 2.0, 3.0, 4.0], vec![5.0, 1.0, 3.0], vec![2.0, 2.0, 7.0, 9.0, 1.0, 0.5]]
        {
            assert_eq!(
                Some(median_with_interval(&v).0),
                crate::judge::compare::median(&v),
                "{v:?}"
            );
        }
    }
}
