//! Obstacles, the robot's collision model and the clearance between them: no_std, no heap.
//!
//! - [`Sphere`], [`Capsule`], [`OrientedBox`], [`Cylinder`], [`HalfSpace`]: checked primitives; an
//!   [`Obstacle`] is any of them, held by the caller in a slice or an [`ObstacleSet`].
//! - [`CollisionModel`]: spheres and capsules on the robot's bodies ([`Body`]), with
//!   optional self-collision pairs; [`iiwa14_collision_model`] is the built-in one.
//! - [`MobileManipulator::link_poses`](crate::MobileManipulator::link_poses): the world poses
//!   of the bodies for a state; [`clearance`] the smallest signed distance between the
//!   robot's shapes and the obstacles (and between self-collision pairs), with the pair that
//!   attains it; [`clearance_at_least`] the same decided against a threshold, stopping early
//!   (what a solver's admissibility test needs).
//!
//! # In a solver
//!
//! Per tick, `c0 = clearance(&model, &robot.link_poses(&current), obstacles)?.distance` and
//! `threshold = margin.min(c0)`; per candidate state `s`,
//! `clearance_at_least(&model, &robot.link_poses(&s), obstacles, threshold)?` decides
//! admissibility. It agrees exactly with `clearance(..).distance >= threshold` (the same
//! formulas, and true lower bounds in the broad phase), so the current state is always
//! admissible against its own clearance, and a state below the margin can only be left for
//! one with at least as much clearance.
//!
//! Distances are exact for every primitive pair (a cylinder's to the rounding of a
//! one-dimensional search; see [`distance`], also for what a negative value means). Bound tests skip pairs that cannot beat the smallest distance found so far (or the
//! threshold); they are true lower bounds with a margin for rounding, so the result is
//! unchanged by them, bit for bit.
//!
//! ```
//! use mm_kinematics::collision::{
//!     clearance, clearance_at_least, iiwa14_collision_model, ClearancePair, HalfSpace, Obstacle,
//!     Sphere,
//! };
//! use mm_kinematics::iiwa14;
//! use nalgebra::Vector3;
//!
//! let robot = iiwa14::<7>();
//! let model = iiwa14_collision_model::<8>();
//! let obstacles = [
//!     Obstacle::from(HalfSpace::new(Vector3::z(), 0.1)?), // a floor 10 cm up
//!     Obstacle::from(Sphere::new(Vector3::new(0.6, 0.0, 1.0), 0.1)?),
//! ];
//! let poses = robot.link_poses(&robot.home());
//! let c = clearance(&model, &poses, &obstacles)?;
//! // Arm straight up: the lowest shape, link 0's capsule, is 0.136 m above that floor.
//! assert!((c.distance - 0.136).abs() < 1e-12);
//! assert_eq!(c.pair, Some(ClearancePair::Obstacle { shape: 0, obstacle: 0 }));
//! // What a solver asks of each candidate.
//! assert!(clearance_at_least(&model, &poses, &obstacles, 0.05)?);
//! # Ok::<(), mm_kinematics::GeometryError>(())
//! ```

mod broad;
mod chain;
pub mod distance;
mod error;
mod model;
mod shapes;
mod witness;

pub use error::{GeometryError, GeometryField, ShapeKind};
pub use model::{
    default_cart_footprint, iiwa14_collision_model, Body, CollisionModel, LinkGeometry, LinkPoses,
    RobotShape, IIWA14_DRAKE_CYLINDERS, IIWA14_PADDING, IIWA14_SHAPES, IIWA14_WRIST_CAPSULES,
};
pub use shapes::{
    Capsule, Cylinder, HalfSpace, Obstacle, ObstacleSet, OrientedBox, Sphere, NORMAL_TOLERANCE,
    ROTATION_TOLERANCE,
};
pub use witness::{self_witnesses, witnesses, SelfWitness, Witness};

use broad::{dispatch_pass, world_cores, WorldCore};

/// Which two shapes are closest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ClearancePair {
    /// Robot shape `shape` (index in the model) and obstacle `obstacle` (index in the slice).
    Obstacle {
        /// Index of the robot shape.
        shape: usize,
        /// Index of the obstacle.
        obstacle: usize,
    },
    /// Two robot shapes of a self-collision pair.
    SelfCollision {
        /// Index of the first shape.
        first: usize,
        /// Index of the second shape.
        second: usize,
    },
}

/// The smallest signed distance and where it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clearance {
    /// Metres; `+inf` when there is nothing to check.
    pub distance: f64,
    /// The pair attaining it, `None` when there is nothing to check.
    pub pair: Option<ClearancePair>,
}

/// The smallest signed distance between the model's shapes placed at `poses` and the
/// obstacles, and between the model's self-collision pairs; with the pair attaining it.
/// Errors only when `poses` are of a robot with another number of joints than the model.
///
/// Equal, bit for bit and pair for pair, to the minimum of [`distance::core_obstacle`] over
/// every (shape, obstacle) pair and of the capsule–capsule distance over the self-collision
/// pairs, taken in this order: half-spaces, then the other obstacles (each in slice order,
/// shapes in model order), then the self-collision pairs, the first pair attaining the
/// minimum winning a tie. A pair is computed exactly only when a cheap bound (squared, no
/// root, every shape against one obstacle at once) does not put it above the smallest
/// value found so far.
pub fn clearance<const N: usize, const C: usize>(
    model: &CollisionModel<C>,
    poses: &LinkPoses<N>,
    obstacles: &[Obstacle],
) -> Result<Clearance, GeometryError> {
    dispatch_pass::<false, N, C>(model, poses, obstacles, f64::INFINITY)
}

/// Whether the clearance is at least `threshold`, exactly as
/// `clearance(..)?.distance >= threshold` decides it (the same values), but stopping at the
/// first pair below it and computing exactly only the pairs whose bounds do not clear it.
/// A NaN threshold is never met.
pub fn clearance_at_least<const N: usize, const C: usize>(
    model: &CollisionModel<C>,
    poses: &LinkPoses<N>,
    obstacles: &[Obstacle],
    threshold: f64,
) -> Result<bool, GeometryError> {
    if threshold.is_nan() {
        // The model still has to fit the poses: the same error as without a threshold.
        world_cores(model, poses, &mut [WorldCore::EMPTY; C])?;
        return Ok(false);
    }
    Ok(
        dispatch_pass::<true, N, C>(model, poses, obstacles, threshold)?
            .pair
            .is_none(),
    )
}
