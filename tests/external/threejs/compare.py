#!/usr/bin/python3
"""Relative RMS difference of a test image t against a reference c over a sphere.

    compare.py TEST REFERENCE CX,CY,R   -> prints the relative RMS

rel = sqrt(sum |t - c|^2 / sum |c|^2), summed over RGB of the pixels whose whole
square lies inside the circle (docs/conventions.md: the pixels a fit uses; rim
pixels the silhouette crosses depend on each renderer's edge sampling).
Run with /usr/bin/python3 (numpy and OpenImageIO).
"""
import sys

import numpy as np
import OpenImageIO as oiio


def read_rgb(path):
    buf = oiio.ImageBuf(path)
    pixels = buf.get_pixels(oiio.FLOAT)
    if pixels is None or pixels.size == 0:
        sys.exit(f"compare.py: cannot read {path}: {buf.geterror()}")
    return np.asarray(pixels, dtype=np.float64)[:, :, :3]


def interior_mask(height, width, cx, cy, r):
    """Pixels whose square [col, col+1) x [row, row+1) is wholly inside the circle."""
    rows, cols = np.mgrid[0:height, 0:width].astype(np.float64)
    # The square's corner farthest from the centre.
    dx = np.maximum(np.abs(cols - cx), np.abs(cols + 1 - cx))
    dy = np.maximum(np.abs(rows - cy), np.abs(rows + 1 - cy))
    return dx * dx + dy * dy <= r * r


def relative_rms(test, ref, mask):
    d = (test - ref)[mask]
    c = ref[mask]
    return float(np.sqrt(np.sum(d * d) / np.sum(c * c)))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    t, c = read_rgb(sys.argv[1]), read_rgb(sys.argv[2])
    if t.shape != c.shape:
        sys.exit(f"compare.py: sizes differ: {t.shape} vs {c.shape}")
    cx, cy, r = (float(v) for v in sys.argv[3].split(","))
    print(f"{relative_rms(t, c, interior_mask(c.shape[0], c.shape[1], cx, cy, r)):.6g}")
