"""Forward kinematics against pinocchio's numbers, URDF loading and its errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import baornn

TOL = 1e-9


def test_installed_package_is_tested():
    # The source tree has no compiled module, so importing from it would fail anyway; this
    # makes the intent explicit: the wheel under test is the installed one.
    src = Path(__file__).resolve().parents[1] / "baornn"
    assert Path(baornn.__file__).resolve().parent != src


def _cases(fk_reference):
    return fk_reference["cases"]


def test_reference_covers_all_four_descriptions(fk_reference):
    names = sorted(c["urdf"] for c in _cases(fk_reference))
    assert names == [
        "iiwa14_drake.urdf",
        "iiwa14_pybullet.urdf",
        "iiwa14_ros_industrial.urdf",
        "tiago_no_hand.urdf",
    ]


@pytest.mark.parametrize(
    "name",
    [
        "iiwa14_drake.urdf",
        "iiwa14_ros_industrial.urdf",
        "iiwa14_pybullet.urdf",
        "tiago_no_hand.urdf",
    ],
)
def test_arm_forward_matches_pinocchio(name, urdf_dir, fk_reference):
    case = next(c for c in _cases(fk_reference) if c["urdf"] == name)
    robot = baornn.MobileManipulator.from_urdf(
        urdf_dir / name, base_link=case["base"], tip_link=case["tip"]
    )
    assert robot.joint_names == case["joints"]
    assert robot.dof == len(case["joints"])
    limits = np.array(case["limits"])
    np.testing.assert_allclose(robot.lower, limits[:, 0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.upper, limits[:, 1], rtol=0, atol=1e-12)
    assert len(case["samples"]) > 0
    for sample in case["samples"]:
        # With the base at the origin the world frame is the base link's: the chain and the
        # mount the file gives, nothing added.
        state = np.concatenate([[0.0, 0.0, 0.0], sample["q"]])
        p = robot.forward(state)
        assert p.shape == (3,) and p.dtype == np.float64
        np.testing.assert_allclose(p, sample["position"], rtol=0, atol=TOL)
        pose = robot.forward_pose(state)
        np.testing.assert_allclose(pose[:3, :3], sample["rotation"], rtol=0, atol=TOL)
        np.testing.assert_allclose(pose[:3, 3], sample["position"], rtol=0, atol=TOL)
        # arm_forward is the same chain in the arm's own base frame, where the mount puts it.
        mount = robot.mount
        np.testing.assert_allclose(
            mount[:3, :3] @ robot.arm_forward(sample["q"]) + mount[:3, 3], p, rtol=0, atol=TOL
        )


def test_builtin_iiwa14_equals_the_drake_file(urdf_dir, robot):
    # The file's mount is the identity: compare with the built-in arm on a fixed base.
    parsed = baornn.MobileManipulator.from_urdf(
        str(urdf_dir / "iiwa14_drake.urdf"), "iiwa_link_ee", "base", base="fixed"
    )
    robot = baornn.iiwa14(base=baornn.FixedBase())
    assert parsed.joint_names == robot.joint_names
    np.testing.assert_array_equal(parsed.lower, robot.lower)
    np.testing.assert_array_equal(parsed.max_velocity, robot.max_velocity)
    rng = np.random.default_rng(7)
    for _ in range(20):
        state = np.concatenate(
            [rng.uniform(-2, 2, 3), rng.uniform(robot.lower, robot.upper)]
        )
        np.testing.assert_allclose(parsed.forward(state), robot.forward(state), atol=1e-12)


def test_from_urdf_accepts_xml_text(urdf_dir, fk_reference):
    case = next(c for c in _cases(fk_reference) if c["urdf"] == "tiago_no_hand.urdf")
    xml = (urdf_dir / case["urdf"]).read_text()
    robot = baornn.MobileManipulator.from_urdf(xml, case["tip"], case["base"])
    assert robot.joint_kinds[0] == "prismatic"
    s = case["samples"][0]
    state = np.concatenate([[0.0, 0.0, 0.0], s["q"]])
    np.testing.assert_allclose(robot.forward(state), s["position"], atol=TOL)


def test_home_and_upright_arm(robot):
    home = robot.home()
    assert home.shape == (10,) and home.dtype == np.float64
    np.testing.assert_array_equal(home, np.zeros(10))
    # Arm straight up on the 0.4 m cart: flange 0.4 + 1.306 m above the ground.
    np.testing.assert_allclose(robot.forward(home), [0.0, 0.0, 1.706], atol=1e-12)


def test_forward_is_the_cart_transform_of_arm_forward(robot):
    rng = np.random.default_rng(3)
    cart = robot.cart
    for _ in range(20):
        x, y, psi = rng.uniform(-3, 3, 3)
        q = rng.uniform(robot.lower, robot.upper)
        arm = robot.arm_forward(q)
        c, s = math.cos(psi), math.sin(psi)
        expected = np.array(
            [x + c * arm[0] - s * arm[1], y + s * arm[0] + c * arm[1], cart.L + arm[2]]
        )
        tip = robot.forward(np.concatenate([[x, y, psi], q]))
        np.testing.assert_allclose(tip, expected, atol=1e-12)


def test_frame_positions_run_from_arm_base_to_tip(robot):
    state = np.array([0.5, -0.2, 0.3, 0.1, 0.5, -0.3, -1.2, 0.4, 0.7, -0.5])
    frames = robot.frame_positions(state)
    assert frames.shape == (robot.dof + 2, 3)
    np.testing.assert_allclose(frames[0], robot.arm_base(state), atol=1e-12)
    np.testing.assert_allclose(frames[0], [0.5, -0.2, robot.cart.L], atol=1e-12)
    np.testing.assert_allclose(frames[-1], robot.forward(state), atol=1e-12)
    # Link lengths are rigid, so the polyline's length is the arm's 1.306 m in any pose.
    length = np.linalg.norm(np.diff(frames, axis=0), axis=1).sum()
    assert length == pytest.approx(1.306, abs=1e-9)


def test_custom_cart_moves_the_arm(urdf_dir):
    cart = baornn.DiffDriveCart(r=0.15, R=0.3, L=0.7, d=0.1, phi_max=5.0, mount=(0.2, 0.0, 0.0))
    robot = baornn.iiwa14(cart=cart)
    assert robot.cart == cart
    assert robot.cart.max_speed == pytest.approx(0.75)
    np.testing.assert_allclose(robot.forward(robot.home()), [0.2, 0.0, 0.7 + 1.306], atol=1e-12)


def test_unexpanded_xacro_is_a_urdf_error(urdf_dir):
    path = urdf_dir / "bad_husky_unexpanded_xacro.urdf"
    with pytest.raises(baornn.UrdfError) as info:
        baornn.MobileManipulator.from_urdf(path, "top_plate_link", "base_link")
    message = str(info.value)
    assert "bad_husky_unexpanded_xacro.urdf" in message
    assert "xacro" in message
    assert isinstance(info.value, ValueError)


def test_unknown_link_names_the_link(urdf_dir):
    with pytest.raises(baornn.UrdfError, match="no_such_link"):
        baornn.MobileManipulator.from_urdf(
            urdf_dir / "iiwa14_drake.urdf", "no_such_link", "base"
        )


def test_missing_file_is_a_urdf_error(tmp_path):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(baornn.UrdfError, match="nope.urdf"):
        baornn.MobileManipulator.from_urdf(missing, "a", "b")


def test_malformed_xml_is_a_urdf_error():
    with pytest.raises(baornn.UrdfError):
        baornn.MobileManipulator.from_urdf("<robot name='x'><link name='a'>", "a", "b")


def test_more_joints_than_the_capacity_is_refused():
    n = baornn.CAPACITY + 1
    links = "".join(f'<link name="l{i}"/>' for i in range(n + 1))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        f'<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>'
        f'<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for i in range(n)
    )
    xml = f'<robot name="long">{links}{joints}</robot>'
    with pytest.raises(ValueError):
        baornn.MobileManipulator.from_urdf(xml, f"l{n}", "l0")
    # One joint fewer fits.
    ok = baornn.MobileManipulator.from_urdf(xml, f"l{n - 1}", "l0")
    assert ok.dof == baornn.CAPACITY


def test_path_or_xml_of_wrong_type_is_a_type_error():
    with pytest.raises(TypeError, match="path_or_xml"):
        baornn.MobileManipulator.from_urdf(42, "a", "b")


def test_forward_pose_and_within_limits(robot):
    state = np.array([0.3, 0.1, -0.4, 0.2, -0.5, 0.3, 1.0, -0.2, 0.4, 0.1])
    pose = robot.forward_pose(state)
    np.testing.assert_allclose(pose[:3, 3], robot.forward(state), atol=1e-12)
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])
    # The cart's yaw turns the arm's tip pose about z.
    arm = robot.arm_pose(state[3:])
    c, s = np.cos(-0.4), np.sin(-0.4)
    rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    np.testing.assert_allclose(pose[:3, :3], rz @ arm[:3, :3], atol=1e-12)
    assert robot.within_limits(state)
    outside = state.copy()
    outside[3 + 1] = robot.upper[1] + 1e-6
    assert not robot.within_limits(outside)
    assert robot.within_limits(outside, tol=1e-5)
