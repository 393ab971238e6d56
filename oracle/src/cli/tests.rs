use super::*;
use crate::implementations;
use crate::io::mission::{field, Format, Mission};
use crate::io::truth::Truth;
use crate::io::{mission, states};
use crate::judge::compare;

/// What `run` gathers as the blocks go by measures the run as `compare::metrics` measures
/// the whole run on the whole mission, for a port of each language (several blocks of
/// records and rows, three surfacings).
#[test]
fn the_accuracy_of_a_streamed_run_is_the_whole_runs() {
    let dir = tempfile::tempdir().unwrap();
    // Three surfacings, several blocks of records and rows.
    let n = 12_100;
    assert!(n > 2 * states::ROWS_PER_BLOCK);
    let mission = Mission::from_fn(n, |k| {
        let mut record = mission::level_record(k as f64 * 0.1, k % 4000 < 20);
        record[field::NORTH] = k as f64 * 0.05;
        record
    });
    let path = dir.path().join("m.dat");
    let mut text = vec![];
    mission::write_records(Format::Dat, &mission.records, &mut text).unwrap();
    std::fs::write(&path, text).unwrap();
    for id in ["lisp-new", "cpp-new"] {
        let implementation = lookup(id).unwrap();
        let whole =
            implementation.run(&mission, &GainOverrides::default(), RunOptions::default()).unwrap();
        let expected = compare::metrics(&whole, &mission, &Truth::mission_fields(&mission));
        let accuracy = std::cell::RefCell::new(Accuracy::default());
        let (mut records, mut rows) = (
            |r: &[mission::MissionRecord]| accuracy.borrow_mut().records(r),
            |r: &[states::StateRow]| accuracy.borrow_mut().rows(r),
        );
        let out = dir.path().join("s.csv");
        let (_, _, states) = implementations::run_writing_states(
            implementation.as_ref(),
            (&path, &GainOverrides::default(), RunOptions::default()),
            &out,
            (&mut records, &mut rows),
        )
        .unwrap();
        assert!(states.is_ok(), "{id}");
        let streamed = accuracy.into_inner().metrics();
        assert_eq!(streamed.before_fix_periods.len(), 3, "{id}");
        assert_eq!(streamed, expected, "{id}");
    }
}
