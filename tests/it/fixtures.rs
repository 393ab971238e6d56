//! Every generated fixture is exactly what `sans simulate` makes today: a fixture can never
//! silently drift from the code.

use crate::common;

use sans_oracle::io::mission::{write_records, Format};
use sans_oracle::io::segments::{read_trajectory, thesis_trajectory};
use sans_oracle::io::simulate::{sim_lisp, Current, ThesisNoise};

#[test]
fn generated_fixtures_regenerate_byte_for_byte() {
    let mut checked = 0;
    let fixtures = common::fixtures();
    let generated = fixtures
        .iter()
        .filter(|(_, m)| m.generator == "sim-lisp")
        .count();
    for (path, manifest) in fixtures {
        if manifest.generator != "sim-lisp" {
            continue;
        }
        let currents = manifest
            .currents
            .clone()
            .expect("a generated fixture states its currents");
        let current = Current {
            north: format!("{:?}", currents.north),
            east: format!("{:?}", currents.east),
        };
        let noise = match manifest.noise.model.as_str() {
            "none" => ThesisNoise::None,
            "thesis" => ThesisNoise::Thesis,
            other => panic!("{}: unknown noise model {other}", path.display()),
        };
        let trajectory = match &manifest.trajectory {
            Some(t) => {
                read_trajectory(&sans_oracle::io::manifest::contained_path(&path, t).unwrap())
                    .unwrap()
            }
            None => thesis_trajectory(),
        };
        let mission = sim_lisp(
            &trajectory,
            &current,
            noise,
            manifest.noise.seed.unwrap_or(0),
        )
        .unwrap();
        let mission_path = manifest.mission_path(&path).unwrap();
        let mut bytes = vec![];
        write_records(
            Format::from_path(&mission_path).unwrap(),
            &mission.records,
            &mut bytes,
        )
        .unwrap();
        let on_disk = std::fs::read(&mission_path).unwrap();
        assert!(
            bytes == on_disk,
            "{} differs from what `{}` makes today",
            mission_path.display(),
            manifest.origin
        );
        checked += 1;
    }
    assert_eq!(
        checked, generated,
        "every sim-lisp fixture discovered was regenerated"
    );
    assert!(
        checked > 0,
        "no sim-lisp fixture: the thesis missions are missing"
    );
}

#[test]
fn the_clean_calm_fixture_is_the_executed_original_mission() {
    let ours = sans_oracle::io::mission::read_mission(
        &common::fixture_dir().join("thesis/calm-clean/mission.dat"),
    )
    .unwrap();
    let original =
        sans_oracle::io::mission::read_mission(&common::originals().join("traject.dat")).unwrap();
    assert_eq!(
        ours, original,
        "same single and double readings of every field"
    );
}
