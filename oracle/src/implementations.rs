//! The one `Implementation` trait, and the one registry of implementation ids.
//!
//! Only this module (and the oracle built on it) knows every implementation.

use std::fmt;

use sans_port::cpp_runtime::Istream;
use sans_port::navigation_filter::{self as lisp, FilterError};
use sans_port::postnav::NavStep;
use sans_port::{postfish, postins};

use crate::gains::Gains;
use crate::mission::{Mission, MissionRecord};
use crate::states::{column, Precision, StateRow, StateTrajectory, StepKind};

/// What a caller wants besides the state rows.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// The C++ `postScrp` script.
    pub script: bool,
    /// The LISP `estimate.dat`.
    pub estimate: bool,
}

/// Something an implementation reports about a run.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// C8: the inclination-error return was taken on these records.
    InclinationError { indices: Vec<usize> },
    /// C9: the C++ read loop read past the last line and processed the stale sample again
    /// (undefined behaviour in the original; reproduced as observed, no state row written).
    ReadPastEnd,
    /// A state value became NaN (C8: `xIncline` is not checked).
    NotANumber { index: usize, time: f64, column: &'static str },
}

impl Event {
    /// Whether the run's output cannot be trusted as navigation (non-zero exit of `sans run`).
    pub fn is_error(&self) -> bool {
        matches!(self, Event::NotANumber { .. })
    }
}

impl fmt::Display for Event {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Event::InclinationError { indices } => write!(f, "C8 inclination error (|yIncline| > 1) on {} record(s), first at record {}: state left unchanged (step E)", indices.len(), indices[0]),
            Event::ReadPastEnd => {
                write!(f, "C9 the read loop read past the last line; the stale sample was processed again as in the executed original (its postScrp line is the duplicate last line; no state row)")
            }
            Event::NotANumber { index, time, column } => write!(f, "C8 state column `{column}` became NaN at record {index} (time {time}): asin(ax/g) of |ax/g| > 1 is not checked"),
        }
    }
}

/// A run that could not go on.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// Index of the record (0-based) and its time.
    pub index: usize,
    pub time: f64,
    pub message: String,
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "record {} (time {}): {}", self.index, self.time, self.message)
    }
}

/// Byte outputs in the originals' own formats.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Artifacts {
    pub script: Option<Vec<u8>>,
    pub estimate: Option<Vec<u8>>,
    /// One line per LISP GPS reset, just before it: time, estimated north, east, true north,
    /// east, time since the previous fix (the originals' `gps.dat`).
    pub gps_log: Option<Vec<u8>>,
    pub console_out: Vec<u8>,
    pub console_err: Vec<u8>,
}

/// The result of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub states: StateTrajectory,
    pub events: Vec<Event>,
    /// Set when the run stopped early; `states` then holds the rows before it.
    pub failure: Option<Failure>,
    pub artifacts: Artifacts,
}

/// A navigation filter the oracle can run.
pub trait Implementation: Sync {
    /// The id used everywhere (docs/DESIGN.md), e.g. `lisp-new` or `ref-new:lisp`.
    fn id(&self) -> String;
    /// The gain names it accepts.
    fn gain_names(&self) -> &'static [&'static str];
    /// Runs on a mission.
    fn run(&self, mission: &Mission, gains: &Gains, options: RunOptions) -> anyhow::Result<Run>;
}

/// Every filter id (docs/DESIGN.md). The reference takes a profile: `ref-new:lisp`, or `ref-new`
/// with `--profile lisp` on the command line.
pub const FILTER_IDS: [&str; 10] = ["lisp-new", "lisp-old", "cpp-new", "cpp-old", "ref-new:lisp", "ref-new:cpp", "ref-new:clean", "ref-old:lisp", "ref-old:cpp", "ref-old:clean"];

/// Looks an implementation up by id.
pub fn lookup(id: &str) -> anyhow::Result<Box<dyn Implementation>> {
    Ok(match id {
        "lisp-new" => Box::new(LispPort(lisp::Variant::New)),
        "lisp-old" => Box::new(LispPort(lisp::Variant::Original)),
        "cpp-new" => Box::new(CppPort(postins::Variant::New)),
        "cpp-old" => Box::new(CppPort(postins::Variant::Original)),
        "ref-new" | "ref-old" => anyhow::bail!("`{id}` needs a profile: `{id}:lisp`, `{id}:cpp` or `{id}:clean` (or --profile)"),
        _ if id.contains('!') => match crate::negative::Wrong::parse(id) {
            Some(w) => Box::new(w),
            None => anyhow::bail!("unknown negative control `{id}`; known: a reference id with one of !{}", crate::negative::CONTROLS.map(|c| c.name()).join(", !")),
        },
        _ => match Reference::parse(id) {
            Some(r) => Box::new(r),
            None => anyhow::bail!("unknown implementation `{id}`; known: {}", FILTER_IDS.join(", ")),
        },
    })
}

/// `lisp-new`, `lisp-old`: the literal port of navigation-filter.cl.
pub struct LispPort(pub lisp::Variant);

impl LispPort {
    /// `initialize-filter` with the printed defaults of `*filter-parameter-list*`, then the
    /// named overrides (the thesis's own edits, as `run_filter.lisp` applied them).
    pub fn filter(&self, gains: &Gains) -> lisp::NavigationFilter {
        let p = lisp::FILTER_PARAMETER_LIST;
        let angle_error_gain = gains.single("k1").unwrap_or(p[0]);
        let mut filter = lisp::initialize_filter(
            angle_error_gain,
            gains.single("kb").unwrap_or(p[1]),
            gains.single("k4").unwrap_or(p[4]),
            gains.single("current_north").unwrap_or(p[5]),
            gains.single("current_east").unwrap_or(p[6]),
            self.0,
        );
        if let Some(k2) = gains.single("k2") {
            filter.heading_error_gain = k2;
        }
        if let Some(k3) = gains.single("k3") {
            filter.velocity_error_gain = k3;
        }
        filter
    }
}

/// The single-float records the LISP reads.
pub fn lisp_mission_data(mission: &Mission) -> Vec<sans_port::perfect_autopilot::MissionElement> {
    mission.records.iter().map(|r| r.single).collect()
}

impl Implementation for LispPort {
    fn id(&self) -> String {
        match self.0 {
            lisp::Variant::New => "lisp-new".into(),
            lisp::Variant::Original => "lisp-old".into(),
        }
    }

    fn gain_names(&self) -> &'static [&'static str] {
        &["k1", "k2", "k3", "k4", "kb", "current_north", "current_east"]
    }

    fn run(&self, mission: &Mission, gains: &Gains, options: RunOptions) -> anyhow::Result<Run> {
        gains.check_known(&self.id(), self.gain_names())?;
        let mut filter = self.filter(gains);
        let data = lisp_mission_data(mission);
        let mut rows = Vec::with_capacity(data.len());
        let mut states = Vec::with_capacity(if options.estimate { data.len() } else { 0 });
        let mut gps_log = String::new();
        let mut last_fix = 0.0f32;
        let result = lisp::estimated_trajectory(&mut filter, &data, &mut |step| {
            let s = step.state;
            let mut values = [None; 15];
            let f = |x: f32| Some(x as f64);
            values[column::TIME] = f(s[0]);
            values[column::NORTH] = f(s[9]);
            values[column::EAST] = f(s[10]);
            values[column::ROLL] = f(s[4]);
            values[column::PITCH] = f(s[5]);
            values[column::HEADING] = f(s[6]);
            values[column::V_NORTH] = f(s[7]);
            values[column::V_EAST] = f(s[8]);
            values[column::CURRENT_NORTH] = f(s[11]);
            values[column::CURRENT_EAST] = f(s[12]);
            values[column::BIAS_P] = f(s[1]);
            values[column::BIAS_Q] = f(s[2]);
            values[column::BIAS_R] = f(s[3]);
            let step_kind = if let Some(b) = step.before_reset {
                let m = &data[step.index];
                gps_log += &format!("{:?} {:?} {:?} {:?} {:?} {:?}\n", m[0], b[9], b[10], m[9], m[10], m[0] - last_fix);
                last_fix = m[0];
                StepKind::IG
            } else {
                StepKind::I
            };
            rows.push(StateRow { values, step: step_kind });
            if options.estimate {
                states.push(s);
            }
        });
        let failure = result.err().map(|(index, error): (usize, FilterError)| Failure {
            index,
            time: mission.records[index].time(),
            message: match error {
                FilterError::ComplexPitch(_) | FilterError::ComplexRoll(_) => format!("{error} (QUIRK L8: Lisp would continue in complex arithmetic; the port stops)"),
                FilterError::GpsIntervalZero(_) => format!("{error} (QUIRK L14: Common Lisp signals division-by-zero; the port stops)"),
            },
        });
        let mut artifacts = Artifacts { gps_log: Some(gps_log.into_bytes()), ..Default::default() };
        if options.estimate && failure.is_none() {
            let mut out = vec![];
            sans_port::perfect_autopilot::write_filtered_data_to_file(&states, &mut out)?;
            artifacts.estimate = Some(out);
        }
        Ok(Run { states: StateTrajectory { precision: Precision::Single, rows }, events: vec![], failure, artifacts })
    }
}

/// `cpp-new`, `cpp-old`: the literal port of postfish/postnav/postins.
pub struct CppPort(pub postins::Variant);

/// The C++ `ifstream` over a mission's records: the 16 fields of each record in file order,
/// as `operator>>` reads them from a `traject.dat` that ends with a line break (the one read
/// past the last record then fails and sets `eof`).
pub struct RecordStream<'a> {
    records: &'a [MissionRecord],
    record: usize,
    field: usize,
    fail: bool,
}

impl<'a> RecordStream<'a> {
    pub fn new(records: &'a [MissionRecord]) -> Self {
        RecordStream { records, record: 0, field: 0, fail: false }
    }

    fn next(&mut self) -> Option<f64> {
        if self.fail || self.record >= self.records.len() {
            self.fail = true;
            return None;
        }
        let v = self.records[self.record].wide[self.field];
        self.field += 1;
        if self.field == 16 {
            self.field = 0;
            self.record += 1;
        }
        Some(v)
    }
}

impl Istream for RecordStream<'_> {
    fn extract_f64(&mut self, target: &mut f64) {
        if let Some(v) = self.next() {
            *target = v;
        }
    }

    fn extract_int(&mut self, target: &mut i32) {
        if let Some(v) = self.next() {
            *target = v as i32;
        }
    }

    fn eof(&self) -> bool {
        self.fail
    }

    fn fail(&self) -> bool {
        self.fail
    }
}

impl Implementation for CppPort {
    fn id(&self) -> String {
        match self.0 {
            postins::Variant::New => "cpp-new".into(),
            postins::Variant::Original => "cpp-old".into(),
        }
    }

    fn gain_names(&self) -> &'static [&'static str] {
        &["k1", "k2", "k3", "k4"]
    }

    fn run(&self, mission: &Mission, gains: &Gains, options: RunOptions) -> anyhow::Result<Run> {
        gains.check_known(&self.id(), self.gain_names())?;
        // A recompiled toetypes.h: `#define Kn value` is a double literal stored in a float.
        let gain = |name: &str| gains.wide(name).map(|v| v as f32);
        let (k1, k2, k3, k4) = (gain("k1"), gain("k2"), gain("k3"), gain("k4"));
        let mut input = RecordStream::new(&mission.records);
        let mut script = vec![];
        let mut console_out = vec![];
        let mut console_err = vec![];
        let mut rows = Vec::with_capacity(mission.records.len() + 1);
        let mut inclination = vec![];
        let mut events = vec![];
        let mut read_past_end = false;
        let mut record_index = 0usize;
        {
            let script_out: Option<&mut dyn std::io::Write> = if options.script { Some(&mut script) } else { None };
            postfish::main(
                &["postfish", "traject.dat"],
                &mut input,
                script_out,
                self.0,
                &mut |nav| {
                    let ins = &mut nav.ins1;
                    if let Some(k) = k1 {
                        ins.kone1 = k;
                        ins.kone2 = k;
                    }
                    if let Some(k) = k2 {
                        ins.ktwo = k;
                    }
                    if let Some(k) = k3 {
                        ins.kthree1 = k;
                        ins.kthree2 = k;
                    }
                    if let Some(k) = k4 {
                        ins.kfour1 = k;
                        ins.kfour2 = k;
                    }
                },
                &mut |nav| {
                    if nav.read_past_end {
                        read_past_end = true;
                        return;
                    }
                    let step = match nav.last_step {
                        None => StepKind::S,
                        Some(NavStep::Gps) => StepKind::G,
                        Some(NavStep::Ins) => StepKind::I,
                        Some(NavStep::InclinationError) => {
                            inclination.push(record_index);
                            StepKind::E
                        }
                    };
                    let ins = &nav.ins1;
                    let mut values = [None; 15];
                    values[column::TIME] = Some(nav.new_sample_time());
                    for k in 0..6 {
                        values[column::NORTH + k] = Some(ins.posture[k]);
                    }
                    for k in 0..3 {
                        values[column::V_NORTH + k] = Some(ins.velocities[k]);
                    }
                    values[column::CURRENT_NORTH] = Some(ins.current[0]);
                    values[column::CURRENT_EAST] = Some(ins.current[1]);
                    rows.push(StateRow { values, step });
                    record_index += 1;
                },
                &mut console_out,
                &mut console_err,
            );
        }
        if !inclination.is_empty() {
            events.push(Event::InclinationError { indices: inclination });
        }
        if let Some((index, row)) = rows.iter().enumerate().find(|(_, r)| r.values.iter().any(|v| v.is_some_and(f64::is_nan))) {
            let col = row.values.iter().position(|v| v.is_some_and(f64::is_nan)).expect("found");
            events.push(Event::NotANumber { index, time: row.time(), column: crate::states::COLUMNS[col] });
        }
        if read_past_end {
            events.push(Event::ReadPastEnd);
        }
        Ok(Run {
            states: StateTrajectory { precision: Precision::Double, rows },
            events,
            failure: None,
            artifacts: Artifacts { script: options.script.then_some(script), console_out, console_err, ..Default::default() },
        })
    }
}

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
}

use sans_reference as reference;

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

/// The reference's measurement of a mission record; `field` reads field i in the float type
/// wanted (`record.single[i]` or `record.wide[i]`).
pub fn measurement<T: nalgebra::RealField + Copy>(record: &MissionRecord, field: impl Fn(usize) -> T) -> reference::Measurement<T> {
    use nalgebra::{Vector2, Vector3};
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
        let precision = if profile == reference::Profile::Lisp { Precision::Single } else { Precision::Double };
        Reference { fault: None, perturbation: None, variant, profile, semantics: reference::Semantics::of(profile), precision }
    }

    /// Parses `ref-new:lisp` and the like.
    pub fn parse(id: &str) -> Option<Self> {
        let (base, profile) = id.split_once(':')?;
        let variant = match base {
            "ref-new" => reference::Variant::New,
            "ref-old" => reference::Variant::Original,
            _ => return None,
        };
        let profile = match profile {
            "lisp" => reference::Profile::Lisp,
            "cpp" => reference::Profile::Cpp,
            "clean" => reference::Profile::Clean,
            _ => return None,
        };
        Some(Reference::new(variant, profile))
    }

    fn run_in<T: nalgebra::RealField + Copy>(&self, mission: &Mission, read: impl Fn(&MissionRecord, usize) -> T, parse: impl Fn(&str) -> Option<T>) -> Run {
        use nalgebra::Vector2;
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
        filter.state.current = Vector2::new(parse("current_north").unwrap_or(T::zero()), parse("current_east").unwrap_or(T::zero()));
        let mut rows = Vec::with_capacity(mission.records.len());
        let mut failure = None;
        let mut skipped = vec![];
        let to64 = |x: T| nalgebra::try_convert::<T, f64>(x).expect("a real");
        let k3 = filter.gains.k3;
        for (index, record) in mission.records.iter().enumerate() {
            let m = measurement(record, |i| read(record, i));
            if self.perturb(&mut filter, k3, index, record) {
                let mut row = rows.last().copied().unwrap_or(StateRow { values: [None; 15], step: StepKind::I });
                row.values[column::TIME] = Some(to64(m.time));
                rows.push(row);
                continue;
            }
            let step = match filter.step(&m) {
                Ok(reference::StepKind::SetUp) => StepKind::S,
                Ok(reference::StepKind::Integrated) => StepKind::I,
                Ok(reference::StepKind::Reset) => StepKind::G,
                Ok(reference::StepKind::IntegratedAndReset) => StepKind::IG,
                Ok(reference::StepKind::Skipped) => {
                    skipped.push(index);
                    StepKind::E
                }
                Err(e) => {
                    let message = match e {
                        reference::StepError::TiltOutOfRange { argument } => format!("accelerometer tilt argument {} is beyond ±1", to64(argument)),
                        reference::StepError::FixIntervalZero => "two GPS fixes with no time between them".to_string(),
                    };
                    failure = Some(Failure { index, time: record.time(), message });
                    break;
                }
            };
            let s = filter.state;
            let mut values = [None; 15];
            values[column::TIME] = Some(to64(m.time));
            for k in 0..3 {
                values[column::NORTH + k] = Some(to64(s.position[k]));
                values[column::ROLL + k] = Some(to64(s.attitude[k]));
                values[column::V_NORTH + k] = Some(to64(s.velocity[k]));
                values[column::BIAS_P + k] = Some(to64(s.rate_bias[k]));
            }
            values[column::CURRENT_NORTH] = Some(to64(s.current.x));
            values[column::CURRENT_EAST] = Some(to64(s.current.y));
            rows.push(StateRow { values, step });
        }
        let events = if skipped.is_empty() { vec![] } else { vec![Event::InclinationError { indices: skipped }] };
        Run { states: StateTrajectory { precision: self.precision, rows }, events, failure, artifacts: Artifacts::default() }
    }

    /// Applies the perturbation before record `index`; `true` if the record is to be dropped.
    fn perturb<T: nalgebra::RealField + Copy>(&self, filter: &mut reference::Filter<T>, k3: T, index: usize, record: &MissionRecord) -> bool {
        let number = |x: f64| nalgebra::convert::<f64, T>(x);
        match self.perturbation {
            Some(Perturbation::CurrentOffset { from, north }) if index == from => filter.state.current.x += number(north),
            Some(Perturbation::K3Scaled { factor, depth }) => {
                filter.gains.k3 = if record.wide[crate::mission::field::DEPTH] >= depth { k3 * number(factor) } else { k3 };
            }
            Some(Perturbation::SampleDropped { index: dropped }) => return index == dropped,
            _ => {}
        }
        false
    }
}

impl Implementation for Reference {
    fn id(&self) -> String {
        let base = match self.variant {
            reference::Variant::New => "ref-new",
            reference::Variant::Original => "ref-old",
        };
        match self.fault {
            None => format!("{base}:{}", self.profile.name()),
            Some(fault) => format!("{base}:{}!{fault:?}", self.profile.name()),
        }
    }

    fn gain_names(&self) -> &'static [&'static str] {
        &["k1", "k2", "k3", "k4", "kb", "current_north", "current_east"]
    }

    fn run(&self, mission: &Mission, gains: &Gains, _options: RunOptions) -> anyhow::Result<Run> {
        gains.check_known(&self.id(), self.gain_names())?;
        Ok(match self.precision {
            Precision::Single => self.run_in::<f32>(mission, |r, i| r.single[i], |n| gains.single(n)),
            Precision::Double => self.run_in::<f64>(mission, |r, i| r.wide[i], |n| gains.wide(n)),
        })
    }
}
