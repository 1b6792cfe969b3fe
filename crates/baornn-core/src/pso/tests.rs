//! The swarm search against its references: batched against one-state evaluation, every
//! vector width, and the in-place reset against a fresh controller, bit for bit.

use mm_kinematics::{iiwa14, Width};

use super::{Pso, PsoParams};
use crate::error::CoreError;
use crate::motion::Motion;
use crate::objective::Target;
use crate::problem::TrackingProblem;
use crate::solver::{TickOutcome, TrackingSolver};
use crate::trajectory::{Circle, Rectangle, Rhodonea, Trajectory};

/// The swarm evaluated in one batch gives the same ticks, bit for bit, as the same swarm
/// evaluated one particle at a time (the pre-batch code path): 15 chained ticks per run,
/// three paths, both constraint sets, three seeds each, every field of every outcome.
/// The batched runs draw and move at the widest width, the single-state ones at the
/// baseline.
#[test]
fn batched_evaluation_equals_single_state_evaluation_bit_for_bit() {
    let paths: [&dyn Trajectory; 3] = [&Circle::paper(), &Rectangle::paper(), &Rhodonea::paper()];
    let problems = [
        TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap(),
        TrackingProblem::new(iiwa14::<7>(), 0.01).unwrap(),
    ];
    let mut ticks = 0;
    for (k, path) in paths.iter().enumerate() {
        for problem in &problems {
            for seed in 0..3 {
                let seed = seed + 10 * k as u64;
                let mut batch = Pso::<7, 100>::new(PsoParams::default(), seed).unwrap();
                let mut single = batch.clone();
                let (mut a, mut b) = (problem.robot().home(), problem.robot().home());
                for step in 1..=15 {
                    let target = Target::from(path.position(step as f64 * 0.01));
                    let oa = batch
                        .tick_with::<true, _>(problem, &a, &Motion::REST, &target, Width::detect())
                        .unwrap();
                    let ob = single
                        .tick_with::<false, _>(problem, &b, &Motion::REST, &target, Width::Baseline)
                        .unwrap();
                    // `==` on f64 would let -0.0 equal 0.0: compare the bits.
                    let bits = |o: &TickOutcome<7>| {
                        let mut v = [0u64; 14];
                        for (i, x) in v.iter_mut().enumerate().take(10) {
                            *x = o.state.get(i).to_bits();
                        }
                        v[10] = o.objective.to_bits();
                        let (c, _) = o.base_command.values();
                        v[11] = c[0].to_bits();
                        v[12] = c[1].to_bits();
                        v[13] = (u64::from(o.evaluations) << 32) | u64::from(o.iterations);
                        v
                    };
                    assert_eq!(bits(&oa), bits(&ob), "path {k} seed {seed} tick {step}");
                    assert!(oa.iterations > 0);
                    (a, b) = (oa.state, ob.state);
                    ticks += 1;
                }
            }
        }
    }
    assert_eq!(ticks, 270);
}

/// Every width this processor offers gives the same ticks bit for bit (the random stream,
/// the moves and the batched kinematics together): swarms of 100, 37 (not a multiple of
/// the stream's lanes nor of any vector width) and 3, both constraint sets, 8 chained
/// ticks each.
#[test]
fn every_width_gives_the_same_ticks_bit_for_bit() {
    let problems = [
        TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap(),
        TrackingProblem::new(iiwa14::<7>(), 0.01).unwrap(),
    ];
    let mut runs = 0;
    for problem in &problems {
        for swarm in [100, 37, 3] {
            let params = PsoParams {
                swarm_size: Some(swarm),
                max_iterations: Some(25),
                ..PsoParams::default()
            };
            let mut digests = Vec::new();
            for width in Width::available_reported("pso width tests") {
                let mut pso = Pso::<7, 100>::new(params, 21).unwrap();
                let mut s = problem.robot().home();
                let mut digest = Vec::new();
                for step in 1..=8 {
                    let target = Target::from(Circle::paper().position(step as f64 * 0.01));
                    let o = pso
                        .tick_with::<true, _>(problem, &s, &Motion::REST, &target, width)
                        .unwrap();
                    digest.push(o.objective.to_bits());
                    digest.extend((0..10).map(|i| o.state.get(i).to_bits()));
                    digest.push(u64::from(o.evaluations));
                    s = o.state;
                }
                digests.push((width.name(), digest));
            }
            for (name, d) in &digests[1..] {
                assert_eq!(d, &digests[0].1, "{name} against {}", digests[0].0);
            }
            runs += 1;
        }
    }
    assert_eq!(runs, 6);
}

fn run(pso: &mut Pso<7, 100>, problem: &TrackingProblem<7>, ticks: usize) -> [u64; 2] {
    let mut s = problem.robot().home();
    let mut digest = [0u64; 2];
    for k in 1..=ticks {
        let out = pso
            .tick(
                problem,
                &s,
                &Target::from(Circle::paper().position(k as f64 * 0.01)),
            )
            .unwrap();
        digest[0] = digest[0].rotate_left(7) ^ out.objective.to_bits();
        digest[1] = digest[1].rotate_left(7) ^ out.state.q[3].to_bits();
        s = out.state;
    }
    digest
}

#[test]
fn reset_in_place_equals_new_and_unseeded_refuses_to_tick() {
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let params = PsoParams {
        max_iterations: Some(15),
        ..PsoParams::default()
    };
    let fresh = run(&mut Pso::new(params, 5).unwrap(), &problem, 6);

    // Used with other parameters and seed, then reset: the same ticks as new.
    let mut reused = Pso::<7, 100>::new(PsoParams::default(), 99).unwrap();
    run(&mut reused, &problem, 3);
    reused.reset(params, 5).unwrap();
    assert_eq!(run(&mut reused, &problem, 6), fresh);

    // A failed reset changes nothing.
    let mut kept = Pso::<7, 100>::new(params, 5).unwrap();
    let bad = PsoParams {
        inertia_min: f64::NAN,
        ..params
    };
    let err = kept.reset(bad, 1).unwrap_err();
    assert_eq!(
        err,
        CoreError::InvalidParameter {
            name: "inertia_min"
        }
    );
    let too_big = PsoParams {
        swarm_size: Some(101),
        ..params
    };
    assert!(matches!(
        kept.reset(too_big, 1),
        Err(CoreError::SwarmTooLarge { .. })
    ));
    assert_eq!(run(&mut kept, &problem, 6), fresh);

    // Unseeded: an error, not a panic, and reset makes it the same controller.
    let mut slot = Pso::<7, 100>::unseeded();
    let home = problem.robot().home();
    let target = Target::from(Circle::paper().position(0.01));
    assert_eq!(
        slot.tick(&problem, &home, &target),
        Err(CoreError::Unseeded)
    );
    slot.reset(params, 5).unwrap();
    assert_eq!(run(&mut slot, &problem, 6), fresh);
}

/// The `static` use the docs promise: a const `unseeded()` behind a lock, reset in place.
#[test]
fn a_static_controller_is_reset_and_ticked_in_place() {
    static PSO: std::sync::Mutex<Pso<7, 100>> = std::sync::Mutex::new(Pso::unseeded());
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let params = PsoParams {
        max_iterations: Some(15),
        ..PsoParams::default()
    };
    let mut pso = PSO.lock().unwrap();
    pso.reset(params, 5).unwrap();
    let fresh = run(&mut Pso::new(params, 5).unwrap(), &problem, 6);
    assert_eq!(run(&mut pso, &problem, 6), fresh);
}
