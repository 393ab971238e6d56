//! The shortest decimals that read back to the same `f32` and `f64`, as the LISP and `{:?}` write
//! them.

/// The shortest decimal that reads back as `x`, exactly as Rust's `{:?}` writes it
/// (Steele–White/Dragon4, which like SBCL's `~S` (Burger–Dybvig) takes the upper digit when two
/// shortest decimals are equally close, e.g. 290.578125 → `290.57813`; `ryu` and `zmij` would
/// round that tie to even). The digits come from `zmij` (several times faster) except where a
/// tie is possible — the exact value has one digit more than zmij's, ending in 5 — where `{:?}`
/// itself writes them; the layout is `{:?}`'s (decimal from 10⁻⁴ up to 10¹⁶, else `1.5e-5`).
/// `tests::shortest_f32_is_debug` checks it on random and edge values;
/// `examples/shortest_f32_exhaustive.rs` is the exhaustive check over all 2³² values.
pub fn shortest_f32(x: f32, buffer: &mut String) -> &str {
    buffer.clear();
    push_shortest_f32(x, buffer);
    buffer
}

/// Appends [`shortest_f32`]'s decimal of `x` to `out`.
pub fn push_shortest_f32(x: f32, out: &mut String) {
    use std::fmt::Write as _;
    if x == 0.0 {
        // Common in states (unused biases): not worth the general path.
        out.push_str(if x.is_sign_negative() { "-0.0" } else { "0.0" });
        return;
    }
    let mut short = zmij::Buffer::new();
    let abs = x.abs();
    if (1e-4..1e13).contains(&abs) {
        // Here zmij lays the digits out as `{:?}` does: only a tie can differ.
        let text = short.format_finite(x);
        if exact_digits(x).is_none_or(|e| e != Digits::of(text.as_bytes()).len + 1) {
            out.push_str(text);
        } else {
            write!(out, "{x:?}").expect("writing to a String");
        }
        return;
    }
    // NaN and the infinities as `{:?}` writes them. Outside 10⁻⁴…10¹³ no two shortest
    // decimals can tie (below, an `f32` with at most ten exact digits is 2⁻¹⁴ alone, ten digits
    // against its shortest eight; from 10¹³ up every `f32` is an integer).
    let Some(digits) = x.is_finite().then(|| Digits::of(short.format_finite(x).as_bytes())) else {
        write!(out, "{x:?}").expect("writing to a String");
        return;
    };
    if x.is_sign_negative() {
        out.push('-');
    }
    let (text, point) = (digits.text(), digits.point);
    if !(1e-4..1e16).contains(&abs) {
        let (first, rest) = text.split_at(1);
        out.push_str(first);
        if !rest.is_empty() {
            out.push('.');
            out.push_str(rest);
        }
        write!(out, "e{}", point - 1).expect("writing to a String");
    } else {
        // 10¹³ ≤ |x| < 10¹⁶: an integer of at most nine significant digits, written whole.
        out.push_str(text);
        (text.len()..point as usize).for_each(|_| out.push('0'));
        out.push_str(".0");
    }
}

/// How many significant digits the exact decimal value of `x` has, when it has at most ten
/// (`None`: more). Only then can two shortest decimals one digit shorter be equally close:
/// `x = m·2^q` with `m` odd is an integer for `q ≥ 0` (no such tie: its neighbours are 2^q
/// apart, closer than any shorter decimal), and for `q < 0` its exact digits are those of the
/// odd number `m·5^-q`.
pub(super) fn exact_digits(x: f32) -> Option<usize> {
    let bits = x.to_bits();
    let (exponent, fraction) = ((bits >> 23) & 0xff, u64::from(bits & 0x7f_ffff));
    let (m, q) =
        if exponent == 0 { (fraction, -149) } else { (fraction | 1 << 23, exponent as i32 - 150) };
    if m == 0 {
        return None;
    }
    let (m, q) = (m >> m.trailing_zeros(), q + m.trailing_zeros() as i32);
    if !(-14..0).contains(&q) {
        return None;
    }
    let n = m * POWERS_OF_FIVE[q.unsigned_abs() as usize];
    (n < 10_000_000_000).then(|| n.ilog10() as usize + 1)
}

/// 5⁰ … 5¹⁴ (a table: `pow` is a loop).
pub(super) const POWERS_OF_FIVE: [u64; 15] = [
    1,
    5,
    25,
    125,
    625,
    3_125,
    15_625,
    78_125,
    390_625,
    1_953_125,
    9_765_625,
    48_828_125,
    244_140_625,
    1_220_703_125,
    6_103_515_625,
];

/// The significant digits of a finite non-zero decimal written by `zmij` (sign, point and
/// exponent removed, no leading or trailing zeros), and where the point goes: the value is
/// `0.DIGITS × 10^point`.
pub(super) struct Digits {
    bytes: [u8; 24],
    len: usize,
    point: i32,
}

impl Digits {
    fn of(text: &[u8]) -> Digits {
        let mut d = Digits { bytes: [0; 24], len: 0, point: 0 };
        let (mut before_point, mut seen_point, mut k) = (0i32, false, 0);
        while k < text.len() && text[k] != b'e' {
            match text[k] {
                b'.' => seen_point = true,
                b'0'..=b'9' => {
                    if d.len > 0 || text[k] != b'0' {
                        d.bytes[d.len] = text[k];
                        d.len += 1;
                    } else if seen_point {
                        before_point -= 1;
                    }
                    if !seen_point && d.len > 0 {
                        before_point += 1;
                    }
                }
                _ => {}
            }
            k += 1;
        }
        let exponent = if k < text.len() {
            std::str::from_utf8(&text[k + 1..])
                .ok()
                .and_then(|e| e.parse::<i32>().ok())
                .expect("zmij writes an integer exponent")
        } else {
            0
        };
        while d.len > 0 && d.bytes[d.len - 1] == b'0' {
            d.len -= 1;
        }
        d.point = before_point + exponent;
        d
    }

    fn text(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).expect("ASCII digits")
    }
}

/// The shortest decimal that reads back as the double `x`, in `ryu`'s layout (`1e16`,
/// `1.5e-7`, `NaN`, `inf`). Every double written or narrowed by this crate goes through it or
/// [`push_shortest_f64`], so a value's two readings always come from the same decimal.
pub fn shortest_f64(x: f64, buffer: &mut String) -> &str {
    buffer.clear();
    push_shortest_f64(x, buffer);
    buffer
}

/// Appends [`shortest_f64`]'s decimal of `x` to `out`: zmij's digits (ryu's, faster; the same
/// on every double tried, `tests::shortest_f64_is_ryu`), its `e+16` written `e16` as ryu does.
pub fn push_shortest_f64(x: f64, out: &mut String) {
    let mut short = zmij::Buffer::new();
    let text = short.format(x);
    // Only from 10¹⁶ up is there an exponent's sign to drop.
    match (x.abs() >= 1e16).then(|| text.bytes().position(|b| b == b'+')).flatten() {
        Some(plus) => {
            out.push_str(&text[..plus]);
            out.push_str(&text[plus + 1..]);
        }
        None => out.push_str(text),
    }
}
