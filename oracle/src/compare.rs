//! Comparing runs: alignment, per-column differences against the tolerance table, the first
//! divergence, and navigation metrics against the mission's true position.

use std::fmt;

use crate::gains::Gains;
use crate::implementations::{Failure, Run};
use crate::mission::{field, Mission};
use crate::states::{column, StateRow, COLUMNS};
use crate::tolerance::{fix_interval, Context, ToleranceClass, Tolerances};

/// Where two runs first part.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Row (= mission record) index.
    pub row: usize,
    pub time: f64,
    pub column: &'static str,
    pub a: String,
    pub b: String,
    pub tolerance: f64,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "record {} (t = {}), {}: {} vs {} (tolerance {:.3e})", self.row, self.time, self.column, self.a, self.b, self.tolerance)
    }
}

/// The verdict on a pair.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Agree,
    Diverged(Divergence),
    /// One side stopped (the other did not, or later).
    Failed { side: String, failure: Failure },
}

/// The result of comparing two runs.
#[derive(Debug, Clone, PartialEq)]
pub struct PairResult {
    pub a: String,
    pub b: String,
    pub class: ToleranceClass,
    pub outcome: Outcome,
    /// Rows compared.
    pub rows: usize,
    /// Largest |a − b| per column.
    pub max: [f64; 15],
    /// Largest horizontal position difference, its row, and the RMS over rows.
    pub max_position: f64,
    pub max_position_row: usize,
    pub rms_position: f64,
    /// Largest ratio of a difference to its tolerance (< 1 when agreeing).
    pub worst_ratio: f64,
}

impl PairResult {
    pub fn agrees(&self) -> bool {
        self.outcome == Outcome::Agree
    }
}

/// The comparison context of a mission and gains; a gain not given takes the smallest default
/// of the LISP and C++ (the most conservative tolerance).
pub fn context(mission: &Mission, gains: &Gains) -> Context {
    let g = |name: &str, default: f64| gains.wide(name).unwrap_or(default);
    Context {
        k_attitude: g("k1", 0.6).min(g("k2", 0.6)),
        k3: g("k3", 0.5),
        kb: g("kb", 0.0),
        k4: g("k4", 0.7),
        fix_interval: fix_interval(mission),
    }
}

fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

/// Compares run `b` against run `a` (whose rows set the tolerance scale).
pub fn compare_runs(a_id: &str, a: &Run, b_id: &str, b: &Run, class: ToleranceClass, context: Context) -> PairResult {
    let mut result = PairResult {
        a: a_id.to_string(),
        b: b_id.to_string(),
        class,
        outcome: Outcome::Agree,
        rows: 0,
        max: [0.0; 15],
        max_position: 0.0,
        max_position_row: 0,
        rms_position: 0.0,
        worst_ratio: 0.0,
    };
    let mut tolerances = Tolerances::new(class, context);
    let mut sum_squares = 0.0;
    for (row, (ra, rb)) in a.states.rows.iter().zip(&b.states.rows).enumerate() {
        let tol = tolerances.next(ra);
        result.rows += 1;
        let (ta, tb) = (ra.time(), rb.time());
        // Times come from the same record: equal, or equal as single-floats when one side
        // read the record's time as a single.
        if ta != tb && (ta as f32) != (tb as f32) && result.outcome == Outcome::Agree {
            result.outcome = Outcome::Diverged(Divergence { row, time: ta, column: "time", a: format!("{ta}"), b: format!("{tb}"), tolerance: 0.0 });
        }
        if ra.step != rb.step && result.outcome == Outcome::Agree {
            result.outcome = Outcome::Diverged(Divergence { row, time: ta, column: "step", a: ra.step.to_string(), b: rb.step.to_string(), tolerance: 0.0 });
        }
        for c in 1..15 {
            let (Some(x), Some(y), Some(t)) = (ra.values[c], rb.values[c], tol[c]) else { continue };
            let d = if same(x, y) { 0.0 } else { (x - y).abs() };
            let d = if d.is_nan() { f64::INFINITY } else { d };
            result.max[c] = result.max[c].max(d);
            result.worst_ratio = result.worst_ratio.max(d / t);
            if d > t && result.outcome == Outcome::Agree {
                result.outcome = Outcome::Diverged(Divergence { row, time: ta, column: COLUMNS[c], a: format!("{x:?}"), b: format!("{y:?}"), tolerance: t });
            }
        }
        if let Some(p) = horizontal_difference(ra, rb) {
            sum_squares += p * p;
            if p > result.max_position {
                result.max_position = p;
                result.max_position_row = row;
            }
        }
    }
    if result.rows > 0 {
        result.rms_position = (sum_squares / result.rows as f64).sqrt();
    }
    let failed = |run: &Run, id: &str| run.failure.clone().map(|f| (id.to_string(), f));
    match (failed(a, a_id), failed(b, b_id)) {
        (Some(fa), Some(fb)) if fa.1.index == fb.1.index => {}
        (Some((side, failure)), _) | (None, Some((side, failure))) => {
            if result.outcome == Outcome::Agree {
                result.outcome = Outcome::Failed { side, failure };
            }
        }
        (None, None) => {
            if a.states.rows.len() != b.states.rows.len() && result.outcome == Outcome::Agree {
                let row = result.rows;
                result.outcome = Outcome::Diverged(Divergence {
                    row,
                    time: f64::NAN,
                    column: "rows",
                    a: a.states.rows.len().to_string(),
                    b: b.states.rows.len().to_string(),
                    tolerance: 0.0,
                });
            }
        }
    }
    result
}

fn horizontal_difference(a: &StateRow, b: &StateRow) -> Option<f64> {
    let dn = a.values[column::NORTH]? - b.values[column::NORTH]?;
    let de = a.values[column::EAST]? - b.values[column::EAST]?;
    Some(dn.hypot(de))
}

/// Navigation error against the mission's true position.
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// Horizontal error at every row, ft.
    pub error: Vec<f64>,
    pub rms: f64,
    pub max: f64,
    /// The error just before each GPS fix period (the thesis's yardstick: how far dead
    /// reckoning drifted while submerged): (time, error).
    pub before_fix_periods: Vec<(f64, f64)>,
}

/// Navigation metrics of a run on its mission.
pub fn metrics(run: &Run, mission: &Mission) -> Metrics {
    let mut error = vec![];
    for (row, record) in run.states.rows.iter().zip(&mission.records) {
        let (Some(n), Some(e)) = (row.values[column::NORTH], row.values[column::EAST]) else { continue };
        error.push((n - record.wide[field::NORTH]).hypot(e - record.wide[field::EAST]));
    }
    let rms = if error.is_empty() { 0.0 } else { (error.iter().map(|e| e * e).sum::<f64>() / error.len() as f64).sqrt() };
    let max = error.iter().cloned().fold(0.0, f64::max);
    let mut before_fix_periods = vec![];
    let mut last_fix_time = f64::NEG_INFINITY;
    for (k, record) in mission.records.iter().enumerate() {
        if record.gps_fix() {
            if record.time() - last_fix_time > 1.5 && k > 0 && k - 1 < error.len() {
                before_fix_periods.push((record.time(), error[k - 1]));
            }
            last_fix_time = record.time();
        }
    }
    Metrics { error, rms, max, before_fix_periods }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::implementations::{lookup, RunOptions};
    use crate::mission::{MissionRecord};

    fn mission() -> Mission {
        let mut records = vec![];
        for k in 0..50 {
            let mut v = [0.0; 16];
            v[0] = k as f64 * 0.1;
            v[3] = -32.2185;
            v[8] = 1.0;
            v[9] = k as f64 * 0.1;
            v[15] = (k % 10 == 0) as u8 as f64;
            records.push(MissionRecord::from_wide(v));
        }
        Mission { records }
    }

    #[test]
    fn identical_runs_agree_and_a_shift_diverges() {
        let m = mission();
        let g = Gains::default();
        let run = lookup("cpp-new").unwrap().run(&m, &g, RunOptions::default()).unwrap();
        let ctx = context(&m, &g);
        let r = compare_runs("cpp-new", &run, "cpp-new", &run, ToleranceClass::Double, ctx);
        assert!(r.agrees());
        assert_eq!(r.rows, 50);
        let mut shifted = run.clone();
        shifted.states.rows[20].values[column::NORTH] = Some(shifted.states.rows[20].values[column::NORTH].unwrap() + 1e-3);
        let r = compare_runs("cpp-new", &run, "x", &shifted, ToleranceClass::DoubleWithFloatMatrices, ctx);
        let Outcome::Diverged(d) = r.outcome else { panic!("{r:?}") };
        assert_eq!((d.row, d.column), (20, "north"));
        let m = metrics(&run, &m);
        assert_eq!(m.error.len(), 50);
        assert_eq!(m.before_fix_periods.len(), 0, "fixes every second form one period");
    }
}
