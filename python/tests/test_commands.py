"""Commands a servo can use (StepResult velocities, accelerations and sample) and the
stalled status."""

import numpy as np
import pytest

import baornn


def _controller():
    robot = baornn.iiwa14()
    return robot, baornn.Controller(
        robot, solver="dls", joint_acceleration=10.0, wheel_acceleration=20.0
    )


def test_samples_land_on_the_state_and_integrate():
    robot, ctl = _controller()
    path = baornn.paper_trajectories()["circle"]
    m = robot.dof
    before = np.zeros(m)
    for k in range(100):
        start = ctl.state.copy()
        res = ctl.step(path((k + 1) * ctl.ts))
        np.testing.assert_array_equal(res.sample(ctl.ts)["state"], res.state)
        np.testing.assert_array_equal(res.sample(0.0)["state"][3:], start[3:])
        np.testing.assert_allclose(res.sample(0.0)["joint_velocities"], before, atol=1e-12)
        t = np.linspace(0.0, ctl.ts, 2001)
        v = np.array([res.sample(x)["joint_velocities"] for x in t])
        moved = np.trapezoid(v, t, axis=0)
        np.testing.assert_allclose(moved, res.state[3:] - start[3:], atol=1e-9)
        assert np.all(np.abs(res.joint_accelerations) <= 10.0 * (1 + 1e-9))
        before = res.joint_velocities_end
    with pytest.raises(ValueError, match="t"):
        res.sample(2 * ctl.ts)


def test_a_target_out_of_reach_is_stalled():
    # A fixed-base arm chasing a target that runs out of its reach at 0.5 m/s.
    robot = baornn.iiwa14(base=baornn.FixedBase())
    ctl = baornn.Controller(robot, solver="dls")
    tip = ctl.tip.copy()
    results = [ctl.step(tip + np.array([0.5 * (k + 1) * ctl.ts, 0.0, 0.0])) for k in range(600)]
    stalled = [r for r in results if r.stalled]
    assert stalled and all(r.status == "stalled" for r in stalled)
    assert not results[0].stalled


def test_the_stall_window_is_configurable():
    # The same chase: a longer window reports the stall later, a floor above the error never.
    robot = baornn.iiwa14(base=baornn.FixedBase())
    first = {}
    for ticks in (25, 100):
        ctl = baornn.Controller(robot, solver="dls", stall_ticks=ticks)
        assert ctl.params["stall_ticks"] == ticks and ctl.params["stall_floor"] == 0.005
        tip = ctl.tip.copy()
        flags = [ctl.step(tip + np.array([0.5 * (k + 1) * ctl.ts, 0.0, 0.0])).stalled
                 for k in range(600)]
        first[ticks] = flags.index(True)
    # At least the 75 ticks between the windows (DLS keeps gaining on the target a while).
    assert first[100] - first[25] >= 75, first
    ctl = baornn.Controller(robot, solver="dls", stall_floor=100.0)
    tip = ctl.tip.copy()
    assert not any(ctl.step(tip + np.array([0.5 * (k + 1) * ctl.ts, 0.0, 0.0])).stalled
                   for k in range(600))
    run = baornn.track(robot, baornn.Trajectory.from_samples([0, 6], [tip, tip + [3.0, 0, 0]]),
                       duration=6.0, solver="dls", stall_ticks=100)
    assert run.stalled.any() and run.stalled.argmax() >= 100
    for bad, name in (({"stall_ticks": 0}, "stall_ticks"), ({"stall_floor": -1.0}, "stall_floor"),
                      ({"stall_floor": float("nan")}, "stall_floor")):
        with pytest.raises(ValueError, match=name):
            baornn.Controller(robot, solver="dls", **bad)
