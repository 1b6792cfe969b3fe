//! The interface every tracking solver implements: one control tick, from the current state and
//! the new reference to the next feasible state, with the commands and a status.

use mm_kinematics::{BaseCommand, RobotState};

use crate::error::CoreError;
use crate::motion::Motion;
use crate::objective::{Objective, Target, TipPosition};
use crate::problem::TrackingProblem;

/// Why a tick stopped where it did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ExitReason {
    /// The objective ended at or under the problem's [`tolerance`](TrackingProblem::tolerance).
    Converged,
    /// The objective fell below its value at Θ_k, all iterations ran.
    #[default]
    Improved,
    /// No candidate beat Θ_k: the robot stays (a target out of reach, a limit, a local
    /// minimum, or a greedy step that failed this tick).
    NoProgress,
    /// `max_evaluations` stopped the tick before its iterations ran out.
    EvaluationBudget,
    /// `max_duration` stopped the tick before its iterations ran out.
    TimeBudget,
}

impl ExitReason {
    /// "converged", "improved", "no_progress", "evaluation_budget" or "time_budget".
    pub fn as_str(self) -> &'static str {
        match self {
            ExitReason::Converged => "converged",
            ExitReason::Improved => "improved",
            ExitReason::NoProgress => "no_progress",
            ExitReason::EvaluationBudget => "evaluation_budget",
            ExitReason::TimeBudget => "time_budget",
        }
    }
}

/// Which limits the tick's result touches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ActiveLimits {
    /// A joint of Θ_{k+1} is on its position limit.
    pub joint_position: bool,
    /// A joint moved by its full v_max·Ts (only with joint velocity limits on).
    pub joint_velocity: bool,
    /// A base command entry is at its limit: a wheel at ±φ̇_max, or a body velocity at its
    /// bound.
    pub base_saturation: bool,
}

impl ActiveLimits {
    /// Whether any limit is active.
    pub fn any(&self) -> bool {
        self.joint_position || self.joint_velocity || self.base_saturation
    }
}

/// The status of one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct TickStatus {
    /// Why the tick stopped.
    pub exit: ExitReason,
    /// Limits active at its result.
    pub limits: ActiveLimits,
}

/// What one tick produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickOutcome<const N: usize> {
    /// The next state Θ_{k+1}, feasible by construction.
    pub state: RobotState<N>,
    /// The task value: the objective the solver minimised, at Θ_{k+1} (the position error
    /// g(x_r, Θ_{k+1}) for the position task), metres.
    pub objective: f64,
    /// Objective evaluations (forward-kinematics calls) spent.
    pub evaluations: u32,
    /// Solver iterations run.
    pub iterations: u32,
    /// The base command held over the tick to reach `state` (wheel speeds of a
    /// differential drive, body velocity of an omnidirectional base, nothing for a fixed one).
    pub base_command: BaseCommand,
    /// Joint velocity commands (θ_{k+1} − θ_k)/Ts, rad/s or m/s (first `dof` used): the
    /// tick's mean velocity.
    pub joint_velocities: [f64; N],
    /// Exit reason and active limits.
    pub status: TickStatus,
    /// The commanded joint velocities at the end of the tick: the mean velocity
    /// (θ_{k+1} − θ_k)/Ts, which the in-tick profile ([`TickOutcome::sample`]) ends at and
    /// the next tick starts from.
    pub joint_velocities_end: [f64; N],
    /// The joint accelerations over the tick, (v_end − v_start)/Ts with v_start the velocity
    /// the tick started from (at most a_max with acceleration limits), rad/s² or m/s². The
    /// in-tick profile peaks at (1 + √2) times it (see [`TickOutcome::sample`]).
    pub joint_accelerations: [f64; N],
    /// The change of the base command over the tick, in the command's units per second
    /// (wheel speeds, rad/s², or body velocity): the base holds its command over the tick,
    /// so this is a step at the tick's start (at most α_max·Ts with acceleration limits),
    /// spread over Ts.
    pub base_acceleration: [f64; 3],
    /// The clearance (m) of `state` to the obstacles of the problem's clearance constraint,
    /// `None` without one (computed once here, so that no caller computes it again).
    pub clearance: Option<f64>,
}

/// The motion of a tick at time t ∈ [0, Ts] after its start ([`TickOutcome::sample`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickSample<const N: usize> {
    /// The state at t: joints on their constant-acceleration curves, the base on its arc.
    pub state: RobotState<N>,
    /// Joint velocities at t.
    pub joint_velocities: [f64; N],
    /// Joint accelerations at t.
    pub joint_accelerations: [f64; N],
    /// The base command at t (held over the tick).
    pub base_command: BaseCommand,
}

/// Where the in-tick profile of [`TickOutcome::sample`] changes slope: Ts/√2, which makes
/// its two accelerations equal in size.
const KINK: f64 = core::f64::consts::FRAC_1_SQRT_2;

impl<const N: usize> TickOutcome<N> {
    /// Fills the accelerations from the velocity the tick started from.
    /// [`TickContext::finish`](crate::TickContext::finish) calls it for every solver; a
    /// solver that builds its outcome otherwise should too (without it the outcome describes
    /// a tick that starts at its own velocity).
    pub fn with_motion<O>(mut self, problem: &TrackingProblem<N, O>, velocity: &Motion<N>) -> Self {
        let ts = problem.ts();
        let dof = problem.robot().dof();
        for j in 0..dof {
            self.joint_accelerations[j] =
                (self.joint_velocities_end[j] - velocity.joint_velocities[j]) / ts;
        }
        let (now, n) = self.base_command.values();
        let (before, m) = velocity.base_command.values();
        for i in 0..n {
            let b = if i < m { before[i] } else { 0.0 };
            self.base_acceleration[i] = (now[i] - b) / ts;
        }
        self
    }

    /// The tick's motion at time `t` ∈ [0, Ts] after its start at `from` (the state the
    /// tick was solved from), for a servo running faster than the controller.
    ///
    /// The motion model: each joint's velocity is continuous and piecewise linear, from the
    /// velocity the tick started from, v_s = v_end − a·Ts (`a` =
    /// [`joint_accelerations`](Self::joint_accelerations)), to v_end =
    /// [`joint_velocities_end`](Self::joint_velocities_end), with one change of slope at
    /// τ = Ts/√2 placed so that the position lands on `state` at Ts: the acceleration is
    /// (1 + √2)·a up to τ and −(1 + √2)·a after it, the velocity passing v_end + a·τ at τ.
    /// The tick's velocity may change by a·Ts with a ≤ a_max ([`crate::motion`]), and
    /// landing on θ_{k+1} from v_s in one tick takes at least twice that acceleration at
    /// some instant; this profile needs (1 + √2)·a_max at most, the least of profiles with
    /// one change of slope. The base holds its command and moves on its arc from `from`.
    ///
    /// `t = Ts` gives `state` exactly; a `t` outside [0, Ts] (or NaN) is
    /// [`CoreError::InvalidParameter`] naming `t`.
    pub fn sample<O>(
        &self,
        problem: &TrackingProblem<N, O>,
        from: &RobotState<N>,
        t: f64,
    ) -> Result<TickSample<N>, CoreError> {
        let ts = problem.ts();
        if !(0.0..=ts).contains(&t) {
            return Err(CoreError::InvalidParameter { name: "t" });
        }
        let dof = problem.robot().dof();
        let tau = KINK * ts;
        let gain = 1.0 + core::f64::consts::SQRT_2;
        let mut state = *from;
        let mut velocities = [0.0; N];
        let mut accelerations = [0.0; N];
        for j in 0..dof {
            let a = self.joint_accelerations[j];
            let end = self.joint_velocities_end[j];
            let v0 = end - a * ts;
            let peak = end + a * tau;
            let (q, v, acc) = if t <= tau {
                let acc = gain * a;
                (v0 * t + 0.5 * acc * t * t, v0 + acc * t, acc)
            } else {
                let (acc, s) = (-gain * a, t - tau);
                (
                    0.5 * (v0 + peak) * tau + peak * s + 0.5 * acc * s * s,
                    peak + acc * s,
                    acc,
                )
            };
            state.q[j] = from.q[j] + q;
            velocities[j] = v;
            accelerations[j] = acc;
        }
        let (values, _) = self.base_command.values();
        state.cart = problem.robot().base().integrate(from.cart, values, t).0;
        if t == ts {
            state = self.state;
            velocities = self.joint_velocities_end;
        }
        Ok(TickSample {
            state,
            joint_velocities: velocities,
            joint_accelerations: accelerations,
            base_command: self.base_command,
        })
    }
}

/// A solver of the per-tick tracking problem with objective `O`.
pub trait TrackingSolver<const N: usize, O: Objective<N> = TipPosition> {
    /// Picks the next state for `target` from `current`, the robot at rest: the same as
    /// [`tick_from`](Self::tick_from) with [`Motion::REST`].
    fn tick(
        &mut self,
        problem: &TrackingProblem<N, O>,
        current: &RobotState<N>,
        target: &Target,
    ) -> Result<TickOutcome<N>, CoreError> {
        self.tick_from(problem, current, &Motion::REST, target)
    }

    /// Picks the next state for `target` from `current` moving at `velocity` (the last
    /// command or the measured velocity; it matters only with acceleration limits, see
    /// [`crate::motion`]). Checks its inputs first (see [`check_tick_inputs`]): a bad
    /// target, state or velocity returns an error and changes nothing (the random stream
    /// included).
    fn tick_from(
        &mut self,
        problem: &TrackingProblem<N, O>,
        current: &RobotState<N>,
        velocity: &Motion<N>,
        target: &Target,
    ) -> Result<TickOutcome<N>, CoreError>;

    /// Restarts the random stream from `seed`.
    fn reseed(&mut self, seed: u64);

    /// A short name ("baornn", "pso").
    fn name(&self) -> &'static str;
}

/// The argument checks every solver's `tick` runs first, for user-written solvers too: a
/// finite target with a proper rotation (if any), one the objective can use, a finite
/// state within the joint limits and a finite velocity of the base's kind
/// ([`TrackingProblem::check_velocity`]).
pub fn check_tick_inputs<const N: usize, O: Objective<N>>(
    problem: &TrackingProblem<N, O>,
    current: &RobotState<N>,
    velocity: &Motion<N>,
    target: &Target,
) -> Result<(), CoreError> {
    target.check()?;
    problem.objective_function().check_target(target)?;
    problem.check_state(current)?;
    problem.check_velocity(velocity)
}

/// Tolerance on "at the limit": a relative 1e-9 of the limit, so that a clamped entry counts
/// and rounding after it does not hide it.
fn at_limit(value: f64, limit: f64) -> bool {
    (value - limit).abs() <= 1e-9 * limit.abs().max(1.0)
}

/// Builds a [`TickOutcome`] (without its clearance): joint velocities from Θ_k and Θ_{k+1},
/// and the status from the start and end objectives and whether a budget cut the tick short.
/// Solvers reach it through [`TickContext::finish`](crate::TickContext::finish).
#[allow(clippy::too_many_arguments)] // one call, in TickContext::finish
pub(crate) fn finish_tick<const N: usize, O>(
    problem: &TrackingProblem<N, O>,
    current: &RobotState<N>,
    state: RobotState<N>,
    start_objective: f64,
    objective: f64,
    evaluations: u32,
    iterations: u32,
    base_command: BaseCommand,
    budget_cut: Option<ExitReason>,
) -> TickOutcome<N> {
    let robot = problem.robot();
    let dof = robot.dof();
    let ts = problem.ts();
    let mut joint_velocities = [0.0; N];
    let mut limits = ActiveLimits::default();
    for (j, joint) in robot.arm().joints().iter().enumerate().take(dof) {
        let (q0, q1) = (current.q[j], state.q[j]);
        joint_velocities[j] = (q1 - q0) / ts;
        if at_limit(q1, joint.lower) || at_limit(q1, joint.upper) {
            limits.joint_position = true;
        }
        if problem.joint_velocity_limits() && joint.max_velocity.is_finite() {
            let reach = joint.max_velocity * ts;
            if at_limit((q1 - q0).abs(), reach) {
                limits.joint_velocity = true;
            }
        }
    }
    let (command, n) = base_command.values();
    let lim = robot.base().command_limits();
    limits.base_saturation = (0..n).any(|i| at_limit(command[i].abs(), lim[i]));
    let exit = if objective <= problem.tolerance() {
        ExitReason::Converged
    } else if let Some(cut) = budget_cut {
        cut
    } else if objective < start_objective {
        ExitReason::Improved
    } else {
        ExitReason::NoProgress
    };
    TickOutcome {
        state,
        objective,
        evaluations,
        iterations,
        base_command,
        joint_velocities,
        status: TickStatus { exit, limits },
        joint_velocities_end: joint_velocities,
        joint_accelerations: [0.0; N],
        base_acceleration: [0.0; 3],
        clearance: None,
    }
}
