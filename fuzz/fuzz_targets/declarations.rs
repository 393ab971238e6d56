//! `cargo +nightly fuzz run declarations`: the check in `sans_oracle::robustness::declarations`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::declarations(data));
