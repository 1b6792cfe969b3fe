//! Orientation-aware kinematics of a chain: the tip position with tip-frame directions, and
//! the 6-row geometric Jacobian (linear and angular columns).

use nalgebra::{Matrix3, Vector3};

use super::SerialChain;
use crate::math::{sin_cos_prefix, RigidTransform};

impl<const N: usize> SerialChain<N> {
    /// Tip position f(θ) and the `K` tip-frame directions `dirs` expressed in the chain's base
    /// frame, in one backward pass. With `K = 2` (the tip's x and y axes) a caller has the
    /// whole tip rotation (z = x × y); with `K = 1` a tool axis. Costs one more 3×3 product
    /// per joint and direction than [`tip_position`](Self::tip_position).
    #[inline]
    pub fn tip_position_directions<const K: usize>(
        &self,
        q: &[f64; N],
        dirs: &[Vector3<f64>; K],
    ) -> (Vector3<f64>, [Vector3<f64>; K]) {
        self.position_and_tip_frame_directions(q, dirs.map(|u| self.tip_z.rotation * u))
    }

    /// Tip position f(θ) and the tip frame's x and y axes in the chain's base frame: the
    /// value of [`tip_position_directions`](Self::tip_position_directions) for the unit x and
    /// y (equal up to the sign of an exact zero), starting from the tip rotation's columns
    /// instead of multiplying them by unit vectors (a pose objective's hot path).
    #[inline]
    pub fn tip_position_xy_axes(&self, q: &[f64; N]) -> (Vector3<f64>, [Vector3<f64>; 2]) {
        let r = &self.tip_z.rotation;
        self.position_and_tip_frame_directions(
            q,
            [r.column(0).into_owned(), r.column(1).into_owned()],
        )
    }

    /// The backward pass of both: `d` holds directions already in the z-form tip frame.
    #[inline(always)]
    fn position_and_tip_frame_directions<const K: usize>(
        &self,
        q: &[f64; N],
        mut d: [Vector3<f64>; K],
    ) -> (Vector3<f64>, [Vector3<f64>; K]) {
        let (sin, cos) = sin_cos_prefix(q, self.dof);
        let mut v = self.tip_z.translation;
        for i in (0..self.dof).rev() {
            let link = &self.links[i];
            if self.prismatic[i] {
                v = link.transform_point(&Vector3::new(v.x, v.y, v.z + q[i]));
                for u in &mut d {
                    *u = link.rotation * *u;
                }
            } else {
                let m = &link.rotation;
                let (s, c) = (sin[i], cos[i]);
                let a0 = m.column(0) * c + m.column(1) * s;
                let a1 = m.column(1) * c - m.column(0) * s;
                let a2 = m.column(2);
                v = a0 * v.x + a1 * v.y + a2 * v.z + link.translation;
                for u in &mut d {
                    *u = a0 * u.x + a1 * u.y + a2 * u.z;
                }
            }
        }
        (v, d)
    }

    /// Tip pose (rotation, position) and the geometric Jacobian in the chain's base frame:
    /// linear column `i` is `z_i × (p − p_i)` (revolute) or `z_i` (prismatic), angular column
    /// `i` is `z_i` (revolute) or zero (prismatic). Writes `dof` columns of each.
    pub fn pose_jacobian(
        &self,
        q: &[f64; N],
        linear: &mut [Vector3<f64>; N],
        angular: &mut [Vector3<f64>; N],
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let n = self.dof;
        // The sines and cosines all at once (they vectorise), and each joint's motion folded
        // into the running transform by hand: Rz(q) mixes two columns (12 multiplies, not a
        // 3 × 3 product's 27), a slide along z moves the origin along the third column.
        let (sin, cos) = sin_cos_prefix(q, n);
        let mut t = RigidTransform::IDENTITY;
        let mut origins = [Vector3::zeros(); N];
        for (i, (link, &prismatic)) in self.links[..n].iter().zip(&self.prismatic[..n]).enumerate()
        {
            t = t.compose(link);
            origins[i] = t.translation;
            let z = t.rotation.column(2).into_owned();
            angular[i] = z;
            if prismatic {
                t.translation += z * q[i];
            } else {
                let (s, c) = (sin[i], cos[i]);
                let x = t.rotation.column(0).into_owned();
                let y = t.rotation.column(1).into_owned();
                t.rotation.set_column(0, &(x * c + y * s));
                t.rotation.set_column(1, &(y * c - x * s));
            }
        }
        let tip = t.compose(&self.tip_z);
        for i in 0..n {
            let z = angular[i];
            if self.prismatic[i] {
                linear[i] = z;
                angular[i] = Vector3::zeros();
            } else {
                linear[i] = z.cross(&(tip.translation - origins[i]));
            }
        }
        (tip.rotation, tip.translation)
    }
}
