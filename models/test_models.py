#!/usr/bin/python3
"""Checks the reference definitions against ultralytics' published numbers: the parameter
count of YOLO11 n/s/m/l/x (P3-5 head, 80 classes, as the ultralytics model summaries print
them), the state_dict layout (`model.<i>....` keys of the layers ultralytics names), and that
every configuration builds and runs. Needs python3-torch; ctest runs it when torch imports.

  /usr/bin/python3 models/test_models.py
"""
import os
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from irtrack_models.yolo import YoloModel  # noqa: E402

ULTRALYTICS_PARAMS = {"n": 2624080, "s": 9458752, "m": 20114688, "l": 25372160, "x": 56966176}


def main():
    failures = 0
    for scale, want in ULTRALYTICS_PARAMS.items():
        got = sum(p.numel() for p in YoloModel(scale, "p345", "v11", nc=80).parameters())
        if got != want:
            print(f"FAIL yolo11{scale}: {got} parameters, ultralytics has {want}")
            failures += 1
    keys = YoloModel("n", "p345", "v11", nc=80).state_dict().keys()
    for k in ("model.0.conv.weight", "model.10.m.0.attn.qkv.conv.weight", "model.9.cv2.bn.running_var",
              "model.23.cv3.0.0.0.conv.weight", "model.23.cv2.2.2.bias", "model.23.dfl.conv.weight"):
        if k not in keys:
            print(f"FAIL state_dict has no {k}")
            failures += 1
    x = torch.rand(1, 3, 64, 96)
    # 64x96 input: strides 8, 16, 32 give 96 + 24 + 6 anchors; stride 4 adds 384.
    for neck, anchors in (("p345", 126), ("p2345", 510), ("afpn", 510)):
        for head in ("v8", "v11"):
            with torch.no_grad():
                y = YoloModel("t", neck, head, nc=1, hidden=32).eval()(x)
            if tuple(y.shape) != (1, 5, anchors):
                print(f"FAIL {neck}/{head}: output {tuple(y.shape)}")
                failures += 1
    print("models:", "ok" if failures == 0 else f"{failures} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
