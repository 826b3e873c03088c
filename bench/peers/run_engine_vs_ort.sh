#!/usr/bin/env bash
# One run, both engines, the same ONNX files and thread counts: irtrack (`irtrack infer
# --repeat`, the run() time only) and ONNX Runtime 1.30 CPU (ort_latency.js), then the ratio
# ORT / irtrack of the median times (above 1: irtrack is faster).
#   bash bench/peers/run_engine_vs_ort.sh [RUNS]        (models: bench/make_bench_models.sh)
#   IRTRACK_KERNELS=reference|fast (default fast) picks the engine's kernel set.
# Installs onnxruntime-node into bench/peers/node_modules with --ignore-scripts if missing.
set -euo pipefail
cd "$(dirname "$0")/../.."
runs="${1:-5}"
kernels="${IRTRACK_KERNELS:-fast}"  # IRTRACK_KERNELS=reference times the scalar reference kernels
[ -d bench/peers/node_modules/onnxruntime-node ] ||
  (cd bench/peers && npm install --ignore-scripts --no-audit --no-fund >/dev/null)
printf '%-22s %7s %14s %14s %8s\n' model threads "irtrack_ms" ort_ms ort/irtrack
echo "(irtrack kernels: $kernels; medians of $runs runs after a warm-up)"
for onnx in bench/models/*.onnx; do
  name=$(basename "$onnx" .onnx)
  irm="bench/models/$name.irm"
  [ -s "$irm" ] || ./build/irtrack convert "$onnx" -o "$irm" >/dev/null
  for t in 1 2; do
    input=$(mktemp --suffix=.npy)
    /usr/bin/python3 - "$input" <<'PY'
import sys, numpy as np
np.save(sys.argv[1], np.random.default_rng(1).random((1, 3, 512, 640), dtype=np.float32))
PY
    ir=$(./build/irtrack infer "$irm" --input "$input" --threads "$t" --repeat "$runs" --kernels "$kernels" | sed -n 's/.*median \([0-9.]*\) ms.*/\1/p')
    rm -f "$input"
    ort=$(node bench/peers/ort_latency.js "$onnx" --threads "$t" --runs "$runs" | sed -n 's/.*"median_ms":\([0-9.]*\).*/\1/p')
    ratio=$(awk -v a="$ort" -v b="$ir" 'BEGIN { printf "%.3f", a / b }')
    printf '%-22s %7s %14.1f %14.1f %8s\n' "$name" "$t" "$ir" "$ort" "$ratio"
  done
done
