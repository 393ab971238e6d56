//! `cargo +nightly fuzz run mission`: the check in `sans_oracle::robustness::mission`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::mission(data));
