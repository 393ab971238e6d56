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

/// `sans review` draws a pending snapshot over its accepted one and names what moved: an
/// accepted report from this folder, and a pending copy whose north moves by 5 ft from the
/// 11th sample on.
#[test]
fn sans_review_says_what_moved_in_a_pending_snapshot() {
    let accepted = std::fs::read_dir(common::root().join("tests/it/snapshots"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "snap"))
        .min()
        .expect("an accepted snapshot");
    let text = std::fs::read_to_string(&accepted).unwrap();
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
                if samples > 10 {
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
    let review = || {
        let (snaps, out) = (snaps.to_str().unwrap(), out.to_str().unwrap());
        common::sans()
            .args(["review", "--snapshots", snaps, "--out", out])
            .output()
            .unwrap()
    };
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
