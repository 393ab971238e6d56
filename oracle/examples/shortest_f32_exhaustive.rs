//! Checks `mission::shortest_f32` against Rust's `{:?}` on every one of the 2³² `f32` bit
//! patterns (README "Speed"): `cargo run --release -p sans-oracle --example shortest_f32_exhaustive`.
//! Prints the number of values compared and of differences (each difference, up to 20).

use std::sync::atomic::{AtomicU64, Ordering};

fn main() {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()) as u64;
    let (checked, different) = (AtomicU64::new(0), AtomicU64::new(0));
    let started = std::time::Instant::now();
    std::thread::scope(|scope| {
        for t in 0..threads {
            let (checked, different) = (&checked, &different);
            scope.spawn(move || {
                let (mut ours, mut theirs) = (String::new(), String::new());
                let mut bits = t;
                while bits <= u64::from(u32::MAX) {
                    let x = f32::from_bits(bits as u32);
                    theirs.clear();
                    std::fmt::Write::write_fmt(&mut theirs, format_args!("{x:?}")).unwrap();
                    if sans_oracle::io::mission::shortest_f32(x, &mut ours) != theirs
                        && different.fetch_add(1, Ordering::Relaxed) < 20
                    {
                        eprintln!("{bits:#010x}: ours {ours} vs {theirs}");
                    }
                    bits += threads;
                }
                checked.fetch_add(u64::from(u32::MAX) / threads + 1, Ordering::Relaxed);
            });
        }
    });
    println!(
        "{} f32 values compared, {} different, {:.0} s",
        checked.into_inner(),
        different.into_inner(),
        started.elapsed().as_secs_f64()
    );
}
