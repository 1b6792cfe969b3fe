//! `DiffDriveCart`, `FixedBase`, `OmniBase`, `MecanumWheels` and `RailBase`: the bases an
//! arm can stand on, and the conversions between them and `mm_kinematics::Base`.

use mm_kinematics::{
    Base, BaseCommand, CartMount, CartPose, CartVelocity, DiffDriveCart, MecanumWheels, OmniBase,
    RailBase, RigidTransform, WheelSpeeds,
};
use nalgebra::{Matrix3, Vector3};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::args::{finite, positive, read_matrix, read_vector, type_error, value_error};

/// A differential-drive cart (eq. 7 of the paper).
///
/// `r` wheel radius (m), `R` half the wheel separation (m), `L` height of the arm mount
/// above the ground (m), `d` offset of the tracked reference point ahead of the wheel axle
/// (m), `phi_max` wheel-speed limit (rad/s), `mount` the arm base offset from the reference
/// point at height L in the cart frame (m) and `mount_yaw` its yaw (rad).
#[pyclass(name = "DiffDriveCart", module = "baornn", frozen)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyDiffDriveCart {
    pub(crate) inner: DiffDriveCart,
}

/// Wheel speeds (left, right), rad/s: any sequence of two finite numbers or an array.
fn read_wheels(obj: &Bound<'_, PyAny>) -> PyResult<[f64; 2]> {
    let mut w = [0.0; 2];
    read_vector(obj, "wheels", &mut w)?;
    Ok(w)
}

#[allow(non_snake_case)]
#[pymethods]
impl PyDiffDriveCart {
    #[new]
    #[pyo3(signature = (r=0.1, R=0.25, L=0.4, d=0.0, phi_max=10.0, mount=(0.0, 0.0, 0.0), mount_yaw=0.0))]
    fn new(
        r: f64,
        R: f64,
        L: f64,
        d: f64,
        phi_max: f64,
        mount: (f64, f64, f64),
        mount_yaw: f64,
    ) -> PyResult<Self> {
        // Checked here, with the Python names, before the model's own check (same rules).
        for (name, value, positive) in [
            ("r", r, true),
            ("R", R, true),
            ("L", L, false),
            ("d", d, false),
            ("phi_max", phi_max, true),
            ("mount_yaw", mount_yaw, false),
        ] {
            finite(name, value)?;
            if positive && value <= 0.0 {
                return Err(value_error(name, format!("must be > 0, got {value}")));
            }
        }
        for v in [mount.0, mount.1, mount.2] {
            finite("mount", v)?;
        }
        let cart = DiffDriveCart::new(r, R, L, d, phi_max)
            .and_then(|c| {
                c.with_mount(CartMount {
                    xyz: [mount.0, mount.1, mount.2],
                    yaw: mount_yaw,
                })
            })
            .map_err(|e| value_error("cart", e))?;
        Ok(Self { inner: cart })
    }

    /// Wheel radius r, m.
    #[getter]
    fn r(&self) -> f64 {
        self.inner.wheel_radius
    }

    /// Half the wheel separation R, m.
    #[getter]
    fn R(&self) -> f64 {
        self.inner.half_track
    }

    /// Height L of the arm mount above the ground, m.
    #[getter]
    fn L(&self) -> f64 {
        self.inner.mount_height
    }

    /// Offset d of the reference point ahead of the wheel axle, m.
    #[getter]
    fn d(&self) -> f64 {
        self.inner.offset
    }

    /// Wheel-speed limit phi_max, rad/s.
    #[getter]
    fn phi_max(&self) -> f64 {
        self.inner.max_wheel_speed
    }

    /// Arm base offset from the reference point (at height L), cart frame, m.
    #[getter]
    fn mount(&self) -> (f64, f64, f64) {
        let [x, y, z] = self.inner.mount.xyz;
        (x, y, z)
    }

    /// Arm base yaw relative to the cart heading, rad.
    #[getter]
    fn mount_yaw(&self) -> f64 {
        self.inner.mount.yaw
    }

    /// Top forward speed r·phi_max, m/s.
    #[getter]
    fn max_speed(&self) -> f64 {
        self.inner.max_speed()
    }

    /// Wheel speeds (left, right) in rad/s that carry the cart pose `start` = (x, y, psi) to
    /// `end` in `dt` seconds along the arc the wheels can drive.
    fn wheel_speeds_between(
        &self,
        start: &Bound<'_, PyAny>,
        end: &Bound<'_, PyAny>,
        dt: f64,
    ) -> PyResult<(f64, f64)> {
        let from = read_pose(start, "start")?;
        let to = read_pose(end, "end")?;
        let dt = crate::args::positive("dt", dt)?;
        let w = self.inner.wheel_speeds_between(from, to, dt);
        Ok((w.left, w.right))
    }

    /// Side-slip of the step from pose `start` to `end`, m: zero exactly when the step is an
    /// arc the wheels can drive (the discrete nonholonomic constraint, eq. 8).
    fn step_residual(&self, start: &Bound<'_, PyAny>, end: &Bound<'_, PyAny>) -> PyResult<f64> {
        let from = read_pose(start, "start")?;
        let to = read_pose(end, "end")?;
        Ok(self.inner.step_residual(from, to))
    }

    /// h = ẋ sin ψ − ẏ cos ψ + d ψ̇ (eq. 8) for the pose velocity (ẋ, ẏ, ψ̇) at heading `psi`.
    fn nonholonomic_residual(&self, psi: f64, velocity: &Bound<'_, PyAny>) -> PyResult<f64> {
        let psi = finite("psi", psi)?;
        let mut v = [0.0; 3];
        read_vector(velocity, "velocity", &mut v)?;
        Ok(self.inner.nonholonomic_residual(
            psi,
            CartVelocity {
                x: v[0],
                y: v[1],
                psi: v[2],
            },
        ))
    }

    /// Velocity (ẋ, ẏ, ψ̇) of the reference point at heading `psi` for wheel speeds
    /// (left, right) in rad/s (eq. 7).
    fn velocity(&self, psi: f64, wheels: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
        let psi = finite("psi", psi)?;
        let [left, right] = read_wheels(wheels)?;
        let v = self.inner.velocity(psi, WheelSpeeds { left, right });
        Ok((v.x, v.y, v.psi))
    }

    /// Pose after `dt` seconds from `pose` = (x, y, psi) with wheel speeds (left, right)
    /// held constant (exact arc).
    fn integrate(
        &self,
        pose: &Bound<'_, PyAny>,
        wheels: &Bound<'_, PyAny>,
        dt: f64,
    ) -> PyResult<(f64, f64, f64)> {
        let p = read_pose(pose, "pose")?;
        let [left, right] = read_wheels(wheels)?;
        let dt = finite("dt", dt)?;
        let q = self.inner.integrate(p, WheelSpeeds { left, right }, dt);
        Ok((q.x, q.y, q.psi))
    }

    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "DiffDriveCart(r={}, R={}, L={}, d={}, phi_max={}, mount={:?}, mount_yaw={})",
            c.wheel_radius,
            c.half_track,
            c.mount_height,
            c.offset,
            c.max_wheel_speed,
            (c.mount.xyz[0], c.mount.xyz[1], c.mount.xyz[2]),
            c.mount.yaw
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyDiffDriveCart>()
            .map(|o| o.get().inner == self.inner)
            .unwrap_or(false)
    }

    /// Pickling: the constructor and its arguments (the constructor stores them as given, so
    /// the copy is equal).
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> (
        Bound<'py, pyo3::types::PyType>,
        (f64, f64, f64, f64, f64, (f64, f64, f64), f64),
    ) {
        let c = slf.get();
        (
            slf.get_type(),
            (
                c.r(),
                c.R(),
                c.L(),
                c.d(),
                c.phi_max(),
                c.mount(),
                c.mount_yaw(),
            ),
        )
    }
}

fn read_pose(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<CartPose> {
    let mut v = [0.0; 3];
    read_vector(obj, name, &mut v)?;
    Ok(CartPose {
        x: v[0],
        y: v[1],
        psi: v[2],
    })
}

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

    /// Pickling, and saving in a run file (`baornn.runfile` encodes objects through
    /// `__reduce__`): the class and no arguments.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> (Bound<'py, pyo3::types::PyType>, Bound<'py, PyTuple>) {
        (slf.get_type(), PyTuple::empty(slf.py()))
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

    /// Pickling, and saving in a run file: the class and the constructor's arguments.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> (Bound<'py, pyo3::types::PyType>, (f64, f64, f64, f64)) {
        let w = &slf.get().inner;
        (
            slf.get_type(),
            (
                w.wheel_radius,
                w.half_length,
                w.half_width,
                w.max_wheel_speed,
            ),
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

    /// Pickling, and saving in a run file: the class and the constructor's arguments.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> (
        Bound<'py, pyo3::types::PyType>,
        (f64, f64, f64, Option<PyMecanumWheels>),
    ) {
        let o = slf.get();
        let [a, b, c] = o.inner.max_velocity;
        (slf.get_type(), (a, b, c, o.mecanum()))
    }
}

/// A carriage on a linear rail (a gantry or floor track): it moves only along its heading,
/// which never changes (the initial state's heading is the rail's direction), at a speed
/// within ±`v_max` (m/s). A tick commands the carriage speed v; acceleration limits bound
/// its change per tick by `wheel_acceleration`·ts (m/s per tick).
#[pyclass(name = "RailBase", module = "baornn", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyRailBase {
    pub(crate) inner: RailBase,
}

#[pymethods]
impl PyRailBase {
    #[new]
    #[pyo3(signature = (v_max=0.5))]
    fn new(v_max: f64) -> PyResult<Self> {
        let inner =
            RailBase::new(positive("v_max", v_max)?).map_err(|e| value_error("RailBase", e))?;
        Ok(Self { inner })
    }

    /// Carriage-speed limit, m/s.
    #[getter]
    fn v_max(&self) -> f64 {
        self.inner.max_speed
    }

    fn __repr__(&self) -> String {
        format!("RailBase(v_max={})", self.inner.max_speed)
    }

    /// Pickling, and saving in a run file: the class and `v_max`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> (Bound<'py, pyo3::types::PyType>, (f64,)) {
        (slf.get_type(), (slf.get().inner.max_speed,))
    }
}

/// A `base=` argument: a `DiffDriveCart`, `FixedBase`, `OmniBase` or `RailBase`.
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
    if let Ok(r) = obj.cast::<PyRailBase>() {
        return Ok(Base::Rail(r.get().inner));
    }
    Err(type_error(
        "base",
        "expected a DiffDriveCart, FixedBase, OmniBase or RailBase",
    ))
}

/// The Python object of a base.
pub(crate) fn base_object(py: Python<'_>, base: &Base) -> PyResult<Py<PyAny>> {
    Ok(match *base {
        Base::Fixed => Py::new(py, PyFixedBase)?.into_any(),
        Base::DiffDrive(inner) => Py::new(py, PyDiffDriveCart { inner })?.into_any(),
        Base::Omni(inner) => Py::new(py, PyOmniBase { inner })?.into_any(),
        Base::Rail(inner) => Py::new(py, PyRailBase { inner })?.into_any(),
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

/// The error of `wheel_speeds` on a robot whose base has no wheels.
pub(crate) fn no_wheels() -> PyErr {
    value_error(
        "wheel_speeds",
        "only a differential-drive base has wheel speeds; use base_command",
    )
}
