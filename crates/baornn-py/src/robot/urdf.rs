//! A robot from a URDF description (`MobileManipulator.from_urdf`): the arguments read, the
//! loader called once, its errors passed to Python whole.

use std::path::PathBuf;

use mm_kinematics::{Base, BaseKind, BaseOptions, RigidTransform, UrdfRobot};
use pyo3::prelude::*;
use pyo3::types::PyString;

use super::pickle::RobotSource;
use super::PyMobileManipulator;
use crate::args::{read_vector, type_error, value_error};
use crate::base::read_base;
use crate::collision::RobotCollision;
use crate::convert::CAPACITY;
use crate::UrdfError;

enum UrdfSource {
    File(PathBuf),
    Xml(String),
}

/// What `from_urdf` asks of the file's base: its kind and the values that replace the file's.
struct UrdfBaseArgs {
    options: BaseOptions,
    /// A base object given instead of a kind: it replaces the file's base.
    replace: Option<Base>,
}

/// The one place that touches the URDF loader, so that its error text reaches Python whole.
fn load_urdf(
    source: &UrdfSource,
    tip: &str,
    base_link: Option<&str>,
    args: &UrdfBaseArgs,
) -> Result<PyMobileManipulator, String> {
    let parsed = match source {
        UrdfSource::File(path) => {
            UrdfRobot::<CAPACITY>::from_file(path, tip, base_link, &args.options)
        }
        UrdfSource::Xml(xml) => UrdfRobot::<CAPACITY>::from_str(xml, tip, base_link, &args.options),
    }
    .map_err(|e| e.to_string())?;
    let inner = match args.replace {
        Some(base) => parsed.to_robot_on(base),
        None => parsed.to_robot(),
    }
    .map_err(|e| e.to_string())?;
    // Chain frame k of a URDF link is the frame after its k-th movable joint; frame 0 is the
    // base link. `LinkPoses` numbers the same frames, with 0 the arm base (base ∘ mount).
    let frames: Vec<(String, usize, RigidTransform)> = parsed
        .links
        .iter()
        .map(|l| (l.name.clone(), l.frame, l.offset))
        .collect();
    let source = match source {
        UrdfSource::Xml(xml) => Ok(xml.clone()),
        UrdfSource::File(path) => std::fs::read_to_string(path)
            .map_err(|e| format!("{} could not be read back: {e}", path.display())),
    };
    let source = match source {
        Ok(xml) => RobotSource::Urdf {
            xml,
            tip_link: tip.to_owned(),
            base_link: base_link.map(str::to_owned),
            options: args.options,
            replace: args.replace,
        },
        Err(why) => RobotSource::Unreadable(why),
    };
    let file = parsed.collision_shapes().map_err(|e| e.to_string())?;
    let collision = RobotCollision::from_file(
        inner.dof(),
        &frames,
        file.shapes,
        file.links_without_collision,
    )
    .map_err(|e| e.to_string())?;
    // `links` lists the chain's links first, from the base link to the tip.
    let chain_links = parsed
        .link(&parsed.tip_link)
        .map_or(parsed.links.len(), |i| i + 1);
    Ok(PyMobileManipulator {
        inner,
        joint_names: parsed.joint_names,
        frames,
        source,
        tool: None,
        collision,
        base_note: parsed.base_note.as_ref().map(ToString::to_string),
        chain_links,
    })
}

/// `MobileManipulator.from_urdf` (see its documentation there).
#[allow(clippy::too_many_arguments)]
pub(super) fn from_urdf(
    py: Python<'_>,
    path_or_xml: &Bound<'_, PyAny>,
    tip_link: &str,
    base_link: Option<&str>,
    base: Option<&Bound<'_, PyAny>>,
    wheel_radius: Option<f64>,
    half_track: Option<f64>,
    offset: Option<f64>,
    max_wheel_speed: Option<f64>,
    max_body_velocity: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyMobileManipulator> {
    let max_body_velocity = match max_body_velocity.filter(|v| !v.is_none()) {
        None => None,
        Some(v) => {
            let mut limits = [0.0; 3];
            read_vector(v, "max_body_velocity", &mut limits)?;
            Some(limits)
        }
    };
    let mut options = BaseOptions {
        wheel_radius,
        half_track,
        offset,
        max_wheel_speed,
        max_body_velocity,
        ..BaseOptions::default()
    };
    let mut replace = None;
    match base.filter(|b| !b.is_none()) {
        None => {}
        Some(b) => {
            if let Ok(kind) = b.cast::<PyString>() {
                let kind = kind.to_cow()?;
                options.kind = kind.parse::<BaseKind>().map_err(|_| {
                    value_error(
                        "base",
                        format!(
                            "expected \"auto\", \"fixed\", \"diff_drive\", \"omni\" or a base object, got {kind:?}"
                        ),
                    )
                })?;
            } else {
                replace = Some(read_base(b)?);
                options.kind = BaseKind::Fixed;
            }
        }
    }
    let source = if let Ok(s) = path_or_xml.cast::<PyString>() {
        let s = s.to_cow()?;
        if s.trim_start().starts_with('<') {
            UrdfSource::Xml(s.into_owned())
        } else {
            UrdfSource::File(PathBuf::from(&*s))
        }
    } else {
        let path: PathBuf = path_or_xml.extract().map_err(|_| {
            type_error(
                "path_or_xml",
                "expected a str (path or URDF XML) or an os.PathLike",
            )
        })?;
        UrdfSource::File(path)
    };
    let robot = load_urdf(
        &source,
        tip_link,
        base_link,
        &UrdfBaseArgs { options, replace },
    )
    .map_err(UrdfError::new_err)?;
    if let Some(note) = &robot.base_note {
        let category = py.get_type::<crate::BaseDetectionWarning>();
        let message = std::ffi::CString::new(note.as_str())
            .unwrap_or_else(|_| c"base=\"auto\" gave a fixed base".to_owned());
        PyErr::warn(py, &category, &message, 1)?;
    }
    Ok(robot)
}
