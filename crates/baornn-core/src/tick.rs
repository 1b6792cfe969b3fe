//! The protocol of one tick, shared by every solver: a solver only searches.
//!
//! [`TickContext::begin`] checks the inputs ([`check_tick_inputs`]), starts the
//! [`TickBudget`]'s deadline and builds the tick's [`FeasibleSet`]; the solver then searches
//! from [`TickContext::start`], valuing candidates with [`TickContext::search_value`] (at
//! the states they would stop at under acceleration limits), keeping only
//! [admissible](TickContext::admissible) ones and asking [`TickContext::budget_cut`] before
//! each step; [`TickContext::finish`] turns what it found into the [`TickOutcome`]: the
//! reported values (the objective at the states themselves, not where they would stop), the
//! joint velocities, the status and the clearance of the returned state.
//!
//! A solver of one's own implements
//! [`TrackingSolver::tick_from`](crate::TrackingSolver::tick_from) the same way:
//!
//! ```
//! use baornn_core::prelude::*;
//! use baornn_core::{SearchStats, TickBudget, TickContext};
//!
//! /// Stays where the tick may start: the simplest admissible answer.
//! struct Stay;
//!
//! impl<const N: usize, O: Objective<N>> TrackingSolver<N, O> for Stay {
//!     fn tick_from(
//!         &mut self,
//!         problem: &TrackingProblem<N, O>,
//!         current: &RobotState<N>,
//!         velocity: &Motion<N>,
//!         target: &Target,
//!     ) -> Result<TickOutcome<N>, CoreError> {
//!         let ctx = TickContext::begin(problem, current, velocity, target, &TickBudget::NONE, None)?;
//!         let (start, command) = ctx.start();
//!         let start = *start;
//!         let value = ctx.search_value(&start);
//!         Ok(ctx.finish(start, command, SearchStats::start(value)))
//!     }
//!
//!     fn reseed(&mut self, _seed: u64) {}
//!
//!     fn name(&self) -> &'static str {
//!         "stay"
//!     }
//! }
//!
//! let problem = TrackingProblem::new(iiwa14::<7>(), 0.01).unwrap();
//! let home = problem.robot().home();
//! let target = Target::from(problem.robot().forward(&home));
//! let out = Stay.tick(&problem, &home, &target).unwrap();
//! assert_eq!(out.state, home);
//! assert_eq!(out.status.exit, ExitReason::Converged);
//! ```

use mm_kinematics::collision::clearance;
use mm_kinematics::{BaseCommand, RobotState, StateRows};

use crate::budget::{Clock, Deadline, TickBudget};
use crate::error::CoreError;
use crate::motion::Motion;
use crate::objective::{Objective, Target};
use crate::problem::TrackingProblem;
use crate::projection::FeasibleSet;
use crate::solver::{check_tick_inputs, finish_tick, ExitReason, TickOutcome};

/// What a solver's search found, besides the state: the values as it searched them, and what
/// it spent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SearchStats {
    /// The search value of the tick's start.
    pub start_value: f64,
    /// The search value of the returned state.
    pub value: f64,
    /// Objective evaluations spent.
    pub evaluations: u32,
    /// Iterations run.
    pub iterations: u32,
    /// The budget that stopped the search early, if one did ([`TickContext::budget_cut`]).
    pub cut: Option<ExitReason>,
}

impl SearchStats {
    /// A search that valued the start once and stopped there.
    pub fn start(value: f64) -> Self {
        Self {
            start_value: value,
            value,
            evaluations: 1,
            iterations: 0,
            cut: None,
        }
    }
}

/// One tick in progress: the checked inputs, the feasible set and the budget.
pub struct TickContext<'a, const N: usize, O> {
    problem: &'a TrackingProblem<N, O>,
    current: &'a RobotState<N>,
    velocity: Motion<N>,
    target: &'a Target,
    /// How a robot follows the target's motion ([`TrackingProblem::following_velocity`]).
    following: Option<([f64; N], [f64; 3])>,
    set: FeasibleSet<'a, N, O>,
    deadline: Deadline,
    max_evaluations: u32,
}

impl<'a, const N: usize, O: Objective<N>> TickContext<'a, N, O> {
    /// Starts a tick from `current` moving at `velocity` towards `target`: checks the inputs
    /// (an error changes nothing), starts `budget`'s deadline on `clock` (inert without a
    /// `max_duration`) and builds the feasible set.
    pub fn begin(
        problem: &'a TrackingProblem<N, O>,
        current: &'a RobotState<N>,
        velocity: &Motion<N>,
        target: &'a Target,
        budget: &TickBudget,
        clock: Option<Clock>,
    ) -> Result<Self, CoreError> {
        check_tick_inputs(problem, current, velocity, target)?;
        let deadline = Deadline::start(clock, budget.max_duration);
        let set = FeasibleSet::with_velocity(problem, current, velocity);
        let following = problem.following_velocity(current, &target.velocity);
        Ok(Self {
            problem,
            current,
            velocity: *velocity,
            target,
            following,
            set,
            deadline,
            max_evaluations: budget.max_evaluations.unwrap_or(u32::MAX),
        })
    }

    /// The problem.
    #[inline]
    pub fn problem(&self) -> &'a TrackingProblem<N, O> {
        self.problem
    }

    /// Θ_k, the state the tick starts from.
    #[inline]
    pub fn current(&self) -> &'a RobotState<N> {
        self.current
    }

    /// The target.
    #[inline]
    pub fn target(&self) -> &'a Target {
        self.target
    }

    /// The velocity with which the robot follows the target ([`TrackingProblem::following_velocity`]:
    /// joints, then the base command's values), `None` without acceleration limits or for a
    /// target at rest.
    #[inline]
    pub fn following_velocity(&self) -> Option<&([f64; N], [f64; 3])> {
        self.following.as_ref()
    }

    /// The tick's feasible set.
    #[inline]
    pub fn set(&self) -> &FeasibleSet<'a, N, O> {
        &self.set
    }

    /// Where the search starts, with the base command that reaches it
    /// ([`FeasibleSet::start`]: Θ_k at rest, or the nearest state the acceleration limits
    /// allow); the solvers return it at worst, untested ([`FeasibleSet::start`]).
    #[inline]
    pub fn start(&self) -> (&RobotState<N>, BaseCommand) {
        self.set.start()
    }

    /// Whether `state` keeps the tick's clearance threshold ([`FeasibleSet::admissible`]).
    #[inline]
    pub fn admissible(&self, state: &RobotState<N>) -> bool {
        self.set.admissible(state)
    }

    /// The value a search compares `state` by
    /// ([`TrackingProblem::search_value`]: where it would stop under acceleration limits).
    #[inline]
    pub fn search_value(&self, state: &RobotState<N>) -> f64 {
        self.problem.search_value(self.target, self.current, state)
    }

    /// [`search_value`](Self::search_value) at two states.
    #[inline]
    pub fn search_value_pair(&self, a: &RobotState<N>, b: &RobotState<N>) -> [f64; 2] {
        self.problem
            .search_value_pair(self.target, self.current, a, b)
    }

    /// [`search_value`](Self::search_value) of states given entry by entry.
    #[inline]
    pub fn search_value_rows(&self, states: StateRows<'_, N>, values: &mut [f64]) {
        self.problem
            .search_value_rows(self.target, self.current, states, values)
    }

    /// The state a tick that follows the target values `state` at: under acceleration
    /// limits, where it would come back to following a moving target
    /// ([`TrackingProblem::following_state`]), or where it would stop for a target at rest
    /// ([`TrackingProblem::stopping_state`]); `state` itself without them. What DLS
    /// linearises at and PSO compares by.
    #[inline]
    pub fn following_state(&self, state: &RobotState<N>) -> RobotState<N> {
        match &self.following {
            Some(f) => self.problem.following_state(self.current, state, f),
            None => self.problem.stopping_state(self.current, state),
        }
    }

    /// The objective at [`following_state`](Self::following_state): the value of PSO and DLS
    /// ([`search_value`](Self::search_value) for a target at rest).
    #[inline]
    pub fn following_value(&self, state: &RobotState<N>) -> f64 {
        self.problem
            .value(self.target, self.current, &self.following_state(state))
    }

    /// [`following_value`](Self::following_value) of states given entry by entry.
    #[inline]
    pub fn following_value_rows(&self, states: StateRows<'_, N>, values: &mut [f64]) {
        match &self.following {
            Some(f) => {
                self.problem
                    .following_value_rows(self.target, self.current, states, values, f)
            }
            None => self.search_value_rows(states, values),
        }
    }

    /// Whether the budget stops the search before a step costing `cost` evaluations, with
    /// `evaluations` spent so far: the evaluation budget first, then the time budget.
    #[inline]
    pub fn budget_cut(&self, evaluations: u32, cost: u32) -> Option<ExitReason> {
        if evaluations.saturating_add(cost) > self.max_evaluations {
            Some(ExitReason::EvaluationBudget)
        } else if self.deadline.expired() {
            Some(ExitReason::TimeBudget)
        } else {
            None
        }
    }

    /// The outcome of the tick: `best` reached with `command`, after `search`. The values
    /// reported are [`TrackingProblem::value`] (under acceleration limits re-evaluated at the
    /// states themselves; otherwise the search values, which are the same numbers).
    pub fn finish(
        self,
        best: RobotState<N>,
        command: BaseCommand,
        search: SearchStats,
    ) -> TickOutcome<N> {
        let (problem, target, current) = (self.problem, self.target, self.current);
        self.finish_valued(best, command, search, |s| problem.value(target, current, s))
    }

    /// [`finish`](Self::finish) with the reported value computed by `value` under
    /// acceleration limits (DLS reports the primary task's value alone).
    pub fn finish_valued(
        self,
        best: RobotState<N>,
        command: BaseCommand,
        search: SearchStats,
        value: impl Fn(&RobotState<N>) -> f64,
    ) -> TickOutcome<N> {
        let (start_value, best_value) = if self.set.has_acceleration_limits() {
            (value(self.set.start().0), value(&best))
        } else {
            (search.start_value, search.value)
        };
        let mut outcome = finish_tick(
            self.problem,
            self.current,
            best,
            start_value,
            best_value,
            search.evaluations,
            search.iterations,
            command,
            search.cut,
        )
        .with_motion(self.problem, &self.velocity);
        outcome.clearance = state_clearance(self.problem, &outcome.state);
        outcome
    }
}

/// The clearance (m) of `state` to the obstacles of `problem`'s clearance constraint, `None`
/// without one.
pub fn state_clearance<const N: usize, O>(
    problem: &TrackingProblem<N, O>,
    state: &RobotState<N>,
) -> Option<f64> {
    let c = problem.clearance()?;
    let poses = problem.robot().link_poses(state);
    // `with_clearance` checked that the model fits the robot, so this cannot fail; were it
    // to, -inf reads as "no clearance", never as a NaN or as room to spare.
    Some(
        clearance(c.model(), &poses, c.obstacles().as_slice())
            .map_or(f64::NEG_INFINITY, |c| c.distance),
    )
}
