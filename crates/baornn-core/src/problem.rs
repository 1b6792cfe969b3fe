//! The constrained tracking problem of one control tick (eq. 11 of the paper).
//!
//! Minimise g(x_r, Θ) = ‖x_r − F(Θ)‖₂ over the next state Θ, subject to joint limits, wheel
//! speeds within ±φ̇_max, the nonholonomic constraint h = 0 and, optionally, joint velocity
//! limits |θ − θ_k| ≤ v_max·Ts. The constraints are enforced by [`FeasibleSet`].

use mm_kinematics::{MobileManipulator, RobotState};
use nalgebra::Vector3;

use crate::error::CoreError;
use crate::projection::FeasibleSet;

/// One robot, one tick period and one constraint set: everything a solver needs.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingProblem<const N: usize> {
    robot: MobileManipulator<N>,
    ts: f64,
    joint_velocity_limits: bool,
}

impl<const N: usize> TrackingProblem<N> {
    /// The default problem: joint velocity limits of the model enforced.
    pub fn new(robot: MobileManipulator<N>, ts: f64) -> Result<Self, CoreError> {
        if !(ts.is_finite() && ts > 0.0) {
            return Err(CoreError::InvalidParameter { name: "ts" });
        }
        Ok(Self {
            robot,
            ts,
            joint_velocity_limits: true,
        })
    }

    /// The paper's constraint set: joint position limits, wheel-speed limits and h = 0, but no
    /// joint velocity limits.
    pub fn paper(robot: MobileManipulator<N>, ts: f64) -> Result<Self, CoreError> {
        Ok(Self::new(robot, ts)?.with_joint_velocity_limits(false))
    }

    /// Turns the joint velocity limits on or off.
    pub fn with_joint_velocity_limits(mut self, on: bool) -> Self {
        self.joint_velocity_limits = on;
        self
    }

    /// The robot.
    pub fn robot(&self) -> &MobileManipulator<N> {
        &self.robot
    }

    /// Tick period Ts, seconds.
    pub fn ts(&self) -> f64 {
        self.ts
    }

    /// Whether joint velocity limits are enforced.
    pub fn joint_velocity_limits(&self) -> bool {
        self.joint_velocity_limits
    }

    /// Dimension of Θ: `m + 3`.
    pub fn dim(&self) -> usize {
        self.robot.dof() + 3
    }

    /// The objective g(x_r, Θ) = ‖x_r − F(Θ)‖₂ (eq. 11), metres.
    #[inline]
    pub fn objective(&self, target: &Vector3<f64>, state: &RobotState<N>) -> f64 {
        (target - self.robot.forward(state)).norm()
    }

    /// The objective at two states at once (see
    /// [`MobileManipulator::forward_pair`]); equal to two [`objective`](Self::objective) calls.
    #[inline]
    pub fn objective_pair(
        &self,
        target: &Vector3<f64>,
        a: &RobotState<N>,
        b: &RobotState<N>,
    ) -> [f64; 2] {
        self.robot.forward_pair(a, b).map(|p| (target - p).norm())
    }

    /// The objective at many states through the batched kinematics
    /// ([`MobileManipulator::forward_batch`]): `values[i]` is
    /// [`objective`](Self::objective)`(target, &states[i])`, bit for bit, for the first
    /// `min(states.len(), values.len())` states. Works in blocks on the stack; never allocates.
    pub fn objective_batch(
        &self,
        target: &Vector3<f64>,
        states: &[RobotState<N>],
        values: &mut [f64],
    ) {
        const BLOCK: usize = 64;
        let mut tips = [Vector3::zeros(); BLOCK];
        for (ss, vs) in states.chunks(BLOCK).zip(values.chunks_mut(BLOCK)) {
            let k = ss.len().min(vs.len());
            let (ss, tips) = (&ss[..k], &mut tips[..k]);
            if self.robot.forward_batch(ss, tips).is_err() {
                // Unreachable (the block is non-empty and the lengths agree); kept total.
                for (tip, s) in tips.iter_mut().zip(ss) {
                    *tip = self.robot.forward(s);
                }
            }
            for (v, tip) in vs.iter_mut().zip(tips.iter()) {
                *v = (target - tip).norm();
            }
        }
    }

    /// The set of states reachable from `current` in one tick.
    pub fn feasible_set(&self, current: &RobotState<N>) -> FeasibleSet<'_, N> {
        FeasibleSet::new(self, current)
    }

    /// Checks that `state` is finite and within the joint position limits.
    pub fn check_state(&self, state: &RobotState<N>) -> Result<(), CoreError> {
        for i in 0..self.dim() {
            if !state.get(i).is_finite() {
                return Err(CoreError::NonFiniteState { index: i });
            }
        }
        for (j, (q, joint)) in state.q.iter().zip(self.robot.arm().joints()).enumerate() {
            if *q < joint.lower || *q > joint.upper {
                return Err(CoreError::StateOutsideLimits { joint: j });
            }
        }
        Ok(())
    }

    /// Checks a target position.
    pub fn check_target(target: &Vector3<f64>) -> Result<(), CoreError> {
        if target.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(CoreError::NonFiniteTarget)
        }
    }
}
