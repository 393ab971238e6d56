//! Mission data: the 16-field interchange record of docs/DESIGN.md, read and written as the
//! original whitespace-separated `traject.dat` and as CSV with a header.
//!
//! Each record keeps two readings of its decimals: `wide`, the nearest `f64` (what the C++
//! `operator>>`/`strtod` reads), and `single`, the nearest `f32` (what the Common Lisp
//! single-float reader reads). Narrowing `wide` to `f32` would round twice and differ from the
//! LISP reading in rare cases (docs/PORTING-NOTES.md §9), so `single` is the correctly rounded reading of
//! the text (`single_reading` avoids a second parse wherever narrowing is exact). Writers write
//! the shortest decimal of `wide`; every constructor defines `single` as the `f32` reading of
//! that same decimal, so writing and reading back preserves both, bit for bit.

use std::io::{self, BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};

use crate::io::recycled::{Recycled, Recycler};

/// The 16 field names, in record order (the LISP `*mission-data*` layout).
pub const FIELDS: [&str; 16] = ["time", "ax", "ay", "az", "p", "q", "r", "heading", "water_speed", "north", "east", "depth", "roll", "pitch", "yaw", "gps_fix"];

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
        let wide = single.map(|x| shortest_f32(x, &mut buffer).parse::<f64>().expect("a float's digits parse"));
        MissionRecord { wide, single }
    }

    /// A record from double values: `single` is the single-float reading of their shortest
    /// decimals.
    pub fn from_wide(wide: [f64; 16]) -> Self {
        let mut buffer = String::new();
        let single = wide.map(|x| shortest_f64(x, &mut buffer).parse::<f32>().expect("a float's digits parse"));
        MissionRecord { wide, single }
    }

    pub fn time(&self) -> f64 {
        self.wide[field::TIME]
    }

    pub fn gps_fix(&self) -> bool {
        self.wide[field::GPS_FIX] == 1.0
    }
}

/// The shortest decimal that reads back as `x`, exactly as Rust's `{:?}` writes it
/// (Steele–White/Dragon4, which like SBCL's `~S` (Burger–Dybvig) takes the upper digit when two
/// shortest decimals are equally close, e.g. 290.578125 → `290.57813`; `ryu` and `zmij` would
/// round that tie to even). The digits come from `zmij` (several times faster) except where a
/// tie is possible — the exact value has one digit more than zmij's, ending in 5 — where `{:?}`
/// itself writes them; the layout is `{:?}`'s (decimal from 10⁻⁴ up to 10¹⁶, else `1.5e-5`).
/// `tests::shortest_f32_is_debug` checks it on random and edge values; docs/performance.md gives the
/// exhaustive check over all 2³² values.
pub fn shortest_f32(x: f32, buffer: &mut String) -> &str {
    buffer.clear();
    push_shortest_f32(x, buffer);
    buffer
}

/// Appends [`shortest_f32`]'s decimal of `x` to `out`.
pub fn push_shortest_f32(x: f32, out: &mut String) {
    use std::fmt::Write as _;
    if x == 0.0 {
        // Common in states (unused biases): not worth the general path.
        out.push_str(if x.is_sign_negative() { "-0.0" } else { "0.0" });
        return;
    }
    let mut short = zmij::Buffer::new();
    let abs = x.abs();
    if (1e-4..1e13).contains(&abs) {
        // Here zmij lays the digits out as `{:?}` does: only a tie can differ.
        let text = short.format_finite(x);
        if exact_digits(x).is_none_or(|e| e != Digits::of(text.as_bytes()).len + 1) {
            out.push_str(text);
        } else {
            write!(out, "{x:?}").expect("writing to a String");
        }
        return;
    }
    // NaN and the infinities as `{:?}` writes them. Outside 10⁻⁴…10¹³ no two shortest
    // decimals can tie (below, an `f32` with at most ten exact digits is 2⁻¹⁴ alone, ten digits
    // against its shortest eight; from 10¹³ up every `f32` is an integer).
    let Some(digits) = x.is_finite().then(|| Digits::of(short.format_finite(x).as_bytes())) else {
        write!(out, "{x:?}").expect("writing to a String");
        return;
    };
    if x.is_sign_negative() {
        out.push('-');
    }
    let (text, point) = (digits.text(), digits.point);
    if !(1e-4..1e16).contains(&abs) {
        let (first, rest) = text.split_at(1);
        out.push_str(first);
        if !rest.is_empty() {
            out.push('.');
            out.push_str(rest);
        }
        write!(out, "e{}", point - 1).expect("writing to a String");
    } else {
        // 10¹³ ≤ |x| < 10¹⁶: an integer of at most nine significant digits, written whole.
        out.push_str(text);
        (text.len()..point as usize).for_each(|_| out.push('0'));
        out.push_str(".0");
    }
}

/// How many significant digits the exact decimal value of `x` has, when it has at most ten
/// (`None`: more). Only then can two shortest decimals one digit shorter be equally close:
/// `x = m·2^q` with `m` odd is an integer for `q ≥ 0` (no such tie: its neighbours are 2^q
/// apart, closer than any shorter decimal), and for `q < 0` its exact digits are those of the
/// odd number `m·5^-q`.
fn exact_digits(x: f32) -> Option<usize> {
    let bits = x.to_bits();
    let (exponent, fraction) = ((bits >> 23) & 0xff, u64::from(bits & 0x7f_ffff));
    let (m, q) = if exponent == 0 { (fraction, -149) } else { (fraction | 1 << 23, exponent as i32 - 150) };
    if m == 0 {
        return None;
    }
    let (m, q) = (m >> m.trailing_zeros(), q + m.trailing_zeros() as i32);
    if !(-14..0).contains(&q) {
        return None;
    }
    let n = m * POWERS_OF_FIVE[q.unsigned_abs() as usize];
    (n < 10_000_000_000).then(|| n.ilog10() as usize + 1)
}

/// 5⁰ … 5¹⁴ (a table: `pow` is a loop).
const POWERS_OF_FIVE: [u64; 15] = [1, 5, 25, 125, 625, 3_125, 15_625, 78_125, 390_625, 1_953_125, 9_765_625, 48_828_125, 244_140_625, 1_220_703_125, 6_103_515_625];

/// The significant digits of a finite non-zero decimal written by `zmij` (sign, point and
/// exponent removed, no leading or trailing zeros), and where the point goes: the value is
/// `0.DIGITS × 10^point`.
struct Digits {
    bytes: [u8; 24],
    len: usize,
    point: i32,
}

impl Digits {
    fn of(text: &[u8]) -> Digits {
        let mut d = Digits { bytes: [0; 24], len: 0, point: 0 };
        let (mut before_point, mut seen_point, mut k) = (0i32, false, 0);
        while k < text.len() && text[k] != b'e' {
            match text[k] {
                b'.' => seen_point = true,
                b'0'..=b'9' => {
                    if d.len > 0 || text[k] != b'0' {
                        d.bytes[d.len] = text[k];
                        d.len += 1;
                    } else if seen_point {
                        before_point -= 1;
                    }
                    if !seen_point && d.len > 0 {
                        before_point += 1;
                    }
                }
                _ => {}
            }
            k += 1;
        }
        let exponent = if k < text.len() { std::str::from_utf8(&text[k + 1..]).ok().and_then(|e| e.parse::<i32>().ok()).expect("zmij writes an integer exponent") } else { 0 };
        while d.len > 0 && d.bytes[d.len - 1] == b'0' {
            d.len -= 1;
        }
        d.point = before_point + exponent;
        d
    }

    fn text(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).expect("ASCII digits")
    }
}

/// The shortest decimal that reads back as the double `x`, in `ryu`'s layout (`1e16`,
/// `1.5e-7`, `NaN`, `inf`). Every double written or narrowed by this crate goes through it or
/// [`push_shortest_f64`], so a value's two readings always come from the same decimal.
pub fn shortest_f64(x: f64, buffer: &mut String) -> &str {
    buffer.clear();
    push_shortest_f64(x, buffer);
    buffer
}

/// Appends [`shortest_f64`]'s decimal of `x` to `out`: zmij's digits (ryu's, faster; the same
/// on every double tried, `tests::shortest_f64_is_ryu`), its `e+16` written `e16` as ryu does.
pub fn push_shortest_f64(x: f64, out: &mut String) {
    let mut short = zmij::Buffer::new();
    let text = short.format(x);
    // Only from 10¹⁶ up is there an exponent's sign to drop.
    match (x.abs() >= 1e16).then(|| text.bytes().position(|b| b == b'+')).flatten() {
        Some(plus) => {
            out.push_str(&text[..plus]);
            out.push_str(&text[plus + 1..]);
        }
        None => out.push_str(text),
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

/// What is wrong with a mission file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ErrorKind {
    #[error("cannot read: {0}")]
    Io(String),
    #[error("unknown mission format: expected a `.dat` or `.csv` file name")]
    UnknownFormat,
    #[error("empty mission: expected at least one record")]
    Empty,
    #[error("expected the header `{}`, found `{}`", FIELDS.join(","), .found.escape_debug())]
    BadHeader { found: String },
    #[error("expected 16 fields, found {found}")]
    FieldCount { found: usize },
    // Escaped, so that a byte-order mark, a NUL or a control character shows.
    #[error("expected a number, found `{}`", .text.escape_debug())]
    NotNumeric { text: String },
    #[error("expected a finite number, found `{}`", .text.escape_debug())]
    NotFinite { text: String },
    #[error("time goes backwards: {now} after {previous}")]
    TimeBackwards { previous: f64, now: f64 },
    #[error("expected 0 or 1, found `{}`", .text.escape_debug())]
    BadGpsFix { text: String },
    #[error("truncated last line: expected a line ending (was the file cut short?)")]
    Truncated,
    #[error("not UTF-8 text: expected ASCII numbers")]
    NotUtf8,
    #[error("line longer than {} KiB: expected 16 numbers", MAX_LINE_BYTES / 1024)]
    LineTooLong,
    #[error("more than {limit} records: split the mission")]
    TooManyRecords { limit: usize },
}

/// The most records a mission may have: 10⁶ s at 10 Hz (see `segments::MAX_MISSION_SECONDS`).
/// Whether a CSV mission's first line is the header: the field names in order, with spaces or
/// tabs around the commas as the data rows may have them.
fn is_header(line: &str) -> bool {
    line.split(',').map(str::trim).eq(FIELDS.iter().copied())
}

pub const MAX_RECORDS: usize = 10_000_000;

/// The longest line a mission may have: far above the 16 fields' ~400 bytes, and a bound on
/// the memory a reader holds whatever the input (an endless line is an error at that line).
pub const MAX_LINE_BYTES: usize = 64 * 1024;

/// An error naming the file, the line (1-based; 0 when it concerns the whole file) and the
/// field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {kind}", place(.path, *.line, *.field))]
pub struct MissionError {
    pub path: PathBuf,
    pub line: usize,
    pub field: Option<&'static str>,
    pub kind: ErrorKind,
}

impl MissionError {
    fn new(path: &Path, line: usize, field: Option<&'static str>, kind: ErrorKind) -> Self {
        MissionError { path: path.to_path_buf(), line, field, kind }
    }
}

/// `PATH:LINE: field `NAME``, the parts known.
fn place(path: &Path, line: usize, field: Option<&str>) -> String {
    let mut out = path.display().to_string();
    if line > 0 {
        out += &format!(":{line}");
    }
    if let Some(field) = field {
        out += &format!(": field `{field}`");
    }
    out
}

/// Streams records from a mission file in constant memory.
pub struct MissionReader<R> {
    path: PathBuf,
    format: Format,
    input: R,
    line: String,
    line_number: usize,
    previous_time: Option<f64>,
    records: usize,
    max_records: usize,
    done: bool,
}

impl MissionReader<BufReader<std::fs::File>> {
    /// Opens `path`, with the format from its extension.
    pub fn open(path: &Path) -> Result<Self, MissionError> {
        let format = Format::from_path(path)?;
        let file = std::fs::File::open(path).map_err(|e| MissionError::new(path, 0, None, ErrorKind::Io(e.to_string())))?;
        Ok(MissionReader::new(path, format, BufReader::with_capacity(1 << 16, file)))
    }
}

impl<R: BufRead> MissionReader<R> {
    /// Reads `input`; `path` names it in errors.
    pub fn new(path: &Path, format: Format, input: R) -> Self {
        MissionReader { path: path.to_path_buf(), format, input, line: String::new(), line_number: 0, previous_time: None, records: 0, max_records: MAX_RECORDS, done: false }
    }

    /// A lower record ceiling than [`MAX_RECORDS`] (for tests of the limit).
    pub fn with_max_records(mut self, limit: usize) -> Self {
        self.max_records = limit;
        self
    }

    fn error(&self, field: Option<&'static str>, kind: ErrorKind) -> MissionError {
        MissionError::new(&self.path, self.line_number, field, kind)
    }

    /// The next line without its terminator; `None` at end of file.
    fn next_line(&mut self) -> Result<Option<()>, MissionError> {
        self.line.clear();
        let read = self.input.by_ref().take(MAX_LINE_BYTES as u64 + 1).read_line(&mut self.line);
        let n = match read {
            Ok(n) => n,
            // The line being read is the next one.
            Err(e) if e.kind() == io::ErrorKind::InvalidData => {
                self.line_number += 1;
                return Err(self.error(None, ErrorKind::NotUtf8));
            }
            Err(e) => return Err(self.error_reading_next_line(ErrorKind::Io(e.to_string()))),
        };
        if n == 0 {
            return Ok(None);
        }
        self.line_number += 1;
        if n > MAX_LINE_BYTES {
            return Err(self.error(None, ErrorKind::LineTooLong));
        }
        if !self.line.ends_with('\n') {
            return Err(self.error(None, ErrorKind::Truncated));
        }
        self.line.pop();
        if self.line.ends_with('\r') {
            self.line.pop();
        }
        Ok(Some(()))
    }

    fn parse_line(&mut self) -> Result<MissionRecord, MissionError> {
        let parsed = match self.format {
            Format::Dat => parse_tokens(self.line.split_ascii_whitespace()),
            Format::Csv => parse_tokens(self.line.split(',').map(str::trim)),
        };
        let (wide, single) = parsed.map_err(|(index, kind)| self.error(index.map(|i| FIELDS[i]), kind))?;
        let gps = wide[field::GPS_FIX];
        if gps != 0.0 && gps != 1.0 {
            let text = self.token_text(field::GPS_FIX);
            return Err(self.error(Some("gps_fix"), ErrorKind::BadGpsFix { text }));
        }
        let now = wide[field::TIME];
        if let Some(previous) = self.previous_time {
            if now < previous {
                return Err(self.error(Some("time"), ErrorKind::TimeBackwards { previous, now }));
            }
        }
        self.previous_time = Some(now);
        Ok(MissionRecord { wide, single })
    }

    fn token_text(&self, index: usize) -> String {
        let token = match self.format {
            Format::Dat => self.line.split_ascii_whitespace().nth(index),
            Format::Csv => self.line.split(',').map(str::trim).nth(index),
        };
        token.unwrap_or_default().to_string()
    }

    /// The next record, `Ok(None)` at the end.
    pub fn next_record(&mut self) -> Result<Option<MissionRecord>, MissionError> {
        if self.done {
            return Ok(None);
        }
        loop {
            if self.next_line()?.is_none() {
                self.done = true;
                if self.records == 0 {
                    return Err(self.error(None, ErrorKind::Empty));
                }
                return Ok(None);
            }
            if self.format == Format::Csv && self.line_number == 1 {
                if !is_header(&self.line) {
                    return Err(self.error(None, ErrorKind::BadHeader { found: self.line.clone() }));
                }
                continue;
            }
            if self.records == self.max_records {
                return Err(self.error(None, ErrorKind::TooManyRecords { limit: self.max_records }));
            }
            let record = self.parse_line()?;
            self.records += 1;
            return Ok(Some(record));
        }
    }
}

impl<R: BufRead> Iterator for MissionReader<R> {
    type Item = Result<MissionRecord, MissionError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self.next_record() {
            Ok(Some(r)) => Some(Ok(r)),
            Ok(None) => None,
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}

/// Both readings of one line.
type Readings = ([f64; 16], [f32; 16]);

/// Parses the 16 tokens of a line into both readings; on error, the field index and what went
/// wrong.
#[inline]
fn parse_tokens<'t>(tokens: impl Iterator<Item = &'t str>) -> Result<Readings, (Option<usize>, ErrorKind)> {
    let mut wide = [0.0f64; 16];
    let mut single = [0.0f32; 16];
    let mut count = 0;
    for token in tokens {
        if count < 16 {
            let w: f64 = token.parse().map_err(|_| (Some(count), ErrorKind::NotNumeric { text: token.to_string() }))?;
            if !w.is_finite() {
                return Err((Some(count), ErrorKind::NotFinite { text: token.to_string() }));
            }
            wide[count] = w;
            let s = single_reading(w).unwrap_or_else(|| token.parse().expect("a token that parses as f64 parses as f32"));
            if !s.is_finite() {
                // Finite as a double, but the LISP side would read it as a single-float.
                return Err((Some(count), ErrorKind::NotFinite { text: token.to_string() }));
            }
            single[count] = s;
        }
        count += 1;
    }
    if count != 16 {
        return Err((None, ErrorKind::FieldCount { found: count }));
    }
    Ok((wide, single))
}

/// The nearest `f32` to the decimal `token`, given `wide`, its nearest `f64`.
///
/// Narrowing `wide` gives the same `f32` as parsing `token` unless `wide` is exactly halfway
/// between two adjacent `f32` values: every such midpoint is itself an `f64`, and rounding to
/// `f64` is monotonic, so a decimal on one side of a midpoint can reach the midpoint but never
/// cross it. Only then (and at the edge of the `f32` range) is the token parsed a second time,
/// which spares the second parse of almost every field (reading the thesis mission: 2.11 ms
/// with two parses, 1.74 ms with this) without giving up the single rounding.
///
/// Where `f32`s are normal and their neighbours finite (2⁻¹²⁶ ≤ |`wide`| < 2¹²⁷) the midpoints
/// are told by bits: an `f32` step there is 2²⁹ `f64` steps, so `wide` is a midpoint exactly
/// when the low 29 bits of its significand are 2²⁸ (at a binade's top too: the midpoint below
/// a power of two is an odd multiple of the lower binade's half step). Elsewhere
/// [`single_reading_by_neighbours`] finds the neighbours (`tests::a_midpoint_is_told_by_bits`).
#[inline]
fn single_reading(wide: f64) -> Option<f32> {
    let bits = wide.to_bits();
    if ((1023 - 126)..=(1023 + 126)).contains(&((bits >> 52) & 0x7ff)) {
        return (bits & 0x1fff_ffff != 0x1000_0000).then_some(wide as f32);
    }
    single_reading_by_neighbours(wide)
}

/// [`single_reading`] by the two `f32`s around `wide` and the midpoint between them.
fn single_reading_by_neighbours(wide: f64) -> Option<f32> {
    let narrowed = wide as f32;
    let back = f64::from(narrowed);
    if back == wide {
        return Some(narrowed);
    }
    let neighbour = if back < wide { narrowed.next_up() } else { narrowed.next_down() };
    let midpoint = (back + f64::from(neighbour)) / 2.0;
    (narrowed.is_finite() && neighbour.is_finite() && midpoint != wide).then_some(narrowed)
}

/// The nearest `f32` to a plain decimal token (only where [`single_reading`] cannot tell).
fn reread_single(token: &[u8]) -> f32 {
    std::str::from_utf8(token).ok().and_then(|t| t.parse().ok()).expect("a plain decimal parses as f32")
}

/// Reads a whole mission file (format from the extension).
pub fn read_mission(path: &Path) -> Result<Mission, MissionError> {
    let format = Format::from_path(path)?;
    if let Some(records) = read_whole(path, format) {
        return Ok(Mission { records });
    }
    let records = MissionReader::open(path)?.collect::<Result<Vec<_>, _>>()?;
    Ok(Mission { records })
}

/// The smallest chunk whose lines [`parse_chunk`] shares out between threads.
const PARALLEL_BYTES: usize = 256 << 10;

/// How much of a file [`read_whole`] holds at a time.
const CHUNK_BYTES: usize = 8 << 20;

/// The fast path of [`read_mission`]: a regular file read in large chunks, each cut at a line
/// end and its lines parsed on every core straight into the mission, with the same readings as
/// [`MissionReader`]. It gives up (`None`) at the first doubt — anything the reader would
/// refuse or that it does not parse itself, a read error — and the streaming reader then reads
/// the file again and names the error exactly as it always does.
fn read_whole(path: &Path, format: Format) -> Option<Vec<MissionRecord>> {
    let metadata = std::fs::metadata(path).ok()?;
    if !metadata.is_file() {
        return None;
    }
    read_fast(format, std::fs::File::open(path).ok()?, metadata.len())
}

/// The records of `input` (about `length` bytes), read as `read_whole` reads a file, or
/// `None` where the streaming reader must judge; when it gives records, [`MissionReader`] gives
/// the same (`robustness::mission` checks it on every input it is given).
pub fn read_fast(format: Format, input: impl Read, length: u64) -> Option<Vec<MissionRecord>> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut records: Vec<MissionRecord> = vec![];
    for_each_chunk(format, input, (CHUNK_BYTES.min(length as usize + 1), CHUNK_BYTES), &mut |text| {
        if records.capacity() == 0 {
            let lines = memchr::memchr_iter(b'\n', text).count();
            records.reserve(((length as usize / text.len().max(1) + 1) * lines).min(MAX_RECORDS + 1));
        }
        parse_chunk(format, text, threads, &mut records)?;
        (records.len() <= MAX_RECORDS).then_some(())
    })?;
    (in_order(f64::NEG_INFINITY, &records) && !records.is_empty()).then_some(records)
}

/// Hands `parse` the text of `input` as [`Chunks`] of whole lines; `None` at the chunks'
/// first doubt or when `parse` says `None`.
fn for_each_chunk(format: Format, input: impl Read, sizes: (usize, usize), parse: &mut dyn FnMut(&[u8]) -> Option<()>) -> Option<()> {
    let mut chunks = Chunks::new(format, input, sizes);
    loop {
        match chunks.next_chunk() {
            Chunk::Text(text) => parse(text)?,
            Chunk::End => return Some(()),
            Chunk::Doubt => return None,
        }
    }
}

/// The text of an input as chunks of whole lines (a CSV's header checked and left out), read
/// into one buffer of `first_bytes`, grown to `most_bytes` if the input goes on.
struct Chunks<R> {
    format: Format,
    input: R,
    buffer: Vec<u8>,
    most_bytes: usize,
    /// Bytes read into `buffer`, and how many of them the last chunk handed out took.
    filled: usize,
    taken: usize,
    at_end: bool,
    first: bool,
    finished: bool,
}

/// What [`Chunks::next_chunk`] gives.
enum Chunk<'a> {
    Text(&'a [u8]),
    End,
    /// A read error, a header or last line the streaming reader must judge, a line longer
    /// than the buffer: no more chunks.
    Doubt,
}

impl<R: Read> Chunks<R> {
    fn new(format: Format, input: R, (first_bytes, most_bytes): (usize, usize)) -> Self {
        let buffer = vec![0u8; first_bytes.max(1)];
        Chunks { format, input, buffer, most_bytes, filled: 0, taken: 0, at_end: false, first: true, finished: false }
    }

    /// The next chunk (the previous one's bytes are let go).
    fn next_chunk(&mut self) -> Chunk<'_> {
        self.buffer.copy_within(self.taken..self.filled, 0);
        (self.filled, self.taken) = (self.filled - self.taken, 0);
        if self.finished {
            return Chunk::End;
        }
        match self.fill_and_cut() {
            Some((from, end)) => {
                self.taken = end;
                self.finished = self.at_end;
                Chunk::Text(&self.buffer[from..end])
            }
            None => {
                self.finished = true;
                Chunk::Doubt
            }
        }
    }

    /// Reads until the buffer is full (grown once) or the input ends; where the next chunk's
    /// whole lines begin (past a CSV's header) and end.
    fn fill_and_cut(&mut self) -> Option<(usize, usize)> {
        loop {
            while self.filled < self.buffer.len() && !self.at_end {
                let n = self.input.read(&mut self.buffer[self.filled..]).ok()?;
                self.at_end = n == 0;
                self.filled += n;
            }
            if self.at_end || self.buffer.len() >= self.most_bytes {
                break;
            }
            self.buffer.resize(self.most_bytes, 0);
        }
        let end = if self.at_end { self.filled } else { memchr::memrchr(b'\n', &self.buffer[..self.filled])? + 1 };
        let mut from = 0;
        if std::mem::take(&mut self.first) && self.format == Format::Csv {
            let at = memchr::memchr(b'\n', &self.buffer[..end])?;
            let header = std::str::from_utf8(&self.buffer[..at]).ok()?;
            is_header(header).then_some(())?;
            from = at + 1;
        }
        let text = &self.buffer[from..end];
        (text.is_empty() || text.ends_with(b"\n")).then_some((from, end))
    }
}

/// A mission's records as [`stream_mission`] hands them over: blocks in file order; an error
/// ends them.
pub type RecordBlocks<'a> = &'a mut dyn Iterator<Item = Result<Recycled<MissionRecord>, MissionError>>;

/// How much of a file [`stream_mission`] parses at a time (several hundred records): less than
/// [`PARALLEL_BYTES`], so each chunk is parsed by the thread that asked for it (the run's),
/// and the chunk and the few blocks in use stay in memory already touched.
const STREAM_CHUNK_BYTES: usize = 128 << 10;

/// Records a block at a time where the streaming reader takes over (and the room a new block
/// has: most of a chunk of typical lines, about 200 bytes each).
const STREAM_BLOCK_RECORDS: usize = 1024;

/// Reads the mission at `path` as `consume` uses its records, a block at a time
/// ([`RecordBlocks`]), so that memory stays a few blocks however long the mission: each block
/// is parsed on `consume`'s own thread as it asks for it ([`Streamed`]) — the fast path's
/// parse of a chunk at a time, and from its first doubt on the streaming reader, which goes
/// past the records already handed over and names any error exactly as [`read_mission`] does.
/// The blocks are [`read_mission`]'s records, in order
/// (`tests::a_streamed_mission_is_the_read_mission`). If `consume` returns early, the reading
/// stops.
pub fn stream_mission<T>(path: &Path, consume: impl FnOnce(RecordBlocks) -> T) -> Result<T, MissionError> {
    stream_mission_in(path, STREAM_CHUNK_BYTES, consume)
}

/// [`stream_mission`] parsing `chunk_bytes` of the file at a time: the fuzz check
/// (`robustness::stream`) puts a short input's lines into many chunks with a small one.
pub fn stream_mission_in<T>(path: &Path, chunk_bytes: usize, consume: impl FnOnce(RecordBlocks) -> T) -> Result<T, MissionError> {
    let format = Format::from_path(path)?;
    let stage = fast_stage(path, format, chunk_bytes).unwrap_or_else(|| streaming_stage(path, 0));
    let mut blocks = Streamed { path, recycler: Recycler::new(STREAM_BLOCK_RECORDS, 4), stage };
    Ok(consume(&mut blocks))
}

/// The blocks of [`stream_mission`], each read when it is asked for, on the thread that uses
/// them (a thread of its own for the reading, as up to the twelfth stop, gave the same wall
/// time and cost the LISP run more CPU — docs/performance.md).
struct Streamed<'p> {
    path: &'p Path,
    /// The blocks the run holds, the one being filled and a few given back.
    recycler: Recycler<MissionRecord>,
    stage: Stage,
}

/// Where [`Streamed`] is.
enum Stage {
    Fast {
        chunks: Chunks<std::fs::File>,
        /// What [`parse_chunk`] may use.
        threads: usize,
        previous: f64,
        handed: usize,
    },
    Streaming {
        reader: std::iter::Enumerate<MissionReader<BufReader<std::fs::File>>>,
        handed: usize,
        error: Option<MissionError>,
    },
    /// The file did not open for the streaming reader: its error, once.
    Unopened(Option<MissionError>),
    Done,
}

impl Iterator for Streamed<'_> {
    type Item = Result<Recycled<MissionRecord>, MissionError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let block = match &mut self.stage {
                Stage::Fast { chunks, threads, previous, handed } => match next_fast_block(chunks, *threads, (previous, handed), self.recycler.empty()) {
                    Ok(Some(block)) => Ok(block),
                    Ok(None) => {
                        self.stage = Stage::Done;
                        return None;
                    }
                    Err(handed) => {
                        self.stage = streaming_stage(self.path, handed);
                        continue;
                    }
                },
                Stage::Streaming { reader, handed, error } => next_streamed_block(reader, *handed, error, self.recycler.empty())?,
                Stage::Unopened(error) => {
                    let error = error.take();
                    self.stage = Stage::Done;
                    Err(error?)
                }
                Stage::Done => return None,
            };
            return Some(block.map(|block| self.recycler.send(block)));
        }
    }
}

/// The fast path's start: `None` (the streaming reader from the first record on) where `path`
/// is no regular file — looked at before it is opened: opening a FIFO takes its writer's data,
/// which the streaming reader's own opening would then wait for in vain — or does not open.
fn fast_stage(path: &Path, format: Format, chunk_bytes: usize) -> Option<Stage> {
    std::fs::metadata(path).ok().filter(std::fs::Metadata::is_file)?;
    let file = std::fs::File::open(path).ok()?;
    // Chunks smaller than PARALLEL_BYTES are parsed on one thread whatever the machine has,
    // and asking what it has reads the cgroup's files (≈ 0.2 ms): only asked where it counts.
    let threads = if chunk_bytes < PARALLEL_BYTES { 1 } else { std::thread::available_parallelism().map_or(1, |n| n.get()) };
    Some(Stage::Fast { chunks: Chunks::new(format, file, (chunk_bytes, chunk_bytes)), threads, previous: f64::NEG_INFINITY, handed: 0 })
}

/// The fast path's next block (`block` filled): `Ok(None)` once every record was handed over,
/// `Err` with how many were at its first doubt, or at the end if none were (an empty mission
/// is the streaming reader's to name). A chunk without records gives no block.
fn next_fast_block(chunks: &mut Chunks<std::fs::File>, threads: usize, (previous, handed): (&mut f64, &mut usize), mut block: Vec<MissionRecord>) -> Result<Option<Vec<MissionRecord>>, usize> {
    let format = chunks.format;
    loop {
        let text = match chunks.next_chunk() {
            Chunk::Text(text) => text,
            Chunk::End if *handed > 0 => return Ok(None),
            Chunk::End | Chunk::Doubt => return Err(*handed),
        };
        block.clear();
        let usable = parse_chunk(format, text, threads, &mut block).is_some() && in_order(*previous, &block) && *handed + block.len() <= MAX_RECORDS;
        if !usable {
            return Err(*handed);
        }
        if let Some(last) = block.last() {
            (*previous, *handed) = (last.time(), *handed + block.len());
            return Ok(Some(block));
        }
    }
}

/// Whether `records` go on in time from `previous` without going back.
fn in_order(previous: f64, records: &[MissionRecord]) -> bool {
    records.first().is_none_or(|r| r.time() >= previous) && records.windows(2).all(|w| w[1].time() >= w[0].time())
}

/// The streaming reader over the whole file, from the record after `handed` on.
fn streaming_stage(path: &Path, handed: usize) -> Stage {
    match MissionReader::open(path) {
        Ok(reader) => Stage::Streaming { reader: reader.enumerate(), handed, error: None },
        Err(error) => Stage::Unopened(Some(error)),
    }
}

/// The streaming reader's next block (`block` filled with the records it reads past
/// `handed`); at its error, the records before it first, then the error; `None` at the end.
fn next_streamed_block(
    reader: &mut impl Iterator<Item = (usize, Result<MissionRecord, MissionError>)>,
    handed: usize,
    error: &mut Option<MissionError>,
    mut block: Vec<MissionRecord>,
) -> Option<Result<Vec<MissionRecord>, MissionError>> {
    block.clear();
    while block.len() < STREAM_BLOCK_RECORDS && error.is_none() {
        match reader.next() {
            Some((index, Ok(_))) if index < handed => {}
            Some((_, Ok(record))) => block.push(record),
            Some((_, Err(e))) => *error = Some(e),
            None => break,
        }
    }
    if block.is_empty() {
        return error.take().map(Err);
    }
    Some(Ok(block))
}

/// Appends the records of `text` (whole lines), its parts parsed on `threads` threads: the
/// first where it is, straight into `records`, the others into their own and appended.
fn parse_chunk(format: Format, text: &[u8], threads: usize, records: &mut Vec<MissionRecord>) -> Option<()> {
    // A small chunk is parsed where it is: a thread costs more than it saves there.
    let threads = if text.len() < PARALLEL_BYTES { 1 } else { threads };
    let mut parts = split_at_lines(text, threads).into_iter();
    let first = parts.next().expect("one part at least");
    let (first_ok, others) = std::thread::scope(|scope| {
        let handles: Vec<_> = parts
            .map(|part| {
                scope.spawn(move || {
                    let mut own = Vec::with_capacity(part.len() / 128 + 1);
                    parse_lines(format, part, &mut own).then_some(own)
                })
            })
            .collect();
        let first_ok = parse_lines(format, first, records);
        (first_ok, handles.into_iter().map(|h| h.join().ok().flatten()).collect::<Vec<_>>())
    });
    first_ok.then_some(())?;
    for part in others {
        records.extend_from_slice(&part?);
    }
    Some(())
}

/// `text` (whole lines) cut into at most `n` parts of whole lines, each about as long.
fn split_at_lines(text: &[u8], n: usize) -> Vec<&[u8]> {
    let mut parts = vec![];
    let mut rest = text;
    for k in (1..n.max(1)).rev() {
        let cut = rest.len() / (k + 1);
        let Some(end) = memchr::memchr(b'\n', &rest[cut..]).map(|i| cut + i + 1) else { break };
        let (part, tail) = rest.split_at(end);
        parts.push(part);
        rest = tail;
    }
    parts.push(rest);
    parts
}

/// Appends the records of the lines of `text` (each ended by a line feed) to `out`; `false`
/// at the first line the streaming reader would refuse or that [`fast_fields`] does not read.
/// A `traject.dat` line is read as bytes (any byte outside ASCII stops [`fast_fields`]), a CSV
/// line as UTF-8.
fn parse_lines(format: Format, text: &[u8], out: &mut Vec<MissionRecord>) -> bool {
    let mut start = 0;
    for end in memchr::memchr_iter(b'\n', text) {
        let from = std::mem::replace(&mut start, end + 1);
        if end - from + 1 > MAX_LINE_BYTES {
            return false;
        }
        let to = if end > from && text[end - 1] == b'\r' { end - 1 } else { end };
        let line = &text[from..to];
        let parsed = match format {
            Format::Dat => fast_fields(text, from..to),
            Format::Csv => std::str::from_utf8(line).ok().and_then(|line| parse_tokens(line.split(',').map(str::trim)).ok()),
        };
        let Some((wide, single)) = parsed else { return false };
        if wide[field::GPS_FIX] != 0.0 && wide[field::GPS_FIX] != 1.0 {
            return false;
        }
        out.push(MissionRecord { wide, single });
    }
    start == text.len()
}

/// The 16 fields of a `traject.dat` line, each a plain decimal (`[+-]digits[.digits][e[+-]digits]`)
/// parsed where it stands; `None` for anything else (which the streaming reader then judges).
fn fast_fields(text: &[u8], line: std::ops::Range<usize>) -> Option<Readings> {
    let (from, line) = (line.start, &text[line]);
    let (mut wide, mut single) = ([0.0f64; 16], [0.0f32; 16]);
    let (mut i, mut count) = (0, 0);
    loop {
        while i < line.len() && line[i].is_ascii_whitespace() {
            i += 1;
        }
        if i == line.len() {
            break;
        }
        if count == 16 {
            return None;
        }
        // The spaces after a typical field come with it: no byte-by-byte skip for them.
        if let Some((w, s, used)) = typical_decimal(text, from + i).map(|((w, s, used), spaces)| (w, s, used + spaces)).or_else(|| short_decimal(&line[i..])) {
            (wide[count], single[count]) = (w, s);
            count += 1;
            i += used;
            continue;
        }
        // What parse_partial takes that std's parser does not (`inf`, `nan`) is not finite,
        // and a token that goes on after the number is not read here.
        let (w, used): (f64, usize) = fast_float2::parse_partial(&line[i..]).ok()?;
        let token = &line[i..i + used];
        if used == 0 || line.get(i + used).is_some_and(|b| !b.is_ascii_whitespace()) || !w.is_finite() {
            return None;
        }
        let s = single_reading(w).unwrap_or_else(|| reread_single(token));
        if !s.is_finite() {
            return None;
        }
        (wide[count], single[count]) = (w, s);
        count += 1;
        i += used;
    }
    (count == 16).then_some((wide, single))
}

/// `0x0101…01`: one in every byte of a word.
const BYTES: u64 = u64::MAX / 255;

/// The lowest `n` bytes of a word set (`n` < 8).
#[inline(always)]
fn low_bytes(n: usize) -> u64 {
    (1 << (8 * n)) - 1
}

/// [`short_decimal`] of the typical field, `[-]digits[.digits]` of at most 15 bytes after its
/// sign, read from `text[at..]` in one piece: its 16 bytes after the sign classified at once
/// ([`classified`]), the token's end (the first byte below `!`) and its point read off the
/// masks, every other byte of it required a digit, the point taken out and the digits read
/// eight at a time; with the reading, how many spaces follow the token in those 16 bytes.
/// `None` for any other token (an exponent, a longer one) or where fewer than 17 bytes follow
/// `at`; [`short_decimal`] then reads it.
#[inline(always)]
fn typical_decimal(text: &[u8], at: usize) -> Option<((f64, f32, usize), usize)> {
    let window: &[u8; 17] = text.get(at..at + 17)?.try_into().ok()?;
    let negative = window[0] == b'-';
    let start = usize::from(negative);
    let bytes: [u8; 16] = window[start..start + 16].try_into().expect("sixteen bytes");
    let Classes { ends, spaces, points, digits } = classified(bytes);
    let length = (ends | 1 << 16).trailing_zeros() as usize;
    if length == 0 || length == 16 || !window[start + length].is_ascii_whitespace() {
        return None;
    }
    // The token's bytes that are no digit: none, or its one point.
    let others = !digits & ((1 << length) - 1);
    let point = match others {
        0 => 16,
        p if p & points == p && p & (p - 1) == 0 => p.trailing_zeros() as usize,
        _ => return None,
    };
    let word = |k: usize| u64::from_le_bytes(bytes[k..k + 8].try_into().expect("eight bytes"));
    let (low, high) = (word(0), word(8));
    // The digits, the point taken out: bytes 0..count of (low, high).
    let (low, high, count, after_point) = match point {
        16 => (low, high, length, 0),
        p if p < 8 => (low & low_bytes(p) | (low >> 8) & !low_bytes(p) | high << 56, high >> 8, length - 1, length - p - 1),
        p => (low, high & low_bytes(p - 8) | (high >> 8) & !low_bytes(p - 8), length - 1, length - p - 1),
    };
    if count == 0 {
        return None;
    }
    // The digits moved to the top of their word (the bytes past them shifted out), zeros
    // (digit 0) below them.
    let m = if count <= 8 {
        parse_eight(low.wrapping_sub(BYTES * 0x30) << (8 * (8 - count)))
    } else {
        let rest = parse_eight(high.wrapping_sub(BYTES * 0x30) << (8 * (16 - count)));
        parse_eight(low.wrapping_sub(BYTES * 0x30)) * POWERS_U64[count - 8] + rest
    };
    // At most 15 digits: `m` < 10¹⁵ < 2⁵³, and at most 14 of them after the point.
    let wide = m as f64 / POWERS_F64[after_point];
    let single = if m < 1 << 24 && after_point <= 10 { m as f32 / POWERS_F32[after_point] } else { single_reading(wide).unwrap_or_else(|| reread_single(&window[start..start + length])) };
    let spaces = (!(spaces >> length)).trailing_zeros() as usize;
    Some((if negative { (-wide, -single, start + length) } else { (wide, single, start + length) }, spaces))
}

/// Which of 16 bytes are below `!` (a token's end), spaces, points and digits: bit `k` of
/// each mask is byte `k`.
struct Classes {
    ends: u32,
    spaces: u32,
    points: u32,
    digits: u32,
}

/// [`Classes`] of `bytes`, all 16 at once (SSE2 through `wide`, which nalgebra already brings:
/// a few vector instructions against the dozens the same masks take in two 64-bit words).
#[inline(always)]
fn classified(bytes: [u8; 16]) -> Classes {
    use wide::u8x16;
    let v = u8x16::new(bytes);
    let mask = |lanes: u8x16| lanes.move_mask() as u32 & 0xffff;
    let from_zero = v - u8x16::splat(b'0');
    Classes {
        ends: mask(v.min(u8x16::splat(b' ')).cmp_eq(v)),
        spaces: mask(v.cmp_eq(u8x16::splat(b' '))),
        points: mask(v.cmp_eq(u8x16::splat(b'.'))),
        digits: mask(from_zero.min(u8x16::splat(9)).cmp_eq(from_zero)),
    }
}

/// Exact powers of ten: every one up to 10²² is an `f64`, up to 10¹⁰ an `f32`.
const POWERS_F64: [f64; 23] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22];
const POWERS_F32: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

/// Both readings of a short decimal `[-]digits[.digits]` at the start of `token` (ended by
/// whitespace or the end), with the bytes it takes; `None` for anything else. Short means
/// Clinger's fast path holds: the digits as an integer `m` and `k` digits after the point,
/// `m / 10^k` with `m` and `10^k` exact is one correctly rounded division — for the `f64` when
/// `m < 2⁵³` and `k ≤ 22`, for the `f32` when `m < 2²⁴` and `k ≤ 10` (else the `f32` comes from
/// [`single_reading`] or a second parse). With an exponent, `[-]digits[.digits](e|E)[+-]digits`,
/// the `f64` comes from [`with_exponent`] and the `f32` from [`single_reading`] or a second
/// parse. Typical mission fields are all short.
#[inline]
fn short_decimal(token: &[u8]) -> Option<(f64, f32, usize)> {
    let negative = token.first() == Some(&b'-');
    let start = usize::from(negative);
    let (mut m, mut i) = digit_run(token, start, 0);
    let whole_digits = i - start;
    let mut after_point = 0;
    if token.get(i) == Some(&b'.') {
        let (fraction, end) = digit_run(token, i + 1, m);
        (m, after_point, i) = (fraction, end - i - 1, end);
    }
    // At most 19 digits cannot wrap a u64; anything longer goes to the general parser.
    let digits = whole_digits + after_point;
    if digits == 0 || digits > 19 || m >= 1 << 53 {
        return None;
    }
    if matches!(token.get(i), Some(b'e' | b'E')) {
        let (wide, end) = with_exponent(token, i, m, after_point)?;
        let single = single_reading(wide).unwrap_or_else(|| reread_single(&token[start..end]));
        return Some(if negative { (-wide, -single, end) } else { (wide, single, end) });
    }
    if after_point > 22 || token.get(i).is_some_and(|b| !b.is_ascii_whitespace()) {
        return None;
    }
    let wide = m as f64 / POWERS_F64[after_point];
    let single = if m < 1 << 24 && after_point <= 10 { m as f32 / POWERS_F32[after_point] } else { single_reading(wide).unwrap_or_else(|| reread_single(&token[start..i])) };
    Some(if negative { (-wide, -single, i) } else { (wide, single, i) })
}

/// The double reading of `m · 10^(exponent − after_point)`, the exponent `(e|E)[+-]digits` at
/// `token[at..]` (at most four digits, ended by whitespace or the end), and where it ends;
/// `None` where the power of ten `p` is outside −45…22 or the product cannot be told
/// correctly rounded. Up to |`p`| = 22 it is Clinger's one multiplication or division; below,
/// one product with 10^`p` as a double-double ([`times_tenth_power`]) — the rate-bias fields
/// of a `sim-lisp` mission, `e-30` to `e-45`, are a tenth of its fields.
#[inline]
fn with_exponent(token: &[u8], at: usize, m: u64, after_point: usize) -> Option<(f64, usize)> {
    let sign = token.get(at + 1).copied();
    let from = at + 1 + usize::from(matches!(sign, Some(b'-' | b'+')));
    let (exponent, end) = digit_run(token, from, 0);
    if end == from || end - from > 4 || token.get(end).is_some_and(|b| !b.is_ascii_whitespace()) {
        return None;
    }
    let power = if sign == Some(b'-') { -(exponent as i64) } else { exponent as i64 } - after_point as i64;
    let x = m as f64;
    let wide = match power {
        0..=22 => x * POWERS_F64[power as usize],
        -22..=-1 => x / POWERS_F64[-power as usize],
        -45..=-23 => times_tenth_power(x, TENTH_POWERS[(-power - 23) as usize])?,
        _ => return None,
    };
    Some((wide, end))
}

/// 10⁻²³ … 10⁻⁴⁵ as double-doubles: the nearest double, and the nearest double to the rest
/// (made with Python's exact fractions: `float(X)`, `float(X - Fraction(float(X)))` for
/// `X = Fraction(1, 10**k)`; `tests::tenth_powers_are_double_doubles` checks both parts).
const TENTH_POWERS: [(f64, f64); 23] = [
    (1e-23, 3.956530198510069e-40),
    (1e-24, 7.629950044829718e-41),
    (1e-25, -3.849486974919184e-42),
    (1e-26, -3.849486974919184e-43),
    (1e-27, -3.849486974919184e-44),
    (1e-28, 2.876745653839938e-45),
    (1e-29, 5.679342582489572e-46),
    (1e-30, -8.333642060758599e-47),
    (1e-31, -8.333642060758598e-48),
    (1e-32, -5.59673099762419e-49),
    (1e-33, -5.596730997624191e-50),
    (1e-34, 7.232539610818348e-51),
    (1e-35, -7.8575451945823805e-53),
    (1e-36, 5.8961572557722515e-53),
    (1e-37, -6.632427322784916e-54),
    (1e-38, 3.8080598260127236e-55),
    (1e-39, 7.070712060011985e-56),
    (1e-40, 7.070712060011986e-57),
    (1e-41, -5.761291134237854e-59),
    (1e-42, -3.76231293568869e-59),
    (1e-43, -7.745042713519821e-60),
    (1e-44, 4.700987842202463e-61),
    (1e-45, 1.589480203271892e-62),
];

/// The nearest double to `x · 10^-k` (`x` an integer below 2⁵³, `power` 10^-k as a
/// double-double), or `None` where that cannot be told. The product with the high part is
/// exact as a sum of two doubles (Dekker's product), the low part's adds a term of about
/// 2⁻¹⁰⁴ of the value, so the sum is within about 2⁻¹⁰³ of it; its rounding is the value's
/// unless the sum is that close to halfway between two doubles (never exactly halfway:
/// `x · 10^-k` is not a binary fraction for k ≥ 23) or the rounded sum is a power of two.
fn times_tenth_power(x: f64, (high, low): (f64, f64)) -> Option<f64> {
    let split = |a: f64| {
        let c = 134_217_729.0 * a;
        let a_high = c - (c - a);
        (a_high, a - a_high)
    };
    let ((x_high, x_low), (h_high, h_low)) = (split(x), split(high));
    let product = x * high;
    let error = ((x_high * h_high - product) + x_high * h_low + x_low * h_high) + x_low * h_low;
    let rest = error + x * low;
    let rounded = product + rest;
    // What was rounded off (exact but for a rounding of 2⁻⁵³ of it) and half a step there.
    let off = (product - rounded) + rest;
    let bits = rounded.to_bits();
    let half_step = f64::from_bits(bits & 0x7ff0_0000_0000_0000) * (f64::EPSILON / 2.0);
    let clear = half_step - off.abs() > half_step * 2f64.powi(-30);
    (clear && bits & 0x000f_ffff_ffff_ffff != 0 && rounded.is_normal()).then_some(rounded)
}

/// The decimal digits of `token` from `i` on, accumulated onto `m` (wrapping: the caller
/// counts them), and where they end: up to eight at a time from one 8-byte word (SWAR, as
/// fast_float does), the last few of a line one by one.
#[inline(always)]
fn digit_run(token: &[u8], mut i: usize, mut m: u64) -> (u64, usize) {
    while let Some(eight) = token.get(i..i + 8) {
        let word = u64::from_le_bytes(eight.try_into().expect("eight bytes"));
        // A byte's high bit is set here from the first byte that is not a digit on (below
        // `0` by the subtraction, above `9` by the addition; bytes past it do not matter).
        let not_digit = (word.wrapping_sub(0x3030_3030_3030_3030) | word.wrapping_add(0x4646_4646_4646_4646)) & 0x8080_8080_8080_8080;
        let digits = (not_digit.trailing_zeros() / 8) as usize;
        if digits == 0 {
            return (m, i);
        }
        // The `digits` digits moved to the top of the word, zeros (digit 0) below them.
        let value = parse_eight(word.wrapping_sub(0x3030_3030_3030_3030) << (64 - 8 * digits as u32));
        m = m.wrapping_mul(POWERS_U64[digits]).wrapping_add(value);
        i += digits;
        if digits < 8 {
            return (m, i);
        }
    }
    while let Some(digit) = token.get(i).map(|b| b.wrapping_sub(b'0')).filter(|d| *d <= 9) {
        m = m.wrapping_mul(10).wrapping_add(u64::from(digit));
        i += 1;
    }
    (m, i)
}

/// Powers of ten up to 10⁸ as integers.
const POWERS_U64: [u64; 9] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000, 100_000_000];

/// The number whose eight decimal digits are the bytes of `word` (0–9 each, the first
/// digit in the lowest byte).
#[inline(always)]
fn parse_eight(word: u64) -> u64 {
    let value = word.wrapping_mul(10).wrapping_add(word >> 8);
    ((value & 0x0000_00FF_0000_00FF).wrapping_mul(100 + (1_000_000 << 32)).wrapping_add(((value >> 16) & 0x0000_00FF_0000_00FF).wrapping_mul(1 + (10_000 << 32)))) >> 32
}

/// Reads a mission from memory; `path` names it in errors and gives the format.
pub fn read_mission_from(path: &Path, input: impl Read) -> Result<Mission, MissionError> {
    let format = Format::from_path(path)?;
    let records = MissionReader::new(path, format, BufReader::new(input)).collect::<Result<Vec<_>, _>>()?;
    Ok(Mission { records })
}

/// Writes records: shortest round-trip decimals of `wide`, the GPS flag as an integer.
/// `traject.dat` rows follow the LISP's `~S ~t ` layout (three spaces, `" \n"` at the end).
pub fn write_records<'a>(format: Format, records: impl IntoIterator<Item = &'a MissionRecord>, out: &mut dyn Write) -> io::Result<()> {
    let mut line = String::with_capacity(512);
    if format == Format::Csv {
        writeln!(out, "{}", FIELDS.join(","))?;
    }
    for record in records {
        line.clear();
        for value in &record.wide[..15] {
            push_shortest_f64(*value, &mut line);
            line.push_str(if format == Format::Dat { "   " } else { "," });
        }
        line.push(if record.gps_fix() { '1' } else { '0' });
        line.push_str(if format == Format::Dat { " \n" } else { "\n" });
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

impl<R: BufRead> MissionReader<R> {
    /// An error met while reading the next line, which it names.
    fn error_reading_next_line(&mut self, kind: ErrorKind) -> MissionError {
        self.line_number += 1;
        self.error(None, kind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(name: &str, text: &str) -> Result<Mission, MissionError> {
        read_mission_from(Path::new(name), text.as_bytes())
    }

    /// One to `most` random decimal digits.
    fn random_digits(rng: &mut impl rand::Rng, most: usize) -> String {
        (0..rng.gen_range(1..=most)).map(|_| char::from(b'0' + rng.gen_range(0..10u8))).collect()
    }

    /// The short-decimal path gives std's readings of every token it takes (random digit
    /// strings around its limits: 2⁵³ and 2²⁴ significands, 22 and 10 digits after the point),
    /// takes the typical mission field, and leaves everything else to the general parser.
    #[test]
    fn short_decimals_are_read_as_std_reads_them() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(53);
        let (mut taken, mut single_fast) = (0, 0);
        for _ in 0..200_000 {
            let digits = random_digits(&mut rng, 20);
            let point = rng.gen_range(0..=digits.len());
            let sign = if rng.gen_bool(0.5) { "-" } else { "" };
            let text = format!("{sign}{}.{}", &digits[..point], &digits[point..]);
            let text = if rng.gen_bool(0.1) { format!("{sign}{digits}") } else { text };
            let Some((wide, single, used)) = short_decimal(format!("{text} 1").as_bytes()) else { continue };
            // At the end of a line (fewer than eight bytes left for the last digits) the same.
            assert_eq!(short_decimal(text.as_bytes()), Some((wide, single, used)), "{text}");
            taken += 1;
            assert_eq!(used, text.len(), "{text}");
            assert_eq!(wide.to_bits(), text.parse::<f64>().unwrap().to_bits(), "{text}");
            assert_eq!(single.to_bits(), text.parse::<f32>().unwrap().to_bits(), "{text}");
            single_fast += usize::from(digits.trim_start_matches('0').len() <= 7 && digits.len() - point <= 10);
        }
        assert!(taken > 100_000 && single_fast > 10_000, "{taken} {single_fast}");
        // Small significands with more than ten digits after the point: the f32 is not one
        // division there (10¹¹ is not an f32), so it comes from the f64.
        for (text, value) in [
            ("4.970373", 4.970373),
            ("-0.0009656013", -0.0009656013),
            ("-0.0", -0.0),
            ("5.", 5.0),
            (".5", 0.5),
            ("9007199254740991", 9007199254740991.0),
            ("0.16777217", 0.16777217),
            ("0.00000000001", 0.00000000001),
            ("-0.000000000012345", -0.000000000012345),
            ("0.0000000000000003", 0.0000000000000003),
        ] {
            let (wide, single, _) = short_decimal(text.as_bytes()).unwrap();
            assert_eq!((wide.to_bits(), single.to_bits()), (f64::to_bits(value), (text.parse::<f32>().unwrap()).to_bits()), "{text}");
        }
    }

    /// The typical path reads every plain token of up to 15 bytes after its sign (and with
    /// fewer than 2⁵³ as its digits) as the short path does, and reads nothing else: random
    /// tokens with stray bytes (exponents, signs, second points, letters, bytes outside ASCII —
    /// 0xB5 among them, which either half of the digit test alone would take) and random ends
    /// (whitespace, control bytes, more text), with the 17 bytes it reads.
    #[test]
    fn the_typical_path_reads_as_the_short_path() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let (mut plain, mut taken) = (0, 0);
        for _ in 0..300_000 {
            let digits = random_digits(&mut rng, 17);
            let point = rng.gen_range(0..=digits.len() + 1);
            let mut token = digits.into_bytes();
            if point <= token.len() {
                token.insert(point, b'.');
            }
            let exponent = rng.gen_bool(0.3);
            if exponent {
                token.push([b'e', b'E'][rng.gen_range(0..2)]);
                token.extend(["", "-", "+"][rng.gen_range(0..3)].bytes());
                token.extend(random_digits(&mut rng, 5).bytes());
            }
            if rng.gen_bool(0.2) {
                let at = rng.gen_range(0..=token.len());
                let stray = b"eE+-.x\xff\xb5\x00/:";
                token.insert(at, stray[rng.gen_range(0..stray.len())]);
            }
            let negative = rng.gen_bool(0.5);
            if negative {
                token.insert(0, b'-');
            }
            let ends = b"  \t\r\n\x0b\x0c\x00\x01!1-";
            let end = ends[rng.gen_range(0..ends.len())];
            let text = [&token[..], &[end], b"0123456789 0123456789"].concat();
            let typical = typical_decimal(&text, 0);
            let short = short_decimal(&text);
            // A token without an exponent of at most 15 bytes after its sign is read here
            // exactly when the short path reads it.
            if !token.iter().any(|b| matches!(b, b'e' | b'E')) && token.len() - usize::from(text[0] == b'-') <= 15 && end.is_ascii_whitespace() {
                assert_eq!(typical.map(|(read, _)| read), short, "{:?}", String::from_utf8_lossy(&text));
            }
            if let Some((read, spaces)) = typical {
                assert_eq!(Some(read), short, "{:?}", String::from_utf8_lossy(&text));
                // The 16 bytes after the sign are what it looks at (a stray `-` is a sign too).
                let after = &text[read.2..usize::from(text[0] == b'-') + 16];
                assert_eq!(spaces, after.iter().take_while(|b| **b == b' ').count(), "{:?}", String::from_utf8_lossy(&text));
                taken += 1;
            }
            let unsigned = &token[usize::from(negative)..];
            let is_plain = unsigned.iter().filter(|b| **b == b'.').count() <= 1 && unsigned.iter().all(|b| b.is_ascii_digit() || *b == b'.') && unsigned.iter().any(u8::is_ascii_digit);
            let small = unsigned.iter().filter(|b| b.is_ascii_digit()).fold(0u128, |m, b| m * 10 + u128::from(b - b'0')) < 1 << 53;
            if is_plain && small && !exponent && unsigned.len() <= 15 && end.is_ascii_whitespace() {
                assert!(typical.is_some(), "{:?}", String::from_utf8_lossy(&text));
                plain += 1;
            }
        }
        assert!(plain > 40_000 && taken >= plain, "{plain} {taken}");
    }

    #[test]
    fn the_typical_path_at_its_edges() {
        // Edges: no digits, a point at either end, signed zeros, two stray bytes eight apart
        // (one in each word, in the same place), more than ten digits after the point of a
        // small significand (the `f32` then from the `f64`: 10¹¹ is no `f32`).
        for (token, read) in [
            (".", None),
            ("-.", None),
            ("-", None),
            ("", None),
            ("1-2345678-1", None),
            ("-1.2345678.12", None),
            ("0.00000000001", Some(1e-11)),
            ("5.", Some(5.0)),
            (".5", Some(0.5)),
            ("-.5", Some(-0.5)),
            ("-0", Some(-0.0)),
            ("999999999999999", Some(999_999_999_999_999.0)),
            ("-2.1052547e-6", None),
            (".e5", None),
            ("1.5e", None),
            ("1.5e-", None),
            ("1.5e12345", None),
            ("1.5e-3.", None),
            ("1.5ee3", None),
            ("1.5.e3", None),
            ("1-5e3", None),
        ] {
            let text = format!("{token}                 ");
            let typical = typical_decimal(text.as_bytes(), 0).map(|(read, _)| read);
            assert_eq!(typical.map(|(wide, _, _)| wide.to_bits()), read.map(f64::to_bits), "{token:?}");
            assert_eq!(typical, typical.and(short_decimal(text.as_bytes())), "{token:?}");
        }
        // Fewer than 17 bytes from the token on: left to the short path.
        assert_eq!(typical_decimal(b"1.5 ", 0), None);
        assert_eq!(typical_decimal(b"1.5             x", 0).map(|((w, _, used), spaces)| (w, used, spaces)), Some((1.5, 3, 13)));
        assert_eq!(typical_decimal(b"-1.5  \t 2.5       ", 0).map(|((w, _, used), spaces)| (w, used, spaces)), Some((-1.5, 4, 2)));
    }

    #[test]
    fn powers_of_five_are_powers_of_five() {
        assert!(POWERS_OF_FIVE.iter().enumerate().all(|(k, p)| *p == 5u64.pow(k as u32)));
    }

    /// What the short path leaves to the general parser (which reads or refuses it): too
    /// many digits, other signs and separators, bad exponents, bytes that are not ASCII digits.
    #[test]
    fn the_short_path_leaves_the_rest_to_the_general_parser() {
        for text in [
            "9007199254740992",
            "0.12345678901234567890123",
            "1e",
            "1e+",
            "1e-",
            "1e12345",
            "1e5x",
            "1e-46",
            "+1",
            ".",
            "-",
            "1.2.3",
            "",
            " 1",
            "1_0",
            "0x1",
            "١",
            "12345678x",
            "1234567é",
            "1.2345678/",
            "1234567812345678:",
            "00000000000000000001.5",
        ] {
            assert_eq!(short_decimal(text.as_bytes()), None, "{text}");
        }
        // Bytes above 0xB0 (Latin-1's `°`, UTF-8's lead bytes) within the eight read at once.
        for bytes in [&b"1234567\xb0"[..], b"0.123456\xb0 1", b"12\xc3\xa9 34567", b"1234567\xff"] {
            assert_eq!(short_decimal(bytes), None, "{bytes:?}");
        }
    }

    /// Decimals with an exponent (random digits, point and exponent, so powers of ten from
    /// −80 to 40): every one the short path takes is std's reading in both types, and it takes
    /// most of those whose power of ten is from −45 to 22.
    #[test]
    fn exponent_decimals_are_read_as_std_reads_them() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(45);
        let (mut in_range, mut taken) = (0, 0);
        for _ in 0..300_000 {
            let digits = random_digits(&mut rng, 17);
            let point = rng.gen_range(0..=digits.len());
            let exponent: i32 = rng.gen_range(-60..=30);
            let sign = if rng.gen_bool(0.5) { "-" } else { "" };
            let e = ["e", "E", "e+"][rng.gen_range(0..3)];
            let e = if exponent < 0 { "e" } else { e };
            let text = format!("{sign}{}.{}{e}{exponent}", &digits[..point], &digits[point..]);
            let power = i64::from(exponent) - (digits.len() - point) as i64;
            let significand: u64 = digits.parse().unwrap();
            let eligible = (-45..=22).contains(&power) && significand < 1 << 53;
            in_range += usize::from(eligible);
            let Some((wide, single, used)) = short_decimal(format!("{text} 1").as_bytes()) else { continue };
            assert!(eligible, "{text}");
            assert_eq!(short_decimal(text.as_bytes()), Some((wide, single, used)), "{text}");
            assert_eq!(used, text.len(), "{text}");
            assert_eq!(wide.to_bits(), text.parse::<f64>().unwrap().to_bits(), "{text}");
            assert_eq!(single.to_bits(), text.parse::<f32>().unwrap().to_bits(), "{text}");
            taken += 1;
        }
        assert!(taken * 100 > in_range * 99 && in_range > 100_000, "{taken} of {in_range}");
        // Typical rate-bias fields, and halfway cases of the double-double path's neighbours.
        for text in ["-5.8278177e-30", "2.1052547e-6", "1.0e-45", "9.999999e-24", "4.9406564584124654e-324", "1e22", "1e-22", "123e-25"] {
            if let Some((wide, single, _)) = short_decimal(text.as_bytes()) {
                assert_eq!((wide.to_bits(), single.to_bits()), (text.parse::<f64>().unwrap().to_bits(), text.parse::<f32>().unwrap().to_bits()), "{text}");
            }
        }
    }

    /// Each tenth power's high part is the nearest double to it, its low part at most half a
    /// step of the high part, and together they give products of powers of ten that std reads
    /// from their decimals (which a low part wrong beyond 2⁻¹⁰⁰ would miss).
    #[test]
    fn tenth_powers_are_double_doubles() {
        for (k, (high, low)) in (23..).zip(TENTH_POWERS) {
            assert_eq!(high, format!("1e-{k}").parse::<f64>().unwrap(), "{k}");
            assert!(low != 0.0 && low.abs() <= (high.next_up() - high) / 2.0, "{k}");
            for (j, x) in POWERS_F64.iter().enumerate().filter(|(j, _)| *j <= 15) {
                for m in [1.0, 3.0, 7.0, 9.0, 123_456_789.0] {
                    if m * x >= 2f64.powi(53) {
                        continue;
                    }
                    if let Some(product) = times_tenth_power(m * x, (high, low)) {
                        assert_eq!(product, format!("{}e{}", m as u64, j as i64 - k).parse::<f64>().unwrap(), "{m} 1e{j} 1e-{k}");
                    }
                }
            }
        }
    }

    /// Decimals just above and just below `f32` midpoints (the only place where narrowing the
    /// `f64` reading could differ from parsing), plus ordinary random decimals: the one-parse
    /// shortcut must agree with a direct `f32` parse on all of them, and the midpoint cases
    /// must include some where plain narrowing would be wrong (else the test proves nothing).
    #[test]
    fn single_reading_is_the_direct_f32_parse() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let mut narrowing_would_be_wrong = 0;
        for _ in 0..2_000 {
            let bits = rng.gen_range(0..0x7f7f_ffffu32);
            let low = f32::from_bits(bits);
            let midpoint = (f64::from(low) + f64::from(low.next_up())) / 2.0;
            let exact = format!("{midpoint:.400e}");
            let (digits, exponent) = exact.split_once('e').unwrap();
            // Exact digits, last one non-zero; a perturbation 30 digits further down is far
            // below half an f64 ulp, so both readings of `above` and `below` are the midpoint.
            let digits = digits.trim_end_matches('0').trim_end_matches('.');
            let point = if digits.contains('.') { "" } else { "." };
            let (head, last) = digits.split_at(digits.len() - 1);
            let last = last.parse::<u8>().unwrap();
            let above = format!("{digits}{point}{}1e{exponent}", "0".repeat(30));
            let below = format!("{head}{}{point}{}e{exponent}", last - 1, "9".repeat(30));
            for text in [above, below, format!("{}", rng.gen::<f64>() * 1e4)] {
                let wide: f64 = text.parse().unwrap();
                let direct: f32 = text.parse().unwrap();
                assert_eq!(single_reading(wide).unwrap_or_else(|| reread_single(text.as_bytes())).to_bits(), direct.to_bits(), "{text}");
                // The whole-file reader's fast path reads it the same.
                let line = format!("{text}{}", " 0".repeat(15));
                assert_eq!(fast_fields(line.as_bytes(), 0..line.len()).unwrap().1[0].to_bits(), direct.to_bits(), "{text}");
                narrowing_would_be_wrong += usize::from((wide as f32).to_bits() != direct.to_bits());
            }
        }
        assert!(narrowing_would_be_wrong > 100, "{narrowing_would_be_wrong}");
        // The hand-picked case: just above 1 + 2^-24, which narrows (ties to even) to 1.0.
        let text = "1.00000005960464477539062500000001";
        assert_eq!(single_reading(text.parse().unwrap()), None, "a midpoint: the token is read again");
        assert_eq!(reread_single(text.as_bytes()), 1.0000001f32);
        assert_eq!(text.parse::<f64>().unwrap() as f32, 1.0f32);
    }

    /// The doubles' layout is ryu's (the state and mission files' since they were first
    /// written): random bit patterns of every magnitude, the edges, the non-finite.
    #[test]
    fn shortest_f64_is_ryu() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(64);
        let edges = [0.0, -0.0, 1e16, 9999999999999998.0, 1e-5, 1e-7, 5e-324, f64::MAX, f64::MIN_POSITIVE, 1.5e300, -2.5e-300, f64::NAN, f64::INFINITY, -f64::INFINITY];
        let mut buffer = String::new();
        for x in edges.into_iter().chain((0..200_000).map(|_| f64::from_bits(rng.gen()))) {
            assert_eq!(shortest_f64(x, &mut buffer), ryu::Buffer::new().format(x), "{:#x}", x.to_bits());
        }
        let mut appended = String::from("x");
        push_shortest_f64(1.5e17, &mut appended);
        assert_eq!(appended, "x1.5e17");
    }

    #[test]
    fn shortest_f32_is_debug() {
        use rand::{Rng, SeedableRng};
        let check = |x: f32| assert_eq!(shortest_f32(x, &mut String::new()), format!("{x:?}"), "{:#x}", x.to_bits());
        let edges = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            290.578125f64 as f32,
            1e-4,
            9.999999e-5,
            1e16,
            9.999999e15,
            f32::MIN_POSITIVE,
            f32::MAX,
            f32::MIN,
            1e-45,
            3.0999992,
            0.080000006,
            123456790.0,
            16777216.0,
            1e10,
        ];
        for x in edges {
            check(x);
            check(x.next_up());
            check(x.next_down());
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
        for _ in 0..200_000 {
            let x = f32::from_bits(rng.gen());
            if x.is_finite() {
                check(x);
            }
        }
        // Every power of ten and the values around each.
        for e in -45..39 {
            let x = format!("1e{e}").parse::<f32>().unwrap();
            for y in [x, x.next_up(), x.next_down(), -x] {
                check(y);
            }
        }
    }

    /// Telling a midpoint by bits gives what finding the neighbours gives: on every binade's
    /// edges, on the midpoints around random `f32`s and a step either side, on random doubles
    /// near and far from `f32`s, and at the range's edges (zero, subnormals, overflow).
    #[test]
    fn a_midpoint_is_told_by_bits() {
        use rand::{Rng, SeedableRng};
        let same = |wide: f64| assert_eq!(single_reading(wide).map(f32::to_bits), single_reading_by_neighbours(wide).map(f32::to_bits), "{wide:e} {:#x}", wide.to_bits());
        let around = |x: f32| {
            for neighbour in [x.next_up(), x.next_down()] {
                let midpoint = (f64::from(x) + f64::from(neighbour)) / 2.0;
                for wide in [f64::from(x), midpoint, midpoint.next_up(), midpoint.next_down()] {
                    same(wide);
                    same(-wide);
                }
            }
        };
        for e in -150..=128 {
            let power = 2f64.powi(e);
            around(power as f32);
            for wide in [power, power.next_up(), power.next_down(), power * 1.5, f64::from((power as f32).next_down()) * 1.000_000_01] {
                same(wide);
                same(-wide);
            }
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(29);
        let mut midpoints = 0;
        for _ in 0..200_000 {
            let x = f32::from_bits(rng.gen());
            if x.is_finite() {
                around(x);
                midpoints += usize::from(single_reading((f64::from(x) + f64::from(x.next_up())) / 2.0).is_none());
            }
            same(f64::from_bits(rng.gen()));
            same(f64::from(x) * (1.0 + rng.gen_range(-1e-7..1e-7)));
        }
        assert!(midpoints > 100_000, "{midpoints}");
        for wide in [0.0, -0.0, f64::MIN_POSITIVE, 1e-46, 1e-40, f64::from(f32::MAX), f64::from(f32::MAX) * 1.000_000_01, 1e39, f64::MAX, f64::INFINITY, f64::NAN] {
            same(wide);
            same(-wide);
        }
    }

    const GOOD: &str = "0 3.0 0.0 -32.2185 0 0 0 0 0 0 0 0 0 0 0 1\n0.1 2.7 0.0 -32.2185 0 -0.0 0 0.0 0.3 0.080000006 0.1 0.0 0.0 0.0 0.0 0\n";

    /// A chunk is cut into parts of whole lines, each about as long: within a line of its
    /// share, and together the whole text.
    #[test]
    fn chunks_are_cut_into_parts_about_as_long() {
        let text = "0.1 2 3\n".repeat(300);
        for n in 1..6 {
            let parts = split_at_lines(text.as_bytes(), n);
            assert_eq!(parts.concat(), text.as_bytes());
            assert_eq!(parts.len(), n);
            for part in &parts {
                assert!(part.ends_with(b"\n") && part.len().abs_diff(text.len() / n) <= 8, "{n}: {}", part.len());
            }
        }
    }

    /// `read_mission` takes the fast path for a plain file only: the records are the same
    /// either way, so only `read_whole` itself tells.
    #[test]
    fn the_whole_file_fast_path_reads_plain_files_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.dat");
        std::fs::write(&path, GOOD).unwrap();
        let records = read_mission(&path).unwrap().records;
        assert_eq!(records.len(), 2);
        assert_eq!(read_whole(&path, Format::Dat), Some(records));
        assert_eq!(read_whole(dir.path(), Format::Dat), None, "a folder");
        assert_eq!(read_whole(&dir.path().join("none.dat"), Format::Dat), None, "no file");
    }

    /// The whole-file reader's fast path reads what the streaming reader reads, and leaves to
    /// it (`None`) everything it would refuse or that is not a plain decimal.
    #[test]
    fn the_fast_path_reads_as_the_streaming_reader_or_leaves_it_to_it() {
        let stream = |format: Format, text: &str| MissionReader::new(Path::new("m"), format, text.as_bytes()).collect::<Result<Vec<_>, _>>();
        let fast = |format: Format, text: &str| read_fast(format, text.as_bytes(), text.len() as u64);
        let csv = format!("{}\n{}", FIELDS.join(","), GOOD.replace(' ', ","));
        let spelled = GOOD.replace("3.0 ", "+3.0 ").replace("2.7 ", "27e-1 ").replace(" 0.3 ", " .3 ").replace(" 0.1 ", " 1E-1 ");
        for (format, text) in [
            (Format::Dat, GOOD.to_string()),
            (Format::Dat, GOOD.replace('\n', "\r\n")),
            (Format::Dat, spelled.clone()),
            (Format::Csv, csv.clone()),
            (Format::Csv, format!("{}\n{}", FIELDS.join(","), GOOD.replace(' ', " , "))),
        ] {
            let records = fast(format, &text).unwrap_or_else(|| panic!("{format:?} {text:?}"));
            assert_eq!(Ok(records), stream(format, &text), "{text:?}");
        }
        assert_eq!(fast(Format::Dat, &spelled), fast(Format::Dat, GOOD), "another spelling, the same readings");
        let refused = [
            GOOD.trim_end().to_string(),
            GOOD.replacen('\n', "\n\n", 1),
            GOOD.replacen("3.0", "inf", 1),
            GOOD.replacen("3.0", "3.0x", 1),
            // A general token (not a short decimal) that goes on after its number: taken as
            // two (`3e0`, `.0`) it would make the count right.
            GOOD.replacen("3.0 0.0", "3e0.0", 1),
            GOOD.replacen("3.0", "0x3", 1),
            GOOD.replacen(" 1\n", " 2\n", 1),
            GOOD.replacen(" 1\n", " 1 7\n", 1),
            format!("{}{}", GOOD.lines().nth(1).unwrap(), "\n").repeat(2).replacen("0.1 ", "0.2 ", 1),
            String::new(),
        ];
        for text in refused {
            assert_eq!(fast(Format::Dat, &text), None, "{text:?}");
        }
        assert_eq!(fast(Format::Csv, GOOD), None, "no header");
        // Found by `cargo fuzz` (crash-fc5a1514): a part boundary inside a character panicked.
        for threads in 1..8 {
            let text = format!("{GOOD}ף=0.0070 0.3\n{}", "ףף\n".repeat(threads));
            let mut records = vec![];
            assert_eq!(parse_chunk(Format::Dat, text.as_bytes(), threads, &mut records), None, "{threads}");
            assert!(split_at_lines(text.as_bytes(), threads).concat() == text.as_bytes());
        }
        // Longer than one chunk, and a length hint that is short: still the same records.
        let long = GOOD.lines().nth(1).map(|l| format!("{l}\n")).unwrap().repeat(CHUNK_BYTES / 60);
        let records = read_fast(Format::Dat, long.as_bytes(), 10).unwrap();
        assert_eq!(Ok(records), stream(Format::Dat, &long));
    }

    /// A `traject.dat` of about three stream chunks: its line (the time left out), how many
    /// lines, the text (times 0, 0.1, …).
    fn three_chunks() -> (String, usize, String) {
        let line = GOOD.lines().nth(1).map(|l| format!("{l}\n")).unwrap();
        let lines = 3 * STREAM_CHUNK_BYTES / line.len();
        let long = (0..lines).map(|k| line.replacen("0.1 ", &format!("{:?} ", k as f64 * 0.1), 1)).collect();
        (line, lines, long)
    }

    /// The fast path alone reads a plain file of several chunks whole; at a doubt it says how
    /// many records it handed over (whole chunks before the doubt's); an empty file is the
    /// streaming reader's, and so is anything but a regular file.
    #[test]
    fn the_fast_stream_reads_plain_files_whole_and_counts_what_it_handed_before_a_doubt() {
        let dir = tempfile::tempdir().unwrap();
        let (_, lines, long) = three_chunks();
        let fast = |name: &str, text: &str| {
            let path = dir.path().join(name);
            std::fs::write(&path, text).unwrap();
            let Some(Stage::Fast { mut chunks, threads, mut previous, mut handed }) = fast_stage(&path, Format::Dat, STREAM_CHUNK_BYTES) else { panic!("{name}: a regular file") };
            let mut sizes = vec![];
            let result = loop {
                match next_fast_block(&mut chunks, threads, (&mut previous, &mut handed), vec![]) {
                    Ok(Some(block)) => sizes.push(block.len()),
                    Ok(None) => break Ok(()),
                    Err(at) => break Err(at),
                }
            };
            (result, sizes, handed)
        };
        let (result, sizes, handed) = fast("long.dat", &long);
        assert_eq!((result, handed), (Ok(()), lines));
        assert!(sizes.len() >= 3 && sizes.iter().sum::<usize>() == lines, "{sizes:?}");
        let late = long.lines().take(5 * lines / 6).map(|l| format!("{l}\n")).collect::<String>() + "x" + &long.lines().skip(5 * lines / 6).collect::<Vec<_>>().join("\n") + "\n";
        let (result, sizes, handed) = fast("late.dat", &late);
        assert_eq!(result, Err(handed));
        assert!(handed > 0 && handed < 5 * lines / 6 && sizes.len() >= 2 && sizes.iter().sum::<usize>() == handed, "{handed} {sizes:?}");
        assert_eq!(fast("empty.dat", "").0, Err(0));
        assert!(fast_stage(dir.path(), Format::Dat, STREAM_CHUNK_BYTES).is_none(), "a folder");
        // Long enough that the records handed times a block's exceed the record ceiling (so a
        // ceiling test that multiplied would give up): still read whole by the fast path.
        let (line, per_chunk) = (GOOD.lines().nth(1).map(|l| format!("{l}\n")).unwrap(), lines / 3);
        let chunks = MAX_RECORDS / (per_chunk * per_chunk) + 2;
        let many: String = (0..chunks * per_chunk).map(|k| line.replacen("0.1 ", &format!("{:?} ", k as f64 * 0.1), 1)).collect();
        assert_eq!(fast("many.dat", &many).0, Ok(()));
        // Where the streaming reader takes over: the records past those handed over, in
        // blocks, the last one short.
        let path = dir.path().join("long.dat");
        let all: Vec<MissionRecord> = MissionReader::open(&path).unwrap().map(Result::unwrap).collect();
        let Stage::Streaming { mut reader, handed, mut error } = streaming_stage(&path, 5) else { panic!("the file opens") };
        let (mut sizes, mut rest) = (vec![], vec![]);
        while let Some(block) = next_streamed_block(&mut reader, handed, &mut error, vec![]) {
            let block = block.unwrap();
            sizes.push(block.len());
            rest.extend(block);
        }
        assert_eq!(rest, all[5..]);
        assert!(sizes.len() > 2 && sizes[..sizes.len() - 1].iter().all(|&n| n == STREAM_BLOCK_RECORDS), "{sizes:?}");
        assert!(matches!(streaming_stage(&dir.path().join("missing.dat"), 0), Stage::Unopened(Some(_))));
    }

    /// `stream_mission` hands over `read_mission`'s records, or its error after the records
    /// before it, in blocks: on files of several chunks, with a line the fast path leaves to
    /// the streaming reader or one it refuses in a late chunk, time going back across a chunk
    /// boundary, an empty file, a bad header, a missing file.
    #[test]
    fn a_streamed_mission_is_the_read_mission() {
        let dir = tempfile::tempdir().unwrap();
        let (line, lines, long) = three_chunks();
        let at = |k: usize, text: &str| text.replacen("0.1 ", &format!("{:?} ", k as f64 * 0.1), 1);
        let late = 5 * lines / 6;
        let edit = |k: usize, edit: &dyn Fn(&str) -> String| long.lines().enumerate().map(|(i, l)| if i == k { edit(l) } else { l.to_string() } + "\n").collect::<String>();
        let cases = [
            ("long.dat", long.clone()),
            ("long.csv", format!("{}\n{}", FIELDS.join(","), long.replace(' ', ","))),
            ("spelled.dat", edit(late, &|l| l.replacen(" 3.0 ", " +3.0 ", 1))),
            ("refused.dat", edit(late, &|l| l.replacen(" 3.0 ", " x ", 1))),
            ("backwards.dat", edit(lines / 3, &|_| at(0, &line).trim_end().to_string())),
            ("truncated.dat", long.trim_end().to_string()),
            ("short.dat", GOOD.to_string()),
            ("empty.dat", String::new()),
            ("header.csv", long.clone()),
        ];
        for (name, text) in cases {
            let path = dir.path().join(name);
            std::fs::write(&path, &text).unwrap();
            let (mut streamed, mut sizes) = (vec![], vec![]);
            let error = stream_mission(&path, |blocks| {
                for block in blocks {
                    let block = block?;
                    sizes.push(block.len());
                    streamed.extend_from_slice(&block);
                }
                Ok(())
            })
            .unwrap();
            match read_mission(&path) {
                Ok(mission) => assert_eq!((error, &streamed), (Ok(()), &mission.records), "{name}"),
                Err(expected) => {
                    assert_eq!(error, Err(expected.clone()), "{name}");
                    let before = expected.line.saturating_sub(1 + usize::from(name.ends_with(".csv")));
                    let read: Vec<MissionRecord> = MissionReader::open(&path).unwrap().take(before).map(Result::unwrap).collect();
                    assert_eq!(streamed, read, "{name}: the records before the error");
                }
            }
            assert!(sizes.len() > 1 || streamed.len() * line.len() < STREAM_CHUNK_BYTES, "{name}: {sizes:?}");
            assert!(sizes.iter().all(|&n| n > 0 && n * line.len() <= STREAM_CHUNK_BYTES), "{name}: {sizes:?}");
        }
        let missing = dir.path().join("missing.dat");
        let blocks = stream_mission(&missing, |blocks| blocks.map(|block| block.map(|b| b.len())).collect::<Vec<_>>()).unwrap();
        assert_eq!(blocks, vec![Err(read_mission(&missing).unwrap_err())]);
        assert!(stream_mission(Path::new("m.txt"), |_| ()).is_err());
    }

    #[test]
    fn reads_both_precisions_from_the_text() {
        let m = read("m.dat", GOOD).unwrap();
        assert_eq!(m.records.len(), 2);
        assert_eq!(m.records[1].single[9], 0.080000006f32);
        assert_eq!(m.records[1].wide[9], 0.080000006f64);
        assert!(m.records[0].gps_fix());
        assert!(m.records[1].single[5].is_sign_negative());
    }

    #[test]
    fn dat_and_csv_round_trip() {
        let m = read("m.dat", GOOD).unwrap();
        for (format, name) in [(Format::Dat, "x.dat"), (Format::Csv, "x.csv")] {
            let mut out = vec![];
            write_records(format, &m.records, &mut out).unwrap();
            let back = read(name, std::str::from_utf8(&out).unwrap()).unwrap();
            assert_eq!(back, m);
        }
    }

    fn error(name: &str, text: &str) -> String {
        read(name, text).unwrap_err().to_string()
    }

    /// A reader that fails after its first bytes, as a disk or a pipe can.
    struct Failing(&'static [u8]);

    impl io::Read for Failing {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            if self.0.is_empty() {
                return Err(io::Error::other("device gone"));
            }
            let n = self.0.len().min(buf.len());
            buf[..n].copy_from_slice(&self.0[..n]);
            self.0 = &self.0[n..];
            Ok(n)
        }
    }

    #[test]
    fn a_read_error_is_not_taken_for_bad_text_and_equal_times_are_not_backwards() {
        let input = io::BufReader::new(Failing(b"0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 1\n"));
        let e = MissionReader::new(Path::new("m.dat"), Format::Dat, input).collect::<Result<Vec<_>, _>>().unwrap_err();
        assert_eq!(e.to_string(), "m.dat:2: cannot read: device gone", "at the line being read");
        let same = format!("{GOOD}{}", GOOD.lines().last().unwrap().to_string() + "\n");
        assert_eq!(read("m.dat", &same).unwrap().records.len(), 3, "a record at the time of the one before is not time going backwards");
    }

    #[test]
    fn invalid_utf8_long_lines_and_invisible_bytes_are_named_at_their_line() {
        let mut bytes = GOOD.as_bytes().to_vec();
        bytes.extend_from_slice(b"0.2 \xff 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n");
        let e = MissionReader::new(Path::new("m.dat"), Format::Dat, &bytes[..]).collect::<Result<Vec<_>, _>>().unwrap_err();
        assert_eq!(e.to_string(), "m.dat:3: not UTF-8 text: expected ASCII numbers");
        let e = MissionReader::new(Path::new("m.dat"), Format::Dat, &b"\xff\n"[..]).collect::<Result<Vec<_>, _>>().unwrap_err();
        assert_eq!(e.line, 1, "line 1, not the whole file");
        let long = format!("{GOOD}{}\n", "0 ".repeat(MAX_LINE_BYTES));
        assert_eq!(error("m.dat", &long), format!("m.dat:3: line longer than {} KiB: expected 16 numbers", MAX_LINE_BYTES / 1024));
        // The limit is 64 KiB: a line of 60 000 bytes (16 numbers padded with spaces) reads.
        assert_eq!(MAX_LINE_BYTES, 65_536);
        let padded = format!("{GOOD}0.2{}\n", " 0".repeat(15)).replace("0.2 ", &format!("0.2{}", " ".repeat(60_000)));
        assert_eq!(read("m.dat", &padded).unwrap().records.len(), 3, "a long line under the limit is read");
        let line = format!("0.2{}\n", " 0".repeat(15));
        let exact = format!("{GOOD}{}", line.replace("0.2 ", &format!("0.2{}", " ".repeat(MAX_LINE_BYTES - line.len() + 1))));
        assert_eq!(exact.len() - GOOD.len(), MAX_LINE_BYTES);
        assert_eq!(read("m.dat", &exact).unwrap().records.len(), 3, "a line of exactly 64 KiB, its line break included, is read");
        let over = exact.replacen("0.2 ", "0.2  ", 1);
        assert!(error("m.dat", &over).contains("line longer than 64 KiB"));
        // The fast path keeps the same limit: it reads the line of 64 KiB and leaves the
        // longer one to the streaming reader (which refuses it, above).
        let fast = |text: &str| read_fast(Format::Dat, text.as_bytes(), text.len() as u64).map(|r| r.len());
        assert_eq!((fast(&exact), fast(&over)), (Some(3), None));
        let bom = format!("\u{feff}{GOOD}");
        assert!(error("m.dat", &bom).contains("found `\\u{feff}0`"), "{}", error("m.dat", &bom));
        let e = MissionReader::new(Path::new("m.dat"), Format::Dat, GOOD.as_bytes()).with_max_records(1).collect::<Result<Vec<_>, _>>().unwrap_err();
        assert_eq!(e.to_string(), "m.dat:2: more than 1 records: split the mission");
        let nul = GOOD.replacen("3.0", "3.0\0", 1);
        assert!(error("m.dat", &nul).contains("found `3.0\\0`"), "{}", error("m.dat", &nul));
    }

    #[test]
    fn bad_input_names_file_line_and_field() {
        assert_eq!(error("m.dat", ""), "m.dat: empty mission: expected at least one record");
        assert_eq!(error("m.dat", "0 1 2\n"), "m.dat:1: expected 16 fields, found 3");
        let bad = GOOD.replace("2.7", "2.7x");
        assert_eq!(error("m.dat", &bad), "m.dat:2: field `ax`: expected a number, found `2.7x`");
        let bad = GOOD.replace("2.7", "NaN");
        assert_eq!(error("m.dat", &bad), "m.dat:2: field `ax`: expected a finite number, found `NaN`");
        let bad = GOOD.replace("2.7", "inf");
        assert!(error("m.dat", &bad).contains("expected a finite number"));
        let bad = GOOD.replace("0.0 0\n", "0.0 2\n");
        assert_eq!(error("m.dat", &bad), "m.dat:2: field `gps_fix`: expected 0 or 1, found `2`");
        let bad = GOOD.replace("0.1 2.7", "-0.1 2.7");
        assert_eq!(error("m.dat", &bad), "m.dat:2: field `time`: time goes backwards: -0.1 after 0");
        let truncated = &GOOD[..GOOD.len() - 1];
        assert!(error("m.dat", truncated).starts_with("m.dat:2: truncated last line"));
        assert!(error("m.csv", GOOD).starts_with("m.csv:1: expected the header"));
        assert!(is_header(&FIELDS.join(" ,\t")) && is_header(&(FIELDS.join(",") + "\r")) && !is_header(&FIELDS[1..].join(",")));
        assert!(error("m.txt", GOOD).contains("unknown mission format"));
        let csv_bad = format!("{}\n1,2\n", FIELDS.join(","));
        assert_eq!(error("m.csv", &csv_bad), "m.csv:2: expected 16 fields, found 2");
        // One number too many, on the first line, in the middle, on the last.
        let lines: Vec<&str> = GOOD.lines().collect();
        for k in 0..lines.len() {
            let mut long: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            long[k] = format!("{} 7", long[k].trim_end());
            let text = long.join("\n") + "\n";
            assert_eq!(error("m.dat", &text), format!("m.dat:{}: expected 16 fields, found 17", k + 1));
        }
        let csv_long = format!("{}\n{}\n", FIELDS.join(","), vec!["0"; 17].join(","));
        assert_eq!(error("m.csv", &csv_long), "m.csv:2: expected 16 fields, found 17");
    }

    #[test]
    fn ties_between_shortest_decimals_round_up_as_sbcl_prints_them() {
        // 290.578125 is exactly halfway between 290.57812 and 290.57813; the executed
        // original's traject.dat has the latter, and the C++ reads that decimal.
        #[allow(clippy::excessive_precision, reason = "the exact binary value, halfway between two shortest decimals")]
        let r = MissionRecord::from_single([290.578125f32; 16]);
        assert_eq!(r.wide[0], 290.57813f64);
    }

    #[test]
    fn constructors_agree_with_the_text() {
        let r = MissionRecord::from_single([0.1; 16].map(|x: f32| x * 3.0));
        assert_eq!(r.wide[0], "0.3".parse::<f64>().unwrap());
        let r = MissionRecord::from_wide([0.1; 16]);
        assert_eq!(r.single[0], 0.1f32);
    }
}
