//! Small numeric kernels the hot paths share: a fast, accurate `sin_cos` and the rigid
//! transform the chain is stored as.
//!
//! `libm::sin`/`cos` cost about 15 ns each through their general range reduction; forward
//! kinematics needs one pair per joint, four times per solver iteration, so a pair here is a
//! Cody–Waite reduction plus the fdlibm kernels (about 1 ulp), with `libm` as the fallback
//! for huge or non-finite arguments.

// The kernel coefficients are fdlibm's, kept digit for digit so they can be checked against it.
#![allow(clippy::excessive_precision)]

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

// pi/2 split so that `k * PIO2_HI` is exact for |k| < 2^20 (fdlibm's pio2_1 / pio2_1t).
pub(crate) const PIO2_HI: f64 = 1.570_796_326_734_125_614_17e+00;
pub(crate) const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;
/// Above this, fall back to `libm`'s full range reduction.
pub(crate) const FAST_RANGE: f64 = 1.0e5;
/// 1.5 * 2^52: adding and subtracting it rounds to the nearest integer.
pub(crate) const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

pub(crate) const S1: f64 = -1.666_666_666_666_663_243_48e-01;
pub(crate) const S2: f64 = 8.333_333_333_322_489_461_24e-03;
pub(crate) const S3: f64 = -1.984_126_982_985_794_931_34e-04;
pub(crate) const S4: f64 = 2.755_731_370_707_006_767_89e-06;
pub(crate) const S5: f64 = -2.505_076_025_340_686_341_95e-08;
pub(crate) const S6: f64 = 1.589_690_995_211_550_102_21e-10;

pub(crate) const C1: f64 = 4.166_666_666_666_660_190_37e-02;
pub(crate) const C2: f64 = -1.388_888_888_887_410_957_49e-03;
pub(crate) const C3: f64 = 2.480_158_728_947_672_941_78e-05;
pub(crate) const C4: f64 = -2.755_731_435_139_066_330_35e-07;
pub(crate) const C5: f64 = 2.087_572_321_298_174_827_90e-09;
pub(crate) const C6: f64 = -1.135_964_755_778_819_482_65e-11;

#[inline(always)]
fn kernel_sin(x: f64) -> f64 {
    let z = x * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x + x * z * (S1 + z * r)
}

#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    let z = x * x;
    let r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

/// `x` clamped into `[-limit, limit]`, for a speed limit a caller may have set by hand:
/// [`f64::clamp`] panics on a NaN or negative `limit`, this takes such a limit as 0 (the
/// safe reading of a limit that allows nothing). A NaN `x` stays NaN, as with `f64::clamp`.
#[inline]
pub fn clamp_symmetric(x: f64, limit: f64) -> f64 {
    // `!(limit >= 0.0)` is also true for NaN.
    let limit = if limit >= 0.0 { limit } else { 0.0 };
    x.clamp(-limit, limit)
}

/// A limit as the clamps read it: a negative or NaN one (possible through the public fields
/// of a base that was not validated) allows nothing.
#[inline]
pub(crate) fn limit_or_zero(v: f64) -> f64 {
    if v >= 0.0 {
        v
    } else {
        0.0
    }
}

/// `x` clamped into `[lo, hi]` without [`f64::clamp`]'s panics: a NaN bound is no bound, and
/// when `lo > hi` the result is `hi` (the upper bound wins). A NaN `x` stays NaN. Equal to
/// `x.clamp(lo, hi)` whenever that does not panic.
#[inline]
pub fn clamp_unordered(x: f64, lo: f64, hi: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    // `f64::max`/`min` return the other operand when one is NaN.
    x.max(lo).min(hi)
}

/// `(sin x, cos x)`, accurate to about one ulp, several times faster than two `libm` calls.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // Written so that NaN also takes the fallback.
    if x.is_nan() || x.abs() >= FAST_RANGE {
        return (libm::sin(x), libm::cos(x));
    }
    sin_cos_reduced(x)
}

/// `sin` and `cos` of every entry of `x`.
#[inline]
pub fn sin_cos_array<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    sin_cos_prefix(x, N)
}

/// `sin` and `cos` of the first `len` entries of `x` (the rest are left 0); a chain of
/// capacity N with fewer joints pays only for those it has.
///
/// Stage by stage over the array (reduction, kernels, fix-up), so that each stage is a
/// plain loop the compiler turns into packed SIMD; entries of magnitude 1e5 or more, and
/// NaN, are redone with `libm`.
#[inline]
pub fn sin_cos_prefix<const N: usize>(x: &[f64; N], len: usize) -> ([f64; N], [f64; N]) {
    // A full chain gets loops of constant length, which unroll and vectorise better
    // (760 against 924 instructions per iiwa14 forward call, callgrind).
    if len >= N {
        sin_cos_stages(x, N)
    } else {
        sin_cos_stages(x, len)
    }
}

#[inline(always)]
fn sin_cos_stages<const N: usize>(x: &[f64; N], len: usize) -> ([f64; N], [f64; N]) {
    let mut shifted = [0.0; N];
    let mut r = [0.0; N];
    let mut all_in_range = true;
    for i in 0..len {
        let ok = x[i].abs() < FAST_RANGE;
        all_in_range &= ok;
        let xi = if ok { x[i] } else { 0.0 };
        shifted[i] = xi * core::f64::consts::FRAC_2_PI + ROUND_MAGIC;
        let k = shifted[i] - ROUND_MAGIC;
        r[i] = (xi - k * PIO2_HI) - k * PIO2_LO;
    }
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    for i in 0..len {
        s[i] = kernel_sin(r[i]);
        c[i] = kernel_cos(r[i]);
    }
    for i in 0..len {
        (s[i], c[i]) = quadrant_fix(shifted[i], s[i], c[i]);
    }
    if !all_in_range {
        for i in 0..len {
            if x[i].is_nan() || x[i].abs() >= FAST_RANGE {
                (s[i], c[i]) = (libm::sin(x[i]), libm::cos(x[i]));
            }
        }
    }
    (s, c)
}

/// The fast path of [`sin_cos`], for |x| < 1e5.
#[inline(always)]
fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let shifted = x * core::f64::consts::FRAC_2_PI + ROUND_MAGIC;
    let k = shifted - ROUND_MAGIC;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    quadrant_fix(shifted, kernel_sin(r), kernel_cos(r))
}

/// Maps sin and cos of the reduced argument to those of x. The quadrant k mod 4 sits in the
/// low mantissa bits of `shifted`; the fix-up works on the bit patterns, without branches or
/// float-to-int conversion, so that a loop of these vectorises (random joint angles would
/// also mispredict a `match`).
#[inline(always)]
fn quadrant_fix(shifted: f64, s: f64, c: f64) -> (f64, f64) {
    let q = shifted.to_bits();
    let swap = 0u64.wrapping_sub(q & 1);
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let a = (sb & !swap) | (cb & swap);
    let b = (cb & !swap) | (sb & swap);
    let sin_sign = (q & 2) << 62;
    let cos_sign = (q.wrapping_add(1) & 2) << 62;
    (f64::from_bits(a ^ sin_sign), f64::from_bits(b ^ cos_sign))
}

/// Below this, [`sinc`] and [`sin_cos_small`] use Taylor series: one tick's (half) turn of
/// the cart is that small (0.02 rad for the default cart at 100 Hz), and the series are exact
/// to rounding there (next terms below 3e-18) and skip a `sin_cos`.
pub(crate) const SMALL_ANGLE: f64 = 0.1;

/// sin(u)/u as a series in u² (valid for |u| < [`SMALL_ANGLE`]).
#[inline(always)]
pub(crate) fn sinc_series(u2: f64) -> f64 {
    1.0 - u2 / 6.0 * (1.0 - u2 / 20.0 * (1.0 - u2 / 42.0 * (1.0 - u2 / 72.0)))
}

/// cos(u) as a series in u² (valid for |u| < [`SMALL_ANGLE`]).
#[inline(always)]
pub(crate) fn cos_series(u2: f64) -> f64 {
    1.0 - u2 / 2.0 * (1.0 - u2 / 12.0 * (1.0 - u2 / 30.0 * (1.0 - u2 / 56.0 * (1.0 - u2 / 90.0))))
}

/// `sin(u)/u`, well-conditioned at and near zero.
#[inline]
pub fn sinc(u: f64) -> f64 {
    sinc_and_sin_cos(u).0
}

/// `(sin u, cos u)`, by series for small u (see [`sinc`]), else [`sin_cos`].
#[inline]
pub fn sin_cos_small(u: f64) -> (f64, f64) {
    sinc_and_sin_cos(u).1
}

/// `sin(u)/u` and `(sin u, cos u)` together, for the cart's exact arc, which needs both of
/// the same half turn: one series evaluation (or one `sin_cos`) serves all three.
#[inline]
pub fn sinc_and_sin_cos(u: f64) -> (f64, (f64, f64)) {
    if u.abs() < SMALL_ANGLE {
        let u2 = u * u;
        let p = sinc_series(u2);
        (p, (u * p, cos_series(u2)))
    } else {
        let (s, c) = sin_cos(u);
        (s / u, (s, c))
    }
}

/// Rotation matrix of URDF roll-pitch-yaw angles: `Rz(yaw) * Ry(pitch) * Rx(roll)`.
pub fn rpy_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = sin_cos(rpy[0]);
    let (sp, cp) = sin_cos(rpy[1]);
    let (sy, cy) = sin_cos(rpy[2]);
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// A rigid transform stored as a rotation matrix and a translation: applying it to a point is
/// 9 multiplies, against about 30 for a quaternion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidTransform {
    /// Rotation part (orthonormal).
    pub rotation: Matrix3<f64>,
    /// Translation part, metres.
    pub translation: Vector3<f64>,
}

impl RigidTransform {
    /// The identity transform.
    pub const IDENTITY: Self = Self {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    /// From URDF `xyz` and `rpy`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self {
            rotation: rpy_matrix(rpy),
            translation: Vector3::new(xyz[0], xyz[1], xyz[2]),
        }
    }

    /// `self * other`.
    #[inline]
    pub fn compose(&self, other: &Self) -> Self {
        Self {
            rotation: self.rotation * other.rotation,
            translation: self.rotation * other.translation + self.translation,
        }
    }

    /// Applies the transform to a point.
    #[inline(always)]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// As a nalgebra isometry.
    pub fn to_isometry(&self) -> Isometry3<f64> {
        let rot = Rotation3::from_matrix_unchecked(self.rotation);
        Isometry3::from_parts(
            Translation3::from(self.translation),
            UnitQuaternion::from_rotation_matrix(&rot),
        )
    }
}

impl From<Isometry3<f64>> for RigidTransform {
    fn from(iso: Isometry3<f64>) -> Self {
        Self {
            rotation: *iso.rotation.to_rotation_matrix().matrix(),
            translation: iso.translation.vector,
        }
    }
}

/// A rotation taking `e_z` to the unit vector `k` (used to give every joint a z axis).
pub(crate) fn rotation_z_to(k: &Vector3<f64>) -> Matrix3<f64> {
    // Pick a helper axis not parallel to k, then an orthonormal frame (x, y, k).
    let helper = if k.x.abs() < 0.9 {
        Vector3::new(1.0, 0.0, 0.0)
    } else {
        Vector3::new(0.0, 1.0, 0.0)
    };
    let x = (helper - k * k.dot(&helper)).normalize();
    let y = k.cross(&x);
    Matrix3::from_columns(&[x, y, *k])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sin_cos_matches_libm() {
        let mut x = -50.0;
        while x < 50.0 {
            let (s, c) = sin_cos(x);
            assert!((s - libm::sin(x)).abs() < 4e-16, "sin({x})");
            assert!((c - libm::cos(x)).abs() < 4e-16, "cos({x})");
            x += 0.000_731;
        }
        for x in [1e6, -3e7, f64::INFINITY, f64::NAN] {
            let (s, c) = sin_cos(x);
            assert_eq!(s.to_bits(), libm::sin(x).to_bits());
            assert_eq!(c.to_bits(), libm::cos(x).to_bits());
        }
    }

    #[test]
    fn sin_cos_array_matches_libm() {
        let mut x = [0.0; 7];
        let mut t = -40.0;
        while t < 40.0 {
            for (i, v) in x.iter_mut().enumerate() {
                *v = t + i as f64 * 0.37;
            }
            let (s, c) = sin_cos_array(&x);
            for i in 0..7 {
                assert!((s[i] - libm::sin(x[i])).abs() < 4e-16, "sin({})", x[i]);
                assert!((c[i] - libm::cos(x[i])).abs() < 4e-16, "cos({})", x[i]);
            }
            t += 0.0123;
        }
        let big = [3e5, -1e9, f64::NAN, f64::INFINITY, 0.0, 1.0, 2.0];
        let (s, c) = sin_cos_array(&big);
        for i in 0..7 {
            assert_eq!(s[i].to_bits(), libm::sin(big[i]).to_bits());
            assert_eq!(c[i].to_bits(), libm::cos(big[i]).to_bits());
        }
    }

    #[test]
    fn sinc_is_continuous_at_threshold() {
        for u in [0.0, 1e-9, 9.999e-4, 1.0001e-3, 0.05, 0.0999, 0.1001, 0.5] {
            let exact = if u == 0.0 { 1.0 } else { libm::sin(u) / u };
            assert!((sinc(u) - exact).abs() < 1e-15, "sinc({u})");
        }
    }

    #[test]
    fn small_angle_series_matches_libm() {
        let mut u = -0.3;
        while u < 0.3 {
            let (s, c) = sin_cos_small(u);
            assert!((s - libm::sin(u)).abs() < 3e-17, "sin({u})");
            assert!((c - libm::cos(u)).abs() < 2.3e-16, "cos({u})");
            u += 0.000_37;
        }
    }

    #[test]
    fn z_to_axis_frame_is_a_rotation() {
        for k in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(0.0, -1.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(1.0, 2.0, -3.0).normalize(),
        ] {
            let m = rotation_z_to(&k);
            assert!((m * Vector3::z() - k).norm() < 1e-15);
            assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-15);
            assert!((m.determinant() - 1.0).abs() < 1e-15);
        }
    }
}
