//! World-frame orientation kinematics of the mobile manipulator: the tip rotation, tool axes
//! and the 6-row Jacobian with its base columns.

use nalgebra::{Matrix3, Rotation3, Vector3};

use super::{heading_rotation, planar_to_world, MobileManipulator, RobotState};
use crate::math::sin_cos;

/// The world tip pose and its 6-row Jacobian: rows are linear velocity, then angular
/// velocity; columns are the `dof` joints, then the base command's `base_columns` entries
/// (per unit time, so `[v; ω] = J·[θ̇; u]` with u the wheel speeds of a cart or the body
/// velocity of an omnidirectional base; none for a fixed base).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseJacobian<const N: usize> {
    /// World tip position F(Θ), metres.
    pub position: Vector3<f64>,
    /// World tip rotation R(Θ).
    pub rotation: Rotation3<f64>,
    /// Linear columns of the joints (first `dof` used).
    pub joint_linear: [Vector3<f64>; N],
    /// Angular columns of the joints (first `dof` used).
    pub joint_angular: [Vector3<f64>; N],
    /// Linear columns of the base command (first `base_columns` used).
    pub base_linear: [Vector3<f64>; 3],
    /// Angular columns of the base command (first `base_columns` used).
    pub base_angular: [Vector3<f64>; 3],
    /// How many base columns there are (see [`Base::columns`](crate::Base::columns)).
    pub base_columns: usize,
}

/// A tip position and tip directions in the mounted arm's frame, in the world: one sin_cos of
/// the heading for both, the position through `forward`'s own formula (so it agrees with it
/// bit for bit).
#[inline(always)]
fn to_world<const N: usize, const K: usize>(
    state: &RobotState<N>,
    (p, d): (Vector3<f64>, [Vector3<f64>; K]),
) -> (Vector3<f64>, [Vector3<f64>; K]) {
    let sc = sin_cos(state.cart.psi);
    (
        planar_to_world(state.cart, sc, p),
        d.map(heading_rotation(sc)),
    )
}

impl<const N: usize> MobileManipulator<N> {
    /// World tip position (equal to [`forward`](Self::forward), bit for bit) and the `K`
    /// tip-frame directions `dirs` in the world frame (see
    /// [`SerialChain::tip_position_directions`](crate::SerialChain::tip_position_directions)).
    #[inline]
    pub fn forward_directions<const K: usize>(
        &self,
        state: &RobotState<N>,
        dirs: &[Vector3<f64>; K],
    ) -> (Vector3<f64>, [Vector3<f64>; K]) {
        to_world(state, self.mounted.tip_position_directions(&state.q, dirs))
    }

    /// World tip position and rotation R(Θ), from the tip's x and y axes (z = x × y), in one
    /// pass: cheaper than [`forward_pose`](Self::forward_pose). The position is
    /// [`forward`](Self::forward)'s, bit for bit.
    #[inline]
    pub fn forward_rotation(&self, state: &RobotState<N>) -> (Vector3<f64>, Rotation3<f64>) {
        let (p, [x, y]) = to_world(state, self.mounted.tip_position_xy_axes(&state.q));
        let z = x.cross(&y);
        (
            p,
            Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z])),
        )
    }

    /// The world tip pose and the 6-row Jacobian (see [`PoseJacobian`]); its linear rows equal
    /// [`jacobian`](Self::jacobian).
    pub fn pose_jacobian(&self, state: &RobotState<N>) -> PoseJacobian<N> {
        let mut joint_linear = [Vector3::zeros(); N];
        let mut joint_angular = [Vector3::zeros(); N];
        let (r, p) = self
            .mounted
            .pose_jacobian(&state.q, &mut joint_linear, &mut joint_angular);
        let rot = heading_rotation(sin_cos(state.cart.psi));
        for (l, a) in joint_linear
            .iter_mut()
            .zip(joint_angular.iter_mut())
            .take(self.dof())
        {
            *l = rot(*l);
            *a = rot(*a);
        }
        let position = Vector3::new(state.cart.x, state.cart.y, 0.0) + rot(p);
        let world_r = Matrix3::from_columns(&[
            rot(r.column(0).into_owned()),
            rot(r.column(1).into_owned()),
            rot(r.column(2).into_owned()),
        ]);
        let mut base_linear = [Vector3::zeros(); 3];
        let mut base_angular = [Vector3::zeros(); 3];
        let base_columns = self.base().jacobian_columns(
            state.cart,
            &position,
            &mut base_linear,
            &mut base_angular,
        );
        PoseJacobian {
            position,
            rotation: Rotation3::from_matrix_unchecked(world_r),
            joint_linear,
            joint_angular,
            base_linear,
            base_angular,
            base_columns,
        }
    }
}
