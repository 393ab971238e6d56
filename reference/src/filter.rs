//! The complementary filter of Figure 2 (and Figure 1 as [`Variant::Original`]).
//!
//! Attitude: the Euler rates `T(φ, θ)·(ω − b)` (equation 20) plus `K1·(φa − φ̂)`,
//! `K1·(θa − θ̂)` and `K2·(ψc − ψ̂)`, where `θa = asin(ẍa/g)` and `φa = −asin(ÿa/(g cos θ̂))`
//! (equations 15–16) and ψc is the compass. Velocity: the specific force with gravity removed,
//! rotated to earth axes, plus `K3·(R·[uw 0 0] − v̂)`; position: `v̂ + ĉ`. A GPS fix resets the
//! position and moves the current estimate by `K4·(p_gps − p̂)/Δt_fix`.

use nalgebra::{Matrix3, RealField, Vector2, Vector3};

/// Standard gravity as the thesis uses it, ft/s².
pub const GRAVITY: f64 = 32.2185;

/// The filter gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains<T> {
    /// K1: roll and pitch error gain.
    pub k1: T,
    /// K2: heading error gain.
    pub k2: T,
    /// K3: water-speed (velocity) error gain.
    pub k3: T,
    /// K4: current error gain.
    pub k4: T,
    /// Rate-bias gain.
    pub kb: T,
}

impl<T: RealField + Copy> Gains<T> {
    /// The gains a profile starts from: the LISP's `*filter-parameter-list*` (angle gain .6,
    /// velocity gain .5 as `initialize-filter` hard-codes it) or toetypes.h (K1 = K2 = 1).
    pub fn defaults(profile: Profile) -> Self {
        let c = |x: f64| nalgebra::convert::<f64, T>(x);
        match profile {
            Profile::Lisp => Gains {
                k1: c(0.6),
                k2: c(0.6),
                k3: c(0.5),
                k4: c(0.7),
                kb: c(0.0),
            },
            Profile::Cpp | Profile::Clean => Gains {
                k1: c(1.0),
                k2: c(1.0),
                k3: c(0.5),
                k4: c(0.7),
                kb: c(0.0),
            },
        }
    }
}

/// Where the apparent current enters (Figures 1 and 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// Figure 2: the current is added to the position rate.
    New,
    /// Figure 1: the current is added to the water-relative velocity inside the K3 feedback.
    Original,
}

/// Which attitude the translation equations of a step use (L5 vs C5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttitudeForTranslation {
    /// The attitude before this step (LISP: every derivative at the old state).
    Previous,
    /// The attitude just integrated in this step (C++: attitude first).
    Updated,
}

/// Which velocity the position integration uses (L5 vs C6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PositionIntegration {
    /// Explicit Euler: the velocity before this step (LISP).
    PreviousVelocity,
    /// Semi-implicit Euler: the velocity just integrated (C++).
    UpdatedVelocity,
}

/// How the filter starts (L7b/L15 vs C4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// From a zero state and time 0; the first record is integrated from t = 0 and a fix
    /// while the time is 0 is ignored (LISP).
    ZeroState,
    /// The first record only sets the heading (compass) and velocity (water speed) and the
    /// clock; it is not integrated (C++ `insSetUp`).
    FirstRecord,
}

/// What a GPS record does (L7a vs C7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GpsRecord {
    /// Integrate its IMU data, then reset (LISP).
    IntegrateThenReset,
    /// Reset only; its IMU data is skipped and the integration clock is not advanced (C++).
    ResetOnly,
}

/// Whether the body rates are scaled by `1 − 0.001` before use (C3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RateScaling {
    None,
    /// The C++ `applyBiasCorrections` with zero biases: `ω·(1 − 0.001)`.
    Cpp0999,
}

/// What to do when the accelerometer tilt is beyond the real domain of `asin` (L8 vs C8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Inclination {
    /// Stop with an error (the LISP would go on in complex numbers).
    Fail,
    /// Skip the record when the roll argument is beyond ±1 (C++); a pitch argument beyond
    /// ±1 is still an error.
    SkipRecord,
    /// Saturate the argument to ±1.
    Clamp,
}

/// How the heading innovation `ψc − ψ̂` is formed (L11).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeadingInnovation {
    /// As both originals: unwrapped, so a 2π compass step spins the estimate.
    Raw,
    /// Wrapped into (−π, π].
    Wrapped,
}

/// The structural switches. Each is one difference between the LISP and the C++ filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Semantics {
    pub attitude_for_translation: AttitudeForTranslation,
    pub position_integration: PositionIntegration,
    pub start: Start,
    pub gps_record: GpsRecord,
    pub rate_scaling: RateScaling,
    pub inclination: Inclination,
    pub heading_innovation: HeadingInnovation,
}

/// Named groups of switches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    /// As navigation-filter.cl (run it in `f32`).
    Lisp,
    /// As postins.cpp (run it in `f64`; the C++ rounds its matrices to `float`, which is left
    /// to the tolerance).
    Cpp,
    /// The choices this project defends (see [`Semantics::of`]); run it in `f64`.
    Clean,
}

impl Profile {
    pub fn name(self) -> &'static str {
        match self {
            Profile::Lisp => "lisp",
            Profile::Cpp => "cpp",
            Profile::Clean => "clean",
        }
    }
}

impl Semantics {
    /// The switches of a profile.
    ///
    /// `clean`, switch by switch: the updated attitude for the translation equations (the
    /// freshest estimate, Gauss–Seidel order); semi-implicit Euler for the position (stable
    /// for the velocity–position pair); start from the first record's compass and log
    /// (no start-up transient from rest); integrate a fix record's IMU data, then reset (the
    /// IMU data is valid and the clock stays continuous); no 0.999 rate scaling (C3 is a
    /// bug, not a bias estimate); saturate the tilt argument (a bounded tilt is better than a
    /// stop or a NaN); wrap the heading innovation (a compass crossing north must not spin
    /// the estimate).
    pub fn of(profile: Profile) -> Semantics {
        match profile {
            Profile::Lisp => Semantics {
                attitude_for_translation: AttitudeForTranslation::Previous,
                position_integration: PositionIntegration::PreviousVelocity,
                start: Start::ZeroState,
                gps_record: GpsRecord::IntegrateThenReset,
                rate_scaling: RateScaling::None,
                inclination: Inclination::Fail,
                heading_innovation: HeadingInnovation::Raw,
            },
            Profile::Cpp => Semantics {
                attitude_for_translation: AttitudeForTranslation::Updated,
                position_integration: PositionIntegration::UpdatedVelocity,
                start: Start::FirstRecord,
                gps_record: GpsRecord::ResetOnly,
                rate_scaling: RateScaling::Cpp0999,
                inclination: Inclination::SkipRecord,
                heading_innovation: HeadingInnovation::Raw,
            },
            Profile::Clean => Semantics {
                attitude_for_translation: AttitudeForTranslation::Updated,
                position_integration: PositionIntegration::UpdatedVelocity,
                start: Start::FirstRecord,
                gps_record: GpsRecord::IntegrateThenReset,
                rate_scaling: RateScaling::None,
                inclination: Inclination::Clamp,
                heading_innovation: HeadingInnovation::Wrapped,
            },
        }
    }
}

/// How finely a step's factors are rounded. The C++ keeps its gains, its rotation and
/// body-rate matrices with their trigonometric locals, and the products of those matrices in
/// `float` (C1, C2) while its state is `double`: [`Factors::Single`] rounds the same factors
/// to `f32`, so that the oracle can measure what that rounding does along a run (its shadow
/// estimate of the tolerance) without the C++ itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Factors {
    /// Every factor in the filter's own float type.
    #[default]
    Exact,
    /// Gains, the matrices and their products rounded to `f32`, as the C++ stores them.
    Single,
}

/// One sample of the sensors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<T: RealField> {
    pub time: T,
    /// Specific force in body axes (ẍa, ÿa, z̈a), ft/s².
    pub specific_force: Vector3<T>,
    /// Body rates (p, q, r), rad/s.
    pub body_rates: Vector3<T>,
    /// Compass heading ψc, rad.
    pub heading: T,
    /// Speed through the water uw, ft/s.
    pub water_speed: T,
    /// A GPS fix (north, east), ft.
    pub gps: Option<Vector2<T>>,
}

/// The estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<T: RealField> {
    /// Time of the last integrated sample.
    pub time: T,
    /// Euler angles (φ, θ, ψ).
    pub attitude: Vector3<T>,
    /// Velocity relative to the water, earth axes (north, east, down).
    pub velocity: Vector3<T>,
    /// Position (north, east, depth).
    pub position: Vector3<T>,
    /// Apparent current (north, east).
    pub current: Vector2<T>,
    /// Rate-sensor biases (p, q, r).
    pub rate_bias: Vector3<T>,
    /// Time of the last GPS fix.
    pub last_fix_time: T,
}

impl<T: RealField + Copy> State<T> {
    pub fn zero() -> Self {
        State {
            time: T::zero(),
            attitude: Vector3::zeros(),
            velocity: Vector3::zeros(),
            position: Vector3::zeros(),
            current: Vector2::zeros(),
            rate_bias: Vector3::zeros(),
            last_fix_time: T::zero(),
        }
    }
}

/// What a step did with its sample; every implementation's rows say it in the `step` column
/// of the common state schema (docs/DESIGN.md) with the token of [`StepKind::as_str`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum StepKind {
    /// Used only to set up ([`Start::FirstRecord`], C++ `insSetUp`): `S`.
    SetUp,
    /// A dead-reckoning update: `I`.
    Integrated,
    /// GPS reset without integration ([`GpsRecord::ResetOnly`], the C++): `G`.
    Reset,
    /// Integrated, then reset (the LISP): `IG`.
    IntegratedAndReset,
    /// Skipped by [`Inclination::SkipRecord`] (the C++ inclination error; the state is
    /// unchanged): `E`.
    Skipped,
}

impl StepKind {
    /// Every kind, in schema order.
    pub const ALL: [StepKind; 5] = [
        StepKind::SetUp,
        StepKind::Integrated,
        StepKind::Reset,
        StepKind::IntegratedAndReset,
        StepKind::Skipped,
    ];

    /// The schema's token.
    pub fn as_str(self) -> &'static str {
        match self {
            StepKind::SetUp => "S",
            StepKind::Integrated => "I",
            StepKind::Reset => "G",
            StepKind::IntegratedAndReset => "IG",
            StepKind::Skipped => "E",
        }
    }

    /// The kind of a schema token.
    pub fn parse(token: &str) -> Option<StepKind> {
        StepKind::ALL.into_iter().find(|k| k.as_str() == token)
    }

    /// Whether a GPS reset happened on this record.
    pub fn is_fix(self) -> bool {
        matches!(self, StepKind::Reset | StepKind::IntegratedAndReset)
    }
}

impl core::fmt::Display for StepKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A step that could not be taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepError<T> {
    /// `|ẍa/g| > 1` or `|ÿa/(g cos θ̂)| > 1` under [`Inclination::Fail`] (or pitch under
    /// [`Inclination::SkipRecord`]).
    TiltOutOfRange { argument: T },
    /// Two fixes with no time between them.
    FixIntervalZero,
}

/// A deliberate error, for the negative controls that prove the gate can fail. It takes
/// effect only with the `faults` feature (which the oracle enables); without it the filter
/// has no `fault` field and every check below is a constant `false`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// The longitudinal gravity term added instead of removed (`ẍa + g sin θ`). (Flipping the
    /// whole gravity vector would only move the vertical channel, which the LISP does not
    /// have: `R·g_body` is vertical for any attitude.)
    GravitySignFlipped,
    /// K3 used where K4 belongs and the other way round.
    K3K4Swapped,
    /// The apparent current left out of the position (new) or velocity (original) equation.
    CurrentTermDropped,
}

/// The filter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Filter<T: RealField> {
    pub gains: Gains<T>,
    pub variant: Variant,
    pub semantics: Semantics,
    /// How finely the factors of a step are rounded.
    pub factors: Factors,
    pub state: State<T>,
    /// A negative control's deliberate error.
    #[cfg(feature = "faults")]
    pub fault: Option<Fault>,
    started: bool,
}

/// `T(φ, θ)`: body rates to Euler rates (equation 20).
pub fn euler_rate_matrix<T: RealField + Copy>(phi: T, theta: T) -> Matrix3<T> {
    let (s_phi, c_phi) = phi.sin_cos();
    let (t_theta, c_theta) = (theta.tan(), theta.cos());
    Matrix3::new(
        T::one(),
        s_phi * t_theta,
        c_phi * t_theta,
        T::zero(),
        c_phi,
        -s_phi,
        T::zero(),
        s_phi / c_theta,
        c_phi / c_theta,
    )
}

/// `R(φ, θ, ψ)`: body to earth (3-2-1 Euler angles), nalgebra's roll–pitch–yaw rotation.
pub fn rotation_matrix<T: RealField + Copy>(phi: T, theta: T, psi: T) -> Matrix3<T> {
    nalgebra::Rotation3::from_euler_angles(phi, theta, psi).into_inner()
}

/// Wraps an angle into (−π, π].
pub fn wrap_angle<T: RealField + Copy>(angle: T) -> T {
    let two_pi = T::two_pi();
    let mut a = angle - two_pi * (angle / two_pi).round();
    if a <= -T::pi() {
        a += two_pi;
    }
    a
}

impl<T: RealField + Copy> Filter<T> {
    pub fn new(gains: Gains<T>, variant: Variant, semantics: Semantics) -> Self {
        Filter {
            gains,
            variant,
            semantics,
            factors: Factors::Exact,
            state: State::zero(),
            #[cfg(feature = "faults")]
            fault: None,
            started: false,
        }
    }

    /// The filter as it stands after some records: it goes on from `state` with its next
    /// [`Filter::step`] (no set-up, `state.time` the last integrated sample's). The oracle's
    /// step check takes each step of a judged implementation from its own previous state.
    pub fn resumed(mut self, state: State<T>) -> Self {
        self.state = state;
        self.started = true;
        self
    }

    /// Whether the negative control's `fault` is in effect (never without the `faults`
    /// feature).
    #[inline(always)]
    fn has(&self, fault: Fault) -> bool {
        #[cfg(feature = "faults")]
        return self.fault == Some(fault);
        #[cfg(not(feature = "faults"))]
        {
            let _ = fault;
            false
        }
    }

    /// A factor as [`Factors`] rounds it.
    #[inline(always)]
    fn factor(&self, x: T) -> T {
        match self.factors {
            Factors::Exact => x,
            Factors::Single => nalgebra::convert::<f64, T>(
                x.to_subset()
                    .map_or(f64::NAN, |wide: f64| wide as f32 as f64),
            ),
        }
    }

    /// `T(φ, θ)`; with [`Factors::Single`] as the C++ builds it: the trigonometric locals
    /// rounded, then every product and quotient (C2b).
    fn rate_matrix(&self, phi: T, theta: T) -> Matrix3<T> {
        if self.factors == Factors::Exact {
            return euler_rate_matrix(phi, theta);
        }
        let f = |x: T| self.factor(x);
        let (tth, sph, cph, cth) = (f(theta.tan()), f(phi.sin()), f(phi.cos()), f(theta.cos()));
        Matrix3::new(
            T::one(),
            f(tth * sph),
            f(tth * cph),
            T::zero(),
            cph,
            -sph,
            T::zero(),
            f(sph / cth),
            f(cph / cth),
        )
    }

    /// `R(φ, θ, ψ)`; with [`Factors::Single`] as the C++ builds it, every local and every
    /// operation rounded (C2b).
    fn rotation(&self, phi: T, theta: T, psi: T) -> Matrix3<T> {
        if self.factors == Factors::Exact {
            return rotation_matrix(phi, theta, psi);
        }
        let f = |x: T| self.factor(x);
        let (spsi, cpsi, sth, cth, sphi, cphi) = (
            f(psi.sin()),
            f(psi.cos()),
            f(theta.sin()),
            f(theta.cos()),
            f(phi.sin()),
            f(phi.cos()),
        );
        let (cs, ss) = (f(cpsi * sth), f(spsi * sth));
        #[rustfmt::skip]
        let r = Matrix3::new(
            f(cpsi * cth), f(f(cs * sphi) - f(spsi * cphi)), f(f(cs * cphi) + f(spsi * sphi)),
            f(spsi * cth), f(f(cpsi * cphi) + f(ss * sphi)), f(f(ss * cphi) - f(cpsi * sphi)),
            -sth, f(cth * sphi), f(cth * cphi),
        );
        r
    }

    /// `m·v`; with [`Factors::Single`] every partial sum is rounded, as the C++'s
    /// `operator*` accumulates in its `float` result (C2a).
    fn product(&self, m: Matrix3<T>, v: Vector3<T>) -> Vector3<T> {
        match self.factors {
            Factors::Exact => m * v,
            Factors::Single => Vector3::from_fn(|i, _| {
                (0..3).fold(T::zero(), |sum, j| self.factor(sum + m[(i, j)] * v[j]))
            }),
        }
    }

    fn gravity() -> T {
        nalgebra::convert::<f64, T>(GRAVITY)
    }

    /// `asin` under the inclination policy; `Ok(None)` means skip the record.
    fn tilt(&self, argument: T, skippable: bool) -> Result<Option<T>, StepError<T>> {
        if argument.abs() <= T::one() {
            return Ok(Some(argument.asin()));
        }
        match self.semantics.inclination {
            Inclination::Clamp => Ok(Some(argument.clamp(-T::one(), T::one()).asin())),
            Inclination::SkipRecord if skippable => Ok(None),
            _ => Err(StepError::TiltOutOfRange { argument }),
        }
    }

    /// Processes one sample. No allocation, no I/O.
    pub fn step(&mut self, m: &Measurement<T>) -> Result<StepKind, StepError<T>> {
        let first = !self.started;
        self.started = true;
        if first && self.semantics.start == Start::FirstRecord {
            self.state.attitude = Vector3::new(T::zero(), T::zero(), m.heading);
            let r = self.rotation(T::zero(), T::zero(), m.heading);
            self.state.velocity =
                self.product(r, Vector3::new(m.water_speed, T::zero(), T::zero()));
            self.state.time = m.time;
            return Ok(StepKind::SetUp);
        }
        // L7b: from a zero state, no reset while the time stamp (the record's time) is 0.
        let gps = m
            .gps
            .filter(|_| !(self.semantics.start == Start::ZeroState && m.time == T::zero()));
        if let (Some(gps), GpsRecord::ResetOnly) = (gps, self.semantics.gps_record) {
            self.reset(gps, m.time)?;
            return Ok(StepKind::Reset);
        }
        if !self.integrate(m)? {
            return Ok(StepKind::Skipped);
        }
        match gps {
            Some(gps) => {
                self.reset(gps, m.time)?;
                Ok(StepKind::IntegratedAndReset)
            }
            None => Ok(StepKind::Integrated),
        }
    }

    /// One dead-reckoning update; `false` if the record was skipped.
    fn integrate(&mut self, m: &Measurement<T>) -> Result<bool, StepError<T>> {
        let g = Self::gravity();
        let Gains {
            k1,
            k2,
            mut k3,
            k4,
            kb,
        } = self.gains;
        if self.has(Fault::K3K4Swapped) {
            k3 = k4;
        }
        let [k1, k2, k3, kb] = [k1, k2, k3, kb].map(|k| self.factor(k));
        let s = self.state;
        let dt = m.time - s.time;
        let rates = match self.semantics.rate_scaling {
            RateScaling::None => m.body_rates,
            RateScaling::Cpp0999 => {
                m.body_rates * (T::one() - nalgebra::convert::<f64, T>(0.001f32 as f64))
            }
        };
        let (phi, theta, psi) = (s.attitude.x, s.attitude.y, s.attitude.z);

        // Attitude (equations 15, 16, 20).
        let Some(phi_a) = self.tilt(m.specific_force.y / (g * theta.cos()), true)? else {
            return Ok(false);
        };
        let phi_a = -phi_a;
        let theta_a = self
            .tilt(m.specific_force.x / g, false)?
            .expect("pitch is never skipped");
        let heading_error = match self.semantics.heading_innovation {
            HeadingInnovation::Raw => m.heading - psi,
            HeadingInnovation::Wrapped => wrap_angle(m.heading - psi),
        };
        let attitude_rate = self.product(self.rate_matrix(phi, theta), rates - s.rate_bias)
            + Vector3::new(
                k1 * (phi_a - phi),
                k1 * (theta_a - theta),
                k2 * heading_error,
            );
        let bias_rate = (m.body_rates - s.rate_bias) * kb;
        let attitude = s.attitude + attitude_rate * dt;

        // Translation, with the previous or the updated attitude.
        let a = match self.semantics.attitude_for_translation {
            AttitudeForTranslation::Previous => s.attitude,
            AttitudeForTranslation::Updated => attitude,
        };
        let (s_phi, c_phi) = a.x.sin_cos();
        let (s_theta, c_theta) = a.y.sin_cos();
        let mut gravity_body = Vector3::new(-g * s_theta, g * s_phi * c_theta, g * c_phi * c_theta);
        if self.has(Fault::GravitySignFlipped) {
            gravity_body.x = -gravity_body.x;
        }
        let r = self.rotation(a.x, a.y, a.z);
        let acceleration = self.product(r, m.specific_force + gravity_body);
        let water_velocity = self.product(r, Vector3::new(m.water_speed, T::zero(), T::zero()));
        let current = if self.has(Fault::CurrentTermDropped) {
            Vector3::zeros()
        } else {
            Vector3::new(s.current.x, s.current.y, T::zero())
        };
        let reference_velocity = match self.variant {
            Variant::New => water_velocity,
            Variant::Original => water_velocity + current,
        };
        let mut correction = (reference_velocity - s.velocity) * k3;
        correction.z = T::zero(); // the water-speed log gives no vertical reference
        let velocity = s.velocity + (acceleration + correction) * dt;
        let integrated_velocity = match self.semantics.position_integration {
            PositionIntegration::PreviousVelocity => s.velocity,
            PositionIntegration::UpdatedVelocity => velocity,
        };
        let position_rate = match self.variant {
            Variant::New => integrated_velocity + current,
            Variant::Original => integrated_velocity,
        };

        self.state.time = m.time;
        self.state.attitude = attitude;
        self.state.rate_bias = s.rate_bias + bias_rate * dt;
        self.state.velocity = velocity;
        // Gains the filter cannot follow (K·Δt ≫ 1) overflow to a non-finite state; the caller
        // names it (`Seen::first_non_finite`, `sweep::stop_of`), so no assertion here.
        self.state.position = s.position + position_rate * dt;
        Ok(true)
    }

    /// A GPS fix: reset the position (depth to the surface) and move the current estimate.
    fn reset(&mut self, gps: Vector2<T>, time: T) -> Result<(), StepError<T>> {
        let interval = time - self.state.last_fix_time;
        if interval == T::zero() {
            return Err(StepError::FixIntervalZero);
        }
        let error = gps - self.state.position.xy();
        let k4 = self.factor(if self.has(Fault::K3K4Swapped) {
            self.gains.k3
        } else {
            self.gains.k4
        });
        self.state.current += error * (k4 / interval);
        self.state.position = Vector3::new(gps.x, gps.y, T::zero());
        self.state.last_fix_time = time;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn level(time: f64, water_speed: f64) -> Measurement<f64> {
        Measurement {
            time,
            specific_force: Vector3::new(0.0, 0.0, -GRAVITY),
            body_rates: Vector3::zeros(),
            heading: 0.0,
            water_speed,
            gps: None,
        }
    }

    #[test]
    fn matrices_are_the_textbook_ones() {
        let r = rotation_matrix(0.1f64, -0.2, 0.3);
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
        assert_abs_diff_eq!(r.determinant(), 1.0, epsilon = 1e-12);
        assert_eq!(euler_rate_matrix(0.0, 0.0), Matrix3::identity());
        assert_abs_diff_eq!(
            wrap_angle(3.0 * std::f64::consts::PI),
            std::f64::consts::PI,
            epsilon = 1e-12
        );
        assert!((wrap_angle(-0.5f64) + 0.5).abs() < 1e-15);
    }

    #[test]
    fn level_step_hand_worked_in_every_profile() {
        for profile in [Profile::Lisp, Profile::Cpp, Profile::Clean] {
            let mut f = Filter::new(
                Gains::defaults(profile),
                Variant::New,
                Semantics::of(profile),
            );
            f.step(&level(0.0, 2.0)).unwrap();
            f.step(&level(0.1, 2.0)).unwrap();
            let v = f.state.velocity.x;
            match profile {
                // From rest: v = 0.1·K3·(2 − 0) = 0.1, x = 0 (explicit Euler).
                Profile::Lisp => assert_eq!((v, f.state.position.x), (0.1, 0.0)),
                // Set up at 2 ft/s: no correction, x = 0.1·2.
                _ => assert_eq!((v, f.state.position.x), (2.0, 0.2)),
            }
        }
    }

    #[test]
    fn gps_fix_moves_the_current() {
        let mut f = Filter::new(
            Gains::defaults(Profile::Clean),
            Variant::New,
            Semantics::of(Profile::Clean),
        );
        f.step(&level(0.0, 0.0)).unwrap();
        let m = Measurement {
            gps: Some(Vector2::new(1.0, 0.0)),
            ..level(2.0, 0.0)
        };
        assert_eq!(f.step(&m).unwrap(), StepKind::IntegratedAndReset);
        assert_eq!(f.state.current.x, 0.7 / 2.0);
        assert_eq!(f.state.position, Vector3::new(1.0, 0.0, 0.0));
        assert_eq!(f.step(&m), Err(StepError::FixIntervalZero));
    }

    #[test]
    fn clamp_takes_a_tilt_beyond_either_bound_to_that_bound() {
        let mut f = Filter::new(
            Gains::defaults(Profile::Clean),
            Variant::New,
            Semantics::of(Profile::Clean),
        );
        f.semantics.inclination = Inclination::Clamp;
        let half_pi = std::f64::consts::FRAC_PI_2;
        for (argument, tilt) in [(1.5, half_pi), (-1.5, -half_pi), (-0.5, -0.5f64.asin())] {
            assert_eq!(f.tilt(argument, true), Ok(Some(tilt)), "{argument}");
        }
    }

    #[test]
    fn inclination_policies() {
        let steep = Measurement {
            specific_force: Vector3::new(0.0, 40.0, -GRAVITY),
            ..level(0.1, 1.0)
        };
        let mut semantics = Semantics::of(Profile::Cpp);
        let mut f = Filter::new(Gains::defaults(Profile::Cpp), Variant::New, semantics);
        f.step(&level(0.0, 1.0)).unwrap();
        let before = f.state;
        assert_eq!(f.step(&steep), Ok(StepKind::Skipped));
        assert_eq!(f.state, before);
        semantics.inclination = Inclination::Fail;
        f.semantics = semantics;
        assert!(matches!(
            f.step(&steep),
            Err(StepError::TiltOutOfRange { .. })
        ));
        f.semantics.inclination = Inclination::Clamp;
        assert_eq!(f.step(&steep), Ok(StepKind::Integrated));
        assert!(f.state.attitude.x.is_finite());
        // Only a roll argument may be skipped: a pitch argument beyond ±1 stays an error
        // under SkipRecord (the C++ does not check it and goes on in NaN, C8).
        f.semantics.inclination = Inclination::SkipRecord;
        let nose_up = Measurement {
            specific_force: Vector3::new(40.0, 0.0, -GRAVITY),
            ..level(0.2, 1.0)
        };
        assert!(
            matches!(f.step(&nose_up), Err(StepError::TiltOutOfRange { argument }) if argument > 1.0)
        );
    }
}
