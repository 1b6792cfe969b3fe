//! The tracking loop: a solver run along a trajectory, tick by tick, recording what the paper
//! plots.
//!
//! Tick k starts at Θ_k, reads the reference at t_{k+1} = (k+1)·Ts and lets the solver pick
//! Θ_{k+1}; the record of the tick is stamped t_{k+1}. Each tick is given the last tick's
//! commands as the velocity it starts from (at rest before the first, unless
//! [`track_from`] is given one): the joint velocities at the tick's end and the base command. No heap: records go to a callback
//! (or into a caller's slice with [`record_into`]).

use mm_kinematics::RobotState;
use nalgebra::Vector3;

use crate::error::CoreError;
use crate::metrics::{MetricsAccumulator, TrackingMetrics};
use crate::motion::Motion;
use crate::objective::{Objective, Target};
use crate::problem::TrackingProblem;
pub use crate::record::TickRecord;
use crate::solver::TrackingSolver;
use crate::stall::StallDetector;
use crate::trajectory::Trajectory;

/// How long to run and where the settled figures start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingOptions {
    /// Run length, seconds (rounded to whole ticks).
    pub duration: f64,
    /// Settling window, seconds: ticks at or after it count towards the settled metrics.
    pub settle_time: f64,
}

impl Default for TrackingOptions {
    /// The paper experiment's defaults (chosen): 20 s, 2 s settling window.
    fn default() -> Self {
        Self {
            duration: 20.0,
            settle_time: 2.0,
        }
    }
}

impl TrackingOptions {
    /// Number of ticks of period `ts`.
    pub fn ticks(&self, ts: f64) -> usize {
        libm::round(self.duration / ts) as usize
    }
}

/// Summary of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingSummary<const N: usize> {
    /// Θ after the last tick.
    pub final_state: RobotState<N>,
    /// Ticks run.
    pub ticks: usize,
    /// Objective evaluations over the run.
    pub evaluations: u64,
    /// Table 1 figures.
    pub metrics: TrackingMetrics,
}

/// Runs `solver` along `trajectory` from `initial`, at rest, for `options.duration`, calling
/// `on_tick` with every tick's record. Inputs are checked before the first tick.
pub fn track<const N: usize, O, S, T, F>(
    problem: &TrackingProblem<N, O>,
    solver: &mut S,
    trajectory: &T,
    initial: &RobotState<N>,
    options: &TrackingOptions,
    on_tick: F,
) -> Result<TrackingSummary<N>, CoreError>
where
    O: Objective<N>,
    S: TrackingSolver<N, O> + ?Sized,
    T: Trajectory + ?Sized,
    F: FnMut(&TickRecord<N>),
{
    track_from(
        problem,
        solver,
        trajectory,
        initial,
        &Motion::REST,
        options,
        on_tick,
    )
}

/// [`track`] from `initial` moving at `initial_velocity`: each tick is given the previous
/// tick's end velocities (joint velocities and base command) and its joint accelerations as
/// its velocity, which the acceleration (and jerk) limits of the problem refer to. `initial` may be a measured state: it is
/// admitted first ([`TrackingProblem::admit_state`]: joints within the problem's state
/// tolerance of a limit clamped onto it, the heading wrapped to (−π, π]).
pub fn track_from<const N: usize, O, S, T, F>(
    problem: &TrackingProblem<N, O>,
    solver: &mut S,
    trajectory: &T,
    initial: &RobotState<N>,
    initial_velocity: &Motion<N>,
    options: &TrackingOptions,
    on_tick: F,
) -> Result<TrackingSummary<N>, CoreError>
where
    O: Objective<N>,
    S: TrackingSolver<N, O> + ?Sized,
    T: Trajectory + ?Sized,
    F: FnMut(&TickRecord<N>),
{
    let mut stall = StallDetector::default();
    track_detecting(
        problem,
        solver,
        trajectory,
        (initial, initial_velocity),
        options,
        &mut stall,
        on_tick,
    )
}

/// [`track_from`] with the caller's [`StallDetector`] (its options, e.g. how many ticks
/// that lose ground make a stall): `start` is the initial state and velocity.
pub fn track_detecting<const N: usize, O, S, T, F>(
    problem: &TrackingProblem<N, O>,
    solver: &mut S,
    trajectory: &T,
    (initial, initial_velocity): (&RobotState<N>, &Motion<N>),
    options: &TrackingOptions,
    stall: &mut StallDetector,
    mut on_tick: F,
) -> Result<TrackingSummary<N>, CoreError>
where
    O: Objective<N>,
    S: TrackingSolver<N, O> + ?Sized,
    T: Trajectory + ?Sized,
    F: FnMut(&TickRecord<N>),
{
    if !(options.duration.is_finite() && options.duration >= 0.0) {
        return Err(CoreError::InvalidParameter { name: "duration" });
    }
    if !options.settle_time.is_finite() {
        return Err(CoreError::InvalidParameter { name: "settle" });
    }
    let initial = problem.admit_state(initial)?;
    problem.check_velocity(initial_velocity)?;
    let ts = problem.ts();
    let ticks = options.ticks(ts);
    let mut metrics = MetricsAccumulator::new(options.settle_time);
    let mut state = initial;
    let mut velocity = *initial_velocity;
    let mut evaluations = 0u64;
    let mut previous_reference = None;
    for k in 0..ticks {
        let t = (k + 1) as f64 * ts;
        let reference = trajectory.position(t);
        // The target's velocity over the tick, as a controller fed only the targets
        // estimates it (the Python `Controller.step`): from the target before, zero at the
        // first tick.
        let velocity_of_target = match previous_reference {
            Some(before) => (reference - before) / ts,
            None => Vector3::zeros(),
        };
        previous_reference = Some(reference);
        let goal = Target {
            position: reference,
            rotation: trajectory.rotation(t),
            velocity: velocity_of_target,
        };
        let out = solver.tick_from(problem, &state, &velocity, &goal)?;
        let from = state;
        state = out.state;
        velocity = Motion::new(out.joint_velocities_end, out.base_command)
            .with_joint_accelerations(out.joint_accelerations);
        // One pass for both; its position is `forward`'s, bit for bit.
        let (tip, tip_rotation) = problem.robot().forward_rotation(&state);
        let error = tip - reference;
        let stalled = stall.update(
            problem,
            &tip,
            &reference,
            &from,
            &state,
            out.status.limits.base_saturation,
        );
        let record = TickRecord {
            tick: k,
            t,
            state,
            tip,
            reference,
            error,
            position_error: error.norm(),
            base_command: out.base_command,
            evaluations: out.evaluations,
            task_value: out.objective,
            reference_rotation: goal.rotation,
            tip_rotation,
            rotation_error: problem
                .objective_function()
                .rotation_error(&tip_rotation, &goal),
            joint_velocities: out.joint_velocities,
            status: out.status,
            joint_velocities_end: out.joint_velocities_end,
            joint_accelerations: out.joint_accelerations,
            stall: stalled,
            clearance: out.clearance,
        };
        evaluations += u64::from(out.evaluations);
        metrics.push(&record);
        on_tick(&record);
    }
    Ok(TrackingSummary {
        final_state: state,
        ticks,
        evaluations,
        metrics: metrics.finish(),
    })
}

/// A callback for [`track`] that stores records into `buffer` (as many as fit) and counts them.
pub fn record_into<'a, const N: usize>(
    buffer: &'a mut [TickRecord<N>],
    written: &'a mut usize,
) -> impl FnMut(&TickRecord<N>) + 'a {
    move |r| {
        if let Some(slot) = buffer.get_mut(*written) {
            *slot = *r;
            *written += 1;
        }
    }
}
