//! Damped least squares (DLS): the standard Jacobian method, on the same problem, constraints
//! and projection as BAORNN and PSO, as a baseline.
//!
//! Variables of a tick: the joint increments Δθ (rad or m) and the base command integrated over
//! the tick ρ = u·Ts (for a cart the wheel rotations φ̇·Ts, rad, so that both are angles and
//! the damping weighs them alike; for an omnidirectional base the body displacements; none for
//! a fixed base). Their 3 × (m + b) position Jacobian J = [J_θ | J_ρ] has base columns that
//! only move the tip the ways the base can (for a cart h = 0 holds by construction). One
//! iteration:
//!
//! 1. e = x_r − F(Θ), its length capped at `max_error_step` (a far target would otherwise ask
//!    for one enormous linear step);
//! 2. y = (J·Jᵀ + μ²·I)⁻¹·e with a damping that grows only near singularities:
//!    μ² = μ_min² + μ_max²·(1 − (σ_min/ε)²) when the smallest singular value σ_min < ε;
//! 3. Δθ = J_θᵀ·y, Δρ = J_ρᵀ·y; the joints and base command are updated, the base integrated
//!    from Θ_k with the new command, and the state projected with the same P_Ω;
//! 4. a joint or command entry already on a bound whose step points outward is dropped from J
//!    and the system solved again (an active set), and the step is then scaled as a whole so
//!    that it stays within the tick's joint box and command limits: clipping entries one by
//!    one would turn it off the descent direction, and the robot could stall far from the
//!    target. With acceleration limits the box is only a·Ts² wide, and scaling the whole
//!    step by its tightest joint stalls the robot instead: there the variable that leaves
//!    the box first is fixed on its bound and the rest solved again (saturation in the null
//!    space, see `saturate_tightest`), the error is measured where the candidate would
//!    come back to following the target (where it would stop, for a target at rest;
//!    [`TickContext::following_state`]), and the columns are scaled as that point moves
//!    (see `valued_columns`);
//! 5. the best state of the tick is kept.
//!
//! # Clearance: a velocity damper, and a back-off that is the guarantee
//!
//! With a clearance constraint ([`TrackingProblem::with_clearance`]) two mechanisms act.
//!
//! **The back-off (the hard guarantee).** A projected proposal that is not
//! [admissible](crate::FeasibleSet::admissible) is backed off: the whole step (primary and
//! posture) is halved and re-projected, up to [`CLEARANCE_BACKOFFS`] times. If none of these
//! is admissible the iteration keeps the previous candidate and the tick's iterations stop
//! (the linearised step would only ask for the same move again). Every candidate is thus
//! admissible, and so is the best one (at worst Θ_k): no returned state has less clearance
//! than min(margin, clearance(Θ_k)), whatever the damper below computes.
//!
//! **The velocity damper (what makes DLS slide along an obstacle).** Alone, the back-off
//! stops DLS in front of an obstacle on its path: the linearised step points into it, and
//! halving it keeps pointing there. The damper (Faverjon and Tournassoud's, 1987) turns the step
//! instead. At each candidate every
//! robot-shape/obstacle pair and self-collision pair closer than d_s + d_i (d_s the tick's
//! threshold min(margin, clearance(Θ_k)), d_i = [`DlsParams::influence_distance`]) gives a
//! row, up to [`DAMPER_PAIRS`] of the closest
//! ([`witnesses`](mm_kinematics::collision::witnesses)): with p its witness point on the
//! robot shape and n the unit normal from the obstacle, the distance changes over the step
//! Δ = (Δθ, Δρ) by about a·Δ, a = nᵀ·J_p (J_p the point's Jacobian, base columns included),
//! and the row asks
//!
//! ```text
//! a·Δ ≥ −ξ·Ts·(d − d_s − δ)/d_i          (ξ = DlsParams::damper_gain, δ = DAMPER_BUFFER)
//! ```
//!
//! so a pair may approach at most at the speed ξ·(d − d_s − δ)/d_i, which falls to zero 5 mm
//! above the threshold, and one closer than that is asked to move away. The damped least-squares step is then the minimiser of
//! ‖J·Δ − e‖² + μ²·‖Δ‖²_{W⁻¹} under these rows (the same metric, so an unconstrained row
//! changes nothing), solved by Hildreth's dual coordinate ascent with the step's own
//! factor (no new factorisation: one triangular solve per row, at most 32 sweeps); the
//! posture step is dropped in an iteration where it would break a row. The joint box then
//! scales the step by α ≤ 1 (and the back-off by ½ᵏ), which keeps every row whose
//! right-hand side is ≤ 0 (d ≥ d_s + δ) and may break one asking a pair to move away. The
//! damper is a linearisation: it may propose a step that the exact clearance rejects, and
//! the back-off then shortens it; that is the guarantee, not the rows.
//!
//! Measured on the pillar of `tests/clearance.rs` (`docs/notes/clearance.md`): with the
//! damper DLS goes round the pillar (settled error 1.5 mm, margin kept) where the back-off
//! alone stays behind it (114 mm). The outcome depends on ξ and d_i (the test prints a
//! sweep: 8 of its 12 settings settle within about 4 mm, one stalls at 300 mm, the largest
//! d_i slows the arm 11-50 mm behind). Without the buffer δ (6 of 12 within 4 mm, 13-292 mm
//! for the rest) a pair that reached the threshold sat on it, where the damper's
//! linearisation error made the exact test reject the steps and the arm stop again.
//! `influence_distance = 0` turns the damper off.
//!
//! Fixed-size algebra only: no heap, no_std. Each iteration costs one Jacobian pass and
//! one objective evaluation; both count as evaluations.
//!
//! Tasks beyond the tip position come through the objective's [`Residual`]: the pose task
//! stacks three rotation rows (ω_err = log(R_target·Rᵀ), weighted by w_r) on the position
//! rows, the axis task two rows across the tool axis; the system is then 6 × 6 (unused rows
//! padded with an identity block that leaves them out). Posture is a secondary task in the
//! null space of the primary one; the base preference w_b weighs the base variables by
//! 1/(1 + w_b)² in the metric. A position-only objective runs the 3 × 3 path unchanged.

use mm_kinematics::RobotState;
use nalgebra::{SMatrix, SVector, Vector3, Vector6};

use crate::budget::{check_duration, default_clock, Clock, TickBudget};
use crate::error::CoreError;
use crate::motion::Motion;
use crate::objective::{Residual, Target};
use crate::problem::{peak_rate, TrackingProblem};
use crate::projection::Constraint;
use crate::solver::{TickOutcome, TrackingSolver};
use crate::tick::{SearchStats, TickContext};

mod damper;
mod factor;

use damper::{damper_rows, project_on_damper, DamperRow};
pub use damper::{DAMPER_BUFFER, DAMPER_PAIRS};
use factor::{damped_factor3, damped_factor6, Solve};

/// How many times a DLS step that breaks the clearance constraint is halved before the tick
/// gives up moving (see the module docs).
pub const CLEARANCE_BACKOFFS: u32 = 8;

/// Parameters of [`Dls`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DlsParams {
    /// Iterations per tick (≥ 1).
    pub iterations: u32,
    /// Largest damping μ_max, reached at a singularity (default 0.05).
    pub damping: f64,
    /// Damping always present, μ_min (default 1e-4): keeps the 3 × 3 system well posed.
    pub min_damping: f64,
    /// Smallest singular value ε below which damping sets in (default 0.05).
    pub singular_threshold: f64,
    /// Cap on the task-space error used per iteration, metres (default 0.05).
    pub max_error_step: f64,
    /// Cap on the rotation error used per iteration, radians (default 0.2), for the pose and
    /// axis tasks.
    pub max_rotation_step: f64,
    /// What a tick may spend (2 evaluations per iteration, a Jacobian pass and the value,
    /// 1 to evaluate the start; time checked before each iteration).
    pub budget: TickBudget,
    /// With a clearance constraint: the velocity damper acts on the robot-shape/obstacle
    /// pairs closer than the tick's clearance threshold d_s plus this much, metres (default
    /// 0.2; 0 turns the damper off and leaves the back-off alone; see the module docs).
    pub influence_distance: f64,
    /// The damper's gain ξ, m/s (default 0.3): a pair at distance d may approach by at most
    /// ξ·Ts·(d − d_s − δ)/`influence_distance` per iteration (δ = [`DAMPER_BUFFER`]).
    pub damper_gain: f64,
}

impl Default for DlsParams {
    fn default() -> Self {
        Self {
            iterations: 1,
            damping: 0.05,
            min_damping: 1e-4,
            singular_threshold: 0.05,
            max_error_step: 0.05,
            max_rotation_step: 0.2,
            budget: TickBudget::NONE,
            influence_distance: 0.2,
            damper_gain: 0.3,
        }
    }
}

impl DlsParams {
    /// Checks every field.
    pub fn validated(self) -> Result<Self, CoreError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if self.iterations == 0 {
            return Err(CoreError::InvalidParameter { name: "iterations" });
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return Err(CoreError::InvalidParameter { name: "damping" });
        }
        if !positive(self.min_damping) {
            return Err(CoreError::InvalidParameter {
                name: "min_damping",
            });
        }
        if !positive(self.singular_threshold) {
            return Err(CoreError::InvalidParameter {
                name: "singular_threshold",
            });
        }
        if !positive(self.max_error_step) {
            return Err(CoreError::InvalidParameter {
                name: "max_error_step",
            });
        }
        if !positive(self.max_rotation_step) {
            return Err(CoreError::InvalidParameter {
                name: "max_rotation_step",
            });
        }
        if !(self.influence_distance.is_finite() && self.influence_distance >= 0.0) {
            return Err(CoreError::InvalidParameter {
                name: "influence_distance",
            });
        }
        if !positive(self.damper_gain) {
            return Err(CoreError::InvalidParameter {
                name: "damper_gain",
            });
        }
        self.budget.validated()?;
        Ok(self)
    }
}

/// The DLS baseline solver (deterministic: it draws no random numbers).
#[derive(Clone, Debug)]
pub struct Dls<const N: usize> {
    params: DlsParams,
    clock: Option<Clock>,
}

impl<const N: usize> Dls<N> {
    /// A solver with checked `params`.
    pub fn new(params: DlsParams) -> Result<Self, CoreError> {
        Self::with_clock(params, default_clock())
    }

    /// As [`new`](Self::new), with the clock `max_duration` is measured by.
    pub fn with_clock(params: DlsParams, clock: Option<Clock>) -> Result<Self, CoreError> {
        let params = params.validated()?;
        check_duration(params.budget.max_duration, clock)?;
        Ok(Self { params, clock })
    }

    /// Does nothing: DLS draws no random numbers (as [`TrackingSolver::reseed`]).
    pub fn reseed(&mut self, _seed: u64) {}

    /// "dls" (as [`TrackingSolver::name`]).
    pub fn name(&self) -> &'static str {
        "dls"
    }

    /// The parameters.
    pub fn params(&self) -> &DlsParams {
        &self.params
    }
}

/// One iteration's task columns, in an R-row task space.
struct TaskColumns<const R: usize, const N: usize> {
    error: SVector<f64, R>,
    joints: [SVector<f64, R>; N],
    /// The base command's columns (the first `nb`: two wheels, three body velocities, none).
    base: [SVector<f64, R>; 3],
    nb: usize,
    /// Rows from `pad` on are unused: an identity block there keeps them out of the damping.
    pad: usize,
}

/// Per-tick constants of the step computation.
struct StepSetup<'a, const N: usize> {
    params: &'a DlsParams,
    m: usize,
    ts: f64,
    /// Box limit of each base command entry.
    lim: [f64; 3],
    lower: &'a [f64; N],
    upper: &'a [f64; N],
    /// Metric weight of the base variables, 1/(1 + w_b)² (1 for the plain task).
    base_metric: f64,
    /// Nominal joints and gain of the null-space posture task.
    posture: Option<(&'a [f64; N], f64)>,
    /// The arm's position limits, when the null space pushes joints away from them
    /// ([`limit_push`]).
    avoid: Option<([f64; N], [f64; N])>,
    /// Whether a step that leaves the box saturates its tightest variable and solves again
    /// ([`saturate_tightest`]) instead of only being scaled as a whole.
    saturate: bool,
}

/// Joint and base-command steps of one iteration.
#[derive(Clone, Copy)]
struct Step<const N: usize> {
    joints: [f64; N],
    base: [f64; 3],
}

/// Steps 2 and 4 of the module docs: the damped least-squares step with its active set, and
/// the null-space posture step (zero without a posture task). Returns both, and when
/// saturation fixed a variable the free step before it did (see [`PLAIN_BACKOFFS`]), or
/// `None` when the system cannot be factored.
fn dls_step<const R: usize, const N: usize, F: Solve<R>>(
    setup: &StepSetup<'_, N>,
    cols: &TaskColumns<R, N>,
    candidate: &RobotState<N>,
    command_now: [f64; 3],
    damped_factor: fn(&DlsParams, &SMatrix<f64, R, R>) -> Option<F>,
    damper: &[DamperRow<N>],
) -> Option<(Step<N>, Step<N>, Option<Step<N>>)> {
    let (p, m, ts, lim, nb) = (setup.params, setup.m, setup.ts, setup.lim, cols.nb);
    let (lower, upper, wm) = (setup.lower, setup.upper, setup.base_metric);
    // Active set: a variable on a bound whose step points outward is dropped and the
    // system solved again (at most m + b times).
    let mut frozen = [false; N];
    let mut base_frozen = [false; 3];
    let mut step = [0.0; N];
    let mut base_step = [0.0; 3];
    let mut factor = None;
    let mut plain = None;
    // With saturation, a frozen variable keeps the step it was saturated at (zero for one
    // dropped on its bound) and the free ones solve for what is left of the error.
    let mut error = cols.error;
    for _ in 0..m + nb + 1 {
        // J·Jᵀ, its lower triangle summed and mirrored (the same sums, in the same order, as
        // adding the full outer products).
        let mut jjt = SMatrix::<f64, R, R>::zeros();
        let mut add = |col: &SVector<f64, R>, w: Option<f64>| {
            for c in 0..R {
                for r in c..R {
                    let v = col[r] * col[c];
                    jjt[(r, c)] += w.map_or(v, |w| v * w);
                }
            }
        };
        for (col, &f) in cols.joints[..m].iter().zip(&frozen[..m]) {
            if !f {
                add(col, None);
            }
        }
        for (col, &f) in cols.base[..nb].iter().zip(&base_frozen) {
            if !f {
                add(col, Some(wm));
            }
        }
        for c in 0..R {
            for r in c + 1..R {
                jjt[(c, r)] = jjt[(r, c)];
            }
        }
        for r in cols.pad..R {
            jjt[(r, r)] += 1.0;
        }
        let chol = damped_factor(p, &jjt)?;
        let y = chol.solve(&error);
        let mut changed = false;
        for j in 0..m {
            if frozen[j] {
                continue;
            }
            step[j] = cols.joints[j].dot(&y);
            let q = candidate.q[j];
            let outward = (q >= upper[j] && step[j] > 0.0) || (q <= lower[j] && step[j] < 0.0);
            if outward {
                frozen[j] = true;
                step[j] = 0.0;
                changed = true;
            }
        }
        for w in 0..nb {
            if base_frozen[w] {
                continue;
            }
            base_step[w] = cols.base[w].dot(&y) * wm / ts;
            let outward = (command_now[w] >= lim[w] && base_step[w] > 0.0)
                || (command_now[w] <= -lim[w] && base_step[w] < 0.0);
            if outward {
                base_frozen[w] = true;
                base_step[w] = 0.0;
                changed = true;
            }
        }
        factor = Some(chol);
        if !changed && setup.saturate {
            let free = Step {
                joints: step,
                base: base_step,
            };
            changed = saturate_tightest(
                setup,
                cols,
                candidate,
                command_now,
                (&mut frozen, &mut base_frozen),
                (&mut step, &mut base_step),
                &mut error,
            );
            if changed && plain.is_none() {
                plain = Some(free);
            }
        }
        if !changed {
            break;
        }
    }
    if let (false, Some(chol)) = (damper.is_empty(), factor.as_ref()) {
        project_on_damper(
            setup,
            cols,
            chol,
            &frozen,
            &base_frozen,
            damper,
            &mut step,
            &mut base_step,
        );
    }
    let mut secondary = Step {
        joints: [0.0; N],
        base: [0.0; 3],
    };
    if let (true, Some(chol)) = (setup.posture.is_some() || setup.avoid.is_some(), factor) {
        // z − W·Jᵀ(J·W·Jᵀ + μ²I)⁻¹·J·z: the posture step the primary task does not see.
        let mut z = [0.0; N];
        let mut jz = SVector::<f64, R>::zeros();
        for j in 0..m {
            if !frozen[j] {
                if let Some((nominal, gain)) = setup.posture {
                    z[j] = gain * (nominal[j] - candidate.q[j]);
                }
                if let Some((lo, hi)) = &setup.avoid {
                    z[j] += limit_push(candidate.q[j], lo[j], hi[j]);
                }
                jz += cols.joints[j] * z[j];
            }
        }
        let y2 = chol.solve(&jz);
        for j in 0..m {
            if !frozen[j] {
                secondary.joints[j] = z[j] - cols.joints[j].dot(&y2);
            }
        }
        for ((out, col), &f) in secondary.base[..nb]
            .iter_mut()
            .zip(&cols.base[..nb])
            .zip(&base_frozen)
        {
            if !f {
                *out = -col.dot(&y2) * wm / ts;
            }
        }
    }
    // The posture step must not take a damped pair below its floor either: dropped if it
    // would.
    let total = |w: usize| (base_step[w] + secondary.base[w]) * ts;
    let total_base = [total(0), total(1), total(2)];
    let mut total_joints = step;
    for (t, s) in total_joints.iter_mut().zip(&secondary.joints) {
        *t += s;
    }
    if damper
        .iter()
        .any(|r| r.dot(m, &total_joints, &total_base) < r.floor)
    {
        secondary = Step {
            joints: [0.0; N],
            base: [0.0; 3],
        };
    }
    let primary = Step {
        joints: step,
        base: base_step,
    };
    Some((primary, secondary, plain))
}

/// How many times the free step is halved when the saturated one does not improve.
///
/// Why: saturation fixes variables on the bounds of a box only a·Ts² wide, so the step it
/// builds is not a descent direction of the error any more. Near a singularity (the elbow
/// stretched, its column almost zero) every variable ends on a bound, the stopping state of
/// that step is worse than standing still, and the tick returns Θ_k: the robot stood at rest
/// while the target ran away (the rectangle under 30 rad/s² limits, 0.8 m). The free step
/// J^T(J·J^T + μ²I)⁻¹e is a descent direction, so one of its scaled versions improves
/// wherever the error has a gradient.
pub const PLAIN_BACKOFFS: u32 = 4;

/// Saturation in the null space (the clamping loop of SNS, Flacco, De Luca and Khatib,
/// "Control of Redundant Robots Under Hard Joint Constraints", 2015, without its task
/// scaling): when the free step leaves the tick's box, the variable that leaves it first
/// (the smallest α of [`box_scale`]) is fixed at its bound, its motion is taken out of the
/// error, and the caller solves again for the other variables. Returns whether a variable
/// was fixed.
///
/// Why: with acceleration limits the box is only a·Ts² wide around where the joint coasts
/// to, and one joint braking towards a position limit has almost no room. Scaling the whole
/// step by that joint's α (what the box does otherwise) shrinks every joint's step with it:
/// the tip falls behind a moving target by more each tick while each tick still improves a
/// little (the error grew past 0.8 m with "improved" on every tick).
fn saturate_tightest<const R: usize, const N: usize>(
    setup: &StepSetup<'_, N>,
    cols: &TaskColumns<R, N>,
    candidate: &RobotState<N>,
    command_now: [f64; 3],
    (frozen, base_frozen): (&mut [bool; N], &mut [bool; 3]),
    (step, base_step): (&mut [f64; N], &mut [f64; 3]),
    error: &mut SVector<f64, R>,
) -> bool {
    let (lower, upper, lim, ts) = (setup.lower, setup.upper, setup.lim, setup.ts);
    // (α, joint or base entry, the step that lands on the bound)
    let mut tightest: Option<(f64, usize, bool, f64)> = None;
    let mut consider = |alpha: f64, index: usize, is_base: bool, fixed: f64| {
        if alpha < 1.0 && tightest.is_none_or(|(a, ..)| alpha < a) {
            tightest = Some((alpha, index, is_base, fixed));
        }
    };
    for j in 0..setup.m {
        if frozen[j] {
            continue;
        }
        let (q, d) = (candidate.q[j], step[j]);
        if d > 0.0 && q + d > upper[j] {
            consider((upper[j] - q) / d, j, false, (upper[j] - q).max(0.0));
        } else if d < 0.0 && q + d < lower[j] {
            consider((lower[j] - q) / d, j, false, (lower[j] - q).min(0.0));
        }
    }
    for w in 0..cols.nb {
        if base_frozen[w] {
            continue;
        }
        let (u, d) = (command_now[w], base_step[w]);
        if d > 0.0 && u + d > lim[w] {
            consider((lim[w] - u) / d, w, true, (lim[w] - u).max(0.0));
        } else if d < 0.0 && u + d < -lim[w] {
            consider((-lim[w] - u) / d, w, true, (-lim[w] - u).min(0.0));
        }
    }
    let Some((_, index, is_base, fixed)) = tightest else {
        return false;
    };
    if is_base {
        base_frozen[index] = true;
        base_step[index] = fixed;
        // The base columns move the tip per unit of ρ = command·Ts.
        *error -= cols.base[index] * (fixed * ts);
    } else {
        frozen[index] = true;
        step[index] = fixed;
        *error -= cols.joints[index] * fixed;
    }
    true
}

/// Share of a joint's range next to each limit in which the null space pushes it away.
const LIMIT_ZONE: f64 = 0.1;
/// The push at the limit itself, rad (or m) per tick per rad of zone entered.
const LIMIT_GAIN: f64 = 0.05;

/// The null-space step that moves a joint out of the zone next to its limits (a joint-limit
/// avoidance term, zero outside the zones). Why: under acceleration limits a joint that
/// reaches a position limit can leave it only as fast as the box lets it turn round, and a
/// joint that winds up onto its limit (joint 1 as the cart goes round the circle) holds
/// the tip there; the redundancy can keep it off the limit at no cost to the task.
fn limit_push(q: f64, lower: f64, upper: f64) -> f64 {
    let zone = LIMIT_ZONE * (upper - lower);
    if !zone.is_finite() || zone <= 0.0 {
        return 0.0;
    }
    let into_low = zone - (q - lower);
    let into_high = zone - (upper - q);
    if into_low > 0.0 {
        LIMIT_GAIN * into_low
    } else if into_high > 0.0 {
        -LIMIT_GAIN * into_high
    } else {
        0.0
    }
}

/// Under acceleration limits DLS scales each column by how far the point its error is
/// measured at moves per unit of step; for a moving target the scale leans this share of
/// the way from the following state's sensitivity, 1 + |u − u_f|/(a·Ts), towards the
/// stopping state's, 1 + |u|/(a·Ts) (0: the following state's own, 1: the stopping
/// state's; the measured sweep is in the module's source, `valued_columns`).
pub const STOPPING_SHARE: f64 = 0.25;

/// Scales the columns by how far the point the error is measured at moves per unit of step.
/// A joint at tick velocity u = (θ − θ_k)/Ts stops u·|u|/(2a) further on
/// ([`TrackingProblem::stopping_state`]), so its stopping point moves by 1 + |u|/(a·Ts) per
/// unit of step; its following point ([`TrackingProblem::following_state`], following
/// velocity u_f) by 1 + |u − u_f|/(a·Ts). For a moving target the base's columns scale the
/// same way with its fastest wheel's speed (or body entry's, or the carriage's) and the
/// wheel limit; for a still one they are left as they are (the base's stopping state is an
/// approximation, its fastest entry's time for every entry, and scaled by it DLS swung an
/// omnidirectional base 84 mm off a step target). Without the scale a step overshoots the
/// valued point by that factor, which with saturation ([`saturate_tightest`]) turns into
/// full-scale accelerations back and forth round a still target.
///
/// The scale is 1 + (s·|u| + (1 − s)·|u − u_f|)/(a·Ts) with s = [`STOPPING_SHARE`]: for a
/// still target (u_f = 0) the stopping state's, for a moving one a step a little shorter
/// than the following state's linearisation asks for. Why (default limits, the paper
/// paths, kinematic settled mean on circle / rectangle / rhodonea, and in MuJoCo): s = 0
/// overshoots the rectangle's corners (0.42 / 1.18 / 0.37 mm, up to 30 mm at a corner;
/// 48 mm in MuJoCo); s = 1 chatters (409 settled ticks with some joint's acceleration
/// flipping by 1.9·a_max or more on the circle; with the base columns left unscaled too, 733
/// and 956 on the rectangle and the rhodonea, and joint 2 at its torque limit 2.6 % of the
/// time in MuJoCo); s = 0.1 gives 1.0 mm on the rectangle in MuJoCo, s = 0.5 2.0 mm
/// kinematic; s = 0.25 gives 0.25 / 0.76 / 0.34 mm (MuJoCo 0.24 / 0.84 / 0.35 mm), no
/// flips. On a fixed arm (40 rad/s², the paper paths in a vertical plane) it costs
/// accuracy: 0.16 / 0.22 / 0.25 mm, where measured at the stopping state DLS stayed under
/// 0.1 mm.
fn valued_columns<const R: usize, const N: usize, O>(
    problem: &TrackingProblem<N, O>,
    current: &RobotState<N>,
    candidate: &RobotState<N>,
    command: &[f64; 3],
    following: Option<&([f64; N], [f64; 3])>,
    cols: &mut TaskColumns<R, N>,
) {
    let Some(limits) = problem.acceleration_limits() else {
        return;
    };
    let ts = problem.ts();
    let (joints, reference) = following.map_or(([0.0; N], [0.0; 3]), |f| *f);
    let scale = |own: f64, relative: f64, a: f64| {
        1.0 + (STOPPING_SHARE * own + (1.0 - STOPPING_SHARE) * relative) / (a * ts)
    };
    for (j, col) in cols
        .joints
        .iter_mut()
        .enumerate()
        .take(problem.robot().dof())
    {
        let a = limits.joint[j];
        if a < f64::INFINITY {
            let u = (candidate.q[j] - current.q[j]) / ts;
            *col *= scale(u.abs(), (u - joints[j]).abs(), a);
        }
    }
    let (base, nb) = (problem.robot().base(), cols.nb);
    if nb > 0 && limits.wheel < f64::INFINITY && following.is_some() {
        let relative: [f64; 3] = core::array::from_fn(|i| command[i] - reference[i]);
        let s = scale(
            peak_rate(base, command, nb),
            peak_rate(base, &relative, nb),
            limits.wheel,
        );
        for col in cols.base[..nb].iter_mut() {
            *col *= s;
        }
    }
}

/// The largest α ≤ 1 with `(q, u) + α·step` inside the tick's joint box and base command
/// limits.
fn box_scale<const N: usize>(
    setup: &StepSetup<'_, N>,
    base_q: &[f64; N],
    base_w: [f64; 3],
    step: &Step<N>,
) -> f64 {
    let (lower, upper, lim) = (setup.lower, setup.upper, setup.lim);
    let mut alpha: f64 = 1.0;
    for j in 0..setup.m {
        let (q, d) = (base_q[j], step.joints[j]);
        if d > 0.0 && q + d > upper[j] {
            alpha = alpha.min((upper[j] - q) / d);
        } else if d < 0.0 && q + d < lower[j] {
            alpha = alpha.min((lower[j] - q) / d);
        }
    }
    for ((w, dw), lim) in base_w.into_iter().zip(step.base).zip(lim) {
        if dw > 0.0 && w + dw > lim {
            alpha = alpha.min((lim - w) / dw);
        } else if dw < 0.0 && w + dw < -lim {
            alpha = alpha.min((-lim - w) / dw);
        }
    }
    alpha.max(0.0)
}

impl<const N: usize, O: Residual<N>> TrackingSolver<N, O> for Dls<N> {
    fn tick_from(
        &mut self,
        problem: &TrackingProblem<N, O>,
        current: &RobotState<N>,
        velocity: &Motion<N>,
        target: &Target,
    ) -> Result<TickOutcome<N>, CoreError> {
        let ctx = TickContext::begin(
            problem,
            current,
            velocity,
            target,
            &self.params.budget,
            self.clock,
        )?;
        let p = &self.params;
        let robot = problem.robot();
        let base_kind = robot.base();
        let ts = problem.ts();
        let m = robot.dof();
        let set = ctx.set();
        let lim = base_kind.command_limits();
        let objective = problem.objective_function();
        let position_only = objective.position_only();
        let base = 1.0 / (1.0 + objective.base_weight());
        let setup = StepSetup {
            params: p,
            m,
            ts,
            lim,
            lower: set.joint_lower(),
            upper: set.joint_upper(),
            base_metric: base * base,
            posture: objective.posture(),
            // Only with acceleration limits, where the box is narrow; without them the
            // whole-step scale is what the published DLS figures (paper preset included)
            // were measured with.
            saturate: set.has_acceleration_limits(),
            avoid: set
                .has_acceleration_limits()
                .then(|| (robot.arm().lower(), robot.arm().upper())),
        };

        // Θ_k at rest, or with acceleration limits the state nearest to it they allow.
        let (start, start_command) = ctx.start();
        let mut best = *start;
        let mut best_command = start_command;
        let accelerated = set.has_acceleration_limits();
        // Candidates are valued where they would come back to following the target, which
        // for a target at rest is where they would stop (`TickContext::following_state`).
        let valued = |state: &RobotState<N>| ctx.following_state(state);
        // The pose path's first Jacobian pass is at Θ_k: without acceleration limits the
        // start is Θ_k, and that pass scores it too.
        let mut first_pass = (!position_only && !accelerated).then(|| robot.pose_jacobian(current));
        let mut g_best = first_pass
            .as_ref()
            .and_then(|jac| objective.task_value_at(&jac.position, &jac.rotation, target))
            .unwrap_or_else(|| objective.task_value(robot, target, current, &valued(start)));
        let g_start = g_best;
        let mut evaluations = 1u32;

        let mut candidate = *start;
        // The base command of the candidate, entry by entry as `BaseCommand::values` orders it.
        let mut command = start_command.values().0;
        let mut iterations = 0;
        let mut cut = None;
        // The velocity damper's rows, rebuilt at each candidate (see the module docs).
        let damper_threshold = set
            .clearance_threshold()
            .filter(|_| p.influence_distance > 0.0);
        let mut rows = [DamperRow::EMPTY; DAMPER_PAIRS];
        while iterations < p.iterations {
            cut = ctx.budget_cut(evaluations, 2);
            if cut.is_some() {
                break;
            }
            let command_now = command;
            let n_rows = match damper_threshold {
                Some(threshold) => damper_rows(problem, p, threshold, &candidate, &mut rows),
                None => 0,
            };
            let damper = &rows[..n_rows];
            let step = if position_only {
                let mut cols = TaskColumns::<3, N> {
                    error: Vector3::zeros(),
                    joints: [Vector3::zeros(); N],
                    base: [Vector3::zeros(); 3],
                    nb: 0,
                    pad: 3,
                };
                let (tip, nb) = robot.jacobian(&candidate, &mut cols.joints, &mut cols.base);
                cols.nb = nb;
                // With acceleration limits, the error where the candidate is valued.
                let tip = if accelerated {
                    let following = ctx.following_velocity();
                    valued_columns(
                        problem,
                        current,
                        &candidate,
                        &command_now,
                        following,
                        &mut cols,
                    );
                    robot.forward(&valued(&candidate))
                } else {
                    tip
                };
                let mut e = target.position - tip;
                let len = e.norm();
                if len > p.max_error_step {
                    e *= p.max_error_step / len;
                }
                cols.error = e;
                dls_step(
                    &setup,
                    &cols,
                    &candidate,
                    command_now,
                    damped_factor3,
                    damper,
                )
            } else {
                let jac = first_pass
                    .take()
                    .unwrap_or_else(|| robot.pose_jacobian(&candidate));
                let task = objective.task_rows(&jac, target);
                let mut e = task.error;
                let len = e.fixed_rows::<3>(0).norm();
                if len > p.max_error_step {
                    e.fixed_rows_mut::<3>(0).scale_mut(p.max_error_step / len);
                }
                // The rotation rows carry w_r·angle; cap the angle, not the weighted length.
                let w = task.rotation_weight;
                let rot = e.fixed_rows::<3>(3).norm();
                if w > 0.0 && rot > w * p.max_rotation_step {
                    e.fixed_rows_mut::<3>(3)
                        .scale_mut(w * p.max_rotation_step / rot);
                }
                let column = |lin: &Vector3<f64>, ang: &Vector3<f64>| -> Vector6<f64> {
                    task.select * Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
                };
                let cols = TaskColumns::<6, N> {
                    error: e,
                    joints: core::array::from_fn(|j| {
                        if j < m {
                            column(&jac.joint_linear[j], &jac.joint_angular[j])
                        } else {
                            Vector6::zeros()
                        }
                    }),
                    base: core::array::from_fn(|w| {
                        if w < jac.base_columns {
                            column(&jac.base_linear[w], &jac.base_angular[w])
                        } else {
                            Vector6::zeros()
                        }
                    }),
                    nb: jac.base_columns,
                    pad: task.rows,
                };
                dls_step(
                    &setup,
                    &cols,
                    &candidate,
                    command_now,
                    damped_factor6,
                    damper,
                )
            };
            evaluations += 1;
            let Some((primary, secondary, plain)) = step else {
                break;
            };

            // The step is scaled as a whole to stay inside the tick's box and the wheel
            // limits: clipping entries one by one would turn it away from the descent
            // direction, and a far target then stalls. The posture step is scaled on its
            // own into what room is left, so it never shortens the primary step.
            let alpha = box_scale(&setup, &candidate.q, command_now, &primary);
            let from = candidate;
            let propose_step = |primary: &Step<N>, alpha: f64, scale: f64, null_space: bool| {
                let mut proposal = from;
                for (q, dq) in proposal.q[..m].iter_mut().zip(&primary.joints[..m]) {
                    *q += scale * alpha * dq;
                }
                let mut next: [f64; 3] =
                    core::array::from_fn(|w| command_now[w] + scale * alpha * primary.base[w]);
                if null_space && (setup.posture.is_some() || setup.avoid.is_some()) {
                    let beta = scale * box_scale(&setup, &proposal.q, next, &secondary);
                    for (q, dq) in proposal.q[..m].iter_mut().zip(&secondary.joints[..m]) {
                        *q += beta * dq;
                    }
                    for (u, du) in next.iter_mut().zip(secondary.base) {
                        *u += beta * du;
                    }
                }
                // Integrated with each entry clamped into its box, then projected with P_Ω.
                proposal.cart = base_kind.integrate(current.cart, next, ts).0;
                let projected = set.project(&mut proposal);
                (proposal, projected)
            };
            let propose = |scale: f64| propose_step(&primary, alpha, scale, true);
            let (mut proposal, mut projected) = propose(1.0);
            if set.has_clearance() && !set.admissible(&proposal) {
                let mut scale = 1.0;
                let mut found = false;
                for _ in 0..CLEARANCE_BACKOFFS {
                    scale *= 0.5;
                    (proposal, projected) = propose(scale);
                    if set.admissible(&proposal) {
                        found = true;
                        break;
                    }
                }
                if !found {
                    break;
                }
            }
            command = projected.values().0;
            candidate = proposal;
            let mut chosen = projected;
            let mut g = objective.task_value(robot, target, current, &valued(&candidate));
            evaluations += 1;
            iterations += 1;
            if let (true, Some(plain)) = (g >= g_best, plain) {
                let alpha = box_scale(&setup, &from.q, command_now, &plain);
                let mut scale = 1.0;
                for _ in 0..PLAIN_BACKOFFS {
                    // Each try costs one evaluation: the budget holds here too.
                    if let Some(reason) = ctx.budget_cut(evaluations, 1) {
                        cut = Some(reason);
                        break;
                    }
                    let (proposal, projected) = propose_step(&plain, alpha, scale, false);
                    scale *= 0.5;
                    if set.has_clearance() && !set.admissible(&proposal) {
                        continue;
                    }
                    let value = objective.task_value(robot, target, current, &valued(&proposal));
                    evaluations += 1;
                    if value < g {
                        (candidate, command, g) = (proposal, projected.values().0, value);
                        chosen = projected;
                        if value < g_best {
                            break;
                        }
                    }
                }
            }
            if g < g_best {
                g_best = g;
                best = candidate;
                best_command = chosen;
            }
        }
        let search = SearchStats {
            start_value: g_start,
            value: g_best,
            evaluations,
            iterations,
            cut,
        };
        // The primary task's value is what DLS keeps its best by, and what it reports.
        Ok(ctx.finish_valued(best, best_command, search, |s| {
            objective.task_value(robot, target, current, s)
        }))
    }

    fn reseed(&mut self, _seed: u64) {}

    fn name(&self) -> &'static str {
        "dls"
    }
}
