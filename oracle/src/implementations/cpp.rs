//! `cpp-new`, `cpp-old`: the adapter of the literal port of postfish/postnav/postins.

use sans_port::cpp_runtime::Istream;
use sans_port::postfish;
use sans_port::postins::Ins;
use sans_port::postnav::{NavStep, Navigator};
use sans_reference::Variant;

use super::{hand_over, Artifacts, Event, Implementation, RowSink, Run, RunOptions};
use crate::gains::GainOverrides;
use crate::mission::{Mission, MissionRecord};
use crate::states::{column, Precision, StateRow, StateTrajectory, StepKind};

/// The literal port of the C++ in one of its variants.
pub struct CppPort(pub Variant);

/// The gains as a recompiled toetypes.h would hold them: `#define Kn value` is a double
/// literal stored in a float.
#[derive(Debug, Clone, Copy)]
struct Defines {
    k1: Option<f32>,
    k2: Option<f32>,
    k3: Option<f32>,
    k4: Option<f32>,
}

impl Defines {
    fn of(gains: &GainOverrides) -> Defines {
        let gain = |name: &str| gains.wide(name).map(|v| v as f32);
        Defines { k1: gain("k1"), k2: gain("k2"), k3: gain("k3"), k4: gain("k4") }
    }

    /// Sets the INS's gain members as the constructor would have from the defines.
    fn apply(&self, ins: &mut Ins) {
        if let Some(k) = self.k1 {
            ins.kone1 = k;
            ins.kone2 = k;
        }
        if let Some(k) = self.k2 {
            ins.ktwo = k;
        }
        if let Some(k) = self.k3 {
            ins.kthree1 = k;
            ins.kthree2 = k;
        }
        if let Some(k) = self.k4 {
            ins.kfour1 = k;
            ins.kfour2 = k;
        }
    }
}

/// The schema row of the navigator after a `navPosit` (or the set-up).
fn state_row(nav: &Navigator, step: StepKind) -> StateRow {
    let ins = &nav.ins1;
    let mut values = [None; 15];
    values[column::TIME] = Some(nav.new_sample_time());
    // `posture` is x y z phi theta psi, the schema's north east depth roll pitch heading.
    for (k, value) in ins.posture.iter().enumerate() {
        values[column::NORTH + k] = Some(*value);
    }
    for (k, value) in ins.velocities[..3].iter().enumerate() {
        values[column::V_NORTH + k] = Some(*value);
    }
    values[column::CURRENT_NORTH] = Some(ins.current[0]);
    values[column::CURRENT_EAST] = Some(ins.current[1]);
    StateRow { values, step }
}

/// What the observed navigator steps amount to: the schema rows and the events; the rows are
/// handed to `sink` as they gather.
struct Observed<'a> {
    rows: Vec<StateRow>,
    inclination: Vec<usize>,
    read_past_end: bool,
    sink: RowSink<'a>,
    handed: usize,
}

impl Observed<'_> {
    fn after_nav_posit(&mut self, nav: &Navigator) {
        if nav.read_past_end {
            self.read_past_end = true;
            return;
        }
        let step = match nav.last_step {
            None => StepKind::SetUp,
            Some(NavStep::Gps) => StepKind::Reset,
            Some(NavStep::Ins) => StepKind::Integrated,
            Some(NavStep::InclinationError) => {
                self.inclination.push(self.rows.len());
                StepKind::Skipped
            }
        };
        self.rows.push(state_row(nav, step));
        self.handed = hand_over(&mut self.sink, Precision::Double, &self.rows, self.handed, false);
    }

    fn events(&self) -> Vec<Event> {
        let mut events = vec![];
        if !self.inclination.is_empty() {
            events.push(Event::InclinationError { indices: self.inclination.clone() });
        }
        let nan = |row: &StateRow| row.values.iter().position(|v| v.is_some_and(f64::is_nan));
        if let Some((index, col)) = self.rows.iter().enumerate().find_map(|(i, row)| nan(row).map(|c| (i, c))) {
            events.push(Event::NotANumber { index, time: self.rows[index].time(), column: crate::states::COLUMNS[col] });
        }
        if self.read_past_end {
            events.push(Event::ReadPastEnd);
        }
        events
    }
}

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
        crate::registry::id_of(&crate::registry::Source::Port(crate::registry::Language::Cpp, self.0)).to_string()
    }

    fn gain_names(&self) -> &'static [&'static str] {
        crate::gains::CPP_GAINS
    }

    fn run(&self, mission: &Mission, gains: &GainOverrides, options: RunOptions) -> anyhow::Result<Run> {
        self.run_streaming(mission, gains, options, &mut |_, _| {})
    }

    fn run_streaming(&self, mission: &Mission, gains: &GainOverrides, options: RunOptions, sink: RowSink) -> anyhow::Result<Run> {
        gains.check_known(&self.id(), self.gain_names())?;
        let defines = Defines::of(gains);
        let mut input = RecordStream::new(&mission.records);
        let (mut script, mut console_out, mut console_err) = (vec![], vec![], vec![]);
        let mut observed = Observed { rows: Vec::with_capacity(mission.records.len() + 1), inclination: vec![], read_past_end: false, sink, handed: 0 };
        {
            let script_out: Option<&mut dyn std::io::Write> = if options.script { Some(&mut script) } else { None };
            let variant = super::port_variant(self.0);
            let argv = ["postfish", "traject.dat"];
            let io = postfish::Io { input_file: &mut input, position_data: script_out, cout: &mut console_out, cerr: &mut console_err };
            let hooks = postfish::Hooks { configure: &mut |nav| defines.apply(&mut nav.ins1), after_nav_posit: &mut |nav| observed.after_nav_posit(nav) };
            postfish::main(&argv, io, variant, hooks);
        }
        hand_over(&mut observed.sink, Precision::Double, &observed.rows, observed.handed, true);
        let events = observed.events();
        Ok(Run {
            states: StateTrajectory { precision: Precision::Double, rows: observed.rows },
            events,
            failure: None,
            artifacts: Artifacts { script: options.script.then_some(script), console_out, console_err, ..Default::default() },
        })
    }
}
