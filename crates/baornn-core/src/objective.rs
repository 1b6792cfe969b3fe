//! What a tick minimises: a [`Target`] (a position, optionally an orientation) and an
//! [`Objective`] that scores a candidate state against it.
//!
//! Every solver is generic over the objective: BAORNN and PSO need only the scalar
//! [`Objective::value`]; DLS needs the stacked residual and its Jacobian rows of
//! [`Residual`]. [`TipPosition`] is the paper's g = ‖x_r − F(Θ)‖ and the default everywhere;
//! [`TaskObjective`] combines the built-in terms by weights:
//!
//! g = √( e_p² + (w_r·e_r)² + (w_q·e_q)² + (w_b·e_b)² )
//!
//! - e_p = ‖x_r − F(Θ)‖, metres (always on);
//! - e_r, radians: for [`OrientationMode::Pose`] the angle of R_targetᵀ·R(Θ); for
//!   [`OrientationMode::Axis`] the angle between the tool axis R(Θ)·a and the target direction R_target·a (the target's
//!   rotation applied to the same tool axis a, so a rotation about the axis is free);
//!   w_r = `rotation_weight`, metres per radian;
//! - e_q = ‖θ − θ_nominal‖ over the arm joints (posture), w_q = `posture_weight` (m/rad);
//! - e_b = ‖(Δx, Δy, Δψ)‖ of the cart pose against the tick's start Θ_k (base preference:
//!   one metre weighs as one radian, as in the projection), w_b = `base_weight`.
//!
//! Each weighted term is a length, so g stays in metres and a tolerance or a step rule keyed
//! to g keeps its meaning. With every optional term off, g is computed exactly as
//! [`TipPosition`] computes it, bit for bit.

use mm_kinematics::{MobileManipulator, PoseJacobian, RobotState, StateRows, TipRows};
use nalgebra::{Matrix3, Matrix6, Rotation3, Vector3, Vector6};

use crate::error::CoreError;

mod rotation;

use rotation::rotation_angle_squared_xy;
pub use rotation::{axis_angle_between, rotation_angle, rotation_log};

/// Largest deviation from orthonormality (max |RᵀR − I| entry) a rotation may have.
pub const ROTATION_TOLERANCE: f64 = 1e-6;

/// The reference of one tick: an end-effector position and, optionally, an orientation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// x_r, world, metres.
    pub position: Vector3<f64>,
    /// R_target, world; `None` leaves the orientation free. For the axis task the target
    /// direction is `rotation * tool_axis`.
    pub rotation: Option<Rotation3<f64>>,
    /// ẋ_r, world, m/s: how fast the target moves (zero for a target at rest or when not
    /// known). Only PSO uses it, under acceleration limits
    /// ([`TrackingProblem::following_velocity`](crate::TrackingProblem::following_velocity)).
    pub velocity: Vector3<f64>,
}

impl From<Vector3<f64>> for Target {
    fn from(position: Vector3<f64>) -> Self {
        Self {
            position,
            rotation: None,
            velocity: Vector3::zeros(),
        }
    }
}

/// Checks that `m` is a proper rotation: finite, orthonormal within [`ROTATION_TOLERANCE`]
/// and of determinant +1.
pub fn checked_rotation(m: &Matrix3<f64>) -> Result<Rotation3<f64>, CoreError> {
    if !m.iter().all(|v| v.is_finite()) {
        return Err(CoreError::NonFiniteTarget);
    }
    let deviation = (m.transpose() * m - Matrix3::identity()).amax();
    if deviation > ROTATION_TOLERANCE || m.determinant() < 0.0 {
        return Err(CoreError::NotARotation);
    }
    Ok(Rotation3::from_matrix_unchecked(*m))
}

impl Target {
    /// A checked target (finite position; a rotation orthonormal within 1e-6, det +1).
    pub fn new(position: Vector3<f64>, rotation: Option<Matrix3<f64>>) -> Result<Self, CoreError> {
        let rotation = rotation.as_ref().map(checked_rotation).transpose()?;
        let t = Self {
            position,
            rotation,
            velocity: Vector3::zeros(),
        };
        t.check()?;
        Ok(t)
    }

    /// A position-only target.
    pub fn position(position: Vector3<f64>) -> Self {
        position.into()
    }

    /// The same target moving at `velocity` (world, m/s; see [`Target::velocity`]).
    pub fn with_velocity(mut self, velocity: Vector3<f64>) -> Self {
        self.velocity = velocity;
        self
    }

    /// Checks the fields (they are public, so a target may have been built unchecked).
    pub fn check(&self) -> Result<(), CoreError> {
        if !self.velocity.iter().all(|v| v.is_finite()) {
            return Err(CoreError::NonFiniteTarget);
        }
        if !self.position.iter().all(|v| v.is_finite()) {
            return Err(CoreError::NonFiniteTarget);
        }
        if let Some(r) = &self.rotation {
            checked_rotation(r.matrix())?;
        }
        Ok(())
    }
}

/// A scalar objective g(target, Θ) ≥ 0 that a solver minimises over the next state, in
/// metres (so that the step rules and tolerances keyed to g keep their meaning).
/// Implement it for an objective of your own; the derivative-free solvers need only this.
pub trait Objective<const N: usize> {
    /// g at `state`, for a tick that starts from `from` (Θ_k).
    fn value(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        from: &RobotState<N>,
        state: &RobotState<N>,
    ) -> f64;

    /// g at two states (BAORNN's antennae); equal to two [`value`](Self::value) calls.
    #[inline]
    fn value_pair(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        from: &RobotState<N>,
        a: &RobotState<N>,
        b: &RobotState<N>,
    ) -> [f64; 2] {
        [
            self.value(robot, target, from, a),
            self.value(robot, target, from, b),
        ]
    }

    /// g at many states, `values[i]` for `states[i]` (the first `min` of both lengths), for a
    /// swarm; equal to [`value`](Self::value) at each, bit for bit. The default calls it in
    /// turn; the position objective runs the batched kinematics.
    fn value_batch(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        from: &RobotState<N>,
        states: &[RobotState<N>],
        values: &mut [f64],
    ) {
        for (v, s) in values.iter_mut().zip(states) {
            *v = self.value(robot, target, from, s);
        }
    }

    /// g at many states given entry by entry, `values[i]` for state i (the first `min` of
    /// both lengths), for a swarm held in rows; equal to [`value`](Self::value) at each, bit
    /// for bit. The default gathers blocks of states on the stack for
    /// [`value_batch`](Self::value_batch); the position objective runs the batched
    /// kinematics on the rows where they lie.
    fn value_rows(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        from: &RobotState<N>,
        states: StateRows<'_, N>,
        values: &mut [f64],
    ) {
        const BLOCK: usize = 16;
        let n = states.len().min(values.len());
        let mut block = [RobotState::<N>::default(); BLOCK];
        for (start, out) in (0..n).step_by(BLOCK).zip(values[..n].chunks_mut(BLOCK)) {
            for (i, b) in block[..out.len()].iter_mut().enumerate() {
                *b = states.state(start + i);
            }
            self.value_batch(robot, target, from, &block[..out.len()], out);
        }
    }

    /// Whether `target` carries what this objective needs (e.g. a rotation); checked before
    /// every tick.
    fn check_target(&self, _target: &Target) -> Result<(), CoreError> {
        Ok(())
    }

    /// The orientation error of a tip rotation against the target, radians, for reports: by
    /// default the angle of R_targetᵀR, 0 when the target has no rotation.
    fn rotation_error(&self, tip: &Rotation3<f64>, target: &Target) -> f64 {
        target.rotation.map_or(0.0, |r| rotation_angle(&r, tip))
    }
}

/// The stacked task residual of one DLS iteration: `rows` (≤ 6) weighted rows with
/// `J_task = select · J6`, where J6 is the 6-row world Jacobian (linear, then angular rows).
/// Rows beyond `rows` are zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskRows {
    /// Rows used: 3 (position), 5 (position + two axis rows), 6 (pose).
    pub rows: usize,
    /// Weighted residual, "target minus current"; the first three rows are x_r − F(Θ).
    pub error: Vector6<f64>,
    /// Row selection and weights applied to J6.
    pub select: Matrix6<f64>,
    /// w_r of the rotation rows (they hold w_r × radians), 0 without them.
    pub rotation_weight: f64,
}

/// An [`Objective`] with a least-squares form, for the Jacobian solver (DLS).
///
/// The primary task is at most six rows. Posture is not a row: DLS treats it as a secondary
/// task in the null space of the primary one, so it never costs tracking accuracy (a posture
/// row would trade tip error against joint distance). The base preference is not a row
/// either: it weighs the wheel variables in the damped least-squares metric, so the base
/// moves only where the arm alone cannot follow.
pub trait Residual<const N: usize>: Objective<N> {
    /// The task rows at the pose (and Jacobian) `pose`.
    fn task_rows(&self, pose: &PoseJacobian<N>, target: &Target) -> TaskRows;

    /// `true` if the task is the tip position alone with no posture or base term: DLS then
    /// takes its 3-row path, the one it has always taken.
    fn position_only(&self) -> bool {
        false
    }

    /// The primary task's value alone (no posture or base term): what DLS keeps the best
    /// iterate by and reports, since it handles those terms outside the rows.
    fn task_value(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        from: &RobotState<N>,
        state: &RobotState<N>,
    ) -> f64 {
        self.value(robot, target, from, state)
    }

    /// [`task_value`](Self::task_value) at a state whose world tip position and rotation a
    /// Jacobian pass has already computed (DLS scores the start of a tick from its first
    /// pass this way), or `None` (the default) to have it computed from the state. Equal to
    /// `task_value` up to rounding: the same formula on the pass's pose.
    fn task_value_at(
        &self,
        _position: &Vector3<f64>,
        _rotation: &Rotation3<f64>,
        _target: &Target,
    ) -> Option<f64> {
        None
    }

    /// Nominal joints and the gain of the null-space posture task, if any.
    fn posture(&self) -> Option<(&[f64; N], f64)> {
        None
    }

    /// The base preference weight w_b ≥ 0 (0: wheels weigh as joints).
    fn base_weight(&self) -> f64 {
        0.0
    }
}

/// g = ‖x_r − F(Θ)‖₂, the paper's objective (eq. 11), metres; the default of every problem.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TipPosition;

impl<const N: usize> Objective<N> for TipPosition {
    #[inline]
    fn value(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        _from: &RobotState<N>,
        state: &RobotState<N>,
    ) -> f64 {
        (target.position - robot.forward(state)).norm()
    }

    #[inline]
    fn value_pair(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        _from: &RobotState<N>,
        a: &RobotState<N>,
        b: &RobotState<N>,
    ) -> [f64; 2] {
        robot
            .forward_pair(a, b)
            .map(|p| (target.position - p).norm())
    }

    /// Through [`MobileManipulator::forward_batch`], in blocks on the stack (never
    /// allocates).
    fn value_batch(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        _from: &RobotState<N>,
        states: &[RobotState<N>],
        values: &mut [f64],
    ) {
        const BLOCK: usize = 64;
        let mut tips = [nalgebra::Vector3::zeros(); BLOCK];
        for (ss, vs) in states.chunks(BLOCK).zip(values.chunks_mut(BLOCK)) {
            let k = ss.len().min(vs.len());
            let (ss, tips) = (&ss[..k], &mut tips[..k]);
            if robot.forward_batch(ss, tips).is_err() {
                // Unreachable (the block is non-empty and the lengths agree); kept total.
                for (tip, s) in tips.iter_mut().zip(ss) {
                    *tip = robot.forward(s);
                }
            }
            for (v, tip) in vs.iter_mut().zip(tips.iter()) {
                *v = (target.position - tip).norm();
            }
        }
    }

    /// Through [`MobileManipulator::forward_rows`], in blocks on the stack (never
    /// allocates).
    fn value_rows(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        _from: &RobotState<N>,
        states: StateRows<'_, N>,
        values: &mut [f64],
    ) {
        const BLOCK: usize = 64;
        let n = states.len().min(values.len());
        let (mut x, mut y, mut z) = ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
        for (start, vs) in (0..n).step_by(BLOCK).zip(values[..n].chunks_mut(BLOCK)) {
            let k = vs.len();
            let rows = states.slice(start, start + k);
            let tips = TipRows {
                x: &mut x[..k],
                y: &mut y[..k],
                z: &mut z[..k],
            };
            if robot.forward_rows(rows, tips).is_err() {
                // Rows shorter than the x row: state by state, short entries read as 0.
                for (i, v) in vs.iter_mut().enumerate() {
                    *v = (target.position - robot.forward(&rows.state(i))).norm();
                }
                continue;
            }
            for (i, v) in vs.iter_mut().enumerate() {
                *v = (target.position - Vector3::new(x[i], y[i], z[i])).norm();
            }
        }
    }
}

fn position_rows<const N: usize>(pose: &PoseJacobian<N>, target: &Target) -> TaskRows {
    let e = target.position - pose.position;
    let mut select = Matrix6::zeros();
    select.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
    TaskRows {
        rows: 3,
        error: Vector6::new(e.x, e.y, e.z, 0.0, 0.0, 0.0),
        select,
        rotation_weight: 0.0,
    }
}

impl<const N: usize> Residual<N> for TipPosition {
    fn task_rows(&self, pose: &PoseJacobian<N>, target: &Target) -> TaskRows {
        position_rows(pose, target)
    }

    fn position_only(&self) -> bool {
        true
    }
}

/// Which orientation a [`TaskObjective`] asks for: its orientation mode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum OrientationMode {
    /// Tip position only; the orientation is free.
    #[default]
    Position,
    /// Position and full orientation.
    Pose,
    /// Position and one tool axis aligned with the target direction, free about it.
    Axis,
}

/// The old name of [`OrientationMode`].
#[deprecated(note = "renamed to OrientationMode")]
pub type Task = OrientationMode;

/// The built-in objective: tip position plus weighted orientation, posture and base terms
/// (see the module docs for the formula and units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskObjective<const N: usize> {
    task: OrientationMode,
    rotation_weight: f64,
    tool_axis: Vector3<f64>,
    nominal: [f64; N],
    posture_weight: f64,
    base_weight: f64,
}

impl<const N: usize> Default for TaskObjective<N> {
    fn default() -> Self {
        Self {
            task: OrientationMode::Position,
            rotation_weight: Self::DEFAULT_ROTATION_WEIGHT,
            tool_axis: Vector3::z(),
            nominal: [0.0; N],
            posture_weight: 0.0,
            base_weight: 0.0,
        }
    }
}

fn nonnegative(v: f64, name: &'static str) -> Result<f64, CoreError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(CoreError::InvalidParameter { name })
    }
}

impl<const N: usize> TaskObjective<N> {
    /// Default w_r, metres per radian: 1 mrad weighs as 0.5 mm (chosen: along the paper's
    /// circle with the tool down, DLS at 2 iterations settles to 0.6 mrad with 0.1 m/rad and
    /// to under 0.01 mrad with 0.5 m/rad; `tests/tasks.rs`).
    pub const DEFAULT_ROTATION_WEIGHT: f64 = 0.5;

    /// The position task (equal to [`TipPosition`], bit for bit).
    pub fn position() -> Self {
        Self::default()
    }

    /// Position and full orientation.
    pub fn pose() -> Self {
        Self {
            task: OrientationMode::Pose,
            ..Self::default()
        }
    }

    /// Position and the tool axis (the tip frame's z by default).
    pub fn axis() -> Self {
        Self {
            task: OrientationMode::Axis,
            ..Self::default()
        }
    }

    /// Sets the orientation mode.
    pub fn with_orientation_mode(mut self, mode: OrientationMode) -> Self {
        self.task = mode;
        self
    }

    /// The old name of [`with_orientation_mode`](Self::with_orientation_mode).
    #[deprecated(note = "renamed to with_orientation_mode")]
    pub fn with_task(self, task: OrientationMode) -> Self {
        self.with_orientation_mode(task)
    }

    /// Sets w_r ≥ 0, metres per radian.
    pub fn with_rotation_weight(mut self, w: f64) -> Result<Self, CoreError> {
        self.rotation_weight = nonnegative(w, "rotation_weight")?;
        Ok(self)
    }

    /// Sets the tool axis in the tip frame (normalised; must be finite and non-zero).
    pub fn with_tool_axis(mut self, axis: Vector3<f64>) -> Result<Self, CoreError> {
        let n = axis.norm();
        if !(n.is_finite() && n > 1e-12) {
            return Err(CoreError::InvalidParameter { name: "axis" });
        }
        self.tool_axis = axis / n;
        Ok(self)
    }

    /// Sets the nominal joints (the first `dof` entries are used) and w_q ≥ 0.
    pub fn with_posture(mut self, nominal: [f64; N], weight: f64) -> Result<Self, CoreError> {
        if !nominal.iter().all(|v| v.is_finite()) {
            return Err(CoreError::InvalidParameter { name: "posture" });
        }
        self.posture_weight = nonnegative(weight, "posture_weight")?;
        self.nominal = nominal;
        Ok(self)
    }

    /// Sets the base preference w_b ≥ 0.
    pub fn with_base_weight(mut self, w: f64) -> Result<Self, CoreError> {
        self.base_weight = nonnegative(w, "base_weight")?;
        Ok(self)
    }

    /// The orientation mode.
    pub fn orientation_mode(&self) -> OrientationMode {
        self.task
    }

    /// The old name of [`orientation_mode`](Self::orientation_mode).
    #[deprecated(note = "renamed to orientation_mode")]
    pub fn task(&self) -> OrientationMode {
        self.task
    }

    /// w_r, metres per radian.
    pub fn rotation_weight(&self) -> f64 {
        self.rotation_weight
    }

    /// The unit tool axis, tip frame.
    pub fn tool_axis(&self) -> &Vector3<f64> {
        &self.tool_axis
    }

    /// The nominal joints and w_q.
    pub fn posture_terms(&self) -> (&[f64; N], f64) {
        (&self.nominal, self.posture_weight)
    }

    fn orientation_on(&self) -> bool {
        self.task != OrientationMode::Position && self.rotation_weight > 0.0
    }

    /// Squared weighted posture and base terms.
    #[inline]
    fn extra_terms(&self, dof: usize, from: &RobotState<N>, state: &RobotState<N>) -> f64 {
        let mut sum = 0.0;
        if self.posture_weight > 0.0 {
            let d2: f64 = state.q[..dof]
                .iter()
                .zip(&self.nominal[..dof])
                .map(|(q, n)| (q - n) * (q - n))
                .sum();
            sum += self.posture_weight * self.posture_weight * d2;
        }
        if self.base_weight > 0.0 {
            let (dx, dy, dp) = (
                state.cart.x - from.cart.x,
                state.cart.y - from.cart.y,
                state.cart.psi - from.cart.psi,
            );
            sum += self.base_weight * self.base_weight * (dx * dx + dy * dy + dp * dp);
        }
        sum
    }

    /// The tip position and e_r², the squared rotation error of the tip (the angle between
    /// the tool axes, or the angle of R_targetᵀR): g needs only the square.
    #[inline]
    fn orientation_term(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        s: &RobotState<N>,
    ) -> (Vector3<f64>, f64) {
        // check_target guarantees a rotation when the orientation term is on.
        const IDENTITY: Rotation3<f64> = Rotation3::from_matrix_unchecked(Matrix3::new(
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0,
        ));
        let goal = target.rotation.as_ref().unwrap_or(&IDENTITY);
        match self.task {
            OrientationMode::Axis => {
                let (p, [a]) = robot.forward_directions(s, &[self.tool_axis]);
                let angle = axis_angle_between(&a, &(goal * self.tool_axis));
                (p, angle * angle)
            }
            _ => {
                let (p, r) = robot.forward_rotation(s);
                let (x, y) = (r.matrix().column(0), r.matrix().column(1));
                (
                    p,
                    rotation_angle_squared_xy(goal, &x.into_owned(), &y.into_owned()),
                )
            }
        }
    }
}

impl<const N: usize> Objective<N> for TaskObjective<N> {
    #[inline]
    fn value(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        from: &RobotState<N>,
        state: &RobotState<N>,
    ) -> f64 {
        let extra = self.extra_terms(robot.dof(), from, state);
        if !self.orientation_on() {
            let e = target.position - robot.forward(state);
            return if extra == 0.0 {
                e.norm()
            } else {
                libm::sqrt(e.norm_squared() + extra)
            };
        }
        let (p, angle_squared) = self.orientation_term(robot, target, state);
        let w = self.rotation_weight;
        libm::sqrt((target.position - p).norm_squared() + w * w * angle_squared + extra)
    }

    #[inline]
    fn value_pair(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        from: &RobotState<N>,
        a: &RobotState<N>,
        b: &RobotState<N>,
    ) -> [f64; 2] {
        if self.orientation_on() || self.posture_weight > 0.0 || self.base_weight > 0.0 {
            return [
                self.value(robot, target, from, a),
                self.value(robot, target, from, b),
            ];
        }
        robot
            .forward_pair(a, b)
            .map(|p| (target.position - p).norm())
    }

    fn check_target(&self, target: &Target) -> Result<(), CoreError> {
        if self.orientation_on() && target.rotation.is_none() {
            return Err(CoreError::MissingRotation);
        }
        Ok(())
    }

    fn rotation_error(&self, tip: &Rotation3<f64>, target: &Target) -> f64 {
        match (self.task, target.rotation) {
            (_, None) => 0.0,
            (OrientationMode::Axis, Some(goal)) => {
                axis_angle_between(&(tip * self.tool_axis), &(goal * self.tool_axis))
            }
            (_, Some(goal)) => rotation_angle(&goal, tip),
        }
    }
}

impl<const N: usize> Residual<N> for TaskObjective<N> {
    fn task_rows(&self, pose: &PoseJacobian<N>, target: &Target) -> TaskRows {
        let mut rows = position_rows(pose, target);
        let Some(goal) = target.rotation.filter(|_| self.orientation_on()) else {
            return rows;
        };
        let w = self.rotation_weight;
        rows.rotation_weight = w;
        match self.task {
            OrientationMode::Pose => {
                // ω_err = log(R_target·Rᵀ), world frame: J_ang·Δ = ω_err turns R onto R_target.
                let err = goal * pose.rotation.inverse();
                let omega = rotation_log(&err);
                for i in 0..3 {
                    rows.error[3 + i] = w * omega[i];
                    rows.select[(3 + i, 3 + i)] = w;
                }
                rows.rows = 6;
            }
            OrientationMode::Axis | OrientationMode::Position => {
                // Two rows across the current tool axis a: the turn about a is free, so a
                // third row would only make J·Jᵀ singular.
                let a = pose.rotation * self.tool_axis;
                let d = goal * self.tool_axis;
                let c = a.cross(&d);
                let s = c.norm();
                let angle = libm::atan2(s, a.dot(&d));
                let omega = if s > 1e-12 {
                    c * (angle / s)
                } else if a.dot(&d) < 0.0 {
                    // Antiparallel: any axis across a works.
                    a.cross(&any_perpendicular(&a)).normalize() * angle
                } else {
                    Vector3::zeros()
                };
                let u = any_perpendicular(&a);
                let v = a.cross(&u);
                for (k, basis) in [u, v].iter().enumerate() {
                    rows.error[3 + k] = w * basis.dot(&omega);
                    for j in 0..3 {
                        rows.select[(3 + k, 3 + j)] = w * basis[j];
                    }
                }
                rows.rows = 5;
            }
        }
        rows
    }

    fn task_value(
        &self,
        robot: &MobileManipulator<N>,
        target: &Target,
        from: &RobotState<N>,
        state: &RobotState<N>,
    ) -> f64 {
        let primary = Self {
            posture_weight: 0.0,
            base_weight: 0.0,
            ..*self
        };
        primary.value(robot, target, from, state)
    }

    fn task_value_at(
        &self,
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        target: &Target,
    ) -> Option<f64> {
        let e = target.position - position;
        if !self.orientation_on() {
            return Some(e.norm());
        }
        let wr = self.rotation_weight * self.rotation_error(rotation, target);
        Some(libm::sqrt(e.norm_squared() + wr * wr))
    }

    fn position_only(&self) -> bool {
        !self.orientation_on() && self.posture_weight == 0.0 && self.base_weight == 0.0
    }

    fn posture(&self) -> Option<(&[f64; N], f64)> {
        (self.posture_weight > 0.0).then_some((&self.nominal, self.posture_weight))
    }

    fn base_weight(&self) -> f64 {
        self.base_weight
    }
}

/// A unit vector perpendicular to the unit vector `a`.
fn any_perpendicular(a: &Vector3<f64>) -> Vector3<f64> {
    let helper = if a.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    a.cross(&helper).normalize()
}
