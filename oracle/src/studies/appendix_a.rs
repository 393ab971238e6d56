//! Appendix A's data: every figure's caption (mission, language, variant, gains), the thesis
//! missions, the surfacing errors a figure is judged by, the noise study's settings, and the
//! claim record a verdict fills. A leaf of the studies: the claims, chapter V, the study and
//! its page all read it.

use std::fmt::Write as _;

use crate::implementations::{Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::mission::Mission;
use crate::io::segments::thesis_trajectory;
use crate::io::simulate::{sim_lisp, Current, ThesisNoise};
use crate::io::truth::Truth;
use crate::registry::lookup;

/// One figure of Appendix A (A-5 … A-40): a filter run on one of the thesis missions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figure {
    pub id: &'static str,
    /// `lisp-new`, `lisp-old`, `cpp-new` or `cpp-old`.
    pub implementation: &'static str,
    /// K1 … K4 as the caption gives them.
    pub gains: [f64; 4],
    /// East current, ft/s: 1.0 or 5.0 (A-2, "high current").
    pub current_east: f64,
    pub noise: bool,
}

const fn f(
    id: &'static str,
    implementation: &'static str,
    gains: [f64; 4],
    current_east: f64,
    noise: bool,
) -> Figure {
    Figure { id, implementation, gains, current_east, noise }
}

/// The captions of Appendix A. repeat with the high
/// current (chapter IV compares "Figure with Figure A-11 and A-12" for the
/// current's intensity); the captions themselves do not say which mission each used.
pub const FIGURES: [Figure; 36] = [
    f("A-5", "lisp-new", [0.0, 0.0, 0.5, 0.7], 1.0, false),
    f("A-6", "lisp-old", [0.0, 0.0, 0.5, 0.7], 1.0, false),
    f("A-7", "cpp-new", [0.0, 0.0, 0.5, 0.7], 1.0, false),
    f("A-8", "lisp-new", [0.0, 0.0, 0.1, 0.7], 1.0, false),
    f("A-9", "lisp-new", [0.0, 0.0, 0.1, 0.7], 5.0, false),
    f("A-10", "cpp-new", [0.0, 0.0, 0.1, 0.7], 1.0, false),
    f("A-11", "lisp-old", [0.0, 0.0, 0.1, 0.7], 1.0, false),
    f("A-12", "lisp-old", [0.0, 0.0, 0.1, 0.7], 5.0, false),
    f("A-13", "cpp-old", [0.0, 0.0, 0.1, 0.7], 1.0, false),
    f("A-14", "cpp-old", [0.0, 0.0, 0.1, 0.7], 5.0, false),
    f("A-15", "lisp-new", [0.0, 0.0, 0.7, 0.7], 1.0, false),
    f("A-16", "lisp-old", [0.0, 0.0, 0.7, 0.7], 1.0, false),
    f("A-17", "cpp-new", [0.0, 0.0, 0.7, 0.7], 1.0, false),
    f("A-18", "cpp-old", [0.0, 0.0, 0.7, 0.7], 1.0, false),
    f("A-19", "lisp-new", [0.0, 0.0, 0.5, 0.3], 1.0, false),
    f("A-20", "lisp-old", [0.0, 0.0, 0.5, 0.3], 1.0, false),
    f("A-21", "cpp-new", [0.0, 0.0, 0.5, 0.3], 1.0, false),
    f("A-22", "cpp-old", [0.0, 0.0, 0.5, 0.3], 1.0, false),
    f("A-23", "lisp-new", [0.4, 0.8, 0.5, 0.7], 1.0, false),
    f("A-24", "lisp-new", [0.4, 0.1, 0.5, 0.7], 1.0, false),
    f("A-25", "cpp-new", [0.4, 0.8, 0.5, 0.7], 1.0, false),
    f("A-26", "cpp-new", [0.4, 0.1, 0.5, 0.7], 1.0, false),
    f("A-27", "lisp-new", [0.1, 0.1, 0.5, 0.7], 1.0, false),
    f("A-28", "lisp-old", [0.1, 0.1, 0.5, 0.7], 1.0, false),
    f("A-29", "cpp-new", [0.1, 0.1, 0.5, 0.7], 1.0, false),
    f("A-30", "cpp-old", [0.1, 0.1, 0.5, 0.7], 1.0, false),
    f("A-31", "lisp-new", [0.0, 0.0, 0.5, 0.7], 1.0, true),
    f("A-32", "lisp-new", [0.1, 0.1, 0.5, 0.7], 1.0, true),
    f("A-33", "lisp-new", [0.2, 0.2, 0.5, 0.7], 1.0, true),
    f("A-34", "lisp-new", [0.4, 0.4, 0.5, 0.7], 1.0, true),
    f("A-35", "lisp-new", [0.8, 0.8, 0.5, 0.7], 1.0, true),
    f("A-36", "cpp-new", [0.0, 0.0, 0.5, 0.7], 1.0, true),
    f("A-37", "cpp-new", [0.1, 0.1, 0.5, 0.7], 1.0, true),
    f("A-38", "cpp-new", [0.2, 0.2, 0.5, 0.7], 1.0, true),
    f("A-39", "cpp-new", [0.4, 0.4, 0.5, 0.7], 1.0, true),
    f("A-40", "cpp-new", [0.8, 0.8, 0.5, 0.7], 1.0, true),
];

impl Figure {
    /// The caption in the thesis's words.
    pub fn caption(&self) -> String {
        let variant = if self.implementation.ends_with("new") { "New" } else { "Original" };
        let language = if self.implementation.starts_with("lisp") { "LISP" } else { "C++" };
        let [k1, k2, k3, k4] = self.gains;
        format!("{variant} filter version, {}{language}, K1: {k1:.1}; K2: {k2:.1}; K3: {k3:.1}; K4: {k4:.1} (current 0.5 N, {:.1} E)", if self.noise { "added noise, " } else { "" }, self.current_east)
    }

    pub fn gains(&self) -> GainOverrides {
        let [k1, k2, k3, k4] = self.gains;
        GainOverrides::parse(&format!("k1={k1},k2={k2},k3={k3},k4={k4}"))
            .expect("the captions' gains are valid")
    }
}

/// The thesis mission with a current and, optionally, the thesis's noise drawn with `seed`.
pub fn mission(current_east: f64, noise: bool, seed: u64) -> anyhow::Result<Mission> {
    let current = Current { north: "0.5".into(), east: format!("{current_east:?}") };
    sim_lisp(
        &thesis_trajectory(),
        &current,
        if noise { ThesisNoise::Thesis } else { ThesisNoise::None },
        seed,
    )
}

/// The error just before each surfacing (ft), for `implementation` with `gains` on `mission`.
pub fn surfacing_errors(
    implementation: &str,
    gains: &GainOverrides,
    mission: &Mission,
) -> anyhow::Result<(Vec<f64>, Run)> {
    let run = lookup(implementation)?.run(mission, gains, RunOptions::default())?;
    let errors =
        crate::studies::sweep::periods_until_stop(&run, mission, &Truth::mission_fields(mission))
            .iter()
            .map(|p| p.error)
            .collect();
    Ok((errors, run))
}

/// Median and the spread of the values: their 5 % and 95 % sample quantiles (where 90 % of the
/// runs fall, not an interval of the median: see `tune::median_with_interval`), the quantiles
/// the box plots' whiskers and the seed bands draw: one convention on every page. The median
/// is the same statistic as there (the mean of the middle two of an even count).
pub fn median_and_spread(values: &[f64]) -> (f64, f64, f64) {
    let values: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let q = |p: f64| crate::judge::compare::quantile(&values, p).unwrap_or(f64::NAN);
    (crate::studies::tune::median_with_interval(&values).0, q(0.05), q(0.95))
}

/// One sentence of chapter IV and its verdict. A sentence a rule judges apart by reading,
/// variant or surfacing has a part for each; its verdict is its counted parts' (one word when
/// they agree, "split" when they do not), so the page's tally counts sentences.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// The sentence as the thesis writes it; `[…]` marks what was left out.
    pub quote: &'static str,
    /// Where it stands: "IV.B" (test results) or "IV.C" (their discussion).
    pub section: &'static str,
    pub figures: &'static str,
    pub parts: Vec<Part>,
    /// For a sentence judged on the seeds: how often one draw, as the thesis had, shows what
    /// it reported.
    pub draw: Option<String>,
}

/// One reading, variant or surfacing of a sentence, judged by its own rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// What this part judges ("new variant", "reading 2, K2 alone changed", …); empty when the
    /// sentence is judged whole.
    pub label: &'static str,
    /// "confirmed", "refuted" or "mixed" (some of the rule's conditions hold).
    pub verdict: &'static str,
    pub evidence: String,
    pub rule: &'static str,
    /// Why the part is shown but not counted (a reading the text itself excludes).
    pub excluded: Option<&'static str>,
    /// The paired comparisons over the seeds a noisy verdict rests on, as its figure draws them.
    pub paired: Vec<Interval>,
}

/// One paired difference over the seeds: its median and 95 % CI against its perceptible band.
#[derive(Debug, Clone, PartialEq)]
pub struct Interval {
    pub label: String,
    pub median: f64,
    pub low: f64,
    pub high: f64,
    /// ± this many feet is not perceptible (0 when the rule has no band).
    pub band: f64,
}

impl Part {
    /// A part judged on noise-free runs (no paired comparisons).
    pub fn new(
        label: &'static str,
        verdict: &'static str,
        evidence: String,
        rule: &'static str,
    ) -> Self {
        Part { label, verdict, evidence, rule, excluded: None, paired: vec![] }
    }
}

impl Claim {
    /// The sentence's verdict: its counted parts' when they agree, else "split".
    pub fn verdict(&self) -> &'static str {
        let mut counted = self.parts.iter().filter(|p| p.excluded.is_none()).map(|p| p.verdict);
        let first = counted.next().unwrap_or("mixed");
        if counted.all(|v| v == first) {
            first
        } else {
            "split"
        }
    }

    /// The counted parts' verdicts in a line ("reading 1 refuted; reading 2 confirmed"), empty
    /// for a sentence judged whole.
    pub fn sub_verdicts(&self) -> String {
        if self.parts.len() < 2 {
            return String::new();
        }
        let shown: Vec<String> = self
            .parts
            .iter()
            .map(|p| match p.excluded {
                None => format!("{}: {}", p.label, p.verdict),
                Some(_) => format!("{}: {}, not counted", p.label, p.verdict),
            })
            .collect();
        shown.join("; ")
    }
}

/// Over `seeds`: the error before the first and second surfacing for `lisp-new` and `cpp-new`
/// with K1 = K2 ∈ {0, 0.1, 0.2, 0.4, 0.8} (A-31 … A-40), by (implementation, K1).
pub type NoiseStudy = Vec<((&'static str, f64), [Vec<f64>; 2])>;

/// The surfacing errors of `id` at K1 = K2 = `k`, surfacing `p` (0-based), one per seed.
pub fn seed_errors(noisy: &NoiseStudy, id: &str, k: f64, p: usize) -> Vec<f64> {
    noisy
        .iter()
        .find(|((i, kk), _)| *i == id && *kk == k)
        .map(|(_, v)| v[p].clone())
        .unwrap_or_default()
}

/// The ports and gains of the noise study (A-31 … A-40).
pub const NOISY_PORTS: [&str; 2] = ["lisp-new", "cpp-new"];
pub const NOISY_KS: [f64; 5] = [0.0, 0.1, 0.2, 0.4, 0.8];

/// The position error against time over the seeds, per setting of the noise study (same order):
/// (time, 5 %, median, 95 %) at each record.
pub type ErrorBands = Vec<Vec<(f64, f64, f64, f64)>>;

/// The figures' surfacing errors as a Markdown table (the evidence behind the claims).
pub fn figure_table(runs: &[(Figure, Vec<f64>)]) -> String {
    let mut t =
        String::from("| figure | caption | error before each surfacing (ft) |\n|---|---|---|\n");
    for (fig, errors) in runs {
        let e: Vec<String> = errors.iter().map(|e| format!("{e:.1}")).collect();
        let _ = writeln!(t, "| {} | {} | {} |", fig.id, fig.caption(), e.join(", "));
    }
    t
}
