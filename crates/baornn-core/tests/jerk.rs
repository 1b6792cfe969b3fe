//! Joint jerk limits in every solver: a property test over random ticks (every base kind,
//! random acceleration and jerk limits, random previous velocities and accelerations, some of
//! them not viable, joints at their limits, obstacles), the limits off leaving every result
//! unchanged, a tracked circle that stops flipping its accelerations, and bad input.

mod common;

use baornn_core::prelude::*;
use baornn_core::{ClearanceConstraint, FeasibleSet, JerkLimits};
use common::*;
use mm_kinematics::collision::iiwa14_collision_model;
use mm_kinematics::{Base, BaseCommand, BodyVelocity, WheelSpeeds};
use rand::RngExt;

/// Ticks per solver.
const TICKS_PER_SOLVER: usize = 6_000;
/// Tolerance on a velocity, rad/s (rounding of (θ_{k+1} − θ_k)/Ts).
const TOL: f64 = 1e-9;

/// The braking condition of `baornn_core::motion`, written out again: the largest speed
/// towards a limit `d` away after which the joint still stops before it at `a`.
fn braking(a: f64, d: f64, ts: f64) -> f64 {
    let at = a * ts;
    -at + (at * at + 2.0 * a * d.max(0.0)).sqrt()
}

/// One random tick's problem and previous motion.
struct Case {
    problem: TrackingProblem<7>,
    limits: AccelerationLimits<7>,
    jerk: [f64; 7],
    from: RobotState<7>,
    previous: Motion<7>,
    target: nalgebra::Vector3<f64>,
    wild: bool,
}

fn random_case(rng: &mut Rng, k: usize) -> Case {
    let robots = robots_of_every_base();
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
    // j·Ts from a hundredth of a_max to twice it: a full flip in 1 to 200 ticks.
    let mut jerk = [0.0; 7];
    for (j, &a) in jerk.iter_mut().zip(&joint) {
        let scale = if a.is_finite() { a } else { 5.0 };
        *j = if rng.random_bool(0.1) {
            f64::INFINITY
        } else {
            scale * rng.random_range(0.01..2.0) / ts
        };
    }
    let plain = TrackingProblem::new(robot, ts)
        .unwrap()
        .with_joint_velocity_limits(vlim);
    let mut from = random_state(rng, plain.robot());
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
    let scale = if wild { 3.0 } else { 1.0 };
    let mut velocities = [0.0; 7];
    let mut accelerations = [0.0; 7];
    for (j, joint) in plain.robot().arm().joints().iter().enumerate() {
        let v_max = if vlim { joint.max_velocity } else { 2.0 };
        let mut u = rng.random_range(-v_max * scale..=v_max * scale);
        let a = limits.joint[j];
        if !wild && a.is_finite() {
            let viable = |d: f64| (2.0 * a * d.max(0.0)).sqrt();
            u = u.clamp(
                -viable(from.q[j] - joint.lower),
                viable(joint.upper - from.q[j]),
            );
        }
        velocities[j] = u;
        let a = if a.is_finite() { a } else { 5.0 };
        accelerations[j] = rng.random_range(-a * scale..=a * scale);
    }
    let base = match plain.robot().base() {
        Base::Fixed => BaseCommand::None,
        Base::DiffDrive(cart) => {
            let m = cart.max_wheel_speed;
            BaseCommand::Wheels(WheelSpeeds {
                left: rng.random_range(-m..=m),
                right: rng.random_range(-m..=m),
            })
        }
        Base::Omni(o) => {
            let [mx, my, mw] = o.max_velocity;
            BaseCommand::Body(o.limit(BodyVelocity {
                vx: rng.random_range(-mx..=mx),
                vy: rng.random_range(-my..=my),
                omega: rng.random_range(-mw..=mw),
            }))
        }
        Base::Rail(r) => {
            let m = r.max_speed;
            BaseCommand::Rail(rng.random_range(-m..=m))
        }
    };
    let previous = Motion::new(velocities, base).with_joint_accelerations(accelerations);
    let accel = plain.with_acceleration_limits(limits).unwrap();
    let problem = accel
        .with_jerk_limits(JerkLimits::new(jerk).unwrap())
        .unwrap();
    let (problem, target) = if rng.random_bool(0.3) {
        let (obstacles, inside) = random_obstacles(rng, problem.robot(), &from);
        let margin = rng.random_range(0.0..0.1);
        let c = ClearanceConstraint::new(iiwa14_collision_model(), obstacles, margin).unwrap();
        let target = if rng.random_bool(0.3) {
            inside[rng.random_range(0..inside.len())]
        } else {
            random_target(rng, &from.cart)
        };
        (problem.with_clearance(c).unwrap(), target)
    } else {
        let target = random_target(rng, &from.cart);
        (problem, target)
    };
    Case {
        problem,
        limits,
        jerk,
        from,
        previous,
        target,
        wild,
    }
}

/// Random ticks: the hard limits (position, velocity, braking) always hold; the acceleration
/// limit holds from a viable previous velocity; and the acceleration changes by at most j·Ts
/// whenever the hard and acceleration ranges leave room for it, and otherwise by the least
/// amount they allow (the velocity at the end of what they leave nearest the jerk range).
fn run_property<S: TrackingSolver<7>>(make: impl Fn(u64) -> S, seed: u64, label: &str) {
    let mut rng = rng(seed);
    let mut solver = make(seed);
    let (mut binding, mut gave_way, mut moved) = (0usize, 0usize, 0usize);
    for k in 0..TICKS_PER_SOLVER {
        let case = random_case(&mut rng, k);
        let Case {
            problem,
            limits,
            jerk,
            from,
            previous,
            target,
            wild,
        } = &case;
        let ts = problem.ts();
        let context = format!("{label} tick {k} (ts {ts}, wild {wild})");
        let out = solver
            .tick_from(problem, from, previous, &(*target).into())
            .unwrap();
        assert_feasible(problem, from, &out, &context);
        if out.state != *from {
            moved += 1;
        }
        for (j, joint) in problem.robot().arm().joints().iter().enumerate() {
            let a = limits.joint[j];
            let p = previous.joint_velocities[j];
            let u = (out.state.q[j] - from.q[j]) / ts;
            let v_max = if problem.joint_velocity_limits() {
                joint.max_velocity
            } else {
                f64::INFINITY
            };
            // The hard range, the acceleration range and the jerk range of the joint.
            // Braking implies the position limits; without it they bound the range here.
            let hard = if a.is_finite() {
                (
                    (-v_max).max(-braking(a, from.q[j] - joint.lower, ts)),
                    v_max.min(braking(a, joint.upper - from.q[j], ts)),
                )
            } else {
                (
                    (-v_max).max((joint.lower - from.q[j]) / ts),
                    v_max.min((joint.upper - from.q[j]) / ts),
                )
            };
            assert!(
                u >= hard.0 - 1e-7 && u <= hard.1 + 1e-7,
                "{context}: joint {j} at {u} rad/s outside its hard range {hard:?}"
            );
            let accel = (p - a * ts, p + a * ts);
            let centre = p + previous.joint_accelerations[j] * ts;
            let reach = jerk[j] * ts * ts;
            let jerk_range = (centre - reach, centre + reach);
            let ha = (hard.0.max(accel.0), hard.1.min(accel.1));
            if !wild {
                assert!(
                    (u - p).abs() <= a * ts + TOL,
                    "{context}: joint {j} velocity changed by {} > {}",
                    (u - p).abs(),
                    a * ts
                );
            }
            if ha.1 - ha.0 < 1e-9 || !jerk[j].is_finite() {
                // The acceleration limit itself gave way (or is about to), or no jerk limit.
                continue;
            }
            let all = (ha.0.max(jerk_range.0), ha.1.min(jerk_range.1));
            if all.1 - all.0 > 1e-9 {
                let change = (u - centre).abs();
                assert!(
                    change <= reach + TOL,
                    "{context}: joint {j}: acceleration changed by {} > j·Ts = {} with room \
                     for it ({all:?}), u {u}, box {:?}",
                    change / ts,
                    jerk[j] * ts,
                    {
                        let set = FeasibleSet::with_velocity(problem, from, previous);
                        let p2 = problem.clone().without_jerk_limits();
                        let set2 = FeasibleSet::with_velocity(&p2, from, previous);
                        (
                            (set.joint_lower()[j] - from.q[j]) / ts,
                            (set.joint_upper()[j] - from.q[j]) / ts,
                            (set2.joint_lower()[j] - from.q[j]) / ts,
                            (set2.joint_upper()[j] - from.q[j]) / ts,
                            from.q[j],
                            joint.lower,
                            joint.upper,
                            hard,
                            accel,
                            jerk_range,
                        )
                    }
                );
                if (change - reach).abs() <= 1e-9 * (1.0 + reach) {
                    binding += 1;
                }
            } else if all.0 > all.1 + 1e-9 {
                // No room: the end of the hard and acceleration ranges nearest the jerk range.
                let nearest = if jerk_range.0 > ha.1 { ha.1 } else { ha.0 };
                assert!(
                    (u - nearest).abs() <= 1e-7,
                    "{context}: joint {j} at {u}, not the nearest end {nearest} of {ha:?} to \
                     {jerk_range:?}"
                );
                gave_way += 1;
            }
        }
        // The box never empties: its bounds are ordered.
        let set = FeasibleSet::with_velocity(problem, from, previous);
        for j in 0..7 {
            assert!(set.joint_lower()[j] <= set.joint_upper()[j], "{context}");
        }
    }
    println!(
        "{label}: {TICKS_PER_SOLVER} ticks, moved on {moved}, a joint at its jerk bound \
         {binding} times, the jerk limit gave way {gave_way} times"
    );
    assert!(
        moved * 2 > TICKS_PER_SOLVER,
        "{label}: moved on only {moved}"
    );
    assert!(
        binding * 2 > TICKS_PER_SOLVER,
        "{label}: jerk limit rarely active"
    );
    assert!(gave_way > 0, "{label}: the jerk limit never gave way");
}

#[test]
fn baornn_keeps_the_jerk_limits_over_random_ticks() {
    run_property(small_baornn, 31, "baornn");
}

#[test]
fn pso_keeps_the_jerk_limits_over_random_ticks() {
    run_property(small_pso, 32, "pso");
}

#[test]
fn dls_keeps_the_jerk_limits_over_random_ticks() {
    run_property(small_dls, 33, "dls");
}

/// Without a jerk limit the previous accelerations play no part, and an unlimited jerk
/// limit changes nothing: the same ticks bit for bit.
#[test]
fn the_jerk_limit_off_changes_nothing() {
    let mut rng = rng(34);
    for k in 0..600 {
        let case = random_case(&mut rng, k);
        let accel = case.problem.clone().without_jerk_limits();
        let unlimited = accel
            .clone()
            .with_jerk_limits(JerkLimits::uniform(f64::INFINITY).unwrap())
            .unwrap();
        let at_rest = Motion::new(case.previous.joint_velocities, case.previous.base_command);
        let target = case.target.into();
        let tick = |problem: &TrackingProblem<7>, motion: &Motion<7>| {
            let (from, seed) = (&case.from, k as u64);
            [
                small_baornn(seed).tick_from(problem, from, motion, &target),
                small_pso(seed).tick_from(problem, from, motion, &target),
                small_dls(0).tick_from(problem, from, motion, &target),
            ]
            .map(Result::unwrap)
        };
        let reference = tick(&accel, &at_rest);
        assert_eq!(reference, tick(&accel, &case.previous), "tick {k}");
        assert_eq!(reference, tick(&unlimited, &case.previous), "tick {k}");
    }
}

/// The paper circle on the iiwa14 at a_max = 2 rad/s² (DLS, 4 s, joint velocity limits on):
/// the accelerations flip by ≥ 1.9·a_max from tick to tick without a jerk limit, never with
/// j = 0.5·a_max/Ts (j·Ts = a_max/2: a full flip of 2·a_max takes 4 ticks), which holds on
/// all but a few ticks where a joint brakes towards its position limit (the hard limit wins).
#[test]
fn a_jerk_limit_stops_the_acceleration_flips() {
    let (a, ts) = (2.0, 0.01);
    let j = 0.25 * 2.0 * a / ts;
    let accel = TrackingProblem::new(iiwa14::<7>(), ts)
        .unwrap()
        .with_acceleration_limits(AccelerationLimits::uniform(a, f64::INFINITY).unwrap())
        .unwrap();
    let jerk = accel
        .clone()
        .with_jerk_limits(JerkLimits::uniform(j).unwrap())
        .unwrap();
    let path = Circle::paper();
    let start = accel.robot().home();
    let options = TrackingOptions {
        duration: 4.0,
        settle_time: 2.0,
    };
    let run = |problem: &TrackingProblem<7>| {
        let mut previous = [0.0; 7];
        let (mut flips, mut over, mut worst) = (0usize, 0usize, 0.0f64);
        let summary = track(problem, &mut small_dls(0), &path, &start, &options, |r| {
            let (mut flipped, mut beyond) = (false, false);
            for (now, before) in r.joint_accelerations.iter().zip(&previous) {
                let change = (now - before).abs();
                worst = worst.max(change);
                flipped |= change >= 1.9 * a;
                beyond |= change > j * ts * (1.0 + 1e-9);
            }
            if beyond {
                over += 1;
            }
            if flipped && r.t >= 2.0 - 1e-9 {
                flips += 1;
            }
            previous = r.joint_accelerations;
        })
        .unwrap();
        (
            summary.metrics.settled.mean_position_error,
            flips,
            over,
            worst,
        )
    };
    let (error, flips, _, _) = run(&accel);
    let (jerk_error, jerk_flips, over, worst) = run(&jerk);
    println!(
        "dls: {flips} flips, settled error {error:.3e} m; jerk-limited: {jerk_flips} flips, \
         settled error {jerk_error:.3e} m, {over} ticks beyond j·Ts (largest change \
         {worst:.4} rad/s² per tick, braking towards a position limit)"
    );
    assert!(flips > 50, "only {flips} flips without the jerk limit");
    assert_eq!(jerk_flips, 0);
    assert!(over <= 8, "{over} ticks beyond the jerk limit");
}

/// A jerk limit needs acceleration limits and positive entries; a non-finite previous
/// acceleration is refused by the tick.
#[test]
fn bad_jerk_limits_are_typed_errors() {
    let plain = TrackingProblem::new(iiwa14::<7>(), 0.01).unwrap();
    let name = "joint_jerk";
    assert_eq!(
        plain
            .clone()
            .with_jerk_limits(JerkLimits::uniform(100.0).unwrap()),
        Err(CoreError::InvalidParameter { name })
    );
    for bad in [0.0, -1.0, f64::NAN] {
        assert_eq!(
            JerkLimits::<7>::uniform(bad),
            Err(CoreError::InvalidParameter { name })
        );
    }
    let accel = plain
        .with_acceleration_limits(AccelerationLimits::uniform(2.0, 5.0).unwrap())
        .unwrap()
        .with_jerk_limits(JerkLimits::uniform(100.0).unwrap())
        .unwrap();
    assert!(accel.jerk_limits().is_some());
    assert!(accel
        .clone()
        .without_acceleration_limits()
        .jerk_limits()
        .is_none());
    let home = accel.robot().home();
    let target = Target::from(accel.robot().forward(&home));
    let mut a = [0.0; 7];
    a[3] = f64::NAN;
    let motion = Motion::REST.with_joint_accelerations(a);
    assert_eq!(
        small_dls(0).tick_from(&accel, &home, &motion, &target),
        Err(CoreError::InvalidParameter {
            name: "acceleration"
        })
    );
    let message = CoreError::InvalidParameter { name }.to_string();
    assert!(message.contains("acceleration limits"), "{message}");
}
