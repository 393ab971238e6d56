//! `cpp-new`, `cpp-old`: the adapter of the literal port of postfish/postnav/postins.

use sans_port::cpp_runtime::Istream;
use sans_port::postfish;
use sans_port::postins::Ins;
use sans_port::postnav::{NavStep, Navigator};
use sans_reference::Variant;

use super::{Artifacts, Event, Implementation, RowSink, RowStream, Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::mission::{Mission, MissionError, MissionRecord, RecordBlocks};
use crate::io::recycled::Recycled;
use crate::io::states::{column, Precision, StateRow, StateTrajectory, StepKind};

/// The literal port of the C++ in one of its variants.
pub struct CppPort {
    pub variant: Variant,
    /// Its id, given by the registry entry that constructs it.
    pub id: String,
}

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

/// The schema columns the navigator fills: the time, `posture` (north, east, depth, roll,
/// pitch, heading), the first three `velocities` and the current (no rate biases).
pub const NAVIGATOR_COLUMNS: [usize; 12] = [
    column::TIME,
    column::NORTH,
    column::EAST,
    column::DEPTH,
    column::ROLL,
    column::PITCH,
    column::HEADING,
    column::V_NORTH,
    column::V_EAST,
    column::V_DOWN,
    column::CURRENT_NORTH,
    column::CURRENT_EAST,
];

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

/// What the observed navigator steps amount to: the schema rows (handed to the sink as they
/// gather) and the events.
struct Observed<'a> {
    rows: RowStream<'a>,
    inclination: Vec<usize>,
    /// The first NaN: (row, column).
    not_a_number: Option<(usize, usize, f64)>,
    read_past_end: bool,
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
                self.inclination.push(self.rows.count());
                StepKind::Skipped
            }
        };
        let row = state_row(nav, step);
        if self.not_a_number.is_none() {
            self.not_a_number = row
                .values
                .iter()
                .position(|v| v.is_some_and(f64::is_nan))
                .map(|column| (self.rows.count(), column, row.time()));
        }
        self.rows.push(row);
    }

    fn events(&self) -> Vec<Event> {
        let mut events = vec![];
        if !self.inclination.is_empty() {
            events.push(Event::InclinationError { indices: self.inclination.clone() });
        }
        if let Some((index, column, time)) = self.not_a_number {
            events.push(Event::NotANumber {
                index,
                time,
                column: crate::io::states::COLUMNS[column],
            });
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
    source: Source<'a>,
    /// The mission error that ended the blocks.
    error: Option<MissionError>,
    /// The record being read and its next field (16: all read).
    current: [f64; 16],
    field: usize,
    /// The next record of the source's block.
    record: usize,
    fail: bool,
}

/// Where a [`RecordStream`]'s records come from.
enum Source<'a> {
    Whole(&'a [MissionRecord]),
    /// A streamed mission: the block being read, and those after it.
    Blocks(Recycled<MissionRecord>, RecordBlocks<'a>),
}

impl<'a> RecordStream<'a> {
    pub fn new(records: &'a [MissionRecord]) -> Self {
        Self::of(Source::Whole(records))
    }

    /// Over a streamed mission's blocks; a mission error ends the file there (and is kept).
    pub fn blocks(blocks: RecordBlocks<'a>) -> Self {
        Self::of(Source::Blocks(Recycled::alone(vec![]), blocks))
    }

    fn of(source: Source<'a>) -> Self {
        RecordStream { source, error: None, current: [0.0; 16], field: 16, record: 0, fail: false }
    }

    #[inline]
    fn next(&mut self) -> Option<f64> {
        if self.field == 16 && !self.next_record() {
            return None;
        }
        let v = self.current[self.field];
        self.field += 1;
        Some(v)
    }

    /// Makes the next record the current one (from the next block if need be); `false`, and
    /// `fail` set, past the last.
    fn next_record(&mut self) -> bool {
        while !self.fail {
            let records = match &self.source {
                Source::Whole(records) => records,
                Source::Blocks(block, _) => &block[..],
            };
            if let Some(record) = records.get(self.record) {
                (self.current, self.field, self.record) = (record.wide, 0, self.record + 1);
                return true;
            }
            match &mut self.source {
                Source::Blocks(block, more) => match more.next() {
                    Some(Ok(next)) => (*block, self.record) = (next, 0),
                    Some(Err(error)) => (self.error, self.fail) = (Some(error), true),
                    None => self.fail = true,
                },
                Source::Whole(_) => self.fail = true,
            }
        }
        false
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
        self.id.clone()
    }

    fn gain_names(&self) -> &'static [&'static str] {
        crate::io::gains::CPP_GAINS
    }

    fn run(
        &self,
        mission: &Mission,
        gains: &GainOverrides,
        options: RunOptions,
    ) -> anyhow::Result<Run> {
        self.run_on(
            RecordStream::new(&mission.records),
            gains,
            options,
            RowStream::keeping(Precision::Double, mission.records.len() + 1),
        )
    }

    fn run_blocks(
        &self,
        blocks: RecordBlocks,
        gains: &GainOverrides,
        options: RunOptions,
        sink: RowSink,
    ) -> anyhow::Result<Run> {
        self.run_on(
            RecordStream::blocks(blocks),
            gains,
            options,
            RowStream::handing(Precision::Double, sink),
        )
    }
}

impl CppPort {
    /// `postfish`'s `main` reading `input`, its steps observed into `rows`.
    fn run_on(
        &self,
        mut input: RecordStream,
        gains: &GainOverrides,
        options: RunOptions,
        rows: RowStream,
    ) -> anyhow::Result<Run> {
        gains.check_known(&self.id(), self.gain_names())?;
        let defines = Defines::of(gains);
        let (mut script, mut console_out, mut console_err) = (vec![], vec![], vec![]);
        let mut observed =
            Observed { rows, inclination: vec![], not_a_number: None, read_past_end: false };
        {
            let script_out: Option<&mut dyn std::io::Write> =
                if options.script { Some(&mut script) } else { None };
            let variant = super::port_variant(self.variant);
            let argv = ["postfish", "traject.dat"];
            let io = postfish::Io {
                input_file: &mut input,
                position_data: script_out,
                cout: &mut console_out,
                cerr: &mut console_err,
            };
            let hooks = postfish::Hooks {
                configure: &mut |nav| defines.apply(&mut nav.ins1),
                after_nav_posit: &mut |nav| observed.after_nav_posit(nav),
            };
            postfish::main(&argv, io, variant, hooks);
        }
        if let Some(error) = input.error {
            return Err(error.into());
        }
        let events = observed.events();
        Ok(Run {
            states: StateTrajectory { precision: Precision::Double, rows: observed.rows.finish() },
            events,
            failure: None,
            artifacts: Artifacts {
                script: options.script.then_some(script),
                console_out,
                console_err,
                ..Default::default()
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run of a mission whose records 20 and 30 are tilted beyond gravity (the inclination
    /// error; the first NaN).
    fn tilted_run(options: RunOptions) -> Run {
        use crate::io::mission::{field, level_record};
        let gravity = sans_reference::filter::GRAVITY;
        let mission = Mission::from_fn(40, |k| {
            let mut record = level_record(k as f64 * 0.1, k == 0);
            if k == 20 {
                record[field::AY] = 2.0 * gravity;
            }
            if k == 30 {
                record[field::AX] = 2.0 * gravity;
            }
            record
        });
        CppPort { variant: Variant::New, id: "test".into() }
            .run(&mission, &GainOverrides::default(), options)
            .unwrap()
    }

    /// Its console and script texts are the run's artifacts (the script only when asked).
    #[test]
    fn console_and_script_are_the_runs_artifacts() {
        let run = tilted_run(RunOptions { script: true, estimate: false, gps_log: false });
        let (out, err) = (
            String::from_utf8_lossy(&run.artifacts.console_out),
            String::from_utf8_lossy(&run.artifacts.console_err),
        );
        assert!(
            out.contains("Reading data from traject.dat") && err.contains("Inclination error"),
            "{out} | {err}"
        );
        assert!(run
            .artifacts
            .script
            .as_ref()
            .is_some_and(|script| script.split(|b| *b == b'\n').count() > 30));
        let unasked = tilted_run(RunOptions::default());
        assert_eq!(unasked.artifacts.script, None);
    }

    /// The events of a run, counted by row: the inclination error's records (state left
    /// unchanged), the first NaN's row and column (C8's `xIncline`, not checked), the read
    /// past the end (C9, every run).
    #[test]
    fn events_name_their_rows() {
        let run = tilted_run(RunOptions::default());
        let nan = run
            .states
            .rows
            .iter()
            .position(|row| row.values.iter().any(|v| v.is_some_and(f64::is_nan)))
            .expect("a NaN row");
        let column =
            run.states.rows[nan].values.iter().position(|v| v.is_some_and(f64::is_nan)).unwrap();
        let skipped: Vec<usize> = run
            .states
            .rows
            .iter()
            .enumerate()
            .filter(|(_, row)| row.step == StepKind::Skipped)
            .map(|(k, _)| k)
            .collect();
        assert!(!skipped.is_empty());
        let expected = vec![
            Event::InclinationError { indices: skipped },
            Event::NotANumber {
                index: nan,
                time: run.states.rows[nan].time(),
                column: crate::io::states::COLUMNS[column],
            },
            Event::ReadPastEnd,
        ];
        assert_eq!(run.events, expected);
    }
}
