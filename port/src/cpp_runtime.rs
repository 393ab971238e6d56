//! The parts of the C++ runtime the C++ port relies on: `operator>>` on an `ifstream`, and
//! `operator<<` of an `ostream` with its default format (`%g`, 6 significant digits).

/// An input stream as `operator>>` sees it: each extraction either stores a value or sets the
/// fail bit and leaves the target untouched (libstdc++ when the sentry finds end of file);
/// once failed, further extractions do nothing. `eof()` is true only after an extraction ran
/// into the end of the input.
pub trait Istream {
    /// `stream >> target` for a `double`.
    fn extract_f64(&mut self, target: &mut f64);
    /// `stream >> target` for an `int`.
    fn extract_int(&mut self, target: &mut i32);
    /// `stream.eof()`.
    fn eof(&self) -> bool;
    /// `stream.fail()`.
    fn fail(&self) -> bool;
}

/// An [`Istream`] over text, token by token, parsing decimals as `strtod` does (correctly
/// rounded to the nearest double).
pub struct TextIstream<'a> {
    rest: &'a str,
    fail: bool,
    eof: bool,
}

impl<'a> TextIstream<'a> {
    pub fn new(text: &'a str) -> Self {
        TextIstream {
            rest: text,
            fail: false,
            eof: false,
        }
    }

    fn token(&mut self) -> Option<&'a str> {
        if self.fail {
            return None;
        }
        let start = self.rest.trim_start();
        if start.is_empty() {
            self.rest = start;
            self.eof = true;
            self.fail = true;
            return None;
        }
        let end = start.find(char::is_whitespace).unwrap_or(start.len());
        let (token, rest) = start.split_at(end);
        if rest.is_empty() {
            // The number ran into the end of the input: eofbit, but the value is stored.
            self.eof = true;
        }
        self.rest = rest;
        Some(token)
    }
}

impl Istream for TextIstream<'_> {
    fn extract_f64(&mut self, target: &mut f64) {
        if let Some(token) = self.token() {
            match token.parse::<f64>() {
                Ok(v) => *target = v,
                Err(_) => {
                    *target = 0.0;
                    self.fail = true;
                }
            }
        }
    }

    fn extract_int(&mut self, target: &mut i32) {
        if let Some(token) = self.token() {
            match token.parse::<i32>() {
                Ok(v) => *target = v,
                Err(_) => {
                    *target = 0;
                    self.fail = true;
                }
            }
        }
    }

    fn eof(&self) -> bool {
        self.eof
    }

    fn fail(&self) -> bool {
        self.fail
    }
}

/// A `double` as `ostream << x` writes it by default: `%g` with precision 6 (shortest of
/// fixed and scientific, trailing zeros removed), as glibc prints it.
#[allow(
    clippy::manual_range_contains,
    reason = "glibc's %g rule written as its manual states it: X < -4 || X >= P"
)]
pub fn format_g(x: f64) -> String {
    const P: i32 = 6;
    if x.is_nan() {
        return if x.is_sign_negative() { "-nan" } else { "nan" }.to_string();
    }
    if x.is_infinite() {
        return if x < 0.0 { "-inf" } else { "inf" }.to_string();
    }
    if x == 0.0 {
        return if x.is_sign_negative() { "-0" } else { "0" }.to_string();
    }
    // The exponent after rounding to P significant digits decides the style (C11 7.21.6.1).
    let sci = format!("{:.*e}", (P - 1) as usize, x);
    let (mantissa, exponent) = sci.split_once('e').expect("`e` format has an exponent");
    let exponent: i32 = exponent.parse().expect("integer exponent");
    if exponent < -4 || exponent >= P {
        let mantissa = strip_zeros(mantissa);
        let sign = if exponent < 0 { '-' } else { '+' };
        format!("{mantissa}e{sign}{:02}", exponent.abs())
    } else {
        let fixed = format!("{:.*}", (P - 1 - exponent) as usize, x);
        strip_zeros(&fixed).to_string()
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(
        clippy::excessive_precision,
        reason = "the decimals printf was given, as written in the original's output"
    )]
    fn format_g_matches_printf() {
        // Expected strings are what glibc's printf("%g") prints.
        let cases = [
            (0.0, "0"),
            (-0.0, "-0"),
            (0.1, "0.1"),
            (0.025795856565237047, "0.0257959"),
            (665.20544260221311, "665.205"),
            (299.9091, "299.909"),
            (100000.0, "100000"),
            (999999.5, "1e+06"),
            (1234567.0, "1.23457e+06"),
            (0.0001, "0.0001"),
            (0.00001234, "1.234e-05"),
            (-2.5e-7, "-2.5e-07"),
            (1e100, "1e+100"),
            (12345.25, "12345.2"),
            (f64::NAN, "nan"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (x, s) in cases {
            assert_eq!(format_g(x), s, "{x:e}");
        }
        // A float promoted to double, as `elapsedTime` is printed.
        assert_eq!(format_g(299.9091f32 as f64), "299.909");
    }

    #[test]
    fn text_istream_sets_eof_only_past_the_end() {
        let mut s = TextIstream::new("1.5 2\n");
        let (mut a, mut b) = (0.0, 0);
        s.extract_f64(&mut a);
        s.extract_int(&mut b);
        assert_eq!((a, b, s.eof()), (1.5, 2, false));
        // The read past the end fails and leaves the target untouched.
        s.extract_f64(&mut a);
        assert_eq!((a, s.eof()), (1.5, true));
        // Without a final newline the last number already sets eof.
        let mut s = TextIstream::new("7");
        s.extract_f64(&mut a);
        assert_eq!((a, s.eof()), (7.0, true));
        let mut s = TextIstream::new("x 1");
        s.extract_f64(&mut a);
        s.extract_f64(&mut a);
        assert_eq!(a, 0.0, "a failed conversion stores 0 and fails the stream");
    }
}
