"""Figures of a `SimRun`, in the style of `baornn.plot` (no pyplot: each function returns a
`matplotlib.figure.Figure`). The tip and error figures are `baornn.plot`'s own."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from baornn import plot


def _title(run, what):
    return f"{run.solver.upper()} on the {run.trajectory.kind} in MuJoCo ({run.arm_mode} arm): {what}"


def tilt(run, title=None):
    """Chassis tilt (deg) and the largest gap under a wheel or caster (mm) per tick."""
    fig = Figure(figsize=(9, 5), layout="constrained")
    ax_t, ax_l = fig.subplots(2, 1, sharex=True)
    ax_t.plot(run.t, np.degrees(run.tilt), color="tab:red")
    ax_t.set_ylabel("tilt (deg)")
    ax_l.plot(run.t, run.wheel_lift * 1e3, color="tab:blue")
    ax_l.axhline(5.0, color="tab:red", linestyle=":", linewidth=1)
    ax_l.set_ylabel("wheel lift (mm; dotted: 5)")
    ax_l.set_xlabel("t (s)")
    fig.suptitle(title or _title(run, "tilt and wheel lift"))
    return fig


def slip(run, title=None):
    """Wheel slip (rim speed minus ground speed, m/s) and the base's lateral speed."""
    fig = Figure(figsize=(9, 5), layout="constrained")
    ax_s, ax_l = fig.subplots(2, 1, sharex=True)
    if run.wheel_slip.size:
        ax_s.plot(run.t, run.wheel_slip[:, 0], label="left")
        ax_s.plot(run.t, run.wheel_slip[:, 1], label="right")
        ax_s.legend(fontsize=8, loc="upper right")
    ax_s.set_ylabel("wheel slip (m/s)")
    ax_l.plot(run.t, run.lateral_speed, color="tab:purple")
    ax_l.set_ylabel("lateral speed (m/s)")
    ax_l.set_xlabel("t (s)")
    fig.suptitle(title or _title(run, "wheel slip and lateral speed"))
    return fig


def commands(run, title=None):
    """Commanded joint velocities (solid) against the measured ones (thin), and the base
    command (wheel speeds or body velocity)."""
    fig = Figure(figsize=(9, 7), layout="constrained")
    ax_q, ax_b = fig.subplots(2, 1, sharex=True)
    names = run.robot.joint_names
    for j, name in enumerate(names):
        line, = ax_q.plot(run.t, run.joint_velocities[:, j], label=name)
        ax_q.plot(run.t, run.measured_velocities[:, j], color=line.get_color(), linewidth=0.5,
                  alpha=0.7)
    ax_q.set_ylabel("joint velocity (rad/s)")
    ax_q.legend(fontsize=7, ncol=4, loc="upper right")
    labels = {"diff_drive": ["left wheel (rad/s)", "right wheel (rad/s)"],
              "omni": ["vx (m/s)", "vy (m/s)", "omega (rad/s)"],
              "rail": ["v (m/s)"]}.get(run.base_kind, [])
    for j, label in enumerate(labels):
        ax_b.plot(run.t, run.base_command[:, j], label=label)
    if labels:
        ax_b.legend(fontsize=8, loc="upper right")
    ax_b.set_ylabel("base command")
    ax_b.set_xlabel("t (s)")
    fig.suptitle(title or _title(run, "commands (thin: measured joint velocities)"))
    return fig


def torques(run, title=None):
    """The largest |torque| / limit of each joint within each tick."""
    fig = Figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.subplots()
    for j, name in enumerate(run.robot.joint_names):
        ax.plot(run.t, run.torque_ratio[:, j], label=name, linewidth=0.8)
    ax.axhline(1.0, color="tab:red", linestyle=":", linewidth=1)
    ax.set_ylabel("|torque| / limit")
    ax.set_xlabel("t (s)")
    ax.legend(fontsize=7, ncol=4, loc="upper right")
    fig.suptitle(title or _title(run, "joint torques against their limits"))
    return fig


def save_figures(run, out_dir, prefix=None, dpi=100) -> list[Path]:
    """Writes the tip, error, tilt, slip, commands and torques figures of `run` as PNG."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    prefix = prefix or f"{run.trajectory.kind}_{run.solver}_sim"
    paths = []
    for name, make in [("tip", plot.tip_vs_reference), ("error", plot.tracking_error),
                       ("tilt", tilt), ("slip", slip), ("commands", commands),
                       ("torques", torques)]:
        fig = make(run)
        path = out_dir / f"{prefix}_{name}.png"
        fig.savefig(path, dpi=dpi)
        paths.append(path)
    return paths
