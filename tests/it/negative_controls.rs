//! Negative controls against the snapshots: the report of each wrong filter differs from the
//! reviewed report of the right one on every fixture. (`gate.rs` shows `compare`/`check`
//! reject them, `properties.rs` that the properties do.)

use crate::common;

use common::{fixtures, mission_of, report, report_csv, run, snapshot_body, truth_of};
use sans_oracle::implementations::{Implementation, RunOptions};
use sans_oracle::io::gains::GainOverrides;
use sans_oracle::judge::negative::{Control, Wrong, CONTROLS};
use sans_reference::{Profile, Variant};

#[test]
fn wrong_filters_change_the_reviewed_snapshots() {
    let mut checked = 0;
    for (path, manifest) in fixtures() {
        let mission = mission_of(&path, &manifest);
        if common::repeats_an_earlier_mission(&path, &mission).is_some() {
            continue;
        }
        let truth = truth_of(&path, &manifest, &mission);
        for (id, variant, profile) in [
            ("ref-new:cpp", Variant::New, Profile::Cpp),
            ("ref-new:lisp", Variant::New, Profile::Lisp),
            ("ref-old:cpp", Variant::Original, Profile::Cpp),
        ] {
            let name = format!(
                "it__snapshots__trajectory_reports@{}.{}.snap",
                manifest.name,
                id.replace(':', "-")
            );
            let Some(body) = snapshot_body(&name) else {
                // A fixture just added: `tests/it/snapshots.rs` fails until its snapshots are
                // reviewed and accepted; this test compares against them from then on.
                eprintln!("SKIPPED: {name} is not accepted yet (tests/it/snapshots.rs fails until `cargo insta accept`)");
                continue;
            };
            // The comparison method is sound: the right filter reproduces its snapshot.
            assert_eq!(
                report_csv(&report(&run(id, &mission, ""), &mission, &truth)).trim_end(),
                body.trim_end(),
                "{name}"
            );
            // A dropped sample is caught by `compare` on the row that repeats the state; the
            // reports, every 100th row rounded to 0.01 ft, cannot see it: the next step
            // integrates over 0.2 s and catches up. The late offsets (10⁻⁴ rad, 0.01 ft/s on
            // half a leg) are below the reports' rounding by design: `compare` sees them.
            for control in CONTROLS.into_iter().filter(|c| {
                *c != Control::SampleDroppedSubmerged && !c.is_late_offset() && c.applies(&mission)
            }) {
                let wrong = Wrong::new(control, variant, profile);
                let r = wrong
                    .run(&mission, &GainOverrides::default(), RunOptions::default())
                    .unwrap();
                assert_ne!(
                    report_csv(&report(&r, &mission, &truth)).trim_end(),
                    body.trim_end(),
                    "{}: {control:?} leaves {name} unchanged",
                    manifest.name
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 0, "no reviewed snapshot was compared");
}
