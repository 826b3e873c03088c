#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (build-fuzz/) and runs each for N seconds on a
# scratch copy of its committed seed corpus. A crash, leak or sanitizer report fails.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-20}"
CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DIRTRACK_BUILD_FUZZ=ON -DIRTRACK_BUILD_TOOLS=OFF -DIRTRACK_BUILD_BENCH=OFF > build-fuzz.log 2>&1 \
  || { cat build-fuzz.log; exit 1; }
targets=(fuzz_detection_readers fuzz_model_loader)
cmake --build build-fuzz --target "${targets[@]}" >> build-fuzz.log 2>&1 || { tail -50 build-fuzz.log; exit 1; }
for t in "${targets[@]}"; do
  corpus=$(mktemp -d)
  cp tests/fuzz/corpus/"$t"/* "$corpus"/
  echo "fuzzing $t for ${seconds}s"
  log=$(mktemp)
  if ! ./build-fuzz/tests/fuzz/"$t" "$corpus" -max_total_time="$seconds" -max_len=4096 -print_final_stats=1 > "$log" 2>&1; then
    grep -v '^#' "$log" | tail -60
    echo "fuzz: $t failed (the crashing input is in the current directory as crash-*/oom-*/leak-*)"
    exit 1
  fi
  tail -4 "$log"
  rm -rf "$corpus" "$log"
done
echo "fuzz: ${#targets[@]} passed, 0 failed"
