"""Real-time tracking control of redundant mobile manipulators.

A serial arm (the KUKA iiwa14 built in, or any URDF chain) on a differential-drive cart
tracks a reference path of its tip. Every control tick a solver picks the next state
Θ = [x, y, psi, q1..qm] minimising ‖x_ref − F(Θ)‖ under joint limits, wheel-speed limits
and the nonholonomic constraint. The solvers (BAORNN, the beetle antennae olfactory RNN, and
PSO as the reference) and the kinematics run in Rust (`baornn._baornn`); plotting
(`baornn.plot`) and the paper reproduction (`python -m baornn reproduce`) are Python.

    >>> import baornn
    >>> robot = baornn.iiwa14()
    >>> robot.forward(robot.home()).round(3).tolist()
    [0.0, 0.0, 1.706]
    >>> run = baornn.track(robot, baornn.paper_trajectories()["circle"], duration=1.0)
    >>> run.states.shape
    (100, 10)
"""

from ._baornn import (
    CAPACITY,
    SOLVERS,
    SWARM_CAPACITY,
    Controller,
    DiffDriveCart,
    MobileManipulator,
    Run,
    StepResult,
    Trajectory,
    UrdfError,
    iiwa14,
    paper_trajectories,
    track,
    track_many,
)

__all__ = [
    "CAPACITY",
    "SOLVERS",
    "SWARM_CAPACITY",
    "Controller",
    "DiffDriveCart",
    "MobileManipulator",
    "Run",
    "StepResult",
    "Trajectory",
    "UrdfError",
    "iiwa14",
    "paper_trajectories",
    "track",
    "track_many",
]
