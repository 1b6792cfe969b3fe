"""Every base kind from Python: fixed, differential drive, omnidirectional and rail, their
commands, the mount, the measured-state tolerance, and bad base arguments."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import baornn


def _omni():
    wheels = baornn.MecanumWheels(0.1, 0.3, 0.25, 7.0)
    return baornn.OmniBase(0.8, 0.6, 1.2, mecanum=wheels)


def _robots():
    mount = np.eye(4)
    mount[2, 3] = 0.4
    return {
        "diff_drive": baornn.iiwa14(),
        "fixed": baornn.iiwa14(base=baornn.FixedBase()),
        "omni": baornn.iiwa14(base=_omni(), mount=mount),
        "rail": baornn.iiwa14(base=baornn.RailBase(v_max=0.5), mount=mount),
    }


def test_base_kinds_commands_and_mounts():
    robots = _robots()
    assert {k: r.base_kind for k, r in robots.items()} == {k: k for k in robots}
    assert isinstance(robots["diff_drive"].base, baornn.DiffDriveCart)
    assert robots["fixed"].cart is None and isinstance(robots["fixed"].base, baornn.FixedBase)
    assert robots["omni"].base.mecanum.max_wheel_speed == 7.0
    # The cart's own mount is its height L; a fixed base at the identity has the arm at the
    # base pose; the tip moves by exactly the mount.
    np.testing.assert_allclose(robots["diff_drive"].mount[:3, 3], [0, 0, 0.4])
    home = robots["fixed"].home()
    np.testing.assert_allclose(robots["fixed"].forward(home), [0, 0, 1.306], atol=1e-9)
    np.testing.assert_allclose(robots["omni"].forward(home), [0, 0, 1.706], atol=1e-9)
    assert "FixedBase()" in repr(robots["fixed"])


@pytest.mark.parametrize("kind,width", [("diff_drive", 2), ("fixed", 0), ("omni", 3), ("rail", 1)])
def test_tracking_on_every_base_keeps_its_limits(kind, width):
    robot = _robots()[kind]
    circle = baornn.paper_trajectories()["circle"]
    run = baornn.track(robot, circle, duration=2.0, solver="dls", seed=1)
    assert run.base_command.shape == (len(run), width)
    states = run.states
    if kind == "fixed":
        assert np.all(states[:, :3] == run.initial_state[:3])
        with pytest.raises(ValueError, match="base_command"):
            run.wheel_speeds
    if kind == "omni":
        vx, vy, w = run.base_command.T
        assert np.all(np.abs(vx) <= 0.8 + 1e-12) and np.all(np.abs(vy) <= 0.6 + 1e-12)
        assert np.all(np.abs(w) <= 1.2 + 1e-12)
        k = 0.3 + 0.25
        wheels = np.stack([vx - vy - k * w, vx + vy + k * w, vx + vy - k * w, vx - vy + k * w]) / 0.1
        assert np.all(np.abs(wheels) <= 7.0 * (1 + 1e-12))
    if kind == "diff_drive":
        np.testing.assert_array_equal(run.wheel_speeds, run.base_command)
    if kind == "rail":
        # Along x (the home heading) only, within v_max, each step v·Ts.
        assert np.all(states[:, 1:3] == run.initial_state[1:3])
        (v,) = run.base_command.T
        assert np.all(np.abs(v) <= 0.5 * (1 + 1e-12)) and np.abs(v).max() > 0.1
        x = np.concatenate([[run.initial_state[0]], states[:, 0]])
        np.testing.assert_allclose(np.diff(x), v * 0.01, atol=1e-12)
    step = baornn.Controller(robot, solver="dls").step(circle(0.01))
    assert step.base_command.shape == (width,)


def test_measured_state_within_tolerance_is_clamped_beyond_is_refused():
    robot = baornn.iiwa14()
    upper = robot.upper
    state = robot.home()
    state[3] = upper[0] + 0.5 * baornn.STATE_TOLERANCE
    ctrl = baornn.Controller(robot, state=state)
    assert ctrl.state[3] == upper[0]
    # ψ is wrapped to (-pi, pi]: the same heading, one turn less.
    state[2] = 7.0
    assert baornn.Controller(robot, state=state).state[2] == pytest.approx(7.0 - 2 * np.pi)
    state[3] = upper[0] + 2 * baornn.STATE_TOLERANCE
    with pytest.raises(ValueError, match="state"):
        baornn.Controller(robot, state=state)
    before = ctrl.state.copy()
    with pytest.raises(ValueError, match="state"):
        ctrl.reset(state)
    np.testing.assert_array_equal(ctrl.state, before)


@pytest.mark.parametrize(
    "make,exc,name",
    [
        (lambda: baornn.OmniBase(-1.0, 1.0, 1.0), ValueError, "max_vx"),
        (lambda: baornn.OmniBase(1.0, float("nan"), 1.0), ValueError, "max_vy"),
        (lambda: baornn.RailBase(v_max=-0.5), ValueError, r"v_max: must be finite and > 0"),
        (lambda: baornn.RailBase(v_max=0.0), ValueError, r"v_max: must be finite and > 0"),
        (lambda: baornn.RailBase(v_max=float("inf")), ValueError, r"v_max: must be finite"),
        (lambda: baornn.MecanumWheels(0.0, 0.3, 0.2, 5.0), ValueError, "wheel radius"),
        (lambda: baornn.MecanumWheels(0.1, -0.3, 0.2, 5.0), ValueError, "mecanum"),
        (lambda: baornn.iiwa14(base="cart"), TypeError, "base"),
        (lambda: baornn.iiwa14(cart=baornn.DiffDriveCart(), base=baornn.FixedBase()), TypeError, "base"),
        (lambda: baornn.iiwa14(base=baornn.FixedBase(), mount=np.eye(3)), ValueError, "mount"),
        (lambda: baornn.iiwa14(base=baornn.FixedBase(), mount=2 * np.eye(4)), ValueError, "mount"),
    ],
)
def test_bad_base_arguments(make, exc, name):
    with pytest.raises(exc, match=name):
        make()


def test_bases_pickle():
    for base in (baornn.FixedBase(), _omni(), baornn.RailBase(v_max=0.7)):
        assert pickle.loads(pickle.dumps(base)) == base


def test_rail_base_class_repr_and_robot_round_trip():
    rail = baornn.RailBase(v_max=0.7)
    assert rail.v_max == 0.7 and baornn.RailBase().v_max == 0.5
    assert repr(rail) == "RailBase(v_max=0.7)"
    assert rail == baornn.RailBase(0.7) and rail != baornn.RailBase(0.6)
    robot = baornn.iiwa14(base=rail)
    assert robot.base_kind == "rail" and robot.base == rail and robot.cart is None
    assert "RailBase(v_max=0.7)" in repr(robot)
    back = pickle.loads(pickle.dumps(robot))
    assert back.base == rail
    state = robot.home()
    state[:3] = [0.2, -0.1, 0.6]
    np.testing.assert_array_equal(back.forward(state), robot.forward(state))
    # One base column: the tip moves along the rail's direction, without turning.
    jac = robot.jacobian(state)
    assert jac.shape == (6, 1 + robot.dof)
    np.testing.assert_allclose(jac[:, 0], [np.cos(0.6), np.sin(0.6), 0, 0, 0, 0], atol=1e-15)


def test_rail_base_tracks_the_paper_circle():
    # The iiwa14 on a rail along x at the ground (identity mount): the circle about
    # (1, 0, 1) m, radius 0.5 m, needs the carriage to travel. Measured: settled mean g
    # 1.1e-6 m with DLS (seed 1; max 1.9e-6 m), the carriage over x in [-0.16, 0.82] m at up
    # to v_max. Without acceleration limits: at the defaults (the iiwa14's joints at what
    # their drives give, 2 m/s² on the carriage) it settles at 0.38 mm (max 0.5 mm).
    robot = baornn.iiwa14(base=baornn.RailBase(v_max=0.5))
    circle = baornn.paper_trajectories()["circle"]
    run = baornn.track(robot, circle, solver="dls", seed=1, joint_acceleration=float("inf"),
                       wheel_acceleration=float("inf"))
    assert np.all(run.states[:, 1:3] == 0.0)
    assert np.abs(run.base_command).max() <= 0.5 * (1 + 1e-12)
    assert np.ptp(run.states[:, 0]) > 0.3
    m = run.metrics()
    assert m["settled_mean_g"] <= 1e-4, m


@pytest.mark.parametrize("kind", ["diff_drive", "fixed", "omni", "rail"])
def test_every_base_kind_saves_in_a_run_file(kind, tmp_path):
    # A run file keeps the robot through the base's __reduce__ (OmniBase, FixedBase and
    # MecanumWheels had only __getnewargs__, and such runs could not be saved).
    from baornn import runfile

    robot = _robots()[kind]
    run = baornn.track(robot, baornn.paper_trajectories()["circle"], duration=0.2, solver="dls")
    saved = runfile.load_run(runfile.save_run(run, tmp_path / f"{kind}.npz"))
    assert saved.robot.base == robot.base
    np.testing.assert_array_equal(saved.robot.mount, robot.mount)
    np.testing.assert_array_equal(saved.base_command, run.base_command)


def test_rail_run_saves_and_plots(tmp_path):
    pytest.importorskip("matplotlib")
    from baornn import plot, runfile

    robot = baornn.iiwa14(base=baornn.RailBase(v_max=0.5))
    run = baornn.track(robot, baornn.paper_trajectories()["circle"], duration=0.5, solver="dls")
    saved = runfile.load_run(runfile.save_run(run, tmp_path / "rail.npz"))
    assert saved.robot.base == robot.base
    np.testing.assert_array_equal(saved.base_command, run.base_command)
    fig = plot.velocities(run)
    speed = fig.axes[2]
    assert speed.get_ylabel() == "carriage speed (m/s)"
    assert [t.get_text() for t in speed.get_legend().get_texts()] == ["$v$"]


def test_rail_base_under_acceleration_limits_and_an_initial_velocity():
    # wheel_acceleration bounds the carriage speed's change per tick, m/s²; the first tick
    # starts from initial_velocity's carriage speed (then the joints).
    robot = baornn.iiwa14(base=baornn.RailBase(v_max=0.5))
    circle = baornn.paper_trajectories()["circle"]
    alpha = 1.0
    v0 = np.array([0.3] + [0.0] * robot.dof)
    run = baornn.track(robot, circle, duration=3.0, solver="dls", joint_acceleration=4.0,
                       wheel_acceleration=alpha, initial_velocity=v0)
    assert run.base_acceleration.shape == (len(run), 1)
    assert np.abs(run.base_acceleration).max() <= alpha * (1 + 1e-6)
    assert abs(run.base_command[0, 0] - 0.3) <= alpha * 0.01 + 1e-9
    assert np.all(run.states[:, 1:3] == 0.0)
    with pytest.raises(ValueError, match="only a differential-drive base"):
        run.wheel_acceleration
