"""baornn against its peers (placo, pink, mink), side by side, on one pose-tracking scenario.

The KUKA iiwa14 on a fixed base tracks a pose: the paper's circle (radius 0.5 m, 20 s a lap)
with a constant tool orientation, Ts = 10 ms, for 20 s. Every solver is driven the same way,
by a Python loop of one call per tick, and measured the same way: the settled position error
(mean over t >= 2 s, metres), the settled rotation error (mean angle of R_target^T R over
t >= 2 s, radians) and the compute of the one call per tick (median and p90, microseconds,
`time.perf_counter_ns`), all solvers in the same run on the same machine.

    bash scripts/peers.sh                          # venv with baornn (release) and the peers
    python benches/peers/compare.py --out out/peers

The scenario, and why the circle is moved:
- Path: Circle::paper() moved rigidly into the fixed arm's reach. The paper's circle (centre
  (1, 0, 1) m, horizontal) is tracked with the cart driving; a fixed iiwa14 reaches about
  0.82 m from its shoulder, and no horizontal circle of radius 0.5 m fits that reach without
  enclosing the base axis (which would need joint 1 to turn a full 360 degrees; its range is
  340). So the same circle (same radius, period, speed 0.157 m/s, phase) is turned into the
  vertical plane facing the robot and centred at (0.45, 0, 0.25) m: x_r(t) = c + rho (a cos
  2 pi t / T + b sin 2 pi t / T) with a = +y, b = +z.
- Orientation: the tool points down: the flange normal (link 7's z, which is the x axis of
  the Drake file's `iiwa_link_ee` frame) along -z of the world, and `iiwa_link_ee`'s z along
  +x (away from the robot). `--orientation z-down` asks for the tip frame's z pointing down
  instead (the flange then points horizontally, away from the robot); from Q0 the peers lose
  that path on their joint limits at t ~ 15 s.
- Start: every solver starts from the same joint vector Q0, a round-valued neighbour of an
  exact solution at t = 0 (so each must first remove a small initial error).
- Limits: each solver enforces the URDF's joint position and velocity limits with its own
  mechanism (placo: enable_joint_limits + enable_velocity_limits; pink: its default
  configuration and velocity limits; mink: ConfigurationLimit + VelocityLimit fed the URDF's
  velocities, which MuJoCo's URDF import does not keep; baornn: its projection, with the
  model's joint velocity limits on).
- Errors are measured for every solver with one forward kinematics, pinocchio's (if
  installed; else baornn's), on the joint vectors the solvers return: tick k feeds the target
  of t = (k + 1) Ts and is scored at that same t, as in baornn's `Run`.
- Timing: the timed region is everything a tick needs: set the target (built beforehand in
  each solver's own type), solve, integrate, update the kinematics the next tick reads.

Two tasks, one row per solver each (`--tasks`): "pose" (position and orientation) and
"position" (the tip position only; the orientation is free and its error, marked "free", only
says where the tool went), so that baornn's position-only rows have peers to stand beside.

baornn's rows feature-detect the pose task (`Controller(..., task="pose",
rotation_weight=...)`, `step(target, rotation=R)`) and the fixed base
(`MobileManipulator.from_urdf(..., base="fixed")`). Without the pose task its pose rows say
"not run: ... no pose task" (nothing is faked); without a fixed base its rows run on a cart
with L = 0 whose wheels are locked (phi_max = 1e-9 rad/s), so the arm base sits at the world
origin like the peers', and the JSON reports how far it drifted. baornn's DLS stalls on
such a cart (see docs/notes/benchmark-history.md, the peers), so its locked-wheel rows are no measure of DLS.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import asdict, dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
URDF = HERE / "data" / "iiwa14_drake.urdf"
BASE_LINK = "base"
TIP = "iiwa_link_ee"

#: Flange normal (iiwa_link_ee x) down, iiwa_link_ee z away from the robot (+x).
R_APPROACH_DOWN = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
#: iiwa_link_ee z down, its x (the flange normal) away from the robot (+x): a turn of pi about x.
R_Z_DOWN = np.diag([1.0, -1.0, -1.0])
ORIENTATIONS = {"approach-down": R_APPROACH_DOWN, "z-down": R_Z_DOWN}

#: Start joints (rad): an exact solution at t = 0 for "approach-down" is
#: (0.836, 0.955, 0.003, -1.217, -0.003, 0.969, 0.840); this is its round neighbour.
Q0 = (0.8, 0.9, 0.0, -1.2, 0.0, 1.0, 0.8)


@dataclass
class Scenario:
    """Everything every solver is given; stored in the JSON as it was run."""

    ts: float = 0.01
    duration: float = 20.0
    settle: float = 2.0
    center: tuple = (0.45, 0.0, 0.25)
    radius: float = 0.5
    period: float = 20.0
    a: tuple = (0.0, 1.0, 0.0)
    b: tuple = (0.0, 0.0, 1.0)
    orientation: str = "approach-down"
    rotation_weight: float = 1.0
    q0: tuple = Q0

    @property
    def ticks(self) -> int:
        return int(round(self.duration / self.ts))

    @property
    def rotation(self) -> np.ndarray:
        return ORIENTATIONS[self.orientation]

    def times(self) -> np.ndarray:
        """t of each tick's target: tick k aims at t = (k + 1) Ts."""
        return (np.arange(self.ticks) + 1) * self.ts

    def positions(self) -> np.ndarray:
        th = 2.0 * np.pi * self.times() / self.period
        c, a, b = (np.asarray(v, float) for v in (self.center, self.a, self.b))
        return c + self.radius * (np.outer(np.cos(th), a) + np.outer(np.sin(th), b))


# --------------------------------------------------------------------------------------------
# The robot description: one file, a mesh-free copy for the loaders that would open meshes.


def mesh_free_urdf(text: str, mujoco: bool = False) -> str:
    """The same kinematic tree with only links, inertials and joints kept.

    The Drake file names glTF meshes by `package://` URLs and carries `drake:` attributes,
    Gazebo and transmission blocks that no solver here needs. For MuJoCo a `<mujoco>` block
    keeps fixed joints as bodies (`fusestatic="false"`), so that the `iiwa_link_ee` frame
    exists as a body for mink's FrameTask."""
    root = ET.fromstring(text)
    for child in list(root):
        if child.tag not in ("link", "joint"):
            root.remove(child)
    for link in root.iter("link"):
        for child in list(link):
            if child.tag != "inertial":
                link.remove(child)
    for joint in root.iter("joint"):
        for child in list(joint):
            if child.tag not in ("parent", "child", "origin", "axis", "limit"):
                joint.remove(child)
        for element in joint:
            for key in [k for k in element.attrib if k.startswith("{")]:
                del element.attrib[key]
    if mujoco:
        block = ET.SubElement(root, "mujoco")
        ET.SubElement(block, "compiler", fusestatic="false", discardvisual="true")
    return ET.tostring(root, encoding="unicode")


@dataclass
class Limits:
    names: list
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray


def urdf_limits(text: str) -> Limits:
    """Joint names and limits of the movable joints, in file order (the chain's order)."""
    root = ET.fromstring(text)
    names, lo, hi, vel = [], [], [], []
    for joint in root.iter("joint"):
        if joint.get("type") in ("revolute", "prismatic"):
            lim = joint.find("limit")
            names.append(joint.get("name"))
            lo.append(float(lim.get("lower")))
            hi.append(float(lim.get("upper")))
            vel.append(float(lim.get("velocity")))
    return Limits(names, np.array(lo), np.array(hi), np.array(vel))


# --------------------------------------------------------------------------------------------
# One forward kinematics scores every solver.


class Scorer:
    """Tip pose of joint vectors with pinocchio if installed, else with baornn's own model."""

    def __init__(self, plain_urdf: str):
        try:
            import pinocchio as pin

            model = pin.buildModelFromXML(plain_urdf)
            data = model.createData()
            frame = model.getFrameId(TIP)

            def pose(q):
                pin.framesForwardKinematics(model, data, np.asarray(q, float))
                placement = data.oMf[frame]
                return placement.translation.copy(), placement.rotation.copy()

            self.name = f"pinocchio {pin.__version__}"
        except ImportError:
            import baornn

            robot = baornn.MobileManipulator.from_urdf(str(URDF), TIP, BASE_LINK, base="fixed")

            def pose(q):
                t = robot.forward_pose(np.concatenate([[0.0, 0.0, 0.0], q]))
                return t[:3, 3].copy(), t[:3, :3].copy()

            self.name = "baornn forward_pose"
        self.pose = pose

    def errors(self, joints: np.ndarray, targets: np.ndarray, rotation: np.ndarray):
        """Per tick: position error (m) and rotation error angle of R_target^T R (rad)."""
        pos = np.empty(len(joints))
        rot = np.empty(len(joints))
        for k, q in enumerate(joints):
            p, r = self.pose(q)
            pos[k] = np.linalg.norm(targets[k] - p)
            c = (np.trace(rotation.T @ r) - 1.0) / 2.0
            rot[k] = math.acos(min(1.0, max(-1.0, c)))
        return pos, rot


# --------------------------------------------------------------------------------------------
# Runners: one per row. `prepare` builds the solver and the targets in its own types
# (untimed); `step(k)` is the timed tick; `joints()` reads the arm's joints (untimed).


class Unavailable(Exception):
    """A runner that cannot run here (a package or a feature is missing): the row says why."""


def _orientation_cost(runner, scenario) -> float:
    """The orientation's weight beside a position cost of 1: none for the position task."""
    return scenario.rotation_weight if runner.task_kind == "pose" else 0.0


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


class Runner:
    name = "?"
    dist = "?"
    note = ""
    #: "pose" or "position" (the position task: the orientation is left free).
    task_kind = "pose"

    @property
    def version(self) -> str:
        return _version(self.dist)

    def prepare(self, scenario: Scenario, files: dict, limits: Limits) -> None:
        raise NotImplementedError

    def step(self, k: int) -> None:
        raise NotImplementedError

    def joints(self) -> np.ndarray:
        raise NotImplementedError


class PlacoRunner(Runner):
    dist = "placo"

    def __init__(self, task: str):
        self.task_kind = task
        self.name = "placo"

    def prepare(self, scenario, files, limits):
        try:
            import placo
        except ImportError as e:
            raise Unavailable(f"placo not importable: {e}") from e
        robot = placo.RobotWrapper(files["plain_path"], placo.Flags.ignore_collisions)
        for name, value in zip(limits.names, scenario.q0):
            robot.set_joint(name, value)
        robot.update_kinematics()
        solver = placo.KinematicsSolver(robot)
        solver.mask_fbase(True)  # placo always adds a floating base: pin it to the world
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(True)
        solver.dt = scenario.ts
        if self.task_kind == "pose":
            task = solver.add_frame_task(TIP, np.eye(4))
            task.configure(TIP, "soft", 1.0, scenario.rotation_weight)
            targets = []
            for p in scenario.positions():
                t = np.eye(4)
                t[:3, :3] = scenario.rotation
                t[:3, 3] = p
                targets.append(t)
            self.note = "frame task (soft), joint + velocity limits, solve(True)"
        else:
            task = solver.add_position_task(TIP, np.zeros(3))
            task.configure(TIP, "soft", 1.0)
            targets = [p.copy() for p in scenario.positions()]
            self.note = "position task (soft), joint + velocity limits, solve(True)"
        self.robot, self.solver, self.task, self.targets = robot, solver, task, targets
        self.names = list(limits.names)

    def step(self, k):
        if self.task_kind == "pose":
            self.task.T_world_frame = self.targets[k]
        else:
            self.task.target_world = self.targets[k]
        self.solver.solve(True)
        self.robot.update_kinematics()

    def joints(self):
        return np.array([self.robot.get_joint(n) for n in self.names])


class PinkRunner(Runner):
    dist = "pin-pink"

    def __init__(self, task: str, qp: str):
        self.task_kind, self.qp = task, qp
        self.name = f"pink ({qp})"

    @property
    def version(self):
        return f"{_version('pin-pink')} (pin {_version('pin')}, {self.qp} {_version(self.qp)})"

    def prepare(self, scenario, files, limits):
        try:
            import pinocchio as pin
            import pink
            import qpsolvers
        except ImportError as e:
            raise Unavailable(f"pink not importable: {e}") from e
        if self.qp not in qpsolvers.available_solvers:
            raise Unavailable(f"QP solver {self.qp} not available to qpsolvers")
        model = pin.buildModelFromXML(files["plain"])
        data = model.createData()
        self.configuration = pink.Configuration(model, data, np.array(scenario.q0, float))
        self.task = pink.FrameTask(
            TIP, position_cost=1.0, orientation_cost=_orientation_cost(self, scenario)
        )
        self.targets = [pin.SE3(scenario.rotation.copy(), p.copy()) for p in scenario.positions()]
        self.ts = scenario.ts
        self.solve_ik = pink.solve_ik
        self.note = "FrameTask, default limits (configuration + velocity), integrate_inplace"

    def step(self, k):
        self.task.set_target(self.targets[k])
        v = self.solve_ik(self.configuration, [self.task], self.ts, solver=self.qp)
        self.configuration.integrate_inplace(v, self.ts)

    def joints(self):
        return np.array(self.configuration.q, float)


class MinkRunner(Runner):
    dist = "mink"

    def __init__(self, task: str, qp: str):
        self.task_kind, self.qp = task, qp
        self.name = f"mink ({qp})"

    @property
    def version(self):
        return f"{_version('mink')} (mujoco {_version('mujoco')}, {self.qp} {_version(self.qp)})"

    def prepare(self, scenario, files, limits):
        try:
            import mink
            import mujoco
            import qpsolvers
        except ImportError as e:
            raise Unavailable(f"mink not importable: {e}") from e
        if self.qp not in qpsolvers.available_solvers:
            raise Unavailable(f"QP solver {self.qp} not available to qpsolvers")
        model = mujoco.MjModel.from_xml_string(files["mujoco"])
        names = [model.joint(i).name for i in range(model.njnt)]
        if names != list(limits.names):
            raise Unavailable(f"MuJoCo joint order {names} differs from the URDF's")
        self.configuration = mink.Configuration(model, np.array(scenario.q0, float))
        self.task = mink.FrameTask(
            TIP, "body", position_cost=1.0, orientation_cost=_orientation_cost(self, scenario)
        )
        velocities = dict(zip(limits.names, limits.velocity))
        self.limits = [mink.ConfigurationLimit(model), mink.VelocityLimit(model, velocities)]
        so3 = mink.SO3.from_matrix(scenario.rotation)
        self.targets = [
            mink.SE3.from_rotation_and_translation(so3, p.copy()) for p in scenario.positions()
        ]
        self.ts = scenario.ts
        self.solve_ik = mink.solve_ik
        self.note = "FrameTask, ConfigurationLimit + VelocityLimit, integrate_inplace"

    def step(self, k):
        self.task.set_target(self.targets[k])
        v = self.solve_ik(self.configuration, [self.task], self.ts, self.qp, limits=self.limits)
        self.configuration.integrate_inplace(v, self.ts)

    def joints(self):
        return np.array(self.configuration.q, float)


def baornn_robot(baornn):
    """The iiwa14 from the vendored URDF on a fixed base, or on a locked cart if the installed
    baornn has no fixed base; returns (robot, base description, state of joints q)."""
    path = str(URDF)
    try:
        robot = baornn.MobileManipulator.from_urdf(path, TIP, BASE_LINK, base="fixed")
        base = "fixed"
    except TypeError:
        # No `base=` keyword: a cart with the arm base at its reference point on the floor
        # (L = 0), whose wheels cannot turn in practice (phi_max = 1e-9 rad/s).
        cart = baornn.DiffDriveCart(L=0.0, phi_max=1e-9)
        robot = baornn.MobileManipulator.from_urdf(path, TIP, BASE_LINK, base=cart)
        base = "wheels locked"
    extra = robot.state_size - robot.dof

    def state_of(q):
        return np.concatenate([np.zeros(extra), np.asarray(q, float)])

    return robot, base, state_of


#: The keywords of the pose task: an older baornn rejects them as unknown.
POSE_KEYWORDS = ("task", "rotation_weight")


def baornn_has_pose(baornn, robot, state) -> bool:
    """Whether the installed baornn takes a pose task: False only when it rejects the pose
    keywords themselves as unknown (an older baornn); any other error, from the constructor
    or from a pose step, is a real failure and propagates (the row reports it as an error)."""
    try:
        c = baornn.Controller(robot, solver="dls", task="pose", rotation_weight=1.0, state=state)
    except (TypeError, ValueError) as e:
        message = str(e)
        if ("unknown" in message or "unexpected" in message) and any(
                k in message for k in POSE_KEYWORDS):
            return False
        raise
    c.step(robot.forward(state), rotation=np.eye(3))
    return True


class BaornnRunner(Runner):
    dist = "baornn"

    def __init__(self, task: str, solver: str, iterations: int, seed: int):
        self.task_kind, self.solver, self.iterations, self.seed = task, solver, iterations, seed
        label = "DLS" if solver == "dls" else solver.upper()
        self.name = f"baornn {label} ({iterations} it.)"

    def prepare(self, scenario, files, limits):
        try:
            import baornn
        except ImportError as e:
            raise Unavailable(f"baornn not importable: {e}") from e
        robot, base, state_of = baornn_robot(baornn)
        if list(robot.joint_names) != list(limits.names):
            raise Unavailable(f"baornn joint order {robot.joint_names} differs from the URDF's")
        state = state_of(scenario.q0)
        self.pose = self.task_kind == "pose"
        if self.pose and not baornn_has_pose(baornn, robot, state):
            raise Unavailable(f"baornn {self.version} has no pose task (issue 11)")
        kw = dict(solver=self.solver, ts=scenario.ts, iterations=self.iterations, state=state)
        if self.solver != "dls":
            kw["seed"] = self.seed
        if self.pose:
            kw.update(task="pose", rotation_weight=scenario.rotation_weight)
        # The peers' differential IK has no acceleration limits: neither does baornn's row
        # (its defaults have them since they became executable; inf is the controller the
        # published rows measured, bit for bit).
        kw.update(joint_acceleration=float("inf"), wheel_acceleration=float("inf"))
        self.controller = baornn.Controller(robot, **kw)
        self.robot, self.base = robot, base
        self.extra = robot.state_size - robot.dof
        self.rotation = scenario.rotation.copy()
        # With the base pose at the origin baornn's world frame is the URDF's base link frame,
        # the frame every peer works in (the file's mount, base -> first joint, is kept and
        # nothing is added), so the targets are the scenario's as they are.
        self.offset = np.asarray(robot.arm_base(state), float)
        self.targets = [np.ascontiguousarray(p) for p in scenario.positions()]
        self.note = f"base: {base}"
        self.last = None

    def step(self, k):
        if self.pose:
            self.last = self.controller.step(self.targets[k], rotation=self.rotation)
        else:
            self.last = self.controller.step(self.targets[k])

    def joints(self):
        return np.asarray(self.last.state, float)[self.extra :]

    def base_drift(self) -> float:
        """How far the arm base has moved from where it started (m): zero on a fixed base."""
        state = self.controller.state
        return float(np.linalg.norm(np.asarray(self.robot.arm_base(state)) - self.offset))


# --------------------------------------------------------------------------------------------
# The loop, the figures, the outputs.


@dataclass
class Row:
    solver: str
    version: str
    task: str
    note: str
    settled_position_error_m: float | None = None
    settled_rotation_error_rad: float | None = None
    max_settled_position_error_m: float | None = None
    max_settled_rotation_error_rad: float | None = None
    us_per_tick_median: float | None = None
    us_per_tick_p90: float | None = None
    joint_limit_excess_rad: float | None = None
    velocity_limit_excess_rad_s: float | None = None
    base_drift_m: float | None = None
    deterministic: bool | None = None
    error: str | None = None
    extra: dict = field(default_factory=dict)


def run_loop(runner: Runner, ticks: int, dof: int):
    """One pass of the tick loop: joints after every tick and the ns of each timed call."""
    joints = np.empty((ticks, dof))
    ns = np.empty(ticks, dtype=np.int64)
    clock = time.perf_counter_ns
    gc.collect()
    gc.disable()  # a collection inside a timed call would be charged to whichever solver
    try:
        for k in range(ticks):
            t0 = clock()
            runner.step(k)
            ns[k] = clock() - t0
            joints[k] = runner.joints()
    finally:
        gc.enable()
    return joints, ns


def make_runners(args) -> list:
    """One runner per row: for each task, the peers, then baornn's DLS and BAORNN."""
    runners = []
    solvers = set(args.solvers)
    for task in args.tasks:
        if "placo" in solvers:
            runners.append(PlacoRunner(task))
        for qp in args.qp:
            if "pink" in solvers:
                runners.append(PinkRunner(task, qp))
            if "mink" in solvers:
                runners.append(MinkRunner(task, qp))
        if "baornn" in solvers:
            for it in args.dls_iterations:
                runners.append(BaornnRunner(task, "dls", it, args.seed))
            for it in args.baornn_iterations:
                runners.append(BaornnRunner(task, "baornn", it, args.seed))
    return runners


def measure(runners, scenario: Scenario, repeats: int, progress=print):
    """Every runner through `repeats` rounds of the whole run; one Row per runner, in order."""
    text = URDF.read_text()
    plain = mesh_free_urdf(text)
    tmp = tempfile.mkdtemp(prefix="baornn-peers-")
    plain_path = os.path.join(tmp, "iiwa14.urdf")
    Path(plain_path).write_text(plain)
    files = {"plain": plain, "plain_path": plain_path, "mujoco": mesh_free_urdf(text, True)}
    limits = urdf_limits(text)
    scorer = Scorer(plain)
    targets = scenario.positions()
    rotation = scenario.rotation
    settled = scenario.times() >= scenario.settle - 1e-12
    dof = len(limits.names)

    rows = {}  # by runner index
    timings = {i: [] for i in range(len(runners))}
    first = {}
    same = {i: True for i in range(len(runners))}

    def failed(i, r, message):
        rows[i] = Row(r.name, r.version, r.task_kind, r.note, error=message)
        progress(f"{r.name} [{r.task_kind}]: {message}")

    # Rounds over all solvers, so that a burst of load on the shared machine falls on all
    # alike; the accuracy figures come from the first round, the timing from all of them.
    # Each round builds its solver afresh from the same start.
    for rep in range(repeats):
        for i, r in enumerate(runners):
            if i in rows:
                continue
            try:
                r.prepare(scenario, files, limits)
            except Unavailable as e:
                failed(i, r, f"not run: {e}")
                continue
            except Exception as e:  # an API that changed under the harness: say so, go on
                failed(i, r, f"set-up failed: {type(e).__name__}: {e}")
                continue
            try:
                joints, ns = run_loop(r, scenario.ticks, dof)
            except Exception as e:  # the solver's own failure (no QP solution, limits...)
                failed(i, r, f"failed: {type(e).__name__}: {e}")
                continue
            timings[i].append(ns)
            if rep == 0:
                drift = r.base_drift() if isinstance(r, BaornnRunner) else None
                first[i] = (joints, drift)
            else:
                same[i] &= bool(np.array_equal(joints, first[i][0]))
        progress(f"round {rep + 1}/{repeats} done")

    for i, r in enumerate(runners):
        if i in rows:
            continue
        joints, drift = first[i]
        pos, rot = scorer.errors(joints, targets, rotation)
        us = np.concatenate(timings[i]) / 1000.0
        previous = np.vstack([np.asarray(scenario.q0, float), joints[:-1]])
        speed = np.abs(joints - previous) / scenario.ts
        rows[i] = Row(
            solver=r.name,
            version=r.version,
            task=r.task_kind,
            note=r.note,
            settled_position_error_m=float(pos[settled].mean()),
            settled_rotation_error_rad=float(rot[settled].mean()),
            max_settled_position_error_m=float(pos[settled].max()),
            max_settled_rotation_error_rad=float(rot[settled].max()),
            us_per_tick_median=float(np.median(us)),
            us_per_tick_p90=float(np.percentile(us, 90)),
            joint_limit_excess_rad=float(
                max(0.0, (limits.lower - joints).max(), (joints - limits.upper).max())
            ),
            velocity_limit_excess_rad_s=float(max(0.0, (speed - limits.velocity).max())),
            base_drift_m=drift,
            deterministic=same[i] if repeats > 1 else None,
            extra={"ticks_timed": int(us.size), "first_tick_us": float(us[0])},
        )
    return [rows[i] for i in range(len(runners))], scorer.name


def _fmt(v, scale=1.0, digits=3):
    if v is None:
        return "-"
    return f"{v * scale:.{digits}g}"


def markdown_table(rows) -> str:
    """The table: one line per row; a position task's rotation error is marked "free" (the
    orientation is not asked for there, the figure only shows where it went)."""
    lines = [
        "| solver | version | task | settled position error (mm) | settled rotation error (mrad)"
        " | µs/tick median | µs/tick p90 | how |",
        "|---|---|---|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        if r.error:
            lines.append(f"| {r.solver} | {r.version} | {r.task} | {r.error} | | | | |")
            continue
        rot = _fmt(r.settled_rotation_error_rad, 1e3)
        if r.task != "pose":
            rot += " (free)"
        lines.append(
            f"| {r.solver} | {r.version} | {r.task} | {_fmt(r.settled_position_error_m, 1e3)}"
            f" | {rot} | {_fmt(r.us_per_tick_median, 1, 3)} | {_fmt(r.us_per_tick_p90, 1, 3)}"
            f" | {r.note} |"
        )
    return "\n".join(lines)


def environment() -> dict:
    dists = ["baornn", "placo", "pin-pink", "pin", "mink", "mujoco", "qpsolvers", "daqp",
             "quadprog", "proxsuite", "numpy"]
    try:
        commit = subprocess.run(
            ["git", "-C", str(HERE), "rev-parse", "--short", "HEAD"],
            capture_output=True, text=True, check=False,
        ).stdout.strip() or None
    except OSError:
        commit = None
    return {
        "repository_commit": commit,
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "loadavg_at_start": os.getloadavg() if hasattr(os, "getloadavg") else None,
        "versions": {d: _version(d) for d in dists},
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("out/peers"), help="output directory")
    p.add_argument("--solvers", nargs="+", default=["placo", "pink", "mink", "baornn"],
                   choices=["placo", "pink", "mink", "baornn"])
    p.add_argument("--tasks", nargs="+", default=["pose", "position"],
                   choices=["pose", "position"],
                   help="pose: position + orientation; position: the tip position only")
    p.add_argument("--qp", nargs="+", default=["daqp"],
                   help="QP backends (qpsolvers names) for pink and mink, one row each")
    p.add_argument("--dls-iterations", nargs="*", type=int, default=[1])
    p.add_argument("--baornn-iterations", nargs="*", type=int, default=[1, 8, 32])
    p.add_argument("--seed", type=int, default=1, help="BAORNN's seed")
    p.add_argument("--repeats", type=int, default=3,
                   help="rounds over all solvers; timing pools all rounds")
    p.add_argument("--orientation", choices=sorted(ORIENTATIONS), default="approach-down")
    p.add_argument("--rotation-weight", type=float, default=1.0,
                   help="orientation cost beside a position cost of 1 (m per rad)")
    p.add_argument("--duration", type=float, default=20.0)
    args = p.parse_args(argv)
    if args.repeats < 1 or args.duration <= 0 or args.rotation_weight < 0:
        p.error("--repeats must be >= 1, --duration > 0, --rotation-weight >= 0")
    if any(n < 1 for n in args.dls_iterations + args.baornn_iterations):
        p.error("iterations per tick must be >= 1")

    scenario = Scenario(duration=args.duration, orientation=args.orientation,
                        rotation_weight=args.rotation_weight)
    env = environment()
    rows, scorer = measure(make_runners(args), scenario, args.repeats,
                           progress=lambda m: print(m, file=sys.stderr))
    env["loadavg_at_end"] = os.getloadavg() if hasattr(os, "getloadavg") else None
    table = markdown_table(rows)
    args.out.mkdir(parents=True, exist_ok=True)
    scen = asdict(scenario)
    scen["rotation_matrix"] = scenario.rotation.tolist()
    scen["ticks"] = scenario.ticks
    result = {
        "command": "python " + " ".join([sys.argv[0]] + (argv or sys.argv[1:])),
        "scenario": scen,
        "scored_with": scorer,
        "timed_region": "set target + solve + integrate + kinematics update, one call per tick",
        "environment": env,
        "rows": [asdict(r) for r in rows],
    }
    (args.out / "peers.json").write_text(json.dumps(result, indent=2) + "\n")
    (args.out / "peers.md").write_text(table + "\n")
    print(table)
    for r in rows:
        if r.base_drift_m is not None and r.base_drift_m > 1e-6:
            print(f"note: {r.solver}: arm base drifted {r.base_drift_m:.3g} m", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
