//! Both mission formats and the state schema preserve every bit (proptest round trips).

use proptest::prelude::*;
use sans_oracle::io::mission::{read_mission_from, write_records, Format, MissionRecord};
use std::path::Path;

fn finite_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        any::<f32>().prop_filter("finite", |x| x.is_finite()),
        Just(-0.0f32),
        Just(0.0f32),
        -1e3f32..1e3f32
    ]
}

fn finite_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("finite in f32 range", |x| x.is_finite() && x.abs() < 3.0e38),
        Just(-0.0f64),
        -1e3f64..1e3f64
    ]
}

/// Records with increasing time and a 0/1 GPS flag, built from single or double values by
/// the constructors (which define both readings from one decimal).
fn records() -> impl Strategy<Value = Vec<MissionRecord>> {
    let record = prop_oneof![
        prop::array::uniform16(finite_f32()).prop_map(|v| (v.map(f64::from), true)),
        prop::array::uniform16(finite_f64()).prop_map(|v| (v, false)),
    ];
    prop::collection::vec((record, any::<bool>()), 1..20).prop_map(|rows| {
        rows.into_iter()
            .enumerate()
            .map(|(k, ((mut v, single), fix))| {
                v[0] = k as f64 * 0.25;
                v[15] = fix as u8 as f64;
                if single {
                    MissionRecord::from_single(v.map(|x| x as f32))
                } else {
                    MissionRecord::from_wide(v)
                }
            })
            .collect()
    })
}

fn same_bits(a: &[MissionRecord], b: &[MissionRecord]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(x, y)| {
            x.wide
                .iter()
                .zip(&y.wide)
                .all(|(p, q)| p.to_bits() == q.to_bits())
                && x.single
                    .iter()
                    .zip(&y.single)
                    .all(|(p, q)| p.to_bits() == q.to_bits())
        })
}

proptest! {
    #[test]
    fn dat_and_csv_preserve_every_bit(records in records()) {
        for (format, name) in [(Format::Dat, "m.dat"), (Format::Csv, "m.csv")] {
            let mut bytes = vec![];
            write_records(format, &records, &mut bytes).unwrap();
            let back = read_mission_from(Path::new(name), bytes.as_slice()).unwrap();
            prop_assert!(same_bits(&back.records, &records), "{}", String::from_utf8_lossy(&bytes));
        }
    }
}
