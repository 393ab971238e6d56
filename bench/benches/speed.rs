//! Speed targets (docs/performance.md): criterion benchmarks, never timed tests.
//! Run with `cargo bench -p sans-bench`.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use sans_oracle::implementations::{lisp_mission_data, RecordStream};
use sans_oracle::io::mission::{
    read_mission, read_mission_from, write_records, Format, MissionReader,
};
use sans_port::navigation_filter::{estimated_trajectory, initialize_filter, Variant};
use sans_port::perfect_autopilot::{
    execute_mission, initialize_mission, tag_for_gps_fix, TRAJECTORY,
};
use sans_port::{postfish, postins};

fn thesis_mission() -> sans_oracle::io::mission::Mission {
    read_mission(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join("fixtures/thesis/calm-clean/mission.dat"),
    )
    .unwrap()
}

fn simulation(c: &mut Criterion) {
    c.bench_function("sim-lisp thesis mission (3000 records)", |b| {
        b.iter(|| {
            let mut autopilot = initialize_mission(0.5, 1.0, black_box(&TRAJECTORY));
            let mut mission = execute_mission(&mut autopilot);
            tag_for_gps_fix(&mut mission);
            mission
        })
    });
}

fn io(c: &mut Criterion) {
    let mission = thesis_mission();
    let mut dat = vec![];
    write_records(Format::Dat, &mission.records, &mut dat).unwrap();
    let mut group = c.benchmark_group("mission io (3000 records)");
    group.bench_function("read traject.dat", |b| {
        b.iter(|| read_mission_from(Path::new("m.dat"), black_box(dat.as_slice())).unwrap())
    });
    group.bench_function("write traject.dat", |b| {
        let mut out = Vec::with_capacity(dat.len());
        b.iter(|| {
            out.clear();
            write_records(Format::Dat, black_box(&mission.records), &mut out).unwrap();
        })
    });
    group.finish();

    // Streaming: 40 thesis missions back to back (~22 MB), read record by record.
    let mut big = Vec::with_capacity(dat.len() * 40);
    for k in 0..40 {
        let shifted: Vec<_> = mission
            .records
            .iter()
            .map(|r| {
                let mut w = r.wide;
                w[0] += 300.0 * k as f64;
                sans_oracle::io::mission::MissionRecord::from_wide(w)
            })
            .collect();
        write_records(Format::Dat, &shifted, &mut big).unwrap();
    }
    let mut group = c.benchmark_group("mission streaming");
    group.throughput(Throughput::Bytes(big.len() as u64));
    group.sample_size(10);
    group.bench_function("stream 120000 records", |b| {
        b.iter(|| {
            let reader = MissionReader::new(Path::new("big.dat"), Format::Dat, big.as_slice());
            reader.map(|r| r.unwrap().wide[1]).sum::<f64>()
        })
    });
    group.finish();
}

fn filters(c: &mut Criterion) {
    let mission = thesis_mission();
    let data = lisp_mission_data(&mission);
    let mut group = c.benchmark_group("filters on the thesis mission");
    group.throughput(Throughput::Elements(data.len() as u64));
    group.bench_function("lisp-new (port)", |b| {
        b.iter(|| {
            let mut filter = initialize_filter(0.6, 0.0, 0.7, 0.0, 0.0, Variant::New);
            let mut last = [0.0f32; 13];
            estimated_trajectory(&mut filter, black_box(&data), &mut |s| last = s.state).unwrap();
            last
        })
    });
    group.bench_function("cpp-new (port)", |b| {
        b.iter(|| {
            let mut input = RecordStream::new(black_box(&mission.records));
            let (mut out, mut err) = (Vec::new(), Vec::new());
            let mut north = 0.0;
            let io = postfish::Io {
                input_file: &mut input,
                position_data: None,
                cout: &mut out,
                cerr: &mut err,
            };
            postfish::main(
                &["postfish", "traject.dat"],
                io,
                postins::Variant::New,
                postfish::Hooks {
                    configure: &mut |_| {},
                    after_nav_posit: &mut |nav| north = nav.ins1.posture[0],
                },
            );
            north
        })
    });
    let measurements = sans_oracle::implementations::measurements(&mission);
    group.bench_function("ref-new --profile clean (f64)", |b| {
        let semantics = sans_reference::Semantics::of(sans_reference::Profile::Clean);
        b.iter(|| {
            let mut f = sans_reference::Filter::new(
                sans_reference::Gains::defaults(sans_reference::Profile::Clean),
                sans_reference::Variant::New,
                semantics,
            );
            for m in black_box(&measurements) {
                f.step(m).unwrap();
            }
            f.state.position
        })
    });
    group.finish();
}

fn import(c: &mut Criterion) {
    // One hour of a synthetic recording: IMU and speed at 100 Hz (360 000 rows each), GPS and
    // compass at 10 Hz, truth at 20 Hz.
    let dir = tempfile::tempdir().unwrap();
    let mut imu = String::from("t,ax,ay,az,p,q,r\n");
    let mut speed = String::from("t,v\n");
    for k in 0..360_000 {
        let t = k as f64 * 0.01;
        imu += &format!("{t},0.1,0.01,-9.8,0.001,0.002,0.01\n");
        speed += &format!("{t},2.0\n");
    }
    let mut gps = String::from("t,lat,lon,yaw\n");
    for k in 0..36_000 {
        let t = k as f64 * 0.1;
        gps += &format!(
            "{t},{},{},{}\n",
            37.0 + k as f64 * 1e-7,
            -122.0,
            10.0 + k as f64 * 0.01
        );
    }
    let mut truth = String::from("t,lat,lon\n");
    for k in 0..72_000 {
        truth += &format!("{},{},-122.0\n", k as f64 * 0.05, 37.0 + k as f64 * 5e-8);
    }
    let files: Vec<std::path::PathBuf> = [
        ("imu.csv", imu),
        ("speed.csv", speed),
        ("gps.csv", gps),
        ("truth.csv", truth),
    ]
    .into_iter()
    .map(|(name, text)| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    })
    .collect();
    let mapping = r#"
origin = "synthetic hour"
licence = "CC0"
[clock]
column = "t"
[accelerations]
file = "imu.csv"
columns = ["ax", "ay", "az"]
unit = "m/s2"
frame = "forward-right-down"
[rates]
file = "imu.csv"
columns = ["p", "q", "r"]
unit = "rad/s"
frame = "forward-right-down"
[speed]
file = "speed.csv"
column = "v"
unit = "m/s"
[heading]
source = "compass"
file = "gps.csv"
column = "yaw"
unit = "deg"
convention = "compass"
[gps]
file = "gps.csv"
latitude = "lat"
longitude = "lon"
unit = "deg"
windows = [[0.0, 60.0], [1800.0, 1860.0]]
[truth]
file = "truth.csv"
kind = "latlon"
columns = ["lat", "lon"]
unit = "deg"
"#;
    let mut group = c.benchmark_group("fixture add");
    group.sample_size(10);
    group.bench_function("import one hour of 100 Hz IMU (360 000 rows)", |b| {
        b.iter(|| {
            sans_oracle::recorded::import("hour", mapping, Path::new("map.toml"), &files).unwrap()
        })
    });
    group.finish();
}

/// NMEA 0183 decoding (checksums, the `nmea` crate, HDG by hand), in MB/s of log.
fn nmea_log(c: &mut Criterion) {
    let sentence =
        |body: String| format!("${body}*{:02X}\r\n", body.bytes().fold(0u8, |a, b| a ^ b));
    let mut text = String::new();
    let mut k = 0u64;
    while text.len() < 8 << 20 {
        let (s, m) = (k % 60, (k / 60) % 60);
        text += &sentence(format!(
            "GPRMC,12{m:02}{s:02}.00,A,5030.{:06},N,00100.0000,W,3.0,0.5,150626,,,A",
            k % 1_000_000
        ));
        text += &sentence(format!(
            "GPGGA,12{m:02}{s:02}.00,5030.{:06},N,00100.0000,W,1,08,0.9,0.0,M,45.0,M,,",
            k % 1_000_000
        ));
        for _ in 0..10 {
            text += &sentence("HEHDT,0.5,T".into());
            text += &sentence("HCHDG,0.3,0.1,E,0.1,E".into());
            text += &sentence("VWVHW,0.5,T,,M,3.0,N,5.6,K".into());
        }
        k += 1;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bridge.nmea");
    std::fs::write(&path, &text).unwrap();
    let mut group = c.benchmark_group("nmea");
    group.sample_size(10);
    group.throughput(Throughput::Bytes(text.len() as u64));
    group.bench_function("decode an 8 MB marine log (GGA, RMC, HDT, HDG, VHW)", |b| {
        b.iter(|| black_box(sans_oracle::recorded::nmea::NmeaLog::read(&path, None).unwrap()))
    });
    group.finish();
}

/// `sans sweep`'s engine: 20 noisy thesis missions × 5 gain sets × 2 implementations (200
/// runs, 600 000 filter records), in filter records per second.
fn sweep(c: &mut Criterion) {
    use sans_oracle::io::simulate::{sim_lisp, Current, ThesisNoise};
    use sans_oracle::studies::sweep::{Grid, MissionSource, Sweep};
    let trajectory = sans_oracle::io::segments::thesis_trajectory();
    // The missions are made as the sweep needs them, as `sans sweep` makes them: inside the
    // measured time.
    let make = move |seed: Option<u64>| {
        let mission = sim_lisp(
            &trajectory,
            &Current::thesis_calm(),
            ThesisNoise::Thesis,
            seed.unwrap_or(0),
        )?;
        let truth = sans_oracle::io::truth::Truth::mission_fields(&mission);
        Ok((mission, truth))
    };
    let missions = MissionSource::new(
        "sim-lisp:thesis".into(),
        (0..20).map(Some).collect(),
        Box::new(make),
    );
    let records = missions.mission(0).unwrap().mission.records.len() * 20 * 5 * 2;
    let sweep = Sweep {
        implementations: vec!["lisp-new".into(), "cpp-new".into()],
        gains: Grid::parse("k1=0,0.1,0.2,0.4,0.8;k2=k1")
            .unwrap()
            .sets()
            .unwrap(),
        missions,
        definition: "bench".into(),
    };
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    group.throughput(Throughput::Elements(records as u64));
    group.bench_function(
        "200 runs of the thesis mission (600 000 filter records)",
        |b| b.iter(|| black_box(sweep.write((0, 1), &|| {}, &mut std::io::sink()).unwrap())),
    );
    group.finish();
}

/// The whole `sans run --quiet` path in process — the mission file read as it is run, the
/// state CSV written meanwhile (`run_writing_states`, as `sans run` does) —
/// for `cpp-new` on 300 000 records and `lisp-new` on 30 000 (sim-lisp missions of 100 and 10
/// of `tools/speed/whole-process.sh`'s 300-s dives). `-- "whole run"`.
fn whole_run(c: &mut Criterion) {
    use sans_oracle::implementations::{run_writing_states, RunOptions, StatesOut};
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("whole run");
    group.sample_size(10);
    for (id, dives) in [("cpp-new", 100), ("lisp-new", 10)] {
        let mut segments = vec![];
        for k in 0..dives {
            let t = 300.0 * k as f64;
            for (start, heading_rate, depth) in [
                (t, 0.0, 10.0),
                (t + 100.0, 0.02, 10.0),
                (t + 150.0, 0.0, 10.0),
                (t + 250.0, 0.0, 0.0),
            ] {
                segments.push(format!("{start},5,{heading_rate},{depth},0"));
            }
        }
        let csv = format!(
            "time,speed,heading_rate,depth,roll_rate\n{}\n{},,,,\n",
            segments.join("\n"),
            300 * dives
        );
        let trajectory =
            sans_oracle::io::segments::parse_trajectory(Path::new("t.csv"), &csv).unwrap();
        let current = sans_oracle::io::simulate::Current::thesis_calm();
        let mission = sans_oracle::io::simulate::sim_lisp(
            &trajectory,
            &current,
            sans_oracle::io::simulate::ThesisNoise::Thesis,
            1,
        )
        .unwrap();
        let path = dir.path().join(format!("{id}.dat"));
        let mut text = vec![];
        write_records(Format::Dat, &mission.records, &mut text).unwrap();
        std::fs::write(&path, text).unwrap();
        let out = dir.path().join(format!("{id}.csv"));
        group.throughput(Throughput::Elements(mission.records.len() as u64));
        group.bench_function(format!("{id}, {} records", mission.records.len()), |b| {
            b.iter(|| {
                let implementation = sans_oracle::registry::lookup(id).unwrap();
                let (_, _, states) = run_writing_states(
                    implementation.as_ref(),
                    (&path, &Default::default(), RunOptions::default()),
                    &out,
                    (&mut |_| {}, &mut |_| {}),
                )
                .unwrap();
                let StatesOut::Staged(staged) = states.unwrap() else {
                    unreachable!("a file")
                };
                staged.commit().unwrap();
            })
        });
    }
    group.finish();
}

criterion_group!(benches, simulation, io, filters, import, nmea_log, sweep, whole_run);
criterion_main!(benches);
