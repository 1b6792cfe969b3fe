"""Real-time tracking control of redundant mobile manipulators.

A serial arm (the KUKA iiwa14 built in, or any URDF chain) on a base (a differential-drive
cart, a fixed base, an omnidirectional base or a carriage on a rail) tracks a reference path of
its tip. Every control tick a solver picks the next state
Θ = [x, y, psi, q1..qm] minimising ‖x_ref − F(Θ)‖ under joint limits, wheel-speed limits
and the nonholonomic constraint. The solvers (BAORNN, the beetle antennae olfactory RNN, and
PSO as the reference) and the kinematics run in Rust (`baornn._baornn`); plotting
(`baornn.plot`), animations (`baornn.animate`), rerun recordings (`baornn.viz`, extra
`baornn[viz]`), sweeps on local cores or a Dask or Ray cluster (`baornn.sweep`) and the paper
reproduction (`python -m baornn reproduce`) are Python.

    >>> import baornn
    >>> robot = baornn.iiwa14()
    >>> robot.forward(robot.home()).round(3).tolist()
    [0.0, 0.0, 1.706]
    >>> run = baornn.track(robot, baornn.paper_trajectories()["circle"], duration=1.0)
    >>> run.states.shape
    (100, 10)
"""

import importlib.metadata as _metadata

from ._baornn import (
    CAPACITY,
    SOLVERS,
    STATE_TOLERANCE,
    SWARM_CAPACITY,
    BaseDetectionWarning,
    Box,
    Capsule,
    Controller,
    Cylinder,
    DiffDriveCart,
    FixedBase,
    MecanumWheels,
    HalfSpace,
    MobileManipulator,
    OmniBase,
    RailBase,
    Run,
    Sphere,
    StepResult,
    Trajectory,
    UrdfError,
    clearance,
    iiwa14,
    iiwa14_collision_shapes,
    paper_trajectories,
    track,
    track_many,
)
from .runfile import SavedRun, load_run, save_run
from .settings import Baornn, Dls, Pso
from .sweeps import RunRecord, sweep

# Rust's name of the box obstacle (`mm_kinematics::OrientedBox`); see docs/names.md.
OrientedBox = Box

try:
    __version__ = _metadata.version("baornn")
except _metadata.PackageNotFoundError:  # imported from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [
    "__version__",
    "CAPACITY",
    "SOLVERS",
    "STATE_TOLERANCE",
    "SWARM_CAPACITY",
    "BaseDetectionWarning",
    "Baornn",
    "Box",
    "Capsule",
    "Controller",
    "Cylinder",
    "DiffDriveCart",
    "Dls",
    "FixedBase",
    "MecanumWheels",
    "HalfSpace",
    "MobileManipulator",
    "OmniBase",
    "RailBase",
    "OrientedBox",
    "Pso",
    "Run",
    "Sphere",
    "RunRecord",
    "SavedRun",
    "StepResult",
    "Trajectory",
    "UrdfError",
    "clearance",
    "iiwa14",
    "iiwa14_collision_shapes",
    "load_run",
    "paper_trajectories",
    "save_run",
    "sweep",
    "track",
    "track_many",
]
