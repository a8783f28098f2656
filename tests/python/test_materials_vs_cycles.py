"""Materials whose node graphs drive BSDF inputs, against Cycles: a ball on a floor under a
sun and a grey world, the ball's material built here with bpy (roughness from a ColorRamp
of a checker, a Mix Shader with a Fresnel or a textured factor, a cut-out alpha, Layer
Weight, Light Path...). Each scene is exported (the exporter writes the material as a
surface graph: the test checks it did) and rendered by both renderers at 256 spp; the PNGs
through the same view must agree within FLIP 0.03, and the linear means within 3%.
"""
import math
import re
import sys

import bpy
import pytest

from conftest import ROOT, run
from test_path_vs_cycles import exr_pixels, new_scene

SPP = 256
RES = (96, 72)
FLIP_MAX = 0.03


def ball_scene():
    scene = new_scene(world=(0.3, 0.35, 0.4), strength=1.0)
    scene.render.resolution_x, scene.render.resolution_y = RES
    scene.view_settings.view_transform = "Standard"
    bpy.ops.mesh.primitive_plane_add(size=20, location=(0, 0, 0))
    floor = bpy.data.materials.new("Floor")
    floor.use_nodes = True
    floor.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.6, 0.6, 0.6, 1)
    bpy.context.object.data.materials.append(floor)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1, location=(0, 0, 1), segments=48, ring_count=24)
    bpy.ops.object.shade_smooth()
    ball = bpy.context.object
    sun = bpy.data.lights.new("Sun", "SUN")
    sun.energy = 3.0
    sun.angle = math.radians(3)
    obj = bpy.data.objects.new("Sun", sun)
    obj.rotation_euler = (math.radians(35), math.radians(15), 0)
    scene.collection.objects.link(obj)
    return scene, ball


def new_material(ball):
    mat = bpy.data.materials.new("Ball")
    mat.use_nodes = True
    ball.data.materials.append(mat)
    nt = mat.node_tree
    return nt, nt.nodes["Principled BSDF"], nt.nodes["Material Output"]


def checker(nt, scale=4.0):
    tex = nt.nodes.new("ShaderNodeTexChecker")
    tex.inputs["Scale"].default_value = scale
    tex.inputs["Color1"].default_value = (0.9, 0.9, 0.9, 1)
    tex.inputs["Color2"].default_value = (0.1, 0.1, 0.1, 1)
    return tex


def roughness_ramp(nt, bsdf, out):
    tex = checker(nt)
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].color = (0.05, 0.05, 0.05, 1)
    ramp.color_ramp.elements[1].color = (0.7, 0.7, 0.7, 1)
    nt.links.new(tex.outputs["Fac"], ramp.inputs["Fac"])
    nt.links.new(ramp.outputs["Color"], bsdf.inputs["Roughness"])
    bsdf.inputs["Base Color"].default_value = (0.8, 0.2, 0.1, 1)


def fresnel_mix(nt, bsdf, out):
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.1, 0.3, 0.8, 1)
    glossy = nt.nodes.new("ShaderNodeBsdfAnisotropic")
    glossy.inputs["Roughness"].default_value = 0.15
    fresnel = nt.nodes.new("ShaderNodeFresnel")
    fresnel.inputs["IOR"].default_value = 1.6
    mix = nt.nodes.new("ShaderNodeMixShader")
    nt.links.new(fresnel.outputs["Fac"], mix.inputs["Fac"])
    nt.links.new(diffuse.outputs[0], mix.inputs[1])
    nt.links.new(glossy.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])


def textured_mix(nt, bsdf, out):
    tex = checker(nt, 6.0)
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.8, 0.7, 0.1, 1)
    glossy = nt.nodes.new("ShaderNodeBsdfAnisotropic")
    glossy.inputs["Roughness"].default_value = 0.3
    mix = nt.nodes.new("ShaderNodeMixShader")
    nt.links.new(tex.outputs["Fac"], mix.inputs["Fac"])
    nt.links.new(diffuse.outputs[0], mix.inputs[1])
    nt.links.new(glossy.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])


def alpha_cutout(nt, bsdf, out):
    tex = checker(nt, 5.0)
    nt.links.new(tex.outputs["Fac"], bsdf.inputs["Alpha"])
    bsdf.inputs["Base Color"].default_value = (0.2, 0.8, 0.3, 1)


def layer_weight(nt, bsdf, out):
    lw = nt.nodes.new("ShaderNodeLayerWeight")
    lw.inputs["Blend"].default_value = 0.3
    emission = nt.nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (1.0, 0.5, 0.1, 1)
    emission.inputs["Strength"].default_value = 2.0
    mix = nt.nodes.new("ShaderNodeMixShader")
    nt.links.new(lw.outputs["Facing"], mix.inputs["Fac"])
    nt.links.new(bsdf.outputs[0], mix.inputs[1])
    nt.links.new(emission.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])


def metallic_math(nt, bsdf, out):
    tex = checker(nt, 3.0)
    math_node = nt.nodes.new("ShaderNodeMath")
    math_node.operation = "MULTIPLY"
    math_node.inputs[1].default_value = 0.9
    nt.links.new(tex.outputs["Fac"], math_node.inputs[0])
    nt.links.new(math_node.outputs[0], bsdf.inputs["Metallic"])
    bsdf.inputs["Base Color"].default_value = (0.9, 0.6, 0.3, 1)
    bsdf.inputs["Roughness"].default_value = 0.25


def light_path(nt, bsdf, out):
    # The camera sees red emission; everything else sees (and is lit by) a blue diffuse.
    lp = nt.nodes.new("ShaderNodeLightPath")
    emission = nt.nodes.new("ShaderNodeEmission")
    emission.inputs["Color"].default_value = (0.9, 0.1, 0.1, 1)
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.1, 0.2, 0.9, 1)
    mix = nt.nodes.new("ShaderNodeMixShader")
    nt.links.new(lp.outputs["Is Camera Ray"], mix.inputs["Fac"])
    nt.links.new(diffuse.outputs[0], mix.inputs[1])
    nt.links.new(emission.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])


def wavy_height(nt):
    """sin(8·x) of the world position: a height smooth at the pixel scale."""
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    sep = nt.nodes.new("ShaderNodeSeparateXYZ")
    scale = nt.nodes.new("ShaderNodeMath")
    scale.operation = "MULTIPLY"
    scale.inputs[1].default_value = 8.0
    sine = nt.nodes.new("ShaderNodeMath")
    sine.operation = "SINE"
    nt.links.new(geo.outputs["Position"], sep.inputs[0])
    nt.links.new(sep.outputs["X"], scale.inputs[0])
    nt.links.new(scale.outputs[0], sine.inputs[0])
    return sine.outputs[0]


def bump_wave(nt, bsdf, out):
    bump = nt.nodes.new("ShaderNodeBump")
    bump.inputs["Distance"].default_value = 0.05
    nt.links.new(wavy_height(nt), bump.inputs["Height"])
    nt.links.new(bump.outputs[0], bsdf.inputs["Normal"])
    bsdf.inputs["Base Color"].default_value = (0.7, 0.5, 0.2, 1)
    bsdf.inputs["Roughness"].default_value = 0.3


def displacement_wave(nt, bsdf, out):
    disp = nt.nodes.new("ShaderNodeDisplacement")
    disp.inputs["Scale"].default_value = 0.05
    disp.inputs["Midlevel"].default_value = 0.0
    nt.links.new(wavy_height(nt), disp.inputs["Height"])
    nt.links.new(disp.outputs[0], out.inputs["Displacement"])
    bsdf.inputs["Base Color"].default_value = (0.3, 0.6, 0.7, 1)
    bsdf.inputs["Roughness"].default_value = 0.3


def metallic_f82(nt, bsdf, out):
    metal = nt.nodes.new("ShaderNodeBsdfMetallic")
    metal.inputs["Base Color"].default_value = (0.95, 0.64, 0.54, 1)
    metal.inputs["Edge Tint"].default_value = (0.5, 0.9, 0.6, 1)
    metal.inputs["Roughness"].default_value = 0.3
    nt.links.new(metal.outputs[0], out.inputs["Surface"])


def metallic_conductor(nt, bsdf, out):
    metal = nt.nodes.new("ShaderNodeBsdfMetallic")
    metal.fresnel_type = "PHYSICAL_CONDUCTOR"
    metal.inputs["IOR"].default_value = (0.18, 0.42, 1.37)  # gold
    metal.inputs["Extinction"].default_value = (3.42, 2.35, 1.77)
    metal.inputs["Roughness"].default_value = 0.25
    nt.links.new(metal.outputs[0], out.inputs["Surface"])


def coat_and_edge_tint(nt, bsdf, out):
    bsdf.inputs["Base Color"].default_value = (0.8, 0.8, 0.8, 1)
    bsdf.inputs["Metallic"].default_value = 1.0
    bsdf.inputs["Roughness"].default_value = 0.35
    bsdf.inputs["Specular Tint"].default_value = (1.0, 0.4, 0.2, 1)
    bsdf.inputs["Coat Weight"].default_value = 0.8
    bsdf.inputs["Coat Tint"].default_value = (0.3, 0.6, 1.0, 1)


def bumps_normal_png(width=256, height=128):
    """A tangent-space normal map of egg-crate bumps (8 x 4 over the UV square, slopes up
    to 0.4, tilts up to 29 degrees), 8-bit, written to a temporary PNG: its path.

    Steeper maps differ more from Cycles at the ball's limb, where the mapped normal leans
    far from the smooth one: slopes up to 0.6 give FLIP 0.0305, domes with vertical rims
    0.035 (a Normal Map of strength 0 0.021, the plain ball). Cycles' closures there
    soften and cut the light by `bump_shadowing_term` (closure/bsdf.h), which the renderer's
    BSDFs do not do (a Bump node's normal has the same difference)."""
    import tempfile

    import numpy as np

    u, v = np.meshgrid((np.arange(width) + 0.5) / width, (np.arange(height) + 0.5) / height)
    a, b = 2 * np.pi * 8 * u, 2 * np.pi * 4 * v
    # h = sin(a) sin(b) / k: its slopes along the tangent and bitangent, times 0.4.
    du, dv = 0.4 * np.cos(a) * np.sin(b), 0.4 * np.sin(a) * np.cos(b)
    n = np.stack([-du, -dv, np.ones_like(du)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    rgba = np.concatenate([n * 0.5 + 0.5, np.ones((height, width, 1))], axis=-1)
    img = bpy.data.images.new("bumps", width, height, alpha=False)
    img.pixels.foreach_set(rgba.astype(np.float32).ravel())
    path = tempfile.mkdtemp() + "/bumps_normal.png"
    img.filepath_raw = path
    img.file_format = "PNG"
    img.save()
    return path


def normal_map_bumps(nt, bsdf, out):
    tex = nt.nodes.new("ShaderNodeTexImage")
    tex.image = bpy.data.images.load(bumps_normal_png())
    tex.image.colorspace_settings.name = "Non-Color"
    nm = nt.nodes.new("ShaderNodeNormalMap")
    nm.inputs["Strength"].default_value = 1.0
    nt.links.new(tex.outputs["Color"], nm.inputs["Color"])
    nt.links.new(nm.outputs[0], bsdf.inputs["Normal"])
    bsdf.inputs["Base Color"].default_value = (0.7, 0.4, 0.25, 1)
    bsdf.inputs["Roughness"].default_value = 0.25


def vertex_colors(nt, bsdf, out):
    """A byte corner colour attribute painted from the ball's vertex positions (bands of
    colour around it), into Base Color through a Color Attribute node."""
    import numpy as np

    mesh = bpy.data.objects["Sphere"].data
    attr = mesh.color_attributes.new("Paint", "BYTE_COLOR", "CORNER")
    mesh.color_attributes.render_color_index = mesh.color_attributes.find("Paint")
    for loop, item in zip(mesh.loops, attr.data):
        x, y, z = mesh.vertices[loop.vertex_index].co
        item.color = (0.5 + 0.45 * np.sin(3 * x), 0.5 + 0.45 * np.cos(4 * z), 0.5 + 0.45 * y, 1.0)
    vc = nt.nodes.new("ShaderNodeVertexColor")
    nt.links.new(vc.outputs["Color"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.4


def tinted_specular(nt, bsdf, out):
    """Principled's Specular Tint on the dielectric: a coloured sheen of reflection over a
    dark base, at two Specular IOR Levels' worth of F0."""
    bsdf.inputs["Base Color"].default_value = (0.05, 0.05, 0.08, 1)
    bsdf.inputs["Roughness"].default_value = 0.25
    bsdf.inputs["Specular IOR Level"].default_value = 0.9
    bsdf.inputs["IOR"].default_value = 2.2
    bsdf.inputs["Specular Tint"].default_value = (1.0, 0.2, 0.0, 1)


def noise_ramp_roughness(nt, bsdf, out):
    """The issue's textured Principled: roughness from a ColorRamp of Noise, over a checker
    base colour."""
    noise = nt.nodes.new("ShaderNodeTexNoise")
    noise.inputs["Scale"].default_value = 3.0
    noise.inputs["Detail"].default_value = 4.0
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].position = 0.35
    ramp.color_ramp.elements[0].color = (0.05, 0.05, 0.05, 1)
    ramp.color_ramp.elements[1].position = 0.65
    ramp.color_ramp.elements[1].color = (0.8, 0.8, 0.8, 1)
    nt.links.new(noise.outputs["Fac"], ramp.inputs["Fac"])
    nt.links.new(ramp.outputs["Color"], bsdf.inputs["Roughness"])
    nt.links.new(checker(nt, 5.0).outputs["Color"], bsdf.inputs["Base Color"])


def bumped_bricks(nt, bsdf, out):
    """Bricks whose mortar is a Bump of the Brick texture's Fac, their colour its Color."""
    bricks = nt.nodes.new("ShaderNodeTexBrick")
    bricks.inputs["Scale"].default_value = 4.0
    bricks.inputs["Mortar Size"].default_value = 0.03
    bump = nt.nodes.new("ShaderNodeBump")
    bump.inputs["Strength"].default_value = 0.6
    bump.inputs["Distance"].default_value = 0.05
    nt.links.new(bricks.outputs["Fac"], bump.inputs["Height"])
    nt.links.new(bump.outputs["Normal"], bsdf.inputs["Normal"])
    nt.links.new(bricks.outputs["Color"], bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.6


def lighten_checker(nt, bsdf, out):
    """A checker LIGHTEN-mixed over a colour (it rendered black where Blender shows white
    before graphs)."""
    mix = nt.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    mix.blend_type = "LIGHTEN"
    mix.inputs["Factor"].default_value = 1.0
    nt.links.new(checker(nt, 4.0).outputs["Color"], mix.inputs["A"])
    mix.inputs["B"].default_value = (0.25, 0.5, 0.75, 1)
    nt.links.new(mix.outputs["Result"], bsdf.inputs["Base Color"])


def node_group(nt, bsdf, out):
    """A node group (a Fresnel-weighted Mix of a colour input and white, and a Math on a
    value input) between the texture and the BSDF."""
    group = bpy.data.node_groups.new("Tint", "ShaderNodeTree")
    group.interface.new_socket("Color", in_out="INPUT", socket_type="NodeSocketColor")
    group.interface.new_socket("Rough", in_out="INPUT", socket_type="NodeSocketFloat")
    group.interface.new_socket("Color", in_out="OUTPUT", socket_type="NodeSocketColor")
    group.interface.new_socket("Rough", in_out="OUTPUT", socket_type="NodeSocketFloat")
    gin, gout = group.nodes.new("NodeGroupInput"), group.nodes.new("NodeGroupOutput")
    fresnel = group.nodes.new("ShaderNodeFresnel")
    mix = group.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    mix.inputs["B"].default_value = (1, 1, 1, 1)
    math = group.nodes.new("ShaderNodeMath")
    math.operation = "MULTIPLY_ADD"
    math.inputs[1].default_value = 0.5
    math.inputs[2].default_value = 0.1
    group.links.new(fresnel.outputs["Fac"], mix.inputs["Factor"])
    group.links.new(gin.outputs[0], mix.inputs["A"])
    group.links.new(mix.outputs["Result"], gout.inputs[0])
    group.links.new(gin.outputs[1], math.inputs[0])
    group.links.new(math.outputs[0], gout.inputs[1])
    node = nt.nodes.new("ShaderNodeGroup")
    node.node_tree = group
    tex = checker(nt, 4.0)
    nt.links.new(tex.outputs["Color"], node.inputs[0])
    nt.links.new(tex.outputs["Fac"], node.inputs[1])
    nt.links.new(node.outputs[0], bsdf.inputs["Base Color"])
    nt.links.new(node.outputs[1], bsdf.inputs["Roughness"])


def cloth(nt, out, distribution, roughness):
    """A dark diffuse plus a Sheen BSDF (Add Shader): velvet's bright rim."""
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.15, 0.05, 0.3, 1)
    sheen = nt.nodes.new("ShaderNodeBsdfSheen")
    sheen.distribution = distribution
    sheen.inputs["Color"].default_value = (1.0, 0.8, 0.9, 1)
    sheen.inputs["Roughness"].default_value = roughness
    add = nt.nodes.new("ShaderNodeAddShader")
    nt.links.new(diffuse.outputs[0], add.inputs[0])
    nt.links.new(sheen.outputs[0], add.inputs[1])
    nt.links.new(add.outputs[0], out.inputs["Surface"])


def sheen_microfiber(nt, bsdf, out):
    cloth(nt, out, "MICROFIBER", 0.3)


def sheen_velvet(nt, bsdf, out):
    cloth(nt, out, "ASHIKHMIN", 0.5)


def principled_sheen(nt, bsdf, out):
    bsdf.inputs["Base Color"].default_value = (0.05, 0.1, 0.35, 1)
    bsdf.inputs["Sheen Weight"].default_value = 1.0
    bsdf.inputs["Sheen Roughness"].default_value = 0.4
    bsdf.inputs["Sheen Tint"].default_value = (1.0, 0.9, 0.8, 1)


def principled_single_ggx(nt, bsdf, out):
    """Single-scattering GGX (older files' default): a rough metal loses the energy that
    Multiscatter GGX keeps."""
    bsdf.distribution = "GGX"
    bsdf.inputs["Base Color"].default_value = (0.9, 0.6, 0.3, 1)
    bsdf.inputs["Metallic"].default_value = 1.0
    bsdf.inputs["Roughness"].default_value = 0.8


def beckmann_glossy(nt, bsdf, out):
    glossy = nt.nodes.new("ShaderNodeBsdfAnisotropic")
    glossy.distribution = "BECKMANN"
    glossy.inputs["Color"].default_value = (0.8, 0.7, 0.5, 1)
    glossy.inputs["Roughness"].default_value = 0.4
    nt.links.new(glossy.outputs[0], out.inputs["Surface"])


def beckmann_glass(nt, bsdf, out):
    glass = nt.nodes.new("ShaderNodeBsdfGlass")
    glass.distribution = "BECKMANN"
    glass.inputs["Color"].default_value = (0.9, 0.95, 1.0, 1)
    glass.inputs["Roughness"].default_value = 0.3
    nt.links.new(glass.outputs[0], out.inputs["Surface"])


def anisotropic_glossy(nt, bsdf, out):
    """Brushed around the ball's axis (Cycles' default radial tangent), turned a little."""
    glossy = nt.nodes.new("ShaderNodeBsdfAnisotropic")
    glossy.inputs["Color"].default_value = (0.9, 0.8, 0.6, 1)
    glossy.inputs["Roughness"].default_value = 0.4
    glossy.inputs["Anisotropy"].default_value = 0.8
    glossy.inputs["Rotation"].default_value = 0.15
    nt.links.new(glossy.outputs[0], out.inputs["Surface"])


def anisotropic_principled(nt, bsdf, out):
    """A metal and a dielectric layer, anisotropic along the UV map's tangent."""
    bsdf.inputs["Base Color"].default_value = (0.8, 0.5, 0.3, 1)
    bsdf.inputs["Metallic"].default_value = 0.6
    bsdf.inputs["Roughness"].default_value = 0.35
    bsdf.inputs["Anisotropic"].default_value = 0.9
    bsdf.inputs["Anisotropic Rotation"].default_value = 0.3
    tangent = nt.nodes.new("ShaderNodeTangent")
    tangent.direction_type = "UV_MAP"
    tangent.uv_map = "UVMap"
    nt.links.new(tangent.outputs[0], bsdf.inputs["Tangent"])


def anisotropic_beckmann_metal(nt, bsdf, out):
    metal = nt.nodes.new("ShaderNodeBsdfMetallic")
    metal.distribution = "BECKMANN"
    metal.inputs["Roughness"].default_value = 0.45
    metal.inputs["Anisotropy"].default_value = 0.7
    nt.links.new(metal.outputs[0], out.inputs["Surface"])


def coat_normal(nt, bsdf, out):
    """Ripples in the coat only: a bumped Coat Normal over a smooth red base."""
    bsdf.inputs["Base Color"].default_value = (0.1, 0.01, 0.01, 1)
    bsdf.inputs["Roughness"].default_value = 0.6
    bsdf.inputs["Coat Weight"].default_value = 1.0
    bsdf.inputs["Coat Roughness"].default_value = 0.1
    bump = nt.nodes.new("ShaderNodeBump")
    bump.inputs["Strength"].default_value = 1.0
    bump.inputs["Distance"].default_value = 0.1
    nt.links.new(wavy_height(nt), bump.inputs["Height"])
    nt.links.new(bump.outputs[0], bsdf.inputs["Coat Normal"])


def two_normals(nt, bsdf, out):
    """A bumped Glossy mixed with a smooth Diffuse: each keeps its own normal."""
    glossy = nt.nodes.new("ShaderNodeBsdfAnisotropic")
    glossy.inputs["Roughness"].default_value = 0.15
    bump = nt.nodes.new("ShaderNodeBump")
    nt.links.new(wavy_height(nt), bump.inputs["Height"])
    nt.links.new(bump.outputs[0], glossy.inputs["Normal"])
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.2, 0.5, 0.3, 1)
    mix = nt.nodes.new("ShaderNodeMixShader")
    mix.inputs["Fac"].default_value = 0.3
    nt.links.new(diffuse.outputs[0], mix.inputs[1])
    nt.links.new(glossy.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])


def tinted_transmission(nt, bsdf, out):
    """Specular Tint on a glassy Principled: its reflection and what it lets through."""
    bsdf.inputs["Base Color"].default_value = (0.9, 0.95, 1.0, 1)
    bsdf.inputs["Transmission Weight"].default_value = 1.0
    bsdf.inputs["Roughness"].default_value = 0.15
    bsdf.inputs["IOR"].default_value = 2.2
    bsdf.inputs["Specular Tint"].default_value = (1.0, 0.2, 0.0, 1)


def rough_diffuse(nt, bsdf, out):
    """Oren-Nayar: a Diffuse BSDF at roughness 1 (flatter, brighter towards the sun)."""
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.7, 0.5, 0.3, 1)
    diffuse.inputs["Roughness"].default_value = 1.0
    nt.links.new(diffuse.outputs[0], out.inputs["Surface"])


def principled_diffuse_roughness(nt, bsdf, out):
    bsdf.inputs["Base Color"].default_value = (0.3, 0.6, 0.8, 1)
    bsdf.inputs["Diffuse Roughness"].default_value = 0.8


def thin_film(roughness):
    def build(nt, bsdf, out):
        bsdf.inputs["Base Color"].default_value = (0.1, 0.1, 0.15, 1)
        bsdf.inputs["Roughness"].default_value = roughness
        bsdf.inputs["Thin Film Thickness"].default_value = 500.0
        bsdf.inputs["Thin Film IOR"].default_value = 1.33
    return build


def thin_film_metallic(nt, bsdf, out):
    metal = nt.nodes.new("ShaderNodeBsdfMetallic")
    metal.inputs["Base Color"].default_value = (0.6, 0.6, 0.6, 1)
    metal.inputs["Roughness"].default_value = 0.2
    metal.inputs["Thin Film Thickness"].default_value = 400.0
    metal.inputs["Thin Film IOR"].default_value = 1.5
    nt.links.new(metal.outputs[0], out.inputs["Surface"])


def thin_film_glass(nt, bsdf, out):
    glass = nt.nodes.new("ShaderNodeBsdfGlass")
    glass.inputs["Roughness"].default_value = 0.1
    glass.inputs["Thin Film Thickness"].default_value = 300.0
    glass.inputs["Thin Film IOR"].default_value = 1.4
    nt.links.new(glass.outputs[0], out.inputs["Surface"])


def facing_color(nt, bsdf, out):
    """A colour from Layer Weight's Facing through a ColorRamp into Base Color: a colour
    graph that reads the direction back along the ray (smooth over the ball, not faceted)."""
    lw = nt.nodes.new("ShaderNodeLayerWeight")
    lw.inputs["Blend"].default_value = 0.4
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].color = (0.9, 0.2, 0.1, 1)
    ramp.color_ramp.elements[1].color = (0.1, 0.3, 0.9, 1)
    nt.links.new(lw.outputs["Facing"], ramp.inputs["Fac"])
    nt.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])


CASES = {
    "roughness-ramp": roughness_ramp,
    "fresnel-mix": fresnel_mix,
    "textured-mix": textured_mix,
    "alpha-cutout": alpha_cutout,
    "layer-weight": layer_weight,
    "metallic-math": metallic_math,
    "light-path": light_path,
    "bump": bump_wave,
    "displacement-as-bump": displacement_wave,
    "metallic-f82": metallic_f82,
    "metallic-conductor": metallic_conductor,
    "coat-and-edge-tint": coat_and_edge_tint,
    "normal-map": normal_map_bumps,
    "vertex-colors": vertex_colors,
    "sheen-microfiber": sheen_microfiber,
    "sheen-velvet": sheen_velvet,
    "principled-sheen": principled_sheen,
    "principled-single-ggx": principled_single_ggx,
    "beckmann-glossy": beckmann_glossy,
    "beckmann-glass": beckmann_glass,
    "noise-ramp-roughness": noise_ramp_roughness,
    "bumped-bricks": bumped_bricks,
    "lighten-checker": lighten_checker,
    "node-group": node_group,
    "tinted-specular": tinted_specular,
    "anisotropic-glossy": anisotropic_glossy,
    "anisotropic-principled": anisotropic_principled,
    "anisotropic-beckmann-metal": anisotropic_beckmann_metal,
    "coat-normal": coat_normal,
    "two-normals": two_normals,
    "tinted-transmission": tinted_transmission,
    "rough-diffuse": rough_diffuse,
    "principled-diffuse-roughness": principled_diffuse_roughness,
    "thin-film-principled": thin_film(0.0),
    "thin-film-principled-rough": thin_film(0.3),
    "thin-film-metallic": thin_film_metallic,
    "thin-film-glass": thin_film_glass,
    "facing-color": facing_color,
}


COLOR_GRAPH_CASES = ("vertex-colors", "lighten-checker", "facing-color")
# Materials the lobe rows say exactly (the Diffuse row carries its roughness).
ROW_CASES = {"rough-diffuse": "material_bsdf_diffuse 1"}


def flip(raytracer, ref_png, test_png):
    out = run([raytracer, "compare", ref_png, test_png]).stdout
    return float(re.search(r"^FLIP\s+([-+0-9.eE]+)", out, re.M).group(1))


@pytest.mark.parametrize("case", list(CASES))
def test_graph_materials_match_cycles(raytracer, tmp_path, case):
    # A colour from nodes alone (vertex colours) is the textured rows' colour graph.
    written = "Output color=" if case in COLOR_GRAPH_CASES else ROW_CASES.get(case, "Output surface=")
    f, c, o = render_both(raytracer, tmp_path, CASES[case], written)
    print(f"\n{case}: FLIP {f:.4f}; mean Cycles {c.round(4)}, ours {o.round(4)}")
    assert f <= FLIP_MAX, f"{case}: FLIP {f:.4f}"
    assert abs(o.mean() / c.mean() - 1.0) < 0.03, f"{case}: mean {o} vs {c}"


def subsurface(weight, scale):
    def build(nt, bsdf, out):
        bsdf.inputs["Base Color"].default_value = (0.8, 0.5, 0.4, 1)
        bsdf.inputs["Subsurface Weight"].default_value = weight
        bsdf.inputs["Subsurface Scale"].default_value = scale
    return build


@pytest.mark.parametrize("weight,scale,flip_max", [(1.0, 0.05, 0.045), (0.3, 0.05, 0.032)])
def test_subsurface_is_approximated_by_diffuse(raytracer, tmp_path, weight, scale, flip_max):
    """Principled subsurface is rendered as the diffuse of its base colour, which the
    random walk's albedo inversion makes the colour of thick parts: what is missing is the
    light carried beneath the surface (soft shadow edges, glowing thin parts). Measured:
    FLIP 0.038 at full weight (mean within 1%), 0.027 at weight 0.3."""
    f, c, o = render_both(raytracer, tmp_path, subsurface(weight, scale), "material_bsdf_principled")
    print(f"\nsubsurface {weight} {scale}: FLIP {f:.4f}; mean Cycles {c.round(4)}, ours {o.round(4)}")
    assert f <= flip_max, f"FLIP {f:.4f}"
    assert abs(o.mean() / c.mean() - 1.0) < 0.015, f"mean {o} vs {c}"


def render_pair(raytracer, tmp_path, scene, written, rgba=False, spp=None):
    """`scene` saved and rendered by Cycles and by the renderer from its export (which must
    contain `written`), each as a linear EXR (RGBA when `rgba`) and a PNG through the view:
    the PNGs' FLIP and the two EXRs' paths. Ours takes `spp` samples (default SPP)."""
    blend = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    scene.render.image_settings.file_format = "OPEN_EXR"
    if rgba:
        scene.render.image_settings.color_mode = "RGBA"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = str(tmp_path / "cycles.exr")
    bpy.ops.render.render(write_still=True)
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_depth = "8"
    bpy.data.images["Render Result"].save_render(str(tmp_path / "cycles.png"), scene=scene)
    text = tmp_path / "scene.txt"
    run([sys.executable, ROOT / "blender" / "export_cli.py", blend, text])
    assert written in text.read_text(), f"the export holds {written}"
    for ext in ("exr", "png"):
        run([raytracer, "render", text, "-o", tmp_path / f"ours.{ext}", "--integrator", "path",
             "--spp", spp or SPP, "--quiet"])
    f = flip(raytracer, tmp_path / "cycles.png", tmp_path / "ours.png")
    return f, tmp_path / "cycles.exr", tmp_path / "ours.exr"


def render_both(raytracer, tmp_path, build, written):
    """The ball scene with the material `build` makes, through [`render_pair`]: FLIP and
    both linear means."""
    scene, ball = ball_scene()
    build(*new_material(ball))
    f, cycles, ours = render_pair(raytracer, tmp_path, scene, written)
    cyc, ours = exr_pixels(cycles), exr_pixels(ours)
    return f, cyc.mean(axis=(0, 1)), ours.mean(axis=(0, 1))


@pytest.mark.parametrize("normals_inward", [False, True])
def test_principled_sphere_seen_from_inside_matches_cycles(raytracer, tmp_path, normals_inward):
    """A closed Principled sphere (green, roughness 0.5) lit by a point light inside it and
    seen from inside: light bounces many times off the specular layer over the diffuse, on
    the sphere's back faces (or, with the normals turned inward, its front faces), and
    Filter Glossy blurs every bounce after the first. Cycles keeps the layer's IOR on back
    faces and the energy terms of the unblurred lobe; inverted or recomputed, green (the
    channel that bounces most) came out 120% or 7% bright. The bounce limits are raised so
    that the lobe-sampling weights (which are not Cycles') do not decide where paths stop.
    Measured: every channel's mean within 0.4%."""
    scene = new_scene()
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    scene.view_settings.view_transform = "Standard"
    scene.cycles.samples = SPP
    cycles = scene.cycles
    cycles.max_bounces = cycles.diffuse_bounces = cycles.glossy_bounces = 64
    bpy.ops.mesh.primitive_uv_sphere_add(radius=5, segments=48, ring_count=24)
    bpy.ops.object.shade_smooth()
    ball = bpy.context.object
    if normals_inward:
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.flip_normals()
        bpy.ops.object.mode_set(mode="OBJECT")
    nt, bsdf, _ = new_material(ball)
    bsdf.inputs["Base Color"].default_value = (0.2, 0.8, 0.3, 1)
    bsdf.inputs["Roughness"].default_value = 0.5
    scene.camera.location = (0, -3, 0)
    scene.camera.rotation_euler = (math.radians(80), 0, 0)
    light = bpy.data.lights.new("Lamp", "POINT")
    light.energy = 500
    light.shadow_soft_size = 0.2
    lamp = bpy.data.objects.new("Lamp", light)
    lamp.location = (1, 1, 1)
    scene.collection.objects.link(lamp)
    _, cycles_exr, ours_exr = render_pair(raytracer, tmp_path, scene, "material_bsdf_principled")
    c, o = exr_pixels(cycles_exr).mean(axis=(0, 1)), exr_pixels(ours_exr).mean(axis=(0, 1))
    print(f"\ninside, normals inward {normals_inward}: mean Cycles {c.round(4)}, ours {o.round(4)}")
    assert all(abs(o / c - 1.0) < 0.01), f"mean {o} vs {c}"


@pytest.mark.parametrize("dof", [False, True])
def test_orthographic_camera_matches_cycles(raytracer, tmp_path, dof):
    """The ball scene through an orthographic camera (Orthographic Scale 7, lens shift), and
    with depth of field: Cycles' orthographic aperture is 1/(2·fstop) wide whatever the
    focal length, and the focus plane lies the focus distance beyond the near clip plane."""
    scene, ball = ball_scene()
    new_material(ball)
    cam = scene.camera.data
    cam.type = "ORTHO"
    cam.ortho_scale = 7.0
    cam.shift_x, cam.shift_y = 0.05, -0.08
    if dof:
        cam.dof.use_dof = True
        # An aperture 0.5 wide: the floor's far edge blurs by about 10 pixels.
        cam.dof.aperture_fstop = 1.0
        cam.dof.focus_distance = 5.0
    f, cycles_exr, ours_exr = render_pair(raytracer, tmp_path, scene, "camera_type ORTHO")
    c, o = exr_pixels(cycles_exr).mean(axis=(0, 1)), exr_pixels(ours_exr).mean(axis=(0, 1))
    print(f"\northographic, dof {dof}: FLIP {f:.4f}; mean Cycles {c.round(4)}, ours {o.round(4)}")
    assert f <= FLIP_MAX, f"FLIP {f:.4f}"
    assert abs(o.mean() / c.mean() - 1.0) < 0.03, f"mean {o} vs {c}"
