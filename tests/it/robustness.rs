//! The fuzz targets' checks (`sans_oracle::robustness`, run for hours by `cargo fuzz`, see
//! docs/testing.md) in a bounded form: structured mutations of valid inputs — a token replaced by a
//! hostile one, a line dropped, doubled or cut, bytes inserted — never panic, and every
//! rejection names its file and line.

use crate::common;

use proptest::prelude::*;
use sans_oracle::robustness;

/// Tokens a hostile or broken recorder writes.
const HOSTILE: [&str; 16] = [
    "",
    "nan",
    "-inf",
    "1e39",
    "-1e308",
    "1e308",
    "0x10",
    "\u{feff}0",
    "1\u{0}",
    "٣",
    "1,5",
    "  ",
    "1e-400",
    "99999999999999999999999",
    "\"",
    "-0",
];

fn cases() -> u32 {
    std::env::var("SANS_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(150)
}

#[derive(Debug, Clone)]
enum Edit {
    Token {
        line: usize,
        token: usize,
        by: usize,
    },
    DropLine(usize),
    DoubleLine(usize),
    Cut(usize),
    Insert {
        at: usize,
        bytes: Vec<u8>,
    },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (0..60usize, 0..20usize, 0..HOSTILE.len()).prop_map(|(line, token, by)| Edit::Token { line, token, by }),
        1 => (0..60usize).prop_map(Edit::DropLine),
        1 => (0..60usize).prop_map(Edit::DoubleLine),
        1 => (0..4000usize).prop_map(Edit::Cut),
        1 => (0..4000usize, proptest::collection::vec(any::<u8>(), 1..8)).prop_map(|(at, bytes)| Edit::Insert { at, bytes }),
    ]
}

/// Applies the edits to a valid text whose fields are separated by `separator`.
fn mutate(valid: &str, separator: char, edits: &[Edit]) -> Vec<u8> {
    let mut lines: Vec<String> = valid.lines().map(str::to_string).collect();
    for e in edits {
        let n = lines.len().max(1);
        match e {
            Edit::Token { line, token, by } => {
                if let Some(l) = lines.get_mut(line % n) {
                    let mut t: Vec<String> = l.split(separator).map(str::to_string).collect();
                    let k = token % t.len().max(1);
                    if let Some(slot) = t.get_mut(k) {
                        *slot = HOSTILE[*by].to_string();
                    }
                    *l = t.join(&separator.to_string());
                }
            }
            Edit::DropLine(k) if lines.len() > 1 => {
                lines.remove(k % n);
            }
            Edit::DoubleLine(k) => {
                let l = lines[k % n].clone();
                lines.insert(k % n, l);
            }
            _ => {}
        }
    }
    let mut out = (lines.join("\n") + "\n").into_bytes();
    for e in edits {
        match e {
            Edit::Cut(at) => out.truncate(at % (out.len() + 1)),
            Edit::Insert { at, bytes: b } => {
                let at = at % (out.len() + 1);
                out.splice(at..at, b.iter().copied());
            }
            _ => {}
        }
    }
    out
}

fn head(path: &std::path::Path, lines: usize) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .take(lines)
        .map(|l| l.to_string() + "\n")
        .collect()
}

/// The first 40 lines of a state file `cpp-new` writes on a thesis fixture (made once: every
/// mutation case starts from it).
fn state_text() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let mission = common::fixture_dir().join("thesis/calm-clean/mission.dat");
        let run = common::run(
            "cpp-new",
            &sans_oracle::io::mission::read_mission(&mission).unwrap(),
            "",
        );
        let mut text = vec![];
        sans_oracle::io::states::write_states(&run.states, &mut text).unwrap();
        String::from_utf8(text)
            .unwrap()
            .lines()
            .take(40)
            .map(|l| l.to_string() + "\n")
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_missions_read_or_name_file_and_line(edits in proptest::collection::vec(edit(), 1..4)) {
        let dat = head(&common::fixture_dir().join("thesis/calm-noisy/mission.dat"), 40);
        robustness::mission(&mutate(&dat, ' ', &edits));
        let csv = sans_oracle::io::mission::read_mission_from(std::path::Path::new("m.dat"), dat.as_bytes()).unwrap();
        let mut text = vec![];
        sans_oracle::io::mission::write_records(sans_oracle::io::mission::Format::Csv, &csv.records, &mut text).unwrap();
        robustness::mission(&mutate(std::str::from_utf8(&text).unwrap(), ',', &edits));
    }

    #[test]
    fn mutated_missions_stream_as_they_read(edits in proptest::collection::vec(edit(), 1..4)) {
        let dat = head(&common::fixture_dir().join("thesis/calm-noisy/mission.dat"), 40);
        robustness::stream(&mutate(&dat, ' ', &edits));
        let csv = sans_oracle::io::mission::read_mission_from(std::path::Path::new("m.dat"), dat.as_bytes()).unwrap();
        let mut text = vec![];
        sans_oracle::io::mission::write_records(sans_oracle::io::mission::Format::Csv, &csv.records, &mut text).unwrap();
        robustness::stream(&mutate(std::str::from_utf8(&text).unwrap(), ',', &edits));
    }

    #[test]
    fn mutated_state_files_read_or_name_the_file(edits in proptest::collection::vec(edit(), 1..4)) {
        robustness::states(&mutate(state_text(), ',', &edits));
    }

    #[test]
    fn mutated_trajectories_read_or_name_the_file(edits in proptest::collection::vec(edit(), 1..4)) {
        let valid = "time,speed,heading_rate,depth,roll_rate\n0,2,0,0,0\n5,2,0.05,3,0\n12,2,0,0,0.1\n20,,,,\n";
        robustness::trajectory(&mutate(valid, ',', &edits));
    }

    #[test]
    fn mutated_gains_noise_models_and_mappings_never_panic(edits in proptest::collection::vec(edit(), 1..4)) {
        robustness::gains(&mutate("k1=0.6,k2=0.6,k3=0.5,k4=0.7,kb=0", ',', &edits));
        let model = std::fs::read_to_string(common::root().join("examples/noise-model.toml")).unwrap();
        robustness::noise_model(&mutate(&model, ' ', &edits));
        let mapping = std::fs::read_to_string(common::fixture_dir().join("recorded/comma2k19-example1.mapping.toml")).unwrap();
        robustness::mapping(&mutate(&mapping, ' ', &edits));
    }

    #[test]
    fn mutated_recordings_import_or_name_what_is_wrong(edits in proptest::collection::vec(edit(), 1..3)) {
        let mut imu = String::from("t,ax,ay,az,p,q,r\n");
        for k in 0..=200 {
            imu += &format!("{},0.1,0.0,-9.8,0.0,0.0,0.01\n", k as f64 * 0.01);
        }
        robustness::import(&mutate(&imu, ',', &edits));
    }
}

#[test]
fn the_unmutated_inputs_are_valid() {
    // The mutations start from inputs that read: a failing mutation is the mutation's doing.
    let dat = head(
        &common::fixture_dir().join("thesis/calm-noisy/mission.dat"),
        40,
    );
    assert_eq!(
        sans_oracle::io::mission::read_mission_from(std::path::Path::new("m.dat"), dat.as_bytes())
            .unwrap()
            .records
            .len(),
        40
    );
    assert!(
        sans_oracle::io::gains::GainOverrides::parse("k1=0.6,k2=0.6,k3=0.5,k4=0.7,kb=0").is_ok()
    );
    assert!(sans_oracle::io::segments::parse_trajectory(
        std::path::Path::new("t.csv"),
        "time,speed,heading_rate,depth,roll_rate\n0,2,0,0,0\n5,2,0.05,3,0\n12,2,0,0,0.1\n20,,,,\n"
    )
    .is_ok());
}

/// Every input a fuzzer ever crashed on (`tests/fuzz-regressions/TARGET/`, copied from
/// `fuzz/artifacts/`) passes its target's check now.
#[test]
fn every_fuzz_crash_stays_fixed() {
    let dir = common::root().join("tests/fuzz-regressions");
    let mut checked = 0;
    for target in std::fs::read_dir(&dir).unwrap() {
        let target = target.unwrap().path();
        let check: fn(&[u8]) = match target.file_name().and_then(|n| n.to_str()) {
            Some("mission") => sans_oracle::robustness::mission,
            Some("stream") => sans_oracle::robustness::stream,
            Some("states") => sans_oracle::robustness::states,
            Some("trajectory") => sans_oracle::robustness::trajectory,
            Some("sweep_part") => sans_oracle::robustness::sweep_part,
            Some("declarations") => sans_oracle::robustness::declarations,
            Some("sweep_flags") => sans_oracle::robustness::sweep_flags,
            other => {
                panic!("{other:?}: a folder of tests/fuzz-regressions/ that names no fuzz target")
            }
        };
        for input in std::fs::read_dir(&target).unwrap() {
            check(&std::fs::read(input.unwrap().path()).unwrap());
            checked += 1;
        }
    }
    assert!(checked > 0, "no regression inputs under {}", dir.display());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    /// The newer readers (issue 31): a sweep part, an `implementations.toml`, the study flags.
    #[test]
    fn mutated_sweep_parts_declarations_and_study_flags_never_panic(edits in proptest::collection::vec(edit(), 1..4)) {
        robustness::sweep_part(&mutate(&a_sweep_part(), ',', &edits));
        let declarations = "[[implementation]]\nname = \"a\"\ncommand = [\"sh\", \"{here}/a.sh\", \"{mission}\"]\nprofile = \"lisp\"\nvariant = \"new\"\nfloat = \"single\"\ntimeout_s = 30\n";
        robustness::declarations(&mutate(declarations, ' ', &edits));
        for flag in ["k1=0,0.1,0.2;k2=k1;k4=0.7", "0..199", "1/4"] {
            robustness::sweep_flags(&mutate(flag, ',', &edits));
        }
    }
}

/// A small sweep's CSV, made once.
fn a_sweep_part() -> String {
    static PART: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    PART.get_or_init(|| {
        let out = common::sans()
            .args([
                "sweep",
                "--impls",
                "lisp-new,cpp-new",
                "--grid",
                "k1=0,0.4;k2=k1",
                "--out",
                "-",
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    })
    .clone()
}

#[test]
fn the_unmutated_newer_inputs_are_valid() {
    let part = a_sweep_part();
    assert!(
        sans_oracle::studies::sweep::merge(&[("part.csv".into(), part.clone())]).is_ok(),
        "{part}"
    );
    assert!(sans_oracle::studies::sweep::Grid::parse("k1=0,0.1,0.2;k2=k1;k4=0.7").is_ok());
}

/// A truth file for `robustness::truth`'s two-second mission: a row at each of its 20 records.
fn a_truth() -> String {
    let mut text = String::from("time,north,east\n");
    for k in 0..20 {
        text += &format!(
            "{},{},{}\n",
            k as f64 * 0.1,
            k as f64 * 0.3,
            -(k as f64) * 0.1
        );
    }
    text
}

/// The manifest of a committed fixture that names gain sets (found, not named here).
fn a_manifest() -> String {
    let (path, _) = common::fixture_with_fewest_gain_sets();
    std::fs::read_to_string(path).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    /// The refusals of issue 45: a truth that does not span the mission or is not finite, a
    /// manifest with too many, repeated or invalid gain sets or a coverage outside (0, 1].
    #[test]
    fn mutated_truths_and_manifests_read_within_their_limits_or_name_the_file(edits in proptest::collection::vec(edit(), 1..4)) {
        robustness::truth(&mutate(&a_truth(), ',', &edits));
        robustness::manifest(&mutate(&a_manifest(), ' ', &edits));
    }
}

#[test]
fn the_unmutated_truth_and_manifest_are_valid() {
    let dir = tempfile::tempdir().unwrap();
    let truth = dir.path().join("truth.csv");
    std::fs::write(&truth, a_truth()).unwrap();
    assert_eq!(
        sans_oracle::io::truth::read_truth(&truth).unwrap().len(),
        20
    );
    let manifest = dir.path().join("fixture.toml");
    std::fs::write(&manifest, a_manifest()).unwrap();
    let read = sans_oracle::io::manifest::Manifest::read(&manifest).unwrap();
    assert!(
        !read.gains.is_empty(),
        "the mutations start from a manifest with gain sets"
    );
    // The checks hold the contract on inputs they must refuse, without panicking.
    robustness::truth(
        a_truth()
            .lines()
            .take(12)
            .collect::<Vec<_>>()
            .join("\n")
            .as_bytes(),
    );
    robustness::manifest(format!("{}\ncoverage = 1.5\n", a_manifest()).as_bytes());
}

/// What an outside program would write for `robustness::short_mission`: the reference's rows.
fn an_outside_result() -> String {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let run = common::run("ref-new:lisp", &robustness::short_mission(), "");
        let mut text = vec![];
        sans_oracle::io::states::write_states(&run.states, &mut text).unwrap();
        String::from_utf8(text).unwrap()
    })
    .clone()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    /// An outside result with rows dropped, doubled, cut or at other times: judged as every
    /// command judges it (issue 45), never taken for a finished run.
    #[test]
    fn mutated_outside_results_are_judged_one_row_per_record(edits in proptest::collection::vec(edit(), 1..4)) {
        robustness::outside_result(&mutate(&an_outside_result(), ',', &edits));
    }
}

#[test]
fn the_unmutated_outside_result_has_a_row_per_record() {
    let text = an_outside_result();
    let rows = sans_oracle::io::states::parse_states(std::path::Path::new("s.csv"), &text).unwrap();
    assert_eq!(rows.len(), robustness::short_mission().records.len());
    robustness::outside_result(text.as_bytes());
    // One row short, and one row too many: a stopped run, and an error naming the program.
    let lines: Vec<&str> = text.lines().collect();
    robustness::outside_result((lines[..lines.len() - 1].join("\n") + "\n").as_bytes());
    robustness::outside_result((text.clone() + lines[lines.len() - 1] + "\n").as_bytes());
}
