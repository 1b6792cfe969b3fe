"""The package as shipped: its version, and the type stubs against the compiled module."""

from __future__ import annotations

import importlib.metadata
import os
import subprocess
import sys

import pytest

import baornn


def test_version_is_the_package_metadata():
    assert baornn.__version__ == importlib.metadata.version("baornn")
    assert baornn.__version__[0].isdigit() and baornn.__version__.count(".") >= 2
    proc = subprocess.run([sys.executable, "-m", "baornn", "--version"], capture_output=True,
                          text=True, timeout=60)
    assert proc.stdout.strip() == f"baornn {baornn.__version__}"


def test_stubs_match_the_compiled_module(tmp_path):
    pytest.importorskip("mypy", reason="needs the test extra (mypy)")
    # --ignore-disjoint-bases: PEP 800's @disjoint_base is new; every class is @final in the
    # stub, which already rules out the subclassing it is about.
    proc = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "baornn._baornn", "--concise",
         "--ignore-disjoint-bases"],
        capture_output=True, text=True, timeout=600, cwd=tmp_path,
        env={**os.environ, "MYPY_CACHE_DIR": str(tmp_path / "cache")},
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    # The stub file checked is the one installed beside the module.
    stub = os.path.join(os.path.dirname(baornn.__file__), "_baornn.pyi")
    assert os.path.exists(stub)
