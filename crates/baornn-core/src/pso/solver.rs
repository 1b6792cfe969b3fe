//! The PSO controller: the swarm's storage, held inline and reused across ticks, and its
//! lifecycle (construction, seeding, the in-place reset and the `const` unseeded state).

use core::time::Duration;

use mm_kinematics::BaseCommand;

use super::params::PsoParams;
use super::stream::Stream;
use super::swarm::Rows;
use crate::budget::{check_duration, default_clock, Clock, TickBudget};
use crate::error::CoreError;

/// The PSO controller with capacity for `S` particles of robots with up to `N` joints; all
/// swarm state is stored inline and reused across ticks.
#[derive(Clone, Debug)]
pub struct Pso<const N: usize, const S: usize> {
    pub(super) params: PsoParams,
    /// `None` only in [`Pso::unseeded`], which must be const.
    pub(super) rng: Option<Stream>,
    /// The swarm's positions, velocities and personal bests entry by entry (see [`Rows`]),
    /// where the moves, P_Ω and the evaluation run.
    pub(super) x: Rows<N, S>,
    pub(super) velocity: Rows<N, S>,
    pub(super) best_position: Rows<N, S>,
    /// This iteration's uniforms of the neighbourhood draws, one per particle.
    pub(super) draws: [f64; S],
    /// One entry's uniforms of the moves, u1 and u2 per particle (see `Moves::run`).
    pub(super) u1: [f64; S],
    pub(super) u2: [f64; S],
    /// Every particle's neighbourhood best, gathered entry by entry for the moves.
    pub(super) gathered: Rows<N, S>,
    /// The tail products of [`best_of_draw_rank_cached`] for this iteration's (m, k), as far as the
    /// draws have needed them.
    pub(super) tails: [f64; S],
    pub(super) best_value: [f64; S],
    pub(super) best_commands: [BaseCommand; S],
    /// This iteration's objective and base command per particle: personal bests are updated
    /// only after every particle has moved, as in MATLAB's synchronous swarm.
    pub(super) value: [f64; S],
    pub(super) commands: [BaseCommand; S],
    /// Neighbourhood best per particle, drawn before anyone moves.
    pub(super) social: [usize; S],
    /// The swarm sorted by personal best, and each particle's place in that order: what a
    /// neighbourhood best is drawn from.
    pub(super) order: [usize; S],
    pub(super) rank: [usize; S],
    /// (sort key, particle) pairs in the order being sorted (see [`sort_swarm`]).
    pub(super) sorting: [(i64, usize); S],
    /// The particles whose personal best changed since the last sort.
    pub(super) moved: [bool; S],
    pub(super) clock: Option<Clock>,
}

impl<const N: usize, const S: usize> Pso<N, S> {
    /// A controller with checked `params` (an explicit `swarm_size` must fit in `S`).
    pub fn new(params: PsoParams, seed: u64) -> Result<Self, CoreError> {
        Self::with_clock(params, seed, default_clock())
    }

    /// As [`new`](Self::new), with the clock `max_duration` is measured by.
    pub fn with_clock(
        params: PsoParams,
        seed: u64,
        clock: Option<Clock>,
    ) -> Result<Self, CoreError> {
        check_duration(params.budget.max_duration, clock)?;
        let mut pso = Self::unseeded();
        pso.clock = clock;
        pso.reset(params, seed)?;
        Ok(pso)
    }

    /// Restarts the random stream from `seed` (as [`TrackingSolver::reseed`](crate::TrackingSolver::reseed), callable
    /// without naming the objective type).
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Some(Stream::new(seed));
    }

    /// "pso" (as [`TrackingSolver::name`](crate::TrackingSolver::name)).
    pub fn name(&self) -> &'static str {
        "pso"
    }

    /// A controller without parameters or seed, all zero bits, for a `static` or other
    /// caller-owned memory (it is `const`, so a `static` of it lands in `.bss` and costs no
    /// flash, and nothing of its size passes through the stack). It refuses to tick
    /// ([`CoreError::Unseeded`]) until [`reset`](Self::reset).
    ///
    /// ```
    /// use std::sync::Mutex;
    /// use baornn_core::{Pso, PsoParams};
    ///
    /// static PSO: Mutex<Pso<7, 100>> = Mutex::new(Pso::unseeded());
    /// PSO.lock().unwrap().reset(PsoParams::default(), 42).unwrap();
    /// ```
    pub const fn unseeded() -> Self {
        const ZERO: BaseCommand = BaseCommand::None;
        Self {
            // Zero bits too; `reset` installs real, checked parameters.
            params: PsoParams {
                swarm_size: None,
                max_iterations: None,
                inertia_min: 0.0,
                inertia_max: 0.0,
                self_weight: 0.0,
                social_weight: 0.0,
                min_neighbors_fraction: 0.0,
                stall_iterations: 0,
                function_tolerance: 0.0,
                initial_joint_span: None,
                budget: TickBudget {
                    // `None` would be a niche value with non-zero bits (moving the static out
                    // of .bss); a zero duration is all zero bits, and `reset` replaces it.
                    // `None` of an `Option<u32>` is a zero tag.
                    max_evaluations: None,
                    max_duration: Some(Duration::ZERO),
                },
            },
            rng: None,
            x: Rows::ZERO,
            velocity: Rows::ZERO,
            best_position: Rows::ZERO,
            draws: [0.0; S],
            u1: [0.0; S],
            u2: [0.0; S],
            gathered: Rows::ZERO,
            tails: [0.0; S],
            best_value: [0.0; S],
            best_commands: [ZERO; S],
            value: [0.0; S],
            commands: [ZERO; S],
            social: [0; S],
            order: [0; S],
            rank: [0; S],
            sorting: [(0, 0); S],
            moved: [false; S],
            clock: None,
        }
    }

    /// Puts the controller, in place, in the state [`new`](Self::new)`(params, seed)` gives
    /// (the same ticks follow), without building a second swarm on the stack. On an error
    /// (bad `params`) nothing changes.
    pub fn reset(&mut self, params: PsoParams, seed: u64) -> Result<(), CoreError> {
        let params = params.validated()?;
        check_duration(params.budget.max_duration, self.clock)?;
        if let Some(s) = params.swarm_size {
            if s > S {
                return Err(CoreError::SwarmTooLarge {
                    requested: s,
                    capacity: S,
                });
            }
        }
        self.params = params;
        self.rng = Some(Stream::new(seed));
        for rows in [&mut self.x, &mut self.velocity, &mut self.best_position] {
            *rows = Rows::ZERO;
        }
        self.draws.fill(0.0);
        self.u1.fill(0.0);
        self.u2.fill(0.0);
        self.gathered = Rows::ZERO;
        self.tails.fill(0.0);
        self.best_value.fill(f64::INFINITY);
        self.value.fill(f64::INFINITY);
        self.best_commands.fill(BaseCommand::None);
        self.commands.fill(BaseCommand::None);
        self.social.fill(0);
        for (i, o) in self.order.iter_mut().enumerate() {
            *o = i;
        }
        self.rank.fill(0);
        self.sorting.fill((0, 0));
        self.moved.fill(false);
        Ok(())
    }

    /// The parameters.
    pub fn params(&self) -> &PsoParams {
        &self.params
    }
}
