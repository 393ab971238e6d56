//! `sans review`: each pending insta snapshot (`*.snap.new`, written by a `cargo test` whose
//! trajectory reports changed) drawn over its accepted `*.snap` — the track, the error against
//! the truth and each moved column's difference against time — with which columns moved, by
//! how much and from which sample, so that `cargo insta review`'s accept or reject is decided
//! by looking.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::render::plots::{draw, LineStyle, Plot, Series};
use crate::render::report::{escape, STYLE};
use crate::render::review_sizes;

/// A trajectory report snapshot: its description and its CSV rows (header first).
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub description: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

/// Reads a snapshot: insta's front matter between `---` lines, then the CSV body.
pub fn read_snapshot(path: &Path) -> anyhow::Result<Snapshot> {
    let (description, first_line, body) = crate::render::snapshot_file::front_matter(path)?;
    let mut reader =
        csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(body.as_bytes());
    let mut rows = vec![];
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(first_line, |p| first_line + p.line() - 1);
            anyhow::anyhow!(
                "{}:{line}: {e}: expected a trajectory report's CSV row",
                path.display()
            )
        })?;
        let line = record.position().map_or(first_line, |p| first_line + p.line() - 1);
        rows.push((line, record.iter().map(str::to_string).collect::<Vec<_>>()));
    }
    anyhow::ensure!(
        !rows.is_empty(),
        "{}:{first_line}: an empty body: expected a trajectory report's CSV",
        path.display()
    );
    let (_, header) = rows.remove(0);
    let time = header.iter().position(|h| h == "time");
    anyhow::ensure!(
        header.first().is_some_and(|h| h == "kind") && time.is_some(),
        "{}:{first_line}: header: expected a trajectory report's, `kind,time,…`",
        path.display()
    );
    for (line, row) in &rows {
        let t = time.and_then(|t| row.get(t)).map_or("", |t| t.as_str());
        anyhow::ensure!(
            row[0] != "sample" || t.parse::<f64>().is_ok(),
            "{}:{line}: field `time`: expected a number, found `{t}`",
            path.display()
        );
    }
    let rows = rows.into_iter().map(|(_, row)| row).collect();
    Ok(Snapshot { description, header, rows })
}

impl Snapshot {
    fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The `sample` rows: (time, the row).
    fn samples(&self) -> Vec<(f64, &[String])> {
        let (kind, time) = (self.column("kind"), self.column("time"));
        self.rows
            .iter()
            .filter(|r| kind.and_then(|k| r.get(k)).is_some_and(|k| k == "sample"))
            .filter_map(|r| Some((time.and_then(|t| r.get(t))?.parse().ok()?, r.as_slice())))
            .collect()
    }

    /// A column of the samples against time (numbers only).
    fn series(&self, name: &str) -> Vec<(f64, f64)> {
        let Some(c) = self.column(name) else { return vec![] };
        self.samples().into_iter().filter_map(|(t, r)| Some((t, r.get(c)?.parse().ok()?))).collect()
    }

    /// The track, east against north.
    fn track(&self) -> Vec<(f64, f64)> {
        self.series("north")
            .into_iter()
            .zip(self.series("east"))
            .map(|((_, n), (_, e))| (e, n))
            .collect()
    }

    /// The `summary` and `surfacing` rows as `label value` pairs.
    fn headline(&self) -> Vec<(String, String)> {
        self.rows
            .iter()
            .filter(|r| r.first().is_some_and(|k| k == "summary" || k == "surfacing"))
            .map(|r| {
                (
                    format!(
                        "{} {}{}",
                        r[0],
                        r.get(1).cloned().unwrap_or_default(),
                        r.get(2).cloned().unwrap_or_default()
                    ),
                    r.last().cloned().unwrap_or_default(),
                )
            })
            .collect()
    }
}

/// One column that moved between the accepted and the pending report.
#[derive(Debug, Clone, PartialEq)]
pub struct Moved {
    pub column: String,
    /// The largest |pending − accepted| over the samples (0 for a text column).
    pub largest: f64,
    /// The first sample time at which the column differs, with both values there.
    pub from_time: f64,
    pub accepted: String,
    pub pending: String,
}

/// The columns whose samples differ, matched by sample time, in the header's order; a sample
/// only one side has counts as a change of `time`.
pub fn moved(accepted: &Snapshot, pending: &Snapshot) -> Vec<Moved> {
    let (a, p) = (accepted.samples(), pending.samples());
    let mut out: Vec<Moved> = vec![];
    if a.len() != p.len() || a.iter().zip(&p).any(|(x, y)| x.0 != y.0) {
        let k = a.iter().zip(&p).position(|(x, y)| x.0 != y.0).unwrap_or(a.len().min(p.len()));
        let at = |s: &[(f64, &[String])]| {
            s.get(k).map(|r| format!("{}", r.0)).unwrap_or_else(|| "none".into())
        };
        out.push(Moved {
            column: "time".into(),
            largest: f64::NAN,
            from_time: a.get(k).or(p.get(k)).map_or(f64::NAN, |r| r.0),
            accepted: at(&a),
            pending: at(&p),
        });
    }
    for (c, name) in
        pending.header.iter().enumerate().filter(|(_, n)| !["kind", "time"].contains(&n.as_str()))
    {
        let Some(ca) = accepted.column(name) else { continue };
        let pairs: Vec<(f64, &str, &str)> = a
            .iter()
            .zip(&p)
            .filter(|(x, y)| x.0 == y.0)
            .map(|(x, y)| {
                (x.0, x.1.get(ca).map_or("", |s| s.as_str()), y.1.get(c).map_or("", |s| s.as_str()))
            })
            .collect();
        let Some(first) = pairs.iter().find(|(_, x, y)| x != y) else { continue };
        let largest = pairs
            .iter()
            .filter_map(|(_, x, y)| Some((x.parse::<f64>().ok()? - y.parse::<f64>().ok()?).abs()))
            .fold(0.0, f64::max);
        out.push(Moved {
            column: name.clone(),
            largest,
            from_time: first.0,
            accepted: first.1.to_string(),
            pending: first.2.to_string(),
        });
    }
    out
}

/// The pending snapshots under `dir` (sorted), each with its accepted file when there is one.
pub fn pending(dir: &Path) -> anyhow::Result<Vec<(PathBuf, Option<PathBuf>)>> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| anyhow::anyhow!("{}: {e}: expected the snapshots folder", dir.display()))?;
    let mut out: Vec<(PathBuf, Option<PathBuf>)> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(".snap.new"))
        .map(|p| (p.clone(), Some(p.with_extension("")).filter(|a| a.is_file())))
        .collect();
    out.sort();
    Ok(out)
}

/// Accepts (`accept`) or rejects every pending snapshot under `dir`, returning their names.
/// Accepting writes each `X.snap.new` as `X.snap` without its `assertion_line` (what `cargo
/// insta accept` persists), all of them or none, then removes the pending files; rejecting
/// removes the pending files.
pub fn decide(dir: &Path, accept: bool) -> anyhow::Result<Vec<String>> {
    let pending = pending(dir)?;
    if accept {
        let mut staged = crate::io::atomic::Staged::new();
        for (new, _) in &pending {
            let text = crate::io::bounded::read(new, crate::io::bounded::SMALL)?;
            let text = String::from_utf8(text).map_err(|e| {
                anyhow::anyhow!("{}: not UTF-8 ({e}): expected an insta snapshot", new.display())
            })?;
            staged.add_bytes(&new.with_extension(""), as_accepted(new, &text)?.as_bytes())?;
        }
        staged.commit()?;
    }
    for (new, _) in &pending {
        std::fs::remove_file(new)
            .map_err(|e| anyhow::anyhow!("cannot remove {}: {e}", new.display()))?;
    }
    Ok(pending.iter().map(|(new, _)| name_of(new)).collect())
}

/// A pending snapshot's name: its file name without `.snap.new`.
fn name_of(new: &Path) -> String {
    new.file_name().unwrap_or_default().to_string_lossy().trim_end_matches(".snap.new").to_string()
}

/// A pending snapshot's text as the accepted file holds it: the front matter without its
/// `assertion_line` (insta's `trim_for_persistence`), the body as it is.
fn as_accepted(path: &Path, text: &str) -> anyhow::Result<String> {
    let Some((front, body)) = text.strip_prefix("---\n").and_then(|t| t.split_once("\n---\n"))
    else {
        anyhow::bail!(
            "{}:1: no front matter between `---` lines: expected an insta snapshot",
            path.display()
        );
    };
    let front: Vec<&str> = front.lines().filter(|l| !l.starts_with("assertion_line:")).collect();
    Ok(format!("---\n{}\n---\n{body}", front.join("\n")))
}

/// What `review` found for one pending snapshot.
pub struct Reviewed {
    pub name: String,
    pub description: String,
    pub changes: Changes,
}

/// What changed in a pending snapshot.
pub enum Changes {
    /// A new snapshot: no accepted one.
    New,
    /// A trajectory report's columns that moved.
    Moved(Vec<Moved>),
    /// A tolerance-size report's tolerances that changed.
    Resized(Vec<crate::render::review_sizes::Resized>),
}

/// Reviews every pending snapshot under `dir`, writing `index.html` and the plots into `out`
/// (a fresh folder swapped in as a whole).
pub fn review(dir: &Path, out: &Path) -> anyhow::Result<Vec<Reviewed>> {
    let staging =
        crate::io::atomic::StagedDir::new(out, crate::io::atomic::Replaces::Made("review"))?;
    let mut reviewed = vec![];
    let mut html = format!("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>sans review</title><style>{STYLE}</style></head><body>\n<h1>Pending snapshots</h1>\n<p>Each pending report (<code>.snap.new</code>) under <code>{}</code> drawn over its accepted one (accepted solid, pending dashed), and each pending tolerance-size report beside its accepted one. Accept or reject them all with <code>sans review --accept</code> or <code>--reject</code>, or one by one with <code>cargo insta review</code>.</p>\n", escape(&dir.display().to_string()));
    for (k, (new, old)) in pending(dir)?.into_iter().enumerate() {
        let name = name_of(&new);
        let (description, changes) = if name.contains(review_sizes::MARK) {
            let p = review_sizes::read_sizes(&new)?;
            let a = old.as_deref().map(review_sizes::read_sizes).transpose()?;
            html += &review_sizes::section(&name, a.as_ref(), &p);
            let changes =
                a.map_or(Changes::New, |a| Changes::Resized(review_sizes::resized(&a, &p)));
            (p.description, changes)
        } else {
            let p = read_snapshot(&new)?;
            let a = old.as_deref().map(read_snapshot).transpose()?;
            html += &section(k, &name, a.as_ref(), &p, staging.path())?;
            (p.description.clone(), a.map_or(Changes::New, |a| Changes::Moved(moved(&a, &p))))
        };
        reviewed.push(Reviewed { name, description, changes });
    }
    if reviewed.is_empty() {
        html += "<p>No pending snapshot: every report matches its accepted one.</p>\n";
    }
    crate::io::atomic::write_bytes(
        &staging.path().join("index.html"),
        (html + "</body></html>\n").as_bytes(),
    )?;
    staging.commit()?;
    Ok(reviewed)
}

/// One snapshot's section: what moved, the headline rows side by side, and its plots.
fn section(
    k: usize,
    name: &str,
    accepted: Option<&Snapshot>,
    pending: &Snapshot,
    dir: &Path,
) -> anyhow::Result<String> {
    let mut s = format!("<h2>{}</h2>\n<p>{}</p>\n", escape(name), escape(&pending.description));
    let Some(a) = accepted else {
        s += "<p><b>New snapshot</b>: there is no accepted one to compare with; what it pins is drawn on its own, to be accepted only if it is what the filter should do.</p>\n";
        return Ok(s + &alone(k, name, pending, dir)?);
    };
    let moved = moved(a, pending);
    s += &tables(a, pending, &moved);
    let file = |kind: &str| format!("{k:03}-{kind}.svg");
    let [track, error, difference] = plots(name, a, pending, &moved);
    for (kind, plot, caption) in [
        ("track", &track, "The track, north against east: accepted solid, pending dashed; square the start, arrows the direction."),
        ("error", &error, "The error against the truth over time: where the pending line leaves the accepted one, the filter's accuracy changed."),
        ("difference", &difference, "Each moved column's |pending − accepted| against time, log scale (zeros are not drawn): the first point is where it started to move."),
    ] {
        draw(&dir.join(file(kind)), plot)?;
        let svg = std::fs::read_to_string(dir.join(file(kind)))?;
        let _ = writeln!(s, "<figure>{}<figcaption>{caption} <small>({})</small></figcaption></figure>", crate::render::report::inline_svg(&svg), file(kind));
    }
    Ok(s)
}

/// A new snapshot on its own: its summary and surfacing rows, its track and its error
/// against the truth.
fn alone(k: usize, name: &str, pending: &Snapshot, dir: &Path) -> anyhow::Result<String> {
    let mut s = "<table><tr><th>row</th><th>pending</th></tr>\n".to_string();
    for (label, value) in pending.headline() {
        let _ =
            writeln!(s, "<tr><td class=l>{}</td><td>{}</td></tr>", escape(&label), escape(&value));
    }
    s += "</table>\n";
    let one = |title: String, x: &'static str, y: &'static str, points: Vec<(f64, f64)>| {
        Plot::new(title, x, y, vec![(Series { name: "pending", points }, LineStyle::Solid)])
    };
    let track = Plot {
        equal_axes: true,
        start_and_direction: true,
        ..one(format!("{name}: track"), "east (ft)", "north (ft)", pending.track())
    };
    let error = one(
        format!("{name}: error against the truth"),
        "time (s)",
        "error (ft)",
        pending.series("error"),
    );
    for (kind, plot, caption) in [
        ("track", &track, "The track, north against east; square the start, arrows the direction."),
        ("error", &error, "The error against the truth over time."),
    ] {
        let file = format!("{k:03}-{kind}.svg");
        draw(&dir.join(&file), plot)?;
        let svg = std::fs::read_to_string(dir.join(&file))?;
        let _ = writeln!(
            s,
            "<figure>{}<figcaption>{caption} <small>({file})</small></figcaption></figure>",
            crate::render::report::inline_svg(&svg)
        );
    }
    Ok(s)
}

/// The moved columns (largest |Δ|, from when) and the headline rows, accepted beside pending.
fn tables(a: &Snapshot, pending: &Snapshot, moved: &[Moved]) -> String {
    let mut s = String::new();
    s += "<table><tr><th>column</th><th>largest |Δ|</th><th>first moved at t (s)</th><th>accepted there</th><th>pending there</th></tr>\n";
    for m in moved {
        let _ = writeln!(
            s,
            "<tr><td class=l>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&m.column),
            if m.largest.is_nan() { "—".into() } else { format!("{:.4}", m.largest) },
            m.from_time,
            escape(&m.accepted),
            escape(&m.pending)
        );
    }
    s += "</table>\n<table><tr><th>row</th><th>accepted</th><th>pending</th></tr>\n";
    for ((label, x), (_, y)) in a.headline().iter().zip(pending.headline()) {
        let _ = writeln!(
            s,
            "<tr><td class=l>{}</td><td>{}</td><td{}>{}</td></tr>",
            escape(label),
            escape(x),
            if *x != y { " class=fail" } else { "" },
            escape(&y)
        );
    }
    s += "</table>\n";
    s
}

/// The track, the error against the truth and each moved column's difference, accepted
/// against pending.
fn plots<'a>(name: &str, a: &Snapshot, pending: &Snapshot, moved: &'a [Moved]) -> [Plot<'a>; 3] {
    let twin = |title: String,
                x: &'static str,
                y: &'static str,
                a: Vec<(f64, f64)>,
                p: Vec<(f64, f64)>| {
        Plot::new(
            title,
            x,
            y,
            vec![
                (Series { name: "accepted", points: a }, LineStyle::Solid),
                (Series { name: "pending", points: p }, LineStyle::Dashed),
            ],
        )
    };
    let track = Plot {
        equal_axes: true,
        start_and_direction: true,
        ..twin(format!("{name}: track"), "east (ft)", "north (ft)", a.track(), pending.track())
    };
    let error = twin(
        format!("{name}: error against the truth"),
        "time (s)",
        "error (ft)",
        a.series("error"),
        pending.series("error"),
    );
    let differences: Vec<(&str, Vec<(f64, f64)>)> = moved
        .iter()
        .filter(|m| !m.largest.is_nan() && m.largest > 0.0)
        .map(|m| {
            (
                m.column.as_str(),
                a.series(&m.column)
                    .iter()
                    .zip(pending.series(&m.column))
                    .map(|(x, y)| (x.0, (y.1 - x.1).abs()))
                    .collect(),
            )
        })
        .collect();
    let lines = differences
        .into_iter()
        .map(|(c, d)| (Series { name: c, points: d }, LineStyle::Solid))
        .collect();
    let difference = Plot {
        log_y: true,
        ..Plot::new(
            format!("{name}: |pending − accepted| of each moved column"),
            "time (s)",
            "|difference| (column's unit, log scale)",
            lines,
        )
    };
    [track, error, difference]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snapshot(body: &str) -> Snapshot {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.snap");
        std::fs::write(
            &path,
            format!(
                "---\nsource: tests/it/snapshots.rs\ndescription: \"fx · lisp-new\"\n---\n{body}"
            ),
        )
        .unwrap();
        read_snapshot(&path).unwrap()
    }

    const BODY: &str = "kind,time,step,north,east,error\nsummary,,rms,,,1.00\nsample,0.0,S,0.00,0.00,0.00\nsample,10.0,G,10.00,5.00,0.50\nsample,20.0,I,20.00,10.00,1.00\n";

    #[test]
    fn a_snapshot_reads_as_its_description_header_and_rows() {
        let s = snapshot(BODY);
        assert_eq!(s.description, "fx · lisp-new");
        assert_eq!(s.header, ["kind", "time", "step", "north", "east", "error"]);
        assert_eq!(s.track(), [(0.0, 0.0), (5.0, 10.0), (10.0, 20.0)]);
        assert_eq!(s.headline(), [("summary rms".to_string(), "1.00".to_string())]);
    }

    #[test]
    fn moved_columns_by_hand() {
        let a = snapshot(BODY);
        assert!(moved(&a, &a).is_empty());
        let p = snapshot(&BODY.replace("sample,20.0,I,20.00", "sample,20.0,G,23.50"));
        let m = moved(&a, &p);
        assert_eq!(m.len(), 2, "{m:?}");
        assert_eq!(
            (m[0].column.as_str(), m[0].from_time, m[0].accepted.as_str(), m[0].pending.as_str()),
            ("step", 20.0, "I", "G")
        );
        assert_eq!((m[1].column.as_str(), m[1].largest, m[1].from_time), ("north", 3.5, 20.0));
        let shorter = snapshot(BODY.trim_end().rsplit_once('\n').unwrap().0);
        assert_eq!(moved(&a, &shorter)[0].column, "time", "a sample lost");
    }

    #[test]
    fn a_file_that_is_not_a_snapshot_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.snap.new");
        std::fs::write(&path, "kind,time\n").unwrap();
        let e = read_snapshot(&path).unwrap_err().to_string();
        assert!(e.contains("x.snap.new:1: no front matter"), "{e}");
        // A bad body row is named by its line in the file: two `---` lines, one of front
        // matter, the header, a good row, then the bad one.
        std::fs::write(&path, "---\ndescription: x\n---\nkind,time\nsample,0.0\nsample,ten\n")
            .unwrap();
        let e = read_snapshot(&path).unwrap_err().to_string();
        assert!(e.contains("x.snap.new:6: field `time`: expected a number, found `ten`"), "{e}");
        std::fs::write(&path, "---\ndescription: x\n---\nnorth,east\n").unwrap();
        assert!(read_snapshot(&path).unwrap_err().to_string().contains("x.snap.new:4: header"));
        std::fs::write(&path, "---\ndescription: x\n---\n").unwrap();
        assert!(read_snapshot(&path)
            .unwrap_err()
            .to_string()
            .contains("x.snap.new:4: an empty body"));
    }
}
