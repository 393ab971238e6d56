//! Golden snapshots: for every fixture and every implementation, and for each of a fixture's
//! named gain sets its implementations, a compact report (every 100th state, a summary and
//! the error at each surfacing) for review with `cargo insta
//! review`. A new fixture under `fixtures/` gets its snapshots without new code; a fixture
//! whose mission repeats an earlier one's gets none (they would be the same).

use crate::common;

use common::{report, run, snapshot_ids};
use sans_oracle::io::manifest::Manifest;
use sans_oracle::io::mission::read_mission;

#[test]
fn trajectory_reports() {
    insta::glob!("../../fixtures", "**/fixture.toml", |path| {
        let manifest = Manifest::read(path).unwrap();
        let mission = read_mission(&manifest.mission_path(path).unwrap()).unwrap();
        if let Some(first) = common::repeats_an_earlier_mission(path, &mission) {
            eprintln!(
                "{}: the same mission as {first}, whose snapshots cover it",
                manifest.name
            );
            return;
        }
        let truth = sans_oracle::io::truth::Truth::of_fixture(path, &manifest, &mission).unwrap();
        for id in snapshot_ids() {
            let rows = report(&run(id, &mission, ""), &mission, &truth);
            insta::with_settings!({ snapshot_suffix => format!("{}.{}", manifest.name, id.replace(':', "-")), description => format!("{} · {id}", manifest.name), omit_expression => true }, {
                insta::assert_csv_snapshot!(rows);
            });
        }
        // Each named gain set (an Appendix A figure) pins its implementations under its gains.
        for set in &manifest.gains {
            for id in sans_oracle::registry::snapshot_ids(set) {
                let rows = report(&run(id, &mission, &set.text()), &mission, &truth);
                let description = format!(
                    "{} · {id} · {} ({}): {}",
                    manifest.name,
                    set.name,
                    set.text(),
                    set.caption
                );
                insta::with_settings!({ snapshot_suffix => format!("{}.{}.{id}", manifest.name, set.name), description => description, omit_expression => true }, {
                    insta::assert_csv_snapshot!(rows);
                });
            }
        }
    });
}

/// The size of every must-agree pair's tolerance, pinned for review like a trajectory: for
/// each fixture, under its defaults and each gain set, each pair's largest tolerance of each
/// column it compares (the vertical ones included) over the mission (as `compare` derives it, its shadow included), at two significant
/// digits — so a change that widens (or narrows) a tolerance by a tenth or more fails the
/// gate until its snapshot is reviewed and accepted.
#[test]
fn tolerance_sizes() {
    use sans_oracle::io::gains::GainOverrides;
    use sans_oracle::io::states::COLUMNS;
    use sans_oracle::judge::compare::RowTolerances;
    use sans_oracle::judge::shadow::Shadow;
    insta::glob!("../../fixtures", "**/fixture.toml", |path| {
        let manifest = Manifest::read(path).unwrap();
        let mission = read_mission(&manifest.mission_path(path).unwrap()).unwrap();
        if common::repeats_an_earlier_mission(path, &mission).is_some() {
            return;
        }
        let mut text = format!(
            "{}: each must-agree pair's largest tolerance of each column over the mission (2 significant digits)\n",
            manifest.name
        );
        let sets = std::iter::once(("defaults".to_string(), String::new()))
            .chain(manifest.gains.iter().map(|g| (g.name.clone(), g.text())));
        for (name, gains) in sets {
            let overrides = GainOverrides::parse(&gains).unwrap();
            for (port, reference, class) in sans_oracle::registry::must_agree_pairs() {
                let a = run(port, &mission, &gains);
                let shadow = Shadow::of_pair(port, reference, class, &overrides, &mission);
                let t = RowTolerances::of(
                    (port, &a),
                    reference,
                    class,
                    &overrides,
                    &mission,
                    shadow.as_ref(),
                );
                let compared = sans_oracle::registry::required_columns(port, reference);
                let sizes: Vec<String> = (t.largest_by_column().iter().enumerate())
                    .filter(|(c, _)| compared.contains(*c))
                    .filter_map(|(c, v)| v.map(|v| format!("{} {v:.1e}", COLUMNS[c])))
                    .collect();
                text += &format!("{name} · {port} vs {reference}: {}\n", sizes.join(", "));
            }
        }
        insta::with_settings!({ snapshot_suffix => manifest.name.clone(), description => format!("{} · tolerance sizes", manifest.name), omit_expression => true }, {
            insta::assert_snapshot!(text);
        });
    });
}

/// `sans review` of the pending snapshots in `snaps`, its page into `out`.
fn review(snaps: &std::path::Path, out: &std::path::Path) -> std::process::Output {
    let (snaps, out) = (snaps.to_str().unwrap(), out.to_str().unwrap());
    common::sans()
        .args(["review", "--snapshots", snaps, "--out", out])
        .output()
        .unwrap()
}

/// The accepted snapshots of one test (`trajectory_reports`, `tolerance_sizes`), each with its
/// text.
fn accepted_snapshots(test: &str) -> Vec<(std::path::PathBuf, String)> {
    let mark = format!("__{test}@");
    let mut found: Vec<_> = std::fs::read_dir(common::root().join("tests/it/snapshots"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "snap"))
        .filter(|p| p.file_name().unwrap().to_string_lossy().contains(&mark))
        .map(|p| (p.clone(), std::fs::read_to_string(&p).unwrap()))
        .collect();
    found.sort();
    found
}

/// `sans review` draws a pending snapshot over its accepted one and names what moved: the
/// accepted trajectory report with the most samples (found, whatever fixtures there are), and
/// a pending copy whose north moves by 5 ft from its middle sample on.
#[test]
fn sans_review_says_what_moved_in_a_pending_snapshot() {
    let samples_of = |text: &str| text.lines().filter(|l| l.starts_with("sample,")).count();
    let (accepted, text) = accepted_snapshots("trajectory_reports")
        .into_iter()
        .max_by_key(|(_, text)| samples_of(text))
        .expect("an accepted trajectory report");
    let half = samples_of(&text) / 2;
    assert!(half > 0, "{}: a report with samples", accepted.display());
    let (front, body) = text.split_at(text.match_indices("---\n").nth(1).unwrap().0 + 4);
    let header: Vec<&str> = body.lines().next().unwrap().split(',').collect();
    let (north, time) = (
        header.iter().position(|h| *h == "north").unwrap(),
        header.iter().position(|h| *h == "time").unwrap(),
    );
    let mut samples = 0;
    let mut from = None;
    let moved: Vec<String> = body
        .lines()
        .map(|line| {
            let mut cells: Vec<String> = line.split(',').map(String::from).collect();
            if cells[0] == "sample" {
                samples += 1;
                if samples > half {
                    from.get_or_insert(cells[time].clone());
                    cells[north] = format!("{:.2}", cells[north].parse::<f64>().unwrap() + 5.0);
                }
            }
            cells.join(",")
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let snaps = dir.path().join("snapshots");
    std::fs::create_dir(&snaps).unwrap();
    let name = accepted.file_name().unwrap().to_string_lossy().to_string();
    std::fs::copy(&accepted, snaps.join(&name)).unwrap();
    std::fs::write(
        snaps.join(format!("{name}.new")),
        format!("{front}{}\n", moved.join("\n")),
    )
    .unwrap();
    let out = dir.path().join("review");
    let review = || review(&snaps, &out);
    let o = review();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    let from: f64 = from.unwrap().parse().unwrap();
    let expected = format!(
        "{}: north by up to 5.0000 from t = {from} s",
        name.trim_end_matches(".snap")
    );
    assert!(
        stdout.starts_with(&expected) && stdout.lines().count() == 1,
        "{stdout}\nexpected {expected}"
    );
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        page.contains("<td class=l>north</td><td>5.0000</td>") && page.matches("<svg").count() == 3,
        "the table and three plots"
    );
    // A pending file that is not a report: exit 2 naming its line and field, the last page
    // kept byte for byte.
    let page_before = std::fs::read(out.join("index.html")).unwrap();
    let bad = snaps.join(format!("{name}.new"));
    std::fs::write(&bad, format!("{front}kind,time,north\nsample,zero,1.0\n")).unwrap();
    let o = review();
    let stderr = String::from_utf8_lossy(&o.stderr);
    let line = front.lines().count() + 2;
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "{}:{line}: field `time`: expected a number, found `zero`",
            bad.display()
        )),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(out.join("index.html")).unwrap(),
        page_before,
        "the last page is kept"
    );
    // Nothing pending: the page says so; a folder that is not there is refused.
    std::fs::remove_file(snaps.join(format!("{name}.new"))).unwrap();
    let o = review();
    assert_eq!((o.status.code(), o.stdout.is_empty()), (Some(0), true));
    assert!(std::fs::read_to_string(out.join("index.html"))
        .unwrap()
        .contains("No pending snapshot"));
    let o = common::sans()
        .args([
            "review",
            "--snapshots",
            dir.path().join("none").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A pending value no drawing can hold — beyond 9e307, the most negative double, a subnormal —
/// is left out of the plots and said, never hung on (issue 45: `review` hung on a value of
/// about 9e307 or more). Run with a limit, so a hang fails the test instead of holding it.
#[test]
fn sans_review_ends_on_values_no_plot_can_hold() {
    let (accepted, text) = accepted_snapshots("trajectory_reports")
        .into_iter()
        .max_by_key(|(_, text)| text.lines().filter(|l| l.starts_with("sample,")).count())
        .expect("an accepted trajectory report");
    let (front, body) = text.split_at(text.match_indices("---\n").nth(1).unwrap().0 + 4);
    let north = body
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|h| h == "north")
        .unwrap();
    let mut extremes = ["9.5e307", "-1.7976931348623157e308", "4e-320"].into_iter();
    let pending: Vec<String> = body
        .lines()
        .map(|line| {
            let mut cells: Vec<String> = line.split(',').map(String::from).collect();
            if cells[0] == "sample" {
                if let Some(value) = extremes.next() {
                    cells[north] = value.into();
                }
            }
            cells.join(",")
        })
        .collect();
    assert!(
        extremes.next().is_none(),
        "{}: three samples",
        accepted.display()
    );
    let dir = tempfile::tempdir().unwrap();
    let snaps = dir.path().join("snapshots");
    std::fs::create_dir(&snaps).unwrap();
    let name = accepted.file_name().unwrap().to_string_lossy().to_string();
    std::fs::copy(&accepted, snaps.join(&name)).unwrap();
    let body = format!("{front}{}\n", pending.join("\n"));
    std::fs::write(snaps.join(format!("{name}.new")), body).unwrap();
    let out = dir.path().join("review");
    let mut child = common::sans()
        .args([
            "review",
            "--snapshots",
            snaps.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if started.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("review of a pending 9.5e307 did not end within 60 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert_eq!(status.code(), Some(0));
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(
        page.contains("points beyond ±1e100"),
        "the page says what it left out"
    );
}

/// `sans review` says which tolerance a pending tolerance-size snapshot changed and by what
/// ratio: every accepted one, each with a pending copy whose first value is doubled.
#[test]
fn sans_review_says_which_tolerance_widened() {
    let accepted = accepted_snapshots("tolerance_sizes");
    assert!(!accepted.is_empty(), "the tolerance sizes are pinned");
    let dir = tempfile::tempdir().unwrap();
    let snaps = dir.path().join("snapshots");
    std::fs::create_dir(&snaps).unwrap();
    let mut expected = vec![];
    for (path, text) in &accepted {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        std::fs::write(snaps.join(&name), text).unwrap();
        let (front, body) = text.split_at(text.match_indices("---\n").nth(1).unwrap().0 + 4);
        let line = body.lines().nth(1).expect("a pair's line");
        let (label, sizes) = line.rsplit_once(": ").unwrap();
        let (column, value) = sizes.split(", ").next().unwrap().split_once(' ').unwrap();
        let value: f64 = value.parse().unwrap();
        let doubled = line.replacen(
            &format!("{column} {value:.1e}"),
            &format!("{column} {:.1e}", 2.0 * value),
            1,
        );
        std::fs::write(
            snaps.join(format!("{name}.new")),
            format!("{front}{}", body.replacen(line, &doubled, 1)),
        )
        .unwrap();
        let ratio = format!("{:.1e}", 2.0 * value).parse::<f64>().unwrap() / value;
        expected.push(format!(
            "{}: tolerance {label} {column} ×{ratio:.2} ({value:.1e} → {:.1e})",
            name.trim_end_matches(".snap"),
            2.0 * value
        ));
    }
    let out = dir.path().join("review");
    let o = review(&snaps, &out);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(stdout.lines().collect::<Vec<_>>(), expected);
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert_eq!(
        page.matches("<td class=fail>").count(),
        accepted.len(),
        "each widened one marked"
    );
}

/// A new snapshot (a new fixture's, with no accepted one) is drawn on its own: its summary
/// rows, its track and its error against the truth.
#[test]
fn sans_review_draws_a_new_snapshot_on_its_own() {
    let (accepted, text) = accepted_snapshots("trajectory_reports")
        .into_iter()
        .find(|(_, text)| text.lines().any(|l| l.starts_with("summary,")))
        .expect("an accepted trajectory report with a summary");
    let dir = tempfile::tempdir().unwrap();
    let snaps = dir.path().join("snapshots");
    std::fs::create_dir(&snaps).unwrap();
    let name = accepted.file_name().unwrap().to_string_lossy().to_string();
    std::fs::write(snaps.join(format!("{name}.new")), &text).unwrap();
    let out = dir.path().join("review");
    let o = review(&snaps, &out);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        stdout.trim(),
        format!(
            "{}: new (no accepted snapshot)",
            name.trim_end_matches(".snap")
        )
    );
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    let summary = text
        .lines()
        .find(|l| l.starts_with("summary,"))
        .expect("a summary row");
    let value = summary.rsplit(',').next().unwrap();
    assert!(
        page.contains("New snapshot") && page.matches("<svg").count() == 2,
        "a track and an error plot"
    );
    assert!(
        page.contains(&format!("<td>{value}</td>")),
        "its summary rows"
    );
}

/// README step 4 end to end without cargo-insta: a pending snapshot (as insta writes one, its
/// `assertion_line` included) is drawn by `sans review`, removed by `sans review --reject`
/// (the accepted one kept), and written by `sans review --accept` as insta expects it: insta
/// itself then passes on the pending content.
#[test]
fn sans_review_accepts_and_rejects_as_insta_expects() {
    let (accepted, text) = accepted_snapshots("trajectory_reports")
        .into_iter()
        .max_by_key(|(_, text)| text.len())
        .expect("an accepted trajectory report");
    let (front, body) = text.split_at(text.match_indices("---\n").nth(1).unwrap().0 + 4);
    let changed: String = {
        // One number of the last row moved: a change insta would record as pending.
        let mut lines: Vec<String> = body.lines().map(String::from).collect();
        let last = lines.last_mut().unwrap();
        let mut cells: Vec<String> = last.split(',').map(String::from).collect();
        let k = cells
            .iter()
            .rposition(|c| c.parse::<f64>().is_ok())
            .unwrap();
        cells[k] = format!("{}1", cells[k]);
        *last = cells.join(",");
        lines.join("\n") + "\n"
    };
    let pending_front = front.replacen(
        "source: tests/it/snapshots.rs\n",
        "source: tests/it/snapshots.rs\nassertion_line: 29\n",
        1,
    );
    assert_ne!(
        pending_front, front,
        "the pending front matter carries an assertion line"
    );
    let dir = tempfile::tempdir().unwrap();
    let snaps = dir.path().join("snapshots");
    std::fs::create_dir(&snaps).unwrap();
    let name = accepted.file_name().unwrap().to_string_lossy().to_string();
    let (snap, new) = (snaps.join(&name), snaps.join(format!("{name}.new")));
    std::fs::copy(&accepted, &snap).unwrap();
    let decide = |flag: &str| {
        let o = common::sans()
            .args(["review", "--snapshots", snaps.to_str().unwrap(), flag])
            .output()
            .unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    std::fs::write(&new, format!("{pending_front}{changed}")).unwrap();
    let o = review(&snaps, &dir.path().join("review"));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stem = name.trim_end_matches(".snap");
    assert_eq!(decide("--reject"), format!("{stem}: rejected\n"));
    assert!(
        !new.exists() && std::fs::read_to_string(&snap).unwrap() == text,
        "old one kept"
    );
    std::fs::write(&new, format!("{pending_front}{changed}")).unwrap();
    assert_eq!(decide("--accept"), format!("{stem}: accepted\n"));
    assert!(!new.exists(), "the pending file is gone");
    assert_eq!(
        std::fs::read_to_string(&snap).unwrap(),
        format!("{front}{changed}")
    );
    assert_eq!(
        decide("--accept"),
        format!("no pending snapshot under {}\n", snaps.display())
    );
    // insta reads the accepted file as the pending content: the assertion passes.
    let suffix = stem.split_once('@').unwrap().1.to_string();
    insta::with_settings!({ snapshot_path => &snaps, snapshot_suffix => suffix, prepend_module_to_snapshot => true, omit_expression => true }, {
        insta::assert_snapshot!("trajectory_reports", changed.trim_end());
    });
}
