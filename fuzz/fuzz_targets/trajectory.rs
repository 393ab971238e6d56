//! `cargo +nightly fuzz run trajectory`: the check in `sans_oracle::robustness::trajectory`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::trajectory(data));
