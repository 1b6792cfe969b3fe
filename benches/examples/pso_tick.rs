//! The `pso/ours_same_budget` tick alone, for instruction counts: the bench's tick (one tick
//! at mid-circle after 2 s of tracking, 100 particles, 30 iterations, stall rule off) run
//! `TICKS` times, then its g and a digest of its outcome printed.
//!
//! `valgrind --tool=callgrind target/release/examples/pso_tick 0` and `... pso_tick 20`:
//! the difference of the two instruction counts over 20 is the tick's own count, without
//! the set-up (the 2 s of tracking that reach the bench's state).

#[path = "../benches/common/argmin_tick.rs"]
#[allow(dead_code)] // the argmin side is the bench's; this tool times ours alone
mod argmin_tick;

use argmin_tick::BenchTick;
use baornn_benches::setup::SEED;

fn main() {
    let ticks: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("the number of ticks"))
        .unwrap_or(20);
    let tick = BenchTick::new();
    let mut ours = tick.ours(SEED);
    let mut digest = 0u64;
    let mut last = None;
    for _ in 0..ticks {
        let out = tick.ours_tick(&mut ours);
        digest = digest.rotate_left(7) ^ out.objective.to_bits();
        for i in 0..tick.problem.dim() {
            digest = digest.rotate_left(7) ^ out.state.get(i).to_bits();
        }
        last = Some(out);
    }
    if let Some(out) = last {
        println!(
            "{ticks} ticks: last g = {:.6e} m after {} evaluations; digest {digest:#018x}",
            out.objective, out.evaluations
        );
    }
}
