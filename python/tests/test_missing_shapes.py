"""Obstacles never ignore a link silently: a robot whose chain has mesh-only links (TIAGo's
arm) is an error with obstacles, naming the links, unless it is given shapes or the caller
says they may be skipped; `with_chain_capsules` gives such a robot a model in one line, and
with it every solver keeps the arm out of a table, checked here against points sampled on
the arm's segments (from `robot.frame`, in numpy), not through the clearance code."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import baornn

CENTER, HALF = np.array([0.9, 0.0, 0.36]), np.array([0.3, 0.6, 0.36])
TABLE = baornn.Box(CENTER, HALF)  # a table top 0.72 m high, from the floor up
MARGIN, RADIUS = 0.03, 0.05
_K = 2 ** -0.5
# A vertical circle of 0.2 m around (0.75, 0, 0.85) whose bottom (t = 1.5 s) is 0.07 m into
# the table top.
PATH = baornn.Trajectory.circle([0.75, 0.0, 0.85], 0.2, 4.0, [_K, 0, _K], [_K, 0, -_K])
MESH_ONLY = ["base_link", "torso_lift_link", "arm_1_link", "arm_2_link", "arm_3_link",
             "arm_4_link", "arm_5_link", "arm_6_link"]


@pytest.fixture(scope="module")
def tiago(urdf_dir):
    return baornn.MobileManipulator.from_urdf(urdf_dir / "tiago_no_hand.urdf", "arm_tool_link")


@pytest.fixture(scope="module")
def capsuled(tiago):
    return tiago.with_chain_capsules(radius=RADIUS)


def _box_distance(p):
    """Signed distance of points (n, 3) to the table box."""
    d = np.abs(p - CENTER) - HALF
    return np.linalg.norm(np.maximum(d, 0.0), axis=1) + np.minimum(d.max(axis=1), 0.0)


def _chain_points(robot, state, n=21):
    """Points along the segments between the chain's joint origins, base link to tip."""
    chain = robot.frame_names[: robot.frame_names.index("arm_tool_link") + 1]
    p = np.array([robot.frame(name, state)[:3, 3] for name in chain])
    s = np.linspace(0.0, 1.0, n)[:, None]
    return np.concatenate([a + (b - a) * s for a, b in zip(p[:-1], p[1:])])


def test_obstacles_with_mesh_only_links_are_an_error_naming_them(tiago):
    assert tiago.links_without_collision == MESH_ONLY
    calls = [
        lambda: baornn.Controller(tiago, obstacles=[TABLE], clearance=MARGIN),
        lambda: baornn.track(tiago, PATH, duration=0.01, obstacles=[TABLE]),
        lambda: baornn.track_many(tiago, PATH, [1, 2], duration=0.01, obstacles=[TABLE]),
        lambda: baornn.Controller(tiago).set_obstacles([TABLE]),
        lambda: baornn.Controller(tiago).step(PATH(0.01), obstacles=[TABLE]),
    ]
    for call in calls:
        with pytest.raises(ValueError) as info:
            call()
        message = str(info.value)
        for link in MESH_ONLY:
            assert f'"{link}"' in message, message
        assert "with_chain_capsules" in message and "skip_links_without_shapes=True" in message
    # Said to skip them, the other shapes are checked.
    c = baornn.Controller(tiago, obstacles=[TABLE], clearance=MARGIN,
                          skip_links_without_shapes=True)
    assert c.params["skip_links_without_shapes"] is True
    with pytest.raises(TypeError, match="skip_links_without_shapes"):
        baornn.Controller(tiago, obstacles=[TABLE], skip_links_without_shapes="yes")


def _world(robot, link, state, capsule):
    pose = robot.frame(link, state)
    return (pose[:3, :3] @ capsule.a + pose[:3, 3], pose[:3, :3] @ capsule.b + pose[:3, 3])


def test_chain_capsules_run_between_the_joint_origins(tiago, capsuled):
    assert capsuled.links_without_collision == []
    # The file's 12 primitives are kept; one capsule per segment (9) and one along the
    # prismatic torso's travel are added.
    new = [(link, s) for link, s in capsuled.collision_shapes
           if (link, s) not in tiago.collision_shapes]
    assert len(capsuled.collision_shapes) == len(tiago.collision_shapes) + len(new)
    assert len(new) == tiago.dof + 2
    state = tiago.home()
    state[3:] = (tiago.lower + np.minimum(tiago.upper, 3.0)) / 2
    state[:3] = [0.3, -0.2, 0.7]
    assert 0.1 < state[3] < 0.3  # the torso half out
    base = tiago.frame("base_footprint", state)
    # Joint origins in the world, read from the frames: the torso joint's before its slide
    # (the base frame composed with the mount), the others at their child links' origins.
    torso_origin = (base @ tiago.mount)[:3, 3]
    links = ["torso_lift_link"] + [f"arm_{i}_link" for i in range(1, 8)] + ["arm_tool_link"]
    origins = [base[:3, 3], torso_origin] + [tiago.frame(l, state)[:3, 3] for l in links[1:]]
    segments = [(base[:3, 3], torso_origin), (tiago.frame("torso_lift_link", state)[:3, 3],
                                             origins[2])]
    segments += list(zip(origins[2:-1], origins[3:]))
    got = [_world(capsuled, link, state, c) for link, c in new]
    for c in (c for _, c in new):
        assert isinstance(c, baornn.Capsule) and c.radius == RADIUS
    for a, b in segments:
        assert any(np.allclose(a, ga, atol=1e-12) and np.allclose(b, gb, atol=1e-12)
                   for ga, gb in got), (a, b)
    # The torso's travel: from the joint origin at its lower limit (0) to its upper (0.35)
    # along its axis, joining segment 0 to segment 1 at every extension.
    axis = (tiago.frame("torso_lift_link", state)[:3, 3] - torso_origin) / state[3]
    rail = (torso_origin + tiago.lower[0] * axis, torso_origin + tiago.upper[0] * axis)
    assert any(np.allclose(rail[0], ga, atol=1e-12) and np.allclose(rail[1], gb, atol=1e-12)
               for ga, gb in got)
    # The model goes to a worker whole.
    back = pickle.loads(pickle.dumps(capsuled))
    assert back.collision_shapes == capsuled.collision_shapes
    assert back.links_without_collision == []


def test_chain_capsules_per_segment_and_bad_radii(tiago):
    radii = [None] + [0.04] * tiago.dof
    robot = tiago.with_chain_capsules(radius=radii)
    # Segment 0 (base to the torso joint) left out: the base's links stay listed.
    assert robot.links_without_collision == ["base_link"]
    # Segments 1..m, and no torso rail (it goes on segment 0's body).
    assert len(robot.collision_shapes) == len(tiago.collision_shapes) + tiago.dof
    for bad, exc in [(-0.01, ValueError), (float("nan"), ValueError), ([0.05] * 3, ValueError),
                     ("thick", TypeError), ([0.05] * tiago.dof + ["x"], TypeError)]:
        with pytest.raises(exc, match="radius"):
            tiago.with_chain_capsules(radius=bad)
    assert tiago.links_without_collision == MESH_ONLY  # unchanged


def test_the_shape_budget_error_says_how_many_and_what_to_do(capsuled):
    balls = [baornn.Sphere([0, 0, 0.01 * i], 0.01) for i in range(12)]
    robot = capsuled.with_collision_shapes({"arm_7_link": balls})
    n = len(robot.collision_shapes)
    assert n > 32
    with pytest.raises(ValueError) as info:
        baornn.Controller(robot, obstacles=[TABLE])
    message = str(info.value)
    assert f"{n} collision shapes" in message and "32" in message
    assert "with_collision_shapes" in message
    # TIAGo with its chain capsules and a few obstacles fits.
    baornn.Controller(capsuled, obstacles=[TABLE, baornn.HalfSpace([0, 0, 1], 0.0),
                                           baornn.Sphere([0, 1, 1], 0.1)])


def test_without_obstacles_the_path_drives_the_arm_into_the_table(capsuled):
    run = baornn.track(capsuled, PATH, duration=3.0, solver="dls", iterations=4, seed=3)
    deepest = min(_box_distance(_chain_points(capsuled, s)).min() for s in run.states)
    assert deepest < -0.03, deepest


# Mean g (m) of DLS over t >= 2.5 s (once it has come from home onto the path) where the
# target is at least 0.1 m above the table top: measured 0.0039 m with the table (max 0.059 m,
# just after the dip), 3.4e-7 m without it. DLS runs 6.5 s, through the second dip (t = 5.5 s),
# because its velocity damper slows the approach from home until after the first.
DLS_TRACKS = 0.01


@pytest.mark.parametrize("solver,kw", [
    ("baornn", dict(iterations=8, duration=3.0)),
    ("pso", dict(swarm_size=10, max_iterations=10, duration=3.0)),
    ("dls", dict(iterations=4, duration=6.5)),
])
def test_every_solver_keeps_the_arm_out_of_the_table(capsuled, solver, kw):
    # Without acceleration limits the margin is a hard guarantee (every state keeps it);
    # with them it holds to within what braking sweeps (the test after this one).
    run = baornn.track(capsuled, PATH, solver=solver, seed=3, obstacles=[TABLE],
                       clearance=MARGIN, joint_acceleration=float("inf"),
                       wheel_acceleration=float("inf"), **kw)
    # Independently of the clearance code: every sampled point of the arm's segments keeps
    # the capsule radius plus the margin from the box (1e-9 m for rounding).
    nearest = min(_box_distance(_chain_points(capsuled, s)).min() for s in run.states)
    print(f"{solver}: nearest point of the arm {nearest:.4f} m from the table")
    assert nearest >= RADIUS + MARGIN - 1e-9, nearest
    # ...and came within 5 cm of that: the table was in the way.
    assert nearest <= RADIUS + MARGIN + 0.05, nearest
    if solver == "dls":
        above = (PATH(run.t)[:, 2] >= CENTER[2] + HALF[2] + 0.1) & (run.t >= 2.5)
        g = run.position_error[above]
        assert len(g) > 150
        print(f"dls: mean g {g.mean():.4g} m where the target is clear of the table")
        assert g.mean() <= DLS_TRACKS, g.mean()


@pytest.mark.parametrize("solver,kw", [
    ("baornn", dict(iterations=8)),
    ("pso", dict(swarm_size=10, max_iterations=10)),
    ("dls", dict(iterations=4)),
])
def test_acceleration_limits_brake_before_the_table(capsuled, solver, kw):
    # Under acceleration limits the arm cannot stop where it stands: a state is admitted
    # only if braking hardest from it ends clear too. Testing the next state alone, every
    # solver ran 0.10-0.12 m into the table (reported clearance -0.10 to -0.12 m).
    run = baornn.track(capsuled, PATH, duration=6.5, solver=solver, seed=3, obstacles=[TABLE],
                       clearance=MARGIN, joint_acceleration=40.0, wheel_acceleration=40.0, **kw)
    nearest = min(_box_distance(_chain_points(capsuled, s)).min() for s in run.states)
    print(f"{solver}: nearest point of the arm {nearest:.4f} m from the table, reported "
          f"clearance {run.clearance.min():.4f} m (margin {MARGIN})")
    # No contact. The margin itself holds only approximately under acceleration limits (the
    # stopping state is where braking ends, not the path to it): measured 0.0294 m (DLS),
    # 0.0300 (BAORNN), 0.0093 (PSO) against 0.03.
    assert nearest > RADIUS, nearest
    assert run.clearance.min() > 0.0, run.clearance.min()
