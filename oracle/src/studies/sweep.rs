//! `sans sweep`: implementations × gain grid × noise seeds × missions → one tidy CSV row per
//! run and GPS-fix period, measured against the truth (not the GPS). Each mission is made once
//! and shared by every gain set and implementation; the runs are spread over the cores with
//! rayon and collected in a fixed order, so the output is the same whatever the thread count.
//! `--shard K/N` runs every N-th run from K, and [`merge`] joins the parts of one sweep.

use std::collections::BTreeSet;
use std::path::Path;

use anyhow::{bail, Context as _};
use rayon::prelude::*;
use sha2::{Digest, Sha256};

use crate::implementations::{Run, RunOptions};
use crate::io::gains::GainOverrides;
use crate::io::mission::{field, Mission, FIX_PERIOD_GAP_S};
use crate::io::states::column;
use crate::io::truth::Truth;
use crate::judge::negative::lookup;

/// The gain grid: every combination of the listed values, with tied names copying another's.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// `(name, values)` in the order given, each value as written.
    pub axes: Vec<(String, Vec<String>)>,
    /// `(name, copies)`: `k2=k1`.
    pub ties: Vec<(String, String)>,
}

impl Grid {
    /// `k1=0,0.1,0.2;k2=k1;k4=0.7` (empty: the implementations' defaults, one gain set).
    pub fn parse(text: &str) -> anyhow::Result<Grid> {
        let mut grid = Grid { axes: vec![], ties: vec![] };
        let mut names = BTreeSet::new();
        for item in text.split(';').map(str::trim).filter(|s| !s.is_empty()) {
            let Some((name, values)) = item.split_once('=') else {
                bail!("--grid: expected name=v1,v2,… or name=other, found `{item}`")
            };
            let (name, values) = (name.trim(), values.trim());
            anyhow::ensure!(
                !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
                "--grid: `{name}` is not a gain's name (letters, digits and `_`)"
            );
            anyhow::ensure!(names.insert(name.to_string()), "--grid: `{name}` given twice");
            let list: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
            if list.len() == 1 && (list[0].starts_with('k') || list[0].starts_with("current_")) {
                grid.ties.push((name.into(), list[0].clone()));
            } else {
                anyhow::ensure!(
                    list.iter().all(|v| !v.is_empty()),
                    "--grid: `{name}` has an empty value"
                );
                grid.axes.push((name.into(), list));
            }
        }
        for (name, source) in &grid.ties {
            anyhow::ensure!(
                grid.axes.iter().any(|(n, _)| n == source),
                "--grid: `{name}={source}` copies `{source}`, which the grid does not list"
            );
        }
        // Every value is checked as a gain, and the sets counted, before any is made.
        for (name, values) in &grid.axes {
            for v in values {
                GainOverrides::parse(&format!("{name}={v}"))
                    .map_err(|e| anyhow::anyhow!("--grid: {e}"))?;
            }
        }
        for (name, source) in &grid.ties {
            let values = &grid.axes.iter().find(|(n, _)| n == source).expect("checked above").1;
            for v in values {
                GainOverrides::parse(&format!("{name}={v}"))
                    .map_err(|e| anyhow::anyhow!("--grid: {e}"))?;
            }
        }
        let count = grid.count();
        anyhow::ensure!(
            count <= MAX_GAIN_SETS,
            "--grid: {count} gain sets is more than {MAX_GAIN_SETS}: split the grid"
        );
        Ok(grid)
    }

    /// How many gain sets the grid expands to (saturating).
    pub fn count(&self) -> u64 {
        self.axes.iter().fold(1u64, |n, (_, values)| n.saturating_mul(values.len() as u64))
    }

    /// Every gain set, in a fixed order (the last axis varies fastest).
    pub fn sets(&self) -> anyhow::Result<Vec<GainOverrides>> {
        anyhow::ensure!(
            self.count() <= MAX_GAIN_SETS,
            "--grid: {} gain sets is more than {MAX_GAIN_SETS}: split the grid",
            self.count()
        );
        let mut sets: Vec<Vec<(String, String)>> = vec![vec![]];
        for (name, values) in &self.axes {
            sets = sets
                .into_iter()
                .flat_map(|s| {
                    values
                        .iter()
                        .map(move |v| [s.clone(), vec![(name.clone(), v.clone())]].concat())
                })
                .collect();
        }
        sets.into_iter()
            .map(|mut s| {
                for (name, source) in &self.ties {
                    let v = s.iter().find(|(n, _)| n == source).expect("checked").1.clone();
                    s.push((name.clone(), v));
                }
                let text: Vec<String> = s.iter().map(|(n, v)| format!("{n}={v}")).collect();
                GainOverrides::parse(&text.join(",")).map_err(|e| anyhow::anyhow!("--grid: {e}"))
            })
            .collect()
    }
}

/// `0..199` (inclusive, as the thesis counts draws) or a single seed.
pub fn parse_seeds(text: &str) -> anyhow::Result<Vec<u64>> {
    let number = |t: &str| {
        t.trim()
            .parse::<u64>()
            .with_context(|| format!("--seeds: expected a seed or a range A..B, found `{text}`"))
    };
    match text.split_once("..") {
        Some((a, b)) => {
            let (a, b) = (number(a)?, number(b.trim_start_matches('='))?);
            anyhow::ensure!(a <= b, "--seeds: the range {a}..{b} is reversed");
            anyhow::ensure!(b - a < 1_000_000, "--seeds: {} seeds is more than 10⁶", b - a + 1);
            Ok((a..=b).collect())
        }
        None => Ok(vec![number(text)?]),
    }
}

/// `K/N`: this part of N.
pub fn parse_shard(text: &str) -> anyhow::Result<(usize, usize)> {
    let parse = || -> Option<(usize, usize)> {
        let (k, n) = text.split_once('/')?;
        Some((k.trim().parse().ok()?, n.trim().parse().ok()?))
    };
    let (k, n) = parse().with_context(|| format!("--shard: expected K/N, found `{text}`"))?;
    anyhow::ensure!(
        n > 0 && k < n,
        "--shard {k}/{n}: K must be below N (parts 0/{n} … {}/{n})",
        n.max(1) - 1
    );
    Ok((k, n))
}

/// One mission of the sweep, with its truth and what made it.
pub struct SweepMission {
    pub label: String,
    pub seed: Option<u64>,
    pub mission: Mission,
    pub truth: Truth,
}

/// How a mission and its truth are made from its seed.
pub type MakeMission = Box<dyn Fn(Option<u64>) -> anyhow::Result<(Mission, Truth)> + Send + Sync>;

/// Where a sweep's missions come from: one per seed, each made on a worker when its runs
/// need it (so a sweep's memory does not grow with its seed count).
pub struct MissionSource {
    pub label: String,
    pub seeds: Vec<Option<u64>>,
    make: MakeMission,
}

impl MissionSource {
    pub fn new(label: String, seeds: Vec<Option<u64>>, make: MakeMission) -> Self {
        MissionSource { label, seeds, make }
    }

    pub fn len(&self) -> usize {
        self.seeds.len()
    }

    pub fn is_empty(&self) -> bool {
        self.seeds.is_empty()
    }

    /// The `k`-th mission.
    pub fn mission(&self, k: usize) -> anyhow::Result<SweepMission> {
        let seed = self.seeds[k];
        let (mission, truth) = (self.make)(seed)?;
        Ok(SweepMission { label: self.label.clone(), seed, mission, truth })
    }

    /// Every mission, made in parallel (for studies that run each many times: `tune`).
    pub fn all(&self) -> anyhow::Result<Vec<SweepMission>> {
        (0..self.len()).into_par_iter().map(|k| self.mission(k)).collect()
    }
}

/// The most filter records one sweep process runs (about an hour here at the filters'
/// speed); a larger study is split with `--shard K/N`.
pub const MAX_RECORDS: u64 = 20_000_000_000;
/// The most gain sets a grid may expand to.
pub const MAX_GAIN_SETS: u64 = 100_000;

/// The whole sweep: what runs, and its fingerprint (the same for every shard of it).
pub struct Sweep {
    pub implementations: Vec<String>,
    pub gains: Vec<GainOverrides>,
    pub missions: MissionSource,
    /// Everything that decides the rows (parameters and input files' content), for the
    /// fingerprint.
    pub definition: String,
}

pub const HEADER: &str = "sweep,shard,run,impl,mission,seed,k1,k2,k3,k4,kb,period,fix_time,error,error_north,error_east,rms_submerged,max_submerged,stopped,stopped_record,stop_reason,runs,periods";

/// Where and why a run stopped: the filter's own failure, or the first row with a
/// non-finite state (as `run` names it).
pub fn stop_of(run: &Run) -> Option<(usize, String)> {
    if let Some(f) = &run.failure {
        return Some((f.index, f.message.clone()));
    }
    run.states.rows.iter().enumerate().find_map(|(k, row)| {
        let (c, v) = row
            .values
            .iter()
            .enumerate()
            .find_map(|(c, v)| v.filter(|x| !x.is_finite()).map(|x| (c, x)))?;
        Some((k, format!("state column `{}` is {v}", crate::io::states::COLUMNS[c])))
    })
}

impl Sweep {
    /// The fingerprint of the definition: parts of different sweeps cannot be merged.
    pub fn fingerprint(&self) -> String {
        format!("{:x}", Sha256::digest(self.definition.as_bytes()))[..12].to_string()
    }

    /// Every run index in order: mission-major, then gain set, then implementation.
    pub fn runs(&self) -> usize {
        self.missions.len() * self.gains.len() * self.implementations.len()
    }

    /// How many runs shard `K/N` has.
    pub fn runs_in(&self, (k, n): (usize, usize)) -> usize {
        (self.runs() + n - 1 - k) / n
    }

    /// Writes the CSV of this shard (`(0, 1)`: all of it) to `out`, the rows in run order,
    /// a few missions at a time: each made on a worker, run by every gain set and
    /// implementation of the shard, written and dropped. Returns the rows written.
    pub fn write(
        &self,
        (k, n): (usize, usize),
        progress: &(dyn Fn() + Sync),
        out: &mut dyn std::io::Write,
    ) -> anyhow::Result<usize> {
        let ids: Vec<Box<dyn crate::implementations::Implementation>> =
            self.implementations.iter().map(|id| lookup(id)).collect::<anyhow::Result<_>>()?;
        let per_mission = self.gains.len() * ids.len();
        let fingerprint = self.fingerprint();
        writeln!(out, "{HEADER}")?;
        let mut written = 0;
        let batch = 4 * rayon::current_num_threads();
        let needed: Vec<usize> = (0..self.missions.len())
            .filter(|m| (m * per_mission..(m + 1) * per_mission).any(|r| r % n == k))
            .collect();
        for missions in needed.chunks(batch) {
            let texts: Vec<anyhow::Result<(String, usize)>> = missions
                .par_iter()
                .map(|&m| {
                    let sm = self.missions.mission(m)?;
                    let mine: Vec<usize> =
                        (m * per_mission..(m + 1) * per_mission).filter(|r| r % n == k).collect();
                    let rows: Vec<anyhow::Result<String>> = mine
                        .par_iter()
                        .map(|&r| {
                            let (g, i) = ((r % per_mission) / ids.len(), r % ids.len());
                            let run =
                                ids[i].run(&sm.mission, &self.gains[g], RunOptions::default())?;
                            progress();
                            Ok(self.rows(
                                &fingerprint,
                                r,
                                (k, n),
                                &self.implementations[i],
                                &sm,
                                &self.gains[g],
                                &run,
                            ))
                        })
                        .collect();
                    let text = rows.into_iter().collect::<anyhow::Result<String>>()?;
                    let count = text.lines().count();
                    Ok((text, count))
                })
                .collect();
            for t in texts {
                let (text, count) = t?;
                out.write_all(text.as_bytes())?;
                written += count;
            }
        }
        out.flush()?;
        Ok(written)
    }

    #[allow(clippy::too_many_arguments)]
    fn rows(
        &self,
        fingerprint: &str,
        r: usize,
        (k, n): (usize, usize),
        id: &str,
        sm: &SweepMission,
        gains: &GainOverrides,
        run: &Run,
    ) -> String {
        // The gains that ran: as the id's profile reads them (a LISP K1 alone is its K2 too).
        let profile =
            crate::registry::makeup(id).map_or(sans_reference::Profile::Clean, |m| m.defaults);
        let gains = gains.as_read_by(profile);
        let g = |name: &str| gains.text(name).unwrap_or("default").to_string();
        let seed = sm.seed.map(|s| s.to_string()).unwrap_or_default();
        let stop = stop_of(run);
        let (stopped, at, reason) = match &stop {
            Some((index, why)) => {
                ("true", (index + 1).to_string(), why.replace([',', '\n', '\r', '"'], " "))
            }
            None => ("false", String::new(), String::new()),
        };
        let prefix = format!(
            "{fingerprint},{k}/{n},{r},{id},{},{seed},{},{},{},{},{}",
            sm.label,
            g("k1"),
            g("k2"),
            g("k3"),
            g("k4"),
            g("kb")
        );
        let periods = periods_before(run, stop.as_ref(), &sm.mission, &sm.truth);
        let tail = format!("{stopped},{at},{reason},{}", self.runs());
        if periods.is_empty() {
            return format!("{prefix},,,,,,,,{tail},0\n");
        }
        let total = periods.len();
        periods
            .iter()
            .map(|p| {
                format!(
                    "{prefix},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{tail},{total}\n",
                    p.period, p.fix_time, p.error, p.north, p.east, p.rms, p.max
                )
            })
            .collect()
    }
}

/// One GPS-fix period of a run: the error just before its first fix and over the leg before.
#[derive(Debug, Clone, PartialEq)]
pub struct FixPeriod {
    /// 1 for the first period after the start.
    pub period: usize,
    pub fix_time: f64,
    /// `|estimate − truth|` at the record before the period's first fix, and its parts.
    pub error: f64,
    pub north: f64,
    pub east: f64,
    /// RMS and max of the error over the submerged leg before the period.
    pub rms: f64,
    pub max: f64,
}

/// The fix periods a run reached before it stopped ([`stop_of`]): every study measures a run
/// only up to there, so no non-finite number is ever reported.
pub fn periods_until_stop(run: &Run, mission: &Mission, truth: &Truth) -> Vec<FixPeriod> {
    periods_before(run, stop_of(run).as_ref(), mission, truth)
}

/// The fix periods before `stop` (a filter's own stop has no rows after it already; a
/// non-finite state's row and those after it are not measured).
fn periods_before(
    run: &Run,
    stop: Option<&(usize, String)>,
    mission: &Mission,
    truth: &Truth,
) -> Vec<FixPeriod> {
    let rows = match stop {
        Some((index, _)) if run.failure.is_none() => *index,
        _ => run.states.rows.len(),
    };
    fix_periods_within(run, rows, mission, truth)
}

/// The fix periods a run reached (a period starts at a fix more than 1.5 s after the last).
pub fn fix_periods(run: &Run, mission: &Mission, truth: &Truth) -> Vec<FixPeriod> {
    fix_periods_within(run, run.states.rows.len(), mission, truth)
}

/// [`fix_periods`] over the run's first `rows` rows.
fn fix_periods_within(run: &Run, rows: usize, mission: &Mission, truth: &Truth) -> Vec<FixPeriod> {
    let rows = &run.states.rows[..rows.min(run.states.rows.len())];
    let error = |k: usize| -> Option<(f64, f64)> {
        let row = rows.get(k)?;
        let (n, e) = truth.positions.get(k).copied().flatten()?;
        Some((row.values[column::NORTH]? - n, row.values[column::EAST]? - e))
    };
    // The leg's statistics take the records `compare` calls submerged (below the fix depth,
    // or outside the fix periods of a mission that never dives): one definition for both.
    let fixes: Vec<(f64, bool, f64)> =
        mission.records.iter().map(crate::judge::compare::fix).collect();
    let under = crate::judge::compare::submerged(&fixes);
    let mut out = vec![];
    let (mut last_fix, mut leg): (f64, Vec<f64>) = (f64::NEG_INFINITY, vec![]);
    // Whether a record since the last fix had its error measured: a period needs one.
    let mut measured = false;
    for (k, record) in mission.records.iter().enumerate() {
        if k >= rows.len() {
            break;
        }
        if !record.gps_fix() {
            if let Some((n, e)) = error(k) {
                measured = true;
                if under[k] {
                    leg.push(n.hypot(e));
                }
            }
            continue;
        }
        if record.time() - last_fix > FIX_PERIOD_GAP_S && k > 0 && measured {
            if let Some((n, e)) = error(k - 1) {
                let rms = if leg.is_empty() {
                    0.0
                } else {
                    (leg.iter().map(|x| x * x).sum::<f64>() / leg.len() as f64).sqrt()
                };
                out.push(FixPeriod {
                    period: out.len() + 1,
                    fix_time: record.wide[field::TIME],
                    error: n.hypot(e),
                    north: n,
                    east: e,
                    rms,
                    max: leg.iter().cloned().fold(0.0, f64::max),
                });
            }
        }
        leg.clear();
        measured = false;
        last_fix = record.time();
    }
    out
}

/// One row of a part, as `merge` checks it.
struct PartRow {
    run: usize,
    period: Option<usize>,
    runs: usize,
    periods: usize,
    line: String,
}

/// Reads one part's rows: one fingerprint, one shard, each row's run, period and counts.
fn part_rows(
    name: &str,
    text: &str,
    fingerprint: &mut Option<String>,
) -> anyhow::Result<((usize, usize), Vec<PartRow>)> {
    let mut lines = text.lines();
    anyhow::ensure!(
        lines.next() == Some(HEADER),
        "{name}:1: not a sweep part of this version (expected the header `{HEADER}`)"
    );
    let (mut shard, mut rows) = (None, vec![]);
    let columns = HEADER.split(',').count();
    for (i, line) in lines.enumerate() {
        let at = format!("{name}:{}", i + 2);
        let f: Vec<&str> = line.split(',').collect();
        anyhow::ensure!(
            f.len() == columns,
            "{at}: expected a sweep row of {columns} fields, found {}",
            f.len()
        );
        match fingerprint {
            None => *fingerprint = Some(f[0].to_string()),
            Some(fp) => anyhow::ensure!(
                fp == f[0],
                "{at}: from sweep {}, not {fp}: parts of different sweeps cannot be merged",
                f[0]
            ),
        }
        let this = parse_shard(f[1]).with_context(|| at.clone())?;
        anyhow::ensure!(shard.is_none_or(|s| s == this), "{at}: a second shard in one part");
        shard = Some(this);
        let number = |k: usize| {
            f[k].parse::<usize>().with_context(|| {
                format!(
                    "{at}: field `{}`: expected a whole number, found `{}`",
                    HEADER.split(',').nth(k).unwrap_or(""),
                    f[k]
                )
            })
        };
        let run = number(2)?;
        anyhow::ensure!(
            run % this.1 == this.0,
            "{at}: run {run} does not belong to shard {}/{}",
            this.0,
            this.1
        );
        let period = if f[11].is_empty() { None } else { Some(number(11)?) };
        finite_measures(&at, &f)?;
        rows.push(PartRow {
            run,
            period,
            runs: number(columns - 2)?,
            periods: number(columns - 1)?,
            line: line.to_string(),
        });
    }
    let shard = shard
        .with_context(|| format!("{name}: no rows (a shard with no runs need not be merged)"))?;
    Ok((shard, rows))
}

/// A sweep writes a measure (`fix_time` … `max_submerged`) only where it is finite (a stopped
/// run's are empty): anything else in a part was not written by a sweep.
fn finite_measures(at: &str, fields: &[&str]) -> anyhow::Result<()> {
    let names = HEADER.split(',');
    for (name, text) in names.zip(fields).skip(12).take(6) {
        anyhow::ensure!(
            text.is_empty() || text.parse::<f64>().is_ok_and(f64::is_finite),
            "{at}: field `{name}`: expected a finite number or nothing, found `{text}`"
        );
    }
    Ok(())
}

/// Joins the parts of one sweep in run order, checking they are the whole of it: one
/// fingerprint, every shard that has runs once, every run once with every one of its periods.
pub fn merge(parts: &[(String, String)]) -> anyhow::Result<String> {
    let (mut fingerprint, mut shards, mut rows) =
        (None::<String>, std::collections::BTreeMap::new(), vec![]);
    for (name, text) in parts {
        let ((k, n), part) = part_rows(name, text, &mut fingerprint)?;
        anyhow::ensure!(
            shards.values().next().is_none_or(|&(_, m): &(&String, usize)| m == n),
            "{name}: shard {k}/{n} of a sweep split in {}",
            shards.values().next().map_or(0, |s: &(&String, usize)| s.1)
        );
        anyhow::ensure!(shards.insert(k, (name, n)).is_none(), "{name}: shard {k}/{n} given twice");
        rows.extend(part);
    }
    let n = shards.values().next().context("no parts to merge")?.1;
    let runs = rows[0].runs;
    anyhow::ensure!(
        rows.iter().all(|r| r.runs == runs),
        "the parts disagree on the sweep's run count"
    );
    // The first few missing shards are named (the count may be huge in a corrupt part).
    let missing: Vec<String> = (0..n.min(runs))
        .filter(|k| !shards.contains_key(k))
        .take(5)
        .map(|k| format!("{k}/{n}"))
        .collect();
    anyhow::ensure!(missing.is_empty(), "shards missing: {}", missing.join(", "));
    rows.sort_by_key(|r| (r.run, r.period));
    let mut expected = 0;
    for group in rows.chunk_by(|a, b| a.run == b.run) {
        let (run, periods) = (group[0].run, group[0].periods);
        anyhow::ensure!(
            run == expected,
            "run {expected} is missing (its shard's part lacks its rows)"
        );
        let whole = |k: usize| if periods == 0 { None } else { Some(k + 1) };
        let complete = group.len() == periods.max(1)
            && group.iter().enumerate().all(|(k, r)| r.period == whole(k) && r.periods == periods);
        anyhow::ensure!(
            complete,
            "run {run}: {} rows for {periods} periods (a row deleted or repeated)",
            group.len()
        );
        expected += 1;
    }
    anyhow::ensure!(
        expected == runs,
        "the sweep has {runs} runs; the parts hold {expected} (the last runs are missing)"
    );
    let mut out = String::from(HEADER);
    out.push('\n');
    for row in rows {
        // The merged file is the whole sweep: its rows say so.
        let f: Vec<&str> = row.line.splitn(3, ',').collect();
        out += &format!("{},0/1,{}\n", f[0], f[2]);
    }
    Ok(out)
}

/// Writes a sweep's CSV (atomically) to `out`, or to standard output for `-`.
pub fn write(out: &Path, text: &str) -> anyhow::Result<()> {
    if out.as_os_str() == "-" {
        use std::io::Write;
        std::io::stdout().write_all(text.as_bytes())?;
        return Ok(());
    }
    crate::io::atomic::write_bytes(out, text.as_bytes())
}
