//! `sans review` of a pending tolerance-size snapshot (`tolerance_sizes@FIXTURE`, written by
//! `tests/it/snapshots.rs`): each must-agree pair's largest tolerance of each column, under a
//! fixture's defaults and gain sets. What changed is said line by line, with the ratio, so
//! that a tolerance widened by a change is accepted only by someone who saw by how much.

use std::fmt::Write as _;
use std::path::Path;

use crate::render::report::escape;

/// The file-name mark of a tolerance-size snapshot.
pub const MARK: &str = "__tolerance_sizes@";

/// A tolerance-size snapshot: its description and, per line, its label (`SET · A vs B`)
/// with each column's largest tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct Sizes {
    pub description: String,
    pub lines: Vec<(String, Vec<(String, f64)>)>,
}

/// Reads a tolerance-size snapshot: insta's front matter, a title line, then lines
/// `LABEL: column value, column value, …`.
pub fn read_sizes(path: &Path) -> anyhow::Result<Sizes> {
    let (description, first_line, body) = crate::render::snapshot_file::front_matter(path)?;
    let mut lines = vec![];
    for (k, line) in body.lines().enumerate().skip(1).filter(|(_, l)| !l.is_empty()) {
        let at = first_line + k as u64;
        let bad = |what: &str| {
            anyhow::anyhow!(
                "{}:{at}: {what}: expected `SET · A vs B: column value, …` (a tolerance-size line)",
                path.display()
            )
        };
        let (label, sizes) = line.rsplit_once(": ").ok_or_else(|| bad("no `: `"))?;
        let mut columns = vec![];
        for item in sizes.split(", ") {
            let (column, value) = item.split_once(' ').ok_or_else(|| bad(item))?;
            let value: f64 = value.parse().map_err(|_| bad(&format!("field `{column}`")))?;
            columns.push((column.to_string(), value));
        }
        lines.push((label.to_string(), columns));
    }
    Ok(Sizes { description, lines })
}

/// One tolerance that changed between the accepted and the pending snapshot (`None` where a
/// side does not have it).
#[derive(Debug, Clone, PartialEq)]
pub struct Resized {
    pub label: String,
    pub column: String,
    pub accepted: Option<f64>,
    pub pending: Option<f64>,
}

impl Resized {
    /// pending / accepted, when both are there.
    pub fn ratio(&self) -> Option<f64> {
        Some(self.pending? / self.accepted?)
    }

    /// `LABEL COLUMN ×R (A → P)`, as `review` prints it.
    pub fn said(&self) -> String {
        let value = |v: Option<f64>| v.map_or("none".to_string(), |v| format!("{v:.1e}"));
        let ratio = self.ratio().map_or(String::new(), |r| format!(" ×{r:.2}"));
        let (a, p) = (value(self.accepted), value(self.pending));
        format!("{} {}{ratio} ({a} → {p})", self.label, self.column)
    }
}

/// Every tolerance that differs, in the pending snapshot's order, then those only the
/// accepted one has.
pub fn resized(accepted: &Sizes, pending: &Sizes) -> Vec<Resized> {
    let find = |s: &Sizes, label: &str, column: &str| {
        let line = s.lines.iter().find(|(l, _)| l == label)?;
        line.1.iter().find(|(c, _)| c == column).map(|(_, v)| *v)
    };
    let mut out = vec![];
    for (label, columns) in &pending.lines {
        for (column, value) in columns {
            let before = find(accepted, label, column);
            if before != Some(*value) {
                let (label, column) = (label.clone(), column.clone());
                out.push(Resized { label, column, accepted: before, pending: Some(*value) });
            }
        }
    }
    for (label, columns) in &accepted.lines {
        for (column, value) in columns {
            if find(pending, label, column).is_none() {
                let (label, column) = (label.clone(), column.clone());
                out.push(Resized { label, column, accepted: Some(*value), pending: None });
            }
        }
    }
    out
}

/// The section of the review page: every changed tolerance, widened ones marked.
pub fn section(name: &str, accepted: Option<&Sizes>, pending: &Sizes) -> String {
    let mut s = format!("<h2>{}</h2>\n<p>{}</p>\n", escape(name), escape(&pending.description));
    let Some(a) = accepted else {
        return s + "<p><b>New snapshot</b>: there is no accepted one to compare with.</p>\n";
    };
    let changes = resized(a, pending);
    if changes.is_empty() {
        return s + "<p>No tolerance changed (only the header differs).</p>\n";
    }
    s += "<p>Each tolerance that changed, accepted beside pending: a ratio above 1 is a wider tolerance (a weaker gate); accept it only if the change explains it.</p>\n";
    s += "<table><tr><th>gain set · pair</th><th>column</th><th>accepted</th><th>pending</th><th>pending / accepted</th></tr>\n";
    for r in &changes {
        let value = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.1e}"));
        let wider = r.ratio().is_none_or(|q| q > 1.0);
        let _ = writeln!(
            s,
            "<tr><td class=l>{}</td><td class=l>{}</td><td>{}</td><td{}>{}</td><td>{}</td></tr>",
            escape(&r.label),
            escape(&r.column),
            value(r.accepted),
            if wider { " class=fail" } else { "" },
            value(r.pending),
            r.ratio().map_or("—".to_string(), |q| format!("{q:.2}")),
        );
    }
    s + "</table>\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sizes(body: &str) -> Sizes {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.snap");
        std::fs::write(&path, format!("---\ndescription: fx · tolerance sizes\n---\n{body}"))
            .unwrap();
        read_sizes(&path).unwrap()
    }

    const BODY: &str =
        "fx: title\ndefaults · a vs b: north 2.8e-2, east 1.0e-3\nA-1 · a vs b: north 4.0e-2\n";

    #[test]
    fn a_sizes_snapshot_reads_by_line_and_column() {
        let s = sizes(BODY);
        assert_eq!(s.description, "fx · tolerance sizes");
        assert_eq!(s.lines.len(), 2);
        assert_eq!(s.lines[0].0, "defaults · a vs b");
        assert_eq!(s.lines[0].1, [("north".to_string(), 2.8e-2), ("east".to_string(), 1e-3)]);
    }

    #[test]
    fn what_changed_by_hand() {
        let a = sizes(BODY);
        assert!(resized(&a, &a).is_empty());
        let p = sizes(&BODY.replace("north 2.8e-2", "north 5.6e-2").replace(", east 1.0e-3", ""));
        let r = resized(&a, &p);
        assert_eq!(r.len(), 2, "{r:?}");
        assert_eq!(r[0].said(), "defaults · a vs b north ×2.00 (2.8e-2 → 5.6e-2)");
        assert_eq!(r[1].said(), "defaults · a vs b east (1.0e-3 → none)");
        let page = section("fx", Some(&a), &p);
        assert!(page.contains("<td class=fail>5.6e-2</td><td>2.00</td>"), "{page}");
        let narrower = sizes(&BODY.replace("4.0e-2", "2.0e-2"));
        let page = section("fx", Some(&a), &narrower);
        assert!(page.contains("<td>2.0e-2</td><td>0.50</td>"), "{page}");
    }

    #[test]
    fn a_bad_line_is_named_by_its_line_in_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.snap.new");
        std::fs::write(&path, "---\ndescription: x\n---\ntitle\nd · a vs b: north wide\n").unwrap();
        let e = read_sizes(&path).unwrap_err().to_string();
        assert!(e.contains("x.snap.new:5: field `north`: expected `SET · A vs B"), "{e}");
    }
}
