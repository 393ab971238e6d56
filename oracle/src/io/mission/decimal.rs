//! Decimal reading for the fast path: byte classes of a token, short decimals exactly (Clinger),
//! longer ones by double-double powers of ten.

use super::*;

/// `0x0101…01`: one in every byte of a word.
pub(super) const BYTES: u64 = u64::MAX / 255;

/// The lowest `n` bytes of a word set (`n` < 8).
#[inline(always)]
pub(super) fn low_bytes(n: usize) -> u64 {
    (1 << (8 * n)) - 1
}

/// [`short_decimal`] of the typical field, `[-]digits[.digits]` of at most 15 bytes after its
/// sign, read from `text[at..]` in one piece: its 16 bytes after the sign classified at once
/// ([`classified`]), the token's end (the first byte below `!`) and its point read off the
/// masks, every other byte of it required a digit, the point taken out and the digits read
/// eight at a time; with the reading, how many spaces follow the token in those 16 bytes.
/// `None` for any other token (an exponent, a longer one) or where fewer than 17 bytes follow
/// `at`; [`short_decimal`] then reads it.
#[inline(always)]
pub(super) fn typical_decimal(text: &[u8], at: usize) -> Option<((f64, f32, usize), usize)> {
    let window: &[u8; 17] = text.get(at..at + 17)?.try_into().ok()?;
    let negative = window[0] == b'-';
    let start = usize::from(negative);
    let bytes: [u8; 16] = window[start..start + 16].try_into().expect("sixteen bytes");
    let Classes { ends, spaces, points, digits } = classified(bytes);
    let length = (ends | 1 << 16).trailing_zeros() as usize;
    if length == 0 || length == 16 || !window[start + length].is_ascii_whitespace() {
        return None;
    }
    // The token's bytes that are no digit: none, or its one point.
    let others = !digits & ((1 << length) - 1);
    let point = match others {
        0 => 16,
        p if p & points == p && p & (p - 1) == 0 => p.trailing_zeros() as usize,
        _ => return None,
    };
    let word = |k: usize| u64::from_le_bytes(bytes[k..k + 8].try_into().expect("eight bytes"));
    let (low, high) = (word(0), word(8));
    // The digits, the point taken out: bytes 0..count of (low, high).
    let (low, high, count, after_point) = match point {
        16 => (low, high, length, 0),
        p if p < 8 => (
            low & low_bytes(p) | (low >> 8) & !low_bytes(p) | high << 56,
            high >> 8,
            length - 1,
            length - p - 1,
        ),
        p => (
            low,
            high & low_bytes(p - 8) | (high >> 8) & !low_bytes(p - 8),
            length - 1,
            length - p - 1,
        ),
    };
    if count == 0 {
        return None;
    }
    // The digits moved to the top of their word (the bytes past them shifted out), zeros
    // (digit 0) below them.
    let m = if count <= 8 {
        parse_eight(low.wrapping_sub(BYTES * 0x30) << (8 * (8 - count)))
    } else {
        let rest = parse_eight(high.wrapping_sub(BYTES * 0x30) << (8 * (16 - count)));
        parse_eight(low.wrapping_sub(BYTES * 0x30)) * POWERS_U64[count - 8] + rest
    };
    // At most 15 digits: `m` < 10¹⁵ < 2⁵³, and at most 14 of them after the point.
    let wide = m as f64 / POWERS_F64[after_point];
    let single = if m < 1 << 24 && after_point <= 10 {
        m as f32 / POWERS_F32[after_point]
    } else {
        single_reading(wide).unwrap_or_else(|| reread_single(&window[start..start + length]))
    };
    let spaces = (!(spaces >> length)).trailing_zeros() as usize;
    Some((
        if negative { (-wide, -single, start + length) } else { (wide, single, start + length) },
        spaces,
    ))
}

/// Which of 16 bytes are below `!` (a token's end), spaces, points and digits: bit `k` of
/// each mask is byte `k`.
pub(super) struct Classes {
    ends: u32,
    spaces: u32,
    points: u32,
    digits: u32,
}

/// [`Classes`] of `bytes`, all 16 at once (SSE2 through `wide`, which nalgebra already brings:
/// a few vector instructions against the dozens the same masks take in two 64-bit words).
#[inline(always)]
pub(super) fn classified(bytes: [u8; 16]) -> Classes {
    use wide::u8x16;
    let v = u8x16::new(bytes);
    let mask = |lanes: u8x16| lanes.move_mask() as u32 & 0xffff;
    let from_zero = v - u8x16::splat(b'0');
    Classes {
        ends: mask(v.min(u8x16::splat(b' ')).cmp_eq(v)),
        spaces: mask(v.cmp_eq(u8x16::splat(b' '))),
        points: mask(v.cmp_eq(u8x16::splat(b'.'))),
        digits: mask(from_zero.min(u8x16::splat(9)).cmp_eq(from_zero)),
    }
}

/// Exact powers of ten: every one up to 10²² is an `f64`, up to 10¹⁰ an `f32`.
pub(super) const POWERS_F64: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];
pub(super) const POWERS_F32: [f32; 11] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10];

/// Both readings of a short decimal `[-]digits[.digits]` at the start of `token` (ended by
/// whitespace or the end), with the bytes it takes; `None` for anything else. Short means
/// Clinger's fast path holds: the digits as an integer `m` and `k` digits after the point,
/// `m / 10^k` with `m` and `10^k` exact is one correctly rounded division — for the `f64` when
/// `m < 2⁵³` and `k ≤ 22`, for the `f32` when `m < 2²⁴` and `k ≤ 10` (else the `f32` comes from
/// [`single_reading`] or a second parse). With an exponent, `[-]digits[.digits](e|E)[+-]digits`,
/// the `f64` comes from [`with_exponent`] and the `f32` from [`single_reading`] or a second
/// parse. Typical mission fields are all short.
#[inline]
pub(super) fn short_decimal(token: &[u8]) -> Option<(f64, f32, usize)> {
    let d = short_wide(token)?;
    let digits = &token[usize::from(d.negative)..d.end];
    let single = if !d.exponent && d.m < 1 << 24 && d.after_point <= 10 {
        d.m as f32 / POWERS_F32[d.after_point]
    } else {
        single_reading(d.wide).unwrap_or_else(|| reread_single(digits))
    };
    Some(if d.negative { (-d.wide, -single, d.end) } else { (d.wide, single, d.end) })
}

/// The double reading alone of a short decimal that is the whole of `token` (as
/// [`short_decimal`] reads it): for a simulated record, whose single reading is the float the
/// decimal was written from.
#[inline]
pub(super) fn short_decimal_wide(token: &[u8]) -> Option<f64> {
    let d = short_wide(token).filter(|d| d.end == token.len())?;
    Some(if d.negative { -d.wide } else { d.wide })
}

/// A short decimal's magnitude as a double: the digits `m`, how many after the point, whether
/// an exponent followed, where it ends.
struct Short {
    negative: bool,
    m: u64,
    after_point: usize,
    exponent: bool,
    wide: f64,
    end: usize,
}

#[inline]
fn short_wide(token: &[u8]) -> Option<Short> {
    let negative = token.first() == Some(&b'-');
    let start = usize::from(negative);
    let (mut m, mut i) = digit_run(token, start, 0);
    let whole_digits = i - start;
    let mut after_point = 0;
    if token.get(i) == Some(&b'.') {
        let (fraction, end) = digit_run(token, i + 1, m);
        (m, after_point, i) = (fraction, end - i - 1, end);
    }
    // At most 19 digits cannot wrap a u64; anything longer goes to the general parser.
    let digits = whole_digits + after_point;
    if digits == 0 || digits > 19 || m >= 1 << 53 {
        return None;
    }
    if matches!(token.get(i), Some(b'e' | b'E')) {
        let (wide, end) = with_exponent(token, i, m, after_point)?;
        return Some(Short { negative, m, after_point, exponent: true, wide, end });
    }
    if after_point > 22 || token.get(i).is_some_and(|b| !b.is_ascii_whitespace()) {
        return None;
    }
    let wide = m as f64 / POWERS_F64[after_point];
    Some(Short { negative, m, after_point, exponent: false, wide, end: i })
}

/// The double reading of `m · 10^(exponent − after_point)`, the exponent `(e|E)[+-]digits` at
/// `token[at..]` (at most four digits, ended by whitespace or the end), and where it ends;
/// `None` where the power of ten `p` is outside −45…22 or the product cannot be told
/// correctly rounded. Up to |`p`| = 22 it is Clinger's one multiplication or division; below,
/// one product with 10^`p` as a double-double ([`times_tenth_power`]) — the rate-bias fields
/// of a `sim-lisp` mission, `e-30` to `e-45`, are a tenth of its fields.
#[inline]
pub(super) fn with_exponent(
    token: &[u8],
    at: usize,
    m: u64,
    after_point: usize,
) -> Option<(f64, usize)> {
    let sign = token.get(at + 1).copied();
    let from = at + 1 + usize::from(matches!(sign, Some(b'-' | b'+')));
    let (exponent, end) = digit_run(token, from, 0);
    if end == from || end - from > 4 || token.get(end).is_some_and(|b| !b.is_ascii_whitespace()) {
        return None;
    }
    let power =
        if sign == Some(b'-') { -(exponent as i64) } else { exponent as i64 } - after_point as i64;
    let x = m as f64;
    let wide = match power {
        0..=22 => x * POWERS_F64[power as usize],
        -22..=-1 => x / POWERS_F64[-power as usize],
        -45..=-23 => times_tenth_power(x, TENTH_POWERS[(-power - 23) as usize])?,
        _ => return None,
    };
    Some((wide, end))
}

/// 10⁻²³ … 10⁻⁴⁵ as double-doubles: the nearest double, and the nearest double to the rest
/// (made with Python's exact fractions: `float(X)`, `float(X - Fraction(float(X)))` for
/// `X = Fraction(1, 10**k)`; `tests::tenth_powers_are_double_doubles` checks both parts).
pub(super) const TENTH_POWERS: [(f64, f64); 23] = [
    (1e-23, 3.956530198510069e-40),
    (1e-24, 7.629950044829718e-41),
    (1e-25, -3.849486974919184e-42),
    (1e-26, -3.849486974919184e-43),
    (1e-27, -3.849486974919184e-44),
    (1e-28, 2.876745653839938e-45),
    (1e-29, 5.679342582489572e-46),
    (1e-30, -8.333642060758599e-47),
    (1e-31, -8.333642060758598e-48),
    (1e-32, -5.59673099762419e-49),
    (1e-33, -5.596730997624191e-50),
    (1e-34, 7.232539610818348e-51),
    (1e-35, -7.8575451945823805e-53),
    (1e-36, 5.8961572557722515e-53),
    (1e-37, -6.632427322784916e-54),
    (1e-38, 3.8080598260127236e-55),
    (1e-39, 7.070712060011985e-56),
    (1e-40, 7.070712060011986e-57),
    (1e-41, -5.761291134237854e-59),
    (1e-42, -3.76231293568869e-59),
    (1e-43, -7.745042713519821e-60),
    (1e-44, 4.700987842202463e-61),
    (1e-45, 1.589480203271892e-62),
];

/// The nearest double to `x · 10^-k` (`x` an integer below 2⁵³, `power` 10^-k as a
/// double-double), or `None` where that cannot be told. The product with the high part is
/// exact as a sum of two doubles (Dekker's product), the low part's adds a term of about
/// 2⁻¹⁰⁴ of the value, so the sum is within about 2⁻¹⁰³ of it; its rounding is the value's
/// unless the sum is that close to halfway between two doubles (never exactly halfway:
/// `x · 10^-k` is not a binary fraction for k ≥ 23) or the rounded sum is a power of two.
pub(super) fn times_tenth_power(x: f64, (high, low): (f64, f64)) -> Option<f64> {
    let split = |a: f64| {
        let c = 134_217_729.0 * a;
        let a_high = c - (c - a);
        (a_high, a - a_high)
    };
    let ((x_high, x_low), (h_high, h_low)) = (split(x), split(high));
    let product = x * high;
    let error = ((x_high * h_high - product) + x_high * h_low + x_low * h_high) + x_low * h_low;
    let rest = error + x * low;
    let rounded = product + rest;
    // What was rounded off (exact but for a rounding of 2⁻⁵³ of it) and half a step there.
    let off = (product - rounded) + rest;
    let bits = rounded.to_bits();
    let half_step = f64::from_bits(bits & 0x7ff0_0000_0000_0000) * (f64::EPSILON / 2.0);
    let clear = half_step - off.abs() > half_step * 2f64.powi(-30);
    (clear && bits & 0x000f_ffff_ffff_ffff != 0 && rounded.is_normal()).then_some(rounded)
}

/// The decimal digits of `token` from `i` on, accumulated onto `m` (wrapping: the caller
/// counts them), and where they end: up to eight at a time from one 8-byte word (SWAR, as
/// fast_float does), the last few of a line one by one.
#[inline(always)]
pub(super) fn digit_run(token: &[u8], mut i: usize, mut m: u64) -> (u64, usize) {
    while let Some(eight) = token.get(i..i + 8) {
        let word = u64::from_le_bytes(eight.try_into().expect("eight bytes"));
        // A byte's high bit is set here from the first byte that is not a digit on (below
        // `0` by the subtraction, above `9` by the addition; bytes past it do not matter).
        let not_digit = (word.wrapping_sub(0x3030_3030_3030_3030)
            | word.wrapping_add(0x4646_4646_4646_4646))
            & 0x8080_8080_8080_8080;
        let digits = (not_digit.trailing_zeros() / 8) as usize;
        if digits == 0 {
            return (m, i);
        }
        // The `digits` digits moved to the top of the word, zeros (digit 0) below them.
        let value =
            parse_eight(word.wrapping_sub(0x3030_3030_3030_3030) << (64 - 8 * digits as u32));
        m = m.wrapping_mul(POWERS_U64[digits]).wrapping_add(value);
        i += digits;
        if digits < 8 {
            return (m, i);
        }
    }
    while let Some(digit) = token.get(i).map(|b| b.wrapping_sub(b'0')).filter(|d| *d <= 9) {
        m = m.wrapping_mul(10).wrapping_add(u64::from(digit));
        i += 1;
    }
    (m, i)
}

/// Powers of ten up to 10⁸ as integers.
pub(super) const POWERS_U64: [u64; 9] =
    [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000, 100_000_000];

/// The number whose eight decimal digits are the bytes of `word` (0–9 each, the first
/// digit in the lowest byte).
#[inline(always)]
pub(super) fn parse_eight(word: u64) -> u64 {
    let value = word.wrapping_mul(10).wrapping_add(word >> 8);
    ((value & 0x0000_00FF_0000_00FF)
        .wrapping_mul(100 + (1_000_000 << 32))
        .wrapping_add(((value >> 16) & 0x0000_00FF_0000_00FF).wrapping_mul(1 + (10_000 << 32))))
        >> 32
}
