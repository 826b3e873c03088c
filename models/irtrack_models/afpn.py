"""The AFPN-P2345 neck (Asymptotic Feature Pyramid Network over strides 4/8/16/32) with C3k2
blocks in place of AFPN's BasicBlocks — the paper's "AFPN-P2345-C3k2".

Levels are fused asymptotically: first P2+P3, then P2..P4, then all four, each fusion an ASFF
(per-pixel softmax weights over the levels, from 1x1 "compress" convs), levels brought to a
common size by 1x1 conv + bilinear upsampling (x2/x4/x8, align_corners=False) or by k x k
stride-k convolutions (k = 2/4/8). Attribute names follow the AFPN reference code."""
import torch
import torch.nn as nn

from .blocks import C3k2, Conv


class Upsample(nn.Module):
    def __init__(self, c1, c2, scale):
        super().__init__()
        self.upsample = nn.Sequential(Conv(c1, c2, 1), nn.Upsample(scale_factor=scale, mode="bilinear"))

    def forward(self, x):
        return self.upsample(x)


class Downsample(nn.Module):
    """k x k stride-k convolution (k = 2, 4, 8), no padding."""

    def __init__(self, c1, c2, k):
        super().__init__()
        self.downsample = Conv(c1, c2, k, k, 0)

    def forward(self, x):
        return self.downsample(x)


class ASFF(nn.Module):
    """Adaptively spatial feature fusion of n inputs already at one size and width."""

    def __init__(self, inter_dim, n, compress_c=8):
        super().__init__()
        self.n = n
        for i in range(n):
            setattr(self, f"weight_level_{i + 1}", Conv(inter_dim, compress_c, 1))
        self.weight_levels = nn.Conv2d(compress_c * n, n, 1)
        self.conv = Conv(inter_dim, inter_dim, 3)

    def forward(self, *xs):
        w = torch.cat([getattr(self, f"weight_level_{i + 1}")(x) for i, x in enumerate(xs)], 1)
        w = torch.softmax(self.weight_levels(w), dim=1)
        fused = xs[0] * w[:, 0:1]
        for i in range(1, self.n):
            fused = fused + xs[i] * w[:, i:i + 1]
        return self.conv(fused)


def _blocks(c, n):
    return C3k2(c, c, n, False, 0.5)


class BlockBodyP2345(nn.Module):
    def __init__(self, ch, n=1):
        super().__init__()
        c0, c1, c2, c3 = ch
        self.blocks_scalezero1 = Conv(c0, c0, 1)
        self.blocks_scaleone1 = Conv(c1, c1, 1)
        self.downsample_scalezero1_2 = Downsample(c0, c1, 2)
        self.upsample_scaleone1_2 = Upsample(c1, c0, 2)
        self.asff_scalezero1 = ASFF(c0, 2)
        self.asff_scaleone1 = ASFF(c1, 2)
        self.blocks_scalezero2 = _blocks(c0, n)
        self.blocks_scaleone2 = _blocks(c1, n)

        self.blocks_scaletwo2 = Conv(c2, c2, 1)
        self.downsample_scalezero2_2 = Downsample(c0, c1, 2)
        self.downsample_scalezero2_4 = Downsample(c0, c2, 4)
        self.downsample_scaleone2_2 = Downsample(c1, c2, 2)
        self.upsample_scaleone2_2 = Upsample(c1, c0, 2)
        self.upsample_scaletwo2_2 = Upsample(c2, c1, 2)
        self.upsample_scaletwo2_4 = Upsample(c2, c0, 4)
        self.asff_scalezero2 = ASFF(c0, 3)
        self.asff_scaleone2 = ASFF(c1, 3)
        self.asff_scaletwo2 = ASFF(c2, 3)
        self.blocks_scalezero3 = _blocks(c0, n)
        self.blocks_scaleone3 = _blocks(c1, n)
        self.blocks_scaletwo3 = _blocks(c2, n)

        self.blocks_scalethree3 = Conv(c3, c3, 1)
        self.downsample_scalezero3_2 = Downsample(c0, c1, 2)
        self.downsample_scalezero3_4 = Downsample(c0, c2, 4)
        self.downsample_scalezero3_8 = Downsample(c0, c3, 8)
        self.upsample_scaleone3_2 = Upsample(c1, c0, 2)
        self.downsample_scaleone3_2 = Downsample(c1, c2, 2)
        self.downsample_scaleone3_4 = Downsample(c1, c3, 4)
        self.upsample_scaletwo3_4 = Upsample(c2, c0, 4)
        self.upsample_scaletwo3_2 = Upsample(c2, c1, 2)
        self.downsample_scaletwo3_2 = Downsample(c2, c3, 2)
        self.upsample_scalethree3_8 = Upsample(c3, c0, 8)
        self.upsample_scalethree3_4 = Upsample(c3, c1, 4)
        self.upsample_scalethree3_2 = Upsample(c3, c2, 2)
        self.asff_scalezero3 = ASFF(c0, 4)
        self.asff_scaleone3 = ASFF(c1, 4)
        self.asff_scaletwo3 = ASFF(c2, 4)
        self.asff_scalethree3 = ASFF(c3, 4)
        self.blocks_scalezero4 = _blocks(c0, n)
        self.blocks_scaleone4 = _blocks(c1, n)
        self.blocks_scaletwo4 = _blocks(c2, n)
        self.blocks_scalethree4 = _blocks(c3, n)

    def forward(self, x):
        x0, x1, x2, x3 = x
        x0 = self.blocks_scalezero1(x0)
        x1 = self.blocks_scaleone1(x1)
        s0 = self.asff_scalezero1(x0, self.upsample_scaleone1_2(x1))
        s1 = self.asff_scaleone1(self.downsample_scalezero1_2(x0), x1)
        x0 = self.blocks_scalezero2(s0)
        x1 = self.blocks_scaleone2(s1)

        x2 = self.blocks_scaletwo2(x2)
        s0 = self.asff_scalezero2(x0, self.upsample_scaleone2_2(x1), self.upsample_scaletwo2_4(x2))
        s1 = self.asff_scaleone2(self.downsample_scalezero2_2(x0), x1, self.upsample_scaletwo2_2(x2))
        s2 = self.asff_scaletwo2(self.downsample_scalezero2_4(x0), self.downsample_scaleone2_2(x1), x2)
        x0 = self.blocks_scalezero3(s0)
        x1 = self.blocks_scaleone3(s1)
        x2 = self.blocks_scaletwo3(s2)

        x3 = self.blocks_scalethree3(x3)
        s0 = self.asff_scalezero3(x0, self.upsample_scaleone3_2(x1), self.upsample_scaletwo3_4(x2),
                                  self.upsample_scalethree3_8(x3))
        s1 = self.asff_scaleone3(self.downsample_scalezero3_2(x0), x1, self.upsample_scaletwo3_2(x2),
                                 self.upsample_scalethree3_4(x3))
        s2 = self.asff_scaletwo3(self.downsample_scalezero3_4(x0), self.downsample_scaleone3_2(x1), x2,
                                 self.upsample_scalethree3_2(x3))
        s3 = self.asff_scalethree3(self.downsample_scalezero3_8(x0), self.downsample_scaleone3_4(x1),
                                   self.downsample_scaletwo3_2(x2), x3)
        return [self.blocks_scalezero4(s0), self.blocks_scaleone4(s1), self.blocks_scaletwo4(s2),
                self.blocks_scalethree4(s3)]


class AFPN_P2345(nn.Module):
    """in_channels of P2..P5 -> reduced by `factor` -> BlockBody -> `hidden` channels each."""

    def __init__(self, in_channels, hidden=256, factor=4, n=1):
        super().__init__()
        red = [max(c // factor, 8) for c in in_channels]
        for i, (c, r) in enumerate(zip(in_channels, red)):
            setattr(self, f"conv{i}", Conv(c, r, 1))
        self.body = BlockBodyP2345(red, n)
        for i, r in enumerate(red):
            setattr(self, f"conv{i}{i}", Conv(r, hidden, 1))

    def forward(self, x):
        x = [getattr(self, f"conv{i}")(xi) for i, xi in enumerate(x)]
        out = self.body(x)
        return [getattr(self, f"conv{i}{i}")(o) for i, o in enumerate(out)]
