//! Python bindings of baornn: the extension module `baornn._baornn`.
//!
//! The Python package `baornn` (in `python/baornn`) re-exports everything here and adds the
//! plotting and the paper reproduction in pure Python. Every argument is checked on the way
//! in: bad input raises `ValueError`/`TypeError` naming the argument, never a Rust panic.

use pyo3::prelude::*;

mod args;
mod base;
mod batch;
mod collision;
mod controller;
mod convert;
mod many;
mod obstacles;
mod robot;
mod run;
mod solver;
mod step_result;
mod tracking;
mod trajectory;

pub use base::{PyDiffDriveCart, PyFixedBase, PyMecanumWheels, PyOmniBase, PyRailBase};
pub use controller::PyController;
pub use many::track_many;
pub use obstacles::{iiwa14_collision_shapes, PyBox, PyCapsule, PyCylinder, PyHalfSpace, PySphere};
pub use robot::{clearance, iiwa14, PyMobileManipulator, CAPACITY, STATE_TOLERANCE};
pub use run::PyRun;
pub use solver::{SOLVERS, SWARM_CAPACITY};
pub use step_result::PyStepResult;
pub use tracking::track;
pub use trajectory::{paper_trajectories, PyTrajectory};

pyo3::create_exception!(
    baornn,
    UrdfError,
    pyo3::exceptions::PyValueError,
    "A robot description (URDF) that cannot be read: the message names the file, joint or element."
);

pyo3::create_exception!(
    baornn,
    BaseDetectionWarning,
    pyo3::exceptions::PyUserWarning,
    "base=\"auto\" gave a fixed base to a robot description with continuous joints below its base link: the message lists them and says how to force a kind."
);

/// The extension module.
#[pymodule]
fn _baornn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("UrdfError", m.py().get_type::<UrdfError>())?;
    m.add(
        "BaseDetectionWarning",
        m.py().get_type::<BaseDetectionWarning>(),
    )?;
    m.add("CAPACITY", CAPACITY)?;
    m.add("SWARM_CAPACITY", SWARM_CAPACITY)?;
    m.add("SOLVERS", SOLVERS.to_vec())?;
    m.add("STATE_TOLERANCE", STATE_TOLERANCE)?;
    m.add_class::<PyDiffDriveCart>()?;
    m.add_class::<PyFixedBase>()?;
    m.add_class::<PyOmniBase>()?;
    m.add_class::<PyRailBase>()?;
    m.add_class::<PyMecanumWheels>()?;
    m.add_class::<PyMobileManipulator>()?;
    m.add_class::<PyTrajectory>()?;
    m.add_class::<PyController>()?;
    m.add_class::<PyStepResult>()?;
    m.add_class::<PyRun>()?;
    m.add_function(wrap_pyfunction!(iiwa14, m)?)?;
    m.add_function(wrap_pyfunction!(paper_trajectories, m)?)?;
    m.add_function(wrap_pyfunction!(track, m)?)?;
    m.add_class::<PySphere>()?;
    m.add_class::<PyCapsule>()?;
    m.add_class::<PyBox>()?;
    m.add_class::<PyCylinder>()?;
    m.add_class::<PyHalfSpace>()?;
    m.add_function(wrap_pyfunction!(clearance, m)?)?;
    m.add_function(wrap_pyfunction!(iiwa14_collision_shapes, m)?)?;
    m.add_function(wrap_pyfunction!(track_many, m)?)?;
    Ok(())
}
