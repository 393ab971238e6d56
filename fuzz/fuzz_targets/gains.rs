//! `cargo +nightly fuzz run gains`: the check in `sans_oracle::robustness::gains`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::gains(data));
