//! `sans check`: every fixture × every pair of implementations that must agree, with a report
//! folder of plots.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use rayon::prelude::*;

use crate::implementations::{Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::manifest::{discover_fixtures, GainSet, Manifest};
use crate::io::mission::{read_mission, Mission};
use crate::io::states::column;
use crate::io::truth::Truth;
use crate::judge::compare::{compare_shadowed, feedback, metrics, Metrics, PairResult};
use crate::judge::negative::{run_controls, Control};
use crate::judge::shadow::Shadow;
use crate::registry::lookup;
use crate::registry::ToleranceClass;
use crate::render::plots::{LineStyle, Plot, Series};

/// One fixture's results.
pub struct FixtureResult {
    pub name: String,
    pub manifest_path: PathBuf,
    pub pairs: Vec<PairResult>,
    /// Each pair's shadow under the defaults (in the order of `pairs`).
    pub shadows: Vec<Option<Shadow>>,
    /// Every implementation's run and navigation metrics, by id.
    pub runs: Runs,
    /// Each negative control against each port: (port, control, result); every one must
    /// disagree.
    pub controls: Vec<(String, Control, PairResult)>,
    /// What the navigation errors are measured against.
    pub truth: Truth,
    /// The fixture's named gain sets (`[[gains]]`), each with every must-agree pair's result.
    pub gain_sets: Vec<GainSetResult>,
}

/// Every must-agree pair under one of a fixture's gain sets, and each run's navigation error.
pub struct GainSetResult {
    pub set: GainSet,
    pub pairs: Vec<PairResult>,
    /// Each run's navigation metrics, with where it stopped if it did.
    pub metrics: Vec<(String, Option<crate::implementations::Failure>, Metrics)>,
}

impl FixtureResult {
    /// Negative controls that were not rejected.
    pub fn controls_passed(&self) -> impl Iterator<Item = &(String, Control, PairResult)> {
        self.controls.iter().filter(|c| c.2.agrees())
    }

    /// Every pair compared, under the defaults and each gain set, with the set's name.
    pub fn all_pairs(&self) -> impl Iterator<Item = (Option<&str>, &PairResult)> {
        let sets = self.gain_sets.iter().flat_map(|g| g.pairs.iter().map(move |p| (Some(g.set.name.as_str()), p)));
        self.pairs.iter().map(|p| (None, p)).chain(sets)
    }

    /// The run of implementation `id` (every checked id ran).
    pub fn run(&self, id: &str) -> &Run {
        &self.runs.iter().find(|r| r.0 == id).unwrap_or_else(|| panic!("{id} did not run on {}", self.name)).1
    }
}

/// A pair that must agree, with its tolerance class.
pub type Pair = (String, String, ToleranceClass);

/// The pairs `check` compares: every registered must-agree pair, then each outside
/// implementation named (`--impl exec:NAME`) with the reference profile it claims.
pub fn pairs_to_check(outside: &[String]) -> anyhow::Result<Vec<Pair>> {
    let mut pairs: Vec<Pair> = crate::registry::must_agree_pairs().into_iter().map(|(a, b, c)| (a.to_string(), b.to_string(), c)).collect();
    for id in outside {
        let entry = crate::registry::entry(id)?;
        let (twin, class) = entry.twin.clone().with_context(|| format!("--impl {id}: it must agree with nothing; `check` compares pairs that must agree"))?;
        anyhow::ensure!(!pairs.iter().any(|p| p.0 == entry.id), "--impl {id}: given twice or already checked");
        pairs.push((entry.id.clone(), twin, class));
    }
    Ok(pairs)
}

/// The implementations `check` runs: both sides of every pair, once each.
pub fn checked_ids(pairs: &[Pair]) -> Vec<&str> {
    let mut ids = vec![];
    for (a, b, _) in pairs {
        for id in [a.as_str(), b.as_str()] {
            if !ids.contains(&id) {
                ids.push(id);
            }
        }
    }
    ids
}

/// Each implementation's run and its navigation metrics, by id.
pub type Runs = Vec<(String, Run, Metrics)>;

/// Every checked implementation run on `mission` with `gains`, and every pair compared, each
/// with its shadow (measured once, reusing the reference's own run).
fn run_pairs(mission: &Mission, gains: &GainOverrides, truth: &Truth, pairs: &[Pair]) -> anyhow::Result<(Runs, Vec<PairResult>, Vec<Option<Shadow>>)> {
    let mut runs: Runs = vec![];
    for id in checked_ids(pairs) {
        let run = lookup(id)?.run(mission, gains, RunOptions::default())?;
        let m = metrics(&run, mission, truth);
        runs.push((id.to_string(), run, m));
    }
    let get = |id: &str| &runs.iter().find(|r| r.0 == id).expect("ran").1;
    let shadows: Vec<Option<Shadow>> = pairs.iter().map(|(a, b, class)| Shadow::of_pair_reusing(a, b, *class, gains, mission, Some(get(b)))).collect();
    let results = pairs.iter().zip(&shadows).map(|((a, b, class), shadow)| compare_shadowed((a, get(a)), (b, get(b)), *class, gains, mission, shadow.as_ref())).collect();
    Ok((runs, results, shadows))
}

/// Every pair under each gain set (no negative controls: those run once, under the
/// defaults).
pub fn check_gain_sets(mission: &Mission, truth: &Truth, sets: &[GainSet], pairs: &[Pair]) -> anyhow::Result<Vec<GainSetResult>> {
    let one = |set: &GainSet| -> anyhow::Result<GainSetResult> {
        let (runs, results, _) = run_pairs(mission, &set.gains()?, truth, pairs).with_context(|| format!("gain set `{}`", set.name))?;
        let metrics = runs.into_iter().map(|(id, run, m)| (id, run.failure, m)).collect();
        Ok(GainSetResult { set: set.clone(), pairs: results, metrics })
    };
    in_order(sets.par_iter().map(one).collect())
}

/// The results in their order, or the first error in that order (whichever thread finished
/// first), so that a parallel check reports what a sequential one would.
pub fn in_order<T>(results: Vec<anyhow::Result<T>>) -> anyhow::Result<Vec<T>> {
    results.into_iter().collect()
}

/// Checks one mission: every pair with each side's default gains, and the negative controls
/// against every port.
pub fn check_mission(name: &str, manifest_path: &Path, mission: &Mission, truth: Truth, pairs: &[Pair]) -> anyhow::Result<FixtureResult> {
    let gains = GainOverrides::default();
    let (runs, results, shadows) = run_pairs(mission, &gains, &truth, pairs)?;
    let get = |id: &str| &runs.iter().find(|r| r.0 == id).expect("ran").1;
    let mut controls = vec![];
    for port in crate::registry::ports() {
        let shadow = pairs.iter().position(|p| p.0 == port.id).and_then(|k| shadows[k].as_ref());
        for (control, result) in run_controls(&port.id, get(&port.id), mission, &gains, shadow)? {
            controls.push((port.id.clone(), control, result));
        }
    }
    Ok(FixtureResult { name: name.to_string(), manifest_path: manifest_path.to_path_buf(), pairs: results, shadows, runs, controls, truth, gain_sets: vec![] })
}

/// Checks every fixture under `dir` (the registered pairs).
pub fn check_fixtures(dir: &Path, progress: &(dyn Fn(&str) + Sync)) -> anyhow::Result<Vec<FixtureResult>> {
    let fixtures = discover_fixtures(dir)?;
    anyhow::ensure!(!fixtures.is_empty(), "no fixture.toml under {}", dir.display());
    check_each(&fixtures, &pairs_to_check(&[])?, &|result, _| {
        progress(&result.name);
        Ok(())
    })
}

/// Checks each fixture, on every core, and hands each result with its mission to `then` (the
/// plots, a progress bar) as it is done; the results, and the first error, in the fixtures'
/// order.
pub fn check_each(fixtures: &[(PathBuf, Manifest)], pairs: &[Pair], then: &(dyn Fn(&FixtureResult, &Mission) -> anyhow::Result<()> + Sync)) -> anyhow::Result<Vec<FixtureResult>> {
    let one = |(path, manifest): &(PathBuf, Manifest)| -> anyhow::Result<FixtureResult> {
        let (result, mission) = check_fixture(path, manifest, pairs)?;
        then(&result, &mission)?;
        Ok(result)
    };
    in_order(fixtures.par_iter().map(one).collect())
}

/// Checks one fixture, under the defaults and each of its gain sets; returns its mission too
/// (for the plots). `sans check` and the gate both come through here.
pub fn check_fixture(path: &Path, manifest: &Manifest, pairs: &[Pair]) -> anyhow::Result<(FixtureResult, Mission)> {
    let mission = read_mission(&manifest.mission_path(path)?)?;
    let truth = Truth::of_fixture(path, manifest, &mission)?;
    let (defaults, gain_sets) = rayon::join(|| check_mission(&manifest.name, path, &mission, truth.clone(), pairs), || check_gain_sets(&mission, &truth, &manifest.gains, pairs));
    let gain_sets = gain_sets.with_context(|| path.display().to_string())?;
    let result = FixtureResult { gain_sets, ..defaults? };
    Ok((result, mission))
}

/// The thesis's caption for a port with its own default gains (Appendix A's style).
pub fn caption(id: &str) -> String {
    let Ok(entry) = crate::registry::entry(id) else { return id.to_string() };
    let variant = if entry.makeup.variant == sans_reference::Variant::New { "New" } else { "Original" };
    let language = entry.language().map_or(entry.id.as_str(), |l| l.caption_name());
    let k = sans_reference::Gains::<f64>::defaults(entry.makeup.defaults);
    format!("{variant} filter version, {language}, K1: {:.1}; K2: {:.1}; K3: {:.1}; K4: {:.1}", k.k1, k.k2, k.k3, k.k4)
}

/// Writes the plots of one fixture into `dir`: per must-agree pair the true track with the
/// reference (solid) and the port (dashed) and the GPS fixes; the errors of every run; depth
/// and roll against time; the pairs' differences on a log scale with their tolerances.
pub fn write_plots(result: &FixtureResult, mission: &Mission, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut files = vec![];
    for (kind, plot) in plots_of(result, mission) {
        let path = dir.join(format!("{}-{kind}.svg", result.name));
        crate::render::plots::draw(&path, &plot)?;
        files.push(path);
    }
    Ok(files)
}

/// The plots [`write_plots`] draws, each with the kind that names its file, in order.
fn plots_of<'a>(result: &'a FixtureResult, mission: &Mission) -> Vec<(String, Plot<'a>)> {
    let spans = crate::render::plots::surfaced_spans(&mission.records.iter().filter(|r| r.gps_fix()).map(|r| r.time()).collect::<Vec<_>>());
    let mut plots = track_plots(result, mission);
    plots.push(("error".to_string(), error_plot(result, mission, &spans)));
    for (what, f, unit) in [("depth", crate::io::mission::field::DEPTH, "depth (ft)"), ("roll", crate::io::mission::field::ROLL, "roll (rad)")] {
        let points = mission.records.iter().map(|r| (r.time(), r.wide[f])).collect();
        let plot =
            Plot { spans: spans.clone(), ..Plot::new(format!("{}: {what} of the mission against time", result.name), "time (s)", unit, vec![(Series { name: what, points }, LineStyle::Solid)]) };
        plots.push((what.to_string(), plot));
    }
    let divergence = Plot::new(format!("{}: each pair's difference (solid) and its tolerance (dashed)", result.name), "time (s)", "difference (ft, log scale)", divergences(result, mission));
    plots.push(("divergence".to_string(), Plot { log_y: true, spans, paired: true, ..divergence }));
    plots
}

/// Per pair, the true track with the second side (solid) and the first (dashed) and the GPS
/// fixes; named `track-{first}`.
fn track_plots<'a>(result: &'a FixtureResult, mission: &Mission) -> Vec<(String, Plot<'a>)> {
    let truth: Vec<(f64, f64)> = result.truth.positions.iter().flatten().map(|(n, e)| (*e, *n)).collect();
    let track = |id: &str| -> Vec<(f64, f64)> { result.run(id).states.rows.iter().filter_map(|r| Some((r.values[column::EAST]?, r.values[column::NORTH]?))).collect() };
    let mut out = vec![];
    for p in &result.pairs {
        let (a, b) = (track(&p.a), track(&p.b));
        let note = twin_note(&p.a, &a, &p.b, &b);
        let series =
            vec![(Series { name: "true", points: truth.clone() }, LineStyle::Solid), (Series { name: &p.b, points: b }, LineStyle::Solid), (Series { name: &p.a, points: a }, LineStyle::Dashed)];
        let plot = Plot::new(format!("{} — {}", caption(&p.a), result.name), "east (ft)", "north (ft)", series);
        let markers = period_starts(mission);
        out.push((format!("track-{}", p.a.replace(':', "_")), Plot { equal_axes: true, markers, markers_label: "first GPS fix of a period", start_and_direction: true, note, ..plot }));
    }
    out
}

/// Where each period of GPS fixes starts (a fix more than 1.5 s after the last): one marker
/// per period, where 1-Hz fixes would draw a thick smear.
fn period_starts(mission: &Mission) -> Vec<(f64, f64)> {
    let mut last = f64::NEG_INFINITY;
    let mut out = vec![];
    for r in mission.records.iter().filter(|r| r.gps_fix()) {
        if r.time() - last > 1.5 {
            out.push((r.wide[crate::io::mission::field::EAST], r.wide[crate::io::mission::field::NORTH]));
        }
        last = r.time();
    }
    out
}

/// Says when the dashed track lies on its solid twin (at most 2 px of a 1200-px plot of the
/// track apart), so that a reader does not look for a line that is underneath.
fn twin_note(a_id: &str, a: &[(f64, f64)], b_id: &str, b: &[(f64, f64)]) -> String {
    let apart = a.iter().zip(b).map(|(p, q)| (p.0 - q.0).hypot(p.1 - q.1)).fold(0.0, f64::max);
    let extent = b.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max) - b.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let span = extent.max(b.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max) - b.iter().map(|p| p.1).fold(f64::INFINITY, f64::min));
    let feet = if apart < 0.01 { format!("{apart:.1e}") } else { format!("{apart:.2}") };
    if apart <= 2.0 * span / 1200.0 && a.len() == b.len() {
        format!("{a_id} (dashed) lies on {b_id}: at most {feet} ft apart")
    } else {
        format!("{a_id} and {b_id}: at most {feet} ft apart")
    }
}

/// Every run's horizontal error against the truth: each pair's second side (solid) then its
/// first (dashed, on top), in the pair's colour.
fn error_plot<'a>(result: &'a FixtureResult, mission: &Mission, spans: &[(f64, f64)]) -> Plot<'a> {
    let times: Vec<f64> = mission.records.iter().map(|r| r.time()).collect();
    let error_of = |id: &'a str| {
        let m = &result.runs.iter().find(|r| r.0 == id).unwrap_or_else(|| panic!("{id} did not run")).2;
        Series { name: id, points: times.iter().copied().zip(m.error.iter().copied()).filter_map(|(t, e)| Some((t, e?))).collect() }
    };
    let errors = result.pairs.iter().flat_map(|p| [(error_of(&p.b), LineStyle::Solid), (error_of(&p.a), LineStyle::Dashed)]).collect();
    let plot = Plot::new(format!("{}: horizontal position error against the truth", result.name), "time (s)", "error (ft)", errors);
    let note = "Each dashed line is drawn over its solid twin (the same colour); where the pair agrees it hides the twin.".to_string();
    Plot { spans: spans.to_vec(), paired: true, note, ..plot }
}

/// Each pair's horizontal position difference and the tolerance it was held to, row by row.
fn divergences<'a>(result: &'a FixtureResult, mission: &Mission) -> Vec<(Series<'a>, crate::render::plots::LineStyle)> {
    use crate::render::plots::LineStyle;
    let get = |id: &str| result.run(id);
    let mut out = vec![];
    for (p, shadow) in result.pairs.iter().zip(&result.shadows) {
        let (a, b) = (get(&p.a), get(&p.b));
        let mut tolerances = crate::judge::compare::tolerances_of(p.class, feedback(&GainOverrides::default(), &p.a, &p.b), shadow.as_ref());
        let (mut difference, mut tolerance) = (vec![], vec![]);
        for (row, ((x, y), record)) in a.states.rows.iter().zip(&b.states.rows).zip(&mission.records).enumerate() {
            let t = tolerances.next_of(row, x, record);
            if let (Some(tn), Some(te)) = (t[column::NORTH], t[column::EAST]) {
                tolerance.push((x.time(), tn.hypot(te)));
            }
            if let (Some(xn), Some(yn), Some(xe), Some(ye)) = (x.values[column::NORTH], y.values[column::NORTH], x.values[column::EAST], y.values[column::EAST]) {
                difference.push((x.time(), (xn - yn).hypot(xe - ye)));
            }
        }
        out.push((Series { name: p.a.as_str(), points: difference }, LineStyle::Solid));
        out.push((Series { name: "  its tolerance", points: tolerance }, LineStyle::Dashed));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::judge::compare::compare_runs;

    /// A parallel check reports what a sequential one would: the results in order, and of
    /// several failures the first in order, not the first to finish.
    #[test]
    fn results_and_the_first_error_come_in_order() {
        let ok: Vec<anyhow::Result<usize>> = (0..5).map(Ok).collect();
        assert_eq!(in_order(ok).unwrap(), vec![0, 1, 2, 3, 4]);
        let failing = vec![Ok(0), Err(anyhow::anyhow!("second")), Ok(2), Err(anyhow::anyhow!("fourth"))];
        assert_eq!(in_order(failing).unwrap_err().to_string(), "second");
        let set = |name: &str, k3: f64| GainSet { name: name.into(), caption: String::new(), impls: vec![], k1: None, k2: None, k3: Some(k3), k4: None, kb: None };
        let sets = vec![set("a", 0.1), set("b", 0.2), set("c", 0.3)];
        let mission = mission();
        let truth = Truth::mission_fields(&mission);
        let pairs = pairs_to_check(&[]).unwrap();
        let names: Vec<String> = check_gain_sets(&mission, &truth, &sets, &pairs).unwrap().into_iter().map(|r| r.set.name).collect();
        assert_eq!(names, ["a", "b", "c"]);
    }

    /// Every pair a fixture compared: those under the defaults (no set), then each gain set's
    /// in the manifest's order, named by their set; each compares the two runs it names.
    #[test]
    fn every_pair_compared_is_listed_and_compares_the_runs_it_names() {
        let m = mission();
        let pairs = pairs_to_check(&[]).unwrap();
        let mut result = check_mission("tiny", Path::new("tiny/fixture.toml"), &m, Truth::mission_fields(&m), &pairs).unwrap();
        let set = |name: &str, k3: f64| GainSet { name: name.into(), caption: String::new(), impls: vec![], k1: None, k2: None, k3: Some(k3), k4: None, kb: None };
        result.gain_sets = check_gain_sets(&m, &result.truth, &[set("low", 0.1), set("high", 0.9)], &pairs).unwrap();
        let seen: Vec<(Option<String>, String)> = result.all_pairs().map(|(set, p)| (set.map(String::from), p.a.clone())).collect();
        let mut expected: Vec<(Option<String>, String)> = result.pairs.iter().map(|p| (None, p.a.clone())).collect();
        for name in ["low", "high"] {
            expected.extend(pairs.iter().map(|p| (Some(name.to_string()), p.0.clone())));
        }
        assert!(!result.pairs.is_empty());
        assert_eq!(seen, expected);
        // Each pair's result compares the two runs it names, under the defaults and each set.
        for p in &result.pairs {
            assert_eq!(*p, compare_runs((&p.a, result.run(&p.a)), (&p.b, result.run(&p.b)), p.class, &GainOverrides::default(), &m), "{} {}", p.a, p.b);
        }
        let (runs, results, _) = run_pairs(&m, &result.gain_sets[1].set.gains().unwrap(), &result.truth, &pairs).unwrap();
        let run = |id: &str| &runs.iter().find(|r| r.0 == id).unwrap().1;
        for p in &results {
            assert_eq!(*p, compare_runs((&p.a, run(&p.a)), (&p.b, run(&p.b)), p.class, &result.gain_sets[1].set.gains().unwrap(), &m), "{} {}", p.a, p.b);
        }
        assert_eq!(results, result.gain_sets[1].pairs);
    }

    fn mission() -> Mission {
        Mission::from_fn(30, |k| {
            let mut w = crate::io::mission::level_record(k as f64 * 0.1, k % 10 == 0);
            // North-east, so that both position differences are non-zero.
            w[crate::io::mission::field::HEADING] = 0.7;
            w[crate::io::mission::field::YAW] = 0.7;
            w
        })
    }

    #[test]
    fn a_control_that_agrees_is_reported_and_runs_are_found_by_id() {
        let m = mission();
        let mut result = check_mission("tiny", Path::new("tiny/fixture.toml"), &m, Truth::mission_fields(&m), &pairs_to_check(&[]).unwrap()).unwrap();
        // (On this level, steady mission a flipped gravity sign cannot show: az = −g and no
        // horizontal force, so those controls agree; the committed fixtures reject every one.)
        let before = result.controls_passed().count();
        // A control whose result agrees (here: a port compared with itself) is reported.
        let own = compare_runs(("lisp-new", result.run("lisp-new")), ("lisp-new", result.run("lisp-new")), ToleranceClass::Single, &GainOverrides::default(), &m);
        assert!(own.agrees());
        result.controls.push(("own".into(), crate::judge::negative::CONTROLS[0], own));
        assert_eq!(result.controls_passed().count(), before + 1);
        assert_eq!(result.controls_passed().last().map(|c| c.0.as_str()), Some("own"));
        // The divergence plot's data: a reference 0.3 ft north and 0.4 ft east of its port is
        // 0.5 ft apart on every row.
        let mut shifted = result.run("ref-new:lisp").clone();
        for r in &mut shifted.states.rows {
            r.values[column::NORTH] = r.values[column::NORTH].map(|v| v + 0.3);
            r.values[column::EAST] = r.values[column::EAST].map(|v| v + 0.4);
        }
        let original = result.runs.clone();
        result.runs.iter_mut().find(|r| r.0 == "ref-new:lisp").unwrap().1 = shifted;
        let lines = divergences(&result, &m);
        let k = lines.iter().position(|(s, _)| s.name == "lisp-new").unwrap();
        let (difference, tolerance) = (&lines[k].0, &lines[k + 1].0);
        assert!(!difference.points.is_empty() && difference.points.iter().all(|p| (p.1 - 0.5).abs() < 1e-9), "{:?}", &difference.points[..3]);
        // The tolerance line is the pair's own (the new variant's), row by row.
        let k = result.pairs.iter().position(|p| p.a == "lisp-new").unwrap();
        let shadow = Shadow::of_pair("lisp-new", "ref-new:lisp", result.pairs[k].class, &GainOverrides::default(), &m);
        assert!(shadow.is_some() && result.shadows[k] == shadow, "the pair's own shadow");
        let mut replay = crate::judge::compare::tolerances_of(result.pairs[k].class, feedback(&GainOverrides::default(), "lisp-new", "ref-new:lisp"), shadow.as_ref());
        for (k, ((row, record), (_, t))) in result.run("lisp-new").states.rows.iter().zip(&m.records).zip(&tolerance.points).enumerate() {
            let r = replay.next_of(k, row, record);
            assert_eq!(*t, r[column::NORTH].unwrap().hypot(r[column::EAST].unwrap()));
        }
        drop(lines);
        result.runs = original;
        // Each id finds its own run, not another's.
        for id in checked_ids(&pairs_to_check(&[]).unwrap()) {
            let expected = lookup(id).unwrap().run(&m, &GainOverrides::default(), RunOptions::default()).unwrap();
            assert_eq!(result.run(id).states, expected.states, "{id}");
        }
    }

    /// Each plot shows what its title says: per pair the true track, the second side solid
    /// and the first dashed, with the first fix of each period, the start and the direction
    /// marked and the twins' distance said, on equal axes; every run's error in
    /// the pairs' order; depth and roll of the mission; the pairs' differences and tolerances
    /// on a log scale; the surfaced spans shaded on every time axis. Each is drawn into its
    /// own file.
    #[test]
    fn every_plot_shows_what_its_title_says() {
        let m = mission();
        let result = check_mission("tiny", Path::new("tiny/fixture.toml"), &m, Truth::mission_fields(&m), &pairs_to_check(&[]).unwrap()).unwrap();
        let plots = plots_of(&result, &m);
        let mut kinds: Vec<String> = result.pairs.iter().map(|p| format!("track-{}", p.a.replace(':', "_"))).collect();
        kinds.extend(["error", "depth", "roll", "divergence"].map(String::from));
        assert_eq!(plots.iter().map(|p| p.0.clone()).collect::<Vec<_>>(), kinds);
        let fix_records: Vec<&crate::io::mission::MissionRecord> = m.records.iter().filter(|r| r.gps_fix()).collect();
        let spans = crate::render::plots::surfaced_spans(&fix_records.iter().map(|r| r.time()).collect::<Vec<_>>());
        assert!(!spans.is_empty());
        // One marker per period: the first fix of each surfaced span.
        let fixes: Vec<(f64, f64)> =
            spans.iter().map(|s| fix_records.iter().find(|r| r.time() == s.0).unwrap()).map(|r| (r.wide[crate::io::mission::field::EAST], r.wide[crate::io::mission::field::NORTH])).collect();
        let truth: Vec<(f64, f64)> = result.truth.positions.iter().flatten().map(|(n, e)| (*e, *n)).collect();
        let track = |id: &str| -> Vec<(f64, f64)> { result.run(id).states.rows.iter().map(|r| (r.values[column::EAST].unwrap(), r.values[column::NORTH].unwrap())).collect() };
        let names_and_styles = |plot: &Plot| plot.series.iter().map(|(s, style)| (s.name.to_string(), *style)).collect::<Vec<_>>();
        for (pair, (_, plot)) in result.pairs.iter().zip(&plots) {
            assert!(plot.equal_axes && !plot.log_y && !plot.paired && plot.spans.is_empty(), "{}", pair.a);
            assert_eq!((plot.markers.clone(), plot.markers_label), (fixes.clone(), "first GPS fix of a period"));
            assert!(plot.start_and_direction && plot.note.contains(&pair.a) && plot.note.contains(&pair.b), "{}", plot.note);
            assert_eq!(names_and_styles(plot), [("true".to_string(), LineStyle::Solid), (pair.b.clone(), LineStyle::Solid), (pair.a.clone(), LineStyle::Dashed)]);
            assert_eq!([&plot.series[0].0.points, &plot.series[1].0.points, &plot.series[2].0.points], [&truth, &track(&pair.b), &track(&pair.a)]);
            assert!(plot.title.starts_with(&caption(&pair.a)) && plot.title.ends_with("tiny"), "{}", plot.title);
        }
        let by_kind = |kind: &str| &plots.iter().find(|p| p.0 == kind).unwrap().1;
        let error = by_kind("error");
        assert!(error.paired && !error.log_y && error.spans == spans);
        let expected: Vec<(String, LineStyle)> = result.pairs.iter().flat_map(|p| [(p.b.clone(), LineStyle::Solid), (p.a.clone(), LineStyle::Dashed)]).collect();
        assert_eq!(names_and_styles(error), expected);
        for (series, _) in &error.series {
            let metrics = &result.runs.iter().find(|r| r.0 == series.name).unwrap().2;
            let points: Vec<(f64, f64)> = m.records.iter().zip(&metrics.error).filter_map(|(r, e)| Some((r.time(), (*e)?))).collect();
            assert!(!points.is_empty());
            assert_eq!(series.points, points, "{}", series.name);
        }
        for (kind, field) in [("depth", crate::io::mission::field::DEPTH), ("roll", crate::io::mission::field::ROLL)] {
            let plot = by_kind(kind);
            assert!(plot.spans == spans && !plot.log_y && !plot.paired, "{kind}");
            assert_eq!(plot.series.len(), 1);
            assert_eq!(plot.series[0].0.points, m.records.iter().map(|r| (r.time(), r.wide[field])).collect::<Vec<_>>(), "{kind}");
        }
        let divergence = by_kind("divergence");
        assert!(divergence.log_y && divergence.paired && divergence.spans == spans);
        assert_eq!(divergence.series.len(), 2 * result.pairs.len());
        let dir = tempfile::tempdir().unwrap();
        let files = write_plots(&result, &m, dir.path()).unwrap();
        assert_eq!(files, kinds.iter().map(|k| dir.path().join(format!("tiny-{k}.svg"))).collect::<Vec<_>>());
        assert!(files.iter().all(|f| std::fs::read_to_string(f).unwrap().contains("<svg")));
    }

    #[test]
    fn twins_are_said_to_coincide_only_when_they_do() {
        let b: Vec<(f64, f64)> = (0..=600).map(|k| (k as f64, 0.0)).collect();
        let near: Vec<(f64, f64)> = b.iter().map(|p| (p.0, p.1 + 0.5)).collect();
        let far: Vec<(f64, f64)> = b.iter().map(|p| (p.0, p.1 + 5.0)).collect();
        assert_eq!(twin_note("a", &near, "b", &b), "a (dashed) lies on b: at most 0.50 ft apart", "2 px of 600 ft is 1 ft");
        assert_eq!(twin_note("a", &far, "b", &b), "a and b: at most 5.00 ft apart");
        assert_eq!(twin_note("a", &b, "b", &b), "a (dashed) lies on b: at most 0.0e0 ft apart");
    }

    #[test]
    fn captions_in_the_thesis_style_with_each_ports_own_defaults() {
        assert_eq!(caption("cpp-new"), "New filter version, C++, K1: 1.0; K2: 1.0; K3: 0.5; K4: 0.7");
        assert_eq!(caption("lisp-old"), "Original filter version, LISP, K1: 0.6; K2: 0.6; K3: 0.5; K4: 0.7");
    }

    #[test]
    fn each_ports_controls_are_compared_with_that_ports_own_run() {
        let m = mission();
        let result = check_mission("tiny", Path::new("tiny/fixture.toml"), &m, Truth::mission_fields(&m), &pairs_to_check(&[]).unwrap()).unwrap();
        let gains = GainOverrides::default();
        for port in ["lisp-new", "lisp-old", "cpp-new", "cpp-old"] {
            let k = result.pairs.iter().position(|p| p.a == port).unwrap();
            let fresh = run_controls(port, result.run(port), &m, &gains, result.shadows[k].as_ref()).unwrap();
            let stored: Vec<(Control, &PairResult)> = result.controls.iter().filter(|c| c.0 == port).map(|c| (c.1, &c.2)).collect();
            assert_eq!(stored.len(), fresh.len(), "{port}");
            for ((c, r), (fc, fr)) in stored.iter().zip(&fresh) {
                assert_eq!((c, *r), (fc, fr), "{port}: {c:?} against the port's own run");
            }
        }
    }
}
