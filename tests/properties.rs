//! Property tests: generated missions (trajectory segments, currents, noise seeds, gains) on
//! which every agreement the suite claims must hold. Failing cases shrink to a minimal mission
//! and are kept in `proptest-regressions/`.

mod common;

use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence, RngSeed, TestRunner};
use sans_oracle::compare::{compare_runs, context};
use sans_oracle::gains::Gains;
use sans_oracle::implementations::{lookup, Implementation, RunOptions};
use sans_oracle::mission::Mission;
use sans_oracle::negative::{Control, Wrong, CONTROLS};
use sans_oracle::segments::TrajectorySegment;
use sans_oracle::simulate::{sim_lisp, sim_ref, Current, ThesisNoise};
use sans_oracle::tolerance::MUST_AGREE;

/// A generated case: what the mission is made of and the gains the filters use.
#[derive(Debug, Clone)]
pub struct Case {
    pub trajectory: Vec<TrajectorySegment>,
    pub current: (f32, f32),
    pub noise: Option<u64>,
    pub gains: (f32, f32, f32, f32),
    /// The LISP rate-bias gain (the C++ has none): 0 as in the thesis, or up to .3.
    pub kb: f32,
}

fn segment(time: f64, speed: Option<f64>, heading_rate: f64, depth: f64, roll_rate: f64) -> TrajectorySegment {
    let s = |x: f64| x as f32;
    TrajectorySegment {
        time,
        speed,
        heading_rate,
        depth,
        roll_rate,
        single: sans_port::perfect_autopilot::Segment { time: s(time), speed: speed.map(s), heading_rate: s(heading_rate), depth: s(depth), roll_rate: s(roll_rate) },
    }
}

/// Physically sensible missions built directly: 2–5 segments of 2–15 s, 1–4 ft/s, gentle
/// turns and rolls, 0–1 ft depth, a surfaced start so that GPS fixes happen.
pub fn cases() -> impl Strategy<Value = Case> {
    let command = (1u32..=8, 10u32..=40, -15i32..=15, 0u32..=10, -5i32..=5);
    (
        prop::collection::vec(command, 2..=5),
        (-20i32..=20, -20i32..=20),
        prop::option::of(0u64..1000),
        (2u32..=15, 2u32..=15, 2u32..=10, 1u32..=10),
        prop_oneof![Just(0u32), 1u32..=3],
    )
        .prop_map(|(commands, (cn, ce), noise, (k1, k2, k3, k4), kb)| {
            // Decimals chosen on a grid so that both readers see short literals.
            let mut t = 0.0;
            let mut trajectory = vec![];
            for (k, (duration, speed, heading_rate, depth, roll_rate)) in commands.into_iter().enumerate() {
                let depth = if k == 0 { 0.0 } else { depth as f64 / 10.0 };
                trajectory.push(segment(t, Some(speed as f64 / 10.0), heading_rate as f64 / 100.0, depth, roll_rate as f64 / 100.0));
                t += duration as f64 * 2.0;
            }
            trajectory.push(segment(t, None, 0.0, 0.0, 0.0));
            Case {
                trajectory,
                current: (cn as f32 / 10.0, ce as f32 / 10.0),
                noise,
                gains: (k1 as f32 / 10.0, k2 as f32 / 10.0, k3 as f32 / 10.0, k4 as f32 / 10.0),
                kb: kb as f32 / 10.0,
            }
        })
}

pub fn mission(case: &Case) -> Mission {
    let current = Current { north: format!("{:?}", case.current.0), east: format!("{:?}", case.current.1) };
    let noise = if case.noise.is_some() { ThesisNoise::Thesis } else { ThesisNoise::None };
    sim_lisp(&case.trajectory, &current, noise, case.noise.unwrap_or(0)).unwrap()
}

/// The case's gains as `port` takes them: `kb` only where the filter has one (the LISP).
pub fn gains(case: &Case, port: &str) -> Gains {
    let (k1, k2, k3, k4) = case.gains;
    let kb = if port.starts_with("lisp") { format!(",kb={:?}", case.kb) } else { String::new() };
    Gains::parse(&format!("k1={k1:?},k2={k2:?},k3={k3:?},k4={k4:?}{kb}")).unwrap()
}

/// Every must-agree pair agrees on the case; `substitute` replaces the reference side of each
/// pair (for the negative controls).
pub fn agreements(case: &Case, substitute: Option<Control>) -> Result<(), TestCaseError> {
    let mission = mission(case);
    for (port, reference, class) in MUST_AGREE {
        let gains = gains(case, port);
        let ctx = context(&gains);
        let a = lookup(port).unwrap().run(&mission, &gains, RunOptions::default()).unwrap();
        let implementation: Box<dyn Implementation> = match substitute {
            None => lookup(reference).unwrap(),
            Some(control) => {
                let r = sans_oracle::implementations::Reference::parse(reference).unwrap();
                Box::new(Wrong::new(control, r.variant, r.profile))
            }
        };
        let b = implementation.run(&mission, &gains, RunOptions::default()).unwrap();
        let r = compare_runs(port, &a, reference, &b, class, ctx, &mission);
        prop_assert!(r.agrees(), "{port} vs {}: {:?}", implementation.id(), r.outcome);
    }
    Ok(())
}

/// The gate is deterministic: a fixed seed unless `SANS_PROPTEST_SEED` asks for another
/// (`SANS_PROPTEST_SEED=random` explores afresh).
fn seed() -> RngSeed {
    match std::env::var("SANS_PROPTEST_SEED").as_deref() {
        Ok("random") => RngSeed::Random,
        Ok(s) => RngSeed::Fixed(s.parse().expect("SANS_PROPTEST_SEED: an integer or `random`")),
        Err(_) => RngSeed::Fixed(1996),
    }
}

proptest! {
    #![proptest_config(Config {
        cases: 64,
        rng_seed: seed(),
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct("proptest-regressions/properties.txt"))),
        ..Config::default()
    })]

    #[test]
    fn ports_agree_with_the_reference_on_generated_missions(case in cases()) {
        agreements(&case, None)?;
    }

    #[test]
    fn sim_ref_agrees_with_sim_lisp_on_generated_trajectories(case in cases()) {
        let current = Current { north: format!("{:?}", case.current.0), east: format!("{:?}", case.current.1) };
        let a = sim_lisp(&case.trajectory, &current, ThesisNoise::None, 0).unwrap();
        let b = sim_ref(&case.trajectory, &current, &Default::default(), sans_reference::simulator::Clock::LispSingleSum).unwrap();
        prop_assert_eq!(a.records.len(), b.records.len());
        common::assert_missions_agree(&a, &b).map_err(TestCaseError::fail)?;
    }
}

#[test]
fn the_properties_reject_every_wrong_filter() {
    // The same property, with each negative control in place of the reference: proptest
    // must find a failing mission for every one.
    for control in CONTROLS {
        let mut runner = TestRunner::new(Config { cases: 64, rng_seed: seed(), failure_persistence: None, ..Config::default() });
        let result = runner.run(&cases(), |case| agreements(&case, Some(control)));
        assert!(result.is_err(), "{control:?} passed the properties");
    }
}
