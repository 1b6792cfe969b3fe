"""Bad input: the right exception, naming the argument, and nothing changed."""

from __future__ import annotations

import numpy as np
import pytest

import baornn

NAN = float("nan")
INF = float("inf")


@pytest.fixture
def target():
    return np.array([1.0, 0.2, 1.0])


def _fresh(robot, **kw):
    return baornn.Controller(robot, seed=9, **kw)


BAD_TARGETS = [
    ([1.0, 2.0], ValueError, "target"),
    (np.zeros(4), ValueError, "target"),
    (np.zeros((1, 3)), ValueError, "target"),
    ([1.0, NAN, 1.0], ValueError, "target"),
    (np.array([INF, 0.0, 1.0]), ValueError, "target"),
    ("abc", TypeError, "target"),
    (None, TypeError, "target"),
    ({"x": 1}, TypeError, "target"),
    (np.array(["a", "b", "c"]), TypeError, "target"),
    (np.array([1 + 1j, 0, 0]), TypeError, "target"),
    ([[1.0], [2.0], [3.0]], TypeError, "target"),
]


@pytest.mark.parametrize("solver", ["baornn", "pso", "dls"])
@pytest.mark.parametrize("bad,exc,name", BAD_TARGETS)
def test_bad_target_changes_nothing(robot, target, solver, bad, exc, name):
    kw = {"swarm_size": 10} if solver == "pso" else {}
    ctl = _fresh(robot, solver=solver, **kw)
    ctl.step(target)
    before = ctl.state.copy()
    with pytest.raises(exc, match=name):
        ctl.step(bad)
    np.testing.assert_array_equal(ctl.state, before)
    assert ctl.ticks == 1
    # The random stream was not touched either: the next step equals a fresh controller's.
    reference = _fresh(robot, solver=solver, **kw)
    reference.step(target)
    np.testing.assert_array_equal(ctl.step(target).state, reference.step(target).state)


def test_other_dtypes_are_converted(robot, target):
    # A float32 array is the float64 array of the same values.
    exact = target.astype(np.float32)
    a = _fresh(robot).step(exact.astype(np.float64)).state
    b = _fresh(robot).step(exact).state
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(_fresh(robot).step([1, 0, 1]).state, _fresh(robot).step(np.array([1.0, 0, 1])).state)
    np.testing.assert_array_equal(_fresh(robot).step(np.array([1, 0, 1])).state, _fresh(robot).step([1.0, 0.0, 1.0]).state)
    # A strided view is read correctly.
    wide = np.zeros(6)
    wide[::2] = exact
    np.testing.assert_array_equal(_fresh(robot).step(wide[::2]).state, a)


@pytest.mark.parametrize(
    "kwargs,exc,name",
    [
        ({"solver": "newton"}, ValueError, "solver"),
        ({"solver": 3}, TypeError, "solver"),
        ({"ts": -0.01}, ValueError, "ts"),
        ({"ts": 0.0}, ValueError, "ts"),
        ({"ts": NAN}, ValueError, "ts"),
        ({"ts": "fast"}, TypeError, "ts"),
        ({"seed": -1}, ValueError, "seed"),
        ({"seed": 1.5}, TypeError, "seed"),
        ({"seed": 2**64}, ValueError, "seed"),
        ({"seed": 2**200}, ValueError, "seed"),
        ({"seed": True}, TypeError, "seed"),
        ({"iterations": 0}, ValueError, "iterations"),
        ({"iterations": -3}, ValueError, "iterations"),
        ({"iterations": 2.5}, TypeError, "iterations"),
        ({"preset": "fast"}, ValueError, "preset"),
        ({"kappa": -1.0}, ValueError, "kappa"),
        ({"kappa": NAN}, ValueError, "kappa"),
        ({"kappa": "big"}, TypeError, "kappa"),
        ({"c2": 0.0}, ValueError, "c2"),
        ({"step_rule": "cubic"}, ValueError, "step_rule"),
        ({"iteration_scaling": 1}, TypeError, "iteration_scaling"),
        ({"max_evaluations": 0}, ValueError, "max_evaluations"),
        ({"joint_velocity_limits": "yes"}, TypeError, "joint_velocity_limits"),
        ({"bogus": 1}, ValueError, "bogus"),
        ({"bogus": 1, "other": 2}, ValueError, "bogus, other"),
        ({"swarm_size": 10}, ValueError, "swarm_size"),  # a PSO parameter given to BAORNN
        ({"solver": "pso", "kappa": 1.0}, ValueError, "kappa"),
        ({"solver": "pso", "swarm_size": 1}, ValueError, "swarm_size"),
        ({"solver": "pso", "swarm_size": 10_000}, ValueError, "swarm_size"),
        ({"solver": "pso", "inertia_max": 0.01}, ValueError, "inertia_max"),
        ({"solver": "pso", "stall_iterations": 0}, ValueError, "stall_iterations"),
        ({"solver": "pso", "iterations": 5, "max_iterations": 5}, ValueError, "max_iterations"),
        ({"solver": "dls", "damping": -1.0}, ValueError, "damping"),
        ({"solver": "dls", "max_error_step": 0.0}, ValueError, "max_error_step"),
        ({"solver": "dls", "kappa": 1.0}, ValueError, "kappa"),
        ({"solver": "dls", "iterations": 0}, ValueError, "iterations"),
        ({"state": np.zeros(3)}, ValueError, "state"),
        ({"state": np.full(10, NAN)}, ValueError, "state"),
        ({"state": np.r_[0, 0, 0, 3.5, np.zeros(6)]}, ValueError, "state"),
    ],
)
def test_bad_controller_arguments(robot, kwargs, exc, name):
    with pytest.raises(exc, match=name):
        baornn.Controller(robot, **kwargs)
    with pytest.raises(exc, match=name):
        baornn.track(robot, baornn.paper_trajectories()["circle"], duration=0.1, **kwargs)


def test_unknown_parameter_message_lists_known_ones(robot):
    with pytest.raises(ValueError) as info:
        baornn.Controller(robot, kapa=3.0)
    assert "kapa" in str(info.value) and "kappa" in str(info.value)


@pytest.mark.parametrize(
    "duration,exc",
    [
        (-1.0, ValueError),
        (NAN, ValueError),
        (INF, ValueError),
        ("long", TypeError),
        # Over the tick limit: refused before any memory is reserved.
        (1e300, ValueError),
    ],
)
def test_bad_duration(robot, duration, exc):
    with pytest.raises(exc, match="duration"):
        baornn.track(robot, baornn.paper_trajectories()["circle"], duration=duration)


def test_zero_duration_is_an_empty_run(robot):
    run = baornn.track(robot, baornn.paper_trajectories()["circle"], duration=0.0)
    assert len(run) == 0 and run.states.shape == (0, 10)
    assert run.metrics()["ticks"] == 0


def test_track_wants_a_trajectory(robot):
    with pytest.raises(TypeError, match="trajectory"):
        baornn.track(robot, lambda t: np.zeros(3))


def test_reset_with_a_bad_state_changes_nothing(robot, target):
    ctl = _fresh(robot)
    ctl.step(target)
    before = ctl.state.copy()
    for bad, exc in [(np.zeros(4), ValueError), ([NAN] * 10, ValueError), ("x", TypeError)]:
        with pytest.raises(exc, match="state"):
            ctl.reset(bad)
        np.testing.assert_array_equal(ctl.state, before)
    assert ctl.ticks == 1
    start = np.r_[0.5, 0.5, 1.0, np.zeros(7)]
    ctl.reset(start)
    np.testing.assert_array_equal(ctl.state, start)
    ctl.step(target)
    ctl.reset()
    # reset() without a state returns to the last state given.
    np.testing.assert_array_equal(ctl.state, start)


@pytest.mark.parametrize(
    "call,exc,name",
    [
        (lambda r: r.forward(np.zeros(9)), ValueError, "state"),
        (lambda r: r.forward(np.zeros((10, 1))), ValueError, "state"),
        (lambda r: r.forward([0.0] * 9 + [NAN]), ValueError, "state"),
        (lambda r: r.forward(None), TypeError, "state"),
        (lambda r: r.arm_forward(np.zeros(8)), ValueError, "q"),
        (lambda r: r.arm_forward(b"1234567"), TypeError, "q"),
        (lambda r: r.frame_positions(np.zeros(2)), ValueError, "state"),
        (lambda r: r.arm_pose([INF] * 7), ValueError, "q"),
        (lambda r: r.cart.step_residual([0, 0], [0, 0, 0]), ValueError, "start"),
        (lambda r: r.cart.wheel_speeds_between([0, 0, 0], [0, 0, 0], -1.0), ValueError, "dt"),
    ],
)
def test_bad_robot_input(robot, call, exc, name):
    with pytest.raises(exc, match=name):
        call(robot)


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"r": 0.0}, "r"),
        ({"R": -0.1}, "R"),
        ({"L": NAN}, "L"),
        ({"phi_max": 0.0}, "phi_max"),
        ({"d": INF}, "d"),
        ({"mount": (0.0, NAN, 0.0)}, "mount"),
    ],
)
def test_bad_cart(kwargs, name):
    with pytest.raises(ValueError, match=name):
        baornn.DiffDriveCart(**kwargs)


@pytest.mark.parametrize(
    "make,exc,name",
    [
        (lambda: baornn.Trajectory.circle([0, 0], 0.5, 10.0), ValueError, "center"),
        (lambda: baornn.Trajectory.circle([0, 0, 1], -0.5, 10.0), ValueError, "radius"),
        (lambda: baornn.Trajectory.circle([0, 0, 1], 0.5, 0.0), ValueError, "period"),
        (lambda: baornn.Trajectory.circle([0, 0, 1], 0.5, 1.0, a=(1, 0, 0), b=(2, 0, 0)), ValueError, "b"),
        (lambda: baornn.Trajectory.rhodonea([0, 0, 1], 0.0), ValueError, "sigma"),
        (lambda: baornn.Trajectory.rectangle(np.zeros((3, 3)), [0, 1, 2, 3, 4]), ValueError, "corners"),
        (lambda: baornn.Trajectory.rectangle(np.zeros((4, 3)), [0, 1, 1, 3, 4]), ValueError, "times"),
        (lambda: baornn.Trajectory.rectangle(np.zeros((4, 3)), [0, 1, 2, 3]), ValueError, "period"),
        (lambda: baornn.Trajectory.rectangle(np.zeros((4, 3)), [0, 1, 2, 3], period=2.0), ValueError, "period"),
        (lambda: baornn.Trajectory.from_samples([0, 1], np.zeros((3, 3))), ValueError, "xyz"),
        (lambda: baornn.Trajectory.from_samples([1, 0], np.zeros((2, 3))), ValueError, "t"),
        (lambda: baornn.Trajectory.from_samples([], np.zeros((0, 3))), ValueError, "t"),
        (lambda: baornn.Trajectory.from_samples([0, 1], [[0, 0, 0], [NAN, 0, 0]]), ValueError, "xyz"),
        (lambda: baornn.Trajectory.from_samples([0, 1], "ab"), TypeError, "xyz"),
        (lambda: baornn.paper_trajectories()["circle"](NAN), ValueError, "t"),
        (lambda: baornn.paper_trajectories()["circle"]("now"), TypeError, "t"),
    ],
)
def test_bad_trajectory(make, exc, name):
    with pytest.raises(exc, match=name):
        make()


def test_bad_metrics_settle(robot):
    run = baornn.track(robot, baornn.paper_trajectories()["circle"], duration=0.1)
    for bad in [-1.0, NAN]:
        with pytest.raises(ValueError, match="settle"):
            run.metrics(settle=bad)
