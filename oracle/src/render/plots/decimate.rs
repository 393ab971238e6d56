//! Lines thinned to what a plot of a given width can show.

/// A line of at most about `4 · columns` points that draws as the whole one at `columns`
/// pixels: a series along a time axis keeps, in each of `columns` bins of x, its first, lowest,
/// highest and last point (the envelope, peaks included); a track (x not increasing) keeps
/// every k-th point and the last. A shorter line is returned as it is.
pub fn decimated(points: Vec<(f64, f64)>, columns: usize) -> Vec<(f64, f64)> {
    if points.len() <= 4 * columns.max(1) {
        return points;
    }
    if !points.windows(2).all(|w| w[0].0 <= w[1].0) {
        let k = points.len().div_ceil(2 * columns);
        let last = *points.last().expect("not empty");
        let mut kept: Vec<(f64, f64)> = points.into_iter().step_by(k).collect();
        if kept.last() != Some(&last) {
            kept.push(last);
        }
        return kept;
    }
    let (x0, x1) = (points[0].0, points[points.len() - 1].0);
    let width = (x1 - x0).max(f64::MIN_POSITIVE);
    let bin = |p: &(f64, f64)| (((p.0 - x0) / width * columns as f64) as usize).min(columns - 1);
    let mut kept = vec![];
    for group in points.chunk_by(|a, b| bin(a) == bin(b)) {
        let low = group
            .iter()
            .enumerate()
            .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
            .map(|(k, _)| k)
            .unwrap_or(0);
        let high = group
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
            .map(|(k, _)| k)
            .unwrap_or(0);
        let mut keep = vec![0, low, high, group.len() - 1];
        keep.sort_unstable();
        keep.dedup();
        kept.extend(keep.into_iter().map(|k| group[k]));
    }
    kept
}
