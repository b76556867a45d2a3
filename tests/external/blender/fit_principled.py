"""The Principled BSDF inputs (Blender 3.4) closest to a ctfit material, fitted against the exact
Blender formulas (principled.py = include/ctfit/export/blender_principled.h), and their mismatch
by ctfit's export metric; run with /usr/bin/python3 (numpy, scipy).

    python3 fit_principled.py --m 0.25 --eta 1.5 --ks 0.4 --kd 0.5,0.3,0.2 [--fix-roughness R]

The metric is docs/conventions.md's (Exports): relative RMS of f (n.l)(n.v), RGB, over direction
pairs with l uniform on the hemisphere and v uniform for half of them, within about 2m of the
mirror direction for the other half (numpy's generator, not ctfit's; same distribution).
Prints the inputs as render_export.py's arguments, so they can be rendered and compared.
"""
import argparse
import os
import sys

import numpy as np
from scipy.optimize import least_squares

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import principled  # noqa: E402


def ctfit_reflectance(mat, n, l, v):
    """ctfit's f (n.l): kd (n.l) + ks F D G/(n.v), docs/conventions.md "The model" (fresnel
    angle 'incidence' or 'half'; D Beckmann without 1/pi; Blinn's G)."""
    dot = principled.dot
    nl, nv = dot(n, l), dot(n, v)
    h = l + v
    h = h / np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-300)
    nh, vh = dot(n, h), dot(v, h)
    m = mat["m"]
    c2 = np.maximum(nh * nh, 1e-300)
    d = np.exp(-(1 - c2) / (c2 * m * m)) / (m * m * c2 * c2)
    g = np.minimum(1.0, np.minimum(2 * nh * nl / vh, 2 * nh * nv / vh))
    c = np.clip(nl if mat.get("fresnel_angle", "incidence") == "incidence" else vh, 1e-6, 1.0)
    f = principled.fresnel_dielectric(c, mat["eta"])
    spec = np.where((nl > 0) & (nv > 0) & (nh > 0), mat["ks"] * f * d * g / np.maximum(nv, 1e-300), 0.0)
    kd = np.asarray(mat["kd"], dtype=np.float64)
    return np.where((nl > 0)[..., None], kd * np.maximum(nl, 0)[..., None], 0.0) + spec[..., None]


def sample_pairs(alpha, count, seed):
    rng = np.random.default_rng(seed)

    def directions(k):
        mu, phi = 1.0 - rng.random(k), 2 * np.pi * rng.random(k)
        s = np.sqrt(1 - mu * mu)
        return np.stack([s * np.cos(phi), s * np.sin(phi), mu], axis=-1)

    l, v = directions(count), directions(count)
    half = np.arange(count) % 2 == 0
    mirror = l * np.array([-1.0, -1.0, 1.0])
    jitter = 2.0 * max(alpha, 0.01) * np.concatenate([rng.random((count, 2)) - 0.5, np.zeros((count, 1))], axis=1)
    w = mirror + jitter
    w /= np.linalg.norm(w, axis=-1, keepdims=True)
    v[half] = w[half]
    keep = v[:, 2] > 0
    return l[keep], v[keep]


def inputs_from(x, fixed_roughness):
    r = fixed_roughness if fixed_roughness is not None else x[4]
    return dict(base_color=tuple(x[0:3]), metallic=0.0, specular=x[3], specular_tint=0.0, roughness=r)


def mismatch(mat, p, l, v):
    n = np.array([0.0, 0.0, 1.0])
    w = l[:, 2:3] * 0 + v[:, 2:3]  # the extra n.v of f (n.l)(n.v)
    t = principled.reflectance(p, n, l, v) * w
    c = ctfit_reflectance(mat, n, l, v) * w
    return float(np.sqrt(np.sum((t - c) ** 2) / np.sum(c ** 2)))


def fit(mat, fixed_roughness=None, seed=2):
    n = np.array([0.0, 0.0, 1.0])
    l, v = sample_pairs(mat["m"], 4000, seed)
    ref = ctfit_reflectance(mat, n, l, v) * v[:, 2:3]
    scale = 1.0 / np.sqrt(np.mean(ref ** 2))

    def residual(x):
        p = inputs_from(x, fixed_roughness)
        return ((principled.reflectance(p, n, l, v) * v[:, 2:3] - ref) * scale).ravel()

    k = 4 * np.pi * mat["ks"]  # the exact specular scale; F0 k as the start
    f0 = ((mat["eta"] - 1) / (mat["eta"] + 1)) ** 2
    x0 = list(np.pi * np.asarray(mat["kd"], dtype=np.float64)) + [min(f0 * k / 0.08, 12.0)]
    lo, hi = [0, 0, 0, 0], [np.inf, np.inf, np.inf, 12.4]  # Specular 12.5 is F0 = 1
    if fixed_roughness is None:
        x0, lo, hi = x0 + [np.sqrt(max(mat["m"], 0.02))], lo + [0.02], hi + [1.0]
    sol = least_squares(residual, x0, bounds=(lo, hi), x_scale="jac")
    return inputs_from(sol.x, fixed_roughness)


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--m", type=float, required=True)
    a.add_argument("--eta", type=float, default=1.5)
    a.add_argument("--ks", type=float, required=True)
    a.add_argument("--kd", required=True)
    a.add_argument("--fresnel-angle", default="incidence")
    a.add_argument("--fix-roughness", type=float)
    o = a.parse_args()
    kd = [float(x) for x in o.kd.split(",")]
    mat = dict(m=o.m, eta=o.eta, ks=o.ks, kd=kd * 3 if len(kd) == 1 else kd, fresnel_angle=o.fresnel_angle)
    p = fit(mat, o.fix_roughness)
    l, v = sample_pairs(mat["m"], 100000, 1)
    print(f"mismatch {mismatch(mat, p, l, v):.4f}")
    print("--principled --base-color " + ",".join(f"{c:.6g}" for c in p["base_color"]) +
          f" --specular {p['specular']:.6g} --roughness {p['roughness']:.6g} --metallic 0 --specular-tint 0")


if __name__ == "__main__":
    main()
