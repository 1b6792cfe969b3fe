//! Acceleration limits in every solver: a property test over 10⁵ random ticks (every base
//! kind, random limits, random previous velocities, random obstacles and targets, some inside
//! them), a step target 0.5 m away tracked with the limits on, and bad input.

mod common;

use baornn_core::prelude::*;
use baornn_core::{ClearanceConstraint, FeasibleSet};
use common::*;
use mm_kinematics::collision::iiwa14_collision_model;
use mm_kinematics::{Base, BaseCommand, BodyVelocity, CartPose, WheelSpeeds};
use nalgebra::Vector3;
use rand::RngExt;

/// Ticks per solver: three solvers, 10⁵ ticks in all.
const TICKS_PER_SOLVER: usize = 33_334;
/// Tolerance on a velocity change, rad/s (rounding of (θ_{k+1} − θ_k)/Ts and of the base
/// integration).
const TOL: f64 = 1e-9;

/// The base command as numbers: wheel speeds of a cart, mecanum wheel speeds of an omni base
/// that has them, the body velocity otherwise (what `wheel` bounds).
fn limited_values(base: &Base, command: BaseCommand) -> Vec<f64> {
    match (base, command) {
        (Base::Fixed, _) => vec![],
        (Base::DiffDrive(_), BaseCommand::Wheels(w)) => vec![w.left, w.right],
        (Base::DiffDrive(_), BaseCommand::None) => vec![0.0, 0.0],
        (Base::Omni(o), c) => {
            let v = match c {
                BaseCommand::Body(v) => v,
                _ => BodyVelocity::default(),
            };
            match o.mecanum {
                Some(w) => w.wheel_speeds(v).to_vec(),
                None => vec![v.vx, v.vy, v.omega],
            }
        }
        (Base::Rail(_), BaseCommand::Rail(v)) => vec![v],
        (Base::Rail(_), BaseCommand::None) => vec![0.0],
        (b, c) => panic!("{c:?} for a {} base", b.kind()),
    }
}

/// Largest velocity towards a limit `d` away from which a joint can still stop at `a`
/// (u² ≤ 2a·d): what the braking rule leaves behind, checked independently of the crate.
fn viable_speed(a: f64, d: f64) -> f64 {
    (2.0 * a * d.max(0.0)).sqrt()
}

/// A random previous motion: viable at `from` (joints within v_max and able to stop, base
/// within its speed limits) unless `wild`, which may be anything up to three times the limits.
fn random_motion(
    rng: &mut Rng,
    problem: &TrackingProblem<7>,
    limits: &AccelerationLimits<7>,
    from: &RobotState<7>,
    wild: bool,
) -> Motion<7> {
    let robot = problem.robot();
    let mut joints = [0.0; 7];
    for (j, joint) in robot.arm().joints().iter().enumerate() {
        let v_max = if problem.joint_velocity_limits() {
            joint.max_velocity
        } else {
            2.0
        };
        let scale = if wild { 3.0 } else { 1.0 };
        let mut u = rng.random_range(-v_max * scale..=v_max * scale);
        let a = limits.joint[j];
        if !wild && a.is_finite() {
            u = u.clamp(
                -viable_speed(a, from.q[j] - joint.lower),
                viable_speed(a, joint.upper - from.q[j]),
            );
        }
        joints[j] = u;
    }
    let scale = if wild { 3.0 } else { 1.0 };
    let base = match robot.base() {
        Base::Fixed => BaseCommand::None,
        Base::DiffDrive(cart) => {
            let m = cart.max_wheel_speed * scale;
            BaseCommand::Wheels(WheelSpeeds {
                left: rng.random_range(-m..=m),
                right: rng.random_range(-m..=m),
            })
        }
        Base::Omni(o) => {
            let [mx, my, mw] = o.max_velocity.map(|m| m * scale);
            let v = BodyVelocity {
                vx: rng.random_range(-mx..=mx),
                vy: rng.random_range(-my..=my),
                omega: rng.random_range(-mw..=mw),
            };
            BaseCommand::Body(if wild { v } else { o.limit(v) })
        }
        Base::Rail(r) => {
            let m = r.max_speed * scale;
            BaseCommand::Rail(rng.random_range(-m..=m))
        }
    };
    if rng.random_bool(0.05) {
        return Motion::REST;
    }
    Motion::new(joints, base)
}

/// Random ticks: every returned state is feasible, keeps the clearance rule and, from a
/// viable previous velocity, changes no joint velocity by more than a_max·Ts and no wheel
/// speed by more than α_max·Ts, and leaves a viable velocity behind. From a wild one the
/// hard limits still hold and a joint exceeds a_max·Ts only to reach its hard range's end.
fn run_property<S: TrackingSolver<7>>(make: impl Fn(u64) -> S, seed: u64, label: &str) {
    let mut rng = rng(seed);
    let robots = robots_of_every_base();
    let mut solver = make(seed);
    let mut free = make(seed);
    let (mut moved, mut cannot_stop, mut broke_free, mut at_limit) = (0, 0, 0, 0);
    for k in 0..TICKS_PER_SOLVER {
        let robot = robots[k % robots.len()].clone();
        let ts = [0.01, 0.001, 0.05][rng.random_range(0..3)];
        let vlim = rng.random_bool(0.5);
        let mut joint = [0.0; 7];
        for a in &mut joint {
            *a = if rng.random_bool(0.1) {
                f64::INFINITY
            } else {
                rng.random_range(0.2..20.0)
            };
        }
        let limits = AccelerationLimits::new(joint, rng.random_range(0.5..50.0)).unwrap();
        let plain = TrackingProblem::new(robot, ts)
            .unwrap()
            .with_joint_velocity_limits(vlim);
        let mut from = random_state(&mut rng, plain.robot());
        // Some joints at or near a position limit, where braking matters.
        for (q, j) in from.q.iter_mut().zip(plain.robot().arm().joints()) {
            if rng.random_bool(0.1) {
                *q = if rng.random_bool(0.5) {
                    j.lower
                } else {
                    j.upper - rng.random_range(0.0..1e-3)
                };
            }
        }
        let wild = rng.random_bool(0.1);
        let previous = random_motion(&mut rng, &plain, &limits, &from, wild);
        let constrained = rng.random_bool(0.5);
        let (problem, target) = {
            let accel = plain.clone().with_acceleration_limits(limits).unwrap();
            if constrained {
                let (obstacles, inside) = random_obstacles(&mut rng, accel.robot(), &from);
                let margin = rng.random_range(0.0..0.1);
                let c =
                    ClearanceConstraint::new(iiwa14_collision_model(), obstacles, margin).unwrap();
                let target = if rng.random_bool(0.3) {
                    inside[rng.random_range(0..inside.len())]
                } else {
                    random_target(&mut rng, &from.cart)
                };
                (accel.with_clearance(c).unwrap(), target)
            } else {
                let target = random_target(&mut rng, &from.cart);
                (accel, target)
            }
        };
        let context = format!("{label} tick {k} (ts {ts}, vlim {vlim}, wild {wild})");
        let set = FeasibleSet::with_velocity(&problem, &from, &previous);
        let start = *set.start().0;
        let threshold = set.clearance_threshold();

        let out = solver
            .tick_from(&problem, &from, &previous, &target.into())
            .unwrap();
        assert_feasible(&problem, &from, &out, &context);
        if out.state != from {
            moved += 1;
        }
        // Valued where it stops: never worse than the start by that measure.
        let stop_value =
            |s: &RobotState<7>| problem.position_error(&target, &problem.stopping_state(&from, s));
        assert!(
            stop_value(&out.state) <= stop_value(&start) + 1e-12,
            "{context}: worse than the tick's start"
        );

        // Joints: acceleration, and a velocity the next tick can brake from.
        for (j, joint) in problem.robot().arm().joints().iter().enumerate() {
            let a = limits.joint[j];
            let u = (out.state.q[j] - from.q[j]) / ts;
            let p = previous.joint_velocities[j];
            let change = (u - p).abs();
            let within = change <= a * ts + TOL;
            if a.is_finite() {
                let (up, down) = (
                    viable_speed(a, joint.upper - out.state.q[j]),
                    viable_speed(a, out.state.q[j] - joint.lower),
                );
                assert!(
                    u <= up + 1e-7 && u >= -down - 1e-7,
                    "{context}: joint {j} left at {u} rad/s, cannot stop ({down}, {up})"
                );
            }
            if !wild {
                assert!(
                    within,
                    "{context}: joint {j} velocity changed by {change} > {}",
                    a * ts
                );
            } else if !within {
                // Only to the nearest end of the hard range: as far as allowed towards p.
                let v_max = if vlim {
                    joint.max_velocity
                } else {
                    f64::INFINITY
                };
                let (lo, hi) = (set.joint_lower()[j], set.joint_upper()[j]);
                assert!(
                    (hi - lo).abs() <= 1e-12 * (1.0 + hi.abs()),
                    "{context}: joint {j} broke its acceleration limit in a wide box"
                );
                assert!(u.abs() <= v_max * (1.0 + 1e-12));
            }
            if (change - a * ts).abs() <= 1e-9 * (1.0 + a * ts) {
                at_limit += 1;
            }
        }
        // Base: wheel (or body) speed changes.
        let base = problem.robot().base();
        let before = limited_values(base, previous.base_command);
        let after = limited_values(base, out.base_command);
        let within_speed = match base {
            Base::Omni(o) => match previous.base_command {
                BaseCommand::Body(v) => o.within_limits(v, 1e-12),
                _ => true,
            },
            Base::Rail(r) => match previous.base_command {
                BaseCommand::Rail(v) => v.abs() <= r.max_speed * (1.0 + 1e-12),
                _ => true,
            },
            _ => true,
        };
        if !wild && within_speed {
            for (i, (b, a)) in before.iter().zip(&after).enumerate() {
                let change = (a - b).abs();
                assert!(
                    change <= limits.wheel * ts * (1.0 + 1e-9) + TOL,
                    "{context}: base entry {i} changed by {change} > {}",
                    limits.wheel * ts
                );
            }
        }

        // Clearance: never below min(margin, clearance(Θ_k)), unless the tick brakes as hard
        // as it may (the start S, which is not tested).
        if let Some(threshold) = threshold {
            let now = clearance_of(&problem, &from);
            let c = problem.clearance().unwrap();
            if clearance_of(&problem, &start) < c.margin().min(now) {
                cannot_stop += 1;
            }
            let after = clearance_of(&problem, &out.state);
            assert!(
                after >= threshold - 1e-12 || out.state == start,
                "{context}: clearance {after} below the threshold {threshold}"
            );
            assert_eq!(threshold, c.margin().min(now), "{context}");
        }

        // The same tick without the limits changes some velocity by more.
        let unlimited = free.tick(&plain, &from, &target.into()).unwrap();
        let jumps = (0..7).any(|j| {
            let u = (unlimited.state.q[j] - from.q[j]) / ts;
            (u - previous.joint_velocities[j]).abs() > limits.joint[j] * ts + TOL
        });
        if jumps {
            broke_free += 1;
        }
    }
    println!(
        "{label}: {TICKS_PER_SOLVER} ticks, moved on {moved}, a joint at its acceleration \
         bound {at_limit} times, the robot could not stop in one tick on {cannot_stop} \
         constrained ticks, the unlimited solver broke a joint limit on {broke_free}"
    );
    assert!(
        moved * 2 > TICKS_PER_SOLVER,
        "{label}: moved on only {moved}"
    );
    assert!(
        broke_free * 4 > TICKS_PER_SOLVER,
        "{label}: the unlimited solver broke the limits on only {broke_free} ticks"
    );
    assert!(at_limit > TICKS_PER_SOLVER, "{label}: limits rarely active");
}

#[test]
fn baornn_keeps_the_acceleration_limits_over_random_ticks() {
    run_property(small_baornn, 21, "baornn");
}

#[test]
fn pso_keeps_the_acceleration_limits_over_random_ticks() {
    run_property(small_pso, 22, "pso");
}

#[test]
fn dls_keeps_the_acceleration_limits_over_random_ticks() {
    run_property(small_dls, 23, "dls");
}

/// A target that stays put.
struct Step(Vector3<f64>);

impl Trajectory for Step {
    fn position(&self, _t: f64) -> Vector3<f64> {
        self.0
    }
}

/// A step target 0.5 m from the start tip, tracked from rest with a_max = 2 rad/s² and
/// α_max = 5 rad/s² on a cart, a fixed base and a mecanum base: every tick within the
/// limits, and the arm gets there (settled mean error over the last second under 1 cm;
/// DLS with 4 iterations on the cart is the loosest at about 6 mm). Without the limits the
/// same run jumps.
#[test]
fn a_step_target_is_reached_within_the_acceleration_limits() {
    let (a, alpha, ts) = (2.0, 5.0, 0.01);
    let limits = AccelerationLimits::uniform(a, alpha).unwrap();
    for robot in [
        iiwa14::<7>(),
        robots_of_every_base()[3].clone(),
        robots_of_every_base()[5].clone(),
    ] {
        let plain = TrackingProblem::new(robot, ts).unwrap();
        let problem = plain.clone().with_acceleration_limits(limits).unwrap();
        let start = problem.robot().home();
        let tip = problem.robot().forward(&start);
        // Sideways for a moving base, forward and down for the fixed one (whose upright arm
        // cannot reach sideways at that height).
        let step = if problem.robot().base().moves() {
            Vector3::new(0.3, -0.4, 0.0)
        } else {
            Vector3::new(0.3, 0.0, -0.4)
        };
        let target = tip + step;
        assert!(((target - tip).norm() - 0.5).abs() < 1e-12);
        let kind = problem.robot().base().kind();
        for name in ["baornn", "pso", "dls"] {
            let make = || -> Box<dyn TrackingSolver<7>> {
                match name {
                    "baornn" => Box::new(
                        Baornn::<7>::new(
                            BaornnParams {
                                iterations: 8,
                                ..BaornnParams::default()
                            },
                            3,
                        )
                        .unwrap(),
                    ),
                    "pso" => Box::new(small_pso(3)),
                    _ => Box::new(
                        Dls::<7>::new(DlsParams {
                            iterations: 4,
                            ..DlsParams::default()
                        })
                        .unwrap(),
                    ),
                }
            };
            let options = TrackingOptions {
                duration: 6.0,
                settle_time: 5.0,
            };
            let run = |problem: &TrackingProblem<7>| {
                let mut previous = Motion::<7>::REST;
                let (mut worst_joint, mut worst_wheel) = (0.0f64, 0.0f64);
                let summary = track(
                    problem,
                    make().as_mut(),
                    &Step(target),
                    &start,
                    &options,
                    |r| {
                        for j in 0..7 {
                            let change =
                                (r.joint_velocities[j] - previous.joint_velocities[j]).abs() / ts;
                            worst_joint = worst_joint.max(change);
                        }
                        let base = problem.robot().base();
                        let before = limited_values(base, previous.base_command);
                        for (b, x) in before.iter().zip(limited_values(base, r.base_command)) {
                            worst_wheel = worst_wheel.max((x - b).abs() / ts);
                        }
                        previous = Motion::new(r.joint_velocities, r.base_command);
                    },
                )
                .unwrap();
                (summary, worst_joint, worst_wheel)
            };
            let (summary, worst_joint, worst_wheel) = run(&problem);
            let error = summary.metrics.settled.mean_position_error;
            println!(
                "{kind} {name}: settled error {error:.2e} m, largest joint acceleration \
                 {worst_joint:.4} rad/s² (limit {a}), wheel {worst_wheel:.4} (limit {alpha})"
            );
            assert!(
                worst_joint <= a * (1.0 + 1e-6),
                "{kind} {name}: {worst_joint}"
            );
            assert!(
                worst_wheel <= alpha * (1.0 + 1e-6),
                "{kind} {name}: {worst_wheel}"
            );
            assert!(
                error < 1e-2,
                "{kind} {name}: settled {error} m from the target"
            );
            let (free_summary, free_joint, _) = run(&plain);
            println!(
                "  without the limits: settled {:.2e} m",
                free_summary.metrics.settled.mean_position_error
            );
            assert!(
                free_joint > 2.0 * a,
                "{kind} {name}: the unlimited run accelerates at only {free_joint}"
            );
        }
    }
}

/// Bad limits and bad velocities are typed errors, and a failed tick changes nothing.
#[test]
fn bad_limits_and_velocities_are_typed_errors() {
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01).unwrap();
    for (limits, name) in [
        (
            AccelerationLimits {
                joint: [-1.0; 7],
                wheel: 1.0,
            },
            "joint_acceleration",
        ),
        (
            AccelerationLimits {
                joint: [1.0; 7],
                wheel: f64::NAN,
            },
            "wheel_acceleration",
        ),
    ] {
        assert_eq!(
            problem.clone().with_acceleration_limits(limits),
            Err(CoreError::InvalidParameter { name })
        );
    }
    let problem = problem
        .with_acceleration_limits(AccelerationLimits::uniform(2.0, 5.0).unwrap())
        .unwrap();
    let start = problem.robot().home();
    let target = Target::from(problem.robot().forward(&start) + Vector3::new(0.1, 0.0, 0.0));
    let mut nan = Motion::<7>::REST;
    nan.joint_velocities[2] = f64::NAN;
    let omni = Motion::<7>::new([0.0; 7], BaseCommand::Body(BodyVelocity::default()));
    let inf_wheel = Motion::<7>::new(
        [0.0; 7],
        BaseCommand::Wheels(WheelSpeeds {
            left: f64::INFINITY,
            right: 0.0,
        }),
    );
    let mut solver = small_baornn(5);
    let fresh = solver.clone();
    for (bad, name) in [
        (nan, "joint_velocity"),
        (omni, "base_velocity"),
        (inf_wheel, "base_velocity"),
    ] {
        assert_eq!(
            solver.tick_from(&problem, &start, &bad, &target),
            Err(CoreError::InvalidParameter { name })
        );
        let mut dls = small_dls(0);
        assert_eq!(
            dls.tick_from(&problem, &start, &bad, &target),
            Err(CoreError::InvalidParameter { name })
        );
        assert_eq!(
            small_pso(1).tick_from(&problem, &start, &bad, &target),
            Err(CoreError::InvalidParameter { name })
        );
        assert_eq!(
            track_from(
                &problem,
                &mut solver,
                &Step(target.position),
                &start,
                &bad,
                &TrackingOptions::default(),
                |_| {}
            )
            .map(|s| s.ticks),
            Err(CoreError::InvalidParameter { name })
        );
    }
    // The random stream is untouched: the next tick is the fresh solver's.
    let mut fresh = fresh;
    assert_eq!(
        solver.tick(&problem, &start, &target),
        fresh.tick(&problem, &start, &target)
    );
}

/// From rest with the limits on, the first tick moves each joint by at most a·Ts²: the box
/// shrinks around the previous velocity, and a moving joint keeps moving.
#[test]
fn the_tick_box_is_built_around_the_previous_velocity() {
    let (a, ts) = (3.0, 0.01);
    let problem = TrackingProblem::new(iiwa14::<7>(), ts)
        .unwrap()
        .with_acceleration_limits(AccelerationLimits::uniform(a, 4.0).unwrap())
        .unwrap();
    let from = problem.robot().home();
    let rest = FeasibleSet::new(&problem, &from);
    for j in 0..7 {
        assert!((rest.joint_upper()[j] - from.q[j] - a * ts * ts).abs() < 1e-15);
        assert!((from.q[j] - rest.joint_lower()[j] - a * ts * ts).abs() < 1e-15);
    }
    assert_eq!(rest.start().0, &from);
    let mut moving = Motion::<7>::REST;
    moving.joint_velocities[1] = 0.5;
    moving.base_command = BaseCommand::Wheels(WheelSpeeds {
        left: 2.0,
        right: 1.0,
    });
    let set = FeasibleSet::with_velocity(&problem, &from, &moving);
    let (start, command) = set.start();
    // The start brakes as hard as allowed: 0.5 − a·Ts; the faster wheel 2 − 0.04, the other
    // in proportion, 1 − 0.02, so that the cart keeps its curvature.
    assert!(((start.q[1] - from.q[1]) / ts - (0.5 - a * ts)).abs() < 1e-12);
    let w = command.wheel_speeds().unwrap();
    assert!(
        (w.left - (2.0 - 4.0 * ts)).abs() < 1e-12 && (w.right - (1.0 - 2.0 * ts)).abs() < 1e-12,
        "{w:?}"
    );
    let cart = match problem.robot().base() {
        Base::DiffDrive(c) => *c,
        _ => unreachable!(),
    };
    let expected = cart.integrate(from.cart, w, ts);
    assert!(
        (start.cart.x - expected.x).abs() < 1e-12 && (start.cart.psi - expected.psi).abs() < 1e-12
    );
}

/// Issue 21's stall: DLS with a_max = 10 rad/s² and α_max = 20 rad/s² on the paper circle.
/// Scaling the whole step into the acceleration box let the joint with the least room (one
/// braking towards its limit) shrink every joint's step; with saturation in the null space
/// the settled mean error stays within 5 mm (11.9 mm before, 2.8 mm after).
#[test]
fn dls_tracks_the_circle_under_acceleration_limits() {
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_acceleration_limits(AccelerationLimits::uniform(10.0, 20.0).unwrap())
        .unwrap();
    let mut dls = Dls::<7>::new(DlsParams::default()).unwrap();
    let settled = settled_mean_error(&problem, &mut dls, &Circle::paper());
    assert!(settled <= 5e-3, "settled mean {settled} m");
}

/// At rest with the elbow almost stretched (joint 4 at −0.006 rad) and the target 47 mm
/// behind the tip, under 30 rad/s² limits: the saturated step puts every variable on a bound
/// of the narrow box, and its stopping state is worse than standing still. DLS used to return
/// Θ_k there, tick after tick, while the rectangle's target ran away (0.8 m); the free step,
/// halved as needed, moves it (see `PLAIN_BACKOFFS`).
#[test]
fn dls_leaves_rest_next_to_a_singularity_under_acceleration_limits() {
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_acceleration_limits(AccelerationLimits::uniform(30.0, 30.0).unwrap())
        .unwrap();
    let mut state = problem.robot().home();
    state.cart = CartPose {
        x: 0.656,
        y: -0.133,
        psi: -0.49,
    };
    state.q[..7].copy_from_slice(&[1.117, 1.315, 0.121, -0.006, 0.161, -0.029, 0.0]);
    let target = Target::position(Vector3::new(1.3504, 0.4, 1.0));
    let before = (target.position - problem.robot().forward(&state)).norm();
    let mut dls = Dls::<7>::new(DlsParams::default()).unwrap();
    let out = dls.tick(&problem, &state, &target).unwrap();
    let after = (target.position - problem.robot().forward(&out.state)).norm();
    println!("error {:.2} mm -> {:.2} mm", before * 1e3, after * 1e3);
    assert!(after < before - 1e-5, "{before} -> {after}");
    // The fallback's tries count against the evaluation budget like every step: with room
    // for one iteration (the start, a step and its value) it tries none.
    let mut tight = Dls::<7>::new(DlsParams {
        budget: TickBudget {
            max_evaluations: Some(3),
            max_duration: None,
        },
        ..DlsParams::default()
    })
    .unwrap();
    let out = tight.tick(&problem, &state, &target).unwrap();
    assert!(out.evaluations <= 3, "{} evaluations", out.evaluations);
}

/// BAORNN under the default limits (as the Python settings build them: joint velocity
/// limits on, `AccelerationLimits::default_for` capped at the iiwa14's drives) on the paper
/// rectangle. The tick's start S
/// brakes; the search starts from the better of S and the coasting state
/// ([`FeasibleSet::coast`]). Measured: settled mean 10.2 mm from the coast, 16.0 mm from S
/// alone (seed 0).
#[test]
fn baornn_searches_from_the_coasting_state_under_acceleration_limits() {
    let problem = iiwa14_at_the_default_limits();
    let mut baornn = Baornn::<7>::new(BaornnParams::default(), 0).unwrap();
    let settled = settled_mean_error(&problem, &mut baornn, &Rectangle::paper());
    assert!(settled <= 13e-3, "settled mean {settled} m");
}

/// The coasting state is Θ_k moved on at the starting velocity when that is inside the tick's
/// box, and the start itself without acceleration limits.
#[test]
fn the_coasting_state_moves_on_at_the_starting_velocity() {
    let robot = iiwa14::<7>();
    let from = robot.home();
    let plain = TrackingProblem::new(robot, 0.01).unwrap();
    let set = FeasibleSet::new(&plain, &from);
    assert_eq!(&set.coast().0, set.start().0);
    let limited = plain
        .clone()
        .with_acceleration_limits(AccelerationLimits::uniform(40.0, 40.0).unwrap())
        .unwrap();
    let u = [0.1, -0.2, 0.05, 0.3, -0.1, 0.2, 0.0];
    let wheels = WheelSpeeds {
        left: 1.0,
        right: 0.5,
    };
    let motion = Motion::new(u, BaseCommand::Wheels(wheels));
    let set = FeasibleSet::with_velocity(&limited, &from, &motion);
    let (coast, command) = set.coast();
    for (j, uj) in u.iter().enumerate() {
        assert!(
            (coast.q[j] - (from.q[j] + uj * 0.01)).abs() < 1e-12,
            "joint {j}"
        );
    }
    let expected = limited
        .robot()
        .base()
        .integrate(from.cart, [1.0, 0.5, 0.0], 0.01)
        .0;
    // The base goes through the projection, which recovers the wheel speeds from the pose
    // (to about 1e-7 of them here).
    assert!((coast.cart.x - expected.x).abs() < 1e-9);
    assert!((coast.cart.psi - expected.psi).abs() < 1e-9);
    let BaseCommand::Wheels(w) = command else {
        panic!("{command:?}")
    };
    assert!((w.left - wheels.left).abs() < 1e-6 && (w.right - wheels.right).abs() < 1e-6);
    // S brakes from the same motion, so it is not the coasting state.
    assert_ne!(set.start().0, &coast);
}

/// PSO under the default limits on the paper circle (`track` gives each target its velocity,
/// as the Python controller estimates it from the last target). Its candidates are valued
/// where they would come back to following the target (`TrackingProblem::following_state`):
/// settled mean 0.76 mm (seed 0). Valued where they would stop, a search lags a moving
/// target by its braking distance: 10.3 mm.
#[test]
fn pso_follows_a_moving_target_under_acceleration_limits() {
    let problem = iiwa14_at_the_default_limits();
    let mut pso = Pso::<7, 128>::new(PsoParams::default(), 0).unwrap();
    let settled = settled_mean_error(&problem, &mut pso, &Circle::paper());
    assert!(settled <= 3e-3, "settled mean {settled} m");
}

/// DLS under the default limits on the paper paths measures its error where a candidate
/// would come back to following the target (`TickContext::following_state`): settled mean
/// 0.25, 0.76 and 0.34 mm on the circle, rectangle and rhodonea, and no settled tick where a
/// joint's acceleration flips by 1.9·a_max or more. Measured where it would stop it lagged
/// a moving target (0.33 and 1.42 mm on the circle and the rectangle); with the columns
/// scaled as the stopping state moves it chattered (733 and 956 ticks with a flip on the
/// rectangle and the rhodonea); with them scaled as the following state moves it overshot
/// the rectangle's corners (1.18 mm).
#[test]
fn dls_follows_a_moving_target_under_acceleration_limits() {
    let problem = iiwa14_at_the_default_limits();
    let limits = *problem.acceleration_limits().unwrap();
    let ts = problem.ts();
    let mut dls = Dls::<7>::new(DlsParams::default()).unwrap();
    let paths: [(&str, &dyn Trajectory); 3] = [
        ("circle", &Circle::paper()),
        ("rectangle", &Rectangle::paper()),
        ("rhodonea", &Rhodonea::paper()),
    ];
    for (name, path) in paths {
        // Per joint: the last tick's velocity and acceleration.
        let (mut previous, mut motion, mut flips) = (problem.robot().home(), [(0.0, 0.0); 7], 0);
        let summary = track(
            &problem,
            &mut dls,
            path,
            &problem.robot().home(),
            &TrackingOptions::default(),
            |record| {
                let mut flipped = false;
                for (j, (v, a)) in motion.iter_mut().enumerate() {
                    let u = (record.state.q[j] - previous.q[j]) / ts;
                    let acceleration = (u - *v) / ts;
                    flipped |= (acceleration - *a).abs() >= 1.9 * limits.joint[j];
                    (*v, *a) = (u, acceleration);
                }
                if flipped && record.t >= 2.0 {
                    flips += 1;
                }
                previous = record.state;
            },
        )
        .unwrap();
        let settled = summary.metrics.settled.mean_position_error;
        println!(
            "{name}: settled mean {:.3} mm, {flips} flips",
            settled * 1e3
        );
        assert!(settled <= 1e-3, "{name}: settled mean {settled} m");
        assert!(
            flips <= 5,
            "{name}: {flips} settled ticks with an acceleration flip"
        );
    }
}

/// The following state: the stopping state for a target at rest, the state itself for a
/// robot already moving at the following velocity, and in between the stopping state of the
/// velocity relative to it.
#[test]
fn the_following_state_is_the_stopping_state_relative_to_the_target() {
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_acceleration_limits(AccelerationLimits::uniform(20.0, 20.0).unwrap())
        .unwrap();
    // Away from the upright home pose, where the arm is singular.
    let mut from = problem.robot().home();
    from.q[..7].copy_from_slice(&[0.3, 0.5, 0.2, -1.2, 0.1, 0.8, 0.0]);
    assert!(problem
        .following_velocity(&from, &Vector3::zeros())
        .is_none());
    let v = Vector3::new(0.1, -0.05, 0.02);
    let following = problem.following_velocity(&from, &v).unwrap();
    // It follows: J·u is the target's velocity (to the solve's damping).
    let mut moved = from;
    for (q, u) in moved.q.iter_mut().zip(following.0) {
        *q += u * 1e-4;
    }
    moved.cart = problem
        .robot()
        .base()
        .integrate(from.cart, following.1, 1e-4)
        .0;
    let tip_speed = (problem.robot().forward(&moved) - problem.robot().forward(&from)) / 1e-4;
    assert!((tip_speed - v).norm() < 1e-4 * v.norm(), "{tip_speed:?}");
    let mut state = from;
    for (q, u) in state.q.iter_mut().zip(following.0) {
        *q += u * 0.01;
    }
    state.cart = problem
        .robot()
        .base()
        .integrate(from.cart, following.1, 0.01)
        .0;
    let ahead = problem.following_state(&from, &state, &following);
    for i in 0..problem.dim() {
        assert!((ahead.get(i) - state.get(i)).abs() < 1e-12, "entry {i}");
    }
    // Relative to standing still it is the stopping state, on every base kind (a mecanum
    // base's limit bounds its wheel speeds, not its body velocity).
    let at_rest = ([0.0; 7], [0.0; 3]);
    let mut rng = rng(11);
    for robot in robots_of_every_base() {
        let problem = TrackingProblem::new(robot, 0.01)
            .unwrap()
            .with_acceleration_limits(AccelerationLimits::uniform(20.0, 20.0).unwrap())
            .unwrap();
        let from = random_state(&mut rng, problem.robot());
        let mut state = from;
        for (q, u) in state
            .q
            .iter_mut()
            .zip([0.5, -0.3, 0.0, 0.8, -0.1, 0.2, 0.05])
        {
            *q = (*q + u * 0.01).clamp(-2.0, 2.0);
        }
        if problem.robot().base().moves() {
            state.cart = problem
                .robot()
                .base()
                .integrate(from.cart, [0.3, 0.2, 0.4], 0.01)
                .0;
        }
        let stop = problem.stopping_state(&from, &state);
        let relative = problem.following_state(&from, &state, &at_rest);
        for i in 0..problem.dim() {
            assert!(
                (relative.get(i) - stop.get(i)).abs() < 1e-12,
                "{} entry {i}",
                problem.robot().base().kind()
            );
        }
    }
}
