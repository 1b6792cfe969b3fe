//! The interface every tracking solver implements: one control tick, from the current state and
//! the new reference to the next feasible state.

use mm_kinematics::{BaseCommand, RobotState};
use nalgebra::Vector3;

use crate::error::CoreError;
use crate::problem::TrackingProblem;

/// What one tick produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickOutcome<const N: usize> {
    /// The next state Θ_{k+1}, feasible by construction.
    pub state: RobotState<N>,
    /// g(x_r, Θ_{k+1}), metres.
    pub objective: f64,
    /// Objective evaluations (forward-kinematics calls) spent.
    pub evaluations: u32,
    /// Solver iterations run.
    pub iterations: u32,
    /// The base command held over the tick to reach `state` (wheel speeds of a
    /// differential drive, body velocity of an omnidirectional base, nothing for a fixed one).
    pub base_command: BaseCommand,
}

/// A solver of the per-tick tracking problem.
pub trait TrackingSolver<const N: usize> {
    /// Picks the next state for `target` from `current`. Checks its inputs first: a non-finite
    /// target or state, or a state outside the joint limits, returns an error and changes
    /// nothing (the random stream included).
    fn tick(
        &mut self,
        problem: &TrackingProblem<N>,
        current: &RobotState<N>,
        target: &Vector3<f64>,
    ) -> Result<TickOutcome<N>, CoreError>;

    /// Restarts the random stream from `seed`.
    fn reseed(&mut self, seed: u64);

    /// A short name ("baornn", "pso").
    fn name(&self) -> &'static str;
}

/// Argument checks shared by every solver's `tick`.
pub(crate) fn check_tick_inputs<const N: usize>(
    problem: &TrackingProblem<N>,
    current: &RobotState<N>,
    target: &Vector3<f64>,
) -> Result<(), CoreError> {
    TrackingProblem::<N>::check_target(target)?;
    problem.check_state(current)
}
