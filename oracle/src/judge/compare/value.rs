//! One value of the judged side against its tolerance: the one rule the trajectory comparison
//! and the step check share.

use super::{Check, Divergence, Worst};
use crate::judge::tolerance::Place;

/// `x` against `y` within `tolerance` at `place`: the distance, infinite where either value
/// is not finite (a non-finite value is never agreement, not even against the same one).
pub(super) fn measure(place: Place, x: f64, y: f64, tolerance: f64) -> Worst {
    let difference = if x.is_finite() && y.is_finite() { (x - y).abs() } else { f64::INFINITY };
    Worst { place, difference, tolerance }
}

impl Worst {
    /// The distance over the tolerance (0 where there is no distance, so that a tolerance of
    /// 0 reads 0, not NaN).
    pub fn ratio(&self) -> f64 {
        if self.difference == 0.0 {
            0.0
        } else {
            self.difference / self.tolerance
        }
    }

    /// Whether the value is beyond its tolerance.
    pub fn beyond(&self) -> bool {
        self.difference > self.tolerance
    }

    /// The divergence this value is, `x` the judged side's and `y` the other's.
    pub(super) fn divergence(&self, x: f64, y: f64, check: Check) -> Divergence {
        Divergence {
            row: self.place.row,
            time: self.place.time,
            column: self.place.column,
            a: format!("{x:?}"),
            b: format!("{y:?}"),
            tolerance: self.tolerance,
            check,
        }
    }
}

/// Keeps `w` as the worst so far if its ratio is larger (the first of equal ones stays).
pub(super) fn keep_worst(worst_ratio: &mut f64, worst: &mut Option<Worst>, w: Worst) {
    if w.ratio() > *worst_ratio {
        *worst_ratio = w.ratio();
        *worst = Some(w);
    }
}
