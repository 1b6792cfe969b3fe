//! `track_many`: many `track` runs at once, in parallel on the machine's cores (rayon), the
//! GIL released. Each run is the very `TrackJob` a `track` call builds, so the `Run`s equal
//! those of the same `track` calls one by one, bit for bit (only `wall_time` differs).

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyInt};
use rayon::prelude::*;

use crate::args::{type_error, value_error};
use crate::robot::PyMobileManipulator;
use crate::run::PyRun;
use crate::solver::extract_seed;
use crate::tracking::{TrackArgs, TrackDone, TrackJob};
use crate::trajectory::PyTrajectory;

/// One argument of `track_many`: a single item or a sequence of them.
fn items<'py>(
    obj: &Bound<'py, PyAny>,
    single: bool,
    name: &str,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    if single {
        return Ok(vec![obj.clone()]);
    }
    let iter = obj.try_iter().map_err(|_| {
        type_error(
            name,
            format!(
                "expected one value or a sequence of them, got {}",
                obj.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ),
        )
    })?;
    let items: Vec<_> = iter.collect::<PyResult<_>>()?;
    if items.is_empty() {
        return Err(value_error(name, "the batch is empty"));
    }
    Ok(items)
}

/// The error of item `i` of `name`, with the item named and its type kept.
fn item_error(py: Python<'_>, name: &str, i: usize, e: PyErr) -> PyErr {
    let message = e.value(py).to_string();
    let message = message
        .split_once(": ")
        .map_or(message.as_str(), |(_, m)| m);
    if e.is_instance_of::<PyTypeError>(py) {
        type_error(&format!("{name}[{i}]"), message)
    } else {
        value_error(&format!("{name}[{i}]"), message)
    }
}

/// Runs `track(robot, trajectory, seed=seed, **kwargs)` for every pair of `trajectories`
/// and `seeds` in parallel (Rust threads, GIL released) and returns the `Run`s in order.
///
/// `trajectories` is one `Trajectory` or a sequence of them, `seeds` one int or a sequence
/// of them; a single one is paired with every item of the other, otherwise both have the
/// same length. The keyword arguments are `track`'s. Every argument is checked before any
/// run starts.
#[pyfunction]
#[pyo3(signature = (robot, trajectories, seeds, duration=20.0, solver=None, ts=0.01, iterations=None, preset=None, state=None, state_tolerance=1e-6, **params))]
#[allow(clippy::too_many_arguments)]
pub fn track_many(
    py: Python<'_>,
    robot: &Bound<'_, PyMobileManipulator>,
    trajectories: &Bound<'_, PyAny>,
    seeds: &Bound<'_, PyAny>,
    duration: f64,
    solver: Option<&Bound<'_, PyAny>>,
    ts: f64,
    iterations: Option<&Bound<'_, PyAny>>,
    preset: Option<&str>,
    state: Option<&Bound<'_, PyAny>>,
    state_tolerance: f64,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<PyRun>> {
    let paths = items(
        trajectories,
        trajectories.is_instance_of::<PyTrajectory>(),
        "trajectories",
    )?;
    let paths: Vec<Bound<'_, PyTrajectory>> = paths
        .iter()
        .enumerate()
        .map(|(i, t)| {
            t.cast::<PyTrajectory>()
                .cloned()
                .map_err(|_| type_error(&format!("trajectories[{i}]"), "expected a Trajectory"))
        })
        .collect::<PyResult<_>>()?;
    let seeds = items(seeds, seeds.is_instance_of::<PyInt>(), "seeds")?;
    for (i, s) in seeds.iter().enumerate() {
        extract_seed(s).map_err(|e| item_error(py, "seeds", i, e))?;
    }
    let n = paths.len().max(seeds.len());
    if ![1, n].contains(&paths.len()) || ![1, n].contains(&seeds.len()) {
        return Err(value_error(
            "seeds",
            format!(
                "{} trajectories and {} seeds do not pair up (give one of either, or as many \
                 of both)",
                paths.len(),
                seeds.len()
            ),
        ));
    }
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
    let pick = |len: usize, i: usize| if len == 1 { 0 } else { i };
    let jobs: Vec<TrackJob> = (0..n)
        .map(|i| {
            TrackJob::new(
                robot,
                &paths[pick(paths.len(), i)],
                &seeds[pick(seeds.len(), i)],
                &args,
            )
        })
        .collect::<PyResult<_>>()?;
    let done: Vec<TrackDone> = py.detach(move || jobs.into_par_iter().map(TrackJob::run).collect());
    done.into_iter().map(|d| d.into_run(py)).collect()
}
