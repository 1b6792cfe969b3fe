//! The error type of model construction and checked evaluation, `Copy` so that no_std code can
//! return and store it freely.

use core::fmt;

/// Which field of a joint or cart a [`ModelError`] is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    /// A joint's origin translation (`xyz`).
    OriginXyz,
    /// A joint's origin rotation (`rpy`).
    OriginRpy,
    /// A joint's axis.
    Axis,
    /// A joint's lower position limit.
    Lower,
    /// A joint's upper position limit.
    Upper,
    /// A joint's velocity limit.
    Velocity,
    /// The cart's wheel radius `r`.
    WheelRadius,
    /// The cart's half wheel separation `R`.
    HalfTrack,
    /// The height `L` of the arm mount above the ground.
    MountHeight,
    /// The offset `d` of the reference point from the wheel axle.
    Offset,
    /// The wheel-speed limit `phi_max`.
    MaxWheelSpeed,
    /// The arm's mount pose on the cart.
    Mount,
    /// The tip frame after the last movable joint.
    Tip,
    /// A body-velocity limit of an omnidirectional base.
    MaxBaseVelocity,
    /// Half the wheelbase or track of mecanum wheels.
    WheelGeometry,
    /// A tool offset after the tip.
    Tool,
}

impl Field {
    /// The field's name as the docs and the URDF spell it.
    pub const fn name(self) -> &'static str {
        match self {
            Field::OriginXyz => "origin xyz",
            Field::OriginRpy => "origin rpy",
            Field::Axis => "axis",
            Field::Lower => "limit lower",
            Field::Upper => "limit upper",
            Field::Velocity => "limit velocity",
            Field::WheelRadius => "wheel radius r",
            Field::HalfTrack => "half wheel separation R",
            Field::MountHeight => "mount height L",
            Field::Offset => "reference offset d",
            Field::MaxWheelSpeed => "wheel-speed limit phi_max",
            Field::Mount => "mount pose",
            Field::Tip => "tip frame",
            Field::MaxBaseVelocity => "base velocity limit",
            Field::WheelGeometry => "mecanum half length or half width",
            Field::Tool => "tool offset",
        }
    }
}

/// What is wrong with a model or with an input handed to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModelError {
    /// A number is NaN or infinite where a finite one is required.
    NonFinite {
        /// Index of the movable joint (chain order), or `None` for cart and tip fields.
        joint: Option<usize>,
        /// The field at fault.
        field: Field,
    },
    /// A joint axis of (near) zero length.
    ZeroAxis {
        /// Index of the movable joint.
        joint: usize,
    },
    /// Lower limit above upper limit, or a negative velocity limit.
    InvalidLimits {
        /// Index of the movable joint.
        joint: usize,
    },
    /// A cart parameter out of its domain (for example a non-positive wheel radius).
    InvalidCart {
        /// The field at fault.
        field: Field,
    },
    /// More movable joints than the fixed capacity `N` of the model.
    TooManyJoints {
        /// The model's capacity.
        capacity: usize,
    },
    /// A chain without any movable joint.
    NoMovableJoints,
    /// A joint vector or state of the wrong length.
    DimensionMismatch {
        /// The length the model needs.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A non-finite entry in an input vector.
    NonFiniteInput {
        /// Index of the offending entry.
        index: usize,
    },
    /// A joint position beyond its limit by more than the tolerance.
    OutsideLimits {
        /// Index of the movable joint.
        joint: usize,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ModelError::NonFinite {
                joint: Some(j),
                field,
            } => write!(f, "joint {j}: {} is not finite", field.name()),
            ModelError::NonFinite { joint: None, field } => {
                write!(f, "{} is not finite", field.name())
            }
            ModelError::ZeroAxis { joint } => write!(f, "joint {joint}: axis has zero length"),
            ModelError::InvalidLimits { joint } => write!(
                f,
                "joint {joint}: limits are inconsistent (lower > upper or negative velocity)"
            ),
            ModelError::InvalidCart { field } => {
                write!(f, "cart: {} is out of range", field.name())
            }
            ModelError::TooManyJoints { capacity } => write!(
                f,
                "the chain has more movable joints than the model holds ({capacity})"
            ),
            ModelError::NoMovableJoints => write!(f, "the chain has no movable joint"),
            ModelError::DimensionMismatch { expected, found } => {
                write!(f, "expected {expected} values, got {found}")
            }
            ModelError::NonFiniteInput { index } => {
                write!(f, "input entry {index} is not finite")
            }
            ModelError::OutsideLimits { joint } => write!(
                f,
                "joint {joint}: position beyond its limit by more than the tolerance"
            ),
        }
    }
}

impl core::error::Error for ModelError {}
