//! The rules on synthetic results, each by hand.

use super::noisy::*;
use super::*;
use approx::assert_relative_eq;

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
        "7 of 7 beyond the band: p = 2⁻⁷ at its edge, not below 0.05 after Holm over 8"
    );
    let numbers = &tenth_best(&study(0.1, 30), 30).parts[2];
    assert_eq!(numbers.verdict, "refuted", "25 → 20 is not about 50 → 20: {}", numbers.evidence);
    assert!(tenth_best(&study(0.1, 30), 30).parts[0].evidence.contains(
        "lisp-new s1 0.1 vs 0: 0.1 lower on 30/30, median difference -5.0 ft [-5.0, -5.0]"
    ));
    assert_eq!(stabilized(&study(0.1, 9), 9).verdict(), "confirmed", "25 and 12.5 ft at 0.2 … 0.8");
    // One draw shows 0.1 best wherever every seed has it lower: every seed here.
    let best_draw = tenth_best(&study(0.1, 30), 30).draw.unwrap();
    assert!(
        best_draw.starts_with("One draw, as the thesis had: 0.1 the lowest of the five K at both surfacings on `lisp-new` 30 of 30 (100.0 %), `cpp-new` 30 of 30 (100.0 %)"),
        "{best_draw}"
    );
    assert!(
        best_draw.contains(
            "all four of its numbers (about 50 → 20 ft, 30 → 10 ft) on `lisp-new` 0 of 30"
        ),
        "25 ft at K = 0 is not about 50: {best_draw}"
    );
    let visible = tenth_visible(&study(0.1, 30), 30);
    assert!(
        visible.draw.clone().unwrap().contains("`cpp-new` 30 of 30"),
        "5 and 2.5 ft below at every seed"
    );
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
                let v: Vec<f64> =
                    (0..30).map(|seed| first + step_ft * i as f64 + 0.01 * seed as f64).collect();
                s.push(((id, *k), [v.clone(), v.iter().map(|x| x / 2.5).collect()]));
            }
        }
        s
    };
    assert_eq!(stabilized(&study(0.0, 25.0), 30).verdict(), "confirmed", "flat at 25 and 10 ft");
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
    assert!(
        e.contains(
            "lisp-new s1 0.2 vs 0.4: 0.2 lower on 30/30, median difference -4.0 ft [-4.0, -4.0]"
        ) && e.contains("perceptible"),
        "{e}"
    );
}

fn part(label: &'static str, verdict: &'static str) -> Part {
    Part::new(label, verdict, String::new(), "")
}

#[test]
fn a_sentence_is_counted_once_its_verdict_its_counted_parts() {
    let claim =
        |parts: Vec<Part>| Claim { quote: "q", section: "IV.B", figures: "", parts, draw: None };
    let whole = claim(vec![part("", "mixed")]);
    assert_eq!((whole.verdict(), whole.sub_verdicts()), ("mixed", String::new()));
    let split = claim(vec![part("reading 1", "refuted"), part("reading 2", "confirmed")]);
    assert_eq!(split.verdict(), "split");
    assert_eq!(split.sub_verdicts(), "reading 1: refuted; reading 2: confirmed");
    let mut excluded = part("reading 1", "refuted");
    excluded.excluded = Some("the text says otherwise");
    let one_counted = claim(vec![part("reading 2", "confirmed"), excluded]);
    assert_eq!(one_counted.verdict(), "confirmed", "an excluded reading does not split it");
    assert_eq!(one_counted.sub_verdicts(), "reading 2: confirmed; reading 1: refuted, not counted");
    let agreeing = claim(vec![part("new variant", "refuted"), part("original variant", "refuted")]);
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
    assert_eq!(float_precision_premise(&e).verdict, "refuted", "one pair 10 ft apart, the rest 0");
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
    assert!(noise_deteriorates(&Errors(&runs), &study(20.0), 30).is_err(), "no noise-free twin");
}

#[test]
fn the_band_share_a_comparison_survives() {
    let comparison = |low: f64, high: f64, scale: f64| Comparison {
        label: "x".into(),
        a: "a".into(),
        paired: Paired {
            n: 200,
            a_lower: 0,
            a_higher: 200,
            median: (low + high) / 2.0,
            low,
            high,
            p: 1e-9,
        },
        adjusted: 1e-9,
        edge_adjusted: 1e-9,
        band: perceptible_band(scale, 0.0),
        scale,
    };
    // Claim 11's headline: +3.4 ft [3.0, 3.8] at a 29-ft median: beyond the band up to 10 %.
    assert_relative_eq!(comparison(3.0, 3.8, 29.0).robust_share(), 3.0 / 29.0);
    // cpp-new s2 0.2 → 0.4: [2.12, 3.00] at 11.3 ft, up to 19 %.
    assert_relative_eq!(comparison(2.12, 3.0, 11.3).robust_share(), 2.12 / 11.3);
    assert_eq!(comparison(-0.2, 3.0, 20.0).robust_share(), 0.0, "the CI reaches 0");
    assert_eq!(comparison(0.8, 0.9, 5.0).robust_share(), 0.0, "under the 1-ft floor");
    assert_relative_eq!(comparison(-4.0, -2.0, 20.0).robust_share(), 0.1); // below zero alike
    let text = texts(&[comparison(3.0, 3.8, 29.0), comparison(2.12, 3.0, 11.3)]);
    assert!(text.ends_with("up to a share of x 10 %, x 19 %; the most robust is x"), "{text}");
}
