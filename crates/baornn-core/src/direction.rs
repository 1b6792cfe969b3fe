//! Random search directions: uniform on the unit sphere in R^(m+3) (R^m for a fixed base).

use mm_kinematics::RobotState;
use rand::RngExt;
use rand_distr::StandardNormal;

/// A direction uniform on the unit sphere of the first `dim` entries of Θ (a normalised
/// Gaussian vector); the other entries are zero. Without `with_base` (a fixed base) the base
/// entries are zero too and the sphere is that of the joints.
#[inline]
pub fn random_unit_direction<const N: usize, R: rand::Rng + ?Sized>(
    rng: &mut R,
    dim: usize,
    with_base: bool,
) -> RobotState<N> {
    let mut b = RobotState::<N>::default();
    let m = dim - 3;
    let mut norm2 = 0.0;
    // A zero vector has probability zero but must not divide by zero: draw again.
    while norm2 == 0.0 {
        if with_base {
            b.cart.x = rng.sample(StandardNormal);
            b.cart.y = rng.sample(StandardNormal);
            b.cart.psi = rng.sample(StandardNormal);
            norm2 = b.cart.x * b.cart.x + b.cart.y * b.cart.y + b.cart.psi * b.cart.psi;
        }
        for q in &mut b.q[..m] {
            *q = rng.sample(StandardNormal);
            norm2 += *q * *q;
        }
    }
    let inv = 1.0 / libm::sqrt(norm2);
    b.cart.x *= inv;
    b.cart.y *= inv;
    b.cart.psi *= inv;
    for q in &mut b.q[..m] {
        *q *= inv;
    }
    b
}

/// `a + s·b` over the first `dim` entries.
#[inline]
pub fn axpy<const N: usize>(
    a: &RobotState<N>,
    s: f64,
    b: &RobotState<N>,
    dim: usize,
) -> RobotState<N> {
    let mut out = *a;
    out.cart.x += s * b.cart.x;
    out.cart.y += s * b.cart.y;
    out.cart.psi += s * b.cart.psi;
    for (o, bi) in out.q[..dim - 3].iter_mut().zip(&b.q[..dim - 3]) {
        *o += s * bi;
    }
    out
}
