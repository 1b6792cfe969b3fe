"""The runs of docs/notes/physics-baseline.md: `python docs/notes/physics_baseline.py [CASE...]`
(one JSON line per case: the built-in iiwa14 on the default 70 kg cart in baornn.sim, the
paper circle, 20 s, seed 0, velocity arm mode unless the case says servo)."""
import sys, json, numpy as np, baornn, baornn.sim as s
r = baornn.iiwa14()
paths = baornn.paper_trajectories()
cases = {
  "baornn_paper_velocity": dict(solver="baornn", preset="paper", arm_mode="velocity"),
  "baornn_paper_servo": dict(solver="baornn", preset="paper", arm_mode="servo"),
  "dls_default": dict(solver="dls"),
  "dls_accel": dict(solver="dls", joint_acceleration=10.0, wheel_acceleration=20.0),
  "baornn_default": dict(solver="baornn"),
  "baornn_accel": dict(solver="baornn", joint_acceleration=10.0, wheel_acceleration=20.0),
  "baornn_accel_feedvel": dict(solver="baornn", joint_acceleration=10.0, wheel_acceleration=20.0, feed_velocity=True),
  "pso_default": dict(solver="pso"),
}
which = sys.argv[1:] or list(cases)
for name in which:
    kw = cases[name]
    run = s.run(r, paths["circle"], 20.0, seed=0, **kw)
    m = run.metrics()
    g = run.position_error
    out = {k: m[k] for k in ("settled_mean_g", "settled_max_g", "max_g", "max_tilt_deg", "tipped", "max_wheel_lift", "max_slip", "max_lateral_speed", "torque_saturation", "ticks", "completed", "mean_solve_time")}
    tipk = np.argmax(run.tilt > np.radians(45)) if m["tipped"] else None
    out["tip_over_t"] = float(run.t[tipk]) if tipk is not None else None
    out["max_joint_cmd"] = float(np.abs(run.joint_velocities).max())
    ws = run.base_command
    if len(ws) > 1:
        dw = np.abs(np.diff(ws, axis=0)).max(axis=1); j = int(np.argmax(dw))
        out["largest_wheel_jump"] = [float(run.t[j + 1]), ws[j].round(2).tolist(), ws[j + 1].round(2).tolist(), float(dw[j] / run.ts)]
    kp = int(np.argmax(g[200:]) + 200) if len(g) > 200 else int(np.argmax(g))
    out["peak_after_2s"] = [float(run.t[kp]), float(g[kp])]
    # ticks with joints at limit and base command ~0 while error grows
    st = run.states[:, 3:]
    at = (np.abs(st - r.lower) < 1e-3) | (np.abs(st - r.upper) < 1e-3)
    out["ticks_joint_at_limit"] = {f"j{i+1}": int(at[:, i].sum()) for i in range(r.dof) if at[:, i].any()}
    # The longest stretch of ticks over which the error only grew: a stall.
    grow = np.diff(g) > 0
    best, start = (0, 0), None
    for i, up in enumerate(grow):
        if up and start is None:
            start = i
        if (not up or i == len(grow) - 1) and start is not None:
            end = i if not up else i + 1
            if end - start > best[1] - best[0]:
                best = (start, end)
            start = None
    out["longest_error_growth"] = [float(run.t[best[0]]), float(run.t[best[1]]), float(g[best[1]])]
    q = run.states[best[1], 3:]
    out["joints_at_limit_then"] = [i + 1 for i in range(r.dof)
                                   if min(abs(q[i] - r.lower[i]), abs(q[i] - r.upper[i])) < 1e-3]
    out["status_counts"] = {k: run.status.count(k) for k in set(run.status)}
    out["error_message"] = run.error_message
    print(name, json.dumps(out), flush=True)
