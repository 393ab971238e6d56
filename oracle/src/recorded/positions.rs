//! Positions in a recording: the GPS fixes (validity rules, the 0°N 0°E placeholder, degrees
//! declared as 1e-7 degree) and the truth stream, from latitude/longitude or ECEF to local
//! north/east feet about the origin.

use anyhow::bail;

use super::column::{Column, Stream};
use super::mapping::{self, FileFormat, TruthKind};
use super::source::{gps_scale, Sources, FEET_PER_METRE};

/// The GPS fixes kept, in local north/east feet about the origin.
pub struct Fixes {
    pub times: Vec<f64>,
    pub north: Vec<f64>,
    pub east: Vec<f64>,
    pub max_gap: f64,
    /// Invalid by the status or HDOP column, or unreadable.
    pub dropped: usize,
    pub origin: (f64, f64),
}

pub fn read_fixes(src: &Sources, g: &mapping::Gps, max_gap: f64) -> anyhow::Result<Fixes> {
    let mut names = vec![g.latitude.as_str(), g.longitude.as_str()];
    let (status, hdop) = validity_columns(g, &mut names)?;
    let cols = src.read(g.source(), &names)?;
    let scale = gps_scale(&g.unit)?;
    let mut kept = vec![];
    let mut dropped = cols[0].dropped;
    for k in 0..cols[0].values.len() {
        if !valid_fix(&cols, k, status, hdop) {
            dropped += 1;
            continue;
        }
        let (lat, lon) = (cols[0].values[k], cols[1].values[k]);
        if (lat * scale).abs() > std::f64::consts::FRAC_PI_2
            || (lon * scale).abs() > std::f64::consts::PI
        {
            bail!(
                "{}:{}: latitude/longitude ({lat}, {lon}) out of range",
                cols[0].file,
                cols[0].lines[k]
            );
        }
        refuse_null_island(&cols[0], lat, lon, k)?;
        kept.push((cols[0].times[k], lat * scale, lon * scale));
    }
    anyhow::ensure!(
        kept.len() >= 2,
        "{}: fewer than two valid GPS fixes ({dropped} dropped as invalid)",
        cols[0].file
    );
    refuse_degrees_as_1e7(g, &kept, scale, &cols[0].file)?;
    let origin = match g.origin {
        Some([lat, lon]) => (lat * scale, lon * scale),
        None => (kept[0].1, kept[0].2),
    };
    let local: Vec<(f64, f64)> =
        kept.iter().map(|(_, lat, lon)| local_feet(*lat, *lon, origin)).collect();
    Ok(Fixes {
        times: kept.iter().map(|k| k.0).collect(),
        north: local.iter().map(|p| p.0).collect(),
        east: local.iter().map(|p| p.1).collect(),
        max_gap,
        dropped,
        origin,
    })
}

/// The status and HDOP columns the mapping declares, appended to `names`: each as (index,
/// bound), the minimum status and the maximum HDOP.
type Validity = Option<(usize, f64)>;

fn validity_columns<'g>(
    g: &'g mapping::Gps,
    names: &mut Vec<&'g str>,
) -> anyhow::Result<(Validity, Validity)> {
    let mut column = |c: &'g Option<String>, bound: Option<f64>, what: &str| match (c, bound) {
        (Some(c), Some(bound)) => {
            names.push(c);
            Ok(Some((names.len() - 1, bound)))
        }
        (None, None) => Ok(None),
        _ => bail!("mapping: [gps] {what} go together"),
    };
    let status = column(&g.status_column, g.status_min, "status_column and status_min")?;
    let hdop = column(&g.hdop_column, g.hdop_max, "hdop_column and hdop_max")?;
    Ok((status, hdop))
}

/// Integers of 1e-7 degree are beyond ±180 everywhere but within 2 m of 0°N 0°E: values
/// that all look like degrees are degrees, whatever the mapping says.
fn refuse_degrees_as_1e7(
    g: &mapping::Gps,
    kept: &[(f64, f64, f64)],
    scale: f64,
    file: &str,
) -> anyhow::Result<()> {
    let degrees = |&(_, lat, lon): &(f64, f64, f64)| {
        (lat / scale).abs() <= 180.0 && (lon / scale).abs() <= 180.0
    };
    if g.unit == "1e-7deg" && kept.iter().all(degrees) {
        bail!(
            "{file}: every latitude and longitude is within ±180, as degrees are, but [gps] \
             unit = \"1e-7deg\": expected unit = \"deg\""
        );
    }
    Ok(())
}

/// Whether row `k` is a valid fix: its status column (index, minimum) and HDOP column
/// (index, maximum) where the mapping declares them.
pub fn valid_fix(
    cols: &[Column],
    k: usize,
    status: Option<(usize, f64)>,
    hdop: Option<(usize, f64)>,
) -> bool {
    status.is_none_or(|(i, min)| cols[i].values[k] >= min)
        && hdop.is_none_or(|(i, max)| cols[i].values[k] <= max)
}

/// A position at latitude 0, longitude 0 is a receiver's no-fix placeholder: refused, naming
/// its line, unless the mapping's validity rules dropped it.
pub fn refuse_null_island(column: &Column, lat: f64, lon: f64, k: usize) -> anyhow::Result<()> {
    if lat == 0.0 && lon == 0.0 {
        bail!("{}:{}: a fix at latitude 0, longitude 0 — a receiver's no-fix placeholder, never used silently; declare its validity (status_column/status_min or hdop_column/hdop_max) or cut it off with start_s", column.file, column.lines[k]);
    }
    Ok(())
}

pub fn local_feet(lat: f64, lon: f64, origin: (f64, f64)) -> (f64, f64) {
    let (n, e, _) =
        map_3d::geodetic2ned(lat, lon, 0.0, origin.0, origin.1, 0.0, map_3d::Ellipsoid::WGS84);
    (n * FEET_PER_METRE, e * FEET_PER_METRE)
}

/// The truth stream: read as its GPS stream is when it comes from the GPS's own file (the
/// rows the GPS's status and HDOP rules drop are dropped; a 0/0 position is refused).
pub fn read_truth_stream<'a>(
    src: &Sources,
    t: &'a mapping::Truth,
    g: &'a mapping::Gps,
    origin: (f64, f64),
) -> anyhow::Result<Stream> {
    let mut names: Vec<&str> = t.columns.iter().map(String::as_str).collect();
    let shared = t.file == g.file
        && t.format.unwrap_or(FileFormat::Csv) == g.format.unwrap_or(FileFormat::Csv);
    let mut validity = |column: &'a Option<String>, bound: Option<f64>| match (column, bound) {
        (Some(c), Some(b)) if shared => {
            names.push(c);
            Some((names.len() - 1, b))
        }
        _ => None,
    };
    let (status, hdop) =
        (validity(&g.status_column, g.status_min), validity(&g.hdop_column, g.hdop_max));
    let mut cols = src.read(t.source(), &names)?;
    let keep: Vec<bool> =
        (0..cols[0].values.len()).map(|k| valid_fix(&cols, k, status, hdop)).collect();
    cols.truncate(t.columns.len());
    for c in cols.iter_mut() {
        c.keep(&keep);
    }
    anyhow::ensure!(
        cols[0].values.len() >= 2,
        "{}: fewer than two valid truth samples",
        cols[0].file
    );
    if t.kind == TruthKind::Latlon && cols.len() == 2 {
        for k in 0..cols[0].values.len() {
            refuse_null_island(&cols[0], cols[0].values[k], cols[1].values[k], k)?;
        }
    }
    if t.kind == TruthKind::Ecef && cols.len() == 3 {
        let scale = if t.unit == "ft" { 0.3048 } else { 1.0 };
        for k in 0..cols[0].values.len() {
            refuse_off_the_earth(&cols, k, scale)?;
        }
    }
    let points = truth_points(t, &cols, origin)?;
    let values = vec![points.iter().map(|p| p.0).collect(), points.iter().map(|p| p.1).collect()];
    let max_gap = t.max_gap_s.unwrap_or(f64::INFINITY);
    anyhow::ensure!(max_gap > 0.0, "mapping: [truth] max_gap_s must be > 0");
    Ok(Stream { times: cols[0].times.clone(), values, columns: cols, max_gap })
}

/// An ECEF truth row must be near the Earth's surface (a radius of 6 300 – 6 500 km: the
/// deepest sea and high flight inside): a row at the Earth's centre (0, 0, 0), a receiver's
/// no-fix placeholder, would otherwise be a spike thousands of feet long in the truth.
fn refuse_off_the_earth(cols: &[Column], k: usize, scale: f64) -> anyhow::Result<()> {
    let [x, y, z] = [0, 1, 2].map(|c| cols[c].values[k] * scale);
    let radius = (x * x + y * y + z * z).sqrt();
    anyhow::ensure!(
        (6.3e6..=6.5e6).contains(&radius),
        "{}:{}: an ECEF position {:.0} km from the Earth's centre: expected one near its surface (6 300 – 6 500 km; (0, 0, 0) is a receiver's no-fix placeholder); declare its validity or cut it off with start_s",
        cols[0].file,
        cols[0].lines[k],
        radius / 1000.0
    );
    Ok(())
}

/// The truth's columns as local north/east feet about the origin: ECEF (m or ft) or
/// latitude/longitude.
fn truth_points(
    t: &mapping::Truth,
    cols: &[Column],
    origin: (f64, f64),
) -> anyhow::Result<Vec<(f64, f64)>> {
    let n = cols[0].values.len();
    Ok(match (t.kind, cols.len()) {
        (TruthKind::Ecef, 3) => {
            let s = match t.unit.as_str() {
                "m" => 1.0,
                "ft" => 0.3048,
                other => bail!("mapping: truth unit `{other}` is not known; expected m or ft"),
            };
            (0..n)
                .map(|k| {
                    let (north, east, _) = map_3d::ecef2ned(
                        cols[0].values[k] * s,
                        cols[1].values[k] * s,
                        cols[2].values[k] * s,
                        origin.0,
                        origin.1,
                        0.0,
                        map_3d::Ellipsoid::WGS84,
                    );
                    (north * FEET_PER_METRE, east * FEET_PER_METRE)
                })
                .collect()
        }
        (TruthKind::Latlon, 2) => {
            let s = gps_scale(&t.unit)?;
            (0..n)
                .map(|k| local_feet(cols[0].values[k] * s, cols[1].values[k] * s, origin))
                .collect()
        }
        (kind, n) => bail!(
            "mapping: truth kind `{kind}` with {n} columns; expected ecef with 3 or latlon with 2"
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_ecef_truth_at_the_earths_centre_is_refused_by_its_line() {
        let column = |name: &str, values: Vec<f64>| Column {
            file: "pose.csv".into(),
            name: name.into(),
            times: vec![0.0, 0.1],
            values,
            lines: vec![2, 3],
            dropped: 0,
        };
        // San Francisco, then the no-fix placeholder.
        let cols = [
            column("x", vec![-2_706_000.0, 0.0]),
            column("y", vec![-4_261_000.0, 0.0]),
            column("z", vec![3_885_000.0, 0.0]),
        ];
        assert!(refuse_off_the_earth(&cols, 0, 1.0).is_ok());
        let e = refuse_off_the_earth(&cols, 1, 1.0).unwrap_err().to_string();
        assert!(e.starts_with("pose.csv:3: an ECEF position 0 km from the Earth's centre"), "{e}");
        // In feet the same place is on the surface, read in metres it is not.
        let feet = cols.clone().map(|mut c| {
            c.values[0] /= 0.3048;
            c
        });
        assert!(refuse_off_the_earth(&feet, 0, 0.3048).is_ok());
        assert!(refuse_off_the_earth(&feet, 0, 1.0).is_err());
    }
}
