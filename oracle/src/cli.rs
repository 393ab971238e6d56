//! The `sans` command line.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::{Parser, Subcommand, ValueEnum};

use crate::implementations::RunOptions;
use crate::io::gains::GainOverrides;
use crate::io::io_plan::IoPlan;
use crate::io::manifest::{Currents, Manifest, Noise, Units};
use crate::io::mission::read_mission;
use crate::io::segments::{read_trajectory, thesis_trajectory};
use crate::io::simulate::{sim_lisp, Current, ThesisNoise};
use crate::io::states::write_states;
use crate::judge::negative::lookup;

#[derive(Parser, Debug)]
#[command(
    name = "sans",
    version,
    about = "SANS navigation-filter conformance suite",
    after_help = "Exit codes: 0 every verdict holds; 1 a disagreement, a run that stopped or produced a non-finite state, or a negative control not rejected; 2 bad input or usage (the message names file, line and field), and nothing is written."
)]
pub struct Cli {
    /// Where outside implementations (`exec:NAME`) are declared; default `implementations.toml`
    /// in the current folder (docs/guide/outside.md).
    #[arg(long, global = true, value_name = "FILE")]
    pub implementations: Option<PathBuf>,
    /// The time limit of every outside implementation's run, in seconds (replaces each
    /// declaration's `timeout_s`; default 120): on expiry the program and everything it started
    /// is stopped and the run is an error.
    #[arg(long, global = true, value_name = "SECONDS", allow_negative_numbers = true)]
    pub exec_timeout: Option<f64>,
    #[command(subcommand)]
    pub command: Command,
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
    /// moved, by how much and from which sample (before `cargo insta review`).
    Review(ReviewArgs),
    /// Remove the `.sans-tmp-*` files and folders a killed run left (every later write
    /// removes those older than an hour in its own folder anyway).
    Clean(CleanArgs),
}

#[derive(clap::Args, Debug)]
pub struct TuneArgs {
    /// The implementation to tune.
    #[arg(long = "impl")]
    pub implementation: String,
    #[arg(long, value_enum, default_value = "sim-lisp")]
    pub generator: GeneratorArg,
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
    #[arg(long)]
    pub trajectory: Option<PathBuf>,
    #[arg(long, default_value = "0.5", allow_hyphen_values = true)]
    pub current_north: String,
    #[arg(long, default_value = "1.0", allow_hyphen_values = true)]
    pub current_east: String,
    /// The coarse grid; its named gains are tuned (ties follow them), e.g. `k1=0,0.1,0.2,0.4;k2=k1`.
    #[arg(long)]
    pub grid: String,
    #[arg(long, value_enum, default_value = "mean-fix")]
    pub objective: crate::studies::tune::Objective,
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
    #[arg(long, default_value = "tests/snapshots")]
    pub snapshots: PathBuf,
    /// Output folder for index.html and the plots (replaced as a whole).
    #[arg(long, default_value = "target/sans-review")]
    pub out: PathBuf,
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
    #[arg(long, value_enum, default_value = "none")]
    pub noise: NoiseArg,
    /// A `sim-ref` sensor model (its seed is replaced by each of `--seeds`).
    #[arg(long)]
    pub noise_model: Option<PathBuf>,
    /// Noise seeds, `A..B` inclusive or one seed.
    #[arg(long)]
    pub seeds: Option<String>,
    #[arg(long)]
    pub trajectory: Option<PathBuf>,
    #[arg(long, default_value = "0.5")]
    pub current_north: String,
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
/// rules"): checked before any work; `tests/cli.rs` walks the command tree against it.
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

fn simulate(args: SimulateArgs) -> anyhow::Result<i32> {
    let trajectory = match &args.trajectory {
        Some(path) => read_trajectory(path)?,
        None => thesis_trajectory(),
    };
    let current = Current { north: args.current_north.clone(), east: args.current_east.clone() };
    let (north, east) = current.parse_checked()?;
    crate::io::mission::Format::from_path(&args.out)?;
    if args.generator != GeneratorArg::SimRef && (args.noise_model.is_some() || args.clock != ClockArg::Exact) {
        bail!("--noise-model and --clock apply only to --generator sim-ref");
    }
    let (mission, noise, truth) = match args.generator {
        GeneratorArg::SimLisp => {
            let noise = match args.noise {
                NoiseArg::None => ThesisNoise::None,
                NoiseArg::Thesis => ThesisNoise::Thesis,
            };
            let noise_manifest = Noise {
                model: format!("{:?}", args.noise).to_lowercase(),
                seed: (noise == ThesisNoise::Thesis).then_some(args.seed),
                rng: (noise == ThesisNoise::Thesis).then(|| "ChaCha8 (rand_chacha 0.3) seed_from_u64, gen_range(0..limit) as f32".to_string()),
            };
            (sim_lisp(&trajectory, &current, noise, args.seed)?, noise_manifest, None)
        }
        GeneratorArg::SimRef => {
            let clock = match args.clock {
                ClockArg::Exact => sans_reference::simulator::Clock::Exact,
                ClockArg::Lisp => sans_reference::simulator::Clock::LispSingleSum,
            };
            let (model, noise_manifest) = sim_ref_noise(&args)?;
            let (mission, truth) = crate::io::simulate::sim_ref_with_truth(&trajectory, &current, &model, clock)?;
            (mission, noise_manifest, Some(truth))
        }
    };
    // The manifest is made (and checked) before anything is written.
    let manifest = args.manifest.as_ref().map(|path| simulate_manifest(&args, path, north, east, noise, truth.is_some())).transpose()?;
    write_simulation(&args, &mission, truth.as_deref(), manifest.as_ref())?;
    eprintln!("sans simulate: {} records, {} GPS fixes -> {}", mission.records.len(), mission.records.iter().filter(|r| r.gps_fix()).count(), args.out.display());
    Ok(0)
}

/// `sim-ref`'s sensor model and how the manifest records it.
fn sim_ref_noise(args: &SimulateArgs) -> anyhow::Result<(sans_reference::noise::NoiseModel, Noise)> {
    let rng = || Some("ChaCha8 (rand_chacha 0.3), one stream per sensor".to_string());
    Ok(match (&args.noise_model, args.noise) {
        (Some(_), NoiseArg::Thesis) => bail!("--noise-model and --noise thesis are exclusive"),
        (Some(path), NoiseArg::None) => {
            let model = crate::io::simulate::read_noise_model(path)?;
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            (model, Noise { model: name, seed: Some(model.seed), rng: rng() })
        }
        (None, NoiseArg::Thesis) => (sans_reference::noise::NoiseModel::thesis(args.seed), Noise { model: "thesis".into(), seed: Some(args.seed), rng: rng() }),
        (None, NoiseArg::None) => (sans_reference::noise::NoiseModel::default(), Noise { model: "none".into(), seed: None, rng: None }),
    })
}

/// Writes the mission, and with `--manifest` the manifest and the truth beside it: all or
/// nothing, never over an input.
fn write_simulation(args: &SimulateArgs, mission: &crate::io::mission::Mission, truth: Option<&[(f64, f64, f64)]>, manifest: Option<&Manifest>) -> anyhow::Result<()> {
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let truth_path = args.manifest.as_ref().zip(manifest.and_then(|m| m.truth.as_ref())).map(|(p, file)| p.with_file_name(file));
    let format = crate::io::mission::Format::from_path(&args.out)?;
    let mut staged = crate::io::atomic::Staged::new();
    staged.add(&args.out, |out| crate::io::mission::write_records(format, &mission.records, out))?;
    if let (Some(path), Some(truth)) = (&truth_path, truth) {
        staged.add(path, |out| crate::recorded::write_truth_rows(truth, out))?;
    }
    if let (Some(manifest_path), Some(manifest)) = (&args.manifest, manifest) {
        staged.add_bytes(manifest_path, manifest.to_toml().as_bytes())?;
    }
    staged.commit()?;
    Ok(())
}

fn simulate_manifest(args: &SimulateArgs, manifest_path: &Path, north: f64, east: f64, noise: Noise, has_truth: bool) -> anyhow::Result<Manifest> {
    let dir = manifest_path.parent().unwrap_or(Path::new("."));
    let out_dir = args.out.parent().unwrap_or(Path::new("."));
    if dir.canonicalize().ok() != out_dir.canonicalize().ok() {
        bail!("--manifest must be written beside the mission (--out)");
    }
    let name = match &args.name {
        Some(n) => n.clone(),
        None => dir.canonicalize()?.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
    };
    let mut command =
        format!("sans simulate --generator {} --current-north {} --current-east {} --noise {}", args.generator, args.current_north, args.current_east, format!("{:?}", args.noise).to_lowercase());
    if args.noise != NoiseArg::None {
        command += &format!(" --seed {}", args.seed);
    }
    Ok(Manifest {
        name,
        origin: format!("generated: {command}"),
        mission: args.out.file_name().context("--out names a file")?.to_string_lossy().into_owned(),
        generator: args.generator.to_string(),
        units: Units::default(),
        currents: Some(Currents { north, east }),
        noise,
        trajectory: args.trajectory.as_ref().map(|t| t.display().to_string()),
        notes: args.notes.clone(),
        licence: None,
        mapping: None,
        sources: Default::default(),
        heading: None,
        truth: has_truth.then(|| "truth.csv".to_string()),
        speed: None,
        dropped: Default::default(),
        gains: vec![],
    })
}

/// `--impl ref-new --profile lisp` is `ref-new:lisp`.
pub fn implementation_id(implementation: &str, profile: Option<&str>) -> anyhow::Result<String> {
    let bases = [sans_reference::Variant::New, sans_reference::Variant::Original].map(crate::implementations::reference_base);
    let profiles = [sans_reference::Profile::Lisp, sans_reference::Profile::Cpp, sans_reference::Profile::Clean].map(|p| p.name());
    match profile {
        None => Ok(implementation.to_string()),
        Some(p) if bases.contains(&implementation) => {
            if !profiles.contains(&p) {
                bail!("--profile: expected {}, found `{p}`", profiles.join(", "));
            }
            Ok(format!("{implementation}:{p}"))
        }
        Some(_) => bail!("--profile applies only to {}, not `{implementation}`", bases.join(" and ")),
    }
}

fn run(args: RunArgs) -> anyhow::Result<i32> {
    let profile = args.profile.map(|p| format!("{p:?}").to_lowercase());
    let implementation = lookup(&implementation_id(&args.implementation, profile.as_deref())?)?;
    let id = implementation.id();
    let gains = GainOverrides::parse(&args.gains)?;
    gains.check_known(&id, implementation.gain_names())?;
    let writes = crate::registry::entry(&id)?.writes;
    if args.estimate.is_some() && !writes.estimate {
        bail!("--estimate: only the LISP implementations write estimate.dat, not {id}");
    }
    if args.script.is_some() && !writes.script {
        bail!("--script: only the C++ implementations write postScrp, not {id}");
    }
    let options = RunOptions { script: args.script.is_some(), estimate: args.estimate.is_some(), gps_log: false };
    // Both are called on the filter's thread, one as it takes records, one as it gives rows.
    let (accuracy, measure) = (std::cell::RefCell::new(Accuracy::default()), !args.quiet);
    let records_read = std::cell::Cell::new(0usize);
    let mut records = |r: &[crate::io::mission::MissionRecord]| {
        records_read.set(records_read.get() + r.len());
        if measure {
            accuracy.borrow_mut().records(r)
        }
    };
    let mut rows = |r: &[crate::io::states::StateRow]| {
        if measure {
            accuracy.borrow_mut().rows(r)
        }
    };
    let (run, seen, states) = crate::implementations::run_writing_states(implementation.as_ref(), (&args.mission, &gains, options), &args.out, (&mut records, &mut rows))?;
    if !usable(&id, &run, &seen, &args.mission) {
        return Ok(EXIT_DISAGREE);
    }
    if seen.rows != records_read.get() {
        eprintln!("error: {id} gave {} rows for the {} records of {} (one row per record expected); nothing written", seen.rows, records_read.get(), args.mission.display());
        return Ok(EXIT_DISAGREE);
    }
    write_run(&args, &run, states?)?;
    for event in &run.events {
        eprintln!("{} {id}: {event}", if event.is_error() { "error:" } else { "note:" });
    }
    let to = if args.out.as_os_str() == "-" { "standard output".to_string() } else { args.out.display().to_string() };
    eprintln!("sans run: {id}: {} rows -> {to}", seen.rows);
    if measure {
        eprintln!("{}", accuracy.into_inner().line());
    }
    Ok(if run.events.iter().any(|e| e.is_error()) { EXIT_DISAGREE } else { 0 })
}

/// Whether a run's states may be written: it did not stop, and every value is finite (else
/// the error, naming the record by its mission line, is printed).
fn usable(id: &str, run: &crate::implementations::Run, seen: &crate::implementations::Seen, mission_path: &Path) -> bool {
    let at = |index: usize| format!("record {} ({}:{})", index + 1, mission_path.display(), mission_line(mission_path, index));
    if let Some(failure) = &run.failure {
        eprintln!("error: {id} stopped at {}, t = {}: {}; nothing written", at(failure.index), failure.time, failure.message);
        return false;
    }
    if let Some((index, column, value)) = seen.first_non_finite {
        eprintln!("error: {id}: state column `{column}` is {value} at {}; nothing written", at(index));
        for event in run.events.iter().filter(|e| e.is_error()) {
            eprintln!("error: {id}: {event}");
        }
        return false;
    }
    true
}

/// Commits the staged states with the extra outputs asked for, all or none; `--out -` writes
/// the states to standard output (and the C++'s console output, which would mix with them,
/// to standard error).
fn write_run(args: &RunArgs, run: &crate::implementations::Run, states: crate::implementations::StatesOut) -> anyhow::Result<()> {
    use crate::implementations::StatesOut;
    use std::io::Write;
    let (mut staged, text) = match states {
        StatesOut::Staged(staged) => (staged, None),
        StatesOut::Text(text) => (crate::io::atomic::Staged::new(), Some(text)),
    };
    if let (Some(path), Some(bytes)) = (&args.estimate, &run.artifacts.estimate) {
        staged.add_bytes(path, bytes)?;
    }
    if let (Some(path), Some(bytes)) = (&args.script, &run.artifacts.script) {
        staged.add_bytes(path, bytes)?;
    }
    // Standard output first: if it cannot be written (a full disk, a closed pipe), no file
    // has been replaced yet.
    let printed = || -> std::io::Result<()> {
        let mut out = std::io::stdout().lock();
        if let Some(text) = &text {
            out.write_all(text)?;
            out.flush()?;
            std::io::stderr().write_all(&run.artifacts.console_out)?;
        } else {
            out.write_all(&run.artifacts.console_out)?;
            out.flush()?;
        }
        std::io::stderr().write_all(&run.artifacts.console_err)
    };
    printed().context("cannot write to standard output; nothing written")?;
    staged.commit()
}

/// What `run`'s accuracy line takes of a streamed run: each record's position fields and
/// [`fix`](crate::judge::compare::fix), each row's [`position`](crate::judge::compare::position).
#[derive(Default)]
struct Accuracy {
    truth: Vec<Option<(f64, f64)>>,
    fixes: Vec<(f64, bool, f64)>,
    positions: Vec<Option<(f64, f64)>>,
}

impl Accuracy {
    fn records(&mut self, records: &[crate::io::mission::MissionRecord]) {
        self.truth.extend(records.iter().map(crate::io::truth::mission_position));
        self.fixes.extend(records.iter().map(crate::judge::compare::fix));
    }

    fn rows(&mut self, rows: &[crate::io::states::StateRow]) {
        self.positions.extend(rows.iter().map(crate::judge::compare::position));
    }

    /// The run's metrics against the mission's own position fields.
    fn metrics(self) -> crate::judge::compare::Metrics {
        let truth = crate::io::truth::Truth { source: crate::io::truth::TruthSource::MissionFields, positions: self.truth };
        crate::judge::compare::metrics_of(&self.positions, &self.fixes, &truth)
    }

    /// `run`'s one line of navigation accuracy against the mission's own position fields.
    fn line(self) -> String {
        let m = self.metrics();
        let before: Vec<String> = m.before_fix_periods.iter().map(|(t, e)| format!("{e:.2} ({t:.0} s)")).collect();
        let before = if before.is_empty() { "–".to_string() } else { before.join(", ") };
        format!("accuracy against the mission's position fields, submerged: rms {:.2} ft, max {:.2} ft; before each surfacing {before} ft", m.rms, m.max)
    }
}

/// The 1-based line of record `index` of a mission file (a CSV has its header first).
fn mission_line(path: &Path, index: usize) -> usize {
    match crate::io::mission::Format::from_path(path) {
        Ok(crate::io::mission::Format::Csv) => index + 2,
        _ => index + 1,
    }
}

/// Writes a state CSV atomically.
pub fn write_states_file(path: &Path, states: &crate::io::states::StateTrajectory) -> anyhow::Result<()> {
    crate::io::atomic::write_atomically(path, |out| write_states(states, out))
}

fn compare(args: CompareArgs) -> anyhow::Result<i32> {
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
            let class = crate::registry::class_for(&a.0, &b.0);
            results.push(crate::judge::compare::compare_runs((&a.0, &a.1), (&b.0, &b.1), class, &gains, &mission));
        }
    }
    if args.format == OutputFormat::Json {
        let report = crate::render::json::CompareReport {
            schema: crate::render::json::SCHEMA,
            version: env!("CARGO_PKG_VERSION"),
            mission: args.mission.display().to_string(),
            pairs: results.iter().map(crate::render::json::pair).collect(),
        };
        print!("{}", crate::render::json::to_text(&report));
    } else {
        print!("{}", compare_text(&results, &gains));
    }
    Ok(if results.iter().all(|r| r.agrees()) { 0 } else { EXIT_DISAGREE })
}

/// `compare`'s table, each pair's tolerance line, and why each disagreement is (or is not)
/// explained.
fn compare_text(results: &[crate::judge::compare::PairResult], gains: &GainOverrides) -> String {
    use crate::judge::compare::Outcome;
    let w = results.iter().flat_map(|r| [r.a.len(), r.b.len()]).max().unwrap_or(0).max(16);
    let mut out = format!("{:<w$} {:<w$} {:<10} {:>6} {:>12} {:>12} {:>10}\n", "a", "b", "verdict", "rows", "max |Δpos|", "rms |Δpos|", "worst/tol");
    let mut details = String::new();
    for r in results {
        let must = crate::registry::must_agree(&r.a, &r.b);
        let verdict = r.outcome.label(must.is_some());
        out += &format!("{:<w$} {:<w$} {:<10} {:>6} {:>12.3e} {:>12.3e} {:>10.3}\n  {}\n", r.a, r.b, verdict, r.rows, r.max_position, r.rms_position, r.worst_ratio, r.largest_tolerance);
        out += &format!("  {}\n", crate::judge::compare::tolerance_note(r));
        if let Outcome::BothStopped { .. } | Outcome::SplitAtThreshold { .. } = &r.outcome {
            out += &format!("  {}\n", r.outcome.detail());
        }
        if r.agrees() {
            continue;
        }
        details += &format!("\n{} vs {} ({}):\n  {}\n", r.a, r.b, r.class.describe(), r.outcome.detail());
        let known = crate::judge::ladder::known_differences(&r.a, &r.b, gains);
        if r.a.contains('!') || r.b.contains('!') {
            details += "  a negative control (a deliberately wrong filter): rejected, as it must be\n";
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

fn check(args: CheckArgs) -> anyhow::Result<i32> {
    let mut fixtures = crate::io::manifest::discover_fixtures(&args.fixtures)?;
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
    let staging = crate::io::atomic::StagedDir::new(&args.report, crate::io::atomic::Replaces::Made("check"))?;
    let pairs = crate::judge::check::pairs_to_check(&args.outside)?;
    let results = check_all(&fixtures, &pairs, (!args.no_plots).then(|| staging.path()))?;
    let (table, failures) = verdict_table(&results, terminal_width())?;
    let (unwrapped, _) = verdict_table(&results, usize::MAX)?;
    let nav = navigation_table(&results, terminal_width());
    let json = crate::render::json::to_text(&crate::render::json::check_report(&results));
    if args.format == OutputFormat::Json {
        print!("{json}");
    } else {
        print!("{table}{nav}");
    }
    crate::io::atomic::write_bytes(&staging.path().join("check.json"), json.as_bytes())?;
    let header = report_header();
    let unwrapped_nav = navigation_table(&results, usize::MAX);
    crate::io::atomic::write_bytes(&staging.path().join("check.txt"), format!("{header}{unwrapped}{unwrapped_nav}").as_bytes())?;
    let html = crate::render::report::index_html(&results, &header, (!args.no_plots).then(|| staging.path()));
    crate::io::atomic::write_bytes(&staging.path().join("index.html"), html.as_bytes())?;
    staging.commit()?;
    eprintln!("report: {}", args.report.display());
    Ok(if failures == 0 { 0 } else { EXIT_DISAGREE })
}

/// Every fixture checked, with its plots written into `plots` when given.
fn check_all(fixtures: &[(PathBuf, Manifest)], pairs: &[crate::judge::check::Pair], plots: Option<&Path>) -> anyhow::Result<Vec<crate::judge::check::FixtureResult>> {
    let bar = indicatif::ProgressBar::new(fixtures.len() as u64);
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg}").expect("a valid template"));
    let results = crate::judge::check::check_each(fixtures, pairs, &|result, mission| {
        if let Some(dir) = plots {
            crate::render::check_plots::write_plots(result, mission, dir)?;
        }
        bar.set_message(result.name.clone());
        bar.inc(1);
        Ok(())
    });
    bar.finish_and_clear();
    results
}

/// The verdict of every pair and of the negative controls, and how many failed.
fn verdict_table(results: &[crate::judge::check::FixtureResult], width: usize) -> anyhow::Result<(String, usize)> {
    let label = |r: &crate::judge::check::FixtureResult, set: Option<&str>| set.map_or_else(|| r.name.clone(), |set| format!("{} [{set}]", r.name));
    let rows: Vec<_> = results.iter().flat_map(|r| r.all_pairs().map(move |(set, p)| (label(r, set), p))).collect();
    let w = |f: &dyn Fn(&(String, &crate::judge::compare::PairResult)) -> usize, min: usize| rows.iter().map(f).max().unwrap_or(0).max(min);
    let (wf, wa, wb) = (w(&|r| r.0.chars().count(), 7), w(&|r| r.1.a.len(), 1), w(&|r| r.1.b.len(), 1));
    let columns = |f: &str, a: &str, b: &str, verdict: &str, rows: &str, max: &str, worst: &str| format!("{f:<wf$} {a:<wa$} {b:<wb$} {verdict:<9} {rows:>6} {max:>14} {worst:>9}");
    let mut table = with_tail(&columns("fixture", "a", "b", "verdict", "rows", "max |Δpos| ft", "worst/tol"), "first divergence", width);
    let mut failures = 0;
    for (fixture, p) in &rows {
        let verdict = p.outcome.label(true);
        failures += !p.agrees() as usize;
        let line = columns(fixture, &p.a, &p.b, &verdict, &p.rows.to_string(), &format!("{:.3e}", p.max_position), &format!("{:.3}", p.worst_ratio));
        table += &with_tail(&line, &p.outcome.detail(), width);
    }
    let pairs: usize = results.iter().map(|r| r.all_pairs().count()).sum();
    anyhow::ensure!(pairs > 0, "nothing was compared");
    let sets: usize = results.iter().map(|r| r.gain_sets.len()).sum();
    table += &wrapped("worst/tol: the largest |a − b| / tolerance over every row and column (agreement is ≤ 1; TOLERANCES.md)", width);
    table += &format!("\n{} fixtures ({} gain sets besides the defaults), {} pairs compared, {} disagree\n", results.len(), sets, pairs, failures);
    let controls: usize = results.iter().map(|r| r.controls.len()).sum();
    let passed: Vec<String> = results.iter().flat_map(|r| r.controls_passed().map(move |(port, c, _)| format!("{} {port} {}", r.name, c.name()))).collect();
    table += &format!("negative controls (wrong filters that must be rejected): {} run, {} rejected\n", controls, controls - passed.len());
    for p in &passed {
        table += &format!("  NOT REJECTED: {p}\n");
    }
    Ok((table, failures + passed.len()))
}

/// Each run's navigation error against its fixture's truth.
fn navigation_table(results: &[crate::judge::check::FixtureResult], width: usize) -> String {
    let opt = |v: Option<f64>| v.map(|v| format!("{v:.3}")).unwrap_or_else(|| "–".into());
    let columns = format!("navigation error (ft)   {:>8} {:>8} {:>8} {:>8} {:>8}", "rms", "max", "CEP50", "CEP95", "before");
    let mut nav = "\n".to_string()
        + &with_tail(&columns, "(RMS, max and CEP over the submerged records: below 0.25 ft, or outside the fix periods where the mission never dives; mean just before each surfacing)", width);
    for r in results {
        nav += &wrapped(&format!("{}: against {}", r.name, r.truth.source.describe()), width);
        for (id, _, m) in &r.runs {
            let before: Vec<f64> = m.before_fix_periods.iter().map(|p| p.1).collect();
            let mean = (!before.is_empty()).then(|| before.iter().sum::<f64>() / before.len() as f64);
            nav += &format!("  {:<20} {:>8.3} {:>8.3} {:>8} {:>8} {:>8}\n", id, m.rms, m.max, opt(m.cep50), opt(m.cep95), opt(mean));
        }
    }
    nav
}

/// What made the report: the suite's version, its git commit when known, the date, the
/// command and the gains every implementation ran with.
fn report_header() -> String {
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short=12", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown (not a git checkout)".into());
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs() as i64).unwrap_or(0);
    let date = chrono::DateTime::from_timestamp(now, 0).map(|d| d.format("%Y-%m-%d %H:%M:%S UTC").to_string()).unwrap_or_default();
    let command: Vec<String> = std::env::args().collect();
    let (c, d) = (sans_reference::Gains::<f64>::defaults(sans_reference::Profile::Lisp), &sans_port::toetypes::K1);
    format!(
        "sans {} · commit {commit} · {date}\ncommand: {}\ngains: each implementation's own defaults — LISP and reference K1 {} K2 {} K3 {} K4 {} Kb {} (*filter-parameter-list*); C++ K1 {d} K2 {} K3 {} K4 {} (toetypes.h)\n\n",
        env!("CARGO_PKG_VERSION"),
        command.join(" "),
        c.k1, c.k2, c.k3, c.k4, c.kb,
        sans_port::toetypes::K2, sans_port::toetypes::K3, sans_port::toetypes::K4
    )
}

fn ladder(args: LadderArgs) -> anyhow::Result<i32> {
    let variant = match args.variant {
        VariantArg::New => sans_reference::Variant::New,
        VariantArg::Old => sans_reference::Variant::Original,
    };
    let gains = GainOverrides::parse(&args.gains)?;
    let mission = read_mission(&args.mission)?;
    let rungs = crate::judge::ladder::ladder(&mission, &gains, variant)?;
    let report = crate::render::json::ladder_report(&args.mission, &format!("{:?}", args.variant).to_lowercase(), &args.gains, &rungs, &mission);
    match args.format {
        OutputFormat::Json => print!("{}", crate::render::json::to_text(&report)),
        OutputFormat::Text => print!("{}", ladder_text(&report, terminal_width())),
    }
    Ok(if report.unexplained == 0 { 0 } else { EXIT_DISAGREE })
}

/// The ladder as a table: one row per rung, its verdict after the columns when the line fits
/// in `width`, else wrapped on the lines below.
fn ladder_text(report: &crate::render::json::LadderReport, width: usize) -> String {
    let w = report.rungs.iter().map(|r| r.label.chars().count()).max().unwrap_or(0).max(4);
    let mut out = format!("{:<w$} {:>11} {:>11} {:>8} {:>7}\n", "rung", "max |Δpos|", "rms |Δpos|", "at t", "in tol?");
    out += format!("{:<w$} {:>11} {:>11} {:>8}", "", "ft", "ft", "s").trim_end();
    out += "\n";
    for rung in &report.rungs {
        let columns = match &rung.comparison {
            None => format!("{:<w$} {:>11} {:>11} {:>8} {:>7}", rung.label, "", "", "", ""),
            Some(c) => format!("{:<w$} {:>11.3e} {:>11.3e} {:>8.1} {:>7}", rung.label, c.max_position_ft, c.rms_position_ft, rung.at_time_s, if c.agrees { "yes" } else { "no" }),
        };
        out += &with_tail(&columns, &rung.verdict, width);
    }
    out
}

/// `columns` then `tail` on one line if it fits in `width`, else `tail` wrapped below,
/// indented.
fn with_tail(columns: &str, tail: &str, width: usize) -> String {
    if tail.is_empty() {
        return format!("{}\n", columns.trim_end());
    }
    let line = format!("{columns}  {tail}");
    if line.chars().count() <= width {
        return line + "\n";
    }
    let options = textwrap::Options::new(width.max(20)).initial_indent("    ").subsequent_indent("    ");
    format!("{}\n{}\n", columns.trim_end(), textwrap::fill(tail, options))
}

/// A paragraph wrapped to `width`, continuation lines indented.
fn wrapped(text: &str, width: usize) -> String {
    if text.chars().count() <= width {
        return format!("{text}\n");
    }
    textwrap::fill(text, textwrap::Options::new(width.max(20)).subsequent_indent("    ")) + "\n"
}

/// The width to wrap text output to: `COLUMNS` when set, else the terminal's, else 100.
fn terminal_width() -> usize {
    if let Some(columns) = std::env::var("COLUMNS").ok().and_then(|c| c.parse().ok()) {
        return columns;
    }
    console::Term::stdout().size_checked().map(|(_, columns)| columns as usize).unwrap_or(100)
}

fn fixture_add(args: FixtureAddArgs) -> anyhow::Result<i32> {
    if args.name.is_empty() || !args.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)) || args.name.starts_with('.') {
        bail!("--name: `{}` must be a plain folder name (letters, digits, -, _, .)", args.name);
    }
    let dir = args.fixtures.join("recorded").join(&args.name);
    let mapping_text = crate::io::bounded::read_to_string(&args.mapping, crate::io::bounded::SMALL)?;
    let imported = crate::recorded::import(&args.name, &mapping_text, &args.mapping, &args.sources)?;
    crate::recorded::write_fixture(&dir, &imported, args.force)?;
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

fn sweep(args: SweepArgs) -> anyhow::Result<i32> {
    if let Some(SweepCommand::Merge { parts, out }) = &args.merge {
        return sweep_merge(parts, out);
    }
    let out = args.out.clone().context("--out: where to write the sweep (a CSV file, or - for standard output)")?;
    anyhow::ensure!(!args.impls.is_empty(), "--impls: expected at least one implementation");
    if let Some(twice) = args.impls.iter().enumerate().find_map(|(k, id)| args.impls[..k].contains(id).then_some(id)) {
        bail!("--impls: `{twice}` is named twice");
    }
    let gains = crate::studies::sweep::Grid::parse(&args.grid)?.sets()?;
    for id in &args.impls {
        let implementation = lookup(id)?;
        for g in &gains {
            g.check_known(id, implementation.gain_names())?;
        }
    }
    let shard = crate::studies::sweep::parse_shard(&args.shard)?;
    let missions = mission_source(&args)?;
    let definition = sweep_definition(&args)?;
    let sweep = crate::studies::sweep::Sweep { implementations: args.impls.clone(), gains, missions, definition };
    let runs = sweep.runs_in(shard);
    // The size, refused before anything runs: every mission is as long as the first.
    let records = runs as u64 * sweep.missions.mission(0)?.mission.records.len() as u64;
    anyhow::ensure!(
        records <= crate::studies::sweep::MAX_RECORDS,
        "--seeds × --grid × --impls: {runs} runs of {} records each is more than {} filter records for one process: split it with --shard K/N",
        records / runs.max(1) as u64,
        crate::studies::sweep::MAX_RECORDS
    );
    let bar = indicatif::ProgressBar::new(runs as u64);
    let rows = with_threads(args.threads, || write_sweep(&sweep, shard, &out, &|| bar.inc(1)))??;
    bar.finish_and_clear();
    eprintln!("sans sweep: {runs} runs (shard {}/{}), {rows} rows -> {}", shard.0, shard.1, out.display());
    Ok(0)
}

/// Streams the sweep's rows to `out` (staged, all or nothing) or standard output (`-`).
fn write_sweep(sweep: &crate::studies::sweep::Sweep, shard: (usize, usize), out: &Path, progress: &(dyn Fn() + Sync)) -> anyhow::Result<usize> {
    if out.as_os_str() == "-" {
        return sweep.write(shard, progress, &mut std::io::stdout().lock());
    }
    let (mut rows, mut failure) = (0, None);
    let mut staged = crate::io::atomic::Staged::new();
    staged
        .add(out, |w| match sweep.write(shard, progress, w) {
            Ok(n) => {
                rows = n;
                Ok(())
            }
            Err(e) => {
                let message = format!("{e:#}");
                failure = Some(e);
                Err(std::io::Error::other(message))
            }
        })
        .map_err(|e| failure.take().unwrap_or(e))?;
    staged.commit()?;
    Ok(rows)
}

/// Everything that decides a sweep's rows: its parameters and its input files' content (the
/// missions are made from them), so parts of different sweeps are never merged.
fn sweep_definition(args: &SweepArgs) -> anyhow::Result<String> {
    use sha2::Digest;
    let mut definition = format!(
        "sans {} impls {:?} generator {} fixture {:?} noise {:?} model {:?} seeds {:?} trajectory {:?} currents {} {} grid {}",
        env!("CARGO_PKG_VERSION"),
        args.impls,
        args.generator,
        args.fixture,
        args.noise,
        args.noise_model,
        args.seeds,
        args.trajectory,
        args.current_north,
        args.current_east,
        args.grid
    );
    let mut files: Vec<PathBuf> = [&args.noise_model, &args.trajectory, &args.fixture].into_iter().flatten().cloned().collect();
    if let Some(path) = &args.fixture {
        let manifest = Manifest::read(path)?;
        files.push(manifest.mission_path(path)?);
        files.extend(manifest.truth.as_ref().map(|t| path.with_file_name(t)));
    }
    for file in files {
        let bytes = crate::io::bounded::read(&file, crate::io::bounded::LARGE)?;
        definition += &format!(" {:x}", sha2::Sha256::digest(&bytes));
    }
    Ok(definition)
}

fn with_threads<T: Send>(threads: Option<usize>, work: impl FnOnce() -> T + Send) -> anyhow::Result<T> {
    match threads {
        None => Ok(work()),
        Some(n) => {
            anyhow::ensure!(n > 0, "--threads: expected at least 1");
            Ok(rayon::ThreadPoolBuilder::new().num_threads(n).build()?.install(work))
        }
    }
}

/// The sweep's missions: one fixture's, or one per seed from a generator, each made when
/// its runs need it.
fn mission_source(args: &SweepArgs) -> anyhow::Result<crate::studies::sweep::MissionSource> {
    use crate::studies::sweep::MissionSource;
    if let Some(path) = &args.fixture {
        anyhow::ensure!(args.seeds.is_none() && args.noise_model.is_none() && args.trajectory.is_none(), "--fixture brings its own mission: no --seeds, --noise-model or --trajectory");
        let manifest = Manifest::read(path)?;
        let mission = read_mission(&manifest.mission_path(path)?)?;
        let truth = crate::io::truth::Truth::of_fixture(path, &manifest, &mission)?;
        return Ok(MissionSource::new(manifest.name, vec![None], Box::new(move |_| Ok((mission.clone(), truth.clone())))));
    }
    let noisy = args.noise == NoiseArg::Thesis || args.noise_model.is_some();
    let seeds: Vec<Option<u64>> = match (&args.seeds, noisy) {
        (Some(s), true) => crate::studies::sweep::parse_seeds(s)?.into_iter().map(Some).collect(),
        (None, true) => vec![Some(0)],
        (Some(_), false) => bail!("--seeds: without noise (--noise thesis or --noise-model) every seed makes the same mission"),
        (None, false) => vec![None],
    };
    let trajectory = match &args.trajectory {
        Some(p) => read_trajectory(p)?,
        None => thesis_trajectory(),
    };
    let current = Current { north: args.current_north.clone(), east: args.current_east.clone() };
    current.parse_checked()?;
    let model = args.noise_model.as_ref().map(|p| crate::io::simulate::read_noise_model(p)).transpose()?;
    let label = format!("{}:{}", args.generator, model.as_ref().map(|_| "model".to_string()).unwrap_or_else(|| format!("{:?}", args.noise).to_lowercase()));
    let (generator, noise) = (args.generator, args.noise);
    if generator == GeneratorArg::SimLisp && model.is_some() {
        bail!("--noise-model applies only to --generator sim-ref");
    }
    let make = move |seed: Option<u64>| -> anyhow::Result<(crate::io::mission::Mission, crate::io::truth::Truth)> {
        Ok(match generator {
            GeneratorArg::SimLisp => {
                let thesis = if noise == NoiseArg::Thesis { ThesisNoise::Thesis } else { ThesisNoise::None };
                let m = sim_lisp(&trajectory, &current, thesis, seed.unwrap_or(0))?;
                let t = crate::io::truth::Truth::mission_fields(&m);
                (m, t)
            }
            GeneratorArg::SimRef => {
                let model = match &model {
                    Some(m) => sans_reference::noise::NoiseModel { seed: seed.unwrap_or(0), ..*m },
                    None if noise == NoiseArg::Thesis => sans_reference::noise::NoiseModel::thesis(seed.unwrap_or(0)),
                    None => Default::default(),
                };
                let (m, rows) = crate::io::simulate::sim_ref_with_truth(&trajectory, &current, &model, sans_reference::simulator::Clock::Exact)?;
                let positions = rows.iter().map(|(_, n, e)| Some((*n, *e))).collect();
                (m, crate::io::truth::Truth { source: crate::io::truth::TruthSource::File("the simulator's true track".into()), positions })
            }
        })
    };
    Ok(MissionSource::new(label, seeds, Box::new(make)))
}

fn sweep_merge(parts: &[PathBuf], out: &Path) -> anyhow::Result<i32> {
    anyhow::ensure!(!parts.is_empty(), "sweep merge: expected the parts to join");
    let texts: Vec<(String, String)> = parts.iter().map(|p| Ok((p.display().to_string(), crate::io::bounded::read_to_string(p, crate::io::bounded::LARGE)?))).collect::<anyhow::Result<_>>()?;
    let merged = crate::studies::sweep::merge(&texts)?;
    crate::studies::sweep::write(out, &merged)?;
    eprintln!("sans sweep merge: {} parts, {} rows -> {}", parts.len(), merged.lines().count() - 1, out.display());
    Ok(0)
}

fn reproduce(args: ReproduceArgs) -> anyhow::Result<i32> {
    let seeds = crate::studies::sweep::parse_seeds(&args.seeds)?;
    let bar = indicatif::ProgressBar::new(crate::studies::reproduce::steps());
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} ({elapsed})").expect("a valid template"));
    let claims = crate::render::reproduce_page::write(&args.out, &seeds, &bar);
    bar.finish_and_clear();
    let claims = claims?;
    for (k, c) in claims.iter().enumerate() {
        let quote: String = c.quote.chars().take(90).collect();
        println!("{:>2}. {:<10} {quote}…", k + 1, c.verdict);
    }
    eprintln!("sans reproduce: {} figures, {} claims over {} seeds -> {}", crate::studies::appendix_a::FIGURES.len() + 4, claims.len(), seeds.len(), args.out.join("index.html").display());
    Ok(0)
}

fn review(args: ReviewArgs) -> anyhow::Result<i32> {
    let reviewed = crate::render::review::review(&args.snapshots, &args.out)?;
    for r in &reviewed {
        match &r.moved {
            None => println!("{}: new (no accepted snapshot)", r.name),
            Some(moved) if moved.is_empty() => println!("{}: no sample moved (only the header or summary rows differ)", r.name),
            Some(moved) => {
                let said: Vec<String> = moved
                    .iter()
                    .map(|m| {
                        if m.largest.is_nan() {
                            format!("{} from t = {} s", m.column, m.from_time)
                        } else {
                            format!("{} by up to {:.4} from t = {} s ({} → {})", m.column, m.largest, m.from_time, m.accepted, m.pending)
                        }
                    })
                    .collect();
                println!("{}: {}", r.name, said.join("; "));
            }
        }
    }
    eprintln!("sans review: {} pending snapshots -> {}", reviewed.len(), args.out.join("index.html").display());
    Ok(0)
}

fn clean(args: CleanArgs) -> anyhow::Result<i32> {
    let (mut count, mut bytes) = (0, 0);
    for folder in &args.folders {
        anyhow::ensure!(folder.is_dir(), "{}: not a folder: expected a folder to clean", folder.display());
        let cleaned = crate::io::atomic::clean(folder, std::time::Duration::from_secs(args.min_age), args.max_depth)?;
        for path in &cleaned.removed {
            println!("removed {}", path.display());
        }
        count += cleaned.removed.len();
        bytes += cleaned.bytes;
    }
    println!("{count} temporaries removed ({bytes} bytes); those modified in the last {} s were kept", args.min_age);
    Ok(0)
}

fn tune(args: TuneArgs) -> anyhow::Result<i32> {
    let grid = crate::studies::sweep::Grid::parse(&args.grid)?;
    let implementation = lookup(&args.implementation)?;
    for g in grid.sets()? {
        g.check_known(&args.implementation, implementation.gain_names())?;
    }
    let training = crate::studies::sweep::parse_seeds(&args.seeds)?;
    let holdout = if args.holdout == "none" { vec![] } else { crate::studies::sweep::parse_seeds(&args.holdout)? };
    let trained: std::collections::HashSet<u64> = training.iter().copied().collect();
    anyhow::ensure!(holdout.iter().all(|s| !trained.contains(s)), "--holdout: seeds {} overlap the training seeds {}: a held-out check needs other draws", args.holdout, args.seeds);
    anyhow::ensure!(args.noise == NoiseArg::Thesis || args.noise_model.is_some(), "sans tune: without noise every seed makes the same mission; give --noise thesis or --noise-model");
    let missions_for = |seeds: &str| {
        let sweep = SweepArgs {
            merge: None,
            impls: vec![args.implementation.clone()],
            generator: args.generator,
            fixture: None,
            noise: args.noise,
            noise_model: args.noise_model.clone(),
            seeds: Some(seeds.to_string()),
            trajectory: args.trajectory.clone(),
            current_north: args.current_north.clone(),
            current_east: args.current_east.clone(),
            grid: String::new(),
            shard: "0/1".into(),
            threads: None,
            out: None,
        };
        mission_source(&sweep)?.all()
    };
    anyhow::ensure!(args.rounds <= crate::studies::tune::MAX_ROUNDS, "--rounds: {} is more than {} (each round halves the step)", args.rounds, crate::studies::tune::MAX_ROUNDS);
    let records = missions_for("0")?[0].mission.records.len() as u64;
    let held = (training.len() + holdout.len()) as u64 * records;
    anyhow::ensure!(
        held <= crate::studies::tune::MAX_HELD_RECORDS,
        "--seeds and --holdout: {} missions of {records} records is more than the {} records a tuning holds at once",
        training.len() + holdout.len(),
        crate::studies::tune::MAX_HELD_RECORDS
    );
    // The runs, refused before any: the grid, two neighbours per gain per round and for the
    // sensitivity, on every training mission; the optimum and the defaults held out.
    let evaluations = grid.count().saturating_add(2 * grid.axes.len() as u64 * (args.rounds as u64 + 1));
    let runs = evaluations.saturating_mul(training.len() as u64).saturating_add(2 * holdout.len() as u64);
    anyhow::ensure!(
        runs.saturating_mul(records) <= crate::studies::sweep::MAX_RECORDS,
        "--grid × --rounds × --seeds: about {runs} runs of {records} records is more than {} filter records for one tuning",
        crate::studies::sweep::MAX_RECORDS
    );
    let missions = missions_for(&args.seeds)?;
    let held_out = if holdout.is_empty() { vec![] } else { missions_for(&args.holdout)? };
    let study = crate::studies::tune::Study { implementation: &args.implementation, grid: &grid, objective: args.objective, rounds: args.rounds };
    let tuning = crate::studies::tune::tune(&study, &missions, &held_out)?;
    if let Some(out) = &args.out {
        crate::io::atomic::write_bytes(out, crate::studies::tune::csv(&tuning).as_bytes())?;
    }
    let dt = missions[0].mission.records.get(1).map_or(0.1, |r| r.time() - missions[0].mission.records[0].time());
    print!("{}", crate::studies::tune::report(&tuning, &grid, args.objective, missions.len(), dt));
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What `run` gathers as the blocks go by measures the run as `compare::metrics` measures
    /// the whole run on the whole mission, for a port of each language (several blocks of
    /// records and rows, three surfacings).
    #[test]
    fn the_accuracy_of_a_streamed_run_is_the_whole_runs() {
        let dir = tempfile::tempdir().unwrap();
        // Three surfacings, several blocks of records and rows.
        let n = 12_100;
        assert!(n > 2 * crate::io::states::ROWS_PER_BLOCK);
        let mission = crate::io::mission::Mission::from_fn(n, |k| {
            let mut record = crate::io::mission::level_record(k as f64 * 0.1, k % 4000 < 20);
            record[crate::io::mission::field::NORTH] = k as f64 * 0.05;
            record
        });
        let path = dir.path().join("m.dat");
        let mut text = vec![];
        crate::io::mission::write_records(crate::io::mission::Format::Dat, &mission.records, &mut text).unwrap();
        std::fs::write(&path, text).unwrap();
        for id in ["lisp-new", "cpp-new"] {
            let implementation = lookup(id).unwrap();
            let whole = implementation.run(&mission, &GainOverrides::default(), RunOptions::default()).unwrap();
            let expected = crate::judge::compare::metrics(&whole, &mission, &crate::io::truth::Truth::mission_fields(&mission));
            let accuracy = std::cell::RefCell::new(Accuracy::default());
            let (mut records, mut rows) = (|r: &[crate::io::mission::MissionRecord]| accuracy.borrow_mut().records(r), |r: &[crate::io::states::StateRow]| accuracy.borrow_mut().rows(r));
            let out = dir.path().join("s.csv");
            let (_, _, states) =
                crate::implementations::run_writing_states(implementation.as_ref(), (&path, &GainOverrides::default(), RunOptions::default()), &out, (&mut records, &mut rows)).unwrap();
            assert!(states.is_ok(), "{id}");
            let streamed = accuracy.into_inner().metrics();
            assert_eq!(streamed.before_fix_periods.len(), 3, "{id}");
            assert_eq!(streamed, expected, "{id}");
        }
    }
}
