"""How a pickled `MobileManipulator` is rebuilt where it is unpickled (a Dask or Ray worker):
from the description it was built from, not from a file path."""

from __future__ import annotations

from ._baornn import MobileManipulator, iiwa14


def rebuild_robot(payload):
    """The robot `MobileManipulator.__reduce__` described: ("iiwa14", base, mount, tool) or
    ("urdf", (xml, tip_link, base_link, base, overrides), tool)."""
    kind = payload[0]
    if kind == "iiwa14":
        _, base, mount, tool = payload
        robot = iiwa14(base=base, mount=mount)
    elif kind == "urdf":
        _, (xml, tip_link, base_link, base, overrides), tool = payload
        robot = MobileManipulator.from_urdf(xml, tip_link, base_link, base=base, **overrides)
    else:
        raise ValueError(f"unknown pickled robot kind {kind!r}")
    return robot if tool is None else robot.with_tool(tool)
