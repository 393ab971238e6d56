//! The plain reader: line by line, every error named by file, line and field; and the writer.

use super::*;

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
    #[error("time does not advance: {now} again after {previous} (every record must come later than the one before; a filter cannot step by 0 s)")]
    TimeRepeated { previous: f64, now: f64 },
    #[error("time does not advance as a single float: {now} after {previous} are both {single} in `f32`, which the LISP port reads (rebase the times nearer 0)")]
    TimeRepeatedInSingle { previous: f64, now: f64, single: f32 },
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
pub(super) fn is_header(line: &str) -> bool {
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
    pub(super) fn new(
        path: &Path,
        line: usize,
        field: Option<&'static str>,
        kind: ErrorKind,
    ) -> Self {
        MissionError { path: path.to_path_buf(), line, field, kind }
    }
}

/// `PATH:LINE: field `NAME``, the parts known.
pub(super) fn place(path: &Path, line: usize, field: Option<&str>) -> String {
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
    previous_time: Option<(f64, f32)>,
    records: usize,
    max_records: usize,
    done: bool,
}

impl MissionReader<BufReader<std::fs::File>> {
    /// Opens `path`, with the format from its extension.
    pub fn open(path: &Path) -> Result<Self, MissionError> {
        let format = Format::from_path(path)?;
        let file = std::fs::File::open(path)
            .map_err(|e| MissionError::new(path, 0, None, ErrorKind::Io(e.to_string())))?;
        Ok(MissionReader::new(path, format, BufReader::with_capacity(1 << 16, file)))
    }
}

impl<R: BufRead> MissionReader<R> {
    /// Reads `input`; `path` names it in errors.
    pub fn new(path: &Path, format: Format, input: R) -> Self {
        MissionReader {
            path: path.to_path_buf(),
            format,
            input,
            line: String::new(),
            line_number: 0,
            previous_time: None,
            records: 0,
            max_records: MAX_RECORDS,
            done: false,
        }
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
        let (wide, single) =
            parsed.map_err(|(index, kind)| self.error(index.map(|i| FIELDS[i]), kind))?;
        let gps = wide[field::GPS_FIX];
        if gps != 0.0 && gps != 1.0 {
            let text = self.token_text(field::GPS_FIX);
            return Err(self.error(Some("gps_fix"), ErrorKind::BadGpsFix { text }));
        }
        let (now, now_single) = (wide[field::TIME], single[field::TIME]);
        if let Some((previous, previous_single)) = self.previous_time {
            let kind = if now < previous {
                Some(ErrorKind::TimeBackwards { previous, now })
            } else if now == previous {
                Some(ErrorKind::TimeRepeated { previous, now })
            } else if now_single <= previous_single {
                Some(ErrorKind::TimeRepeatedInSingle { previous, now, single: now_single })
            } else {
                None
            };
            if let Some(kind) = kind {
                return Err(self.error(Some("time"), kind));
            }
        }
        self.previous_time = Some((now, now_single));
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
pub(super) type Readings = ([f64; 16], [f32; 16]);

/// Parses the 16 tokens of a line into both readings; on error, the field index and what went
/// wrong.
#[inline]
pub(super) fn parse_tokens<'t>(
    tokens: impl Iterator<Item = &'t str>,
) -> Result<Readings, (Option<usize>, ErrorKind)> {
    let mut wide = [0.0f64; 16];
    let mut single = [0.0f32; 16];
    let mut count = 0;
    for token in tokens {
        if count < 16 {
            let w: f64 = token
                .parse()
                .map_err(|_| (Some(count), ErrorKind::NotNumeric { text: token.to_string() }))?;
            if !w.is_finite() {
                return Err((Some(count), ErrorKind::NotFinite { text: token.to_string() }));
            }
            wide[count] = w;
            let s = single_reading(w).unwrap_or_else(|| {
                token.parse().expect("a token that parses as f64 parses as f32")
            });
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
pub(super) fn single_reading(wide: f64) -> Option<f32> {
    let bits = wide.to_bits();
    if ((1023 - 126)..=(1023 + 126)).contains(&((bits >> 52) & 0x7ff)) {
        return (bits & 0x1fff_ffff != 0x1000_0000).then_some(wide as f32);
    }
    single_reading_by_neighbours(wide)
}

/// [`single_reading`] by the two `f32`s around `wide` and the midpoint between them.
pub(super) fn single_reading_by_neighbours(wide: f64) -> Option<f32> {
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
pub(super) fn reread_single(token: &[u8]) -> f32 {
    std::str::from_utf8(token)
        .ok()
        .and_then(|t| t.parse().ok())
        .expect("a plain decimal parses as f32")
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

/// Reads a mission from memory; `path` names it in errors and gives the format.
pub fn read_mission_from(path: &Path, input: impl Read) -> Result<Mission, MissionError> {
    let format = Format::from_path(path)?;
    let records =
        MissionReader::new(path, format, BufReader::new(input)).collect::<Result<Vec<_>, _>>()?;
    Ok(Mission { records })
}

/// Writes records: shortest round-trip decimals of `wide`, the GPS flag as an integer.
/// `traject.dat` rows follow the LISP's `~S ~t ` layout (three spaces, `" \n"` at the end).
pub fn write_records<'a>(
    format: Format,
    records: impl IntoIterator<Item = &'a MissionRecord>,
    out: &mut dyn Write,
) -> io::Result<()> {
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
