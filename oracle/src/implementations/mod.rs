//! The one `Implementation` trait and what a run returns; one adapter per kind of
//! implementation (the registry, `crate::registry`, declares which ids exist).

use std::fmt;

use crate::io::gains::GainOverrides;
use crate::io::mission::{Mission, MissionRecord, RecordBlocks};
use crate::io::recycled::{Recycled, Recycler};
use crate::io::states::{Columns, Precision, StateRow, StateTrajectory, ROWS_PER_BLOCK};

mod cpp;
mod lisp;
pub mod outside;
mod reference;

pub use cpp::{CppPort, RecordStream, NAVIGATOR_COLUMNS};
pub use lisp::{lisp_mission_data, LispPort, STATE_VECTOR_COLUMNS};
pub(crate) use reference::state_row;
pub use reference::{
    measurement, measurements, reference_base, reference_id, Branch, Perturbation, Reference,
};

/// The port crate's name for a variant (the oracle speaks `sans_reference::Variant`).
pub fn port_variant(variant: sans_reference::Variant) -> sans_port::Variant {
    match variant {
        sans_reference::Variant::New => sans_port::Variant::New,
        sans_reference::Variant::Original => sans_port::Variant::Original,
    }
}

/// The columns an implementation claiming `profile` must write: those its original keeps —
/// the LISP's `state-vector` (no depth), the C++ navigator (no rate biases), and for the clean
/// profile, which has no original, every column the reference keeps. A must-agree pair
/// compares each of them on every row (`judge::compare`).
pub fn claimed_columns(profile: sans_reference::Profile) -> Columns {
    match profile {
        sans_reference::Profile::Lisp => Columns::of(&STATE_VECTOR_COLUMNS),
        sans_reference::Profile::Cpp => Columns::of(&NAVIGATOR_COLUMNS),
        sans_reference::Profile::Clean => Columns::ALL,
    }
}

/// What a caller wants besides the state rows.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// The C++ `postScrp` script.
    pub script: bool,
    /// The LISP `estimate.dat`.
    pub estimate: bool,
    /// The LISP `gps.dat` (one line per GPS reset): kept only when asked, so that a run's
    /// memory does not grow with the mission's fixes.
    pub gps_log: bool,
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
                write!(f, "C9 the original's read loop reads once past the last line and processes the stale sample again, as the executed original did: an `Inclination error!` printed for that extra pass is not a skipped record (every record of the mission has its state row; the extra pass has none, and its postScrp line is the duplicate last line)")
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
    fn run(
        &self,
        mission: &Mission,
        gains: &GainOverrides,
        options: RunOptions,
    ) -> anyhow::Result<Run>;

    /// Runs as [`run`](Self::run) does on a mission's records as they are read (`blocks`, from
    /// [`stream_mission`](crate::io::mission::stream_mission)), handing `sink` the rows a block at
    /// a time, in order, while it runs. The run returned has no rows (`states.rows` is empty:
    /// they were the sink's); a mission error ends the run with that error. The ports hold
    /// neither the mission nor the rows (a few blocks of each, however long the mission); the
    /// default gathers the mission, runs, then hands over every row.
    fn run_blocks(
        &self,
        blocks: RecordBlocks,
        gains: &GainOverrides,
        options: RunOptions,
        sink: RowSink,
    ) -> anyhow::Result<Run> {
        let mut mission = Mission::default();
        for block in blocks {
            mission.records.extend_from_slice(&block?);
        }
        let mut run = self.run(&mission, gains, options)?;
        sink(run.states.precision, std::mem::take(&mut run.states.rows));
        Ok(run)
    }
}

/// Where [`Implementation::run_blocks`] hands its rows: a block at a time, in order; it gives
/// back an empty vector to fill next (one the writer is done with, so that a long run goes on
/// filling the same few blocks).
pub type RowSink<'a> = &'a mut dyn FnMut(Precision, Vec<StateRow>) -> Vec<StateRow>;

/// A port's rows as its steps make them: kept for the run ([`keeping`](Self::keeping)), or
/// handed to a sink every [`ROWS_PER_BLOCK`] rows and the rest at [`finish`](Self::finish)
/// ([`handing`](Self::handing)).
pub struct RowStream<'s> {
    precision: Precision,
    sink: Option<RowSink<'s>>,
    rows: Vec<StateRow>,
    handed: usize,
}

impl<'s> RowStream<'s> {
    /// Keeping every row, `expected` of them.
    pub fn keeping(precision: Precision, expected: usize) -> Self {
        RowStream { precision, sink: None, rows: Vec::with_capacity(expected), handed: 0 }
    }

    /// Handing every row to `sink`.
    pub fn handing(precision: Precision, sink: RowSink<'s>) -> Self {
        RowStream {
            precision,
            sink: Some(sink),
            rows: Vec::with_capacity(ROWS_PER_BLOCK),
            handed: 0,
        }
    }

    pub fn push(&mut self, row: StateRow) {
        self.rows.push(row);
        if self.rows.len() >= ROWS_PER_BLOCK {
            self.hand_over();
        }
    }

    /// How many rows have been pushed.
    pub fn count(&self) -> usize {
        self.handed + self.rows.len()
    }

    /// Hands over the rest; the rows kept (none when handing).
    pub fn finish(mut self) -> Vec<StateRow> {
        self.hand_over();
        self.rows
    }

    fn hand_over(&mut self) {
        if let Some(sink) = self.sink.as_mut().filter(|_| !self.rows.is_empty()) {
            self.handed += self.rows.len();
            self.rows = sink(self.precision, std::mem::take(&mut self.rows));
        }
    }
}

/// Where a streamed run's states go ([`run_writing_states`]).
pub enum StatesOut {
    /// Staged beside the output file, to be committed once the run proved usable.
    Staged(crate::io::atomic::Staged),
    /// Held for standard output (`-`).
    Text(Vec<u8>),
}

/// What [`run_writing_states`] saw of the rows as they went by.
#[derive(Debug, Clone, PartialEq)]
pub struct Seen {
    pub rows: usize,
    /// The first non-finite value: (row, column name, value).
    pub first_non_finite: Option<(usize, &'static str, f64)>,
}

impl Seen {
    fn add(&mut self, rows: &[StateRow]) {
        if self.first_non_finite.is_none() {
            self.first_non_finite = crate::io::states::first_non_finite(rows)
                .map(|(k, column, value)| (self.rows + k, column, value));
        }
        self.rows += rows.len();
    }
}

/// Who [`run_writing_states`] shows each block of records the run takes, and each block of
/// rows it gives.
pub type Observers<'a> = (&'a mut dyn FnMut(&[MissionRecord]), &'a mut dyn FnMut(&[StateRow]));

/// Runs on the mission at `mission` as it is read, writing the states on the other core as the
/// rows come — the path of `sans run`, in constant memory however long the mission: its states
/// staged for `out`, or held for standard output if `out` is `-`. Nothing is renamed here: the
/// caller commits the staged file once the run proved usable (nothing non-finite: [`Seen`]),
/// or drops it. `records` sees each block of records the run is given (`sans run`'s accuracy
/// line), `rows` each block of rows. The writer's error is returned beside the run, so that
/// what the run itself says comes first.
pub fn run_writing_states(
    implementation: &dyn Implementation,
    (mission, gains, options): (&std::path::Path, &GainOverrides, RunOptions),
    out: &std::path::Path,
    (records, rows): Observers,
) -> anyhow::Result<(Run, Seen, anyhow::Result<StatesOut>)> {
    let mut seen = Seen { rows: 0, first_non_finite: None };
    let (run, written) = crate::io::mission::stream_mission(mission, |blocks| {
        let mut blocks = blocks.inspect(|block| {
            if let Ok(block) = block {
                records(block);
            }
        });
        std::thread::scope(|scope| {
            let (send, received) =
                std::sync::mpsc::sync_channel::<(Precision, Recycled<StateRow>)>(2);
            let writer = scope.spawn(move || write_states_to(received, out));
            // The blocks in the channel, the one being formatted and the one being filled.
            let recycler = Recycler::new(ROWS_PER_BLOCK, 4);
            // A writer that failed has dropped its end: the run goes on, its error comes after.
            let run =
                implementation.run_blocks(&mut blocks, gains, options, &mut |precision, block| {
                    seen.add(&block);
                    rows(&block);
                    let _ = send.send((precision, recycler.send(block)));
                    recycler.empty()
                });
            drop(send);
            (
                run,
                writer.join().unwrap_or_else(|_| {
                    Err(anyhow::anyhow!("the writer of {} panicked", out.display()))
                }),
            )
        })
    })?;
    Ok((run?, seen, written))
}

/// The states of the blocks received, staged for `out` or held for standard output (`-`).
fn write_states_to(
    received: std::sync::mpsc::Receiver<(Precision, Recycled<StateRow>)>,
    out: &std::path::Path,
) -> anyhow::Result<StatesOut> {
    if out.as_os_str() == "-" {
        let mut text = vec![];
        crate::io::states::write_blocks(received, &mut text)?;
        return Ok(StatesOut::Text(text));
    }
    let mut staged = crate::io::atomic::Staged::new();
    staged.add(out, |file| crate::io::states::write_blocks(received, file))?;
    Ok(StatesOut::Staged(staged))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows go to the sink only as whole blocks while the run goes on, and at its end whatever
    /// is left, in order, each into the vector the sink gave back; a run keeping them has them
    /// all.
    #[test]
    fn rows_are_handed_over_a_block_at_a_time() {
        let row = |k: usize| StateRow {
            values: [Some(k as f64); 15],
            step: crate::io::states::StepKind::Integrated,
        };
        let (mut sizes, mut handed, mut given) = (vec![], vec![], vec![]);
        let mut sink = |_: Precision, rows: Vec<StateRow>| {
            sizes.push(rows.len());
            handed.extend_from_slice(&rows);
            given.push(rows.as_ptr());
            let mut back = rows;
            back.clear();
            back
        };
        let mut stream = RowStream::handing(Precision::Single, &mut sink);
        (0..2 * ROWS_PER_BLOCK + 3).for_each(|k| stream.push(row(k)));
        assert_eq!(stream.count(), 2 * ROWS_PER_BLOCK + 3);
        assert!(stream.finish().is_empty());
        assert_eq!(sizes, [ROWS_PER_BLOCK, ROWS_PER_BLOCK, 3]);
        assert_eq!(handed, (0..2 * ROWS_PER_BLOCK + 3).map(row).collect::<Vec<_>>());
        assert!(
            given.iter().all(|p| *p == given[0]),
            "the vector given back is the one filled next"
        );
        let mut kept = RowStream::keeping(Precision::Single, 3);
        (0..ROWS_PER_BLOCK + 3).for_each(|k| kept.push(row(k)));
        assert_eq!(kept.finish(), (0..ROWS_PER_BLOCK + 3).map(row).collect::<Vec<_>>());
    }

    /// The first non-finite value is named by its row in the whole run, not in its block, and
    /// a later one does not replace it.
    #[test]
    fn the_first_non_finite_value_is_counted_across_blocks() {
        let row = |value: f64| {
            let mut values = [Some(1.0); 15];
            values[crate::io::states::column::EAST] = Some(value);
            StateRow { values, step: crate::io::states::StepKind::Integrated }
        };
        let mut seen = Seen { rows: 0, first_non_finite: None };
        seen.add(&[row(1.0); 5]);
        assert_eq!(seen.first_non_finite, None);
        seen.add(&[row(1.0), row(1.0), row(f64::INFINITY), row(f64::NAN)]);
        seen.add(&[row(f64::NEG_INFINITY)]);
        assert_eq!(seen.rows, 10);
        assert_eq!(seen.first_non_finite, Some((7, "east", f64::INFINITY)));
    }

    /// A mission longer than a block of records and of rows, written to `m.dat`, and the same
    /// with a bad line late in it, `bad.dat`.
    fn long_mission(dir: &std::path::Path) -> (Mission, std::path::PathBuf, std::path::PathBuf) {
        use crate::io::mission::{level_record, write_records, Format};
        let mission = Mission::from_fn(2 * ROWS_PER_BLOCK + 5, |k| {
            level_record(k as f64 * 0.1, k % 600 == 0)
        });
        let path = dir.join("m.dat");
        let mut text = vec![];
        write_records(Format::Dat, &mission.records, &mut text).unwrap();
        std::fs::write(&path, &text).unwrap();
        let bad = dir.join("bad.dat");
        let lines: Vec<&str> = std::str::from_utf8(&text).unwrap().lines().collect();
        let late = [&lines[..lines.len() - 3], &["0 x"], &lines[lines.len() - 2..]].concat();
        std::fs::write(&bad, late.join("\n") + "\n").unwrap();
        (mission, path, bad)
    }

    const OPTIONS: RunOptions = RunOptions { script: true, estimate: true, gps_log: true };

    /// Every registered implementation, streamed as `sans run` streams it, writes what its
    /// whole run gives — the states `write_states` writes, its events, failure and artifacts,
    /// the first non-finite value — staged for a file or held for `-`, on a mission longer than
    /// a block of records and of rows.
    #[test]
    fn a_streamed_run_is_the_whole_run() {
        let dir = tempfile::tempdir().unwrap();
        let (mission, path, _) = long_mission(dir.path());
        let out = dir.path().join("states.csv");
        let options = OPTIONS;
        for entry in crate::registry::built_in() {
            let implementation = entry.construct();
            let id = implementation.id();
            let gains = GainOverrides::default();
            let whole = implementation.run(&mission, &gains, options).unwrap();
            let mut expected = vec![];
            crate::io::states::write_states(&whole.states, &mut expected).unwrap();
            for to in [out.as_path(), std::path::Path::new("-")] {
                let (mut records, mut rows) = (0, 0);
                let observers: Observers = (&mut |r| records += r.len(), &mut |r| rows += r.len());
                let (run, seen, states) = run_writing_states(
                    implementation.as_ref(),
                    (&path, &gains, options),
                    to,
                    observers,
                )
                .unwrap();
                assert_eq!(
                    (run.events, run.failure, run.artifacts, run.states.rows.len()),
                    (whole.events.clone(), whole.failure.clone(), whole.artifacts.clone(), 0),
                    "{id}"
                );
                assert_eq!(
                    (records, rows, seen.rows),
                    (mission.records.len(), whole.states.rows.len(), whole.states.rows.len()),
                    "{id}"
                );
                assert_eq!(
                    seen.first_non_finite,
                    crate::io::states::first_non_finite(&whole.states.rows),
                    "{id}"
                );
                match states.unwrap() {
                    StatesOut::Staged(staged) => staged.commit().unwrap(),
                    StatesOut::Text(text) => assert_eq!(text, expected, "{id}: -"),
                }
                assert_eq!(std::fs::read(&out).unwrap(), expected, "{id}");
            }
        }
    }

    /// A bad line late in a streamed mission ends the run with `read_mission`'s error and
    /// stages nothing, for every registered implementation.
    #[test]
    fn a_bad_line_late_in_a_streamed_run_ends_it_and_stages_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let (_, _, bad) = long_mission(dir.path());
        let out = dir.path().join("states.csv");
        let (gains, options) = (GainOverrides::default(), OPTIONS);
        for entry in crate::registry::built_in() {
            let implementation = entry.construct();
            let id = implementation.id();
            let Err(error) = run_writing_states(
                implementation.as_ref(),
                (&bad, &gains, options),
                &out,
                (&mut |_| {}, &mut |_| {}),
            ) else {
                panic!("{id}: a bad line ran")
            };
            assert_eq!(
                error.to_string(),
                crate::io::mission::read_mission(&bad).unwrap_err().to_string(),
                "{id}"
            );
            assert_eq!(
                std::fs::read_dir(dir.path()).unwrap().count(),
                2,
                "{id}: nothing staged is left"
            );
        }
    }
}
