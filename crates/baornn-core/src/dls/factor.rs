//! The damped factorisations of DLS's step 2: J·Jᵀ + μ²·I with a damping that grows only
//! near singularities, 3 × 3 (Cholesky, σ_min² in closed form) and 6 × 6 (an LDLᵀ whose
//! own factor estimates σ_min² by inverse iteration), behind one small solve trait.

use nalgebra::{Cholesky, Const, Matrix3, Matrix6, SMatrix, SVector, Vector6, U3};

use super::DlsParams;

/// Smallest eigenvalue of a symmetric positive semi-definite 3 × 3 matrix (closed form).
pub(super) fn smallest_eigenvalue(a: &Matrix3<f64>) -> f64 {
    let p1 = a[(0, 1)] * a[(0, 1)] + a[(0, 2)] * a[(0, 2)] + a[(1, 2)] * a[(1, 2)];
    let q = a.trace() / 3.0;
    if p1 <= 1e-300 {
        return a[(0, 0)].min(a[(1, 1)]).min(a[(2, 2)]);
    }
    let (d0, d1, d2) = (a[(0, 0)] - q, a[(1, 1)] - q, a[(2, 2)] - q);
    let p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1;
    let p = libm::sqrt(p2 / 6.0);
    let b = (a - Matrix3::identity() * q) / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = libm::acos(r) / 3.0;
    // Eigenvalues are q + 2p·cos(φ + 2πk/3); the smallest is k = 1.
    q + 2.0 * p * libm::cos(phi + 2.0 * core::f64::consts::FRAC_PI_3)
}

/// The Cholesky factor of J·Jᵀ + μ²·I with step 2's damping, 3 × 3: σ_min² in closed form.
pub(super) fn damped_factor3(p: &DlsParams, jjt: &Matrix3<f64>) -> Option<Cholesky<f64, U3>> {
    let sigma_min2 = smallest_eigenvalue(jjt).max(0.0);
    let eps2 = p.singular_threshold * p.singular_threshold;
    let mut mu2 = p.min_damping * p.min_damping;
    if sigma_min2 < eps2 {
        mu2 += p.damping * p.damping * (1.0 - sigma_min2 / eps2);
    }
    // Symmetric positive definite by construction (μ_min > 0).
    (jjt + Matrix3::identity() * mu2).cholesky()
}

/// A factorisation that solves A·x = b for a symmetric positive definite A.
pub(super) trait Solve<const R: usize> {
    fn solve(&self, b: &SVector<f64, R>) -> SVector<f64, R>;
}

impl<const R: usize> Solve<R> for Cholesky<f64, Const<R>> {
    #[inline]
    fn solve(&self, b: &SVector<f64, R>) -> SVector<f64, R> {
        Cholesky::solve(self, b)
    }
}

/// A = L·D·Lᵀ of a symmetric R × R matrix (unit lower-triangular L, diagonal D), without
/// square roots, on plain arrays: cheaper than nalgebra's generic Cholesky at this size.
#[derive(Clone, Copy)]
pub(super) struct Ldlt<const R: usize> {
    /// `l[i][j]` for j < i.
    l: [[f64; R]; R],
    /// 1/D.
    inv_d: [f64; R],
}

impl<const R: usize> Ldlt<R> {
    /// The factorisation of `a` (its lower triangle is read), or `None` unless every pivot
    /// is positive, that is unless `a` is positive definite (Sylvester's law of inertia).
    #[inline]
    fn new(a: &SMatrix<f64, R, R>) -> Option<Self> {
        let mut l = [[0.0f64; R]; R];
        let mut inv_d = [0.0f64; R];
        // ld[k] = l[i][k]·d[k] of the row being factored.
        for i in 0..R {
            let mut ld = [0.0f64; R];
            for j in 0..i {
                let mut v = a[(i, j)];
                for k in 0..j {
                    v -= ld[k] * l[j][k];
                }
                ld[j] = v;
                l[i][j] = v * inv_d[j];
            }
            let mut v = a[(i, i)];
            for k in 0..i {
                v -= ld[k] * l[i][k];
            }
            // NaN fails the test too.
            if v.is_nan() || v <= 0.0 {
                return None;
            }
            inv_d[i] = 1.0 / v;
        }
        Some(Self { l, inv_d })
    }
}

impl<const R: usize> Solve<R> for Ldlt<R> {
    #[inline]
    fn solve(&self, b: &SVector<f64, R>) -> SVector<f64, R> {
        let mut x = *b;
        for i in 0..R {
            for k in 0..i {
                x[i] -= self.l[i][k] * x[k];
            }
        }
        for i in 0..R {
            x[i] *= self.inv_d[i];
        }
        for i in (0..R).rev() {
            for k in i + 1..R {
                x[i] -= self.l[k][i] * x[k];
            }
        }
        x
    }
}

/// Inverse iterations of [`damped_factor6`]'s estimate of σ_min².
pub(super) const INVERSE_ITERATIONS: usize = 4;

/// The factor of J·Jᵀ + μ²·I with step 2's damping, 6 × 6, without an eigen decomposition.
/// σ_min ≥ ε exactly when J·Jᵀ − ε²·I is positive definite, which one square-root-free
/// LDLᵀ decides: then μ = μ_min, as everywhere away from singularities. Otherwise σ_min²
/// is estimated by [`INVERSE_ITERATIONS`] inverse iterations with the factor of
/// J·Jᵀ + μ_min²·I (the Rayleigh quotient at the last iterate: never below σ_min², and it
/// converges to it at the ratio of the two smallest eigenvalues; the unit tests compare it
/// with the eigenvalues), and J·Jᵀ + μ²·I is factored with that damping.
pub(super) fn damped_factor6(p: &DlsParams, jjt: &Matrix6<f64>) -> Option<Ldlt<6>> {
    let eps2 = p.singular_threshold * p.singular_threshold;
    let mu_min2 = p.min_damping * p.min_damping;
    let shifted = |s: f64| {
        let mut a = *jjt;
        for i in 0..6 {
            a[(i, i)] += s;
        }
        a
    };
    let base = Ldlt::new(&shifted(mu_min2))?;
    if Ldlt::new(&shifted(-eps2)).is_some() {
        return Some(base);
    }
    let sigma_min2 = smallest_eigenvalue_estimate6(&base, jjt);
    if sigma_min2 >= eps2 {
        return Some(base);
    }
    let mu2 = mu_min2 + p.damping * p.damping * (1.0 - sigma_min2 / eps2);
    Ldlt::new(&shifted(mu2))
}

/// σ_min² ≥ 0 of the symmetric `jjt` by inverse iteration with `factor`, the factor of
/// `jjt + μ_min²·I`: the Rayleigh quotient of `jjt` at the last iterate.
pub(super) fn smallest_eigenvalue_estimate6(factor: &Ldlt<6>, jjt: &Matrix6<f64>) -> f64 {
    // A start with a share of every eigenvector but for an exceptional set of measure zero;
    // each iteration multiplies the smallest one's share by λ₂/λ₁ against the next.
    let mut x = Vector6::new(1.0, 0.9, 0.8, 0.7, 0.6, 0.5);
    for _ in 0..INVERSE_ITERATIONS {
        x = factor.solve(&x);
        let n = x.norm();
        if !n.is_finite() || n <= 0.0 {
            return 0.0;
        }
        x /= n;
    }
    x.dot(&(jjt * x)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// J·Jᵀ of a random 6 × 7 J, with its smallest singular value pushed to `sigma_min`.
    fn gram(seed: u64, sigma_min: f64) -> Matrix6<f64> {
        let mut x = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let j = SMatrix::<f64, 6, 7>::from_fn(|_, _| next());
        let svd = j.svd(true, true);
        let mut s = svd.singular_values;
        let k = s.imin();
        s[k] = sigma_min;
        let (u, v_t) = (svd.u.unwrap(), svd.v_t.unwrap());
        let j = u * Matrix6::from_diagonal(&s) * v_t;
        j * j.transpose()
    }

    #[test]
    fn ldlt_solves_and_decides_definiteness() {
        for seed in 0..200 {
            let a = gram(seed, 0.01 + 0.5 * (seed % 7) as f64 / 7.0);
            let b = Vector6::new(0.3, -1.0, 0.2, 0.5, -0.7, 0.1);
            let x = Ldlt::new(&a).expect("positive definite").solve(&b);
            assert!((a * x - b).norm() <= 1e-10 * b.norm() * (1.0 + a.norm() * x.norm()));
            let lambda = a.symmetric_eigenvalues().min();
            // Shifted just below and just above its smallest eigenvalue.
            assert!(Ldlt::new(&(a - Matrix6::identity() * (lambda * 0.99))).is_some());
            assert!(Ldlt::new(&(a - Matrix6::identity() * (lambda * 1.01))).is_none());
        }
        assert!(Ldlt::new(&(Matrix6::identity() * f64::NAN)).is_none());
    }

    #[test]
    fn the_damping_follows_the_smallest_singular_value() {
        let p = DlsParams::default();
        let eps2 = p.singular_threshold * p.singular_threshold;
        let mut estimated = 0;
        for seed in 0..300 {
            let sigma = [0.0, 1e-4, 0.01, 0.03, 0.049, 0.051, 0.2][seed as usize % 7];
            let a = gram(seed, sigma);
            let exact = a.symmetric_eigenvalues().min().max(0.0);
            let b = Vector6::new(0.3, -1.0, 0.2, 0.5, -0.7, 0.1);
            let x = damped_factor6(&p, &a).unwrap().solve(&b);
            // The step with the damping of the exact σ_min (the eigen decomposition's).
            let mut mu2 = p.min_damping * p.min_damping;
            if exact < eps2 {
                mu2 += p.damping * p.damping * (1.0 - exact / eps2);
            }
            let want = (a + Matrix6::identity() * mu2)
                .cholesky()
                .unwrap()
                .solve(&b);
            assert!(
                (x - want).norm() <= 1e-4 * want.norm(),
                "σ_min {sigma}: {x} against {want}"
            );
            if exact < eps2 {
                let base = Ldlt::new(&(a + Matrix6::identity() * p.min_damping.powi(2))).unwrap();
                let est = smallest_eigenvalue_estimate6(&base, &a);
                assert!(est >= exact * (1.0 - 1e-9) - 1e-15, "{est} < {exact}");
                // μ² moves by μ_max²/ε² times the error of σ_min²: here under 0.1 % of ε².
                assert!(est - exact <= 1e-3 * eps2, "σ_min² {est} against {exact}");
                estimated += 1;
            }
        }
        assert!(estimated > 50, "only {estimated} near-singular cases");
    }

    #[test]
    fn smallest_eigenvalue_of_known_matrices() {
        let d = Matrix3::from_diagonal(&Vector3::new(3.0, 0.5, 2.0));
        assert!((smallest_eigenvalue(&d) - 0.5).abs() < 1e-14);
        // R·diag·Rᵀ has the same eigenvalues.
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1);
        let a = r.matrix() * d * r.matrix().transpose();
        assert!((smallest_eigenvalue(&a) - 0.5).abs() < 1e-12);
        let singular = Matrix3::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 2.0);
        assert!(smallest_eigenvalue(&singular).abs() < 1e-12);
    }
}
