"""Solver settings as objects: ``solver=baornn.Dls(iterations=2)``.

Each class names one solver of ``baornn.SOLVERS`` and carries its parameters as typed fields;
``Controller``, ``track``, ``track_many`` and ``baornn.sim.run`` take one wherever they take
``solver=``, and it runs bit for bit like the solver's name with the same keywords::

    >>> import baornn
    >>> robot = baornn.iiwa14()
    >>> path = baornn.paper_trajectories()["circle"]
    >>> a = baornn.track(robot, path, duration=0.05, solver=baornn.Dls(iterations=2))
    >>> b = baornn.track(robot, path, duration=0.05, solver="dls", iterations=2)
    >>> bool((a.states == b.states).all())
    True

A field left at None takes the core's default (``Controller.params`` shows the values a
controller uses). The objects only carry values: the Rust core checks them when the
controller is built, and its error names the field and its valid range::

    >>> baornn.Controller(robot, solver=baornn.Baornn(iterations=0))
    Traceback (most recent call last):
    ...
    ValueError: iterations: parameter `iterations` is out of range: must be an int >= 1

The task, obstacle and limit keywords (``task=``, ``obstacles=``, ``joint_acceleration=``,
``joint_jerk=``, ``max_duration=``, ...) stay keywords of the call, since they belong to the problem rather
than to one solver. A field given both in the object and as a keyword is an error.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, Union

__all__ = ["Baornn", "Dls", "Pso", "SolverSettings"]


class _Settings:
    """What every settings class shares: the solver's name and the fields set."""

    _baornn_solver: ClassVar[str]

    def _baornn_params(self) -> dict[str, Any]:
        """The fields that are set (not None), as the keywords of ``Controller``."""
        return {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)  # type: ignore[arg-type]
            if getattr(self, f.name) is not None
        }


@dataclass(frozen=True)
class Baornn(_Settings):
    """BAORNN, the paper's method (``solver="baornn"``).

    Attributes:
        iterations: Iterations per tick (int >= 1; default 1, the paper's).
        kappa: κ, the antennae-length scale (finite, > 0; default 10, the paper's).
        c2: c2, the step-size gain (finite, > 0; default 2, the paper's).
        step_rule: ``"sqrt"`` (λ = c1·√g, the paper's) or ``"linear"``.
        iteration_scaling: How later iterations shrink the step: ``"inverse_sqrt"``,
            ``"inverse"`` or ``"none"``.
        max_evaluations: Objective evaluations per tick at most (int >= 1; default no cap).
    """

    _baornn_solver: ClassVar[str] = "baornn"

    iterations: int | None = None
    kappa: float | None = None
    c2: float | None = None
    step_rule: Literal["sqrt", "linear"] | None = None
    iteration_scaling: Literal["inverse_sqrt", "inverse", "none"] | None = None
    max_evaluations: int | None = None


@dataclass(frozen=True)
class Pso(_Settings):
    """Particle swarm optimisation, the paper's reference (``solver="pso"``), MATLAB's
    ``particleswarm`` rules.

    Attributes:
        swarm_size: Particles (int >= 2, at most ``baornn.SWARM_CAPACITY``; default
            min(100, 10·(m + 3)), MATLAB's).
        max_iterations: Iteration cap per tick (int >= 1; default 200·(m + 3), MATLAB's).
        inertia_min: Lower end of the adaptive inertia range (finite, >= 0).
        inertia_max: Upper end of the inertia range (finite, >= inertia_min).
        self_weight: Weight of each particle's best (finite, >= 0).
        social_weight: Weight of the neighbourhood's best (finite, >= 0).
        min_neighbors_fraction: Smallest neighbourhood as a fraction of the swarm, in (0, 1].
        stall_iterations: Stall window of the stopping rule (int in [1, 63]).
        function_tolerance: Relative change under which an iteration stalls (finite, >= 0).
    """

    _baornn_solver: ClassVar[str] = "pso"

    swarm_size: int | None = None
    max_iterations: int | None = None
    inertia_min: float | None = None
    inertia_max: float | None = None
    self_weight: float | None = None
    social_weight: float | None = None
    min_neighbors_fraction: float | None = None
    stall_iterations: int | None = None
    function_tolerance: float | None = None


@dataclass(frozen=True)
class Dls(_Settings):
    """Damped least squares, a Jacobian baseline that draws no random numbers
    (``solver="dls"``).

    Attributes:
        iterations: Iterations per tick (int >= 1; default 1).
        damping: Damping λ of the least-squares step (finite, >= 0).
        min_damping: Smallest damping near singularities (finite, > 0).
        singular_threshold: Smallest singular value below which the damping grows (> 0).
        max_error_step: Largest position error one step corrects, metres (> 0).
        max_rotation_step: Largest rotation error one step corrects, radians (> 0).
        influence_distance: Distance at which the velocity damper starts to act near an
            obstacle, metres (finite, >= 0; 0 turns it off).
        damper_gain: The velocity damper's gain, m/s (> 0).
    """

    _baornn_solver: ClassVar[str] = "dls"

    iterations: int | None = None
    damping: float | None = None
    min_damping: float | None = None
    singular_threshold: float | None = None
    max_error_step: float | None = None
    max_rotation_step: float | None = None
    influence_distance: float | None = None
    damper_gain: float | None = None


SolverSettings = Union[Baornn, Pso, Dls]
"""Any solver settings object (what ``solver=`` takes besides a name)."""
