//! `cargo +nightly fuzz run import`: the check in `sans_oracle::robustness::import`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::import(data));
