//! `track`: a whole run in Rust, without the GIL, over the same `SolverConfig` as
//! `Controller`, so that it equals a Python loop of `Controller.step` bit for bit; and the
//! checked job that `track_many` runs on its threads.

use std::time::Instant;

use baornn_core::{Motion, StallDetector, TickRecord, TrackingOptions};
use mm_kinematics::RobotState;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::args::{finite, value_error};
use crate::controller::initial_state;
use crate::robot::{PyMobileManipulator, CAPACITY};
use crate::run::PyRun;
use crate::solver::{core_error, Problem, Solver, SolverConfig};
use crate::trajectory::{Path, PyTrajectory};

type State = RobotState<CAPACITY>;

/// Most ticks one `track` call records: about 2.7 GB of records (272 bytes a tick), well
/// inside the machine's memory, and 28 hours of control at Ts = 0.01 s.
pub const MAX_TICKS: usize = 10_000_000;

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
        .with_state_tolerance(args.state_tolerance)?
        .with_default_limits(robot.get());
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
        // from_solver_args checked the options, so the default is never taken.
        let mut stall = StallDetector::new(self.config.stall).unwrap_or_default();
        let result = self.path.with(|tr| {
            baornn_core::track_detecting(
                problem,
                engine.as_dyn(),
                tr,
                (initial, velocity),
                options,
                &mut stall,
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
