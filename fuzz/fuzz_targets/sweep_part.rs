//! `cargo +nightly fuzz run sweep_part`: the check in `sans_oracle::robustness::sweep_part`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::sweep_part(data));
