#!/usr/bin/env python3
"""Reference poses of mobile manipulators from an independent implementation (pinocchio).

For each robot below, draws random states (planar base pose x, y, psi of the base link on the
ground, and the chain's joints within their limits) and writes the world pose of the tip link
and of a few other links, with the base link at (x, y, psi): world = planar(x, y, psi) *
oMf(link), where pinocchio's model has the base link as its fixed root. The Rust test
crates/mm-kinematics/tests/robot_reference.rs checks mm-kinematics against this file.

    python scripts/make_reference.py        # needs `pip install pin` (pinocchio)

writes crates/mm-kinematics/tests/data/reference/robot_reference.json. The seed is fixed, so
a rerun with the same pinocchio gives the same file.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "crates" / "mm-kinematics" / "tests" / "data"
OUT = DATA / "reference" / "robot_reference.json"
SAMPLES = 128
SEED = 20261215

# (file, base link, tip link, other links to record).
ROBOTS = [
    ("tiago_no_hand.urdf", "base_footprint", "arm_tool_link",
     ["base_link", "base_antenna_left_link", "torso_lift_link", "arm_4_link", "arm_7_link"]),
    ("tiago_pro.urdf", "base_footprint", "arm_right_tool_link",
     ["base_link", "suspension_front_left_link", "torso_head_link", "arm_right_4_link",
      "gripper_right_base_link"]),
    ("pr2.urdf", "base_footprint", "r_gripper_tool_frame",
     ["base_laser_link", "torso_lift_link", "r_forearm_roll_link", "r_forearm_cam_optical_frame",
      "r_wrist_roll_link"]),
]


def chain_joints(model: pin.Model, tip_frame: int) -> list[int]:
    """The movable joints from the root down to the tip frame, in that order."""
    joints = []
    j = model.frames[tip_frame].parentJoint
    while j != 0:
        joints.append(j)
        j = model.parents[j]
    return joints[::-1]


def planar(x: float, y: float, psi: float) -> pin.SE3:
    c, s = math.cos(psi), math.sin(psi)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return pin.SE3(rot, np.array([x, y, 0.0]))


def robot_case(rng: np.random.Generator, file: str, base: str, tip: str, others: list[str]):
    model = pin.buildModelFromUrdf(str(DATA / "urdf" / file))
    data = model.createData()
    root = model.frames[model.getFrameId(base)]
    # The base link must be pinocchio's fixed root: its frame sits on the universe.
    assert root.parentJoint == 0 and np.allclose(root.placement.homogeneous, np.eye(4)), base
    links = [tip, *others]
    frames = {}
    for name in links:
        if not model.existFrame(name):
            raise SystemExit(f"{file}: no frame {name}")
        frames[name] = model.getFrameId(name)
    joints = chain_joints(model, frames[tip])
    names = [model.names[j] for j in joints]

    samples = []
    for _ in range(SAMPLES):
        q = pin.neutral(model)
        values = []
        for j in joints:
            jm = model.joints[j]
            lo = model.lowerPositionLimit[jm.idx_q]
            hi = model.upperPositionLimit[jm.idx_q]
            if jm.nq == 2:  # continuous: (cos, sin)
                a = rng.uniform(-math.pi, math.pi)
                q[jm.idx_q:jm.idx_q + 2] = [math.cos(a), math.sin(a)]
            else:
                a = rng.uniform(lo, hi)
                q[jm.idx_q] = a
            values.append(float(a))
        # Unwrapped headings too: several turns either way.
        x, y, psi = rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-4 * math.pi, 4 * math.pi)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        world = planar(x, y, psi)
        poses = {}
        for name in links:
            m = world * data.oMf[frames[name]]
            poses[name] = {"position": m.translation.tolist(),
                           "rotation": m.rotation.tolist()}
        samples.append({"base": [x, y, psi], "q": values, "links": poses})
    return {"urdf": file, "base_link": base, "tip": tip, "joints": names,
            "links": links, "samples": samples}


def main() -> None:
    rng = np.random.default_rng(SEED)
    out = {
        "generator": f"pinocchio {pin.__version__} (scripts/make_reference.py, seed {SEED})",
        "note": ("World poses of links with the base link at planar pose base = [x, y, psi] "
                 "on the ground: position in metres, rotation as row-major 3x3. q in chain "
                 "order (radians; metres for prismatic joints); every other joint at zero."),
        "robots": [robot_case(rng, *r) for r in ROBOTS],
    }
    # One state a line: diffs of a regenerated file stay readable, the file stays small.
    text = json.dumps(out, indent=1)
    compact = json.dumps(out, separators=(",", ":"))
    assert json.loads(compact) == json.loads(text)
    lines = ["{", f' "generator":{json.dumps(out["generator"])},', f' "note":{json.dumps(out["note"])},', ' "robots":[']
    for i, r in enumerate(out["robots"]):
        head = {k: v for k, v in r.items() if k != "samples"}
        lines.append("  " + json.dumps(head, separators=(",", ":"))[:-1] + ',"samples":[')
        lines += ["   " + json.dumps(s, separators=(",", ":")) + ("," if k + 1 < len(r["samples"]) else "")
                  for k, s in enumerate(r["samples"])]
        lines.append("  ]}" + ("," if i + 1 < len(out["robots"]) else ""))
    lines += [" ]", "}"]
    OUT.write_text("\n".join(lines) + "\n")
    assert json.loads(OUT.read_text()) == out
    print(f"wrote {OUT.relative_to(ROOT)}: "
          + ", ".join(f"{r['urdf']} {len(r['samples'])} states" for r in out["robots"]))


if __name__ == "__main__":
    main()
