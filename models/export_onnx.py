#!/usr/bin/python3
"""Export an irtrack reference detector to ONNX (static shape, opset 13) with the metadata
irtrack needs to run it, and optionally golden tensors: a seeded random input in [0, 1]
(`input.npy`, NCHW float32) and PyTorch's output (`output.npy`, [1, 4 + nc, anchors]).

Weights: a state_dict file trained in ultralytics (--weights, a plain state_dict of the same
configuration), or seeded random weights with randomised BatchNorm statistics (so BatchNorm
folding is exercised), class biases at 0 and the head's last convs scaled so scores and boxes
spread out (so NMS has real work, not near-ties).

  /usr/bin/python3 models/export_onnx.py --scale n --neck afpn --head v11 --hidden 64 \\
      --imgsz 512 640 -o model.onnx [--golden-dir DIR]
"""
import argparse
import json
import os
import sys

import numpy as np
import onnx
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from irtrack_models.yolo import SCALES, YoloModel  # noqa: E402


def randomise(model, seed):
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for name, t in model.state_dict().items():
            if name.endswith("num_batches_tracked") or ".dfl." in name:
                continue
            if name.endswith("running_var"):
                t.copy_(torch.rand(t.shape, generator=g) * 1.5 + 0.5)
            elif name.endswith("running_mean"):
                t.copy_(torch.randn(t.shape, generator=g) * 0.1)
            elif name.endswith("bn.weight"):
                t.copy_(torch.rand(t.shape, generator=g) + 0.5)
            elif name.endswith("bn.bias"):
                t.copy_(torch.randn(t.shape, generator=g) * 0.1)
            elif t.dim() == 4:
                fan_in = t.shape[1] * t.shape[2] * t.shape[3]
                t.copy_(torch.randn(t.shape, generator=g) * (1.6 / fan_in) ** 0.5)
            else:
                t.copy_(torch.randn(t.shape, generator=g) * 0.05)
        det = model.model[-1]
        for b in det.cv3:
            b[-1].bias.zero_()


def spread_head(model, x, target_spread=4.0):
    """Random weights leave the head's logits nearly constant (scores all ~0.52, boxes all
    alike), which makes NMS a coin toss between near-ties. Rescale each level's last box and
    class conv so its logits' 5-95 % quantile range is `target_spread` on the given input (a
    quantile range, as zero padding makes the border cells outliers)."""
    det = model.model[-1]
    convs = [b[-1] for b in det.cv2] + [b[-1] for b in det.cv3]
    stds = {}
    hooks = [c.register_forward_hook(lambda m, i, o: stds.__setitem__(m, float(o.flatten().quantile(0.95) - o.flatten().quantile(0.05)))) for c in convs]
    with torch.no_grad():
        model(x)
        for h in hooks:
            h.remove()
        for c in convs:
            c.weight.mul_(target_spread / max(stds[c], 1e-6))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scale", default="n", choices=sorted(SCALES))
    ap.add_argument("--neck", default="afpn", choices=["p345", "p2345", "afpn"])
    ap.add_argument("--head", default="v11", choices=["v8", "v11"])
    ap.add_argument("--hidden", type=int, default=256, help="AFPN width per level")
    ap.add_argument("--imgsz", type=int, nargs=2, default=[512, 640], metavar=("H", "W"))
    ap.add_argument("--weights", help="state_dict (.pt) of the same configuration")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--golden-dir")
    a = ap.parse_args()

    torch.manual_seed(a.seed)
    model = YoloModel(a.scale, a.neck, a.head, nc=1, hidden=a.hidden)
    if a.weights:
        model.load_state_dict(torch.load(a.weights, map_location="cpu"))
    else:
        randomise(model, a.seed)
    model.eval()
    h, w = a.imgsz
    x = torch.from_numpy(np.random.default_rng(a.seed).random((1, 3, h, w), dtype=np.float32))
    if not a.weights:
        spread_head(model, x)
    with torch.no_grad():
        y = model(x)
        torch.onnx.export(model, x, a.output, opset_version=13, input_names=["images"],
                          output_names=["output0"], do_constant_folding=True)
    m = onnx.load(a.output)
    meta = {
        "irtrack.input_size": f"{w}x{h}",
        "irtrack.channel_order": "g,d1,d2|g,v,u|gray3",
        "irtrack.mean": "0,0,0",
        "irtrack.std": "255,255,255",
        "irtrack.strides": ",".join(str(int(s)) for s in model.stride.tolist()),
        "irtrack.names": json.dumps({"0": "uav"}),
        "irtrack.config": f"yolo11{a.scale}-{a.neck}-{a.head}" + (f"-h{a.hidden}" if a.neck == "afpn" else ""),
        "irtrack.weights": "random(seed=%d)" % a.seed if not a.weights else os.path.basename(a.weights),
    }
    for k, v in meta.items():
        p = m.metadata_props.add()
        p.key, p.value = k, v
    onnx.save(m, a.output)
    if a.golden_dir:
        os.makedirs(a.golden_dir, exist_ok=True)
        np.save(os.path.join(a.golden_dir, "input.npy"), x.numpy())
        np.save(os.path.join(a.golden_dir, "output.npy"), y.numpy())
    print(f"{a.output}: {meta['irtrack.config']}, {sum(p.numel() for p in model.parameters())} parameters,"
          f" output {tuple(y.shape)}")


if __name__ == "__main__":
    main()
