//! The claims of the thesis's chapter IV, each judged by a stated rule on measured surfacing
//! errors (the error just before each period of GPS fixes, against the truth). Every
//! threshold a rule uses is in [`THRESHOLDS`] with the thesis's word it stands for and where
//! its value comes from; CLAIMS.md prints that table.

use std::fmt::Write as _;

use crate::studies::appendix_a::{
    median_and_spread, seed_errors, Claim, Figure, Interval, NoiseStudy, Part, NOISY_KS as KS,
    NOISY_PORTS,
};
use crate::studies::paired::{edge_test, holm, paired, Change, Paired};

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
pub const THRESHOLDS: [Threshold; 9] = [
    Threshold {
        word: "perceptible, perceptibly; significantly, best, worse, more accurate (noise-free runs)",
        value: "a surfacing error moves by more than 1 ft and by more than 10 % of the larger",
        source: "ours, one rule for every such word: the thesis judged by eye on Appendix A's GNUplot track plots, whose axes span 700–1 600 ft over a plot about 550 px wide (GNUplot's 640 × 480 default), 1.3–2.9 ft per pixel, so a move under a foot shifts a line by under a pixel and cannot be seen; the 10 % keeps a foot on a 50-ft error from counting",
    },
    Threshold {
        word: "significantly, best, lower (noisy runs)",
        value: "perceptibly lower, by the noisy rule below (the band, with the one-sided test at its edge); each comparison also reports the sign test of a zero median, Holm-adjusted, which decides nothing",
        source: "ours: every noisy rule on the footing of \"perceptible\", so that at many seeds a difference too small to see does not decide a verdict",
    },
    Threshold {
        word: "stabilized; perceptible, visibly, deterioration, profound (noisy runs)",
        value: "perceptible: the one-sided sign test at the band's edge (that the median difference is no further out than the band) rejects at 0.05 after Holm's correction over the part's comparisons, and the 95 % CI of the median paired difference lies beyond ± the perceptible band, max(1 ft, 10 % of the larger median); not perceptible: the CI lies inside the band; undecided otherwise",
        source: "ours: the noise-free rule above applied to the paired difference, with the CI saying whether the seeds can tell; \"profound\" is not graded beyond perceptible",
    },
    Threshold {
        word: "undecided: at the band's edge, too few seeds (noisy runs)",
        value: "undecided with the median difference within 5 % of the band from its edge: at the band's edge; further: too few seeds",
        source: "ours: at the edge the CI narrows onto the edge as seeds grow, so no seed count decides; further from it, more seeds would",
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
        draw: None,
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
        draw: None,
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
        draw: None,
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
        draw: None,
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
        draw: None,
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
        draw: None,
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
        draw: None,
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
        draw: None,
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
        draw: None,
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
        draw: None,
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
        draw: None,
        quote: "Increasing this value to 0.1 led to a significantly worse performance (Figure A-27 to A-30).",
        section: "IV.B",
        figures: "A-27 to A-30 against A-5 to A-7",
        parts: vec![part("new variant", &[("A-5", "A-27"), ("A-7", "A-29")])?, part("original variant", &[("A-6", "A-28")])?],
    })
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
        draw: None,
        quote: "Both filter versions return acceptable results.",
        section: "IV.C",
        figures: "every noise-free figure, by variant",
        parts: vec![part("new variant", true), part("original variant", false)],
    }
}

fn current_none(e: &Errors) -> anyhow::Result<Claim> {
    Ok(Claim {
        draw: None,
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
        if let Some(draw) = &c.draw {
            let _ = writeln!(md, "*{draw}.*\n");
        }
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

mod noisy;
use noisy::*;

#[cfg(test)]
mod tests;
