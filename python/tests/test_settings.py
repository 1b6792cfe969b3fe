"""Solver settings objects (`baornn.Baornn`, `baornn.Pso`, `baornn.Dls`): the same runs as the
names with the same keywords, bit for bit, wherever `solver=` is taken; their values checked
once, in the core, with messages that give the valid range; and the other messages of issue 22
(sample times, rotation shape)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import baornn

CASES = [
    (baornn.Baornn(iterations=3, kappa=8.0, step_rule="linear"),
     "baornn", {"iterations": 3, "kappa": 8.0, "step_rule": "linear"}),
    (baornn.Pso(swarm_size=12, max_iterations=4, stall_iterations=5),
     "pso", {"swarm_size": 12, "max_iterations": 4, "stall_iterations": 5}),
    (baornn.Dls(iterations=2, damping=0.02), "dls", {"iterations": 2, "damping": 0.02}),
    (baornn.Dls(), "dls", {}),
]


@pytest.fixture(scope="module")
def robot():
    return baornn.iiwa14()


@pytest.fixture(scope="module")
def circle():
    return baornn.paper_trajectories()["circle"]


def same_run(a, b):
    for name in ("states", "tip", "position_error", "task_value", "base_command", "evaluations"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.params == b.params
    assert a.solver == b.solver


@pytest.mark.parametrize("settings, name, keywords", CASES)
def test_track_is_the_same_as_the_name(robot, circle, settings, name, keywords):
    a = baornn.track(robot, circle, duration=0.1, solver=settings, seed=7)
    b = baornn.track(robot, circle, duration=0.1, solver=name, seed=7, **keywords)
    same_run(a, b)


@pytest.mark.parametrize("settings, name, keywords", CASES)
def test_controller_is_the_same_as_the_name(robot, circle, settings, name, keywords):
    a = baornn.Controller(robot, settings, seed=2)
    b = baornn.Controller(robot, name, seed=2, **keywords)
    assert a.params == b.params and a.solver == b.solver == name
    for k in range(5):
        ra, rb = a.step(circle((k + 1) * 0.01)), b.step(circle((k + 1) * 0.01))
        assert np.array_equal(ra.state, rb.state)


def test_track_many_is_the_same_as_the_name(robot, circle):
    a = baornn.track_many(robot, circle, [0, 1], duration=0.05, solver=baornn.Pso(swarm_size=8))
    b = baornn.track_many(robot, circle, [0, 1], duration=0.05, solver="pso", swarm_size=8)
    for ra, rb in zip(a, b):
        same_run(ra, rb)


def test_sim_run_takes_settings(robot, circle):
    pytest.importorskip("mujoco")
    from baornn import sim

    a = sim.run(robot, circle, 0.05, solver=baornn.Dls(iterations=2), seed=0)
    b = sim.run(robot, circle, 0.05, solver="dls", iterations=2, seed=0)
    assert np.array_equal(a.states, b.states)


def test_settings_and_keywords_together(robot, circle):
    a = baornn.track(robot, circle, duration=0.05, solver=baornn.Dls(iterations=2), base_weight=0.1,
                     max_duration=None, joint_velocity_limits=False)
    b = baornn.track(robot, circle, duration=0.05, solver="dls", iterations=2, base_weight=0.1,
                     joint_velocity_limits=False)
    same_run(a, b)
    with pytest.raises(ValueError, match="iterations: given both"):
        baornn.Controller(robot, baornn.Dls(iterations=2), iterations=3)
    with pytest.raises(ValueError, match="damping: given both"):
        baornn.Controller(robot, baornn.Dls(damping=0.1), damping=0.2)


def test_settings_are_frozen_typed_dataclasses():
    s = baornn.Pso(swarm_size=10)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.swarm_size = 3  # type: ignore[misc]
    assert s._baornn_params() == {"swarm_size": 10}
    for cls, name in ((baornn.Baornn, "baornn"), (baornn.Pso, "pso"), (baornn.Dls, "dls")):
        assert cls._baornn_solver == name
        assert name in baornn.SOLVERS
        assert cls.__doc__ and all(f.name in cls.__doc__ for f in dataclasses.fields(cls))


@pytest.mark.parametrize("settings, message", [
    (baornn.Baornn(iterations=0), r"iterations: parameter `iterations` is out of range: must be an int >= 1"),
    (baornn.Baornn(kappa=0.0), r"kappa: .*must be finite and > 0"),
    (baornn.Pso(swarm_size=1), r"swarm_size: .*must be an int >= 2"),
    (baornn.Pso(stall_iterations=64), r"stall_iterations: .*must be an int in \[1, 63\]"),
    (baornn.Pso(min_neighbors_fraction=1.5), r"min_neighbors_fraction: .*must be in \(0, 1\]"),
    (baornn.Dls(damping=-1.0), r"damping: .*must be finite and >= 0"),
    (baornn.Dls(iterations=0), r"iterations: .*must be an int >= 1"),
])
def test_invalid_fields_give_the_core_range(robot, settings, message):
    with pytest.raises(ValueError, match=message):
        baornn.Controller(robot, settings)
    with pytest.raises(ValueError, match=message):
        baornn.track(robot, baornn.paper_trajectories()["circle"], duration=0.01,
                     solver=settings)


def test_keywords_give_the_range_too(robot):
    with pytest.raises(ValueError, match=r"iterations: .* out of range: must be an int >= 1"):
        baornn.Controller(robot, "dls", iterations=0)


def test_not_a_solver(robot):
    with pytest.raises(TypeError, match=r"solver: expected a solver name .* got int"):
        baornn.Controller(robot, 3)
    with pytest.raises(ValueError, match="unknown solver"):
        baornn.Controller(robot, "newton")
    assert baornn.Controller(robot).solver == "baornn"
    assert baornn.Controller(robot, None).solver == "baornn"


def test_non_increasing_sample_times_say_so():
    xyz = np.zeros((3, 3))
    with pytest.raises(ValueError, match=r"t: sample times must be strictly increasing, got "
                                         r"t\[2\] = 0.1 after t\[1\] = 0.2"):
        baornn.Trajectory.from_samples([0.0, 0.2, 0.1], xyz)
    with pytest.raises(ValueError, match="strictly increasing"):
        baornn.Trajectory.from_samples([0.0, 0.2, 0.2], xyz)


def test_a_4x4_rotation_asks_for_3x3(robot, circle):
    c = baornn.Controller(robot, task="pose")
    with pytest.raises(ValueError, match=r"rotation: expected a rotation matrix of shape "
                                         r"\(3, 3\), got \(4, 4\)"):
        c.step(circle(0.01), rotation=np.eye(4))
    with pytest.raises(ValueError, match=r"\(3, 3\), got \(3,\)"):
        circle.with_rotation([1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"\(3, 3\), got \(4, 4\)"):
        circle.with_rotation(np.eye(4).tolist())


def test_the_module_examples_run():
    import doctest

    import baornn.settings

    result = doctest.testmod(baornn.settings)
    assert result.attempted > 0 and result.failed == 0
