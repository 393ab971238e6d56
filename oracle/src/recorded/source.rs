//! Reading the recording: columns of a CSV or NMEA file on the recording's clock, validated,
//! and the units and axes that turn them into the thesis's (feet, seconds, radians, body
//! forward-right-down).

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{bail, Context};
use nalgebra::{Matrix3, Rotation3, Vector3};

pub use super::column::Column;
use super::mapping::{Axes, Clock, FileFormat, Frame, Source};
use super::nmea::NmeaLog;

pub const FEET_PER_METRE: f64 = 1.0 / 0.3048;
/// The thesis's g, ft/s².
pub const G: f64 = sans_reference::filter::GRAVITY;

/// The source files by name, and the NMEA logs decoded so far.
pub struct Sources {
    pub files: BTreeMap<String, PathBuf>,
    pub clock: Clock,
    nmea: RefCell<BTreeMap<String, std::rc::Rc<NmeaLog>>>,
}

/// Seconds per unit of a clock or time column.
pub fn time_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "s" => 1.0,
        "ms" => 1e-3,
        "us" | "µs" => 1e-6,
        "ns" => 1e-9,
        other => bail!("mapping: clock unit `{other}` is not known; expected s, ms, us or ns"),
    })
}

impl Sources {
    pub fn new(files: BTreeMap<String, PathBuf>, clock: Clock) -> Self {
        Sources { files, clock, nmea: RefCell::new(BTreeMap::new()) }
    }

    fn path(&self, name: &str) -> anyhow::Result<&PathBuf> {
        if name.is_empty()
            || name == "."
            || name == ".."
            || name.contains('/')
            || name.contains('\\')
        {
            bail!("mapping: file `{name}` must be the plain name of one of the source files");
        }
        self.files.get(name).with_context(|| {
            format!(
                "mapping: file `{name}` is not among the sources given ({})",
                self.files.keys().cloned().collect::<Vec<_>>().join(", ")
            )
        })
    }

    /// Reads `columns` of the source: time never goes backwards and every value is a finite
    /// number; samples outside `valid_range` are dropped and counted.
    pub fn read(&self, source: Source, columns: &[&str]) -> anyhow::Result<Vec<Column>> {
        let path = self.path(source.file)?;
        let mut out = match source.format {
            FileFormat::Csv => self.read_csv(path, source, columns)?,
            FileFormat::Nmea => self.nmea_log(source.file, path, source)?.columns(columns)?,
        };
        if let Some([min, max]) = source.valid_range {
            anyhow::ensure!(
                min <= max,
                "mapping: valid_range [{min}, {max}] of `{}` is empty",
                source.file
            );
            drop_outside(&mut out, min, max);
        }
        if out.first().is_some_and(|c| c.times.len() < 2) {
            bail!(
                "{}: expected at least two valid samples of {}",
                path.display(),
                columns.join(", ")
            );
        }
        Ok(out)
    }

    fn nmea_log(
        &self,
        name: &str,
        path: &std::path::Path,
        source: Source,
    ) -> anyhow::Result<std::rc::Rc<NmeaLog>> {
        if let Some(log) = self.nmea.borrow().get(name) {
            return Ok(log.clone());
        }
        let receive_scale = time_scale(source.time_unit.unwrap_or(&self.clock.unit))?;
        let receive = match source.time_column {
            None | Some("utc") => None,
            Some("receive") => Some(receive_scale),
            Some(other) => bail!(
                "mapping: time_column `{other}` of the NMEA log `{name}`: expected utc or receive"
            ),
        };
        let log = std::rc::Rc::new(NmeaLog::read(path, receive)?);
        self.nmea.borrow_mut().insert(name.to_string(), log.clone());
        Ok(log)
    }

    fn read_csv(
        &self,
        path: &std::path::Path,
        source: Source,
        columns: &[&str],
    ) -> anyhow::Result<Vec<Column>> {
        let p = path.display().to_string();
        let time_column = source.time_column.unwrap_or(&self.clock.column);
        let scale = time_scale(source.time_unit.unwrap_or(&self.clock.unit))?;
        let bytes = crate::io::bounded::read(path, crate::io::bounded::LARGE)?;
        let mut reader =
            csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(bytes.as_slice());
        let header =
            reader.headers().with_context(|| format!("{p}:1: cannot read the header"))?.clone();
        let index = |name: &str| {
            header.iter().position(|h| h == name).with_context(|| {
                format!(
                    "{p}:1: column `{name}` is missing (the header has {})",
                    header.iter().collect::<Vec<_>>().join(", ")
                )
            })
        };
        let t = index(time_column)?;
        let wanted: Vec<usize> = columns.iter().map(|c| index(c)).collect::<anyhow::Result<_>>()?;
        let mut out: Vec<Column> = columns
            .iter()
            .map(|c| Column {
                file: p.clone(),
                name: c.to_string(),
                times: vec![],
                values: vec![],
                lines: vec![],
                dropped: 0,
            })
            .collect();
        let mut previous = f64::NEG_INFINITY;
        let lines = crate::io::lines::LineIndex::new(&bytes);
        for row in reader.records() {
            let row = row.map_err(|e| {
                let line = lines.record_line(&bytes, e.position());
                anyhow::anyhow!("{p}:{line}: malformed CSV: {e}")
            })?;
            let line = lines.record_line(&bytes, row.position());
            let number = |i: usize, name: &str| -> anyhow::Result<f64> {
                let text = row.get(i).unwrap_or("");
                text.parse::<f64>().ok().filter(|v| v.is_finite()).with_context(|| {
                    format!("{p}:{line}: column `{name}`: expected a finite number, found `{text}`")
                })
            };
            let time = number(t, time_column)? * scale;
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
        Ok(out)
    }
}

/// Drops every sample (across the stream's columns) with a value outside `[min, max]`.
fn drop_outside(columns: &mut [Column], min: f64, max: f64) {
    let Some(n) = columns.first().map(|c| c.values.len()) else { return };
    let keep: Vec<bool> =
        (0..n).map(|k| columns.iter().all(|c| (min..=max).contains(&c.values[k]))).collect();
    for c in columns.iter_mut() {
        c.keep(&keep);
    }
}

/// A gap longer than `max_gap` inside the span `window` is an error naming the line after it.
pub fn check_gaps(column: &Column, max_gap: f64, window: (f64, f64)) -> anyhow::Result<()> {
    for k in 1..column.times.len() {
        let (a, b) = (column.times[k - 1], column.times[k]);
        if b - a > max_gap && b > window.0 && a < window.1 {
            bail!(
                "{}:{}: column `{}`: a gap of {:.3} s after {a}, longer than max_gap_s = {max_gap}",
                column.file,
                column.lines[k],
                column.name,
                b - a
            );
        }
    }
    Ok(())
}

pub fn check_range(column: &Column, limit: f64, what: &str) -> anyhow::Result<()> {
    for (k, v) in column.values.iter().enumerate() {
        if v.abs() > limit {
            bail!(
                "{}:{}: column `{}`: {v} is physically implausible ({what})",
                column.file,
                column.lines[k],
                column.name
            );
        }
    }
    Ok(())
}

pub fn acceleration_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "m/s2" | "m/s^2" | "m/s²" => FEET_PER_METRE,
        "ft/s2" | "ft/s^2" | "ft/s²" => 1.0,
        "g" => G,
        other => {
            bail!("mapping: acceleration unit `{other}` is not known; expected m/s2, ft/s2 or g")
        }
    })
}

pub fn rate_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "rad/s" => 1.0,
        "deg/s" => std::f64::consts::PI / 180.0,
        other => {
            bail!("mapping: angular-rate unit `{other}` is not known; expected rad/s or deg/s")
        }
    })
}

pub fn speed_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "m/s" => FEET_PER_METRE,
        "ft/s" => 1.0,
        "knots" | "kn" => 1852.0 / 3600.0 * FEET_PER_METRE,
        "km/h" => 1000.0 / 3600.0 * FEET_PER_METRE,
        other => {
            bail!("mapping: speed unit `{other}` is not known; expected m/s, ft/s, knots or km/h")
        }
    })
}

pub fn angle_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "rad" => 1.0,
        "deg" => std::f64::consts::PI / 180.0,
        other => bail!("mapping: angle unit `{other}` is not known; expected rad or deg"),
    })
}

/// GPS latitude/longitude units, to radians.
pub fn gps_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "rad" => 1.0,
        "deg" => std::f64::consts::PI / 180.0,
        "1e-7deg" => 1e-7 * std::f64::consts::PI / 180.0,
        other => bail!("mapping: GPS unit `{other}` is not known; expected deg, rad or 1e-7deg"),
    })
}

/// Magnetometer units, to microtesla (only the direction is used; the unit is checked).
pub fn magnetic_scale(unit: &str) -> anyhow::Result<f64> {
    Ok(match unit {
        "uT" | "µT" | "microtesla" => 1.0,
        "nT" => 1e-3,
        "gauss" | "G" => 100.0,
        "mG" => 0.1,
        other => {
            bail!("mapping: magnetometer unit `{other}` is not known; expected uT, nT, gauss or mG")
        }
    })
}

/// The matrix that takes a stream's three columns (x, y, z) to body forward-right-down.
pub fn body_from_source(axes: Axes) -> anyhow::Result<Matrix3<f64>> {
    let permutation = match (axes.frame, axes.axes) {
        (Some(_), Some(_)) => bail!("mapping: give either `frame` or `axes`, not both"),
        (None, None) => bail!("mapping: a three-axis stream needs `frame` (forward-right-down or forward-left-up) or `axes` (e.g. [\"-y\", \"+x\", \"+z\"])"),
        (Some(frame), None) => match frame {
            Frame::ForwardRightDown => Matrix3::identity(),
            Frame::ForwardLeftUp => Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)),
        },
        (None, Some(names)) => signed_axes(names)?,
    };
    let mounting = match axes.mounting_deg {
        None => Matrix3::identity(),
        Some([roll, pitch, yaw]) => {
            anyhow::ensure!(
                [roll, pitch, yaw].iter().all(|a| a.is_finite()),
                "mapping: mounting_deg must be three finite angles"
            );
            // The sensor's axes expressed in the body: v_body = R(roll, pitch, yaw)·v_sensor.
            *Rotation3::from_euler_angles(roll.to_radians(), pitch.to_radians(), yaw.to_radians())
                .matrix()
        }
    };
    Ok(mounting * permutation)
}

/// `["-y", "+x", "+z"]`: body forward is −y, right is +x, down is +z.
fn signed_axes(names: &[String; 3]) -> anyhow::Result<Matrix3<f64>> {
    let mut m = Matrix3::zeros();
    let mut used = [false; 3];
    for (row, name) in names.iter().enumerate() {
        let (sign, axis) = match name.as_bytes() {
            [b'+', a] => (1.0, *a),
            [b'-', a] => (-1.0, *a),
            [a] => (1.0, *a),
            _ => bail!("mapping: axes entry `{name}`: expected a signed source axis, one of +x -x +y -y +z -z"),
        };
        let column = match axis {
            b'x' => 0,
            b'y' => 1,
            b'z' => 2,
            _ => bail!("mapping: axes entry `{name}`: expected a signed source axis, one of +x -x +y -y +z -z"),
        };
        anyhow::ensure!(
            !used[column],
            "mapping: axes {names:?} use source axis `{}` twice",
            axis as char
        );
        used[column] = true;
        m[(row, column)] = sign;
    }
    anyhow::ensure!(m.determinant() > 0.0, "mapping: axes {names:?} make a left-handed frame (a mirror); forward-right-down is right-handed");
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn axes_permute_and_sign_by_hand() {
        let names = ["-y".to_string(), "+x".to_string(), "+z".to_string()];
        let m =
            body_from_source(Axes { frame: None, axes: Some(&names), mounting_deg: None }).unwrap();
        // A source reading (x, y, z) = (1, 2, 3): forward −2, right 1, down 3.
        assert_eq!(m * Vector3::new(1.0, 2.0, 3.0), Vector3::new(-2.0, 1.0, 3.0));
        let mirror = ["+x".to_string(), "+y".to_string(), "-z".to_string()];
        assert!(body_from_source(Axes { frame: None, axes: Some(&mirror), mounting_deg: None })
            .unwrap_err()
            .to_string()
            .contains("left-handed"));
        let twice = ["+x".to_string(), "+x".to_string(), "+z".to_string()];
        assert!(body_from_source(Axes { frame: None, axes: Some(&twice), mounting_deg: None })
            .unwrap_err()
            .to_string()
            .contains("twice"));
        assert!(body_from_source(Axes { frame: None, axes: None, mounting_deg: None }).is_err());
    }

    #[test]
    fn a_mounting_yaw_turns_the_sensor_axes_in_the_body() {
        // A sensor turned 90° right (yaw +90°) in the body: its forward axis is body right.
        let m = body_from_source(Axes {
            frame: Some(Frame::ForwardRightDown),
            axes: None,
            mounting_deg: Some([0.0, 0.0, 90.0]),
        })
        .unwrap();
        let v = m * Vector3::new(1.0, 0.0, 0.0);
        assert_relative_eq!(v, Vector3::new(0.0, 1.0, 0.0), epsilon = 1e-15);
    }

    #[test]
    fn clock_and_sensor_units() {
        assert_eq!(time_scale("ns").unwrap(), 1e-9);
        assert_eq!(time_scale("us").unwrap(), 1e-6);
        assert!(time_scale("fortnight").unwrap_err().to_string().contains("s, ms, us or ns"));
        assert_relative_eq!(
            gps_scale("1e-7deg").unwrap() * 473_977_420.0,
            47.397742f64.to_radians(),
            epsilon = 1e-15
        );
        assert_eq!(magnetic_scale("gauss").unwrap(), 100.0);
        assert_eq!(magnetic_scale("mG").unwrap(), 0.1);
        assert_eq!(magnetic_scale("nT").unwrap(), 1e-3);
    }

    #[test]
    fn values_outside_the_valid_range_are_dropped_and_counted() {
        let c = |name: &str, values: Vec<f64>| Column {
            file: "f".into(),
            name: name.into(),
            times: vec![0.0, 1.0, 2.0],
            values,
            lines: vec![2, 3, 4],
            dropped: 0,
        };
        let mut cols = vec![c("a", vec![1.0, -999.0, 2.0]), c("b", vec![1.0, 1.0, 1.0])];
        drop_outside(&mut cols, -100.0, 100.0);
        assert_eq!(cols[0].values, vec![1.0, 2.0]);
        assert_eq!(cols[1].times, vec![0.0, 2.0]);
        assert_eq!(cols[1].lines, vec![2, 4]);
        assert_eq!(cols[0].dropped, 1);
    }
}
