//! Missions and gains the fixtures do not hold (`sans_oracle::studies::unseen`): a fixed-seed
//! subset of the long run in TOLERANCES.md ("Unseen missions"), every corner of the gain range
//! without attitude feedback among them. No must-agree pair may disagree on any case, and a
//! 0.1-ft north error on the last submerged record of the last dive, and a 0.01-ft one 75 %
//! into it, are rejected by each (the second by the step check where the trajectory's
//! tolerance is wider).

use sans_oracle::judge::compare::Check;
use sans_oracle::studies::unseen::{judge, Case, CORNERS, CORNER_EVERY};

/// The subset: enough seeds that each corner is drawn once.
fn subset() -> Vec<Case> {
    (0..CORNER_EVERY * CORNERS.len() as u64)
        .map(Case::draw)
        .collect()
}

#[test]
fn no_must_agree_pair_disagrees_on_unseen_missions_and_gains() {
    let cases = subset();
    for corner in CORNERS {
        assert!(
            cases.iter().any(|c| c.gains == corner),
            "the subset draws {corner:?}"
        );
    }
    let (mut compared, mut late) = (0, 0);
    for case in &cases {
        for j in judge(case).unwrap() {
            let r = &j.result;
            let what = format!(
                "{} vs {} on seed {} (gains {:?})",
                j.port, j.reference, case.seed, case.gains
            );
            assert!(!r.disagrees(), "{what}: {:?}", r.outcome);
            assert!(r.agrees() || r.rows > 0, "{what}: {}", r.coverage());
            assert_eq!(
                j.last_deep_rejected,
                Some(true),
                "{what}: +0.1 ft on the last deep record"
            );
            assert_eq!(
                j.late_dive_rejected,
                Some(true),
                "{what}: +0.01 ft 75 % into the last dive"
            );
            let steps = r.steps.as_ref().expect("a port is step-checked");
            assert_eq!(steps.rows, r.records, "{what}: every record stepped");
            assert!(
                steps.largest.position <= 0.05 && steps.largest.attitude <= 5e-5,
                "{what}: {:?}",
                steps.largest
            );
            compared += 1;
            late += (j.late_dive_by == Some(Check::Trajectory)) as usize;
        }
    }
    eprintln!(
        "+0.01 ft north 75 % into the last dive: rejected on all {} comparisons, {late} of them by the trajectory alone",
        compared
    );
}

/// The two cases of the long run on which `lisp-old` disagreed with its reference before the
/// current's envelope was carried from each fix through the next dive (TOLERANCES.md, "The
/// current carried from a fix"): a correct pair, now agreeing.
#[test]
fn the_long_runs_former_false_alarms_agree() {
    for seed in [2117, 2156] {
        for j in judge(&Case::draw(seed)).unwrap() {
            assert!(
                !j.result.disagrees(),
                "{} vs {} on seed {seed}: {:?}",
                j.port,
                j.reference,
                j.result.outcome
            );
        }
    }
}
