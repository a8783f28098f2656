"""Blender's render settings against Cycles, on small scenes built here: Film > Transparent
(alpha and colour), the render region with and without "Crop to Render Region", and a camera
in a collection excluded from the view layer (Blender renders through scene.camera anyway).

Each scene is saved as .blend, exported with the CLI (its defaults: meshes) and rendered by
both at 256x144 to 8-bit PNG with the scene's own settings; pictures are compared by FLIP
mean (`raytracer compare`) after compositing over grey where there is alpha. Cycles runs
without denoising or adaptive sampling; dither is 0 in both.
"""
import math
import re
import sys

import bpy
import numpy as np
import pytest
from PIL import Image

from conftest import ROOT, material, run
from test_path_vs_cycles import new_scene as path_scene

W, H = 256, 144
SPP = 64
FLIP_MAX = 0.05


def new_scene():
    sc = path_scene((0.3, 0.4, 0.6), 1.0)
    sc.cycles.samples = SPP
    sc.render.resolution_x, sc.render.resolution_y = W, H
    sc.render.dither_intensity = 0.0
    sc.render.image_settings.file_format = "PNG"
    sc.render.image_settings.color_mode = "RGBA"
    cam = sc.camera
    cam.location = (0, -7, 2.5)
    cam.rotation_euler = (math.radians(78), 0, 0)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1, location=(-1.3, 0, 1), segments=48,
                                         ring_count=24)
    bpy.ops.object.shade_smooth()
    bpy.context.object.data.materials.append(
        material("Red", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.2, 0.1, 1)))
    bpy.ops.mesh.primitive_cube_add(size=1.4, location=(1.4, 0.3, 0.7))
    bpy.context.object.data.materials.append(
        material("Metal", "ShaderNodeBsdfPrincipled", **{"Base Color": (0.9, 0.8, 0.4, 1),
                                                          "Metallic": 1.0, "Roughness": 0.3}))
    sun = bpy.data.lights.new("Sun", "SUN")
    sun.energy = 3.0
    so = bpy.data.objects.new("Sun", sun)
    so.rotation_euler = (math.radians(40), math.radians(20), 0)
    sc.collection.objects.link(so)
    return sc


def render_both(sc, raytracer, tmp):
    blend = tmp / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    sc.render.filepath = str(tmp / "cycles.png")
    bpy.ops.render.render(write_still=True)
    text = tmp / "scene.txt"
    run([sys.executable, ROOT / "blender" / "export_cli.py", blend, text])
    ours = tmp / "ours.png"
    run([raytracer, "render", text, "-o", ours, "--integrator", "path", "--quiet"])
    return np.asarray(Image.open(tmp / "cycles.png")), np.asarray(Image.open(ours))


def over_grey(rgba):
    if rgba.shape[2] == 3:
        return rgba
    x = rgba.astype(float) / 255.0
    a = x[..., 3:4]
    return (255 * (x[..., :3] * a + 0.5 * (1 - a)) + 0.5).astype(np.uint8)


def flip(raytracer, tmp, a, b):
    Image.fromarray(over_grey(a)).save(tmp / "a.png")
    Image.fromarray(over_grey(b)).save(tmp / "b.png")
    out = run([raytracer, "compare", tmp / "a.png", tmp / "b.png"]).stdout
    return float(re.search(r"FLIP ([0-9.]+)", out).group(1))


def test_transparent_film(raytracer, tmp_path):
    sc = new_scene()
    sc.render.film_transparent = True
    cyc, ours = render_both(sc, raytracer, tmp_path)
    assert cyc.shape == ours.shape == (H, W, 4)
    alpha = np.abs(cyc[..., 3].astype(int) - ours[..., 3].astype(int))
    covered = (cyc[..., 3] > 0).mean()
    f = flip(raytracer, tmp_path, cyc, ours)
    print(f"\ntransparent film: FLIP {f:.4f} over grey, alpha mean |diff| {alpha.mean():.3f} "
          f"levels, {100 * covered:.1f}% covered")
    # Where nothing is met both are fully transparent; the edges agree to a few levels.
    assert ((cyc[..., 3] == 0) == (ours[..., 3] == 0)).mean() > 0.99
    assert alpha.mean() < 1.0
    assert f <= FLIP_MAX


@pytest.mark.parametrize("crop", [False, True], ids=["region", "region-cropped"])
def test_render_region(raytracer, tmp_path, crop):
    sc = new_scene()
    sc.render.use_border = True
    sc.render.border_min_x, sc.render.border_max_x = 0.15, 0.65
    sc.render.border_min_y, sc.render.border_max_y = 0.2, 0.9
    sc.render.use_crop_to_border = crop
    cyc, ours = render_both(sc, raytracer, tmp_path)
    assert cyc.shape[:2] == ours.shape[:2], (cyc.shape, ours.shape)
    if crop:
        assert cyc.shape[:2] == (int(0.9 * H) - int(0.2 * H), int(0.65 * W) - int(0.15 * W))
    else:
        # Outside the region nothing is rendered: black in both (transparent in Cycles'
        # RGBA output; ours has no alpha without a transparent film).
        outside = np.ones((H, W), bool)
        outside[H - int(0.9 * H):H - int(0.2 * H), int(0.15 * W):int(0.65 * W)] = False
        assert (cyc[outside][..., :3] == 0).all() and (ours[outside][..., :3] == 0).all()
        cyc = cyc[..., :3]
    f = flip(raytracer, tmp_path, cyc, ours)
    print(f"\nrender region (crop {crop}): FLIP {f:.4f}")
    assert f <= FLIP_MAX


def test_camera_in_an_excluded_collection(raytracer, tmp_path):
    sc = new_scene()
    cam = sc.camera
    hidden = bpy.data.collections.new("Cameras")
    sc.collection.children.link(hidden)
    sc.collection.objects.unlink(cam)
    hidden.objects.link(cam)
    bpy.context.view_layer.layer_collection.children["Cameras"].exclude = True
    hidden.hide_render = True
    assert not cam.visible_get()
    cyc, ours = render_both(sc, raytracer, tmp_path)
    f = flip(raytracer, tmp_path, cyc[..., :3], ours[..., :3])
    print(f"\ncamera in an excluded collection: FLIP {f:.4f}")
    assert f <= FLIP_MAX
