//! The shortest-float writers and the midpoint test by bits.

use super::*;

/// The doubles' layout is ryu's (the state and mission files' since they were first
/// written): random bit patterns of every magnitude, the edges, the non-finite.
#[test]
fn shortest_f64_is_ryu() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(64);
    let edges = [
        0.0,
        -0.0,
        1e16,
        9999999999999998.0,
        1e-5,
        1e-7,
        5e-324,
        f64::MAX,
        f64::MIN_POSITIVE,
        1.5e300,
        -2.5e-300,
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
    ];
    let mut buffer = String::new();
    for x in edges.into_iter().chain((0..200_000).map(|_| f64::from_bits(rng.gen()))) {
        assert_eq!(
            shortest_f64(x, &mut buffer),
            ryu::Buffer::new().format(x),
            "{:#x}",
            x.to_bits()
        );
    }
    let mut appended = String::from("x");
    push_shortest_f64(1.5e17, &mut appended);
    assert_eq!(appended, "x1.5e17");
}

#[test]
fn shortest_f32_is_debug() {
    use rand::{Rng, SeedableRng};
    let check = |x: f32| {
        assert_eq!(shortest_f32(x, &mut String::new()), format!("{x:?}"), "{:#x}", x.to_bits())
    };
    let edges = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.1,
        290.578125f64 as f32,
        1e-4,
        9.999999e-5,
        1e16,
        9.999999e15,
        f32::MIN_POSITIVE,
        f32::MAX,
        f32::MIN,
        1e-45,
        3.0999992,
        0.080000006,
        123456790.0,
        16777216.0,
        1e10,
    ];
    for x in edges {
        check(x);
        check(x.next_up());
        check(x.next_down());
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    for _ in 0..200_000 {
        let x = f32::from_bits(rng.gen());
        if x.is_finite() {
            check(x);
        }
    }
    // Every power of ten and the values around each.
    for e in -45..39 {
        let x = format!("1e{e}").parse::<f32>().unwrap();
        for y in [x, x.next_up(), x.next_down(), -x] {
            check(y);
        }
    }
}

/// Telling a midpoint by bits gives what finding the neighbours gives, at `wide`.
fn same(wide: f64) {
    assert_eq!(
        single_reading(wide).map(f32::to_bits),
        single_reading_by_neighbours(wide).map(f32::to_bits),
        "{wide:e} {:#x}",
        wide.to_bits()
    )
}

/// `same` at `x`, at the midpoints to its neighbours and a step either side, both signs.
fn around(x: f32) {
    for neighbour in [x.next_up(), x.next_down()] {
        let midpoint = (f64::from(x) + f64::from(neighbour)) / 2.0;
        for wide in [f64::from(x), midpoint, midpoint.next_up(), midpoint.next_down()] {
            same(wide);
            same(-wide);
        }
    }
}

/// Telling a midpoint by bits gives what finding the neighbours gives: on every binade's
/// edges, on the midpoints around random `f32`s and a step either side, on random doubles
/// near and far from `f32`s, and at the range's edges (zero, subnormals, overflow).
#[test]
fn a_midpoint_is_told_by_bits() {
    use rand::{Rng, SeedableRng};
    for e in -150..=128 {
        let power = 2f64.powi(e);
        around(power as f32);
        for wide in [
            power,
            power.next_up(),
            power.next_down(),
            power * 1.5,
            f64::from((power as f32).next_down()) * 1.000_000_01,
        ] {
            same(wide);
            same(-wide);
        }
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(29);
    let mut midpoints = 0;
    for _ in 0..200_000 {
        let x = f32::from_bits(rng.gen());
        if x.is_finite() {
            around(x);
            midpoints += usize::from(
                single_reading((f64::from(x) + f64::from(x.next_up())) / 2.0).is_none(),
            );
        }
        same(f64::from_bits(rng.gen()));
        same(f64::from(x) * (1.0 + rng.gen_range(-1e-7..1e-7)));
    }
    assert!(midpoints > 100_000, "{midpoints}");
    for wide in [
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        1e-46,
        1e-40,
        f64::from(f32::MAX),
        f64::from(f32::MAX) * 1.000_000_01,
        1e39,
        f64::MAX,
        f64::INFINITY,
        f64::NAN,
    ] {
        same(wide);
        same(-wide);
    }
}
