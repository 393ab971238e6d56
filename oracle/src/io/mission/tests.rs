use super::*;

fn read(name: &str, text: &str) -> Result<Mission, MissionError> {
    read_mission_from(Path::new(name), text.as_bytes())
}

/// One to `most` random decimal digits.
fn random_digits(rng: &mut impl rand::Rng, most: usize) -> String {
    (0..rng.gen_range(1..=most)).map(|_| char::from(b'0' + rng.gen_range(0..10u8))).collect()
}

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
        let Some((wide, single, used)) = short_decimal(format!("{text} 1").as_bytes()) else { continue };
        // At the end of a line (fewer than eight bytes left for the last digits) the same.
        assert_eq!(short_decimal(text.as_bytes()), Some((wide, single, used)), "{text}");
        taken += 1;
        assert_eq!(used, text.len(), "{text}");
        assert_eq!(wide.to_bits(), text.parse::<f64>().unwrap().to_bits(), "{text}");
        assert_eq!(single.to_bits(), text.parse::<f32>().unwrap().to_bits(), "{text}");
        single_fast += usize::from(digits.trim_start_matches('0').len() <= 7 && digits.len() - point <= 10);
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
        assert_eq!((wide.to_bits(), single.to_bits()), (f64::to_bits(value), (text.parse::<f32>().unwrap()).to_bits()), "{text}");
    }
}

/// The typical path reads every plain token of up to 15 bytes after its sign (and with
/// fewer than 2⁵³ as its digits) as the short path does, and reads nothing else: random
/// tokens with stray bytes (exponents, signs, second points, letters, bytes outside ASCII —
/// 0xB5 among them, which either half of the digit test alone would take) and random ends
/// (whitespace, control bytes, more text), with the 17 bytes it reads.
#[test]
fn the_typical_path_reads_as_the_short_path() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let (mut plain, mut taken) = (0, 0);
    for _ in 0..300_000 {
        let digits = random_digits(&mut rng, 17);
        let point = rng.gen_range(0..=digits.len() + 1);
        let mut token = digits.into_bytes();
        if point <= token.len() {
            token.insert(point, b'.');
        }
        let exponent = rng.gen_bool(0.3);
        if exponent {
            token.push([b'e', b'E'][rng.gen_range(0..2)]);
            token.extend(["", "-", "+"][rng.gen_range(0..3)].bytes());
            token.extend(random_digits(&mut rng, 5).bytes());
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
        let text = [&token[..], &[end], b"0123456789 0123456789"].concat();
        let typical = typical_decimal(&text, 0);
        let short = short_decimal(&text);
        // A token without an exponent of at most 15 bytes after its sign is read here
        // exactly when the short path reads it.
        if !token.iter().any(|b| matches!(b, b'e' | b'E')) && token.len() - usize::from(text[0] == b'-') <= 15 && end.is_ascii_whitespace() {
            assert_eq!(typical.map(|(read, _)| read), short, "{:?}", String::from_utf8_lossy(&text));
        }
        if let Some((read, spaces)) = typical {
            assert_eq!(Some(read), short, "{:?}", String::from_utf8_lossy(&text));
            // The 16 bytes after the sign are what it looks at (a stray `-` is a sign too).
            let after = &text[read.2..usize::from(text[0] == b'-') + 16];
            assert_eq!(spaces, after.iter().take_while(|b| **b == b' ').count(), "{:?}", String::from_utf8_lossy(&text));
            taken += 1;
        }
        let unsigned = &token[usize::from(negative)..];
        let is_plain = unsigned.iter().filter(|b| **b == b'.').count() <= 1 && unsigned.iter().all(|b| b.is_ascii_digit() || *b == b'.') && unsigned.iter().any(u8::is_ascii_digit);
        let small = unsigned.iter().filter(|b| b.is_ascii_digit()).fold(0u128, |m, b| m * 10 + u128::from(b - b'0')) < 1 << 53;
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
    assert_eq!(typical_decimal(b"1.5             x", 0).map(|((w, _, used), spaces)| (w, used, spaces)), Some((1.5, 3, 13)));
    assert_eq!(typical_decimal(b"-1.5  \t 2.5       ", 0).map(|((w, _, used), spaces)| (w, used, spaces)), Some((-1.5, 4, 2)));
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
        let Some((wide, single, used)) = short_decimal(format!("{text} 1").as_bytes()) else { continue };
        assert!(eligible, "{text}");
        assert_eq!(short_decimal(text.as_bytes()), Some((wide, single, used)), "{text}");
        assert_eq!(used, text.len(), "{text}");
        assert_eq!(wide.to_bits(), text.parse::<f64>().unwrap().to_bits(), "{text}");
        assert_eq!(single.to_bits(), text.parse::<f32>().unwrap().to_bits(), "{text}");
        taken += 1;
    }
    assert!(taken * 100 > in_range * 99 && in_range > 100_000, "{taken} of {in_range}");
    // Typical rate-bias fields, and halfway cases of the double-double path's neighbours.
    for text in ["-5.8278177e-30", "2.1052547e-6", "1.0e-45", "9.999999e-24", "4.9406564584124654e-324", "1e22", "1e-22", "123e-25"] {
        if let Some((wide, single, _)) = short_decimal(text.as_bytes()) {
            assert_eq!((wide.to_bits(), single.to_bits()), (text.parse::<f64>().unwrap().to_bits(), text.parse::<f32>().unwrap().to_bits()), "{text}");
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
                    assert_eq!(product, format!("{}e{}", m as u64, j as i64 - k).parse::<f64>().unwrap(), "{m} 1e{j} 1e-{k}");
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
            assert_eq!(single_reading(wide).unwrap_or_else(|| reread_single(text.as_bytes())).to_bits(), direct.to_bits(), "{text}");
            // The whole-file reader's fast path reads it the same.
            let line = format!("{text}{}", " 0".repeat(15));
            assert_eq!(fast_fields(line.as_bytes(), 0..line.len()).unwrap().1[0].to_bits(), direct.to_bits(), "{text}");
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

/// The doubles' layout is ryu's (the state and mission files' since they were first
/// written): random bit patterns of every magnitude, the edges, the non-finite.
#[test]
fn shortest_f64_is_ryu() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(64);
    let edges = [0.0, -0.0, 1e16, 9999999999999998.0, 1e-5, 1e-7, 5e-324, f64::MAX, f64::MIN_POSITIVE, 1.5e300, -2.5e-300, f64::NAN, f64::INFINITY, -f64::INFINITY];
    let mut buffer = String::new();
    for x in edges.into_iter().chain((0..200_000).map(|_| f64::from_bits(rng.gen()))) {
        assert_eq!(shortest_f64(x, &mut buffer), ryu::Buffer::new().format(x), "{:#x}", x.to_bits());
    }
    let mut appended = String::from("x");
    push_shortest_f64(1.5e17, &mut appended);
    assert_eq!(appended, "x1.5e17");
}

#[test]
fn shortest_f32_is_debug() {
    use rand::{Rng, SeedableRng};
    let check = |x: f32| assert_eq!(shortest_f32(x, &mut String::new()), format!("{x:?}"), "{:#x}", x.to_bits());
    let edges =
        [0.0, -0.0, 1.0, -1.0, 0.1, 290.578125f64 as f32, 1e-4, 9.999999e-5, 1e16, 9.999999e15, f32::MIN_POSITIVE, f32::MAX, f32::MIN, 1e-45, 3.0999992, 0.080000006, 123456790.0, 16777216.0, 1e10];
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

/// Telling a midpoint by bits gives what finding the neighbours gives: on every binade's
/// edges, on the midpoints around random `f32`s and a step either side, on random doubles
/// near and far from `f32`s, and at the range's edges (zero, subnormals, overflow).
#[test]
fn a_midpoint_is_told_by_bits() {
    use rand::{Rng, SeedableRng};
    let same = |wide: f64| assert_eq!(single_reading(wide).map(f32::to_bits), single_reading_by_neighbours(wide).map(f32::to_bits), "{wide:e} {:#x}", wide.to_bits());
    let around = |x: f32| {
        for neighbour in [x.next_up(), x.next_down()] {
            let midpoint = (f64::from(x) + f64::from(neighbour)) / 2.0;
            for wide in [f64::from(x), midpoint, midpoint.next_up(), midpoint.next_down()] {
                same(wide);
                same(-wide);
            }
        }
    };
    for e in -150..=128 {
        let power = 2f64.powi(e);
        around(power as f32);
        for wide in [power, power.next_up(), power.next_down(), power * 1.5, f64::from((power as f32).next_down()) * 1.000_000_01] {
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
            midpoints += usize::from(single_reading((f64::from(x) + f64::from(x.next_up())) / 2.0).is_none());
        }
        same(f64::from_bits(rng.gen()));
        same(f64::from(x) * (1.0 + rng.gen_range(-1e-7..1e-7)));
    }
    assert!(midpoints > 100_000, "{midpoints}");
    for wide in [0.0, -0.0, f64::MIN_POSITIVE, 1e-46, 1e-40, f64::from(f32::MAX), f64::from(f32::MAX) * 1.000_000_01, 1e39, f64::MAX, f64::INFINITY, f64::NAN] {
        same(wide);
        same(-wide);
    }
}

const GOOD: &str = "0 3.0 0.0 -32.2185 0 0 0 0 0 0 0 0 0 0 0 1\n0.1 2.7 0.0 -32.2185 0 -0.0 0 0.0 0.3 0.080000006 0.1 0.0 0.0 0.0 0.0 0\n";

/// A chunk is cut into parts of whole lines, each about as long: within a line of its
/// share, and together the whole text.
#[test]
fn chunks_are_cut_into_parts_about_as_long() {
    let text = "0.1 2 3\n".repeat(300);
    for n in 1..6 {
        let parts = split_at_lines(text.as_bytes(), n);
        assert_eq!(parts.concat(), text.as_bytes());
        assert_eq!(parts.len(), n);
        for part in &parts {
            assert!(part.ends_with(b"\n") && part.len().abs_diff(text.len() / n) <= 8, "{n}: {}", part.len());
        }
    }
}

/// `read_mission` takes the fast path for a plain file only: the records are the same
/// either way, so only `read_whole` itself tells.
#[test]
fn the_whole_file_fast_path_reads_plain_files_only() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.dat");
    std::fs::write(&path, GOOD).unwrap();
    let records = read_mission(&path).unwrap().records;
    assert_eq!(records.len(), 2);
    assert_eq!(read_whole(&path, Format::Dat), Some(records));
    assert_eq!(read_whole(dir.path(), Format::Dat), None, "a folder");
    assert_eq!(read_whole(&dir.path().join("none.dat"), Format::Dat), None, "no file");
}

/// The whole-file reader's fast path reads what the streaming reader reads, and leaves to
/// it (`None`) everything it would refuse or that is not a plain decimal.
#[test]
fn the_fast_path_reads_as_the_streaming_reader_or_leaves_it_to_it() {
    let stream = |format: Format, text: &str| MissionReader::new(Path::new("m"), format, text.as_bytes()).collect::<Result<Vec<_>, _>>();
    let fast = |format: Format, text: &str| read_fast(format, text.as_bytes(), text.len() as u64);
    let csv = format!("{}\n{}", FIELDS.join(","), GOOD.replace(' ', ","));
    let spelled = GOOD.replace("3.0 ", "+3.0 ").replace("2.7 ", "27e-1 ").replace(" 0.3 ", " .3 ").replace(" 0.1 ", " 1E-1 ");
    for (format, text) in [
        (Format::Dat, GOOD.to_string()),
        (Format::Dat, GOOD.replace('\n', "\r\n")),
        (Format::Dat, spelled.clone()),
        (Format::Csv, csv.clone()),
        (Format::Csv, format!("{}\n{}", FIELDS.join(","), GOOD.replace(' ', " , "))),
    ] {
        let records = fast(format, &text).unwrap_or_else(|| panic!("{format:?} {text:?}"));
        assert_eq!(Ok(records), stream(format, &text), "{text:?}");
    }
    assert_eq!(fast(Format::Dat, &spelled), fast(Format::Dat, GOOD), "another spelling, the same readings");
    let refused = [
        GOOD.trim_end().to_string(),
        GOOD.replacen('\n', "\n\n", 1),
        GOOD.replacen("3.0", "inf", 1),
        GOOD.replacen("3.0", "3.0x", 1),
        // A general token (not a short decimal) that goes on after its number: taken as
        // two (`3e0`, `.0`) it would make the count right.
        GOOD.replacen("3.0 0.0", "3e0.0", 1),
        GOOD.replacen("3.0", "0x3", 1),
        GOOD.replacen(" 1\n", " 2\n", 1),
        GOOD.replacen(" 1\n", " 1 7\n", 1),
        format!("{}{}", GOOD.lines().nth(1).unwrap(), "\n").repeat(2).replacen("0.1 ", "0.2 ", 1),
        String::new(),
    ];
    for text in refused {
        assert_eq!(fast(Format::Dat, &text), None, "{text:?}");
    }
    assert_eq!(fast(Format::Csv, GOOD), None, "no header");
    // Found by `cargo fuzz` (crash-fc5a1514): a part boundary inside a character panicked.
    for threads in 1..8 {
        let text = format!("{GOOD}ף=0.0070 0.3\n{}", "ףף\n".repeat(threads));
        let mut records = vec![];
        assert_eq!(parse_chunk(Format::Dat, text.as_bytes(), threads, &mut records), None, "{threads}");
        assert!(split_at_lines(text.as_bytes(), threads).concat() == text.as_bytes());
    }
    // Longer than one chunk, and a length hint that is short: still the same records.
    let long = GOOD.lines().nth(1).map(|l| format!("{l}\n")).unwrap().repeat(CHUNK_BYTES / 60);
    let records = read_fast(Format::Dat, long.as_bytes(), 10).unwrap();
    assert_eq!(Ok(records), stream(Format::Dat, &long));
}

/// A `traject.dat` of about three stream chunks: its line (the time left out), how many
/// lines, the text (times 0, 0.1, …).
fn three_chunks() -> (String, usize, String) {
    let line = GOOD.lines().nth(1).map(|l| format!("{l}\n")).unwrap();
    let lines = 3 * STREAM_CHUNK_BYTES / line.len();
    let long = (0..lines).map(|k| line.replacen("0.1 ", &format!("{:?} ", k as f64 * 0.1), 1)).collect();
    (line, lines, long)
}

/// The fast path alone reads a plain file of several chunks whole; at a doubt it says how
/// many records it handed over (whole chunks before the doubt's); an empty file is the
/// streaming reader's, and so is anything but a regular file.
#[test]
fn the_fast_stream_reads_plain_files_whole_and_counts_what_it_handed_before_a_doubt() {
    let dir = tempfile::tempdir().unwrap();
    let (_, lines, long) = three_chunks();
    let fast = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let Some(Stage::Fast { mut chunks, threads, mut previous, mut handed }) = fast_stage(&path, Format::Dat, STREAM_CHUNK_BYTES) else { panic!("{name}: a regular file") };
        let mut sizes = vec![];
        let result = loop {
            match next_fast_block(&mut chunks, threads, (&mut previous, &mut handed), vec![]) {
                Ok(Some(block)) => sizes.push(block.len()),
                Ok(None) => break Ok(()),
                Err(at) => break Err(at),
            }
        };
        (result, sizes, handed)
    };
    let (result, sizes, handed) = fast("long.dat", &long);
    assert_eq!((result, handed), (Ok(()), lines));
    assert!(sizes.len() >= 3 && sizes.iter().sum::<usize>() == lines, "{sizes:?}");
    let late = long.lines().take(5 * lines / 6).map(|l| format!("{l}\n")).collect::<String>() + "x" + &long.lines().skip(5 * lines / 6).collect::<Vec<_>>().join("\n") + "\n";
    let (result, sizes, handed) = fast("late.dat", &late);
    assert_eq!(result, Err(handed));
    assert!(handed > 0 && handed < 5 * lines / 6 && sizes.len() >= 2 && sizes.iter().sum::<usize>() == handed, "{handed} {sizes:?}");
    assert_eq!(fast("empty.dat", "").0, Err(0));
    assert!(fast_stage(dir.path(), Format::Dat, STREAM_CHUNK_BYTES).is_none(), "a folder");
    // Long enough that the records handed times a block's exceed the record ceiling (so a
    // ceiling test that multiplied would give up): still read whole by the fast path.
    let (line, per_chunk) = (GOOD.lines().nth(1).map(|l| format!("{l}\n")).unwrap(), lines / 3);
    let chunks = MAX_RECORDS / (per_chunk * per_chunk) + 2;
    let many: String = (0..chunks * per_chunk).map(|k| line.replacen("0.1 ", &format!("{:?} ", k as f64 * 0.1), 1)).collect();
    assert_eq!(fast("many.dat", &many).0, Ok(()));
    // Where the streaming reader takes over: the records past those handed over, in
    // blocks, the last one short.
    let path = dir.path().join("long.dat");
    let all: Vec<MissionRecord> = MissionReader::open(&path).unwrap().map(Result::unwrap).collect();
    let Stage::Streaming { mut reader, handed, mut error } = streaming_stage(&path, 5) else { panic!("the file opens") };
    let (mut sizes, mut rest) = (vec![], vec![]);
    while let Some(block) = next_streamed_block(&mut reader, handed, &mut error, vec![]) {
        let block = block.unwrap();
        sizes.push(block.len());
        rest.extend(block);
    }
    assert_eq!(rest, all[5..]);
    assert!(sizes.len() > 2 && sizes[..sizes.len() - 1].iter().all(|&n| n == STREAM_BLOCK_RECORDS), "{sizes:?}");
    assert!(matches!(streaming_stage(&dir.path().join("missing.dat"), 0), Stage::Unopened(Some(_))));
}

/// `stream_mission` hands over `read_mission`'s records, or its error after the records
/// before it, in blocks: on files of several chunks, with a line the fast path leaves to
/// the streaming reader or one it refuses in a late chunk, time going back across a chunk
/// boundary, an empty file, a bad header, a missing file.
#[test]
fn a_streamed_mission_is_the_read_mission() {
    let dir = tempfile::tempdir().unwrap();
    let (line, lines, long) = three_chunks();
    let at = |k: usize, text: &str| text.replacen("0.1 ", &format!("{:?} ", k as f64 * 0.1), 1);
    let late = 5 * lines / 6;
    let edit = |k: usize, edit: &dyn Fn(&str) -> String| long.lines().enumerate().map(|(i, l)| if i == k { edit(l) } else { l.to_string() } + "\n").collect::<String>();
    let cases = [
        ("long.dat", long.clone()),
        ("long.csv", format!("{}\n{}", FIELDS.join(","), long.replace(' ', ","))),
        ("spelled.dat", edit(late, &|l| l.replacen(" 3.0 ", " +3.0 ", 1))),
        ("refused.dat", edit(late, &|l| l.replacen(" 3.0 ", " x ", 1))),
        ("backwards.dat", edit(lines / 3, &|_| at(0, &line).trim_end().to_string())),
        ("truncated.dat", long.trim_end().to_string()),
        ("short.dat", GOOD.to_string()),
        ("empty.dat", String::new()),
        ("header.csv", long.clone()),
    ];
    for (name, text) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, &text).unwrap();
        let (mut streamed, mut sizes) = (vec![], vec![]);
        let error = stream_mission(&path, |blocks| {
            for block in blocks {
                let block = block?;
                sizes.push(block.len());
                streamed.extend_from_slice(&block);
            }
            Ok(())
        })
        .unwrap();
        match read_mission(&path) {
            Ok(mission) => assert_eq!((error, &streamed), (Ok(()), &mission.records), "{name}"),
            Err(expected) => {
                assert_eq!(error, Err(expected.clone()), "{name}");
                let before = expected.line.saturating_sub(1 + usize::from(name.ends_with(".csv")));
                let read: Vec<MissionRecord> = MissionReader::open(&path).unwrap().take(before).map(Result::unwrap).collect();
                assert_eq!(streamed, read, "{name}: the records before the error");
            }
        }
        assert!(sizes.len() > 1 || streamed.len() * line.len() < STREAM_CHUNK_BYTES, "{name}: {sizes:?}");
        assert!(sizes.iter().all(|&n| n > 0 && n * line.len() <= STREAM_CHUNK_BYTES), "{name}: {sizes:?}");
    }
    let missing = dir.path().join("missing.dat");
    let blocks = stream_mission(&missing, |blocks| blocks.map(|block| block.map(|b| b.len())).collect::<Vec<_>>()).unwrap();
    assert_eq!(blocks, vec![Err(read_mission(&missing).unwrap_err())]);
    assert!(stream_mission(Path::new("m.txt"), |_| ()).is_err());
}

#[test]
fn reads_both_precisions_from_the_text() {
    let m = read("m.dat", GOOD).unwrap();
    assert_eq!(m.records.len(), 2);
    assert_eq!(m.records[1].single[9], 0.080000006f32);
    assert_eq!(m.records[1].wide[9], 0.080000006f64);
    assert!(m.records[0].gps_fix());
    assert!(m.records[1].single[5].is_sign_negative());
}

#[test]
fn dat_and_csv_round_trip() {
    let m = read("m.dat", GOOD).unwrap();
    for (format, name) in [(Format::Dat, "x.dat"), (Format::Csv, "x.csv")] {
        let mut out = vec![];
        write_records(format, &m.records, &mut out).unwrap();
        let back = read(name, std::str::from_utf8(&out).unwrap()).unwrap();
        assert_eq!(back, m);
    }
}

fn error(name: &str, text: &str) -> String {
    read(name, text).unwrap_err().to_string()
}

/// A reader that fails after its first bytes, as a disk or a pipe can.
struct Failing(&'static [u8]);

impl io::Read for Failing {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.0.is_empty() {
            return Err(io::Error::other("device gone"));
        }
        let n = self.0.len().min(buf.len());
        buf[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        Ok(n)
    }
}

#[test]
fn a_read_error_is_not_taken_for_bad_text_and_equal_times_are_not_backwards() {
    let input = io::BufReader::new(Failing(b"0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 1\n"));
    let e = MissionReader::new(Path::new("m.dat"), Format::Dat, input).collect::<Result<Vec<_>, _>>().unwrap_err();
    assert_eq!(e.to_string(), "m.dat:2: cannot read: device gone", "at the line being read");
    let same = format!("{GOOD}{}", GOOD.lines().last().unwrap().to_string() + "\n");
    assert_eq!(read("m.dat", &same).unwrap().records.len(), 3, "a record at the time of the one before is not time going backwards");
}

#[test]
fn invalid_utf8_long_lines_and_invisible_bytes_are_named_at_their_line() {
    let mut bytes = GOOD.as_bytes().to_vec();
    bytes.extend_from_slice(b"0.2 \xff 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n");
    let e = MissionReader::new(Path::new("m.dat"), Format::Dat, &bytes[..]).collect::<Result<Vec<_>, _>>().unwrap_err();
    assert_eq!(e.to_string(), "m.dat:3: not UTF-8 text: expected ASCII numbers");
    let e = MissionReader::new(Path::new("m.dat"), Format::Dat, &b"\xff\n"[..]).collect::<Result<Vec<_>, _>>().unwrap_err();
    assert_eq!(e.line, 1, "line 1, not the whole file");
    let long = format!("{GOOD}{}\n", "0 ".repeat(MAX_LINE_BYTES));
    assert_eq!(error("m.dat", &long), format!("m.dat:3: line longer than {} KiB: expected 16 numbers", MAX_LINE_BYTES / 1024));
    // The limit is 64 KiB: a line of 60 000 bytes (16 numbers padded with spaces) reads.
    assert_eq!(MAX_LINE_BYTES, 65_536);
    let padded = format!("{GOOD}0.2{}\n", " 0".repeat(15)).replace("0.2 ", &format!("0.2{}", " ".repeat(60_000)));
    assert_eq!(read("m.dat", &padded).unwrap().records.len(), 3, "a long line under the limit is read");
    let line = format!("0.2{}\n", " 0".repeat(15));
    let exact = format!("{GOOD}{}", line.replace("0.2 ", &format!("0.2{}", " ".repeat(MAX_LINE_BYTES - line.len() + 1))));
    assert_eq!(exact.len() - GOOD.len(), MAX_LINE_BYTES);
    assert_eq!(read("m.dat", &exact).unwrap().records.len(), 3, "a line of exactly 64 KiB, its line break included, is read");
    let over = exact.replacen("0.2 ", "0.2  ", 1);
    assert!(error("m.dat", &over).contains("line longer than 64 KiB"));
    // The fast path keeps the same limit: it reads the line of 64 KiB and leaves the
    // longer one to the streaming reader (which refuses it, above).
    let fast = |text: &str| read_fast(Format::Dat, text.as_bytes(), text.len() as u64).map(|r| r.len());
    assert_eq!((fast(&exact), fast(&over)), (Some(3), None));
    let bom = format!("\u{feff}{GOOD}");
    assert!(error("m.dat", &bom).contains("found `\\u{feff}0`"), "{}", error("m.dat", &bom));
    let e = MissionReader::new(Path::new("m.dat"), Format::Dat, GOOD.as_bytes()).with_max_records(1).collect::<Result<Vec<_>, _>>().unwrap_err();
    assert_eq!(e.to_string(), "m.dat:2: more than 1 records: split the mission");
    let nul = GOOD.replacen("3.0", "3.0\0", 1);
    assert!(error("m.dat", &nul).contains("found `3.0\\0`"), "{}", error("m.dat", &nul));
}

#[test]
fn bad_input_names_file_line_and_field() {
    assert_eq!(error("m.dat", ""), "m.dat: empty mission: expected at least one record");
    assert_eq!(error("m.dat", "0 1 2\n"), "m.dat:1: expected 16 fields, found 3");
    let bad = GOOD.replace("2.7", "2.7x");
    assert_eq!(error("m.dat", &bad), "m.dat:2: field `ax`: expected a number, found `2.7x`");
    let bad = GOOD.replace("2.7", "NaN");
    assert_eq!(error("m.dat", &bad), "m.dat:2: field `ax`: expected a finite number, found `NaN`");
    let bad = GOOD.replace("2.7", "inf");
    assert!(error("m.dat", &bad).contains("expected a finite number"));
    let bad = GOOD.replace("0.0 0\n", "0.0 2\n");
    assert_eq!(error("m.dat", &bad), "m.dat:2: field `gps_fix`: expected 0 or 1, found `2`");
    let bad = GOOD.replace("0.1 2.7", "-0.1 2.7");
    assert_eq!(error("m.dat", &bad), "m.dat:2: field `time`: time goes backwards: -0.1 after 0");
    let truncated = &GOOD[..GOOD.len() - 1];
    assert!(error("m.dat", truncated).starts_with("m.dat:2: truncated last line"));
    assert!(error("m.csv", GOOD).starts_with("m.csv:1: expected the header"));
    assert!(is_header(&FIELDS.join(" ,\t")) && is_header(&(FIELDS.join(",") + "\r")) && !is_header(&FIELDS[1..].join(",")));
    assert!(error("m.txt", GOOD).contains("unknown mission format"));
    let csv_bad = format!("{}\n1,2\n", FIELDS.join(","));
    assert_eq!(error("m.csv", &csv_bad), "m.csv:2: expected 16 fields, found 2");
    // One number too many, on the first line, in the middle, on the last.
    let lines: Vec<&str> = GOOD.lines().collect();
    for k in 0..lines.len() {
        let mut long: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        long[k] = format!("{} 7", long[k].trim_end());
        let text = long.join("\n") + "\n";
        assert_eq!(error("m.dat", &text), format!("m.dat:{}: expected 16 fields, found 17", k + 1));
    }
    let csv_long = format!("{}\n{}\n", FIELDS.join(","), vec!["0"; 17].join(","));
    assert_eq!(error("m.csv", &csv_long), "m.csv:2: expected 16 fields, found 17");
}

#[test]
fn ties_between_shortest_decimals_round_up_as_sbcl_prints_them() {
    // 290.578125 is exactly halfway between 290.57812 and 290.57813; the executed
    // original's traject.dat has the latter, and the C++ reads that decimal.
    #[allow(clippy::excessive_precision, reason = "the exact binary value, halfway between two shortest decimals")]
    let r = MissionRecord::from_single([290.578125f32; 16]);
    assert_eq!(r.wide[0], 290.57813f64);
}

#[test]
fn constructors_agree_with_the_text() {
    let r = MissionRecord::from_single([0.1; 16].map(|x: f32| x * 3.0));
    assert_eq!(r.wide[0], "0.3".parse::<f64>().unwrap());
    let r = MissionRecord::from_wide([0.1; 16]);
    assert_eq!(r.single[0], 0.1f32);
}
