"""The External.Blender.* tests: ctfit's renders against Blender 3.4 Cycles' (run with /usr/bin/python3).

    python3 blender_checks.py lambert|exports|principled --ctfit BIN --source-dir DIR --work DIR

lambert     the harness's scene: a Diffuse BSDF of colour pi kd against ctfit's Lambert render.
exports     `ctfit export --to blender` of several materials, rendered by Blender, against ctfit's
            render of the material: measured relative RMS <= the stated mismatch + 0.02.
principled  Blender's Principled BSDF renders against principled.py's prediction (the port of
            include/ctfit/export/blender_principled.h).
Exit 77 (CTest SKIP) when blender is absent or not 3.x.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

SKIP = 77
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
try:
    import numpy as np
    import compare
    import principled
except ImportError as e:
    print(f"SKIP: {e} (these checks run with Debian's /usr/bin/python3: python3-numpy, python3-openimageio)")
    sys.exit(SKIP)

LIGHT = "0.3,0.4,1"

# (name, ctfit render arguments); the exports test's materials.
EXPORT_MATERIALS = [
    ("diffuse kd .5,.3,.2", ["--m", "0.25", "--eta", "1.5", "--ks", "0", "--kd", "0.5,0.3,0.2"]),
    ("m .25 ks .4 kd .5,.3,.2", ["--m", "0.25", "--eta", "1.5", "--ks", "0.4", "--kd", "0.5,0.3,0.2"]),
    ("m .1 ks .4 kd .5,.3,.2", ["--m", "0.1", "--eta", "1.5", "--ks", "0.4", "--kd", "0.5,0.3,0.2"]),
    ("m .25 ks .4 kd .25", ["--m", "0.25", "--eta", "1.5", "--ks", "0.4", "--kd", "0.25"]),
    # The example's ambient is no part of a BRDF, and no export carries it.
    ("data/example_material.json", ["--material", "{src}/data/example_material.json", "--ambient", "0"]),
]

# Principled inputs the formula check renders (metallic 0 and 1, rough and glossy, tint).
PRINCIPLED_CASES = [
    dict(base_color=(0.5, 0.3, 0.2), metallic=0.0, specular=0.5, specular_tint=0.0, roughness=0.5),
    dict(base_color=(0.5, 0.3, 0.2), metallic=0.0, specular=1.0, specular_tint=0.0, roughness=0.2),
    dict(base_color=(0.2, 0.4, 0.6), metallic=0.0, specular=0.8, specular_tint=1.0, roughness=0.35),
    dict(base_color=(0.9, 0.6, 0.3), metallic=1.0, specular=0.5, specular_tint=0.0, roughness=0.3),
    dict(base_color=(0.5, 0.3, 0.2), metallic=0.0, specular=0.0, specular_tint=0.0, roughness=1.0),
    # Out of the sockets' [0, 1] ranges, as exports write them: Python does not clamp them.
    dict(base_color=(1.5, 0.9, 0.6), metallic=0.0, specular=8.2, specular_tint=0.0, roughness=0.48),
    # A light far from the view (72 degrees): grazing Fresnel, retro-reflection, Smith's G.
    dict(base_color=(0.5, 0.3, 0.2), metallic=0.0, specular=1.0, specular_tint=0.0, roughness=0.6,
         light="-0.8,0.5,0.3"),
    dict(base_color=(0.9, 0.6, 0.3), metallic=1.0, specular=0.5, specular_tint=0.0, roughness=0.4,
         light="-0.8,0.5,0.3"),
]


def run(cmd, log):
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.monotonic() - t0
    log.write("$ " + " ".join(cmd) + f"\n{r.stdout}{r.stderr}[{dt:.2f} s, exit {r.returncode}]\n")
    if r.returncode != 0:
        raise SystemExit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout[-2000:]}{r.stderr[-2000:]}")
    return r.stdout, dt


class Harness:
    def __init__(self, a):
        self.a = a
        os.makedirs(a.work, exist_ok=True)
        self.log = open(os.path.join(a.work, f"{a.check}.log"), "w")
        self.blender_seconds = []  # per Blender process
        self.jobs, self.renders = [], 0

    def ctfit_render(self, out, args, pixel):
        args = [x.format(src=self.a.source_dir) for x in args]
        if pixel == "centre":
            args += ["--supersample", "1"]
        run([self.a.ctfit, "render", "-q", "-o", out, "--light", LIGHT, "--size", str(self.a.size)] + args,
            self.log)

    def queue(self, out, args, pixel):
        """A render for the next flush(). pixel 'area': a 1 px box filter averages the pixel like
        ctfit's 4x4 supersamples (with --samples of noise); 'centre': Cycles' narrowest filter and
        one sample, the value at the pixel's centre (within 0.005 px), as `ctfit render
        --supersample 1` - exact and noise-free."""
        px = (["--samples", "1", "--filter-width", "0.01"] if pixel == "centre" else
              ["--samples", str(self.a.samples), "--filter-width", "1"])
        self.jobs.append(["--out", out, "--size", str(self.a.size), "--light", LIGHT,
                          "--threads", str(self.a.threads)] + px + args)

    def flush(self):
        """Renders the queued jobs in one Blender process (its start-up is most of a render's
        time); returns {out: the BSDF inputs line render_export.py printed}."""
        batch = self.path(f"jobs{len(self.blender_seconds)}.json")
        json.dump(self.jobs, open(batch, "w"))
        cmd = [self.a.blender, "-b", "--factory-startup", "--python-exit-code", "1",
               "--python", os.path.join(HERE, "render_export.py"), "--", "--batch", batch]
        stdout, dt = run(cmd, self.log)
        self.blender_seconds.append(dt)
        self.renders += len(self.jobs)
        self.jobs = []
        lines = [ln[len("render_export: "):] for ln in stdout.splitlines() if ln.startswith("render_export: /")]
        return {ln.split(": ", 1)[0]: ln.split(": ", 1)[1] for ln in lines}

    def path(self, name):
        return os.path.join(self.a.work, name)


def check_lambert(h):
    """Both pixel models: the footprint average (ctfit's 4x4) and pixel centres."""
    kd = np.array([0.5, 0.3, 0.2])
    worst = 0.0
    files = {p: (h.path(f"lambert_ctfit_{p}.exr"), h.path(f"lambert_blender_{p}.exr")) for p in ("area", "centre")}
    for pixel, (ref, out) in files.items():
        h.ctfit_render(ref, ["--m", "0.25", "--eta", "1.5", "--ks", "0", "--kd", "0.5,0.3,0.2"], pixel)
        h.queue(out, ["--diffuse", ",".join(f"{x:.9g}" for x in np.pi * kd)], pixel)
    h.flush()
    for pixel, (ref, out) in files.items():
        interior, inside, ratio = compare.compare(out, ref)
        worst = max(worst, interior)
        print(f"Lambert scene, pixel {pixel}: relative RMS {interior:.2e} (interior pixels), "
              f"{inside:.2e} (with edge pixels), mean ratio Blender/ctfit {np.array2string(ratio, precision=6)}")
    return 0 if worst <= 2e-3 else 1


def stated_mismatch(script):
    m = re.search(r"relative RMS mismatch ([0-9.eE+-]+) of the sphere's pictures", open(script).read())
    if not m:
        raise SystemExit(f"{script}: no 'relative RMS mismatch X of the sphere's pictures' in its header")
    return float(m.group(1))


def export_scale(script):
    """The export's SCALE: its reflectances were divided by it (1 when absent)."""
    m = re.search(r"^SCALE = ([0-9.eE+-]+)", open(script).read(), re.M)
    return float(m.group(1)) if m else 1.0


def normal_incidence_args(truth):
    """BlenderPrincipledNormalIncidenceMatch (blender_principled.h) of a truth JSON's material."""
    q = json.load(open(truth))["parameters"]
    kd = np.broadcast_to(np.asarray(q["kd"], dtype=np.float64), 3)
    ks = float(np.mean(q["ks"]))
    f0 = ((q["eta"] - 1) / (q["eta"] + 1)) ** 2
    return ["--principled", "--base-color", ",".join(f"{x:.9g}" for x in np.pi * kd),
            "--roughness", f"{np.sqrt(q['m']):.9g}", "--specular", f"{4 * np.pi * ks * f0 / 0.08:.9g}"]


def check_exports(h):
    """Asserts the export's measured mismatch; beside it, not asserted, the mismatch of the
    normal-incidence mapping (what an exporter could write instead)."""
    cases = []
    for i, (name, args) in enumerate(EXPORT_MATERIALS):
        ref, script, out = h.path(f"export{i}_ctfit.exr"), h.path(f"export{i}.py"), h.path(f"export{i}_blender.exr")
        ni = h.path(f"export{i}_normal_incidence.exr")
        h.ctfit_render(ref, args, h.a.pixel)
        truth = ref[:-4] + ".truth.json"
        run([h.a.ctfit, "export", "-q", truth, "--to", "blender", "-o", script], h.log)
        h.queue(out, ["--material-script", script], h.a.pixel)
        h.queue(ni, normal_incidence_args(truth), h.a.pixel)
        cases.append((name, ref, script, out, ni))
    inputs = h.flush()
    rows, failed = [], 0
    for name, ref, script, out, ni in cases:
        stated = stated_mismatch(script)
        measured, with_edge, ratio = compare.compare(out, ref, scale=export_scale(script))
        ni_measured = compare.compare(ni, ref)[0]
        ok = measured <= stated + 0.02
        failed += not ok
        rows.append((name, stated, measured, with_edge, ratio, ok, inputs.get(out, ""), ni_measured))
    print(f"{'material':28} {'stated':>7} {'measured':>8} {'w/ edge':>7}  {'mean ratio B/c (RGB)':20}  "
          f"{'verdict':22} normal-incidence mapping")
    for name, stated, measured, with_edge, ratio, ok, _, ni_measured in rows:
        print(f"{name:28} {stated:7.4f} {measured:8.4f} {with_edge:7.4f}  "
              f"{np.array2string(ratio, precision=3):20}  {'ok' if ok else 'FAIL (> stated + 0.02)':22} "
              f"{ni_measured:.4f}")
    for name, *_, inputs, _ in rows:
        print(f"  {name}: {inputs.replace('render_export: ', '')}")
    return 1 if failed else 0


def check_principled(h):
    worst = 0.0
    for i, p in enumerate(PRINCIPLED_CASES):
        h.queue(h.path(f"principled{i}.exr"), ["--principled", "--base-color", ",".join(map(str, p["base_color"])),
                        "--metallic", str(p["metallic"]), "--specular", str(p["specular"]),
                        "--specular-tint", str(p["specular_tint"]), "--roughness", str(p["roughness"]),
                        "--ior", "3.0", f"--light={p.get('light', LIGHT)}"],  # IOR: transmission only
                h.a.pixel)
    h.flush()
    for i, p in enumerate(PRINCIPLED_CASES):
        out = h.path(f"principled{i}.exr")
        light = [float(x) for x in p.get("light", LIGHT).split(",")]
        predicted = principled.render_sphere(p, h.a.size, h.a.size, light, sub=1 if h.a.pixel == "centre" else 8)
        t = compare.read_rgb(out)
        interior, _ = compare.sphere_masks(t.shape, None)
        err = np.sqrt(np.sum((t[interior] - predicted[interior]) ** 2) / np.sum(predicted[interior] ** 2))
        peak = np.max(np.abs(t[interior] - predicted[interior])) / np.max(predicted[interior])
        worst = max(worst, err)
        print(f"Principled {p}: relative RMS {err:.2e}, max |diff|/max {peak:.2e}")
    print(f"worst relative RMS of blender_principled.h against Blender: {worst:.2e}")
    return 0 if worst <= h.a.principled_tolerance else 1


def blender_usable(a):
    exe = shutil.which(a.blender)
    if not exe:
        return f"no '{a.blender}' on PATH (Debian: apt-get install blender)"
    r = subprocess.run([exe, "--version"], capture_output=True, text=True)
    m = re.search(r"Blender (\d+)\.(\d+)", r.stdout)
    if not m:
        return f"'{exe} --version' printed no version"
    if int(m.group(1)) != 3:
        return f"Blender {m.group(1)}.{m.group(2)}: these checks are of Blender 3.x's Principled BSDF v1"
    a.blender = exe
    return None


def main():
    p = argparse.ArgumentParser()
    p.add_argument("check", choices=["lambert", "exports", "principled"])
    p.add_argument("--ctfit", required=True)
    p.add_argument("--source-dir", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--blender", default=os.environ.get("CTFIT_BLENDER", "blender"))
    p.add_argument("--size", type=int, default=128)
    p.add_argument("--samples", type=int, default=16, help="AA samples for --pixel area")
    p.add_argument("--pixel", choices=["centre", "area"], default="centre",
                   help="pixel model for exports and principled (lambert checks both)")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--principled-tolerance", type=float, default=2e-3)
    a = p.parse_args()
    reason = blender_usable(a)
    if reason:
        print(f"SKIP: {reason}")
        return SKIP
    h = Harness(a)
    t0 = time.monotonic()
    rc = {"lambert": check_lambert, "exports": check_exports, "principled": check_principled}[a.check](h)
    print(f"wall {time.monotonic() - t0:.1f} s; {h.renders} renders in {len(h.blender_seconds)} Blender "
          f"process(es), {sum(h.blender_seconds):.1f} s; log {h.log.name}")
    return rc


if __name__ == "__main__":
    sys.exit(main())
