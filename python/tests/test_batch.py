"""Batches: `MobileManipulator.forward`/`forward_pose` on (n, m + 3) states and
`track_many`, against the one-at-a-time calls, bit for bit; bad batches are ValueErrors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import baornn

DATA = Path(__file__).resolve().parents[2] / "crates" / "mm-kinematics" / "tests" / "data"

RUN_FIELDS = ("t", "states", "tip", "reference", "error", "position_error", "task_value",
              "wheel_speeds", "evaluations")


@pytest.fixture(scope="module")
def robot():
    return baornn.iiwa14()


def random_states(robot, n, seed=0):
    rng = np.random.default_rng(seed)
    dof = robot.dof
    states = np.empty((n, dof + 3))
    states[:, :2] = rng.uniform(-5.0, 5.0, (n, 2))
    states[:, 2] = rng.uniform(-np.pi, np.pi, n)
    states[:, 3:] = rng.uniform(-2.9, 2.9, (n, dof))
    return states


@pytest.mark.parametrize("n", [1, 2, 3, 7, 8, 9, 64, 101])
def test_forward_batch_equals_single_calls_bit_for_bit(robot, n):
    states = random_states(robot, n, seed=n)
    tips = robot.forward(states)
    assert tips.shape == (n, 3) and tips.dtype == np.float64
    one_by_one = np.array([robot.forward(s) for s in states])
    assert np.array_equal(tips.view(np.uint64), one_by_one.view(np.uint64))


def test_forward_pose_batch_matches_pinocchio():
    # An independent reference: pinocchio's world poses of each file's tip for 128 states
    # (base pose and joints), evaluated here as one batch per robot.
    reference = json.loads((DATA / "reference" / "robot_reference.json").read_text())
    for case in reference["robots"]:
        robot = baornn.MobileManipulator.from_urdf(DATA / "urdf" / case["urdf"], case["tip"])
        states = np.array([np.concatenate([s["base"], s["q"]]) for s in case["samples"]])
        want = [s["links"][case["tip"]] for s in case["samples"]]
        poses = robot.forward_pose(states)
        assert poses.shape == (len(states), 4, 4), case["urdf"]
        np.testing.assert_allclose(poses[:, :3, :3], [w["rotation"] for w in want], rtol=0,
                                   atol=1e-9, err_msg=case["urdf"])
        np.testing.assert_allclose(poses[:, :3, 3], [w["position"] for w in want], rtol=0,
                                   atol=1e-9, err_msg=case["urdf"])
        np.testing.assert_array_equal(poses[:, 3], np.tile([0.0, 0.0, 0.0, 1.0],
                                                           (len(states), 1)))
        np.testing.assert_allclose(robot.forward(states), [w["position"] for w in want],
                                   rtol=0, atol=1e-9, err_msg=case["urdf"])


def test_single_state_shapes_are_unchanged(robot):
    home = robot.home()
    assert robot.forward(home).shape == (3,)
    assert robot.forward(list(home)).shape == (3,)
    assert robot.forward_pose(home).shape == (4, 4)
    # Nested lists are a batch too.
    assert robot.forward([list(home), list(home)]).shape == (2, 3)


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.zeros((0, 10)), "empty"),
        (np.zeros((4, 9)), r"expected shape \(n, 10\)"),
        (np.zeros((2, 3, 10)), r"expected shape \(n, 10\)"),
        (np.zeros(9), "expected 10 values"),
    ],
)
def test_bad_batches_are_value_errors(robot, bad, match):
    for f in (robot.forward, robot.forward_pose):
        with pytest.raises(ValueError, match=match):
            f(bad)


def test_nan_in_a_batch_is_a_value_error_naming_the_entry(robot):
    states = random_states(robot, 5)
    states[3, 6] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        robot.forward(states)
    with pytest.raises(ValueError, match="not finite"):
        robot.forward_pose(states)


def assert_same_run(a, b):
    for field in RUN_FIELDS:
        x, y = getattr(a, field), getattr(b, field)
        assert x.shape == y.shape, field
        assert np.array_equal(x.view(np.uint64) if x.dtype == np.float64 else x,
                              y.view(np.uint64) if y.dtype == np.float64 else y), field
    assert (a.solver, a.seed, a.ts) == (b.solver, b.seed, b.ts)
    assert a.params == b.params


@pytest.mark.parametrize("solver", ["baornn", "pso", "dls"])
def test_track_many_equals_track_one_by_one(robot, solver):
    paths = baornn.paper_trajectories()
    trajectories = [paths["circle"], paths["rectangle"], paths["rhodonea"]]
    seeds = [3, 1, 4]
    kwargs = dict(duration=0.2, solver=solver, preset="paper")
    runs = baornn.track_many(robot, trajectories, seeds, **kwargs)
    assert len(runs) == 3
    for run, tr, seed in zip(runs, trajectories, seeds):
        assert_same_run(run, baornn.track(robot, tr, seed=seed, **kwargs))


def test_track_many_pairs_one_trajectory_with_many_seeds(robot):
    circle = baornn.paper_trajectories()["circle"]
    runs = baornn.track_many(robot, circle, [0, 1, 2, 3, 4], duration=0.1, solver="pso")
    assert [r.seed for r in runs] == [0, 1, 2, 3, 4]
    for r in runs:
        assert_same_run(r, baornn.track(robot, circle, seed=r.seed, duration=0.1, solver="pso"))
    # Different seeds, different runs (the check above could not tell otherwise).
    assert not np.array_equal(runs[0].states, runs[1].states)
    one = baornn.track_many(robot, [circle, circle], 7, duration=0.1)
    assert [r.seed for r in one] == [7, 7]


@pytest.mark.parametrize(
    "trajectories, seeds, error, match",
    [
        ("circle", [], ValueError, "seeds: the batch is empty"),
        ([], 1, ValueError, "trajectories: the batch is empty"),
        ("circle3", [1, 2], ValueError, "do not pair up"),
        (["circle", 5], 1, TypeError, r"trajectories\[1\]"),
        ("circle", [1, -1], ValueError, r"seeds\[1\]"),
        ("circle", [1, 2.5], TypeError, r"seeds\[1\]"),
        ("circle", None, TypeError, "seeds"),
    ],
)
def test_track_many_bad_arguments(robot, trajectories, seeds, error, match):
    circle = baornn.paper_trajectories()["circle"]
    if trajectories == "circle":
        trajectories = circle
    elif trajectories == "circle3":
        trajectories = [circle] * 3
    elif isinstance(trajectories, list):
        trajectories = [circle if t == "circle" else t for t in trajectories]
    with pytest.raises(error, match=match):
        baornn.track_many(robot, trajectories, seeds, duration=0.1)


def test_track_many_checks_kwargs_like_track(robot):
    circle = baornn.paper_trajectories()["circle"]
    with pytest.raises(ValueError, match="duration"):
        baornn.track_many(robot, circle, [1, 2], duration=-1.0)
    with pytest.raises(ValueError):
        baornn.track_many(robot, circle, [1, 2], solver="nope")
