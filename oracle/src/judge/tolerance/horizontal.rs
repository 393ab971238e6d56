//! The horizontal position's tolerance through GPS feedback: a zonotope of signed generators
//! (velocity, position, current), reduced by boxing the smallest (Girard).

use super::*;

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
pub(super) const V: usize = 0;
pub(super) const P: usize = 1;
pub(super) const C: usize = 2;

/// The horizontal error of one axis under one variant's equations.
#[derive(Debug, Clone, PartialEq)]
pub struct Horizontal {
    pub variant: Variant,
    /// Effects of the roundings before the last fix, each propagated with its sign.
    generators: Vec<Generator>,
    /// This leg's sources `(Δt, K3·Δt, ρ_v, ρ_p)`, kept until the fix turns them into
    /// generators.
    leg: Vec<[f64; 4]>,
    /// The exact bound `(v, p)` of this leg's sources (all coefficients ≥ 0 between fixes).
    leg_bound: [f64; 2],
    /// [`Horizontal::bound`], summed in the pass that moves the generators (the tolerance
    /// asks for it twice a step; the generators are the check's most frequent loop).
    bound: Generator,
}

impl Horizontal {
    pub fn new(variant: Variant) -> Self {
        Horizontal {
            variant,
            generators: vec![],
            leg: vec![],
            leg_bound: [0.0; 2],
            bound: [0.0; 3],
        }
    }

    /// A rounding's effect added as a generator of its own.
    pub fn push(&mut self, generator: Generator) {
        self.generators.push(generator);
        self.bound = self.sum();
    }

    pub fn generators(&self) -> &[Generator] {
        &self.generators
    }

    pub fn leg_bound(&self) -> [f64; 2] {
        self.leg_bound
    }

    /// The bound `(v, p, c)` now.
    pub fn bound(&self) -> Generator {
        self.bound
    }

    /// The leg's bound plus every generator's magnitude, in the generators' order.
    fn sum(&self) -> Generator {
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
        let v = self.leg_bound[0];
        self.leg_bound = [(1.0 - a).abs() * v + rho_v, self.leg_bound[1] + dt * v + rho_p];
        self.move_generators(dt, k3);
        self.leg.push([dt, a, rho_v, rho_p]);
    }

    /// One integration step that adds no source: the generators move, the leg is untouched
    /// (a model whose only error is what it was given, e.g. the current carried from a fix).
    pub fn drift(&mut self, dt: f64, k3: f64) {
        self.move_generators(dt, k3);
    }

    /// Moves every generator one step and sums the bound as `sum` does, in the same order:
    /// the same bits.
    fn move_generators(&mut self, dt: f64, k3: f64) {
        let a = k3 * dt;
        let (into_velocity, into_position) = match self.variant {
            Variant::New => (0.0, dt),
            Variant::Original => (a, 0.0),
        };
        let mut b = [self.leg_bound[0], self.leg_bound[1], 0.0];
        for g in &mut self.generators {
            let v = g[V];
            g[V] = (1.0 - a) * v + into_velocity * g[C];
            g[P] += dt * v + into_position * g[C];
            for k in 0..3 {
                b[k] += g[k].abs();
            }
        }
        self.bound = b;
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
        self.bound = self.sum();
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
    // Largest first, ties in their order (a stable sort): each norm computed once.
    let mut by_norm: Vec<(f64, Generator)> = generators.iter().map(|g| (norm(g), *g)).collect();
    by_norm.sort_by(|x, y| y.0.total_cmp(&x.0));
    generators.clear();
    generators.extend(by_norm.into_iter().map(|(_, g)| g));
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
