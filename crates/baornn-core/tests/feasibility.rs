//! Property tests: every state a solver returns is feasible, over 10^5 random ticks per
//! solver, with targets far out of reach included.

mod common;

use baornn_core::prelude::*;
use common::*;
use mm_kinematics::{
    Base, BaseCommand, BodyVelocity, CartVelocity, DiffDriveCart, OmniBase, WheelSpeeds,
};
use nalgebra::Vector3;
use rand::RngExt;

/// Checks one tick's result against every constraint, independently of the projection code:
/// joint limits, velocity limits when on, and the base's own rules: a fixed base stays, a
/// cart moves as eq. (7) says for the reported wheel speeds within their limits (which also
/// makes h = 0), an omnidirectional base moves as its body velocity integrates, within its
/// limits.
fn assert_feasible(
    problem: &TrackingProblem<7>,
    from: &RobotState<7>,
    out: &TickOutcome<7>,
    context: &str,
) {
    let robot = problem.robot();
    let ts = problem.ts();
    for (i, j) in robot.arm().joints().iter().enumerate() {
        let q = out.state.q[i];
        assert!(
            q >= j.lower && q <= j.upper,
            "{context}: joint {i} = {q} outside [{}, {}]",
            j.lower,
            j.upper
        );
        if problem.joint_velocity_limits() {
            let step = (q - from.q[i]).abs();
            assert!(
                step <= j.max_velocity * ts * (1.0 + 1e-12) + 1e-15,
                "{context}: joint {i} moved {step} > {}",
                j.max_velocity * ts
            );
        }
    }
    match (robot.base(), out.base_command) {
        (Base::Fixed, BaseCommand::None) => {
            assert_eq!(out.state.cart, from.cart, "{context}: a fixed base moved");
        }
        (Base::DiffDrive(cart), BaseCommand::Wheels(w)) => {
            assert_cart_feasible(cart, from, &out.state, w, ts, context)
        }
        (Base::Omni(omni), BaseCommand::Body(v)) => {
            assert_omni_feasible(omni, from, &out.state, v, ts, context)
        }
        (base, command) => panic!("{context}: {command:?} from a {} base", base.kind()),
    }
    assert!(out.objective.is_finite());
    let g = problem.objective(&Vector3::zeros(), &out.state);
    assert!(g.is_finite());
}

fn assert_cart_feasible(
    cart: &DiffDriveCart,
    from: &RobotState<7>,
    to: &RobotState<7>,
    w: WheelSpeeds,
    ts: f64,
    context: &str,
) {
    assert!(
        w.left.abs() <= cart.max_wheel_speed && w.right.abs() <= cart.max_wheel_speed,
        "{context}: wheel speeds {w:?}"
    );
    // The pose must be the exact integral of eq. (7) with the reported wheel speeds.
    let expected = cart.integrate(from.cart, w, ts);
    let dx = (expected.x - to.cart.x).abs();
    let dy = (expected.y - to.cart.y).abs();
    let dpsi = (expected.psi - to.cart.psi).abs();
    assert!(
        dx < 1e-12 && dy < 1e-12 && dpsi < 1e-12,
        "{context}: cart pose off its wheel-speed integral by {dx:e}, {dy:e}, {dpsi:e}"
    );
    // And the step itself has no side slip, and the wheel speeds recovered from the two
    // poses are within limits.
    let slip = cart.step_residual(from.cart, to.cart);
    assert!(slip.abs() < 1e-12, "{context}: side slip {slip:e} m");
    let back = cart.wheel_speeds_between(from.cart, to.cart, ts);
    assert!(
        (back.left - w.left).abs() < 1e-6 && (back.right - w.right).abs() < 1e-6,
        "{context}: wheel speeds recovered from the poses {back:?} differ from {w:?}"
    );
    // h of eq. (8) with the velocity of eq. (7) at the start and end headings.
    for psi in [from.cart.psi, to.cart.psi] {
        let v: CartVelocity = cart.velocity(psi, w);
        let h = cart.nonholonomic_residual(psi, v);
        assert!(h.abs() < 1e-12, "{context}: h = {h:e}");
    }
}

/// An omnidirectional step: the body velocity within its box and wheel limits (recomputed
/// here from the mecanum formula), and the pose the RK4 integral of ẋ = Rz(ψ)·v, ψ̇ = ω.
fn assert_omni_feasible(
    omni: &OmniBase,
    from: &RobotState<7>,
    to: &RobotState<7>,
    v: BodyVelocity,
    ts: f64,
    context: &str,
) {
    let [mx, my, mw] = omni.max_velocity;
    let tol = 1.0 + 1e-12;
    assert!(
        v.vx.abs() <= mx * tol && v.vy.abs() <= my * tol && v.omega.abs() <= mw * tol,
        "{context}: body velocity {v:?} beyond {:?}",
        omni.max_velocity
    );
    if let Some(w) = omni.mecanum {
        let k = w.half_length + w.half_width;
        for s in [
            v.vx - v.vy - k * v.omega,
            v.vx + v.vy + k * v.omega,
            v.vx + v.vy - k * v.omega,
            v.vx - v.vy + k * v.omega,
        ] {
            let speed = (s / w.wheel_radius).abs();
            assert!(
                speed <= w.max_wheel_speed * tol,
                "{context}: mecanum wheel at {speed} rad/s"
            );
        }
    }
    let f = |p: [f64; 3]| {
        let (s, c) = p[2].sin_cos();
        [c * v.vx - s * v.vy, s * v.vx + c * v.vy, v.omega]
    };
    let mut p = [from.cart.x, from.cart.y, from.cart.psi];
    let n = 64;
    let h = ts / n as f64;
    for _ in 0..n {
        let k1 = f(p);
        let k2 = f(core::array::from_fn(|i| p[i] + 0.5 * h * k1[i]));
        let k3 = f(core::array::from_fn(|i| p[i] + 0.5 * h * k2[i]));
        let k4 = f(core::array::from_fn(|i| p[i] + h * k3[i]));
        for i in 0..3 {
            p[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    let off = [p[0] - to.cart.x, p[1] - to.cart.y, p[2] - to.cart.psi];
    assert!(
        off.iter().all(|d| d.abs() < 1e-11),
        "{context}: omni pose off its body-velocity integral by {off:?}"
    );
}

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
    run_property(
        |seed| {
            let params = BaornnParams {
                iterations: 3,
                ..BaornnParams::default()
            };
            Baornn::<7>::new(params, seed).unwrap()
        },
        100_000,
        1,
        "baornn",
    );
}

#[test]
fn pso_states_are_feasible_over_1e5_random_ticks() {
    // A small swarm and budget keep 10^5 ticks quick; the default sizes are covered below.
    run_property(
        |seed| {
            let params = PsoParams {
                swarm_size: Some(8),
                max_iterations: Some(4),
                ..PsoParams::default()
            };
            Pso::<7, 8>::new(params, seed).unwrap()
        },
        100_000,
        2,
        "pso",
    );
}

#[test]
fn dls_states_are_feasible_over_1e5_random_ticks() {
    run_property(
        |_| {
            Dls::<7>::new(DlsParams {
                iterations: 2,
                ..DlsParams::default()
            })
            .unwrap()
        },
        100_000,
        4,
        "dls",
    );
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
