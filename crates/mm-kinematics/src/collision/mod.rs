//! Obstacles, the robot's collision model and the clearance between them: no_std, no heap.
//!
//! - [`Sphere`], [`Capsule`], [`OrientedBox`], [`HalfSpace`]: checked primitives; an
//!   [`Obstacle`] is any of them, held by the caller in a slice or an [`ObstacleSet`].
//! - [`CollisionModel`]: spheres and capsules on the robot's bodies ([`Body`]), with
//!   optional self-collision pairs; [`iiwa14_collision_model`] is the built-in one.
//! - [`MobileManipulator::link_poses`](crate::MobileManipulator::link_poses): the world poses
//!   of the bodies for a state; [`clearance`] the smallest signed distance between the
//!   robot's shapes and the obstacles (and between self-collision pairs), with the pair that
//!   attains it; [`clearance_at_least`] the same decided against a threshold, stopping early
//!   (what a solver's admissibility test needs).
//!
//! Distances are exact for every primitive pair (see [`distance`] for what a negative value
//! means). A bounding-sphere test skips pairs that cannot beat the smallest distance found so
//! far (or the threshold); it is a true lower bound, so the result is unchanged by it.
//!
//! ```
//! use mm_kinematics::collision::{clearance, iiwa14_collision_model, HalfSpace, Obstacle, Sphere};
//! use mm_kinematics::iiwa14;
//! use nalgebra::Vector3;
//!
//! let robot = iiwa14::<7>();
//! let model = iiwa14_collision_model::<8>();
//! let obstacles = [
//!     Obstacle::from(HalfSpace::new(Vector3::z(), 0.0)?),
//!     Obstacle::from(Sphere::new(Vector3::new(0.6, 0.0, 1.0), 0.1)?),
//! ];
//! let poses = robot.link_poses(&robot.home());
//! let c = clearance(&model, &poses, &obstacles)?;
//! assert!(c.distance > 0.3 && c.distance < 0.5);
//! # Ok::<(), mm_kinematics::GeometryError>(())
//! ```

pub mod distance;
mod error;
mod model;
mod shapes;

use nalgebra::Vector3;

pub use error::{GeometryError, GeometryField, ShapeKind};
pub use model::{
    default_cart_footprint, iiwa14_collision_model, Body, CollisionModel, LinkGeometry, LinkPoses,
    RobotShape, IIWA14_DRAKE_CYLINDERS, IIWA14_PADDING, IIWA14_SHAPES, IIWA14_WRIST_CAPSULES,
};
pub use shapes::{
    Capsule, HalfSpace, Obstacle, ObstacleSet, OrientedBox, Sphere, NORMAL_TOLERANCE,
    ROTATION_TOLERANCE,
};

use distance::{core_obstacle, segment_segment_sq};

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

/// A robot shape in the world, with its bounding sphere.
#[derive(Clone, Copy)]
struct WorldCore {
    a: Vector3<f64>,
    b: Vector3<f64>,
    radius: f64,
    centre: Vector3<f64>,
    bound: f64,
}

impl WorldCore {
    const EMPTY: Self = Self {
        a: Vector3::new(0.0, 0.0, 0.0),
        b: Vector3::new(0.0, 0.0, 0.0),
        radius: 0.0,
        centre: Vector3::new(0.0, 0.0, 0.0),
        bound: 0.0,
    };
}

fn world_cores<const N: usize, const C: usize>(
    model: &CollisionModel<C>,
    poses: &LinkPoses<N>,
) -> Result<[WorldCore; C], GeometryError> {
    if model.dof() != poses.dof() {
        return Err(GeometryError::ModelMismatch {
            model: model.dof(),
            poses: poses.dof(),
        });
    }
    let mut out = [WorldCore::EMPTY; C];
    for ((o, shape), core) in out.iter_mut().zip(model.shapes()).zip(model.cores()) {
        // `push` checked the link against the model's dof, which equals the poses'.
        let Some(t) = poses.get(shape.body) else {
            return Err(GeometryError::ModelMismatch {
                model: model.dof(),
                poses: poses.dof(),
            });
        };
        let a = t.transform_point(&core.a());
        let b = if core.half_length() == 0.0 {
            a
        } else {
            t.transform_point(&core.b())
        };
        *o = WorldCore {
            a,
            b,
            radius: core.radius(),
            centre: (a + b) * 0.5,
            bound: core.half_length() + core.radius(),
        };
    }
    Ok(out)
}

/// Whether two bounding spheres `bounds` (sum of radii) apart by `dist2` (squared centre
/// distance) could hold a pair closer than `limit`: their distance is at least
/// `√dist2 − bounds`.
#[inline(always)]
fn may_be_below(dist2: f64, bounds: f64, limit: f64) -> bool {
    let k = limit + bounds;
    k > 0.0 && dist2 < k * k
}

/// Calls `visit(distance, pair)` for every pair that could be below `limit()` (re-read after
/// each call); `visit` returns `false` to stop.
#[inline(always)]
fn for_each_pair<const C: usize>(
    model: &CollisionModel<C>,
    world: &[WorldCore],
    obstacles: &[Obstacle],
    mut limit: impl FnMut() -> f64,
    mut visit: impl FnMut(f64, ClearancePair) -> bool,
) {
    // Half-spaces first: exact, two dot products a shape, and often the floor is closest.
    for (k, o) in obstacles.iter().enumerate() {
        if let Obstacle::HalfSpace(hs) = o {
            let n = hs.normal();
            for (i, w) in world.iter().enumerate() {
                let d = n.dot(&w.a).min(n.dot(&w.b)) - hs.offset() - w.radius;
                let pair = ClearancePair::Obstacle {
                    shape: i,
                    obstacle: k,
                };
                if d < limit() && !visit(d, pair) {
                    return;
                }
            }
        }
    }
    for (k, o) in obstacles.iter().enumerate() {
        let Some((centre, bound)) = o.bounding_sphere() else {
            continue;
        };
        for (i, w) in world.iter().enumerate() {
            if !may_be_below((w.centre - centre).norm_squared(), w.bound + bound, limit()) {
                continue;
            }
            let d = core_obstacle(&w.a, &w.b, w.radius, o);
            let pair = ClearancePair::Obstacle {
                shape: i,
                obstacle: k,
            };
            if d < limit() && !visit(d, pair) {
                return;
            }
        }
    }
    for (i, wi) in world.iter().enumerate() {
        let mut mask = model.pair_mask(i);
        while mask != 0 {
            let j = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let wj = &world[j];
            if !may_be_below(
                (wi.centre - wj.centre).norm_squared(),
                wi.bound + wj.bound,
                limit(),
            ) {
                continue;
            }
            let d =
                libm::sqrt(segment_segment_sq(&wi.a, &wi.b, &wj.a, &wj.b)) - wi.radius - wj.radius;
            let pair = ClearancePair::SelfCollision {
                first: i,
                second: j,
            };
            if d < limit() && !visit(d, pair) {
                return;
            }
        }
    }
}

/// The smallest signed distance between the model's shapes placed at `poses` and the
/// obstacles, and between the model's self-collision pairs; with the pair attaining it.
/// Errors only when `poses` are of a robot with another number of joints than the model.
pub fn clearance<const N: usize, const C: usize>(
    model: &CollisionModel<C>,
    poses: &LinkPoses<N>,
    obstacles: &[Obstacle],
) -> Result<Clearance, GeometryError> {
    let world = world_cores(model, poses)?;
    let world = &world[..model.len()];
    let best = core::cell::Cell::new(Clearance {
        distance: f64::INFINITY,
        pair: None,
    });
    for_each_pair(
        model,
        world,
        obstacles,
        || best.get().distance,
        |distance, pair| {
            best.set(Clearance {
                distance,
                pair: Some(pair),
            });
            true
        },
    );
    Ok(best.get())
}

/// Whether the clearance is at least `threshold`: stops at the first pair below it and skips
/// every pair whose bounding spheres are `threshold` apart, so an admissible state costs
/// little more than its broad phase. A NaN threshold is never met.
pub fn clearance_at_least<const N: usize, const C: usize>(
    model: &CollisionModel<C>,
    poses: &LinkPoses<N>,
    obstacles: &[Obstacle],
    threshold: f64,
) -> Result<bool, GeometryError> {
    let world = world_cores(model, poses)?;
    if threshold.is_nan() {
        return Ok(false);
    }
    let mut ok = true;
    for_each_pair(
        model,
        &world[..model.len()],
        obstacles,
        || threshold,
        |_, _| {
            ok = false;
            false
        },
    );
    Ok(ok)
}
