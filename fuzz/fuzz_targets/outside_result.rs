//! `cargo +nightly fuzz run outside_result`: the check in `sans_oracle::robustness::outside_result`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| sans_oracle::robustness::outside_result(data));
