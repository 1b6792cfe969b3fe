#!/usr/bin/env bash
# Proves the no_std claim: mm-kinematics builds without its default features, and the
# `ci/no-std-check` binary (no std, no alloc, no global allocator, its own panic handler)
# compiles and links against it. Extra arguments go to that build, e.g. `--features solvers`.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

run() {
    echo "+ $*"
    "$@"
}

run cargo build -p mm-kinematics --no-default-features
run cargo build -p baornn-core --no-default-features

# Its own target directory: the check builds with panic = "abort", which would otherwise
# invalidate the workspace's artifacts.
target="${CARGO_TARGET_DIR:-$root/target}/no-std-check"
run env CARGO_TARGET_DIR="$target" cargo build --release \
    --manifest-path ci/no-std-check/Cargo.toml "$@"

bin="$target/release/no-std-check"
if ! command -v nm >/dev/null; then
    echo "no-std check: built and linked $bin (nm not found: symbol checks skipped)"
    exit 0
fi
# The checked code must really be in the executable, not dropped by the linker.
# (`grep -q` on a saved listing: on a pipe it would end nm with SIGPIPE under pipefail.)
symbols="$(nm -C "$bin")"
if ! grep -q 'no_std_check::exercise' <<<"$symbols"; then
    echo "no-std check FAILED: no_std_check::exercise is not in $bin" >&2
    exit 1
fi
# The C library is linked only for the memory routines `core` expects from the platform;
# anything else it resolves (malloc, printf, ...) would mean hidden std-like dependencies.
extra="$(nm -u "$bin" | awk '{print $NF}' | sed 's/@.*//' \
    | grep -Ev '^(memcpy|memmove|memset|memcmp|bcmp|strlen)$' || true)"
if [ -n "$extra" ]; then
    echo "no-std check FAILED: $bin needs symbols beyond core's memory routines:" >&2
    echo "$extra" >&2
    exit 1
fi
# The batched kinematics must be linked too (the dispatch reaches every width's kernel).
if ! grep -q 'pulp::x86::v4::V4::vectorize' <<<"$symbols"; then
    echo "no-std check FAILED: the batched (AVX-512) kinematics are not in $bin" >&2
    exit 1
fi
# A `static` of the const `Pso::unseeded()` is all zero bits: it must sit in .bss (no flash).
slot="$(grep ' no_std_check::PSO_SLOT$' <<<"$symbols" || true)"
if [ -n "$slot" ] && ! echo "$slot" | grep -q ' [bB] '; then
    echo "no-std check FAILED: the static PSO slot is not in .bss: $slot" >&2
    exit 1
fi
if command -v size >/dev/null; then
    size -A "$bin" | grep -E '^(section|\.text|\.rodata|\.data|\.bss) '
fi
echo "no-std check passed: $bin links with neither std nor alloc"
