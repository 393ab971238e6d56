//! Negative controls: deliberately wrong filters that the gate must reject. `sans check`
//! runs them on every fixture and fails if any of them passes.

use sans_reference::{Fault, Profile, Variant};

use crate::compare::{compare_runs, PairResult};
use crate::tolerance::Context;
use crate::gains::Gains;
use crate::implementations::{Implementation, Reference, Run, RunOptions};
use crate::mission::Mission;
use crate::tolerance::must_agree;

/// The wrong filters: a fault of the reference, or the reference delayed by one sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Fault(Fault),
    /// Each row carries the state of the sample before (a one-sample time shift).
    OneSampleLate,
}

pub const CONTROLS: [Control; 4] = [
    Control::Fault(Fault::GravitySignFlipped),
    Control::Fault(Fault::K3K4Swapped),
    Control::Fault(Fault::CurrentTermDropped),
    Control::OneSampleLate,
];

impl Control {
    pub fn name(self) -> String {
        match self {
            Control::Fault(f) => format!("{f:?}"),
            Control::OneSampleLate => "OneSampleLate".into(),
        }
    }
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
}

impl Implementation for Wrong {
    fn id(&self) -> String {
        let mut honest = Reference::new(self.reference.variant, self.reference.profile);
        honest.fault = None;
        format!("{}!{}", honest.id(), self.control.name())
    }

    fn gain_names(&self) -> &'static [&'static str] {
        self.reference.gain_names()
    }

    fn run(&self, mission: &Mission, gains: &Gains, options: RunOptions) -> anyhow::Result<Run> {
        let mut run = self.reference.run(mission, gains, options)?;
        if self.control == Control::OneSampleLate {
            let rows = &mut run.states.rows;
            for k in (1..rows.len()).rev() {
                let time = rows[k].values[0];
                let step = rows[k].step;
                rows[k] = rows[k - 1];
                rows[k].values[0] = time;
                rows[k].step = step;
            }
        }
        Ok(run)
    }
}

/// Runs every control in place of the reference side of a must-agree pair and compares it
/// with the port; each result must disagree.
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
    for control in CONTROLS {
        let wrong = Wrong::new(control, variant, profile);
        let run = wrong.run(mission, gains, RunOptions::default())?;
        out.push((control, compare_runs(port_id, port, &wrong.id(), &run, class, context, mission)));
    }
    Ok(out)
}
