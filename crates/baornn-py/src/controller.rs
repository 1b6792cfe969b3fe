//! `Controller` (one tick at a time, from Python) and `track` (a whole run in Rust, without
//! the GIL), both over the same `SolverConfig`, so a Python loop of `step` and `track` give the
//! same numbers bit for bit.

use std::time::Instant;

use baornn_core::{
    MetricsAccumulator, Motion, Stall, StallDetector, Target, TickOutcome, TickRecord, TickStatus,
    TrackingOptions,
};
use mm_kinematics::{BaseCommand, Obstacle, RobotState};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{array1, array2, finite, read_any_vector, read_vector, value_error};
use crate::base::command_values;
use crate::convert::{flat_state, read_rotation};
use crate::robot::{PyMobileManipulator, CAPACITY};
use crate::solver::{
    core_error, extract_seed, motion_values, read_motion, Problem, Solver, SolverConfig,
};
use crate::trajectory::{Path, PyTrajectory};

type State = RobotState<CAPACITY>;

/// Most ticks one `track` call records: about 2.7 GB of records (272 bytes a tick), well
/// inside the machine's memory, and 28 hours of control at Ts = 0.01 s.
pub const MAX_TICKS: usize = 10_000_000;

/// The outcome of one `Controller.step`.
#[pyclass(name = "StepResult", module = "baornn", frozen)]
pub struct PyStepResult {
    state: State,
    dof: usize,
    tip: Vector3<f64>,
    /// The value of the objective the solver minimised (the task's: `task_value`) at the new
    /// state; for the position task the position error g = ‖target − F(state)‖, metres.
    #[pyo3(get)]
    objective: f64,
    /// ‖target − F(state)‖ after the tick, metres, whatever the task.
    #[pyo3(get)]
    position_error: f64,
    /// Objective evaluations (forward-kinematics calls) the tick used.
    #[pyo3(get)]
    evaluations: u32,
    /// Solver iterations the tick ran.
    #[pyo3(get)]
    iterations: u32,
    command: BaseCommand,
    joint_velocities: [f64; CAPACITY],
    tick_status: TickStatus,
    /// Clearance (m) of the new state to the obstacles of this tick (see `Run.clearance`);
    /// None without `obstacles=`.
    #[pyo3(get)]
    clearance: Option<f64>,
    outcome: TickOutcome<CAPACITY>,
    from: State,
    ts: f64,
    robot: Py<PyMobileManipulator>,
    stall: Option<Stall<CAPACITY>>,
}

/// The names of the active limits of a tick, as `StepResult.active_limits` lists them.
pub(crate) fn limit_names(status: &TickStatus) -> Vec<&'static str> {
    let l = status.limits;
    [
        (l.joint_position, "joint_position"),
        (l.joint_velocity, "joint_velocity"),
        (l.base_saturation, "base_saturation"),
    ]
    .into_iter()
    .filter_map(|(on, name)| on.then_some(name))
    .collect()
}

/// The names of what holds a stalled robot (see `StepResult.holding`).
pub(crate) fn stall_names(
    robot: &PyMobileManipulator,
    stall: Option<&Stall<CAPACITY>>,
) -> Vec<String> {
    let Some(stall) = stall else {
        return Vec::new();
    };
    let dof = robot.inner.dof();
    let mut names: Vec<String> = (0..dof)
        .filter(|&j| stall.holding[j])
        .map(|j| {
            robot
                .joint_names
                .get(j)
                .cloned()
                .unwrap_or_else(|| format!("joint {}", j + 1))
        })
        .collect();
    if stall.base_saturation {
        names.push("base_saturation".to_owned());
    }
    names
}

#[pymethods]
impl PyStepResult {
    /// The new state [x, y, psi, q1..qm] (m + 3,).
    #[getter]
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let (buf, n) = flat_state(&self.state, self.dof);
        array1(py, &buf[..n])
    }

    /// The value of the objective the solver minimised at the new state (the task's:
    /// position, pose or axis, with its posture and base terms); the same as `objective`.
    #[getter]
    fn task_value(&self) -> f64 {
        self.objective
    }

    /// Tip position F(state) (3,), world, metres.
    #[getter]
    fn tip<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &[self.tip.x, self.tip.y, self.tip.z])
    }

    /// Wheel speeds (left, right) held over the tick, rad/s (2,); only for a
    /// differential-drive cart (`base_command` serves every base).
    #[getter]
    fn wheel_speeds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = self.command.wheel_speeds().ok_or_else(no_wheels)?;
        Ok(array1(py, &[w.left, w.right]))
    }

    /// The base command held over the tick: wheel speeds (left, right) in rad/s for a cart,
    /// body velocity (vx, vy, omega) for an omnidirectional base, empty for a fixed base.
    #[getter]
    fn base_command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &command_values(&self.command))
    }

    /// Joint velocity commands (θ_{k+1} − θ_k)/Ts (m,), rad/s.
    #[getter]
    fn joint_velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.joint_velocities[..self.dof])
    }

    /// Why the tick stopped: "converged" (objective within the problem's tolerance,
    /// 1e-4 m), "improved", "no_progress", "evaluation_budget" or "time_budget"; or
    /// "stalled" when the controller's run is stalled (see `stalled`), whatever the tick's
    /// own exit.
    #[getter]
    fn status(&self) -> &'static str {
        if self.stall.is_some() {
            "stalled"
        } else {
            self.tick_status.exit.as_str()
        }
    }

    /// Whether the run is stalled at this tick: the tracking error grew on each of the
    /// last 25 ticks and is above 5 mm (the tip made less progress than the target moved;
    /// see `holding`).
    #[getter]
    fn stalled(&self) -> bool {
        self.stall.is_some()
    }

    /// When stalled, what holds the robot: the names of the joints on a position limit or
    /// at their velocity limit, and "base_saturation" when a base command is at its limit;
    /// empty when not stalled or when no limit holds it (a target out of reach).
    #[getter]
    fn holding(&self) -> Vec<String> {
        stall_names(self.robot.get(), self.stall.as_ref())
    }

    /// Joint velocities at the end of the tick (m,), rad/s: the velocity the in-tick
    /// profile (`sample`) ends at and the next tick starts from.
    #[getter]
    fn joint_velocities_end<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.outcome.joint_velocities_end[..self.dof])
    }

    /// Joint accelerations over the tick (m,), rad/s²: (end velocity - the velocity the
    /// tick started from) / ts, at most `joint_acceleration` with acceleration limits.
    #[getter]
    fn joint_accelerations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.outcome.joint_accelerations[..self.dof])
    }

    /// Change of the base command over the tick / ts (k,), like `base_command`: the base
    /// holds its command over the tick, so this is a step at the tick's start.
    #[getter]
    fn base_acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let k = command_values(&self.command).len();
        array1(py, &self.outcome.base_acceleration[..k])
    }

    /// The tick's motion at time `t` in [0, ts] after its start, for a servo running
    /// faster than the controller: a dict with `state` (m + 3,), `joint_velocities` (m,),
    /// `joint_accelerations` (m,) and `base_command` (k,). Each joint's velocity runs
    /// continuously from the velocity the tick started from to `joint_velocities_end`,
    /// piecewise linear with one change of slope at ts/sqrt(2), so that the position lands
    /// on `state` at t = ts (exactly); its acceleration is (1 + sqrt(2)) times
    /// `joint_accelerations` at most. The base holds its command on its arc. A `t` outside
    /// [0, ts] raises ValueError.
    fn sample<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Bound<'py, PyDict>> {
        let robot = self.robot.get();
        let problem = baornn_core::TrackingProblem::new(robot.inner.clone(), self.ts)
            .map_err(|e| value_error("ts", e))?;
        let s = self
            .outcome
            .sample(&problem, &self.from, t)
            .map_err(|_| value_error("t", format!("must be within [0, {}], got {t}", self.ts)))?;
        let d = PyDict::new(py);
        let (buf, n) = flat_state(&s.state, self.dof);
        d.set_item("state", array1(py, &buf[..n]))?;
        d.set_item(
            "joint_velocities",
            array1(py, &s.joint_velocities[..self.dof]),
        )?;
        d.set_item(
            "joint_accelerations",
            array1(py, &s.joint_accelerations[..self.dof]),
        )?;
        d.set_item("base_command", array1(py, &command_values(&s.base_command)))?;
        Ok(d)
    }

    /// The limits active at the new state: any of "joint_position", "joint_velocity",
    /// "base_saturation".
    #[getter]
    fn active_limits(&self) -> Vec<&'static str> {
        limit_names(&self.tick_status)
    }

    fn __repr__(&self) -> String {
        format!(
            "StepResult(objective={}, evaluations={}, iterations={})",
            self.objective, self.evaluations, self.iterations
        )
    }
}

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
/// `Sphere`, `Capsule`, `Box`, `HalfSpace`) with `clearance` (margin, metres, default 0)
/// make the clearance a hard constraint of every solver: no returned state comes closer than
/// the margin, or than the current state when it is already closer. The caller moves the
/// obstacles between ticks with `set_obstacles` or `step(..., obstacles=)`; each
/// `StepResult.clearance` is measured against that tick's obstacles.
///
/// Acceleration limits: `joint_acceleration` (rad/s², one value or one per joint) and
/// `wheel_acceleration` (rad/s², each wheel of a cart or of a mecanum base; the body
/// velocity entries of an omnidirectional base without wheels) bound the change of each
/// command per tick around the velocity the tick starts from: the last command, or
/// `step(..., velocity=measured)`. `initial_velocity` (base command then joint velocities,
/// or the joint velocities alone) is the velocity of the first tick; default at rest.
#[pyclass(name = "Controller", module = "baornn")]
pub struct PyController {
    robot: Py<PyMobileManipulator>,
    config: SolverConfig,
    problem: Problem,
    solver: Solver,
    initial: State,
    state: State,
    /// The velocity the next tick starts from: the last tick's commands (at rest at first).
    velocity: Motion<CAPACITY>,
    ticks: u64,
    stall: StallDetector,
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
        self.velocity = Motion::new(out.joint_velocities_end, out.base_command);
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

fn no_wheels() -> PyErr {
    value_error(
        "wheel_speeds",
        "only a differential-drive base has wheel speeds; use base_command",
    )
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
fn initial_state(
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
        let config = SolverConfig::from_solver_args(solver, ts, seed, iterations, preset, params)?
            .with_state_tolerance(state_tolerance)?;
        let r = robot.get();
        let problem = config.problem(r)?;
        let initial = initial_state(r, &problem, state)?;
        let velocity = config.initial_velocity(&r.inner)?;
        Ok(Self {
            robot: robot.clone().unbind(),
            solver: config.solver()?,
            config,
            problem,
            initial,
            state: initial,
            velocity,
            ticks: 0,
            stall: StallDetector::default(),
        })
    }

    /// One control tick toward `target` (3,), with an optional target `rotation` (3, 3)
    /// (needed by the "pose" and "axis" tasks): picks the next state, makes it the current
    /// one and returns a `StepResult`. With `state=` (the measured state, m + 3) the tick
    /// starts from it instead of the last result, and the random stream simply continues
    /// (a closed loop). With `velocity=` (the measured velocity: base command then joint
    /// velocities, k + m, or the m joint velocities with the base at rest) the acceleration
    /// limits refer to it instead of the last command. On bad input nothing changes.
    ///
    /// `obstacles` (a list of shapes, as `set_obstacles` takes) replaces the obstacles from
    /// this tick on, before it is solved: the caller moves them between ticks this way.
    #[pyo3(signature = (target, rotation=None, state=None, obstacles=None, velocity=None))]
    fn step(
        &mut self,
        py: Python<'_>,
        target: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
        state: Option<&Bound<'_, PyAny>>,
        obstacles: Option<&Bound<'_, PyAny>>,
        velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyStepResult> {
        let mut t = [0.0; 3];
        read_vector(target, "target", &mut t)?;
        let rotation = match rotation.filter(|r| !r.is_none()) {
            Some(r) => Some(read_rotation(r, "rotation")?),
            None => None,
        };
        let from = match state.filter(|s| !s.is_none()) {
            Some(s) => admit_measured(self.robot.get(), &self.problem, s, "state")?,
            None => self.state,
        };
        let velocity = match velocity.filter(|v| !v.is_none()) {
            Some(v) => {
                let values = read_any_vector(v, "velocity")?;
                read_motion(self.problem.robot(), &values, "velocity")?
            }
            None => self.velocity,
        };
        let goal = Target {
            position: Vector3::from(t),
            rotation,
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

    /// Replaces the obstacles (a list of at most 16 `Sphere`, `Capsule`, `Box`,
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

/// A whole tracking run: per-tick arrays (tick k is stamped t = (k + 1)·ts) and its figures.
#[pyclass(name = "Run", module = "baornn", frozen)]
pub struct PyRun {
    records: Vec<TickRecord<CAPACITY>>,
    dof: usize,
    /// Wall-clock time of the loop in Rust, seconds.
    #[pyo3(get)]
    wall_time: f64,
    /// "baornn", "pso" or "dls".
    #[pyo3(get)]
    solver: &'static str,
    /// Tick period, seconds.
    #[pyo3(get)]
    ts: f64,
    /// Seed of the solver's random stream.
    #[pyo3(get)]
    seed: u64,
    /// The trajectory tracked.
    #[pyo3(get)]
    trajectory: Py<PyTrajectory>,
    /// The robot.
    #[pyo3(get)]
    robot: Py<PyMobileManipulator>,
    params: Py<PyDict>,
    initial: State,
    clearance: Option<Vec<f64>>,
    initial_velocity: Motion<CAPACITY>,
}

impl PyRun {
    /// Per-tick differences (n, width) of `f` over ts, the first against `f` of the initial
    /// velocity.
    fn rate<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        f: impl Fn(&Motion<CAPACITY>) -> Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut previous = f(&self.initial_velocity);
        let mut flat = Vec::with_capacity(self.records.len() * width);
        for r in &self.records {
            let now = f(&Motion::new(r.joint_velocities, r.base_command));
            flat.extend(now.iter().zip(&previous).map(|(a, b)| (a - b) / self.ts));
            previous = now;
        }
        array2(py, self.records.len(), width, flat)
    }

    fn column<'py>(
        &self,
        py: Python<'py>,
        width: usize,
        f: impl Fn(&TickRecord<CAPACITY>, &mut Vec<f64>),
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut flat = Vec::with_capacity(self.records.len() * width);
        for r in &self.records {
            f(r, &mut flat);
        }
        array2(py, self.records.len(), width, flat)
    }

    fn vec3_column<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&TickRecord<CAPACITY>) -> Vector3<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.column(py, 3, |r, out| {
            let v = f(r);
            out.extend_from_slice(&[v.x, v.y, v.z]);
        })
    }
}

fn stats_into(d: &Bound<'_, PyDict>, prefix: &str, s: &baornn_core::ErrorStats) -> PyResult<()> {
    d.set_item(format!("{prefix}ticks"), s.ticks)?;
    d.set_item(format!("{prefix}mean_g"), s.mean_objective)?;
    d.set_item(format!("{prefix}mean_ex"), s.mean_abs_error[0])?;
    d.set_item(format!("{prefix}mean_ey"), s.mean_abs_error[1])?;
    d.set_item(format!("{prefix}mean_ez"), s.mean_abs_error[2])?;
    d.set_item(format!("{prefix}max_g"), s.max_objective)?;
    d.set_item(format!("{prefix}rms_g"), s.rms_objective)?;
    Ok(())
}

#[pymethods]
impl PyRun {
    /// Tick times t_{k+1} (n,), seconds.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.records.iter().map(|r| r.t).collect();
        PyArray1::from_vec(py, v)
    }

    /// States after each tick (n, m + 3): [x, y, psi, q1..qm].
    #[getter]
    fn states<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.dof + 3;
        self.column(py, n, |r, out| {
            let (buf, n) = flat_state(&r.state, self.dof);
            out.extend_from_slice(&buf[..n]);
        })
    }

    /// The state before the first tick (m + 3,).
    #[getter]
    fn initial_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let (buf, n) = flat_state(&self.initial, self.dof);
        array1(py, &buf[..n])
    }

    /// Tip positions F(Θ_{k+1}) (n, 3), world, metres.
    #[getter]
    fn tip<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.vec3_column(py, |r| r.tip)
    }

    /// Reference positions x_r(t_{k+1}) (n, 3), metres.
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.vec3_column(py, |r| r.reference)
    }

    /// Tracking errors e = F(Θ) − x_r (eq. 21), (n, 3), metres.
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.vec3_column(py, |r| r.error)
    }

    /// The tip position error g = ‖e‖ per tick (n,), metres, whatever the task: the paper's
    /// objective and the same as `position_error`; the objective of a pose or axis task is
    /// `task_value`.
    #[getter]
    fn objective<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.records.iter().map(|r| r.position_error).collect();
        PyArray1::from_vec(py, v)
    }

    /// The tip position error ‖F(Θ) − x_r‖ per tick (n,), metres, whatever the task.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.objective(py)
    }

    /// The value of the objective the solver minimised per tick (n,): the task's (position,
    /// pose or axis, with its posture and base terms); equal to `position_error` for the
    /// position task without posture or base terms.
    #[getter]
    fn task_value<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.records.iter().map(|r| r.task_value).collect();
        PyArray1::from_vec(py, v)
    }

    /// Orientation error per tick (n,), radians: the angle of R_targetᵀR for "position" and
    /// "pose", the angle between the tool axes for "axis"; 0 where the target has no rotation.
    #[getter]
    fn rotation_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.records.iter().map(|r| r.rotation_error).collect();
        PyArray1::from_vec(py, v)
    }

    /// World tip rotations R(Θ_{k+1}) per tick (n, 3, 3).
    #[getter]
    fn tip_rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = self
            .records
            .iter()
            .flat_map(|r| crate::trajectory::rotation_rows(&r.tip_rotation))
            .collect();
        Ok(PyArray1::from_vec(py, flat)
            .reshape([self.records.len(), 3, 3])?
            .into_any())
    }

    /// Joint velocity commands per tick (n, m), rad/s.
    #[getter]
    fn joint_velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let dof = self.dof;
        self.column(py, dof, |r, out| {
            out.extend_from_slice(&r.joint_velocities[..dof])
        })
    }

    /// Joint accelerations per tick (n, m), rad/s²: the change of the joint velocity
    /// command over the tick, (θ̇_k − θ̇_{k−1})/ts, the first against the initial velocity.
    #[getter]
    fn joint_acceleration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let dof = self.dof;
        self.rate(py, dof, |m| m.joint_velocities[..dof].to_vec())
    }

    /// Wheel accelerations (left, right) per tick (n, 2), rad/s²; only for a
    /// differential-drive cart (`base_acceleration` serves every base).
    #[getter]
    fn wheel_acceleration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if self.robot.get().inner.cart().is_none() {
            return Err(value_error(
                "wheel_acceleration",
                "only a differential-drive base has wheel speeds; use base_acceleration",
            ));
        }
        self.base_acceleration(py)
    }

    /// Change of the base command per tick over ts (n, k), like `base_command`.
    #[getter]
    fn base_acceleration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let robot = &self.robot.get().inner;
        let k = robot.base().columns();
        self.rate(py, k, |m| motion_values(robot, m)[..k].to_vec())
    }

    /// Exit reason per tick, or "stalled" (see `StepResult.status`).
    #[getter]
    fn status(&self) -> Vec<&'static str> {
        self.records
            .iter()
            .map(|r| {
                if r.stall.is_some() {
                    "stalled"
                } else {
                    r.status.exit.as_str()
                }
            })
            .collect()
    }

    /// Whether the run is stalled at each tick (n,), bool (see `StepResult.stalled`).
    #[getter]
    fn stalled<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let v: Vec<bool> = self.records.iter().map(|r| r.stall.is_some()).collect();
        PyArray1::from_vec(py, v)
    }

    /// What holds the robot at each tick (see `StepResult.holding`): one list of names a
    /// tick, empty where the run is not stalled.
    #[getter]
    fn holding(&self) -> Vec<Vec<String>> {
        let robot = self.robot.get();
        self.records
            .iter()
            .map(|r| stall_names(robot, r.stall.as_ref()))
            .collect()
    }

    /// Joint velocities at the end of each tick (n, m), rad/s (see
    /// `StepResult.joint_velocities_end`).
    #[getter]
    fn joint_velocities_end<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let dof = self.dof;
        self.column(py, dof, |r, out| {
            out.extend_from_slice(&r.joint_velocities_end[..dof])
        })
    }

    /// Wheel speeds (left, right) per tick (n, 2), rad/s; only for a differential-drive
    /// cart (`base_command` serves every base).
    #[getter]
    fn wheel_speeds<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if self.robot.get().inner.cart().is_none() {
            return Err(no_wheels());
        }
        self.base_command(py)
    }

    /// Base commands per tick (n, k): wheel speeds (k = 2, rad/s) for a cart, body
    /// velocity (vx, vy, omega; k = 3) for an omnidirectional base, (n, 0) for a fixed base.
    #[getter]
    fn base_command<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = self.robot.get().inner.base().columns();
        self.column(py, k, |r, out| {
            let (v, n) = r.base_command.values();
            out.extend_from_slice(&v[..n]);
        })
    }

    /// Objective evaluations per tick (n,), int64.
    #[getter]
    fn evaluations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        let v: Vec<i64> = self
            .records
            .iter()
            .map(|r| i64::from(r.evaluations))
            .collect();
        PyArray1::from_vec(py, v)
    }

    /// Clearance per tick (n,), metres: the smallest signed distance of each returned state's
    /// collision shapes to the run's obstacles (and of its self-collision pairs), negative
    /// when overlapping; never NaN. None when the run had no `obstacles=`.
    #[getter]
    fn clearance<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.clearance
            .as_deref()
            .map(|c| PyArray1::from_slice(py, c))
    }

    /// The solver parameters of the run: the solver's own, the task keywords (`task`,
    /// `rotation_weight`, `axis`, `posture`, `posture_weight`, `base_weight`,
    /// `max_duration`) and the obstacles (`obstacles`: one dict per shape with its `kind`
    /// and constructor arguments, or None; `clearance`: the margin or None); plain values,
    /// ready for JSON.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        // A copy, so that a caller editing the dict does not edit the run's record.
        self.params.bind(py).copy()
    }

    /// Number of ticks.
    fn __len__(&self) -> usize {
        self.records.len()
    }

    /// The paper's Table 1 figures: mean g and mean |e_x|, |e_y|, |e_z| (metres) over all
    /// ticks (`mean_g`, `mean_ex`, …) and over ticks at t ≥ `settle` seconds (`settled_…`),
    /// with max and RMS of g, evaluations per tick and the wall time (seconds, total and per
    /// tick).
    #[pyo3(signature = (settle=2.0))]
    fn metrics<'py>(&self, py: Python<'py>, settle: f64) -> PyResult<Bound<'py, PyDict>> {
        let settle = finite("settle", settle)?;
        if settle < 0.0 {
            return Err(value_error("settle", format!("must be >= 0, got {settle}")));
        }
        let mut acc = MetricsAccumulator::new(settle);
        for r in &self.records {
            acc.push(r);
        }
        let m = acc.finish();
        let d = PyDict::new(py);
        d.set_item("solver", self.solver)?;
        d.set_item("trajectory", self.trajectory.get().path.kind())?;
        d.set_item("seed", self.seed)?;
        d.set_item("settle", settle)?;
        stats_into(&d, "", &m.all)?;
        stats_into(&d, "settled_", &m.settled)?;
        d.set_item("evaluations_per_tick", m.evaluations_per_tick)?;
        d.set_item("max_evaluations", m.max_evaluations)?;
        d.set_item("wall_time", self.wall_time)?;
        let n = self.records.len().max(1) as f64;
        d.set_item("wall_time_per_tick", self.wall_time / n)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Run(solver='{}', ticks={}, ts={}, seed={}, wall_time={:.3} s)",
            self.solver,
            self.records.len(),
            self.ts,
            self.seed,
            self.wall_time
        )
    }
}

/// Runs a controller along `trajectory` for `duration` seconds (rounded to whole ticks of
/// `ts`) in Rust, with the GIL released, and returns the `Run`. Takes the same keyword
/// arguments as `Controller`; the result equals a Python loop of `Controller.step` on
/// `trajectory((k + 1) * ts)`, bit for bit.
#[pyfunction]
#[pyo3(signature = (robot, trajectory, duration=20.0, solver=None, ts=0.01, seed=None, iterations=None, preset=None, state=None, state_tolerance=1e-6, **params))]
#[allow(clippy::too_many_arguments)]
pub fn track(
    py: Python<'_>,
    robot: &Bound<'_, PyMobileManipulator>,
    trajectory: &Bound<'_, PyTrajectory>,
    duration: f64,
    solver: Option<&Bound<'_, PyAny>>,
    ts: f64,
    seed: Option<&Bound<'_, PyAny>>,
    iterations: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
    state: Option<&Bound<'_, PyAny>>,
    state_tolerance: f64,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRun> {
    let zero = 0u64.into_pyobject(py)?.into_any();
    let args = TrackArgs {
        duration,
        solver,
        ts,
        iterations,
        preset,
        state,
        state_tolerance,
        params,
    };
    let job = TrackJob::new(robot, trajectory, seed.unwrap_or(&zero), &args)?;
    let done = py.detach(move || job.run());
    done.into_run(py)
}

/// The keyword arguments `track` and `track_many` share (all but the seed).
pub(crate) struct TrackArgs<'a, 'py> {
    pub(crate) duration: f64,
    /// `solver=`: a name, a settings object or None (see `solver::solver_settings`).
    pub(crate) solver: Option<&'a Bound<'py, PyAny>>,
    pub(crate) ts: f64,
    pub(crate) iterations: Option<&'a Bound<'py, PyAny>>,
    pub(crate) preset: Option<&'a str>,
    pub(crate) state: Option<&'a Bound<'py, PyAny>>,
    pub(crate) state_tolerance: f64,
    pub(crate) params: Option<&'a Bound<'py, PyDict>>,
}

/// One checked `track` call: everything the run needs, free of Python objects but the two
/// it hands back in the `Run`, so that it can run without the GIL (on any thread).
pub(crate) struct TrackJob {
    problem: Problem,
    engine: Solver,
    config: SolverConfig,
    initial: State,
    initial_velocity: Motion<CAPACITY>,
    options: TrackingOptions,
    ticks: usize,
    path: Path,
    dof: usize,
    robot: Py<PyMobileManipulator>,
    trajectory: Py<PyTrajectory>,
}

/// A finished [`TrackJob`]: its records, or the error that stopped it.
pub(crate) struct TrackDone {
    job: TrackJob,
    result: PyResult<Result<baornn_core::TrackingSummary<CAPACITY>, baornn_core::CoreError>>,
    records: Vec<TickRecord<CAPACITY>>,
    clearance: Option<Vec<f64>>,
    wall_time: f64,
}

impl TrackJob {
    /// Checks the arguments of one run (GIL held).
    pub(crate) fn new(
        robot: &Bound<'_, PyMobileManipulator>,
        trajectory: &Bound<'_, PyTrajectory>,
        seed: &Bound<'_, PyAny>,
        args: &TrackArgs<'_, '_>,
    ) -> PyResult<Self> {
        let duration = finite("duration", args.duration)?;
        if duration < 0.0 {
            return Err(value_error(
                "duration",
                format!("must be >= 0, got {duration}"),
            ));
        }
        let config = SolverConfig::from_solver_args(
            args.solver,
            args.ts,
            seed,
            args.iterations,
            args.preset,
            args.params,
        )?
        .with_state_tolerance(args.state_tolerance)?;
        let r = robot.get();
        let problem = config.problem(r)?;
        let initial = initial_state(r, &problem, args.state)?;
        let initial_velocity = config.initial_velocity(&r.inner)?;
        let engine = config.solver()?;
        let options = TrackingOptions {
            duration,
            settle_time: 0.0,
        };
        let ticks = options.ticks(config.ts);
        if ticks > MAX_TICKS {
            return Err(value_error(
                "duration",
                format!(
                    "{duration} s at ts = {} s is {ticks} ticks, over the limit of {MAX_TICKS} \
                     (the run keeps every tick in memory)",
                    config.ts
                ),
            ));
        }
        Ok(Self {
            problem,
            engine,
            config,
            initial,
            initial_velocity,
            options,
            ticks,
            path: trajectory.get().path.clone(),
            dof: r.inner.dof(),
            robot: robot.clone().unbind(),
            trajectory: trajectory.clone().unbind(),
        })
    }

    /// Runs the tracking loop (no GIL needed).
    pub(crate) fn run(mut self) -> TrackDone {
        let mut records = Vec::with_capacity(self.ticks);
        let mut clearance = self
            .problem
            .clearance()
            .map(|_| Vec::with_capacity(self.ticks));
        let start = Instant::now();
        let (problem, engine, initial, velocity, options) = (
            &self.problem,
            &mut self.engine,
            &self.initial,
            &self.initial_velocity,
            &self.options,
        );
        let result = self.path.with(|tr| {
            baornn_core::track_from(
                problem,
                engine.as_dyn(),
                tr,
                initial,
                velocity,
                options,
                |rec| {
                    records.push(*rec);
                    if let Some(c) = clearance.as_mut() {
                        c.extend(rec.clearance);
                    }
                },
            )
        });
        TrackDone {
            result,
            records,
            clearance,
            wall_time: start.elapsed().as_secs_f64(),
            job: self,
        }
    }
}

impl TrackDone {
    /// The `Run`, or the run's error as a Python exception (GIL held).
    pub(crate) fn into_run(self, py: Python<'_>) -> PyResult<PyRun> {
        self.result?.map_err(|e| core_error("state", e))?;
        let job = self.job;
        Ok(PyRun {
            records: self.records,
            dof: job.dof,
            wall_time: self.wall_time,
            solver: job.config.kind.name(),
            ts: job.config.ts,
            seed: job.config.seed,
            params: job.config.to_dict(py, job.dof)?.unbind(),
            trajectory: job.trajectory,
            robot: job.robot,
            initial: job.initial,
            clearance: self.clearance,
            initial_velocity: job.initial_velocity,
        })
    }
}
