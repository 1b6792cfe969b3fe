//! Exact distances between the primitives, and the signed distance the clearance is made of.
//!
//! Every robot shape is a sphere or a capsule, that is a *core* (a point or a segment) grown
//! by a radius `r`. Against an obstacle `B` with signed distance function `sd_B` (negative
//! inside), the value returned is
//!
//! ```text
//! d(A, B) = min over x in core(A) of sd_B(x)  −  r_A
//! ```
//!
//! - When `A` and `B` are apart it is their Euclidean distance, exactly (to rounding).
//! - It is 0 at contact and continuous everywhere.
//! - When they overlap it is minus the depth of the core's deepest point inside `B` grown by
//!   `r_A`. That is the exact signed distance (minus the penetration depth) for a sphere
//!   against anything, and for a capsule against a half-space, a sphere, or a capsule or box
//!   that the capsule's core segment does not cross. When the core segment crosses a capsule's
//!   core or the inside of a box or a cylinder, the true penetration depth (the shortest translation that
//!   separates them) can be larger than the value says: the value is then an upper bound
//!   of the true signed distance, still negative. A constraint `d ≥ margin ≥ 0` is therefore
//!   decided exactly; below zero the value is a consistent measure of depth.
//!
//! The boxes are handled in their own frame; a segment against a box is the minimum of a
//! convex, piecewise quadratic function of the segment parameter (the squared distance), found
//! piece by piece in closed form, and when the segment enters the box the minimum of a
//! piecewise linear one (the largest face distance), found at the crossings of its lines.
//!
//! A segment against a cylinder is the minimum of the cylinder's signed distance along the
//! segment, a convex function of the segment parameter (the signed distance of a convex set
//! is convex), found by golden-section search to the rounding of the parameter: every
//! candidate is a point of the segment, so the value is at most a few ulps of the segment's
//! length above the true minimum, never below it.

use nalgebra::Vector3;

use super::shapes::{Capsule, Cylinder, HalfSpace, Obstacle, OrientedBox, Sphere};

/// Squared distance from `p` to the segment `a`–`b` (a point if `a == b`).
#[inline]
pub fn point_segment_sq(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = b - a;
    let dd = d.norm_squared();
    let t = if dd > 0.0 {
        ((p - a).dot(&d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - p).norm_squared()
}

/// Below this `sin²` of the angle between two segments, the closed-form interior solution is
/// ill-conditioned and the end-point candidates are always checked too.
const PARALLEL_SIN2: f64 = 1e-6;

/// Squared distance between the segments `p1`–`q1` and `p2`–`q2` (either may be a point).
///
/// The squared distance is a convex quadratic of the two segment parameters on the unit
/// square: its minimum is the unconstrained one when that lies in the square, else on an edge
/// of the square, where it is a point–segment distance from one end point. Every candidate is
/// the distance of two actual points of the segments, so rounding can only err upwards.
#[inline]
pub fn segment_segment_sq(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let b = d1.dot(&d2);
    let c = d1.dot(&r);
    let f = d2.dot(&r);
    let denom = a * e - b * b;
    let mut best = f64::INFINITY;
    if denom > 0.0 {
        let s = (b * f - c * e) / denom;
        let t = (a * f - b * c) / denom;
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            best = (r + d1 * s - d2 * t).norm_squared();
            if denom > PARALLEL_SIN2 * a * e {
                return best;
            }
        }
    }
    best.min(point_segment_sq(p1, p2, q2))
        .min(point_segment_sq(q1, p2, q2))
        .min(point_segment_sq(p2, p1, q1))
        .min(point_segment_sq(q2, p1, q1))
}

/// Signed distance from `p` (in the box's frame) to the box of half extents `h` centred at
/// the origin: the Euclidean distance outside, minus the distance to the nearest face inside.
#[inline]
pub fn point_box_signed(p: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let q = p.abs() - h;
    let outside = q.sup(&Vector3::zeros()).norm();
    outside + q.max().min(0.0)
}

/// Signed distance from the world point `p` to the cylinder `c`: the Euclidean distance
/// outside, minus the distance to the nearest of its side and caps inside.
#[inline]
pub fn point_cylinder_signed(p: &Vector3<f64>, c: &Cylinder) -> f64 {
    let (z, rho) = c.to_axial(p);
    let (dz, dr) = (z.abs() - c.half_length(), rho - c.radius());
    if dz <= 0.0 && dr <= 0.0 {
        dz.max(dr)
    } else {
        libm::hypot(dz.max(0.0), dr.max(0.0))
    }
}

/// Golden-section steps of [`segment_cylinder_min`]: 0.618^80 ≈ 2e-17, below the rounding of
/// a parameter in [0, 1].
const CYLINDER_STEPS: usize = 80;

/// The parameter `t` in [0, 1] of the point of the segment `a`–`b` deepest in (or nearest
/// to) the cylinder `c`, and the cylinder's signed distance there (see the module docs).
pub fn segment_cylinder_min(a: &Vector3<f64>, b: &Vector3<f64>, c: &Cylinder) -> (f64, f64) {
    let d = b - a;
    let f = |t: f64| point_cylinder_signed(&(a + d * t), c);
    let (mut best_t, mut best) = (0.0, f(0.0));
    if a == b {
        return (best_t, best);
    }
    let end = f(1.0);
    if end < best {
        (best_t, best) = (1.0, end);
    }
    const G: f64 = 0.618_033_988_749_894_8;
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let (mut x1, mut x2) = (hi - G * (hi - lo), lo + G * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..CYLINDER_STEPS {
        if f1 <= f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - G * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + G * (hi - lo);
            f2 = f(x2);
        }
    }
    for (t, v) in [(x1, f1), (x2, f2)] {
        if v < best {
            (best_t, best) = (t, v);
        }
    }
    (best_t, best)
}

/// Squared distance from `p` (box frame) to the box, 0 inside.
#[inline(always)]
fn box_outside_sq(p: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    (p.abs() - h).sup(&Vector3::zeros()).norm_squared()
}

/// `min over t in [0,1] of sd_box(a + t (b − a))` for a segment given in the box's frame:
/// the exact distance when the segment misses the box, minus the deepest point's face
/// distance when it enters it.
pub fn segment_box_signed(a: &Vector3<f64>, b: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let d = b - a;
    // Breakpoints of the piecewise quadratic: where a coordinate crosses a face plane.
    let mut ts = [0.0f64; 8];
    let mut n = 1;
    for i in 0..3 {
        if d[i] != 0.0 {
            for plane in [h[i], -h[i]] {
                let t = (plane - a[i]) / d[i];
                if t > 0.0 && t < 1.0 {
                    ts[n] = t;
                    n += 1;
                }
            }
        }
    }
    ts[n] = 1.0;
    n += 1;
    // Insertion sort of the (at most six) interior breakpoints.
    for i in 2..n - 1 {
        let mut j = i;
        while j > 1 && ts[j - 1] > ts[j] {
            ts.swap(j - 1, j);
            j -= 1;
        }
    }
    let mut best = f64::INFINITY;
    // Whether a whole piece lies within every slab (then the segment enters the box, even
    // if rounding leaves the squared distance at its ends a hair above zero).
    let mut enters = false;
    for k in 0..n - 1 {
        let (lo, hi) = (ts[k], ts[k + 1]);
        let mid = a + d * (0.5 * (lo + hi));
        // On this piece each coordinate is above the box, below it, or within it throughout:
        // f(t) = Σ over the outside axes of (σ_i (a_i + t d_i) − h_i)², a quadratic.
        let mut num = 0.0;
        let mut den = 0.0;
        let mut outside = false;
        for i in 0..3 {
            let sigma = if mid[i] > h[i] {
                1.0
            } else if mid[i] < -h[i] {
                -1.0
            } else {
                continue;
            };
            outside = true;
            num += (sigma * a[i] - h[i]) * sigma * d[i];
            den += d[i] * d[i];
        }
        if !outside {
            enters = true;
            break;
        }
        // den = 0: the outside coordinates are constant on the piece, and so is f.
        let t = if den > 0.0 {
            (-num / den).clamp(lo, hi)
        } else {
            lo
        };
        best = best.min(box_outside_sq(&(a + d * t), h));
    }
    if !enters {
        return libm::sqrt(best);
    }
    // The segment meets the box: minimise g(t) = max_i (|a_i + t d_i| − h_i), the upper
    // envelope of six lines; its minimum is at an end or where two of the lines cross.
    let slope = |k: usize| if k % 2 == 0 { d[k / 2] } else { -d[k / 2] };
    let value0 = |k: usize| {
        if k % 2 == 0 {
            a[k / 2] - h[k / 2]
        } else {
            -a[k / 2] - h[k / 2]
        }
    };
    let g = |t: f64| (a + d * t).abs().zip_map(h, |p, hh| p - hh).max();
    let mut depth = g(0.0).min(g(1.0));
    for j in 0..6 {
        for k in j + 1..6 {
            let ds = slope(j) - slope(k);
            if ds != 0.0 {
                let t = (value0(k) - value0(j)) / ds;
                if t > 0.0 && t < 1.0 {
                    depth = depth.min(g(t));
                }
            }
        }
    }
    depth
}

/// The signed distance of the core segment `a`–`b` (a point if equal) grown by `radius`,
/// to `obstacle` (see the module docs for its meaning when they overlap).
#[inline]
pub fn core_obstacle(a: &Vector3<f64>, b: &Vector3<f64>, radius: f64, obstacle: &Obstacle) -> f64 {
    match obstacle {
        Obstacle::Sphere(s) => {
            libm::sqrt(point_segment_sq(&s.center(), a, b)) - s.radius() - radius
        }
        Obstacle::Capsule(c) => {
            libm::sqrt(segment_segment_sq(a, b, &c.a(), &c.b())) - c.radius() - radius
        }
        Obstacle::Box(bx) => {
            let (la, lb) = (bx.to_local(a), bx.to_local(b));
            if la == lb {
                point_box_signed(&la, &bx.half_extents()) - radius
            } else {
                segment_box_signed(&la, &lb, &bx.half_extents()) - radius
            }
        }
        Obstacle::HalfSpace(hs) => half_space_core(a, b, hs) - radius,
        Obstacle::Cylinder(c) => segment_cylinder_min(a, b, c).1 - radius,
    }
}

#[inline(always)]
fn half_space_core(a: &Vector3<f64>, b: &Vector3<f64>, hs: &HalfSpace) -> f64 {
    let n = hs.normal();
    n.dot(a).min(n.dot(b)) - hs.offset()
}

/// Signed distance between a capsule and an obstacle.
pub fn capsule_obstacle(capsule: &Capsule, obstacle: &Obstacle) -> f64 {
    core_obstacle(&capsule.a(), &capsule.b(), capsule.radius(), obstacle)
}

/// Signed distance between a sphere and an obstacle.
pub fn sphere_obstacle(sphere: &Sphere, obstacle: &Obstacle) -> f64 {
    let c = sphere.center();
    core_obstacle(&c, &c, sphere.radius(), obstacle)
}

/// Signed distance between two capsules (spheres convert into capsules with `a == b`).
pub fn capsule_capsule(first: &Capsule, second: &Capsule) -> f64 {
    libm::sqrt(segment_segment_sq(
        &first.a(),
        &first.b(),
        &second.a(),
        &second.b(),
    )) - first.radius()
        - second.radius()
}

/// Signed distance between a capsule and a box.
pub fn capsule_box(capsule: &Capsule, bx: &OrientedBox) -> f64 {
    capsule_obstacle(capsule, &Obstacle::Box(*bx))
}
