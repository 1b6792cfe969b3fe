"""`Plant`: the simulated robot as a controller sees it. Read the measured state, hold a
command for some time, read what the physics did meanwhile. `baornn.sim.run` closes the loop
with it; a ROS 2 node or any other loop can drive it the same way.

    plant = baornn.sim.Plant(robot)
    state = plant.admissible_state()            # joints clamped onto their limits
    res = controller.step(target, state=state)
    tick = plant.hold(res.base_command, res.joint_velocities, 0.01)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .contacts import obstacle_contacts
from .model import SimModel, build
from .result import SATURATION


@dataclass
class TickPhysics:
    """What happened over one `Plant.hold`: torque_ratio (largest |torque| / limit per
    joint), saturated_steps (physics steps per joint with the torque at its limit), tilt
    (largest chassis tilt, rad), wheel_lift (largest gap under a wheel or caster, m),
    contact_steps (physics steps with a robot-obstacle contact), contact_depth (deepest, m),
    contact_pairs ({(robot link or geom, obstacle index): physics steps})."""

    torque_ratio: np.ndarray
    saturated_steps: np.ndarray
    tilt: float = 0.0
    wheel_lift: float = 0.0
    contact_steps: int = 0
    contact_depth: float = 0.0
    contact_pairs: dict = field(default_factory=dict)


def _yaw(xmat) -> float:
    return math.atan2(xmat[3], xmat[0])


def _tilt(xmat) -> float:
    return math.acos(max(-1.0, min(1.0, xmat[8])))


class Plant:
    """A `SimModel` and its MuJoCo data, at `state` (default `robot.home()`) at rest. Give
    `sim_model` (from `build`) or the keywords of `build` (`obstacles`, `arm_mode`,
    `physics_dt`, `chassis`, `servo`, `default_inertia`)."""

    def __init__(self, robot, state=None, sim_model: SimModel | None = None, **build_options):
        state = robot.home() if state is None else np.asarray(state, dtype=float)
        self.sim = sim_model or build(robot, state, **build_options)
        self.model = self.sim.model
        self.data = mujoco.MjData(self.model)
        self.sim.set_state(self.data, state)
        self.psi = float(state[2])
        self.lower, self.upper = robot.lower, robot.upper
        self._obstacle_index = {int(g): k for k, g in enumerate(self.sim.obstacle_geoms)}
        self._mass = np.zeros((self.model.nv, self.model.nv))

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return float(self.data.time)

    @property
    def physics_dt(self) -> float:
        return float(self.model.opt.timestep)

    def state(self) -> np.ndarray:
        """[x, y, psi, q] now (psi unwrapped next to the last reading), as measured: joints
        may be past their limits by what the soft limits let through."""
        sim, d = self.sim, self.data
        if sim.base == "diff_drive":
            x, y = d.xpos[sim.base_body][:2]
            psi = _yaw(d.xmat[sim.base_body])
        elif sim.base == "omni":
            x, y, psi = d.qpos[sim.planar_qpos_adr]
        elif sim.base == "rail":
            x0, y0, psi = sim.fixed_pose
            s = float(d.qpos[sim.planar_qpos_adr[0]])
            x, y = x0 + s * math.cos(psi), y0 + s * math.sin(psi)
        else:
            x, y, psi = sim.fixed_pose
        psi = self.psi + math.remainder(psi - self.psi, 2 * math.pi)
        self.psi = psi
        return np.concatenate([[x, y, psi], d.qpos[sim.qpos_adr]])

    def admissible_state(self) -> np.ndarray:
        """`state()` with the joints clamped onto their limits, as `Controller.step` admits."""
        return self.clamp(self.state())

    def clamp(self, state) -> np.ndarray:
        state = np.array(state, dtype=float)
        state[3:] = np.clip(state[3:], self.lower, self.upper)
        return state

    def velocity(self) -> np.ndarray:
        """The measured counterpart of `Controller.step`'s `velocity=`: the base command's
        quantities (wheel speeds, body velocity vx, vy, omega, or a rail's carriage speed;
        none for a fixed base), then the joint velocities."""
        sim, d = self.sim, self.data
        if sim.base == "diff_drive":
            base = d.qvel[sim.wheel_dof_adr]
        elif sim.base == "omni":
            dofs = sim.model.jnt_dofadr[sim.model.actuator_trnid[sim.planar_actuators, 0]]
            vx, vy, w = d.qvel[dofs]
            c, s = math.cos(self.psi), math.sin(self.psi)
            base = np.array([c * vx + s * vy, -s * vx + c * vy, w])
        elif sim.base == "rail":
            dofs = sim.model.jnt_dofadr[sim.model.actuator_trnid[sim.planar_actuators, 0]]
            base = d.qvel[dofs]
        else:
            base = np.zeros(0)
        return np.concatenate([base, d.qvel[sim.dof_adr]])

    def tip(self) -> np.ndarray:
        return self.sim.tip(self.data)

    def tip_rotation(self) -> np.ndarray:
        return self.data.site_xmat[self.sim.tip_site].reshape(3, 3).copy()

    def joint_torque(self) -> np.ndarray:
        """The arm's actuator torques (N m or N) of the last physics step."""
        return self.data.qfrc_actuator[self.sim.dof_adr].copy()

    def command(self, base_command, joint_velocities, q_start, tau, accelerations=None,
                position=None) -> None:
        """Writes the controls for time `tau` into a held command (call after mj_step1).
        `accelerations` (the commanded joint accelerations) add their inertial feed-forward
        M(q)·a; `position` is the servo mode's position target (default q_start + v·tau)."""
        sim, d = self.sim, self.data
        d.ctrl[sim.velocity_actuators] = joint_velocities
        # Gravity and Coriolis at the current state (mj_step1 has just computed them), and
        # the joint's viscous friction at the commanded speed: what a robot's own joint
        # controller compensates. Without the latter a velocity servo of the wrist (kv about
        # 0.1 N m s/rad against the URDF's 0.5 damping) would deliver a fifth of its command.
        torque = (d.qfrc_bias[sim.dof_adr]
                  + sim.model.dof_damping[sim.dof_adr] * joint_velocities)
        if accelerations is not None:
            # The arm's rows of the joint-space mass matrix (mj_step1 has just factored it).
            mujoco.mj_fullM(self.model, d, self._mass)
            dof = sim.dof_adr
            torque = torque + self._mass[np.ix_(dof, dof)] @ np.asarray(accelerations, float)
        d.ctrl[sim.torque_actuators] = torque
        if sim.arm_mode == "servo":
            d.ctrl[sim.position_actuators] = (q_start + joint_velocities * tau
                                              if position is None else position)
        if sim.base == "diff_drive":
            d.ctrl[sim.wheel_actuators] = base_command
        elif sim.base == "omni":
            vx, vy, w = base_command
            psi = d.qpos[sim.planar_qpos_adr[2]]
            c, s = math.cos(psi), math.sin(psi)
            d.ctrl[sim.planar_actuators] = [c * vx - s * vy, s * vx + c * vy, w]
        elif sim.base == "rail":
            d.ctrl[sim.planar_actuators] = base_command

    def hold(self, base_command, joint_velocities, duration: float,
             q_start=None, motion=None) -> TickPhysics:
        """Holds the commands (base command as `StepResult.base_command`, joint velocities)
        for `duration` s (whole physics steps); in the servo arm mode the position servos
        follow q_start + v t (q_start: the measured joints, clamped, by default). With
        `motion` (a `StepResult.sample`: t in [0, duration] -> its state, joint velocities,
        accelerations and base command) the servos follow that motion instead, sampled at
        the middle of each physics step, with its accelerations as inertial feed-forward.
        Returns what the physics did meanwhile."""
        sim, model, data = self.sim, self.model, self.data
        steps = int(round(duration / self.physics_dt))
        v = np.asarray(joint_velocities, dtype=float)
        base = np.asarray(base_command, dtype=float)
        q0 = self.admissible_state()[3:] if q_start is None else np.asarray(q_start, float)
        m = len(v)
        out = TickPhysics(np.zeros(m), np.zeros(m, dtype=int))
        effort = sim.effort
        dt = self.physics_dt
        for s in range(steps):
            mujoco.mj_step1(model, data)
            if motion is None:
                self.command(base, v, q0, s * dt)
            else:
                at = motion(min((s + 0.5) * dt, duration))
                self.command(np.asarray(at["base_command"], float),
                             np.asarray(at["joint_velocities"], float), q0, s * dt,
                             accelerations=at["joint_accelerations"],
                             position=np.asarray(at["state"], float)[3:])
            mujoco.mj_step2(model, data)
            tau = np.abs(data.qfrc_actuator[sim.dof_adr]) / effort
            out.torque_ratio = np.maximum(out.torque_ratio, tau)
            out.saturated_steps += tau >= SATURATION
            if sim.base == "diff_drive":
                out.tilt = max(out.tilt, _tilt(data.xmat[sim.base_body]))
                bottoms = data.geom_xpos[sim.contact_geoms, 2] - sim.contact_radii
                out.wheel_lift = max(out.wheel_lift, float(bottoms.max()))
            if self._obstacle_index:
                hits = obstacle_contacts(model, data, sim.obstacle_geoms)
                if hits:
                    out.contact_steps += 1
                    for geom, obstacle, depth in hits:
                        out.contact_depth = max(out.contact_depth, depth)
                        key = (sim.robot_geoms.get(geom, mujoco.mj_id2name(
                            model, mujoco.mjtObj.mjOBJ_GEOM, geom)),
                            self._obstacle_index[obstacle])
                        out.contact_pairs[key] = out.contact_pairs.get(key, 0) + 1
        # mj_step2 leaves the positions integrated but the kinematics of the state before:
        # bring them up to date for the readings.
        mujoco.mj_forward(model, data)
        return out

    def wheel_loads(self) -> np.ndarray:
        """The ground's normal force on each driven wheel (left, right), N: what its traction
        is the friction coefficient times; zeros(0) without wheels."""
        sim, data = self.sim, self.data
        if sim.base != "diff_drive":
            return np.zeros(0)
        wheels = [int(g) for g in sim.contact_geoms[:2]]
        loads = np.zeros(2)
        force = np.zeros(6)
        for i in range(data.ncon):
            c = data.contact[i]
            for side, geom in enumerate(wheels):
                if geom in (c.geom1, c.geom2):
                    mujoco.mj_contactForce(sim.model, data, i, force)
                    loads[side] += force[0]
        return loads

    def slip(self) -> tuple[np.ndarray, float]:
        """Wheel slip (left, right: rim speed minus the wheel centre's ground speed along the
        heading, m/s) and the axle centre's lateral speed (m/s); zeros without wheels."""
        sim, data = self.sim, self.data
        if sim.base != "diff_drive":
            return np.zeros(0), 0.0
        rot = data.xmat[sim.base_body].reshape(3, 3)
        heading, across = rot[:, 0], rot[:, 1]
        vel = np.zeros(6)
        slips = []
        centre = np.zeros(3)
        for body, dof in zip(sim.wheel_bodies, sim.wheel_dof_adr):
            mujoco.mj_objectVelocity(sim.model, data, mujoco.mjtObj.mjOBJ_BODY, int(body), vel, 0)
            slips.append(sim.robot.cart.r * float(data.qvel[dof]) - float(vel[3:] @ heading))
            centre += vel[3:] / 2
        return np.array(slips), float(centre @ across)
