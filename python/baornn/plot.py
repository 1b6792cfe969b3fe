"""Figures of a tracking run, as the paper shows them.

Every function takes a `baornn.Run` (or several) and returns a `matplotlib.figure.Figure`.
Figures are built without `pyplot`, so no GUI backend is touched and nothing is shown:
save them with `fig.savefig(path)` or use `save_run_figures`.

- `motion_3d`: arm links and cart footprints at snapshots, with the tip path and reference,
  and the run's obstacles.
- `clearance_over_time`: the clearance of one or several runs, with the margin.
- `joint_angles`, `cart_states`: the state over time (with limits).
- `tip_vs_reference`, `tracking_error`: x, y, z of the tip against the reference; e and g.
- `tip_kinematics`: tip velocity and acceleration by finite differences.
- `velocities`: joint velocities and wheel speeds (or base command) over time, with their
  accelerations per tick and the limits, as in the paper's Figs. 4, 6 and 8.
- `comparison`: several runs (e.g. BAORNN, PSO and DLS) on one trajectory.
- `frontier`: settled error against CPU time per tick, from the rows of
  `baornn.frontier.summarise` (not runs).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

import baornn

__all__ = [
    "as_obstacle",
    "cart_footprint",
    "cart_states",
    "clearance_over_time",
    "comparison",
    "finite_differences",
    "frontier",
    "joint_angles",
    "motion_3d",
    "run_clearance",
    "save_run_figures",
    "tip_kinematics",
    "tip_vs_reference",
    "tracking_error",
    "velocities",
    "with_start",
]

_XYZ = ("x", "y", "z")


def with_start(run):
    """Times, states and tip positions including the initial state at t = 0.

    Returns `(t, states, tip)` with n + 1 rows: the run's arrays start at the first tick,
    t = ts, so the starting pose is prepended for plotting.
    """
    robot = run.robot
    t = np.concatenate([[0.0], run.t])
    states = np.vstack([run.initial_state, run.states])
    tip = np.vstack([robot.forward(run.initial_state), run.tip])
    return t, states, tip


def cart_footprint(robot, pose, length=None, width=None):
    """Corners (4, 2) of the cart's rectangle for pose (x, y, psi), world frame, metres.

    The kinematic model has no body size, so the drawing uses `width` = 2R + 2r (the wheels
    outside the track) and `length` = 2·max(2r, R) by default, centred on the wheel axle.
    """
    cart = robot.cart
    width = 2.0 * (cart.R + cart.r) if width is None else width
    length = 2.0 * max(2.0 * cart.r, cart.R) if length is None else length
    x, y, psi = pose
    c, s = math.cos(psi), math.sin(psi)
    # The pose is of the reference point P, a distance d ahead of the axle.
    ax, ay = x - cart.d * c, y - cart.d * s
    half = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * [length / 2, width / 2]
    rot = np.array([[c, -s], [s, c]])
    return half @ rot.T + [ax, ay]


def _snapshot_indices(n, count):
    count = max(2, min(count, n))
    return np.unique(np.linspace(0, n - 1, count).round().astype(int))


def motion_3d(run, snapshots=8, title=None, obstacles=None):
    """3-D motion: arm links (polylines through the joint frames) and cart footprints at
    `snapshots` evenly spaced ticks, the tip path, the reference path, and the obstacles
    (`Sphere`, `Capsule`, `Box`, `Cylinder`, `HalfSpace` or their `Run.params` dicts;
    default: the run's own, `run.params["obstacles"]`; `[]` draws none)."""
    if obstacles is None:
        obstacles = (getattr(run, "params", None) or {}).get("obstacles") or []
    shapes = [as_obstacle(o) for o in obstacles]
    t, states, tip = with_start(run)
    robot = run.robot
    fig = Figure(figsize=(8, 7), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ref = run.trajectory(t)
    ax.plot(*ref.T, color="black", linestyle="--", linewidth=1.2, label="reference $x_r$")
    ax.plot(*tip.T, color="tab:red", linewidth=1.2, label="end effector $F(\\Theta)$")
    ax.plot(states[:, 0], states[:, 1], np.zeros(len(t)), color="tab:gray", linewidth=1,
            label="cart point P")
    idx = _snapshot_indices(len(t), snapshots)
    colors = [_fade("tab:blue", k / max(1, len(idx) - 1)) for k in range(len(idx))]
    for color, i in zip(colors, idx):
        frames = robot.frame_positions(states[i])
        ax.plot(*frames.T, color=color, linewidth=2.0, marker="o", markersize=2.5)
        corners = cart_footprint(robot, states[i, :3])
        loop = np.vstack([corners, corners[:1]])
        ax.plot(loop[:, 0], loop[:, 1], np.zeros(5), color=color, linewidth=1.2)
        # The mast from the ground to the arm base, so the cart reads as a body.
        base = frames[0]
        ax.plot([base[0], base[0]], [base[1], base[1]], [0.0, base[2]], color=color,
                linewidth=1.0, linestyle=":")
    ax.plot([], [], color="tab:blue", linewidth=2, label="arm and cart (light: early)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    points = np.vstack([ref, tip, np.c_[states[:, :2], np.zeros(len(t))]])
    bounded = [s for s in shapes if not isinstance(s, baornn.HalfSpace)]
    _equal_3d(ax, np.vstack([points] + [_shape_corners(s) for s in bounded]))
    for shape in shapes:
        _draw_obstacle(ax, shape)
    if shapes:
        ax.plot([], [], color=_OBSTACLE_COLOR, linewidth=4, alpha=0.5, label="obstacles")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title or f"{run.solver.upper()} on the {run.trajectory.kind}: motion")
    return fig


_OBSTACLE_COLOR = "tab:orange"


def as_obstacle(o):
    """An obstacle (`Sphere`, `Capsule`, `Box`, `Cylinder`, `HalfSpace`) as it is, or rebuilt
    from its `Run.params["obstacles"]` dict."""
    if isinstance(o, (baornn.Sphere, baornn.Capsule, baornn.Box, baornn.Cylinder,
                      baornn.HalfSpace)):
        return o
    kind = o["kind"]
    if kind == "sphere":
        return baornn.Sphere(o["center"], o["radius"])
    if kind == "capsule":
        return baornn.Capsule(o["a"], o["b"], o["radius"])
    if kind == "box":
        return baornn.Box(o["center"], o["half_extents"], o["rotation"])
    if kind == "cylinder":
        return baornn.Cylinder(o["a"], o["b"], o["radius"])
    if kind == "half_space":
        return baornn.HalfSpace(o["normal"], o["offset"])
    raise ValueError(f"obstacles: unknown obstacle kind {kind!r}")


def _box_corners(box):
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    return signs * box.half_extents @ np.array(box.rotation).T + box.center


def _shape_corners(shape):
    """Points whose bounding box holds the (bounded) shape."""
    if isinstance(shape, baornn.Box):
        return _box_corners(shape)
    ends = ([shape.center] if isinstance(shape, baornn.Sphere) else [shape.a, shape.b])
    ends = np.array(ends, dtype=float)
    return np.vstack([ends - shape.radius, ends + shape.radius])


def _sphere_mesh(center, radius, n=16):
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, n), np.linspace(0, np.pi, n // 2 + 1))
    return (center[0] + radius * np.cos(u) * np.sin(v),
            center[1] + radius * np.sin(u) * np.sin(v),
            center[2] + radius * np.cos(v))


def _draw_obstacle(ax, shape):
    """Draws one obstacle as a translucent surface; a half-space as the square of its plane
    under the axes' current extent."""
    style = {"color": _OBSTACLE_COLOR, "alpha": 0.35, "linewidth": 0, "shade": True}
    if isinstance(shape, baornn.Sphere):
        ax.plot_surface(*_sphere_mesh(shape.center, shape.radius), **style)
    elif isinstance(shape, baornn.Capsule):
        a, b = np.array(shape.a), np.array(shape.b)
        for end in (a, b):
            ax.plot_surface(*_sphere_mesh(end, shape.radius), **style)
        axis = b - a
        if np.linalg.norm(axis) > 0:
            u, w = _plane_basis(axis / np.linalg.norm(axis))
            phi, s = np.meshgrid(np.linspace(0, 2 * np.pi, 24), [0.0, 1.0])
            ring = shape.radius * (np.cos(phi)[..., None] * u + np.sin(phi)[..., None] * w)
            pts = a + s[..., None] * axis + ring
            ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], **style)
    elif isinstance(shape, baornn.Cylinder):
        a, b = np.array(shape.a), np.array(shape.b)
        axis = b - a
        u, w = _plane_basis(axis / np.linalg.norm(axis))
        phi = np.linspace(0, 2 * np.pi, 24)
        ring = np.cos(phi)[..., None] * u + np.sin(phi)[..., None] * w
        # The side, then each cap as a disc.
        s, _ = np.meshgrid([0.0, 1.0], phi, indexing="ij")
        pts = a + s[..., None] * axis + shape.radius * ring
        ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], **style)
        for end in (a, b):
            rho, _ = np.meshgrid([0.0, shape.radius], phi, indexing="ij")
            pts = end + rho[..., None] * ring
            ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], **style)
    elif isinstance(shape, baornn.Box):
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        c = _box_corners(shape)
        faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4],
                 [1, 3, 7, 5]]
        ax.add_collection3d(Poly3DCollection([c[f] for f in faces], facecolor=_OBSTACLE_COLOR,
                                             alpha=0.35, edgecolor=_OBSTACLE_COLOR))
    else:
        n = np.array(shape.normal)
        lo = np.array([ax.get_xlim()[0], ax.get_ylim()[0], ax.get_zlim()[0]])
        hi = np.array([ax.get_xlim()[1], ax.get_ylim()[1], ax.get_zlim()[1]])
        centre = (lo + hi) / 2
        centre = centre - (centre @ n - shape.offset) * n
        u, w = _plane_basis(n)
        half = (hi - lo).max() / 2
        s, r = np.meshgrid([-half, half], [-half, half])
        pts = centre + s[..., None] * u + r[..., None] * w
        ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], **{**style, "alpha": 0.2})


def _plane_basis(n):
    """Two unit vectors orthogonal to the unit vector `n` and to each other."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def clearance_over_time(runs, margin=None, obstacles=None, title=None):
    """Clearance (m) over time of one run or of several (a mapping label -> run), with the
    `margin` as a horizontal line. A run's own `Run.clearance` is used; a run without one
    (tracked without obstacles) is measured against `obstacles` with `robot.clearance`."""
    if not isinstance(runs, Mapping):
        runs = {runs.solver.upper(): runs}
    fig = Figure(figsize=(9, 4.5), layout="constrained")
    ax = fig.add_subplot()
    for label, run in runs.items():
        c = run_clearance(run, obstacles)
        ax.plot(run.t, c, label=f"{label} (min {c.min():.3f} m)",
                linestyle="-" if getattr(run, "clearance", None) is not None else "--")
    if margin is not None:
        ax.axhline(margin, color="black", linewidth=1.0, linestyle=":",
                   label=f"margin {margin:g} m")
    ax.axhline(0.0, color="tab:red", linewidth=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("clearance (m)")
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title or "Clearance to the obstacles (below 0: overlapping)")
    return fig


def run_clearance(run, obstacles=None):
    """The clearance per tick of `run`: `run.clearance` when the run had obstacles, else
    measured against `obstacles` (the robot's built-in collision model and self pairs, as
    the constraint counts them)."""
    own = getattr(run, "clearance", None)
    if own is not None:
        return np.asarray(own)
    if obstacles is None:
        raise ValueError("obstacles: the run had no obstacles; give the ones to measure")
    shapes = [as_obstacle(o) for o in obstacles]
    return np.array([run.robot.clearance(s, shapes) for s in run.states])


def _fade(color, k):
    from matplotlib.colors import to_rgb

    rgb = np.array(to_rgb(color))
    return tuple(1.0 - (1.0 - rgb) * (0.3 + 0.7 * k))


def _equal_3d(ax, points):
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre, half = (lo + hi) / 2, max((hi - lo).max() / 2, 0.1)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(max(0.0, centre[2] - half), centre[2] + half)


def joint_angles(run, title=None):
    """Joint positions over time, one panel per joint, with the position limits."""
    t, states, _ = with_start(run)
    robot = run.robot
    m = robot.dof
    cols = 2 if m > 3 else 1
    rows = math.ceil(m / cols)
    fig = Figure(figsize=(9, 1.8 * rows + 0.8), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False).ravel()
    for j in range(m):
        ax = axes[j]
        unit = "m" if robot.joint_kinds[j] == "prismatic" else "rad"
        ax.plot(t, states[:, 3 + j], color="tab:blue")
        for lim in (robot.lower[j], robot.upper[j]):
            if np.isfinite(lim):
                ax.axhline(lim, color="tab:red", linestyle=":", linewidth=1)
        ax.set_ylabel(f"$\\theta_{{{j + 1}}}$ ({unit})")
        ax.set_title(robot.joint_names[j], fontsize=8)
    for ax in axes[m:]:
        ax.set_visible(False)
    for ax in axes[max(0, m - cols):m]:
        ax.set_xlabel("t (s)")
        # The bottom panel of its column even when the row below is empty.
        ax.xaxis.set_tick_params(labelbottom=True)
    fig.suptitle(title or f"{run.solver.upper()} on the {run.trajectory.kind}: joint angles "
                 "(dotted: limits)")
    return fig


def cart_states(run, title=None):
    """Cart pose x, y, psi over time, and the wheel speeds with their limits."""
    t, states, _ = with_start(run)
    cart = run.robot.cart
    fig = Figure(figsize=(9, 7), layout="constrained")
    axes = fig.subplots(4, 1, sharex=True)
    labels = ("x (m)", "y (m)", "$\\psi$ (rad)")
    for k in range(3):
        axes[k].plot(t, states[:, k], color="tab:blue")
        axes[k].set_ylabel(labels[k])
    w = run.wheel_speeds
    axes[3].step(run.t, w[:, 0], where="pre", label="left $\\dot\\phi_L$")
    axes[3].step(run.t, w[:, 1], where="pre", label="right $\\dot\\phi_R$")
    for lim in (-cart.phi_max, cart.phi_max):
        axes[3].axhline(lim, color="tab:red", linestyle=":", linewidth=1)
    axes[3].set_ylabel("wheel speed (rad/s)")
    axes[3].set_xlabel("t (s)")
    axes[3].legend(fontsize=8, loc="upper right")
    fig.suptitle(title or f"{run.solver.upper()} on the {run.trajectory.kind}: cart states")
    return fig


def velocities(run, joint_acceleration=None, wheel_acceleration=None, title=None):
    """Joint velocities and base commands over time, and their accelerations per tick.

    Four panels: the joint velocity commands (the paper's Figs. 4, 6, 8 show these and the
    wheel speeds), their change per tick over ts (`Run.joint_acceleration`), the base
    command (wheel speeds for a cart, body velocity for an omnidirectional base, the
    carriage speed for a rail; none for a fixed base) and its change
    (`Run.base_acceleration`). `joint_acceleration` (one value or one per joint) and
    `wheel_acceleration` draw the limits the run was given (dotted); the run's own `params`
    are used when they are not given.
    """
    robot = run.robot
    m = robot.dof
    params = run.params
    if joint_acceleration is None:
        joint_acceleration = params.get("joint_acceleration")
    if wheel_acceleration is None:
        wheel_acceleration = params.get("wheel_acceleration")
    k = run.base_command.shape[1]
    fig = Figure(figsize=(9, 9 if k else 5), layout="constrained")
    axes = fig.subplots(4 if k else 2, 1, sharex=True)
    t = run.t
    qd, qdd = run.joint_velocities, run.joint_acceleration
    for j in range(m):
        axes[0].step(t, qd[:, j], where="pre", linewidth=1, label=f"$\\dot\\theta_{{{j + 1}}}$")
        axes[1].step(t, qdd[:, j], where="pre", linewidth=1)
    axes[0].set_ylabel("joint velocity (rad/s)")
    axes[0].legend(fontsize=7, ncol=min(m, 7), loc="upper right")
    axes[1].set_ylabel("joint acceleration (rad/s²)")
    if joint_acceleration is not None:
        limit = np.max(np.atleast_1d(np.asarray(joint_acceleration, dtype=float)))
        if np.isfinite(limit):
            for lim in (-limit, limit):
                axes[1].axhline(lim, color="tab:red", linestyle=":", linewidth=1)
    if k:
        cart = robot.base_kind == "diff_drive"
        rail = robot.base_kind == "rail"
        names = (("$\\dot\\phi_L$", "$\\dot\\phi_R$") if cart else ("$v$",) if rail
                 else ("$v_x$", "$v_y$", "$\\omega$"))
        u, du = run.base_command, run.base_acceleration
        for i in range(k):
            axes[2].step(t, u[:, i], where="pre", label=names[i])
            axes[3].step(t, du[:, i], where="pre")
        axes[2].set_ylabel("wheel speed (rad/s)" if cart else "carriage speed (m/s)" if rail
                           else "body velocity")
        axes[2].legend(fontsize=8, loc="upper right")
        axes[3].set_ylabel("wheel acceleration (rad/s²)" if cart else "its change per s")
        if cart or rail:
            top = robot.cart.phi_max if cart else robot.base.v_max
            for lim in (-top, top):
                axes[2].axhline(lim, color="tab:red", linestyle=":", linewidth=1)
        if cart and wheel_acceleration is not None and np.isfinite(wheel_acceleration):
            for lim in (-wheel_acceleration, wheel_acceleration):
                axes[3].axhline(lim, color="tab:red", linestyle=":", linewidth=1)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title or f"{run.solver.upper()} on the {run.trajectory.kind}: velocities and "
                 "accelerations (dotted: limits)")
    return fig


def tip_vs_reference(run, title=None):
    """Tip x, y, z against the reference over time."""
    t, _, tip = with_start(run)
    ref = run.trajectory(t)
    fig = Figure(figsize=(9, 6), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for k, ax in enumerate(axes):
        ax.plot(t, ref[:, k], color="black", linestyle="--", label="reference")
        ax.plot(t, tip[:, k], color="tab:red", label="end effector")
        ax.set_ylabel(f"{_XYZ[k]} (m)")
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title or f"{run.solver.upper()} on the {run.trajectory.kind}: "
                 "end-effector position")
    return fig


# A log axis needs a floor: DLS reaches rounding error (1e-16 m), and an exact zero is
# possible; the axis label says when a run went below it.
_G_FLOOR = 1e-12


def _g_label(label, runs):
    if any(np.min(r.position_error, initial=np.inf) < _G_FLOOR for r in runs):
        return f"{label[:-1]}; below {_G_FLOOR:g} drawn at {_G_FLOOR:g})"
    return label


def tracking_error(run, title=None):
    """Error components e = F(Θ) − x_r (eq. 21) and the position error g = ‖e‖ (log scale)."""
    fig = Figure(figsize=(9, 6), layout="constrained")
    ax_e, ax_g = fig.subplots(2, 1, sharex=True)
    for k in range(3):
        ax_e.plot(run.t, run.error[:, k] * 1e3, label=f"$e_{_XYZ[k]}$")
    ax_e.set_ylabel("error (mm)")
    ax_e.legend(fontsize=8, loc="upper right")
    ax_g.semilogy(run.t, np.maximum(run.position_error, _G_FLOOR), color="tab:purple")
    ax_g.set_ylabel(_g_label("position error g = ‖e‖ (m)", [run]))
    ax_g.set_xlabel("t (s)")
    fig.suptitle(title or f"{run.solver.upper()} on the {run.trajectory.kind}: tracking error")
    return fig


def finite_differences(t, x):
    """Velocity and acceleration of samples x(t) (n, k): central differences inside,
    one-sided at the ends (numpy.gradient, second order in the interior)."""
    v = np.gradient(x, t, axis=0)
    a = np.gradient(v, t, axis=0)
    return v, a


def tip_kinematics(run, title=None):
    """End-effector velocity and acceleration by finite differences of the tip positions,
    against the reference's."""
    t, _, tip = with_start(run)
    ref = run.trajectory(t)
    v, a = finite_differences(t, tip)
    v_ref, a_ref = finite_differences(t, ref)
    fig = Figure(figsize=(9, 7), layout="constrained")
    ax_v, ax_vn, ax_a = fig.subplots(3, 1, sharex=True)
    for k in range(3):
        ax_v.plot(t, v[:, k], label=f"$\\dot x_{{{_XYZ[k]}}}$")
    ax_v.set_ylabel("tip velocity (m/s)")
    ax_v.set_yscale("symlog", linthresh=0.1)
    ax_v.legend(fontsize=8, loc="upper right", ncol=3)
    ax_vn.plot(t, np.linalg.norm(v, axis=1), color="tab:red", label="end effector")
    ax_vn.plot(t, np.linalg.norm(v_ref, axis=1), color="black", linestyle="--",
               label="reference")
    ax_vn.set_ylabel("speed (m/s)")
    # Log scale: a first tick without joint velocity limits can move the tip far faster
    # than the path, and a linear axis would flatten the rest.
    ax_vn.set_yscale("log")
    ax_vn.legend(fontsize=8, loc="upper right")
    ax_a.plot(t, np.linalg.norm(a, axis=1), color="tab:red", label="end effector")
    ax_a.plot(t, np.linalg.norm(a_ref, axis=1), color="black", linestyle="--",
              label="reference")
    ax_a.set_ylabel("acceleration (m/s²)")
    ax_a.set_yscale("log")
    ax_a.set_xlabel("t (s)")
    ax_a.legend(fontsize=8, loc="upper right")
    fig.suptitle(title or f"{run.solver.upper()} on the {run.trajectory.kind}: tip velocity "
                 "and acceleration (finite differences)")
    return fig


def comparison(runs: Mapping[str, object] | Sequence[object], settle=2.0, title=None):
    """Several runs on one trajectory: position error g over time (log scale), the XY paths, and
    the mean settled error components per run."""
    if not isinstance(runs, Mapping):
        runs = {f"{r.solver} (seed {r.seed})": r for r in runs}
    fig = Figure(figsize=(11, 7.5), layout="constrained")
    grid = fig.add_gridspec(2, 2)
    ax_g = fig.add_subplot(grid[0, :])
    ax_xy = fig.add_subplot(grid[1, 0])
    ax_bar = fig.add_subplot(grid[1, 1])
    names = list(runs)
    first = runs[names[0]]
    t0, _, _ = with_start(first)
    ref = first.trajectory(t0)
    ax_xy.plot(ref[:, 0], ref[:, 1], color="black", linestyle="--", label="reference")
    width = 0.8 / len(names)
    for k, name in enumerate(names):
        run = runs[name]
        ax_g.semilogy(run.t, np.maximum(run.position_error, _G_FLOOR), label=name, linewidth=1)
        _, _, tip = with_start(run)
        ax_xy.plot(tip[:, 0], tip[:, 1], label=name, linewidth=1)
        m = run.metrics(settle)
        values = [m["settled_mean_ex"], m["settled_mean_ey"], m["settled_mean_ez"],
                  m["settled_mean_g"]]
        ax_bar.bar(np.arange(4) + (k - (len(names) - 1) / 2) * width, np.array(values) * 1e3,
                   width=width, label=name)
    ax_g.axvline(settle, color="gray", linestyle=":", linewidth=1)
    ax_g.set_xlabel("t (s)")
    ax_g.set_ylabel(_g_label("position error g (m)", runs.values()))
    ax_g.legend(fontsize=8)
    ax_xy.set_xlabel("x (m)")
    ax_xy.set_ylabel("y (m)")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.legend(fontsize=8)
    ax_bar.set_xticks(range(4), ["|e_x|", "|e_y|", "|e_z|", "g"])
    # Log scale for errors that differ by orders of magnitude; a run shorter than the
    # settling window has no settled ticks (all zeros) and stays linear.
    if any(bar.get_height() > 0 for bar in ax_bar.patches):
        ax_bar.set_yscale("log")
    ax_bar.set_ylabel(f"mean after {settle:g} s (mm)")
    ax_bar.legend(fontsize=8)
    fig.suptitle(title or f"Comparison on the {first.trajectory.kind}")
    return fig


#: The single-run figures of `save_run_figures`: file name suffix and function.
RUN_FIGURES = (
    ("motion", motion_3d),
    ("joints", joint_angles),
    ("cart", cart_states),
    ("tip", tip_vs_reference),
    ("error", tracking_error),
    ("velocity", tip_kinematics),
)


def run_figure_jobs(run, out_dir, prefix=None, dpi=100):
    """The figures of `save_run_figures` as jobs for `baornn._figures.render`."""
    from baornn._figures import Figure as Job

    prefix = prefix or f"{run.trajectory.kind}_{run.solver}"
    return [Job(make, (run,), {}, Path(out_dir) / f"{prefix}_{name}.png", dpi)
            for name, make in RUN_FIGURES]


def save_run_figures(run, out_dir, prefix=None, dpi=100, jobs=1, progress=False):
    """Saves every single-run figure of `run` as PNG into `out_dir`; returns the paths.
    `jobs` > 1 draws them in that many processes (the run must pickle: a `RunRecord` or a
    saved run, not a live `Run`); `progress` shows a bar (None: when stderr is a terminal)."""
    from baornn._figures import render

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return render(run_figure_jobs(run, out_dir, prefix, dpi), jobs=jobs, progress=progress)


_SOLVER_STYLE = {
    "baornn": ("tab:red", "o", "BAORNN"),
    "pso": ("tab:blue", "s", "PSO"),
    "dls": ("tab:green", "^", "DLS"),
}


def frontier(rows, goal_us=10.0, goal_g=1e-4, title=None):
    """Accuracy against compute, log-log, one panel per (preset, Ts): x = CPU time per tick
    (µs), y = settled mean g over the paths (m), one line per solver through its points that
    no cheaper point of the same solver beats (the others hollow), bars from the best to the
    worst path, and the goal region (≤ `goal_us` µs, ≤ `goal_g` m) shaded.

    `rows` are dicts with the keys of `baornn.frontier.summarise`: preset, ts, solver,
    budget, label, cpu_us_per_tick, settled_mean_g, best_path_settled_mean_g and
    worst_path_settled_mean_g.
    """
    groups = {}
    for r in rows:
        groups.setdefault((r["preset"], r["ts"]), []).append(r)
    if not groups:
        raise ValueError("rows: no points to plot")
    keys = sorted(groups, key=lambda k: (k[0] != "paper", -k[1]))
    presets = sorted({k[0] for k in keys}, key=lambda p: p != "paper")
    ts_values = sorted({k[1] for k in keys}, reverse=True)
    fig = Figure(figsize=(6.2 * len(ts_values), 5.2 * len(presets)), layout="constrained")
    axes = fig.subplots(len(presets), len(ts_values), squeeze=False, sharey=True)
    xs = [r["cpu_us_per_tick"] for r in rows]
    ys = [v for r in rows for v in (r["best_path_settled_mean_g"],
                                    r["worst_path_settled_mean_g"], r["settled_mean_g"])]
    xlim = (min(min(xs), goal_us) / 2, max(max(xs), goal_us) * 2)
    # Down to 1e-18 m: DLS converges to rounding error (~1e-16 m) within a few iterations.
    ylim = (max(min(min(ys), goal_g) / 3, 1e-18), max(max(ys), goal_g) * 3)
    for i, preset in enumerate(presets):
        for j, ts in enumerate(ts_values):
            ax = axes[i, j]
            group = groups.get((preset, ts), [])
            ax.fill_between([xlim[0], goal_us], ylim[0], goal_g, color="tab:green",
                            alpha=0.12, linewidth=0,
                            label=f"goal: ≤ {goal_us:g} µs, ≤ {goal_g:g} m")
            ax.axhline(goal_g, color="tab:green", linestyle=":", linewidth=1)
            ax.axvline(goal_us, color="tab:green", linestyle=":", linewidth=1)
            for solver, (color, marker, name) in _SOLVER_STYLE.items():
                pts = [r for r in group if r["solver"] == solver]
                if not pts:
                    continue
                pts.sort(key=lambda r: (r["cpu_us_per_tick"], r["settled_mean_g"]))
                front, best = [], math.inf
                for r in pts:
                    if r["settled_mean_g"] < best:
                        front.append(r)
                        best = r["settled_mean_g"]
                x = np.array([r["cpu_us_per_tick"] for r in pts])
                y = np.array([r["settled_mean_g"] for r in pts])
                lo = y - np.array([r["best_path_settled_mean_g"] for r in pts])
                hi = np.array([r["worst_path_settled_mean_g"] for r in pts]) - y
                ax.errorbar(x, y, yerr=[lo, hi], fmt="none", ecolor=color, alpha=0.35,
                            elinewidth=1)
                on = [r in front for r in pts]
                ax.plot([r["cpu_us_per_tick"] for r in front],
                        [r["settled_mean_g"] for r in front], color=color, marker=marker,
                        linewidth=1.5, markersize=6, label=name)
                off = [r for r, f in zip(pts, on) if not f]
                if off:
                    ax.plot([r["cpu_us_per_tick"] for r in off],
                            [r["settled_mean_g"] for r in off], linestyle="none",
                            marker=marker, markersize=6, markerfacecolor="none", color=color,
                            label=f"{name}, beaten by a cheaper {name} point")
                for r in pts:
                    # PSO's grid crowds: its labels slant upwards so that they do not overlap.
                    slant = 45 if solver == "pso" else 0
                    ax.annotate(r["budget"], (r["cpu_us_per_tick"], r["settled_mean_g"]),
                                textcoords="offset points", xytext=(3, 4), fontsize=6.5,
                                color=color, rotation=slant)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlim(*xlim)
            ax.set_ylim(*ylim)
            ax.grid(True, which="major", alpha=0.3)
            ax.set_xlabel("CPU time per tick (µs)")
            if j == 0:
                ax.set_ylabel("settled mean g, mean of the three paths (m)")
            ax.set_title(f"Ts = {ts:g} s, preset {preset!r}")
            ax.legend(fontsize=7, loc="best")
    fig.suptitle(title or "Accuracy against compute on the paper's paths (labels: BAORNN and "
                 "DLS iterations, PSO swarm×iterations; bars: best to worst path)",
                 fontsize=10)
    return fig
