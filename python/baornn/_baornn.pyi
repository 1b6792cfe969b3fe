"""Type stubs of the compiled module `baornn._baornn` (written by hand; keep in step with
crates/baornn-py/src)."""

from __future__ import annotations

import os
from typing import Literal, Mapping, Sequence, Union, final, overload

import numpy as np
import numpy.typing as npt

from .settings import Baornn, Dls, Pso

_FloatArray = npt.NDArray[np.float64]
_ArrayLike = Union[npt.ArrayLike, Sequence[float]]
_Solver = Union[str, Baornn, Pso, Dls, None]

__all__ = [
    "CAPACITY",
    "SOLVERS",
    "STATE_TOLERANCE",
    "SWARM_CAPACITY",
    "BaseDetectionWarning",
    "Box",
    "Capsule",
    "Controller",
    "Cylinder",
    "DiffDriveCart",
    "FixedBase",
    "HalfSpace",
    "MecanumWheels",
    "MobileManipulator",
    "OmniBase",
    "RailBase",
    "Run",
    "Sphere",
    "StepResult",
    "Trajectory",
    "UrdfError",
    "clearance",
    "iiwa14",
    "iiwa14_collision_shapes",
    "paper_trajectories",
    "track",
    "track_many",
]

CAPACITY: int
"""Most movable joints a robot may have (16)."""
SWARM_CAPACITY: int
"""Most PSO particles (128)."""
SOLVERS: list[str]
"""The names `solver=` accepts: "baornn", "pso", "dls"."""
STATE_TOLERANCE: float
"""How far (rad or m) a measured joint may be past its limit and still be accepted (clamped)."""

class UrdfError(ValueError):
    """A robot description (URDF) that cannot be read: the message names the file, joint or
    element."""

class BaseDetectionWarning(UserWarning):
    """base="auto" gave a fixed base to a robot description with continuous joints below its
    base link: the message lists them and says how to force a kind."""

@final
class DiffDriveCart:
    """A differential-drive cart (eq. 7 of the paper): wheel radius `r` (m), half wheel
    separation `R` (m), arm mount height `L` (m), offset `d` of the reference point ahead of
    the axle (m), wheel-speed limit `phi_max` (rad/s), arm base offset `mount` (m, cart frame)
    and yaw `mount_yaw` (rad)."""

    def __new__(
        cls,
        r: float = 0.1,
        R: float = 0.25,
        L: float = 0.4,
        d: float = 0.0,
        phi_max: float = 10.0,
        mount: tuple[float, float, float] = ...,  # (0.0, 0.0, 0.0); pyo3 shows it as ...
        mount_yaw: float = 0.0,
    ) -> DiffDriveCart: ...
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
        self, start: _ArrayLike, end: _ArrayLike, dt: float
    ) -> tuple[float, float]:
        """Wheel speeds (left, right), rad/s, carrying pose (x, y, psi) `start` to `end` in
        `dt` s."""
    def step_residual(self, start: _ArrayLike, end: _ArrayLike) -> float:
        """Side-slip of a step, m: zero when the wheels can drive it (discrete eq. 8)."""
    def nonholonomic_residual(self, psi: float, velocity: _ArrayLike) -> float:
        """h = ẋ sin ψ − ẏ cos ψ + d ψ̇ (eq. 8)."""
    def velocity(self, psi: float, wheels: _ArrayLike) -> tuple[float, float, float]:
        """(ẋ, ẏ, ψ̇) of the reference point for wheel speeds (left, right) (eq. 7)."""
    def integrate(
        self, pose: _ArrayLike, wheels: _ArrayLike, dt: float
    ) -> tuple[float, float, float]:
        """Pose after `dt` s with the wheel speeds held (exact arc)."""

@final
class FixedBase:
    """A fixed base: the state's (x, y, psi) places the arm and never changes."""

    def __new__(cls) -> FixedBase: ...

@final
class MecanumWheels:
    """Mecanum wheels at (±half_length, ±half_width) with a wheel-speed limit."""

    def __new__(
        cls, wheel_radius: float, half_length: float, half_width: float, max_wheel_speed: float
    ) -> MecanumWheels: ...
    @property
    def wheel_radius(self) -> float: ...
    @property
    def half_length(self) -> float: ...
    @property
    def half_width(self) -> float: ...
    @property
    def max_wheel_speed(self) -> float: ...

@final
class OmniBase:
    """An omnidirectional base: body-velocity limits (m/s, m/s, rad/s) and optional mecanum
    wheel limits; a tick commands the body velocity (vx, vy, omega)."""

    def __new__(
        cls,
        max_vx: float = 1.0,
        max_vy: float = 1.0,
        max_omega: float = 1.0,
        mecanum: MecanumWheels | None = None,
    ) -> OmniBase: ...
    @property
    def max_velocity(self) -> tuple[float, float, float]: ...
    @property
    def mecanum(self) -> MecanumWheels | None: ...

@final
class RailBase:
    """A carriage on a linear rail along its heading, which never changes (the initial
    state's heading is the rail's direction); a tick commands the carriage speed v, within
    ±v_max (m/s)."""

    def __new__(cls, v_max: float = 0.5) -> RailBase: ...
    @property
    def v_max(self) -> float: ...

_Base = Union[DiffDriveCart, FixedBase, OmniBase, RailBase]

@final
class MobileManipulator:
    """A serial arm on a base (cart, fixed, omnidirectional or rail); state Θ = [x, y, psi,
    q1..qm]."""

    @staticmethod
    def from_urdf(
        path_or_xml: Union[str, os.PathLike[str]],
        tip_link: str,
        base_link: str | None = None,
        base: Literal["auto", "fixed", "diff_drive", "omni"] | _Base | None = None,
        *,
        wheel_radius: float | None = None,
        half_track: float | None = None,
        offset: float | None = None,
        max_wheel_speed: float | None = None,
        max_body_velocity: _ArrayLike | None = None,
    ) -> MobileManipulator:
        """The chain `base_link` (the file's root if None) → `tip_link` of a URDF file or XML
        text, at the file's mount, on the base the file describes ("auto") or the one asked
        for; keyword values replace the file's. Raises UrdfError; warns with
        BaseDetectionWarning when "auto" falls back to a fixed base on continuous joints."""
    @property
    def frame_names(self) -> list[str]: ...
    def frame(self, name: str, state: _ArrayLike) -> _FloatArray:
        """World pose (4×4) of a frame by name."""
    def with_tool(self, tool: _ArrayLike) -> MobileManipulator:
        """The same robot with a fixed 4×4 tool transform after the tip."""
    @property
    def collision_shapes(self) -> list[tuple[str, Sphere | Capsule]]:
        """(link name, shape in that link's frame), in the clearance's shape order."""
    @property
    def links_without_collision(self) -> list[str]:
        """Links whose URDF collision geometry is only meshes and that have no shape."""
    @property
    def self_collision_pairs(self) -> list[tuple[int, int]]: ...
    def with_collision_shapes(
        self,
        shapes: Mapping[str, Sequence[Sphere | Capsule] | Sphere | Capsule],
        self_collision: bool | int | None = None,
    ) -> MobileManipulator:
        """The same robot with these links' shapes (link frame) replacing theirs."""
    def with_chain_capsules(self, radius: float | Sequence[float | None]) -> MobileManipulator:
        """The same robot with a capsule along each chain segment between joint origins
        (radius one value or m + 1, None to leave a segment out), added to its shapes."""
    @property
    def base_note(self) -> str | None:
        """The BaseDetectionWarning text when "auto" fell back to a fixed base, else None."""
    @property
    def dof(self) -> int: ...
    @property
    def state_size(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def joint_kinds(self) -> list[str]: ...
    @property
    def lower(self) -> _FloatArray: ...
    @property
    def upper(self) -> _FloatArray: ...
    @property
    def max_velocity(self) -> _FloatArray: ...
    @property
    def cart(self) -> DiffDriveCart | None: ...
    @property
    def base(self) -> _Base: ...
    @property
    def base_kind(self) -> Literal["diff_drive", "fixed", "omni", "rail"]: ...
    @property
    def mount(self) -> _FloatArray:
        """4×4 transform from the base frame to the arm's base."""
    def forward(self, state: _ArrayLike) -> _FloatArray:
        """World tip position (3,) of a state (m + 3,); (n, 3) for a batch (n, m + 3),
        evaluated in Rust (batched SIMD kinematics) with the GIL released."""
    def jacobian(self, state: _ArrayLike) -> _FloatArray:
        """6 × (b + m) world Jacobian: rows linear then angular; the b base-command columns,
        then the joints."""
    def forward_pose(self, state: _ArrayLike) -> _FloatArray:
        """World tip pose, 4×4; (n, 4, 4) for a batch of states (n, m + 3)."""
    def arm_forward(self, q: _ArrayLike) -> _FloatArray:
        """Tip position (3,) in the arm's base frame (after `mount`, not the base link's
        frame) for joints q (m,)."""
    def arm_pose(self, q: _ArrayLike) -> _FloatArray:
        """Tip pose in the arm's base frame (after `mount`), 4×4."""
    def arm_forward_in_base_link(self, q: _ArrayLike) -> _FloatArray:
        """Tip position (3,) in the base link's frame (`mount` composed with `arm_forward`),
        the frame pinocchio answers in for a URDF's base link."""
    def arm_pose_in_base_link(self, q: _ArrayLike) -> _FloatArray:
        """Tip pose in the base link's frame, 4×4: `mount @ arm_pose(q)`."""
    def frame_positions(self, state: _ArrayLike) -> _FloatArray:
        """World positions (m + 2, 3) of the arm base, each joint frame and the tip."""
    def arm_base(self, state: _ArrayLike) -> _FloatArray:
        """World position (3,) of the arm base."""
    def home(self) -> _FloatArray:
        """The initial state (m + 3,)."""
    def within_limits(self, state: _ArrayLike, tol: float = 1e-12) -> bool: ...
    @overload
    def clearance(
        self,
        state: _ArrayLike,
        obstacles: Sequence[_Obstacle],
        robot_shapes: Sequence[tuple[_Link, Sphere | Capsule]] | None = None,
        self_pairs: Sequence[tuple[int, int]] | None = None,
        return_pair: Literal[False] = False,
    ) -> float:
        """Smallest signed distance (m) to `obstacles`; see `baornn.clearance`."""
    @overload
    def clearance(
        self,
        state: _ArrayLike,
        obstacles: Sequence[_Obstacle],
        robot_shapes: Sequence[tuple[_Link, Sphere | Capsule]] | None = None,
        self_pairs: Sequence[tuple[int, int]] | None = None,
        *,
        return_pair: Literal[True],
    ) -> tuple[float, _ClearancePair | None]: ...
    def _timed_forward(self, state: _ArrayLike, n: int) -> float: ...

def iiwa14(
    cart: DiffDriveCart | None = None, base: _Base | None = None, mount: _ArrayLike | None = None
) -> MobileManipulator:
    """The KUKA LBR iiwa 14 R820 on `cart` (default cart if None) or on `base` at `mount`."""

_Vec3 = Union[_ArrayLike, tuple[float, float, float]]

@final
class Sphere:
    """A ball of `radius` (m, >= 0) around `center`. Frozen; compares with ==, pickles."""

    def __new__(cls, center: _Vec3, radius: float) -> Sphere: ...
    @property
    def center(self) -> tuple[float, float, float]: ...
    @property
    def radius(self) -> float: ...

@final
class Capsule:
    """The points within `radius` (m, >= 0) of the segment `a`–`b` (a == b: a sphere)."""

    def __new__(cls, a: _Vec3, b: _Vec3, radius: float) -> Capsule: ...
    @property
    def a(self) -> tuple[float, float, float]: ...
    @property
    def b(self) -> tuple[float, float, float]: ...
    @property
    def radius(self) -> float: ...

@final
class Cylinder:
    """A solid cylinder with flat caps centred at `a` and `b` (distinct) and `radius` (m,
    >= 0) about the axis between them (a post, a table leg)."""

    def __new__(cls, a: _Vec3, b: _Vec3, radius: float) -> Cylinder: ...
    @property
    def a(self) -> tuple[float, float, float]: ...
    @property
    def b(self) -> tuple[float, float, float]: ...
    @property
    def radius(self) -> float: ...

@final
class Box:
    """A solid box: `center`, `half_extents` (each > 0) along its axes, `rotation` (3, 3)
    whose columns are the axes in the world (orthonormal within 1e-6; None: axis-aligned)."""

    def __new__(
        cls, center: _Vec3, half_extents: _Vec3, rotation: _ArrayLike | None = None
    ) -> Box: ...
    @property
    def center(self) -> tuple[float, float, float]: ...
    @property
    def half_extents(self) -> tuple[float, float, float]: ...
    @property
    def rotation(
        self,
    ) -> tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]: ...

@final
class HalfSpace:
    """The solid side of a plane; the free side is normal · x >= offset (`normal` unit
    length within 1e-9). A floor at z = 0: HalfSpace((0, 0, 1), 0)."""

    def __new__(cls, normal: _Vec3, offset: float) -> HalfSpace: ...
    @property
    def normal(self) -> tuple[float, float, float]: ...
    @property
    def offset(self) -> float: ...

_Obstacle = Union[Sphere, Capsule, Box, Cylinder, HalfSpace]
_Link = Union[int, Literal["cart", "tip"]]
_ClearancePair = Union[tuple[Literal["obstacle"], int, int], tuple[Literal["self"], int, int]]

@overload
def clearance(
    robot: MobileManipulator,
    state: _ArrayLike,
    obstacles: Sequence[_Obstacle],
    robot_shapes: Sequence[tuple[_Link, Sphere | Capsule]] | None = None,
    self_pairs: Sequence[tuple[int, int]] | None = None,
    return_pair: Literal[False] = False,
) -> float:
    """Smallest signed distance (m) between the robot's collision shapes at `state` and the
    obstacles (and its self-collision pairs): > 0 apart, 0 at contact, < 0 overlapping; inf
    when there is nothing to check. The iiwa14 has a built-in model; other robots need
    `robot_shapes` [(link, Sphere or Capsule)] in link coordinates (0 = arm base, i = link
    after joint i, "cart", "tip"). `self_pairs` replaces the self-collision pairs ([] for
    none)."""

@overload
def clearance(
    robot: MobileManipulator,
    state: _ArrayLike,
    obstacles: Sequence[_Obstacle],
    robot_shapes: Sequence[tuple[_Link, Sphere | Capsule]] | None = None,
    self_pairs: Sequence[tuple[int, int]] | None = None,
    *,
    return_pair: Literal[True],
) -> tuple[float, _ClearancePair | None]: ...
def iiwa14_collision_shapes() -> list[tuple[int, Capsule]]:
    """The built-in iiwa14 collision model as (link, Capsule) pairs in link coordinates."""

@final
class Trajectory:
    """A reference path x_r(t), world frame, metres."""

    @staticmethod
    def circle(
        center: _ArrayLike,
        radius: float,
        period: float,
        a: _ArrayLike | None = None,
        b: _ArrayLike | None = None,
    ) -> Trajectory: ...
    @staticmethod
    def rectangle(
        corners: _ArrayLike, times: _ArrayLike, period: float | None = None
    ) -> Trajectory: ...
    @staticmethod
    def rhodonea(
        center: _ArrayLike,
        sigma: float,
        period: float | None = None,
        k: float = 2.0,
        a: _ArrayLike | None = None,
        b: _ArrayLike | None = None,
    ) -> Trajectory: ...
    @staticmethod
    def from_samples(
        t: _ArrayLike, xyz: _ArrayLike, rotations: _ArrayLike | None = None
    ) -> Trajectory:
        """Samples (n,), (n, 3) and optional rotations (n, 3, 3), slerped."""
    def with_rotation(self, rotation: _ArrayLike) -> Trajectory:
        """This path with a constant target orientation (3, 3)."""
    def rotation(self, t: float) -> _FloatArray | None:
        """The target orientation (3, 3) at t, or None."""
    @overload
    def __call__(self, t: float) -> _FloatArray: ...
    @overload
    def __call__(self, t: _ArrayLike) -> _FloatArray: ...
    @property
    def kind(self) -> Literal["circle", "rectangle", "rhodonea", "samples"]: ...
    @property
    def period(self) -> float | None: ...
    @property
    def params(self) -> dict[str, object]: ...

def paper_trajectories() -> dict[str, Trajectory]:
    """{"circle", "rectangle", "rhodonea"}: the paper experiment's paths."""

@final
class StepResult:
    """The outcome of one Controller.step."""

    @property
    def state(self) -> _FloatArray: ...
    @property
    def tip(self) -> _FloatArray: ...
    @property
    def objective(self) -> float:
        """The task value: the objective the solver minimised at the new state (the same as
        `task_value`, and as Rust's `TickOutcome::objective`)."""
    @property
    def task_value(self) -> float:
        """The objective the solver minimised at the new state (the task's)."""
    @property
    def position_error(self) -> float:
        """‖target − tip‖ after the tick, metres, whatever the task."""
    @property
    def evaluations(self) -> int: ...
    @property
    def iterations(self) -> int: ...
    @property
    def wheel_speeds(self) -> _FloatArray: ...
    @property
    def base_command(self) -> _FloatArray: ...
    @property
    def joint_velocities(self) -> _FloatArray: ...
    @property
    def status(
        self,
    ) -> Literal[
        "converged", "improved", "no_progress", "evaluation_budget", "time_budget", "stalled"
    ]: ...
    @property
    def stalled(self) -> bool:
        """The tracking error grew on each of the last 25 ticks and is above 5 mm."""
    @property
    def holding(self) -> list[str]:
        """When stalled: joints on a position/velocity limit by name, and "base_saturation"."""
    @property
    def joint_velocities_end(self) -> _FloatArray:
        """(m,) rad/s: the velocity at the end of the tick (the next tick starts from it)."""
    @property
    def joint_accelerations(self) -> _FloatArray:
        """(m,) rad/s²: (end velocity - start velocity) / ts."""
    @property
    def base_acceleration(self) -> _FloatArray:
        """(k,): change of the base command over the tick / ts (a step at its start)."""
    def sample(self, t: float) -> dict[str, _FloatArray]:
        """The tick's motion at t in [0, ts]: state, joint_velocities, joint_accelerations,
        base_command (see docs/limits-and-commands.md)."""
    @property
    def active_limits(self) -> list[Literal["joint_position", "joint_velocity", "base_saturation"]]: ...
    @property
    def clearance(self) -> float | None:
        """Clearance (m) of the new state to this tick's obstacles; None without obstacles."""

@final
class Controller:
    """A tracking controller (see the class docstring at run time for every parameter)."""

    def __new__(
        cls,
        robot: MobileManipulator,
        solver: _Solver = None,
        ts: float = 0.01,
        seed: int | None = None,
        iterations: int | None = None,
        preset: str | None = None,
        state: _ArrayLike | None = None,
        state_tolerance: float = 1e-06,
        **params: object,
    ) -> Controller: ...
    def step(
        self,
        target: _ArrayLike,
        rotation: _ArrayLike | None = None,
        state: _ArrayLike | None = None,
        obstacles: Sequence[_Obstacle] | None = None,
        velocity: _ArrayLike | None = None,
        acceleration: _ArrayLike | None = None,
        target_velocity: _ArrayLike | None = None,
    ) -> StepResult:
        """One tick; state= is the measured state (admitted: joints within state_tolerance
        of a limit clamped onto it, the heading wrapped to (-pi, pi]; the random stream continues);
        obstacles= replaces the obstacles from this tick on; velocity= the measured velocity
        (base command then joints, or joints alone) the acceleration limits refer to
        (default: the last command); acceleration= the joint accelerations (m,) a jerk
        limit (joint_jerk=) refers to (default: the last tick's, velocity= given or not);
        target_velocity= (3,) how fast the target moves (default: estimated from the last
        target), which PSO uses under acceleration limits."""
    def set_obstacles(self, obstacles: Sequence[_Obstacle], clearance: float | None = None) -> None:
        """Replaces the obstacles (at most 16) for the ticks to come; clearance= a new margin."""
    @property
    def obstacles(self) -> list[_Obstacle] | None: ...
    def reset(self, state: _ArrayLike | None = None, seed: int | None = None) -> None:
        """Back to the initial state at rest; reseeds with no arguments or when seed is given."""
    @property
    def state(self) -> _FloatArray: ...
    @property
    def velocity(self) -> _FloatArray:
        """The velocity the next tick starts from: base command (k,) then joint velocities (m,)."""
    @property
    def acceleration(self) -> _FloatArray:
        """The joint accelerations (m,) the next tick's jerk limit refers to: the last tick's."""
    @property
    def tip(self) -> _FloatArray: ...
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
    def _timed_steps(self, target: _ArrayLike, n: int) -> float: ...

@final
class Run:
    """A whole tracking run (tick k at t = (k + 1)·ts)."""

    @property
    def t(self) -> _FloatArray: ...
    @property
    def states(self) -> _FloatArray: ...
    @property
    def initial_state(self) -> _FloatArray: ...
    @property
    def tip(self) -> _FloatArray: ...
    @property
    def reference(self) -> _FloatArray: ...
    @property
    def error(self) -> _FloatArray: ...
    @property
    def position_error(self) -> _FloatArray:
        """The tip position error g = ‖F(Θ) − x_r‖ per tick (n,), m, whatever the task."""
    @property
    def task_value(self) -> _FloatArray:
        """The objective the solver minimised per tick (n,): the task's value (as
        `StepResult.objective`); `position_error` for the position task."""
    @property
    def objective(self) -> _FloatArray:
        """Deprecated (DeprecationWarning): `position_error` under its old name."""
    @property
    def wheel_speeds(self) -> _FloatArray: ...
    @property
    def base_command(self) -> _FloatArray: ...
    @property
    def rotation_error(self) -> _FloatArray: ...
    @property
    def tip_rotation(self) -> _FloatArray: ...
    @property
    def joint_velocities(self) -> _FloatArray: ...
    @property
    def joint_acceleration(self) -> _FloatArray:
        """(n, m) rad/s²: per-tick change of the joint velocity commands over ts."""
    @property
    def wheel_acceleration(self) -> _FloatArray:
        """(n, 2) rad/s², differential drive only."""
    @property
    def base_acceleration(self) -> _FloatArray:
        """(n, k): per-tick change of the base command over ts."""
    @property
    def status(self) -> list[str]: ...
    @property
    def stalled(self) -> npt.NDArray[np.bool_]:
        """(n,) whether the run is stalled at each tick (see StepResult.stalled)."""
    @property
    def holding(self) -> list[list[str]]: ...
    @property
    def joint_velocities_end(self) -> _FloatArray:
        """(n, m) rad/s: joint velocities at the end of each tick."""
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
    @property
    def clearance(self) -> _FloatArray | None:
        """Clearance per tick (n,), m; None when the run had no obstacles."""
    def __len__(self) -> int: ...
    def metrics(self, settle: float = 2.0) -> dict[str, object]:
        """Table 1 figures: mean_g, mean_ex/ey/ez, settled_*, evaluations_per_tick, wall_time."""

def track(
    robot: MobileManipulator,
    trajectory: Trajectory,
    duration: float = 20.0,
    solver: _Solver = None,
    ts: float = 0.01,
    seed: int | None = None,
    iterations: int | None = None,
    preset: str | None = None,
    state: _ArrayLike | None = None,
    state_tolerance: float = 1e-06,
    **params: object,
) -> Run:
    """A whole run in Rust with the GIL released; equals a loop of Controller.step."""

def track_many(
    robot: MobileManipulator,
    trajectories: Trajectory | Sequence[Trajectory],
    seeds: int | Sequence[int],
    duration: float = 20.0,
    solver: _Solver = None,
    ts: float = 0.01,
    iterations: int | None = None,
    preset: str | None = None,
    state: _ArrayLike | None = None,
    state_tolerance: float = 1e-06,
    **params: object,
) -> list[Run]:
    """`track` for every (trajectory, seed) pair, in parallel in Rust (rayon, GIL released);
    one of either is paired with every item of the other. Equals the `track` calls one by
    one, bit for bit (but for `wall_time`)."""
