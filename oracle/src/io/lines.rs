//! The file's own line numbers for a CSV record: the csv crate counts only `\n`, and counts a
//! record's line from where the previous record's terminator began, so a file written with
//! `\r\n` (as Windows tools write ArduPilot and phone logs) would have every error named one
//! line early, and one ending lines in `\r` alone would name line 1 throughout.

/// Where each line of a text starts: line breaks are `\n`, `\r\n` and a lone `\r`.
pub struct LineIndex {
    /// The byte offset of each line's first byte, line 1 first.
    starts: Vec<u64>,
}

impl LineIndex {
    pub fn new(bytes: &[u8]) -> LineIndex {
        let mut starts = vec![0];
        for (k, b) in bytes.iter().enumerate() {
            let lone_cr = *b == b'\r' && bytes.get(k + 1) != Some(&b'\n');
            if *b == b'\n' || lone_cr {
                starts.push(k as u64 + 1);
            }
        }
        LineIndex { starts }
    }

    /// The line (1-based) holding byte `offset`.
    pub fn line_of(&self, offset: u64) -> u64 {
        self.starts.partition_point(|&s| s <= offset) as u64
    }

    /// The line (1-based) a CSV record starts on: its first byte's, past any line breaks the
    /// reader counts as the previous record's end.
    pub fn record_line(&self, bytes: &[u8], position: Option<&csv::Position>) -> u64 {
        let Some(p) = position else { return 0 };
        let mut offset = p.byte() as usize;
        while matches!(bytes.get(offset), Some(b'\r' | b'\n')) {
            offset += 1;
        }
        self.line_of(offset as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The line of each record, as the file's own line numbers say, whatever its line breaks.
    fn record_lines(text: &str) -> Vec<u64> {
        let bytes = text.as_bytes();
        let index = LineIndex::new(bytes);
        let mut reader = csv::ReaderBuilder::new().from_reader(bytes);
        let _ = reader.headers().unwrap();
        reader.records().map(|r| index.record_line(bytes, r.unwrap().position())).collect()
    }

    #[test]
    fn every_kind_of_line_break_counts_once() {
        assert_eq!(record_lines("t,lat\n1,2\n2,x\n"), [2, 3]);
        assert_eq!(record_lines("t,lat\r\n1,2\r\n2,x\r\n"), [2, 3]);
        assert_eq!(record_lines("t,lat\r1,2\r2,x\r"), [2, 3]);
        assert_eq!(record_lines("t,lat\n\n1,2\r\n\r\n2,x"), [3, 5], "blank lines skipped");
        assert_eq!(record_lines("t,lat\n\"1\n\",2\n2,x\n"), [2, 4], "a quoted line break");
    }

    #[test]
    fn a_byte_is_on_the_line_it_starts() {
        let index = LineIndex::new(b"ab\r\ncd\ref\n");
        assert_eq!([0, 1, 2, 3, 4, 6, 7].map(|o| index.line_of(o)), [1, 1, 1, 1, 2, 2, 3]);
    }
}
