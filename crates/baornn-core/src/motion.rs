//! Acceleration limits and the velocity a tick starts from.
//!
//! With [`AccelerationLimits`] on a problem ([`TrackingProblem::with_acceleration_limits`](crate::TrackingProblem::with_acceleration_limits))
//! a tick may change each joint velocity by at most a_max·Ts and each wheel speed by at most
//! α_max·Ts from the velocity it is given ([`Motion`]: the last command, or the measured
//! velocity). The limits live in P_Ω ([`FeasibleSet`](crate::FeasibleSet)), so every solver
//! keeps them. `TrackingProblem::new` has none (the paper preset is unchanged, bit for bit);
//! [`AccelerationLimits::default_for`] gives the defaults of the Python settings (for the
//! built-in iiwa14 [`capped`](AccelerationLimits::capped) at what its drives can give,
//! [`IIWA14_MAX_ACCELERATION`](mm_kinematics::IIWA14_MAX_ACCELERATION)).
//!
//! Joint box of a tick, velocity u = (θ − θ_k)/Ts of each joint:
//!
//! - hard: |u| ≤ v_max (when joint velocity limits are on) and the braking condition
//!   u ≤ −a·Ts + √((a·Ts)² + 2a·(θ_max − θ_k)) (and its mirror towards θ_min): after the tick
//!   the joint can still stop before its limit at deceleration a, so the next tick's box is
//!   never empty. It implies the position limits, which are also applied as they are;
//! - acceleration: u ∈ [u_prev − a·Ts, u_prev + a·Ts].
//!
//! - jerk (optional, [`JerkLimits`] with
//!   [`TrackingProblem::with_jerk_limits`](crate::TrackingProblem::with_jerk_limits)): the
//!   tick's acceleration (u − u_prev)/Ts within a_prev ± j·Ts of the previous tick's
//!   acceleration a_prev ([`Motion::joint_accelerations`]), i.e.
//!   u ∈ [u_prev + a_prev·Ts − j·Ts², u_prev + a_prev·Ts + j·Ts²], intersected with the
//!   acceleration range (so |a| ≤ a_max still holds).
//!
//! Their intersection is not empty whenever the previous velocity is *viable* at Θ_k
//! (|u_prev| ≤ v_max and u_prev² ≤ 2a·(distance to the limit it moves towards)), which every
//! tick of this controller leaves behind. When it is empty (a previous or measured velocity
//! that is not viable) the acceleration limit gives way, by the least amount: u is the point
//! of the hard range nearest to the acceleration range, so position, velocity and braking
//! limits always hold. The jerk limit gives way before that, the same way: when the jerk range
//! misses what the hard and acceleration ranges leave, u is the point of that range nearest
//! to the jerk range (the acceleration changes by the least amount more than j·Ts), and
//! when even the acceleration range misses the hard range the jerk range plays no part. So
//! the order is hard limits, then acceleration, then jerk, and no box is ever empty. Near a
//! position limit this is what happens: the braking condition assumes the full deceleration
//! a at once, which the jerk limit may not allow, and the jerk limit yields there. The
//! stopping states of the clearance rule brake at a likewise (the jerk limit does not
//! lengthen them). The base rule, including its fallbacks, is
//! [`Base::project_limited`](mm_kinematics::Base::project_limited); the jerk limit bounds
//! joints only.
//!
//! Each tick starts from the state nearest to standing still that the limits allow,
//! S ([`FeasibleSet::start`](crate::FeasibleSet::start): P_Ω(Θ_k) for the joints, the base
//! slowed as a whole): Θ_k itself when the robot may stop within the tick, braking as hard
//! as allowed otherwise. With a clearance
//! constraint a state is admissible when it and the state braking hardest from it ends at
//! ([`TrackingProblem::stopping_state`](crate::TrackingProblem::stopping_state)) keep the
//! tick's threshold min(margin, clearance(Θ_k)), and so do the states on the way (a viability
//! rule: the robot keeps a way to stop clear of every obstacle; the way is tested at a few
//! instants, so the margin holds to within what braking sweeps between them). S keeps the
//! base's curvature, the way the stopping state assumes, and is not tested.

use mm_kinematics::{Base, BaseCommand};

use crate::error::CoreError;

/// The velocity a tick starts from: joint velocities (rad/s or m/s, first `dof` used) and the
/// base command (wheel speeds, body velocity, or [`BaseCommand::None`] for a base at rest),
/// with the joint accelerations of the tick before (what a jerk limit refers to).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<const N: usize> {
    /// Joint velocities θ̇, rad/s or m/s.
    pub joint_velocities: [f64; N],
    /// The base command or measured base velocity; `BaseCommand::None` is a base at rest.
    pub base_command: BaseCommand,
    /// The joint accelerations of the previous tick
    /// ([`TickOutcome::joint_accelerations`](crate::TickOutcome::joint_accelerations)),
    /// rad/s² or m/s²; zero by default. Used only with a jerk limit ([`JerkLimits`]).
    pub joint_accelerations: [f64; N],
}

impl<const N: usize> Motion<N> {
    /// A robot at rest.
    pub const REST: Self = Self {
        joint_velocities: [0.0; N],
        base_command: BaseCommand::None,
        joint_accelerations: [0.0; N],
    };

    /// A motion from joint velocities and a base command, the previous accelerations zero.
    pub fn new(joint_velocities: [f64; N], base_command: BaseCommand) -> Self {
        Self {
            joint_velocities,
            base_command,
            joint_accelerations: [0.0; N],
        }
    }

    /// The same motion with the previous tick's joint accelerations `joint_accelerations`.
    pub fn with_joint_accelerations(mut self, joint_accelerations: [f64; N]) -> Self {
        self.joint_accelerations = joint_accelerations;
        self
    }
}

impl<const N: usize> Default for Motion<N> {
    fn default() -> Self {
        Self::REST
    }
}

/// Joint (a_max, rad/s² or m/s²) and wheel (α_max, rad/s²) acceleration limits; `f64::INFINITY`
/// leaves an entry unlimited.
///
/// `wheel` bounds each wheel of a differential drive, each mecanum wheel of an
/// omnidirectional base, and, for an omnidirectional base without wheels, each entry of its
/// body velocity (v_x, v_y in m/s², ω in rad/s²). A fixed base ignores it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelerationLimits<const N: usize> {
    /// a_max per joint (first `dof` used).
    pub joint: [f64; N],
    /// α_max of the base's wheels (see the type's docs).
    pub wheel: f64,
}

impl<const N: usize> AccelerationLimits<N> {
    /// The joint limit of the default settings, rad/s² (or m/s² for a prismatic joint), for
    /// a joint whose drive's capability is not known, and the cap of one that is
    /// ([`capped`](Self::capped)). The URDF format has no acceleration field, so this is a
    /// stated value: it lets a joint reverse from its velocity limit (1.3-2.4 rad/s on the
    /// iiwa14) in a few ticks of 10 ms, where no limit let the DLS reverse wheels and joints
    /// in one.
    pub const DEFAULT_JOINT: f64 = 40.0;
    /// The wheel limit of the default settings for wheel speeds (a cart's wheels, mecanum
    /// wheels), rad/s²: 2 m/s² (0.2 g) at the rim of the built-in cart's 0.1 m wheels, what
    /// tyres on a floor pass on with margin when the driven wheels carry part of the
    /// weight. At 4 m/s² the simulated cart's wheels skidded (0.4 m/s) when it braked, and
    /// it ran past the stopping point the clearance rule had planned.
    pub const DEFAULT_WHEEL: f64 = 20.0;
    /// The default for a base commanded in body velocity (an omnidirectional base without
    /// wheels, m/s² and rad/s²; a rail's carriage, m/s²): the same 2 m/s² as the cart's rim
    /// (40 m/s² there drove the simulated omnidirectional base in a ±1 m/s limit cycle).
    pub const DEFAULT_BODY: f64 = 2.0;

    /// The limits of the default settings for a robot on `base`: [`DEFAULT_JOINT`](Self::DEFAULT_JOINT)
    /// on every joint and [`DEFAULT_WHEEL`](Self::DEFAULT_WHEEL) or
    /// [`DEFAULT_BODY`](Self::DEFAULT_BODY), by what the base's command bounds.
    pub fn default_for(base: &Base) -> Self {
        let wheel = match base {
            Base::DiffDrive(_) => Self::DEFAULT_WHEEL,
            Base::Omni(o) if o.mecanum.is_some() => Self::DEFAULT_WHEEL,
            _ => Self::DEFAULT_BODY,
        };
        Self {
            joint: [Self::DEFAULT_JOINT; N],
            wheel,
        }
    }

    /// The same limits with each joint's lowered to what its drive can give, `capability[j]`
    /// (rad/s² or m/s²; a missing or non-finite entry leaves the joint as it is), e.g.
    /// [`IIWA14_MAX_ACCELERATION`](mm_kinematics::IIWA14_MAX_ACCELERATION):
    /// `AccelerationLimits::default_for(base).capped(&IIWA14_MAX_ACCELERATION)` are the
    /// built-in iiwa14's default limits.
    pub fn capped(mut self, capability: &[f64]) -> Self {
        for (a, c) in self.joint.iter_mut().zip(capability) {
            if c.is_finite() && *c > 0.0 && *c < *a {
                *a = *c;
            }
        }
        self
    }

    /// Checked limits: every entry positive (`f64::INFINITY` for none); a negative, zero or
    /// NaN entry is [`CoreError::InvalidParameter`] naming `joint_acceleration` or
    /// `wheel_acceleration`.
    pub fn new(joint: [f64; N], wheel: f64) -> Result<Self, CoreError> {
        Self { joint, wheel }.validated()
    }

    /// The same limit a_max on every joint and α_max on the wheels.
    pub fn uniform(joint: f64, wheel: f64) -> Result<Self, CoreError> {
        Self::new([joint; N], wheel)
    }

    /// Checks every entry (see [`new`](Self::new)).
    pub fn validated(self) -> Result<Self, CoreError> {
        let positive = |v: f64| v > 0.0; // false for NaN
        if !self.joint.iter().all(|&a| positive(a)) {
            return Err(CoreError::InvalidParameter {
                name: "joint_acceleration",
            });
        }
        if !positive(self.wheel) {
            return Err(CoreError::InvalidParameter {
                name: "wheel_acceleration",
            });
        }
        Ok(self)
    }
}

/// Joint jerk limits j (rad/s³ or m/s³, first `dof` used; `f64::INFINITY` leaves a joint
/// unlimited): each tick's acceleration within j·Ts of the previous tick's (see the module
/// docs). They need acceleration limits on the problem
/// ([`TrackingProblem::with_jerk_limits`](crate::TrackingProblem::with_jerk_limits)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JerkLimits<const N: usize> {
    /// j per joint (first `dof` used).
    pub joint: [f64; N],
}

impl<const N: usize> JerkLimits<N> {
    /// Checked limits: every entry positive (`f64::INFINITY` for none); a negative, zero or
    /// NaN entry is [`CoreError::InvalidParameter`] naming `joint_jerk`.
    pub fn new(joint: [f64; N]) -> Result<Self, CoreError> {
        Self { joint }.validated()
    }

    /// The same limit j on every joint.
    pub fn uniform(joint: f64) -> Result<Self, CoreError> {
        Self::new([joint; N])
    }

    /// Checks every entry (see [`new`](Self::new)).
    pub fn validated(self) -> Result<Self, CoreError> {
        if self.joint.iter().all(|&j| j > 0.0) {
            Ok(self)
        } else {
            Err(CoreError::InvalidParameter { name: "joint_jerk" })
        }
    }
}

/// Largest speed towards a limit `distance` away that still lets the joint stop before it at
/// deceleration `a` after one tick of `ts` (the braking condition of the module docs).
#[inline]
pub(crate) fn braking_speed(a: f64, distance: f64, ts: f64) -> f64 {
    let at = a * ts;
    let d = distance.max(0.0);
    if d == f64::INFINITY {
        return f64::INFINITY;
    }
    // −a·Ts + √((a·Ts)² + 2a·d), written to lose nothing when d is small.
    let two_ad = 2.0 * a * d;
    two_ad / (at + libm::sqrt(at * at + two_ad)).max(f64::MIN_POSITIVE)
}

/// The velocity range [u_lo, u_hi] of one joint (see the module docs): `hard` is the range of
/// velocity and braking limits (contains 0), `previous ± change` the acceleration range.
#[inline]
pub(crate) fn joint_velocity_range(hard: (f64, f64), previous: f64, change: f64) -> (f64, f64) {
    let (lo, hi) = (previous - change, previous + change);
    if lo > hard.1 {
        (hard.1, hard.1)
    } else if hi < hard.0 {
        (hard.0, hard.0)
    } else {
        (lo.max(hard.0), hi.min(hard.1))
    }
}

/// `range` cut to the jerk range of one joint (see the module docs): the velocities whose
/// acceleration is within `jerk`·Ts of `acceleration`, the previous tick's, from `previous`;
/// where they miss `range`, its end nearest to them.
#[inline]
pub(crate) fn jerk_velocity_range(
    range: (f64, f64),
    previous: f64,
    acceleration: f64,
    jerk: f64,
    ts: f64,
) -> (f64, f64) {
    if jerk == f64::INFINITY {
        return range;
    }
    joint_velocity_range(range, previous + acceleration * ts, jerk * ts * ts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn braking_speed_stops_in_time() {
        let (a, ts) = (2.0, 0.01);
        assert_eq!(braking_speed(a, 0.0, ts), 0.0);
        for d in [1e-9, 1e-4, 0.01, 0.5, 3.0] {
            let u = braking_speed(a, d, ts);
            // u² + 2aTs·u = 2a·d: the tick moves u·Ts, then a stop from u takes u²/(2a).
            assert!((u * u + 2.0 * a * ts * u - 2.0 * a * d).abs() <= 1e-12 * (1.0 + a * d));
            assert!(u * ts + u * u / (2.0 * a) <= d * (1.0 + 1e-12));
        }
        assert_eq!(braking_speed(a, f64::INFINITY, ts), f64::INFINITY);
    }

    #[test]
    fn empty_intersections_give_way_to_the_hard_range() {
        assert_eq!(joint_velocity_range((-1.0, 1.0), 0.5, 0.1), (0.4, 0.6));
        assert_eq!(joint_velocity_range((-1.0, 1.0), 0.95, 0.1), (0.85, 1.0));
        // An overspeed previous velocity: the hard range's nearest end.
        assert_eq!(joint_velocity_range((-1.0, 1.0), 3.0, 0.1), (1.0, 1.0));
        assert_eq!(joint_velocity_range((-1.0, 0.2), -3.0, 0.1), (-1.0, -1.0));
    }

    #[test]
    fn the_jerk_limit_gives_way_first() {
        let ts = 0.01;
        // Previous velocity 0.5, acceleration 10, j = 1000: u within 0.5 + 0.1 ± 0.1.
        let r = jerk_velocity_range((0.4, 0.6), 0.5, 10.0, 1000.0, ts);
        assert!((r.0 - 0.5).abs() < 1e-12 && (r.1 - 0.6).abs() < 1e-12);
        // A jerk range beyond the acceleration range: its nearest end, a point.
        assert_eq!(
            jerk_velocity_range((0.4, 0.6), 0.5, 50.0, 1000.0, ts),
            (0.6, 0.6)
        );
        assert_eq!(
            jerk_velocity_range((0.4, 0.6), 0.5, -50.0, 1000.0, ts),
            (0.4, 0.4)
        );
        // Unlimited: the range as it is.
        assert_eq!(
            jerk_velocity_range((0.4, 0.6), 0.5, 50.0, f64::INFINITY, ts),
            (0.4, 0.6)
        );
        // A point (the hard range won over the acceleration range) stays that point.
        assert_eq!(
            jerk_velocity_range((1.0, 1.0), 3.0, 0.0, 1.0, ts),
            (1.0, 1.0)
        );
    }

    #[test]
    fn jerk_limits_are_checked() {
        assert!(JerkLimits::<2>::new([1.0, f64::INFINITY]).is_ok());
        for joint in [[1.0, -1.0], [f64::NAN, 1.0], [0.0, 1.0]] {
            assert_eq!(
                JerkLimits::<2>::new(joint),
                Err(CoreError::InvalidParameter { name: "joint_jerk" })
            );
        }
    }

    #[test]
    fn limits_are_checked() {
        assert!(AccelerationLimits::<2>::new([1.0, f64::INFINITY], 3.0).is_ok());
        for (joint, wheel, name) in [
            ([1.0, -1.0], 1.0, "joint_acceleration"),
            ([1.0, f64::NAN], 1.0, "joint_acceleration"),
            ([0.0, 1.0], 1.0, "joint_acceleration"),
            ([1.0, 1.0], f64::NAN, "wheel_acceleration"),
            ([1.0, 1.0], -2.0, "wheel_acceleration"),
        ] {
            assert_eq!(
                AccelerationLimits::<2>::new(joint, wheel),
                Err(CoreError::InvalidParameter { name })
            );
        }
    }
}
