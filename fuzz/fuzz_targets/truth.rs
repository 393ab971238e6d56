//! `cargo +nightly fuzz run truth`: the check in `sans_oracle::robustness::truth`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::truth(data));
