//! Port of postins.h and postins.cpp (E. Bachmann, D. Gay, modified by R. Steven), thesis
//! Appendix C.E–F: the INS, which integrates accelerations and angular rates, filtered against
//! water speed and magnetic heading, into a dead-reckoning posture.
//!
//! Arithmetic follows C++'s usual conversions exactly: `double` members and locals are `f64`,
//! `float` ones `f32`; a `float` meeting a `double` is widened; assigning to a `float` rounds.
//! No fused multiply-add anywhere (docs/PORTING-NOTES.md §14).

use std::io::Write;

use crate::cpp_runtime::{format_g, Istream};
use crate::toetypes::{
    Boolean, Grid, Matrix, StampedSample, Vector, BIAS_1, BIAS_2, BIAS_3, GRAVITY, K1, K2, K3, K4,
};

/// Which lines of postins.cpp were compiled (the crate's one [`Variant`]).
pub use crate::Variant;

/// Port of `class INS` (postins.h).
///
/// QUIRK(C12): postins.h declares `trueHeading`, which is never defined or called: omitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ins {
    /// ins estimated posture (x y z phi theta psi)
    pub posture: [f64; 6],
    /// ins estimated linear and angular velocities: x-dot y-dot z-dot phi-dot theta-dot psi-dot
    pub velocities: [f64; 6],
    /// ins estimated error current (x-dot y-dot z-dot)
    pub current: [f64; 3],
    /// time of last ins position fix
    pub last_time: f64,
    /// time of last gps position fix
    pub last_gps_time: f64,
    /// body to euler transformation matrix
    pub rotation_matrix: Matrix,
    /// Software bias corrections for IMU rate sensors
    pub bias_correction: [f64; 8],
    // Kalman filter gains (QUIRK(C1): `float`).
    pub kone1: f32,
    pub kone2: f32,
    pub ktwo: f32,
    pub kthree1: f32,
    pub kthree2: f32,
    pub kfour1: f32,
    pub kfour2: f32,
    /// QUIRK(C14): `static float elapsedTime` of `insPosition`, accumulated and never read
    /// (one per process in C++; per INS here).
    pub elapsed_time: f32,
    /// Not a member: which variant was compiled.
    pub variant: Variant,
}

impl Ins {
    /// Port of `INS::INS()`: constructor initializes kalman filter gains and linear and
    /// angular velocities. Members the constructor leaves uninitialized start at 0.
    pub fn new(variant: Variant) -> Self {
        Ins {
            posture: [0.0; 6],
            velocities: [0.0; 6],
            current: [0.0; 3],
            last_time: 0.0,
            last_gps_time: 0.0,
            rotation_matrix: Matrix::default(),
            bias_correction: [0.0; 8],
            kone1: K1 as f32,
            kone2: K1 as f32,
            ktwo: K2 as f32,
            kthree1: K3 as f32,
            kthree2: K3 as f32,
            kfour1: K4 as f32,
            kfour2: K4 as f32,
            elapsed_time: 0.0,
            variant,
        }
    }

    /// Port of `Boolean INS::insPosition(stampedSample& newSample)`: one dead-reckoning step.
    /// Returns FALSE on the inclination error.
    ///
    /// QUIRK(C5): attitude is integrated first; gravity removal, the rotation matrix and the
    /// water-speed transform then use the new attitude, the body-rate transform the old one.
    /// QUIRK(C6): velocities are integrated before positions, which use the new velocities;
    /// depth comes from the vertical acceleration.
    /// QUIRK(C8): `|yIncline| > 1` prints "Inclination error!" and returns before `lastTime` is
    /// updated; `xIncline` is not checked, so `asin` can return NaN.
    #[allow(
        clippy::needless_late_init,
        reason = "the C++ declares `double delta_t;` before its first use"
    )]
    pub fn ins_position(
        &mut self,
        new_sample: &mut StampedSample,
        cerr: &mut dyn Write,
    ) -> Boolean {
        let (theta_a, phi_a, x_incline, y_incline): (f64, f64, f64, f64);
        let delta_t: f64; // Integration interval
        let mut water_speed_correction = [0.0f64; 3]; // Filter correction for drift and water speed

        self.apply_bias_corrections(new_sample);

        delta_t = new_sample.time - self.last_time;

        new_sample.delta_t = delta_t as f32;

        x_incline = new_sample.sample[0] / GRAVITY;
        y_incline = new_sample.sample[1] / (GRAVITY * self.posture[4].cos());

        if y_incline.abs() > 1.0 {
            let _ = write!(cerr, "\n Inclination error! \n");
            return false;
        }

        //Calculate low freq pitch and roll
        theta_a = x_incline.asin();
        phi_a = -y_incline.asin();

        //Transform body rates to transform euler rates.
        self.transform_body_rates(&mut new_sample.sample);

        let s = &mut new_sample.sample;
        //Calculate estimated pitch rate (phi-dot).
        self.velocities[3] = s[3] + self.kone1 as f64 * (phi_a - self.posture[3]);
        //Calculate estimated roll rate (theta-dot).
        self.velocities[4] = s[4] + self.kone2 as f64 * (theta_a - self.posture[4]);
        //Calculate estimated heading rate (psi-dot).
        // QUIRK(L11): the heading innovation is not wrapped.
        self.velocities[5] = s[5] + self.ktwo as f64 * (s[7] - self.posture[5]);

        //integrate estimated pitch rate to obtain pitch angle
        self.posture[3] += delta_t * self.velocities[3];
        //integrate estimated roll rate to obtain roll angle
        self.posture[4] += delta_t * self.velocities[4];
        //integrate estimated yaw rate to obtain heading
        self.posture[5] += delta_t * self.velocities[5];

        self.elapsed_time = (self.elapsed_time as f64 + delta_t) as f32;

        self.build_rotation_matrix();

        //Transform accels to earth coordinates
        self.transform_accels(s);

        //Transform water speed to earth coordinates
        self.transform_water_speed(s[6], &mut water_speed_correction);

        match self.variant {
            Variant::New => {
                // Subtract out previous velocity and apply statistical gain
                // This is the NEW version of the filter
                water_speed_correction[0] =
                    self.kthree1 as f64 * (water_speed_correction[0] - self.velocities[0]);
                water_speed_correction[1] =
                    self.kthree2 as f64 * (water_speed_correction[1] - self.velocities[1]);
            }
            Variant::Original => {
                //Subtract out previous velocity and apply statistical gain
                water_speed_correction[0] = self.kthree1 as f64
                    * (water_speed_correction[0] - self.velocities[0] + self.current[0]);
                water_speed_correction[1] = self.kthree2 as f64
                    * (water_speed_correction[1] - self.velocities[1] + self.current[1]);
            }
        }

        // Determine filtered accelerations
        s[0] += water_speed_correction[0];
        s[1] += water_speed_correction[1];

        //Integrate accelerations to obtain velocities
        self.velocities[0] += s[0] * delta_t;
        self.velocities[1] += s[1] * delta_t;
        self.velocities[2] += s[2] * delta_t;

        match self.variant {
            Variant::New => {
                //Integrate velocities to obtain posture
                // This is the NEW version of the filter
                self.posture[0] += (self.velocities[0] + self.current[0]) * delta_t;
                self.posture[1] += (self.velocities[1] + self.current[1]) * delta_t;
                self.posture[2] += (self.velocities[2] + self.current[2]) * delta_t;
            }
            Variant::Original => {
                //Integrate velocities to obtain posture
                self.posture[0] += self.velocities[0] * delta_t;
                self.posture[1] += self.velocities[1] * delta_t;
                self.posture[2] += self.velocities[2] * delta_t;
            }
        }

        self.last_time = new_sample.time;

        let s = &mut new_sample.sample;
        s[..6].copy_from_slice(&self.posture);

        new_sample.est.north = self.posture[0];
        new_sample.est.east = self.posture[1];
        new_sample.est.depth = self.posture[2];

        true
    }

    /// Port of `void INS::correctPosition(const grid& truePosit, double positTime)`:
    /// reinitializes the INS on a GPS fix and computes the apparent current from the error
    /// accumulated since the last fix.
    ///
    /// QUIRK(C6b): depth is set to 0 at each fix.
    /// QUIRK(C13): `Kfour · (deltaX / deltaT)` divides first (the LISP multiplies first, L7c).
    pub fn correct_position(&mut self, true_posit: &Grid, posit_time: f64) {
        // Find time since last gps fix.
        let delta_t = posit_time - self.last_gps_time;

        // Detemine INS error since last gps fix
        let delta_x = true_posit.north - self.posture[0];
        let delta_y = true_posit.east - self.posture[1];

        // Reinitialize posture to known position (gps fix)
        self.posture[0] = true_posit.north;
        self.posture[1] = true_posit.east;
        self.posture[2] = 0.0;

        // Add gain filtered error to previous errors
        self.current[0] += self.kfour1 as f64 * (delta_x / delta_t);
        self.current[1] += self.kfour2 as f64 * (delta_y / delta_t);

        // Save the time of the gps fix for next calculation
        self.last_gps_time = posit_time;
    }

    /// Port of `void INS::insSetUp(ifstream& inputFile)`: posture to the origin, heading
    /// from the compass, velocity from the water speed, times initialized.
    ///
    /// QUIRK(C4): consumes the first record, which is never integrated (its GPS flag is read
    /// and ignored).
    pub fn ins_set_up(
        &mut self,
        input_file: &mut dyn Istream,
        cout: &mut dyn Write,
    ) -> StampedSample {
        let mut new_sample = StampedSample::default();

        //Set posture to straight and level at the origin.
        self.posture[0] = 0.0;
        self.posture[1] = 0.0;
        self.posture[2] = 0.0;
        self.posture[3] = 0.0;
        self.posture[4] = 0.0;

        //set imu biases
        self.calculate_bias_corrections();
        let _ = writeln!(
            cout,
            "\nBiases: {} {} {}",
            format_g(self.bias_correction[3]),
            format_g(self.bias_correction[4]),
            format_g(self.bias_correction[5])
        );

        read_sample(input_file, &mut new_sample);

        //set initial true heading
        self.posture[5] = new_sample.sample[7];

        //set initial speed
        self.build_rotation_matrix();
        let mut velocities = [0.0; 3];
        self.transform_water_speed(new_sample.sample[6], &mut velocities);
        self.velocities[..3].copy_from_slice(&velocities);

        // initialize times
        self.last_time = new_sample.time;
        self.last_gps_time = 0.0;
        new_sample
    }

    /// Port of `void INS::transformAccels(double newSample[])`: body to earth, and removes
    /// the gravity component (with the new attitude, C5).
    pub fn transform_accels(&self, new_sample: &mut [f64; 14]) {
        new_sample[0] -= GRAVITY * self.posture[4].sin();
        new_sample[1] += GRAVITY * self.posture[3].sin() * self.posture[4].cos();
        new_sample[2] += GRAVITY * self.posture[3].cos() * self.posture[4].cos();

        let earth_accels: Vector = operator_mul(&self.rotation_matrix, &new_sample[..3]);

        new_sample[0] = earth_accels.element[0] as f64;
        new_sample[1] = earth_accels.element[1] as f64;
        new_sample[2] = earth_accels.element[2] as f64;
    }

    /// Port of `void INS::transformWaterSpeed(double waterSpeed, double speedCorrection[])`.
    pub fn transform_water_speed(&self, water_speed: f64, speed_correction: &mut [f64; 3]) {
        let water = [water_speed, 0.0, 0.0];
        let water_velocities = operator_mul(&self.rotation_matrix, &water);

        speed_correction[0] = water_velocities.element[0] as f64;
        speed_correction[1] = water_velocities.element[1] as f64;
        speed_correction[2] = water_velocities.element[2] as f64;
    }

    /// Port of `void INS::transformBodyRates(double newSample[])`: body rates to Euler rates,
    /// with the attitude before this step's integration (C5).
    ///
    /// QUIRK(C10): `buildBodyRateMatrix() * &(newSample[3])` binds a temporary to the
    /// non-const `matrix&` of `operator*`, which a current compiler rejects; the originals
    /// were built with `const matrix&`, which changes no value.
    pub fn transform_body_rates(&self, new_sample: &mut [f64; 14]) {
        let earth_rates = operator_mul(&self.build_body_rate_matrix(), &new_sample[3..6]);

        new_sample[3] = earth_rates.element[0] as f64;
        new_sample[4] = earth_rates.element[1] as f64;
        new_sample[5] = earth_rates.element[2] as f64;
    }

    /// Port of `matrix INS::buildBodyRateMatrix()`: equation (20), in `float`.
    ///
    /// QUIRK(C2b): sines and cosines are computed in double and stored in `float` locals; the
    /// products and quotients are `float` operations.
    pub fn build_body_rate_matrix(&self) -> Matrix {
        let mut rate_trans = Matrix::default();

        let tth = self.posture[4].tan() as f32;
        let sph = self.posture[3].sin() as f32;
        let cph = self.posture[3].cos() as f32;
        let cth = self.posture[4].cos() as f32;

        rate_trans.element[0][0] = 1.0;
        rate_trans.element[0][1] = tth * sph;
        rate_trans.element[0][2] = tth * cph;
        rate_trans.element[1][0] = 0.0;
        rate_trans.element[1][1] = cph;
        rate_trans.element[1][2] = -sph;
        rate_trans.element[2][0] = 0.0;
        rate_trans.element[2][1] = sph / cth;
        rate_trans.element[2][2] = cph / cth;

        rate_trans
    }

    /// Port of `void INS::buildRotationMatrix()`: body to earth, in `float` (C2b).
    pub fn build_rotation_matrix(&mut self) {
        let spsi = self.posture[5].sin() as f32;
        let cpsi = self.posture[5].cos() as f32;
        let sth = self.posture[4].sin() as f32;
        let sphi = self.posture[3].sin() as f32;
        let cphi = self.posture[3].cos() as f32;
        let cth = self.posture[4].cos() as f32;

        let e = &mut self.rotation_matrix.element;
        e[0][0] = cpsi * cth;
        e[0][1] = (cpsi * sth * sphi) - (spsi * cphi);
        e[0][2] = (cpsi * sth * cphi) + (spsi * sphi);
        e[1][0] = spsi * cth;
        e[1][1] = (cpsi * cphi) + (spsi * sth * sphi);
        e[1][2] = (spsi * sth * cphi) - (cpsi * sphi);
        e[2][0] = -sth;
        e[2][1] = cth * sphi;
        e[2][2] = cth * cphi;
    }

    /// Port of `void INS::calculateBiasCorrections()`: the "average of a number of imu
    /// readings" is the three `BIAS_n` constants.
    pub fn calculate_bias_corrections(&mut self) {
        self.bias_correction[3] = BIAS_1;
        self.bias_correction[4] = BIAS_2;
        self.bias_correction[5] = BIAS_3;
    }

    /// Port of `void INS::applyBiasCorrections(stampedSample& sample)`.
    ///
    /// QUIRK(C3): with `BIAS_n = 0` the "correction" is `−0.001f · rate`, so each rate is
    /// scaled by about 0.999 instead of a bias being estimated. The weights are the floats
    /// 0.999f and 0.001f, widened to double (docs/PORTING-NOTES.md §12).
    pub fn apply_bias_corrections(&mut self, sample: &mut StampedSample) {
        let bias_wght: f32 = 0.999;
        let sample_wght: f32 = 0.001;

        self.bias_correction[3] =
            (bias_wght as f64 * BIAS_1) - (sample_wght as f64 * sample.sample[3]);
        self.bias_correction[4] =
            (bias_wght as f64 * BIAS_2) - (sample_wght as f64 * sample.sample[4]);
        self.bias_correction[5] =
            (bias_wght as f64 * BIAS_3) - (sample_wght as f64 * sample.sample[5]);

        sample.sample[3] += self.bias_correction[3];
        sample.sample[4] += self.bias_correction[4];
        sample.sample[5] += self.bias_correction[5];
    }
}

/// Port of `vector operator* (matrix& transform, double state[])`: post multiply a 3 × 3
/// matrix times a 3 × 1 vector.
///
/// QUIRK(C2a): the accumulator is the `float` result element: every partial sum is rounded to
/// single (docs/PORTING-NOTES.md §10).
#[inline]
#[allow(
    clippy::needless_range_loop,
    reason = "the C++'s index loops, as written"
)]
pub fn operator_mul(transform: &Matrix, state: &[f64]) -> Vector {
    let mut result = Vector::default();

    for i in 0..3 {
        result.element[i] = 0.0;
        for j in 0..3 {
            result.element[i] =
                (result.element[i] as f64 + transform.element[i][j] as f64 * state[j]) as f32;
        }
    }

    result
}

/// The record read of `insSetUp` and `navPosit`: note `sample[7]` (heading) before
/// `sample[6]` (water speed), the 16-field `traject.dat` order.
pub fn read_sample(input_file: &mut dyn Istream, new_sample: &mut StampedSample) {
    input_file.extract_f64(&mut new_sample.time);
    for i in [0, 1, 2, 3, 4, 5, 7, 6, 8, 9, 10, 11, 12, 13] {
        input_file.extract_f64(&mut new_sample.sample[i]);
    }
    input_file.extract_int(&mut new_sample.gps_fix);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cpp_runtime::TextIstream;

    #[test]
    fn operator_mul_rounds_every_partial_sum_to_float() {
        let m = Matrix {
            element: [[1.0, 1.0, 1.0], [0.0; 3], [0.0; 3]],
        };
        // 1 + 1e-8 rounds to 1 in float after the first term; in double it would not.
        let v = operator_mul(&m, &[1.0, 1e-8, 1e-8]);
        assert_eq!(v.element[0], 1.0);
        let exact = ((1.0f64 + 1e-8) as f32 as f64 + 1e-8) as f32;
        assert_eq!(v.element[0], exact);
    }

    #[test]
    fn bias_correction_scales_rates_by_0_999() {
        let mut ins = Ins::new(Variant::New);
        let mut s = StampedSample::default();
        s.sample[3] = 1.0;
        ins.apply_bias_corrections(&mut s);
        assert_eq!(s.sample[3], 1.0 - 0.001f32 as f64);
        assert_ne!(s.sample[3], 0.999, "the float weight, not the double 0.001");
    }

    #[test]
    fn set_up_consumes_the_first_record() {
        let mut ins = Ins::new(Variant::New);
        let mut text = TextIstream::new("0 3 0 -32.2185 0 0 0 0.5 2 0 0 0 0 0 0 1\n");
        let mut cout = vec![];
        let s = ins.ins_set_up(&mut text, &mut cout);
        assert_eq!(String::from_utf8(cout).unwrap(), "\nBiases: 0 0 0\n");
        assert_eq!(ins.posture[5], 0.5, "heading from the compass");
        let (c, sn) = ((0.5f64).cos() as f32, (0.5f64).sin() as f32);
        assert_eq!(
            ins.velocities[..3],
            [(c * 1.0f32) as f64 * 2.0, (sn * 1.0f32) as f64 * 2.0, 0.0]
        );
        assert_eq!((s.gps_fix, ins.last_time, ins.last_gps_time), (1, 0.0, 0.0));
    }

    #[test]
    fn ins_position_level_step_hand_worked() {
        let mut ins = Ins::new(Variant::New);
        ins.build_rotation_matrix();
        let mut s = StampedSample {
            time: 0.1,
            ..Default::default()
        };
        s.sample[2] = -GRAVITY;
        s.sample[6] = 2.0;
        assert!(ins.ins_position(&mut s, &mut std::io::sink()));
        // Level and at rest: a = K3·(uw − 0) = 1 ft/s², v = 0.1, x = 0.1·0.1.
        assert_eq!(ins.velocities[0], 0.5f32 as f64 * 2.0 * 0.1);
        assert_eq!(ins.posture[0], 0.1 * 0.1);
        assert_eq!(ins.last_time, 0.1);
        assert_eq!(
            s.sample[0], ins.posture[0],
            "the sample now holds the posture"
        );
    }

    #[test]
    fn inclination_error_returns_early_without_advancing_time() {
        let mut ins = Ins::new(Variant::New);
        let mut s = StampedSample {
            time: 0.1,
            ..Default::default()
        };
        s.sample[1] = 40.0;
        let mut cerr = vec![];
        assert!(!ins.ins_position(&mut s, &mut cerr));
        assert_eq!(String::from_utf8(cerr).unwrap(), "\n Inclination error! \n");
        assert_eq!(ins.last_time, 0.0);
        assert_eq!(ins.posture, [0.0; 6]);
        // xIncline is not checked: asin(40/g) is NaN and flows into the state.
        let mut s = StampedSample {
            time: 0.1,
            ..Default::default()
        };
        s.sample[0] = 40.0;
        assert!(ins.ins_position(&mut s, &mut std::io::sink()));
        assert!(ins.posture[4].is_nan());
    }

    #[test]
    fn a_roll_argument_of_exactly_one_integrates() {
        // `fabs(yIncline) > 1` is the test: at θ = 0, ÿ = g gives exactly 1, asin 1 = π/2.
        let mut ins = Ins::new(Variant::New);
        let mut s = StampedSample {
            time: 0.1,
            ..Default::default()
        };
        s.sample[1] = GRAVITY;
        let mut cerr = vec![];
        assert!(ins.ins_position(&mut s, &mut cerr));
        assert!(cerr.is_empty());
        assert_eq!(ins.last_time, 0.1);
        assert!(ins.posture.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn correct_position_divides_before_the_gain() {
        let mut ins = Ins::new(Variant::New);
        ins.posture = [1.0, 2.0, 3.0, 0.0, 0.0, 0.0];
        ins.correct_position(
            &Grid {
                north: 2.0,
                east: 2.0,
                depth: 9.0,
            },
            3.0,
        );
        assert_eq!(ins.posture[..3], [2.0, 2.0, 0.0]);
        assert_eq!(ins.current[0], 0.7f32 as f64 * (1.0 / 3.0));
        assert_eq!(ins.last_gps_time, 3.0);
    }

    #[test]
    fn old_variant_moves_the_current() {
        let mut new = Ins::new(Variant::New);
        let mut old = Ins::new(Variant::Original);
        for ins in [&mut new, &mut old] {
            ins.current = [0.5, 0.0, 0.0];
            ins.build_rotation_matrix();
            let mut s = StampedSample {
                time: 0.1,
                ..Default::default()
            };
            s.sample[2] = -GRAVITY;
            ins.ins_position(&mut s, &mut std::io::sink());
        }
        // New: the current moves the position directly (0.5·0.1); old: it enters the
        // acceleration through K3 (0.5·0.5·0.1·0.1).
        assert_eq!(new.posture[0], (0.0 + 0.5) * 0.1);
        assert_eq!(old.velocities[0], 0.5f32 as f64 * 0.5 * 0.1);
        assert_eq!(old.posture[0], old.velocities[0] * 0.1);
    }
}
