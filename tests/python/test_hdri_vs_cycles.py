"""HDRI worlds against Cycles: the balls of test_world_vs_cycles lit by an Environment
Texture whose image the test writes as an OpenEXR: a dim sky with a small bright disc (a sun
in the map, which only importance sampling finds without fireflies), a coloured gradient,
and a checker of values from 0.01 to 1000; also turned by a Mapping node and as a mirror
ball. Both renderers at 256 spp: the PNGs within FLIP 0.03, the linear means within 1%.
"""
import math

import bpy
import numpy as np
import pytest

from test_holdout_vs_cycles import rgba_pixels
from test_materials_vs_cycles import render_pair
from test_path_vs_cycles import exr_pixels
from test_world_vs_cycles import FLIP_MAX, MEAN_TOLERANCE, background, balls_scene, world_tree

W, H = 256, 128


def lat_long():
    """Each texel's direction's longitude (u, 0..1) and height z (rows top first)."""
    i, j = np.meshgrid(np.arange(W), np.arange(H))
    u = (i + 0.5) / W
    v = 1.0 - (j + 0.5) / H  # 1 at the top row: +Z
    return u, np.cos(math.pi - math.pi * v)


def disc_map():
    """0.05 everywhere, a disc 3 degrees across at 40 degrees elevation of radiance 3000
    (about the irradiance of a strength-2 sun)."""
    rgb = np.full((H, W, 3), 0.05, np.float32)
    u, z = lat_long()
    phi = math.pi - 2 * math.pi * u
    d = np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], -1)
    sun = np.array([math.cos(math.radians(40)) * math.cos(0.6), math.cos(math.radians(40)) * math.sin(0.6),
                    math.sin(math.radians(40))])
    inside = d @ sun > math.cos(math.radians(1.5))
    rgb[inside] = (3000.0, 2800.0, 2500.0)
    assert inside.sum() >= 4, "the disc covers a few texels"
    return rgb


def gradient_map():
    """Red around the horizon's longitudes, blue rising overhead, green below."""
    u, z = lat_long()
    return np.stack([0.2 + 1.5 * u * (1 - np.abs(z)), 0.1 + 0.8 * np.clip(-z, 0, 1),
                     0.2 + 2.0 * np.clip(z, 0, 1)], -1).astype(np.float32)


def checker_map():
    """16 x 8 cells whose values run from 0.01 to 1000 (log-spaced, shuffled so bright and
    dark cells sit side by side)."""
    values = np.geomspace(0.01, 1000.0, 128)
    np.random.default_rng(7).shuffle(values)
    cells = values.reshape(8, 16)
    grey = np.kron(cells, np.ones((H // 8, W // 16)))
    return np.stack([grey, grey * 0.9, grey * 0.8], -1).astype(np.float32)


def write_exr(tmp_path, rgb):
    path = tmp_path / "world.exr"
    img = bpy.data.images.new("worldgen", W, H, alpha=True, float_buffer=True)
    rgba = np.concatenate([rgb, np.ones((H, W, 1), np.float32)], -1)
    img.pixels.foreach_set(rgba[::-1].ravel())  # Blender's rows start at the bottom
    img.filepath_raw = str(path)
    img.file_format = "OPEN_EXR"
    img.save()
    bpy.data.images.remove(img)
    return bpy.data.images.load(str(path))


def hdri_world(scene, image, strength=1.0, projection="EQUIRECTANGULAR", rotation=None):
    nt, out = world_tree(scene)
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    env.image = image
    env.image.colorspace_settings.name = "Linear Rec.709"
    env.projection = projection
    bg = background(nt, strength=strength)
    nt.links.new(env.outputs["Color"], bg.inputs["Color"])
    nt.links.new(bg.outputs[0], out.inputs["Surface"])
    if rotation is not None:
        coords = nt.nodes.new("ShaderNodeTexCoord")
        mapping = nt.nodes.new("ShaderNodeMapping")
        mapping.inputs["Rotation"].default_value = rotation
        nt.links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
        nt.links.new(mapping.outputs["Vector"], env.inputs["Vector"])


CASES = {
    "disc": (disc_map, {"strength": 1.0}),
    "gradient": (gradient_map, {"strength": 1.0}),
    "checker": (checker_map, {"strength": 0.02}),
    "disc-rotated": (disc_map, {"rotation": (0.0, 0.0, math.radians(100))}),
    "gradient-mirror-ball": (gradient_map, {"projection": "MIRROR_BALL"}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_hdri_world_lights_as_in_cycles(raytracer, tmp_path, case):
    make, options = CASES[case]
    scene = balls_scene()
    hdri_world(scene, write_exr(tmp_path, make()), **options)
    f, cycles, ours = render_pair(raytracer, tmp_path, scene, " TexEnvironment ")
    c, o = exr_pixels(cycles).mean(axis=(0, 1)), exr_pixels(ours).mean(axis=(0, 1))
    print(f"\n{case}: FLIP {f:.4f}; mean Cycles {c.round(4)}, ours {o.round(4)}")
    assert "world_nodes" in (tmp_path / "scene.txt").read_text()
    assert f <= FLIP_MAX, f"{case}: FLIP {f:.4f}"
    assert abs(o.mean() / c.mean() - 1.0) < MEAN_TOLERANCE, f"{case}: mean {o} vs {c}"


def test_a_transparent_film_hides_the_hdri_but_keeps_its_light(raytracer, tmp_path):
    """Film > Transparent: camera rays that meet the world leave alpha 0, while the world
    still lights the scene, as in Cycles (RGBA compared, alpha within 0.005)."""
    scene = balls_scene()
    hdri_world(scene, write_exr(tmp_path, gradient_map()))
    scene.render.film_transparent = True
    f, cycles, ours = render_pair(raytracer, tmp_path, scene, " TexEnvironment ", rgba=True)
    c, o = rgba_pixels(cycles), rgba_pixels(ours)
    alpha = np.abs(c[..., 3] - o[..., 3]).mean()
    print(f"\ntransparent film: FLIP {f:.4f}; mean Cycles {c.mean(axis=(0, 1)).round(4)}, "
          f"ours {o.mean(axis=(0, 1)).round(4)}, alpha error {alpha:.4f}")
    assert (c[..., 3] < 0.01).mean() > 0.2, "the world fills part of the frame"
    assert alpha < 0.005
    assert f <= FLIP_MAX, f"FLIP {f:.4f}"
    assert abs(o[..., :3].mean() / c[..., :3].mean() - 1.0) < MEAN_TOLERANCE

