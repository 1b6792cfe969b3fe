"""A run as a rerun recording: the robot, its footprint, the reference and the tip trail in
3D on a timeline at the tick times, and the error, position error, joint velocities and wheel
speeds as plots. Needs the optional extra: `pip install 'baornn[viz]'` (rerun-sdk).

    python -m baornn view circle --solver baornn --save out/circle.rrd   # then: rerun out/circle.rrd
    python -m baornn view circle --solver pso --spawn                    # opens the viewer
    python -m baornn view --run out/runs/circle_pso_seed0.npz --save pso.rrd   # a saved run
    python -m baornn view circle --urdf robot.urdf --tip tool0 --save mine.rrd  # your robot

From Python:

    import baornn, baornn.viz
    run = baornn.track(baornn.iiwa14(), baornn.paper_trajectories()["circle"])
    baornn.viz.save(run, "circle.rrd")

Entities (world frame, metres, z up): `world/robot/arm` (the arm as a line strip through
its joint frames), `world/robot/footprint` (the cart outline on the ground and a post up to
the arm base), `world/tip` and `world/tip/trail` (the tip and the path it drew so far),
`world/target` (x_r at the tick), `world/reference/trail` (the reference so far) and
`world/reference/path` (the whole reference, static), `world/target/frame` (the target
orientations of the run's trajectory, or those given), `world/obstacles/<i>` (the run's
obstacles, or those given: every baornn shape, a half-space as a square of its plane); plots under
`plots/`: `error/x|y|z` (m), `position_error` (g, m), `joint_velocity/<joint>` (rad/s or m/s,
finite differences of the states) and `wheel_speed/left|right` (rad/s). Timelines: `time`
(seconds, t = (k + 1)·ts) and `tick` (k), one point per tick.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from baornn.sweeps import require

#: Most points of a trail line at one tick: longer trails are thinned (every k-th tick and
#: the newest), so that a 20 s run at Ts = 1 ms stays a few megabytes.
TRAIL_POINTS = 300

COLOURS = {
    "arm": (255, 140, 0),
    "footprint": (90, 90, 90),
    "tip": (214, 39, 40),
    "reference": (31, 119, 180),
    "target": (31, 119, 180),
    "obstacle": (148, 103, 189, 160),
}


def _rerun():
    return require("viz", "rerun")


def recording(application_id: str = "baornn", recording_id: str | None = None):
    """A new rerun `RecordingStream` (not the global one, so that several can coexist)."""
    rr = _rerun()
    return rr.RecordingStream(application_id, recording_id=recording_id)


def joint_velocities(run) -> np.ndarray:
    """(n, m) joint velocities of a run: the change of each joint over each tick / ts."""
    states = np.vstack([run.initial_state, run.states])
    return np.diff(states[:, 3:], axis=0) / run.ts


def _trail(points: np.ndarray, k: int, step: int) -> np.ndarray:
    """The trail up to tick k, thinned to every `step`-th point plus the newest one."""
    kept = points[: k + 1 : step]
    if (k % step) != 0:
        kept = np.vstack([kept, points[k]])
    return kept


def _footprint(robot, state) -> np.ndarray:
    from baornn.plot import cart_footprint

    corners = cart_footprint(robot, state[:3])
    ring = np.vstack([corners, corners[:1]])
    return np.c_[ring, np.zeros(len(ring))]


#: Half the side of the square that draws a half-space's plane, m.
PLANE_HALF_SIZE = 5.0


def _quaternion_xyzw(rotation) -> list[float]:
    """The unit quaternion (x, y, z, w) of a rotation matrix; a reflection (det -1, which a
    `baornn.Box` accepts: the same solid) is first turned into the rotation that draws the
    same box by flipping its third axis."""
    r = np.asarray(rotation, float).reshape(3, 3).copy()
    if np.linalg.det(r) < 0:
        r[:, 2] = -r[:, 2]
    # Shepperd's method: the largest of the four squared components first.
    t = np.trace(r)
    if t > 0:
        w = np.sqrt(1.0 + t) / 2
        x, y, z = (r[2, 1] - r[1, 2]) / (4 * w), (r[0, 2] - r[2, 0]) / (4 * w), \
            (r[1, 0] - r[0, 1]) / (4 * w)
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        q = np.empty(4)
        q[i] = np.sqrt(max(1.0 + r[i, i] - r[j, j] - r[k, k], 0.0)) / 2
        q[j] = (r[j, i] + r[i, j]) / (4 * q[i])
        q[k] = (r[k, i] + r[i, k]) / (4 * q[i])
        q[3] = (r[k, j] - r[j, k]) / (4 * q[i])
        x, y, z, w = q
    q = np.array([x, y, z, w])
    return list(q / np.linalg.norm(q))


def _z_onto(axis):
    """The rotation (axis-angle) that turns +z onto `axis`."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.asarray(axis, float)
    cross = np.cross(z, axis)
    s = float(np.linalg.norm(cross))
    angle = float(np.arctan2(s, float(np.dot(z, axis))))
    return cross / s if s > 1e-12 else np.array([1.0, 0.0, 0.0]), angle


def _fields(obstacle):
    """An obstacle's fields as a dict: a baornn shape (`Sphere`, `Capsule`, `Box`,
    `Cylinder`, `HalfSpace`) by its kind and properties, a dict (such as `Run.params["obstacles"]`
    holds) as it is, any other object by the attributes it has."""
    import baornn

    kinds = {baornn.Sphere: ("sphere", ("center", "radius")),
             baornn.Capsule: ("capsule", ("a", "b", "radius")),
             baornn.Box: ("box", ("center", "half_extents", "rotation")),
             baornn.Cylinder: ("cylinder", ("a", "b", "radius")),
             baornn.HalfSpace: ("half_space", ("normal", "offset"))}
    for cls, (kind, names) in kinds.items():
        if isinstance(obstacle, cls):
            return {"kind": kind, **{n: getattr(obstacle, n) for n in names}}
    if isinstance(obstacle, Mapping):
        return dict(obstacle)
    names = ("kind", "center", "radius", "a", "b", "start", "end", "half_extents", "size",
             "rotation", "normal", "offset", "points")
    return {n: getattr(obstacle, n) for n in names if getattr(obstacle, n, None) is not None}


def _obstacle(rr, obstacle, index):
    """One obstacle as an archetype. Every baornn shape is drawn as what it is: `Sphere`
    (a ball), `Capsule` (from `a` to `b`), `Box` (rotated by its `rotation`), `Cylinder`
    (from `a` to `b`, flat caps) and `HalfSpace` (a 2·PLANE_HALF_SIZE square of its plane,
    centred at the point nearest the origin).
    Dicts and other objects are read by their fields: those of the baornn shapes (the dicts
    of `Run.params["obstacles"]` among them), `start` + `end` for a capsule's ends, `size`
    for a box's full extents, `points` (a point cloud); an object with `to_rerun()` draws
    itself."""
    if hasattr(obstacle, "to_rerun"):
        return obstacle.to_rerun()
    f = _fields(obstacle)
    colour = [COLOURS["obstacle"]]
    get = f.get
    a = get("a") if get("a") is not None else get("start")
    b = get("b") if get("b") is not None else get("end")
    radius, center = get("radius"), get("center")
    half = get("half_extents")
    if half is None and get("size") is not None:
        half = np.asarray(get("size"), float) / 2
    if get("kind") == "cylinder":
        a, b = np.asarray(a, float), np.asarray(b, float)
        axis, angle = _z_onto(b - a)
        # Cylinders3D is centred on its translation, along +z: rotate z onto the axis.
        return rr.Cylinders3D(lengths=[float(np.linalg.norm(b - a))], radii=[float(radius)],
                              centers=[(a + b) / 2],
                              rotation_axis_angles=[rr.RotationAxisAngle(axis=axis,
                                                                         radians=angle)],
                              colors=colour, fill_mode="solid")
    if a is not None and b is not None and radius is not None:
        a, b = np.asarray(a, float), np.asarray(b, float)
        axis, angle = _z_onto(b - a)
        # Capsules3D runs along +z from its translation: rotate z onto the axis.
        return rr.Capsules3D(lengths=[float(np.linalg.norm(b - a))], radii=[float(radius)],
                             translations=[a],
                             rotation_axis_angles=[rr.RotationAxisAngle(axis=axis,
                                                                        radians=angle)],
                             colors=colour)
    if center is not None and radius is not None:
        r = float(radius)
        return rr.Ellipsoids3D(centers=[center], half_sizes=[[r, r, r]], colors=colour,
                               fill_mode="solid")
    if center is not None and half is not None:
        rotation = get("rotation")
        quaternions = None if rotation is None else [
            rr.Quaternion(xyzw=_quaternion_xyzw(rotation))]
        return rr.Boxes3D(centers=[center], half_sizes=[half], quaternions=quaternions,
                          colors=colour, fill_mode="solid")
    if get("normal") is not None and get("offset") is not None:
        n = np.asarray(get("normal"), float)
        n = n / np.linalg.norm(n)
        axis, angle = _z_onto(n)
        # The free side is n·x >= offset: the square lies in the plane n·x = offset.
        return rr.Boxes3D(centers=[n * float(get("offset"))],
                          half_sizes=[[PLANE_HALF_SIZE, PLANE_HALF_SIZE, 0.0]],
                          rotation_axis_angles=[rr.RotationAxisAngle(axis=axis, radians=angle)],
                          colors=colour, fill_mode="solid")
    points = get("points")
    if points is not None:
        return rr.Points3D(np.asarray(points, float).reshape(-1, 3), colors=colour)
    raise ValueError(
        f"obstacles[{index}]: cannot draw {obstacle!r}: give a baornn shape, or fields "
        "center+radius, a+b+radius (or start+end+radius), center+half_extents (or size, "
        "optional rotation), normal+offset, points, or a to_rerun() method"
    )


def run_obstacles(run) -> list:
    """The obstacles to draw with `run`: a saved run's own list (`SavedRun.obstacles`, which
    may hold the obstacle a run tracked without it), else those it was made with
    (`Run.params["obstacles"]`), or none."""
    own = getattr(run, "obstacles", None)
    if own:
        return list(own)
    params = getattr(run, "params", None)
    if isinstance(params, Mapping):
        return list(params.get("obstacles") or ())
    return []


def run_target_frames(run):
    """(n, 3, 3) target orientations of the run's own trajectory at its tick times, or None
    when it has none."""
    trajectory = getattr(run, "trajectory", None)
    rotation = getattr(trajectory, "rotation", None)
    if len(run.t) == 0 or rotation is None or rotation(float(run.t[0])) is None:
        return None
    return np.array([rotation(float(t)) for t in run.t])


def _frames(target_frames, n) -> np.ndarray:
    frames = np.asarray(target_frames, dtype=float)
    if frames.shape[0] != n or frames.shape[1:] not in ((3, 3), (4, 4)):
        raise ValueError(
            f"target_frames: expected ({n}, 3, 3) rotations or ({n}, 4, 4) poses, got "
            f"{frames.shape}"
        )
    return frames[:, :3, :3]


def log_run(run, rec=None, *, obstacles: Sequence[Any] | None = None, target_frames=None,
            trail_points: int = TRAIL_POINTS, frame_size: float = 0.1) -> None:
    """Logs `run` (a `Run`, `RunRecord` or `SavedRun`) to the recording `rec` (default: a new one, which
    is then lost: pass your own, or use `save` / `spawn`). `obstacles`: things to draw,
    static (every baornn shape; see `_obstacle` for the rest); default: the run's own
    (`run_obstacles`), `[]` draws none. `target_frames`: (n, 3, 3) or (n, 4, 4)
    target orientations per tick, drawn as axes at the target; default: the run's
    trajectory's own orientations when it has them, `False` draws none."""
    rr = _rerun()
    rec = rec if rec is not None else recording()
    n = len(run)
    if n == 0:
        raise ValueError("run: has no ticks to show")
    if isinstance(trail_points, bool) or not isinstance(trail_points, int) or trail_points < 2:
        raise ValueError(f"trail_points: must be an int >= 2, got {trail_points!r}")
    if target_frames is None:
        frames = run_target_frames(run)
    elif target_frames is False:
        frames = None
    else:
        frames = _frames(target_frames, n)
    if obstacles is None:
        obstacles = run_obstacles(run)
    robot = run.robot
    t = np.asarray(run.t, dtype=float)
    states = np.asarray(run.states)
    tip = np.asarray(run.tip)
    ref = np.asarray(run.reference)
    ticks = np.arange(n)
    index = [rr.TimeColumn("tick", sequence=ticks), rr.TimeColumn("time", duration=t)]

    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    # The whole reference over the run's time span, drawn once.
    dense = run.trajectory(np.linspace(0.0, float(t[-1]), min(2000, 20 * n) + 1))
    rec.log("world/reference/path",
            rr.LineStrips3D([dense], colors=[COLOURS["reference"]], radii=[0.002]), static=True)
    for i, obstacle in enumerate(obstacles):
        rec.log(f"world/obstacles/{i}", _obstacle(rr, obstacle, i), static=True)

    def strips(entity, per_tick, colour, radius):
        rec.send_columns(
            entity, indexes=index,
            columns=rr.LineStrips3D.columns(strips=per_tick).partition([1] * n),
        )
        rec.log(entity, rr.LineStrips3D.from_fields(colors=[colour], radii=[radius]),
                static=True)

    step = max(1, -(-n // (trail_points - 1)))
    strips("world/robot/arm", [robot.frame_positions(s) for s in states], COLOURS["arm"], 0.02)
    strips("world/robot/footprint", [_footprint(robot, s) for s in states],
           COLOURS["footprint"], 0.01)
    strips("world/robot/post", [np.array([[s[0], s[1], 0.0], robot.arm_base(s)]) for s in states],
           COLOURS["footprint"], 0.01)
    strips("world/tip/trail", [_trail(tip, k, step) for k in ticks], COLOURS["tip"], 0.004)
    strips("world/reference/trail", [_trail(ref, k, step) for k in ticks],
           COLOURS["reference"], 0.003)
    rec.send_columns("world/tip", indexes=index, columns=rr.Points3D.columns(positions=tip))
    rec.log("world/tip", rr.Points3D.from_fields(colors=[COLOURS["tip"]], radii=[0.015]),
            static=True)
    rec.send_columns("world/target", indexes=index, columns=rr.Points3D.columns(positions=ref))
    rec.log("world/target", rr.Points3D.from_fields(colors=[COLOURS["target"]], radii=[0.015]),
            static=True)
    if frames is not None:
        axes = [[np.array([p, p + frame_size * r[:, j]]) for j in range(3)]
                for p, r in zip(ref, frames)]
        rec.send_columns(
            "world/target/frame", indexes=index,
            columns=rr.LineStrips3D.columns(strips=[s for a in axes for s in a]).partition(
                [3] * n),
        )
        rec.log("world/target/frame",
                rr.LineStrips3D.from_fields(colors=[(255, 0, 0), (0, 200, 0), (0, 0, 255)],
                                            radii=[0.004]), static=True)

    def series(entity, values, name):
        rec.send_columns(entity, indexes=index,
                         columns=rr.Scalars.columns(scalars=np.asarray(values, float)))
        rec.log(entity, rr.SeriesLines(names=[name]), static=True)

    err = np.asarray(run.error)
    for j, axis in enumerate("xyz"):
        series(f"plots/error/{axis}", err[:, j], f"e_{axis} (m)")
    series("plots/position_error", run.position_error, "g = ‖e‖ (m)")
    names = list(getattr(robot, "joint_names", [])) or [f"q{j + 1}" for j in range(robot.dof)]
    for j, (name, qd) in enumerate(zip(names, joint_velocities(run).T)):
        series(f"plots/joint_velocity/{name}", qd, f"{name} velocity")
    w = np.asarray(run.wheel_speeds)
    series("plots/wheel_speed/left", w[:, 0], "left wheel (rad/s)")
    series("plots/wheel_speed/right", w[:, 1], "right wheel (rad/s)")


def save(run, path, **options) -> Path:
    """Writes `run` to the .rrd file `path` (its folder is made); returns the path. Open it
    with `rerun PATH`. `options` go to `log_run`."""
    path = Path(path)
    rec = recording()
    path.parent.mkdir(parents=True, exist_ok=True)
    rec.save(path)
    log_run(run, rec, **options)
    rec.flush()
    rec.disconnect()
    return path


def spawn(run, **options):
    """Starts the rerun viewer (the `rerun` program installed with rerun-sdk) and streams
    `run` to it; returns the recording. `options` go to `log_run`."""
    rec = recording()
    rec.spawn()
    log_run(run, rec, **options)
    rec.flush()
    return rec


def parser():
    """The argument parser of `python -m baornn view`."""
    from baornn._cli import add, run_parser
    from baornn._install import pip_hint

    p = run_parser(
        "python -m baornn view",
        "Show a run in rerun, with its obstacles and target frames: one of the paper's paths "
        "tracked now (by the built-in iiwa14 or a URDF robot) or a saved run (--run). Save it "
        "as a .rrd recording (open it with `rerun FILE.rrd`) and/or stream it to a viewer. "
        f"Needs {pip_hint('viz')}.",
    )
    add(p, "--save", metavar="FILE.rrd", help="write the recording to this .rrd file")
    p.add_argument("--spawn", action="store_true",
                   help="start the rerun viewer and stream the run to it")
    return p


def main(argv=None) -> int:
    """Entry point of `python -m baornn view`; returns the exit status."""
    from baornn._cli import make_run, run_name

    parser_ = parser()
    args = parser_.parse_args(argv)
    if args.save is None and not args.spawn:
        parser_.error("give --save FILE.rrd, --spawn, or both")
    if args.save is not None and args.save.suffix != ".rrd":
        parser_.error(f"--save: expected a file name ending in .rrd, got {str(args.save)!r}")
    try:
        _rerun()
    except ImportError as e:
        parser_.exit(2, f"{parser_.prog}: error: {e}\n")
    if args.spawn and sys.platform.startswith("linux") and not (
            os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        # The viewer is a desktop window: without a display it exits at once and the stream
        # would wait 10 s for it before failing.
        parser_.error("--spawn: no display here (neither DISPLAY nor WAYLAND_DISPLAY is set); "
                      "write the recording with --save FILE.rrd and open it where there is "
                      "one (rerun FILE.rrd)")
    run = make_run(parser_, args)
    what = str(args.run) if args.run is not None else f"the {args.path}"
    if args.save is not None:
        save(run, args.save)
        print(f"wrote {args.save}: {len(run)} ticks of {run.solver} on {what} "
              f"(open it with: rerun {args.save})")
    if args.spawn:
        try:
            spawn(run)
        except RuntimeError as e:
            parser_.exit(1, f"{parser_.prog}: error: the rerun viewer did not take the run: "
                         f"{e}\n")
        print(f"streamed {len(run)} ticks of {run_name(run)} to the rerun viewer")
    return 0
