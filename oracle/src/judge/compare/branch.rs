//! Branches of the inclination threshold followed, not abandoned: where one side of a
//! must-agree pair skips (or stops at) a record whose tilt argument is within the reference's
//! rounding of ±1 and the other does not, the reference — the one side the oracle can steer —
//! is run again made to take the judged side's branch there, and every row is compared with
//! that run. A branch the reference's rounding cannot take is a disagreement at that record.

use super::{compare_once, Divergence, Followed, Outcome, PairResult, Side, THRESHOLD_WIDTH};
use crate::implementations::{Branch, Reference, Run};
use crate::io::gains::GainOverrides;
use crate::io::mission::{field, Mission, MissionRecord};
use crate::io::states::{column, StateRow, StepKind};
use crate::judge::shadow::Shadow;

/// The most branches followed in one comparison: beyond it the pair is called apart there.
pub const MAX_BRANCHES: usize = 64;

/// A record where the two sides (or the shadow's two runs) took different branches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub row: usize,
    pub time: f64,
    /// What each side did there.
    pub took: [Branch; 2],
    pub argument: f64,
}

/// The branch a row's step is (`None` for a step that is no branch of the threshold).
pub(crate) fn branch_of(step: StepKind) -> Option<Branch> {
    match step {
        StepKind::Skipped => Some(Branch::Skip),
        StepKind::Integrated | StepKind::IntegratedAndReset => Some(Branch::Integrate),
        _ => None,
    }
}

/// The record's tilt arguments, roll `ÿ/(g·cos θ̂)` (θ̂ the pitch of the row before) and pitch
/// `ẍ/g`, whichever is nearer ±1.
pub(crate) fn argument(previous: Option<&StateRow>, record: &MissionRecord) -> f64 {
    let g = crate::judge::tolerance::GRAVITY;
    let theta = previous.and_then(|p| p.values[column::PITCH]).unwrap_or(0.0);
    let roll = record.wide[field::AY] / (g * theta.cos());
    let pitch = record.wide[field::AX] / g;
    if (roll.abs() - 1.0).abs() <= (pitch.abs() - 1.0).abs() {
        roll
    } else {
        pitch
    }
}

/// Whether the reference's own rounding can take either branch at `row`: the argument is
/// within [`THRESHOLD_WIDTH`] of ±1, or the shadow's two runs straddle the threshold there.
fn within_rounding(argument: f64, row: usize, shadow: Option<&Shadow>) -> bool {
    (argument.abs() - 1.0).abs() <= THRESHOLD_WIDTH || shadow.is_some_and(|s| s.parted == Some(row))
}

/// A branch at a row both sides wrote: one skipped and the other integrated, or both took the
/// same branch where the shadow's runs parted (the shadow is then run down it too).
pub fn row_point(
    row: usize,
    previous: Option<&StateRow>,
    [ra, rb]: [&StateRow; 2],
    record: &MissionRecord,
    shadow: Option<&Shadow>,
) -> Option<Point> {
    let took = [branch_of(ra.step)?, branch_of(rb.step)?];
    let parted_here = shadow.is_some_and(|s| s.parted == Some(row));
    if took[0] == took[1] && !parted_here {
        return None;
    }
    let argument = argument(previous, record);
    within_rounding(argument, row, shadow).then_some(Point { row, time: ra.time(), took, argument })
}

/// A branch where one side stopped at a record the other took: within the rounding, the
/// reference can be made to do what the other did.
pub fn stop_point(a: &Run, b: &Run, mission: &Mission, shadow: Option<&Shadow>) -> Option<Point> {
    let (stopped, other, index) = match (&a.failure, &b.failure) {
        (Some(f), _) if b.failure.as_ref().is_none_or(|g| g.index > f.index) => (0, b, f.index),
        (_, Some(f)) => (1, a, f.index),
        _ => return None,
    };
    let took_other = branch_of(other.states.rows.get(index)?.step)?;
    let record = mission.records.get(index)?;
    let previous = index.checked_sub(1).and_then(|k| other.states.rows.get(k));
    let argument = argument(previous, record);
    if !within_rounding(argument, index, shadow) {
        return None;
    }
    let mut took = [took_other; 2];
    took[stopped] = Branch::Stop;
    Some(Point { row: index, time: record.time(), took, argument })
}

/// Follows every pending branch of `result` (see the module's docs); a pair without a
/// reference side to steer, or with more than [`MAX_BRANCHES`], disagrees at the branch.
pub fn follow(
    mut result: PairResult,
    a: Side,
    b: Side,
    gains: &GainOverrides,
    mission: &Mission,
) -> PairResult {
    let Some((reference, judged)) = steerable(a.0, b.0) else { return abandon(result) };
    let (class, measured) = (result.class, result.measured);
    let mut forced: Vec<(usize, Branch)> = vec![];
    let mut followed: Vec<Followed> = vec![];
    while let Some(point) = result.pending {
        if forced.len() == MAX_BRANCHES || forced.iter().any(|f| f.0 == point.row) {
            return abandon(result);
        }
        let branch = point.took[judged];
        forced.push((point.row, branch));
        followed.push(Followed {
            row: point.row,
            time: point.time,
            branch,
            argument: point.argument,
        });
        let Ok(run) = reference.run_forced(mission, gains, &forced) else { return abandon(result) };
        let shadow = measured
            .then(|| Shadow::of_forced(a.0, b.0, class, gains, mission, Some(&run), &forced))
            .flatten();
        let steered = [(a.0, &run), (b.0, &run)][1 - judged];
        let (x, y) = if judged == 0 { (a, steered) } else { (steered, b) };
        result = compare_once(x, y, class, gains, mission, shadow.as_ref(), None);
        result.followed = followed.clone();
    }
    result
}

/// The registered reference of a must-agree pair and the index (0, 1) of the side it judges.
fn steerable(a: &str, b: &str) -> Option<(Reference, usize)> {
    crate::registry::must_agree(a, b)?;
    match (crate::registry::reference(a), crate::registry::reference(b)) {
        (_, Some(reference)) => Some((reference, 0)),
        (Some(reference), None) => Some((reference, 1)),
        (None, None) => None,
    }
}

/// A pending branch that cannot be followed: a disagreement at its record where the sides
/// parted, undecidable from it where only the shadow's runs did.
fn abandon(mut result: PairResult) -> PairResult {
    if let Some(point) = result.pending.take() {
        if point.took[0] == point.took[1] {
            let reason = "the reference's own runs in the pair's arithmetic and in f64 take different branches of the inclination threshold here, and they could not be made to take the pair's".to_string();
            result.outcome = Outcome::Undecidable { row: point.row, time: point.time, reason };
            return result;
        }
        let word = |b: Branch| match b {
            Branch::Skip => "E (skipped)",
            Branch::Integrate => "integrated",
            Branch::Stop => "stopped",
        };
        result.outcome = Outcome::Diverged(Divergence {
            row: point.row,
            time: point.time,
            column: "step",
            a: word(point.took[0]).to_string(),
            b: word(point.took[1]).to_string(),
            tolerance: 0.0,
            check: super::Check::Trajectory,
        });
    }
    result
}
