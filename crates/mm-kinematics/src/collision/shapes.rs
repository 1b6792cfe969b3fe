//! The primitive shapes: spheres and capsules (robot and obstacles), oriented boxes,
//! cylinders and half-spaces (obstacles only), each built by a checked constructor so that every value of
//! these types is valid; and [`ObstacleSet`], caller-owned fixed-capacity storage.

use nalgebra::{Matrix3, Vector3};

use super::error::{GeometryError, GeometryField, ShapeKind};
use crate::math::RigidTransform;

/// Largest accepted deviation of a half-space normal's length from 1.
pub const NORMAL_TOLERANCE: f64 = 1e-9;
/// Largest accepted entry of `RᵀR − I` for a box rotation.
pub const ROTATION_TOLERANCE: f64 = 1e-6;

fn finite_vector(
    v: &Vector3<f64>,
    shape: ShapeKind,
    field: GeometryField,
) -> Result<(), GeometryError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(GeometryError::NonFinite { shape, field })
    }
}

fn radius_checked(radius: f64, shape: ShapeKind) -> Result<f64, GeometryError> {
    if !radius.is_finite() {
        return Err(GeometryError::NonFinite {
            shape,
            field: GeometryField::Radius,
        });
    }
    if radius < 0.0 {
        return Err(GeometryError::NegativeRadius { shape });
    }
    Ok(radius)
}

/// A ball: every point within `radius` of `center`. A zero radius is a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    center: Vector3<f64>,
    radius: f64,
}

impl Sphere {
    /// The point at the origin.
    pub(crate) const ORIGIN: Self = Self {
        center: Vector3::new(0.0, 0.0, 0.0),
        radius: 0.0,
    };

    /// A checked sphere: finite centre, finite non-negative radius.
    pub fn new(center: Vector3<f64>, radius: f64) -> Result<Self, GeometryError> {
        finite_vector(&center, ShapeKind::Sphere, GeometryField::Center)?;
        let radius = radius_checked(radius, ShapeKind::Sphere)?;
        Ok(Self { center, radius })
    }

    /// Centre, metres.
    pub fn center(&self) -> Vector3<f64> {
        self.center
    }

    /// Radius, metres.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The sphere moved by `t` (a rigid transform keeps it valid).
    pub fn transformed(&self, t: &RigidTransform) -> Self {
        Self {
            center: t.transform_point(&self.center),
            radius: self.radius,
        }
    }
}

/// A capsule: every point within `radius` of the segment `a`–`b`. `a == b` is allowed (it is
/// then a sphere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    a: Vector3<f64>,
    b: Vector3<f64>,
    radius: f64,
    /// |b − a| / 2, kept for the broad phase (rigid motions keep it).
    half_length: f64,
}

impl Capsule {
    /// The point at the origin.
    pub(crate) const ORIGIN: Self = Self {
        a: Vector3::new(0.0, 0.0, 0.0),
        b: Vector3::new(0.0, 0.0, 0.0),
        radius: 0.0,
        half_length: 0.0,
    };

    /// A checked capsule: finite end points, finite non-negative radius.
    pub fn new(a: Vector3<f64>, b: Vector3<f64>, radius: f64) -> Result<Self, GeometryError> {
        finite_vector(&a, ShapeKind::Capsule, GeometryField::A)?;
        finite_vector(&b, ShapeKind::Capsule, GeometryField::B)?;
        let radius = radius_checked(radius, ShapeKind::Capsule)?;
        Ok(Self {
            a,
            b,
            radius,
            half_length: 0.5 * (b - a).norm(),
        })
    }

    /// First end point of the core segment.
    pub fn a(&self) -> Vector3<f64> {
        self.a
    }

    /// Second end point of the core segment.
    pub fn b(&self) -> Vector3<f64> {
        self.b
    }

    /// Radius, metres.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Half the length of the core segment.
    pub fn half_length(&self) -> f64 {
        self.half_length
    }

    /// The capsule moved by `t`.
    pub fn transformed(&self, t: &RigidTransform) -> Self {
        Self {
            a: t.transform_point(&self.a),
            b: t.transform_point(&self.b),
            ..*self
        }
    }
}

impl From<Sphere> for Capsule {
    fn from(s: Sphere) -> Self {
        Self {
            a: s.center,
            b: s.center,
            radius: s.radius,
            half_length: 0.0,
        }
    }
}

/// A solid box: `center + rotation · p` for every `p` with `|p_i| ≤ half_extents_i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientedBox {
    center: Vector3<f64>,
    half_extents: Vector3<f64>,
    rotation: Matrix3<f64>,
    /// |half_extents|: the radius of the bounding sphere, kept for the broad phase.
    bound: f64,
}

impl OrientedBox {
    /// A checked box: finite centre, positive half extents, and an orthonormal rotation
    /// (columns: the box's axes in the world) within [`ROTATION_TOLERANCE`]. A reflection
    /// (determinant −1) describes the same solid and is accepted.
    pub fn new(
        center: Vector3<f64>,
        half_extents: Vector3<f64>,
        rotation: Matrix3<f64>,
    ) -> Result<Self, GeometryError> {
        finite_vector(&center, ShapeKind::Box, GeometryField::Center)?;
        finite_vector(&half_extents, ShapeKind::Box, GeometryField::HalfExtents)?;
        if !rotation.iter().all(|x| x.is_finite()) {
            return Err(GeometryError::NonFinite {
                shape: ShapeKind::Box,
                field: GeometryField::Rotation,
            });
        }
        if let Some(axis) = half_extents.iter().position(|&h| h <= 0.0) {
            return Err(GeometryError::NonPositiveHalfExtent { axis });
        }
        let deviation = (rotation.transpose() * rotation - Matrix3::identity()).amax();
        if deviation > ROTATION_TOLERANCE {
            return Err(GeometryError::NonOrthonormalRotation { deviation });
        }
        Ok(Self {
            center,
            half_extents,
            rotation,
            bound: half_extents.norm(),
        })
    }

    /// An axis-aligned box.
    pub fn axis_aligned(
        center: Vector3<f64>,
        half_extents: Vector3<f64>,
    ) -> Result<Self, GeometryError> {
        Self::new(center, half_extents, Matrix3::identity())
    }

    /// Centre, metres.
    pub fn center(&self) -> Vector3<f64> {
        self.center
    }

    /// Half the edge lengths along the box's own axes.
    pub fn half_extents(&self) -> Vector3<f64> {
        self.half_extents
    }

    /// The box's axes as the columns of a rotation matrix.
    pub fn rotation(&self) -> Matrix3<f64> {
        self.rotation
    }

    /// A world point in the box's own frame.
    #[inline]
    pub fn to_local(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.tr_mul(&(p - self.center))
    }
}

/// A solid cylinder with flat caps: every point whose projection on the axis `a`–`b` falls
/// between `a` and `b` and which lies within `radius` of that axis (a capsule without its
/// round ends: a post, a can, a table leg).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    a: Vector3<f64>,
    b: Vector3<f64>,
    radius: f64,
    /// (b − a) / |b − a|.
    axis: Vector3<f64>,
    /// |b − a| / 2.
    half_length: f64,
}

impl Cylinder {
    /// A checked cylinder: finite, distinct end points (the centres of its caps) and a
    /// finite non-negative radius.
    pub fn new(a: Vector3<f64>, b: Vector3<f64>, radius: f64) -> Result<Self, GeometryError> {
        finite_vector(&a, ShapeKind::Cylinder, GeometryField::A)?;
        finite_vector(&b, ShapeKind::Cylinder, GeometryField::B)?;
        let radius = radius_checked(radius, ShapeKind::Cylinder)?;
        let length = (b - a).norm();
        if !length.is_finite() {
            return Err(GeometryError::NonFinite {
                shape: ShapeKind::Cylinder,
                field: GeometryField::B,
            });
        }
        if length == 0.0 {
            return Err(GeometryError::ZeroLength {
                shape: ShapeKind::Cylinder,
            });
        }
        Ok(Self {
            a,
            b,
            radius,
            axis: (b - a) / length,
            half_length: 0.5 * length,
        })
    }

    /// Centre of the first cap.
    pub fn a(&self) -> Vector3<f64> {
        self.a
    }

    /// Centre of the second cap.
    pub fn b(&self) -> Vector3<f64> {
        self.b
    }

    /// Radius, metres.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Half the length along the axis, metres.
    pub fn half_length(&self) -> f64 {
        self.half_length
    }

    /// The unit axis, from `a` towards `b`.
    pub fn axis(&self) -> Vector3<f64> {
        self.axis
    }

    /// Centre, halfway between the caps.
    pub fn center(&self) -> Vector3<f64> {
        (self.a + self.b) * 0.5
    }

    /// A world point as (distance along the axis from the centre, distance from the axis).
    #[inline]
    pub fn to_axial(&self, p: &Vector3<f64>) -> (f64, f64) {
        let w = p - self.center();
        let z = w.dot(&self.axis);
        (z, (w - self.axis * z).norm())
    }

    /// The cylinder moved by `t` (a rigid transform keeps it valid).
    pub fn transformed(&self, t: &RigidTransform) -> Self {
        Self {
            a: t.transform_point(&self.a),
            b: t.transform_point(&self.b),
            axis: t.rotation * self.axis,
            ..*self
        }
    }
}

/// A half-space, the solid side of a plane: the points with `normal · x ≤ offset` are inside
/// (the obstacle), those with `normal · x ≥ offset` are free. A floor at height 0 is
/// `normal = (0, 0, 1)`, `offset = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace {
    normal: Vector3<f64>,
    offset: f64,
}

impl HalfSpace {
    /// A checked half-space: a finite unit normal (length 1 within [`NORMAL_TOLERANCE`]) and
    /// a finite offset.
    pub fn new(normal: Vector3<f64>, offset: f64) -> Result<Self, GeometryError> {
        finite_vector(&normal, ShapeKind::HalfSpace, GeometryField::Normal)?;
        if !offset.is_finite() {
            return Err(GeometryError::NonFinite {
                shape: ShapeKind::HalfSpace,
                field: GeometryField::Offset,
            });
        }
        let norm = normal.norm();
        if (norm - 1.0).abs() > NORMAL_TOLERANCE {
            return Err(GeometryError::NonUnitNormal { norm });
        }
        Ok(Self { normal, offset })
    }

    /// Unit normal, pointing to the free side.
    pub fn normal(&self) -> Vector3<f64> {
        self.normal
    }

    /// Offset of the boundary plane along the normal, metres.
    pub fn offset(&self) -> f64 {
        self.offset
    }
}

/// An obstacle in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Obstacle {
    /// A ball.
    Sphere(Sphere),
    /// A capsule (a pillar, a pipe).
    Capsule(Capsule),
    /// An oriented box (a table, a shelf).
    Box(OrientedBox),
    /// A half-space (a floor, a wall).
    HalfSpace(HalfSpace),
    /// A cylinder with flat caps (a post, a table leg).
    Cylinder(Cylinder),
}

impl Obstacle {
    /// A sphere that contains the obstacle (centre, radius), or `None` for a half-space.
    pub fn bounding_sphere(&self) -> Option<(Vector3<f64>, f64)> {
        match self {
            Obstacle::Sphere(s) => Some((s.center, s.radius)),
            Obstacle::Capsule(c) => Some(((c.a + c.b) * 0.5, c.half_length + c.radius)),
            Obstacle::Box(b) => Some((b.center, b.bound)),
            Obstacle::HalfSpace(_) => None,
            Obstacle::Cylinder(c) => Some((c.center(), libm::hypot(c.half_length, c.radius))),
        }
    }
}

impl From<Sphere> for Obstacle {
    fn from(s: Sphere) -> Self {
        Obstacle::Sphere(s)
    }
}

impl From<Capsule> for Obstacle {
    fn from(c: Capsule) -> Self {
        Obstacle::Capsule(c)
    }
}

impl From<OrientedBox> for Obstacle {
    fn from(b: OrientedBox) -> Self {
        Obstacle::Box(b)
    }
}

impl From<Cylinder> for Obstacle {
    fn from(c: Cylinder) -> Self {
        Obstacle::Cylinder(c)
    }
}

impl From<HalfSpace> for Obstacle {
    fn from(h: HalfSpace) -> Self {
        Obstacle::HalfSpace(h)
    }
}

/// Up to `K` obstacles in caller-owned storage (no heap). Move an obstacle between ticks by
/// replacing it through [`get_mut`](Self::get_mut); the clearance functions take
/// [`as_slice`](Self::as_slice), so a plain `&[Obstacle]` works as well.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleSet<const K: usize> {
    items: [Obstacle; K],
    len: usize,
}

/// Fills unused slots; never read.
const PLACEHOLDER: Obstacle = Obstacle::Sphere(Sphere::ORIGIN);

impl<const K: usize> Default for ObstacleSet<K> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const K: usize> ObstacleSet<K> {
    /// An empty set.
    pub const fn new() -> Self {
        Self {
            items: [PLACEHOLDER; K],
            len: 0,
        }
    }

    /// Appends an obstacle; [`GeometryError::Full`] (and nothing changed) when `K` are held.
    pub fn push(&mut self, obstacle: impl Into<Obstacle>) -> Result<usize, GeometryError> {
        if self.len == K {
            return Err(GeometryError::Full { capacity: K });
        }
        self.items[self.len] = obstacle.into();
        self.len += 1;
        Ok(self.len - 1)
    }

    /// Removes every obstacle.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Number of obstacles held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no obstacle is held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The obstacles.
    pub fn as_slice(&self) -> &[Obstacle] {
        &self.items[..self.len]
    }

    /// Iterates over the obstacles.
    pub fn iter(&self) -> core::slice::Iter<'_, Obstacle> {
        self.as_slice().iter()
    }

    /// Obstacle `i`, to be replaced (moved) between ticks.
    pub fn get_mut(&mut self, i: usize) -> Option<&mut Obstacle> {
        self.items[..self.len].get_mut(i)
    }
}
