"""`SimRun`: a closed-loop run in the simulation, with the fields and `metrics` of
`baornn.Run` (tip = the simulated tip) and what a robot engineer looks at beyond them."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from baornn._deprecated import run_objective

# A joint whose actuator torque is within this fraction of its limit counts as saturated
# (the sum of the servos is clamped onto the limit, so saturated torques equal it).
SATURATION = 1.0 - 1e-6
TIPPED = np.radians(45.0)


@dataclass
class SimRun:
    """Tick k ends at t[k] = (k + 1) ts. Metres, radians, seconds, N m.

    As `baornn.Run`: t, states (measured at the end of each tick), initial_state, tip (the
    simulated tip), reference, error (tip - reference), position_error (|error|; `objective`
    is its deprecated name), rotation_error, tip_rotation, joint_velocities and base_command
    (the commands), wheel_speeds (differential drive), status, evaluations, wall_time (the
    controller's time, all ticks), solver, ts, seed, trajectory, robot, params, clearance (the
    controller's, None without obstacles).

    Physics: commanded_states (each tick's new state), measured_velocities (joints, end of
    tick), joint_torque (end of tick, (n, m)), torque_ratio (largest |torque| / limit within
    the tick, (n, m)), saturated_steps (physics steps within the tick with the torque at its
    limit, (n, m) int), effort (limits, (m,)), wheel_slip ((n, 2) m/s: wheel rim speed minus
    the ground speed of the wheel centre along the heading; differential drive), lateral_speed
    ((n,) m/s: the axle centre's speed across the heading), wheel_load ((n, 2) N: the
    ground's normal force on each driven wheel at the end of the tick), tilt ((n,) rad: largest angle of
    the chassis' z axis from the vertical within the tick), wheel_lift ((n,) m: the largest
    gap under a wheel or caster within the tick), contact_steps ((n,) int: physics steps with
    a robot-obstacle contact), contact_depth ((n,) m: deepest such contact), contact_pairs
    ({(robot link, obstacle index): physics steps}), solve_time ((n,) s per controller tick),
    physics_dt, arm_mode, error_message (why the run stopped early, or None).
    """

    t: np.ndarray
    states: np.ndarray
    initial_state: np.ndarray
    tip: np.ndarray
    reference: np.ndarray
    tip_rotation: np.ndarray
    rotation_error: np.ndarray
    joint_velocities: np.ndarray
    base_command: np.ndarray
    status: list
    evaluations: np.ndarray
    solver: str
    ts: float
    seed: int
    trajectory: object
    robot: object
    params: dict
    clearance: np.ndarray | None
    commanded_states: np.ndarray
    measured_velocities: np.ndarray
    joint_torque: np.ndarray
    torque_ratio: np.ndarray
    saturated_steps: np.ndarray
    effort: np.ndarray
    wheel_slip: np.ndarray
    lateral_speed: np.ndarray
    wheel_load: np.ndarray
    tilt: np.ndarray
    wheel_lift: np.ndarray
    contact_steps: np.ndarray
    contact_depth: np.ndarray
    contact_pairs: dict
    solve_time: np.ndarray
    physics_dt: float
    arm_mode: str
    base_kind: str
    error_message: str | None = None
    extra: dict = field(default_factory=dict)

    @property
    def error(self) -> np.ndarray:
        return self.tip - self.reference

    @property
    def position_error(self) -> np.ndarray:
        """|tip - reference| per tick (n,), m: the paper's g, what `metrics` averages."""
        return np.linalg.norm(self.error, axis=1)

    @property
    def objective(self) -> np.ndarray:
        """Deprecated name of `position_error` (a `DeprecationWarning`)."""
        return run_objective(self)

    @property
    def wall_time(self) -> float:
        return float(np.sum(self.solve_time))

    @property
    def wheel_speeds(self) -> np.ndarray:
        if self.base_kind != "diff_drive":
            raise ValueError("wheel_speeds: only a differential-drive base has wheel speeds; "
                             "use base_command")
        return self.base_command

    def _rate(self, values, start):
        prev = np.vstack([start[None, :], values[:-1]]) if len(values) else values
        return (values - prev) / self.ts

    @property
    def joint_acceleration(self) -> np.ndarray:
        """(n, m) rad/s^2: change of the joint velocity command over each tick."""
        return self._rate(self.joint_velocities, np.zeros(self.joint_velocities.shape[1]))

    @property
    def base_acceleration(self) -> np.ndarray:
        return self._rate(self.base_command, np.zeros(self.base_command.shape[1]))

    @property
    def wheel_acceleration(self) -> np.ndarray:
        return self._rate(self.wheel_speeds, np.zeros(2))

    def __len__(self) -> int:
        return len(self.t)

    def metrics(self, settle: float = 2.0) -> dict:
        """`baornn.Run.metrics`'s figures (mean_g, mean_ex/ey/ez, max_g, rms_g, their
        settled_ forms over t >= settle, evaluations_per_tick, max_evaluations, wall_time,
        wall_time_per_tick) and the physics ones: max_tilt_deg, tipped (tilt past 45 deg),
        max_wheel_lift, max_slip, max_lateral_speed, min_wheel_load (N, the least a driven
        wheel was pressed onto the ground at a tick's end), torque_saturation (the largest share of
        physics steps any joint spent at its torque limit), max_torque_ratio, contact_steps,
        max_contact_depth, mean_solve_time, max_solve_time, stalled_after_settle (ticks with
        status "stalled" at t >= settle), ticks, completed (the run reached its end)."""
        if not (np.isfinite(settle) and settle >= 0):
            raise ValueError(f"settle: must be >= 0, got {settle}")
        out = {"solver": self.solver, "trajectory": self.trajectory.kind, "seed": self.seed,
               "settle": settle, "arm_mode": self.arm_mode}
        g, e = self.position_error, np.abs(self.error)
        settled = self.t >= settle - 1e-9
        for prefix, mask in (("", np.ones(len(g), bool)), ("settled_", settled)):
            out[prefix + "ticks"] = int(mask.sum())
            if mask.any():
                out[prefix + "mean_g"] = float(g[mask].mean())
                for k, axis in enumerate("xyz"):
                    out[f"{prefix}mean_e{axis}"] = float(e[mask, k].mean())
                out[prefix + "max_g"] = float(g[mask].max())
                out[prefix + "rms_g"] = float(np.sqrt(np.mean(g[mask] ** 2)))
            else:
                for key in ("mean_g", "mean_ex", "mean_ey", "mean_ez", "max_g", "rms_g"):
                    out[prefix + key] = float("nan")
        n = max(len(self.t), 1)
        out["evaluations_per_tick"] = float(np.sum(self.evaluations) / n)
        out["max_evaluations"] = int(np.max(self.evaluations)) if len(self.evaluations) else 0
        out["wall_time"] = self.wall_time
        out["wall_time_per_tick"] = self.wall_time / n
        steps = max(int(round(self.ts / self.physics_dt)), 1) * n
        out["max_tilt_deg"] = float(np.degrees(self.tilt.max())) if len(self.tilt) else 0.0
        out["tipped"] = bool(len(self.tilt) and self.tilt.max() > TIPPED)
        out["max_wheel_lift"] = float(self.wheel_lift.max()) if len(self.wheel_lift) else 0.0
        out["max_slip"] = float(np.abs(self.wheel_slip).max()) if self.wheel_slip.size else 0.0
        out["max_lateral_speed"] = (float(np.abs(self.lateral_speed).max())
                                    if self.lateral_speed.size else 0.0)
        out["min_wheel_load"] = (float(self.wheel_load.min()) if self.wheel_load.size
                                 else float("nan"))
        out["torque_saturation"] = (float(self.saturated_steps.sum(axis=0).max() / steps)
                                    if self.saturated_steps.size else 0.0)
        out["max_torque_ratio"] = (float(self.torque_ratio.max())
                                   if self.torque_ratio.size else 0.0)
        out["contact_steps"] = int(self.contact_steps.sum())
        out["max_contact_depth"] = (float(self.contact_depth.max())
                                    if self.contact_depth.size else 0.0)
        out["mean_solve_time"] = float(self.solve_time.mean()) if len(self.solve_time) else 0.0
        out["max_solve_time"] = float(self.solve_time.max()) if len(self.solve_time) else 0.0
        out["stalled_after_settle"] = int(sum(
            1 for s, ok in zip(self.status, settled) if ok and s == "stalled"))
        out["completed"] = self.error_message is None
        return out

    def __repr__(self) -> str:
        return (f"SimRun(solver='{self.solver}', arm_mode='{self.arm_mode}', "
                f"ticks={len(self.t)}, ts={self.ts}, physics_dt={self.physics_dt})")
