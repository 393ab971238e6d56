use super::*;
use approx::assert_relative_eq;

const E: f64 = f32::EPSILON as f64 / 2.0;

fn context() -> Feedback {
    Feedback { k1: 0.6, k2: 0.6, k3: 0.5, k4: 0.7, kb: 0.0, variant: Some(Variant::New) }
}

fn row(time: f64, step: StepKind) -> StateRow {
    let mut values = [Some(0.0); 15];
    values[column::TIME] = Some(time);
    StateRow { values, step }
}

fn level(time: f64) -> MissionRecord {
    let mut wide = [0.0; 16];
    wide[field::TIME] = time;
    wide[field::AZ] = -GRAVITY;
    MissionRecord::from_wide(wide)
}

#[test]
fn the_classes_epsilons() {
    assert_eq!(ToleranceClass::Single.epsilon(), E);
    assert_eq!(ToleranceClass::Single.state_epsilon(), E);
    assert_eq!(ToleranceClass::DoubleWithFloatMatrices.epsilon(), E);
    assert_eq!(ToleranceClass::DoubleWithFloatMatrices.state_epsilon(), f64::EPSILON / 2.0);
    assert_eq!(ToleranceClass::Double.epsilon(), f64::EPSILON / 2.0);
}

#[test]
fn a_feedback_gain_forgets_and_a_source_adds() {
    let mut e = Decaying(1.0);
    assert_relative_eq!(e.step(0.5, 0.1, 2.0), 0.95 + 2.0);
    // K·Δt beyond 1 still shrinks by |1 − KΔt|; beyond 2 it grows, as the filter would.
    assert_relative_eq!(Decaying(1.0).step(15.0, 0.1, 0.0), 0.5);
    assert_relative_eq!(Decaying(1.0).step(0.0, 0.1, 0.0), 1.0);
}

#[test]
fn the_current_enters_where_each_variant_has_it() {
    // A current error of 2: new, Δt·c into the position; original, K3·Δt·c into the velocity.
    for (variant, v, p) in [(Variant::New, 0.95, 0.1 + 0.2), (Variant::Original, 0.95 + 0.1, 0.1)] {
        let mut h = Horizontal::new(variant);
        h.push([1.0, 0.0, 2.0]);
        h.integrate(0.1, 0.5, 0.0, 0.0);
        assert_relative_eq!(h.generators()[0][V], v);
        assert_relative_eq!(h.generators()[0][P], p);
        assert_relative_eq!(h.generators()[0][C], 2.0, epsilon = 0.0);
    }
}

#[test]
fn a_fix_with_no_time_since_the_last_moves_no_current() {
    let mut h = Horizontal::new(Variant::New);
    h.push([0.0, 1.0, 0.5]);
    h.fix(0.7, 0.0, 0.0);
    assert_eq!(
        h.generators()[0],
        [0.0, 0.0, 0.5],
        "K4/0 is not applied: the current keeps its error"
    );
}

#[test]
fn the_describe_text_names_the_class_and_its_epsilon() {
    assert_eq!(ToleranceClass::Single.describe(), "single vs single (ε = 2^-24)");
    assert_eq!(
        ToleranceClass::DoubleWithFloatMatrices.describe(),
        "double vs C++ float matrices (ε = 2^-24)"
    );
    assert_eq!(ToleranceClass::Double.describe(), "double vs double (ε = 2^-53)");
}

#[test]
fn a_fix_takes_k4_over_the_interval_of_the_position_error_into_the_current() {
    let mut h = Horizontal::new(Variant::New);
    h.integrate(0.1, 0.5, 1.0, 0.0);
    h.integrate(0.1, 0.5, 2.0, 0.5);
    // Exact bound between fixes: v = 0.95·1 + 2, p = 0.1·1 + 0.5.
    assert_relative_eq!(h.leg_bound()[0], 2.95);
    assert_relative_eq!(h.leg_bound()[1], 0.6);
    assert_eq!(h.bound(), [2.95, 0.6, 0.0]);
    h.fix(0.7, 2.0, 0.25);
    // The first source: (0.95, 0.1) → c = −0.7/2·0.1; the second (2, 0.5) → −0.7/2·0.5.
    let mut g = h.generators().to_vec();
    g.sort_by(|x, y| x[V].total_cmp(&y[V]));
    assert_eq!(g.len(), 3);
    assert_relative_eq!(g[0][C], 0.25);
    assert_relative_eq!(g[1][V], 0.95);
    assert_relative_eq!(g[1][C], -0.035);
    assert_relative_eq!(g[2][V], 2.0);
    assert_relative_eq!(g[2][C], -0.175);
    assert!(g.iter().all(|g| g[P] == 0.0));
    assert_eq!(h.leg_bound(), [0.0; 2]);
    // A second fix one second later cancels part of the current's own error: c − 0.7·c.
    let mut h = Horizontal::new(Variant::New);
    h.push([0.0, 0.0, 1.0]);
    for _ in 0..10 {
        h.integrate(0.1, 0.5, 0.0, 0.0);
    }
    h.fix(0.7, 1.0, 0.0);
    assert_relative_eq!(h.bound()[C], 0.3, epsilon = 1e-12);
}

#[test]
fn reduction_keeps_the_largest_and_boxes_the_rest() {
    let mut g =
        vec![[4.0, 0.0, 0.0], [0.0, -1.0, 1.0], [1.0, 0.0, -2.0], [0.5, 0.5, 0.0], [0.0, 0.0, 9.0]];
    reduce(&mut g, 4);
    assert_eq!(g, vec![[0.0, 0.0, 9.0], [5.5, 0.0, 0.0], [0.0, 1.5, 0.0], [0.0, 0.0, 3.0]]);
    let mut few = vec![[1.0, 2.0, 3.0]];
    reduce(&mut few, 4);
    assert_eq!(few, vec![[1.0, 2.0, 3.0]]);
    // A limit of 6 keeps the 3 largest; the boxed ones have no position part, so the hull
    // adds two axis generators, not a zero third.
    let mut g: Vec<Generator> =
        (1..=8).map(|k| [k as f64, 0.0, if k % 2 == 0 { 0.5 } else { 0.0 }]).collect();
    reduce(&mut g, 6);
    assert_eq!(
        g,
        vec![[8.0, 0.0, 0.5], [7.0, 0.0, 0.0], [6.0, 0.0, 0.5], [15.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    );
}

#[test]
fn one_level_step_from_rest_term_by_term() {
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    let tol = t.next_linear(&row(0.1, StepKind::Integrated), &level(0.1));
    let s = STEP_FACTOR * E;
    // Roll and pitch: the increment's rounding, Δt·K1·π/2 (no rates, level).
    let tilt = s * 0.1 * 0.6 * std::f64::consts::FRAC_PI_2;
    assert_relative_eq!(tol[column::ROLL].unwrap(), tilt);
    assert_relative_eq!(tol[column::PITCH].unwrap(), tilt);
    assert_eq!(tol[column::HEADING], Some(0.0));
    // Velocity: its own rounding (|v| ≥ 1) and the increment's, Δt·(g + K3·(W + |v|)).
    let rho_v = s * 1.0 + s * 0.1 * (GRAVITY + 0.5 * 1.0);
    assert_relative_eq!(tol[column::V_NORTH].unwrap(), rho_v);
    assert_relative_eq!(tol[column::V_EAST].unwrap(), rho_v);
    // Position: Δt·ρ_v (either integration order) and one ulp of the sum.
    assert_relative_eq!(tol[column::NORTH].unwrap(), 0.1 * rho_v + 2.0 * E);
    assert_eq!(tol[column::CURRENT_NORTH], Some(0.0));
    let vertical = s * (GRAVITY * 0.1 + 1.0);
    assert_relative_eq!(tol[column::V_DOWN].unwrap(), vertical);
    assert_relative_eq!(tol[column::DEPTH].unwrap(), 2.0 * E + 0.1 * vertical);
    assert_relative_eq!(tol[column::BIAS_P].unwrap(), s);
    assert_eq!(tol[column::TIME], None);
    // `next` is the same bound with the floor, 16·ε·max(1, |x|) (every value here is 0).
    let floored = Tolerances::new(ToleranceClass::Single, context())
        .next(&row(0.1, StepKind::Integrated), &level(0.1));
    let floor = FLOOR_FACTOR * E;
    assert_relative_eq!(floored[column::ROLL].unwrap(), tilt.max(floor));
    assert_relative_eq!(floored[column::HEADING].unwrap(), floor);
    assert_relative_eq!(floored[column::NORTH].unwrap(), (0.1 * rho_v + 2.0 * E).max(floor));
}

/// Banked to a roll argument of 0.999 (ÿ = 0.999·g, level pitch): the roll and pitch sources
/// add the argument's rounding through `asin`'s slope, `S·ε·Δt·K1·0.999/√(1 − 0.999²)`
/// (22.3); the slope is capped at the threshold's width from ±1 (`asin_slope`).
#[test]
fn a_tilt_argument_near_one_adds_its_rounding_through_the_slope_of_asin() {
    let mut banked = level(0.1);
    banked.wide[crate::io::mission::field::AY] = 0.999 * GRAVITY;
    let banked = MissionRecord::from_wide(banked.wide);
    let tol = Tolerances::new(ToleranceClass::Single, context())
        .next_linear(&row(0.1, StepKind::Integrated), &banked);
    let s = STEP_FACTOR * E;
    let slope = 0.999 / (1.0f64 - 0.999 * 0.999).sqrt();
    let tilt = s * 0.1 * 0.6 * (std::f64::consts::FRAC_PI_2 + slope);
    assert_relative_eq!(tol[column::ROLL].unwrap(), tilt, max_relative = 1e-12);
    assert_relative_eq!(asin_slope(&row(0.1, StepKind::Integrated), &banked), slope);
    let mut at_one = banked.wide;
    at_one[crate::io::mission::field::AY] = GRAVITY * 1.5;
    let cap = 1.0 / (2.0 * THRESHOLD_WIDTH).sqrt();
    let at_one = MissionRecord::from_wide(at_one);
    assert_relative_eq!(asin_slope(&row(0.1, StepKind::Integrated), &at_one), cap);
    assert_eq!(asin_slope(&row(0.1, StepKind::Integrated), &level(0.1)), 0.0);
}

/// A distance row of the shadow with `value` in the given columns, 0 in the others.
fn distance(entries: &[(usize, f64)]) -> [Option<f64>; 15] {
    let mut d = [Some(0.0); 15];
    d[column::TIME] = None;
    for &(c, v) in entries {
        d[c] = Some(v);
    }
    d
}

#[test]
fn the_decision_is_the_floor_the_bound_or_the_shadow_envelope_by_hand() {
    let factor = shadow_factor(ToleranceClass::Single);
    assert_eq!(factor, 6.0);
    let mut t = Tolerances::new(ToleranceClass::Single, context()).measured();
    let mut linear = Tolerances::new(ToleranceClass::Single, context());
    let mut r = row(0.1, StepKind::Integrated);
    r.values[column::NORTH] = Some(1000.0);
    let d = distance(&[(column::NORTH, 1e-6), (column::EAST, 3e-6), (column::V_NORTH, 1.0)]);
    let tol = t.next_measured(&r, &level(0.1), Some(&d));
    let bound = linear.next_linear(&r, &level(0.1));
    // North: its group's envelope (north and east share the larger, 3e-6) times 6 is below
    // its floor, 16·ε·1000 = 9.5e-4: the floor decides.
    let floor_north = FLOOR_FACTOR * E * 1000.0;
    assert_relative_eq!(tol[column::NORTH].unwrap(), floor_north);
    assert_relative_eq!(
        tol[column::EAST].unwrap(),
        (factor * 3e-6).min(bound[column::EAST].unwrap()).max(FLOOR_FACTOR * E)
    );
    // A distance beyond the bound: the bound decides (it is the documented upper bound).
    assert_relative_eq!(tol[column::V_NORTH].unwrap(), bound[column::V_NORTH].unwrap());
    // Heading: no distance, no bound: the floor.
    assert_relative_eq!(tol[column::HEADING].unwrap(), FLOOR_FACTOR * E);
    // The envelope is a running maximum: a smaller distance on the next row keeps it.
    let next = t.next_measured(
        &row(0.2, StepKind::Integrated),
        &level(0.2),
        Some(&distance(&[(column::EAST, 1e-7)])),
    );
    let bound = linear.next_linear(&row(0.2, StepKind::Integrated), &level(0.2));
    assert_relative_eq!(
        next[column::EAST].unwrap(),
        (factor * 3e-6).min(bound[column::EAST].unwrap()).max(FLOOR_FACTOR * E)
    );
    // A row the shadow did not reach ends it: from there the bound (with the floor) decides.
    let after = t.next_measured(&row(0.3, StepKind::Integrated), &level(0.3), None);
    let bound = linear.next_linear(&row(0.3, StepKind::Integrated), &level(0.3));
    assert_relative_eq!(
        after[column::V_NORTH].unwrap(),
        bound[column::V_NORTH].unwrap().max(FLOOR_FACTOR * E)
    );
    let again = t.next_measured(&row(0.4, StepKind::Integrated), &level(0.4), Some(&d));
    assert!(
        again[column::V_NORTH].unwrap() > FLOOR_FACTOR * E && t.envelope.is_none(),
        "the shadow does not come back"
    );
}

#[test]
fn the_depth_may_carry_the_vertical_velocity_envelope_integrated_since_the_fix() {
    // C++ class: v_down differs by 1e-6 on the first row; 0.1 s steps. The depth's own
    // distance is 0, but after two steps it may carry 6·(0.1·1e-6 + 0.1·1e-6), until the
    // fix resets both.
    let class = ToleranceClass::DoubleWithFloatMatrices;
    let factor = shadow_factor(class);
    let mut t = Tolerances::new(class, context()).measured();
    t.next_measured(&row(0.0, StepKind::SetUp), &level(0.0), Some(&distance(&[])));
    let d = distance(&[(column::V_DOWN, 1e-6)]);
    let first = t.next_measured(&row(0.1, StepKind::Integrated), &level(0.1), Some(&d));
    assert_relative_eq!(t.vertical_sum, 0.1 * 1e-6, max_relative = 1e-12);
    let second =
        t.next_measured(&row(0.2, StepKind::Integrated), &level(0.2), Some(&distance(&[])));
    assert_relative_eq!(t.vertical_sum, 0.2 * 1e-6, max_relative = 1e-12);
    assert!(second[column::DEPTH].unwrap() >= first[column::DEPTH].unwrap());
    assert_relative_eq!(
        second[column::DEPTH].unwrap(),
        (factor * 0.2e-6).max(t.floor(column::DEPTH)),
        max_relative = 1e-12
    );
    t.next_measured(&row(1.0, StepKind::Reset), &level(1.0), Some(&distance(&[])));
    assert_eq!(t.vertical_sum, 0.0);
}

#[test]
fn the_floor_is_sixteen_epsilons_of_the_value_and_the_positions_walk() {
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    let mut r = row(0.1, StepKind::Integrated);
    r.values[column::NORTH] = Some(-1500.0);
    r.values[column::ROLL] = Some(0.5);
    for k in 1..=4 {
        r.values[column::TIME] = Some(0.1 * k as f64);
        t.next(&r, &level(0.1 * k as f64));
    }
    assert_relative_eq!(t.floor(column::ROLL), FLOOR_FACTOR * E, max_relative = 1e-12);
    // North: 16·ε·1500 against the walk 2·ε·1500·√(4 + 1): the larger.
    assert_relative_eq!(
        t.floor(column::NORTH),
        (FLOOR_FACTOR * E * 1500.0).max(2.0 * E * 1500.0 * 5f64.sqrt()),
        max_relative = 1e-12
    );
    assert_relative_eq!(t.floor(column::V_NORTH), FLOOR_FACTOR * E, max_relative = 1e-12);
}

#[test]
fn past_sixty_four_rows_without_a_fix_the_positions_walk_is_the_floor() {
    // 2·√(n + 1) passes 16 at n = 64: after 99 rows the walk, 2·ε·1500·√100 = 20·ε·1500,
    // is the north floor (east, at 0: 20·ε; a velocity has no walk); a fix starts it again,
    // and 16·ε·1500 is the floor once more.
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    let mut r = row(0.1, StepKind::Integrated);
    r.values[column::NORTH] = Some(-1500.0);
    for k in 1..=99 {
        r.values[column::TIME] = Some(0.1 * k as f64);
        t.next(&r, &level(0.1 * k as f64));
    }
    assert_relative_eq!(t.floor(column::NORTH), 20.0 * E * 1500.0, max_relative = 1e-12);
    assert_relative_eq!(t.floor(column::EAST), 20.0 * E, max_relative = 1e-12);
    assert_relative_eq!(t.floor(column::V_NORTH), FLOOR_FACTOR * E, max_relative = 1e-12);
    r.step = StepKind::Reset;
    t.next(&r, &level(10.0));
    assert_relative_eq!(t.floor(column::NORTH), FLOOR_FACTOR * E * 1500.0, max_relative = 1e-12);
}

#[test]
fn the_widest_tolerance_says_where_it_was() {
    // East is 1000 ft out on the second row only: its floor, 16·ε·1000, is the widest
    // position tolerance from there on (the largest magnitude is kept), first reached there.
    let mut t = Tolerances::new(ToleranceClass::Single, context()).measured();
    for k in 1..=3 {
        let mut r = row(0.1 * k as f64, StepKind::Integrated);
        r.values[column::EAST] = Some(if k == 2 { 1000.0 } else { 0.0 });
        t.next_measured(&r, &level(0.1 * k as f64), Some(&distance(&[])));
    }
    let w = t.widest().position;
    assert_eq!((w.row, w.column), (1, "east"));
    assert_relative_eq!(w.time, 0.2);
    assert_relative_eq!(t.largest().position, FLOOR_FACTOR * E * 1000.0);
}

#[test]
fn the_vertical_walk_takes_its_step_from_the_mission() {
    // A 20 Hz recording: one step of 0.05 s, so half the thesis's g·Δt per step.
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    let tol = t.next_linear(&row(0.05, StepKind::Integrated), &level(0.05));
    assert_relative_eq!(tol[column::V_DOWN].unwrap(), STEP_FACTOR * E * (GRAVITY * 0.05 + 1.0));
    // After four steps the walk of g·Δt roundings has grown by √4, beside the drift the
    // attitude errors feed in.
    for k in 2..=4 {
        let tol =
            t.next_linear(&row(k as f64 * 0.05, StepKind::Integrated), &level(k as f64 * 0.05));
        if k == 4 {
            assert_relative_eq!(
                tol[column::V_DOWN].unwrap(),
                STEP_FACTOR * E * (GRAVITY * 0.05 * 2.0 + 1.0) + t.vertical_drift,
                max_relative = 1e-12
            );
        }
    }
}

#[test]
fn the_attitude_error_turns_gravity_into_the_velocity_on_the_next_step() {
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    let first = t.next_linear(&row(0.1, StepKind::Integrated), &level(0.1));
    let second = t.next_linear(&row(0.2, StepKind::Integrated), &level(0.2));
    let s = STEP_FACTOR * E;
    let rho_v = s * 1.0 + s * 0.1 * (GRAVITY + 0.5);
    let tilt = first[column::ROLL].unwrap();
    // v₂ = (1 − K3Δt)·v₁ + ρ_v + Δt·g·e_tilt(1).
    assert_relative_eq!(
        second[column::V_NORTH].unwrap(),
        0.95 * rho_v + rho_v + 0.1 * GRAVITY * tilt,
        max_relative = 1e-12
    );
    // The tilt forgets by 1 − K1Δt and takes its source again.
    assert_relative_eq!(second[column::ROLL].unwrap(), 0.94 * tilt + tilt, max_relative = 1e-12);
}

#[test]
fn the_fix_interval_is_the_time_since_the_last_fix() {
    // A position error of 1 ft at a fix one second after the last one (at 5 s) moves the
    // current by K4/1 s = 0.7 ft/s (and its rounding, far smaller); not K4/11 s.
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    t.last_fix = 5.0;
    t.horizontal[0].integrate(0.1, 0.5, 0.0, 1.0);
    let walk = t.position_walk(column::NORTH).max(t.position_walk(column::EAST));
    t.fix(6.0);
    // The current's own rounding: none of a zero current, one unit's of the increment, and
    // K4/I of the position's random walk.
    let rho_c = STEP_FACTOR * E * 1.0 + 0.7 / 1.0 * walk;
    assert_relative_eq!(t.horizontal[0].bound()[C], 0.7 + rho_c, max_relative = 1e-12);
    assert!(rho_c > 0.0);
    assert_eq!(t.last_fix, 6.0);
    // Two seconds and a current of 0.5 ft/s: K4/2 of the error and of the walk, and the
    // current's own rounding in the state and in the increment.
    let mut t = Tolerances::new(ToleranceClass::DoubleWithFloatMatrices, context());
    t.max[column::CURRENT_EAST] = 0.5;
    t.max[column::NORTH] = 30.0;
    t.rows_since_fix = 3;
    t.fix(2.0);
    // No position error this time: the current's bound is its own rounding alone, where
    // K4/I = 0.35 of the walk shows (K4 = 0.7 would not be K4/I).
    let walk = 2.0 * (f64::EPSILON / 2.0) * 30.0 * 2.0;
    let rho_c = STEP_FACTOR * (f64::EPSILON / 2.0) * 0.5 + STEP_FACTOR * E * 1.0 + 0.35 * walk;
    assert_relative_eq!(t.horizontal[0].bound()[C], rho_c, max_relative = 1e-12);
    assert!((0.7 - 0.35) * walk > 1e-12 * rho_c, "the walk's share is visible at this precision");
    // A fix at the clock's start (no time since the last): no K4/I term, nothing infinite.
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    t.horizontal[0].integrate(0.1, 0.5, 0.0, 1.0);
    t.fix(0.0);
    assert_relative_eq!(t.horizontal[0].bound()[C], STEP_FACTOR * E, max_relative = 1e-12);
}

#[test]
fn the_euler_rate_sensitivity_by_hand() {
    // |ω| = 0.1 rad/s at θ = 0.3 rad: 0.1·(1 + 0.309336 + 1.046752)/0.955336 = 0.246624.
    assert_relative_eq!(euler_rate_sensitivity(0.1, 0.3), 0.246624, epsilon = 1e-6);
    // Level: (1 + 0 + 1)·|ω|.
    assert_relative_eq!(euler_rate_sensitivity(0.5, 0.0), 1.0);
    assert_eq!(euler_rate_sensitivity(0.0, 0.3), 0.0);
}

#[test]
fn a_fix_resets_the_position_and_moves_the_current() {
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    for k in 1..10 {
        t.next_linear(&row(k as f64 * 0.1, StepKind::Integrated), &level(k as f64 * 0.1));
    }
    let before = t.next_linear(&row(1.0, StepKind::Integrated), &level(1.0));
    let mut t2 = Tolerances::new(ToleranceClass::Single, context());
    for k in 1..10 {
        t2.next_linear(&row(k as f64 * 0.1, StepKind::Integrated), &level(k as f64 * 0.1));
    }
    let fix = t2.next_linear(&row(1.0, StepKind::IntegratedAndReset), &level(1.0));
    // After the reset only the one-ulp walk of the position remains; the current took
    // K4/I of the position bound before it (plus its own rounding).
    assert_relative_eq!(
        fix[column::NORTH].unwrap(),
        2.0 * E * (10.0f64).sqrt(),
        max_relative = 1e-12
    );
    let walk = 2.0 * E * (10.0f64).sqrt();
    let current = fix[column::CURRENT_NORTH].unwrap();
    assert!(
        current > 0.7 * (before[column::NORTH].unwrap() - walk) * 0.99
            && current < 0.7 * before[column::NORTH].unwrap() * 1.01 + STEP_FACTOR * E,
        "{current}"
    );
    assert_relative_eq!(
        fix[column::V_NORTH].unwrap(),
        before[column::V_NORTH].unwrap(),
        max_relative = 1e-12
    );
    // not reset
}

#[test]
fn non_finite_inputs_keep_every_tolerance_finite() {
    let mut t = Tolerances::new(ToleranceClass::Single, Feedback { variant: None, ..context() });
    let mut bad = row(0.1, StepKind::Integrated);
    bad.values[column::NORTH] = Some(f64::NAN);
    bad.values[column::PITCH] = Some(f64::INFINITY);
    let mut record = level(0.1);
    record.wide[field::P] = f64::NAN;
    for k in 0..100 {
        bad.values[column::TIME] = Some(0.1 * k as f64);
        let tol = t.next_linear(&bad, &record);
        assert!(tol[1..].iter().all(|t| t.is_some_and(f64::is_finite)), "{tol:?}");
    }
}

#[test]
fn the_bounds_scale_with_the_missions_speed_and_extent() {
    let mission = |speed: f64, north: f64| crate::io::mission::Mission {
        records: vec![MissionRecord::from_wide({
            let mut w = [0.0; 16];
            w[field::WATER_SPEED] = speed;
            w[field::NORTH] = north;
            w
        })],
    };
    // Within the thesis's scale: the stated bounds.
    assert_eq!(bound_for(&mission(3.0, 1500.0)), bound());
    // 65 ft/s (a car): 13 times velocity, current and position; attitude unchanged.
    let fast = bound_for(&mission(65.0, 3000.0));
    assert_relative_eq!(fast.velocity, 0.01 * 13.0);
    assert_relative_eq!(fast.current, 0.01 * 13.0);
    assert_relative_eq!(fast.position, 0.1 * 13.0);
    assert_eq!(fast.attitude, 1e-4);
    // Far but slow: only the position grows, by the extent.
    let far = bound_for(&mission(3.0, 8000.0));
    assert_relative_eq!(far.position, 0.1 * 4.0);
    assert_eq!(far.velocity, 0.01);
}

#[test]
fn the_bounds_by_variant() {
    // One bound for both variants: the shadow follows each variant's own dynamics.
    assert_eq!(bound(), Largest { position: 0.1, velocity: 0.01, current: 0.01, attitude: 1e-4 });
}

/// Every column's tolerance after a set-up row and two integration steps, worked out from
/// TOLERANCES.md's terms with rates, tilt, heading, speeds, currents and biases all
/// non-zero (so that no term is multiplied away), for both epsilons of the state.
/// The tolerances after a set-up row and two integration steps with every input
/// non-zero (so that no term is multiplied away).
fn after_two_steps(class: ToleranceClass) -> [Option<f64>; 15] {
    let ctx = Feedback { k1: 0.6, k2: 0.6, k3: 0.5, k4: 0.7, kb: 0.3, variant: Some(Variant::New) };
    let mut t = Tolerances::new(class, ctx);
    let values =
        [0.0, 10.0, -20.0, 2.0, 0.1, 0.2, 1.0, 3.0, -4.0, 0.5, 0.5, -0.25, 0.01, -0.02, 0.03];
    let row = |time: f64, step| {
        let mut v = values.map(Some);
        v[column::TIME] = Some(time);
        StateRow { values: v, step }
    };
    let record = |time: f64| {
        MissionRecord::from_wide([
            time, 1.0, -2.0, -30.0, 0.1, -0.2, 0.3, 1.2, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ])
    };
    t.next_linear(&row(0.0, StepKind::SetUp), &record(0.0));
    t.next_linear(&row(0.1, StepKind::Integrated), &record(0.1));
    t.next_linear(&row(0.2, StepKind::Integrated), &record(0.2))
}

/// The same, worked out by hand from TOLERANCES.md's terms: (column, tolerance).
fn after_two_steps_by_hand(eps: f64, eps_state: f64) -> [(usize, f64); 14] {
    use std::f64::consts::FRAC_PI_2;
    let (s, s_state, dt, g) = (STEP_FACTOR * eps, STEP_FACTOR * eps_state, 0.1, GRAVITY);
    let rate = (0.01f64 + 0.04 + 0.09).sqrt();
    let secant = 1.0 / 0.2f64.cos();
    // The tilt arguments, roll ÿ/(g·cos θ) and pitch ẍ/g, through asin's slope |x|/√(1 − x²).
    let slope = |x: f64| x.abs() / (1.0 - x * x).sqrt();
    let arguments = slope(-2.0 / (g * 0.2f64.cos())).max(slope(1.0 / g));
    let tilt_source =
        s_state * 0.2 + s * (dt * (rate * secant + 0.6 * FRAC_PI_2)) + s * dt * 0.6 * arguments;
    let heading_source = s_state * 1.0 + s * (dt * (rate * secant + 0.6 * (1.2 + 1.0)));
    let sensitivity = rate * (1.0 + 0.2f64.tan() + secant) * secant;
    let (tilt1, heading1) = (tilt_source, heading_source);
    let tilt2 = (1.0 - 0.06) * tilt1 + tilt_source + dt * sensitivity * tilt1;
    let heading2 = (1.0 - 0.06) * heading1 + heading_source + dt * sensitivity * tilt1;
    let bias2 = (1.0 - 0.03) * s + s;
    let gravity_body =
        [-g * 0.2f64.sin(), g * 0.1f64.sin() * 0.2f64.cos(), g * 0.1f64.cos() * 0.2f64.cos()];
    let force = ((1.0 + gravity_body[0]).powi(2)
        + (-2.0 + gravity_body[1]).powi(2)
        + (-30.0 + gravity_body[2]).powi(2))
    .sqrt();
    let rho_v = |e_tilt: f64, e_heading: f64| {
        s_state * 4.0
            + s * (dt * (g + force + 0.5 * (5.0 + 4.0)))
            + dt * ((g + force) * e_tilt + (force + 0.5 * 5.0) * e_heading)
    };
    let (rho_v1, rho_v2) = (rho_v(0.0, 0.0), rho_v(tilt1, heading1));
    let vertical1 = s * (g * dt * 2f64.sqrt() + 1.0);
    let drift2 = dt * ((g + force) * tilt1 + force * heading1);
    let vertical2 = s * (g * dt * 3f64.sqrt() + 1.0) + drift2;
    let depth2 = dt * vertical1 + dt * vertical2;
    // The horizontal leg: the set-up's rounding of R(ψc)·[uw 0 0], then two steps.
    let rho_v0 = s * 5.0;
    let rho_p1 = dt * (0.5 * dt * rho_v0 + rho_v1);
    let (v1, p1) = (0.95 * rho_v0 + rho_v1, dt * rho_v0 + rho_p1);
    let rho_p2 = dt * (0.5 * dt * v1 + rho_v2);
    let (v2, p2) = (0.95 * v1 + rho_v2, p1 + dt * v1 + rho_p2);
    let walk = |x: f64| 2.0 * eps_state * x * 3f64.sqrt();

    [
        (column::NORTH, p2 + walk(10.0)),
        (column::EAST, p2 + walk(20.0)),
        (column::DEPTH, walk(2.0) + depth2),
        (column::ROLL, tilt2),
        (column::PITCH, tilt2),
        (column::HEADING, heading2),
        (column::V_NORTH, v2 + s * 4.0),
        (column::V_EAST, v2 + s * 4.0),
        (column::V_DOWN, vertical2),
        (column::CURRENT_NORTH, s * 0.5),
        (column::CURRENT_EAST, s * 0.25),
        (column::BIAS_P, bias2 + s * 0.01),
        (column::BIAS_Q, bias2 + s * 0.02),
        (column::BIAS_R, bias2 + s * 0.03),
    ]
}

/// Every column's tolerance after a set-up row and two integration steps against the
/// hand-worked terms, for both epsilons of the state.
#[test]
fn two_steps_with_every_term_by_hand() {
    for (class, eps, eps_state) in [
        (ToleranceClass::Single, E, E),
        (ToleranceClass::DoubleWithFloatMatrices, E, f64::EPSILON / 2.0),
    ] {
        let tol = after_two_steps(class);
        assert_eq!(tol[column::TIME], None);
        for (c, value) in after_two_steps_by_hand(eps, eps_state) {
            assert_relative_eq!(tol[c].unwrap(), value, max_relative = 1e-12);
        }
    }
}

#[test]
fn after_a_fix_the_currents_error_enters_the_next_steps_position_rounding() {
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    t.horizontal[0].push([0.0, 0.0, 2.0]);
    let tol = t.next_linear(&row(0.1, StepKind::Integrated), &level(0.1));
    let s = STEP_FACTOR * E;
    let rho_v = s * 1.0 + s * (0.1 * (GRAVITY + 0.5 * 1.0));
    // The leg's position source: Δt·(K3·Δt·(v + c) + ρ_v) with v = 0 and c = 2 ft/s; the
    // generator itself moves by Δt·c (new variant).
    let rho_p = 0.1 * (0.5 * 0.1 * (0.0 + 2.0) + rho_v);
    let walk = 2.0 * E * 1.0;
    assert_relative_eq!(tol[column::NORTH].unwrap(), 0.2 + rho_p + walk, max_relative = 1e-12);
}

#[test]
fn an_envelope_beyond_sixteen_units_of_the_value_counts_four_times_not_six() {
    // LISP class, north at 1000 ft: the unit is ε·1000; an envelope of 40 units is
    // 6·16 + 4·24 = 192 units; one of 10 units, 6·10. The C++ class keeps 4 throughout.
    let mut t = Tolerances::new(ToleranceClass::Single, context());
    let mut r = row(0.1, StepKind::Integrated);
    r.values[column::NORTH] = Some(1000.0);
    t.next(&r, &level(0.1));
    let unit = E * 1000.0;
    assert_eq!(
        (shadow_factor(ToleranceClass::Single), amplified_factor(ToleranceClass::Single)),
        (6.0, 4.0)
    );
    assert_relative_eq!(
        t.measured_of(column::NORTH, 40.0 * unit),
        192.0 * unit,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        t.measured_of(column::NORTH, 10.0 * unit),
        60.0 * unit,
        max_relative = 1e-12
    );
    // A column at 0 has the unit ε·1.
    assert_relative_eq!(
        t.measured_of(column::EAST, 20.0 * E),
        (96.0 + 16.0) * E,
        max_relative = 1e-12
    );
    let mut cpp = Tolerances::new(ToleranceClass::DoubleWithFloatMatrices, context());
    cpp.next(&r, &level(0.1));
    assert_relative_eq!(
        cpp.measured_of(column::NORTH, 40.0 * unit),
        160.0 * unit,
        max_relative = 1e-12
    );
    // The decision uses it: an east distance of 40 units (east at 0: the unit is ε) below
    // the bound is held to 192 units.
    let mut m = Tolerances::new(ToleranceClass::Single, context()).measured();
    let tol = m.next_measured(&r, &level(0.1), Some(&distance(&[(column::EAST, 40.0 * E)])));
    let bound = Tolerances::new(ToleranceClass::Single, context()).next_linear(&r, &level(0.1));
    assert_relative_eq!(
        tol[column::EAST].unwrap(),
        (192.0 * E).min(bound[column::EAST].unwrap()).max(FLOOR_FACTOR * E),
        max_relative = 1e-12
    );
}

#[test]
fn a_current_within_its_envelope_at_a_fix_is_carried_through_the_dive_by_hand() {
    // LISP class, K3 = 0.5. The shadow's current distance was 10⁻⁵ ft/s at t = 0 and is 0 at
    // the fix of t = 1 s, so the chain leaves that fix with the envelope in its current, c =
    // 10⁻⁵ or the current's linear bound there if smaller. New variant (p' = p + Δt·(v + c)):
    // 0.1 s later the position has Δt·c, and 2·Δt·c after 0.2 s. Original variant (v' = (1 −
    // K3·Δt)·v + K3·Δt·c, p' = p + Δt·v): the velocity has K3·Δt·c = 0.05·c after one step and
    // 0.95·0.05·c + 0.05·c after two; the position Δt times the velocity before each step: 0,
    // then 0.005·c.
    for (variant, velocity, position) in
        [(Variant::New, [0.0, 0.0], [0.1, 0.2]), (Variant::Original, [0.05, 0.0975], [0.0, 0.005])]
    {
        let context = Feedback { variant: Some(variant), ..context() };
        let mut t = Tolerances::new(ToleranceClass::Single, context).measured();
        let mut linear = Tolerances::new(ToleranceClass::Single, context);
        let mut at = |time: f64, step: StepKind, current: f64| {
            let r = row(time, step);
            let bound = linear.next_linear(&r, &level(time));
            let d = distance(&[(column::CURRENT_NORTH, current)]);
            let tol = t.next_measured(&r, &level(time), Some(&d));
            (tol, bound, t.carried_current_bound(), t.floor(column::NORTH))
        };
        at(0.0, StepKind::IntegratedAndReset, 1e-5);
        let (_, bound, chain, _) = at(1.0, StepKind::IntegratedAndReset, 0.0);
        let c = bound[column::CURRENT_NORTH].unwrap().min(1e-5);
        assert!(c > 1e-5 / 2.0, "{c}: the envelope or near it");
        assert_eq!((chain[column::NORTH], chain[column::V_NORTH]), (0.0, 0.0), "{variant:?}");
        assert_eq!(chain[column::CURRENT_NORTH], 0.0, "the current keeps its own tolerance");
        for (k, time) in [1.1, 1.2].into_iter().enumerate() {
            let (tol, bound, chain, floor) = at(time, StepKind::Integrated, 0.0);
            assert_relative_eq!(chain[column::V_NORTH], velocity[k] * c, max_relative = 1e-12);
            assert_relative_eq!(chain[column::V_EAST], velocity[k] * c, max_relative = 1e-12);
            assert_relative_eq!(chain[column::NORTH], position[k] * c, max_relative = 1e-12);
            // The decision: the chain where the shadow measured less, below the linear bound.
            let north = bound[column::NORTH].unwrap().min(position[k] * c).max(floor);
            assert_relative_eq!(tol[column::NORTH].unwrap(), north, max_relative = 1e-12);
        }
    }
}
