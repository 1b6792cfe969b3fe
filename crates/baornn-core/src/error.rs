//! The error type of the solvers and the tracking loop: `Copy`, no_std.

use core::fmt;

use mm_kinematics::{GeometryError, ModelError};

/// What is wrong with a call into the solvers; a call that returns an error changes nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CoreError {
    /// The target position has a NaN or infinite coordinate.
    NonFiniteTarget,
    /// Entry `index` of a state Θ = [x, y, ψ, θ1..θm] is NaN or infinite.
    NonFiniteState {
        /// Index into Θ.
        index: usize,
    },
    /// A joint of the given state is outside its position limits.
    StateOutsideLimits {
        /// Index of the joint (0-based, chain order).
        joint: usize,
    },
    /// A parameter is out of its domain.
    InvalidParameter {
        /// The parameter's name, as in the Rust structs and the Python keywords.
        name: &'static str,
    },
    /// The swarm size asked for exceeds the swarm capacity `S` of the PSO type.
    SwarmTooLarge {
        /// The requested size.
        requested: usize,
        /// The compile-time capacity.
        capacity: usize,
    },
    /// A solver made with `unseeded()` (for a `static`) was ticked before `reset`.
    Unseeded,
    /// A target rotation is not orthonormal within 1e-6 or has determinant −1.
    NotARotation,
    /// The objective needs a target orientation (pose or axis task) and the target has none.
    MissingRotation,
    /// An error from the kinematic model.
    Model(ModelError),
    /// An error from the collision geometry (e.g. a collision model made for an arm with
    /// another number of joints than the problem's robot).
    Geometry(GeometryError),
}

impl From<ModelError> for CoreError {
    fn from(e: ModelError) -> Self {
        CoreError::Model(e)
    }
}

impl From<GeometryError> for CoreError {
    fn from(e: GeometryError) -> Self {
        CoreError::Geometry(e)
    }
}

impl fmt::Display for CoreError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            CoreError::NonFiniteTarget => write!(f, "target has a non-finite coordinate"),
            CoreError::NonFiniteState { index } => {
                write!(f, "state entry {index} is not finite")
            }
            CoreError::StateOutsideLimits { joint } => {
                write!(
                    f,
                    "joint {joint} of the state is outside its position limits"
                )
            }
            CoreError::InvalidParameter { name } => match parameter_domain(name) {
                Some(domain) => write!(f, "parameter `{name}` is out of range: {domain}"),
                None => write!(f, "parameter `{name}` is out of range"),
            },
            CoreError::Unseeded => write!(
                f,
                "the solver has not been reset with parameters and a seed"
            ),
            CoreError::SwarmTooLarge {
                requested,
                capacity,
            } => write!(
                f,
                "swarm_size {requested} exceeds this solver's capacity of {capacity} particles"
            ),
            CoreError::NotARotation => write!(
                f,
                "target rotation is not orthonormal within 1e-6 (or is a reflection)"
            ),
            CoreError::MissingRotation => write!(
                f,
                "the pose and axis tasks need a target rotation and the target has none"
            ),
            CoreError::Model(e) => write!(f, "{e}"),
            CoreError::Geometry(e) => write!(f, "{e}"),
        }
    }
}

impl core::error::Error for CoreError {}

/// The valid values of a solver or trajectory parameter, as the `validated` checks of
/// [`BaornnParams`](crate::BaornnParams), [`PsoParams`](crate::PsoParams),
/// [`DlsParams`](crate::DlsParams) and [`PiecewiseLinear`](crate::PiecewiseLinear) accept
/// them (`tests/parameter_domains.rs` holds each one to its check), for the message of
/// [`CoreError::InvalidParameter`]; None for a name without an entry.
pub fn parameter_domain(name: &str) -> Option<&'static str> {
    Some(match name {
        "iterations" | "max_iterations" | "max_evaluations" => "must be an int >= 1",
        "kappa" | "c2" | "min_damping" | "singular_threshold" | "max_error_step"
        | "max_rotation_step" | "damper_gain" | "initial_joint_span" => "must be finite and > 0",
        "inertia_min" | "self_weight" | "social_weight" | "function_tolerance" | "damping"
        | "influence_distance" => "must be finite and >= 0",
        "inertia_max" => "must be finite and >= inertia_min",
        "swarm_size" => "must be an int >= 2",
        "min_neighbors_fraction" => "must be in (0, 1]",
        "stall_iterations" => "must be an int in [1, 63]",
        "joint_jerk" => "every entry must be > 0 (inf for none), with joint acceleration limits on",
        "t" => "sample times must be finite and strictly increasing",
        _ => return None,
    })
}
