//! Property tests: generated missions (trajectory segments, currents, noise seeds, gains) on
//! which every agreement the suite claims must hold. Failing cases shrink to a minimal mission
//! and are kept in `proptest-regressions/`.

use crate::common;

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed, TestRunner};
use sans_oracle::implementations::{Implementation, RunOptions};
use sans_oracle::io::gains::GainOverrides;
use sans_oracle::io::mission::Mission;
use sans_oracle::io::segments::TrajectorySegment;
use sans_oracle::io::simulate::{sim_lisp, sim_ref, Current, ThesisNoise};
use sans_oracle::judge::compare::compare_runs;
use sans_oracle::judge::negative::{Control, Wrong, CONTROLS};
use sans_oracle::registry::lookup;
use sans_oracle::registry::must_agree_pairs;

/// A generated case: what the mission is made of and the gains the filters use.
#[derive(Debug, Clone)]
pub struct Case {
    pub trajectory: Vec<TrajectorySegment>,
    pub current: (f32, f32),
    pub noise: Option<u64>,
    pub gains: (f32, f32, f32, f32),
    /// The LISP rate-bias gain (the C++ has none): 0 as in the thesis, or up to .3.
    pub kb: f32,
    /// The LISP's initial current estimate (`current_north`, `current_east`; the C++ has
    /// none), ft/s.
    pub initial_current: (f32, f32),
}

fn segment(
    time: f64,
    speed: Option<f64>,
    heading_rate: f64,
    depth: f64,
    roll_rate: f64,
) -> TrajectorySegment {
    let s = |x: f64| x as f32;
    TrajectorySegment {
        time,
        speed,
        heading_rate,
        depth,
        roll_rate,
        single: sans_port::perfect_autopilot::Segment {
            time: s(time),
            speed: speed.map(s),
            heading_rate: s(heading_rate),
            depth: s(depth),
            roll_rate: s(roll_rate),
        },
    }
}

/// Gentle missions: 2–5 segments of 2–16 s, 1–4 ft/s, gentle turns and rolls, 0–1 ft depth,
/// a surfaced start so that GPS fixes happen.
fn gentle() -> impl Strategy<Value = Vec<TrajectorySegment>> {
    let command = (1u32..=8, 10u32..=40, -15i32..=15, 0u32..=10, -5i32..=5);
    prop::collection::vec(command, 2..=5).prop_map(|commands| {
        // Decimals chosen on a grid so that both readers see short literals.
        let mut t = 0.0;
        let mut trajectory = vec![];
        for (k, (duration, speed, heading_rate, depth, roll_rate)) in
            commands.into_iter().enumerate()
        {
            let depth = if k == 0 { 0.0 } else { depth as f64 / 10.0 };
            trajectory.push(segment(
                t,
                Some(speed as f64 / 10.0),
                heading_rate as f64 / 100.0,
                depth,
                roll_rate as f64 / 100.0,
            ));
            t += duration as f64 * 2.0;
        }
        trajectory.push(segment(t, None, 0.0, 0.0, 0.0));
        trajectory
    })
}

/// A dive: 10–20 s surfaced (GPS fixes), one submerged leg of 60–200 s at 0.5–1 ft with
/// turns, and 5–15 s surfaced again, where the fix after the long leg moves the current.
fn dive() -> impl Strategy<Value = Vec<TrajectorySegment>> {
    (
        10u32..=20,
        60u32..=200,
        5u32..=10,
        10u32..=40,
        -10i32..=10,
        5u32..=15,
    )
        .prop_map(|(surface, leg, depth, speed, heading_rate, end)| {
            let (surface, leg, speed) = (surface as f64, leg as f64, Some(speed as f64 / 10.0));
            vec![
                segment(0.0, speed, 0.0, 0.0, 0.0),
                segment(
                    surface,
                    speed,
                    heading_rate as f64 / 100.0,
                    depth as f64 / 10.0,
                    0.0,
                ),
                segment(
                    surface + leg / 2.0,
                    speed,
                    -heading_rate as f64 / 100.0,
                    depth as f64 / 10.0,
                    0.0,
                ),
                segment(surface + leg, speed, 0.0, 0.0, 0.0),
                segment(surface + leg + end as f64, None, 0.0, 0.0, 0.0),
            ]
        })
}

/// A steep turn: after 5–10 s surfaced, a roll rate of 0.4–0.6 rad/s up to a roll of
/// 1.3–1.7 rad (the accelerometer tilt leaves the domain of `asin`: L8 stops the LISP, C8
/// skips a C++ record) with a turn, then rolling back.
fn steep() -> impl Strategy<Value = Vec<TrajectorySegment>> {
    (5u32..=10, 40i32..=60, 13u32..=17, -50i32..=50, 20u32..=30).prop_map(
        |(surface, roll_rate, roll, heading_rate, speed)| {
            let (surface, roll_rate, speed) = (
                surface as f64,
                roll_rate as f64 / 100.0,
                Some(speed as f64 / 10.0),
            );
            let roll_time = (roll as f64 / 10.0 / roll_rate).round();
            let back = (roll_rate * roll_time / 0.1).round();
            vec![
                segment(0.0, speed, 0.0, 0.0, 0.0),
                segment(surface, speed, heading_rate as f64 / 100.0, 0.5, roll_rate),
                segment(
                    surface + roll_time,
                    speed,
                    heading_rate as f64 / 100.0,
                    0.5,
                    -0.1,
                ),
                segment(surface + roll_time + back, speed, 0.0, 0.0, 0.0),
                segment(surface + roll_time + back + 5.0, None, 0.0, 0.0, 0.0),
            ]
        },
    )
}

/// The attitude gains: a third of the cases without attitude feedback (K1 = K2 = 0, most of
/// Appendix A, where rounding integrates freely), the others 0.2–1.5 each.
fn attitude_gains() -> impl Strategy<Value = (u32, u32)> {
    prop_oneof![1 => Just((0, 0)), 2 => (2u32..=15, 2u32..=15)]
}

/// Generated cases: gentle missions, dives with long submerged legs, steep turns; currents,
/// noise, gains (K1 = K2 = 0 included), kb and the LISP's initial current estimate.
pub fn cases() -> impl Strategy<Value = Case> {
    let gains = (
        attitude_gains(),
        2u32..=10,
        1u32..=10,
        prop_oneof![Just(0u32), 1u32..=3],
    );
    let initial = prop_oneof![Just((0i32, 0i32)), (-10i32..=10, -10i32..=10)];
    (
        prop_oneof![2 => gentle(), 2 => dive(), 1 => steep(), 1 => steep()],
        (-20i32..=20, -20i32..=20),
        prop::option::of(0u64..1000),
        gains,
        initial,
    )
        .prop_map(
            |(trajectory, (cn, ce), noise, ((k1, k2), k3, k4, kb), (inorth, ieast))| Case {
                trajectory,
                current: (cn as f32 / 10.0, ce as f32 / 10.0),
                noise,
                gains: (
                    k1 as f32 / 10.0,
                    k2 as f32 / 10.0,
                    k3 as f32 / 10.0,
                    k4 as f32 / 10.0,
                ),
                kb: kb as f32 / 10.0,
                initial_current: (inorth as f32 / 10.0, ieast as f32 / 10.0),
            },
        )
}

pub fn mission(case: &Case) -> Mission {
    let current = Current {
        north: format!("{:?}", case.current.0),
        east: format!("{:?}", case.current.1),
    };
    let noise = if case.noise.is_some() {
        ThesisNoise::Thesis
    } else {
        ThesisNoise::None
    };
    sim_lisp(&case.trajectory, &current, noise, case.noise.unwrap_or(0)).unwrap()
}

/// The case's gains as `port` takes them: `kb` and the initial current only where the filter
/// has them (the LISP).
pub fn gains(case: &Case, port: &str) -> GainOverrides {
    let (k1, k2, k3, k4) = case.gains;
    let (north, east) = case.initial_current;
    let lisp = if port.starts_with("lisp") {
        format!(
            ",kb={:?},current_north={north:?},current_east={east:?}",
            case.kb
        )
    } else {
        String::new()
    };
    GainOverrides::parse(&format!("k1={k1:?},k2={k2:?},k3={k3:?},k4={k4:?}{lisp}")).unwrap()
}

/// No must-agree pair disagrees on the case: each agrees, or agrees on every record up to
/// where the reference's own rounding can no longer decide (undecidable, never wrong);
/// `substitute` replaces the reference side of each pair (for the negative controls).
pub fn agreements(case: &Case, substitute: Option<Control>) -> Result<(), TestCaseError> {
    for r in comparisons(case, substitute) {
        prop_assert!(!r.disagrees(), "{} vs {}: {:?}", r.a, r.b, r.outcome);
        prop_assert!(
            r.agrees() || r.rows > 0,
            "{} vs {}: {}",
            r.a,
            r.b,
            r.coverage()
        );
    }
    Ok(())
}

/// Every must-agree pair compared on the case (each as `compare` decides it: by its shadow).
pub fn comparisons(
    case: &Case,
    substitute: Option<Control>,
) -> Vec<sans_oracle::judge::compare::PairResult> {
    let mission = mission(case);
    let mut out = vec![];
    for (port, reference, class) in must_agree_pairs() {
        let gains = gains(case, port);
        let a = lookup(port)
            .unwrap()
            .run(&mission, &gains, RunOptions::default())
            .unwrap();
        let implementation: Box<dyn Implementation> = match substitute {
            None => lookup(reference).unwrap(),
            Some(control) => {
                let r = sans_oracle::registry::reference(reference).unwrap();
                Box::new(Wrong::new(control, r.variant, r.profile))
            }
        };
        let b = implementation
            .run(&mission, &gains, RunOptions::default())
            .unwrap();
        out.push(compare_runs(
            (port, &a),
            (&implementation.id(), &b),
            class,
            &gains,
            &mission,
        ));
    }
    out
}

/// The gate runs 64 cases; `SANS_PROPTEST_CASES` asks for more (the long run in docs/testing.md).
fn case_count() -> u32 {
    std::env::var("SANS_PROPTEST_CASES")
        .map_or(64, |s| s.parse().expect("SANS_PROPTEST_CASES: a count"))
}

/// The gate is deterministic: a fixed seed unless `SANS_PROPTEST_SEED` asks for another
/// (`SANS_PROPTEST_SEED=random` explores afresh).
fn seed() -> RngSeed {
    match std::env::var("SANS_PROPTEST_SEED").as_deref() {
        Ok("random") => RngSeed::Random,
        Ok(s) => RngSeed::Fixed(
            s.parse()
                .expect("SANS_PROPTEST_SEED: an integer or `random`"),
        ),
        Err(_) => RngSeed::Fixed(1996),
    }
}

proptest! {
    #![proptest_config(Config {
        cases: case_count(),
        rng_seed: seed(),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct("proptest-regressions/properties.txt"))),
        ..Config::default()
    })]

    #[test]
    fn ports_agree_with_the_reference_on_generated_missions(case in cases()) {
        agreements(&case, None)?;
    }

    // A gain set naming any subset of the gains has one meaning for every implementation of
    // a profile (the LISP's K1 alone is its K2 too, on both sides): each must-agree pair
    // agrees, or is undecidable where rounding decides; never a disagreement.
    #[test]
    fn any_subset_of_the_gains_means_the_same_to_both_sides(case in cases(), given in any::<[bool; 5]>()) {
        let mission = mission(&case);
        for (port, reference, class) in must_agree_pairs() {
            let all = gains(&case, port).to_argument();
            let names = ["k1", "k2", "k3", "k4", "kb"];
            let kept: Vec<&str> = all
                .split(',')
                .filter(|item| names.iter().zip(given).any(|(n, g)| g && item.starts_with(&format!("{n}="))))
                .collect();
            let overrides = GainOverrides::parse(&kept.join(",")).unwrap();
            let run = |id: &str| lookup(id).unwrap().run(&mission, &overrides, RunOptions::default()).unwrap();
            let (a, b) = (run(port), run(reference));
            let r = compare_runs((port, &a), (reference, &b), class, &overrides, &mission);
            prop_assert!(!r.disagrees(), "{port} vs {reference} at `{}`: {:?}", overrides.to_argument(), r.outcome);
        }
    }

    // The gentle missions: `assert_missions_agree` bounds the simulators' difference as a
    // random walk (√n), which holds for short missions; over the dives' long legs the
    // heading's rounding has a systematic part (linear in n), and near a roll of π/2 the
    // Euler-rate conversion (÷ cos) amplifies it. The dives and steep turns are there for
    // the filters.
    #[test]
    fn sim_ref_agrees_with_sim_lisp_on_generated_trajectories(trajectory in gentle(), case in cases()) {
        let case = Case { trajectory, ..case };
        let current = Current { north: format!("{:?}", case.current.0), east: format!("{:?}", case.current.1) };
        let a = sim_lisp(&case.trajectory, &current, ThesisNoise::None, 0).unwrap();
        let b = sim_ref(&case.trajectory, &current, &Default::default(), sans_reference::simulator::Clock::LispSingleSum).unwrap();
        prop_assert_eq!(a.records.len(), b.records.len());
        common::assert_missions_agree(&a, &b).map_err(TestCaseError::fail)?;
    }
}

/// The distribution of observed/tolerance (each comparison's `worst_ratio`) over the
/// generated cases, by pair: every correct pair agrees, and the long run's figures go into
/// TOLERANCES.md (`SANS_PROPTEST_CASES=1000 cargo test --release --test it --
/// properties::observed_over_tolerance --nocapture`).
#[test]
fn observed_over_tolerance_on_generated_missions() {
    let mut runner = TestRunner::new(Config {
        rng_seed: seed(),
        ..Config::default()
    });
    let mut ratios: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    let (mut free, mut undecidable) = (0, 0);
    for _ in 0..case_count() {
        let case = cases().new_tree(&mut runner).unwrap().current();
        free += (case.gains.0 == 0.0 && case.gains.1 == 0.0) as usize;
        for r in comparisons(&case, None) {
            assert!(
                !r.disagrees(),
                "{} vs {} on {case:?}: {:?}",
                r.a,
                r.b,
                r.outcome
            );
            undecidable += r.undecidable() as usize;
            assert!(r.measured, "{} vs {}: decided by its shadow", r.a, r.b);
            ratios.entry(r.a.clone()).or_default().push(r.worst_ratio);
        }
    }
    eprintln!(
        "{} cases, {free} with K1 = K2 = 0, {undecidable} comparisons undecidable from some record; observed/tolerance by pair (median, 99 %, max):",
        case_count()
    );
    for (pair, mut v) in ratios {
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
        eprintln!("  {pair}: {:.3} {:.3} {:.3}", q(0.5), q(0.99), q(1.0));
    }
    assert!(free > 0, "the cases include K1 = K2 = 0");
}

#[test]
fn the_properties_reject_every_wrong_filter() {
    // The same property, with each negative control in place of the reference: proptest
    // must find a failing mission for every one.
    for control in CONTROLS {
        let mut runner = TestRunner::new(Config {
            cases: 64,
            rng_seed: seed(),
            failure_persistence: None,
            // Whether a failing mission is found is the question; the smallest one is not.
            max_shrink_iters: 0,
            ..Config::default()
        });
        let result = runner.run(&cases(), |case| agreements(&case, Some(control)));
        assert!(result.is_err(), "{control:?} passed the properties");
    }
}

#[test]
fn the_generated_cases_reach_the_hard_parts() {
    // From the gate's seed: long submerged legs, both inclination paths (L8 stops the LISP,
    // C8 skips a record of the C++), and a rate-bias gain.
    let mut runner = TestRunner::new(Config {
        rng_seed: seed(),
        ..Config::default()
    });
    let (mut long_leg, mut lisp_stopped, mut cpp_skipped, mut kb) = (0, 0, 0, 0);
    for _ in 0..64 {
        let case = cases().new_tree(&mut runner).unwrap().current();
        let mission = mission(&case);
        if let Some((start, end)) = sans_oracle::judge::negative::first_leg(&mission) {
            let seconds = mission.records[end.min(mission.records.len() - 1)].time()
                - mission.records[start].time();
            long_leg += (seconds >= 60.0) as usize;
        }
        let lisp = lookup("lisp-new")
            .unwrap()
            .run(&mission, &gains(&case, "lisp-new"), RunOptions::default())
            .unwrap();
        lisp_stopped += lisp.failure.is_some() as usize;
        let cpp = lookup("cpp-new")
            .unwrap()
            .run(&mission, &gains(&case, "cpp-new"), RunOptions::default())
            .unwrap();
        cpp_skipped +=
            cpp.states
                .rows
                .iter()
                .any(|r| r.step == sans_oracle::io::states::StepKind::Skipped) as usize;
        kb += (case.kb != 0.0) as usize;
    }
    eprintln!("of 64 cases: {long_leg} with a leg ≥ 60 s, {lisp_stopped} stop the LISP (L8), {cpp_skipped} skip a C++ record (C8), {kb} with kb ≠ 0");
    assert!(long_leg >= 8 && lisp_stopped >= 2 && cpp_skipped >= 2 && kb >= 8);
}
