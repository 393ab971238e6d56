//! `--format json` of `compare` and `check`: one documented, versioned schema
//! (docs/guide/report.md, "Machine-readable results"), built from the same results as the tables.

use serde::Serialize;

use crate::judge::check::FixtureResult;
use crate::judge::compare::{Metrics, Outcome, PairResult};

/// The schema's name and version; a change of meaning gets a new version.
pub const SCHEMA: &str = "sans-results/1";

#[derive(Serialize)]
pub struct Tolerance {
    pub position_ft: f64,
    pub velocity_ft_s: f64,
    pub current_ft_s: f64,
    pub attitude_rad: f64,
}

#[derive(Serialize)]
pub struct Pair {
    pub a: String,
    pub b: String,
    /// `agree`, `stopped` (these two agree), `undecidable` (neither), `diverged` or `failed`.
    pub verdict: String,
    pub agrees: bool,
    /// A divergence or one side stopping (`undecidable` neither agrees nor disagrees).
    pub disagrees: bool,
    /// Rows compared.
    pub rows: usize,
    /// What the verdict covered.
    pub coverage: Coverage,
    pub max_position_ft: f64,
    pub rms_position_ft: f64,
    /// The largest |a − b| / tolerance over every row and column (≤ 1 agrees; every
    /// tolerance is at least its floor, so rows near zero do not dominate).
    pub worst_ratio: f64,
    /// Where `worst_ratio` occurred, with the difference and the tolerance there (`null`
    /// when the runs are identical).
    pub worst: Option<Worst>,
    /// The first divergence, or where both stopped, or empty.
    pub detail: String,
    pub largest_tolerance: Tolerance,
    /// Where each largest tolerance occurred.
    pub largest_tolerance_at: TolerancePlaces,
    /// What decided the tolerance: `shadow` (the rounding measured on the reference,
    /// TOLERANCES.md) or `linearised` (the first-order bound alone).
    pub tolerance_estimate: &'static str,
    /// The step check of `a`: each of its rows against the reference's step from its own row
    /// before (absent for a pair that need not agree, or whose `a` is a reference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_check: Option<StepCheck>,
}

/// What the step check of a pair's first side found (TOLERANCES.md, "The step check").
#[derive(Serialize)]
pub struct StepCheck {
    /// Rows checked, each against the reference's step from the row before.
    pub rows: usize,
    /// The largest distance from the predicted step over its tolerance (≤ 1 passes).
    pub worst_ratio: f64,
    pub worst: Option<Worst>,
    /// The largest step tolerance, by quantity.
    pub largest_tolerance: Tolerance,
    /// The first row that is not the reference's step (`null` when every row is).
    pub diverged_at: Option<Place>,
}

/// The records a verdict covered, of the mission's, and why any were not.
#[derive(Serialize)]
pub struct Coverage {
    pub compared: usize,
    pub records: usize,
    /// `every record`, `stopped` (both sides, by the original's behaviour), `undecidable`
    /// (from `from_record` on), or `disagreement` (a divergence or one side stopping).
    pub reason: &'static str,
    /// The first record not compared (0-based), when some were not.
    pub from_record: Option<usize>,
    /// The columns both sides had to write on every row.
    pub columns: Vec<&'static str>,
    /// Records (0-based) where the reference followed the judged side's branch of the
    /// inclination threshold.
    pub branches_followed: Vec<usize>,
    /// The text form, as `compare` prints it.
    pub text: String,
}

/// The coverage of a pair's verdict.
pub fn coverage(p: &PairResult) -> Coverage {
    let (reason, from_record) = match &p.outcome {
        Outcome::BothStopped { a, .. } => ("stopped", Some(a.index)),
        Outcome::Undecidable { row, .. } => ("undecidable", Some(*row)),
        Outcome::Agree => ("every record", None),
        _ => ("disagreement", (p.rows < p.records).then_some(p.rows)),
    };
    Coverage {
        compared: p.rows,
        records: p.records,
        reason,
        from_record,
        columns: p.required.names(),
        branches_followed: p.followed.iter().map(|f| f.row).collect(),
        text: p.coverage(),
    }
}

/// A row (0-based record index, as in `detail`), its time (s) and a state column.
#[derive(Serialize)]
pub struct Place {
    pub row: usize,
    pub time: f64,
    pub column: &'static str,
}

#[derive(Serialize)]
pub struct Worst {
    #[serde(flatten)]
    pub place: Place,
    pub difference: f64,
    pub tolerance: f64,
}

#[derive(Serialize)]
pub struct TolerancePlaces {
    pub position: Place,
    pub velocity: Place,
    pub current: Place,
    pub attitude: Place,
}

fn place(p: &crate::judge::tolerance::Place) -> Place {
    Place { row: p.row, time: p.time, column: p.column }
}

#[derive(Serialize)]
pub struct Navigation {
    pub implementation: String,
    pub rms_ft: f64,
    pub max_ft: f64,
    /// The median error radius over the run's submerged records (statistics of one run over
    /// time, whose records are serially correlated).
    pub cep50_ft: Option<f64>,
    /// The radius 95 % of those records fall within: R95 (named `cep95` since schema 1).
    pub cep95_ft: Option<f64>,
    /// The error just before each period of GPS fixes: (time of its first fix, s; error, ft).
    pub before_surfacing: Vec<(f64, f64)>,
    /// Where the run stopped (1-based record), when it did.
    pub stopped_at_record: Option<usize>,
}

#[derive(Serialize)]
pub struct Fixture {
    pub name: String,
    /// What the errors are measured against.
    pub truth: String,
    pub pairs: Vec<Pair>,
    /// Under the defaults and every gain set.
    pub negative_controls_run: usize,
    pub negative_controls_rejected: usize,
    /// `PORT CONTROL`, after `[SET] ` under a gain set.
    pub negative_controls_not_rejected: Vec<String>,
    /// Every control not plainly rejected: not applicable, not detectable here, not rejected.
    pub negative_controls_standing: Vec<ControlStanding>,
    /// Every control run, one by one: which wrong filter, where, and how it was rejected.
    pub negative_controls: Vec<ControlRun>,
    /// The share of the records each comparison must cover (the manifest's `coverage`).
    pub expected_coverage: f64,
    /// The comparisons that covered less (`[SET] A vs B: coverage`).
    pub short_coverage: Vec<String>,
    pub navigation: Vec<Navigation>,
    /// The fixture's named gain sets, each with every must-agree pair under it.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub gain_sets: Vec<GainSet>,
}

/// A negative control that was not plainly rejected, and why.
#[derive(Serialize)]
pub struct ControlStanding {
    pub gain_set: Option<String>,
    pub port: String,
    pub control: String,
    /// `not applicable`, `not detectable here` or `NOT REJECTED`.
    pub standing: &'static str,
    pub reason: String,
}

/// One negative control's run: the wrong filter against a port, and its standing.
#[derive(Serialize)]
pub struct ControlRun {
    pub gain_set: Option<String>,
    pub port: String,
    pub control: String,
    /// What the wrong filter does.
    pub description: &'static str,
    /// `rejected`, `NOT REJECTED`, `not applicable` or `not detectable here`.
    pub standing: &'static str,
    /// Where the comparison rejected it (record index as in `pairs`, time, column), when it
    /// diverged; a control rejected by a stop has none.
    pub rejected_at: Option<RejectedAt>,
    /// The comparison's largest |a − b| / tolerance (> 1 where rejected).
    pub worst_ratio: f64,
    /// The comparison's outcome in words.
    pub detail: String,
}

#[derive(Serialize)]
pub struct RejectedAt {
    pub record: usize,
    pub time: f64,
    pub column: &'static str,
}

#[derive(Serialize)]
pub struct GainSet {
    pub name: String,
    pub caption: String,
    /// As `--gains` takes them; a gain not given is each implementation's default.
    pub gains: String,
    pub pairs: Vec<Pair>,
    /// Each run's error against the fixture's truth (RMS, max, CEP, before surfacing).
    pub navigation: Vec<Navigation>,
}

#[derive(Serialize)]
pub struct CheckReport {
    pub schema: &'static str,
    pub version: &'static str,
    pub fixtures: Vec<Fixture>,
    /// Each (port, control) no fixture and gain set rejected.
    pub controls_rejected_nowhere: Vec<String>,
    /// Disagreeing pairs, controls not rejected, short coverage, controls rejected nowhere
    /// and failing unseen cases.
    pub disagreements: usize,
    /// Each outside implementation on the unseen missions (`--unseen`; absent without one).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub unseen: Vec<Unseen>,
}

/// An outside implementation on one unseen mission (`studies::unseen::Case::draw(seed)`).
#[derive(Serialize)]
pub struct Unseen {
    pub seed: u64,
    /// As `--gains` takes them: K1…K4, both sides.
    pub gains: String,
    /// A disagreement, or fewer records compared than the mission has.
    pub fails: bool,
    #[serde(flatten)]
    pub pair: Pair,
}

#[derive(Serialize)]
pub struct CompareReport {
    pub schema: &'static str,
    pub version: &'static str,
    pub mission: String,
    pub pairs: Vec<Pair>,
}

fn tolerance(t: &crate::judge::tolerance::Largest) -> Tolerance {
    Tolerance {
        position_ft: t.position,
        velocity_ft_s: t.velocity,
        current_ft_s: t.current,
        attitude_rad: t.attitude,
    }
}

fn worst(w: &crate::judge::compare::Worst) -> Worst {
    Worst { place: place(&w.place), difference: w.difference, tolerance: w.tolerance }
}

fn step_check(s: &crate::judge::compare::step::StepCheck) -> StepCheck {
    StepCheck {
        rows: s.rows,
        worst_ratio: s.worst_ratio,
        worst: s.worst.as_ref().map(worst),
        largest_tolerance: tolerance(&s.largest),
        diverged_at: s.divergence.as_ref().map(|d| Place {
            row: d.row,
            time: d.time,
            column: d.column,
        }),
    }
}

pub fn pair(p: &PairResult) -> Pair {
    Pair {
        a: p.a.clone(),
        b: p.b.clone(),
        verdict: p.outcome.verdict().to_string(),
        agrees: p.agrees(),
        disagrees: p.disagrees(),
        rows: p.rows,
        coverage: coverage(p),
        max_position_ft: p.max_position,
        rms_position_ft: p.rms_position,
        worst_ratio: p.worst_ratio,
        worst: p.worst.as_ref().map(worst),
        detail: p.outcome.detail(),
        largest_tolerance: tolerance(&p.largest_tolerance),
        largest_tolerance_at: TolerancePlaces {
            position: place(&p.widest.position),
            velocity: place(&p.widest.velocity),
            current: place(&p.widest.current),
            attitude: place(&p.widest.attitude),
        },
        tolerance_estimate: if p.measured { "shadow" } else { "linearised" },
        step_check: p.steps.as_ref().map(step_check),
    }
}

fn navigation(
    id: &str,
    failure: Option<&crate::implementations::Failure>,
    m: &Metrics,
) -> Navigation {
    Navigation {
        implementation: id.to_string(),
        rms_ft: m.rms,
        max_ft: m.max,
        cep50_ft: m.cep50,
        cep95_ft: m.cep95,
        before_surfacing: m.before_fix_periods.clone(),
        stopped_at_record: failure.map(|f| f.index + 1),
    }
}

fn gain_set(g: &crate::judge::check::GainSetResult) -> GainSet {
    let navigation =
        g.metrics.iter().map(|(id, failure, m)| navigation(id, failure.as_ref(), m)).collect();
    GainSet {
        name: g.set.name.clone(),
        caption: g.set.caption.clone(),
        gains: g.set.text(),
        pairs: g.pairs.iter().map(pair).collect(),
        navigation,
    }
}

pub fn check_report(
    results: &[FixtureResult],
    unseen: &[crate::studies::unseen::OutsideCase],
) -> CheckReport {
    let fixtures: Vec<Fixture> = results.iter().map(fixture).collect();
    let controls_rejected_nowhere: Vec<String> = crate::judge::check::never_rejected(results)
        .into_iter()
        .map(|(port, c)| format!("{port} {}", c.name()))
        .collect();
    let disagreements = fixtures
        .iter()
        .map(|f| {
            f.pairs
                .iter()
                .chain(f.gain_sets.iter().flat_map(|g| &g.pairs))
                .filter(|p| p.disagrees)
                .count()
                + f.negative_controls_not_rejected.len()
                + f.short_coverage.len()
        })
        .sum::<usize>()
        + controls_rejected_nowhere.len()
        + unseen.iter().filter(|c| c.fails()).count();
    let unseen = unseen
        .iter()
        .map(|c| Unseen {
            seed: c.seed,
            gains: c.gains.clone(),
            fails: c.fails(),
            pair: pair(&c.result),
        })
        .collect();
    CheckReport {
        schema: SCHEMA,
        version: env!("CARGO_PKG_VERSION"),
        fixtures,
        controls_rejected_nowhere,
        disagreements,
        unseen,
    }
}

fn fixture(r: &FixtureResult) -> Fixture {
    use crate::judge::negative::Standing;
    let at = |set: Option<&str>| set.map_or(String::new(), |s| format!("[{s}] "));
    let standing = r
        .all_controls()
        .filter(|c| c.1.standing != Standing::Rejected)
        .map(|(set, c)| ControlStanding {
            gain_set: set.map(String::from),
            port: c.port.clone(),
            control: c.control.name(),
            standing: c.standing.word(),
            reason: c.standing.reason(),
        })
        .collect();
    Fixture {
        name: r.name.clone(),
        truth: r.truth.source.describe(),
        pairs: r.pairs.iter().map(pair).collect(),
        negative_controls_run: r.all_controls().count(),
        negative_controls_rejected: r
            .all_controls()
            .filter(|c| c.1.standing == Standing::Rejected)
            .count(),
        negative_controls_not_rejected: r
            .controls_passed()
            .map(|(set, c)| format!("{}{} {}", at(set), c.port, c.control.name()))
            .collect(),
        negative_controls_standing: standing,
        negative_controls: r.all_controls().map(|(set, c)| control_run(set, c)).collect(),
        expected_coverage: r.expected_coverage,
        short_coverage: r
            .short_coverage()
            .map(|(set, p)| format!("{}{} vs {}: {}", at(set), p.a, p.b, p.coverage()))
            .collect(),
        navigation: r
            .runs
            .iter()
            .map(|(id, run, m)| navigation(id, run.failure.as_ref(), m))
            .collect(),
        gain_sets: r.gain_sets.iter().map(gain_set).collect(),
    }
}

/// One control's run as the JSON carries it.
pub fn control_run(set: Option<&str>, c: &crate::judge::negative::ControlResult) -> ControlRun {
    use crate::judge::compare::Outcome;
    let rejected_at = match &c.result.outcome {
        Outcome::Diverged(d) => Some(RejectedAt { record: d.row, time: d.time, column: d.column }),
        _ => None,
    };
    ControlRun {
        gain_set: set.map(String::from),
        port: c.port.clone(),
        control: c.control.name(),
        description: c.control.describe(),
        standing: c.standing.word(),
        rejected_at,
        worst_ratio: c.result.worst_ratio,
        detail: c.result.outcome.detail(),
    }
}

/// Pretty JSON text with a final newline.
pub fn to_text<T: Serialize>(value: &T) -> String {
    serde_json::to_string_pretty(value).expect("the report serializes") + "\n"
}

#[derive(Serialize)]
pub struct LadderRung {
    pub label: String,
    /// What changed from the rung before.
    pub change: String,
    /// The comparison with the rung before (none for the first).
    pub comparison: Option<Pair>,
    /// The time of the largest position difference, s.
    pub at_time_s: f64,
    /// `start`, `within` (the tolerance), `explained` (by `change`, a switch) or `unexplained`.
    pub outcome: &'static str,
    /// The outcome in words, with the first difference.
    pub verdict: String,
}

#[derive(Serialize)]
pub struct LadderReport {
    pub schema: &'static str,
    pub version: &'static str,
    pub mission: String,
    pub variant: String,
    pub gains: String,
    pub rungs: Vec<LadderRung>,
    pub unexplained: usize,
}

pub fn ladder_report(
    mission_path: &std::path::Path,
    variant: &str,
    gains: &str,
    rungs: &[crate::judge::ladder::Rung],
    mission: &crate::io::mission::Mission,
) -> LadderReport {
    let rungs: Vec<LadderRung> = rungs.iter().map(|r| ladder_rung(r, mission)).collect();
    let unexplained = rungs.iter().filter(|r| r.outcome == "unexplained").count();
    LadderReport {
        schema: SCHEMA,
        version: env!("CARGO_PKG_VERSION"),
        mission: mission_path.display().to_string(),
        variant: variant.into(),
        gains: gains.into(),
        rungs,
        unexplained,
    }
}

fn ladder_rung(
    rung: &crate::judge::ladder::Rung,
    mission: &crate::io::mission::Mission,
) -> LadderRung {
    let (outcome, verdict) = match &rung.comparison {
        None => ("start", rung.change.clone()),
        Some(c) if c.agrees() => ("within", format!("within {} tolerance", c.class.describe())),
        Some(c) if rung.explained_by_change => {
            ("explained", format!("differs by exactly {} ({})", rung.change, c.outcome.detail()))
        }
        Some(c) => {
            ("unexplained", format!("UNEXPLAINED: {} ({})", rung.change, c.outcome.detail()))
        }
    };
    let at_time_s = rung
        .comparison
        .as_ref()
        .and_then(|c| mission.records.get(c.max_position_row))
        .map(|r| r.time())
        .unwrap_or(0.0);
    LadderRung {
        label: rung.label.clone(),
        change: rung.change.clone(),
        comparison: rung.comparison.as_ref().map(pair),
        at_time_s,
        outcome,
        verdict,
    }
}
