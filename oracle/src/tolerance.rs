//! The tolerance table: how far two implementations may differ and still "agree within float
//! tolerance". Defined here once; TOLERANCES.md gives the derivation.
//!
//! Tolerances are per state column and per row, and grow with the state's magnitude and the
//! number of steps:
//!
//! | column group | tolerance at row n |
//! |--------------|--------------------|
//! | angles (roll, pitch, heading) | `tol_att = 4·ε·max(1 rad, \|θ\|max)·N(K_att)` (the largest angle) |
//! | horizontal velocities (v_north, v_east) | `(4·ε·max(1 ft/s, \|v\|max) + Δt·g·(tol_att + 4·ε) + K3·Δt·tol_c)·N(K3)` |
//! | rate biases | `4·ε·max(1 rad/s, \|b\|max)·N(Kb)` |
//! | vertical velocity (v_down) | `4·ε·(g·Δt·√(n+1) + max(1, \|w\|max))` |
//! | positions (north, east, depth) | `4·ε·max(1 ft, \|x\|max)·√(n+1) + tol_v·Δt·(n_fix+1)` (depth with the v_down tolerance) |
//! | currents | `tol_x·max(1, K4)/Δt_fix` |
//!
//! where ε is the class's unit roundoff; `|·|max` the largest magnitude of that column in the
//! reference run so far; n the row; `n_fix` the rows since the last GPS reset; Δt = 0.1 s;
//! `N(K) = min(n+1, 1/(K·Δt))` the number of steps over which a feedback gain K lets a
//! per-step rounding accumulate before forgetting it (the sum of the geometric series
//! `Σ (1 − KΔt)^i`; without feedback, every step so far); `K_att` the smaller of K1 and K2;
//! and `Δt_fix` the shortest interval between two fixes of the mission, at most 1 s.

use crate::states::{column, StateRow};

/// Which kind of float discrepancy a pair of implementations can have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ToleranceClass {
    /// Two single-precision computations of the same equations in the same order up to the
    /// libm (`sinf` against the rounded double `sin`) and reassociation: ε = 2⁻²⁴.
    Single,
    /// A double computation against the C++, which rounds its matrices, trigonometric locals
    /// and gains to `float`: ε = 2⁻²⁴ on those factors.
    DoubleWithFloatMatrices,
    /// Two double computations that differ at most in association: ε = 2⁻⁵³ (the ladder's
    /// switch rungs: a switch with no effect gives identical bits).
    Double,
}

impl ToleranceClass {
    /// The unit roundoff.
    pub fn epsilon(self) -> f64 {
        match self {
            ToleranceClass::Single | ToleranceClass::DoubleWithFloatMatrices => f32::EPSILON as f64 / 2.0,
            ToleranceClass::Double => f64::EPSILON / 2.0,
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            ToleranceClass::Single => "single vs single (ε = 2^-24)",
            ToleranceClass::DoubleWithFloatMatrices => "double vs C++ float matrices (ε = 2^-24)",
            ToleranceClass::Double => "double vs double (ε = 2^-53)",
        }
    }
}

/// The one table of pairs that must agree, and their class. Order within a pair does not
/// matter.
pub const MUST_AGREE: [(&str, &str, ToleranceClass); 4] = [
    ("lisp-new", "ref-new:lisp", ToleranceClass::Single),
    ("lisp-old", "ref-old:lisp", ToleranceClass::Single),
    ("cpp-new", "ref-new:cpp", ToleranceClass::DoubleWithFloatMatrices),
    ("cpp-old", "ref-old:cpp", ToleranceClass::DoubleWithFloatMatrices),
];

/// The tolerance class of a pair that must agree, if it is one.
pub fn must_agree(a: &str, b: &str) -> Option<ToleranceClass> {
    MUST_AGREE.iter().find(|(x, y, _)| (*x == a && *y == b) || (*x == b && *y == a)).map(|p| p.2)
}

/// The class to use for any pair: the must-agree class, or the loosest that fits the two
/// precisions (used to report how far apart a pair that need not agree is).
pub fn class_for(a: &str, b: &str) -> ToleranceClass {
    must_agree(a, b).unwrap_or(ToleranceClass::Single)
}

/// The rounding allowed per step, in units of ε·magnitude: two roundings of half an ulp
/// (an ulp is 2ε·|x|) in each of the update and its increment.
pub const STEP_FACTOR: f64 = 4.0;
pub const TIME_STEP: f64 = 0.1;
/// The magnitude of the vertical specific force, ft/s².
pub const GRAVITY: f64 = 32.2185;

/// What the tolerance of a mission run depends on besides the rows.
#[derive(Debug, Clone, Copy)]
pub struct Context {
    /// The smaller attitude gain (K1, K2), the velocity gain K3, the rate-bias gain Kb and the
    /// current gain K4 the runs use.
    pub k_attitude: f64,
    pub k3: f64,
    pub kb: f64,
    pub k4: f64,
    /// Shortest time between two fixes of the mission.
    pub fix_interval: f64,
}

/// Computes the tolerance of every column along a reference run.
pub struct Tolerances {
    class: ToleranceClass,
    context: Context,
    max: [f64; 15],
    rows_since_fix: usize,
    row: usize,
    /// The current's tolerance at the previous row.
    current_tolerance: f64,
}

impl Tolerances {
    pub fn new(class: ToleranceClass, context: Context) -> Self {
        Tolerances { class, context, max: [0.0; 15], rows_since_fix: 0, row: 0, current_tolerance: 0.0 }
    }

    /// Advances over the next reference row and returns its per-column tolerances (`None`
    /// for the time, which must match exactly, and for missing columns).
    pub fn next(&mut self, reference: &StateRow) -> [Option<f64>; 15] {
        for (m, v) in self.max.iter_mut().zip(&reference.values) {
            if let Some(v) = v.filter(|v| v.is_finite()) {
                *m = m.max(v.abs());
            }
        }
        let e = self.class.epsilon();
        let scale = |c: usize| self.max[c].max(1.0);
        let n = self.row as f64;
        let steps = |gain: f64| if gain > 0.0 { (1.0 / (gain * TIME_STEP)).min(n + 1.0) } else { n + 1.0 };
        let attitude = STEP_FACTOR * e * scale(column::ROLL).max(scale(column::PITCH)).max(scale(column::HEADING)) * steps(self.context.k_attitude);
        // Per step, a velocity takes its own rounding, the acceleration error of rotating a
        // specific force of about g with an attitude that may be off by the attitude
        // tolerance (and rounded itself), and — in the original variant, where the current
        // enters the K3 reference — K3 times the current's tolerance; K3 forgets it over N(K3)
        // steps.
        let per_step = STEP_FACTOR * e * scale(column::V_NORTH).max(scale(column::V_EAST))
            + TIME_STEP * GRAVITY * (attitude + STEP_FACTOR * e)
            + self.context.k3 * TIME_STEP * self.current_tolerance;
        let velocity = per_step * steps(self.context.k3);
        // No water-speed feedback holds the vertical velocity: it is a running sum of the
        // vertical acceleration, whose reading (≈ g before gravity removal) carries the
        // rounding.
        let vertical_velocity = STEP_FACTOR * e * (GRAVITY * TIME_STEP * (n + 1.0).sqrt() + scale(column::V_DOWN));
        let position = |c: usize, v: f64| STEP_FACTOR * e * scale(c) * (n + 1.0).sqrt() + v * TIME_STEP * (self.rows_since_fix as f64 + 1.0);
        let mut tol = [None; 15];
        tol[column::NORTH] = Some(position(column::NORTH, velocity));
        tol[column::EAST] = Some(position(column::EAST, velocity));
        tol[column::DEPTH] = Some(position(column::DEPTH, vertical_velocity));
        for c in [column::ROLL, column::PITCH, column::HEADING] {
            tol[c] = Some(attitude);
        }
        tol[column::V_NORTH] = Some(velocity);
        tol[column::V_EAST] = Some(velocity);
        tol[column::V_DOWN] = Some(vertical_velocity);
        for c in [column::BIAS_P, column::BIAS_Q, column::BIAS_R] {
            tol[c] = Some(STEP_FACTOR * e * scale(c) * steps(self.context.kb));
        }
        let current = position(column::NORTH, velocity).max(position(column::EAST, velocity)) * self.context.k4.max(1.0) / self.context.fix_interval;
        tol[column::CURRENT_NORTH] = Some(current);
        tol[column::CURRENT_EAST] = Some(current);
        self.current_tolerance = current;
        self.row += 1;
        self.rows_since_fix = if reference.step.is_fix() { 0 } else { self.rows_since_fix + 1 };
        tol
    }
}

/// The shortest interval between two GPS fixes of a mission (1 s with fewer than two).
pub fn fix_interval(mission: &crate::mission::Mission) -> f64 {
    let times: Vec<f64> = mission.records.iter().filter(|r| r.gps_fix()).map(|r| r.time()).collect();
    times.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).fold(f64::INFINITY, f64::min).min(1.0).max(1e-3)
}
