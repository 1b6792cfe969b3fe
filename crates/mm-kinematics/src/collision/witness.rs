//! Witness points and normals of the robot–obstacle pairs closer than an influence distance,
//! and the Jacobian of a point on a body: what a velocity damper needs (the rate of a pair's
//! distance is ḋ = n·v(p), with p the robot's witness point on its shape's core and n the unit
//! normal from the obstacle towards it).
//!
//! The distances are those of [`distance`](super::distance), computed by the same functions,
//! so the smallest of them is [`clearance`](super::clearance) bit for bit. The witness points
//! and normals are closed-form for spheres, capsules, half-spaces and self pairs; against a
//! box the point is found by a golden-section search along the core segment (to about 1e-9 of
//! its length), which only the normal depends on. [`self_witnesses`] does the same for the
//! model's self-collision pairs.

use nalgebra::Vector3;

use super::broad::{world_cores, WorldCore};
use super::distance::{
    core_obstacle, point_box_signed, point_cylinder_signed, point_segment_sq, segment_cylinder_min,
    segment_segment_sq,
};
use super::{Body, CollisionModel, GeometryError, LinkPoses, Obstacle};
use crate::joint::JointKind;
use crate::robot::{MobileManipulator, RobotState};

/// One robot-shape/obstacle pair within the influence distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Witness {
    /// Index of the robot shape in the model.
    pub shape: usize,
    /// Index of the obstacle.
    pub obstacle: usize,
    /// The body the shape moves with.
    pub body: Body,
    /// Signed distance, metres.
    pub distance: f64,
    /// The robot's witness point on its shape's core (segment or centre), world.
    pub point: Vector3<f64>,
    /// Unit normal, world, from the obstacle towards the robot: moving `point` along it
    /// increases the distance at unit rate.
    pub normal: Vector3<f64>,
}

impl Witness {
    /// A placeholder to fill arrays with (infinitely far).
    pub const EMPTY: Self = Self {
        shape: 0,
        obstacle: 0,
        body: Body::Cart,
        distance: f64::INFINITY,
        point: Vector3::new(0.0, 0.0, 0.0),
        normal: Vector3::new(0.0, 0.0, 1.0),
    };
}

/// Closest-point parameters (s, t) ∈ [0, 1]² of the segments p₁ + s·d₁ and p₂ + t·d₂
/// (Ericson, Real-Time Collision Detection, 5.1.9).
fn segment_segment_params(
    p1: &Vector3<f64>,
    d1: &Vector3<f64>,
    p2: &Vector3<f64>,
    d2: &Vector3<f64>,
) -> (f64, f64) {
    const EPS: f64 = 1e-300;
    let r = p1 - p2;
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(&r));
    if a <= EPS && e <= EPS {
        return (0.0, 0.0);
    }
    if a <= EPS {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(&r);
    if e <= EPS {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(d2);
    let denom = a * e - b * b;
    let mut s = if denom > 0.0 {
        ((b * f - c * e) / denom).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}

/// The unit vector of `v`, or `fallback` if it has no length.
fn unit_or(v: Vector3<f64>, fallback: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n > 1e-300 {
        v / n
    } else {
        fallback
    }
}

/// Witness of the core segment `a`–`b` (grown by a radius) against `obstacle`: the robot
/// point on the core and the unit normal from the obstacle towards it. The distance itself
/// is [`core_obstacle`]'s.
fn core_witness(
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    obstacle: &Obstacle,
) -> (Vector3<f64>, Vector3<f64>) {
    let d = b - a;
    match obstacle {
        Obstacle::Sphere(s) => {
            let c = s.center();
            let (t, _) = segment_segment_params(a, &d, &c, &Vector3::zeros());
            let p = a + d * t;
            (p, unit_or(p - c, Vector3::z()))
        }
        Obstacle::Capsule(c) => {
            let (ca, cd) = (c.a(), c.b() - c.a());
            let (s, t) = segment_segment_params(a, &d, &ca, &cd);
            let (p, q) = (a + d * s, ca + cd * t);
            (p, unit_or(p - q, Vector3::z()))
        }
        Obstacle::HalfSpace(hs) => {
            let n = hs.normal();
            let (da, db) = (n.dot(a), n.dot(b));
            // The deeper end; the middle when the segment lies parallel to the boundary.
            let p = if da < db {
                *a
            } else if db < da {
                *b
            } else {
                (a + b) * 0.5
            };
            (p, n)
        }
        Obstacle::Box(bx) => {
            let h = bx.half_extents();
            let (la, lb) = (bx.to_local(a), bx.to_local(b));
            let at = |t: f64| la + (lb - la) * t;
            // The signed distance of a convex set is convex along a line: golden section.
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            if la != lb {
                const G: f64 = 0.618_033_988_749_894_8;
                let (mut x1, mut x2) = (hi - G * (hi - lo), lo + G * (hi - lo));
                let (mut f1, mut f2) =
                    (point_box_signed(&at(x1), &h), point_box_signed(&at(x2), &h));
                for _ in 0..44 {
                    if f1 <= f2 {
                        hi = x2;
                        (x2, f2) = (x1, f1);
                        x1 = hi - G * (hi - lo);
                        f1 = point_box_signed(&at(x1), &h);
                    } else {
                        lo = x1;
                        (x1, f1) = (x2, f2);
                        x2 = lo + G * (hi - lo);
                        f2 = point_box_signed(&at(x2), &h);
                    }
                }
            }
            let mut t = 0.5 * (lo + hi);
            // The ends themselves, where the minimum often is.
            for end in [0.0, 1.0] {
                if point_box_signed(&at(end), &h) < point_box_signed(&at(t), &h) {
                    t = end;
                }
            }
            let pl = at(t);
            let q = Vector3::new(
                pl.x.clamp(-h.x, h.x),
                pl.y.clamp(-h.y, h.y),
                pl.z.clamp(-h.z, h.z),
            );
            let nl = if pl != q {
                unit_or(pl - q, Vector3::z())
            } else {
                // Inside: out through the nearest face.
                let depth = h - pl.abs();
                let k = depth.imin();
                let mut nl = Vector3::zeros();
                nl[k] = if pl[k] < 0.0 { -1.0 } else { 1.0 };
                nl
            };
            (a + d * t, bx.rotation() * nl)
        }
        Obstacle::Cylinder(c) => {
            let (t, _) = segment_cylinder_min(a, b, c);
            let p = a + d * t;
            let axis = c.axis();
            let w = p - c.center();
            let z = w.dot(&axis);
            // Out of the side: away from the axis (any way across it on the axis itself).
            let across = if axis.x.abs() < 0.9 {
                Vector3::x()
            } else {
                Vector3::y()
            };
            let radial = unit_or(w - axis * z, axis.cross(&across).normalize());
            let along = if z < 0.0 { -axis } else { axis };
            let (dz, dr) = (
                z.abs() - c.half_length(),
                (w - axis * z).norm() - c.radius(),
            );
            let n = if dz > 0.0 || dr > 0.0 {
                // Outside: the gradient of the distance to the nearest point of the solid.
                unit_or(along * dz.max(0.0) + radial * dr.max(0.0), Vector3::z())
            } else if dz > dr {
                // Inside: out through the nearest cap, or the side.
                along
            } else {
                radial
            };
            (p, n)
        }
    }
}

/// A lower bound of the distance to `o` of any shape inside the ball of radius `bound` about
/// `centre` (signed distances are 1-Lipschitz): pairs it puts beyond the influence distance
/// are skipped without changing the result.
#[inline]
fn lower_bound(centre: &Vector3<f64>, bound: f64, o: &Obstacle) -> f64 {
    match o {
        Obstacle::Sphere(s) => (centre - s.center()).norm() - s.radius() - bound,
        Obstacle::Capsule(c) => {
            libm::sqrt(point_segment_sq(centre, &c.a(), &c.b())) - c.radius() - bound
        }
        Obstacle::HalfSpace(h) => h.normal().dot(centre) - h.offset() - bound,
        Obstacle::Box(b) => point_box_signed(&b.to_local(centre), &b.half_extents()) - bound,
        Obstacle::Cylinder(c) => point_cylinder_signed(centre, c) - bound,
    }
}

/// Every robot-shape/obstacle pair of `model` at `poses` closer than `influence` (metres,
/// signed distance), the closest first if there are more than `out` holds: writes them into
/// `out` (in no particular order) and returns how many. Self-collision pairs are left out
/// (see [`self_witnesses`]).
pub fn witnesses<const N: usize, const C: usize>(
    model: &CollisionModel<C>,
    poses: &LinkPoses<N>,
    obstacles: &[Obstacle],
    influence: f64,
    out: &mut [Witness],
) -> Result<usize, GeometryError> {
    let mut world = [WorldCore::EMPTY; C];
    world_cores(model, poses, &mut world)?;
    let mut count = 0;
    for (shape, (robot_shape, w)) in model.shapes().iter().zip(&world).enumerate() {
        let (a, b, centre, bound) = (w.a, w.b, w.centre, w.bound);
        for (obstacle, o) in obstacles.iter().enumerate() {
            if lower_bound(&centre, bound, o) >= influence {
                continue;
            }
            let distance = core_obstacle(&a, &b, w.radius, o);
            if distance.is_nan() || distance >= influence {
                continue;
            }
            let (point, normal) = core_witness(&a, &b, o);
            let w = Witness {
                shape,
                obstacle,
                body: robot_shape.body,
                distance,
                point,
                normal,
            };
            if count < out.len() {
                out[count] = w;
                count += 1;
            } else if let Some(worst) = out
                .iter_mut()
                .max_by(|x, y| x.distance.total_cmp(&y.distance))
                .filter(|worst| worst.distance > distance)
            {
                *worst = w;
            }
        }
    }
    for w in out.iter_mut().skip(count) {
        *w = Witness::EMPTY;
    }
    Ok(count)
}

/// One self-collision pair of the model within the influence distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SelfWitness {
    /// Index of the first shape of the pair.
    pub first: usize,
    /// Index of the second shape.
    pub second: usize,
    /// The bodies they move with.
    pub bodies: [Body; 2],
    /// Signed distance, metres.
    pub distance: f64,
    /// The witness points on the two cores, world.
    pub points: [Vector3<f64>; 2],
    /// Unit normal, world, from the second shape towards the first: the distance grows at
    /// the rate normal·(ṗ₁ − ṗ₂).
    pub normal: Vector3<f64>,
}

impl SelfWitness {
    /// A placeholder to fill arrays with (infinitely far).
    pub const EMPTY: Self = Self {
        first: 0,
        second: 0,
        bodies: [Body::Cart; 2],
        distance: f64::INFINITY,
        points: [Vector3::new(0.0, 0.0, 0.0); 2],
        normal: Vector3::new(0.0, 0.0, 1.0),
    };
}

/// The model's self-collision pairs at `poses` closer than `influence`, the closest kept if
/// there are more than `out` holds; returns how many were written.
pub fn self_witnesses<const N: usize, const C: usize>(
    model: &CollisionModel<C>,
    poses: &LinkPoses<N>,
    influence: f64,
    out: &mut [SelfWitness],
) -> Result<usize, GeometryError> {
    let mut world = [WorldCore::EMPTY; C];
    world_cores(model, poses, &mut world)?;
    let mut count = 0;
    for (first, second) in model.self_pairs() {
        let (w1, w2) = (&world[first], &world[second]);
        let (a1, e1, r1, b1) = (w1.a, w1.b, w1.radius, model.shapes()[first].body);
        let (a2, e2, r2, b2) = (w2.a, w2.b, w2.radius, model.shapes()[second].body);
        // Bounding spheres first: √(centre distance²) − both bounds is a lower bound.
        let bounds = 0.5 * ((e1 - a1).norm() + (e2 - a2).norm()) + r1 + r2;
        let gap = ((a1 + e1) * 0.5 - (a2 + e2) * 0.5).norm() - bounds;
        if gap >= influence {
            continue;
        }
        let distance = libm::sqrt(segment_segment_sq(&a1, &e1, &a2, &e2)) - r1 - r2;
        if distance.is_nan() || distance >= influence {
            continue;
        }
        let (d1, d2) = (e1 - a1, e2 - a2);
        let (s, t) = segment_segment_params(&a1, &d1, &a2, &d2);
        let (p, q) = (a1 + d1 * s, a2 + d2 * t);
        let w = SelfWitness {
            first,
            second,
            bodies: [b1, b2],
            distance,
            points: [p, q],
            normal: unit_or(p - q, Vector3::z()),
        };
        if count < out.len() {
            out[count] = w;
            count += 1;
        } else if let Some(worst) = out
            .iter_mut()
            .max_by(|x, y| x.distance.total_cmp(&y.distance))
            .filter(|worst| worst.distance > distance)
        {
            *worst = w;
        }
    }
    Ok(count)
}

impl<const N: usize> MobileManipulator<N> {
    /// The velocity Jacobian of the world point `point` fixed to `body` at `state` (whose
    /// link poses are `poses`): `ṗ = Σ joints[j]·θ̇_j + Σ base[i]·u_i`, per unit time, with the
    /// base command u of [`jacobian`](Self::jacobian). Writes the `dof` joint columns (zero
    /// for the joints after `body`) and the base columns; returns how many base columns.
    pub fn point_jacobian(
        &self,
        state: &RobotState<N>,
        poses: &LinkPoses<N>,
        body: Body,
        point: &Vector3<f64>,
        joints: &mut [Vector3<f64>; N],
        base: &mut [Vector3<f64>; 3],
    ) -> usize {
        let dof = self.dof();
        // Joint j (1-based) moves the links j.. and the tip.
        let moved_by = match body {
            Body::Cart | Body::Link(0) => 0,
            Body::Link(i) => i.min(dof),
            Body::Tip => dof,
        };
        let arm_joints = self.arm().joints();
        for (j, col) in joints.iter_mut().enumerate() {
            *col = Vector3::zeros();
            if j >= moved_by {
                continue;
            }
            // The URDF link frame of joint j is its joint frame: its axis and origin.
            let Some(link) = poses.get(Body::Link(j + 1)) else {
                continue;
            };
            let axis = link.rotation * arm_joints[j].axis;
            *col = if arm_joints[j].kind == JointKind::Prismatic {
                axis
            } else {
                axis.cross(&(point - link.translation))
            };
        }
        let mut angular = [Vector3::zeros(); 3];
        self.base()
            .jacobian_columns(state.cart, point, base, &mut angular)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::distance::core_obstacle;
    use crate::collision::{
        iiwa14_collision_model, Capsule, Cylinder, HalfSpace, OrientedBox, Sphere,
    };

    fn obstacles() -> [Obstacle; 5] {
        [
            Sphere::new(Vector3::new(0.5, 0.2, 1.0), 0.1)
                .unwrap()
                .into(),
            Capsule::new(
                Vector3::new(0.4, -0.5, 0.0),
                Vector3::new(0.4, -0.5, 2.0),
                0.05,
            )
            .unwrap()
            .into(),
            HalfSpace::new(Vector3::z(), 0.1).unwrap().into(),
            OrientedBox::new(
                Vector3::new(-0.4, 0.3, 0.9),
                Vector3::new(0.1, 0.2, 0.15),
                *nalgebra::Rotation3::from_euler_angles(0.3, 0.2, -0.5).matrix(),
            )
            .unwrap()
            .into(),
            Cylinder::new(
                Vector3::new(0.3, 0.4, 0.6),
                Vector3::new(-0.2, 0.6, 1.3),
                0.12,
            )
            .unwrap()
            .into(),
        ]
    }

    /// The signed distance of the world point `p` grown by `radius` to `o`, from the
    /// obstacle's own definition (not the segment code under test).
    fn point_distance(p: &Vector3<f64>, radius: f64, o: &Obstacle) -> f64 {
        match o {
            Obstacle::Sphere(s) => (p - s.center()).norm() - s.radius() - radius,
            Obstacle::Capsule(c) => {
                crate::collision::distance::point_segment_sq(p, &c.a(), &c.b()).sqrt()
                    - c.radius()
                    - radius
            }
            Obstacle::HalfSpace(h) => h.normal().dot(p) - h.offset() - radius,
            Obstacle::Box(b) => point_box_signed(&b.to_local(p), &b.half_extents()) - radius,
            Obstacle::Cylinder(c) => point_cylinder_signed(p, c) - radius,
        }
    }

    #[test]
    fn witness_distances_are_the_exact_ones_and_normals_are_their_gradients() {
        let robot = crate::iiwa14::<7>();
        let model = iiwa14_collision_model::<8>();
        let obstacles = obstacles();
        let mut checked = 0;
        for k in 0..400 {
            let mut s = robot.home();
            for (j, q) in s.q.iter_mut().enumerate() {
                *q = ((k * 7 + j * 13) as f64 * 0.37).sin() * 1.5;
            }
            let poses = robot.link_poses(&s);
            let mut out = [Witness::EMPTY; 64];
            let n = witnesses(&model, &poses, &obstacles, f64::INFINITY, &mut out).unwrap();
            assert_eq!(n, 8 * obstacles.len());
            let mut pairs = [SelfWitness::EMPTY; 16];
            let n_self = self_witnesses(&model, &poses, f64::INFINITY, &mut pairs).unwrap();
            // The smallest of them is the clearance, bit for bit.
            let smallest = out[..n]
                .iter()
                .map(|w| w.distance)
                .chain(pairs[..n_self].iter().map(|w| w.distance))
                .fold(f64::INFINITY, f64::min);
            let c = crate::collision::clearance(&model, &poses, &obstacles).unwrap();
            assert_eq!(smallest.to_bits(), c.distance.to_bits());
            for w in &out[..n] {
                let core = model.cores()[w.shape];
                let t = poses.get(w.body).unwrap();
                let (a, b) = (t.transform_point(&core.a()), t.transform_point(&core.b()));
                let o = &obstacles[w.obstacle];
                let exact = core_obstacle(&a, &b, core.radius(), o);
                assert_eq!(w.distance.to_bits(), exact.to_bits());
                assert!((w.normal.norm() - 1.0).abs() < 1e-12);
                // The witness point is on the core and attains the distance.
                assert!(crate::collision::distance::point_segment_sq(&w.point, &a, &b) < 1e-24);
                let at_point = point_distance(&w.point, core.radius(), o);
                assert!(
                    (at_point - exact).abs() < 1e-9,
                    "{w:?}: {at_point} against {exact}"
                );
                // Moving the whole shape along the normal raises the distance at unit rate
                // (away from an edge or face change).
                let h = 1e-6;
                let moved =
                    core_obstacle(&(a + w.normal * h), &(b + w.normal * h), core.radius(), o);
                if exact > 1e-3 {
                    assert!(
                        ((moved - exact) / h - 1.0).abs() < 1e-3,
                        "{w:?}: rate {}",
                        (moved - exact) / h
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000);
    }

    #[test]
    fn only_pairs_within_the_influence_distance_the_closest_kept() {
        let robot = crate::iiwa14::<7>();
        let model = iiwa14_collision_model::<8>();
        let obstacles = obstacles();
        let poses = robot.link_poses(&robot.home());
        let mut all = [Witness::EMPTY; 64];
        let n = witnesses(&model, &poses, &obstacles, 0.3, &mut all).unwrap();
        assert!(n > 0 && n < 32);
        assert!(all[..n].iter().all(|w| w.distance < 0.3));
        let mut two = [Witness::EMPTY; 2];
        assert_eq!(
            witnesses(&model, &poses, &obstacles, 0.3, &mut two).unwrap(),
            2
        );
        let mut d: Vec<f64> = all[..n].iter().map(|w| w.distance).collect();
        d.sort_by(f64::total_cmp);
        let mut got = [two[0].distance, two[1].distance];
        got.sort_by(f64::total_cmp);
        assert_eq!(got, [d[0], d[1]]);
    }

    #[test]
    fn self_witness_distances_agree_with_the_capsule_distance() {
        let robot = crate::iiwa14::<7>();
        let model = iiwa14_collision_model::<8>();
        assert!(model.self_pairs().count() > 0);
        let mut seen = 0;
        for k in 0..100 {
            let mut s = robot.home();
            for (j, q) in s.q.iter_mut().enumerate() {
                *q = ((k * 5 + j * 11) as f64 * 0.41).sin() * 2.0;
            }
            let poses = robot.link_poses(&s);
            let mut out = [SelfWitness::EMPTY; 64];
            let n = self_witnesses(&model, &poses, f64::INFINITY, &mut out).unwrap();
            assert_eq!(n, model.self_pairs().count());
            for w in &out[..n] {
                let shape = |i: usize| {
                    let c = model.cores()[i];
                    let t = poses.get(model.shapes()[i].body).unwrap();
                    Capsule::new(
                        t.transform_point(&c.a()),
                        t.transform_point(&c.b()),
                        c.radius(),
                    )
                    .unwrap()
                };
                let exact =
                    crate::collision::distance::capsule_capsule(&shape(w.first), &shape(w.second));
                assert!((w.distance - exact).abs() < 1e-9, "{w:?}: {exact}");
                assert!((w.normal.norm() - 1.0).abs() < 1e-12);
                seen += 1;
            }
        }
        assert!(seen > 100);
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // j and w index the columns and the state alike
    fn point_jacobian_matches_finite_differences() {
        let robot = crate::iiwa14::<7>();
        let mut s = robot.home();
        s.q = [0.3, -0.8, 0.5, 1.1, -0.4, 0.9, 0.2];
        s.cart.psi = 0.4;
        let body = Body::Link(4);
        let local = Vector3::new(0.02, -0.05, 0.1);
        let world = |s: &RobotState<7>| {
            robot
                .link_poses(s)
                .get(body)
                .unwrap()
                .transform_point(&local)
        };
        let poses = robot.link_poses(&s);
        let p = world(&s);
        let (mut joints, mut base) = ([Vector3::zeros(); 7], [Vector3::zeros(); 3]);
        let nb = robot.point_jacobian(&s, &poses, body, &p, &mut joints, &mut base);
        assert_eq!(nb, 2);
        let h = 1e-7;
        for j in 0..7 {
            let mut s2 = s;
            s2.q[j] += h;
            let fd = (world(&s2) - p) / h;
            assert!(
                (fd - joints[j]).norm() < 1e-6,
                "joint {j}: {fd} against {}",
                joints[j]
            );
            if j >= 4 {
                assert_eq!(joints[j], Vector3::zeros());
            }
        }
        // The base columns: the wheels turned for a moment.
        let crate::Base::DiffDrive(cart) = robot.base() else {
            panic!()
        };
        for w in 0..2 {
            let mut speeds = crate::WheelSpeeds {
                left: 0.0,
                right: 0.0,
            };
            if w == 0 {
                speeds.left = 1.0
            } else {
                speeds.right = 1.0
            }
            let mut s2 = s;
            s2.cart = cart.integrate(s.cart, speeds, h);
            let fd = (world(&s2) - p) / h;
            assert!(
                (fd - base[w]).norm() < 1e-6,
                "wheel {w}: {fd} against {}",
                base[w]
            );
        }
    }
}
