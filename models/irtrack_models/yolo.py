"""YOLO11 detectors as ultralytics builds them from its YAML files: a layer list
`[from, repeats, module, args]`, scaled by (depth, width, max_channels), held in
`self.model` (an nn.Sequential), so parameter names are `model.<i>.<...>` as in ultralytics.

Configurations: neck "p345" (yolo11.yaml), "p2345" (the same with a stride-4 level, as
ultralytics' yolov8-p2.yaml extends yolov8.yaml) and "afpn" (AFPN-P2345-C3k2 over backbone
P2..P5, `hidden` channels per level); head "v11" (YOLO11 Detect) or "v8" (legacy=True)."""
import math

import torch
import torch.nn as nn

from .afpn import AFPN_P2345
from .blocks import C2PSA, C3k2, SPPF, Concat, Conv
from .head import Detect

SCALES = {  # depth, width, max_channels (ultralytics yolo11.yaml)
    "n": (0.50, 0.25, 1024),
    "s": (0.50, 0.50, 1024),
    "m": (0.50, 1.00, 512),
    "l": (1.00, 1.00, 512),
    "x": (1.00, 1.50, 512),
    # Not an ultralytics scale: the n architecture at a quarter of its width, for golden fixtures
    # small enough to commit (every block, op and shape rule of the real scales is kept).
    "t": (0.50, 0.0625, 1024),
}

BACKBONE = [
    [-1, 1, "Conv", [64, 3, 2]],  # 0 P1/2
    [-1, 1, "Conv", [128, 3, 2]],  # 1 P2/4
    [-1, 2, "C3k2", [256, False, 0.25]],  # 2
    [-1, 1, "Conv", [256, 3, 2]],  # 3 P3/8
    [-1, 2, "C3k2", [512, False, 0.25]],  # 4
    [-1, 1, "Conv", [512, 3, 2]],  # 5 P4/16
    [-1, 2, "C3k2", [512, True]],  # 6
    [-1, 1, "Conv", [1024, 3, 2]],  # 7 P5/32
    [-1, 2, "C3k2", [1024, True]],  # 8
    [-1, 1, "SPPF", [1024, 5]],  # 9
    [-1, 2, "C2PSA", [1024]],  # 10
]

HEAD_P345 = [
    [-1, 1, "Upsample", [None, 2, "nearest"]],
    [[-1, 6], 1, "Concat", [1]],
    [-1, 2, "C3k2", [512, False]],  # 13
    [-1, 1, "Upsample", [None, 2, "nearest"]],
    [[-1, 4], 1, "Concat", [1]],
    [-1, 2, "C3k2", [256, False]],  # 16 P3
    [-1, 1, "Conv", [256, 3, 2]],
    [[-1, 13], 1, "Concat", [1]],
    [-1, 2, "C3k2", [512, False]],  # 19 P4
    [-1, 1, "Conv", [512, 3, 2]],
    [[-1, 10], 1, "Concat", [1]],
    [-1, 2, "C3k2", [1024, True]],  # 22 P5
    [[16, 19, 22], 1, "Detect", ["nc"]],
]

HEAD_P2345 = [
    [-1, 1, "Upsample", [None, 2, "nearest"]],
    [[-1, 6], 1, "Concat", [1]],
    [-1, 2, "C3k2", [512, False]],  # 13
    [-1, 1, "Upsample", [None, 2, "nearest"]],
    [[-1, 4], 1, "Concat", [1]],
    [-1, 2, "C3k2", [256, False]],  # 16
    [-1, 1, "Upsample", [None, 2, "nearest"]],
    [[-1, 2], 1, "Concat", [1]],
    [-1, 2, "C3k2", [128, False]],  # 19 P2
    [-1, 1, "Conv", [128, 3, 2]],
    [[-1, 16], 1, "Concat", [1]],
    [-1, 2, "C3k2", [256, False]],  # 22 P3
    [-1, 1, "Conv", [256, 3, 2]],
    [[-1, 13], 1, "Concat", [1]],
    [-1, 2, "C3k2", [512, False]],  # 25 P4
    [-1, 1, "Conv", [512, 3, 2]],
    [[-1, 10], 1, "Concat", [1]],
    [-1, 2, "C3k2", [1024, True]],  # 28 P5
    [[19, 22, 25, 28], 1, "Detect", ["nc"]],
]

HEAD_AFPN = [
    [[2, 4, 6, 10], 1, "AFPN_P2345", ["hidden"]],  # 11
    [[11], 1, "Detect", ["nc"]],  # 12: Detect over the four AFPN outputs
]


def make_divisible(x, divisor=8):
    return math.ceil(x / divisor) * divisor


class Upsample(nn.Upsample):
    def __init__(self, size, scale, mode):
        super().__init__(size=size, scale_factor=scale, mode=mode)


class YoloModel(nn.Module):
    def __init__(self, scale="n", neck="p345", head="v11", nc=1, ch=3, hidden=256):
        super().__init__()
        depth, width, max_ch = SCALES[scale]
        spec = BACKBONE + {"p345": HEAD_P345, "p2345": HEAD_P2345, "afpn": HEAD_AFPN}[neck]
        legacy = head == "v8"
        chs, layers, save = [ch], [], set()
        for i, (f, n, name, args) in enumerate(spec):
            n = max(round(n * depth), 1) if n > 1 else n
            args = [nc if a == "nc" else hidden if a == "hidden" else a for a in args]
            c_out = None
            if name in ("Conv", "C3k2", "SPPF", "C2PSA"):
                c1, c2 = chs[f], make_divisible(min(args[0], max_ch) * width, 8)
                args = [c1, c2, *args[1:]]
                if name in ("C3k2", "C2PSA"):
                    args.insert(2, n)
                    n = 1
                if name == "C3k2" and scale in "mlx":
                    args[3] = True  # ultralytics forces C3k blocks at the larger scales
                m = {"Conv": Conv, "C3k2": C3k2, "SPPF": SPPF, "C2PSA": C2PSA}[name](*args)
                c_out = c2
            elif name == "Upsample":
                m, c_out = Upsample(*args), chs[f]
            elif name == "Concat":
                m, c_out = Concat(*args), sum(chs[x] for x in f)
            elif name == "AFPN_P2345":
                m = AFPN_P2345([chs[x] for x in f], hidden=args[0], n=max(round(2 * depth), 1))
                c_out = [args[0]] * 4
            elif name == "Detect":
                det_ch = chs[f[0]] if isinstance(chs[f[0]], list) else [chs[x] for x in f]
                m = Detect(nc, det_ch, legacy=legacy)
            else:
                raise ValueError(name)
            m.i, m.f = i, f
            save.update(x % i for x in ([f] if isinstance(f, int) else f) if x != -1)
            layers.append(m)
            if i == 0:
                chs = []  # from here on chs[j] is layer j's output width (chs[-1] the previous)
            chs.append(c_out)
        self.model = nn.Sequential(*layers)
        self.save = sorted(save)
        det = self.model[-1]
        nl = det.nl
        det.stride = torch.tensor([4.0, 8.0, 16.0, 32.0][4 - nl:])
        self.stride = det.stride
        det.bias_init()

    def forward(self, x):
        y = []
        for m in self.model:
            if m.f != -1:
                if isinstance(m.f, int):
                    x = y[m.f]
                elif len(m.f) == 1 and isinstance(y[m.f[0]], list):
                    x = list(y[m.f[0]])
                else:
                    x = [x if j == -1 else y[j] for j in m.f]
            x = m(x)
            y.append(x if m.i in self.save else None)
        return x
