//! `DiffDriveCart` and `MobileManipulator`: the kinematic model, wrapping
//! `mm_kinematics::MobileManipulator<16>`.

use std::path::PathBuf;

use mm_kinematics::{
    CartMount, CartPose, CartVelocity, DiffDriveCart, MobileManipulator, RobotState, SerialChain,
    UrdfChain, WheelSpeeds,
};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::args::{array1, array2, finite, read_vector, type_error, value_error};
use crate::UrdfError;

/// Joint capacity of the Python robot: chains with more movable joints are refused.
pub const CAPACITY: usize = 16;

/// Largest state length `3 + CAPACITY`.
pub(crate) const STATE_CAPACITY: usize = CAPACITY + 3;

/// A differential-drive cart (eq. 7 of the paper).
///
/// `r` wheel radius (m), `R` half the wheel separation (m), `L` height of the arm mount
/// above the ground (m), `d` offset of the tracked reference point ahead of the wheel axle
/// (m), `phi_max` wheel-speed limit (rad/s), `mount` the arm base offset from the reference
/// point at height L in the cart frame (m) and `mount_yaw` its yaw (rad).
#[pyclass(name = "DiffDriveCart", module = "baornn", frozen)]
#[derive(Clone, Copy)]
pub struct PyDiffDriveCart {
    pub(crate) inner: DiffDriveCart,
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
    fn velocity(&self, psi: f64, wheels: (f64, f64)) -> PyResult<(f64, f64, f64)> {
        let psi = finite("psi", psi)?;
        let left = finite("wheels", wheels.0)?;
        let right = finite("wheels", wheels.1)?;
        let v = self.inner.velocity(psi, WheelSpeeds { left, right });
        Ok((v.x, v.y, v.psi))
    }

    /// Pose after `dt` seconds from `pose` = (x, y, psi) with wheel speeds (left, right)
    /// held constant (exact arc).
    fn integrate(
        &self,
        pose: &Bound<'_, PyAny>,
        wheels: (f64, f64),
        dt: f64,
    ) -> PyResult<(f64, f64, f64)> {
        let p = read_pose(pose, "pose")?;
        let left = finite("wheels", wheels.0)?;
        let right = finite("wheels", wheels.1)?;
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

/// A serial arm on a differential-drive cart. The state is
/// Θ = [x, y, psi, q1..qm]: the pose of the cart's reference point and the joint positions.
#[pyclass(name = "MobileManipulator", module = "baornn", frozen)]
#[derive(Clone)]
pub struct PyMobileManipulator {
    pub(crate) inner: MobileManipulator<CAPACITY>,
    pub(crate) joint_names: Vec<String>,
}

impl PyMobileManipulator {
    /// Checks a state argument (m + 3 finite values).
    pub(crate) fn read_state(
        &self,
        obj: &Bound<'_, PyAny>,
        name: &str,
    ) -> PyResult<RobotState<CAPACITY>> {
        let n = self.inner.dof() + 3;
        let mut buf = [0.0; STATE_CAPACITY];
        read_vector(obj, name, &mut buf[..n])?;
        self.inner
            .state_from_slice(&buf[..n])
            .map_err(|e| value_error(name, e))
    }

    /// A state as a flat `m + 3` array.
    pub(crate) fn state_array<'py>(
        &self,
        py: Python<'py>,
        state: &RobotState<CAPACITY>,
    ) -> Bound<'py, PyArray1<f64>> {
        let (buf, n) = flat_state(state, self.inner.dof());
        array1(py, &buf[..n])
    }

    fn read_joints(&self, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; CAPACITY]> {
        let m = self.inner.dof();
        let mut q = [0.0; CAPACITY];
        read_vector(obj, name, &mut q[..m])?;
        Ok(q)
    }

    fn from_chain(
        cart: DiffDriveCart,
        chain: SerialChain<CAPACITY>,
        joint_names: Vec<String>,
    ) -> PyResult<Self> {
        let inner = MobileManipulator::new(cart, chain).map_err(|e| value_error("cart", e))?;
        Ok(Self { inner, joint_names })
    }
}

/// Θ = [x, y, ψ, θ1..θm] of a `dof`-joint state in a stack buffer, with its length: the
/// form every state leaves the extension in, without a heap allocation.
pub(crate) fn flat_state(
    state: &RobotState<CAPACITY>,
    dof: usize,
) -> ([f64; STATE_CAPACITY], usize) {
    let mut buf = [0.0; STATE_CAPACITY];
    for (i, b) in buf.iter_mut().enumerate().take(dof + 3) {
        *b = state.get(i);
    }
    (buf, dof + 3)
}

enum UrdfSource {
    File(PathBuf),
    Xml(String),
}

/// The one place that touches the URDF loader, so that its error text reaches Python whole.
fn load_urdf(
    source: &UrdfSource,
    base: &str,
    tip: &str,
) -> Result<(SerialChain<CAPACITY>, Vec<String>), String> {
    let parsed = match source {
        UrdfSource::File(path) => UrdfChain::<CAPACITY>::from_file(path, base, tip),
        UrdfSource::Xml(xml) => UrdfChain::<CAPACITY>::from_str(xml, base, tip),
    };
    parsed
        .map(|u| (u.chain, u.joint_names))
        .map_err(|e| e.to_string())
}

fn vec3(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

#[pymethods]
impl PyMobileManipulator {
    /// Loads the chain `base_link` → `tip_link` from a URDF file path (str or os.PathLike)
    /// or from URDF XML text (a str starting with `<`), and mounts it on `cart` (the default
    /// cart if None). Raises `UrdfError` for any problem with the description.
    #[staticmethod]
    #[pyo3(signature = (path_or_xml, base_link, tip_link, cart=None))]
    fn from_urdf(
        path_or_xml: &Bound<'_, PyAny>,
        base_link: &str,
        tip_link: &str,
        cart: Option<&Bound<'_, PyDiffDriveCart>>,
    ) -> PyResult<Self> {
        let cart = cart.map(|c| c.get().inner).unwrap_or_default();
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
        let (chain, joint_names) =
            load_urdf(&source, base_link, tip_link).map_err(UrdfError::new_err)?;
        Self::from_chain(cart, chain, joint_names)
    }

    /// Number of arm joints m (the state has m + 3 entries).
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// Number of state entries, m + 3.
    #[getter]
    fn state_size(&self) -> usize {
        self.inner.dof() + 3
    }

    /// Names of the movable joints, in chain order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.joint_names.clone()
    }

    /// Lower joint limits (m,), rad or m (-inf for continuous joints).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.arm().lower()[..self.inner.dof()])
    }

    /// Upper joint limits (m,), rad or m (+inf for continuous joints).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.arm().upper()[..self.inner.dof()])
    }

    /// Joint velocity limits (m,), rad/s or m/s (+inf where the model gives none).
    #[getter]
    fn max_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, &self.inner.arm().max_velocity()[..self.inner.dof()])
    }

    /// Kind of each joint: "revolute", "continuous" or "prismatic".
    #[getter]
    fn joint_kinds(&self) -> Vec<&'static str> {
        self.inner
            .arm()
            .joints()
            .iter()
            .map(|j| match j.kind {
                mm_kinematics::JointKind::Revolute => "revolute",
                mm_kinematics::JointKind::Continuous => "continuous",
                mm_kinematics::JointKind::Prismatic => "prismatic",
            })
            .collect()
    }

    /// The cart.
    #[getter]
    fn cart(&self) -> PyDiffDriveCart {
        PyDiffDriveCart {
            inner: *self.inner.cart(),
        }
    }

    /// World tip position F(Θ) (3,) for the state [x, y, psi, q1..qm] (eq. 2).
    fn forward<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self.read_state(state, "state")?;
        Ok(array1(py, &vec3(self.inner.forward(&s))))
    }

    /// World tip pose for a state: a 4×4 homogeneous transform.
    fn forward_pose<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.read_state(state, "state")?;
        homogeneous(py, self.inner.forward_pose(&s))
    }

    /// The 6 × (2 + m) world Jacobian of the tip at a state: rows are the linear velocity
    /// (3) then the angular velocity (3); columns are the base's commands (the left and
    /// right wheel speeds, rad/s), then the m joints, so that [v; ω] = J·[φ̇_L, φ̇_R, θ̇].
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.read_state(state, "state")?;
        let j = self.inner.pose_jacobian(&s);
        let dof = self.inner.dof();
        let cols: Vec<(Vector3<f64>, Vector3<f64>)> = (0..2)
            .map(|w| (j.wheel_linear[w], j.wheel_angular[w]))
            .chain((0..dof).map(|k| (j.joint_linear[k], j.joint_angular[k])))
            .collect();
        let mut flat = Vec::with_capacity(6 * cols.len());
        for row in 0..6 {
            for (lin, ang) in &cols {
                flat.push(if row < 3 { lin[row] } else { ang[row - 3] });
            }
        }
        array2(py, 6, cols.len(), flat)
    }

    /// Arm tip position f(q) (3,) in the arm's base frame for joint positions q (m,).
    fn arm_forward<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.read_joints(q, "q")?;
        Ok(array1(py, &vec3(self.inner.arm_forward(&q))))
    }

    /// Arm tip pose in the arm's base frame for joint positions q: a 4×4 homogeneous
    /// transform.
    fn arm_pose<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.read_joints(q, "q")?;
        homogeneous(py, self.inner.arm().tip_pose(&q))
    }

    /// World positions (m + 2, 3) of the arm base, each joint frame and the tip, for drawing
    /// the arm as a polyline.
    fn frame_positions<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.read_state(state, "state")?;
        let mut pts = [Vector3::zeros(); CAPACITY + 2];
        let n = self.inner.frame_positions(&s, &mut pts);
        let flat: Vec<f64> = pts[..n].iter().flat_map(|p| vec3(*p)).collect();
        array2(py, n, 3, flat)
    }

    /// World position (3,) of the arm base for a state.
    fn arm_base<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = self.read_state(state, "state")?;
        Ok(array1(
            py,
            &vec3(self.inner.cart().arm_base_position(s.cart)),
        ))
    }

    /// The initial state (m + 3,): cart at the origin heading along x, joints at zero
    /// (clamped into their limits).
    fn home<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.state_array(py, &self.inner.home())
    }

    /// Whether the joints of `state` are within their limits (with `tol` slack, rad or m).
    #[pyo3(signature = (state, tol=1e-12))]
    fn within_limits(&self, state: &Bound<'_, PyAny>, tol: f64) -> PyResult<bool> {
        let s = self.read_state(state, "state")?;
        let tol = finite("tol", tol)?;
        Ok(self
            .inner
            .arm()
            .joints()
            .iter()
            .zip(&s.q)
            .all(|(j, &q)| q >= j.lower - tol && q <= j.upper + tol))
    }

    /// Benchmark hook: evaluates `forward(state)` `n` times in Rust and returns the seconds
    /// taken, the reference for the Python call overhead.
    fn _timed_forward(&self, state: &Bound<'_, PyAny>, n: u32) -> PyResult<f64> {
        let s = self.read_state(state, "state")?;
        let start = std::time::Instant::now();
        for _ in 0..n {
            std::hint::black_box(self.inner.forward(std::hint::black_box(&s)));
        }
        Ok(start.elapsed().as_secs_f64())
    }

    fn __repr__(&self) -> String {
        format!(
            "MobileManipulator(dof={}, joints={:?}, cart={})",
            self.inner.dof(),
            self.joint_names,
            self.cart().__repr__()
        )
    }
}

fn homogeneous(
    py: Python<'_>,
    pose: nalgebra::Isometry3<f64>,
) -> PyResult<Bound<'_, PyArray2<f64>>> {
    let m = pose.to_homogeneous();
    let flat: Vec<f64> = (0..4)
        .flat_map(|r| (0..4).map(move |c| m[(r, c)]))
        .collect();
    array2(py, 4, 4, flat)
}

/// The KUKA LBR iiwa 14 R820 (base → flange) on `cart` (the default cart if None:
/// r = 0.1 m, R = 0.25 m, L = 0.4 m, d = 0, phi_max = 10 rad/s).
#[pyfunction]
#[pyo3(signature = (cart=None))]
pub fn iiwa14(cart: Option<&Bound<'_, PyDiffDriveCart>>) -> PyResult<PyMobileManipulator> {
    let cart = cart.map(|c| c.get().inner).unwrap_or_default();
    PyMobileManipulator::from_chain(
        cart,
        mm_kinematics::iiwa14_chain::<CAPACITY>(),
        mm_kinematics::IIWA14_JOINT_NAMES
            .iter()
            .map(|s| (*s).to_owned())
            .collect(),
    )
}
