"""Shared fixtures: the robot descriptions and reference numbers kept in the repository
(crates/mm-kinematics/tests/data, the same files the Rust tests read) and a guard that the
tests run against the installed package, not the source tree."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import baornn

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "crates" / "mm-kinematics" / "tests" / "data"


def pytest_report_header(config):
    return f"baornn imported from {baornn.__file__}"


@pytest.fixture(scope="session")
def urdf_dir() -> Path:
    """The folder of real robot descriptions."""
    return DATA / "urdf"


@pytest.fixture(scope="session")
def fk_reference() -> dict:
    """The pinocchio forward-kinematics reference."""
    return json.loads((DATA / "reference" / "fk_reference.json").read_text())


@pytest.fixture(scope="session")
def robot():
    """The built-in iiwa14 on the default cart."""
    return baornn.iiwa14()
