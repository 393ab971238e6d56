//! The sentences judged on the noise study (A-31 … A-40): paired over the shared seeds,
//! each comparison against its perceptible band, Holm over a part's comparisons.

use super::*;

/// One paired comparison of the noise study with Holm's p over its part's comparisons and the
/// band its difference must leave to be perceptible.
pub(super) struct Comparison {
    pub(super) label: String,
    /// The setting whose error is `a` in `a − b` ("0.1", "noisy").
    pub(super) a: String,
    pub(super) paired: Paired,
    /// Holm over the part's sign tests of a zero median ("significantly").
    pub(super) adjusted: f64,
    /// Holm over the part's one-sided tests at the band's edge ("perceptible").
    pub(super) edge_adjusted: f64,
    pub(super) band: f64,
    /// The larger |median| of the two settings, which the band's share is taken of.
    pub(super) scale: f64,
}

impl Comparison {
    pub(super) fn change(&self) -> Change {
        self.paired.change(self.edge_adjusted, ALPHA, self.band)
    }

    pub(super) fn text(&self) -> String {
        let c = &self.paired;
        let change = match self.change() {
            Change::Undecided => format!("undecided, {}", c.undecided_reason(self.band)),
            other => other.name().to_string(),
        };
        format!("{}: {} lower on {}/{}, median difference {:+.1} ft [{:+.1}, {:+.1}], p = {:.1e} (Holm {:.1e}); band ±{:.1} ft, at its edge Holm p = {:.1e}: {change}", self.label, self.a, c.a_lower, c.n, c.median, c.low, c.high, c.p, self.adjusted, self.band, self.edge_adjusted)
    }

    /// The largest share of the larger median a band may take with this comparison still
    /// beyond it: the CI's inner edge over the larger median (0 when the CI reaches 0 or its
    /// inner edge is under the 1-ft floor).
    pub(super) fn robust_share(&self) -> f64 {
        let c = &self.paired;
        let inner = if c.low > 0.0 {
            c.low
        } else if c.high < 0.0 {
            -c.high
        } else {
            0.0
        };
        if inner < PERCEPTIBLE_FT || self.scale <= 0.0 {
            0.0
        } else {
            inner / self.scale
        }
    }

    pub(super) fn interval(&self) -> Interval {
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

/// One comparison before Holm's correction: (label, a, paired, its edge test's p, band,
/// larger |median|).
pub(super) type Raw = (String, String, Paired, f64, f64, f64);

/// Holm's correction over the comparisons of one part, of both tests.
pub(super) fn adjusted(raw: Vec<Raw>) -> Vec<Comparison> {
    let q = holm(&raw.iter().map(|r| r.2.p).collect::<Vec<_>>());
    let edge = holm(&raw.iter().map(|r| r.3).collect::<Vec<_>>());
    raw.into_iter()
        .zip(q.into_iter().zip(edge))
        .map(|((label, a, paired, _, band, scale), (adjusted, edge_adjusted))| Comparison {
            label,
            a,
            paired,
            adjusted,
            edge_adjusted,
            band,
            scale,
        })
        .collect()
}

pub(super) fn median_of(values: &[f64]) -> f64 {
    median_and_spread(values).0
}

/// K `a` against K `b` for both ports at one surfacing (0-based), paired over the seeds.
pub(super) fn between_ks(
    noisy: &NoiseStudy,
    surfacing: usize,
    pairs: &[(f64, f64)],
) -> Vec<Comparison> {
    let mut raw = vec![];
    for id in NOISY_PORTS {
        for &(a, b) in pairs {
            let (x, y) =
                (seed_errors(noisy, id, a, surfacing), seed_errors(noisy, id, b, surfacing));
            let (mx, my) = (median_of(&x), median_of(&y));
            let band = perceptible_band(mx, my);
            raw.push((
                format!("{id} s{} {a} vs {b}", surfacing + 1),
                a.to_string(),
                paired(&x, &y),
                edge_test(&x, &y, band),
                band,
                mx.abs().max(my.abs()),
            ));
        }
    }
    adjusted(raw)
}

/// A noisy part's verdict on "perceptibly lower" (or higher): confirmed if every comparison
/// is perceptible that way, refuted if any is not perceptible or perceptible the other way,
/// mixed otherwise (undecided).
pub(super) fn perceptibly(comparisons: &[Comparison], lower: bool) -> &'static str {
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
pub(super) fn noisy_part(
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

/// The comparisons' texts, then how the band's share (10 %, ours) bears on them: the share up
/// to which each stays beyond its band, and the most robust of them.
pub(super) fn texts(comparisons: &[Comparison]) -> String {
    let all = comparisons.iter().map(Comparison::text).collect::<Vec<_>>().join("; ");
    let shares: Vec<String> = comparisons
        .iter()
        .map(|c| format!("{} {:.0} %", c.label, 100.0 * c.robust_share()))
        .collect();
    let robust = comparisons.iter().max_by(|a, b| a.robust_share().total_cmp(&b.robust_share()));
    match robust {
        Some(r) => format!("{all}. Band-share sensitivity (the band is {:.0} % of the larger median, at least {PERCEPTIBLE_FT} ft): each comparison stays beyond its band up to a share of {}; the most robust is {}", 100.0 * PERCEPTIBLE_SHARE, shares.join(", "), r.label),
        None => all,
    }
}

/// One seed's surfacing errors in the noise study: `at(k, surfacing)` for one port.
pub(super) type Draw<'a> = dyn Fn(f64, usize) -> f64 + 'a;

/// How often one draw — the thesis had one — shows `what`: the seeds on which `shows` holds,
/// per port. A seed where a run did not reach a surfacing (NaN) does not show it.
pub(super) fn one_draw(
    noisy: &NoiseStudy,
    seeds: usize,
    what: &str,
    shows: &dyn Fn(&str, &Draw) -> bool,
) -> String {
    let per_port: Vec<String> = NOISY_PORTS
        .iter()
        .map(|id| {
            let shown = (0..seeds)
                .filter(|&i| {
                    let at = |k: f64, p: usize| {
                        seed_errors(noisy, id, k, p).get(i).copied().unwrap_or(f64::NAN)
                    };
                    shows(id, &at)
                })
                .count();
            format!(
                "`{id}` {shown} of {seeds} ({:.1} %)",
                100.0 * shown as f64 / seeds.max(1) as f64
            )
        })
        .collect();
    format!("One draw, as the thesis had: {what} on {}", per_port.join(", "))
}

/// `b` perceptibly above `a` in one draw (the noise-free rule, both finite).
fn above(a: f64, b: f64) -> bool {
    a.is_finite() && b.is_finite() && b > a && perceptible(&[a], &[b])
}

pub(super) const SURFACINGS: [&str; 2] = ["surfacing 1", "surfacing 2"];

pub(super) fn noise_deteriorates(
    e: &Errors,
    noisy: &NoiseStudy,
    seeds: usize,
) -> anyhow::Result<Claim> {
    // Each port's noise-free run at the same gains, found once.
    let mut twins = vec![];
    for id in NOISY_PORTS {
        let twin = e.0.iter().find(|(f, _)| {
            f.implementation == id
                && !f.noise
                && f.current_east == 1.0
                && f.gains == [0.0, 0.0, 0.5, 0.7]
        });
        let Some((fig, errors)) = twin else {
            anyhow::bail!("no noise-free run of {id} at K1 = K2 = 0")
        };
        twins.push((id, fig.id, errors.as_slice()));
    }
    let clean = |id: &str, s: usize| {
        twins.iter().find(|t| t.0 == id).and_then(|t| t.2.get(s).copied()).unwrap_or(f64::NAN)
    };
    let mut parts = vec![];
    for (s, label) in SURFACINGS.into_iter().enumerate() {
        let mut raw = vec![];
        for &(id, fig, _) in &twins {
            let clean_error = clean(id, s);
            let x = seed_errors(noisy, id, 0.0, s);
            let constant = vec![clean_error; x.len()];
            let band = perceptible_band(median_of(&x), clean_error);
            let scale = median_of(&x).abs().max(clean_error.abs());
            raw.push((
                format!("{id} s{} noisy K = 0 vs noise-free {fig} ({clean_error:.1} ft)", s + 1),
                "noisy".into(),
                paired(&x, &constant),
                edge_test(&x, &constant, band),
                band,
                scale,
            ));
        }
        let c = adjusted(raw);
        parts.push(noisy_part(label, perceptibly(&c, false), format!("over {seeds} seeds: {}", texts(&c)), "THRESHOLDS: perceptible (noisy runs) — confirmed if at this surfacing the noisy error at K1 = K2 = 0 is perceptibly above the noise-free run's in both ports (\"profound\" is not graded further); refuted if not perceptible or perceptibly below in either; mixed otherwise", &c));
    }
    let draw = one_draw(
        noisy,
        seeds,
        "K1 = K2 = 0 perceptibly above the noise-free run at both surfacings",
        &|id, at| (0..2).all(|s| above(clean(id, s), at(0.0, s))),
    );
    Ok(Claim {
        draw: Some(draw),
        quote: "Adding noise to the signals, as described above in Section III, Subsection D, led to a profound deterioration in performance with K1 and K2 set to 0.0 (Figure A-31 and A-36).",
        section: "IV.B",
        figures: "A-31, A-36 against A-5, A-7",
        parts,
    })
}

pub(super) fn tenth_visible(noisy: &NoiseStudy, seeds: usize) -> Claim {
    let parts = SURFACINGS.into_iter().enumerate().map(|(s, label)| {
        let c = between_ks(noisy, s, &[(0.1, 0.0)]);
        noisy_part(label, perceptibly(&c, true), format!("over {seeds} seeds: {}", texts(&c)), "THRESHOLDS: perceptible (noisy runs), for \"visibly\" — confirmed if at this surfacing K1 = K2 = 0.1 is perceptibly below 0 in both ports; refuted if not perceptible or perceptibly above in either; mixed otherwise", &c)
    });
    Claim {
        draw: Some(one_draw(
            noisy,
            seeds,
            "K1 = K2 = 0.1 perceptibly below 0 at both surfacings",
            &|_, at| (0..2).all(|s| above(at(0.1, s), at(0.0, s))),
        )),
        quote: "Setting K1 and K2 to 0.1 improved the performance visibly (Figure A-32 and A-37).",
        section: "IV.B",
        figures: "A-32, A-37 against A-31, A-36",
        parts: parts.collect(),
    }
}

pub(super) fn beyond_tenth(noisy: &NoiseStudy, seeds: usize) -> Claim {
    let mut parts: Vec<Part> = SURFACINGS.into_iter().enumerate().map(|(s, label)| {
        let c = between_ks(noisy, s, &[(0.2, 0.1)]);
        noisy_part(label, perceptibly(&c, false), format!("deterioration beyond 0.1, over {seeds} seeds: {}", texts(&c)), "THRESHOLDS: perceptible (noisy runs), for \"deterioration\" — confirmed if at this surfacing K1 = K2 = 0.2 is perceptibly above 0.1 in both ports; refuted if not perceptible or perceptibly below in either; mixed otherwise", &c)
    }).collect();
    parts.push(Part { excluded: Some("Appendix A holds one setting between 0.5 and 1.0 (K1 = K2 = 0.8, A-35 and A-40): a plateau needs two. Section C's plateau (0.2 … 1.0) is judged in its own sentence"), ..Part::new("the plateau between 0.5 and 1.0", "not judged", "the noise study runs K1 = K2 = 0, 0.1, 0.2, 0.4, 0.8, the settings of A-31 … A-40".into(), "none: there is nothing to compare on the thesis's figures") });
    Claim {
        draw: Some(one_draw(noisy, seeds, "K1 = K2 = 0.2 perceptibly above 0.1 at both surfacings", &|_, at| (0..2).all(|s| above(at(0.1, s), at(0.2, s))))),
        quote: "Values beyond 0.1 showed deterioration again until the performance approximately stabilized for values between 0.5 and 1.0 (Figure A-33 to A-35 and Figure A-38 to A-40).",
        section: "IV.B",
        figures: "A-33 to A-35, A-38 to A-40 against A-32, A-37",
        parts,
    }
}

/// The medians and spreads of the study, one line per port and surfacing.
pub(super) fn spreads(noisy: &NoiseStudy) -> String {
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

pub(super) fn tenth_best(noisy: &NoiseStudy, seeds: usize) -> Claim {
    let mut parts: Vec<Part> = SURFACINGS.into_iter().enumerate().map(|(s, label)| {
        let c = between_ks(noisy, s, &[(0.1, 0.0), (0.1, 0.2), (0.1, 0.4), (0.1, 0.8)]);
        let perceptibly = |below: bool| c.iter().filter(|c| c.change() == Change::Perceptible && (c.paired.median < 0.0) == below).count();
        let (lower, higher) = (perceptibly(true), perceptibly(false));
        let verdict = if lower == c.len() { "confirmed" } else if higher > 0 { "refuted" } else { "mixed" };
        noisy_part(label, verdict, format!("best: paired over {seeds} seeds (95 % CI of the median difference 0.1 − K against its band, Holm over the {} comparisons): {}", c.len(), texts(&c)), "paired over the seeds (THRESHOLDS: best, noisy): confirmed if K1 = K2 = 0.1 is perceptibly lower than every other K at this surfacing for both ports; refuted if any other K is perceptibly lower than 0.1; mixed otherwise (not shown either way)", &c)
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
    parts.push(Part::new("the numbers: about 50 → 20 ft, 30 → 10 ft", all_some_none(&held), format!("medians over {seeds} seeds, K = 0 → 0.1: {}. Median [spread 5–95 % of the seeds], ft — {}", checks.iter().map(|c| c.1.clone()).collect::<Vec<_>>().join("; "), spreads(noisy)), "THRESHOLDS: about — confirmed if both medians of each port and surfacing are about the thesis's numbers; refuted if none; mixed otherwise"));
    let lowest =
        one_draw(noisy, seeds, "0.1 the lowest of the five K at both surfacings", &|_, at| {
            (0..2).all(|s| KS.iter().filter(|k| **k != 0.1).all(|k| at(0.1, s) < at(*k, s)))
        });
    let numbers = one_draw(
        noisy,
        seeds,
        "all four of its numbers (about 50 → 20 ft, 30 → 10 ft)",
        &|_, at| {
            about(at(0.0, 0), 50.0)
                && about(at(0.1, 0), 20.0)
                && about(at(0.0, 1), 30.0)
                && about(at(0.1, 1), 10.0)
        },
    );
    Claim {
        draw: Some(format!("{lowest}. {numbers}")),
        quote: "A value of 0.1 gave the best result, decreasing the position error at the first GPS fix period from about 50 feet to about 20 feet, and at the second from about 30 feet to about 10 feet.",
        section: "IV.C",
        figures: "A-31, A-32, A-36, A-37 (and A-33 … A-35, A-38 … A-40 for \"best\")",
        parts,
    }
}

pub(super) fn stabilized(noisy: &NoiseStudy, seeds: usize) -> Claim {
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
    let flat = |_: &str, at: &Draw| {
        [(0, 25.0), (1, 10.0)].iter().all(|&(s, number)| {
            let v = [0.2, 0.4, 0.8].map(|k| at(k, s));
            v.iter().all(|x| about(*x, number)) && !perceptible(&v[..2], &v[1..])
        })
    };
    Claim {
        draw: Some(one_draw(noisy, seeds, "0.2, 0.4 and 0.8 about 25 and 10 ft with no perceptible step between neighbours", &flat)),
        quote: "A further increase of the value of K1 and K2 between 0.2 and 1.0 approximately stabilized the error at about 25 feet at the first GPS fix period, and about 10 feet at the second (Figure A-31 to A-40).",
        section: "IV.C",
        figures: "A-33 to A-35, A-38 to A-40",
        parts: parts.into(),
    }
}
