#!/usr/bin/python3
"""Fits ctfit's gltf-pbr model to three.js renders of a glTF dielectric (CTest driver).

    fit_three_render.py CTFIT_BINARY WORK_DIR [--known-light] [--diagnose]

For each material below: render_gltf.mjs (--material, direct glTF factors, light
intensity 1) renders the sphere at 256 x 256 (ctfit render's default circle,
128,128,102.4; 4 x 4 samples per pixel) under two lights well apart, as EXRs; then

    ctfit fit img1.exr img2.exr --light L1 --light L2 --model gltf-pbr --circle 128,128,102.4

--known-light adds --fix light_scale=1 (the renders' light intensity is known: 1).
Passes when the fitted roughness is within 5% of the true one and every channel of
derived.gltf.baseColorFactor within 2% of the true baseColorFactor (relative).
Printed besides: ior and its fit.status, light_scale (the light's intensity: 1),
rmse, and the fitted roughness's offset, to set beside three's derivative
roughness g (r' = r + g; about 1/(K R) = 0.0024 at the disc's centre here,
docs/external-renderers.md) whose mean over the used pixels is printed too.
--diagnose also fits three_model.py's images of the same material (Appendix B;
three's transcription; and that with (1 - v.h)^5 in place of three's exp2 Fresnel
fit), to tell three's departures from ctfit's own error.
Exit 0 pass, 1 a material failed, 77 the harness cannot run here (no Node/Chromium/three).
"""
import json
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare  # noqa: E402
import three_model  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SIZE, K = 256, 4
CIRCLE = (SIZE / 2, SIZE / 2, 0.4 * SIZE)  # ctfit render's (and the harness's) default
LIGHTS = ("0.3,0.4,1", "-0.6,0.1,1")
ROUGHNESS_BAR, BASE_COLOR_BAR = 0.05, 0.02  # relative
NODE = os.environ.get("CTFIT_NODE", "")  # CMake's find_program: a path or "...-NOTFOUND"
NODE = "node" if not NODE or NODE.endswith("NOTFOUND") else NODE

# (name, baseColorFactor, roughness, ior); metallic 0, specular 1, specularColor 1.
MATERIALS = [
    ("base .6,.4,.2 r .5", (0.6, 0.4, 0.2), 0.5, 1.5),
    ("base .2,.5,.7 r .25", (0.2, 0.5, 0.7), 0.25, 1.5),
]


def factors(base, roughness, ior):
    return (f"base={','.join(map(repr, base))} metallic=0 roughness={roughness!r} "
            f"ior={ior!r} specular=1 specularColor=1,1,1")


def fit(ctfit, images, out, extra=()):
    cmd = [ctfit, "fit", "-q", *images, *extra]
    for light in LIGHTS:
        cmd += ["--light", light]
    cmd += ["--model", "gltf-pbr", "--circle", ",".join(map(repr, CIRCLE)), "-o", out]
    start = time.time()
    r = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.time() - start
    if r.returncode != 0:
        sys.stderr.write(r.stdout + r.stderr)
        sys.exit(f"fit_three_render.py: ctfit fit failed ({r.returncode}): {' '.join(cmd)}")
    with open(out) as f:
        return json.load(f), seconds, r.stderr.strip()


def summary(doc):
    p, status = doc["parameters"], doc["fit"]["status"]
    return {
        "roughness": p["roughness"], "ior": p["ior"], "ior_status": status.get("ior"),
        "roughness_status": status.get("roughness"), "light_scale": p["light_scale"],
        "base": doc["derived"]["gltf"]["baseColorFactor"][:3],
        "rmse": doc["fit"].get("rmse"),
    }


def write_exr(path, image):
    import OpenImageIO as oiio
    import numpy as np
    buf = oiio.ImageBuf(oiio.ImageSpec(image.shape[1], image.shape[0], 3, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(), np.ascontiguousarray(image, dtype=np.float32))
    if not buf.write(path):
        sys.exit(f"fit_three_render.py: cannot write {path}: {buf.geterror()}")


def mean_derivative_roughness():
    """three's g (three_model.geometry_roughness on the K x K sub-pixel grid),
    averaged over the sub-samples of the pixels a fit uses."""
    import numpy as np
    cx, cy, r = CIRCLE
    n = three_model.normals(SIZE * K, SIZE * K, cx * K, cy * K, r * K)
    g = three_model.geometry_roughness(n).reshape(SIZE, K, SIZE, K).mean(axis=(1, 3))
    mask = compare.interior_mask(SIZE, SIZE, *CIRCLE)
    return float(g[mask].mean()), float(g[int(cy), int(cx)])


THREE_SCHLICK = three_model.schlick_three


def exact_schlick(f0, f90, vh):
    """Schlick's (1 - v.h)^5, for --diagnose (three uses Epic's exp2 fit of it)."""
    x5 = ((1 - vh) ** 5)[..., None]
    return f0 * (1 - x5) + f90 * x5


def main():
    flags = ("--diagnose", "--known-light")
    args = [a for a in sys.argv[1:] if a not in flags]
    diagnose = "--diagnose" in sys.argv[1:]
    extra = ["--fix", "light_scale=1"] if "--known-light" in sys.argv[1:] else []
    if len(args) != 2:
        sys.exit(__doc__)
    ctfit, work = args
    os.makedirs(work, exist_ok=True)
    if not shutil.which(NODE):
        print(f"fit_three_render.py: SKIP: {NODE} not found (Node.js: scripts/setup)")
        sys.exit(77)
    if not os.path.exists(three_model.DFG_LUT_JS):
        print(f"fit_three_render.py: SKIP: three not installed ({three_model.DFG_LUT_JS}: scripts/setup)")
        sys.exit(77)
    start = time.time()
    jobs = []
    for i, (name, base, rough, ior) in enumerate(MATERIALS):
        for j, light in enumerate(LIGHTS):
            out = os.path.join(work, f"m{i}_l{j}.exr")
            jobs.append(f"--material {factors(base, rough, ior)} --light {light} --size {SIZE} "
                        f"--supersample {K} --intensity 1 -o {out}")
    r = subprocess.run([NODE, os.path.join(HERE, "render_gltf.mjs"), "--batch", "-"],
                       input="\n".join(jobs) + "\n", capture_output=True, text=True)
    if r.returncode == 77:  # the harness says why it skips
        print(r.stderr.strip())
        sys.exit(77)
    if r.returncode != 0:
        sys.exit(f"{r.stderr}fit_three_render.py: the harness failed ({r.returncode})")
    print(r.stderr.strip())  # the harness's line per image
    g_mean, g_centre = mean_derivative_roughness()
    print(f"three's derivative roughness g (K = {K}, R = {CIRCLE[2]} px): centre {g_centre:.5f}, "
          f"mean over the fitted pixels {g_mean:.5f}")

    failed = []
    for i, (name, base, rough, ior) in enumerate(MATERIALS):
        images = [os.path.join(work, f"m{i}_l{j}.exr") for j in range(len(LIGHTS))]
        doc, seconds, log = fit(ctfit, images, os.path.join(work, f"m{i}.fit.json"), extra)
        s = summary(doc)
        rough_err = s["roughness"] / rough - 1
        base_err = [b / t - 1 for b, t in zip(s["base"], base)]
        ok = abs(rough_err) <= ROUGHNESS_BAR and all(abs(e) <= BASE_COLOR_BAR for e in base_err)
        failed += [] if ok else [name]
        print(f"{name}{' (--fix light_scale=1)' if extra else ''}: {'ok' if ok else 'FAIL'} (bars: roughness {ROUGHNESS_BAR:.0%}, "
              f"baseColorFactor {BASE_COLOR_BAR:.0%} per channel)")
        print(f"  roughness {s['roughness']:.5f} (true {rough}, {rough_err:+.2%}; offset "
              f"{s['roughness'] - rough:+.5f}, three's g {g_mean:.5f}) [{s['roughness_status']}]")
        print(f"  baseColorFactor {', '.join(f'{b:.5f}' for b in s['base'])} (true "
              f"{', '.join(map(str, base))}; {', '.join(f'{e:+.2%}' for e in base_err)})")
        print(f"  ior {s['ior']:.5g} [{s['ior_status']}] (true {ior}), light_scale {s['light_scale']:.5g} "
              f"(light intensity 1), rmse {s['rmse']:.4g}, fit {seconds:.1f} s")
        if log:
            print("  ctfit: " + log.replace("\n", "\n  ctfit: "))
        if diagnose:
            gltf = os.path.join(work, f"m{i}.gltf")
            with open(gltf, "w") as f:
                json.dump(three_model.factors_gltf(factors(base, rough, ior)), f)
            for model in ("appendixB", "three", "three, (1 - v.h)^5"):
                paths = []
                for j, light in enumerate(LIGHTS):
                    name_ = model.split(",")[0]
                    if model != name_:  # three's shader with the exact Schlick power
                        three_model.schlick_three = exact_schlick
                    image = three_model.evaluate(gltf, light, SIZE, CIRCLE, K, models=(name_,))[name_]
                    three_model.schlick_three = THREE_SCHLICK
                    paths.append(os.path.join(work, f"m{i}_l{j}.{model.split(',')[0]}{'_x5' if ',' in model else ''}.exr"))
                    write_exr(paths[-1], image)
                    mask = compare.interior_mask(SIZE, SIZE, *CIRCLE)
                    print(f"  {model} image vs three.js, light {light}: relative RMS "
                          f"{compare.relative_rms(compare.read_rgb(images[j]), image, mask):.3g}")
                d = summary(fit(ctfit, paths, os.path.join(work, f"m{i}.{model.split(',')[0]}{'_x5' if ',' in model else ''}.fit.json"))[0])
                print(f"  fit of {model} images: roughness {d['roughness']:.5f} ({d['roughness'] / rough - 1:+.2%}), "
                      f"base {', '.join(f'{b / t - 1:+.2%}' for b, t in zip(d['base'], base))}, "
                      f"ior {d['ior']:.5g} [{d['ior_status']}], light_scale {d['light_scale']:.5g}, "
                      f"rmse {d['rmse']:.3g}")
    print(f"wall time {time.time() - start:.1f} s")
    if failed:
        sys.exit(f"fit_three_render.py: outside the bar: {', '.join(failed)}")


if __name__ == "__main__":
    main()
