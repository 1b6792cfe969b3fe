//! The omnidirectional (holonomic) base: body-velocity limits, optional mecanum wheel limits,
//! and the exact one-tick motion of a constant body velocity.

use nalgebra::Vector3;

use super::pose::CartPose;
use crate::error::{Field, ModelError};
use crate::math::{clamp_symmetric, limit_or_zero, sin_cos, sinc_and_sin_cos};

/// Body-frame velocity of an omnidirectional base: forward, leftward (m/s) and turn rate
/// (rad/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyVelocity {
    /// Forward speed along the heading, m/s.
    pub vx: f64,
    /// Leftward speed, m/s.
    pub vy: f64,
    /// Turn rate, rad/s.
    pub omega: f64,
}

/// Mecanum wheels of an omnidirectional base (four wheels at (±l_x, ±l_y) from the
/// reference point, rollers at 45°), for the wheel-speed limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MecanumWheels {
    /// Wheel radius, m.
    pub wheel_radius: f64,
    /// Half the wheelbase l_x (front to back), m.
    pub half_length: f64,
    /// Half the track l_y (left to right), m.
    pub half_width: f64,
    /// Wheel-speed limit, rad/s, in both directions.
    pub max_wheel_speed: f64,
}

impl MecanumWheels {
    /// Wheel speeds (front-left, front-right, rear-left, rear-right), rad/s, for a body
    /// velocity (the standard inverse kinematics of a 45° mecanum base).
    pub fn wheel_speeds(&self, v: BodyVelocity) -> [f64; 4] {
        let k = self.half_length + self.half_width;
        let r = self.wheel_radius;
        [
            (v.vx - v.vy - k * v.omega) / r,
            (v.vx + v.vy + k * v.omega) / r,
            (v.vx + v.vy - k * v.omega) / r,
            (v.vx - v.vy + k * v.omega) / r,
        ]
    }
}

/// An omnidirectional (holonomic) base, e.g. the KUKA KMR or a Clearpath Ridgeback: it can
/// move along x, y and turn at once, within a box on its body velocity and, when given, the
/// speed limit of its mecanum wheels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OmniBase {
    /// Limits on |v_x| (m/s), |v_y| (m/s) and |ω| (rad/s).
    pub max_velocity: [f64; 3],
    /// Mecanum wheels whose speed limit also bounds the body velocity.
    pub mecanum: Option<MecanumWheels>,
}

impl OmniBase {
    /// A checked omnidirectional base with body-velocity limits only.
    pub fn new(max_vx: f64, max_vy: f64, max_omega: f64) -> Result<Self, ModelError> {
        Self {
            max_velocity: [max_vx, max_vy, max_omega],
            mecanum: None,
        }
        .validated()
    }

    /// The same base with mecanum wheel limits.
    pub fn with_mecanum(self, wheels: MecanumWheels) -> Result<Self, ModelError> {
        Self {
            mecanum: Some(wheels),
            ..self
        }
        .validated()
    }

    /// Checks every limit: finite and positive.
    pub fn validated(self) -> Result<Self, ModelError> {
        for v in self.max_velocity {
            positive(v, Field::MaxBaseVelocity)?;
        }
        if let Some(w) = self.mecanum {
            positive(w.wheel_radius, Field::WheelRadius)?;
            positive(w.max_wheel_speed, Field::MaxWheelSpeed)?;
            for v in [w.half_length, w.half_width] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(ModelError::InvalidCart {
                        field: Field::WheelGeometry,
                    });
                }
            }
        }
        Ok(self)
    }

    /// The body velocity, within the limits, nearest to `wanted` along its own direction:
    /// each entry clamped into its box, then the whole scaled down if a mecanum wheel would
    /// exceed its limit (scaling keeps the direction of motion, as a drive controller does).
    ///
    /// The fields are public, so the limits may not be [`validated`](Self::validated): a
    /// negative or NaN limit is taken as 0 (that entry, or with such a wheel limit the whole
    /// velocity, is stopped); it never panics.
    pub fn limit(&self, wanted: BodyVelocity) -> BodyVelocity {
        let [mx, my, mw] = self.max_velocity;
        let mut v = BodyVelocity {
            vx: clamp_symmetric(wanted.vx, mx),
            vy: clamp_symmetric(wanted.vy, my),
            omega: clamp_symmetric(wanted.omega, mw),
        };
        if let Some(w) = self.mecanum {
            let max_wheel = limit_or_zero(w.max_wheel_speed);
            let peak = w.wheel_speeds(v).iter().fold(0.0f64, |a, s| a.max(s.abs()));
            if peak > max_wheel {
                let s = max_wheel / peak;
                v = BodyVelocity {
                    vx: v.vx * s,
                    vy: v.vy * s,
                    omega: v.omega * s,
                };
            }
        }
        v
    }

    /// `wanted` moved towards `previous` so that the change keeps `max_change`: the change
    /// is scaled as a whole, measured on the mecanum wheel speeds when the base has them and
    /// on the body-velocity entries when not (see [`Base::project_limited`](super::Base::project_limited)). A negative or
    /// NaN `max_change` is taken as 0.
    pub fn limit_change(
        &self,
        wanted: BodyVelocity,
        previous: BodyVelocity,
        max_change: f64,
    ) -> BodyVelocity {
        let max_change = limit_or_zero(max_change);
        let change = BodyVelocity {
            vx: wanted.vx - previous.vx,
            vy: wanted.vy - previous.vy,
            omega: wanted.omega - previous.omega,
        };
        let peak = match self.mecanum {
            // The wheel speeds are linear in the body velocity: the change of the wheels is
            // the wheels of the change.
            Some(w) => w
                .wheel_speeds(change)
                .iter()
                .fold(0.0f64, |a, s| a.max(s.abs())),
            None => change.vx.abs().max(change.vy.abs()).max(change.omega.abs()),
        };
        if peak <= max_change {
            return wanted;
        }
        let s = max_change / peak;
        BodyVelocity {
            vx: previous.vx + s * change.vx,
            vy: previous.vy + s * change.vy,
            omega: previous.omega + s * change.omega,
        }
    }

    /// Whether `v` is within the limits (relative tolerance `tol`).
    pub fn within_limits(&self, v: BodyVelocity, tol: f64) -> bool {
        let [mx, my, mw] = self.max_velocity;
        let boxed = v.vx.abs() <= mx * (1.0 + tol)
            && v.vy.abs() <= my * (1.0 + tol)
            && v.omega.abs() <= mw * (1.0 + tol);
        boxed
            && self.mecanum.is_none_or(|w| {
                w.wheel_speeds(v)
                    .iter()
                    .all(|s| s.abs() <= w.max_wheel_speed * (1.0 + tol))
            })
    }

    /// Exact pose after `dt` with the body velocity held: the body turns at ω while moving
    /// at (v_x, v_y) in its own frame, Δp = dt·sinc(ωdt/2)·Rz(ψ + ωdt/2)·(v_x, v_y).
    pub fn integrate_from(
        pose: CartPose,
        (s0, c0): (f64, f64),
        v: BodyVelocity,
        dt: f64,
    ) -> CartPose {
        let half = 0.5 * v.omega * dt;
        let (sinc_half, (sh, ch)) = sinc_and_sin_cos(half);
        let (s_mid, c_mid) = (s0 * ch + c0 * sh, c0 * ch - s0 * sh);
        let (ax, ay) = (v.vx * dt * sinc_half, v.vy * dt * sinc_half);
        CartPose {
            x: pose.x + c_mid * ax - s_mid * ay,
            y: pose.y + s_mid * ax + c_mid * ay,
            psi: pose.psi + v.omega * dt,
        }
    }

    /// Inverse of [`integrate_from`](Self::integrate_from): the constant body velocity that
    /// carries `from` to `to` in `dt` (every planar step is one an omnidirectional base can
    /// make).
    pub fn velocity_between(from: CartPose, to: CartPose, dt: f64) -> BodyVelocity {
        let dpsi = to.psi - from.psi;
        let half = 0.5 * dpsi;
        let (sinc_half, _) = sinc_and_sin_cos(half);
        let (s_mid, c_mid) = sin_cos(from.psi + half);
        let (dx, dy) = (to.x - from.x, to.y - from.y);
        let scale = 1.0 / (dt * sinc_half);
        BodyVelocity {
            vx: (c_mid * dx + s_mid * dy) * scale,
            vy: (-s_mid * dx + c_mid * dy) * scale,
            omega: dpsi / dt,
        }
    }
}

// What `Base` asks of an omnidirectional base, one method per rule.
impl OmniBase {
    /// The reach box of one tick (see [`Base::reach`](super::Base::reach)).
    pub(super) fn reach(&self, ts: f64) -> [f64; 3] {
        let [mx, my, mw] = self.max_velocity;
        let planar = libm::hypot(mx, my) * ts;
        [planar, planar, mw * ts]
    }

    /// The pose one tick reaches nearest to `proposal`: the body velocity between the two,
    /// limited, integrated exactly (see [`Base::project`](super::Base::project)).
    #[inline]
    pub(super) fn project_step(
        &self,
        from: CartPose,
        sc: (f64, f64),
        proposal: CartPose,
        ts: f64,
    ) -> (CartPose, BodyVelocity) {
        let v = self.limit(OmniBase::velocity_between(from, proposal, ts));
        (OmniBase::integrate_from(from, sc, v, ts), v)
    }

    /// [`project_step`](Self::project_step) with the change from `previous` limited to
    /// `max_change` (already at least 0; see [`Base::project_limited`](super::Base::project_limited)).
    #[inline]
    pub(super) fn project_limited_step(
        &self,
        from: CartPose,
        sc: (f64, f64),
        proposal: CartPose,
        ts: f64,
        previous: BodyVelocity,
        max_change: f64,
    ) -> (CartPose, BodyVelocity) {
        let wanted = self.limit(OmniBase::velocity_between(from, proposal, ts));
        let v = self.limit(self.limit_change(wanted, previous, max_change));
        (OmniBase::integrate_from(from, sc, v, ts), v)
    }

    /// The terms of [`Base::reach_of_change`](super::Base::reach_of_change)'s bound: the
    /// largest change of speed |Δv| (m/s) and of turn rate |Δω| (rad/s) a command within
    /// `max_change` of the previous one makes, the top planar speed (m/s) and the reference
    /// point's distance from the turning centre (0: the base turns about it).
    pub(super) fn change_terms(&self, max_change: f64) -> (f64, f64, f64, f64) {
        let [mx, my, mw] = self.max_velocity;
        let (dv, domega) = match self.mecanum {
            // v_x, v_y = r/4·(±φ̇ sums), ω = r/(4k)·(±φ̇ sum): each at most r·Δφ̇ (or r·Δφ̇/k).
            Some(w) => {
                let k = w.half_length + w.half_width;
                let r = w.wheel_radius;
                (
                    core::f64::consts::SQRT_2 * r * max_change,
                    if k > 0.0 { r * max_change / k } else { mw },
                )
            }
            None => (core::f64::consts::SQRT_2 * max_change, max_change),
        };
        (dv, domega.min(2.0 * mw), libm::hypot(mx, my), 0.0)
    }

    /// The tip Jacobian's three base columns, per unit (v_x, v_y, ω) (see
    /// [`Base::jacobian_columns`](super::Base::jacobian_columns)).
    pub(super) fn jacobian_columns(
        pose: CartPose,
        tip: &Vector3<f64>,
        linear: &mut [Vector3<f64>; 3],
        angular: &mut [Vector3<f64>; 3],
    ) -> usize {
        let (s, c) = sin_cos(pose.psi);
        linear[0] = Vector3::new(c, s, 0.0);
        linear[1] = Vector3::new(-s, c, 0.0);
        linear[2] = Vector3::new(-(tip.y - pose.y), tip.x - pose.x, 0.0);
        angular[0] = Vector3::zeros();
        angular[1] = Vector3::zeros();
        angular[2] = Vector3::z();
        3
    }
}

fn positive(v: f64, field: Field) -> Result<(), ModelError> {
    if !v.is_finite() {
        return Err(ModelError::NonFinite { joint: None, field });
    }
    if v <= 0.0 {
        return Err(ModelError::InvalidCart { field });
    }
    Ok(())
}
