//! One check per reader, shared by the `cargo fuzz` targets (`fuzz/`) and the bounded property
//! tests in `cargo test` (`tests/it/robustness.rs`): any input either reads, with every value
//! finite, or is refused with an error that names the file (and its line when the error is on
//! one); nothing panics. Each check panics — which the fuzzer and proptest report — when that
//! contract is broken.

use std::path::Path;

use crate::io::gains::GainOverrides;
use crate::io::mission::{read_mission_from, Format, Mission};
use crate::io::segments::{parse_trajectory, MAX_MISSION_SECONDS};
use crate::io::simulate::{sim_lisp, sim_ref, Current, ThesisNoise};

/// An error message must start with the file it is about.
fn names_file(message: &str, file: &str) {
    assert!(message.starts_with(file), "the error does not name {file}: {message}");
}

/// The mission reader, in both formats.
pub fn mission(data: &[u8]) {
    for (name, format) in [("fuzz.dat", Format::Dat), ("fuzz.csv", Format::Csv)] {
        let read = read_mission_from(Path::new(name), data);
        if let Some(fast) = crate::io::mission::read_fast(format, data, data.len() as u64) {
            assert_eq!(read.as_ref().map(|m| &m.records), Ok(&fast), "{format:?}: the whole-file reader's fast path read what the streaming reader does not");
        }
        match read {
            Ok(m) => {
                assert!(
                    m.records.iter().all(|r| r.wide.iter().all(|v| v.is_finite())
                        && r.single.iter().all(|v| v.is_finite())),
                    "{format:?}: a non-finite value was read"
                );
            }
            Err(e) => {
                let text = e.to_string();
                names_file(&text, name);
                let lines = data.iter().filter(|b| **b == b'\n').count() + 1;
                assert!(e.line <= lines, "line {} of a {lines}-line input: {text}", e.line);
                if e.line > 0 {
                    assert!(text.starts_with(&format!("{name}:{}", e.line)), "{text}");
                }
            }
        }
    }
}

/// The streamed reading of a mission file (`sans run`'s, `mission::stream_mission`), in
/// chunks of 64 bytes so that a short input's lines go through many blocks, the fast path's
/// first doubt and the streaming reader's take-over past what was handed: the records of the
/// whole-file reader, or those the streaming reader reads before its error, then that error.
pub fn stream(data: &[u8]) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    for name in ["fuzz.dat", "fuzz.csv"] {
        let path = dir.path().join(name);
        std::fs::write(&path, data).expect("the input written");
        let streamed = crate::io::mission::stream_mission_in(&path, 64, |blocks| {
            let mut records = vec![];
            for block in blocks {
                match block {
                    Ok(block) => records.extend_from_slice(&block),
                    Err(error) => return (records, Some(error)),
                }
            }
            (records, None)
        });
        let streamed = streamed.expect("the format is the name's");
        match crate::io::mission::read_mission(&path) {
            Ok(mission) => assert_eq!(
                streamed,
                (mission.records, None),
                "{name}: the streamed records are not the read ones"
            ),
            Err(error) => {
                let before: Vec<_> = crate::io::mission::MissionReader::open(&path)
                    .expect("the file opens")
                    .map_while(Result::ok)
                    .collect();
                assert_eq!(
                    streamed,
                    (before, Some(error)),
                    "{name}: the streamed reading did not end with the reader's records and error"
                );
            }
        }
    }
}

/// The state-trajectory reader.
pub fn states(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Err(e) = crate::io::states::parse_states(Path::new("fuzz.csv"), text) {
        names_file(&format!("{e:#}"), "fuzz.csv");
    }
}

/// The trajectory reader, and both generators on any short trajectory it accepts.
pub fn trajectory(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match parse_trajectory(Path::new("fuzz.csv"), text) {
        Err(e) => names_file(&format!("{e:#}"), "fuzz.csv"),
        Ok(segments) => {
            let end = segments.last().map(|s| s.time).unwrap_or(0.0);
            assert!(end.abs() <= MAX_MISSION_SECONDS, "a closing time of {end} s was accepted");
            if end > 0.0 && end <= 30.0 {
                let current = Current::thesis_calm();
                finite_or_refused(sim_lisp(&segments, &current, ThesisNoise::None, 0));
                finite_or_refused(sim_ref(
                    &segments,
                    &current,
                    &Default::default(),
                    sans_reference::simulator::Clock::Exact,
                ));
            }
        }
    }
}

fn finite_or_refused(mission: anyhow::Result<Mission>) {
    if let Ok(m) = mission {
        assert!(
            m.records.iter().all(|r| r.wide.iter().all(|v| v.is_finite())),
            "a generator wrote a non-finite record"
        );
    }
}

/// `--gains`: parsed or refused, never a panic; accepted gains run a filter on a short
/// mission without panicking.
pub fn gains(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(g) = GainOverrides::parse(text) {
        let mission = short_mission();
        for id in ["lisp-new", "cpp-old", "ref-new:clean"] {
            let implementation = crate::registry::lookup(id).expect("a registered id");
            let _ = implementation.run(&mission, &g, Default::default());
        }
    }
}

/// A sensor-noise model: parsed and validated, and a valid one drives `sim-ref`.
pub fn noise_model(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(model) = toml::from_str::<sans_reference::noise::NoiseModel>(text) else { return };
    if model.validate().is_ok() {
        let segments = crate::io::segments::parse_trajectory(
            Path::new("t.csv"),
            "time,speed,heading_rate,depth,roll_rate\n0,2,0.01,0,0\n20,,,,\n",
        )
        .expect("a valid trajectory");
        finite_or_refused(sim_ref(
            &segments,
            &Current::thesis_calm(),
            &model,
            sans_reference::simulator::Clock::Exact,
        ));
    }
}

/// A `fixture add` mapping: parsed or refused.
pub fn mapping(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let _ = toml::from_str::<crate::recorded::mapping::Mapping>(text);
}

/// `fixture add` on a small recording whose IMU file is `data` (the other streams valid):
/// imported with finite records, or refused naming a file, the mapping or the span.
pub fn import(data: &[u8]) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let write = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).expect("written");
        p
    };
    let mut speed = String::from("t,v\n");
    let mut gps = String::from("t,lat,lon,heading\n");
    for k in 0..=40 {
        let t = k as f64 * 0.05;
        speed += &format!("{t},1.5\n");
        gps += &format!("{t},{},8.0,{}\n", 47.0 + k as f64 * 1e-7, 10.0 + k as f64 * 0.1);
    }
    let files = vec![
        write("imu.csv", data),
        write("speed.csv", speed.as_bytes()),
        write("gps.csv", gps.as_bytes()),
    ];
    let mapping = "origin = \"fuzz\"\nlicence = \"CC0\"\n[clock]\ncolumn = \"t\"\n[accelerations]\nfile = \"imu.csv\"\ncolumns = [\"ax\", \"ay\", \"az\"]\nunit = \"m/s2\"\nframe = \"frd\"\n[rates]\nfile = \"imu.csv\"\ncolumns = [\"p\", \"q\", \"r\"]\nunit = \"rad/s\"\naxes = [\"+x\", \"-y\", \"-z\"]\n[speed]\nfile = \"speed.csv\"\ncolumn = \"v\"\nunit = \"m/s\"\n[heading]\nsource = \"compass\"\nfile = \"gps.csv\"\ncolumn = \"heading\"\nunit = \"deg\"\nconvention = \"compass\"\n[gps]\nfile = \"gps.csv\"\nlatitude = \"lat\"\nlongitude = \"lon\"\nunit = \"deg\"\nwindows = [[0.0, 1.0]]\n";
    match crate::recorded::import("fuzz", mapping, Path::new("map.toml"), &files) {
        Ok(imported) => assert!(
            imported.mission.records.iter().all(|r| r.wide.iter().all(|v| v.is_finite())),
            "a non-finite record was imported"
        ),
        Err(e) => {
            let text = format!("{e:#}");
            assert!(
                text.contains("imu.csv")
                    || text.contains("mapping")
                    || text.contains("span")
                    || text.contains("GPS fix"),
                "an error that names nothing: {text}"
            );
        }
    }
}

/// A mission of two seconds at rest, 20 records: the one the gains, truth and outside-result
/// checks run or match against.
pub fn short_mission() -> Mission {
    Mission::from_fn(20, |k| crate::io::mission::level_record(k as f64 * 0.1, k % 10 == 0))
}

/// One `sweep merge` part: merged or refused, never a panic; an error about one of its rows
/// names the part; a merged part merges again to itself.
pub fn sweep_part(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match crate::studies::sweep::merge(&[("fuzz.csv".into(), text.to_string())]) {
        Ok(merged) => assert_eq!(
            crate::studies::sweep::merge(&[("again.csv".into(), merged.clone())]).ok().as_ref(),
            Some(&merged),
            "a merged sweep does not merge to itself"
        ),
        Err(e) => {
            let message = format!("{e:#}");
            assert!(!message.is_empty());
        }
    }
}

/// An `implementations.toml`: read, or refused naming the file.
pub fn declarations(data: &[u8]) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("implementations.toml");
    std::fs::write(&path, data).expect("written");
    if let Err(e) = crate::implementations::outside::read_declarations(&path) {
        let message = format!("{e:#}");
        assert!(
            message.contains(&path.display().to_string()),
            "the error does not name the file: {message}"
        );
    }
}

/// The study flags `--grid`, `--seeds` and `--shard`: parsed within their limits, or refused
/// naming the flag.
pub fn sweep_flags(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match crate::studies::sweep::Grid::parse(text) {
        Ok(grid) => {
            assert!(
                grid.count() <= crate::studies::sweep::MAX_GAIN_SETS,
                "{} gain sets accepted",
                grid.count()
            );
            if let Err(e) = grid.sets() {
                panic!("a grid that parsed cannot be expanded: {e:#}");
            }
        }
        Err(e) => assert!(e.to_string().starts_with("--grid"), "{e}"),
    }
    match crate::studies::sweep::parse_seeds(text) {
        Ok(seeds) => assert!(!seeds.is_empty() && seeds.len() <= 1_000_000),
        Err(e) => assert!(e.to_string().starts_with("--seeds"), "{e}"),
    }
    match crate::studies::sweep::parse_shard(text) {
        Ok((k, n)) => assert!(k < n),
        Err(e) => assert!(e.to_string().starts_with("--shard"), "{e}"),
    }
}

/// A fixture's truth file, read and matched to a two-second mission by time: every position
/// finite and every mission record from the first to the last spanned, or refused naming the
/// file (and its line when the error is on one: within the file).
pub fn truth(data: &[u8]) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("truth.csv");
    std::fs::write(&path, data).expect("written");
    let file = path.display().to_string();
    let lines = data.iter().filter(|b| **b == b'\n').count() + 1;
    let read = crate::io::truth::read_truth(&path)
        .and_then(|rows| crate::io::truth::Truth::aligned(&path, &rows, &short_mission()));
    match read {
        Ok(truth) => {
            let known: Vec<_> = truth.positions.iter().flatten().collect();
            assert!(
                known.iter().all(|(n, e)| n.is_finite() && e.is_finite()),
                "a non-finite truth"
            );
            let spans = truth.positions.first().is_some_and(Option::is_some)
                && truth.positions.last().is_some_and(Option::is_some);
            assert!(spans, "a truth that does not span the mission was accepted");
        }
        Err(e) => {
            let message = format!("{e:#}");
            names_file(&message, &file);
            if let Some(line) = message[file.len()..].strip_prefix(':').and_then(|r| {
                r.split(|c: char| !c.is_ascii_digit()).next().and_then(|n| n.parse::<usize>().ok())
            }) {
                assert!(
                    line >= 1 && line <= lines,
                    "line {line} of a {lines}-line truth: {message}"
                );
            }
        }
    }
}

/// A fixture manifest: read within its limits (at most `MAX_GAIN_SETS` gain sets, each named
/// once with valid gains; a coverage in (0, 1]), or refused naming the file.
pub fn manifest(data: &[u8]) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("fixture.toml");
    std::fs::write(&path, data).expect("written");
    match crate::io::manifest::Manifest::read(&path) {
        Ok(m) => {
            assert!(
                m.gains.len() <= crate::io::manifest::MAX_GAIN_SETS,
                "{} gain sets",
                m.gains.len()
            );
            assert!(m.coverage.is_none_or(|c| c > 0.0 && c <= 1.0), "coverage {:?}", m.coverage);
            let mut names = std::collections::HashSet::new();
            for set in &m.gains {
                assert!(names.insert(set.name.clone()), "`{}` twice", set.name);
                assert!(
                    set.gains().is_ok(),
                    "`{}`: gains that do not parse were accepted",
                    set.name
                );
            }
        }
        Err(e) => names_file(&format!("{e:#}"), &path.display().to_string()),
    }
}

/// An outside program's states file, judged against [`short_mission`] as every command judges
/// one: refused naming the file, or one row per record at its record's time (exactly, or as
/// the single-float a LISP-precision program reads it) — fewer rows a run that stopped where
/// they end, more rows or another time an error naming the program.
pub fn outside_result(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(rows) = crate::io::states::parse_states(Path::new("fuzz.csv"), text) else { return };
    let mission = short_mission();
    match crate::implementations::outside::one_row_per_record("exec:fuzz", &rows, &mission) {
        Ok(stopped) => {
            assert!(rows.len() <= mission.records.len(), "{} rows accepted", rows.len());
            for (row, record) in rows.iter().zip(&mission.records) {
                let (t, r) = (row.time(), record.time());
                assert!(t == r || t as f32 == r as f32, "a row at {t} accepted for {r}");
            }
            let expected = (rows.len() < mission.records.len()).then_some(rows.len());
            assert_eq!(stopped.map(|f| f.index), expected, "where the run stopped");
        }
        Err(e) => {
            let message = format!("{e:#}");
            assert!(
                message.starts_with("exec:fuzz"),
                "the error does not name the program: {message}"
            );
        }
    }
}
