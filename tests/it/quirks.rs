//! Each quirk of port/QUIRKS.md that a whole-mission run shows is pinned here (the others by
//! unit tests in `port/` and by the bit-exact originals test).

use crate::common;

use approx::assert_abs_diff_eq;
use common::{originals, run};
use sans_oracle::io::mission::{field, read_mission, Mission, MissionRecord};
use sans_oracle::io::segments::parse_trajectory;
use sans_oracle::io::simulate::{sim_lisp, Current, ThesisNoise};
use sans_oracle::io::states::{column, StepKind};
use sans_port::cpp_runtime::TextIstream;
use sans_port::postins::Variant;
use sans_port::postnav::{NavStep, Navigator};
use sans_port::toetypes::LatLongPosition;

fn thesis() -> Mission {
    read_mission(&originals().join("traject.dat")).unwrap()
}

/// Sets fields of records chosen by `which`, keeping both readings consistent.
fn edit(
    mission: &Mission,
    which: impl Fn(usize, &MissionRecord) -> bool,
    fields: &[(usize, f64)],
) -> Mission {
    let records = mission
        .records
        .iter()
        .enumerate()
        .map(|(k, r)| {
            if which(k, r) {
                let mut wide = r.wide;
                for &(f, v) in fields {
                    wide[f] = v;
                }
                MissionRecord::from_wide(wide)
            } else {
                *r
            }
        })
        .collect();
    Mission { records }
}

#[test]
fn c4_set_up_record_is_used_only_for_heading_and_speed() {
    let m = thesis();
    let garbled = edit(
        &m,
        |k, _| k == 0,
        &[
            (field::AX, 9.0),
            (field::AY, -9.0),
            (field::P, 3.0),
            (field::NORTH, 99.0),
        ],
    );
    for id in ["cpp-new", "cpp-old"] {
        assert!(
            run(id, &m, "").states == run(id, &garbled, "").states,
            "{id}"
        );
    }
    // The LISP integrates it, but over Δt = 0 from its zero time stamp, and a fix at time
    // stamp 0 is ignored (L7b): no effect either.
    assert!(run("lisp-new", &m, "").states == run("lisp-new", &garbled, "").states);
}

#[test]
fn c7_gps_records_imu_data_is_skipped() {
    let m = thesis();
    let garbage = [
        (field::AX, 1e6),
        (field::AY, -1e6),
        (field::AZ, 1e6),
        (field::P, 7.0),
        (field::Q, -7.0),
        (field::R, 7.0),
        (field::HEADING, 99.0),
        (field::WATER_SPEED, 1e3),
    ];
    let garbled = edit(&m, |k, r| k > 0 && r.gps_fix(), &garbage);
    for id in ["cpp-new", "cpp-old"] {
        let clean = run(id, &m, "");
        let dirty = run(id, &garbled, "");
        assert!(clean.states == dirty.states, "{id}");
        assert_eq!(clean.artifacts.script, dirty.artifacts.script, "{id}");
    }
}

#[test]
fn c7_last_time_is_not_advanced_by_a_fix() {
    let text = "0 0 0 -32.2185 0 0 0 0 1 0 0 0 0 0 0 0\n\
                0.1 0 0 -32.2185 0 0 0 0 1 0 0 0 0 0 0 0\n\
                0.2 0 0 -32.2185 0 0 0 0 1 5 5 0 0 0 0 1\n\
                0.3 0 0 -32.2185 0 0 0 0 1 0 0 0 0 0 0 0\n";
    let mut input = TextIstream::new(text);
    let mut nav = Navigator::new(&mut input, None, Variant::New);
    let (mut cout, mut cerr) = (vec![], vec![]);
    nav.initialize_navigator(&mut cout);
    let mut position = LatLongPosition::default();
    nav.nav_posit(&mut position, &mut cerr);
    nav.nav_posit(&mut position, &mut cerr);
    assert_eq!(nav.last_step, Some(NavStep::Gps));
    assert_eq!(nav.ins1.last_time, 0.1, "the fix does not advance lastTime");
    nav.nav_posit(&mut position, &mut cerr);
    // The next record integrates over the 0.2 s gap.
    assert_eq!(nav.ins1.elapsed_time, (0.1f64 + (0.3 - 0.1)) as f32);
}

#[test]
fn c8_inclination_error_leaves_the_state_and_writes_accelerations() {
    let m = thesis();
    let steep = edit(&m, |k, _| k == 500, &[(field::AY, 40.0)]);
    let r = run("cpp-new", &steep, "");
    let rows = &r.states.rows;
    assert_eq!(rows[500].step, StepKind::Skipped);
    assert_eq!(
        rows[500].values[1..],
        rows[499].values[1..],
        "state unchanged"
    );
    assert_eq!(
        rows.iter().filter(|r| r.step == StepKind::Skipped).count(),
        1
    );
    let script = String::from_utf8(r.artifacts.script.unwrap()).unwrap();
    let line = script.lines().nth(500).unwrap();
    assert!(
        line.starts_with("500 ") && line.contains(" 40 I "),
        "the accelerations as the position: {line}"
    );
    assert!(r.events.iter().any(|e| matches!(e, sans_oracle::implementations::Event::InclinationError { indices } if indices == &[500])));
    assert!(
        String::from_utf8(r.artifacts.console_err)
            .unwrap()
            .matches("Inclination error!")
            .count()
            == 2,
        "once here, once past the end"
    );
}

#[test]
fn c8_a_steep_banked_turn_triggers_the_inclination_error() {
    // Roll to 1.5 rad in a hard turn: u·r − g cosθ sinφ exceeds g.
    let t = parse_trajectory(
        std::path::Path::new("steep.csv"),
        "time,speed,heading_rate,depth,roll_rate\n0,3,0,0,0\n1,3,-0.5,0,0.5\n4,3,-0.5,0,0\n8,,,,\n",
    )
    .unwrap();
    let mission = sim_lisp(&t, &Current::thesis_calm(), ThesisNoise::None, 0).unwrap();
    let r = run("cpp-new", &mission, "");
    assert!(
        r.states.rows.iter().any(|r| r.step == StepKind::Skipped),
        "no inclination error"
    );
    // The LISP meets the same geometry as a complex asin (L8) and stops.
    assert!(run("lisp-new", &mission, "").failure.is_some());
}

#[test]
fn c8_unchecked_x_incline_gives_nan_and_an_event() {
    let m = thesis();
    let bad = edit(&m, |k, _| k == 500, &[(field::AX, 40.0)]);
    let r = run("cpp-new", &bad, "");
    assert!(r.states.rows[500].values[column::PITCH].unwrap().is_nan());
    assert!(r.events.iter().any(|e| e.is_error()));
}

#[test]
fn c9_the_read_past_the_end_depends_on_the_final_line_break() {
    for (text, reread) in [
        (
            "0 0 0 -32.2185 0 0 0 0 1 0 0 0 0 0 0 0\n0.1 0 0 -32.2185 0 0 0 0 1 0 0 0 0 0 0 0\n",
            true,
        ),
        (
            "0 0 0 -32.2185 0 0 0 0 1 0 0 0 0 0 0 0\n0.1 0 0 -32.2185 0 0 0 0 1 0 0 0 0 0 0 0",
            false,
        ),
    ] {
        let mut input = TextIstream::new(text);
        let mut script = vec![];
        let mut nav = Navigator::new(&mut input, Some(&mut script), Variant::New);
        let (mut cout, mut cerr) = (vec![], vec![]);
        nav.initialize_navigator(&mut cout);
        let mut position = LatLongPosition::default();
        let mut calls = 0;
        while nav.nav_posit(&mut position, &mut cerr) {
            calls += 1;
        }
        assert_eq!(nav.read_past_end, reread);
        assert_eq!(calls, 1 + reread as usize);
    }
}

#[test]
fn l11_heading_innovation_is_not_wrapped() {
    // A compass that reads ψ + 2π from record 1000 on: the same direction, but both filters
    // chase the 2π step instead of ignoring it.
    let m = thesis();
    let two_pi = std::f64::consts::TAU;
    let shifted = Mission {
        records: m
            .records
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let mut wide = r.wide;
                if k >= 1000 {
                    wide[field::HEADING] += two_pi;
                }
                MissionRecord::from_wide(wide)
            })
            .collect(),
    };
    for id in ["lisp-new", "cpp-new"] {
        let a = run(id, &m, "");
        let b = run(id, &shifted, "");
        let (ha, hb) = (
            a.states.rows[1100].values[column::HEADING].unwrap(),
            b.states.rows[1100].values[column::HEADING].unwrap(),
        );
        assert_abs_diff_eq!(hb - ha, two_pi, epsilon = 0.05);
        let (na, nb) = (
            a.states.rows[1100].values[column::NORTH].unwrap(),
            b.states.rows[1100].values[column::NORTH].unwrap(),
        );
        assert!(
            (na - nb).abs() > 0.02,
            "{id}: the spin through a full turn moves the track ({na} vs {nb})"
        );
    }
}

#[test]
fn l7_first_record_fix_is_ignored_and_gps_records_are_integrated_then_reset() {
    let m = thesis();
    let r = run("lisp-new", &m, "");
    assert!(m.records[0].gps_fix());
    assert_eq!(
        r.states.rows[0].step,
        StepKind::Integrated,
        "time stamp 0: no reset"
    );
    assert_eq!(r.states.rows[10].step, StepKind::IntegratedAndReset);
    // The reset puts the true position in; the current increments by (k4·error)/interval.
    assert_eq!(
        r.states.rows[10].values[column::NORTH].unwrap() as f32,
        m.records[10].single[field::NORTH]
    );
}

/// Every Rust source of the repository (not `target/`), with its path.
fn sources() -> Vec<(std::path::PathBuf, String)> {
    fn walk(dir: &std::path::Path, out: &mut Vec<(std::path::PathBuf, String)>) {
        for entry in std::fs::read_dir(dir).unwrap().flatten() {
            let path = entry.path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push((path.clone(), std::fs::read_to_string(&path).unwrap()));
            }
        }
    }
    let mut out = vec![];
    for dir in ["port/src", "reference/src", "oracle/src", "src", "tests"] {
        walk(&common::root().join(dir), &mut out);
    }
    out
}

/// QUIRKS.md's rows: id and the "pinned by" cell.
fn quirk_rows() -> Vec<(String, String)> {
    let text = std::fs::read_to_string(common::root().join("port/QUIRKS.md")).unwrap();
    text.lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| id ") && !l.starts_with("|--"))
        .map(|l| {
            let id = l[2..].split(' ').next().unwrap().to_string();
            let pinned = l
                .trim_end()
                .trim_end_matches('|')
                .rsplit(" | ")
                .next()
                .unwrap()
                .trim()
                .to_string();
            (id, pinned)
        })
        .collect()
}

#[test]
fn every_quirk_marker_has_a_row_and_every_row_a_marker_and_existing_tests() {
    let sources = sources();
    let marker = quirk_markers(&sources);
    let rows = quirk_rows();
    assert!(!rows.is_empty(), "QUIRKS.md has rows");
    let ids: std::collections::BTreeSet<&str> = rows.iter().map(|(id, _)| id.as_str()).collect();
    let unlisted: Vec<_> = marker
        .iter()
        .filter(|(id, _)| !ids.contains(id.as_str()))
        .collect();
    assert!(
        unlisted.is_empty(),
        "QUIRK markers without a QUIRKS.md row: {unlisted:?}"
    );
    let functions: std::collections::BTreeSet<String> = sources
        .iter()
        .flat_map(|(_, text)| {
            text.split("fn ").skip(1).map(|rest| {
                rest.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .next()
                    .unwrap()
                    .to_string()
            })
        })
        .collect();
    for (id, pinned) in &rows {
        let tests: Vec<&str> = pinned
            .split('`')
            .skip(1)
            .step_by(2)
            .filter(|t| {
                t.contains('_')
                    && t.chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || "_:*".contains(c))
            })
            .collect();
        for test in &tests {
            let name = test.rsplit("::").next().unwrap();
            let found = match name.strip_suffix('*') {
                Some(prefix) => functions.iter().any(|f| f.starts_with(prefix)),
                None => functions.contains(name),
            };
            assert!(
                found,
                "QUIRKS.md row {id} names `{test}`, which is no function of the repository"
            );
        }
        let has_marker = marker.iter().any(|(m, _)| m == id);
        let has_test = !tests.is_empty() || pinned.contains("originals");
        // A quirk with no observable effect (a build fix, an unused declaration) says so with
        // `—` instead of a test: nothing can pin it.
        let unobservable = pinned.starts_with('—');
        assert!(
            has_marker,
            "QUIRKS.md row {id} has no QUIRK({id}) marker in the code"
        );
        assert!(
            has_test || unobservable,
            "QUIRKS.md row {id} names no pinning test (nor `—`, no observable effect)"
        );
    }
}

/// Every `QUIRK(id)` marker: id and the file it is in.
fn quirk_markers(sources: &[(std::path::PathBuf, String)]) -> Vec<(String, std::path::PathBuf)> {
    let mut out = vec![];
    for (path, text) in sources {
        for rest in text.split("QUIRK(").skip(1) {
            let id = rest.split(')').next().unwrap();
            let well_formed = !id.is_empty()
                && id.len() <= 6
                && id.chars().all(|c| c.is_ascii_alphanumeric())
                && id.starts_with(|c: char| c.is_ascii_uppercase());
            if well_formed {
                out.push((id.to_string(), path.clone()));
            }
        }
    }
    out
}

/// Every name ARCHITECTURE.md's trace table cites exists: each backticked path's last segment
/// is a word of the workspace's sources, each `NAME.rs` a file, each module a file or folder —
/// so a rename cannot leave the table pointing nowhere.
#[test]
fn every_name_in_the_trace_table_exists() {
    let root = common::root();
    let text = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let table = text.split("## Trace table").nth(1).expect("a trace table");
    let mut sources = String::new();
    let mut files = std::collections::BTreeSet::new();
    let mut stack: Vec<std::path::PathBuf> = [
        "port/src",
        "reference/src",
        "oracle/src",
        "tests",
        "examples",
    ]
    .iter()
    .map(|d| root.join(d))
    .collect();
    while let Some(dir) = stack.pop() {
        for path in std::fs::read_dir(&dir)
            .into_iter()
            .flatten()
            .flatten()
            .map(|e| e.path())
        {
            files.insert(path.file_name().unwrap().to_string_lossy().into_owned());
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                sources += &std::fs::read_to_string(&path).unwrap();
            }
        }
    }
    let word = |w: &str| {
        sources.match_indices(w).any(|(at, _)| {
            let before = sources[..at]
                .chars()
                .next_back()
                .is_none_or(|c| !c.is_alphanumeric() && c != '_');
            let after = sources[at + w.len()..]
                .chars()
                .next()
                .is_none_or(|c| !c.is_alphanumeric() && c != '_');
            before && after
        })
    };
    let mut checked = 0;
    for row in table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| seed"))
    {
        for name in row.split('`').skip(1).step_by(2) {
            if let Some(file) = name
                .strip_suffix(".rs")
                .filter(|f| f.chars().all(|c| c.is_alphanumeric() || c == '_'))
            {
                assert!(
                    files.contains(name),
                    "the trace table cites `{name}`, but there is no {file}.rs"
                );
                checked += 1;
                continue;
            }
            if !name
                .chars()
                .all(|c| c.is_alphanumeric() || c == '_' || c == ':')
                || !name.contains("::")
            {
                continue;
            }
            let parts: Vec<&str> = name.split("::").collect();
            let last = parts.last().unwrap();
            assert!(
                word(last),
                "the trace table cites `{name}`, but `{last}` is nowhere in the sources"
            );
            let module = parts[0];
            if module.chars().next().is_some_and(|c| c.is_lowercase())
                && !["sans_reference", "sans_port", "sans_oracle"].contains(&module)
            {
                assert!(
                    files.contains(&format!("{module}.rs")) || files.contains(module),
                    "the trace table cites `{name}`, but there is no module `{module}`"
                );
            }
            checked += 1;
        }
    }
    eprintln!("{checked} names of the trace table exist");
    assert!(
        checked > 20,
        "the trace table names the code it traces ({checked})"
    );
}
