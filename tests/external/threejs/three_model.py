#!/usr/bin/python3
"""three.js r187's direct-light shading of a glTF material, re-implemented, and
glTF 2.0 Appendix B's, evaluated at pixel centres of ctfit's sphere.

    three_model.py MATERIAL.gltf HARNESS.exr [--light X,Y,Z] [--circle CX,CY,R] [--supersample K]

HARNESS.exr: render_gltf.mjs's image of the same material at the same
--supersample K; the models are evaluated at the K x K sub-pixel centres (and
three's normal derivatives on that grid) and box-averaged as the harness does.
Prints, over the sphere's interior pixels, the relative RMS and the max relative
difference (pixels above 10% of the peak) of three models against the harness:
  three     this file's transcription of three's shader (docs/external-renderers.md)
  appendixB glTF 2.0 Appendix B + KHR_materials_specular (height-correlated Smith)
  separable the same with separable Smith G (the spec before 2026-01-25, and
            ctfit's glTF target before ce8f6f6)
The scene: orthographic view v = (0,0,1), one directional light of irradiance 1.
"""
import argparse
import json
import math
import os
import re

import numpy as np

import compare

HERE = os.path.dirname(os.path.abspath(__file__))
TOOLS = os.environ.get("CTFIT_TOOLS_DIR", os.path.join(HERE, "../../../.tools"))


def factors_gltf(text):
    """render_gltf.mjs's minimal glTF for --material's key=value list (the same rules)."""
    m = {k: [float(x) for x in v.split(",")] for k, v in (kv.split("=") for kv in text.split())}
    one = lambda k, d: m[k][0] if k in m else d
    material = {"pbrMetallicRoughness": {"baseColorFactor": m.get("base", [1, 1, 1]) + [1],
                                         "metallicFactor": one("metallic", 1),
                                         "roughnessFactor": one("roughness", 1)},
                "extensions": {}}
    if "ior" in m:
        material["extensions"]["KHR_materials_ior"] = {"ior": m["ior"][0]}
    if "specular" in m or "specularColor" in m:
        material["extensions"]["KHR_materials_specular"] = {
            "specularFactor": one("specular", 1), "specularColorFactor": m.get("specularColor", [1, 1, 1])}
    return {"asset": {"version": "2.0"}, "extensionsUsed": list(material["extensions"]),
            "materials": [material]}


def gltf_material(path):
    """The glTF material's factors as GLTFLoader passes them to three (defaults included)."""
    with open(path) as f:
        m = json.load(f)["materials"][0]
    pbr, ext = m.get("pbrMetallicRoughness", {}), m.get("extensions", {})
    spec = ext.get("KHR_materials_specular", {})
    return dict(base=np.array(pbr.get("baseColorFactor", [1, 1, 1, 1])[:3], float),
                metallic=pbr.get("metallicFactor", 1.0), roughness=pbr.get("roughnessFactor", 1.0),
                ior=ext.get("KHR_materials_ior", {}).get("ior", 1.5),
                specular=spec.get("specularFactor", 1.0),
                specular_color=np.array(spec.get("specularColorFactor", [1, 1, 1]), float),
                physical=bool(ext))  # any extension: GLTFLoader makes a MeshPhysicalMaterial


DFG_LUT_JS = os.path.join(TOOLS, "node_modules/three/src/renderers/shaders/DFGLUTData.js")


def dfg_lut():
    """three's 16x16 RG half-float DFG table (src/renderers/shaders/DFGLUTData.js)."""
    with open(DFG_LUT_JS) as f:
        text = f.read()
    body = text[text.index("new Uint16Array( [") : text.index("] );")]
    words = np.array([int(h, 16) for h in re.findall(r"0x([0-9a-fA-F]{4})", body)], np.uint16)
    return words.view(np.float16).astype(np.float64).reshape(16, 16, 2)  # [row = n.v][col = roughness]


def bilinear(lut, u, v):
    """texture2D with LinearFilter and ClampToEdge: texel centres at (i + 0.5) / 16."""
    n = lut.shape[0]
    x = np.clip(u * n - 0.5, 0, n - 1)
    y = np.clip(v * n - 0.5, 0, n - 1)
    x0, y0 = np.minimum(np.floor(x).astype(int), n - 2), np.minimum(np.floor(y).astype(int), n - 2)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    return ((lut[y0, x0] * (1 - fx) + lut[y0, x0 + 1] * fx) * (1 - fy)
            + (lut[y0 + 1, x0] * (1 - fx) + lut[y0 + 1, x0 + 1] * fx) * fy)


def normals(h, w, cx, cy, r):
    """ctfit's normal at each pixel centre (docs/conventions.md), nz = 0 outside."""
    rows, cols = np.mgrid[0:h, 0:w].astype(np.float64)
    nx, ny = (cols + 0.5 - cx) / r, -(rows + 0.5 - cy) / r
    nz = np.sqrt(np.clip(1 - nx * nx - ny * ny, 0, None))
    return np.stack([nx, ny, nz], -1)


def geometry_roughness(n):
    """lights_physical_fragment.glsl.js:7-8: max component of max(|dFdx n|, |dFdy n|),
    taken as differences within each 2x2 pixel quad (fine derivatives)."""
    def quad_diff(a, axis):
        d = np.diff(a, axis=axis)
        idx = np.arange(a.shape[axis]) // 2 * 2  # each pixel uses its quad's pair
        idx = np.minimum(idx, a.shape[axis] - 2)
        return np.abs(np.take(d, idx, axis=axis))
    return np.maximum(quad_diff(n, 1), quad_diff(n, 0)).max(-1)


def schlick_three(f0, f90, vh):
    """common.glsl.js F_Schlick: Epic's exp2 fit of (1 - vh)^5."""
    x5 = np.exp2((-5.55473 * vh - 6.98316) * vh)[..., None]
    return f0 * (1 - x5) + f90 * x5


def d_ggx(alpha, nh):
    a2 = alpha * alpha
    return a2 / (np.pi * (nh * nh * (a2 - 1) + 1) ** 2)


def v_height_correlated(alpha, nl, nv):
    a2 = alpha * alpha
    return 0.5 / np.maximum(nl * np.sqrt(a2 + (1 - a2) * nv * nv) + nv * np.sqrt(a2 + (1 - a2) * nl * nl), 1e-6)


def v_separable(alpha, nl, nv):
    a2 = alpha * alpha
    return 1 / ((nl + np.sqrt(a2 + (1 - a2) * nl * nl)) * (nv + np.sqrt(a2 + (1 - a2) * nv * nv)))


def cosines(n, light):
    l = np.asarray(light, float) / np.linalg.norm(light)
    v = np.array([0.0, 0.0, 1.0])
    hv = (l + v) / np.linalg.norm(l + v)
    sat = lambda x: np.clip(x, 0, 1)
    return sat(n @ l), sat(n[..., 2]), sat(n @ hv), sat(np.full(n.shape[:2], v @ hv))


def three_shading(m, n, light, lut):
    """RE_Direct_Physical (lights_physical_pars_fragment.glsl.js:553-623) for one
    directional light of colour 1, no indirect light; outgoingLight's RGB."""
    nl, nv, nh, vh = cosines(n, light)
    rough = np.minimum(max(m["roughness"], 0.045) + geometry_roughness(n), 1.0)
    if m["physical"]:
        s = m["specular"]
        f0 = np.minimum(((m["ior"] - 1) / (m["ior"] + 1)) ** 2 * m["specular_color"], 1) * s
        f90 = s + (1 - s) * m["metallic"]
    else:
        f0, f90 = np.full(3, 0.04), 1.0
    f0_blended = f0 + (m["base"] - f0) * m["metallic"]
    dfg = bilinear(lut, rough, nv)
    compensation = 1 + f0_blended * (1 / (dfg[..., 0] + dfg[..., 1]) - 1)[..., None]
    alpha = np.maximum(rough, 0.045) ** 2
    specular = schlick_three(f0_blended, f90, vh) * (v_height_correlated(alpha, nl, nv) * d_ggx(alpha, nh))[..., None]
    diffuse = m["base"] * (1 - m["metallic"]) / np.pi * (1 - schlick_three(f0, f90, vh))
    return nl[..., None] * (specular * compensation + diffuse)


def appendix_b(m, n, light, visibility):
    """glTF 2.0 Appendix B with KHR_materials_specular's fresnel_mix and max_value."""
    nl, nv, nh, vh = cosines(n, light)
    alpha = m["roughness"] ** 2
    x5 = ((1 - vh) ** 5)[..., None]
    s = m["specular"]
    f0 = np.minimum(((m["ior"] - 1) / (m["ior"] + 1)) ** 2 * m["specular_color"], 1)
    fr = f0 + (1 - f0) * x5
    brdf = (visibility(alpha, nl, nv) * d_ggx(alpha, nh))[..., None]
    dielectric = (1 - s * fr.max(-1, keepdims=True)) * m["base"] / np.pi + s * fr * brdf
    metal = (m["base"] + (1 - m["base"]) * x5) * brdf
    return nl[..., None] * (dielectric * (1 - m["metallic"]) + metal * m["metallic"])


def evaluate(gltf, light, size, circle, k, models=("three", "appendixB")):
    """The models' images (size x size; K x K sub-pixel centres box-averaged), computed
    on the circle's bounding box only (outside it the sphere is absent: 0)."""
    if isinstance(light, str):
        light = [float(x) for x in light.split(",")]
    m, (cx, cy, r) = gltf_material(gltf), circle
    r0, r1 = max(int(cy - r), 0), min(int(math.ceil(cy + r)), size)
    c0, c1 = max(int(cx - r), 0), min(int(math.ceil(cx + r)), size)
    n = normals((r1 - r0) * k, (c1 - c0) * k, (cx - c0) * k, (cy - r0) * k, r * k)
    shade = {"three": lambda: three_shading(m, n, light, dfg_lut()),
             "appendixB": lambda: appendix_b(m, n, light, v_height_correlated),
             "separable": lambda: appendix_b(m, n, light, v_separable)}
    out = {}
    for name in models:
        image = np.zeros((size, size, 3))
        image[r0:r1, c0:c1] = shade[name]().reshape(r1 - r0, k, c1 - c0, k, 3).mean(axis=(1, 3))
        out[name] = image
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("gltf")
    p.add_argument("image")
    p.add_argument("--light", default="0.3,0.4,1")
    p.add_argument("--circle")
    p.add_argument("--supersample", type=int, default=1)
    a = p.parse_args()
    img = compare.read_rgb(a.image)
    h, w = img.shape[:2]
    cx, cy, r = (map(float, a.circle.split(",")) if a.circle else (w / 2, h / 2, 0.4 * min(w, h)))
    light = [float(x) for x in a.light.split(",")]
    if h != w:
        raise SystemExit("three_model.py: square images only")
    models = evaluate(a.gltf, light, w, (cx, cy, r), a.supersample, ("three", "appendixB", "separable"))
    mask = compare.interior_mask(h, w, cx, cy, r)
    bright = mask & (img.max(-1) > 0.1 * img[mask].max())
    for name, model in models.items():
        rel = np.abs(model - img)[bright] / np.maximum(np.abs(img[bright]), 1e-12)
        print(f"{name:10} relRMS {compare.relative_rms(model, img, mask):.3g}  maxrel {rel.max():.3g}")


if __name__ == "__main__":
    main()
