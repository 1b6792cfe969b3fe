//! Damped least squares (DLS): the standard Jacobian method, on the same problem, constraints
//! and projection as BAORNN and PSO, as a baseline.
//!
//! Variables of a tick: the joint increments Δθ (rad or m) and the base command integrated over
//! the tick ρ = u·Ts (for a cart the wheel rotations φ̇·Ts, rad, so that both are angles and
//! the damping weighs them alike; for an omnidirectional base the body displacements; none for
//! a fixed base). Their 3 × (m + b) position Jacobian J = [J_θ | J_ρ] has base columns that
//! only move the tip the ways the base can (for a cart h = 0 holds by construction). One
//! iteration:
//!
//! 1. e = x_r − F(Θ), its length capped at `max_error_step` (a far target would otherwise ask
//!    for one enormous linear step);
//! 2. y = (J·Jᵀ + μ²·I)⁻¹·e with a damping that grows only near singularities:
//!    μ² = μ_min² + μ_max²·(1 − (σ_min/ε)²) when the smallest singular value σ_min < ε;
//! 3. Δθ = J_θᵀ·y, Δρ = J_ρᵀ·y; the joints and base command are updated, the base integrated
//!    from Θ_k with the new command, and the state projected with the same P_Ω;
//! 4. a joint or command entry already on a bound whose step points outward is dropped from J
//!    and the system solved again (an active set), and the step is then scaled as a whole so
//!    that it stays within the tick's joint box and command limits: clipping entries one by
//!    one would turn it off the descent direction, and the robot could stall far from the
//!    target;
//! 5. the best state of the tick is kept.
//!
//! Fixed-size 3 × 3 algebra only: no heap, no_std. Each iteration costs one Jacobian pass and
//! one forward-kinematics pass; both count as evaluations.

use mm_kinematics::RobotState;
use nalgebra::{Matrix3, Vector3};

use crate::error::CoreError;
use crate::problem::TrackingProblem;
use crate::projection::Constraint;
use crate::solver::{check_tick_inputs, TickOutcome, TrackingSolver};

/// Parameters of [`Dls`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DlsParams {
    /// Iterations per tick (≥ 1).
    pub iterations: u32,
    /// Largest damping μ_max, reached at a singularity (default 0.05).
    pub damping: f64,
    /// Damping always present, μ_min (default 1e-4): keeps the 3 × 3 system well posed.
    pub min_damping: f64,
    /// Smallest singular value ε below which damping sets in (default 0.05).
    pub singular_threshold: f64,
    /// Cap on the task-space error used per iteration, metres (default 0.05).
    pub max_error_step: f64,
}

impl Default for DlsParams {
    fn default() -> Self {
        Self {
            iterations: 1,
            damping: 0.05,
            min_damping: 1e-4,
            singular_threshold: 0.05,
            max_error_step: 0.05,
        }
    }
}

impl DlsParams {
    /// Checks every field.
    pub fn validated(self) -> Result<Self, CoreError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if self.iterations == 0 {
            return Err(CoreError::InvalidParameter { name: "iterations" });
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return Err(CoreError::InvalidParameter { name: "damping" });
        }
        if !positive(self.min_damping) {
            return Err(CoreError::InvalidParameter {
                name: "min_damping",
            });
        }
        if !positive(self.singular_threshold) {
            return Err(CoreError::InvalidParameter {
                name: "singular_threshold",
            });
        }
        if !positive(self.max_error_step) {
            return Err(CoreError::InvalidParameter {
                name: "max_error_step",
            });
        }
        Ok(self)
    }
}

/// The DLS baseline solver (deterministic: it draws no random numbers).
#[derive(Clone, Debug)]
pub struct Dls<const N: usize> {
    params: DlsParams,
}

impl<const N: usize> Dls<N> {
    /// A solver with checked `params`.
    pub fn new(params: DlsParams) -> Result<Self, CoreError> {
        Ok(Self {
            params: params.validated()?,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &DlsParams {
        &self.params
    }
}

/// Smallest eigenvalue of a symmetric positive semi-definite 3 × 3 matrix (closed form).
fn smallest_eigenvalue(a: &Matrix3<f64>) -> f64 {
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

impl<const N: usize> TrackingSolver<N> for Dls<N> {
    fn tick(
        &mut self,
        problem: &TrackingProblem<N>,
        current: &RobotState<N>,
        target: &Vector3<f64>,
    ) -> Result<TickOutcome<N>, CoreError> {
        check_tick_inputs(problem, current, target)?;
        let p = &self.params;
        let robot = problem.robot();
        let base = robot.base();
        let ts = problem.ts();
        let m = robot.dof();
        let set = problem.feasible_set(current);
        let lim = base.command_limits();

        let mut best = *current;
        let mut best_command = base.rest();
        let mut g_best = problem.objective(target, current);
        let mut evaluations = 1u32;

        let mut candidate = *current;
        // The base command of the candidate, entry by entry as `BaseCommand::values` orders it.
        let mut command = [0.0f64; 3];
        let mut joint_cols = [Vector3::zeros(); N];
        let mut base_cols = [Vector3::zeros(); 3];
        let (lower, upper) = (set.joint_lower(), set.joint_upper());
        let mut iterations = 0;
        'iterate: while iterations < p.iterations {
            let (tip, nb) = robot.jacobian(&candidate, &mut joint_cols, &mut base_cols);
            evaluations += 1;
            let mut e = target - tip;
            let len = e.norm();
            if len > p.max_error_step {
                e *= p.max_error_step / len;
            }
            let command_now = command;

            // Active set: a variable on a bound whose step points outward is dropped and the
            // 3 × 3 system solved again (at most m + b times).
            let mut frozen = [false; N];
            let mut base_frozen = [false; 3];
            let mut step = [0.0; N];
            let mut base_step = [0.0; 3];
            for _ in 0..m + nb + 1 {
                let mut jjt = Matrix3::zeros();
                for (col, &f) in joint_cols[..m].iter().zip(&frozen[..m]) {
                    if !f {
                        jjt += col * col.transpose();
                    }
                }
                for (col, &f) in base_cols[..nb].iter().zip(&base_frozen) {
                    if !f {
                        jjt += col * col.transpose();
                    }
                }
                let sigma_min2 = smallest_eigenvalue(&jjt).max(0.0);
                let eps2 = p.singular_threshold * p.singular_threshold;
                let mut mu2 = p.min_damping * p.min_damping;
                if sigma_min2 < eps2 {
                    mu2 += p.damping * p.damping * (1.0 - sigma_min2 / eps2);
                }
                // Symmetric positive definite by construction (μ_min > 0).
                let Some(chol) = (jjt + Matrix3::identity() * mu2).cholesky() else {
                    break 'iterate;
                };
                let y = chol.solve(&e);
                let mut changed = false;
                for j in 0..m {
                    step[j] = if frozen[j] {
                        0.0
                    } else {
                        joint_cols[j].dot(&y)
                    };
                    let q = candidate.q[j];
                    let outward =
                        (q >= upper[j] && step[j] > 0.0) || (q <= lower[j] && step[j] < 0.0);
                    if outward {
                        frozen[j] = true;
                        changed = true;
                    }
                }
                for w in 0..nb {
                    base_step[w] = if base_frozen[w] {
                        0.0
                    } else {
                        base_cols[w].dot(&y) / ts
                    };
                    let outward = (command_now[w] >= lim[w] && base_step[w] > 0.0)
                        || (command_now[w] <= -lim[w] && base_step[w] < 0.0);
                    if outward {
                        base_frozen[w] = true;
                        changed = true;
                    }
                }
                if !changed {
                    break;
                }
            }

            // The step is scaled as a whole to stay inside the tick's box and the command
            // limits: clipping entries one by one would turn it away from the descent
            // direction, and a far target then stalls.
            let mut alpha: f64 = 1.0;
            for j in 0..m {
                let q = candidate.q[j];
                if step[j] > 0.0 && q + step[j] > upper[j] {
                    alpha = alpha.min((upper[j] - q) / step[j]);
                } else if step[j] < 0.0 && q + step[j] < lower[j] {
                    alpha = alpha.min((lower[j] - q) / step[j]);
                }
            }
            for w in 0..nb {
                let (u, du) = (command_now[w], base_step[w]);
                if du > 0.0 && u + du > lim[w] {
                    alpha = alpha.min((lim[w] - u) / du);
                } else if du < 0.0 && u + du < -lim[w] {
                    alpha = alpha.min((-lim[w] - u) / du);
                }
            }
            let alpha = alpha.max(0.0);
            let mut proposal = candidate;
            for (q, dq) in proposal.q[..m].iter_mut().zip(&step[..m]) {
                *q += alpha * dq;
            }
            for w in 0..nb {
                command[w] = command_now[w] + alpha * base_step[w];
            }
            proposal.cart = base.integrate(current.cart, command, ts).0;
            let projected = set.project(&mut proposal);
            command = projected.values().0;
            candidate = proposal;
            let g = problem.objective(target, &candidate);
            evaluations += 1;
            iterations += 1;
            if g < g_best {
                g_best = g;
                best = candidate;
                best_command = projected;
            }
        }
        Ok(TickOutcome {
            state: best,
            objective: g_best,
            evaluations,
            iterations,
            base_command: best_command,
        })
    }

    fn reseed(&mut self, _seed: u64) {}

    fn name(&self) -> &'static str {
        "dls"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
