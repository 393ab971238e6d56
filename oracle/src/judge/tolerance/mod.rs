//! The tolerance table: how far two implementations may differ and still "agree within float
//! tolerance". Defined here once; TOLERANCES.md gives the derivation.
//!
//! The tolerance of a row is a bound on the linearised error equations of the filter driven
//! by one rounding per operation of every step so far. Per step (Δt the time since the last
//! integrated row, `S·ε` the rounding of one step, see [`STEP_FACTOR`]):
//!
//! | state | error recurrence |
//! |-------|------------------|
//! | roll, pitch | `e' = (\|1 − K1·Δt\| + Δt·L)·e + S·ε·(\|φ,θ\|max + Δt·(\|ω\|max·sec θ + K1·π/2 + K1·σ))`, `L = ‖ω‖·(1 + \|tan θ\| + sec θ)·sec θ`, σ [`asin_slope`] |
//! | heading | `e' = \|1 − K2·Δt\|·e + Δt·L·e_φθ + S·ε·(\|ψ\|max + Δt·(\|ω\|max·sec θ + K2·(\|ψc\|max + \|ψ\|max)))` |
//! | rate biases | `e' = \|1 − Kb·Δt\|·e + S·ε·max(1, \|b\|max)` |
//! | v_down (no feedback) | `S·ε·(g·Δt·√(n+1) + max(1, \|w\|max)) + Σ Δt·((g + A)·e_φθ + A·e_ψ)` |
//! | depth | `S·ε·max(1, \|z\|max)·√(n_fix+1) + Σ Δt·tol_w` since the last fix |
//! | horizontal velocity `v`, position `p`, current `c` | the linear system below |
//!
//! Horizontal channel, per axis: `v' = (1 − K3Δt)·v [+ K3Δt·c in the original variant] + ρ_v`,
//! `p' = p + Δt·v [+ Δt·c in the new variant] + ρ_p`, with the velocity source
//! `ρ_v = S·ε·(max(1, \|v\|max) + g·Δt) + Δt·((g + A)·e_φθ + (A + K3·W)·e_ψ)` (A the specific
//! force left after removing gravity, W the water speed: an attitude error turns them) and
//! the position source `ρ_p = Δt·(K3Δt·(tol_v + tol_c) + ρ_v)` (whether a step integrates the
//! velocity before or after its update). Between fixes every coefficient is ≥ 0, so the
//! magnitudes of the sources add exactly; at a fix `c' = c − K4·p/I` (I the time since the
//! previous fix) takes back part of the current's own earlier error through the position,
//! so there every source's signed effect is kept: a zonotope of generators `(v, p, c)`,
//! reduced to [`GENERATORS`] by boxing the smallest (Girard). The position also carries the
//! random walk of its own sum's roundings, `S·ε·max(1, \|x\|max)·√(n_fix+1)`. Every term is
//! finite whenever the runs' values are.

use sans_reference::Variant;

use crate::io::mission::{field, MissionRecord};
use crate::io::states::{column, StateRow, StepKind};
use crate::tolerance_class::ToleranceClass;

mod horizontal;
#[cfg(test)]
mod tests;

pub use horizontal::*;

/// The rounding allowed per step, in units of ε·magnitude: two roundings of half an ulp
/// (an ulp is 2ε·|x|) in each of the update and its increment.
pub const STEP_FACTOR: f64 = 4.0;
/// The decision's multiple of the shadow envelope, by class: how much larger than the
/// rounding the reference's narrow run carried (against its `f64` shadow) two correct
/// implementations may differ. Chosen from the distribution of observed/envelope in
/// TOLERANCES.md: two `f32` runs round independently (and the LISP's trigonometry is the
/// double one rounded), so their difference reached 4.4 envelopes over the generated missions;
/// the C++'s `float` factors are the ones the shadow rounds, so its pairs reach 1.0.
pub fn shadow_factor(class: ToleranceClass) -> f64 {
    match class {
        ToleranceClass::Single => 6.0,
        ToleranceClass::DoubleWithFloatMatrices | ToleranceClass::Double => 4.0,
    }
}
/// The multiple of the shadow envelope beyond [`SHADOW_ULPS`] of the value: what the filter's
/// dynamics amplified. Two runs in the same narrow arithmetic carry out the same operations in
/// the same order on nearly the same values, so they share most of what a drift (no attitude
/// feedback, a weak K3) makes of the early roundings (TOLERANCES.md, "The decision"). 4 keeps
/// every comparison on the fixtures under half its tolerance; 3 did not (0.52).
pub fn amplified_factor(class: ToleranceClass) -> f64 {
    match class {
        ToleranceClass::Single => 4.0,
        ToleranceClass::DoubleWithFloatMatrices | ToleranceClass::Double => shadow_factor(class),
    }
}
/// How much of an envelope, in units of ε·max(1, |x|max), counts as the few roundings of the
/// value itself (held to [`shadow_factor`]); the rest is amplification ([`amplified_factor`]).
pub const SHADOW_ULPS: f64 = 16.0;
/// The floor of every tolerance, in units of ε·max(1, |x|max): a few roundings of the value
/// itself, so that rows where the shadow measures no rounding at all stay readable.
pub const FLOOR_FACTOR: f64 = 16.0;
/// The columns whose shadow distances share one envelope (one quantity: the axes of a vector
/// round alike, and a rounding in one axis's shadow may fall in the other's pair).
pub const ENVELOPE_GROUPS: [&[usize]; 8] = [
    &[column::NORTH, column::EAST],
    &[column::DEPTH],
    &[column::ROLL, column::PITCH],
    &[column::HEADING],
    &[column::V_NORTH, column::V_EAST],
    &[column::V_DOWN],
    &[column::CURRENT_NORTH, column::CURRENT_EAST],
    &[column::BIAS_P, column::BIAS_Q, column::BIAS_R],
];
/// The magnitude of the vertical specific force, ft/s².
pub const GRAVITY: f64 = sans_reference::filter::GRAVITY;
/// The most generators the horizontal error keeps between fixes (the rest are boxed).
pub const GENERATORS: usize = 96;
/// The pitch beyond which `sec θ` is taken at this angle (a bound stays finite; the filters
/// cannot fly there anyway).
const MAX_PITCH: f64 = 1.5;

/// The filter's feedback gains and the current's coupling (its variant): what the tolerance of a
/// run depends on besides the rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feedback {
    /// The gains the runs use: K1 (roll, pitch), K2 (heading), K3 (velocity), K4 (current),
    /// Kb (rate bias).
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    pub k4: f64,
    pub kb: f64,
    /// The variant both runs are (`None`: not known or not the same, and the bound is the
    /// larger of the two variants').
    pub variant: Option<Variant>,
}

/// The largest tolerance a comparison used, by quantity: what "agree" meant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Largest {
    /// Horizontal position, ft.
    pub position: f64,
    /// Horizontal velocity, ft/s.
    pub velocity: f64,
    /// Current, ft/s.
    pub current: f64,
    /// Roll, pitch and heading, rad.
    pub attitude: f64,
}

/// The columns of each quantity [`Largest`] reports: position, velocity, current, attitude.
const QUANTITIES: [&[usize]; 4] = [
    &[column::NORTH, column::EAST],
    &[column::V_NORTH, column::V_EAST],
    &[column::CURRENT_NORTH, column::CURRENT_EAST],
    &[column::ROLL, column::PITCH, column::HEADING],
];

/// The largest tolerance a must-agree pair may be held to on the committed fixtures, at any
/// gain (TOLERANCES.md, "Bounds"): the sizes of the late negative controls, so that each of
/// them is rejected by every pair. The shadow estimate keeps every pair well inside them; the
/// linearised bound alone would not (hundreds of feet without attitude feedback).
pub fn bound() -> Largest {
    Largest { position: 0.1, velocity: 0.01, current: 0.01, attitude: 1e-4 }
}

/// The speed and the extent up to which [`bound`] holds as stated: the thesis's missions
/// (≤ 3 ft/s, ≤ 1 540 ft from the start) with room to spare.
pub const BOUND_SPEED: f64 = 5.0;
pub const BOUND_EXTENT: f64 = 2000.0;

/// [`bound`] for a mission: every tolerance term is a rounding `ε·|x|` of some state or
/// increment, so the bounds grow linearly with the mission's magnitudes — velocity and
/// current with its largest water speed beyond [`BOUND_SPEED`], the position with that or with
/// its largest distance from the start beyond [`BOUND_EXTENT`], whichever is larger (a car at
/// 65 ft/s has 13 times the thesis's bound). Attitude tolerances do not scale with speed.
pub fn bound_for(mission: &crate::io::mission::Mission) -> Largest {
    let (mut speed, mut extent) = (0.0f64, 0.0f64);
    for r in &mission.records {
        speed = speed.max(finite(r.wide[field::WATER_SPEED]).abs());
        extent =
            extent.max(finite(r.wide[field::NORTH]).abs()).max(finite(r.wide[field::EAST]).abs());
    }
    let by_speed = (speed / BOUND_SPEED).max(1.0);
    let by_extent = (extent / BOUND_EXTENT).max(1.0);
    let base = bound();
    Largest {
        position: base.position * by_speed.max(by_extent),
        velocity: base.velocity * by_speed,
        current: base.current * by_speed,
        attitude: base.attitude,
    }
}

/// How much an attitude error of 1 rad changes the Euler-angle rates at body rate `rate`
/// and pitch `θ`: the derivatives of `φ̇ = p + (q sin φ + r cos φ) tan θ` and
/// `ψ̇ = (q sin φ + r cos φ) sec θ` with respect to φ and θ are bounded by
/// `|ω|·(1 + tan θ + sec θ)·sec θ`.
pub fn euler_rate_sensitivity(rate: f64, theta: f64) -> f64 {
    rate * (1.0 + theta.tan() + 1.0 / theta.cos()) / theta.cos()
}

/// Computes the tolerance of every column along a reference run.
pub struct Tolerances {
    class: ToleranceClass,
    context: Feedback,
    /// Largest magnitude of each state column of the reference run so far.
    max: [f64; 15],
    /// Largest body rate, compass heading and pitch seen in the mission so far.
    max_rate: f64,
    max_compass: f64,
    /// Longest integration step so far, s: the size of one step of the vertical random walk,
    /// taken from the mission (recordings may have any `rate_hz`).
    max_step: f64,
    row: usize,
    rows_since_fix: usize,
    /// Time of the last integrated row (the integration clock) and of the last fix.
    clock: f64,
    last_fix: f64,
    tilt: Decaying,
    heading: Decaying,
    bias: Decaying,
    vertical_drift: f64,
    depth_drift: f64,
    /// One model per variant the pair may be (two when the variant is not known).
    horizontal: Vec<Horizontal>,
    /// What a current difference within the shadow's envelope at the last fix makes of the
    /// velocity and the position until the next one (one model per variant, as
    /// `horizontal`): the pair may leave a fix with a current as far apart as the shadow's
    /// runs ever were, where the shadow's own runs happened to leave it close.
    carried_current: Vec<Horizontal>,
    /// The running envelope of the shadow distance per column (shared within each of
    /// [`ENVELOPE_GROUPS`]); `None` without a shadow, or from a row it did not reach.
    envelope: Option<[f64; 15]>,
    /// `Σ Δt · envelope(v_down)` since the last fix: the depth a vertical-velocity difference
    /// within its envelope integrates to (no feedback holds either; both reset at a fix).
    vertical_sum: f64,
    /// The integration step of the last row, s (0 where it did not integrate).
    step: f64,
    largest: Largest,
    widest: Widest,
}

/// Where a comparison's largest tolerance of each quantity occurred.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Widest {
    pub position: Place,
    pub velocity: Place,
    pub current: Place,
    pub attitude: Place,
}

/// A row (= mission record), its time and a column.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Place {
    pub row: usize,
    pub time: f64,
    pub column: &'static str,
}

impl Tolerances {
    pub fn new(class: ToleranceClass, context: Feedback) -> Self {
        let variants = match context.variant {
            Some(v) => vec![v],
            None => vec![Variant::New, Variant::Original],
        };
        Tolerances {
            class,
            context,
            max: [0.0; 15],
            max_rate: 0.0,
            max_compass: 0.0,
            max_step: 0.0,
            row: 0,
            rows_since_fix: 0,
            clock: 0.0,
            last_fix: 0.0,
            tilt: Decaying::default(),
            heading: Decaying::default(),
            bias: Decaying::default(),
            vertical_drift: 0.0,
            depth_drift: 0.0,
            carried_current: variants.iter().copied().map(Horizontal::new).collect(),
            horizontal: variants.into_iter().map(Horizontal::new).collect(),
            envelope: None,
            vertical_sum: 0.0,
            step: 0.0,
            largest: Largest::default(),
            widest: Widest::default(),
        }
    }

    /// The table of one step taken from `previous` (a judged implementation's own row, the
    /// integration clock `clock` and the last fix at `last_fix`) with no error before it: its
    /// [`Tolerances::next_linear`] on the step's row is the rounding of that step alone, every
    /// source of the linearised bound counted once (the step check, `judge::compare::step`).
    pub fn one_step(
        class: ToleranceClass,
        context: Feedback,
        previous: Option<&StateRow>,
        clock: f64,
        last_fix: f64,
    ) -> Self {
        let mut table = Tolerances::new(class, context);
        if let Some(previous) = previous {
            for (m, v) in table.max.iter_mut().zip(&previous.values) {
                *m = finite(v.unwrap_or(0.0)).abs();
            }
        }
        (table.clock, table.last_fix) = (clock, last_fix);
        table
    }

    /// The same table, decided by the shadow estimate where the rows have one
    /// ([`Tolerances::next_measured`]).
    pub fn measured(mut self) -> Self {
        self.envelope = Some([0.0; 15]);
        self
    }

    /// Where the largest tolerance of each quantity occurred.
    pub fn widest(&self) -> Widest {
        self.widest
    }

    /// [`Tolerances::next`] decided by the shadow: each column's tolerance is
    /// `max(floor, min(linear bound, max(measured, carried)))`, the measured part
    /// [`Tolerances::measured_of`] the envelope, the largest shadow distance of its group so
    /// far, and the carried part what the current's envelope at the last fix makes of the
    /// velocity and the position since. A row the shadow did not
    /// reach (`None`) ends the shadow for the rest of the run: the linearised bound alone
    /// decides from there.
    pub fn next_measured(
        &mut self,
        reference: &StateRow,
        record: &MissionRecord,
        shadow: Option<&[Option<f64>; 15]>,
    ) -> [Option<f64>; 15] {
        let linear = self.next_linear(reference, record);
        let envelope = match (self.envelope.as_mut(), shadow) {
            (Some(envelope), Some(distance)) => {
                widen(envelope, distance);
                let mut effective = *envelope;
                self.vertical_sum = if reference.step.is_fix() {
                    0.0
                } else {
                    self.vertical_sum + self.step * envelope[column::V_DOWN]
                };
                effective[column::DEPTH] = effective[column::DEPTH].max(self.vertical_sum);
                Some(effective)
            }
            _ => None,
        };
        if shadow.is_none() {
            self.envelope = None;
        }
        if let (true, Some(envelope)) = (reference.step.is_fix(), envelope.as_ref()) {
            self.carry_current(&linear, envelope);
        }
        let tol = self.decide(linear, envelope.as_ref());
        self.record_largest(&tol, reference);
        tol
    }

    /// The largest tolerances returned so far.
    pub fn largest(&self) -> Largest {
        self.largest
    }

    /// Advances over the next reference row and the mission record it came from; returns
    /// its per-column tolerances (`None` for the time, which must match exactly): the
    /// linearised bound, at least the floor.
    pub fn next(&mut self, reference: &StateRow, record: &MissionRecord) -> [Option<f64>; 15] {
        let linear = self.next_linear(reference, record);
        let tol = self.decide(linear, None);
        self.record_largest(&tol, reference);
        tol
    }

    /// `max(floor, min(linear, max(measured, carried)))` per column, the measured part
    /// [`Tolerances::measured_of`] the envelope and the carried part
    /// [`Tolerances::carried_current_bound`].
    fn decide(&self, linear: [Option<f64>; 15], envelope: Option<&[f64; 15]>) -> [Option<f64>; 15] {
        let mut tol = linear;
        let carried = self.carried_current_bound();
        for (c, t) in tol.iter_mut().enumerate() {
            if let Some(t) = t {
                let measured = envelope.map_or(f64::INFINITY, |e| self.measured_of(c, e[c]));
                *t = t.min(measured.max(carried[c])).max(self.floor(c));
            }
        }
        tol
    }

    /// The tolerance an envelope `e` of column `c` measures: [`shadow_factor`] times its first
    /// [`SHADOW_ULPS`] units of `ε·max(1, |x|max)`, [`amplified_factor`] times the rest.
    pub fn measured_of(&self, c: usize, e: f64) -> f64 {
        let few = SHADOW_ULPS * self.class.epsilon() * self.max[c].max(1.0);
        shadow_factor(self.class) * e.min(few) + amplified_factor(self.class) * (e - few).max(0.0)
    }

    /// At a fix: the current's envelope (below its linear bound) is the difference the pair
    /// may carry into the next dive. Two `f32` runs can leave a fix with currents as far apart
    /// as the shadow's runs ever were, where the shadow's own runs happened to leave it close
    /// (TOLERANCES.md, "The current carried from a fix").
    fn carry_current(&mut self, linear: &[Option<f64>; 15], envelope: &[f64; 15]) {
        let c = column::CURRENT_NORTH;
        let current = linear[c].map_or(envelope[c], |l| l.min(envelope[c]));
        for model in &mut self.carried_current {
            *model = Horizontal::new(model.variant);
            model.push([0.0, 0.0, current]);
        }
    }

    /// What the current carried from the last fix makes of each column (velocity and position;
    /// 0 elsewhere).
    fn carried_current_bound(&self) -> [f64; 15] {
        let mut out = [0.0f64; 15];
        for model in &self.carried_current {
            let b = model.bound();
            for (columns, k) in
                [([column::V_NORTH, column::V_EAST], V), ([column::NORTH, column::EAST], P)]
            {
                for c in columns {
                    out[c] = out[c].max(b[k]);
                }
            }
        }
        out
    }

    /// The floor of column `c`: `FLOOR_FACTOR · ε · max(1, |x|max)`, and for a position the
    /// random walk of its own sum's roundings since the last fix (one realization, the shadow,
    /// can have walked less than the pair's two).
    pub fn floor(&self, c: usize) -> f64 {
        let own = FLOOR_FACTOR * self.class.epsilon() * self.max[c].max(1.0);
        match c {
            column::NORTH | column::EAST | column::DEPTH => own.max(self.position_walk(c)),
            _ => own,
        }
    }

    /// Widens each quantity's largest tolerance to this row's, and says where it was first
    /// reached.
    fn record_largest(&mut self, tol: &[Option<f64>; 15], reference: &StateRow) {
        let time = finite(reference.values[column::TIME].unwrap_or(0.0));
        let row = self.row - 1;
        let Largest { position, velocity, current, attitude } = &mut self.largest;
        let Widest { position: p, velocity: v, current: c, attitude: a } = &mut self.widest;
        for (columns, (largest, at)) in
            QUANTITIES.iter().zip([(position, p), (velocity, v), (current, c), (attitude, a)])
        {
            for &k in *columns {
                if let Some(t) = tol[k].filter(|t| t > largest) {
                    (*largest, *at) =
                        (t, Place { row, time, column: crate::io::states::COLUMNS[k] });
                }
            }
        }
    }

    /// The linearised bound of the next row alone, without the floor (advances the error
    /// model): the documented upper bound, which the hand-worked tests pin term by term.
    pub fn next_linear(
        &mut self,
        reference: &StateRow,
        record: &MissionRecord,
    ) -> [Option<f64>; 15] {
        self.observe(reference, record);
        let time = finite(reference.values[column::TIME].unwrap_or(0.0));
        let integrates =
            matches!(reference.step, StepKind::Integrated | StepKind::IntegratedAndReset);
        self.step = 0.0;
        if reference.step == StepKind::SetUp {
            // Set up from the compass and the log: `R(ψc)·[uw 0 0]` with the factors' rounding.
            self.clock = time;
            let rho_v = self.rounding(finite(record.wide[field::WATER_SPEED]).abs());
            for model in &mut self.horizontal {
                model.integrate(0.0, 0.0, rho_v, 0.0);
            }
        }
        if integrates {
            let dt = (time - self.clock).max(0.0);
            self.clock = time;
            self.step = dt;
            self.max_step = self.max_step.max(dt);
            self.integrate(dt, reference, record);
        }
        if reference.step.is_fix() {
            self.fix(time);
        }
        let tol = self.tolerances();
        self.row += 1;
        self.rows_since_fix = if reference.step.is_fix() { 0 } else { self.rows_since_fix + 1 };
        tol
    }

    fn observe(&mut self, reference: &StateRow, record: &MissionRecord) {
        for (m, v) in self.max.iter_mut().zip(&reference.values) {
            *m = m.max(finite(v.unwrap_or(0.0)).abs());
        }
        let rates = [field::P, field::Q, field::R].map(|f| finite(record.wide[f]));
        self.max_rate = self.max_rate.max(rates.iter().map(|r| r * r).sum::<f64>().sqrt());
        self.max_compass = self.max_compass.max(finite(record.wide[field::HEADING]).abs());
    }

    /// The rounding of one step's factors, `S·ε·x`.
    fn rounding(&self, magnitude: f64) -> f64 {
        STEP_FACTOR * self.class.epsilon() * magnitude
    }

    /// The rounding of one step's sum into the stored state, `S·ε_state·x`.
    fn state_rounding(&self, magnitude: f64) -> f64 {
        STEP_FACTOR * self.class.state_epsilon() * magnitude
    }

    fn integrate(&mut self, dt: f64, reference: &StateRow, record: &MissionRecord) {
        let Feedback { k1, k2, k3, kb, .. } = self.context;
        let tilt_max = self.max[column::ROLL].max(self.max[column::PITCH]);
        let secant = 1.0 / tilt_max.min(MAX_PITCH).cos();
        let tilt_source = self.state_rounding(tilt_max)
            + self.rounding(dt * (self.max_rate * secant + k1 * std::f64::consts::FRAC_PI_2))
            + self.rounding(dt * k1 * asin_slope(reference, record));
        let heading_max = self.max[column::HEADING];
        let heading_source = self.state_rounding(heading_max)
            + self.rounding(dt * (self.max_rate * secant + k2 * (self.max_compass + heading_max)));
        // The attitude errors before this step turn the specific force and the water speed;
        // a roll or pitch error also changes the Euler rates `T(φ, θ)·ω` themselves, by at
        // most `L = ‖ω‖·(1 + |tan θ| + sec θ)·sec θ` per radian (large near θ = ±π/2, where
        // the filters' attitudes part).
        let (e_tilt, e_heading) = (self.tilt.0, self.heading.0);
        let theta = finite(reference.values[column::PITCH].unwrap_or(0.0)).abs().min(MAX_PITCH);
        let rate = [field::P, field::Q, field::R]
            .map(|f| finite(record.wide[f]).powi(2))
            .iter()
            .sum::<f64>()
            .sqrt();
        let sensitivity = euler_rate_sensitivity(rate, theta);
        self.tilt.step(k1, dt, tilt_source + dt * sensitivity * e_tilt);
        self.heading.step(k2, dt, heading_source + dt * sensitivity * e_tilt);
        self.bias.step(
            kb,
            dt,
            self.rounding(
                self.max[column::BIAS_P]
                    .max(self.max[column::BIAS_Q])
                    .max(self.max[column::BIAS_R])
                    .max(1.0),
            ),
        );
        let force = residual_force(reference, record);
        let water_speed = finite(record.wide[field::WATER_SPEED]).abs();
        let speed_max = self.max[column::V_NORTH].max(self.max[column::V_EAST]).max(1.0);
        let rho_v = self.state_rounding(speed_max)
            + self.rounding(dt * (GRAVITY + force + k3 * (water_speed + speed_max)))
            + dt * ((GRAVITY + force) * e_tilt + (force + k3 * water_speed) * e_heading);
        // No feedback holds the vertical channel: an attitude error turns the specific force
        // into it, and the sum keeps it.
        self.vertical_drift += dt * ((GRAVITY + force) * e_tilt + force * e_heading);
        self.depth_drift += dt * self.vertical_velocity();
        for model in &mut self.horizontal {
            let [v, _, c] = model.bound();
            let rho_p = dt * (k3 * dt * (v + c) + rho_v);
            model.integrate(dt, k3, rho_v, rho_p);
        }
        for model in &mut self.carried_current {
            model.drift(dt, k3);
        }
    }

    fn fix(&mut self, time: f64) {
        let interval = time - self.last_fix;
        self.last_fix = time;
        // The update `c += K4·(p_gps − p)/I` rounds at the size of the current and of the
        // increment; its own position's random walk reaches the current through K4/I.
        // The increment is at most twice the largest current (before and after it).
        let current = self.max[column::CURRENT_NORTH].max(self.max[column::CURRENT_EAST]);
        let walk = self.position_walk(column::NORTH).max(self.position_walk(column::EAST));
        let gain = if interval > 0.0 { self.context.k4 / interval } else { 0.0 };
        let rho_c = self.state_rounding(current) + self.rounding(current.max(1.0)) + gain * walk;
        for model in &mut self.horizontal {
            model.fix(self.context.k4, interval, rho_c);
        }
        self.depth_drift = 0.0;
    }

    /// The random walk of a position sum's roundings since the last fix: each side's sum
    /// rounds by half an ulp (ε·|x|) a step, so the difference by at most one ulp, `2·ε·|x|`.
    fn position_walk(&self, c: usize) -> f64 {
        2.0 * self.class.state_epsilon()
            * self.max[c].max(1.0)
            * ((self.rows_since_fix + 1) as f64).sqrt()
    }

    /// No water-speed feedback holds the vertical velocity: it is a running sum of the
    /// vertical acceleration, whose reading (≈ g before gravity removal) carries the rounding
    /// (a random walk of `g·Δt` steps), and of the attitude errors' share of it.
    fn vertical_velocity(&self) -> f64 {
        self.rounding(
            GRAVITY * self.max_step * ((self.row + 1) as f64).sqrt()
                + self.max[column::V_DOWN].max(1.0),
        ) + self.vertical_drift
    }

    fn tolerances(&self) -> [Option<f64>; 15] {
        let mut bound = [0.0f64; 3];
        for model in &self.horizontal {
            let b = model.bound();
            for k in 0..3 {
                bound[k] = bound[k].max(b[k]);
            }
        }
        let mut tol = [None; 15];
        for c in [column::NORTH, column::EAST] {
            tol[c] = Some(bound[P] + self.position_walk(c));
        }
        tol[column::DEPTH] = Some(self.position_walk(column::DEPTH) + self.depth_drift);
        tol[column::ROLL] = Some(self.tilt.0);
        tol[column::PITCH] = Some(self.tilt.0);
        tol[column::HEADING] = Some(self.heading.0);
        tol[column::V_NORTH] =
            Some(bound[V] + self.rounding(self.max[column::V_NORTH].max(self.max[column::V_EAST])));
        tol[column::V_EAST] = tol[column::V_NORTH];
        tol[column::V_DOWN] = Some(self.vertical_velocity());
        for c in [column::CURRENT_NORTH, column::CURRENT_EAST] {
            tol[c] = Some(bound[C] + self.rounding(self.max[c]));
        }
        for c in [column::BIAS_P, column::BIAS_Q, column::BIAS_R] {
            tol[c] = Some(self.bias.0 + self.rounding(self.max[c]));
        }
        tol
    }
}

/// Widens each group's envelope to the largest distance of its columns at this row (a
/// non-finite distance makes it infinite: the linearised bound decides).
fn widen(envelope: &mut [f64; 15], distance: &[Option<f64>; 15]) {
    for group in ENVELOPE_GROUPS {
        let largest = group.iter().filter_map(|c| distance[*c]).fold(envelope[group[0]], f64::max);
        for &c in group {
            envelope[c] = largest;
        }
    }
}

/// A non-finite input counts as 0 here: the comparison itself rejects it, and the bound stays
/// finite.
fn finite(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}

/// How close to ±1 a tilt argument must be for a skip on one side only to be the rounding's:
/// the float C++ forms it with ε = 2⁻²⁴ relative error per factor, a few of them.
pub const THRESHOLD_WIDTH: f64 = 16.0 * f32::EPSILON as f64;

/// What a rounding of the tilt arguments (roll `ÿ/(g·cos θ)`, pitch `ẍ/g`) makes of their
/// `asin`, per unit of relative rounding: `|x|/√(1 − x²)`, the larger of the two, taken at
/// [`THRESHOLD_WIDTH`] from ±1 at most (nearer, the branch itself is the rounding's). Near
/// the inclination threshold it is hundreds; level, 0.
pub fn asin_slope(reference: &StateRow, record: &MissionRecord) -> f64 {
    let theta = finite(reference.values[column::PITCH].unwrap_or(0.0));
    let roll = finite(record.wide[field::AY] / (GRAVITY * theta.cos()));
    let pitch = finite(record.wide[field::AX] / GRAVITY);
    let slope = |x: f64| {
        let x = x.abs().min(1.0);
        x / (1.0 - x * x).max(2.0 * THRESHOLD_WIDTH).sqrt()
    };
    slope(roll).max(slope(pitch))
}

/// `|f + g_body(φ, θ)|`: the specific force left after removing gravity with the reference's
/// attitude, ft/s² (what an attitude error rotates into the velocity).
pub fn residual_force(reference: &StateRow, record: &MissionRecord) -> f64 {
    let angle = |c: usize| finite(reference.values[c].unwrap_or(0.0));
    let (phi, theta) = (angle(column::ROLL), angle(column::PITCH));
    let f = [field::AX, field::AY, field::AZ].map(|k| finite(record.wide[k]));
    let g = [
        -GRAVITY * theta.sin(),
        GRAVITY * phi.sin() * theta.cos(),
        GRAVITY * phi.cos() * theta.cos(),
    ];
    (0..3).map(|k| (f[k] + g[k]).powi(2)).sum::<f64>().sqrt()
}
