#!/usr/bin/env bash
# Dumps the convolution layers of the three bench models (bench/make_bench_models.sh) into
# bench/layer_shapes.csv with `irtrack layers`, one row per Conv node. The file is committed,
# so bench_kernels times the models' real layer shapes without the models (or torch) present.
# The kernel column is the path on the machine that ran this (AVX-512 here); bench_kernels
# re-selects it on its own machine. Usage: bash bench/dump_layer_shapes.sh (after a build).
set -euo pipefail
cd "$(dirname "$0")/.."
out=bench/layer_shapes.csv
tmp="$out.tmp"
first=1
for m in yolo11n-afpn-h256-v8 yolo11n-afpn-h256-v11 yolo11n-afpn-h64-v11; do
  irm="bench/models/$m.irm"
  [ -s "$irm" ] || { echo "missing $irm: run bash bench/make_bench_models.sh first" >&2; exit 1; }
  name=${m#yolo11n-afpn-}
  if [ $first = 1 ]; then ./build/irtrack layers "$irm" --name "$name"; first=0
  else ./build/irtrack layers "$irm" --name "$name" | tail -n +2; fi
done > "$tmp"
mv "$tmp" "$out"
echo "$(($(wc -l < "$out") - 1)) layers written to $out"
