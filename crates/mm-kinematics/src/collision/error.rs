//! The error type of obstacle and collision-model construction: `Copy`, no_std.

use core::fmt;

/// Which kind of shape a [`GeometryError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShapeKind {
    /// A [`Sphere`](super::Sphere).
    Sphere,
    /// A [`Capsule`](super::Capsule).
    Capsule,
    /// An [`OrientedBox`](super::OrientedBox).
    Box,
    /// A [`HalfSpace`](super::HalfSpace).
    HalfSpace,
    /// A [`Cylinder`](super::Cylinder).
    Cylinder,
}

impl ShapeKind {
    /// The shape's name as the Python bindings spell it.
    pub const fn name(self) -> &'static str {
        match self {
            ShapeKind::Sphere => "Sphere",
            ShapeKind::Capsule => "Capsule",
            ShapeKind::Box => "Box",
            ShapeKind::HalfSpace => "HalfSpace",
            ShapeKind::Cylinder => "Cylinder",
        }
    }
}

/// Which argument of a shape constructor a [`GeometryError`] is about; named as the
/// constructors' (and the Python classes') parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GeometryField {
    /// A sphere's or box's centre.
    Center,
    /// A sphere's, capsule's or cylinder's radius.
    Radius,
    /// A capsule's or cylinder's first end point.
    A,
    /// A capsule's or cylinder's second end point.
    B,
    /// A box's half extents.
    HalfExtents,
    /// A box's rotation matrix.
    Rotation,
    /// A half-space's normal.
    Normal,
    /// A half-space's offset.
    Offset,
}

impl GeometryField {
    /// The argument's name.
    pub const fn name(self) -> &'static str {
        match self {
            GeometryField::Center => "center",
            GeometryField::Radius => "radius",
            GeometryField::A => "a",
            GeometryField::B => "b",
            GeometryField::HalfExtents => "half_extents",
            GeometryField::Rotation => "rotation",
            GeometryField::Normal => "normal",
            GeometryField::Offset => "offset",
        }
    }
}

/// What is wrong with an obstacle, a robot collision shape or a collision model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GeometryError {
    /// A NaN or infinite number.
    NonFinite {
        /// The shape being built.
        shape: ShapeKind,
        /// The argument at fault.
        field: GeometryField,
    },
    /// A negative radius.
    NegativeRadius {
        /// The shape being built.
        shape: ShapeKind,
    },
    /// A cylinder whose end points coincide (it would have no axis).
    ZeroLength {
        /// The shape being built.
        shape: ShapeKind,
    },
    /// A box half extent that is zero or negative (a degenerate box).
    NonPositiveHalfExtent {
        /// The axis (0, 1, 2) of the box's own frame.
        axis: usize,
    },
    /// A half-space normal whose length is not 1 within 1e-9.
    NonUnitNormal {
        /// The length given.
        norm: f64,
    },
    /// A box rotation that is not orthonormal within 1e-6 (largest entry of `RᵀR − I`).
    NonOrthonormalRotation {
        /// The largest deviation found.
        deviation: f64,
    },
    /// A collision shape on a link the robot does not have.
    NoSuchLink {
        /// The link index asked for.
        link: usize,
        /// The robot's last link index (its number of joints).
        last: usize,
    },
    /// A self-collision pair naming a shape the model does not have.
    NoSuchShape {
        /// The shape index asked for.
        index: usize,
        /// The number of shapes in the model.
        len: usize,
    },
    /// A self-collision pair of shapes on the same or neighbouring links (which touch at
    /// their joint by construction), or one involving the cart and the arm base.
    AdjacentPair {
        /// First shape index.
        first: usize,
        /// Second shape index.
        second: usize,
    },
    /// A fixed-capacity container is full.
    Full {
        /// Its capacity.
        capacity: usize,
    },
    /// World poses of a robot with another number of links than the collision model's.
    ModelMismatch {
        /// The model's number of arm joints.
        model: usize,
        /// The poses' number of arm joints.
        poses: usize,
    },
}

impl fmt::Display for GeometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            GeometryError::NonFinite { shape, field } => {
                write!(f, "{}: {} must be finite", shape.name(), field.name())
            }
            GeometryError::NegativeRadius { shape } => {
                write!(f, "{}: radius must be non-negative", shape.name())
            }
            GeometryError::ZeroLength { shape } => {
                write!(f, "{}: a and b must differ", shape.name())
            }
            GeometryError::NonPositiveHalfExtent { axis } => {
                write!(f, "Box: half_extents[{axis}] must be positive")
            }
            GeometryError::NonUnitNormal { norm } => write!(
                f,
                "HalfSpace: normal must have unit length (within 1e-9), its length is {norm}"
            ),
            GeometryError::NonOrthonormalRotation { deviation } => write!(
                f,
                "Box: rotation must be orthonormal (within 1e-6), RᵀR − I reaches {deviation:e}"
            ),
            GeometryError::NoSuchLink { link, last } => write!(
                f,
                "collision shape on link {link}, but the robot's links are 0..={last} (0 = arm base)"
            ),
            GeometryError::NoSuchShape { index, len } => write!(
                f,
                "self-collision pair names shape {index}, but the model has {len} shapes"
            ),
            GeometryError::AdjacentPair { first, second } => write!(
                f,
                "self-collision pair ({first}, {second}): the shapes' links must be at least two apart"
            ),
            GeometryError::Full { capacity } => {
                write!(f, "capacity of {capacity} shapes or pairs exhausted")
            }
            GeometryError::ModelMismatch { model, poses } => write!(
                f,
                "the collision model is for a {model}-joint arm, the poses are of a {poses}-joint arm"
            ),
        }
    }
}

impl core::error::Error for GeometryError {}
