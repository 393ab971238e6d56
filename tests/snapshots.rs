//! Golden snapshots: for every fixture and every implementation, and for each of a fixture's
//! named gain sets its implementations, a compact report (every 100th state, a summary and
//! the error at each surfacing) for review with `cargo insta
//! review`. A new fixture under `fixtures/` gets its snapshots without new code; a fixture
//! whose mission repeats an earlier one's gets none (they would be the same).

mod common;

use common::{report, run, snapshot_ids};
use sans_oracle::manifest::Manifest;
use sans_oracle::mission::read_mission;

#[test]
fn trajectory_reports() {
    insta::glob!("../fixtures", "**/fixture.toml", |path| {
        let manifest = Manifest::read(path).unwrap();
        let mission = read_mission(&manifest.mission_path(path).unwrap()).unwrap();
        if let Some(first) = common::repeats_an_earlier_mission(path, &mission) {
            eprintln!("{}: the same mission as {first}, whose snapshots cover it", manifest.name);
            return;
        }
        let truth = sans_oracle::truth::Truth::of_fixture(path, &manifest, &mission).unwrap();
        for id in snapshot_ids() {
            let rows = report(&run(id, &mission, ""), &mission, &truth);
            insta::with_settings!({ snapshot_suffix => format!("{}.{}", manifest.name, id.replace(':', "-")), description => format!("{} · {id}", manifest.name), omit_expression => true }, {
                insta::assert_csv_snapshot!(rows);
            });
        }
        // Each named gain set (an Appendix A figure) pins its implementations under its gains.
        for set in &manifest.gains {
            for id in Manifest::snapshot_ids(set) {
                let rows = report(&run(id, &mission, &set.text()), &mission, &truth);
                let description = format!("{} · {id} · {} ({}): {}", manifest.name, set.name, set.text(), set.caption);
                insta::with_settings!({ snapshot_suffix => format!("{}.{}.{id}", manifest.name, set.name), description => description, omit_expression => true }, {
                    insta::assert_csv_snapshot!(rows);
                });
            }
        }
    });
}
