#!/usr/bin/env bash
# Coverage-guided fuzzing of the URDF loader (fuzz/fuzz_targets/urdf_load.rs) for a bounded
# time: every input must load or give a typed UrdfError, never panic, hang or grow without
# bound. Needs the nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`).
#
#   scripts/fuzz-urdf.sh [SECONDS] [extra libFuzzer flags...]     (default 600 s)
#
# The seed corpus is the real robot descriptions the tests use
# (crates/mm-kinematics/tests/data/urdf); the corpus grown from them stays in fuzz/corpus
# (not committed). A crash is written to fuzz/artifacts/urdf_load/; after fixing it, copy the
# input into crates/mm-kinematics/tests/data/fuzz_regressions/, where `cargo test` loads it.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-600}
shift || true
corpus="$root/fuzz/corpus/urdf_load"
mkdir -p "$corpus"
cp "$root"/crates/mm-kinematics/tests/data/urdf/*.urdf "$corpus/"
cp "$root"/crates/mm-kinematics/tests/data/fuzz_regressions/* "$corpus/" 2>/dev/null || true

cd "$root/fuzz"
# -timeout: a single input taking over 5 s is a hang; -rss_limit_mb: memory must stay bounded;
# -max_len: the largest seed is ~130 kB, so mutations may grow past it a little.
exec nice cargo +nightly fuzz run urdf_load "$corpus" -- \
    -max_total_time="$seconds" -timeout=5 -rss_limit_mb=2048 -max_len=262144 \
    -dict="$root/fuzz/urdf.dict" -print_final_stats=1 "$@"
