//! Pickling a robot: what it was built from, and the arguments `baornn._pickle.rebuild_robot`
//! rebuilds it from (so that it goes to a Dask or Ray worker).

use mm_kinematics::{Base, BaseKind, BaseOptions, RigidTransform};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::PyMobileManipulator;
use crate::base::base_object;
use crate::collision::replacements_object;

/// The description a robot was built from: what `__reduce__` hands to the unpickler.
#[derive(Clone)]
pub(crate) enum RobotSource {
    /// `iiwa14(base=..., mount=...)`.
    Iiwa14 { base: Base, mount: RigidTransform },
    /// `from_urdf` on the URDF text itself, so that a worker without the file rebuilds the
    /// same robot.
    Urdf {
        xml: String,
        tip_link: String,
        base_link: Option<String>,
        options: BaseOptions,
        replace: Option<Base>,
    },
    /// A URDF file that could not be read back after loading; pickling says so.
    Unreadable(String),
}

fn base_kind_name(kind: BaseKind) -> &'static str {
    match kind {
        BaseKind::Auto => "auto",
        BaseKind::Fixed => "fixed",
        BaseKind::DiffDrive => "diff_drive",
        BaseKind::Omni => "omni",
    }
}

/// `MobileManipulator.__reduce__` (see its documentation there).
pub(super) fn reduce<'py>(
    slf: &Bound<'py, PyMobileManipulator>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
    let py = slf.py();
    let me = slf.get();
    let rebuild = py.import("baornn._pickle")?.getattr("rebuild_robot")?;
    let matrix = |t: &RigidTransform| -> Vec<Vec<f64>> {
        let (r, p) = (&t.rotation, &t.translation);
        let mut rows: Vec<Vec<f64>> = (0..3)
            .map(|i| vec![r[(i, 0)], r[(i, 1)], r[(i, 2)], p[i]])
            .collect();
        rows.push(vec![0.0, 0.0, 0.0, 1.0]);
        rows
    };
    let tool = me.tool.as_ref().map(matrix);
    // The shapes `with_collision_shapes` set and the self-collision gap (0: none).
    let collision = match &me.collision.replaced {
        None => None,
        Some(replaced) => Some((
            replacements_object(py, replaced)?,
            me.collision.gap.unwrap_or(0),
        )),
    };
    let args = match &me.source {
        RobotSource::Iiwa14 { base, mount } => (
            "iiwa14",
            base_object(py, base)?,
            matrix(mount),
            tool,
            collision,
        )
            .into_pyobject(py)?,
        RobotSource::Urdf {
            xml,
            tip_link,
            base_link,
            options,
            replace,
        } => {
            let base: Py<PyAny> = match replace {
                Some(b) => base_object(py, b)?,
                None => base_kind_name(options.kind)
                    .into_pyobject(py)?
                    .into_any()
                    .unbind(),
            };
            let overrides = pyo3::types::PyDict::new(py);
            overrides.set_item("wheel_radius", options.wheel_radius)?;
            overrides.set_item("half_track", options.half_track)?;
            overrides.set_item("offset", options.offset)?;
            overrides.set_item("max_wheel_speed", options.max_wheel_speed)?;
            overrides.set_item(
                "max_body_velocity",
                options.max_body_velocity.map(|[a, b, c]| (a, b, c)),
            )?;
            (
                "urdf",
                (
                    xml.as_str(),
                    tip_link.as_str(),
                    base_link.as_deref(),
                    base,
                    overrides,
                ),
                tool,
                collision,
            )
                .into_pyobject(py)?
        }
        RobotSource::Unreadable(why) => {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "this MobileManipulator cannot be pickled: its URDF {why}"
            )))
        }
    };
    Ok((rebuild, PyTuple::new(py, [args])?))
}
