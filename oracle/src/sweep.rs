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

use crate::gains::GainOverrides;
use crate::implementations::{Run, RunOptions};
use crate::mission::{field, Mission};
use crate::registry::lookup;
use crate::states::column;
use crate::truth::Truth;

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
            let Some((name, values)) = item.split_once('=') else { bail!("--grid: expected name=v1,v2,… or name=other, found `{item}`") };
            let (name, values) = (name.trim(), values.trim());
            anyhow::ensure!(names.insert(name.to_string()), "--grid: `{name}` given twice");
            let list: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
            if list.len() == 1 && (list[0].starts_with('k') || list[0].starts_with("current_")) {
                grid.ties.push((name.into(), list[0].clone()));
            } else {
                anyhow::ensure!(list.iter().all(|v| !v.is_empty()), "--grid: `{name}` has an empty value");
                grid.axes.push((name.into(), list));
            }
        }
        for (name, source) in &grid.ties {
            anyhow::ensure!(grid.axes.iter().any(|(n, _)| n == source), "--grid: `{name}={source}` copies `{source}`, which the grid does not list");
        }
        // Every value is checked as a gain now, before anything runs.
        grid.sets()?;
        Ok(grid)
    }

    /// Every gain set, in a fixed order (the last axis varies fastest).
    pub fn sets(&self) -> anyhow::Result<Vec<GainOverrides>> {
        let mut sets: Vec<Vec<(String, String)>> = vec![vec![]];
        for (name, values) in &self.axes {
            sets = sets.into_iter().flat_map(|s| values.iter().map(move |v| [s.clone(), vec![(name.clone(), v.clone())]].concat())).collect();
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
    let number = |t: &str| t.trim().parse::<u64>().with_context(|| format!("--seeds: expected a seed or a range A..B, found `{text}`"));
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
    anyhow::ensure!(n > 0 && k < n, "--shard {k}/{n}: K must be below N (parts 0/{n} … {}/{n})", n.max(1) - 1);
    Ok((k, n))
}

/// One mission of the sweep, with its truth and what made it.
pub struct SweepMission {
    pub label: String,
    pub seed: Option<u64>,
    pub mission: Mission,
    pub truth: Truth,
}

/// The whole sweep: what runs, and its fingerprint (the same for every shard of it).
pub struct Sweep {
    pub implementations: Vec<String>,
    pub gains: Vec<GainOverrides>,
    pub missions: Vec<SweepMission>,
    /// Everything that decides the rows (parameters and missions), for the fingerprint.
    pub definition: String,
}

pub const HEADER: &str = "sweep,shard,run,impl,mission,seed,k1,k2,k3,k4,kb,period,fix_time,error,error_north,error_east,rms_submerged,max_submerged,stopped,stopped_record";

impl Sweep {
    /// The fingerprint of the definition: parts of different sweeps cannot be merged.
    pub fn fingerprint(&self) -> String {
        format!("{:x}", Sha256::digest(self.definition.as_bytes()))[..12].to_string()
    }

    /// Every run index in order: mission-major, then gain set, then implementation.
    fn runs(&self) -> usize {
        self.missions.len() * self.gains.len() * self.implementations.len()
    }

    /// The CSV of this shard (`(0, 1)`: all of it), the rows in run order.
    pub fn run(&self, (k, n): (usize, usize), progress: &(dyn Fn() + Sync)) -> anyhow::Result<String> {
        let ids: Vec<Box<dyn crate::implementations::Implementation>> = self.implementations.iter().map(|id| lookup(id)).collect::<anyhow::Result<_>>()?;
        let mine: Vec<usize> = (0..self.runs()).filter(|r| r % n == k).collect();
        let fingerprint = self.fingerprint();
        let rows: Vec<anyhow::Result<String>> = mine
            .par_iter()
            .map(|&r| {
                let (m, rest) = (r / (self.gains.len() * ids.len()), r % (self.gains.len() * ids.len()));
                let (g, i) = (rest / ids.len(), rest % ids.len());
                let sm = &self.missions[m];
                let run = ids[i].run(&sm.mission, &self.gains[g], RunOptions::default())?;
                progress();
                Ok(self.rows(&fingerprint, r, (k, n), &self.implementations[i], sm, &self.gains[g], &run))
            })
            .collect();
        let mut out = String::from(HEADER);
        out.push('\n');
        for r in rows {
            out += &r?;
        }
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    fn rows(&self, fingerprint: &str, r: usize, (k, n): (usize, usize), id: &str, sm: &SweepMission, gains: &GainOverrides, run: &Run) -> String {
        let g = |name: &str| gains.text(name).unwrap_or("default").to_string();
        let seed = sm.seed.map(|s| s.to_string()).unwrap_or_default();
        let (stopped, at) = match &run.failure {
            Some(f) => ("true", (f.index + 1).to_string()),
            None => ("false", String::new()),
        };
        let prefix = format!("{fingerprint},{k}/{n},{r},{id},{},{seed},{},{},{},{},{}", sm.label, g("k1"), g("k2"), g("k3"), g("k4"), g("kb"));
        let periods = fix_periods(run, &sm.mission, &sm.truth);
        if periods.is_empty() {
            return format!("{prefix},,,,,,,,{stopped},{at}\n");
        }
        periods.iter().map(|p| format!("{prefix},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{stopped},{at}\n", p.period, p.fix_time, p.error, p.north, p.east, p.rms, p.max)).collect()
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

/// The fix periods a run reached (a period starts at a fix more than 1.5 s after the last).
pub fn fix_periods(run: &Run, mission: &Mission, truth: &Truth) -> Vec<FixPeriod> {
    let error = |k: usize| -> Option<(f64, f64)> {
        let row = run.states.rows.get(k)?;
        let (n, e) = truth.positions.get(k).copied().flatten()?;
        Some((row.values[column::NORTH]? - n, row.values[column::EAST]? - e))
    };
    let mut out = vec![];
    let (mut last_fix, mut leg): (f64, Vec<f64>) = (f64::NEG_INFINITY, vec![]);
    for (k, record) in mission.records.iter().enumerate() {
        if k >= run.states.rows.len() {
            break;
        }
        if !record.gps_fix() {
            if let Some((n, e)) = error(k) {
                leg.push(n.hypot(e));
            }
            continue;
        }
        if record.time() - last_fix > 1.5 && k > 0 && !leg.is_empty() {
            if let Some((n, e)) = error(k - 1) {
                let rms = (leg.iter().map(|x| x * x).sum::<f64>() / leg.len() as f64).sqrt();
                out.push(FixPeriod { period: out.len() + 1, fix_time: record.wide[field::TIME], error: n.hypot(e), north: n, east: e, rms, max: leg.iter().cloned().fold(0.0, f64::max) });
            }
        }
        leg.clear();
        last_fix = record.time();
    }
    out
}

/// Joins the parts of one sweep (every shard once, all of one fingerprint) in run order.
pub fn merge(parts: &[(String, String)]) -> anyhow::Result<String> {
    let mut rows: Vec<(usize, String)> = vec![];
    let (mut fingerprint, mut shards, mut total) = (None::<String>, BTreeSet::new(), None::<usize>);
    for (name, text) in parts {
        let mut lines = text.lines();
        anyhow::ensure!(lines.next() == Some(HEADER), "{name}:1: not a sweep part (expected the header `{HEADER}`)");
        let mut part_shard = None;
        for (i, line) in lines.enumerate() {
            let f: Vec<&str> = line.splitn(4, ',').collect();
            anyhow::ensure!(f.len() == 4, "{name}:{}: expected a sweep row", i + 2);
            match &fingerprint {
                None => fingerprint = Some(f[0].to_string()),
                Some(fp) => anyhow::ensure!(fp == f[0], "{name}:{}: from sweep {}, not {fp}: parts of different sweeps cannot be merged", i + 2, f[0]),
            }
            let shard = parse_shard(f[1]).with_context(|| format!("{name}:{}", i + 2))?;
            anyhow::ensure!(part_shard.is_none_or(|s| s == shard), "{name}:{}: a second shard in one part", i + 2);
            part_shard = Some(shard);
            anyhow::ensure!(total.is_none_or(|t| t == shard.1), "{name}:{}: shard {}/{} of a sweep split in {}", i + 2, shard.0, shard.1, total.unwrap_or(0));
            total = Some(shard.1);
            rows.push((f[2].parse().with_context(|| format!("{name}:{}: field `run`", i + 2))?, line.to_string()));
        }
        if let Some(s) = part_shard {
            anyhow::ensure!(shards.insert(s.0), "{name}: shard {}/{} given twice", s.0, s.1);
        }
    }
    let n = total.context("no rows to merge")?;
    let missing: Vec<String> = (0..n).filter(|k| !shards.contains(k)).map(|k| format!("{k}/{n}")).collect();
    anyhow::ensure!(missing.is_empty(), "shards missing: {}", missing.join(", "));
    rows.sort_by_key(|r| r.0);
    let mut out = String::from(HEADER);
    out.push('\n');
    for (_, line) in rows {
        // The merged file is the whole sweep: its rows say so.
        let f: Vec<&str> = line.splitn(3, ',').collect();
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
    crate::atomic::write_bytes(out, text.as_bytes())
}
