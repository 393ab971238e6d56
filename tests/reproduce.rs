//! `sans reproduce`: every Appendix A figure and CLAIMS.md with a verdict per claim, the same
//! on every run.

mod common;

#[test]
fn reproduce_writes_every_figure_and_a_verdict_per_claim() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("reproduce");
    let run = || {
        let o = common::sans().args(["reproduce", "--seeds", "0..19", "--out", out.to_str().unwrap()]).output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        (std::fs::read_to_string(out.join("CLAIMS.md")).unwrap(), String::from_utf8_lossy(&o.stdout).lines().count())
    };
    let (claims, printed) = run();
    for k in 1..=40 {
        let svg = std::fs::read_to_string(out.join(format!("A-{k}.svg"))).unwrap_or_else(|_| panic!("A-{k}.svg"));
        assert!(svg.contains(&format!("Figure A-{k}:")), "A-{k} carries its caption");
    }
    let rows: Vec<&str> = claims.lines().filter(|l| l.starts_with("| ") && l.chars().nth(2).is_some_and(|c| c.is_ascii_digit())).collect();
    assert!(printed > 0);
    assert_eq!(rows.len(), printed, "one row per claim the command printed");
    for row in &rows {
        assert!(["**confirmed**", "**refuted**", "**mixed**"].iter().any(|v| row.contains(v)), "a verdict: {row}");
    }
    assert!(claims.contains("over 20 seeds"), "noise claims say how many draws");
    // Every threshold a rule names is in the THRESHOLDS table with its source.
    for t in &sans_oracle::claims::THRESHOLDS {
        assert!(claims.contains(&format!("| {} | {} | {} |", t.word, t.value, t.source)), "{}", t.word);
    }
    assert!(rows.iter().filter(|r| r.contains("THRESHOLDS")).count() > 0);
    // Each verdict's inputs: every noise-free figure the evidence quotes as `A-N [e1, e2, …]`
    // lists that figure's surfacing errors, recomputed here from its caption's run.
    let mut quoted = 0;
    for fig in sans_oracle::reproduce::FIGURES.iter().filter(|f| !f.noise) {
        let mission = sans_oracle::reproduce::mission(fig.current_east, false, 0).unwrap();
        let (errors, _) = sans_oracle::reproduce::surfacing_errors(fig.implementation, &fig.gains(), &mission).unwrap();
        let expected = format!("{} [{}]", fig.id, errors.iter().map(|e| format!("{e:.1}")).collect::<Vec<_>>().join(", "));
        let mentions = claims.matches(&format!("{} [", fig.id)).count();
        assert_eq!(claims.matches(&expected).count(), mentions, "{}: every quotation is `{expected}`", fig.id);
        quoted += mentions;
    }
    assert!(quoted > 0, "the evidence quotes the figures' errors");
    // The paired verdict says, for each comparison, how many seeds went which way.
    assert!(claims.contains("Paired over the seeds (sign test, 95 % CI of the median difference 0.1 − K, Holm over the 16 comparisons)") && claims.contains("/20, median difference"));
    // Chapter V's question: one row per noise level, each saying whether K3 and K4 matter.
    let five = claims.split("## Chapter V's question").nth(1).expect("the chapter V section");
    assert!(five.contains("20 seeds per level"));
    for (level, ..) in sans_oracle::chapter_five::LEVELS {
        let row = five.lines().find(|l| l.starts_with(&format!("| {level} |"))).unwrap_or_else(|| panic!("no row for {level}"));
        let cells: Vec<&str> = row.trim_end_matches(" |").split(" | ").collect();
        assert_eq!(cells.len(), 7, "{row}");
        assert!(["no", "**yes**", "undecided"].contains(&cells[4]) && ["no", "**yes**", "undecided"].contains(&cells[6]), "{row}");
        assert!(five.contains(&format!("- {level}: K3 = ")), "the paired comparisons of {level}");
    }
    assert_eq!(run().0, claims, "deterministic for a seed range");
    let o = common::sans().args(["reproduce", "--seeds", "5..1", "--out", out.to_str().unwrap()]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(out.join("CLAIMS.md")).unwrap(), claims, "a refused run leaves the last output");
}
