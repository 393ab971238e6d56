//! Port of perfect-autopilot.cl (R. B. McGhee, modified by R. Steven), thesis Appendix B.A: a
//! submarine autopilot that steers the body axes to the commanded orientation with no time
//! delay, no sideslip and no angle of attack; speed follows its command with a first-order lag.
//!
//! The LISP keeps its state in globals (`submarine-1`, `autopilot-1`, `*mission-data*`,
//! `*trajectory*`); the port passes them explicitly. The autopilot owns its vehicle (the LISP
//! slot `vehicle-name` holds the rigid body itself).

use std::io::{self, Write};

use crate::common_lisp::{cos, sin, truncate};
use crate::euler_angle_rigid_body::{transform_node_list, update_posture, RigidBody, GRAVITY};
use crate::robot_kinematics::homogeneous_transform;

/// One `*trajectory*` segment: start time, commanded speed (`nil` ends the mission),
/// heading rate, depth and roll rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub time: f32,
    pub speed: Option<f32>,
    pub heading_rate: f32,
    pub depth: f32,
    pub roll_rate: f32,
}

impl Segment {
    /// A segment `(time speed heading-rate depth roll-rate)`.
    pub const fn new(time: f32, speed: f32, heading_rate: f32, depth: f32, roll_rate: f32) -> Self {
        Segment {
            time,
            speed: Some(speed),
            heading_rate,
            depth,
            roll_rate,
        }
    }
    /// The closing `(time nil)` segment.
    pub const fn end(time: f32) -> Self {
        Segment {
            time,
            speed: None,
            heading_rate: 0.0,
            depth: 0.0,
            roll_rate: 0.0,
        }
    }
}

/// One record of `*mission-data*`: time ax ay az p q r heading water-speed, the six numbers of
/// `true-position`, and (after `tag-for-GPS-fix`) the GPS flag 0 or 1.
pub type MissionElement = [f32; 16];

/// Port of `(defclass perfect-autopilot () ...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PerfectAutopilot {
    /// This is the rigid body the autopilot steers.
    pub vehicle_name: RigidBody,
    pub current_trajectory_segment: Segment,
    pub current_time: f32,
    pub longitudinal_acceleration_gain: f32,
    pub dive_angle_error_gain: f32,
    pub depth_error_gain: f32,
    /// Start-time and commanded speed, heading-rate, depth, and roll-rate; the last segment
    /// is end-time followed by nil. `pop` takes from the front.
    pub trajectory_segment_list: std::collections::VecDeque<Segment>,
}

impl PerfectAutopilot {
    /// `(make-instance 'perfect-autopilot)`: the `:initform`s; `initialize-4` sets the rest.
    pub fn new(vehicle: RigidBody) -> Self {
        PerfectAutopilot {
            vehicle_name: vehicle,
            current_trajectory_segment: Segment::end(0.0),
            current_time: 0.0,
            longitudinal_acceleration_gain: 0.0,
            dive_angle_error_gain: 0.8,
            depth_error_gain: -0.08,
            trajectory_segment_list: Default::default(),
        }
    }
}

/// Port of `(defmethod initialize-4 ((autopilot perfect-autopilot) vehicle gain trajectory) ...)`.
pub fn initialize_4(
    autopilot: &mut PerfectAutopilot,
    vehicle: RigidBody,
    gain: f32,
    trajectory: &[Segment],
) {
    autopilot.longitudinal_acceleration_gain = gain;
    autopilot.trajectory_segment_list = trajectory[1..].iter().copied().collect();
    autopilot.current_trajectory_segment = trajectory[0];
    autopilot.vehicle_name = vehicle;
}

/// Port of `(defmethod update-segment ((autopilot perfect-autopilot) time) ...)`.
///
/// QUIRK(L3c): advances at most one segment per call, so a segment shorter than a step is
/// still used for one step.
#[inline]
pub fn update_segment(autopilot: &mut PerfectAutopilot, time: f32) {
    if autopilot.current_trajectory_segment.speed.is_some() {
        if let Some(next) = autopilot.trajectory_segment_list.front() {
            if time >= next.time {
                autopilot.current_trajectory_segment = autopilot
                    .trajectory_segment_list
                    .pop_front()
                    .expect("front exists");
            }
        }
    }
}

/// Port of `(defmethod commanded-velocity ((autopilot perfect-autopilot) delta-t) ...)`.
///
/// QUIRK(L2): the time is a running single-float sum of the steps, never `k × 0.1`.
/// QUIRK(PA1): the printed `(list (+ u (* a delta-t) 0 0 ...` lacks a `)`; the port reads the
/// velocity as `(u 0 0 p q r)` as the class comment says (INTERPRETATION.md PA1).
#[inline]
pub fn commanded_velocity(autopilot: &mut PerfectAutopilot, delta_t: f32) -> Option<[f32; 6]> {
    autopilot.current_time += delta_t;
    update_segment(autopilot, autopilot.current_time);
    let segment = autopilot.current_trajectory_segment;
    segment.speed?;
    let u = autopilot
        .vehicle_name
        .velocity
        .expect("the vehicle has a velocity")[0];
    let u = u + longitudinal_acceleration(autopilot) * delta_t;
    Some([
        u,
        0.0,
        0.0,
        segment.roll_rate,
        dive_angle_rate(autopilot),
        segment.heading_rate,
    ])
}

/// Port of `(defmethod longitudinal-acceleration ((autopilot perfect-autopilot)) ...)`:
/// equation (1).
#[inline]
pub fn longitudinal_acceleration(autopilot: &PerfectAutopilot) -> f32 {
    let speed = autopilot
        .current_trajectory_segment
        .speed
        .expect("a commanded speed");
    let u = autopilot
        .vehicle_name
        .velocity
        .expect("the vehicle has a velocity")[0];
    autopilot.longitudinal_acceleration_gain * (speed - u)
}

/// Port of `(defmethod dive-angle-rate ((autopilot perfect-autopilot)) ...)`: equation (14).
#[inline]
pub fn dive_angle_rate(autopilot: &PerfectAutopilot) -> f32 {
    autopilot.dive_angle_error_gain
        * (desired_dive_angle(autopilot) - autopilot.vehicle_name.posture[4])
}

/// Port of `(defmethod desired-dive-angle ((autopilot perfect-autopilot)) ...)`: equation (13).
#[inline]
pub fn desired_dive_angle(autopilot: &PerfectAutopilot) -> f32 {
    autopilot.depth_error_gain
        * (autopilot.current_trajectory_segment.depth - autopilot.vehicle_name.posture[2])
}

/// Port of `(defmethod move-vehicle ((autopilot perfect-autopilot) delta-t) ...)`.
///
/// QUIRK(PA3): as printed, `transform-node-list` falls outside the `when`; the port keeps it
/// inside, as the indentation shows (no number depends on it).
#[inline]
pub fn move_vehicle(autopilot: &mut PerfectAutopilot, delta_t: f32) {
    autopilot.vehicle_name.velocity = commanded_velocity(autopilot, delta_t);
    // `(second velocity)` is the number 0, which is true in LISP: only a nil velocity stops it.
    if autopilot.vehicle_name.velocity.is_some() {
        let body = &mut autopilot.vehicle_name;
        update_posture(body, delta_t);
        let p = body.posture;
        body.h_matrix = homogeneous_transform(p[5], p[4], p[3], p[0], p[1], p[2]);
        transform_node_list(body);
    }
}

/// Port of `(defmethod accelerometer-output ((autopilot perfect-autopilot)) ...)`:
/// equations (10)–(12).
///
/// QUIRK(L4): called after the move, so `longitudinal-acceleration` is recomputed from the
/// *new* speed: `ax = 1·(3 − u_new) + g sin θ`.
/// QUIRK(PA4): the z line is printed as `u q + g cosθ cosφ`; the port reads
/// `(+ (- (* u q)) (- (* g cosθ cosφ)))`, equation (7) (INTERPRETATION.md PA4b).
#[inline]
pub fn accelerometer_output(autopilot: &PerfectAutopilot) -> [f32; 3] {
    let body = &autopilot.vehicle_name;
    let velocity = body.velocity.expect("the vehicle has a velocity");
    let longitudinal_velocity = velocity[0];
    let pitch_angle = body.posture[4];
    let roll_angle = body.posture[3];
    let pitch_rate = velocity[4];
    let yaw_rate = velocity[5];
    [
        longitudinal_acceleration(autopilot) + GRAVITY * sin(pitch_angle),
        longitudinal_velocity * yaw_rate - GRAVITY * cos(pitch_angle) * sin(roll_angle),
        -(longitudinal_velocity * pitch_rate) + -(GRAVITY * cos(pitch_angle) * cos(roll_angle)),
    ]
}

/// Port of `(defmethod mission-data ((autopilot perfect-autopilot)) ...)`. The GPS flag (the
/// 16th element) is 0 until `tag-for-GPS-fix`.
///
/// QUIRK(PA5): as printed, `(list (water-speed) (true-position))` nests the position as a 9th
/// element; the port splices it in at indices 9–14, which every reader of the data needs.
#[inline]
pub fn mission_data(autopilot: &PerfectAutopilot) -> MissionElement {
    let imu = imu_data(autopilot);
    let position = true_position(autopilot);
    let mut element = [0.0; 16];
    element[..7].copy_from_slice(&imu);
    element[7] = compass_heading(autopilot);
    element[8] = water_speed(autopilot);
    element[9..15].copy_from_slice(&position);
    element
}

/// Port of `(defmethod IMU-data ((autopilot perfect-autopilot)) ...)`: time, accelerations,
/// angular rates.
#[inline]
pub fn imu_data(autopilot: &PerfectAutopilot) -> [f32; 7] {
    let [ax, ay, az] = accelerometer_output(autopilot);
    let [p, q, r] = angular_rate_output(autopilot);
    [autopilot.current_time, ax, ay, az, p, q, r]
}

/// Port of `(defmethod angular-rate-output ((autopilot perfect-autopilot)) ...)`.
#[inline]
pub fn angular_rate_output(autopilot: &PerfectAutopilot) -> [f32; 3] {
    let velocity = autopilot
        .vehicle_name
        .velocity
        .expect("the vehicle has a velocity");
    [velocity[3], velocity[4], velocity[5]]
}

/// Port of `(defmethod water-speed ((autopilot perfect-autopilot)) ...)`.
#[inline]
pub fn water_speed(autopilot: &PerfectAutopilot) -> f32 {
    autopilot
        .vehicle_name
        .velocity
        .expect("the vehicle has a velocity")[0]
}

/// Port of `(defmethod compass-heading ((autopilot perfect-autopilot)) ...)`.
///
/// QUIRK(L11): the heading is the posture's ψ, the unwrapped integral of ψ̇.
#[inline]
pub fn compass_heading(autopilot: &PerfectAutopilot) -> f32 {
    autopilot.vehicle_name.posture[5]
}

/// Port of `(defmethod true-position ((autopilot perfect-autopilot)) ...)`.
#[inline]
pub fn true_position(autopilot: &PerfectAutopilot) -> [f32; 6] {
    autopilot.vehicle_name.posture
}

/// Port of `(defun initialize-mission (north-current east-current) ...)`. The trajectory is
/// the global `*trajectory*` in the LISP.
///
/// QUIRK(L3a): one zero-length move from the rigid body's default velocity (1 1 1 .1 .1 .1),
/// then posture and velocity are zeroed. QUIRK(PA6): the printed defun's closing `)` sits on a
/// commented-out line; the port ends the defun after the velocity reset.
#[allow(
    clippy::field_reassign_with_default,
    reason = "the LISP's `make-instance` followed by its `setf`s, in order"
)]
pub fn initialize_mission(
    north_current: f32,
    east_current: f32,
    trajectory: &[Segment],
) -> PerfectAutopilot {
    let mut submarine_1 = RigidBody::default();
    submarine_1.medium_north_velocity = north_current;
    submarine_1.medium_east_velocity = east_current;
    let mut autopilot_1 = PerfectAutopilot::new(RigidBody::default());
    initialize_4(&mut autopilot_1, submarine_1, 1.0, trajectory);
    move_vehicle(&mut autopilot_1, 0.0);
    autopilot_1.vehicle_name.posture = [0.0; 6];
    autopilot_1.vehicle_name.velocity = Some([0.0; 6]);
    autopilot_1
}

/// Port of `(defun execute-mission () ...)`: returns `*mission-data*`.
///
/// QUIRK(L3b): a record is taken before the first move and after every move; the loop ends when
/// a move finds the `(300 nil)` segment, so the last record is the one before that move.
/// QUIRK(PA7): the printed `do*` puts the step form inside the init `list`; the port reads the
/// standard accumulator (INTERPRETATION.md PA7a/b).
pub fn execute_mission(autopilot_1: &mut PerfectAutopilot) -> Vec<MissionElement> {
    let mut mission_data_list = vec![mission_data(autopilot_1)];
    move_vehicle(autopilot_1, 0.1);
    while autopilot_1.vehicle_name.velocity.is_some() {
        mission_data_list.push(mission_data(autopilot_1));
        move_vehicle(autopilot_1, 0.1);
    }
    mission_data_list
}

/// Port of `(defun mission-file (north-current east-current) ...)`: the whole pipeline, which
/// always adds noise (the oracle composes the steps itself when noise is not wanted).
pub fn mission_file(
    north_current: f32,
    east_current: f32,
    trajectory: &[Segment],
    random: &mut dyn FnMut(f32) -> f32,
    output_stream: &mut dyn Write,
) -> io::Result<Vec<MissionElement>> {
    let mut autopilot_1 = initialize_mission(north_current, east_current, trajectory);
    let mut mission = execute_mission(&mut autopilot_1);
    tag_for_gps_fix(&mut mission);
    add_noise_to_mission_data(&mut mission, random);
    write_mission_data_to_file(&mission, output_stream)?;
    Ok(mission)
}

/// `(setf *trajectory* '(...))`: the thesis mission; components are time, speed,
/// heading-rate, depth, and roll-rate.
///
/// QUIRK(L10): chapter III's prose and this list differ (e.g. the prose surfaces at 240 s and
/// dives at 260 s; the list surfaces at 280 s); the list is what ran.
pub const TRAJECTORY: [Segment; 18] = [
    Segment::new(0.0, 3.0, 0.0, 0.0, 0.0),
    Segment::new(1.0, 3.0, 0.1, 0.0, 0.0),
    Segment::new(2.0, 3.0, 0.1, 0.0, 0.0),
    Segment::new(11.0, 3.0, 0.0, 0.5, 0.0),
    Segment::new(41.0, 3.0, 0.0, 0.5, 0.09),
    Segment::new(43.0, 3.0, 0.0, 0.5, -0.09),
    Segment::new(45.0, 3.0, 0.0, 0.5, 0.0),
    Segment::new(90.0, 3.0, 0.0, 0.0, 0.0),
    Segment::new(120.0, 3.0, 0.0, 0.5, 0.0),
    Segment::new(150.0, 3.0, -0.1, 0.5, 0.0),
    Segment::new(170.0, 3.0, 0.0, 0.5, 0.0),
    Segment::new(190.0, 3.0, 0.0, 0.0, 0.0),
    Segment::new(220.0, 3.0, 0.0, 0.5, 0.0),
    Segment::new(230.0, 3.0, 0.0, 0.5, -0.09),
    Segment::new(232.0, 3.0, 0.0, 0.5, 0.09),
    Segment::new(234.0, 3.0, 0.0, 0.5, 0.0),
    Segment::new(280.0, 3.0, 0.0, 0.0, 0.0),
    Segment::end(300.0),
];

/// Port of `(defun write-mission-data-to-file () ...)`: `traject.dat`.
///
/// QUIRK(PA8): the printed format string has 3 directives for 16 arguments; the port writes
/// 15 × `~S ~t ` then `~D ~%` (INTERPRETATION.md PA8). `~S` of a single-float is its shortest
/// round-trip decimal; the port writes the shortest `f32` form.
/// QUIRK(L12): of two equally close shortest decimals SBCL prints the upper one, as Rust's
/// shortest `f32` formatting does (`ryu` would take the even one).
/// QUIRK(L13): an integer zero of the LISP data is written `0.0` here and `0` by Lisp: the
/// same number.
pub fn write_mission_data_to_file(
    mission: &[MissionElement],
    output_stream: &mut dyn Write,
) -> io::Result<()> {
    for element in mission {
        for value in &element[..15] {
            write!(output_stream, "{value:?}   ")?;
        }
        writeln!(output_stream, "{} ", element[15] as i32)?;
    }
    Ok(())
}

/// Port of `(defun write-filtered-data-to-file () ...)`: `estimate.dat`, time, north and
/// east of each state vector. Printed in perfect-autopilot.cl, called by `test-filter`.
///
/// QUIRK(PA10): the printed format has 4 directives for 3 arguments, an error in any Common
/// Lisp; the port writes the three printed arguments as `~f ~t ~f ~t ~f ~%`.
pub fn write_filtered_data_to_file(
    estimated_trajectory: &[[f32; 13]],
    output_stream: &mut dyn Write,
) -> io::Result<()> {
    for element in estimated_trajectory {
        writeln!(
            output_stream,
            "{}   {}   {} ",
            format_f(element[0]),
            format_f(element[9]),
            format_f(element[10])
        )?;
    }
    Ok(())
}

/// `~F` with no parameters: the shortest digits, in positional notation, with a decimal point.
fn format_f(x: f32) -> String {
    let s = format!("{x}");
    if s.contains('.') || !x.is_finite() {
        s
    } else {
        s + ".0"
    }
}

/// Port of `(defun tag-for-GPS-fix (dataList) ...)`: sets the 16th element.
///
/// QUIRK(L2): a record is a fix when depth < .25 and the fractional part of the drifting
/// single-float time is < .1, which is why a fix lands at 3.0999992.
pub fn tag_for_gps_fix(data_list: &mut [MissionElement]) {
    for element in data_list {
        let (_part1, part2) = truncate(element[0]);
        element[15] = if element[11] < 0.25 && part2 < 0.1 {
            1.0
        } else {
            0.0
        };
    }
}

/// Port of `(defun add-noise-to-mission-data (dataList) ...)`: uniform noise on the
/// accelerometers (±.3, ±.3, ±.6), the rate gyros (±.005) and the compass (±.034 rad).
///
/// QUIRK(L9): `random` stands for Common Lisp's `(random limit)`, a uniform single-float in
/// [0, limit). Allegro CL's generator cannot be reproduced; the oracle supplies a seeded ChaCha
/// stream, called in the order of the LISP (ax ay az p q r heading, record by record).
pub fn add_noise_to_mission_data(
    data_list: &mut [MissionElement],
    random: &mut dyn FnMut(f32) -> f32,
) {
    for element in data_list {
        element[1] += 0.3 - random(0.6);
        element[2] += 0.3 - random(0.6);
        element[3] += 0.6 - random(1.2);
        element[4] += 0.005 - random(0.01);
        element[5] += 0.005 - random(0.01);
        element[6] += 0.005 - random(0.01);
        element[7] += 0.034 - random(0.068);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn thesis_mission() -> Vec<MissionElement> {
        let mut autopilot = initialize_mission(0.5, 1.0, &TRAJECTORY);
        let mut mission = execute_mission(&mut autopilot);
        tag_for_gps_fix(&mut mission);
        mission
    }

    #[test]
    fn first_records_are_hand_worked() {
        let m = thesis_mission();
        assert_eq!(m.len(), 3000);
        // t = 0: at rest, ax = 1·(3 − 0) + g·sin 0, az = −g.
        assert_eq!(
            m[0],
            [0.0, 3.0, 0.0, -32.2185, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
        );
        // t = .1: u = 0 + 3·.1 = .3; ax = 3 − .3 = 2.7 (after the move, L4); x = .1·(.5 + 0)...
        assert_eq!(m[1][0], 0.1);
        assert_eq!(m[1][8], 0.3);
        assert_eq!(m[1][1], 3.0 - 0.3f32);
        // posture uses the speed set in this move: x = 0 + .1·(.5 + .3).
        assert_eq!(m[1][9], 0.1f32 * (0.5f32 + 0.3f32));
        assert_eq!(m[1][10], 0.1f32 * 1.0);
    }

    #[test]
    fn update_segment_advances_one_segment_per_step() {
        let trajectory = [
            Segment::new(0.0, 3.0, 0.0, 0.0, 0.0),
            Segment::new(0.0, 2.0, 0.0, 0.0, 0.0),
            Segment::new(0.0, 1.0, 0.0, 0.0, 0.0),
            Segment::end(1.0),
        ];
        let mut autopilot = initialize_mission(0.0, 0.0, &trajectory);
        // initialize-mission's zero-length move already took segment 2.
        assert_eq!(autopilot.current_trajectory_segment.speed, Some(2.0));
        move_vehicle(&mut autopilot, 0.1);
        assert_eq!(autopilot.current_trajectory_segment.speed, Some(1.0));
    }

    #[test]
    fn time_is_a_running_single_float_sum_and_fix_at_3_0999992() {
        let m = thesis_mission();
        let mut t = 0.0f32;
        for (k, e) in m.iter().enumerate().skip(1) {
            t += 0.1;
            assert_eq!(e[0], t, "record {k}");
        }
        assert_eq!(m[31][0], 3.0999992);
        assert_eq!(m[31][15], 1.0);
        assert_eq!(m[30][15], 0.0);
        assert_eq!(m.iter().filter(|e| e[15] == 1.0).count(), 91);
        // Fixes only while surfaced.
        assert!(m.iter().filter(|e| e[15] == 1.0).all(|e| e[11] < 0.25));
    }

    /// Both tests are strict: depth exactly .25 or a fraction exactly .1 is not a fix (the
    /// simulated missions never hit either edge, so only this test pins them).
    #[test]
    fn gps_fix_needs_depth_below_a_quarter_and_fraction_below_a_tenth() {
        let mut e = [[0.0f32; 16]; 5];
        for (element, (time, depth)) in e.iter_mut().zip([
            (3.0, 0.2499),
            (3.0, 0.25),
            (3.0999, 0.0),
            (3.1, 0.0),
            (0.1, 0.0),
        ]) {
            element[0] = time;
            element[11] = depth;
            element[15] = 7.0;
        }
        tag_for_gps_fix(&mut e);
        // 3.1f32 is 3.0999999, fraction .099999905 < .1; .1f32's fraction is .1f32 itself.
        assert_eq!(e.map(|x| x[15]), [1.0, 0.0, 1.0, 1.0, 0.0]);
    }

    #[test]
    fn noise_is_drawn_in_lisp_order_and_spares_speed_and_gps() {
        let mut m = thesis_mission()[..2].to_vec();
        let clean = m.clone();
        let mut calls = vec![];
        add_noise_to_mission_data(&mut m, &mut |limit| {
            calls.push(limit);
            limit / 2.0
        });
        assert_eq!(calls, [0.6, 0.6, 1.2, 0.01, 0.01, 0.01, 0.068].repeat(2));
        for (a, b) in m.iter().zip(&clean) {
            assert_eq!(a[0], b[0]);
            assert_eq!(a[8..], b[8..]);
        }
    }

    #[test]
    fn mission_file_writes_sixteen_columns() {
        let mut out = vec![];
        let m = mission_file(0.5, 1.0, &TRAJECTORY, &mut |_| 0.0, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(text.lines().count(), m.len());
        assert!(text.lines().all(|l| l.split_whitespace().count() == 16));
        assert!(text
            .starts_with("0.0   3.3   0.3   -31.618498   0.005   0.005   0.005   0.034   0.0   "));
        let mut est = vec![];
        write_filtered_data_to_file(&[[0.0; 13]], &mut est).unwrap();
        assert_eq!(String::from_utf8(est).unwrap(), "0.0   0.0   0.0 \n");
    }
}
