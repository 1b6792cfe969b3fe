//! PSO's parameters: MATLAB's `particleswarm` defaults, their checks and the sizes they
//! give for a number of variables.

use crate::budget::TickBudget;
use crate::error::CoreError;

/// Stall window of the stopping rule (MATLAB's default `MaxStallIterations`).
pub(super) const MAX_STALL_WINDOW: usize = 64;

/// Parameters of [`Pso`](super::Pso); `None` sizes follow MATLAB's defaults for nvars = m + 3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PsoParams {
    /// Particles; default min(100, 10·nvars).
    pub swarm_size: Option<usize>,
    /// Iteration cap per tick; default 200·nvars.
    pub max_iterations: Option<u32>,
    /// Lower end of the adaptive inertia range (0.1).
    pub inertia_min: f64,
    /// Upper end of the adaptive inertia range, and its start (1.1).
    pub inertia_max: f64,
    /// Weight of a particle's own best (1.49).
    pub self_weight: f64,
    /// Weight of the neighbourhood's best (1.49).
    pub social_weight: f64,
    /// Smallest neighbourhood as a fraction of the swarm (0.25).
    pub min_neighbors_fraction: f64,
    /// Iterations over which the best must improve by `function_tolerance` (20, at most 64).
    pub stall_iterations: u32,
    /// Relative improvement that counts as progress (1e-6).
    pub function_tolerance: f64,
    /// Half-width (rad or m) of the initial swarm around each joint; `None` uses the joint's
    /// velocity limit times Ts (0.1 where the model gives no velocity limit).
    pub initial_joint_span: Option<f64>,
    /// What a tick may spend (a swarm's worth of evaluations per iteration; time checked
    /// before each iteration, after the initial swarm, which is always evaluated).
    pub budget: TickBudget,
}

impl Default for PsoParams {
    fn default() -> Self {
        Self {
            swarm_size: None,
            max_iterations: None,
            inertia_min: 0.1,
            inertia_max: 1.1,
            self_weight: 1.49,
            social_weight: 1.49,
            min_neighbors_fraction: 0.25,
            stall_iterations: 20,
            function_tolerance: 1e-6,
            initial_joint_span: None,
            budget: TickBudget::NONE,
        }
    }
}

impl PsoParams {
    /// Checks every field.
    pub fn validated(self) -> Result<Self, CoreError> {
        let bad = |name| Err(CoreError::InvalidParameter { name });
        if self.swarm_size.is_some_and(|s| s < 2) {
            return bad("swarm_size");
        }
        if self.max_iterations == Some(0) {
            return bad("max_iterations");
        }
        if !(self.inertia_min.is_finite() && self.inertia_min >= 0.0) {
            return bad("inertia_min");
        }
        if !(self.inertia_max.is_finite() && self.inertia_max >= self.inertia_min) {
            return bad("inertia_max");
        }
        if !(self.self_weight.is_finite() && self.self_weight >= 0.0) {
            return bad("self_weight");
        }
        if !(self.social_weight.is_finite() && self.social_weight >= 0.0) {
            return bad("social_weight");
        }
        if !(self.min_neighbors_fraction > 0.0 && self.min_neighbors_fraction <= 1.0) {
            return bad("min_neighbors_fraction");
        }
        if self.stall_iterations == 0 || self.stall_iterations as usize >= MAX_STALL_WINDOW {
            return bad("stall_iterations");
        }
        if !(self.function_tolerance.is_finite() && self.function_tolerance >= 0.0) {
            return bad("function_tolerance");
        }
        if self
            .initial_joint_span
            .is_some_and(|s| !(s.is_finite() && s > 0.0))
        {
            return bad("initial_joint_span");
        }
        self.budget.validated()?;
        Ok(self)
    }

    /// Swarm size for `nvars` variables.
    pub fn swarm_size_for(&self, nvars: usize) -> usize {
        self.swarm_size.unwrap_or((10 * nvars).min(100))
    }

    /// Iteration cap for `nvars` variables.
    pub fn max_iterations_for(&self, nvars: usize) -> u32 {
        self.max_iterations.unwrap_or(200 * nvars as u32)
    }
}
