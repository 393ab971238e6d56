//! Port of robot-kinematics.cl (R. B. McGhee), thesis Appendix B.D: matrix and vector
//! functions and the translational, rotational and transformation operators.
//!
//! A LISP matrix is a list of row vectors. The functions the simulation and the filter call on
//! every sample work on fixed-size arrays (no allocation); the list-processing functions that
//! only `matrix-inverse` uses work on `Vec` rows, as the lists they are. All arithmetic is
//! single-float (QUIRK(L1)) and keeps the LISP evaluation order: `(* a b c)` is `(a*b)*c` and
//! `(apply '+ ...)` folds from the left (docs/PORTING-NOTES.md §3).

use crate::common_lisp::{cos, sin, tan};

/// A list of row vectors, as `matrix-inverse` and its helpers see a matrix.
pub type ListMatrix = Vec<Vec<f32>>;

/// Port of `(defun transpose (matrix) ...)`, robot-kinematics.cl.
pub fn transpose<const R: usize, const C: usize>(matrix: &[[f32; C]; R]) -> [[f32; R]; C] {
    let mut out = [[0.0; R]; C];
    for (i, row) in matrix.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            out[j][i] = x;
        }
    }
    out
}

/// Port of `(defun dot-product (vector-1 vector-2) ...)`: `(apply '+ (mapcar '* v1 v2))`,
/// a left fold; `mapcar` stops at the shorter vector.
#[inline]
pub fn dot_product(vector_1: &[f32], vector_2: &[f32]) -> f32 {
    let mut products = vector_1.iter().zip(vector_2).map(|(a, b)| a * b);
    // (+) of no arguments is 0; of one argument, that argument.
    let Some(first) = products.next() else {
        return 0.0;
    };
    products.fold(first, |sum, x| sum + x)
}

/// Port of `(defun vector-magnitude (vector) ...)`.
pub fn vector_magnitude(vector: &[f32]) -> f32 {
    dot_product(vector, vector).sqrt()
}

/// Port of `(defun post-multiply (matrix vector) ...)`: one dot product per row.
#[inline]
pub fn post_multiply<const R: usize, const C: usize>(
    matrix: &[[f32; C]; R],
    vector: &[f32; C],
) -> [f32; R] {
    std::array::from_fn(|i| dot_product(&matrix[i], vector))
}

/// Port of `(defun pre-multiply (vector matrix) ...)`.
pub fn pre_multiply<const R: usize, const C: usize>(
    vector: &[f32; R],
    matrix: &[[f32; C]; R],
) -> [f32; C] {
    post_multiply(&transpose(matrix), vector)
}

/// Port of `(defun matrix-multiply (A B) ...)`: each row of A pre-multiplies B.
pub fn matrix_multiply<const R: usize, const K: usize, const C: usize>(
    a: &[[f32; K]; R],
    b: &[[f32; C]; K],
) -> [[f32; C]; R] {
    std::array::from_fn(|i| pre_multiply(&a[i], b))
}

/// Port of `(defun chain-multiply (L) ...)`: the LISP takes a list of *names* and `eval`s
/// them; the port takes the matrices. Right-associated, as the recursion is.
pub fn chain_multiply<const N: usize>(l: &[[[f32; N]; N]]) -> [[f32; N]; N] {
    assert!(l.len() >= 2, "chain-multiply needs at least two matrices");
    if l.len() == 2 {
        matrix_multiply(&l[0], &l[1])
    } else {
        matrix_multiply(&l[0], &chain_multiply(&l[1..]))
    }
}

/// Port of `(defun cycle-left (matrix) ...)`.
pub fn cycle_left(matrix: &ListMatrix) -> ListMatrix {
    matrix.iter().map(|row| row_cycle_left(row)).collect()
}

/// Port of `(defun row-cycle-left (row) ...)`.
pub fn row_cycle_left(row: &[f32]) -> Vec<f32> {
    let mut out = row.to_vec();
    if !out.is_empty() {
        out.rotate_left(1);
    }
    out
}

/// Port of `(defun cycle-up (matrix) ...)`.
pub fn cycle_up(matrix: &ListMatrix) -> ListMatrix {
    let mut out = matrix.clone();
    if !out.is_empty() {
        out.rotate_left(1);
    }
    out
}

/// Port of `(defun unit-vector (one-column length) ...)`. Column count starts at 1.
pub fn unit_vector(one_column: usize, length: usize) -> Vec<f32> {
    (1..=length)
        .map(|n| if n == one_column { 1.0 } else { 0.0 })
        .collect()
}

/// Port of `(defun unit-matrix (size) ...)`.
pub fn unit_matrix(size: usize) -> ListMatrix {
    (1..=size)
        .map(|row_number| unit_vector(row_number, size))
        .collect()
}

/// Port of `(defun concat-matrix (A B) ...)`: A and B have equal numbers of rows.
pub fn concat_matrix(a: &ListMatrix, b: &ListMatrix) -> ListMatrix {
    if a.is_empty() {
        return b.clone();
    }
    a.iter()
        .zip(b)
        .map(|(ra, rb)| ra.iter().chain(rb).copied().collect())
        .collect()
}

/// Port of `(defun augment (matrix) ...)`.
pub fn augment(matrix: &ListMatrix) -> ListMatrix {
    concat_matrix(matrix, &unit_matrix(matrix.len()))
}

/// Port of `(defun normalize-row (row) ...)`: `(scalar-multiply (/ 1.0 (car row)) row)`.
pub fn normalize_row(row: &[f32]) -> Vec<f32> {
    scalar_multiply(1.0 / row[0], &row.to_vec())
}

/// Port of `(defun scalar-multiply (scalar vector) ...)`: `(* scalar element)` for each element.
/// Works on a fixed-size array (the per-sample path) or a `Vec` row.
#[inline]
#[allow(
    clippy::assign_op_pattern,
    reason = "the LISP's `(* scalar x)`, in its operand order"
)]
pub fn scalar_multiply<V: AsMut<[f32]> + Clone>(scalar: f32, vector: &V) -> V {
    let mut out = vector.clone();
    for x in out.as_mut() {
        *x = scalar * *x;
    }
    out
}

/// Port of `(defun solve-first-column (matrix) ...)`: reduces the first column to (1 0 ... 0).
///
/// QUIRK(RK7): as printed, the step form is `(scalar-multiply (- (caar remaining-row-list)
/// first-row))`, which subtracts a list from a number and cannot run. The port reads it as
/// `(scalar-multiply (- (caar remaining-row-list)) first-row)`, the Gauss–Jordan step that
/// `matrix-inverse` needs (pinned by `matrix_inverse_matches_nalgebra`).
pub fn solve_first_column(matrix: &ListMatrix) -> ListMatrix {
    let first_row = normalize_row(&matrix[0]);
    let mut answer = vec![first_row.clone()];
    for row in &matrix[1..] {
        answer.push(vector_add(row, &scalar_multiply(-row[0], &first_row)));
    }
    answer
}

/// Port of `(defun vector-add (vector-1 vector-2) ...)`: `(mapcar '+ v1 v2)`.
#[inline]
pub fn vector_add<V: AsRef<[f32]> + AsMut<[f32]> + Clone>(vector_1: &V, vector_2: &V) -> V {
    let mut out = vector_1.clone();
    for (x, y) in out.as_mut().iter_mut().zip(vector_2.as_ref()) {
        *x += *y;
    }
    out
}

/// Port of `(defun vector-subtract (vector-1 vector-2) ...)`: `(mapcar '- v1 v2)`.
pub fn vector_subtract<V: AsRef<[f32]> + AsMut<[f32]> + Clone>(vector_1: &V, vector_2: &V) -> V {
    let mut out = vector_1.clone();
    for (x, y) in out.as_mut().iter_mut().zip(vector_2.as_ref()) {
        *x -= *y;
    }
    out
}

/// Port of `(defun first-square (matrix) ...)`: the leftmost square matrix of the argument.
pub fn first_square(matrix: &ListMatrix) -> ListMatrix {
    let size = matrix.len();
    matrix.iter().map(|row| firstn(size, row)).collect()
}

/// Port of `(defun firstn (n list) ...)`.
pub fn firstn<T: Clone>(n: usize, list: &[T]) -> Vec<T> {
    list[..n.min(list.len())].to_vec()
}

/// Port of `(defun max-car-firstn (n list) ...)`.
pub fn max_car_firstn(n: usize, list: &ListMatrix) -> ListMatrix {
    let mut out = max_car_first(&firstn(n, list));
    out.extend_from_slice(&list[n.min(list.len())..]);
    out
}

/// Port of `(defun matrix-inverse (M) ...)`: Gauss–Jordan on the augmented matrix with partial
/// pivoting over the rows not yet reduced; `None` for a singular matrix (the LISP returns nil).
///
/// QUIRK(RK2): the printed `do` never closes its variable list; the port reads it closed after
/// `(n (1- (length M)) (1- n))` (INTERPRETATION.md RK2).
pub fn matrix_inverse(m: &ListMatrix) -> Option<ListMatrix> {
    // `do` steps in parallel: the new M1 is computed with the old n.
    let mut m1 = Some(max_car_first(&augment(m)));
    let mut n = m.len() as isize - 1;
    loop {
        if n < 0 || m1.is_none() {
            return m1.map(|m1| first_square(&m1));
        }
        let current = m1.take().expect("checked above");
        m1 = if current[0][0] == 0.0 {
            None
        } else {
            Some(solve_first_column(&current))
        };
        m1 = m1.map(|m1| max_car_firstn(n as usize, &cycle_left(&cycle_up(&m1))));
        n -= 1;
    }
}

/// Port of `(defun max-car-first (L) ...)`: moves the list with the largest |car| to the head.
/// The recursion (and its `append`, which moves a losing head to the end) is kept as printed.
pub fn max_car_first(l: &ListMatrix) -> ListMatrix {
    if l.len() <= 1 {
        return l.clone();
    }
    let rest = max_car_first(&l[1..].to_vec());
    if l[0][0].abs() > rest[0][0].abs() {
        l.clone()
    } else {
        let mut out = rest;
        out.push(l[0].clone());
        out
    }
}

/// Port of `(defun dh-matrix (cosrotate sinrotate costwist sintwist length translate) ...)`.
pub fn dh_matrix(
    cosrotate: f32,
    sinrotate: f32,
    costwist: f32,
    sintwist: f32,
    length: f32,
    translate: f32,
) -> [[f32; 4]; 4] {
    [
        [
            cosrotate,
            -(costwist * sinrotate),
            sintwist * sinrotate,
            length * cosrotate,
        ],
        [
            sinrotate,
            costwist * cosrotate,
            -(sintwist * cosrotate),
            length * sinrotate,
        ],
        [0.0, sintwist, costwist, translate],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Port of `(defun homogeneous-transform (azimuth elevation roll x y z) ...)`.
pub fn homogeneous_transform(
    azimuth: f32,
    elevation: f32,
    roll: f32,
    x: f32,
    y: f32,
    z: f32,
) -> [[f32; 4]; 4] {
    let (spsi, cpsi, sth) = (sin(azimuth), cos(azimuth), sin(elevation));
    let (cth, sphi, cphi) = (cos(elevation), sin(roll), cos(roll));
    [
        [
            cpsi * cth,
            cpsi * sth * sphi - spsi * cphi,
            cpsi * sth * cphi + spsi * sphi,
            x,
        ],
        [
            spsi * cth,
            cpsi * cphi + spsi * sth * sphi,
            spsi * sth * cphi - cpsi * sphi,
            y,
        ],
        [-sth, cth * sphi, cth * cphi, z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Port of `(defun inverse-H (H) ...)`: inverse of a 4×4 homogeneous transform.
///
/// QUIRK(RK4): the printed `let*` closes its bindings early (one extra `)` after `minus-P`);
/// the port reads the three bindings as bindings (INTERPRETATION.md RK4a/b).
pub fn inverse_h(h: &[[f32; 4]; 4]) -> [[f32; 4]; 4] {
    let minus_p = [-h[0][3], -h[1][3], -h[2][3]];
    let r = [
        [h[0][0], h[0][1], h[0][2]],
        [h[1][0], h[1][1], h[1][2]],
        [h[2][0], h[2][1], h[2][2]],
    ];
    let inverse_r = transpose(&r);
    let inverse_p = post_multiply(&inverse_r, &minus_p);
    [
        [
            inverse_r[0][0],
            inverse_r[0][1],
            inverse_r[0][2],
            inverse_p[0],
        ],
        [
            inverse_r[1][0],
            inverse_r[1][1],
            inverse_r[1][2],
            inverse_p[1],
        ],
        [
            inverse_r[2][0],
            inverse_r[2][1],
            inverse_r[2][2],
            inverse_p[2],
        ],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Port of `(defun rotation-matrix (azimuth elevation roll) ...)`: body to earth.
///
/// QUIRK(RK5): as printed, row 1 is never closed and rows 2 and 3 nest inside it; the port
/// closes row 1 as `homogeneous-transform` does (INTERPRETATION.md RK5a/b).
#[inline]
pub fn rotation_matrix(azimuth: f32, elevation: f32, roll: f32) -> [[f32; 3]; 3] {
    let (spsi, cpsi, sth) = (sin(azimuth), cos(azimuth), sin(elevation));
    let (cth, sphi, cphi) = (cos(elevation), sin(roll), cos(roll));
    [
        [
            cpsi * cth,
            cpsi * sth * sphi - spsi * cphi,
            cpsi * sth * cphi + spsi * sphi,
        ],
        [
            spsi * cth,
            cpsi * cphi + spsi * sth * sphi,
            spsi * sth * cphi - cpsi * sphi,
        ],
        [-sth, cth * sphi, cth * cphi],
    ]
}

/// Port of `(defun body-rate-to-euler-rate-matrix (azimuth elevation roll) ...)`: equation (20).
/// `sth` is computed and unused, as in the original.
#[inline]
pub fn body_rate_to_euler_rate_matrix(_azimuth: f32, elevation: f32, roll: f32) -> [[f32; 3]; 3] {
    let _sth = sin(elevation);
    let (cth, tth) = (cos(elevation), tan(elevation));
    let (sphi, cphi) = (sin(roll), cos(roll));
    [
        [1.0, tth * sphi, tth * cphi],
        [0.0, cphi, -sphi],
        [0.0, sphi / cth, cphi / cth],
    ]
}

/// Port of `(defun rad-to-deg (angle) ...)`. The constant is a single-float literal.
#[allow(
    clippy::excessive_precision,
    reason = "the LISP's constant as written; the reader rounds it to single float"
)]
pub fn rad_to_deg(angle: f32) -> f32 {
    57.295_779_513_082_3_f32 * angle
}

/// Port of `(defun deg-to-rad (angle) ...)`. The constant is a single-float literal.
#[allow(
    clippy::excessive_precision,
    reason = "the LISP's constant as written; the reader rounds it to single float"
)]
pub fn deg_to_rad(angle: f32) -> f32 {
    0.017_453_292_519_943_295_f32 * angle
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_product_folds_from_the_left() {
        // (1e8 + 1) + -1e8 = 0 in single precision; reassociated it would be 1.
        assert_eq!(dot_product(&[1e8, 1.0, -1e8], &[1.0, 1.0, 1.0]), 0.0);
        assert_eq!(dot_product(&[], &[]), 0.0);
        assert_eq!(dot_product(&[2.0, 3.0], &[4.0, 5.0, 6.0]), 23.0);
        assert_eq!(vector_magnitude(&[3.0, 4.0]), 5.0);
    }

    #[test]
    fn products_and_transposes() {
        let a = [[1.0, 2.0], [3.0, 4.0]];
        let b = [[0.0, 1.0], [1.0, 0.0]];
        assert_eq!(transpose(&a), [[1.0, 3.0], [2.0, 4.0]]);
        assert_eq!(post_multiply(&a, &[1.0, 1.0]), [3.0, 7.0]);
        assert_eq!(pre_multiply(&[1.0, 1.0], &a), [4.0, 6.0]);
        assert_eq!(matrix_multiply(&a, &b), [[2.0, 1.0], [4.0, 3.0]]);
        assert_eq!(chain_multiply(&[a, b, b]), a);
        assert_eq!(scalar_multiply(2.0, &[1.0, -0.5]), [2.0, -1.0]);
        assert_eq!(vector_add(&[1.0, 2.0], &[0.5, 0.5]), [1.5, 2.5]);
        assert_eq!(vector_subtract(&[1.0, 2.0], &[0.5, 0.5]), [0.5, 1.5]);
    }

    #[test]
    fn list_helpers() {
        assert_eq!(unit_matrix(2), vec![vec![1.0, 0.0], vec![0.0, 1.0]]);
        assert_eq!(unit_vector(2, 3), vec![0.0, 1.0, 0.0]);
        assert_eq!(row_cycle_left(&[1.0, 2.0, 3.0]), vec![2.0, 3.0, 1.0]);
        let m = vec![vec![1.0, 2.0], vec![3.0, 4.0]];
        assert_eq!(cycle_up(&m), vec![vec![3.0, 4.0], vec![1.0, 2.0]]);
        assert_eq!(cycle_left(&m), vec![vec![2.0, 1.0], vec![4.0, 3.0]]);
        assert_eq!(augment(&m)[1], vec![3.0, 4.0, 0.0, 1.0]);
        assert_eq!(first_square(&augment(&m)), m);
        assert_eq!(firstn(1, &[7, 8]), vec![7]);
        assert_eq!(max_car_first(&m), vec![vec![3.0, 4.0], vec![1.0, 2.0]]);
        assert_eq!(max_car_firstn(1, &m), m);
        assert_eq!(normalize_row(&[2.0, 1.0]), vec![1.0, 0.5]);
        assert_eq!(
            solve_first_column(&m),
            vec![vec![1.0, 2.0], vec![0.0, -2.0]]
        );
    }

    #[test]
    fn matrix_inverse_of_singular_is_nil() {
        assert_eq!(matrix_inverse(&vec![vec![1.0, 2.0], vec![2.0, 4.0]]), None);
        assert_eq!(matrix_inverse(&vec![vec![0.0, 0.0], vec![0.0, 0.0]]), None);
    }

    #[test]
    fn rotation_matrix_is_homogeneous_transform_without_translation() {
        let h = homogeneous_transform(0.3, -0.2, 0.1, 1.0, 2.0, 3.0);
        let r = rotation_matrix(0.3, -0.2, 0.1);
        for i in 0..3 {
            assert_eq!(&h[i][..3], &r[i][..]);
        }
        assert_eq!([h[0][3], h[1][3], h[2][3]], [1.0, 2.0, 3.0]);
        let hi = inverse_h(&h);
        let id = matrix_multiply(&hi, &h);
        for (i, row) in id.iter().enumerate() {
            for (j, x) in row.iter().enumerate() {
                assert!((x - if i == j { 1.0 } else { 0.0 }).abs() < 1e-6, "{id:?}");
            }
        }
    }

    #[test]
    fn body_rate_matrix_level_is_identity() {
        assert_eq!(
            body_rate_to_euler_rate_matrix(1.0, 0.0, 0.0),
            [[1.0, 0.0, 0.0], [0.0, 1.0, -0.0], [0.0, 0.0, 1.0]]
        );
        let t = body_rate_to_euler_rate_matrix(0.0, 0.2, 0.1);
        assert_eq!(t[0][1], tan(0.2) * sin(0.1));
        assert_eq!(t[2][2], cos(0.1) / cos(0.2));
    }

    #[test]
    fn angle_conversions() {
        assert!((rad_to_deg(std::f32::consts::PI) - 180.0).abs() < 1e-4);
        assert!((deg_to_rad(180.0) - std::f32::consts::PI).abs() < 1e-6);
    }

    #[test]
    fn dh_matrix_hand_worked() {
        // cos/sin of the rotation .6/.8, of the twist .28/.96, length 2, offset 3.
        let (cr, sr, ct, st) = (0.6f32, 0.8f32, 0.28f32, 0.96f32);
        assert_eq!(
            dh_matrix(cr, sr, ct, st, 2.0, 3.0),
            [
                [cr, -(ct * sr), st * sr, 2.0 * cr],
                [sr, ct * cr, -(st * cr), 2.0 * sr],
                [0.0, st, ct, 3.0],
                [0.0, 0.0, 0.0, 1.0],
            ]
        );
        let m = dh_matrix(cr, sr, ct, st, 2.0, 3.0);
        assert_eq!((m[0][1], m[0][2], m[0][3]), (-0.224, 0.768, 1.2));
        assert_eq!((m[1][1], m[1][2], m[1][3]), (0.16800001, -0.57600003, 1.6));
    }

    #[test]
    fn max_car_first_keeps_a_leading_maximum_and_moves_a_tie() {
        assert_eq!(
            max_car_first(&vec![vec![3.0], vec![1.0]]),
            vec![vec![3.0], vec![1.0]]
        );
        // |2| > |−2| is false: the head goes behind the rest, as the recursion prints it.
        assert_eq!(
            max_car_first(&vec![vec![2.0], vec![-2.0]]),
            vec![vec![-2.0], vec![2.0]]
        );
        assert_eq!(
            max_car_first(&vec![vec![1.0], vec![-5.0], vec![3.0]]),
            vec![vec![-5.0], vec![3.0], vec![1.0]]
        );
    }
}
