//! Helpers shared by the integration tests (included with `mod common;`).
#![allow(dead_code)]

use baornn_core::prelude::*;
use baornn_core::CLEARANCE_OBSTACLES;
use mm_kinematics::collision::{
    clearance, Body, Capsule, HalfSpace, Obstacle, ObstacleSet, OrientedBox, Sphere,
};
use mm_kinematics::{
    Base, BaseCommand, BodyVelocity, CartPose, CartVelocity, DiffDriveCart, MecanumWheels,
    OmniBase, RailBase, RigidTransform, WheelSpeeds,
};
use nalgebra::{Rotation3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

pub type Rng = Xoshiro256PlusPlus;

pub fn rng(seed: u64) -> Rng {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// The iiwa14 on a cart with reference offset `d`.
pub fn robot_with_offset(d: f64) -> MobileManipulator<7> {
    let cart = DiffDriveCart {
        offset: d,
        ..DiffDriveCart::default()
    };
    MobileManipulator::new(cart, iiwa14_chain()).unwrap()
}

/// The iiwa14 on every base kind: carts with offsets 0, 0.3 and −0.2 m, a fixed base, an
/// omnidirectional base with body-velocity limits, one with mecanum wheel limits too, and a
/// carriage on a rail (along the state's heading).
pub fn robots_of_every_base() -> Vec<MobileManipulator<7>> {
    let mut robots: Vec<_> = [0.0, 0.3, -0.2].map(robot_with_offset).into();
    let mount = RigidTransform::from_xyz_rpy([0.1, 0.0, 0.5], [0.0, 0.0, 0.3]);
    let omni = OmniBase::new(0.8, 0.6, 1.2).unwrap();
    let mecanum = omni
        .with_mecanum(MecanumWheels {
            wheel_radius: 0.1,
            half_length: 0.3,
            half_width: 0.25,
            max_wheel_speed: 7.0,
        })
        .unwrap();
    let rail = RailBase::new(0.5).unwrap();
    for base in [
        Base::Fixed,
        Base::Omni(omni),
        Base::Omni(mecanum),
        Base::Rail(rail),
    ] {
        robots.push(MobileManipulator::with_base(base, mount, iiwa14_chain()).unwrap());
    }
    robots
}

/// A random state within the joint limits, the cart anywhere within 5 m, any heading.
pub fn random_state(rng: &mut Rng, robot: &MobileManipulator<7>) -> RobotState<7> {
    let mut s = robot.home();
    s.cart = CartPose {
        x: rng.random_range(-5.0..5.0),
        y: rng.random_range(-5.0..5.0),
        psi: rng.random_range(-10.0..10.0),
    };
    for (q, j) in s.q.iter_mut().zip(robot.arm().joints()) {
        *q = rng.random_range(j.lower..=j.upper);
    }
    s
}

/// A random target: mostly near the robot, sometimes far out of reach (up to 1 km).
pub fn random_target(rng: &mut Rng, around: &CartPose) -> Vector3<f64> {
    let scale = match rng.random_range(0..10) {
        0 => 1000.0,
        1 | 2 => 20.0,
        _ => 1.5,
    };
    Vector3::new(
        around.x + rng.random_range(-scale..scale),
        around.y + rng.random_range(-scale..scale),
        rng.random_range(-scale..scale) + 1.0,
    )
}

/// Checks one tick's result against every constraint, independently of the projection code:
/// joint limits, velocity limits when on, and the base's own rules: a fixed base stays, a
/// cart moves as eq. (7) says for the reported wheel speeds within their limits (which also
/// makes h = 0), an omnidirectional base moves as its body velocity integrates, within its
/// limits, a rail carriage along its heading at its reported speed, within its limit.
pub fn assert_feasible(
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
        (Base::Rail(rail), BaseCommand::Rail(v)) => {
            assert_rail_feasible(rail, from, &out.state, v, ts, context)
        }
        (base, command) => panic!("{context}: {command:?} from a {} base", base.kind()),
    }
    assert!(out.objective.is_finite());
    let g = problem.position_error(&Vector3::zeros(), &out.state);
    assert!(g.is_finite());
}

/// A rail step: the heading unchanged, the step along it (nothing across it, to 1e-12 m)
/// and v·Ts long, |v| within v_max.
fn assert_rail_feasible(
    rail: &RailBase,
    from: &RobotState<7>,
    to: &RobotState<7>,
    v: f64,
    ts: f64,
    context: &str,
) {
    assert!(
        v.abs() <= rail.max_speed * (1.0 + 1e-12),
        "{context}: carriage speed {v} beyond {}",
        rail.max_speed
    );
    assert_eq!(
        to.cart.psi, from.cart.psi,
        "{context}: the rail base turned"
    );
    let (s, c) = from.cart.psi.sin_cos();
    let (dx, dy) = (to.cart.x - from.cart.x, to.cart.y - from.cart.y);
    let across = -s * dx + c * dy;
    let along = c * dx + s * dy;
    assert!(
        across.abs() < 1e-12,
        "{context}: left the rail by {across:e} m"
    );
    assert!(
        (along - v * ts).abs() < 1e-12,
        "{context}: moved {along} along the rail, not v·Ts = {}",
        v * ts
    );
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

/// The solvers of the property tests, sized so that 10^5 ticks stay quick: BAORNN with 3
/// iterations, PSO with 8 particles × 4 iterations, DLS with 2 iterations.
pub fn small_baornn(seed: u64) -> Baornn<7> {
    let params = BaornnParams {
        iterations: 3,
        ..BaornnParams::default()
    };
    Baornn::<7>::new(params, seed).unwrap()
}

/// See [`small_baornn`].
pub fn small_pso(seed: u64) -> Pso<7, 8> {
    let params = PsoParams {
        swarm_size: Some(8),
        max_iterations: Some(4),
        ..PsoParams::default()
    };
    Pso::<7, 8>::new(params, seed).unwrap()
}

/// See [`small_baornn`].
pub fn small_dls(_seed: u64) -> Dls<7> {
    Dls::<7>::new(DlsParams {
        iterations: 2,
        ..DlsParams::default()
    })
    .unwrap()
}

pub fn clearance_of(problem: &TrackingProblem<7>, state: &RobotState<7>) -> f64 {
    let c = problem.clearance().expect("a constrained problem");
    let poses = problem.robot().link_poses(state);
    clearance(c.model(), &poses, c.obstacles().as_slice())
        .unwrap()
        .distance
}

pub fn random_vector(rng: &mut Rng, half: f64) -> Vector3<f64> {
    Vector3::new(
        rng.random_range(-half..half),
        rng.random_range(-half..half),
        rng.random_range(-half..half),
    )
}

/// One to four obstacles of random kinds, each placed within 0.7 m (per axis) of a random link origin
/// of `state` (a half-space through such a point, any direction); with a point inside each
/// (for the targets).
pub fn random_obstacles(
    rng: &mut Rng,
    robot: &MobileManipulator<7>,
    state: &RobotState<7>,
) -> (ObstacleSet<CLEARANCE_OBSTACLES>, Vec<Vector3<f64>>) {
    let poses = robot.link_poses(state);
    let mut set = ObstacleSet::new();
    let mut inside = Vec::new();
    for _ in 0..rng.random_range(1..=4) {
        let link = rng.random_range(0..=robot.dof());
        let anchor = poses.get(Body::Link(link)).unwrap().translation + random_vector(rng, 0.7);
        let obstacle = match rng.random_range(0..4) {
            0 => Obstacle::from(Sphere::new(anchor, rng.random_range(0.02..0.2)).unwrap()),
            1 => {
                let b = anchor + random_vector(rng, 0.5);
                Obstacle::from(Capsule::new(anchor, b, rng.random_range(0.02..0.15)).unwrap())
            }
            2 => {
                let rotation = Rotation3::from_euler_angles(
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                );
                let half = Vector3::new(
                    rng.random_range(0.02..0.2),
                    rng.random_range(0.02..0.2),
                    rng.random_range(0.02..0.2),
                );
                Obstacle::from(OrientedBox::new(anchor, half, *rotation.matrix()).unwrap())
            }
            _ => {
                let normal = random_vector(rng, 1.0).normalize();
                let offset = normal.dot(&anchor) + rng.random_range(-0.2..0.2);
                // The solid side is n·x < offset: a point 0.1 m behind the plane.
                inside.push(normal * (offset - 0.1));
                set.push(HalfSpace::new(normal, offset).unwrap()).unwrap();
                continue;
            }
        };
        inside.push(anchor);
        set.push(obstacle).unwrap();
    }
    (set, inside)
}

/// The built-in iiwa14's problem as the Python settings build it by default: Ts = 10 ms,
/// joint velocity limits on, `AccelerationLimits::default_for` capped at what the drives can
/// give (`IIWA14_MAX_ACCELERATION`).
pub fn iiwa14_at_the_default_limits() -> TrackingProblem<7> {
    let robot = iiwa14::<7>();
    let limits = AccelerationLimits::default_for(robot.base())
        .capped(&mm_kinematics::IIWA14_MAX_ACCELERATION);
    TrackingProblem::new(robot, 0.01)
        .unwrap()
        .with_joint_velocity_limits(true)
        .with_acceleration_limits(limits)
        .unwrap()
}

/// The settled mean position error (m) of `solver` tracking `trajectory` on `problem` from
/// home, with the default options (20 s, settled after 2 s); printed in mm.
pub fn settled_mean_error<O: Objective<7>>(
    problem: &TrackingProblem<7, O>,
    solver: &mut dyn TrackingSolver<7, O>,
    trajectory: &dyn Trajectory,
) -> f64 {
    let summary = track(
        problem,
        solver,
        trajectory,
        &problem.robot().home(),
        &TrackingOptions::default(),
        |_| {},
    )
    .unwrap();
    let settled = summary.metrics.settled.mean_position_error;
    println!("settled mean {:.3} mm", settled * 1e3);
    settled
}
