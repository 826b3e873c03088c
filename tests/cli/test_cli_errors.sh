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

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
