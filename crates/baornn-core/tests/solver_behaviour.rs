//! Lemma 1, convergence to a static target, determinism, bad input, and "more iterations
//! never track worse".

mod common;

use baornn_core::prelude::*;
use baornn_core::IterationScaling;
use common::*;
use nalgebra::Vector3;

fn paper_problem() -> TrackingProblem<7> {
    TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap()
}

#[test]
fn objective_never_increases_within_a_tick() {
    // Lemma 1: with the target frozen, each accepted step lowers g and rejected ones keep it.
    let mut rng = rng(11);
    for vlim in [false, true] {
        let problem = paper_problem().with_joint_velocity_limits(vlim);
        let params = BaornnParams {
            iterations: 200,
            ..BaornnParams::default()
        };
        let mut solver = Baornn::<7>::new(params, 5).unwrap();
        for _ in 0..200 {
            let from = random_state(&mut rng, problem.robot());
            let target = random_target(&mut rng, &from.cart);
            let mut last = f64::INFINITY;
            let mut decreases = 0;
            let out = solver
                .tick_traced(&problem, &from, &target.into(), |_, g| {
                    assert!(g <= last, "g rose from {last} to {g}");
                    if g < last {
                        decreases += 1;
                    }
                    last = g;
                })
                .unwrap();
            assert_eq!(out.objective, last);
            assert!(decreases >= 1);
        }
    }
}

#[test]
fn static_reachable_target_is_reached_to_1e4() {
    let mut rng = rng(3);
    for case in 0..5 {
        let problem = TrackingProblem::new(iiwa14::<7>(), 0.01).unwrap();
        let robot = problem.robot();
        // A target the robot can reach: the tip of a random state within 1 m of the origin.
        let mut goal = random_state(&mut rng, robot);
        goal.cart.x *= 0.2;
        goal.cart.y *= 0.2;
        let target = robot.forward(&goal);
        for solver_name in ["baornn", "pso", "dls"] {
            let mut baornn = Baornn::<7>::new(
                BaornnParams {
                    iterations: 30,
                    ..BaornnParams::default()
                },
                case,
            )
            .unwrap();
            let mut pso = Pso::<7, 40>::new(
                PsoParams {
                    swarm_size: Some(40),
                    ..PsoParams::default()
                },
                case,
            )
            .unwrap();
            let mut dls = Dls::<7>::new(DlsParams {
                iterations: 4,
                ..DlsParams::default()
            })
            .unwrap();
            let solver: &mut dyn TrackingSolver<7> = match solver_name {
                "pso" => &mut pso,
                "dls" => &mut dls,
                _ => &mut baornn,
            };
            let mut state = robot.home();
            let mut g = f64::INFINITY;
            for _ in 0..1500 {
                let out = solver.tick(&problem, &state, &target.into()).unwrap();
                state = out.state;
                g = out.objective;
                if g < 1e-4 {
                    break;
                }
            }
            assert!(g < 1e-4, "{solver_name} case {case}: stopped at g = {g} m");
        }
    }
}

fn run_circle(seed: u64, params: BaornnParams) -> Vec<(RobotState<7>, f64)> {
    let problem = paper_problem();
    let mut solver = Baornn::new(params, seed).unwrap();
    let mut out = Vec::new();
    track(
        &problem,
        &mut solver,
        &Circle::paper(),
        &problem.robot().home(),
        &TrackingOptions {
            duration: 2.0,
            settle_time: 0.0,
        },
        |r| out.push((r.state, r.position_error)),
    )
    .unwrap();
    out
}

#[test]
fn same_seed_same_numbers_bit_for_bit() {
    let params = BaornnParams::paper();
    let a = run_circle(9, params);
    let b = run_circle(9, params);
    assert_eq!(a.len(), 200);
    for ((sa, ga), (sb, gb)) in a.iter().zip(&b) {
        assert_eq!(ga.to_bits(), gb.to_bits());
        for i in 0..10 {
            assert_eq!(sa.get(i).to_bits(), sb.get(i).to_bits());
        }
    }
    let c = run_circle(10, params);
    assert_ne!(
        a.last().unwrap().1,
        c.last().unwrap().1,
        "another seed, another run"
    );

    // PSO as well.
    let problem = paper_problem();
    let target = Circle::paper().position(0.01);
    let from = problem.robot().home();
    let tick = |seed| {
        Pso::<7, 100>::new(PsoParams::default(), seed)
            .unwrap()
            .tick(&problem, &from, &target.into())
            .unwrap()
    };
    assert_eq!(tick(4), tick(4));
}

#[test]
fn bad_input_is_rejected_and_changes_nothing() {
    let problem = paper_problem();
    let good_target = Vector3::new(1.0, 0.2, 1.0);
    let home = problem.robot().home();
    let mut nan_state = home;
    nan_state.q[3] = f64::NAN;
    let mut inf_cart = home;
    inf_cart.cart.y = f64::INFINITY;
    let mut outside = home;
    outside.q[1] = 3.0; // joint 2 is limited to ±2.09 rad
    let cases: [(RobotState<7>, Vector3<f64>, CoreError); 5] = [
        (
            home,
            Vector3::new(f64::NAN, 0.0, 1.0),
            CoreError::NonFiniteTarget,
        ),
        (
            home,
            Vector3::new(0.0, f64::INFINITY, 1.0),
            CoreError::NonFiniteTarget,
        ),
        (
            nan_state,
            good_target,
            CoreError::NonFiniteState { index: 6 },
        ),
        (
            inf_cart,
            good_target,
            CoreError::NonFiniteState { index: 1 },
        ),
        (
            outside,
            good_target,
            CoreError::StateOutsideLimits { joint: 1 },
        ),
    ];
    for (state, target, expected) in cases {
        let mut baornn = Baornn::<7>::new(BaornnParams::paper(), 1).unwrap();
        let mut pso = Pso::<7, 100>::new(PsoParams::default(), 1).unwrap();
        assert_eq!(baornn.tick(&problem, &state, &target.into()), Err(expected));
        assert_eq!(pso.tick(&problem, &state, &target.into()), Err(expected));
        // The random stream is untouched: the next good tick equals a fresh solver's.
        let fresh_b = Baornn::<7>::new(BaornnParams::paper(), 1).unwrap().tick(
            &problem,
            &home,
            &good_target.into(),
        );
        assert_eq!(baornn.tick(&problem, &home, &good_target.into()), fresh_b);
        let fresh_p = Pso::<7, 100>::new(PsoParams::default(), 1).unwrap().tick(
            &problem,
            &home,
            &good_target.into(),
        );
        assert_eq!(pso.tick(&problem, &home, &good_target.into()), fresh_p);
    }
    // And the loop rejects them before its first tick.
    let mut solver = Baornn::<7>::new(BaornnParams::paper(), 1).unwrap();
    let mut called = false;
    let r = track(
        &problem,
        &mut solver,
        &Circle::paper(),
        &nan_state,
        &TrackingOptions::default(),
        |_| called = true,
    );
    assert_eq!(r, Err(CoreError::NonFiniteState { index: 6 }));
    assert!(!called);
}

#[test]
fn invalid_parameters_are_named() {
    let bad = |p: BaornnParams| Baornn::<7>::new(p, 0).unwrap_err();
    let d = BaornnParams::default();
    assert_eq!(
        bad(BaornnParams { iterations: 0, ..d }),
        CoreError::InvalidParameter { name: "iterations" }
    );
    assert_eq!(
        bad(BaornnParams {
            kappa: f64::NAN,
            ..d
        }),
        CoreError::InvalidParameter { name: "kappa" }
    );
    assert_eq!(
        bad(BaornnParams { c2: -1.0, ..d }),
        CoreError::InvalidParameter { name: "c2" }
    );
    assert_eq!(
        Pso::<7, 10>::new(
            PsoParams {
                swarm_size: Some(11),
                ..PsoParams::default()
            },
            0
        )
        .unwrap_err(),
        CoreError::SwarmTooLarge {
            requested: 11,
            capacity: 10
        }
    );
    // The default swarm (min(100, 10·10) = 100) does not fit in 50 slots: caught at the tick.
    let mut small = Pso::<7, 50>::new(PsoParams::default(), 0).unwrap();
    let problem = paper_problem();
    let home = problem.robot().home();
    assert_eq!(
        small.tick(&problem, &home, &Vector3::new(1.0, 0.0, 1.0).into()),
        Err(CoreError::SwarmTooLarge {
            requested: 100,
            capacity: 50
        })
    );
    assert_eq!(
        TrackingProblem::new(iiwa14::<7>(), -0.01).unwrap_err(),
        CoreError::InvalidParameter { name: "ts" }
    );
}

#[test]
fn an_iteration_budget_stops_the_tick() {
    let problem = paper_problem();
    let params = BaornnParams {
        iterations: 100,
        budget: TickBudget {
            max_evaluations: Some(31),
            ..TickBudget::NONE
        },
        ..BaornnParams::default()
    };
    let mut solver = Baornn::<7>::new(params, 0).unwrap();
    let out = solver
        .tick(
            &problem,
            &problem.robot().home(),
            &Vector3::new(1.0, 0.0, 1.0).into(),
        )
        .unwrap();
    assert_eq!(out.iterations, 10);
    assert_eq!(out.evaluations, 31);
}

fn settled_mean(trajectory: &PaperTrajectory, params: BaornnParams, seeds: u64) -> (f64, f64) {
    let problem = paper_problem();
    let (mut settled, mut all) = (0.0, 0.0);
    for seed in 0..seeds {
        let mut solver = Baornn::new(params, seed).unwrap();
        let s = track(
            &problem,
            &mut solver,
            trajectory,
            &problem.robot().home(),
            &TrackingOptions::default(),
            |_| {},
        )
        .unwrap();
        settled += s.metrics.settled.mean_position_error;
        all += s.metrics.all.mean_position_error;
    }
    (settled / seeds as f64, all / seeds as f64)
}

#[test]
fn paper_preset_meets_the_papers_mean_error_on_all_three_paths() {
    // The paper reports a mean g of 0.0074 m; over 10 seeds, after the 2 s settling window.
    for trajectory in PaperTrajectory::all() {
        let (settled, all) = settled_mean(&trajectory, BaornnParams::paper(), 10);
        println!(
            "{}: mean g after 2 s = {settled:.6} m, over all ticks = {all:.6} m",
            trajectory.name()
        );
        assert!(
            settled <= 0.0074,
            "{}: settled mean g {settled} m above the paper's 0.0074 m",
            trajectory.name()
        );
    }
}

#[test]
fn more_iterations_never_track_worse() {
    for trajectory in PaperTrajectory::all() {
        let (mut last, mut last_all) = (f64::INFINITY, f64::INFINITY);
        for n in [1, 2, 4, 8, 16, 32] {
            let params = BaornnParams {
                iterations: n,
                iteration_scaling: IterationScaling::InverseSqrt,
                ..BaornnParams::default()
            };
            let (settled, all) = settled_mean(&trajectory, params, 3);
            println!(
                "{} n={n}: settled {settled:.6} all {all:.6}",
                trajectory.name()
            );
            assert!(
                settled < last,
                "{} with {n} iterations: {settled} not below {last}",
                trajectory.name()
            );
            assert!(
                all < last_all,
                "{} all-tick mean rose at n = {n}",
                trajectory.name()
            );
            last = settled;
            last_all = all;
        }
    }
}

#[test]
fn a_measured_state_is_admitted_with_the_problems_state_tolerance() {
    use baornn_core::STATE_TOLERANCE;
    use mm_kinematics::ModelError;
    let problem = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    assert_eq!(problem.state_tolerance(), STATE_TOLERANCE);
    let upper = problem.robot().arm().joints()[2].upper;
    let mut s = problem.robot().home();
    s.q[2] = upper + 1e-4;
    s.cart.psi = 7.0;
    assert!(matches!(
        problem.admit_state(&s),
        Err(CoreError::Model(ModelError::OutsideLimits { joint: 2, .. }))
    ));
    let loose = problem.clone().with_state_tolerance(1e-3).unwrap();
    let a = loose.admit_state(&s).unwrap();
    assert_eq!(a.q[2], upper);
    assert!((a.cart.psi - (7.0 - 2.0 * core::f64::consts::PI)).abs() < 1e-15);
    assert!(problem.clone().with_state_tolerance(-1.0).is_err());
    assert!(problem.clone().with_state_tolerance(f64::NAN).is_err());
    // `track` admits its initial state the same way: refused under the default tolerance,
    // started from the clamped state under the loose one.
    let circle = Circle::paper();
    let options = TrackingOptions {
        duration: 0.02,
        settle_time: 0.0,
    };
    let mut dls = Dls::<7>::new(DlsParams::default()).unwrap();
    assert!(track(&problem, &mut dls, &circle, &s, &options, |_| {}).is_err());
    let mut first = None;
    track(&loose, &mut dls, &circle, &s, &options, |r| {
        first.get_or_insert(r.state);
    })
    .unwrap();
    let mut dls = Dls::<7>::new(DlsParams::default()).unwrap();
    let expected = dls
        .tick(&loose, &a, &Target::from(circle.position(0.01)))
        .unwrap()
        .state;
    assert_eq!(first, Some(expected));
}
