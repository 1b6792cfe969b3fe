"""The closed loop: every tick read the state from MuJoCo, clamp the joints onto their
limits (the physics engine's soft limits overshoot; the controller admits a state only
within `baornn.STATE_TOLERANCE` of them), solve one `Controller.step(target,
state=measured)`, and hold its commands over the tick's physics steps."""

from __future__ import annotations

import math
import time

import numpy as np

import baornn

from .base import chassis_shapes
from .model import build
from .plant import Plant
from .result import SimRun


def run(robot, trajectory, duration: float = 20.0, solver: str = "baornn", ts: float = 0.01,
        seed=None, iterations=None, preset=None, state=None, *, arm_mode: str = "velocity",
        physics_dt: float = 0.001, obstacles=None, clearance=None, chassis=None, servo=None,
        feed_velocity: bool = False, follow_samples: bool = True, default_inertia=None,
        sim_model=None, on_tick=None,
        **params) -> SimRun:
    """Tracks `trajectory` for `duration` seconds (whole ticks of `ts`) in closed loop on
    the MuJoCo model of `robot` (`baornn.sim.build`; or `sim_model`, one built before),
    with `solver` and the keywords of `baornn.track` (`seed`, `iterations`, `preset`,
    `state`, `**params`). Returns a `SimRun`.

    arm_mode: "velocity" (joint velocity servos on the commanded joint velocities) or
    "servo" (position servos on the commanded motion, linear through each tick, with the
    velocity as feed-forward). physics_dt: the physics step; ts must be a whole number of
    them. obstacles (baornn shapes) go both into the simulation, as geoms, and to the
    controller (with `clearance`, its margin); the controller's robot then carries the
    simulated chassis too, as two capsules on its base frame (`chassis_shapes`). feed_velocity: pass the measured velocities
    as `velocity=` (default: the controller's last command, which the issue found stable).
    follow_samples: the servos follow each tick's motion as `StepResult.sample` gives it at
    the physics rate, with its accelerations as inertial feed-forward, as a robot's joint
    controller follows a trajectory (default); False holds the tick's mean velocity, a
    plain velocity interface.
    on_tick(k, plant, step_result): called after each tick with the `Plant`, e.g. to record.
    """
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration: must be a positive number of seconds, got {duration}")
    if not (math.isfinite(ts) and ts > 0):
        raise ValueError(f"ts: must be a positive number of seconds, got {ts}")
    steps = int(round(ts / physics_dt)) if physics_dt > 0 else 0
    if physics_dt <= 0 or steps < 1 or abs(steps * physics_dt - ts) > 1e-9 * ts:
        raise ValueError(f"physics_dt: ts = {ts} s must be a whole number of physics steps, "
                         f"got physics_dt = {physics_dt}")
    state0 = robot.home() if state is None else np.asarray(state, dtype=float)
    obstacles = list(obstacles) if obstacles else []
    sim = sim_model or build(robot, state0, obstacles, arm_mode=arm_mode, physics_dt=physics_dt,
                             chassis=chassis, servo=servo, default_inertia=default_inertia)
    if sim_model is not None and (sim.arm_mode != arm_mode):
        raise ValueError(f"arm_mode: {arm_mode!r} differs from the model's {sim.arm_mode!r}")
    plant = Plant(robot, state0, sim_model=sim)
    if obstacles:
        # The shapes go to the controller as well as into the simulation.
        params = dict(params, obstacles=obstacles)
        if clearance is not None:
            params["clearance"] = clearance
    controller = baornn.Controller(_with_chassis(robot, sim.chassis) if obstacles else robot,
                                   solver=solver, ts=ts, seed=seed, iterations=iterations,
                                   preset=preset, state=state0, **params)
    n = int(round(duration / ts))
    m = robot.dof
    rec = {key: [] for key in (
        "t", "states", "tip", "reference", "tip_rotation", "rotation_error", "joint_velocities",
        "base_command", "status", "evaluations", "clearance", "commanded", "velocities",
        "torque", "ratio", "saturated", "slip", "lateral", "wheel_load", "tilt", "lift",
        "contact_steps", "contact_depth", "solve_time")}
    pairs: dict = {}
    error_message = None
    for k in range(n):
        t_next = (k + 1) * ts
        target = trajectory(t_next)
        rotation = trajectory.rotation(t_next)
        measured = plant.admissible_state()
        kw = {"state": measured}
        if rotation is not None:
            kw["rotation"] = rotation
        if feed_velocity:
            kw["velocity"] = plant.velocity()
        start = time.perf_counter()
        try:
            res = controller.step(target, **kw)
        except (ValueError, RuntimeError) as e:
            error_message = f"tick {k} (t = {t_next:.3f} s): {e}"
            break
        solve = time.perf_counter() - start
        v = np.asarray(res.joint_velocities, dtype=float)
        base_cmd = np.asarray(res.base_command, dtype=float)
        tick = plant.hold(base_cmd, v, ts, q_start=measured[3:],
                          motion=res.sample if follow_samples else None)
        for key, n_steps in tick.contact_pairs.items():
            pairs[key] = pairs.get(key, 0) + n_steps
        rec["t"].append(t_next)
        rec["states"].append(plant.state())
        rec["tip"].append(plant.tip())
        rec["reference"].append(np.asarray(target, dtype=float))
        tip_rot = plant.tip_rotation()
        rec["tip_rotation"].append(tip_rot)
        if rotation is not None:
            r = np.asarray(rotation).T @ tip_rot
            rec["rotation_error"].append(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))
        else:
            rec["rotation_error"].append(0.0)
        rec["joint_velocities"].append(v)
        rec["base_command"].append(base_cmd)
        rec["status"].append(res.status)
        rec["evaluations"].append(res.evaluations)
        rec["clearance"].append(res.clearance)
        rec["commanded"].append(np.asarray(res.state, dtype=float))
        rec["velocities"].append(plant.velocity()[-m:])
        rec["torque"].append(plant.joint_torque())
        rec["ratio"].append(tick.torque_ratio)
        rec["saturated"].append(tick.saturated_steps)
        slip, lateral = plant.slip()
        rec["slip"].append(slip)
        rec["lateral"].append(lateral)
        rec["wheel_load"].append(plant.wheel_loads())
        rec["tilt"].append(tick.tilt)
        rec["lift"].append(tick.wheel_lift)
        rec["contact_steps"].append(tick.contact_steps)
        rec["contact_depth"].append(tick.contact_depth)
        rec["solve_time"].append(solve)
        if on_tick is not None:
            on_tick(k, plant, res)
    a = lambda key, shape: (np.array(rec[key], dtype=float) if rec[key]
                            else np.zeros((0,) + shape))
    k_base = {"diff_drive": 2, "omni": 3, "rail": 1, "fixed": 0}[sim.base]
    return SimRun(
        t=a("t", ()), states=a("states", (m + 3,)), initial_state=state0.copy(),
        tip=a("tip", (3,)), reference=a("reference", (3,)),
        tip_rotation=a("tip_rotation", (3, 3)), rotation_error=a("rotation_error", ()),
        joint_velocities=a("joint_velocities", (m,)), base_command=a("base_command", (k_base,)),
        status=rec["status"], evaluations=np.array(rec["evaluations"], dtype=np.int64),
        solver=controller.solver, ts=ts, seed=controller.seed, trajectory=trajectory,
        robot=robot, params=_plain(controller.params),
        clearance=(np.array(rec["clearance"], dtype=float) if obstacles else None),
        commanded_states=a("commanded", (m + 3,)), measured_velocities=a("velocities", (m,)),
        joint_torque=a("torque", (m,)), torque_ratio=a("ratio", (m,)),
        saturated_steps=np.array(rec["saturated"], dtype=int).reshape(-1, m), effort=sim.effort,
        wheel_slip=a("slip", (2,)) if sim.base == "diff_drive" else np.zeros((len(rec["t"]), 0)),
        lateral_speed=a("lateral", ()),
        wheel_load=(a("wheel_load", (2,)) if sim.base == "diff_drive"
                    else np.zeros((len(rec["t"]), 0))),
        tilt=a("tilt", ()), wheel_lift=a("lift", ()),
        contact_steps=np.array(rec["contact_steps"], dtype=int),
        contact_depth=a("contact_depth", ()), contact_pairs=pairs,
        solve_time=a("solve_time", ()), physics_dt=physics_dt, arm_mode=sim.arm_mode,
        base_kind=sim.base, error_message=error_message,
    )


def _with_chassis(robot, chassis):
    """`robot` with the simulated chassis on its base frame as collision shapes (see
    `chassis_shapes`): the chassis is this simulation's, so the robot the user gave knows
    nothing of it, and without it the controller drove the cart into the pillar."""
    shapes = chassis_shapes(robot, chassis)
    if not shapes:
        return robot
    frame = robot.frame_names[0]
    own = [shape for link, shape in robot.collision_shapes if link == frame]
    return robot.with_collision_shapes({frame: own + shapes})


def _plain(params) -> dict:
    return {k: v for k, v in dict(params).items()}
