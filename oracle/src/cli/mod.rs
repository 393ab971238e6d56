//! The `sans` command line: the arguments (`args`), each command a short function calling
//! the library (`run_commands`, `checking`, `studies`), the text tables in `render::tables`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Parser;

use crate::implementations::RunOptions;
use crate::io::gains::GainOverrides;
use crate::io::io_plan::IoPlan;
use crate::io::manifest::{Currents, Manifest, Noise, Units};
use crate::io::mission::read_mission;
use crate::io::segments::{read_trajectory, thesis_trajectory};
use crate::io::simulate::{sim_lisp, Current, ThesisNoise};
use crate::io::states::write_states;
use crate::judge::negative::lookup;

use crate::render::tables::*;

mod args;
mod checking;
mod run_commands;
mod studies;
#[cfg(test)]
mod tests;

pub use args::*;
use checking::*;
use run_commands::*;
pub use run_commands::{implementation_id, write_states_file};
use studies::*;

/// Exit code of a verdict against: a disagreement, a run that stopped, a wrong filter not
/// rejected.
pub const EXIT_DISAGREE: i32 = 1;
/// Exit code of bad input (a file, a flag, a value) or an output that could not be written:
/// the error names what and where; nothing was written.
pub const EXIT_BAD_INPUT: i32 = 2;

/// Runs the command line; returns the process exit code: 0, [`EXIT_DISAGREE`] or
/// [`EXIT_BAD_INPUT`].
pub fn main() -> i32 {
    crate::io::cleanup::install();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return e.exit_code();
        }
    };
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            EXIT_BAD_INPUT
        }
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<i32> {
    if let Some(seconds) = cli.exec_timeout {
        crate::implementations::outside::set_timeout(seconds).context("--exec-timeout")?;
    }
    io_plan(&cli).check()?;
    if let Some(path) = &cli.implementations {
        crate::registry::declare_outside(path).context("--implementations")?;
    }
    match cli.command {
        Command::Simulate(args) => simulate(args),
        Command::Run(args) => run(args),
        Command::Compare(args) => compare(args),
        Command::Check(args) => check(args),
        Command::Ladder(args) => ladder(args),
        Command::Fixture(FixtureCommand::Add(args)) => fixture_add(args),
        Command::Sweep(args) => sweep(args),
        Command::Reproduce(args) => reproduce(args),
        Command::Tune(args) => tune(args),
        Command::Review(args) => review(args),
        Command::Clean(args) => clean(args),
    }
}

/// Every path the command reads or writes, as its flags name them (README, "Failure
/// rules"): checked before any work; `tests/it/cli.rs` walks the command tree against it.
pub fn io_plan(cli: &Cli) -> IoPlan {
    use crate::io::atomic::Replaces;
    use crate::io::io_plan::Role::{InputFolder, OutputFolder};
    let mut plan = IoPlan::new();
    let ids: Vec<&String> = match &cli.command {
        Command::Run(a) => vec![&a.implementation],
        Command::Compare(a) => a.impls.iter().collect(),
        Command::Check(a) => a.outside.iter().collect(),
        Command::Sweep(a) => a.impls.iter().collect(),
        Command::Tune(a) => vec![&a.implementation],
        _ => vec![],
    };
    let default_declarations = Path::new(crate::implementations::outside::DEFAULT_FILE);
    match &cli.implementations {
        Some(path) => plan = plan.input("--implementations", path),
        // Read where an outside id is named: it is an input then too.
        None if ids.iter().any(|id| id.starts_with(crate::implementations::outside::PREFIX)) => plan = plan.input("--implementations", default_declarations),
        None => {}
    }
    let optional = |plan: IoPlan, flag: &str, path: &Option<PathBuf>, output: bool| match path {
        Some(p) if output => plan.output(flag, p),
        Some(p) => plan.input(flag, p),
        None => plan,
    };
    match &cli.command {
        Command::Simulate(a) => {
            let plan = optional(optional(plan, "--trajectory", &a.trajectory, false), "--noise-model", &a.noise_model, false);
            let plan = optional(plan.output("--out", &a.out), "--manifest", &a.manifest, true);
            let truth = a.manifest.as_ref().filter(|_| a.generator == GeneratorArg::SimRef).map(|m| m.with_file_name("truth.csv"));
            optional(plan, "the truth file (beside --manifest)", &truth, true)
        }
        Command::Run(a) => optional(optional(plan.input("--mission", &a.mission).output("--out", &a.out), "--estimate", &a.estimate, true), "--script", &a.script, true),
        Command::Compare(a) => plan.input("--mission", &a.mission),
        Command::Ladder(a) => plan.input("--mission", &a.mission),
        Command::Check(a) => plan.with("--fixtures", &a.fixtures, InputFolder).with("--report", &a.report, OutputFolder(Replaces::Made("check"))),
        Command::Fixture(FixtureCommand::Add(a)) => {
            let plan = a.sources.iter().fold(plan.input("--mapping", &a.mapping), |plan, s| plan.input("SOURCES", s));
            plan.with("--fixtures", &a.fixtures.join("recorded").join(&a.name), OutputFolder(Replaces::Fixture { force: a.force }))
        }
        Command::Sweep(SweepArgs { merge: Some(SweepCommand::Merge { parts, out }), .. }) => parts.iter().fold(plan, |plan, p| plan.input("PARTS", p)).output("--out", out),
        Command::Sweep(a) => {
            let plan = a.fixture.iter().flat_map(|f| fixture_files(f)).fold(plan, |plan, f| plan.input("--fixture", &f));
            optional(optional(optional(plan, "--noise-model", &a.noise_model, false), "--trajectory", &a.trajectory, false), "--out", &a.out, true)
        }
        Command::Reproduce(a) => plan.with("--out", &a.out, OutputFolder(Replaces::Made("reproduce"))),
        Command::Tune(a) => optional(optional(optional(plan, "--noise-model", &a.noise_model, false), "--trajectory", &a.trajectory, false), "--out", &a.out, true),
        Command::Review(a) => plan.with("--snapshots", &a.snapshots, InputFolder).with("--out", &a.out, OutputFolder(Replaces::Made("review"))),
        Command::Clean(a) => a.folders.iter().fold(plan, |plan, f| plan.with("FOLDERS", f, InputFolder)),
    }
}

/// A fixture's manifest and the files it names (mission, truth): what reading it reads. An
/// unreadable manifest is only itself here; reading it fails later, naming why.
fn fixture_files(manifest_path: &Path) -> Vec<PathBuf> {
    let mut files = vec![manifest_path.to_path_buf()];
    if let Ok(manifest) = Manifest::read(manifest_path) {
        files.extend(manifest.mission_path(manifest_path).ok());
        files.extend(manifest.truth.as_ref().map(|t| manifest_path.with_file_name(t)));
    }
    files
}

/// The width to wrap text output to: `COLUMNS` when set, else the terminal's, else 100.
fn terminal_width() -> usize {
    if let Some(columns) = std::env::var("COLUMNS").ok().and_then(|c| c.parse().ok()) {
        return columns;
    }
    console::Term::stdout().size_checked().map(|(_, columns)| columns as usize).unwrap_or(100)
}
