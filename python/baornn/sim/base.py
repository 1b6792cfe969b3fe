"""The simulated base under the arm, for each base kind.

Floor convention: the ground is the plane z = 0 of the world, and the robot's base frame
(the frame `robot.forward` puts at (x, y, psi)) lies on it, so MuJoCo's world is baornn's
world and a tip height is a height above the ground. A differential-drive cart's wheel axle
is at height r (the cart's wheel radius) under the base frame's reference point offset by
-d along the heading, so the wheels touch the ground at z = 0; a URDF robot's base link is
taken to be on the ground the same way (its own base geometry is not simulated: the chassis
below replaces it).

- `diff_drive`: a free-jointed chassis (a box of `Chassis.mass`) on four frictionless
  spherical casters at its corners, and two driven wheels (hinges with velocity servos,
  torque-limited, on friction) on sprung suspensions that press them onto the ground with
  a set share of the robot's weight. The cart can roll, skid, slip sideways, rock and tip.
  Why the springs: a rigid cart on four or more points stands on three of them, and as the
  arm's weight moves it rocks between them; with the casters on the centre line (an earlier
  layout) one drive wheel carried under 50 N for 17-57 % of the time, skidded when the cart
  braked, and the cart ran off the path the controller had planned (into the pillar of the
  clearance scenario). Drive units of wheeled robots are sprung for the same reason.
- `omni`: the base moves on planar joints (slide x, slide y, hinge yaw) with velocity servos;
  the body-velocity command (vx, vy, omega) is turned into the world frame every physics
  step. Nothing touches the ground.
- `rail`: the base is a carriage on one slide joint along the initial state's heading, through
  its position (the rail), with a velocity servo taking the carriage speed v; it never turns.
  Nothing touches the ground.
- `fixed`: the base is welded to the world at the initial state's (x, y, psi).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .contacts import BASE, HELD_BASE, WHEEL, hits


@dataclass(frozen=True)
class Chassis:
    """Mass and geometry of the simulated base (defaults: a 70 kg cart, the issue's
    scenario). Lengths in m, masses in kg, torques in N m, gains in N m s/rad.

    mass: chassis mass (the wheels and casters come on top). length, width: the chassis box
    along and across the heading (width None: the track 2R less a wheel width and 2 cm).
    bottom, top: heights of the box's faces (top None: the arm mount's height, at most
    0.5 m, at least bottom + 0.1). wheel_mass, wheel_width: each driven wheel.
    wheel_torque: the motor torque limit of each wheel. wheel_gain: its velocity servo gain (80 N m s/rad:
    a time constant of about 7 ms on the loaded cart).
    friction: wheel-ground sliding friction coefficient. caster_radius and caster_offset:
    the four casters, ahead of and behind the axle centre by caster_offset; caster_track:
    the distance between the left and right ones (None: the chassis width less a caster
    diameter). wheel_load: the share of the robot's weight each drive wheel's suspension
    presses it down with at its nominal height (the rest is on the casters);
    suspension_stiffness (N/m) and suspension_travel (m, each way) of that spring; it is
    damped critically for the wheel's mass. base_gain,
    base_force, base_torque: the omnidirectional base's velocity servos (N s/m, N, N m);
    a rail carriage's servo has base_gain and base_force.
    """

    mass: float = 70.0
    length: float = 0.7
    width: float | None = None
    bottom: float = 0.12
    top: float | None = None
    wheel_mass: float = 2.0
    wheel_width: float = 0.05
    wheel_torque: float = 40.0
    wheel_gain: float = 80.0
    friction: float = 1.0
    caster_radius: float = 0.05
    caster_offset: float = 0.28
    caster_track: float | None = None
    wheel_load: float = 0.15
    suspension_stiffness: float = 20000.0
    suspension_travel: float = 0.001
    base_gain: float = 5000.0
    base_force: float = 1000.0
    base_torque: float = 300.0


# Stiffer ground contact than MuJoCo's default (time constant 0.02 s): the tyres would
# otherwise sink some millimetres under 100 kg, and that sag is a tip error the controller
# cannot see in (x, y, psi, q). 5 ms keeps two physics steps of 1 ms per time constant.
GROUND_SOLREF = (0.005, 1.0)


@dataclass
class BaseParts:
    """What the model builder and the runner need to know about the base they made."""

    kind: str
    body: object  # the MjsBody the arm is attached to
    wheels: list[str]  # joint names of the driven wheels (left, right)
    wheel_bodies: list[str]
    contact_geoms: list[str]  # wheels and casters: their bottoms measure the lift
    contact_radii: list[float]
    planar_joints: list[str]  # omni: slide x, slide y, hinge yaw; rail: the slide
    suspensions: list[str] = field(default_factory=list)  # the drive wheels' slide joints


def _box_inertia(mass, size):
    a, b, c = (2 * s for s in size)
    return [mass * (b * b + c * c) / 12, mass * (a * a + c * c) / 12, mass * (a * a + b * b) / 12]


def chassis_box(robot, chassis: Chassis):
    """The chassis box of `robot`'s base kind in the base frame: (centre, half extents), or
    None for a fixed base (nothing simulated under the arm)."""
    kind = robot.base_kind
    if kind == "fixed":
        return None
    top = chassis.top
    if top is None:
        top = min(max(float(robot.mount[2, 3]), chassis.bottom + 0.1), 0.5)
    height = (top + chassis.bottom) / 2
    if kind in ("omni", "rail"):
        half = [chassis.length / 2, (chassis.width or 0.5) / 2, (top - chassis.bottom) / 2]
        return [0.0, 0.0, height], half
    cart = robot.cart
    width = chassis.width if chassis.width is not None else 2 * cart.R - chassis.wheel_width - 0.02
    if width <= 0:
        raise ValueError(f"chassis width: the cart's track 2R = {2 * cart.R} m leaves no room "
                         "between the wheels; give Chassis(width=...)")
    return [-cart.d, 0.0, height], [chassis.length / 2, width / 2, (top - chassis.bottom) / 2]


def chassis_shapes(robot, chassis: Chassis) -> list:
    """Two capsules along the heading that hold the chassis box (each covers one half of its
    width, whole length and height), in the base frame: what `run` adds to the controller's
    collision model with obstacles, so that it keeps the chassis clear as well as the arm."""
    box = chassis_box(robot, chassis)
    if box is None:
        return []
    import baornn

    (cx, cy, cz), (hx, hy, hz) = box
    radius = math.hypot(hy / 2, hz)
    return [baornn.Capsule([cx - hx, cy + side * hy / 2, cz], [cx + hx, cy + side * hy / 2, cz],
                           radius) for side in (1.0, -1.0)]


def add_base(spec, robot, chassis: Chassis, state) -> BaseParts:
    """Adds the base of `robot` (its kind) to `spec`'s world body, at `state`'s pose."""
    kind = robot.base_kind
    world = spec.worldbody
    box = chassis_box(robot, chassis)
    x, y, psi = (float(v) for v in state[:3])
    if kind == "fixed":
        body = world.add_body(name="baornn_base", pos=[x, y, 0.0],
                              quat=[math.cos(psi / 2), 0, 0, math.sin(psi / 2)])
        return BaseParts(kind, body, [], [], [], [], [])
    if kind == "omni":
        body = world.add_body(name="baornn_base", pos=[0, 0, 0])
        for name, jtype, axis in (("base_x", mujoco.mjtJoint.mjJNT_SLIDE, [1, 0, 0]),
                                  ("base_y", mujoco.mjtJoint.mjJNT_SLIDE, [0, 1, 0]),
                                  ("base_yaw", mujoco.mjtJoint.mjJNT_HINGE, [0, 0, 1])):
            body.add_joint(name=name, type=jtype, axis=axis)
        centre, half = box
        body.mass = chassis.mass
        body.ipos = centre
        body.inertia = _box_inertia(chassis.mass, half)
        body.explicitinertial = True
        body.add_geom(name="chassis", type=mujoco.mjtGeom.mjGEOM_BOX, size=half,
                      pos=centre, contype=HELD_BASE,
                      conaffinity=hits(HELD_BASE), density=0, rgba=[0.3, 0.3, 0.35, 1])
        return BaseParts(kind, body, [], [], [], [], ["base_x", "base_y", "base_yaw"])
    if kind == "rail":
        # The body's frame is the rail's start: its x axis is the rail, the slide its carriage.
        body = world.add_body(name="baornn_base", pos=[x, y, 0.0],
                              quat=[math.cos(psi / 2), 0, 0, math.sin(psi / 2)])
        body.add_joint(name="base_rail", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
        centre, half = box
        body.mass = chassis.mass
        body.ipos = centre
        body.inertia = _box_inertia(chassis.mass, half)
        body.explicitinertial = True
        body.add_geom(name="chassis", type=mujoco.mjtGeom.mjGEOM_BOX, size=half,
                      pos=centre, contype=HELD_BASE,
                      conaffinity=hits(HELD_BASE), density=0, rgba=[0.3, 0.3, 0.35, 1])
        return BaseParts(kind, body, [], [], [], [], ["base_rail"])
    cart = robot.cart
    r, R, d = cart.r, cart.R, cart.d
    body = world.add_body(name="baornn_base", pos=[x, y, 0.0],
                          quat=[math.cos(psi / 2), 0, 0, math.sin(psi / 2)])
    body.add_freejoint(name="base_free")
    centre, half = box
    body.mass = chassis.mass
    body.ipos = centre
    body.inertia = _box_inertia(chassis.mass, half)
    body.explicitinertial = True
    body.add_geom(name="chassis", type=mujoco.mjtGeom.mjGEOM_BOX, size=half, pos=centre,
                  contype=BASE, conaffinity=hits(BASE), density=0, rgba=[0.3, 0.3, 0.35, 1],
                  solref=list(GROUND_SOLREF))
    _check_suspension(chassis)
    wheels, wheel_bodies, geoms, radii, suspensions = [], [], [], [], []
    # The cylinder's axis is its local z; turned onto y (the axle) by 90 degrees about x.
    turn = [math.cos(math.pi / 4), math.sin(math.pi / 4), 0, 0]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        wb = body.add_body(name=f"wheel_{side}", pos=[-d, sign * R, r])
        # Positive is up; the spring's rest point is set once the model's weight is known
        # (`set_suspension_preload`), critically damped for the wheel alone.
        k, travel = chassis.suspension_stiffness, chassis.suspension_travel
        wb.add_joint(name=f"wheel_{side}_suspension", type=mujoco.mjtJoint.mjJNT_SLIDE,
                     axis=[0, 0, 1], stiffness=k, damping=2 * math.sqrt(k * chassis.wheel_mass),
                     range=[-travel, travel], limited=mujoco.mjtLimited.mjLIMITED_TRUE)
        suspensions.append(f"wheel_{side}_suspension")
        # Both axes +y: a positive speed rolls the cart forward, as baornn counts it.
        wb.add_joint(name=f"wheel_{side}_joint", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0])
        wb.add_geom(name=f"wheel_{side}", type=mujoco.mjtGeom.mjGEOM_CYLINDER, quat=turn,
                    size=[r, chassis.wheel_width / 2, 0], mass=chassis.wheel_mass,
                    friction=[chassis.friction, 0.005, 0.0001], condim=3, contype=WHEEL,
                    conaffinity=hits(WHEEL), solref=list(GROUND_SOLREF),
                    rgba=[0.1, 0.1, 0.1, 1])
        wheels.append(f"wheel_{side}_joint")
        wheel_bodies.append(f"wheel_{side}")
        geoms.append(f"wheel_{side}")
        radii.append(r)
    rc = chassis.caster_radius
    track = chassis.caster_track if chassis.caster_track is not None else 2 * (half[1] - rc)
    if not (math.isfinite(track) and track >= 0):
        raise ValueError(f"caster_track: expected a distance >= 0 m, got {track} (the chassis "
                         f"is {2 * half[1]} m wide)")
    corners = [(f"caster_{end}_{side}", sx * chassis.caster_offset, sy * track / 2)
               for end, sx in (("front", 1.0), ("back", -1.0))
               for side, sy in (("left", 1.0), ("right", -1.0))]
    for name, dx, dy in corners:
        # condim 1: a frictionless contact, the ideal swivel caster; the priority makes the
        # caster's condim (not the ground's) the contact's.
        body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=[-d + dx, dy, rc],
                      size=[rc, 0, 0], mass=0.5, condim=1, priority=1, contype=WHEEL,
                      conaffinity=hits(WHEEL), solref=list(GROUND_SOLREF),
                      rgba=[0.5, 0.5, 0.5, 1])
        geoms.append(name)
        radii.append(rc)
    return BaseParts(kind, body, wheels, wheel_bodies, geoms, radii, [], suspensions)


def _check_suspension(chassis: Chassis) -> None:
    checks = (("wheel_load", chassis.wheel_load, 0.0, 0.5),
              ("suspension_stiffness", chassis.suspension_stiffness, 0.0, math.inf),
              ("suspension_travel", chassis.suspension_travel, 0.0, math.inf))
    for name, value, low, high in checks:
        if not (math.isfinite(value) and low < value < high):
            raise ValueError(f"Chassis.{name}: expected a value in ({low}, {high}), got {value}")


def set_suspension_preload(model, chassis: Chassis, suspensions: list[str]) -> None:
    """Sets each drive wheel's spring so that at its nominal height (joint at 0) it presses
    the wheel down with `chassis.wheel_load` of the compiled `model`'s weight."""
    if not suspensions:
        return
    weight = float(np.sum(model.body_mass)) * float(np.linalg.norm(model.opt.gravity))
    for name in suspensions:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        # Passive force -k (q - q_spring): at q = 0 it is k q_spring, downwards for q_spring < 0.
        model.qpos_spring[model.jnt_qposadr[j]] = -chassis.wheel_load * weight / model.jnt_stiffness[j]
