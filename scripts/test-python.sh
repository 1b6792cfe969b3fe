#!/usr/bin/env bash
# The Python side of the test suite: build what a release ships (scripts/build-dist.sh: the
# manylinux2014 wheel, checked with auditwheel, and the sdist), install the wheel with its
# test extra into a fresh virtual environment, and run python/tests against it, so that what
# is tested is what users install, not the source tree.
#
# Nothing is installed into the system's Python (PEP 668): the build uses .venv-build and
# the tests .venv-test, both under the repository and ignored by git. A fresh clone (CI)
# makes .venv-test anew; later runs keep it (installing rerun-sdk and Ray takes minutes)
# and reinstall the wheel itself; BAORNN_FRESH_VENV=1 remakes it.
#
# Release, not debug: the reproduction test runs full PSO tracking loops. From a clean
# target folder `maturin build --release` took 2 min 24 s on the 2-core machine with other
# jobs running (/usr/bin/time, fat LTO from the workspace's release profile).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
export MPLBACKEND=Agg
export PIP_ROOT_USER_ACTION=ignore PIP_DISABLE_PIP_VERSION_CHECK=1
python=${PYTHON:-python3}
venv=${TEST_VENV:-$root/.venv-test}

bash "$root/scripts/build-dist.sh"
wheel=$(ls "$root"/dist/baornn-*.whl)

if [ -n "${BAORNN_FRESH_VENV:-}" ]; then
    rm -rf "$venv"
fi
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
# The wheel itself is always reinstalled; its dependencies and the test extra when missing.
"$venv/bin/python" -m pip install --quiet --force-reinstall --no-deps "$wheel"
"$venv/bin/python" -m pip install --quiet "${wheel}[test]"

# From python/tests with importlib imports: the source package python/baornn is not on
# sys.path, so `import baornn` is the installed wheel (conftest prints where it came from).
cd "$root/python/tests"
"$venv/bin/python" -c 'import baornn, sys; f = baornn.__file__; print("testing", f); sys.exit("site-packages" not in f)'
"$venv/bin/python" -m pytest --import-mode=importlib -p no:cacheprovider -rs "$@" .
