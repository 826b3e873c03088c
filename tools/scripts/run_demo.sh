#!/usr/bin/env bash
# The main job at this stage: install, build, then on the committed samples (a fresh clone
# has no ../shared):
#  1. frame dynamics of a real 100-frame thermal clip: frame difference, then Farneback
#     optical flow, written as the detector's input images (.npy), with timing;
#  2. the detector engine: the shipped small model (models/, AFPN-P2345-C3k2 at the "t" width,
#     seeded random weights — no trained weights are available here, so its boxes are not
#     drones) converted from ONNX and run on frame 5's frame-difference input, printing
#     detections and the time of each stage;
#  3. the post-detection stage: the paper authors' detections of two folds replayed through
#     WBF, best box and TC-Filtering, printing each sequence's track and the timing.
set -euo pipefail
cd "$(dirname "$0")/../.."
bash .ci/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build build --target irtrack >> build.log 2>&1 || { tail -50 build.log; exit 1; }
clip=samples/clip04_first100/IR.avi
./build/irtrack dynamics --mode fd --video "$clip" --output-dir out/demo/fd
./build/irtrack dynamics --mode of --video "$clip" --frames 0:20 --output-dir out/demo/of --save-flow --threads 2
./build/irtrack convert models/yolo11t-afpn-p2345-c3k2-h32.onnx -o out/demo/yolo11t-afpn-p2345-c3k2-h32.irm
./build/irtrack info out/demo/yolo11t-afpn-p2345-c3k2-h32.irm | grep -E "FLOPs|arena"
echo "detector on frame 5 (random weights: the boxes show the pipeline works, not a trained model):"
./build/irtrack detect out/demo/yolo11t-afpn-p2345-c3k2-h32.irm --image out/demo/fd/5.npy --threads 2
./build/irtrack fuse samples/detections/fold1_first100.json samples/detections/fold2_first100.json \
  --output-dir out/demo/tracks --image-size-for 4_1=512x512 --tc authors
echo "first fused boxes of 20190926_134054_1_3 (x, y, w, h in pixels):"
head -c 300 out/demo/tracks/20190926_134054_1_3.json; echo " ..."
