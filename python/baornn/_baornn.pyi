"""Type stubs of the compiled module `baornn._baornn` (written by hand; keep in step with
crates/baornn-py/src)."""

from __future__ import annotations

import os
from typing import Literal, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
ArrayLike = Union[npt.ArrayLike, Sequence[float]]

CAPACITY: int
"""Most movable joints a robot may have (16)."""
SWARM_CAPACITY: int
"""Most PSO particles (128)."""
SOLVERS: list[str]
"""The names `solver=` accepts: "baornn", "pso", "dls"."""

class UrdfError(ValueError):
    """A robot description (URDF) that cannot be read: the message names the file, joint or
    element."""

class DiffDriveCart:
    """A differential-drive cart (eq. 7 of the paper): wheel radius `r` (m), half wheel
    separation `R` (m), arm mount height `L` (m), offset `d` of the reference point ahead of
    the axle (m), wheel-speed limit `phi_max` (rad/s), arm base offset `mount` (m, cart frame)
    and yaw `mount_yaw` (rad)."""

    def __init__(
        self,
        r: float = 0.1,
        R: float = 0.25,
        L: float = 0.4,
        d: float = 0.0,
        phi_max: float = 10.0,
        mount: tuple[float, float, float] = (0.0, 0.0, 0.0),
        mount_yaw: float = 0.0,
    ) -> None: ...
    @property
    def r(self) -> float: ...
    @property
    def R(self) -> float: ...
    @property
    def L(self) -> float: ...
    @property
    def d(self) -> float: ...
    @property
    def phi_max(self) -> float: ...
    @property
    def mount(self) -> tuple[float, float, float]: ...
    @property
    def mount_yaw(self) -> float: ...
    @property
    def max_speed(self) -> float:
        """Top forward speed r·phi_max, m/s."""
    def wheel_speeds_between(
        self, start: ArrayLike, end: ArrayLike, dt: float
    ) -> tuple[float, float]:
        """Wheel speeds (left, right), rad/s, carrying pose (x, y, psi) `start` to `end` in
        `dt` s."""
    def step_residual(self, start: ArrayLike, end: ArrayLike) -> float:
        """Side-slip of a step, m: zero when the wheels can drive it (discrete eq. 8)."""
    def nonholonomic_residual(self, psi: float, velocity: ArrayLike) -> float:
        """h = ẋ sin ψ − ẏ cos ψ + d ψ̇ (eq. 8)."""
    def velocity(self, psi: float, wheels: tuple[float, float]) -> tuple[float, float, float]:
        """(ẋ, ẏ, ψ̇) of the reference point for wheel speeds (left, right) (eq. 7)."""
    def integrate(
        self, pose: ArrayLike, wheels: tuple[float, float], dt: float
    ) -> tuple[float, float, float]:
        """Pose after `dt` s with the wheel speeds held (exact arc)."""

class MobileManipulator:
    """A serial arm on a differential-drive cart; state Θ = [x, y, psi, q1..qm]."""

    @staticmethod
    def from_urdf(
        path_or_xml: Union[str, os.PathLike[str]],
        base_link: str,
        tip_link: str,
        cart: DiffDriveCart | None = None,
    ) -> MobileManipulator:
        """The chain `base_link` → `tip_link` of a URDF file or XML text, on `cart`.
        Raises UrdfError."""
    @property
    def dof(self) -> int: ...
    @property
    def state_size(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def joint_kinds(self) -> list[str]: ...
    @property
    def lower(self) -> FloatArray: ...
    @property
    def upper(self) -> FloatArray: ...
    @property
    def max_velocity(self) -> FloatArray: ...
    @property
    def cart(self) -> DiffDriveCart: ...
    def forward(self, state: ArrayLike) -> FloatArray:
        """World tip position (3,) of a state (m + 3,)."""
    def jacobian(self, state: ArrayLike) -> FloatArray:
        """6 × (2 + m) world Jacobian: rows linear then angular; wheel columns, then joints."""
    def forward_pose(self, state: ArrayLike) -> FloatArray:
        """World tip pose, 4×4."""
    def arm_forward(self, q: ArrayLike) -> FloatArray:
        """Tip position (3,) in the arm's base frame for joints q (m,)."""
    def arm_pose(self, q: ArrayLike) -> FloatArray:
        """Tip pose in the arm's base frame, 4×4."""
    def frame_positions(self, state: ArrayLike) -> FloatArray:
        """World positions (m + 2, 3) of the arm base, each joint frame and the tip."""
    def arm_base(self, state: ArrayLike) -> FloatArray:
        """World position (3,) of the arm base."""
    def home(self) -> FloatArray:
        """The initial state (m + 3,)."""
    def within_limits(self, state: ArrayLike, tol: float = 1e-12) -> bool: ...
    def _timed_forward(self, state: ArrayLike, n: int) -> float: ...

def iiwa14(cart: DiffDriveCart | None = None) -> MobileManipulator:
    """The KUKA LBR iiwa 14 R820 on `cart` (default cart if None)."""

class Trajectory:
    """A reference path x_r(t), world frame, metres."""

    @staticmethod
    def circle(
        center: ArrayLike,
        radius: float,
        period: float,
        a: ArrayLike | None = None,
        b: ArrayLike | None = None,
    ) -> Trajectory: ...
    @staticmethod
    def rectangle(
        corners: ArrayLike, times: ArrayLike, period: float | None = None
    ) -> Trajectory: ...
    @staticmethod
    def rhodonea(
        center: ArrayLike,
        sigma: float,
        period: float | None = None,
        k: float = 2.0,
        a: ArrayLike | None = None,
        b: ArrayLike | None = None,
    ) -> Trajectory: ...
    @staticmethod
    def from_samples(
        t: ArrayLike, xyz: ArrayLike, rotations: ArrayLike | None = None
    ) -> Trajectory:
        """Samples (n,), (n, 3) and optional rotations (n, 3, 3), slerped."""
    def with_rotation(self, rotation: ArrayLike) -> Trajectory:
        """This path with a constant target orientation (3, 3)."""
    def rotation(self, t: float) -> FloatArray | None:
        """The target orientation (3, 3) at t, or None."""
    @overload
    def __call__(self, t: float) -> FloatArray: ...
    @overload
    def __call__(self, t: ArrayLike) -> FloatArray: ...
    @property
    def kind(self) -> Literal["circle", "rectangle", "rhodonea", "samples"]: ...
    @property
    def period(self) -> float | None: ...
    @property
    def params(self) -> dict[str, object]: ...

def paper_trajectories() -> dict[str, Trajectory]:
    """{"circle", "rectangle", "rhodonea"}: the paper experiment's paths."""

class StepResult:
    """The outcome of one Controller.step."""

    @property
    def state(self) -> FloatArray: ...
    @property
    def tip(self) -> FloatArray: ...
    @property
    def objective(self) -> float: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def iterations(self) -> int: ...
    @property
    def wheel_speeds(self) -> FloatArray: ...
    @property
    def joint_velocities(self) -> FloatArray: ...
    @property
    def status(
        self,
    ) -> Literal["converged", "improved", "no_progress", "evaluation_budget", "time_budget"]: ...
    @property
    def active_limits(self) -> list[Literal["joint_position", "joint_velocity", "wheel_saturation"]]: ...

class Controller:
    """A tracking controller (see the class docstring at run time for every parameter)."""

    def __init__(
        self,
        robot: MobileManipulator,
        solver: str = "baornn",
        ts: float = 0.01,
        seed: int | None = None,
        iterations: int | None = None,
        preset: str | None = None,
        state: ArrayLike | None = None,
        **params: object,
    ) -> None: ...
    def step(
        self,
        target: ArrayLike,
        rotation: ArrayLike | None = None,
        state: ArrayLike | None = None,
    ) -> StepResult:
        """One tick; state= is the measured state (the random stream continues)."""
    def reset(self, state: ArrayLike | None = None, seed: int | None = None) -> None:
        """Back to the initial state; reseeds with no arguments or when seed is given."""
    @property
    def state(self) -> FloatArray: ...
    @property
    def tip(self) -> FloatArray: ...
    @property
    def ticks(self) -> int: ...
    @property
    def robot(self) -> MobileManipulator: ...
    @property
    def solver(self) -> str: ...
    @property
    def ts(self) -> float: ...
    @property
    def seed(self) -> int: ...
    @property
    def params(self) -> dict[str, object]: ...
    def _timed_steps(self, target: ArrayLike, n: int) -> float: ...

class Run:
    """A whole tracking run (tick k at t = (k + 1)·ts)."""

    @property
    def t(self) -> FloatArray: ...
    @property
    def states(self) -> FloatArray: ...
    @property
    def initial_state(self) -> FloatArray: ...
    @property
    def tip(self) -> FloatArray: ...
    @property
    def reference(self) -> FloatArray: ...
    @property
    def error(self) -> FloatArray: ...
    @property
    def objective(self) -> FloatArray: ...
    @property
    def wheel_speeds(self) -> FloatArray: ...
    @property
    def rotation_error(self) -> FloatArray: ...
    @property
    def tip_rotation(self) -> FloatArray: ...
    @property
    def joint_velocities(self) -> FloatArray: ...
    @property
    def status(self) -> list[str]: ...
    @property
    def evaluations(self) -> npt.NDArray[np.int64]: ...
    @property
    def wall_time(self) -> float: ...
    @property
    def solver(self) -> str: ...
    @property
    def ts(self) -> float: ...
    @property
    def seed(self) -> int: ...
    @property
    def trajectory(self) -> Trajectory: ...
    @property
    def robot(self) -> MobileManipulator: ...
    @property
    def params(self) -> dict[str, object]: ...
    def __len__(self) -> int: ...
    def metrics(self, settle: float = 2.0) -> dict[str, object]:
        """Table 1 figures: mean_g, mean_ex/ey/ez, settled_*, evaluations_per_tick, wall_time."""

def track(
    robot: MobileManipulator,
    trajectory: Trajectory,
    duration: float = 20.0,
    solver: str = "baornn",
    ts: float = 0.01,
    seed: int | None = None,
    iterations: int | None = None,
    preset: str | None = None,
    state: ArrayLike | None = None,
    **params: object,
) -> Run:
    """A whole run in Rust with the GIL released; equals a loop of Controller.step."""
