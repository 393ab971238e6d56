//! `index.html` of `sans reproduce`: one self-contained page (inline SVG, no script, no
//! network) with every claim of chapter IV — its quote, verdict, rule and evidence — and the
//! figures it cites inline beneath it; the noisy figures (A-31 … A-40) as distributions over
//! the seeds, not seed 0. Each figure is drawn once, where it is first cited; later citations
//! link to it.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

use crate::render::plots::ForestRow;
use crate::render::report::{escape, STYLE};
use crate::studies::appendix_a::{Claim, FIGURES, NOISY_PORTS};

/// Measures everything (`studies::reproduce::run`) and writes the figures, CLAIMS.md and
/// index.html into `dir` (a fresh folder swapped in as a whole).
pub fn write(
    dir: &Path,
    seeds: &[u64],
    progress: &indicatif::ProgressBar,
) -> anyhow::Result<Vec<Claim>> {
    let staging =
        crate::io::atomic::StagedDir::new(dir, crate::io::atomic::Replaces::Made("reproduce"))?;
    let r = crate::studies::reproduce::run(seeds, progress)?;
    crate::render::appendix_figures::mission_figures(staging.path())?;
    for (fig, m, run, _) in &r.figures {
        crate::render::appendix_figures::track_figure(staging.path(), fig, m, run)?;
    }
    crate::render::appendix_figures::distribution_figures(
        staging.path(),
        &r.noisy,
        &r.bands,
        seeds.len(),
    )?;
    for (k, c) in r.claims.iter().enumerate() {
        forest_figure(staging.path(), k + 1, c)?;
        dot_figure(staging.path(), k + 1, c, &r.figures)?;
    }
    crate::io::atomic::write_bytes(
        &staging.path().join("CLAIMS.md"),
        crate::studies::reproduce::claims_markdown(&r, seeds).as_bytes(),
    )?;
    let five = crate::studies::chapter_five::markdown(&r.five, seeds.len());
    let page = index_html(&r.claims, seeds, &five, staging.path())?;
    crate::io::atomic::write_bytes(&staging.path().join("index.html"), page.as_bytes())?;
    staging.commit()?;
    Ok(r.claims)
}

/// The figure ids a claim's `figures` text cites: every `A-N`, and every id between two joined
/// by " to " or " … " (`A-19 … A-22` is ).
pub fn cited(figures: &str) -> Vec<String> {
    let mut ids: Vec<(usize, usize, u32)> = vec![];
    let bytes = figures.as_bytes();
    let mut i = 0;
    while let Some(at) = figures[i..].find("A-").map(|k| k + i) {
        let digits = figures[at + 2..].bytes().take_while(u8::is_ascii_digit).count();
        if digits > 0 && (at == 0 || !bytes[at - 1].is_ascii_alphanumeric()) {
            ids.push((
                at,
                at + 2 + digits,
                figures[at + 2..at + 2 + digits].parse().expect("digits"),
            ));
        }
        i = at + 2;
    }
    let mut out: Vec<u32> = vec![];
    for (k, &(_, _, n)) in ids.iter().enumerate() {
        let joined = k > 0 && matches!(&figures[ids[k - 1].1..ids[k].0], " to " | " … ");
        if joined {
            let from = ids[k - 1].2 + 1;
            out.extend(from..n);
        }
        out.push(n);
    }
    let mut seen = BTreeSet::new();
    out.into_iter().filter(|n| seen.insert(*n)).map(|n| format!("A-{n}")).collect()
}

/// The forest plot of a sentence whose parts rest on paired comparisons over the seeds
/// (`forest-claim-N.svg`); none for a sentence judged on noise-free runs.
fn forest_figure(dir: &Path, number: usize, c: &Claim) -> anyhow::Result<()> {
    let rows: Vec<ForestRow> = c
        .parts
        .iter()
        .flat_map(|p| &p.paired)
        .map(|i| ForestRow {
            label: &i.label,
            median: i.median,
            low: i.low,
            high: i.high,
            band: i.band,
        })
        .collect();
    if rows.is_empty() {
        return Ok(());
    }
    let title = format!("Claim {number}: each paired difference over the seeds against its band");
    crate::render::plots::forest_plot(
        &dir.join(forest_file(number)),
        &title,
        "median paired difference a − b (ft), 95 % CI",
        &rows,
    )
}

/// The dot plot of a sentence judged on noise-free runs (`dots-claim-N.svg`): every figure it
/// cites, a row each, with the surfacing errors the rule compared.
fn dot_figure(
    dir: &Path,
    number: usize,
    c: &Claim,
    figures: &[(
        crate::studies::appendix_a::Figure,
        crate::io::mission::Mission,
        crate::implementations::Run,
        Vec<f64>,
    )],
) -> anyhow::Result<()> {
    if c.parts.iter().any(|p| !p.paired.is_empty()) {
        return Ok(());
    }
    let rows: Vec<(String, Vec<f64>)> = cited(c.figures)
        .iter()
        .filter_map(|id| figures.iter().find(|f| f.0.id == id))
        .map(|(fig, _, _, errors)| (format!("{} ({})", fig.id, fig.caption()), errors.clone()))
        .collect();
    if rows.is_empty() {
        return Ok(());
    }
    let title = format!("Claim {number}: the surfacing errors it judges, a row per figure");
    let legend = "dots: the error before surfacing 1 (red), 2 (blue), 3 (green)";
    crate::render::plots::dot_plot(
        &dir.join(dots_file(number)),
        &title,
        "error just before the surfacing (ft)",
        &rows,
        legend,
    )
}

fn dots_file(number: usize) -> String {
    format!("dots-claim-{number}.svg")
}

fn forest_file(number: usize) -> String {
    format!("forest-claim-{number}.svg")
}

/// The page. `five` is CLAIMS.md's chapter V section; `dir` holds the figures.
pub fn index_html(
    claims: &[Claim],
    seeds: &[u64],
    five: &str,
    dir: &Path,
) -> anyhow::Result<String> {
    let mut html = format!("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>sans reproduce</title><style>{STYLE}blockquote{{font-style:italic;margin:.5em 2em}}h2 .v,h3 .v{{font-size:.8em;padding:0 .4em;border:1px solid #999}}</style></head><body>\n<h1>Chapter IV's claims, measured</h1>\n");
    let _ = writeln!(
        html,
        "<p>Written by <code>sans reproduce</code> from the literal ports on the thesis's mission, the noise claims over {} seeds ({}…{}). One claim per sentence of chapter IV; a sentence judged apart by reading, variant or surfacing has a part for each, and its verdict is its parts' (<i>split</i> when they differ; a reading the text itself excludes is shown and not counted). The yardstick is the thesis's: the position error just before each period of GPS fixes, against the truth. The same verdicts, with every number, are in <code>CLAIMS.md</code> beside this page.</p>",
        seeds.len(),
        seeds.first().unwrap_or(&0),
        seeds.last().unwrap_or(&0)
    );
    html += &summary(claims);
    let mut drawn = BTreeSet::new();
    for (k, c) in claims.iter().enumerate() {
        html += &claim_section(k + 1, c, dir, &mut drawn)?;
    }
    html += &markdown_html(&crate::studies::claims::thresholds_markdown());
    html += &markdown_html(five);
    html += "<h2 id=\"figures\">The figures no claim cites</h2>\n";
    for id in ["A-1", "A-2", "A-3", "A-4"]
        .into_iter()
        .map(String::from)
        .chain(FIGURES.iter().map(|f| f.id.to_string()))
    {
        if !drawn.contains(&figure_file(&id)) {
            html += &figure(&id, dir, &mut drawn)?;
        }
    }
    Ok(html + "</body></html>\n")
}

/// A quote as a line of a summary: whole when it fits in `width` characters, else cut at a
/// word and ended with "…".
pub fn cut(quote: &str, width: usize) -> String {
    if quote.chars().count() <= width {
        return quote.to_string();
    }
    let head: String = quote.chars().take(width + 1).collect();
    let head = &head[..head.char_indices().last().map_or(0, |(i, _)| i)];
    let whole_word = quote[head.len()..].starts_with(' ');
    let at = if whole_word { head.len() } else { head.rfind(' ').unwrap_or(head.len()) };
    format!("{}…", head[..at].trim_end_matches([',', ';', ':']))
}

fn summary(claims: &[Claim]) -> String {
    let mut t = format!(
        "<p><b>{}</b></p>\n<table><tr><th>#</th><th>claim</th><th>§</th><th>verdict</th></tr>\n",
        crate::studies::claims::tally(claims)
    );
    for (k, c) in claims.iter().enumerate() {
        let subs = c.sub_verdicts();
        let subs = if subs.is_empty() {
            String::new()
        } else {
            format!("<br><small>{}</small>", escape(&subs))
        };
        let _ = writeln!(t, "<tr><td>{0}</td><td class=l><a href=\"#claim-{0}\">{1}</a> <small>{2}</small></td><td>{3}</td><td class=l><b>{4}</b>{subs}</td></tr>", k + 1, inline(&cut(c.quote, 110)), inline(c.figures), c.section, c.verdict());
    }
    t + "</table>\n"
}

fn claim_section(
    number: usize,
    c: &Claim,
    dir: &Path,
    drawn: &mut BTreeSet<String>,
) -> anyhow::Result<String> {
    let mut s = format!(
        "<h2 id=\"claim-{number}\">Claim {number} <span class=v>{}</span></h2>\n<blockquote>“{}” <small>(§ {})</small></blockquote>\n<p><b>Figures:</b> {}</p>\n",
        c.verdict(),
        inline(c.quote),
        c.section,
        inline(c.figures),
    );
    if let Some(draw) = &c.draw {
        let _ = writeln!(s, "<p><b>The thesis's draw.</b> {}.</p>", inline(draw));
    }
    for p in &c.parts {
        if !p.label.is_empty() {
            let _ = writeln!(s, "<h3>{} <span class=v>{}</span></h3>", inline(p.label), p.verdict);
        }
        if let Some(why) = p.excluded {
            let _ = writeln!(s, "<p><b>Not counted:</b> {}.</p>", inline(why));
        }
        let _ = writeln!(s, "<p><b>Rule:</b> {}.</p>\n<details open><summary>Evidence</summary><p>{}.</p></details>", inline(p.rule.trim_end_matches('.')), inline(p.evidence.trim_end_matches('.')));
    }
    if dir.join(forest_file(number)).exists() {
        let svg = std::fs::read_to_string(dir.join(forest_file(number)))?;
        let _ = writeln!(s, "<figure id=\"{}\">{}<figcaption>The paired differences this verdict rests on, one row each: the dot is the median difference over the seeds, the line its 95 % CI; shaded, ± the row's perceptible band; the vertical line is 0. Perceptible: the line lies wholly outside its shading (and the test rejects); not perceptible: wholly inside; undecided: across its edge. <small>({})</small></figcaption></figure>", anchor(&forest_file(number)), crate::render::report::inline_svg(&svg), forest_file(number));
    }
    if dir.join(dots_file(number)).exists() {
        let svg = std::fs::read_to_string(dir.join(dots_file(number)))?;
        let _ = writeln!(s, "<figure id=\"{}\">{}<figcaption>The surfacing errors this verdict judges, one row per figure it cites: each dot the error just before a surfacing, by the figure's own run; the rule compares rows a foot and 10 % apart (THRESHOLDS). <small>({})</small></figcaption></figure>", anchor(&dots_file(number)), crate::render::report::inline_svg(&svg), dots_file(number));
    }
    let ids = cited(c.figures);
    if ids.iter().any(|id| FIGURES.iter().any(|f| f.id == id && f.noise)) {
        for port in NOISY_PORTS {
            s += &figure(&format!("surfacing-{port}"), dir, drawn)?;
        }
    }
    let mut above = vec![];
    for id in ids {
        if drawn.contains(&figure_file(&id)) {
            above.push(format!("<a href=\"#{}\">{id}</a>", anchor(&figure_file(&id))));
        } else {
            s += &figure(&id, dir, drawn)?;
        }
    }
    if !above.is_empty() {
        let _ = writeln!(s, "<p>Also cited, drawn above: {}.</p>", above.join(", "));
    }
    Ok(s)
}

/// The file a figure is drawn in: the noisy ones over the seeds.
fn figure_file(id: &str) -> String {
    let noisy = FIGURES.iter().find(|f| f.id == id).is_some_and(|f| f.noise);
    if noisy {
        format!("{id}-seeds.svg")
    } else {
        format!("{id}.svg")
    }
}

/// One figure inline with its caption (each is drawn once: callers link to it after).
fn figure(id: &str, dir: &Path, drawn: &mut BTreeSet<String>) -> anyhow::Result<String> {
    let file = figure_file(id);
    if !drawn.insert(file.clone()) {
        return Ok(String::new());
    }
    let svg = std::fs::read_to_string(dir.join(&file))
        .map_err(|e| anyhow::anyhow!("{}: {e}", dir.join(&file).display()))?;
    let body = crate::render::report::inline_svg(&svg);
    Ok(format!(
        "<figure id=\"{}\">{body}<figcaption>{} <small>({file})</small></figcaption></figure>\n",
        anchor(&file),
        caption(id)
    ))
}

fn anchor(file: &str) -> String {
    format!("fig-{}", file.trim_end_matches(".svg"))
}

/// What a figure shows and what to look for.
pub fn caption(id: &str) -> String {
    if let Some(port) = id.strip_prefix("surfacing-") {
        return format!("{port}: the error just before the first (s1) and second (s2) surfacing, one box per K1 = K2 over the seeds — box 25–75 %, line the median, whiskers 5–95 %. Compare boxes of the same surfacing: the paired tests in the evidence say which differences the seeds carry.");
    }
    match FIGURES.iter().find(|f| f.id == id) {
        Some(f) if f.noise => format!(
            "Figure {id} ({}) over every seed: the position error against time, median (line) and 5–95 % of the seeds (band); shaded: the periods of GPS fixes. Look at the height just before each shaded period — what the claims judge. The thesis's figure is one draw; <code>{id}.svg</code> beside this page is seed 0.",
            escape(&f.caption())
        ),
        Some(f) => format!("Figure {id}: {}. The true track (black) and the filter's estimate (red), equal scales; the estimate should close on the truth where it surfaces for GPS fixes.", escape(&f.caption())),
        None => match id {
            "A-1" | "A-2" => format!("Figure {id}: the test mission's true track (north against east, equal scales) with the current {} east.", if id == "A-1" { "1.0" } else { "5.0" }),
            "A-3" => "Figure A-3: the mission's depth against time; at 0 ft the vehicle is surfaced and takes GPS fixes.".into(),
            "A-4" => "Figure A-4: the mission's roll attitude against time (rad), as the simulator drives it; every filter run reads it from the same records.".into(),
            _ => escape(id),
        },
    }
}

/// One line of Markdown as HTML: escaped, with `code` and **bold**.
pub fn inline(text: &str) -> String {
    let mut out = String::new();
    for (k, part) in escape(text).split('`').enumerate() {
        out += &if k % 2 == 1 {
            format!("<code>{part}</code>")
        } else {
            part.split("**")
                .enumerate()
                .map(
                    |(j, p)| {
                        if j % 2 == 1 {
                            format!("<b>{}</b>", emphasis(p))
                        } else {
                            emphasis(p)
                        }
                    },
                )
                .collect()
        };
    }
    out
}

/// `*emphasis*` as `<i>`, where the stars pair up.
fn emphasis(text: &str) -> String {
    if text.matches('*').count() < 2 {
        return text.to_string();
    }
    let pieces: Vec<&str> = text.split('*').collect();
    let mut out = String::new();
    for (k, piece) in pieces.iter().enumerate() {
        match (k % 2 == 1, k + 1 < pieces.len()) {
            (true, true) => out += &format!("<i>{piece}</i>"),
            (true, false) => out += &format!("*{piece}"),
            _ => out += piece,
        }
    }
    out
}

/// CLAIMS.md's Markdown as HTML: headings, tables, list items and paragraphs, with `code` and
/// **bold** (all this module's own text needs).
pub fn markdown_html(md: &str) -> String {
    let mut html = String::new();
    let mut table = false;
    for line in md.lines() {
        let is_row = line.starts_with('|');
        if table && !is_row {
            html += "</table>\n";
            table = false;
        }
        if let Some(h) = line.strip_prefix("### ") {
            let _ = writeln!(html, "<h3>{}</h3>", inline(h));
        } else if let Some(h) = line.strip_prefix("## ") {
            let _ = writeln!(html, "<h2>{}</h2>", inline(h));
        } else if is_row {
            if line.trim().chars().all(|ch| matches!(ch, '|' | '-' | ':' | ' ')) {
                continue;
            }
            let cells: Vec<&str> =
                line.trim().trim_matches('|').split(" | ").map(str::trim).collect();
            let tag = if table { "td class=l" } else { "th" };
            html += if table { "" } else { "<table>" };
            table = true;
            let _ = writeln!(
                html,
                "<tr>{}</tr>",
                cells
                    .iter()
                    .map(|c| format!("<{tag}>{}</{}>", inline(c), &tag[..2]))
                    .collect::<String>()
            );
        } else if let Some(item) = line.strip_prefix("- ") {
            let _ = writeln!(html, "<p>• {}</p>", inline(item));
        } else if !line.trim().is_empty() {
            let _ = writeln!(html, "<p>{}</p>", inline(line));
        }
    }
    if table {
        html += "</table>\n";
    }
    html
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cited_figures_expand_ranges() {
        assert_eq!(
            cited("A-19 … A-22 against A-5, A-6, A-7"),
            ["A-19", "A-20", "A-21", "A-22", "A-5", "A-6", "A-7"]
        );
        assert_eq!(
            cited("A-5 to A-7, and each new/original pair with the same gains"),
            ["A-5", "A-6", "A-7"]
        );
        assert_eq!(
            cited("A-8 and A-9 with A-11 and A-12 (and A-13, A-14)"),
            ["A-8", "A-9", "A-11", "A-12", "A-13", "A-14"]
        );
        assert_eq!(cited("A-5 against A-7 (and every LISP/C++ pair)"), ["A-5", "A-7"]);
        assert!(cited("every original-variant figure").is_empty());
        assert_eq!(
            cited("A-5 to A-7 against A-27 to A-30"),
            ["A-5", "A-6", "A-7", "A-27", "A-28", "A-29", "A-30"]
        );
    }

    #[test]
    fn markdown_tables_headings_and_inline_marks() {
        let html = markdown_html(
            "## Title `x`\n\n| a | b |\n|---|---|\n| **yes** | 1 < 2 |\ntext\n- item",
        );
        assert!(html.contains("<h2>Title <code>x</code></h2>"), "{html}");
        assert!(
            html.contains("<tr><th>a</th><th>b</th></tr>")
                && html.contains("<td class=l><b>yes</b></td><td class=l>1 &lt; 2</td>"),
            "{html}"
        );
        assert!(html.contains("</table>\n<p>text</p>") && html.contains("<p>• item</p>"), "{html}");
    }

    #[test]
    fn quotes_are_cut_only_when_they_do_not_fit() {
        assert_eq!(
            cut("Both filter versions return acceptable results.", 90),
            "Both filter versions return acceptable results."
        );
        assert_eq!(cut("At K3 = 0.7, the effect is gone.", 12), "At K3 = 0.7…");
        assert_eq!(cut("one, two three", 6), "one…", "at a word, without its comma");
    }

    #[test]
    fn emphasis_separators_and_third_level_headings() {
        let html = markdown_html(
            "### 4. split\n\n| a | b | c |\n|---|:---:|---|\n| *ours* | 2 * 3 | **x** |",
        );
        assert!(html.contains("<h3>4. split</h3>"), "{html}");
        assert!(!html.contains("---"), "the separator row is not a row: {html}");
        assert!(
            html.contains(
                "<td class=l><i>ours</i></td><td class=l>2 * 3</td><td class=l><b>x</b></td>"
            ),
            "{html}"
        );
    }

    #[test]
    fn every_figure_has_a_caption_that_says_what_to_look_for() {
        for id in ["A-1", "A-2", "A-3", "A-4"]
            .into_iter()
            .map(String::from)
            .chain(FIGURES.iter().map(|f| f.id.to_string()))
            .chain(NOISY_PORTS.iter().map(|p| format!("surfacing-{p}")))
        {
            let c = caption(&id);
            assert!(c.len() > 50, "{id}: {c}");
        }
    }
}
