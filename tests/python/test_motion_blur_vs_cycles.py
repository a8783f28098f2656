"""Object motion blur against Cycles: a cube (moving along x and turning about z) and a sphere
(moving the other way) keyed with linear F-curves, over a sunlit floor under a blue world,
with the scene's motion blur on. Built with bpy, exported with our exporter, rendered by Cycles
and by the path tracer; compared column by column (mean radiance over each image column,
the direction of motion), which is where blur shows.

The test also renders our export made with motion blur off: its column profile must miss
Cycles' by far more than the threshold, so the comparison would fail without blur."""
import math
import re
import sys

import bpy
import numpy as np
import pytest

from conftest import ROOT, linear_keys, material, run
from test_path_vs_cycles import add_light, exr_pixels, new_scene

W, H = 96, 48
SPP = 256
FRAME = 5
# Column profile differences relative to the image mean: largest and mean over the columns.
# At 256 spp both renderers' profiles are within ~0.005 (max) of each other.
TOL_MAX, TOL_MEAN = 0.02, 0.005


def _keys(ob, **values):
    """Keys at frames 4 and 6: values are (at 4, at 6) per property."""
    for frame, i in ((FRAME - 1, 0), (FRAME + 1, 1)):
        for prop, pair in values.items():
            setattr(ob, prop, pair[i])
            ob.keyframe_insert(prop, frame=frame)
    linear_keys(ob)


def build(shutter):
    scene = new_scene((0.3, 0.4, 0.6), 1.0)
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.cycles.samples = SPP
    scene.render.use_motion_blur = True
    scene.render.motion_blur_shutter = shutter
    bpy.ops.mesh.primitive_plane_add(size=30, location=(0, 0, 0))
    bpy.context.object.data.materials.append(material("Floor", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.8, 0.8, 1)))
    bpy.ops.mesh.primitive_cube_add(size=1.2)
    cube = bpy.context.object
    cube.data.materials.append(material("Red", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.15, 0.1, 1)))
    _keys(cube, location=((-3.0, 0.0, 0.8), (1.0, 0.0, 0.8)), rotation_euler=((0, 0, 0), (0, 0, math.radians(120))))
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, segments=48, ring_count=24)
    bpy.ops.object.shade_smooth()
    ball = bpy.context.object
    ball.data.materials.append(material("Green", "ShaderNodeBsdfDiffuse", Color=(0.1, 0.7, 0.2, 1)))
    _keys(ball, location=((2.5, 1.8, 0.5), (-1.5, 1.8, 0.5)))
    add_light(scene, "SUN", (0, 0, 5), 3.0, rotation=(math.radians(35), 0, math.radians(20)), angle=math.radians(5))
    scene.frame_set(FRAME)
    return scene


def ours(raytracer, blend, tmp, tag):
    """Our render of the export of `blend`: linear pixels, and the scene text (the render
    is also written as PNG, through the scene's view transform, for FLIP)."""
    text = tmp / f"{tag}.txt"
    run([sys.executable, ROOT / "blender" / "export_cli.py", blend, text])
    for ext in ("exr", "png"):
        out = tmp / f"{tag}.{ext}"
        run([raytracer, "render", text, "-o", out, "--integrator", "path", "--spp", SPP, "--quiet"])
    return exr_pixels(tmp / f"{tag}.exr"), text.read_text()


def flip(raytracer, ref_png, test_png):
    out = run([raytracer, "compare", ref_png, test_png]).stdout
    return float(re.search(r"^FLIP\s+([-+0-9.eE]+)", out, re.M).group(1))


def profile(px):
    """Mean luminance-like value (channel mean) of every image column."""
    return px.mean(axis=2).mean(axis=0)


@pytest.mark.parametrize("shutter", [0.5, 1.0])
def test_motion_blur_matches_cycles(raytracer, tmp_path, shutter):
    scene = build(shutter)
    blend = tmp_path / "motion.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = str(tmp_path / "cycles.exr")
    bpy.ops.render.render(write_still=True)
    cyc = exr_pixels(tmp_path / "cycles.exr")
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_depth = "8"
    bpy.data.images["Render Result"].save_render(str(tmp_path / "cycles.png"), scene=scene)
    blurred, text = ours(raytracer, blend, tmp_path, "blur")
    assert text.count("motion_blur 1") == 3  # the settings, the cube, the sphere
    scene.render.use_motion_blur = False
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    sharp, text = ours(raytracer, blend, tmp_path, "sharp")
    assert "motion_blur 1" not in text

    c, b, s = profile(cyc), profile(blurred), profile(sharp)
    scale = c.mean()
    err_blur = np.abs(b - c).max() / scale
    err_sharp = np.abs(s - c).max() / scale
    mean_blur = np.abs(b - c).mean() / scale
    mean_sharp = np.abs(s - c).mean() / scale
    flip_blur = flip(raytracer, tmp_path / "cycles.png", tmp_path / "blur.png")
    flip_sharp = flip(raytracer, tmp_path / "cycles.png", tmp_path / "sharp.png")
    print(f"\nshutter {shutter}: column profile vs Cycles (relative to the mean {scale:.4f}): "
          f"blur on max {err_blur:.4f} mean {mean_blur:.4f}; blur off max {err_sharp:.4f} "
          f"mean {mean_sharp:.4f}; image means Cycles {cyc.mean():.4f} ours {blurred.mean():.4f}; "
          f"FLIP blur on {flip_blur:.4f}, off {flip_sharp:.4f}")
    assert err_blur < TOL_MAX and mean_blur < TOL_MEAN
    # without motion blur the same comparison fails by a wide margin
    assert err_sharp > 3 * TOL_MAX and mean_sharp > 3 * TOL_MEAN
    assert abs(blurred.mean() / cyc.mean() - 1) < 0.02
    assert flip_blur < 0.5 * flip_sharp


def _render_cycles(scene, tmp, tag):
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = str(tmp / f"{tag}.exr")
    bpy.ops.render.render(write_still=True)
    return exr_pixels(tmp / f"{tag}.exr")


def _ours_text(raytracer, text, tmp, tag):
    out = tmp / f"{tag}.exr"
    run([raytracer, "render", text, "-o", out, "--integrator", "path", "--spp", SPP, "--quiet"])
    return exr_pixels(out)


def _profile_error(cycles, ours_px):
    """Largest difference of the column profiles, relative to Cycles' mean."""
    c = profile(cycles)
    return np.abs(profile(ours_px) - c).max() / c.mean()


def _without_middle_steps(text):
    """The export as two shutter ends only (what the exporter wrote before it sampled
    Cycles' motion steps)."""
    lines, out, skip = text.splitlines(), [], 0
    for line in lines:
        if skip:
            skip -= 1
            continue
        if line.startswith("matrix_steps "):
            skip = int(line.split()[1])
            continue
        out.append(line)
    return "\n".join(out) + "\n"


def test_animation_starting_at_the_frame_blurs_over_half_the_shutter(raytracer, tmp_path):
    """A cube whose first key is on the current frame: over a centred shutter of a whole
    frame Cycles (3 motion steps) shows it still for the first half and moving for the
    second; two shutter ends alone would smear it over the whole shutter."""
    scene = new_scene((0.3, 0.4, 0.6), 1.0)
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.cycles.samples = SPP
    scene.render.use_motion_blur = True
    scene.render.motion_blur_shutter = 1.0
    bpy.ops.mesh.primitive_plane_add(size=30, location=(0, 0, 0))
    bpy.context.object.data.materials.append(material("Floor", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.8, 0.8, 1)))
    bpy.ops.mesh.primitive_cube_add(size=1.2)
    cube = bpy.context.object
    cube.data.materials.append(material("Red", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.15, 0.1, 1)))
    for frame, x in ((FRAME, -2.5), (FRAME + 1, 3.5)):
        cube.location = (x, 0.0, 0.8)
        cube.keyframe_insert("location", frame=frame)
    linear_keys(cube)
    add_light(scene, "SUN", (0, 0, 5), 3.0, rotation=(math.radians(35), 0, math.radians(20)), angle=math.radians(5))
    scene.frame_set(FRAME)
    blend = tmp_path / "start.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    cyc = _render_cycles(scene, tmp_path, "cycles")
    text = tmp_path / "start.txt"
    run([sys.executable, ROOT / "blender" / "export_cli.py", blend, text])
    assert "matrix_steps 1" in text.read_text()
    steps = _ours_text(raytracer, text, tmp_path, "steps")
    ends = tmp_path / "ends.txt"
    ends.write_text(_without_middle_steps(text.read_text()))
    two = _ours_text(raytracer, ends, tmp_path, "ends")
    err_steps, err_ends = _profile_error(cyc, steps), _profile_error(cyc, two)
    print(f"\nanimation starting at the frame: column profile max |diff| vs Cycles "
          f"{err_steps:.4f} with 3 steps, {err_ends:.4f} with the 2 ends")
    assert err_steps < TOL_MAX
    assert err_ends > 2 * TOL_MAX


def test_camera_motion_blur_matches_cycles(raytracer, tmp_path):
    """A camera panning along x over still objects: the whole picture blurs as in Cycles."""
    scene = build(0.5)
    for ob in list(scene.objects):
        if ob.animation_data is not None:
            ob.animation_data_clear()
    cam = scene.camera
    for frame, x in ((FRAME - 1, -0.8), (FRAME + 1, 0.8)):
        cam.location = (x, -6, 3)
        cam.keyframe_insert("location", frame=frame)
    linear_keys(cam)
    scene.frame_set(FRAME)
    blend = tmp_path / "pan.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    cyc = _render_cycles(scene, tmp_path, "cycles")
    blurred, text = ours(raytracer, blend, tmp_path, "pan")
    assert text.count("motion_blur 1") == 2  # the settings and the camera
    scene.render.use_motion_blur = False
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    sharp, _ = ours(raytracer, blend, tmp_path, "still")
    err_blur, err_sharp = _profile_error(cyc, blurred), _profile_error(cyc, sharp)
    print(f"\ncamera motion blur: column profile max |diff| vs Cycles {err_blur:.4f} blurred, "
          f"{err_sharp:.4f} without blur")
    assert err_blur < TOL_MAX
    assert err_sharp > 2 * TOL_MAX
