"""Obstacles over a run: `Run.clearance`, `StepResult.clearance`, obstacles moved on a
`Controller` between ticks, and `Run.params` / `Controller.params` recording the task and
the obstacles."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import baornn
from test_obstacles import TWO_LINK

MARGIN = 0.05
PILLAR = baornn.Capsule([1.1, 0.0, 0.0], [1.1, 0.0, 2.5], 0.05)
SMALL = {"pso": {"swarm_size": 8, "iterations": 4}}


@pytest.fixture(scope="module")
def circle():
    return baornn.paper_trajectories()["circle"]


def test_run_clearance_is_the_clearance_of_each_returned_state(robot, circle):
    run = baornn.track(robot, circle, duration=1.0, preset="paper", obstacles=[PILLAR],
                       clearance=MARGIN)
    c = run.clearance
    assert c.shape == (len(run),) and c.dtype == np.float64
    assert np.all(np.isfinite(c))
    expected = [robot.clearance(s, [PILLAR]) for s in run.states]
    np.testing.assert_array_equal(c, expected)
    assert c.min() >= MARGIN - 1e-12
    # Without obstacles there is nothing to measure against.
    assert baornn.track(robot, circle, duration=0.1, preset="paper").clearance is None
    # track_many records it too, equal to track's.
    many = baornn.track_many(robot, circle, [0], duration=1.0, preset="paper",
                             obstacles=[PILLAR], clearance=MARGIN)
    np.testing.assert_array_equal(many[0].clearance, c)


def test_step_result_clearance(robot, circle):
    plain = baornn.Controller(robot, preset="paper")
    assert plain.step(circle(0.01)).clearance is None
    c = baornn.Controller(robot, preset="paper", obstacles=[PILLAR], clearance=MARGIN)
    res = c.step(circle(0.01))
    assert res.clearance == robot.clearance(res.state, [PILLAR])


def _approaching_sphere(k):
    """A ball that comes in from y = -0.6 m at 3 cm a tick and stops at (1.1, 0, 1) after 20
    ticks, where the arm tracking the paper's circle sweeps through it about 0.1 s later."""
    return baornn.Sphere([1.1, min(-0.6 + 0.03 * k, 0.0), 1.0], 0.1)


@pytest.mark.parametrize("solver", baornn.SOLVERS)
def test_a_sphere_moved_toward_the_arm_keeps_the_margin_every_tick(robot, circle, solver):
    kept = baornn.Controller(robot, solver=solver, preset="paper", obstacles=[],
                             clearance=MARGIN, **SMALL.get(solver, {}))
    free = baornn.Controller(robot, solver=solver, preset="paper", **SMALL.get(solver, {}))
    kept_c, free_c = [], []
    for k in range(80):
        sphere = _approaching_sphere(k)
        target = circle((k + 1) * 0.01)
        res = kept.step(target, obstacles=[sphere])
        assert kept.obstacles == [sphere]
        assert res.clearance == robot.clearance(res.state, [sphere])
        kept_c.append(res.clearance)
        free_c.append(robot.clearance(free.step(target).state, [sphere]))
    assert min(free_c) < 0.0, "the sphere must be in the unconstrained arm's way"
    assert min(kept_c) >= MARGIN - 1e-12
    assert kept.params["obstacles"] == [
        {"kind": "sphere", "center": [1.1, 0.0, 1.0], "radius": 0.1}]


def test_a_sphere_that_runs_into_the_arm_never_gets_closer_than_the_tick_started(robot, circle):
    """A ball dropped onto the arm: the constraint cannot keep the margin (the solvers do
    not retreat), but no tick ends closer than it started (with that tick's obstacles)."""
    c = baornn.Controller(robot, solver="dls", preset="paper", obstacles=[], clearance=MARGIN)
    below = 0
    for k in range(250):
        ball = baornn.Sphere([1.1, 0.0, max(2.0 - 0.005 * k, 0.9)], 0.1)
        start = robot.clearance(c.state, [ball])
        res = c.step(circle((k + 1) * 0.01), obstacles=[ball])
        assert res.clearance >= min(MARGIN, start) - 1e-12, k
        below += res.clearance < MARGIN
    assert below > 0, "the ball must reach the arm for this test to test anything"


def test_set_obstacles_moves_them_and_bad_input_changes_nothing(robot, circle):
    c = baornn.Controller(robot, preset="paper", obstacles=[PILLAR], clearance=MARGIN)
    c.step(circle(0.01))
    before = (c.obstacles, c.params, c.ticks, c.state.copy())
    with pytest.raises(ValueError, match="^obstacles: at most 16"):
        c.set_obstacles([PILLAR] * 17)
    with pytest.raises(TypeError, match=r"^obstacles\[1\]"):
        c.set_obstacles([PILLAR, 2.0])
    with pytest.raises(TypeError, match="^obstacles"):
        c.set_obstacles(3)
    with pytest.raises(ValueError, match="^clearance"):
        c.set_obstacles([PILLAR], clearance=-1.0)
    with pytest.raises(ValueError, match="^obstacles: at most 16"):
        c.step(circle(0.02), obstacles=[PILLAR] * 17)
    with pytest.raises(ValueError, match="^target"):
        c.step([np.nan, 0.0, 1.0], obstacles=[])
    after = (c.obstacles, c.params, c.ticks, c.state)
    assert after[:3] == before[:3]
    np.testing.assert_array_equal(after[3], before[3])
    # Moved: the next tick measures against the new place; the margin stays unless given.
    wall = baornn.HalfSpace([0.0, -1.0, 0.0], -0.8)
    c.set_obstacles([wall])
    assert c.obstacles == [wall] and c.params["clearance"] == MARGIN
    res = c.step(circle(0.02))
    assert res.clearance == robot.clearance(res.state, [wall])
    c.set_obstacles([wall], clearance=0.1)
    assert c.params["clearance"] == 0.1
    # Obstacles and margin also survive a reset (they are the controller's world, not state).
    c.reset()
    assert c.obstacles == [wall]


def test_set_obstacles_adds_the_constraint(robot, circle):
    c = baornn.Controller(robot, preset="paper")
    assert c.obstacles is None and c.params["obstacles"] is None
    c.set_obstacles([PILLAR], clearance=MARGIN)
    assert c.obstacles == [PILLAR] and c.params["clearance"] == MARGIN
    assert c.step(circle(0.01)).clearance is not None
    # The same ticks as a controller built with the obstacles.
    c.reset()
    built = baornn.Controller(robot, preset="paper", obstacles=[PILLAR], clearance=MARGIN)
    for k in range(40):
        np.testing.assert_array_equal(c.step(circle((k + 1) * 0.01)).state,
                                      built.step(circle((k + 1) * 0.01)).state)
    two = baornn.MobileManipulator.from_urdf(TWO_LINK, "l2", "base")
    other = baornn.Controller(two)
    with pytest.raises(ValueError, match="^obstacles: this robot has no collision model"):
        other.set_obstacles([PILLAR])
    assert other.obstacles is None


TASK_KEYS = ("task", "rotation_weight", "axis", "posture", "posture_weight", "base_weight",
             "max_duration", "obstacles", "clearance")


def test_params_record_the_task_and_the_obstacles(robot, circle):
    default = baornn.Controller(robot).params
    assert {k: default[k] for k in TASK_KEYS} == {
        "task": "position", "rotation_weight": 0.5, "axis": [0.0, 0.0, 1.0], "posture": None,
        "posture_weight": 0.0, "base_weight": 0.0, "max_duration": None, "obstacles": None,
        "clearance": None}
    posture = [0.1, 0.2, 0.0, -1.0, 0.0, 0.5, 0.0]
    box = baornn.Box([1.0, 0.0, 0.825], [0.3, 0.3, 0.025])
    kwargs = dict(task="axis", rotation_weight=0.25, axis=[1, 0, 0], posture=posture,
                  posture_weight=0.01, base_weight=0.3, max_duration=0.5,
                  obstacles=[PILLAR, box, baornn.HalfSpace([0, 0, 1], 0.0),
                             baornn.Sphere([2, 2, 2], 0.1)],
                  clearance=0.02)
    down = circle.with_rotation(np.diag([1.0, -1.0, -1.0]))
    for solver in baornn.SOLVERS:
        run = baornn.track(robot, down, duration=0.05, solver=solver, **kwargs,
                           **SMALL.get(solver, {}))
        p = run.params
        assert p["task"] == "axis" and p["rotation_weight"] == 0.25
        assert p["axis"] == [1.0, 0.0, 0.0] and p["posture"] == posture
        assert p["posture_weight"] == 0.01 and p["base_weight"] == 0.3
        assert p["max_duration"] == pytest.approx(0.5, abs=1e-9)
        assert p["clearance"] == 0.02
        assert [o["kind"] for o in p["obstacles"]] == ["capsule", "box", "half_space", "sphere"]
        assert p["obstacles"][1] == {"kind": "box", "center": [1.0, 0.0, 0.825],
                                     "half_extents": [0.3, 0.3, 0.025],
                                     "rotation": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                                                  [0.0, 0.0, 1.0]]}
        # Plain values: the dict goes to JSON, and the Controller reports the same.
        assert json.loads(json.dumps(p)) == p
        ctrl = baornn.Controller(robot, solver=solver, **kwargs, **SMALL.get(solver, {}))
        assert ctrl.params == p
        # A RunRecord (what a worker sends back) carries params and clearance through pickle.
        rec = pickle.loads(pickle.dumps(baornn.RunRecord(run)))
        assert rec.params == p
        np.testing.assert_array_equal(rec.clearance, run.clearance)


def test_params_obstacles_rebuild_the_shapes(robot):
    """The `Run.params` dicts are the constructors' arguments: plot draws from them."""
    from baornn import plot

    shapes = [PILLAR, baornn.Box([0, 0, 1], [0.1, 0.2, 0.3],
                                 [[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
              baornn.HalfSpace([0, 0, 1], 0.0), baornn.Sphere([1, 2, 3], 0.5)]
    params = baornn.Controller(robot, obstacles=shapes).params
    assert [plot.as_obstacle(d) for d in params["obstacles"]] == shapes


def test_dls_velocity_damper_is_set_from_python(robot, circle):
    """`influence_distance` and `damper_gain` reach DLS's damper: 0 turns it off (the step
    halving alone, which stops at the pillar), the defaults slide round it; both keep the
    margin, and the run records them. Bad values raise and name the keyword."""
    kw = dict(duration=6.0, solver="dls", obstacles=[PILLAR], clearance=MARGIN)
    damped = baornn.track(robot, circle, **kw)
    halving = baornn.track(robot, circle, influence_distance=0.0, **kw)
    assert damped.params["influence_distance"] == 0.2 and damped.params["damper_gain"] == 0.3
    assert halving.params["influence_distance"] == 0.0
    # Under the default acceleration limits the clearance rule tests the way to a stop at
    # a few states, not between them: 49.9 mm at the closest, hence the 1 mm allowance.
    for run in (damped, halving):
        assert run.clearance.min() >= MARGIN - 1e-3
    settled = slice(200, None)
    assert damped.position_error[settled].mean() < 0.5 * halving.position_error[settled].mean()
    gentle = baornn.track(robot, circle, damper_gain=0.1, **kw)
    assert gentle.params["damper_gain"] == 0.1
    assert not np.array_equal(gentle.states, damped.states)
    for bad in ({"influence_distance": -0.1}, {"damper_gain": 0.0},
                {"damper_gain": float("nan")}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            baornn.track(robot, circle, **bad, **kw)
