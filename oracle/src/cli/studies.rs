//! `sweep`, `reproduce`, `review`, `clean` and `tune`.

use super::*;
use crate::io::atomic::Staged;
use crate::io::mission::Mission;
use crate::io::segments::TrajectorySegment;
use crate::io::simulate::sim_ref_with_truth;
use crate::io::truth::{Truth, TruthSource};
use crate::io::{atomic, bounded};
use crate::render::{reproduce_page, review};
use crate::studies::sweep::Grid;
use crate::studies::{appendix_a, reproduce, sweep};
use sans_reference::noise::NoiseModel;
use sans_reference::simulator::Clock;

pub(super) fn sweep(args: SweepArgs) -> anyhow::Result<i32> {
    if let Some(SweepCommand::Merge { parts, out }) = &args.merge {
        return sweep_merge(parts, out);
    }
    let out = args
        .out
        .clone()
        .context("--out: where to write the sweep (a CSV file, or - for standard output)")?;
    anyhow::ensure!(!args.impls.is_empty(), "--impls: expected at least one implementation");
    if let Some(twice) =
        args.impls.iter().enumerate().find_map(|(k, id)| args.impls[..k].contains(id).then_some(id))
    {
        bail!("--impls: `{twice}` is named twice");
    }
    let gains = Grid::parse(&args.grid)?.sets()?;
    for id in &args.impls {
        let implementation = lookup(id)?;
        for g in &gains {
            g.check_known(id, implementation.gain_names())?;
        }
    }
    let shard = sweep::parse_shard(&args.shard)?;
    let missions = mission_source(&args)?;
    let definition = sweep_definition(&args)?;
    let sweep = sweep::Sweep { implementations: args.impls.clone(), gains, missions, definition };
    let runs = sweep.runs_in(shard);
    // The size, refused before anything runs: every mission is as long as the first.
    let records = runs as u64 * sweep.missions.mission(0)?.mission.records.len() as u64;
    anyhow::ensure!(
        records <= sweep::MAX_RECORDS,
        "--seeds × --grid × --impls: {runs} runs of {} records each is more than {} filter records for one process: split it with --shard K/N",
        records / runs.max(1) as u64,
        sweep::MAX_RECORDS
    );
    let bar = indicatif::ProgressBar::new(runs as u64);
    let rows = with_threads(args.threads, || write_sweep(&sweep, shard, &out, &|| bar.inc(1)))??;
    bar.finish_and_clear();
    eprintln!(
        "sans sweep: {runs} runs (shard {}/{}), {rows} rows -> {}",
        shard.0,
        shard.1,
        out.display()
    );
    Ok(0)
}

/// Streams the sweep's rows to `out` (staged, all or nothing) or standard output (`-`).
pub(super) fn write_sweep(
    sweep: &sweep::Sweep,
    shard: (usize, usize),
    out: &Path,
    progress: &(dyn Fn() + Sync),
) -> anyhow::Result<usize> {
    if out.as_os_str() == "-" {
        return sweep.write(shard, progress, &mut std::io::stdout().lock());
    }
    let (mut rows, mut failure) = (0, None);
    let mut staged = Staged::new();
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
pub(super) fn sweep_definition(args: &SweepArgs) -> anyhow::Result<String> {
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
    let mut files: Vec<PathBuf> = [&args.noise_model, &args.trajectory, &args.fixture]
        .into_iter()
        .flatten()
        .cloned()
        .collect();
    if let Some(path) = &args.fixture {
        let manifest = Manifest::read(path)?;
        files.push(manifest.mission_path(path)?);
        files.extend(manifest.truth.as_ref().map(|t| path.with_file_name(t)));
    }
    for file in files {
        let bytes = bounded::read(&file, bounded::LARGE)?;
        definition += &format!(" {:x}", sha2::Sha256::digest(&bytes));
    }
    Ok(definition)
}

/// The most worker threads a study may ask for: far beyond any machine's cores, far below
/// what creating them would cost.
const MAX_THREADS: usize = 1024;

pub(super) fn with_threads<T: Send>(
    threads: Option<usize>,
    work: impl FnOnce() -> T + Send,
) -> anyhow::Result<T> {
    match threads {
        None => Ok(work()),
        Some(n) => {
            anyhow::ensure!(
                (1..=MAX_THREADS).contains(&n),
                "--threads: {n}: expected 1 to {MAX_THREADS} (this machine has {} cores)",
                std::thread::available_parallelism().map_or(1, |c| c.get())
            );
            Ok(rayon::ThreadPoolBuilder::new().num_threads(n).build()?.install(work))
        }
    }
}

/// The sweep's missions: one fixture's, or one per seed from a generator, each made when
/// its runs need it.
pub(super) fn mission_source(args: &SweepArgs) -> anyhow::Result<sweep::MissionSource> {
    use crate::studies::sweep::MissionSource;
    if let Some(path) = &args.fixture {
        anyhow::ensure!(
            args.seeds.is_none() && args.noise_model.is_none() && args.trajectory.is_none(),
            "--fixture brings its own mission: no --seeds, --noise-model or --trajectory"
        );
        let manifest = Manifest::read(path)?;
        let mission = read_mission(&manifest.mission_path(path)?)?;
        let truth = crate::io::truth::Truth::of_fixture(path, &manifest, &mission)?;
        return Ok(MissionSource::new(
            manifest.name,
            vec![None],
            Box::new(move |_| Ok((mission.clone(), truth.clone()))),
        ));
    }
    let noisy = args.noise == NoiseArg::Thesis || args.noise_model.is_some();
    let seeds: Vec<Option<u64>> = match (&args.seeds, noisy) {
        (Some(s), true) => sweep::parse_seeds(s)?.into_iter().map(Some).collect(),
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
    let model =
        args.noise_model.as_ref().map(|p| crate::io::simulate::read_noise_model(p)).transpose()?;
    let label = format!(
        "{}:{}",
        args.generator,
        model.as_ref().map(|_| "model".to_string()).unwrap_or_else(|| value_name(&args.noise))
    );
    let (generator, noise) = (args.generator, args.noise);
    if generator == GeneratorArg::SimLisp && model.is_some() {
        bail!("--noise-model applies only to --generator sim-ref");
    }
    let simulation = Simulation { generator, noise, model, trajectory, current };
    let make = move |seed: Option<u64>| simulation.mission(seed.unwrap_or(0));
    Ok(MissionSource::new(label, seeds, Box::new(make)))
}

/// How a sweep's missions are simulated: one per seed.
struct Simulation {
    generator: GeneratorArg,
    noise: NoiseArg,
    model: Option<NoiseModel>,
    trajectory: Vec<TrajectorySegment>,
    current: Current,
}

impl Simulation {
    fn mission(&self, seed: u64) -> anyhow::Result<(Mission, Truth)> {
        let thesis = self.noise == NoiseArg::Thesis;
        Ok(match self.generator {
            GeneratorArg::SimLisp => {
                let noise = if thesis { ThesisNoise::Thesis } else { ThesisNoise::None };
                let m = sim_lisp(&self.trajectory, &self.current, noise, seed)?;
                let t = Truth::mission_fields(&m);
                (m, t)
            }
            GeneratorArg::SimRef => {
                let model = match &self.model {
                    Some(m) => NoiseModel { seed, ..*m },
                    None if thesis => NoiseModel::thesis(seed),
                    None => Default::default(),
                };
                let (m, rows) =
                    sim_ref_with_truth(&self.trajectory, &self.current, &model, Clock::Exact)?;
                let positions = rows.iter().map(|(_, n, e)| Some((*n, *e))).collect();
                let source = TruthSource::File("the simulator's true track".into());
                (m, Truth { source, positions })
            }
        })
    }
}

pub(super) fn sweep_merge(parts: &[PathBuf], out: &Path) -> anyhow::Result<i32> {
    anyhow::ensure!(!parts.is_empty(), "sweep merge: expected the parts to join");
    let texts: Vec<(String, String)> = parts
        .iter()
        .map(|p| Ok((p.display().to_string(), bounded::read_to_string(p, bounded::LARGE)?)))
        .collect::<anyhow::Result<_>>()?;
    let merged = sweep::merge(&texts)?;
    sweep::write(out, &merged)?;
    eprintln!(
        "sans sweep merge: {} parts, {} rows -> {}",
        parts.len(),
        merged.lines().count() - 1,
        out.display()
    );
    Ok(0)
}

/// The most seeds `reproduce` takes: each holds about 0.6 MB of results until the page is
/// written, so 5 000 is about 3 GB.
const MAX_REPRODUCE_SEEDS: usize = 5000;

pub(super) fn reproduce(args: ReproduceArgs) -> anyhow::Result<i32> {
    let seeds = sweep::parse_seeds(&args.seeds)?;
    anyhow::ensure!(
        seeds.len() <= MAX_REPRODUCE_SEEDS,
        "--seeds: {} seeds is more than {MAX_REPRODUCE_SEEDS} (each holds about 0.6 MB of results until the page is written): take fewer",
        seeds.len()
    );
    let bar = indicatif::ProgressBar::new(reproduce::steps());
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} {msg} ({elapsed})")
            .expect("a valid template"),
    );
    let claims = reproduce_page::write(&args.out, &seeds, &bar);
    bar.finish_and_clear();
    let claims = claims?;
    for (k, c) in claims.iter().enumerate() {
        outln!("{:>2}. {:<10} {}", k + 1, c.verdict(), reproduce_page::cut(c.quote, 90))?;
        for p in c.parts.iter().filter(|_| c.parts.len() > 1) {
            let counted = if p.excluded.is_some() { ", not counted" } else { "" };
            outln!("    {:<10}   {}{counted}", p.verdict, p.label)?;
        }
    }
    outln!("{}", crate::studies::claims::tally(&claims))?;
    eprintln!(
        "sans reproduce: {} figures, {} claims over {} seeds -> {}",
        appendix_a::FIGURES.len() + 4,
        claims.len(),
        seeds.len(),
        args.out.join("index.html").display()
    );
    Ok(0)
}

pub(super) fn review(args: ReviewArgs) -> anyhow::Result<i32> {
    use review::Changes;
    if args.accept || args.reject {
        let decided = review::decide(&args.snapshots, args.accept)?;
        let word = if args.accept { "accepted" } else { "rejected" };
        for name in &decided {
            outln!("{name}: {word}")?;
        }
        if decided.is_empty() {
            outln!("no pending snapshot under {}", args.snapshots.display())?;
        }
        return Ok(0);
    }
    let reviewed = review::review(&args.snapshots, &args.out)?;
    for r in &reviewed {
        match &r.changes {
            Changes::New => outln!("{}: new (no accepted snapshot)", r.name)?,
            Changes::Resized(resized) if resized.is_empty() => {
                outln!("{}: no tolerance changed (only the header differs)", r.name)?
            }
            Changes::Resized(resized) => {
                let said: Vec<String> = resized.iter().map(|r| r.said()).collect();
                outln!("{}: tolerance {}", r.name, said.join("; "))?;
            }
            Changes::Moved(moved) if moved.is_empty() => {
                outln!("{}: no sample moved (only the header or summary rows differ)", r.name)?
            }
            Changes::Moved(moved) => {
                let said: Vec<String> = moved
                    .iter()
                    .map(|m| {
                        if m.largest.is_nan() {
                            format!("{} from t = {} s", m.column, m.from_time)
                        } else {
                            format!(
                                "{} by up to {:.4} from t = {} s ({} → {})",
                                m.column, m.largest, m.from_time, m.accepted, m.pending
                            )
                        }
                    })
                    .collect();
                outln!("{}: {}", r.name, said.join("; "))?;
            }
        }
    }
    eprintln!(
        "sans review: {} pending snapshots -> {}",
        reviewed.len(),
        args.out.join("index.html").display()
    );
    Ok(0)
}

pub(super) fn clean(args: CleanArgs) -> anyhow::Result<i32> {
    let (mut count, mut bytes) = (0, 0);
    for folder in &args.folders {
        anyhow::ensure!(
            folder.is_dir(),
            "{}: not a folder: expected a folder to clean",
            folder.display()
        );
        let cleaned =
            atomic::clean(folder, std::time::Duration::from_secs(args.min_age), args.max_depth)?;
        for path in &cleaned.removed {
            outln!("removed {}", path.display())?;
        }
        count += cleaned.removed.len();
        bytes += cleaned.bytes;
    }
    outln!(
        "{count} temporaries removed ({bytes} bytes); those modified in the last {} s were kept",
        args.min_age
    )?;
    Ok(0)
}

pub(super) fn tune(args: TuneArgs) -> anyhow::Result<i32> {
    use crate::studies::tune;
    let mut grid = sweep::Grid::parse(&args.grid)?;
    tune::tunable(&grid)?;
    let implementation = lookup(&args.implementation)?;
    // The LISP's angle-error-gain is its K2 too (`GainOverrides::as_read_by`): a K1 tuned
    // alone tunes both, and the report says so as the tie it is.
    let profile = crate::registry::makeup(&args.implementation).map(|m| m.defaults);
    let names =
        |n: &str| grid.axes.iter().any(|(a, _)| a == n) || grid.ties.iter().any(|(t, _)| t == n);
    if profile == Some(sans_reference::Profile::Lisp) && names("k1") && !names("k2") {
        grid.ties.push(("k2".to_string(), "k1".to_string()));
    }
    for g in grid.sets()? {
        g.check_known(&args.implementation, implementation.gain_names())?;
    }
    let (training, holdout) = tune_seeds(&args)?;
    let missions_for = |seeds: &str| mission_source(&tune_sweep_args(&args, seeds))?.all();
    let records = missions_for("0")?[0].mission.records.len() as u64;
    check_tune_size(&args, &grid, training.len() as u64, holdout.len() as u64, records)?;
    let missions = missions_for(&args.seeds)?;
    let held_out = if holdout.is_empty() { vec![] } else { missions_for(&args.holdout)? };
    let study = tune::Study {
        implementation: &args.implementation,
        grid: &grid,
        objective: args.objective,
        rounds: args.rounds,
    };
    let tuning = tune::tune(&study, &missions, &held_out)?;
    if !tuning.best.median.is_finite() {
        // A run that stops or goes non-finite scores +∞: no gain set was ever measured.
        eprintln!(
            "sans tune: every evaluation of --grid {} on {} was non-finite (each gain set's runs stopped or their state left the finite numbers): no gains to choose; nothing written",
            args.grid, args.implementation
        );
        return Ok(1);
    }
    if let Some(out) = &args.out {
        atomic::write_bytes(out, tune::csv(&tuning).as_bytes())?;
    }
    let records = &missions[0].mission.records;
    let dt = records.get(1).map_or(0.1, |r| r.time() - records[0].time());
    out!("{}", tune::report(&tuning, &grid, args.objective, missions.len(), dt))?;
    Ok(0)
}

/// The training and held-out seeds, which must differ (a held-out check needs other draws),
/// noise to make them differ, and the rounds bounded.
fn tune_seeds(args: &TuneArgs) -> anyhow::Result<(Vec<u64>, Vec<u64>)> {
    let training = sweep::parse_seeds(&args.seeds)?;
    let holdout = if args.holdout == "none" { vec![] } else { sweep::parse_seeds(&args.holdout)? };
    let trained: std::collections::HashSet<u64> = training.iter().copied().collect();
    anyhow::ensure!(
        holdout.iter().all(|s| !trained.contains(s)),
        "--holdout: seeds {} overlap the training seeds {}: a held-out check needs other draws",
        args.holdout,
        args.seeds
    );
    anyhow::ensure!(
        args.noise == NoiseArg::Thesis || args.noise_model.is_some(),
        "sans tune: without noise every seed makes the same mission; give --noise thesis or \
         --noise-model"
    );
    let max_rounds = crate::studies::tune::MAX_ROUNDS;
    anyhow::ensure!(
        args.rounds <= max_rounds,
        "--rounds: {} is more than {max_rounds} (each round halves the step)",
        args.rounds
    );
    Ok((training, holdout))
}

/// The sweep whose missions a tuning trains on: the tuning's own mission flags and `seeds`.
fn tune_sweep_args(args: &TuneArgs, seeds: &str) -> SweepArgs {
    SweepArgs {
        exec: args.exec.clone(),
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
    }
}

/// Refused before any run: the missions held at once, and the runs (the grid, two
/// neighbours per gain per round and for the sensitivity, on every training mission; the
/// optimum and the defaults held out).
fn check_tune_size(
    args: &TuneArgs,
    grid: &sweep::Grid,
    training: u64,
    holdout: u64,
    records: u64,
) -> anyhow::Result<()> {
    use crate::studies::tune::MAX_HELD_RECORDS;
    anyhow::ensure!(
        (training + holdout) * records <= MAX_HELD_RECORDS,
        "--seeds and --holdout: {} missions of {records} records is more than the \
         {MAX_HELD_RECORDS} records a tuning holds at once",
        training + holdout
    );
    let evaluations =
        grid.count().saturating_add(2 * grid.axes.len() as u64 * (args.rounds as u64 + 1));
    let runs = evaluations.saturating_mul(training).saturating_add(2 * holdout);
    anyhow::ensure!(
        runs.saturating_mul(records) <= sweep::MAX_RECORDS,
        "--grid × --rounds × --seeds: about {runs} runs of {records} records is more than {} \
         filter records for one tuning",
        sweep::MAX_RECORDS
    );
    Ok(())
}
