//! The built-in KUKA LBR iiwa 14 R820 (base → flange), as data: no parsing, usable in no_std.
//!
//! The numbers are those of the Drake model `iiwa14_no_collision.urdf` (chain `base` →
//! `iiwa_link_ee`, the flange frame 0.045 m above link 7), written here as the same decimal
//! literals so that the built-in chain equals the parsed one.

use crate::cart::DiffDriveCart;
use crate::chain::{ChainBuilder, SerialChain};
use crate::joint::{Joint, JointKind};
use crate::math::RigidTransform;
use crate::robot::MobileManipulator;
use nalgebra::Vector3;

/// Number of joints of the iiwa14.
pub const IIWA14_DOF: usize = 7;

/// Joint names, as in the Drake URDF.
pub const IIWA14_JOINT_NAMES: [&str; IIWA14_DOF] = [
    "iiwa_joint_1",
    "iiwa_joint_2",
    "iiwa_joint_3",
    "iiwa_joint_4",
    "iiwa_joint_5",
    "iiwa_joint_6",
    "iiwa_joint_7",
];

/// What each joint's drive can give, rad/s²: half the acceleration its drive (the Drake
/// URDF's effort limit, after the largest gravity torque) gives when every joint it is coupled
/// to accelerates at the same rate, in the worst of 2000 random configurations, rounded down
/// to 0.1. The other half is left for a servo's corrections and the base's acceleration.
/// Derived from the URDF's inertials and rotor inertias by
/// `python -c "import baornn, baornn.sim; print(baornn.sim.acceleration_limits(baornn.iiwa14()))"`
/// (checked by `python/tests/test_sim.py`); the default acceleration limits of the Python
/// settings are these, capped at 40 rad/s².
pub const IIWA14_MAX_ACCELERATION: [f64; IIWA14_DOF] =
    [22.0, 15.9, 25.4, 20.9, 214.7, 78.5, 4344.3];

// The Drake file's own decimals (not FRAC_PI_2/PI): the built-in chain must equal the parsed one.
#[allow(clippy::approx_constant)]
const HALF_PI: f64 = 1.570796326794897;
#[allow(clippy::approx_constant)]
const PI: f64 = 3.141592653589793;

/// (origin xyz, origin rpy, lower, upper, velocity) per joint; every axis is +z.
#[allow(clippy::type_complexity)]
const JOINTS: [([f64; 3], [f64; 3], f64, f64, f64); IIWA14_DOF] = [
    (
        [0.0, 0.0, 0.1575],
        [0.0, 0.0, 0.0],
        -2.96705972839,
        2.96705972839,
        1.4835298641951802,
    ),
    (
        [0.0, 0.0, 0.2025],
        [HALF_PI, 0.0, PI],
        -2.09439510239,
        2.09439510239,
        1.4835298641951802,
    ),
    (
        [0.0, 0.2045, 0.0],
        [HALF_PI, 0.0, PI],
        -2.96705972839,
        2.96705972839,
        1.7453292519943295,
    ),
    (
        [0.0, 0.0, 0.2155],
        [HALF_PI, 0.0, 0.0],
        -2.09439510239,
        2.09439510239,
        1.3089969389957472,
    ),
    (
        [0.0, 0.1845, 0.0],
        [-HALF_PI, PI, 0.0],
        -2.96705972839,
        2.96705972839,
        2.2689280275926285,
    ),
    (
        [0.0, 0.0, 0.2155],
        [HALF_PI, 0.0, 0.0],
        -2.09439510239,
        2.09439510239,
        2.356194490192345,
    ),
    (
        [0.0, 0.081, 0.0],
        [-HALF_PI, PI, 0.0],
        -3.05432619099,
        3.05432619099,
        2.356194490192345,
    ),
];

/// Link 7 to the flange (`tool0_joint` in the Drake file).
const FLANGE: ([f64; 3], [f64; 3]) = ([0.0, 0.0, 0.045], [0.0, -HALF_PI, 0.0]);

/// The iiwa14 arm, base → flange, in a chain of capacity `N ≥ 7`.
///
/// # Panics
/// Never for `N ≥ 7`; a smaller `N` is rejected at compile time.
#[allow(
    clippy::expect_used,
    reason = "built-in constant data, built by the tests"
)]
pub fn iiwa14_chain<const N: usize>() -> SerialChain<N> {
    const { assert!(N >= IIWA14_DOF, "the iiwa14 needs a capacity of at least 7") };
    let mut b = ChainBuilder::<N>::new();
    for (xyz, rpy, lower, upper, velocity) in JOINTS {
        let joint = Joint::new(
            JointKind::Revolute,
            RigidTransform::from_xyz_rpy(xyz, rpy),
            Vector3::z(),
            lower,
            upper,
            velocity,
        );
        // The data above is valid, so these cannot fail; `expect` documents that.
        b.joint(joint.expect("built-in iiwa14 joint data is valid"));
    }
    b.fixed(RigidTransform::from_xyz_rpy(FLANGE.0, FLANGE.1));
    b.build().expect("built-in iiwa14 chain is valid")
}

/// The iiwa14 on the default [`DiffDriveCart`] (r = 0.1 m, R = 0.25 m, L = 0.4 m, d = 0,
/// φ̇_max = 10 rad/s, arm at the reference point; chosen, the paper gives no cart numbers).
#[allow(
    clippy::expect_used,
    reason = "built-in constant data, built by the tests"
)]
pub fn iiwa14<const N: usize>() -> MobileManipulator<N> {
    MobileManipulator::new(DiffDriveCart::default(), iiwa14_chain()).expect("default cart is valid")
}
