//! What the arm stands on: a [`Base`] of one of four kinds, and what one tick commands it.
//!
//! The base pose is always the planar pose (x, y, ψ) of the base's reference point in the world
//! (the first three entries of Θ, whatever the kind). The kinds differ in which poses one tick
//! can reach and in what a tick commands:
//!
//! | kind | search variables | command ([`BaseCommand`]) | reachable in one tick |
//! |---|---|---|---|
//! | [`Base::Fixed`] | none: (x, y, ψ) stay where they are | nothing | the current pose only |
//! | [`Base::DiffDrive`] | x, y, ψ | wheel speeds (φ̇_L, φ̇_R) | arcs with \|φ̇\| ≤ φ̇_max (eq. 7, h = 0) |
//! | [`Base::Omni`] | x, y, ψ | body velocity (v_x, v_y, ω) | a box on the body velocity (and mecanum wheel limits) |
//! | [`Base::Rail`] | x, y (ψ stays: the rail's direction) | carriage speed v | a segment of the rail, \|v\| ≤ v_max |
//!
//! Every base-specific rule lives in this folder, one file per kind (`diff_drive.rs`,
//! `omni.rs`, `rail.rs`; a fixed base has no parameters, so its rules are the constant arms here): the
//! projection of a proposed pose onto the poses one tick reaches (and, with an acceleration
//! limit around the previous command, [`Base::project_limited`]), the exact integration of a
//! command, the reach box PSO searches, and the tip Jacobian's base columns. This file holds
//! the [`Base`] enum and its [`BaseCommand`] and only dispatches to the kinds. Adding a kind
//! is its file here, a variant with its arms in this file, and the files
//! `docs/extending.md` lists under "A base kind".

pub(crate) mod diff_drive;
pub(crate) mod omni;
pub(crate) mod pose;
pub(crate) mod rail;

use nalgebra::Vector3;

use crate::error::ModelError;
use crate::math::{clamp_symmetric, limit_or_zero, sin_cos};
use diff_drive::{DiffDriveCart, WheelSpeeds};
pub use omni::{BodyVelocity, MecanumWheels, OmniBase};
use pose::CartPose;
pub use rail::RailBase;

/// The base an arm is mounted on (see the module docs for each kind's state and command).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Base {
    /// A fixed base: the base pose is where the arm stands and never changes.
    Fixed,
    /// A differential-drive cart (eq. 7 of the paper).
    DiffDrive(DiffDriveCart),
    /// An omnidirectional base.
    Omni(OmniBase),
    /// A carriage on a linear rail along its (constant) heading.
    Rail(RailBase),
}

/// What one tick commands the base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BaseCommand {
    /// A fixed base takes no command.
    None,
    /// Wheel speeds of a differential drive, rad/s.
    Wheels(WheelSpeeds),
    /// Body velocity of an omnidirectional base.
    Body(BodyVelocity),
    /// Carriage speed of a rail base along the rail, m/s.
    Rail(f64),
}

impl BaseCommand {
    /// The command as at most three numbers and how many there are: nothing for a fixed
    /// base, (φ̇_L, φ̇_R) for a differential drive, (v_x, v_y, ω) for an omnidirectional base,
    /// (v) for a rail base.
    pub fn values(&self) -> ([f64; 3], usize) {
        match *self {
            BaseCommand::None => ([0.0; 3], 0),
            BaseCommand::Wheels(w) => ([w.left, w.right, 0.0], 2),
            BaseCommand::Body(v) => ([v.vx, v.vy, v.omega], 3),
            BaseCommand::Rail(v) => ([v, 0.0, 0.0], 1),
        }
    }

    /// The wheel speeds, for a differential drive.
    pub fn wheel_speeds(&self) -> Option<WheelSpeeds> {
        match *self {
            BaseCommand::Wheels(w) => Some(w),
            _ => None,
        }
    }
}

impl Base {
    /// A short name: "fixed", "diff_drive", "omni" or "rail".
    pub fn kind(&self) -> &'static str {
        match self {
            Base::Fixed => "fixed",
            Base::DiffDrive(_) => "diff_drive",
            Base::Omni(_) => "omni",
            Base::Rail(_) => "rail",
        }
    }

    /// Checks the base's parameters.
    pub fn validated(self) -> Result<Self, ModelError> {
        Ok(match self {
            Base::Fixed => Base::Fixed,
            Base::DiffDrive(c) => Base::DiffDrive(c.validated()?),
            Base::Omni(o) => Base::Omni(o.validated()?),
            Base::Rail(r) => Base::Rail(r.validated()?),
        })
    }

    /// Whether the solvers search the base pose (false for a fixed base).
    pub fn moves(&self) -> bool {
        !matches!(self, Base::Fixed)
    }

    /// The command of a base at rest.
    pub fn rest(&self) -> BaseCommand {
        match self {
            Base::Fixed => BaseCommand::None,
            Base::DiffDrive(_) => BaseCommand::Wheels(WheelSpeeds::default()),
            Base::Omni(_) => BaseCommand::Body(BodyVelocity::default()),
            Base::Rail(_) => BaseCommand::Rail(0.0),
        }
    }

    /// Largest |Δx|, |Δy| (m) and |Δψ| (rad) of one tick: a box that contains every pose
    /// the base reaches from where it is (PSO searches in it).
    pub fn reach(&self, ts: f64) -> [f64; 3] {
        match self {
            Base::Fixed => [0.0; 3],
            Base::DiffDrive(cart) => cart.reach(ts),
            Base::Omni(o) => o.reach(ts),
            Base::Rail(r) => r.reach(ts),
        }
    }

    /// P_Ω on the base pose: the pose one tick reaches from `from` (whose `(sin ψ, cos ψ)`
    /// is `sc`) nearest to `proposal` in the sense each kind documents, and the command that
    /// reaches it. The returned pose is the exact integral of the command.
    #[inline]
    pub fn project(
        &self,
        from: CartPose,
        sc: (f64, f64),
        proposal: CartPose,
        ts: f64,
    ) -> (CartPose, BaseCommand) {
        match self {
            Base::Fixed => (from, BaseCommand::None),
            Base::DiffDrive(cart) => {
                let (pose, wheels) = cart.project_step(from, sc, proposal, ts);
                (pose, BaseCommand::Wheels(wheels))
            }
            Base::Omni(o) => {
                let (pose, v) = o.project_step(from, sc, proposal, ts);
                (pose, BaseCommand::Body(v))
            }
            Base::Rail(r) => {
                let (pose, v) = r.project_step(from, sc, proposal, ts);
                (pose, BaseCommand::Rail(v))
            }
        }
    }

    /// [`project`](Self::project) with an acceleration limit: the command may change from
    /// `previous` (the command or measured velocity of the last tick; [`BaseCommand::None`]
    /// is a base at rest, whatever its kind) by at most `max_change` (α_max·Ts) per wheel.
    ///
    /// - Differential drive: the least-squares wheel speeds, clamped into ±φ̇_max, are scaled
    ///   by the largest s in [0, 1] that keeps |s·φ̇ − φ̇_prev| ≤ `max_change` on both wheels
    ///   (one factor for both keeps the curvature of the path). When no s works (the previous
    ///   speeds are too far from every curvature-keeping speed) each wheel is clamped into
    ///   φ̇_prev ± `max_change` on its own.
    /// - Omnidirectional base: the change from the previous body velocity is scaled as a
    ///   whole (keeping the direction of the acceleration) so that no mecanum wheel speed
    ///   changes by more than `max_change`; without mecanum wheels, so that no body-velocity
    ///   entry (v_x, v_y, ω) changes by more than `max_change` (then m/s and rad/s).
    /// - Rail base: the carriage speed is clamped into v_prev ± `max_change` (m/s).
    /// - A fixed base stays.
    ///
    /// The speed limits are kept in every case: when the previous command lies beyond them
    /// (a measured overspeed) by more than `max_change`, the speed limit wins and the change
    /// exceeds `max_change`. An infinite `max_change` is [`project`](Self::project); a
    /// negative or NaN one is taken as 0 (the command stays at `previous`, within the speed
    /// limits).
    pub fn project_limited(
        &self,
        from: CartPose,
        sc: (f64, f64),
        proposal: CartPose,
        ts: f64,
        previous: BaseCommand,
        max_change: f64,
    ) -> (CartPose, BaseCommand) {
        if max_change == f64::INFINITY {
            return self.project(from, sc, proposal, ts);
        }
        let max_change = limit_or_zero(max_change);
        match self {
            Base::Fixed => (from, BaseCommand::None),
            Base::DiffDrive(cart) => {
                let prev = previous.wheel_speeds().unwrap_or_default();
                let (pose, wheels) =
                    cart.project_limited_step(from, sc, proposal, ts, prev, max_change);
                (pose, BaseCommand::Wheels(wheels))
            }
            Base::Omni(o) => {
                let prev = match previous {
                    BaseCommand::Body(v) => v,
                    _ => BodyVelocity::default(),
                };
                let (pose, v) = o.project_limited_step(from, sc, proposal, ts, prev, max_change);
                (pose, BaseCommand::Body(v))
            }
            Base::Rail(r) => {
                let prev = match previous {
                    BaseCommand::Rail(v) => v,
                    _ => 0.0,
                };
                let (pose, v) = r.project_limited_step(from, sc, proposal, ts, prev, max_change);
                (pose, BaseCommand::Rail(v))
            }
        }
    }

    /// Half-widths (|Δx|, |Δy| in m, |Δψ| in rad) of a box around the pose the previous
    /// command reaches that holds every pose a command within `max_change` of it reaches in
    /// one tick (a bound from the kinematics, clipped to [`reach`](Self::reach); PSO
    /// searches in it when acceleration limits are on).
    pub fn reach_of_change(&self, ts: f64, max_change: f64) -> [f64; 3] {
        let full = self.reach(ts);
        // Two constant-rate motions from one pose whose rates differ by (Δv, Δω) part by at
        // most (|Δv| + |d|·|Δω|)·Ts + (v_max + |d|·ω_max)·|Δω|·Ts²/2 (the heading gap grows
        // as |Δω|·t and turns the faster motion's velocity).
        let (dv, domega, speed, d) = match self {
            Base::Fixed => return [0.0; 3],
            Base::DiffDrive(cart) => cart.change_terms(max_change),
            Base::Omni(o) => o.change_terms(max_change),
            Base::Rail(r) => r.change_terms(max_change),
        };
        let planar = (dv + d * domega) * ts + speed * domega * ts * ts * 0.5;
        [
            planar.min(full[0]),
            planar.min(full[1]),
            (domega * ts).min(full[2]),
        ]
    }

    /// Number of base columns of the tip Jacobian: 0 (fixed), 2 (wheel speeds), 3 (body
    /// velocity) or 1 (carriage speed).
    pub fn columns(&self) -> usize {
        match self {
            Base::Fixed => 0,
            Base::DiffDrive(_) => 2,
            Base::Omni(_) => 3,
            Base::Rail(_) => 1,
        }
    }

    /// Box limit of each command entry (|φ̇| ≤ φ̇_max, the body-velocity box, or |v| ≤ v_max).
    pub fn command_limits(&self) -> [f64; 3] {
        match self {
            Base::Fixed => [0.0; 3],
            Base::DiffDrive(c) => [c.max_wheel_speed, c.max_wheel_speed, 0.0],
            Base::Omni(o) => o.max_velocity,
            Base::Rail(r) => [r.max_speed, 0.0, 0.0],
        }
    }

    /// The command of `values` (as [`BaseCommand::values`] orders them) held over `ts` from
    /// `from`, with each entry clamped into [`command_limits`](Self::command_limits), and
    /// the pose it reaches. A negative or NaN limit (a base not
    /// [`validated`](Self::validated)) is taken as 0.
    pub fn integrate(&self, from: CartPose, values: [f64; 3], ts: f64) -> (CartPose, BaseCommand) {
        let lim = self.command_limits();
        let c = |i: usize| clamp_symmetric(values[i], lim[i]);
        match self {
            Base::Fixed => (from, BaseCommand::None),
            Base::DiffDrive(cart) => {
                let w = WheelSpeeds {
                    left: c(0),
                    right: c(1),
                };
                (cart.integrate(from, w, ts), BaseCommand::Wheels(w))
            }
            Base::Omni(o) => {
                let v = o.limit(BodyVelocity {
                    vx: c(0),
                    vy: c(1),
                    omega: c(2),
                });
                (
                    OmniBase::integrate_from(from, sin_cos(from.psi), v, ts),
                    BaseCommand::Body(v),
                )
            }
            Base::Rail(_) => {
                let v = c(0);
                (
                    RailBase::integrate_from(from, sin_cos(from.psi), v, ts),
                    BaseCommand::Rail(v),
                )
            }
        }
    }

    /// Base columns of the world tip Jacobian per unit command (so that ṗ = Σ col_i·u_i),
    /// linear and angular, for a tip at `tip` (world) with the base at `pose`; returns how
    /// many were written. A differential drive's wheel columns move the tip only the ways the
    /// cart can (h = 0 by construction).
    pub fn jacobian_columns(
        &self,
        pose: CartPose,
        tip: &Vector3<f64>,
        linear: &mut [Vector3<f64>; 3],
        angular: &mut [Vector3<f64>; 3],
    ) -> usize {
        match self {
            Base::Fixed => 0,
            Base::DiffDrive(cart) => cart.jacobian_columns(pose, tip, linear, angular),
            Base::Omni(_) => OmniBase::jacobian_columns(pose, tip, linear, angular),
            Base::Rail(_) => RailBase::jacobian_columns(pose, linear, angular),
        }
    }

    /// Whether one tick of `ts` can carry the base from `from` to `to` (tolerance `tol`,
    /// metres for the side slip and relative for the limits): the check behind the tests'
    /// feasibility properties, independent of [`project`](Self::project).
    pub fn can_reach(&self, from: CartPose, to: CartPose, ts: f64, tol: f64) -> bool {
        match self {
            Base::Fixed => from == to,
            Base::DiffDrive(cart) => cart.can_step(from, to, ts, tol),
            Base::Omni(o) => o.within_limits(OmniBase::velocity_between(from, to, ts), tol),
            Base::Rail(r) => r.can_step(from, to, ts, tol),
        }
    }

    /// The command that carries `from` to `to` in `ts` (what a tick that moved the base so
    /// would have commanded).
    pub fn command_between(&self, from: CartPose, to: CartPose, ts: f64) -> BaseCommand {
        match self {
            Base::Fixed => BaseCommand::None,
            Base::DiffDrive(cart) => BaseCommand::Wheels(cart.wheel_speeds_between(from, to, ts)),
            Base::Omni(_) => BaseCommand::Body(OmniBase::velocity_between(from, to, ts)),
            Base::Rail(_) => BaseCommand::Rail(RailBase::speed_between(from, to, ts)),
        }
    }
}

impl From<DiffDriveCart> for Base {
    fn from(cart: DiffDriveCart) -> Self {
        Base::DiffDrive(cart)
    }
}

impl From<OmniBase> for Base {
    fn from(base: OmniBase) -> Self {
        Base::Omni(base)
    }
}

impl From<RailBase> for Base {
    fn from(base: RailBase) -> Self {
        Base::Rail(base)
    }
}
