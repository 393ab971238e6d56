//! The mapping file of `sans fixture add`: which file and column holds each quantity the
//! mission needs, in which unit, frame and clock. Every key is documented in
//! docs/guide/trial-data.md's mapping table; every section rejects keys it does not know.

use serde::{Deserialize, Deserializer};

/// A fixed-length array that refuses extra elements too (serde's own stops reading at `N`).
fn exactly<'de, D: Deserializer<'de>, T: Deserialize<'de>, const N: usize>(
    d: D,
) -> Result<[T; N], D::Error> {
    let v = Vec::<T>::deserialize(d)?;
    let n = v.len();
    v.try_into()
        .map_err(|_| serde::de::Error::invalid_length(n, &format!("exactly {N} elements").as_str()))
}

fn exactly_opt<'de, D: Deserializer<'de>, T: Deserialize<'de>, const N: usize>(
    d: D,
) -> Result<Option<[T; N]>, D::Error> {
    let Some(v) = Option::<Vec<T>>::deserialize(d)? else { return Ok(None) };
    let n = v.len();
    v.try_into()
        .map(Some)
        .map_err(|_| serde::de::Error::invalid_length(n, &format!("exactly {N} elements").as_str()))
}

fn exact_pairs<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    #[derive(Deserialize)]
    struct Pair(#[serde(deserialize_with = "exactly")] [f64; 2]);
    Ok(Vec::<Pair>::deserialize(d)?.into_iter().map(|p| p.0).collect())
}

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
    /// Longest gap allowed in a stream, s, unless the stream sets its own.
    #[serde(default = "default_gap")]
    pub max_gap_s: f64,
    /// The part of the recording to import, recording-clock seconds.
    #[serde(default)]
    pub start_s: Option<f64>,
    #[serde(default)]
    pub end_s: Option<f64>,
    pub clock: Clock,
    pub accelerations: Vector3Stream,
    pub rates: Vector3Stream,
    pub speed: Speed,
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

/// A closed set of words a mapping key takes: each variant with the word a mapping writes (and
/// its aliases), `name()` for messages and notes. An unknown word is refused as the file is
/// read, with its line and the words expected (serde's `unknown variant`).
macro_rules! words {
    (
        $(#[$meta:meta])*
        pub enum $name:ident { $($variant:ident = $word:literal $(| $alias:literal)*,)* }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
        pub enum $name {
            $(#[serde(rename = $word $(, alias = $alias)*)] $variant,)*
        }

        impl $name {
            pub fn name(self) -> &'static str {
                match self {
                    $(Self::$variant => $word,)*
                }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

words! {
    /// How a source file is written.
    pub enum FileFormat { Csv = "csv", Nmea = "nmea", }
}

words! {
    /// A three-axis sensor's named frame (or declare `axes`).
    pub enum Frame {
        ForwardRightDown = "forward-right-down" | "frd",
        ForwardLeftUp = "forward-left-up" | "flu",
    }
}

words! {
    /// What a speed is measured against: water (the filter's input), ground or air.
    pub enum SpeedKind { Water = "water", Ground = "ground", Air = "air", }
}

words! {
    /// Where a speed comes from: one column of speed, or the columns of a velocity.
    pub enum SpeedSource { Column = "column", Velocity = "velocity", }
}

words! {
    /// The order of a quaternion's columns.
    pub enum QuaternionOrder { Wxyz = "wxyz", Xyzw = "xyzw", }
}

words! {
    /// The navigation frame a quaternion rotates the body into.
    pub enum QuaternionReference { Ned = "ned", Enu = "enu", }
}

words! {
    /// How a heading column counts: clockwise from north, or the ENU yaw (counter-clockwise
    /// from east).
    pub enum HeadingConvention { Compass = "compass", EnuYaw = "enu-yaw", }
}

words! {
    /// How a truth gives positions: ECEF x, y, z or latitude, longitude.
    pub enum TruthKind { Ecef = "ecef", Latlon = "latlon", }
}

/// Declares a stream section: its own fields, then the ones every stream may give about where
/// its samples come from (see [`Source`]), with `source()`. serde's `flatten` would refuse
/// `deny_unknown_fields`, so the shared fields are written once, here.
macro_rules! stream_section {
    // A section in body axes: `frame`, `axes` and `mounting_deg` as well, with `axes()`.
    (
        in_body_axes $(#[$meta:meta])*
        pub struct $name:ident { $($(#[$field_meta:meta])* pub $field:ident: $ty:ty,)* }
    ) => {
        stream_section! {
            $(#[$meta])*
            pub struct $name {
                $($(#[$field_meta])* pub $field: $ty,)*
                #[serde(default)]
                pub frame: Option<Frame>,
                #[serde(default, deserialize_with = "exactly_opt")]
                pub axes: Option<[String; 3]>,
                #[serde(default, deserialize_with = "exactly_opt")]
                pub mounting_deg: Option<[f64; 3]>,
            }
        }

        impl $name {
            /// The section's body axes.
            pub fn axes(&self) -> Axes<'_> {
                let (frame, axes, mounting_deg) = (self.frame, self.axes.as_ref(), self.mounting_deg);
                Axes { frame, axes, mounting_deg }
            }
        }
    };
    (
        $(#[$meta:meta])*
        pub struct $name:ident { $($(#[$field_meta:meta])* pub $field:ident: $ty:ty,)* }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            pub file: String,
            $($(#[$field_meta])* pub $field: $ty,)*
            /// `csv` when not given.
            #[serde(default)]
            pub format: Option<FileFormat>,
            #[serde(default)]
            pub time_column: Option<String>,
            #[serde(default)]
            pub time_unit: Option<String>,
            #[serde(default)]
            pub max_gap_s: Option<f64>,
            /// Samples with a value outside `[min, max]` (in the stream's own unit) are dropped.
            #[serde(default, deserialize_with = "exactly_opt")]
            pub valid_range: Option<[f64; 2]>,
        }

        impl $name {
            /// Where the section's samples come from.
            pub fn source(&self) -> Source<'_> {
                Source {
                    file: &self.file,
                    format: self.format.unwrap_or(FileFormat::Csv),
                    time_column: self.time_column.as_deref(),
                    time_unit: self.time_unit.as_deref(),
                    max_gap_s: self.max_gap_s,
                    valid_range: self.valid_range,
                }
            }
        }
    };
}

/// The recording's clock: the time column every file has unless a stream names its own.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clock {
    pub column: String,
    /// `s`, `ms`, `us` or `ns`.
    #[serde(default = "seconds")]
    pub unit: String,
}

fn seconds() -> String {
    "s".into()
}

/// What every stream section may say about where its samples come from.
#[derive(Debug, Clone, Copy)]
pub struct Source<'a> {
    pub file: &'a str,
    /// `csv` (default) or `nmea`.
    pub format: FileFormat,
    pub time_column: Option<&'a str>,
    pub time_unit: Option<&'a str>,
    pub max_gap_s: Option<f64>,
    /// Samples with a value outside `[min, max]` (in the stream's own unit) are dropped.
    pub valid_range: Option<[f64; 2]>,
}

/// The body axes of a three-axis stream: a named frame or, per body axis forward, right and
/// down, the signed source axis (`x`, `y`, `z` = the stream's columns in order), then an
/// optional mounting rotation of the sensor in the body.
#[derive(Debug, Clone, Copy)]
pub struct Axes<'a> {
    pub frame: Option<Frame>,
    pub axes: Option<&'a [String; 3]>,
    /// Roll, pitch, yaw of the sensor axes in the body axes, degrees (z-y-x).
    pub mounting_deg: Option<[f64; 3]>,
}

stream_section! {
    in_body_axes
    pub struct Vector3Stream {
        #[serde(deserialize_with = "exactly")]
        pub columns: [String; 3],
        pub unit: String,
    }
}

stream_section! {
    /// Speed through the water: one speed column, or a velocity (north, east[, down]) whose
    /// horizontal norm is taken.
    pub struct Speed {
        /// `column` when not given.
        #[serde(default)]
        pub source: Option<SpeedSource>,
        #[serde(default)]
        pub column: Option<String>,
        #[serde(default)]
        pub columns: Option<Vec<String>>,
        pub unit: String,
        /// `water` when not given.
        #[serde(default)]
        pub kind: Option<SpeedKind>,
    }
}

/// The heading: a compass or yaw column, a three-axis magnetometer or an orientation
/// quaternion. `declination_deg` (east) and `offset_deg` are added to every source.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, tag = "source", rename_all = "lowercase")]
pub enum Heading {
    Compass(Angle),
    /// The yaw of an Euler-angle orientation output; read as a compass column.
    Euler(Angle),
    Magnetometer(MagnetometerSection),
    Quaternion(QuaternionSection),
}

stream_section! {
    in_body_axes
    /// A three-axis magnetometer heading (`source = "magnetometer"`).
    pub struct MagnetometerSection {
        #[serde(deserialize_with = "exactly")]
        pub columns: [String; 3],
        /// `uT`, `nT`, `gauss` or `mG` (only the direction is used).
        pub unit: String,
        /// East declination, degrees (required: a magnetometer knows only magnetic north).
        pub declination_deg: f64,
        #[serde(default)]
        pub offset_deg: f64,
    }
}

stream_section! {
    in_body_axes
    /// An orientation quaternion heading (`source = "quaternion"`); its `frame`/`axes` are the
    /// body axes the quaternion is given in, declared as for a stream.
    pub struct QuaternionSection {
        #[serde(deserialize_with = "exactly")]
        pub columns: [String; 4],
        /// The order of `columns`.
        pub order: QuaternionOrder,
        /// The navigation frame the quaternion rotates the body into.
        pub reference: QuaternionReference,
        #[serde(default)]
        pub declination_deg: f64,
        #[serde(default)]
        pub offset_deg: f64,
    }
}

stream_section! {
    /// One angle column (compass or Euler yaw).
    pub struct Angle {
        pub column: String,
        /// `rad` or `deg`.
        pub unit: String,
        pub convention: HeadingConvention,
        #[serde(default)]
        pub declination_deg: f64,
        #[serde(default)]
        pub offset_deg: f64,
    }
}

stream_section! {
    /// Its `valid_range` drops samples outside `[min, max]` in any column read (latitude,
    /// longitude, status, HDOP).
    pub struct Gps {
        pub latitude: String,
        pub longitude: String,
        /// `deg`, `rad` or `1e-7deg`.
        pub unit: String,
        /// `[lat, lon]` in the same unit, or absent for the first valid fix.
        #[serde(default, deserialize_with = "exactly_opt")]
        pub origin: Option<[f64; 2]>,
        /// Mission-time windows `[start, end)` in which fixes are used ("surfaced").
        #[serde(deserialize_with = "exact_pairs")]
        pub windows: Vec<[f64; 2]>,
        /// Seconds between two fixes used.
        #[serde(default = "one")]
        pub interval_s: f64,
        /// A fix is valid when this column is ≥ `status_min` (e.g. a fix type, GGA quality).
        #[serde(default)]
        pub status_column: Option<String>,
        #[serde(default)]
        pub status_min: Option<f64>,
        /// A fix is valid when this column is ≤ `hdop_max`.
        #[serde(default)]
        pub hdop_column: Option<String>,
        #[serde(default)]
        pub hdop_max: Option<f64>,
    }
}

fn one() -> f64 {
    1.0
}

stream_section! {
    /// The reference position.
    /// Its `max_gap_s` defaults to none: the truth is interpolated.
    pub struct Truth {
        /// `ecef` (three columns, metres) or `latlon` (two columns, with `unit`).
        pub kind: TruthKind,
        pub columns: Vec<String>,
        #[serde(default = "metres")]
        pub unit: String,
    }
}

fn metres() -> String {
    "m".into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrays_of_the_wrong_length_are_refused() {
        #[derive(Debug, Deserialize)]
        struct Only {
            #[allow(dead_code)]
            accelerations: Vector3Stream,
        }
        let text = |columns: &str| {
            format!("[accelerations]\nfile = \"imu.csv\"\ncolumns = {columns}\nunit = \"g\"\nframe = \"frd\"\n")
        };
        assert!(toml::from_str::<Only>(&text(r#"["a", "b", "c"]"#)).is_ok());
        for bad in [r#"["a", "b", "c", "d"]"#, r#"["a", "b"]"#] {
            let e = toml::from_str::<Only>(&text(bad)).unwrap_err().to_string();
            assert!(
                e.contains("columns") || e.contains("length") || e.contains("elements"),
                "{bad}: {e}"
            );
        }
    }
}
