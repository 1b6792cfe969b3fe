"""The frontier's runs: one task measured (`measure`), all of them on an executor
(`run_points`)."""

from __future__ import annotations

import sys
import time

import baornn
from baornn import sweeps

from .planning import DEFAULTS, SETTLE, _check_settings, plan


def _log(message):
    print(message, file=sys.stderr, flush=True)


def measure(job):
    """Runs one `(task, duration)` with `baornn.track` and returns its record: the settled
    figures of `Run.metrics(2.0)`, the thread's CPU time and the wall time around the call.
    A module-level function of a `(Task, float)`, so that it runs on Dask or Ray workers."""
    task, duration = job
    robot = baornn.iiwa14()
    path = baornn.paper_trajectories()[task.trajectory]
    cpu0 = time.thread_time_ns()
    wall0 = time.perf_counter_ns()
    run = baornn.track(
        robot, path, duration=duration, solver=task.budget.solver, ts=task.ts,
        seed=task.seed, preset=task.preset, **dict(task.budget.kwargs),
    )
    cpu = time.thread_time_ns() - cpu0
    wall = time.perf_counter_ns() - wall0
    m = run.metrics(SETTLE)
    ticks = len(run)
    return {
        "preset": task.preset,
        "ts": task.ts,
        "solver": task.budget.solver,
        "budget": task.budget.budget,
        "trajectory": task.trajectory,
        "seed": task.seed,
        "ticks": ticks,
        "settled_ticks": m["settled_ticks"],
        "settled_mean_g": m["settled_mean_g"],
        "settled_max_g": m["settled_max_g"],
        "mean_g": m["mean_g"],
        "evaluations_per_tick": m["evaluations_per_tick"],
        "max_evaluations": m["max_evaluations"],
        "cpu_s": cpu * 1e-9,
        "cpu_us_per_tick": cpu * 1e-3 / ticks,
        "wall_s": wall * 1e-9,
        "wall_us_per_tick": wall * 1e-3 / ticks,
        "loop_wall_s": run.wall_time,
        "params": run.params,
    }


def run_points(points, ts_values=DEFAULTS["ts"], presets=DEFAULTS["presets"],
               seeds=DEFAULTS["seeds"], pso_seeds=DEFAULTS["pso_seeds"],
               duration=DEFAULTS["duration"], jobs=2, progress=_log, executor=None,
               bar=None):
    """Runs every task of `plan(...)` on `executor` (see `baornn.sweeps`; the default runs
    `jobs` threads here), the most expensive first, and returns the per-run records (see
    `measure`) in plan order. `bar`: a progress bar (None: when stderr is a terminal);
    without one, `progress` gets a line now and then (every run of 2 s or more, and at
    least every 10 s)."""
    ts_values, presets = _check_settings(ts_values, presets, seeds, pso_seeds, duration, jobs)
    tasks = plan(points, ts_values, presets, seeds, pso_seeds)

    def cost(task):
        return task.budget.estimated_evaluations() * round(duration / task.ts)

    weights = [cost(t) for t in tasks]
    lines = sweeps.Progress(weights, progress)
    quiet = sweeps.bar_shown(bar)

    def report(k, rec, done, total):
        t = tasks[k]
        text = (f"{t.budget.solver} {t.budget.budget} Ts={t.ts:g} {t.preset} {t.trajectory} "
                f"seed {t.seed}: {rec['cpu_us_per_tick']:.3g} µs/tick CPU, settled g "
                f"{rec['settled_mean_g']:.3g} m")
        if not quiet:
            lines(k, text, done, total, force=rec["wall_s"] >= 2.0)

    return sweeps.sweep(
        [(t, duration) for t in tasks], executor, fn=measure, jobs=jobs,
        cost=lambda job: cost(job[0]), progress=bar, on_result=report, desc="frontier",
    )
