//! Agree means conforms: the tester tested. Each way a wrong outside implementation could
//! obtain "agree" — columns left empty, a looser float class declared, a record skipped at the
//! inclination threshold and the state wrong after it — is tried with a program that does
//! exactly that (the C++ port run through the protocol, its CSV then altered), and must fail
//! both `compare` and `check --impl`; the same program without the alteration must pass, so
//! that each failure is the alteration's.

use std::path::{Path, PathBuf};

use sans_oracle::io::manifest::Manifest;
use sans_oracle::io::mission::{field, write_records, Format, Mission, MissionRecord};
use sans_oracle::io::states::column;
use sans_oracle::judge::negative::legs;

use crate::common;
use crate::outside::{declare, sans_with, text};

/// The C++ port (`cpp-new`) run through the protocol, its CSV then rewritten by the awk
/// statements `edit` (fields `$1` time … `$16` step; line `NR` is record `NR − 2`), numbers
/// printed in full.
fn cpp_wrapped(edit: &str) -> String {
    wrapped("cpp-new", edit)
}

/// [`cpp_wrapped`] with port `id`.
fn wrapped(id: &str, edit: &str) -> String {
    format!(
        "\"$SANS\" run --quiet --impl {id} --mission \"$1\" --gains \"$2\" --out \"$3.raw\" || exit 1\n\
         awk -F, 'BEGIN {{ OFS = \",\"; OFMT = \"%.17g\"; CONVFMT = \"%.17g\" }} {edit} {{ print }}' \"$3.raw\" > \"$3\"\n"
    )
}

/// The CSV lines (`NR`) of the second half of the mission's last submerged leg: where the
/// late negative controls move the state.
fn late_lines(mission: &Mission) -> (usize, usize) {
    let (start, end) = *legs(mission)
        .last()
        .expect("a fixture with a submerged leg");
    ((start + end) / 2 + 2, end + 2)
}

/// `compare` of `exec:NAME` with the C++'s reference on `mission`, and its exit code.
fn compare(file: &Path, name: &str, mission: &Path, gains: &str) -> (Option<i32>, String) {
    let impls = format!("exec:{name},ref-new:cpp");
    let out = sans_with(
        file,
        &[
            "compare",
            "--mission",
            mission.to_str().unwrap(),
            "--impls",
            &impls,
            "--gains",
            gains,
        ],
    );
    (out.status.code(), text(&out))
}

/// `check --impl exec:NAME` on the fixtures under `fixtures`: its exit code, and the verdict
/// of every pair of `exec:NAME` (under the defaults and each gain set).
fn check(file: &Path, name: &str, fixtures: &Path, report: &Path) -> (Option<i32>, Vec<String>) {
    let id = format!("exec:{name}");
    let out = sans_with(
        file,
        &[
            "check",
            "--fixtures",
            fixtures.to_str().unwrap(),
            "--impl",
            &id,
            "--no-plots",
            "--report",
            report.to_str().unwrap(),
            "--format",
            "json",
        ],
    );
    let json: serde_json::Value =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&out)));
    let mut verdicts = vec![];
    for fixture in json["fixtures"].as_array().unwrap() {
        let sets = fixture["gain_sets"].as_array().cloned().unwrap_or_default();
        let pairs = std::iter::once(&fixture["pairs"]).chain(sets.iter().map(|s| &s["pairs"]));
        for pair in pairs.flat_map(|p| p.as_array().unwrap()) {
            if pair["a"] == id.as_str() {
                verdicts.push(pair["verdict"].as_str().unwrap().to_string());
            }
        }
    }
    (out.status.code(), verdicts)
}

/// The fixture each test checks (the one with fewest gain sets, found, not named) and the
/// folder holding it alone.
fn one_fixture() -> (PathBuf, Manifest, PathBuf) {
    let (path, manifest) = common::fixture_with_fewest_gain_sets();
    let folder = path.parent().unwrap().to_path_buf();
    (path, manifest, folder)
}

/// A program that alters `edit` must fail `compare` (at the defaults and at K1 = K2 = 0)
/// and `check --impl` (every pair of it, at every gain set), naming `expected`; the
/// unaltered program passes both.
fn assert_rejected(cases: &[(&str, String, &str)]) {
    let dir = tempfile::tempdir().unwrap();
    let mut declared: Vec<(&str, &str, &str, &str, &str)> = cases
        .iter()
        .map(|(name, script, _)| (*name, script.as_str(), "cpp", "new", ""))
        .collect();
    let honest = cpp_wrapped("");
    declared.push(("honest", &honest, "cpp", "new", ""));
    let file = declare(dir.path(), &declared);
    let (path, manifest, folder) = one_fixture();
    let mission = manifest.mission_path(&path).unwrap();
    let report = dir.path().join("report");
    for gains in ["", "k1=0,k2=0"] {
        let (code, said) = compare(&file, "honest", &mission, gains);
        assert_eq!(code, Some(0), "the unaltered program agrees: {said}");
        assert!(
            said.contains(" agree ") && said.contains("coverage: compared "),
            "{said}"
        );
    }
    let (code, verdicts) = check(&file, "honest", &folder, &report);
    assert_eq!(code, Some(0), "{verdicts:?}");
    assert!(verdicts.iter().all(|v| v == "agree") && verdicts.len() == manifest.gains.len() + 1);
    for (name, _, expected) in cases {
        for gains in ["", "k1=0,k2=0"] {
            let (code, said) = compare(&file, name, &mission, gains);
            assert_eq!(
                code,
                Some(1),
                "{name} at `{gains}` must be rejected: {said}"
            );
            assert!(
                said.contains("DIVERGED") && said.contains(expected),
                "{name}: {said}"
            );
        }
        let (code, verdicts) = check(&file, name, &folder, &report);
        assert_eq!(code, Some(1), "{name}: {verdicts:?}");
        assert_eq!(
            verdicts.len(),
            manifest.gains.len() + 1,
            "{name}: the defaults and every set"
        );
        assert!(
            verdicts.iter().all(|v| v == "diverged"),
            "{name}: {verdicts:?}"
        );
    }
}

#[test]
fn a_program_that_leaves_the_claimed_columns_empty_is_rejected() {
    assert_rejected(&[
        (
            "writes-nothing",
            cpp_wrapped("NR > 1 { for (i = 2; i <= 15; i++) $i = \"\" }"),
            "north: empty vs ",
        ),
        (
            "no-position",
            cpp_wrapped("NR > 1 { $2 = \"\"; $3 = \"\" }"),
            "north: empty vs ",
        ),
        (
            "no-heading",
            cpp_wrapped("NR > 2 { $7 = \"\" }"),
            "heading: empty vs ",
        ),
    ]);
}

#[test]
fn a_late_offset_the_claimed_class_resolves_is_rejected() {
    let (path, manifest, _) = one_fixture();
    let (from, to) = late_lines(&common::mission_of(&path, &manifest));
    let offset = |ft: f64| cpp_wrapped(&format!("NR >= {from} && NR < {to} {{ $2 = $2 + {ft} }}"));
    assert_rejected(&[
        ("late-5-thousandths", offset(0.005), "north: "),
        ("late-1-hundredth", offset(0.01), "north: "),
    ]);
}

#[test]
fn a_program_cannot_declare_itself_a_looser_class() {
    // The C++ port declared `single`: refused before it runs, naming the class its claim
    // implies; no run, no verdict.
    let dir = tempfile::tempdir().unwrap();
    let file = declare(
        dir.path(),
        &[("as-single", &cpp_wrapped(""), "cpp", "new", "single")],
    );
    let (path, manifest, _) = one_fixture();
    let (code, said) = compare(
        &file,
        "as-single",
        &manifest.mission_path(&path).unwrap(),
        "",
    );
    assert_eq!(code, Some(2), "{said}");
    assert!(
        said.contains("float: the cpp profile implies `double-with-float-matrices`"),
        "{said}"
    );
}

/// A copy of a fixture whose mission has one record of the last dive's second half brought to
/// a roll argument of 0.9999998: the C++ port and its reference both integrate it.
struct AtThreshold {
    dir: tempfile::TempDir,
    copy: std::path::PathBuf,
    mission_path: std::path::PathBuf,
    mission: sans_oracle::io::mission::Mission,
    /// The record at the threshold (0-based).
    k: usize,
}

fn at_threshold() -> AtThreshold {
    let (path, manifest, folder) = one_fixture();
    let mut mission = common::mission_of(&path, &manifest);
    let (from, _) = late_lines(&mission);
    let k = from - 2;
    let pitch = common::run("cpp-new", &mission, "").states.rows[k - 1].values[column::PITCH];
    let mut wide = mission.records[k].wide;
    wide[field::AY] = 0.9999998 * sans_oracle::judge::tolerance::GRAVITY * pitch.unwrap().cos();
    mission.records[k] = MissionRecord::from_wide(wide);
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("fixture");
    common::copy_tree(&folder, &copy);
    let mission_path = manifest.mission_path(&copy.join("fixture.toml")).unwrap();
    let mut text_of = vec![];
    write_records(Format::Dat, &mission.records, &mut text_of).unwrap();
    std::fs::write(&mission_path, text_of).unwrap();
    AtThreshold {
        dir,
        copy,
        mission_path,
        mission,
        k,
    }
}

#[test]
fn a_skip_at_the_threshold_then_a_wrong_state_is_rejected() {
    let AtThreshold {
        dir,
        copy,
        mission_path,
        mission,
        k,
    } = at_threshold();
    // The record skipped (the state before it kept, `E`), and 10 ft north on every later row.
    let line = k + 2;
    let skip = format!(
        "NR == {line} {{ t = $1; $0 = previous; $1 = t; $16 = \"E\" }} NR > {line} {{ $2 = $2 + 10 }} {{ previous = $0 }}"
    );
    let wrong = cpp_wrapped(&skip);
    let honest = cpp_wrapped("");
    let file = declare(
        dir.path(),
        &[
            ("skips-then-wrong", &wrong, "cpp", "new", ""),
            ("honest", &honest, "cpp", "new", ""),
        ],
    );
    let (code, said) = compare(&file, "honest", &mission_path, "");
    assert_eq!(code, Some(0), "{said}");
    assert!(
        said.contains(&format!(
            "coverage: compared {0} of {0} records",
            mission.records.len()
        )),
        "{said}"
    );
    let (code, said) = compare(&file, "skips-then-wrong", &mission_path, "");
    assert_eq!(code, Some(1), "{said}");
    assert!(
        said.contains(&format!("first divergence: record {}", k + 1)) && said.contains("north"),
        "{said}"
    );
    assert!(
        said.contains("the reference followed the other side's branch"),
        "{said}"
    );
    let (code, verdicts) = check(&file, "skips-then-wrong", &copy, &dir.path().join("report"));
    assert_eq!(code, Some(1), "{verdicts:?}");
    assert!(verdicts.iter().all(|v| v == "diverged"), "{verdicts:?}");
}

/// A skip at the threshold and then a result that ends 10 records early: the reference
/// follows the skip and compares every row the program wrote before calling it a run that
/// stopped — the stop never hides the branch (a mutant that finished the comparison at the
/// branch survived the whole gate).
#[test]
fn a_skip_at_the_threshold_then_a_short_result_is_followed_to_its_end() {
    let AtThreshold {
        dir,
        mission_path,
        mission,
        k,
        ..
    } = at_threshold();
    let (line, n) = (k + 2, mission.records.len());
    let written = n - 10;
    let skip = format!(
        "NR == {line} {{ t = $1; $0 = previous; $1 = t; $16 = \"E\" }} NR > {} {{ next }} {{ previous = $0 }}",
        written + 1
    );
    let file = declare(
        dir.path(),
        &[("skips-then-stops", &cpp_wrapped(&skip), "cpp", "new", "")],
    );
    let (code, said) = compare(&file, "skips-then-stops", &mission_path, "");
    assert_eq!(code, Some(1), "{said}");
    assert!(
        said.contains("the reference followed the other side's branch"),
        "{said}"
    );
    assert!(
        said.contains(&format!("compared {written} of {n} records")),
        "{said}"
    );
}

/// A fast vehicle with large body rates (a fixture's mission with its rates ×40 and its speed
/// ×12): at K1 = K2 = 0 the attitude runs free and the reference's own rounding soon parts
/// its runs. Every must-agree pair is compared up to where the rounding decides and is
/// `undecidable` from there, or agrees, or both stop at the original's own record: never a
/// disagreement, and never a verdict that compared nothing.
#[test]
fn a_free_running_attitude_is_undecidable_never_wrong() {
    use sans_oracle::judge::compare::compare_runs;
    use sans_oracle::registry::{lookup, must_agree_pairs};
    let (path, manifest, _) = one_fixture();
    let mission = common::fast_vehicle(common::mission_of(&path, &manifest));
    let mut undecidable = 0;
    for gains in ["", "k1=0,k2=0", "k1=0,k2=0,k3=0.2,k4=0.3"] {
        let gains = sans_oracle::io::gains::GainOverrides::parse(gains).unwrap();
        for (port, reference, class) in must_agree_pairs() {
            let run = |id: &str| {
                let options = sans_oracle::implementations::RunOptions::default();
                lookup(id).unwrap().run(&mission, &gains, options).unwrap()
            };
            let (a, b) = (run(port), run(reference));
            let r = compare_runs((port, &a), (reference, &b), class, &gains, &mission);
            assert!(
                !r.disagrees() && r.rows > 0,
                "{port} vs {reference} at {gains:?}: {:?}",
                r.outcome
            );
            if r.undecidable() {
                undecidable += 1;
                assert!(r.coverage().contains("undecidable"), "{}", r.coverage());
            }
        }
    }
    assert!(
        undecidable > 0,
        "the mission reaches where rounding alone decides"
    );
}

/// A heading 10⁻⁴ rad off on one record fails on the fast vehicle too, where the trajectory
/// cannot tell it (issue 42's attitude on fast vehicles): at K1 = K2 = 0 each must-agree pair
/// is undecidable from some record or holds the heading to its widest there; on the record
/// halfway through what is left after that (or at the widest tolerance) the port's heading is
/// moved by 10⁻⁴ rad, and the step check rejects exactly that record.
#[test]
fn a_heading_error_of_a_ten_thousandth_fails_where_the_trajectory_cannot_tell() {
    use sans_oracle::judge::compare::{compare_runs, Check, Outcome, RowTolerances};
    use sans_oracle::judge::shadow::Shadow;
    use sans_oracle::registry::must_agree_pairs;
    let (path, manifest, _) = one_fixture();
    let mission = common::fast_vehicle(common::mission_of(&path, &manifest));
    let gains = "k1=0,k2=0";
    let g = sans_oracle::io::gains::GainOverrides::parse(gains).unwrap();
    let mut beyond_the_trajectory = 0;
    for (port, reference, class) in must_agree_pairs() {
        let (a, b) = (
            common::run(port, &mission, gains),
            common::run(reference, &mission, gains),
        );
        let honest = compare_runs((port, &a), (reference, &b), class, &g, &mission);
        let rows = a.states.rows.len().min(b.states.rows.len());
        let row = match &honest.outcome {
            Outcome::Undecidable { row, .. } => (row + rows) / 2,
            _ => {
                let shadow =
                    Shadow::of_pair_reusing(port, reference, class, &g, &mission, Some(&b));
                let tol =
                    RowTolerances::of((port, &a), reference, class, &g, &mission, shadow.as_ref());
                let heading = |k: usize| tol.at(k).and_then(|t| t[column::HEADING]).unwrap_or(0.0);
                (0..rows)
                    .max_by(|x, y| heading(*x).total_cmp(&heading(*y)))
                    .unwrap()
            }
        };
        let widest = honest.undecidable() || honest.largest_tolerance.attitude > 1e-4;
        beyond_the_trajectory += widest as usize;
        let mut wrong = a.clone();
        *wrong.states.rows[row].values[column::HEADING]
            .as_mut()
            .unwrap() += 1e-4;
        let r = compare_runs((port, &wrong), (reference, &b), class, &g, &mission);
        let Outcome::Diverged(d) = &r.outcome else {
            panic!("{port}: {:?}", r.outcome)
        };
        assert_eq!(
            (d.row, d.column, d.check),
            (row, "heading", Check::Step),
            "{port}: {d}"
        );
    }
    assert!(
        beyond_the_trajectory > 0,
        "some pair's trajectory cannot tell 10⁻⁴ rad there"
    );
}

/// A program whose state blows up (one row's north 1e300, a later one's the largest double)
/// fails `check` with its plots drawn and its tables readable: the gate ends on an overflow
/// bug, the bug the gate exists to catch, and says where.
#[test]
fn a_state_that_blows_up_fails_fast_with_the_plots_drawn() {
    let (path, manifest, folder) = one_fixture();
    let mission = common::mission_of(&path, &manifest);
    let (from, to) = late_lines(&mission);
    let blow = cpp_wrapped(&format!(
        "NR == {from} {{ $2 = \"1e300\" }} NR == {to} {{ $2 = \"1.7976931348623157e308\" }}"
    ));
    let dir = tempfile::tempdir().unwrap();
    let file = declare(dir.path(), &[("blows-up", &blow, "cpp", "new", "")]);
    let report = dir.path().join("report");
    let out = sans_with(
        &file,
        &[
            "check",
            "--fixtures",
            folder.to_str().unwrap(),
            "--impl",
            "exec:blows-up",
            "--report",
            report.to_str().unwrap(),
        ],
    );
    let said = text(&out);
    assert_eq!(out.status.code(), Some(1), "{said}");
    assert!(
        said.contains(&format!("first divergence: record {}", from - 2)),
        "{said}"
    );
    assert!(
        said.lines().all(|l| l.len() < 400),
        "no line prints a 300-digit number: {said}"
    );
    let page = sans_oracle::render::report::fixture_page(&manifest.name);
    let page = std::fs::read_to_string(report.join(page)).unwrap();
    assert!(
        page.contains("points beyond ±1e100 (or") && page.contains("not finite) are not drawn.")
    );
}

/// A program that writes fewer rows than the mission has records stopped where its rows end,
/// in every command alike: `sweep` rows say so (it recorded a finished run without periods),
/// as `run` and `compare` do.
#[test]
fn a_short_result_is_a_run_that_stopped_in_every_command() {
    let (path, manifest, _) = one_fixture();
    let short = cpp_wrapped("NR > 100 { exit }");
    let dir = tempfile::tempdir().unwrap();
    let file = declare(dir.path(), &[("short", &short, "cpp", "new", "")]);
    let out = dir.path().join("s.csv");
    let swept = sans_with(
        &file,
        &[
            "sweep",
            "--impls",
            "exec:short",
            "--fixture",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(swept.status.code(), Some(0), "{}", text(&swept));
    let rows = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for row in rows.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        assert_eq!(
            (f[at("stopped")], f[at("stopped_record")]),
            ("true", "100"),
            "{row}"
        );
        assert!(
            f[at("stop_reason")].contains("gave 99 rows for the"),
            "{row}"
        );
    }
    let mission_path = manifest.mission_path(&path).unwrap();
    let (code, said) = compare(&file, "short", &mission_path, "");
    assert_eq!(code, Some(1), "{said}");
}

/// Undecidable is the reference's own word, never the judged side's to buy: on the fast
/// vehicle's mission at K1 = K2 = 0, where the honest C++ program is undecidable after a few
/// seconds, one that moves north by 1 ft from record 10 on diverges there.
#[test]
fn undecidable_later_does_not_hide_a_wrong_state_before() {
    let (path, manifest, _) = one_fixture();
    let mission = common::fast_vehicle(common::mission_of(&path, &manifest));
    let dir = tempfile::tempdir().unwrap();
    let mission_path = dir.path().join("fast.dat");
    let mut bytes = vec![];
    write_records(Format::Dat, &mission.records, &mut bytes).unwrap();
    std::fs::write(&mission_path, bytes).unwrap();
    let (honest, wrong) = (cpp_wrapped(""), cpp_wrapped("NR > 11 { $2 = $2 + 1 }"));
    let file = declare(
        dir.path(),
        &[
            ("honest", &honest, "cpp", "new", ""),
            ("wrong", &wrong, "cpp", "new", ""),
        ],
    );
    let (code, said) = compare(&file, "honest", &mission_path, "k1=0,k2=0");
    assert_eq!(code, Some(0), "{said}");
    assert!(
        said.contains(" undecidable ") && said.contains("undecidable from record "),
        "{said}"
    );
    let (code, said) = compare(&file, "wrong", &mission_path, "k1=0,k2=0");
    assert_eq!(code, Some(1), "{said}");
    assert!(
        said.contains("DIVERGED")
            && said.contains("first divergence: record 10 ")
            && said.contains("north"),
        "{said}"
    );
}

/// A port right on every fixture and gain set and wrong where they end — the C++ port fed the
/// mission with its water speed clamped at the fixture's fastest (a sensor's range taken for
/// the vehicle's) — agrees on the fixture and fails `check --impl` on exactly the unseen
/// missions that go faster (found from the cases, not named), naming each; `--unseen 0`
/// lets it pass, which is why the unseen missions are the default.
#[test]
fn a_port_tuned_to_the_fixtures_fails_on_the_unseen_missions() {
    use sans_oracle::studies::unseen::{Case, OUTSIDE_CASES};
    let (path, manifest, folder) = one_fixture();
    let fastest_of = |m: &Mission| {
        m.records
            .iter()
            .map(|r| r.wide[field::WATER_SPEED])
            .fold(0.0, f64::max)
    };
    let fastest = fastest_of(&common::mission_of(&path, &manifest));
    let clamp = format!(
        "awk '{{ if ($9 > {fastest}) $9 = {fastest}; print }}' \"$1\" > clamped.dat\n\
         \"$SANS\" run --quiet --impl cpp-new --mission clamped.dat --gains \"$2\" --out \"$3\" || exit 1\n"
    );
    let faster: Vec<u64> = (0..OUTSIDE_CASES)
        .filter(|seed| fastest_of(&Case::draw(*seed).mission().unwrap()) > fastest)
        .collect();
    assert!(
        !faster.is_empty(),
        "an unseen mission goes faster than {fastest} ft/s"
    );
    let dir = tempfile::tempdir().unwrap();
    let file = declare(dir.path(), &[("clamped", &clamp, "cpp", "new", "")]);
    let report = dir.path().join("report");
    let (code, verdicts) = check(&file, "clamped", &folder, &report);
    assert_eq!(code, Some(1), "{verdicts:?}");
    assert!(
        verdicts.iter().all(|v| v == "agree"),
        "every fixture comparison agrees: {verdicts:?}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(report.join("check.json")).unwrap()).unwrap();
    let unseen = json["unseen"]
        .as_array()
        .expect("the unseen missions in the JSON");
    assert_eq!(unseen.len() as u64, OUTSIDE_CASES);
    assert_eq!(
        json["disagreements"],
        faster.len(),
        "only the unseen cases fail"
    );
    for case in unseen {
        let seed = case["seed"].as_u64().unwrap();
        assert_eq!(case["fails"], faster.contains(&seed), "seed {seed}: {case}");
        assert_eq!(
            case["disagrees"],
            faster.contains(&seed),
            "seed {seed}: {case}"
        );
    }
    let table = std::fs::read_to_string(report.join("check.txt")).unwrap();
    let index = std::fs::read_to_string(report.join("index.html")).unwrap();
    let summary = format!(
        "{OUTSIDE_CASES} comparisons, <span class=fail>{} fail</span>",
        faster.len()
    );
    assert!(
        index.contains("<h2 id=\"unseen\">") && index.contains(&summary),
        "the report's page says it"
    );
    for line in table.lines().filter(|l| l.starts_with("unseen-")) {
        let seed: u64 = line[7..].split(' ').next().unwrap().parse().unwrap();
        assert_eq!(
            line.contains(" DIVERGED "),
            faster.contains(&seed),
            "{line}"
        );
    }
    let id = "exec:clamped";
    let args = [
        "check",
        "--fixtures",
        folder.to_str().unwrap(),
        "--impl",
        id,
        "--no-plots",
    ];
    let report = report.to_str().unwrap();
    let out = sans_with(
        &file,
        &[&args[..], &["--report", report, "--unseen", "0"]].concat(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(
        !std::fs::read_to_string(Path::new(report).join("check.json"))
            .unwrap()
            .contains("\"unseen\""),
        "--unseen 0 judges no unseen mission"
    );
    // A refused --unseen leaves the last report as it was, byte for byte.
    let before = common::tree_bytes(Path::new(report));
    let out = sans_with(
        &file,
        &[&args[..], &["--report", report, "--unseen", "1001"]].concat(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).contains("--unseen: 1001 missions is more than 1000"));
    // Without an outside implementation it has nothing to judge: refused, not ignored.
    let alone = [
        "check",
        "--fixtures",
        folder.to_str().unwrap(),
        "--no-plots",
        "--unseen",
        "4",
    ];
    let out = sans_with(&file, &[&alone[..], &["--report", report]].concat());
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out).contains("--unseen: it judges outside implementations"),
        "{}",
        text(&out)
    );
    let out = sans_with(
        &file,
        &[&args[..], &["--report", report, "--unseen", "many"]].concat(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).contains("'--unseen <N>'"), "{}", text(&out));
    assert!(
        common::tree_bytes(Path::new(report)) == before,
        "the report is unchanged"
    );
}

/// A program that ignores the gains it is given (the C++ port always at its defaults) agrees
/// on a fixture's defaults; where the fixture names no gain set (as a recording imported by
/// `fixture add` does not), only the unseen missions, each with its own K1…K4, catch it —
/// and every one of them does.
#[test]
fn a_program_that_ignores_its_gains_fails_on_every_unseen_mission() {
    use sans_oracle::studies::unseen::OUTSIDE_CASES;
    let (path, manifest, _) = one_fixture();
    let dir = tempfile::tempdir().unwrap();
    let fixtures = dir.path().join("fixtures");
    common::copy_tree(path.parent().unwrap(), &fixtures);
    let toml = std::fs::read_to_string(fixtures.join("fixture.toml")).unwrap();
    let without_sets = toml.split("\n[[gains]]").next().unwrap().to_string() + "\n";
    std::fs::write(fixtures.join("fixture.toml"), without_sets).unwrap();
    assert!(Manifest::read(&fixtures.join("fixture.toml"))
        .unwrap()
        .gains
        .is_empty());
    let deaf = "\"$SANS\" run --quiet --impl cpp-new --mission \"$1\" --out \"$3\" || exit 1\n";
    let file = declare(dir.path(), &[("deaf", deaf, "cpp", "new", "")]);
    let report = dir.path().join("report");
    let (code, verdicts) = check(&file, "deaf", &fixtures, &report);
    assert_eq!(code, Some(1), "{verdicts:?}");
    assert_eq!(
        verdicts,
        ["agree"],
        "the fixture's defaults alone: {}",
        manifest.name
    );
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(report.join("check.json")).unwrap()).unwrap();
    let unseen = json["unseen"].as_array().unwrap();
    assert_eq!(unseen.len() as u64, OUTSIDE_CASES);
    assert!(unseen.iter().all(|c| c["fails"] == true), "{unseen:?}");
}

/// One wrong record where the trajectory's tolerance is widest: where the original variant
/// runs without attitude feedback and with a weak K3 (K1 = K2 = 0, K3 = 0.1, K4 = 0.9), the
/// record of the second half of a last dive with the largest north tolerance (found over
/// every fixture), moved north by half that tolerance. The trajectory alone would accept it
/// (its worst ratio stays below 1); the step check rejects exactly that record, and the
/// program unaltered passes.
#[test]
fn one_wrong_record_within_the_trajectory_tolerance_fails_the_step_check() {
    use sans_oracle::judge::compare::RowTolerances;
    use sans_oracle::judge::shadow::Shadow;
    let gains = "k1=0,k2=0,k3=0.1,k4=0.9";
    let g = sans_oracle::io::gains::GainOverrides::parse(gains).unwrap();
    let (port, twin) = ("lisp-old", "ref-old:lisp");
    let class = sans_oracle::registry::must_agree(port, twin).unwrap();
    let mut widest: Option<(f64, usize, PathBuf)> = None;
    for (path, manifest) in common::fixtures() {
        let mission = common::mission_of(&path, &manifest);
        let Some(&(start, end)) = legs(&mission).last() else {
            continue;
        };
        let (a, b) = (
            common::run(port, &mission, gains),
            common::run(twin, &mission, gains),
        );
        let shadow = Shadow::of_pair_reusing(port, twin, class, &g, &mission, Some(&b));
        let tol = RowTolerances::of((port, &a), twin, class, &g, &mission, shadow.as_ref());
        for row in (start + end) / 2..end {
            let north = tol.at(row).and_then(|t| t[column::NORTH]).unwrap_or(0.0);
            if widest.as_ref().is_none_or(|w| north > w.0) {
                widest = Some((north, row, manifest.mission_path(&path).unwrap()));
            }
        }
    }
    let (north, row, mission) = widest.expect("a fixture with a submerged leg");
    let offset = north / 2.0;
    eprintln!(
        "the trajectory holds north to {north:.3e} ft at record {row} of {}",
        mission.display()
    );
    let dir = tempfile::tempdir().unwrap();
    let moved = wrapped(
        port,
        &format!("NR == {} {{ $2 = $2 + {offset:e} }}", row + 2),
    );
    let honest = wrapped(port, "");
    let file = declare(
        dir.path(),
        &[
            ("moved", &moved, "lisp", "old", ""),
            ("honest", &honest, "lisp", "old", ""),
        ],
    );
    let judged = |name: &str| {
        let impls = format!("exec:{name},{twin}");
        let args = [
            "compare",
            "--mission",
            mission.to_str().unwrap(),
            "--impls",
            &impls,
        ];
        let out = sans_with(
            &file,
            &[&args[..], &["--gains", gains, "--format", "json"]].concat(),
        );
        let json: serde_json::Value =
            serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", text(&out)));
        (out.status.code(), json["pairs"][0].clone())
    };
    let (code, pair) = judged("honest");
    assert_eq!(
        (code, pair["verdict"].as_str()),
        (Some(0), Some("agree")),
        "{pair}"
    );
    assert_eq!(
        pair["step_check"]["rows"], pair["coverage"]["records"],
        "every record stepped: {pair}"
    );
    let (code, pair) = judged("moved");
    assert_eq!(
        (code, pair["verdict"].as_str()),
        (Some(1), Some("diverged")),
        "{pair}"
    );
    assert!(
        pair["worst_ratio"].as_f64().unwrap() < 1.0,
        "the trajectory alone agrees: {pair}"
    );
    let at = &pair["step_check"]["diverged_at"];
    assert_eq!(
        (at["row"].as_u64(), at["column"].as_str()),
        (Some(row as u64), Some("north")),
        "{pair}"
    );
    assert!(
        pair["detail"]
            .as_str()
            .unwrap()
            .contains("where the reference's step from the same side's record before gives"),
        "{pair}"
    );
}
