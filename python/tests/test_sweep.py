"""`baornn.sweep` and what it needs: every object of a run pickles (to reach a worker
process), results come back in config order and equal the runs made directly, and bad
executors fail fast with a message that says what is wrong."""

from __future__ import annotations

import concurrent.futures as cf
import pickle
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import baornn
from baornn import sweeps

# A two-joint arm, enough to check that a URDF robot pickles without its file.
URDF = """<robot name="two">
  <link name="base"/><link name="l1"/><link name="tool"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="1.5" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="tool"/>
    <origin xyz="0.4 0 0" rpy="0.1 0.2 0.3"/><axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" velocity="2" effort="1"/></joint>
</robot>"""


def _same_runs(a, b):
    for name in ("states", "tip", "position_error", "wheel_speeds", "evaluations"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_carts_and_robots_pickle(tmp_path):
    cart = baornn.DiffDriveCart(r=0.12, R=0.3, L=0.35, d=0.05, phi_max=8.0,
                                mount=(0.1, -0.05, 0.02), mount_yaw=0.25)
    assert pickle.loads(pickle.dumps(cart)) == cart
    robot = baornn.iiwa14(cart)
    copy = pickle.loads(pickle.dumps(robot))
    assert copy.cart == cart and copy.joint_names == robot.joint_names
    state = robot.home() + 0.1
    np.testing.assert_array_equal(copy.frame_positions(state), robot.frame_positions(state))
    # A URDF robot read from a file pickles as its text: the copy needs no file.
    path = tmp_path / "two.urdf"
    path.write_text(URDF)
    urdf = baornn.MobileManipulator.from_urdf(path, "tool", "base", base=cart)
    data = pickle.dumps(urdf)
    path.unlink()
    copy = pickle.loads(data)
    assert copy.joint_names == ["j1", "j2"] and copy.cart == cart
    np.testing.assert_array_equal(copy.upper, urdf.upper)
    np.testing.assert_array_equal(copy.max_velocity, urdf.max_velocity)
    s = np.array([0.3, -0.2, 0.4, 0.5, -0.7])
    np.testing.assert_array_equal(copy.forward_pose(s), urdf.forward_pose(s))
    text = baornn.MobileManipulator.from_urdf(URDF, "tool", "base")
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(text)).forward(s), text.forward(s))
    # Every base kind, a mount and a tool offset survive too.
    mount = np.eye(4)
    mount[:3, 3] = [0.1, 0.0, 0.5]
    tool = np.eye(4)
    tool[2, 3] = 0.12
    for base in (baornn.FixedBase(), baornn.OmniBase(0.5, 0.4, 1.0)):
        robot = baornn.iiwa14(base=base, mount=mount).with_tool(tool)
        copy = pickle.loads(pickle.dumps(robot))
        assert copy.base == base
        state = robot.home() + 0.1
        np.testing.assert_array_equal(copy.forward_pose(state), robot.forward_pose(state))
    omni = baornn.MobileManipulator.from_urdf(
        URDF, "tool", "base", base="omni", max_body_velocity=(1.0, 1.0, 1.0)
    )
    assert pickle.loads(pickle.dumps(omni)).base == omni.base


@pytest.mark.parametrize("make", [
    lambda: baornn.paper_trajectories()["circle"],
    lambda: baornn.paper_trajectories()["rectangle"],
    lambda: baornn.paper_trajectories()["rhodonea"],
    # Plane vectors that the constructor orthonormalises: the copy keeps them bit for bit.
    lambda: baornn.Trajectory.circle([1.0, 0.2, 0.9], 0.3, 7.0, a=[1, 1, 0.1], b=[0, 1, 1]),
    lambda: baornn.Trajectory.rhodonea([1.0, 0.0, 1.0], 0.2, None, 3.0, a=[1, 0.2, 0],
                                       b=[0.1, 1, 0.3]),
    lambda: baornn.Trajectory.rectangle([[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
                                        [0, 1, 2.5, 3, 4.2]),
    lambda: baornn.Trajectory.from_samples([0, 1, 3], [[0, 0, 1], [1, 0, 1], [1, 2, 0.5]]),
])
def test_trajectories_pickle_exactly(make):
    path = make()
    copy = pickle.loads(pickle.dumps(path))
    assert copy.kind == path.kind and copy.period == path.period
    t = np.linspace(-1.0, 25.0, 2001)
    np.testing.assert_array_equal(copy(t), path(t))
    for key, value in path.params.items():
        np.testing.assert_array_equal(copy.params[key], value, err_msg=key)


def test_unpickling_checks_its_input():
    with pytest.raises(ValueError, match="kind"):
        baornn.Trajectory._unpickle("spiral", {})
    params = baornn.paper_trajectories()["circle"].params
    with pytest.raises(ValueError, match="radius"):
        baornn.Trajectory._unpickle("circle", {k: v for k, v in params.items() if k != "radius"})
    with pytest.raises(ValueError, match="orthonormal"):
        baornn.Trajectory._unpickle("circle", {**params, "b": np.array([1.0, 1.0, 0.0])})


def test_sweep_is_the_runs_in_config_order(robot):
    circle = baornn.paper_trajectories()["circle"]
    configs = [
        {"trajectory": "circle", "duration": 1.0, "seed": 3},
        {"trajectory": circle, "duration": 1.5, "solver": "pso", "swarm_size": 10,
         "max_iterations": 4, "seed": 1, "robot": robot},
        {"trajectory": "rhodonea", "duration": 0.5, "solver": "dls", "iterations": 2,
         "preset": "paper", "ts": 0.005},
    ]
    rows = baornn.sweep(configs, jobs=2, progress=False,
                        cost=lambda c: c["duration"] * (100 if c.get("solver") == "pso" else 1))
    direct = [
        baornn.track(robot, circle, duration=1.0, seed=3),
        baornn.track(robot, circle, duration=1.5, solver="pso", swarm_size=10,
                     max_iterations=4, seed=1),
        baornn.track(robot, baornn.paper_trajectories()["rhodonea"], duration=0.5,
                     solver="dls", iterations=2, preset="paper", ts=0.005),
    ]
    for row, run in zip(rows, direct):
        m = run.metrics(2.0)
        for key in ("solver", "seed", "mean_g", "settled_mean_g", "evaluations_per_tick"):
            assert row[key] == m[key], key
        assert row["ticks"] == len(run) and row["params"] == run.params
        assert 0 < row["cpu_time"]
    # Whole runs come back as RunRecords that pickle and stand in for the Run.
    (rec,) = baornn.sweep(configs[1:2], fn=sweeps.record, progress=False)
    rec = pickle.loads(pickle.dumps(rec))
    _same_runs(rec, direct[1])
    timing = {"wall_time", "wall_time_per_tick"}
    mine, theirs = rec.metrics(2.0), direct[1].metrics(2.0)
    assert {k: v for k, v in mine.items() if k not in timing} == {
        k: v for k, v in theirs.items() if k not in timing}
    with pytest.raises(ValueError, match="settle"):
        rec.metrics(3.0)


def test_sweep_takes_any_executor_and_any_fn():
    with cf.ThreadPoolExecutor(1) as pool:
        out = baornn.sweep(range(5), pool, fn=abs, progress=False)
        assert not pool._shutdown  # a given executor is used, not shut down
    assert out == [0, 1, 2, 3, 4]
    seen = []
    baornn.sweep([-1, -2], fn=abs, progress=False, on_result=lambda k, r, d, n: seen.append(
        (k, r, n)))
    assert sorted(seen) == [(0, 1, 2), (1, 2, 2)]


def test_bad_configs_fail_before_anything_runs():
    good = {"trajectory": "circle", "duration": 1.0}
    with pytest.raises(ValueError, match="trajectory"):
        baornn.sweep([good, {"trajectory": "spiral"}], progress=False)
    with pytest.raises(TypeError, match="trajectory"):
        baornn.sweep([{"duration": 1.0}], progress=False)
    with pytest.raises(ValueError, match="solver"):
        baornn.sweep([good, {"trajectory": "circle", "solver": "newton"}], progress=False)
    with pytest.raises(TypeError, match="robot"):
        baornn.sweep([{"trajectory": "circle", "robot": "iiwa"}], progress=False)


@pytest.mark.parametrize("spec", ["dask", "dask://", "dask://host", "dask://host:port",
                                  "tcp://127.0.0.1:8786", "ray:/x", "ray://:10001", "mpi",
                                  "dask://127.0.0.1:99999"])
def test_unknown_executors_are_value_errors(spec):
    with pytest.raises(ValueError, match="^executor: "):
        sweeps.parse(spec)
    with pytest.raises(ValueError, match="^executor: "):
        baornn.sweep([1], spec, fn=abs, progress=False)


def _closed_port():
    # A port on the loopback that nothing listens on: bind, read the number, close.
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("scheme", ["dask", "ray"])
def test_unreachable_scheduler_fails_fast(scheme):
    port = _closed_port()
    start = time.perf_counter()
    with pytest.raises(ConnectionError, match=f"127.0.0.1:{port}"):
        baornn.sweep([1], f"{scheme}://127.0.0.1:{port}", fn=abs, progress=False)
    assert time.perf_counter() - start < 6.0


@pytest.mark.parametrize("command", ["reproduce", "frontier"])
def test_cli_executor_errors_leave_out_untouched(tmp_path, command):
    out = tmp_path / "out"
    run = lambda *a: subprocess.run(
        [sys.executable, "-m", "baornn", command, "--quick", "--out", str(out), *a],
        capture_output=True, text=True, timeout=120)
    bad = run("--executor", "slurm://cluster:1")
    assert bad.returncode == 2 and "--executor: unknown 'slurm://cluster:1'" in bad.stderr
    start = time.perf_counter()
    gone = run("--executor", f"dask://127.0.0.1:{_closed_port()}")
    assert gone.returncode == 2 and "cannot reach the Dask scheduler" in gone.stderr, gone.stderr
    assert time.perf_counter() - start < 30.0  # interpreter start-up included
    assert not out.exists()


def test_missing_extras_name_themselves(tmp_path):
    # Run with the extras' modules made unimportable.
    code = (
        "import sys; sys.modules['distributed'] = None; sys.modules['ray'] = None; "
        "sys.modules['rerun'] = None\n"
        "import baornn\n"
        "for spec in ('dask://127.0.0.1:1', 'ray'):\n"
        "    try:\n"
        "        baornn.sweep([1], spec, fn=abs, progress=False)\n"
        "    except ImportError as e:\n"
        "        print(e)\n"
        "from baornn.__main__ import main\n"
        "sys.exit(main(['view', 'circle', '--save', sys.argv[1]]))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code, str(tmp_path / "x.rrd")],
                          capture_output=True, text=True, timeout=120)
    # The command right for how baornn is installed here (see test_cli for both kinds).
    from baornn._install import pip_hint

    # The missing module is named, with the command (an extra from a source or index install,
    # the extra's own requirement from a wheel file).
    assert pip_hint("dask") in proc.stdout and "'distributed'" in proc.stdout
    assert pip_hint("ray") in proc.stdout
    assert proc.returncode == 2 and pip_hint("viz") in proc.stderr
    assert not (tmp_path / "x.rrd").exists()


def test_progress_bar_counts_runs(capsys):
    baornn.sweep(range(3), fn=abs, progress=True, desc="demo")
    err = capsys.readouterr().err
    assert "demo 3/3" in err and "100%" in err
    # Off when asked, and (None) when stderr is not a terminal, as under pytest.
    baornn.sweep(range(3), fn=abs, progress=False)
    baornn.sweep(range(3), fn=abs)
    assert capsys.readouterr().err == ""
