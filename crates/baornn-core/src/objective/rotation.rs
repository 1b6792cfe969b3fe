//! The rotation error of a tick: the angle of R_aᵀ·R (whole, from two columns, or squared),
//! the angle between two axes and the rotation vector log(R), each accurate near zero, where
//! a settled tracking error lives and where an acos of the trace loses half its digits.

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

/// The angle of R_aᵀ·R_b, radians in [0, π]: atan2 of the sine and cosine parts, accurate
/// near 0 where acos of the trace is not.
#[inline]
pub fn rotation_angle(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    let (a, b) = (a.matrix(), b.matrix());
    let mut cos2 = 0.0; // trace(R_aᵀR_b) = 1 + 2 cos θ
    let mut sin_vec = Vector3::zeros(); // Σ a_i × b_i = 2 sin θ · axis
    for i in 0..3 {
        let (ai, bi) = (a.column(i), b.column(i));
        cos2 += ai.dot(&bi);
        sin_vec += ai.cross(&bi);
    }
    half_angle(0.5 * sin_vec.norm(), 0.5 * (cos2 - 1.0))
}

/// The parts of the angle of R_aᵀ·R where R's first two columns are `x` and `y` (its third
/// is x × y): the skew vector 2 sin θ · axis and the trace 1 + 2 cos θ. With fewer products
/// than the whole R_aᵀ·R: its columns are c₀ = R_aᵀx, c₁ = R_aᵀy and c₀ × c₁, of which the
/// trace and the skew part need only three entries of the third.
#[inline]
fn angle_parts_xy(a: &Rotation3<f64>, x: &Vector3<f64>, y: &Vector3<f64>) -> (Vector3<f64>, f64) {
    let at = a.matrix().transpose();
    let (c0, c1) = (at * x, at * y);
    // (c₀ × c₁) entries 0, 1 and 2: M₀₂, M₁₂, M₂₂.
    let m02 = c0.y * c1.z - c0.z * c1.y;
    let m12 = c0.z * c1.x - c0.x * c1.z;
    let m22 = c0.x * c1.y - c0.y * c1.x;
    // The skew part (M₂₁ − M₁₂, M₀₂ − M₂₀, M₁₀ − M₀₁) and trace(M).
    (
        Vector3::new(c1.z - m12, m02 - c0.z, c0.y - c1.x),
        c0.x + c1.y + m22,
    )
}

/// The angle of R_aᵀ·R where R's first two columns are `x` and `y`, as [`rotation_angle`]
/// computes it for the whole R.
#[cfg(test)]
fn rotation_angle_xy(a: &Rotation3<f64>, x: &Vector3<f64>, y: &Vector3<f64>) -> f64 {
    let (sin_vec, trace) = angle_parts_xy(a, x, y);
    half_angle(0.5 * sin_vec.norm(), 0.5 * (trace - 1.0))
}

/// θ² for the angle θ of R_aᵀ·R (R's first two columns `x` and `y`) without a square root
/// or a division where θ is small (the pose objective's settled regime): from
/// σ = sin²θ = ¼‖skew‖², by the series θ² = asin²(sin θ) = σ + σ²/3 + 8σ³/45 + 4σ⁴/35 +
/// 128σ⁵/1575 (+ 128σ⁶/2079 + …), for cos θ > 0 and σ < 2⁻¹² (θ < 0.0156 rad), where the
/// first omitted term is below 5e-20 of θ². Within a few ulps of the squared angle and as
/// accurate near 0 (unit test `the_squared_angle_equals_the_angle_squared`); the angle's
/// half-angle tangent, squared, elsewhere.
#[inline]
pub(super) fn rotation_angle_squared_xy(
    a: &Rotation3<f64>,
    x: &Vector3<f64>,
    y: &Vector3<f64>,
) -> f64 {
    let (sin_vec, trace) = angle_parts_xy(a, x, y);
    let sigma = 0.25 * sin_vec.norm_squared();
    if trace > 1.0 && sigma < SQUARED_SERIES_BELOW {
        sigma
            * (1.0
                + sigma
                    * (1.0 / 3.0
                        + sigma * (8.0 / 45.0 + sigma * (4.0 / 35.0 + sigma * (128.0 / 1575.0)))))
    } else {
        let angle = half_angle(0.5 * sin_vec.norm(), 0.5 * (trace - 1.0));
        angle * angle
    }
}

/// sin²θ below which [`rotation_angle_squared_xy`] sums its series: 2⁻¹².
const SQUARED_SERIES_BELOW: f64 = 1.0 / 4096.0;

/// θ ∈ [0, π] from sin θ ≥ 0 and cos θ as 2·atan(sin θ / (1 + cos θ)), the half-angle
/// tangent: as accurate as atan2 and cheaper; atan2 itself where 1 + cos θ vanishes.
#[inline]
fn half_angle(sin: f64, cos: f64) -> f64 {
    let d = 1.0 + cos;
    if d > 1e-3 {
        2.0 * atan_nonnegative(sin / d)
    } else {
        libm::atan2(sin, cos)
    }
}

/// Below it [`atan_nonnegative`] sums the series (θ under 0.031 rad, 1.8°: where a tracking
/// error settles).
const ATAN_SERIES_BELOW: f64 = 1.0 / 64.0;

/// atan t for t ≥ 0 (or NaN): for t < 1/64 the first five terms of
/// t − t³/3 + t⁵/5 − t⁷/7 + t⁹/9, whose remainder is below t¹¹/11 < 1e-19·t (under half an
/// ulp), in a fifth of libm's time; `libm::atan` above. Within an ulp of `libm::atan` (unit
/// test `atan_series_matches_libm`).
#[inline]
fn atan_nonnegative(t: f64) -> f64 {
    if t < ATAN_SERIES_BELOW {
        let s = t * t;
        let tail = s * (-1.0 / 3.0 + s * (1.0 / 5.0 + s * (-1.0 / 7.0 + s * (1.0 / 9.0))));
        t + t * tail
    } else {
        libm::atan(t)
    }
}

/// The rotation vector log(R) (axis × angle), accurate near the identity (atan2 of the
/// skew and trace parts, where an acos of the trace loses half the digits); near a half turn
/// it falls back to the quaternion's axis.
pub fn rotation_log(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let v = 0.5
        * Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
    let c = 0.5 * (m.trace() - 1.0);
    let s = v.norm();
    if c > -0.9 {
        let angle = libm::atan2(s, c);
        // θ/sin θ → 1 at the identity.
        if s < 1e-300 {
            v
        } else {
            v * (angle / s)
        }
    } else {
        UnitQuaternion::from_rotation_matrix(r).scaled_axis()
    }
}

/// The angle between two unit vectors, radians in [0, π].
#[inline]
pub fn axis_angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    half_angle(a.cross(b).norm(), a.dot(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan_series_matches_libm() {
        // Over the series' whole range, log-spaced, and across its edge.
        let mut worst = 0.0f64;
        let mut t = 1e-300f64;
        while t < 0.1 {
            let (a, b) = (atan_nonnegative(t), libm::atan(t));
            let ulps = (a - b).abs() / (f64::EPSILON * b);
            worst = worst.max(ulps);
            assert!(ulps <= 1.0, "atan({t:e}): {a:e} against {b:e}, {ulps} ulp");
            t *= 1.0001;
        }
        assert_eq!(atan_nonnegative(0.0), 0.0);
        assert!(atan_nonnegative(f64::NAN).is_nan());
        assert!(
            worst > 0.0,
            "the series never differed: the test tests nothing"
        );
    }

    #[test]
    fn the_angle_from_two_columns_equals_the_angle_from_three() {
        let a = Rotation3::from_euler_angles(0.2, -0.4, 1.3);
        for &angle in &[0.0, 1e-9, 2e-4, 0.03, 0.7, 2.5, 3.13] {
            let axis = nalgebra::Unit::new_normalize(Vector3::new(-0.6, 0.2, 0.7));
            let b = a * Rotation3::from_axis_angle(&axis, angle);
            let (x, y) = (
                b.matrix().column(0).into_owned(),
                b.matrix().column(1).into_owned(),
            );
            let (two, three) = (rotation_angle_xy(&a, &x, &y), rotation_angle(&a, &b));
            assert!(
                (two - three).abs() <= 1e-15 + 1e-14 * angle,
                "{angle}: {two} against {three}"
            );
            assert!(
                (two - angle).abs() <= 1e-15 + 1e-14 * angle,
                "{angle}: {two}"
            );
        }
    }

    #[test]
    fn the_squared_angle_equals_the_angle_squared() {
        // Log-spaced angles through the series' range, across its edge (θ ≈ 0.0156) and
        // beyond, up to a half turn, about several axes.
        let a = Rotation3::from_euler_angles(-0.7, 0.3, 2.1);
        let mut series_used = 0;
        let mut angle = 1e-12f64;
        while angle < 3.13 {
            for axis in [
                Vector3::new(0.3, -0.5, 0.8),
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::new(-0.2, 0.9, 0.1),
            ] {
                let axis = nalgebra::Unit::new_normalize(axis);
                let b = a * Rotation3::from_axis_angle(&axis, angle);
                let (x, y) = (
                    b.matrix().column(0).into_owned(),
                    b.matrix().column(1).into_owned(),
                );
                let squared = rotation_angle_squared_xy(&a, &x, &y);
                let reference = rotation_angle_xy(&a, &x, &y);
                let tolerance = 4.0 * f64::EPSILON * reference * reference;
                assert!(
                    (squared - reference * reference).abs() <= tolerance,
                    "{angle:e}: {squared:e} against {:e}",
                    reference * reference
                );
                // And the angle itself, as accurate as the unsquared path.
                assert!((libm::sqrt(squared) - angle).abs() <= 1e-15 + 1e-14 * angle);
                if angle < 0.0156 {
                    series_used += 1;
                }
            }
            angle *= 1.01;
        }
        assert!(series_used > 1000, "the series was hardly exercised");
        let b = a * Rotation3::from_axis_angle(&Vector3::z_axis(), 3.13);
        let (x, y) = (b.matrix().column(0), b.matrix().column(1));
        let near_half_turn = rotation_angle_squared_xy(&a, &x.into_owned(), &y.into_owned());
        assert!((libm::sqrt(near_half_turn) - 3.13).abs() < 1e-12);
    }

    #[test]
    fn rotation_angle_is_the_angle_near_zero_and_far() {
        for &angle in &[0.0, 1e-12, 3e-7, 1e-3, 0.0312, 0.0313, 0.5, 2.0, 3.1, 3.13] {
            let axis = nalgebra::Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8));
            let a = Rotation3::from_euler_angles(0.2, -0.4, 1.3);
            let b = a * Rotation3::from_axis_angle(&axis, angle);
            let got = rotation_angle(&a, &b);
            assert!(
                (got - angle).abs() <= 1e-15 + 1e-14 * angle,
                "{angle}: got {got}"
            );
        }
    }
}
