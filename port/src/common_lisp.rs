//! The parts of Common Lisp the LISP port relies on, with the single-float reader of 1996.
//!
//! QUIRK(L1): `*read-default-float-format*` is `single-float`, so every literal in the code
//! (`.1`, `.5`, `32.2185`) is an IEEE single and every float operation rounds to single. Integers
//! in the code (`0`, `1`, `3`) meet floats only through IEEE operations after conversion, which
//! never changes a value (docs/PORTING-NOTES.md §6), so the port keeps every number as `f32`.
//!
//! QUIRK(L1b): `sin`, `cos`, `tan`, `asin` of a single-float are computed by SBCL (and Allegro)
//! as the double-precision libm function of the widened argument, rounded back to single
//! (docs/PORTING-NOTES.md §2). `f32::sin` differs after a few hundred records.

/// Single-float `sin`: the double function of the widened argument, rounded to single.
#[inline]
pub fn sin(x: f32) -> f32 {
    (x as f64).sin() as f32
}

/// Single-float `cos`, as [`sin`].
#[inline]
pub fn cos(x: f32) -> f32 {
    (x as f64).cos() as f32
}

/// Single-float `tan`, as [`sin`].
#[inline]
pub fn tan(x: f32) -> f32 {
    (x as f64).tan() as f32
}

/// A value Common Lisp would have produced as a complex number (QUIRK(L8)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComplexResult {
    /// The real argument that left the real domain.
    pub argument: f32,
}

/// Single-float `asin`. QUIRK(L8): beyond ±1 Common Lisp returns a complex number and the
/// arithmetic that follows goes on in complex numbers; a real port cannot follow, so this
/// returns the argument as an error instead of a silent NaN.
#[inline]
pub fn asin(x: f32) -> Result<f32, ComplexResult> {
    if (-1.0..=1.0).contains(&x) {
        Ok((x as f64).asin() as f32)
    } else {
        Err(ComplexResult { argument: x })
    }
}

/// `(truncate x)` of a single-float: the integer part and the remainder `x - trunc(x)`, which
/// is exact in single precision.
#[inline]
pub fn truncate(x: f32) -> (f32, f32) {
    let part1 = x.trunc();
    (part1, x - part1)
}

/// Common Lisp division by zero: SBCL and Allegro trap it (`division-by-zero` is signalled).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DivisionByZero {
    /// The dividend.
    pub dividend: f32,
}

/// Single-float `/` with the trap of Common Lisp's default float environment.
#[inline]
pub fn divide(dividend: f32, divisor: f32) -> Result<f32, DivisionByZero> {
    if divisor == 0.0 {
        Err(DivisionByZero { dividend })
    } else {
        Ok(dividend / divisor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transcendental_functions_are_double_rounded_to_single() {
        // A witness where the single-precision libm differs from the rounded double one would
        // be platform-dependent; pin the definition instead.
        for x in [0.1f32, 1.0, 0.5, -0.18, 3.0999992] {
            assert_eq!(sin(x).to_bits(), ((x as f64).sin() as f32).to_bits());
            assert_eq!(cos(x).to_bits(), ((x as f64).cos() as f32).to_bits());
            assert_eq!(tan(x).to_bits(), ((x as f64).tan() as f32).to_bits());
        }
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
    }

    #[test]
    fn asin_outside_the_real_domain_is_an_error_not_nan() {
        assert_eq!(asin(1.0), Ok(std::f32::consts::FRAC_PI_2));
        assert_eq!(
            asin(1.0000001),
            Err(ComplexResult {
                argument: 1.0000001
            })
        );
        assert!(asin(f32::NAN).is_err());
    }

    #[test]
    fn truncate_remainder_is_exact() {
        assert_eq!(truncate(3.0999992), (3.0, 3.0999992 - 3.0));
        assert!(truncate(3.0999992).1 < 0.1);
        assert_eq!(truncate(0.0), (0.0, 0.0));
    }

    #[test]
    fn division_by_zero_is_trapped() {
        assert_eq!(divide(1.0, 0.0), Err(DivisionByZero { dividend: 1.0 }));
        assert_eq!(divide(1.0, 2.0), Ok(0.5));
    }
}
