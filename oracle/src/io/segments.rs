//! Trajectory segments for the simulators: the LISP `*trajectory*` as a CSV file
//! `time,speed,heading_rate,depth,roll_rate`, whose last row is the end time with the other
//! fields empty (the LISP `(300 nil)`).

use std::path::Path;

use anyhow::{bail, Context};
use sans_port::perfect_autopilot::Segment;

/// The header of a trajectory file.
pub const HEADER: [&str; 5] = ["time", "speed", "heading_rate", "depth", "roll_rate"];

/// A segment read from text, with both readings (single for `sim-lisp`, double for
/// `sim-ref`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectorySegment {
    pub time: f64,
    /// `None` on the closing row.
    pub speed: Option<f64>,
    pub heading_rate: f64,
    pub depth: f64,
    pub roll_rate: f64,
    /// The same numbers as the single-float reader reads them.
    pub single: Segment,
}

/// The thesis's printed `*trajectory*`.
pub fn thesis_trajectory() -> Vec<TrajectorySegment> {
    sans_port::perfect_autopilot::TRAJECTORY
        .iter()
        .map(|s| {
            // The literals are single-floats; their doubles are the same decimals read wide.
            let wide = |x: f32| {
                crate::io::mission::shortest_f32(x, &mut String::new())
                    .parse::<f64>()
                    .expect("parses")
            };
            TrajectorySegment {
                time: wide(s.time),
                speed: s.speed.map(wide),
                heading_rate: wide(s.heading_rate),
                depth: wide(s.depth),
                roll_rate: wide(s.roll_rate),
                single: *s,
            }
        })
        .collect()
}

/// The single-float segments for the LISP port.
pub fn single_segments(trajectory: &[TrajectorySegment]) -> Vec<Segment> {
    trajectory.iter().map(|s| s.single).collect()
}

/// Reads and validates a trajectory CSV.
pub fn read_trajectory(path: &Path) -> anyhow::Result<Vec<TrajectorySegment>> {
    let text = crate::io::bounded::read_to_string(path, crate::io::bounded::SMALL)
        .context("the trajectory")?;
    parse_trajectory(path, &text)
}

/// Parses a trajectory CSV; `path` names it in errors.
pub fn parse_trajectory(path: &Path, text: &str) -> anyhow::Result<Vec<TrajectorySegment>> {
    let p = path.display();
    // Flexible: the closing row may be written `300`, `300,` or `300,,,,`.
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header =
        reader.headers().with_context(|| format!("{p}:1: cannot read the header"))?.clone();
    if header.iter().collect::<Vec<_>>() != HEADER {
        bail!(
            "{p}:1: expected the header `{}`, found `{}`",
            HEADER.join(","),
            header.iter().collect::<Vec<_>>().join(",")
        );
    }
    let mut segments: Vec<TrajectorySegment> = vec![];
    let lines = crate::io::lines::LineIndex::new(text.as_bytes());
    for row in reader.records() {
        let row = row.with_context(|| format!("{p}: malformed CSV"))?;
        let line = lines.record_line(text.as_bytes(), row.position());
        if segments.last().is_some_and(|last| last.speed.is_none()) {
            bail!("{p}:{line}: a row after the closing row (empty speed); the closing row must be last");
        }
        let segment = parse_row(&row).map_err(|e| anyhow::anyhow!("{p}:{line}: {e}"))?;
        if let Some(last) = segments.last().filter(|last| segment.time < last.time) {
            bail!(
                "{p}:{line}: field `time`: segments must start in time order ({} after {})",
                segment.time,
                last.time
            );
        }
        segments.push(segment);
    }
    match segments.last() {
        None => bail!("{p}: no segments: expected at least one segment and the closing row"),
        Some(s) if s.speed.is_some() => {
            bail!("{p}: the last row must be the end time with an empty speed")
        }
        _ if segments.len() < 2 => {
            bail!("{p}: expected at least one segment before the closing row")
        }
        _ => Ok(segments),
    }
}

/// One field in both readings; `None` when empty.
fn parse_field(row: &csv::StringRecord, i: usize) -> anyhow::Result<Option<(f64, f32)>> {
    let text = row.get(i).unwrap_or("");
    if text.is_empty() {
        return Ok(None);
    }
    let w: f64 = text.parse().ok().filter(|x: &f64| x.is_finite()).with_context(|| {
        format!("field `{}`: expected a finite number, found `{text}`", HEADER[i])
    })?;
    let s: f32 = text.parse().expect("parses as f64");
    if !s.is_finite() {
        bail!("field `{}`: {text} is beyond the single-float range the LISP simulator reads (±3.4e38)", HEADER[i]);
    }
    Ok(Some((w, s)))
}

/// One row: a segment, or the closing row (the time alone).
fn parse_row(row: &csv::StringRecord) -> anyhow::Result<TrajectorySegment> {
    let closing = row.iter().skip(1).all(str::is_empty);
    if row.len() > 5 || (row.len() != 5 && (!closing || row.is_empty())) {
        bail!("expected 5 fields (or only the time on the closing row), found {}", row.len());
    }
    let (time, time_single) =
        parse_field(row, 0)?.context("field `time`: expected a number, found nothing")?;
    let speed = parse_field(row, 1)?;
    let rest = [parse_field(row, 2)?, parse_field(row, 3)?, parse_field(row, 4)?];
    if speed.is_some() {
        if let Some(k) = rest.iter().position(Option::is_none) {
            bail!(
                "field `{}`: expected a number (only the closing row may be empty)",
                HEADER[k + 2]
            );
        }
    } else if rest.iter().any(Option::is_some) {
        bail!("the closing row (empty speed) must leave heading_rate, depth and roll_rate empty");
    }
    if let Some((s, _)) = speed.filter(|s| s.0 < 0.0) {
        bail!("field `speed`: expected a speed ≥ 0, found {s}");
    }
    if time.abs() > MAX_MISSION_SECONDS {
        bail!("field `time`: {time} s is beyond the longest mission, {MAX_MISSION_SECONDS} s ({} records at 10 Hz)", MAX_MISSION_SECONDS as u64 * 10);
    }
    let [h, d, r] = rest.map(|v| v.unwrap_or((0.0, 0.0)));
    Ok(TrajectorySegment {
        time,
        speed: speed.map(|s| s.0),
        heading_rate: h.0,
        depth: d.0,
        roll_rate: r.0,
        single: Segment {
            time: time_single,
            speed: speed.map(|s| s.1),
            heading_rate: h.1,
            depth: d.1,
            roll_rate: r.1,
        },
    })
}

/// The longest mission a trajectory may describe, s: 10⁷ records at 10 Hz (about 2 GB of
/// records in memory), and well short of 2²¹ s, where the LISP's single-float clock stops
/// advancing (L2) and `sim-lisp` would never end.
pub const MAX_MISSION_SECONDS: f64 = 1_000_000.0;

/// Writes a trajectory CSV (used by tests and property strategies).
pub fn trajectory_csv(segments: &[TrajectorySegment]) -> String {
    let mut out = HEADER.join(",") + "\n";
    for s in segments {
        let f = |x: f64| crate::io::mission::shortest_f64(x, &mut String::new()).to_string();
        match s.speed {
            Some(speed) => {
                out += &format!(
                    "{},{},{},{},{}\n",
                    f(s.time),
                    f(speed),
                    f(s.heading_rate),
                    f(s.depth),
                    f(s.roll_rate)
                )
            }
            None => out += &format!("{},,,,\n", f(s.time)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> anyhow::Result<Vec<TrajectorySegment>> {
        parse_trajectory(Path::new("t.csv"), text)
    }

    #[test]
    fn thesis_trajectory_round_trips_through_csv() {
        let t = thesis_trajectory();
        assert_eq!(parse(&trajectory_csv(&t)).unwrap(), t);
        assert_eq!(t[1].single.heading_rate, 0.1f32);
        assert_eq!(t[1].heading_rate, 0.1f64);
    }

    #[test]
    fn bad_trajectories_are_explained() {
        let e = |t: &str| parse(t).unwrap_err().to_string();
        assert!(e("a,b\n").contains("expected the header"));
        assert!(e("time,speed,heading_rate,depth,roll_rate\n0,3,0,0,0\n")
            .contains("last row must be the end time"));
        assert!(e("time,speed,heading_rate,depth,roll_rate\n0,3,x,0,0\n10,,,,\n")
            .contains("t.csv:2: field `heading_rate`: expected a finite number, found `x`"));
        assert!(
            e("time,speed,heading_rate,depth,roll_rate\n5,3,0,0,0\n1,,,,\n").contains("time order")
        );
        assert!(e("time,speed,heading_rate,depth,roll_rate\n0,3,0,0,0\n1,,,,\n2,3,0,0,0\n")
            .contains("must be last"));
        assert!(e("time,speed,heading_rate,depth,roll_rate\n0,3,0,,0\n1,,,,\n")
            .contains("only the closing row"));
        assert!(
            e("time,speed,heading_rate,depth,roll_rate\n1,,,,\n").contains("at least one segment")
        );
        assert!(
            e("time,speed,heading_rate,depth,roll_rate\n0,-3,0,0,0\n1,,,,\n").contains("speed ≥ 0")
        );
        assert!(e("time,speed,heading_rate,depth,roll_rate\n0,3,0\n1,,,,\n")
            .contains("expected 5 fields"));
        // The closing row may carry the time alone.
        for closing in ["10", "10,", "10,,,,"] {
            let t =
                parse(&format!("time,speed,heading_rate,depth,roll_rate\n0,3,0,0,0\n{closing}\n"))
                    .unwrap();
            assert_eq!((t.len(), t[1].speed, t[1].time), (2, None, 10.0));
        }
    }
}
