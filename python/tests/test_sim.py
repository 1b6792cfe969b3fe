"""`baornn.sim`: the MuJoCo model agrees with baornn's kinematics, the closed loop tracks
with commands a physical robot can follow, and bad input gets clear errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import baornn

mujoco = pytest.importorskip("mujoco")
from baornn import sim  # noqa: E402

TIAGO = Path(__file__).resolve().parents[2] / "crates/mm-kinematics/tests/data/urdf/tiago_no_hand.urdf"


def _robots():
    return {
        "diff_drive": baornn.iiwa14(),
        "fixed": baornn.iiwa14(base=baornn.FixedBase()),
        "omni": baornn.iiwa14(base=baornn.OmniBase()),
        "rail": baornn.iiwa14(base=baornn.RailBase(v_max=0.5)),
        "tiago": baornn.MobileManipulator.from_urdf(TIAGO, "arm_tool_link"),
    }


@pytest.mark.parametrize("name", ["diff_drive", "fixed", "omni", "rail", "tiago"])
def test_tip_site_equals_forward_kinematics(name):
    robot = _robots()[name]
    rng = np.random.default_rng(7)
    home = robot.home()
    home[:3] = [0.3, -0.2, 0.4]
    model = sim.build(robot, home)
    data = mujoco.MjData(model.model)
    worst = worst_rot = 0.0
    for _ in range(1000):
        state = np.concatenate([rng.uniform(-3, 3, 2), rng.uniform(-7, 7, 1),
                                rng.uniform(robot.lower, robot.upper)])
        if name == "fixed":
            state[:3] = home[:3]  # a fixed base stays where the model put it
        if name == "rail":
            # Anywhere on the rail the model was built with: through home's (x, y) along
            # its heading, which stays.
            along = state[0]
            state[:3] = home[:3] + along * np.array([np.cos(home[2]), np.sin(home[2]), 0.0])
        model.set_state(data, state)
        worst = max(worst, float(np.abs(model.tip(data) - robot.forward(state)).max()))
        # The orientation too: a wrong sign on the last joint's axis moves no tip position.
        rotation = data.site_xmat[model.tip_site].reshape(3, 3)
        worst_rot = max(worst_rot, float(np.abs(rotation - robot.forward_pose(state)[:3, :3]).max()))
    assert worst < 1e-9, worst
    assert worst_rot < 1e-9, worst_rot


def test_builtin_iiwa14_carries_the_drake_dynamics():
    model = sim.build(baornn.iiwa14())
    m = model.model
    links = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"iiwa_link_{k}") for k in range(1, 8)]
    assert m.body_mass[links].tolist() == [5.76, 6.35, 3.5, 3.5, 3.5, 1.8, 1.2]
    assert model.effort.tolist() == [320, 320, 176, 176, 110, 40, 40]
    assert m.dof_armature[model.dof_adr].tolist() == pytest.approx([1.321e-4] * 5 + [4.54e-5] * 2)
    assert m.dof_damping[model.dof_adr].tolist() == [0.5] * 7
    chassis = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "baornn_base")
    assert m.body_mass[chassis] == 70.0


def defaults_uncapped():
    # IIWA14_MAX_ACCELERATION (mm_kinematics), before the 40 rad/s² cap.
    return np.array([22.0, 15.9, 25.4, 20.9, 214.7, 78.5, 4344.3])


def test_default_joint_accelerations_are_what_the_drives_can_give():
    # The built-in iiwa14's default limits are IIWA14_MAX_ACCELERATION (rounded down to 0.1),
    # capped at 40 rad/s²: derived here again from the Drake URDF's efforts and inertials.
    derived = sim.acceleration_limits(baornn.iiwa14())
    defaults = np.asarray(baornn.Controller(baornn.iiwa14(), solver="dls")
                          .params["joint_acceleration"])
    expected = np.minimum(40.0, derived)
    assert (defaults <= expected + 1e-12).all() and (expected - defaults < 0.1).all(), (
        defaults, derived)
    # BAORNN's ticks use the whole box, where the servo's profile peaks at (1 + √2) times
    # it: its joints get 0.7 of what the drives give (baornn_core::BAORNN_DRIVE_SHARE).
    for solver in ("pso", "baornn"):
        got = np.asarray(baornn.Controller(baornn.iiwa14(), solver=solver)
                         .params["joint_acceleration"])
        share = 0.7 if solver == "baornn" else 1.0
        np.testing.assert_allclose(got, np.minimum(40.0, share * defaults_uncapped()), rtol=1e-12)
    # All joints at their limits at once, the worst signs, plus gravity: within 75 % of every
    # effort limit on 200 other configurations (seed 1; measured 64.5 %, 116 % with 40 rad/s²
    # on every joint).
    model = sim.build(baornn.iiwa14())
    data = mujoco.MjData(model.model)
    full = np.zeros((model.model.nv, model.model.nv))
    rng = np.random.default_rng(1)
    robot = baornn.iiwa14()
    worst = 0.0
    for _ in range(200):
        state = np.concatenate([robot.home()[:3], rng.uniform(robot.lower, robot.upper)])
        model.set_state(data, state)
        mujoco.mj_fullM(model.model, data, full)
        inertia = np.abs(full[np.ix_(model.dof_adr, model.dof_adr)])
        gravity = np.abs(data.qfrc_bias[model.dof_adr])
        worst = max(worst, float(((inertia @ defaults + gravity) / model.effort).max()))
    print(f"largest share of an effort limit at the default limits: {worst:.3f}")
    assert worst < 0.75, worst


def test_acceleration_limits_reject_bad_input():
    with pytest.raises(ValueError, match="share"):
        sim.acceleration_limits(baornn.iiwa14(), share=0)
    with pytest.raises(ValueError, match="samples"):
        sim.acceleration_limits(baornn.iiwa14(), samples=0)


def test_obstacles_become_geoms():
    rot = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    obstacles = [baornn.Sphere([1, 2, 3], 0.1), baornn.Capsule([0, 0, 0], [0, 0, 1], 0.05),
                 baornn.Box([1, 0, 0.5], [0.1, 0.2, 0.3], rotation=rot),
                 baornn.HalfSpace([0, 0, 1.0], 0.2)]
    model = sim.build(baornn.iiwa14(), obstacles=obstacles)
    m = model.model
    data = mujoco.MjData(m)
    mujoco.mj_forward(m, data)
    g = model.obstacle_geoms
    assert m.geom_type[g].tolist() == [mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_CAPSULE,
                                        mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_PLANE]
    assert data.geom_xpos[g[0]].tolist() == [1, 2, 3]
    assert data.geom_xmat[g[2]].reshape(3, 3) == pytest.approx(rot)
    assert m.geom_size[g[2]].tolist() == pytest.approx([0.1, 0.2, 0.3])
    assert data.geom_xpos[g[3]].tolist() == pytest.approx([0, 0, 0.2])
    # The plane faces the free side: its z axis is the half-space's normal.
    assert data.geom_xmat[g[3]].reshape(3, 3)[:, 2] == pytest.approx([0, 0, 1])


def test_unknown_arm_mode_is_a_value_error():
    with pytest.raises(ValueError, match="arm_mode"):
        sim.build(baornn.iiwa14(), arm_mode="torque")


def test_links_without_inertials_are_named():
    xml = TIAGO.read_text()
    # Strip the inertial of arm_3_link (after a movable joint) from the file.
    start = xml.index('<link name="arm_3_link">')
    a, b = xml.index("<inertial>", start), xml.index("</inertial>", start)
    robot = baornn.MobileManipulator.from_urdf(xml[:a] + xml[b + len("</inertial>"):],
                                               "arm_tool_link")
    with pytest.raises(ValueError, match=r"arm_3_link.*default_inertia"):
        sim.build(robot)
    model = sim.build(robot, default_inertia=(1.0, 0.05))
    body = mujoco.mj_name2id(model.model, mujoco.mjtObj.mjOBJ_BODY, "arm_3_link")
    assert model.model.body_mass[body] == 1.0


def test_import_without_mujoco_names_the_extra(tmp_path):
    # A `mujoco` that cannot be imported, ahead of the real one on the path.
    (tmp_path / "mujoco.py").write_text("raise ImportError('no mujoco here')\n")
    code = ("import baornn\n"
            "try:\n    import baornn.sim\nexcept ImportError as e:\n    print(e)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env={"PYTHONPATH": str(tmp_path), "PATH": ""}, timeout=120)
    assert proc.returncode == 0, proc.stderr
    from baornn._install import pip_hint

    assert pip_hint("sim") in proc.stdout


# --- the closed loop --------------------------------------------------------------------------

# The "Must show" of issue 21, as accuracy bounds on 5 s runs (settled: t >= 2 s).
SETTLE = 2.0
SETTLED_MEAN = {"dls": 1e-3, "baornn": 15e-3, "pso": 5e-3}
DLS_SETTLED_MAX = 20e-3
MAX_TILT_DEG = 2.0
MAX_WHEEL_LIFT = 5e-3
MAX_TORQUE_SATURATION = 0.01


@pytest.fixture(scope="module")
def circle_runs():
    robot = baornn.iiwa14()
    circle = baornn.paper_trajectories()["circle"]
    return {solver: sim.run(robot, circle, 5.0, solver=solver, seed=0)
            for solver in ("dls", "baornn", "pso")}


def _physics_failures(m):
    out = []
    if m["max_tilt_deg"] > MAX_TILT_DEG:
        out.append(f"tilt {m['max_tilt_deg']:.3g} deg > {MAX_TILT_DEG}")
    if m["max_wheel_lift"] > MAX_WHEEL_LIFT:
        out.append(f"wheel lift {m['max_wheel_lift'] * 1e3:.3g} mm > 5 mm")
    if m["torque_saturation"] > MAX_TORQUE_SATURATION:
        out.append(f"torque at its limit {m['torque_saturation']:.2%} of the time > 1 %")
    return out


# At the defaults (the iiwa14's joints at what their drives can give, BAORNN's at 0.7 of it;
# 2 m/s² on the wheels; servos following the sampled motion), 5 s on the circle: DLS settles
# at 0.22 mm with some joint at its torque limit 0.16 % of the time, PSO at 1.2 mm with
# 0.38 %, BAORNN at 5.9 mm with 0.56 % (4.7 mm but 4.2 % at the others' limits).
@pytest.mark.parametrize("solver", ["dls", "baornn", "pso"])
def test_closed_loop_meets_the_must_show(circle_runs, solver):
    m = circle_runs[solver].metrics(SETTLE)
    failures = _physics_failures(m)
    if m["settled_mean_g"] > SETTLED_MEAN[solver]:
        failures.append(f"settled mean {m['settled_mean_g'] * 1e3:.3g} mm > "
                        f"{SETTLED_MEAN[solver] * 1e3:g} mm")
    if solver == "dls" and m["settled_max_g"] > DLS_SETTLED_MAX:
        failures.append(f"settled max {m['settled_max_g'] * 1e3:.3g} mm > 20 mm")
    assert not failures, f"{solver}: " + "; ".join(failures)


# `run` gives the controller the obstacles and the chassis (two capsules). At the defaults
# no solver touches the pillar or the floor. DLS used to, with 40 rad/s² on the joints and
# 4 m/s² on the wheels: the cart's wheels skidded when it braked and it ran past the stopping
# point the clearance rule had planned (link 7, 71 physics steps); and PSO did (link 4, 27
# steps) until the threshold stopped slipping below the margin and the drive wheels were
# sprung.
@pytest.mark.parametrize("scenario", ["pillar", "floor"])
@pytest.mark.parametrize("solver", ["dls", "baornn", "pso"])
def test_no_robot_obstacle_contacts(scenario, solver):
    from baornn.scenarios import scenarios

    s = scenarios()[scenario]
    run = sim.run(baornn.iiwa14(), s.trajectory, 5.0, solver=solver, seed=0,
                  obstacles=list(s.obstacles), clearance=0.05)
    m = run.metrics(SETTLE)
    assert m["completed"] and m["contact_steps"] == 0, run.contact_pairs


def test_sim_run_mirrors_track_run(circle_runs):
    run = circle_runs["dls"]
    kinematic = baornn.track(baornn.iiwa14(), baornn.paper_trajectories()["circle"], 0.1,
                             solver="dls")
    for name in ("t", "states", "initial_state", "tip", "reference", "error", "position_error",
                 "wheel_speeds", "base_command", "rotation_error", "tip_rotation",
                 "joint_velocities", "joint_acceleration", "wheel_acceleration",
                 "base_acceleration", "status", "evaluations", "wall_time", "solver", "ts",
                 "seed", "trajectory", "robot", "params", "clearance"):
        assert hasattr(run, name), name
        assert hasattr(kinematic, name), name
    assert len(run) == 500 and run.t[0] == pytest.approx(0.01) and run.t[-1] == pytest.approx(5.0)
    assert set(kinematic.metrics()) - {"trajectory"} <= set(run.metrics())
    # The tip is the simulated one: MuJoCo's site at the measured state, which the
    # kinematics of the measured state reproduce (the chassis is level to 0.2 deg).
    m = run.metrics()
    assert m["completed"] and m["ticks"] == 500
    assert np.allclose(run.error, run.tip - run.reference)
    assert run.torque_ratio.shape == (500, 7) and run.wheel_slip.shape == (500, 2)
    assert (run.solve_time > 0).all()


def test_velocity_servos_follow_their_commands():
    # A fixed base: the arm alone, told to move every joint at a constant small speed; the
    # servos must deliver it (gravity compensated, no torque limit reached).
    robot = baornn.iiwa14(base=baornn.FixedBase())
    plant = sim.Plant(robot)
    v = np.full(7, 0.2)
    tick = plant.hold(np.zeros(0), v, 0.3)
    data, model = plant.data, plant.sim
    assert tick.torque_ratio.max() < 1 and tick.saturated_steps.sum() == 0
    assert data.qvel[model.dof_adr] == pytest.approx(v, abs=0.01)
    assert data.qpos[model.qpos_adr] == pytest.approx(0.3 * 0.2 * np.ones(7), abs=0.01)


def test_the_cart_rolls_where_its_wheels_say():
    # Both wheels ramped at 20 rad/s^2 to 5 rad/s (0.25 s), then held for 0.75 s, on
    # r = 0.1 m: 0.44 m ahead, level, no slip. A step to 5 rad/s instead saturates the wheel
    # motors, and the wheels skid (0.46 m of the 0.5 m, 1.3 mm sideways).
    robot = baornn.iiwa14()
    plant = sim.Plant(robot)
    tilt = ratio = 0.0
    for k in range(1, 26):
        tick = plant.hold([0.2 * k, 0.2 * k], np.zeros(7), 0.01)
        tilt, ratio = max(tilt, tick.tilt), max(ratio, tick.torque_ratio.max())
    tick = plant.hold([5.0, 5.0], np.zeros(7), 0.75)
    x, y = plant.state()[:2]
    expected = 0.1 * (0.01 * 0.2 * sum(range(1, 26)) + 5.0 * 0.75)
    assert max(tilt, tick.tilt) < np.radians(0.5) and max(ratio, tick.torque_ratio.max()) < 1
    # Within 1 cm: the servos lag their command by a few ms, the tyres sink a little.
    assert abs(x - expected) < 0.01 and abs(y) < 1e-3, (x, y, expected)


def test_the_suspension_presses_each_drive_wheel_with_its_share():
    # At rest, each drive wheel carries Chassis.wheel_load of the robot's weight plus its own,
    # and the four casters the rest, each a positive share.
    plant = sim.Plant(baornn.iiwa14())
    plant.hold([0.0, 0.0], np.zeros(7), 0.3)
    model = plant.model
    weight = float(np.sum(model.body_mass)) * 9.81
    own = sim.Chassis().wheel_mass * 9.81
    loads = plant.wheel_loads()
    assert loads == pytest.approx(sim.Chassis().wheel_load * weight + own, rel=0.02), loads
    casters = weight - loads.sum()
    assert casters > 0.5 * weight


def test_the_drive_wheels_keep_their_load_while_the_arm_moves(circle_runs):
    # The casters are at the chassis' corners and the drive wheels sprung, so the wheels keep
    # traction whichever way the arm's weight moves: a drive wheel carries under 50 N at the
    # end of 2.2 % (DLS), 7.4 % (BAORNN) and 7.0 % (PSO) of the ticks, most of them while the
    # cart sets off. With two casters on the centre line and rigid wheels one did at 17-32 %
    # of them (57 % for PSO by the pillar), skidded when the cart braked, and the cart ran
    # off its path.
    for solver, run in circle_runs.items():
        unloaded = float(np.mean(run.wheel_load.min(axis=1) < 50.0))
        assert unloaded <= 0.1, (solver, unloaded)
        assert run.metrics()["min_wheel_load"] == run.wheel_load.min()


def test_bad_chassis_suspension_is_named():
    for field, value in (("wheel_load", 0.6), ("suspension_stiffness", 0.0),
                         ("suspension_travel", float("nan")), ("caster_track", -0.1)):
        with pytest.raises(ValueError, match=field):
            sim.Plant(baornn.iiwa14(), chassis=sim.Chassis(**{field: value}))


def test_run_rejects_bad_input():
    robot = baornn.iiwa14()
    circle = baornn.paper_trajectories()["circle"]
    with pytest.raises(ValueError, match="arm_mode"):
        sim.run(robot, circle, 0.1, arm_mode="torque")
    with pytest.raises(ValueError, match="physics_dt"):
        sim.run(robot, circle, 0.1, physics_dt=0.003)
    with pytest.raises(ValueError, match="duration"):
        sim.run(robot, circle, -1.0)


def test_servo_arm_mode_runs():
    run = sim.run(baornn.iiwa14(), baornn.paper_trajectories()["circle"], 0.5, solver="dls",
                  arm_mode="servo")
    assert run.arm_mode == "servo" and len(run) == 50
    assert np.isfinite(run.tip).all()


def test_simulate_command_writes_figures_and_table(tmp_path):
    from baornn import simulate

    assert simulate.main(["--solver", "dls", "--path", "circle", "--duration", "0.3",
                          "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.iterdir())
    for what in ("tip", "error", "tilt", "slip", "commands", "torques"):
        assert f"circle_dls_sim_{what}.png" in names
    for ext in ("md", "csv", "json"):
        assert f"circle_dls_sim.{ext}" in names
    import json

    data = json.loads((tmp_path / "circle_dls_sim.json").read_text())
    assert data["rows"][0]["ticks"] == 30


def test_dls_under_acceleration_limits_tracks_without_stalling():
    run = sim.run(baornn.iiwa14(), baornn.paper_trajectories()["circle"], 5.0, solver="dls",
                  joint_acceleration=10.0, wheel_acceleration=20.0)
    m = run.metrics(SETTLE)
    assert m["settled_mean_g"] <= 5e-3 and m["stalled_after_settle"] == 0, m


def test_omni_base_drives_in_body_velocity():
    # Heading 90 deg, body command vx = 0.2 m/s for 1 s: the base moves +y in the world.
    robot = baornn.iiwa14(base=baornn.OmniBase())
    state = robot.home()
    state[2] = np.pi / 2
    plant = sim.Plant(robot, state)
    plant.hold([0.2, 0.0, 0.0], np.zeros(7), 1.0)
    x, y, psi = plant.state()[:3]
    assert plant.velocity()[:3] == pytest.approx([0.2, 0, 0], abs=1e-3)
    assert abs(x) < 2e-3 and 0.19 < y < 0.2 and psi == pytest.approx(np.pi / 2, abs=1e-3)


def test_rail_carriage_drives_along_its_heading():
    # Rail at heading 60 deg through (0.5, -0.3): v = 0.2 m/s for 1 s moves the carriage
    # 0.2 m along it (the servo's lag takes a few ms), nothing across it, no turn.
    robot = _robots()["rail"]
    state = robot.home()
    state[:3] = [0.5, -0.3, np.pi / 3]
    plant = sim.Plant(robot, state)
    plant.hold([0.2], np.zeros(7), 1.0)
    x, y, psi = plant.state()[:3]
    along = (x - 0.5) * np.cos(np.pi / 3) + (y + 0.3) * np.sin(np.pi / 3)
    across = -(x - 0.5) * np.sin(np.pi / 3) + (y + 0.3) * np.cos(np.pi / 3)
    assert plant.velocity()[:1] == pytest.approx([0.2], abs=1e-3)
    assert 0.19 < along < 0.2 and abs(across) < 1e-12 and psi == np.pi / 3


@pytest.mark.parametrize("name", [
    "fixed",
    # The rail's DLS commands hit v_max (0.5 m/s) at first and the carriage servo lags them:
    # settled max g 14.9 mm, mean 4.1 mm (the fixed base: 2.7 mm, 0.3 mm).
    "rail",
    # Without acceleration limits the DLS drove the simulated omnidirectional base in a
    # limit cycle (vx, vy +-1 m/s, settled max 35 mm); the default 4 m/s² on its body
    # velocity ends it.
    "omni",
    # TIAGo: the DLS wanders 47-81 mm off until t = 0.8 s and reaches the step only at
    # 1.0 s (0.1 mm; settled max over 0.5-1 s 77 mm), where kinematically it is there at
    # 0.4 s. It used to stop 59-68 mm short: from the exact home state (torso and arm_1 on
    # their lower limits) the DLS turns the base at 4.4 rad/s; from the measured state (the
    # torso 0.3 mm above its limit) at 0.045, the whole-step scale of a joint a hair inside
    # its bound.
    pytest.param("tiago", marks=pytest.mark.xfail(
        strict=True, reason="issue 21: the DLS reaches the step on the simulated TIAGo only "
                            "after 1 s")),
])
def test_every_base_kind_runs_closed_loop(name):
    robot = _robots()[name]
    target = robot.forward(robot.home()) + [0.05, 0.05, -0.05]
    path = baornn.Trajectory.from_samples([0.0, 10.0], [target, target])
    run = sim.run(robot, path, 1.0, solver="dls")
    m = run.metrics(0.5)
    assert m["completed"] and m["ticks"] == 100
    # A step of 8.7 cm, reached within half a second on every base.
    assert m["settled_max_g"] < 0.02, m


def test_simulate_command_takes_a_urdf_and_saves_a_recording(tmp_path, capsys):
    from baornn import simulate

    rrd = tmp_path / "tiago.rrd"
    # TIAGo's arm links carry meshes only: with the pillar's obstacle the controller needs
    # shapes for them, which --chain-capsules gives (without it: a usage error naming them).
    argv = ["--solver", "dls", "--path", "pillar", "--urdf", str(TIAGO), "--tip",
            "arm_tool_link", "--chain-capsules", "0.06", "--duration", "0.2", "--out",
            str(tmp_path), "--no-figures", "--save", str(rrd)]
    with pytest.raises(SystemExit) as e:
        simulate.main([a for a in argv if a not in ("--chain-capsules", "0.06")])
    assert e.value.code == 2 and "arm_1_link" in capsys.readouterr().err
    try:
        import rerun  # noqa: F401
    except ImportError:
        with pytest.raises(SystemExit) as e:
            simulate.main(argv)
        assert e.value.code == 2
        from baornn._install import pip_hint

        assert pip_hint("viz") in capsys.readouterr().err
    else:
        assert simulate.main(argv) == 0
        assert rrd.stat().st_size > 0
    assert (tmp_path / "pillar_dls_sim.json").exists()


def test_simulate_command_usage_errors(capsys):
    from baornn import simulate

    for argv, needle in ((["--urdf", str(TIAGO)], "--urdf and --tip"),
                         (["--param", "oops"], "KEY=VALUE"),
                         (["--arm-mode", "torque"], "invalid choice")):
        with pytest.raises(SystemExit):
            simulate.main(argv)
        assert needle in capsys.readouterr().err


def test_servos_following_the_samples_track_closer():
    # The servos follow StepResult.sample(t) at the physics rate with its accelerations as
    # inertial feed-forward (the default), or hold the tick's mean velocity. Measured on the
    # circle at the defaults, settled over 2-3 s: 0.22 mm against 7.9 mm.
    robot = baornn.iiwa14()
    circle = baornn.paper_trajectories()["circle"]
    err = {}
    for follow in (True, False):
        run = sim.run(robot, circle, 3.0, solver="dls", follow_samples=follow)
        err[follow] = run.metrics(SETTLE)["settled_mean_g"]
    assert err[True] < 0.1 * err[False] and err[True] < 1e-3, err
