//! `FixedBase`, `OmniBase` and `MecanumWheels` (with `DiffDriveCart` in `robot.rs`): the
//! bases an arm can stand on, and the conversions between them and `mm_kinematics::Base`.

use mm_kinematics::{Base, BaseCommand, MecanumWheels, OmniBase, RigidTransform};
use nalgebra::{Matrix3, Vector3};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::args::{finite, read_matrix, type_error, value_error};
use crate::robot::PyDiffDriveCart;

/// A fixed base: the arm stands where the state's (x, y, psi) places it, which never changes.
#[pyclass(name = "FixedBase", module = "baornn", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyFixedBase;

#[pymethods]
impl PyFixedBase {
    #[new]
    fn new() -> Self {
        Self
    }

    fn __repr__(&self) -> &'static str {
        "FixedBase()"
    }

    fn __getnewargs__<'py>(&self, py: Python<'py>) -> Bound<'py, PyTuple> {
        PyTuple::empty(py)
    }
}

/// Mecanum wheels of an omnidirectional base: `wheel_radius` (m), `half_length` and
/// `half_width` (m, the wheels at (±half_length, ±half_width)) and `max_wheel_speed` (rad/s).
#[pyclass(name = "MecanumWheels", module = "baornn", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyMecanumWheels {
    pub(crate) inner: MecanumWheels,
}

#[pymethods]
impl PyMecanumWheels {
    #[new]
    fn new(
        wheel_radius: f64,
        half_length: f64,
        half_width: f64,
        max_wheel_speed: f64,
    ) -> PyResult<Self> {
        let inner = MecanumWheels {
            wheel_radius: finite("wheel_radius", wheel_radius)?,
            half_length: finite("half_length", half_length)?,
            half_width: finite("half_width", half_width)?,
            max_wheel_speed: finite("max_wheel_speed", max_wheel_speed)?,
        };
        // Checked through the same rules as the base that will hold them.
        OmniBase::new(1.0, 1.0, 1.0)
            .and_then(|b| b.with_mecanum(inner))
            .map_err(|e| value_error("MecanumWheels", e))?;
        Ok(Self { inner })
    }

    /// Wheel radius, m.
    #[getter]
    fn wheel_radius(&self) -> f64 {
        self.inner.wheel_radius
    }

    /// Half the wheelbase, m.
    #[getter]
    fn half_length(&self) -> f64 {
        self.inner.half_length
    }

    /// Half the track, m.
    #[getter]
    fn half_width(&self) -> f64 {
        self.inner.half_width
    }

    /// Wheel-speed limit, rad/s.
    #[getter]
    fn max_wheel_speed(&self) -> f64 {
        self.inner.max_wheel_speed
    }

    fn __repr__(&self) -> String {
        let w = &self.inner;
        format!(
            "MecanumWheels(wheel_radius={}, half_length={}, half_width={}, max_wheel_speed={})",
            w.wheel_radius, w.half_length, w.half_width, w.max_wheel_speed
        )
    }

    fn __getnewargs__(&self) -> (f64, f64, f64, f64) {
        let w = &self.inner;
        (
            w.wheel_radius,
            w.half_length,
            w.half_width,
            w.max_wheel_speed,
        )
    }
}

/// An omnidirectional (holonomic) base: body-velocity limits `max_vx`, `max_vy` (m/s) and
/// `max_omega` (rad/s), and optionally `mecanum` wheels whose speed limit also bounds it.
/// A tick commands the body velocity (vx, vy, omega).
#[pyclass(name = "OmniBase", module = "baornn", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyOmniBase {
    pub(crate) inner: OmniBase,
}

#[pymethods]
impl PyOmniBase {
    #[new]
    #[pyo3(signature = (max_vx=1.0, max_vy=1.0, max_omega=1.0, mecanum=None))]
    fn new(
        max_vx: f64,
        max_vy: f64,
        max_omega: f64,
        mecanum: Option<&Bound<'_, PyMecanumWheels>>,
    ) -> PyResult<Self> {
        for (name, v) in [
            ("max_vx", max_vx),
            ("max_vy", max_vy),
            ("max_omega", max_omega),
        ] {
            if finite(name, v)? <= 0.0 {
                return Err(value_error(name, format!("must be > 0, got {v}")));
            }
        }
        let mut inner =
            OmniBase::new(max_vx, max_vy, max_omega).map_err(|e| value_error("OmniBase", e))?;
        if let Some(w) = mecanum {
            inner = inner
                .with_mecanum(w.get().inner)
                .map_err(|e| value_error("mecanum", e))?;
        }
        Ok(Self { inner })
    }

    /// Body-velocity limits (max_vx, max_vy, max_omega).
    #[getter]
    fn max_velocity(&self) -> (f64, f64, f64) {
        let [a, b, c] = self.inner.max_velocity;
        (a, b, c)
    }

    /// The mecanum wheels, or None.
    #[getter]
    fn mecanum(&self) -> Option<PyMecanumWheels> {
        self.inner.mecanum.map(|inner| PyMecanumWheels { inner })
    }

    fn __repr__(&self) -> String {
        let [a, b, c] = self.inner.max_velocity;
        let wheels = self
            .mecanum()
            .map_or_else(|| "None".to_owned(), |w| w.__repr__());
        format!("OmniBase(max_vx={a}, max_vy={b}, max_omega={c}, mecanum={wheels})")
    }

    fn __getnewargs__(&self) -> (f64, f64, f64, Option<PyMecanumWheels>) {
        let [a, b, c] = self.inner.max_velocity;
        (a, b, c, self.mecanum())
    }
}

/// A `base=` argument: a `DiffDriveCart`, `FixedBase` or `OmniBase`.
pub(crate) fn read_base(obj: &Bound<'_, PyAny>) -> PyResult<Base> {
    if let Ok(c) = obj.cast::<PyDiffDriveCart>() {
        return Ok(Base::DiffDrive(c.get().inner));
    }
    if obj.cast::<PyFixedBase>().is_ok() {
        return Ok(Base::Fixed);
    }
    if let Ok(o) = obj.cast::<PyOmniBase>() {
        return Ok(Base::Omni(o.get().inner));
    }
    Err(type_error(
        "base",
        "expected a DiffDriveCart, FixedBase or OmniBase",
    ))
}

/// The Python object of a base.
pub(crate) fn base_object(py: Python<'_>, base: &Base) -> PyResult<Py<PyAny>> {
    Ok(match *base {
        Base::Fixed => Py::new(py, PyFixedBase)?.into_any(),
        Base::DiffDrive(inner) => Py::new(py, PyDiffDriveCart { inner })?.into_any(),
        Base::Omni(inner) => Py::new(py, PyOmniBase { inner })?.into_any(),
    })
}

/// A `mount=` argument: a 4×4 homogeneous transform from the base frame to the arm's base
/// (its rotation orthonormal within 1e-6).
pub(crate) fn read_transform(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<RigidTransform> {
    let (rows, m) = read_matrix(obj, name, 4)?;
    if rows != 4 {
        return Err(value_error(
            name,
            format!("expected a 4×4 transform, got {rows} rows"),
        ));
    }
    let rotation = Matrix3::from_fn(|r, c| m[4 * r + c]);
    let translation = Vector3::new(m[3], m[7], m[11]);
    if m[12..16] != [0.0, 0.0, 0.0, 1.0] {
        return Err(value_error(name, "the last row must be [0, 0, 0, 1]"));
    }
    let off = (rotation.transpose() * rotation - Matrix3::identity())
        .abs()
        .max();
    if off > 1e-6 || rotation.determinant() <= 0.0 {
        return Err(value_error(
            name,
            format!("the rotation block is not a rotation (|RᵀR − I| = {off:.1e})"),
        ));
    }
    Ok(RigidTransform {
        rotation,
        translation,
    })
}

/// The values of a base command and how many there are.
pub(crate) fn command_values(command: &BaseCommand) -> Vec<f64> {
    let (v, n) = command.values();
    v[..n].to_vec()
}
