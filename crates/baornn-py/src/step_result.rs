//! `StepResult`: what one `Controller.step` produced, with the names of its active limits
//! and of what holds a stalled robot (which `Run` lists per tick too).

use baornn_core::{Stall, TickOutcome, TickStatus};
use mm_kinematics::{BaseCommand, RobotState};
use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{array1, value_error};
use crate::base::{command_values, no_wheels};
use crate::convert::flat_state;
use crate::robot::{PyMobileManipulator, CAPACITY};

type State = RobotState<CAPACITY>;

/// The outcome of one `Controller.step`.
#[pyclass(name = "StepResult", module = "baornn", frozen)]
pub struct PyStepResult {
    pub(crate) state: State,
    pub(crate) dof: usize,
    pub(crate) tip: Vector3<f64>,
    /// The value of the objective the solver minimised (the task's: `task_value`) at the new
    /// state; for the position task the position error g = ‖target − F(state)‖, metres.
    #[pyo3(get)]
    pub(crate) objective: f64,
    /// ‖target − F(state)‖ after the tick, metres, whatever the task.
    #[pyo3(get)]
    pub(crate) position_error: f64,
    /// Objective evaluations (forward-kinematics calls) the tick used.
    #[pyo3(get)]
    pub(crate) evaluations: u32,
    /// Solver iterations the tick ran.
    #[pyo3(get)]
    pub(crate) iterations: u32,
    pub(crate) command: BaseCommand,
    pub(crate) joint_velocities: [f64; CAPACITY],
    pub(crate) tick_status: TickStatus,
    /// Clearance (m) of the new state to the obstacles of this tick (see `Run.clearance`);
    /// None without `obstacles=`.
    #[pyo3(get)]
    pub(crate) clearance: Option<f64>,
    pub(crate) outcome: TickOutcome<CAPACITY>,
    pub(crate) from: State,
    pub(crate) ts: f64,
    pub(crate) robot: Py<PyMobileManipulator>,
    pub(crate) stall: Option<Stall<CAPACITY>>,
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
