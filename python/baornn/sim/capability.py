"""What each joint's drive can give: acceleration limits derived from a robot's URDF effort
limits and inertials, the rule the built-in iiwa14's default limits come from.

Joint i's limit is `share` of the acceleration its drive gives when every joint it is coupled
to accelerates at the same rate, in the worst of `samples` random configurations (uniform
within the joint limits, the base level and at rest):

    a_i = share * (tau_i - max |g_i(q)|) / max_q sum_j |M_ij(q)|

with tau_i the effort limit, g the gravity torques and M the joint-space mass matrix
(armature included) at rest. share = 0.5 holds the other half of the torque back for the
servo's corrections, the joints' coupling beyond that and the base's acceleration.

    >>> import baornn, baornn.sim
    >>> limits = baornn.sim.acceleration_limits(baornn.iiwa14())
    >>> [round(float(a), 1) for a in limits[:4]]
    [22.0, 16.0, 25.4, 21.0]
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from .model import build

#: The share of a drive's torque (after gravity) that the limits use.
SHARE = 0.5
#: Configurations sampled.
SAMPLES = 2000


def acceleration_limits(robot, share: float = SHARE, samples: int = SAMPLES, seed: int = 0,
                        default_inertia=None) -> np.ndarray:
    """Per-joint acceleration limits (rad/s² or m/s², one per joint) that the drives of
    `robot`'s arm can give with `share` of their torque to spare (see the module docs): pass
    them as `joint_acceleration=`. Needs the URDF's inertials and effort limits (a joint
    without an effort limit gets the simulation's `Servo.default_effort`); a robot without
    inertials raises as `build` does, unless `default_inertia=(mass, radius)`. A joint whose
    drive has no torque left after gravity gets 0 and raises a ValueError naming it."""
    if not (math.isfinite(share) and 0 < share <= 1):
        raise ValueError(f"share: must be in (0, 1], got {share}")
    if int(samples) != samples or samples < 1:
        raise ValueError(f"samples: must be a positive whole number, got {samples}")
    # The arm's block of the joint-space mass matrix and its gravity torques do not depend on
    # the base (level, at rest), so the robot is simulated on the base it has.
    home = robot.home()
    sim = build(robot, home, default_inertia=default_inertia)
    model, data = sim.model, mujoco.MjData(sim.model)
    lower, upper = np.asarray(robot.lower), np.asarray(robot.upper)
    # A continuous joint samples a full turn.
    lower = np.where(np.isfinite(lower), lower, -math.pi)
    upper = np.where(np.isfinite(upper), upper, math.pi)
    rng = np.random.default_rng(seed)
    dof = sim.dof_adr
    full = np.zeros((model.nv, model.nv))
    coupled = np.zeros(len(dof))
    gravity = np.zeros(len(dof))
    for _ in range(int(samples)):
        state = np.concatenate([home[:3], rng.uniform(lower, upper)])
        sim.set_state(data, state)
        mujoco.mj_fullM(model, data, full)
        coupled = np.maximum(coupled, np.abs(full[np.ix_(dof, dof)]).sum(axis=1))
        gravity = np.maximum(gravity, np.abs(data.qfrc_bias[dof]))
    spare = sim.effort - gravity
    weak = [name for name, s in zip(sim.joint_names, spare) if s <= 0]
    if weak:
        raise ValueError(f"acceleration_limits: the drives of {', '.join(weak)} cannot hold "
                         "the arm against gravity (effort limit at or below the gravity torque)")
    return share * spare / coupled
