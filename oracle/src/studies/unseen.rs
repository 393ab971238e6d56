//! Missions and gains the fixtures do not hold: thesis-scale cases drawn from a seed, on which
//! every must-agree pair is compared and small errors are injected (TOLERANCES.md, "Unseen
//! missions"). `cargo test` runs a fixed-seed subset (`tests/it/unseen.rs`); the long run is
//! `cargo run --release --example unseen_missions -- CASES`.
//!
//! A case is a mission of the thesis's kind (one speed of 1–4 ft/s, two to four dives of
//! 30–80 s between surfaced legs with GPS fixes, turns and roll manoeuvres, a current of up to
//! 1 ft/s per axis, the thesis's noise or none, at most 1 540 ft from the start) and gains
//! drawn over the thesis's whole range: K1…K4 uniform in [0, 1], or every fourth case one of the
//! corners without attitude feedback (K1 = K2 = 0, K3 and K4 at 0.1 or 0.9); the LISP's kb
//! (0 or up to 0.3) and initial current estimate. Both variants run in every case (the four
//! must-agree pairs).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::implementations::{Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::mission::Mission;
use crate::io::segments::TrajectorySegment;
use crate::io::simulate::{sim_lisp, Current, ThesisNoise};
use crate::io::states::column;
use crate::judge::compare::{compare_runs, compare_shadowed, Check, Outcome, PairResult};
use crate::judge::negative::legs;
use crate::judge::shadow::Shadow;
use crate::registry::{lookup, must_agree_pairs};
use crate::tolerance_class::ToleranceClass;

/// The corners of the thesis's gain range without attitude feedback: (K1, K2, K3, K4).
pub const CORNERS: [[f32; 4]; 4] =
    [[0.0, 0.0, 0.1, 0.1], [0.0, 0.0, 0.1, 0.9], [0.0, 0.0, 0.9, 0.1], [0.0, 0.0, 0.9, 0.9]];

/// Every this many seeds, a case takes the next corner instead of drawn gains.
pub const CORNER_EVERY: u64 = 4;

/// The farthest a case's mission goes from its start, ft (the thesis's missions: 1 540 ft).
pub const EXTENT_FT: f64 = 1540.0;

/// The errors injected into the judged side of each pair: north, ft.
pub const LAST_DEEP_ERROR_FT: f64 = 0.1;
pub const LATE_DIVE_ERROR_FT: f64 = 0.01;

/// One drawn case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub seed: u64,
    pub trajectory: Vec<TrajectorySegment>,
    /// North, east, ft/s.
    pub current: (f64, f64),
    /// The thesis's noise with this seed, or none.
    pub noise: Option<u64>,
    /// K1, K2, K3, K4.
    pub gains: [f32; 4],
    /// The LISP's rate-bias gain and initial current estimate (north, east).
    pub kb: f32,
    pub initial_current: (f32, f32),
}

/// A number with at most `digits` decimals, uniform in `[low, high]`.
fn decimal(rng: &mut ChaCha8Rng, low: f64, high: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits);
    (rng.gen_range(low..=high) * scale).round() / scale
}

/// A segment from decimals, read wide and single as the trajectory reader reads them.
fn segment(
    time: f64,
    speed: Option<f64>,
    heading_rate: f64,
    depth: f64,
    roll: f64,
) -> TrajectorySegment {
    let single = |x: f64| format!("{x}").parse::<f32>().expect("a decimal");
    TrajectorySegment {
        time,
        speed,
        heading_rate,
        depth,
        roll_rate: roll,
        single: sans_port::perfect_autopilot::Segment {
            time: single(time),
            speed: speed.map(single),
            heading_rate: single(heading_rate),
            depth: single(depth),
            roll_rate: single(roll),
        },
    }
}

/// A thesis-like trajectory at `speed` lasting at most `duration` s: a surfaced start with a
/// turn, then dives (each with a turn and perhaps a roll manoeuvre) between surfaced legs.
fn trajectory(rng: &mut ChaCha8Rng, speed: f64, duration: f64) -> Vec<TrajectorySegment> {
    let s = Some(speed);
    let turn = |rng: &mut ChaCha8Rng| decimal(rng, -0.1, 0.1, 2);
    let mut out = vec![segment(0.0, s, 0.0, 0.0, 0.0)];
    let mut t = rng.gen_range(1..=3) as f64;
    out.push(segment(t, s, turn(rng), 0.0, 0.0));
    t += rng.gen_range(5..=15) as f64;
    for _ in 0..rng.gen_range(2..=4) {
        let (dive, depth) = (rng.gen_range(30..=80) as f64, decimal(rng, 0.3, 1.5, 1));
        if t + dive + 20.0 > duration {
            break;
        }
        out.push(segment(t, s, 0.0, depth, 0.0));
        let turn_at = t + rng.gen_range(5..=(dive as i32 / 2)) as f64;
        out.push(segment(turn_at, s, turn(rng), depth, 0.0));
        out.push(segment(turn_at + rng.gen_range(5..=15) as f64, s, 0.0, depth, 0.0));
        if rng.gen_bool(0.5) {
            let (at, rate) = (t + dive - 10.0, decimal(rng, 0.03, 0.12, 2));
            out.push(segment(at, s, 0.0, depth, rate));
            out.push(segment(at + 2.0, s, 0.0, depth, -rate));
            out.push(segment(at + 4.0, s, 0.0, depth, 0.0));
        }
        t += dive;
        out.push(segment(t, s, 0.0, 0.0, 0.0));
        t += rng.gen_range(15..=30) as f64;
    }
    out.push(segment(t, None, 0.0, 0.0, 0.0));
    out
}

impl Case {
    /// The case of `seed` (every fourth seed takes a corner of the gain range, in turn).
    pub fn draw(seed: u64) -> Case {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let speed = decimal(&mut rng, 1.0, 4.0, 1);
        let current = (decimal(&mut rng, -1.0, 1.0, 1), decimal(&mut rng, -1.0, 1.0, 1));
        let duration = EXTENT_FT / (speed + current.0.abs().max(current.1.abs()) * 1.5);
        let trajectory = trajectory(&mut rng, speed, duration.min(400.0));
        let noise = rng.gen_bool(0.5).then(|| rng.gen_range(0..1_000_000));
        let mut gain = || decimal(&mut rng, 0.0, 1.0, 3) as f32;
        let drawn = [gain(), gain(), gain(), gain()];
        let corner = seed / CORNER_EVERY % CORNERS.len() as u64;
        let gains =
            if seed.is_multiple_of(CORNER_EVERY) { CORNERS[corner as usize] } else { drawn };
        let kb = if rng.gen_bool(0.5) { 0.0 } else { decimal(&mut rng, 0.0, 0.3, 2) as f32 };
        let initial_current = if rng.gen_bool(0.5) {
            (0.0, 0.0)
        } else {
            (decimal(&mut rng, -1.0, 1.0, 1) as f32, decimal(&mut rng, -1.0, 1.0, 1) as f32)
        };
        Case { seed, trajectory, current, noise, gains, kb, initial_current }
    }

    /// The case's mission, as `sim-lisp` generates it.
    pub fn mission(&self) -> anyhow::Result<Mission> {
        let current = Current {
            north: format!("{:?}", self.current.0),
            east: format!("{:?}", self.current.1),
        };
        let noise = if self.noise.is_some() { ThesisNoise::Thesis } else { ThesisNoise::None };
        sim_lisp(&self.trajectory, &current, noise, self.noise.unwrap_or(0))
    }

    /// The case's gains as `port` takes them: kb and the initial current only where the
    /// filter has them (the LISP).
    pub fn gains(&self, port: &str) -> GainOverrides {
        let (north, east) = self.initial_current;
        let lisp = if port.starts_with("lisp") {
            format!(",kb={:?},current_north={north:?},current_east={east:?}", self.kb)
        } else {
            String::new()
        };
        GainOverrides::parse(&format!("{}{lisp}", self.k1_to_k4())).expect("the drawn gains parse")
    }

    /// K1…K4 alone (what every profile takes), as `--gains` text.
    pub fn k1_to_k4(&self) -> String {
        let [k1, k2, k3, k4] = self.gains;
        format!("k1={k1:?},k2={k2:?},k3={k3:?},k4={k4:?}")
    }
}

/// One must-agree pair on one case: its comparison and whether each injected error was
/// rejected (`None` where the mission has no submerged leg, or the pair did not reach it).
#[derive(Debug, Clone)]
pub struct Judged {
    pub port: &'static str,
    pub reference: &'static str,
    pub class: ToleranceClass,
    pub result: PairResult,
    /// +0.1 ft north on the last submerged record before the last dive's fix.
    pub last_deep_rejected: Option<bool>,
    /// +0.01 ft north on the record 75 % into the last dive.
    pub late_dive_rejected: Option<bool>,
    /// Which check rejected each injected error (`None` where it passed or was not made):
    /// the trajectory, or the step check where the trajectory would have let it pass.
    pub last_deep_by: Option<Check>,
    pub late_dive_by: Option<Check>,
}

/// The check that rejected a comparison (`None` if it did not disagree).
fn rejected_by(r: &PairResult) -> Option<Check> {
    match &r.outcome {
        Outcome::Diverged(d) => Some(d.check),
        _ if r.disagrees() => Some(Check::Trajectory),
        _ => None,
    }
}

/// Every must-agree pair on `case`, with the two injected errors.
pub fn judge(case: &Case) -> anyhow::Result<Vec<Judged>> {
    let mission = case.mission()?;
    let leg = legs(&mission).last().copied();
    let mut out = vec![];
    for (port, reference, class) in must_agree_pairs() {
        let gains = case.gains(port);
        let run = |id: &str| lookup(id)?.run(&mission, &gains, RunOptions::default());
        let (a, b) = (run(port)?, run(reference)?);
        let result = compare_runs((port, &a), (reference, &b), class, &gains, &mission);
        let injected = |row: usize, offset: f64| -> Option<Option<Check>> {
            let wrong = offset_north(&a, row, offset)?;
            let r = compare_runs((port, &wrong), (reference, &b), class, &gains, &mission);
            Some(rejected_by(&r))
        };
        let last_deep = leg.and_then(|(_, end)| injected(end - 1, LAST_DEEP_ERROR_FT));
        let late_dive = leg
            .and_then(|(start, end)| injected(start + 3 * (end - start) / 4, LATE_DIVE_ERROR_FT));
        out.push(Judged {
            port,
            reference,
            class,
            result,
            last_deep_rejected: last_deep.map(|by| by.is_some()),
            late_dive_rejected: late_dive.map(|by| by.is_some()),
            last_deep_by: last_deep.flatten(),
            late_dive_by: late_dive.flatten(),
        });
    }
    Ok(out)
}

/// `run` with `offset` ft added to its north on row `row` alone (`None` if it has no such row).
fn offset_north(run: &Run, row: usize, offset: f64) -> Option<Run> {
    let mut wrong = run.clone();
    let north = wrong.states.rows.get_mut(row)?.values[column::NORTH].as_mut()?;
    *north += offset;
    Some(wrong)
}

/// How many unseen cases `sans check --impl` judges each outside implementation on by default:
/// seeds 0–15, every corner of the gain range among them.
pub const OUTSIDE_CASES: u64 = 16;
/// The most `--unseen` takes (each case runs the program once).
pub const MAX_OUTSIDE_CASES: u64 = 1000;

/// An outside implementation judged on one unseen case against the reference it claims.
#[derive(Debug, Clone)]
pub struct OutsideCase {
    pub seed: u64,
    /// The gains both sides ran with (`--gains` text: K1…K4, the thesis's range).
    pub gains: String,
    pub result: PairResult,
}

impl OutsideCase {
    /// Whether the case fails the gate: a disagreement, or a comparison that did not cover
    /// every record (the cases are thesis-scale: the reference's own runs never part there).
    pub fn fails(&self) -> bool {
        self.result.disagrees() || self.result.covered() < 1.0
    }
}

/// Each outside implementation among `pairs` (its id `exec:…`) on the unseen cases of seeds
/// `0..count`, with K1…K4 only (what every profile takes), against the reference it claims:
/// where the fixtures' missions and gain sets end, a port tuned to them is still judged.
pub fn judge_outside(
    pairs: &[(String, String, ToleranceClass)],
    count: u64,
) -> anyhow::Result<Vec<OutsideCase>> {
    use anyhow::Context as _;
    use rayon::prelude::*;
    let outside =
        pairs.iter().filter(|(a, _, _)| a.starts_with(crate::implementations::outside::PREFIX));
    let jobs: Vec<(&(String, String, ToleranceClass), u64)> =
        outside.flat_map(|p| (0..count).map(move |seed| (p, seed))).collect();
    let one = |((a, b, class), seed): &(&(String, String, ToleranceClass), u64)| -> anyhow::Result<OutsideCase> {
        let case = Case::draw(*seed);
        let mission = case.mission()?;
        let gains = GainOverrides::parse(&case.k1_to_k4())?;
        let run = |id: &str| lookup(id)?.run(&mission, &gains, RunOptions::default());
        let (ra, rb) = (run(a)?, run(b)?);
        // The shadow reuses the reference's own run, as `check` measures it on a fixture.
        let shadow = Shadow::of_pair_reusing(a, b, *class, &gains, &mission, Some(&rb));
        let result =
            compare_shadowed((a, &ra), (b, &rb), *class, &gains, &mission, shadow.as_ref());
        Ok(OutsideCase { seed: *seed, gains: gains.to_argument(), result })
    };
    let results: Vec<anyhow::Result<OutsideCase>> = jobs
        .par_iter()
        .map(|job| {
            one(job).with_context(|| format!("{} on the unseen case of seed {}", job.0 .0, job.1))
        })
        .collect();
    results.into_iter().collect()
}
