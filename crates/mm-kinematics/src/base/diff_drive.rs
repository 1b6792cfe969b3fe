//! The differential-drive cart: wheel speeds to motion (eq. 7 of the paper), its inverse, an
//! exact one-tick integration, the nonholonomic constraint (eq. 8), and its projection of a
//! proposed pose onto the arcs one tick drives.

use nalgebra::Vector3;

use super::pose::{CartPose, CartVelocity};
use crate::error::{Field, ModelError};
use crate::math::{clamp_symmetric, clamp_unordered, sin_cos, sinc, sinc_and_sin_cos};

/// Angular speeds of the two wheels, rad/s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelSpeeds {
    /// Left wheel φ̇_L.
    pub left: f64,
    /// Right wheel φ̇_R.
    pub right: f64,
}

/// Forward speed `v` (m/s) and turn rate `ω` (rad/s) of the axle centre.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyRates {
    /// Forward speed along the heading, m/s.
    pub v: f64,
    /// Turn rate, rad/s.
    pub omega: f64,
}

/// Where the arm's base sits on the cart, relative to P at height `L`: a translation and a
/// yaw. Zero by default (the arm base at the reference point).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CartMount {
    /// Offset of the arm base from (P, height L) in the cart frame, metres.
    pub xyz: [f64; 3],
    /// Yaw of the arm base relative to the cart heading, radians.
    pub yaw: f64,
}

/// A differential-drive cart with the parameters of the paper's eq. (7).
///
/// The tracked reference point P lies a distance `d` ahead of the wheel-axle centre C along
/// the heading ψ. With body speed `v = r(φ̇R + φ̇L)/2` and turn rate `ω = r(φ̇R − φ̇L)/(2R)`:
///
/// ```text
/// ẋ = v cos ψ − d ω sin ψ,   ẏ = v sin ψ + d ω cos ψ,   ψ̇ = ω          (eq. 7)
/// h = ẋ sin ψ − ẏ cos ψ + d ψ̇ = 0                                    (eq. 8)
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffDriveCart {
    /// Wheel radius `r`, metres.
    pub wheel_radius: f64,
    /// Half the wheel separation, `R`, metres.
    pub half_track: f64,
    /// Height `L` of the arm mount above the ground, metres.
    pub mount_height: f64,
    /// Offset `d` of the reference point P ahead of the wheel axle, metres.
    pub offset: f64,
    /// Wheel-speed limit `φ̇_max`, rad/s, in both directions.
    pub max_wheel_speed: f64,
    /// Pose of the arm base on the cart.
    pub mount: CartMount,
}

impl Default for DiffDriveCart {
    /// The default cart: r = 0.1 m, R = 0.25 m, L = 0.4 m, d = 0, φ̇_max = 10 rad/s (1 m/s
    /// top speed), arm at P. The paper gives no cart numbers; these are chosen.
    fn default() -> Self {
        Self {
            wheel_radius: 0.1,
            half_track: 0.25,
            mount_height: 0.4,
            offset: 0.0,
            max_wheel_speed: 10.0,
            mount: CartMount::default(),
        }
    }
}

impl DiffDriveCart {
    /// A checked cart with the arm base at P.
    pub fn new(
        wheel_radius: f64,
        half_track: f64,
        mount_height: f64,
        offset: f64,
        max_wheel_speed: f64,
    ) -> Result<Self, ModelError> {
        Self {
            wheel_radius,
            half_track,
            mount_height,
            offset,
            max_wheel_speed,
            mount: CartMount::default(),
        }
        .validated()
    }

    /// The same cart with the arm base moved to `mount`.
    pub fn with_mount(self, mount: CartMount) -> Result<Self, ModelError> {
        Self { mount, ..self }.validated()
    }

    /// Checks every field: finite, `r`, `R` and `φ̇_max` positive.
    pub fn validated(self) -> Result<Self, ModelError> {
        let checks = [
            (self.wheel_radius, Field::WheelRadius, true),
            (self.half_track, Field::HalfTrack, true),
            (self.mount_height, Field::MountHeight, false),
            (self.offset, Field::Offset, false),
            (self.max_wheel_speed, Field::MaxWheelSpeed, true),
        ];
        for (value, field, positive) in checks {
            if !value.is_finite() {
                return Err(ModelError::NonFinite { joint: None, field });
            }
            if positive && value <= 0.0 {
                return Err(ModelError::InvalidCart { field });
            }
        }
        if !self.mount.xyz.iter().all(|v| v.is_finite()) || !self.mount.yaw.is_finite() {
            return Err(ModelError::NonFinite {
                joint: None,
                field: Field::Mount,
            });
        }
        Ok(self)
    }

    /// Top forward speed `r·φ̇_max`, m/s.
    pub fn max_speed(&self) -> f64 {
        self.wheel_radius * self.max_wheel_speed
    }

    /// `(v, ω)` of the axle centre for the given wheel speeds.
    #[inline]
    pub fn body_rates(&self, wheels: WheelSpeeds) -> BodyRates {
        let r = self.wheel_radius;
        BodyRates {
            v: 0.5 * r * (wheels.right + wheels.left),
            omega: 0.5 * r * (wheels.right - wheels.left) / self.half_track,
        }
    }

    /// Wheel speeds that realise `(v, ω)`.
    #[inline]
    pub fn wheel_speeds(&self, rates: BodyRates) -> WheelSpeeds {
        let turn = self.half_track * rates.omega;
        WheelSpeeds {
            left: (rates.v - turn) / self.wheel_radius,
            right: (rates.v + turn) / self.wheel_radius,
        }
    }

    /// Velocity of P for the given heading and wheel speeds (eq. 7).
    pub fn velocity(&self, psi: f64, wheels: WheelSpeeds) -> CartVelocity {
        let BodyRates { v, omega } = self.body_rates(wheels);
        let (s, c) = sin_cos(psi);
        let d = self.offset;
        CartVelocity {
            x: v * c - d * omega * s,
            y: v * s + d * omega * c,
            psi: omega,
        }
    }

    /// Inverse of [`velocity`](Self::velocity): the wheel speeds that give `velocity` at
    /// heading `psi`. Any side-slip component (which violates eq. 8) is ignored.
    pub fn wheel_speeds_for_velocity(&self, psi: f64, velocity: CartVelocity) -> WheelSpeeds {
        let (s, c) = sin_cos(psi);
        self.wheel_speeds(BodyRates {
            v: velocity.x * c + velocity.y * s,
            omega: velocity.psi,
        })
    }

    /// The nonholonomic constraint h of eq. (8); zero for every motion the cart can make.
    pub fn nonholonomic_residual(&self, psi: f64, velocity: CartVelocity) -> f64 {
        let (s, c) = sin_cos(psi);
        velocity.x * s - velocity.y * c + self.offset * velocity.psi
    }

    /// Exact pose after `dt` seconds with `wheels` held constant: the axle centre moves on a
    /// circular arc (a line when ω = 0), written in chord form so that ω → 0 is exact too.
    #[inline]
    pub fn integrate(&self, pose: CartPose, wheels: WheelSpeeds, dt: f64) -> CartPose {
        self.integrate_rates(pose, self.body_rates(wheels), dt)
    }

    /// As [`integrate`](Self::integrate), from body rates.
    #[inline]
    pub fn integrate_rates(&self, pose: CartPose, rates: BodyRates, dt: f64) -> CartPose {
        self.integrate_rates_from(pose, sin_cos(pose.psi), rates, dt)
    }

    /// As [`integrate_rates`](Self::integrate_rates), given `(sin ψ, cos ψ)` of the start
    /// pose: the mid and end headings then follow by angle addition with a short series for
    /// the small turn, which saves the solvers' projection a `sin_cos` per call.
    #[inline]
    pub fn integrate_rates_from(
        &self,
        pose: CartPose,
        (s0, c0): (f64, f64),
        rates: BodyRates,
        dt: f64,
    ) -> CartPose {
        let dpsi = rates.omega * dt;
        let half = 0.5 * dpsi;
        let (sinc_half, (sh, ch)) = sinc_and_sin_cos(half);
        let chord = rates.v * dt * sinc_half;
        let (s_mid, c_mid) = (s0 * ch + c0 * sh, c0 * ch - s0 * sh);
        let psi = pose.psi + dpsi;
        let d = self.offset;
        if d == 0.0 {
            return CartPose {
                x: pose.x + chord * c_mid,
                y: pose.y + chord * s_mid,
                psi,
            };
        }
        let (s1, c1) = (s_mid * ch + c_mid * sh, c_mid * ch - s_mid * sh);
        CartPose {
            x: pose.x + chord * c_mid + d * (c1 - c0),
            y: pose.y + chord * s_mid + d * (s1 - s0),
            psi,
        }
    }

    /// Axle-centre position of a pose.
    pub fn axle_centre(&self, pose: CartPose) -> [f64; 2] {
        let (s, c) = sin_cos(pose.psi);
        [pose.x - self.offset * c, pose.y - self.offset * s]
    }

    /// Inverse of [`integrate_rates`](Self::integrate_rates): the constant body rates that
    /// carry `from` to `to` in `dt`, if the step is one the cart can make (see
    /// [`step_residual`](Self::step_residual)).
    pub fn rates_between(&self, from: CartPose, to: CartPose, dt: f64) -> BodyRates {
        let dpsi = to.psi - from.psi;
        let [x0, y0] = self.axle_centre(from);
        let [x1, y1] = self.axle_centre(to);
        let (s_mid, c_mid) = sin_cos(from.psi + 0.5 * dpsi);
        let chord = (x1 - x0) * c_mid + (y1 - y0) * s_mid;
        BodyRates {
            v: chord / (dt * sinc(0.5 * dpsi)),
            omega: dpsi / dt,
        }
    }

    /// Inverse of [`integrate`](Self::integrate): wheel speeds that carry `from` to `to` in `dt`.
    pub fn wheel_speeds_between(&self, from: CartPose, to: CartPose, dt: f64) -> WheelSpeeds {
        self.wheel_speeds(self.rates_between(from, to, dt))
    }

    /// Side-slip of a finite step, metres: the component of the axle centre's displacement
    /// across the mean heading `ψ + Δψ/2`. Zero exactly when the step is an arc the wheels can
    /// drive (the discrete form of eq. 8).
    pub fn step_residual(&self, from: CartPose, to: CartPose) -> f64 {
        let dpsi = to.psi - from.psi;
        let [x0, y0] = self.axle_centre(from);
        let [x1, y1] = self.axle_centre(to);
        let (s_mid, c_mid) = sin_cos(from.psi + 0.5 * dpsi);
        (x1 - x0) * s_mid - (y1 - y0) * c_mid
    }

    /// Whether both wheel speeds are within `±φ̇_max` (with a relative tolerance for rounding).
    pub fn wheel_speeds_within_limits(&self, wheels: WheelSpeeds) -> bool {
        let lim = self.max_wheel_speed * (1.0 + 1e-12);
        wheels.left.abs() <= lim && wheels.right.abs() <= lim
    }

    /// The arm's mount as a rigid transform from the cart frame: height L plus the
    /// [`CartMount`] offset and yaw.
    pub fn mount_transform(&self) -> crate::math::RigidTransform {
        let [mx, my, mz] = self.mount.xyz;
        crate::math::RigidTransform::from_xyz_rpy(
            [mx, my, self.mount_height + mz],
            [0.0, 0.0, self.mount.yaw],
        )
    }

    /// Base of the arm in the world for a cart pose: `[x, y, L] + Rz(ψ)·mount`.
    pub fn arm_base_position(&self, pose: CartPose) -> Vector3<f64> {
        let (s, c) = sin_cos(pose.psi);
        let [mx, my, mz] = self.mount.xyz;
        Vector3::new(
            pose.x + c * mx - s * my,
            pose.y + s * mx + c * my,
            self.mount_height + mz,
        )
    }
}

impl DiffDriveCart {
    /// P_Ω on the cart pose: the proposed increment (Δx, Δy, Δψ) is mapped to the nearest
    /// body rates (v, ω) the cart can realise, by least squares at the current heading (the
    /// forward component gives v·Ts; the lateral one, which only an offset d ≠ 0 can
    /// produce, and Δψ share ω·Ts; one metre weighs as one radian); each wheel speed is then
    /// clamped into ±φ̇_max and the pose integrated exactly.
    #[inline]
    pub fn project_step(
        &self,
        from: CartPose,
        sc: (f64, f64),
        proposal: CartPose,
        ts: f64,
    ) -> (CartPose, WheelSpeeds) {
        let wheels = self.clamped_wheels(from, sc, proposal, ts);
        let pose = self.integrate_rates_from(from, sc, self.body_rates(wheels), ts);
        (pose, wheels)
    }

    /// The wheel speeds of [`project_step`](Self::project_step): least squares, then each
    /// wheel clamped into ±φ̇_max (a negative or NaN φ̇_max, which
    /// [`validated`](Self::validated) rejects, is taken as 0).
    #[inline]
    pub fn clamped_wheels(
        &self,
        from: CartPose,
        (sin_psi, cos_psi): (f64, f64),
        proposal: CartPose,
        ts: f64,
    ) -> WheelSpeeds {
        let dx = proposal.x - from.x;
        let dy = proposal.y - from.y;
        let dpsi = proposal.psi - from.psi;
        let forward = dx * cos_psi + dy * sin_psi;
        let lateral = -dx * sin_psi + dy * cos_psi;
        let d = self.offset;
        let rates = BodyRates {
            v: forward / ts,
            omega: (d * lateral + dpsi) / ((1.0 + d * d) * ts),
        };
        let wanted = self.wheel_speeds(rates);
        let lim = self.max_wheel_speed;
        WheelSpeeds {
            left: clamp_symmetric(wanted.left, lim),
            right: clamp_symmetric(wanted.right, lim),
        }
    }
}

// What `Base` asks of a differential drive, one method per rule.
impl DiffDriveCart {
    /// The reach box of one tick (see [`Base::reach`](super::Base::reach)).
    pub(super) fn reach(&self, ts: f64) -> [f64; 3] {
        let v_max = self.max_speed();
        let omega_max = v_max / self.half_track;
        let planar = (v_max + self.offset.abs() * omega_max) * ts;
        [planar, planar, omega_max * ts]
    }

    /// [`project_step`](Self::project_step) with the wheel speeds' change from `previous`
    /// limited to `max_change` (already at least 0; see
    /// [`Base::project_limited`](super::Base::project_limited)).
    #[inline]
    pub(super) fn project_limited_step(
        &self,
        from: CartPose,
        sc: (f64, f64),
        proposal: CartPose,
        ts: f64,
        previous: WheelSpeeds,
        max_change: f64,
    ) -> (CartPose, WheelSpeeds) {
        let wanted = self.clamped_wheels(from, sc, proposal, ts);
        let wheels = limit_wheel_change(wanted, previous, max_change, self.max_wheel_speed);
        let pose = self.integrate_rates_from(from, sc, self.body_rates(wheels), ts);
        (pose, wheels)
    }

    /// The terms of [`Base::reach_of_change`](super::Base::reach_of_change)'s bound: the
    /// largest change of speed |Δv| (m/s) and of turn rate |Δω| (rad/s) wheel speeds within
    /// `max_change` of the previous ones make, the top speed of P (m/s) and |d|.
    pub(super) fn change_terms(&self, max_change: f64) -> (f64, f64, f64, f64) {
        let r = self.wheel_radius;
        let v_max = self.max_speed();
        (
            r * max_change,
            r * max_change / self.half_track,
            v_max + self.offset.abs() * v_max / self.half_track,
            self.offset.abs(),
        )
    }

    /// The tip Jacobian's two wheel columns (see
    /// [`Base::jacobian_columns`](super::Base::jacobian_columns)): they move the tip only
    /// the ways the cart can (h = 0 by construction).
    pub(super) fn jacobian_columns(
        &self,
        pose: CartPose,
        tip: &Vector3<f64>,
        linear: &mut [Vector3<f64>; 3],
        angular: &mut [Vector3<f64>; 3],
    ) -> usize {
        let (s, c) = sin_cos(pose.psi);
        // The tip relative to the axle centre C, in the world plane.
        let [cx, cy] = self.axle_centre(pose);
        let per_v = Vector3::new(c, s, 0.0);
        let per_omega = Vector3::new(-(tip.y - cy), tip.x - cx, 0.0);
        let r = self.wheel_radius;
        let k = r / (2.0 * self.half_track);
        linear[0] = per_v * (0.5 * r) - per_omega * k;
        linear[1] = per_v * (0.5 * r) + per_omega * k;
        angular[0] = Vector3::new(0.0, 0.0, -k);
        angular[1] = Vector3::new(0.0, 0.0, k);
        2
    }

    /// Whether one tick carries the cart from `from` to `to` (see
    /// [`Base::can_reach`](super::Base::can_reach)): no side slip, wheels within limits.
    pub(super) fn can_step(&self, from: CartPose, to: CartPose, ts: f64, tol: f64) -> bool {
        let w = self.wheel_speeds_between(from, to, ts);
        let lim = self.max_wheel_speed * (1.0 + tol);
        self.step_residual(from, to).abs() <= tol && w.left.abs() <= lim && w.right.abs() <= lim
    }
}

/// The wheel speeds nearest `wanted` along its curvature whose change from `previous` keeps
/// `max_change` (see [`Base::project_limited`]), within ±`limit`.
fn limit_wheel_change(
    wanted: WheelSpeeds,
    previous: WheelSpeeds,
    max_change: f64,
    limit: f64,
) -> WheelSpeeds {
    let ok = |w: f64, p: f64| (w - p).abs() <= max_change;
    if ok(wanted.left, previous.left) && ok(wanted.right, previous.right) {
        return wanted;
    }
    // The s with |s·w − p| ≤ a for one wheel: an interval, empty when w = 0 and |p| > a.
    let range = |w: f64, p: f64| -> (f64, f64) {
        if w == 0.0 {
            if p.abs() <= max_change {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                (f64::INFINITY, f64::NEG_INFINITY)
            }
        } else {
            let (a, b) = ((p - max_change) / w, (p + max_change) / w);
            (a.min(b), a.max(b))
        }
    };
    let (l0, l1) = range(wanted.left, previous.left);
    let (r0, r1) = range(wanted.right, previous.right);
    let lo = l0.max(r0).max(0.0);
    let hi = l1.min(r1).min(1.0);
    // The final clamps only absorb rounding of the scaled speeds (and let the speed limit
    // win over an overspeed `previous`).
    // A NaN previous speed gives NaN bounds, which `clamp_unordered` ignores.
    let around =
        |w: f64, p: f64| clamp_symmetric(clamp_unordered(w, p - max_change, p + max_change), limit);
    if lo <= hi {
        WheelSpeeds {
            left: around(hi * wanted.left, previous.left),
            right: around(hi * wanted.right, previous.right),
        }
    } else {
        WheelSpeeds {
            left: around(wanted.left, previous.left),
            right: around(wanted.right, previous.right),
        }
    }
}
