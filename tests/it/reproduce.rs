//! `sans reproduce`: every Appendix A figure and CLAIMS.md with a verdict per claim, the same
//! on every run.

use crate::common;

use sans_oracle::studies::appendix_a::FIGURES;

/// Every figure `reproduce` draws: the mission's four (A-1 … A-4) and each captioned run.
fn figure_ids() -> Vec<String> {
    let mission = (1..=4).map(|k| format!("A-{k}"));
    mission
        .chain(FIGURES.iter().map(|f| f.id.to_string()))
        .collect()
}

/// A sentence's verdicts: its parts', or "split" where they differ.
const VERDICTS: [&str; 4] = ["confirmed", "refuted", "mixed", "split"];

#[test]
fn reproduce_writes_every_figure_and_a_verdict_per_claim() {
    let shared = common::reproduced();
    assert_eq!(shared.code, Some(0), "{}", shared.stderr);
    let out = &shared.out;
    let claims = std::fs::read_to_string(out.join("CLAIMS.md")).unwrap();
    // A line per sentence, numbered; its parts beneath it, indented.
    let printed = shared
        .stdout
        .lines()
        .filter(|l| {
            let t = l.trim_start();
            t.split_once(". ")
                .is_some_and(|(n, _)| n.parse::<usize>().is_ok())
        })
        .count();
    for id in figure_ids() {
        let svg = std::fs::read_to_string(out.join(format!("{id}.svg")))
            .unwrap_or_else(|_| panic!("{id}.svg"));
        assert!(
            svg.contains(&format!("Figure {id}:")),
            "{id} carries its caption"
        );
    }
    let rows: Vec<&str> = claims
        .lines()
        .filter(|l| l.starts_with("| ") && l.chars().nth(2).is_some_and(|c| c.is_ascii_digit()))
        .collect();
    assert!(printed > 0);
    assert_eq!(rows.len(), printed, "one row per claim the command printed");
    for row in &rows {
        assert!(
            VERDICTS.iter().any(|v| row.contains(&format!("**{v}**"))),
            "a verdict: {row}"
        );
    }
    // One row per sentence: no quote twice.
    let quotes: std::collections::BTreeSet<&str> = rows
        .iter()
        .map(|r| r.split(" | ").nth(1).unwrap())
        .collect();
    assert_eq!(quotes.len(), rows.len(), "a sentence in one row only");
    // The tally counts the sentences, as many as the rows.
    assert!(
        claims.contains(&format!("{} sentences: ", rows.len())),
        "the tally counts sentences"
    );
    assert!(
        claims.contains("over 20 seeds"),
        "noise claims say how many draws"
    );
    // Every threshold a rule names is in the THRESHOLDS table with its source.
    for t in &sans_oracle::studies::claims::THRESHOLDS {
        assert!(
            claims.contains(&format!("| {} | {} | {} |", t.word, t.value, t.source)),
            "{}",
            t.word
        );
    }
    // Each part of a sentence states its verdict, rule and evidence; rules cite THRESHOLDS.
    let parts: Vec<&str> = claims
        .lines()
        .filter(|l| l.starts_with("- ") && l.contains("*Rule:*"))
        .collect();
    assert!(parts.len() >= rows.len(), "a part at least per sentence");
    for part in &parts {
        assert!(
            part.contains("*Evidence:*")
                && VERDICTS
                    .iter()
                    .chain(&["not judged"])
                    .any(|v| part.contains(&format!("**{v}**"))),
            "{part}"
        );
    }
    assert!(parts.iter().any(|r| r.contains("THRESHOLDS")));
    // Each verdict's inputs: every noise-free figure the evidence quotes as `A-N [e1, e2, …]`
    // lists that figure's surfacing errors, recomputed here from its caption's run.
    let mut quoted = 0;
    for fig in sans_oracle::studies::appendix_a::FIGURES
        .iter()
        .filter(|f| !f.noise)
    {
        let mission =
            sans_oracle::studies::appendix_a::mission(fig.current_east, false, 0).unwrap();
        let (errors, _) = sans_oracle::studies::appendix_a::surfacing_errors(
            fig.implementation,
            &fig.gains(),
            &mission,
        )
        .unwrap();
        let expected = format!(
            "{} [{}]",
            fig.id,
            errors
                .iter()
                .map(|e| format!("{e:.1}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let mentions = claims.matches(&format!("{} [", fig.id)).count();
        assert_eq!(
            claims.matches(&expected).count(),
            mentions,
            "{}: every quotation is `{expected}`",
            fig.id
        );
        quoted += mentions;
    }
    assert!(quoted > 0, "the evidence quotes the figures' errors");
    // The paired verdict says, for each comparison, how many seeds went which way.
    assert!(claims.contains("paired over 20 seeds (95 % CI of the median difference 0.1 − K against its band, Holm over the 8 comparisons)") && claims.contains("/20, median difference"));
    // Chapter V's question: one row per noise level, each saying whether K3 and K4 matter.
    let five = claims
        .split("## Chapter V's question")
        .nth(1)
        .expect("the chapter V section");
    assert!(five.contains("20 seeds per level"));
    let chosen = sans_oracle::studies::chapter_five::selection_seeds(20);
    assert!(
        five.contains(&format!(
            "chosen on the first {chosen} seeds and every number below is measured on the other {}",
            20 - chosen
        )),
        "the best gain set is held out from its test"
    );
    for (level, ..) in sans_oracle::studies::chapter_five::LEVELS {
        let row = five
            .lines()
            .find(|l| l.starts_with(&format!("| {level} |")))
            .unwrap_or_else(|| panic!("no row for {level}"));
        let cells: Vec<&str> = row.trim_end_matches(" |").split(" | ").collect();
        assert_eq!(cells.len(), 7, "{row}");
        assert!(
            ["no", "**yes**", "undecided"].contains(&cells[4])
                && ["no", "**yes**", "undecided"].contains(&cells[6]),
            "{row}"
        );
        assert!(
            five.contains(&format!("- {level}: K3 = ")),
            "the paired comparisons of {level}"
        );
    }
    // The page: a section per claim with its verdict, the figures it cites drawn or linked.
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    for (k, row) in rows.iter().enumerate() {
        let verdict = VERDICTS
            .into_iter()
            .find(|v| row.contains(&format!("**{v}**")))
            .unwrap();
        assert!(
            page.contains(&format!(
                "<h2 id=\"claim-{}\">Claim {} <span class=v>{verdict}</span></h2>",
                k + 1,
                k + 1
            )),
            "claim {} on the page",
            k + 1
        );
    }
    for port in sans_oracle::studies::appendix_a::NOISY_PORTS {
        assert!(
            page.contains(&format!("<small>(surfacing-{port}.svg)</small>")),
            "the noisy claims' box plots for {port}"
        );
    }
    // Twice on a few seeds (more than the threads), into a folder of this test's own: the
    // same claims.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("reproduce");
    let claims_of = |seeds: &str| {
        let o = common::sans()
            .args([
                "reproduce",
                "--seeds",
                seeds,
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        std::fs::read_to_string(out.join("CLAIMS.md")).unwrap()
    };
    let claims = claims_of("0..3");
    assert_eq!(claims_of("0..3"), claims, "deterministic for a seed range");
    let o = common::sans()
        .args([
            "reproduce",
            "--seeds",
            "5..1",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(
        std::fs::read_to_string(out.join("CLAIMS.md")).unwrap(),
        claims,
        "a refused run leaves the last output"
    );
}

/// A browser on this machine: `SANS_CHROMIUM`, or `chromium`, `chromium-browser`,
/// `google-chrome` on the PATH.
fn browser() -> Option<std::path::PathBuf> {
    if let Some(p) = std::env::var_os("SANS_CHROMIUM") {
        return Some(p.into());
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |d| d.join(name)))
        .find(|p| p.is_file())
}

/// Every text of every inline SVG as the browser draws it: font size × the SVG's rendered
/// scale; the smallest, and how many there were, posted to the frame holding the page.
const MEASURE: &str = "<script>addEventListener('load',()=>{let min=1e9,n=0;for(const s of document.querySelectorAll('svg')){const k=s.getBoundingClientRect().width/s.viewBox.baseVal.width;for(const t of s.querySelectorAll('text')){min=Math.min(min,parseFloat(t.getAttribute('font-size'))*k);n++}}parent.postMessage(min.toFixed(2)+' '+n,'*')})</script>";

/// The holder: each page in a 1400 × 1000 frame (the window the pages are read in); each
/// page's measurement written into the DOM that `--dump-dom` prints, as `data-measured-K`.
const HOLDER: &str = "<script>addEventListener('message',e=>{const k=[...document.querySelectorAll('iframe')].findIndex(f=>f.contentWindow===e.source);document.body.setAttribute('data-measured-'+k,e.data)})</script>";

/// The smallest rendered SVG text on each of `pages` read 1400 px wide, and how many texts:
/// the pages in frames of one browser (a browser's start is most of the cost).
fn smallest_texts(chromium: &std::path::Path, pages: &[std::path::PathBuf]) -> Vec<(f64, usize)> {
    // The probes beside the browser's profile, not in the (shared) pages' folders: the pages
    // are self-contained, their plots inline.
    let work = tempfile::tempdir().unwrap();
    let mut frames = String::new();
    for (k, page) in pages.iter().enumerate() {
        let html = std::fs::read_to_string(page)
            .unwrap()
            .replace("</body>", &format!("{MEASURE}</body>"));
        let probe = work.path().join(format!("page-{k}.html"));
        std::fs::write(&probe, html).unwrap();
        frames += &format!(
            "<iframe src=\"file://{}\" width=1400 height=1000></iframe>",
            probe.display()
        );
    }
    let holder = work.path().join("holder.html");
    std::fs::write(
        &holder,
        format!("<html><body style=margin:0>{HOLDER}{frames}</body></html>"),
    )
    .unwrap();
    let mut child = std::process::Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=1400,1000",
            "--virtual-time-budget=5000",
            "--dump-dom",
        ])
        .arg(format!(
            "--user-data-dir={}",
            work.path().join("profile").display()
        ))
        .arg(format!("file://{}", holder.display()))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut out = String::new();
    std::io::Read::read_to_string(child.stdout.as_mut().unwrap(), &mut out).unwrap();
    child.wait().unwrap();
    (0..pages.len())
        .map(|k| {
            let measured = out
                .split(&format!("data-measured-{k}=\""))
                .nth(1)
                .and_then(|r| r.split('"').next())
                .unwrap_or_else(|| {
                    panic!(
                        "{} did not measure itself: {}",
                        pages[k].display(),
                        &out[..out.len().min(500)]
                    )
                });
            let (min, n) = measured.split_once(' ').unwrap();
            (min.parse().unwrap(), n.parse().unwrap())
        })
        .collect()
}

#[test]
fn the_pages_read_at_their_size_in_a_browser() {
    let Some(chromium) = browser() else {
        return common::skip_or_fail_in_ci(
            "no Chromium on this machine (set SANS_CHROMIUM or install chromium; .ci/run does)",
        );
    };
    let (reproduce, report) = (common::reproduced(), common::checked());
    for shared in [reproduce, report] {
        assert_eq!(shared.code, Some(0), "{}", shared.stderr);
    }
    let (reproduce, report) = (&reproduce.out, &report.out);
    // Every page: reproduce's, check's index (verdicts and statistics, no plots) and each
    // fixture's (its plots); the size limit is a page's, however many fixtures there are.
    let mut pages = vec![reproduce.join("index.html"), report.join("index.html")];
    let mut fixture_pages: Vec<std::path::PathBuf> = std::fs::read_dir(report)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("fixture-")
        })
        .collect();
    fixture_pages.sort();
    assert!(!fixture_pages.is_empty(), "a page per fixture");
    pages.extend(fixture_pages);
    for (page, (smallest, texts)) in pages.iter().zip(smallest_texts(&chromium, &pages)) {
        let bytes = std::fs::metadata(page).unwrap().len();
        assert!(
            bytes < 3_000_000,
            "{}: {bytes} bytes, over 3 MB",
            page.display()
        );
        eprintln!(
            "{}: {bytes} bytes, {texts} SVG texts, the smallest drawn at {smallest} px",
            page.display()
        );
        let plotted = *page != report.join("index.html");
        assert!(
            !plotted || texts > 100,
            "{}: the page has its plots inline",
            page.display()
        );
        assert!(
            smallest >= 11.0,
            "{}: a label drawn at {smallest} px (under 11 px)",
            page.display()
        );
    }
    let page = std::fs::read_to_string(reproduce.join("index.html")).unwrap();
    page_reads_as_text(&page);
    for id in figure_ids() {
        let noisy = FIGURES.iter().any(|f| f.id == id && f.noise);
        let file = if noisy {
            format!("{id}-seeds.svg")
        } else {
            format!("{id}.svg")
        };
        assert_eq!(
            page.matches(&format!("<small>({file})</small>")).count(),
            1,
            "{id} drawn once on the page"
        );
    }
}

/// The page's text outside its tags and inline SVGs.
fn visible_text(page: &str) -> String {
    let mut text = String::new();
    let mut rest = page;
    while let Some(at) = rest.find('<') {
        text += &rest[..at];
        rest = &rest[at..];
        let end = if rest.starts_with("<svg") {
            rest.find("</svg>").map(|k| k + 6)
        } else {
            rest.find('>').map(|k| k + 1)
        };
        rest = &rest[end.unwrap_or(rest.len())..];
        text.push('\n');
    }
    text + rest
}

/// No Markdown left raw, no heading straight after another, no filler lines; every sentence
/// whose verdict rests on paired comparisons over the seeds draws them.
fn page_reads_as_text(page: &str) {
    let text = visible_text(page);
    for raw in ["---|", "**", "| --"] {
        assert!(!text.contains(raw), "raw Markdown `{raw}` on the page");
    }
    let stars = text.lines().find(|l| {
        let t = l.trim();
        t.len() > 2 && t.starts_with('*') && t[1..].contains('*')
    });
    assert!(stars.is_none(), "raw *emphasis*: {stars:?}");
    assert!(!text.contains("shown above"), "filler lines");
    let tags: Vec<&str> = page
        .split('<')
        .filter(|t| !t.starts_with('/') && !t.trim().is_empty())
        .map(|t| t.split([' ', '>']).next().unwrap())
        .collect();
    assert!(
        !tags
            .windows(2)
            .any(|w| w[0].starts_with('h') && w[0] == w[1] && w[0].len() == 2),
        "two headings of a level in a row"
    );
    for (number, section) in page.split("<h2 id=\"claim-").enumerate().skip(1) {
        let section = section.split("<h2").next().unwrap();
        // Every paired comparison's evidence gives its median difference; no noise-free one does.
        let noisy = section.contains("median difference");
        // A noise-free sentence that cites figures draws their surfacing errors.
        let figures = section
            .split("<b>Figures:</b>")
            .nth(1)
            .unwrap()
            .split("</p>")
            .next()
            .unwrap();
        if !noisy && figures.contains("A-") {
            assert!(
                section.contains(&format!("dots-claim-{number}.svg")),
                "claim {number}: a dot plot of what it judges"
            );
        }
        assert_eq!(
            section.contains("<b>The thesis's draw.</b> One draw, as the thesis had:"),
            noisy,
            "claim {number}: how often one draw shows what the thesis saw, where the seeds decide"
        );
        assert_eq!(
            section.contains(&format!("forest-claim-{number}.svg")),
            noisy,
            "claim {number}: a forest plot exactly where the verdict rests on paired comparisons"
        );
    }
}
