//! `cargo +nightly fuzz run mapping`: the check in `sans_oracle::robustness::mapping`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::mapping(data));
