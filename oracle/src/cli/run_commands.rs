//! `simulate` and `run`: a mission made, one implementation run on it.

use super::*;
use crate::io::atomic::Staged;
use crate::io::mission::Format;
use crate::io::truth::TruthSource;
use crate::io::{atomic, mission, simulate, states, truth};
use crate::judge::compare;
use crate::{recorded, registry};

pub(super) fn simulate(args: SimulateArgs) -> anyhow::Result<i32> {
    let trajectory = match &args.trajectory {
        Some(path) => read_trajectory(path)?,
        None => thesis_trajectory(),
    };
    let current = Current { north: args.current_north.clone(), east: args.current_east.clone() };
    let (north, east) = current.parse_checked()?;
    Format::from_path(&args.out)?;
    if args.generator != GeneratorArg::SimRef
        && (args.noise_model.is_some() || args.clock != ClockArg::Exact)
    {
        bail!("--noise-model and --clock apply only to --generator sim-ref");
    }
    let (mission, noise, truth) = match args.generator {
        GeneratorArg::SimLisp => {
            let noise = match args.noise {
                NoiseArg::None => ThesisNoise::None,
                NoiseArg::Thesis => ThesisNoise::Thesis,
            };
            let noise_manifest = Noise {
                model: value_name(&args.noise),
                seed: (noise == ThesisNoise::Thesis).then_some(args.seed),
                rng: (noise == ThesisNoise::Thesis).then(|| {
                    "ChaCha8 (rand_chacha 0.3) seed_from_u64, gen_range(0..limit) as f32"
                        .to_string()
                }),
            };
            (sim_lisp(&trajectory, &current, noise, args.seed)?, noise_manifest, None)
        }
        GeneratorArg::SimRef => {
            let clock = match args.clock {
                ClockArg::Exact => sans_reference::simulator::Clock::Exact,
                ClockArg::Lisp => sans_reference::simulator::Clock::LispSingleSum,
            };
            let (model, noise_manifest) = sim_ref_noise(&args)?;
            let (mission, truth) =
                simulate::sim_ref_with_truth(&trajectory, &current, &model, clock)?;
            (mission, noise_manifest, Some(truth))
        }
    };
    // The manifest is made (and checked) before anything is written.
    let manifest = args
        .manifest
        .as_ref()
        .map(|path| simulate_manifest(&args, path, north, east, noise, truth.is_some()))
        .transpose()?;
    write_simulation(&args, &mission, truth.as_deref(), manifest.as_ref())?;
    eprintln!(
        "sans simulate: {} records, {} GPS fixes -> {}",
        mission.records.len(),
        mission.records.iter().filter(|r| r.gps_fix()).count(),
        args.out.display()
    );
    Ok(0)
}

/// `sim-ref`'s sensor model and how the manifest records it.
pub(super) fn sim_ref_noise(
    args: &SimulateArgs,
) -> anyhow::Result<(sans_reference::noise::NoiseModel, Noise)> {
    let rng = || Some("ChaCha8 (rand_chacha 0.3), one stream per sensor".to_string());
    Ok(match (&args.noise_model, args.noise) {
        (Some(_), NoiseArg::Thesis) => bail!("--noise-model and --noise thesis are exclusive"),
        (Some(path), NoiseArg::None) => {
            let model = simulate::read_noise_model(path)?;
            let name =
                path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            (model, Noise { model: name, seed: Some(model.seed), rng: rng() })
        }
        (None, NoiseArg::Thesis) => (
            sans_reference::noise::NoiseModel::thesis(args.seed),
            Noise { model: "thesis".into(), seed: Some(args.seed), rng: rng() },
        ),
        (None, NoiseArg::None) => (
            sans_reference::noise::NoiseModel::default(),
            Noise { model: "none".into(), seed: None, rng: None },
        ),
    })
}

/// Writes the mission, and with `--manifest` the manifest and the truth beside it: all or
/// nothing, never over an input.
pub(super) fn write_simulation(
    args: &SimulateArgs,
    mission: &mission::Mission,
    truth: Option<&[(f64, f64, f64)]>,
    manifest: Option<&Manifest>,
) -> anyhow::Result<()> {
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let truth_path = args
        .manifest
        .as_ref()
        .zip(manifest.and_then(|m| m.truth.as_ref()))
        .map(|(p, file)| p.with_file_name(file));
    let format = Format::from_path(&args.out)?;
    let mut staged = Staged::new();
    staged.add(&args.out, |out| mission::write_records(format, &mission.records, out))?;
    if let (Some(path), Some(truth)) = (&truth_path, truth) {
        staged.add(path, |out| recorded::write_truth_rows(truth, out))?;
    }
    if let (Some(manifest_path), Some(manifest)) = (&args.manifest, manifest) {
        staged.add_bytes(manifest_path, manifest.to_toml().as_bytes())?;
    }
    staged.commit()?;
    Ok(())
}

pub(super) fn simulate_manifest(
    args: &SimulateArgs,
    manifest_path: &Path,
    north: f64,
    east: f64,
    noise: Noise,
    has_truth: bool,
) -> anyhow::Result<Manifest> {
    let dir = manifest_path.parent().unwrap_or(Path::new("."));
    let out_dir = args.out.parent().unwrap_or(Path::new("."));
    if dir.canonicalize().ok() != out_dir.canonicalize().ok() {
        bail!("--manifest must be written beside the mission (--out)");
    }
    let name = match &args.name {
        Some(n) => n.clone(),
        None => dir
            .canonicalize()?
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
    };
    let mut command = format!(
        "sans simulate --generator {} --current-north {} --current-east {} --noise {}",
        args.generator,
        args.current_north,
        args.current_east,
        value_name(&args.noise)
    );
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
        coverage: None,
        heading: None,
        truth: has_truth.then(|| "truth.csv".to_string()),
        speed: None,
        dropped: Default::default(),
        gains: vec![],
    })
}

/// `--impl ref-new --profile lisp` is `ref-new:lisp`.
pub fn implementation_id(implementation: &str, profile: Option<&str>) -> anyhow::Result<String> {
    let bases = [sans_reference::Variant::New, sans_reference::Variant::Original]
        .map(crate::implementations::reference_base);
    let profiles = [
        sans_reference::Profile::Lisp,
        sans_reference::Profile::Cpp,
        sans_reference::Profile::Clean,
    ]
    .map(|p| p.name());
    match profile {
        None => Ok(implementation.to_string()),
        Some(p) if bases.contains(&implementation) => {
            if !profiles.contains(&p) {
                bail!("--profile: expected {}, found `{p}`", profiles.join(", "));
            }
            Ok(format!("{implementation}:{p}"))
        }
        Some(_) => {
            bail!("--profile applies only to {}, not `{implementation}`", bases.join(" and "))
        }
    }
}

pub(super) fn run(args: RunArgs) -> anyhow::Result<i32> {
    let profile = args.profile.map(|p| value_name(&p));
    let implementation = lookup(&implementation_id(&args.implementation, profile.as_deref())?)?;
    let id = implementation.id();
    let gains = GainOverrides::parse(&args.gains)?;
    gains.check_known(&id, implementation.gain_names())?;
    let writes = registry::entry(&id)?.writes;
    if args.estimate.is_some() && !writes.estimate {
        bail!("--estimate: only the LISP implementations write estimate.dat, not {id}");
    }
    if args.script.is_some() && !writes.script {
        bail!("--script: only the C++ implementations write postScrp, not {id}");
    }
    let options = RunOptions {
        script: args.script.is_some(),
        estimate: args.estimate.is_some(),
        gps_log: false,
    };
    // Both are called on the filter's thread, one as it takes records, one as it gives rows.
    let (accuracy, measure) = (std::cell::RefCell::new(Accuracy::default()), !args.quiet);
    let records_read = std::cell::Cell::new(0usize);
    let mut records = |r: &[mission::MissionRecord]| {
        records_read.set(records_read.get() + r.len());
        if measure {
            accuracy.borrow_mut().records(r)
        }
    };
    let mut rows = |r: &[states::StateRow]| {
        if measure {
            accuracy.borrow_mut().rows(r)
        }
    };
    let (run, seen, states) = crate::implementations::run_writing_states(
        implementation.as_ref(),
        (&args.mission, &gains, options),
        &args.out,
        (&mut records, &mut rows),
    )?;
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
    let to = if args.out.as_os_str() == "-" {
        "standard output".to_string()
    } else {
        args.out.display().to_string()
    };
    eprintln!("sans run: {id}: {} rows -> {to}", seen.rows);
    if measure {
        eprintln!("{}", accuracy.into_inner().line());
    }
    Ok(if run.events.iter().any(|e| e.is_error()) { EXIT_DISAGREE } else { 0 })
}

/// Whether a run's states may be written: it did not stop, and every value is finite (else
/// the error, naming the record by its mission line, is printed).
pub(super) fn usable(
    id: &str,
    run: &crate::implementations::Run,
    seen: &crate::implementations::Seen,
    mission_path: &Path,
) -> bool {
    let at = |index: usize| {
        format!(
            "record {} ({}:{})",
            index + 1,
            mission_path.display(),
            mission_line(mission_path, index)
        )
    };
    if let Some(failure) = &run.failure {
        eprintln!(
            "error: {id} stopped at {}, t = {}: {}; nothing written",
            at(failure.index),
            failure.time,
            failure.message
        );
        return false;
    }
    if let Some((index, column, value)) = seen.first_non_finite {
        eprintln!(
            "error: {id}: state column `{column}` is {value} at {}; nothing written",
            at(index)
        );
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
pub(super) fn write_run(
    args: &RunArgs,
    run: &crate::implementations::Run,
    states: crate::implementations::StatesOut,
) -> anyhow::Result<()> {
    use crate::implementations::StatesOut;
    use std::io::Write;
    let (mut staged, text) = match states {
        StatesOut::Staged(staged) => (staged, None),
        StatesOut::Text(text) => (Staged::new(), Some(text)),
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
/// [`fix`](compare::fix), each row's [`position`](compare::position).
#[derive(Default)]
pub(super) struct Accuracy {
    truth: Vec<Option<(f64, f64)>>,
    fixes: Vec<(f64, bool, f64)>,
    positions: Vec<Option<(f64, f64)>>,
}

impl Accuracy {
    pub(super) fn records(&mut self, records: &[mission::MissionRecord]) {
        self.truth.extend(records.iter().map(truth::mission_position));
        self.fixes.extend(records.iter().map(compare::fix));
    }

    pub(super) fn rows(&mut self, rows: &[states::StateRow]) {
        self.positions.extend(rows.iter().map(compare::position));
    }

    /// The run's metrics against the mission's own position fields.
    pub(super) fn metrics(self) -> compare::Metrics {
        let truth = truth::Truth { source: TruthSource::MissionFields, positions: self.truth };
        compare::metrics_of(&self.positions, &self.fixes, &truth)
    }

    /// `run`'s one line of navigation accuracy against the mission's own position fields.
    fn line(self) -> String {
        let m = self.metrics();
        let before: Vec<String> =
            m.before_fix_periods.iter().map(|(t, e)| format!("{e:.2} ({t:.0} s)")).collect();
        let before = if before.is_empty() { "–".to_string() } else { before.join(", ") };
        format!("accuracy against the mission's position fields, submerged: rms {:.2} ft, max {:.2} ft; before each surfacing {before} ft", m.rms, m.max)
    }
}

/// The 1-based line of record `index` of a mission file (a CSV has its header first).
pub(super) fn mission_line(path: &Path, index: usize) -> usize {
    match Format::from_path(path) {
        Ok(Format::Csv) => index + 2,
        _ => index + 1,
    }
}

/// Writes a state CSV atomically.
pub fn write_states_file(path: &Path, states: &states::StateTrajectory) -> anyhow::Result<()> {
    atomic::write_atomically(path, |out| write_states(states, out))
}
