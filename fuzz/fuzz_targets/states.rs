//! `cargo +nightly fuzz run states`: the check in `sans_oracle::robustness::states`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::states(data));
