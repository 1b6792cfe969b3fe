//! The robot's collision model, edited: `with_collision_shapes` (shapes set per link) and
//! `with_chain_capsules` (a capsule along each segment of the chain).

use mm_kinematics::collision::{Body, LinkGeometry};
use mm_kinematics::RigidTransform;
use pyo3::prelude::*;
use pyo3::types::PyString;

use super::pickle::RobotSource;
use super::PyMobileManipulator;
use crate::args::{type_error, value_error};
use crate::collision::{model_error, read_gap, read_replacements};
use crate::obstacles::SHAPE_CAPACITY;

/// `MobileManipulator.with_collision_shapes` (see its documentation there).
pub(super) fn with_collision_shapes(
    robot: &PyMobileManipulator,
    shapes: &Bound<'_, PyAny>,
    self_collision: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyMobileManipulator> {
    let replace = read_replacements(shapes)?;
    let gap = match self_collision.filter(|g| !g.is_none()) {
        None => robot.collision.gap,
        Some(g) => read_gap(g)?,
    };
    let iiwa14 = matches!(robot.source, RobotSource::Iiwa14 { .. });
    let collision = robot
        .collision
        .replaced(robot.inner.dof(), &robot.frames, iiwa14, replace, gap)
        .map_err(|e| model_error("shapes", e))?;
    Ok(PyMobileManipulator {
        collision,
        ..robot.clone()
    })
}

/// `MobileManipulator.with_chain_capsules` (see its documentation there).
pub(super) fn with_chain_capsules(
    robot: &PyMobileManipulator,
    radius: &Bound<'_, PyAny>,
) -> PyResult<PyMobileManipulator> {
    let m = robot.inner.dof();
    let radii: Vec<Option<f64>> = if let Ok(r) = radius.extract::<f64>() {
        vec![Some(r); m + 1]
    } else if radius.is_instance_of::<PyString>() {
        return Err(type_error(
            "radius",
            "expected a float or a sequence, got str",
        ));
    } else {
        let items: Vec<Bound<'_, PyAny>> = radius
            .try_iter()
            .map_err(|_| {
                type_error(
                    "radius",
                    "expected a float or a sequence of m + 1 floats (None: no capsule)",
                )
            })?
            .collect::<PyResult<_>>()?;
        if items.len() != m + 1 {
            return Err(value_error(
                "radius",
                format!(
                    "expected one value or {} (one per segment: base to joint 1, ..., \
                     joint {m} to the tip), got {}",
                    m + 1,
                    items.len()
                ),
            ));
        }
        items
            .iter()
            .map(|r| {
                if r.is_none() {
                    Ok(None)
                } else {
                    r.extract::<f64>()
                        .map(Some)
                        .map_err(|_| type_error("radius", "expected floats or None"))
                }
            })
            .collect::<PyResult<_>>()?
    };
    let model = robot
        .inner
        .chain_capsules::<SHAPE_CAPACITY>(|k| radii.get(k).copied().flatten())
        .map_err(|e| value_error("radius", e))?;
    // The link each chain frame is: the first frame of the chain's links on it with no
    // offset (the base link for frame 0, the child of joint k for frame k).
    let chain = &robot.frames[..robot.chain_links.min(robot.frames.len())];
    let link_of = |k: usize| {
        chain
            .iter()
            .find(|(_, frame, offset)| *frame == k && *offset == RigidTransform::IDENTITY)
            .map(|(name, _, _)| name.clone())
    };
    let mut replace: Vec<(String, Vec<LinkGeometry>)> = Vec::new();
    for shape in model.shapes() {
        let k = match shape.body {
            Body::Cart => 0,
            Body::Link(k) => k,
            Body::Tip => m,
        };
        let link = link_of(k).ok_or_else(|| {
            value_error(
                "radius",
                format!("chain frame {k} has no link to carry its capsule"),
            )
        })?;
        match replace.iter_mut().find(|(name, _)| *name == link) {
            Some((_, shapes)) => shapes.push(shape.geometry),
            None => {
                let mut shapes: Vec<LinkGeometry> = robot
                    .collision
                    .shapes
                    .iter()
                    .filter(|(name, _)| *name == link)
                    .map(|(_, g)| *g)
                    .collect();
                shapes.push(shape.geometry);
                replace.push((link, shapes));
            }
        }
    }
    // The chain's other links on a covered frame have no shape of their own (they are
    // mesh-only): an empty replacement keeps it so and takes them off the list.
    let covered: Vec<usize> = (0..=m).filter(|k| radii[*k].is_some()).collect();
    for (name, frame, _) in chain {
        if covered.contains(frame)
            && robot.collision.without.contains(name)
            && !replace.iter().any(|(link, _)| link == name)
        {
            replace.push((name.clone(), Vec::new()));
        }
    }
    let iiwa14 = matches!(robot.source, RobotSource::Iiwa14 { .. });
    let collision = robot
        .collision
        .replaced(m, &robot.frames, iiwa14, replace, robot.collision.gap)
        .map_err(|e| model_error("radius", e))?;
    Ok(PyMobileManipulator {
        collision,
        ..robot.clone()
    })
}
