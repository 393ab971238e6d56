//! Paired statistics for comparisons over shared noise seeds: every gain set of a study runs on
//! the same draws, so two settings are compared seed by seed — the sign test on the paired
//! differences, the 95 % CI of their median (order statistics, distribution-free), and Holm's
//! correction where one verdict combines several comparisons.

/// Two settings `a` and `b` compared over the seeds both reached (`NaN` where one did not;
/// `INFINITY` where a run failed, which the other then beats).
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    /// Seeds compared, and on how many `a`'s error is lower, higher, equal.
    pub n: usize,
    pub a_lower: usize,
    pub a_higher: usize,
    /// The median of `a − b` and its 95 % CI.
    pub median: f64,
    pub low: f64,
    pub high: f64,
    /// The two-sided sign-test p-value (ties dropped).
    pub p: f64,
}

impl Paired {
    /// `a` is significantly lower than `b` at level `alpha` given the adjusted `p`: the test
    /// rejects and the CI of the median difference lies below zero.
    pub fn a_significantly_lower(&self, p_adjusted: f64, alpha: f64) -> bool {
        p_adjusted < alpha && self.high < 0.0
    }

    pub fn a_significantly_higher(&self, p_adjusted: f64, alpha: f64) -> bool {
        p_adjusted < alpha && self.low > 0.0
    }

    /// Whether the change from `b` to `a` is perceptible, judged against a `band` (ft) the
    /// difference must leave: perceptible when the test rejects and the whole CI of the median
    /// difference lies beyond the band, not perceptible when the whole CI lies inside it, and
    /// undecided otherwise: the CI straddles the band's edge (or the test does not reject).
    /// More seeds narrow the CI, but a median difference on the edge itself stays undecided
    /// at any seed count: the band, not the sample, decides there.
    pub fn change(&self, p_adjusted: f64, alpha: f64, band: f64) -> Change {
        if p_adjusted < alpha && (self.low >= band || self.high <= -band) {
            Change::Perceptible
        } else if self.low > -band && self.high < band {
            Change::NotPerceptible
        } else {
            Change::Undecided
        }
    }
}

/// An undecided comparison whose median difference lies within this share of the band from the
/// band's edge is *at the band's edge*: no seed count resolves it (the CI narrows onto the
/// edge itself); further away it is *too few seeds* (ours, see THRESHOLDS).
pub const EDGE_SHARE: f64 = 0.05;

impl Paired {
    /// Why an undecided comparison is undecided, with the median's distance from the band's
    /// edge in band units: "at the band's edge" or "too few seeds".
    pub fn undecided_reason(&self, band: f64) -> String {
        let distance = (self.median.abs() - band) / band;
        let kind =
            if distance.abs() <= EDGE_SHARE { "at the band's edge" } else { "too few seeds" };
        format!("{kind}: the median {:.2} bands from the edge", distance.abs())
    }
}

/// A paired comparison's verdict against a perceptibility band ([`Paired::change`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Change {
    Perceptible,
    NotPerceptible,
    Undecided,
}

impl Change {
    pub fn name(self) -> &'static str {
        match self {
            Change::Perceptible => "perceptible",
            Change::NotPerceptible => "not perceptible",
            Change::Undecided => "undecided",
        }
    }
}

/// Compares `a` with `b` seed by seed.
pub fn paired(a: &[f64], b: &[f64]) -> Paired {
    // A seed either did not reach is dropped (NaN); a run that failed (an infinite score)
    // still counts against the other.
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).filter(|d| !d.is_nan()).collect();
    let (a_lower, a_higher) =
        (d.iter().filter(|&&x| x < 0.0).count(), d.iter().filter(|&&x| x > 0.0).count());
    let (median, low, high) = crate::studies::tune::median_with_interval(&d);
    Paired { n: d.len(), a_lower, a_higher, median, low, high, p: sign_test(a_lower, a_higher) }
}

/// The exact two-sided sign test of `k` against `m` (binomial, p = ½): the probability of a
/// split at least as uneven.
pub fn sign_test(k: usize, m: usize) -> f64 {
    let n = k + m;
    if n == 0 {
        return 1.0;
    }
    let small = k.min(m);
    // P(X ≤ small) for X ~ Bin(n, ½), summed in logs (n may be thousands).
    let ln_half_n = -(n as f64) * std::f64::consts::LN_2;
    let mut ln_choose = 0.0; // ln C(n, 0)
    let mut tail = 0.0;
    for i in 0..=small {
        if i > 0 {
            ln_choose += ((n - i + 1) as f64).ln() - (i as f64).ln();
        }
        tail += (ln_choose + ln_half_n).exp();
    }
    (2.0 * tail).min(1.0)
}

/// The one-sided sign test at the band's edge, the null a "perceptible" verdict rejects: that
/// the median of `a − b` is no further out than `band` on its own side (+band for a positive
/// median, −band for a negative one). Small when most seeds' differences lie beyond the edge.
pub fn edge_test(a: &[f64], b: &[f64], band: f64) -> f64 {
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).filter(|d| !d.is_nan()).collect();
    let median = crate::studies::tune::median_with_interval(&d).0;
    let count = |f: &dyn Fn(f64) -> bool| d.iter().filter(|&&x| f(x)).count();
    let (beyond, short) = if median >= 0.0 {
        (count(&|x| x > band), count(&|x| x < band))
    } else {
        (count(&|x| x < -band), count(&|x| x > -band))
    };
    if beyond <= short {
        1.0
    } else {
        sign_test(beyond, short) / 2.0
    }
}

/// Holm's step-down adjustment of `p` (same order): the family-wise error stays at the level
/// whatever the number of comparisons.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_by(|&i, &j| p[i].total_cmp(&p[j]));
    let mut adjusted = vec![0.0; p.len()];
    let mut running: f64 = 0.0;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((p.len() - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_sign_test_by_hand() {
        // 0 of 5 the other way: 2 · (½)^5.
        assert_relative_eq!(sign_test(0, 5), 2.0 / 32.0, max_relative = 1e-12);
        // 1 of 5: 2 · (1 + 5)/32.
        assert_relative_eq!(sign_test(1, 4), 12.0 / 32.0, max_relative = 1e-12);
        assert_eq!(sign_test(3, 3), 1.0);
        assert_eq!(sign_test(0, 0), 1.0);
        // 166 of 200: far below 10⁻²⁰, still a positive number.
        let p = sign_test(34, 166);
        assert!(p > 0.0 && p < 1e-20, "{p}");
        // 110 of 200: not significant at 5 %.
        assert!(sign_test(90, 110) > 0.05);
    }

    #[test]
    fn holm_by_hand() {
        // Sorted 0.01, 0.02, 0.04 → 3·0.01, 2·0.02, 1·0.04, kept monotone.
        let a = holm(&[0.04, 0.01, 0.02]);
        for (got, want) in a.iter().zip([0.04, 0.03, 0.04]) {
            assert_relative_eq!(*got, want, max_relative = 1e-12);
        }
        assert_eq!(
            holm(&[0.9, 0.8]),
            vec![1.0, 1.0],
            "2 · 0.8 capped at 1, and never below it after"
        );
    }

    #[test]
    fn paired_differences_by_hand() {
        let a = [1.0, 2.0, 3.0, 4.0, f64::NAN];
        let b = [2.0, 2.0, 5.0, 3.0, 1.0];
        let p = paired(&a, &b);
        assert_eq!(
            (p.n, p.a_lower, p.a_higher),
            (4, 2, 1),
            "the NaN seed is not compared; one tie"
        );
        assert_eq!(p.median, -0.5);
        assert_relative_eq!(p.p, sign_test(1, 2), max_relative = 1e-12);
        let failed = paired(&[f64::INFINITY, 1.0], &[2.0, f64::INFINITY]);
        assert_eq!(
            (failed.n, failed.a_lower, failed.a_higher),
            (2, 1, 1),
            "a failed run loses, it is not dropped"
        );
        let lower = paired(&[1.0; 30], &[2.0; 30]);
        assert!(
            lower.a_significantly_lower(lower.p, 0.05)
                && !lower.a_significantly_higher(lower.p, 0.05)
        );
    }

    #[test]
    fn a_change_against_a_band_by_hand() {
        let c = |median: f64, low: f64, high: f64| Paired {
            n: 30,
            a_lower: 0,
            a_higher: 30,
            median,
            low,
            high,
            p: 1e-9,
        };
        assert_eq!(
            c(3.0, 2.0, 4.0).change(1e-9, 0.05, 1.0),
            Change::Perceptible,
            "CI beyond +1 ft"
        );
        assert_eq!(
            c(-3.0, -4.0, -2.0).change(1e-9, 0.05, 1.0),
            Change::Perceptible,
            "CI beyond −1 ft"
        );
        assert_eq!(
            c(3.0, 2.0, 4.0).change(0.2, 0.05, 1.0),
            Change::Undecided,
            "the test does not reject"
        );
        assert_eq!(
            c(0.1, -0.5, 0.9).change(1e-9, 0.05, 1.0),
            Change::NotPerceptible,
            "CI inside ±1 ft, even if significant"
        );
        assert_eq!(
            c(0.8, 0.5, 1.5).change(1e-9, 0.05, 1.0),
            Change::Undecided,
            "CI straddles the band's edge"
        );
    }

    #[test]
    fn undecided_at_the_band_edge_or_for_too_few_seeds() {
        let at = |median: f64| Paired {
            n: 10,
            a_lower: 0,
            a_higher: 10,
            median,
            low: median - 0.5,
            high: median + 0.5,
            p: 0.01,
        };
        assert_eq!(
            at(0.99).undecided_reason(1.0),
            "at the band's edge: the median 0.01 bands from the edge",
            "chapter V's K4"
        );
        assert_eq!(
            at(-1.04).undecided_reason(1.0),
            "at the band's edge: the median 0.04 bands from the edge"
        );
        assert_eq!(
            at(1.3).undecided_reason(1.0),
            "too few seeds: the median 0.30 bands from the edge"
        );
        assert_eq!(
            at(0.5).undecided_reason(2.0),
            "too few seeds: the median 0.75 bands from the edge"
        );
    }

    #[test]
    fn the_edge_test_by_hand() {
        // 10 seeds, differences 1.1 … 2.0 against a band of 1: all 10 beyond, p = 2⁻¹⁰.
        let a: Vec<f64> = (1..=10).map(|k| 1.0 + 0.1 * k as f64).collect();
        let zero = vec![0.0; 10];
        assert_relative_eq!(edge_test(&a, &zero, 1.0), 0.5f64.powi(10), max_relative = 1e-12);
        // The same below zero, against −1.
        let neg: Vec<f64> = a.iter().map(|x| -x).collect();
        assert_relative_eq!(edge_test(&neg, &zero, 1.0), 0.5f64.powi(10), max_relative = 1e-12);
        // Half beyond, half short: nothing to reject.
        let half: Vec<f64> = (0..10).map(|k| if k < 5 { 0.5 } else { 1.5 }).collect();
        assert_eq!(edge_test(&half, &zero, 1.0), 1.0);
        // 8 beyond, 2 short: P(X ≥ 8), X ~ Bin(10, ½) = 56/1024.
        let most: Vec<f64> = (0..10).map(|k| if k < 2 { 0.5 } else { 1.5 }).collect();
        assert_relative_eq!(edge_test(&most, &zero, 1.0), 56.0 / 1024.0, max_relative = 1e-12);
    }
}
