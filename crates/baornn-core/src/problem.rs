//! The constrained tracking problem of one control tick (eq. 11 of the paper).
//!
//! Minimise g(x_r, Θ) = ‖x_r − F(Θ)‖₂ over the next state Θ, subject to joint limits, wheel
//! speeds within ±φ̇_max, the nonholonomic constraint h = 0 and, optionally, joint velocity
//! limits |θ − θ_k| ≤ v_max·Ts. The constraints are enforced by
//! [`FeasibleSet`](crate::projection::FeasibleSet).
//!
//! Optionally ([`TrackingProblem::with_clearance`]) a hard clearance constraint: no returned
//! state has a clearance to the obstacles below the margin, or below the current clearance
//! when the tick starts below the margin (see [`ClearanceConstraint`]).
//!
//! Optionally ([`TrackingProblem::with_acceleration_limits`]) joint and wheel acceleration
//! limits around the velocity each tick is given, and with them
//! ([`TrackingProblem::with_jerk_limits`]) joint jerk limits around the previous tick's
//! accelerations (see [`crate::motion`]).
//!
//! The objective is pluggable ([`Objective`]); g above, [`TipPosition`], is the default.

use mm_kinematics::collision::clearance;
pub use mm_kinematics::STATE_TOLERANCE;
use mm_kinematics::{Base, BaseCommand, BodyVelocity, MobileManipulator, RobotState, StateRows};
use nalgebra::{Matrix3, Vector3};

pub use crate::clearance::{ClearanceConstraint, CLEARANCE_OBSTACLES, CLEARANCE_SHAPES};
use crate::error::CoreError;
use crate::motion::{AccelerationLimits, JerkLimits, Motion};
use crate::objective::{Objective, Target, TipPosition};

/// The damping λ² (m²/s²·s²) of [`TrackingProblem::following_velocity`]'s solve: enough to keep
/// it finite at a singularity, too little to matter elsewhere.
const FOLLOWING_DAMPING: f64 = 1e-6;

/// The largest rate a base command's `values` (the first `n`, as [`BaseCommand::values`]
/// orders them) asks of what its acceleration limit bounds: the fastest wheel of a cart or of
/// a mecanum base, the largest body-velocity entry otherwise. A rail's carriage at v stops
/// v·|v|/(2a) further on, its one speed held for half the time it takes to stop.
pub(crate) fn peak_rate(base: &Base, values: &[f64; 3], n: usize) -> f64 {
    let largest = |v: &[f64]| v.iter().fold(0.0f64, |a, s| a.max(s.abs()));
    match base {
        Base::Omni(o) => match o.mecanum {
            Some(w) => largest(&w.wheel_speeds(BodyVelocity {
                vx: values[0],
                vy: values[1],
                omega: values[2],
            })),
            None => largest(&values[..n]),
        },
        _ => largest(&values[..n]),
    }
}

/// One robot, one tick period, one constraint set and one objective `O`: everything a solver
/// needs.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingProblem<const N: usize, O = TipPosition> {
    robot: MobileManipulator<N>,
    ts: f64,
    joint_velocity_limits: bool,
    objective: O,
    tolerance: f64,
    state_tolerance: f64,
    clearance: Option<ClearanceConstraint>,
    acceleration: Option<AccelerationLimits<N>>,
    jerk: Option<JerkLimits<N>>,
}

/// Default [`TrackingProblem::tolerance`]: 0.1 mm.
pub const DEFAULT_TOLERANCE: f64 = 1e-4;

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
            objective: TipPosition,
            tolerance: DEFAULT_TOLERANCE,
            state_tolerance: STATE_TOLERANCE,
            clearance: None,
            acceleration: None,
            jerk: None,
        })
    }

    /// The paper's constraint set: joint position limits, wheel-speed limits and h = 0, but no
    /// joint velocity limits.
    pub fn paper(robot: MobileManipulator<N>, ts: f64) -> Result<Self, CoreError> {
        Ok(Self::new(robot, ts)?.with_joint_velocity_limits(false))
    }
}

impl<const N: usize, O> TrackingProblem<N, O> {
    /// The same problem with another objective.
    pub fn with_objective<P: Objective<N>>(self, objective: P) -> TrackingProblem<N, P> {
        TrackingProblem {
            robot: self.robot,
            ts: self.ts,
            joint_velocity_limits: self.joint_velocity_limits,
            objective,
            tolerance: self.tolerance,
            state_tolerance: self.state_tolerance,
            clearance: self.clearance,
            acceleration: self.acceleration,
            jerk: self.jerk,
        }
    }

    /// The same problem with the hard clearance constraint `constraint` (see
    /// [`ClearanceConstraint`]). Errors ([`CoreError::Geometry`], nothing changed for the
    /// caller's copy) when the collision model does not fit the robot, e.g. another number of
    /// arm joints.
    pub fn with_clearance(mut self, constraint: ClearanceConstraint) -> Result<Self, CoreError> {
        let poses = self.robot.link_poses(&self.robot.home());
        clearance(
            constraint.model(),
            &poses,
            constraint.obstacles().as_slice(),
        )?;
        self.clearance = Some(constraint);
        Ok(self)
    }

    /// The same problem without a clearance constraint.
    pub fn without_clearance(mut self) -> Self {
        self.clearance = None;
        self
    }

    /// The clearance constraint, if any.
    pub fn clearance(&self) -> Option<&ClearanceConstraint> {
        self.clearance.as_ref()
    }

    /// The clearance constraint, to move its obstacles between ticks.
    pub fn clearance_mut(&mut self) -> Option<&mut ClearanceConstraint> {
        self.clearance.as_mut()
    }

    /// The same problem with joint and wheel acceleration limits (see [`crate::motion`]);
    /// checked again here ([`CoreError::InvalidParameter`], the problem unchanged).
    pub fn with_acceleration_limits(
        mut self,
        limits: AccelerationLimits<N>,
    ) -> Result<Self, CoreError> {
        self.acceleration = Some(limits.validated()?);
        Ok(self)
    }

    /// The same problem without acceleration limits (and so without jerk limits).
    pub fn without_acceleration_limits(mut self) -> Self {
        self.acceleration = None;
        self.jerk = None;
        self
    }

    /// The same problem with joint jerk limits (see [`crate::motion`]): each tick's joint
    /// acceleration within j·Ts of the previous tick's
    /// ([`Motion::joint_accelerations`]), giving way to the hard and acceleration limits.
    /// They need acceleration limits: without them, or with an entry that is not > 0,
    /// [`CoreError::InvalidParameter`] naming `joint_jerk` (the problem unchanged).
    pub fn with_jerk_limits(mut self, limits: JerkLimits<N>) -> Result<Self, CoreError> {
        let limits = limits.validated()?;
        if self.acceleration.is_none() {
            return Err(CoreError::InvalidParameter { name: "joint_jerk" });
        }
        self.jerk = Some(limits);
        Ok(self)
    }

    /// The same problem without jerk limits.
    pub fn without_jerk_limits(mut self) -> Self {
        self.jerk = None;
        self
    }

    /// The jerk limits, if any.
    pub fn jerk_limits(&self) -> Option<&JerkLimits<N>> {
        self.jerk.as_ref()
    }

    /// The acceleration limits, if any.
    pub fn acceleration_limits(&self) -> Option<&AccelerationLimits<N>> {
        self.acceleration.as_ref()
    }

    /// Checks the velocity a tick starts from: finite joint velocities
    /// (`joint_velocity`), finite previous joint accelerations (`acceleration`) and a finite
    /// base command of the robot's base kind or [`BaseCommand::None`] (`base_velocity`).
    pub fn check_velocity(&self, velocity: &Motion<N>) -> Result<(), CoreError> {
        let dof = self.robot.dof();
        if !velocity.joint_velocities[..dof]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(CoreError::InvalidParameter {
                name: "joint_velocity",
            });
        }
        if !velocity.joint_accelerations[..dof]
            .iter()
            .all(|a| a.is_finite())
        {
            return Err(CoreError::InvalidParameter {
                name: "acceleration",
            });
        }
        let kind_ok = matches!(
            (self.robot.base(), velocity.base_command),
            (_, BaseCommand::None)
                | (Base::DiffDrive(_), BaseCommand::Wheels(_))
                | (Base::Omni(_), BaseCommand::Body(_))
                | (Base::Rail(_), BaseCommand::Rail(_))
        );
        let (values, n) = velocity.base_command.values();
        if !kind_ok || !values[..n].iter().all(|v| v.is_finite()) {
            return Err(CoreError::InvalidParameter {
                name: "base_velocity",
            });
        }
        Ok(())
    }

    /// The objective the solvers minimise (`O`: [`TipPosition`], a
    /// [`TaskObjective`](crate::TaskObjective) or your own); its value at a state is
    /// [`value`](Self::value).
    pub fn objective_function(&self) -> &O {
        &self.objective
    }

    /// The old name of [`objective_function`](Self::objective_function).
    #[deprecated(note = "renamed to objective_function")]
    pub fn objective_fn(&self) -> &O {
        self.objective_function()
    }

    /// Sets the tolerance (same units as the objective, ≥ 0) under which a tick reports
    /// [`ExitReason::Converged`](crate::ExitReason::Converged). It only labels the outcome:
    /// a tick still runs its iterations.
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self, CoreError> {
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(CoreError::InvalidParameter { name: "tolerance" });
        }
        self.tolerance = tolerance;
        Ok(self)
    }

    /// The convergence tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Sets how far (rad or m, finite and ≥ 0) a measured joint may be past a limit and
    /// still be admitted by [`admit_state`](Self::admit_state), clamped onto it; default
    /// [`STATE_TOLERANCE`] (1e-6). A physics simulation with soft limits, or noisy
    /// encoders, may need 1e-3.
    pub fn with_state_tolerance(mut self, tolerance: f64) -> Result<Self, CoreError> {
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(CoreError::InvalidParameter {
                name: "state_tolerance",
            });
        }
        self.state_tolerance = tolerance;
        Ok(self)
    }

    /// The state tolerance of [`admit_state`](Self::admit_state).
    pub fn state_tolerance(&self) -> f64 {
        self.state_tolerance
    }

    /// A measured state made one a tick can start from, by
    /// [`MobileManipulator::admit_state`] with this problem's
    /// [`state_tolerance`](Self::state_tolerance): joints past a limit by at most the
    /// tolerance clamped onto it, the heading wrapped to (−π, π]; a joint further out is
    /// [`CoreError::Model`]`(`[`ModelError::OutsideLimits`](mm_kinematics::ModelError::OutsideLimits)`)`
    /// with its value, limit and the tolerance. The solvers' `tick_from` take states within
    /// the limits; a closed loop passes each measurement through here first.
    /// A non-finite entry is [`CoreError::NonFiniteState`], as [`check_state`](Self::check_state)
    /// reports it.
    pub fn admit_state(&self, state: &RobotState<N>) -> Result<RobotState<N>, CoreError> {
        self.robot
            .admit_state(state, self.state_tolerance)
            .map_err(|e| match e {
                mm_kinematics::ModelError::NonFiniteInput { index } => {
                    CoreError::NonFiniteState { index }
                }
                other => CoreError::Model(other),
            })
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

    /// The tip position error ‖x_r − F(Θ)‖₂, metres, whatever `O` is: the paper's g (eq. 11)
    /// and the objective of the position task; the problem's own objective is
    /// [`value`](Self::value).
    #[inline]
    pub fn position_error(&self, target: &Vector3<f64>, state: &RobotState<N>) -> f64 {
        (target - self.robot.forward(state)).norm()
    }

    /// The position error at two states at once (see [`MobileManipulator::forward_pair`]);
    /// equal to two [`position_error`](Self::position_error) calls.
    #[inline]
    pub fn position_error_pair(
        &self,
        target: &Vector3<f64>,
        a: &RobotState<N>,
        b: &RobotState<N>,
    ) -> [f64; 2] {
        self.robot.forward_pair(a, b).map(|p| (target - p).norm())
    }

    /// The old name of [`position_error`](Self::position_error) (the position error, not the
    /// problem's objective).
    #[deprecated(note = "renamed to position_error (the objective's value is `value`)")]
    #[inline]
    pub fn objective(&self, target: &Vector3<f64>, state: &RobotState<N>) -> f64 {
        self.position_error(target, state)
    }

    /// The old name of [`position_error_pair`](Self::position_error_pair).
    #[deprecated(note = "renamed to position_error_pair")]
    #[inline]
    pub fn objective_pair(
        &self,
        target: &Vector3<f64>,
        a: &RobotState<N>,
        b: &RobotState<N>,
    ) -> [f64; 2] {
        self.position_error_pair(target, a, b)
    }

    /// The problem's objective at `state`, for a tick that starts at `from`.
    #[inline]
    pub fn value(&self, target: &Target, from: &RobotState<N>, state: &RobotState<N>) -> f64
    where
        O: Objective<N>,
    {
        self.objective.value(&self.robot, target, from, state)
    }

    /// The objective at two states (see [`Objective::value_pair`]).
    #[inline]
    pub fn value_pair(
        &self,
        target: &Target,
        from: &RobotState<N>,
        a: &RobotState<N>,
        b: &RobotState<N>,
    ) -> [f64; 2]
    where
        O: Objective<N>,
    {
        self.objective.value_pair(&self.robot, target, from, a, b)
    }

    /// The objective at many states (see [`Objective::value_batch`]).
    #[inline]
    pub fn value_batch(
        &self,
        target: &Target,
        from: &RobotState<N>,
        states: &[RobotState<N>],
        values: &mut [f64],
    ) where
        O: Objective<N>,
    {
        self.objective
            .value_batch(&self.robot, target, from, states, values)
    }

    /// Where the robot comes to rest if, after moving from `from` to `state` in one tick, every
    /// joint and the base brake as hard as the acceleration limits allow (`state` itself
    /// without them): each joint at velocity u stops u·|u|/(2a) further on; the base holds
    /// its command for half the time its fastest wheel (or body entry, or a rail carriage's
    /// speed) takes to stop, which is where slowing every wheel at one rate, keeping the
    /// curvature, ends.
    pub fn stopping_state(&self, from: &RobotState<N>, state: &RobotState<N>) -> RobotState<N> {
        let Some(limits) = &self.acceleration else {
            return *state;
        };
        let mut stop = *state;
        let dof = self.robot.dof();
        for (j, joint) in self.robot.arm().joints().iter().enumerate().take(dof) {
            let a = limits.joint[j];
            if a < f64::INFINITY {
                let u = (state.q[j] - from.q[j]) / self.ts;
                stop.q[j] = (state.q[j] + u * u.abs() / (2.0 * a)).clamp(joint.lower, joint.upper);
            }
        }
        // The base holds its command for half its stopping time (an exact halving, so this
        // is the same number as 0.5·peak/α).
        if let Some((values, stop_time)) = self.base_braking(from, state) {
            let half = 0.5 * stop_time;
            if half > 0.0 {
                stop.cart = self.robot.base().integrate(state.cart, values, half).0;
            }
        }
        stop
    }

    /// How long the braking that ends at [`stopping_state`](Self::stopping_state) takes, s:
    /// the longest stopping time of a joint (|u|/a) or of the base (its fastest wheel's, or
    /// body entry's, or a rail carriage's); 0 without acceleration limits.
    pub fn braking_time(&self, from: &RobotState<N>, state: &RobotState<N>) -> f64 {
        let Some(limits) = &self.acceleration else {
            return 0.0;
        };
        let joints = limits
            .joint
            .iter()
            .enumerate()
            .take(self.robot.dof())
            .filter(|(_, a)| **a < f64::INFINITY)
            .fold(0.0f64, |t, (j, a)| {
                t.max(((state.q[j] - from.q[j]) / self.ts).abs() / a)
            });
        self.base_braking(from, state)
            .map_or(joints, |(_, stop_time)| joints.max(stop_time))
    }

    /// Where the robot is `tau` seconds into the braking that ends at
    /// [`stopping_state`](Self::stopping_state): a joint at velocity u has moved
    /// u·t − sign(u)·a·t²/2 from `state` (t = min(τ, |u|/a)); the base slows every wheel at
    /// one rate, keeping the curvature, so it has gone as far as holding its command for
    /// t − t²/(2·T_base) (t = min(τ, T_base)). `state` itself at τ = 0 or without acceleration
    /// limits; the stopping state (to rounding) from [`braking_time`](Self::braking_time) on.
    /// The clearance rule tests states on the way too, so that the way to stop is clear and
    /// not only where it ends.
    pub fn braking_state(
        &self,
        from: &RobotState<N>,
        state: &RobotState<N>,
        tau: f64,
    ) -> RobotState<N> {
        let Some(limits) = &self.acceleration else {
            return *state;
        };
        let mut out = *state;
        // NaN or τ ≤ 0: the state itself.
        if tau.is_nan() || tau <= 0.0 {
            return out;
        }
        let dof = self.robot.dof();
        for (j, joint) in self.robot.arm().joints().iter().enumerate().take(dof) {
            let a = limits.joint[j];
            let u = (state.q[j] - from.q[j]) / self.ts;
            if a < f64::INFINITY && u != 0.0 {
                let t = tau.min(u.abs() / a);
                let moved = u * t - u.signum() * a * t * t * 0.5;
                out.q[j] = (state.q[j] + moved).clamp(joint.lower, joint.upper);
            }
        }
        if let Some((values, stop_time)) = self.base_braking(from, state) {
            if stop_time > 0.0 {
                let t = tau.min(stop_time);
                let held = t - t * t / (2.0 * stop_time);
                out.cart = self.robot.base().integrate(state.cart, values, held).0;
            }
        }
        out
    }

    /// For a moving base under a finite limit, the command values between `from` and `state`
    /// and how long the base takes to stop from them (its fastest wheel's, body entry's or
    /// carriage's time, [`peak_rate`]).
    fn base_braking(&self, from: &RobotState<N>, state: &RobotState<N>) -> Option<([f64; 3], f64)> {
        let (values, n, wheel) = self.limited_base_values(from, state)?;
        Some((values, peak_rate(self.robot.base(), &values, n) / wheel))
    }

    /// For a moving base under a finite limit, the command values between `from` and `state`
    /// (the first `n` used) and the limit: what the base's braking is computed from.
    fn limited_base_values(
        &self,
        from: &RobotState<N>,
        state: &RobotState<N>,
    ) -> Option<([f64; 3], usize, f64)> {
        let limits = self.acceleration.as_ref()?;
        let base = self.robot.base();
        if !(base.moves() && limits.wheel < f64::INFINITY) {
            return None;
        }
        let (values, n) = base
            .command_between(from.cart, state.cart, self.ts)
            .values();
        Some((values, n, limits.wheel))
    }

    /// The velocity (joints, then the base command's values as
    /// [`BaseCommand::values`] orders them) with which a robot at `from` follows a target
    /// moving at `target_velocity` (world, m/s): the minimal-norm solution of J·u = ẋ_r at
    /// `from` (lightly damped; the joints clamped to their velocity limits when those are
    /// on). `None` without acceleration limits or for a target at rest.
    pub fn following_velocity(
        &self,
        from: &RobotState<N>,
        target_velocity: &Vector3<f64>,
    ) -> Option<([f64; N], [f64; 3])> {
        if self.acceleration.is_none() || *target_velocity == Vector3::zeros() {
            return None;
        }
        let robot = &self.robot;
        let dof = robot.dof();
        let mut joints = [Vector3::zeros(); N];
        let mut base = [Vector3::zeros(); 3];
        let (_, b) = robot.jacobian(from, &mut joints, &mut base);
        let mut jjt = Matrix3::<f64>::identity() * FOLLOWING_DAMPING;
        for c in joints.iter().take(dof).chain(base.iter().take(b)) {
            jjt += c * c.transpose();
        }
        let lambda = jjt.try_inverse()? * target_velocity;
        let mut u = [0.0; N];
        for ((u, column), joint) in u
            .iter_mut()
            .zip(&joints)
            .zip(robot.arm().joints())
            .take(dof)
        {
            *u = column.dot(&lambda);
            if self.joint_velocity_limits {
                *u = u.clamp(-joint.max_velocity, joint.max_velocity);
            }
        }
        let mut values = [0.0; 3];
        for (v, column) in values.iter_mut().zip(&base).take(b) {
            *v = column.dot(&lambda);
        }
        (u.iter().chain(&values).all(|v| v.is_finite())).then_some((u, values))
    }

    /// Where the robot comes to move with `following` (from
    /// [`following_velocity`](Self::following_velocity)) again if, after moving from `from`
    /// to `state`, every joint and the base bring their velocity back to it as hard as the
    /// acceleration limits allow: [`stopping_state`](Self::stopping_state) with the velocity
    /// taken relative to `following`, seen from a frame that moves with it. For a target at
    /// rest it is the stopping state.
    pub fn following_state(
        &self,
        from: &RobotState<N>,
        state: &RobotState<N>,
        following: &([f64; N], [f64; 3]),
    ) -> RobotState<N> {
        let Some(limits) = &self.acceleration else {
            return *state;
        };
        let (joints, reference) = following;
        let mut out = *state;
        let dof = self.robot.dof();
        for (j, joint) in self.robot.arm().joints().iter().enumerate().take(dof) {
            let a = limits.joint[j];
            if a < f64::INFINITY {
                let u = (state.q[j] - from.q[j]) / self.ts - joints[j];
                out.q[j] = (state.q[j] + u * u.abs() / (2.0 * a)).clamp(joint.lower, joint.upper);
            }
        }
        if let Some((values, n, wheel)) = self.limited_base_values(from, state) {
            let base = self.robot.base();
            let relative: [f64; 3] = core::array::from_fn(|i| values[i] - reference[i]);
            let half = 0.5 * peak_rate(base, &relative, n) / wheel;
            if half > 0.0 {
                let moved = base.integrate(state.cart, values, half).0;
                let followed = base.integrate(state.cart, *reference, half).0;
                out.cart.x += moved.x - followed.x;
                out.cart.y += moved.y - followed.y;
                out.cart.psi += moved.psi - followed.psi;
            }
        }
        out
    }

    /// The objective at the [`following_state`](Self::following_state)s of states given entry
    /// by entry, `values[i]` for state i: what PSO searches with under acceleration limits
    /// when the target moves (a search valued at the stopping states lags a moving target by
    /// its braking distance).
    pub fn following_value_rows(
        &self,
        target: &Target,
        from: &RobotState<N>,
        states: StateRows<'_, N>,
        values: &mut [f64],
        following: &([f64; N], [f64; 3]),
    ) where
        O: Objective<N>,
    {
        self.values_at(target, from, states.len(), values, |i| {
            self.following_state(from, &states.state(i), following)
        });
    }

    /// The value the solvers search with: the objective at `state`, or with acceleration
    /// limits at its [`stopping_state`](Self::stopping_state), so that a tick does not
    /// speed towards a target it could not stop at (a greedy tick that only sees the next
    /// state overshoots and swings round a step target for ever).
    #[inline]
    pub fn search_value(&self, target: &Target, from: &RobotState<N>, state: &RobotState<N>) -> f64
    where
        O: Objective<N>,
    {
        if self.acceleration.is_some() {
            self.value(target, from, &self.stopping_state(from, state))
        } else {
            self.value(target, from, state)
        }
    }

    /// [`search_value`](Self::search_value) at two states.
    #[inline]
    pub fn search_value_pair(
        &self,
        target: &Target,
        from: &RobotState<N>,
        a: &RobotState<N>,
        b: &RobotState<N>,
    ) -> [f64; 2]
    where
        O: Objective<N>,
    {
        if self.acceleration.is_some() {
            let (a, b) = (self.stopping_state(from, a), self.stopping_state(from, b));
            self.value_pair(target, from, &a, &b)
        } else {
            self.value_pair(target, from, a, b)
        }
    }

    /// [`search_value`](Self::search_value) at many states (in blocks of 8 on the stack
    /// with acceleration limits).
    #[inline]
    pub fn search_value_batch(
        &self,
        target: &Target,
        from: &RobotState<N>,
        states: &[RobotState<N>],
        values: &mut [f64],
    ) where
        O: Objective<N>,
    {
        if self.acceleration.is_none() {
            return self.value_batch(target, from, states, values);
        }
        self.values_at(target, from, states.len(), values, |i| {
            self.stopping_state(from, &states[i])
        });
    }

    /// [`search_value_batch`](Self::search_value_batch) of states given entry by entry (see
    /// [`Objective::value_rows`]).
    #[inline]
    pub fn search_value_rows(
        &self,
        target: &Target,
        from: &RobotState<N>,
        states: StateRows<'_, N>,
        values: &mut [f64],
    ) where
        O: Objective<N>,
    {
        if self.acceleration.is_none() {
            return self
                .objective
                .value_rows(&self.robot, target, from, states, values);
        }
        self.values_at(target, from, states.len(), values, |i| {
            self.stopping_state(from, &states.state(i))
        });
    }

    /// g at the states `at(i)` for i < min(`n`, `values.len()`) (the stopping or following
    /// states of the candidates), `values[i]` for state i, in blocks of 8 on the stack.
    fn values_at(
        &self,
        target: &Target,
        from: &RobotState<N>,
        n: usize,
        values: &mut [f64],
        at: impl Fn(usize) -> RobotState<N>,
    ) where
        O: Objective<N>,
    {
        const BLOCK: usize = 8;
        let n = n.min(values.len());
        let mut states = [RobotState::<N>::default(); BLOCK];
        for (start, out) in (0..n).step_by(BLOCK).zip(values[..n].chunks_mut(BLOCK)) {
            for (i, state) in states[..out.len()].iter_mut().enumerate() {
                *state = at(start + i);
            }
            self.value_batch(target, from, &states[..out.len()], out);
        }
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
