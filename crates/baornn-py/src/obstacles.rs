//! `Sphere`, `Capsule`, `Box`, `Cylinder`, `HalfSpace` and `clearance`: obstacles and the robot's
//! clearance to them, wrapping `mm_kinematics::collision`.
//!
//! The classes are frozen values (compare with `==`, pickle, print); every constructor
//! checks its arguments and raises `ValueError` naming the one at fault.

use baornn_core::CLEARANCE_OBSTACLES;
use mm_kinematics::collision::ObstacleSet;
use mm_kinematics::collision::{
    self as geo, iiwa14_collision_model, Body, ClearancePair, CollisionModel, GeometryError,
    GeometryField, LinkGeometry, Obstacle,
};
use mm_kinematics::MobileManipulator;
use nalgebra::{Matrix3, Vector3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString, PyTuple};

use crate::args::{finite, read_matrix, read_vector, type_error, type_name, value_error};
use crate::convert::{read_state, CAPACITY};

/// Shape capacity of a Python collision model.
pub const SHAPE_CAPACITY: usize = 64;

/// `ValueError` naming the constructor argument a [`GeometryError`] is about.
fn geometry_error(e: GeometryError) -> PyErr {
    let name = match e {
        GeometryError::NonFinite { field, .. } => field.name(),
        GeometryError::NegativeRadius { .. } => GeometryField::Radius.name(),
        GeometryError::NonPositiveHalfExtent { .. } => GeometryField::HalfExtents.name(),
        GeometryError::ZeroLength { .. } => GeometryField::B.name(),
        GeometryError::NonUnitNormal { .. } => GeometryField::Normal.name(),
        GeometryError::NonOrthonormalRotation { .. } => GeometryField::Rotation.name(),
        GeometryError::NoSuchLink { .. } | GeometryError::Full { .. } => "robot_shapes",
        GeometryError::NoSuchShape { .. } | GeometryError::AdjacentPair { .. } => "self_pairs",
        GeometryError::ModelMismatch { .. } => "robot",
    };
    value_error(name, e)
}

fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    let mut v = [0.0; 3];
    read_vector(obj, name, &mut v)?;
    Ok(Vector3::from(v))
}

fn tuple3(v: Vector3<f64>) -> (f64, f64, f64) {
    (v.x, v.y, v.z)
}

/// A ball of `radius` (m, ≥ 0) around `center` (3,).
#[pyclass(name = "Sphere", module = "baornn", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PySphere {
    pub(crate) inner: geo::Sphere,
}

#[pymethods]
impl PySphere {
    #[new]
    fn new(center: &Bound<'_, PyAny>, radius: f64) -> PyResult<Self> {
        let center = vec3(center, "center")?;
        let inner = geo::Sphere::new(center, radius).map_err(geometry_error)?;
        Ok(Self { inner })
    }

    /// Centre, m.
    #[getter]
    fn center(&self) -> (f64, f64, f64) {
        tuple3(self.inner.center())
    }

    /// Radius, m.
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius()
    }

    fn __getnewargs__(&self) -> ((f64, f64, f64), f64) {
        (self.center(), self.radius())
    }

    fn __repr__(&self) -> String {
        format!(
            "Sphere(center={:?}, radius={})",
            self.center(),
            self.radius()
        )
    }
}

/// The points within `radius` (m, ≥ 0) of the segment from `a` to `b` (a pillar, a pipe;
/// `a == b` is a sphere).
#[pyclass(name = "Capsule", module = "baornn", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyCapsule {
    pub(crate) inner: geo::Capsule,
}

#[pymethods]
impl PyCapsule {
    #[new]
    fn new(a: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>, radius: f64) -> PyResult<Self> {
        let a = vec3(a, "a")?;
        let b = vec3(b, "b")?;
        let inner = geo::Capsule::new(a, b, radius).map_err(geometry_error)?;
        Ok(Self { inner })
    }

    /// First end of the core segment, m.
    #[getter]
    fn a(&self) -> (f64, f64, f64) {
        tuple3(self.inner.a())
    }

    /// Second end of the core segment, m.
    #[getter]
    fn b(&self) -> (f64, f64, f64) {
        tuple3(self.inner.b())
    }

    /// Radius, m.
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius()
    }

    #[allow(clippy::type_complexity)]
    fn __getnewargs__(&self) -> ((f64, f64, f64), (f64, f64, f64), f64) {
        (self.a(), self.b(), self.radius())
    }

    fn __repr__(&self) -> String {
        format!(
            "Capsule(a={:?}, b={:?}, radius={})",
            self.a(),
            self.b(),
            self.radius()
        )
    }
}

/// A solid cylinder with flat caps centred at `a` and `b` (3,, distinct) and `radius` (m,
/// ≥ 0) about the axis between them (a post, a table leg).
#[pyclass(name = "Cylinder", module = "baornn", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyCylinder {
    pub(crate) inner: geo::Cylinder,
}

#[pymethods]
impl PyCylinder {
    #[new]
    fn new(a: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>, radius: f64) -> PyResult<Self> {
        let a = vec3(a, "a")?;
        let b = vec3(b, "b")?;
        let inner = geo::Cylinder::new(a, b, radius).map_err(geometry_error)?;
        Ok(Self { inner })
    }

    /// Centre of the first cap, m.
    #[getter]
    fn a(&self) -> (f64, f64, f64) {
        tuple3(self.inner.a())
    }

    /// Centre of the second cap, m.
    #[getter]
    fn b(&self) -> (f64, f64, f64) {
        tuple3(self.inner.b())
    }

    /// Radius, m.
    #[getter]
    fn radius(&self) -> f64 {
        self.inner.radius()
    }

    #[allow(clippy::type_complexity)]
    fn __getnewargs__(&self) -> ((f64, f64, f64), (f64, f64, f64), f64) {
        (self.a(), self.b(), self.radius())
    }

    fn __repr__(&self) -> String {
        format!(
            "Cylinder(a={:?}, b={:?}, radius={})",
            self.a(),
            self.b(),
            self.radius()
        )
    }
}

type Rows = ((f64, f64, f64), (f64, f64, f64), (f64, f64, f64));

/// A solid box: `center` (3,), `half_extents` (3,, each > 0) along its own axes, and
/// `rotation` (3, 3), whose columns are those axes in the world (orthonormal within 1e-6;
/// None: axis-aligned).
#[pyclass(name = "Box", module = "baornn", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyBox {
    pub(crate) inner: geo::OrientedBox,
}

#[pymethods]
impl PyBox {
    #[new]
    #[pyo3(signature = (center, half_extents, rotation=None))]
    fn new(
        center: &Bound<'_, PyAny>,
        half_extents: &Bound<'_, PyAny>,
        rotation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let center = vec3(center, "center")?;
        let half_extents = vec3(half_extents, "half_extents")?;
        let rotation = match rotation {
            None => Matrix3::identity(),
            Some(r) if r.is_none() => Matrix3::identity(),
            Some(r) => {
                let (rows, values) = read_matrix(r, "rotation", 3)?;
                if rows != 3 {
                    return Err(value_error(
                        "rotation",
                        format!("expected shape (3, 3), got ({rows}, 3)"),
                    ));
                }
                Matrix3::from_row_slice(&values)
            }
        };
        let inner =
            geo::OrientedBox::new(center, half_extents, rotation).map_err(geometry_error)?;
        Ok(Self { inner })
    }

    /// Centre, m.
    #[getter]
    fn center(&self) -> (f64, f64, f64) {
        tuple3(self.inner.center())
    }

    /// Half the edge lengths along the box's axes, m.
    #[getter]
    fn half_extents(&self) -> (f64, f64, f64) {
        tuple3(self.inner.half_extents())
    }

    /// The box's axes as the columns of a rotation matrix, as three rows.
    #[getter]
    fn rotation(&self) -> Rows {
        let r = self.inner.rotation();
        let row = |i: usize| (r[(i, 0)], r[(i, 1)], r[(i, 2)]);
        (row(0), row(1), row(2))
    }

    fn __getnewargs__(&self) -> ((f64, f64, f64), (f64, f64, f64), Rows) {
        (self.center(), self.half_extents(), self.rotation())
    }

    fn __repr__(&self) -> String {
        let center = self.center();
        let half = self.half_extents();
        if self.inner.rotation() == Matrix3::identity() {
            format!("Box(center={center:?}, half_extents={half:?})")
        } else {
            format!(
                "Box(center={center:?}, half_extents={half:?}, rotation={:?})",
                self.rotation()
            )
        }
    }
}

/// The solid side of a plane (a floor, a wall): `normal` (3,, unit length within 1e-9)
/// points to the free side, where `normal · x ≥ offset` (m).
#[pyclass(name = "HalfSpace", module = "baornn", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyHalfSpace {
    pub(crate) inner: geo::HalfSpace,
}

#[pymethods]
impl PyHalfSpace {
    #[new]
    fn new(normal: &Bound<'_, PyAny>, offset: f64) -> PyResult<Self> {
        let normal = vec3(normal, "normal")?;
        finite("offset", offset)?;
        let inner = geo::HalfSpace::new(normal, offset).map_err(geometry_error)?;
        Ok(Self { inner })
    }

    /// Unit normal towards the free side.
    #[getter]
    fn normal(&self) -> (f64, f64, f64) {
        tuple3(self.inner.normal())
    }

    /// Offset of the plane along the normal, m.
    #[getter]
    fn offset(&self) -> f64 {
        self.inner.offset()
    }

    fn __getnewargs__(&self) -> ((f64, f64, f64), f64) {
        (self.normal(), self.offset())
    }

    fn __repr__(&self) -> String {
        format!(
            "HalfSpace(normal={:?}, offset={})",
            self.normal(),
            self.offset()
        )
    }
}

/// The obstacles of a Python iterable of `Sphere`, `Capsule`, `Box`, `Cylinder` and
/// `HalfSpace`.
pub(crate) fn read_obstacles(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Obstacle>> {
    if obj.is_instance_of::<PyString>() {
        return Err(type_error(name, "expected a list of obstacles, got str"));
    }
    let iter = obj.try_iter().map_err(|_| {
        type_error(
            name,
            format!("expected a list of obstacles, got {}", type_name(obj)),
        )
    })?;
    let mut out = Vec::new();
    for (i, item) in iter.enumerate() {
        let item = item?;
        out.push(read_obstacle(&item).ok_or_else(|| {
            type_error(
                &format!("{name}[{i}]"),
                format!(
                    "expected a Sphere, Capsule, Box, Cylinder or HalfSpace, got {}",
                    type_name(&item)
                ),
            )
        })?);
    }
    Ok(out)
}

fn read_obstacle(item: &Bound<'_, PyAny>) -> Option<Obstacle> {
    if let Ok(s) = item.cast::<PySphere>() {
        return Some(s.get().inner.into());
    }
    if let Ok(c) = item.cast::<PyCapsule>() {
        return Some(c.get().inner.into());
    }
    if let Ok(b) = item.cast::<PyBox>() {
        return Some(b.get().inner.into());
    }
    if let Ok(c) = item.cast::<PyCylinder>() {
        return Some(c.get().inner.into());
    }
    if let Ok(h) = item.cast::<PyHalfSpace>() {
        return Some(h.get().inner.into());
    }
    None
}

/// The robot's own collision model, or a `ValueError` naming `argument` when it has none.
pub(crate) fn robot_model(
    model: &CollisionModel<SHAPE_CAPACITY>,
    meshes: &[String],
    argument: &str,
) -> PyResult<CollisionModel<SHAPE_CAPACITY>> {
    if model.is_empty() {
        let hint = if meshes.is_empty() {
            String::new()
        } else {
            format!(" (links with mesh collision geometry only: {meshes:?})")
        };
        return Err(value_error(
            argument,
            format!(
                "this robot has no collision model{hint}; give it shapes with \
                 robot.with_collision_shapes({{link name: [Sphere or Capsule, ...]}})"
            ),
        ));
    }
    Ok(*model)
}

/// A `Body` from a Python link: an int 0..=dof (0 = arm base), "cart" or "tip".
fn read_body(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Body> {
    if let Ok(s) = obj.extract::<String>() {
        return match s.as_str() {
            "cart" => Ok(Body::Cart),
            "tip" => Ok(Body::Tip),
            _ => Err(value_error(
                name,
                format!("expected a link index, 'cart' or 'tip', got {s:?}"),
            )),
        };
    }
    let link: i64 = obj.extract().map_err(|_| {
        type_error(
            name,
            format!(
                "expected a link index, 'cart' or 'tip', got {}",
                type_name(obj)
            ),
        )
    })?;
    usize::try_from(link)
        .map(Body::Link)
        .map_err(|_| value_error(name, format!("link index must be >= 0, got {link}")))
}

/// The collision model: the built-in one for the iiwa14, else the caller's `robot_shapes`.
fn read_model(
    dof: usize,
    own: &CollisionModel<SHAPE_CAPACITY>,
    meshes: &[String],
    robot_shapes: Option<&Bound<'_, PyAny>>,
    self_pairs: Option<&Bound<'_, PyAny>>,
) -> PyResult<CollisionModel<SHAPE_CAPACITY>> {
    let mut model = match robot_shapes.filter(|s| !s.is_none()) {
        None => robot_model(own, meshes, "robot_shapes")?,
        Some(shapes) => {
            let mut model = CollisionModel::<SHAPE_CAPACITY>::new(dof);
            let iter = shapes.try_iter().map_err(|_| {
                type_error(
                    "robot_shapes",
                    "expected a list of (link, Sphere or Capsule)",
                )
            })?;
            for (i, item) in iter.enumerate() {
                let name = format!("robot_shapes[{i}]");
                let item = item?;
                let (link, shape): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item
                    .extract()
                    .map_err(|_| type_error(&name, "expected a pair (link, Sphere or Capsule)"))?;
                let body = read_body(&link, &name)?;
                let geometry: LinkGeometry = if let Ok(s) = shape.cast::<PySphere>() {
                    s.get().inner.into()
                } else if let Ok(c) = shape.cast::<PyCapsule>() {
                    c.get().inner.into()
                } else {
                    return Err(type_error(
                        &name,
                        format!(
                            "robot shapes are spheres or capsules, got {}",
                            type_name(&shape)
                        ),
                    ));
                };
                model
                    .push(body, geometry)
                    .map_err(|e| value_error(&name, e))?;
            }
            model
        }
    };
    if let Some(pairs) = self_pairs.filter(|p| !p.is_none()) {
        model.clear_self_pairs();
        let iter = pairs
            .try_iter()
            .map_err(|_| type_error("self_pairs", "expected a list of (i, j) shape indices"))?;
        for item in iter {
            let (i, j): (usize, usize) = item?
                .extract()
                .map_err(|_| type_error("self_pairs", "expected pairs (i, j) of shape indices"))?;
            model.add_self_pair(i, j).map_err(geometry_error)?;
        }
    }
    Ok(model)
}

/// The shared body of `baornn.clearance` and `MobileManipulator.clearance`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn clearance_of<'py>(
    py: Python<'py>,
    robot: &MobileManipulator<CAPACITY>,
    own: &CollisionModel<SHAPE_CAPACITY>,
    meshes: &[String],
    state: &Bound<'py, PyAny>,
    obstacles: &Bound<'py, PyAny>,
    robot_shapes: Option<&Bound<'py, PyAny>>,
    self_pairs: Option<&Bound<'py, PyAny>>,
    return_pair: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let s = read_state(robot, state, "state")?;
    let obstacles = read_obstacles(obstacles, "obstacles")?;
    let model = read_model(robot.dof(), own, meshes, robot_shapes, self_pairs)?;
    let poses = robot.link_poses(&s);
    let c = geo::clearance(&model, &poses, &obstacles).map_err(geometry_error)?;
    if !return_pair {
        return Ok(c.distance.into_pyobject(py)?.into_any());
    }
    let pair = match c.pair {
        None => py.None().into_bound(py),
        Some(ClearancePair::Obstacle { shape, obstacle }) => {
            ("obstacle", shape, obstacle).into_pyobject(py)?.into_any()
        }
        Some(ClearancePair::SelfCollision { first, second }) => {
            ("self", first, second).into_pyobject(py)?.into_any()
        }
    };
    Ok(PyTuple::new(py, [c.distance.into_pyobject(py)?.into_any(), pair])?.into_any())
}

/// The built-in iiwa14 collision model as `(link, Capsule)` pairs in link coordinates (the
/// capsules of Drake's primitive cylinders, links 0-5, and of its wrist spheres, links 6-7,
/// each radius padded by 1 cm), for drawing or as a start for `robot_shapes`.
#[pyfunction]
pub fn iiwa14_collision_shapes() -> Vec<(usize, PyCapsule)> {
    iiwa14_collision_model::<SHAPE_CAPACITY>()
        .shapes()
        .iter()
        .map(|s| {
            let link = match s.body {
                Body::Link(i) => i,
                Body::Cart | Body::Tip => 0,
            };
            (
                link,
                PyCapsule {
                    inner: s.geometry.capsule(),
                },
            )
        })
        .collect()
}

// --- Obstacles of a controller or a run: capacity, clearance per tick, and how a run records
// them. ---------------------------------------------------------------------------------------

/// `obstacles` in the fixed-capacity set a clearance constraint holds; more than
/// [`CLEARANCE_OBSTACLES`] is a `ValueError` naming `name`.
///
/// [`CLEARANCE_OBSTACLES`]: baornn_core::CLEARANCE_OBSTACLES
pub(crate) fn obstacle_set(
    obstacles: &[Obstacle],
    name: &str,
) -> PyResult<ObstacleSet<CLEARANCE_OBSTACLES>> {
    let mut set = ObstacleSet::new();
    for o in obstacles {
        set.push(*o).map_err(|_| {
            value_error(
                name,
                format!(
                    "at most {CLEARANCE_OBSTACLES} obstacles, got {}",
                    obstacles.len()
                ),
            )
        })?;
    }
    Ok(set)
}

fn list3(v: Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// An obstacle as a plain dict (`kind` and the constructor's arguments as floats and lists),
/// as `Run.params["obstacles"]` records it, so that it goes to JSON as it is.
pub(crate) fn obstacle_dict<'py>(py: Python<'py>, o: &Obstacle) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match o {
        Obstacle::Sphere(s) => {
            d.set_item("kind", "sphere")?;
            d.set_item("center", list3(s.center()))?;
            d.set_item("radius", s.radius())?;
        }
        Obstacle::Capsule(c) => {
            d.set_item("kind", "capsule")?;
            d.set_item("a", list3(c.a()))?;
            d.set_item("b", list3(c.b()))?;
            d.set_item("radius", c.radius())?;
        }
        Obstacle::Box(b) => {
            let r = b.rotation();
            let rows: Vec<[f64; 3]> = (0..3).map(|i| [r[(i, 0)], r[(i, 1)], r[(i, 2)]]).collect();
            d.set_item("kind", "box")?;
            d.set_item("center", list3(b.center()))?;
            d.set_item("half_extents", list3(b.half_extents()))?;
            d.set_item("rotation", rows)?;
        }
        Obstacle::Cylinder(c) => {
            d.set_item("kind", "cylinder")?;
            d.set_item("a", list3(c.a()))?;
            d.set_item("b", list3(c.b()))?;
            d.set_item("radius", c.radius())?;
        }
        Obstacle::HalfSpace(h) => {
            d.set_item("kind", "half_space")?;
            d.set_item("normal", list3(h.normal()))?;
            d.set_item("offset", h.offset())?;
        }
    }
    Ok(d)
}

/// An obstacle as its Python class (`Sphere`, `Capsule`, `Box`, `Cylinder`, `HalfSpace`).
pub(crate) fn obstacle_object<'py>(py: Python<'py>, o: &Obstacle) -> PyResult<Bound<'py, PyAny>> {
    Ok(match *o {
        Obstacle::Sphere(inner) => Bound::new(py, PySphere { inner })?.into_any(),
        Obstacle::Capsule(inner) => Bound::new(py, PyCapsule { inner })?.into_any(),
        Obstacle::Box(inner) => Bound::new(py, PyBox { inner })?.into_any(),
        Obstacle::Cylinder(inner) => Bound::new(py, PyCylinder { inner })?.into_any(),
        Obstacle::HalfSpace(inner) => Bound::new(py, PyHalfSpace { inner })?.into_any(),
    })
}
