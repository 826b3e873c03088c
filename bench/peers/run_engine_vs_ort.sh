#!/usr/bin/env bash
# One run, both engines, the same ONNX files and thread counts: irtrack (`irtrack infer
# --repeat`, the run() time only) and ONNX Runtime 1.30 CPU (ort_latency.js), then the ratio
# ORT / irtrack of the median times (above 1: irtrack is faster), each engine's 1 -> 2 thread
# scaling, and memory: irtrack's arena and both processes' resident growth from load to the
# end of the runs (ORT: peak RSS minus RSS before session creation).
#   bash bench/peers/run_engine_vs_ort.sh [RUNS]        (models: bench/make_bench_models.sh)
#   IRTRACK_KERNELS=reference|fast (default fast) picks the engine's kernel set.
# Installs onnxruntime-node into bench/peers/node_modules with --ignore-scripts if missing.
set -euo pipefail
cd "$(dirname "$0")/../.."
runs="${1:-5}"
kernels="${IRTRACK_KERNELS:-fast}"  # IRTRACK_KERNELS=reference times the scalar reference kernels
[ -d bench/peers/node_modules/onnxruntime-node ] ||
  (cd bench/peers && npm install --ignore-scripts --no-audit --no-fund >/dev/null)
input=$(mktemp --suffix=.npy)
trap 'rm -f "$input"' EXIT
/usr/bin/python3 - "$input" <<'PY'
import sys, numpy as np
np.save(sys.argv[1], np.random.default_rng(1).random((1, 3, 512, 640), dtype=np.float32))
PY
printf '%-22s %7s %11s %9s %11s %9s %8s\n' model threads irtrack_ms rss+MB ort_ms rss+MB ort/irtrack
echo "(irtrack kernels: $kernels; medians of $runs runs after a warm-up; rss+: resident growth, load to end)"
summary=""
for onnx in bench/models/*.onnx; do
  name=$(basename "$onnx" .onnx)
  irm="bench/models/$name.irm"
  [ -s "$irm" ] || ./build/irtrack convert "$onnx" -o "$irm" >/dev/null
  declare -A ir_ms=() ort_ms=()
  for t in 1 2; do
    out=$(./build/irtrack infer "$irm" --input "$input" --threads "$t" --repeat "$runs" --kernels "$kernels")
    ir=$(sed -n 's/.*median \([0-9.]*\) ms.*/\1/p' <<<"$out")
    ir_rss=$(sed -n 's/^resident memory: +\([0-9.]*\) MB.*/\1/p' <<<"$out")
    arena=$(sed -n 's/.*(arena \([0-9.]*\) MB.*/\1/p' <<<"$out")
    js=$(node bench/peers/ort_latency.js "$onnx" --threads "$t" --runs "$runs")
    ort=$(sed -n 's/.*"median_ms":\([0-9.]*\).*/\1/p' <<<"$js")
    ort_rss=$(sed -n 's/.*"rss_growth_mb":\([0-9.]*\).*/\1/p' <<<"$js")
    ir_ms[$t]=$ir
    ort_ms[$t]=$ort
    ratio=$(awk -v a="$ort" -v b="$ir" 'BEGIN { printf "%.3f", a / b }')
    printf '%-22s %7s %11.1f %9.1f %11.1f %9.1f %8s\n' "$name" "$t" "$ir" "$ir_rss" "$ort" "$ort_rss" "$ratio"
  done
  summary+=$(awk -v n="$name" -v a1="${ir_ms[1]}" -v a2="${ir_ms[2]}" -v o1="${ort_ms[1]}" -v o2="${ort_ms[2]}" -v ar="$arena" \
    'BEGIN { printf "%-22s 1->2 threads: irtrack %.2fx, ORT %.2fx; irtrack arena %.1f MB\n", n, a1 / a2, o1 / o2, ar }')$'\n'
done
echo
printf '%s' "$summary"
