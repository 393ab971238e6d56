//! One column of a recording: what every reader (CSV, NMEA) yields and every check reads.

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
