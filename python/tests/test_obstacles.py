"""Obstacles and the clearance: values, round trips, and bad input (ValueError/TypeError
naming the argument)."""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest

import baornn

NAN = float("nan")

# Two revolute joints about z, 0.5 m apart, on the default cart: a robot without a built-in
# collision model.
TWO_LINK = """<robot name="two">
  <link name="base"/> <link name="l1"/> <link name="l2"/>
  <joint name="j1" type="revolute">
    <parent link="base"/> <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/> <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/> <child link="l2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/> <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
</robot>"""

SHAPES = [
    baornn.Sphere([0.6, 0.0, 1.0], 0.1),
    baornn.Capsule([-0.5, 0.5, 0.0], (-0.5, 0.5, 2.0), 0.1),
    baornn.Box([1.0, 0.0, 0.3], [0.3, 0.4, 0.3]),
    baornn.Box(
        np.array([0.0, 0.9, 1.0]),
        [0.4, 0.15, 0.02],
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    ),
    baornn.HalfSpace([0.0, 0.0, 1.0], 0.0),
]


@pytest.mark.parametrize("shape", SHAPES, ids=repr)
def test_shapes_round_trip(shape):
    assert pickle.loads(pickle.dumps(shape)) == shape
    assert copy.deepcopy(shape) == shape
    ns = {name: getattr(baornn, name) for name in ("Sphere", "Capsule", "Box", "HalfSpace")}
    assert eval(repr(shape), ns) == shape
    with pytest.raises(AttributeError):
        shape.radius = 1.0  # frozen


def test_getters_and_equality():
    s = baornn.Sphere(np.array([1, 2, 3], dtype=np.int64), 0.5)
    assert s.center == (1.0, 2.0, 3.0) and s.radius == 0.5
    assert s == baornn.Sphere((1.0, 2.0, 3.0), 0.5)
    assert s != baornn.Sphere((1.0, 2.0, 3.0), 0.25)
    c = baornn.Capsule(np.zeros(3, dtype=np.float32), [0, 0, 1], 0.0)
    assert c.a == (0.0, 0.0, 0.0) and c.b == (0.0, 0.0, 1.0) and c.radius == 0.0
    b = baornn.Box([0, 0, 0], [1, 2, 3])
    assert b.half_extents == (1.0, 2.0, 3.0)
    assert b.rotation == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    h = baornn.HalfSpace([0, 0, 1], -0.5)
    assert h.normal == (0.0, 0.0, 1.0) and h.offset == -0.5
    # A zero-length capsule is a sphere, and measures like one.
    robot = baornn.iiwa14()
    point = baornn.Capsule([0.6, 0, 1], [0.6, 0, 1], 0.1)
    ball = baornn.Sphere([0.6, 0, 1], 0.1)
    assert robot.clearance(robot.home(), [point]) == robot.clearance(robot.home(), [ball])


BAD = [
    (lambda: baornn.Sphere([0, 0, 0], -0.1), ValueError, "radius"),
    (lambda: baornn.Sphere([0, 0, 0], NAN), ValueError, "radius"),
    (lambda: baornn.Sphere([0, NAN, 0], 0.1), ValueError, "center"),
    (lambda: baornn.Sphere([0, 0], 0.1), ValueError, "center"),
    (lambda: baornn.Sphere("abc", 0.1), TypeError, "center"),
    (lambda: baornn.Capsule([0, 0, 0], [0, 0, 1], -1.0), ValueError, "radius"),
    (lambda: baornn.Capsule([0, 0, math.inf], [0, 0, 1], 0.1), ValueError, "a"),
    (lambda: baornn.Capsule([0, 0, 0], [0, 0, NAN], 0.1), ValueError, "b"),
    (lambda: baornn.Box([0, 0, 0], [1, 0, 1]), ValueError, "half_extents"),
    (lambda: baornn.Box([0, 0, 0], [1, -1, 1]), ValueError, "half_extents"),
    (lambda: baornn.Box([NAN, 0, 0], [1, 1, 1]), ValueError, "center"),
    (lambda: baornn.Box([0, 0, 0], [1, 1, 1], np.eye(3) * 1.1), ValueError, "rotation"),
    (lambda: baornn.Box([0, 0, 0], [1, 1, 1], np.ones((3, 3))), ValueError, "rotation"),
    (lambda: baornn.Box([0, 0, 0], [1, 1, 1], np.eye(2)), ValueError, "rotation"),
    (lambda: baornn.Box([0, 0, 0], [1, 1, 1], np.full((3, 3), NAN)), ValueError, "rotation"),
    (lambda: baornn.HalfSpace([0, 0, 2], 0.0), ValueError, "normal"),
    (lambda: baornn.HalfSpace([0, 0, 1 + 1e-8], 0.0), ValueError, "normal"),
    (lambda: baornn.HalfSpace([0, 0, 0], 0.0), ValueError, "normal"),
    (lambda: baornn.HalfSpace([0, 0, 1], NAN), ValueError, "offset"),
]


@pytest.mark.parametrize("make,exc,name", BAD)
def test_bad_shapes_name_the_argument(make, exc, name):
    with pytest.raises(exc, match=rf"^{name}\b"):
        make()


def test_nearly_unit_normal_and_rotation_are_accepted():
    baornn.HalfSpace([0, 0, 1 + 5e-10], 0.0)
    c, s = math.cos(0.3), math.sin(0.3)
    baornn.Box([0, 0, 0], [1, 1, 1], np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) * (1 + 1e-8))


def test_clearance_to_the_floor_by_hand(robot):
    # The lowest point at home is link 0's capsule: arm base at 0.4 m, Drake's cylinder of
    # link 0 centred 0.07 m up with half length 0.085, radius 0.139 + 0.01 padding.
    floor = baornn.HalfSpace([0, 0, 1], 0.0)
    d = robot.clearance(robot.home(), [floor], self_pairs=[])
    assert d == pytest.approx(0.4 + 0.07 - 0.085 - 0.149, abs=1e-12)
    raised = baornn.HalfSpace([0, 0, 1], 0.3)
    assert robot.clearance(robot.home(), [raised], self_pairs=[]) == pytest.approx(d - 0.3, abs=1e-12)
    assert baornn.clearance(robot, robot.home(), [floor], self_pairs=[]) == d


def test_clearance_moves_with_the_cart(robot):
    wall = baornn.HalfSpace([-1, 0, 0], -2.0)  # free where x <= 2
    state = robot.home()
    d0 = robot.clearance(state, [wall], self_pairs=[])
    state[0] += 0.5
    assert robot.clearance(state, [wall], self_pairs=[]) == pytest.approx(d0 - 0.5, abs=1e-12)


def test_clearance_pairs_and_empty_inputs(robot):
    home = robot.home()
    assert robot.clearance(home, [], self_pairs=[]) == math.inf
    assert robot.clearance(home, [], self_pairs=[], return_pair=True) == (math.inf, None)
    d, pair = robot.clearance(home, SHAPES, return_pair=True)
    assert pair[0] in ("obstacle", "self") and d == robot.clearance(home, SHAPES)
    # The box at x = 0.7..1.3 overlaps nothing at home; pushed into the arm it does.
    inside = baornn.Box([0.0, 0.0, 1.2], [0.05, 0.05, 0.05])
    d, pair = robot.clearance(home, [inside], return_pair=True)
    assert d < 0 and pair[0] == "obstacle" and pair[2] == 0
    # Self-collision only: the built-in pairs are clear at home.
    d, pair = robot.clearance(home, [], return_pair=True)
    assert d > 0.2 and pair[0] == "self"
    assert len(robot.clearance(home, [], self_pairs=[(0, 4)], return_pair=True)) == 2


def test_builtin_shapes():
    shapes = baornn.iiwa14_collision_shapes()
    assert [link for link, _ in shapes] == list(range(8))
    assert all(isinstance(c, baornn.Capsule) and c.radius >= 0.08 for _, c in shapes)
    # Passing them back explicitly gives the same clearance as the built-in model.
    robot = baornn.iiwa14()
    built_in = robot.clearance(robot.home(), SHAPES, self_pairs=[])
    explicit = robot.clearance(robot.home(), SHAPES, robot_shapes=shapes, self_pairs=[])
    assert built_in == explicit


def test_robot_without_builtin_model_needs_shapes():
    robot = baornn.MobileManipulator.from_urdf(TWO_LINK, "l2", "base")
    home = robot.home()
    with pytest.raises(ValueError, match="^robot_shapes"):
        robot.clearance(home, [])
    # A sphere on link 2 (0.5 m out along x from joint 1, at 0.4 + 0.1 m) and a pillar.
    shapes = [(2, baornn.Sphere([0, 0, 0], 0.05)), ("cart", baornn.Sphere([0, 0, 0.2], 0.2))]
    pillar = baornn.Capsule([1.0, 0, 0], [1.0, 0, 2], 0.1)
    assert robot.clearance(home, [pillar], robot_shapes=shapes) == pytest.approx(0.35, abs=1e-12)
    state = home.copy()
    state[3] = math.pi / 2  # joint 1 turns link 2 to +y: the cart sphere is nearest now
    assert robot.clearance(state, [pillar], robot_shapes=shapes) == pytest.approx(0.7, abs=1e-12)
    with pytest.raises(ValueError, match=r"^robot_shapes\[0\].*link 3"):
        robot.clearance(home, [], robot_shapes=[(3, baornn.Sphere([0, 0, 0], 0.1))])
    with pytest.raises(ValueError, match=r"^robot_shapes\[0\]"):
        robot.clearance(home, [], robot_shapes=[(-1, baornn.Sphere([0, 0, 0], 0.1))])
    with pytest.raises(ValueError, match=r"^robot_shapes\[0\]"):
        robot.clearance(home, [], robot_shapes=[("wheel", baornn.Sphere([0, 0, 0], 0.1))])
    with pytest.raises(TypeError, match=r"^robot_shapes\[0\]"):
        robot.clearance(home, [], robot_shapes=[(1, baornn.HalfSpace([0, 0, 1], 0))])
    # Link 2 and the cart (link 0) are two apart: a valid pair; link 1 and the cart are not.
    assert robot.clearance(home, [], robot_shapes=shapes, self_pairs=[(0, 1)]) > 0
    near = [(1, baornn.Sphere([0, 0, 0], 0.05)), ("cart", baornn.Sphere([0, 0, 0.2], 0.2))]
    with pytest.raises(ValueError, match="^self_pairs"):
        robot.clearance(home, [], robot_shapes=near, self_pairs=[(0, 1)])
    with pytest.raises(ValueError, match="^self_pairs"):
        robot.clearance(home, [], robot_shapes=shapes, self_pairs=[(0, 7)])


@pytest.mark.parametrize(
    "obstacles,exc,name",
    [
        (baornn.Sphere([0, 0, 0], 1), TypeError, "obstacles"),
        ("floor", TypeError, "obstacles"),
        ([baornn.Sphere([0, 0, 0], 1), 3.0], TypeError, r"obstacles\[1\]"),
        ([None], TypeError, r"obstacles\[0\]"),
    ],
)
def test_bad_obstacle_lists(robot, obstacles, exc, name):
    with pytest.raises(exc, match=rf"^{name}"):
        robot.clearance(robot.home(), obstacles)


def test_bad_state(robot):
    with pytest.raises(ValueError, match="^state"):
        robot.clearance(robot.home()[:5], [])
    with pytest.raises(ValueError, match="^state"):
        robot.clearance(np.full(10, NAN), [])


# The pillar of baornn-core's tests/clearance.rs: the unconstrained arm sweeps through it on
# the paper's circle.
PILLAR = baornn.Capsule([1.1, 0.0, 0.0], [1.1, 0.0, 2.5], 0.05)


@pytest.mark.parametrize("solver", ["baornn", "pso", "dls"])
def test_track_keeps_the_clearance_to_a_pillar(solver):
    robot = baornn.iiwa14()
    small = {"swarm_size": 8, "iterations": 4} if solver == "pso" else {}
    path = baornn.paper_trajectories()["circle"]
    free = baornn.track(robot, path, duration=20.0, solver=solver, preset="paper", seed=1, **small)
    kept = baornn.track(robot, path, duration=20.0, solver=solver, preset="paper", seed=1,
                        obstacles=[PILLAR], clearance=0.05, **small)
    def smallest(run):
        return min(robot.clearance(s, [PILLAR]) for s in run.states)
    assert smallest(free) < 0.05, "the pillar must be in the unconstrained run's way"
    assert smallest(kept) >= 0.05 - 1e-12
    # The Controller takes the same keywords and gives the same ticks.
    c = baornn.Controller(robot, solver=solver, preset="paper", seed=1, obstacles=[PILLAR],
                          clearance=0.05, **small)
    for k in range(50):
        np.testing.assert_array_equal(c.step(path((k + 1) * 0.01)).state,
                                      kept.states[k])


def test_clearance_keywords_are_checked():
    robot = baornn.iiwa14()
    with pytest.raises(ValueError, match="clearance"):
        baornn.Controller(robot, obstacles=[PILLAR], clearance=-0.1)
    with pytest.raises(ValueError, match="clearance"):
        baornn.Controller(robot, clearance=0.05)
    with pytest.raises(ValueError, match="obstacles"):
        baornn.Controller(robot, obstacles=[PILLAR] * 17)
    with pytest.raises(TypeError, match="obstacles"):
        baornn.Controller(robot, obstacles=[1.0])
    two = baornn.MobileManipulator.from_urdf(TWO_LINK, "l2", "base")
    with pytest.raises(ValueError, match="obstacles"):
        baornn.Controller(two, obstacles=[PILLAR])
