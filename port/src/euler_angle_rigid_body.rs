//! Port of euler-angle-rigid-body.cl (R. B. McGhee), thesis Appendix B.C: a rigid body moving
//! in an irrotational medium with a constant linear velocity (current) over a flat earth.

use crate::robot_kinematics::{
    body_rate_to_euler_rate_matrix, homogeneous_transform, post_multiply, rotation_matrix,
    scalar_multiply, unit_matrix, vector_add,
};

/// `(defconstant *gravity* 32.2185)`, a single-float.
pub const GRAVITY: f32 = 32.2185;

/// Port of `(defclass rigid-body () ...)`. Slots keep their LISP names; a slot that LISP leaves
/// unbound, or that can hold `nil`, is an `Option`.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    /// The vector (xe ye ze phi theta psi).
    pub posture: [f32; 6],
    /// The vector (xe-dot ye-dot ze-dot phi-dot theta-dot psi-dot).
    pub posture_rate: Option<[f32; 6]>,
    /// The six-vector (u v w p q r) in body coordinates; `nil` once the autopilot has no
    /// commanded speed (the end of the mission).
    pub velocity: Option<[f32; 6]>,
    /// The vector (u-dot v-dot w-dot p-dot q-dot r-dot).
    pub velocity_growth_rate: Option<[f32; 6]>,
    /// The vector (Fx Fy Fz L M N) in body coordinates.
    pub forces_and_torques: [f32; 6],
    /// The vector (Ix Iy Iz) in principal axis coordinates.
    pub moments_of_inertia: [f32; 3],
    pub mass: f32,
    /// (x y z 1) in body coord for each node. Starts with (0 0 0 1).
    pub node_list: Vec<[f32; 4]>,
    pub polygon_list: Vec<Vec<usize>>,
    /// (x y z 1) in earth coord for each node in node-list.
    pub transformed_node_list: Option<Vec<[f32; 4]>>,
    pub h_matrix: [[f32; 4]; 4],
    pub medium_north_velocity: f32,
    pub medium_east_velocity: f32,
    /// `get-internal-real-time` at `initialize`; never read by the mission.
    pub time_stamp: Option<u128>,
}

impl Default for RigidBody {
    /// The slot `:initform`s of the class.
    fn default() -> Self {
        let unit = unit_matrix(4);
        RigidBody {
            posture: [0.0; 6],
            posture_rate: None,
            velocity: Some([1.0, 1.0, 1.0, 0.1, 0.1, 0.1]),
            velocity_growth_rate: None,
            forces_and_torques: [0.0, 0.0, -GRAVITY, 0.0, 0.0, 0.0],
            moments_of_inertia: [1.0, 1.0, 1.0],
            mass: 1.0,
            // Defines a simple "airplane" as default rigid body.
            node_list: vec![
                [0.0, 0.0, 0.0, 1.0],
                [4.0, 0.0, 0.0, 1.0],
                [2.0, 0.0, 0.0, 1.0],
                [-4.0, 0.0, 0.0, 1.0],
                [-5.0, 0.0, -2.0, 1.0],
                [-6.0, -1.5, -2.0, 1.0],
                [-6.0, 1.5, -2.0, 1.0],
                [-2.0, 6.0, -2.0, 1.0],
                [-2.0, -6.0, -2.0, 1.0],
                [-2.0, 0.0, 0.0, 1.0],
            ],
            polygon_list: vec![vec![1, 3, 4, 5, 4, 3], vec![4, 6], vec![7, 2, 8, 9]],
            transformed_node_list: None,
            h_matrix: std::array::from_fn(|i| std::array::from_fn(|j| unit[i][j])),
            medium_north_velocity: 0.0,
            medium_east_velocity: 0.0,
            time_stamp: None,
        }
    }
}

/// Port of `(defmethod initialize ((body rigid-body)) ...)`.
pub fn initialize(body: &mut RigidBody) {
    body.transformed_node_list = Some(body.node_list.clone());
    body.velocity_growth_rate = Some(update_velocity_growth_rate(body));
    body.posture_rate = Some(earth_velocity(body));
    body.time_stamp = Some(
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_millis())
            .unwrap_or(0),
    );
}

/// Port of `(defmethod move ((body rigid-body) azimuth elevation roll x y z) ...)`.
pub fn r#move(
    body: &mut RigidBody,
    azimuth: f32,
    elevation: f32,
    roll: f32,
    x: f32,
    y: f32,
    z: f32,
) {
    body.posture = [x, y, z, roll, elevation, azimuth];
    body.h_matrix = homogeneous_transform(azimuth, elevation, roll, x, y, z);
    transform_node_list(body);
}

/// Port of `(defmethod get-delta-t ((body rigid-body)) 0.1)`; the real-time version is
/// commented out in the original.
pub fn get_delta_t(_body: &RigidBody) -> f32 {
    0.1
}

/// Port of `(defmethod update-rigid-body ((body rigid-body)) ...)`. Euler integration.
pub fn update_rigid_body(body: &mut RigidBody) {
    let delta_t = get_delta_t(body);
    update_posture(body, delta_t);
    let p = body.posture;
    body.h_matrix = homogeneous_transform(p[5], p[4], p[3], p[0], p[1], p[2]);
    transform_node_list(body);
    update_velocity(body, delta_t);
    // The LISP calls it for its side effect (the `setf` inside); the value is discarded.
    body.velocity_growth_rate = Some(update_velocity_growth_rate(body));
}

/// Port of `(defmethod update-velocity-growth-rate ((body rigid-body)) ...)`: equations (2)–(4)
/// and Euler's equations for the rotation. Assumes principal axis coordinates with origin at the
/// center of gravity of the body.
///
/// QUIRK(RB1): each gravity line is printed with one `)` too many; the port reads gravity as
/// the fourth addend of each sum (INTERPRETATION.md RB1a-d).
#[allow(
    clippy::neg_multiply,
    reason = "the LISP's `(* -1 w q)`, kept as written"
)]
pub fn update_velocity_growth_rate(body: &RigidBody) -> [f32; 6] {
    let [fx, fy, fz, l, m, n] = body.forces_and_torques;
    let [u, v, w, p, q, r] = body
        .velocity
        .expect("update-velocity-growth-rate needs a velocity");
    let [ix, iy, iz] = body.moments_of_inertia;
    let h3 = body.h_matrix[2];
    [
        v * r + -1.0 * w * q + fx / body.mass + GRAVITY * h3[0],
        w * p + -1.0 * u * r + fy / body.mass + GRAVITY * h3[1],
        u * q + -1.0 * v * p + fz / body.mass + GRAVITY * h3[2],
        ((iy - iz) * q * r + l) / ix,
        ((iz - ix) * r * p + m) / iy,
        ((ix - iy) * p * q + n) / iz,
    ]
}

/// Port of `(defmethod update-velocity ((body rigid-body) delta-t) ...)`. Euler integration.
pub fn update_velocity(body: &mut RigidBody, delta_t: f32) {
    let velocity = body.velocity.expect("update-velocity needs a velocity");
    let growth = body
        .velocity_growth_rate
        .expect("update-velocity needs a growth rate");
    body.velocity = Some(vector_add(&velocity, &scalar_multiply(delta_t, &growth)));
}

/// Port of `(defmethod update-posture ((body rigid-body) delta-t) ...)`. Euler integration.
#[inline]
pub fn update_posture(body: &mut RigidBody, delta_t: f32) {
    let posture_rate = earth_velocity(body);
    body.posture_rate = Some(posture_rate);
    body.posture = vector_add(&body.posture, &scalar_multiply(delta_t, &posture_rate));
}

/// Port of `(defmethod transform-node-list ((body rigid-body)) ...)`. The result only feeds
/// the (commented-out) strobe camera; it is kept because the mission computes it every step.
pub fn transform_node_list(body: &mut RigidBody) {
    let mut out = body.transformed_node_list.take().unwrap_or_default();
    out.clear();
    out.extend(
        body.node_list
            .iter()
            .map(|node| post_multiply(&body.h_matrix, node)),
    );
    body.transformed_node_list = Some(out);
}

/// Port of `(defmethod earth-velocity ((body rigid-body)) ...)`: the posture rate, from the
/// body velocity rotated to earth axes plus the medium's velocity, and the Euler rates.
#[inline]
pub fn earth_velocity(body: &RigidBody) -> [f32; 6] {
    let velocity = body.velocity.expect("earth-velocity needs a velocity");
    let linear_velocity = [velocity[0], velocity[1], velocity[2]];
    let rotational_velocity = [velocity[3], velocity[4], velocity[5]];
    let posture = body.posture;
    let r_matrix = rotation_matrix(posture[5], posture[4], posture[3]);
    let current_vector = [body.medium_north_velocity, body.medium_east_velocity, 0.0];
    let linear_earth_velocity =
        vector_add(&current_vector, &post_multiply(&r_matrix, &linear_velocity));
    let t_matrix = body_rate_to_euler_rate_matrix(posture[5], posture[4], posture[3]);
    let rotational_earth_velocity = post_multiply(&t_matrix, &rotational_velocity);
    let [a, b, c] = linear_earth_velocity;
    let [d, e, f] = rotational_earth_velocity;
    [a, b, c, d, e, f]
}

/// Port of `(defun test-rigid-body () ...)`: twenty Euler steps of the default body.
pub fn test_rigid_body() -> RigidBody {
    let mut airplane_1 = RigidBody::default();
    initialize(&mut airplane_1);
    for _ in 0..20 {
        update_rigid_body(&mut airplane_1);
    }
    airplane_1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot_kinematics::homogeneous_transform;

    #[test]
    fn level_body_at_rest_feels_no_net_vertical_acceleration() {
        // Gravity from the H-matrix (+g down) cancels the default force (Fz = -g).
        let mut body = RigidBody {
            velocity: Some([0.0; 6]),
            ..RigidBody::default()
        };
        let rate = update_velocity_growth_rate(&body);
        assert_eq!(rate, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        body.velocity = Some([2.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        body.medium_north_velocity = 0.5;
        body.medium_east_velocity = 1.0;
        assert_eq!(earth_velocity(&body), [2.5, 1.0, 0.0, 0.0, 0.0, 0.0]);
        update_posture(&mut body, 0.1);
        assert_eq!(body.posture[..2], [0.25, 0.1]);
    }

    #[test]
    fn update_velocity_is_one_euler_step() {
        let mut body = RigidBody {
            velocity: Some([1.0, 2.0, 3.0, 0.5, 0.25, 0.125]),
            velocity_growth_rate: Some([10.0, -10.0, 0.0, 1.0, 2.0, -4.0]),
            ..RigidBody::default()
        };
        update_velocity(&mut body, 0.5);
        assert_eq!(body.velocity, Some([6.0, -3.0, 3.0, 1.0, 1.25, -1.875]));
    }

    #[test]
    fn velocity_growth_rate_hand_worked() {
        // Equations (2)–(4) with F/m and gravity from the H-matrix's third row, and Euler's
        // equations for the rotation, at values where every term counts.
        let body = RigidBody {
            velocity: Some([1.0, 2.0, 3.0, 0.5, 0.25, 0.125]),
            forces_and_torques: [4.0, -6.0, 8.0, 1.0, 2.0, 3.0],
            moments_of_inertia: [2.0, 4.0, 8.0],
            mass: 2.0,
            h_matrix: homogeneous_transform(0.3, 0.2, 0.1, 0.0, 0.0, 0.0),
            ..RigidBody::default()
        };
        let h = body.h_matrix[2];
        let (u, v, w, p, q, r) = (1.0f32, 2.0f32, 3.0f32, 0.5f32, 0.25f32, 0.125f32);
        assert_eq!(
            update_velocity_growth_rate(&body),
            [
                v * r + -w * q + 4.0 / 2.0 + GRAVITY * h[0],
                w * p + -u * r + -6.0 / 2.0 + GRAVITY * h[1],
                u * q + -v * p + 8.0 / 2.0 + GRAVITY * h[2],
                ((4.0 - 8.0) * q * r + 1.0) / 2.0,
                ((8.0 - 2.0) * r * p + 2.0) / 4.0,
                ((2.0 - 4.0) * p * q + 3.0) / 8.0,
            ]
        );
        // The first three by hand: 0.25 − 0.75 + 2 + g·(−sin 0.2), …
        let rate = update_velocity_growth_rate(&body);
        assert!((rate[0] - (1.5 - 32.2185 * (0.2f64).sin() as f32)).abs() < 1e-5);
        assert!(
            (rate[1] - (1.5 - 0.125 - 3.0 + 32.2185 * ((0.2f64).cos() * (0.1f64).sin()) as f32))
                .abs()
                < 1e-5
        );
        assert!(
            (rate[2] - (0.25 - 1.0 + 4.0 + 32.2185 * ((0.2f64).cos() * (0.1f64).cos()) as f32))
                .abs()
                < 1e-4
        );
    }

    #[test]
    fn move_sets_posture_and_transforms_nodes() {
        let mut body = RigidBody::default();
        r#move(&mut body, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0);
        assert_eq!(body.posture, [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]);
        let nodes = body.transformed_node_list.as_ref().unwrap();
        assert_eq!(nodes[1], [5.0, 2.0, 3.0, 1.0]);
    }

    #[test]
    fn one_update_step_is_hand_worked() {
        let mut body = RigidBody::default();
        initialize(&mut body);
        // At the origin R = T = I, so the posture rate is the velocity (1 1 1 .1 .1 .1);
        // v r − w q = 0, w p − u r = 0 and u q − v p − g + g = 0, so the velocity holds.
        update_rigid_body(&mut body);
        let r = 0.1f32 * 0.1f32; // single-float .1·.1 = 0.010000001
        assert_eq!(body.posture, [0.1, 0.1, 0.1, r, r, r]);
        assert_eq!(body.velocity, Some([1.0, 1.0, 1.0, 0.1, 0.1, 0.1]));
        assert_eq!(get_delta_t(&body), 0.1);
        let body = test_rigid_body();
        assert!(body.posture.iter().all(|x| x.is_finite()), "{body:?}");
        // Twenty steps of 0.1 s from (1 1 1 .1 .1 .1): the body has moved and turned (the
        // default forces and the gravity of the tilting body change the velocity).
        assert!(body.posture.iter().all(|x| *x != 0.0), "{:?}", body.posture);
        assert!((body.posture[5] - 0.22).abs() < 0.01, "{:?}", body.posture);
        assert!(body.time_stamp.is_some(), "initialize ran");
    }
}
