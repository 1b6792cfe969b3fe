//! Particle swarm optimisation on the same per-tick problem, the paper's reference solver.
//!
//! It follows MATLAB's `particleswarm` (the paper's tool) with its defaults: swarm
//! min(100, 10·nvars), at most 200·nvars iterations, inertia adaptive in [0.1, 1.1] starting
//! at 1.1, self and social weights 1.49, random neighbourhoods of at least a quarter of the
//! swarm, and a stop once more than 20 iterations have run and the best value has improved by
//! at most 1e-6 (relative, floored at 1) over the last 20.
//!
//! MATLAB's bounds [lb, ub] are the search box: the swarm is drawn in it, every move is
//! clamped into it and the velocity entries the clamp cut are zeroed. Here the box is one
//! tick's reach around Θ_k, intersected with the tick's feasible joint box: joints
//! θ_k ± v_max·Ts (the whole joint range would let a swarm whose inertia stays at 1.1 drift
//! to the limits: without this clamp the same g came out after 10 and after 300 iterations),
//! the cart its one-tick reach. With acceleration limits the box is the tick's (narrower)
//! joint box and a box around the pose the previous base command reaches
//! ([`FeasibleSet::base_box`](crate::FeasibleSet::base_box)), and particle 0 starts at
//! [`FeasibleSet::start`](crate::FeasibleSet::start). After the clamp every particle is
//! projected with P_Ω, so each is a state the robot can reach; particle 0 starts at Θ_k (a
//! warm start), so a tick never ends worse than standing still.
//!
//! With a clearance constraint
//! ([`TrackingProblem::with_clearance`](crate::TrackingProblem::with_clearance)) every
//! particle that is not [admissible](crate::FeasibleSet::admissible) after a batch evaluation
//! gets the value +∞, so it is never a personal or global best; it still flies on. Particle 0
//! starts at Θ_k, which is admissible, so the tick's best always is.
//!
//! The adaptation is MATLAB's code (`updateInertia`), which differs from its documentation
//! page: the stall counter c falls by one after an iteration that improved the best and rises
//! by one otherwise, and after either the inertia doubles if c < 2 and halves if c > 5
//! (clamped to the range). So a swarm that keeps failing to beat its warm start contracts
//! (1.1, 0.55, ... 0.1) instead of flying at 1.1 until the stall rule stops it; with the update
//! applied only after improvements (as the page reads) 11% of the settled circle ticks ended
//! at the warm start and the settled mean g was 0.40 mm instead of about 0.003 mm (README, Table 1).
//!
//! Neighbourhoods: MATLAB draws, for each particle, N − 1 others without replacement and
//! takes the best of them and the particle. Here the swarm is sorted by personal best once an
//! iteration and the rank of that best is drawn from its exact law with one uniform
//! (`best_of_draw_rank`): the same distribution, one draw a particle instead of N − 1 (the
//! draws were 60% of a tick).
//!
//! Random stream: the uniforms come from eight xoshiro256+ generators stepped side by side in vector
//! registers (the `stream` submodule: lane 0 seeded from the `u64` seed by SplitMix64, lane
//! l + 1 lane l jumped 2^128 steps ahead, uniforms from the top 52 bits), in blocks of eight
//! whose lane l always fills slot l, so the numbers are the same on SSE2, AVX2 and AVX-512
//! machines. Eight independent chains, because one serial generator is a dependency chain
//! of about 16 instructions a draw, which would be most of the tick's own loop. The order a tick
//! draws in: the initial swarm entry by entry of Θ (particle p's position uniform from slot
//! p of that entry's fill, then its velocity uniform likewise; particle 0's position draw is
//! unused, it is the warm start); then each iteration, if the neighbourhoods are smaller
//! than the swarm, one fill of a uniform per particle for the neighbourhood draw, and the
//! moves' (u1, u2) entry by entry, a fill of u1 for the swarm then one of u2 (see
//! `Moves::run`). A fill's last, partial block drops its unused lanes.
//!
//! The swarm lives in fixed-size arrays: `S` is the capacity, the swarm size a parameter ≤ S.
//!
//! Layout: `params` holds the parameters; `solver` the controller and its lifecycle (its
//! swarm's storage, construction, seeding, reset); `search` one tick's search and the
//! [`TrackingSolver`](crate::TrackingSolver) implementation; `neighbourhood` the sort by
//! personal best and the rank draws; `swarm` the structure-of-arrays rows and the moves over
//! them; `stream` the vectorised uniforms.

mod neighbourhood;
mod params;
mod search;
mod solver;
mod stream;
mod swarm;
#[cfg(test)]
mod tests;

pub use params::PsoParams;
pub use solver::Pso;
