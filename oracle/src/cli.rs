//! The `sans` command line.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::{Parser, Subcommand, ValueEnum};

use crate::gains::Gains;
use crate::implementations::{lookup, RunOptions};
use crate::manifest::{Currents, Manifest, Noise, Units};
use crate::mission::{read_mission, write_mission};
use crate::segments::{read_trajectory, thesis_trajectory};
use crate::simulate::{sim_lisp, Current, ThesisNoise};
use crate::states::write_states;

#[derive(Parser, Debug)]
#[command(name = "sans", version, about = "SANS navigation-filter conformance suite")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Generate a mission (traject.dat or CSV).
    Simulate(SimulateArgs),
    /// Run one implementation on a mission and write its state trajectory.
    Run(RunArgs),
}

#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseArg {
    None,
    Thesis,
}

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Mission generator.
    #[arg(long, default_value = "sim-lisp")]
    pub generator: String,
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
    #[arg(long, default_value_t = 1)]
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
    /// Implementation id: lisp-new, lisp-old, cpp-new, cpp-old, ref-new, ref-old (with
    /// --profile, or written `ref-new:lisp`).
    #[arg(long = "impl")]
    pub implementation: String,
    /// For ref-new / ref-old: whose semantics to follow (lisp, cpp, clean).
    #[arg(long)]
    pub profile: Option<String>,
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

/// Runs the command line; returns the process exit code.
pub fn main() -> i32 {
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
            1
        }
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<i32> {
    match cli.command {
        Command::Simulate(args) => simulate(args),
        Command::Run(args) => run(args),
    }
}

fn simulate(args: SimulateArgs) -> anyhow::Result<i32> {
    let trajectory = match &args.trajectory {
        Some(path) => read_trajectory(path)?,
        None => thesis_trajectory(),
    };
    let current = Current { north: args.current_north.clone(), east: args.current_east.clone() };
    let (north, east) = current.parse_checked()?;
    crate::mission::Format::from_path(&args.out)?;
    let (mission, noise) = match args.generator.as_str() {
        "sim-lisp" => {
            let noise = match args.noise {
                NoiseArg::None => ThesisNoise::None,
                NoiseArg::Thesis => ThesisNoise::Thesis,
            };
            let noise_manifest = Noise {
                model: format!("{:?}", args.noise).to_lowercase(),
                seed: (noise == ThesisNoise::Thesis).then_some(args.seed),
                rng: (noise == ThesisNoise::Thesis).then(|| "ChaCha8 (rand_chacha 0.3) seed_from_u64, gen_range(0..limit) as f32".to_string()),
            };
            (sim_lisp(&trajectory, &current, noise, args.seed)?, noise_manifest)
        }
        other => bail!("--generator: unknown generator `{other}`; known: sim-lisp"),
    };
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    write_mission(&args.out, &mission)?;
    if let Some(manifest_path) = &args.manifest {
        let manifest = simulate_manifest(&args, manifest_path, north, east, noise)?;
        crate::atomic::write_bytes(manifest_path, manifest.to_toml().as_bytes())?;
    }
    eprintln!(
        "sans simulate: {} records, {} GPS fixes -> {}",
        mission.records.len(),
        mission.records.iter().filter(|r| r.gps_fix()).count(),
        args.out.display()
    );
    Ok(0)
}

fn simulate_manifest(args: &SimulateArgs, manifest_path: &Path, north: f64, east: f64, noise: Noise) -> anyhow::Result<Manifest> {
    let dir = manifest_path.parent().unwrap_or(Path::new("."));
    let out_dir = args.out.parent().unwrap_or(Path::new("."));
    if dir.canonicalize().ok() != out_dir.canonicalize().ok() {
        bail!("--manifest must be written beside the mission (--out)");
    }
    let name = match &args.name {
        Some(n) => n.clone(),
        None => dir.canonicalize()?.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
    };
    let mut command = format!(
        "sans simulate --generator {} --current-north {} --current-east {} --noise {}",
        args.generator,
        args.current_north,
        args.current_east,
        format!("{:?}", args.noise).to_lowercase()
    );
    if args.noise != NoiseArg::None {
        command += &format!(" --seed {}", args.seed);
    }
    Ok(Manifest {
        name,
        origin: format!("generated: {command}"),
        mission: args.out.file_name().context("--out names a file")?.to_string_lossy().into_owned(),
        generator: args.generator.clone(),
        units: Units::default(),
        currents: Some(Currents { north, east }),
        noise,
        trajectory: args.trajectory.as_ref().map(|t| t.display().to_string()),
        notes: args.notes.clone(),
        licence: None,
        mapping: None,
        sources: Default::default(),
        heading: None,
        truth: None,
    })
}

/// `--impl ref-new --profile lisp` is `ref-new:lisp`.
pub fn implementation_id(implementation: &str, profile: Option<&str>) -> anyhow::Result<String> {
    match profile {
        None => Ok(implementation.to_string()),
        Some(p) if (implementation == "ref-new" || implementation == "ref-old") => {
            if !["lisp", "cpp", "clean"].contains(&p) {
                bail!("--profile: expected lisp, cpp or clean, found `{p}`");
            }
            Ok(format!("{implementation}:{p}"))
        }
        Some(_) => bail!("--profile applies only to ref-new and ref-old, not `{implementation}`"),
    }
}

fn run(args: RunArgs) -> anyhow::Result<i32> {
    let implementation = lookup(&implementation_id(&args.implementation, args.profile.as_deref())?)?;
    let id = implementation.id();
    let gains = Gains::parse(&args.gains)?;
    gains.check_known(&id, implementation.gain_names())?;
    let is_lisp = id.starts_with("lisp");
    let is_cpp = id.starts_with("cpp");
    if args.estimate.is_some() && !is_lisp {
        bail!("--estimate: only the LISP implementations write estimate.dat");
    }
    if args.script.is_some() && !is_cpp {
        bail!("--script: only the C++ implementations write postScrp");
    }
    let mission = read_mission(&args.mission)?;
    let options = RunOptions { script: args.script.is_some(), estimate: args.estimate.is_some() };
    let run = implementation.run(&mission, &gains, options)?;
    if let Some(failure) = &run.failure {
        eprintln!("error: {id} stopped at {failure}; nothing written");
        return Ok(1);
    }
    write_states_file(&args.out, &run.states)?;
    if let (Some(path), Some(bytes)) = (&args.estimate, &run.artifacts.estimate) {
        crate::atomic::write_bytes(path, bytes)?;
    }
    if let (Some(path), Some(bytes)) = (&args.script, &run.artifacts.script) {
        crate::atomic::write_bytes(path, bytes)?;
    }
    use std::io::Write;
    std::io::stdout().write_all(&run.artifacts.console_out)?;
    std::io::stderr().write_all(&run.artifacts.console_err)?;
    for event in &run.events {
        eprintln!("{} {id}: {event}", if event.is_error() { "error:" } else { "note:" });
    }
    eprintln!("sans run: {id}: {} rows -> {}", run.states.rows.len(), args.out.display());
    Ok(if run.events.iter().any(|e| e.is_error()) { 1 } else { 0 })
}

/// Writes a state CSV atomically.
pub fn write_states_file(path: &Path, states: &crate::states::StateTrajectory) -> anyhow::Result<()> {
    crate::atomic::write_atomically(path, |out| write_states(states, out))
}
