"""Pose and tool-axis tasks, the closed loop with a measured state, commands and status."""

from __future__ import annotations

import numpy as np
import pytest

import baornn

DOWN = np.diag([1.0, -1.0, -1.0])  # the tool's z axis pointing down
NOMINAL = [0.0, 1.3, -1.7, -0.3, -2.2, -0.4, 0.6]


@pytest.fixture(scope="module")
def robot():
    return baornn.iiwa14()


@pytest.fixture(scope="module")
def circle_down():
    return baornn.paper_trajectories()["circle"].with_rotation(DOWN)

# The kinematic controller's accuracy, without the default acceleration limits (they cost
# accuracy: docs/limits-and-commands.md gives the figures with them).
UNLIMITED = dict(joint_acceleration=float("inf"), wheel_acceleration=float("inf"))


def settled(values, ts=0.01, settle=2.0):
    return np.asarray(values)[int(round(settle / ts)) - 1 :]


def test_dls_tracks_the_pose_with_the_tool_down(robot, circle_down):
    run = baornn.track(robot, circle_down, solver="dls", iterations=2, task="pose",
                       posture=NOMINAL, posture_weight=0.05, **UNLIMITED)
    assert settled(run.position_error).mean() <= 1e-4
    assert settled(run.rotation_error).mean() <= 1e-3
    assert run.tip_rotation.shape == (len(run.position_error), 3, 3)
    # rotation_error is the angle of R_targetᵀR, recomputed here from tip_rotation.
    rel = np.einsum("ji,njk->nik", DOWN, run.tip_rotation)
    angle = np.arccos(np.clip((np.trace(rel, axis1=1, axis2=2) - 1) / 2, -1, 1))
    np.testing.assert_allclose(angle[-500:], run.rotation_error[-500:], atol=1e-7)
    assert run.joint_velocities.shape == (len(run.position_error), 7)
    assert set(run.status) <= {"converged", "improved", "no_progress"}


def test_dls_aligns_the_tool_axis(robot, circle_down):
    run = baornn.track(robot, circle_down, solver="dls", iterations=2, task="axis",
                       axis=[0, 0, 1], posture=NOMINAL, posture_weight=0.05, **UNLIMITED)
    assert settled(run.rotation_error).max() <= 1e-3
    axes = run.tip_rotation[:, :, 2]
    cos = settled(axes @ np.array([0.0, 0.0, -1.0]))
    assert np.arccos(np.clip(cos, -1, 1)).max() <= 1e-3


def test_position_task_with_default_weights_is_the_old_objective(robot):
    path = baornn.paper_trajectories()["circle"]
    a = baornn.track(robot, path, duration=2.0, seed=4, preset="paper")
    b = baornn.track(robot, path, duration=2.0, seed=4, preset="paper", task="position")
    c = baornn.track(robot, path.with_rotation(DOWN), duration=2.0, seed=4, preset="paper",
                     task="position", rotation_weight=3.0)
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.states, c.states)
    np.testing.assert_array_equal(a.position_error, c.position_error)


#: Every KICK ticks the measured cart jumps 2 cm along x (a wheel slip): further than the
#: cart moves in one tick (1 cm), so a controller that ignored `state=` and went on from its
#: own state would land far from the measurement.
KICK = 1000
NOISE = 1e-4  # rad or m, per entry
#: Bounds on the closed loop's tip error under that noise, m: measured 0.021 (mean) and
#: 0.23 (max) with seed 7 and noise seed 1. BAORNN's random search settles at sub-mm
#: noise-free; with every entry of the measurement noisy it wanders a few mm, and once
#: (around t = 45 s) leaves the circle by 0.2 m for a second before coming back.
CLOSED_LOOP_MEAN = 0.03
CLOSED_LOOP_MAX = 0.3


def _closed_loop(robot, seed, noise_seed, ticks=10_000, measure=True):
    """(measured, commanded) states of a closed loop on the circle: each tick measures the
    last commanded state with noise (and a kick every KICK ticks) and steps from it."""
    rng = np.random.default_rng(noise_seed)
    c = baornn.Controller(robot, solver="baornn", seed=seed, **UNLIMITED)
    lower, upper = robot.lower, robot.upper
    path = baornn.paper_trajectories()["circle"]
    last = robot.home()
    measured = np.empty((ticks, len(last)))
    out = np.empty((ticks, len(last)))
    for k in range(ticks):
        m = last + rng.normal(0.0, NOISE, size=last.shape)
        if k > 0 and k % KICK == 0:
            m[0] += 0.02
        m[3:] = np.clip(m[3:], lower, upper)
        r = c.step(path((k + 1) * 0.01), state=m if measure else None)
        last = r.state
        measured[k], out[k] = m, last
    return measured, out


def test_closed_loop_with_a_measured_state(robot):
    measured, a = _closed_loop(robot, seed=7, noise_seed=1)
    _, b = _closed_loop(robot, seed=7, noise_seed=1)
    np.testing.assert_array_equal(a, b)
    assert np.isfinite(a).all()
    # Each tick starts from the measurement: the step from it keeps the joint velocity limits
    # and the cart's top speed (r·phi_max·ts = 1 cm here), kicks included.
    ts = 0.01
    joint_step = np.abs(a[:, 3:] - measured[:, 3:])
    assert (joint_step <= robot.max_velocity * ts + 1e-9).all(), joint_step.max(axis=0)
    cart = robot.cart
    planar = np.hypot(*(a[:, :2] - measured[:, :2]).T)
    assert planar.max() <= cart.r * cart.phi_max * ts + 1e-9, planar.max()
    # The tracking error under 1e-4 noise, away from the kicks (the 100 ticks after each
    # one) and after the 2 s settling.
    path = baornn.paper_trajectories()["circle"]
    t = (np.arange(len(a)) + 1) * ts
    err = np.linalg.norm(robot.forward(a) - path(t), axis=1)
    k = np.arange(len(a))
    calm = (k >= 200) & ((k % KICK) >= 100)
    print(f"closed loop: mean {err[calm].mean():.2e} m, max {err[calm].max():.2e} m, "
          f"max after a kick {err.max():.2e} m")
    assert err[calm].mean() <= CLOSED_LOOP_MEAN and err[calm].max() <= CLOSED_LOOP_MAX
    # The random stream continues with state=: two steps from the same measured state toward
    # the same target draw different directions.
    c = baornn.Controller(robot, solver="baornn", seed=7, **UNLIMITED)
    home, target = robot.home(), [1.0, 0.0, 1.0]
    s1, s2, s3 = (c.step(target, state=home).state - home for _ in range(3))
    assert not np.array_equal(s1, s2) and not np.array_equal(s2, s3)
    d1, d2 = s1 / np.linalg.norm(s1), s2 / np.linalg.norm(s2)
    assert abs(d1 @ d2) < 1 - 1e-6


def test_reset_reseeds_only_when_asked(robot):
    c = baornn.Controller(robot, solver="baornn", seed=5)
    home, target = robot.home(), [1.0, 0.0, 1.0]
    first = c.step(target).state
    c.reset(home)  # a state: no reseed, the stream continues
    assert not np.array_equal(c.step(target).state, first)
    c.reset(home, seed=5)
    np.testing.assert_array_equal(c.step(target).state, first)
    c.reset()  # no arguments: back to the configured seed, as before
    np.testing.assert_array_equal(c.step(target).state, first)


def test_step_reports_commands_and_status(robot):
    c = baornn.Controller(robot, solver="dls", iterations=3)
    home = robot.home()
    r = c.step(robot.forward(home), rotation=np.eye(3))
    assert r.status == "converged"
    far = c.step([30.0, 0.0, 1.0])
    np.testing.assert_allclose(far.joint_velocities, (far.state[3:] - r.state[3:]) / 0.01)
    assert far.status in {"improved", "no_progress"}
    assert set(far.active_limits) <= {"joint_position", "joint_velocity", "base_saturation"}
    b = baornn.Controller(robot, solver="baornn", iterations=50, max_evaluations=10)
    assert b.step([30.0, 0.0, 1.0]).status == "evaluation_budget"
    t = baornn.Controller(robot, solver="baornn", iterations=10**6, max_duration=1e-6)
    out = t.step([30.0, 0.0, 1.0])
    assert out.status == "time_budget" and out.iterations < 10**6


def test_pose_controller(robot):
    c = baornn.Controller(robot, solver="dls", iterations=2, task="pose",
                          posture=NOMINAL, posture_weight=0.05, **UNLIMITED)
    path = baornn.paper_trajectories()["circle"]
    for k in range(400):
        r = c.step(path((k + 1) * 0.01), rotation=DOWN)
    tip = robot.forward_pose(r.state)
    assert np.linalg.norm(tip[:3, 3] - path(4.0)) < 1e-3
    assert np.abs(tip[:3, :3] - DOWN).max() < 1e-2
    with pytest.raises(ValueError, match="rotation"):
        c.step([1.0, 0.0, 1.0])  # the pose task needs a rotation


def test_jacobian_matches_finite_differences(robot):
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(20):
        s = robot.home()
        s[:3] = rng.uniform(-2, 2, 3)
        s[3:] = rng.uniform(-1.5, 1.5, 7) * 0.8
        j = robot.jacobian(s)
        assert j.shape == (6, 9)
        for k in range(7):
            p, m = s.copy(), s.copy()
            p[3 + k] += h
            m[3 + k] -= h
            tp, tm = robot.forward_pose(p), robot.forward_pose(m)
            np.testing.assert_allclose((tp[:3, 3] - tm[:3, 3]) / (2 * h), j[:3, 2 + k], atol=1e-6)
            d = tp[:3, :3] @ tm[:3, :3].T
            w = np.array([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]]) / 2
            np.testing.assert_allclose(w / (2 * h), j[3:, 2 + k], atol=1e-5)
    # The wheel columns turn the tip about world z only.
    np.testing.assert_array_equal(j[3:5, :2], 0.0)


def test_sampled_rotations_are_slerped():
    half = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90° about z
    tr = baornn.Trajectory.from_samples([0.0, 1.0], [[0, 0, 0], [1, 0, 0]],
                                        rotations=np.stack([np.eye(3), half]))
    mid = tr.rotation(0.5)
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    np.testing.assert_allclose(mid, [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-12)
    assert baornn.paper_trajectories()["circle"].rotation(1.0) is None


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(task="spline"), "task"),
        (dict(rotation_weight=-1.0), "rotation_weight"),
        (dict(base_weight=float("nan")), "base_weight"),
        (dict(posture=[0.0] * 3, posture_weight=0.1), "posture"),
        (dict(posture_weight=0.1), "posture_weight"),
        (dict(axis=[0.0, 0.0, 0.0]), "axis"),
        (dict(max_duration=0.0), "max_duration"),
    ],
)
def test_bad_task_arguments_are_value_errors(robot, kwargs, name):
    with pytest.raises(ValueError, match=f"^{name}"):
        baornn.Controller(robot, **kwargs)


def test_bad_step_input_changes_nothing(robot):
    c = baornn.Controller(robot, solver="baornn", seed=1, task="pose")
    before = c.state.copy()
    skew = np.eye(3)
    skew[0, 1] = 1e-5
    bad = [
        dict(target=[1.0, 0.0, 1.0], rotation=skew),
        dict(target=[1.0, 0.0, 1.0], rotation=np.full((3, 3), np.nan)),
        dict(target=[1.0, 0.0, 1.0], rotation=np.eye(2)),
        dict(target=[1.0, 0.0, 1.0], rotation=np.diag([1.0, 1.0, -1.0])),
        dict(target=[np.nan, 0.0, 1.0], rotation=np.eye(3)),
        dict(target=[1.0, 0.0, 1.0], rotation=np.eye(3), state=before[:5]),
    ]
    for kw in bad:
        with pytest.raises(ValueError):
            c.step(**kw)
        np.testing.assert_array_equal(c.state, before)
    # Nothing consumed from the random stream either.
    fresh = baornn.Controller(robot, solver="baornn", seed=1, task="pose")
    np.testing.assert_array_equal(c.step([1.0, 0.0, 1.0], rotation=np.eye(3)).state,
                                  fresh.step([1.0, 0.0, 1.0], rotation=np.eye(3)).state)
    with pytest.raises(ValueError, match="rotations"):
        baornn.Trajectory.from_samples([0.0, 1.0], [[0, 0, 0], [1, 0, 0]],
                                       rotations=np.stack([np.eye(3), skew]))
    with pytest.raises(ValueError, match="rotation"):
        baornn.paper_trajectories()["circle"].with_rotation(skew)
