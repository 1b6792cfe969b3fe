//! `Controller`: one tick at a time, from Python, over the same `SolverConfig` as `track`,
//! so that a Python loop of `step` and `track` give the same numbers bit for bit; and the one
//! admission rule for a measured state that every entry point applies.

use std::time::Instant;

use baornn_core::{Motion, StallDetector, Target};
use mm_kinematics::{Obstacle, RobotState};
use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{array1, read_any_vector, read_vector};
use crate::convert::{flat_state, read_rotation};
use crate::robot::{PyMobileManipulator, CAPACITY};
use crate::solver::{
    core_error, extract_seed, motion_values, read_motion, Problem, Solver, SolverConfig,
};
use crate::step_result::PyStepResult;

type State = RobotState<CAPACITY>;

/// A tracking controller: the robot, the tick period, a solver and the current state.
///
/// `solver` is "baornn" (the paper's method, the default), "pso" (its reference) or "dls"
/// (damped least squares, a Jacobian baseline that draws no random numbers), or a settings
/// object `baornn.Baornn(...)`, `baornn.Pso(...)`, `baornn.Dls(...)` whose fields count as
/// the keywords below (`baornn.settings`). `preset="paper"`
/// selects the paper's constraint set (joint position limits, wheel-speed limits and the
/// nonholonomic constraint, but no joint velocity limits); without it the model's joint
/// velocity limits are enforced too. `iterations` is BAORNN's and DLS's iterations per tick
/// (default 1) or PSO's iteration cap per tick (default 200·(m + 3), MATLAB's). Other solver
/// parameters are keyword arguments named as in the Rust structs: BAORNN `kappa`, `c2`,
/// `step_rule` ("sqrt" or "linear"), `iteration_scaling` ("inverse_sqrt", "inverse", "none"),
/// `max_evaluations`; PSO `swarm_size`, `max_iterations`, `inertia_min`, `inertia_max`,
/// `self_weight`, `social_weight`, `min_neighbors_fraction`, `stall_iterations`,
/// `function_tolerance`; DLS `damping`, `min_damping`, `singular_threshold`,
/// `max_error_step`, `max_rotation_step` and, with obstacles, its velocity damper's
/// `influence_distance` (m, 0 turns it off) and `damper_gain` (m/s); all `joint_velocity_limits` (bool, overrides the preset) and
/// `max_duration` (seconds per tick; a time budget makes runs machine-dependent, no longer
/// reproducible bit for bit). `state` is the initial state (default `robot.home()`).
///
/// Measured states (`state=` here, in `step` and in `reset`, and in `track`) pass one
/// admission rule: a joint up to `state_tolerance` (rad or m, default `STATE_TOLERANCE` =
/// 1e-6) past a limit is clamped onto it, the heading psi is wrapped to (-pi, pi]; a joint
/// further out raises `ValueError` naming the joint, its value, the limit and the tolerance.
///
/// The objective: `task` is "position" (default: g = ‖x_r − F(Θ)‖, the paper's, bit for
/// bit), "pose" (plus `rotation_weight`·angle of R_targetᵀR, metres per radian, default 0.5)
/// or "axis" (the tool `axis`, default the tip's z, aligned with R_target·axis, free about
/// it); `posture` (m nominal joints) with `posture_weight` (m/rad; DLS uses it as the gain
/// of a null-space task) and `base_weight` (a weight on base motion against arm motion)
/// add to it as g = √(e_p² + (w_r e_r)² + (w_q e_q)² + (w_b e_b)²). The pose and axis tasks
/// need a target rotation: `step(target, rotation=R)` or a trajectory `with_rotation`.
///
/// Obstacles (with the robot's own collision model, `robot.collision_shapes`, of at most 32
/// shapes; links with mesh-only geometry in the file and no shape are an error naming them,
/// unless `skip_links_without_shapes=True`; `robot.with_chain_capsules(radius)` gives them
/// capsules): `obstacles` (a list of at most 16
/// `Sphere`, `Capsule`, `Box`, `Cylinder`, `HalfSpace`) with `clearance` (margin, metres, default 0)
/// make the clearance a hard constraint of every solver: no returned state comes closer than
/// the margin, or than the current state when it is already closer. The caller moves the
/// obstacles between ticks with `set_obstacles` or `step(..., obstacles=)`; each
/// `StepResult.clearance` is measured against that tick's obstacles.
///
/// Acceleration limits: `joint_acceleration` (rad/s², one value or one per joint) and
/// `wheel_acceleration` (rad/s², each wheel of a cart or of a mecanum base; the body
/// velocity entries of an omnidirectional base without wheels) bound the change of each
/// command per tick around the velocity the tick starts from: the last command, or
/// `step(..., velocity=measured)`. Defaults: the built-in iiwa14's joints at what their drives
/// can give (`mm_kinematics::IIWA14_MAX_ACCELERATION`, capped at 40), 40 rad/s² on other
/// robots' joints, 20 on wheel speeds, 2 on a body velocity; `inf` for none; none with
/// `preset="paper"`. `initial_velocity` (base command then joint velocities,
/// or the joint velocities alone) is the velocity of the first tick; default at rest.
/// `joint_jerk` (rad/s³, one value or one per joint; needs `joint_acceleration`) bounds the
/// change of each joint's acceleration per tick to `joint_jerk`·ts around the last tick's
/// accelerations (`Controller.acceleration`), giving way where the position, velocity and
/// braking limits leave no room for it.
#[pyclass(name = "Controller", module = "baornn")]
pub struct PyController {
    robot: Py<PyMobileManipulator>,
    config: SolverConfig,
    problem: Problem,
    solver: Solver,
    initial: State,
    state: State,
    /// The velocity the next tick starts from: the last tick's commands and accelerations
    /// (at rest at first).
    velocity: Motion<CAPACITY>,
    ticks: u64,
    stall: StallDetector,
    /// The last tick's target position: the next target's velocity is estimated from it
    /// (`Target::velocity`, which PSO uses under acceleration limits).
    last_target: Option<Vector3<f64>>,
}

impl PyController {
    fn dof(&self) -> usize {
        self.problem.robot().dof()
    }

    /// One tick toward `target` from `from`; changes nothing on error.
    fn tick(
        &mut self,
        py: Python<'_>,
        target: &Target,
        from: State,
        velocity: Motion<CAPACITY>,
    ) -> PyResult<PyStepResult> {
        let out = self
            .solver
            .as_dyn()
            .tick_from(&self.problem, &from, &velocity, target)
            .map_err(|e| core_error("target", e))?;
        self.state = out.state;
        self.velocity = Motion::new(out.joint_velocities_end, out.base_command)
            .with_joint_accelerations(out.joint_accelerations);
        self.last_target = Some(target.position);
        self.ticks += 1;
        let tip = self.problem.robot().forward(&out.state);
        let stall = self.stall.update(
            &self.problem,
            &tip,
            &target.position,
            &from,
            &out.state,
            out.status.limits.base_saturation,
        );
        Ok(PyStepResult {
            state: out.state,
            dof: self.dof(),
            tip,
            outcome: out,
            from,
            ts: self.problem.ts(),
            robot: self.robot.clone_ref(py),
            stall,
            objective: out.objective,
            position_error: self.problem.position_error(&target.position, &out.state),
            evaluations: out.evaluations,
            iterations: out.iterations,
            command: out.base_command,
            joint_velocities: out.joint_velocities,
            tick_status: out.status,
            clearance: out.clearance,
        })
    }

    /// Makes `obstacles` the controller's obstacles (checked first: on error nothing
    /// changes): moved in place when the problem has a clearance constraint and the margin
    /// stays; otherwise (no constraint yet, or a new `margin`) the problem is rebuilt with
    /// one, its margin `margin`, else the configured one (`clearance=`, default 0).
    fn replace_obstacles(&mut self, obstacles: Vec<Obstacle>, margin: Option<f64>) -> PyResult<()> {
        let set = crate::obstacles::obstacle_set(&obstacles, "obstacles")?;
        if let (Some(c), None) = (self.problem.clearance_mut(), margin) {
            *c.obstacles_mut() = set;
            self.config.obstacles = Some(obstacles);
            return Ok(());
        }
        let mut config = self.config.clone();
        config.obstacles = Some(obstacles);
        config.clearance = margin.or(config.clearance);
        self.problem = config.problem(self.robot.get())?;
        self.config = config;
        Ok(())
    }
}

/// `acceleration=` of `step`: m finite joint accelerations.
fn read_accelerations(dof: usize, obj: &Bound<'_, PyAny>) -> PyResult<[f64; CAPACITY]> {
    let values = read_any_vector(obj, "acceleration")?;
    if values.len() != dof {
        return Err(crate::args::value_error(
            "acceleration",
            format!("expected {dof} joint accelerations, got {}", values.len()),
        ));
    }
    if let Some(a) = values.iter().find(|a| !a.is_finite()) {
        return Err(crate::args::value_error(
            "acceleration",
            format!("must be finite, got {a}"),
        ));
    }
    let mut out = [0.0; CAPACITY];
    out[..dof].copy_from_slice(&values);
    Ok(out)
}

/// The one admission rule for a measured state, at every entry point (`Controller(state=)`,
/// `step(state=)`, `reset(state=)`, `track(state=)`, `track_many(state=)`): m + 3 finite
/// values, joints past a limit by at most the problem's `state_tolerance` clamped onto it,
/// the heading wrapped to (−π, π] (`TrackingProblem::admit_state`); a joint further out is a
/// `ValueError` naming it, its value, the limit and the tolerance.
pub(crate) fn admit_measured(
    robot: &PyMobileManipulator,
    problem: &Problem,
    obj: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<State> {
    let s = robot.read_state(obj, name)?;
    problem.admit_state(&s).map_err(|e| match e {
        baornn_core::CoreError::Model(m) => robot.model_error(name, &m),
        other => core_error(name, other),
    })
}

/// The initial state of a controller or run: `robot.home()` without `state`, else the
/// measured `state` admitted ([`admit_measured`]).
pub(crate) fn initial_state(
    robot: &PyMobileManipulator,
    problem: &Problem,
    state: Option<&Bound<'_, PyAny>>,
) -> PyResult<State> {
    match state.filter(|s| !s.is_none()) {
        None => Ok(robot.inner.home()),
        Some(s) => admit_measured(robot, problem, s, "state"),
    }
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (robot, solver=None, ts=0.01, seed=None, iterations=None, preset=None, state=None, state_tolerance=1e-6, **params))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        robot: &Bound<'_, PyMobileManipulator>,
        solver: Option<&Bound<'_, PyAny>>,
        ts: f64,
        seed: Option<&Bound<'_, PyAny>>,
        iterations: Option<&Bound<'_, PyAny>>,
        preset: Option<&str>,
        state: Option<&Bound<'_, PyAny>>,
        state_tolerance: f64,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let zero = 0u64.into_pyobject(py)?.into_any();
        let seed = seed.unwrap_or(&zero);
        let r = robot.get();
        let config = SolverConfig::from_solver_args(solver, ts, seed, iterations, preset, params)?
            .with_state_tolerance(state_tolerance)?
            .with_default_limits(r);
        let problem = config.problem(r)?;
        let initial = initial_state(r, &problem, state)?;
        let velocity = config.initial_velocity(&r.inner)?;
        let stall = StallDetector::new(config.stall).map_err(|e| core_error("params", e))?;
        Ok(Self {
            robot: robot.clone().unbind(),
            solver: config.solver()?,
            config,
            problem,
            initial,
            state: initial,
            velocity,
            ticks: 0,
            stall,
            last_target: None,
        })
    }

    /// One control tick toward `target` (3,), with an optional target `rotation` (3, 3)
    /// (needed by the "pose" and "axis" tasks): picks the next state, makes it the current
    /// one and returns a `StepResult`. With `state=` (the measured state, m + 3) the tick
    /// starts from it instead of the last result, and the random stream simply continues
    /// (a closed loop). With `velocity=` (the measured velocity: base command then joint
    /// velocities, k + m, or the m joint velocities with the base at rest) the acceleration
    /// limits refer to it instead of the last command. With `acceleration=` (m joint
    /// accelerations, rad/s²) a jerk limit (`joint_jerk=`) refers to it instead of the last
    /// tick's accelerations, which it keeps otherwise, `velocity=` given or not: a measured
    /// velocity seldom comes with its acceleration, and zero in its place would hold every
    /// tick's acceleration within `joint_jerk`·ts of zero. On bad input nothing changes.
    ///
    /// `obstacles` (a list of shapes, as `set_obstacles` takes) replaces the obstacles from
    /// this tick on, before it is solved: the caller moves them between ticks this way.
    ///
    /// `target_velocity=` (3,, m/s) is how fast the target moves; without it the controller
    /// estimates it from the last tick's target (zero at first and after `reset`). PSO uses
    /// it under acceleration limits, to value candidates where they would come back to
    /// following the target rather than where they would stop.
    #[pyo3(signature = (target, rotation=None, state=None, obstacles=None, velocity=None, acceleration=None, target_velocity=None))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        target: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
        state: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
        target_velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyStepResult> {
        let mut t = [0.0; 3];
        read_vector(target, "target", &mut t)?;
        let target_velocity = match target_velocity.filter(|v| !v.is_none()) {
            Some(v) => {
                let mut tv = [0.0; 3];
                read_vector(v, "target_velocity", &mut tv)?;
                Vector3::from(tv)
            }
            // Estimated from the last target, as the Rust `track` does (zero at first).
            None => self.last_target.map_or(Vector3::zeros(), |last| {
                (Vector3::from(t) - last) / self.problem.ts()
            }),
        };
        let rotation = match rotation.filter(|r| !r.is_none()) {
            Some(r) => Some(read_rotation(r, "rotation")?),
            None => None,
        };
        let from = match state.filter(|s| !s.is_none()) {
            Some(s) => admit_measured(self.robot.get(), &self.problem, s, "state")?,
            None => self.state,
        };
        let mut velocity = match velocity.filter(|v| !v.is_none()) {
            Some(v) => {
                let values = read_any_vector(v, "velocity")?;
                read_motion(self.problem.robot(), &values, "velocity")?
                    .with_joint_accelerations(self.velocity.joint_accelerations)
            }
            None => self.velocity,
        };
        if let Some(a) = acceleration.filter(|a| !a.is_none()) {
            velocity.joint_accelerations = read_accelerations(self.dof(), a)?;
        }
        let goal = Target {
            position: Vector3::from(t),
            rotation,
            velocity: target_velocity,
        };
        let Some(obstacles) = obstacles.filter(|o| !o.is_none()) else {
            return self.tick(py, &goal, from, velocity);
        };
        let obstacles = crate::obstacles::read_obstacles(obstacles, "obstacles")?;
        let saved = (self.problem.clone(), self.config.obstacles.clone());
        self.replace_obstacles(obstacles, None)?;
        self.tick(py, &goal, from, velocity).inspect_err(|_| {
            // A failed step changes nothing, the obstacles included.
            (self.problem, self.config.obstacles) = saved;
        })
    }

    /// Replaces the obstacles (a list of at most 16 `Sphere`, `Capsule`, `Box`, `Cylinder`,
    /// `HalfSpace`; the robot's own collision model) for the ticks to come, in place. `clearance` sets a new
    /// margin (metres); without it the margin stays (`clearance=`, default 0). A controller
    /// built without `obstacles=` gains the clearance constraint here. Checked before
    /// anything changes: bad input raises and leaves the old obstacles and margin.
    #[pyo3(signature = (obstacles, clearance=None))]
    fn set_obstacles(
        &mut self,
        obstacles: &Bound<'_, PyAny>,
        clearance: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let obstacles = crate::obstacles::read_obstacles(obstacles, "obstacles")?;
        let margin = clearance
            .filter(|c| !c.is_none())
            .map(|c| crate::solver::read_margin(c, "clearance"))
            .transpose()?;
        self.replace_obstacles(obstacles, margin)
    }

    /// The obstacles the next tick keeps clear of (a list of shapes), or None without a
    /// clearance constraint.
    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Option<Vec<Bound<'py, PyAny>>>> {
        self.problem
            .clearance()
            .map(|c| {
                c.obstacles()
                    .iter()
                    .map(|o| crate::obstacles::obstacle_object(py, o))
                    .collect()
            })
            .transpose()
    }

    /// Back to the initial state, at rest. Without arguments the random stream restarts from the
    /// configured seed, so that the same targets give the same run again. A `state` given
    /// here becomes the initial state from now on and does not reseed unless `seed` is
    /// given; a `seed` reseeds the random stream (and becomes the configured seed).
    #[pyo3(signature = (state=None, seed=None))]
    fn reset(
        &mut self,
        state: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let robot = self.robot.get();
        let new = initial_state(robot, &self.problem, state)?;
        let seed = seed
            .filter(|s| !s.is_none())
            .map(extract_seed)
            .transpose()?;
        let state_given = state.is_some_and(|s| !s.is_none());
        if state_given {
            self.initial = new;
        }
        self.state = self.initial;
        self.velocity = Motion::REST;
        self.last_target = None;
        self.stall.reset();
        match (seed, state_given) {
            (Some(s), _) => {
                self.config.seed = s;
                self.solver.as_dyn().reseed(s);
            }
            (None, false) => self.solver.as_dyn().reseed(self.config.seed),
            (None, true) => {}
        }
        self.ticks = 0;
        Ok(())
    }

    /// The current state [x, y, psi, q1..qm] (m + 3,).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let (buf, n) = flat_state(&self.state, self.dof());
        array1(py, &buf[..n])
    }

    /// The velocity the next tick starts from (k + m,): the base command (wheel speeds of a
    /// cart, body velocity of an omnidirectional base, nothing for a fixed base) then the
    /// joint velocities; the last tick's commands, or the initial velocity (zeros: at rest).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &motion_values(self.problem.robot(), &self.velocity))
    }

    /// The joint accelerations (m,) the next tick's jerk limit refers to: the last tick's
    /// (`StepResult.joint_accelerations`), zeros at first and after `reset`.
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.velocity.joint_accelerations[..self.dof()])
    }

    /// Tip position of the current state (3,).
    #[getter]
    fn tip<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let p = self.problem.robot().forward(&self.state);
        array1(py, &[p.x, p.y, p.z])
    }

    /// Ticks run since construction or the last `reset`.
    #[getter]
    fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The robot.
    #[getter]
    fn robot(&self, py: Python<'_>) -> Py<PyMobileManipulator> {
        self.robot.clone_ref(py)
    }

    /// "baornn", "pso" or "dls".
    #[getter]
    fn solver(&self) -> &'static str {
        self.config.kind.name()
    }

    /// Tick period, seconds.
    #[getter]
    fn ts(&self) -> f64 {
        self.config.ts
    }

    /// The seed of the random stream.
    #[getter]
    fn seed(&self) -> u64 {
        self.config.seed
    }

    /// The effective solver parameters and constraint set, with the task keywords and the
    /// obstacles as they are now (see `Run.params`).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.config.to_dict(py, self.dof())
    }

    /// Benchmark hook: runs `n` steps toward the fixed `target` in Rust (as `step` would,
    /// the state advancing) and returns the seconds they took.
    fn _timed_steps(&mut self, target: &Bound<'_, PyAny>, n: u32) -> PyResult<f64> {
        let mut t = [0.0; 3];
        read_vector(target, "target", &mut t)?;
        let target = Target::from(Vector3::from(t));
        let start = Instant::now();
        for _ in 0..n {
            let out = self
                .solver
                .as_dyn()
                .tick(&self.problem, &self.state, std::hint::black_box(&target))
                .map_err(|e| core_error("target", e))?;
            self.state = std::hint::black_box(out.state);
            self.ticks += 1;
        }
        Ok(start.elapsed().as_secs_f64())
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(solver='{}', ts={}, seed={}, preset={}, dof={})",
            self.config.kind.name(),
            self.config.ts,
            self.config.seed,
            self.config
                .preset
                .map_or_else(|| "None".to_owned(), |p| format!("'{p}'")),
            self.dof()
        )
    }
}
