//! Negative controls: deliberately wrong filters that the gate must reject. `sans check`
//! runs them on every fixture and fails if any of them passes.
//!
//! Four are wrong from the first record (a sign, two gains, a dropped term, a one-sample
//! delay); four are right until the filters are dead reckoning and wrong only there, where
//! the tolerance has grown the most: they show that it stays tight along the whole run.

use sans_reference::{Fault, Profile, Variant};

use crate::compare::{compare_runs, PairResult};
use crate::gains::Gains;
use crate::implementations::{Implementation, Perturbation, Reference, Run, RunOptions};
use crate::mission::{field, Mission};
use crate::states::column;
use crate::tolerance::{must_agree, Context};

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
}

pub const CONTROLS: [Control; 8] = [
    Control::Fault(Fault::GravitySignFlipped),
    Control::Fault(Fault::K3K4Swapped),
    Control::Fault(Fault::CurrentTermDropped),
    Control::OneSampleLate,
    Control::NorthOffsetSubmerged,
    Control::CurrentOffsetSubmerged,
    Control::K3OffSubmerged,
    Control::SampleDroppedSubmerged,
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
            Control::K3OffSubmerged => mission.records.iter().any(|r| r.wide[field::DEPTH] >= SUBMERGED_DEPTH_FT),
            Control::NorthOffsetSubmerged | Control::CurrentOffsetSubmerged | Control::SampleDroppedSubmerged => first_leg(mission).is_some(),
            _ => true,
        }
    }

    fn perturbation(self, mission: &Mission) -> Option<Perturbation> {
        let leg = first_leg(mission);
        match self {
            Control::CurrentOffsetSubmerged => Some(Perturbation::CurrentOffset { from: leg?.0, north: CURRENT_OFFSET_FT_S }),
            Control::K3OffSubmerged => Some(Perturbation::K3Scaled { factor: K3_FACTOR, depth: SUBMERGED_DEPTH_FT }),
            Control::SampleDroppedSubmerged => leg.map(|(start, end)| Perturbation::SampleDropped { index: (start + end) / 2 }),
            _ => None,
        }
    }
}

/// The first submerged leg: records `[start, end)` between two GPS fixes more than 1.5 s
/// apart (or after the last fix), the filters dead reckoning.
pub fn first_leg(mission: &Mission) -> Option<(usize, usize)> {
    let fixes: Vec<usize> = mission.records.iter().enumerate().filter(|(_, r)| r.gps_fix()).map(|(k, _)| k).collect();
    let time = |k: usize| mission.records[k].time();
    let last = mission.records.len();
    for (k, &fix) in fixes.iter().enumerate() {
        let next = fixes.get(k + 1).copied().unwrap_or(last);
        let end_time = if next < last { time(next) } else { time(last - 1) };
        if next > fix + 1 && end_time - time(fix) > 1.5 {
            return Some((fix + 1, next));
        }
    }
    None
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
        let reference = Reference::parse(base)?;
        Some(Wrong::new(Control::parse(name)?, reference.variant, reference.profile))
    }
}

impl Implementation for Wrong {
    fn id(&self) -> String {
        format!("{}!{}", Reference::new(self.reference.variant, self.reference.profile).id(), self.control.name())
    }

    fn gain_names(&self) -> &'static [&'static str] {
        self.reference.gain_names()
    }

    fn run(&self, mission: &Mission, gains: &Gains, options: RunOptions) -> anyhow::Result<Run> {
        let reference = Reference { perturbation: self.control.perturbation(mission), ..self.reference };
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
                    row.values[column::NORTH] = row.values[column::NORTH].map(|n| n + NORTH_OFFSET_FT);
                }
            }
            _ => {}
        }
        Ok(run)
    }
}

/// Runs every control that applies to the mission in place of the reference side of a
/// must-agree pair and compares it with the port; each result must disagree.
pub fn run_controls(port_id: &str, port: &Run, mission: &Mission, gains: &Gains, context: Context) -> anyhow::Result<Vec<(Control, PairResult)>> {
    let (variant, profile) = match port_id {
        "lisp-new" => (Variant::New, Profile::Lisp),
        "lisp-old" => (Variant::Original, Profile::Lisp),
        "cpp-new" => (Variant::New, Profile::Cpp),
        "cpp-old" => (Variant::Original, Profile::Cpp),
        other => anyhow::bail!("no negative controls for `{other}`"),
    };
    let honest = Reference::new(variant, profile).id();
    let class = must_agree(port_id, &honest).expect("a must-agree pair");
    let mut out = vec![];
    for control in CONTROLS.into_iter().filter(|c| c.applies(mission)) {
        let wrong = Wrong::new(control, variant, profile);
        let run = wrong.run(mission, gains, RunOptions::default())?;
        out.push((control, compare_runs(port_id, port, &wrong.id(), &run, class, context, mission)));
    }
    Ok(out)
}
