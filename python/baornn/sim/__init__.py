"""Physics simulation of a `baornn.MobileManipulator` on MuJoCo (extra `baornn[sim]`):
`build` makes the model, `run` tracks a path in closed loop (the controller at its Ts on the
states measured in the simulation), and `python -m baornn simulate` writes figures and a
table. See docs/simulation.md.

    >>> import baornn, baornn.sim
    >>> robot = baornn.iiwa14()
    >>> run = baornn.sim.run(robot, baornn.paper_trajectories()["circle"], 1.0, solver="dls")
    >>> run.tip.shape
    (100, 3)
"""

try:
    import mujoco as _mujoco  # noqa: F401
except ImportError as e:  # pragma: no cover - exercised by a subprocess test
    from baornn._install import pip_hint

    raise ImportError(f"baornn.sim needs MuJoCo: {pip_hint('sim')}") from e

from .base import Chassis
from .capability import acceleration_limits
from .model import ARM_MODES, Servo, SimModel, build
from .plant import Plant, TickPhysics
from .result import SimRun
from .runner import run

__all__ = ["ARM_MODES", "Chassis", "acceleration_limits", "Plant", "Servo", "SimModel", "SimRun", "TickPhysics",
           "build", "run"]
