//! P_Ω: the one projection every solver uses, onto the states reachable in one tick.
//!
//! Given the state Θ_k at the start of the tick and a proposal Θ:
//! 1. joints are clamped into their box: position limits, intersected with
//!    `θ_k ± v_max·Ts` when joint velocity limits are on;
//! 2. the proposed cart increment (Δx, Δy, Δψ) is mapped to the nearest body rates (v, ω) the
//!    cart can realise, by least squares at the current heading (the forward component gives
//!    v·Ts; the lateral one, which only an offset `d ≠ 0` can produce, and Δψ share ω·Ts; one
//!    metre weighs as one radian);
//! 3. (v, ω) become wheel speeds, each clamped into ±φ̇_max;
//! 4. the cart pose is integrated exactly over the tick with those wheel speeds held.
//!
//! So every returned state satisfies the joint limits, the wheel-speed limits and the
//! nonholonomic constraint by construction.

use mm_kinematics::{BodyRates, RobotState, WheelSpeeds};

use crate::objective::TipPosition;
use crate::problem::TrackingProblem;

/// An OpEn-style projection: maps any proposal to a member of the set.
pub trait Constraint<const N: usize> {
    /// Replaces `state` by its projection and returns the wheel speeds that realise it.
    fn project(&self, state: &mut RobotState<N>) -> WheelSpeeds;
}

/// The states reachable from Θ_k in one tick (see the module docs).
#[derive(Clone, Debug)]
pub struct FeasibleSet<'a, const N: usize, O = TipPosition> {
    problem: &'a TrackingProblem<N, O>,
    from: RobotState<N>,
    lower: [f64; N],
    upper: [f64; N],
    sin_psi: f64,
    cos_psi: f64,
}

impl<'a, const N: usize, O> FeasibleSet<'a, N, O> {
    /// The set reachable from `from` (assumed within its joint limits).
    pub fn new(problem: &'a TrackingProblem<N, O>, from: &RobotState<N>) -> Self {
        let arm = problem.robot().arm();
        let mut lower = arm.lower();
        let mut upper = arm.upper();
        if problem.joint_velocity_limits() {
            let ts = problem.ts();
            for ((lo, hi), (j, q)) in lower
                .iter_mut()
                .zip(upper.iter_mut())
                .zip(arm.joints().iter().zip(&from.q))
            {
                let reach = j.max_velocity * ts;
                *lo = lo.max(q - reach);
                *hi = hi.min(q + reach);
            }
        }
        let (sin_psi, cos_psi) = mm_kinematics::math::sin_cos(from.cart.psi);
        Self {
            problem,
            from: *from,
            lower,
            upper,
            sin_psi,
            cos_psi,
        }
    }

    /// The state Θ_k the tick starts from.
    pub fn origin(&self) -> &RobotState<N> {
        &self.from
    }

    /// Lower joint bounds of this tick (position and, if on, velocity limits).
    pub fn joint_lower(&self) -> &[f64; N] {
        &self.lower
    }

    /// Upper joint bounds of this tick.
    pub fn joint_upper(&self) -> &[f64; N] {
        &self.upper
    }

    /// Largest |Δx|, |Δy| (m) and |Δψ| (rad) of the reference point in one tick: a box that
    /// contains every reachable cart pose (PSO draws its initial swarm in it).
    pub fn cart_reach(&self) -> [f64; 3] {
        let cart = self.problem.robot().cart();
        let ts = self.problem.ts();
        let v_max = cart.max_speed();
        let omega_max = v_max / cart.half_track;
        let planar = (v_max + cart.offset.abs() * omega_max) * ts;
        [planar, planar, omega_max * ts]
    }

    /// P_Ω(Θ): the projection of `proposal`, with the wheel speeds that realise it.
    #[inline]
    pub fn project_onto_feasible(&self, proposal: &RobotState<N>) -> (RobotState<N>, WheelSpeeds) {
        let mut out = *proposal;
        let wheels = self.project(&mut out);
        (out, wheels)
    }

    /// Whether `state` is in the set, to a tolerance `tol` (used by tests and debug checks):
    /// joints within the tick's box, and the cart pose one the wheels can reach.
    pub fn contains(&self, state: &RobotState<N>, tol: f64) -> bool {
        let dof = self.problem.robot().dof();
        let joints_ok = (0..dof)
            .all(|i| state.q[i] >= self.lower[i] - tol && state.q[i] <= self.upper[i] + tol);
        let cart = self.problem.robot().cart();
        let wheels = cart.wheel_speeds_between(self.from.cart, state.cart, self.problem.ts());
        let lim = cart.max_wheel_speed * (1.0 + tol);
        joints_ok
            && cart.step_residual(self.from.cart, state.cart).abs() <= tol
            && wheels.left.abs() <= lim
            && wheels.right.abs() <= lim
    }
}

impl<const N: usize, O> Constraint<N> for FeasibleSet<'_, N, O> {
    #[inline]
    fn project(&self, state: &mut RobotState<N>) -> WheelSpeeds {
        let dof = self.problem.robot().dof();
        for ((q, lo), hi) in state.q[..dof]
            .iter_mut()
            .zip(&self.lower[..dof])
            .zip(&self.upper[..dof])
        {
            *q = q.clamp(*lo, *hi);
        }

        let cart = self.problem.robot().cart();
        let ts = self.problem.ts();
        let dx = state.cart.x - self.from.cart.x;
        let dy = state.cart.y - self.from.cart.y;
        let dpsi = state.cart.psi - self.from.cart.psi;
        let forward = dx * self.cos_psi + dy * self.sin_psi;
        let lateral = -dx * self.sin_psi + dy * self.cos_psi;
        let d = cart.offset;
        let rates = BodyRates {
            v: forward / ts,
            omega: (d * lateral + dpsi) / ((1.0 + d * d) * ts),
        };
        let wanted = cart.wheel_speeds(rates);
        let lim = cart.max_wheel_speed;
        let wheels = WheelSpeeds {
            left: wanted.left.clamp(-lim, lim),
            right: wanted.right.clamp(-lim, lim),
        };
        state.cart = cart.integrate_rates_from(
            self.from.cart,
            (self.sin_psi, self.cos_psi),
            cart.body_rates(wheels),
            ts,
        );
        wheels
    }
}
