"""Controller and track: determinism, Python loop == Rust loop, feasibility, metrics."""

from __future__ import annotations

import numpy as np
import pytest

import baornn

# A small swarm keeps the PSO cases quick; the solver is the same code at any size.
PSO = {"solver": "pso", "swarm_size": 20}
SOLVERS = [
    pytest.param({"solver": "baornn"}, id="baornn"),
    pytest.param(PSO, id="pso"),
    pytest.param({"solver": "dls"}, id="dls"),
]


@pytest.fixture(scope="module")
def paths():
    return baornn.paper_trajectories()


def test_paper_trajectories(paths):
    assert sorted(paths) == ["circle", "rectangle", "rhodonea"]
    circle = paths["circle"]
    assert circle.kind == "circle" and circle.period == 20.0
    t = np.linspace(0.0, 20.0, 401)
    xyz = circle(t)
    assert xyz.shape == (401, 3)
    np.testing.assert_allclose(np.linalg.norm(xyz[:, :2] - [1.0, 0.0], axis=1), 0.5, atol=1e-12)
    np.testing.assert_allclose(xyz[:, 2], 1.0, atol=1e-15)
    np.testing.assert_array_equal(circle(np.array([3.7]))[0], circle(3.7))
    rect = paths["rectangle"]
    np.testing.assert_allclose(rect(5.0), [1.4, -0.4, 1.0], atol=1e-12)
    np.testing.assert_allclose(rect(2.5), [1.0, -0.4, 1.0], atol=1e-12)
    np.testing.assert_allclose(rect(22.5), rect(2.5), atol=1e-12)


def test_custom_trajectories():
    c = baornn.Trajectory.circle([0, 0, 1], 0.2, 4.0, a=(0, 1, 0), b=(0, 0, 1))
    np.testing.assert_allclose(c(1.0), [0, 0, 1.2], atol=1e-12)
    r = baornn.Trajectory.rectangle(
        [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], [0, 1, 2, 3, 4]
    )
    assert r.period == 4.0
    np.testing.assert_allclose(r(3.5), [0, 0.5, 1], atol=1e-12)
    rose = baornn.Trajectory.rhodonea([1, 0, 1], 0.3)
    assert rose.period is None
    # phi = t: cos(2t)·0.3 along (cos t, sin t).
    t = 0.4
    expected = np.array([1, 0, 1]) + 0.3 * np.cos(2 * t) * np.array([np.cos(t), np.sin(t), 0])
    np.testing.assert_allclose(rose(t), expected, atol=1e-12)
    s = baornn.Trajectory.from_samples([0.0, 1.0, 3.0], [[0, 0, 0], [1, 0, 0], [1, 2, 0]])
    np.testing.assert_allclose(s(2.0), [1, 1, 0], atol=1e-12)
    np.testing.assert_allclose(s(-1.0), [0, 0, 0])
    np.testing.assert_allclose(s(9.0), [1, 2, 0])


@pytest.mark.parametrize("kw", SOLVERS)
def test_same_seed_same_run(robot, paths, kw):
    a = baornn.track(robot, paths["rhodonea"], duration=1.0, seed=11, **kw)
    b = baornn.track(robot, paths["rhodonea"], duration=1.0, seed=11, **kw)
    c = baornn.track(robot, paths["rhodonea"], duration=1.0, seed=12, **kw)
    for name in ["states", "tip", "reference", "error", "position_error", "task_value",
                 "wheel_speeds", "evaluations"]:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    if kw["solver"] == "dls":
        # DLS draws no random numbers: the seed changes nothing.
        np.testing.assert_array_equal(a.states, c.states)
    else:
        assert not np.array_equal(a.states, c.states)


@pytest.mark.parametrize("kw", SOLVERS)
@pytest.mark.parametrize("preset", [None, "paper"])
def test_python_step_loop_equals_track(robot, paths, kw, preset):
    traj = paths["circle"]
    ts = 0.01
    run = baornn.track(robot, traj, duration=0.8, ts=ts, seed=3, preset=preset, **kw)
    ctl = baornn.Controller(robot, ts=ts, seed=3, preset=preset, **kw)
    steps = [ctl.step(traj((k + 1) * ts)) for k in range(len(run))]
    assert len(run) == 80
    np.testing.assert_array_equal(np.array([s.state for s in steps]), run.states)
    np.testing.assert_array_equal(np.array([s.position_error for s in steps]), run.position_error)
    np.testing.assert_array_equal(np.array([s.wheel_speeds for s in steps]), run.wheel_speeds)
    np.testing.assert_array_equal(np.array([s.evaluations for s in steps]), run.evaluations)
    np.testing.assert_array_equal(np.array([s.tip for s in steps]), run.tip)
    np.testing.assert_array_equal(run.t, (np.arange(80) + 1) * ts)
    np.testing.assert_array_equal(run.reference, traj(run.t))
    np.testing.assert_array_equal(run.error, run.tip - run.reference)
    # reset() replays the same run.
    ctl.reset()
    np.testing.assert_array_equal(ctl.state, robot.home())
    again = [ctl.step(traj((k + 1) * ts)).state for k in range(len(run))]
    np.testing.assert_array_equal(np.array(again), run.states)


def _check_feasible(robot, run, joint_velocity_limits):
    cart = robot.cart
    ts = run.ts
    states = np.vstack([run.initial_state, run.states])
    q = states[:, 3:]
    assert np.all(q >= robot.lower - 1e-12) and np.all(q <= robot.upper + 1e-12)
    w = run.wheel_speeds
    assert np.all(np.abs(w) <= cart.phi_max * (1 + 1e-12))
    for k in range(len(run)):
        start, end = states[k, :3], states[k + 1, :3]
        # The step is an arc the wheels can drive (discrete eq. 8) ...
        assert abs(cart.step_residual(start, end)) < 1e-12
        # ... with the wheel speeds the run reports.
        np.testing.assert_allclose(cart.wheel_speeds_between(start, end, ts), w[k], atol=1e-9)
    dq = np.abs(np.diff(q, axis=0))
    if joint_velocity_limits:
        assert np.all(dq <= robot.max_velocity * ts * (1 + 1e-9))
    return dq


@pytest.mark.parametrize("kw", SOLVERS)
@pytest.mark.parametrize("name", ["circle", "rectangle", "rhodonea"])
def test_every_state_is_feasible(robot, paths, kw, name):
    run = baornn.track(robot, paths[name], duration=2.0, seed=1, **kw)
    _check_feasible(robot, run, joint_velocity_limits=True)
    # Not a vacuous check: the wheels turn, the cart leaves the origin and the tip closes
    # most of the metre or so to the path.
    assert np.abs(run.wheel_speeds).max() > 1.0
    assert np.linalg.norm(run.states[-1, :2]) > 0.02
    assert run.position_error[-1] < run.position_error[0] / 10


@pytest.mark.parametrize("kw", SOLVERS)
def test_paper_preset_drops_joint_velocity_limits(robot, paths, kw):
    run = baornn.track(robot, paths["circle"], duration=1.0, preset="paper", **kw)
    dq = _check_feasible(robot, run, joint_velocity_limits=False)
    assert run.params["joint_velocity_limits"] is False
    default = baornn.track(robot, paths["circle"], duration=1.0, **kw)
    assert default.params["joint_velocity_limits"] is True
    # Without the limits the first steps exceed what the joints may do in one tick.
    if kw["solver"] in ("baornn", "dls"):
        assert np.any(dq > robot.max_velocity * run.ts)


def test_tracking_converges_and_metrics_agree(robot, paths):
    run = baornn.track(robot, paths["circle"], duration=6.0, preset="paper", seed=0)
    m = run.metrics(settle=2.0)
    settled = run.t >= 2.0 - 1e-9
    assert m["ticks"] == 600 and m["settled_ticks"] == int(settled.sum())
    assert m["mean_g"] == pytest.approx(run.position_error.mean(), rel=1e-12)
    assert m["settled_mean_g"] == pytest.approx(run.position_error[settled].mean(), rel=1e-12)
    abs_e = np.abs(run.error[settled]).mean(axis=0)
    np.testing.assert_allclose(
        [m["settled_mean_ex"], m["settled_mean_ey"], m["settled_mean_ez"]], abs_e, rtol=1e-12
    )
    assert m["evaluations_per_tick"] == pytest.approx(run.evaluations.mean())
    assert m["wall_time"] == run.wall_time > 0
    # Converged: the settled error is a small fraction of the 0.5 m+ start distance.
    assert m["settled_mean_g"] < 0.02 < m["max_g"]
    assert m["solver"] == "baornn" and m["trajectory"] == "circle"


def test_baornn_never_worsens_within_a_tick(robot, paths):
    # Without acceleration limits a tick starts at Θ_k; with them it starts where braking
    # allows (FeasibleSet::start), which may be worse than Θ_k.
    ctl = baornn.Controller(robot, seed=4, joint_acceleration=float("inf"),
                            wheel_acceleration=float("inf"))
    traj = paths["rhodonea"]
    for k in range(200):
        target = traj((k + 1) * 0.01)
        before = np.linalg.norm(target - robot.forward(ctl.state))
        res = ctl.step(target)
        # numpy's norm and Rust's may differ in the last bit.
        assert res.objective <= before * (1 + 1e-14)
        assert res.objective == pytest.approx(np.linalg.norm(target - res.tip), abs=1e-15)
        np.testing.assert_array_equal(res.state, ctl.state)
    assert ctl.ticks == 200


def test_iterations_and_params(robot, paths):
    ctl = baornn.Controller(robot, iterations=5, kappa=8.0, step_rule="linear")
    p = ctl.params
    assert (p["iterations"], p["kappa"], p["step_rule"]) == (5, 8.0, "linear")
    assert ctl.step(paths["circle"](0.01)).evaluations == 1 + 3 * 5
    pso = baornn.Controller(robot, solver="pso", iterations=3, swarm_size=10)
    res = pso.step(paths["circle"](0.01))
    assert res.iterations <= 3 and res.evaluations <= 10 * 4
    assert pso.params["max_iterations"] == 3
    dls = baornn.Controller(robot, solver="dls", iterations=4, damping=0.1)
    assert (dls.params["iterations"], dls.params["damping"]) == (4, 0.1)
    assert dls.step(paths["circle"](0.01)).iterations <= 4
    assert baornn.SOLVERS == ["baornn", "pso", "dls"]


def test_runs_on_two_threads_equal_the_sequential_runs(robot, paths):
    # Two PSO runs on two threads: both finish and equal the sequential runs (the loop holds
    # no Python state, so threads cannot interleave into it). That the GIL is released is
    # test_gil.py's to show: this test would pass with the GIL held.
    import threading

    out = {}

    def work(seed):
        out[seed] = baornn.track(robot, paths["circle"], duration=0.3, seed=seed, **PSO)

    threads = [threading.Thread(target=work, args=(s,)) for s in (1, 2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s in (1, 2):
        alone = baornn.track(robot, paths["circle"], duration=0.3, seed=s, **PSO)
        np.testing.assert_array_equal(out[s].states, alone.states)


def test_urdf_robot_tracks(urdf_dir, paths):
    tiago = baornn.MobileManipulator.from_urdf(
        urdf_dir / "tiago_no_hand.urdf", "arm_tool_link", "base_footprint"
    )
    run = baornn.track(tiago, paths["circle"], duration=1.0, seed=0)
    assert run.states.shape == (100, 3 + 8)
    _check_feasible(tiago, run, joint_velocity_limits=True)
