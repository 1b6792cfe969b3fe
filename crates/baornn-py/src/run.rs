//! `Run`: a whole tracking run's records as per-tick arrays, and its Table 1 figures.

use baornn_core::{MetricsAccumulator, Motion, TickRecord};
use mm_kinematics::RobotState;
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{array1, array2, finite, value_error};
use crate::base::no_wheels;
use crate::convert::flat_state;
use crate::robot::{PyMobileManipulator, CAPACITY};
use crate::solver::motion_values;
use crate::step_result::stall_names;
use crate::trajectory::PyTrajectory;

type State = RobotState<CAPACITY>;

/// A whole tracking run: per-tick arrays (tick k is stamped t = (k + 1)·ts) and its figures.
#[pyclass(name = "Run", module = "baornn", frozen)]
pub struct PyRun {
    pub(crate) records: Vec<TickRecord<CAPACITY>>,
    pub(crate) dof: usize,
    /// Wall-clock time of the loop in Rust, seconds.
    #[pyo3(get)]
    pub(crate) wall_time: f64,
    /// "baornn", "pso" or "dls".
    #[pyo3(get)]
    pub(crate) solver: &'static str,
    /// Tick period, seconds.
    #[pyo3(get)]
    pub(crate) ts: f64,
    /// Seed of the solver's random stream.
    #[pyo3(get)]
    pub(crate) seed: u64,
    /// The trajectory tracked.
    #[pyo3(get)]
    pub(crate) trajectory: Py<PyTrajectory>,
    /// The robot.
    #[pyo3(get)]
    pub(crate) robot: Py<PyMobileManipulator>,
    pub(crate) params: Py<PyDict>,
    pub(crate) initial: State,
    pub(crate) clearance: Option<Vec<f64>>,
    pub(crate) initial_velocity: Motion<CAPACITY>,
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
    d.set_item(format!("{prefix}mean_g"), s.mean_position_error)?;
    d.set_item(format!("{prefix}mean_ex"), s.mean_abs_error[0])?;
    d.set_item(format!("{prefix}mean_ey"), s.mean_abs_error[1])?;
    d.set_item(format!("{prefix}mean_ez"), s.mean_abs_error[2])?;
    d.set_item(format!("{prefix}max_g"), s.max_position_error)?;
    d.set_item(format!("{prefix}rms_g"), s.rms_position_error)?;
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

    /// The tip position error g = ‖F(Θ) − x_r‖ per tick (n,), metres, whatever the task: the
    /// paper's g, what Table 1 averages. The objective of a pose or axis task is `task_value`.
    #[getter]
    fn position_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.records.iter().map(|r| r.position_error).collect();
        PyArray1::from_vec(py, v)
    }

    /// Deprecated name of `position_error` (a `DeprecationWarning`): it read as the task's
    /// objective, which `task_value` is.
    #[getter]
    fn objective<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyDeprecationWarning>(),
            c"Run.objective is deprecated: it is the tip position error, use Run.position_error \
              (Run.task_value is the value of the task's objective)",
            1,
        )?;
        Ok(self.position_error(py))
    }

    /// The task value per tick (n,): the objective the solver minimised (the task's:
    /// position, pose or axis, with its posture and base terms), as `StepResult.objective`
    /// and `StepResult.task_value` give it for one tick; equal to `position_error` for the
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
    /// velocity (vx, vy, omega; k = 3) for an omnidirectional base, the carriage speed (k = 1,
    /// m/s) for a rail, (n, 0) for a fixed base.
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
