#!/usr/bin/env bash
# Times two builds of one benchmark binary against each other, alternating them round by
# round: on the noisy development VM (its CPUs' speed changes within minutes) only builds
# measured in the same minutes compare. Odd rounds run the old build first, even rounds the
# new one, so that a drift of the VM's speed within a round does not always favour the same
# build. Prints one line per binary per round: each selected benchmark's real time (Google
# Benchmark rows: BM_... and bench_kernels' layer/, fused/, gemm/ and fma_peak/ rows); then,
# for the first selected benchmark, the median over the rounds of the ratio new / old within a
# round and how many rounds the new build was faster in.
#
#   tools/scripts/ab_bench.sh OLD_BINARY NEW_BINARY FILTER [ROUNDS] [CPU]
#
# e.g. tools/scripts/ab_bench.sh /tmp/old/build/bench/bench_frame_dynamics \
#        build/bench/bench_frame_dynamics 'BM_Farneback_irtrack/threads:2/opencv_sums:1' 6
# With CPU, both run pinned to that CPU (taskset).
set -euo pipefail
if [ $# -lt 3 ]; then
  sed -n '2,15p' "$0" >&2
  exit 2
fi
old=$1 new=$2 filter=$3 rounds=${4:-6} cpu=${5:-}
ratios=()
for bin in "$old" "$new"; do
  [ -x "$bin" ] || { echo "ab_bench: $bin is not an executable" >&2; exit 2; }
done
pin=()
[ -n "$cpu" ] && pin=(taskset -c "$cpu")
for ((r = 1; r <= rounds; ++r)); do
  order=(old new)
  (( r % 2 == 0 )) && order=(new old)
  for label in "${order[@]}"; do
    bin=$([ "$label" = old ] && echo "$old" || echo "$new")
    line=$("${pin[@]}" "$bin" --benchmark_filter="$filter" --benchmark_min_time=0.5 --benchmark_color=false 2>&1 |
      sed 's/\x1b\[[0-9;]*m//g' | awk '/^(BM_|layer\/|fused\/|gemm\/|fma_peak\/)/ { printf "%s %s %s  ", $1, $2, $3 }')
    [ -n "$line" ] || { echo "ab_bench: $bin ran no benchmark matching '$filter'" >&2; exit 1; }
    echo "round $r $label: $line"
    first=$(echo "$line" | awk '{ print $2 }')
    if [ "$label" = old ]; then old_time=$first; else new_time=$first; fi
  done
  ratios+=("$(awk -v n="$new_time" -v o="$old_time" 'BEGIN { printf "%.4f", n / o }')")
done
printf '%s\n' "${ratios[@]}" | sort -g | awk '{ r[NR] = $1; if ($1 < 1) ++faster }
  END { m = NR % 2 ? r[(NR + 1) / 2] : (r[NR / 2] + r[NR / 2 + 1]) / 2
        printf "first benchmark, new / old per round: median %.3f, new faster in %d of %d rounds\n", m, faster, NR }'
