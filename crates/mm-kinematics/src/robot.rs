//! The whole robot: a [`SerialChain`] mounted on a [`DiffDriveCart`], with the state
//! Θ = [x̄, ȳ, ψ̄, θ1..θm] and the forward kinematics of eq. (2).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use crate::cart::{CartPose, DiffDriveCart};
use crate::chain::SerialChain;
use crate::error::ModelError;
use crate::math::{sin_cos, RigidTransform};

mod pose;
pub use pose::PoseJacobian;

/// Θ = [x̄, ȳ, ψ̄, θ1..θm]: the cart pose and the joint positions (the first `m` of `N`
/// entries of `q` are used; the rest stay zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotState<const N: usize> {
    /// Cart pose (x̄, ȳ, ψ̄).
    pub cart: CartPose,
    /// Joint positions θ, rad or m.
    pub q: [f64; N],
}

impl<const N: usize> Default for RobotState<N> {
    fn default() -> Self {
        Self {
            cart: CartPose::default(),
            q: [0.0; N],
        }
    }
}

impl<const N: usize> RobotState<N> {
    /// Entry `i` of Θ: 0, 1, 2 are x̄, ȳ, ψ̄ and `3 + j` is θ_j.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match i {
            0 => self.cart.x,
            1 => self.cart.y,
            2 => self.cart.psi,
            _ => self.q[i - 3],
        }
    }

    /// Sets entry `i` of Θ (see [`get`](Self::get)).
    #[inline]
    pub fn set(&mut self, i: usize, value: f64) {
        match i {
            0 => self.cart.x = value,
            1 => self.cart.y = value,
            2 => self.cart.psi = value,
            _ => self.q[i - 3] = value,
        }
    }

    /// Whether the first `3 + dof` entries are finite.
    pub fn is_finite(&self, dof: usize) -> bool {
        (0..3 + dof).all(|i| self.get(i).is_finite())
    }
}

/// A serial arm on a differential-drive cart.
#[derive(Clone, Debug, PartialEq)]
pub struct MobileManipulator<const N: usize> {
    cart: DiffDriveCart,
    arm: SerialChain<N>,
    /// The arm with its mount (height L, offset, yaw) folded into the first link, so that the
    /// world tip costs one planar rotation more than the arm alone.
    mounted: SerialChain<N>,
}

impl<const N: usize> MobileManipulator<N> {
    /// Mounts `arm` on `cart` (the cart is checked).
    pub fn new(cart: DiffDriveCart, arm: SerialChain<N>) -> Result<Self, ModelError> {
        let cart = cart.validated()?;
        let mut mounted = arm.clone();
        let [mx, my, mz] = cart.mount.xyz;
        let mount = RigidTransform::from_xyz_rpy(
            [mx, my, cart.mount_height + mz],
            [0.0, 0.0, cart.mount.yaw],
        );
        mounted.prepend(&mount);
        Ok(Self { cart, arm, mounted })
    }

    /// The cart.
    pub fn cart(&self) -> &DiffDriveCart {
        &self.cart
    }

    /// The arm, in its own base frame.
    pub fn arm(&self) -> &SerialChain<N> {
        &self.arm
    }

    /// Number of arm joints `m` (the state has `m + 3` entries).
    #[inline]
    pub fn dof(&self) -> usize {
        self.arm.dof()
    }

    /// The initial state: cart at the origin heading along x, all joints at zero (clamped into
    /// their limits where zero is outside them).
    pub fn home(&self) -> RobotState<N> {
        let mut s = RobotState::default();
        for (q, j) in s.q.iter_mut().zip(self.arm.joints()) {
            *q = 0.0f64.clamp(j.lower, j.upper);
        }
        s
    }

    /// World tip position F(Θ) = [x̄, ȳ, L]ᵀ + Rz(ψ̄)·(mount + f(θ)) (eq. 2).
    #[inline]
    pub fn forward(&self, state: &RobotState<N>) -> Vector3<f64> {
        let p = self.mounted.tip_position(&state.q);
        let (s, c) = sin_cos(state.cart.psi);
        Vector3::new(
            state.cart.x + c * p.x - s * p.y,
            state.cart.y + s * p.x + c * p.y,
            p.z,
        )
    }

    /// [`forward`](Self::forward) of two states at once (faster than two calls; see
    /// [`SerialChain::tip_position_pair`]).
    #[inline]
    pub fn forward_pair(&self, a: &RobotState<N>, b: &RobotState<N>) -> [Vector3<f64>; 2] {
        let [pa, pb] = self.mounted.tip_position_pair(&a.q, &b.q);
        [(a, pa), (b, pb)].map(|(state, p)| {
            let (s, c) = sin_cos(state.cart.psi);
            Vector3::new(
                state.cart.x + c * p.x - s * p.y,
                state.cart.y + s * p.x + c * p.y,
                p.z,
            )
        })
    }

    /// World tip pose.
    pub fn forward_pose(&self, state: &RobotState<N>) -> Isometry3<f64> {
        let cart = Isometry3::from_parts(
            Translation3::new(state.cart.x, state.cart.y, 0.0),
            UnitQuaternion::from_euler_angles(0.0, 0.0, state.cart.psi),
        );
        cart * self.mounted.tip_pose(&state.q)
    }

    /// Arm tip position f(θ) in the arm's base frame.
    #[inline]
    pub fn arm_forward(&self, q: &[f64; N]) -> Vector3<f64> {
        self.arm.tip_position(q)
    }

    /// World positions of the arm base, every joint frame and the tip (`dof + 2` points, or
    /// fewer if `out` is shorter); returns how many were written.
    pub fn frame_positions(&self, state: &RobotState<N>, out: &mut [Vector3<f64>]) -> usize {
        let (s, c) = sin_cos(state.cart.psi);
        let to_world = |p: Vector3<f64>| {
            Vector3::new(
                state.cart.x + c * p.x - s * p.y,
                state.cart.y + s * p.x + c * p.y,
                p.z,
            )
        };
        if out.is_empty() {
            return 0;
        }
        out[0] = self.cart.arm_base_position(state.cart);
        let n = self.mounted.frame_positions(&state.q, &mut out[1..]);
        for p in &mut out[1..1 + n] {
            *p = to_world(*p);
        }
        n + 1
    }

    /// Tip position and its 3 × (m + 2) Jacobian with respect to the joints and the two wheel
    /// speeds, per unit time (so that `ṗ = J·[θ̇; φ̇_L; φ̇_R]`): the wheel columns move the tip
    /// only in ways the cart can, so the nonholonomic constraint holds by construction.
    /// Columns `0..m` are the joints, `m` the left wheel and `m + 1` the right wheel; they are
    /// written into `joint_columns` and `wheel_columns`.
    pub fn jacobian(
        &self,
        state: &RobotState<N>,
        joint_columns: &mut [Vector3<f64>; N],
        wheel_columns: &mut [Vector3<f64>; 2],
    ) -> Vector3<f64> {
        let p = self.mounted.position_jacobian(&state.q, joint_columns);
        let (s, c) = sin_cos(state.cart.psi);
        let rot = |v: Vector3<f64>| Vector3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z);
        for col in joint_columns.iter_mut().take(self.dof()) {
            *col = rot(*col);
        }
        let world = Vector3::new(state.cart.x, state.cart.y, 0.0) + rot(p);
        // The tip relative to the axle centre C, in the world plane.
        let [cx, cy] = self.cart.axle_centre(state.cart);
        let rel = Vector3::new(world.x - cx, world.y - cy, 0.0);
        let heading = Vector3::new(c, s, 0.0);
        // Tip velocity per unit v is the heading; per unit ω it is ẑ × (p − C).
        let per_v = heading;
        let per_omega = Vector3::new(-rel.y, rel.x, 0.0);
        let r = self.cart.wheel_radius;
        let k = r / (2.0 * self.cart.half_track);
        wheel_columns[0] = per_v * (0.5 * r) - per_omega * k;
        wheel_columns[1] = per_v * (0.5 * r) + per_omega * k;
        world
    }

    /// Checks a state given as a flat slice `[x, y, ψ, θ1..θm]`.
    pub fn state_from_slice(&self, theta: &[f64]) -> Result<RobotState<N>, ModelError> {
        let m = self.dof();
        if theta.len() != m + 3 {
            return Err(ModelError::DimensionMismatch {
                expected: m + 3,
                found: theta.len(),
            });
        }
        if let Some(index) = theta.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::NonFiniteInput { index });
        }
        let mut s = RobotState::default();
        for (i, &v) in theta.iter().enumerate() {
            s.set(i, v);
        }
        Ok(s)
    }

    /// Writes Θ as a flat slice `[x, y, ψ, θ1..θm]` into `out` (at least `m + 3` long).
    pub fn state_to_slice(&self, state: &RobotState<N>, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate().take(self.dof() + 3) {
            *o = state.get(i);
        }
    }
}
