"""What the command-line tools share: the options that choose one run and making it
(`view`, `animate`), and the options that size a sweep of runs and reading them
(`reproduce`, `frontier`, `obstacles`)."""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

import baornn

PATHS = ("circle", "rectangle", "rhodonea")


def run_parser(prog: str, description: str) -> argparse.ArgumentParser:
    """A parser with the options of one run: the paper path, solver, duration, Ts, seed,
    preset and iterations per tick."""
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument("path", choices=PATHS, help="the paper's reference path to track")
    parser.add_argument("--solver", default="baornn", choices=baornn.SOLVERS,
                        help="the controller (default: baornn)")
    parser.add_argument("--duration", type=float, default=20.0,
                        help="seconds to track (default: 20)")
    parser.add_argument("--ts", type=float, default=0.01,
                        help="tick period, s (default: 0.01)")
    parser.add_argument("--seed", type=int, default=0, help="solver seed (default: 0)")
    parser.add_argument("--preset", default="paper", choices=("paper", "default"),
                        help="constraint set (default: paper, as in Table 1)")
    parser.add_argument("--iterations", type=int, default=None,
                        help="iterations per tick (default: the solver's)")
    return parser


def make_run(parser: argparse.ArgumentParser, args: argparse.Namespace):
    """The run the options describe; a bad value is a usage error naming its option."""
    if not (math.isfinite(args.duration) and args.duration > 0):
        parser.error(f"--duration: must be a positive number of seconds, got {args.duration}")
    try:
        return baornn.track(
            baornn.iiwa14(), baornn.paper_trajectories()[args.path], duration=args.duration,
            solver=args.solver, ts=args.ts, seed=args.seed, preset=args.preset,
            iterations=args.iterations,
        )
    except (ValueError, TypeError) as e:
        name, _, rest = str(e).partition(": ")
        parser.error(f"--{name}: {rest}" if rest else str(e))


def add_sweep_arguments(parser: argparse.ArgumentParser, out: str, defaults: dict,
                        quick: dict, quick_help: str, per: str = "path") -> None:
    """The options that size a sweep: --out, --quick, --seeds, --pso-seeds, --duration and
    --jobs, their defaults from `defaults` (and `quick` under --quick); seeds count `per`
    path (or scenario)."""
    parser.add_argument("--out", type=Path, default=Path(out),
                        help=f"output folder (default: ./{out})")
    parser.add_argument("--quick", action="store_true", help=quick_help)
    parser.add_argument("--seeds", type=int, default=None,
                        help=f"BAORNN seeds per {per} (default {defaults['seeds']}, --quick "
                        f"{quick['seeds']}); DLS runs once, it is deterministic")
    parser.add_argument("--pso-seeds", type=int, default=None,
                        help=f"PSO seeds per {per} (default {defaults['pso_seeds']}, --quick "
                        f"{quick['pso_seeds']})")
    parser.add_argument("--duration", type=float, default=None,
                        help=f"seconds per run (default {defaults['duration']:g}, --quick "
                        f"{quick['duration']:g})")
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                        help="runs at a time (default: min(2, cores))")


def sweep_size(args: argparse.Namespace, defaults: dict, quick: dict) -> tuple[int, int, float]:
    """(seeds, pso_seeds, duration) from the options, each defaulting to the chosen set's."""
    base = quick if args.quick else defaults
    seeds = base["seeds"] if args.seeds is None else args.seeds
    pso_seeds = base["pso_seeds"] if args.pso_seeds is None else args.pso_seeds
    duration = base["duration"] if args.duration is None else args.duration
    return seeds, pso_seeds, duration


def checked_sweep_size(parser: argparse.ArgumentParser, args: argparse.Namespace,
                       defaults: dict, quick: dict, settle: float) -> tuple[int, int, float]:
    """[`sweep_size`], with a usage error naming the option for fewer than one seed, a run
    no longer than the `settle` window or fewer than one job."""
    seeds, pso_seeds, duration = sweep_size(args, defaults, quick)
    if seeds < 1 or pso_seeds < 1:
        parser.error("--seeds and --pso-seeds must be at least 1")
    if not (math.isfinite(duration) and duration > settle):
        parser.error(f"--duration must be a number of seconds above the {settle:g} s "
                     "settling window")
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")
    return seeds, pso_seeds, duration
