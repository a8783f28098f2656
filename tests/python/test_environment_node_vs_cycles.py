"""The Environment Texture node against Cycles: a ball whose material is an Emission whose
colour is an Environment Texture, in a black world, so that each pixel is the image looked up
along one vector. The vector comes from the Geometry node's Normal or Position or the Texture
Coordinate's Normal, through a Mapping node (or is left unlinked: the point's position), and
the image is one the test writes, a float EXR or an 8-bit PNG with alpha, of low resolution
so that the filters (Closest, Linear, Cubic, Smart) and the seam and pole show. Each scene is
exported (the export must hold a `TexEnvironment` line) and rendered by both renderers; the
PNGs through the view must agree within FLIP 0.03 and the linear means within 2%.
"""
import math

import bpy
import numpy as np
import pytest

from test_materials_vs_cycles import exr_pixels, new_scene, render_pair
import test_materials_vs_cycles

SPP = 128
RES = (96, 72)
FLIP_MAX = 0.03
MEAN_TOL = 0.02
# Texels: few enough that Closest shows blocks and the filters differ.
W, H = 24, 12


def pattern():
    """RGBA rows top first: red across (u), green down the picture, a blue checker, and
    alpha 1 or 0.5 on a coarser checker (what the PNG's straight alpha is)."""
    i, j = np.meshgrid(np.arange(W), np.arange(H))
    rgba = np.empty((H, W, 4), np.float32)
    rgba[..., 0] = (i + 0.5) / W
    rgba[..., 1] = 1.0 - (j + 0.5) / H
    rgba[..., 2] = np.where((i + j) % 2 == 0, 0.9, 0.1)
    rgba[..., 3] = np.where((i // 4 + j // 4) % 2 == 0, 1.0, 0.5)
    return rgba


def write_image(tmp_path, kind):
    """The pattern as a file (`exr`, `hdr`: float, linear; `png`: 8-bit sRGB codes with
    straight alpha), loaded into Blender as a file image."""
    rgba = pattern()
    if kind == "png":
        from PIL import Image
        path = tmp_path / "env.png"
        Image.fromarray(np.round(rgba * 255).astype(np.uint8), "RGBA").save(path)
    else:
        # Float files: OpenEXR, or Radiance .hdr (RGBE, no alpha), the usual world maps.
        path = tmp_path / f"env.{kind}"
        img = bpy.data.images.new("envgen", W, H, alpha=True, float_buffer=True)
        # Blender's rows start at the bottom.
        img.pixels.foreach_set(rgba[::-1].ravel())
        img.filepath_raw = str(path)
        img.file_format = "OPEN_EXR" if kind == "exr" else "HDR"
        img.save()
        bpy.data.images.remove(img)
    return bpy.data.images.load(str(path))


def ball_scene():
    scene = new_scene(world=(0.0, 0.0, 0.0), strength=0.0)
    scene.render.resolution_x, scene.render.resolution_y = RES
    scene.view_settings.view_transform = "Standard"
    scene.cycles.samples = SPP
    scene.camera.data.lens = 50
    # Aimed at the ball's centre, which frames all of it.
    scene.camera.rotation_euler = (math.pi / 2 - math.atan2(2.0, 6.0), 0.0, 0.0)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1.3, location=(0, 0, 1), segments=64, ring_count=32)
    bpy.ops.object.shade_smooth()
    return scene, bpy.context.object


def env_material(ball, image, projection, interpolation, vector):
    """Emission ← Environment Texture ← (`vector(nt)`: a socket, or None for unlinked)."""
    mat = bpy.data.materials.new("Ball")
    mat.use_nodes = True
    ball.data.materials.append(mat)
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    emission = nt.nodes.new("ShaderNodeEmission")
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    env.image = image
    env.projection = projection
    env.interpolation = interpolation
    nt.links.new(env.outputs["Color"], emission.inputs["Color"])
    nt.links.new(emission.outputs[0], out.inputs["Surface"])
    source = vector(nt)
    if source is not None:
        nt.links.new(source, env.inputs["Vector"])


def mapped(output, kind="VECTOR", location=(0, 0, 0), rotation=(0, 0, 0), scale=(1, 1, 1)):
    """`output(nt)` through a Mapping node."""
    def build(nt):
        mapping = nt.nodes.new("ShaderNodeMapping")
        # Set while the type is POINT: VECTOR hides Location.
        mapping.inputs["Location"].default_value = location
        mapping.inputs["Rotation"].default_value = rotation
        mapping.inputs["Scale"].default_value = scale
        mapping.vector_type = kind
        nt.links.new(output(nt), mapping.inputs["Vector"])
        return mapping.outputs["Vector"]
    return build


def geometry(name):
    return lambda nt: nt.nodes.new("ShaderNodeNewGeometry").outputs[name]


def tex_coord(name):
    return lambda nt: nt.nodes.new("ShaderNodeTexCoord").outputs[name]


# (id, image kind, projection, interpolation, vector)
CASES = [
    # The seam (−x) turned to face the camera, the +z pole tipped towards it.
    ("normal-equirect-linear-exr", "exr", "EQUIRECTANGULAR", "Linear",
     mapped(geometry("Normal"), rotation=(0.5, 0.0, -math.pi / 2))),
    ("normal-equirect-linear-hdr", "hdr", "EQUIRECTANGULAR", "Linear",
     mapped(geometry("Normal"), kind="NORMAL", rotation=(0.2, 0.3, 1.0), scale=(1, 2, 1))),
    ("normal-equirect-closest-png", "png", "EQUIRECTANGULAR", "Closest",
     mapped(geometry("Normal"), rotation=(0.5, 0.0, -math.pi / 2))),
    ("texcoord-normal-mirrorball-closest-png", "png", "MIRROR_BALL", "Closest",
     mapped(tex_coord("Normal"), rotation=(0.3, 0.1, 0.4))),
    ("texcoord-normal-mirrorball-cubic-exr", "exr", "MIRROR_BALL", "Cubic",
     mapped(tex_coord("Normal"), rotation=(0.3, 0.1, 0.4))),
    ("position-equirect-cubic-exr", "exr", "EQUIRECTANGULAR", "Cubic",
     mapped(geometry("Position"), kind="POINT", location=(0, 0, -1), rotation=(0, 0, 2.5),
            scale=(1, 1, 0.6))),
    ("position-equirect-smart-png", "png", "EQUIRECTANGULAR", "Smart",
     mapped(geometry("Position"), kind="POINT", location=(0, 0, -1), rotation=(-0.8, 0, 0.3))),
    # Unlinked: the point's world position, seen from the origin below the ball.
    ("unlinked-equirect-linear-png", "png", "EQUIRECTANGULAR", "Linear", lambda nt: None),
    ("unlinked-mirrorball-linear-exr", "exr", "MIRROR_BALL", "Linear", lambda nt: None),
]


@pytest.mark.parametrize("kind,projection,interpolation,vector", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_environment_node_matches_cycles(raytracer, tmp_path, monkeypatch, kind, projection,
                                         interpolation, vector):
    monkeypatch.setattr(test_materials_vs_cycles, "SPP", SPP)
    scene, ball = ball_scene()
    env_material(ball, write_image(tmp_path, kind), projection, interpolation, vector)
    f, cycles, ours = render_pair(raytracer, tmp_path, scene, " TexEnvironment ")
    c, o = exr_pixels(cycles).mean(axis=(0, 1)), exr_pixels(ours).mean(axis=(0, 1))
    print(f"\n{kind} {projection} {interpolation}: FLIP {f:.4f}; mean Cycles {c.round(4)}, "
          f"ours {o.round(4)}, ratio {(o / c).round(4)}")
    assert f <= FLIP_MAX, f"FLIP {f:.4f}"
    assert np.all(np.abs(o / c - 1.0) < MEAN_TOL), f"mean {o} vs {c}"


def test_the_pole_blends_the_top_and_bottom_rows(raytracer, tmp_path, monkeypatch):
    """The +z pole turned to face the camera: Cycles wraps an environment's image in v too
    (REPEAT), so at the pole Linear mixes the top row (green 0.96) with the bottom one
    (0.04), and so must ours."""
    from bpy_extras.object_utils import world_to_camera_view
    from mathutils import Vector

    monkeypatch.setattr(test_materials_vs_cycles, "SPP", SPP)
    scene, ball = ball_scene()
    cam = scene.camera
    # The normal that faces the camera, turned onto +z about x.
    n = (cam.location - Vector((0, 0, 1))).normalized()
    turn = math.atan2(n.y, n.z)
    env_material(ball, write_image(tmp_path, "exr"), "EQUIRECTANGULAR", "Linear",
                 mapped(geometry("Normal"), rotation=(turn, 0.0, 0.0)))
    # The ray through the ball's centre meets the point whose normal faces the camera.
    at = world_to_camera_view(scene, cam, Vector((0, 0, 1)))
    x, y = int(at.x * RES[0]), int(at.y * RES[1])  # y from the bottom, as Blender's rows
    f, cycles, ours = render_pair(raytracer, tmp_path, scene, " TexEnvironment ")
    pole = [exr_pixels(p)[y - 1:y + 2, x - 1:x + 2].mean(axis=(0, 1)) for p in (cycles, ours)]
    print(f"\npole: FLIP {f:.4f}; Cycles {pole[0].round(4)}, ours {pole[1].round(4)}")
    assert f <= FLIP_MAX, f"FLIP {f:.4f}"
    assert pole[0][1] < 0.75, f"Cycles' pole is not wrapped: {pole[0]}"
    assert np.all(np.abs(pole[1] - pole[0]) < 0.02), f"pole {pole[1]} vs Cycles' {pole[0]}"
