"""`python -m baornn view ... --save X.rrd`: rerun's own reader loads the recording, which
holds the tip trail and the reference with one time point per tick; and `baornn.viz` draws
every baornn shape (the real classes, read back from the recording) and the target frames,
the run's own by default."""

from __future__ import annotations

import collections
import os
import subprocess
import sys
import time

import numpy as np
import pytest

import baornn

rr = pytest.importorskip("rerun", reason="needs baornn[viz] (rerun-sdk)")
viz = pytest.importorskip("baornn.viz")
from rerun.chunk import RrdReader  # noqa: E402


def read(path):
    """{entity: {"ticks": set, "time_ns": set, "static": bool, "columns": set}} from the
    recording, through rerun's reader."""
    reader = RrdReader(path)
    (entry,) = reader.recordings()
    assert entry.application_id == "baornn"
    out = collections.defaultdict(lambda: {"ticks": set(), "time_ns": set(), "static": False,
                                           "columns": set()})
    for chunk in reader.stream():
        e = out[chunk.entity_path]
        batch = chunk.to_record_batch()
        e["columns"].update(batch.schema.names)
        if chunk.is_static:
            e["static"] = True
            continue
        e["ticks"].update(batch.column("tick").to_pylist())
        e["time_ns"].update(batch.column("time").cast("int64").to_pylist())
    return out


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    path = tmp_path_factory.mktemp("viz") / "sub" / "circle.rrd"
    proc = subprocess.run(
        [sys.executable, "-m", "baornn", "view", "circle", "--solver", "baornn", "--duration",
         "3", "--save", str(path)],
        capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert "300 ticks" in proc.stdout
    return path, read(path)


def test_the_recording_loads_with_trail_and_reference_at_every_tick(recording):
    _, entities = recording
    run = baornn.track(baornn.iiwa14(), baornn.paper_trajectories()["circle"], duration=3.0,
                       seed=0, preset="paper")
    times = {round(t * 1e9) for t in run.t}
    for name in ("/world/tip/trail", "/world/reference/trail", "/world/tip", "/world/target",
                 "/world/robot/arm", "/world/robot/footprint", "/plots/position_error",
                 "/plots/error/x", "/plots/wheel_speed/left",
                 "/plots/joint_velocity/iiwa_joint_4"):
        assert name in entities, sorted(entities)
        assert entities[name]["ticks"] == set(range(len(run))), name
        assert len(entities[name]["time_ns"]) == len(run) == 300, name
        # Within a nanosecond: rerun keeps durations in whole nanoseconds.
        assert max(abs(a - b) for a, b in zip(sorted(entities[name]["time_ns"]),
                                               sorted(times))) <= 1, name
    assert entities["/world/reference/path"]["static"]
    assert any("LineStrips3D" in c for c in entities["/world/tip/trail"]["columns"])


def test_the_recording_holds_the_runs_numbers(recording):
    path, _ = recording
    run = baornn.track(baornn.iiwa14(), baornn.paper_trajectories()["circle"], duration=3.0,
                       seed=0, preset="paper")
    values = {}
    for chunk in RrdReader(path).stream():
        if chunk.entity_path in ("/plots/position_error", "/world/tip") and not chunk.is_static:
            batch = chunk.to_record_batch()
            col = next(n for n in batch.schema.names if n.endswith(("scalars", "positions")))
            ticks = batch.column("tick").to_pylist()
            for k, v in zip(ticks, batch.column(col).to_pylist()):
                values.setdefault(chunk.entity_path, {})[k] = v
    g = [values["/plots/position_error"][k][0] for k in range(len(run))]
    np.testing.assert_array_equal(g, run.position_error)
    tip = np.array([values["/world/tip"][k][0] for k in range(len(run))])
    # Positions are stored as float32.
    np.testing.assert_allclose(tip, run.tip, atol=1e-6)


def static_fields(path, entity):
    """{column name: value} of an entity's static chunk, read back through rerun's reader."""
    out = {}
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == entity and chunk.is_static:
            batch = chunk.to_record_batch()
            for name in batch.schema.names:
                out[name] = batch.column(name).to_pylist()[0]
    return out


def column(fields, suffix):
    (name,) = [n for n in fields if n.endswith(suffix)]
    return fields[name]


def test_every_baornn_shape_is_drawn_as_what_it_is(tmp_path):
    run = baornn.track(baornn.iiwa14(), baornn.paper_trajectories()["rectangle"], duration=0.5)
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90° about z
    obstacles = [baornn.Sphere((1.0, 0.5, 0.5), 0.1),
                 baornn.Capsule((0.0, 0.0, 0.0), (0.0, 0.3, 0.4), 0.05),
                 baornn.Box((0.0, 1.0, 0.2), (0.1, 0.2, 0.3), turn),
                 baornn.HalfSpace((0.0, 0.0, 1.0), -0.1),
                 {"points": [[0, 0, 0], [1, 1, 1]]}]
    frames = [run.robot.forward_pose(s) for s in run.states]
    path = viz.save(run, tmp_path / "obstacles.rrd", obstacles=obstacles, target_frames=frames)
    entities = read(path)
    kinds = ("Ellipsoids3D", "Capsules3D", "Boxes3D", "Boxes3D", "Points3D")
    for i, kind in enumerate(kinds):
        e = entities[f"/world/obstacles/{i}"]
        assert e["static"] and any(kind in c for c in e["columns"]), (i, e["columns"])
    sphere = static_fields(path, "/world/obstacles/0")
    np.testing.assert_allclose(column(sphere, "half_sizes"), [[0.1] * 3], rtol=1e-6)
    capsule = static_fields(path, "/world/obstacles/1")
    np.testing.assert_allclose(column(capsule, "lengths"), [0.5], rtol=1e-6)
    np.testing.assert_allclose(column(capsule, "radii"), [0.05], rtol=1e-6)
    # The capsule's +z turned by its axis-angle is the direction a → b.
    (axis_angle,) = column(capsule, "rotation_axis_angles")
    axis, angle = np.asarray(axis_angle["axis"]), axis_angle["angle"]
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    r = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    np.testing.assert_allclose(r @ [0, 0, 1], [0.0, 0.6, 0.8], atol=1e-6)
    box = static_fields(path, "/world/obstacles/2")
    np.testing.assert_allclose(column(box, "half_sizes"), [[0.1, 0.2, 0.3]], rtol=1e-6)
    # 90° about z: (x, y, z, w) = (0, 0, sin 45°, cos 45°).
    np.testing.assert_allclose(column(box, "quaternions"), [[0, 0, 2**-0.5, 2**-0.5]],
                               atol=1e-6)
    plane = static_fields(path, "/world/obstacles/3")
    np.testing.assert_allclose(column(plane, "centers"), [[0, 0, -0.1]], atol=1e-6)
    assert column(plane, "half_sizes")[0][2] == 0.0
    assert entities["/world/target/frame"]["ticks"] == set(range(len(run)))
    with pytest.raises(ValueError, match=r"obstacles\[0\]"):
        viz.log_run(run, viz.recording(), obstacles=[object()])
    with pytest.raises(ValueError, match="target_frames"):
        viz.log_run(run, viz.recording(), target_frames=frames[:-1])


def test_the_runs_own_obstacles_and_target_frames_are_drawn_by_default(tmp_path):
    down = np.diag([1.0, -1.0, -1.0])
    obstacles = [baornn.Box((1.0, 0.0, 0.3), (0.2, 0.2, 0.3)), baornn.HalfSpace((0, 0, 1), 0.0)]
    run = baornn.track(baornn.iiwa14(), baornn.paper_trajectories()["circle"].with_rotation(down),
                       duration=0.3, solver="dls", task="pose", obstacles=obstacles,
                       clearance=0.02)
    path = viz.save(run, tmp_path / "own.rrd")
    entities = read(path)
    assert {"/world/obstacles/0", "/world/obstacles/1"} <= set(entities)
    assert "/world/obstacles/2" not in entities
    assert entities["/world/target/frame"]["ticks"] == set(range(len(run)))
    # Asked for none: none drawn.
    bare = read(viz.save(run, tmp_path / "bare.rrd", obstacles=[], target_frames=False))
    assert not any(e.startswith("/world/obstacles") for e in bare)
    assert "/world/target/frame" not in bare


def test_view_refuses_bad_options(tmp_path):
    run = lambda *a: subprocess.run([sys.executable, "-m", "baornn", "view", *a],
                                    capture_output=True, text=True, timeout=120)
    bad = run("circle")
    assert bad.returncode == 2 and "--save" in bad.stderr
    bad = run("circle", "--save", str(tmp_path / "x.png"))
    assert bad.returncode == 2 and ".rrd" in bad.stderr
    bad = run("spiral", "--save", str(tmp_path / "x.rrd"))
    assert bad.returncode == 2 and "spiral" in bad.stderr
    bad = run("circle", "--ts", "-1", "--save", str(tmp_path / "x.rrd"))
    assert bad.returncode == 2 and "--ts" in bad.stderr
    assert not list(tmp_path.iterdir())


def test_spawn_without_a_display_says_so(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "baornn", "view", "circle", "--spawn"],
                          capture_output=True, text=True, timeout=120, env=env, cwd=tmp_path)
    assert proc.returncode == 2 and "no display" in proc.stderr and "--save" in proc.stderr
    assert time.perf_counter() - start < 60
