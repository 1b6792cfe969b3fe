"""`python -m baornn reproduce --quick`: the tables and figures are written, and hold what
the runs measured."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.image import imread

import baornn
from baornn import plot, reproduce


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    proc = subprocess.run(
        [sys.executable, "-m", "baornn", "reproduce", "--quick", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    return out, proc


def test_prints_table_and_progress(quick):
    _, proc = quick
    table1 = proc.stdout.split("\n\n")[0]
    lines = [l for l in table1.splitlines() if l.startswith("| ")]
    assert len(lines) == 1 + 9  # header and one row per (path, solver)
    assert "mean g (mm)" in lines[0]
    # 3 PSO runs (1 seed), 6 BAORNN (2 seeds), 3 DLS (one each: deterministic).
    assert "[1/12] pso" in proc.stderr and "[12/12] dls" in proc.stderr
    assert "57 figures in" in proc.stderr


def test_writes_the_three_tables(quick):
    out, proc = quick
    md = (out / "table1.md").read_text()
    assert md.count("\n| ") == 10 and "--quick" in md
    assert "DLS" in md and "deterministic" in md
    data = json.loads((out / "table1.json").read_text())
    assert data["config"]["duration"] == 4.0 and data["config"]["preset"] == "paper"
    assert data["config"]["dls_seeds"] == 1
    rows = data["rows"]
    assert [(r["trajectory"], r["solver"]) for r in rows] == [
        (p, s) for p in ("circle", "rectangle", "rhodonea") for s in ("baornn", "pso", "dls")
    ]
    assert len(data["runs"]) == 3 * (2 + 1 + 1)
    assert {r["solver"]: r["runs"] for r in rows} == {"baornn": 2, "pso": 1, "dls": 1}
    for r in rows:
        for key, _, _ in reproduce.COLUMNS:
            assert np.isfinite(r[key]) and r[key] > 0, (r["trajectory"], r["solver"], key)
        # BAORNN spends 4 evaluations a tick; DLS at most 3 (the start, a Jacobian pass and
        # the new state; fewer only if its 3 x 3 solve fails); PSO thousands.
        if r["solver"] == "baornn":
            assert r["evaluations_per_tick"] == 4.0
        elif r["solver"] == "dls":
            assert 1.0 < r["evaluations_per_tick"] <= 3.0
        else:
            assert r["evaluations_per_tick"] > 100
    with (out / "table1.csv").open() as f:
        table = list(csv.DictReader(f))
    assert len(table) == 9
    assert float(table[0]["settled_mean_g"]) == pytest.approx(rows[0]["settled_mean_g"], rel=1e-12)


def test_table_numbers_are_the_runs(quick):
    # The same run made here gives the table's per-run figures exactly (same seed, same
    # code), and the row is the mean of its runs.
    out, _ = quick
    data = json.loads((out / "table1.json").read_text())
    robot = baornn.iiwa14()
    circle = baornn.paper_trajectories()["circle"]
    for seed in (0, 1):
        run = baornn.track(robot, circle, duration=4.0, seed=seed, preset="paper")
        mine = run.metrics(2.0)
        theirs = next(
            r for r in data["runs"]
            if (r["trajectory"], r["solver"], r["seed"]) == ("circle", "baornn", seed)
        )
        for key in ("mean_g", "settled_mean_g", "settled_mean_ex", "evaluations_per_tick"):
            assert theirs[key] == mine[key], key
    per_run = [r["settled_mean_g"] for r in data["runs"]
               if (r["trajectory"], r["solver"]) == ("circle", "baornn")]
    assert data["rows"][0]["settled_mean_g"] == pytest.approx(np.mean(per_run), rel=1e-12)


def test_dls_row_is_its_one_run_and_any_seed_gives_it(quick):
    # DLS runs once per path because it is deterministic: check that claim (another seed,
    # the same run bit for bit) and that the table's DLS row is that run.
    out, _ = quick
    data = json.loads((out / "table1.json").read_text())
    robot = baornn.iiwa14()
    rectangle = baornn.paper_trajectories()["rectangle"]
    runs = [baornn.track(robot, rectangle, duration=4.0, solver="dls", seed=s, preset="paper")
            for s in (0, 12345)]
    np.testing.assert_array_equal(runs[0].states, runs[1].states)
    np.testing.assert_array_equal(runs[0].position_error, runs[1].position_error)
    mine = runs[0].metrics(2.0)
    theirs = [r for r in data["runs"] if (r["trajectory"], r["solver"]) == ("rectangle", "dls")]
    assert len(theirs) == 1 and theirs[0]["seed"] == 0
    row = next(r for r in data["rows"] if (r["trajectory"], r["solver"]) == ("rectangle", "dls"))
    for key in ("mean_g", "settled_mean_g", "settled_mean_ez", "evaluations_per_tick"):
        assert theirs[0][key] == mine[key] == row[key], key
    assert row["settled_mean_g_std"] == 0.0


def test_figures_are_real_pictures(quick):
    out, _ = quick
    pngs = sorted(out.glob("*.png"))
    names = {p.name for p in pngs}
    for path in ("circle", "rectangle", "rhodonea"):
        assert f"{path}_comparison.png" in names
        for solver in ("baornn", "pso", "dls"):
            for kind in ("motion", "joints", "cart", "tip", "error", "velocity"):
                assert f"{path}_{solver}_{kind}.png" in names
    assert len(pngs) == 3 * (3 * 6 + 1)
    for p in pngs:
        assert p.stat().st_size > 10_000, p.name
        img = imread(p)
        # Not a blank canvas: many distinct colours, and ink covering a fair share.
        rgb = (img.reshape(-1, img.shape[-1])[:, :3] * 255).round().astype(np.uint32)
        colours = np.unique(rgb[:, 0] << 16 | rgb[:, 1] << 8 | rgb[:, 2])
        assert len(colours) > 50, p.name
        assert (rgb.mean(axis=1) < 0.9 * 255).mean() > 0.01, p.name


def test_plot_functions_take_any_run(robot):
    paths = baornn.paper_trajectories()
    run = baornn.track(robot, paths["rectangle"], duration=0.5)
    other = baornn.track(robot, paths["rectangle"], duration=0.5, solver="pso", swarm_size=10)
    for fig in (
        plot.motion_3d(run),
        plot.joint_angles(run),
        plot.cart_states(run),
        plot.tip_vs_reference(run),
        plot.tracking_error(run),
        plot.tip_kinematics(run),
        plot.comparison([run, other]),
    ):
        assert fig.axes
    t, states, tip = plot.with_start(run)
    assert t[0] == 0.0 and len(t) == len(run) + 1
    np.testing.assert_array_equal(states[0], robot.home())
    np.testing.assert_array_equal(tip[1:], run.tip)
    corners = plot.cart_footprint(robot, (1.0, 2.0, np.pi / 2))
    np.testing.assert_allclose(corners.mean(axis=0), [1.0, 2.0], atol=1e-12)


def test_log_axes_say_when_g_is_floored(robot):
    # DLS with 8 iterations reaches g = 0 on the rectangle within a second: the log axis
    # draws it at the floor, and its label says so; BAORNN's g stays above it.
    rectangle = baornn.paper_trajectories()["rectangle"]
    dls = baornn.track(robot, rectangle, duration=1.0, solver="dls", iterations=8,
                       preset="paper")
    other = baornn.track(robot, rectangle, duration=1.0, preset="paper")
    assert dls.position_error.min() < 1e-12 < other.position_error.min()
    assert "below 1e-12 drawn at 1e-12" in plot.comparison([dls, other]).axes[0].get_ylabel()
    assert "below" in plot.tracking_error(dls).axes[1].get_ylabel()
    assert plot.comparison([other]).axes[0].get_ylabel() == "position error g (m)"
    assert plot.tracking_error(other).axes[1].get_ylabel() == "position error g = ‖e‖ (m)"


def test_finite_differences_are_exact_for_a_quadratic():
    t = np.linspace(0, 2, 41)
    x = np.c_[t**2, 3 * t, np.zeros_like(t)]
    v, a = plot.finite_differences(t, x)
    np.testing.assert_allclose(v[1:-1, 0], 2 * t[1:-1], atol=1e-12)
    np.testing.assert_allclose(v[:, 1], 3.0, atol=1e-12)
    np.testing.assert_allclose(a[2:-2, 0], 2.0, atol=1e-9)


def test_cli_usage_and_bad_options(tmp_path):
    run = lambda *a: subprocess.run([sys.executable, "-m", "baornn", *a],
                                    capture_output=True, text=True)
    assert run("--help").returncode == 0
    assert run("frobnicate").returncode == 2
    bad = run("reproduce", "--seeds", "0", "--out", str(tmp_path))
    assert bad.returncode == 2 and "--seeds" in bad.stderr
    bad = run("reproduce", "--duration", "1", "--out", str(tmp_path))
    assert bad.returncode == 2 and "--duration" in bad.stderr


# --- the same table from a cluster ---------------------------------------------------------

# What may differ between two runs of the same table: the timings, and the command line and
# executor recorded in its config.
TIMING = {"wall_time", "wall_time_per_tick"}


def _table(path):
    data = json.loads(path.read_text())
    strip = lambda rows: [{k: v for k, v in r.items() if k not in TIMING} for r in rows]
    config = {k: v for k, v in data["config"].items() if k not in ("command", "executor")}
    return config, strip(data["rows"]), strip(data["runs"])


def _reproduce_on(executor, out):
    return subprocess.run(
        [sys.executable, "-m", "baornn", "reproduce", "--quick", "--no-figures", "--out",
         str(out), "--executor", executor],
        capture_output=True, text=True, timeout=600,
    )


def test_dask_cluster_gives_the_same_table(quick, tmp_path):
    distributed = pytest.importorskip("distributed", reason="needs baornn[dask]")
    local, _ = quick
    # Two worker processes on the loopback: every run pickles its way to a worker and back.
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        address = cluster.scheduler_address.replace("tcp://", "dask://")
        proc = _reproduce_on(address, tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert f"on {address}" in proc.stderr
    data = json.loads((tmp_path / "table1.json").read_text())
    assert data["config"]["executor"] == address
    assert _table(tmp_path / "table1.json") == _table(local / "table1.json")


def test_ray_gives_the_same_table(quick, tmp_path):
    try:
        import ray

        assert ray.__version__
    except ImportError:
        message = "Ray is not installed (pip install 'baornn[ray]'): skipping the Ray sweep"
        print(message)
        pytest.skip(message)
    local, _ = quick
    proc = _reproduce_on("ray", tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert _table(tmp_path / "table1.json") == _table(local / "table1.json")


def test_physics_rows_beside_table_1(quick):
    pytest.importorskip("mujoco")
    out, proc = quick
    assert "Physics rows" in proc.stdout
    data = json.loads((out / "physics.json").read_text())
    rows = data["rows"]
    # --quick: the circle only, each solver at its defaults, without acceleration limits and
    # at the paper preset.
    assert [(r["trajectory"], r["solver"], r["setting"]) for r in rows] == [
        ("circle", s, setting) for s in ("baornn", "pso", "dls")
        for setting in ("default", "unlimited", "paper")
    ]
    for r in rows:
        assert r["ticks"] == 400 and r["completed"], r
        assert np.isfinite(r["settled_mean_g"]) and r["max_tilt_deg"] >= 0
    assert (out / "physics.md").read_text().count("\n| circle ") == 9
