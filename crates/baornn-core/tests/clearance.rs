//! The clearance constraint in every solver: a property test over 10⁵ random ticks (random
//! obstacles of every kind near the robot, targets inside them, every base kind) and a pillar
//! the unconstrained arm runs through on the paper's circle.

mod common;

use baornn_core::prelude::*;
use baornn_core::{ClearanceConstraint, CLEARANCE_SHAPES};
use common::*;
use mm_kinematics::collision::{
    default_cart_footprint, iiwa14_collision_model, Body, Capsule, CollisionModel, ObstacleSet,
};
use mm_kinematics::Base;
use nalgebra::Vector3;
use rand::RngExt;

/// Ticks per solver: three solvers, 10⁵ ticks in all.
const TICKS_PER_SOLVER: usize = 33_334;

/// Random ticks with random obstacles and margins; every returned state keeps
/// min(margin, clearance(current)) and is feasible, and is never worse than standing still.
/// The same solver without the constraint, on the same ticks, must break the threshold on
/// some of them, so the test tests something.
fn run_property<S: TrackingSolver<7>>(make: impl Fn(u64) -> S, seed: u64, label: &str) {
    let mut rng = rng(seed);
    let robots = robots_of_every_base();
    let mut constrained = make(seed);
    let mut free = make(seed);
    let (mut violated_free, mut moved, mut started_below) = (0usize, 0usize, 0usize);
    let mut worst_slack = f64::INFINITY;
    for k in 0..TICKS_PER_SOLVER {
        let robot = robots[k % robots.len()].clone();
        let ts = [0.01, 0.001, 0.05][rng.random_range(0..3)];
        let vlim = rng.random_bool(0.5);
        let plain = TrackingProblem::new(robot, ts)
            .unwrap()
            .with_joint_velocity_limits(vlim);
        let from = random_state(&mut rng, plain.robot());
        let (obstacles, inside) = random_obstacles(&mut rng, plain.robot(), &from);
        let target = if rng.random_bool(0.3) {
            inside[rng.random_range(0..inside.len())]
        } else {
            random_target(&mut rng, &from.cart)
        };
        let margin = rng.random_range(0.0..0.1);
        let constraint =
            ClearanceConstraint::new(iiwa14_collision_model(), obstacles, margin).unwrap();
        let problem = plain.clone().with_clearance(constraint).unwrap();
        let threshold = margin.min(clearance_of(&problem, &from));
        if threshold < margin {
            started_below += 1;
        }
        let context = format!("{label} tick {k} (ts {ts}, vlim {vlim}, margin {margin})");

        let out = constrained.tick(&problem, &from, &target.into()).unwrap();
        assert_feasible(&problem, &from, &out, &context);
        let after = clearance_of(&problem, &out.state);
        assert!(
            after >= threshold - 1e-12,
            "{context}: clearance {after} below the threshold {threshold}"
        );
        worst_slack = worst_slack.min(after - threshold);
        assert!(
            out.objective <= problem.position_error(&target, &from) + 1e-15,
            "{context}: worse than standing still"
        );
        if out.state != from {
            moved += 1;
        }

        let unconstrained = free.tick(&plain, &from, &target.into()).unwrap();
        if clearance_of(&problem, &unconstrained.state) < threshold {
            violated_free += 1;
        }
    }
    println!(
        "{label}: {TICKS_PER_SOLVER} ticks, {started_below} started below the margin, \
         constrained moved on {moved}, the unconstrained solver broke the threshold on \
         {violated_free}; smallest slack {worst_slack:e} m"
    );
    assert!(
        violated_free * 50 > TICKS_PER_SOLVER,
        "{label}: the unconstrained solver broke the threshold on only {violated_free} ticks"
    );
    // Both regimes: ticks that must keep the margin, and ticks that may not get closer.
    assert!(
        started_below * 10 > TICKS_PER_SOLVER
            && (TICKS_PER_SOLVER - started_below) * 10 > TICKS_PER_SOLVER,
        "{label}: {started_below} of {TICKS_PER_SOLVER} ticks started below the margin"
    );
    assert!(
        moved * 4 > TICKS_PER_SOLVER,
        "{label}: the constrained solver moved on only {moved} ticks"
    );
}

#[test]
fn baornn_keeps_the_clearance_over_random_ticks() {
    run_property(small_baornn, 11, "baornn");
}

#[test]
fn pso_keeps_the_clearance_over_random_ticks() {
    run_property(small_pso, 12, "pso");
}

#[test]
fn dls_keeps_the_clearance_over_random_ticks() {
    run_property(small_dls, 13, "dls");
}

#[test]
fn a_bad_margin_or_a_model_of_another_arm_is_a_typed_error() {
    let model = iiwa14_collision_model::<CLEARANCE_SHAPES>();
    for margin in [-0.01, f64::NAN, f64::INFINITY] {
        assert_eq!(
            ClearanceConstraint::new(model, ObstacleSet::new(), margin),
            Err(CoreError::InvalidParameter { name: "margin" })
        );
    }
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01).unwrap();
    let six = ClearanceConstraint::new(CollisionModel::new(6), ObstacleSet::new(), 0.05).unwrap();
    assert!(matches!(
        problem.clone().with_clearance(six),
        Err(CoreError::Geometry(_))
    ));
    assert!(problem.clearance().is_none());
}

/// The pillar: a vertical capsule of radius 5 cm at (1.1, 0) m, inside the paper's circle
/// (0.4 m from the reference path) where the arm sweeps over it; the cart stays at least
/// 0.5 m from its axis. Found by running the unconstrained BAORNN (8 iterations) and DLS
/// along `Circle::paper()` for pillars on a 10 cm grid and computing the clearance along the
/// runs.
const PILLAR: [f64; 2] = [1.1, 0.0];
const PILLAR_RADIUS: f64 = 0.05;
const MARGIN: f64 = 0.05;

fn pillar_constraint(robot: &MobileManipulator<7>) -> ClearanceConstraint {
    let mut model = iiwa14_collision_model::<CLEARANCE_SHAPES>();
    let Base::DiffDrive(cart) = robot.base() else {
        panic!("the paper's robot is on a cart");
    };
    model
        .push(Body::Cart, default_cart_footprint(cart))
        .unwrap();
    let mut obstacles = ObstacleSet::new();
    let [x, y] = PILLAR;
    obstacles
        .push(
            Capsule::new(
                Vector3::new(x, y, 0.0),
                Vector3::new(x, y, 2.5),
                PILLAR_RADIUS,
            )
            .unwrap(),
        )
        .unwrap();
    ClearanceConstraint::new(model, obstacles, MARGIN).unwrap()
}

/// Runs `solver` along the paper's circle; returns (settled mean error, smallest clearance
/// to the pillar over the run, measured with the pillar's constraint).
/// The iiwa14 at the Python settings' default limits, kept clear of the pillar.
fn pillar_at_the_default_limits() -> TrackingProblem<7> {
    let free = iiwa14_at_the_default_limits();
    let pillar = pillar_constraint(free.robot());
    free.with_clearance(pillar).unwrap()
}

fn pillar_run(
    problem: &TrackingProblem<7>,
    measure: &TrackingProblem<7>,
    solver: &mut dyn TrackingSolver<7>,
) -> (f64, f64) {
    let mut min_clearance = f64::INFINITY;
    let summary = track(
        problem,
        solver,
        &Circle::paper(),
        &problem.robot().home(),
        &TrackingOptions::default(),
        |record| min_clearance = min_clearance.min(clearance_of(measure, &record.state)),
    )
    .unwrap();
    (summary.metrics.settled.mean_position_error, min_clearance)
}

#[test]
fn a_pillar_the_unconstrained_arm_runs_through_keeps_its_margin() {
    let free = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let constrained = free
        .clone()
        .with_clearance(pillar_constraint(free.robot()))
        .unwrap();
    assert!(clearance_of(&constrained, &free.robot().home()) >= MARGIN);
    for name in ["baornn", "pso", "dls"] {
        let make = || -> Box<dyn TrackingSolver<7>> {
            match name {
                "baornn" => Box::new(
                    Baornn::<7>::new(
                        BaornnParams {
                            iterations: 8,
                            ..BaornnParams::paper()
                        },
                        1,
                    )
                    .unwrap(),
                ),
                "pso" => Box::new(small_pso(1)),
                _ => Box::new(Dls::<7>::new(DlsParams::default()).unwrap()),
            }
        };
        let (e_free, c_free) = pillar_run(&free, &constrained, make().as_mut());
        let (e_kept, c_kept) = pillar_run(&constrained, &constrained, make().as_mut());
        println!(
            "{name}: without the constraint settled error {e_free:.6} m, min clearance \
             {c_free:.4} m; with it {e_kept:.6} m, min clearance {c_kept:.4} m (margin {MARGIN})"
        );
        assert!(
            c_free < MARGIN,
            "{name}: the unconstrained run keeps {c_free} m: the pillar tests nothing"
        );
        assert!(
            c_kept >= MARGIN - 1e-12,
            "{name}: the constrained run came within {c_kept} m"
        );
    }
}

/// DLS with its velocity damper goes round the pillar where the back-off alone stalls in
/// front of it: a lower settled error, and the margin kept on every tick.
#[test]
fn dls_with_the_velocity_damper_goes_round_the_pillar() {
    let free = TrackingProblem::paper(iiwa14::<7>(), 0.01).unwrap();
    let constrained = free
        .clone()
        .with_clearance(pillar_constraint(free.robot()))
        .unwrap();
    let run = |params: DlsParams| {
        let mut dls = Dls::<7>::new(params).unwrap();
        pillar_run(&constrained, &constrained, &mut dls)
    };
    let (e_backoff, c_backoff) = run(DlsParams {
        influence_distance: 0.0,
        ..DlsParams::default()
    });
    let (e_damper, c_damper) = run(DlsParams::default());
    println!(
        "DLS, pillar: back-off only settled error {:.3} mm (min clearance {c_backoff:.4} m); \
         with the velocity damper {:.3} mm (min clearance {c_damper:.4} m)",
        e_backoff * 1e3,
        e_damper * 1e3
    );
    assert!(c_backoff >= MARGIN - 1e-12 && c_damper >= MARGIN - 1e-12);
    assert!(
        e_damper < 0.5 * e_backoff,
        "damper {e_damper} m against back-off {e_backoff} m"
    );
    // How the outcome depends on the damper's two parameters (a local method: where it
    // ends up along the lap varies); the margin holds in every run.
    for influence in [0.05, 0.1, 0.2, 0.4] {
        for gain in [0.1, 0.3, 1.0] {
            let (e, c) = run(DlsParams {
                influence_distance: influence,
                damper_gain: gain,
                ..DlsParams::default()
            });
            println!(
                "  influence {influence} m, gain {gain} m/s: settled error {:.3} mm, min clearance {c:.4} m",
                e * 1e3
            );
            assert!(
                c >= MARGIN - 1e-12,
                "influence {influence}, gain {gain}: {c} m"
            );
        }
    }
}

/// Under acceleration limits a state is admitted only if the way to its stopping state is
/// clear too (`TrackingProblem::braking_state`: the next three ticks of braking and a
/// quarter, half and three quarters of the braking time). DLS on the paper circle with the
/// pillar at the Python settings' defaults for the iiwa14: 50.0 mm at the closest (the way
/// between the states tested is not, hence the 1 mm allowance); with the stopping state
/// alone tested it came within 29.3 mm (measured before the start braked along the cart's
/// path; it was 49.6 mm with the way tested then).
#[test]
fn the_way_to_a_stop_keeps_the_margin_under_acceleration_limits() {
    let constrained = pillar_at_the_default_limits();
    let mut dls = Dls::<7>::new(DlsParams::default()).unwrap();
    let (error, kept) = pillar_run(&constrained, &constrained, &mut dls);
    println!("settled error {error:.4} m, min clearance {kept:.4} m (margin {MARGIN})");
    assert!(kept >= MARGIN - 1e-3, "came within {kept} m");
}

/// The braking states run from the state (τ = 0) to the stopping state (τ ≥ the braking
/// time), each joint at its own deceleration.
#[test]
fn braking_states_run_from_the_state_to_the_stopping_state() {
    let robot = iiwa14::<7>();
    let problem = TrackingProblem::new(robot, 0.01)
        .unwrap()
        .with_acceleration_limits(AccelerationLimits::uniform(20.0, 20.0).unwrap())
        .unwrap();
    let from = problem.robot().home();
    let mut state = from;
    let u = [0.5, -0.3, 0.0, 0.8, -0.1, 0.2, 0.05];
    for (q, v) in state.q.iter_mut().zip(u) {
        *q += v * 0.01;
    }
    state.cart.x += 0.005;
    assert_eq!(problem.braking_state(&from, &state, 0.0), state);
    let t = problem.braking_time(&from, &state);
    // The joints stop after |u|/a (0.04 s for joint 4); the cart's wheels at 0.5 m/s over
    // r = 0.1 m, 5 rad/s, after 0.25 s.
    assert!((t - 0.25).abs() < 1e-9, "braking time {t}");
    let stop = problem.stopping_state(&from, &state);
    let end = problem.braking_state(&from, &state, 2.0 * t);
    for i in 0..problem.dim() {
        assert!((end.get(i) - stop.get(i)).abs() < 1e-12, "entry {i}");
    }
    // Joint 4 at 0.8 rad/s after 0.02 s: 0.8·0.02 − 20·0.02²/2 = 0.012 rad on.
    let mid = problem.braking_state(&from, &state, 0.02);
    assert!((mid.q[3] - (state.q[3] + 0.012)).abs() < 1e-12);
}

/// Under acceleration limits the threshold stays min(margin, clearance(Θ_k)), and the start S
/// brakes the cart keeping its curvature, as the stopping state assumes. The threshold used
/// to be lowered to what braking from S keeps, and it then slipped below the margin tick by
/// tick (braking from S is tested at other instants than braking from the state before);
/// and S clamped each wheel on its own, so a turning cart pivoted round its slower wheel, off
/// the path the rule had tested. This PSO came within 9.7 mm of the pillar with only the
/// threshold kept, 47.6 mm with only the braking changed, 50.0 mm with both.
#[test]
fn the_threshold_does_not_slip_below_the_margin_under_acceleration_limits() {
    let constrained = pillar_at_the_default_limits();
    let mut pso = small_pso(1);
    let (error, kept) = pillar_run(&constrained, &constrained, &mut pso);
    println!("settled error {error:.4} m, min clearance {kept:.4} m (margin {MARGIN})");
    assert!(kept >= MARGIN - 1e-3, "came within {kept} m");
}
