"""Acceleration limits from Python: a step target 0.5 m away tracked within the limits, the
velocity a tick starts from (initial, measured, reset), the run's accelerations, the
velocity plot, and bad input (ValueError naming the argument, nothing changed). The jerk
limit: the acceleration flips it removes on the paper circle, the accelerations a
Controller keeps, and its bad input."""

from __future__ import annotations

import numpy as np
import pytest

import baornn
from baornn import plot

NAN = float("nan")
A, ALPHA, TS = 2.0, 5.0, 0.01


@pytest.fixture(scope="module")
def robot():
    return baornn.iiwa14()


def step_target(robot, offset=(0.3, -0.4, 0.0)):
    target = robot.forward(robot.home()) + np.asarray(offset)
    return target, baornn.Trajectory.from_samples([0.0, 100.0], [target, target])


@pytest.mark.parametrize("solver,iterations", [("baornn", 8), ("pso", 4), ("dls", 4)])
def test_a_step_target_is_reached_within_the_limits(robot, solver, iterations):
    target, path = step_target(robot)
    assert np.linalg.norm(target - robot.forward(robot.home())) == pytest.approx(0.5)
    kw = dict(solver=solver, iterations=iterations, duration=6.0, seed=1)
    if solver == "pso":
        kw["swarm_size"] = 8
    run = baornn.track(robot, path, joint_acceleration=A, wheel_acceleration=ALPHA, **kw)
    # Every tick: |Δθ̇| ≤ a·Ts and |Δφ̇| ≤ α·Ts (the first against rest).
    assert np.abs(run.joint_acceleration).max() <= A * (1 + 1e-6)
    assert np.abs(run.wheel_acceleration).max() <= ALPHA * (1 + 1e-6)
    dq = np.diff(np.vstack([np.zeros(robot.dof), run.joint_velocities]), axis=0)
    np.testing.assert_allclose(dq / TS, run.joint_acceleration, atol=1e-9)
    # And the arm gets there.
    assert run.position_error[-100:].mean() < 1e-2
    free = baornn.track(robot, path, **kw)
    assert np.abs(free.joint_acceleration).max() > 2 * A


def test_per_joint_limits_and_an_initial_velocity(robot):
    _, path = step_target(robot)
    limits = np.linspace(1.0, 4.0, robot.dof)
    v0 = np.array([1.0, 0.5] + [0.1] * robot.dof)  # wheels, then joints
    run = baornn.track(robot, path, duration=0.5, solver="dls", joint_acceleration=limits,
                       wheel_acceleration=ALPHA, initial_velocity=v0)
    assert np.all(np.abs(run.joint_acceleration) <= limits * (1 + 1e-6))
    # The first tick starts from v0, not from rest.
    np.testing.assert_allclose(
        run.joint_velocities[0], v0[2:] + TS * run.joint_acceleration[0], atol=1e-9)
    assert np.all(np.abs(run.wheel_speeds[0] - v0[:2]) <= ALPHA * TS + 1e-9)
    assert run.params["joint_acceleration"] == pytest.approx(list(limits))
    assert run.params["wheel_acceleration"] == ALPHA


def test_controller_feeds_the_last_command_or_the_measured_velocity(robot):
    target, path = step_target(robot)
    kw = dict(solver="dls", iterations=4, joint_acceleration=A, wheel_acceleration=ALPHA)
    c = baornn.Controller(robot, **kw)
    np.testing.assert_array_equal(c.velocity, np.zeros(2 + robot.dof))
    run = baornn.track(robot, path, duration=0.3, **kw)
    for k in range(len(run)):
        r = c.step(path((k + 1) * TS))
        np.testing.assert_array_equal(r.state, run.states[k])
    np.testing.assert_array_equal(c.velocity[2:], run.joint_velocities[-1])
    np.testing.assert_array_equal(c.velocity[:2], run.wheel_speeds[-1])
    # A measured velocity: the limits refer to it.
    measured = np.zeros(robot.dof)
    measured[1] = 0.4
    before = c.state
    r = c.step(target, state=before, velocity=measured)
    assert np.all(np.abs(r.joint_velocities - measured) <= A * TS + 1e-9)
    assert np.all(np.abs(r.wheel_speeds) <= ALPHA * TS + 1e-9)  # wheels given at rest
    c.reset()
    np.testing.assert_array_equal(c.velocity, np.zeros(2 + robot.dof))
    first = c.step(path(TS))
    np.testing.assert_array_equal(first.state, run.states[0])


def test_track_many_takes_the_limits(robot):
    _, path = step_target(robot)
    runs = baornn.track_many(robot, path, [1, 2], duration=0.3, joint_acceleration=A,
                             wheel_acceleration=ALPHA)
    for run in runs:
        assert np.abs(run.joint_acceleration).max() <= A * (1 + 1e-6)
        assert np.abs(run.wheel_acceleration).max() <= ALPHA * (1 + 1e-6)


def test_fixed_and_omni_bases(robot):
    for base in (baornn.FixedBase(), baornn.OmniBase(0.8, 0.6, 1.2)):
        arm = baornn.iiwa14(base=base)
        _, path = step_target(arm, (0.3, 0.0, -0.4))
        run = baornn.track(arm, path, duration=0.5, solver="dls", joint_acceleration=A,
                           wheel_acceleration=ALPHA)
        assert np.abs(run.joint_acceleration).max() <= A * (1 + 1e-6)
        k = run.base_command.shape[1]
        assert run.base_acceleration.shape == (len(run), k)
        if k:
            assert np.abs(run.base_acceleration).max() <= ALPHA * (1 + 1e-6)
        with pytest.raises(ValueError, match="wheel_acceleration"):
            run.wheel_acceleration  # noqa: B018


@pytest.mark.parametrize("kw,name", [
    (dict(joint_acceleration=-1.0), "joint_acceleration"),
    (dict(joint_acceleration=NAN), "joint_acceleration"),
    (dict(joint_acceleration=0.0), "joint_acceleration"),
    (dict(joint_acceleration=[1.0, 2.0]), "joint_acceleration"),
    (dict(joint_acceleration=[1.0] * 6 + [NAN]), "joint_acceleration"),
    (dict(wheel_acceleration=-2.0), "wheel_acceleration"),
    (dict(wheel_acceleration=NAN), "wheel_acceleration"),
    (dict(initial_velocity=[0.0] * 5), "initial_velocity"),
    (dict(initial_velocity=[NAN] * 7), "initial_velocity"),
])
def test_bad_limits_are_value_errors(robot, kw, name):
    _, path = step_target(robot)
    with pytest.raises(ValueError, match=name):
        baornn.track(robot, path, duration=0.1, **kw)
    with pytest.raises(ValueError, match=name):
        baornn.Controller(robot, **kw)


def test_a_bad_measured_velocity_changes_nothing(robot):
    c = baornn.Controller(robot, solver="dls", joint_acceleration=A)
    target, _ = step_target(robot)
    c.step(target)
    state, velocity, ticks = c.state, c.velocity, c.ticks
    for bad in ([0.0] * 4, [NAN] * robot.dof, "fast"):
        with pytest.raises((ValueError, TypeError), match="velocity"):
            c.step(target, velocity=bad)
    np.testing.assert_array_equal(c.state, state)
    np.testing.assert_array_equal(c.velocity, velocity)
    assert c.ticks == ticks


def test_the_velocity_plot_draws(robot, tmp_path):
    _, path = step_target(robot)
    run = baornn.track(robot, path, duration=0.5, solver="dls", joint_acceleration=A,
                       wheel_acceleration=ALPHA)
    fig = plot.velocities(run)
    axes = fig.get_axes()
    assert len(axes) == 4
    # Seven joint traces and the dotted limits ±a on the acceleration panel.
    assert len(axes[0].get_lines()) == robot.dof
    limits = sorted(line.get_ydata()[0] for line in axes[1].get_lines()[robot.dof:])
    assert limits == [-A, A]
    fig.savefig(tmp_path / "v.png")
    fixed = baornn.track(baornn.iiwa14(base=baornn.FixedBase()), path, duration=0.2,
                         solver="dls")
    assert len(plot.velocities(fixed).get_axes()) == 2


# --- the jerk limit ---------------------------------------------------------------------------

#: j = 0.25·2·a_max/Ts = 100 rad/s³: j·Ts = a_max/2, a full flip of 2·a_max takes 4 ticks.
JERK = 0.25 * 2 * A / TS


def flips_and_excess(run, jerk=None):
    """Settled ticks (t >= 2 s) where some joint's acceleration changes by >= 1.9·a_max from
    the tick before, and those where it changes by more than jerk·Ts."""
    acc = run.joint_acceleration
    change = np.abs(np.diff(np.vstack([np.zeros(acc.shape[1]), acc]), axis=0))
    settled = run.t >= 2.0 - 1e-9
    flips = int((change[settled] >= 1.9 * A).any(axis=1).sum())
    excess = None if jerk is None else int(
        (change[settled] > jerk * TS * (1 + 1e-9)).any(axis=1).sum())
    return flips, excess


@pytest.mark.parametrize("solver,flips,limit", [
    # Measured over 1801 settled ticks, seed 0: without the jerk limit BAORNN 799 and DLS
    # 288 flips; with it 0 and 0, and 0 and 0 ticks beyond j·Ts (DLS used to have 1 and 6,
    # braking towards a position limit, where the hard limit wins).
    ("baornn", 799, (0, 0)),
    ("dls", 288, (1, 6)),
])
def test_a_jerk_limit_removes_the_acceleration_flips(robot, solver, flips, limit):
    path = baornn.paper_trajectories()["circle"]
    # The wheels unlimited, as measured (the default wheel limit is not the subject here).
    kw = dict(duration=20.0, solver=solver, seed=0, joint_acceleration=A,
              wheel_acceleration=float("inf"))
    assert flips_and_excess(baornn.track(robot, path, **kw)) == (flips, None)
    run = baornn.track(robot, path, joint_jerk=JERK, **kw)
    got_flips, excess = flips_and_excess(run, JERK)
    assert got_flips <= limit[0] and excess <= limit[1], (got_flips, excess)
    assert np.abs(run.joint_acceleration).max() <= A * (1 + 1e-6)
    assert run.params["joint_jerk"] == [JERK]
    # Tracking holds (settled mean 4.8 mm for BAORNN, 10.0 mm for DLS; 4.7 and 10.1 without).
    assert run.position_error[run.t >= 2.0].mean() < 0.03


def test_a_controller_keeps_the_last_accelerations(robot):
    path = baornn.paper_trajectories()["circle"]
    kw = dict(solver="dls", joint_acceleration=A, joint_jerk=[JERK] * robot.dof)
    run = baornn.track(robot, path, duration=0.3, **kw)
    c = baornn.Controller(robot, **kw)
    np.testing.assert_array_equal(c.acceleration, np.zeros(robot.dof))
    for k in range(len(run.t)):
        res = c.step(path(run.t[k]))
        np.testing.assert_array_equal(res.state, run.states[k])
        np.testing.assert_array_equal(c.acceleration, res.joint_accelerations)
    # A measured velocity keeps the last accelerations; acceleration= replaces them.
    last = c.acceleration
    target = path(run.t[-1] + TS)
    res = c.step(target, velocity=c.velocity)
    assert np.all(np.abs(res.joint_accelerations - last) <= JERK * TS + 1e-9)
    res = c.step(target, velocity=np.zeros(robot.dof), acceleration=np.zeros(robot.dof))
    assert np.all(np.abs(res.joint_accelerations) <= JERK * TS + 1e-9)
    c.reset()
    np.testing.assert_array_equal(c.acceleration, np.zeros(robot.dof))


def test_a_bad_previous_acceleration_changes_nothing(robot):
    c = baornn.Controller(robot, solver="dls", joint_acceleration=A, joint_jerk=JERK)
    target, _ = step_target(robot)
    c.step(target)
    state, acceleration, ticks = c.state, c.acceleration, c.ticks
    for bad in ([0.0] * 4, [NAN] * robot.dof, "fast"):
        with pytest.raises((ValueError, TypeError), match="acceleration"):
            c.step(target, acceleration=bad)
    np.testing.assert_array_equal(c.state, state)
    np.testing.assert_array_equal(c.acceleration, acceleration)
    assert c.ticks == ticks


@pytest.mark.parametrize("kw,message", [
    (dict(joint_jerk=100.0, preset="paper"), "needs finite joint_acceleration"),
    (dict(joint_jerk=100.0, joint_acceleration=float("inf"),
          wheel_acceleration=float("inf")), "needs finite joint_acceleration"),
    (dict(joint_acceleration=A, joint_jerk=0.0), "> 0"),
    (dict(joint_acceleration=A, joint_jerk=-1.0), "> 0"),
    (dict(joint_acceleration=A, joint_jerk=NAN), "> 0"),
    (dict(joint_acceleration=A, joint_jerk=[1.0, 2.0]), "one per joint"),
])
def test_bad_jerk_limits_are_value_errors(robot, kw, message):
    _, path = step_target(robot)
    with pytest.raises(ValueError, match=f"joint_jerk: .*{message}"):
        baornn.track(robot, path, duration=0.1, **kw)
    with pytest.raises(ValueError, match=f"joint_jerk: .*{message}"):
        baornn.Controller(robot, **kw)


def test_pso_follows_the_target_velocity(robot):
    # track gives each target its velocity over the tick from the target before (zero at the
    # first), as Controller.step estimates it; a Controller loop that passes the same
    # target_velocity= reproduces it, and one that passes zero (a target at rest, the
    # stopping rule) does not. Under the defaults PSO tracks the circle at 0.76 mm with it
    # and 10.3 mm without (crates/baornn-core/tests/acceleration.rs).
    path = baornn.paper_trajectories()["circle"]
    run = baornn.track(robot, path, 0.5, solver="pso", seed=0)
    given = baornn.Controller(robot, solver="pso", seed=0)
    still = baornn.Controller(robot, solver="pso", seed=0)
    differs = False
    for k, t in enumerate(run.t):
        velocity = (path(t) - path(t - TS)) / TS if k else np.zeros(3)
        res = given.step(path(t), target_velocity=velocity)
        np.testing.assert_array_equal(res.state, run.states[k])
        differs |= not np.array_equal(still.step(path(t), target_velocity=np.zeros(3)).state,
                                      run.states[k])
    assert differs
    with pytest.raises(ValueError, match="target_velocity"):
        given.step(path(0.6), target_velocity=[float("nan"), 0.0, 0.0])
