//! Helpers shared by the integration tests (included with `mod common;`).
#![allow(dead_code)]

use baornn_core::prelude::*;
use mm_kinematics::{Base, CartPose, DiffDriveCart, MecanumWheels, OmniBase, RigidTransform};
use nalgebra::Vector3;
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
/// omnidirectional base with body-velocity limits, and one with mecanum wheel limits too.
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
    for base in [Base::Fixed, Base::Omni(omni), Base::Omni(mecanum)] {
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
