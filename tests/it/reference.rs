//! The reference: each structural switch shows its effect in isolation, and sim-ref agrees
//! with sim-lisp on the thesis trajectory.

use crate::common;

use approx::assert_abs_diff_eq;
use common::assert_missions_agree;
use sans_oracle::implementations::{Implementation, Reference, RunOptions};
use sans_oracle::io::gains::GainOverrides;
use sans_oracle::io::mission::{field, read_mission, Mission, MissionRecord};
use sans_oracle::io::segments::thesis_trajectory;
use sans_oracle::io::simulate::{sim_lisp, sim_ref, Current, ThesisNoise};
use sans_oracle::io::states::{column, StepKind};
use sans_reference::filter::{
    AttitudeForTranslation, GpsRecord, HeadingInnovation, Inclination, PositionIntegration,
    RateScaling, Start,
};
use sans_reference::{Profile, Variant};

fn thesis() -> Mission {
    read_mission(&common::fixture_dir().join("thesis/calm-noisy/mission.dat")).unwrap()
}

fn run(r: &Reference, m: &Mission) -> sans_oracle::implementations::Run {
    r.run(m, &GainOverrides::default(), RunOptions::default())
        .unwrap()
}

/// The first row at which two runs differ in any value or step.
fn first_difference(
    a: &sans_oracle::implementations::Run,
    b: &sans_oracle::implementations::Run,
) -> Option<usize> {
    a.states
        .rows
        .iter()
        .zip(&b.states.rows)
        .position(|(x, y)| x != y)
}

/// The C++ profile with one switch changed.
fn flipped(change: impl Fn(&mut sans_reference::Semantics)) -> Reference {
    let mut r = Reference::new(Variant::New, Profile::Cpp);
    change(&mut r.semantics);
    r
}

#[test]
fn each_switch_changes_the_run_where_its_quirk_acts() {
    let m = thesis();
    let base = run(&Reference::new(Variant::New, Profile::Cpp), &m);
    let first_fix = m.records.iter().skip(1).position(|r| r.gps_fix()).unwrap() + 1;
    let first_rates = m
        .records
        .iter()
        .position(|r| r.wide[field::P] != 0.0 || r.wide[field::Q] != 0.0 || r.wide[field::R] != 0.0)
        .unwrap();

    // start: the first record is integrated instead of only setting up.
    let r = run(&flipped(|s| s.start = Start::ZeroState), &m);
    assert_eq!(first_difference(&base, &r), Some(0));
    assert_eq!(r.states.rows[0].step, StepKind::Integrated);

    // gps_record: identical until the first fix record, which is integrated too.
    let r = run(
        &flipped(|s| s.gps_record = GpsRecord::IntegrateThenReset),
        &m,
    );
    assert_eq!(first_difference(&base, &r), Some(first_fix));
    assert_eq!(r.states.rows[first_fix].step, StepKind::IntegratedAndReset);

    // rate_scaling: identical until the rates are non-zero.
    let r = run(&flipped(|s| s.rate_scaling = RateScaling::None), &m);
    assert_eq!(
        first_difference(&base, &r),
        Some(first_rates.max(1)),
        "record 0 only sets up"
    );

    // attitude_for_translation and position_integration: from the first integrated record.
    let r = run(
        &flipped(|s| s.attitude_for_translation = AttitudeForTranslation::Previous),
        &m,
    );
    assert_eq!(first_difference(&base, &r), Some(1));
    let r = run(
        &flipped(|s| s.position_integration = PositionIntegration::PreviousVelocity),
        &m,
    );
    assert_eq!(first_difference(&base, &r), Some(1));
    assert_eq!(
        r.states.rows[1].values[column::NORTH],
        Some(0.0),
        "explicit Euler: record 1 moves with the set-up velocity, at rest 0"
    );

    // inclination: no effect until a record's roll tilt leaves ±1, then skip / fail / clamp.
    let mut steep = m.clone();
    let mut wide = steep.records[500].wide;
    wide[field::AY] = 40.0;
    steep.records[500] = MissionRecord::from_wide(wide);
    assert_eq!(
        first_difference(
            &base,
            &run(&flipped(|s| s.inclination = Inclination::Clamp), &m)
        ),
        None
    );
    let skip = run(&flipped(|_| {}), &steep);
    assert_eq!(skip.states.rows[500].step, StepKind::Skipped);
    let fail = run(&flipped(|s| s.inclination = Inclination::Fail), &steep);
    assert_eq!(fail.failure.as_ref().map(|f| f.index), Some(500));
    let clamp = run(&flipped(|s| s.inclination = Inclination::Clamp), &steep);
    assert_eq!(clamp.states.rows[500].step, StepKind::Integrated);
    assert_eq!(first_difference(&skip, &clamp), Some(500));

    // heading_innovation: no effect on the thesis mission, a 2π compass step is ignored when
    // wrapped.
    assert_eq!(
        first_difference(
            &base,
            &run(
                &flipped(|s| s.heading_innovation = HeadingInnovation::Wrapped),
                &m
            )
        ),
        None
    );
    let mut jump = m.clone();
    for r in &mut jump.records[1000..] {
        let mut wide = r.wide;
        wide[field::HEADING] += std::f64::consts::TAU;
        *r = MissionRecord::from_wide(wide);
    }
    let raw = run(&flipped(|_| {}), &jump);
    let wrapped = run(
        &flipped(|s| s.heading_innovation = HeadingInnovation::Wrapped),
        &jump,
    );
    let heading = |r: &sans_oracle::implementations::Run| {
        r.states.rows[1100].values[column::HEADING].unwrap()
    };
    assert_abs_diff_eq!(
        heading(&raw) - heading(&base),
        std::f64::consts::TAU,
        epsilon = 0.05
    );
    assert_abs_diff_eq!(heading(&wrapped), heading(&base), epsilon = 1e-9);

    // variant: the current moves from the position rate to the velocity reference.
    let old = run(&Reference::new(Variant::Original, Profile::Cpp), &m);
    assert_eq!(
        first_difference(&base, &old),
        Some(first_fix + 1),
        "identical until a current is estimated"
    );
}

#[test]
fn sim_ref_agrees_with_sim_lisp_on_the_thesis_trajectory() {
    let t = thesis_trajectory();
    let lisp = sim_lisp(&t, &Current::thesis_calm(), ThesisNoise::None, 0).unwrap();
    let reference = sim_ref(
        &t,
        &Current::thesis_calm(),
        &Default::default(),
        sans_reference::simulator::Clock::LispSingleSum,
    )
    .unwrap();
    assert_eq!(lisp.records.len(), reference.records.len());
    assert_missions_agree(&lisp, &reference).unwrap();
    // With its own exact clock the GPS tagging follows whole seconds instead (no fix at
    // 3.0999992 but one at 3.0) and the rest stays within the same tolerance.
    let exact = sim_ref(
        &t,
        &Current::thesis_calm(),
        &Default::default(),
        sans_reference::simulator::Clock::Exact,
    )
    .unwrap();
    assert!(exact.records[30].gps_fix() && !exact.records[31].gps_fix());
    assert!(!lisp.records[30].gps_fix() && lisp.records[31].gps_fix());
}

#[test]
fn sim_ref_sensor_models_are_seeded_and_bounded() {
    use sans_reference::noise::{GpsModel, NoiseModel, SensorNoise};
    let t = thesis_trajectory();
    let clean = sim_ref(
        &t,
        &Current::thesis_calm(),
        &NoiseModel::default(),
        sans_reference::simulator::Clock::Exact,
    )
    .unwrap();
    let model = NoiseModel {
        seed: 5,
        water_speed: SensorNoise {
            bias: 0.1,
            gaussian: 0.02,
            ..Default::default()
        },
        gps: GpsModel {
            interval: 2.0,
            dropout: 0.5,
            north: SensorNoise {
                gaussian: 1.0,
                ..Default::default()
            },
            ..Default::default()
        },
        ..NoiseModel::thesis(5)
    };
    let a = sim_ref(
        &t,
        &Current::thesis_calm(),
        &model,
        sans_reference::simulator::Clock::Exact,
    )
    .unwrap();
    let b = sim_ref(
        &t,
        &Current::thesis_calm(),
        &model,
        sans_reference::simulator::Clock::Exact,
    )
    .unwrap();
    assert_eq!(a, b, "reproducible");
    let fixes = |m: &Mission| m.records.iter().filter(|r| r.gps_fix()).count();
    assert!(
        fixes(&a) < fixes(&clean) / 2 + 10,
        "interval 2 s and 50 % dropouts: {} vs {}",
        fixes(&a),
        fixes(&clean)
    );
    let mean_speed_error: f64 = a
        .records
        .iter()
        .zip(&clean.records)
        .map(|(x, y)| x.wide[field::WATER_SPEED] - y.wide[field::WATER_SPEED])
        .sum::<f64>()
        / a.records.len() as f64;
    assert_abs_diff_eq!(mean_speed_error, 0.1, epsilon = 0.01);
    for (x, y) in a.records.iter().zip(&clean.records) {
        assert_abs_diff_eq!(x.wide[field::AX], y.wide[field::AX], epsilon = 0.3);
        if !x.gps_fix() {
            assert_eq!(
                x.wide[field::NORTH],
                y.wide[field::NORTH],
                "truth off the fixes"
            );
        }
    }
}

/// The C++ class's narrow arithmetic — the reference in `f64` with its matrices, their
/// products and its gains rounded to `f32` (`Factors::Single`, what the shadow measures the
/// C++ pairs' rounding with) — is the C++ port's, on every fixture under its defaults and
/// every gain set: every `f32` factor rounded as the C++ rounds it, so the two differ only
/// by the `f64` state's own rounding (its sums associate differently: up to 8.7·10⁻¹⁴
/// relative today), never by one `f32` rounding (6·10⁻⁸) — the tolerance of a C++ pair is
/// tied to the C++.
#[test]
fn the_float_factor_reference_rounds_every_factor_as_the_cpp_port() {
    /// A thousandth of an `f32` rounding, a thousand times the largest difference seen.
    const DOUBLE_ONLY: f64 = 1e-10;
    let mut worst: f64 = 0.0;
    use sans_oracle::io::states::Precision;
    use sans_oracle::registry::must_agree_pairs;
    use sans_oracle::tolerance_class::ToleranceClass;
    let cpp: Vec<_> = must_agree_pairs()
        .into_iter()
        .filter(|(_, _, class)| *class == ToleranceClass::DoubleWithFloatMatrices)
        .collect();
    assert!(!cpp.is_empty(), "the registry has C++ pairs");
    for (path, manifest) in common::fixtures() {
        let mission = common::mission_of(&path, &manifest);
        let sets = std::iter::once(String::new()).chain(manifest.gains.iter().map(|g| g.text()));
        for gains in sets {
            for (port, reference, _) in &cpp {
                let r = sans_oracle::registry::reference(reference).unwrap();
                let narrow = Reference {
                    precision: Precision::Double,
                    factors: sans_reference::Factors::Single,
                    ..r
                };
                let overrides = GainOverrides::parse(&gains).unwrap();
                let wide = narrow
                    .run(&mission, &overrides, RunOptions::default())
                    .unwrap();
                let ported = common::run(port, &mission, &gains);
                let at = format!("{}: {port} at `{gains}`", manifest.name);
                assert_eq!(wide.states.rows.len(), ported.states.rows.len(), "{at}");
                for (k, (n, p)) in wide.states.rows.iter().zip(&ported.states.rows).enumerate() {
                    assert_eq!(n.step, p.step, "{at}: row {k}");
                    for c in 1..n.values.len() {
                        if let (Some(x), Some(y)) = (n.values[c], p.values[c]) {
                            let relative = (x - y).abs() / x.abs().max(1.0);
                            worst = worst.max(relative);
                            assert!(
                                relative <= DOUBLE_ONLY,
                                "{at}: row {k} column {c}: {x} vs {y}, relative {relative:e}"
                            );
                        }
                    }
                }
            }
        }
    }
    eprintln!(
        "largest relative difference of the float-factor reference and the C++ ports: {worst:e}"
    );
}
