//! The collision model: link poses against an independent composition, the built-in iiwa14
//! shapes against Drake's primitives, the clearance against a brute force over every pair,
//! and the typed errors.

use mm_kinematics::collision::distance::{capsule_capsule, capsule_obstacle};
use mm_kinematics::collision::{
    clearance, clearance_at_least, default_cart_footprint, iiwa14_collision_model, Body, Capsule,
    ClearancePair, CollisionModel, Cylinder, GeometryError, GeometryField, HalfSpace, Obstacle,
    ObstacleSet, OrientedBox, ShapeKind, Sphere, IIWA14_DRAKE_CYLINDERS, IIWA14_PADDING,
};
use mm_kinematics::math::{rpy_matrix, RigidTransform};
use mm_kinematics::{iiwa14, ChainBuilder, Joint, JointKind, MobileManipulator, RobotState};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

type V = Vector3<f64>;

fn random_transform(rng: &mut Xoshiro256PlusPlus) -> RigidTransform {
    RigidTransform::from_xyz_rpy(
        [0, 1, 2].map(|_| rng.random_range(-0.3..0.3)),
        [0, 1, 2].map(|_| rng.random_range(-3.0..3.0)),
    )
}

fn compose(a: &RigidTransform, b: &RigidTransform) -> RigidTransform {
    RigidTransform {
        rotation: a.rotation * b.rotation,
        translation: a.rotation * b.translation + a.translation,
    }
}

fn close(a: &RigidTransform, b: &RigidTransform, tol: f64) -> bool {
    (a.rotation - b.rotation).amax() < tol && (a.translation - b.translation).amax() < tol
}

/// `frame_poses` against the plain URDF recursion T_i = T_{i-1}·origin_i·motion_i(q_i), on
/// random chains with arbitrary axes, prismatic joints and fixed transforms in between.
#[test]
fn frame_poses_match_urdf_composition() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    for _ in 0..500 {
        let dof = rng.random_range(1..=7usize);
        let mut builder = ChainBuilder::<7>::new();
        let mut reference = [RigidTransform::IDENTITY; 8];
        let mut t = RigidTransform::IDENTITY;
        let mut q = [0.0; 7];
        for (i, qi) in q.iter_mut().enumerate().take(dof) {
            if rng.random_bool(0.3) {
                let fixed = random_transform(&mut rng);
                builder.fixed(fixed);
                t = compose(&t, &fixed);
            }
            let origin = random_transform(&mut rng);
            let axis = if rng.random_bool(0.3) {
                V::z()
            } else {
                V::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
            };
            let prismatic = rng.random_bool(0.2);
            let kind = if prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            builder.joint(Joint::new(kind, origin, axis, -3.0, 3.0, 1.0).unwrap());
            *qi = rng.random_range(-3.0..3.0);
            let u = axis.normalize();
            let motion = if prismatic {
                RigidTransform {
                    rotation: Matrix3::identity(),
                    translation: u * *qi,
                }
            } else {
                RigidTransform {
                    rotation: Rotation3::from_axis_angle(&Unit::new_normalize(u), *qi).into_inner(),
                    translation: V::zeros(),
                }
            };
            t = compose(&compose(&t, &origin), &motion);
            reference[i] = t;
        }
        let tip = random_transform(&mut rng);
        builder.fixed(tip);
        reference[dof] = compose(&t, &tip);
        let chain = builder.build().unwrap();
        let mut out = [RigidTransform::IDENTITY; 8];
        assert_eq!(chain.frame_poses(&q, &mut out), dof + 1);
        for i in 0..=dof {
            assert!(
                close(&out[i], &reference[i], 1e-12),
                "frame {i} of {dof}: {:?} vs {:?}",
                out[i],
                reference[i]
            );
        }
        // The tip agrees with `tip_pose` too.
        let tip_pose = RigidTransform::from(chain.tip_pose(&q));
        assert!(close(&out[dof], &tip_pose, 1e-12));
        // A short buffer gets a prefix.
        let mut short = [RigidTransform::IDENTITY; 2];
        assert_eq!(chain.frame_poses(&q, &mut short), 2.min(dof + 1));
    }
}

/// World link poses of the mobile robot against its own frame positions and tip pose.
#[test]
fn link_poses_agree_with_forward_kinematics() {
    let robot: MobileManipulator<7> = iiwa14();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(12);
    for _ in 0..1000 {
        let state = random_state(&robot, &mut rng);
        let poses = robot.link_poses(&state);
        let mut points = [V::zeros(); 9];
        assert_eq!(robot.frame_positions(&state, &mut points), 9);
        for (i, p) in points.iter().enumerate().take(8) {
            let t = poses.get(Body::Link(i)).unwrap();
            assert!((t.translation - p).norm() < 1e-12, "link {i}");
        }
        let tip = RigidTransform::from(robot.forward_pose(&state));
        assert!(close(poses.get(Body::Tip).unwrap(), &tip, 1e-12));
        assert!((poses.get(Body::Tip).unwrap().translation - points[8]).norm() < 1e-12);
        let cart = poses.get(Body::Cart).unwrap();
        assert_eq!(cart.translation, V::new(state.cart.x, state.cart.y, 0.0));
        assert!(
            (cart.rotation * V::x() - V::new(state.cart.psi.cos(), state.cart.psi.sin(), 0.0))
                .norm()
                < 1e-15
        );
        assert!(poses.get(Body::Link(8)).is_none());
    }
}

fn random_state(robot: &MobileManipulator<7>, rng: &mut Xoshiro256PlusPlus) -> RobotState<7> {
    let mut s = robot.home();
    s.cart.x = rng.random_range(-1.0..1.0);
    s.cart.y = rng.random_range(-1.0..1.0);
    s.cart.psi = rng.random_range(-4.0..4.0);
    for (q, j) in s.q.iter_mut().zip(robot.arm().joints()) {
        *q = rng.random_range(j.lower..j.upper);
    }
    s
}

/// Drake's `iiwa14_spheres_collision.urdf` spheres (link, centre, radius), copied from
/// RobotLocomotion/drake (BSD-3-Clause) as test data.
const DRAKE_SPHERES: [(usize, [f64; 3], f64); 13] = [
    (1, [0.0, -0.03344534434, 0.1974815417], 0.07959901601),
    (2, [0.0, 0.203225991, -0.002065464272], 0.06602481863),
    (2, [0.0, -0.003217678485, 0.05239182903], 0.07959901601),
    (3, [0.0, 0.05241123123, 0.213459395], 0.06062598796),
    (3, [0.0, -0.002046062069, 0.03788349888], 0.06602481863),
    (3, [0.0, -0.001027406431, 0.2148769469], 0.06799385346),
    (4, [0.0, 0.1787589211, -0.001869578351], 0.06644602201),
    (4, [0.0, 0.003913255811, 0.05368034657], 0.05993984276),
    (5, [0.0, 0.0445161559, 0.2150550559], 0.05281876964),
    (5, [0.0, 9.478746123e-05, 0.0302530688], 0.06644602201),
    (6, [0.0, -0.01623589495, 0.00748218906], 0.06341754633),
    (7, [0.0, -0.001260393754, -0.001625199191], 0.05285650291),
    // Link 0 has no sphere there; its cylinder is checked below.
    (0, [-0.015, 0.0, 0.07], 0.0),
];

fn link_capsule(model: &CollisionModel<8>, link: usize) -> Capsule {
    let shape = model
        .shapes()
        .iter()
        .find(|s| s.body == Body::Link(link))
        .unwrap();
    shape.geometry.capsule()
}

/// Each capsule contains Drake's primitive cylinder of its link with the padding to spare
/// (sampled densely on the cylinder's boundary, which suffices for a convex capsule), and
/// Drake's collision spheres.
#[test]
fn builtin_iiwa14_contains_drake_primitives() {
    let model = iiwa14_collision_model::<8>();
    assert_eq!(model.len(), 8);
    for (link, xyz, rpy, length, radius) in IIWA14_DRAKE_CYLINDERS {
        let capsule = link_capsule(&model, link);
        let rot = rpy_matrix(rpy);
        let centre = V::from(xyz);
        let mut worst = f64::NEG_INFINITY;
        for i in 0..=40 {
            let z = -0.5 * length + length * i as f64 / 40.0;
            for k in 0..72 {
                let phi = k as f64 * core::f64::consts::TAU / 72.0;
                for rho in [radius, 0.5 * radius] {
                    let local = V::new(rho * phi.cos(), rho * phi.sin(), z);
                    let p = centre + rot * local;
                    let d = mm_kinematics::collision::distance::point_segment_sq(
                        &p,
                        &capsule.a(),
                        &capsule.b(),
                    )
                    .sqrt();
                    worst = worst.max(d - capsule.radius());
                }
            }
        }
        assert!(
            worst <= -IIWA14_PADDING + 1e-12,
            "link {link}: cylinder pokes out by {worst}"
        );
    }
    for (link, c, r) in DRAKE_SPHERES {
        let capsule = link_capsule(&model, link);
        let d = mm_kinematics::collision::distance::point_segment_sq(
            &V::from(c),
            &capsule.a(),
            &capsule.b(),
        )
        .sqrt();
        // Inside the padded capsule everywhere; for links 6 and 7, whose capsules were
        // built from these spheres, with the padding to spare.
        let spare = if link >= 6 { IIWA14_PADDING } else { 0.0 };
        assert!(
            d + r <= capsule.radius() - spare + 1e-12,
            "link {link}: Drake sphere pokes out by {}",
            d + r - capsule.radius()
        );
    }
}

#[test]
fn builtin_self_pairs_are_clear_at_home_and_neighbours_would_not_be() {
    let robot: MobileManipulator<7> = iiwa14();
    let model = iiwa14_collision_model::<8>();
    let pairs: Vec<_> = model.self_pairs().collect();
    // Bodies four or more links apart among links 0..=7: 4 + 3 + 2 + 1.
    assert_eq!(pairs.len(), 10);
    assert!(pairs.iter().all(|&(i, j)| j - i >= 4));
    let poses = robot.link_poses(&robot.home());
    let c = clearance(&model, &poses, &[]).unwrap();
    assert!(c.distance > 0.2, "{c:?}");
    // The figures of the built-in model's docs: three apart, links 1 and 4 are 5.6 cm
    // apart at home, and about 16 % of random joint vectors overlap (four apart: 0.6 %).
    let mut three = iiwa14_collision_model::<8>();
    three.add_self_pairs_with_gap(3);
    let c3 = clearance(&three, &poses, &[]).unwrap();
    assert!((c3.distance - 0.0557).abs() < 5e-4, "{c3:?}");
    assert_eq!(
        c3.pair,
        Some(ClearancePair::SelfCollision {
            first: 1,
            second: 4
        })
    );
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(14);
    let (mut over3, mut over4) = (0, 0);
    for _ in 0..4000 {
        let poses = robot.link_poses(&random_state(&robot, &mut rng));
        over3 += usize::from(clearance(&three, &poses, &[]).unwrap().distance < 0.0);
        over4 += usize::from(clearance(&model, &poses, &[]).unwrap().distance < 0.0);
    }
    assert!((500..800).contains(&over3), "{over3} of 4000");
    assert!(over4 < 60, "{over4} of 4000");
    // Two links apart, the elbow and the wrist capsules overlap even when stretched out.
    let mut two = iiwa14_collision_model::<8>();
    two.clear_self_pairs();
    two.add_self_pairs_with_gap(2);
    let c2 = clearance(&two, &poses, &[]).unwrap();
    assert!(c2.distance < 0.0, "{c2:?}");
}

/// The clearance (with its broad phase) equals the minimum over every pair computed with
/// the public distance functions, on random states and obstacle sets; and the threshold
/// test agrees with it.
#[test]
fn clearance_equals_brute_force_over_all_pairs() {
    clearance_equals_brute_force(13, 4);
}

/// As [`clearance_equals_brute_force_over_all_pairs`], with cylinders among the obstacles.
#[test]
fn clearance_equals_brute_force_with_cylinders() {
    clearance_equals_brute_force(14, 5);
}

/// 10⁴ random states, each with up to 8 obstacles of the first `kinds` kinds of
/// [`random_obstacle`].
fn clearance_equals_brute_force(seed: u64, kinds: u32) {
    let robot: MobileManipulator<7> = iiwa14();
    let mut model = iiwa14_collision_model::<9>();
    model
        .push(Body::Cart, default_cart_footprint(robot.cart().unwrap()))
        .unwrap();
    model.add_self_pair(8, 3).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut below_zero = 0;
    let mut self_closest = 0;
    for case in 0..10_000 {
        let state = random_state(&robot, &mut rng);
        let count = rng.random_range(0..=8usize);
        let obstacles: Vec<Obstacle> = (0..count)
            .map(|_| random_obstacle(&mut rng, &state, kinds))
            .collect();
        let poses = robot.link_poses(&state);
        let got = clearance(&model, &poses, &obstacles).unwrap();
        let world: Vec<Capsule> = model
            .shapes()
            .iter()
            .map(|s| s.geometry.capsule().transformed(poses.get(s.body).unwrap()))
            .collect();
        let mut want = f64::INFINITY;
        for w in &world {
            for o in &obstacles {
                want = want.min(capsule_obstacle(w, o));
            }
        }
        for (i, j) in model.self_pairs() {
            want = want.min(capsule_capsule(&world[i], &world[j]));
        }
        assert!(got.distance == want, "case {case}: {got:?} vs {want}");
        // The reported pair attains the distance.
        match got.pair {
            Some(ClearancePair::Obstacle { shape, obstacle }) => {
                let d = capsule_obstacle(&world[shape], &obstacles[obstacle]);
                assert!((d - got.distance).abs() < 1e-12);
            }
            Some(ClearancePair::SelfCollision { first, second }) => {
                self_closest += 1;
                let d = capsule_capsule(&world[first], &world[second]);
                assert!((d - got.distance).abs() < 1e-12);
            }
            None => assert_eq!(want, f64::INFINITY),
        }
        if want < 0.0 {
            below_zero += 1;
        }
        // The threshold form decides exactly what the value says, the value itself included
        // (a solver's current state must stay admissible against its own clearance).
        for threshold in [got.distance, want - 1e-9, want + 1e-9, 0.05, -0.1] {
            assert_eq!(
                clearance_at_least(&model, &poses, &obstacles, threshold).unwrap(),
                got.distance >= threshold,
                "case {case}, threshold {threshold}, clearance {want}"
            );
        }
    }
    assert!(below_zero > 500 && below_zero < 9_500, "{below_zero}");
    assert!(self_closest > 100, "{self_closest}");
    let poses = robot.link_poses(&robot.home());
    assert!(!clearance_at_least(&model, &poses, &[], f64::NAN).unwrap());
}

/// A random obstacle near the robot: sphere, capsule, box, half-space or cylinder (kind
/// drawn from `0..kinds`).
fn random_obstacle(rng: &mut Xoshiro256PlusPlus, state: &RobotState<7>, kinds: u32) -> Obstacle {
    let around = V::new(state.cart.x, state.cart.y, 0.9);
    let p = |rng: &mut Xoshiro256PlusPlus| {
        around
            + V::new(
                rng.random_range(-1.2..1.2),
                rng.random_range(-1.2..1.2),
                rng.random_range(-0.9..0.9),
            )
    };
    match rng.random_range(0..kinds) {
        0 => Sphere::new(p(rng), rng.random_range(0.0..0.3))
            .unwrap()
            .into(),
        1 => Capsule::new(p(rng), p(rng), rng.random_range(0.0..0.2))
            .unwrap()
            .into(),
        2 => {
            let rot = Rotation3::from_euler_angles(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            );
            let h = V::new(
                rng.random_range(0.02..0.5),
                rng.random_range(0.02..0.5),
                rng.random_range(0.02..0.5),
            );
            OrientedBox::new(p(rng), h, rot.into_inner())
                .unwrap()
                .into()
        }
        4 => Cylinder::new(p(rng), p(rng), rng.random_range(0.0..0.2))
            .unwrap()
            .into(),
        _ => {
            let n = V::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                1.0,
            )
            .normalize();
            HalfSpace::new(n, rng.random_range(-0.3..0.5))
                .unwrap()
                .into()
        }
    }
}

#[test]
fn the_cart_footprint_moves_with_the_cart() {
    let robot: MobileManipulator<7> = iiwa14();
    let mut model = CollisionModel::<1>::new(7);
    let footprint = default_cart_footprint(robot.cart().unwrap());
    model.push(Body::Cart, footprint).unwrap();
    let mut state = robot.home();
    state.cart.x = 2.0;
    state.cart.psi = core::f64::consts::FRAC_PI_2;
    // Turned a quarter: the axle runs along world x, from x = 1.75 to 2.25, height 0.2.
    let pillar: Obstacle = Capsule::new(V::new(2.5, 0.0, 0.0), V::new(2.5, 0.0, 2.0), 0.05)
        .unwrap()
        .into();
    let c = clearance(&model, &robot.link_poses(&state), &[pillar]).unwrap();
    assert!((c.distance - (0.25 - 0.2 - 0.05)).abs() < 1e-12, "{c:?}");
}

#[test]
fn bad_shapes_are_typed_errors() {
    let o = V::zeros();
    assert_eq!(
        Sphere::new(o, -0.1),
        Err(GeometryError::NegativeRadius {
            shape: ShapeKind::Sphere
        })
    );
    assert_eq!(
        Sphere::new(V::new(f64::NAN, 0.0, 0.0), 0.1),
        Err(GeometryError::NonFinite {
            shape: ShapeKind::Sphere,
            field: GeometryField::Center
        })
    );
    assert_eq!(
        Capsule::new(o, V::new(0.0, f64::INFINITY, 0.0), 0.1),
        Err(GeometryError::NonFinite {
            shape: ShapeKind::Capsule,
            field: GeometryField::B
        })
    );
    assert_eq!(
        Capsule::new(o, o, f64::NAN),
        Err(GeometryError::NonFinite {
            shape: ShapeKind::Capsule,
            field: GeometryField::Radius
        })
    );
    // A zero-length capsule is a sphere, a zero radius a segment: both valid.
    assert!(Capsule::new(o, o, 0.1).is_ok());
    // A cylinder needs an axis; its error names the shape.
    assert_eq!(
        Cylinder::new(o, o, 0.1),
        Err(GeometryError::ZeroLength {
            shape: ShapeKind::Cylinder
        })
    );
    assert_eq!(
        Cylinder::new(o, V::new(f64::MAX, 0.0, 0.0), 0.1).unwrap_err(),
        Cylinder::new(o, V::new(-f64::MAX, f64::MAX, 0.0), 0.1).unwrap_err()
    );
    assert_eq!(
        Cylinder::new(o, V::z(), -1.0),
        Err(GeometryError::NegativeRadius {
            shape: ShapeKind::Cylinder
        })
    );
    assert_eq!(
        GeometryError::ZeroLength {
            shape: ShapeKind::Cylinder
        }
        .to_string(),
        "Cylinder: a and b must differ"
    );
    assert!(Cylinder::new(o, V::z(), 0.0).is_ok());
    assert!(Capsule::new(o, V::x(), 0.0).is_ok());
    assert_eq!(
        OrientedBox::axis_aligned(o, V::new(0.1, 0.0, 0.1)),
        Err(GeometryError::NonPositiveHalfExtent { axis: 1 })
    );
    assert_eq!(
        OrientedBox::axis_aligned(o, V::new(0.1, 0.1, -1.0)),
        Err(GeometryError::NonPositiveHalfExtent { axis: 2 })
    );
    let skew = Matrix3::new(1.0, 1e-5, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert!(matches!(
        OrientedBox::new(o, V::new(0.1, 0.1, 0.1), skew),
        Err(GeometryError::NonOrthonormalRotation { .. })
    ));
    let nearly = Rotation3::from_euler_angles(0.1, 0.2, 0.3).into_inner() * (1.0 + 1e-8);
    assert!(OrientedBox::new(o, V::new(0.1, 0.1, 0.1), nearly).is_ok());
    assert!(matches!(
        HalfSpace::new(V::new(0.0, 0.0, 1.0 + 2e-9), 0.0),
        Err(GeometryError::NonUnitNormal { .. })
    ));
    assert!(HalfSpace::new(V::new(0.0, 0.0, 1.0 + 5e-10), 0.0).is_ok());
    assert!(matches!(
        HalfSpace::new(V::new(0.0, 0.0, 0.0), 0.0),
        Err(GeometryError::NonUnitNormal { .. })
    ));
    assert_eq!(
        HalfSpace::new(V::z(), f64::NAN),
        Err(GeometryError::NonFinite {
            shape: ShapeKind::HalfSpace,
            field: GeometryField::Offset
        })
    );
    // The messages name the shape and the argument.
    let msg = GeometryError::NonFinite {
        shape: ShapeKind::Box,
        field: GeometryField::HalfExtents,
    }
    .to_string();
    assert_eq!(msg, "Box: half_extents must be finite");
}

#[test]
fn bad_models_are_typed_errors_and_change_nothing() {
    let mut model = iiwa14_collision_model::<9>();
    let before = model;
    let s = Sphere::new(V::zeros(), 0.1).unwrap();
    assert_eq!(
        model.push(Body::Link(8), s),
        Err(GeometryError::NoSuchLink { link: 8, last: 7 })
    );
    assert_eq!(model, before);
    assert_eq!(
        model.add_self_pair(2, 3),
        Err(GeometryError::AdjacentPair {
            first: 2,
            second: 3
        })
    );
    assert_eq!(
        model.add_self_pair(2, 8),
        Err(GeometryError::NoSuchShape { index: 8, len: 8 })
    );
    assert_eq!(model, before);
    assert_eq!(model.push(Body::Tip, s), Ok(8));
    assert_eq!(
        model.push(Body::Link(1), s),
        Err(GeometryError::Full { capacity: 9 })
    );
    // The tip is rigid with link 7, and the cart with link 0.
    assert!(model.add_self_pair(8, 6).is_err());
    assert!(model.add_self_pair(8, 5).is_ok());
    // Poses of another arm.
    let robot: MobileManipulator<7> = iiwa14();
    let six = CollisionModel::<2>::new(6);
    assert_eq!(
        clearance(&six, &robot.link_poses(&robot.home()), &[]),
        Err(GeometryError::ModelMismatch { model: 6, poses: 7 })
    );
}

#[test]
fn obstacle_set_holds_and_moves_obstacles() {
    let mut set = ObstacleSet::<2>::new();
    assert!(set.is_empty());
    let s = Sphere::new(V::new(1.0, 0.0, 1.0), 0.1).unwrap();
    assert_eq!(set.push(s), Ok(0));
    assert_eq!(set.push(HalfSpace::new(V::z(), 0.0).unwrap()), Ok(1));
    assert_eq!(set.push(s), Err(GeometryError::Full { capacity: 2 }));
    assert_eq!(set.len(), 2);
    let moved = Sphere::new(V::new(2.0, 0.0, 1.0), 0.1).unwrap();
    *set.get_mut(0).unwrap() = moved.into();
    assert_eq!(set.as_slice()[0], Obstacle::Sphere(moved));
    assert!(set.get_mut(2).is_none());
    assert_eq!(set.iter().count(), 2);
    set.clear();
    assert!(set.as_slice().is_empty());
}
