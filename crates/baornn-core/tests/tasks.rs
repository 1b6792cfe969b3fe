//! Pose and tool-axis tasks along the paper's circle (iiwa14 on the default cart, Ts = 10 ms,
//! the tool pointing down), the 6-row Jacobian against finite differences, posture and base
//! terms, status and time budget.

mod common;

use std::time::Duration;

use baornn_core::objective::rotation_log;
use baornn_core::prelude::*;
use baornn_core::{ExitReason, TrackingSummary};
use common::*;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// The tool pointing down: the tip's z axis along −z (a half turn about x).
fn tool_down() -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
}

/// A nominal posture with the tool down: the null-space posture task keeps the redundant
/// arm from winding into a joint limit as the circle turns (without it, DLS tracks the pose
/// to 1e-6 until joint 4 reaches its limit at t = 7.7 s).
const NOMINAL: [f64; 7] = [0.0, 1.3, -1.7, -0.3, -2.2, -0.4, 0.6];

fn with_posture(o: TaskObjective<7>) -> TaskObjective<7> {
    o.with_posture(NOMINAL, 0.05).unwrap()
}

fn problem(objective: TaskObjective<7>) -> TrackingProblem<7, TaskObjective<7>> {
    TrackingProblem::new(iiwa14::<7>(), 0.01)
        .unwrap()
        .with_objective(objective)
}

/// Settled means of the position and rotation errors along the circle with the tool down.
fn run<S: TrackingSolver<7, TaskObjective<7>>>(
    problem: &TrackingProblem<7, TaskObjective<7>>,
    solver: &mut S,
    axis_task: bool,
) -> (TrackingSummary<7>, f64, f64) {
    let path = WithRotation::new(Circle::paper(), tool_down()).unwrap();
    let opts = TrackingOptions::default();
    let (mut rot, mut max_rot, mut n) = (0.0, 0.0f64, 0);
    let summary = track(
        problem,
        solver,
        &path,
        &problem.robot().home(),
        &opts,
        |r| {
            // The reported error against its definition, recomputed from the state's
            // forward kinematics: the angle of R_targetᵀ·R_tip, or for the axis task the
            // angle between the tool axes (z), each as atan2(sin, cos) (an acos of the trace
            // loses digits near 0).
            let tip = problem
                .robot()
                .forward_pose(&r.state)
                .rotation
                .to_rotation_matrix();
            let target = tool_down();
            let angle = if axis_task {
                let (a, b) = (tip.matrix().column(2), target.matrix().column(2));
                a.cross(&b).norm().atan2(a.dot(&b))
            } else {
                let rel = (target.inverse() * tip).into_inner();
                let skew = Vector3::new(
                    rel[(2, 1)] - rel[(1, 2)],
                    rel[(0, 2)] - rel[(2, 0)],
                    rel[(1, 0)] - rel[(0, 1)],
                );
                (0.5 * skew.norm()).atan2(0.5 * (rel.trace() - 1.0))
            };
            assert!(
                (angle - r.rotation_error).abs() <= 1e-9,
                "tick {}: rotation error {} but the state's tip is {angle} rad off",
                r.tick,
                r.rotation_error
            );
            if r.t >= opts.settle_time - 1e-9 {
                rot += r.rotation_error;
                max_rot = max_rot.max(r.rotation_error);
                n += 1;
            }
        },
    )
    .unwrap();
    (summary, rot / n as f64, max_rot)
}

#[test]
fn dls_tracks_the_pose_along_the_circle_with_the_tool_down() {
    let problem = problem(with_posture(TaskObjective::pose()));
    let mut dls = Dls::<7>::new(DlsParams {
        iterations: 2,
        ..DlsParams::default()
    })
    .unwrap();
    let (s, mean_rot, max_rot) = run(&problem, &mut dls, false);
    let pos = s.metrics.settled.mean_position_error;
    println!(
        "DLS pose (2 it.): settled position {:.4} mm (max {:.4} mm), rotation {:.4} mrad (max {:.4} mrad)",
        pos * 1e3,
        s.metrics.settled.max_position_error * 1e3,
        mean_rot * 1e3,
        max_rot * 1e3
    );
    assert!(pos <= 1e-4, "settled position error {pos} m");
    assert!(mean_rot <= 1e-3, "settled rotation error {mean_rot} rad");
}

#[test]
fn dls_aligns_the_tool_axis_along_the_circle() {
    let problem = problem(with_posture(TaskObjective::axis()));
    let mut dls = Dls::<7>::new(DlsParams {
        iterations: 2,
        ..DlsParams::default()
    })
    .unwrap();
    let (s, mean_rot, max_rot) = run(&problem, &mut dls, true);
    println!(
        "DLS axis (2 it.): settled position {:.4} mm, axis error {:.4} mrad (max {:.4} mrad)",
        s.metrics.settled.mean_position_error * 1e3,
        mean_rot * 1e3,
        max_rot * 1e3
    );
    assert!(
        max_rot <= 1e-3,
        "tool axis off by {max_rot} rad after settling"
    );
    assert!(s.metrics.settled.mean_position_error <= 1e-4);
}

/// At 8 and 32 iterations the pose task's settled rotation error is below this fraction of
/// the position task's, which leaves the rotation free (measured with seed 1: 3.07 rad free,
/// 6.3 mrad at 8 iterations, 1.4 mrad at 32, ratios 0.0021 and 0.00044).
const FREE_FRACTION: f64 = 0.01;

#[test]
fn baornn_on_the_pose_task_at_1_8_and_32_iterations() {
    // Reported, not asserted beyond sanity: BAORNN is derivative-free and slower to converge
    // on six task dimensions than DLS.
    let problem = problem(TaskObjective::pose());
    // The reference the rotation errors are held against: the same solver on the position
    // task, which leaves the rotation free (what it reaches there is chance).
    let free = {
        let problem = self::problem(TaskObjective::position());
        let mut b = Baornn::new(
            BaornnParams {
                iterations: 32,
                ..BaornnParams::paper()
            },
            1,
        )
        .unwrap();
        run(&problem, &mut b, false).1
    };
    println!(
        "BAORNN position task (32 it.): rotation free, {:.3} mrad",
        free * 1e3
    );
    let mut last_rot = f64::INFINITY;
    for iterations in [1, 8, 32] {
        let mut b = Baornn::new(
            BaornnParams {
                iterations,
                ..BaornnParams::paper()
            },
            1,
        )
        .unwrap();
        let (s, mean_rot, _) = run(&problem, &mut b, false);
        let pos = s.metrics.settled.mean_position_error;
        println!(
            "BAORNN pose ({iterations} it.): settled position {:.3} mm, rotation {:.3} mrad, {:.1} evals/tick",
            pos * 1e3,
            mean_rot * 1e3,
            s.metrics.evaluations_per_tick
        );
        assert!(pos.is_finite() && pos < 0.5);
        if iterations > 1 {
            assert!(
                mean_rot < FREE_FRACTION * free,
                "{iterations} iterations: rotation {mean_rot} rad, no better than the \
                 position task's {free} rad"
            );
        }
        if iterations == 32 {
            assert!(
                mean_rot <= last_rot,
                "32 iterations track the rotation worse than 8"
            );
        }
        last_rot = mean_rot;
    }
}

#[test]
fn pose_jacobian_matches_finite_differences_of_forward_pose() {
    // 10^4 random states on every base kind: carts (three offsets), fixed, omni (two).
    let robots = robots_of_every_base();
    let mut rng = rng(21);
    let h = 1e-6;
    let mut worst = 0.0f64;
    for k in 0..10_000 * robots.len() {
        let robot = &robots[k % robots.len()];
        let s = random_state(&mut rng, robot);
        let jac = robot.pose_jacobian(&s);
        let pose = robot.forward_pose(&s);
        assert!((jac.position - pose.translation.vector).norm() < 1e-12);
        assert!(
            (jac.rotation.matrix() - pose.rotation.to_rotation_matrix().matrix()).amax() < 1e-12
        );
        assert!((jac.position - robot.forward(&s)).amax() < 1e-12);
        // forward_rotation's position is forward's, bit for bit (the tracking loop uses it).
        assert_eq!(robot.forward_rotation(&s).0, robot.forward(&s));
        let pose_at = |d: &dyn Fn(&mut RobotState<7>)| {
            let mut x = s;
            d(&mut x);
            let p = robot.forward_pose(&x);
            (p.translation.vector, p.rotation.to_rotation_matrix())
        };
        // Central differences of position and of the rotation vector log(R₊·R₋ᵀ)/(2h).
        let check = |plus: (Vector3<f64>, Rotation3<f64>),
                     minus: (Vector3<f64>, Rotation3<f64>),
                     lin: &Vector3<f64>,
                     ang: &Vector3<f64>|
         -> f64 {
            let dl = (plus.0 - minus.0) / (2.0 * h);
            // (nalgebra's scaled_axis takes an acos of the trace: 3e-5 error at this h.)
            let da = rotation_log(&(plus.1 * minus.1.inverse())) / (2.0 * h);
            (dl - lin).amax().max((da - ang).amax())
        };
        for j in 0..7 {
            let e = check(
                pose_at(&|x| x.q[j] += h),
                pose_at(&|x| x.q[j] -= h),
                &jac.joint_linear[j],
                &jac.joint_angular[j],
            );
            worst = worst.max(e);
        }
        // Base columns: the base pose after a unit time of command ±h on one entry.
        assert_eq!(jac.base_columns, robot.base().columns());
        for w in 0..jac.base_columns {
            let command = |v: f64| {
                let mut u = [0.0; 3];
                u[w] = v;
                u
            };
            let e = check(
                pose_at(&|x| x.cart = robot.base().integrate(s.cart, command(h), 1.0).0),
                pose_at(&|x| x.cart = robot.base().integrate(s.cart, command(-h), 1.0).0),
                &jac.base_linear[w],
                &jac.base_angular[w],
            );
            worst = worst.max(e);
        }
    }
    println!("pose Jacobian vs central differences: worst entry error {worst:.2e}");
    assert!(worst <= 1e-6, "worst entry error {worst}");
}

#[test]
fn bad_targets_and_weights_are_typed_errors_and_change_nothing() {
    let problem = problem(TaskObjective::pose());
    let home = problem.robot().home();
    let p = Vector3::new(1.0, 0.0, 1.0);
    let skew = Matrix3::new(1.0, 1e-5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert_eq!(Target::new(p, Some(skew)), Err(CoreError::NotARotation));
    let mirror = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    assert_eq!(Target::new(p, Some(mirror)), Err(CoreError::NotARotation));
    let mut nan = Matrix3::identity();
    nan[(1, 2)] = f64::NAN;
    assert_eq!(Target::new(p, Some(nan)), Err(CoreError::NonFiniteTarget));
    // Within 1e-6 is accepted.
    let near = Matrix3::new(1.0, 1e-7, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(Target::new(p, Some(near)).is_ok());

    let mut baornn = Baornn::new(BaornnParams::paper(), 3).unwrap();
    let unchecked = Target {
        position: p,
        rotation: Some(Rotation3::from_matrix_unchecked(skew)),
        velocity: Vector3::zeros(),
    };
    assert_eq!(
        baornn.tick(&problem, &home, &unchecked),
        Err(CoreError::NotARotation)
    );
    assert_eq!(
        baornn.tick(&problem, &home, &p.into()),
        Err(CoreError::MissingRotation)
    );
    let good = Target::new(p, Some(*tool_down().matrix())).unwrap();
    let fresh = Baornn::new(BaornnParams::paper(), 3)
        .unwrap()
        .tick(&problem, &home, &good);
    assert_eq!(baornn.tick(&problem, &home, &good), fresh);

    for (name, r) in [
        (
            "rotation_weight",
            TaskObjective::<7>::pose().with_rotation_weight(-1.0),
        ),
        (
            "base_weight",
            TaskObjective::<7>::pose().with_base_weight(f64::NAN),
        ),
        (
            "posture_weight",
            TaskObjective::<7>::pose().with_posture([0.0; 7], -0.1),
        ),
        (
            "posture",
            TaskObjective::<7>::pose().with_posture([f64::NAN; 7], 0.1),
        ),
        (
            "axis",
            TaskObjective::<7>::axis().with_tool_axis(Vector3::zeros()),
        ),
    ] {
        assert_eq!(r, Err(CoreError::InvalidParameter { name }));
    }
}

#[test]
fn posture_and_base_terms_shape_the_motion() {
    let path = Circle::paper();
    let opts = TrackingOptions {
        duration: 4.0,
        settle_time: 2.0,
    };
    let dls = || {
        Dls::<7>::new(DlsParams {
            iterations: 2,
            ..DlsParams::default()
        })
        .unwrap()
    };
    // Base preference: the cart travels less with a weight on it, and DLS still tracks.
    let travel = |w: f64| {
        let problem = problem(TaskObjective::position().with_base_weight(w).unwrap());
        let mut d = dls();
        let (mut dist, mut last) = (0.0, problem.robot().home().cart);
        let s = track(
            &problem,
            &mut d,
            &path,
            &problem.robot().home(),
            &opts,
            |r| {
                dist += (r.state.cart.x - last.x).hypot(r.state.cart.y - last.y);
                last = r.state.cart;
            },
        )
        .unwrap();
        (dist, s.metrics.settled.mean_position_error)
    };
    let (free, _) = travel(0.0);
    let (held, err) = travel(1.0);
    println!("cart travel over 4 s: {free:.3} m free, {held:.3} m with base_weight 1 (settled g {err:.2e} m)");
    assert!(held < free, "base_weight did not reduce base motion");
    assert!(err < 1e-3);

    // Posture: a null-space task pulls the joints towards the nominal posture without
    // costing tracking.
    let nominal = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0];
    let distance = |w: f64| {
        let problem = problem(TaskObjective::position().with_posture(nominal, w).unwrap());
        let mut d = dls();
        let s = track(
            &problem,
            &mut d,
            &path,
            &problem.robot().home(),
            &opts,
            |_| {},
        )
        .unwrap();
        let q = s.final_state.q;
        let dist: f64 = q.iter().zip(&nominal).map(|(a, b)| (a - b) * (a - b)).sum();
        (dist.sqrt(), s.metrics.settled.mean_position_error)
    };
    let (far, _) = distance(0.0);
    let (near, err) = distance(0.05);
    println!("distance to the nominal posture: {far:.3} rad free, {near:.3} rad with posture");
    assert!(near < far);
    assert!(err < 1e-3);

    // For BAORNN the posture term is part of the scalar g.
    let o = TaskObjective::<7>::position()
        .with_posture(nominal, 0.1)
        .unwrap();
    let robot = iiwa14::<7>();
    let home = robot.home();
    let target: Target = robot.forward(&home).into();
    let d: f64 = nominal.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((o.value(&robot, &target, &home, &home) - 0.1 * d).abs() < 1e-12);
}

#[test]
fn status_reports_convergence_limits_and_budgets() {
    let problem = TrackingProblem::new(iiwa14::<7>(), 0.01).unwrap();
    let home = problem.robot().home();
    // A target at the tip: converged at once.
    let here: Target = problem.robot().forward(&home).into();
    let mut dls = Dls::<7>::new(DlsParams {
        iterations: 50,
        max_error_step: 10.0,
        ..DlsParams::default()
    })
    .unwrap();
    let out = dls.tick(&problem, &home, &here).unwrap();
    assert_eq!(out.status.exit, ExitReason::Converged);
    // Far away: the wheels saturate and the joints move at their velocity limits.
    let far: Target = Vector3::new(30.0, 0.0, 1.0).into();
    let out = dls.tick(&problem, &home, &far).unwrap();
    assert_eq!(out.status.exit, ExitReason::Improved);
    assert!(out.status.limits.base_saturation, "{:?}", out.status);
    for (v, q) in out.joint_velocities.iter().zip(&out.state.q) {
        assert!((v - q / 0.01).abs() < 1e-9);
    }
    // An evaluation budget cuts BAORNN short and says so.
    let mut b = Baornn::new(
        BaornnParams {
            iterations: 50,
            budget: TickBudget {
                max_evaluations: Some(10),
                ..TickBudget::NONE
            },
            ..BaornnParams::paper()
        },
        0,
    )
    .unwrap();
    let out = b.tick(&problem, &home, &far).unwrap();
    assert_eq!(out.status.exit, ExitReason::EvaluationBudget);
    assert_eq!(out.evaluations, 10);
    // A time budget too: 1 µs is far less than 10^5 iterations take.
    let mut b = Baornn::new(
        BaornnParams {
            iterations: 100_000,
            budget: TickBudget {
                max_duration: Some(Duration::from_micros(1)),
                ..TickBudget::NONE
            },
            ..BaornnParams::paper()
        },
        0,
    )
    .unwrap();
    let out = b.tick(&problem, &home, &far).unwrap();
    assert_eq!(out.status.exit, ExitReason::TimeBudget);
    assert!(out.iterations < 100_000);
    assert_eq!(out.evaluations, 1 + 3 * out.iterations);
    let mut p = Pso::<7, 100>::new(
        PsoParams {
            budget: TickBudget {
                max_duration: Some(Duration::from_micros(1)),
                ..TickBudget::NONE
            },
            ..PsoParams::default()
        },
        0,
    )
    .unwrap();
    let out = p.tick(&problem, &home, &far).unwrap();
    assert_eq!(out.status.exit, ExitReason::TimeBudget);
    // A joint on its position limit is reported.
    let mut at_limit = home;
    at_limit.q[1] = problem.robot().arm().joints()[1].upper;
    let mut b = Baornn::new(BaornnParams::paper(), 0).unwrap();
    let out = b
        .tick(
            &problem,
            &at_limit,
            &problem.robot().forward(&at_limit).into(),
        )
        .unwrap();
    assert!(out.status.limits.joint_position);
    assert_eq!(
        Baornn::<7>::new(
            BaornnParams {
                budget: TickBudget {
                    max_duration: Some(Duration::ZERO),
                    ..TickBudget::NONE
                },
                ..BaornnParams::paper()
            },
            0
        )
        .unwrap_err(),
        CoreError::InvalidParameter {
            name: "max_duration"
        }
    );
    assert_eq!(
        Baornn::<7>::with_clock(
            BaornnParams {
                budget: TickBudget {
                    max_duration: Some(Duration::from_millis(1)),
                    ..TickBudget::NONE
                },
                ..BaornnParams::paper()
            },
            0,
            None
        )
        .unwrap_err(),
        CoreError::InvalidParameter {
            name: "max_duration"
        }
    );
}

/// g of states held entry by entry (`Objective::value_rows`, PSO's path) equals `value` at
/// each, bit for bit: the position objective (the batched kinematics on the rows) and the
/// pose objective (the default, blocks gathered into states), batches of 1 to 150 states
/// (past the 64-state block, mostly not a multiple of any vector width).
#[test]
fn values_of_rows_equal_single_values_bit_for_bit() {
    use baornn_core::objective::Objective;
    use mm_kinematics::{RobotState, StateRows};
    let robot = iiwa14::<7>();
    let target = Target::new(Vector3::new(0.9, 0.1, 0.8), Some(*tool_down().matrix())).unwrap();
    let from = robot.home();
    let mut rng = rng(7);
    let pose = TaskObjective::<7>::pose();
    for n in [1, 2, 3, 5, 8, 13, 64, 65, 100, 150] {
        let states: Vec<RobotState<7>> = (0..n).map(|_| random_state(&mut rng, &robot)).collect();
        let entry = |i: usize| -> Vec<f64> { states.iter().map(|s| s.get(i)).collect() };
        let (x, y, psi) = (entry(0), entry(1), entry(2));
        let q: Vec<Vec<f64>> = (0..7).map(|j| entry(3 + j)).collect();
        let rows = StateRows {
            x: &x,
            y: &y,
            psi: &psi,
            q: std::array::from_fn(|j| &q[j][..]),
        };
        let mut values = vec![f64::NAN; n];
        TipPosition.value_rows(&robot, &target, &from, rows, &mut values);
        for (s, v) in states.iter().zip(&values) {
            let want = TipPosition.value(&robot, &target, &from, s);
            assert_eq!(v.to_bits(), want.to_bits(), "position, {n} states");
        }
        pose.value_rows(&robot, &target, &from, rows, &mut values);
        for (s, v) in states.iter().zip(&values) {
            let want = pose.value(&robot, &target, &from, s);
            assert_eq!(v.to_bits(), want.to_bits(), "pose, {n} states");
        }
    }
}
