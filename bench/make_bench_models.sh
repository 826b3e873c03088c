#!/usr/bin/env bash
# Exports the three detector configurations the engine benchmark times (n scale,
# AFPN-P2345-C3k2, 640x512 input, seeded random weights — timing does not depend on the
# values) to bench/models/<name>.onnx and converts each to .irm with build/irtrack.
# Needs python3-torch and python3-onnx (bash .ci/install-deps.sh --full) and a build.
#   hidden 256 + v8 head (as published), hidden 256 + v11 head, hidden 64 + v11 head
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p bench/models
for cfg in "afpn-h256-v8 256 v8" "afpn-h256-v11 256 v11" "afpn-h64-v11 64 v11"; do
  set -- $cfg
  name="yolo11n-$1"
  if [ ! -s "bench/models/$name.irm" ]; then
    /usr/bin/python3 models/export_onnx.py --scale n --neck afpn --head "$3" --hidden "$2" --imgsz 512 640 \
      -o "bench/models/$name.onnx" 2>&1 | grep -v -i warning
    ./build/irtrack convert "bench/models/$name.onnx" -o "bench/models/$name.irm"
  fi
done
ls -la bench/models
