//! Property tests: every state a solver returns is feasible, over 10^5 random ticks per
//! solver, with targets far out of reach included.

mod common;

use baornn_core::prelude::*;
use common::*;
use nalgebra::Vector3;
use rand::RngExt;

fn run_property<S: TrackingSolver<7>>(
    make: impl Fn(u64) -> S,
    ticks: usize,
    seed: u64,
    label: &str,
) {
    let mut rng = rng(seed);
    // `ticks` per robot: three carts, a fixed base and two omnidirectional bases.
    let robots = robots_of_every_base();
    let ticks = ticks * robots.len();
    let mut solver = make(seed);
    for k in 0..ticks {
        let robot = robots[k % robots.len()].clone();
        let ts = [0.01, 0.001, 0.05][rng.random_range(0..3)];
        let vlim = rng.random_bool(0.5);
        let problem = TrackingProblem::new(robot, ts)
            .unwrap()
            .with_joint_velocity_limits(vlim);
        let from = random_state(&mut rng, problem.robot());
        let target = random_target(&mut rng, &from.cart);
        let out = solver.tick(&problem, &from, &target.into()).unwrap();
        let context = format!("{label} tick {k} (ts {ts}, vlim {vlim})");
        assert_feasible(&problem, &from, &out, &context);
        // Greedy/warm-started: never worse than standing still.
        assert!(
            out.objective <= problem.objective(&target, &from) + 1e-15,
            "{context}"
        );
    }
}

#[test]
fn baornn_states_are_feasible_over_1e5_random_ticks() {
    run_property(small_baornn, 100_000, 1, "baornn");
}

#[test]
fn pso_states_are_feasible_over_1e5_random_ticks() {
    // A small swarm and budget keep 10^5 ticks quick; the default sizes are covered below.
    run_property(small_pso, 100_000, 2, "pso");
}

#[test]
fn dls_states_are_feasible_over_1e5_random_ticks() {
    run_property(small_dls, 100_000, 4, "dls");
}

#[test]
fn pso_with_default_sizes_is_feasible() {
    run_property(
        |seed| Pso::<7, 100>::new(PsoParams::default(), seed).unwrap(),
        300,
        3,
        "pso-default",
    );
}

#[test]
fn a_state_moving_to_a_far_target_keeps_wheels_saturated_not_exceeded() {
    // 1 km ahead: the cart should drive at (but not beyond) its top speed.
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let mut solver = Baornn::new(
        BaornnParams {
            iterations: 50,
            ..BaornnParams::default()
        },
        7,
    )
    .unwrap();
    let target = Vector3::new(1000.0, 0.0, 1.0);
    let mut state = problem.robot().home();
    for _ in 0..200 {
        let out = solver.tick(&problem, &state, &target.into()).unwrap();
        assert_feasible(&problem, &state, &out, "far target");
        state = out.state;
    }
    let top = problem.robot().cart().unwrap().max_speed() * 200.0 * 0.01;
    assert!(
        state.cart.x > 0.3 * top,
        "cart moved only {} m",
        state.cart.x
    );
    assert!(state.cart.x <= top + 1e-9);
}
