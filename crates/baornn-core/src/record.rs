//! What one tick of a run produced: the record the tracking loop hands its callback and the
//! metrics average.

use mm_kinematics::{BaseCommand, RobotState};
use nalgebra::{Rotation3, Vector3};

#[cfg(doc)]
use crate::objective::Objective;
use crate::solver::TickStatus;
use crate::stall::Stall;

/// What one tick of a run produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickRecord<const N: usize> {
    /// Tick index k (0-based).
    pub tick: usize,
    /// Time t_{k+1}, seconds.
    pub t: f64,
    /// Θ_{k+1}.
    pub state: RobotState<N>,
    /// F(Θ_{k+1}), world, metres.
    pub tip: Vector3<f64>,
    /// x_r(t_{k+1}), world, metres.
    pub reference: Vector3<f64>,
    /// e = F(Θ_{k+1}) − x_r (eq. 21), metres.
    pub error: Vector3<f64>,
    /// ‖e‖, the tip position error, metres, whatever the task: the paper's g (the objective
    /// of the position task).
    pub position_error: f64,
    /// The base command held over the tick (wheel speeds, rad/s, for a cart).
    pub base_command: BaseCommand,
    /// Objective evaluations the tick used.
    pub evaluations: u32,
    /// The task value: the problem's objective at Θ_{k+1}, the one the solver minimised
    /// ([`TickOutcome::objective`](crate::TickOutcome::objective)); equal to
    /// `position_error` for the position task.
    pub task_value: f64,
    /// R_target(t_{k+1}), if the trajectory has an orientation.
    pub reference_rotation: Option<Rotation3<f64>>,
    /// R(Θ_{k+1}), the world tip rotation.
    pub tip_rotation: Rotation3<f64>,
    /// Orientation error, radians ([`Objective::rotation_error`]: the angle of
    /// R_targetᵀ·R, or between the tool axes for the axis task; 0 without a target rotation).
    pub rotation_error: f64,
    /// Joint velocity commands (θ_{k+1} − θ_k)/Ts.
    pub joint_velocities: [f64; N],
    /// The tick's exit reason and active limits.
    pub status: TickStatus,
    /// Joint velocities at the end of the tick ([`TickOutcome::joint_velocities_end`](crate::TickOutcome::joint_velocities_end)).
    pub joint_velocities_end: [f64; N],
    /// Joint accelerations over the tick ([`TickOutcome::joint_accelerations`](crate::TickOutcome::joint_accelerations)).
    pub joint_accelerations: [f64; N],
    /// The run is stalled at this tick, and what holds it ([`crate::stall`]); `None`
    /// otherwise.
    pub stall: Option<Stall<N>>,
    /// The clearance (m) of Θ_{k+1} to the obstacles of the problem's clearance constraint,
    /// `None` without one ([`TickOutcome::clearance`](crate::TickOutcome::clearance)).
    pub clearance: Option<f64>,
}
