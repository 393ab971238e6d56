//! One column of a recording, what every reader (CSV, NMEA) yields and every check reads, and
//! a stream: the columns of one quantity converted to the thesis's units and frames.

/// A column read from a file: times (recording-clock seconds) and values, with the 1-based
/// line of each sample.
#[derive(Debug, Clone)]
pub struct Column {
    pub file: String,
    pub name: String,
    pub times: Vec<f64>,
    pub values: Vec<f64>,
    pub lines: Vec<u64>,
    /// Samples dropped as outside `valid_range`, invalid or unreadable (NMEA).
    pub dropped: usize,
}

impl Column {
    /// Keeps the samples where `keep` is true, counting the others as dropped.
    pub fn keep(&mut self, keep: &[bool]) {
        let mut k = 0;
        self.times.retain(|_| (keep[k], k += 1).0);
        let mut k = 0;
        self.values.retain(|_| (keep[k], k += 1).0);
        let mut k = 0;
        self.lines.retain(|_| (keep[k], k += 1).0);
        self.dropped += keep.iter().filter(|k| !**k).count();
    }
}

/// A stream on the recording's clock, converted: times and values (one per axis).
#[derive(Debug, Clone)]
pub struct Stream {
    /// The columns as read (file, lines, dropped count), for messages.
    pub columns: Vec<Column>,
    pub times: Vec<f64>,
    pub values: Vec<Vec<f64>>,
    pub max_gap: f64,
}

impl Stream {
    pub fn span(&self) -> (f64, f64) {
        (self.times[0], *self.times.last().expect("at least two samples"))
    }
    pub fn dropped(&self) -> usize {
        self.columns.first().map(|c| c.dropped).unwrap_or(0)
    }
    /// The sample rate, Hz, from the median interval.
    pub fn rate(&self) -> f64 {
        let mut d: Vec<f64> =
            self.times.windows(2).map(|w| w[1] - w[0]).filter(|d| *d > 0.0).collect();
        d.sort_by(f64::total_cmp);
        d.get(d.len() / 2).map(|m| 1.0 / m).unwrap_or(0.0)
    }
}
