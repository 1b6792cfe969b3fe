"""Many runs at once: `baornn.sweep(configs, executor=None)` on this machine's cores, a Dask
cluster or a Ray cluster, through the `concurrent.futures.Executor` interface.

    >>> import baornn
    >>> configs = [{"trajectory": "circle", "duration": 1.0, "seed": s} for s in range(3)]
    >>> rows = baornn.sweep(configs, progress=False)
    >>> [r["seed"] for r in rows], rows[0]["ticks"]
    ([0, 1, 2], 100)

A config is a dict of `baornn.track` keyword arguments (`duration`, `solver`, `ts`, `seed`,
`iterations`, `preset`, `state` and solver parameters such as `swarm_size`), with
`trajectory` (a `Trajectory` or the name of one of the paper's paths) and optionally `robot`
(a `MobileManipulator`, the built-in iiwa14 if absent). Each config runs as `fn(config)` on a
worker; the default `fn`, `summary`, returns the run's `metrics(2.0)`, its parameters and the
thread's CPU time. Your own `fn` may take any picklable config and return any picklable
result: call `run(config)` in it for the `Run`. For a cluster, `fn` must be importable on
the workers (a module-level function of an installed module, not one defined in `__main__`
or a notebook), and the workers need only `pip install baornn`.

Executors (`executor=`, or `--executor` on the command line):

- `None` or `"local"`: threads on this machine, `jobs` at a time (default: its cores).
  `track` releases the GIL, so threads run in parallel and nothing is pickled.
- `"dask://HOST:PORT"`: the Dask distributed scheduler at HOST:PORT
  (`pip install 'baornn[dask]'`), through `Client.get_executor()`.
- `"ray"` (a Ray cluster started on this machine for the sweep) or `"ray://HOST:PORT"` (a
  running cluster's Ray Client server; `pip install 'baornn[ray]'`). Ray's `ray.util` has no
  `concurrent.futures.Executor`, so `RayExecutor` here submits each call as a Ray task and
  hands back `ObjectRef.future()`, Ray's own bridge to `concurrent.futures`.
- any `concurrent.futures.Executor` you made yourself (it is used, not shut down).

Results come back in config order whatever order the workers finish in, and a run's result
depends only on its config (the solvers are seeded and the loop is deterministic), so a
sweep gives the same numbers on every executor; only the timings differ.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import math
import os
import socket
import sys
import time
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence
from urllib.parse import urlsplit

import baornn
from baornn._deprecated import run_objective

#: Seconds to wait for a scheduler to answer before giving up.
CONNECT_TIMEOUT = 5.0

EXTRAS = {"dask": "distributed", "ray": "ray", "viz": "rerun"}


def require(extra: str, module: str | None = None):
    """Imports the module behind an optional extra, or raises ImportError naming the extra
    to install (the command right for how baornn was installed: `baornn._install`)."""
    import importlib

    from baornn._install import pip_hint

    module = module or EXTRAS[extra]
    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise ImportError(
            f"this needs the optional dependency {module!r}, which is not installed: "
            f"{pip_hint(extra)}"
        ) from e


# --- one run --------------------------------------------------------------------------------


def _resolve(config: Mapping[str, Any]):
    if not isinstance(config, Mapping):
        raise TypeError(f"config: expected a dict of track arguments, got {type(config).__name__}")
    kwargs = dict(config)
    robot = kwargs.pop("robot", None)
    if robot is None:
        robot = baornn.iiwa14()
    elif not isinstance(robot, baornn.MobileManipulator):
        raise TypeError(f"robot: expected a MobileManipulator, got {type(robot).__name__}")
    trajectory = kwargs.pop("trajectory", None)
    if isinstance(trajectory, str):
        paths = baornn.paper_trajectories()
        if trajectory not in paths:
            raise ValueError(
                f"trajectory: expected a Trajectory or one of {sorted(paths)}, got {trajectory!r}"
            )
        trajectory = paths[trajectory]
    elif not isinstance(trajectory, baornn.Trajectory):
        raise TypeError(
            "trajectory: every config needs a Trajectory or a paper path name, got "
            f"{type(trajectory).__name__}"
        )
    return robot, trajectory, kwargs


def run(config: Mapping[str, Any]) -> baornn.Run:
    """The `Run` of one config (see the module docstring for its keys)."""
    robot, trajectory, kwargs = _resolve(config)
    return baornn.track(robot, trajectory, **kwargs)


def summary(config: Mapping[str, Any], settle: float = 2.0) -> dict:
    """The default worker function: runs `config` and returns `Run.metrics(settle)` with
    `ticks`, the solver `params`, and `cpu_time`, the worker thread's CPU seconds in `track`
    (`track` runs on the calling thread, so this is the run's own compute)."""
    cpu = time.thread_time()
    r = run(config)
    cpu = time.thread_time() - cpu
    out = dict(r.metrics(settle))
    out.update(ticks=len(r), params=r.params, cpu_time=cpu)
    return out


class RunRecord:
    """A picklable copy of a `Run`, for results that come back from a worker process: its
    arrays (`t`, `states`, `initial_state`, `tip`, `reference`, `error`, `position_error`,
    `task_value`, `wheel_speeds`, `evaluations`, and `clearance`, None without obstacles), `wall_time`,
    `solver`, `ts`, `seed`, `params` (the task keywords and obstacles too), `robot`,
    `trajectory`, and `metrics(settle)` for the settling times given when it was made. It
    stands in for a `Run` in `baornn.plot`, `baornn.viz` and `baornn.animate`."""

    ARRAYS = ("t", "states", "initial_state", "tip", "reference", "error", "position_error",
              "task_value", "wheel_speeds", "evaluations", "clearance")

    def __init__(self, run, settles: Sequence[float] = (2.0,)):
        for name in self.ARRAYS:
            setattr(self, name, getattr(run, name))
        self.wall_time = run.wall_time
        self.solver = run.solver
        self.ts = run.ts
        self.seed = run.seed
        self.params = run.params
        self.robot = run.robot
        self.trajectory = run.trajectory
        self._metrics = {float(s): dict(run.metrics(s)) for s in settles}

    def metrics(self, settle: float = 2.0) -> dict:
        """`Run.metrics(settle)` as computed on the worker."""
        try:
            return dict(self._metrics[float(settle)])
        except KeyError:
            raise ValueError(
                f"settle: this record holds the metrics for settle in {sorted(self._metrics)} "
                f"s, not {settle!r}"
            ) from None

    @property
    def objective(self):
        """Deprecated name of `position_error` (a `DeprecationWarning`)."""
        return run_objective(self)

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        return (f"RunRecord(solver={self.solver!r}, ticks={len(self)}, ts={self.ts}, "
                f"seed={self.seed})")


def record(config: Mapping[str, Any], settles: Sequence[float] = (2.0,)) -> RunRecord:
    """A worker function that sends the whole run back: `RunRecord(run(config), settles)`."""
    return RunRecord(run(config), settles)


def check(config: Mapping[str, Any]) -> None:
    """Raises ValueError/TypeError naming the argument if `config` would fail in `track`,
    here and now rather than on a worker: builds the controller it describes (cheap)."""
    robot, _, kwargs = _resolve(config)
    kwargs.pop("duration", None)
    baornn.Controller(robot, **kwargs)


# --- executors ------------------------------------------------------------------------------


class RayExecutor(cf.Executor):
    """A `concurrent.futures.Executor` on Ray: each `submit` is a Ray task (one CPU), its
    future is `ObjectRef.future()`. Ray must be initialised (`ray.init`) by the caller."""

    def __init__(self):
        self._ray = require("ray")
        self._remote: dict = {}
        self._shutdown = False

    def submit(self, fn, /, *args, **kwargs):
        if self._shutdown:
            raise RuntimeError("cannot schedule new futures after shutdown")
        remote = self._remote.get(fn)
        if remote is None:
            remote = self._remote[fn] = self._ray.remote(fn)
        return remote.remote(*args, **kwargs).future()

    def shutdown(self, wait=True, *, cancel_futures=False):
        self._shutdown = True


def _host_port(spec: str, scheme: str) -> tuple[str, int]:
    parts = urlsplit(spec)
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme != scheme or not parts.hostname or port is None or parts.path not in ("", "/"):
        raise ValueError(f"executor: expected {scheme}://HOST:PORT, got {spec!r}")
    return parts.hostname, port


def _reachable(host: str, port: int, what: str, timeout: float) -> None:
    """Fails fast, with the address in the message, when nothing listens at host:port (the
    clients' own retries take much longer to give up)."""
    try:
        with socket.create_connection((host, port), timeout=timeout):
            pass
    except OSError as e:
        raise ConnectionError(
            f"executor: cannot reach the {what} at {host}:{port} ({e.strerror or e}); "
            "is it running, and is the address right?"
        ) from None


def parse(spec) -> tuple[str, Any]:
    """Checks an executor spec without connecting: returns (kind, detail). Raises ValueError
    for anything but None, "local", "dask://HOST:PORT", "ray", "ray://HOST:PORT" or an
    Executor."""
    if spec is None or spec == "local":
        return "local", None
    if isinstance(spec, cf.Executor):
        return "given", spec
    if not isinstance(spec, str):
        raise TypeError(f"executor: expected a str or a concurrent.futures.Executor, got {spec!r}")
    if spec.startswith("dask://"):
        return "dask", _host_port(spec, "dask")
    if spec == "ray":
        return "ray", None
    if spec.startswith("ray://"):
        return "ray", _host_port(spec, "ray")
    raise ValueError(
        f"executor: unknown {spec!r}; expected local, dask://HOST:PORT, ray or ray://HOST:PORT"
    )


@contextlib.contextmanager
def executor(spec=None, jobs: int | None = None, timeout: float = CONNECT_TIMEOUT
             ) -> Iterator[cf.Executor]:
    """The executor `spec` names, as a context manager that closes what it opened. `jobs`
    is the number of threads of the local executor (default: this machine's cores). An
    unreachable scheduler raises ConnectionError within `timeout` seconds; a missing extra
    raises ImportError naming it."""
    kind, detail = parse(spec)
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ValueError(f"jobs: must be an int >= 1, got {jobs!r}")
    if kind == "given":
        yield detail
    elif kind == "local":
        with cf.ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
            yield pool
    elif kind == "dask":
        distributed = require("dask")
        host, port = detail
        _reachable(host, port, "Dask scheduler", timeout)
        try:
            client = distributed.Client(f"tcp://{host}:{port}", timeout=timeout)
        except (OSError, TimeoutError) as e:
            raise ConnectionError(
                f"executor: the Dask scheduler at {host}:{port} did not answer: {e}"
            ) from None
        try:
            # pure=False: every config is a task of its own, not deduplicated by its hash.
            yield client.get_executor(pure=False)
        finally:
            client.close()
    else:
        ray = require("ray")
        address = None
        if detail is not None:
            host, port = detail
            _reachable(host, port, "Ray Client server", timeout)
            address = f"ray://{host}:{port}"
        started = not ray.is_initialized()
        if started:
            ray.init(address=address, num_cpus=jobs if address is None else None,
                     include_dashboard=False, log_to_driver=False,
                     configure_logging=False)
        try:
            yield RayExecutor()
        finally:
            if started:
                ray.shutdown()


# --- progress -------------------------------------------------------------------------------


def bar_shown(progress: bool | None = None) -> bool:
    """Whether `sweep(progress=progress)` shows a bar: always for True (tqdm is a
    dependency), never for False, and for None only when stderr is a terminal, so that logs
    and CI output get no bar."""
    if progress is None:
        return sys.stderr.isatty()
    return bool(progress)


class _Bar:
    """A tqdm bar over the configs' costs showing done/total runs, or nothing."""

    def __init__(self, total_cost, runs, desc, progress):
        self._bar = None
        if runs == 0 or not bar_shown(progress):
            return
        from tqdm.auto import tqdm

        self._runs, self._desc = runs, desc
        # done/total in the description: tqdm's own counter counts the costs.
        self._bar = tqdm(total=total_cost, desc=f"{desc} 0/{runs}", file=sys.stderr,
                         bar_format="{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]")

    def update(self, cost, done):
        if self._bar is not None:
            self._bar.set_description_str(f"{self._desc} {done}/{self._runs}", refresh=False)
            self._bar.update(cost)

    def close(self):
        if self._bar is not None:
            self._bar.close()


def sweep(
    configs: Iterable[Any],
    executor=None,
    *,
    fn: Callable[[Any], Any] | None = None,
    jobs: int | None = None,
    cost: Callable[[Any], float] | None = None,
    progress: bool | None = None,
    on_result: Callable[[int, Any, int, int], None] | None = None,
    desc: str = "sweep",
) -> list:
    """Runs `fn(config)` for every config on `executor` and returns the results in config
    order (see the module docstring for configs and executors; `fn` defaults to `summary`).

    `cost(config)` estimates a config's work: the dearest go first (so the last to finish
    are short) and the progress estimate weighs by it. `progress`: a tqdm bar with done/total
    runs and the time left (None: only when stderr is a terminal). `on_result(index,
    result, done, total)` is called in this thread as each run finishes. With the default
    `fn`, every config is checked here first (`check`), so a bad one fails before anything
    runs. The first failure cancels what has not started and is raised."""
    configs = list(configs)
    if fn is None:
        fn = summary
        for c in configs:
            check(c)
    weights = [1.0] * len(configs) if cost is None else [float(cost(c)) for c in configs]
    if any(not math.isfinite(w) or w < 0 for w in weights):
        raise ValueError("cost: every estimate must be a finite number >= 0")
    order = sorted(range(len(configs)), key=lambda k: -weights[k])
    results: list = [None] * len(configs)
    bar = _Bar(sum(weights), len(configs), desc, progress)
    try:
        with _opened(executor, jobs) as pool:
            futures = {pool.submit(fn, configs[k]): k for k in order}
            try:
                for done, fut in enumerate(cf.as_completed(futures), 1):
                    k = futures[fut]
                    results[k] = fut.result()
                    bar.update(weights[k], done)
                    if on_result is not None:
                        on_result(k, results[k], done, len(configs))
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
    finally:
        bar.close()
    return results


@contextlib.contextmanager
def _opened(spec, jobs):
    # An executor that is already open is used as it is; a spec is opened for this sweep.
    if isinstance(spec, cf.Executor):
        yield spec
    else:
        with executor(spec, jobs) as pool:
            yield pool


class Progress:
    """Lines for a log when no bar is shown (stderr not a terminal): done/total, what just
    finished, the time so far and an estimate of the time left from the costs done."""

    def __init__(self, weights: Sequence[float], log: Callable[[str], None], every=10.0):
        self.total = float(sum(weights)) or 1.0
        self.weights = list(weights)
        self.done = 0.0
        self.log = log
        self.every = every
        self.start = self.last = time.perf_counter()

    def __call__(self, k: int, text: str, done: int, total: int, force=False) -> None:
        self.done += self.weights[k]
        now = time.perf_counter()
        if force or done == total or now - self.last >= self.every:
            self.last = now
            elapsed = now - self.start
            left = elapsed * (self.total - self.done) / max(self.done, 1e-12)
            self.log(f"[{done}/{total}] {text}; {elapsed:.0f} s elapsed, about "
                     f"{left:.0f} s left")


def add_executor_argument(parser) -> None:
    """`--executor` for a command line (argparse), as every subcommand has it."""
    from baornn._cli import add

    add(parser, "--executor")
