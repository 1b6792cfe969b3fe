//! P_Ω: the one projection every solver uses, onto the states reachable in one tick.
//!
//! Given the state Θ_k at the start of the tick and a proposal Θ:
//! 1. joints are clamped into their box: position limits, intersected with
//!    `θ_k ± v_max·Ts` when joint velocity limits are on;
//! 2. the base pose goes to the pose one tick reaches that the base kind maps the proposal to
//!    ([`Base::project`](mm_kinematics::Base::project)): a fixed base stays; a
//!    differential-drive cart takes the nearest body rates (v, ω) by least squares at the
//!    current heading, clamps each wheel into ±φ̇_max and integrates the arc exactly; an
//!    omnidirectional base clamps its body velocity into its limits and integrates exactly.
//!
//! So every returned state satisfies the joint limits, the base's limits and (for a cart) the
//! nonholonomic constraint by construction.
//!
//! With acceleration limits ([`crate::motion`]) the joint box is also cut to the velocities
//! within a_max·Ts of the previous ones (and the braking condition near a position limit),
//! and the base goes through [`Base::project_limited`](mm_kinematics::Base::project_limited)
//! around the previous command. A jerk limit cuts the joint box further, to the velocities
//! whose acceleration is within j·Ts of the previous tick's, where the hard and
//! acceleration limits allow it. The solvers then start the tick from
//! [`FeasibleSet::start`] instead of Θ_k.
//!
//! The clearance constraint ([`ClearanceConstraint`](crate::ClearanceConstraint)) is not a
//! projection: [`FeasibleSet::admissible`] tests a state against the tick's threshold
//! min(margin, clearance(Θ_k)), computed once in [`FeasibleSet::new`], and each solver
//! rejects or backs off from what fails it (see their module docs). The tick's start
//! ([`FeasibleSet::start`]) is never tested: Θ_k without acceleration limits is admissible,
//! and with them S, braking as hard as they allow, is all the robot can do; every solver
//! returns it at worst.

use mm_kinematics::collision::{clearance, clearance_at_least};
use mm_kinematics::{BaseCommand, CartPose, PoseRows, RobotState, Width};

use crate::motion::{braking_speed, jerk_velocity_range, joint_velocity_range, Motion};
use crate::objective::TipPosition;
use crate::problem::{peak_rate, TrackingProblem};

/// An OpEn-style projection: maps any proposal to a member of the set.
pub trait Constraint<const N: usize> {
    /// Replaces `state` by its projection and returns the base command that realises it.
    fn project(&self, state: &mut RobotState<N>) -> BaseCommand;
}

/// Ticks of braking the clearance rule tests besides the stopping state
/// ([`TrackingProblem::braking_state`]).
const BRAKING_TICKS: usize = 3;

/// The states reachable from Θ_k in one tick (see the module docs).
#[derive(Clone, Debug)]
pub struct FeasibleSet<'a, const N: usize, O = TipPosition> {
    problem: &'a TrackingProblem<N, O>,
    from: RobotState<N>,
    lower: [f64; N],
    upper: [f64; N],
    sin_psi: f64,
    cos_psi: f64,
    /// This tick's clearance threshold, when the problem has a clearance constraint.
    threshold: Option<f64>,
    /// The base command the tick starts from (acceleration limits only).
    previous: BaseCommand,
    /// α_max·Ts, or +∞ without acceleration limits.
    base_change: f64,
    /// Whether the problem has acceleration limits.
    accelerated: bool,
    /// See [`FeasibleSet::start`].
    start: RobotState<N>,
    start_command: BaseCommand,
    /// The joint velocities the tick starts from (acceleration limits only; see
    /// [`FeasibleSet::coast`]).
    previous_joints: [f64; N],
}

impl<'a, const N: usize, O> FeasibleSet<'a, N, O> {
    /// The set reachable from `from`, starting at rest. `from` should be within its joint
    /// limits ([`TrackingProblem::check_state`]); a joint beyond them by more than one tick's
    /// reach gets the one value of its velocity window nearest the limits, and a NaN entry
    /// the position limits.
    pub fn new(problem: &'a TrackingProblem<N, O>, from: &RobotState<N>) -> Self {
        Self::with_velocity(problem, from, &Motion::REST)
    }

    /// The set reachable from `from` moving at `velocity` (assumed checked with
    /// [`TrackingProblem::check_velocity`]); the velocity matters only with acceleration
    /// limits (see [`crate::motion`]).
    pub fn with_velocity(
        problem: &'a TrackingProblem<N, O>,
        from: &RobotState<N>,
        velocity: &Motion<N>,
    ) -> Self {
        let arm = problem.robot().arm();
        let ts = problem.ts();
        let mut lower = arm.lower();
        let mut upper = arm.upper();
        let accel = problem.acceleration_limits();
        let jerk = problem.jerk_limits();
        if let Some(limits) = accel {
            let dof = problem.robot().dof();
            for (j, joint) in arm.joints().iter().enumerate().take(dof) {
                let q = from.q[j];
                let v_max = if problem.joint_velocity_limits() {
                    joint.max_velocity
                } else {
                    f64::INFINITY
                };
                let a = limits.joint[j];
                let (u_lo, u_hi) = if a == f64::INFINITY {
                    (-v_max, v_max)
                } else {
                    let hard = (
                        (-v_max).max(-braking_speed(a, q - joint.lower, ts)),
                        v_max.min(braking_speed(a, joint.upper - q, ts)),
                    );
                    joint_velocity_range(hard, velocity.joint_velocities[j], a * ts)
                };
                // The jerk limit gives way first: it only cuts what the others leave, the
                // position limits included (which the braking condition implies, but which
                // bound a joint without acceleration limit only here).
                let (u_lo, u_hi) = match jerk {
                    Some(jerk) if jerk.joint[j] < f64::INFINITY => {
                        let within = ((joint.lower - q) / ts, (joint.upper - q) / ts);
                        let left = if within.0 <= u_hi && within.1 >= u_lo {
                            (u_lo.max(within.0), u_hi.min(within.1))
                        } else {
                            (u_lo, u_hi)
                        };
                        jerk_velocity_range(
                            left,
                            velocity.joint_velocities[j],
                            velocity.joint_accelerations[j],
                            jerk.joint[j],
                            ts,
                        )
                    }
                    _ => (u_lo, u_hi),
                };
                // Clamped into the position limits as they are (rounding of q + u·Ts).
                lower[j] = (q + u_lo * ts).clamp(joint.lower, joint.upper);
                upper[j] = (q + u_hi * ts).clamp(joint.lower, joint.upper);
            }
        } else if problem.joint_velocity_limits() {
            for ((lo, hi), (j, q)) in lower
                .iter_mut()
                .zip(upper.iter_mut())
                .zip(arm.joints().iter().zip(&from.q))
            {
                let reach = j.max_velocity * ts;
                *lo = lo.max(q - reach);
                *hi = hi.min(q + reach);
            }
        }
        // A start beyond its limits by more than one tick's reach (the solvers admit states
        // first, but this is public) leaves lower > upper, and a NaN start NaN bounds: the box
        // becomes the point of the velocity window nearest the limits, NaN bounds the limits.
        for (j, joint) in arm.joints().iter().enumerate() {
            let (lo, hi) = (&mut lower[j], &mut upper[j]);
            if lo.is_nan() {
                *lo = joint.lower;
            }
            if hi.is_nan() {
                *hi = joint.upper;
            }
            if *lo > *hi {
                let nearest = if from.q[j] > joint.upper { *lo } else { *hi };
                (*lo, *hi) = (nearest, nearest);
            }
        }
        let (sin_psi, cos_psi) = mm_kinematics::math::sin_cos(from.cart.psi);
        let mut set = Self {
            problem,
            from: *from,
            lower,
            upper,
            sin_psi,
            cos_psi,
            threshold: None,
            previous: velocity.base_command,
            base_change: accel.map_or(f64::INFINITY, |l| l.wheel * ts),
            accelerated: accel.is_some(),
            start: *from,
            start_command: problem.robot().base().rest(),
            previous_joints: velocity.joint_velocities,
        };
        if set.accelerated {
            let mut start = *from;
            set.start_command = match set.braking_values() {
                Some(values) => {
                    set.clamp_joints(&mut start);
                    let (pose, command) = problem.robot().base().integrate(from.cart, values, ts);
                    start.cart = pose;
                    command
                }
                None => set.project(&mut start),
            };
            set.start = start;
        }
        // `with_clearance` checked that the model fits the robot, so this cannot fail; were
        // it to, a NaN threshold admits no state (the solvers then return the start, which
        // they never test).
        //
        // With acceleration limits the threshold is not lowered to what braking from S keeps.
        // It once was, so that S passed the test; but braking from S is tested at other
        // instants than braking from the state before it, so the threshold slipped a little
        // below the margin each tick and the next state could take it lower still. PSO ran
        // 28 mm into a 50 mm margin that way (kinematic, the pillar scenario with the chassis
        // in the model) and touched the pillar in MuJoCo. S needs no test: braking as hard as
        // the limits allow is all the robot can do, and every solver returns it at worst.
        let threshold = problem.clearance().map(|c| {
            let poses = problem.robot().link_poses(from);
            clearance(c.model(), &poses, c.obstacles().as_slice())
                .map_or(f64::NAN, |now| c.margin().min(now.distance))
        });
        set.threshold = threshold;
        set
    }

    /// The base command of the start S under acceleration limits: the previous one slowed
    /// as a whole, its fastest wheel (or body entry, or carriage) by the tick's change, the
    /// others in proportion; `None` for a base at rest or without a base.
    ///
    /// Why not the projection of Θ_k: for a cart that clamps each wheel towards zero on its
    /// own, so a turning cart's slower wheel stops first and the cart pivots round it, off
    /// the path the stopping state and the braking states of the clearance rule assume
    /// (every wheel slowed at one rate, keeping the curvature). Braking from a state the
    /// rule had admitted then ran the cart 40 mm into the margin (PSO, the pillar, default
    /// limits). For an omnidirectional base or a rail the projection is this already.
    fn braking_values(&self) -> Option<[f64; 3]> {
        let base = self.problem.robot().base();
        let (values, n) = self.previous.values();
        if n == 0 || n != base.columns() {
            return None;
        }
        let peak = peak_rate(base, &values, n);
        let keep = if peak > self.base_change {
            1.0 - self.base_change / peak
        } else {
            0.0
        };
        Some(values.map(|v| v * keep))
    }

    /// The joint part of [`project`](Constraint::project): each joint into this tick's box.
    #[inline]
    fn clamp_joints(&self, state: &mut RobotState<N>) {
        let dof = self.problem.robot().dof();
        for ((q, lo), hi) in state.q[..dof]
            .iter_mut()
            .zip(&self.lower[..dof])
            .zip(&self.upper[..dof])
        {
            // The bounds are ordered and not NaN (see `with_velocity`); the clamp that cannot
            // panic keeps it so whatever a future change does to them.
            *q = mm_kinematics::math::clamp_unordered(*q, *lo, *hi);
        }
    }

    /// Whether the problem has acceleration limits.
    #[inline]
    pub fn has_acceleration_limits(&self) -> bool {
        self.accelerated
    }

    /// The state each solver starts the tick from, and the base command that reaches it:
    /// Θ_k at rest without acceleration limits; with them S = P_Ω(Θ_k), the state nearest to
    /// standing still (Θ_k when the robot may stop within the tick), its base slowed keeping
    /// its curvature. It is not tested against the clearance threshold: without acceleration
    /// limits it is Θ_k, which keeps it; with them braking hardest is all the robot can do.
    pub fn start(&self) -> (&RobotState<N>, BaseCommand) {
        (&self.start, self.start_command)
    }

    /// With acceleration limits, the state the tick's starting velocity reaches (Θ_k moved
    /// on at the previous command for one tick, projected), and its base command: where a
    /// robot tracking smoothly will be next, so a search seeded there starts next to the
    /// answer instead of at the braking state [`start`](Self::start). Without acceleration
    /// limits it is the start, Θ_k at rest. It may not be admissible (see
    /// [`admissible`](Self::admissible)). Computed when asked for (one projection).
    pub fn coast(&self) -> (RobotState<N>, BaseCommand) {
        if !self.accelerated {
            return (self.start, self.start_command);
        }
        let ts = self.problem.ts();
        let mut coast = self.from;
        let dof = self.problem.robot().dof();
        for (q, u) in coast.q.iter_mut().zip(&self.previous_joints).take(dof) {
            *q += u * ts;
        }
        let (values, _) = self.previous.values();
        coast.cart = self
            .problem
            .robot()
            .base()
            .integrate(self.from.cart, values, ts)
            .0;
        let command = self.project(&mut coast);
        (coast, command)
    }

    /// Whether the problem has a clearance constraint.
    #[inline]
    pub fn has_clearance(&self) -> bool {
        self.threshold.is_some()
    }

    /// This tick's clearance threshold min(margin, clearance(Θ_k)), metres; `None` without
    /// a clearance constraint.
    pub fn clearance_threshold(&self) -> Option<f64> {
        self.threshold
    }

    /// Whether `state` keeps the tick's clearance threshold (always true without a clearance
    /// constraint), and with acceleration limits so does the state braking hardest from it
    /// ends at ([`TrackingProblem::stopping_state`]). Only the clearance is tested: P_Ω takes
    /// care of the rest.
    ///
    /// Why the stopping state: under acceleration limits a robot that reaches the threshold
    /// at speed cannot stop there, and a rule that tests the next state alone let it run
    /// 0.12 m into a table (TIAGo, DLS at 40 rad/s²). A state whose stopping state is clear
    /// keeps a way to stop clear: braking from it ends at the same place.
    #[inline]
    pub fn admissible(&self, state: &RobotState<N>) -> bool {
        let (Some(threshold), Some(c)) = (self.threshold, self.problem.clearance()) else {
            return true;
        };
        let clear = |state: &RobotState<N>| {
            let poses = self.problem.robot().link_poses(state);
            clearance_at_least(c.model(), &poses, c.obstacles().as_slice(), threshold)
                .unwrap_or(false)
        };
        if !clear(state) {
            return false;
        }
        if !self.accelerated {
            return true;
        }
        let stop = self.problem.stopping_state(&self.from, state);
        if stop == *state {
            return true;
        }
        clear(&stop)
            && self
                .braking_checks(state)
                .all(|on_the_way| clear(&on_the_way))
    }

    /// The states on the way from `state` to its stopping state that the clearance rule
    /// tests: the next [`BRAKING_TICKS`] ticks of braking (what the ticks after this one start
    /// from if they can do no better) and a quarter, half and three quarters of the way
    /// through the braking time.
    fn braking_checks<'s>(
        &'s self,
        state: &'s RobotState<N>,
    ) -> impl Iterator<Item = RobotState<N>> + 's {
        let ts = self.problem.ts();
        let half = 0.5 * self.problem.braking_time(&self.from, state);
        // A state that stops at once (half = 0) has no way to test.
        let fractions: &[f64] = if half > 0.0 { &[0.5, 1.0, 1.5] } else { &[] };
        (1..=BRAKING_TICKS)
            .map(move |k| k as f64 * ts)
            .filter(move |tau| *tau < 2.0 * half)
            .chain(fractions.iter().map(move |f| f * half))
            .map(move |tau| self.problem.braking_state(&self.from, state, tau))
    }

    /// The state Θ_k the tick starts from.
    pub fn origin(&self) -> &RobotState<N> {
        &self.from
    }

    /// Lower joint bounds of this tick (position and, if on, velocity limits).
    pub fn joint_lower(&self) -> &[f64; N] {
        &self.lower
    }

    /// Upper joint bounds of this tick.
    pub fn joint_upper(&self) -> &[f64; N] {
        &self.upper
    }

    /// Largest |Δx|, |Δy| (m) and |Δψ| (rad) of the base in one tick: a box that contains
    /// every reachable base pose (PSO searches in it; zero for a fixed base).
    pub fn base_reach(&self) -> [f64; 3] {
        self.problem.robot().base().reach(self.problem.ts())
    }

    /// A box around `centre` holding every base pose of the set: (Θ_k's base pose,
    /// [`base_reach`](Self::base_reach)) without acceleration limits; with them, the pose the
    /// previous command reaches and [`Base::reach_of_change`](mm_kinematics::Base::reach_of_change)
    /// (what PSO searches).
    pub fn base_box(&self) -> (CartPose, [f64; 3]) {
        if !self.accelerated {
            return (self.from.cart, self.base_reach());
        }
        let base = self.problem.robot().base();
        let ts = self.problem.ts();
        let (values, _) = self.previous.values();
        let coast = base.integrate(self.from.cart, values, ts).0;
        let (centre, _) = base.project_limited(
            self.from.cart,
            (self.sin_psi, self.cos_psi),
            coast,
            ts,
            self.previous,
            self.base_change,
        );
        (centre, base.reach_of_change(ts, self.base_change))
    }

    /// P_Ω(Θ): the projection of `proposal`, with the base command that realises it.
    #[inline]
    pub fn project_onto_feasible(&self, proposal: &RobotState<N>) -> (RobotState<N>, BaseCommand) {
        let mut out = *proposal;
        let command = self.project(&mut out);
        (out, command)
    }

    /// P_Ω of many proposals held entry by entry (structure of arrays): `cart[0][p]`,
    /// `cart[1][p]`, `cart[2][p]` are x, y, ψ of proposal p and `q[j][p]` its joint j. The
    /// first n = min(S, `commands.len()`) proposals are projected in place and `commands[p]`
    /// receives the command of each: equal to [`project`](Constraint::project) on each, bit
    /// for bit. The joint box runs across the proposals, the base through
    /// [`Base::project_batch`](mm_kinematics::Base::project_batch) (a cart's arcs in vector
    /// registers), or with acceleration limits through
    /// [`Base::project_limited`](mm_kinematics::Base::project_limited), one at a time.
    pub fn project_rows<const S: usize>(
        &self,
        cart: &mut [[f64; S]; 3],
        q: &mut [[f64; S]; N],
        commands: &mut [BaseCommand],
    ) {
        let n = commands.len().min(S);
        let dof = self.problem.robot().dof();
        Width::vectorize_widest(ClampRows {
            rows: &mut q[..dof],
            lower: &self.lower,
            upper: &self.upper,
            n,
        });
        let [x, y, psi] = cart;
        let base = self.problem.robot().base();
        if self.accelerated {
            // The limited projection has no batched form: one proposal at a time, exactly
            // as `project` does it.
            for p in 0..n {
                let proposal = CartPose {
                    x: x[p],
                    y: y[p],
                    psi: psi[p],
                };
                let (pose, command) = base.project_limited(
                    self.from.cart,
                    (self.sin_psi, self.cos_psi),
                    proposal,
                    self.problem.ts(),
                    self.previous,
                    self.base_change,
                );
                (x[p], y[p], psi[p]) = (pose.x, pose.y, pose.psi);
                commands[p] = command;
            }
            return;
        }
        base.project_batch(
            self.from.cart,
            (self.sin_psi, self.cos_psi),
            self.problem.ts(),
            PoseRows {
                x: &mut x[..n],
                y: &mut y[..n],
                psi: &mut psi[..n],
            },
            &mut commands[..n],
        );
    }

    /// Whether `state` is in the set, to a tolerance `tol` (used by tests and debug checks):
    /// joints within the tick's box, and a base pose the base can reach in one tick.
    pub fn contains(&self, state: &RobotState<N>, tol: f64) -> bool {
        let dof = self.problem.robot().dof();
        let joints_ok = (0..dof)
            .all(|i| state.q[i] >= self.lower[i] - tol && state.q[i] <= self.upper[i] + tol);
        joints_ok
            && self.problem.robot().base().can_reach(
                self.from.cart,
                state.cart,
                self.problem.ts(),
                tol,
            )
    }
}

impl<const N: usize, O> Constraint<N> for FeasibleSet<'_, N, O> {
    #[inline]
    fn project(&self, state: &mut RobotState<N>) -> BaseCommand {
        self.clamp_joints(state);
        let base = self.problem.robot().base();
        let (pose, command) = if self.accelerated {
            base.project_limited(
                self.from.cart,
                (self.sin_psi, self.cos_psi),
                state.cart,
                self.problem.ts(),
                self.previous,
                self.base_change,
            )
        } else {
            base.project(
                self.from.cart,
                (self.sin_psi, self.cos_psi),
                state.cart,
                self.problem.ts(),
            )
        };
        state.cart = pose;
        command
    }
}

/// The joint box across the first `n` proposals of each row, compiled for the widest width
/// (plain code the compiler vectorises there; the same bits at every width).
struct ClampRows<'a, const S: usize> {
    rows: &'a mut [[f64; S]],
    lower: &'a [f64],
    upper: &'a [f64],
    n: usize,
}

impl<const S: usize> pulp::WithSimd for ClampRows<'_, S> {
    type Output = ();

    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _simd: V) {
        for ((row, &lo), &hi) in self.rows.iter_mut().zip(self.lower).zip(self.upper) {
            for v in &mut row[..self.n] {
                // `v.clamp(lo, hi)` (lo ≤ hi), branch-free.
                let w = if *v < lo { lo } else { *v };
                *v = if w > hi { hi } else { w };
            }
        }
    }
}
