#!/usr/bin/python3
"""Writes the paper's own frame-difference input for frame T of a video, as its released
script (Data/gen_frame_diff.py) computes it: float channel means m_t, then
np.stack([m_t, |m_t - m_t-1|, |m_t - m_t-2|]).astype(uint8) — for comparing with
`irtrack dynamics --mode fd` through `irtrack compare`.

usage: /usr/bin/python3 tools/scripts/fd_reference.py VIDEO T OUT.npy   (T >= 2)
"""
import sys

import cv2
import numpy as np


def main():
    video, t, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    if t < 2:
        sys.exit("T must be >= 2 (the released script needs two earlier frames)")
    cap = cv2.VideoCapture(video)
    means = []
    for _ in range(t + 1):
        ok, frame = cap.read()
        if not ok:
            sys.exit(f"{video}: fewer than {t + 1} frames")
        means.append(np.mean(frame, axis=2))
    cur, p1, p2 = means[t], means[t - 1], means[t - 2]
    np.save(out, np.stack([cur, np.abs(cur - p1), np.abs(cur - p2)], axis=-1).astype(np.uint8))


if __name__ == "__main__":
    main()
