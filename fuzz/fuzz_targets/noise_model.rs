//! `cargo +nightly fuzz run noise_model`: the check in `sans_oracle::robustness::noise_model`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::noise_model(data));
