//! Comparing runs: alignment, per-column differences against the tolerance table, the first
//! divergence, and navigation metrics against the mission's true position.

use std::fmt;

use crate::implementations::{Failure, Run};
use crate::io::gains::GainOverrides;
use crate::io::mission::{Mission, MissionRecord, FIX_PERIOD_GAP_S};
use crate::io::states::{column, Columns, StateRow, COLUMNS};
use crate::io::truth::Truth;
use crate::judge::shadow::Shadow;
use crate::judge::tolerance::{Feedback, Largest, Place, Tolerances, Widest};
use crate::registry::pair_variant;
use crate::tolerance_class::ToleranceClass;
use step::{check_steps, with_steps, StepCheck};

/// Where two runs first part.
#[derive(Debug, Clone, PartialEq)]
pub struct Divergence {
    /// Row (= mission record) index.
    pub row: usize,
    pub time: f64,
    pub column: &'static str,
    pub a: String,
    pub b: String,
    pub tolerance: f64,
    /// Which check found it.
    pub check: Check,
}

/// The two checks a must-agree pair passes: its rows against the other side's within the
/// rounding of the whole run, and each row of the judged side against the reference's step
/// from its own row before (`compare::step`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    Trajectory,
    Step,
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (row, time) = (self.row, time_text(self.time));
        let (column, a, b, tolerance) = (self.column, &self.a, &self.b, self.tolerance);
        match self.check {
            Check::Trajectory => {
                write!(f, "record {row} (t = {time}), {column}: {a} vs {b} (tolerance {tolerance:.3e})")
            }
            Check::Step => write!(f, "record {row} (t = {time}), {column}: {a}, where the reference's step from the same side's record before gives {b} (tolerance {tolerance:.3e})"),
        }
    }
}

/// A record's time as it was read: a single-float time (a LISP-precision run's) as its own
/// shortest decimal (`193.90263`, not `193.9026336669922`), a double's as its.
pub fn time_text(t: f64) -> String {
    if t.is_finite() && (t as f32) as f64 == t {
        format!("{}", t as f32)
    } else {
        format!("{t}")
    }
}

/// The verdict on a pair.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Agree,
    Diverged(Divergence),
    /// One side stopped (the other did not, or at another record).
    Failed {
        side: String,
        failure: Failure,
    },
    /// Both sides agreed on every row and both stopped at the same record: the pair agrees,
    /// on a run that did not finish (reported, never silent).
    BothStopped {
        a: Failure,
        b: Failure,
        records: usize,
    },
    /// Both sides agreed on every row before `row`, from where the reference's own runs in
    /// the pair's narrow arithmetic and in `f64` part beyond what a comparison can decide
    /// (`reason`): neither agreement nor disagreement can be claimed after it.
    Undecidable {
        row: usize,
        time: f64,
        reason: String,
    },
}

pub use crate::judge::tolerance::THRESHOLD_WIDTH;

impl Outcome {
    /// The verdict word: `agree`, `stopped` (both, at the same record), `undecidable`,
    /// `diverged`, `failed`.
    pub fn verdict(&self) -> &'static str {
        match self {
            Outcome::Agree => "agree",
            Outcome::BothStopped { .. } => "stopped",
            Outcome::Undecidable { .. } => "undecidable",
            Outcome::Diverged(_) => "diverged",
            Outcome::Failed { .. } => "failed",
        }
    }

    /// The verdict as the tables print it for a pair: a disagreement in capitals when the
    /// pair must agree, else `differ` (an expected difference).
    pub fn label(&self, must_agree: bool) -> String {
        match self {
            Outcome::Agree | Outcome::BothStopped { .. } | Outcome::Undecidable { .. } => {
                self.verdict().to_string()
            }
            _ if must_agree => self.verdict().to_uppercase(),
            _ => "differ".to_string(),
        }
    }

    /// What happened, in one line (empty for agreement).
    pub fn detail(&self) -> String {
        match self {
            Outcome::Agree => String::new(),
            Outcome::Diverged(d) => format!("first divergence: {d}"),
            Outcome::Failed { side, failure } => format!("{side} stopped at {failure}"),
            Outcome::BothStopped { a, b, records } => format!(
                "both stopped at record {} of {records} (t = {}): {}; {}",
                a.index,
                time_text(a.time),
                a.message,
                b.message
            ),
            Outcome::Undecidable { row, time, reason } => {
                let time = time_text(*time);
                format!("agree on every record before {row}; undecidable from record {row} (t = {time}): {reason}")
            }
        }
    }
}

/// Where a pair's tolerance was widest and where its worst ratio occurred, in one line.
pub fn tolerance_note(r: &PairResult) -> String {
    let at = |p: &Place| format!("record {} (t = {}, {})", p.row, time_text(p.time), p.column);
    let estimate = if r.measured { "shadow estimate" } else { "linearised bound" };
    let worst = match &r.worst {
        Some(w) => format!(
            "worst |Δ| {:.3e} of tolerance {:.3e} at {}",
            w.difference,
            w.tolerance,
            at(&w.place)
        ),
        None => "identical runs".to_string(),
    };
    format!("{estimate}; widest position tolerance at {}; {worst}", at(&r.widest.position))
}

impl fmt::Display for Largest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "largest tolerance: position {:.3e} ft, velocity {:.3e} ft/s, current {:.3e} ft/s, attitude {:.3e} rad", self.position, self.velocity, self.current, self.attitude)
    }
}

/// The result of comparing two runs.
#[derive(Debug, Clone, PartialEq)]
pub struct PairResult {
    pub a: String,
    pub b: String,
    pub class: ToleranceClass,
    pub outcome: Outcome,
    /// Rows compared.
    pub rows: usize,
    /// Largest |a − b| per column.
    pub max: [f64; 15],
    /// Largest horizontal position difference, its row, and the RMS over rows.
    pub max_position: f64,
    pub max_position_row: usize,
    pub rms_position: f64,
    /// Largest ratio of a difference to its tolerance (< 1 when agreeing; every tolerance is
    /// at least its floor, so the ratio stays readable on rows near zero).
    pub worst_ratio: f64,
    /// Where that ratio occurred, with the difference and the tolerance there.
    pub worst: Option<Worst>,
    /// The columns both sides must write on every row (`registry::required_columns`).
    pub required: Columns,
    /// The largest tolerance used, by quantity, and where each occurred.
    pub largest_tolerance: Largest,
    pub widest: Widest,
    /// Whether the shadow estimate decided (else the linearised bound alone).
    pub measured: bool,
    /// The mission's records (the rows a full comparison covers).
    pub records: usize,
    /// The branches of the inclination threshold where one side went one way and the
    /// reference the other, and the reference was made to follow (`branch`).
    pub followed: Vec<Followed>,
    /// A branch found and not yet followed (`branch::follow` takes it).
    pending: Option<branch::Point>,
    /// The step check of the first side, for a must-agree pair whose first side is not a
    /// reference (`compare::step`).
    pub steps: Option<StepCheck>,
}

/// A record where the judged side took one branch of the inclination threshold and the
/// reference the other, within what the reference's rounding allows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Followed {
    pub row: usize,
    pub time: f64,
    /// What the reference was made to do there.
    pub branch: crate::implementations::Branch,
    /// The tilt argument nearest ±1 at that record.
    pub argument: f64,
}

/// The row and column of a comparison's largest difference-to-tolerance ratio.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Worst {
    pub place: Place,
    pub difference: f64,
    pub tolerance: f64,
}

impl PairResult {
    fn new(a: &str, b: &str, class: ToleranceClass) -> Self {
        PairResult {
            a: a.to_string(),
            b: b.to_string(),
            class,
            outcome: Outcome::Agree,
            rows: 0,
            max: [0.0; 15],
            max_position: 0.0,
            max_position_row: 0,
            rms_position: 0.0,
            worst_ratio: 0.0,
            worst: None,
            required: Columns::of(&[]),
            largest_tolerance: Largest::default(),
            widest: Widest::default(),
            measured: false,
            records: 0,
            followed: vec![],
            pending: None,
            steps: None,
        }
    }

    /// Whether the pair agrees within its tolerance on every row (possibly of runs that both
    /// stopped at the same record).
    pub fn agrees(&self) -> bool {
        matches!(self.outcome, Outcome::Agree | Outcome::BothStopped { .. })
    }

    /// Whether the comparison could not decide from some record on (every row before it
    /// agreed): neither a conformance nor a failure.
    pub fn undecidable(&self) -> bool {
        matches!(self.outcome, Outcome::Undecidable { .. })
    }

    /// Whether the pair disagrees: a divergence, or one side stopping alone.
    pub fn disagrees(&self) -> bool {
        !self.agrees() && !self.undecidable()
    }

    /// The share of the mission's records compared (1 for an empty mission).
    pub fn covered(&self) -> f64 {
        if self.records == 0 {
            1.0
        } else {
            self.rows.min(self.records) as f64 / self.records as f64
        }
    }

    /// What the verdict covered: records compared of the mission's, why any were not, and
    /// the branches followed.
    pub fn coverage(&self) -> String {
        let mut text = format!("compared {} of {} records", self.rows, self.records);
        match &self.outcome {
            Outcome::BothStopped { a, .. } => {
                text += &format!(
                    "; not after record {}, where both stopped (the original's behaviour)",
                    a.index
                )
            }
            Outcome::Undecidable { row, .. } => {
                text += &format!("; not from record {row}, undecidable")
            }
            _ => {}
        }
        if !self.followed.is_empty() {
            let rows: Vec<String> = self
                .followed
                .iter()
                .map(|f| format!("{} ({:?}, argument {:.9})", f.row, f.branch, f.argument))
                .collect();
            text += &format!(
                "; the reference followed the other side's branch of the inclination threshold at record {}",
                rows.join(", ")
            );
        }
        if let Some(steps) = &self.steps {
            text += &format!(
                "; {} rows of {} each checked against the reference's step from its row before",
                steps.rows, self.a
            );
        }
        text
    }

    /// Records the first divergence; `divergence` is only made (its values written out) then.
    /// (It also keeps the first divergence only.)
    fn diverge(&mut self, divergence: impl FnOnce() -> Divergence) {
        if self.outcome == Outcome::Agree {
            self.outcome = Outcome::Diverged(divergence());
        }
    }

    /// Compares one row: the time, the step kind, and every value against its tolerance; a
    /// column the pair must write ([`PairResult::required`]) left empty on either side is a
    /// disagreement there.
    fn compare_row(&mut self, row: usize, ra: &StateRow, rb: &StateRow, tol: &[Option<f64>; 15]) {
        let (ta, tb) = (ra.time(), rb.time());
        let exact = |text: String, column| Divergence {
            row,
            time: ta,
            column,
            a: text,
            b: String::new(),
            tolerance: 0.0,
            check: Check::Trajectory,
        };
        // Times come from the same record: equal, or equal as single-floats when one side
        // read the record's time as a single.
        if ta != tb && (ta as f32) != (tb as f32) {
            self.diverge(|| Divergence { b: format!("{tb}"), ..exact(format!("{ta}"), "time") });
        }
        if ra.step != rb.step {
            self.diverge(|| Divergence {
                b: rb.step.to_string(),
                ..exact(ra.step.to_string(), "step")
            });
        }
        for (c, t) in tol.iter().enumerate().skip(1) {
            match (ra.values[c], rb.values[c], *t) {
                (Some(x), Some(y), Some(t)) => self.compare_value(row, ta, c, x, y, t),
                // A column the pair does not both keep is a state one implementation does not
                // have (the LISP has no depth, the C++ no rate biases): not compared.
                (x, y, _) if self.required.contains(c) && (x.is_none() || y.is_none()) => {
                    let text = |v: Option<f64>| v.map_or("empty".to_string(), |v| format!("{v:?}"));
                    self.diverge(|| Divergence { b: text(y), ..exact(text(x), COLUMNS[c]) });
                }
                _ => {}
            }
        }
    }

    /// A non-finite value on either side is never agreement, not even against the same one.
    fn compare_value(&mut self, row: usize, time: f64, c: usize, x: f64, y: f64, t: f64) {
        let w = value::measure(Place { row, time, column: COLUMNS[c] }, x, y, t);
        self.max[c] = self.max[c].max(w.difference);
        value::keep_worst(&mut self.worst_ratio, &mut self.worst, w);
        if w.beyond() {
            self.diverge(|| w.divergence(x, y, Check::Trajectory));
        }
    }

    /// After the rows: a side that stopped (at the inclination threshold, a branch to follow:
    /// `branch::stop_point`), or runs of different lengths.
    fn finish(&mut self, a: &Run, b: &Run, mission: &Mission, shadow: Option<&Shadow>) {
        let records = mission.records.len();
        match (&a.failure, &b.failure) {
            (Some(fa), Some(fb)) if fa.index == fb.index => {
                if self.outcome == Outcome::Agree {
                    self.outcome = Outcome::BothStopped { a: fa.clone(), b: fb.clone(), records };
                }
            }
            (Some(failure), _) | (None, Some(failure)) => {
                let side = if a.failure.as_ref() == Some(failure) { &self.a } else { &self.b };
                if self.outcome == Outcome::Agree {
                    self.pending = branch::stop_point(a, b, mission, shadow);
                    if self.pending.is_some() {
                        return;
                    }
                    self.outcome = Outcome::Failed { side: side.clone(), failure: failure.clone() };
                }
            }
            (None, None) => {}
        }
        let (la, lb) = (a.states.rows.len(), b.states.rows.len());
        if la != lb {
            let rows = self.rows;
            self.diverge(|| Divergence {
                row: rows,
                time: f64::NAN,
                column: "rows",
                a: la.to_string(),
                b: lb.to_string(),
                tolerance: 0.0,
                check: Check::Trajectory,
            });
        }
    }
}

/// The feedback the tolerance of a pair assumes: the gains given, each one not given the
/// default of the first side's original (K1 = K2 = 1.0 in the C++'s toetypes.h, .6 in the
/// LISP's `*filter-parameter-list*`; an id the registry does not know takes the LISP's, so a
/// caller comparing such runs, like the ladder, gives every gain), and the variant both sides
/// share.
pub fn feedback(gains: &GainOverrides, a_id: &str, b_id: &str) -> Feedback {
    let profile =
        crate::registry::makeup(a_id).map_or(sans_reference::Profile::Lisp, |m| m.defaults);
    let d = sans_reference::Gains::<f64>::defaults(profile);
    let gains = gains.as_read_by(profile);
    let g = |name: &str, default: f64| gains.wide(name).unwrap_or(default);
    Feedback {
        k1: g("k1", d.k1),
        k2: g("k2", d.k2),
        k3: g("k3", d.k3),
        k4: g("k4", d.k4),
        kb: g("kb", d.kb),
        variant: pair_variant(a_id, b_id),
    }
}

/// One side of a comparison: its id and its run.
pub type Side<'a> = (&'a str, &'a Run);

/// Compares run `b` against run `a` (whose rows set the tolerance scale) on `mission`, the
/// mission both ran; the current's coupling is that of the variant both ids name. A pair
/// that must agree is decided by its shadow estimate ([`Shadow::of_pair`], two reference
/// runs); [`compare_shadowed`] takes one measured once for several comparisons.
pub fn compare_runs(
    a: Side,
    b: Side,
    class: ToleranceClass,
    gains: &GainOverrides,
    mission: &Mission,
) -> PairResult {
    let shadow = crate::registry::must_agree(a.0, b.0)
        .and_then(|_| Shadow::of_pair(a.0, b.0, class, gains, mission));
    compare_shadowed(a, b, class, gains, mission, shadow.as_ref())
}

/// [`compare_runs`] with the shadow given (`None`: the linearised bound alone decides). Where
/// the sides take different branches of the inclination threshold within the reference's
/// rounding, the reference is made to follow the judged side and every later row is compared
/// with that run (`branch::follow`).
pub fn compare_shadowed(
    a: Side,
    b: Side,
    class: ToleranceClass,
    gains: &GainOverrides,
    mission: &Mission,
    shadow: Option<&Shadow>,
) -> PairResult {
    let result = compare_once(a, b, class, gains, mission, shadow, None);
    let steps = check_steps(a, b.0, class, gains, feedback(gains, a.0, b.0), mission);
    with_steps(branch::follow(result, a, b, gains, mission), steps)
}

/// The tolerances of a pair row by row, computed once from its first side: several runs
/// compared against that side (the negative controls against a port) share them, as they
/// depend on the first side's rows, the mission and the shadow alone.
pub struct RowTolerances {
    rows: Vec<[Option<f64>; 15]>,
    largest: Largest,
    widest: Widest,
}

impl RowTolerances {
    /// The tolerances [`compare_shadowed`] holds `a` to under `gains` with `shadow`.
    pub fn of(
        (a_id, a): Side,
        b_id: &str,
        class: ToleranceClass,
        gains: &GainOverrides,
        mission: &Mission,
        shadow: Option<&Shadow>,
    ) -> RowTolerances {
        let mut tolerances = tolerances_of(class, feedback(gains, a_id, b_id), shadow);
        let none = MissionRecord::from_wide([0.0; 16]);
        let rows = (a.states.rows.iter().enumerate())
            .map(|(row, ra)| tolerances.next_of(row, ra, mission.records.get(row).unwrap_or(&none)))
            .collect();
        RowTolerances {
            rows,
            largest: tolerances.table.largest(),
            widest: tolerances.table.widest(),
        }
    }

    /// The tolerances of row `row`.
    pub fn at(&self, row: usize) -> Option<&[Option<f64>; 15]> {
        self.rows.get(row)
    }

    /// The largest tolerance of each column over every row (`None` for a column no row has).
    pub fn largest_by_column(&self) -> [Option<f64>; 15] {
        let mut out = [None; 15];
        for row in &self.rows {
            for (slot, t) in out.iter_mut().zip(row) {
                if let Some(t) = *t {
                    *slot = Some(slot.map_or(t, |s: f64| s.max(t)));
                }
            }
        }
        out
    }
}

/// [`compare_shadowed`] with the first side's tolerances computed already (`tolerances`, of
/// this very side, pair, gains, mission and shadow), and without the first side's step check:
/// the negative controls stand in for the second side, and the first, a port, is step-checked
/// in its own pair's comparison.
pub fn compare_with_tolerances(
    a: Side,
    b: Side,
    class: ToleranceClass,
    gains: &GainOverrides,
    mission: &Mission,
    shadow: Option<&Shadow>,
    tolerances: &RowTolerances,
) -> PairResult {
    let result = compare_once(a, b, class, gains, mission, shadow, Some(tolerances));
    branch::follow(result, a, b, gains, mission)
}

/// One pass over the rows of two runs: stops at a branch of the threshold (left `pending`)
/// or where the shadow can no longer decide ([`Outcome::Undecidable`]); each row's tolerance
/// from `given`, or computed as it goes.
fn compare_once(
    (a_id, a): Side,
    (b_id, b): Side,
    class: ToleranceClass,
    gains: &GainOverrides,
    mission: &Mission,
    shadow: Option<&Shadow>,
    given: Option<&RowTolerances>,
) -> PairResult {
    let mut result = PairResult::new(a_id, b_id, class);
    result.measured = shadow.is_some();
    result.records = mission.records.len();
    result.required = crate::registry::required_columns(a_id, b_id);
    let limits = crate::judge::tolerance::bound_for(mission);
    let mut tolerances = tolerances_of(class, feedback(gains, a_id, b_id), shadow);
    let mut sum_squares = 0.0;
    let none = MissionRecord::from_wide([0.0; 16]);
    for (row, (ra, rb)) in a.states.rows.iter().zip(&b.states.rows).enumerate() {
        let record = mission.records.get(row).unwrap_or(&none);
        if result.outcome == Outcome::Agree {
            let previous = row.checked_sub(1).map(|k| &a.states.rows[k]);
            result.pending = branch::row_point(row, previous, [ra, rb], record, shadow);
            if result.pending.is_some() {
                break;
            }
            if let Some(reason) = shadow.and_then(|s| undecidable_at(s, row, &limits)) {
                result.outcome = Outcome::Undecidable { row, time: ra.time(), reason };
                break;
            }
        }
        let tol = match given {
            Some(given) => given.rows[row],
            None => tolerances.next_of(row, ra, record),
        };
        result.rows += 1;
        result.compare_row(row, ra, rb, &tol);
        if let Some(p) = horizontal_difference(ra, rb) {
            sum_squares += p * p;
            if p > result.max_position {
                result.max_position = p;
                result.max_position_row = row;
            }
        }
    }
    if result.rows > 0 {
        result.rms_position = (sum_squares / result.rows as f64).sqrt();
    }
    (result.largest_tolerance, result.widest) = match given {
        Some(given) => (given.largest, given.widest),
        None => (tolerances.table.largest(), tolerances.table.widest()),
    };
    if result.pending.is_none() && !result.undecidable() {
        result.finish(a, b, mission, shadow);
    }
    result
}

/// Why the shadow cannot decide row `row`, if it cannot: the reference's own two runs take
/// different steps there, or their distance alone passes what the comparison must resolve on
/// this mission (`limits`: the sizes of the late negative controls, `tolerance::bound_for`).
fn undecidable_at(shadow: &Shadow, row: usize, limits: &Largest) -> Option<String> {
    if shadow.parted == Some(row) {
        return Some("the reference's own runs in the pair's arithmetic and in f64 take different steps here".to_string());
    }
    let distance = shadow.at(row)?;
    let groups: [(&[usize], f64, &str); 4] = [
        (&[column::NORTH, column::EAST], limits.position, "ft"),
        (&[column::V_NORTH, column::V_EAST], limits.velocity, "ft/s"),
        (&[column::CURRENT_NORTH, column::CURRENT_EAST], limits.current, "ft/s"),
        (&[column::ROLL, column::PITCH, column::HEADING], limits.attitude, "rad"),
    ];
    for (columns, limit, unit) in groups {
        for &c in columns {
            let d = distance[c].unwrap_or(0.0);
            if d > limit || d.is_nan() {
                return Some(format!("the reference's own runs in the pair's arithmetic and in f64 are {d:.3e} {unit} apart in {} here, beyond the {limit:.1e} {unit} a comparison must resolve on this mission: rounding alone decides the rest", COLUMNS[c]));
            }
        }
    }
    None
}

/// The tolerance of each row of a pair: its table, decided by its shadow where it has one.
pub struct PairTolerances<'s> {
    pub table: Tolerances,
    shadow: Option<&'s Shadow>,
}

/// The tolerances a pair of `class` under `feedback` is held to, row by row.
pub fn tolerances_of(
    class: ToleranceClass,
    feedback: Feedback,
    shadow: Option<&Shadow>,
) -> PairTolerances<'_> {
    let table = Tolerances::new(class, feedback);
    PairTolerances { table: if shadow.is_some() { table.measured() } else { table }, shadow }
}

impl PairTolerances<'_> {
    /// The tolerances of row `row`, the first side's `reference` row of mission `record`.
    pub fn next_of(
        &mut self,
        row: usize,
        reference: &StateRow,
        record: &MissionRecord,
    ) -> [Option<f64>; 15] {
        match self.shadow {
            Some(shadow) => self.table.next_measured(reference, record, shadow.at(row)),
            None => self.table.next(reference, record),
        }
    }
}

/// The horizontal distance between two rows' positions (infinite when either is not finite).
fn horizontal_difference(a: &StateRow, b: &StateRow) -> Option<f64> {
    let dn = a.values[column::NORTH]? - b.values[column::NORTH]?;
    let de = a.values[column::EAST]? - b.values[column::EAST]?;
    let d = dn.hypot(de);
    Some(if d.is_finite() { d } else { f64::INFINITY })
}

/// Navigation error against the true position ([`Truth`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// Horizontal error at every row, ft, where the truth is known.
    pub error: Vec<Option<f64>>,
    /// RMS and largest error over the [`submerged`] records, ft (0 without any).
    pub rms: f64,
    pub max: f64,
    /// The error just before each GPS fix period (the thesis's yardstick: how far dead
    /// reckoning drifted while submerged): (time of the period's first fix, error). Against
    /// the truth at the record before the fix, or, with GPS fixes only, the fix itself.
    pub before_fix_periods: Vec<(f64, f64)>,
    /// Circular error probable over the [`submerged`] records, ft: the radius that holds 50 %
    /// and 95 % of them (`None` without such records or truth there).
    pub cep50: Option<f64>,
    pub cep95: Option<f64>,
}

/// The `p`-quantile (0 … 1) of `values` by the nearest-rank rule.
pub fn quantile(values: &[f64], p: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    let rank = ((p * v.len() as f64).ceil() as usize).clamp(1, v.len());
    // The rank-th smallest without sorting the rest (`check` takes two of every run's).
    Some(*v.select_nth_unstable_by(rank - 1, f64::total_cmp).1)
}

/// The median of the finite values, as every median of the suite: the mean of the middle two
/// of an even count (`None` when there is none).
pub fn median(values: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some((v[n / 2 - 1] + v[n / 2]) / 2.0),
    }
}

/// Navigation metrics of a run on its mission, against `truth`.
pub fn metrics(run: &Run, mission: &Mission, truth: &Truth) -> Metrics {
    let positions: Vec<_> = run.states.rows.iter().map(position).collect();
    let fixes: Vec<_> = mission.records.iter().map(fix).collect();
    metrics_of(&positions, &fixes, truth)
}

/// A row's estimated position, north and east.
pub fn position(row: &StateRow) -> Option<(f64, f64)> {
    Some((row.values[column::NORTH]?, row.values[column::EAST]?))
}

/// A record's time and whether it is a GPS fix.
pub fn fix(record: &MissionRecord) -> (f64, bool, f64) {
    (record.time(), record.gps_fix(), record.wide[crate::io::mission::field::DEPTH])
}

/// The depth above which the vehicle has GPS (ft): the thesis's `tag-for-GPS-fix` tags a
/// record for a fix only above it (`posture z < .25`, port/src/perfect_autopilot.rs).
pub const FIX_DEPTH: f64 = 0.25;

/// Which records are submerged, for the navigation statistics: those at or below
/// [`FIX_DEPTH`]; in a mission that never dives (a recording from a car or a surface craft),
/// every record outside a fix period (a fix, or between two fixes at most 1.5 s apart).
pub fn submerged(fixes: &[(f64, bool, f64)]) -> Vec<bool> {
    let deep: Vec<bool> = fixes.iter().map(|&(_, _, depth)| depth >= FIX_DEPTH).collect();
    if deep.iter().any(|&d| d) {
        return deep;
    }
    let times: Vec<f64> = fixes.iter().filter(|f| f.1).map(|f| f.0).collect();
    fixes
        .iter()
        .map(|&(time, gps_fix, _)| {
            let k = times.partition_point(|&t| t <= time);
            let between = k > 0 && k < times.len() && times[k] - times[k - 1] <= FIX_PERIOD_GAP_S;
            !(gps_fix || between)
        })
        .collect()
}

/// [`metrics`] from what it takes of the run and the mission: each row's [`position`] and each
/// record's [`fix`] (a streamed run gathers only those).
pub fn metrics_of(
    positions: &[Option<(f64, f64)>],
    fixes: &[(f64, bool, f64)],
    truth: &Truth,
) -> Metrics {
    let error_at = |k: usize, at: usize| -> Option<f64> {
        let (north, east) = positions.get(k).copied().flatten()?;
        let (n, e) = truth.positions.get(at).copied().flatten()?;
        Some((north - n).hypot(east - e))
    };
    let error: Vec<Option<f64>> =
        (0..positions.len().min(fixes.len())).map(|k| error_at(k, k)).collect();
    let under = submerged(fixes);
    let known: Vec<f64> =
        error.iter().zip(&under).filter(|(_, s)| **s).filter_map(|(e, _)| *e).collect();
    let rms = if known.is_empty() {
        0.0
    } else {
        (known.iter().map(|e| e * e).sum::<f64>() / known.len() as f64).sqrt()
    };
    let max = known.iter().cloned().fold(0.0, f64::max);
    let mut before_fix_periods = vec![];
    let mut last_fix_time = f64::NEG_INFINITY;
    for (k, &(time, gps_fix, _)) in fixes.iter().enumerate() {
        if gps_fix {
            if time - last_fix_time > FIX_PERIOD_GAP_S && k > 0 {
                if let Some(e) = error_at(k - 1, k - 1).or_else(|| error_at(k - 1, k)) {
                    before_fix_periods.push((time, e));
                }
            }
            last_fix_time = time;
        }
    }
    Metrics {
        error,
        rms,
        max,
        before_fix_periods,
        cep50: median(&known),
        cep95: quantile(&known, 0.95),
    }
}

pub(crate) mod branch;
pub mod step;
mod value;

#[cfg(test)]
mod tests;
