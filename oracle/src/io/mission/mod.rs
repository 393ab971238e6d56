//! Mission data: the 16-field interchange record of docs/DESIGN.md, read and written as the
//! original whitespace-separated `traject.dat` and as CSV with a header.
//!
//! Each record keeps two readings of its decimals: `wide`, the nearest `f64` (what the C++
//! `operator>>`/`strtod` reads), and `single`, the nearest `f32` (what the Common Lisp
//! single-float reader reads). Narrowing `wide` to `f32` would round twice and differ from the
//! LISP reading in rare cases (docs/PORTING-NOTES.md §9), so `single` is the correctly rounded
//! reading of the text (`single_reading` avoids a second parse wherever narrowing is exact).
//! Writers write the shortest decimal of `wide`; every constructor defines `single` as the `f32`
//! reading of that same decimal, so writing and reading back preserves both, bit for bit.
//!
//! Contracts kept by the files of this folder:
//!
//! - A mission file has one meaning: `read_fast` (chunks parsed on every core, the fast path of
//!   `read_mission`) gives records only where `MissionReader` gives the same and leaves every error
//!   to it; `robustness::mission` asserts it on every input it sees. The typical field
//!   (`[-]digits[.digits]`, up to 15 bytes after its sign) is read in one piece by
//!   `typical_decimal`, which reads exactly as `short_decimal` does or leaves the token to it;
//!   short decimals within Clinger's fast path are one correctly rounded division each; with an
//!   exponent, Clinger's one operation up to |p| = 22, and down to 10⁻⁴⁵ one double-double product
//!   used only where it is told correctly rounded (`times_tenth_power`); anything else goes to
//!   `fast-float2`. The `f32` is the double narrowed except at an `f32` midpoint
//!   (`single_reading`), where std's parser reads it.
//! - Every decimal written has one form: a double's is `push_shortest_f64` (ryu's layout), a
//!   single's `push_shortest_f32` (exactly `{:?}`, ties rounded up as SBCL prints them, L12; all
//!   2³² values checked by `examples/shortest_f32_exhaustive.rs`).
//! - A streamed mission is the read mission: `stream_mission` hands over `read_mission`'s records
//!   (or its error, after the records before it) in order
//!   (`tests::a_streamed_mission_is_the_read_mission`, `robustness::stream`).

use std::io::{self, BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};

use crate::io::recycled::{Recycled, Recycler};

mod decimal;
mod fast;
mod reader;
mod shortest;
mod stream;
#[cfg(test)]
mod tests;

use decimal::*;
pub use fast::*;
pub use reader::*;
pub use shortest::*;
pub use stream::*;

/// The 16 field names, in record order (the LISP `*mission-data*` layout).
/// Two GPS fixes at most this many seconds apart belong to one period of fixes (a surfacing);
/// a fix further from the one before starts a new period. The one rule for the surfaced spans
/// drawn, the errors before each surfacing, the submerged records and the dead-reckoning legs.
pub const FIX_PERIOD_GAP_S: f64 = 1.5;

pub const FIELDS: [&str; 16] = [
    "time",
    "ax",
    "ay",
    "az",
    "p",
    "q",
    "r",
    "heading",
    "water_speed",
    "north",
    "east",
    "depth",
    "roll",
    "pitch",
    "yaw",
    "gps_fix",
];

/// Index of each field in a record.
pub mod field {
    pub const TIME: usize = 0;
    pub const AX: usize = 1;
    pub const AY: usize = 2;
    pub const AZ: usize = 3;
    pub const P: usize = 4;
    pub const Q: usize = 5;
    pub const R: usize = 6;
    pub const HEADING: usize = 7;
    pub const WATER_SPEED: usize = 8;
    pub const NORTH: usize = 9;
    pub const EAST: usize = 10;
    pub const DEPTH: usize = 11;
    pub const ROLL: usize = 12;
    pub const PITCH: usize = 13;
    pub const YAW: usize = 14;
    pub const GPS_FIX: usize = 15;
}

/// One 0.1 s sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionRecord {
    /// Each field read as the nearest double.
    pub wide: [f64; 16],
    /// Each field read as the nearest single.
    pub single: [f32; 16],
}

impl MissionRecord {
    /// A record from single-float values (the LISP simulation): `wide` is what the C++ reads
    /// from their shortest decimals, as it read the LISP's `traject.dat`.
    pub fn from_single(single: [f32; 16]) -> Self {
        let mut buffer = String::new();
        let wide = single.map(|x| {
            let digits = shortest_f32(x, &mut buffer);
            // The mission reader's own decimal reading where it takes the digits (std's parse
            // otherwise): the same correctly rounded double.
            short_decimal_wide(digits.as_bytes())
                .unwrap_or_else(|| digits.parse::<f64>().expect("a float's digits parse"))
        });
        MissionRecord { wide, single }
    }

    /// A record from double values: `single` is the single-float reading of their shortest
    /// decimals.
    pub fn from_wide(wide: [f64; 16]) -> Self {
        let mut buffer = String::new();
        // The decimal reads back as `wide`, so it lies on `wide`'s side of every `f32` midpoint
        // unless `wide` is one (an `f32` midpoint is a double): narrowing is its reading then.
        let single = wide.map(|x| {
            single_reading(x).unwrap_or_else(|| {
                shortest_f64(x, &mut buffer).parse::<f32>().expect("a float's digits parse")
            })
        });
        MissionRecord { wide, single }
    }

    pub fn time(&self) -> f64 {
        self.wide[field::TIME]
    }

    pub fn gps_fix(&self) -> bool {
        self.wide[field::GPS_FIX] == 1.0
    }
}

/// A whole mission in memory.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mission {
    pub records: Vec<MissionRecord>,
}

impl Mission {
    /// A mission of `n` records, record `k` made by `record(k)` (hand-made missions: tests,
    /// the gains check).
    pub fn from_fn(n: usize, record: impl FnMut(usize) -> [f64; 16]) -> Mission {
        Mission { records: (0..n).map(record).map(MissionRecord::from_wide).collect() }
    }
}

/// The fields of a level vehicle at `time` moving through the water at 1 ft/s on heading 0
/// (the accelerometers read gravity's reaction), a GPS fix if `fix`: where a hand-made
/// mission starts.
pub fn level_record(time: f64, fix: bool) -> [f64; 16] {
    let mut w = [0.0; 16];
    w[field::TIME] = time;
    w[field::AZ] = -sans_reference::filter::GRAVITY;
    w[field::WATER_SPEED] = 1.0;
    w[field::GPS_FIX] = fix as u8 as f64;
    w
}

/// The two file forms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `traject.dat`: whitespace-separated, no header.
    Dat,
    /// CSV with the header row of [`FIELDS`].
    Csv,
}

impl Format {
    /// From the file extension: `.dat` or `.csv`.
    pub fn from_path(path: &Path) -> Result<Format, MissionError> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("dat") => Ok(Format::Dat),
            Some("csv") => Ok(Format::Csv),
            _ => Err(MissionError::new(path, 0, None, ErrorKind::UnknownFormat)),
        }
    }
}
