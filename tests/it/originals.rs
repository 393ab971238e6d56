//! The literal ports *are* the originals: bit-for-bit agreement with what the thesis's own
//! programs produced (fixtures/originals, copied from the executed originals).

use crate::common;

use common::{originals, run, table};
use sans_oracle::io::mission::read_mission;
use sans_oracle::io::segments::thesis_trajectory;
use sans_oracle::io::simulate::{sim_lisp, Current, ThesisNoise};
use sans_oracle::io::states::{column, StepKind};

fn f32_of(text: &str) -> f32 {
    text.parse().unwrap()
}

#[test]
fn sim_lisp_reproduces_traject_dat_in_every_field() {
    let original = read_mission(&originals().join("traject.dat")).unwrap();
    let ours = sim_lisp(
        &thesis_trajectory(),
        &Current::thesis_calm(),
        ThesisNoise::None,
        0,
    )
    .unwrap();
    assert_eq!(ours.records.len(), 3000);
    for (k, (a, b)) in ours.records.iter().zip(&original.records).enumerate() {
        // As single-floats, ±0 equal (the LISP writes integer zeros as `0`).
        for f in 0..16 {
            assert!(
                a.single[f] == b.single[f],
                "record {k} field {f}: {} vs {}",
                a.single[f],
                b.single[f]
            );
        }
        // And the doubles the C++ reads are the same too.
        assert_eq!(a.wide, b.wide, "record {k}");
    }
    assert_eq!(ours.records.iter().filter(|r| r.gps_fix()).count(), 91);
    assert!(ours
        .records
        .iter()
        .any(|r| r.single[0] == 3.0999992 && r.gps_fix()));
}

const LISP_STATE_COLUMNS: [usize; 13] = [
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

#[test]
fn lisp_ports_reproduce_states_gps_and_estimate_bit_for_bit() {
    let mission = read_mission(&originals().join("traject.dat")).unwrap();
    for variant in ["lisp-new", "lisp-old"] {
        let run = run(variant, &mission, "");
        assert!(run.failure.is_none());
        let expected = table(&originals().join(variant).join("states.dat"));
        assert_eq!(run.states.rows.len(), expected.len());
        for (k, (row, exp)) in run.states.rows.iter().zip(&expected).enumerate() {
            for (i, &c) in LISP_STATE_COLUMNS.iter().enumerate() {
                let ours = row.values[c].unwrap() as f32;
                assert!(
                    ours == f32_of(&exp[i]),
                    "{variant} record {k} column {c}: {ours} vs {}",
                    exp[i]
                );
            }
            let fix = exp[13] == "1" && k > 0;
            assert_eq!(
                row.step == StepKind::IntegratedAndReset,
                fix,
                "{variant} record {k}"
            );
        }
        // gps.dat: the estimate just before each reset.
        let gps = String::from_utf8(run.artifacts.gps_log.clone().unwrap()).unwrap();
        let ours: Vec<Vec<f32>> = gps
            .lines()
            .map(|l| l.split_whitespace().map(f32_of).collect())
            .collect();
        let expected: Vec<Vec<f32>> = table(&originals().join(variant).join("gps.dat"))
            .iter()
            .map(|r| r.iter().map(|x| f32_of(x)).collect())
            .collect();
        assert_eq!(ours, expected, "{variant} gps.dat");
        // estimate.dat, by value (the LISP prints integer zeros as 0.0 with ~F too).
        let ours = run.artifacts.estimate.clone().unwrap();
        let expected = std::fs::read(originals().join(variant).join("estimate.dat")).unwrap();
        assert_eq!(
            String::from_utf8(ours).unwrap(),
            String::from_utf8(expected).unwrap(),
            "{variant} estimate.dat"
        );
    }
}

#[test]
fn lisp_variants_differ_only_in_the_current_handling() {
    let mission = read_mission(&originals().join("traject.dat")).unwrap();
    let new = run("lisp-new", &mission, "");
    let old = run("lisp-old", &mission, "");
    // Before the first fix both estimate zero current, and the variants are the same filter.
    let first_fix = new
        .states
        .rows
        .iter()
        .position(|r| r.step == StepKind::IntegratedAndReset)
        .unwrap();
    for k in 0..first_fix {
        assert_eq!(new.states.rows[k], old.states.rows[k], "record {k}");
    }
    // With the current estimates forced to stay 0 (k4 = 0) the variants agree everywhere.
    let new0 = run("lisp-new", &mission, "k4=0");
    let old0 = run("lisp-old", &mission, "k4=0");
    assert_eq!(new0.states, old0.states);
    assert_ne!(new.states, old.states);
}

#[test]
fn cpp_ports_reproduce_dump_script_and_console_bit_for_bit() {
    let mission = read_mission(&originals().join("traject.dat")).unwrap();
    for variant in ["cpp-new", "cpp-old"] {
        let run = run(variant, &mission, "");
        let dir = originals().join(variant);
        let setup = &table(&dir.join("dump_setup.txt"))[0];
        let dump = table(&dir.join("dump.txt"));
        let (real, reread): (Vec<_>, Vec<_>) = dump.iter().partition(|r| r[18] == "0");
        assert_eq!(reread.len(), 1, "the originals read once past the end");
        assert_eq!(run.states.rows.len(), 1 + real.len());
        assert_eq!(run.states.rows[0].step, StepKind::SetUp);
        for (k, (row, exp)) in run
            .states
            .rows
            .iter()
            .zip(std::iter::once(setup).chain(real))
            .enumerate()
        {
            let columns = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9];
            for (i, &c) in columns.iter().enumerate() {
                let ours = row.values[c].unwrap();
                let theirs: f64 = exp[i].parse().unwrap();
                assert!(
                    ours.to_bits() == theirs.to_bits() || ours == theirs,
                    "{variant} row {k} col {c}: {ours:?} vs {theirs:?}"
                );
            }
            assert_eq!(
                row.values[column::CURRENT_NORTH].unwrap(),
                exp[13].parse::<f64>().unwrap()
            );
            assert_eq!(
                row.values[column::CURRENT_EAST].unwrap(),
                exp[14].parse::<f64>().unwrap()
            );
            let kind = match (exp[16].as_str(), exp[17].as_str()) {
                ("S", _) => StepKind::SetUp,
                ("G", _) => StepKind::Reset,
                (_, "0") => StepKind::Skipped,
                _ => StepKind::Integrated,
            };
            assert_eq!(row.step, kind, "{variant} row {k}");
        }
        assert!(run
            .events
            .contains(&sans_oracle::implementations::Event::ReadPastEnd));
        // postScrp: byte-identical, including the duplicate last line the read past the end of
        // file wrote (the port reproduces the observed stale-sample pass, QUIRK C9).
        let script = run.artifacts.script.clone().unwrap();
        let expected = std::fs::read(dir.join("postScrp")).unwrap();
        assert_eq!(
            String::from_utf8(script.clone()).unwrap(),
            String::from_utf8(expected).unwrap()
        );
        let lines: Vec<&str> = std::str::from_utf8(&script).unwrap().lines().collect();
        let n = lines.len();
        assert_eq!(
            lines[n - 1].split_once(' ').unwrap().1,
            lines[n - 2].split_once(' ').unwrap().1,
            "duplicate last line"
        );
        assert_eq!(
            run.artifacts.console_out,
            std::fs::read(dir.join("stdout.txt")).unwrap()
        );
        assert_eq!(
            run.artifacts.console_err,
            std::fs::read(dir.join("stderr.txt")).unwrap()
        );
    }
}
