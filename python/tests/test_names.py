"""The names of issue 22: each new name answers what the old one did, `position_error` and
`task_value` say which quantity is which for every task, `arm_forward_in_base_link` answers
in the URDF base link's frame (checked against pinocchio), one solver list."""

from __future__ import annotations

import numpy as np
import pytest

import baornn

DOWN = np.diag([1.0, -1.0, -1.0])


@pytest.fixture(scope="module")
def robot():
    return baornn.iiwa14()


@pytest.fixture(scope="module")
def circle_down():
    return baornn.paper_trajectories()["circle"].with_rotation(DOWN)


def test_oriented_box_is_box():
    assert baornn.OrientedBox is baornn.Box
    assert "OrientedBox" in baornn.__all__


def test_run_position_error_is_the_objective_and_task_value_the_minimised(robot, circle_down):
    run = baornn.track(robot, circle_down, duration=0.3, solver="dls", iterations=2,
                       task="pose")
    e = np.linalg.norm(run.tip - run.reference, axis=1)
    with pytest.warns(DeprecationWarning, match=r"Run\.objective is deprecated.*position_error"):
        assert np.array_equal(run.position_error, run.objective)
    np.testing.assert_allclose(run.position_error, e, rtol=0, atol=1e-12)
    # The pose task adds the weighted rotation error: the value it minimised is larger.
    w = run.params["rotation_weight"]
    np.testing.assert_allclose(run.task_value, np.hypot(e, w * run.rotation_error),
                               rtol=1e-9, atol=1e-12)
    assert (run.task_value > run.position_error + 1e-9).any()


def test_run_task_value_of_the_position_task_is_the_position_error(robot):
    run = baornn.track(robot, baornn.paper_trajectories()["circle"], duration=0.3, seed=1)
    assert np.array_equal(run.task_value, run.position_error)


def test_step_result_names(robot, circle_down):
    c = baornn.Controller(robot, solver="dls", iterations=2, task="pose")
    for k in range(5):
        t = (k + 1) * 0.01
        target = circle_down(t)
        out = c.step(target, rotation=circle_down.rotation(t))
        assert out.task_value == out.objective
        assert out.position_error == pytest.approx(np.linalg.norm(target - out.tip), abs=1e-12)
    assert out.task_value > out.position_error
    c = baornn.Controller(robot, seed=3)
    out = c.step(baornn.paper_trajectories()["circle"](0.01))
    assert out.position_error == out.objective == out.task_value


def test_step_and_run_agree_on_every_name(robot, circle_down):
    run = baornn.track(robot, circle_down, duration=0.05, solver="dls", task="pose")
    c = baornn.Controller(robot, solver="dls", task="pose")
    for k in range(len(run)):
        t = (k + 1) * 0.01
        out = c.step(circle_down(t), rotation=circle_down.rotation(t))
        assert out.position_error == run.position_error[k]
        assert out.task_value == run.task_value[k]


def test_arm_forward_in_base_link_of_the_builtin_robot(robot):
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = rng.uniform(-1.0, 1.0, robot.dof)
        state = np.concatenate([[0.0, 0.0, 0.0], q])
        p = robot.arm_forward_in_base_link(q)
        np.testing.assert_allclose(p, robot.forward(state), rtol=0, atol=1e-12)
        m = robot.mount
        np.testing.assert_allclose(p, m[:3, :3] @ robot.arm_forward(q) + m[:3, 3],
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(robot.arm_pose_in_base_link(q), m @ robot.arm_pose(q),
                                   rtol=0, atol=1e-12)


def test_tiago_arm_forward_in_base_link_matches_pinocchio(urdf_dir, fk_reference):
    case = next(c for c in fk_reference["cases"] if c["urdf"] == "tiago_no_hand.urdf")
    assert case["base"] == "base_footprint"
    tiago = baornn.MobileManipulator.from_urdf(urdf_dir / "tiago_no_hand.urdf", case["tip"])
    assert tiago.joint_names == case["joints"]
    # TIAGo's leading fixed joints make a mount far from the identity: the frames differ.
    assert np.linalg.norm(tiago.mount[:3, 3]) > 0.1
    for sample in case["samples"]:
        q = np.array(sample["q"])
        want = np.array(sample["position"])
        np.testing.assert_allclose(tiago.arm_forward_in_base_link(q), want, rtol=0, atol=1e-9)
        pose = tiago.arm_pose_in_base_link(q)
        np.testing.assert_allclose(pose[:3, 3], want, rtol=0, atol=1e-9)
        np.testing.assert_allclose(pose[:3, :3], np.array(sample["rotation"]), rtol=0,
                                   atol=1e-9)
        assert np.linalg.norm(tiago.arm_forward(q) - want) > 0.1


def test_one_solver_list():
    from baornn import reproduce, scenarios
    from baornn.frontier import planning

    assert baornn.SOLVERS == ["baornn", "pso", "dls"]
    for module in (reproduce, scenarios, planning):
        assert module.SOLVERS == tuple(baornn.SOLVERS), module.__name__
    sim_table = pytest.importorskip("baornn.sim.table")
    assert sim_table.SOLVERS == tuple(baornn.SOLVERS)


def test_every_run_kind_keeps_objective_as_a_deprecated_position_error(robot, tmp_path):
    from baornn import sweeps

    run = baornn.track(robot, baornn.paper_trajectories()["circle"], duration=0.1,
                       solver="dls")
    record = sweeps.RunRecord(run)
    saved = baornn.load_run(baornn.save_run(run, tmp_path / "run.npz"))
    for r in (record, saved):
        np.testing.assert_array_equal(r.position_error, run.position_error)
        np.testing.assert_array_equal(r.task_value, run.task_value)
        with pytest.warns(DeprecationWarning, match=f"{type(r).__name__}.objective.*position_error"):
            np.testing.assert_array_equal(r.objective, run.position_error)


def test_a_version_1_run_file_loads_its_objective_as_the_position_error(robot, tmp_path):
    import json

    run = baornn.track(robot, baornn.paper_trajectories()["circle"], duration=0.1,
                       solver="dls")
    path = baornn.save_run(run, tmp_path / "new.npz")
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    # A file as version 1 wrote it: the position error under "objective", no task value.
    meta = json.loads(str(arrays.pop("meta")))
    meta["version"] = 1
    arrays["objective"] = arrays.pop("position_error")
    del arrays["task_value"]
    old = tmp_path / "old.npz"
    np.savez(old, meta=np.array(json.dumps(meta)), **arrays)
    saved = baornn.load_run(old)
    np.testing.assert_array_equal(saved.position_error, run.position_error)
    assert not hasattr(saved, "task_value")
