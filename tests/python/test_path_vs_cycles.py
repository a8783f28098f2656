"""The path tracer against Cycles on small scenes built here with bpy: each light type,
glass (Filter Glossy lets a point light through it), metal and Principled defaults.

Each scene is saved as .blend, exported with our exporter (blender/export_cli.py) and rendered
by both renderers to linear EXR at a small size; the mean radiance per channel over the image
is compared. Cycles runs without denoising, adaptive sampling or clamping (as our defaults
would otherwise differ only in noise)."""
import math
import pathlib
import subprocess
import sys

import bpy
import numpy as np
import pytest

from conftest import ROOT, material, run

RES = 48
CYCLES_SPP = 256
OUR_SPP = 256
# Mean over 48x48 pixels at these sample counts: noise is well below 1%.
TOL = 0.03


def exr_pixels(path):
    img = bpy.data.images.load(str(path))
    w, h = img.size
    px = np.array(img.pixels[:]).reshape(h, w, 4)[:, :, :3]
    bpy.data.images.remove(img)
    return px


def new_scene(world=(0.0, 0.0, 0.0), strength=0.0):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = CYCLES_SPP
    scene.cycles.use_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.seed = 0
    scene.render.resolution_x = scene.render.resolution_y = RES
    scene.render.resolution_percentage = 100
    w = bpy.data.worlds.new("World")
    w.use_nodes = True
    bg = w.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (*world, 1.0)
    bg.inputs["Strength"].default_value = strength
    scene.world = w
    cam = bpy.data.cameras.new("Camera")
    cam.lens = 35
    obj = bpy.data.objects.new("Camera", cam)
    obj.location = (0, -6, 3)
    obj.rotation_euler = (math.radians(65), 0, 0)
    scene.collection.objects.link(obj)
    scene.camera = obj
    return scene


def floor_and_ball(ball_mat, floor_color=(0.8, 0.8, 0.8, 1)):
    bpy.ops.mesh.primitive_plane_add(size=20, location=(0, 0, 0))
    bpy.context.object.data.materials.append(material("Floor", "ShaderNodeBsdfDiffuse", Color=floor_color))
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1, location=(0, 0, 1), segments=48, ring_count=24)
    bpy.ops.object.shade_smooth()
    bpy.context.object.data.materials.append(ball_mat)


def add_light(scene, kind, location, energy, rotation=(0, 0, 0), **props):
    light = bpy.data.lights.new("Light", kind)
    light.energy = energy
    for k, v in props.items():
        setattr(light, k, v)
    obj = bpy.data.objects.new("Light", light)
    obj.location = location
    obj.rotation_euler = rotation
    scene.collection.objects.link(obj)


def render_both(scene, raytracer, tmp):
    blend = tmp / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = str(tmp / "cycles.exr")
    bpy.ops.render.render(write_still=True)
    cyc = exr_pixels(tmp / "cycles.exr")
    text = tmp / "scene.txt"
    run([sys.executable, ROOT / "blender" / "export_cli.py", blend, text])
    ours = tmp / "ours.exr"
    run([raytracer, "render", text, "-o", ours, "--integrator", "path", "--spp", OUR_SPP, "--quiet"])
    return cyc, exr_pixels(ours)


def check(name, cyc, ours, tol=TOL):
    c, o = cyc.mean(axis=(0, 1)), ours.mean(axis=(0, 1))
    print(f"\n{name}: Cycles {np.round(c, 5)}, ours {np.round(o, 5)}, ratio {np.round(o / np.maximum(c, 1e-9), 4)}")
    assert np.allclose(o, c, rtol=tol, atol=1e-4), f"{name}: {o} vs {c}"



@pytest.mark.parametrize(
    "kind,location,energy,props",
    [
        ("POINT", (1, -1, 4), 500.0, {"shadow_soft_size": 0.0}),
        ("POINT", (1, -1, 4), 500.0, {"shadow_soft_size": 0.5}),
        ("SUN", (0, 0, 5), 3.0, {"angle": math.radians(5)}),
        ("SPOT", (1, -1, 4), 800.0, {"spot_size": math.radians(60), "spot_blend": 0.3}),
        ("AREA", (0, 0, 4), 300.0, {"shape": "SQUARE", "size": 2.0}),
        ("AREA", (0, 0, 4), 300.0, {"shape": "DISK", "size": 1.5}),
    ],
    ids=["point", "sphere", "sun", "spot", "area-square", "area-disk"],
)
def test_light_types_on_diffuse(raytracer, tmp_path, kind, location, energy, props):
    scene = new_scene()
    floor_and_ball(material("Ball", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.3, 0.2, 1)))
    rot = (math.radians(20), 0, 0) if kind in ("SUN", "SPOT") else (0, 0, 0)
    add_light(scene, kind, location, energy, rotation=rot, **props)
    check(kind, *render_both(scene, raytracer, tmp_path))


def test_glass_ball_under_a_point_light(raytracer, tmp_path):
    # Filter Glossy (blur_glossy 1) makes the caustic under the ball visible (§10).
    scene = new_scene((0.05, 0.05, 0.05), 1.0)
    floor_and_ball(material("Glass", "ShaderNodeBsdfGlass", Color=(1, 1, 1, 1), Roughness=0.0, IOR=1.5))
    add_light(scene, "POINT", (0.5, -0.5, 5), 1000.0, shadow_soft_size=0.0)
    check("glass", *render_both(scene, raytracer, tmp_path), tol=0.05)


def test_metal_ball(raytracer, tmp_path):
    scene = new_scene((0.3, 0.4, 0.5), 1.0)
    floor_and_ball(material("Metal", "ShaderNodeBsdfPrincipled", **{"Base Color": (0.9, 0.6, 0.3, 1), "Metallic": 1.0, "Roughness": 0.3}))
    add_light(scene, "SUN", (0, 0, 5), 2.0, rotation=(math.radians(30), 0, 0))
    check("metal", *render_both(scene, raytracer, tmp_path))


def test_principled_defaults(raytracer, tmp_path):
    scene = new_scene((0.3, 0.4, 0.5), 1.0)
    floor_and_ball(material("Default", "ShaderNodeBsdfPrincipled"))
    add_light(scene, "POINT", (2, -2, 4), 500.0)
    check("principled", *render_both(scene, raytracer, tmp_path))


def test_glossy_and_emission(raytracer, tmp_path):
    scene = new_scene((0.1, 0.1, 0.1), 1.0)
    floor_and_ball(material("Glossy", "ShaderNodeBsdfGlossy", Color=(0.8, 0.8, 0.8, 1), Roughness=0.3))
    bpy.ops.mesh.primitive_plane_add(size=2, location=(2.5, 1, 1.5), rotation=(0, math.radians(-70), 0))
    bpy.context.object.data.materials.append(material("Emit", "ShaderNodeEmission", Color=(1, 0.8, 0.6, 1), Strength=8.0))
    check("glossy+emission", *render_both(scene, raytracer, tmp_path))


def test_emissive_plane_and_sphere_light_a_diffuse_floor(raytracer, tmp_path):
    """Emissive objects are lights in Cycles (Emission Sampling: Auto): an emissive plane and
    an emissive sphere, both seen by the camera, are the only light on a diffuse floor and a
    diffuse ball. Ours samples them by next-event estimation (docs/scene-format.md)."""
    scene = new_scene()
    floor_and_ball(material("Ball", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.3, 0.2, 1)))
    bpy.ops.mesh.primitive_plane_add(size=2, location=(-1.5, 0.5, 3), rotation=(math.radians(160), 0, 0))
    bpy.context.object.name = "Panel"  # no primitive word: exported as a triangle mesh
    bpy.context.object.data.materials.append(material("Panel", "ShaderNodeEmission", Color=(1, 0.9, 0.8, 1), Strength=6.0))
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.4, location=(2, -1, 0.8), segments=32, ring_count=16)
    bpy.ops.object.shade_smooth()
    bpy.context.object.data.materials.append(material("Bulb", "ShaderNodeEmission", Color=(0.6, 0.8, 1, 1), Strength=12.0))
    check("emissive plane + sphere", *render_both(scene, raytracer, tmp_path))


@pytest.mark.parametrize("blur", [0.0, 1.0])
def test_point_light_through_a_glass_cube(raytracer, tmp_path, blur):
    """§10: a radius-0 point light lights the floor under a glass cube only through Filter
    Glossy (the doc measured 0.00014 with blur 0 and 0.320 with blur 1 in its own layout).
    A camera under the cube's edge looks at the shadow centre."""
    from mathutils import Vector

    scene = new_scene()
    scene.cycles.blur_glossy = blur
    bpy.ops.mesh.primitive_plane_add(size=40, location=(0, 0, 0))
    bpy.context.object.data.materials.append(material("Floor", "ShaderNodeBsdfDiffuse", Color=(1, 1, 1, 1)))
    bpy.ops.mesh.primitive_cube_add(size=1, location=(0, 0, 1.5))
    bpy.context.object.data.materials.append(material("Glass", "ShaderNodeBsdfGlass", Color=(1, 1, 1, 1), Roughness=0.0, IOR=1.5))
    add_light(scene, "POINT", (0, 0, 4), 100.0, shadow_soft_size=0.0)
    cam = scene.camera
    cam.location = (2.0, 0, 0.6)
    cam.rotation_euler = Vector((-2.0, 0, -0.6)).to_track_quat("-Z", "Y").to_euler()
    cam.data.lens = 400
    cyc, ours = render_both(scene, raytracer, tmp_path)
    # Without blur both are ~1e-4 (only the world-free indirect light); with it ~0.13.
    check(f"glass cube shadow, blur {blur}", cyc, ours, tol=0.05)


@pytest.mark.parametrize(
    "name,shader,inputs,tol",
    [
        ("rough glass", "ShaderNodeBsdfGlass", {"Color": (1, 1, 1, 1), "Roughness": 0.3, "IOR": 1.5}, 0.03),
        ("principled glass", "ShaderNodeBsdfPrincipled", {"Transmission Weight": 1.0, "Roughness": 0.0}, 0.03),
        ("principled coat", "ShaderNodeBsdfPrincipled", {"Base Color": (0.2, 0.4, 0.8, 1), "Coat Weight": 1.0}, 0.03),
    ],
    ids=["rough-glass", "principled-glass", "principled-coat"],
)
def test_more_bsdfs_under_world_and_sun(raytracer, tmp_path, name, shader, inputs, tol):
    scene = new_scene((0.3, 0.4, 0.5), 1.0)
    floor_and_ball(material(name, shader, **inputs))
    add_light(scene, "SUN", (0, 0, 5), 2.0, rotation=(math.radians(30), 0, 0))
    check(name, *render_both(scene, raytracer, tmp_path), tol=tol)
