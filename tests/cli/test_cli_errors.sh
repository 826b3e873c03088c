#!/usr/bin/env bash
# The irtrack CLI on bad input: each case must exit non-zero with a message naming the
# problem, and must never crash (exit codes >= 128 are signals) or leave partial output.
set -u
IRTRACK="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
pass=0

# expect CODE FRAGMENT -- command...
expect() {
  local code="$1" fragment="$2"
  shift 3
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -qF -- "$fragment" <<<"$out"; then
    echo "FAIL: $* -> rc=$rc (want $code), output: $out"
    fail=$((fail + 1))
  else
    pass=$((pass + 1))
  fi
}

printf '[{"image_id": "a/seq/001.jpg", "bbox": [10, 10, 5, 5], "score": 0.9}]' > "$tmp/good.json"
printf '[{"image_id": "a/seq/001.jpg", "bbox": [10, 10, 5' > "$tmp/truncated.json"
printf '[{"image_id": "a/seq/001.jpg", "bbox": [10, 10, -5, 5], "score": 0.9}]' > "$tmp/negative.json"
: > "$tmp/empty.json"

expect 2 "usage: irtrack" -- "$IRTRACK"
expect 2 "unknown command" -- "$IRTRACK" nonsense
expect 2 "--output-dir is required" -- "$IRTRACK" fuse "$tmp/good.json"
expect 2 "unknown option --bogus" -- "$IRTRACK" fuse "$tmp/good.json" --output-dir "$tmp/o" --bogus 1
expect 2 "--wbf-iou: 'abc' is not a finite number" -- "$IRTRACK" fuse "$tmp/good.json" --output-dir "$tmp/o" --wbf-iou abc
expect 2 "--image-size: '640' is not a size" -- "$IRTRACK" fuse "$tmp/good.json" --output-dir "$tmp/o" --image-size 640
expect 2 "one value or one per source" -- "$IRTRACK" fuse "$tmp/good.json" --output-dir "$tmp/o" --top-k 1,2
expect 2 "--tc: expected none, paper or authors" -- "$IRTRACK" fuse "$tmp/good.json" --output-dir "$tmp/o" --tc maybe
expect 1 "truncated.json: malformed JSON" -- "$IRTRACK" fuse "$tmp/truncated.json" --output-dir "$tmp/o"
expect 1 "negative.json: entry 0: bbox has a negative width" -- "$IRTRACK" fuse "$tmp/negative.json" --output-dir "$tmp/o"
expect 1 "empty.json: empty file" -- "$IRTRACK" fuse "$tmp/empty.json" --output-dir "$tmp/o"
expect 1 "missing.json: cannot open" -- "$IRTRACK" fuse "$tmp/missing.json" --output-dir "$tmp/o"
[ -e "$tmp/o" ] && { echo "FAIL: a failed fuse created output"; fail=$((fail + 1)); }

# A good run, then a failing run into the same folder: the earlier result survives.
expect 0 "1 sequences, 1 frames" -- "$IRTRACK" fuse "$tmp/good.json" --output-dir "$tmp/o"
before=$(cat "$tmp/o/seq.json")
expect 1 "malformed JSON" -- "$IRTRACK" fuse "$tmp/truncated.json" --output-dir "$tmp/o"
[ "$(cat "$tmp/o/seq.json")" = "$before" ] || { echo "FAIL: earlier output changed"; fail=$((fail + 1)); }

# score: labels of a different length are an error, not a truncation.
mkdir -p "$tmp/labels/seq"
printf '{"exist": [1, 1], "gt_rect": [[10, 10, 5, 5], [10, 10, 5, 5]]}' > "$tmp/labels/seq/IR_label.json"
expect 1 "1 frames but the labels have 2" -- "$IRTRACK" score "$tmp/o" "$tmp/labels"
printf '{"exist": [1], "gt_rect": [[10, 10, 5, 5]]}' > "$tmp/labels/seq/IR_label.json"
expect 0 "mean over 1 sequences: 1.000000" -- "$IRTRACK" score "$tmp/o" "$tmp/labels"
expect 0 '"mean": 1.0' -- "$IRTRACK" score "$tmp/o" "$tmp/labels" --json
expect 1 "no labels for sequence 'seq'" -- "$IRTRACK" score "$tmp/o" "$tmp"
expect 1 "is not a directory" -- "$IRTRACK" score "$tmp/nothing" "$tmp/labels"
printf '{"res": [[1, 2, 3]]}' > "$tmp/o/seq.json"
expect 1 "seq.json: res[0]" -- "$IRTRACK" score "$tmp/o" "$tmp/labels"

# convert (with ONNX): a good model to .irm and back through info; bad models.
fixtures="$(dirname "$0")/../fixtures/onnx"
if "$IRTRACK" convert --help >/dev/null 2>&1; then
  expect 0 "6 tensors, 2 nodes (0 nodes folded to constants, 0 BatchNorm folded, 1 SiLU recognised, 1 activations fused into Conv" -- "$IRTRACK" convert "$fixtures/conv_silu.onnx" -o "$tmp/m.irm"
  expect 0 "ops: Conv x1 Mul x1" -- "$IRTRACK" info "$tmp/m.irm"
  # 3x3 conv 3->2 on 8x8 (2*2*64*27 = 6912) + bias (128) + the Mul by two (128).
  expect 0 "FLOPs per run: 7168" -- "$IRTRACK" info "$tmp/m.irm"
  # infer: .npy inputs written by hand (format 1.0, 128-byte header, zero payload).
  npy() {  # npy FILE DESCR SHAPE PAYLOAD_BYTES
    local h="{'descr': '$2', 'fortran_order': False, 'shape': $3, }"
    { printf '\x93NUMPY\x01\x00\x76\x00'; printf '%-117s\n' "$h"; head -c "$4" /dev/zero; } > "$1"
  }
  npy "$tmp/x.npy" '<f4' '(1, 3, 8, 8)' 768
  npy "$tmp/xs.npy" '<f4' '(1, 3, 4, 16)' 768
  npy "$tmp/xd.npy" '<f8' '(1, 3, 8, 4)' 768
  mkdir -p "$tmp/inf" "$tmp/dump"
  expect 0 "output output0 [1, 2, 8, 8] float32" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --output-dir "$tmp/inf" --threads 2
  [ -s "$tmp/inf/output0.npy" ] || { echo "FAIL: infer wrote no output0.npy"; fail=$((fail + 1)); }
  expect 0 "min" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --repeat 3
  expect 0 "slowest nodes" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --profile-nodes 1
  expect 1 "--profile-nodes must be >= 0" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --profile-nodes -1
  # input, the Conv+SiLU result and the output (the Mul by two)
  expect 0 "dumped 3 tensors" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --dump-all "$tmp/dump"
  [ -s "$tmp/dump/images.npy" ] && [ -s "$tmp/dump/output0.npy" ] || { echo "FAIL: --dump-all misses a tensor"; fail=$((fail + 1)); }
  # compare two --dump-all folders, in the model's order: reference and fast kernels agree
  # bit for bit; an input of ones differs first at the input; a file only one folder holds.
  mkdir -p "$tmp/dumpf" "$tmp/dump1"
  expect 0 "dumped 3 tensors" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --kernels fast --dump-all "$tmp/dumpf"
  expect 0 "3 tensors in both folders, 3 bit-identical; none differs by more than 0" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dumpf" --model "$tmp/m.irm"
  expect 0 "images.npy [input]: 192 elements" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dumpf" --model "$tmp/m.irm"
  { printf '\x93NUMPY\x01\x00\x76\x00'; printf '%-117s\n' "{'descr': '<f4', 'fortran_order': False, 'shape': (1, 3, 8, 8), }";
    for _ in $(seq 192); do printf '\x00\x00\x80\x3f'; done; } > "$tmp/x1.npy"
  expect 0 "dumped 3 tensors" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x1.npy" --dump-all "$tmp/dump1"
  expect 0 "0 bit-identical; first beyond 0: images.npy (input)" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dump1" --model "$tmp/m.irm"
  expect 0 "first beyond 2: m.npy (Conv /conv/Conv)" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dump1" --model "$tmp/m.irm" --atol 2
  expect 0 "first beyond 6: output0.npy (Mul /scale/Mul)" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dump1" --model "$tmp/m.irm" --atol 6
  cp "$tmp/dump/images.npy" "$tmp/dumpf/extra.npy"
  expect 0 "only in $tmp/dumpf (1): extra.npy" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dumpf" --model "$tmp/m.irm"
  cp "$tmp/dump/images.npy" "$tmp/dump/extra.npy"
  expect 0 "extra.npy [not in the model]: 192 elements" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dumpf" --model "$tmp/m.irm"
  expect 0 "4 tensors in both folders, 4 bit-identical" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dumpf"
  rm "$tmp/dump/extra.npy"
  # The model's order puts its own tensors first; without --model the order is by name.
  cp "$tmp/dump/images.npy" "$tmp/dump/a.npy"
  cp "$tmp/dump1/images.npy" "$tmp/dump1/a.npy"
  expect 0 "first beyond 0: images.npy (input)" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dump1" --model "$tmp/m.irm"
  expect 0 "first beyond 0: a.npy" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dump1"
  rm "$tmp/dump/a.npy" "$tmp/dump1/a.npy"
  expect 2 "compare two .npy files or two folders, not a folder" -- "$IRTRACK" compare "$tmp/dump" "$tmp/x.npy"
  expect 1 "$tmp/nothing: no such file or folder" -- "$IRTRACK" compare "$tmp/dump" "$tmp/nothing"
  mkdir -p "$tmp/bad1" "$tmp/bad2"; echo garbage > "$tmp/bad1/t.npy"; cp "$tmp/bad1/t.npy" "$tmp/bad2/t.npy"
  cp "$tmp/dump/images.npy" "$tmp/bad1/u.npy"; cp "$tmp/dump/images.npy" "$tmp/bad2/u.npy"
  expect 1 "bad1/t.npy: not a .npy file (bad magic)" -- "$IRTRACK" compare "$tmp/bad1" "$tmp/bad2"
  # the unreadable file is named and skipped: the others are still compared
  expect 1 "u.npy: 192 elements, max abs 0" -- "$IRTRACK" compare "$tmp/bad1" "$tmp/bad2"
  expect 1 "1 tensor not compared (above)" -- "$IRTRACK" compare "$tmp/bad1" "$tmp/bad2"
  expect 2 "--atol: '-1' is not a finite number >= 0" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dumpf" --atol -1
  expect 2 "--model and --atol are for two folders" -- "$IRTRACK" compare "$tmp/x.npy" "$tmp/x.npy" --model "$tmp/m.irm"
  expect 1 "bad magic" -- "$IRTRACK" compare "$tmp/dump" "$tmp/dumpf" --model "$tmp/good.json"
  expect 1 "input 'images' has shape [1,3,8,8], given [1,3,4,16]" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/xs.npy"
  expect 1 "input 'images' is float32, given float64" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/xd.npy"
  expect 1 "bad magic" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/good.json"
  expect 1 "the model has 1 inputs, 2 given" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --input "$tmp/x.npy"
  expect 1 "--threads must be 1..256" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --threads 0
  expect 1 "--kernels must be reference or fast" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --kernels simd
  expect 2 "usage: irtrack infer" -- "$IRTRACK" infer "$tmp/m.irm"
  expect 1 "unknown ISA 'mmx'" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --isa mmx
  expect 0 "isa scalar" -- "$IRTRACK" infer "$tmp/m.irm" --input "$tmp/x.npy" --kernels fast --isa scalar
  # layers: the one Conv (3->2, 3x3 on 8x8, SiLU fused, bias) as CSV; 6912 FLOPs = 0.007 MFLOP.
  # The last column, fused_into, empty: no depthwise + 1x1 pair.
  expect 0 "m,/conv/Conv,1,3,8,8,2,8,8,3,3,1,1,1,1,1,1,1,silu,1,0.007,reference," -- "$IRTRACK" layers "$tmp/m.irm" --kernels reference
  expect 1 "bad magic" -- "$IRTRACK" layers "$tmp/good.json"
  expect 2 "--kernels must be reference or fast" -- "$IRTRACK" layers "$tmp/m.irm" --kernels simd
  expect 2 "usage: irtrack layers" -- "$IRTRACK" layers
  # detect: a real detector (the P3-5 golden fixture, 160x128 input) on a 60x48 frame.
  "$IRTRACK" convert "$fixtures/../models/yolo11t-p345-v11/model.onnx" -o "$tmp/det.irm" > /dev/null
  # layers on it: the v11 head's depthwise runs fused with its 1x1 under the fast kernels only.
  expect 0 "silu,1,0.092,depthwise,/model.23/cv3.0/cv3.0.0/cv3.0.0.1/conv/Conv" -- "$IRTRACK" layers "$tmp/det.irm"
  if "$IRTRACK" layers "$tmp/det.irm" --kernels reference | grep -q ',reference,.'; then
    echo "FAIL: layers --kernels reference names a fused 1x1"
    fail=$((fail + 1))
  else
    pass=$((pass + 1))
  fi
  npy "$tmp/frame.npy" '|u1' '(48, 60, 3)' 8640
  expect 0 "(frame 60x48, model input 160x128)" -- "$IRTRACK" detect "$tmp/det.irm" --image "$tmp/frame.npy" --threads 2
  expect 0 "decode+NMS" -- "$IRTRACK" detect "$tmp/det.irm" --image "$tmp/frame.npy" --conf 0.5 --max-det 2 --repeat 1
  expect 1 "first output must be [1, 4 + classes, anchors]" -- "$IRTRACK" detect "$tmp/m.irm" --image "$tmp/frame.npy"
  expect 1 "need an H x W x 3 uint8 image" -- "$IRTRACK" detect "$tmp/det.irm" --image "$tmp/x.npy"
  expect 1 "--conf in [0, 1]" -- "$IRTRACK" detect "$tmp/det.irm" --image "$tmp/frame.npy" --conf 2
  expect 2 "usage: irtrack detect" -- "$IRTRACK" detect "$tmp/det.irm"
  expect 1 "unsupported op 'Einsum'" -- "$IRTRACK" convert "$fixtures/unsupported.onnx" -o "$tmp/u.irm"
  expect 1 "not an ONNX model" -- "$IRTRACK" convert "$tmp/good.json" -o "$tmp/u.irm"
  expect 2 "usage: irtrack convert" -- "$IRTRACK" convert "$fixtures/conv_silu.onnx"
  [ -e "$tmp/u.irm" ] && { echo "FAIL: a failed convert wrote output"; fail=$((fail + 1)); }
  head -c 700 "$tmp/m.irm" > "$tmp/cut.irm"
  expect 1 "header says" -- "$IRTRACK" info "$tmp/cut.irm"
fi

# info: damaged and foreign files (the loader's other failures are unit-tested).
expect 2 "usage: irtrack info" -- "$IRTRACK" info
expect 1 "bad magic" -- "$IRTRACK" info "$tmp/good.json"
expect 1 "truncated model file" -- "$IRTRACK" info "$tmp/empty.json"
expect 1 "cannot open" -- "$IRTRACK" info "$tmp/none.irm"

# compare: usage and a file that is not .npy (real .npy files are compared below).
expect 2 "usage: irtrack compare" -- "$IRTRACK" compare "$tmp/good.json"
expect 1 "bad magic" -- "$IRTRACK" compare "$tmp/good.json" "$tmp/good.json"

# dynamics (built with OpenCV): bad arguments and unreadable input; then a real run on a
# folder of 8-bit PGM frames, checking every output file's size (header + payload).
if "$IRTRACK" dynamics --help >/dev/null 2>&1; then
  expect 2 "--mode must be fd or of" -- "$IRTRACK" dynamics --mode xx --video "$tmp" --output-dir "$tmp/d"
  expect 2 "--video is required" -- "$IRTRACK" dynamics --mode fd --output-dir "$tmp/d"
  expect 2 "--frames: expected A:B" -- "$IRTRACK" dynamics --mode fd --video "$tmp" --output-dir "$tmp/d" --frames 3
  expect 2 "--save-flow needs --mode of" -- "$IRTRACK" dynamics --mode fd --video "$tmp" --output-dir "$tmp/d" --save-flow
  expect 2 "--flow-sums must be opencv or fast" -- "$IRTRACK" dynamics --mode of --video "$tmp" --output-dir "$tmp/d" --flow-sums x
  expect 2 "unknown ISA" -- "$IRTRACK" dynamics --mode fd --video "$tmp" --output-dir "$tmp/d" --isa mmx
  expect 1 "no such file or folder" -- "$IRTRACK" dynamics --mode fd --video "$tmp/none.avi" --output-dir "$tmp/d"
  printf 'not a video' > "$tmp/bad.avi"
  expect 1 "cannot open the video" -- "$IRTRACK" dynamics --mode of --video "$tmp/bad.avi" --output-dir "$tmp/d"
  mkdir -p "$tmp/frames"
  for t in 0 1 2 3; do
    { printf 'P5\n32 24\n255\n'; head -c 768 /dev/urandom; } > "$tmp/frames/$t.pgm"
  done
  expect 0 "3 frames written" -- "$IRTRACK" dynamics --mode of --video "$tmp/frames" --output-dir "$tmp/d" --frames 1: --save-flow
  for t in 1 2 3; do
    [ "$(stat -c %s "$tmp/d/$t.npy")" -eq $((128 + 32 * 24 * 3)) ] || { echo "FAIL: $t.npy size"; fail=$((fail + 1)); }
    [ "$(stat -c %s "$tmp/d/$t.flow.npy")" -eq $((128 + 32 * 24 * 2 * 4)) ] || { echo "FAIL: $t.flow.npy size"; fail=$((fail + 1)); }
  done
  [ -e "$tmp/d/0.npy" ] && { echo "FAIL: frame 0 written despite --frames 1:"; fail=$((fail + 1)); }
  expect 0 "bit-identical 100.000000%" -- "$IRTRACK" compare "$tmp/d/1.npy" "$tmp/d/1.npy"
  expect 0 "IRTRACK_ISA ignored: unknown ISA 'mmx'" -- env IRTRACK_ISA=mmx "$IRTRACK" dynamics --mode fd --video "$tmp/frames" --output-dir "$tmp/e" --frames 0:1
  # The flow must not depend on the thread count or the ISA (bit for bit), in both sum modes.
  for sums in opencv fast; do
    expect 0 "3 frames written" -- "$IRTRACK" dynamics --mode of --video "$tmp/frames" --output-dir "$tmp/t1" --frames 1:4 --save-flow --flow-sums $sums
    expect 0 "3 frames written" -- "$IRTRACK" dynamics --mode of --video "$tmp/frames" --output-dir "$tmp/t2" --frames 1:4 --save-flow --flow-sums $sums --threads 2 --isa scalar
    expect 0 "bit-identical 100.000000%" -- "$IRTRACK" compare "$tmp/t1/3.flow.npy" "$tmp/t2/3.flow.npy"
  done
  expect 0 "2304 elements (uint8)" -- "$IRTRACK" compare "$tmp/d/1.npy" "$tmp/d/2.npy"
  expect 1 "dtypes differ: uint8 vs float32" -- "$IRTRACK" compare "$tmp/d/1.npy" "$tmp/d/1.flow.npy"
  printf 'P5\n16 16\n255\n' > "$tmp/frames/4.pgm"; head -c 256 /dev/urandom >> "$tmp/frames/4.pgm"
  expect 1 "frame size changed" -- "$IRTRACK" dynamics --mode fd --video "$tmp/frames" --output-dir "$tmp/d2"
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
