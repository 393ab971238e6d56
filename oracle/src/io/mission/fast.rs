//! The fast path of a whole file: chunks of whole lines parsed on the threads, falling back to the
//! plain reader at the first line it does not take.

use super::*;

/// The smallest chunk whose lines [`parse_chunk`] shares out between threads.
pub(super) const PARALLEL_BYTES: usize = 256 << 10;

/// How much of a file [`read_whole`] holds at a time.
pub(super) const CHUNK_BYTES: usize = 8 << 20;

/// The fast path of [`read_mission`]: a regular file read in large chunks, each cut at a line
/// end and its lines parsed on every core straight into the mission, with the same readings as
/// [`MissionReader`]. It gives up (`None`) at the first doubt — anything the reader would
/// refuse or that it does not parse itself, a read error — and the streaming reader then reads
/// the file again and names the error exactly as it always does.
pub(super) fn read_whole(path: &Path, format: Format) -> Option<Vec<MissionRecord>> {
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
    for_each_chunk(
        format,
        input,
        (CHUNK_BYTES.min(length as usize + 1), CHUNK_BYTES),
        &mut |text| {
            if records.capacity() == 0 {
                let lines = memchr::memchr_iter(b'\n', text).count();
                records.reserve(
                    ((length as usize / text.len().max(1) + 1) * lines).min(MAX_RECORDS + 1),
                );
            }
            parse_chunk(format, text, threads, &mut records)?;
            (records.len() <= MAX_RECORDS).then_some(())
        },
    )?;
    (in_order(None, &records) && !records.is_empty()).then_some(records)
}

/// Hands `parse` the text of `input` as [`Chunks`] of whole lines; `None` at the chunks'
/// first doubt or when `parse` says `None`.
pub(super) fn for_each_chunk(
    format: Format,
    input: impl Read,
    sizes: (usize, usize),
    parse: &mut dyn FnMut(&[u8]) -> Option<()>,
) -> Option<()> {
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
pub(super) struct Chunks<R> {
    pub(super) format: Format,
    pub(super) input: R,
    pub(super) buffer: Vec<u8>,
    pub(super) most_bytes: usize,
    /// Bytes read into `buffer`, and how many of them the last chunk handed out took.
    pub(super) filled: usize,
    pub(super) taken: usize,
    pub(super) at_end: bool,
    pub(super) first: bool,
    pub(super) finished: bool,
}

/// What [`Chunks::next_chunk`] gives.
pub(super) enum Chunk<'a> {
    Text(&'a [u8]),
    End,
    /// A read error, a header or last line the streaming reader must judge, a line longer
    /// than the buffer: no more chunks.
    Doubt,
}

impl<R: Read> Chunks<R> {
    pub(super) fn new(format: Format, input: R, (first_bytes, most_bytes): (usize, usize)) -> Self {
        let buffer = vec![0u8; first_bytes.max(1)];
        Chunks {
            format,
            input,
            buffer,
            most_bytes,
            filled: 0,
            taken: 0,
            at_end: false,
            first: true,
            finished: false,
        }
    }

    /// The next chunk (the previous one's bytes are let go).
    pub(super) fn next_chunk(&mut self) -> Chunk<'_> {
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
        let end = if self.at_end {
            self.filled
        } else {
            memchr::memrchr(b'\n', &self.buffer[..self.filled])? + 1
        };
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

/// Appends the records of `text` (whole lines), its parts parsed on `threads` threads: the
/// first where it is, straight into `records`, the others into their own and appended.
pub(super) fn parse_chunk(
    format: Format,
    text: &[u8],
    threads: usize,
    records: &mut Vec<MissionRecord>,
) -> Option<()> {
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
pub(super) fn split_at_lines(text: &[u8], n: usize) -> Vec<&[u8]> {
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
pub(super) fn parse_lines(format: Format, text: &[u8], out: &mut Vec<MissionRecord>) -> bool {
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
            Format::Csv => std::str::from_utf8(line)
                .ok()
                .and_then(|line| parse_tokens(line.split(',').map(str::trim)).ok()),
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
pub(super) fn fast_fields(text: &[u8], line: std::ops::Range<usize>) -> Option<Readings> {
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
        if let Some((w, s, used)) = typical_decimal(text, from + i)
            .map(|((w, s, used), spaces)| (w, s, used + spaces))
            .or_else(|| short_decimal(&line[i..]))
        {
            (wide[count], single[count]) = (w, s);
            count += 1;
            i += used;
            continue;
        }
        // What parse_partial takes that std's parser does not (`inf`, `nan`) is not finite,
        // and a token that goes on after the number is not read here.
        let (w, used): (f64, usize) = fast_float2::parse_partial(&line[i..]).ok()?;
        let token = &line[i..i + used];
        if used == 0
            || line.get(i + used).is_some_and(|b| !b.is_ascii_whitespace())
            || !w.is_finite()
        {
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
