//! The claims of the thesis's chapter IV, each judged by a stated rule on measured surfacing
//! errors (the error just before each period of GPS fixes, against the truth). Every
//! threshold a rule uses is in [`THRESHOLDS`] with the thesis's word it stands for and where
//! its value comes from; CLAIMS.md prints that table.

use std::fmt::Write as _;

use crate::studies::appendix_a::{
    median_and_spread, seed_errors, Claim, Figure, Interval, NoiseStudy, Part, NOISY_KS as KS,
    NOISY_PORTS,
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
pub const THRESHOLDS: [Threshold; 8] = [
    Threshold {
        word: "perceptible, perceptibly; significantly, best, worse, more accurate (noise-free runs)",
        value: "a surfacing error moves by more than 1 ft and by more than 10 % of the larger",
        source: "ours, one rule for every such word: the thesis judged by eye on Appendix A's GNUplot track plots, whose axes span 700–1 600 ft over a plot about 550 px wide (GNUplot's 640 × 480 default), 1.3–2.9 ft per pixel, so a move under a foot shifts a line by under a pixel and cannot be seen; the 10 % keeps a foot on a 50-ft error from counting",
    },
    Threshold {
        word: "significantly, best, lower (noisy runs)",
        value: "paired over the seeds: sign test p < 0.05 after Holm's correction over the part's comparisons, and the 95 % CI of the median difference excluding 0",
        source: "ours: the statistician's convention; every gain set runs on the same seeds, so the comparison is paired",
    },
    Threshold {
        word: "stabilized; perceptible, visibly, deterioration, profound (noisy runs)",
        value: "the 95 % CI of the median paired difference lies beyond (perceptible, with the test rejecting) or inside (not perceptible) ± the perceptible band, max(1 ft, 10 % of the larger median); undecided otherwise",
        source: "ours: the noise-free rule above applied to the paired difference, with the CI saying whether the seeds can tell; \"profound\" is not graded beyond perceptible",
    },
    Threshold {
        word: "about (\"about 25 feet\", \"about 10 feet\", \"from about 50 feet to about 20 feet\")",
        value: "within 30 % of the thesis's number",
        source: "ours: the thesis rounds numbers read off one draw's plot (\"about 50 … about 20\"); 30 % is ±7.5 ft at 25 ft. Wider than the 10 % of \"perceptible\" on purpose: it judges a number read off a plot, not a change between two runs",
    },
    Threshold {
        word: "underdamping, with consequent overshoot",
        value: "a later surfacing's error perceptibly above the first",
        source: "ours, an operationalisation of the thesis's \"underdamping, with consequent overshoot\": an error that grows from one fix to the next instead of settling; perceptible by the first rule",
    },
    Threshold {
        word: "quite far off",
        value: "the original's error at K3 = 0.1 perceptibly above its own at K3 = 0.5 and above the new variant's at K3 = 0.1",
        source: "ours: the thesis names no reference; these are the two the sentence's paragraph sets it against",
    },
    Threshold {
        word: "small, although perceptible",
        value: "perceptible, and a smaller change in feet than the original variant's between the same gains",
        source: "ours: the thesis sets the new variant's \"small\" effect beside the original's underdamping in the next sentence; read as smaller than it",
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

/// Judges every sentence of chapter IV that makes a claim, in the thesis's order.
/// `runs`: each Appendix A figure's surfacing errors; `noisy`: the seed study of A-31 … A-40.
pub fn judge(
    runs: &[(Figure, Vec<f64>)],
    noisy: &NoiseStudy,
    seeds: usize,
) -> anyhow::Result<Vec<Claim>> {
    let e = Errors(runs);
    Ok(vec![
        hardly_perceptible(&e),
        float_precision(&e)?,
        new_more_accurate(&e)?,
        k3_small(&e)?,
        k3_underdamping(&e)?,
        k3_far_off(&e)?,
        k3_gone(&e)?,
        k4_none(&e)?,
        k1_k2_apart(&e)?,
        zero_best(&e),
        tenth_worse(&e)?,
        noise_deteriorates(&e, noisy, seeds)?,
        tenth_visible(noisy, seeds),
        beyond_tenth(noisy, seeds),
        acceptable(runs),
        tenth_best(noisy, seeds),
        stabilized(noisy, seeds),
        current_none(&e)?,
    ])
}

/// Whether a figure is of the new variant.
fn is_new(f: &Figure) -> bool {
    f.implementation.ends_with("new")
}

/// The noise-free figures run in both languages at the same variant, gains and current, as
/// (LISP, C++) with their surfacing errors.
fn language_pairs<'a>(e: &Errors<'a>) -> Vec<(&'a Figure, &'a [f64], &'a Figure, &'a [f64])> {
    let runs = e.0;
    let mut out = vec![];
    for (l, le) in runs.iter().filter(|(f, _)| !f.noise && f.implementation.starts_with("lisp")) {
        let twin = runs.iter().find(|(c, _)| {
            c.implementation.starts_with("cpp")
                && !c.noise
                && is_new(c) == is_new(l)
                && c.gains == l.gains
                && c.current_east == l.current_east
        });
        if let Some((c, ce)) = twin {
            out.push((l, le.as_slice(), c, ce.as_slice()));
        }
    }
    out
}

/// The largest difference between two runs' surfacing errors (ft).
fn largest_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn hardly_perceptible(e: &Errors) -> Claim {
    let part = |label: &'static str, new: bool| {
        let pairs: Vec<_> =
            language_pairs(e).into_iter().filter(|(l, ..)| is_new(l) == new).collect();
        let seen = pairs.iter().filter(|(_, a, _, b)| perceptible(a, b)).count();
        let evidence = pairs
            .iter()
            .map(|(l, a, c, b)| {
                let p = if perceptible(a, b) { " perceptible" } else { "" };
                format!("{} [{}] vs {} [{}]{p}", l.id, list(a), c.id, list(b))
            })
            .collect::<Vec<_>>()
            .join("; ");
        Part::new(label, none_some_all(seen, pairs.len()), format!("perceptibly different in {seen} of {} LISP/C++ pairs: {evidence}", pairs.len()), "each LISP figure against the C++ figure of the same variant, gains and current: confirmed if no pair's surfacing errors differ perceptibly (THRESHOLDS), refuted if every pair's do, mixed otherwise")
    };
    Claim {
        quote: "The comparison of the filter performance in LISP and C++ showed only a hardly perceptible difference in the resulting track on the GNUplot (compare the C++ plots and the LISP plots in Appendix A).",
        section: "IV.B",
        figures: "every LISP figure against its C++ twin (A-5/A-7, A-8/A-10, …)",
        parts: vec![part("new variant", true), part("original variant", false)],
    }
}

/// "confirmed" when none of `total` is seen, "refuted" when all are, "mixed" otherwise.
fn none_some_all(seen: usize, total: usize) -> &'static str {
    match seen {
        0 => "confirmed",
        n if n == total => "refuted",
        _ => "mixed",
    }
}

fn float_precision(e: &Errors) -> anyhow::Result<Claim> {
    Ok(Claim {
        quote: "As this difference appears to be constant over all test runs, it can probably be attributed to floating point precision.",
        section: "IV.B",
        figures: "A-5 against A-7 (and every LISP/C++ pair)",
        parts: vec![float_precision_premise(e), lisp_against_cpp()?],
    })
}

/// "constant over all test runs": the LISP/C++ pairs' largest differences, one against another.
fn float_precision_premise(e: &Errors) -> Part {
    let pairs = language_pairs(e);
    let gaps: Vec<(String, f64)> = pairs
        .iter()
        .map(|(l, a, c, b)| (format!("{}/{}", l.id, c.id), largest_difference(a, b)))
        .collect();
    let (low, high) =
        gaps.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), g| (lo.min(g.1), hi.max(g.1)));
    let constant = !gaps.is_empty() && !perceptible(&[low], &[high]);
    Part::new(
        "premise: the difference is constant over all test runs",
        if constant { "confirmed" } else { "refuted" },
        format!(
            "the largest surfacing-error difference of each LISP/C++ pair, from {low:.1} to {high:.1} ft: {}",
            gaps.iter().map(|(id, g)| format!("{id} {g:.1}")).collect::<Vec<_>>().join(", ")
        ),
        "confirmed if the pairs' largest differences do not differ perceptibly from each other (THRESHOLDS: the smallest against the largest), refuted otherwise",
    )
}

/// The literal ports on the calm mission at A-5's gains: within the float tolerance of the pair?
fn lisp_against_cpp() -> anyhow::Result<Part> {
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
    Ok(Part::new(
        "attribution: floating point precision",
        if r.agrees() { "confirmed" } else { "refuted" },
        format!("`lisp-new` against `cpp-new` on the calm mission at A-5's and A-7's gains (K1 = K2 = 0, K3 = 0.5, K4 = 0.7): largest position difference {:.2} ft, {:.0} times the float tolerance of the pair; {}. `sans ladder` walks the difference to named algorithmic differences (docs/guide/reproduce.md, \"attributed to floating point precision\", answered).", r.max_position, r.worst_ratio, r.outcome.detail()),
        "confirmed if the two ports agree within the float tolerance of the pair (TOLERANCES.md); refuted if they diverge beyond it",
    ))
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

/// Surfacing by surfacing, whether `a` is perceptibly lower than `b`, perceptibly higher, or
/// neither: (lower, higher, compared).
fn moves(a: &[f64], b: &[f64]) -> (usize, usize, usize) {
    let (mut lower, mut higher) = (0, 0);
    for (x, y) in a.iter().zip(b) {
        if perceptible(&[*y], &[*x]) {
            if x < y {
                lower += 1;
            } else {
                higher += 1;
            }
        }
    }
    (lower, higher, a.len().min(b.len()))
}

fn new_more_accurate(e: &Errors) -> anyhow::Result<Claim> {
    let (mut better, mut worse, mut total, mut evidence) = (0, 0, 0, vec![]);
    for (new, old) in NEW_AGAINST_ORIGINAL {
        let (n, o) = (e.get(new)?, e.get(old)?);
        let (l, h, t) = moves(n, o);
        (better, worse, total) = (better + l, worse + h, total + t);
        evidence.push(format!("{new} [{}] vs {old} [{}]", list(n), list(o)));
    }
    let verdict = if better == total {
        "confirmed"
    } else if worse > 0 || better == 0 {
        "refuted"
    } else {
        "mixed"
    };
    Ok(Claim {
        quote: "Comparing the width of the steps that occur when the system updates its position by GPS fix, the new version seems always to be a little more accurate than the old version (compare Figure A-5 to A-7).",
        section: "IV.B",
        figures: "A-5 to A-7, and each new/original pair with the same gains",
        parts: vec![Part::new("", verdict, format!("of {total} surfacings, the new variant perceptibly lower at {better}, perceptibly higher at {worse}, indistinguishable at {}: {}", total - better - worse, evidence.join("; ")), "surfacing by surfacing, by the perceptible rule (THRESHOLDS): confirmed if the new variant is perceptibly lower at every surfacing of every pair; refuted if it is perceptibly higher at any or lower at none; mixed otherwise")],
    })
}

/// The change of the mean surfacing error from figure `a` to `b`, and whether it is perceptible.
fn change(e: &Errors, a: &str, b: &str) -> anyhow::Result<(f64, bool)> {
    Ok((mean(e.get(b)?) - mean(e.get(a)?), perceptible(e.get(a)?, e.get(b)?)))
}

fn k3_small(e: &Errors) -> anyhow::Result<Claim> {
    let (lisp, cpp, old) =
        (change(e, "A-5", "A-8")?, change(e, "A-7", "A-10")?, change(e, "A-6", "A-11")?);
    let parts = [lisp.1 && cpp.1, lisp.0.abs() < old.0.abs() && cpp.0.abs() < old.0.abs()];
    let said = |(d, p): (f64, bool)| format!("{d:+.1} ft{}", if p { ", perceptible" } else { "" });
    Ok(Claim {
        quote: "Assigning the value 0.1 to K3 instead of the preset value 0.5 in the new filter version seems to have a small, although perceptible effect (Figure A-8 and A-10).",
        section: "IV.B",
        figures: "A-8, A-10 against A-5, A-7 (the original's A-11 against A-6 for \"small\")",
        parts: vec![Part::new("", all_some_none(&parts), format!(
            "change of the mean surfacing error from K3 = 0.5 to 0.1: new LISP {} (A-5 [{}] → A-8 [{}]), new C++ {} (A-7 [{}] → A-10 [{}]); the original LISP {} (A-6 [{}] → A-11 [{}])",
            said(lisp), list(e.get("A-5")?), list(e.get("A-8")?),
            said(cpp), list(e.get("A-7")?), list(e.get("A-10")?),
            said(old), list(e.get("A-6")?), list(e.get("A-11")?),
        ), "two conditions, each by THRESHOLDS: the new variant's change perceptible in both ports; \"small\": smaller in feet than the original's between the same gains. Confirmed if both hold, refuted if neither, mixed otherwise")],
    })
}

/// The figures among `ids` whose later surfacing perceptibly overshoots the first.
fn overshooting<'a>(e: &Errors, ids: &[&'a str]) -> Vec<&'a str> {
    ids.iter().copied().filter(|id| e.get(id).is_ok_and(overshoots)).collect()
}

/// The original variant's figures at K3 = 0.1.
const ORIGINAL_AT_TENTH: [&str; 4] = ["A-11", "A-12", "A-13", "A-14"];

fn named(ids: &[&str]) -> String {
    if ids.is_empty() {
        "none".into()
    } else {
        ids.join(", ")
    }
}

fn k3_underdamping(e: &Errors) -> anyhow::Result<Claim> {
    let seen = overshooting(e, &ORIGINAL_AT_TENTH);
    let errors = ORIGINAL_AT_TENTH
        .iter()
        .map(|id| Ok(format!("{id} [{}]", list(e.get(id)?))))
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(Claim {
        quote: "The old version, however, showed a performance that could be interpreted as underdamping, with consequent overshoot.",
        section: "IV.B",
        figures: "A-11 to A-14",
        parts: vec![Part::new("", if seen.is_empty() { "refuted" } else { "confirmed" }, format!("overshoot (a later surfacing perceptibly above the first) in {}: {}", named(&seen), errors.join("; ")), "confirmed if the original variant overshoots (THRESHOLDS: underdamping) in some of A-11 … A-14; refuted if in none")],
    })
}

fn k3_far_off(e: &Errors) -> anyhow::Result<Claim> {
    let (own, new) = (moves(e.get("A-11")?, e.get("A-6")?), moves(e.get("A-11")?, e.get("A-8")?));
    let parts = [own.1 > 0, new.1 > 0];
    Ok(Claim {
        quote: "The estimated position at GPS fix time was quite far off, and the plotted track, on the other plots always an almost straight line, showed some bending (Figure A-11 to A-14).",
        section: "IV.B",
        figures: "A-11 against A-6 and A-8",
        parts: vec![Part::new("", all_some_none(&parts), format!("A-11 [{}] against the original at K3 = 0.5, A-6 [{}]: perceptibly higher at {} of {} surfacings; against the new variant at K3 = 0.1, A-8 [{}]: at {} of {}. The track's bending is not judged (it is not a surfacing error)", list(e.get("A-11")?), list(e.get("A-6")?), own.1, own.2, list(e.get("A-8")?), new.1, new.2), "THRESHOLDS: quite far off — the original's error at K3 = 0.1 perceptibly above its own at K3 = 0.5 and above the new variant's at K3 = 0.1, at some surfacing. Confirmed if both, refuted if neither, mixed otherwise")],
    })
}

// "The effect is gone" has two readings: chapter V says of the same figures "with K3 set to
// a high value, 0.7, the performance is quite similar" (new against original); the effect
// of the sentence before it is the original's underdamping. Both are counted.
fn k3_gone(e: &Errors) -> anyhow::Result<Claim> {
    let similar = unperceptible(
        "reading 1, chapter V's \"quite similar\" (new against original)",
        &[("A-15", "A-16"), ("A-17", "A-18")],
        e,
    )?;
    let (tenth, seven) = (overshooting(e, &ORIGINAL_AT_TENTH), overshooting(e, &["A-16", "A-18"]));
    let underdamping = Part::new(
        "reading 2, the original's underdamping gone",
        if tenth.is_empty() {
            "mixed"
        } else if seven.is_empty() {
            "confirmed"
        } else {
            "refuted"
        },
        format!("overshoot at K3 = 0.1 in {}; at K3 = 0.7 in {} (A-16 [{}], A-18 [{}])", named(&tenth), named(&seven), list(e.get("A-16")?), list(e.get("A-18")?)),
        "confirmed if the original variant overshoots (THRESHOLDS: underdamping) at K3 = 0.1 in some of A-11 … A-14 and in neither A-16 nor A-18 at K3 = 0.7; refuted if it still overshoots at 0.7; mixed if there was no overshoot to lose",
    );
    Ok(Claim {
        quote: "At K3 = 0.7, the effect is gone (Figure A-15 to A-18).",
        section: "IV.B",
        figures: "A-15 to A-18 (reading 2 against A-11 to A-14)",
        parts: vec![similar, underdamping],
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

/// A part confirmed when no pair of figures differs perceptibly.
fn unperceptible(label: &'static str, pairs: &[(&str, &str)], e: &Errors) -> anyhow::Result<Part> {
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
    Ok(Part::new(label, if any { "refuted" } else { "confirmed" }, seen.join("; "), "confirmed if no surfacing error moves perceptibly (THRESHOLDS: by more than 1 ft and 10 %); refuted otherwise"))
}

fn k4_none(e: &Errors) -> anyhow::Result<Claim> {
    Ok(Claim {
        quote: "Changing the value of K4 had no perceptible effect in both filter versions (Figure A-19 to A-22).",
        section: "IV.B",
        figures: "A-19 … A-22 against A-5, A-6, A-7",
        parts: vec![
            unperceptible("new variant", &[("A-19", "A-5"), ("A-21", "A-7")], e)?,
            unperceptible("original variant", &[("A-20", "A-6")], e)?,
        ],
    })
}

// The sentence admits two readings: K1 and K2 set apart from the preset K1 = K2 = 0, or K1
// and K2 given different values from each other (A-23 against against A-26
// differ in K2 alone). The thesis's next sentences exclude the first: K1 = K2 = 0 "showed the
// best performance" and 0.1 "a significantly worse performance".
fn k1_k2_apart(e: &Errors) -> anyhow::Result<Claim> {
    let mut against_zero = unperceptible(
        "reading 1, against K1 = K2 = 0",
        &[("A-23", "A-5"), ("A-24", "A-5"), ("A-25", "A-7"), ("A-26", "A-7")],
        e,
    )?;
    against_zero.excluded = Some("the thesis's next two sentences say K1 = K2 = 0 performed best and 0.1 significantly worse: the author did not claim that moving K1 and K2 off 0 changes nothing");
    Ok(Claim {
        quote: "Assigning different values to K1 and K2 did not result in perceptibly different results (Figure A-23 to A-26).",
        section: "IV.B",
        figures: "A-23 against A-24, A-25 against A-26 (reading 1 against A-5, A-7)",
        parts: vec![
            unperceptible("reading 2, K2 alone changed", &[("A-23", "A-24"), ("A-25", "A-26")], e)?,
            against_zero,
        ],
    })
}

/// The noise-free figures of one port at K3 = 0.5, K4 = 0.7, by K1, K2.
fn k1_k2_settings<'a>(e: &Errors<'a>, implementation: &str) -> Vec<(&'a Figure, f64)> {
    e.0.iter()
        .filter(|(f, _)| f.implementation == implementation && !f.noise && f.current_east == 1.0)
        .filter(|(f, _)| f.gains[2] == 0.5 && f.gains[3] == 0.7)
        .map(|(f, v)| (f, mean(v)))
        .collect()
}

fn zero_best(e: &Errors) -> Claim {
    let part = |label: &'static str, ports: &[&str]| {
        let (mut below, mut above, mut total, mut evidence) = (0, 0, 0, vec![]);
        for port in ports {
            let settings = k1_k2_settings(e, port);
            let Some((zero, z)) = settings.iter().find(|(f, _)| f.gains[..2] == [0.0, 0.0]) else {
                continue;
            };
            for (f, m) in settings.iter().filter(|(f, _)| f.id != zero.id) {
                let p = perceptible(&[*z], &[*m]);
                (below, above, total) =
                    (below + (p && z < m) as usize, above + (p && z > m) as usize, total + 1);
                evidence.push(format!(
                    "{} {z:.1} ft vs {} (K1 = {}, K2 = {}) {m:.1} ft",
                    zero.id, f.id, f.gains[0], f.gains[1]
                ));
            }
        }
        let verdict = if total > 0 && below == total {
            "confirmed"
        } else if above > 0 {
            "refuted"
        } else {
            "mixed"
        };
        Part::new(label, verdict, format!("mean surfacing error: {}", evidence.join("; ")), "noise-free runs at K3 = 0.5, K4 = 0.7: confirmed if K1 = K2 = 0's mean surfacing error is perceptibly below (THRESHOLDS) every other K1, K2 setting's of the same port; refuted if another setting is perceptibly below it; mixed otherwise")
    };
    Claim {
        quote: "It is interesting, however, that both versions of the filter showed the best performance at a setting of 0.0 for both K1 and K2 (Figure A-5 to A-7).",
        section: "IV.B",
        figures: "A-5 to A-7 against A-23 to A-30",
        parts: vec![part("new variant", &["lisp-new", "cpp-new"]), part("original variant", &["lisp-old", "cpp-old"])],
    }
}

fn tenth_worse(e: &Errors) -> anyhow::Result<Claim> {
    let part = |label: &'static str, pairs: &[(&str, &str)]| -> anyhow::Result<Part> {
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
        let verdict = match worse {
            w if w == pairs.len() => "confirmed",
            0 => "refuted",
            _ => "mixed",
        };
        Ok(Part::new(label, verdict, format!("mean surfacing error, K1 = K2 = 0 vs 0.1: {}", evidence.join("; ")), "noise-free runs, so \"significantly\" is the perceptible rule (THRESHOLDS): confirmed if K1 = K2 = 0.1 raises the mean surfacing error perceptibly in every pair; mixed in some; refuted in none"))
    };
    Ok(Claim {
        quote: "Increasing this value to 0.1 led to a significantly worse performance (Figure A-27 to A-30).",
        section: "IV.B",
        figures: "A-27 to A-30 against A-5 to A-7",
        parts: vec![part("new variant", &[("A-5", "A-27"), ("A-7", "A-29")])?, part("original variant", &[("A-6", "A-28")])?],
    })
}

/// One paired comparison of the noise study with Holm's p over its part's comparisons and the
/// band its difference must leave to be perceptible.
struct Comparison {
    label: String,
    /// The setting whose error is `a` in `a − b` ("0.1", "noisy").
    a: String,
    paired: Paired,
    adjusted: f64,
    band: f64,
}

impl Comparison {
    fn change(&self) -> Change {
        self.paired.change(self.adjusted, ALPHA, self.band)
    }

    fn text(&self) -> String {
        let c = &self.paired;
        format!("{}: {} lower on {}/{}, median difference {:+.1} ft [{:+.1}, {:+.1}], p = {:.1e} (Holm {:.1e}; band ±{:.1} ft: {})", self.label, self.a, c.a_lower, c.n, c.median, c.low, c.high, c.p, self.adjusted, self.band, self.change().name())
    }

    fn interval(&self) -> Interval {
        let c = &self.paired;
        Interval {
            label: self.label.clone(),
            median: c.median,
            low: c.low,
            high: c.high,
            band: self.band,
        }
    }
}

/// Holm's correction over the comparisons of one part: (label, a, paired, band).
fn adjusted(raw: Vec<(String, String, Paired, f64)>) -> Vec<Comparison> {
    let q = holm(&raw.iter().map(|r| r.2.p).collect::<Vec<_>>());
    raw.into_iter()
        .zip(q)
        .map(|((label, a, paired, band), adjusted)| Comparison { label, a, paired, adjusted, band })
        .collect()
}

fn median_of(values: &[f64]) -> f64 {
    median_and_spread(values).0
}

/// K `a` against K `b` for both ports at one surfacing (0-based), paired over the seeds.
fn between_ks(noisy: &NoiseStudy, surfacing: usize, pairs: &[(f64, f64)]) -> Vec<Comparison> {
    let mut raw = vec![];
    for id in NOISY_PORTS {
        for &(a, b) in pairs {
            let (x, y) =
                (seed_errors(noisy, id, a, surfacing), seed_errors(noisy, id, b, surfacing));
            let band = perceptible_band(median_of(&x), median_of(&y));
            raw.push((
                format!("{id} s{} {a} vs {b}", surfacing + 1),
                a.to_string(),
                paired(&x, &y),
                band,
            ));
        }
    }
    adjusted(raw)
}

/// A noisy part's verdict on "perceptibly lower" (or higher): confirmed if every comparison
/// is perceptible that way, refuted if any is not perceptible or perceptible the other way,
/// mixed otherwise (undecided).
fn perceptibly(comparisons: &[Comparison], lower: bool) -> &'static str {
    let way = |c: &Comparison| (c.paired.median < 0.0) == lower;
    let changes: Vec<(Change, bool)> = comparisons.iter().map(|c| (c.change(), way(c))).collect();
    if changes.iter().all(|&(ch, w)| ch == Change::Perceptible && w) {
        "confirmed"
    } else if changes
        .iter()
        .any(|&(ch, w)| ch == Change::NotPerceptible || (ch == Change::Perceptible && !w))
    {
        "refuted"
    } else {
        "mixed"
    }
}

/// A noisy part with its comparisons drawn.
fn noisy_part(
    label: &'static str,
    verdict: &'static str,
    evidence: String,
    rule: &'static str,
    comparisons: &[Comparison],
) -> Part {
    Part {
        paired: comparisons.iter().map(Comparison::interval).collect(),
        ..Part::new(label, verdict, evidence, rule)
    }
}

fn texts(comparisons: &[Comparison]) -> String {
    comparisons.iter().map(Comparison::text).collect::<Vec<_>>().join("; ")
}

const SURFACINGS: [&str; 2] = ["surfacing 1", "surfacing 2"];

fn noise_deteriorates(e: &Errors, noisy: &NoiseStudy, seeds: usize) -> anyhow::Result<Claim> {
    let mut parts = vec![];
    for (s, label) in SURFACINGS.into_iter().enumerate() {
        let mut raw = vec![];
        for id in NOISY_PORTS {
            let clean = e.0.iter().find(|(f, _)| {
                f.implementation == id
                    && !f.noise
                    && f.current_east == 1.0
                    && f.gains == [0.0, 0.0, 0.5, 0.7]
            });
            let Some((fig, errors)) = clean else {
                anyhow::bail!("no noise-free run of {id} at K1 = K2 = 0")
            };
            let clean_error = errors.get(s).copied().unwrap_or(f64::NAN);
            let x = seed_errors(noisy, id, 0.0, s);
            let band = perceptible_band(median_of(&x), clean_error);
            raw.push((
                format!(
                    "{id} s{} noisy K = 0 vs noise-free {} ({clean_error:.1} ft)",
                    s + 1,
                    fig.id
                ),
                "noisy".into(),
                paired(&x, &vec![clean_error; x.len()]),
                band,
            ));
        }
        let c = adjusted(raw);
        parts.push(noisy_part(label, perceptibly(&c, false), format!("over {seeds} seeds: {}", texts(&c)), "THRESHOLDS: perceptible (noisy runs) — confirmed if at this surfacing the noisy error at K1 = K2 = 0 is perceptibly above the noise-free run's in both ports (\"profound\" is not graded further); refuted if not perceptible or perceptibly below in either; mixed otherwise", &c));
    }
    Ok(Claim {
        quote: "Adding noise to the signals, as described above in Section III, Subsection D, led to a profound deterioration in performance with K1 and K2 set to 0.0 (Figure A-31 and A-36).",
        section: "IV.B",
        figures: "A-31, A-36 against A-5, A-7",
        parts,
    })
}

fn tenth_visible(noisy: &NoiseStudy, seeds: usize) -> Claim {
    let parts = SURFACINGS.into_iter().enumerate().map(|(s, label)| {
        let c = between_ks(noisy, s, &[(0.1, 0.0)]);
        noisy_part(label, perceptibly(&c, true), format!("over {seeds} seeds: {}", texts(&c)), "THRESHOLDS: perceptible (noisy runs), for \"visibly\" — confirmed if at this surfacing K1 = K2 = 0.1 is perceptibly below 0 in both ports; refuted if not perceptible or perceptibly above in either; mixed otherwise", &c)
    });
    Claim {
        quote: "Setting K1 and K2 to 0.1 improved the performance visibly (Figure A-32 and A-37).",
        section: "IV.B",
        figures: "A-32, A-37 against A-31, A-36",
        parts: parts.collect(),
    }
}

fn beyond_tenth(noisy: &NoiseStudy, seeds: usize) -> Claim {
    let mut parts: Vec<Part> = SURFACINGS.into_iter().enumerate().map(|(s, label)| {
        let c = between_ks(noisy, s, &[(0.2, 0.1)]);
        noisy_part(label, perceptibly(&c, false), format!("deterioration beyond 0.1, over {seeds} seeds: {}", texts(&c)), "THRESHOLDS: perceptible (noisy runs), for \"deterioration\" — confirmed if at this surfacing K1 = K2 = 0.2 is perceptibly above 0.1 in both ports; refuted if not perceptible or perceptibly below in either; mixed otherwise", &c)
    }).collect();
    parts.push(Part { excluded: Some("Appendix A holds one setting between 0.5 and 1.0 (K1 = K2 = 0.8, A-35 and A-40): a plateau needs two. Section C's plateau (0.2 … 1.0) is judged in its own sentence"), ..Part::new("the plateau between 0.5 and 1.0", "not judged", "the noise study runs K1 = K2 = 0, 0.1, 0.2, 0.4, 0.8, the settings of A-31 … A-40".into(), "none: there is nothing to compare on the thesis's figures") });
    Claim {
        quote: "Values beyond 0.1 showed deterioration again until the performance approximately stabilized for values between 0.5 and 1.0 (Figure A-33 to A-35 and Figure A-38 to A-40).",
        section: "IV.B",
        figures: "A-33 to A-35, A-38 to A-40 against A-32, A-37",
        parts,
    }
}

fn acceptable(runs: &[(Figure, Vec<f64>)]) -> Claim {
    let part = |label: &'static str, new: bool| {
        let own: Vec<&(Figure, Vec<f64>)> =
            runs.iter().filter(|(f, _)| !f.noise && is_new(f) == new).collect();
        let bad: Vec<&str> = own
            .iter()
            .filter(|(_, e)| {
                e.is_empty()
                    || !e.iter().all(|x| x.is_finite())
                    || e.last() > e.first().map(|x| x * 2.0).as_ref()
            })
            .map(|(f, _)| f.id)
            .collect();
        let worst = own.iter().flat_map(|(_, e)| e.iter().copied()).fold(0.0, f64::max);
        Part::new(label, if bad.is_empty() { "confirmed" } else { "refuted" }, format!("{} noise-free runs; largest surfacing error {worst:.1} ft; runs whose last surfacing error is over twice the first, or that stopped: {}", own.len(), named(&bad)), "confirmed if every run of the variant is acceptable (THRESHOLDS): every surfacing reached with a finite error, the last at most twice the first")
    };
    Claim {
        quote: "Both filter versions return acceptable results.",
        section: "IV.C",
        figures: "every noise-free figure, by variant",
        parts: vec![part("new variant", true), part("original variant", false)],
    }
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
    let mut parts: Vec<Part> = SURFACINGS.into_iter().enumerate().map(|(s, label)| {
        let c = between_ks(noisy, s, &[(0.1, 0.0), (0.1, 0.2), (0.1, 0.4), (0.1, 0.8)]);
        let lower = c.iter().filter(|c| c.paired.a_significantly_lower(c.adjusted, ALPHA)).count();
        let higher = c.iter().filter(|c| c.paired.a_significantly_higher(c.adjusted, ALPHA)).count();
        let verdict = if lower == c.len() { "confirmed" } else if higher > 0 { "refuted" } else { "mixed" };
        noisy_part(label, verdict, format!("best: paired over {seeds} seeds (sign test, 95 % CI of the median difference 0.1 − K, Holm over the {} comparisons): {}", c.len(), texts(&c)), "paired over the seeds (THRESHOLDS: significantly, noisy): confirmed if K1 = K2 = 0.1 is significantly lower than every other K at this surfacing for both ports; refuted if any other K is significantly lower than 0.1; mixed otherwise (not shown either way)", &c)
    }).collect();
    let mut checks = vec![];
    for id in NOISY_PORTS {
        for (s, from, to) in [(0, 50.0, 20.0), (1, 30.0, 10.0)] {
            let (z, t) = (
                median_of(&seed_errors(noisy, id, 0.0, s)),
                median_of(&seed_errors(noisy, id, 0.1, s)),
            );
            checks.push((
                about(z, from) && about(t, to),
                format!("{id} s{}: {z:.1} → {t:.1} ft against about {from} → {to}", s + 1),
            ));
        }
    }
    let held: Vec<bool> = checks.iter().map(|c| c.0).collect();
    parts.push(Part::new("the numbers: about 50 → 20 ft, 30 → 10 ft", all_some_none(&held), format!("medians over {seeds} seeds, K = 0 → 0.1: {}. Median [spread 2.5–97.5 %], ft — {}", checks.iter().map(|c| c.1.clone()).collect::<Vec<_>>().join("; "), spreads(noisy)), "THRESHOLDS: about — confirmed if both medians of each port and surfacing are about the thesis's numbers; refuted if none; mixed otherwise"));
    Claim {
        quote: "A value of 0.1 gave the best result, decreasing the position error at the first GPS fix period from about 50 feet to about 20 feet, and at the second from about 30 feet to about 10 feet.",
        section: "IV.C",
        figures: "A-31, A-32, A-36, A-37 (and A-33 … A-35, A-38 … A-40 for \"best\")",
        parts,
    }
}

fn stabilized(noisy: &NoiseStudy, seeds: usize) -> Claim {
    let parts = [(0, "surfacing 1, about 25 ft", 25.0), (1, "surfacing 2, about 10 ft", 10.0)].map(|(s, label, number)| {
        let c = between_ks(noisy, s, &[(0.2, 0.4), (0.4, 0.8)]);
        let moved = c.iter().filter(|c| c.change() == Change::Perceptible).count();
        let held = c.iter().filter(|c| c.change() == Change::NotPerceptible).count();
        let mut off = vec![];
        for id in NOISY_PORTS {
            for k in [0.2, 0.4, 0.8] {
                let m = median_of(&seed_errors(noisy, id, k, s));
                if !about(m, number) {
                    off.push(format!("{id} K = {k}: {m:.1} ft, not about {number}"));
                }
            }
        }
        let verdict = if moved > 0 || !off.is_empty() { "refuted" } else if held == c.len() { "confirmed" } else { "mixed" };
        noisy_part(label, verdict, format!("paired between neighbouring K over {seeds} seeds (sign test, 95 % CI of the median difference, Holm over the {} comparisons): {}. Medians against the thesis's {number} ft: {}", c.len(), texts(&c), if off.is_empty() { "all about it".to_string() } else { off.join("; ") }), "paired over the seeds (THRESHOLDS: stabilized, about): confirmed if every neighbouring pair of K = 0.2, 0.4, 0.8 is not perceptibly different and every median is about the thesis's number, for both ports; refuted if a pair differs perceptibly or a median is not about it; mixed otherwise", &c)
    });
    Claim {
        quote: "A further increase of the value of K1 and K2 between 0.2 and 1.0 approximately stabilized the error at about 25 feet at the first GPS fix period, and about 10 feet at the second (Figure A-31 to A-40).",
        section: "IV.C",
        figures: "A-33 to A-35, A-38 to A-40",
        parts: parts.into(),
    }
}

fn current_none(e: &Errors) -> anyhow::Result<Claim> {
    Ok(Claim {
        quote: "The intensity of the actual current did not seem to have an influence on the performance of the navigation filter.",
        section: "IV.C",
        figures: "A-8 and A-9 with A-11 and A-12 (and A-13, A-14)",
        parts: vec![
            unperceptible("new variant", &[("A-8", "A-9")], e)?,
            unperceptible("original variant", &[("A-11", "A-12"), ("A-13", "A-14")], e)?,
        ],
    })
}

/// How a verdict reads in CLAIMS.md's table: the word, and the parts' when they are split.
fn verdict_cell(c: &Claim) -> String {
    let subs = c.sub_verdicts();
    if subs.is_empty() {
        format!("**{}**", c.verdict())
    } else {
        format!("**{}** ({subs})", c.verdict())
    }
}

/// CLAIMS.md.
pub fn markdown(claims: &[Claim], seeds: &[u64]) -> String {
    let mut md = String::from("# Chapter IV's claims, measured\n\nWritten by `sans reproduce` from the literal ports (`lisp-*`, `cpp-*`) on the thesis's mission (`sim-lisp`). One row per sentence of chapter IV that makes a claim; a sentence judged apart by reading, variant or surfacing has a part for each, and its verdict is its parts' (*split* when they differ; a reading the text itself excludes is shown and not counted). The yardstick is the thesis's: the position error just before each period of GPS fixes, against the true position. Noise is the thesis's uniform model drawn from ChaCha8 (Allegro CL's own draw cannot be reproduced), judged over ");
    let _ = write!(
        md,
        "{} seeds ({}…{}), never one draw.\n\n{}\n\n| # | claim (chapter IV) | § | figures | verdict |\n|---|---|---|---|---|\n",
        seeds.len(),
        seeds.first().unwrap_or(&0),
        seeds.last().unwrap_or(&0),
        tally(claims)
    );
    for (k, c) in claims.iter().enumerate() {
        let _ = writeln!(
            md,
            "| {} | \"{}\" | {} | {} | {} |",
            k + 1,
            c.quote.replace('|', "/"),
            c.section,
            c.figures,
            verdict_cell(c)
        );
    }
    md.push_str("\n## Each sentence's parts: rule and evidence\n");
    for (k, c) in claims.iter().enumerate() {
        let _ = writeln!(md, "\n### {}. {}\n", k + 1, c.verdict());
        for p in &c.parts {
            let label = if p.label.is_empty() { String::new() } else { format!("{}: ", p.label) };
            let excluded =
                p.excluded.map(|why| format!(" *Not counted:* {why}.")).unwrap_or_default();
            let (rule, evidence) = (p.rule.trim_end_matches('.'), p.evidence.trim_end_matches('.'));
            let _ = writeln!(
                md,
                "- {label}**{}**.{excluded} *Rule:* {rule}. *Evidence:* {evidence}.",
                p.verdict
            );
        }
    }
    md.push_str(&thresholds_markdown());
    md
}

/// The tally of the sentences' verdicts, one sentence counted once.
pub fn tally(claims: &[Claim]) -> String {
    let mut counts: Vec<(&str, usize)> = vec![];
    for c in claims {
        match counts.iter_mut().find(|(v, _)| *v == c.verdict()) {
            Some((_, n)) => *n += 1,
            None => counts.push((c.verdict(), 1)),
        }
    }
    let order = ["confirmed", "refuted", "mixed", "split"];
    counts.sort_by_key(|(v, _)| order.iter().position(|o| o == v));
    let parts: Vec<String> = counts.iter().map(|(v, n)| format!("{n} {v}")).collect();
    format!("{} sentences: {}.", claims.len(), parts.join(", "))
}

/// The THRESHOLDS table: each word of the thesis, the value a rule gives it, and its source.
pub fn thresholds_markdown() -> String {
    let mut md = String::from("\n## THRESHOLDS: the rules' words, values and sources\n\n*Ours* marks a value this suite chose; the thesis's own words are quoted.\n\n| the thesis's word | value | source |\n|---|---|---|\n");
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
        assert_eq!(new_more_accurate(&Errors(&runs)).unwrap().verdict(), "confirmed");
        runs[1].1 = vec![0.5, 4.0];
        assert_eq!(
            new_more_accurate(&Errors(&runs)).unwrap().verdict(),
            "mixed",
            "0.5 against 1.0 is under a foot: indistinguishable, not lower"
        );
        for r in runs.iter_mut().filter(|(f, _)| f.implementation == "lisp-old") {
            r.1 = vec![0.1, 0.1];
        }
        assert_eq!(new_more_accurate(&Errors(&runs)).unwrap().verdict(), "refuted");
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
        let best = |s: &NoiseStudy, seeds: usize| -> Vec<&'static str> {
            tenth_best(s, seeds).parts[..2].iter().map(|p| p.verdict).collect()
        };
        assert_eq!(best(&study(0.1, 30), 30), ["confirmed", "confirmed"]);
        assert_eq!(
            best(&study(0.4, 30), 30),
            ["refuted", "refuted"],
            "0.4 significantly lower than 0.1"
        );
        assert_eq!(
            best(&study(0.1, 7), 7),
            ["mixed", "mixed"],
            "7 of 7 is p = 2⁻⁶, not significant after Holm over 8"
        );
        let numbers = &tenth_best(&study(0.1, 30), 30).parts[2];
        assert_eq!(
            numbers.verdict, "refuted",
            "25 → 20 is not about 50 → 20: {}",
            numbers.evidence
        );
        assert!(tenth_best(&study(0.1, 30), 30).parts[0].evidence.contains(
            "lisp-new s1 0.1 vs 0: 0.1 lower on 30/30, median difference -5.0 ft [-5.0, -5.0]"
        ));
        assert_eq!(
            stabilized(&study(0.1, 9), 9).verdict(),
            "confirmed",
            "25 and 12.5 ft at 0.2 … 0.8"
        );
        let visible = tenth_visible(&study(0.1, 30), 30);
        assert_eq!(visible.verdict(), "confirmed", "5 ft and 2.5 ft lower, bands 2.5 and 1.25 ft");
        assert_eq!(visible.parts[0].paired.len(), 2, "one interval per port drawn");
        let beyond = beyond_tenth(&study(0.1, 30), 30);
        assert_eq!(
            (beyond.parts[0].verdict, beyond.parts[2].excluded.is_some(), beyond.verdict()),
            ("confirmed", true, "confirmed"),
            "0.2 is 5 ft above 0.1; the plateau is shown, not counted"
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
        let verdicts = |runs: &[(Figure, Vec<f64>)]| {
            let e = Errors(runs);
            let gone = k3_gone(&e).unwrap();
            [
                k3_small(&e).unwrap().verdict(),
                k3_underdamping(&e).unwrap().verdict(),
                gone.parts[0].verdict,
                gone.parts[1].verdict,
            ]
        };
        assert_eq!(
            verdicts(&runs),
            ["confirmed", "confirmed", "confirmed", "confirmed"],
            "new +5 ft both, original +14 ft with A-11 overshooting; alike and settled at 0.7"
        );
        runs.iter_mut().find(|r| r.0.id == "A-16").unwrap().1 = vec![2.0, 9.0];
        assert_eq!(verdicts(&runs)[2..], ["refuted", "refuted"], "A-16 overshoots");
        assert_eq!(k3_gone(&Errors(&runs)).unwrap().verdict(), "refuted");
        runs.iter_mut().find(|r| r.0.id == "A-11").unwrap().1 = vec![26.0, 17.0];
        runs.iter_mut().find(|r| r.0.id == "A-16").unwrap().1 = vec![2.0, 2.0];
        assert_eq!(
            verdicts(&runs),
            ["confirmed", "refuted", "confirmed", "mixed"],
            "no overshoot at 0.1: no underdamping, and none to lose"
        );
        assert_eq!(k3_gone(&Errors(&runs)).unwrap().verdict(), "split", "the readings differ");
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
        assert_eq!(
            stabilized(&study(0.0, 25.0), 30).verdict(),
            "confirmed",
            "flat at 25 and 10 ft"
        );
        assert_eq!(
            stabilized(&study(4.0, 20.0), 30).verdict(),
            "refuted",
            "4 ft per step, beyond the band"
        );
        assert_eq!(
            stabilized(&study(0.0, 40.0), 30).verdict(),
            "refuted",
            "flat, but 40 ft is not about 25"
        );
        let e = stabilized(&study(4.0, 20.0), 30).parts[0].evidence.clone();
        assert!(e.contains("lisp-new s1 0.2 vs 0.4: 0.2 lower on 30/30, median difference -4.0 ft [-4.0, -4.0]") && e.contains("perceptible"), "{e}");
    }

    fn part(label: &'static str, verdict: &'static str) -> Part {
        Part::new(label, verdict, String::new(), "")
    }

    #[test]
    fn a_sentence_is_counted_once_its_verdict_its_counted_parts() {
        let claim = |parts: Vec<Part>| Claim { quote: "q", section: "IV.B", figures: "", parts };
        let whole = claim(vec![part("", "mixed")]);
        assert_eq!((whole.verdict(), whole.sub_verdicts()), ("mixed", String::new()));
        let split = claim(vec![part("reading 1", "refuted"), part("reading 2", "confirmed")]);
        assert_eq!(split.verdict(), "split");
        assert_eq!(split.sub_verdicts(), "reading 1: refuted; reading 2: confirmed");
        let mut excluded = part("reading 1", "refuted");
        excluded.excluded = Some("the text says otherwise");
        let one_counted = claim(vec![part("reading 2", "confirmed"), excluded]);
        assert_eq!(one_counted.verdict(), "confirmed", "an excluded reading does not split it");
        assert_eq!(
            one_counted.sub_verdicts(),
            "reading 2: confirmed; reading 1: refuted, not counted"
        );
        let agreeing =
            claim(vec![part("new variant", "refuted"), part("original variant", "refuted")]);
        assert_eq!(agreeing.verdict(), "refuted");
        assert_eq!(
            tally(&[whole, split, one_counted, agreeing]),
            "4 sentences: 1 confirmed, 1 refuted, 1 mixed, 1 split."
        );
    }

    #[test]
    fn lisp_and_cpp_twins_are_found_from_the_captions() {
        let runs: Vec<(Figure, Vec<f64>)> =
            crate::studies::appendix_a::FIGURES.iter().map(|f| (*f, vec![10.0, 5.0])).collect();
        let e = Errors(&runs);
        let pairs = language_pairs(&e);
        assert!(!pairs.is_empty());
        for (l, _, c, _) in &pairs {
            assert!(l.implementation.starts_with("lisp") && c.implementation.starts_with("cpp"));
            assert_eq!(
                (l.gains, l.current_east, is_new(l), l.noise),
                (c.gains, c.current_east, is_new(c), c.noise)
            );
        }
        assert!(pairs.iter().any(|(l, _, c, _)| (l.id, c.id) == ("A-5", "A-7")));
        assert!(pairs.iter().any(|(l, _, c, _)| (l.id, c.id) == ("A-11", "A-13")));
        assert_eq!(hardly_perceptible(&e).verdict(), "confirmed", "identical errors");
        let premise = &float_precision_premise(&e);
        assert_eq!(premise.verdict, "confirmed", "every pair 0 ft apart: constant");
        let mut runs = runs;
        runs.iter_mut().find(|r| r.0.id == "A-7").unwrap().1 = vec![20.0, 5.0];
        let e = Errors(&runs);
        assert_eq!(
            float_precision_premise(&e).verdict,
            "refuted",
            "one pair 10 ft apart, the rest 0"
        );
        assert_eq!(hardly_perceptible(&e).parts[0].verdict, "mixed", "one new pair of seven");
    }

    #[test]
    fn noise_deteriorates_against_the_noise_free_run() {
        let mut runs: Vec<(Figure, Vec<f64>)> =
            crate::studies::appendix_a::FIGURES.iter().map(|f| (*f, vec![3.0, 3.0])).collect();
        let study = |at_zero: f64| -> NoiseStudy {
            let mut s = vec![];
            for id in NOISY_PORTS {
                for k in KS {
                    let v: Vec<f64> = (0..30).map(|seed| at_zero + 0.01 * seed as f64).collect();
                    s.push(((id, k), [v.clone(), v]));
                }
            }
            s
        };
        let verdict = |runs: &[(Figure, Vec<f64>)], s: &NoiseStudy| {
            noise_deteriorates(&Errors(runs), s, 30).unwrap().verdict()
        };
        assert_eq!(verdict(&runs, &study(20.0)), "confirmed", "20 ft against 3");
        assert_eq!(verdict(&runs, &study(3.0)), "refuted", "3.0–3.3 ft against 3: under a foot");
        runs.retain(|(f, _)| f.id != "A-5");
        assert!(
            noise_deteriorates(&Errors(&runs), &study(20.0), 30).is_err(),
            "no noise-free twin"
        );
    }
}
