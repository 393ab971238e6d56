//! The tolerance class of a must-agree pair: a fact about the pair, declared with it in the
//! registry; the tolerance engine (`judge::tolerance`) reads it.

/// Which kind of float discrepancy a pair of implementations can have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ToleranceClass {
    /// Two single-precision computations of the same equations in the same order up to the
    /// libm (`sinf` against the rounded double `sin`) and reassociation: ε = 2⁻²⁴.
    Single,
    /// A double computation against the C++, which rounds its matrices, trigonometric locals
    /// and gains to `float`: ε = 2⁻²⁴ on those factors.
    DoubleWithFloatMatrices,
    /// Two double computations that differ at most in association: ε = 2⁻⁵³ (the ladder's
    /// switch rungs: a switch with no effect gives identical bits).
    Double,
}

impl ToleranceClass {
    /// The class of a pair of an implementation claiming `profile` with that profile's
    /// reference: the arithmetic of the profile's original (the LISP's single floats, the
    /// C++'s float matrices in a double INS), or double for the clean profile, which has none.
    /// It follows the claim, never the implementation's own word, so that no implementation
    /// can widen its own tolerance.
    pub fn claimed_by(profile: sans_reference::Profile) -> ToleranceClass {
        match profile {
            sans_reference::Profile::Lisp => ToleranceClass::Single,
            sans_reference::Profile::Cpp => ToleranceClass::DoubleWithFloatMatrices,
            sans_reference::Profile::Clean => ToleranceClass::Double,
        }
    }

    /// The word a declaration's `float` key gives this class.
    pub fn key(self) -> &'static str {
        match self {
            ToleranceClass::Single => "single",
            ToleranceClass::DoubleWithFloatMatrices => "double-with-float-matrices",
            ToleranceClass::Double => "double",
        }
    }

    /// The unit roundoff.
    pub fn epsilon(self) -> f64 {
        match self {
            ToleranceClass::Single | ToleranceClass::DoubleWithFloatMatrices => {
                f32::EPSILON as f64 / 2.0
            }
            ToleranceClass::Double => f64::EPSILON / 2.0,
        }
    }

    /// The unit roundoff of the stored state (the running sums): the C++ keeps its state in
    /// `double` even where its factors are `float`.
    pub fn state_epsilon(self) -> f64 {
        match self {
            ToleranceClass::Single => f32::EPSILON as f64 / 2.0,
            ToleranceClass::DoubleWithFloatMatrices | ToleranceClass::Double => f64::EPSILON / 2.0,
        }
    }

    /// The float type of the first side of the pair (a port, or an outside implementation).
    pub fn precision(self) -> crate::io::states::Precision {
        match self {
            ToleranceClass::Single => crate::io::states::Precision::Single,
            ToleranceClass::DoubleWithFloatMatrices | ToleranceClass::Double => {
                crate::io::states::Precision::Double
            }
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            ToleranceClass::Single => "single vs single (ε = 2^-24)",
            ToleranceClass::DoubleWithFloatMatrices => "double vs C++ float matrices (ε = 2^-24)",
            ToleranceClass::Double => "double vs double (ε = 2^-53)",
        }
    }
}
