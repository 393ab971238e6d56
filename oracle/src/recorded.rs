//! `sans fixture add`: turns a vehicle recording into a fixture — a mission in the 16-field
//! layout, a truth file and a manifest with provenance — through a declarative mapping file.
//!
//! Method: every stream is read with its own time column on the recording's one clock,
//! validated, converted to the thesis's units and frames (feet, seconds, radians; body axes
//! forward-right-down; heading clockwise from north), and sampled at `t0 + k/rate`:
//! accelerations and rates as the mean over the sample's interval `[t − Δ/2, t + Δ/2)` (the
//! IMU runs faster than the mission), every other quantity by linear interpolation between
//! the two neighbouring samples. The mission spans the time every required stream covers.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use serde::Deserialize;
use sha2::{Digest, Sha256};

use crate::manifest::{Manifest, Noise, Units};
use crate::mission::{write_records, Format, Mission, MissionRecord};

const FEET_PER_METRE: f64 = 1.0 / 0.3048;
/// The thesis's g, ft/s².
const G: f64 = 32.2185;

/// The mapping file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mapping {
    /// Where the data came from, for the manifest.
    pub origin: String,
    pub licence: String,
    #[serde(default)]
    pub notes: String,
    /// Mission rate, Hz (default 10).
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
    /// Longest gap allowed in any stream, s.
    #[serde(default = "default_gap")]
    pub max_gap_s: f64,
    pub clock: Clock,
    pub accelerations: Vector3Stream,
    pub rates: Vector3Stream,
    pub speed: ScalarStream,
    pub heading: Heading,
    pub gps: Gps,
    #[serde(default)]
    pub truth: Option<Truth>,
}

fn default_rate() -> f64 {
    10.0
}
fn default_gap() -> f64 {
    0.5
}

/// The recording's clock: the time column every file has unless a stream names its own.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clock {
    pub column: String,
    /// `s` or `ms`.
    #[serde(default = "seconds")]
    pub unit: String,
}

fn seconds() -> String {
    "s".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vector3Stream {
    pub file: String,
    pub columns: [String; 3],
    pub unit: String,
    /// `forward-right-down` or `forward-left-up`.
    pub frame: String,
    #[serde(default)]
    pub time_column: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScalarStream {
    pub file: String,
    pub column: String,
    pub unit: String,
    #[serde(default)]
    pub time_column: Option<String>,
}

/// Heading from a compass column or from a 3-axis magnetometer.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, tag = "source", rename_all = "lowercase")]
pub enum Heading {
    Compass {
        file: String,
        column: String,
        /// `rad` or `deg`.
        unit: String,
        /// `compass` (clockwise from north) or `enu-yaw` (counter-clockwise from east).
        convention: String,
        #[serde(default)]
        time_column: Option<String>,
    },
    Magnetometer {
        file: String,
        columns: [String; 3],
        /// `uT` (only the direction is used; the unit is checked).
        unit: String,
        frame: String,
        /// East declination, degrees.
        declination_deg: f64,
        #[serde(default)]
        time_column: Option<String>,
    },
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gps {
    pub file: String,
    pub latitude: String,
    pub longitude: String,
    /// `deg` or `rad`.
    pub unit: String,
    /// `[lat, lon]` in the same unit, or absent for the first fix.
    #[serde(default)]
    pub origin: Option<[f64; 2]>,
    /// Mission-time windows `[start, end)` in which fixes are used ("surfaced").
    pub windows: Vec<[f64; 2]>,
    /// Seconds between two fixes used.
    #[serde(default = "one")]
    pub interval_s: f64,
    #[serde(default)]
    pub time_column: Option<String>,
}

fn one() -> f64 {
    1.0
}

/// The reference position.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Truth {
    pub file: String,
    /// `ecef` (three columns, metres) or `latlon` (two columns, with `unit`).
    pub kind: String,
    pub columns: Vec<String>,
    #[serde(default = "metres")]
    pub unit: String,
    #[serde(default)]
    pub time_column: Option<String>,
}

fn metres() -> String {
    "m".into()
}

/// A column read from a file: times and values, with the line of each sample.
struct Column {
    file: String,
    name: String,
    times: Vec<f64>,
    values: Vec<f64>,
    lines: Vec<u64>,
}

/// The source files by name.
struct Sources {
    files: BTreeMap<String, PathBuf>,
    clock: Clock,
}

impl Sources {
    fn path(&self, name: &str) -> anyhow::Result<&PathBuf> {
        if name.contains('/') || name.contains('\\') || name.contains("..") {
            bail!("mapping: file `{name}` must be the plain name of one of the source files");
        }
        self.files.get(name).with_context(|| format!("mapping: file `{name}` is not among the sources given ({})", self.files.keys().cloned().collect::<Vec<_>>().join(", ")))
    }

    /// Reads `columns` of `file` with the given or the clock's time column; checks that
    /// time never goes backwards and that every value is a finite number.
    fn read(&self, file: &str, columns: &[&str], time_column: Option<&str>) -> anyhow::Result<Vec<Column>> {
        let path = self.path(file)?;
        let p = path.display().to_string();
        let time_column = time_column.unwrap_or(&self.clock.column);
        let time_scale = match self.clock.unit.as_str() {
            "s" => 1.0,
            "ms" => 1e-3,
            other => bail!("mapping: clock unit `{other}` is not known; expected s or ms"),
        };
        let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_path(path).with_context(|| format!("cannot read {p}"))?;
        let header = reader.headers().with_context(|| format!("{p}:1: cannot read the header"))?.clone();
        let index = |name: &str| header.iter().position(|h| h == name).with_context(|| format!("{p}:1: column `{name}` is missing (the header has {})", header.iter().collect::<Vec<_>>().join(", ")));
        let t = index(time_column)?;
        let wanted: Vec<usize> = columns.iter().map(|c| index(c)).collect::<anyhow::Result<_>>()?;
        let mut out: Vec<Column> = columns.iter().map(|c| Column { file: p.clone(), name: c.to_string(), times: vec![], values: vec![], lines: vec![] }).collect();
        let mut previous = f64::NEG_INFINITY;
        for row in reader.records() {
            let row = row.with_context(|| format!("{p}: malformed CSV"))?;
            let line = row.position().map(|q| q.line()).unwrap_or(0);
            let number = |i: usize, name: &str| -> anyhow::Result<f64> {
                let text = row.get(i).unwrap_or("");
                text.parse::<f64>().ok().filter(|v| v.is_finite()).with_context(|| format!("{p}:{line}: column `{name}`: expected a finite number, found `{text}`"))
            };
            let time = number(t, time_column)? * time_scale;
            if time < previous {
                bail!("{p}:{line}: column `{time_column}`: time goes backwards ({time} after {previous})");
            }
            previous = time;
            for (k, &i) in wanted.iter().enumerate() {
                let v = number(i, columns[k])?;
                out[k].times.push(time);
                out[k].values.push(v);
                out[k].lines.push(line);
            }
        }
        if out.first().is_some_and(|c| c.times.len() < 2) {
            bail!("{p}: expected at least two samples");
        }
        Ok(out)
    }
}

fn check_gaps(column: &Column, max_gap: f64, window: (f64, f64)) -> anyhow::Result<()> {
    for k in 1..column.times.len() {
        let (a, b) = (column.times[k - 1], column.times[k]);
        if b - a > max_gap && b > window.0 && a < window.1 {
            bail!("{}:{}: column `{}`: a gap of {:.3} s after {a}, longer than max_gap_s = {max_gap}", column.file, column.lines[k], column.name, b - a);
        }
    }
    Ok(())
}

fn check_range(column: &Column, limit: f64, what: &str) -> anyhow::Result<()> {
    for (k, v) in column.values.iter().enumerate() {
        if v.abs() > limit {
            bail!("{}:{}: column `{}`: {v} is physically implausible ({what})", column.file, column.lines[k], column.name);
        }
    }
    Ok(())
}

/// Linear interpolation at `t`; `None` outside the samples.
fn interpolate(times: &[f64], values: &[f64], t: f64) -> Option<f64> {
    let k = times.partition_point(|&x| x <= t);
    if k == 0 || (k == times.len() && t > times[k - 1]) {
        return None;
    }
    if k == times.len() {
        return Some(values[k - 1]);
    }
    let (t0, t1) = (times[k - 1], times[k]);
    if t1 == t0 {
        return Some(values[k]);
    }
    Some(values[k - 1] + (values[k] - values[k - 1]) * (t - t0) / (t1 - t0))
}

/// The mean over `[t − h, t + h)`, or the interpolated value when no sample falls inside.
fn interval_mean(times: &[f64], values: &[f64], t: f64, h: f64) -> Option<f64> {
    let (a, b) = (times.partition_point(|&x| x < t - h), times.partition_point(|&x| x < t + h));
    if b > a {
        Some(values[a..b].iter().sum::<f64>() / (b - a) as f64)
    } else {
        interpolate(times, values, t)
    }
}

fn acceleration_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "m/s2" | "m/s^2" | "m/s²" => FEET_PER_METRE,
        "ft/s2" | "ft/s^2" | "ft/s²" => 1.0,
        "g" => G,
        other => bail!("mapping: acceleration unit `{other}` is not known; expected m/s2, ft/s2 or g"),
    })
}

fn rate_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "rad/s" => 1.0,
        "deg/s" => std::f64::consts::PI / 180.0,
        other => bail!("mapping: angular-rate unit `{other}` is not known; expected rad/s or deg/s"),
    })
}

fn speed_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "m/s" => FEET_PER_METRE,
        "ft/s" => 1.0,
        "knots" | "kn" => 1852.0 / 3600.0 * FEET_PER_METRE,
        other => bail!("mapping: speed unit `{other}` is not known; expected m/s, ft/s or knots"),
    })
}

fn angle_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "rad" => 1.0,
        "deg" => std::f64::consts::PI / 180.0,
        other => bail!("mapping: angle unit `{other}` is not known; expected rad or deg"),
    })
}

/// Signs that turn a frame's axes into forward-right-down.
fn frame_signs(frame: &str) -> anyhow::Result<[f64; 3]> {
    Ok(match frame {
        "forward-right-down" | "frd" => [1.0, 1.0, 1.0],
        "forward-left-up" | "flu" => [1.0, -1.0, -1.0],
        other => bail!("mapping: frame `{other}` is not known; expected forward-right-down or forward-left-up"),
    })
}

/// Unwraps an angle sequence so that it is continuous (no ±2π steps).
pub fn unwrap(angles: &mut [f64]) {
    let tau = std::f64::consts::TAU;
    let mut offset = 0.0;
    for k in 1..angles.len() {
        let raw = angles[k] + offset;
        let step = raw - angles[k - 1];
        offset -= tau * (step / tau).round();
        angles[k] += offset;
    }
}

/// The result of an import.
pub struct Imported {
    pub mission: Mission,
    /// Time, true north and east (ft), where the recording has a truth.
    pub truth: Vec<(f64, f64, f64)>,
    pub manifest: Manifest,
}

/// Builds the fixture from the mapping text and the source files (nothing is written).
pub fn import(name: &str, mapping_text: &str, mapping_path: &Path, sources: &[PathBuf]) -> anyhow::Result<Imported> {
    let m: Mapping = toml::from_str(mapping_text).with_context(|| format!("{}: not a valid mapping", mapping_path.display()))?;
    anyhow::ensure!(m.rate_hz > 0.0 && m.rate_hz <= 1000.0, "mapping: rate_hz = {} must be in (0, 1000]", m.rate_hz);
    anyhow::ensure!(m.max_gap_s > 0.0, "mapping: max_gap_s must be > 0");
    anyhow::ensure!(m.gps.interval_s > 0.0, "mapping: gps.interval_s must be > 0");
    let mut files = BTreeMap::new();
    for s in sources {
        let file_name = s.file_name().with_context(|| format!("{}: not a file", s.display()))?.to_string_lossy().into_owned();
        files.insert(file_name, s.clone());
    }
    let src = Sources { files, clock: m.clock.clone() };

    // Read and validate every stream.
    let acc = src.read(&m.accelerations.file, &m.accelerations.columns.iter().map(String::as_str).collect::<Vec<_>>(), m.accelerations.time_column.as_deref())?;
    let a_scale = acceleration_scale(&m.accelerations.unit)?;
    let a_signs = frame_signs(&m.accelerations.frame)?;
    for c in &acc {
        check_range(c, 10.0 * G / a_scale, "|a| > 10 g")?;
    }
    let rates = src.read(&m.rates.file, &m.rates.columns.iter().map(String::as_str).collect::<Vec<_>>(), m.rates.time_column.as_deref())?;
    let w_scale = rate_scale(&m.rates.unit)?;
    let w_signs = frame_signs(&m.rates.frame)?;
    for c in &rates {
        check_range(c, 10.0 / w_scale, "|ω| > 10 rad/s")?;
    }
    let speed = src.read(&m.speed.file, &[m.speed.column.as_str()], m.speed.time_column.as_deref())?.remove(0);
    let s_scale = speed_scale(&m.speed.unit)?;
    for (k, v) in speed.values.iter().enumerate() {
        if *v < 0.0 {
            bail!("{}:{}: column `{}`: speed {v} < 0", speed.file, speed.lines[k], speed.name);
        }
    }
    check_range(&speed, 200.0 * FEET_PER_METRE / s_scale, "speed > 200 m/s")?;

    // Heading: compass or tilt-compensated magnetometer, clockwise from north, unwrapped.
    let (heading_times, mut heading_values, heading_note) = match &m.heading {
        Heading::Compass { file, column, unit, convention, time_column } => {
            let c = src.read(file, &[column.as_str()], time_column.as_deref())?.remove(0);
            let scale = angle_scale(unit)?;
            let values: Vec<f64> = match convention.as_str() {
                "compass" => c.values.iter().map(|v| v * scale).collect(),
                "enu-yaw" => c.values.iter().map(|v| std::f64::consts::FRAC_PI_2 - v * scale).collect(),
                other => bail!("mapping: heading convention `{other}` is not known; expected compass or enu-yaw"),
            };
            (c.times, values, format!("compass column `{column}` ({convention}), unwrapped"))
        }
        Heading::Magnetometer { file, columns, unit, frame, declination_deg, time_column } => {
            if !matches!(unit.as_str(), "uT" | "µT" | "microtesla") {
                bail!("mapping: magnetometer unit `{unit}` is not known; expected uT");
            }
            let signs = frame_signs(frame)?;
            let mag = src.read(file, &columns.iter().map(String::as_str).collect::<Vec<_>>(), time_column.as_deref())?;
            let mut values = vec![];
            for k in 0..mag[0].times.len() {
                let t = mag[0].times[k];
                let b: Vec<f64> = (0..3).map(|i| mag[i].values[k] * signs[i]).collect();
                // Tilt from the accelerometer, averaged over one second (specific force
                // at rest is −g along body down).
                let f: Vec<f64> = (0..3)
                    .map(|i| interval_mean(&acc[i].times, &acc[i].values, t, 0.5).map(|v| v * a_signs[i]).unwrap_or(0.0))
                    .collect();
                let phi = (-f[1]).atan2(-f[2]);
                let theta = f[0].atan2((f[1] * f[1] + f[2] * f[2]).sqrt());
                let bx = b[0] * theta.cos() + b[1] * phi.sin() * theta.sin() + b[2] * phi.cos() * theta.sin();
                let by = b[1] * phi.cos() - b[2] * phi.sin();
                values.push((-by).atan2(bx) + declination_deg.to_radians());
            }
            (mag[0].times.clone(), values, format!("from the magnetometer columns {columns:?}, tilt-compensated with the accelerometer, declination {declination_deg}° E, unwrapped"))
        }
    };
    unwrap(&mut heading_values);

    // GPS, converted to local north/east feet about the origin.
    let gps = src.read(&m.gps.file, &[m.gps.latitude.as_str(), m.gps.longitude.as_str()], m.gps.time_column.as_deref())?;
    let g_scale = angle_scale(&m.gps.unit)?;
    for (k, (lat, lon)) in gps[0].values.iter().zip(&gps[1].values).enumerate() {
        let (lat, lon) = (lat * g_scale, lon * g_scale);
        if lat.abs() > std::f64::consts::FRAC_PI_2 || lon.abs() > std::f64::consts::PI {
            bail!("{}:{}: latitude/longitude ({}, {}) out of range", gps[0].file, gps[0].lines[k], gps[0].values[k], gps[1].values[k]);
        }
    }
    let origin = match m.gps.origin {
        Some([lat, lon]) => (lat * g_scale, lon * g_scale),
        None => (gps[0].values[0] * g_scale, gps[1].values[0] * g_scale),
    };
    let local = |lat: f64, lon: f64| {
        let (n, e, _) = map_3d::geodetic2ned(lat, lon, 0.0, origin.0, origin.1, 0.0, map_3d::Ellipsoid::WGS84);
        (n * FEET_PER_METRE, e * FEET_PER_METRE)
    };
    let gps_ne: Vec<(f64, f64)> = gps[0].values.iter().zip(&gps[1].values).map(|(a, b)| local(a * g_scale, b * g_scale)).collect();
    let gps_n: Vec<f64> = gps_ne.iter().map(|p| p.0).collect();
    let gps_e: Vec<f64> = gps_ne.iter().map(|p| p.1).collect();

    // Truth.
    let truth_stream = match &m.truth {
        None => None,
        Some(t) => {
            let cols = src.read(&t.file, &t.columns.iter().map(String::as_str).collect::<Vec<_>>(), t.time_column.as_deref())?;
            let points: Vec<(f64, f64)> = match (t.kind.as_str(), cols.len()) {
                ("ecef", 3) => {
                    let s = match t.unit.as_str() {
                        "m" => 1.0,
                        "ft" => 0.3048,
                        other => bail!("mapping: truth unit `{other}` is not known; expected m or ft"),
                    };
                    (0..cols[0].values.len())
                        .map(|k| {
                            let (n, e, _) = map_3d::ecef2ned(cols[0].values[k] * s, cols[1].values[k] * s, cols[2].values[k] * s, origin.0, origin.1, 0.0, map_3d::Ellipsoid::WGS84);
                            (n * FEET_PER_METRE, e * FEET_PER_METRE)
                        })
                        .collect()
                }
                ("latlon", 2) => {
                    let s = angle_scale(&t.unit)?;
                    (0..cols[0].values.len()).map(|k| local(cols[0].values[k] * s, cols[1].values[k] * s)).collect()
                }
                (kind, n) => bail!("mapping: truth kind `{kind}` with {n} columns; expected ecef with 3 or latlon with 2"),
            };
            Some((cols[0].times.clone(), points))
        }
    };

    // The common span, then validation of gaps inside it.
    let mut spans = vec![
        (acc[0].times[0], *acc[0].times.last().unwrap()),
        (rates[0].times[0], *rates[0].times.last().unwrap()),
        (speed.times[0], *speed.times.last().unwrap()),
        (heading_times[0], *heading_times.last().unwrap()),
    ];
    if let Some((t, _)) = &truth_stream {
        spans.push((t[0], *t.last().unwrap()));
    }
    let start = spans.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max);
    let end = spans.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
    anyhow::ensure!(end > start, "the streams share no common time span");
    for c in acc.iter().chain(&rates).chain(std::iter::once(&speed)) {
        check_gaps(c, m.max_gap_s, (start, end))?;
    }
    let truth_columns = truth_stream.as_ref().map(|(times, points)| {
        (times.clone(), points.iter().map(|p| p.0).collect::<Vec<_>>(), points.iter().map(|p| p.1).collect::<Vec<_>>())
    });
    let dt = 1.0 / m.rate_hz;
    let n = ((end - start) / dt).floor() as usize + 1;
    let every = (m.gps.interval_s / dt).round().max(1.0) as usize;
    let mut records = Vec::with_capacity(n);
    let mut truth = vec![];
    for k in 0..n {
        let t_abs = start + k as f64 * dt;
        let t = k as f64 * dt;
        let mean = |c: &Column| interval_mean(&c.times, &c.values, t_abs, dt / 2.0).expect("inside the span");
        let ax = mean(&acc[0]) * a_signs[0] * a_scale;
        let ay = mean(&acc[1]) * a_signs[1] * a_scale;
        let az = mean(&acc[2]) * a_signs[2] * a_scale;
        let p = mean(&rates[0]) * w_signs[0] * w_scale;
        let q = mean(&rates[1]) * w_signs[1] * w_scale;
        let r = mean(&rates[2]) * w_signs[2] * w_scale;
        let u = interpolate(&speed.times, &speed.values, t_abs).expect("inside the span") * s_scale;
        let psi = interpolate(&heading_times, &heading_values, t_abs).expect("inside the span");
        let in_window = m.gps.windows.iter().any(|w| t >= w[0] && t < w[1]);
        let gps_here = match (interpolate(&gps[0].times, &gps_n, t_abs), interpolate(&gps[0].times, &gps_e, t_abs)) {
            (Some(a), Some(b)) => {
                // Only between two fixes not further apart than max_gap_s.
                let j = gps[0].times.partition_point(|&x| x <= t_abs);
                (j > 0 && j < gps[0].times.len() && gps[0].times[j] - gps[0].times[j - 1] <= m.max_gap_s).then_some((a, b))
            }
            _ => None,
        };
        let fix = in_window && k % every == 0 && gps_here.is_some();
        let true_ne = truth_columns.as_ref().and_then(|(times, north, east)| Some((interpolate(times, north, t_abs)?, interpolate(times, east, t_abs)?)));
        if let Some((tn, te)) = true_ne {
            truth.push((t, tn, te));
        }
        // On a fix the position fields carry the GPS position; elsewhere the truth (or the
        // GPS track where there is no truth).
        let (north, east) = if fix { gps_here.expect("fix") } else { true_ne.or(gps_here).unwrap_or((0.0, 0.0)) };
        records.push(MissionRecord::from_wide([t, ax, ay, az, p, q, r, psi, u, north, east, 0.0, 0.0, 0.0, psi, fix as u8 as f64]));
    }
    anyhow::ensure!(records.iter().any(|r| r.gps_fix()), "no GPS fix falls inside the declared windows");

    let mut checksums = BTreeMap::new();
    for (file_name, path) in &src.files {
        let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        checksums.insert(file_name.clone(), format!("sha256:{:x}", Sha256::digest(&bytes)));
    }
    let manifest = Manifest {
        name: name.to_string(),
        origin: m.origin.clone(),
        mission: "mission.csv".into(),
        generator: "recorded".into(),
        units: Units::default(),
        currents: None,
        noise: Noise { model: "recorded".into(), seed: None, rng: None },
        trajectory: None,
        notes: format!(
            "{} Imported by `sans fixture add` at {} Hz from t = {start} s of the recording clock ({} records); accelerations and rates averaged over each sample interval, other streams interpolated linearly. GPS fixes only in the mission-time windows {:?}, every {} s.",
            m.notes, m.rate_hz, records.len(), m.gps.windows, m.gps.interval_s
        ),
        licence: Some(m.licence.clone()),
        mapping: Some(mapping_text.to_string()),
        sources: checksums,
        heading: Some(heading_note),
        truth: truth_stream.as_ref().map(|_| "truth.csv".to_string()),
    };
    Ok(Imported { mission: Mission { records }, truth, manifest })
}

/// Writes an imported fixture to `dir` (refusing to overwrite without `force`).
pub fn write_fixture(dir: &Path, imported: &Imported, force: bool) -> anyhow::Result<()> {
    if dir.join("fixture.toml").exists() && !force {
        bail!("{} already exists; pass --force to overwrite it", dir.display());
    }
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    crate::atomic::write_atomically(&dir.join("mission.csv"), |out| write_records(Format::Csv, &imported.mission.records, out))?;
    if imported.manifest.truth.is_some() {
        crate::atomic::write_atomically(&dir.join("truth.csv"), |out| {
            writeln!(out, "time,north,east")?;
            for (t, n, e) in &imported.truth {
                writeln!(out, "{t:?},{n:?},{e:?}")?;
            }
            Ok(())
        })?;
    }
    crate::atomic::write_bytes(&dir.join("fixture.toml"), imported.manifest.to_toml().as_bytes())?;
    Ok(())
}

/// Reads a fixture's truth file: (time, north, east).
pub fn read_truth(path: &Path) -> anyhow::Result<Vec<(f64, f64, f64)>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut out = vec![];
    for (i, line) in text.lines().enumerate().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse()).collect::<Result<_, _>>().with_context(|| format!("{}:{}: expected three numbers", path.display(), i + 1))?;
        anyhow::ensure!(v.len() == 3, "{}:{}: expected three numbers", path.display(), i + 1);
        out.push((v[0], v[1], v[2]));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrap_removes_two_pi_steps() {
        let mut a = vec![3.0, -3.1, -2.9, 3.1];
        unwrap(&mut a);
        assert!((a[1] - (-3.1 + std::f64::consts::TAU)).abs() < 1e-12);
        assert!(a.windows(2).all(|w| (w[1] - w[0]).abs() < 1.0), "{a:?}");
    }

    #[test]
    fn resampling() {
        let t = [0.0, 1.0, 2.0];
        let v = [0.0, 10.0, 20.0];
        assert_eq!(interpolate(&t, &v, 0.5), Some(5.0));
        assert_eq!(interpolate(&t, &v, 2.0), Some(20.0));
        assert_eq!(interpolate(&t, &v, 2.5), None);
        assert_eq!(interpolate(&t, &v, -0.1), None);
        assert_eq!(interval_mean(&t, &v, 1.0, 1.01), Some(10.0));
        assert_eq!(interval_mean(&t, &v, 0.5, 0.1), Some(5.0));
    }

    #[test]
    fn units_and_frames() {
        assert!((acceleration_scale("g").unwrap() - 32.2185).abs() < 1e-12);
        assert!((speed_scale("knots").unwrap() - 1.6878098571).abs() < 1e-9);
        assert!(acceleration_scale("furlongs").unwrap_err().to_string().contains("not known"));
        assert_eq!(frame_signs("flu").unwrap(), [1.0, -1.0, -1.0]);
    }
}
