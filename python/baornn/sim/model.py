"""A MuJoCo model of a `baornn.MobileManipulator`: the base (see `baornn.sim.base`), the
arm's chain with the inertials, joint damping, rotor inertias (armature) and torque limits of
its URDF, the robot's collision shapes as the arm's geoms, the obstacles, the servos and a
site `tip` at the tracked point.

The arm's kinematics are the URDF's own transforms, so MuJoCo's tip equals `robot.forward`
(to rounding) for every state; the built-in iiwa14 uses the Drake URDF its numbers come
from (shipped in `baornn/sim/data` with its licence).

Servos of each arm joint (gains scaled by the joint's inertia at the initial state, so one
bandwidth suits every joint): a velocity servo `kv (v_cmd - qdot)` and a feed-forward torque
(gravity and Coriolis, MuJoCo's bias force, and the joint damping at the commanded speed:
what a robot's own joint controller compensates); in
the "servo" arm mode also a position servo `kp (q_cmd - q)`. Their sum is clamped to the
URDF's effort limit, which is the torque the metrics compare against.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from . import _urdf
from .base import GROUND_SOLREF, BaseParts, Chassis, add_base, set_suspension_preload
from .contacts import ARM, BASE, GROUND, HELD_BASE, hits
from .obstacles import add_obstacle, quat_of

ARM_MODES = ("velocity", "servo")


@dataclass(frozen=True)
class Servo:
    """Arm servo tuning: `velocity_bandwidth` (rad/s) of the velocity loop; `bandwidth`
    (rad/s) and `damping_ratio` of the position loop in the "servo" arm mode;
    `default_effort` (N m or N) for joints whose URDF gives no effort limit.

    300 rad/s (48 Hz, a time constant of a third of the 10 ms control tick) is the velocity
    loop of an industrial drive; at 100 rad/s the servo's lag alone is a tick's worth of
    motion, and a controller closing its loop on the measured state at 100 Hz rings
    against it (the DLS tracked the paper circle at 31 mm so, at 2.3 mm with 300 rad/s)."""

    velocity_bandwidth: float = 300.0
    bandwidth: float = 2 * np.pi * 10.0
    damping_ratio: float = 1.0
    default_effort: float = 200.0


@dataclass
class SimModel:
    """A compiled model and the indices the runner reads and writes."""

    model: object  # mujoco.MjModel
    robot: object
    arm_mode: str
    base: str
    chassis: Chassis
    joint_names: list[str]
    qpos_adr: np.ndarray  # arm joints
    dof_adr: np.ndarray
    effort: np.ndarray
    velocity_actuators: np.ndarray
    torque_actuators: np.ndarray
    position_actuators: np.ndarray
    wheel_actuators: np.ndarray
    wheel_dof_adr: np.ndarray
    wheel_bodies: np.ndarray
    contact_geoms: np.ndarray
    contact_radii: np.ndarray
    planar_actuators: np.ndarray
    planar_qpos_adr: np.ndarray
    base_body: int
    tip_site: int
    obstacle_geoms: np.ndarray
    robot_geoms: dict = field(default_factory=dict)  # geom id -> body name
    fixed_pose: tuple = (0.0, 0.0, 0.0)

    def set_state(self, data, state) -> None:
        """Puts the robot at `state` [x, y, psi, q...] at rest, and updates the kinematics."""
        state = np.asarray(state, dtype=float)
        m = self.model
        data.qvel[:] = 0
        x, y, psi = state[:3]
        if self.base == "diff_drive":
            adr = m.jnt_qposadr[m.body_jntadr[self.base_body]]
            data.qpos[adr:adr + 7] = [x, y, 0.0, np.cos(psi / 2), 0, 0, np.sin(psi / 2)]
        elif self.base == "omni":
            data.qpos[self.planar_qpos_adr] = [x, y, psi]
        elif self.base == "rail":
            # The carriage's place on the rail (the build state's line): the state's
            # position projected on it; a state off the rail cannot be simulated.
            x0, y0, psi0 = self.fixed_pose
            data.qpos[self.planar_qpos_adr] = [(x - x0) * np.cos(psi0) + (y - y0) * np.sin(psi0)]
        data.qpos[self.qpos_adr] = state[3:]
        mujoco.mj_forward(m, data)

    def tip(self, data) -> np.ndarray:
        return data.site_xpos[self.tip_site].copy()


def _source(robot):
    """(URDF text, tip link, base link, pose of the URDF root in the base frame, tool)."""
    payload = robot.__reduce__()[1][0]
    if payload[0] == "iiwa14":
        _, _, mount, tool = payload[:4]
        return _urdf.builtin_iiwa14_xml(), "iiwa_link_ee", None, np.asarray(mount), tool
    _, (xml, tip, base_link, _, _), tool = payload[:3]
    return xml, tip, base_link, np.eye(4), tool


def _pos_quat(t):
    return t[:3, 3].tolist(), quat_of(t[:3, :3])


def _missing_inertials(chain) -> list[str]:
    """Links after a movable joint whose rigid group (the link and the links fixed to it
    further along the chain) has no mass."""
    missing, group, moving = [], [], False
    for joint, link in zip([None] + chain.joints, chain.links):
        if joint is not None and joint.kind != "fixed":
            if moving and not any(l.inertial and l.inertial.mass > 0 for l in group):
                missing.append(group[0].name)
            group, moving = [], True
        group.append(link)
    if moving and not any(l.inertial and l.inertial.mass > 0 for l in group):
        missing.append(group[0].name)
    return missing


def build(robot, state=None, obstacles=(), arm_mode: str = "velocity", physics_dt: float = 0.001,
          chassis: Chassis | None = None, servo: Servo | None = None,
          default_inertia: tuple[float, float] | None = None) -> SimModel:
    """The MuJoCo model of `robot` at `state` (default `robot.home()`), with `obstacles`
    (baornn shapes) as geoms.

    Every link after a movable joint needs mass: a URDF without `<inertial>` there raises a
    ValueError naming the links, unless `default_inertia=(mass, radius)` gives them a solid
    ball's inertia instead. `arm_mode`: "velocity" or "servo" (see the module docstring)."""
    if arm_mode not in ARM_MODES:
        raise ValueError(f"arm_mode: expected one of {ARM_MODES}, got {arm_mode!r}")
    if not (np.isfinite(physics_dt) and physics_dt > 0):
        raise ValueError(f"physics_dt: must be a positive number of seconds, got {physics_dt}")
    chassis = chassis or Chassis()
    servo = servo or Servo()
    state = robot.home() if state is None else np.asarray(state, dtype=float)
    xml, tip_link, base_link, root_pose, tool = _source(robot)
    chain = _urdf.parse_chain(xml, tip_link, base_link)
    missing = _missing_inertials(chain)
    if missing and default_inertia is None:
        raise ValueError(
            f"links without inertials: {missing} have no <inertial> with a mass > 0 (nor do "
            "the links fixed to them); add them to the URDF, or pass "
            "default_inertia=(mass_kg, radius_m) to give each a solid ball's inertia")

    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    # Principal moments breaking the triangle inequality (rounded URDF data) are mended.
    spec.compiler.balanceinertia = True
    spec.option.timestep = physics_dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.worldbody.add_geom(name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 0.05],
                            contype=GROUND, conaffinity=hits(GROUND), friction=[1, 0.005, 0.0001],
                            solref=list(GROUND_SOLREF), rgba=[0.8, 0.8, 0.8, 1])
    parts: BaseParts = add_base(spec, robot, chassis, state)

    names = list(robot.joint_names)
    lower, upper = robot.lower, robot.upper
    pos, quat = _pos_quat(root_pose)
    body = parts.body.add_body(name=chain.links[0].name, pos=pos, quat=quat)
    bodies = {chain.links[0].name: body}
    efforts, chain_joints = [], []
    for joint, link in zip(chain.joints, chain.links[1:]):
        pos, quat = _pos_quat(joint.origin)
        body = body.add_body(name=link.name, pos=pos, quat=quat)
        bodies[link.name] = body
        inertial = link.inertial
        if inertial is not None and inertial.mass > 0:
            body.mass = inertial.mass
            body.ipos = inertial.com.tolist()
            i = _physical(inertial.inertia)
            body.fullinertia = [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]
            body.explicitinertial = True
        elif link.name in missing:
            mass, radius = default_inertia
            body.mass = mass
            body.inertia = [0.4 * mass * radius**2] * 3
            body.explicitinertial = True
        if joint.kind == "fixed":
            continue
        k = names.index(joint.name)
        jtype = mujoco.mjtJoint.mjJNT_SLIDE if joint.kind == "prismatic" else mujoco.mjtJoint.mjJNT_HINGE
        effort = joint.effort if joint.effort is not None else servo.default_effort
        j = body.add_joint(name=joint.name, type=jtype, axis=joint.axis.tolist(),
                           damping=joint.damping, frictionloss=joint.friction,
                           armature=joint.armature)
        if np.isfinite(lower[k]) and np.isfinite(upper[k]):
            j.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            j.range = [float(lower[k]), float(upper[k])]
        j.actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE
        j.actfrcrange = [-effort, effort]
        efforts.append(effort)
        chain_joints.append(joint.name)
    if chain_joints != names:
        raise ValueError(f"the URDF's movable joints {chain_joints} are not the robot's {names}")
    tip_body = bodies[tip_link]
    tool_t = np.eye(4) if tool is None else np.asarray(tool, dtype=float)
    pos, quat = _pos_quat(tool_t)
    tip_body.add_site(name="tip", pos=pos, quat=quat, size=[0.01, 0, 0], rgba=[0, 0.6, 1, 1])

    robot_geoms = {}
    home_base = _planar(state)
    base_group = BASE if parts.kind == "diff_drive" else HELD_BASE
    rigid = set()  # the chain's links before its first movable joint
    for joint, link in zip([None] + chain.joints, chain.links):
        if joint is not None and joint.kind != "fixed":
            break
        rigid.add(link.name)
    for k, (link, shape) in enumerate(robot.collision_shapes):
        target, offset = bodies.get(link), np.eye(4)
        group = base_group if link in rigid else ARM
        if target is None:
            # A link rigid with the base (a URDF's antenna, casters, fixed torso): on the base.
            if link not in robot.frame_names:
                continue
            target, group = parts.body, base_group
            offset = np.linalg.inv(home_base) @ np.asarray(robot.frame(link, state))
        g = _add_shape(target, shape, offset, f"collision_{k}_{link}", group)
        robot_geoms[g.name] = link
    for k, shape in enumerate(obstacles):
        add_obstacle(spec.worldbody, shape, f"obstacle_{k}")

    for name in names:
        spec.add_actuator(name=f"v_{name}", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT).set_to_velocity(kv=1.0)
        spec.add_actuator(name=f"tau_{name}", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT).set_to_motor()
        if arm_mode == "servo":
            spec.add_actuator(name=f"p_{name}", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT).set_to_position(kp=1.0)
    for wheel in parts.wheels:
        a = spec.add_actuator(name=f"v_{wheel}", target=wheel, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_velocity(kv=chassis.wheel_gain)
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.forcerange = [-chassis.wheel_torque, chassis.wheel_torque]
    for joint in parts.planar_joints:
        limit = chassis.base_torque if joint == "base_yaw" else chassis.base_force
        gain = chassis.base_gain * (0.1 if joint == "base_yaw" else 1.0)
        a = spec.add_actuator(name=f"v_{joint}", target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_velocity(kv=gain)
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        a.forcerange = [-limit, limit]

    model = spec.compile()
    set_suspension_preload(model, chassis, parts.suspensions)
    aid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, n)
    jid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n)
    gid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n)
    bid = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n)
    sim = SimModel(
        model=model, robot=robot, arm_mode=arm_mode, base=parts.kind, chassis=chassis,
        joint_names=names,
        qpos_adr=np.array([model.jnt_qposadr[jid(n)] for n in names], dtype=int),
        dof_adr=np.array([model.jnt_dofadr[jid(n)] for n in names], dtype=int),
        effort=np.array(efforts),
        velocity_actuators=np.array([aid(f"v_{n}") for n in names], dtype=int),
        torque_actuators=np.array([aid(f"tau_{n}") for n in names], dtype=int),
        position_actuators=np.array([aid(f"p_{n}") for n in names] if arm_mode == "servo" else [],
                                    dtype=int),
        wheel_actuators=np.array([aid(f"v_{w}") for w in parts.wheels], dtype=int),
        wheel_dof_adr=np.array([model.jnt_dofadr[jid(w)] for w in parts.wheels], dtype=int),
        wheel_bodies=np.array([bid(b) for b in parts.wheel_bodies], dtype=int),
        contact_geoms=np.array([gid(g) for g in parts.contact_geoms], dtype=int),
        contact_radii=np.array(parts.contact_radii),
        planar_actuators=np.array([aid(f"v_{j}") for j in parts.planar_joints], dtype=int),
        planar_qpos_adr=np.array([model.jnt_qposadr[jid(j)] for j in parts.planar_joints],
                                 dtype=int),
        base_body=bid("baornn_base"),
        tip_site=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tip"),
        obstacle_geoms=np.array([gid(f"obstacle_{k}") for k in range(len(obstacles))], dtype=int),
        robot_geoms={gid(n): link for n, link in robot_geoms.items()},
        fixed_pose=tuple(float(v) for v in state[:3]),
    )
    _tune(sim, state, servo)
    return sim


def _physical(inertia) -> np.ndarray:
    """`inertia` with eigenvalues of at least 1e-9 kg m^2: URDF files ship zero or
    rounded-off tensors for small links (TIAGo's tool link), which MuJoCo refuses."""
    w, v = np.linalg.eigh(inertia)
    return (v * np.maximum(w, 1e-9)) @ v.T


def _planar(state) -> np.ndarray:
    x, y, psi = state[:3]
    t = np.eye(4)
    c, s = np.cos(psi), np.sin(psi)
    t[:2, :2] = [[c, -s], [s, c]]
    t[:2, 3] = [x, y]
    return t


def _add_shape(body, shape, offset, name, group):
    import baornn

    kw = dict(name=name, contype=group, conaffinity=hits(group), density=0,
              rgba=[0.9, 0.55, 0.1, 0.9] if group == ARM else [0.4, 0.4, 0.45, 1])
    rot, p = offset[:3, :3], offset[:3, 3]
    if isinstance(shape, baornn.Sphere):
        c = rot @ np.asarray(shape.center) + p
        return body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=c.tolist(),
                             size=[shape.radius, 0, 0], **kw)
    a = rot @ np.asarray(shape.a) + p
    b = rot @ np.asarray(shape.b) + p
    if np.linalg.norm(b - a) < 1e-9:
        return body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, pos=a.tolist(),
                             size=[shape.radius, 0, 0], **kw)
    return body.add_geom(type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[*a.tolist(), *b.tolist()],
                         size=[shape.radius, 0, 0], **kw)


def _tune(sim: SimModel, state, servo: Servo) -> None:
    """Sets the servo gains from each joint's inertia (mass matrix diagonal, armature
    included) at `state`: kv = bandwidth * M_ii for the velocity loop, kp = w^2 M_ii and
    kv = 2 zeta w M_ii for the position loop."""
    m = sim.model
    data = mujoco.MjData(m)
    sim.set_state(data, state)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, data, full)
    inertia = np.diag(full)[sim.dof_adr]
    if sim.arm_mode == "velocity":
        kv = servo.velocity_bandwidth * inertia
    else:
        w = servo.bandwidth
        kv = 2 * servo.damping_ratio * w * inertia
        kp = w * w * inertia
        m.actuator_gainprm[sim.position_actuators, 0] = kp
        m.actuator_biasprm[sim.position_actuators, 1] = -kp
    m.actuator_gainprm[sim.velocity_actuators, 0] = kv
    m.actuator_biasprm[sim.velocity_actuators, 2] = -kv
