//! The thesis's own next question (chapter V): with noise on the water-speed log and on the
//! GPS as well, do K3 and K4 start to matter, and how do the best gains move with the noise
//! level? Asked of the literal `lisp-new` on `sim-ref` missions (the thesis's trajectory and
//! calm current, its uniform IMU and compass noise, plus the log's and the GPS's at each
//! level), each mission measured against the simulator's true track.

use rayon::prelude::*;
use std::fmt::Write as _;

use sans_reference::noise::{NoiseModel, SensorNoise};

use crate::implementations::RunOptions;
use crate::io::gains::GainOverrides;
use crate::io::mission::Mission;
use crate::io::segments::thesis_trajectory;
use crate::io::simulate::{sim_ref_with_truth, Current};
use crate::io::truth::{Truth, TruthSource};
use crate::registry::lookup;
use crate::studies::claims::{perceptible_band, ALPHA};
use crate::studies::paired::{edge_test, holm, paired, Change, Paired};
use crate::studies::sweep::fix_periods;
use crate::studies::tune::median_with_interval;

/// Noise levels: the log's σ (ft/s) and constant bias (ft/s), and the GPS's σ (ft).
pub const LEVELS: [(&str, f64, f64, f64); 3] = [
    ("thesis (IMU and compass only)", 0.0, 0.0, 0.0),
    ("log σ 0.1 ft/s, bias 0.05 ft/s; GPS σ 3 ft", 0.1, 0.05, 3.0),
    ("log σ 0.3 ft/s, bias 0.15 ft/s; GPS σ 10 ft", 0.3, 0.15, 10.0),
];
pub const K1: [f64; 3] = [0.1, 0.4, 0.8];
pub const K3: [f64; 3] = [0.1, 0.5, 0.7];
pub const K4: [f64; 2] = [0.3, 0.7];
/// Grid points per level.
pub const POINTS: usize = K1.len() * K3.len() * K4.len();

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
            let (m, rows) = sim_ref_with_truth(
                &thesis_trajectory(),
                &current,
                &model(level, seed),
                sans_reference::simulator::Clock::Exact,
            )?;
            let positions = rows.iter().map(|(_, n, e)| Some((*n, *e))).collect();
            Ok((
                m,
                Truth { source: TruthSource::File("the simulator's true track".into()), positions },
            ))
        })
        .collect()
}

/// Each mission's mean fix-period error (infinite where the run failed), in seed order.
fn scores(gains: [f64; 3], missions: &[(Mission, Truth)]) -> anyhow::Result<Vec<f64>> {
    let [k1, k3, k4] = gains;
    let g = GainOverrides::parse(&format!("k1={k1},k2={k1},k3={k3},k4={k4}"))?;
    missions
        .par_iter()
        .map(|(m, truth)| {
            let run = lookup("lisp-new")?.run(m, &g, RunOptions::default())?;
            let errors: Vec<f64> = fix_periods(&run, m, truth).iter().map(|p| p.error).collect();
            Ok(if run.failure.is_some() || errors.is_empty() {
                f64::INFINITY
            } else {
                errors.iter().sum::<f64>() / errors.len() as f64
            })
        })
        .collect()
}

/// Whether one gain matters at a level: every other value of it against the best's, paired
/// over the seeds, the others at the level's best.
#[derive(Debug, Clone, PartialEq)]
pub struct Matters {
    pub change: Change,
    /// (other value, comparison other − best, Holm-adjusted p, band ft).
    pub tests: Vec<(f64, Paired, f64, f64)>,
}

impl Matters {
    /// Perceptible if some value differs perceptibly from the best's, not perceptible if none
    /// may (THRESHOLDS: stabilized; perceptible, noisy), undecided otherwise.
    pub fn judge(best: &[f64], others: &[(f64, Vec<f64>)]) -> Matters {
        let best_median = median_with_interval(best).0;
        let compared: Vec<(f64, Paired, f64)> = others
            .iter()
            .map(|(k, v)| {
                (*k, paired(v, best), perceptible_band(median_with_interval(v).0, best_median))
            })
            .collect();
        // "Perceptible" rejects the null at the band's edge, Holm over this gain's comparisons.
        let edge: Vec<f64> =
            others.iter().zip(&compared).map(|((_, v), c)| edge_test(v, best, c.2)).collect();
        let adjusted = holm(&edge);
        let tests: Vec<(f64, Paired, f64, f64)> =
            compared.into_iter().zip(adjusted).map(|((k, c, band), q)| (k, c, q, band)).collect();
        let changes: Vec<Change> =
            tests.iter().map(|(_, c, q, band)| c.change(*q, ALPHA, *band)).collect();
        let change = if changes.contains(&Change::Perceptible) {
            Change::Perceptible
        } else if changes.iter().all(|c| *c == Change::NotPerceptible) {
            Change::NotPerceptible
        } else {
            Change::Undecided
        };
        Matters { change, tests }
    }
}

/// One level's answer: the best gains and how much K3 and K4 move the objective there.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelResult {
    pub level: usize,
    /// `(K1 = K2, K3, K4)` and its median with its 95 % CI.
    pub best: ([f64; 3], (f64, f64, f64)),
    /// The medians over K3 at the best K1 and K4, and over K4 at the best K1 and K3.
    pub over_k3: Vec<(f64, f64)>,
    pub over_k4: Vec<(f64, f64)>,
    pub k3: Matters,
    pub k4: Matters,
}

/// Every level over `seeds`; `progress` advances by one per grid point.
pub fn study(seeds: &[u64], progress: &indicatif::ProgressBar) -> anyhow::Result<Vec<LevelResult>> {
    (0..LEVELS.len()).map(|level| level_result(level, seeds, progress)).collect()
}

fn level_result(
    level: usize,
    seeds: &[u64],
    progress: &indicatif::ProgressBar,
) -> anyhow::Result<LevelResult> {
    let missions = missions(level, seeds)?;
    let held_out = selection_seeds(seeds.len());
    let mut all = vec![];
    for k1 in K1 {
        for k3 in K3 {
            for k4 in K4 {
                let s = scores([k1, k3, k4], &missions)?;
                let (chosen_on, tested) = s.split_at(held_out);
                let chosen_on =
                    median_with_interval(if held_out == 0 { tested } else { chosen_on }).0;
                all.push(([k1, k3, k4], median_with_interval(tested), tested.to_vec(), chosen_on));
                progress.inc(1);
            }
        }
    }
    // Chosen on the first seeds, judged on the others: a best picked and tested on the same
    // seeds would be favoured by their noise.
    let best = all.iter().fold(&all[0], |b, e| if e.3 < b.3 { e } else { b });
    let [k1, k3, k4] = best.0;
    let at = |g: [f64; 3]| all.iter().find(|e| e.0 == g).expect("on the grid");
    let over = |values: &[f64], g: &dyn Fn(f64) -> [f64; 3]| -> (Vec<(f64, f64)>, Matters) {
        let others: Vec<(f64, Vec<f64>)> = values
            .iter()
            .filter(|&&k| at(g(k)).0 != best.0)
            .map(|&k| (k, at(g(k)).2.clone()))
            .collect();
        (values.iter().map(|&k| (k, at(g(k)).1 .0)).collect(), Matters::judge(&best.2, &others))
    };
    let (over_k3, m3) = over(&K3, &|k| [k1, k, k4]);
    let (over_k4, m4) = over(&K4, &|k| [k1, k3, k]);
    Ok(LevelResult { level, best: (best.0, best.1), over_k3, over_k4, k3: m3, k4: m4 })
}

/// How many of `seeds` choose the best gain set (the first half); the rest judge it. With
/// fewer than two seeds there is nothing to hold out: one seed both chooses and judges.
pub fn selection_seeds(seeds: usize) -> usize {
    seeds / 2
}

/// CLAIMS.md's section for the question.
pub fn markdown(results: &[LevelResult], seeds: usize) -> String {
    let chosen = selection_seeds(seeds);
    let (chosen, judged) = if chosen == 0 { (seeds, seeds) } else { (chosen, seeds - chosen) };
    let mut md = format!(
        "\n## Chapter V's question: with log and GPS noise, do K3 and K4 matter?\n\n`lisp-new` on `sim-ref` missions (the thesis's trajectory, current 0.5 N / 1.0 E, its uniform IMU and compass noise, plus each level's log and GPS noise), {seeds} seeds per level, against the simulator's true track. The best gain set is chosen on the first {chosen} seeds and every number below is measured on the other {judged}, so the best is not favoured by the noise it was picked on. Objective: the median over the seeds of each run's mean error just before its fix periods, with the 95 % CI of the median (order statistics). Grid: K1 = K2 ∈ {{0.1, 0.4, 0.8}}, K3 ∈ {{0.1, 0.5, 0.7}}, K4 ∈ {{0.3, 0.7}}. A gain *matters* when, the others at the level's best, some other value of it is perceptibly worse than the best's, paired over the seeds (the one-sided sign test at the band's edge, Holm over that gain's comparisons, and the 95 % CI of the median difference beyond the perceptible band; THRESHOLDS); *no* when every CI lies inside the band; *undecided* otherwise.\n\n| noise level | best K1 = K2, K3, K4 | median (ft) [95 % CI] | over K3 0.1 / 0.5 / 0.7 | K3 matters | over K4 0.3 / 0.7 | K4 matters |\n|---|---|---|---|---|---|---|\n"
    );
    let list =
        |v: &[(f64, f64)]| v.iter().map(|(_, m)| format!("{m:.2}")).collect::<Vec<_>>().join(" / ");
    let yes = |m: &Matters| match m.change {
        Change::Perceptible => "**yes**",
        Change::NotPerceptible => "no",
        Change::Undecided => "undecided",
    };
    for r in results {
        let ([k1, k3, k4], (median, low, high)) = r.best;
        let _ = writeln!(
            md,
            "| {} | {k1}, {k3}, {k4} | {median:.2} [{low:.2}, {high:.2}] | {} | {} | {} | {} |",
            LEVELS[r.level].0,
            list(&r.over_k3),
            yes(&r.k3),
            list(&r.over_k4),
            yes(&r.k4)
        );
    }
    md.push_str("\nThe paired comparisons (other value − the best's, seeds the best beat / seeds compared, median difference [95 % CI], the Holm-adjusted p of the one-sided test at the band's edge, band):\n\n");
    for r in results {
        let tests = |name: &str, m: &Matters| {
            m.tests
                .iter()
                .map(|(k, c, q, band)| {
                    let undecided = if c.change(*q, ALPHA, *band) == Change::Undecided {
                        format!(" (undecided, {})", c.undecided_reason(*band))
                    } else {
                        String::new()
                    };
                    format!("{name} = {k}: {}/{}, {:+.2} ft [{:+.2}, {:+.2}], p = {q:.1e}, ±{band:.2} ft{undecided}", c.a_higher, c.n, c.median, c.low, c.high)
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        let _ =
            writeln!(md, "- {}: {}; {}", LEVELS[r.level].0, tests("K3", &r.k3), tests("K4", &r.k4));
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_levels_add_log_and_gps_noise_to_the_thesis_model() {
        let m = model(2, 5);
        assert_eq!(
            (
                m.seed,
                m.water_speed.gaussian,
                m.water_speed.bias,
                m.gps.north.gaussian,
                m.gps.east.gaussian
            ),
            (5, 0.3, 0.15, 10.0, 10.0)
        );
        assert_eq!(model(0, 5), NoiseModel::thesis(5));
    }

    #[test]
    fn a_gain_matters_by_the_paired_rule() {
        let best = vec![10.0; 30];
        let worse: Vec<f64> = (0..30).map(|i| 13.0 + 0.01 * i as f64).collect();
        let close: Vec<f64> = (0..30).map(|i| 10.2 + 0.01 * i as f64).collect();
        assert_eq!(
            Matters::judge(&best, &[(0.1, worse.clone()), (0.5, close.clone())]).change,
            Change::Perceptible,
            "3 ft on every seed, beyond the 1.3-ft band"
        );
        assert_eq!(
            Matters::judge(&best, &[(0.5, close.clone())]).change,
            Change::NotPerceptible,
            "0.2–0.5 ft, inside the 1-ft band"
        );
        let m = Matters::judge(&best[..4], &[(0.1, worse[..4].to_vec())]);
        assert_eq!(
            m.change,
            Change::Undecided,
            "4 seeds beyond the edge: one-sided p = 1/16 does not reject"
        );
        assert_eq!((m.tests[0].1.a_higher, m.tests[0].1.n), (4, 4));
        let m =
            Matters::judge(&best[..5], &[(0.1, worse[..5].to_vec()), (0.5, worse[..5].to_vec())]);
        assert_eq!(m.change, Change::Undecided, "5 seeds: p = 1/32, Holm over 2 makes it 1/16");
        assert_relative_eq!(m.tests[0].2, 2.0 / 32.0, max_relative = 1e-12);
    }
}
