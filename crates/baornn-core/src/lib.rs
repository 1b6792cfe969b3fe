//! Real-time tracking control of a redundant mobile manipulator, without Jacobian inversion.
//!
//! Each control tick of period Ts picks the next cart-and-joint state Θ_{k+1} that brings the
//! end effector closest to the moving target x_r(t_{k+1}), while keeping joint limits,
//! wheel-speed limits and the cart's no-side-slip constraint. Follow one tick:
//!
//! 1. [`TrackingProblem`] holds the robot, Ts and the constraint set; its
//!    objective is by default g = ‖x_r − F(Θ)‖ (eq. 11, [`TipPosition`]); [`TaskObjective`]
//!    adds orientation (pose or tool axis), posture and base terms, and any [`Objective`]
//!    can take its place.
//! 2. [`FeasibleSet`] is the set reachable from Θ_k in one tick;
//!    [`project_onto_feasible`](FeasibleSet::project_onto_feasible) is the one projection
//!    P_Ω every solver uses.
//! 3. A [`TrackingSolver`] ([`Baornn`], the paper's method; [`Pso`], its reference; or [`Dls`],
//!    the Jacobian baseline) searches that set and returns a [`TickOutcome`].
//! 4. [`track`] repeats this along a [`Trajectory`] and reports the paper's metrics.
//!
//! Optional joint and wheel acceleration limits ([`AccelerationLimits`], [`motion`]) refer
//! to the velocity a tick starts from, which is part of its input
//! ([`TrackingSolver::tick_from`] with a [`Motion`]; [`track_from`] feeds each tick's
//! commands forward); an optional joint jerk limit ([`JerkLimits`]) on top of them refers to
//! the previous tick's accelerations, which a [`Motion`] carries too.
//!
//! Everything is `no_std`, allocation-free and seeded: the same seed gives the same numbers,
//! bit for bit.
//!
//! ```
//! use baornn_core::prelude::*;
//!
//! let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
//! let mut solver = Baornn::new(BaornnParams::paper(), 42).unwrap();
//! let target = Circle::paper().position(0.01);
//! let start = problem.robot().home();
//! let out = solver.tick(&problem, &start, &target.into()).unwrap();
//! // Greedy: a tick never ends worse than it started.
//! assert!(out.objective <= problem.position_error(&target, &start));
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![cfg_attr(
    not(test),
    deny(
        clippy::panic,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

pub mod baornn;
pub mod budget;
pub mod clearance;
pub mod direction;
pub mod dls;
pub mod error;
pub mod metrics;
pub mod motion;
pub mod objective;
pub mod problem;
pub mod projection;
pub mod pso;
pub mod record;
pub mod solver;
pub mod stall;
pub mod tick;
pub mod tracking;
pub mod trajectory;

pub use baornn::{Baornn, BaornnParams, IterationScaling, StepRule, BAORNN_DRIVE_SHARE};
pub use budget::TickBudget;
pub use clearance::{ClearanceConstraint, CLEARANCE_OBSTACLES, CLEARANCE_SHAPES};
pub use dls::{Dls, DlsParams};
pub use error::{parameter_domain, CoreError};
pub use metrics::{ErrorStats, MetricsAccumulator, TrackingMetrics};
pub use motion::{AccelerationLimits, JerkLimits, Motion};
#[allow(deprecated)]
pub use objective::Task;
pub use objective::{
    Objective, OrientationMode, Residual, Target, TaskObjective, TaskRows, TipPosition,
};
pub use problem::{TrackingProblem, STATE_TOLERANCE};
pub use projection::{Constraint, FeasibleSet};
pub use pso::{Pso, PsoParams};
pub use record::TickRecord;
pub use solver::{
    check_tick_inputs, ActiveLimits, ExitReason, TickOutcome, TickSample, TickStatus,
    TrackingSolver,
};
pub use stall::{Stall, StallDetector, StallOptions};
pub use tick::{SearchStats, TickContext};
pub use tracking::{
    record_into, track, track_detecting, track_from, TrackingOptions, TrackingSummary,
};
pub use trajectory::{
    Circle, PaperTrajectory, PiecewiseLinear, Rectangle, Rhodonea, Trajectory, Transformed,
    WithRotation,
};

pub use mm_kinematics;
/// The linear algebra of every public type (targets, rotations, tip positions), so that a user
/// crate needs no nalgebra dependency of its own (and cannot pick a mismatched version).
pub use nalgebra;

/// The types most users need, with the kinematics prelude.
pub mod prelude {
    pub use crate::OrientationMode;
    // `Task` stays in the prelude under its old name, deprecated, for existing code.
    #[allow(deprecated)]
    pub use crate::{
        track, track_from, AccelerationLimits, Baornn, BaornnParams, Circle, CoreError, Dls,
        DlsParams, ExitReason, JerkLimits, Motion, Objective, PaperTrajectory, PiecewiseLinear,
        Pso, PsoParams, Rectangle, Residual, Rhodonea, Target, Task, TaskObjective, TickBudget,
        TickOutcome, TipPosition, TrackingOptions, TrackingProblem, TrackingSolver, Trajectory,
        WithRotation,
    };
    pub use mm_kinematics::prelude::*;
    pub use nalgebra::{self, Isometry3, Rotation3, UnitQuaternion, Vector3};
}

/// The README's Rust example, compiled and run as a doctest so that it stays true.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
