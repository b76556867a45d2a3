#!/usr/bin/python3
"""Throughput of many captures: `ctfit batch` (one process, -j JOBS) against the SciPy
peer fitting the same images in one Python process, on N peer renders at SIZE^2
(../shared/peers/render_sphere.py: 8-bit sRGB with noise, each its own material and
light). Prints images/second of both and their ratio, each parameter's error against
the renders' truth, ctfit's fit phase by stage (its JSON's fit.timing, summed), and
the batch's peak RSS (at N, and at 10 N with --rss-480: the same images ten times).

Usage: bench/batch_bench.py [--build build] [--count 48] [--peer-count 48] [--rss-480]
Writes scratch files to BUILD/bench_batch. Not a test: nothing here asserts a time."""
import argparse
import contextlib
import io
import json
import os
import re
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PEERS = os.path.join(ROOT, "..", "shared", "peers")
STAGES = ["select", "scan", "polish", "footprints", "eta", "solve", "covariance", "diagnose"]


def materials(count, seed=7):
    """Seeded materials and lights, from matte to glossy, lit within 50 deg of the view."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        theta, phi = np.radians(rng.uniform(5, 50)), rng.uniform(0, 2 * np.pi)
        light = [np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)]
        out.append({"name": f"s{k:03d}", "m": rng.uniform(0.15, 0.5), "eta": rng.uniform(1.3, 2.2),
                    "ks": rng.uniform(0.2, 0.8), "kd": list(rng.uniform(0.1, 0.6, 3)),
                    "ambient": [0.01, 0.01, 0.01], "light": light, "seed": k + 1})
    return out


def render(scene, size, folder):
    path = os.path.join(folder, scene["name"] + ".png")
    if not os.path.exists(path):
        fmt = lambda v: ",".join(f"{x:.6f}" for x in v)
        subprocess.run([sys.executable, os.path.join(PEERS, "render_sphere.py"), path, "--size", str(size),
                        "--m", str(scene["m"]), "--eta", str(scene["eta"]), "--ks", str(scene["ks"]),
                        "--kd=" + fmt(scene["kd"]), "--ambient=" + fmt(scene["ambient"]),
                        "--light=" + fmt(scene["light"]), "--noise", "0.005", "--srgb8",
                        "--seed", str(scene["seed"])], check=True, capture_output=True)
    return path


def run_batch(ctfit, manifest, out, jobs):
    subprocess.run(["rm", "-rf", out], check=True)
    t0 = time.monotonic()
    run = subprocess.run(["/usr/bin/time", "-f", "RSS_KB %M", ctfit, "batch", "-q", manifest, "-o", out,
                          "-j", str(jobs)], capture_output=True, text=True)
    wall = time.monotonic() - t0
    if run.returncode != 0:
        sys.exit(f"batch_bench: ctfit batch failed:\n{run.stderr}")
    return wall, int(re.search(r"RSS_KB (\d+)", run.stderr).group(1)) / 1024.0


def peer_fits(scenes, images, circle):
    """The peer's own main() on each image, in this one process."""
    sys.path.insert(0, PEERS)
    import scipy_ct_fit

    results = []
    t0 = time.monotonic()
    for scene, image in zip(scenes, images):
        sys.argv = ["scipy_ct_fit.py", image, "--circle", circle, "--srgb",
                    "--light=" + ",".join(repr(x) for x in scene["light"])]
        text = io.StringIO()
        with contextlib.redirect_stdout(text):
            scipy_ct_fit.main()
        results.append(json.loads(text.getvalue()))
    return time.monotonic() - t0, results


def fresnel(c, eta):
    """The exact unpolarised Fresnel term of the spec (docs/conventions.md)."""
    g = np.sqrt(eta * eta + c * c - 1)
    a = (g - c) / (g + c)
    b = (c * (g + c) - 1) / (c * (g - c) + 1)
    return 0.5 * a * a * (1 + b * b)


def errors(scenes, fits, cosines):
    """Relative error per parameter (kd: mean over channels), one row per image; "ksF" is
    ks F(c, eta) at the cosine c of the highlight's peak that ctfit's JSON states for the
    specular reflectance (determined.specular_reflectance), which the pixels fix even where
    eta and ks trade along their valley."""
    rows = []
    for s, p, c in zip(scenes, fits, cosines):
        ksf = p["ks"] * fresnel(c, p["eta"]) / (s["ks"] * fresnel(c, s["eta"]))
        rows.append({"m": abs(p["m"] / s["m"] - 1), "eta": abs(p["eta"] / s["eta"] - 1),
                     "ks": abs(p["ks"] / s["ks"] - 1), "ksF": abs(ksf - 1),
                     "kd": float(np.mean(np.abs(np.array(p["kd"]) / np.array(s["kd"]) - 1)))})
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--count", type=int, default=48)
    ap.add_argument("--peer-count", type=int, default=None, help="images the peer fits (default: all)")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--rss-480", action="store_true", help="also the batch's peak RSS at 10x count")
    ap.add_argument("--reuse-peer", action="store_true",
                    help="take the peer's fits and time from BUILD/bench_batch/peer.json of an earlier run")
    a = ap.parse_args()
    ctfit = os.path.join(a.build, "bin", "ctfit")
    folder = os.path.join(a.build, "bench_batch")
    os.makedirs(folder, exist_ok=True)
    scenes = materials(a.count)
    images = [render(s, a.size, folder) for s in scenes]
    r = 0.4 * a.size
    circle = f"{a.size / 2},{a.size / 2},{r}"
    manifest = os.path.join(folder, "manifest.jsonl")
    free_manifest = os.path.join(folder, "manifest_free_eta.jsonl")
    for path, extra in ((manifest, {}), (free_manifest, {"free_eta": True})):
        with open(path, "w") as f:
            for s, image in zip(scenes, images):
                f.write(json.dumps({"images": [image], "lights": s["light"], "circle": circle,
                                    "output": s["name"], **extra}) + "\n")
    out = os.path.join(folder, "out")
    wall, rss = run_batch(ctfit, manifest, out, a.jobs)
    docs = [json.load(open(os.path.join(out, s["name"] + ".json"))) for s in scenes]
    ours = [d["parameters"] for d in docs]
    free_wall, _ = run_batch(ctfit, free_manifest, os.path.join(folder, "out_free_eta"), a.jobs)
    free_docs = [json.load(open(os.path.join(folder, "out_free_eta", s["name"] + ".json")))
                 for s in scenes]
    free = [d["parameters"] for d in free_docs]
    cosines = [d["determined"]["specular_reflectance"]["fresnel_cosine"] for d in free_docs]
    peer_n = a.peer_count or a.count
    cache = os.path.join(folder, "peer.json")
    if a.reuse_peer and os.path.exists(cache):
        peer_wall, peer = json.load(open(cache))
        peer_n = len(peer)
    else:
        peer_wall, peer = peer_fits(scenes[:peer_n], images[:peer_n], circle)
        json.dump([peer_wall, peer], open(cache, "w"))

    ctfit_rate, peer_rate = a.count / wall, peer_n / peer_wall
    print(f"batch of {a.count} peer renders at {a.size}^2 (8-bit sRGB, noise 0.005), ctfit batch -j {a.jobs}; "
          f"SciPy peer on {peer_n} of them in one process")
    print(f"{'':24s}{'images':>8s}{'wall s':>9s}{'images/s':>10s}{'peak RSS MB':>13s}")
    print(f"{'ctfit batch':24s}{a.count:8d}{wall:9.1f}{ctfit_rate:10.2f}{rss:13.0f}")
    print(f"{'ctfit batch, free_eta':24s}{a.count:8d}{free_wall:9.1f}{a.count / free_wall:10.2f}{'':>13s}")
    print(f"{'scipy peer':24s}{peer_n:8d}{peer_wall:9.1f}{peer_rate:10.3f}{'':>13s}")
    print(f"throughput ratio ctfit / peer: {ctfit_rate / peer_rate:.1f}x")
    ours_err, peer_err = errors(scenes, ours, cosines), errors(scenes[:peer_n], peer, cosines)
    free_err = errors(scenes, free, cosines)
    print(f"\nrelative error against the truth (median / max over images; ctfit's eta where held at its prior is "
          f"the prior's error)")
    print(f"{'parameter':12s}{'ctfit median':>14s}{'ctfit max':>12s}{'free_eta med':>14s}{'free_eta max':>14s}"
          f"{'peer median':>13s}{'peer max':>11s}{'free_eta <= peer':>18s}")
    for k in ["m", "eta", "ks", "ksF", "kd"]:
        o = np.array([e[k] for e in ours_err])
        fr = np.array([e[k] for e in free_err])
        p = np.array([e[k] for e in peer_err])
        # Within the peer's accuracy: no worse than the peer's error plus 0.1 %.
        within = sum(fr[i] <= p[i] + 1e-3 for i in range(peer_n))
        print(f"{k:12s}{np.median(o):14.4f}{o.max():12.4f}{np.median(fr):14.4f}{fr.max():14.4f}"
              f"{np.median(p):13.4f}{p.max():11.4f}{within:>13d}/{peer_n}")
    held = sum(1 for d in docs if d["fit"]["status"].get("eta") == "prior")
    print(f"eta held at its prior (undetermined by the pixels): {held} of {a.count}")
    print(f"\nctfit fit phase by stage, summed over {a.count} captures (fit.timing, wall s on one thread each)")
    totals = {k: sum(d["fit"]["timing"].get(k, 0.0) for d in docs) for k in STAGES}
    fit_s = sum(d["fit"]["seconds"] for d in docs)
    for k in STAGES:
        print(f"  {k:12s}{totals[k]:8.2f} s  {100 * totals[k] / fit_s:5.1f} %")
    print(f"  {'fit total':12s}{fit_s:8.2f} s  (batch wall x jobs = {wall * a.jobs:.2f} s: the rest is decoding, "
          f"JSON, exports)")
    if a.rss_480:
        big = os.path.join(folder, "manifest10.jsonl")
        with open(big, "w") as f:
            for rep in range(10):
                for s, image in zip(scenes, images):
                    f.write(json.dumps({"images": [image], "lights": s["light"], "circle": circle,
                                        "output": f"{s['name']}_{rep}"}) + "\n")
        wall10, rss10 = run_batch(ctfit, big, os.path.join(folder, "out10"), a.jobs)
        print(f"\npeak RSS: {rss:.0f} MB at {a.count} captures, {rss10:.0f} MB at {10 * a.count} "
              f"({10 * a.count / wall10:.2f} images/s)")


if __name__ == "__main__":
    main()
