//! The text tables the commands print: compare's pairs, check's verdicts and navigation
//! statistics, the ladder, wrapped to a width.

use crate::io::gains::GainOverrides;

/// `compare`'s table, each pair's tolerance line, and why each disagreement is (or is not)
/// explained.
pub fn compare_text(
    results: &[crate::judge::compare::PairResult],
    gains: &GainOverrides,
) -> String {
    use crate::judge::compare::Outcome;
    let w = results.iter().flat_map(|r| [r.a.len(), r.b.len()]).max().unwrap_or(0).max(16);
    let mut out = format!(
        "{:<w$} {:<w$} {:<10} {:>6} {:>12} {:>12} {:>10}\n",
        "a", "b", "verdict", "rows", "max |Δpos|", "rms |Δpos|", "worst/tol"
    );
    let mut details = String::new();
    for r in results {
        let must = crate::registry::must_agree(&r.a, &r.b);
        let verdict = r.outcome.label(must.is_some());
        out += &format!(
            "{:<w$} {:<w$} {:<10} {:>6} {:>12.3e} {:>12.3e} {:>10.3}\n  {}\n",
            r.a,
            r.b,
            verdict,
            r.rows,
            r.max_position,
            r.rms_position,
            r.worst_ratio,
            r.largest_tolerance
        );
        out += &format!("  {}\n", crate::judge::compare::tolerance_note(r));
        if let Some(steps) = &r.steps {
            out += &format!("  {}\n", steps.note());
        }
        out += &format!("  coverage: {}\n", r.coverage());
        if let Outcome::BothStopped { .. } | Outcome::Undecidable { .. } = &r.outcome {
            out += &format!("  {}\n", r.outcome.detail());
        }
        if !r.disagrees() {
            continue;
        }
        details +=
            &format!("\n{} vs {} ({}):\n  {}\n", r.a, r.b, r.class.describe(), r.outcome.detail());
        let known = crate::judge::ladder::known_differences(&r.a, &r.b, gains);
        if r.a.contains('!') || r.b.contains('!') {
            details +=
                "  a negative control (a deliberately wrong filter): rejected, as it must be\n";
        } else if must.is_some() {
            details += "  this pair must agree: the disagreement is NOT explained\n";
        } else if known.is_empty() {
            details += "  no known difference explains it\n";
        } else {
            details += "  expected; known differences:\n";
            for k in known {
                details += &format!("    - {k}\n");
            }
        }
    }
    out + &details
}

/// The verdict of every pair and of the negative controls, and how many failed.
pub fn verdict_table(
    results: &[crate::judge::check::FixtureResult],
    width: usize,
) -> anyhow::Result<(String, usize)> {
    let label = |r: &crate::judge::check::FixtureResult, set: Option<&str>| {
        set.map_or_else(|| r.name.clone(), |set| format!("{} [{set}]", r.name))
    };
    let rows: Vec<_> = results
        .iter()
        .flat_map(|r| r.all_pairs().map(move |(set, p)| (label(r, set), p)))
        .collect();
    let (mut table, failures) = pair_lines("fixture", &rows, width);
    let pairs: usize = results.iter().map(|r| r.all_pairs().count()).sum();
    anyhow::ensure!(pairs > 0, "nothing was compared");
    let sets: usize = results.iter().map(|r| r.gain_sets.len()).sum();
    table += &wrapped("worst/tol: the largest |a − b| / tolerance over every row and column (agreement is ≤ 1; TOLERANCES.md)", width);
    table += &format!(
        "\n{} fixtures ({} gain sets besides the defaults), {} pairs compared, {} disagree\n",
        results.len(),
        sets,
        pairs,
        failures
    );
    let (controls, other_failures) = controls_summary(results, width);
    table += &controls;
    Ok((table, failures + other_failures))
}

/// One line per comparison (its label first, under the heading `first`), each with its first
/// divergence, and how many disagree.
fn pair_lines(
    first: &str,
    rows: &[(String, &crate::judge::compare::PairResult)],
    width: usize,
) -> (String, usize) {
    let w = |f: &dyn Fn(&(String, &crate::judge::compare::PairResult)) -> usize, min: usize| {
        rows.iter().map(f).max().unwrap_or(0).max(min)
    };
    let (wf, wa, wb) = (
        w(&|r| r.0.chars().count(), first.chars().count()),
        w(&|r| r.1.a.len(), 1),
        w(&|r| r.1.b.len(), 1),
    );
    let columns = |f: &str, a: &str, b: &str, verdict: &str, rows: &str, max: &str, worst: &str| {
        format!("{f:<wf$} {a:<wa$} {b:<wb$} {verdict:<9} {rows:>6} {max:>14} {worst:>9}")
    };
    let mut table = with_tail(
        &columns(first, "a", "b", "verdict", "rows", "max |Δpos| ft", "worst/tol"),
        "first divergence",
        width,
    );
    let mut failures = 0;
    for (fixture, p) in rows {
        let verdict = p.outcome.label(true);
        failures += p.disagrees() as usize;
        let line = columns(
            fixture,
            &p.a,
            &p.b,
            &verdict,
            &p.rows.to_string(),
            &format!("{:.3e}", p.max_position),
            &decimal(p.worst_ratio, 3),
        );
        table += &with_tail(&line, &p.outcome.detail(), width);
    }
    (table, failures)
}

/// The outside implementations on the unseen missions (`sans check --impl`): a line per case
/// and a summary; how many cases fail (a disagreement, or fewer records compared than the
/// mission has).
pub fn unseen_table(
    cases: &[crate::studies::unseen::OutsideCase],
    width: usize,
) -> (String, usize) {
    if cases.is_empty() {
        return (String::new(), 0);
    }
    let rows: Vec<_> = cases.iter().map(|c| (format!("unseen-{}", c.seed), &c.result)).collect();
    let (mut table, _) = pair_lines("mission", &rows, width);
    let failing = cases.iter().filter(|c| c.fails()).count();
    let seeds = cases.iter().map(|c| c.seed).max().unwrap_or(0) + 1;
    table += "\n";
    table += &wrapped(&format!(
        "unseen missions (seeds 0–{} of `studies::unseen`: thesis-scale missions, K1…K4 over [0, 1] with its corners; TOLERANCES.md, \"Unseen missions\"): {} comparisons of outside implementations, {} fail (a disagreement, or fewer records compared than the mission has)",
        seeds - 1,
        cases.len(),
        failing
    ), width);
    (table, failing)
}

/// The negative controls' line — how many were run (under the defaults and every gain set)
/// and where they stand — every control not rejected, every (port, control) rejected nowhere,
/// and every comparison covering less than its fixture expects; and how many of those
/// failures there are.
fn controls_summary(
    results: &[crate::judge::check::FixtureResult],
    width: usize,
) -> (String, usize) {
    use crate::judge::negative::Standing;
    let label =
        |name: &str, set: Option<&str>| set.map_or(name.to_string(), |s| format!("{name} [{s}]"));
    let all: Vec<_> = results
        .iter()
        .flat_map(|r| r.all_controls().map(move |(set, c)| (label(&r.name, set), c)))
        .collect();
    let count = |f: &dyn Fn(&Standing) -> bool| all.iter().filter(|c| f(&c.1.standing)).count();
    let mut out = wrapped(&format!(
        "negative controls (wrong filters that must be rejected), under the defaults and every gain set: {} run, {} rejected, {} not applicable, {} not detectable here, {} NOT REJECTED",
        all.len(),
        count(&|s| *s == Standing::Rejected),
        count(&|s| matches!(s, Standing::NotApplicable(_))),
        count(&|s| matches!(s, Standing::NotDetectable { .. })),
        count(&|s| *s == Standing::NotRejected),
    ), width);
    let mut failures = 0;
    for (at, c) in &all {
        if c.standing != Standing::Rejected {
            out += &format!(
                "  {}: {at} {} {}{}\n",
                c.standing.word(),
                c.port,
                c.control.name(),
                match c.standing.reason() {
                    r if r.is_empty() => r,
                    r => format!(": {r}"),
                }
            );
            failures += (c.standing == Standing::NotRejected) as usize;
        }
    }
    for (port, control) in crate::judge::check::never_rejected(results) {
        let line = format!(
            "REJECTED NOWHERE: {port} {} (no fixture and gain set shows the gate sees this error)",
            control.name()
        );
        out += &indented(&line, width);
        failures += 1;
    }
    for r in results {
        for (set, p) in r.short_coverage() {
            let line = format!("COVERAGE: {} {} vs {}: {} (the fixture expects {:.0} %; its manifest's `coverage` says how much)", label(&r.name, set), p.a, p.b, p.coverage(), 100.0 * r.expected_coverage);
            out += &indented(&line, width);
            failures += 1;
        }
    }
    (out, failures)
}

/// Each run's navigation error against its fixture's truth.
pub fn navigation_table(results: &[crate::judge::check::FixtureResult], width: usize) -> String {
    let opt = |v: Option<f64>| v.map(|v| decimal(v, 3)).unwrap_or_else(|| "–".into());
    let columns = format!(
        "navigation error (ft)   {:>8} {:>8} {:>8} {:>8} {:>8}",
        "rms", "max", "CEP50", "R95", "before"
    );
    let mut nav = "\n".to_string()
        + &with_tail(&columns, "(RMS, max, CEP50 and R95 of the run over time, across its submerged records: below 0.25 ft, or outside the fix periods where the mission never dives; mean just before each surfacing)", width);
    for r in results {
        nav += &wrapped(&format!("{}: against {}", r.name, r.truth.source.describe()), width);
        for (id, _, m) in &r.runs {
            let before: Vec<f64> = m.before_fix_periods.iter().map(|p| p.1).collect();
            let mean =
                (!before.is_empty()).then(|| before.iter().sum::<f64>() / before.len() as f64);
            nav += &format!(
                "  {:<20} {:>8} {:>8} {:>8} {:>8} {:>8}\n",
                id,
                decimal(m.rms, 3),
                decimal(m.max, 3),
                opt(m.cep50),
                opt(m.cep95),
                opt(mean)
            );
        }
    }
    nav
}

/// The ladder as a table: one row per rung, its verdict after the columns when the line fits
/// in `width`, else wrapped on the lines below.
pub fn ladder_text(report: &crate::render::json::LadderReport, width: usize) -> String {
    let w = report.rungs.iter().map(|r| r.label.chars().count()).max().unwrap_or(0).max(4);
    let mut out = format!(
        "{:<w$} {:>11} {:>11} {:>8} {:>7}\n",
        "rung", "max |Δpos|", "rms |Δpos|", "at t", "outcome"
    );
    out += format!("{:<w$} {:>11} {:>11} {:>8}", "", "ft", "ft", "s").trim_end();
    out += "\n";
    for rung in &report.rungs {
        let columns = match &rung.comparison {
            None => format!("{:<w$} {:>11} {:>11} {:>8} {:>7}", rung.label, "", "", "", ""),
            Some(c) => format!(
                "{:<w$} {:>11.3e} {:>11.3e} {:>8.1} {:>7}",
                rung.label,
                c.max_position_ft,
                c.rms_position_ft,
                rung.at_time_s,
                // The JSON's word: within the tolerance, explained by the rung's switch, or not.
                rung.outcome
            ),
        };
        out += &with_tail(&columns, &rung.verdict, width);
    }
    out
}

/// `columns` then `tail` on one line if it fits in `width`, else `tail` wrapped below,
/// indented.
pub fn with_tail(columns: &str, tail: &str, width: usize) -> String {
    if tail.is_empty() {
        return format!("{}\n", columns.trim_end());
    }
    let line = format!("{columns}  {tail}");
    if line.chars().count() <= width {
        return line + "\n";
    }
    let options =
        textwrap::Options::new(width.max(20)).initial_indent("    ").subsequent_indent("    ");
    format!("{}\n{}\n", columns.trim_end(), textwrap::fill(tail, options))
}

/// A paragraph wrapped to `width`, continuation lines indented.
pub fn wrapped(text: &str, width: usize) -> String {
    if text.chars().count() <= width {
        return format!("{text}\n");
    }
    textwrap::fill(text, textwrap::Options::new(width.max(20)).subsequent_indent("    ")) + "\n"
}

/// `text` as an item under a line: indented two spaces, wrapped to `width`, its continuation
/// lines four.
fn indented(text: &str, width: usize) -> String {
    if text.chars().count() + 2 <= width {
        return format!("  {text}\n");
    }
    let options =
        textwrap::Options::new(width.max(20)).initial_indent("  ").subsequent_indent("    ");
    textwrap::fill(text, options) + "\n"
}

/// `v` with `places` decimals, or as a power of ten beyond 10⁹ (a run that blew up must not
/// print a 300-digit number).
pub fn decimal(v: f64, places: usize) -> String {
    if v.abs() >= 1e9 {
        format!("{v:.places$e}")
    } else {
        format!("{v:.places$}")
    }
}

#[cfg(test)]
mod decimal_tests {
    #[test]
    fn a_number_beyond_a_billion_is_a_power_of_ten() {
        assert_eq!(super::decimal(12.3456, 3), "12.346");
        assert_eq!(super::decimal(-999_999_999.0, 2), "-999999999.00");
        assert_eq!(super::decimal(1e300, 3), "1.000e300");
        assert_eq!(super::decimal(-2.5e9, 2), "-2.50e9");
        assert_eq!(super::decimal(f64::INFINITY, 3), "inf");
    }
}
