"""A run saved to a file and loaded back: `save_run(run, "circle.npz")`, `load_run(path)`.

    import baornn
    run = baornn.track(baornn.iiwa14(), baornn.paper_trajectories()["circle"], duration=2.0)
    baornn.save_run(run, "circle.npz")
    saved = baornn.load_run("circle.npz")      # draw it: baornn.plot, baornn.viz, baornn.animate
    # or: python -m baornn view --run circle.npz --save circle.rrd

The file is a NumPy .npz archive (no pickles: `numpy.load` reads it with
`allow_pickle=False`): one array per per-tick quantity of the run (`t`, `states`, `tip`,
`reference`, `error`, `position_error`, `task_value`, `wheel_speeds`, ... as `Run` has them,
stored exactly),
and `meta`, a JSON document with the solver, Ts, seed, wall time, the run's `params`, the
metrics at the settling times asked, the obstacles to draw, the reference trajectory and the
robot. The robot is both described for a reader (`robot`: the built-in iiwa14, or the URDF
file, tip link and base it came from when the caller says so) and stored exactly as it
pickles (`robot_state`: for a URDF robot its URDF text, so the file needs nothing else to be
drawn); the trajectory likewise. Loading rebuilds them only through baornn's own
constructors, never by importing a name the file gives.

`load_run` returns a `SavedRun`: the same attributes as the `Run` (or `sweeps.RunRecord`) it
was saved from, so `baornn.plot`, `baornn.viz` and `baornn.animate` draw the same figures
from it. It pickles, so it can go to a figure worker or a Dask/Ray worker.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from baornn._deprecated import run_objective

FORMAT = "baornn-run"
#: 2: the position error is stored as `position_error` (version 1 called it `objective`,
#: which `load_run` still reads), beside `task_value`.
VERSION = 2

#: The per-tick arrays a file may hold, in `Run`'s names; each is saved when the run has it.
ARRAYS = (
    "t", "states", "initial_state", "tip", "reference", "error", "position_error", "task_value",
    "wheel_speeds", "base_command", "rotation_error", "tip_rotation", "joint_velocities",
    "joint_acceleration", "wheel_acceleration", "base_acceleration", "evaluations",
    "clearance",
)


# --- the JSON encoding of baornn objects ----------------------------------------------------

def _callable_name(fn) -> str:
    """The name under which `_resolve` finds a baornn reconstructor."""
    from baornn import _baornn, _pickle

    if isinstance(fn, type) and getattr(_baornn, fn.__name__, None) is fn:
        return fn.__name__
    # A static method of a compiled class (pyo3 gives it no __self__): by its qualname.
    owner, _, method = getattr(fn, "__qualname__", "").partition(".")
    if isinstance(getattr(_baornn, owner, None), type) and method.startswith("_unpickle"):
        return f"{owner}.{method}"
    if fn is _pickle.rebuild_robot:
        return "_pickle.rebuild_robot"
    raise ValueError(f"cannot save {fn!r}: not one of baornn's own reconstructors")


def _resolve(name: str):
    """The reconstructor `_callable_name` named: a class of `baornn._baornn`, one of its
    static methods, or `baornn._pickle.rebuild_robot`; nothing else."""
    from baornn import _baornn, _pickle

    if name == "_pickle.rebuild_robot":
        return _pickle.rebuild_robot
    cls_name, _, method = name.partition(".")
    cls = getattr(_baornn, cls_name, None)
    if not isinstance(cls, type) or cls_name.startswith("_"):
        raise ValueError(f"meta: unknown object kind {name!r}")
    if not method:
        return cls
    if not method.startswith("_unpickle"):
        raise ValueError(f"meta: unknown object kind {name!r}")
    return getattr(cls, method)


def encode(obj: Any) -> Any:
    """`obj` as JSON values: arrays (exactly: floats as their shortest round-trip text),
    tuples, dicts and lists, and baornn objects through their pickling (`__reduce__`)."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, float)):
        return obj
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return {"__array__": {"dtype": obj.dtype.str, "shape": list(obj.shape),
                              "data": obj.ravel().tolist()}}
    if isinstance(obj, tuple):
        return {"__tuple__": [encode(v) for v in obj]}
    if isinstance(obj, list):
        return [encode(v) for v in obj]
    if isinstance(obj, dict):
        if not all(isinstance(k, str) for k in obj):
            raise ValueError(f"cannot save a dict with keys that are not str: {list(obj)!r}")
        return {k: encode(v) for k, v in obj.items()}
    try:
        fn, args = obj.__reduce__()[:2]
    except TypeError as e:
        raise ValueError(f"cannot save {obj!r}: {e}") from None
    return {"__object__": {"call": _callable_name(fn), "args": encode(tuple(args))}}


def decode(value: Any) -> Any:
    """The inverse of `encode`."""
    if isinstance(value, list):
        return [decode(v) for v in value]
    if not isinstance(value, dict):
        return value
    if set(value) == {"__array__"}:
        a = value["__array__"]
        return np.array(a["data"], dtype=np.dtype(a["dtype"])).reshape(a["shape"])
    if set(value) == {"__tuple__"}:
        return tuple(decode(v) for v in value["__tuple__"])
    if set(value) == {"__object__"}:
        o = value["__object__"]
        return _resolve(o["call"])(*decode(o["args"]))
    return {k: decode(v) for k, v in value.items()}


def obstacle_dict(o) -> dict:
    """An obstacle (`Sphere`, `Capsule`, `Box`, `Cylinder`, `HalfSpace` or already a dict) as
    the dict
    `Run.params["obstacles"]` holds, which `baornn.plot.as_obstacle` turns back."""
    import baornn

    if isinstance(o, dict):
        return dict(o)
    f = lambda v: np.asarray(v, dtype=float).tolist()  # noqa: E731
    if isinstance(o, baornn.Sphere):
        return {"kind": "sphere", "center": f(o.center), "radius": float(o.radius)}
    if isinstance(o, baornn.Capsule):
        return {"kind": "capsule", "a": f(o.a), "b": f(o.b), "radius": float(o.radius)}
    if isinstance(o, baornn.Box):
        return {"kind": "box", "center": f(o.center), "half_extents": f(o.half_extents),
                "rotation": f(o.rotation)}
    if isinstance(o, baornn.Cylinder):
        return {"kind": "cylinder", "a": f(o.a), "b": f(o.b), "radius": float(o.radius)}
    if isinstance(o, baornn.HalfSpace):
        return {"kind": "half_space", "normal": f(o.normal), "offset": float(o.offset)}
    raise ValueError(f"obstacles: cannot save {o!r}: expected a Sphere, Capsule, Box, "
                     "Cylinder, HalfSpace or its params dict")


# --- the saved run --------------------------------------------------------------------------

class SavedRun:
    """A run loaded from a file (`load_run`): the arrays it was saved with (see `ARRAYS`),
    `status`, `wall_time`, `solver`, `ts`, `seed`, `params`, `robot`, `trajectory`,
    `obstacles` (the ones to draw: given to `save_run`, else the run's own), `metadata` (what
    the caller added, e.g. the URDF file) and `metrics(settle)` for the settling times it
    was saved with. It stands in for a `Run` in `baornn.plot`, `baornn.viz` and
    `baornn.animate`."""

    def __init__(self, arrays: dict, meta: dict, robot=None):
        for name, value in arrays.items():
            setattr(self, name, value)
        if "clearance" not in arrays:
            self.clearance = None
        self.status = list(meta.get("status") or [])
        self.wall_time = float(meta["wall_time"])
        self.solver = meta["solver"]
        self.ts = float(meta["ts"])
        self.seed = meta["seed"]
        self.params = decode(meta["params"])
        self.trajectory = decode(meta["trajectory"])
        self.robot = decode(meta["robot_state"]) if robot is None else robot
        self.obstacles = [dict(o) for o in meta.get("obstacles") or []]
        self.metadata = dict(meta.get("metadata") or {})
        self.robot_description = dict(meta.get("robot") or {})
        self._metrics = {float(k): v for k, v in (meta.get("metrics") or {}).items()}

    def metrics(self, settle: float = 2.0) -> dict:
        """`Run.metrics(settle)` as it was when the run was saved."""
        try:
            return dict(self._metrics[float(settle)])
        except KeyError:
            raise ValueError(
                f"settle: this saved run holds the metrics for settle in "
                f"{sorted(self._metrics)} s, not {settle!r} (save it with settles=...)"
            ) from None

    @property
    def objective(self):
        """Deprecated name of `position_error` (a `DeprecationWarning`)."""
        return run_objective(self)

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        return (f"SavedRun(solver={self.solver!r}, ticks={len(self)}, ts={self.ts}, "
                f"seed={self.seed})")


def _robot_description(robot, metadata: dict) -> dict:
    payload = robot.__reduce__()[1][0]
    if payload[0] == "iiwa14":
        return {"builtin": "iiwa14"}
    _, (_, tip, base_link, base, _), *_ = payload
    described = {"urdf": metadata.get("urdf"), "tip": tip, "base_link": base_link,
                 "base": base if isinstance(base, str) else type(base).__name__}
    return {k: v for k, v in described.items() if v is not None}


def _metrics_of(run, settles) -> dict:
    stored = getattr(run, "_metrics", None)
    if isinstance(stored, dict):  # a RunRecord or SavedRun: the metrics it holds
        settles = [s for s in settles if float(s) in stored] or list(stored)
    return {repr(float(s)): dict(run.metrics(float(s))) for s in settles}


def save_run(run, path, *, obstacles: Sequence[Any] | None = None,
             settles: Sequence[float] = (2.0,), metadata: dict | None = None) -> Path:
    """Writes `run` (a `Run`, `RunRecord` or `SavedRun`) to the .npz file `path` (its
    folder is made; the file is written whole or not at all); returns the path.
    `obstacles`: the obstacles to draw with it (default: the run's own, `params`), e.g. the
    obstacle a run tracked without it passed through. `settles`: the settling times whose
    metrics are kept (a record keeps those it has). `metadata`: JSON values to keep beside
    it; a "urdf" entry names the robot's URDF file in the file's robot description."""
    path = Path(path)
    if path.suffix != ".npz":
        raise ValueError(f"path: expected a file name ending in .npz, got {str(path)!r}")
    metadata = dict(metadata or {})
    arrays = {}
    for name in ARRAYS:
        try:
            value = getattr(run, name)
        except (AttributeError, ValueError):
            continue
        if value is not None:
            arrays[name] = np.asarray(value)
    if obstacles is None:
        obstacles = getattr(run, "obstacles", None)
    if obstacles is None:
        obstacles = (run.params or {}).get("obstacles") or []
    meta = {
        "format": FORMAT,
        "version": VERSION,
        "solver": run.solver,
        "ts": float(run.ts),
        "seed": run.seed,
        "wall_time": float(run.wall_time),
        "status": list(getattr(run, "status", None) or []),
        "params": encode(run.params),
        "metrics": _metrics_of(run, settles),
        "obstacles": [obstacle_dict(o) for o in obstacles],
        "trajectory": encode(run.trajectory),
        "robot": _robot_description(run.robot, metadata),
        "robot_state": encode(run.robot),
        "metadata": metadata,
    }
    text = json.dumps(meta, allow_nan=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f".{path.stem}.partial.npz")
    try:
        with open(partial, "wb") as f:
            np.savez(f, meta=np.array(text), **arrays)
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)
    return path


def load_run(path, *, robot=None) -> SavedRun:
    """The run saved in `path` by `save_run`. `robot`: draw it with this robot instead of
    the saved one (it must have the same state size). Raises ValueError for a file that is
    not a saved run, OSError for one that cannot be read."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            files = set(data.files)
            text = str(data["meta"]) if "meta" in files else None
            arrays = {name: data[name] for name in ARRAYS if name in files}
            if "position_error" not in arrays and "objective" in files:
                arrays["position_error"] = data["objective"]  # a version 1 file
    except FileNotFoundError:
        raise
    except (ValueError, OSError, AttributeError):
        # Not an .npz archive at all (np.load then tries, and refuses, a pickle), or not
        # one of arrays.
        raise ValueError(f"{str(path)!r} is not a saved baornn run (not a .npz archive of "
                         "arrays)") from None
    if text is None:
        raise ValueError(f"{str(path)!r} is not a saved baornn run (no meta)")
    try:
        meta = json.loads(text)
    except ValueError as e:
        raise ValueError(f"{str(path)!r} is not a saved baornn run: meta: {e}") from None
    if meta.get("format") != FORMAT:
        raise ValueError(f"{str(path)!r} is not a saved baornn run (format "
                         f"{meta.get('format')!r})")
    if meta.get("version", 0) > VERSION:
        raise ValueError(f"{str(path)!r} is a saved run of format version {meta['version']}; "
                         f"this baornn reads up to {VERSION}: upgrade baornn")
    missing = [n for n in ("t", "states", "initial_state", "tip", "reference") if n not in arrays]
    if missing:
        raise ValueError(f"{str(path)!r}: the saved run has no {', '.join(missing)}")
    if robot is not None:
        width = arrays["states"].shape[1]
        if robot.state_size != width:
            raise ValueError(f"robot: has states of {robot.state_size} values, the saved run "
                             f"{width}: not the robot it was tracked with")
    return SavedRun(arrays, meta, robot)
