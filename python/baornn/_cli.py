"""What `python -m baornn view` and `animate` share: the options that choose one run, and
making it."""

from __future__ import annotations

import argparse
import math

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
