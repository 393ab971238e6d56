//! `sans check`: every fixture × every pair of implementations that must agree, with a report
//! folder of plots.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use rayon::prelude::*;

use crate::implementations::{Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::manifest::{discover_fixtures, GainSet, Manifest};
use crate::io::mission::{read_mission, Mission};
use crate::io::truth::Truth;
use crate::judge::compare::{compare_shadowed, metrics, Metrics, PairResult};
use crate::judge::negative::{run_controls, ControlResult, Standing};
use crate::judge::shadow::Shadow;
use crate::registry::lookup;
use crate::tolerance_class::ToleranceClass;

/// One fixture's results.
pub struct FixtureResult {
    pub name: String,
    pub manifest_path: PathBuf,
    pub pairs: Vec<PairResult>,
    /// Each pair's shadow under the defaults (in the order of `pairs`).
    pub shadows: Vec<Option<Shadow>>,
    /// Every implementation's run and navigation metrics, by id.
    pub runs: Runs,
    /// Each negative control against each port under the defaults (each gain set has its
    /// own); none may stand [`Standing::NotRejected`].
    pub controls: Vec<ControlResult>,
    /// The share of the mission's records each comparison must cover (the manifest's
    /// `coverage`, default every record).
    pub expected_coverage: f64,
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
    /// Each negative control against each port under the set's gains.
    pub controls: Vec<ControlResult>,
}

impl FixtureResult {
    /// Every negative control run, under the defaults and each gain set, with the set's name.
    pub fn all_controls(&self) -> impl Iterator<Item = (Option<&str>, &ControlResult)> {
        let sets = self
            .gain_sets
            .iter()
            .flat_map(|g| g.controls.iter().map(move |c| (Some(g.set.name.as_str()), c)));
        self.controls.iter().map(|c| (None, c)).chain(sets)
    }

    /// Negative controls that were not rejected where they could have been.
    pub fn controls_passed(&self) -> impl Iterator<Item = (Option<&str>, &ControlResult)> {
        self.all_controls().filter(|c| c.1.standing == Standing::NotRejected)
    }

    /// Comparisons that covered less of the mission than the manifest expects.
    pub fn short_coverage(&self) -> impl Iterator<Item = (Option<&str>, &PairResult)> {
        self.all_pairs().filter(|p| p.1.covered() < self.expected_coverage)
    }

    /// Every pair compared, under the defaults and each gain set, with the set's name.
    pub fn all_pairs(&self) -> impl Iterator<Item = (Option<&str>, &PairResult)> {
        let sets = self
            .gain_sets
            .iter()
            .flat_map(|g| g.pairs.iter().map(move |p| (Some(g.set.name.as_str()), p)));
        self.pairs.iter().map(|p| (None, p)).chain(sets)
    }

    /// The run of implementation `id` (every checked id ran).
    pub fn run(&self, id: &str) -> &Run {
        &self
            .runs
            .iter()
            .find(|r| r.0 == id)
            .unwrap_or_else(|| panic!("{id} did not run on {}", self.name))
            .1
    }
}

/// Each (port, control) that no fixture and gain set of `results` rejected: a gate that cannot
/// show it sees that error (every kind must be rejected somewhere, though a control may be
/// not applicable or not detectable on one fixture).
pub fn never_rejected(results: &[FixtureResult]) -> Vec<(String, crate::judge::negative::Control)> {
    let mut kinds: Vec<(String, crate::judge::negative::Control, bool)> = vec![];
    for (_, c) in results.iter().flat_map(FixtureResult::all_controls) {
        let rejected = c.standing == Standing::Rejected;
        match kinds.iter_mut().find(|k| k.0 == c.port && k.1 == c.control) {
            Some(kind) => kind.2 |= rejected,
            None => kinds.push((c.port.clone(), c.control, rejected)),
        }
    }
    kinds.into_iter().filter(|k| !k.2).map(|k| (k.0, k.1)).collect()
}

/// A pair that must agree, with its tolerance class.
pub type Pair = (String, String, ToleranceClass);

/// The pairs `check` compares: every registered must-agree pair, then each outside
/// implementation named (`--impl exec:NAME`) with the reference profile it claims.
pub fn pairs_to_check(outside: &[String]) -> anyhow::Result<Vec<Pair>> {
    let mut pairs: Vec<Pair> = crate::registry::must_agree_pairs()
        .into_iter()
        .map(|(a, b, c)| (a.to_string(), b.to_string(), c))
        .collect();
    for id in outside {
        let entry = crate::registry::entry(id)?;
        let (twin, class) = entry.twin.clone().with_context(|| {
            format!(
                "--impl {id}: it must agree with nothing; `check` compares pairs that must agree"
            )
        })?;
        anyhow::ensure!(
            !pairs.iter().any(|p| p.0 == entry.id),
            "--impl {id}: given twice or already checked"
        );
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

/// What one set of gains gives: every run, every pair's result and shadow, every control.
type Checked = (Runs, Vec<PairResult>, Vec<Option<Shadow>>, Vec<ControlResult>);

/// Every checked implementation run on `mission` with `gains`, every pair compared, each
/// with its shadow (measured once, reusing the reference's own run), and the negative
/// controls against every port.
fn run_pairs(
    mission: &Mission,
    gains: &GainOverrides,
    truth: &Truth,
    pairs: &[Pair],
) -> anyhow::Result<Checked> {
    let mut runs: Runs = vec![];
    for id in checked_ids(pairs) {
        let run = lookup(id)?.run(mission, gains, RunOptions::default())?;
        let m = metrics(&run, mission, truth);
        runs.push((id.to_string(), run, m));
    }
    let get = |id: &str| &runs.iter().find(|r| r.0 == id).expect("ran").1;
    let shadows: Vec<Option<Shadow>> = pairs
        .iter()
        .map(|(a, b, class)| Shadow::of_pair_reusing(a, b, *class, gains, mission, Some(get(b))))
        .collect();
    let results = pairs
        .iter()
        .zip(&shadows)
        .map(|((a, b, class), shadow)| {
            compare_shadowed((a, get(a)), (b, get(b)), *class, gains, mission, shadow.as_ref())
        })
        .collect();
    let mut controls = vec![];
    for port in crate::registry::ports() {
        let Some(k) = pairs.iter().position(|p| p.0 == port.id) else { continue };
        let (port, honest) = ((port.id.as_str(), get(&port.id)), get(&pairs[k].1));
        controls.extend(run_controls(port, honest, mission, gains, shadows[k].as_ref())?);
    }
    Ok((runs, results, shadows, controls))
}

/// Every pair and every negative control under each gain set.
pub fn check_gain_sets(
    mission: &Mission,
    truth: &Truth,
    sets: &[GainSet],
    pairs: &[Pair],
) -> anyhow::Result<Vec<GainSetResult>> {
    let one = |set: &GainSet| -> anyhow::Result<GainSetResult> {
        let (runs, results, _, controls) = run_pairs(mission, &set.gains()?, truth, pairs)
            .with_context(|| format!("gain set `{}`", set.name))?;
        let metrics = runs.into_iter().map(|(id, run, m)| (id, run.failure, m)).collect();
        Ok(GainSetResult { set: set.clone(), pairs: results, metrics, controls })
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
pub fn check_mission(
    name: &str,
    manifest_path: &Path,
    mission: &Mission,
    truth: Truth,
    pairs: &[Pair],
) -> anyhow::Result<FixtureResult> {
    let gains = GainOverrides::default();
    let (runs, results, shadows, controls) = run_pairs(mission, &gains, &truth, pairs)?;
    Ok(FixtureResult {
        name: name.to_string(),
        manifest_path: manifest_path.to_path_buf(),
        pairs: results,
        shadows,
        runs,
        controls,
        expected_coverage: 1.0,
        truth,
        gain_sets: vec![],
    })
}

/// Checks every fixture under `dir` (the registered pairs).
pub fn check_fixtures(
    dir: &Path,
    progress: &(dyn Fn(&str) + Sync),
) -> anyhow::Result<Vec<FixtureResult>> {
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
pub fn check_each(
    fixtures: &[(PathBuf, Manifest)],
    pairs: &[Pair],
    then: &(dyn Fn(&FixtureResult, &Mission) -> anyhow::Result<()> + Sync),
) -> anyhow::Result<Vec<FixtureResult>> {
    let one = |(path, manifest): &(PathBuf, Manifest)| -> anyhow::Result<FixtureResult> {
        let (result, mission) = check_fixture(path, manifest, pairs)?;
        then(&result, &mission)?;
        Ok(result)
    };
    in_order(fixtures.par_iter().map(one).collect())
}

/// Checks one fixture, under the defaults and each of its gain sets; returns its mission too
/// (for the plots). `sans check` and the gate both come through here.
pub fn check_fixture(
    path: &Path,
    manifest: &Manifest,
    pairs: &[Pair],
) -> anyhow::Result<(FixtureResult, Mission)> {
    crate::registry::check_snapshot_ids(manifest)
        .with_context(|| format!("{}: [[gains]]", path.display()))?;
    let mission = read_mission(&manifest.mission_path(path)?)?;
    let truth = Truth::of_fixture(path, manifest, &mission)?;
    let (defaults, gain_sets) = rayon::join(
        || check_mission(&manifest.name, path, &mission, truth.clone(), pairs),
        || check_gain_sets(&mission, &truth, &manifest.gains, pairs),
    );
    let gain_sets = gain_sets.with_context(|| path.display().to_string())?;
    let expected_coverage = manifest.coverage.unwrap_or(1.0);
    let result = FixtureResult { gain_sets, expected_coverage, ..defaults? };
    Ok((result, mission))
}

/// The thesis's caption for a port with its own default gains (Appendix A's style).
pub fn caption(id: &str) -> String {
    let Ok(entry) = crate::registry::entry(id) else { return id.to_string() };
    let variant =
        if entry.makeup.variant == sans_reference::Variant::New { "New" } else { "Original" };
    let language = entry.language().map_or(entry.id.as_str(), |l| l.caption_name());
    let k = sans_reference::Gains::<f64>::defaults(entry.makeup.defaults);
    format!(
        "{variant} filter version, {language}, K1: {:.1}; K2: {:.1}; K3: {:.1}; K4: {:.1}",
        k.k1, k.k2, k.k3, k.k4
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::implementations::Implementation as _;
    use crate::judge::compare::compare_runs;

    /// A parallel check reports what a sequential one would: the results in order, and of
    /// several failures the first in order, not the first to finish.
    #[test]
    fn results_and_the_first_error_come_in_order() {
        let ok: Vec<anyhow::Result<usize>> = (0..5).map(Ok).collect();
        assert_eq!(in_order(ok).unwrap(), vec![0, 1, 2, 3, 4]);
        let failing =
            vec![Ok(0), Err(anyhow::anyhow!("second")), Ok(2), Err(anyhow::anyhow!("fourth"))];
        assert_eq!(in_order(failing).unwrap_err().to_string(), "second");
        let set = |name: &str, k3: f64| GainSet {
            name: name.into(),
            caption: String::new(),
            impls: vec![],
            k1: None,
            k2: None,
            k3: Some(k3),
            k4: None,
            kb: None,
        };
        let sets = vec![set("a", 0.1), set("b", 0.2), set("c", 0.3)];
        let mission = mission();
        let truth = Truth::mission_fields(&mission);
        let pairs = pairs_to_check(&[]).unwrap();
        let names: Vec<String> = check_gain_sets(&mission, &truth, &sets, &pairs)
            .unwrap()
            .into_iter()
            .map(|r| r.set.name)
            .collect();
        assert_eq!(names, ["a", "b", "c"]);
    }

    /// A gain set of that name that sets no gain.
    fn gain_set(name: &str) -> GainSet {
        GainSet {
            name: name.into(),
            caption: String::new(),
            impls: vec![],
            k1: None,
            k2: None,
            k3: None,
            k4: None,
            kb: None,
        }
    }

    /// Every pair a fixture compared: those under the defaults (no set), then each gain set's
    /// in the manifest's order, named by their set; each compares the two runs it names.
    #[test]
    fn every_pair_compared_is_listed_and_compares_the_runs_it_names() {
        let m = mission();
        let pairs = pairs_to_check(&[]).unwrap();
        let fixture = Path::new("tiny/fixture.toml");
        let mut result =
            check_mission("tiny", fixture, &m, Truth::mission_fields(&m), &pairs).unwrap();
        let set = |name: &str, k3: f64| GainSet { k3: Some(k3), ..gain_set(name) };
        result.gain_sets =
            check_gain_sets(&m, &result.truth, &[set("low", 0.1), set("high", 0.9)], &pairs)
                .unwrap();
        let seen: Vec<(Option<String>, String)> =
            result.all_pairs().map(|(set, p)| (set.map(String::from), p.a.clone())).collect();
        let mut expected: Vec<(Option<String>, String)> =
            result.pairs.iter().map(|p| (None, p.a.clone())).collect();
        for name in ["low", "high"] {
            expected.extend(pairs.iter().map(|p| (Some(name.to_string()), p.0.clone())));
        }
        assert!(!result.pairs.is_empty());
        assert_eq!(seen, expected);
        // Each pair's result compares the two runs it names, under the defaults and each set.
        for p in &result.pairs {
            assert_eq!(
                *p,
                compare_runs(
                    (&p.a, result.run(&p.a)),
                    (&p.b, result.run(&p.b)),
                    p.class,
                    &GainOverrides::default(),
                    &m
                ),
                "{} {}",
                p.a,
                p.b
            );
        }
        let (runs, results, _, controls) =
            run_pairs(&m, &result.gain_sets[1].set.gains().unwrap(), &result.truth, &pairs)
                .unwrap();
        assert_eq!(controls, result.gain_sets[1].controls, "each set has its own controls");
        assert_eq!(
            result.all_controls().count(),
            result.controls.len() * 3,
            "the defaults' and each set's"
        );
        let run = |id: &str| &runs.iter().find(|r| r.0 == id).unwrap().1;
        for p in &results {
            assert_eq!(
                *p,
                compare_runs(
                    (&p.a, run(&p.a)),
                    (&p.b, run(&p.b)),
                    p.class,
                    &result.gain_sets[1].set.gains().unwrap(),
                    &m
                ),
                "{} {}",
                p.a,
                p.b
            );
        }
        assert_eq!(results, result.gain_sets[1].pairs);
    }

    /// The short mission checked as the fixture `tiny` with every must-agree pair (shared
    /// with the plots' tests).
    pub(crate) fn checked() -> (Mission, FixtureResult) {
        let m = mission();
        let pairs = pairs_to_check(&[]).unwrap();
        let fixture = Path::new("tiny/fixture.toml");
        let result = check_mission("tiny", fixture, &m, Truth::mission_fields(&m), &pairs).unwrap();
        (m, result)
    }

    /// A short level mission heading north-east, a fix every second (shared with the plots'
    /// tests).
    pub(crate) fn mission() -> Mission {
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
        let (m, mut result) = checked();
        // (On this level, steady mission a flipped gravity sign cannot show: az = −g and no
        // horizontal force, so those controls agree; the committed fixtures reject every one.)
        let before = result.controls_passed().count();
        // A control whose result agrees (here: a port compared with itself) is reported.
        let own = compare_runs(
            ("lisp-new", result.run("lisp-new")),
            ("lisp-new", result.run("lisp-new")),
            ToleranceClass::Single,
            &GainOverrides::default(),
            &m,
        );
        assert!(own.agrees());
        let control = crate::judge::negative::CONTROLS[0];
        let not_rejected = Standing::NotRejected;
        let port = "own".to_string();
        result.controls.push(ControlResult { port, control, result: own, standing: not_rejected });
        assert_eq!(result.controls_passed().count(), before + 1);
        assert_eq!(result.controls_passed().last().map(|c| c.1.port.as_str()), Some("own"));
        // Rejected nowhere: the new one, and the gravity sign, which this mission cannot show
        // (not detectable here: the honest reference moves no more than its tolerance).
        let nowhere = never_rejected(std::slice::from_ref(&result));
        assert!(nowhere.contains(&("own".to_string(), control)), "{nowhere:?}");
        assert!(nowhere.iter().all(|(_, c)| *c == control), "{nowhere:?}");
        let gravity = result.controls.iter().find(|c| c.control == control && c.port != "own");
        assert!(matches!(gravity.unwrap().standing, Standing::NotDetectable { .. }));
        // Each id finds its own run, not another's.
        for id in checked_ids(&pairs_to_check(&[]).unwrap()) {
            let expected = lookup(id)
                .unwrap()
                .run(&m, &GainOverrides::default(), RunOptions::default())
                .unwrap();
            assert_eq!(result.run(id).states, expected.states, "{id}");
        }
    }

    /// A (port, control) is rejected nowhere only if no fixture rejected it: one rejection
    /// anywhere clears it, and each port's controls are counted apart.
    #[test]
    fn a_control_is_rejected_nowhere_only_if_every_fixture_let_it_pass() {
        use crate::judge::negative::CONTROLS;
        let (port, control) = ("lisp-new".to_string(), CONTROLS[1]);
        // The tiny fixture with every control rejected, and `port`'s `control` passing.
        let fixture = |passes: bool| {
            let (_, mut r) = checked();
            for c in &mut r.controls {
                let this = c.port == port && c.control == control;
                c.standing =
                    if this && passes { Standing::NotRejected } else { Standing::Rejected };
            }
            r
        };
        assert_eq!(never_rejected(&[fixture(true)]), vec![(port.clone(), control)]);
        // Rejected by the other fixture: rejected somewhere, whatever the order.
        assert!(never_rejected(&[fixture(true), fixture(false)]).is_empty());
        assert!(never_rejected(&[fixture(false), fixture(true)]).is_empty());
        // Passing on both: listed once; the other ports' rejections do not clear it.
        assert_eq!(never_rejected(&[fixture(true), fixture(true)]), vec![(port, control)]);
    }

    /// A comparison covering less than the manifest's share is listed, one covering exactly
    /// that share or more is not.
    #[test]
    fn short_coverage_is_below_the_manifests_share() {
        let (_, mut r) = checked();
        let records = r.pairs[0].records;
        assert!(r.short_coverage().next().is_none(), "every record compared");
        r.expected_coverage = 0.5;
        r.pairs[0].rows = records / 2;
        assert!(r.short_coverage().next().is_none(), "exactly the share");
        r.pairs[0].rows = records / 2 - 1;
        let short: Vec<_> = r.short_coverage().map(|p| (p.0, p.1.a.clone())).collect();
        assert_eq!(short, vec![(None, r.pairs[0].a.clone())]);
    }

    #[test]
    fn captions_in_the_thesis_style_with_each_ports_own_defaults() {
        assert_eq!(
            caption("cpp-new"),
            "New filter version, C++, K1: 1.0; K2: 1.0; K3: 0.5; K4: 0.7"
        );
        assert_eq!(
            caption("lisp-old"),
            "Original filter version, LISP, K1: 0.6; K2: 0.6; K3: 0.5; K4: 0.7"
        );
    }

    /// Each control is compared with the port's own run, held to the honest pair's tolerance:
    /// the tolerances computed once per port give what a fresh comparison gives (but the step
    /// check, which is the port's pair's).
    #[test]
    fn each_ports_controls_are_compared_with_that_ports_own_run() {
        use crate::judge::negative::{Wrong, CONTROLS};
        let (m, result) = checked();
        let gains = GainOverrides::default();
        for port in crate::registry::ports() {
            let k = result.pairs.iter().position(|p| p.a == port.id).unwrap();
            let stored: Vec<&ControlResult> =
                result.controls.iter().filter(|c| c.port == port.id).collect();
            assert_eq!(stored.len(), CONTROLS.iter().filter(|c| c.applies(&m)).count());
            for c in stored {
                let wrong = Wrong::new(c.control, port.makeup.variant, port.makeup.defaults);
                let run = wrong.run(&m, &gains, RunOptions::default()).unwrap();
                let fresh = crate::judge::compare::compare_shadowed(
                    (&port.id, result.run(&port.id)),
                    (&wrong.id(), &run),
                    result.pairs[k].class,
                    &gains,
                    &m,
                    result.shadows[k].as_ref(),
                );
                // The controls stand in for the reference: their port's step check is its
                // own pair's, not theirs.
                assert_eq!(fresh.steps.as_ref(), result.pairs[k].steps.as_ref());
                let mut fresh = fresh;
                fresh.steps = None;
                assert_eq!(c.result, fresh, "{} {:?}", port.id, c.control);
            }
        }
    }
}
