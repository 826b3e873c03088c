#!/usr/bin/env bash
# Builds the core (engine + kernels) and its tests with OpenCV, ONNX and protobuf made
# unfindable, proving the embedded build needs none of them, and runs those tests.
set -euo pipefail
cd "$(dirname "$0")/../.."
cmake -S . -B build-core -G Ninja -DCMAKE_BUILD_TYPE=Release -DIRTRACK_WERROR=ON \
  -DIRTRACK_WITH_OPENCV=OFF -DIRTRACK_WITH_ONNX=OFF -DIRTRACK_BUILD_BENCH=OFF \
  -DCMAKE_DISABLE_FIND_PACKAGE_OpenCV=ON -DCMAKE_DISABLE_FIND_PACKAGE_ONNX=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_Protobuf=ON > build-core.log 2>&1 || { cat build-core.log; exit 1; }
cmake --build build-core >> build-core.log 2>&1 || { tail -50 build-core.log; exit 1; }
ctest --test-dir build-core --output-on-failure
