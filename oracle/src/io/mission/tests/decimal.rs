//! The decimal readers: the short and typical paths, exponents, double-double powers of ten
//! and the single-precision reading.

use super::*;

/// The short-decimal path gives std's readings of every token it takes (random digit
/// strings around its limits: 2⁵³ and 2²⁴ significands, 22 and 10 digits after the point),
/// takes the typical mission field, and leaves everything else to the general parser.
#[test]
fn short_decimals_are_read_as_std_reads_them() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(53);
    let (mut taken, mut single_fast) = (0, 0);
    for _ in 0..200_000 {
        let digits = random_digits(&mut rng, 20);
        let point = rng.gen_range(0..=digits.len());
        let sign = if rng.gen_bool(0.5) { "-" } else { "" };
        let text = format!("{sign}{}.{}", &digits[..point], &digits[point..]);
        let text = if rng.gen_bool(0.1) { format!("{sign}{digits}") } else { text };
        let Some((wide, single, used)) = short_decimal(format!("{text} 1").as_bytes()) else {
            continue;
        };
        // At the end of a line (fewer than eight bytes left for the last digits) the same.
        assert_eq!(short_decimal(text.as_bytes()), Some((wide, single, used)), "{text}");
        taken += 1;
        assert_eq!(used, text.len(), "{text}");
        assert_eq!(wide.to_bits(), text.parse::<f64>().unwrap().to_bits(), "{text}");
        assert_eq!(single.to_bits(), text.parse::<f32>().unwrap().to_bits(), "{text}");
        single_fast +=
            usize::from(digits.trim_start_matches('0').len() <= 7 && digits.len() - point <= 10);
    }
    assert!(taken > 100_000 && single_fast > 10_000, "{taken} {single_fast}");
    // Small significands with more than ten digits after the point: the f32 is not one
    // division there (10¹¹ is not an f32), so it comes from the f64.
    for (text, value) in [
        ("4.970373", 4.970373),
        ("-0.0009656013", -0.0009656013),
        ("-0.0", -0.0),
        ("5.", 5.0),
        (".5", 0.5),
        ("9007199254740991", 9007199254740991.0),
        ("0.16777217", 0.16777217),
        ("0.00000000001", 0.00000000001),
        ("-0.000000000012345", -0.000000000012345),
        ("0.0000000000000003", 0.0000000000000003),
    ] {
        let (wide, single, _) = short_decimal(text.as_bytes()).unwrap();
        assert_eq!(
            (wide.to_bits(), single.to_bits()),
            (f64::to_bits(value), (text.parse::<f32>().unwrap()).to_bits()),
            "{text}"
        );
    }
}

/// A random token for the typical path: digits with maybe a point, an exponent (30 %), a
/// stray byte (20 %) and a sign (50 %); and the byte that ends it.
fn random_token(rng: &mut impl rand::Rng) -> (Vec<u8>, bool, bool, u8) {
    let digits = random_digits(rng, 17);
    let point = rng.gen_range(0..=digits.len() + 1);
    let mut token = digits.into_bytes();
    if point <= token.len() {
        token.insert(point, b'.');
    }
    let exponent = rng.gen_bool(0.3);
    if exponent {
        token.push([b'e', b'E'][rng.gen_range(0..2)]);
        token.extend(["", "-", "+"][rng.gen_range(0..3)].bytes());
        token.extend(random_digits(rng, 5).bytes());
    }
    if rng.gen_bool(0.2) {
        let at = rng.gen_range(0..=token.len());
        let stray = b"eE+-.x\xff\xb5\x00/:";
        token.insert(at, stray[rng.gen_range(0..stray.len())]);
    }
    let negative = rng.gen_bool(0.5);
    if negative {
        token.insert(0, b'-');
    }
    let ends = b"  \t\r\n\x0b\x0c\x00\x01!1-";
    let end = ends[rng.gen_range(0..ends.len())];
    (token, exponent, negative, end)
}

/// The typical path reads every plain token of up to 15 bytes after its sign (and with
/// fewer than 2⁵³ as its digits) as the short path does, and reads nothing else: random
/// tokens with stray bytes (exponents, signs, second points, letters, bytes outside ASCII —
/// 0xB5 among them, which either half of the digit test alone would take) and random ends
/// (whitespace, control bytes, more text), with the 17 bytes it reads.
#[test]
fn the_typical_path_reads_as_the_short_path() {
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let (mut plain, mut taken) = (0, 0);
    for _ in 0..300_000 {
        let (token, exponent, negative, end) = random_token(&mut rng);
        let text = [&token[..], &[end], b"0123456789 0123456789"].concat();
        let typical = typical_decimal(&text, 0);
        let short = short_decimal(&text);
        // A token without an exponent of at most 15 bytes after its sign is read here
        // exactly when the short path reads it.
        if !token.iter().any(|b| matches!(b, b'e' | b'E'))
            && token.len() - usize::from(text[0] == b'-') <= 15
            && end.is_ascii_whitespace()
        {
            assert_eq!(
                typical.map(|(read, _)| read),
                short,
                "{:?}",
                String::from_utf8_lossy(&text)
            );
        }
        if let Some((read, spaces)) = typical {
            assert_eq!(Some(read), short, "{:?}", String::from_utf8_lossy(&text));
            // The 16 bytes after the sign are what it looks at (a stray `-` is a sign too).
            let after = &text[read.2..usize::from(text[0] == b'-') + 16];
            assert_eq!(
                spaces,
                after.iter().take_while(|b| **b == b' ').count(),
                "{:?}",
                String::from_utf8_lossy(&text)
            );
            taken += 1;
        }
        let unsigned = &token[usize::from(negative)..];
        let is_plain = unsigned.iter().filter(|b| **b == b'.').count() <= 1
            && unsigned.iter().all(|b| b.is_ascii_digit() || *b == b'.')
            && unsigned.iter().any(u8::is_ascii_digit);
        let small = unsigned
            .iter()
            .filter(|b| b.is_ascii_digit())
            .fold(0u128, |m, b| m * 10 + u128::from(b - b'0'))
            < 1 << 53;
        if is_plain && small && !exponent && unsigned.len() <= 15 && end.is_ascii_whitespace() {
            assert!(typical.is_some(), "{:?}", String::from_utf8_lossy(&text));
            plain += 1;
        }
    }
    assert!(plain > 40_000 && taken >= plain, "{plain} {taken}");
}

#[test]
fn the_typical_path_at_its_edges() {
    // Edges: no digits, a point at either end, signed zeros, two stray bytes eight apart
    // (one in each word, in the same place), more than ten digits after the point of a
    // small significand (the `f32` then from the `f64`: 10¹¹ is no `f32`).
    for (token, read) in [
        (".", None),
        ("-.", None),
        ("-", None),
        ("", None),
        ("1-2345678-1", None),
        ("-1.2345678.12", None),
        ("0.00000000001", Some(1e-11)),
        ("5.", Some(5.0)),
        (".5", Some(0.5)),
        ("-.5", Some(-0.5)),
        ("-0", Some(-0.0)),
        ("999999999999999", Some(999_999_999_999_999.0)),
        ("-2.1052547e-6", None),
        (".e5", None),
        ("1.5e", None),
        ("1.5e-", None),
        ("1.5e12345", None),
        ("1.5e-3.", None),
        ("1.5ee3", None),
        ("1.5.e3", None),
        ("1-5e3", None),
    ] {
        let text = format!("{token}                 ");
        let typical = typical_decimal(text.as_bytes(), 0).map(|(read, _)| read);
        assert_eq!(typical.map(|(wide, _, _)| wide.to_bits()), read.map(f64::to_bits), "{token:?}");
        assert_eq!(typical, typical.and(short_decimal(text.as_bytes())), "{token:?}");
    }
    // Fewer than 17 bytes from the token on: left to the short path.
    assert_eq!(typical_decimal(b"1.5 ", 0), None);
    assert_eq!(
        typical_decimal(b"1.5             x", 0).map(|((w, _, used), spaces)| (w, used, spaces)),
        Some((1.5, 3, 13))
    );
    assert_eq!(
        typical_decimal(b"-1.5  \t 2.5       ", 0).map(|((w, _, used), spaces)| (w, used, spaces)),
        Some((-1.5, 4, 2))
    );
}

#[test]
fn powers_of_five_are_powers_of_five() {
    assert!(POWERS_OF_FIVE.iter().enumerate().all(|(k, p)| *p == 5u64.pow(k as u32)));
}

/// What the short path leaves to the general parser (which reads or refuses it): too
/// many digits, other signs and separators, bad exponents, bytes that are not ASCII digits.
#[test]
fn the_short_path_leaves_the_rest_to_the_general_parser() {
    for text in [
        "9007199254740992",
        "0.12345678901234567890123",
        "1e",
        "1e+",
        "1e-",
        "1e12345",
        "1e5x",
        "1e-46",
        "+1",
        ".",
        "-",
        "1.2.3",
        "",
        " 1",
        "1_0",
        "0x1",
        "١",
        "12345678x",
        "1234567é",
        "1.2345678/",
        "1234567812345678:",
        "00000000000000000001.5",
    ] {
        assert_eq!(short_decimal(text.as_bytes()), None, "{text}");
    }
    // Bytes above 0xB0 (Latin-1's `°`, UTF-8's lead bytes) within the eight read at once.
    for bytes in [&b"1234567\xb0"[..], b"0.123456\xb0 1", b"12\xc3\xa9 34567", b"1234567\xff"] {
        assert_eq!(short_decimal(bytes), None, "{bytes:?}");
    }
}

/// Decimals with an exponent (random digits, point and exponent, so powers of ten from
/// −80 to 40): every one the short path takes is std's reading in both types, and it takes
/// most of those whose power of ten is from −45 to 22.
#[test]
fn exponent_decimals_are_read_as_std_reads_them() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(45);
    let (mut in_range, mut taken) = (0, 0);
    for _ in 0..300_000 {
        let digits = random_digits(&mut rng, 17);
        let point = rng.gen_range(0..=digits.len());
        let exponent: i32 = rng.gen_range(-60..=30);
        let sign = if rng.gen_bool(0.5) { "-" } else { "" };
        let e = ["e", "E", "e+"][rng.gen_range(0..3)];
        let e = if exponent < 0 { "e" } else { e };
        let text = format!("{sign}{}.{}{e}{exponent}", &digits[..point], &digits[point..]);
        let power = i64::from(exponent) - (digits.len() - point) as i64;
        let significand: u64 = digits.parse().unwrap();
        let eligible = (-45..=22).contains(&power) && significand < 1 << 53;
        in_range += usize::from(eligible);
        let Some((wide, single, used)) = short_decimal(format!("{text} 1").as_bytes()) else {
            continue;
        };
        assert!(eligible, "{text}");
        assert_eq!(short_decimal(text.as_bytes()), Some((wide, single, used)), "{text}");
        assert_eq!(used, text.len(), "{text}");
        assert_eq!(wide.to_bits(), text.parse::<f64>().unwrap().to_bits(), "{text}");
        assert_eq!(single.to_bits(), text.parse::<f32>().unwrap().to_bits(), "{text}");
        taken += 1;
    }
    assert!(taken * 100 > in_range * 99 && in_range > 100_000, "{taken} of {in_range}");
    // Typical rate-bias fields, and halfway cases of the double-double path's neighbours.
    for text in [
        "-5.8278177e-30",
        "2.1052547e-6",
        "1.0e-45",
        "9.999999e-24",
        "4.9406564584124654e-324",
        "1e22",
        "1e-22",
        "123e-25",
    ] {
        if let Some((wide, single, _)) = short_decimal(text.as_bytes()) {
            assert_eq!(
                (wide.to_bits(), single.to_bits()),
                (text.parse::<f64>().unwrap().to_bits(), text.parse::<f32>().unwrap().to_bits()),
                "{text}"
            );
        }
    }
}

/// Each tenth power's high part is the nearest double to it, its low part at most half a
/// step of the high part, and together they give products of powers of ten that std reads
/// from their decimals (which a low part wrong beyond 2⁻¹⁰⁰ would miss).
#[test]
fn tenth_powers_are_double_doubles() {
    for (k, (high, low)) in (23..).zip(TENTH_POWERS) {
        assert_eq!(high, format!("1e-{k}").parse::<f64>().unwrap(), "{k}");
        assert!(low != 0.0 && low.abs() <= (high.next_up() - high) / 2.0, "{k}");
        for (j, x) in POWERS_F64.iter().enumerate().filter(|(j, _)| *j <= 15) {
            for m in [1.0, 3.0, 7.0, 9.0, 123_456_789.0] {
                if m * x >= 2f64.powi(53) {
                    continue;
                }
                if let Some(product) = times_tenth_power(m * x, (high, low)) {
                    assert_eq!(
                        product,
                        format!("{}e{}", m as u64, j as i64 - k).parse::<f64>().unwrap(),
                        "{m} 1e{j} 1e-{k}"
                    );
                }
            }
        }
    }
}

/// Decimals just above and just below `f32` midpoints (the only place where narrowing the
/// `f64` reading could differ from parsing), plus ordinary random decimals: the one-parse
/// shortcut must agree with a direct `f32` parse on all of them, and the midpoint cases
/// must include some where plain narrowing would be wrong (else the test proves nothing).
#[test]
fn single_reading_is_the_direct_f32_parse() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let mut narrowing_would_be_wrong = 0;
    for _ in 0..2_000 {
        let bits = rng.gen_range(0..0x7f7f_ffffu32);
        let low = f32::from_bits(bits);
        let midpoint = (f64::from(low) + f64::from(low.next_up())) / 2.0;
        let exact = format!("{midpoint:.400e}");
        let (digits, exponent) = exact.split_once('e').unwrap();
        // Exact digits, last one non-zero; a perturbation 30 digits further down is far
        // below half an f64 ulp, so both readings of `above` and `below` are the midpoint.
        let digits = digits.trim_end_matches('0').trim_end_matches('.');
        let point = if digits.contains('.') { "" } else { "." };
        let (head, last) = digits.split_at(digits.len() - 1);
        let last = last.parse::<u8>().unwrap();
        let above = format!("{digits}{point}{}1e{exponent}", "0".repeat(30));
        let below = format!("{head}{}{point}{}e{exponent}", last - 1, "9".repeat(30));
        for text in [above, below, format!("{}", rng.gen::<f64>() * 1e4)] {
            let wide: f64 = text.parse().unwrap();
            let direct: f32 = text.parse().unwrap();
            assert_eq!(
                single_reading(wide).unwrap_or_else(|| reread_single(text.as_bytes())).to_bits(),
                direct.to_bits(),
                "{text}"
            );
            // The whole-file reader's fast path reads it the same.
            let line = format!("{text}{}", " 0".repeat(15));
            assert_eq!(
                fast_fields(line.as_bytes(), 0..line.len()).unwrap().1[0].to_bits(),
                direct.to_bits(),
                "{text}"
            );
            narrowing_would_be_wrong += usize::from((wide as f32).to_bits() != direct.to_bits());
        }
    }
    assert!(narrowing_would_be_wrong > 100, "{narrowing_would_be_wrong}");
    // The hand-picked case: just above 1 + 2^-24, which narrows (ties to even) to 1.0.
    let text = "1.00000005960464477539062500000001";
    assert_eq!(single_reading(text.parse().unwrap()), None, "a midpoint: the token is read again");
    assert_eq!(reread_single(text.as_bytes()), 1.0000001f32);
    assert_eq!(text.parse::<f64>().unwrap() as f32, 1.0f32);
}
