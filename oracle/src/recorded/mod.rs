//! `sans fixture add`: turns a vehicle recording into a fixture — a mission in the 16-field
//! layout, a truth file and a manifest with provenance — through a declarative mapping file
//! ([`mapping`]; every key in docs/guide/trial-data.md's mapping table).
//!
//! Method: every stream is read with its own time column on the recording's one clock
//! ([`source`], CSV or NMEA 0183), validated, converted to the thesis's units and frames (feet,
//! seconds, radians; body axes forward-right-down; heading clockwise from true north), and
//! sampled at `t0 + k/rate`: accelerations and rates as the mean over the sample's interval
//! `[t − Δ/2, t + Δ/2)` (the IMU runs faster than the mission), every other quantity by
//! linear interpolation between the two neighbouring samples. The mission spans the time
//! every required stream covers, cut to `start_s`/`end_s`.

pub mod column;
pub mod mapping;
pub mod nmea;
pub mod positions;
pub mod source;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use sha2::{Digest, Sha256};

use crate::io::manifest::{Manifest, Noise, Units};
use crate::io::mission::{write_records, Format, Mission, MissionRecord};
use column::Stream;
use mapping::{
    Angle, Heading, HeadingConvention, Mapping, QuaternionOrder, QuaternionReference, Source,
    SpeedKind, SpeedSource,
};
use positions::{read_fixes, read_truth_stream, Fixes};
use source::{
    acceleration_scale, angle_scale, body_from_source, check_gaps, check_range, gps_scale,
    magnetic_scale, rate_scale, speed_scale, Sources, FEET_PER_METRE, G,
};

/// Every stream of a recording, read and converted.
struct Streams {
    accelerations: Stream,
    rates: Stream,
    speed: Stream,
    heading: Stream,
    heading_note: String,
    fixes: Fixes,
    truth: Option<Stream>,
}

/// The result of an import.
pub struct Imported {
    pub mission: Mission,
    /// Time, true north and east (ft), where the recording has a truth.
    pub truth: Vec<(f64, f64, f64)>,
    pub manifest: Manifest,
    /// What the filters will make of it (printed by `fixture add`).
    pub preflight: Vec<String>,
    /// What the user must know (e.g. the speed is not through the water).
    pub warnings: Vec<String>,
}

/// Builds the fixture from the mapping text and the source files (nothing is written).
pub fn import(
    name: &str,
    mapping_text: &str,
    mapping_path: &Path,
    sources: &[PathBuf],
) -> anyhow::Result<Imported> {
    // An error about the mapping itself names the mapping file (errors about the data name
    // the data file, line and column).
    import_from(name, mapping_text, mapping_path, sources).map_err(|e| {
        let text = format!("{e:#}");
        match text.strip_prefix("mapping: ") {
            Some(rest) => anyhow::anyhow!("{}: {rest}", mapping_path.display()),
            None => e,
        }
    })
}

fn import_from(
    name: &str,
    mapping_text: &str,
    mapping_path: &Path,
    sources: &[PathBuf],
) -> anyhow::Result<Imported> {
    let m = parse_mapping(mapping_text, mapping_path)?;
    let src = Sources::new(files_by_name(sources)?, m.clock.clone());
    let streams = read_streams(&m, &src)?;
    let span = common_span(&m, &streams)?;
    for stream in [&streams.accelerations, &streams.rates, &streams.speed, &streams.heading]
        .into_iter()
        .chain(streams.truth.as_ref())
    {
        // The stream's columns share their times: one column's gaps are the stream's.
        check_gaps(&stream.columns[0], stream.max_gap, span)?;
    }
    let (records, truth) = resample(&m, &streams, span)?;
    anyhow::ensure!(
        records.iter().any(|r| r.gps_fix()),
        "mapping: [gps] windows: no GPS fix falls inside the declared windows (fixes kept: {}, dropped as invalid: {})",
        streams.fixes.times.len(),
        streams.fixes.dropped
    );
    let mut warnings = vec![];
    let kind = m.speed.kind.unwrap_or(SpeedKind::Water);
    if kind != SpeedKind::Water {
        let folded = if kind == SpeedKind::Air { "wind" } else { "water current" };
        warnings.push(format!(
            "the speed is {kind} speed, not speed through the water: the filters fold the \
             {folded} into their current estimate"
        ));
    }
    let preflight = preflight(&m, &streams, span, &records);
    let manifest = manifest(name, &m, mapping_text, &src, &streams, span, &records)?;
    Ok(Imported { mission: Mission { records }, truth, manifest, preflight, warnings })
}

fn parse_mapping(text: &str, path: &Path) -> anyhow::Result<Mapping> {
    let m: Mapping =
        toml::from_str(text).with_context(|| format!("{}: not a valid mapping", path.display()))?;
    anyhow::ensure!(
        m.rate_hz > 0.0 && m.rate_hz <= 1000.0,
        "mapping: rate_hz = {} must be in (0, 1000]",
        m.rate_hz
    );
    anyhow::ensure!(m.max_gap_s > 0.0, "mapping: max_gap_s must be > 0");
    anyhow::ensure!(
        m.gps.interval_s > 0.0 && m.gps.interval_s.is_finite(),
        "mapping: gps.interval_s must be > 0"
    );
    for (key, v) in [("start_s", m.start_s), ("end_s", m.end_s)] {
        anyhow::ensure!(
            v.is_none_or(f64::is_finite),
            "mapping: {key} must be a finite number of seconds"
        );
    }
    if let (Some(a), Some(b)) = (m.start_s, m.end_s) {
        anyhow::ensure!(b > a, "mapping: end_s = {b} must be after start_s = {a}");
    }
    anyhow::ensure!(
        m.gps.hdop_max.is_none_or(|h| h.is_finite() && h >= 0.0),
        "mapping: [gps] hdop_max = {}: expected a finite number ≥ 0",
        m.gps.hdop_max.unwrap_or_default()
    );
    anyhow::ensure!(
        m.gps.status_min.is_none_or(f64::is_finite),
        "mapping: [gps] status_min must be a finite number"
    );
    if let Some([lat, lon]) = m.gps.origin {
        let scale = gps_scale(&m.gps.unit)?;
        anyhow::ensure!(
            lat.is_finite() && lon.is_finite(),
            "mapping: gps.origin must be two finite numbers"
        );
        anyhow::ensure!(
            (lat * scale).abs() <= std::f64::consts::FRAC_PI_2
                && (lon * scale).abs() <= std::f64::consts::PI,
            "mapping: gps.origin [{lat}, {lon}] is out of range for latitude/longitude in {}",
            m.gps.unit
        );
    }
    Ok(m)
}

fn files_by_name(sources: &[PathBuf]) -> anyhow::Result<BTreeMap<String, PathBuf>> {
    let mut files = BTreeMap::new();
    for s in sources {
        let file_name = s
            .file_name()
            .with_context(|| format!("{}: not a file", s.display()))?
            .to_string_lossy()
            .into_owned();
        if files.insert(file_name.clone(), s.clone()).is_some() {
            bail!("two sources are named `{file_name}`; a mapping names files by their plain name");
        }
    }
    Ok(files)
}

fn read_streams(m: &Mapping, src: &Sources) -> anyhow::Result<Streams> {
    let gap = |s: Option<f64>| -> anyhow::Result<f64> {
        let g = s.unwrap_or(m.max_gap_s);
        anyhow::ensure!(g > 0.0, "mapping: max_gap_s must be > 0");
        Ok(g)
    };
    let a_scale = acceleration_scale(&m.accelerations.unit)?;
    let accelerations = read_vector(
        src,
        m.accelerations.source(),
        &m.accelerations.columns,
        a_scale,
        body_from_source(m.accelerations.axes())?,
        gap(m.accelerations.max_gap_s)?,
    )?;
    for c in &accelerations.columns {
        check_range(c, 10.0 * G / a_scale, "|a| > 10 g")?;
    }
    let w_scale = rate_scale(&m.rates.unit)?;
    let rates = read_vector(
        src,
        m.rates.source(),
        &m.rates.columns,
        w_scale,
        body_from_source(m.rates.axes())?,
        gap(m.rates.max_gap_s)?,
    )?;
    for c in &rates.columns {
        check_range(c, 10.0 / w_scale, "|ω| > 10 rad/s")?;
    }
    let speed = read_speed(src, &m.speed, gap(m.speed.max_gap_s)?)?;
    let (mut heading, heading_note) = read_heading(src, &m.heading, &accelerations, m.max_gap_s)?;
    unwrap(&mut heading.values[0]);
    let fixes = read_fixes(src, &m.gps, gap(m.gps.max_gap_s)?)?;
    let truth =
        m.truth.as_ref().map(|t| read_truth_stream(src, t, &m.gps, fixes.origin)).transpose()?;
    Ok(Streams { accelerations, rates, speed, heading, heading_note, fixes, truth })
}

/// A three-axis stream in body axes: `body = M·(scale·source)`.
fn read_vector(
    src: &Sources,
    source: Source,
    columns: &[String; 3],
    scale: f64,
    m: Matrix3<f64>,
    max_gap: f64,
) -> anyhow::Result<Stream> {
    let cols = src.read(source, &columns.iter().map(String::as_str).collect::<Vec<_>>())?;
    let n = cols[0].values.len();
    let mut values: Vec<Vec<f64>> = (0..3).map(|_| Vec::with_capacity(n)).collect();
    for k in 0..n {
        let b = m * Vector3::new(cols[0].values[k], cols[1].values[k], cols[2].values[k]) * scale;
        for i in 0..3 {
            values[i].push(b[i]);
        }
    }
    Ok(Stream { times: cols[0].times.clone(), columns: cols, values, max_gap })
}

fn read_speed(src: &Sources, s: &mapping::Speed, max_gap: f64) -> anyhow::Result<Stream> {
    let scale = speed_scale(&s.unit)?;
    let cols = match (s.source.unwrap_or(SpeedSource::Column), &s.column, &s.columns) {
        (SpeedSource::Column, Some(c), None) => src.read(s.source(), &[c.as_str()])?,
        (SpeedSource::Velocity, None, Some(c)) if c.len() == 2 || c.len() == 3 => {
            src.read(s.source(), &c.iter().map(String::as_str).collect::<Vec<_>>())?
        }
        (SpeedSource::Column, _, _) => {
            bail!("mapping: [speed] with source = \"column\" needs `column` (and no `columns`)")
        }
        (SpeedSource::Velocity, _, _) => bail!(
            "mapping: [speed] with source = \"velocity\" needs `columns` = [north, east] or \
             [north, east, down]"
        ),
    };
    if cols.len() == 1 {
        for (k, v) in cols[0].values.iter().enumerate() {
            if *v < 0.0 {
                bail!(
                    "{}:{}: column `{}`: speed {v} < 0",
                    cols[0].file,
                    cols[0].lines[k],
                    cols[0].name
                );
            }
        }
    }
    // A velocity's norm: the speed along the path.
    let values: Vec<f64> = (0..cols[0].values.len())
        .map(|k| cols.iter().map(|c| c.values[k] * c.values[k]).sum::<f64>().sqrt() * scale)
        .collect();
    for (k, v) in values.iter().enumerate() {
        if *v > 200.0 * FEET_PER_METRE {
            bail!(
                "{}:{}: columns {}: a speed of {:.1} ft/s is physically implausible (speed > 200 m/s)",
                cols[0].file,
                cols[0].lines[k],
                cols.iter().map(|c| format!("`{}`", c.name)).collect::<Vec<_>>().join(", "),
                v
            );
        }
    }
    Ok(Stream { times: cols[0].times.clone(), values: vec![values], columns: cols, max_gap })
}

/// The heading, clockwise from true north, and a note on how it was made.
fn read_heading(
    src: &Sources,
    h: &Heading,
    accelerations: &Stream,
    default_gap: f64,
) -> anyhow::Result<(Stream, String)> {
    let (stream, note, declination, offset) = match h {
        Heading::Compass(a) | Heading::Euler(a) => {
            let (s, note) = read_angle(src, a, default_gap)?;
            (s, note, a.declination_deg, a.offset_deg)
        }
        Heading::Magnetometer(section) => {
            let (columns, declination_deg, offset_deg) =
                (&section.columns, &section.declination_deg, &section.offset_deg);
            magnetic_scale(&section.unit)?;
            let m = body_from_source(section.axes())?;
            let b = read_vector(
                src,
                section.source(),
                columns,
                1.0,
                m,
                section.max_gap_s.unwrap_or(default_gap),
            )?;
            let values =
                (0..b.times.len()).map(|k| tilt_compensated(&b, k, accelerations)).collect();
            let note = format!("from the magnetometer columns {columns:?}, tilt-compensated with the accelerometer, declination {declination_deg}° E, offset {offset_deg}°, unwrapped");
            (Stream { values: vec![values], ..b }, note, *declination_deg, *offset_deg)
        }
        Heading::Quaternion(section) => {
            let (columns, order, reference, declination_deg, offset_deg) = (
                &section.columns,
                section.order,
                section.reference,
                &section.declination_deg,
                &section.offset_deg,
            );
            let m = body_from_source(section.axes())?;
            let s = read_quaternion_heading(
                src,
                section.source(),
                columns,
                order,
                reference,
                m,
                section.max_gap_s.unwrap_or(default_gap),
            )?;
            let note = format!("from the quaternion columns {columns:?} ({order}, body to {reference}): the body's forward axis projected on the horizontal, declination {declination_deg}° E, offset {offset_deg}°, unwrapped");
            (s, note, *declination_deg, *offset_deg)
        }
    };
    anyhow::ensure!(
        declination.is_finite() && offset.is_finite(),
        "mapping: [heading] declination_deg and offset_deg must be finite"
    );
    let shift = (declination + offset).to_radians();
    let values = stream.values[0].iter().map(|v| v + shift).collect();
    Ok((Stream { values: vec![values], ..stream }, note))
}

fn read_angle(src: &Sources, a: &Angle, default_gap: f64) -> anyhow::Result<(Stream, String)> {
    let c = src.read(a.source(), &[a.column.as_str()])?;
    let scale = angle_scale(&a.unit)?;
    let values: Vec<f64> = match a.convention {
        HeadingConvention::Compass => c[0].values.iter().map(|v| v * scale).collect(),
        HeadingConvention::EnuYaw => {
            c[0].values.iter().map(|v| std::f64::consts::FRAC_PI_2 - v * scale).collect()
        }
    };
    let note = format!(
        "column `{}` ({}), declination {}° E, offset {}°, unwrapped",
        a.column, a.convention, a.declination_deg, a.offset_deg
    );
    Ok((
        Stream {
            times: c[0].times.clone(),
            values: vec![values],
            columns: c,
            max_gap: a.max_gap_s.unwrap_or(default_gap),
        },
        note,
    ))
}

/// Tilt from the accelerometer, averaged over one second (specific force at rest is −g
/// along body down), then the horizontal components of the field.
fn tilt_compensated(b: &Stream, k: usize, accelerations: &Stream) -> f64 {
    let t = b.times[k];
    let f: Vec<f64> = (0..3)
        .map(|i| {
            interval_mean(&accelerations.times, &accelerations.values[i], t, 0.5).unwrap_or(0.0)
        })
        .collect();
    let phi = (-f[1]).atan2(-f[2]);
    let theta = f[0].atan2((f[1] * f[1] + f[2] * f[2]).sqrt());
    let (bx, by, bz) = (b.values[0][k], b.values[1][k], b.values[2][k]);
    let north = bx * theta.cos() + by * phi.sin() * theta.sin() + bz * phi.cos() * theta.sin();
    let east = by * phi.cos() - bz * phi.sin();
    (-east).atan2(north)
}

/// The heading of the body's forward axis: `q` rotates the quaternion's body axes into the
/// navigation frame; forward in those axes is `Mᵀ·(1, 0, 0)`.
fn read_quaternion_heading(
    src: &Sources,
    source: Source,
    columns: &[String; 4],
    order: QuaternionOrder,
    reference: QuaternionReference,
    m: Matrix3<f64>,
    max_gap: f64,
) -> anyhow::Result<Stream> {
    let cols = src.read(source, &columns.iter().map(String::as_str).collect::<Vec<_>>())?;
    let wxyz: [usize; 4] = match order {
        QuaternionOrder::Wxyz => [0, 1, 2, 3],
        QuaternionOrder::Xyzw => [3, 0, 1, 2],
    };
    let ned = reference == QuaternionReference::Ned;
    let forward = m.transpose() * Vector3::x();
    let mut values = Vec::with_capacity(cols[0].values.len());
    for k in 0..cols[0].values.len() {
        let [w, x, y, z] = wxyz.map(|i| cols[i].values[k]);
        let q = Quaternion::new(w, x, y, z);
        if (q.norm() - 1.0).abs() > 0.01 {
            bail!(
                "{}:{}: columns {columns:?}: |q| = {:.4}; expected a unit quaternion",
                cols[0].file,
                cols[0].lines[k],
                q.norm()
            );
        }
        let v = UnitQuaternion::from_quaternion(q) * forward;
        let (north, east) = if ned { (v.x, v.y) } else { (v.y, v.x) };
        if north.hypot(east) < 1e-3 {
            bail!(
                "{}:{}: the body's forward axis points straight up or down; no heading",
                cols[0].file,
                cols[0].lines[k]
            );
        }
        values.push(east.atan2(north));
    }
    Ok(Stream { times: cols[0].times.clone(), values: vec![values], columns: cols, max_gap })
}

/// The fixes: valid by the status and HDOP columns, in range, never a silent 0/0.
/// The time every required stream covers, cut to `start_s`/`end_s`.
fn common_span(m: &Mapping, s: &Streams) -> anyhow::Result<(f64, f64)> {
    let mut spans = vec![s.accelerations.span(), s.rates.span(), s.speed.span(), s.heading.span()];
    if let Some(t) = &s.truth {
        spans.push(t.span());
    }
    let start = spans.iter().map(|s| s.0).chain(m.start_s).fold(f64::NEG_INFINITY, f64::max);
    let end = spans.iter().map(|s| s.1).chain(m.end_s).fold(f64::INFINITY, f64::min);
    anyhow::ensure!(
        end > start,
        "the streams (cut to start_s/end_s) share no common time span: from {start} s to {end} s"
    );
    Ok((start, end))
}

/// The mission's records at `rate_hz` over the span, and the truth at each record.
fn resample(
    m: &Mapping,
    s: &Streams,
    (start, end): (f64, f64),
) -> anyhow::Result<(Vec<MissionRecord>, crate::io::truth::TruthRows)> {
    let dt = 1.0 / m.rate_hz;
    // A span of 1.7 s at 10 Hz has 18 records, 0.0 … 1.7 s, though 1.7/0.1 rounds below 17;
    // a sample time one rounding step past the span's end is taken at the end.
    let n = ((end - start) / dt + 1e-6).floor() as usize + 1;
    anyhow::ensure!(n >= 2, "mapping: rate_hz = {}: the common span ({:.3} s) is shorter than one mission step ({dt} s)", m.rate_hz, end - start);
    let every = (m.gps.interval_s / dt).round().max(1.0) as usize;
    let mut records = Vec::with_capacity(n);
    let mut truth = vec![];
    let inside = |v: Option<f64>, what: &str, t: f64| {
        v.with_context(|| format!("{what}: no sample at recording time {t} s inside the span"))
    };
    for k in 0..n {
        let t_abs = (start + k as f64 * dt).min(end);
        let t = k as f64 * dt;
        let mean = |st: &Stream, i: usize| {
            inside(interval_mean(&st.times, &st.values[i], t_abs, dt / 2.0), "a stream", t_abs)
        };
        let [ax, ay, az] =
            [mean(&s.accelerations, 0)?, mean(&s.accelerations, 1)?, mean(&s.accelerations, 2)?];
        let [p, q, r] = [mean(&s.rates, 0)?, mean(&s.rates, 1)?, mean(&s.rates, 2)?];
        let u = inside(interpolate(&s.speed.times, &s.speed.values[0], t_abs), "speed", t_abs)?;
        let psi =
            inside(interpolate(&s.heading.times, &s.heading.values[0], t_abs), "heading", t_abs)?;
        let in_window = m.gps.windows.iter().any(|w| t >= w[0] && t < w[1]);
        let gps_here = fix_at(&s.fixes, t_abs);
        let fix = in_window && k % every == 0 && gps_here.is_some();
        let true_ne = s.truth.as_ref().and_then(|tr| {
            Some((
                interpolate(&tr.times, &tr.values[0], t_abs)?,
                interpolate(&tr.times, &tr.values[1], t_abs)?,
            ))
        });
        if let Some((tn, te)) = true_ne {
            truth.push((t, tn, te));
        }
        // On a fix the position fields carry the GPS position; elsewhere the truth (or the
        // GPS track where there is no truth).
        let (north, east) =
            if fix { gps_here.expect("fix") } else { true_ne.or(gps_here).unwrap_or((0.0, 0.0)) };
        records.push(MissionRecord::from_wide([
            t,
            ax,
            ay,
            az,
            p,
            q,
            r,
            psi,
            u,
            north,
            east,
            0.0,
            0.0,
            0.0,
            psi,
            fix as u8 as f64,
        ]));
    }
    Ok((records, truth))
}

/// The GPS position at `t`, only between two kept fixes not further apart than the GPS
/// stream's gap limit.
fn fix_at(f: &Fixes, t: f64) -> Option<(f64, f64)> {
    let (a, b) = (interpolate(&f.times, &f.north, t)?, interpolate(&f.times, &f.east, t)?);
    let j = f.times.partition_point(|&x| x <= t);
    let exact = j > 0 && f.times[j - 1] == t;
    (exact || (j > 0 && j < f.times.len() && f.times[j] - f.times[j - 1] <= f.max_gap))
        .then_some((a, b))
}

/// What the filters will make of the recording: span, rates, fixes, and where it exceeds what
/// an original can take.
fn preflight(
    m: &Mapping,
    s: &Streams,
    (start, end): (f64, f64),
    records: &[MissionRecord],
) -> Vec<String> {
    let mut out = vec![format!(
        "span: recording clock {start:.3} s to {end:.3} s ({:.1} s, {} records at {} Hz)",
        end - start,
        records.len(),
        m.rate_hz
    )];
    let mut rates = vec![];
    for (name, st) in [
        ("accelerations", &s.accelerations),
        ("rates", &s.rates),
        ("speed", &s.speed),
        ("heading", &s.heading),
    ] {
        rates.push(format!("{name} {:.1} Hz ({} dropped)", st.rate(), st.dropped()));
    }
    out.push(format!("streams: {}", rates.join(", ")));
    let used = records.iter().filter(|r| r.gps_fix()).count();
    out.push(format!(
        "GPS: {} fixes kept, {} dropped as invalid; {used} used in the windows {:?}",
        s.fixes.times.len(),
        s.fixes.dropped,
        m.gps.windows
    ));
    let (mut pitch, mut roll) = (vec![], vec![]);
    for r in records {
        let (ax, ay) =
            (r.wide[crate::io::mission::field::AX], r.wide[crate::io::mission::field::AY]);
        if ax.abs() > G {
            pitch.push(r.time());
        } else if ay.abs() > G * (ax / G).asin().cos() {
            roll.push(r.time());
        }
    }
    for (what, times, effect) in [
        (
            "|ax| > g",
            &pitch,
            "lisp-* stop there (asin of ax/g is complex, L8); cpp-* take asin of it as NaN (C8)",
        ),
        (
            "|ay| > g·cos θ",
            &roll,
            "lisp-* stop there (L8); cpp-* print \"Inclination error!\" and skip the record (C8)",
        ),
    ] {
        if !times.is_empty() {
            out.push(format!(
                "{what} on {} records, first at t = {:.1} s, last at {:.1} s: {effect}",
                times.len(),
                times[0],
                times[times.len() - 1]
            ));
        }
    }
    out
}

fn manifest(
    name: &str,
    m: &Mapping,
    mapping_text: &str,
    src: &Sources,
    s: &Streams,
    (start, _): (f64, f64),
    records: &[MissionRecord],
) -> anyhow::Result<Manifest> {
    let mut checksums = BTreeMap::new();
    for (file_name, path) in &src.files {
        let bytes = crate::io::bounded::read(path, crate::io::bounded::LARGE)?;
        checksums.insert(file_name.clone(), format!("sha256:{:x}", Sha256::digest(&bytes)));
    }
    let mut dropped = BTreeMap::new();
    for (key, n) in [
        ("accelerations", s.accelerations.dropped()),
        ("rates", s.rates.dropped()),
        ("speed", s.speed.dropped()),
        ("heading", s.heading.dropped()),
        ("gps", s.fixes.dropped),
    ] {
        if n > 0 {
            dropped.insert(key.to_string(), n as u64);
        }
    }
    Ok(Manifest {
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
        coverage: None,
        heading: Some(s.heading_note.clone()),
        truth: s.truth.as_ref().map(|_| "truth.csv".to_string()),
        speed: m.speed.kind.filter(|k| *k != SpeedKind::Water).map(|k| k.name().to_string()),
        dropped,
        gains: vec![],
    })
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

/// Writes an imported fixture to `dir` (an existing imported fixture only with `force`,
/// never a folder of other content): all of it or nothing — the files go into a fresh folder
/// beside `dir`, which then replaces `dir`.
pub fn write_fixture(dir: &Path, imported: &Imported, force: bool) -> anyhow::Result<()> {
    let staging =
        crate::io::atomic::StagedDir::new(dir, crate::io::atomic::Replaces::Fixture { force })?;
    let s = staging.path();
    crate::io::atomic::write_atomically(&s.join("mission.csv"), |out| {
        write_records(Format::Csv, &imported.mission.records, out)
    })?;
    if imported.manifest.truth.is_some() {
        write_truth(&s.join("truth.csv"), &imported.truth)?;
    }
    crate::io::atomic::write_bytes(
        &s.join("fixture.toml"),
        imported.manifest.to_toml().as_bytes(),
    )?;
    staging.commit()
}

/// Writes a truth file: `time,north,east`, one row per record.
pub fn write_truth(path: &Path, truth: &[(f64, f64, f64)]) -> anyhow::Result<()> {
    crate::io::atomic::write_atomically(path, |out| write_truth_rows(truth, out))
}

/// The truth file's text.
pub fn write_truth_rows(
    truth: &[(f64, f64, f64)],
    out: &mut dyn std::io::Write,
) -> std::io::Result<()> {
    writeln!(out, "time,north,east")?;
    for (t, n, e) in truth {
        writeln!(out, "{t:?},{n:?},{e:?}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn unwrap_removes_two_pi_steps() {
        let mut a = vec![3.0, -3.1, -2.9, 3.1];
        unwrap(&mut a);
        assert_abs_diff_eq!(a[1], (-3.1 + std::f64::consts::TAU), epsilon = 1e-12);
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
    fn units() {
        assert_abs_diff_eq!(acceleration_scale("g").unwrap(), 32.2185, epsilon = 1e-12);
        assert_abs_diff_eq!(speed_scale("knots").unwrap(), 1.6878098571, epsilon = 1e-9);
        assert!(acceleration_scale("furlongs").unwrap_err().to_string().contains("not known"));
    }
}
