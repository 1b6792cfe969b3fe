//! Building the chain: the path of joints from base to tip, their origins, axes and limits.

use std::collections::HashMap;

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::error::{KindResult, LinkRole, UrdfErrorKind};
use super::numbers::{optional_numbers, Site};
use super::scan::{missing_velocity, scan, Document, Element, RawJoint};
use super::UrdfChain;
use crate::chain::ChainBuilder;
use crate::error::ModelError;
use crate::joint::{Joint, JointKind};
use crate::math::RigidTransform;

pub(super) fn parse_chain<const N: usize>(
    xml: &str,
    base_link: &str,
    tip_link: &str,
) -> KindResult<UrdfChain<N>> {
    let doc = scan(xml)?;
    let chain = chain_of(&doc, base_link, tip_link)?;
    // Last, so that errors in the chain itself are reported with their lines first.
    check_with_urdf_rs(xml)?;
    Ok(chain)
}

/// urdf-rs's pass over the whole document: a file accepted here is one the standard Rust
/// URDF parser accepts too.
pub(super) fn check_with_urdf_rs(xml: &str) -> KindResult<()> {
    urdf_rs::read_from_string(xml)
        .map(|_| ())
        .map_err(|e| UrdfErrorKind::InvalidUrdf {
            message: e.to_string(),
        })
}

/// The chain from `base_link` to `tip_link` of a scanned document.
pub(super) fn chain_of<const N: usize>(
    doc: &Document,
    base_link: &str,
    tip_link: &str,
) -> KindResult<UrdfChain<N>> {
    let path = find_path(doc, base_link, tip_link)?;

    // Types first, so that the count below is of joints that could be built.
    let mut movable = 0;
    for j in &path {
        match j.joint_type.as_str() {
            "revolute" | "continuous" | "prismatic" => movable += 1,
            "fixed" => {}
            other => {
                return Err(UrdfErrorKind::UnsupportedJoint {
                    line: j.line,
                    joint: j.name.clone(),
                    joint_type: other.to_owned(),
                })
            }
        }
    }
    if movable == 0 {
        return Err(UrdfErrorKind::NoMovableJoints {
            base: base_link.to_owned(),
            tip: tip_link.to_owned(),
        });
    }
    if movable > N {
        return Err(UrdfErrorKind::TooManyJoints {
            capacity: N,
            found: movable,
        });
    }

    let mut builder = ChainBuilder::<N>::new();
    let mut names = Vec::with_capacity(movable);
    let mut lines = Vec::with_capacity(movable);
    for j in &path {
        let origin = joint_origin(j, doc.version)?;
        let axis = optional_numbers::<3>(j.axis.as_ref(), &j.name, "axis", "xyz")?;
        let kind = match j.joint_type.as_str() {
            "revolute" => JointKind::Revolute,
            "continuous" => JointKind::Continuous,
            "prismatic" => JointKind::Prismatic,
            _ => {
                // A fixed joint: its axis and limits are unused, but a broken number there
                // still means a broken file.
                limits(j, doc.version, false)?;
                builder.fixed(origin);
                continue;
            }
        };
        if let Some(m) = &j.mimic {
            return Err(UrdfErrorKind::MimicJoint {
                line: m.line,
                joint: j.name.clone(),
                mimics: m.get("joint").unwrap_or_default().to_owned(),
            });
        }
        let (lower, upper, velocity) = limits(j, doc.version, kind != JointKind::Continuous)?;
        // The URDF default axis is x.
        let axis = Vector3::from(axis.unwrap_or([1.0, 0.0, 0.0]));
        let joint = Joint::new(kind, origin, axis, lower, upper, velocity)
            .map_err(|e| joint_error(j, e, lower, upper, velocity))?;
        builder.joint(joint);
        names.push(j.name.clone());
        lines.push(j.line);
    }
    let chain = builder.build().map_err(|e| match e {
        // Folding fixed joints into the next origin can overflow only for absurd numbers.
        ModelError::NonFinite {
            joint: Some(i),
            field,
        } => UrdfErrorKind::InvalidJoint {
            line: lines[i],
            joint: names[i].clone(),
            reason: format!(
                "{} is not finite once the fixed joints before it are folded in",
                field.name()
            ),
        },
        other => {
            let last = path.last().copied();
            UrdfErrorKind::InvalidJoint {
                line: last.map_or(0, |j| j.line),
                joint: last.map_or_else(String::new, |j| j.name.clone()),
                reason: other.to_string(),
            }
        }
    })?;

    Ok(UrdfChain {
        chain,
        joint_names: names,
        base_link: base_link.to_owned(),
        tip_link: tip_link.to_owned(),
        robot_name: doc.robot_name.clone(),
    })
}

/// The joints from `base` down to `tip`, in that order.
pub(super) fn find_path<'d>(
    doc: &'d Document,
    base: &str,
    tip: &str,
) -> KindResult<Vec<&'d RawJoint>> {
    let parent_joint = parent_joints(doc)?;
    for (role, link) in [(LinkRole::Base, base), (LinkRole::Tip, tip)] {
        if !doc.links.contains_key(link) {
            return Err(UrdfErrorKind::UnknownLink {
                role,
                link: link.to_owned(),
            });
        }
    }
    let mut path = Vec::new();
    let mut link = tip;
    while link != base {
        let Some(j) = parent_joint.get(link) else {
            return Err(UrdfErrorKind::NoPath {
                base: base.to_owned(),
                tip: tip.to_owned(),
            });
        };
        // Every link has at most one parent joint, so a walk longer than the joint count
        // has gone round a loop.
        if path.len() == doc.joints.len() {
            return Err(UrdfErrorKind::KinematicLoop {
                link: link.to_owned(),
            });
        }
        path.push(*j);
        link = link_of(&j.parent);
    }
    path.reverse();
    Ok(path)
}

/// Child link → the joint above it, after checking that every joint names declared links and
/// that no link has two parents.
pub(super) fn parent_joints(doc: &Document) -> KindResult<HashMap<&str, &RawJoint>> {
    let mut parent_joint: HashMap<&str, &RawJoint> = HashMap::with_capacity(doc.joints.len());
    for j in &doc.joints {
        for (role, element) in [("parent", &j.parent), ("child", &j.child)] {
            let link = element
                .as_ref()
                .and_then(|e| e.get("link"))
                .unwrap_or_default();
            if !doc.links.contains_key(link) {
                return Err(UrdfErrorKind::UndeclaredLink {
                    line: j.line,
                    joint: j.name.clone(),
                    role: role.into(),
                    link: link.to_owned(),
                });
            }
        }
        let child = link_of(&j.child);
        if let Some(first) = parent_joint.insert(child, j) {
            return Err(UrdfErrorKind::MultipleParents {
                link: child.to_owned(),
                first: first.name.clone(),
                second: j.name.clone(),
            });
        }
    }
    Ok(parent_joint)
}

pub(super) fn link_of(element: &Option<Element>) -> &str {
    element
        .as_ref()
        .and_then(|e| e.get("link"))
        .unwrap_or_default()
}

/// Parent link frame to joint frame; identity when `<origin>` is absent.
pub(super) fn joint_origin(j: &RawJoint, version: (u32, u32)) -> KindResult<RigidTransform> {
    let origin = j.origin.as_ref();
    let xyz = optional_numbers::<3>(origin, &j.name, "origin", "xyz")?.unwrap_or_default();
    let rpy = optional_numbers::<3>(origin, &j.name, "origin", "rpy")?;
    // `quat_xyzw` exists from URDF 1.1 on; older readers ignore it, and so does urdf-rs.
    let quat = if version >= (1, 1) {
        optional_numbers::<4>(origin, &j.name, "origin", "quat_xyzw")?
    } else {
        None
    };
    match (rpy, quat) {
        (Some(_), Some(_)) => Err(UrdfErrorKind::InvalidJoint {
            line: origin.map_or(j.line, |o| o.line),
            joint: j.name.clone(),
            reason: "<origin> gives both rpy and quat_xyzw".into(),
        }),
        (_, Some([x, y, z, w])) => {
            let q = Quaternion::new(w, x, y, z);
            // Written so that a NaN norm (impossible after the finiteness checks) also fails.
            if q.norm().partial_cmp(&1e-9) != Some(std::cmp::Ordering::Greater) {
                let o = origin.map_or(j.line, |o| o.line);
                let text = origin.and_then(|o| o.get("quat_xyzw")).unwrap_or_default();
                let site = Site {
                    joint: &j.name,
                    element: "origin",
                    attribute: "quat_xyzw",
                    line: o,
                };
                return Err(site.bad(text, "the quaternion has zero length".into()));
            }
            let rotation = *UnitQuaternion::from_quaternion(q)
                .to_rotation_matrix()
                .matrix();
            Ok(RigidTransform {
                rotation,
                translation: Vector3::from(xyz),
            })
        }
        (rpy, None) => Ok(RigidTransform::from_xyz_rpy(xyz, rpy.unwrap_or_default())),
    }
}

/// `(lower, upper, velocity)`; `need_position` for revolute and prismatic joints. A missing
/// velocity is `+inf` where URDF allows it (URDF 1.2, or no `<limit>` at all).
pub(super) fn limits(
    j: &RawJoint,
    version: (u32, u32),
    need_position: bool,
) -> KindResult<(f64, f64, f64)> {
    let limit = j.limit.as_ref();
    let scalar = |attribute: &'static str| -> KindResult<Option<f64>> {
        optional_numbers::<1>(limit, &j.name, "limit", attribute).map(|v| v.map(|[x]| x))
    };
    let lower = scalar("lower")?;
    let upper = scalar("upper")?;
    let velocity = scalar("velocity")?;
    let Some(limit) = limit else {
        if need_position {
            return Err(missing_limits(j, j.line, "<limit> element"));
        }
        return Ok((f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY));
    };
    let velocity = match velocity {
        Some(v) => v,
        None if version >= (1, 2) => f64::INFINITY,
        // Required before URDF 1.2 (the scan has already rejected its absence there).
        None => return Err(missing_velocity(&j.name, limit.line)),
    };
    if !need_position {
        return Ok((f64::NEG_INFINITY, f64::INFINITY, velocity));
    }
    match (lower, upper) {
        (Some(lower), Some(upper)) => Ok((lower, upper, velocity)),
        // URDF 1.0 reads an absent bound as 0, which would lock the joint without a word.
        (None, Some(_)) => Err(missing_limits(j, limit.line, "lower attribute in <limit>")),
        (Some(_), None) => Err(missing_limits(j, limit.line, "upper attribute in <limit>")),
        (None, None) => Err(missing_limits(
            j,
            limit.line,
            "lower or upper attribute in <limit>",
        )),
    }
}

fn missing_limits(j: &RawJoint, line: usize, missing: &str) -> UrdfErrorKind {
    UrdfErrorKind::MissingLimits {
        line,
        joint: j.name.clone(),
        joint_type: j.joint_type.clone(),
        missing: missing.into(),
    }
}

/// A [`ModelError`] of one joint, told with the joint's name and numbers.
fn joint_error(
    j: &RawJoint,
    e: ModelError,
    lower: f64,
    upper: f64,
    velocity: f64,
) -> UrdfErrorKind {
    match e {
        ModelError::ZeroAxis { .. } => {
            let axis = j.axis.as_ref();
            UrdfErrorKind::ZeroAxis {
                line: axis.map_or(j.line, |a| a.line),
                joint: j.name.clone(),
                value: axis
                    .and_then(|a| a.get("xyz"))
                    .unwrap_or_default()
                    .to_owned(),
            }
        }
        ModelError::InvalidLimits { .. } => {
            let reason = if lower > upper {
                format!("lower limit {lower} is above upper limit {upper}")
            } else {
                format!("velocity limit {velocity} is negative")
            };
            UrdfErrorKind::InvalidJoint {
                line: j.limit.as_ref().map_or(j.line, |l| l.line),
                joint: j.name.clone(),
                reason,
            }
        }
        // The numbers were checked finite above, so this is only a safety net; the
        // ModelError's own text would name the joint by index 0.
        ModelError::NonFinite { field, .. } => UrdfErrorKind::InvalidJoint {
            line: j.line,
            joint: j.name.clone(),
            reason: format!("{} is not finite", field.name()),
        },
        other => UrdfErrorKind::InvalidJoint {
            line: j.line,
            joint: j.name.clone(),
            reason: other.to_string(),
        },
    }
}
