//! `cargo +nightly fuzz run stream -O`: the check in `sans_oracle::robustness::stream` (the
//! streamed reading of a mission file). `stream_mission` reads on the caller's thread, so an
//! input starts no thread (until the twelfth stop one did, and LeakSanitizer counted glibc's
//! registration of its thread-locals as a leak: it ran with `-detect_leaks=0`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::stream(data));
