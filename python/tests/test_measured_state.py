"""Measured states: one admission rule at every entry point (`Controller(state=)`,
`step(state=)`, `reset(state=)`, `track(state=)`, `track_many(state=)`): a joint within
`state_tolerance` of a limit is clamped onto it, further out is a `ValueError` naming the
joint, its value, the limit and the tolerance; the heading is wrapped to (-pi, pi]."""

from __future__ import annotations

import math

import numpy as np
import pytest

import baornn

TARGET = [0.6, 0.1, 0.9]


def _past_upper(robot, joint, by):
    state = robot.home()
    state[3 + joint] = robot.upper[joint] + by
    return state


@pytest.fixture
def iiwa():
    return baornn.iiwa14()


def _entry_points(robot, state, **kw):
    """Every entry point that takes a measured state, each called with `state`."""
    path = baornn.paper_trajectories()["circle"]
    return {
        "Controller": lambda: baornn.Controller(robot, state=state, **kw).state,
        "step": lambda: baornn.Controller(robot, **kw).step(TARGET, state=state).state,
        "reset": lambda: _reset(robot, state, **kw),
        "track": lambda: baornn.track(robot, path, duration=0.01, state=state, **kw).initial_state,
        "track_many": lambda: baornn.track_many(
            robot, path, [0], duration=0.01, state=state, **kw
        )[0].initial_state,
    }


def _reset(robot, state, **kw):
    c = baornn.Controller(robot, **kw)
    c.reset(state=state)
    return c.state


def test_step_admits_a_joint_1e_9_past_its_limit_and_clamps_it(iiwa):
    state = _past_upper(iiwa, 3, 1e-9)
    c = baornn.Controller(iiwa, solver="dls")
    r = c.step(TARGET, state=state)
    # The tick started from the clamped state: the joint velocity of joint 4 is measured
    # from the limit, so the new joint 4 is within its limit.
    assert r.state[6] <= iiwa.upper[3]
    # The same tick from the clamped state, bit for bit.
    clamped = state.copy()
    clamped[6] = iiwa.upper[3]
    again = baornn.Controller(iiwa, solver="dls").step(TARGET, state=clamped)
    np.testing.assert_array_equal(r.state, again.state)


def test_step_refuses_0_1_rad_past_naming_iiwa_joint_4(iiwa):
    state = _past_upper(iiwa, 3, 0.1)
    c = baornn.Controller(iiwa)
    before = c.state.copy()
    with pytest.raises(ValueError) as info:
        c.step(TARGET, state=state)
    message = str(info.value)
    assert "iiwa_joint_4" in message
    assert f"{state[6]}" in message  # its value
    assert f"{iiwa.upper[3]}" in message  # the limit
    assert "upper" in message and "1e-6" in message  # which limit, the tolerance
    assert "state_tolerance=" in message and "clamp" in message  # what to do
    assert c.ticks == 0
    np.testing.assert_array_equal(c.state, before)


@pytest.mark.parametrize("where", ["Controller", "step", "reset", "track", "track_many"])
def test_every_entry_point_applies_the_same_rule(iiwa, where):
    inside = _past_upper(iiwa, 1, 0.5 * baornn.STATE_TOLERANCE)
    got = _entry_points(iiwa, inside)[where]()
    if where != "step":
        assert got[4] == iiwa.upper[1]
    outside = _past_upper(iiwa, 1, 2 * baornn.STATE_TOLERANCE)
    with pytest.raises(ValueError, match="iiwa_joint_2 is .* past its upper limit"):
        _entry_points(iiwa, outside)[where]()
    # A larger tolerance admits it, at every entry point.
    got = _entry_points(iiwa, outside, state_tolerance=1e-3)[where]()
    if where != "step":
        assert got[4] == iiwa.upper[1]


@pytest.mark.parametrize("where", ["Controller", "reset", "track", "track_many"])
@pytest.mark.parametrize("psi", [7.0, -7.0, 3 * math.pi, -math.pi, 100.0])
def test_the_heading_is_wrapped_at_every_entry_point(iiwa, where, psi):
    state = iiwa.home()
    state[2] = psi
    got = _entry_points(iiwa, state)[where]()[2]
    assert -math.pi < got <= math.pi
    assert math.cos(got) == pytest.approx(math.cos(psi), abs=1e-12)
    assert math.sin(got) == pytest.approx(math.sin(psi), abs=1e-12)


def test_step_wraps_the_heading_of_the_measured_state(iiwa):
    state = iiwa.home()
    state[2] = 2 * math.pi + 0.25
    r = baornn.Controller(iiwa, solver="dls").step(TARGET, state=state)
    assert abs(r.state[2] - 0.25) < 0.1  # one tick's turn from 0.25, not from 6.53


@pytest.mark.parametrize("bad", [-1e-3, float("nan"), float("inf")])
def test_state_tolerance_is_checked(iiwa, bad):
    with pytest.raises(ValueError, match="state_tolerance"):
        baornn.Controller(iiwa, state_tolerance=bad)
    with pytest.raises(ValueError, match="state_tolerance"):
        baornn.track(iiwa, baornn.paper_trajectories()["circle"], duration=0.01,
                     state_tolerance=bad)


def test_state_tolerance_is_in_the_params(iiwa):
    c = baornn.Controller(iiwa, state_tolerance=1e-3)
    assert c.params["state_tolerance"] == 1e-3
    assert baornn.Controller(iiwa).params["state_tolerance"] == baornn.STATE_TOLERANCE == 1e-6


# --- TIAGo: a 100 Hz closed loop with encoder noise from home(), which puts torso_lift_joint
# and arm_1_joint exactly on their lower limits. -------------------------------------------

# Settled tracking error bounds of the closed loop below, metres (g after each tick, t >= 2 s).
# Measured by this test (`pytest -s`): max 0.0105 m, mean 0.0020 m; the same loop with noise
# seeds 1 and 2 drawn the other way gave max 0.0117 and 0.0093 m, mean 0.0021 and 0.0011 m.
# The bounds leave a factor of about 2.5 over the largest.
SETTLED_MAX = 0.03
SETTLED_MEAN = 0.005
NOISE = 1e-4


def test_tiago_closed_loop_with_measurement_noise(urdf_dir):
    tiago = baornn.MobileManipulator.from_urdf(urdf_dir / "tiago_no_hand.urdf", "arm_tool_link")
    home = tiago.home()
    on_lower = [n for n, q, lo in zip(tiago.joint_names, home[3:], tiago.lower) if q == lo]
    assert {"torso_lift_joint", "arm_1_joint"} <= set(on_lower)
    path = baornn.paper_trajectories()["circle"]
    rng = np.random.default_rng(1)

    # With the default tolerance a noisy measurement of home() is refused at the first tick.
    noisy = home + rng.normal(0.0, NOISE, size=home.shape)
    noisy[3] = -3 * NOISE
    with pytest.raises(ValueError, match="torso_lift_joint"):
        baornn.Controller(tiago).step(path(0.01), state=noisy)

    # The kinematic controller (no acceleration limits): the subject is the admission of
    # noisy measured states. At the default limits the settled max is 34.7 mm and the mean
    # 6.6 mm (the 2 m/s² wheel limit; 18.0 and 3.8 mm at 4 m/s²).
    c = baornn.Controller(tiago, iterations=8, seed=1, state_tolerance=1e-3,
                          joint_acceleration=float("inf"), wheel_acceleration=float("inf"))
    last, g, past = home, np.empty(10_000), 0
    for k in range(10_000):
        measured = last + rng.normal(0.0, NOISE, size=last.shape)
        past += bool(np.any(measured[3:] < tiago.lower) or np.any(measured[3:] > tiago.upper))
        r = c.step(path((k + 1) * 0.01), state=measured)
        assert tiago.within_limits(r.state)
        last = r.state
        g[k] = r.position_error
    # The noise did push joints past their limits (hundreds of ticks), and each was admitted.
    assert past > 100
    settled = g[200:]
    print(f"settled max {settled.max():.4g} m, mean {settled.mean():.4g} m, {past} ticks past a limit")
    assert settled.max() <= SETTLED_MAX, settled.max()
    assert settled.mean() <= SETTLED_MEAN, settled.mean()
