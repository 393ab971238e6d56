//! Sensor models for the simulator, as the thesis's future work asks: uniform (the thesis's
//! model), Gaussian white noise, a constant bias and a bias random walk on every sensor,
//! including the water-speed log and GPS; GPS availability when surfaced, at an interval,
//! with dropouts. Every sensor draws from its own ChaCha8 stream of one seed, so changing one
//! sensor's model leaves the others' draws as they were.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

/// The error model of one sensor: `bias + walk + N(0, gaussian²) + U(−uniform, uniform)`,
/// with `walk` a random walk of `random_walk`·√Δt per sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorNoise {
    /// Half-width of uniform noise.
    pub uniform: f64,
    /// Standard deviation of Gaussian white noise.
    pub gaussian: f64,
    /// Constant bias.
    pub bias: f64,
    /// Random-walk density (units per √s).
    pub random_walk: f64,
}

/// The largest noise magnitude a model may state, in the mission's units: far beyond any
/// sensor, and far from where drawing a uniform sample over `±x` overflows.
pub const MAX_NOISE: f64 = 1e6;

/// A number as a person writes it: `-1`, `0.5`, or `1e308` when very large or small.
fn readable(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

impl SensorNoise {
    pub fn uniform(half_width: f64) -> Self {
        SensorNoise {
            uniform: half_width,
            ..Default::default()
        }
    }

    fn check(&self, name: &str) -> Result<(), String> {
        for (what, v) in [
            ("uniform", self.uniform),
            ("gaussian", self.gaussian),
            ("random_walk", self.random_walk),
        ] {
            if !(v.is_finite() && (0.0..=MAX_NOISE).contains(&v)) {
                return Err(format!(
                    "{name}.{what}: expected a value in [0, {MAX_NOISE:e}], found {}",
                    readable(v)
                ));
            }
        }
        if !(self.bias.is_finite() && self.bias.abs() <= MAX_NOISE) {
            return Err(format!(
                "{name}.bias: expected a value in [-{MAX_NOISE:e}, {MAX_NOISE:e}], found {}",
                readable(self.bias)
            ));
        }
        Ok(())
    }
}

/// When GPS fixes are available.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpsModel {
    /// Seconds between fix opportunities.
    pub interval: f64,
    /// A fix is possible only above this depth, ft.
    pub surface_depth: f64,
    /// Probability that an opportunity is lost.
    pub dropout: f64,
    /// Error of the north and east coordinates, ft.
    pub north: SensorNoise,
    pub east: SensorNoise,
}

impl Default for GpsModel {
    /// The thesis: once a second while shallower than 0.25 ft, exact.
    fn default() -> Self {
        GpsModel {
            interval: 1.0,
            surface_depth: 0.25,
            dropout: 0.0,
            north: SensorNoise::default(),
            east: SensorNoise::default(),
        }
    }
}

/// A complete sensor model (the `--noise-model` TOML file).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseModel {
    pub seed: u64,
    pub ax: SensorNoise,
    pub ay: SensorNoise,
    pub az: SensorNoise,
    pub p: SensorNoise,
    pub q: SensorNoise,
    pub r: SensorNoise,
    pub heading: SensorNoise,
    pub water_speed: SensorNoise,
    pub gps: GpsModel,
}

impl NoiseModel {
    /// The thesis's uniform model (`add-noise-to-mission-data`).
    pub fn thesis(seed: u64) -> Self {
        NoiseModel {
            seed,
            ax: SensorNoise::uniform(0.3),
            ay: SensorNoise::uniform(0.3),
            az: SensorNoise::uniform(0.6),
            p: SensorNoise::uniform(0.005),
            q: SensorNoise::uniform(0.005),
            r: SensorNoise::uniform(0.005),
            heading: SensorNoise::uniform(0.034),
            ..Default::default()
        }
    }

    /// The sensors in stream order.
    fn sensors(&self) -> [(&'static str, SensorNoise); 10] {
        [
            ("ax", self.ax),
            ("ay", self.ay),
            ("az", self.az),
            ("p", self.p),
            ("q", self.q),
            ("r", self.r),
            ("heading", self.heading),
            ("water_speed", self.water_speed),
            ("gps.north", self.gps.north),
            ("gps.east", self.gps.east),
        ]
    }

    /// Checks every parameter; the message names the bad one.
    pub fn validate(&self) -> Result<(), String> {
        for (name, s) in self.sensors() {
            s.check(name)?;
        }
        let g = self.gps;
        if !(g.interval.is_finite() && g.interval > 0.0) {
            return Err(format!(
                "gps.interval: expected a time > 0, found {}",
                g.interval
            ));
        }
        if !(0.0..=1.0).contains(&g.dropout) {
            return Err(format!(
                "gps.dropout: expected a probability in [0, 1], found {}",
                g.dropout
            ));
        }
        if !g.surface_depth.is_finite() {
            return Err(format!(
                "gps.surface_depth: expected a finite depth, found {}",
                g.surface_depth
            ));
        }
        Ok(())
    }
}

/// The running state of the noise: one RNG and one random-walk value per sensor.
pub struct NoiseSource {
    model: NoiseModel,
    rngs: [ChaCha8Rng; 11],
    walks: [f64; 10],
}

/// Index of each sensor's stream.
pub mod sensor {
    pub const AX: usize = 0;
    pub const AY: usize = 1;
    pub const AZ: usize = 2;
    pub const P: usize = 3;
    pub const Q: usize = 4;
    pub const R: usize = 5;
    pub const HEADING: usize = 6;
    pub const WATER_SPEED: usize = 7;
    pub const GPS_NORTH: usize = 8;
    pub const GPS_EAST: usize = 9;
    /// The dropout draws.
    pub const GPS_DROPOUT: usize = 10;
}

impl NoiseSource {
    pub fn new(model: NoiseModel) -> Self {
        let rngs = std::array::from_fn(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(model.seed);
            rng.set_stream(i as u64 + 1);
            rng
        });
        NoiseSource {
            model,
            rngs,
            walks: [0.0; 10],
        }
    }

    /// The error of sensor `index` for one sample `dt` after the previous one.
    pub fn error(&mut self, index: usize, dt: f64) -> f64 {
        let s = self.model.sensors()[index].1;
        let rng = &mut self.rngs[index];
        if s.random_walk > 0.0 {
            self.walks[index] += Normal::new(0.0, s.random_walk * dt.sqrt())
                .expect("σ ≥ 0")
                .sample(rng);
        }
        let mut e = s.bias + self.walks[index];
        if s.gaussian > 0.0 {
            e += Normal::new(0.0, s.gaussian).expect("σ ≥ 0").sample(rng);
        }
        if s.uniform > 0.0 {
            e += rng.gen_range(-s.uniform..s.uniform);
        }
        e
    }

    /// Whether a fix opportunity survives the dropouts.
    pub fn gps_survives(&mut self) -> bool {
        self.model.gps.dropout == 0.0
            || self.rngs[sensor::GPS_DROPOUT].gen::<f64>() >= self.model.gps.dropout
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn a_bad_value_is_named_as_a_person_writes_it() {
        let cases = [
            (-1.0, "-1"),
            (0.5, "0.5"),
            (0.0, "0"),
            (123456.0, "123456"),
            (1e6, "1e6"),
            (-3e7, "-3e7"),
            (2e-5, "2e-5"),
            (1e308, "1e308"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (v, text) in cases {
            assert_eq!(readable(v), text);
        }
        let message = SensorNoise {
            gaussian: -0.5,
            ..Default::default()
        }
        .check("ax");
        assert_eq!(
            message,
            Err("ax.gaussian: expected a value in [0, 1e6], found -0.5".into())
        );
        let message = SensorNoise {
            bias: 2e9,
            ..Default::default()
        }
        .check("gps");
        assert_eq!(
            message,
            Err("gps.bias: expected a value in [-1e6, 1e6], found 2e9".into())
        );
    }

    #[test]
    fn streams_are_independent_and_seeded() {
        let mut a = NoiseSource::new(NoiseModel::thesis(1));
        let mut model = NoiseModel::thesis(1);
        model.heading = SensorNoise {
            gaussian: 1.0,
            ..Default::default()
        };
        let mut b = NoiseSource::new(model);
        for _ in 0..100 {
            assert_eq!(a.error(sensor::AX, 0.1), b.error(sensor::AX, 0.1));
            let e = a.error(sensor::AZ, 0.1);
            assert!(e.abs() <= 0.6);
            b.error(sensor::AZ, 0.1);
        }
        let mut c = NoiseSource::new(NoiseModel::thesis(2));
        assert_ne!(
            NoiseSource::new(NoiseModel::thesis(1)).error(0, 0.1),
            c.error(0, 0.1)
        );
    }

    #[test]
    fn bias_and_walk_statistics() {
        let model = NoiseModel {
            water_speed: SensorNoise {
                bias: 0.2,
                random_walk: 0.01,
                ..Default::default()
            },
            ..Default::default()
        };
        let mut s = NoiseSource::new(model);
        let errors: Vec<f64> = (0..10_000)
            .map(|_| s.error(sensor::WATER_SPEED, 0.1))
            .collect();
        // After 1000 s the walk's σ is 0.01·√1000 ≈ 0.32; the mean error stays near the bias
        // plus a walk of that size.
        assert!(errors.iter().all(|e| (e - 0.2).abs() < 2.0));
        assert_abs_diff_eq!(errors[0], 0.2, epsilon = 0.05);
        assert!(NoiseModel {
            gps: GpsModel {
                dropout: 2.0,
                ..Default::default()
            },
            ..Default::default()
        }
        .validate()
        .is_err());
        assert!(NoiseModel {
            ax: SensorNoise {
                gaussian: -1.0,
                ..Default::default()
            },
            ..Default::default()
        }
        .validate()
        .unwrap_err()
        .contains("ax.gaussian"));
    }

    /// The sensor's own stream, as `NoiseSource::new` seeds it.
    fn stream(seed: u64, index: usize) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index as u64 + 1);
        rng
    }

    #[test]
    fn every_term_is_drawn_by_hand_from_its_own_stream() {
        let model = NoiseModel {
            seed: 3,
            water_speed: SensorNoise {
                bias: 0.2,
                random_walk: 0.01,
                ..Default::default()
            },
            heading: SensorNoise {
                gaussian: 0.5,
                ..Default::default()
            },
            ax: SensorNoise::uniform(0.3),
            ..Default::default()
        };
        let mut s = NoiseSource::new(model);
        // Walk: one N(0, σ·√dt) step a sample, added to the bias. White noise: one N(0, σ²)
        // draw. Uniform: one draw in [−w, w). A zero term draws nothing, so each stream
        // holds exactly these draws.
        let (mut walk_rng, mut white_rng, mut uniform_rng) = (
            stream(3, sensor::WATER_SPEED),
            stream(3, sensor::HEADING),
            stream(3, sensor::AX),
        );
        let mut walk = 0.0;
        for _ in 0..100 {
            walk += Normal::new(0.0, 0.01 * 0.1f64.sqrt())
                .unwrap()
                .sample(&mut walk_rng);
            assert_eq!(s.error(sensor::WATER_SPEED, 0.1), 0.2 + walk);
            assert_eq!(
                s.error(sensor::HEADING, 0.1),
                Normal::new(0.0, 0.5).unwrap().sample(&mut white_rng)
            );
            assert_eq!(s.error(sensor::AX, 0.1), uniform_rng.gen_range(-0.3..0.3));
        }
        assert!(walk.abs() > 1e-3);
        // And the white noise has its σ: 10 000 draws within 5 % of 0.5 (standard error 0.7 %).
        let n = 10_000;
        let sigma = ((0..n)
            .map(|_| s.error(sensor::HEADING, 0.1).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        assert_abs_diff_eq!(sigma, 0.5, epsilon = 0.025);
    }

    #[test]
    fn gps_interval_must_be_a_finite_positive_time() {
        for interval in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            let model = NoiseModel {
                gps: GpsModel {
                    interval,
                    ..Default::default()
                },
                ..Default::default()
            };
            assert!(
                model.validate().unwrap_err().starts_with("gps.interval"),
                "{interval}"
            );
        }
        assert!(NoiseModel {
            gps: GpsModel {
                interval: 0.5,
                ..Default::default()
            },
            ..Default::default()
        }
        .validate()
        .is_ok());
    }
}
