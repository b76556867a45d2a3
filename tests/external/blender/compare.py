"""Compares two linear float images of the same sphere (run with /usr/bin/python3: numpy, OpenImageIO).

    python3 compare.py TEST.exr REFERENCE.exr [--circle CX,CY,R] [--max-rel-rms X]

Prints the relative RMS difference sqrt(sum |t - c|^2 / sum |c|^2) over the sphere's
interior pixels (pixel centre at least 1 px inside the circle, so the silhouette's
antialiasing, which two renderers sample differently, stays out), and over every pixel
whose centre is inside. Exit 1 when --max-rel-rms is given and exceeded.
"""
import argparse
import sys

import numpy as np
import OpenImageIO as oiio


def read_rgb(path):
    img = oiio.ImageInput.open(path)
    if img is None:
        raise SystemExit(f"compare.py: cannot read {path}: {oiio.geterror()}")
    pixels = img.read_image(oiio.FLOAT)
    img.close()
    return np.asarray(pixels, dtype=np.float64)[:, :, :3]


def sphere_masks(shape, circle):
    h, w = shape[:2]
    cx, cy, r = circle if circle else (w / 2, h / 2, 0.4 * min(w, h))
    yy, xx = np.mgrid[0:h, 0:w]
    d = np.hypot(xx + 0.5 - cx, yy + 0.5 - cy)
    return d <= r - 1.0, d <= r


def rel_rms(t, c, mask):
    num = np.sum((t[mask] - c[mask]) ** 2)
    den = np.sum(c[mask] ** 2)
    return float(np.sqrt(num / den)) if den > 0 else float("nan")


def compare(test_path, ref_path, circle=None, scale=1.0):
    """(interior rel RMS, all-inside rel RMS, per-channel mean ratio test/ref over the interior).
    scale: the test image times this (an export's SCALE: its light `scale` times as bright;
    Cycles is linear in the sun's strength)."""
    t, c = read_rgb(test_path) * scale, read_rgb(ref_path)
    if t.shape != c.shape:
        raise SystemExit(f"compare.py: sizes differ {t.shape} vs {c.shape}")
    interior, inside = sphere_masks(t.shape, circle)
    ratio = t[interior].sum(axis=0) / np.maximum(c[interior].sum(axis=0), 1e-30)
    return rel_rms(t, c, interior), rel_rms(t, c, inside), ratio


def main():
    p = argparse.ArgumentParser()
    p.add_argument("test")
    p.add_argument("reference")
    p.add_argument("--circle")
    p.add_argument("--max-rel-rms", type=float)
    a = p.parse_args()
    circle = [float(x) for x in a.circle.split(",")] if a.circle else None
    interior, inside, ratio = compare(a.test, a.reference, circle)
    print(f"relative RMS {interior:.6f} (interior), {inside:.6f} (with edge pixels); "
          f"mean ratio per channel {np.array2string(ratio, precision=5)}")
    if a.max_rel_rms is not None and not interior <= a.max_rel_rms:
        print(f"FAIL: {interior:.6f} > {a.max_rel_rms}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
