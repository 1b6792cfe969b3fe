//! The broad phase and the passes behind [`clearance`](super::clearance) and
//! [`clearance_at_least`](super::clearance_at_least): the robot's shapes placed in the world
//! with bounding spheres, lane-by-lane bounds of every shape against one obstacle, and the
//! exact distances of the pairs those bounds do not rule out.

use nalgebra::Vector3;

use super::distance::{core_obstacle, point_segment_sq, segment_segment_sq};
use super::{
    Clearance, ClearancePair, CollisionModel, GeometryError, LinkPoses, Obstacle, OrientedBox,
};

/// A robot shape in the world, with its bounding sphere.
#[derive(Clone, Copy)]
pub(super) struct WorldCore {
    pub(super) a: Vector3<f64>,
    pub(super) b: Vector3<f64>,
    pub(super) radius: f64,
    pub(super) centre: Vector3<f64>,
    pub(super) bound: f64,
}

impl WorldCore {
    pub(super) const EMPTY: Self = Self {
        a: Vector3::new(0.0, 0.0, 0.0),
        b: Vector3::new(0.0, 0.0, 0.0),
        radius: 0.0,
        centre: Vector3::new(0.0, 0.0, 0.0),
        bound: 0.0,
    };
}

#[inline(always)]
pub(super) fn world_cores<const N: usize, const C: usize>(
    model: &CollisionModel<C>,
    poses: &LinkPoses<N>,
    out: &mut [WorldCore; C],
) -> Result<(), GeometryError> {
    if model.dof() != poses.dof() {
        return Err(GeometryError::ModelMismatch {
            model: model.dof(),
            poses: poses.dof(),
        });
    }
    for ((o, shape), core) in out.iter_mut().zip(model.shapes()).zip(model.cores()) {
        // `push` checked the link against the model's dof, which equals the poses'.
        let Some(t) = poses.get(shape.body) else {
            return Err(GeometryError::ModelMismatch {
                model: model.dof(),
                poses: poses.dof(),
            });
        };
        let a = t.transform_point(&core.a());
        let b = if core.half_length() == 0.0 {
            a
        } else {
            t.transform_point(&core.b())
        };
        *o = WorldCore {
            a,
            b,
            radius: core.radius(),
            centre: (a + b) * 0.5,
            bound: core.half_length() + core.radius(),
        };
    }
    Ok(())
}

/// Absolute slack (metres) on every pruning test: a pair is skipped only when its bound
/// clears the limit by more than rounding in the bound could account for, so that skipping
/// never changes the result (the exact values come from the same scalar formulas as without
/// the broad phase).
const SLACK: f64 = 1e-9;

/// The shapes in the world lane by lane (structure of arrays), so that an obstacle's bound
/// against every shape is a plain loop the compiler turns into packed SIMD.
struct Lanes<const C: usize> {
    a: [[f64; C]; 3],
    b: [[f64; C]; 3],
    centre: [[f64; C]; 3],
    /// `1 / |b − a|²`, 0 for a sphere.
    inv_len2: [f64; C],
    radius: [f64; C],
    /// Bounding-sphere radius (half length plus radius).
    bound: [f64; C],
}

// The lane loops index several arrays alike, with a bound the optimiser can see: plain
// index loops are what vectorises.
#[allow(clippy::needless_range_loop)]
impl<const C: usize> Lanes<C> {
    fn of(world: &[WorldCore; C], len: usize) -> Self {
        let mut l = Self {
            a: [[0.0; C]; 3],
            b: [[0.0; C]; 3],
            centre: [[0.0; C]; 3],
            inv_len2: [0.0; C],
            radius: [0.0; C],
            bound: [0.0; C],
        };
        for (i, w) in world.iter().enumerate().take(len) {
            for k in 0..3 {
                l.a[k][i] = w.a[k];
                l.b[k][i] = w.b[k];
                l.centre[k][i] = w.centre[k];
            }
            let d2 = (w.b - w.a).norm_squared();
            l.inv_len2[i] = if d2 > 0.0 { 1.0 / d2 } else { 0.0 };
            l.radius[i] = w.radius;
            l.bound[i] = w.bound;
        }
        l
    }

    /// Approximately, the lowest value of `n · x` over each core: `min(n·a, n·b)`.
    #[inline(always)]
    fn lowest_along(&self, n: &Vector3<f64>, len: usize, out: &mut [f64; C]) {
        for i in 0..len {
            let da = n.x * self.a[0][i] + n.y * self.a[1][i] + n.z * self.a[2][i];
            let db = n.x * self.b[0][i] + n.y * self.b[1][i] + n.z * self.b[2][i];
            out[i] = da.min(db);
        }
    }

    /// Approximately, the squared distance from `p` to each core.
    #[inline(always)]
    fn point_to_cores_sq(&self, p: &Vector3<f64>, len: usize, out: &mut [f64; C]) {
        for i in 0..len {
            let (ax, ay, az) = (self.a[0][i], self.a[1][i], self.a[2][i]);
            let (dx, dy, dz) = (self.b[0][i] - ax, self.b[1][i] - ay, self.b[2][i] - az);
            let t = ((p.x - ax) * dx + (p.y - ay) * dy + (p.z - az) * dz) * self.inv_len2[i];
            let t = t.clamp(0.0, 1.0);
            let (ex, ey, ez) = (ax + dx * t - p.x, ay + dy * t - p.y, az + dz * t - p.z);
            out[i] = ex * ex + ey * ey + ez * ez;
        }
    }

    /// Approximately, the squared distance from each shape's centre to the segment `p`–`q`.
    #[inline(always)]
    fn centres_to_segment_sq(
        &self,
        p: &Vector3<f64>,
        q: &Vector3<f64>,
        len: usize,
        out: &mut [f64; C],
    ) {
        let u = q - p;
        let uu = u.norm_squared();
        let inv = if uu > 0.0 { 1.0 / uu } else { 0.0 };
        for i in 0..len {
            let (cx, cy, cz) = (
                self.centre[0][i] - p.x,
                self.centre[1][i] - p.y,
                self.centre[2][i] - p.z,
            );
            let t = ((cx * u.x + cy * u.y + cz * u.z) * inv).clamp(0.0, 1.0);
            let (ex, ey, ez) = (u.x * t - cx, u.y * t - cy, u.z * t - cz);
            out[i] = ex * ex + ey * ey + ez * ez;
        }
    }

    /// Approximately, `Σ_k gap_k²` over the box's three axes, `gap_k` being how far each
    /// core's extent along axis k (in the box's frame) stays outside the box's: every point
    /// of the core is at least the root of it from the box (0 when the extents all overlap).
    #[inline(always)]
    fn cores_to_box_gaps_sq(&self, bx: &OrientedBox, len: usize, out: &mut [f64; C]) {
        let (c, h, r) = (bx.center(), bx.half_extents(), bx.rotation());
        for i in 0..len {
            let pa = [self.a[0][i] - c.x, self.a[1][i] - c.y, self.a[2][i] - c.z];
            let pb = [self.b[0][i] - c.x, self.b[1][i] - c.y, self.b[2][i] - c.z];
            let mut sum = 0.0;
            for k in 0..3 {
                // Column k of the rotation is the box's axis k.
                let la = r[(0, k)] * pa[0] + r[(1, k)] * pa[1] + r[(2, k)] * pa[2];
                let lb = r[(0, k)] * pb[0] + r[(1, k)] * pb[1] + r[(2, k)] * pb[2];
                let gap = (la.min(lb) - h[k]).max(-h[k] - la.max(lb)).max(0.0);
                sum += gap * gap;
            }
            out[i] = sum;
        }
    }
}

/// Whether a squared distance `dist2`, whose root minus `grow` is at most a pair's value, may
/// still be below `limit` (`k ≤ 0`: the value is at least `−grow ≥ limit`).
#[inline(always)]
fn may_be_below(dist2: f64, grow: f64, limit: f64) -> bool {
    let k = limit + grow + SLACK;
    k > 0.0 && dist2 < k * k
}

/// Whether [`may_be_below`] holds for any lane, with `grow = add + lane_grow[i]` (as the
/// per-pair test adds them), or any `v` is 0 when `zero_passes`. Branch-free, so that it
/// vectorises; `limit` only falls during a pass, so when no lane passes here none passes
/// the per-pair test later either, and the obstacle is skipped whole.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // three arrays indexed alike
fn any_below<const C: usize>(
    v: &[f64; C],
    add: f64,
    lane_grow: &[f64; C],
    limit: f64,
    zero_passes: bool,
    len: usize,
) -> bool {
    let mut any = false;
    for i in 0..len {
        let k = limit + (add + lane_grow[i]) + SLACK;
        any |= ((k > 0.0) & (v[i] < k * k)) | (zero_passes & (v[i] == 0.0));
    }
    any
}

/// Whether a half-space's lowest value `v[i]` over any core `i`, less the offset and the
/// shape's radius, may be below `limit`.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // two arrays indexed alike
fn any_half_space<const C: usize>(
    v: &[f64; C],
    offset: f64,
    radius: &[f64; C],
    limit: f64,
    len: usize,
) -> bool {
    let mut any = false;
    for i in 0..len {
        any |= v[i] - offset - radius[i] - SLACK < limit;
    }
    any
}

/// The pass compiled for the widest vectors the processor has (AVX-512, else AVX2, else
/// the SSE2 baseline), through `pulp`'s safe dispatch: the bound loops of [`Lanes`] then
/// run eight or four shapes at a time. The arithmetic is the same IEEE operations at every
/// width (no contraction into fused multiply-adds), so the result is too.
pub(super) fn dispatch_pass<const STOP: bool, const N: usize, const C: usize>(
    model: &CollisionModel<C>,
    poses: &LinkPoses<N>,
    obstacles: &[Obstacle],
    limit: f64,
) -> Result<Clearance, GeometryError> {
    struct Job<'a, const STOP: bool, const N: usize, const C: usize> {
        model: &'a CollisionModel<C>,
        poses: &'a LinkPoses<N>,
        obstacles: &'a [Obstacle],
        limit: f64,
    }
    impl<const STOP: bool, const N: usize, const C: usize> pulp::WithSimd for Job<'_, STOP, N, C> {
        type Output = Result<Clearance, GeometryError>;

        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
            let mut world = [WorldCore::EMPTY; C];
            world_cores(self.model, self.poses, &mut world)?;
            Ok(pass::<STOP, C>(
                self.model,
                &world,
                self.obstacles,
                self.limit,
            ))
        }
    }
    let job = Job::<STOP, N, C> {
        model,
        poses,
        obstacles,
        limit,
    };
    crate::simd::Width::vectorize_widest(job)
}

/// The pass both entry points share: half-spaces first (often the closest: a floor), then
/// the other obstacles in slice order, then the self-collision pairs, shapes in model
/// order. A pair's exact value is computed only when its bound does not clear `limit`;
/// with `STOP` the first pair below `limit` is returned, otherwise `limit` follows the
/// smallest value found and the first pair attaining the minimum is returned.
#[inline(always)]
fn pass<const STOP: bool, const C: usize>(
    model: &CollisionModel<C>,
    world: &[WorldCore; C],
    obstacles: &[Obstacle],
    limit: f64,
) -> Clearance {
    let len = model.len();
    // A full model gets loops of constant length, which unroll and vectorise better.
    if len == C {
        pass_n::<STOP, C>(model, world, C, obstacles, limit)
    } else {
        pass_n::<STOP, C>(model, world, len, obstacles, limit)
    }
}

#[inline(always)]
fn pass_n<const STOP: bool, const C: usize>(
    model: &CollisionModel<C>,
    world: &[WorldCore; C],
    len: usize,
    obstacles: &[Obstacle],
    mut limit: f64,
) -> Clearance {
    let mut best = Clearance {
        distance: limit,
        pair: None,
    };
    macro_rules! found {
        ($d:expr, $pair:expr) => {{
            let d = $d;
            if d < best.distance {
                best = Clearance {
                    distance: d,
                    pair: Some($pair),
                };
                if STOP {
                    return best;
                }
                limit = d;
            }
        }};
    }
    let lanes = Lanes::of(world, len);
    let mut v = [0.0; C];
    let pair = |shape, obstacle| ClearancePair::Obstacle { shape, obstacle };
    for (k, o) in obstacles.iter().enumerate() {
        if let Obstacle::HalfSpace(hs) = o {
            lanes.lowest_along(&hs.normal(), len, &mut v);
            let offset = hs.offset();
            if !any_half_space(&v, offset, &lanes.radius, limit, len) {
                continue;
            }
            for (i, w) in world.iter().enumerate().take(len) {
                if v[i] - offset - w.radius - SLACK < limit {
                    found!(core_obstacle(&w.a, &w.b, w.radius, o), pair(i, k));
                }
            }
        }
    }
    for (k, o) in obstacles.iter().enumerate() {
        match o {
            Obstacle::HalfSpace(_) => {}
            Obstacle::Sphere(s) => {
                lanes.point_to_cores_sq(&s.center(), len, &mut v);
                let r = s.radius();
                if !any_below(&v, r, &lanes.radius, limit, false, len) {
                    continue;
                }
                for (i, w) in world.iter().enumerate().take(len) {
                    if may_be_below(v[i], r + w.radius, limit) {
                        found!(core_obstacle(&w.a, &w.b, w.radius, o), pair(i, k));
                    }
                }
            }
            Obstacle::Capsule(cap) => {
                // The obstacle's core against each shape's bounding sphere.
                lanes.centres_to_segment_sq(&cap.a(), &cap.b(), len, &mut v);
                let r = cap.radius();
                if !any_below(&v, r, &lanes.bound, limit, false, len) {
                    continue;
                }
                for (i, w) in world.iter().enumerate().take(len) {
                    if may_be_below(v[i], r + w.bound, limit) {
                        found!(core_obstacle(&w.a, &w.b, w.radius, o), pair(i, k));
                    }
                }
            }
            Obstacle::Cylinder(cyl) => {
                // The cylinder lies inside the capsule on its axis with its radius: that
                // capsule's bound (its core against each shape's bounding sphere) holds.
                lanes.centres_to_segment_sq(&cyl.a(), &cyl.b(), len, &mut v);
                let r = cyl.radius();
                if !any_below(&v, r, &lanes.bound, limit, false, len) {
                    continue;
                }
                for (i, w) in world.iter().enumerate().take(len) {
                    if may_be_below(v[i], r + w.bound, limit) {
                        found!(core_obstacle(&w.a, &w.b, w.radius, o), pair(i, k));
                    }
                }
            }
            Obstacle::Box(bx) => {
                // The core's extents against the box's along its axes; a core whose extents
                // all overlap the box's is never skipped.
                lanes.cores_to_box_gaps_sq(bx, len, &mut v);
                if !any_below(&v, 0.0, &lanes.radius, limit, true, len) {
                    continue;
                }
                for (i, w) in world.iter().enumerate().take(len) {
                    if v[i] == 0.0 || may_be_below(v[i], w.radius, limit) {
                        found!(core_obstacle(&w.a, &w.b, w.radius, o), pair(i, k));
                    }
                }
            }
        }
    }
    for (first, second) in model.self_pairs() {
        let (wi, wj) = (&world[first], &world[second]);
        // The bounding spheres, then the longer core against the shorter shape's sphere.
        if !may_be_below(
            (wi.centre - wj.centre).norm_squared(),
            wi.bound + wj.bound,
            limit,
        ) {
            continue;
        }
        let (short, long) = if wi.bound - wi.radius <= wj.bound - wj.radius {
            (wi, wj)
        } else {
            (wj, wi)
        };
        if may_be_below(
            point_segment_sq(&short.centre, &long.a, &long.b),
            long.radius + short.bound,
            limit,
        ) {
            found!(
                libm::sqrt(segment_segment_sq(&wi.a, &wi.b, &wj.a, &wj.b)) - wi.radius - wj.radius,
                ClearancePair::SelfCollision { first, second }
            );
        }
    }
    best
}
