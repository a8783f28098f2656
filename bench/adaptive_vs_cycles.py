"""Adaptive sampling against Cycles' (issue 29): Test1 at 480x270 and 512 spp, Noise
Threshold 0.01 (the file's), no denoising, rendered with adaptive sampling on and off by
both renderers in one run. Reports each one's time with and without, the share of samples
adaptive sampling took (Cycles' from its Debug Sample Count pass), and the FLIP between the
adaptive and the full render of each (the quality kept). Appends the table to
bench/RESULTS.md.

    cargo build --release --features denoise && $(bash scripts/venv.sh) bench/adaptive_vs_cycles.py
"""
import datetime
import os
import pathlib
import subprocess
import sys
import time

import bpy
import numpy as np
import OpenEXR

ROOT = pathlib.Path(__file__).resolve().parents[1]
SHARED = (ROOT / ".." / "shared").resolve()
BIN = ROOT / "target" / "release" / "raytracer"
WORK = ROOT / "target" / "bench" / "adaptive"
W, H, SPP = 480, 270, 512


def channels(path):
    parts = OpenEXR.File(str(path)).parts
    return {k.split(".", 1)[1]: v.pixels for part in parts for k, v in part.channels.items()}


def flip(a, b):
    out = subprocess.run([str(BIN), "compare", str(a), str(b)], check=True, capture_output=True, text=True).stdout
    return float(out.split()[1])


def cycles(adaptive):
    bpy.ops.wm.open_mainfile(filepath=str(SHARED / "scenes" / "course" / "Test1.blend"))
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = SPP
    scene.cycles.use_adaptive_sampling = adaptive
    scene.cycles.use_denoising = False
    scene.cycles.seed = 0
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = W, H, 100
    scene.render.threads_mode, scene.render.threads = "FIXED", 2
    scene.view_layers[0].cycles.pass_debug_sample_count = True
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.media_type = "MULTI_LAYER_IMAGE"
    name = "cycles-adaptive" if adaptive else "cycles-full"
    scene.render.filepath = str(WORK / f"{name}.exr")
    start = time.perf_counter()
    bpy.ops.render.render(write_still=True)
    seconds = time.perf_counter() - start
    scene.render.image_settings.media_type = "IMAGE"
    scene.render.image_settings.file_format = "PNG"
    bpy.data.images["Render Result"].save_render(str(WORK / f"{name}.png"), scene=scene)
    counts = channels(WORK / f"{name}.exr").get("Debug Sample Count.X")
    return seconds, counts


def ours(scene, adaptive):
    name = "ours-adaptive" if adaptive else "ours-full"
    args = [str(BIN), "render", str(scene), "--integrator", "path", "--spp", str(SPP), "--resolution", f"{W}x{H}",
            "--no-denoise", "--adaptive" if adaptive else "--no-adaptive", "--quiet"]
    start = time.perf_counter()
    subprocess.run(args + ["-o", str(WORK / f"{name}.png")], check=True)
    seconds = time.perf_counter() - start
    subprocess.run(args + ["-o", str(WORK / f"{name}.exr"), "--passes"], check=True)
    counts = channels(WORK / f"{name}.exr").get("Debug Sample Count.X")
    return seconds, counts


def main():
    WORK.mkdir(parents=True, exist_ok=True)
    scene = WORK / "Test1.txt"
    subprocess.run([sys.executable, str(ROOT / "blender" / "export_cli.py"), str(SHARED / "scenes" / "course" / "Test1.blend"),
                    str(scene)], check=True, capture_output=True)
    rows = []
    for who, run in (("cycles", lambda a: cycles(a)), ("ours", lambda a: ours(scene, a))):
        full, _ = run(False)
        adaptive, counts = run(True)
        # Cycles' pass holds the count over the total samples; ours the count.
        share = float(np.mean(counts)) / (1.0 if who == "cycles" else SPP) if counts is not None else float("nan")
        rows.append((who, full, adaptive, share, flip(WORK / f"{who}-full.png", WORK / f"{who}-adaptive.png")))
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    lines = [f"## {stamp} adaptive sampling against Cycles', Test1 {W}x{H}, {SPP} spp, threshold 0.01 (load {load})", "",
             "| renderer | full s | adaptive s | time saved | samples taken | FLIP adaptive vs full |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {w} | {f:.2f} | {a:.2f} | {1 - a / f:.0%} | {s:.0%} | {fl:.4f} |" for w, f, a, s, fl in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    with (ROOT / "bench" / "RESULTS.md").open("a") as out:
        out.write(text + "\n")


if __name__ == "__main__":
    main()
