//! No heap allocation per sample: a counting global allocator shows that the per-sample work
//! of the ports and the reference allocates nothing, whatever the mission's length, and the LISP
//! run as `sans run` streams it nothing per block.

#[path = "it/common.rs"]
mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use sans_oracle::implementations::{
    lisp_mission_data, Implementation, LispPort, RecordStream, RunOptions,
};
use sans_oracle::io::gains::GainOverrides;
use sans_oracle::io::mission::read_mission;
use sans_oracle::io::recycled::Recycled;
use sans_oracle::io::states::{Precision, StateRow, StepKind};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    f();
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn per_sample_work_allocates_nothing() {
    // One test, so that no other test thread allocates while counting.
    let mission =
        read_mission(&common::fixture_dir().join("thesis/calm-noisy/mission.dat")).unwrap();
    let data = lisp_mission_data(&mission);

    // The LISP port over the whole mission: nothing at all.
    let n = allocations_during(|| {
        let mut filter = sans_port::navigation_filter::initialize_filter(
            0.6,
            0.0,
            0.7,
            0.0,
            0.0,
            sans_port::navigation_filter::Variant::New,
        );
        let mut last = [0.0f32; 13];
        sans_port::navigation_filter::estimated_trajectory(&mut filter, &data, &mut |s| {
            last = s.state
        })
        .unwrap();
        assert!(last[9] != 0.0);
    });
    assert_eq!(n, 0, "lisp-new allocated {n} times");

    // The reference step, in f64 (clean) and f32 (lisp): nothing.
    for profile in [
        sans_reference::Profile::Clean,
        sans_reference::Profile::Lisp,
    ] {
        let semantics = sans_reference::Semantics::of(profile);
        let measurements = sans_oracle::implementations::measurements(&mission);
        let n = allocations_during(|| {
            let mut f = sans_reference::Filter::new(
                sans_reference::Gains::defaults(profile),
                sans_reference::Variant::New,
                semantics,
            );
            for m in &measurements {
                f.step(m).unwrap();
            }
            assert!(f.state.position.x.is_finite());
        });
        assert_eq!(n, 0, "ref-new:{profile:?} allocated {n} times");
    }

    // The C++ port: its console text is a few growing buffers, the same count for a short
    // and the full mission (none per sample).
    let cpp = |records: &[sans_oracle::io::mission::MissionRecord]| {
        let mut out = Vec::with_capacity(256);
        let mut err = Vec::with_capacity(256);
        allocations_during(|| {
            let mut input = RecordStream::new(records);
            let io = sans_port::postfish::Io {
                input_file: &mut input,
                position_data: None,
                cout: &mut out,
                cerr: &mut err,
            };
            sans_port::postfish::main(
                &["postfish", "traject.dat"],
                io,
                sans_port::postins::Variant::New,
                sans_port::postfish::Hooks {
                    configure: &mut |_| {},
                    after_nav_posit: &mut |_| {},
                },
            );
        })
    };
    let short = cpp(&mission.records[..300]);
    let full = cpp(&mission.records);
    assert_eq!(
        short, full,
        "cpp-new allocations grow with the mission: {short} vs {full}"
    );

    // The LISP run with the options `sans run` gives it (no `gps.dat`, no `estimate.dat`): its rows
    // and its copy of the readings are one buffer each, so the same count for a short and the
    // full mission, however many GPS resets each has.
    let lisp = |records: &[sans_oracle::io::mission::MissionRecord]| {
        let mission = sans_oracle::io::mission::Mission {
            records: records.to_vec(),
        };
        let (port, gains) = (
            LispPort {
                variant: sans_reference::Variant::New,
                id: "lisp-new".into(),
            },
            GainOverrides::default(),
        );
        let mut resets = 0;
        let n = allocations_during(|| {
            let run = port.run(&mission, &gains, RunOptions::default()).unwrap();
            resets = run
                .states
                .rows
                .iter()
                .filter(|row| row.step == StepKind::IntegratedAndReset)
                .count();
            assert_eq!(run.artifacts.gps_log, None);
        });
        (n, resets)
    };
    lisp(&mission.records[..300]); // what a process makes once: the registry of ids, built on first use
    let (short, short_resets) = lisp(&mission.records[..300]);
    let (full, full_resets) = lisp(&mission.records);
    assert!(
        full_resets > short_resets,
        "the full mission has more GPS resets: {full_resets} vs {short_resets}"
    );
    assert_eq!(
        short, full,
        "lisp-new allocations grow with the mission: {short} vs {full}"
    );

    // The same run on blocks, as `sans run` streams them: the same count for the mission cut
    // into a few blocks and into many (the readings' copy is one vector, filled again).
    let blocks = |size: usize| {
        let mut blocks = mission
            .records
            .chunks(size)
            .map(|b| Ok(Recycled::alone(b.to_vec())))
            .collect::<Vec<_>>()
            .into_iter();
        let (port, gains) = (
            LispPort {
                variant: sans_reference::Variant::New,
                id: "lisp-new".into(),
            },
            GainOverrides::default(),
        );
        let mut handed = 0;
        let mut sink = |_: Precision, mut rows: Vec<StateRow>| {
            handed += rows.len();
            rows.clear();
            rows
        };
        let n = allocations_during(|| {
            port.run_blocks(&mut blocks, &gains, RunOptions::default(), &mut sink)
                .unwrap();
        });
        assert_eq!(handed, mission.records.len());
        n
    };
    let (few, many) = (
        blocks(mission.records.len() / 3 + 1),
        blocks(mission.records.len() / 30 + 1),
    );
    assert_eq!(
        few, many,
        "lisp-new allocates per block: {few} for 3 blocks vs {many} for 30"
    );
}
