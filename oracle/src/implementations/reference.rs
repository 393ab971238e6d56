//! `ref-new:*`, `ref-old:*`: the adapter of the idiomatic reimplementation.

use nalgebra::{RealField, Vector2, Vector3};
use sans_reference as reference;

use super::{Artifacts, Event, Failure, Implementation, Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::mission::{Mission, MissionRecord};
use crate::io::states::{column, Precision, StateRow, StateTrajectory, StepKind};

/// `ref-new`, `ref-old` with a profile (`ref-new:lisp`, …), or with any set of switches (the
/// ladder's rungs): the idiomatic reimplementation.
pub struct Reference {
    /// A negative control's deliberate error (`None` for the real reference).
    pub fault: Option<reference::Fault>,
    /// A negative control's deliberate error that starts later in the mission (`None` for
    /// the real reference).
    pub perturbation: Option<Perturbation>,
    pub variant: reference::Variant,
    /// The profile the defaults and the name come from.
    pub profile: reference::Profile,
    pub semantics: reference::Semantics,
    pub precision: Precision,
    /// How finely a step's factors are rounded (the C++'s `float` matrices, for the shadow
    /// estimate of a tolerance; [`reference::Factors::Exact`] for every registered id).
    pub factors: reference::Factors,
}

/// A deliberate error of a negative control that is right until some record of the mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Perturbation {
    /// From record `from` on, the current estimate is `north` ft/s further north.
    CurrentOffset { from: usize, north: f64 },
    /// On every record whose depth is at least `depth` ft, K3 is multiplied by `factor`.
    K3Scaled { factor: f64, depth: f64 },
    /// Record `index` is never given to the filter; its row repeats the state before it.
    SampleDropped { index: usize },
}

/// What the reference is made to do at a record where the implementation it judges took one
/// side of the inclination threshold and the reference the other (`judge::compare` follows
/// the judged side's branch, where the reference's own rounding could have taken it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Branch {
    /// Skip the record (the C++'s inclination error), keeping the state.
    Skip,
    /// Integrate it, the tilt argument saturated to ±1.
    Integrate,
    /// Stop there (the LISP port's complex `asin`).
    Stop,
}

/// The reference's measurement of a mission record; `field` reads field i in the float type
/// wanted (`record.single[i]` or `record.wide[i]`).
pub fn measurement<T: RealField + Copy>(
    record: &MissionRecord,
    field: impl Fn(usize) -> T,
) -> reference::Measurement<T> {
    reference::Measurement {
        time: field(0),
        specific_force: Vector3::new(field(1), field(2), field(3)),
        body_rates: Vector3::new(field(4), field(5), field(6)),
        heading: field(7),
        water_speed: field(8),
        gps: record.gps_fix().then(|| Vector2::new(field(9), field(10))),
    }
}

/// The double-precision measurements of a whole mission.
pub fn measurements(mission: &Mission) -> Vec<reference::Measurement<f64>> {
    mission.records.iter().map(|r| measurement(r, |i| r.wide[i])).collect()
}

impl Reference {
    /// The profile as docs/DESIGN.md defines it: LISP in `f32`, the others in `f64`.
    pub fn new(variant: reference::Variant, profile: reference::Profile) -> Self {
        let precision =
            if profile == reference::Profile::Lisp { Precision::Single } else { Precision::Double };
        Reference {
            fault: None,
            perturbation: None,
            variant,
            profile,
            semantics: reference::Semantics::of(profile),
            precision,
            factors: reference::Factors::Exact,
        }
    }

    /// The filter with the gains given (each missing one the profile's default) and the
    /// initial current.
    pub(crate) fn filter<T: RealField + Copy>(
        &self,
        parse: impl Fn(&str) -> Option<T>,
    ) -> reference::Filter<T> {
        let defaults = reference::Gains::<T>::defaults(self.profile);
        let gains = reference::Gains {
            k1: parse("k1").unwrap_or(defaults.k1),
            k2: parse("k2").unwrap_or(defaults.k2),
            k3: parse("k3").unwrap_or(defaults.k3),
            k4: parse("k4").unwrap_or(defaults.k4),
            kb: parse("kb").unwrap_or(defaults.kb),
        };
        let mut filter = reference::Filter::new(gains, self.variant, self.semantics);
        filter.fault = self.fault;
        filter.factors = self.factors;
        filter.state.current = Vector2::new(
            parse("current_north").unwrap_or(T::zero()),
            parse("current_east").unwrap_or(T::zero()),
        );
        filter
    }

    fn run_in<T: RealField + Copy>(
        &self,
        mission: &Mission,
        read: impl Fn(&MissionRecord, usize) -> T,
        parse: impl Fn(&str) -> Option<T>,
        forced: &[(usize, Branch)],
    ) -> Run {
        let mut filter = self.filter(parse);
        let mut rows = Vec::with_capacity(mission.records.len());
        let mut failure = None;
        let mut skipped = vec![];
        let k3 = filter.gains.k3;
        for (index, record) in mission.records.iter().enumerate() {
            let m = measurement(record, |i| read(record, i));
            if self.perturb(&mut filter, k3, index, record) {
                let mut row = rows
                    .last()
                    .copied()
                    .unwrap_or(StateRow { values: [None; 15], step: StepKind::Integrated });
                row.values[column::TIME] = Some(to_f64(m.time));
                rows.push(row);
                continue;
            }
            let branch = forced.iter().find(|f| f.0 == index).map(|f| f.1);
            if branch == Some(Branch::Skip) {
                skipped.push(index);
                rows.push(state_row(&filter.state, m.time, StepKind::Skipped));
                continue;
            }
            if branch == Some(Branch::Stop) {
                let message = "stopped where the implementation it judges stopped, at the inclination threshold".to_string();
                failure = Some(Failure { index, time: record.time(), message });
                break;
            }
            let policy = filter.semantics.inclination;
            if branch == Some(Branch::Integrate) {
                filter.semantics.inclination = reference::filter::Inclination::Clamp;
            }
            let stepped = filter.step(&m);
            filter.semantics.inclination = policy;
            match stepped {
                Ok(step) => {
                    if step == StepKind::Skipped {
                        skipped.push(index);
                    }
                    rows.push(state_row(&filter.state, m.time, step));
                }
                Err(e) => {
                    failure =
                        Some(Failure { index, time: record.time(), message: failure_message(e) });
                    break;
                }
            }
        }
        let events = if skipped.is_empty() {
            vec![]
        } else {
            vec![Event::InclinationError { indices: skipped }]
        };
        Run {
            states: StateTrajectory { precision: self.precision, rows },
            events,
            failure,
            artifacts: Artifacts::default(),
        }
    }

    /// Applies the perturbation before record `index`; `true` if the record is to be dropped.
    fn perturb<T: RealField + Copy>(
        &self,
        filter: &mut reference::Filter<T>,
        k3: T,
        index: usize,
        record: &MissionRecord,
    ) -> bool {
        let number = |x: f64| nalgebra::convert::<f64, T>(x);
        match self.perturbation {
            Some(Perturbation::CurrentOffset { from, north }) if index == from => {
                filter.state.current.x += number(north)
            }
            Some(Perturbation::K3Scaled { factor, depth }) => {
                filter.gains.k3 = if record.wide[crate::io::mission::field::DEPTH] >= depth {
                    k3 * number(factor)
                } else {
                    k3
                };
            }
            Some(Perturbation::SampleDropped { index: dropped }) => return index == dropped,
            _ => {}
        }
        false
    }
}

impl Implementation for Reference {
    fn id(&self) -> String {
        let id = reference_id(self.variant, self.profile);
        match self.fault {
            None => id.to_string(),
            Some(fault) => format!("{id}!{fault:?}"),
        }
    }

    fn gain_names(&self) -> &'static [&'static str] {
        crate::io::gains::LISP_GAINS
    }

    fn run(
        &self,
        mission: &Mission,
        gains: &GainOverrides,
        _options: RunOptions,
    ) -> anyhow::Result<Run> {
        self.run_forced(mission, gains, &[])
    }
}

impl Reference {
    /// A run made to take `forced`'s branch at each of its records (and its own elsewhere).
    pub fn run_forced(
        &self,
        mission: &Mission,
        gains: &GainOverrides,
        forced: &[(usize, Branch)],
    ) -> anyhow::Result<Run> {
        gains.check_known(&self.id(), self.gain_names())?;
        let gains = &gains.as_read_by(self.profile);
        Ok(match self.precision {
            Precision::Single => {
                self.run_in::<f32>(mission, |r, i| r.single[i], |n| gains.single(n), forced)
            }
            Precision::Double => {
                self.run_in::<f64>(mission, |r, i| r.wide[i], |n| gains.wide(n), forced)
            }
        })
    }
}

fn to_f64<T: RealField + Copy>(x: T) -> f64 {
    nalgebra::try_convert::<T, f64>(x).expect("a real")
}

/// The schema row of the reference's state after a step on the sample at `time`.
pub(crate) fn state_row<T: RealField + Copy>(
    s: &reference::State<T>,
    time: T,
    step: StepKind,
) -> StateRow {
    let mut values = [None; 15];
    values[column::TIME] = Some(to_f64(time));
    for k in 0..3 {
        values[column::NORTH + k] = Some(to_f64(s.position[k]));
        values[column::ROLL + k] = Some(to_f64(s.attitude[k]));
        values[column::V_NORTH + k] = Some(to_f64(s.velocity[k]));
        values[column::BIAS_P + k] = Some(to_f64(s.rate_bias[k]));
    }
    values[column::CURRENT_NORTH] = Some(to_f64(s.current.x));
    values[column::CURRENT_EAST] = Some(to_f64(s.current.y));
    StateRow { values, step }
}

fn failure_message<T: RealField + Copy>(error: reference::StepError<T>) -> String {
    match error {
        reference::StepError::TiltOutOfRange { argument } => {
            format!("accelerometer tilt argument {} is beyond ±1", to_f64(argument))
        }
        reference::StepError::FixIntervalZero => {
            "two GPS fixes with no time between them".to_string()
        }
    }
}
/// `ref-new:lisp` and the like: the reference's ids are composed from variant and profile.
pub fn reference_id(variant: reference::Variant, profile: reference::Profile) -> String {
    format!("{}:{}", reference_base(variant), profile.name())
}

/// `ref-new` or `ref-old`.
pub fn reference_base(variant: reference::Variant) -> &'static str {
    match variant {
        reference::Variant::New => "ref-new",
        reference::Variant::Original => "ref-old",
    }
}
