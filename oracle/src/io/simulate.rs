//! Mission generators: `sim-lisp` (the literal port of perfect-autopilot.cl and
//! euler-angle-rigid-body.cl) and, with the reference crate, `sim-ref`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sans_port::perfect_autopilot as pa;

use crate::io::mission::{Mission, MissionRecord};
use crate::io::segments::{single_segments, TrajectorySegment};

/// The thesis's two noise choices for `sim-lisp`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThesisNoise {
    None,
    /// `add-noise-to-mission-data`: uniform noise drawn from ChaCha8 (see [`lisp_random`]).
    Thesis,
}

/// A current given on the command line, kept as text so each generator reads it as its own
/// language would.
#[derive(Debug, Clone, PartialEq)]
pub struct Current {
    pub north: String,
    pub east: String,
}

impl Current {
    pub fn thesis_calm() -> Self {
        Current { north: "0.5".into(), east: "1.0".into() }
    }
    pub fn parse_checked(&self) -> anyhow::Result<(f64, f64)> {
        let p = |name: &str, t: &str| -> anyhow::Result<f64> {
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() && v.abs() <= 100.0 => Ok(v),
                _ => anyhow::bail!(
                    "--{name}: expected a current in ft/s with |value| ≤ 100, found `{t}`"
                ),
            }
        };
        Ok((p("current-north", &self.north)?, p("current-east", &self.east)?))
    }
}

/// The RNG that stands for Common Lisp's `(random limit)`: ChaCha8 (`rand_chacha` 0.3) seeded
/// with `seed_from_u64(seed)`, each call `gen_range(0.0..limit)` as `f32`. Allegro CL's own
/// generator (and so the thesis's noise draw) cannot be reproduced.
pub fn lisp_random(seed: u64) -> impl FnMut(f32) -> f32 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    move |limit: f32| rng.gen_range(0.0..limit)
}

/// `sim-lisp`: `initialize-mission`, `execute-mission`, `tag-for-GPS-fix` and (optionally)
/// `add-noise-to-mission-data`, as `mission-file` composes them.
pub fn sim_lisp(
    trajectory: &[TrajectorySegment],
    current: &Current,
    noise: ThesisNoise,
    seed: u64,
) -> anyhow::Result<Mission> {
    current.parse_checked()?;
    let north: f32 = current.north.parse()?;
    let east: f32 = current.east.parse()?;
    let segments = single_segments(trajectory);
    let mut autopilot = pa::initialize_mission(north, east, &segments);
    let mut data = pa::execute_mission(&mut autopilot);
    pa::tag_for_gps_fix(&mut data);
    if noise == ThesisNoise::Thesis {
        pa::add_noise_to_mission_data(&mut data, &mut lisp_random(seed));
    }
    if let Some((k, _)) = data.iter().enumerate().find(|(_, e)| e.iter().any(|x| !x.is_finite())) {
        anyhow::bail!(
            "sim-lisp: record {k} is not finite (the trajectory drives the body out of range)"
        );
    }
    Ok(Mission { records: data.into_iter().map(MissionRecord::from_single).collect() })
}

/// `sim-ref`: the reference simulator with a sensor model.
pub fn sim_ref(
    trajectory: &[TrajectorySegment],
    current: &Current,
    noise: &sans_reference::noise::NoiseModel,
    clock: sans_reference::simulator::Clock,
) -> anyhow::Result<Mission> {
    Ok(sim_ref_with_truth(trajectory, current, noise, clock)?.0)
}

/// `sim-ref`, with the true track (time, north, east) at every record: on a fix record the
/// mission's position fields carry the noisy GPS measurement, the truth does not.
pub fn sim_ref_with_truth(
    trajectory: &[TrajectorySegment],
    current: &Current,
    noise: &sans_reference::noise::NoiseModel,
    clock: sans_reference::simulator::Clock,
) -> anyhow::Result<(Mission, crate::io::truth::TruthRows)> {
    use sans_reference::noise::NoiseSource;
    use sans_reference::simulator::{simulate, AutopilotGains, Clock, Command, Config, Segment};
    noise.validate().map_err(|e| anyhow::anyhow!("noise model: {e}"))?;
    let (north, east) = current.parse_checked()?;
    let segments = trajectory
        .iter()
        .map(|s| Segment {
            time: s.time,
            command: s.speed.map(|speed| Command {
                speed,
                heading_rate: s.heading_rate,
                depth: s.depth,
                roll_rate: s.roll_rate,
            }),
        })
        .collect();
    let config = Config {
        segments,
        current: (north, east),
        time_step: 0.1,
        clock,
        gains: AutopilotGains::default(),
    };
    let samples = simulate(&config);
    let mut source = NoiseSource::new(*noise);
    let gps = noise.gps;
    let every = (gps.interval / config.time_step).round().max(1.0) as usize;
    let mut records = Vec::with_capacity(samples.len());
    let mut truth = Vec::with_capacity(samples.len());
    let mut previous_time = 0.0;
    for (k, s) in samples.iter().enumerate() {
        let dt = if k == 0 { config.time_step } else { s.time - previous_time };
        previous_time = s.time;
        let surfaced = s.posture[2] < gps.surface_depth;
        let opportunity = match clock {
            Clock::Exact => k % every == 0,
            // The LISP's tag-for-GPS-fix: the fractional part of the single-float time.
            Clock::LispSingleSum => (s.lisp_time - s.lisp_time.trunc()) < 0.1,
        };
        let fix = surfaced && opportunity && source.gps_survives();
        let values = noisy_record(s, &mut |i| source.error(i, dt), fix);
        if values.iter().any(|v| !v.is_finite()) {
            anyhow::bail!(
                "sim-ref: record {k} is not finite (the trajectory drives the body out of range)"
            );
        }
        records.push(MissionRecord::from_wide(values));
        truth.push((s.time, s.posture[0], s.posture[1]));
    }
    Ok((Mission { records }, truth))
}

/// One mission record of a true sample: every sensor with its error added, the position
/// fields with the GPS error on a fix record. Every sensor's error advances every sample (its
/// random walk too), in the order of `sensor`.
fn noisy_record(
    s: &sans_reference::simulator::TrueSample,
    error: &mut dyn FnMut(usize) -> f64,
    fix: bool,
) -> [f64; 16] {
    use sans_reference::noise::sensor;
    let (gps_north, gps_east) = (error(sensor::GPS_NORTH), error(sensor::GPS_EAST));
    let (f, w) = (s.specific_force, s.body_rates);
    [
        s.time,
        f.x + error(sensor::AX),
        f.y + error(sensor::AY),
        f.z + error(sensor::AZ),
        w.x + error(sensor::P),
        w.y + error(sensor::Q),
        w.z + error(sensor::R),
        s.posture[5] + error(sensor::HEADING),
        s.water_speed + error(sensor::WATER_SPEED),
        s.posture[0] + if fix { gps_north } else { 0.0 },
        s.posture[1] + if fix { gps_east } else { 0.0 },
        s.posture[2],
        s.posture[3],
        s.posture[4],
        s.posture[5],
        fix as u8 as f64,
    ]
}

/// Reads a `--noise-model` TOML file.
pub fn read_noise_model(
    path: &std::path::Path,
) -> anyhow::Result<sans_reference::noise::NoiseModel> {
    use anyhow::Context;
    let text = crate::io::bounded::read_to_string(path, crate::io::bounded::SMALL)?;
    let model: sans_reference::noise::NoiseModel = toml::from_str(&text)
        .with_context(|| format!("{}: not a valid noise model", path.display()))?;
    model.validate().map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(model)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::segments::thesis_trajectory;
    use approx::assert_abs_diff_eq;

    #[test]
    fn noise_is_reproducible_and_seeded() {
        let t = thesis_trajectory();
        let a = sim_lisp(&t, &Current::thesis_calm(), ThesisNoise::Thesis, 7).unwrap();
        let b = sim_lisp(&t, &Current::thesis_calm(), ThesisNoise::Thesis, 7).unwrap();
        let c = sim_lisp(&t, &Current::thesis_calm(), ThesisNoise::Thesis, 8).unwrap();
        let clean = sim_lisp(&t, &Current::thesis_calm(), ThesisNoise::None, 7).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        for (n, c) in a.records.iter().zip(&clean.records) {
            assert_abs_diff_eq!(n.single[1], c.single[1], epsilon = 0.3 + 1e-5);
            assert_abs_diff_eq!(n.single[3], c.single[3], epsilon = 0.6 + 1e-5);
            assert_abs_diff_eq!(n.single[7], c.single[7], epsilon = 0.034 + 1e-6);
            assert_eq!(n.single[8..], c.single[8..], "no noise on water speed, position or GPS");
        }
        assert!(Current { north: "x".into(), east: "1".into() }.parse_checked().is_err());
    }
}
