"""Blender 3.4 Cycles' Principled BSDF (v1) for a delta light, as numpy: a port of
include/ctfit/export/blender_principled.h, term for term (the header cites the Cycles
sources). Used to predict Blender's renders and, by `print-values`, to check the C++.

Only what a sun on an opaque Principled BSDF evaluates: metallic, no transmission, no
sheen/clearcoat/subsurface/anisotropy, distribution 'GGX' (single scatter, the node's
default in 3.4). Returns f * (n.l), linear RGB, for unit n, l, v (arrays broadcast, last
axis the vector's).
"""
import sys

import numpy as np

WEIGHT_CUTOFF = 1e-5  # CLOSURE_WEIGHT_CUTOFF, kernel/svm/types.h


def schlick_weight(c):
    """(1 - c)^5 with 1 - c clamped to [0, 1] (schlick_fresnel, closure/bsdf_util.h)."""
    m = np.clip(1.0 - c, 0.0, 1.0)
    return m ** 5


def fresnel_dielectric(c, eta):
    """Unpolarized dielectric Fresnel, 1 where there is no refracted ray (fresnel_dielectric_cos)."""
    c = np.abs(c)
    g2 = eta * eta - 1.0 + c * c
    g = np.sqrt(np.maximum(g2, 0.0))
    a = (g - c) / (g + c)
    b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0)
    return np.where(g2 > 0, 0.5 * a * a * (1.0 + b * b), 1.0)


def dot(a, b):
    return np.sum(a * b, axis=-1)


def specular_ior(specular):
    """ior the Specular input stands for: F0 = ((ior-1)/(ior+1))^2 = 0.08 Specular (svm/closure.h)."""
    return 2.0 / (1.0 - np.sqrt(max(0.08 * specular, 0.0))) - 1.0


def cspec0(base, metallic, specular, specular_tint):
    """Normal-incidence colour of the specular lobe, saturated (bsdf_microfacet_ggx_fresnel_setup)."""
    base = np.asarray(base, dtype=np.float64)
    lum = 0.3 * base[0] + 0.6 * base[1] + 0.1 * base[2]
    tint = base / lum if lum > 0 else np.ones(3)
    tmp = (1.0 - specular_tint) + tint * specular_tint
    return np.clip(specular * 0.08 * tmp * (1.0 - metallic) + base * metallic, 0.0, 1.0)


def diffuse(p, n, l, v):
    """Burley diffuse with retro-reflection (bsdf_principled_diffuse_compute_brdf), times n.l."""
    nl, nv = dot(n, l), dot(n, v)
    fl, fv = schlick_weight(nl), schlick_weight(nv)
    rr = p["roughness"] * (dot(l, v) + 1.0)  # = 2 roughness (l.h)^2
    f = (1.0 - 0.5 * fv) * (1.0 - 0.5 * fl) + rr * (fl + fv + fl * fv * (rr - 1.0))
    w = (1.0 - np.clip(p["metallic"], 0.0, 1.0)) * np.asarray(p["base_color"], dtype=np.float64)
    return np.where((nl > 0)[..., None], w * (f * nl / np.pi)[..., None], 0.0)


def specular(p, n, l, v):
    """GGX, separable Smith G1 product, 'interpolated' Fresnel (bsdf_microfacet_ggx_eval_reflect)."""
    nl, nv = dot(n, l), dot(n, v)
    alpha = min(p["roughness"] ** 2, 1.0)
    a2 = alpha * alpha
    h = l + v
    h = h / np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-300)
    c = dot(n, h)
    # Cycles' alpha^2 / (pi cos^4 (alpha^2 + tan^2)^2), with tan^2 written through cos^2.
    d = a2 / (np.pi * (c * c * (a2 - 1.0) + 1.0) ** 2)
    nv2, nl2 = np.maximum(nv * nv, 1e-300), np.maximum(nl * nl, 1e-300)
    g = (2.0 / (1.0 + np.sqrt(1.0 + a2 * (1.0 - nv2) / nv2))) * (2.0 / (1.0 + np.sqrt(1.0 + a2 * (1.0 - nl2) / nl2)))
    ior = specular_ior(p["specular"])
    f0 = fresnel_dielectric(1.0, ior)
    fh = (fresnel_dielectric(dot(l, h), ior) - f0) / (1.0 - f0)
    cs = cspec0(p["base_color"], p["metallic"], p["specular"], p["specular_tint"])
    fcol = cs * (1.0 - fh)[..., None] + fh[..., None]
    val = fcol * (g * d * 0.25 / np.maximum(nv, 1e-300))[..., None]
    on = (nl > 0) & (nv > 0) & (a2 > 1e-7)
    if not (p["specular"] > WEIGHT_CUTOFF or p["metallic"] > WEIGHT_CUTOFF):
        on = np.zeros_like(on)
    return np.where(on[..., None], val, 0.0)


def reflectance(p, n, l, v):
    """f * (n.l), linear RGB: the diffuse and specular closures summed, neither dims the other."""
    return diffuse(p, n, l, v) + specular(p, n, l, v)


def render_sphere(p, width, height, light, circle=None, sub=8):
    """The sphere as Blender's box-filtered pixels see it: the mean over a sub x sub grid of each
    pixel, zero outside the circle (orthographic view v = +z, image y down)."""
    cx, cy, r = circle if circle else (width / 2, height / 2, 0.4 * min(width, height))
    l = np.asarray(light, dtype=np.float64)
    l = l / np.linalg.norm(l)
    o = (np.arange(sub) + 0.5) / sub
    xs = (np.arange(width)[:, None] + o[None, :]).reshape(-1)
    ys = (np.arange(height)[:, None] + o[None, :]).reshape(-1)
    X, Y = np.meshgrid((xs - cx) / r, -(ys - cy) / r)
    rho2 = X * X + Y * Y
    inside = rho2 < 1.0
    n = np.stack([X, Y, np.sqrt(np.maximum(1.0 - rho2, 0.0))], axis=-1)
    v = np.array([0.0, 0.0, 1.0])
    img = np.where(inside[..., None], reflectance(p, n, l, v), 0.0)
    return img.reshape(height, sub, width, sub, 3).mean(axis=(1, 3))


def print_values():
    """Values the C++ test (tests/export/blender_principled_test.cc) checks against."""
    p = dict(base_color=(0.5, 0.3, 0.2), metallic=0.0, specular=0.5, specular_tint=0.0, roughness=0.5)
    n = np.array([0.0, 0.0, 1.0])
    for l, v in (((0.3, 0.4, 1.0), (0.0, 0.0, 1.0)), ((0.6, 0.0, 0.8), (-0.6, 0.0, 0.8))):
        l, v = np.asarray(l) / np.linalg.norm(l), np.asarray(v) / np.linalg.norm(v)
        print("l", l, "v", v, "diffuse", diffuse(p, n, l, v), "specular", specular(p, n, l, v))


if __name__ == "__main__" and sys.argv[1:] == ["print-values"]:
    print_values()
