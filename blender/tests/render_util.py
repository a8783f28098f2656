"""Helpers for the tests that run the exporter CLI, the renderer and Cycles as subprocesses."""
import os
import re
import subprocess
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
BLENDER_DIR = os.path.dirname(HERE)
PROJECT = os.path.dirname(BLENDER_DIR)
SHARED = os.path.normpath(os.path.join(PROJECT, "..", "shared"))
COURSE = os.path.join(SHARED, "scenes", "course")
EXPECTED = os.path.join(COURSE, "expected")
CYCLES_REFERENCE = os.path.join(SHARED, "tools", "cycles_reference.py")
RAYTRACER = os.path.join(PROJECT, "target", "release", "raytracer")
EXPORT_CLI = os.path.join(BLENDER_DIR, "export_cli.py")
PYTHON = sys.executable


def run(cmd, timeout=600):
    proc = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, (f"{' '.join(str(c) for c in cmd)} exited {proc.returncode}\n"
                                  f"stdout: {proc.stdout[-2000:]}\nstderr: {proc.stderr[-4000:]}")
    return proc


def need_raytracer():
    if not os.path.isfile(RAYTRACER):
        pytest.skip("target/release/raytracer is not built")
    return RAYTRACER


def export_blend(blend, out_txt, *options):
    """export_cli.py on a .blend; returns the warnings it printed."""
    proc = run([PYTHON, EXPORT_CLI, blend, out_txt, *options])
    return [line for line in proc.stderr.splitlines() if line.startswith("warning:")]


def render(scene_txt, out_png, resolution=None, spp=1, integrator="whitted"):
    cmd = [need_raytracer(), "render", scene_txt, "-o", out_png, "--spp", spp,
           "--integrator", integrator, "--quiet"]
    if resolution is not None:
        cmd += ["--resolution", f"{resolution[0]}x{resolution[1]}"]
    run(cmd)
    return out_png


def cycles(blend, out_png, width=160, samples=32):
    run([PYTHON, CYCLES_REFERENCE, blend, out_png, "--width", width, "--samples", samples])
    return out_png


def compare(ref_png, test_png):
    """`raytracer compare REF TEST`: {"FLIP": x, "PSNR": x, "SSIM": x}."""
    out = run([need_raytracer(), "compare", ref_png, test_png]).stdout
    vals = {}
    for key in ("FLIP", "PSNR", "SSIM"):
        m = re.search(rf"^{key}\s+([-+0-9.eEinf]+)", out, re.M)
        assert m is not None, f"no {key} in `raytracer compare` output: {out!r}"
        vals[key] = float(m.group(1))
    return vals


def load_rgb8(path):
    from PIL import Image
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"), dtype=np.int16)


def mask(img):
    """Pixels differing from the top-left (background) pixel by more than 3/255 in a channel."""
    return np.any(np.abs(img - img[0, 0][None, None, :]) > 3, axis=2)


def block_majority(full_mask, w, h):
    """A mask reduced to w x h by majority vote of its blocks (as tests/silhouette.rs)."""
    fh, fw = full_mask.shape
    bx, by = fw // w, fh // h
    blocks = full_mask[:h * by, :w * bx].reshape(h, by, w, bx).sum(axis=(1, 3))
    return 2 * blocks >= bx * by


def iou(a, b):
    assert a.shape == b.shape, (a.shape, b.shape)
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / max(union, 1))


def camera_rays(scene, grid):
    """World-space rays through the pixel centres of a grid over the camera's frame."""
    cam = scene.camera
    tr, br, bl, tl = [cam.matrix_world @ v for v in cam.data.view_frame(scene=scene)]
    origin = cam.matrix_world.translation
    rays = []
    for j in range(grid[1]):
        for i in range(grid[0]):
            u, v = (i + 0.5) / grid[0], (j + 0.5) / grid[1]
            p = tl.lerp(tr, u).lerp(bl.lerp(br, u), v)
            rays.append((origin.copy(), (p - origin).normalized()))
    return rays
