//! The mission simulator: a rigid body steered by the perfect autopilot of chapter III C.1
//! (equations 1–14) through trajectory segments, with true sensor outputs; noise and GPS
//! availability are in [`crate::noise`].

use nalgebra::{Vector3, Vector6};

use crate::filter::{euler_rate_matrix, rotation_matrix, GRAVITY};

/// A commanded segment: from `time` on, hold `speed`, turn at `heading_rate`, go to `depth`
/// and roll at `roll_rate`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    pub speed: f64,
    pub heading_rate: f64,
    pub depth: f64,
    pub roll_rate: f64,
}

/// A trajectory segment; `command: None` ends the mission at `time`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub time: f64,
    pub command: Option<Command>,
}

/// The autopilot gains of perfect-autopilot.cl.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutopilotGains {
    /// K1 of equation (1): the first-order speed lag, 1/s.
    pub speed_lag: f64,
    /// K_rate of equation (14).
    pub dive_angle_error: f64,
    /// K_dive of equation (13).
    pub depth_error: f64,
}

impl Default for AutopilotGains {
    fn default() -> Self {
        AutopilotGains {
            speed_lag: 1.0,
            dive_angle_error: 0.8,
            depth_error: -0.08,
        }
    }
}

/// How the mission clock advances.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// `t = k·Δt`.
    Exact,
    /// As the LISP: a running single-float sum of `Δt` (QUIRK L2), for comparisons with
    /// `sim-lisp`.
    LispSingleSum,
}

/// Simulator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    pub segments: Vec<Segment>,
    /// Water current (north, east), ft/s.
    pub current: (f64, f64),
    pub time_step: f64,
    pub clock: Clock,
    pub gains: AutopilotGains,
}

/// One sample of the true motion and the ideal sensors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrueSample {
    pub time: f64,
    /// The time as the LISP clock would hold it (equal to `time` for [`Clock::Exact`]).
    pub lisp_time: f32,
    /// Specific force in body axes (equations 10–12), ft/s².
    pub specific_force: Vector3<f64>,
    /// Body rates (p, q, r).
    pub body_rates: Vector3<f64>,
    /// Speed through the water.
    pub water_speed: f64,
    /// Posture (north, east, depth, φ, θ, ψ).
    pub posture: Vector6<f64>,
}

/// Runs the perfect autopilot: a sample at rest at t = 0, then one after every step until a
/// step reaches the closing segment.
pub fn simulate(config: &Config) -> Vec<TrueSample> {
    assert!(
        config.segments.len() >= 2 && config.segments.last().is_some_and(|s| s.command.is_none()),
        "segments end with a closing segment"
    );
    let g = GRAVITY;
    let k = config.gains;
    let mut posture = Vector6::<f64>::zeros();
    let mut u = 0.0;
    let mut rates = Vector3::<f64>::zeros();
    let mut segment = 0;
    let mut step = 0u64;
    let mut lisp_time = 0.0f32;
    let mut samples =
        Vec::with_capacity((config.segments.last().unwrap().time / config.time_step) as usize + 2);
    let command = |s: usize| config.segments[s].command;
    let mut time = 0.0;
    loop {
        let c = command(segment).expect("a running segment");
        let (theta, phi) = (posture[4], posture[3]);
        samples.push(TrueSample {
            time,
            lisp_time,
            // Equations (10)–(12) with u̇ = K(u_c − u) at the sample instant.
            specific_force: Vector3::new(
                k.speed_lag * (c.speed - u) + g * theta.sin(),
                u * rates.z - g * theta.cos() * phi.sin(),
                -u * rates.y - g * theta.cos() * phi.cos(),
            ),
            body_rates: rates,
            water_speed: u,
            posture,
        });
        // Advance the clock and take the segment that is due.
        step += 1;
        lisp_time += config.time_step as f32;
        time = match config.clock {
            Clock::Exact => step as f64 * config.time_step,
            Clock::LispSingleSum => lisp_time as f64,
        };
        while segment + 1 < config.segments.len() && time >= config.segments[segment + 1].time {
            segment += 1;
            if command(segment).is_none() {
                return samples;
            }
        }
        let c = command(segment).expect("a running segment");
        // Commanded velocity (equations 1, 13, 14), then one Euler step of the posture
        // with the new velocity.
        u += k.speed_lag * (c.speed - u) * config.time_step;
        let desired_dive_angle = k.depth_error * (c.depth - posture[2]);
        rates = Vector3::new(
            c.roll_rate,
            k.dive_angle_error * (desired_dive_angle - posture[4]),
            c.heading_rate,
        );
        let (phi, theta, psi) = (posture[3], posture[4], posture[5]);
        let linear = rotation_matrix(phi, theta, psi) * Vector3::new(u, 0.0, 0.0)
            + Vector3::new(config.current.0, config.current.1, 0.0);
        let angular = euler_rate_matrix(phi, theta) * rates;
        posture += Vector6::new(
            linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
        ) * config.time_step;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn straight_run_hand_worked() {
        let c = Command {
            speed: 3.0,
            heading_rate: 0.0,
            depth: 0.0,
            roll_rate: 0.0,
        };
        let config = Config {
            segments: vec![
                Segment {
                    time: 0.0,
                    command: Some(c),
                },
                Segment {
                    time: 1.0,
                    command: None,
                },
            ],
            current: (0.5, 1.0),
            time_step: 0.1,
            clock: Clock::Exact,
            gains: AutopilotGains::default(),
        };
        let s = simulate(&config);
        assert_eq!(s.len(), 10);
        assert_eq!(s[0].specific_force, Vector3::new(3.0, 0.0, -GRAVITY));
        // u = 0.3 after one step; x = 0.1·(0.3 + 0.5), ax = 1·(3 − 0.3).
        assert_abs_diff_eq!(s[1].water_speed, 0.3, epsilon = 1e-15);
        assert_abs_diff_eq!(s[1].posture[0], 0.08, epsilon = 1e-15);
        assert_abs_diff_eq!(s[1].specific_force.x, 2.7, epsilon = 1e-15);
        assert_abs_diff_eq!(s[1].posture[1], 0.1, epsilon = 1e-15);
    }
}
