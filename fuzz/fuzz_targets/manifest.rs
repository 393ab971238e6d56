//! `cargo +nightly fuzz run manifest`: the check in `sans_oracle::robustness::manifest`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::manifest(data));
