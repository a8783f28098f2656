"""Analytic scenes rendered three ways: the closed-form radiance, Cycles (a scene built here
with bpy and rendered headless), and our Whitted integrator on the same scene written in
our format. Values are read from linear EXR files at the image centre."""
import math
import os
import pathlib
import tempfile

import bpy
import numpy as np
import pytest

from conftest import material, run

RES = 32


def exr_centre(path):
    img = bpy.data.images.load(str(path))
    w, h = img.size
    px = np.array(img.pixels[:]).reshape(h, w, 4)
    bpy.data.images.remove(img)
    c = px[h // 2 - 2:h // 2 + 2, w // 2 - 2:w // 2 + 2, :3]
    return c.reshape(-1, 3).mean(axis=0)


def new_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 64
    scene.cycles.use_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.sample_clamp_indirect = 0
    scene.render.resolution_x = scene.render.resolution_y = RES
    scene.render.film_transparent = False
    world = bpy.data.worlds.new("World")
    world.use_nodes = True
    scene.world = world
    return scene


def set_world(scene, color, strength):
    bg = scene.world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (*color, 1.0)
    bg.inputs["Strength"].default_value = strength


def add_camera(scene, location, lens=200.0):
    cam = bpy.data.cameras.new("Camera")
    cam.lens = lens
    obj = bpy.data.objects.new("Camera", cam)
    obj.location = location
    scene.collection.objects.link(obj)
    scene.camera = obj
    return obj


def look_down_camera_text(z, lens=200.0, clip_end=100.0):
    return (
        f"CAMERAS 1\nname Camera\nlocation 0 0 {z}\ngaze 0 0 -1\nup 0 1 0\nfocal {lens}\n"
        f"sensor 36 24\nresolution {RES} {RES}\nclip_start 0.01\nclip_end {clip_end}\n"
    )


def add_plane(scene, name, size, location, mat, rotation=(0, 0, 0)):
    bpy.ops.mesh.primitive_plane_add(size=size, location=location, rotation=rotation)
    obj = bpy.context.object
    obj.name = name
    obj.data.materials.append(mat)
    return obj


def cycles_render(scene, tmp, bounces=0):
    scene.cycles.max_bounces = bounces
    scene.cycles.transmission_bounces = bounces
    scene.cycles.glossy_bounces = bounces
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = str(tmp / "cycles.exr")
    bpy.ops.render.render(write_still=True)
    return exr_centre(tmp / "cycles.exr")


def ours(raytracer, text, tmp, extra=()):
    scene = tmp / "scene.txt"
    scene.write_text(text)
    out = tmp / "ours.exr"
    run([raytracer, "render", scene, "-o", out, "--quiet", *extra])
    return exr_centre(out)


def test_white_diffuse_plane_under_point_light(raytracer, tmp_path):
    # L = rho P / (4 pi^2 d^2) for a facing plane (conventions doc section 1)
    p, d = 100.0, 2.0
    expected = p / (4 * math.pi ** 2 * d ** 2)
    scene = new_scene()
    set_world(scene, (0, 0, 0), 0)
    add_plane(scene, "Floor", 100, (0, 0, 0), material("White", "ShaderNodeBsdfDiffuse", Color=(1, 1, 1, 1)))
    light = bpy.data.lights.new("Light", "POINT")
    light.energy = p
    light.shadow_soft_size = 0
    lo = bpy.data.objects.new("Light", light)
    lo.location = (0, 0, d)
    scene.collection.objects.link(lo)
    add_camera(scene, (0, 0, 5))
    cyc = cycles_render(scene, tmp_path)
    text = (
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\nbackground_strength 0\n"
        + look_down_camera_text(5)
        + f"LIGHTS 1\nname Light\nlocation 0 0 {d}\nintensity {p}\ncolor 1 1 1\nlight_type POINT\n"
        + "PLANES 1\nname Floor\npoints 4\n-50 -50 0\n50 -50 0\n-50 50 0\n50 50 0\nmaterial_diffuse 1 1 1\n"
        + "material_specular 0 0 0\n"
    )
    ours_v = ours(raytracer, text, tmp_path)
    print(f"\npoint light: formula {expected:.5f}, Cycles {cyc[0]:.5f}, ours {ours_v[0]:.5f}")
    assert abs(cyc[0] / expected - 1) < 0.01
    assert abs(ours_v[0] / expected - 1) < 0.002


def test_mirror_reflects_the_world(raytracer, tmp_path):
    world = (0.2, 0.4, 0.8)
    scene = new_scene()
    set_world(scene, world, 1.0)
    add_plane(scene, "Mirror", 100, (0, 0, 0), material("Mirror", "ShaderNodeBsdfGlossy", Color=(1, 1, 1, 1), Roughness=0.0))
    add_camera(scene, (0, 0, 5))
    cyc = cycles_render(scene, tmp_path, bounces=4)
    text = (
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0.2 0.4 0.8\nbackground_strength 1\n"
        + look_down_camera_text(5)
        + "LIGHTS 0\nPLANES 1\nname Mirror\npoints 4\n-50 -50 0\n50 -50 0\n-50 50 0\n50 50 0\n"
        + "material_diffuse 0 0 0\nmaterial_specular 0 0 0\nmaterial_reflectivity 1\n"
    )
    ours_v = ours(raytracer, text, tmp_path)
    print(f"\nmirror: world {world}, Cycles {cyc}, ours {ours_v}")
    assert np.allclose(cyc, world, rtol=0.01)
    assert np.allclose(ours_v, world, rtol=0.002)


@pytest.mark.parametrize("angle", [0.0, 60.0])
def test_glass_slab_transmission(raytracer, tmp_path, angle):
    """An emissive plane seen through a 0.2 m glass slab (IOR 1.5), at 0 and 60 degrees.
    Closed form: E (1-R)^2 / (1-R^2) summed over the internal reflections."""
    e = 1.0
    a = math.radians(angle)
    cos_i = math.cos(a)
    sin_t = math.sin(a) / 1.5
    cos_t = math.sqrt(1 - sin_t ** 2)
    rs = (cos_i - 1.5 * cos_t) / (cos_i + 1.5 * cos_t)
    rp = (1.5 * cos_i - cos_t) / (1.5 * cos_i + cos_t)
    r = 0.5 * (rs * rs + rp * rp)
    expected = e * (1 - r) ** 2 / (1 - r * r)

    # Camera at distance 6 from the slab centre along a direction tilted by `angle` in XZ.
    dist = 6.0
    cam = (dist * math.sin(a), 0.0, dist * math.cos(a))
    gaze = (-math.sin(a), 0.0, -math.cos(a))
    up = (-math.cos(a), 0.0, math.sin(a)) if angle else (0.0, 1.0, 0.0)
    scene = new_scene()
    set_world(scene, (0, 0, 0), 0)
    bpy.ops.mesh.primitive_cube_add(size=2, location=(0, 0, 0))
    slab = bpy.context.object
    slab.scale = (5, 5, 0.1)
    slab.data.materials.append(material("Glass", "ShaderNodeBsdfGlass", Color=(1, 1, 1, 1), Roughness=0.0, IOR=1.5))
    add_plane(scene, "Emitter", 400, (0, 0, -3), material("Emit", "ShaderNodeEmission", Color=(1, 1, 1, 1), Strength=e))
    cam_obj = add_camera(scene, cam)
    cam_obj.rotation_mode = "XYZ"
    from mathutils import Vector

    cam_obj.rotation_euler = Vector(gaze).to_track_quat("-Z", "Y").to_euler()
    cyc = cycles_render(scene, tmp_path, bounces=12)
    text = (
        "FORMAT raytracer 1\nSCENE_SETTINGS\nbackground_color 0 0 0\nbackground_strength 0\n"
        f"CAMERAS 1\nname Camera\nlocation {cam[0]} {cam[1]} {cam[2]}\ngaze {gaze[0]} {gaze[1]} {gaze[2]}\n"
        f"up {up[0]} {up[1]} {up[2]}\nfocal 200\nsensor 36 24\nresolution {RES} {RES}\nclip_start 0.01\nclip_end 100\n"
        "LIGHTS 0\nCUBES 1\nname Slab\ntranslation 0 0 0\nrotation 0 0 0\nscale 5 5 0.1\n"
        "material_diffuse 0 0 0\nmaterial_specular 0 0 0\nmaterial_transparency 1\nmaterial_refractive_index 1.5\n"
        "PLANES 1\nname Emitter\npoints 4\n-200 -200 -3\n200 -200 -3\n-200 200 -3\n200 200 -3\n"
        "material_diffuse 0 0 0\nmaterial_specular 0 0 0\nmaterial_emission 1 1 1\nmaterial_emission_strength 1\n"
    )
    ours_v = ours(raytracer, text, tmp_path, ["--max-depth", "12"])
    print(f"\nglass {angle} deg: formula {expected:.5f}, Cycles {cyc[0]:.5f}, ours {ours_v[0]:.5f}")
    assert abs(cyc[0] / expected - 1) < 0.01
    assert abs(ours_v[0] / expected - 1) < 0.002
