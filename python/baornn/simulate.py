"""`python -m baornn simulate`: one closed-loop run in the MuJoCo simulation (`baornn.sim`,
extra `baornn[sim]`), with its figures, a table (Markdown, CSV, JSON) and optionally a rerun
recording.

    python -m baornn simulate --solver dls --path circle --out out/sim
    python -m baornn simulate --solver baornn --path pillar --save out/sim/pillar.rrd
    python -m baornn simulate --solver dls --path circle --param joint_acceleration=10 \\
        --param wheel_acceleration=20
    python -m baornn simulate --urdf robot.urdf --tip tool_link --path circle

`--path` is one of the paper's paths (circle, rectangle, rhodonea) or a scenario of
`python -m baornn obstacles` (pillar, floor, table: its path and its obstacles);
`--obstacles` adds the obstacles of further scenarios. Obstacles go into the simulation and
to the controller (with the margin `--clearance`, default 5 cm).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np

import baornn
from baornn._cli import PATHS, add
from baornn._install import pip_hint

SCENARIOS = ("pillar", "floor", "table")

# (key of SimRun.metrics, heading, scale)
COLUMNS = [
    ("mean_g", "mean g (mm)", 1e3),
    ("settled_mean_g", "g after settle (mm)", 1e3),
    ("settled_max_g", "max g after settle (mm)", 1e3),
    ("max_tilt_deg", "max tilt (deg)", 1.0),
    ("max_wheel_lift", "max wheel lift (mm)", 1e3),
    ("max_slip", "max wheel slip (m/s)", 1.0),
    ("max_lateral_speed", "max lateral speed (m/s)", 1.0),
    ("torque_saturation", "torque at limit (% of steps)", 100.0),
    ("contact_steps", "obstacle contact steps", 1.0),
    ("stalled_after_settle", "stalled ticks after settle", 1.0),
    ("mean_solve_time", "solve time / tick (µs)", 1e6),
]


def _value(text: str):
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    if text in ("true", "false", "True", "False"):
        return text.lower() == "true"
    if text in ("none", "None"):
        return None
    return text


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m baornn simulate",
        description="Track a path in closed loop in the MuJoCo simulation (needs "
        f"{pip_hint('sim')}); write figures, a table and optionally a rerun recording.")
    add(p, "--solver")
    p.add_argument("--path", default="circle", choices=PATHS + SCENARIOS,
                   help="a paper path, or a scenario (its path and obstacles); default circle")
    p.add_argument("--obstacles", nargs="*", default=[], choices=SCENARIOS,
                   help="add the obstacles of these scenarios")
    p.add_argument("--clearance", type=float, default=0.05,
                   help="the controller's margin to obstacles, m (default 0.05)")
    add(p, "--urdf")
    add(p, "--tip")
    add(p, "--base")
    p.add_argument("--chain-capsules", type=float, metavar="R", default=None,
                   help="give the robot a capsule of radius R (m) along each segment of its "
                   "chain, for a URDF whose links carry meshes only (with obstacles)")
    add(p, "--duration", default=20.0, help="seconds to simulate (default: {default})")
    add(p, "--ts")
    p.add_argument("--physics-dt", type=float, default=0.001,
                   help="physics step, s (default 0.001)")
    add(p, "--seed")
    add(p, "--preset", default=None,
        help="constraint set (default: the solver's defaults; paper: the kinematic experiment)")
    add(p, "--iterations")
    p.add_argument("--arm-mode", default="velocity", choices=("velocity", "servo"),
                   help="joint velocity servos or position servos (default velocity)")
    p.add_argument("--feed-velocity", action="store_true",
                   help="pass the measured velocities to the controller (velocity=)")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="a solver keyword, e.g. joint_acceleration=10 (repeatable)")
    p.add_argument("--settle", type=float, default=2.0, help="settling window, s (default 2)")
    add(p, "--out", default=Path("out/sim"))
    add(p, "--no-figures")
    add(p, "--save", metavar="FILE.rrd",
        help=f"also write a rerun recording (needs {pip_hint('viz')})")
    return p


def markdown(rows) -> str:
    head = ["path", "solver", "arm mode"] + [h for _, h, _ in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["trajectory_name"], r["solver"], r["arm_mode"]]
        for key, _, scale in COLUMNS:
            v = r[key] * scale
            cells.append(str(int(v)) if isinstance(r[key], int) else f"{v:.3g}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write_table(rows, out: Path, stem: str, config: dict) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    md = out / f"{stem}.md"
    md.write_text(f"# Closed-loop simulation\n\nCommand: `{config['command']}`\n\n"
                  + markdown(rows) + "\n")
    js = out / f"{stem}.json"
    js.write_text(json.dumps({"config": config, "rows": rows}, indent=2, default=str) + "\n")
    cs = out / f"{stem}.csv"
    with cs.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return [md, js, cs]


def _drawable(shape):
    """A baornn shape as `baornn.viz` draws it (half-spaces are not drawn)."""
    if isinstance(shape, baornn.Capsule):
        return {"start": shape.a, "end": shape.b, "radius": shape.radius}
    if isinstance(shape, baornn.HalfSpace):
        return None
    return shape


def save_recording(run, path: Path, obstacles) -> Path:
    """The run as `baornn.viz` records it, plus the physics as plots under `plots/physics`."""
    from baornn import viz

    rr = viz._rerun()
    rec = viz.recording()
    path.parent.mkdir(parents=True, exist_ok=True)
    rec.save(path)
    viz.log_run(run, rec, obstacles=[d for d in map(_drawable, obstacles) if d is not None])
    index = [rr.TimeColumn("tick", sequence=np.arange(len(run))),
             rr.TimeColumn("time", duration=np.asarray(run.t))]
    series = {"tilt_deg": np.degrees(run.tilt), "wheel_lift_m": run.wheel_lift,
              "lateral_speed": run.lateral_speed,
              "torque_ratio_max": run.torque_ratio.max(axis=1)}
    if run.wheel_slip.size:
        series["slip/left"], series["slip/right"] = run.wheel_slip[:, 0], run.wheel_slip[:, 1]
        series["wheel_load/left"], series["wheel_load/right"] = run.wheel_load.T
    for name, values in series.items():
        rec.send_columns(f"plots/physics/{name}", indexes=index,
                         columns=rr.Scalars.columns(scalars=np.asarray(values, float)))
    rec.flush()
    rec.disconnect()
    return path


def main(argv=None) -> int:
    """Entry point of `python -m baornn simulate`; returns the exit status."""
    p = parser()
    args = p.parse_args(argv)
    try:
        from baornn import sim
        from baornn.sim import figures
    except ImportError as e:
        p.exit(2, f"{p.prog}: error: {e}\n")
    if (args.urdf is None) != (args.tip is None):
        p.error("--urdf and --tip go together")
    if not (math.isfinite(args.duration) and args.duration > 0):
        p.error(f"--duration: must be a positive number of seconds, got {args.duration}")
    if args.save is not None and args.save.suffix != ".rrd":
        p.error(f"--save: expected a file name ending in .rrd, got {str(args.save)!r}")
    params = {}
    for item in args.param:
        key, eq, value = item.partition("=")
        if not eq or not key:
            p.error(f"--param: expected KEY=VALUE, got {item!r}")
        params[key.replace("-", "_")] = _value(value)
    if args.urdf is not None:
        try:
            robot = baornn.MobileManipulator.from_urdf(args.urdf, args.tip, base=args.base)
        except (baornn.UrdfError, OSError, ValueError) as e:
            p.error(f"--urdf: {e}")
    else:
        robot = baornn.iiwa14()
    if args.chain_capsules is not None:
        try:
            robot = robot.with_chain_capsules(args.chain_capsules)
        except (ValueError, TypeError) as e:
            p.error(f"--chain-capsules: {e}")
    obstacles = []
    if args.path in SCENARIOS:
        from baornn.scenarios import scenarios

        scenario = scenarios()[args.path]
        trajectory, obstacles = scenario.trajectory, list(scenario.obstacles)
    else:
        trajectory = baornn.paper_trajectories()[args.path]
    if args.obstacles:
        from baornn.scenarios import scenarios

        for name in args.obstacles:
            obstacles += list(scenarios()[name].obstacles)
    try:
        run = sim.run(robot, trajectory, args.duration, solver=args.solver, ts=args.ts,
                      seed=args.seed, iterations=args.iterations, preset=args.preset,
                      arm_mode=args.arm_mode, physics_dt=args.physics_dt,
                      obstacles=obstacles or None, clearance=args.clearance if obstacles else None,
                      feed_velocity=args.feed_velocity, **params)
    except (ValueError, TypeError) as e:
        p.error(str(e))
    row = {"trajectory_name": args.path, **run.metrics(args.settle)}
    row["params"] = json.dumps({k: v for k, v in params.items()})
    config = {"command": "python -m baornn simulate " + " ".join(
        argv if argv is not None else sys.argv[1:]), "solver": args.solver, "path": args.path,
        "duration": args.duration, "ts": args.ts, "physics_dt": args.physics_dt,
        "seed": args.seed, "preset": args.preset, "arm_mode": args.arm_mode,
        "obstacles": [repr(o) for o in obstacles], "params": params,
        "robot": str(args.urdf) if args.urdf else "iiwa14 (built in), default cart",
        "contact_pairs": {f"{link} / obstacle {k}": n for (link, k), n in run.contact_pairs.items()},
        "error_message": run.error_message}
    stem = f"{args.path}_{args.solver}_sim"
    tables = write_table([row], args.out, stem, config)
    print(markdown([row]))
    if run.error_message:
        print(f"the run stopped early: {run.error_message}", file=sys.stderr)
    written = [] if args.no_figures else figures.save_figures(run, args.out, prefix=stem)
    if args.save is not None:
        try:
            save_recording(run, args.save, obstacles)
        except ImportError as e:
            p.exit(2, f"{p.prog}: error: {e}\n")
        written.append(args.save)
    print(f"wrote {', '.join(t.name for t in tables)} and {len(written)} more files to "
          f"{args.out}", file=sys.stderr)
    return 0
