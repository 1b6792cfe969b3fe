"""The loop in simulation: `python -m baornn ros2-sim` (baornn.ros2's simulated robot) and
`python -m baornn ros2`, two processes on loopback; plus the pieces of baornn.ros2 that need
no second process (names, domain, the missing extra, the plant)."""

from __future__ import annotations

import math
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("cyclonedds")
pytest.importorskip("rosbags")

import baornn  # noqa: E402
from baornn.ros2 import KinematicPlant, Node, Topics, dds_topic_name, domain_id_from_env, msg  # noqa: E402
from baornn.ros2.node import matrix_to_quaternion, quaternion_to_matrix, yaw_of  # noqa: E402

# --import-mode=importlib (scripts/test-python.sh) puts no test folder on sys.path.
sys.path.insert(0, str(Path(__file__).resolve().parent))
from ros2_harness import STARTUP, dds_env, measured_state, target_pose, wire_setup  # noqa: E402

assert wire_setup  # a fixture, used by name


def test_node_and_simulated_robot_reach_a_target_then_sigint_stops(wire_setup):
    procs, wire, listener = wire_setup
    robot = baornn.iiwa14()
    targets = wire.writer("/target_pose", msg.PoseStamped)
    sim = procs.start("-m", "baornn", "ros2-sim", "--plant", "kinematic")
    node = procs.node()
    listener.wait_for(lambda: listener.status_with("waiting for a target"), STARTUP, "ready")
    _, state0 = listener.wait_for(lambda: measured_state(listener, robot), STARTUP, "a state")
    # 0.8 m ahead, so that the base drives: at 0.3 m the arm did most of it and the base moved
    # 1-2 mm, under the 2 mm the check below asks for.
    target = robot.forward(state0) + np.array([0.8, 0.05, -0.05])
    targets.write(target_pose(target))

    def error():
        s = measured_state(listener, robot)
        return None if s is None else float(np.linalg.norm(robot.forward(s[1]) - target))

    listener.wait_for(lambda: (e := error()) is not None and e < 0.005, 60.0, "the tip at 5 mm")
    _, state = measured_state(listener, robot)
    # Both took part.
    assert np.hypot(*(state[:2] - state0[:2])) > 0.002 and np.abs(state[3:] - state0[3:]).max() > 0.01

    # Ctrl-C while moving toward a far target: zero commands, then a clean exit.
    targets.write(target_pose(target + np.array([2.0, 1.0, 0.0])))
    t = time.monotonic()
    listener.wait_for(lambda: any(tc > t and any(c.data) for tc, c in listener.commands), 30.0,
                      "motion")
    t_int = time.monotonic()
    node.send_signal(signal.SIGINT)
    assert node.wait(timeout=30) == 0
    listener.wait_for(lambda: listener.status_with("stopped: SIGINT", t_int), 10.0, "SIGINT")
    with listener.lock:
        assert not any(listener.commands[-1][1].data)
        assert listener.cmd_vel[-1][1] == msg.Twist()
    assert sim.poll() is None


def test_node_drives_the_mujoco_simulation_to_a_target(wire_setup):
    """baornn.sim's physics (velocity servos, wheels on the ground) behind the topics."""
    pytest.importorskip("mujoco")
    procs, wire, listener = wire_setup
    robot = baornn.iiwa14()
    targets = wire.writer("/target_pose", msg.PoseStamped)
    sim = procs.start("-m", "baornn", "ros2-sim", "--plant", "mujoco")
    node = procs.node()
    listener.wait_for(lambda: listener.status_with("waiting for a target"), STARTUP, "ready")
    _, state0 = listener.wait_for(lambda: measured_state(listener, robot), STARTUP, "a state")
    direction = np.array([1.0, -0.6, -0.3])
    # 0.8 m away, so that the base drives (see above).
    target = robot.forward(state0) + 0.8 * direction / np.linalg.norm(direction)
    targets.write(target_pose(target))

    def close():
        s = measured_state(listener, robot)
        return s if s is not None and np.linalg.norm(robot.forward(s[1]) - target) < 0.005 else None

    _, state = listener.wait_for(close, 90.0, "the simulated tip within 5 mm of the target")
    assert np.hypot(*(state[:2] - state0[:2])) > 0.002, "the base did not move"
    assert np.abs(state[3:] - state0[3:]).max() > 0.05, "the arm did not move"
    assert sim.poll() is None and node.poll() is None


def test_topic_names_and_domain_as_ros2():
    assert dds_topic_name("/joint_states") == "rt/joint_states"
    assert dds_topic_name("mobile_base/cmd_vel") == "rt/mobile_base/cmd_vel"
    for bad in ("", "/", "/a//b", "/1abc", "/a b", "/a/"):
        with pytest.raises(ValueError, match="not a ROS 2 topic name"):
            dds_topic_name(bad)
    with pytest.raises(ValueError, match="'/bad name'"):
        Topics(cmd_vel="/bad name")
    assert Topics(cmd_vel="/base/cmd_vel").cmd_vel == "/base/cmd_vel"
    assert domain_id_from_env({}) == 0
    assert domain_id_from_env({"ROS_DOMAIN_ID": ""}) == 0
    assert domain_id_from_env({"ROS_DOMAIN_ID": " 42 "}) == 42
    with pytest.raises(ValueError, match="ROS_DOMAIN_ID='x' is not an integer"):
        domain_id_from_env({"ROS_DOMAIN_ID": "x"})
    with pytest.raises(ValueError, match="outside 0..232"):
        domain_id_from_env({"ROS_DOMAIN_ID": "300"})


def test_quaternions_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        q *= np.sign(q[3])
        r = quaternion_to_matrix(q)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(matrix_to_quaternion(r), q, atol=1e-9)
    yaw = 2.5
    assert yaw_of(msg.Quaternion(0, 0, math.sin(yaw / 2), math.cos(yaw / 2))) == pytest.approx(yaw)


def test_kinematic_plant_integrates_within_limits():
    robot = baornn.iiwa14()
    plant = KinematicPlant(robot)
    # Wheels past the cart's limit are scaled back together; the joint stops at its limit.
    m = plant.step(np.array([5.0, 0.3, 0.0]), np.full(robot.dof, 100.0), 0.5)
    assert plant.saturated == 2
    assert m.base_velocity[0] == pytest.approx(robot.cart.max_speed)
    assert m.base_velocity[1] == 0.0  # a diff-drive base cannot move sideways
    np.testing.assert_array_equal(m.positions, np.minimum(robot.max_velocity * 0.5, robot.upper))
    assert m.base_pose[0] == pytest.approx(robot.cart.max_speed * 0.5)


def test_without_the_extra_the_import_names_it():
    code = ("import sys; sys.modules['cyclonedds'] = None\n"
            "import baornn\n"
            "try:\n    import baornn.ros2\n"
            "except ImportError as e:\n    print(e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    from baornn._install import pip_hint

    assert pip_hint("ros2") in out.stdout, out
    cli = subprocess.run([sys.executable, "-c", code.replace(
        "import baornn\n", "import baornn.__main__ as m; print(m.main(['ros2']))\n")],
        capture_output=True, text=True, timeout=60)
    assert pip_hint("ros2") in cli.stderr and cli.stdout.startswith("2"), cli


class _FixedController:
    """A stand-in controller whose every tick returns the same commands."""

    ts = 0.01
    params = {"task": "position"}

    def __init__(self, base_command, joint_velocities):
        self.result = SimpleNamespace(
            base_command=np.asarray(base_command, dtype=float),
            joint_velocities=np.asarray(joint_velocities, dtype=float),
            status="improved", active_limits=["joint_velocity"],
        )

    def step(self, target, rotation=None, state=None, velocity=None):
        return self.result


def _one_period(robot, controller, monkeypatch):
    """The (base twist, joint velocities) one period of a Node publishes for `controller`,
    with a measured state at home and a target set."""
    dds_env(monkeypatch)
    node = Node(robot, controller)
    published = []
    monkeypatch.setattr(node, "_publish", lambda b, j: published.append((b.copy(), j.copy())))
    node._q = robot.home()[3:].copy()
    node._q_seen[:] = 0
    node._base_seen = 0
    node._target = robot.forward(robot.home()) + 0.1
    status = node.spin_once()
    assert status.message.startswith("tracking"), status
    return published[-1], status


def test_twist_is_the_carts_body_velocity(monkeypatch):
    robot = baornn.iiwa14()
    (body, joints), status = _one_period(
        robot, _FixedController([1.0, 2.5], np.full(7, 0.5)), monkeypatch)
    # The cart's own kinematics (heading 0: world = body frame) is the reference.
    vx, vy, wz = robot.cart.velocity(0.0, (1.0, 2.5))
    np.testing.assert_allclose(body, [vx, vy, wz], atol=1e-15)
    np.testing.assert_array_equal(joints, np.full(7, 0.5))
    assert status.active_limits == ["joint_velocity"] and status.exit_status == "improved"


def test_commands_past_the_limits_are_scaled_together(monkeypatch):
    robot = baornn.iiwa14()
    phi = robot.cart.phi_max
    (body, joints), status = _one_period(
        robot, _FixedController([2 * phi, phi], np.full(7, 0.5)), monkeypatch)
    vx, _, wz = robot.cart.velocity(0.0, (phi, phi / 2))
    np.testing.assert_allclose(body, [vx, 0.0, wz], atol=1e-12)
    np.testing.assert_allclose(joints, np.full(7, 0.25))
    assert "commands scaled by 0.500" in status.message


def test_an_omni_base_gets_its_body_velocity(monkeypatch):
    robot = baornn.iiwa14(base=baornn.OmniBase())
    (body, _), _ = _one_period(robot, _FixedController([0.3, -0.2, 0.1], np.zeros(7)), monkeypatch)
    np.testing.assert_array_equal(body, [0.3, -0.2, 0.1])


def test_a_pose_target_in_the_base_frame_is_turned_into_the_odometry_frame(monkeypatch):
    dds_env(monkeypatch)
    robot = baornn.iiwa14()
    node = Node(robot, baornn.Controller(robot, task="pose"))
    node._base = np.array([1.0, 2.0, math.pi / 2])
    node._base_seen = 0
    half = math.pi / 8  # a quarter turn about z, as a quaternion (0, 0, sin, cos)
    target = msg.PoseStamped(
        header=msg.Header(frame_id=node.base_frame),
        pose=msg.Pose(position=msg.Point(0.5, 0.0, 1.0),
                      orientation=msg.Quaternion(0.0, 0.0, math.sin(half), math.cos(half))))
    node._accept_target(target)
    # The base faces +y from (1, 2): half a metre ahead of it is (1, 2.5).
    np.testing.assert_allclose(node._target, [1.0, 2.5, 1.0], atol=1e-12)
    turn = quaternion_to_matrix([0, 0, math.sin(half + math.pi / 4), math.cos(half + math.pi / 4)])
    np.testing.assert_allclose(node._rotation, turn, atol=1e-12)
    target.pose.orientation = msg.Quaternion(0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="not a unit quaternion"):
        node._accept_target(target)
    # A position task takes no orientation at all, even a degenerate one.
    position_node = Node(robot)
    position_node._accept_target(msg.PoseStamped(
        header=msg.Header(frame_id="odom"), pose=msg.Pose(
            position=msg.Point(0.6, 0.0, 1.0), orientation=msg.Quaternion(0, 0, 0, 0))))
    assert position_node._rotation is None
