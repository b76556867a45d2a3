#!/usr/bin/python3
"""Renders materials with ctfit and with three.js and compares them (CTest driver).

    run_cases.py CTFIT_BINARY WORK_DIR scene|exports

scene:   ctfit's Lambert-only sphere against three.js given baseColor = pi kd,
         metallic 0, specularFactor 0 directly (no exporter involved): proves the
         harness's geometry, light and units. Passes at relative RMS <= 2e-3.
         Then materials given directly (dielectric, metal, tinted specular) against
         three_model.py's transcription of three's shader (docs/external-renderers.md):
         passes at relative RMS <= 2e-3; the Appendix B column is for information.
exports: ctfit render (reference) -> ctfit export --to gltf -> three.js render
         of the exported material. Passes at relative RMS <= stated mismatch
         (materials[0].extras.ctfit.mismatch) + 0.02.
Relative RMS = sqrt(sum |t - c|^2 / sum |c|^2) over RGB of the sphere's interior
pixels (compare.py). Both renders average 4 x 4 samples per pixel. Exit 0 all
pass, 1 a case failed, 77 the harness cannot run here (no Chromium/three).
"""
import json
import math
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare  # noqa: E402
import three_model  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, "../../.."))
SIZE, LIGHT = 256, "0.3,0.4,1"
CIRCLE = (SIZE / 2, SIZE / 2, 0.4 * SIZE)  # ctfit render's default circle
KD = (0.5, 0.3, 0.2)
NODE = os.environ.get("CTFIT_NODE", "")  # CMake's find_program: a path or "...-NOTFOUND"
NODE = "node" if not NODE or NODE.endswith("NOTFOUND") else NODE

# three_model.py's check: glTF factors given directly (render_gltf.mjs --material).
FORMULA_CASES = [
    ("dielectric r .4", "base=0.8,0.5,0.3 metallic=0 roughness=0.4 ior=1.5 specular=1"),
    ("dielectric r .15 ior 1.8", "base=0.3,0.3,0.3 metallic=0 roughness=0.15 ior=1.8 specular=1"),
    ("metal r .3", "base=0.9,0.6,0.3 metallic=1 roughness=0.3"),
    ("tinted specular r .25", "base=0.5,0.5,0.5 metallic=0 roughness=0.25 ior=1.5 specular=0.7 specularColor=2,1,0.5"),
]
# (name, ctfit render's material options or a material JSON)
EXPORT_CASES = [
    ("diffuse kd .5,.3,.2", ["--m", "0.25", "--eta", "1.5", "--ks", "0", "--kd", "0.5,0.3,0.2"]),
    ("m .25 eta 1.5 ks .4 kd .5,.3,.2", ["--m", "0.25", "--eta", "1.5", "--ks", "0.4", "--kd", "0.5,0.3,0.2"]),
    ("m .1 eta 1.5 ks .4 kd .5,.3,.2", ["--m", "0.1", "--eta", "1.5", "--ks", "0.4", "--kd", "0.5,0.3,0.2"]),
    ("m .4 eta 1.5 ks .3 kd .2", ["--m", "0.4", "--eta", "1.5", "--ks", "0.3", "--kd", "0.2,0.2,0.2"]),
    ("data/example_material.json", os.path.join(SOURCE, "data/example_material.json")),
    # A material of ctfit's gltf-pbr model: its export is the material itself
    # (stated mismatch 0); what remains is three's own approximations.
    ("gltf-pbr r .4 (exact export)",
     os.path.join(SOURCE, "tests/external/threejs/gltf_pbr_material.json")),
]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stdout + r.stderr)
        sys.exit(f"run_cases.py: failed ({r.returncode}): {' '.join(cmd)}")
    return r


def render_reference(ctfit, out, material):
    if isinstance(material, str):
        # The glTF carries no ambient term (a capture's, not the material's), and the
        # three.js scene has no ambient light: render the reference without it.
        with open(material) as f:
            m = json.load(f)
        m["parameters"]["ambient"] = [0.0, 0.0, 0.0]
        material = out + ".material.json"
        with open(material, "w") as f:
            json.dump(m, f)
        material = ["--material", material]
    run([ctfit, "render", "-q", "-o", out, "--light", LIGHT, "--size", str(SIZE), *material])


def main():
    if len(sys.argv) != 4 or sys.argv[3] not in ("scene", "exports"):
        sys.exit(__doc__)
    ctfit, work, mode = sys.argv[1:]
    os.makedirs(work, exist_ok=True)
    if not shutil.which(NODE):
        print(f"run_cases.py: SKIP: {NODE} not found (Node.js: scripts/setup)")
        sys.exit(77)
    if not os.path.exists(three_model.DFG_LUT_JS):
        print(f"run_cases.py: SKIP: three not installed ({three_model.DFG_LUT_JS}: scripts/setup)")
        sys.exit(77)
    start = time.time()
    # The harness starts its browser at once and renders each job line as it comes
    # (--batch -) while ctfit renders and exports the next case.
    # 512 segments: 0.3-1 s a job less than the default 1024 under SwiftShader, and
    # within 3e-4 (relative RMS) of it; .pfm: no OpenImageIO process per image.
    harness = subprocess.Popen([NODE, os.path.join(HERE, "render_gltf.mjs"), "--batch", "-"],
                               stdin=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def job(line):
        try:
            harness.stdin.write(f"{line} --light {LIGHT} --size {SIZE} --segments 512\n")
            harness.stdin.flush()
        except BrokenPipeError:  # it exited (a skip or an error): its code says which
            pass

    # three_model.py's images of a glTF, computed while the harness renders.
    def models(gltf, intensity=1.0):
        return {k: intensity * v for k, v in three_model.evaluate(gltf, LIGHT, SIZE, CIRCLE, 4).items()}

    # (name, reference image or None, three image, models or None, stated mismatch, limit)
    cases = []
    if mode == "scene":
        ref = os.path.join(work, "lambert.exr")
        render_reference(ctfit, ref, ["--m", "0.25", "--eta", "1.5", "--ks", "0", "--kd", ",".join(map(str, KD))])
        base = ",".join(repr(math.pi * k) for k in KD)  # three's BRDF_Lambert is color / pi
        out = os.path.join(work, "lambert.three.pfm")
        job(f"--material base={base} metallic=0 roughness=0.5 specular=0 -o {out}")
        cases.append(("diffuse kd .5,.3,.2 (direct)", ref, out, None, 0.0, 2e-3))
        for i, (name, factors) in enumerate(FORMULA_CASES):
            if harness.poll() is not None:  # it skipped or failed: say so below
                break
            gltf, out = os.path.join(work, f"formula{i}.gltf"), os.path.join(work, f"formula{i}.three.pfm")
            with open(gltf, "w") as f:  # for three_model.py; the harness builds the same one
                json.dump(three_model.factors_gltf(factors), f)
            job(f"--material {factors} -o {out}")
            cases.append((name, None, out, models(gltf), 0.0, 2e-3))
    else:
        for i, (name, material) in enumerate(EXPORT_CASES):
            if harness.poll() is not None:  # it skipped or failed: say so below
                break
            ref = os.path.join(work, f"case{i}.exr")
            gltf = os.path.join(work, f"case{i}.gltf")
            render_reference(ctfit, ref, material)
            run([ctfit, "export", "-q", ref[:-4] + ".truth.json", "--to", "gltf", "-o", gltf])
            with open(gltf) as f:
                extras = json.load(f)["materials"][0]["extras"]["ctfit"]
            # An export divides every reflectance by one scale (to bring them to <= 1):
            # it renders ctfit's picture under a light that much brighter.
            stated, scale = extras["mismatch"], extras.get("scale", 1.0)
            out = os.path.join(work, f"case{i}.three.pfm")
            job(f"--gltf {gltf} --intensity {scale!r} -o {out}")
            cases.append((name, ref, out, models(gltf, scale), stated, stated + 0.02))
    try:
        harness.stdin.close()
    except BrokenPipeError:
        pass
    log = harness.stderr.read()
    if harness.wait() != 0:
        if harness.returncode == 77:  # the harness says why it skips
            print(log.strip())
            sys.exit(77)
        sys.exit(f"{log}run_cases.py: the harness failed ({harness.returncode})")

    # Columns: measured = three.js against ctfit's render (or, without one, against
    # three_model.py's transcription of three); three.py and App.B = the
    # transcription and glTF Appendix B against the three.js image.
    failed = []
    mask = compare.interior_mask(SIZE, SIZE, *CIRCLE)
    print(f"{'material':32} {'stated':>7} {'measured':>9} {'limit':>7} {'three.py':>9} {'App.B':>8}  result")
    for name, ref, out, model_images, stated, limit in cases:
        image = compare.read_rgb(out)
        rel_py = compare.relative_rms(model_images["three"], image, mask) if model_images else float("nan")
        rel_b = compare.relative_rms(model_images["appendixB"], image, mask) if model_images else float("nan")
        rel = compare.relative_rms(image, compare.read_rgb(ref), mask) if ref else rel_py
        ok = rel <= limit
        failed += [] if ok else [name]
        print(f"{name:32} {stated:7.4g} {rel:9.4g} {limit:7.4g} {rel_py:9.3g} {rel_b:8.3g}  {'ok' if ok else 'FAIL'}")
    print(log.strip())  # the harness's line per image (material type, time)
    print(f"wall time {time.time() - start:.1f} s")
    if failed:
        sys.exit(f"run_cases.py: relative RMS above the limit: {', '.join(failed)}")


if __name__ == "__main__":
    main()
