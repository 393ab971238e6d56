//! `lisp-new`, `lisp-old`: the adapter of the literal port of navigation-filter.cl.

use sans_port::navigation_filter::{self as lisp, FilterError};
use sans_port::perfect_autopilot::MissionElement;
use sans_reference::Variant;

use super::{Artifacts, Failure, Implementation, RowSink, RowStream, Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::mission::{field, Mission, RecordBlocks};
use crate::io::states::{column, Precision, StateRow, StateTrajectory, StepKind};

/// The LISP's `state-vector`, element by element, and the schema column each one fills:
/// time, the three rate biases, roll, pitch, heading, the water-relative velocity north and
/// east, the position north and east, the current north and east.
pub const STATE_VECTOR_COLUMNS: [usize; 13] = [
    column::TIME,
    column::BIAS_P,
    column::BIAS_Q,
    column::BIAS_R,
    column::ROLL,
    column::PITCH,
    column::HEADING,
    column::V_NORTH,
    column::V_EAST,
    column::NORTH,
    column::EAST,
    column::CURRENT_NORTH,
    column::CURRENT_EAST,
];

/// `state-vector`'s position north and east (for the `gps.dat` log).
const STATE_NORTH: usize = 9;
const STATE_EAST: usize = 10;

/// `*filter-parameter-list*`'s elements, by the name the gains give them.
mod parameter {
    pub const ANGLE_ERROR_GAIN: usize = 0;
    pub const RATE_BIAS_GAIN: usize = 1;
    pub const CURRENT_ERROR_GAIN: usize = 4;
    pub const ESTIMATED_NORTH_CURRENT: usize = 5;
    pub const ESTIMATED_EAST_CURRENT: usize = 6;
}

/// The literal port of navigation-filter.cl in one of its variants.
pub struct LispPort {
    pub variant: Variant,
    /// Its id, given by the registry entry that constructs it.
    pub id: String,
}

impl LispPort {
    /// `initialize-filter` with the printed defaults of `*filter-parameter-list*`, then the
    /// named overrides (the thesis's own edits, as `run_filter.lisp` applied them).
    pub fn filter(&self, gains: &GainOverrides) -> lisp::NavigationFilter {
        let gains = &gains.as_read_by(sans_reference::Profile::Lisp);
        let p = lisp::FILTER_PARAMETER_LIST;
        let or_default = |name: &str, index: usize| gains.single(name).unwrap_or(p[index]);
        let mut filter = lisp::initialize_filter(
            or_default("k1", parameter::ANGLE_ERROR_GAIN),
            or_default("kb", parameter::RATE_BIAS_GAIN),
            or_default("k4", parameter::CURRENT_ERROR_GAIN),
            or_default("current_north", parameter::ESTIMATED_NORTH_CURRENT),
            or_default("current_east", parameter::ESTIMATED_EAST_CURRENT),
            super::port_variant(self.variant),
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
pub fn lisp_mission_data(mission: &Mission) -> Vec<MissionElement> {
    mission.records.iter().map(|r| r.single).collect()
}

/// The schema row of one `state-vector`.
fn state_row(state: &[f32; 13], step: StepKind) -> StateRow {
    let mut values = [None; 15];
    for (value, column) in state.iter().zip(STATE_VECTOR_COLUMNS) {
        values[column] = Some(*value as f64);
    }
    StateRow { values, step }
}

/// What stopped the port, with the quirk that makes it stop where the LISP would not.
fn failure_message(error: FilterError) -> String {
    match error {
        FilterError::ComplexPitch(_) | FilterError::ComplexRoll(_) => {
            format!("{error} (QUIRK L8: Lisp would continue in complex arithmetic; the port stops)")
        }
        FilterError::GpsIntervalZero(_) => {
            format!("{error} (QUIRK L14: Common Lisp signals division-by-zero; the port stops)")
        }
    }
}

/// A run of the port under way: the filter, and what its steps have made so far.
struct Running<'s> {
    filter: lisp::NavigationFilter,
    options: RunOptions,
    rows: RowStream<'s>,
    /// Records run before the block being run.
    offset: usize,
    /// `estimate.dat` as the states come (only when asked for): its text, not the states
    /// kept for it, so that it takes no more memory than the file will.
    estimate: Vec<u8>,
    /// `gps.dat` as the resets come (only when asked for).
    gps_log: String,
    /// The last reset's time, for the log's time since it.
    last_fix: f32,
    /// The block's single-float readings, as `estimated-trajectory` takes them: one vector
    /// filled again for every block.
    singles: Vec<MissionElement>,
}

impl Running<'_> {
    /// `estimated-trajectory` over the next records (the filter goes on from the last block's
    /// state: its loop keeps nothing else from one record to the next).
    fn run(&mut self, records: &[crate::io::mission::MissionRecord]) -> Result<(), Failure> {
        let Running { filter, options, rows, estimate, gps_log, last_fix, singles, .. } = self;
        singles.clear();
        singles.extend(records.iter().map(|r| r.single));
        let data = &singles[..];
        let result = lisp::estimated_trajectory(filter, data, &mut |step| {
            let step_kind = if let Some(b) = step.before_reset {
                if options.gps_log {
                    use std::fmt::Write as _;
                    let m = &data[step.index];
                    let (time, north, east) = (m[field::TIME], m[field::NORTH], m[field::EAST]);
                    writeln!(
                        gps_log,
                        "{time:?} {:?} {:?} {north:?} {east:?} {:?}",
                        b[STATE_NORTH],
                        b[STATE_EAST],
                        time - *last_fix
                    )
                    .expect("writing to memory");
                    *last_fix = time;
                }
                StepKind::IntegratedAndReset
            } else {
                StepKind::Integrated
            };
            rows.push(state_row(&step.state, step_kind));
            if options.estimate {
                sans_port::perfect_autopilot::write_filtered_data_to_file(
                    std::slice::from_ref(&step.state),
                    estimate,
                )
                .expect("writing to memory");
            }
        });
        let failure = |(index, error): (usize, FilterError)| Failure {
            index: self.offset + index,
            time: records[index].time(),
            message: failure_message(error),
        };
        result.map_err(failure)?;
        self.offset += records.len();
        Ok(())
    }

    fn finish(self, failure: Option<Failure>) -> anyhow::Result<Run> {
        let mut artifacts = Artifacts {
            gps_log: self.options.gps_log.then(|| self.gps_log.into_bytes()),
            ..Default::default()
        };
        if self.options.estimate && failure.is_none() {
            artifacts.estimate = Some(self.estimate);
        }
        Ok(Run {
            states: StateTrajectory { precision: Precision::Single, rows: self.rows.finish() },
            events: vec![],
            failure,
            artifacts,
        })
    }
}

impl LispPort {
    fn start<'s>(
        &self,
        gains: &GainOverrides,
        options: RunOptions,
        rows: RowStream<'s>,
        expected: usize,
    ) -> anyhow::Result<Running<'s>> {
        gains.check_known(&self.id(), self.gain_names())?;
        // About 35 bytes a line.
        let estimate = Vec::with_capacity(if options.estimate { 36 * expected } else { 0 });
        Ok(Running {
            filter: self.filter(gains),
            options,
            rows,
            offset: 0,
            estimate,
            gps_log: String::new(),
            last_fix: 0.0,
            singles: vec![],
        })
    }
}

impl Implementation for LispPort {
    fn id(&self) -> String {
        self.id.clone()
    }

    fn gain_names(&self) -> &'static [&'static str] {
        crate::io::gains::LISP_GAINS
    }

    fn run(
        &self,
        mission: &Mission,
        gains: &GainOverrides,
        options: RunOptions,
    ) -> anyhow::Result<Run> {
        let n = mission.records.len();
        let mut running =
            self.start(gains, options, RowStream::keeping(Precision::Single, n), n)?;
        let failure = running.run(&mission.records).err();
        running.finish(failure)
    }

    fn run_blocks(
        &self,
        blocks: RecordBlocks,
        gains: &GainOverrides,
        options: RunOptions,
        sink: RowSink,
    ) -> anyhow::Result<Run> {
        let mut running =
            self.start(gains, options, RowStream::handing(Precision::Single, sink), 0)?;
        for block in blocks {
            if let Err(failure) = running.run(&block?) {
                return running.finish(Some(failure));
            }
        }
        running.finish(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::recycled::Recycled;

    /// A streamed run that stops in a later block names the record by its place in the whole
    /// mission, as the whole run does; `gps.dat` is kept when asked, stopped or not,
    /// `estimate.dat` only when asked and the run did not stop.
    #[test]
    fn a_stop_in_a_later_block_names_its_record_and_keeps_no_estimate() {
        let gravity = sans_reference::filter::GRAVITY;
        let mission = Mission::from_fn(40, |k| {
            let mut record = crate::io::mission::level_record(k as f64 * 0.1, k % 10 == 0);
            if k == 30 {
                record[field::AX] = 2.0 * gravity;
            }
            record
        });
        let (port, gains, estimate) = (
            LispPort { variant: Variant::New, id: "test".into() },
            GainOverrides::default(),
            RunOptions { script: false, estimate: true, gps_log: true },
        );
        let whole = port.run(&mission, &gains, estimate).unwrap();
        let failure = whole.failure.clone().expect("the port stops where the pitch is complex");
        assert_eq!((failure.index, failure.time), (30, mission.records[30].time()));
        assert_eq!(whole.artifacts.estimate, None);
        assert!(whole
            .artifacts
            .gps_log
            .as_ref()
            .is_some_and(|log| log.split(|b| *b == b'\n').count() > 2));
        let mut blocks =
            mission.records.chunks(12).map(|block| Ok(Recycled::alone(block.to_vec())));
        let mut rows = 0;
        let streamed = port.run_blocks(&mut blocks, &gains, estimate, &mut |_, block| {
            rows += block.len();
            vec![]
        });
        let streamed = streamed.unwrap();
        assert_eq!(
            (streamed.failure, streamed.artifacts),
            (Some(failure), whole.artifacts.clone())
        );
        assert_eq!(rows, 30);
        let before = Mission { records: mission.records[..30].to_vec() };
        assert!(port.run(&before, &gains, estimate).unwrap().artifacts.estimate.is_some());
        let unasked = port.run(&before, &gains, RunOptions::default()).unwrap().artifacts;
        assert_eq!((unasked.estimate, unasked.gps_log), (None, None));
    }
}
