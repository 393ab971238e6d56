//! The shadow estimate of a tolerance: the rounding a must-agree pair really carries along
//! this very run, measured on the reference (TOLERANCES.md, "The decision").
//!
//! The reference is generic over `RealField`, so it can run twice on the pair's mission and
//! gains: once in the pair's *narrow* arithmetic (what the port computes in: `f32` for the
//! LISP class; `f64` with its gains, Δt, matrices and their products rounded to `f32` for the
//! C++ class) and once in a *wide* one (`f64`, every factor exact). The distance between the
//! two, column by column, is the rounding the narrow arithmetic accumulated, every
//! amplification of the filter's dynamics at these gains included. Two correct
//! implementations in the same narrow arithmetic differ by about that much; the tolerance takes
//! stated multiples of its running envelope (`tolerance::Tolerances::measured_of`).

use sans_reference::{Factors, Profile, Variant};

use crate::implementations::{Branch, Reference, Run};
use crate::io::gains::GainOverrides;
use crate::io::mission::Mission;
use crate::io::states::{Precision, StateRow, COLUMNS};
use crate::registry::{entry, honest, Source};
use crate::tolerance_class::ToleranceClass;

/// The per-row, per-column distance `|narrow − wide|` between the reference run in a pair's
/// narrow arithmetic and the same run in `f64`.
#[derive(Debug, Clone, PartialEq)]
pub struct Shadow {
    /// One row per mission record both runs reached; `None` where a column is not kept, and
    /// `+∞` where either run is not finite.
    pub distance: Vec<[Option<f64>; COLUMNS.len()]>,
    /// The first row where the two runs took different steps (one skipped or stopped where
    /// the other integrated): from there the distance measures a branch, not a rounding.
    pub parted: Option<usize>,
}

/// The arithmetic a class's narrow side computes in, as the reference can reproduce it:
/// `None` for [`ToleranceClass::Double`], whose rounding (2⁻⁵³) the linearised table already
/// bounds far below any difference that matters.
pub fn narrow_arithmetic(class: ToleranceClass) -> Option<(Precision, Factors)> {
    match class {
        ToleranceClass::Single => Some((Precision::Single, Factors::Exact)),
        ToleranceClass::DoubleWithFloatMatrices => Some((Precision::Double, Factors::Single)),
        ToleranceClass::Double => None,
    }
}

/// The reference profile a pair is judged against: the side that is (or stands in for) a
/// registered reference id.
pub fn reference_of(a: &str, b: &str) -> Option<(Variant, Profile)> {
    [b, a].into_iter().find_map(|id| match entry(honest(id)).ok()?.source {
        Source::Reference(variant, profile) => Some((variant, profile)),
        _ => None,
    })
}

impl Shadow {
    /// The distance between two runs of the same reference, row by row.
    pub fn between(narrow: &Run, wide: &Run) -> Shadow {
        let distance = narrow
            .states
            .rows
            .iter()
            .zip(&wide.states.rows)
            .map(|(n, w)| row_distance(n, w))
            .collect();
        let (n, w) = (&narrow.states.rows, &wide.states.rows);
        let parted = (0..n.len().min(w.len()))
            .find(|&k| n[k].step != w[k].step)
            .or_else(|| (n.len() != w.len()).then(|| n.len().min(w.len())));
        Shadow { distance, parted }
    }

    /// The shadow of the pair `(a, b)` of `class` on `mission` under `gains`: the reference
    /// that one side is run in the class's narrow arithmetic and in `f64`. `None` when the
    /// class has no narrow arithmetic, neither side is a reference, or the reference cannot
    /// run with these gains (then the pair is judged by the linearised table alone).
    pub fn of_pair(
        a: &str,
        b: &str,
        class: ToleranceClass,
        gains: &GainOverrides,
        mission: &Mission,
    ) -> Option<Shadow> {
        Shadow::of_pair_reusing(a, b, class, gains, mission, None)
    }

    /// [`Shadow::of_pair`], given the registered reference's own run on this mission and these
    /// gains where the caller has it: it is one of the two (the narrow run of the LISP class,
    /// the wide one of the C++ class), so only the other runs again.
    pub fn of_pair_reusing(
        a: &str,
        b: &str,
        class: ToleranceClass,
        gains: &GainOverrides,
        mission: &Mission,
        registered: Option<&Run>,
    ) -> Option<Shadow> {
        Shadow::of_forced(a, b, class, gains, mission, registered, &[])
    }

    /// [`Shadow::of_pair_reusing`] with both runs made to take `forced`'s branches (the
    /// branches the pair's reference side was made to follow).
    pub fn of_forced(
        a: &str,
        b: &str,
        class: ToleranceClass,
        gains: &GainOverrides,
        mission: &Mission,
        registered: Option<&Run>,
        forced: &[(usize, Branch)],
    ) -> Option<Shadow> {
        let (variant, profile) = reference_of(a, b)?;
        let (precision, factors) = narrow_arithmetic(class)?;
        let own = Reference::new(variant, profile);
        let narrow = Reference { precision, factors, ..own };
        let wide = Reference { precision: Precision::Double, factors: Factors::Exact, ..own };
        let run = |r: &Reference| -> Option<std::borrow::Cow<Run>> {
            let same = r.precision == own.precision && r.factors == own.factors;
            match registered.filter(|_| same) {
                Some(run) => Some(std::borrow::Cow::Borrowed(run)),
                None => r.run_forced(mission, gains, forced).ok().map(std::borrow::Cow::Owned),
            }
        };
        let (narrow, wide) = (run(&narrow)?, run(&wide)?);
        Some(Shadow::between(&narrow, &wide))
    }

    /// The distance at `row`, if both runs reached it.
    pub fn at(&self, row: usize) -> Option<&[Option<f64>; COLUMNS.len()]> {
        self.distance.get(row)
    }
}

/// `|n − w|` per column (`+∞` if either is not finite; `None` where a column is not kept).
fn row_distance(n: &StateRow, w: &StateRow) -> [Option<f64>; COLUMNS.len()] {
    let mut d = [None; COLUMNS.len()];
    for (c, slot) in d.iter_mut().enumerate().skip(1) {
        if let (Some(x), Some(y)) = (n.values[c], w.values[c]) {
            *slot =
                Some(if x.is_finite() && y.is_finite() { (x - y).abs() } else { f64::INFINITY });
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::states::{column, StepKind};

    fn run_of(values: &[[f64; 2]]) -> Run {
        let states =
            crate::io::states::StateTrajectory { precision: Precision::Double, rows: vec![] };
        let mut run = Run { states, events: vec![], failure: None, artifacts: Default::default() };
        for (k, [north, heading]) in values.iter().enumerate() {
            let mut row = StateRow { values: [None; 15], step: StepKind::Integrated };
            row.values[column::TIME] = Some(k as f64);
            row.values[column::NORTH] = Some(*north);
            row.values[column::HEADING] = Some(*heading);
            run.states.rows.push(row);
        }
        run
    }

    #[test]
    fn the_distance_is_per_row_and_column_and_infinite_where_a_side_is_not_finite() {
        let narrow = run_of(&[[1.0, 0.5], [2.0, f64::NAN], [3.0, 0.0]]);
        let wide = run_of(&[[1.25, 0.5], [1.5, 0.25]]);
        let s = Shadow::between(&narrow, &wide);
        assert_eq!(s.distance.len(), 2, "only the rows both runs reached");
        assert_eq!(s.parted, Some(2), "one run went on where the other stopped");
        assert_eq!(s.at(0).unwrap()[column::NORTH], Some(0.25));
        assert_eq!(s.at(0).unwrap()[column::HEADING], Some(0.0));
        assert_eq!(s.at(1).unwrap()[column::NORTH], Some(0.5));
        assert_eq!(s.at(1).unwrap()[column::HEADING], Some(f64::INFINITY));
        assert_eq!(s.at(0).unwrap()[column::EAST], None, "a column neither keeps");
        assert_eq!(
            s.at(0).unwrap()[column::TIME],
            None,
            "the time is compared exactly, not estimated"
        );
        assert!(s.at(2).is_none());
    }

    #[test]
    fn each_class_has_the_narrow_arithmetic_of_its_port() {
        assert_eq!(
            narrow_arithmetic(ToleranceClass::Single),
            Some((Precision::Single, Factors::Exact))
        );
        assert_eq!(
            narrow_arithmetic(ToleranceClass::DoubleWithFloatMatrices),
            Some((Precision::Double, Factors::Single))
        );
        assert_eq!(narrow_arithmetic(ToleranceClass::Double), None);
    }

    #[test]
    fn the_reference_of_a_pair_is_its_reference_side_or_the_one_a_control_stands_in_for() {
        assert_eq!(reference_of("lisp-new", "ref-new:lisp"), Some((Variant::New, Profile::Lisp)));
        assert_eq!(reference_of("ref-old:cpp", "cpp-old"), Some((Variant::Original, Profile::Cpp)));
        assert_eq!(
            reference_of("cpp-new", "ref-new:cpp!NorthOffsetSubmerged"),
            Some((Variant::New, Profile::Cpp))
        );
        assert_eq!(reference_of("lisp-new", "cpp-new"), None);
    }

    #[test]
    fn a_registered_run_is_reused_only_for_the_arithmetic_it_was_run_in() {
        // A turning, rolling mission, so that every arithmetic rounds differently.
        let mission = Mission::from_fn(80, |k| {
            let t = k as f64 * 0.1;
            let mut w = crate::io::mission::level_record(t, k % 40 == 0);
            w[crate::io::mission::field::R] = 0.05 * (0.3 * t).sin();
            w[crate::io::mission::field::P] = 0.02 * (0.7 * t).cos();
            w[crate::io::mission::field::AY] = 0.3 * (0.5 * t).sin();
            w[crate::io::mission::field::WATER_SPEED] = 3.0;
            w
        });
        let gains = GainOverrides::default();
        for (port, reference, class) in crate::registry::must_agree_pairs() {
            let registered = crate::registry::lookup(reference)
                .unwrap()
                .run(&mission, &gains, crate::implementations::RunOptions::default())
                .unwrap();
            let fresh = Shadow::of_pair(port, reference, class, &gains, &mission).unwrap();
            let reused = Shadow::of_pair_reusing(
                port,
                reference,
                class,
                &gains,
                &mission,
                Some(&registered),
            )
            .unwrap();
            assert_eq!(reused, fresh, "{port} vs {reference}");
            let measured = fresh.distance.iter().flatten().flatten().any(|d| *d > 0.0);
            assert!(measured, "{port} vs {reference}: the two arithmetics part");
        }
    }
}
