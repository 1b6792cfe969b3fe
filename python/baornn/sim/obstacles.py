"""baornn obstacle shapes (`Sphere`, `Capsule`, `Box`, `Cylinder`, `HalfSpace`) as MuJoCo
geoms of the world body."""

from __future__ import annotations

import mujoco
import numpy as np

import baornn

from .contacts import OBSTACLE, hits


def quat_of(rotation) -> list[float]:
    """The unit quaternion (w, x, y, z) of a rotation matrix (3, 3)."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(rotation, dtype=float).reshape(9))
    return q.tolist()


def _plane_quat(normal) -> list[float]:
    """The rotation taking +z (a MuJoCo plane's free side) onto `normal`."""
    n = np.asarray(normal, dtype=float)
    q = np.zeros(4)
    mujoco.mju_quatZ2Vec(q, n)
    return q.tolist()


def add_obstacle(body, shape, name: str, rgba=(0.85, 0.3, 0.3, 0.6)):
    """Adds `shape` to `body` (the world body) as a geom named `name`; returns the geom.
    A `HalfSpace` (free side n·x >= offset) becomes a plane through n·offset facing n."""
    kw = dict(name=name, rgba=list(rgba), contype=OBSTACLE, conaffinity=hits(OBSTACLE))
    if isinstance(shape, baornn.Sphere):
        return body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=list(shape.center),
                             size=[shape.radius, 0, 0], **kw)
    if isinstance(shape, baornn.Capsule):
        a, b = np.asarray(shape.a), np.asarray(shape.b)
        if np.linalg.norm(b - a) < 1e-12:
            return body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=a.tolist(),
                                 size=[shape.radius, 0, 0], **kw)
        return body.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                             fromto=[*a.tolist(), *b.tolist()], size=[shape.radius, 0, 0], **kw)
    if isinstance(shape, baornn.Box):
        rotation = shape.rotation if shape.rotation is not None else np.eye(3)
        return body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, pos=list(shape.center),
                             quat=quat_of(rotation), size=list(shape.half_extents), **kw)
    if isinstance(shape, baornn.Cylinder):
        a, b = np.asarray(shape.a), np.asarray(shape.b)
        return body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                             fromto=[*a.tolist(), *b.tolist()], size=[shape.radius, 0, 0], **kw)
    if isinstance(shape, baornn.HalfSpace):
        n = np.asarray(shape.normal, dtype=float)
        return body.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, pos=(n * shape.offset).tolist(),
                             quat=_plane_quat(n), size=[0, 0, 0.05], **kw)
    raise TypeError(
        "obstacles: expected Sphere, Capsule, Box, Cylinder or HalfSpace, got "
        f"{type(shape).__name__}")
