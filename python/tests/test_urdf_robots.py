"""Whole robots read from their own URDF: the base the file describes (TIAGo's differential
drive, read from its wheels), the mount from the file with nothing added, frames by name, a
tool offset, and the world pose against pinocchio (tests/data/reference/robot_reference.json,
written by scripts/make_reference.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import baornn
from conftest import DATA

TIAGO = DATA / "urdf" / "tiago_no_hand.urdf"


@pytest.fixture(scope="module")
def reference():
    return json.loads((DATA / "reference" / "robot_reference.json").read_text())


def test_tiago_auto_is_the_differential_drive_of_its_file():
    tiago = baornn.MobileManipulator.from_urdf(TIAGO, "arm_tool_link")
    assert tiago.base_kind == "diff_drive"
    cart = tiago.cart
    assert (cart.r, cart.R, cart.d) == (0.0985, 0.2022, 0.0)
    assert cart.phi_max == pytest.approx(10.152284264, abs=1e-9)
    # Nothing is added to the file's mount: no cart height.
    assert cart.L == 0.0
    assert tiago.frame_names[0] == "base_footprint"


def test_overrides_and_forced_kinds():
    tiago = baornn.MobileManipulator.from_urdf(TIAGO, "arm_tool_link", max_wheel_speed=5.0)
    assert tiago.cart.phi_max == 5.0
    fixed = baornn.MobileManipulator.from_urdf(TIAGO, "arm_tool_link", base="fixed")
    assert fixed.base_kind == "fixed"
    omni = baornn.MobileManipulator.from_urdf(
        TIAGO, "arm_tool_link", base=baornn.OmniBase(0.5, 0.5, 1.0)
    )
    assert omni.base_kind == "omni"


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"base": "omni"}, "max_body_velocity"),
        ({"base": "tracked"}, "base"),
        ({"wheel_radius": -1.0}, "wheel_radius|wheel radius"),
    ],
)
def test_a_base_that_cannot_be_derived_names_what_is_missing(kwargs, match):
    with pytest.raises(ValueError, match=match):
        baornn.MobileManipulator.from_urdf(TIAGO, "arm_tool_link", **kwargs)


def test_world_poses_match_pinocchio(reference):
    for case in reference["robots"]:
        robot = baornn.MobileManipulator.from_urdf(DATA / "urdf" / case["urdf"], case["tip"])
        samples = case["samples"]
        assert len(samples) >= 100
        for s in samples:
            state = np.concatenate([s["base"], s["q"]])
            want = s["links"][case["tip"]]
            np.testing.assert_allclose(robot.forward(state), want["position"], rtol=0, atol=1e-9)
            pose = robot.forward_pose(state)
            np.testing.assert_allclose(pose[:3, :3], want["rotation"], rtol=0, atol=1e-9)
            for name in case["links"]:
                frame = robot.frame(name, state)
                np.testing.assert_allclose(
                    frame[:3, 3], s["links"][name]["position"], rtol=0, atol=1e-9, err_msg=name
                )


def test_frames_and_tool_offset():
    robot = baornn.iiwa14()
    state = robot.home()
    state[3:] = [0.3, -0.5, 0.2, 1.1, -0.4, 0.6, 0.1]
    np.testing.assert_allclose(robot.frame("iiwa_link_ee", state), robot.forward_pose(state), atol=1e-12)
    np.testing.assert_allclose(robot.frame("iiwa_link_0", state)[:3, 3], robot.arm_base(state), atol=1e-12)
    tool = np.eye(4)
    tool[:3, 3] = [0.0, 0.0, 0.1]
    tooled = robot.with_tool(tool)
    flange = robot.forward_pose(state)
    np.testing.assert_allclose(tooled.forward(state), flange[:3, :3] @ [0, 0, 0.1] + flange[:3, 3], atol=1e-12)
    np.testing.assert_allclose(tooled.frame("tool", state), tooled.forward_pose(state), atol=1e-12)
    with pytest.raises(ValueError, match="no frame"):
        robot.frame("iiwa_link_9", state)


# DLS at one iteration a tick stalls 0.07-0.2 m off on TIAGo (its whole step is scaled to
# the wheel limit from wheels at rest each tick); four iterations track. Without the default
# acceleration limits: with them (40 rad/s² on TIAGo's joints, 2 m/s² on its wheels) DLS
# settles at 18.5, 6.0 and 7.3 mm (8.9, 3.5 and 5.7 mm at 4 m/s²: the joints wind onto their
# limits, which they leave only as fast as the limits let them turn round).
@pytest.mark.parametrize("solver,iterations,bound", [("dls", 4, 1e-3), ("baornn", 8, 2e-3)])
@pytest.mark.parametrize("path", ["circle", "rectangle", "rhodonea"])
def test_tiago_tracks_the_paper_paths(solver, iterations, bound, path):
    tiago = baornn.MobileManipulator.from_urdf(TIAGO, "arm_tool_link")
    traj = baornn.paper_trajectories()[path]
    run = baornn.track(tiago, traj, solver=solver, iterations=iterations, seed=5,
                       joint_acceleration=float("inf"), wheel_acceleration=float("inf"))
    settled = run.metrics()["settled_mean_g"]
    assert settled <= bound, f"{solver} on {path}: {settled}"
    wheels = run.wheel_speeds
    assert np.all(np.abs(wheels) <= tiago.cart.phi_max * (1 + 1e-12))
    assert tiago.within_limits(run.states[-1])


def _in_front_of_a_fixed_arm(traj):
    """The paper path turned x -> y, y -> z, z -> x about its centre (1, 0, 1) and moved to
    (0.5, 0, 0.35) m: a 1 m horizontal loop around a fixed arm would need 360 degrees of
    joint 1, so the path stands in the vertical plane in front of it (as the Rust test does)."""
    t = np.linspace(0.0, 20.0, 4001)
    turn = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    xyz = (traj(t) - [1.0, 0.0, 1.0]) @ turn.T + [0.5, 0.0, 0.35]
    return baornn.Trajectory.from_samples(t, xyz)


@pytest.mark.parametrize(
    "solver,kwargs,bound",
    [
        ("baornn", {"iterations": 8}, 2e-3),
        ("pso", {"swarm_size": 20, "max_iterations": 20}, 5e-3),
        # DLS 0.16 / 0.22 / 0.25 mm (under 0.1 mm before it followed moving targets).
        ("dls", {}, 5e-4),
    ],
)
def test_a_fixed_base_arm_from_its_urdf_tracks_the_paper_paths(solver, kwargs, bound):
    arm = baornn.MobileManipulator.from_urdf(
        DATA / "urdf" / "iiwa14_drake.urdf", "iiwa_link_ee", base="fixed"
    )
    assert arm.base_kind == "fixed"
    start = arm.home()
    start[3:] = [0.0, 0.6, 0.0, -1.2, 0.0, 0.8, 0.0]
    for name, traj in baornn.paper_trajectories().items():
        run = baornn.track(
            arm, _in_front_of_a_fixed_arm(traj), solver=solver, seed=3, state=start, **kwargs
        )
        settled = run.metrics()["settled_mean_g"]
        assert settled <= bound, f"{solver} on the {name}: {settled}"
        assert np.all(run.states[:, :3] == start[:3]), "a fixed base moved"
        assert run.base_command.shape == (len(run), 0)
