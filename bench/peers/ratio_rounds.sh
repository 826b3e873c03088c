#!/usr/bin/env bash
# The speed ratio to ONNX Runtime as a distribution over alternating rounds, for one model and
# thread count: each round times irtrack (`irtrack infer --repeat`, run() only) and ONNX
# Runtime (ort_latency.js) back to back, in alternating order, and takes ORT / irtrack of the
# two medians. This VM's speed moves by 20-30 % between minutes (run_engine_vs_ort.sh's runs
# of a few minutes each fell on either side of the target), so one ratio per round of
# adjacent measurements, many rounds, says more than one long run of each engine.
#   bash bench/peers/ratio_rounds.sh MODEL THREADS [ROUNDS] [REPEAT]
#     MODEL: a name in bench/models (yolo11n-afpn-h256-v11) with .irm and .onnx there;
#     ROUNDS (default 8), REPEAT runs per engine per round after a warm-up (default 3).
#   CPU=N pins both engines to CPU N (for 1-thread comparisons); TARGET=X (default 1.5)
#   counts the rounds whose ratio is at least X. IRTRACK_KERNELS as run_engine_vs_ort.sh.
set -euo pipefail
cd "$(dirname "$0")/../.."
[ $# -ge 2 ] || { echo "usage: $0 MODEL THREADS [ROUNDS] [REPEAT]" >&2; exit 2; }
model="$1" threads="$2" rounds="${3:-8}" repeat="${4:-3}"
kernels="${IRTRACK_KERNELS:-fast}" target="${TARGET:-1.5}"
irm="bench/models/$model.irm" onnx="bench/models/$model.onnx"
for f in "$irm" "$onnx"; do
  [ -s "$f" ] || { echo "$0: no model file $f (bench/make_bench_models.sh makes them)" >&2; exit 2; }
done
[[ "$threads" =~ ^[1-9][0-9]*$ && "$rounds" =~ ^[1-9][0-9]*$ && "$repeat" =~ ^[1-9][0-9]*$ ]] ||
  { echo "$0: THREADS, ROUNDS and REPEAT must be positive integers" >&2; exit 2; }
[ -d bench/peers/node_modules/onnxruntime-node ] ||
  (cd bench/peers && npm install --ignore-scripts --no-audit --no-fund >/dev/null)
pin=()
[ -n "${CPU:-}" ] && pin=(taskset -c "$CPU")
input=$(mktemp --suffix=.npy)
trap 'rm -f "$input"' EXIT
/usr/bin/python3 - "$input" <<'PY'
import sys, numpy as np
np.save(sys.argv[1], np.random.default_rng(1).random((1, 3, 512, 640), dtype=np.float32))
PY
time_irtrack() {
  "${pin[@]}" ./build/irtrack infer "$irm" --input "$input" --threads "$threads" --repeat "$repeat" \
    --kernels "$kernels" | sed -n 's/.*median \([0-9.]*\) ms.*/\1/p'
}
time_ort() {
  "${pin[@]}" node bench/peers/ort_latency.js "$onnx" --threads "$threads" --runs "$repeat" |
    sed -n 's/.*"median_ms":\([0-9.]*\).*/\1/p'
}
echo "$model, $threads thread(s)${CPU:+ on CPU $CPU}, irtrack kernels $kernels: $rounds rounds of $repeat runs each"
printf '%6s %11s %9s %8s\n' round irtrack_ms ort_ms ort/irtrack
rows=""
for r in $(seq "$rounds"); do
  if ((r % 2)); then ir=$(time_irtrack); ort=$(time_ort); else ort=$(time_ort); ir=$(time_irtrack); fi
  [ -n "$ir" ] && [ -n "$ort" ] || { echo "$0: round $r: a timing could not be read" >&2; exit 1; }
  ratio=$(awk -v a="$ort" -v b="$ir" 'BEGIN { printf "%.3f", a / b }')
  printf '%6d %11.1f %9.1f %8s\n' "$r" "$ir" "$ort" "$ratio"
  rows+="$ir $ort $ratio"$'\n'
done
# Summary: min / median / max of each column, and the rounds at or above the target.
printf '%s' "$rows" | awk -v t="$target" '
  function med(a, n,   i, j, x) {
    for (i = 2; i <= n; ++i) { x = a[i]; for (j = i - 1; j >= 1 && a[j] > x; --j) a[j + 1] = a[j]; a[j + 1] = x }
    return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
  }
  { ++n; ir[n] = $1; ort[n] = $2; q[n] = $3; if ($3 >= t) ++hit }
  END {
    mi = med(ir, n); mo = med(ort, n); mq = med(q, n)
    printf "irtrack ms min %.1f median %.1f max %.1f; ORT ms min %.1f median %.1f max %.1f\n", ir[1], mi, ir[n], ort[1], mo, ort[n]
    printf "ratio ORT / irtrack: min %.3f median %.3f max %.3f; %d of %d rounds >= %s\n", q[1], mq, q[n], hit, n, t
  }'
