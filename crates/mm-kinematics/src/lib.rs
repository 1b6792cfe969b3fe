//! Kinematics of a redundant mobile manipulator: a serial arm on a base (fixed, a
//! differential-drive cart, omnidirectional, or a carriage on a linear rail).
//!
//! - [`SerialChain`]: up to `N` movable joints (revolute, continuous, prismatic) with fixed
//!   joints folded in; tip position and pose, frame positions, position Jacobian.
//! - [`DiffDriveCart`]: the cart of eq. (7), its inverse, an exact one-tick integration and
//!   the nonholonomic constraint of eq. (8).
//! - [`Base`]: fixed, [`DiffDriveCart`], [`OmniBase`] or [`RailBase`]; what one tick reaches
//!   and commands.
//! - [`MobileManipulator`]: arm and base together, F(Θ) = [x̄, ȳ, 0]ᵀ + Rz(ψ̄)·(mount·f(θ))
//!   (eq. 2, whose mount is the cart height L).
//! - [`iiwa14()`]: the KUKA LBR iiwa 14 R820 on the default cart, built in.
//! - [`collision`]: obstacles, the robot's collision model and the clearance between them.
//! - With the `urdf` feature (default), chains are read from URDF by base and tip link
//!   ([`UrdfChain`]), and whole robots by tip link ([`UrdfRobot`]: mount, links by name,
//!   collision primitives and the base the file describes).
//!
//! The core is `#![no_std]` and never allocates; fixed capacities are const generics.
//!
//! ```
//! use mm_kinematics::prelude::*;
//!
//! let robot: MobileManipulator<7> = iiwa14();
//! let tip = robot.forward(&robot.home());
//! // Arm straight up on a 0.4 m cart: the flange is 0.4 + 1.306 m above the ground.
//! assert!((tip.z - 1.706).abs() < 1e-9);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![cfg_attr(
    not(test),
    deny(
        clippy::panic,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

pub mod base;
pub mod batch;
/// The differential-drive cart (eq. 7 of the paper) and the planar pose every base shares,
/// gathered under one path; they are defined in [`base`] with the other base kinds.
pub mod cart {
    pub use crate::base::diff_drive::{BodyRates, CartMount, DiffDriveCart, WheelSpeeds};
    pub use crate::base::pose::{CartPose, CartVelocity};
}
pub mod chain;
pub mod collision;
pub mod error;
pub mod iiwa14;
pub mod joint;
pub mod links;
pub mod math;
pub mod robot;
pub mod simd;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use base::{Base, BaseCommand, BodyVelocity, MecanumWheels, OmniBase, RailBase};
pub use batch::{BatchError, PoseRows, StateRows, TipRows};
pub use cart::{BodyRates, CartMount, CartPose, CartVelocity, DiffDriveCart, WheelSpeeds};
pub use chain::{ChainBuilder, SerialChain};
pub use collision::{GeometryError, Obstacle};
pub use error::{Field, ModelError, NamedModelError};
pub use iiwa14::{iiwa14, iiwa14_chain, IIWA14_DOF, IIWA14_JOINT_NAMES, IIWA14_MAX_ACCELERATION};
pub use joint::{Joint, JointKind};
pub use math::RigidTransform;
pub use robot::{wrap_heading, MobileManipulator, PoseJacobian, RobotState, STATE_TOLERANCE};
pub use simd::Width;
#[cfg(feature = "urdf")]
pub use urdf::{
    BaseDescription, BaseKind, BaseNote, BaseOptions, CollisionGeometry, DiffDriveBase,
    LinkCollision, LinkRole, MecanumDescription, OmniBaseDescription, RobotLink, UrdfChain,
    UrdfError, UrdfErrorKind, UrdfRobot, WheelRadiusSource,
};

/// The types most users need.
pub mod prelude {
    pub use crate::base::{Base, BaseCommand, OmniBase, RailBase};
    pub use crate::cart::{CartPose, DiffDriveCart, WheelSpeeds};
    pub use crate::chain::SerialChain;
    pub use crate::error::ModelError;
    pub use crate::iiwa14::{iiwa14, iiwa14_chain};
    pub use crate::robot::{MobileManipulator, RobotState};
    #[cfg(feature = "urdf")]
    pub use crate::urdf::{UrdfChain, UrdfError};
}
