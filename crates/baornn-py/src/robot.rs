//! `MobileManipulator`: the kinematic model, wrapping `mm_kinematics::MobileManipulator<16>`
//! (its bases are in `base.rs`), and `clearance`. Its parts: `urdf` (`from_urdf`), `builtin`
//! (`iiwa14`), `shapes` (editing its collision model) and `pickle`.

mod builtin;
mod pickle;
mod shapes;
mod urdf;

use mm_kinematics::{Base, MobileManipulator, RigidTransform, RobotState, SerialChain};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::args::{array1, array2, finite, read_vector, value_error};
use crate::base::{base_object, read_transform, PyDiffDriveCart};
use crate::batch::{forward_many, forward_pose_many, read_states, States};
use crate::collision::{shape_object, RobotCollision};
pub use crate::convert::CAPACITY;
use crate::convert::{flat_state, read_state};
pub use builtin::iiwa14;
use pickle::RobotSource;

/// How far (rad or m) a measured joint may be past a limit by default and still be accepted,
/// clamped onto it (encoder noise); a joint further out is an error (`state_tolerance=`
/// changes it per controller or run).
pub use mm_kinematics::STATE_TOLERANCE;

// The `state_tolerance=1e-6` defaults of `Controller`, `track` and `track_many` are written
// as literals (so that their signatures show the number); they must be this constant.
const _: () = assert!(STATE_TOLERANCE == 1e-6);

/// A serial arm on a base (a `DiffDriveCart`, a `FixedBase`, an `OmniBase` or a `RailBase`). The state is
/// Θ = [x, y, psi, q1..qm] for every base: the planar pose of the base's reference point
/// (constant for a fixed base) and the joint positions.
#[pyclass(name = "MobileManipulator", module = "baornn", frozen)]
#[derive(Clone)]
pub struct PyMobileManipulator {
    pub(crate) inner: MobileManipulator<CAPACITY>,
    pub(crate) joint_names: Vec<String>,
    /// Frames that `frame(name, state)` finds: name, chain frame (0: the base frame; k: the
    /// frame after the k-th movable joint) and the fixed offset from it.
    pub(crate) frames: Vec<(String, usize, RigidTransform)>,
    /// What the robot was built from, so that it pickles (to a Dask or Ray worker).
    pub(crate) source: RobotSource,
    /// The tool offset given to `with_tool`, if any.
    pub(crate) tool: Option<RigidTransform>,
    /// The robot's collision model (built in, from the file, or set per link).
    pub(crate) collision: RobotCollision,
    /// Why `base="auto"` gave a fixed base to a file with continuous joints below its base
    /// link (the `BaseDetectionWarning` text), if it did.
    pub(crate) base_note: Option<String>,
    /// How many of `frames`, from the first, are the links of the chain itself (the base
    /// link, then each link from it to the tip); the others are fixed to one of them.
    pub(crate) chain_links: usize,
}

impl PyMobileManipulator {
    /// Whether this is the built-in iiwa14 (`iiwa14(...)`, any base or tool), whose joints'
    /// drives are known ([`mm_kinematics::IIWA14_MAX_ACCELERATION`]).
    pub(crate) fn is_builtin_iiwa14(&self) -> bool {
        matches!(self.source, RobotSource::Iiwa14 { .. })
    }

    /// Checks a state argument (m + 3 finite values).
    pub(crate) fn read_state(
        &self,
        obj: &Bound<'_, PyAny>,
        name: &str,
    ) -> PyResult<RobotState<CAPACITY>> {
        read_state(&self.inner, obj, name)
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
        base: Base,
        mount: RigidTransform,
        chain: SerialChain<CAPACITY>,
        joint_names: Vec<String>,
        frames: Vec<(String, usize, RigidTransform)>,
        source: RobotSource,
    ) -> PyResult<Self> {
        let inner =
            MobileManipulator::with_base(base, mount, chain).map_err(|e| value_error("base", e))?;
        let frames_len = frames.len();
        Ok(Self {
            inner,
            joint_names,
            frames,
            source,
            tool: None,
            collision: RobotCollision::iiwa14(),
            base_note: None,
            chain_links: frames_len,
        })
    }

    /// A model error as a `ValueError` naming `name`, with the joint named by its name.
    pub(crate) fn model_error(&self, name: &str, e: &mm_kinematics::ModelError) -> PyErr {
        value_error(name, e.with_joint_names(&self.joint_names))
    }
}

fn vec3(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

#[pymethods]
impl PyMobileManipulator {
    /// Loads a robot from a URDF file path (str or os.PathLike) or URDF XML text (a str
    /// starting with `<`): the chain from `base_link` (the file's root if None) to
    /// `tip_link`, mounted at the transform the file gives from `base_link` to the first
    /// movable joint (nothing added), on the base the file describes.
    ///
    /// `base` is "auto" (two continuous wheel joints on the base link, axes along its y and
    /// mirrored in y, make a differential drive; otherwise fixed), "fixed", "diff_drive" or
    /// "omni", or a base object (`DiffDriveCart`, `FixedBase`, `OmniBase`, `RailBase`) that replaces
    /// the file's. `wheel_radius`, `half_track`, `offset`, `max_wheel_speed` (rad/s) and
    /// `max_body_velocity` ([vx, vy, omega] for "omni": a list, tuple or array) replace what
    /// the file says. Raises `UrdfError` for any problem with the description, naming what
    /// is missing. When "auto" gives a fixed base although the file has continuous joints
    /// below its base link (wheels, casters), warns with `BaseDetectionWarning` (the text is
    /// also `robot.base_note`) naming them and how to force a kind.
    #[staticmethod]
    #[pyo3(signature = (path_or_xml, tip_link, base_link=None, base=None, *, wheel_radius=None, half_track=None, offset=None, max_wheel_speed=None, max_body_velocity=None))]
    #[allow(clippy::too_many_arguments)]
    fn from_urdf(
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
    ) -> PyResult<Self> {
        urdf::from_urdf(
            py,
            path_or_xml,
            tip_link,
            base_link,
            base,
            wheel_radius,
            half_track,
            offset,
            max_wheel_speed,
            max_body_velocity,
        )
    }

    /// Why `base="auto"` gave this robot a fixed base although its file has continuous
    /// joints below the base link (the `BaseDetectionWarning` text), or None.
    #[getter]
    fn base_note(&self) -> Option<String> {
        self.base_note.clone()
    }

    /// Names `frame` accepts: the links whose pose the chain determines (their URDF names),
    /// "base" and "iiwa_link_0".."iiwa_link_ee" for the built-in arm, and "tool" after
    /// `with_tool`.
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.frames.iter().map(|f| f.0.clone()).collect()
    }

    /// World pose (4×4) of the frame `name` (see `frame_names`) at `state`.
    fn frame<'py>(
        &self,
        py: Python<'py>,
        name: &str,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (_, k, offset) = self.frames.iter().find(|f| f.0 == name).ok_or_else(|| {
            value_error(
                "name",
                format!(
                    "no frame {name:?} on this robot; it has {:?}",
                    self.frame_names()
                ),
            )
        })?;
        let s = self.read_state(state, "state")?;
        let poses = self.inner.link_poses(&s);
        let body = if *k == 0 {
            mm_kinematics::collision::Body::Cart
        } else {
            mm_kinematics::collision::Body::Link(*k)
        };
        let at = poses
            .get(body)
            .ok_or_else(|| value_error("name", format!("frame {name:?} is not on the chain")))?;
        homogeneous(py, at.compose(offset).to_isometry())
    }

    /// The same robot with a fixed `tool` transform (4×4) after the tip: `forward`,
    /// `forward_pose` and the solvers then track the tool point.
    fn with_tool(&self, tool: &Bound<'_, PyAny>) -> PyResult<Self> {
        let tool = read_transform(tool, "tool")?;
        let inner = self
            .inner
            .clone()
            .with_tool(tool)
            .map_err(|e| value_error("tool", e))?;
        let mut frames = self.frames.clone();
        frames.push(("tool".to_owned(), self.inner.dof(), {
            let tip = self.inner.arm().tip_frame();
            tip.compose(&tool)
        }));
        Ok(Self {
            inner,
            joint_names: self.joint_names.clone(),
            frames,
            source: self.source.clone(),
            tool: Some(self.tool.map_or(tool, |t| t.compose(&tool))),
            collision: self.collision.clone(),
            base_note: self.base_note.clone(),
            chain_links: self.chain_links,
        })
    }

    /// The robot's collision shapes as `(link name, Sphere or Capsule)`, each in its link's
    /// own frame, in the order `clearance(..., return_pair=True)` numbers them: the built-in
    /// model for the iiwa14, the file's `<collision>` primitives for a URDF robot (a
    /// cylinder as the capsule on its whole axis, a box as the smaller of its bounding
    /// sphere and capsule), then what `with_collision_shapes` set.
    #[getter]
    fn collision_shapes(&self, py: Python<'_>) -> PyResult<Vec<(String, Py<PyAny>)>> {
        self.collision
            .shapes
            .iter()
            .map(|(link, g)| Ok((link.clone(), shape_object(py, g)?)))
            .collect()
    }

    /// Links whose collision geometry in the URDF file is only meshes (not read) and that
    /// have no shape: give them some with `with_collision_shapes`.
    #[getter]
    fn links_without_collision(&self) -> Vec<String> {
        self.collision.without.clone()
    }

    /// The self-collision pairs `(i, j)` of shape indices the clearance checks.
    #[getter]
    fn self_collision_pairs(&self) -> Vec<(usize, usize)> {
        self.collision.model.self_pairs().collect()
    }

    /// The same robot with the collision shapes of the links in `shapes` (a dict
    /// `{link name: [Sphere or Capsule, ...]}`, each shape in that link's own frame; `[]`
    /// removes a link's shapes) replacing theirs; the other links keep theirs.
    /// `self_collision` is False (no self-collision pair), True (every pair of shapes on
    /// links at least two apart), a link gap >= 2 (the built-in iiwa14 model uses 4), or
    /// None to keep the robot's rule.
    /// Link names are those of `frame_names`. Raises `ValueError` naming a link the robot
    /// does not have, or a shape beyond the 64 a model holds; the robot is unchanged.
    #[pyo3(signature = (shapes, self_collision=None))]
    fn with_collision_shapes(
        &self,
        shapes: &Bound<'_, PyAny>,
        self_collision: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        shapes::with_collision_shapes(self, shapes, self_collision)
    }

    /// The same robot with a capsule along each segment of the chain between joint
    /// origins, added to the shapes it has: a usable collision model in one line for a
    /// robot whose links carry meshes only. `radius` (m) is one value for every segment or
    /// m + 1 values (None leaves a segment out): segment 0 runs from the base frame's origin
    /// to the first joint, segment k from joint k to joint k + 1, segment m from the last
    /// joint to the tip (the tool point after `with_tool`). Each capsule goes on the link
    /// its segment moves with, and the links of the chain then no longer count as without
    /// collision (`links_without_collision` keeps only links off the chain). Raises
    /// `ValueError` for a negative or non-finite radius, a sequence of another length, or
    /// a model beyond 64 shapes; the robot is unchanged.
    #[pyo3(signature = (radius))]
    fn with_chain_capsules(&self, radius: &Bound<'_, PyAny>) -> PyResult<Self> {
        shapes::with_chain_capsules(self, radius)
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

    /// The differential-drive cart, or None when the base is another kind.
    #[getter]
    fn cart(&self) -> Option<PyDiffDriveCart> {
        self.inner.cart().map(|c| PyDiffDriveCart { inner: *c })
    }

    /// The base: a `DiffDriveCart`, `FixedBase`, `OmniBase` or `RailBase`.
    #[getter]
    fn base(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        base_object(py, self.inner.base())
    }

    /// "diff_drive", "fixed", "omni" or "rail".
    #[getter]
    fn base_kind(&self) -> &'static str {
        self.inner.base().kind()
    }

    /// The arm's mount: the 4×4 transform from the base frame to the arm's base.
    #[getter]
    fn mount<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        homogeneous(py, self.inner.mount().to_isometry())
    }

    /// World tip position F(Θ) (3,) for the state [x, y, psi, q1..qm] (eq. 2), or (n, 3)
    /// for a batch of states (n, m + 3), evaluated in Rust with the GIL released.
    fn forward<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        match read_states(&self.inner, state, "state")? {
            States::One(s) => Ok(array1(py, &vec3(self.inner.forward(&s))).into_any()),
            States::Many(states) => forward_many(py, &self.inner, &states),
        }
    }

    /// World tip pose for a state: a 4×4 homogeneous transform; (n, 4, 4) for a batch of
    /// states (n, m + 3), evaluated in Rust with the GIL released.
    fn forward_pose<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        match read_states(&self.inner, state, "state")? {
            States::One(s) => Ok(homogeneous(py, self.inner.forward_pose(&s))?.into_any()),
            States::Many(states) => forward_pose_many(py, &self.inner, &states),
        }
    }

    /// The 6 × (b + m) world Jacobian of the tip at a state: rows are the linear velocity
    /// (3) then the angular velocity (3); columns are the b base commands (a cart's left and
    /// right wheel speeds, rad/s; an omnidirectional base's vx, vy, omega; a rail's carriage
    /// speed, m/s; none for a fixed base), then the m joints, so that [v; ω] = J·[u, θ̇].
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let s = self.read_state(state, "state")?;
        let j = self.inner.pose_jacobian(&s);
        let dof = self.inner.dof();
        let cols: Vec<(Vector3<f64>, Vector3<f64>)> = (0..j.base_columns)
            .map(|w| (j.base_linear[w], j.base_angular[w]))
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

    /// Arm tip position f(q) (3,) in the arm's base frame for joint positions q (m,): the
    /// frame after `mount` (for a URDF robot, after its leading fixed joints), not the base
    /// link's frame; `arm_forward_in_base_link` answers in that.
    fn arm_forward<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.read_joints(q, "q")?;
        Ok(array1(py, &vec3(self.inner.arm_forward(&q))))
    }

    /// Arm tip position (3,) in the base link's frame for joint positions q (m,): `mount`
    /// composed with `arm_forward(q)`. For a URDF robot this is the frame of its base link
    /// (the frame pinocchio answers in for that link); for the built-in robot, the cart's
    /// frame on the ground. Equal to `forward` with the base at the origin heading along x.
    fn arm_forward_in_base_link<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = self.read_joints(q, "q")?;
        Ok(array1(py, &vec3(self.inner.arm_forward_in_base_link(&q))))
    }

    /// Arm tip pose in the base link's frame (see `arm_forward_in_base_link`) for joint
    /// positions q: a 4×4 homogeneous transform, `mount @ arm_pose(q)`.
    fn arm_pose_in_base_link<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = self.read_joints(q, "q")?;
        homogeneous(py, self.inner.arm_pose_in_base_link(&q))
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
        let p = self.inner.arm_base_pose(s.cart).translation.vector;
        Ok(array1(py, &vec3(p)))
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

    /// The smallest signed distance (m) between the robot at `state` and `obstacles`: see
    /// `baornn.clearance`, which this calls.
    #[pyo3(signature = (state, obstacles, robot_shapes=None, self_pairs=None, return_pair=false))]
    fn clearance<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        obstacles: &Bound<'py, PyAny>,
        robot_shapes: Option<&Bound<'py, PyAny>>,
        self_pairs: Option<&Bound<'py, PyAny>>,
        return_pair: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        crate::obstacles::clearance_of(
            py,
            &self.inner,
            &self.collision.model,
            &self.collision.without,
            state,
            obstacles,
            robot_shapes,
            self_pairs,
            return_pair,
        )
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

    /// Pickling: the built-in iiwa14 as `iiwa14(base=..., mount=...)`, a URDF robot as
    /// `from_urdf` on its URDF text (the file is not needed where it is unpickled), then the
    /// tool offset and the shapes `with_collision_shapes` set (see
    /// `baornn._pickle.rebuild_robot`).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        pickle::reduce(slf)
    }

    fn __repr__(&self) -> String {
        let base = Python::attach(|py| {
            self.base(py)
                .and_then(|b| b.bind(py).repr().map(|r| r.to_string()))
                .unwrap_or_else(|_| self.inner.base().kind().to_owned())
        });
        format!(
            "MobileManipulator(dof={}, joints={:?}, base={base})",
            self.inner.dof(),
            self.joint_names,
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

/// The smallest signed distance (m) between the robot's collision shapes at `state` and the
/// `obstacles` (and between its self-collision pairs): positive apart, 0 at contact,
/// negative when overlapping (minus the depth of the deepest point; exact for spheres and
/// half-spaces). `inf` when there is nothing to check.
///
/// The robot's own collision model is used (`robot.collision_shapes`: the built-in
/// conservative one for the iiwa14, the file's primitives for a URDF robot, or what
/// `robot.with_collision_shapes` set); a robot without one raises `ValueError`.
/// `robot_shapes` replaces it for this call: a list of `(link, Sphere or Capsule)` in that
/// link's frame (link 0 = arm base, i = the link after joint i, or "cart" / "tip"). `self_pairs` replaces
/// the self-collision pairs by `(i, j)` shape indices (links at least two apart; `[]` for
/// none; the built-in model checks bodies four or more links apart). With
/// `return_pair=True`, returns `(distance, pair)`, pair being `("obstacle", shape_index,
/// obstacle_index)`, `("self", i, j)` or None.
#[pyfunction]
#[pyo3(signature = (robot, state, obstacles, robot_shapes=None, self_pairs=None, return_pair=false))]
pub fn clearance<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyMobileManipulator>,
    state: &Bound<'py, PyAny>,
    obstacles: &Bound<'py, PyAny>,
    robot_shapes: Option<&Bound<'py, PyAny>>,
    self_pairs: Option<&Bound<'py, PyAny>>,
    return_pair: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let robot = robot.get();
    crate::obstacles::clearance_of(
        py,
        &robot.inner,
        &robot.collision.model,
        &robot.collision.without,
        state,
        obstacles,
        robot_shapes,
        self_pairs,
        return_pair,
    )
}
