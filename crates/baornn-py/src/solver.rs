//! Solver choice and parameters from Python keyword arguments, named as in the Rust structs
//! (`BaornnParams`, `PsoParams`), checked before anything is built.

use baornn_core::CLEARANCE_SHAPES;
use baornn_core::{
    AccelerationLimits, ClearanceConstraint, JerkLimits, Motion, StallDetector, StallOptions,
};
use baornn_core::{
    Baornn, BaornnParams, CoreError, Dls, DlsParams, IterationScaling, OrientationMode, Pso,
    PsoParams, StepRule, TaskObjective, TrackingProblem, TrackingSolver, BAORNN_DRIVE_SHARE,
};
use mm_kinematics::{
    Base, BaseCommand, BodyVelocity, MobileManipulator, WheelSpeeds, IIWA14_MAX_ACCELERATION,
};
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::args::{positive, read_any_vector, read_vector, type_error, value_error};
use crate::robot::{PyMobileManipulator, CAPACITY};

/// Particle capacity of the Python PSO: MATLAB's default swarm is at most 100, and a larger
/// `swarm_size` up to this is allowed.
pub const SWARM_CAPACITY: usize = 128;

/// The solvers `solver=` accepts: the paper's method, its reference, and a Jacobian baseline.
pub const SOLVERS: [&str; 3] = ["baornn", "pso", "dls"];

const COMMON_PARAMS: [&str; 17] = [
    "joint_velocity_limits",
    "joint_acceleration",
    "joint_jerk",
    "wheel_acceleration",
    "initial_velocity",
    "task",
    "rotation_weight",
    "axis",
    "posture",
    "posture_weight",
    "base_weight",
    "max_duration",
    "obstacles",
    "clearance",
    "skip_links_without_shapes",
    "stall_ticks",
    "stall_floor",
];

/// The tasks `task=` accepts.
pub const TASKS: [&str; 3] = ["position", "pose", "axis"];

/// The objective of a Python problem: the position task is [`TipPosition`]'s g bit for bit.
///
/// [`TipPosition`]: baornn_core::TipPosition
pub(crate) type Objective = TaskObjective<CAPACITY>;

/// The problem every Python solver runs on.
pub(crate) type Problem = TrackingProblem<CAPACITY, Objective>;

/// Objective keywords, checked when read; the posture's length is checked against the robot.
#[derive(Clone, Debug, Default)]
pub(crate) struct ObjectiveArgs {
    task: OrientationMode,
    rotation_weight: Option<f64>,
    axis: Option<[f64; 3]>,
    posture: Option<Vec<f64>>,
    posture_weight: f64,
    base_weight: f64,
}
const BAORNN_PARAMS: [&str; 5] = [
    "kappa",
    "c2",
    "step_rule",
    "iteration_scaling",
    "max_evaluations",
];
const DLS_PARAMS: [&str; 7] = [
    "damping",
    "min_damping",
    "singular_threshold",
    "max_error_step",
    "max_rotation_step",
    "influence_distance",
    "damper_gain",
];
const PSO_PARAMS: [&str; 9] = [
    "swarm_size",
    "max_iterations",
    "inertia_min",
    "inertia_max",
    "self_weight",
    "social_weight",
    "min_neighbors_fraction",
    "stall_iterations",
    "function_tolerance",
];

/// Which solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SolverKind {
    Baornn,
    Pso,
    Dls,
}

impl SolverKind {
    pub(crate) fn name(self) -> &'static str {
        match self {
            SolverKind::Baornn => "baornn",
            SolverKind::Pso => "pso",
            SolverKind::Dls => "dls",
        }
    }
}

/// Everything a controller is built from; plain data, so that `track` can run it without
/// the GIL.
#[derive(Clone, Debug)]
pub(crate) struct SolverConfig {
    pub kind: SolverKind,
    pub ts: f64,
    pub seed: u64,
    pub preset: Option<&'static str>,
    pub joint_velocity_limits: bool,
    pub baornn: BaornnParams,
    pub pso: PsoParams,
    pub dls: DlsParams,
    pub objective: ObjectiveArgs,
    /// `obstacles=` (None: no clearance constraint) and `clearance=` (the margin, metres).
    pub obstacles: Option<Vec<mm_kinematics::Obstacle>>,
    pub clearance: Option<f64>,
    /// `skip_links_without_shapes=True`: obstacles are checked against the shapes the robot
    /// has even when links of it have none (otherwise that is an error naming them).
    pub skip_links_without_shapes: bool,
    /// `joint_acceleration=` (one value for every joint, or one per joint), rad/s².
    pub joint_acceleration: Option<Vec<f64>>,
    /// `wheel_acceleration=`, rad/s² (see [`baornn_core::AccelerationLimits`]).
    pub wheel_acceleration: Option<f64>,
    /// `joint_jerk=` (one value for every joint, or one per joint), rad/s³ (see
    /// [`baornn_core::JerkLimits`]); needs `joint_acceleration=`.
    pub joint_jerk: Option<Vec<f64>>,
    /// `initial_velocity=`: [base command (k), joint velocities (m)] or the m joint
    /// velocities alone; checked against the robot by [`SolverConfig::initial_velocity`].
    pub initial_velocity: Option<Vec<f64>>,
    /// `state_tolerance=`: how far past a limit a measured state's joint is admitted
    /// (clamped), rad or m.
    pub state_tolerance: f64,
    /// `stall_ticks=`, `stall_floor=`: when a run counts as stalled
    /// ([`baornn_core::StallOptions`], checked).
    pub stall: StallOptions,
}

/// A built solver.
pub(crate) enum Solver {
    Baornn(Baornn<CAPACITY>),
    // Boxed: the swarm arrays are about 100 kB.
    Pso(Box<Pso<CAPACITY, SWARM_CAPACITY>>),
    Dls(Dls<CAPACITY>),
}

impl Solver {
    pub(crate) fn as_dyn(&mut self) -> &mut dyn TrackingSolver<CAPACITY, Objective> {
        match self {
            Solver::Baornn(s) => s,
            Solver::Pso(s) => s.as_mut(),
            Solver::Dls(s) => s,
        }
    }
}

/// A `CoreError` as a Python exception: parameter errors name the parameter.
pub(crate) fn core_error(context: &str, e: CoreError) -> PyErr {
    match e {
        CoreError::InvalidParameter { name } => value_error(name, e),
        CoreError::SwarmTooLarge { .. } => value_error("swarm_size", e),
        _ => value_error(context, e),
    }
}

fn extract_f64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    obj.extract::<f64>()
        .map_err(|_| type_error(name, "expected a float"))
}

/// An int argument as i128: bools are refused (they are ints to Python, but never meant as
/// counts here) and ints too large even for i128 are out of range, not of the wrong type.
fn extract_int(obj: &Bound<'_, PyAny>, name: &str, range: &str) -> PyResult<i128> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(type_error(name, "expected an int, got bool"));
    }
    obj.extract::<i128>().map_err(|_| {
        if obj.is_instance_of::<pyo3::types::PyInt>() {
            value_error(name, format!("must be in {range}"))
        } else {
            type_error(name, "expected an int")
        }
    })
}

fn extract_u32(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<u32> {
    let range = "[0, 2**32)";
    let v = extract_int(obj, name, range)?;
    u32::try_from(v).map_err(|_| value_error(name, format!("must be in {range}, got {v}")))
}

fn extract_str(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    obj.cast::<PyString>()
        .map_err(|_| type_error(name, "expected a str"))?
        .to_cow()
        .map(|s| s.into_owned())
}

/// A seed: an int in [0, 2**64).
pub(crate) fn extract_seed(obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    let range = "[0, 2**64)";
    let v = extract_int(obj, "seed", range)?;
    u64::try_from(v).map_err(|_| value_error("seed", format!("must be in {range}, got {v}")))
}

/// A clearance margin: a float, finite and >= 0 metres.
pub(crate) fn read_margin(value: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let c = extract_f64(value, name)?;
    if !(c.is_finite() && c >= 0.0) {
        return Err(value_error(
            name,
            format!("must be finite and >= 0 metres, got {c}"),
        ));
    }
    Ok(c)
}

/// `solver=` as a name and the settings it carries: a name ("baornn", "pso", "dls"; None is
/// "baornn") carries none; a settings object (`baornn.Baornn`, `baornn.Pso`, `baornn.Dls`)
/// names its solver in `_baornn_solver` and gives its fields from `_baornn_params()` (the
/// ones set; None leaves the core's default). The values are checked by
/// [`SolverConfig::from_args`], as if given as keywords.
pub(crate) fn solver_settings<'py>(
    solver: Option<&Bound<'py, PyAny>>,
) -> PyResult<(String, Option<Bound<'py, PyDict>>)> {
    let Some(obj) = solver.filter(|s| !s.is_none()) else {
        return Ok((SOLVERS[0].to_owned(), None));
    };
    if obj.is_instance_of::<PyString>() {
        return Ok((extract_str(obj, "solver")?, None));
    }
    let settings_error = || {
        type_error(
            "solver",
            format!(
                "expected a solver name ({}) or settings (baornn.Baornn, baornn.Pso,                  baornn.Dls), got {}",
                SOLVERS.join(", "),
                crate::args::type_name(obj)
            ),
        )
    };
    let name = obj
        .getattr("_baornn_solver")
        .map_err(|_| settings_error())?;
    let name = extract_str(&name, "solver").map_err(|_| settings_error())?;
    let fields = obj
        .call_method0("_baornn_params")
        .map_err(|_| settings_error())?
        .cast_into::<PyDict>()
        .map_err(|_| settings_error())?;
    Ok((name, Some(fields)))
}

impl SolverConfig {
    /// Reads the Python arguments of `Controller(...)`, `track(...)` and `track_many(...)`
    /// with `solver=` a name or a settings object (see [`solver_settings`]): the object's
    /// fields count as keywords, and a field given as a keyword too is an error.
    pub(crate) fn from_solver_args(
        solver: Option<&Bound<'_, PyAny>>,
        ts: f64,
        seed: &Bound<'_, PyAny>,
        iterations: Option<&Bound<'_, PyAny>>,
        preset: Option<&str>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (name, fields) = solver_settings(solver)?;
        let Some(fields) = fields else {
            return Self::from_args(&name, ts, seed, iterations, preset, params);
        };
        let merged = match params {
            Some(p) => p.copy()?,
            None => PyDict::new(fields.py()),
        };
        let mut iterations = iterations.filter(|it| !it.is_none()).cloned();
        for (key, value) in fields.iter() {
            let key_name = extract_str(&key, "solver")?;
            if value.is_none() {
                continue;
            }
            let twice = if key_name == "iterations" {
                iterations.replace(value).is_some()
            } else {
                let given = merged.contains(&key)?;
                merged.set_item(&key, value)?;
                given
            };
            if twice {
                return Err(value_error(
                    &key_name,
                    "given both in the solver settings and as a keyword",
                ));
            }
        }
        Self::from_args(&name, ts, seed, iterations.as_ref(), preset, Some(&merged))
    }

    /// Reads the Python arguments of `Controller(...)` and `track(...)`.
    pub(crate) fn from_args(
        solver: &str,
        ts: f64,
        seed: &Bound<'_, PyAny>,
        iterations: Option<&Bound<'_, PyAny>>,
        preset: Option<&str>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let kind = match solver {
            "baornn" => SolverKind::Baornn,
            "pso" => SolverKind::Pso,
            "dls" => SolverKind::Dls,
            other => {
                return Err(value_error(
                    "solver",
                    format!("unknown solver {other:?} (known: {})", SOLVERS.join(", ")),
                ))
            }
        };
        let ts = positive("ts", ts)?;
        let seed = extract_seed(seed)?;
        let preset = match preset {
            None | Some("default") => None,
            Some("paper") => Some("paper"),
            Some(other) => {
                return Err(value_error(
                    "preset",
                    format!("unknown preset {other:?} (known: \"paper\", \"default\")"),
                ))
            }
        };
        let mut config = SolverConfig {
            kind,
            ts,
            seed,
            preset,
            // The paper's constraint set has no joint velocity limits; the default has them.
            joint_velocity_limits: preset.is_none(),
            baornn: BaornnParams::paper(),
            pso: PsoParams::default(),
            dls: DlsParams::default(),
            objective: ObjectiveArgs::default(),
            obstacles: None,
            clearance: None,
            skip_links_without_shapes: false,
            joint_acceleration: None,
            wheel_acceleration: None,
            joint_jerk: None,
            initial_velocity: None,
            state_tolerance: crate::robot::STATE_TOLERANCE,
            stall: StallOptions::default(),
        };
        if let Some(it) = iterations.filter(|it| !it.is_none()) {
            let n = extract_u32(it, "iterations")?;
            match kind {
                SolverKind::Baornn => config.baornn.iterations = n,
                SolverKind::Pso => config.pso.max_iterations = Some(n),
                SolverKind::Dls => config.dls.iterations = n,
            }
        }
        if let Some(params) = params {
            config.apply_params(params, iterations.is_some_and(|it| !it.is_none()))?;
        }
        // Builds the solver once: its constructor checks the parameters (a swarm over
        // capacity too), so every error is raised here rather than later.
        config.solver()?;
        Ok(config)
    }

    fn apply_params(&mut self, params: &Bound<'_, PyDict>, iterations_given: bool) -> PyResult<()> {
        let own: &[&str] = match self.kind {
            SolverKind::Baornn => &BAORNN_PARAMS,
            SolverKind::Pso => &PSO_PARAMS,
            SolverKind::Dls => &DLS_PARAMS,
        };
        let mut unknown = Vec::new();
        for (key, value) in params.iter() {
            let key = extract_str(&key, "params")?;
            let name = key.as_str();
            if !COMMON_PARAMS.contains(&name) && !own.contains(&name) {
                unknown.push(key.clone());
                continue;
            }
            let none = value.is_none();
            match name {
                "task" => {
                    self.objective.task = match extract_str(&value, name)?.as_str() {
                        "position" => OrientationMode::Position,
                        "pose" => OrientationMode::Pose,
                        "axis" => OrientationMode::Axis,
                        other => {
                            return Err(value_error(
                                name,
                                format!("unknown task {other:?} (known: {})", TASKS.join(", ")),
                            ))
                        }
                    }
                }
                "rotation_weight" | "posture_weight" | "base_weight" if !none => {
                    let w = extract_f64(&value, name)?;
                    if !(w.is_finite() && w >= 0.0) {
                        return Err(value_error(
                            name,
                            format!("must be finite and >= 0, got {w}"),
                        ));
                    }
                    match name {
                        "rotation_weight" => self.objective.rotation_weight = Some(w),
                        "posture_weight" => self.objective.posture_weight = w,
                        _ => self.objective.base_weight = w,
                    }
                }
                "axis" if !none => {
                    let mut a = [0.0; 3];
                    read_vector(&value, name, &mut a)?;
                    if Vector3::from(a).norm() < 1e-12 {
                        return Err(value_error(name, "must be a non-zero vector"));
                    }
                    self.objective.axis = Some(a);
                }
                "posture" if !none => self.objective.posture = Some(read_any_vector(&value, name)?),
                "max_duration" if !none => {
                    let d = extract_f64(&value, name)?;
                    if !(d.is_finite() && d > 0.0) {
                        return Err(value_error(name, format!("must be > 0 seconds, got {d}")));
                    }
                    let d = Some(std::time::Duration::from_secs_f64(d));
                    self.baornn.budget.max_duration = d;
                    self.pso.budget.max_duration = d;
                    self.dls.budget.max_duration = d;
                }
                "obstacles" if !none => {
                    self.obstacles = Some(crate::obstacles::read_obstacles(&value, name)?);
                }
                "clearance" if !none => self.clearance = Some(read_margin(&value, name)?),
                "joint_acceleration" if !none => {
                    let a = match value.extract::<f64>() {
                        Ok(a) => vec![a],
                        Err(_) => read_any_vector(&value, name)?,
                    };
                    check_accelerations(name, &a)?;
                    self.joint_acceleration = Some(a);
                }
                "wheel_acceleration" if !none => {
                    let a = extract_f64(&value, name)?;
                    check_accelerations(name, &[a])?;
                    self.wheel_acceleration = Some(a);
                }
                "joint_jerk" if !none => {
                    let j = match value.extract::<f64>() {
                        Ok(j) => vec![j],
                        Err(_) => read_any_vector(&value, name)?,
                    };
                    check_accelerations(name, &j)?;
                    self.joint_jerk = Some(j);
                }
                "initial_velocity" if !none => {
                    self.initial_velocity = Some(read_any_vector(&value, name)?);
                }
                "rotation_weight" | "posture_weight" | "base_weight" | "axis" | "posture"
                | "max_duration" | "obstacles" | "clearance" | "joint_acceleration"
                | "wheel_acceleration" | "joint_jerk" | "initial_velocity" => {}
                "stall_ticks" if !none => {
                    let ticks = extract_u32(&value, name)?;
                    let stall = StallOptions {
                        ticks,
                        ..self.stall
                    };
                    StallDetector::new(stall).map_err(|_| {
                        value_error(name, format!("must be >= 1 tick, got {ticks}"))
                    })?;
                    self.stall = stall;
                }
                "stall_floor" if !none => {
                    let floor = extract_f64(&value, name)?;
                    let stall = StallOptions {
                        floor,
                        ..self.stall
                    };
                    StallDetector::new(stall).map_err(|_| {
                        value_error(name, format!("must be finite and >= 0 metres, got {floor}"))
                    })?;
                    self.stall = stall;
                }
                "stall_ticks" | "stall_floor" => {}
                "skip_links_without_shapes" => {
                    self.skip_links_without_shapes = value
                        .extract::<bool>()
                        .map_err(|_| type_error(name, "expected a bool"))?;
                }
                "joint_velocity_limits" => {
                    self.joint_velocity_limits = value
                        .extract::<bool>()
                        .map_err(|_| type_error(name, "expected a bool"))?;
                }
                "kappa" => self.baornn.kappa = extract_f64(&value, name)?,
                "c2" => self.baornn.c2 = extract_f64(&value, name)?,
                "step_rule" => {
                    self.baornn.step_rule = match extract_str(&value, name)?.as_str() {
                        "sqrt" => StepRule::Sqrt,
                        "linear" => StepRule::Linear,
                        other => {
                            return Err(value_error(
                                name,
                                format!("expected \"sqrt\" or \"linear\", got {other:?}"),
                            ))
                        }
                    }
                }
                "iteration_scaling" => {
                    self.baornn.iteration_scaling = match extract_str(&value, name)?.as_str() {
                        "inverse_sqrt" => IterationScaling::InverseSqrt,
                        "inverse" => IterationScaling::Inverse,
                        "none" => IterationScaling::None,
                        other => {
                            return Err(value_error(
                                name,
                                format!(
                                "expected \"inverse_sqrt\", \"inverse\" or \"none\", got {other:?}"
                            ),
                            ))
                        }
                    }
                }
                "max_evaluations" => {
                    self.baornn.budget.max_evaluations = if none {
                        None
                    } else {
                        Some(extract_u32(&value, name)?)
                    }
                }
                "swarm_size" => {
                    self.pso.swarm_size = if none {
                        None
                    } else {
                        Some(extract_u32(&value, name)? as usize)
                    }
                }
                "max_iterations" => {
                    if iterations_given {
                        return Err(value_error(
                            name,
                            "give either `iterations` or `max_iterations` for pso, not both",
                        ));
                    }
                    self.pso.max_iterations = if none {
                        None
                    } else {
                        Some(extract_u32(&value, name)?)
                    }
                }
                "inertia_min" => self.pso.inertia_min = extract_f64(&value, name)?,
                "inertia_max" => self.pso.inertia_max = extract_f64(&value, name)?,
                "self_weight" => self.pso.self_weight = extract_f64(&value, name)?,
                "social_weight" => self.pso.social_weight = extract_f64(&value, name)?,
                "min_neighbors_fraction" => {
                    self.pso.min_neighbors_fraction = extract_f64(&value, name)?
                }
                "stall_iterations" => self.pso.stall_iterations = extract_u32(&value, name)?,
                "function_tolerance" => self.pso.function_tolerance = extract_f64(&value, name)?,
                "damping" => self.dls.damping = extract_f64(&value, name)?,
                "min_damping" => self.dls.min_damping = extract_f64(&value, name)?,
                "singular_threshold" => self.dls.singular_threshold = extract_f64(&value, name)?,
                "max_error_step" => self.dls.max_error_step = extract_f64(&value, name)?,
                "max_rotation_step" => self.dls.max_rotation_step = extract_f64(&value, name)?,
                "influence_distance" => self.dls.influence_distance = extract_f64(&value, name)?,
                "damper_gain" => self.dls.damper_gain = extract_f64(&value, name)?,
                _ => unknown.push(key.clone()),
            }
        }
        if !unknown.is_empty() {
            let mut known: Vec<&str> = COMMON_PARAMS.iter().chain(own).copied().collect();
            known.sort_unstable();
            return Err(value_error(
                &unknown.join(", "),
                format!(
                    "unknown parameter(s) for solver {:?} (known: iterations, {})",
                    self.kind.name(),
                    known.join(", ")
                ),
            ));
        }
        Ok(())
    }

    /// The same config with `state_tolerance=` (finite, >= 0, rad or m).
    pub(crate) fn with_state_tolerance(mut self, tolerance: f64) -> PyResult<Self> {
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(value_error(
                "state_tolerance",
                format!("must be finite and >= 0 (rad or m), got {tolerance}"),
            ));
        }
        self.state_tolerance = tolerance;
        Ok(self)
    }

    /// The tracking problem for `robot`.
    pub(crate) fn problem(&self, py_robot: &PyMobileManipulator) -> PyResult<Problem> {
        let robot = &py_robot.inner;
        let problem = TrackingProblem::new(robot.clone(), self.ts)
            .and_then(|p| p.with_state_tolerance(self.state_tolerance))
            .map_err(|e| core_error("ts", e))?;
        let a = &self.objective;
        let mut o = Objective::default().with_orientation_mode(a.task);
        if let Some(w) = a.rotation_weight {
            o = o
                .with_rotation_weight(w)
                .map_err(|e| core_error("rotation_weight", e))?;
        }
        if let Some(axis) = a.axis {
            o = o
                .with_tool_axis(Vector3::from(axis))
                .map_err(|e| core_error("axis", e))?;
        }
        if let Some(p) = &a.posture {
            let dof = robot.dof();
            if p.len() != dof {
                return Err(value_error(
                    "posture",
                    format!("expected {dof} joint values, got {}", p.len()),
                ));
            }
            let mut nominal = [0.0; CAPACITY];
            nominal[..dof].copy_from_slice(p);
            o = o
                .with_posture(nominal, a.posture_weight)
                .map_err(|e| core_error("posture", e))?;
        } else if a.posture_weight > 0.0 {
            return Err(value_error(
                "posture_weight",
                "needs posture= (the nominal joints)",
            ));
        }
        o = o
            .with_base_weight(a.base_weight)
            .map_err(|e| core_error("base_weight", e))?;
        let problem = problem
            .with_joint_velocity_limits(self.joint_velocity_limits)
            .with_objective(o);
        let problem = self.with_acceleration(robot, problem)?;
        self.with_clearance(py_robot, problem)
    }

    /// The problem with the limits of `joint_acceleration=` / `wheel_acceleration=`, if any
    /// (the one not given is unlimited: [`Self::with_default_limits`] fills both unless the
    /// preset is the paper's), and of `joint_jerk=`, which needs a finite joint limit.
    fn with_acceleration(
        &self,
        robot: &MobileManipulator<CAPACITY>,
        problem: Problem,
    ) -> PyResult<Problem> {
        let dof = robot.dof();
        let per_joint = |name: &str, values: &[f64]| -> PyResult<[f64; CAPACITY]> {
            let mut joint = [f64::INFINITY; CAPACITY];
            match values {
                [a] => joint[..dof].fill(*a),
                a if a.len() == dof => joint[..dof].copy_from_slice(a),
                a => {
                    return Err(value_error(
                        name,
                        format!(
                            "expected one value or {dof} (one per joint), got {}",
                            a.len()
                        ),
                    ))
                }
            }
            Ok(joint)
        };
        let joint = match self.joint_acceleration.as_deref() {
            None => [f64::INFINITY; CAPACITY],
            Some(a) => per_joint("joint_acceleration", a)?,
        };
        let wheel = self.wheel_acceleration.unwrap_or(f64::INFINITY);
        let unlimited_joints = joint[..dof].iter().all(|a| *a == f64::INFINITY);
        if self.joint_jerk.is_some() && unlimited_joints {
            return Err(value_error(
                "joint_jerk",
                "needs finite joint_acceleration= (the jerk limit bounds the change of the \
                 joint accelerations, which only acceleration limits bound; preset=\"paper\" \
                 and inf have none)",
            ));
        }
        // inf everywhere (or none given, the paper preset) is no limit at all: the problem
        // without them, bit for bit.
        if unlimited_joints && wheel == f64::INFINITY {
            return Ok(problem);
        }
        let limits = AccelerationLimits::new(joint, wheel).map_err(|e| core_error("params", e))?;
        let problem = problem
            .with_acceleration_limits(limits)
            .map_err(|e| core_error("params", e))?;
        let Some(jerk) = self.joint_jerk.as_deref() else {
            return Ok(problem);
        };
        let limits =
            JerkLimits::new(per_joint("joint_jerk", jerk)?).map_err(|e| core_error("params", e))?;
        problem
            .with_jerk_limits(limits)
            .map_err(|e| core_error("params", e))
    }

    /// Fills the acceleration limits not given with the defaults for `robot`
    /// ([`AccelerationLimits::default_for`], the built-in iiwa14's joints
    /// [`capped`](AccelerationLimits::capped) at what their drives can give,
    /// [`IIWA14_MAX_ACCELERATION`], for BAORNN [`BAORNN_DRIVE_SHARE`] of it): executable
    /// commands unless asked otherwise.
    /// `preset="paper"` keeps the paper's constraint set, which has none.
    pub(crate) fn with_default_limits(mut self, py_robot: &PyMobileManipulator) -> Self {
        if self.preset.is_none() {
            let robot = &py_robot.inner;
            let mut defaults = AccelerationLimits::<CAPACITY>::default_for(robot.base());
            if py_robot.is_builtin_iiwa14() {
                let share = match self.kind {
                    SolverKind::Baornn => BAORNN_DRIVE_SHARE,
                    _ => 1.0,
                };
                defaults = defaults.capped(&IIWA14_MAX_ACCELERATION.map(|c| c * share));
            }
            self.joint_acceleration
                .get_or_insert_with(|| defaults.joint[..robot.dof()].to_vec());
            self.wheel_acceleration.get_or_insert(defaults.wheel);
        }
        self
    }

    /// The run's initial velocity for `robot` (at rest without `initial_velocity=`).
    pub(crate) fn initial_velocity(
        &self,
        robot: &MobileManipulator<CAPACITY>,
    ) -> PyResult<Motion<CAPACITY>> {
        match &self.initial_velocity {
            None => Ok(Motion::REST),
            Some(v) => read_motion(robot, v, "initial_velocity"),
        }
    }

    /// The problem with the clearance constraint of `obstacles=` / `clearance=`, if given.
    fn with_clearance(&self, robot: &PyMobileManipulator, problem: Problem) -> PyResult<Problem> {
        let Some(obstacles) = &self.obstacles else {
            if self.clearance.is_some() {
                return Err(value_error(
                    "clearance",
                    "needs obstacles= (a list of shapes)",
                ));
            }
            return Ok(problem);
        };
        let without = &robot.collision.without;
        if !without.is_empty() && !self.skip_links_without_shapes {
            return Err(value_error(
                "obstacles",
                format!(
                    "links {without:?} have only mesh collision geometry and no shape, so the \
                     clearance would ignore them; give them shapes (robot.with_chain_capsules(\
                     radius=0.05) puts a capsule along each segment of the chain, \
                     robot.with_collision_shapes({{link: [Sphere or Capsule, ...]}}) sets \
                     them by link), or pass skip_links_without_shapes=True to check the other \
                     shapes only"
                ),
            ));
        }
        let model = crate::obstacles::robot_model(
            &robot.collision.model,
            &robot.collision.without,
            "obstacles",
        )?
            .resized()
            .map_err(|_| {
                value_error(
                    "obstacles",
                    format!(
                        "this robot has {} collision shapes, over the {CLEARANCE_SHAPES} a \
                         clearance constraint holds; use fewer: replace a link's shapes by \
                         one that covers them (robot.with_collision_shapes({{link: [Capsule(...)]}})), \
                         or remove those of links obstacles cannot reach ({{link: []}}); \
                         robot.collision_shapes lists them by link",
                        robot.collision.model.len()
                    ),
                )
            })?;
        let set = crate::obstacles::obstacle_set(obstacles, "obstacles")?;
        let margin = self.clearance.unwrap_or(0.0);
        let constraint =
            ClearanceConstraint::new(model, set, margin).map_err(|e| core_error("clearance", e))?;
        problem
            .with_clearance(constraint)
            .map_err(|e| core_error("obstacles", e))
    }

    /// A fresh solver seeded with `self.seed`.
    pub(crate) fn solver(&self) -> PyResult<Solver> {
        Ok(match self.kind {
            SolverKind::Baornn => Solver::Baornn(
                Baornn::new(self.baornn, self.seed).map_err(|e| core_error("params", e))?,
            ),
            SolverKind::Pso => Solver::Pso(Box::new(
                Pso::new(self.pso, self.seed).map_err(|e| core_error("params", e))?,
            )),
            SolverKind::Dls => {
                Solver::Dls(Dls::new(self.dls).map_err(|e| core_error("params", e))?)
            }
        })
    }

    /// The effective parameters as a dict (for `Controller.params` and the run tables).
    pub(crate) fn to_dict<'py>(&self, py: Python<'py>, dof: usize) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("solver", self.kind.name())?;
        d.set_item("ts", self.ts)?;
        d.set_item("seed", self.seed)?;
        d.set_item("preset", self.preset)?;
        d.set_item("joint_velocity_limits", self.joint_velocity_limits)?;
        d.set_item("joint_acceleration", self.joint_acceleration.clone())?;
        d.set_item("stall_ticks", self.stall.ticks)?;
        d.set_item("stall_floor", self.stall.floor)?;
        d.set_item("wheel_acceleration", self.wheel_acceleration)?;
        d.set_item("joint_jerk", self.joint_jerk.clone())?;
        d.set_item("state_tolerance", self.state_tolerance)?;
        match self.kind {
            SolverKind::Baornn => {
                let p = &self.baornn;
                d.set_item("iterations", p.iterations)?;
                d.set_item("kappa", p.kappa)?;
                d.set_item("c2", p.c2)?;
                d.set_item(
                    "step_rule",
                    match p.step_rule {
                        StepRule::Sqrt => "sqrt",
                        StepRule::Linear => "linear",
                    },
                )?;
                d.set_item(
                    "iteration_scaling",
                    match p.iteration_scaling {
                        IterationScaling::InverseSqrt => "inverse_sqrt",
                        IterationScaling::Inverse => "inverse",
                        IterationScaling::None => "none",
                    },
                )?;
                d.set_item("max_evaluations", p.budget.max_evaluations)?;
            }
            SolverKind::Pso => {
                let p = &self.pso;
                let nvars = dof + 3;
                d.set_item("swarm_size", p.swarm_size_for(nvars))?;
                d.set_item("max_iterations", p.max_iterations_for(nvars))?;
                d.set_item("inertia_min", p.inertia_min)?;
                d.set_item("inertia_max", p.inertia_max)?;
                d.set_item("self_weight", p.self_weight)?;
                d.set_item("social_weight", p.social_weight)?;
                d.set_item("min_neighbors_fraction", p.min_neighbors_fraction)?;
                d.set_item("stall_iterations", p.stall_iterations)?;
                d.set_item("function_tolerance", p.function_tolerance)?;
            }
            SolverKind::Dls => {
                let p = &self.dls;
                d.set_item("iterations", p.iterations)?;
                d.set_item("damping", p.damping)?;
                d.set_item("min_damping", p.min_damping)?;
                d.set_item("singular_threshold", p.singular_threshold)?;
                d.set_item("max_error_step", p.max_error_step)?;
                d.set_item("max_rotation_step", p.max_rotation_step)?;
                d.set_item("influence_distance", p.influence_distance)?;
                d.set_item("damper_gain", p.damper_gain)?;
            }
        }
        self.task_into(&d)?;
        self.obstacles_into(&d)?;
        Ok(d)
    }

    /// The task keywords into `d`, as given or as the objective takes them by default, so
    /// that a run says what it optimised.
    fn task_into(&self, d: &Bound<'_, PyDict>) -> PyResult<()> {
        let a = &self.objective;
        d.set_item(
            "task",
            match a.task {
                OrientationMode::Position => "position",
                OrientationMode::Pose => "pose",
                OrientationMode::Axis => "axis",
            },
        )?;
        let default = Objective::default();
        d.set_item(
            "rotation_weight",
            a.rotation_weight.unwrap_or(default.rotation_weight()),
        )?;
        let axis = a.axis.unwrap_or_else(|| {
            let z = default.tool_axis();
            [z.x, z.y, z.z]
        });
        d.set_item("axis", axis.to_vec())?;
        d.set_item("posture", a.posture.clone())?;
        d.set_item("posture_weight", a.posture_weight)?;
        d.set_item("base_weight", a.base_weight)?;
        // All three solvers hold the same budget (one keyword sets it).
        d.set_item(
            "max_duration",
            self.baornn.budget.max_duration.map(|t| t.as_secs_f64()),
        )?;
        Ok(())
    }

    /// `obstacles` (None, or one dict per obstacle: see `obstacle_dict`) and `clearance`
    /// (the margin, metres; None when no constraint) into `d`.
    fn obstacles_into(&self, d: &Bound<'_, PyDict>) -> PyResult<()> {
        let py = d.py();
        match &self.obstacles {
            None => {
                d.set_item("obstacles", py.None())?;
                d.set_item("clearance", py.None())?;
            }
            Some(list) => {
                let dicts = list
                    .iter()
                    .map(|o| crate::obstacles::obstacle_dict(py, o))
                    .collect::<PyResult<Vec<_>>>()?;
                d.set_item("obstacles", dicts)?;
                d.set_item("clearance", self.clearance.unwrap_or(0.0))?;
                d.set_item("skip_links_without_shapes", self.skip_links_without_shapes)?;
            }
        }
        Ok(())
    }
}

/// Every acceleration limit positive (`inf` for none), or a `ValueError` naming `name`.
fn check_accelerations(name: &str, values: &[f64]) -> PyResult<()> {
    match values.iter().find(|a| a.is_nan() || **a <= 0.0) {
        Some(a) => Err(value_error(
            name,
            format!("every limit must be > 0 (inf for none), got {a}"),
        )),
        None => Ok(()),
    }
}

/// A velocity of `robot` from `values`: [base command (k), joint velocities (m)] like the
/// state's layout (k = 2 wheel speeds for a cart, 3 body velocity for an omnidirectional
/// base, 1 carriage speed for a rail, 0 for a fixed one), or the m joint velocities alone (base at rest).
pub(crate) fn read_motion(
    robot: &MobileManipulator<CAPACITY>,
    values: &[f64],
    name: &str,
) -> PyResult<Motion<CAPACITY>> {
    let dof = robot.dof();
    let base = robot.base();
    let k = base.columns();
    let (command, joints) = if values.len() == dof + k {
        values.split_at(k)
    } else if values.len() == dof {
        (&values[..0], values)
    } else {
        return Err(value_error(
            name,
            format!(
                "expected {} values (base command, then joint velocities) or {dof} (joint \
                 velocities, base at rest), got {}",
                dof + k,
                values.len()
            ),
        ));
    };
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(value_error(name, format!("must be finite, got {v}")));
    }
    let mut joint_velocities = [0.0; CAPACITY];
    joint_velocities[..dof].copy_from_slice(joints);
    let base_command = if command.is_empty() {
        BaseCommand::None
    } else {
        match base {
            Base::DiffDrive(_) => BaseCommand::Wheels(WheelSpeeds {
                left: command[0],
                right: command[1],
            }),
            Base::Omni(_) => BaseCommand::Body(BodyVelocity {
                vx: command[0],
                vy: command[1],
                omega: command[2],
            }),
            Base::Rail(_) => BaseCommand::Rail(command[0]),
            Base::Fixed => BaseCommand::None,
        }
    };
    Ok(Motion::new(joint_velocities, base_command))
}

/// A velocity as the flat vector [`read_motion`] reads (base command first).
pub(crate) fn motion_values(
    robot: &MobileManipulator<CAPACITY>,
    motion: &Motion<CAPACITY>,
) -> Vec<f64> {
    let k = robot.base().columns();
    let (command, n) = motion.base_command.values();
    let mut out = if n == k {
        command[..k].to_vec()
    } else {
        vec![0.0; k]
    };
    out.extend_from_slice(&motion.joint_velocities[..robot.dof()]);
    out
}
