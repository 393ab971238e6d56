//! `compare`, `check`, `ladder` and `fixture add`.

use super::*;
use crate::io::atomic::{Replaces, StagedDir};
use crate::io::{atomic, bounded, manifest};
use crate::judge::{check, compare, ladder};
use crate::render::{check_plots, json, report, tables};
use crate::{recorded, registry};

pub(super) fn compare(args: CompareArgs) -> anyhow::Result<i32> {
    let gains = GainOverrides::parse(&args.gains)?;
    let mission = read_mission(&args.mission)?;
    anyhow::ensure!(args.impls.len() >= 2, "--impls: expected at least two implementations");
    let mut runs = vec![];
    for id in &args.impls {
        let implementation = lookup(id)?;
        let run = implementation.run(&mission, &gains, RunOptions::default())?;
        runs.push((implementation.id(), run));
    }
    let mut results = vec![];
    for i in 0..runs.len() {
        for j in i + 1..runs.len() {
            let (a, b) = (&runs[i], &runs[j]);
            let class = registry::class_for(&a.0, &b.0);
            results.push(compare::compare_runs(
                (&a.0, &a.1),
                (&b.0, &b.1),
                class,
                &gains,
                &mission,
            ));
        }
    }
    if args.format == OutputFormat::Json {
        let report = json::CompareReport {
            schema: json::SCHEMA,
            version: env!("CARGO_PKG_VERSION"),
            mission: args.mission.display().to_string(),
            pairs: results.iter().map(json::pair).collect(),
        };
        out!("{}", json::to_text(&report))?;
    } else {
        out!("{}", compare_text(&results, &gains))?;
    }
    Ok(if results.iter().any(|r| r.disagrees()) { EXIT_DISAGREE } else { 0 })
}

pub(super) fn check(args: CheckArgs) -> anyhow::Result<i32> {
    use crate::studies::unseen::{MAX_OUTSIDE_CASES, OUTSIDE_CASES};
    let unseen_cases = args.unseen.unwrap_or(OUTSIDE_CASES);
    anyhow::ensure!(
        unseen_cases <= MAX_OUTSIDE_CASES,
        "--unseen: {unseen_cases} missions is more than {MAX_OUTSIDE_CASES} (each runs every outside implementation once): take fewer"
    );
    anyhow::ensure!(
        args.unseen.is_none() || !args.outside.is_empty(),
        "--unseen: it judges outside implementations on unseen missions, and none is given (--impl exec:NAME)"
    );
    let mut fixtures = manifest::discover_fixtures(&args.fixtures)?;
    anyhow::ensure!(!fixtures.is_empty(), "no fixture.toml under {}", args.fixtures.display());
    if !args.only.is_empty() {
        let names: Vec<&str> = args.only.iter().map(|n| n.trim()).collect();
        for name in &names {
            anyhow::ensure!(
                fixtures.iter().any(|(_, m)| m.name == *name),
                "--fixture: no fixture named `{name}` under {} (found: {})",
                args.fixtures.display(),
                fixtures.iter().map(|(_, m)| m.name.as_str()).collect::<Vec<_>>().join(", ")
            );
        }
        fixtures.retain(|(_, m)| names.contains(&m.name.as_str()));
    }
    // The report is made in a fresh folder that replaces the old one only when complete: no
    // stale plots, and a failure leaves the previous report as it was.
    let staging = StagedDir::new(&args.report, Replaces::Made("check"))?;
    let pairs = check::pairs_to_check(&args.outside)?;
    let results = check_all(&fixtures, &pairs, (!args.no_plots).then(|| staging.path()))?;
    let unseen = crate::studies::unseen::judge_outside(&pairs, unseen_cases)?;
    let (table, failures) = verdict_table(&results, terminal_width())?;
    let (unseen_table, unseen_failures) = tables::unseen_table(&unseen, terminal_width());
    let (unwrapped, _) = verdict_table(&results, usize::MAX)?;
    let (unwrapped_unseen, _) = tables::unseen_table(&unseen, usize::MAX);
    let nav = navigation_table(&results, terminal_width());
    let json = json::to_text(&json::check_report(&results, &unseen));
    if args.format == OutputFormat::Json {
        out!("{json}")?;
    } else {
        out!("{table}{unseen_table}{nav}")?;
    }
    atomic::write_bytes(&staging.path().join("check.json"), json.as_bytes())?;
    let header = report_header();
    let unwrapped_nav = navigation_table(&results, usize::MAX);
    atomic::write_bytes(
        &staging.path().join("check.txt"),
        format!("{header}{unwrapped}{unwrapped_unseen}{unwrapped_nav}").as_bytes(),
    )?;
    for (file, html) in
        report::pages(&results, &unseen, &header, (!args.no_plots).then(|| staging.path()))
    {
        atomic::write_bytes(&staging.path().join(file), html.as_bytes())?;
    }
    staging.commit()?;
    eprintln!("report: {}", args.report.display());
    Ok(if failures + unseen_failures == 0 { 0 } else { EXIT_DISAGREE })
}

/// Every fixture checked, with its plots written into `plots` when given.
pub(super) fn check_all(
    fixtures: &[(PathBuf, Manifest)],
    pairs: &[check::Pair],
    plots: Option<&Path>,
) -> anyhow::Result<Vec<check::FixtureResult>> {
    let bar = indicatif::ProgressBar::new(fixtures.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}")
            .expect("a valid template"),
    );
    let results = check::check_each(fixtures, pairs, &|result, mission| {
        if let Some(dir) = plots {
            check_plots::write_plots(result, mission, dir)?;
        }
        bar.set_message(result.name.clone());
        bar.inc(1);
        Ok(())
    });
    bar.finish_and_clear();
    results
}

/// What made the report: the suite's version, its git commit when known, the date, the
/// command and the gains every implementation ran with.
pub(super) fn report_header() -> String {
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown (not a git checkout)".into());
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let date = chrono::DateTime::from_timestamp(now, 0)
        .map(|d| d.format("%Y-%m-%d %H:%M:%S UTC").to_string())
        .unwrap_or_default();
    let command: Vec<String> = std::env::args().collect();
    let (c, d) = (
        sans_reference::Gains::<f64>::defaults(sans_reference::Profile::Lisp),
        &sans_port::toetypes::K1,
    );
    format!(
        "sans {} · commit {commit} · {date}\ncommand: {}\ngains: each implementation's own defaults — LISP and reference K1 {} K2 {} K3 {} K4 {} Kb {} (*filter-parameter-list*); C++ K1 {d} K2 {} K3 {} K4 {} (toetypes.h)\n\n",
        env!("CARGO_PKG_VERSION"),
        command.join(" "),
        c.k1, c.k2, c.k3, c.k4, c.kb,
        sans_port::toetypes::K2, sans_port::toetypes::K3, sans_port::toetypes::K4
    )
}

pub(super) fn ladder(args: LadderArgs) -> anyhow::Result<i32> {
    let variant = match args.variant {
        VariantArg::New => sans_reference::Variant::New,
        VariantArg::Old => sans_reference::Variant::Original,
    };
    let gains = GainOverrides::parse(&args.gains)?;
    let mission = read_mission(&args.mission)?;
    let rungs = ladder::ladder(&mission, &gains, variant)?;
    let report = json::ladder_report(
        &args.mission,
        &value_name(&args.variant),
        &args.gains,
        &rungs,
        &mission,
    );
    match args.format {
        OutputFormat::Json => out!("{}", json::to_text(&report))?,
        OutputFormat::Text => out!("{}", ladder_text(&report, terminal_width()))?,
    }
    Ok(if report.unexplained == 0 { 0 } else { EXIT_DISAGREE })
}

pub(super) fn fixture_add(args: FixtureAddArgs) -> anyhow::Result<i32> {
    if args.name.is_empty()
        || !args.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
        || args.name.starts_with('.')
    {
        bail!("--name: `{}` must be a plain folder name (letters, digits, -, _, .)", args.name);
    }
    // A source is read twice (its data, then its SHA-256 for the manifest): a FIFO or a
    // device cannot give the same bytes again.
    for source in &args.sources {
        let regular = std::fs::metadata(source).map(|m| m.is_file());
        anyhow::ensure!(
            regular.as_ref().map_or(true, |r| *r),
            "{}: not a regular file (a FIFO or a device): a recording's source is read twice, for its data and for its SHA-256 in the manifest; copy it to a file first",
            source.display()
        );
    }
    let dir = args.fixtures.join("recorded").join(&args.name);
    let mapping_text = bounded::read_to_string(&args.mapping, bounded::SMALL)?;
    let imported = recorded::import(&args.name, &mapping_text, &args.mapping, &args.sources)?;
    recorded::write_fixture(&dir, &imported, args.force)?;
    for line in &imported.preflight {
        eprintln!("preflight: {line}");
    }
    for warning in &imported.warnings {
        eprintln!("warning: {warning}");
    }
    eprintln!(
        "sans fixture add: {} records, {} GPS fixes, {} truth samples -> {}",
        imported.mission.records.len(),
        imported.mission.records.iter().filter(|r| r.gps_fix()).count(),
        imported.truth.len(),
        dir.display()
    );
    Ok(0)
}
