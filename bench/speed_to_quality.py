"""Speed to quality on Test1 at 960x540: wall time until FLIP against a converged Cycles
reference falls to 0.05, ours (path tracer, from our exporter's file) against Cycles (bpy, CPU,
2 threads), measured in one run. Prints the curves and appends them to bench/RESULTS.md.
With --denoised, both renderers denoise (Open Image Denoise, Blender's default settings) and
the level is FLIP 0.03 (issue 29); our denoiser's own time is reported beside each row.

    cargo build --release --features denoise && $(bash scripts/venv.sh) bench/speed_to_quality.py [--ref-spp 256] [--denoised]
"""
import argparse
import datetime
import json
import os
import pathlib
import re
import subprocess
import sys
import time

# The same exported Test1 as run.py's path-tracer case (this script's folder is on sys.path).
from run import exported_test1

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHARED = (ROOT / ".." / "shared").resolve()
BIN = ROOT / "target" / "release" / "raytracer"
WORK = ROOT / "target" / "bench" / "stq"
BLEND = SHARED / "scenes" / "course" / "Test1.blend"
TOOL = SHARED / "tools" / "cycles_reference.py"


def flip(ref, test):
    out = subprocess.run([str(BIN), "compare", str(ref), str(test)], check=True, capture_output=True, text=True).stdout
    return float(re.search(r"FLIP ([0-9.]+)", out).group(1))


def cycles(out, spp, denoise=False):
    p = subprocess.run([sys.executable, str(TOOL), str(BLEND), str(out), "--width", "960", "--samples", str(spp),
                        "--threads", "2"] + (["--denoise"] if denoise else []), check=True, capture_output=True,
                       text=True)
    return float(re.search(r"cycles: .* ([0-9.]+) s", p.stdout).group(1))


def ours(scene, out, spp, denoise=False):
    """Wall time of the whole process, and the denoiser's part of it (s)."""
    stats = out.with_suffix(".json")
    start = time.perf_counter()
    subprocess.run([str(BIN), "render", str(scene), "-o", str(out), "--integrator", "path", "--spp", str(spp),
                    "--resolution", "960x540", "--quiet", "--stats-json", str(stats),
                    "--denoise" if denoise else "--no-denoise"], check=True)
    wall = time.perf_counter() - start
    return wall, (json.loads(stats.read_text()).get("denoise_ms") or 0.0) / 1e3


def first_below(curve, level):
    return next((row[1] for row in curve if row[2] <= level), None)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ref-spp", type=int, default=256)
    ap.add_argument("--denoised", action="store_true")
    a = ap.parse_args()
    if a.denoised:
        return denoised(a.ref_spp)
    WORK.mkdir(parents=True, exist_ok=True)
    scene = exported_test1()
    ref = WORK / "reference.png"
    ref_time = cycles(ref, a.ref_spp)
    curves = {"cycles": [], "ours": []}
    for spp in (1, 2, 4, 8, 16, 32):
        img = WORK / f"cycles-{spp}.png"
        t = cycles(img, spp)
        curves["cycles"].append((spp, t, flip(ref, img)))
    for spp in (1, 2, 4, 8, 16, 32, 64):
        img = WORK / f"ours-{spp}.png"
        t, _ = ours(scene, img, spp)
        curves["ours"].append((spp, t, flip(ref, img)))
    report(f"speed to quality, Test1 960x540; reference: Cycles {a.ref_spp} spp ({ref_time:.1f} s), no denoising",
           curves, "parse, BVH, render, PNG")


def denoised(ref_spp):
    """Both renderers denoised, to FLIP 0.03 against Cycles' converged (not denoised)
    reference; each row of ours also gives the denoiser's own time."""
    WORK.mkdir(parents=True, exist_ok=True)
    scene = exported_test1()
    ref = WORK / "reference.png"
    ref_time = cycles(ref, ref_spp)
    curves = {"cycles denoised": [], "ours denoised": []}
    for spp in (1, 2, 4, 8, 16):
        img = WORK / f"cycles-dn-{spp}.png"
        t = cycles(img, spp, denoise=True)
        curves["cycles denoised"].append((spp, t, flip(ref, img)))
    for spp in (1, 2, 4, 8, 16, 32):
        img = WORK / f"ours-dn-{spp}.png"
        t, dn = ours(scene, img, spp, denoise=True)
        curves["ours denoised"].append((spp, t, flip(ref, img), dn))
    report(f"speed to quality denoised, Test1 960x540; reference: Cycles {ref_spp} spp ({ref_time:.1f} s), "
           "not denoised", curves, "parse, BVH, render, denoise, PNG", level=0.03,
           names=("cycles denoised", "ours denoised"))


def report(what, curves, ours_is, level=0.05, names=("cycles", "ours")):
    """Appends to bench/RESULTS.md (and prints) the curves' table and the time each
    renderer takes to FLIP `level`; `ours_is` says what our time covers. A row's fourth
    value, when it has one, is the denoiser's time."""
    tc, to = first_below(curves[names[0]], level), first_below(curves[names[1]], level)
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    lines = [f"## {stamp} {what} (load {load})", "", "| renderer | spp | wall s | FLIP vs reference | denoiser s |",
             "|---|---|---|---|---|"]
    for name, curve in curves.items():
        lines += [f"| {name} | {row[0]} | {row[1]:.2f} | {row[2]:.4f} | "
                  f"{f'{row[3]:.2f}' if len(row) > 3 else ''} |" for row in curve]
    ratio = f"{to / tc:.2f}" if tc and to else "n/a"
    show = lambda t: "not reached" if t is None else f"{t:.2f} s"  # noqa: E731
    lines += ["", f"Time to FLIP <= {level}: Cycles {show(tc)}, ours {show(to)}, ours/Cycles {ratio} (target <= 0.33). "
              f"Ours is the whole process ({ours_is}); Cycles' is its render call.", ""]
    text = "\n".join(lines)
    print(text)
    with (ROOT / "bench" / "RESULTS.md").open("a") as f:
        f.write(text + "\n")

if __name__ == "__main__":
    main()
