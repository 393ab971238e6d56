//! `cargo +nightly fuzz run sweep_flags`: the check in `sans_oracle::robustness::sweep_flags`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::sweep_flags(data));
