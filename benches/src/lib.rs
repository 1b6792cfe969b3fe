//! Shared pieces of the benchmarks (`benches/`) and the timing tools (`src/bin/`, `examples/`).
//!
//! - [`state_ring`]: random inputs for the forward-kinematics benches;
//! - [`clock`]: the criterion measurement that reads wall time or this thread's on-CPU time;
//! - [`setup`]: the problems, solver configurations and steady tracking states every solver
//!   bench and tool uses, so that they all time the same thing;
//! - [`obstacles`]: the obstacle scene of the clearance benches;
//! - [`stats`]: percentiles and the least-squares fit of the reports.

pub mod clock;
pub mod obstacles;
pub mod setup;
pub mod stats;

use mm_kinematics::{MobileManipulator, RobotState};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// `n` seeded random states of `robot`: cart anywhere in a 10 m square with any heading,
/// joints uniform within their limits (continuous joints within ±π).
///
/// Benchmarks cycle through such a ring so that every call sees a new input, as a solver's
/// do, rather than one the branch predictor and the optimiser can learn.
pub fn state_ring<const N: usize>(
    robot: &MobileManipulator<N>,
    n: usize,
    seed: u64,
) -> Vec<RobotState<N>> {
    use core::f64::consts::PI;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let (lower, upper) = (robot.arm().lower(), robot.arm().upper());
    (0..n)
        .map(|_| {
            let mut s = robot.home();
            s.cart.x = rng.random_range(-5.0..5.0);
            s.cart.y = rng.random_range(-5.0..5.0);
            s.cart.psi = rng.random_range(-PI..PI);
            for (q, (&lo, &hi)) in
                s.q.iter_mut()
                    .zip(lower.iter().zip(&upper))
                    .take(robot.dof())
            {
                *q = rng.random_range(lo.max(-PI)..hi.min(PI));
            }
            s
        })
        .collect()
}
