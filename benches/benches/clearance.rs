//! The clearance of the built-in iiwa14 collision model (8 capsules, 10 self-collision
//! pairs) against the eight obstacles of [`eight_obstacles`], world poses included:
//! `clearance/iiwa14_8_obstacles` (the exact smallest distance and its pair),
//! `clearance/iiwa14_8_obstacles_at_least` (the admissibility test against a 5 cm margin a
//! solver runs per candidate), and `clearance/link_poses` (the poses alone).
//!
//! Every call gets the next state of a ring of random states among the obstacles, so that
//! neither the branch predictor nor the optimiser sees a constant input. Target:
//! `clearance/iiwa14_8_obstacles` ≤ 150 ns. Run with
//! `cargo bench -p baornn-benches --bench clearance`.

use std::hint::black_box;

use baornn_benches::clock::{criterion, BenchClock};
use baornn_benches::obstacles::{eight_obstacles, scene_states};
use criterion::{criterion_group, criterion_main, Criterion};
use mm_kinematics::collision::{clearance, clearance_at_least, iiwa14_collision_model};
use mm_kinematics::iiwa14;

/// Ring length: a power of two (the index wraps with a mask) and small enough for L1.
const RING: usize = 1024;
const MARGIN: f64 = 0.05;

fn bench(c: &mut Criterion<BenchClock>) {
    let robot = iiwa14::<7>();
    let model = iiwa14_collision_model::<8>();
    let obstacles = eight_obstacles();
    let states = scene_states(&robot, RING, 7);

    let below = states
        .iter()
        .filter(|s| {
            let poses = robot.link_poses(s);
            !clearance_at_least(&model, &poses, &obstacles, MARGIN).unwrap()
        })
        .count();
    eprintln!("clearance: {below} of {RING} ring states are within the {MARGIN} m margin");

    let mut group = c.benchmark_group("clearance");
    let mut i = 0;
    group.bench_function("iiwa14_8_obstacles", |b| {
        b.iter(|| {
            i = (i + 1) & (RING - 1);
            let poses = robot.link_poses(black_box(&states[i]));
            clearance(&model, &poses, black_box(&obstacles))
        })
    });
    group.bench_function("iiwa14_8_obstacles_at_least", |b| {
        b.iter(|| {
            i = (i + 1) & (RING - 1);
            let poses = robot.link_poses(black_box(&states[i]));
            clearance_at_least(&model, &poses, black_box(&obstacles), MARGIN)
        })
    });
    group.bench_function("link_poses", |b| {
        b.iter(|| {
            i = (i + 1) & (RING - 1);
            robot.link_poses(black_box(&states[i]))
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = criterion();
    targets = bench
}
criterion_main!(benches);
