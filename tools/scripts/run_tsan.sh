#!/usr/bin/env bash
# ThreadSanitizer over the code that shares work between threads: the thread pool (even and
# balanced splits, busy timing), the flow's three box splits with their hand-offs
# (wait_for_at_least) and the next frame's expansion beside the sweeps, and a session run,
# profiled and with residual Adds fused at several thread counts. Builds the core (no OpenCV /
# ONNX) with -fsanitize=thread into build-tsan/ and runs those tests; any report fails the run.
set -euo pipefail
cd "$(dirname "$0")/../.."
cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIRTRACK_WITH_OPENCV=OFF \
  -DIRTRACK_WITH_ONNX=OFF -DIRTRACK_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS=-fsanitize=thread \
  -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread > build-tsan.log 2>&1 || { cat build-tsan.log; exit 1; }
cmake --build build-tsan --target test_engine test_flow >> build-tsan.log 2>&1 || { tail -50 build-tsan.log; exit 1; }
export TSAN_OPTIONS="halt_on_error=1 exitcode=66"
build-tsan/tests/test_engine --gtest_filter='ThreadPool.*:Session.RunsAConvGraphAndIsBitIdenticalAcrossThreadsAndRuns:Session.ProfileSplitsEachNodesTimeByThread:ResidualFusion.*'
build-tsan/tests/test_flow --gtest_filter='Farneback.EveryIsaAndThreadCountGivesTheReferenceBits:Farneback.StreamingAcrossThreadCountsGivesThePairsBits:Farneback.WholeSweepsLedByAnyThreadGiveTheReferenceBits:Farneback.FullLevelExpandedBesideTheSweepsGivesTheReferenceBits'
echo "tsan: no data races reported"
