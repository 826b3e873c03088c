#!/usr/bin/env bash
# The main job at this stage: install, build, and replay the committed sample detections
# (two folds of the paper authors' detector) through WBF, best box and TC-Filtering,
# printing the fused track of each sequence and the timing.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash .ci/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build --target irtrack >> build.log 2>&1 || { tail -50 build.log; exit 1; }
./build/irtrack fuse samples/detections/fold1_first100.json samples/detections/fold2_first100.json \
  --output-dir out/demo --image-size-for 4_1=512x512 --tc authors
echo "first fused boxes of 20190926_134054_1_3 (x, y, w, h in pixels):"
head -c 400 out/demo/20190926_134054_1_3.json; echo " ..."
