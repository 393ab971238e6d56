//! The tolerance table: how far two implementations may differ and still "agree within float
//! tolerance". Defined here once; TOLERANCES.md gives the derivation.
//!
//! The tolerance of a row is a bound on the linearised error equations of the filter driven
//! by one rounding per operation of every step so far. Per step (Δt the time since the last
//! integrated row, `S·ε` the rounding of one step, see [`STEP_FACTOR`]):
//!
//! | state | error recurrence |
//! |-------|------------------|
//! | roll, pitch | `e' = (\|1 − K1·Δt\| + Δt·L)·e + S·ε·(\|φ,θ\|max + Δt·(\|ω\|max·sec θ + K1·π/2))`, `L = ‖ω‖·(1 + \|tan θ\| + sec θ)·sec θ` |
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
const QUANTITIES: [&[usize]; 4] = [&[column::NORTH, column::EAST], &[column::V_NORTH, column::V_EAST], &[column::CURRENT_NORTH, column::CURRENT_EAST], &[column::ROLL, column::PITCH, column::HEADING]];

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
        extent = extent.max(finite(r.wide[field::NORTH]).abs()).max(finite(r.wide[field::EAST]).abs());
    }
    let by_speed = (speed / BOUND_SPEED).max(1.0);
    let by_extent = (extent / BOUND_EXTENT).max(1.0);
    let base = bound();
    Largest { position: base.position * by_speed.max(by_extent), velocity: base.velocity * by_speed, current: base.current * by_speed, attitude: base.attitude }
}

/// How much an attitude error of 1 rad changes the Euler-angle rates at body rate `rate`
/// and pitch `θ`: the derivatives of `φ̇ = p + (q sin φ + r cos φ) tan θ` and
/// `ψ̇ = (q sin φ + r cos φ) sec θ` with respect to φ and θ are bounded by
/// `|ω|·(1 + tan θ + sec θ)·sec θ`.
pub fn euler_rate_sensitivity(rate: f64, theta: f64) -> f64 {
    rate * (1.0 + theta.tan() + 1.0 / theta.cos()) / theta.cos()
}

/// A linear error `e' = |1 − K·Δt|·e + source`: the error of a state held by a feedback gain K.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Decaying(pub f64);

impl Decaying {
    pub fn step(&mut self, gain: f64, dt: f64, source: f64) -> f64 {
        self.0 = (1.0 - gain * dt).abs() * self.0 + source;
        self.0
    }
}

/// One generator of the horizontal error: the signed effect of some roundings on the
/// velocity, position and current of one axis.
pub type Generator = [f64; 3];
const V: usize = 0;
const P: usize = 1;
const C: usize = 2;

/// The horizontal error of one axis under one variant's equations.
#[derive(Debug, Clone, PartialEq)]
pub struct Horizontal {
    pub variant: Variant,
    /// Effects of the roundings before the last fix, each propagated with its sign.
    pub generators: Vec<Generator>,
    /// This leg's sources `(Δt, K3·Δt, ρ_v, ρ_p)`, kept until the fix turns them into
    /// generators.
    pub leg: Vec<[f64; 4]>,
    /// The exact bound `(v, p)` of this leg's sources (all coefficients ≥ 0 between fixes).
    pub leg_bound: [f64; 2],
}

impl Horizontal {
    pub fn new(variant: Variant) -> Self {
        Horizontal { variant, generators: vec![], leg: vec![], leg_bound: [0.0; 2] }
    }

    /// The bound `(v, p, c)` now.
    pub fn bound(&self) -> Generator {
        let mut b = [self.leg_bound[0], self.leg_bound[1], 0.0];
        for g in &self.generators {
            for k in 0..3 {
                b[k] += g[k].abs();
            }
        }
        b
    }

    /// One integration step of length `dt` with velocity gain `k3` and sources `ρ_v`, `ρ_p`.
    pub fn integrate(&mut self, dt: f64, k3: f64, rho_v: f64, rho_p: f64) {
        let a = k3 * dt;
        let (into_velocity, into_position) = match self.variant {
            Variant::New => (0.0, dt),
            Variant::Original => (a, 0.0),
        };
        for g in &mut self.generators {
            let v = g[V];
            g[V] = (1.0 - a) * v + into_velocity * g[C];
            g[P] += dt * v + into_position * g[C];
        }
        let v = self.leg_bound[0];
        self.leg_bound = [(1.0 - a).abs() * v + rho_v, self.leg_bound[1] + dt * v + rho_p];
        self.leg.push([dt, a, rho_v, rho_p]);
    }

    /// A GPS fix after an interval `interval` since the last one: the position is reset and
    /// the current moves by `K4·(p_gps − p)/I`; `rho_c` is the current update's own rounding.
    pub fn fix(&mut self, k4: f64, interval: f64, rho_c: f64) {
        let gain = if interval > 0.0 { k4 / interval } else { 0.0 };
        let leg = self.leg_generators();
        self.generators.extend(leg);
        for g in &mut self.generators {
            g[C] -= gain * g[P];
            g[P] = 0.0;
        }
        self.generators.push([0.0, 0.0, rho_c]);
        self.leg.clear();
        self.leg_bound = [0.0; 2];
        reduce(&mut self.generators, GENERATORS);
    }

    /// Each of this leg's sources as its `(v, p)` effect now: backwards, a unit velocity
    /// error before a step of `(Δt, a)` becomes `(1 − a)` velocity and `Δt` position.
    fn leg_generators(&self) -> Vec<Generator> {
        let (mut alpha, mut beta) = (1.0, 0.0);
        let mut out = Vec::with_capacity(self.leg.len());
        for &[dt, a, rho_v, rho_p] in self.leg.iter().rev() {
            out.push([rho_v * alpha, rho_v * beta + rho_p, 0.0]);
            beta += dt * alpha;
            alpha *= (1.0 - a).abs();
        }
        out
    }
}

/// Keeps the `limit − 3` largest generators (by ℓ1 norm) and replaces the others by their
/// interval hull, three axis generators: sound, and the hull is propagated with signs again.
pub fn reduce(generators: &mut Vec<Generator>, limit: usize) {
    if generators.len() <= limit {
        return;
    }
    let norm = |g: &Generator| g.iter().map(|x| x.abs()).sum::<f64>();
    generators.sort_by(|x, y| norm(y).total_cmp(&norm(x)));
    let mut hull = [0.0; 3];
    for g in generators.drain(limit - 3..) {
        for k in 0..3 {
            hull[k] += g[k].abs();
        }
    }
    for (k, h) in hull.iter().enumerate().filter(|(_, h)| **h > 0.0) {
        let mut g = [0.0; 3];
        g[k] = *h;
        generators.push(g);
    }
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
            horizontal: variants.into_iter().map(Horizontal::new).collect(),
            envelope: None,
            vertical_sum: 0.0,
            step: 0.0,
            largest: Largest::default(),
            widest: Widest::default(),
        }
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
    /// `max(floor, min(linear bound, shadow factor · envelope))`, the envelope the largest
    /// shadow distance of its group so far. A row the shadow did not reach (`None`) ends the
    /// shadow for the rest of the run: the linearised bound alone decides from there.
    pub fn next_measured(&mut self, reference: &StateRow, record: &MissionRecord, shadow: Option<&[Option<f64>; 15]>) -> [Option<f64>; 15] {
        let linear = self.next_linear(reference, record);
        let envelope = match (self.envelope.as_mut(), shadow) {
            (Some(envelope), Some(distance)) => {
                widen(envelope, distance);
                let mut effective = *envelope;
                self.vertical_sum = if reference.step.is_fix() { 0.0 } else { self.vertical_sum + self.step * envelope[column::V_DOWN] };
                effective[column::DEPTH] = effective[column::DEPTH].max(self.vertical_sum);
                Some(effective)
            }
            _ => None,
        };
        if shadow.is_none() {
            self.envelope = None;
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

    /// `max(floor, min(linear, shadow factor · envelope))` per column.
    fn decide(&self, linear: [Option<f64>; 15], envelope: Option<&[f64; 15]>) -> [Option<f64>; 15] {
        let mut tol = linear;
        for (c, t) in tol.iter_mut().enumerate() {
            if let Some(t) = t {
                let measured = envelope.map_or(f64::INFINITY, |e| shadow_factor(self.class) * e[c]);
                *t = t.min(measured).max(self.floor(c));
            }
        }
        tol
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
        for (columns, (largest, at)) in QUANTITIES.iter().zip([(position, p), (velocity, v), (current, c), (attitude, a)]) {
            for &k in *columns {
                if let Some(t) = tol[k].filter(|t| t > largest) {
                    (*largest, *at) = (t, Place { row, time, column: crate::io::states::COLUMNS[k] });
                }
            }
        }
    }

    /// The linearised bound of the next row alone, without the floor (advances the error
    /// model): the documented upper bound, which the hand-worked tests pin term by term.
    pub fn next_linear(&mut self, reference: &StateRow, record: &MissionRecord) -> [Option<f64>; 15] {
        self.observe(reference, record);
        let time = finite(reference.values[column::TIME].unwrap_or(0.0));
        let integrates = matches!(reference.step, StepKind::Integrated | StepKind::IntegratedAndReset);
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
        let tilt_source = self.state_rounding(tilt_max) + self.rounding(dt * (self.max_rate * secant + k1 * std::f64::consts::FRAC_PI_2));
        let heading_max = self.max[column::HEADING];
        let heading_source = self.state_rounding(heading_max) + self.rounding(dt * (self.max_rate * secant + k2 * (self.max_compass + heading_max)));
        // The attitude errors before this step turn the specific force and the water speed;
        // a roll or pitch error also changes the Euler rates `T(φ, θ)·ω` themselves, by at
        // most `L = ‖ω‖·(1 + |tan θ| + sec θ)·sec θ` per radian (large near θ = ±π/2, where
        // the filters' attitudes part).
        let (e_tilt, e_heading) = (self.tilt.0, self.heading.0);
        let theta = finite(reference.values[column::PITCH].unwrap_or(0.0)).abs().min(MAX_PITCH);
        let rate = [field::P, field::Q, field::R].map(|f| finite(record.wide[f]).powi(2)).iter().sum::<f64>().sqrt();
        let sensitivity = euler_rate_sensitivity(rate, theta);
        self.tilt.step(k1, dt, tilt_source + dt * sensitivity * e_tilt);
        self.heading.step(k2, dt, heading_source + dt * sensitivity * e_tilt);
        self.bias.step(kb, dt, self.rounding(self.max[column::BIAS_P].max(self.max[column::BIAS_Q]).max(self.max[column::BIAS_R]).max(1.0)));
        let force = residual_force(reference, record);
        let water_speed = finite(record.wide[field::WATER_SPEED]).abs();
        let speed_max = self.max[column::V_NORTH].max(self.max[column::V_EAST]).max(1.0);
        let rho_v =
            self.state_rounding(speed_max) + self.rounding(dt * (GRAVITY + force + k3 * (water_speed + speed_max))) + dt * ((GRAVITY + force) * e_tilt + (force + k3 * water_speed) * e_heading);
        // No feedback holds the vertical channel: an attitude error turns the specific force
        // into it, and the sum keeps it.
        self.vertical_drift += dt * ((GRAVITY + force) * e_tilt + force * e_heading);
        self.depth_drift += dt * self.vertical_velocity();
        for model in &mut self.horizontal {
            let [v, _, c] = model.bound();
            let rho_p = dt * (k3 * dt * (v + c) + rho_v);
            model.integrate(dt, k3, rho_v, rho_p);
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
        2.0 * self.class.state_epsilon() * self.max[c].max(1.0) * ((self.rows_since_fix + 1) as f64).sqrt()
    }

    /// No water-speed feedback holds the vertical velocity: it is a running sum of the
    /// vertical acceleration, whose reading (≈ g before gravity removal) carries the rounding
    /// (a random walk of `g·Δt` steps), and of the attitude errors' share of it.
    fn vertical_velocity(&self) -> f64 {
        self.rounding(GRAVITY * self.max_step * ((self.row + 1) as f64).sqrt() + self.max[column::V_DOWN].max(1.0)) + self.vertical_drift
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
        tol[column::V_NORTH] = Some(bound[V] + self.rounding(self.max[column::V_NORTH].max(self.max[column::V_EAST])));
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

/// `|f + g_body(φ, θ)|`: the specific force left after removing gravity with the reference's
/// attitude, ft/s² (what an attitude error rotates into the velocity).
pub fn residual_force(reference: &StateRow, record: &MissionRecord) -> f64 {
    let angle = |c: usize| finite(reference.values[c].unwrap_or(0.0));
    let (phi, theta) = (angle(column::ROLL), angle(column::PITCH));
    let f = [field::AX, field::AY, field::AZ].map(|k| finite(record.wide[k]));
    let g = [-GRAVITY * theta.sin(), GRAVITY * phi.sin() * theta.cos(), GRAVITY * phi.cos() * theta.cos()];
    (0..3).map(|k| (f[k] + g[k]).powi(2)).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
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
            h.generators.push([1.0, 0.0, 2.0]);
            h.integrate(0.1, 0.5, 0.0, 0.0);
            assert_relative_eq!(h.generators[0][V], v);
            assert_relative_eq!(h.generators[0][P], p);
            assert_relative_eq!(h.generators[0][C], 2.0, epsilon = 0.0);
        }
    }

    #[test]
    fn a_fix_with_no_time_since_the_last_moves_no_current() {
        let mut h = Horizontal::new(Variant::New);
        h.generators.push([0.0, 1.0, 0.5]);
        h.fix(0.7, 0.0, 0.0);
        assert_eq!(h.generators[0], [0.0, 0.0, 0.5], "K4/0 is not applied: the current keeps its error");
    }

    #[test]
    fn the_describe_text_names_the_class_and_its_epsilon() {
        assert_eq!(ToleranceClass::Single.describe(), "single vs single (ε = 2^-24)");
        assert_eq!(ToleranceClass::DoubleWithFloatMatrices.describe(), "double vs C++ float matrices (ε = 2^-24)");
        assert_eq!(ToleranceClass::Double.describe(), "double vs double (ε = 2^-53)");
    }

    #[test]
    fn a_fix_takes_k4_over_the_interval_of_the_position_error_into_the_current() {
        let mut h = Horizontal::new(Variant::New);
        h.integrate(0.1, 0.5, 1.0, 0.0);
        h.integrate(0.1, 0.5, 2.0, 0.5);
        // Exact bound between fixes: v = 0.95·1 + 2, p = 0.1·1 + 0.5.
        assert_relative_eq!(h.leg_bound[0], 2.95);
        assert_relative_eq!(h.leg_bound[1], 0.6);
        assert_eq!(h.bound(), [2.95, 0.6, 0.0]);
        h.fix(0.7, 2.0, 0.25);
        // The first source: (0.95, 0.1) → c = −0.7/2·0.1; the second (2, 0.5) → −0.7/2·0.5.
        let mut g = h.generators.clone();
        g.sort_by(|x, y| x[V].total_cmp(&y[V]));
        assert_eq!(g.len(), 3);
        assert_relative_eq!(g[0][C], 0.25);
        assert_relative_eq!(g[1][V], 0.95);
        assert_relative_eq!(g[1][C], -0.035);
        assert_relative_eq!(g[2][V], 2.0);
        assert_relative_eq!(g[2][C], -0.175);
        assert!(g.iter().all(|g| g[P] == 0.0));
        assert_eq!(h.leg_bound, [0.0; 2]);
        // A second fix one second later cancels part of the current's own error: c − 0.7·c.
        let mut h = Horizontal::new(Variant::New);
        h.generators.push([0.0, 0.0, 1.0]);
        for _ in 0..10 {
            h.integrate(0.1, 0.5, 0.0, 0.0);
        }
        h.fix(0.7, 1.0, 0.0);
        assert_relative_eq!(h.bound()[C], 0.3, epsilon = 1e-12);
    }

    #[test]
    fn reduction_keeps_the_largest_and_boxes_the_rest() {
        let mut g = vec![[4.0, 0.0, 0.0], [0.0, -1.0, 1.0], [1.0, 0.0, -2.0], [0.5, 0.5, 0.0], [0.0, 0.0, 9.0]];
        reduce(&mut g, 4);
        assert_eq!(g, vec![[0.0, 0.0, 9.0], [5.5, 0.0, 0.0], [0.0, 1.5, 0.0], [0.0, 0.0, 3.0]]);
        let mut few = vec![[1.0, 2.0, 3.0]];
        reduce(&mut few, 4);
        assert_eq!(few, vec![[1.0, 2.0, 3.0]]);
        // A limit of 6 keeps the 3 largest; the boxed ones have no position part, so the hull
        // adds two axis generators, not a zero third.
        let mut g: Vec<Generator> = (1..=8).map(|k| [k as f64, 0.0, if k % 2 == 0 { 0.5 } else { 0.0 }]).collect();
        reduce(&mut g, 6);
        assert_eq!(g, vec![[8.0, 0.0, 0.5], [7.0, 0.0, 0.0], [6.0, 0.0, 0.5], [15.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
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
        let floored = Tolerances::new(ToleranceClass::Single, context()).next(&row(0.1, StepKind::Integrated), &level(0.1));
        let floor = FLOOR_FACTOR * E;
        assert_relative_eq!(floored[column::ROLL].unwrap(), tilt.max(floor));
        assert_relative_eq!(floored[column::HEADING].unwrap(), floor);
        assert_relative_eq!(floored[column::NORTH].unwrap(), (0.1 * rho_v + 2.0 * E).max(floor));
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
        assert_relative_eq!(tol[column::EAST].unwrap(), (factor * 3e-6).min(bound[column::EAST].unwrap()).max(FLOOR_FACTOR * E));
        // A distance beyond the bound: the bound decides (it is the documented upper bound).
        assert_relative_eq!(tol[column::V_NORTH].unwrap(), bound[column::V_NORTH].unwrap());
        // Heading: no distance, no bound: the floor.
        assert_relative_eq!(tol[column::HEADING].unwrap(), FLOOR_FACTOR * E);
        // The envelope is a running maximum: a smaller distance on the next row keeps it.
        let next = t.next_measured(&row(0.2, StepKind::Integrated), &level(0.2), Some(&distance(&[(column::EAST, 1e-7)])));
        let bound = linear.next_linear(&row(0.2, StepKind::Integrated), &level(0.2));
        assert_relative_eq!(next[column::EAST].unwrap(), (factor * 3e-6).min(bound[column::EAST].unwrap()).max(FLOOR_FACTOR * E));
        // A row the shadow did not reach ends it: from there the bound (with the floor) decides.
        let after = t.next_measured(&row(0.3, StepKind::Integrated), &level(0.3), None);
        let bound = linear.next_linear(&row(0.3, StepKind::Integrated), &level(0.3));
        assert_relative_eq!(after[column::V_NORTH].unwrap(), bound[column::V_NORTH].unwrap().max(FLOOR_FACTOR * E));
        let again = t.next_measured(&row(0.4, StepKind::Integrated), &level(0.4), Some(&d));
        assert!(again[column::V_NORTH].unwrap() > FLOOR_FACTOR * E && t.envelope.is_none(), "the shadow does not come back");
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
        let second = t.next_measured(&row(0.2, StepKind::Integrated), &level(0.2), Some(&distance(&[])));
        assert_relative_eq!(t.vertical_sum, 0.2 * 1e-6, max_relative = 1e-12);
        assert!(second[column::DEPTH].unwrap() >= first[column::DEPTH].unwrap());
        assert_relative_eq!(second[column::DEPTH].unwrap(), (factor * 0.2e-6).max(t.floor(column::DEPTH)), max_relative = 1e-12);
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
        assert_relative_eq!(t.floor(column::NORTH), (FLOOR_FACTOR * E * 1500.0).max(2.0 * E * 1500.0 * 5f64.sqrt()), max_relative = 1e-12);
        assert_relative_eq!(t.floor(column::V_NORTH), FLOOR_FACTOR * E, max_relative = 1e-12);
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
            let tol = t.next_linear(&row(k as f64 * 0.05, StepKind::Integrated), &level(k as f64 * 0.05));
            if k == 4 {
                assert_relative_eq!(tol[column::V_DOWN].unwrap(), STEP_FACTOR * E * (GRAVITY * 0.05 * 2.0 + 1.0) + t.vertical_drift, max_relative = 1e-12);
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
        assert_relative_eq!(second[column::V_NORTH].unwrap(), 0.95 * rho_v + rho_v + 0.1 * GRAVITY * tilt, max_relative = 1e-12);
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
        assert_relative_eq!(fix[column::NORTH].unwrap(), 2.0 * E * (10.0f64).sqrt(), max_relative = 1e-12);
        let walk = 2.0 * E * (10.0f64).sqrt();
        let current = fix[column::CURRENT_NORTH].unwrap();
        assert!(current > 0.7 * (before[column::NORTH].unwrap() - walk) * 0.99 && current < 0.7 * before[column::NORTH].unwrap() * 1.01 + STEP_FACTOR * E, "{current}");
        assert_relative_eq!(fix[column::V_NORTH].unwrap(), before[column::V_NORTH].unwrap(), max_relative = 1e-12);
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
        let values = [0.0, 10.0, -20.0, 2.0, 0.1, 0.2, 1.0, 3.0, -4.0, 0.5, 0.5, -0.25, 0.01, -0.02, 0.03];
        let row = |time: f64, step| {
            let mut v = values.map(Some);
            v[column::TIME] = Some(time);
            StateRow { values: v, step }
        };
        let record = |time: f64| MissionRecord::from_wide([time, 1.0, -2.0, -30.0, 0.1, -0.2, 0.3, 1.2, 5.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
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
        let tilt_source = s_state * 0.2 + s * (dt * (rate * secant + 0.6 * FRAC_PI_2));
        let heading_source = s_state * 1.0 + s * (dt * (rate * secant + 0.6 * (1.2 + 1.0)));
        let sensitivity = rate * (1.0 + 0.2f64.tan() + secant) * secant;
        let (tilt1, heading1) = (tilt_source, heading_source);
        let tilt2 = (1.0 - 0.06) * tilt1 + tilt_source + dt * sensitivity * tilt1;
        let heading2 = (1.0 - 0.06) * heading1 + heading_source + dt * sensitivity * tilt1;
        let bias2 = (1.0 - 0.03) * s + s;
        let gravity_body = [-g * 0.2f64.sin(), g * 0.1f64.sin() * 0.2f64.cos(), g * 0.1f64.cos() * 0.2f64.cos()];
        let force = ((1.0 + gravity_body[0]).powi(2) + (-2.0 + gravity_body[1]).powi(2) + (-30.0 + gravity_body[2]).powi(2)).sqrt();
        let rho_v = |e_tilt: f64, e_heading: f64| s_state * 4.0 + s * (dt * (g + force + 0.5 * (5.0 + 4.0))) + dt * ((g + force) * e_tilt + (force + 0.5 * 5.0) * e_heading);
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
        for (class, eps, eps_state) in [(ToleranceClass::Single, E, E), (ToleranceClass::DoubleWithFloatMatrices, E, f64::EPSILON / 2.0)] {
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
        t.horizontal[0].generators.push([0.0, 0.0, 2.0]);
        let tol = t.next_linear(&row(0.1, StepKind::Integrated), &level(0.1));
        let s = STEP_FACTOR * E;
        let rho_v = s * 1.0 + s * (0.1 * (GRAVITY + 0.5 * 1.0));
        // The leg's position source: Δt·(K3·Δt·(v + c) + ρ_v) with v = 0 and c = 2 ft/s; the
        // generator itself moves by Δt·c (new variant).
        let rho_p = 0.1 * (0.5 * 0.1 * (0.0 + 2.0) + rho_v);
        let walk = 2.0 * E * 1.0;
        assert_relative_eq!(tol[column::NORTH].unwrap(), 0.2 + rho_p + walk, max_relative = 1e-12);
    }
}
