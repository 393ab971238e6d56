use super::*;
use crate::implementations::{Branch, Reference, RunOptions};
use crate::io::mission::field;
use crate::io::states::StepKind;
use crate::registry::lookup;
use approx::assert_relative_eq;

fn mission() -> Mission {
    Mission::from_fn(50, |k| {
        let mut v = crate::io::mission::level_record(k as f64 * 0.1, k % 10 == 0);
        v[crate::io::mission::field::NORTH] = k as f64 * 0.1;
        v
    })
}

#[test]
fn the_largest_position_difference_its_row_and_the_rms_by_hand() {
    let m = mission();
    let g = GainOverrides::default();
    let run = lookup("cpp-new").unwrap().run(&m, &g, RunOptions::default()).unwrap();
    // 3 ft north and 4 ft east on rows 10 and 30 (5 ft each, a tie), nowhere else.
    let mut moved = run.clone();
    for k in [10, 30] {
        let r = &mut moved.states.rows[k];
        r.values[column::NORTH] = Some(r.values[column::NORTH].unwrap() + 3.0);
        r.values[column::EAST] = Some(r.values[column::EAST].unwrap() + 4.0);
    }
    let r = compare_runs(("cpp-new", &run), ("x", &moved), ToleranceClass::Double, &g, &m);
    assert_relative_eq!(r.max_position, 5.0, max_relative = 1e-12);
    assert_eq!(r.max_position_row, 10, "the first of equal maxima");
    assert_relative_eq!(r.rms_position, (2.0 * 25.0 / 50.0f64).sqrt(), max_relative = 1e-12);
}

#[test]
fn one_label_per_outcome() {
    let failure = Failure { index: 2, time: 0.2, message: "x".into() };
    assert_eq!(Outcome::Agree.label(true), "agree");
    assert_eq!(
        Outcome::BothStopped { a: failure.clone(), b: failure.clone(), records: 3 }.label(false),
        "stopped"
    );
    let undecidable = Outcome::Undecidable { row: 1, time: 0.1, reason: "r".into() };
    assert_eq!(
        (undecidable.label(true), undecidable.label(false)),
        ("undecidable".into(), "undecidable".into())
    );
    let failed = Outcome::Failed { side: "b".into(), failure };
    assert_eq!(failed.label(true), "FAILED");
    assert_eq!(failed.label(false), "differ");
}

#[test]
fn the_feedback_of_a_pair_is_its_first_sides_defaults_under_the_gains_given() {
    let none = GainOverrides::default();
    let cpp = feedback(&none, "cpp-new", "ref-new:cpp");
    assert_eq!((cpp.k1, cpp.k2, cpp.k3, cpp.k4, cpp.kb), (1.0, 1.0, 0.5, 0.7, 0.0), "toetypes.h");
    assert_eq!(cpp.variant, Some(sans_reference::Variant::New));
    let lisp = feedback(&none, "lisp-old", "ref-old:lisp");
    assert_eq!(
        (lisp.k1 as f32, lisp.k2 as f32, lisp.k3, lisp.k4 as f32, lisp.kb),
        (0.6, 0.6, 0.5, 0.7, 0.0),
        "*filter-parameter-list*"
    );
    assert_eq!(lisp.variant, Some(sans_reference::Variant::Original));
    let rung = feedback(
        &GainOverrides::parse("k2=0.3,kb=0.1").unwrap(),
        "previous",
        "+ start = ZeroState",
    );
    assert_eq!(
        (rung.k1 as f32, rung.k2, rung.kb, rung.variant),
        (0.6, 0.3, 0.1, None),
        "an unknown id: the LISP's defaults, the gains given win"
    );
    assert_eq!(feedback(&none, "cpp-new", "lisp-old").variant, None, "no shared variant");
}

#[test]
fn identical_runs_agree_and_a_shift_diverges() {
    let m = mission();
    let g = GainOverrides::default();
    let run = lookup("cpp-new").unwrap().run(&m, &g, RunOptions::default()).unwrap();
    let r = compare_runs(("cpp-new", &run), ("cpp-new", &run), ToleranceClass::Double, &g, &m);
    assert!(r.agrees());
    assert_eq!(r.rows, 50);
    let mut shifted = run.clone();
    shifted.states.rows[20].values[column::NORTH] =
        Some(shifted.states.rows[20].values[column::NORTH].unwrap() + 1e-3);
    let r = compare_runs(
        ("cpp-new", &run),
        ("x", &shifted),
        ToleranceClass::DoubleWithFloatMatrices,
        &g,
        &m,
    );
    let Outcome::Diverged(d) = r.outcome else { panic!("{r:?}") };
    assert_eq!((d.row, d.column), (20, "north"));
    let m = metrics(&run, &m, &Truth::mission_fields(&m));
    assert_eq!(m.error.len(), 50);
    assert_eq!(m.before_fix_periods.len(), 0, "fixes every second form one period");
}

#[test]
fn quantiles_by_nearest_rank() {
    let v: Vec<f64> = (1..=20).map(f64::from).collect();
    assert_eq!(quantile(&v, 0.5), Some(10.0));
    assert_eq!(quantile(&v, 0.95), Some(19.0));
    assert_eq!(quantile(&[3.0], 0.95), Some(3.0));
    assert_eq!(quantile(&[], 0.5), None);
    assert_eq!(quantile(&[f64::NAN, 2.0], 0.5), Some(2.0));
}

fn reference_run(m: &Mission) -> Run {
    lookup("ref-new:cpp").unwrap().run(m, &GainOverrides::default(), RunOptions::default()).unwrap()
}

fn compare(a: &Run, b: &Run, m: &Mission) -> PairResult {
    compare_runs(
        ("ref-new:cpp", a),
        ("ref-new:cpp", b),
        ToleranceClass::DoubleWithFloatMatrices,
        &GainOverrides::default(),
        m,
    )
}

fn stop(run: &mut Run, index: usize) {
    run.states.rows.truncate(index);
    run.failure = Some(Failure { index, time: index as f64 * 0.1, message: "stopped".into() });
}

#[test]
fn a_side_that_stops_never_agrees_silently() {
    let m = mission();
    let a = reference_run(&m);
    let mut b = a.clone();
    stop(&mut b, 30);
    let r = compare(&a, &b, &m);
    assert_eq!(r.rows, 30);
    assert!(
        matches!(&r.outcome, Outcome::Failed { side, failure } if side == "ref-new:cpp" && failure.index == 30),
        "{r:?}"
    );
    assert!(!r.agrees());
    // Both at the same record: the pair agrees on a run that did not finish, and says so.
    let mut both = a.clone();
    stop(&mut both, 30);
    let r = compare(&both, &b, &m);
    let both_at_30 = |a: &Failure, b: &Failure, records: usize| {
        a.index == 30 && b.index == 30 && records == m.records.len()
    };
    assert!(
        matches!(&r.outcome, Outcome::BothStopped { a, b, records } if both_at_30(a, b, *records)),
        "{r:?}"
    );
    assert!(
        r.agrees()
            && r.outcome.verdict() == "stopped"
            && r.outcome
                .detail()
                .contains(&format!("both stopped at record 30 of {}", m.records.len())),
        "{}",
        r.outcome.detail()
    );
    // At different records.
    let mut other = a.clone();
    stop(&mut other, 20);
    assert!(matches!(compare(&other, &b, &m).outcome, Outcome::Failed { .. }));
    // Fewer rows without a failure, or more.
    let mut short = a.clone();
    short.states.rows.truncate(49);
    for (x, y) in [(&a, &short), (&short, &a)] {
        let Outcome::Diverged(d) = compare(x, y, &m).outcome else { panic!() };
        assert_eq!((d.column, d.row), ("rows", 49));
    }
}

#[test]
fn a_time_or_a_step_kind_alone_diverges() {
    let m = mission();
    let a = reference_run(&m);
    let mut b = a.clone();
    b.states.rows[7].values[column::TIME] = Some(0.7000001);
    let Outcome::Diverged(d) = compare(&a, &b, &m).outcome else { panic!() };
    assert_eq!((d.row, d.column), (7, "time"));
    // The report names both sides' values.
    assert_eq!((d.a.clone(), d.b.as_str()), (format!("{}", a.states.rows[7].time()), "0.7000001"));
    // Equal as single-floats is the same record's time.
    let mut c = a.clone();
    c.states.rows[7].values[column::TIME] = Some(0.7f32 as f64);
    assert!(compare(&a, &c, &m).agrees());
    let mut d = a.clone();
    d.states.rows[12].step = StepKind::IntegratedAndReset;
    let Outcome::Diverged(x) = compare(&a, &d, &m).outcome else { panic!() };
    assert_eq!((x.row, x.column), (12, "step"));
    assert_eq!((x.a.as_str(), x.b.as_str()), (a.states.rows[12].step.to_string().as_str(), "IG"));
}

#[test]
fn a_pair_is_held_to_its_own_variants_tolerance() {
    // ref-new:cpp against itself: the tolerances are the new variant's alone, not the
    // larger of both variants' (which a pair of unknown variant gets).
    let m = mission();
    let g = GainOverrides::default();
    let run = lookup("ref-new:cpp").unwrap().run(&m, &g, RunOptions::default()).unwrap();
    let class = ToleranceClass::DoubleWithFloatMatrices;
    let r = compare_shadowed(("cpp-new", &run), ("ref-new:cpp", &run), class, &g, &m, None);
    let replay = |variant| {
        let mut t = Tolerances::new(class, Feedback { variant, ..feedback(&g, "cpp-new", "x") });
        for (row, record) in run.states.rows.iter().zip(&m.records) {
            t.next(row, record);
        }
        t.largest()
    };
    assert_eq!(r.largest_tolerance, replay(Some(sans_reference::Variant::New)));
    assert_ne!(
        replay(None),
        replay(Some(sans_reference::Variant::New)),
        "the mission tells the variants apart"
    );
}

#[test]
fn nan_or_inf_is_never_agreement() {
    let m = mission();
    let a = reference_run(&m);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut b = a.clone();
        b.states.rows[5].values[column::EAST] = Some(bad);
        let Outcome::Diverged(d) = compare(&a, &b, &m).outcome else { panic!("{bad} on one side") };
        assert_eq!((d.row, d.column), (5, "east"));
        let r = compare(&b, &b, &m);
        assert!(!r.agrees(), "{bad} on both sides: {r:?}");
        assert_eq!(r.max[column::EAST], f64::INFINITY);
    }
}

#[test]
fn every_column_is_compared_from_the_first_row() {
    let m = mission();
    let a = reference_run(&m);
    for (c, name) in COLUMNS.iter().enumerate().take(15).skip(1) {
        for row in [0, 25] {
            let mut b = a.clone();
            b.states.rows[row].values[c] = Some(b.states.rows[row].values[c].unwrap() + 1e-3);
            let r = compare(&a, &b, &m);
            let Outcome::Diverged(d) = &r.outcome else { panic!("{} at row {row}: {r:?}", *name) };
            assert_eq!((d.row, d.column), (row, *name));
            assert!(r.worst_ratio > 1.0);
            assert_relative_eq!(r.max[c], 1e-3, max_relative = 1e-6);
        }
    }
    // A column one side does not have is not compared where the pair need not both keep it
    // (the C++ has no rate biases); the reference must write every column.
    let mut b = a.clone();
    for row in &mut b.states.rows {
        row.values[column::BIAS_P] = None;
    }
    assert!(compare_with_reference(&b, &m).agrees());
    let Outcome::Diverged(d) = compare(&a, &b, &m).outcome else { panic!() };
    assert_eq!((d.row, d.column, d.b.as_str()), (0, "bias_p", "empty"));
}

/// The C++ port's pair: `cpp-new` (here any run standing for it) against `ref-new:cpp`'s
/// own run on `m`.
fn compare_with_reference(judged: &Run, m: &Mission) -> PairResult {
    let reference = reference_run(m);
    compare_runs(
        ("cpp-new", judged),
        ("ref-new:cpp", &reference),
        ToleranceClass::DoubleWithFloatMatrices,
        &GainOverrides::default(),
        m,
    )
}

/// `ref-new:cpp` made to take `forced`'s branches on `m`.
fn forced_run(m: &Mission, forced: &[(usize, Branch)]) -> Run {
    let reference = Reference::new(sans_reference::Variant::New, sans_reference::Profile::Cpp);
    reference.run_forced(m, &GainOverrides::default(), forced).unwrap()
}

/// The level mission with record 25's roll argument `ÿ/g` at `argument`.
fn with_roll_argument(argument: f64) -> Mission {
    let mut m = mission();
    m.records[25].wide[field::AY] = argument * crate::judge::tolerance::GRAVITY;
    m
}

#[test]
fn a_skip_at_the_threshold_is_followed_and_every_later_row_compared() {
    // The reference integrates record 25 (argument just below 1); a side that skips it, as
    // the float C++ may, is compared with the reference made to skip it too: every row.
    let m = with_roll_argument(1.0 - 1e-7);
    assert_eq!(reference_run(&m).states.rows[25].step, StepKind::Integrated);
    let skipped = forced_run(&m, &[(25, Branch::Skip)]);
    assert_eq!(skipped.states.rows[25].step, StepKind::Skipped);
    assert_eq!(skipped.states.rows[25].values[1..], skipped.states.rows[24].values[1..]);
    let r = compare_with_reference(&skipped, &m);
    assert_eq!(r.outcome, Outcome::Agree, "{r:?}");
    assert_eq!((r.rows, r.records), (50, 50));
    assert_eq!(
        r.followed.iter().map(|f| (f.row, f.branch)).collect::<Vec<_>>(),
        [(25, Branch::Skip)]
    );
    assert!(r.coverage().starts_with("compared 50 of 50 records; the reference followed the other side's branch of the inclination threshold at record 25 (Skip, argument 0.999999900)"), "{}", r.coverage());
    // A skip followed by a wrong state is caught on the first wrong row after it.
    let mut moved = skipped.clone();
    for row in &mut moved.states.rows[26..] {
        row.values[column::NORTH] = row.values[column::NORTH].map(|n| n + 10.0);
    }
    let Outcome::Diverged(d) = compare_with_reference(&moved, &m).outcome else { panic!() };
    assert_eq!((d.row, d.column), (26, "north"));
    // And without the skip: the same pair, no branch, agrees.
    assert!(compare_with_reference(&reference_run(&m), &m).followed.is_empty());
}

#[test]
fn a_forced_branch_is_the_filters_own() {
    // Beyond the threshold the C++ profile skips record 25 itself: made to skip it, the
    // same run bit for bit.
    let m = with_roll_argument(1.0 + 1e-6);
    let natural = reference_run(&m);
    assert_eq!(natural.states.rows[25].step, StepKind::Skipped);
    let skipped = forced_run(&m, &[(25, Branch::Skip)]);
    assert_eq!((&skipped.states, &skipped.events), (&natural.states, &natural.events));
    // Made to integrate it, the argument saturates: the roll of an argument of exactly 1.
    let integrated = forced_run(&m, &[(25, Branch::Integrate)]);
    let at_one = reference_run(&with_roll_argument(1.0));
    assert_eq!(integrated.states.rows[25].step, StepKind::Integrated);
    assert_eq!(
        integrated.states.rows[25].values[column::ROLL],
        at_one.states.rows[25].values[column::ROLL]
    );
    // Made to stop, it stops there, with the reason.
    let stopped = forced_run(&m, &[(25, Branch::Stop)]);
    assert_eq!(stopped.states.rows.len(), 25);
    assert!(stopped
        .failure
        .unwrap()
        .message
        .contains("where the implementation it judges stopped"));
}

#[test]
fn a_branch_the_rounding_cannot_take_is_a_disagreement_at_that_record() {
    // Far from the threshold, the same skip is a divergence at its record.
    let m = with_roll_argument(0.5);
    let skipped = forced_run(&m, &[(25, Branch::Skip)]);
    let r = compare_with_reference(&skipped, &m);
    let Outcome::Diverged(d) = &r.outcome else { panic!("{r:?}") };
    assert_eq!((d.row, d.column, d.a.as_str()), (25, "step", "E"));
    assert!(r.followed.is_empty());
    // A pair the oracle cannot steer (no reference side) disagrees at a branch even within
    // the rounding: nothing is left uncompared by a verdict of agreement.
    let m = with_roll_argument(1.0 - 1e-7);
    let skipped = forced_run(&m, &[(25, Branch::Skip)]);
    let Outcome::Diverged(d) = compare(&reference_run(&m), &skipped, &m).outcome else { panic!() };
    assert_eq!((d.row, d.column, d.b.as_str()), (25, "step", "E (skipped)"));
}

#[test]
fn a_stop_at_the_threshold_makes_the_reference_stop_there_too() {
    let m = with_roll_argument(1.0 - 1e-7);
    let mut stopped = reference_run(&m);
    stop(&mut stopped, 25);
    let r = compare_with_reference(&stopped, &m);
    assert!(matches!(&r.outcome, Outcome::BothStopped { a, .. } if a.index == 25), "{r:?}");
    assert_eq!((r.rows, r.followed[0].branch), (25, Branch::Stop));
    assert!(r.coverage().starts_with("compared 25 of 50 records; not after record 25, where both stopped (the original's behaviour)"), "{}", r.coverage());
    assert!(r.covered() == 0.5);
    // Elsewhere a stop is one side stopping: a disagreement.
    let m = with_roll_argument(0.5);
    let mut stopped = reference_run(&m);
    stop(&mut stopped, 25);
    assert!(matches!(compare_with_reference(&stopped, &m).outcome, Outcome::Failed { .. }));
}

#[test]
fn a_column_the_pair_must_write_left_empty_is_a_disagreement() {
    let m = mission();
    let port = lookup("cpp-new")
        .unwrap()
        .run(&m, &GainOverrides::default(), RunOptions::default())
        .unwrap();
    assert!(compare_with_reference(&port, &m).agrees());
    for c in crate::registry::required_columns("cpp-new", "ref-new:cpp").names() {
        let k = COLUMNS.iter().position(|n| *n == c).unwrap();
        if k == column::TIME {
            continue;
        }
        let mut empty = port.clone();
        empty.states.rows[40].values[k] = None;
        let r = compare_with_reference(&empty, &m);
        let Outcome::Diverged(d) = &r.outcome else { panic!("{c}: {r:?}") };
        assert_eq!((d.row, d.column, d.a.as_str()), (40, c, "empty"), "{c}");
    }
    // A column the claimed original does not keep may stay empty (the C++ has no biases).
    assert!(port.states.rows.iter().all(|r| r.values[column::BIAS_P].is_none()));
}

#[test]
fn where_the_references_own_runs_part_the_verdict_is_undecidable_from_there() {
    let m = mission();
    let run = reference_run(&m);
    let shadow_of = |distance: f64, parted: Option<usize>| {
        let mut d = [Some(0.0); 15];
        d[column::TIME] = None;
        let mut shadow = Shadow { distance: vec![d; 50], parted };
        shadow.distance[30][column::HEADING] = Some(distance);
        shadow
    };
    let judge = |shadow: &Shadow| {
        compare_shadowed(
            ("cpp-new", &run),
            ("ref-new:cpp", &run),
            ToleranceClass::DoubleWithFloatMatrices,
            &GainOverrides::default(),
            &m,
            Some(shadow),
        )
    };
    // Within what the comparison must resolve (10⁻⁴ rad here): decided on every row.
    assert_eq!(judge(&shadow_of(0.5e-4, None)).outcome, Outcome::Agree);
    let r = judge(&shadow_of(2e-4, None));
    let Outcome::Undecidable { row, reason, .. } = &r.outcome else { panic!("{r:?}") };
    assert_eq!(*row, 30);
    assert!(
        reason.contains("2.000e-4 rad apart in heading")
            && reason.contains("beyond the 1.0e-4 rad"),
        "{reason}"
    );
    assert_eq!(r.rows, 30, "every row before it compared");
    assert!(!r.agrees() && !r.disagrees() && r.undecidable());
}

#[test]
fn where_the_shadows_runs_take_different_steps_they_are_steered_or_the_verdict_undecidable() {
    let m = mission();
    let run = reference_run(&m);
    let parted = Shadow { distance: vec![[Some(0.0); 15]; 50], parted: Some(12) };
    let judge = |a: (&str, &Run), b: (&str, &Run)| {
        let class = ToleranceClass::DoubleWithFloatMatrices;
        compare_shadowed(a, b, class, &GainOverrides::default(), &m, Some(&parted))
    };
    // Where the shadow's runs take different steps and the pair the same, a must-agree pair's
    // shadow is run again down the pair's branch (here the real shadow, which never parts).
    let r = judge(("cpp-new", &run), ("ref-new:cpp", &run));
    assert_eq!(r.outcome, Outcome::Agree);
    let followed: Vec<_> = r.followed.iter().map(|f| (f.row, f.branch)).collect();
    assert_eq!(followed, [(12, Branch::Integrate)]);
    // A pair the oracle cannot steer is undecidable from there.
    let r = judge(("a", &run), ("b", &run));
    assert!(
        matches!(&r.outcome, Outcome::Undecidable { row: 12, reason, .. } if reason.contains("take different branches")),
        "{r:?}"
    );
    let detail = r.outcome.detail();
    assert!(detail.starts_with("agree on every record before 12; undecidable from record 12"));
    assert_eq!(r.coverage(), "compared 12 of 50 records; not from record 12, undecidable");
    // The steps parting off a branch (a stop, a reset): undecidable (the reference first) …
    let mut reset = run.clone();
    reset.states.rows[12].step = StepKind::SetUp;
    let r = judge(("ref-new:cpp", &reset), ("cpp-new", &reset));
    assert!(
        matches!(&r.outcome, Outcome::Undecidable { row: 12, reason, .. } if reason.contains("take different steps")),
        "{r:?}"
    );
    // … and a port's set-up mid-run is not the reference's step: a disagreement (step check).
    let r = judge(("cpp-new", &reset), ("ref-new:cpp", &reset));
    let Outcome::Diverged(d) = &r.outcome else { panic!("{r:?}") };
    assert_eq!(
        (d.row, d.column, d.a.as_str(), d.b.as_str(), d.check),
        (12, "step", "S", "I", Check::Step)
    );
    // A disagreement before that record stays a disagreement.
    let mut moved = run.clone();
    let north = &mut moved.states.rows[5].values[column::NORTH];
    *north = north.map(|n| n + 1.0);
    assert!(judge(("cpp-new", &moved), ("ref-new:cpp", &run)).disagrees());
}

#[test]
fn the_largest_tolerance_is_reported() {
    let m = mission();
    let a = reference_run(&m);
    let r = compare(&a, &a, &m);
    let l = r.largest_tolerance;
    assert!(l.position > 0.0 && l.velocity > 0.0 && l.attitude > 0.0 && l.current > 0.0, "{l:?}");
    assert!(
        l.to_string().starts_with("largest tolerance: position ")
            && l.to_string().ends_with(" rad")
    );
}

/// A run whose rows are at the truth plus `offset(k)` (north, east).
fn run_at(truth: &[(f64, f64)], times: &[f64], offset: impl Fn(usize) -> (f64, f64)) -> Run {
    let rows = truth
        .iter()
        .zip(times)
        .enumerate()
        .map(|(k, (&(n, e), &t))| {
            let mut values = [Some(0.0); 15];
            let (dn, de) = offset(k);
            values[column::TIME] = Some(t);
            values[column::NORTH] = Some(n + dn);
            values[column::EAST] = Some(e + de);
            StateRow { values, step: StepKind::Integrated }
        })
        .collect();
    Run {
        states: crate::io::states::StateTrajectory {
            precision: crate::io::states::Precision::Double,
            rows,
        },
        events: vec![],
        failure: None,
        artifacts: Default::default(),
    }
}

/// A mission at `times` moving 1 ft north and 2 ft west a record, with fixes at `fixes`.
fn moving_mission(times: &[f64], fixes: &[usize]) -> Mission {
    let record = |(k, &t): (usize, &f64)| {
        let mut v = [0.0; 16];
        v[field::TIME] = t;
        v[field::NORTH] = 100.0 + k as f64;
        v[field::EAST] = 50.0 - 2.0 * k as f64;
        v[field::GPS_FIX] = fixes.contains(&k) as u8 as f64;
        MissionRecord::from_wide(v)
    };
    Mission { records: times.iter().enumerate().map(record).collect() }
}

#[test]
fn navigation_metrics_by_hand() {
    // Records every 0.5 s; fixes at records 0, 1, 4 (1.5 s after the fix before: the same
    // period) and 10, 11 (3 s after: a new period). The run is exact at the fixes, 5 ft off
    // (3 N, 4 E) on the other records 2-9 and 10 ft off (6 N, 8 E) on 12-15.
    let times: Vec<f64> = (0..16).map(|k| k as f64 * 0.5).collect();
    let fixes = [0, 1, 4, 10, 11];
    let m = moving_mission(&times, &fixes);
    let truth = Truth::mission_fields(&m);
    let positions: Vec<(f64, f64)> = truth.positions.iter().map(|p| p.unwrap()).collect();
    let off = |k: usize| match k {
        _ if fixes.contains(&k) => (0.0, 0.0),
        2..=9 => (3.0, 4.0),
        _ => (6.0, 8.0),
    };
    let run = run_at(&positions, &times, off);
    let got = metrics(&run, &m, &truth);
    let expected: Vec<f64> = (0..16).map(|k| off(k).0.hypot(off(k).1)).collect();
    assert_eq!(got.error.iter().map(|e| e.unwrap()).collect::<Vec<_>>(), expected);
    // The mission never dives: submerged are the records outside the fix periods (0 … 2 s
    // and 5 … 5.5 s), 5-9 at 5 ft and 12-15 at 10 ft; not the fixes, nor 2 and 3 between
    // fixes 1.5 s apart.
    assert_eq!(
        submerged(&m.records.iter().map(fix).collect::<Vec<_>>()),
        (0..16).map(|k| (5..=9).contains(&k) || k >= 12).collect::<Vec<_>>()
    );
    assert_relative_eq!(
        got.rms,
        ((5.0 * 25.0 + 4.0 * 100.0) / 9.0f64).sqrt(),
        max_relative = 1e-12
    );
    assert_eq!(got.max, 10.0);
    assert_eq!(
        got.before_fix_periods,
        vec![(5.0, 5.0)],
        "the first period has no record before it; record 4 joins it"
    );
    assert_eq!((got.cep50, got.cep95), (Some(5.0), Some(10.0)));
    // Where it dives, submerged is below the fix depth: records 7-9 and 12-15 here.
    let mut diving = m.clone();
    for k in (7..=9).chain(12..16) {
        diving.records[k] = MissionRecord::from_wide({
            let mut v = diving.records[k].wide;
            v[field::DEPTH] = FIX_DEPTH;
            v
        });
    }
    let deep = metrics(&run, &diving, &Truth::mission_fields(&diving));
    assert_relative_eq!(
        deep.rms,
        ((3.0 * 25.0 + 4.0 * 100.0) / 7.0f64).sqrt(),
        max_relative = 1e-12
    );
    assert_eq!((deep.cep50, deep.cep95), (Some(10.0), Some(10.0)));
    // With GPS fixes only as truth: the estimate just before the period against its first fix.
    let fixes_only = metrics(&run, &m, &Truth::gps_fixes(&m));
    let (n9, e9) = (positions[9].0 + 3.0, positions[9].1 + 4.0);
    assert_relative_eq!(
        fixes_only.before_fix_periods[0].1,
        (n9 - positions[10].0).hypot(e9 - positions[10].1),
        max_relative = 1e-12
    );
    assert_eq!(fixes_only.before_fix_periods.len(), 1);
    assert_eq!(fixes_only.max, 0.0, "the errors known are at the fixes");
}

#[test]
fn the_east_difference_counts_in_the_position_difference() {
    let times = [0.0, 0.1];
    let truth = [(10.0, 20.0), (11.0, 30.0)];
    let a = run_at(&truth, &times, |_| (0.0, 0.0));
    let b = run_at(&truth, &times, |k| (0.0, if k == 1 { 2.0 } else { 0.0 }));
    let m = Mission {
        records: times
            .iter()
            .map(|&t| {
                MissionRecord::from_wide([
                    t, 0.0, 0.0, -32.2185, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                    0.0,
                ])
            })
            .collect(),
    };
    let r =
        compare_runs(("a", &a), ("b", &b), ToleranceClass::Double, &GainOverrides::default(), &m);
    assert_eq!((r.max_position, r.max_position_row), (2.0, 1));
}

#[test]
fn no_rows_compared_has_zero_rms_and_a_stopped_side_is_named() {
    let m = mission();
    let a = reference_run(&m);
    let (mut empty_a, mut empty_b) = (a.clone(), a.clone());
    stop(&mut empty_a, 0);
    stop(&mut empty_b, 0);
    let r = compare_runs(
        ("x", &empty_a),
        ("y", &empty_b),
        ToleranceClass::Double,
        &GainOverrides::default(),
        &m,
    );
    assert_eq!((r.rows, r.rms_position), (0, 0.0), "no NaN from 0/0");
    assert!(r.outcome.verdict() == "stopped");
    // The side named is the one that stopped, whichever it is.
    let r = compare_runs(
        ("first", &empty_a),
        ("second", &a),
        ToleranceClass::Double,
        &GainOverrides::default(),
        &m,
    );
    assert!(matches!(&r.outcome, Outcome::Failed { side, .. } if side == "first"), "{r:?}");
    let r = compare_runs(
        ("first", &a),
        ("second", &empty_b),
        ToleranceClass::Double,
        &GainOverrides::default(),
        &m,
    );
    assert!(matches!(&r.outcome, Outcome::Failed { side, .. } if side == "second"), "{r:?}");
}

#[test]
fn a_divergence_says_where_what_and_how_far() {
    let d = Divergence {
        row: 20,
        time: 2.0,
        column: "north",
        a: "1.5".into(),
        b: "1.75".into(),
        tolerance: 0.001,
        check: Check::Trajectory,
    };
    assert_eq!(d.to_string(), "record 20 (t = 2), north: 1.5 vs 1.75 (tolerance 1.000e-3)");
}

/// The branch point of two rows around a record whose roll argument is `ay / (g cos θ)`, θ
/// the pitch of the row before.
fn threshold_case(steps: [StepKind; 2], pitch: f64, ay: f64) -> Option<branch::Point> {
    let m = mission();
    let a = reference_run(&m);
    let mut previous = a.states.rows[4];
    previous.values[column::PITCH] = Some(pitch);
    let (mut x, mut y) = (a.states.rows[5], a.states.rows[5]);
    x.step = steps[0];
    y.step = steps[1];
    let mut v = m.records[5].wide;
    v[field::AY] = ay;
    branch::row_point(5, Some(&previous), [&x, &y], &MissionRecord::from_wide(v), None)
}

#[test]
fn a_branch_needs_one_skip_one_integration_and_the_previous_pitch() {
    let g = crate::judge::tolerance::GRAVITY;
    let theta: f64 = 0.5;
    let at = |k: f64| g * theta.cos() * k;
    let point = threshold_case([StepKind::Skipped, StepKind::Integrated], theta, at(1.0)).unwrap();
    assert_eq!((point.row, point.took), (5, [Branch::Skip, Branch::Integrate]));
    assert!((point.argument - 1.0).abs() < 1e-12);
    let point = threshold_case([StepKind::IntegratedAndReset, StepKind::Skipped], theta, -at(1.0));
    assert_eq!(point.map(|p| p.took), Some([Branch::Integrate, Branch::Skip]));
    // Beyond the rounding's width of ±1: no branch (the step is a divergence).
    assert!(threshold_case([StepKind::Skipped, StepKind::Integrated], theta, at(1.001)).is_none());
    // With the argument formed without the pitch's cosine it would not be at the threshold.
    assert!(threshold_case(
        [StepKind::Skipped, StepKind::Integrated],
        theta,
        g * theta.cos().powi(2)
    )
    .is_none());
    // Both sides skipping (or both integrating) is no branch, whatever the argument.
    for steps in
        [[StepKind::Skipped, StepKind::Skipped], [StepKind::Integrated, StepKind::Integrated]]
    {
        assert!(threshold_case(steps, theta, at(1.0)).is_none(), "{steps:?}");
    }
}

#[test]
fn the_largest_tolerance_of_each_column_is_over_every_row() {
    let mut first = [None; 15];
    first[column::NORTH] = Some(0.5);
    first[column::DEPTH] = Some(2.0);
    let mut second = [None; 15];
    second[column::NORTH] = Some(1.5);
    second[column::DEPTH] = Some(1.0);
    second[column::HEADING] = Some(1e-6);
    let t = RowTolerances {
        rows: vec![first, second, first],
        largest: Default::default(),
        widest: Default::default(),
    };
    let largest = t.largest_by_column();
    assert_eq!(largest[column::NORTH], Some(1.5));
    assert_eq!(largest[column::DEPTH], Some(2.0));
    assert_eq!(largest[column::HEADING], Some(1e-6), "a column one row has");
    assert_eq!(largest[column::EAST], None, "a column no row has");
}

#[test]
fn a_time_reads_at_the_precision_it_was_read() {
    assert_eq!(time_text(193.90263f32 as f64), "193.90263");
    assert_eq!(time_text(193.9), "193.9");
    assert_eq!(time_text(0.5), "0.5");
    assert_eq!(time_text(f64::NAN), "NaN");
}

/// Identical runs have no worst place (`worst` is `null` in the JSON) and say so in the
/// tolerance note; of equal worst ratios the first is kept; the note names what decided the
/// tolerance and where it was widest.
#[test]
fn the_worst_place_is_the_first_of_the_largest_ratio_and_none_for_identical_runs() {
    let m = mission();
    let g = GainOverrides::default();
    let run = lookup("cpp-new").unwrap().run(&m, &g, RunOptions::default()).unwrap();
    let same = compare_runs(("cpp-new", &run), ("x", &run), ToleranceClass::Double, &g, &m);
    assert_eq!((same.worst, same.worst_ratio), (None, 0.0));
    let note = tolerance_note(&same);
    assert!(
        note.starts_with("linearised bound; widest position tolerance at record ")
            && note.ends_with("; identical runs"),
        "{note}"
    );
    // The same offset on rows 10 and 30: the same difference against the same tolerance is
    // a tie only if the tolerances are equal; the first row of the largest ratio is kept.
    let mut moved = run.clone();
    for k in [10, 30] {
        let r = &mut moved.states.rows[k];
        r.values[column::NORTH] = Some(r.values[column::NORTH].unwrap() + 1e-9);
    }
    let r = compare_runs(("cpp-new", &run), ("x", &moved), ToleranceClass::Double, &g, &m);
    let w = r.worst.expect("a worst place");
    let ratio = |k: usize| {
        1e-9 / RowTolerances::of(("cpp-new", &run), "x", ToleranceClass::Double, &g, &m, None).rows
            [k][column::NORTH]
            .unwrap()
    };
    let first = if ratio(30) > ratio(10) { 30 } else { 10 };
    assert_eq!((w.place.row, w.place.column), (first, "north"));
    assert!(
        tolerance_note(&r).contains(&format!("at record {first} (t = ")),
        "{}",
        tolerance_note(&r)
    );
}

/// A mission that never dives and begins before its first fix: the records before that fix
/// are outside every fix period (submerged for the statistics), as those after the last.
#[test]
fn records_before_the_first_fix_of_a_surface_mission_are_outside_the_fix_periods() {
    let at = |t: f64, gps: bool| (t, gps, 0.0);
    let fixes = [at(0.0, false), at(0.5, false), at(1.0, true), at(1.5, false), at(2.0, true)];
    assert_eq!(submerged(&fixes), vec![true, true, false, false, false]);
    let after = [at(0.0, true), at(0.5, false), at(1.0, true), at(3.0, false)];
    assert_eq!(submerged(&after), vec![false, false, false, true]);
}

#[test]
fn the_median_is_the_mean_of_the_middle_two_as_everywhere() {
    assert_eq!(median(&[]), None);
    assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
    assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(2.5), "not the lower middle, 2");
    assert_eq!(median(&[f64::NAN, 1.0, 3.0]), Some(2.0), "finite values only");
}
