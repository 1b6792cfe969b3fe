//! No public function panics on what a caller can give it: one test per input that used to
//! panic, then a random-input sweep of the public functions (NaN, ±inf, huge, tiny, negative
//! and reversed limits) that asserts only that each call returns.

use mm_kinematics::collision::{
    clearance, clearance_at_least, iiwa14_collision_model, Capsule, HalfSpace, OrientedBox, Sphere,
};
use mm_kinematics::math::{clamp_symmetric, clamp_unordered};
use mm_kinematics::prelude::*;
use mm_kinematics::{BodyVelocity, Joint, JointKind, MecanumWheels, Obstacle};
use nalgebra::{Matrix3, Vector3};
use rand::{Rng, RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// An omni base whose public fields were set by hand, past `validated`.
fn hand_made_omni(max_velocity: [f64; 3], max_wheel_speed: f64) -> OmniBase {
    OmniBase {
        max_velocity,
        mecanum: Some(MecanumWheels {
            wheel_radius: 0.05,
            half_length: 0.2,
            half_width: 0.2,
            max_wheel_speed,
        }),
    }
}

fn cart_with_limit(max_wheel_speed: f64) -> DiffDriveCart {
    DiffDriveCart {
        max_wheel_speed,
        ..DiffDriveCart::default()
    }
}

const WANTED: BodyVelocity = BodyVelocity {
    vx: 3.0,
    vy: -2.0,
    omega: 1.0,
};

#[test]
fn omni_limit_with_reversed_bounds_stops_instead_of_panicking() {
    // f64::clamp(-m, m) with m < 0 is clamp(lo > hi): it used to panic.
    for bad in [-1.0, f64::NAN] {
        let o = OmniBase {
            max_velocity: [bad, 1.0, bad],
            mecanum: None,
        };
        let v = o.limit(WANTED);
        assert_eq!((v.vx, v.vy, v.omega), (0.0, -1.0, 0.0), "limit {bad}");
        // A bad wheel limit stops the whole motion.
        let v = hand_made_omni([10.0; 3], bad).limit(WANTED);
        assert_eq!((v.vx, v.vy, v.omega), (0.0, 0.0, 0.0), "wheel limit {bad}");
    }
    // Valid limits are untouched by the change.
    let v = OmniBase::new(1.0, 1.0, 0.5).unwrap().limit(WANTED);
    assert_eq!((v.vx, v.vy, v.omega), (1.0, -1.0, 0.5));
}

#[test]
fn base_integrate_with_a_negative_or_nan_wheel_limit_holds_the_cart() {
    let from = CartPose {
        x: 1.0,
        y: 2.0,
        psi: 0.3,
    };
    for bad in [-1.0, f64::NAN] {
        let base = Base::DiffDrive(cart_with_limit(bad));
        let (pose, command) = base.integrate(from, [5.0, -5.0, 0.0], 0.01);
        assert_eq!(
            command,
            BaseCommand::Wheels(WheelSpeeds::default()),
            "{bad}"
        );
        assert_eq!(pose, from);
        let omni = Base::Omni(OmniBase {
            max_velocity: [bad; 3],
            mecanum: None,
        });
        let (pose, _) = omni.integrate(from, [5.0, -5.0, 1.0], 0.01);
        assert_eq!(pose, from);
        let rail = Base::Rail(RailBase { max_speed: bad });
        let (pose, command) = rail.integrate(from, [5.0, 0.0, 0.0], 0.01);
        assert_eq!(
            (pose, command),
            (from, BaseCommand::Rail(0.0)),
            "rail {bad}"
        );
    }
}

#[test]
fn clamped_wheels_with_a_negative_or_nan_wheel_limit_give_zero() {
    let from = CartPose::default();
    let proposal = CartPose {
        x: 0.1,
        y: 0.0,
        psi: 0.05,
    };
    for bad in [-1.0, f64::NAN] {
        let w = cart_with_limit(bad).clamped_wheels(from, (0.0, 1.0), proposal, 0.01);
        assert_eq!(w, WheelSpeeds::default(), "{bad}");
    }
    let w = cart_with_limit(10.0).clamped_wheels(from, (0.0, 1.0), proposal, 0.01);
    assert_eq!((w.left.abs(), w.right.abs()), (10.0, 10.0));
}

#[test]
fn project_limited_with_a_nan_or_negative_change_keeps_the_previous_command() {
    let from = CartPose::default();
    let proposal = CartPose {
        x: 0.1,
        y: 0.02,
        psi: 0.05,
    };
    let previous = WheelSpeeds {
        left: 1.0,
        right: 2.0,
    };
    let cart = Base::DiffDrive(DiffDriveCart::default());
    let omni = Base::Omni(OmniBase::new(1.0, 1.0, 1.0).unwrap());
    let body = BodyVelocity {
        vx: 0.1,
        vy: 0.2,
        omega: 0.3,
    };
    for bad in [-0.5, f64::NAN, f64::NEG_INFINITY] {
        let (_, c) = cart.project_limited(
            from,
            (0.0, 1.0),
            proposal,
            0.01,
            BaseCommand::Wheels(previous),
            bad,
        );
        assert_eq!(c, BaseCommand::Wheels(previous), "cart, max_change {bad}");
        let (_, c) = omni.project_limited(
            from,
            (0.0, 1.0),
            proposal,
            0.01,
            BaseCommand::Body(body),
            bad,
        );
        assert_eq!(c, BaseCommand::Body(body), "omni, max_change {bad}");
        let rail = Base::Rail(RailBase::new(0.5).unwrap());
        let (_, c) = rail.project_limited(
            from,
            (0.0, 1.0),
            proposal,
            0.01,
            BaseCommand::Rail(0.2),
            bad,
        );
        assert_eq!(c, BaseCommand::Rail(0.2), "rail, max_change {bad}");
    }
    // A NaN previous command used to give NaN clamp bounds.
    let nan = WheelSpeeds {
        left: f64::NAN,
        right: 0.0,
    };
    let (_, c) = cart.project_limited(
        from,
        (0.0, 1.0),
        proposal,
        0.01,
        BaseCommand::Wheels(nan),
        1.0,
    );
    let w = c.wheel_speeds().unwrap();
    assert!(w.left.abs() <= 10.0 && w.right.abs() <= 10.0, "{w:?}");
}

#[test]
fn robot_state_get_and_set_past_the_end_are_nan_and_ignored() {
    let mut s = RobotState::<2>::default();
    assert!(s.set(4, 7.0));
    assert_eq!(s.get(4), 7.0);
    assert_eq!(s.try_get(4), Some(7.0));
    assert!(!s.set(5, 1.0));
    assert!(!s.set(usize::MAX, 1.0));
    assert!(s.get(5).is_nan());
    assert_eq!(s.try_get(usize::MAX), None);
    assert_eq!(s, {
        let mut t = RobotState::<2>::default();
        t.q[1] = 7.0;
        t
    });
}

#[test]
fn the_clamps_match_f64_clamp_where_it_does_not_panic() {
    assert_eq!(clamp_symmetric(3.0, 2.0), 2.0);
    assert_eq!(clamp_symmetric(-3.0, 2.0), -2.0);
    assert_eq!(clamp_symmetric(3.0, -2.0), 0.0);
    assert_eq!(clamp_symmetric(3.0, f64::NAN), 0.0);
    assert!(clamp_symmetric(f64::NAN, 1.0).is_nan());
    assert_eq!(clamp_unordered(5.0, 0.0, 1.0), 1.0);
    assert_eq!(clamp_unordered(5.0, 2.0, 1.0), 1.0);
    assert_eq!(clamp_unordered(5.0, f64::NAN, f64::NAN), 5.0);
    assert!(clamp_unordered(f64::NAN, 0.0, 1.0).is_nan());
}

/// Values that break code written for ordinary ones.
const SPECIAL: [f64; 12] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    -f64::MAX,
    f64::MIN_POSITIVE,
    -f64::MIN_POSITIVE,
    5e-324,
    1e300,
    -1e-300,
    0.0,
    -0.0,
];

fn value(rng: &mut impl Rng) -> f64 {
    match rng.random_range(0..4) {
        0 => SPECIAL[rng.random_range(0..SPECIAL.len())],
        1 => rng.random_range(-1e6..1e6),
        _ => rng.random_range(-3.0..3.0),
    }
}

fn vector(rng: &mut impl Rng) -> Vector3<f64> {
    Vector3::new(value(rng), value(rng), value(rng))
}

fn pose(rng: &mut impl Rng) -> CartPose {
    CartPose {
        x: value(rng),
        y: value(rng),
        psi: value(rng),
    }
}

fn command(rng: &mut impl Rng) -> BaseCommand {
    match rng.random_range(0..4) {
        0 => BaseCommand::None,
        3 => BaseCommand::Rail(value(rng)),
        1 => BaseCommand::Wheels(WheelSpeeds {
            left: value(rng),
            right: value(rng),
        }),
        _ => BaseCommand::Body(BodyVelocity {
            vx: value(rng),
            vy: value(rng),
            omega: value(rng),
        }),
    }
}

/// A base with hand-set (unvalidated) public fields.
fn any_base(rng: &mut impl Rng) -> Base {
    match rng.random_range(0..4) {
        0 => Base::Fixed,
        3 => Base::Rail(RailBase {
            max_speed: value(rng),
        }),
        1 => Base::DiffDrive(DiffDriveCart {
            wheel_radius: value(rng),
            half_track: value(rng),
            mount_height: value(rng),
            offset: value(rng),
            max_wheel_speed: value(rng),
            ..DiffDriveCart::default()
        }),
        _ => Base::Omni(OmniBase {
            max_velocity: [value(rng), value(rng), value(rng)],
            mecanum: rng.random_bool(0.5).then(|| MecanumWheels {
                wheel_radius: value(rng),
                half_length: value(rng),
                half_width: value(rng),
                max_wheel_speed: value(rng),
            }),
        }),
    }
}

/// Every public base function with random inputs: each call must return.
#[test]
fn base_functions_never_panic_on_random_input() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(20);
    for _ in 0..50_000 {
        let base = any_base(&mut rng);
        let (from, to) = (pose(&mut rng), pose(&mut rng));
        let sc = (value(&mut rng), value(&mut rng));
        let ts = value(&mut rng);
        let _ = base.validated();
        let _ = base.reach(ts);
        let _ = base.project(from, sc, to, ts);
        let _ = base.project_limited(from, sc, to, ts, command(&mut rng), value(&mut rng));
        let _ = base.reach_of_change(ts, value(&mut rng));
        let _ = base.integrate(
            from,
            [value(&mut rng), value(&mut rng), value(&mut rng)],
            ts,
        );
        let (mut lin, mut ang) = ([Vector3::zeros(); 3], [Vector3::zeros(); 3]);
        let _ = base.jacobian_columns(from, &vector(&mut rng), &mut lin, &mut ang);
        let _ = base.can_reach(from, to, ts, value(&mut rng));
        let _ = base.command_between(from, to, ts);
        match base {
            Base::DiffDrive(cart) => {
                let w = WheelSpeeds {
                    left: value(&mut rng),
                    right: value(&mut rng),
                };
                let _ = cart.clamped_wheels(from, sc, to, ts);
                let _ = cart.project_step(from, sc, to, ts);
                let _ = cart.integrate(from, w, ts);
                let _ = cart.wheel_speeds_between(from, to, ts);
                let _ = cart.step_residual(from, to);
                let _ = cart.wheel_speeds_within_limits(w);
                let _ = cart.velocity(value(&mut rng), w);
            }
            Base::Omni(o) => {
                let v = BodyVelocity {
                    vx: value(&mut rng),
                    vy: value(&mut rng),
                    omega: value(&mut rng),
                };
                let _ = o.limit(v);
                let _ = o.limit_change(v, WANTED, value(&mut rng));
                let _ = o.within_limits(v, value(&mut rng));
                let _ = OmniBase::integrate_from(from, sc, v, ts);
                let _ = OmniBase::velocity_between(from, to, ts);
            }
            Base::Rail(r) => {
                let _ = r.limit(value(&mut rng));
                let _ = RailBase::integrate_from(from, sc, value(&mut rng), ts);
                let _ = RailBase::speed_between(from, to, ts);
            }
            Base::Fixed => {}
        }
    }
}

fn obstacle(rng: &mut impl Rng) -> Option<Obstacle> {
    let r = value(rng);
    match rng.random_range(0..4) {
        0 => Sphere::new(vector(rng), r).ok().map(Into::into),
        1 => Capsule::new(vector(rng), vector(rng), r)
            .ok()
            .map(Into::into),
        2 => HalfSpace::new(vector(rng), r).ok().map(Into::into),
        _ => OrientedBox::new(vector(rng), vector(rng), Matrix3::identity())
            .ok()
            .map(Into::into),
    }
}

/// The robot's public functions (kinematics, states, collision) with random states, shapes
/// and slices of every length.
#[test]
fn robot_functions_never_panic_on_random_input() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(21);
    let robot: MobileManipulator<7> = iiwa14();
    let model = iiwa14_collision_model::<16>();
    let mut obstacles = Vec::new();
    for _ in 0..20_000 {
        let mut state = RobotState::<7>::default();
        for i in 0..10 {
            state.set(i, value(&mut rng));
        }
        let _ = robot.forward(&state);
        let _ = robot.forward_pose(&state);
        let mut cols = [Vector3::zeros(); 7];
        let mut frames = [Vector3::zeros(); 12];
        let _ = robot.frame_positions(&state, &mut frames[..rng.random_range(0..12)]);
        let _ = robot.admit_state(&state, value(&mut rng));
        let len = rng.random_range(0..12);
        let flat: Vec<f64> = (0..len).map(|_| value(&mut rng)).collect();
        let _ = robot.state_from_slice(&flat);
        let _ = robot.arm().joint_vector(&flat);
        let mut out = vec![0.0; len];
        robot.state_to_slice(&state, &mut out);
        let mut base_cols = [Vector3::zeros(); 3];
        let _ = robot.jacobian(&state, &mut cols, &mut base_cols);
        if rng.random_bool(0.2) || obstacles.len() > 8 {
            obstacles.clear();
        }
        if let Some(o) = obstacle(&mut rng) {
            obstacles.push(o);
        }
        let poses = robot.link_poses(&state);
        let _ = clearance(&model, &poses, &obstacles);
        let _ = clearance_at_least(&model, &poses, &obstacles, value(&mut rng));
        let _ = Joint::new(
            JointKind::Revolute,
            mm_kinematics::RigidTransform::from_xyz_rpy(
                [value(&mut rng), value(&mut rng), value(&mut rng)],
                [value(&mut rng), value(&mut rng), value(&mut rng)],
            ),
            vector(&mut rng),
            value(&mut rng),
            value(&mut rng),
            value(&mut rng),
        );
        let _ = DiffDriveCart::new(
            value(&mut rng),
            value(&mut rng),
            value(&mut rng),
            value(&mut rng),
            value(&mut rng),
        );
    }
}

#[test]
fn state_rows_past_their_length_read_zero_and_slice_empty() {
    let (x, y, psi) = ([1.0, 2.0], [3.0, 4.0], [0.5, 0.6]);
    let q = [&[0.1, 0.2][..]; 2];
    let rows = mm_kinematics::StateRows::<2> {
        x: &x,
        y: &y,
        psi: &psi,
        q,
    };
    assert_eq!(rows.state(1).cart.y, 4.0);
    // x[5] was an index past the row.
    assert_eq!(rows.state(5), RobotState::<2>::default());
    assert!(rows.slice(1, 9).is_empty());
    assert!(rows.slice(2, 1).is_empty());
    assert_eq!(rows.slice(1, 2).x, &[2.0]);
}
