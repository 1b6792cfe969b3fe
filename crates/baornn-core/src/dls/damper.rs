//! DLS's velocity damper (see the parent module's docs, "Clearance"): one row per close
//! robot-shape/obstacle pair, a·Δ ≥ −ξ·Ts·(d − d_s − δ)/d_i, and the projection of the damped
//! least-squares step onto those rows by Hildreth's dual coordinate ascent.

use mm_kinematics::collision::{self_witnesses, witnesses, SelfWitness, Witness};
use mm_kinematics::RobotState;
use nalgebra::{SVector, Vector3};

use super::factor::Solve;
use super::{DlsParams, StepSetup, TaskColumns};
use crate::problem::TrackingProblem;

/// Most robot-shape/obstacle pairs the velocity damper constrains in one iteration (the
/// closest are kept).
pub const DAMPER_PAIRS: usize = 8;

/// Dual sweeps of the damper's projection (Hildreth's method); it stops earlier once no
/// multiplier moves.
pub(super) const DAMPER_SWEEPS: usize = 32;

/// The velocity damper aims this far above the tick's clearance threshold, metres: a pair
/// closer than d_s + 5 mm is asked to move away. The gap absorbs the damper's linearisation
/// error, which would otherwise leave the exact clearance test (the back-off) to stop the arm
/// at the threshold; see the module docs.
pub const DAMPER_BUFFER: f64 = 0.005;

/// A row of the damper counts as met within this much, metres of distance change.
pub(super) const DAMPER_TOLERANCE: f64 = 1e-12;

/// One velocity-damper row: a·Δ ≥ `floor` over the iteration's step Δ = (Δθ, Δρ) (Δρ the
/// base command times Ts), with a = nᵀ·J_p of a witness pair.
#[derive(Clone, Copy)]
pub(super) struct DamperRow<const N: usize> {
    joints: [f64; N],
    base: [f64; 3],
    pub(super) floor: f64,
}

impl<const N: usize> DamperRow<N> {
    pub(super) const EMPTY: Self = Self {
        joints: [0.0; N],
        base: [0.0; 3],
        floor: 0.0,
    };

    pub(super) fn dot(&self, m: usize, joints: &[f64; N], base: &[f64; 3]) -> f64 {
        let q: f64 = self.joints[..m]
            .iter()
            .zip(&joints[..m])
            .map(|(a, b)| a * b)
            .sum();
        q + self.base.iter().zip(base).map(|(a, b)| a * b).sum::<f64>()
    }
}

/// The velocity damper's rows at `state` (see the module docs): for each pair of a robot
/// shape and an obstacle closer than d_s + d_i, its distance rate nᵀ·J_p(Θ) at the witness
/// point and the floor −ξ·Ts·(d − d_s − δ)/d_i on its change over the iteration.
pub(super) fn damper_rows<const N: usize, O>(
    problem: &TrackingProblem<N, O>,
    params: &DlsParams,
    threshold: f64,
    state: &RobotState<N>,
    rows: &mut [DamperRow<N>; DAMPER_PAIRS],
) -> usize {
    let Some(constraint) = problem.clearance() else {
        return 0;
    };
    let robot = problem.robot();
    let influence = params.influence_distance;
    let poses = robot.link_poses(state);
    let mut found = [Witness::EMPTY; DAMPER_PAIRS];
    let Ok(n) = witnesses(
        constraint.model(),
        &poses,
        constraint.obstacles().as_slice(),
        threshold + influence,
        &mut found,
    ) else {
        return 0;
    };
    let mut pairs = [SelfWitness::EMPTY; DAMPER_PAIRS];
    let n_self = self_witnesses(
        constraint.model(),
        &poses,
        threshold + influence,
        &mut pairs[..DAMPER_PAIRS - n],
    )
    .unwrap_or(0);
    let ts = problem.ts();
    let dof = robot.dof();
    let mut joints = [Vector3::zeros(); N];
    let mut base = [Vector3::zeros(); 3];
    // a = nᵀ·(J_p of the first point − J_p of the second), the second fixed for an obstacle.
    let mut add = |row: &mut DamperRow<N>, body, point: &Vector3<f64>, normal: Vector3<f64>| {
        let nb = robot.point_jacobian(state, &poses, body, point, &mut joints, &mut base);
        for (a, col) in row.joints.iter_mut().zip(&joints).take(dof) {
            *a += normal.dot(col);
        }
        // Base columns are per unit command; Δρ = u·Ts moves the point by col·Δρ.
        for (a, col) in row.base.iter_mut().zip(&base).take(nb) {
            *a += normal.dot(col);
        }
    };
    let floor = |d: f64| -params.damper_gain * ts * (d - threshold - DAMPER_BUFFER) / influence;
    for (row, w) in rows.iter_mut().zip(&found[..n]) {
        *row = DamperRow::EMPTY;
        add(row, w.body, &w.point, w.normal);
        row.floor = floor(w.distance);
    }
    for (row, w) in rows[n..].iter_mut().zip(&pairs[..n_self]) {
        *row = DamperRow::EMPTY;
        add(row, w.bodies[0], &w.points[0], w.normal);
        add(row, w.bodies[1], &w.points[1], -w.normal);
        row.floor = floor(w.distance);
    }
    n + n_self
}

/// Projects the primary step (`step`, `base_step` in command units) onto the damper rows in
/// the metric of the damped least-squares problem itself, so that the result is the solution
/// of that problem with the rows as constraints: Δ = Δ₀ + Σ λ_k·H⁻¹a_k, λ ≥ 0, with
/// H = JᵀJ + μ²W⁻¹ and H⁻¹a ∝ W·a − W·Jᵀ(J·W·Jᵀ + μ²I)⁻¹J·W·a (one solve with the step's own
/// factor per row), the multipliers by Hildreth's dual coordinate ascent. Frozen variables
/// stay put. Returns whether any row was active.
#[allow(clippy::too_many_arguments)] // the step's own state, passed as it is
pub(super) fn project_on_damper<const R: usize, const N: usize, F: Solve<R>>(
    setup: &StepSetup<'_, N>,
    cols: &TaskColumns<R, N>,
    factor: &F,
    frozen: &[bool; N],
    base_frozen: &[bool; 3],
    rows: &[DamperRow<N>],
    step: &mut [f64; N],
    base_step: &mut [f64; 3],
) -> bool {
    let (m, nb, wm, ts) = (setup.m, cols.nb, setup.base_metric, setup.ts);
    let mut dq = *step;
    let mut dr: [f64; 3] = core::array::from_fn(|w| base_step[w] * ts);
    if rows.iter().all(|r| r.dot(m, &dq, &dr) >= r.floor) {
        return false;
    }
    let mut hq = [[0.0f64; N]; DAMPER_PAIRS];
    let mut hr = [[0.0f64; 3]; DAMPER_PAIRS];
    let mut gram = [0.0f64; DAMPER_PAIRS];
    for (k, row) in rows.iter().enumerate() {
        let mut jv = SVector::<f64, R>::zeros();
        for j in 0..m {
            if !frozen[j] {
                hq[k][j] = row.joints[j];
                jv += cols.joints[j] * row.joints[j];
            }
        }
        for w in 0..nb {
            if !base_frozen[w] {
                hr[k][w] = wm * row.base[w];
                jv += cols.base[w] * hr[k][w];
            }
        }
        let y = factor.solve(&jv);
        for j in 0..m {
            if !frozen[j] {
                hq[k][j] -= cols.joints[j].dot(&y);
            }
        }
        for w in 0..nb {
            if !base_frozen[w] {
                hr[k][w] -= wm * cols.base[w].dot(&y);
            }
        }
        gram[k] = row.dot(m, &hq[k], &hr[k]);
    }
    let mut lambda = [0.0f64; DAMPER_PAIRS];
    let mut active = false;
    for _ in 0..DAMPER_SWEEPS {
        let mut moved = false;
        for (k, row) in rows.iter().enumerate() {
            // A row no free variable can move is left to the back-off.
            if gram[k].is_nan() || gram[k] <= 1e-18 {
                continue;
            }
            let delta = ((row.floor - row.dot(m, &dq, &dr)) / gram[k]).max(-lambda[k]);
            // The row's value moves by delta·gram metres: below a picometre it has converged.
            if (delta * gram[k]).abs() <= DAMPER_TOLERANCE {
                continue;
            }
            lambda[k] += delta;
            for j in 0..m {
                dq[j] += delta * hq[k][j];
            }
            for w in 0..nb {
                dr[w] += delta * hr[k][w];
            }
            moved = true;
        }
        if !moved {
            break;
        }
    }
    for (k, &l) in lambda.iter().enumerate().take(rows.len()) {
        active |= l > 0.0 && gram[k] > 0.0;
    }
    *step = dq;
    for w in 0..nb {
        base_step[w] = dr[w] / ts;
    }
    active
}
