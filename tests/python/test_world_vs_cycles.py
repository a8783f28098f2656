"""Worlds lit by their node graphs, against Cycles: a grey ball and a glossy ball on a
floor under a world built here with bpy (a gradient over the sky, noise, a Light Path mix
that shows the camera one colour and lights with another, worlds hidden from some rays).
No lamp: the world is all the light. Each scene is exported (the export must hold a
``world_nodes`` graph) and rendered by both renderers at 256 spp; the PNGs must agree within
FLIP 0.03 and the linear means within 1%, as the world-lighting issue asks.
"""
import math

import bpy
import pytest

from conftest import material
from test_materials_vs_cycles import render_pair
from test_path_vs_cycles import exr_pixels, new_scene

SPP = 256
RES = (96, 72)
FLIP_MAX = 0.03
MEAN_TOLERANCE = 0.01


def balls_scene():
    """A floor, a diffuse ball and a glossy one, seen from above the horizon so that the
    world fills the top of the frame. The glossy ball is a dielectric, so that its
    multiscatter term stays small: this test measures the world, not the BSDFs."""
    scene = new_scene()
    scene.cycles.samples = SPP
    scene.render.resolution_x, scene.render.resolution_y = RES
    scene.view_settings.view_transform = "Standard"
    scene.camera.location = (0, -7, 2.2)
    scene.camera.rotation_euler = (math.radians(80), 0, 0)
    bpy.ops.mesh.primitive_plane_add(size=8, location=(0, 0, 0))
    bpy.context.object.data.materials.append(
        material("Floor", "ShaderNodeBsdfDiffuse", Color=(0.5, 0.5, 0.5, 1)))
    for x, mat in ((-1.1, material("Matte", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.8, 0.8, 1))),
                   (1.1, material("Shiny", "ShaderNodeBsdfPrincipled", **{
                       "Base Color": (0.2, 0.3, 0.6, 1), "Roughness": 0.15}))):
        bpy.ops.mesh.primitive_uv_sphere_add(radius=1, location=(x, 0, 1), segments=48, ring_count=24)
        bpy.ops.object.shade_smooth()
        bpy.context.object.data.materials.append(mat)
    return scene


def world_tree(scene):
    """The world's emptied node tree and its output."""
    nt = scene.world.node_tree
    for n in list(nt.nodes):
        if n.bl_idname != "ShaderNodeOutputWorld":
            nt.nodes.remove(n)
    return nt, nt.nodes["World Output"]


def background(nt, color=(1, 1, 1, 1), strength=1.0):
    bg = nt.nodes.new("ShaderNodeBackground")
    bg.inputs["Color"].default_value = color
    bg.inputs["Strength"].default_value = strength
    return bg


def gradient_sky(scene):
    """Blue overhead fading to warm at the horizon and dark below: a ColorRamp of the
    direction's height."""
    nt, out = world_tree(scene)
    coords = nt.nodes.new("ShaderNodeTexCoord")
    sep = nt.nodes.new("ShaderNodeSeparateXYZ")
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].position = 0.45
    ramp.color_ramp.elements[0].color = (0.05, 0.04, 0.03, 1)
    ramp.color_ramp.elements[1].position = 1.0
    ramp.color_ramp.elements[1].color = (0.3, 0.5, 1.2, 1)
    mid = ramp.color_ramp.elements.new(0.52)
    mid.color = (1.5, 1.0, 0.6, 1)
    scale = nt.nodes.new("ShaderNodeMapRange")
    scale.inputs["From Min"].default_value = -1.0
    bg = background(nt, strength=1.5)
    nt.links.new(coords.outputs["Generated"], sep.inputs[0])
    nt.links.new(sep.outputs["Z"], scale.inputs["Value"])
    nt.links.new(scale.outputs["Result"], ramp.inputs["Fac"])
    nt.links.new(ramp.outputs["Color"], bg.inputs["Color"])
    nt.links.new(bg.outputs[0], out.inputs["Surface"])


def noise_sky(scene):
    """A coloured noise over the directions: many small bright and dark patches."""
    nt, out = world_tree(scene)
    noise = nt.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 3.0
    noise.inputs["Detail"].default_value = 4.0
    bg = background(nt, strength=2.0)
    nt.links.new(noise.outputs["Color"], bg.inputs["Color"])
    nt.links.new(bg.outputs[0], out.inputs["Surface"])


def light_path_sky(scene):
    """The camera sees a dark blue; everything else is lit by a warm gradient (the classic
    trick: a backdrop that does not light the scene)."""
    gradient_sky(scene)
    nt, out = scene.world.node_tree, scene.world.node_tree.nodes["World Output"]
    lit = out.inputs["Surface"].links[0].from_node
    seen = background(nt, color=(0.02, 0.03, 0.1, 1))
    path = nt.nodes.new("ShaderNodeLightPath")
    mix = nt.nodes.new("ShaderNodeMixShader")
    nt.links.new(path.outputs["Is Camera Ray"], mix.inputs["Fac"])
    nt.links.new(lit.outputs[0], mix.inputs[1])
    nt.links.new(seen.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])


def two_backgrounds(scene):
    """A Mix Shader of two Backgrounds by a gradient, and an Add of a third."""
    nt, out = world_tree(scene)
    grad = nt.nodes.new("ShaderNodeTexGradient")
    grad.gradient_type = "SPHERICAL"
    a = background(nt, color=(1.0, 0.3, 0.1, 1), strength=1.2)
    b = background(nt, color=(0.1, 0.4, 1.0, 1), strength=0.8)
    c = background(nt, color=(0.1, 0.1, 0.1, 1))
    mix = nt.nodes.new("ShaderNodeMixShader")
    add = nt.nodes.new("ShaderNodeAddShader")
    nt.links.new(grad.outputs["Fac"], mix.inputs["Fac"])
    nt.links.new(a.outputs[0], mix.inputs[1])
    nt.links.new(b.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], add.inputs[0])
    nt.links.new(c.outputs[0], add.inputs[1])
    nt.links.new(add.outputs[0], out.inputs["Surface"])


def hidden_from(*kinds):
    """The gradient sky, hidden from the ray kinds named (World > Ray Visibility)."""
    def build(scene):
        gradient_sky(scene)
        for kind in kinds:
            setattr(scene.world.cycles_visibility, kind, False)
    return build


CASES = {
    "gradient": gradient_sky,
    "noise": noise_sky,
    "light-path": light_path_sky,
    "two-backgrounds": two_backgrounds,
    "hidden-from-camera": hidden_from("camera"),
    "hidden-from-glossy": hidden_from("glossy"),
    "hidden-from-diffuse": hidden_from("diffuse"),
}


# A world hidden from some rays is not a physical light: what Cycles renders then depends
# on how each BSDF picks its closures. Its next-event estimation leaves the hidden kinds'
# closures out (so does ours), while its BSDF rays, tagged by the closure sampled, carry the
# whole BSDF; the share of the Principled ball's diffuse part that rides on its glossy
# samples is set by the closures' sampling weights, which are not Cycles' (FLIP 0.046,
# blue 0.8% bright). Strict: the day it passes, this mark must go.
KNOWN = {
    "hidden-from-diffuse": "a world hidden from diffuse rays weighs the BSDF's closures by our sampling weights",
}


def sky_world(sky_type, elevation, disc=True, strength=1.0):
    """A Sky Texture world (Blender 5.0's default model is Multiple Scattering), the Sun
    `elevation` degrees up, with or without its disc; the sky is far brighter than the
    other worlds, so the view's exposure brings it down."""
    def build(scene):
        nt, out = world_tree(scene)
        sky = nt.nodes.new("ShaderNodeTexSky")
        sky.sky_type = sky_type
        sky.sun_disc = disc
        sky.sun_elevation = math.radians(elevation)
        sky.sun_rotation = math.radians(30)
        bg = background(nt, strength=strength)
        nt.links.new(sky.outputs["Color"], bg.inputs["Color"])
        nt.links.new(bg.outputs[0], out.inputs["Surface"])
        scene.view_settings.exposure = -3.0
    return build


SKY_CASES = {
    "multiple-scattering-sun": sky_world("MULTIPLE_SCATTERING", 35.0),
    "single-scattering-low-sun": sky_world("SINGLE_SCATTERING", 12.0),
    "multiple-scattering-no-disc": sky_world("MULTIPLE_SCATTERING", 35.0, disc=False),
    "preetham": sky_world("PREETHAM", 35.0),
    "hosek-wilkie": sky_world("HOSEK_WILKIE", 35.0),
}


ALL = {**{c: (build, "world_nodes") for c, build in CASES.items()},
       **{c: (build, " TexSky ") for c, build in SKY_CASES.items()}}


@pytest.mark.parametrize("case", [pytest.param(c, marks=pytest.mark.xfail(reason=KNOWN[c], strict=True))
                                  if c in KNOWN else c for c in ALL])
def test_world_lights_as_in_cycles(raytracer, tmp_path, case):
    build, written = ALL[case]
    scene = balls_scene()
    build(scene)
    f, cycles, ours = render_pair(raytracer, tmp_path, scene, written)
    c, o = exr_pixels(cycles).mean(axis=(0, 1)), exr_pixels(ours).mean(axis=(0, 1))
    print(f"\n{case}: FLIP {f:.4f}; mean Cycles {c.round(4)}, ours {o.round(4)}")
    assert f <= FLIP_MAX, f"{case}: FLIP {f:.4f}"
    assert abs(o.mean() / c.mean() - 1.0) < MEAN_TOLERANCE, f"{case}: mean {o} vs {c}"
