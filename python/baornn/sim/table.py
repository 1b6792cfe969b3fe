"""The physics rows of `python -m baornn reproduce`: each solver at its default setting (with
its acceleration limits), without acceleration limits (`UNLIMITED`) and at the paper preset,
on the three paper paths, in closed loop in the simulation (the built-in iiwa14 on the
default 70 kg cart, velocity arm mode, physics 1 ms, Ts = 10 ms, seed 0)."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from .runner import run

PATHS = ("circle", "rectangle", "rhodonea")
from .._baornn import SOLVERS as _SOLVERS  # noqa: E402

SOLVERS = tuple(_SOLVERS)  # the one list, from the Rust module
SETTINGS = ("default", "unlimited", "paper")
# The "unlimited" setting: the defaults without their acceleration limits, the kinematic
# controller's commands.
UNLIMITED = {"joint_acceleration": float("inf"), "wheel_acceleration": float("inf")}

# (key of SimRun.metrics, heading, scale)
COLUMNS = [
    ("settled_mean_g", "g after settle (mm)", 1e3),
    ("settled_max_g", "max g after settle (mm)", 1e3),
    ("max_tilt_deg", "max tilt (deg)", 1.0),
    ("max_wheel_lift", "max wheel lift (mm)", 1e3),
    ("max_slip", "max wheel slip (m/s)", 1.0),
    ("torque_saturation", "torque at limit (% of steps)", 100.0),
    ("stalled_after_settle", "stalled ticks", 1.0),
    ("mean_solve_time", "solve time / tick (µs)", 1e6),
]


def physics_rows(duration: float, settle: float = 2.0, progress=None,
                 paths=PATHS) -> list[dict]:
    """One row per (path, solver, setting): `SimRun.metrics` of its run, seed 0."""
    import baornn

    robot = baornn.iiwa14()
    trajectories = baornn.paper_trajectories()
    rows = []
    for path in paths:
        for solver in SOLVERS:
            for setting in SETTINGS:
                preset = "paper" if setting == "paper" else None
                limits = UNLIMITED if setting == "unlimited" else {}
                r = run(robot, trajectories[path], duration, solver=solver, seed=0,
                        preset=preset, **limits)
                row = {"trajectory": path, "setting": setting, **r.metrics(settle)}
                rows.append(row)
                if progress is not None:
                    progress(f"physics {path} {solver} {setting}: settled "
                             f"{row['settled_mean_g'] * 1e3:.3g} mm, tilt "
                             f"{row['max_tilt_deg']:.3g} deg")
    return rows


def markdown(rows) -> str:
    head = ["trajectory", "solver", "setting", "tipped"] + [h for _, h, _ in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["trajectory"], r["solver"], r["setting"], "yes" if r["tipped"] else "no"]
        for key, _, scale in COLUMNS:
            v = r[key] * scale
            cells.append(str(int(v)) if isinstance(r[key], int) else f"{v:.3g}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def write(rows, out: Path, config: dict) -> list[Path]:
    """physics.md, physics.json and physics.csv in `out`."""
    out.mkdir(parents=True, exist_ok=True)
    md = out / "physics.md"
    md.write_text(
        "# Physics rows: the solvers in closed loop in MuJoCo\n\n"
        "Built-in iiwa14 on the default simulated cart (70 kg, `baornn.sim.Chassis()`), "
        f"velocity arm mode, physics {config['physics_dt']:g} s, Ts = {config['ts']:g} s, "
        f"{config['duration']:g} s per run, seed 0, settling window {config['settle']:g} s; "
        "each solver at its defaults (the iiwa14's joints at what their drives can give, "
        "`mm_kinematics::IIWA14_MAX_ACCELERATION`; wheels 20 rad/s²), "
        "\"unlimited\" (the defaults with both inf) and at preset \"paper\".\n"
        f"Command: `{config['command']}`\n\n" + markdown(rows) + "\n")
    js = out / "physics.json"
    js.write_text(json.dumps({"config": config, "rows": rows}, indent=2) + "\n")
    cs = out / "physics.csv"
    with cs.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return [md, js, cs]
