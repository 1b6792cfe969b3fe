//! The planar pose every base kind shares: where the base's reference point is and which
//! way it faces, and its time derivative.

/// Planar pose of the cart's reference point P: position (m) and heading ψ (rad, unwrapped).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CartPose {
    /// x of P in the world, metres.
    pub x: f64,
    /// y of P in the world, metres.
    pub y: f64,
    /// Heading ψ, radians; not wrapped, so that it stays continuous along a run.
    pub psi: f64,
}

/// Time derivative of a [`CartPose`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CartVelocity {
    /// ẋ, m/s.
    pub x: f64,
    /// ẏ, m/s.
    pub y: f64,
    /// ψ̇, rad/s.
    pub psi: f64,
}
