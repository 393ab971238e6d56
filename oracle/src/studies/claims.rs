//! The claims of the thesis's chapter IV, each judged by a stated rule on measured surfacing
//! errors (the error just before each period of GPS fixes, against the truth). Every
//! threshold a rule uses is in [`THRESHOLDS`] with the thesis's word it stands for and where
//! its value comes from; CLAIMS.md prints that table.

use std::fmt::Write as _;

use crate::studies::appendix_a::{
    median_and_spread, seed_errors, Claim, Figure, NoiseStudy, NOISY_KS as KS, NOISY_PORTS,
};
use crate::studies::paired::{holm, paired, Change, Paired};

/// A change is perceptible when some surfacing error moves by more than this many feet and by
/// more than [`PERCEPTIBLE_SHARE`] of its value (see [`THRESHOLDS`]).
pub const PERCEPTIBLE_FT: f64 = 1.0;
pub const PERCEPTIBLE_SHARE: f64 = 0.10;

/// "About" a number of the thesis: within this share of it (see [`THRESHOLDS`]).
pub const ABOUT_SHARE: f64 = 0.30;

/// The level of every paired test, after Holm's correction over the comparisons one verdict
/// combines.
pub const ALPHA: f64 = 0.05;

/// One threshold of the rules: the thesis's word, the value it is given, and its source.
pub struct Threshold {
    pub word: &'static str,
    pub value: &'static str,
    pub source: &'static str,
}

/// Every threshold the claims' rules use (CLAIMS.md prints them).
pub const THRESHOLDS: [Threshold; 7] = [
    Threshold {
        word: "perceptible, perceptibly, visibly; significantly (noise-free runs)",
        value: "a surfacing error moves by more than 1 ft and by more than 10 % of the larger",
        source: "ours, one rule for every such word: the thesis judged by eye on Appendix A's track plots, whose axes span hundreds of feet, so a foot is below a plotted line's width; the 10 % keeps a foot on a 50-ft error from counting",
    },
    Threshold {
        word: "significantly, best, lower (noisy runs)",
        value: "paired over the seeds: sign test p < 0.05 after Holm's correction over the verdict's comparisons, and the 95 % CI of the median difference excluding 0",
        source: "ours: the statistician's convention; every gain set runs on the same seeds, so the comparison is paired",
    },
    Threshold {
        word: "stabilized; perceptible (noisy runs)",
        value: "the 95 % CI of the median paired difference lies inside (not stabilized: beyond, with the test rejecting) ± the perceptible band, max(1 ft, 10 % of the larger median)",
        source: "ours: the perceptible rule above applied to the paired difference, with the CI saying whether 200 seeds can tell",
    },
    Threshold {
        word: "about (\"about 25 feet\", \"about 10 feet\")",
        value: "within 30 % of the thesis's number",
        source: "ours: the thesis rounds numbers read off one draw's plot (\"about 50 … about 20\"); 30 % is ±7.5 ft at 25 ft",
    },
    Threshold {
        word: "underdamping, with consequent overshoot; quite far off",
        value: "a later surfacing's error perceptibly above the first",
        source: "the thesis's words (\"underdamping, with consequent overshoot\"): an error that grows from one fix to the next instead of settling; perceptible by the first rule",
    },
    Threshold {
        word: "small, although perceptible",
        value: "perceptible, and a smaller change in feet than the original variant's between the same gains",
        source: "the thesis sets the new variant's \"small\" effect against the original's \"quite far off\"",
    },
    Threshold {
        word: "acceptable",
        value: "every surfacing reached with a finite error, and the last at most twice the first",
        source: "ours: the thesis does not define it; read as a filter that neither stops nor runs away",
    },
];

/// Whether `b` differs perceptibly from `a`, surfacing by surfacing.
pub fn perceptible(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(x, y)| {
        (x - y).abs() > PERCEPTIBLE_FT && (x - y).abs() > PERCEPTIBLE_SHARE * x.abs().max(y.abs())
    })
}

/// The band a paired median difference between two settings must leave to be perceptible.
pub fn perceptible_band(median_a: f64, median_b: f64) -> f64 {
    PERCEPTIBLE_FT.max(PERCEPTIBLE_SHARE * median_a.abs().max(median_b.abs()))
}

/// Whether `value` is "about" the thesis's `number`.
pub fn about(value: f64, number: f64) -> bool {
    (value - number).abs() <= ABOUT_SHARE * number
}

/// Underdamping: a later surfacing's error perceptibly above the first.
pub fn overshoots(errors: &[f64]) -> bool {
    errors.split_first().is_some_and(|(first, rest)| {
        rest.iter().any(|e| e > first && perceptible(&[*first], &[*e]))
    })
}

/// The figures' surfacing errors, by figure id.
pub struct Errors<'a>(pub &'a [(Figure, Vec<f64>)]);

impl<'a> Errors<'a> {
    pub fn get(&self, id: &str) -> anyhow::Result<&'a [f64]> {
        self.0
            .iter()
            .find(|(f, _)| f.id == id)
            .map(|(_, e)| e.as_slice())
            .ok_or_else(|| anyhow::anyhow!("figure {id} was not run"))
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn list(v: &[f64]) -> String {
    v.iter().map(|e| format!("{e:.1}")).collect::<Vec<_>>().join(", ")
}

/// Judges every claim. `runs`: each Appendix A figure's surfacing errors; `noisy`: the
/// seed study of A-31 … A-40.
pub fn judge(
    runs: &[(Figure, Vec<f64>)],
    noisy: &NoiseStudy,
    seeds: usize,
) -> anyhow::Result<Vec<Claim>> {
    let e = Errors(runs);
    let mut claims = vec![lisp_against_cpp()?];
    claims.push(new_against_original(&e)?);
    claims.extend(k3(&e)?);
    claims.push(unperceptible(
        "Changing the value of K4 had no perceptible effect in both filter versions.",
        "A-19 … A-22 against A-5, A-6, A-7",
        &[("A-19", "A-5"), ("A-20", "A-6"), ("A-21", "A-7")],
        &e,
    )?);
    // The sentence admits two readings, judged both: K1 and K2 set apart from the preset
    // K1 = K2 = 0 (A-23 … A-26 against ), or K1 and K2 given different values from
    // each other (A-23 against against A-26 differ in K2 alone).
    const K1_K2: &str =
        "Assigning different values to K1 and K2 did not result in perceptibly different results.";
    let mut against_zero = unperceptible(
        K1_K2,
        "reading 1, against K1 = K2 = 0: A-23 … A-26 against A-5, A-7",
        &[("A-23", "A-5"), ("A-24", "A-5"), ("A-25", "A-7"), ("A-26", "A-7")],
        &e,
    )?;
    let mut k2_alone = unperceptible(
        K1_K2,
        "reading 2, K2 alone changed: A-23 against A-24, A-25 against A-26",
        &[("A-23", "A-24"), ("A-25", "A-26")],
        &e,
    )?;
    against_zero.evidence =
        format!("{} (the other reading is the next row)", against_zero.evidence);
    k2_alone.evidence = format!("{} (the other reading is the row above)", k2_alone.evidence);
    claims.extend([against_zero, k2_alone]);
    claims.push(zero_best_without_noise(&e)?);
    claims.extend(noise_claims(noisy, seeds));
    claims.push(unperceptible(
        "The intensity of the actual current did not seem to have an influence on the performance of the navigation filter.",
        "A-8 and A-9 with A-11 and A-12 (and A-13, A-14)",
        &[("A-8", "A-9"), ("A-11", "A-12"), ("A-13", "A-14")],
        &e,
    )?);
    claims.push(original_stable(runs));
    Ok(claims)
}

/// The literal ports on the calm mission with the defaults: do `lisp-new` and `cpp-new`
/// agree within the float tolerance of the pair?
fn lisp_against_cpp() -> anyhow::Result<Claim> {
    let m = crate::studies::appendix_a::mission(1.0, false, 0)?;
    // At the gains of the figures the claim cites (A-5 and A-7 share them), not each port's
    // own defaults, which differ (K1 = K2 = .6 against 1.0).
    let cited = crate::studies::appendix_a::FIGURES
        .iter()
        .find(|f| f.id == "A-5")
        .expect("A-5 is a figure");
    let g = cited.gains();
    let a = crate::registry::lookup("lisp-new")?.run(&m, &g, Default::default())?;
    let b = crate::registry::lookup("cpp-new")?.run(&m, &g, Default::default())?;
    let class = crate::registry::class_for("lisp-new", "cpp-new");
    let r = crate::judge::compare::compare_runs(("lisp-new", &a), ("cpp-new", &b), class, &g, &m);
    Ok(Claim {
        quote: "As this difference appears to be constant over all test runs, it can probably be attributed to floating point precision.",
        figures: "A-5 against A-7 (and every LISP/C++ pair)",
        evidence: format!("`lisp-new` against `cpp-new` on the calm mission at A-5's and A-7's gains (K1 = K2 = 0, K3 = 0.5, K4 = 0.7): largest position difference {:.2} ft, {:.0} times the float tolerance of the pair; {}. `sans ladder` walks the difference to named algorithmic differences (docs/guide/reproduce.md, \"attributed to floating point precision\", answered).", r.max_position, r.worst_ratio, r.outcome.detail()),
        verdict: if r.agrees() { "confirmed" } else { "refuted" },
        rule: "confirmed if the two ports agree within the float tolerance of the pair (TOLERANCES.md); refuted if they diverge beyond it",
    })
}

/// The figures of the new variant beside the original's at the same gains.
const NEW_AGAINST_ORIGINAL: [(&str, &str); 9] = [
    ("A-5", "A-6"),
    ("A-8", "A-11"),
    ("A-10", "A-13"),
    ("A-15", "A-16"),
    ("A-17", "A-18"),
    ("A-19", "A-20"),
    ("A-21", "A-22"),
    ("A-27", "A-28"),
    ("A-29", "A-30"),
];

fn new_against_original(e: &Errors) -> anyhow::Result<Claim> {
    let pairs = NEW_AGAINST_ORIGINAL;
    let (mut better, mut total, mut evidence) = (0, 0, vec![]);
    for (new, old) in pairs {
        let (n, o) = (e.get(new)?, e.get(old)?);
        better += n.iter().zip(o).filter(|(x, y)| x < y).count();
        total += n.len().min(o.len());
        evidence.push(format!("{new} [{}] vs {old} [{}]", list(n), list(o)));
    }
    Ok(Claim {
        quote: "the new version seems always to be a little more accurate than the old version",
        figures: "A-5 to A-7, and each new/original pair with the same gains",
        evidence: format!("new below original at {better} of {total} surfacings: {}", evidence.join("; ")),
        verdict: if better == total {
            "confirmed"
        } else if 2 * better > total {
            "mixed"
        } else {
            "refuted"
        },
        rule: "confirmed if the new variant's error is lower at every surfacing of every pair; mixed if at most of them; refuted otherwise",
    })
}

fn k3(e: &Errors) -> anyhow::Result<Vec<Claim>> {
    let overshoot_at_tenth = overshooting(e, &["A-11", "A-12", "A-13", "A-14"]);
    Ok(vec![
        k3_small(e, &overshoot_at_tenth)?,
        k3_gone_similar(e)?,
        k3_gone_underdamping(e, &overshoot_at_tenth)?,
    ])
}

/// The figures among `ids` whose later surfacing perceptibly overshoots the first.
fn overshooting<'a>(e: &Errors, ids: &[&'a str]) -> Vec<&'a str> {
    ids.iter().copied().filter(|id| e.get(id).is_ok_and(overshoots)).collect()
}

/// K3 = 0.1: a small, perceptible effect in the new variant; underdamping in the original.
fn k3_small(e: &Errors, overshoot_at_tenth: &[&str]) -> anyhow::Result<Claim> {
    let change = |a: &str, b: &str| -> anyhow::Result<(f64, bool)> {
        Ok((mean(e.get(b)?) - mean(e.get(a)?), perceptible(e.get(a)?, e.get(b)?)))
    };
    let (new_lisp, new_cpp, old_lisp) =
        (change("A-5", "A-8")?, change("A-7", "A-10")?, change("A-6", "A-11")?);
    let parts = [
        new_lisp.1 && new_cpp.1,
        new_lisp.0.abs() < old_lisp.0.abs() && new_cpp.0.abs() < old_lisp.0.abs(),
        old_lisp.1 && !overshoot_at_tenth.is_empty(),
    ];
    Ok(Claim {
        quote: "Assigning the value 0.1 to K3 instead of the preset value 0.5 in the new filter version seems to have a small, although perceptible effect. The old version, however, showed a performance that could be interpreted as underdamping […] The estimated position at GPS fix time was quite far off",
        figures: "A-8, A-10 against A-5, A-7; A-11 to A-14 against A-6",
        evidence: format!(
            "change of the mean surfacing error from K3 = 0.5 to 0.1: new LISP {:+.1} ft (A-5 [{}] → A-8 [{}]{}), new C++ {:+.1} ft (A-7 [{}] → A-10 [{}]{}), original LISP {:+.1} ft (A-6 [{}] → A-11 [{}]{}); overshoot at K3 = 0.1 in {}",
            new_lisp.0,
            list(e.get("A-5")?),
            list(e.get("A-8")?),
            if new_lisp.1 { ", perceptible" } else { "" },
            new_cpp.0,
            list(e.get("A-7")?),
            list(e.get("A-10")?),
            if new_cpp.1 { ", perceptible" } else { "" },
            old_lisp.0,
            list(e.get("A-6")?),
            list(e.get("A-11")?),
            if old_lisp.1 { ", perceptible" } else { "" },
            if overshoot_at_tenth.is_empty() { "none of A-11 … A-14".to_string() } else { overshoot_at_tenth.join(", ") },
        ),
        verdict: all_some_none(&parts),
        rule: "three parts, each by THRESHOLDS: the new variant's change perceptible in both ports; \"small\": smaller in feet than the original's; the original's change perceptible with an overshoot (\"underdamping\") in some of A-11 … A-14. Confirmed if all three hold, refuted if none, mixed otherwise",
    })
}

// "The effect is gone" has two readings: chapter V says of the same figures "with K3 set to
// a high value, 0.7, the performance is quite similar" (new against original); the effect
// of the sentence before it is the original's underdamping.
fn k3_gone_similar(e: &Errors) -> anyhow::Result<Claim> {
    let pairs = [("A-15", "A-16"), ("A-17", "A-18")];
    let mut similar = unperceptible(
        "At K3 = 0.7, the effect is gone.",
        "reading 1, chapter V's \"quite similar\": A-15 against A-16, A-17 against A-18",
        &pairs,
        e,
    )?;
    similar.evidence = format!("{} (the other reading is the next row)", similar.evidence);
    Ok(similar)
}

fn k3_gone_underdamping(e: &Errors, overshoot_at_tenth: &[&str]) -> anyhow::Result<Claim> {
    let overshoot_at_seven = overshooting(e, &["A-16", "A-18"]);
    Ok(Claim {
        quote: "At K3 = 0.7, the effect is gone.",
        figures: "reading 2, the original's underdamping: A-16, A-18 against A-11 … A-14",
        evidence: format!(
            "overshoot (a later surfacing perceptibly above the first) at K3 = 0.1 in {}; at K3 = 0.7 in {} (A-16 [{}], A-18 [{}]) (the other reading is the row above)",
            if overshoot_at_tenth.is_empty() { "none".to_string() } else { overshoot_at_tenth.join(", ") },
            if overshoot_at_seven.is_empty() { "none".to_string() } else { overshoot_at_seven.join(", ") },
            list(e.get("A-16")?),
            list(e.get("A-18")?)
        ),
        verdict: if overshoot_at_tenth.is_empty() {
            "mixed"
        } else if overshoot_at_seven.is_empty() {
            "confirmed"
        } else {
            "refuted"
        },
        rule: "confirmed if the original variant overshoots (THRESHOLDS: underdamping) at K3 = 0.1 in some of A-11 … A-14 and in neither A-16 nor A-18 at K3 = 0.7; refuted if it still overshoots at 0.7; mixed if there was no overshoot to lose",
    })
}

/// "confirmed" when every part holds, "refuted" when none does, "mixed" otherwise.
fn all_some_none(parts: &[bool]) -> &'static str {
    match parts.iter().filter(|p| **p).count() {
        n if n == parts.len() => "confirmed",
        0 => "refuted",
        _ => "mixed",
    }
}

fn unperceptible(
    quote: &'static str,
    figures: &'static str,
    pairs: &[(&str, &str)],
    e: &Errors,
) -> anyhow::Result<Claim> {
    let mut seen = vec![];
    let mut any = false;
    for (a, b) in pairs {
        let (x, y) = (e.get(a)?, e.get(b)?);
        let p = perceptible(x, y);
        any |= p;
        seen.push(format!(
            "{a} [{}] vs {b} [{}]{}",
            list(x),
            list(y),
            if p { " perceptible" } else { "" }
        ));
    }
    Ok(Claim {
        quote,
        figures,
        evidence: seen.join("; "),
        verdict: if any { "refuted" } else { "confirmed" },
        rule: "confirmed if no surfacing error moves perceptibly (THRESHOLDS: by more than 1 ft and 10 %)",
    })
}

fn zero_best_without_noise(e: &Errors) -> anyhow::Result<Claim> {
    let pairs = [("A-5", "A-27"), ("A-6", "A-28"), ("A-7", "A-29")];
    let (mut worse, mut evidence) = (0, vec![]);
    for (zero, tenth) in pairs {
        let (z, t) = (mean(e.get(zero)?), mean(e.get(tenth)?));
        let p = t > z && perceptible(&[z], &[t]);
        worse += p as usize;
        evidence.push(format!(
            "{zero} {z:.1} ft vs {tenth} {t:.1} ft{}",
            if p { " perceptibly worse" } else { "" }
        ));
    }
    Ok(Claim {
        quote: "both versions of the filter showed the best performance at a setting of 0.0 for both K1 and K2. Increasing this value to 0.1 led to a significantly worse performance",
        figures: "A-5 to A-7 against A-27 to A-30",
        evidence: format!("mean surfacing error, K1 = K2 = 0 vs 0.1: {}", evidence.join("; ")),
        verdict: if worse == pairs.len() {
            "confirmed"
        } else if worse > 0 {
            "mixed"
        } else {
            "refuted"
        },
        rule: "noise-free runs, so \"significantly\" is the perceptible rule (THRESHOLDS): confirmed if K1 = K2 = 0.1 raises the mean surfacing error perceptibly in every pair; mixed in some; refuted in none",
    })
}

/// `a` against `b` at every (port, surfacing), paired over the seeds: (port, surfacing, a, b,
/// comparison).
fn comparisons(
    noisy: &NoiseStudy,
    pairs: &[(f64, f64)],
) -> Vec<(&'static str, usize, f64, f64, Paired)> {
    let mut out = vec![];
    for id in NOISY_PORTS {
        for p in 0..2 {
            for &(a, b) in pairs {
                out.push((
                    id,
                    p,
                    a,
                    b,
                    paired(&seed_errors(noisy, id, a, p), &seed_errors(noisy, id, b, p)),
                ));
            }
        }
    }
    out
}

/// One comparison as CLAIMS.md prints it.
fn comparison_text(id: &str, p: usize, a: f64, b: f64, c: &Paired, q: f64) -> String {
    format!("{id} s{} {a} vs {b}: {a} lower on {}/{}, median difference {:+.1} ft [{:+.1}, {:+.1}], p = {:.1e} (Holm {:.1e})", p + 1, c.a_lower, c.n, c.median, c.low, c.high, c.p, q)
}

fn noise_claims(noisy: &NoiseStudy, seeds: usize) -> Vec<Claim> {
    vec![tenth_best(noisy, seeds), stabilized(noisy, seeds)]
}

/// The medians and spreads of the study, one line per port and surfacing.
fn spreads(noisy: &NoiseStudy) -> String {
    let mut lines = vec![];
    for id in NOISY_PORTS {
        for p in 0..2 {
            let cells: Vec<String> = KS
                .iter()
                .map(|k| (*k, median_and_spread(&seed_errors(noisy, id, *k, p))))
                .map(|(k, (m, lo, hi))| format!("K = {k}: {m:.1} [{lo:.1}, {hi:.1}]"))
                .collect();
            lines.push(format!("{id}, surfacing {}: {}", p + 1, cells.join("; ")));
        }
    }
    lines.join(" · ")
}

fn tenth_best(noisy: &NoiseStudy, seeds: usize) -> Claim {
    let median = |id: &str, k: f64, p: usize| median_and_spread(&seed_errors(noisy, id, k, p)).0;
    let comparisons = comparisons(noisy, &[(0.1, 0.0), (0.1, 0.2), (0.1, 0.4), (0.1, 0.8)]);
    let adjusted = holm(&comparisons.iter().map(|c| c.4.p).collect::<Vec<_>>());
    let (mut lower, mut higher, mut tests) = (0, 0, vec![]);
    for ((id, p, a, b, c), q) in comparisons.iter().zip(&adjusted) {
        lower += c.a_significantly_lower(*q, ALPHA) as usize;
        higher += c.a_significantly_higher(*q, ALPHA) as usize;
        tests.push(comparison_text(id, *p, *a, *b, c, *q));
    }
    let verdict = if lower == comparisons.len() {
        "confirmed"
    } else if higher > 0 {
        "refuted"
    } else {
        "mixed"
    };
    let (z1, t1, z2, t2) = (
        median("lisp-new", 0.0, 0),
        median("lisp-new", 0.1, 0),
        median("lisp-new", 0.0, 1),
        median("lisp-new", 0.1, 1),
    );
    Claim {
        quote: "A value of 0.1 gave the best result, decreasing the position error at the first GPS fix period from about 50 feet to about 20 feet, and at the second from about 30 feet to about 10 feet.",
        figures: "A-31, A-32, A-36, A-37",
        evidence: format!(
            "over {seeds} seeds, median [spread 2.5–97.5 %], ft — {}. Paired over the seeds (sign test, 95 % CI of the median difference 0.1 − K, Holm over the {} comparisons): {}. The thesis: 50 → 20 ft and 30 → 10 ft; here `lisp-new` K = 0 → 0.1: first surfacing {z1:.1} → {t1:.1} ft, second {z2:.1} → {t2:.1} ft",
            spreads(noisy),
            comparisons.len(),
            tests.join("; ")
        ),
        verdict,
        rule: "paired over the seeds (THRESHOLDS: significantly, noisy): confirmed if K1 = K2 = 0.1 is significantly lower than every other K at both surfacings for both ports; refuted if any other K is significantly lower than 0.1; mixed otherwise (not shown either way)",
    }
}

fn stabilized(noisy: &NoiseStudy, seeds: usize) -> Claim {
    let median = |id: &str, k: f64, p: usize| median_and_spread(&seed_errors(noisy, id, k, p)).0;
    let comparisons = comparisons(noisy, &[(0.2, 0.4), (0.4, 0.8)]);
    let adjusted = holm(&comparisons.iter().map(|c| c.4.p).collect::<Vec<_>>());
    let (mut moved, mut held, mut tests) = (0, 0, vec![]);
    for ((id, p, a, b, c), q) in comparisons.iter().zip(&adjusted) {
        let band = perceptible_band(median(id, *a, *p), median(id, *b, *p));
        let change = c.change(*q, ALPHA, band);
        moved += (change == Change::Perceptible) as usize;
        held += (change == Change::NotPerceptible) as usize;
        tests.push(format!(
            "{} (band ±{band:.1} ft: {})",
            comparison_text(id, *p, *a, *b, c, *q),
            change.name()
        ));
    }
    let mut off = vec![];
    for id in NOISY_PORTS {
        for (p, number) in [(0, 25.0), (1, 10.0)] {
            for k in [0.2, 0.4, 0.8] {
                let m = median(id, k, p);
                if !about(m, number) {
                    off.push(format!("{id} s{} K = {k}: {m:.1} ft, not about {number}", p + 1));
                }
            }
        }
    }
    let verdict = if moved > 0 || !off.is_empty() {
        "refuted"
    } else if held == comparisons.len() {
        "confirmed"
    } else {
        "mixed"
    };
    Claim {
        quote: "A further increase of the value of K1 and K2 between 0.2 and 1.0 approximately stabilized the error at about 25 feet at the first GPS fix period, and about 10 feet at the second",
        figures: "A-33 to A-35, A-38 to A-40",
        evidence: format!(
            "over {seeds} seeds (medians in the row above). Paired between neighbouring K (sign test, 95 % CI of the median difference, Holm over the {} comparisons): {}. Medians against the thesis's 25 and 10 ft: {}",
            comparisons.len(),
            tests.join("; "),
            if off.is_empty() { "all about them".to_string() } else { off.join("; ") }
        ),
        verdict,
        rule: "paired over the seeds (THRESHOLDS: stabilized, about): confirmed if every neighbouring pair of K = 0.2, 0.4, 0.8 is not perceptibly different and every median is about 25 ft (first surfacing) and 10 ft (second), for both ports; refuted if a pair differs perceptibly or a median is not about the thesis's number; mixed otherwise",
    }
}

fn original_stable(runs: &[(Figure, Vec<f64>)]) -> Claim {
    let old: Vec<&(Figure, Vec<f64>)> =
        runs.iter().filter(|(f, _)| f.implementation.ends_with("old")).collect();
    let stable = old.iter().all(|(_, e)| {
        !e.is_empty()
            && e.iter().all(|x| x.is_finite())
            && e.last() <= e.first().map(|x| x * 2.0).as_ref()
    });
    let worst = old.iter().flat_map(|(_, e)| e.iter().copied()).fold(0.0, f64::max);
    Claim {
        quote: "Both filter versions return acceptable results.",
        figures: "every original-variant figure",
        evidence: format!("{} original-variant runs; largest surfacing error {worst:.1} ft; every run's last surfacing error at most twice its first: {stable}", old.len()),
        verdict: if stable { "confirmed" } else { "refuted" },
        rule: "confirmed if every original-variant run is acceptable (THRESHOLDS): every surfacing reached with a finite error, the last at most twice the first",
    }
}

/// CLAIMS.md.
pub fn markdown(claims: &[Claim], seeds: &[u64]) -> String {
    let mut md = String::from("# Chapter IV's claims, measured\n\nWritten by `sans reproduce` from the literal ports (`lisp-*`, `cpp-*`) on the thesis's mission (`sim-lisp`). The yardstick is the thesis's: the position error just before each period of GPS fixes, against the true position. Noise is the thesis's uniform model drawn from ChaCha8 (Allegro CL's own draw cannot be reproduced), judged over ");
    let _ = write!(
        md,
        "{} seeds ({}…{}), never one draw.\n\n| # | claim (chapter IV) | figures | evidence | verdict | rule |\n|---|---|---|---|---|---|\n",
        seeds.len(),
        seeds.first().unwrap_or(&0),
        seeds.last().unwrap_or(&0)
    );
    for (k, c) in claims.iter().enumerate() {
        let _ = writeln!(
            md,
            "| {} | \"{}\" | {} | {} | **{}** | {} |",
            k + 1,
            c.quote.replace('|', "/"),
            c.figures,
            c.evidence.replace('|', "/"),
            c.verdict,
            c.rule
        );
    }
    md.push_str(&thresholds_markdown());
    md
}

/// The THRESHOLDS table: each word of the thesis, the value a rule gives it, and its source.
pub fn thresholds_markdown() -> String {
    let mut md = String::from("\n## THRESHOLDS: the rules' words, values and sources\n\n\"Ours\" marks a value this suite chose; the thesis's own words are quoted.\n\n| the thesis's word | value | source |\n|---|---|---|\n");
    for t in &THRESHOLDS {
        let _ = writeln!(md, "| {} | {} | {} |", t.word, t.value, t.source);
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn perceptible_needs_a_foot_and_a_tenth() {
        assert!(!perceptible(&[20.0], &[20.9]), "under a foot");
        assert!(!perceptible(&[100.0], &[108.0]), "over a foot, under 10 %");
        assert!(perceptible(&[10.0], &[12.0]), "both");
        assert!(perceptible(&[1.0, 30.0], &[1.0, 40.0]), "at any surfacing");
    }

    fn fig(id: &'static str, implementation: &'static str) -> Figure {
        Figure { id, implementation, gains: [0.0, 0.0, 0.5, 0.7], current_east: 1.0, noise: false }
    }

    #[test]
    fn the_new_against_original_rule_on_synthetic_results() {
        let ids = NEW_AGAINST_ORIGINAL;
        let mut runs = vec![];
        for (n, o) in ids {
            runs.push((fig(n, "lisp-new"), vec![1.0, 2.0]));
            runs.push((fig(o, "lisp-old"), vec![3.0, 4.0]));
        }
        assert_eq!(new_against_original(&Errors(&runs)).unwrap().verdict, "confirmed");
        runs[1].1 = vec![0.5, 4.0];
        assert_eq!(new_against_original(&Errors(&runs)).unwrap().verdict, "mixed");
        for r in runs.iter_mut().filter(|(f, _)| f.implementation == "lisp-old") {
            r.1 = vec![0.1, 0.1];
        }
        assert_eq!(new_against_original(&Errors(&runs)).unwrap().verdict, "refuted");
    }

    #[test]
    fn the_noise_rule_on_synthetic_results() {
        // 30 seeds: 30 of 30 one way gives p = 2⁻²⁹, significant after Holm over 16.
        let study = |best: f64, seeds: usize| -> NoiseStudy {
            let mut s = vec![];
            for id in NOISY_PORTS {
                for k in [0.0, 0.1, 0.2, 0.4, 0.8] {
                    let v = if k == best { 20.0 } else { 25.0 };
                    s.push(((id, k), [vec![v; seeds], vec![v / 2.0; seeds]]));
                }
            }
            s
        };
        assert_eq!(noise_claims(&study(0.1, 30), 30)[0].verdict, "confirmed");
        assert_eq!(
            noise_claims(&study(0.4, 30), 30)[0].verdict,
            "refuted",
            "0.4 significantly lower than 0.1"
        );
        assert_eq!(
            noise_claims(&study(0.1, 9), 9)[0].verdict,
            "mixed",
            "9 of 9 is p = 2⁻⁸, not significant after Holm over 16"
        );
        assert!(noise_claims(&study(0.1, 30), 30)[0].evidence.contains(
            "lisp-new s1 0.1 vs 0: 0.1 lower on 30/30, median difference -5.0 ft [-5.0, -5.0]"
        ));
        assert_eq!(
            noise_claims(&study(0.1, 9), 9)[1].verdict,
            "confirmed",
            "25 and 12.5 ft at 0.2 … 0.8"
        );
    }

    #[test]
    fn about_overshoot_and_band_by_hand() {
        assert!(
            about(32.5, 25.0) && !about(32.6, 25.0) && about(7.0, 10.0) && !about(6.9, 10.0),
            "±30 %"
        );
        assert!(overshoots(&[17.4, 26.1, 22.0]), "A-11's shape: 8.7 ft and 33 % above the first");
        assert!(!overshoots(&[10.3, 3.9, 3.5]), "settling");
        assert!(!overshoots(&[20.0, 20.9]), "under a foot");
        assert!(!overshoots(&[]));
        assert_eq!(perceptible_band(5.0, 8.0), 1.0, "a foot below 10 ft");
        assert_eq!(perceptible_band(25.0, -30.0), 3.0, "10 % of the larger");
    }

    #[test]
    fn the_k3_rules_on_synthetic_results() {
        let mut runs = vec![];
        let mut put = |id: &'static str, e: Vec<f64>| runs.push((fig(id, "lisp-new"), e));
        put("A-5", vec![3.0, 3.0]);
        put("A-7", vec![1.0, 1.0]);
        put("A-8", vec![8.0, 8.0]);
        put("A-10", vec![6.0, 6.0]);
        put("A-6", vec![10.0, 5.0]);
        put("A-11", vec![17.0, 26.0]);
        for id in ["A-12", "A-13", "A-14", "A-15", "A-17"] {
            put(id, vec![2.0, 2.0]);
        }
        put("A-16", vec![2.0, 2.0]);
        put("A-18", vec![2.0, 2.0]);
        let claims = k3(&Errors(&runs)).unwrap();
        assert_eq!(
            claims[0].verdict, "confirmed",
            "new +5 ft both, original +14 ft with A-11 overshooting"
        );
        assert_eq!(claims[1].verdict, "confirmed", "new and original alike at 0.7");
        assert_eq!(claims[2].verdict, "confirmed", "overshoot at 0.1, none at 0.7");
        runs.iter_mut().find(|r| r.0.id == "A-16").unwrap().1 = vec![2.0, 9.0];
        let claims = k3(&Errors(&runs)).unwrap();
        assert_eq!(
            (claims[1].verdict, claims[2].verdict),
            ("refuted", "refuted"),
            "A-16 overshoots"
        );
        runs.iter_mut().find(|r| r.0.id == "A-11").unwrap().1 = vec![26.0, 17.0];
        runs.iter_mut().find(|r| r.0.id == "A-16").unwrap().1 = vec![2.0, 2.0];
        let claims = k3(&Errors(&runs)).unwrap();
        assert_eq!(
            (claims[0].verdict, claims[2].verdict),
            ("mixed", "mixed"),
            "no overshoot at 0.1: two of three parts; nothing to lose"
        );
    }

    #[test]
    fn the_stabilized_rule_on_synthetic_results() {
        let study = |step_ft: f64, first: f64| -> NoiseStudy {
            let mut s = vec![];
            for id in NOISY_PORTS {
                for (i, k) in KS.iter().enumerate() {
                    let v: Vec<f64> = (0..30)
                        .map(|seed| first + step_ft * i as f64 + 0.01 * seed as f64)
                        .collect();
                    s.push(((id, *k), [v.clone(), v.iter().map(|x| x / 2.5).collect()]));
                }
            }
            s
        };
        assert_eq!(stabilized(&study(0.0, 25.0), 30).verdict, "confirmed", "flat at 25 and 10 ft");
        assert_eq!(
            stabilized(&study(4.0, 20.0), 30).verdict,
            "refuted",
            "4 ft per step, beyond the band"
        );
        assert_eq!(
            stabilized(&study(0.0, 40.0), 30).verdict,
            "refuted",
            "flat, but 40 ft is not about 25"
        );
        let e = stabilized(&study(4.0, 20.0), 30).evidence;
        assert!(e.contains("lisp-new s1 0.2 vs 0.4: 0.2 lower on 30/30, median difference -4.0 ft [-4.0, -4.0]") && e.contains("perceptible"), "{e}");
    }
}
