//! The command line's arguments: every command's flags as clap parses them.

use std::path::PathBuf;

use crate::studies::tune;
use clap::{Parser, Subcommand, ValueEnum};

#[derive(Parser, Debug)]
#[command(
    name = "sans",
    version,
    about = "SANS navigation-filter conformance suite",
    after_help = "Exit codes: 0 every verdict holds (undecidable is not a failure); 1 a disagreement, a run that stopped or produced a non-finite state, a negative control not rejected, or a comparison covering less than its fixture's coverage; 2 bad input or usage (the message names file, line and field), and nothing is written; 129 / 130 / 143 SIGHUP / SIGINT / SIGTERM, what was staged removed; 141 the reader of standard output left."
)]
pub struct Cli {
    /// Given before the command (`sans --implementations F run …`), for any command that runs
    /// implementations; each such command takes them after its name too.
    #[command(flatten)]
    pub exec: ExecArgs,
    #[command(subcommand)]
    pub command: Command,
}

/// The flags of the outside implementations (`exec:NAME`): on the commands that run
/// implementations (`run`, `compare`, `check`, `sweep`, `tune`), and before any command.
#[derive(clap::Args, Debug, Default, Clone, PartialEq)]
pub struct ExecArgs {
    /// Where outside implementations (`exec:NAME`) are declared; default `implementations.toml`
    /// in the current folder (docs/guide/outside.md).
    #[arg(long, value_name = "FILE")]
    pub implementations: Option<PathBuf>,
    /// The time limit of every outside implementation's run, in seconds (replaces each
    /// declaration's `timeout_s`; default 120): on expiry the program and everything it started
    /// is stopped and the run is an error.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true)]
    pub exec_timeout: Option<f64>,
}

impl ExecArgs {
    /// These flags where given, else `before`'s (the ones given before the command).
    pub fn or(&self, before: &ExecArgs) -> ExecArgs {
        ExecArgs {
            implementations: self
                .implementations
                .clone()
                .or_else(|| before.implementations.clone()),
            exec_timeout: self.exec_timeout.or(before.exec_timeout),
        }
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Generate a mission (traject.dat or CSV).
    Simulate(SimulateArgs),
    /// Run one implementation on a mission and write its state trajectory.
    Run(RunArgs),
    /// Compare implementations on one mission, pair by pair.
    Compare(CompareArgs),
    /// The gate: every fixture × every pair that must agree, with a report folder.
    Check(CheckArgs),
    /// Walk from the C++ to the LISP filter one named difference at a time.
    Ladder(LadderArgs),
    /// Manage fixtures.
    #[command(subcommand)]
    Fixture(FixtureCommand),
    /// Run implementations × gain grid × noise seeds × missions; one CSV row per run and
    /// GPS-fix period (`sans sweep merge` joins the parts of a sharded sweep).
    Sweep(SweepArgs),
    /// Regenerate Appendix A from the literal ports and judge chapter IV's claims (CLAIMS.md).
    Reproduce(ReproduceArgs),
    /// Search gains minimising an objective over missions: a coarse grid, then a local
    /// refinement; the optimum with its interval, sensitivity and held-out check.
    Tune(TuneArgs),
    /// Draw each pending snapshot (`*.snap.new`) over its accepted one and say which columns
    /// moved, by how much and from which sample; `--accept` or `--reject` decides them all.
    Review(ReviewArgs),
    /// Remove the `.sans-tmp-*` files and folders a killed run left (every later write
    /// removes those older than an hour in its own folder anyway).
    Clean(CleanArgs),
}

#[derive(clap::Args, Debug)]
pub struct TuneArgs {
    #[command(flatten)]
    pub exec: ExecArgs,
    /// The implementation to tune.
    #[arg(long = "impl")]
    pub implementation: String,
    /// The missions' generator, one mission per seed.
    #[arg(long, value_enum, default_value = "sim-lisp")]
    pub generator: GeneratorArg,
    /// Sensor noise: the thesis's uniform noise (tuning needs noise: every seed would make
    /// the same mission without it), or none.
    #[arg(long, value_enum, default_value = "thesis")]
    pub noise: NoiseArg,
    /// A `sim-ref` sensor model (its seed is replaced by each seed).
    #[arg(long)]
    pub noise_model: Option<PathBuf>,
    /// Training seeds, `A..B` inclusive.
    #[arg(long, default_value = "0..99")]
    pub seeds: String,
    /// Held-out seeds, disjoint from the training ones (`none` to skip the check).
    #[arg(long, default_value = "100..199")]
    pub holdout: String,
    /// Trajectory segments CSV `time,speed,heading_rate,depth,roll_rate` (default: the
    /// thesis's `*trajectory*`).
    #[arg(long)]
    pub trajectory: Option<PathBuf>,
    /// Water current, north, ft/s.
    #[arg(long, default_value = "0.5", allow_hyphen_values = true)]
    pub current_north: String,
    /// Water current, east, ft/s.
    #[arg(long, default_value = "1.0", allow_hyphen_values = true)]
    pub current_east: String,
    /// The coarse grid; its named gains are tuned (ties follow them), e.g.
    /// `k1=0,0.1,0.2,0.4;k2=k1`.
    #[arg(long)]
    pub grid: String,
    /// What a run is scored by (smaller is better): the mean error just before each fix
    /// period, the error before the first, the RMS or the largest error while submerged.
    #[arg(long, value_enum, default_value = "mean-fix")]
    pub objective: tune::Objective,
    /// Refinement rounds after the grid (0: the grid only).
    #[arg(long, default_value_t = 6, allow_negative_numbers = true)]
    pub rounds: usize,
    /// Every evaluation as CSV.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct ReviewArgs {
    /// The snapshots folder holding the pending `*.snap.new` files.
    #[arg(long, default_value = "tests/it/snapshots")]
    pub snapshots: PathBuf,
    /// Output folder for index.html and the plots (replaced as a whole).
    #[arg(long, default_value = "target/sans-review")]
    pub out: PathBuf,
    /// Accept every pending snapshot instead of drawing them: each `X.snap.new` becomes
    /// `X.snap`, as `cargo insta accept` writes it (no cargo-insta needed).
    #[arg(long, conflicts_with = "reject")]
    pub accept: bool,
    /// Reject every pending snapshot instead of drawing them: each `X.snap.new` is removed,
    /// the accepted `X.snap` kept (as `cargo insta reject`).
    #[arg(long)]
    pub reject: bool,
}

#[derive(clap::Args, Debug)]
pub struct CleanArgs {
    /// Folders to clean, each searched down to `--max-depth` levels (`.git` skipped).
    #[arg(default_value = ".")]
    pub folders: Vec<PathBuf>,
    /// Keep temporaries modified less than this many seconds ago (a running command's);
    /// 0 removes every one.
    #[arg(long, default_value_t = 3600, allow_negative_numbers = true)]
    pub min_age: u64,
    /// How many folder levels below each folder are searched.
    #[arg(long, default_value_t = 4, allow_negative_numbers = true)]
    pub max_depth: usize,
}

#[derive(clap::Args, Debug)]
pub struct ReproduceArgs {
    /// Output folder (replaced as a whole).
    #[arg(long, default_value = "target/sans-reproduce")]
    pub out: PathBuf,
    /// Noise seeds for the noise claims, `A..B` inclusive.
    #[arg(long, default_value = "0..199")]
    pub seeds: String,
}

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(flatten)]
    pub exec: ExecArgs,
    #[command(subcommand)]
    pub merge: Option<SweepCommand>,
    /// Implementations, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub impls: Vec<String>,
    /// Missions from a generator, one per seed.
    #[arg(long, value_enum, default_value = "sim-lisp")]
    pub generator: GeneratorArg,
    /// Or one fixture's mission and truth (its `fixture.toml`); no generator, no seeds.
    #[arg(long)]
    pub fixture: Option<PathBuf>,
    /// Sensor noise on generated missions: none, or the thesis's uniform noise.
    #[arg(long, value_enum, default_value = "none")]
    pub noise: NoiseArg,
    /// A `sim-ref` sensor model (its seed is replaced by each of `--seeds`).
    #[arg(long)]
    pub noise_model: Option<PathBuf>,
    /// Noise seeds, `A..B` inclusive or one seed.
    #[arg(long)]
    pub seeds: Option<String>,
    /// Trajectory segments CSV `time,speed,heading_rate,depth,roll_rate` (default: the
    /// thesis's `*trajectory*`).
    #[arg(long)]
    pub trajectory: Option<PathBuf>,
    /// Water current, north, ft/s.
    #[arg(long, default_value = "0.5")]
    pub current_north: String,
    /// Water current, east, ft/s.
    #[arg(long, default_value = "1.0")]
    pub current_east: String,
    /// The gain grid, e.g. `k1=0,0.1,0.2;k2=k1` (empty: each implementation's defaults).
    #[arg(long, default_value = "")]
    pub grid: String,
    /// Run only part K of N (every N-th run from K).
    #[arg(long, default_value = "0/1")]
    pub shard: String,
    /// Worker threads (default: every core).
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// Output CSV (`-` for standard output).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
pub enum SweepCommand {
    /// Join the CSV parts of one sharded sweep, in run order.
    Merge {
        /// The parts (every shard once).
        parts: Vec<PathBuf>,
        /// The merged CSV (`-` for standard output).
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(Subcommand, Debug)]
pub enum FixtureCommand {
    /// Turn a recording into a fixture (fixtures/recorded/NAME/).
    Add(FixtureAddArgs),
}

#[derive(clap::Args, Debug)]
pub struct FixtureAddArgs {
    /// Fixture name (a folder name: letters, digits, `-`, `_`, `.`).
    #[arg(long)]
    pub name: String,
    /// The mapping file (TOML): which file and column gives each quantity, units, frames.
    #[arg(long)]
    pub mapping: PathBuf,
    /// The recording's files.
    #[arg(required = true)]
    pub sources: Vec<PathBuf>,
    /// Overwrite an existing fixture.
    #[arg(long)]
    pub force: bool,
    /// The fixtures folder (the fixture goes to FIXTURES/recorded/NAME).
    #[arg(long, default_value = "fixtures")]
    pub fixtures: PathBuf,
}

#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub exec: ExecArgs,
    /// Mission file (`.dat` or `.csv`).
    #[arg(long)]
    pub mission: PathBuf,
    /// Implementations, comma-separated (e.g. `lisp-new,ref-new:lisp,cpp-new`).
    #[arg(long, value_delimiter = ',', required = true)]
    pub impls: Vec<String>,
    /// Gain overrides applied to every implementation.
    #[arg(long, default_value = "")]
    pub gains: String,
    /// `text` tables or `json` (the `sans-results/1` schema).
    #[arg(long, value_enum, default_value = "text")]
    pub format: OutputFormat,
}

/// How `compare` and `check` print their results.
#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum OutputFormat {
    Text,
    /// The `sans-results/1` schema (docs/guide/report.md, "Machine-readable results").
    Json,
}

#[derive(clap::Args, Debug)]
pub struct CheckArgs {
    #[command(flatten)]
    pub exec: ExecArgs,
    /// Folder searched for `fixture.toml` files.
    #[arg(long, default_value = "fixtures")]
    pub fixtures: PathBuf,
    /// Report folder (table and SVG plots).
    #[arg(long, default_value = "target/sans-report")]
    pub report: PathBuf,
    /// Skip the plots.
    #[arg(long)]
    pub no_plots: bool,
    /// `text` tables or `json` on standard output (the report folder gets both).
    #[arg(long, value_enum, default_value = "text")]
    pub format: OutputFormat,
    /// Check only these fixtures (names from their manifests; repeat or separate by commas).
    #[arg(long = "fixture", alias = "only", value_name = "NAME", value_delimiter = ',')]
    pub only: Vec<String>,
    /// Also check these outside implementations (`exec:NAME`), each against the reference
    /// profile it claims, on every fixture and gain set.
    #[arg(long = "impl", value_name = "ID", value_delimiter = ',')]
    pub outside: Vec<String>,
    /// With `--impl`: also judge each outside implementation on N unseen missions (seeds
    /// 0…N−1 of TOLERANCES.md's "Unseen missions": thesis-scale missions, K1…K4 over [0, 1]
    /// with its corners), so that a port tuned to the fixtures is judged where they end; 0
    /// for none, at most 1000 (default 16).
    #[arg(long, value_name = "N")]
    pub unseen: Option<u64>,
}

#[derive(clap::Args, Debug)]
pub struct LadderArgs {
    /// Mission file (`.dat` or `.csv`).
    #[arg(long)]
    pub mission: PathBuf,
    /// Gain overrides applied to every rung (k1..k4).
    #[arg(long, default_value = "")]
    pub gains: String,
    /// Which variant: new (cpp-new → lisp-new) or old.
    #[arg(long, value_enum, default_value = "new")]
    pub variant: VariantArg,
    /// `text` (wrapped to the terminal's width, or `COLUMNS`) or `json` (`sans-results/1`).
    #[arg(long, value_enum, default_value = "text")]
    pub format: OutputFormat,
}

/// A mission generator.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum GeneratorArg {
    /// The literal port of the thesis's LISP simulation.
    SimLisp,
    /// The reference simulator with its sensor models.
    SimRef,
}

impl std::fmt::Display for GeneratorArg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            GeneratorArg::SimLisp => "sim-lisp",
            GeneratorArg::SimRef => "sim-ref",
        })
    }
}

/// `sim-ref`'s clock.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClockArg {
    /// t = k·0.1.
    Exact,
    /// The LISP's single-float running sum and GPS tagging (for comparisons with sim-lisp).
    Lisp,
}

/// The reference's semantics profile.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProfileArg {
    Lisp,
    Cpp,
    Clean,
}

/// A filter variant.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum VariantArg {
    /// Figure 2: the current added to the position rate.
    New,
    /// Figure 1: the current inside the K3 feedback.
    Old,
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseArg {
    None,
    Thesis,
}

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Mission generator: sim-lisp (the literal port) or sim-ref (the reference simulator).
    #[arg(long, value_enum, default_value = "sim-lisp")]
    pub generator: GeneratorArg,
    /// sim-ref only: a sensor-model TOML file (noise, biases, random walks, GPS availability).
    #[arg(long)]
    pub noise_model: Option<PathBuf>,
    /// sim-ref only: `exact` (t = k·0.1) or `lisp` (the LISP's single-float running sum and
    /// GPS tagging, for comparisons with sim-lisp).
    #[arg(long, value_enum, default_value = "exact")]
    pub clock: ClockArg,
    /// Water current, north, ft/s.
    #[arg(long, default_value = "0.5", allow_hyphen_values = true)]
    pub current_north: String,
    /// Water current, east, ft/s.
    #[arg(long, default_value = "1.0", allow_hyphen_values = true)]
    pub current_east: String,
    /// Sensor noise: none, or the thesis's uniform noise (add-noise-to-mission-data).
    #[arg(long, value_enum, default_value = "none")]
    pub noise: NoiseArg,
    /// Seed of the noise RNG (ChaCha8).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Trajectory segments CSV `time,speed,heading_rate,depth,roll_rate` (default: the
    /// thesis's `*trajectory*`).
    #[arg(long)]
    pub trajectory: Option<PathBuf>,
    /// Output mission file; `.dat` or `.csv`.
    #[arg(long, default_value = "target/sans/traject.dat")]
    pub out: PathBuf,
    /// Also write a fixture manifest describing this run.
    #[arg(long)]
    pub manifest: Option<PathBuf>,
    /// Fixture name for the manifest (default: the output file's folder name).
    #[arg(long)]
    pub name: Option<String>,
    /// Notes for the manifest.
    #[arg(long, default_value = "")]
    pub notes: String,
}

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    #[command(flatten)]
    pub exec: ExecArgs,
    /// No accuracy line on standard error.
    #[arg(long)]
    pub quiet: bool,
    /// Implementation id: lisp-new, lisp-old, cpp-new, cpp-old, ref-new, ref-old (with
    /// --profile, or written `ref-new:lisp`), or `exec:NAME` (an outside implementation).
    #[arg(long = "impl")]
    pub implementation: String,
    /// For ref-new / ref-old: whose semantics to follow.
    #[arg(long, value_enum)]
    pub profile: Option<ProfileArg>,
    /// Mission file (`.dat` or `.csv`).
    #[arg(long)]
    pub mission: PathBuf,
    /// Gain overrides, e.g. `k1=0.6,k2=0.6,k3=0.5,k4=0.7,kb=0`.
    #[arg(long, default_value = "")]
    pub gains: String,
    /// Output state trajectory (CSV, the common schema).
    #[arg(long)]
    pub out: PathBuf,
    /// LISP only: also write the original's `estimate.dat`.
    #[arg(long)]
    pub estimate: Option<PathBuf>,
    /// C++ only: also write the original's `postScrp` script.
    #[arg(long)]
    pub script: Option<PathBuf>,
}

/// The name a `ValueEnum` value is given on the command line (`--noise thesis`), for the
/// outputs that echo it.
pub fn value_name(value: &impl ValueEnum) -> String {
    value.to_possible_value().map(|p| p.get_name().to_string()).unwrap_or_default()
}
