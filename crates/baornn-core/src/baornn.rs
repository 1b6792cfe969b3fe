//! BAORNN: the beetle antennae olfactory recurrent neural network controller (eqs. 12-18 and
//! Algorithm 1 of the paper).
//!
//! One iteration, from the best state Θ of the tick so far (initially Θ_k, or
//! [`FeasibleSet::start`](crate::FeasibleSet::start) with acceleration limits):
//! 1. draw a direction b uniform on the unit sphere in R^(m+3);
//! 2. place two "virtual robots" at the antennae Θ_L = P_Ω(Θ + λb), Θ_R = P_Ω(Θ − λb) and
//!    evaluate g at both;
//! 3. step Θ' = P_Ω(Θ − δ·sign(g_L − g_R)·b);
//! 4. keep Θ' only if g(Θ') < g(Θ) (greedy, eqs. 17-18), so g never rises within a tick.
//!
//! With a clearance constraint ([`TrackingProblem::with_clearance`]) step 4 also asks that Θ'
//! be [admissible](crate::FeasibleSet::admissible) (tested only for improving candidates, so
//! it costs nothing when a step fails anyway); a rejected Θ' leaves Θ as it was, and the
//! tick ends at worst at its start (Θ_k, or S under acceleration limits), which is not
//! tested. The antennae are not tested: they
//! only pick the step's sign.
//!
//! The paper's text loses its two constants; here λ = c1·√g (or the linear rule λ = c1·g) with
//! c1 = κ·Ts·s(n) and δ = c2·λ, defaults κ = 10, c2 = 2. g is evaluated afresh at the new
//! reference at the start of every tick: a g carried over from the last reference would stop
//! the robot once it had converged.
//!
//! κ = 10 is meant for one iteration per tick. With n iterations each step is scaled by
//! s(n) = 1/√n ([`IterationScaling::InverseSqrt`], the default): a tick of n greedy steps
//! then reaches about as far as a random walk of n steps of that size, √n·(δ/√n) = δ, rather
//! than n·δ. See `docs/paper-choices.md` for the measurement behind the choice.

use mm_kinematics::RobotState;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::budget::{check_duration, default_clock, Clock, TickBudget};
use crate::direction::{axpy, random_unit_direction};
use crate::error::CoreError;
use crate::motion::Motion;
use crate::objective::{Objective, Target};
use crate::problem::TrackingProblem;
use crate::projection::Constraint;
use crate::solver::{TickOutcome, TrackingSolver};
use crate::tick::{SearchStats, TickContext};

/// How the antenna length λ follows the objective g.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum StepRule {
    /// λ = c1·√g (default): large steps far away, without collapsing near the target.
    #[default]
    Sqrt,
    /// λ = c1·g.
    Linear,
}

/// How the step shrinks when a tick runs n > 1 iterations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum IterationScaling {
    /// c1 = κ·Ts/√n (default).
    #[default]
    InverseSqrt,
    /// c1 = κ·Ts/n: the steps of a tick add up to one paper step.
    Inverse,
    /// c1 = κ·Ts whatever n: the reach of a tick grows with n.
    None,
}

impl IterationScaling {
    fn factor(self, n: u32) -> f64 {
        let n = f64::from(n.max(1));
        match self {
            IterationScaling::InverseSqrt => 1.0 / libm::sqrt(n),
            IterationScaling::Inverse => 1.0 / n,
            IterationScaling::None => 1.0,
        }
    }
}

/// The share of a joint's drive-derived acceleration limit the default settings give
/// BAORNN, against 1 for DLS and PSO (the Python defaults; for the built-in iiwa14,
/// `IIWA14_MAX_ACCELERATION` scaled by it, capped at 40 rad/s² as for the others).
///
/// Why: the servo that follows a tick's motion ([`TickOutcome::sample`](crate::TickOutcome::sample))
/// needs (1 + √2) times the tick's acceleration at its peak, and BAORNN's ticks often use the
/// whole acceleration box, where DLS's and PSO's rarely do. In MuJoCo (20 s, the paper
/// paths) BAORNN at the others' limits had a joint at its torque limit 1.2-4.5 % of the
/// time; at this share 0.14-0.18 % (seeds 1-3: at most 0.40 %), tracking at 7.6-9.2 mm
/// instead of 7.1-9.5 mm. The limits derived at share 0.5 of the drive times this are
/// 0.35 ≈ 0.85/(1 + √2): the profile's peak within 85 % of what the drive gives after
/// gravity. The same share for every solver left DLS at 3.1 mm on the rectangle.
pub const BAORNN_DRIVE_SHARE: f64 = 0.7;

/// Parameters of [`Baornn`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaornnParams {
    /// Iterations per tick n ≥ 1 (the paper runs 1).
    pub iterations: u32,
    /// Gain κ of c1 = κ·Ts (default 10).
    pub kappa: f64,
    /// Step-to-antenna ratio c2 = δ/λ, in [1, 3] (default 2).
    pub c2: f64,
    /// λ = c1·√g or λ = c1·g.
    pub step_rule: StepRule,
    /// How c1 shrinks with n.
    pub iteration_scaling: IterationScaling,
    /// What a tick may spend (3 evaluations per iteration, 1 to evaluate the start; time
    /// checked before each iteration); the default runs all `iterations`.
    pub budget: TickBudget,
}

impl Default for BaornnParams {
    fn default() -> Self {
        Self {
            iterations: 1,
            kappa: 10.0,
            c2: 2.0,
            step_rule: StepRule::Sqrt,
            iteration_scaling: IterationScaling::InverseSqrt,
            budget: TickBudget::NONE,
        }
    }
}

impl BaornnParams {
    /// The paper's setting: one iteration per tick, κ = 10, c2 = 2, λ = c1·√g.
    pub fn paper() -> Self {
        Self::default()
    }

    /// Checks every field.
    pub fn validated(self) -> Result<Self, CoreError> {
        if self.iterations == 0 {
            return Err(CoreError::InvalidParameter { name: "iterations" });
        }
        if !(self.kappa.is_finite() && self.kappa > 0.0) {
            return Err(CoreError::InvalidParameter { name: "kappa" });
        }
        if !(self.c2.is_finite() && self.c2 > 0.0) {
            return Err(CoreError::InvalidParameter { name: "c2" });
        }
        self.budget.validated()?;
        Ok(self)
    }
}

/// The BAORNN controller: parameters and its random stream (no heap, reusable across ticks).
#[derive(Clone, Debug)]
pub struct Baornn<const N: usize> {
    params: BaornnParams,
    rng: Xoshiro256PlusPlus,
    clock: Option<Clock>,
}

impl<const N: usize> Baornn<N> {
    /// A controller with checked `params`, its random stream seeded with `seed`.
    pub fn new(params: BaornnParams, seed: u64) -> Result<Self, CoreError> {
        Self::with_clock(params, seed, default_clock())
    }

    /// As [`new`](Self::new), with the clock `max_duration` is measured by (needed without
    /// the `std` feature).
    pub fn with_clock(
        params: BaornnParams,
        seed: u64,
        clock: Option<Clock>,
    ) -> Result<Self, CoreError> {
        let params = params.validated()?;
        check_duration(params.budget.max_duration, clock)?;
        Ok(Self {
            params,
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            clock,
        })
    }

    /// Restarts the random stream from `seed` (as [`TrackingSolver::reseed`], callable
    /// without naming the objective type).
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    }

    /// "baornn" (as [`TrackingSolver::name`]).
    pub fn name(&self) -> &'static str {
        "baornn"
    }

    /// The parameters.
    pub fn params(&self) -> &BaornnParams {
        &self.params
    }

    /// One tick, calling `trace(iteration, g)` with the best objective after each iteration
    /// (iteration 0 is the start of the tick), e.g. to check that g never rises.
    pub fn tick_traced<O: Objective<N>>(
        &mut self,
        problem: &TrackingProblem<N, O>,
        current: &RobotState<N>,
        target: &Target,
        trace: impl FnMut(u32, f64),
    ) -> Result<TickOutcome<N>, CoreError> {
        self.tick_traced_from(problem, current, &Motion::REST, target, trace)
    }

    /// [`tick_traced`](Self::tick_traced) from `current` moving at `velocity` (see
    /// [`TrackingSolver::tick_from`]).
    pub fn tick_traced_from<O: Objective<N>>(
        &mut self,
        problem: &TrackingProblem<N, O>,
        current: &RobotState<N>,
        velocity: &Motion<N>,
        target: &Target,
        mut trace: impl FnMut(u32, f64),
    ) -> Result<TickOutcome<N>, CoreError> {
        let ctx = TickContext::begin(
            problem,
            current,
            velocity,
            target,
            &self.params.budget,
            self.clock,
        )?;
        let set = ctx.set();
        let dim = problem.dim();
        let base_moves = problem.robot().base().moves();
        let p = &self.params;
        let c1 = p.kappa * problem.ts() * p.iteration_scaling.factor(p.iterations);

        let (start, start_command) = ctx.start();
        let mut best = *start;
        let mut wheels = start_command;
        let mut g = ctx.search_value(&best);
        let g_start = g;
        let mut evaluations = 1u32;
        // Under acceleration limits the start S brakes; where the starting velocity carries
        // the robot is the better place to search from while it tracks smoothly.
        if set.has_acceleration_limits() && ctx.budget_cut(evaluations, 1).is_none() {
            let (coast, coast_command) = set.coast();
            if coast != *start && set.admissible(&coast) {
                let g_coast = ctx.search_value(&coast);
                evaluations += 1;
                if g_coast < g {
                    (best, wheels, g) = (coast, coast_command, g_coast);
                }
            }
        }
        let mut iterations = 0u32;
        let mut cut = None;
        trace(0, g);
        while iterations < p.iterations {
            cut = ctx.budget_cut(evaluations, 3);
            if cut.is_some() {
                break;
            }
            let lambda = match p.step_rule {
                StepRule::Sqrt => c1 * libm::sqrt(g),
                StepRule::Linear => c1 * g,
            };
            let delta = p.c2 * lambda;
            let b = random_unit_direction::<N, _>(&mut self.rng, dim, base_moves);

            let mut left = axpy(&best, lambda, &b, dim);
            set.project(&mut left);
            let mut right = axpy(&best, -lambda, &b, dim);
            set.project(&mut right);
            let [g_left, g_right] = ctx.search_value_pair(&left, &right);
            let sign = if g_left > g_right {
                1.0
            } else if g_left < g_right {
                -1.0
            } else {
                0.0
            };
            let mut candidate = axpy(&best, -delta * sign, &b, dim);
            let candidate_wheels = set.project(&mut candidate);
            let g_candidate = ctx.search_value(&candidate);
            evaluations += 3;
            iterations += 1;
            if g_candidate < g && ctx.admissible(&candidate) {
                best = candidate;
                wheels = candidate_wheels;
                g = g_candidate;
            }
            trace(iterations, g);
        }
        let search = SearchStats {
            start_value: g_start,
            value: g,
            evaluations,
            iterations,
            cut,
        };
        Ok(ctx.finish(best, wheels, search))
    }
}

impl<const N: usize, O: Objective<N>> TrackingSolver<N, O> for Baornn<N> {
    fn tick_from(
        &mut self,
        problem: &TrackingProblem<N, O>,
        current: &RobotState<N>,
        velocity: &Motion<N>,
        target: &Target,
    ) -> Result<TickOutcome<N>, CoreError> {
        self.tick_traced_from(problem, current, velocity, target, |_, _| {})
    }

    fn reseed(&mut self, seed: u64) {
        Self::reseed(self, seed);
    }

    fn name(&self) -> &'static str {
        Self::name(self)
    }
}
