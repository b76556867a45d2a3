#!/usr/bin/python3
"""ctfit's performance table (issue 5): end-to-end `ctfit fit` runs, each in
its own process, with wall seconds and peak RSS from /usr/bin/time, the fit's
own numbers from its JSON, the SciPy peer on the same 512^2 image, and the
lower bound of one model-and-Jacobian pass over the used pixels (fit_bench).

Usage: bench/run_bench.py [--build build] [--quick]
Prints one table; writes scratch files to BUILD/bench_data. Not a test:
nothing here asserts a time."""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PEERS = os.path.join(ROOT, "..", "shared", "peers")
DILIGENT = os.path.join(ROOT, "..", "shared", "data", "diligent_ball")


def timed(cmd):
    """Runs cmd under /usr/bin/time; returns (wall s, peak RSS MB, stdout)."""
    t0 = time.monotonic()
    out = subprocess.run(["/usr/bin/time", "-f", "RSS_KB %M"] + cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if out.returncode != 0:
        sys.exit(f"run_bench: {' '.join(cmd)} failed:\n{out.stderr}")
    rss = int(re.search(r"RSS_KB (\d+)", out.stderr).group(1)) / 1024.0
    return wall, rss, out.stdout


def fit_row(case, size, ctfit, args, json_path, peer=None):
    wall, rss, _ = timed([ctfit, "fit"] + args + ["-q", "-o", json_path])
    j = json.load(open(json_path))
    f = j["fit"]
    samples = f["aggregation"]["samples"]
    iters = max(1, f["iterations"])
    row = {"case": case, "size": size, "pixels": f["pixels"], "samples": samples, "iters": f["iterations"],
           "wall_s": wall, "fit_s": f["seconds"], "solve_s": f["timing"]["solve"],
           "ns_px_it": 1e9 * f["timing"]["solve"] / (samples * iters), "rss_mb": rss, "rmse": f["rmse"],
           "params": j["parameters"]}
    if peer:
        row.update(peer)
    return row


def pass_ms(build, size):
    out = subprocess.run([os.path.join(build, "bench", "fit_bench"), "--sizes", str(size), "--threads", "1"],
                         capture_output=True, text=True, check=True).stdout.splitlines()
    return float(out[-1].split()[5])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--quick", action="store_true", help="skip 4096^2, the 24 MP photo and the full-resolution run")
    a = ap.parse_args()
    ctfit = os.path.join(a.build, "bin", "ctfit")
    data = os.path.join(a.build, "bench_data")
    os.makedirs(data, exist_ok=True)
    rows = []

    # 1. The SciPy peer's own 512^2 render, fitted by both.
    peer_img = os.path.join(data, "peer512.exr")
    light = "-0.4,0.5,1"
    if not os.path.exists(peer_img):
        subprocess.run(["/usr/bin/python3", os.path.join(PEERS, "render_sphere.py"), "--size", "512", "--m", "0.2",
                        "--eta", "1.6", "--ks", "0.4", "--kd", "0.5,0.3,0.2", "--ambient", "0.02",
                        f"--light={light}", "--noise", "0.004", peer_img], check=True, capture_output=True)
    peer_json = os.path.join(data, "peer512_scipy.json")
    peer_wall, peer_rss, _ = timed(["/usr/bin/python3", os.path.join(PEERS, "scipy_ct_fit.py"), peer_img,
                                    "--circle", "256,256,204.8", f"--light={light}", "-o", peer_json])
    peer_rmse = json.load(open(peer_json))["rmse"]
    row = fit_row("peer 512 (vs SciPy)", "512^2", ctfit,
                  [peer_img, "--circle", "256,256,204.8", f"--light={light}"], os.path.join(data, "peer512.json"))
    row.update({"peer_s": peer_wall, "ratio": peer_wall / row["wall_s"], "peer_rmse": peer_rmse})
    row["pass_ms"] = pass_ms(a.build, 512)
    rows.append(row)

    # 2. Scaling: renders of growing size, circle given (fit only).
    sizes = [256, 512, 1024, 2048] + ([] if a.quick else [4096])
    for n in sizes:
        img = os.path.join(data, f"scale{n}.exr")
        circle = f"{n / 2 + 0.3},{n / 2 - 0.2},{0.4 * n}"
        if not os.path.exists(img):
            subprocess.run([ctfit, "render", "-o", img, "--m", "0.2", "--eta", "1.6", "--ks", "0.4", "--kd",
                            "0.5,0.3,0.2", "--ambient", "0.02", f"--light={light}", "--size", str(n), "--circle",
                            circle, "--noise", "0.004", "--supersample", "1"], check=True, capture_output=True)
        row = fit_row("scaling", f"{n}^2", ctfit, [img, "--circle", circle, f"--light={light}"],
                      os.path.join(data, f"scale{n}.json"))
        row["pass_ms"] = pass_ms(a.build, n) if n <= 2048 else None
        rows.append(row)
    if not a.quick:
        n = 4096
        img = os.path.join(data, f"scale{n}.exr")
        circle = f"{n / 2 + 0.3},{n / 2 - 0.2},{0.4 * n}"
        rows.append(fit_row("4096^2 full resolution", f"{n}^2", ctfit,
                            [img, "--circle", circle, f"--light={light}", "--full-resolution"],
                            os.path.join(data, "scale4096_full.json")))

    # 3. A 24 MP 8-bit photo-like render: read, detect and fit end to end.
    if not a.quick:
        img = os.path.join(data, "photo24mp.jpg")
        if not os.path.exists(img):
            subprocess.run([ctfit, "render", "-o", img, "--m", "0.2", "--eta", "1.5", "--ks", "0.3", "--kd",
                            "0.5,0.35,0.25", "--ambient", "0.01", f"--light={light}", "--size", "6000x4000",
                            "--circle", "3100.4,1950.7,1500.2", "--backdrop", "gradient", "--noise", "0.004",
                            "--supersample", "1"], check=True, capture_output=True)
        rows.append(fit_row("24 MP jpg, detect + fit", "6000x4000", ctfit, [img, f"--light={light}"],
                            os.path.join(data, "photo24mp.json")))

    # 4. DiLiGenT: the joint fit of 6, 12 and 24 images (eta held: see
    # docs), and all 24 with eta free.
    if os.path.exists(os.path.join(DILIGENT, "filenames.txt")):
        names = open(os.path.join(DILIGENT, "filenames.txt")).read().split()
        lights = open(os.path.join(DILIGENT, "light_directions.txt")).read().splitlines()
        intens = open(os.path.join(DILIGENT, "light_intensities.txt")).read().splitlines()
        for count in (6, 12, 24):
            d = os.path.join(data, f"diligent{count}")
            shutil.rmtree(d, ignore_errors=True)
            os.makedirs(d)
            for name in names[:count]:
                os.symlink(os.path.join(DILIGENT, name), os.path.join(d, name))
            os.symlink(os.path.join(DILIGENT, "mask.png"), os.path.join(d, "mask.png"))
            open(os.path.join(d, "filenames.txt"), "w").write("\n".join(names[:count]) + "\n")
            open(os.path.join(d, "light_directions.txt"), "w").write("\n".join(lights[:count]) + "\n")
            open(os.path.join(d, "light_intensities.txt"), "w").write("\n".join(intens[:count]) + "\n")
            rows.append(fit_row(f"DiLiGenT {count} images, eta held", "612x512", ctfit,
                                ["--dataset", d, "--fix", "eta=1.5"], os.path.join(data, f"diligent{count}.json")))
        rows.append(fit_row("DiLiGenT 24 images, eta free", "612x512", ctfit, ["--dataset", DILIGENT],
                            os.path.join(data, "diligent24_free.json")))
    else:
        print(f"(DiLiGenT rows skipped: {DILIGENT} is absent)")

    head = (f"{'case':32} {'image':>10} {'pixels':>9} {'samples':>9} {'iters':>5} {'wall_s':>7} {'fit_s':>6} "
            f"{'ns/px/it':>9} {'pass_ms':>8} {'it*pass_s':>9} {'rss_MB':>7} {'peer_s':>7} {'ratio':>6}")
    print(head)
    print("-" * len(head))
    for r in rows:
        p = r.get("pass_ms")
        pass_text = f"{p:.1f}" if p else "-"
        bound_text = f"{max(1, r['iters']) * p / 1000:.3f}" if p else "-"
        peer_text = f"{r['peer_s']:.2f}" if "peer_s" in r else "-"
        ratio_text = f"{r['ratio']:.1f}x" if "ratio" in r else "-"
        print(f"{r['case']:32} {r['size']:>10} {r['pixels']:>9} {r['samples']:>9} {r['iters']:>5} "
              f"{r['wall_s']:>7.2f} {r['fit_s']:>6.2f} {r['ns_px_it']:>9.0f} {pass_text:>8} {bound_text:>9} "
              f"{r['rss_mb']:>7.0f} {peer_text:>7} {ratio_text:>6}")
    peer = rows[0]
    print(f"\npeer 512: ctfit rmse {peer['rmse']:.7f}, SciPy rmse {peer['peer_rmse']:.7f}")
    # The process-start floor: best of five, for ctfit and for a program that
    # only links OpenImageIO (bench/startup_floor.cc).
    def best_of(cmd, n=5):
        return min(timed(cmd)[0] for _ in range(n))
    start_ctfit = best_of([ctfit, "--version"])
    start_oiio = best_of([os.path.join(a.build, "bench", "startup_floor")])
    print(f"process start (best of 5): ctfit --version {start_ctfit:.3f} s; a program linking only OpenImageIO "
          f"{start_oiio:.3f} s; 30x the peer would need {peer['peer_s'] / 30:.3f} s end to end. "
          f"Fit alone: {peer['fit_s']:.3f} s, {peer['peer_s'] / peer['fit_s']:.1f}x the peer's wall time.")
    full = [r for r in rows if r["case"] == "4096^2 full resolution"]
    agg = [r for r in rows if r["case"] == "scaling" and r["size"] == "4096^2"]
    if full and agg:
        print("4096^2 aggregated vs full resolution, parameters:")
        for k in ("m", "eta", "ks"):
            print(f"  {k}: {agg[0]['params'][k]:.6f} vs {full[0]['params'][k]:.6f}")
        print(f"  kd: {agg[0]['params']['kd']} vs {full[0]['params']['kd']}")
    print("wall_s: the whole process (read, detect when no circle, fit, JSON); fit_s: the fit itself; "
          "ns/px/it: solve seconds per sample per iteration; pass: one residual+Jacobian evaluation over "
          "the used pixels on one thread (fit_bench); ratio: SciPy peer wall / ctfit wall.")


if __name__ == "__main__":
    main()
