//! The one `Implementation` trait and what a run returns; one adapter per kind of
//! implementation (the registry, `crate::registry`, declares which ids exist).

use std::fmt;

use crate::gains::GainOverrides;
use crate::mission::Mission;
use crate::states::{Precision, StateRow, StateTrajectory, ROWS_PER_BLOCK};

mod cpp;
mod lisp;
pub mod outside;
mod reference;

pub use cpp::{CppPort, RecordStream};
pub use lisp::{lisp_mission_data, LispPort};
pub use reference::{measurement, measurements, Perturbation, Reference};

/// The port crate's name for a variant (the oracle speaks `sans_reference::Variant`).
pub fn port_variant(variant: sans_reference::Variant) -> sans_port::Variant {
    match variant {
        sans_reference::Variant::New => sans_port::Variant::New,
        sans_reference::Variant::Original => sans_port::Variant::Original,
    }
}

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
    fn run(&self, mission: &Mission, gains: &GainOverrides, options: RunOptions) -> anyhow::Result<Run>;

    /// Runs as [`run`](Self::run) does, handing `sink` the rows a block at a time, in order,
    /// while it runs, so that a caller can format and write them meanwhile. The ports hand
    /// over every [`ROWS_PER_BLOCK`] rows; the default runs, then hands over all of them.
    fn run_streaming(&self, mission: &Mission, gains: &GainOverrides, options: RunOptions, sink: RowSink) -> anyhow::Result<Run> {
        let run = self.run(mission, gains, options)?;
        sink(run.states.precision, &run.states.rows);
        Ok(run)
    }
}

/// Runs, writing the states into a staged `out` on the other core as the rows come — the path
/// of `sans run`. Nothing is renamed here: the caller commits the staged file once the run
/// proved usable, or drops it; `-` stages nothing. The writer's error is returned beside the
/// run, so that what the run itself says comes first.
pub fn run_writing_states(
    implementation: &dyn Implementation,
    (mission, gains, options): (&Mission, &GainOverrides, RunOptions),
    out: &std::path::Path,
) -> anyhow::Result<(Run, anyhow::Result<crate::atomic::Staged>)> {
    if out.as_os_str() == "-" {
        return Ok((implementation.run(mission, gains, options)?, Ok(crate::atomic::Staged::new())));
    }
    std::thread::scope(|scope| {
        let (blocks, received) = std::sync::mpsc::sync_channel::<(Precision, Vec<StateRow>)>(2);
        let writer = scope.spawn(move || {
            let mut staged = crate::atomic::Staged::new();
            staged.add(out, |file| crate::states::write_blocks(received, file))?;
            Ok(staged)
        });
        // A writer that failed has dropped its end: the run goes on, its error comes after.
        let run = implementation.run_streaming(mission, gains, options, &mut |precision, rows| {
            let _ = blocks.send((precision, rows.to_vec()));
        });
        drop(blocks);
        let staged = writer.join().unwrap_or_else(|_| Err(anyhow::anyhow!("the writer of {} panicked", out.display())));
        Ok((run?, staged))
    })
}

/// Where [`Implementation::run_streaming`] hands its rows.
pub type RowSink<'a> = &'a mut dyn FnMut(Precision, &[StateRow]);

/// Hands `sink` the rows of `rows` past `handed` when a whole block has gathered (or, `at_end`,
/// whatever is left); returns how many have been handed over.
pub fn hand_over(sink: &mut RowSink, precision: Precision, rows: &[StateRow], handed: usize, at_end: bool) -> usize {
    if rows.len() - handed >= ROWS_PER_BLOCK || (at_end && rows.len() > handed) {
        sink(precision, &rows[handed..]);
        return rows.len();
    }
    handed
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows go to the sink only as whole blocks while the run goes on, and at its end whatever
    /// is left; the count handed over is what the caller keeps.
    #[test]
    fn rows_are_handed_over_a_block_at_a_time() {
        let row = StateRow { values: [Some(0.0); 15], step: crate::states::StepKind::Integrated };
        let rows = vec![row; ROWS_PER_BLOCK + 3];
        let mut seen = vec![];
        let mut sink = |_: Precision, rows: &[StateRow]| seen.push(rows.len());
        let mut sink: RowSink = &mut sink;
        assert_eq!(hand_over(&mut sink, Precision::Single, &rows[..ROWS_PER_BLOCK - 1], 0, false), 0);
        assert_eq!(hand_over(&mut sink, Precision::Single, &rows[..ROWS_PER_BLOCK], 0, false), ROWS_PER_BLOCK);
        assert_eq!(hand_over(&mut sink, Precision::Single, &rows, ROWS_PER_BLOCK, false), ROWS_PER_BLOCK);
        assert_eq!(hand_over(&mut sink, Precision::Single, &rows, ROWS_PER_BLOCK, true), ROWS_PER_BLOCK + 3);
        assert_eq!(hand_over(&mut sink, Precision::Single, &rows, ROWS_PER_BLOCK + 3, true), ROWS_PER_BLOCK + 3);
        assert_eq!(seen, [ROWS_PER_BLOCK, 3]);
    }

    /// `run_writing_states` stages exactly what `write_states` writes of the run's states;
    /// `-` stages nothing.
    #[test]
    fn a_streamed_run_stages_its_states() {
        let mission = Mission::from_fn(5, |k| crate::mission::level_record(k as f64 * 0.1, k == 0));
        let lisp = LispPort(sans_reference::Variant::New);
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("states.csv");
        let (run, staged) = run_writing_states(&lisp, (&mission, &GainOverrides::default(), RunOptions::default()), &out).unwrap();
        staged.unwrap().commit().unwrap();
        let mut expected = vec![];
        crate::states::write_states(&run.states, &mut expected).unwrap();
        assert_eq!(run.states.rows.len(), 5);
        assert_eq!(std::fs::read(&out).unwrap(), expected);
        let (_, staged) = run_writing_states(&lisp, (&mission, &GainOverrides::default(), RunOptions::default()), std::path::Path::new("-")).unwrap();
        staged.unwrap().commit().unwrap();
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
