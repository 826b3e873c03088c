#!/usr/bin/env bash
# The whole test suite: install, build (warnings are errors), run every ctest test, fuzz the
# readers briefly with libFuzzer (clang build in build-fuzz/), build the core with OpenCV,
# ONNX and protobuf unfindable, run the threaded tests under ThreadSanitizer, then build the
# core for AArch64 and run its tests under qemu-user (NEON kernels against the scalar reference).
# usage: bash tools/scripts/run_tests.sh [FUZZ_SECONDS]   (default 20 per target)
set -euo pipefail
cd "$(dirname "$0")/../.."
fuzz_seconds="${1:-20}"
bash .ci/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DIRTRACK_WERROR=ON
cmake --build build
ctest --test-dir build --output-on-failure
bash tests/fuzz/run_fuzz.sh "$fuzz_seconds"
bash tools/scripts/run_core_build.sh
bash tools/scripts/run_tsan.sh
bash tools/scripts/run_arm_tests.sh
