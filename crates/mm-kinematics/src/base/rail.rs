//! The rail base: a carriage on a straight linear track (a gantry or a floor rail, common in
//! industrial cells). It moves only along the rail and never turns.
//!
//! The rail's direction is the base heading ψ, and ψ never changes, so the heading of the
//! initial state sets the rail for the whole run: from a pose (x, y, ψ) the carriage reaches
//! (x, y) + s·(cos ψ, sin ψ) with |s| ≤ v_max·Ts in one tick, ψ unchanged. The line the
//! base keeps is the one through the initial position along the initial heading. One tick
//! commands the carriage speed v (m/s) along that direction; the rail has no travel limits.

use nalgebra::Vector3;

use super::pose::CartPose;
use crate::error::{Field, ModelError};
use crate::math::{clamp_symmetric, limit_or_zero, sin_cos};

/// A carriage on a linear rail: it moves along its heading at a speed within ±`max_speed`
/// and never turns (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RailBase {
    /// Limit on the carriage speed |v| along the rail, m/s.
    pub max_speed: f64,
}

impl RailBase {
    /// A checked rail base with carriage-speed limit `max_speed` (m/s, finite and positive).
    pub fn new(max_speed: f64) -> Result<Self, ModelError> {
        Self { max_speed }.validated()
    }

    /// Checks the speed limit: finite and positive.
    pub fn validated(self) -> Result<Self, ModelError> {
        let field = Field::MaxBaseVelocity;
        if !self.max_speed.is_finite() {
            return Err(ModelError::NonFinite { joint: None, field });
        }
        if self.max_speed <= 0.0 {
            return Err(ModelError::InvalidCart { field });
        }
        Ok(self)
    }

    /// `v` clamped into ±`max_speed` (a negative or NaN limit, possible through the public
    /// field of a base not [`validated`](Self::validated), stops the carriage).
    pub fn limit(&self, v: f64) -> f64 {
        clamp_symmetric(v, self.max_speed)
    }

    /// Exact pose after `dt` at carriage speed `v` from `pose`, whose `(sin ψ, cos ψ)` is
    /// `(s, c)`: the carriage moves v·dt along the heading, which stays.
    pub fn integrate_from(pose: CartPose, (s, c): (f64, f64), v: f64, dt: f64) -> CartPose {
        let step = v * dt;
        CartPose {
            x: pose.x + c * step,
            y: pose.y + s * step,
            psi: pose.psi,
        }
    }

    /// The carriage speed whose step is nearest to `to`: the displacement from `from`
    /// projected on the rail direction, over `dt` (the least-squares speed; the component
    /// across the rail and any turn are what a rail cannot do).
    pub fn speed_between(from: CartPose, to: CartPose, dt: f64) -> f64 {
        let (s, c) = sin_cos(from.psi);
        (c * (to.x - from.x) + s * (to.y - from.y)) / dt
    }
}

// What `Base` asks of a rail base, one method per rule.
impl RailBase {
    /// The reach box of one tick (see [`Base::reach`](super::Base::reach)): the rail may
    /// point anywhere in the plane, so both |Δx| and |Δy| are bounded by v_max·Ts; ψ stays.
    pub(super) fn reach(&self, ts: f64) -> [f64; 3] {
        let planar = limit_or_zero(self.max_speed) * ts;
        [planar, planar, 0.0]
    }

    /// The pose one tick reaches nearest to `proposal`: the least-squares carriage speed,
    /// clamped into ±v_max, integrated (see [`Base::project`](super::Base::project)).
    #[inline]
    pub(super) fn project_step(
        &self,
        from: CartPose,
        sc: (f64, f64),
        proposal: CartPose,
        ts: f64,
    ) -> (CartPose, f64) {
        let v = self.limit(along(from, sc, proposal) / ts);
        (RailBase::integrate_from(from, sc, v, ts), v)
    }

    /// [`project_step`](Self::project_step) with the speed kept within `max_change` (at
    /// least 0) of `previous`, then within ±v_max (see
    /// [`Base::project_limited`](super::Base::project_limited)).
    #[inline]
    pub(super) fn project_limited_step(
        &self,
        from: CartPose,
        sc: (f64, f64),
        proposal: CartPose,
        ts: f64,
        previous: f64,
        max_change: f64,
    ) -> (CartPose, f64) {
        let wanted = self.limit(along(from, sc, proposal) / ts);
        let v = self.limit(previous + clamp_symmetric(wanted - previous, max_change));
        (RailBase::integrate_from(from, sc, v, ts), v)
    }

    /// The terms of [`Base::reach_of_change`](super::Base::reach_of_change)'s bound: the
    /// speed changes by at most `max_change` (and never by more than 2·v_max), it never
    /// turns, the top speed is v_max and the reference point is the turning centre.
    pub(super) fn change_terms(&self, max_change: f64) -> (f64, f64, f64, f64) {
        let v_max = limit_or_zero(self.max_speed);
        (max_change.min(2.0 * v_max), 0.0, v_max, 0.0)
    }

    /// The tip Jacobian's one base column, per unit carriage speed: the tip moves with the
    /// carriage along the rail and does not turn (see
    /// [`Base::jacobian_columns`](super::Base::jacobian_columns)).
    pub(super) fn jacobian_columns(
        pose: CartPose,
        linear: &mut [Vector3<f64>; 3],
        angular: &mut [Vector3<f64>; 3],
    ) -> usize {
        let (s, c) = sin_cos(pose.psi);
        linear[0] = Vector3::new(c, s, 0.0);
        angular[0] = Vector3::zeros();
        1
    }

    /// Whether one tick of `ts` carries `from` to `to`: the heading unchanged, the step on
    /// the rail within `tol` metres, the speed within v_max (relative `tol`).
    pub(super) fn can_step(&self, from: CartPose, to: CartPose, ts: f64, tol: f64) -> bool {
        let (s, c) = sin_cos(from.psi);
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        let across = -s * dx + c * dy;
        let v = (c * dx + s * dy) / ts;
        (to.psi - from.psi).abs() <= tol
            && across.abs() <= tol
            && v.abs() <= self.max_speed * (1.0 + tol)
    }
}

/// The displacement from `from` (whose `(sin ψ, cos ψ)` is `sc`) to `to` along the rail.
#[inline]
fn along(from: CartPose, (s, c): (f64, f64), to: CartPose) -> f64 {
    c * (to.x - from.x) + s * (to.y - from.y)
}
