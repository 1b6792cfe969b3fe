//! The distance functions against an independent computation, 10⁴ random pairs of each kind,
//! to 1e-9 m.
//!
//! The reference never uses the implementation's closed forms: every distance is the minimum
//! over the robot core's segment parameter of an independently written point distance (to a
//! point, to a segment by candidate points, to a box by sequential projection onto its slabs
//! in world coordinates, to a half-space), found by golden-section search to 1e-13 in the
//! parameter. That is valid because each of these point distances is convex along a line
//! (the signed distance function of a convex set is convex), and it is accurate to
//! |segment| · 1e-13 in the value, far below the tolerance.

use mm_kinematics::collision::distance::{capsule_capsule, capsule_obstacle, sphere_obstacle};
use mm_kinematics::collision::{Capsule, Cylinder, HalfSpace, Obstacle, OrientedBox, Sphere};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

const TOL: f64 = 1e-9;

/// Pairs per kind: 10⁴, or `COLLISION_PAIRS` for a longer run.
fn pairs() -> usize {
    std::env::var("COLLISION_PAIRS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000)
}

type V = Vector3<f64>;

/// Golden-section minimum of a convex `f` on [0, 1], ends included.
fn golden_min(f: impl Fn(f64) -> f64) -> f64 {
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut x1 = hi - phi * (hi - lo);
    let mut x2 = lo + phi * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    while hi - lo > 1e-13 {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - phi * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + phi * (hi - lo);
            f2 = f(x2);
        }
    }
    f(0.0).min(f(1.0)).min(f1).min(f2).min(f(0.5 * (lo + hi)))
}

/// Distance from `p` to the segment `a`–`b`: the nearest of the two ends and of the foot of
/// the perpendicular (when it falls between the ends).
fn ref_point_segment(p: &V, a: &V, b: &V) -> f64 {
    let mut best = (p - a).norm().min((p - b).norm());
    let len = (b - a).norm();
    if len > 0.0 {
        let u = (b - a) / len;
        let s = (p - a).dot(&u);
        if s > 0.0 && s < len {
            best = best.min((p - (a + u * s)).norm());
        }
    }
    best
}

/// Signed distance from `p` to a box, in world coordinates: inside, the largest face-plane
/// distance; outside, the distance to the projection found by projecting onto the three
/// slabs in turn (exact for orthogonal slabs; repeated for good measure).
fn ref_point_box(p: &V, center: &V, half: &V, rot: &Matrix3<f64>) -> f64 {
    let axes = [rot.column(0), rot.column(1), rot.column(2)];
    let s: Vec<f64> = axes.iter().map(|u| u.dot(&(p - center))).collect();
    if (0..3).all(|k| s[k].abs() <= half[k]) {
        return (0..3)
            .map(|k| s[k].abs() - half[k])
            .fold(f64::NEG_INFINITY, f64::max);
    }
    let mut x = *p;
    for _ in 0..3 {
        for k in 0..3 {
            let sk = axes[k].dot(&(x - center));
            let clamped = sk.clamp(-half[k], half[k]);
            x -= axes[k] * (sk - clamped);
        }
    }
    (p - x).norm()
}

/// Signed distance from `p` to the cylinder with cap centres `a`, `b` and radius `r`, from
/// its nearest point: measured from `a` along the axis and from the axis, clamped into the
/// solid for a point outside; inside, minus the nearest of the two caps and the side.
fn ref_point_cylinder(p: &V, a: &V, b: &V, r: f64) -> f64 {
    let len = (b - a).norm();
    let u = (b - a) / len;
    let s = (p - a).dot(&u);
    let radial = p - a - u * s;
    let rho = radial.norm();
    if (0.0..=len).contains(&s) && rho <= r {
        return -(s.min(len - s).min(r - rho));
    }
    let along = a + u * s.clamp(0.0, len);
    let nearest = if rho > r {
        along + radial * (r / rho)
    } else {
        along + radial
    };
    (p - nearest).norm()
}

/// The reference signed distance of a core segment grown by `r` to an obstacle given by its
/// point signed distance.
fn ref_core(a: &V, b: &V, r: f64, sd: impl Fn(&V) -> f64) -> f64 {
    golden_min(|t| sd(&(a + (b - a) * t))) - r
}

fn ref_obstacle(a: &V, b: &V, r: f64, o: &RefObstacle) -> f64 {
    match o {
        RefObstacle::Sphere(c, rr) => ref_core(a, b, r, |x| (x - c).norm() - rr),
        RefObstacle::Capsule(p, q, rr) => ref_core(a, b, r, |x| ref_point_segment(x, p, q) - rr),
        RefObstacle::Box(c, h, rot) => ref_core(a, b, r, |x| ref_point_box(x, c, h, rot)),
        RefObstacle::Half(n, off) => ref_core(a, b, r, |x| n.dot(x) - off),
        RefObstacle::Cylinder(p, q, rr) => ref_core(a, b, r, |x| ref_point_cylinder(x, p, q, *rr)),
    }
}

/// The raw numbers of an obstacle, kept apart from the implementation's types.
enum RefObstacle {
    Sphere(V, f64),
    Capsule(V, V, f64),
    Box(V, V, Matrix3<f64>),
    Half(V, f64),
    Cylinder(V, V, f64),
}

fn unit(rng: &mut Xoshiro256PlusPlus) -> V {
    loop {
        let v = V::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

fn point(rng: &mut Xoshiro256PlusPlus, scale: f64) -> V {
    V::new(
        rng.random_range(-scale..scale),
        rng.random_range(-scale..scale),
        rng.random_range(-scale..scale),
    )
}

fn radius(rng: &mut Xoshiro256PlusPlus) -> f64 {
    if rng.random_bool(0.05) {
        0.0
    } else {
        rng.random_range(0.0..0.3)
    }
}

/// A robot core segment: generic, degenerate, or related to `towards` (a direction of the
/// obstacle) so that parallel, crossing and touching configurations are well represented.
fn segment(rng: &mut Xoshiro256PlusPlus, towards: Option<(V, V)>) -> (V, V) {
    let a = point(rng, 1.0);
    match rng.random_range(0..10u32) {
        0 => (a, a),
        1 | 2 if towards.is_some() => {
            // Nearly or exactly parallel to the obstacle's axis, offset a little.
            let (p, q) = towards.unwrap();
            let tilt = if rng.random_bool(0.3) {
                V::zeros()
            } else {
                unit(rng) * 10f64.powf(rng.random_range(-12.0..-2.0))
            };
            let offset = unit(rng) * rng.random_range(0.0..0.5);
            let s = rng.random_range(-0.5..1.5);
            let len = rng.random_range(0.1..1.5);
            let dir = (q - p).try_normalize(0.0).unwrap_or(V::x()) + tilt;
            let start = p + (q - p) * s + offset;
            (start, start + dir * len)
        }
        3 if towards.is_some() => {
            // Through a point of the obstacle's core.
            let (p, q) = towards.unwrap();
            let through = p + (q - p) * rng.random_range(0.0..1.0);
            let d = unit(rng) * rng.random_range(0.05..1.0);
            let s = rng.random_range(0.0..1.0);
            (through - d * s, through + d * (1.0 - s))
        }
        _ => (a, a + unit(rng) * rng.random_range(0.0..1.5)),
    }
}

fn random_rotation(rng: &mut Xoshiro256PlusPlus) -> Matrix3<f64> {
    let axis = nalgebra::Unit::new_normalize(unit(rng));
    UnitQuaternion::from_axis_angle(&axis, rng.random_range(-3.2..3.2))
        .to_rotation_matrix()
        .into_inner()
}

/// A random obstacle of `kind` (0 sphere, 1 capsule, 2 box, 3 half-space, 4 cylinder), with its raw
/// numbers and a core segment (for the generators of nearby robot segments).
fn obstacle(rng: &mut Xoshiro256PlusPlus, kind: u32) -> (Obstacle, RefObstacle, (V, V)) {
    match kind {
        0 => {
            let c = point(rng, 0.8);
            let r = radius(rng);
            (
                Sphere::new(c, r).unwrap().into(),
                RefObstacle::Sphere(c, r),
                (c, c),
            )
        }
        1 => {
            let (p, q) = segment(rng, None);
            let r = radius(rng);
            (
                Capsule::new(p, q, r).unwrap().into(),
                RefObstacle::Capsule(p, q, r),
                (p, q),
            )
        }
        2 => {
            let c = point(rng, 0.6);
            let h = V::new(
                rng.random_range(0.02..0.8),
                rng.random_range(0.02..0.8),
                rng.random_range(0.02..0.8),
            );
            let rot = if rng.random_bool(0.2) {
                Matrix3::identity()
            } else {
                random_rotation(rng)
            };
            // A box axis as the "core": segments along it run parallel to faces.
            let axis = rot.column(rng.random_range(0..3usize)).into_owned();
            (
                OrientedBox::new(c, h, rot).unwrap().into(),
                RefObstacle::Box(c, h, rot),
                (c - axis * 0.5, c + axis * 0.5),
            )
        }
        4 => {
            let (p, q) = loop {
                let (p, q) = segment(rng, None);
                if (q - p).norm() > 1e-3 {
                    break (p, q);
                }
            };
            let r = radius(rng);
            (
                Cylinder::new(p, q, r).unwrap().into(),
                RefObstacle::Cylinder(p, q, r),
                (p, q),
            )
        }
        _ => {
            let n = unit(rng);
            let off = rng.random_range(-1.0..1.0);
            let base = n * off;
            let t = n.cross(&unit(rng)).try_normalize(1e-6).unwrap_or(V::x());
            (
                HalfSpace::new(n, off).unwrap().into(),
                RefObstacle::Half(n, off),
                (base, base + t),
            )
        }
    }
}

/// Runs 10⁴ pairs of robot `sphere`/capsule against obstacle `kind`; returns how many were
/// overlapping and how many within 1 cm of contact (so the test can see it covered those).
fn check_kind(seed: u64, robot_sphere: bool, kind: u32) -> (usize, usize) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let (mut inside, mut near) = (0, 0);
    let mut worst = 0.0f64;
    for case in 0..pairs() {
        let (o, reference, core) = obstacle(&mut rng, kind);
        let (a, b) = if robot_sphere {
            let c = if rng.random_bool(0.3) {
                core.0 + (core.1 - core.0) * rng.random_range(0.0..1.0) + point(&mut rng, 0.2)
            } else {
                point(&mut rng, 1.0)
            };
            (c, c)
        } else {
            segment(&mut rng, Some(core))
        };
        let r = radius(&mut rng);
        let got = if robot_sphere {
            sphere_obstacle(&Sphere::new(a, r).unwrap(), &o)
        } else {
            capsule_obstacle(&Capsule::new(a, b, r).unwrap(), &o)
        };
        let want = ref_obstacle(&a, &b, r, &reference);
        let err = (got - want).abs();
        worst = worst.max(err);
        assert!(
            err <= TOL,
            "kind {kind} sphere {robot_sphere} case {case}: got {got}, reference {want}, \
             a {a:?} b {b:?} r {r} obstacle {o:?}"
        );
        if want < 0.0 {
            inside += 1;
        }
        if want.abs() < 0.01 {
            near += 1;
        }
    }
    eprintln!("kind {kind} sphere {robot_sphere}: worst error {worst:e}, {inside} overlapping, {near} within 1 cm");
    (inside, near)
}

fn check_covered((inside, near): (usize, usize)) {
    assert!(inside > pairs() / 50, "only {inside} overlapping pairs");
    assert!(near > pairs() / 500, "only {near} pairs near contact");
}

#[test]
fn sphere_against_sphere() {
    check_covered(check_kind(1, true, 0));
}

#[test]
fn sphere_against_capsule() {
    check_covered(check_kind(2, true, 1));
}

#[test]
fn sphere_against_box() {
    check_covered(check_kind(3, true, 2));
}

#[test]
fn sphere_against_half_space() {
    check_covered(check_kind(4, true, 3));
}

#[test]
fn capsule_against_sphere() {
    check_covered(check_kind(5, false, 0));
}

#[test]
fn capsule_against_capsule() {
    check_covered(check_kind(6, false, 1));
}

#[test]
fn capsule_against_box() {
    check_covered(check_kind(7, false, 2));
}

#[test]
fn capsule_against_half_space() {
    check_covered(check_kind(8, false, 3));
}

#[test]
fn sphere_against_cylinder() {
    check_covered(check_kind(9, true, 4));
}

#[test]
fn capsule_against_cylinder() {
    check_covered(check_kind(10, false, 4));
}

/// A cylinder against capsules apart from it, by brute force: the smallest distance between
/// points sampled on the robot's core segment and on the cylinder's surface (caps on polar
/// grids, the side on a grid of heights and angles), minus the capsule's radius. A sampled
/// distance is never below the true one, and above it by at most the sampling's spacing.
#[test]
fn cylinder_distance_against_sampled_surface() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let (nt, nz, nr, nphi) = (101, 60, 30, 240);
    let mut checked = 0;
    while checked < 60 {
        let (Obstacle::Cylinder(cyl), ..) = obstacle(&mut rng, 4) else {
            unreachable!()
        };
        let (a, b) = segment(&mut rng, Some((cyl.a(), cyl.b())));
        let r = radius(&mut rng);
        let got = capsule_obstacle(&Capsule::new(a, b, r).unwrap(), &Obstacle::Cylinder(cyl));
        if got < 0.02 {
            continue; // overlapping or nearly: the surface samples do not bound those
        }
        let u = cyl.axis();
        let e1 = u
            .cross(&if u.x.abs() < 0.9 { V::x() } else { V::y() })
            .normalize();
        let e2 = u.cross(&e1);
        let ring = |k: usize| {
            let phi = std::f64::consts::TAU * k as f64 / nphi as f64;
            e1 * phi.cos() + e2 * phi.sin()
        };
        let mut surface = Vec::new();
        for k in 0..nphi {
            let w = ring(k);
            for i in 0..=nz {
                let z = cyl.a() + (cyl.b() - cyl.a()) * (i as f64 / nz as f64);
                surface.push(z + w * cyl.radius());
            }
            for j in 0..=nr {
                let rho = cyl.radius() * j as f64 / nr as f64;
                surface.push(cyl.a() + w * rho);
                surface.push(cyl.b() + w * rho);
            }
        }
        let mut sampled = f64::INFINITY;
        for i in 0..=nt {
            let x = a + (b - a) * (i as f64 / nt as f64);
            for s in &surface {
                sampled = sampled.min((x - s).norm());
            }
        }
        let sampled = sampled - r;
        // Spacing: along the segment, around the rim, across the caps and along the side.
        let spacing = (b - a).norm() / nt as f64
            + std::f64::consts::TAU * cyl.radius() / nphi as f64
            + cyl.radius() / nr as f64
            + 2.0 * cyl.half_length() / nz as f64;
        assert!(
            got <= sampled + 1e-12,
            "case {checked}: {got} is above the sampled distance {sampled}"
        );
        assert!(
            sampled - got <= spacing,
            "case {checked}: {got} is {} below the sampled distance {sampled} (spacing {spacing})",
            sampled - got
        );
        checked += 1;
    }
}

/// Self-collision pairs are capsule–capsule too, through `capsule_capsule`.
#[test]
fn capsule_pair_function_matches_reference() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
    for _ in 0..pairs() {
        let (p, q) = segment(&mut rng, None);
        let (a, b) = segment(&mut rng, Some((p, q)));
        let (r1, r2) = (radius(&mut rng), radius(&mut rng));
        let got = capsule_capsule(
            &Capsule::new(a, b, r1).unwrap(),
            &Capsule::new(p, q, r2).unwrap(),
        );
        let want = ref_core(&a, &b, r1, |x| ref_point_segment(x, &p, &q) - r2);
        assert!((got - want).abs() <= TOL, "got {got}, want {want}");
        // Symmetric, as a distance must be.
        let swapped = capsule_capsule(
            &Capsule::new(p, q, r2).unwrap(),
            &Capsule::new(a, b, r1).unwrap(),
        );
        assert!((got - swapped).abs() <= TOL);
    }
}

/// Where the value is the exact signed distance (module docs), check it on constructed
/// penetrations whose depth is known by hand.
#[test]
fn penetration_depths_known_by_hand() {
    let c = |a: [f64; 3], b: [f64; 3], r| Capsule::new(a.into(), b.into(), r).unwrap();
    let floor: Obstacle = HalfSpace::new(V::z(), 0.0).unwrap().into();
    // A capsule lying 0.05 deep in the floor (its lowest point at -0.05).
    let lying = c([0.0, 0.0, 0.05], [1.0, 0.0, 0.15], 0.1);
    assert!((capsule_obstacle(&lying, &floor) + 0.05).abs() < 1e-15);
    // Two spheres 0.1 apart with radii 0.2 and 0.3 overlap by 0.4.
    let s: Obstacle = Sphere::new(V::zeros(), 0.3).unwrap().into();
    let ball = Sphere::new(V::new(0.1, 0.0, 0.0), 0.2).unwrap();
    assert!((sphere_obstacle(&ball, &s) + 0.4).abs() < 1e-15);
    // A sphere centred 0.1 inside a box face: it must move 0.1 + r to get out.
    let bx: Obstacle = OrientedBox::axis_aligned(V::zeros(), V::new(1.0, 1.0, 1.0))
        .unwrap()
        .into();
    let inner = Sphere::new(V::new(0.9, 0.0, 0.0), 0.05).unwrap();
    assert!((sphere_obstacle(&inner, &bx) + 0.15).abs() < 1e-15);
    // Parallel capsules 0.1 apart, radii 0.1 each: overlap 0.1.
    let pillar: Obstacle = c([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1).into();
    let beside = c([0.1, 0.0, 0.2], [0.1, 0.0, 0.8], 0.1);
    assert!((capsule_obstacle(&beside, &pillar) + 0.1).abs() < 1e-15);
    // Just apart, at contact, and far.
    let apart = c([0.25, 0.0, 0.2], [0.25, 0.0, 0.8], 0.1);
    assert!((capsule_obstacle(&apart, &pillar) - 0.05).abs() < 1e-15);
}
