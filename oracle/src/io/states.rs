//! State trajectories: the common output schema of every implementation (docs/DESIGN.md).

use std::io::{self, Write};
use std::path::Path;

use anyhow::{bail, Context};

/// The 15 value columns, in schema order; `step` follows them.
pub const COLUMNS: [&str; 15] = [
    "time",
    "north",
    "east",
    "depth",
    "roll",
    "pitch",
    "heading",
    "v_north",
    "v_east",
    "v_down",
    "current_north",
    "current_east",
    "bias_p",
    "bias_q",
    "bias_r",
];

/// Index of each column.
pub mod column {
    pub const TIME: usize = 0;
    pub const NORTH: usize = 1;
    pub const EAST: usize = 2;
    pub const DEPTH: usize = 3;
    pub const ROLL: usize = 4;
    pub const PITCH: usize = 5;
    pub const HEADING: usize = 6;
    pub const V_NORTH: usize = 7;
    pub const V_EAST: usize = 8;
    pub const V_DOWN: usize = 9;
    pub const CURRENT_NORTH: usize = 10;
    pub const CURRENT_EAST: usize = 11;
    pub const BIAS_P: usize = 12;
    pub const BIAS_Q: usize = 13;
    pub const BIAS_R: usize = 14;
}

/// A set of the schema's value columns: those an implementation keeps and must write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Columns(u16);

impl Columns {
    /// Every column of the schema (what the reference keeps).
    pub const ALL: Columns = Columns((1 << COLUMNS.len()) - 1);

    /// The set of these column indices.
    pub const fn of(columns: &[usize]) -> Columns {
        let mut bits = 0u16;
        let mut k = 0;
        while k < columns.len() {
            bits |= 1 << columns[k];
            k += 1;
        }
        Columns(bits)
    }

    pub fn contains(self, c: usize) -> bool {
        c < COLUMNS.len() && self.0 & (1 << c) != 0
    }

    /// The columns in both sets.
    pub fn and(self, other: Columns) -> Columns {
        Columns(self.0 & other.0)
    }

    /// The columns of this set not in `other`.
    pub fn without(self, other: Columns) -> Columns {
        Columns(self.0 & !other.0)
    }

    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The column names, in schema order.
    pub fn names(self) -> Vec<&'static str> {
        (0..COLUMNS.len()).filter(|&c| self.contains(c)).map(|c| COLUMNS[c]).collect()
    }

    /// The set of the named columns, or the first name that is not a column.
    pub fn parse<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<Columns, &'a str> {
        let mut bits = 0u16;
        for name in names {
            let c = COLUMNS.iter().position(|n| *n == name).ok_or(name)?;
            bits |= 1 << c;
        }
        Ok(Columns(bits))
    }
}

/// What the implementation did with a record (one vocabulary with the reference).
pub use sans_reference::StepKind;

/// The float type an implementation computes in; values are written in their own type's
/// shortest round-trip form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    Single,
    Double,
}

/// One row of the schema. A column the implementation does not have is `None` (written empty).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateRow {
    pub values: [Option<f64>; 15],
    pub step: StepKind,
}

impl StateRow {
    pub fn time(&self) -> f64 {
        self.values[column::TIME].expect("every row has a time")
    }
}

/// A run's rows.
#[derive(Debug, Clone, PartialEq)]
pub struct StateTrajectory {
    pub precision: Precision,
    pub rows: Vec<StateRow>,
}

/// Rows handed over at a time by a streaming run: small, so that the few blocks in flight
/// stay in memory the process has already touched (docs/performance.md: on the machine measured,
/// fresh memory costs about 1.4 ms a megabyte), and formatted on the writing thread, the
/// pipeline's third stage.
pub const ROWS_PER_BLOCK: usize = 1 << 10;

/// Rows of a whole trajectory formatted at a time by [`write_states`] (the memory bound of
/// [`write_blocks`]: two blocks' text), each block in parts on every core.
const WHOLE_BLOCK: usize = 1 << 12;

/// Blocks shorter than this are formatted on the writing thread: a thread costs more than it
/// saves there (and the fuzzers count an exited thread's registration as a leak).
const SMALL_BLOCK: usize = 4096;

/// Writes the schema as CSV, a block of rows at a time (see [`write_blocks`]).
pub fn write_states(trajectory: &StateTrajectory, out: &mut dyn Write) -> io::Result<()> {
    write_blocks(trajectory.rows.chunks(WHOLE_BLOCK).map(|rows| (trajectory.precision, rows)), out)
}

/// Writes the schema as CSV from blocks of rows as they come (a streaming run's, or a whole
/// trajectory's): each block is formatted on every core while the one before it is written,
/// in order; a small block (every block of a streaming run, [`ROWS_PER_BLOCK`]) where it is,
/// after the one before. The texts' buffers are used
/// again and again (a fresh one per part would make the kernel zero as much memory as the
/// whole file takes).
pub fn write_blocks<B: AsRef<[StateRow]> + Send + Sync>(
    blocks: impl IntoIterator<Item = (Precision, B)>,
    out: &mut dyn Write,
) -> io::Result<()> {
    writeln!(out, "{},step", COLUMNS.join(","))?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut spare: Vec<String> = vec![];
    std::thread::scope(|scope| {
        let mut pending: Vec<std::thread::ScopedJoinHandle<String>> = vec![];
        for (precision, block) in blocks {
            let length = block.as_ref().len();
            if length < SMALL_BLOCK {
                write_pending(std::mem::take(&mut pending), out, &mut spare)?;
                let mut text = spare.pop().unwrap_or_default();
                format_rows(block.as_ref(), precision, &mut text);
                out.write_all(text.as_bytes())?;
                spare.push(text);
                continue;
            }
            let block = std::sync::Arc::new(block);
            let part = length.div_ceil(threads);
            let formatting = (0..length)
                .step_by(part)
                .map(|start| {
                    let block = std::sync::Arc::clone(&block);
                    let mut text = spare.pop().unwrap_or_default();
                    scope.spawn(move || {
                        format_rows(
                            &block.as_ref().as_ref()[start..(start + part).min(length)],
                            precision,
                            &mut text,
                        );
                        text
                    })
                })
                .collect();
            write_pending(std::mem::replace(&mut pending, formatting), out, &mut spare)?;
        }
        write_pending(pending, out, &mut spare)
    })
}

/// Writes the texts being formatted, in order, as each is done, and keeps their buffers.
fn write_pending(
    pending: Vec<std::thread::ScopedJoinHandle<String>>,
    out: &mut dyn Write,
    spare: &mut Vec<String>,
) -> io::Result<()> {
    for formatting in pending {
        let text = formatting.join().expect("formatting does not panic");
        out.write_all(text.as_bytes())?;
        spare.push(text);
    }
    Ok(())
}

/// The CSV lines of `rows` in `text` (emptied first), each value in its own type's shortest
/// round-trip form.
fn format_rows(rows: &[StateRow], precision: Precision, text: &mut String) {
    text.clear();
    text.reserve(rows.len() * 256);
    for row in rows {
        for value in &row.values {
            match (*value, precision) {
                (Some(v), Precision::Single) => {
                    crate::io::mission::push_shortest_f32(v as f32, text)
                }
                (Some(v), Precision::Double) => crate::io::mission::push_shortest_f64(v, text),
                (None, _) => {}
            }
            text.push(',');
        }
        text.push_str(row.step.as_str());
        text.push('\n');
    }
}

/// The first non-finite value of `rows`: (row, column name, value).
pub fn first_non_finite(rows: &[StateRow]) -> Option<(usize, &'static str, f64)> {
    rows.iter().enumerate().find_map(|(k, row)| {
        row.values
            .iter()
            .enumerate()
            .find_map(|(c, v)| v.filter(|v| !v.is_finite()).map(|v| (k, COLUMNS[c], v)))
    })
}

/// Reads a state CSV written by [`write_states`] (for comparisons of saved runs).
pub fn read_states(path: &Path) -> anyhow::Result<Vec<StateRow>> {
    let text = crate::io::bounded::read_to_string(path, crate::io::bounded::LARGE)?;
    parse_states(path, &text)
}

/// Parses a state CSV; `path` names it in errors.
pub fn parse_states(path: &Path, text: &str) -> anyhow::Result<Vec<StateRow>> {
    let p = path.display();
    let mut lines = text.lines().enumerate();
    let expected = format!("{},step", COLUMNS.join(","));
    match lines.next() {
        Some((_, h)) if h == expected => {}
        Some((_, h)) => bail!("{p}:1: expected the header `{expected}`, found `{h}`"),
        None => bail!("{p}: empty state file"),
    }
    let mut rows = vec![];
    for (i, line) in lines {
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != 16 {
            bail!("{p}:{}: expected 16 fields, found {}", i + 1, fields.len());
        }
        let mut values = [None; 15];
        for (k, text) in fields[..15].iter().enumerate() {
            if !text.is_empty() {
                values[k] = Some(text.parse::<f64>().ok().with_context(|| {
                    format!(
                        "{p}:{}: field `{}`: expected a number, found `{text}`",
                        i + 1,
                        COLUMNS[k]
                    )
                })?);
            }
        }
        if values[0].is_none() {
            bail!("{p}:{}: field `time`: expected a number, found nothing", i + 1);
        }
        let step = StepKind::parse(fields[15]).with_context(|| {
            format!(
                "{p}:{}: field `step`: expected S, I, G, IG or E, found `{}`",
                i + 1,
                fields[15]
            )
        })?;
        rows.push(StateRow { values, step });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_step_kind_reads_back() {
        for kind in StepKind::ALL {
            assert_eq!(StepKind::parse(&kind.to_string()), Some(kind));
        }
        assert_eq!(StepKind::parse("X"), None);
    }

    /// Blocks long enough to be formatted in parts on every core, a short one after them:
    /// the text is the rows' lines in order, as one `format_rows` over all of them gives.
    #[test]
    fn long_trajectories_are_written_whole_and_in_order() {
        let row = |k: usize| {
            let mut values = [None; 15];
            values[column::TIME] = Some(k as f64 * 0.1);
            values[column::NORTH] = Some(k as f64 / 7.0);
            StateRow {
                values,
                step: if k.is_multiple_of(3) { StepKind::Reset } else { StepKind::Integrated },
            }
        };
        for precision in [Precision::Single, Precision::Double] {
            let rows: Vec<StateRow> = (0..2 * WHOLE_BLOCK + SMALL_BLOCK / 2 + 3).map(row).collect();
            let mut out = vec![];
            write_states(&StateTrajectory { precision, rows: rows.clone() }, &mut out).unwrap();
            let mut expected = format!("{},step\n", COLUMNS.join(","));
            let mut all = String::new();
            format_rows(&rows, precision, &mut all);
            expected.push_str(&all);
            assert_eq!(String::from_utf8(out).unwrap(), expected);
        }
    }

    #[test]
    fn states_round_trip_in_their_own_precision() {
        let mut values = [None; 15];
        values[0] = Some(0.1f32 as f64);
        values[1] = Some(-0.0);
        let single = StateTrajectory {
            precision: Precision::Single,
            rows: vec![StateRow { values, step: StepKind::IntegratedAndReset }],
        };
        let mut out = vec![];
        write_states(&single, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.ends_with("\n0.1,-0.0,,,,,,,,,,,,,,IG\n"), "{text}");
        let back = parse_states(Path::new("s.csv"), &text).unwrap();
        assert_eq!(back[0].values[0].map(|v| v as f32), Some(0.1f32));
        assert!(parse_states(Path::new("s.csv"), "x\n")
            .unwrap_err()
            .to_string()
            .contains("s.csv:1"));
        // And from a file, as `compare` reads saved runs.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.csv");
        std::fs::write(&path, &text).unwrap();
        assert_eq!(read_states(&path).unwrap(), back);
        assert!(read_states(&dir.path().join("none.csv"))
            .unwrap_err()
            .to_string()
            .contains("cannot read"));
    }
}
