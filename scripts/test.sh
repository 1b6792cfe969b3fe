#!/usr/bin/env bash
# Every check of the project, in the order CI runs them: formatting, lints, the Rust tests,
# the no_std link check, then the Python package's tests. Needs Rust (with rustfmt and
# clippy) and Python 3 with pip; everything else is fetched by cargo and pip.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

step() {
    echo
    echo "==> $*"
    "$@"
}

for tool in fmt clippy; do
    if ! cargo "$tool" --version >/dev/null 2>&1; then
        echo "cargo $tool is missing: rustup component add ${tool/fmt/rustfmt}" >&2
        exit 1
    fi
done

step cargo fmt --all -- --check
step cargo fmt --manifest-path ci/no-std-check/Cargo.toml -- --check
# The URDF fuzz target (its own nightly-only workspace; run it with scripts/fuzz-urdf.sh).
step cargo fmt --manifest-path fuzz/Cargo.toml -- --check
step cargo clippy --workspace --all-targets -- -D warnings

if cargo nextest --version >/dev/null 2>&1; then
    step cargo nextest run --workspace --no-fail-fast
    # nextest does not run doctests.
    step cargo test --workspace --doc
else
    step cargo test --workspace --no-fail-fast
fi

step bash ci/no-std-check.sh
# The check crate is outside the workspace, so the workspace clippy above does not see it.
step env CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}/no-std-check" \
    cargo clippy --release --manifest-path ci/no-std-check/Cargo.toml -- -D warnings

# The Python package: a fresh release wheel, installed with its dependencies, then pytest on
# python/tests against the installed package. No tests collected (pytest's exit 5) fails too.
step bash scripts/test-python.sh

echo
echo "All checks passed."
