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
use crate::judge::compare::{compare_shadowed, PairResult};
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
        Ok(run)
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
/// `shadow`, measured on the honest reference); each result must disagree.
pub fn run_controls(
    port_id: &str,
    port: &Run,
    mission: &Mission,
    gains: &GainOverrides,
    shadow: Option<&Shadow>,
) -> anyhow::Result<Vec<(Control, PairResult)>> {
    // A literal port's controls stand in for its twin, the reference of its variant and profile.
    let (variant, profile) =
        match crate::registry::entry(port_id).map(|e| (&e.source, e.makeup.defaults)) {
            Ok((crate::registry::Source::Port(_, variant), profile)) => (*variant, profile),
            _ => anyhow::bail!(
            "no negative controls for `{port_id}`: they stand in for a literal port's reference"
        ),
        };
    let honest = Reference::new(variant, profile).id();
    let class = must_agree(port_id, &honest).expect("a must-agree pair");
    let mut out = vec![];
    for control in CONTROLS.into_iter().filter(|c| c.applies(mission)) {
        let wrong = Wrong::new(control, variant, profile);
        let run = wrong.run(mission, gains, RunOptions::default())?;
        out.push((
            control,
            compare_shadowed((port_id, port), (&wrong.id(), &run), class, gains, mission, shadow),
        ));
    }
    Ok(out)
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
        let controls = run_controls("cpp-new", &honest, &dive, &gains, None).unwrap();
        assert_eq!(
            controls.iter().map(|c| c.0).collect::<Vec<_>>(),
            CONTROLS.to_vec(),
            "every control that applies, in order"
        );
        assert!(run_controls("ref-new:cpp", &honest, &dive, &gains, None).is_err());
    }
}
