//! The thesis's own next question (chapter V): with noise on the water-speed log and on the
//! GPS as well, do K3 and K4 start to matter, and how do the best gains move with the noise
//! level? Asked of the literal `lisp-new` on `sim-ref` missions (the thesis's trajectory and
//! calm current, its uniform IMU and compass noise, plus the log's and the GPS's at each
//! level), each mission measured against the simulator's true track.

use rayon::prelude::*;
use std::fmt::Write as _;

use sans_reference::noise::{NoiseModel, SensorNoise};

use crate::claims::perceptible;
use crate::gains::GainOverrides;
use crate::implementations::RunOptions;
use crate::mission::Mission;
use crate::registry::lookup;
use crate::segments::thesis_trajectory;
use crate::simulate::{sim_ref_with_truth, Current};
use crate::sweep::fix_periods;
use crate::truth::{Truth, TruthSource};
use crate::tune::median_with_interval;

/// Noise levels: the log's σ (ft/s) and constant bias (ft/s), and the GPS's σ (ft).
pub const LEVELS: [(&str, f64, f64, f64); 3] =
    [("thesis (IMU and compass only)", 0.0, 0.0, 0.0), ("log σ 0.1 ft/s, bias 0.05 ft/s; GPS σ 3 ft", 0.1, 0.05, 3.0), ("log σ 0.3 ft/s, bias 0.15 ft/s; GPS σ 10 ft", 0.3, 0.15, 10.0)];
pub const K1: [f64; 3] = [0.1, 0.4, 0.8];
pub const K3: [f64; 3] = [0.1, 0.5, 0.7];
pub const K4: [f64; 2] = [0.3, 0.7];

/// The noise model of a level for one seed.
pub fn model(level: usize, seed: u64) -> NoiseModel {
    let (_, log, bias, gps) = LEVELS[level];
    let mut m = NoiseModel::thesis(seed);
    m.water_speed = SensorNoise { gaussian: log, bias, ..Default::default() };
    m.gps.north = SensorNoise { gaussian: gps, ..Default::default() };
    m.gps.east = m.gps.north;
    m
}

/// One level's missions, each with its truth.
fn missions(level: usize, seeds: &[u64]) -> anyhow::Result<Vec<(Mission, Truth)>> {
    let current = Current { north: "0.5".into(), east: "1.0".into() };
    seeds
        .par_iter()
        .map(|&seed| {
            let (m, rows) = sim_ref_with_truth(&thesis_trajectory(), &current, &model(level, seed), sans_reference::simulator::Clock::Exact)?;
            let positions = rows.iter().map(|(_, n, e)| Some((*n, *e))).collect();
            Ok((m, Truth { source: TruthSource::File("the simulator's true track".into()), positions }))
        })
        .collect()
}

/// The median over the missions of the mean fix-period error, with its 95 % interval.
fn objective(gains: [f64; 3], missions: &[(Mission, Truth)]) -> anyhow::Result<(f64, f64, f64)> {
    let [k1, k3, k4] = gains;
    let g = GainOverrides::parse(&format!("k1={k1},k2={k1},k3={k3},k4={k4}"))?;
    let scores: Vec<f64> = missions
        .par_iter()
        .map(|(m, truth)| {
            let run = lookup("lisp-new")?.run(m, &g, RunOptions::default())?;
            let errors: Vec<f64> = fix_periods(&run, m, truth).iter().map(|p| p.error).collect();
            Ok(if run.failure.is_some() || errors.is_empty() { f64::INFINITY } else { errors.iter().sum::<f64>() / errors.len() as f64 })
        })
        .collect::<anyhow::Result<_>>()?;
    Ok(median_with_interval(&scores))
}

/// One level's answer: the best gains and how much K3 and K4 move the objective there.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelResult {
    pub level: usize,
    /// `(K1 = K2, K3, K4)` and its median with interval.
    pub best: ([f64; 3], (f64, f64, f64)),
    /// The medians over K3 at the best K1 and K4, and over K4 at the best K1 and K3.
    pub over_k3: Vec<(f64, f64)>,
    pub over_k4: Vec<(f64, f64)>,
}

impl LevelResult {
    /// Whether a gain's values change the median perceptibly (claims' rule).
    fn matters(medians: &[(f64, f64)]) -> bool {
        medians.iter().any(|a| medians.iter().any(|b| perceptible(&[a.1], &[b.1])))
    }
}

/// Every level over `seeds`.
pub fn study(seeds: &[u64]) -> anyhow::Result<Vec<LevelResult>> {
    (0..LEVELS.len()).map(|level| level_result(level, seeds)).collect()
}

fn level_result(level: usize, seeds: &[u64]) -> anyhow::Result<LevelResult> {
    let missions = missions(level, seeds)?;
    let mut all = vec![];
    for k1 in K1 {
        for k3 in K3 {
            for k4 in K4 {
                all.push(([k1, k3, k4], objective([k1, k3, k4], &missions)?));
            }
        }
    }
    let best = *all.iter().fold(&all[0], |b, e| if e.1 .0 < b.1 .0 { e } else { b });
    let [k1, k3, k4] = best.0;
    let at = |g: [f64; 3]| all.iter().find(|e| e.0 == g).expect("on the grid").1 .0;
    let over_k3 = K3.iter().map(|&k| (k, at([k1, k, k4]))).collect();
    let over_k4 = K4.iter().map(|&k| (k, at([k1, k3, k]))).collect();
    Ok(LevelResult { level, best, over_k3, over_k4 })
}

/// CLAIMS.md's section for the question.
pub fn markdown(results: &[LevelResult], seeds: usize) -> String {
    let mut md = format!(
        "\n## Chapter V's question: with log and GPS noise, do K3 and K4 matter?\n\n`lisp-new` on `sim-ref` missions (the thesis's trajectory, current 0.5 N / 1.0 E, its uniform IMU and compass noise, plus each level's log and GPS noise), {seeds} seeds per level, against the simulator's true track. Objective: the median over the seeds of each run's mean error just before its fix periods, with its order-statistic 95 % interval. Grid: K1 = K2 ∈ {{0.1, 0.4, 0.8}}, K3 ∈ {{0.1, 0.5, 0.7}}, K4 ∈ {{0.3, 0.7}}. A gain *matters* when two of its values, the others at the level's best, differ by more than 1 ft and 10 %.\n\n| noise level | best K1 = K2, K3, K4 | median (ft) [95 %] | over K3 0.1 / 0.5 / 0.7 | K3 matters | over K4 0.3 / 0.7 | K4 matters |\n|---|---|---|---|---|---|---|\n"
    );
    let list = |v: &[(f64, f64)]| v.iter().map(|(_, m)| format!("{m:.2}")).collect::<Vec<_>>().join(" / ");
    for r in results {
        let ([k1, k3, k4], (median, low, high)) = r.best;
        let yes = |b: bool| if b { "**yes**" } else { "no" };
        let _ = writeln!(
            md,
            "| {} | {k1}, {k3}, {k4} | {median:.2} [{low:.2}, {high:.2}] | {} | {} | {} | {} |",
            LEVELS[r.level].0,
            list(&r.over_k3),
            yes(LevelResult::matters(&r.over_k3)),
            list(&r.over_k4),
            yes(LevelResult::matters(&r.over_k4))
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_levels_add_log_and_gps_noise_to_the_thesis_model() {
        let m = model(2, 5);
        assert_eq!((m.seed, m.water_speed.gaussian, m.water_speed.bias, m.gps.north.gaussian, m.gps.east.gaussian), (5, 0.3, 0.15, 10.0, 10.0));
        assert_eq!(model(0, 5), NoiseModel::thesis(5));
        assert!(LevelResult::matters(&[(0.1, 10.0), (0.5, 12.0)]));
        assert!(!LevelResult::matters(&[(0.1, 10.0), (0.5, 10.5), (0.7, 10.9)]));
    }
}
