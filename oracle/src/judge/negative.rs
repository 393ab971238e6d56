//! Negative controls: deliberately wrong filters that the gate must reject. `sans check`
//! runs them on every fixture and fails if any of them passes.
//!
//! Four are wrong from the first record (a sign, two gains, a dropped term, a one-sample
//! delay); four are right until the filters are dead reckoning and wrong only there, where
//! the tolerance has grown the most: they show that it stays tight along the whole run.

use sans_reference::{Fault, Profile, Variant};

use crate::implementations::{Implementation, Perturbation, Reference, Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::mission::{field, Mission, FIX_PERIOD_GAP_S};
use crate::io::states::column;
use crate::judge::compare::{
    compare_shadowed, compare_with_tolerances, Outcome, PairResult, RowTolerances,
};
use crate::judge::shadow::Shadow;
use crate::judge::tolerance::bound_for;
use crate::registry::must_agree;

/// The wrong filters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// A fault of the reference's equations.
    Fault(Fault),
    /// Each row carries the state of the sample before (a one-sample time shift).
    OneSampleLate,
    /// +0.1 ft north on every row from the first submerged record on.
    NorthOffsetSubmerged,
    /// The current estimate 0.01 ft/s further north from the first submerged record on.
    CurrentOffsetSubmerged,
    /// K3 1 % too large on records at least 0.5 ft deep.
    K3OffSubmerged,
    /// The record in the middle of the first submerged leg never reaches the filter.
    SampleDroppedSubmerged,
    /// +0.1 ft north on the second half of the last submerged leg, where the filters have
    /// dead reckoned longest and the tolerance is widest.
    NorthOffsetLate,
    /// The north velocity 0.01 ft/s off on the second half of the last submerged leg.
    VelocityOffsetLate,
    /// The heading 10⁻⁴ rad off on the second half of the last submerged leg.
    HeadingOffsetLate,
}

pub const CONTROLS: [Control; 11] = [
    Control::Fault(Fault::GravitySignFlipped),
    Control::Fault(Fault::K3K4Swapped),
    Control::Fault(Fault::CurrentTermDropped),
    Control::OneSampleLate,
    Control::NorthOffsetSubmerged,
    Control::CurrentOffsetSubmerged,
    Control::K3OffSubmerged,
    Control::SampleDroppedSubmerged,
    Control::NorthOffsetLate,
    Control::VelocityOffsetLate,
    Control::HeadingOffsetLate,
];

/// The size of each late control's error.
pub const NORTH_OFFSET_FT: f64 = 0.1;
pub const CURRENT_OFFSET_FT_S: f64 = 0.01;
pub const K3_FACTOR: f64 = 1.01;
pub const SUBMERGED_DEPTH_FT: f64 = 0.5;

impl Control {
    /// What the wrong filter does, for the reports (the variants' documentation, in a line).
    pub fn describe(self) -> &'static str {
        match self {
            Control::Fault(Fault::GravitySignFlipped) => "the longitudinal gravity term added instead of removed (ẍa + g sin θ)",
            Control::Fault(Fault::K3K4Swapped) => "K3 used where K4 belongs and the other way round",
            Control::Fault(Fault::CurrentTermDropped) => "the apparent current left out of the position (new) or velocity (original) equation",
            Control::OneSampleLate => "each row carries the state of the sample before (a one-sample time shift)",
            Control::NorthOffsetSubmerged => "+0.1 ft north on every row from the first submerged record on",
            Control::CurrentOffsetSubmerged => "the current estimate 0.01 ft/s further north from the first submerged record on",
            Control::K3OffSubmerged => "K3 1 % too large on records at least 0.5 ft deep",
            Control::SampleDroppedSubmerged => "the record in the middle of the first submerged leg never reaches the filter",
            Control::NorthOffsetLate => "+0.1 ft north on the second half of the last submerged leg, where the tolerance is widest",
            Control::VelocityOffsetLate => "the north velocity 0.01 ft/s off on the second half of the last submerged leg",
            Control::HeadingOffsetLate => "the heading 10⁻⁴ rad off on the second half of the last submerged leg",
        }
    }

    pub fn name(self) -> String {
        match self {
            Control::Fault(f) => format!("{f:?}"),
            other => format!("{other:?}"),
        }
    }

    /// The control named `name` (as in an id `ref-new:lisp!NAME`).
    pub fn parse(name: &str) -> Option<Control> {
        CONTROLS.into_iter().find(|c| c.name() == name)
    }

    /// Whether the control can be wrong on this mission (the late ones need a submerged leg).
    pub fn applies(self, mission: &Mission) -> bool {
        match self {
            Control::K3OffSubmerged => {
                mission.records.iter().any(|r| r.wide[field::DEPTH] >= SUBMERGED_DEPTH_FT)
            }
            Control::NorthOffsetSubmerged
            | Control::CurrentOffsetSubmerged
            | Control::SampleDroppedSubmerged => first_leg(mission).is_some(),
            Control::NorthOffsetLate | Control::VelocityOffsetLate | Control::HeadingOffsetLate => {
                legs(mission).last().is_some()
            }
            _ => true,
        }
    }

    /// Whether the control is one of the late offsets ([`Control::late_offset`]).
    pub fn is_late_offset(self) -> bool {
        matches!(
            self,
            Control::NorthOffsetLate | Control::VelocityOffsetLate | Control::HeadingOffsetLate
        )
    }

    /// The column and size of a late offset on `mission`: the bounds every must-agree tolerance
    /// stays under there (`tolerance::bound_for`: 0.1 ft, 0.01 ft/s, 10⁻⁴ rad at the thesis's
    /// scale), so that a mission faster or farther than the thesis's gets offsets its bounds
    /// can reject.
    pub fn late_offset(self, mission: &Mission) -> Option<(usize, f64)> {
        let bound = || bound_for(mission);
        match self {
            Control::NorthOffsetLate => Some((column::NORTH, bound().position)),
            Control::VelocityOffsetLate => Some((column::V_NORTH, bound().velocity)),
            Control::HeadingOffsetLate => Some((column::HEADING, bound().attitude)),
            _ => None,
        }
    }

    /// The first record the control makes wrong on `mission` (it applies there).
    pub fn starts_at(self, mission: &Mission) -> usize {
        let leg = first_leg(mission);
        match self {
            Control::Fault(_) => 0,
            Control::OneSampleLate => 1,
            Control::NorthOffsetSubmerged | Control::CurrentOffsetSubmerged => {
                leg.map_or(0, |l| l.0)
            }
            Control::SampleDroppedSubmerged => leg.map_or(0, |(start, end)| (start + end) / 2),
            Control::K3OffSubmerged => mission
                .records
                .iter()
                .position(|r| r.wide[field::DEPTH] >= SUBMERGED_DEPTH_FT)
                .unwrap_or(0),
            Control::NorthOffsetLate | Control::VelocityOffsetLate | Control::HeadingOffsetLate => {
                legs(mission).last().map_or(0, |&(start, end)| (start + end) / 2)
            }
        }
    }

    fn perturbation(self, mission: &Mission) -> Option<Perturbation> {
        let leg = first_leg(mission);
        match self {
            Control::CurrentOffsetSubmerged => {
                Some(Perturbation::CurrentOffset { from: leg?.0, north: CURRENT_OFFSET_FT_S })
            }
            Control::K3OffSubmerged => {
                Some(Perturbation::K3Scaled { factor: K3_FACTOR, depth: SUBMERGED_DEPTH_FT })
            }
            Control::SampleDroppedSubmerged => {
                leg.map(|(start, end)| Perturbation::SampleDropped { index: (start + end) / 2 })
            }
            _ => None,
        }
    }
}

/// Where a negative control stands after its comparison with the port.
#[derive(Debug, Clone, PartialEq)]
pub enum Standing {
    /// It disagrees with the port: the gate sees this error here.
    Rejected,
    /// It agrees with the port though its error shows on the honest reference: a wrong
    /// filter passed, a failure of `check`.
    NotRejected,
    /// It could not be placed: the comparison ends (both stop, or it becomes undecidable)
    /// before the record where its error starts.
    NotApplicable(String),
    /// Its whole effect on the honest reference is within the honest pair's tolerance on this
    /// mission and these gains (the largest effect, in the column where it came closest, and
    /// the tolerance there): no comparison could see it here.
    NotDetectable { effect: f64, tolerance: f64, column: &'static str },
}

impl Standing {
    /// The word the tables print.
    pub fn word(&self) -> &'static str {
        match self {
            Standing::Rejected => "rejected",
            Standing::NotRejected => "NOT REJECTED",
            Standing::NotApplicable(_) => "not applicable",
            Standing::NotDetectable { .. } => "not detectable here",
        }
    }

    /// Why, where it is not plainly rejected.
    pub fn reason(&self) -> String {
        match self {
            Standing::NotApplicable(why) => why.clone(),
            Standing::NotDetectable { effect, .. } if *effect == 0.0 => {
                "it computes exactly what the honest reference does here (as K3K4Swapped where K3 = K4)".to_string()
            }
            Standing::NotDetectable { effect, tolerance, column } => format!(
                "its largest effect on the honest reference, {effect:.3e} in {column}, is within the honest pair's tolerance {tolerance:.3e} there"
            ),
            _ => String::new(),
        }
    }
}

/// One control against one port under one set of gains, and where it stands.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlResult {
    pub port: String,
    pub control: Control,
    pub result: PairResult,
    pub standing: Standing,
}

/// The first submerged leg: records `[start, end)` between two GPS fixes more than 1.5 s
/// apart (or after the last fix), the filters dead reckoning.
pub fn first_leg(mission: &Mission) -> Option<(usize, usize)> {
    legs(mission).first().copied()
}

/// Every submerged leg, in order: records `[start, end)` between two GPS fixes more than
/// 1.5 s apart (or after the last fix).
pub fn legs(mission: &Mission) -> Vec<(usize, usize)> {
    let fixes: Vec<usize> =
        mission.records.iter().enumerate().filter(|(_, r)| r.gps_fix()).map(|(k, _)| k).collect();
    let time = |k: usize| mission.records[k].time();
    let last = mission.records.len();
    let mut out = vec![];
    for (k, &fix) in fixes.iter().enumerate() {
        let next = fixes.get(k + 1).copied().unwrap_or(last);
        let end_time = if next < last { time(next) } else { time(last - 1) };
        if next > fix + 1 && end_time - time(fix) > FIX_PERIOD_GAP_S {
            out.push((fix + 1, next));
        }
    }
    out
}

/// A wrong version of `ref-{variant}:{profile}` that stands in for it.
pub struct Wrong {
    pub control: Control,
    pub reference: Reference,
}

impl Wrong {
    pub fn new(control: Control, variant: Variant, profile: Profile) -> Self {
        let mut reference = Reference::new(variant, profile);
        if let Control::Fault(f) = control {
            reference.fault = Some(f);
        }
        Wrong { control, reference }
    }

    /// `ref-new:lisp!NAME` and the like.
    pub fn parse(id: &str) -> Option<Self> {
        let (base, name) = id.split_once('!')?;
        let reference = crate::registry::reference(base)?;
        Some(Wrong::new(Control::parse(name)?, reference.variant, reference.profile))
    }
}

impl Implementation for Wrong {
    fn id(&self) -> String {
        format!(
            "{}!{}",
            Reference::new(self.reference.variant, self.reference.profile).id(),
            self.control.name()
        )
    }

    fn gain_names(&self) -> &'static [&'static str] {
        self.reference.gain_names()
    }

    fn run(
        &self,
        mission: &Mission,
        gains: &GainOverrides,
        options: RunOptions,
    ) -> anyhow::Result<Run> {
        let reference =
            Reference { perturbation: self.control.perturbation(mission), ..self.reference };
        let mut run = reference.run(mission, gains, options)?;
        self.edit_rows(&mut run, mission);
        Ok(run)
    }
}

impl Wrong {
    /// The wrong run from the honest reference's own run on the same mission and gains, where
    /// the control only edits its rows (`None` where it changes the filter: it must run).
    pub fn from_honest(&self, honest: &Run, mission: &Mission) -> Option<Run> {
        if self.reference.fault.is_some() || self.control.perturbation(mission).is_some() {
            return None;
        }
        let mut run = honest.clone();
        self.edit_rows(&mut run, mission);
        Some(run)
    }

    /// The row edits of a control that moves the output, not the filter.
    fn edit_rows(&self, run: &mut Run, mission: &Mission) {
        let rows = &mut run.states.rows;
        match self.control {
            Control::OneSampleLate => {
                for k in (1..rows.len()).rev() {
                    let (time, step) = (rows[k].values[column::TIME], rows[k].step);
                    rows[k] = rows[k - 1];
                    rows[k].values[column::TIME] = time;
                    rows[k].step = step;
                }
            }
            Control::NorthOffsetSubmerged => {
                let start = first_leg(mission).map_or(rows.len(), |leg| leg.0);
                for row in rows.iter_mut().skip(start) {
                    row.values[column::NORTH] =
                        row.values[column::NORTH].map(|n| n + NORTH_OFFSET_FT);
                }
            }
            control if control.is_late_offset() => {
                let (c, offset) = control.late_offset(mission).expect("a late offset");
                let (start, end) = legs(mission).last().copied().unwrap_or((0, 0));
                for row in rows.iter_mut().take(end).skip((start + end) / 2) {
                    row.values[c] = row.values[c].map(|x| x + offset);
                }
            }
            _ => {}
        }
    }
}

/// Looks an implementation up by id, a negative control (`ref-new:lisp!NAME`) included: the
/// registry knows the honest ids; the wrong filters are built here, on the tolerances.
pub fn lookup(id: &str) -> anyhow::Result<Box<dyn Implementation>> {
    if !id.contains('!') {
        return crate::registry::lookup(id);
    }
    match Wrong::parse(id) {
        Some(w) => Ok(Box::new(w)),
        None => anyhow::bail!(
            "unknown negative control `{id}`; known: a reference id with one of !{}",
            CONTROLS.map(|c| c.name()).join(", !")
        ),
    }
}

/// Runs every control that applies to the mission in place of the reference side of a
/// must-agree pair and compares it with the port, held to the honest pair's tolerance (its
/// `shadow`, measured on the honest reference `honest`); each stands as [`Standing`] says.
pub fn run_controls(
    (port_id, port): (&str, &Run),
    honest: &Run,
    mission: &Mission,
    gains: &GainOverrides,
    shadow: Option<&Shadow>,
) -> anyhow::Result<Vec<ControlResult>> {
    // A literal port's controls stand in for its twin, the reference of its variant and profile.
    let (variant, profile) =
        match crate::registry::entry(port_id).map(|e| (&e.source, e.makeup.defaults)) {
            Ok((crate::registry::Source::Port(_, variant), profile)) => (*variant, profile),
            _ => anyhow::bail!(
            "no negative controls for `{port_id}`: they stand in for a literal port's reference"
        ),
        };
    let honest_id = Reference::new(variant, profile).id();
    let class = must_agree(port_id, &honest_id).expect("a must-agree pair");
    let mut out = vec![];
    let tolerances = RowTolerances::of((port_id, port), &honest_id, class, gains, mission, shadow);
    for control in CONTROLS.into_iter().filter(|c| c.applies(mission)) {
        let wrong = Wrong::new(control, variant, profile);
        let run = match wrong.from_honest(honest, mission) {
            Some(run) => run,
            None => wrong.run(mission, gains, RunOptions::default())?,
        };
        let (wrong_side, port_side) = ((wrong.id(), &run), (port_id, port));
        let result = compare_with_tolerances(
            port_side,
            (&wrong_side.0, wrong_side.1),
            class,
            gains,
            mission,
            shadow,
            &tolerances,
        );
        let standing = if result.disagrees() {
            Standing::Rejected
        } else {
            let effect = || {
                let honest = (honest_id.as_str(), honest);
                compare_shadowed(honest, (&wrong.id(), &run), class, gains, mission, shadow)
            };
            stand(control, &result, mission, effect)
        };
        out.push(ControlResult { port: port_id.to_string(), control, result, standing });
    }
    Ok(out)
}

/// Where a control the port's comparison did not reject stands: not applicable when the
/// comparison ended before its first wrong record, not detectable when even the honest
/// reference cannot tell it apart (`effect`, that comparison), else not rejected.
fn stand(
    control: Control,
    result: &PairResult,
    mission: &Mission,
    effect: impl FnOnce() -> PairResult,
) -> Standing {
    let start = control.starts_at(mission);
    if result.rows <= start {
        let why = match &result.outcome {
            Outcome::Undecidable { row, .. } => format!("undecidable from record {row}"),
            _ => format!("the pair stops at record {}", result.rows),
        };
        return Standing::NotApplicable(format!(
            "{why}, before record {start}, where its error starts"
        ));
    }
    let seen = effect();
    if seen.disagrees() {
        return Standing::NotRejected;
    }
    let (effect, tolerance, column) = seen
        .worst
        .map_or((0.0, 0.0, "every column"), |w| (w.difference, w.tolerance, w.place.column));
    Standing::NotDetectable { effect, tolerance, column }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lookup_resolves_controls_and_defers_the_rest_to_the_registry() {
        assert_eq!(
            lookup("ref-new:lisp!NorthOffsetSubmerged").unwrap().id(),
            "ref-new:lisp!NorthOffsetSubmerged"
        );
        assert_eq!(lookup("lisp-new").unwrap().id(), "lisp-new");
        assert!(lookup("ref-new:lisp!Nope")
            .err()
            .unwrap()
            .to_string()
            .contains("unknown negative control"));
        assert!(
            crate::registry::lookup("ref-new:lisp!NorthOffsetSubmerged").is_err(),
            "the registry builds no wrong filter"
        );
    }
    use crate::io::mission::MissionRecord;

    /// Records every 0.5 s, fixes at the listed records, depth 1 ft where not a fix.
    fn mission(records: usize, fixes: &[usize]) -> Mission {
        Mission::from_fn(records, |k| {
            let mut v = crate::io::mission::level_record(k as f64 * 0.5, fixes.contains(&k));
            v[field::DEPTH] = if fixes.contains(&k) { 0.0 } else { 1.0 };
            v
        })
    }

    #[test]
    fn the_first_leg_by_hand() {
        // Fixes at 0, 1 (0.5 s apart: no leg), then 2 and 6 (2 s apart: records 3..6).
        assert_eq!(first_leg(&mission(10, &[0, 1, 2, 6])), Some((3, 6)));
        // A leg of exactly 1.5 s is not one (fixes every 1.5 s while surfaced), 2 s is.
        assert_eq!(first_leg(&mission(10, &[0, 3, 6, 9])), None);
        assert_eq!(first_leg(&mission(10, &[0, 4, 5])), Some((1, 4)));
        // After the last fix, up to the end of the mission.
        assert_eq!(first_leg(&mission(10, &[0, 1])), Some((2, 10)));
        assert_eq!(first_leg(&mission(3, &[0, 1])), None, "one record, 0.5 s, after the last fix");
        assert_eq!(first_leg(&mission(10, &[])), None, "no fix, no leg between fixes");
        assert_eq!(first_leg(&mission(10, &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9])), None);
        // Two consecutive fixes 2 s apart leave no record between them: no leg there.
        let mut sparse = mission(3, &[0, 1]);
        for (k, r) in sparse.records.iter_mut().enumerate() {
            let mut v = r.wide;
            v[field::TIME] = 2.0 * k as f64;
            *r = MissionRecord::from_wide(v);
        }
        assert_eq!(first_leg(&sparse), Some((2, 3)));
    }

    #[test]
    fn every_control_is_named_once_and_parses_back() {
        let names: Vec<String> = CONTROLS.iter().map(|c| c.name()).collect();
        assert_eq!(
            names[..4],
            ["GravitySignFlipped", "K3K4Swapped", "CurrentTermDropped", "OneSampleLate"]
        );
        for c in CONTROLS {
            assert_eq!(Control::parse(&c.name()), Some(c));
        }
        assert_eq!(Control::parse("NoSuchControl"), None);
        let wrong = Wrong::parse("ref-old:cpp!K3OffSubmerged").unwrap();
        assert_eq!(wrong.id(), "ref-old:cpp!K3OffSubmerged");
        assert_eq!(
            wrong.gain_names(),
            Reference::new(Variant::Original, Profile::Cpp).gain_names()
        );
        assert!(
            Wrong::parse("ref-old:cpp").is_none() && Wrong::parse("ref-old:cpp!Nope").is_none()
        );
    }

    #[test]
    fn the_late_controls_apply_where_there_is_a_submerged_leg_and_say_where() {
        let dive = mission(20, &[0, 1, 10]);
        let surfaced = mission(20, &(0..20).collect::<Vec<_>>());
        for c in CONTROLS {
            assert!(c.applies(&dive), "{c:?}");
            let late = matches!(
                c,
                Control::NorthOffsetSubmerged
                    | Control::CurrentOffsetSubmerged
                    | Control::SampleDroppedSubmerged
                    | Control::K3OffSubmerged
            ) || c.is_late_offset();
            assert_eq!(c.applies(&surfaced), !late, "{c:?} on a mission always at the surface");
        }
        assert_eq!(
            Control::CurrentOffsetSubmerged.perturbation(&dive),
            Some(Perturbation::CurrentOffset { from: 2, north: CURRENT_OFFSET_FT_S })
        );
        assert_eq!(
            Control::K3OffSubmerged.perturbation(&dive),
            Some(Perturbation::K3Scaled { factor: K3_FACTOR, depth: SUBMERGED_DEPTH_FT })
        );
        assert_eq!(
            Control::SampleDroppedSubmerged.perturbation(&dive),
            Some(Perturbation::SampleDropped { index: 6 }),
            "the middle of records 2..10"
        );
        assert_eq!(Control::OneSampleLate.perturbation(&dive), None);
        assert_eq!(
            Control::NorthOffsetSubmerged.perturbation(&dive),
            None,
            "applied to the rows, not the filter"
        );
    }

    /// A control the port's comparison did not reject stands by where the comparison ended
    /// and by what the honest reference shows of it.
    #[test]
    fn a_control_not_rejected_is_not_applicable_not_detectable_or_not_rejected() {
        let dive = mission(20, &[0, 1, 10]);
        let starts: Vec<usize> = CONTROLS.iter().map(|c| c.starts_at(&dive)).collect();
        // Legs 2..10 and 11..20; depth 1 ft from record 2; the last leg's second half at 15.
        assert_eq!(starts, [0, 0, 0, 1, 2, 2, 2, 6, 15, 15, 15]);
        let gains = GainOverrides::default();
        let honest = Reference::new(Variant::New, Profile::Clean)
            .run(&dive, &gains, RunOptions::default())
            .unwrap();
        let class = crate::tolerance_class::ToleranceClass::Double;
        let same = compare_shadowed(("a", &honest), ("b", &honest), class, &gains, &dive, None);
        assert!(same.agrees());
        let mut short = same.clone();
        short.rows = 15;
        assert_eq!(
            stand(Control::NorthOffsetLate, &short, &dive, || unreachable!()),
            Standing::NotApplicable(
                "the pair stops at record 15, before record 15, where its error starts".into()
            )
        );
        let mut undecidable = same.clone();
        undecidable.outcome = Outcome::Undecidable { row: 9, time: 4.5, reason: "r".into() };
        undecidable.rows = 9;
        let Standing::NotApplicable(why) =
            stand(Control::NorthOffsetLate, &undecidable, &dive, || unreachable!())
        else {
            panic!()
        };
        assert!(why.starts_with("undecidable from record 9, before record 15"), "{why}");
        let identical = stand(Control::NorthOffsetLate, &same, &dive, || same.clone());
        assert_eq!(
            identical,
            Standing::NotDetectable { effect: 0.0, tolerance: 0.0, column: "every column" }
        );
        assert!(identical.reason().starts_with("it computes exactly what the honest reference"));
        let wrong = Wrong::new(Control::NorthOffsetLate, Variant::New, Profile::Clean)
            .run(&dive, &gains, RunOptions::default())
            .unwrap();
        let seen = compare_shadowed(("a", &honest), ("b", &wrong), class, &gains, &dive, None);
        assert!(seen.disagrees());
        assert_eq!(stand(Control::NorthOffsetLate, &same, &dive, || seen), Standing::NotRejected);
        assert_eq!(
            (Standing::Rejected.word(), Standing::NotRejected.word()),
            ("rejected", "NOT REJECTED")
        );
    }

    #[test]
    fn the_late_offsets_cover_the_second_half_of_the_last_leg_only() {
        // Legs 2..5 and 7..12 (fixes at 0, 1, 5, 6, 12; records 13..16 after the last fix span
        // only 1.5 s): the last leg's second half is 9..12.
        let m = mission(16, &[0, 1, 5, 6, 12]);
        assert_eq!(legs(&m), vec![(2, 5), (7, 12)]);
        let gains = GainOverrides::default();
        let honest = Reference::new(Variant::New, Profile::Clean)
            .run(&m, &gains, RunOptions::default())
            .unwrap();
        for control in
            [Control::NorthOffsetLate, Control::VelocityOffsetLate, Control::HeadingOffsetLate]
        {
            let (c, offset) = control.late_offset(&m).unwrap();
            let wrong = Wrong::new(control, Variant::New, Profile::Clean)
                .run(&m, &gains, RunOptions::default())
                .unwrap();
            for (k, (h, w)) in honest.states.rows.iter().zip(&wrong.states.rows).enumerate() {
                let expected = if (9..12).contains(&k) { offset } else { 0.0 };
                approx::assert_abs_diff_eq!(
                    w.values[c].unwrap() - h.values[c].unwrap(),
                    expected,
                    epsilon = 1e-12
                );
            }
        }
        let sizes =
            [Control::NorthOffsetLate, Control::VelocityOffsetLate, Control::HeadingOffsetLate]
                .map(|c| c.late_offset(&m).unwrap().1);
        assert_eq!(sizes, [0.1, 0.01, 1e-4], "the thesis-scale bounds on a slow, near mission");
        assert_eq!(Control::OneSampleLate.late_offset(&m), None);
    }

    #[test]
    fn the_row_controls_shift_by_one_sample_and_offset_from_the_leg() {
        let dive = mission(20, &[0, 1, 10]);
        let gains = GainOverrides::default();
        let honest = Reference::new(Variant::New, Profile::Clean)
            .run(&dive, &gains, RunOptions::default())
            .unwrap();
        let late = Wrong::new(Control::OneSampleLate, Variant::New, Profile::Clean)
            .run(&dive, &gains, RunOptions::default())
            .unwrap();
        for k in 1..honest.states.rows.len() {
            let (h, l) = (&honest.states.rows, &late.states.rows);
            assert_eq!(
                (l[k].values[column::TIME], l[k].step),
                (h[k].values[column::TIME], h[k].step),
                "row {k} keeps its time and step"
            );
            assert_eq!(l[k].values[1..], h[k - 1].values[1..], "row {k} carries the state before");
        }
        let north = Wrong::new(Control::NorthOffsetSubmerged, Variant::New, Profile::Clean)
            .run(&dive, &gains, RunOptions::default())
            .unwrap();
        for (k, (h, n)) in honest.states.rows.iter().zip(&north.states.rows).enumerate() {
            let offset = n.values[column::NORTH].unwrap() - h.values[column::NORTH].unwrap();
            approx::assert_abs_diff_eq!(
                offset,
                if k >= 2 { NORTH_OFFSET_FT } else { 0.0 },
                epsilon = 1e-9
            );
        }
        let controls = run_controls(("cpp-new", &honest), &honest, &dive, &gains, None).unwrap();
        assert_eq!(
            controls.iter().map(|c| c.control).collect::<Vec<_>>(),
            CONTROLS.to_vec(),
            "every control that applies, in order"
        );
        assert!(run_controls(("ref-new:cpp", &honest), &honest, &dive, &gains, None).is_err());
    }
}
