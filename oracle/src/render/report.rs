//! The pages of `sans check`'s report folder, each self-contained (inline SVG, no script, no
//! network): `index.html`, which a reviewer decides from — the provenance header, the verdict
//! table first, the navigation statistics, the contents — and a page per fixture with its
//! plots.

use std::fmt::Write as _;
use std::path::Path;

use crate::judge::check::FixtureResult;
use crate::judge::compare::{time_text, Outcome, PairResult};
use crate::render::tables::decimal;
use crate::studies::unseen::OutsideCase;

/// Escapes text for HTML.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

pub const STYLE: &str = "body{font-family:sans-serif;margin:2em;max-width:1300px}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:2px 8px;text-align:right;font-variant-numeric:tabular-nums}th{background:#eee}td.l{text-align:left}td.id,td code{white-space:nowrap}.agree,.stopped,.split{color:#064}.fail{color:#b00;font-weight:bold}summary{cursor:pointer;margin:.3em 0}p.summary{font-size:1.15em}pre{background:#f6f6f6;padding:.5em;white-space:pre-wrap}figure{margin:1em 0}figcaption{max-width:1200px;color:#333}svg{width:100%;max-width:1200px;height:auto;border:1px solid #ddd}";

/// An SVG file's text as it goes inline into a page: from its `<svg` tag on (no XML prolog).
pub fn inline_svg(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |i| &svg[i..])
}

/// The report's pages, each `(file name, HTML)`: `index.html` (the provenance header, the
/// verdicts, the navigation statistics and the contents) and one page per fixture with its
/// plots, so that each page stays the size of one fixture however many there are. `header`
/// is the provenance text of `check.txt`; plots are read from `plots`.
pub fn pages(
    results: &[FixtureResult],
    unseen: &[OutsideCase],
    header: &str,
    plots: Option<&Path>,
) -> Vec<(String, String)> {
    let mut out = vec![("index.html".to_string(), index_html(results, unseen, header))];
    for r in results {
        out.push((fixture_page(&r.name), fixture_html(r, header, plots)));
    }
    out
}

/// The file name of a fixture's page (fixture names are plain: letters, digits, `-_.`).
pub fn fixture_page(name: &str) -> String {
    format!("fixture-{name}.html")
}

fn head(title: &str, header: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body>\n<h1>{}</h1>\n<pre>{}</pre>\n",
        escape(title),
        escape(title),
        escape(header.trim_end())
    )
}

/// The index: the verdicts first, the navigation statistics, then a page per fixture.
pub fn index_html(results: &[FixtureResult], unseen: &[OutsideCase], header: &str) -> String {
    let mut html = head("sans check", header);
    html += &verdicts(results);
    html += &unseen_verdicts(unseen);
    html += &controls(results);
    html += &ids(results);
    html += &statistics(results);
    html += "<h2>Fixtures</h2>\n<p>Each fixture's plots are on its own page.</p>\n<ul>\n";
    for r in results {
        let disagree = r
            .pairs
            .iter()
            .chain(r.gain_sets.iter().flat_map(|g| &g.pairs))
            .filter(|p| p.disagrees())
            .count();
        let _ = writeln!(
            html,
            "<li><a href=\"{}\">{}</a>: errors against {}; {disagree} disagree</li>",
            escape(&fixture_page(&r.name)),
            escape(&r.name),
            escape(&r.truth.source.describe())
        );
    }
    html + "</ul>\n</body></html>\n"
}

/// A fixture's page: what its errors are measured against, then its plots.
fn fixture_html(r: &FixtureResult, header: &str, plots: Option<&Path>) -> String {
    let mut html = head(&format!("sans check: {}", r.name), header);
    let _ = write!(
        html,
        "<p><a href=\"index.html\">← the verdicts and statistics</a></p>\n<h2 id=\"{0}\">{0}</h2>\n<p>errors against {1}</p>\n",
        escape(&r.name),
        escape(&r.truth.source.describe())
    );
    if let Some(dir) = plots {
        html += &figures(dir, r);
    }
    html += &control_list(r);
    html + "</body></html>\n"
}

const VERDICT_HEAD: &str = "<table><tr><th>fixture</th><th>a</th><th>b</th><th>verdict</th><th>rows compared</th><th>max |Δpos| (ft)</th><th>worst/tol</th><th>first divergence / note</th></tr>\n";

/// A one-line count first, then the pairs under each fixture's defaults, then each fixture's
/// gain sets folded (`<details>`, open when one of them disagrees), then the controls.
fn verdicts(results: &[FixtureResult]) -> String {
    let all: Vec<&PairResult> = results.iter().flat_map(|r| r.all_pairs().map(|p| p.1)).collect();
    let failing = all.iter().filter(|p| p.disagrees()).count();
    let controls: usize = results.iter().map(|r| r.all_controls().count()).sum();
    let passed: usize = results.iter().map(|r| r.controls_passed().count()).sum();
    let rejected: usize = results
        .iter()
        .flat_map(|r| r.all_controls())
        .filter(|c| c.1.standing == crate::judge::negative::Standing::Rejected)
        .count();
    let nowhere = crate::judge::check::never_rejected(results).len();
    let ok = |good: bool| if good { "agree" } else { "fail" };
    let mut t = format!(
        "<h2>Verdicts</h2>\n<p class=summary><span class={}>{} pairs compared, {failing} disagree</span>; <span class={}>negative controls (wrong filters that must be rejected), under the defaults and every gain set: {controls} run, {rejected} rejected, {passed} not rejected, {} not applicable or not detectable here; {nowhere} rejected nowhere</span>.</p>\n",
        ok(failing == 0),
        all.len(),
        ok(passed == 0 && nowhere == 0),
        controls - rejected - passed
    );
    t += "<p><b>worst/tol</b>: the largest |a − b| / tolerance over every row and column; a pair agrees when it is ≤ 1 (TOLERANCES.md). <b>rows</b>: the records compared of the mission's. <b>stopped</b>: both runs stopped at the same record (said where); <b>undecidable</b>: from the record named, the reference's own rounding parts its runs beyond what a comparison can resolve (every row before it compared). Where one side took the other branch of the inclination threshold within rounding, the reference followed it and every later row was compared (said where).</p>\n";
    t += VERDICT_HEAD;
    for r in results {
        for p in &r.pairs {
            t += &verdict_row(&r.name, None, p);
        }
    }
    t += "</table>\n";
    for r in results.iter().filter(|r| !r.gain_sets.is_empty()) {
        t += &gain_set_verdicts(r);
    }
    t
}

/// One fixture's gain sets, folded under a line that says how they went.
fn gain_set_verdicts(r: &FixtureResult) -> String {
    let pairs: Vec<(&str, &PairResult)> = r
        .gain_sets
        .iter()
        .flat_map(|g| g.pairs.iter().map(move |p| (g.set.name.as_str(), p)))
        .collect();
    let failing = pairs.iter().filter(|p| p.1.disagrees()).count();
    let worst = pairs.iter().map(|p| p.1.worst_ratio).fold(0.0, f64::max);
    let mut t = format!(
        "<details{}><summary>{}: {} gain sets, {} pairs, <span class={}>{failing} disagree</span> (largest worst/tol {})</summary>\n{VERDICT_HEAD}",
        if failing > 0 { " open" } else { "" },
        escape(&r.name),
        r.gain_sets.len(),
        pairs.len(),
        if failing == 0 { "agree" } else { "fail" },
        decimal(worst, 3)
    );
    for (set, p) in pairs {
        t += &verdict_row(&r.name, Some(set), p);
    }
    t + "</table></details>\n"
}

fn verdict_row(fixture: &str, set: Option<&str>, p: &PairResult) -> String {
    let set = set.map(|s| format!(" [{}]", escape(s))).unwrap_or_default();
    let label =
        format!("<a href=\"{}\">{}</a>{set}", escape(&fixture_page(fixture)), escape(fixture));
    labelled_row(&label, p)
}

/// The outside implementations on the unseen missions (`check --impl`), folded under a line
/// that says how they went (open where one failed); nothing without them.
fn unseen_verdicts(cases: &[OutsideCase]) -> String {
    if cases.is_empty() {
        return String::new();
    }
    let failing = cases.iter().filter(|c| c.fails()).count();
    let mut t = format!(
        "<h2 id=\"unseen\">Unseen missions</h2>\n<p>Each outside implementation on thesis-scale missions and gains the fixtures do not hold (TOLERANCES.md, \"Unseen missions\"), against the reference it claims; a case fails on a disagreement or on fewer records compared than the mission has.</p>\n<details{}><summary>{} comparisons, <span class={}>{failing} fail</span></summary>\n{}",
        if failing > 0 { " open" } else { "" },
        cases.len(),
        if failing == 0 { "agree" } else { "fail" },
        VERDICT_HEAD.replacen("<th>fixture</th>", "<th>mission [gains]</th>", 1),
    );
    for c in cases {
        let label = format!("unseen-{} [{}]", c.seed, escape(&c.gains));
        t += &labelled_row(&label, &c.result);
    }
    t + "</table></details>\n"
}

/// A verdict's row under its label (HTML, escaped by the caller).
fn labelled_row(label: &str, p: &PairResult) -> String {
    let class = if p.disagrees() { "fail" } else { p.outcome.verdict() };
    let verdict = if p.disagrees() {
        p.outcome.verdict().to_uppercase()
    } else {
        p.outcome.verdict().to_string()
    };
    // The coverage in words where it is not every record plainly.
    let mut note = p.outcome.detail();
    if p.rows < p.records || !p.followed.is_empty() {
        note += &format!("{}{}", if note.is_empty() { "" } else { "; " }, p.coverage());
    }
    format!(
        "<tr><td class=l>{0}</td><td class=\"l id\">{1}</td><td class=\"l id\">{2}</td><td class={class}>{3}</td><td>{4}/{5}</td><td>{6:.3e}</td><td>{7}</td><td class=l>{8}</td></tr>\n",
        label,
        escape(&p.a),
        escape(&p.b),
        escape(&verdict),
        p.rows,
        p.records,
        p.max_position,
        decimal(p.worst_ratio, 3),
        escape(&note)
    )
}

/// Every negative control one by one: the kinds first (what each wrong filter does, how often
/// it was run and rejected), then each fixture's runs folded, open where one was not rejected.
fn controls(results: &[FixtureResult]) -> String {
    use crate::judge::negative::{Standing, CONTROLS};
    let mut t = String::from("<h2 id=\"controls\">Negative controls</h2>\n<p>Each is a wrong filter, the reference with one deliberate error, compared with each port as the port's twin would be; the gate fails if one is not rejected where its error shows.</p>\n<table><tr><th>control</th><th class=l>what it does wrong</th><th>run</th><th>rejected</th></tr>\n");
    for c in CONTROLS {
        let runs: Vec<_> =
            results.iter().flat_map(|r| r.all_controls()).filter(|x| x.1.control == c).collect();
        let rejected = runs.iter().filter(|x| x.1.standing == Standing::Rejected).count();
        let _ = writeln!(t, "<tr><td class=l><code>{}</code></td><td class=l>{}</td><td>{}</td><td>{rejected}</td></tr>", c.name(), escape(c.describe()), runs.len());
    }
    t += "</table>\n<ul>\n";
    for r in results {
        let passed = r.controls_passed().count();
        let _ = writeln!(t, "<li><a href=\"{}#controls\">{}</a>: {} controls run, <span class={}>{passed} not rejected</span> (each listed on the fixture's page)</li>", escape(&fixture_page(&r.name)), escape(&r.name), r.all_controls().count(), if passed == 0 { "agree" } else { "fail" });
    }
    t + "</ul>\n"
}

/// A fixture's negative controls one by one: under which gains, against which port, its
/// standing, and where it was rejected or why it could not be.
fn control_list(r: &FixtureResult) -> String {
    use crate::judge::negative::Standing;
    let mut t = format!("<h2 id=\"controls\">Negative controls</h2>\n<p>{} run (what each does wrong: <a href=\"index.html#controls\">the verdicts page</a>).</p>\n<table><tr><th>gain set</th><th>port</th><th>control</th><th>standing</th><th class=l>rejected at / why not</th><th>worst/tol</th></tr>\n", r.all_controls().count());
    for (set, c) in r.all_controls() {
        let why = match (&c.standing, &c.result.outcome) {
            (Standing::Rejected, Outcome::Diverged(d)) => {
                format!("record {} (t = {}), {}", d.row, time_text(d.time), d.column)
            }
            (Standing::Rejected | Standing::NotRejected, outcome) => outcome.detail(),
            (other, _) => other.reason(),
        };
        let class = if c.standing == Standing::NotRejected { "fail" } else { "agree" };
        let _ = writeln!(t, "<tr><td class=l>{}</td><td class=l>{}</td><td class=l><code>{}</code></td><td class={class}>{}</td><td class=l>{}</td><td>{}</td></tr>", escape(set.unwrap_or("defaults")), escape(&c.port), c.control.name(), c.standing.word(), escape(&why), decimal(c.result.worst_ratio, 3));
    }
    t + "</table>\n"
}

/// What each implementation id on the page is.
fn ids(results: &[FixtureResult]) -> String {
    let mut seen: Vec<&str> = vec![];
    for p in results.iter().flat_map(|r| r.all_pairs().map(|p| p.1)) {
        for id in [p.a.as_str(), p.b.as_str()] {
            if !seen.contains(&id) {
                seen.push(id);
            }
        }
    }
    let mut t = String::from("<h2 id=\"ids\">The implementations</h2>\n<table><tr><th>id</th><th class=l>what it is</th></tr>\n");
    for id in seen {
        let summary = crate::registry::entry(id)
            .map(|e| e.summary.clone())
            .unwrap_or_else(|_| "declared outside the suite (implementations.toml)".into());
        let _ = writeln!(
            t,
            "<tr><td class=l><code>{}</code></td><td class=l>{}</td></tr>",
            escape(id),
            escape(&summary)
        );
    }
    t + "</table>\n"
}

fn statistics(results: &[FixtureResult]) -> String {
    let opt = |v: Option<f64>| v.map(|v| decimal(v, 2)).unwrap_or_else(|| "–".into());
    let mut t = String::from("<h2>Navigation error (ft)</h2>\n<p>RMS, max, CEP50 (the median error radius) and R95 (the radius 95 % of the records fall within) of one run over time, across its submerged records (below the fix depth of 0.25 ft, the thesis's; in a mission that never dives, every record outside a period of GPS fixes): statistics of one trajectory, whose records are serially correlated, not of independent trials; then the error just before each period of GPS fixes (the thesis's yardstick), at its time.</p>\n<table><tr><th>fixture</th><th>implementation</th><th>RMS</th><th>max</th><th>CEP50</th><th>R95</th><th class=l>before each surfacing (t s: error)</th></tr>\n");
    for r in results {
        for (id, _, m) in &r.runs {
            let before: Vec<String> = m
                .before_fix_periods
                .iter()
                .map(|(t, e)| format!("{t:.0}: {}", decimal(*e, 2)))
                .collect();
            let _ = writeln!(
                t,
                "<tr><td class=l>{}</td><td class=l>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=l>{}</td></tr>",
                escape(&r.name),
                escape(id),
                decimal(m.rms, 2),
                decimal(m.max, 2),
                opt(m.cep50),
                opt(m.cep95),
                escape(&before.join("; "))
            );
        }
    }
    t + "</table>\n"
}

/// The fixture's SVG plots, inline.
fn figures(dir: &Path, r: &FixtureResult) -> String {
    let name = r.name.as_str();
    // Its own plots by name, not by prefix: a fixture `a` must not show `a-b`'s.
    let mut files: Vec<_> =
        crate::render::check_plots::plot_files(r).into_iter().map(|f| dir.join(f)).collect();
    files.sort();
    let mut html = String::new();
    for f in files {
        let Ok(svg) = std::fs::read_to_string(&f) else { continue };
        let body = inline_svg(&svg);
        let file = f.file_name().unwrap_or_default().to_string_lossy().into_owned();
        let _ = writeln!(
            html,
            "<figure>{body}<figcaption>{} <small>({})</small></figcaption></figure>",
            caption(&file, name),
            escape(&file)
        );
    }
    html
}

/// What a plot of `check` shows and what to look for, from its file name (`NAME-KIND.svg`).
fn caption(file: &str, name: &str) -> String {
    let kind =
        file.strip_prefix(&format!("{name}-")).and_then(|k| k.strip_suffix(".svg")).unwrap_or(file);
    match kind {
        "error" => "Navigation error against the fixture's truth over time, one line per implementation; shaded: the periods of GPS fixes. Look at the height just before each shaded band: the thesis's yardstick.".into(),
        "depth" => "The mission's depth over time (its input: the true depth of a simulated mission, the recording's own for a trial); shaded: the periods of GPS fixes.".into(),
        "roll" => "The mission's roll over time (its input, as the depth): where it is steep the filters' inclination paths (L8, C8) may act.".into(),
        "divergence" => "Each must-agree pair's largest difference per record (solid) and its tolerance (dashed, the same colour), log scale. A solid line above its dashed twin is a disagreement; a pair whose two runs are identical draws no solid line.".into(),
        k if k.starts_with("track-") => format!("{}'s estimated track (north against east, equal scales) over the true track; square: the start, arrows: the direction; circles: the first GPS fix of each period. The estimate should close on the truth at each circle; the note under the legend says whether the dashed track lies on its solid twin.", escape(&k["track-".len()..])),
        _ => escape(kind),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fixtures_page_shows_its_own_plots_not_those_of_a_name_it_prefixes() {
        let (_, r) = crate::judge::check::tests::checked();
        let dir = tempfile::tempdir().unwrap();
        let svg = |text: &str| {
            format!("<svg xmlns=\"http://www.w3.org/2000/svg\"><text>{text}</text></svg>")
        };
        std::fs::write(dir.path().join(format!("{}-error.svg", r.name)), svg("own")).unwrap();
        std::fs::write(dir.path().join(format!("{}-x-error.svg", r.name)), svg("other")).unwrap();
        let html = figures(dir.path(), &r);
        assert!(
            html.contains("<text>own</text>") && !html.contains("<text>other</text>"),
            "{html}"
        );
    }

    #[test]
    fn every_plot_kind_has_a_caption_that_says_what_it_shows() {
        for kind in ["error", "depth", "roll", "divergence", "track-lisp-new"] {
            let c = caption(&format!("fx-{kind}.svg"), "fx");
            assert!(c.len() > 30 && !c.contains(".svg"), "{kind}: {c}");
        }
        assert!(caption("fx-track-cpp-old.svg", "fx").starts_with("cpp-old's estimated track"));
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
    }
}
