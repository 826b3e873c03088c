#!/usr/bin/env bash
# Cross-builds the core and its kernel tests for AArch64 (NEON variants) and runs them under
# qemu-user, so the NEON kernels are checked against the scalar reference on an x86 machine.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash .ci/install-deps.sh --cross
cmake -S . -B build-arm -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake \
  -DIRTRACK_WITH_OPENCV=OFF -DIRTRACK_BUILD_TOOLS=OFF -DIRTRACK_BUILD_BENCH=OFF -DIRTRACK_WERROR=ON > build-arm.log 2>&1 \
  || { cat build-arm.log; exit 1; }
cmake --build build-arm >> build-arm.log 2>&1 || { tail -50 build-arm.log; exit 1; }
ctest --test-dir build-arm --output-on-failure
