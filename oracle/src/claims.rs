//! The claims of the thesis's chapter IV, each judged by a stated rule on measured surfacing
//! errors (the error just before each period of GPS fixes, against the truth).

use std::fmt::Write as _;

use crate::reproduce::{median_and_spread, Claim, Figure, NoiseStudy};

/// A change is perceptible when some surfacing error moves by more than this many feet and by
/// more than [`PERCEPTIBLE_SHARE`] of its value (the thesis judged by eye on plots of a few
/// hundred feet).
pub const PERCEPTIBLE_FT: f64 = 1.0;
pub const PERCEPTIBLE_SHARE: f64 = 0.10;

/// Whether `b` differs perceptibly from `a`, surfacing by surfacing.
pub fn perceptible(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).any(|(x, y)| (x - y).abs() > PERCEPTIBLE_FT && (x - y).abs() > PERCEPTIBLE_SHARE * x.abs().max(y.abs()))
}

/// The figures' surfacing errors, by figure id.
pub struct Errors<'a>(pub &'a [(Figure, Vec<f64>)]);

impl<'a> Errors<'a> {
    pub fn get(&self, id: &str) -> anyhow::Result<&'a [f64]> {
        self.0.iter().find(|(f, _)| f.id == id).map(|(_, e)| e.as_slice()).ok_or_else(|| anyhow::anyhow!("figure {id} was not run"))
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
pub fn judge(runs: &[(Figure, Vec<f64>)], noisy: &NoiseStudy, seeds: usize) -> anyhow::Result<Vec<Claim>> {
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
    const K1_K2: &str = "Assigning different values to K1 and K2 did not result in perceptibly different results.";
    let mut against_zero = unperceptible(K1_K2, "reading 1, against K1 = K2 = 0: A-23 … A-26 against A-5, A-7", &[("A-23", "A-5"), ("A-24", "A-5"), ("A-25", "A-7"), ("A-26", "A-7")], &e)?;
    let mut k2_alone = unperceptible(K1_K2, "reading 2, K2 alone changed: A-23 against A-24, A-25 against A-26", &[("A-23", "A-24"), ("A-25", "A-26")], &e)?;
    against_zero.evidence = format!("{} (the other reading is the next row)", against_zero.evidence);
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
    let m = crate::reproduce::mission(1.0, false, 0)?;
    // At the gains of the figures the claim cites (A-5 and A-7 share them), not each port's
    // own defaults, which differ (K1 = K2 = .6 against 1.0).
    let cited = crate::reproduce::FIGURES.iter().find(|f| f.id == "A-5").expect("A-5 is a figure");
    let g = cited.gains();
    let a = crate::registry::lookup("lisp-new")?.run(&m, &g, Default::default())?;
    let b = crate::registry::lookup("cpp-new")?.run(&m, &g, Default::default())?;
    let class = crate::registry::class_for("lisp-new", "cpp-new");
    let r = crate::compare::compare_runs(("lisp-new", &a), ("cpp-new", &b), class, &g, &m);
    Ok(Claim {
        quote: "As this difference appears to be constant over all test runs, it can probably be attributed to floating point precision.",
        figures: "A-5 against A-7 (and every LISP/C++ pair)",
        evidence: format!("`lisp-new` against `cpp-new` on the calm mission at A-5's and A-7's gains (K1 = K2 = 0, K3 = 0.5, K4 = 0.7): largest position difference {:.2} ft, {:.0} times the float tolerance of the pair; {}. `sans ladder` walks the difference to named algorithmic differences (README, \"attributed to floating point precision\", answered).", r.max_position, r.worst_ratio, r.outcome.detail()),
        verdict: if r.agrees() { "confirmed" } else { "refuted" },
        rule: "confirmed if the two ports agree within the float tolerance of the pair (TOLERANCES.md); refuted if they diverge beyond it",
    })
}

fn new_against_original(e: &Errors) -> anyhow::Result<Claim> {
    let pairs = [("A-5", "A-6"), ("A-8", "A-11"), ("A-10", "A-13"), ("A-15", "A-16"), ("A-17", "A-18"), ("A-19", "A-20"), ("A-21", "A-22"), ("A-27", "A-28"), ("A-29", "A-30")];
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
    let change = |a: &str, b: &str| -> anyhow::Result<f64> { Ok(mean(e.get(b)?) / mean(e.get(a)?)) };
    let (new_lisp, new_cpp, old_lisp) = (change("A-5", "A-8")?, change("A-7", "A-10")?, change("A-6", "A-11")?);
    let small = (0.5..=1.5).contains(&new_lisp) && (0.5..=1.5).contains(&new_cpp);
    let under = old_lisp >= 2.0;
    let first = Claim {
        quote: "Assigning the value 0.1 to K3 instead of the preset value 0.5 in the new filter version seems to have a small, although perceptible effect. The old version, however, showed a performance that could be interpreted as underdamping […] The estimated position at GPS fix time was quite far off",
        figures: "A-8, A-10 against A-5, A-7; A-11 to A-14 against A-6",
        evidence: format!("mean surfacing error at K3 = 0.1 over K3 = 0.5: new LISP {new_lisp:.2}×, new C++ {new_cpp:.2}×, original LISP {old_lisp:.2}× (A-11 [{}] vs A-6 [{}])", list(e.get("A-11")?), list(e.get("A-6")?)),
        verdict: match (small, under) { (true, true) => "confirmed", (false, false) => "refuted", _ => "mixed" },
        rule: "confirmed if the new variant's mean surfacing error changes by at most ±50 % and the original's at least doubles",
    };
    let (n, o) = (mean(e.get("A-15")?) + mean(e.get("A-17")?), mean(e.get("A-16")?) + mean(e.get("A-18")?));
    let second = Claim {
        quote: "At K3 = 0.7, the effect is gone.",
        figures: "A-15 to A-18",
        evidence: format!("mean surfacing error at K3 = 0.7: new {:.1} ft, original {:.1} ft (LISP and C++ averaged)", n / 2.0, o / 2.0),
        verdict: if o <= 1.25 * n { "confirmed" } else { "refuted" },
        rule: "confirmed if the original variant's mean surfacing error at K3 = 0.7 is within 25 % of the new variant's",
    };
    Ok(vec![first, second])
}

fn unperceptible(quote: &'static str, figures: &'static str, pairs: &[(&str, &str)], e: &Errors) -> anyhow::Result<Claim> {
    let mut seen = vec![];
    let mut any = false;
    for (a, b) in pairs {
        let (x, y) = (e.get(a)?, e.get(b)?);
        let p = perceptible(x, y);
        any |= p;
        seen.push(format!("{a} [{}] vs {b} [{}]{}", list(x), list(y), if p { " perceptible" } else { "" }));
    }
    Ok(Claim { quote, figures, evidence: seen.join("; "), verdict: if any { "refuted" } else { "confirmed" }, rule: "confirmed if no surfacing error moves perceptibly (by more than 1 ft and 10 %)" })
}

fn zero_best_without_noise(e: &Errors) -> anyhow::Result<Claim> {
    let pairs = [("A-5", "A-27"), ("A-6", "A-28"), ("A-7", "A-29")];
    let (mut worse, mut evidence) = (0, vec![]);
    for (zero, tenth) in pairs {
        let (z, t) = (mean(e.get(zero)?), mean(e.get(tenth)?));
        worse += (t > 1.1 * z) as usize;
        evidence.push(format!("{zero} {z:.1} ft vs {tenth} {t:.1} ft"));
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
        rule: "confirmed if K1 = K2 = 0.1 raises the mean surfacing error by more than 10 % in every pair",
    })
}

/// The level of every paired test, after Holm's correction over the comparisons one verdict
/// combines.
pub const ALPHA: f64 = 0.05;

/// K1 = K2 = 0.1 against each other K of the study, per port and surfacing, paired over the
/// seeds: (port, surfacing, other K, comparison).
fn tenth_against_others(noisy: &NoiseStudy) -> Vec<(&'static str, usize, f64, crate::paired::Paired)> {
    let errors = |id: &str, k: f64, p: usize| noisy.iter().find(|((i, kk), _)| *i == id && *kk == k).map(|(_, v)| v[p].clone()).unwrap_or_default();
    let mut out = vec![];
    for id in ["lisp-new", "cpp-new"] {
        for p in 0..2 {
            for k in [0.0, 0.2, 0.4, 0.8] {
                out.push((id, p, k, crate::paired::paired(&errors(id, 0.1, p), &errors(id, k, p))));
            }
        }
    }
    out
}

fn noise_claims(noisy: &NoiseStudy, seeds: usize) -> Vec<Claim> {
    let summary = |id: &str, k: f64, p: usize| noisy.iter().find(|((i, kk), _)| *i == id && *kk == k).map(|(_, v)| median_and_spread(&v[p])).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
    let mut evidence = vec![];
    for id in ["lisp-new", "cpp-new"] {
        for p in 0..2 {
            let cells: Vec<String> = [0.0, 0.1, 0.2, 0.4, 0.8].iter().map(|k| (*k, summary(id, *k, p))).map(|(k, (m, lo, hi))| format!("K = {k}: {m:.1} [{lo:.1}, {hi:.1}]")).collect();
            evidence.push(format!("{id}, surfacing {}: {}", p + 1, cells.join("; ")));
        }
    }
    let comparisons = tenth_against_others(noisy);
    let adjusted = crate::paired::holm(&comparisons.iter().map(|c| c.3.p).collect::<Vec<_>>());
    let (mut lower, mut higher, mut tests) = (0, 0, vec![]);
    for ((id, p, k, c), q) in comparisons.iter().zip(&adjusted) {
        lower += c.a_significantly_lower(*q, ALPHA) as usize;
        higher += c.a_significantly_higher(*q, ALPHA) as usize;
        tests.push(format!("{id} s{} vs K = {k}: 0.1 lower on {}/{}, median difference {:+.1} ft [{:+.1}, {:+.1}], p = {:.1e} (Holm {:.1e})", p + 1, c.a_lower, c.n, c.median, c.low, c.high, c.p, q));
    }
    let verdict = if lower == comparisons.len() {
        "confirmed"
    } else if higher > 0 {
        "refuted"
    } else {
        "mixed"
    };
    let settle = ["lisp-new", "cpp-new"].iter().all(|id| [0.2, 0.4, 0.8].iter().all(|k| (17.5..=32.5).contains(&summary(id, *k, 0).0) && (7.0..=13.0).contains(&summary(id, *k, 1).0)));
    let (z1, t1, z2, t2) = (summary("lisp-new", 0.0, 0).0, summary("lisp-new", 0.1, 0).0, summary("lisp-new", 0.0, 1).0, summary("lisp-new", 0.1, 1).0);
    vec![
        Claim {
            quote: "A value of 0.1 gave the best result, decreasing the position error at the first GPS fix period from about 50 feet to about 20 feet, and at the second from about 30 feet to about 10 feet.",
            figures: "A-31, A-32, A-36, A-37",
            evidence: format!(
                "over {seeds} seeds, median [spread 2.5–97.5 %], ft — {}. Paired over the seeds (sign test, 95 % CI of the median difference 0.1 − K, Holm over the {} comparisons): {}. The thesis: 50 → 20 ft and 30 → 10 ft; here `lisp-new` K = 0 → 0.1: first surfacing {z1:.1} → {t1:.1} ft, second {z2:.1} → {t2:.1} ft",
                evidence.join(" · "),
                comparisons.len(),
                tests.join("; ")
            ),
            verdict,
            rule: "paired over the seeds: confirmed if K1 = K2 = 0.1 is significantly lower (Holm-adjusted sign test p < 0.05 and the CI of the median difference below 0) than every other K at both surfacings for both ports; refuted if any other K is significantly lower than 0.1; mixed otherwise (not shown either way)",
        },
        Claim {
            quote: "A further increase of the value of K1 and K2 between 0.2 and 1.0 approximately stabilized the error at about 25 feet at the first GPS fix period, and about 10 feet at the second",
            figures: "A-33 to A-35, A-38 to A-40",
            evidence: format!("medians at K1 = K2 = 0.2, 0.4, 0.8 over {seeds} seeds (see the row above)"),
            verdict: if settle { "confirmed" } else { "refuted" },
            rule: "confirmed if every median at K = 0.2, 0.4, 0.8 lies within 25 ± 7.5 ft (first surfacing) and 10 ± 3 ft (second), for both ports",
        },
    ]
}

fn original_stable(runs: &[(Figure, Vec<f64>)]) -> Claim {
    let old: Vec<&(Figure, Vec<f64>)> = runs.iter().filter(|(f, _)| f.implementation.ends_with("old")).collect();
    let stable = old.iter().all(|(_, e)| !e.is_empty() && e.iter().all(|x| x.is_finite()) && e.last() <= e.first().map(|x| x * 2.0).as_ref());
    let worst = old.iter().flat_map(|(_, e)| e.iter().copied()).fold(0.0, f64::max);
    Claim {
        quote: "Both filter versions return acceptable results.",
        figures: "every original-variant figure",
        evidence: format!("{} original-variant runs; largest surfacing error {worst:.1} ft; every run's last surfacing error at most twice its first: {stable}", old.len()),
        verdict: if stable { "confirmed" } else { "refuted" },
        rule: "confirmed if every original-variant run reaches every surfacing with a finite error that does not grow beyond twice the first",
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
        let _ = writeln!(md, "| {} | \"{}\" | {} | {} | **{}** | {} |", k + 1, c.quote.replace('|', "/"), c.figures, c.evidence.replace('|', "/"), c.verdict, c.rule);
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
        let ids = [("A-5", "A-6"), ("A-8", "A-11"), ("A-10", "A-13"), ("A-15", "A-16"), ("A-17", "A-18"), ("A-19", "A-20"), ("A-21", "A-22"), ("A-27", "A-28"), ("A-29", "A-30")];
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
            for id in ["lisp-new", "cpp-new"] {
                for k in [0.0, 0.1, 0.2, 0.4, 0.8] {
                    let v = if k == best { 20.0 } else { 25.0 };
                    s.push(((id, k), [vec![v; seeds], vec![v / 2.0; seeds]]));
                }
            }
            s
        };
        assert_eq!(noise_claims(&study(0.1, 30), 30)[0].verdict, "confirmed");
        assert_eq!(noise_claims(&study(0.4, 30), 30)[0].verdict, "refuted", "0.4 significantly lower than 0.1");
        assert_eq!(noise_claims(&study(0.1, 9), 9)[0].verdict, "mixed", "9 of 9 is p = 2⁻⁸, not significant after Holm over 16");
        assert!(noise_claims(&study(0.1, 30), 30)[0].evidence.contains("lisp-new s1 vs K = 0: 0.1 lower on 30/30, median difference -5.0 ft [-5.0, -5.0]"));
        assert_eq!(noise_claims(&study(0.1, 9), 9)[1].verdict, "confirmed", "25 and 12.5 ft at 0.2 … 0.8");
    }
}
