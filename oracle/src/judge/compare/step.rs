//! The step check: every row of a judged implementation against the reference's step from
//! that implementation's own row before it (TOLERANCES.md, "The step check").
//!
//! The trajectory comparison (`compare`) holds a run to what the rounding of the whole run so
//! far can make of it; without attitude feedback, or with a weak K3, that is far more than one
//! wrong record. Here no step carries an earlier step's rounding: the reference is resumed
//! from the judged row before (its state, its integration clock and its last fix), takes the
//! record in the pair's narrow arithmetic, and the judged row must lie within that one step's
//! rounding of it: the linearised bound's sources of that step alone, at least the floor.

use nalgebra::{RealField, Vector2, Vector3};
use sans_reference::filter::Inclination;
use sans_reference::{Filter, State};

use super::{branch, Check, Divergence, Outcome, PairResult, Worst, THRESHOLD_WIDTH};
use crate::implementations::{measurement, state_row};
use crate::implementations::{Branch, Reference, Run};
use crate::io::gains::GainOverrides;
use crate::io::mission::{Mission, MissionRecord};
use crate::io::states::{column, StateRow, StepKind, COLUMNS};
use crate::judge::shadow::{narrow_arithmetic, reference_of};
use crate::judge::tolerance::{Feedback, Largest, Place, Tolerances};
use crate::registry::{entry, Source};
use crate::tolerance_class::ToleranceClass;

/// What the step check of one run found.
#[derive(Debug, Clone, PartialEq)]
pub struct StepCheck {
    /// Rows checked, each against the reference's step from the row before.
    pub rows: usize,
    /// The largest ratio of a row's distance from its prediction to that step's tolerance.
    pub worst_ratio: f64,
    pub worst: Option<Worst>,
    /// The largest step tolerance used, by quantity: what "the reference's step" allowed.
    pub largest: Largest,
    /// The first row that is not the reference's step from the row before.
    pub divergence: Option<Divergence>,
}

/// What a step starts from: the judged row before (none before the first), the time of the
/// last row that integrated (the clock a step's Δt is taken from) and of the last fix.
#[derive(Debug, Clone, Copy, Default)]
struct Before<'r> {
    row: Option<&'r StateRow>,
    clock: f64,
    last_fix: f64,
}

impl<'r> Before<'r> {
    fn after(self, row: &'r StateRow) -> Self {
        let time = row.time();
        let integrated = matches!(
            row.step,
            StepKind::SetUp | StepKind::Integrated | StepKind::IntegratedAndReset
        );
        Before {
            row: Some(row),
            clock: if integrated { time } else { self.clock },
            last_fix: if row.step.is_fix() { time } else { self.last_fix },
        }
    }
}

/// The filter a pair's steps are predicted with: the reference in the pair's narrow
/// arithmetic.
enum Predictor {
    /// The LISP class: `f32` on the single-float inputs.
    Single(Filter<f32>),
    /// The C++ class: `f64` with its factors rounded to `f32` (C1, C2).
    Double(Filter<f64>),
}

impl Predictor {
    fn of(reference: &Reference, class: ToleranceClass, gains: &GainOverrides) -> Option<Self> {
        let (_, factors) = narrow_arithmetic(class)?;
        let gains = gains.as_read_by(reference.profile);
        let reference =
            Reference { factors, ..Reference::new(reference.variant, reference.profile) };
        Some(match class {
            ToleranceClass::Single => Predictor::Single(reference.filter(|n| gains.single(n))),
            _ => Predictor::Double(reference.filter(|n| gains.wide(n))),
        })
    }

    /// The prediction of `record`'s row from `before`, made to take `branch` of the
    /// inclination threshold if given; `None` where the reference stops.
    fn predict(
        &self,
        before: &Before,
        record: &MissionRecord,
        branch: Option<Branch>,
    ) -> Option<StateRow> {
        match self {
            Predictor::Single(filter) => {
                step_from(filter, before, |i| record.single[i], record, branch)
            }
            Predictor::Double(filter) => {
                step_from(filter, before, |i| record.wide[i], record, branch)
            }
        }
    }
}

/// `filter` resumed from `before` (fresh before the first row) and stepped on `record`.
fn step_from<T: RealField + Copy>(
    filter: &Filter<T>,
    before: &Before,
    read: impl Fn(usize) -> T,
    record: &MissionRecord,
    branch: Option<Branch>,
) -> Option<StateRow> {
    let mut filter = *filter;
    if let Some(row) = before.row {
        let number = |x: f64| nalgebra::convert::<f64, T>(x);
        let v = |c: usize| number(row.values[c].unwrap_or(0.0));
        let vector = |c: usize| Vector3::new(v(c), v(c + 1), v(c + 2));
        filter = filter.resumed(State {
            time: number(before.clock),
            attitude: vector(column::ROLL),
            velocity: vector(column::V_NORTH),
            position: vector(column::NORTH),
            current: Vector2::new(v(column::CURRENT_NORTH), v(column::CURRENT_EAST)),
            rate_bias: vector(column::BIAS_P),
            last_fix_time: number(before.last_fix),
        });
    }
    let m = measurement(record, read);
    match branch {
        Some(Branch::Skip) => return Some(state_row(&filter.state, m.time, StepKind::Skipped)),
        Some(Branch::Integrate) => filter.semantics.inclination = Inclination::Clamp,
        _ => {}
    }
    let step = filter.step(&m).ok()?;
    Some(state_row(&filter.state, m.time, step))
}

/// The step check of side `judged` of a must-agree pair (`None` for a pair that need not
/// agree, a side that is itself a reference, or a class whose narrow arithmetic the reference
/// does not reproduce).
pub fn check_steps(
    (judged_id, judged): (&str, &Run),
    other_id: &str,
    class: ToleranceClass,
    gains: &GainOverrides,
    feedback: Feedback,
    mission: &Mission,
) -> Option<StepCheck> {
    crate::registry::must_agree(judged_id, other_id)?;
    let own = entry(judged_id).ok()?;
    if matches!(own.source, Source::Reference(..)) {
        return None;
    }
    let (variant, profile) = reference_of(judged_id, other_id)?;
    let predictor = Predictor::of(&Reference::new(variant, profile), class, gains)?;
    let mut check = StepCheck {
        rows: 0,
        worst_ratio: 0.0,
        worst: None,
        largest: Largest::default(),
        divergence: None,
    };
    let mut before = Before::default();
    for (row, (judged, record)) in judged.states.rows.iter().zip(&mission.records).enumerate() {
        check.rows += 1;
        match predict(&predictor, &before, judged, record) {
            Ok(predicted) => {
                let tol = step_tolerance(class, feedback, &before, &predicted, record);
                check.compare(row, judged, &predicted, &tol);
            }
            Err(predicted) => check.diverge(step_divergence(row, judged, predicted)),
        }
        before = before.after(judged);
    }
    Some(check)
}

/// The prediction of the judged row: the reference's own step, or where the judged side took
/// the other branch of the inclination threshold within the rounding's reach, that branch;
/// `Err` with what the reference did where it cannot take the judged side's step.
fn predict(
    predictor: &Predictor,
    before: &Before,
    judged: &StateRow,
    record: &MissionRecord,
) -> Result<StateRow, &'static str> {
    let own = predictor.predict(before, record, None);
    if let Some(predicted) = own.filter(|p| p.step == judged.step) {
        return Ok(predicted);
    }
    let argument = branch::argument(before.row, record);
    let branch =
        branch::branch_of(judged.step).filter(|_| (argument.abs() - 1.0).abs() <= THRESHOLD_WIDTH);
    match (branch, own) {
        (Some(branch), _) => match predictor.predict(before, record, Some(branch)) {
            Some(p) if p.step == judged.step => Ok(p),
            Some(p) => Err(p.step.as_str()),
            None => Err("stopped"),
        },
        (None, Some(p)) => Err(p.step.as_str()),
        (None, None) => Err("stopped"),
    }
}

fn step_divergence(row: usize, judged: &StateRow, predicted: &'static str) -> Divergence {
    Divergence {
        row,
        time: judged.time(),
        column: "step",
        a: judged.step.to_string(),
        b: predicted.to_string(),
        tolerance: 0.0,
        check: Check::Step,
    }
}

/// Each column's tolerance for one step: the rounding of that step alone, the linearised
/// bound's sources of one step with no error before it (`Tolerances::one_step`), at least the
/// floor.
fn step_tolerance(
    class: ToleranceClass,
    feedback: Feedback,
    before: &Before,
    predicted: &StateRow,
    record: &MissionRecord,
) -> [Option<f64>; 15] {
    let mut table =
        Tolerances::one_step(class, feedback, before.row, before.clock, before.last_fix);
    let mut tol = table.next_linear(predicted, record);
    for (c, t) in tol.iter_mut().enumerate() {
        if let Some(t) = t {
            *t = t.max(table.floor(c));
        }
    }
    tol
}

impl StepCheck {
    /// In one line: the rows stepped, the worst ratio and where, the largest step tolerance.
    pub fn note(&self) -> String {
        let worst = match &self.worst {
            Some(w) => format!(
                "worst {:.3} at record {} (t = {}, {})",
                self.worst_ratio,
                w.place.row,
                super::time_text(w.place.time),
                w.place.column
            ),
            None => "every row exactly the reference's step".to_string(),
        };
        let l = &self.largest;
        format!("step check: {} rows, {worst}; largest step tolerance: position {:.3e} ft, velocity {:.3e} ft/s, current {:.3e} ft/s, attitude {:.3e} rad", self.rows, l.position, l.velocity, l.current, l.attitude)
    }

    /// Widens the largest tolerance of column `c`'s quantity to `t`.
    fn widen(&mut self, c: usize, t: f64) {
        let Largest { position, velocity, current, attitude } = &mut self.largest;
        let slot = match c {
            column::NORTH | column::EAST => position,
            column::V_NORTH | column::V_EAST => velocity,
            column::CURRENT_NORTH | column::CURRENT_EAST => current,
            column::ROLL | column::PITCH | column::HEADING => attitude,
            _ => return,
        };
        *slot = slot.max(t);
    }

    fn diverge(&mut self, divergence: Divergence) {
        if self.divergence.is_none() {
            self.divergence = Some(divergence);
        }
    }

    /// Every column the judged row and the prediction both have, against its tolerance (a
    /// non-finite value is never within one).
    fn compare(
        &mut self,
        row: usize,
        judged: &StateRow,
        predicted: &StateRow,
        tol: &[Option<f64>; 15],
    ) {
        let time = judged.time();
        for c in 1..COLUMNS.len() {
            let (Some(x), Some(y), Some(t)) = (judged.values[c], predicted.values[c], tol[c])
            else {
                continue;
            };
            self.widen(c, t);
            let w = super::value::measure(Place { row, time, column: COLUMNS[c] }, x, y, t);
            super::value::keep_worst(&mut self.worst_ratio, &mut self.worst, w);
            if w.beyond() && self.divergence.is_none() {
                self.divergence = Some(w.divergence(x, y, Check::Step));
            }
        }
    }
}

/// The comparison with the first side's step check: a step that is not the reference's is a
/// disagreement there, even where the trajectory agrees or cannot decide.
pub(super) fn with_steps(mut result: PairResult, steps: Option<StepCheck>) -> PairResult {
    if let Some(divergence) = steps.as_ref().and_then(|s| s.divergence.clone()) {
        if !result.disagrees() {
            result.outcome = Outcome::Diverged(divergence);
        }
    }
    result.steps = steps;
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::implementations::RunOptions;
    use crate::io::mission::{field, level_record};
    use crate::registry::{lookup, ports};
    use approx::assert_relative_eq;

    /// Five seconds turning at 0.2 rad/s, rolled a little, 2 ft/s, in a current, a fix every
    /// second.
    fn turning() -> Mission {
        Mission::from_fn(50, |k| {
            let t = k as f64 * 0.1;
            let mut v = level_record(t, k % 10 == 0);
            v[field::R] = 0.2;
            v[field::AY] = 1.5;
            v[field::HEADING] = 0.2 * t;
            v[field::WATER_SPEED] = 2.0;
            v[field::NORTH] = 2.2 * t;
            v[field::EAST] = 0.3 * t;
            v
        })
    }

    fn run(id: &str, mission: &Mission, gains: &GainOverrides) -> Run {
        lookup(id).unwrap().run(mission, gains, RunOptions::default()).unwrap()
    }

    fn row(step: StepKind, time: f64) -> StateRow {
        let mut values = [None; 15];
        values[column::TIME] = Some(time);
        StateRow { values, step }
    }

    #[test]
    fn the_clock_and_the_last_fix_follow_the_judged_rows() {
        let rows = [
            row(StepKind::SetUp, 0.0),
            row(StepKind::Integrated, 0.1),
            row(StepKind::Reset, 0.2),
            row(StepKind::Skipped, 0.3),
            row(StepKind::IntegratedAndReset, 0.4),
        ];
        let mut before = Before::default();
        let mut seen = vec![];
        for r in &rows {
            before = before.after(r);
            seen.push((before.clock, before.last_fix));
        }
        // A reset (the C++'s GPS record) and a skip leave the integration clock; a fix moves
        // the last fix's time.
        assert_eq!(seen, [(0.0, 0.0), (0.1, 0.0), (0.1, 0.2), (0.1, 0.2), (0.4, 0.4)]);
    }

    /// Every port's run is the reference's step from its own row before, on every row, at the
    /// defaults and without attitude feedback; the C++ ports to within their state's rounding.
    #[test]
    fn every_port_passes_its_own_step_check_on_every_row() {
        let m = turning();
        for gains in ["", "k1=0,k2=0,k3=0.1,k4=0.9"] {
            let gains = GainOverrides::parse(gains).unwrap();
            for port in ports() {
                let (twin, class) = port.twin.clone().unwrap();
                let a = run(&port.id, &m, &gains);
                let fb = super::super::feedback(&gains, &port.id, &twin);
                let check = check_steps((&port.id, &a), &twin, class, &gains, fb, &m).unwrap();
                assert_eq!(check.rows, a.states.rows.len(), "{}", port.id);
                assert!(
                    check.divergence.is_none() && check.worst_ratio < 1.0,
                    "{}: {check:?}",
                    port.id
                );
                let l = check.largest;
                assert!(
                    l.position > 0.0 && l.velocity > 0.0 && l.current > 0.0 && l.attitude > 0.0
                );
                assert!(l.position < 1e-3 && l.velocity < 1e-4 && l.attitude < 1e-5, "{l:?}");
                let worst = match check.worst {
                    Some(_) => format!("worst {:.3} at record ", check.worst_ratio),
                    None => "every row exactly the reference's step".to_string(),
                };
                let note = check.note();
                assert!(note.starts_with(&format!("step check: 50 rows, {worst}")), "{note}");
                assert!(note.contains("; largest step tolerance: position "), "{note}");
                // The C++ ports are the float-factor reference's step to within their `f64`
                // state's rounding: the narrow step rounds the factors as they do.
                if class == ToleranceClass::DoubleWithFloatMatrices {
                    assert!(check.worst_ratio < 1e-6, "{}: {check:?}", port.id);
                }
                // A reference is not step-checked: it is what the steps are taken with; nor is
                // a pair that need not agree (the other variant's reference).
                let b = run(&twin, &m, &gains);
                assert_eq!(check_steps((&twin, &b), &port.id, class, &gains, fb, &m), None);
                let other = if twin.starts_with("ref-new") { "ref-old" } else { "ref-new" };
                let other = format!("{other}{}", &twin[7..]);
                assert_eq!(check_steps((&port.id, &a), &other, class, &gains, fb, &m), None);
            }
        }
    }

    /// A record whose roll argument is 10⁻⁷ past 1 (within the threshold's width): the C++'s
    /// reference skips it. A side that integrated it instead (the reference made to) is the
    /// reference's step of that branch, as is the port, which skips it; a side that skipped a
    /// record far from the threshold is not (`E` where the reference gives `I`).
    #[test]
    fn a_branch_at_the_threshold_is_the_reference_step_of_that_branch() {
        use sans_reference::{Profile, Variant};
        let gains = GainOverrides::default();
        let plain = turning();
        let theta =
            run("ref-new:cpp", &plain, &gains).states.rows[24].values[column::PITCH].unwrap();
        let mut m = plain.clone();
        let mut wide = m.records[25].wide;
        wide[field::AY] = (1.0 + 1e-7) * crate::judge::tolerance::GRAVITY * theta.cos();
        m.records[25] = MissionRecord::from_wide(wide);
        let reference = Reference::new(Variant::New, Profile::Cpp);
        let class = ToleranceClass::DoubleWithFloatMatrices;
        let fb = super::super::feedback(&gains, "cpp-new", "ref-new:cpp");
        let check = |run: &Run| {
            check_steps(("cpp-new", run), "ref-new:cpp", class, &gains, fb, &m).unwrap()
        };
        let port = run("cpp-new", &m, &gains);
        assert_eq!(port.states.rows[25].step, StepKind::Skipped);
        assert_eq!(check(&port).divergence, None);
        let integrated = reference.run_forced(&m, &gains, &[(25, Branch::Integrate)]).unwrap();
        assert_eq!(integrated.states.rows[25].step, StepKind::Integrated);
        let c = check(&integrated);
        assert!(c.divergence.is_none() && c.worst_ratio < 1.0, "{c:?}");
        // The branch, but not its kind: a reset claimed where none was.
        let mut claimed = integrated.clone();
        claimed.states.rows[25].step = StepKind::IntegratedAndReset;
        let d = check(&claimed).divergence.expect("a reset where none was");
        assert_eq!((d.row, d.column, d.a.as_str(), d.b.as_str()), (25, "step", "IG", "I"));
        let skipped = reference.run_forced(&m, &gains, &[(13, Branch::Skip)]).unwrap();
        let d = check(&skipped).divergence.expect("a skip far from the threshold");
        assert_eq!((d.row, d.column, d.a.as_str(), d.b.as_str()), (13, "step", "E", "I"));
    }

    /// The reference's own run is its own step on every row (no distance at all); with one
    /// row moved north, the worst ratio is that row's distance over its step's tolerance —
    /// under 1 for a few micro-feet, a divergence there for a milli-foot.
    #[test]
    fn the_worst_ratio_is_the_distance_over_that_steps_tolerance() {
        let m = turning();
        let gains = GainOverrides::default();
        let own = run("ref-new:lisp", &m, &gains);
        let fb = super::super::feedback(&gains, "lisp-new", "ref-new:lisp");
        let class = ToleranceClass::Single;
        let check =
            |r: &Run| check_steps(("lisp-new", r), "ref-new:lisp", class, &gains, fb, &m).unwrap();
        let exact = check(&own);
        assert_eq!((exact.worst_ratio, exact.worst, exact.divergence), (0.0, None, None));
        for (offset, rejected) in [(3e-6, false), (1e-3, true)] {
            let mut moved = own.clone();
            *moved.states.rows[25].values[column::NORTH].as_mut().unwrap() += offset;
            let c = check(&moved);
            let w = c.worst.expect("a distance");
            assert_eq!((w.place.row, w.place.column), (25, "north"), "{offset}");
            assert_relative_eq!(w.difference, offset, max_relative = 1e-6);
            assert_eq!(c.worst_ratio, w.difference / w.tolerance);
            assert_eq!(c.worst_ratio > 1.0, rejected, "{c:?}");
            assert_eq!(
                c.divergence.as_ref().map(|d| (d.row, d.column, d.tolerance)),
                rejected.then_some((25, "north", w.tolerance))
            );
        }
    }

    /// A value that is not finite is never within a step's tolerance.
    #[test]
    fn a_value_that_is_not_finite_fails_its_step() {
        let m = turning();
        let gains = GainOverrides::default();
        for bad in [f64::NAN, f64::INFINITY] {
            let mut wrong = run("lisp-new", &m, &gains);
            wrong.states.rows[25].values[column::NORTH] = Some(bad);
            let fb = super::super::feedback(&gains, "lisp-new", "ref-new:lisp");
            let class = ToleranceClass::Single;
            let c =
                check_steps(("lisp-new", &wrong), "ref-new:lisp", class, &gains, fb, &m).unwrap();
            let d = c.divergence.expect("rejected");
            assert_eq!((d.row, d.column), (25, "north"), "{bad}");
            assert_eq!(c.worst_ratio, f64::INFINITY);
        }
    }

    /// One record 0.01 ft north, in a comparison whose other side is that very run (so the
    /// trajectory agrees exactly): the step check rejects the record, and the next one (its
    /// step starts from the wrong row).
    #[test]
    fn one_wrong_record_is_rejected_by_the_step_check_alone() {
        let m = turning();
        let gains = GainOverrides::default();
        for (port, twin, class) in crate::registry::must_agree_pairs() {
            let mut wrong = run(port, &m, &gains);
            let north = wrong.states.rows[25].values[column::NORTH].as_mut().unwrap();
            *north += 0.01;
            let r = super::super::compare_runs((port, &wrong), (twin, &wrong), class, &gains, &m);
            assert_eq!(r.worst_ratio, 0.0, "{port}: the trajectory alone agrees");
            let Outcome::Diverged(d) = &r.outcome else { panic!("{port}: {r:?}") };
            assert_eq!((d.row, d.column, d.check), (25, "north", Check::Step), "{port}");
            assert!(d.tolerance < 0.001, "{port}: {d}");
            assert!(r.coverage().ends_with(&format!(
                "; 50 rows of {port} each checked against the reference's step from its row before"
            )));
        }
    }

    /// At rest 1 000 ft north, level, no fix: the north tolerance of a step is its floor,
    /// 16·ε·1 000 ft = 1 000·2⁻²⁰ ft; the velocity's is the linearised bound's one-step
    /// source `S·ε·(max(1, |v|) + Δt·(g + A + K3·(W + max(1, |v|))))` with S = 4, A = 0 (a
    /// level record's force is gravity's), W = 1 ft/s, K3 = 0.5, Δt = 0.1 s, plus the
    /// rounding `S·ε·|v'|` of the velocity it steps to.
    #[test]
    fn a_step_tolerance_by_hand() {
        let mission = Mission::from_fn(2, |k| level_record(k as f64 * 0.1, false));
        let gains = GainOverrides::parse("k3=0.5").unwrap();
        let mut at_rest = row(StepKind::Integrated, 0.0);
        for c in 1..15 {
            at_rest.values[c] = Some(0.0);
        }
        at_rest.values[column::NORTH] = Some(1000.0);
        let before = Before { row: Some(&at_rest), clock: 0.0, last_fix: 0.0 };
        let reference = Reference::new(sans_reference::Variant::New, sans_reference::Profile::Lisp);
        let class = ToleranceClass::Single;
        let predictor = Predictor::of(&reference, class, &gains).unwrap();
        let record = &mission.records[1];
        let narrow = predictor.predict(&before, record, None).unwrap();
        assert_eq!(
            (narrow.values[column::NORTH], narrow.step),
            (Some(1000.0), StepKind::Integrated)
        );
        let fb = super::super::feedback(&gains, "lisp-new", "ref-new:lisp");
        let tol = step_tolerance(class, fb, &before, &narrow, record);
        let eps = 2f64.powi(-24);
        assert_eq!(tol[column::NORTH], Some(1000.0 * 2f64.powi(-20)));
        let g = crate::judge::tolerance::GRAVITY;
        // The step's velocity is K3·Δt·W = 0.05 ft/s, whose own rounding the row adds.
        // Δt is the single-float record time's, as the LISP reads it.
        let dt = 0.1f32 as f64;
        let v = 4.0 * eps * (1.0 + dt * (g + 0.5 * (1.0 + 1.0))) + 4.0 * eps * (0.05f32 as f64);
        assert_eq!(narrow.values[column::V_NORTH], Some(0.05f32 as f64));
        assert_relative_eq!(tol[column::V_NORTH].unwrap(), v, max_relative = 1e-12);
    }

    /// A fix turns the position's last rounding into the current `K4/I` times: a fix 0.1 s
    /// after the last is allowed about ten times the current difference of one 1 s after it.
    #[test]
    fn a_fix_allows_the_current_what_k4_over_the_interval_makes_of_a_position_ulp() {
        let mission = Mission::from_fn(2, |k| {
            let mut v = level_record(k as f64 * 0.1, k == 1);
            v[field::NORTH] = 1000.0;
            v
        });
        let gains = GainOverrides::parse("k4=0.9").unwrap();
        let mut at = row(StepKind::Integrated, 0.0);
        for c in 1..15 {
            at.values[c] = Some(0.0);
        }
        at.values[column::NORTH] = Some(1000.0);
        let reference = Reference::new(sans_reference::Variant::New, sans_reference::Profile::Lisp);
        let class = ToleranceClass::Single;
        let predictor = Predictor::of(&reference, class, &gains).unwrap();
        let fb = super::super::feedback(&gains, "lisp-new", "ref-new:lisp");
        let record = &mission.records[1];
        let current = |last_fix: f64| {
            let before = Before { row: Some(&at), clock: 0.0, last_fix };
            let narrow = predictor.predict(&before, record, None).unwrap();
            assert_eq!(narrow.step, StepKind::IntegratedAndReset);
            step_tolerance(class, fb, &before, &narrow, record)[column::CURRENT_NORTH].unwrap()
        };
        let (short, long) = (current(0.0), current(-0.9));
        let ulp = 2.0 * 2f64.powi(-24) * 1000.0;
        assert!(short >= 0.9 / 0.1 * ulp && long >= 0.9 / 1.0 * ulp, "{short:e} {long:e}");
        assert_relative_eq!(short / long, 10.0, max_relative = 0.05);
    }

    #[test]
    fn a_step_divergence_says_what_the_reference_stepped_to() {
        let d = Divergence {
            row: 20,
            time: 2.0,
            column: "north",
            a: "1.5".into(),
            b: "1.75".into(),
            tolerance: 0.001,
            check: Check::Step,
        };
        assert_eq!(d.to_string(), "record 20 (t = 2), north: 1.5, where the reference's step from the same side's record before gives 1.75 (tolerance 1.000e-3)");
    }
}
