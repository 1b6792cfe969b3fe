//! The built-in robot: `iiwa14(...)`, the KUKA LBR iiwa 14 on a cart or another base, with its
//! frames by their URDF names.

use mm_kinematics::{Base, DiffDriveCart, RigidTransform, SerialChain};
use pyo3::prelude::*;

use super::pickle::RobotSource;
use super::PyMobileManipulator;
use crate::args::type_error;
use crate::base::{read_base, read_transform, PyDiffDriveCart};
use crate::convert::CAPACITY;

/// The built-in iiwa14's frames by their URDF names: "base" (the base frame), "iiwa_link_0"
/// (the arm base), "iiwa_link_1".."iiwa_link_7" (after each joint) and "iiwa_link_ee" (the
/// flange).
fn iiwa14_frames(
    chain: &SerialChain<CAPACITY>,
    mount: &RigidTransform,
) -> Vec<(String, usize, RigidTransform)> {
    let mut frames = vec![
        ("base".to_owned(), 0, RigidTransform::IDENTITY),
        ("iiwa_link_0".to_owned(), 0, *mount),
    ];
    for k in 1..=chain.dof() {
        frames.push((format!("iiwa_link_{k}"), k, RigidTransform::IDENTITY));
    }
    frames.push(("iiwa_link_ee".to_owned(), chain.dof(), *chain.tip_frame()));
    frames
}

/// The `(base, mount)` of `cart=`, `base=` and `mount=` arguments: a cart is mounted at its
/// own mount (height L, offset, yaw) unless `mount` is given; a fixed or omnidirectional base
/// at `mount` (the identity if None); neither: the default cart.
fn base_and_mount(
    cart: Option<&Bound<'_, PyDiffDriveCart>>,
    base: Option<&Bound<'_, PyAny>>,
    mount: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Base, RigidTransform)> {
    let base = match (cart, base.filter(|b| !b.is_none())) {
        (Some(_), Some(_)) => {
            return Err(type_error(
                "base",
                "give the cart either as cart= or as base=, not both",
            ))
        }
        (Some(c), None) => Base::DiffDrive(c.get().inner),
        (None, Some(b)) => read_base(b)?,
        (None, None) => Base::DiffDrive(DiffDriveCart::default()),
    };
    let mount = match mount.filter(|m| !m.is_none()) {
        Some(m) => read_transform(m, "mount")?,
        None => match &base {
            Base::DiffDrive(c) => c.mount_transform(),
            _ => RigidTransform::IDENTITY,
        },
    };
    Ok((base, mount))
}

/// The KUKA LBR iiwa 14 R820 (base → flange) on `cart` (the default cart if None:
/// r = 0.1 m, R = 0.25 m, L = 0.4 m, d = 0, phi_max = 10 rad/s), or on `base` (a
/// `FixedBase`, `OmniBase`, `RailBase` or `DiffDriveCart`) at `mount`, a 4×4 transform from the base
/// frame to the arm's base (default: the cart's own mount, or the identity).
#[pyfunction]
#[pyo3(signature = (cart=None, base=None, mount=None))]
pub fn iiwa14(
    cart: Option<&Bound<'_, PyDiffDriveCart>>,
    base: Option<&Bound<'_, PyAny>>,
    mount: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyMobileManipulator> {
    let (base, mount) = base_and_mount(cart, base, mount)?;
    let chain = mm_kinematics::iiwa14_chain::<CAPACITY>();
    let frames = iiwa14_frames(&chain, &mount);
    let source = RobotSource::Iiwa14 { base, mount };
    PyMobileManipulator::from_chain(
        base,
        mount,
        chain,
        mm_kinematics::IIWA14_JOINT_NAMES
            .iter()
            .map(|s| (*s).to_owned())
            .collect(),
        frames,
        source,
    )
}
