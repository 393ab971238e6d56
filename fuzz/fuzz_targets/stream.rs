//! `cargo +nightly fuzz run stream -O -- -detect_leaks=0`: the check in
//! `sans_oracle::robustness::stream` (the streamed reading of a mission file). Every input
//! starts the reader thread of `stream_mission`, and LeakSanitizer counts glibc's registration
//! of an exited thread's thread-locals as a leak, hence `-detect_leaks=0`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::stream(data));
