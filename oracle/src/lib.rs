//! The SANS oracle: mission and trajectory I/O, the registry of implementations, the
//! generators, and the `sans` command line.

#![forbid(unsafe_code)]
#![warn(clippy::too_many_lines)]

pub mod cli;
pub mod implementations;
pub mod io;
pub mod judge;
pub mod recorded;
pub mod registry;
pub mod render;
pub mod robustness;
pub mod studies;
pub mod tolerance_class;

/// The layer rule (ARCHITECTURE.md), kept true over every `use` and path of the oracle's
/// sources: no module imports one of a higher layer, and no module imports itself around a
/// circle.
#[cfg(test)]
mod layers {
    use std::collections::{BTreeMap, BTreeSet};
    use std::path::Path;

    /// Each top-level unit's layer: formats and I/O lowest, the command line highest.
    fn layer(unit: &str) -> usize {
        match unit.split("::").next().unwrap_or("") {
            "io" => 0,
            "recorded" | "registry" | "implementations" | "tolerance_class" => 1,
            "judge" => 2,
            "studies" => 3,
            "render" => 4,
            "cli" | "robustness" => 5,
            _ => 6,
        }
    }

    /// Every source file's unit (`io::mission`, `implementations::lisp`) and its code with
    /// comments and the tests removed.
    fn units() -> BTreeMap<String, String> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut out = BTreeMap::new();
        let mut stack = vec![root.clone()];
        while let Some(dir) = stack.pop() {
            for entry in std::fs::read_dir(&dir).unwrap().flatten() {
                let path = entry.path();
                if path.is_dir() {
                    stack.push(path);
                    continue;
                }
                let rel = path.strip_prefix(&root).unwrap().with_extension("");
                let mut parts: Vec<String> =
                    rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
                if parts.last().is_some_and(|p| p == "mod") {
                    parts.pop();
                }
                let text = std::fs::read_to_string(&path).unwrap();
                let text = text.split("#[cfg(test)]").next().unwrap_or("");
                let code: String = text
                    .lines()
                    .filter(|l| !l.trim_start().starts_with("//"))
                    .collect::<Vec<_>>()
                    .join("\n");
                out.insert(parts.join("::"), code);
            }
        }
        out
    }

    /// The units `code` (of `unit`) names: `crate::a::b…` and `super::x`, each resolved to the
    /// longest unit it falls in.
    fn uses(unit: &str, code: &str, known: &BTreeSet<String>) -> BTreeSet<String> {
        let resolve = |path: &str| -> Option<String> {
            let parts: Vec<&str> = path.split("::").collect();
            (1..=parts.len()).rev().map(|n| parts[..n].join("::")).find(|p| known.contains(p))
        };
        let parent = unit.rsplit_once("::").map_or("", |p| p.0);
        let mut out = BTreeSet::new();
        for (prefix, base) in [("crate::", String::new()), ("super::", parent.to_string())] {
            for (at, _) in code.match_indices(prefix) {
                for rest in paths(&code[at + prefix.len()..]) {
                    let path = if base.is_empty() { rest } else { format!("{base}::{rest}") };
                    if let Some(u) = resolve(path.trim_end_matches(':')) {
                        if u != unit && !unit.starts_with(&format!("{u}::")) {
                            out.insert(u);
                        }
                    }
                }
            }
        }
        out
    }

    /// The paths at the start of `text`: one (`a::b::c`), or each of a group's
    /// (`a::{b, c::{d, self}}` gives `a::b`, `a::c::d`, `a::c`).
    fn paths(text: &str) -> Vec<String> {
        let head: String =
            text.chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':').collect();
        let Some(group) = text[head.len()..]
            .strip_prefix('{')
            .filter(|_| head.is_empty() || head.ends_with("::"))
        else {
            return vec![head];
        };
        let (mut depth, mut items, mut item) = (0, vec![], String::new());
        for c in group.chars() {
            match c {
                '}' if depth == 0 => break,
                ',' if depth == 0 => items.push(std::mem::take(&mut item)),
                _ => {
                    depth += i32::from(c == '{') - i32::from(c == '}');
                    item.push(c);
                }
            }
        }
        items.push(item);
        let head = head.trim_end_matches(':');
        items
            .iter()
            .flat_map(|item| paths(item.trim()))
            .map(|path| match path.as_str() {
                "self" | "" => head.to_string(),
                _ if head.is_empty() => path,
                _ => format!("{head}::{path}"),
            })
            .collect()
    }

    fn graph() -> BTreeMap<String, BTreeSet<String>> {
        let units = units();
        let known: BTreeSet<String> = units.keys().cloned().collect();
        units.iter().map(|(u, code)| (u.clone(), uses(u, code, &known))).collect()
    }

    #[test]
    fn no_module_imports_a_higher_layer() {
        let upward: Vec<String> = graph()
            .iter()
            .flat_map(|(u, vs)| {
                vs.iter().filter(|v| layer(v) > layer(u)).map(move |v| format!("{u} → {v}"))
            })
            .collect();
        assert!(upward.is_empty(), "imports of a higher layer:\n{}", upward.join("\n"));
    }

    #[test]
    fn no_module_imports_itself_around_a_circle() {
        let g = graph();
        let mut circles = vec![];
        for start in g.keys() {
            // Depth-first from each unit: a path back to it is a circle.
            let mut stack = vec![(start.clone(), vec![start.clone()])];
            let mut seen = BTreeSet::new();
            while let Some((at, path)) = stack.pop() {
                for next in g.get(&at).into_iter().flatten() {
                    if next == start {
                        circles.push(path.join(" → ") + " → " + start);
                    } else if seen.insert(next.clone()) {
                        stack.push((next.clone(), [path.clone(), vec![next.clone()]].concat()));
                    }
                }
            }
        }
        assert!(circles.is_empty(), "circles:\n{}", circles.join("\n"));
    }

    /// Every file under `root` with its text.
    fn source_files(root: &Path) -> Vec<(std::path::PathBuf, String)> {
        let mut out = vec![];
        let mut stack = vec![root.to_path_buf()];
        while let Some(dir) = stack.pop() {
            for path in std::fs::read_dir(&dir).unwrap().flatten().map(|e| e.path()) {
                if path.is_dir() {
                    stack.push(path);
                } else if let Ok(text) = std::fs::read_to_string(&path) {
                    out.push((path, text));
                }
            }
        }
        out
    }

    /// A file a reader can hold in mind: none of the oracle's over 800 lines (tests included).
    #[test]
    fn no_source_file_is_over_800_lines() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let long: Vec<String> = source_files(&root)
            .into_iter()
            .map(|(path, text)| (path, text.lines().count()))
            .filter(|(_, n)| *n > 800)
            .map(|(path, n)| format!("{}: {n} lines", path.display()))
            .collect();
        assert!(long.is_empty(), "{}", long.join("\n"));
    }

    /// The libraries build with `doctest = false` (the doc-test pass costs every `cargo test`
    /// a second and a half for no test): so no doc comment may hold a code block, which would
    /// then never run. The first example turns doc tests back on.
    #[test]
    fn no_doc_comment_holds_an_example_that_would_not_run() {
        let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut examples = vec![];
        for krate in ["../port", "../reference", "."] {
            let cargo = std::fs::read_to_string(manifest.join(krate).join("Cargo.toml")).unwrap();
            if !cargo.contains("doctest = false") {
                continue;
            }
            for (path, text) in source_files(&manifest.join(krate).join("src")) {
                for (k, line) in text.lines().enumerate() {
                    let doc = ["///", "//!"].iter().any(|d| line.trim_start().starts_with(d));
                    if doc && line.contains("```") {
                        examples.push(format!("{}:{}", path.display(), k + 1));
                    }
                }
            }
        }
        assert!(examples.is_empty(), "doc examples with doctest = false:\n{}", examples.join("\n"));
    }

    #[test]
    fn the_graph_sees_the_imports_it_judges() {
        let g = graph();
        assert!(
            g["judge::compare"].contains("io::mission")
                && g["cli::checking"].contains("judge::check"),
            "{:?}",
            g["judge::compare"]
        );
        assert!(
            g["recorded::nmea"].contains("recorded::column"),
            "super:: paths resolve: {:?}",
            g["recorded::nmea"]
        );
    }

    /// A group of paths is each of its paths, however nested.
    #[test]
    fn a_use_group_names_each_of_its_paths() {
        assert_eq!(paths("io::mission::read; x"), ["io::mission::read"]);
        assert_eq!(
            paths("judge::{check, compare::{self, Pair}, ladder};"),
            ["judge::check", "judge::compare", "judge::compare::Pair", "judge::ladder"]
        );
        assert_eq!(paths("{recorded, registry};"), ["recorded", "registry"].map(String::from));
    }
}
