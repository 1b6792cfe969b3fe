//! One PSO tick: the initial swarm in the tick's box, then iterations of neighbourhood
//! draws, moves, projection and a batched evaluation until the stall rule or the budget stops
//! them (see the `pso` module docs for the rules and the order of the random draws).

use mm_kinematics::{RobotState, Width};

use super::neighbourhood::{best_of_draw_rank_cached, sort_swarm};
use super::params::MAX_STALL_WINDOW;
use super::solver::Pso;
use super::stream::Kernel;
use super::swarm::Moves;
use crate::error::CoreError;
use crate::motion::Motion;
use crate::objective::{Objective, Target};
use crate::problem::TrackingProblem;
use crate::projection::{Constraint, FeasibleSet};
use crate::solver::{TickOutcome, TrackingSolver};
use crate::tick::{SearchStats, TickContext};

impl<const N: usize, const S: usize> Pso<N, S> {
    /// The objective of particles `..n` into `self.value`: through the batched kinematics, or
    /// (`BATCH = false`, the tests' reference) one state at a time. Both give the same bits.
    fn evaluate<const BATCH: bool, O: Objective<N>>(
        &mut self,
        ctx: &TickContext<'_, N, O>,
        n: usize,
    ) {
        if BATCH {
            ctx.following_value_rows(self.x.rows(n), &mut self.value[..n]);
        } else {
            for (p, v) in self.value[..n].iter_mut().enumerate() {
                *v = ctx.following_value(&self.x.state(p));
            }
        }
    }

    /// Sets the value of every particle of `..n` that breaks the clearance constraint to +∞:
    /// of every particle in the initial swarm but particle 0, the tick's start (never tested:
    /// see [`FeasibleSet::start`]), and later only of those whose value would improve their
    /// personal best (the others change nothing, and the test, which follows the way to a
    /// stop under acceleration limits, is the costly part of an iteration).
    fn reject_inadmissible<O>(&mut self, set: &FeasibleSet<'_, N, O>, n: usize, initial: bool) {
        if !set.has_clearance() {
            return;
        }
        for (p, v) in self.value[..n].iter_mut().enumerate() {
            let matters = if initial {
                p > 0
            } else {
                *v < self.best_value[p]
            };
            if matters && *v < f64::INFINITY && !set.admissible(&self.x.state(p)) {
                *v = f64::INFINITY;
            }
        }
    }

    /// One tick; the swarm is moved (and projected) as a whole, then evaluated in one batch.
    /// The random stream and the moves run compiled for `width` (the baseline where the
    /// processor lacks it); every width gives the same bits.
    pub(super) fn tick_with<const BATCH: bool, O: Objective<N>>(
        &mut self,
        problem: &TrackingProblem<N, O>,
        current: &RobotState<N>,
        velocity: &Motion<N>,
        target: &Target,
        width: Width,
    ) -> Result<TickOutcome<N>, CoreError> {
        if self.rng.is_none() {
            return Err(CoreError::Unseeded);
        }
        let ctx = TickContext::begin(
            problem,
            current,
            velocity,
            target,
            &self.params.budget,
            self.clock,
        )?;
        let dim = problem.dim();
        let n = self.params.swarm_size_for(dim);
        if n > S {
            return Err(CoreError::SwarmTooLarge {
                requested: n,
                capacity: S,
            });
        }
        // Taken for the tick (put back below; nothing after this point fails): a local the
        // optimiser can keep in registers.
        let Some(mut rng) = self.rng.take() else {
            return Err(CoreError::Unseeded);
        };
        let max_iterations = self.params.max_iterations_for(dim);
        let set = ctx.set();
        let kernel = Kernel::new(width);

        // Initial box: one tick's reach around Θ_k (see the module docs).
        let (centre, reach) = set.base_box();
        let centre = RobotState::<N> {
            cart: centre,
            q: current.q,
        };
        let mut lo = RobotState::<N>::default();
        let mut hi = RobotState::<N>::default();
        for (i, r) in reach.iter().enumerate() {
            lo.set(i, centre.get(i) - r);
            hi.set(i, centre.get(i) + r);
        }
        let joints = problem.robot().arm().joints();
        #[allow(clippy::needless_range_loop)] // four arrays indexed alike
        for j in 0..dim - 3 {
            let q = current.q[j];
            let span = self.params.initial_joint_span.unwrap_or_else(|| {
                let v = joints[j].max_velocity * problem.ts();
                if v.is_finite() && v > 0.0 {
                    v
                } else {
                    0.1
                }
            });
            if set.has_acceleration_limits() {
                // The tick's joint box is then narrow, and may not hold θ_k.
                lo.q[j] = set.joint_lower()[j];
                hi.q[j] = set.joint_upper()[j];
            } else {
                lo.q[j] = set.joint_lower()[j].max(q - span);
                hi.q[j] = set.joint_upper()[j].min(q + span);
            }
        }
        let (start, start_command) = ctx.start();

        let mut evaluations = 0u32;
        let mut g_best = f64::INFINITY;
        let mut i_best = 0usize;
        // The initial swarm's uniforms, entry by entry: the positions' row, then the
        // velocities' (particle p's from slot p; particle 0's position draw is unused).
        for i in 0..dim {
            rng.fill_at(width, &mut self.x.row_mut(i)[..n]);
            rng.fill_at(width, &mut self.velocity.row_mut(i)[..n]);
        }
        for p in 0..n {
            let mut x = *start;
            let mut v = RobotState::<N>::default();
            if p > 0 {
                for i in 0..dim {
                    let (a, b) = (lo.get(i), hi.get(i));
                    x.set(i, a + (b - a) * self.x.row(i)[p]);
                }
            }
            for i in 0..dim {
                let range = hi.get(i) - lo.get(i);
                v.set(i, range * (2.0 * self.velocity.row(i)[p] - 1.0));
            }
            let command = set.project(&mut x);
            self.x.put(p, &x);
            self.velocity.put(p, &v);
            self.best_position.put(p, &x);
            self.best_commands[p] = command;
        }
        // Particle 0 is the tick's start: Θ_k at rest without acceleration limits (its
        // projection is Θ_k), and already projected with them.
        if set.has_acceleration_limits() {
            self.x.put(0, start);
            self.best_position.put(0, start);
        }
        self.best_commands[0] = start_command;
        self.evaluate::<BATCH, O>(&ctx, n);
        self.reject_inadmissible(set, n, true);
        evaluations += n as u32;
        for p in 0..n {
            let g = self.value[p];
            self.best_value[p] = g;
            if g < g_best {
                g_best = g;
                i_best = p;
            }
        }

        for (i, o) in self.order.iter_mut().enumerate() {
            *o = i;
        }
        let min_neighbors = ((n as f64 * self.params.min_neighbors_fraction) as usize).max(2);
        let mut neighbors = min_neighbors.min(n);
        let mut inertia = self.params.inertia_max;
        let mut stall_counter = 0u32;
        let window = self.params.stall_iterations as usize;
        let mut history = [0.0f64; MAX_STALL_WINDOW];
        history[0] = g_best;
        let mut iterations = 0u32;
        let (c_self, c_social) = (self.params.self_weight, self.params.social_weight);

        let g_start = self.best_value[0];
        let mut cut = None;
        // Whether `order` is already the sort of an earlier iteration (see `sort_swarm`).
        let mut sorted = false;
        while iterations < max_iterations {
            cut = ctx.budget_cut(evaluations, n as u32);
            if cut.is_some() {
                break;
            }
            // Neighbourhood bests with MATLAB's distribution at one draw a particle. MATLAB
            // draws k = N − 1 of the m = n − 1 other particles without replacement
            // (`randperm`) and takes the best of them and the particle itself. The best of
            // the k drawn has rank R among the others (0 = best), with
            // P(R ≥ r) = C(m − r, k) / C(m, k): all k lie among the m − r worst. So sort the
            // swarm by personal best once, draw R by inverting that tail with one uniform,
            // and skip over the particle itself: the same law as k draws, for one.
            if neighbors < n {
                sort_swarm(
                    &self.best_value[..n],
                    &mut self.order[..n],
                    &mut self.rank[..n],
                    &mut self.moved[..n],
                    &mut self.sorting[..n],
                    sorted,
                );
                sorted = true;
            }
            let (k, m) = (neighbors - 1, n - 1);
            let mut filled = 0;
            if neighbors < n {
                rng.fill_at(width, &mut self.draws[..n]);
            }
            for p in 0..n {
                self.social[p] = if neighbors >= n {
                    i_best
                } else {
                    let u = self.draws[p];
                    let r = best_of_draw_rank_cached(u, m, k, &mut self.tails, &mut filled);
                    let other = self.order[if r < self.rank[p] { r } else { r + 1 }];
                    if self.best_value[other] < self.best_value[p] {
                        other
                    } else {
                        p
                    }
                };
            }
            // The moves draw their uniforms as they go (see `Moves::run`).
            let moves = Moves {
                x: &mut self.x,
                velocity: &mut self.velocity,
                best: &self.best_position,
                stream: &mut rng,
                u: (&mut self.u1, &mut self.u2),
                kernel,
                gathered: &mut self.gathered,
                social: &self.social[..n],
                bounds: (&lo, &hi),
                dim,
                weights: (inertia, c_self, c_social),
            };
            moves.dispatch();
            set.project_rows(&mut self.x.cart, &mut self.x.q, &mut self.commands[..n]);
            self.evaluate::<BATCH, O>(&ctx, n);
            self.reject_inadmissible(set, n, false);
            evaluations += n as u32;
            for p in 0..n {
                if self.value[p] < self.best_value[p] {
                    self.best_value[p] = self.value[p];
                    self.best_position.copy_particle(&self.x, p);
                    self.best_commands[p] = self.commands[p];
                    self.moved[p] = true;
                }
            }
            iterations += 1;

            let (mut g_iter, mut i_iter) = (self.best_value[0], 0);
            for p in 1..n {
                if self.best_value[p] < g_iter {
                    g_iter = self.best_value[p];
                    i_iter = p;
                }
            }
            if g_iter < g_best {
                g_best = g_iter;
                i_best = i_iter;
                stall_counter = stall_counter.saturating_sub(1);
                neighbors = min_neighbors.min(n);
            } else {
                stall_counter += 1;
                neighbors = (neighbors + min_neighbors).min(n);
            }
            // After either branch, as MATLAB's `updateInertia` does: a swarm that keeps
            // failing to improve (counter > 5) halves its inertia every iteration and
            // contracts. (The documentation page lists the update under "improved" only;
            // the code does not, and a swarm stuck at its warm start needs the contraction.)
            if stall_counter < 2 {
                inertia *= 2.0;
            } else if stall_counter > 5 {
                inertia *= 0.5;
            }
            inertia = inertia.clamp(self.params.inertia_min, self.params.inertia_max);

            let k = iterations as usize;
            history[k % MAX_STALL_WINDOW] = g_best;
            // MATLAB's `iteration > MaxStallIterations`, over the window of the last W bests.
            if k > window {
                let old = history[(k + 1 - window) % MAX_STALL_WINDOW];
                let change = (old - g_best) / g_best.abs().max(1.0);
                if change <= self.params.function_tolerance {
                    break;
                }
            }
        }

        self.rng = Some(rng);
        let search = SearchStats {
            start_value: g_start,
            value: g_best,
            evaluations,
            iterations,
            cut,
        };
        Ok(ctx.finish(
            self.best_position.state(i_best),
            self.best_commands[i_best],
            search,
        ))
    }
}

impl<const N: usize, const S: usize, O: Objective<N>> TrackingSolver<N, O> for Pso<N, S> {
    fn tick_from(
        &mut self,
        problem: &TrackingProblem<N, O>,
        current: &RobotState<N>,
        velocity: &Motion<N>,
        target: &Target,
    ) -> Result<TickOutcome<N>, CoreError> {
        self.tick_with::<true, O>(problem, current, velocity, target, Width::detect())
    }

    fn reseed(&mut self, seed: u64) {
        Pso::reseed(self, seed);
    }

    fn name(&self) -> &'static str {
        Pso::name(self)
    }
}
