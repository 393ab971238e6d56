//! Port of toetypes.h (E. Bachmann, D. Gay, modified by R. Steven), thesis Appendix C.A:
//! constants, default gains and the structures passed around the navigator.

/// `#define ONE_G 32.2185`: one g in feet per second (a `double` literal).
pub const ONE_G: f64 = 32.2185;
/// `#define GRAVITY 32.2185`: in feet per second (a `double` literal).
pub const GRAVITY: f64 = 32.2185;

/// `#define K1 1.0`: roll and pitch gain (QUIRK(C1): stored into `float` members).
pub const K1: f64 = 1.0;
/// `#define K2 1.0`: heading gain.
pub const K2: f64 = 1.0;
/// `#define K3 0.5`: water-speed (velocity) gain.
pub const K3: f64 = 0.5;
/// `#define K4 0.7`: current gain.
pub const K4: f64 = 0.7;

/// `#define BIAS_1 0.0`, `BIAS_2`, `BIAS_3`.
pub const BIAS_1: f64 = 0.0;
pub const BIAS_2: f64 = 0.0;
pub const BIAS_3: f64 = 0.0;

/// `enum Boolean {FALSE, TRUE};`
pub type Boolean = bool;

/// `struct latLongPosition`: holds a latitude and longitude expressed as doubles.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LatLongPosition {
    pub latitude: f64,
    pub longitude: f64,
}

/// `struct grid`: holds a grid position.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Grid {
    pub north: f64,
    pub east: f64,
    pub depth: f64,
}

/// `struct matrix`: 3 × 3, of `float` (QUIRK(C2)).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Matrix {
    pub element: [[f32; 3]; 3],
}

/// `struct vector`: 3 × 1, of `float` (QUIRK(C2)).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Vector {
    pub element: [f32; 3],
}

/// `struct stampedSample`. The positions in the sample field:
/// `sample[0..2]` x, y, z acceleration; `sample[3..5]` phi, theta, psi (the body rates p q r as
/// read); `sample[6]` water speed; `sample[7]` heading; `sample[8..9]` true north and east
/// position; `sample[10]` true depth; `sample[11..13]` true `posture[4..6]` — "sample \[10\] -
/// \[13\] inserted only to accomodate a changed mission-data format".
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StampedSample {
    /// Position as estimated by the INS.
    pub est: Grid,
    /// Sampler converted sample.
    pub sample: [f64; 14],
    pub time: f64,
    /// 1: GPSfix, 0: no GPSfix
    pub gps_fix: i32,
    pub delta_t: f32,
}
