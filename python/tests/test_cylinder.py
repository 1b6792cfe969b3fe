"""The cylinder obstacle end to end, the worked example of a new shape in docs/extending.md:
the class (checks, getters, pickling), its clearance against the capsule on the same axis, a
run that keeps a margin to it and records it, saving it, and its MuJoCo and rerun forms."""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest

import baornn
from baornn import plot
from baornn.runfile import obstacle_dict

# A post beside the arm at home (the arm stands at the origin, straight up to z = 1.7).
POST = baornn.Cylinder([0.5, 0.0, 0.0], [0.5, 0.0, 2.5], 0.1)


def test_the_class_checks_and_round_trips():
    c = baornn.Cylinder(np.array([0, 0, 0], dtype=np.int64), [0, 0, 1], 0.25)
    assert c.a == (0.0, 0.0, 0.0) and c.b == (0.0, 0.0, 1.0) and c.radius == 0.25
    assert c == baornn.Cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.25)
    assert c != baornn.Cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5)
    assert pickle.loads(pickle.dumps(c)) == c and copy.deepcopy(c) == c
    assert eval(repr(c), {"Cylinder": baornn.Cylinder}) == c
    with pytest.raises(AttributeError):
        c.radius = 1.0  # frozen
    for make, name in [
        (lambda: baornn.Cylinder([0, 0, 0], [0, 0, 0], 0.1), "b"),  # no axis
        (lambda: baornn.Cylinder([0, 0, 0], [0, 0, 1], -0.1), "radius"),
        (lambda: baornn.Cylinder([0, 0, math.nan], [0, 0, 1], 0.1), "a"),
        (lambda: baornn.Cylinder([0, 0, 0], [0, 0, math.inf], 0.1), "b"),
    ]:
        with pytest.raises(ValueError, match=rf"^{name}\b"):
            make()


def test_clearance_against_the_capsule_on_the_same_axis():
    robot = baornn.iiwa14()
    home = robot.home()
    # Beside a tall post the nearest points are on its side: the same as a capsule.
    pillar = baornn.Capsule(POST.a, POST.b, POST.radius)
    assert robot.clearance(home, [POST], self_pairs=[]) == pytest.approx(
        robot.clearance(home, [pillar], self_pairs=[]), abs=1e-12)
    # A ball at the arm base (0.4 m up) over a stump: the stump's flat top is as far as the
    # floor, and farther than a capsule's dome by the radius.
    ball = dict(robot_shapes=[(0, baornn.Sphere((0.0, 0.0, 0.0), 0.05))], self_pairs=[])
    stump = baornn.Cylinder([0.0, 0.0, -1.0], [0.0, 0.0, 0.0], 0.2)
    dome = baornn.Capsule(stump.a, stump.b, stump.radius)
    floor = baornn.HalfSpace([0, 0, 1], 0.0)
    to_top = robot.clearance(home, [stump], **ball)
    assert to_top == pytest.approx(0.35, abs=1e-12)
    assert to_top == pytest.approx(robot.clearance(home, [floor], **ball), abs=1e-12)
    assert to_top - robot.clearance(home, [dome], **ball) == pytest.approx(0.2, abs=1e-12)
    d, pair = robot.clearance(home, [floor, POST], self_pairs=[], return_pair=True)
    assert pair[0] == "obstacle" and pair[2] in (0, 1)


def test_a_run_keeps_its_margin_and_records_the_cylinder():
    robot = baornn.iiwa14()
    circle = baornn.paper_trajectories()["circle"]
    post = baornn.Cylinder([1.1, 0.0, 0.0], [1.1, 0.0, 2.5], 0.05)
    run = baornn.track(robot, circle, duration=1.0, preset="paper", obstacles=[post],
                       clearance=0.05)
    assert run.clearance.min() >= 0.05 - 1e-12
    (recorded,) = run.params["obstacles"]
    assert recorded == {"kind": "cylinder", "a": [1.1, 0.0, 0.0], "b": [1.1, 0.0, 2.5],
                        "radius": 0.05}
    assert plot.as_obstacle(recorded) == post
    assert obstacle_dict(post) == recorded


def test_plots_draw_it():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    run = baornn.track(baornn.iiwa14(), baornn.paper_trajectories()["circle"], duration=0.2)
    fig = plot.motion_3d(run, obstacles=[POST])
    assert fig.axes


def test_it_becomes_a_mujoco_cylinder():
    mujoco = pytest.importorskip("mujoco")
    from baornn import sim

    model = sim.build(baornn.iiwa14(), obstacles=[POST])
    m = model.model
    data = mujoco.MjData(m)
    mujoco.mj_forward(m, data)
    (g,) = model.obstacle_geoms
    assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
    # MuJoCo's cylinder: radius and half length, centred, along its z axis.
    assert m.geom_size[g][:2].tolist() == pytest.approx([0.1, 1.25])
    assert data.geom_xpos[g].tolist() == pytest.approx([0.5, 0.0, 1.25])
    # Its axis is the post's (MuJoCo's fromto points it either way; a cylinder is symmetric).
    assert abs(data.geom_xmat[g].reshape(3, 3)[:, 2] @ [0, 0, 1]) == pytest.approx(1.0)


def test_it_is_drawn_as_a_cylinder(tmp_path):
    pytest.importorskip("rerun", reason="needs baornn[viz] (rerun-sdk)")
    from rerun.chunk import RrdReader

    from baornn import viz

    run = baornn.track(baornn.iiwa14(), baornn.paper_trajectories()["circle"], duration=0.2)
    slanted = baornn.Cylinder((0.0, 0.0, 0.0), (0.0, 0.3, 0.4), 0.05)
    path = viz.save(run, tmp_path / "cylinder.rrd", obstacles=[slanted])
    (entry,) = RrdReader(path).recordings()
    columns = set()
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == "/world/obstacles/0":
            columns.update(chunk.to_record_batch().schema.names)
    assert any("Cylinders3D" in c for c in columns), columns
