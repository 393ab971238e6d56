//! Port of navigation-filter.cl (R. B. McGhee), thesis Appendix B.B: the SANS complementary
//! filter of Figure 2, and (with [`Variant::Original`]) the original filter of Figure 1 as chapter
//! III C.2 prints its changed lines.
//!
//! Every number is a single-float (QUIRK(L1)). The LISP keeps the filter in the global
//! `filter-1`; the port passes it explicitly.

use std::io::{self, Write};

use crate::common_lisp::{asin, cos, divide, sin, ComplexResult, DivisionByZero};
use crate::euler_angle_rigid_body::GRAVITY;
use crate::perfect_autopilot::{
    add_noise_to_mission_data, execute_mission, initialize_mission, tag_for_gps_fix,
    write_filtered_data_to_file, write_mission_data_to_file, MissionElement, Segment,
};
use crate::robot_kinematics::{
    body_rate_to_euler_rate_matrix, post_multiply, rotation_matrix, scalar_multiply,
};

/// Which `velocity-derivatives` and `update-list` are loaded (the crate's one [`Variant`]).
pub use crate::Variant;

/// Port of `(defclass navigation-filter () ...)`. Slots LISP leaves unbound before
/// `initialize-filter` start at 0 here; `initialize-filter` sets every one of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavigationFilter {
    pub estimated_roll_angle: f32,
    pub estimated_pitch_angle: f32,
    pub estimated_heading: f32,
    pub roll_error_gain: f32,
    pub pitch_error_gain: f32,
    pub heading_error_gain: f32,
    pub estimated_roll_rate_bias: f32,
    pub estimated_pitch_rate_bias: f32,
    pub estimated_yaw_rate_bias: f32,
    pub rate_bias_gain: f32,
    /// Velocity is relative to water.
    pub estimated_north_velocity: f32,
    /// Velocity is relative to water.
    pub estimated_east_velocity: f32,
    pub velocity_error_gain: f32,
    pub estimated_north_position: f32,
    pub estimated_east_position: f32,
    pub estimated_north_current: f32,
    pub estimated_east_current: f32,
    pub current_error_gain: f32,
    pub last_gps_fix_time: f32,
    pub time_stamp: f32,
    /// Not a slot: which variant of the file was loaded.
    pub variant: Variant,
}

/// Where the single-float arithmetic of the LISP leaves the reals (QUIRK(L8)) or traps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FilterError {
    /// `(asin (/ ax *gravity*))` of an argument beyond ±1: LISP would go on in complex numbers.
    ComplexPitch(ComplexResult),
    /// `(asin (/ ay (* *gravity* (cos thetae))))` beyond ±1.
    ComplexRoll(ComplexResult),
    /// `gps-reset` with no time since the last fix: Common Lisp signals `division-by-zero`.
    GpsIntervalZero(DivisionByZero),
}

impl std::fmt::Display for FilterError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FilterError::ComplexPitch(c) => write!(
                f,
                "asin of ax/g = {:?} is complex in Lisp (pitch, angle-derivatives)",
                c.argument
            ),
            FilterError::ComplexRoll(c) => write!(
                f,
                "asin of ay/(g cos thetae) = {:?} is complex in Lisp (roll, angle-derivatives)",
                c.argument
            ),
            FilterError::GpsIntervalZero(d) => write!(
                f,
                "gps-reset divides {:?} by a zero time since the last fix (division-by-zero)",
                d.dividend
            ),
        }
    }
}

/// Port of `(defmethod angle-derivatives ((filter navigation-filter) measurement-vector) ...)`.
/// Order is estimated phidot, estimated thetadot, estimated psidot.
///
/// QUIRK(NF1): the printed call is to `body-rate-to-euler-matrix`, which robot-kinematics.cl
/// does not define; the port calls `body-rate-to-euler-rate-matrix` (same arguments).
/// QUIRK(L6a): one angle gain serves roll, pitch and heading (three slots, one value).
/// QUIRK(L11): the heading innovation `(- psi psie)` is not wrapped.
#[inline]
pub fn angle_derivatives(
    filter: &NavigationFilter,
    measurement_vector: &MissionElement,
) -> Result<[f32; 3], FilterError> {
    let ax = measurement_vector[1];
    let ay = measurement_vector[2];
    let _az = measurement_vector[3];
    let p = measurement_vector[4];
    let q = measurement_vector[5];
    let r = measurement_vector[6];
    let psi = measurement_vector[7];
    let phie = filter.estimated_roll_angle;
    let thetae = filter.estimated_pitch_angle;
    let psie = filter.estimated_heading;
    let pb = filter.estimated_roll_rate_bias;
    let qb = filter.estimated_pitch_rate_bias;
    let rb = filter.estimated_yaw_rate_bias;
    let t_matrix = body_rate_to_euler_rate_matrix(psie, thetae, phie);
    let euler_rates = post_multiply(&t_matrix, &[p - pb, q - qb, r - rb]);
    let thetaa = asin(ax / GRAVITY).map_err(FilterError::ComplexPitch)?;
    let phia = -asin(ay / (GRAVITY * cos(thetae))).map_err(FilterError::ComplexRoll)?;
    Ok([
        euler_rates[0] + filter.roll_error_gain * (phia - phie),
        euler_rates[1] + filter.pitch_error_gain * (thetaa - thetae),
        euler_rates[2] + filter.heading_error_gain * (psi - psie),
    ])
}

/// Port of `(defmethod velocity-derivatives ((filter navigation-filter) measurement-vector) ...)`.
/// Velocity is relative to water under constant current assumption.
///
/// QUIRK(NF2): the printed `let*` bindings are never closed and the last line is one `)`
/// short; the port reads the list as the body (INTERPRETATION.md NF2a/b).
/// QUIRK(L5): the rotation uses the old attitude estimate (every derivative is evaluated at
/// the old state before any state is updated).
#[inline]
pub fn velocity_derivatives(
    filter: &NavigationFilter,
    measurement_vector: &MissionElement,
) -> [f32; 2] {
    let ax = measurement_vector[1];
    let ay = measurement_vector[2];
    let az = measurement_vector[3];
    let uw = measurement_vector[8];
    let phie = filter.estimated_roll_angle;
    let thetae = filter.estimated_pitch_angle;
    let psie = filter.estimated_heading;
    let r_matrix = rotation_matrix(psie, thetae, phie);
    let xa = ax - GRAVITY * sin(thetae);
    let ya = ay + GRAVITY * sin(phie) * cos(thetae);
    let za = az + GRAVITY * cos(phie) * cos(thetae);
    let xdote = filter.estimated_north_velocity;
    let ydote = filter.estimated_east_velocity;
    let k3 = filter.velocity_error_gain;
    let linear_acceleration = post_multiply(&r_matrix, &[xa, ya, za]);
    let water_relative_velocity = post_multiply(&r_matrix, &[uw, 0.0, 0.0]);
    match filter.variant {
        Variant::New => [
            linear_acceleration[0] + k3 * (water_relative_velocity[0] - xdote),
            linear_acceleration[1] + k3 * (water_relative_velocity[1] - ydote),
        ],
        // Chapter III C.2: "the estimated current had to be added".
        Variant::Original => [
            linear_acceleration[0]
                + k3 * ((water_relative_velocity[0] + filter.estimated_north_current) - xdote),
            linear_acceleration[1]
                + k3 * ((water_relative_velocity[1] + filter.estimated_east_current) - ydote),
        ],
    }
}

/// Port of `(defmethod rate-bias-derivatives ((filter navigation-filter) measurement-vector) ...)`.
///
/// QUIRK(L6c): drives `kb·(p − p̂b)`, i.e. the bias estimate towards the measured rate itself.
#[inline]
pub fn rate_bias_derivatives(
    filter: &NavigationFilter,
    measurement_vector: &MissionElement,
) -> [f32; 3] {
    let kb = filter.rate_bias_gain;
    [
        kb * (measurement_vector[4] - filter.estimated_roll_rate_bias),
        kb * (measurement_vector[5] - filter.estimated_pitch_rate_bias),
        kb * (measurement_vector[6] - filter.estimated_yaw_rate_bias),
    ]
}

/// Port of `(defun initialize-filter (angle-error-gain rate-bias-gain current-error-gain
/// estimated-north-current estimated-east-current) ...)`: returns `filter-1`.
///
/// QUIRK(L6b): the velocity error gain is hard-coded to .5 here; the thesis's K3 runs must
/// have edited it (the oracle's overrides do so after this call, as `run_filter.lisp` did).
pub fn initialize_filter(
    angle_error_gain: f32,
    rate_bias_gain: f32,
    current_error_gain: f32,
    estimated_north_current: f32,
    estimated_east_current: f32,
    variant: Variant,
) -> NavigationFilter {
    NavigationFilter {
        time_stamp: 0.0,
        estimated_roll_angle: 0.0,
        estimated_pitch_angle: 0.0,
        estimated_heading: 0.0,
        estimated_north_velocity: 0.0,
        estimated_east_velocity: 0.0,
        velocity_error_gain: 0.5,
        estimated_north_position: 0.0,
        estimated_east_position: 0.0,
        roll_error_gain: angle_error_gain,
        pitch_error_gain: angle_error_gain,
        heading_error_gain: angle_error_gain,
        rate_bias_gain,
        current_error_gain,
        estimated_north_current,
        estimated_east_current,
        estimated_roll_rate_bias: 0.0,
        estimated_pitch_rate_bias: 0.0,
        estimated_yaw_rate_bias: 0.0,
        // :initform 0
        last_gps_fix_time: 0.0,
        variant,
    }
}

/// Port of `(defmethod update-list ((filter navigation-filter) measurement-vector) ...)`:
/// delta-t, then delta-t times each derivative, all from the old state.
///
/// QUIRK(L5): explicit Euler; the position increments use the old velocities.
/// QUIRK(L15): the filter's `time-stamp` starts at 0, so the first record is integrated over
/// Δt = its own time (0 on the thesis's missions: it changes nothing).
#[inline]
pub fn update_list(
    filter: &NavigationFilter,
    measurement_vector: &MissionElement,
) -> Result<[f32; 11], FilterError> {
    let current_time = measurement_vector[0];
    let delta_t = current_time - filter.time_stamp;
    let b = scalar_multiply(delta_t, &rate_bias_derivatives(filter, measurement_vector));
    let a = scalar_multiply(delta_t, &angle_derivatives(filter, measurement_vector)?);
    let v = scalar_multiply(delta_t, &velocity_derivatives(filter, measurement_vector));
    let (north, east) = match filter.variant {
        Variant::New => (
            delta_t * (filter.estimated_north_velocity + filter.estimated_north_current),
            delta_t * (filter.estimated_east_velocity + filter.estimated_east_current),
        ),
        // Chapter III C.2: "the estimated current had to be removed".
        Variant::Original => (
            delta_t * filter.estimated_north_velocity,
            delta_t * filter.estimated_east_velocity,
        ),
    };
    Ok([
        delta_t, b[0], b[1], b[2], a[0], a[1], a[2], v[0], v[1], north, east,
    ])
}

/// Port of `(defmethod update-filter ((filter navigation-filter) measurement-vector) ...)`.
///
/// QUIRK(NF3): one extra `)` at the end as printed, removed.
/// The new time stamp `(+ delta-t time-stamp)` equals the record's time exactly (Sterbenz).
#[inline]
#[allow(
    clippy::assign_op_pattern,
    reason = "the LISP's `(setf x (+ dx x))`, in its operand order"
)]
pub fn update_filter(
    filter: &mut NavigationFilter,
    measurement_vector: &MissionElement,
) -> Result<(), FilterError> {
    let update_list = update_list(filter, measurement_vector)?;
    filter.time_stamp = update_list[0] + filter.time_stamp;
    filter.estimated_roll_rate_bias = update_list[1] + filter.estimated_roll_rate_bias;
    filter.estimated_pitch_rate_bias = update_list[2] + filter.estimated_pitch_rate_bias;
    filter.estimated_yaw_rate_bias = update_list[3] + filter.estimated_yaw_rate_bias;
    filter.estimated_roll_angle = update_list[4] + filter.estimated_roll_angle;
    filter.estimated_pitch_angle = update_list[5] + filter.estimated_pitch_angle;
    filter.estimated_heading = update_list[6] + filter.estimated_heading;
    filter.estimated_north_velocity = update_list[7] + filter.estimated_north_velocity;
    filter.estimated_east_velocity = update_list[8] + filter.estimated_east_velocity;
    filter.estimated_north_position = update_list[9] + filter.estimated_north_position;
    filter.estimated_east_position = update_list[10] + filter.estimated_east_position;
    Ok(())
}

/// Port of `(defmethod state-vector ((filter navigation-filter)) ...)`: time-stamp, the three
/// rate biases, roll, pitch, heading, north/east velocity, north/east position, north/east
/// current.
#[inline]
pub fn state_vector(filter: &NavigationFilter) -> [f32; 13] {
    [
        filter.time_stamp,
        filter.estimated_roll_rate_bias,
        filter.estimated_pitch_rate_bias,
        filter.estimated_yaw_rate_bias,
        filter.estimated_roll_angle,
        filter.estimated_pitch_angle,
        filter.estimated_heading,
        filter.estimated_north_velocity,
        filter.estimated_east_velocity,
        filter.estimated_north_position,
        filter.estimated_east_position,
        filter.estimated_north_current,
        filter.estimated_east_current,
    ]
}

/// Port of `(defmethod new-gps-fixp ((filter navigation-filter) measurement-vector) ...)`.
///
/// QUIRK(L7b): no reset while the time stamp is 0, so a fix on the first record is ignored.
#[inline]
pub fn new_gps_fixp(filter: &NavigationFilter, measurement_vector: &MissionElement) -> bool {
    filter.time_stamp != 0.0 && measurement_vector[15] == 1.0
}

/// Port of `(defmethod gps-reset ((filter navigation-filter) measurement-vector) ...)`.
///
/// QUIRK(L7c): the current increment is `(/ (* k4 error) interval)` — `(k4·error)/interval`,
/// not `k4·(error/interval)` — with the interval measured from the last fix (from time 0 for
/// the first fix). QUIRK(NF4): one extra `)` as printed, removed.
#[inline]
#[allow(
    clippy::assign_op_pattern,
    reason = "the LISP's `(setf x (+ dx x))`, in its operand order"
)]
pub fn gps_reset(
    filter: &mut NavigationFilter,
    measurement_vector: &MissionElement,
) -> Result<(), FilterError> {
    let gps_time_interval = measurement_vector[0] - filter.last_gps_fix_time;
    let north_position = measurement_vector[9];
    let east_position = measurement_vector[10];
    let k4 = filter.current_error_gain;
    let north_position_error = north_position - filter.estimated_north_position;
    let east_position_error = east_position - filter.estimated_east_position;
    let north_current_increment = divide(k4 * north_position_error, gps_time_interval)
        .map_err(FilterError::GpsIntervalZero)?;
    let east_current_increment = divide(k4 * east_position_error, gps_time_interval)
        .map_err(FilterError::GpsIntervalZero)?;
    filter.last_gps_fix_time = measurement_vector[0];
    filter.estimated_north_position = north_position;
    filter.estimated_east_position = east_position;
    filter.estimated_north_current = north_current_increment + filter.estimated_north_current;
    filter.estimated_east_current = east_current_increment + filter.estimated_east_current;
    Ok(())
}

/// What `estimated-trajectory` did with one record, for the caller that collects the
/// trajectory (the LISP's `cons`) and for the `gps.dat` log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Index of the record in the mission.
    pub index: usize,
    /// `state-vector` after the record (after the reset, on a fix).
    pub state: [f32; 13],
    /// On a fix, the state just before `gps-reset`.
    pub before_reset: Option<[f32; 13]>,
}

/// Port of `(defmethod estimated-trajectory ((filter navigation-filter) mission-data) ...)`:
/// each record is integrated, then reset if it is a fix, and the state vector is collected.
/// The LISP conses a list; the port hands each state to `collect` (no allocation per sample).
///
/// QUIRK(L7a): a GPS record is integrated first and then reset.
/// QUIRK(NF5): one extra `)` as printed, removed.
pub fn estimated_trajectory(
    filter: &mut NavigationFilter,
    mission_data: &[MissionElement],
    collect: &mut dyn FnMut(Step),
) -> Result<(), (usize, FilterError)> {
    for (index, data) in mission_data.iter().enumerate() {
        update_filter(filter, data).map_err(|e| (index, e))?;
        let mut before_reset = None;
        if new_gps_fixp(filter, data) {
            before_reset = Some(state_vector(filter));
            gps_reset(filter, data).map_err(|e| (index, e))?;
        }
        collect(Step {
            index,
            state: state_vector(filter),
            before_reset,
        });
    }
    Ok(())
}

/// `*filter-parameter-list*`, `'(.6 0 .5 5 .7 0 0)`: angle-error-gain, rate-bias-gain,
/// north-current, east-current, current-error-gain, estimated-north-current,
/// estimated-east-current.
pub const FILTER_PARAMETER_LIST: [f32; 7] = [0.6, 0.0, 0.5, 5.0, 0.7, 0.0, 0.0];

/// Port of `(defun test-filter () ...)`: makes the (noisy) mission with `mission-file`, runs
/// the filter on it and writes `estimate.dat`. Returns `*estimated-trajectory*`.
#[allow(
    clippy::type_complexity,
    reason = "the original's two outcomes (an I/O error, a filter error at a record) kept apart as it reports them"
)]
pub fn test_filter(
    filter_parameter_list: &[f32; 7],
    trajectory: &[Segment],
    variant: Variant,
    random: &mut dyn FnMut(f32) -> f32,
    traject_dat: &mut dyn Write,
    estimate_dat: &mut dyn Write,
) -> io::Result<Result<Vec<[f32; 13]>, (usize, FilterError)>> {
    let p = filter_parameter_list;
    let mut filter_1 = initialize_filter(p[0], p[1], p[4], p[5], p[6], variant);
    // mission-file, step by step.
    let mut autopilot_1 = initialize_mission(p[2], p[3], trajectory);
    let mut mission_data = execute_mission(&mut autopilot_1);
    tag_for_gps_fix(&mut mission_data);
    add_noise_to_mission_data(&mut mission_data, random);
    write_mission_data_to_file(&mission_data, traject_dat)?;
    let mut estimated = Vec::with_capacity(mission_data.len());
    if let Err(e) = estimated_trajectory(&mut filter_1, &mission_data, &mut |s| {
        estimated.push(s.state)
    }) {
        return Ok(Err(e));
    }
    write_filtered_data_to_file(&estimated, estimate_dat)?;
    Ok(Ok(estimated))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn filter() -> NavigationFilter {
        initialize_filter(0.6, 0.0, 0.7, 0.0, 0.0, Variant::New)
    }

    fn record(values: &[(usize, f32)]) -> MissionElement {
        let mut m = [0.0; 16];
        for &(i, v) in values {
            m[i] = v;
        }
        m
    }

    /// The whole of `test-filter` on the thesis mission (calm current .5/1.0) with a random
    /// source that makes every noise term exactly 0 (`limit/2` is the nearest single-float to
    /// half of each limit): its two files are the executed original's.
    #[test]
    fn test_filter_writes_the_executed_originals_files() {
        let originals = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../fixtures/originals/thesis-calm-clean"
        );
        let parameters = [0.6, 0.0, 0.5, 1.0, 0.7, 0.0, 0.0];
        let (mut traject, mut estimate) = (vec![], vec![]);
        let states = test_filter(
            &parameters,
            &crate::perfect_autopilot::TRAJECTORY,
            Variant::New,
            &mut |limit| limit / 2.0,
            &mut traject,
            &mut estimate,
        )
        .unwrap()
        .unwrap();
        assert_eq!(states.len(), 3000);
        let expected =
            std::fs::read_to_string(format!("{originals}/lisp-new/estimate.dat")).unwrap();
        assert_eq!(String::from_utf8(estimate).unwrap(), expected);
        // traject.dat by value: the original prints the integer zeros of a clean mission as 0.
        let values = |text: &str| -> Vec<f32> {
            text.split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect()
        };
        let expected = std::fs::read_to_string(format!("{originals}/traject.dat")).unwrap();
        assert_eq!(
            values(&String::from_utf8(traject).unwrap()),
            values(&expected)
        );
    }

    #[test]
    fn initialize_filter_shares_the_angle_gain_and_hard_codes_the_velocity_gain() {
        let f = initialize_filter(0.25, 0.0, 0.7, 0.0, 0.0, Variant::New);
        assert_eq!(
            (f.roll_error_gain, f.pitch_error_gain, f.heading_error_gain),
            (0.25, 0.25, 0.25)
        );
        assert_eq!(f.velocity_error_gain, 0.5);
    }

    #[test]
    fn angle_derivatives_hand_worked() {
        // Level, at rest: thetaa = asin(ax/g).
        let m = record(&[(1, 3.0), (3, -GRAVITY)]);
        let d = angle_derivatives(&filter(), &m).unwrap();
        let thetaa = ((3.0f32 / GRAVITY) as f64).asin() as f32;
        assert_eq!(d, [0.0, 0.6 * thetaa, 0.0]);
        // A heading measurement pulls the estimate with the same gain.
        let m = record(&[(7, 1.0)]);
        assert_eq!(angle_derivatives(&filter(), &m).unwrap()[2], 0.6);
    }

    #[test]
    fn angle_derivatives_subtract_each_rate_bias() {
        // Level attitude: the Euler-rate matrix is the identity, so the rates minus biases
        // pass straight through (the default kb = 0 keeps biases at 0 in every mission).
        let mut f = filter();
        f.estimated_roll_rate_bias = 0.25;
        f.estimated_pitch_rate_bias = 0.5;
        f.estimated_yaw_rate_bias = 0.125;
        let m = record(&[(3, -GRAVITY), (4, 1.0), (5, 1.0), (6, 1.0)]);
        assert_eq!(angle_derivatives(&f, &m).unwrap(), [0.75, 0.5, 0.875]);
    }

    #[test]
    fn asin_beyond_one_is_a_typed_event() {
        let m = record(&[(1, 40.0)]);
        assert!(matches!(
            angle_derivatives(&filter(), &m),
            Err(FilterError::ComplexPitch(_))
        ));
        let m = record(&[(2, -40.0)]);
        assert!(matches!(
            angle_derivatives(&filter(), &m),
            Err(FilterError::ComplexRoll(_))
        ));
    }

    #[test]
    fn velocity_derivatives_hand_worked_and_old_variant_adds_current() {
        // Heading 0, level: R = I; xa = ax, k3·(uw − xdote) with k3 = .5.
        let m = record(&[(1, 1.0), (3, -GRAVITY), (8, 2.0)]);
        let mut f = filter();
        f.estimated_north_current = 0.25;
        assert_eq!(velocity_derivatives(&f, &m), [1.0 + 0.5 * 2.0, 0.0]);
        f.variant = Variant::Original;
        assert_eq!(
            velocity_derivatives(&f, &m),
            [1.0 + 0.5 * (2.0 + 0.25), 0.0]
        );
    }

    #[test]
    fn rate_bias_derivatives_drive_towards_the_rate() {
        let mut f = filter();
        f.rate_bias_gain = 0.5;
        f.estimated_roll_rate_bias = 0.25;
        let m = record(&[(4, 1.0), (5, 2.0), (6, -1.0)]);
        assert_eq!(rate_bias_derivatives(&f, &m), [0.5 * 0.75, 1.0, -0.5]);
    }

    #[test]
    fn update_list_uses_the_old_velocity_and_current() {
        let mut f = filter();
        f.time_stamp = 1.0;
        f.estimated_north_velocity = 2.0;
        f.estimated_north_current = 0.5;
        let m = record(&[(0, 1.5), (3, -GRAVITY)]);
        let u = update_list(&f, &m).unwrap();
        assert_eq!(u[0], 0.5);
        assert_eq!(u[9], 0.5 * (2.0 + 0.5));
        f.variant = Variant::Original;
        assert_eq!(update_list(&f, &m).unwrap()[9], 0.5 * 2.0);
        update_filter(&mut f, &m).unwrap();
        assert_eq!(f.time_stamp, 1.5);
        assert_eq!(f.estimated_north_position, 1.0);
    }

    #[test]
    fn gps_reset_hand_worked() {
        let mut f = filter();
        f.time_stamp = 2.0;
        f.estimated_north_position = 1.0;
        let m = record(&[(0, 2.0), (9, 3.0), (10, 1.0), (15, 1.0)]);
        assert!(new_gps_fixp(&f, &m));
        gps_reset(&mut f, &m).unwrap();
        // (k4 · error) / interval = (.7 · 2) / 2
        assert_eq!(f.estimated_north_current, 0.7f32 * 2.0 / 2.0);
        assert_eq!(f.estimated_east_current, 0.7f32 * 1.0 / 2.0);
        assert_eq!(
            (f.estimated_north_position, f.last_gps_fix_time),
            (3.0, 2.0)
        );
        // A second fix at the same time divides by zero.
        assert!(matches!(
            gps_reset(&mut f, &m),
            Err(FilterError::GpsIntervalZero(_))
        ));
        // No reset while the time stamp is 0.
        assert!(!new_gps_fixp(&filter(), &m));
    }

    #[test]
    fn gps_record_is_integrated_then_reset() {
        let mut f = filter();
        let mission = [
            record(&[(3, -GRAVITY), (15, 1.0)]),
            record(&[(0, 0.5), (3, -GRAVITY), (8, 1.0), (9, 7.0), (15, 1.0)]),
        ];
        let mut steps = vec![];
        estimated_trajectory(&mut f, &mission, &mut |s| steps.push(s)).unwrap();
        assert_eq!(steps.len(), 2);
        assert_eq!(steps[0].before_reset, None, "time stamp 0: no reset");
        let before = steps[1].before_reset.unwrap();
        assert_eq!(
            before[7],
            0.5 * (0.5 * 1.0),
            "velocity integrated before the reset"
        );
        assert_eq!(steps[1].state[9], 7.0);
        assert_eq!(steps[1].state[11], 0.7 * 7.0 / 0.5);
    }
}
