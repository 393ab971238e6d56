//! The `sans` command line: the arguments (`args`), each command a short function calling
//! the library (`run_commands`, `checking`, `studies`), the text tables in `render::tables`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Parser;

use crate::implementations::{outside, RunOptions};
use crate::io::cleanup;
use crate::io::gains::GainOverrides;
use crate::io::io_plan::IoPlan;
use crate::io::manifest::{Currents, Manifest, Noise, Units};
use crate::io::mission::read_mission;
use crate::io::segments::{read_trajectory, thesis_trajectory};
use crate::io::simulate::{sim_lisp, Current, ThesisNoise};
use crate::io::states::write_states;
use crate::judge::negative::lookup;
use crate::registry;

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
    cleanup::install();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return e.exit_code();
        }
    };
    let outcome = dispatch(cli);
    // What an outside program left running (a `setsid` grandchild) ends with the command.
    cleanup::kill_leftovers();
    match outcome {
        Ok(code) => code,
        // The reader of standard output left (`sans run --out - | head`): end as a program
        // stopped by SIGPIPE does, quietly, 128 + 13.
        Err(e) if broken_pipe(&e) => EXIT_BROKEN_PIPE,
        Err(e) => {
            eprintln!("error: {e:#}");
            EXIT_BAD_INPUT
        }
    }
}

/// `println!` that returns its error instead of panicking: a full disk or a reader that left
/// is the command's failure (exit 2, or quietly 141 for a closed pipe), never a panic.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)
            .map_err(|e| anyhow::Error::new(e).context("cannot write to standard output"))
    }};
}

/// `print!` as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*)
            .map_err(|e| anyhow::Error::new(e).context("cannot write to standard output"))
    }};
}
pub(crate) use {out, outln};

/// The exit code of a command whose standard output's reader left: a shell's for SIGPIPE.
pub const EXIT_BROKEN_PIPE: i32 = 141;

/// Whether `e` is a write into a pipe nobody reads any more.
fn broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The outside implementations' flags in effect: the command's own, else those given before it.
pub fn exec_args(cli: &Cli) -> ExecArgs {
    let own = match &cli.command {
        Command::Run(a) => &a.exec,
        Command::Compare(a) => &a.exec,
        Command::Check(a) => &a.exec,
        Command::Sweep(a) => &a.exec,
        Command::Tune(a) => &a.exec,
        _ => return cli.exec.clone(),
    };
    own.or(&cli.exec)
}

fn dispatch(cli: Cli) -> anyhow::Result<i32> {
    let exec = exec_args(&cli);
    if let Some(seconds) = exec.exec_timeout {
        crate::implementations::outside::set_timeout(seconds).context("--exec-timeout")?;
    }
    io_plan(&cli).check()?;
    if let Some(path) = &exec.implementations {
        registry::declare_outside(path).context("--implementations")?;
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
    command_paths(&cli.command, declarations(cli, IoPlan::new()))
}

/// The outside implementations' declarations: read where an outside id is named, so an input
/// then too.
fn declarations(cli: &Cli, plan: IoPlan) -> IoPlan {
    let ids: Vec<&String> = match &cli.command {
        Command::Run(a) => vec![&a.implementation],
        Command::Compare(a) => a.impls.iter().collect(),
        Command::Check(a) => a.outside.iter().collect(),
        Command::Sweep(a) => a.impls.iter().collect(),
        Command::Tune(a) => vec![&a.implementation],
        _ => vec![],
    };
    match &exec_args(cli).implementations {
        Some(path) => plan.input("--implementations", path),
        None if ids.iter().any(|id| id.starts_with(outside::PREFIX)) => {
            plan.input("--implementations", Path::new(outside::DEFAULT_FILE))
        }
        None => plan,
    }
}

fn command_paths(command: &Command, plan: IoPlan) -> IoPlan {
    use crate::io::atomic::Replaces::{Fixture, Made};
    match command {
        Command::Simulate(a) => {
            let truth = a
                .manifest
                .as_ref()
                .filter(|_| a.generator == GeneratorArg::SimRef)
                .map(|m| m.with_file_name("truth.csv"));
            plan.input_if("--trajectory", &a.trajectory)
                .input_if("--noise-model", &a.noise_model)
                .output("--out", &a.out)
                .output_if("--manifest", &a.manifest)
                .output_if("the truth file (beside --manifest)", &truth)
        }
        Command::Run(a) => plan
            .input("--mission", &a.mission)
            .output("--out", &a.out)
            .output_if("--estimate", &a.estimate)
            .output_if("--script", &a.script),
        Command::Compare(a) => plan.input("--mission", &a.mission),
        Command::Ladder(a) => plan.input("--mission", &a.mission),
        Command::Check(a) => plan.input_folder("--fixtures", &a.fixtures).output_folder(
            "--report",
            &a.report,
            Made("check"),
        ),
        Command::Fixture(FixtureCommand::Add(a)) => {
            let plan = a
                .sources
                .iter()
                .fold(plan.input("--mapping", &a.mapping), |plan, s| plan.input("SOURCES", s));
            let folder = a.fixtures.join("recorded").join(&a.name);
            plan.output_folder("--fixtures", &folder, Fixture { force: a.force })
        }
        Command::Sweep(SweepArgs { merge: Some(SweepCommand::Merge { parts, out }), .. }) => {
            parts.iter().fold(plan, |plan, p| plan.input("PARTS", p)).output("--out", out)
        }
        Command::Sweep(a) => a
            .fixture
            .iter()
            .flat_map(|f| fixture_files(f))
            .fold(plan, |plan, f| plan.input("--fixture", &f))
            .input_if("--noise-model", &a.noise_model)
            .input_if("--trajectory", &a.trajectory)
            .output_if("--out", &a.out),
        Command::Reproduce(a) => plan.output_folder("--out", &a.out, Made("reproduce")),
        Command::Tune(a) => plan
            .input_if("--noise-model", &a.noise_model)
            .input_if("--trajectory", &a.trajectory)
            .output_if("--out", &a.out),
        Command::Review(a) => plan.input_folder("--snapshots", &a.snapshots).output_folder(
            "--out",
            &a.out,
            Made("review"),
        ),
        Command::Clean(a) => a.folders.iter().fold(plan, |plan, f| plan.input_folder("FOLDERS", f)),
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
