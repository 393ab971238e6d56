//! The thesis mission has the shape chapter III and the printed `*trajectory*` describe, and
//! the parts of robot-kinematics.cl the mission does not call still compute the right thing.

use approx::assert_abs_diff_eq;
use nalgebra::DMatrix;
use sans_oracle::io::mission::field;
use sans_oracle::io::segments::thesis_trajectory;
use sans_oracle::io::simulate::{sim_lisp, Current, ThesisNoise};
use sans_port::robot_kinematics::matrix_inverse;

fn mission() -> Vec<[f32; 16]> {
    sim_lisp(
        &thesis_trajectory(),
        &Current::thesis_calm(),
        ThesisNoise::None,
        0,
    )
    .unwrap()
    .records
    .iter()
    .map(|r| r.single)
    .collect()
}

fn at(m: &[[f32; 16]], t: f32) -> [f32; 16] {
    *m.iter().find(|r| r[field::TIME] >= t - 1e-3).unwrap()
}

#[test]
fn thesis_mission_has_the_described_shape() {
    let m = mission();
    // Speed settles to 3 ft/s with a first-order lag (gain 1: 95 % after 3 s).
    assert_abs_diff_eq!(at(&m, 10.0)[field::WATER_SPEED], 3.0, epsilon = 1e-3);
    assert!(at(&m, 1.0)[field::WATER_SPEED] < 2.0);
    // Heading ≈ 1.0 rad after the first turn (0.1 rad/s from 1 s to 11 s).
    let heading = at(&m, 12.0)[field::HEADING];
    assert_abs_diff_eq!(heading, 1.0, epsilon = 0.01);
    // Depth reaches ≈ 0.5 ft without large overshoot in the first dive.
    let dive: Vec<f32> = m
        .iter()
        .filter(|r| (11.0..90.0).contains(&r[field::TIME]))
        .map(|r| r[field::DEPTH])
        .collect();
    let max = dive.iter().cloned().fold(f32::MIN, f32::max);
    assert!((0.45..0.56).contains(&max), "max depth {max}");
    assert_abs_diff_eq!(at(&m, 85.0)[field::DEPTH], 0.5, epsilon = 0.02);
    // Roll peaks ≈ 0.18 rad near 43 s.
    let (t_peak, roll_peak) = m
        .iter()
        .filter(|r| r[field::TIME] < 100.0)
        .map(|r| (r[field::TIME], r[field::ROLL]))
        .fold((0.0, f32::MIN), |a, b| if b.1 > a.1 { b } else { a });
    assert_abs_diff_eq!(roll_peak, 0.18, epsilon = 0.005);
    assert_abs_diff_eq!(t_peak, 43.0, epsilon = 0.2);
    // GPS fixes only while surfaced, once a second, in every surfaced period.
    for r in &m {
        if r[field::GPS_FIX] == 1.0 {
            assert!(r[field::DEPTH] < 0.25);
        }
    }
    for window in [(0.0, 11.0), (90.0, 120.0), (190.0, 220.0), (280.0, 300.0)] {
        let n = m
            .iter()
            .filter(|r| r[field::GPS_FIX] == 1.0 && (window.0..window.1).contains(&r[field::TIME]))
            .count();
        assert!(n >= 9, "{window:?}: {n} fixes");
    }
    assert!(m.iter().all(|r| r.iter().all(|x| x.is_finite())));
}

#[test]
fn matrix_inverse_matches_nalgebra() {
    let cases: Vec<Vec<Vec<f32>>> = vec![
        vec![vec![4.0, 7.0], vec![2.0, 6.0]],
        vec![
            vec![0.0, 1.0, 2.0],
            vec![1.0, 0.0, 3.0],
            vec![4.0, -3.0, 8.0],
        ],
        vec![
            vec![2.0, -1.0, 0.0, 0.5],
            vec![-1.0, 2.0, -1.0, 0.0],
            vec![0.0, -1.0, 2.0, 1.0],
            vec![0.25, 0.0, 1.0, 3.0],
        ],
        vec![vec![5.0]],
    ];
    for m in cases {
        let n = m.len();
        let ours = matrix_inverse(&m).expect("invertible");
        let theirs = DMatrix::from_fn(n, n, |i, j| m[i][j] as f64)
            .try_inverse()
            .unwrap();
        for i in 0..n {
            for j in 0..n {
                assert_abs_diff_eq!(ours[i][j] as f64, theirs[(i, j)], epsilon = 1e-5);
            }
        }
    }
}

/// `sim-ref`'s thesis noise model has the half-widths of the LISP's
/// `add-noise-to-mission-data` (which draws `(random limit)` and subtracts it from limit/2),
/// sensor by sensor in the LISP's order, and leaves speed, position and GPS exact.
#[test]
fn the_reference_thesis_noise_model_is_the_lisp_one() {
    use sans_reference::noise::{NoiseModel, SensorNoise};
    let mut limits = vec![];
    let mut record = [[0.0f32; 16]];
    sans_port::perfect_autopilot::add_noise_to_mission_data(&mut record, &mut |limit| {
        limits.push(limit);
        0.0
    });
    let model = NoiseModel::thesis(7);
    let sensors = [
        model.ax,
        model.ay,
        model.az,
        model.p,
        model.q,
        model.r,
        model.heading,
    ];
    assert_eq!(limits.len(), sensors.len());
    for (sensor, limit) in sensors.iter().zip(&limits) {
        // The same decimal: the reference holds it as the nearest f64.
        let half: f64 = (*limit / 2.0).to_string().parse().unwrap();
        assert_eq!(*sensor, SensorNoise::uniform(half), "limit {limit}");
    }
    let exact = SensorNoise::default();
    assert_eq!(
        (
            model.water_speed,
            model.gps.north,
            model.gps.east,
            model.seed
        ),
        (exact, exact, exact, 7)
    );
}
