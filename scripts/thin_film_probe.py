"""Prints the reflectances that src/material/thin_film.rs's tests hold as Cycles': a smooth
plane at 0°, 30°, 50°, 65° and 80° to an orthographic camera mirrors a white world of
strength 1, so each pixel is the BSDF's Fresnel at that angle (4x4 pixels, all equal), for
gold and an F82 metal (Metallic BSDF) and an IOR 1.5 Principled (black base, untinted and
tinted specular), each under a thin film.

    .venv/bin/python scripts/thin_film_probe.py
"""
import math

import bpy
import numpy as np


EXR = "/tmp/thin_film_probe.exr"


def render(build, theta):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = "CYCLES"; sc.cycles.device = "CPU"; sc.cycles.samples = 4
    sc.cycles.use_denoising = False; sc.cycles.use_adaptive_sampling = False
    sc.render.resolution_x = sc.render.resolution_y = 4; sc.render.resolution_percentage = 100
    sc.view_settings.view_transform = "Standard"
    w = bpy.data.worlds.new("W"); w.use_nodes = True
    w.node_tree.nodes["Background"].inputs["Color"].default_value = (1, 1, 1, 1)
    w.node_tree.nodes["Background"].inputs["Strength"].default_value = 1.0
    sc.world = w
    cam = bpy.data.cameras.new("C"); cam.type = "ORTHO"; cam.ortho_scale = 0.5
    co = bpy.data.objects.new("C", cam); co.location = (0, 0, 5); sc.collection.objects.link(co); sc.camera = co
    bpy.ops.mesh.primitive_plane_add(size=50, location=(0, 0, 0), rotation=(math.radians(theta), 0, 0))
    ob = bpy.context.object
    mat = bpy.data.materials.new("M"); mat.use_nodes = True; ob.data.materials.append(mat)
    nt = mat.node_tree
    build(nt, nt.nodes["Principled BSDF"], nt.nodes["Material Output"])
    sc.render.image_settings.file_format = "OPEN_EXR"; sc.render.image_settings.color_depth = "32"
    sc.render.filepath = EXR
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(EXR)
    px = np.array(img.pixels[:]).reshape(4, 4, 4)[:, :, :3]
    bpy.data.images.remove(img)
    assert np.ptp(px, axis=(0, 1)).max() < 1e-6, px
    n = ob.matrix_world.to_3x3() @ ob.data.polygons[0].normal
    return px[0, 0], n.normalized().z

def conductor(nt, b, out):
    m = nt.nodes.new("ShaderNodeBsdfMetallic"); m.fresnel_type = "PHYSICAL_CONDUCTOR"
    m.inputs["IOR"].default_value = (0.18, 0.42, 1.37); m.inputs["Extinction"].default_value = (3.42, 2.35, 1.77)
    m.inputs["Roughness"].default_value = 0.0
    m.inputs["Thin Film Thickness"].default_value = 500.0; m.inputs["Thin Film IOR"].default_value = 1.33
    nt.links.new(m.outputs[0], out.inputs["Surface"])

def f82(nt, b, out):
    m = nt.nodes.new("ShaderNodeBsdfMetallic")
    m.inputs["Base Color"].default_value = (0.95, 0.64, 0.54, 1); m.inputs["Edge Tint"].default_value = (0.5, 0.9, 0.6, 1)
    m.inputs["Roughness"].default_value = 0.0
    m.inputs["Thin Film Thickness"].default_value = 300.0; m.inputs["Thin Film IOR"].default_value = 1.5
    nt.links.new(m.outputs[0], out.inputs["Surface"])

def principled(tint):
    def build(nt, b, out):
        b.inputs["Base Color"].default_value = (0, 0, 0, 1); b.inputs["Roughness"].default_value = 0.0
        b.inputs["IOR"].default_value = 1.5; b.inputs["Specular Tint"].default_value = (*tint, 1)
        b.inputs["Thin Film Thickness"].default_value = 500.0; b.inputs["Thin Film IOR"].default_value = 1.33
    return build

for name, build in [("conductor", conductor), ("f82", f82), ("principled", principled((1, 1, 1))),
                    ("principled-tinted", principled((1.0, 0.5, 0.2)))]:
    for theta in (0, 30, 50, 65, 80):
        v, c = render(build, theta)
        print(f"RESULT {name} {theta} cos={c:.9g} rgb=({v[0]:.7g}, {v[1]:.7g}, {v[2]:.7g})")
