"""The Sky Texture node against Cycles, in a surface graph: the camera sits at the centre of
a large sphere whose material is an Emission of a Sky Texture read along the view ray
(the normalized Position, the camera being at the centre), so each pixel shows the sky in one direction. Each model (Multiple and Single
Scattering, Preetham, Hosek–Wilkie), a couple of Sun elevations, the atmosphere varied once,
and the Sun disc seen through a long lens. Both renderers at 32 spp (emission only): the
PNGs through the Standard view must agree within FLIP 0.03 and the linear means within 1%;
in the disc cases the disc's own mean radiance too.
"""
import math
import re
import sys

import bpy
import numpy as np
import pytest

from conftest import ROOT, run
from test_materials_vs_cycles import render_pair as materials_pair
from test_path_vs_cycles import exr_pixels, new_scene

SPP = 32
RES = (96, 72)
FLIP_MAX = 0.03
MEAN_TOL = 0.01


def flip(raytracer, ref_png, test_png):
    out = run([raytracer, "compare", ref_png, test_png]).stdout
    return float(re.search(r"^FLIP\s+([-+0-9.eE]+)", out, re.M).group(1))


def sky_scene(settings, look_elevation, look_rotation=0.0, lens=18.0, exposure=0.0):
    """The sphere around the camera with the sky of `settings` (node properties), the camera
    looking `look_elevation` degrees above the horizon towards azimuth `look_rotation`
    (degrees from +y towards −x)."""
    scene = new_scene()
    scene.cycles.samples = SPP
    scene.render.resolution_x, scene.render.resolution_y = RES
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.exposure = exposure
    cam = scene.camera
    cam.location = (0, 0, 0)
    cam.rotation_euler = (math.radians(90 + look_elevation), 0, math.radians(look_rotation))
    cam.data.lens = lens
    cam.data.clip_end = 1000
    bpy.ops.mesh.primitive_uv_sphere_add(radius=100, location=(0, 0, 0), segments=128, ring_count=64)
    mat = bpy.data.materials.new("Sky")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    emission = nt.nodes.new("ShaderNodeEmission")
    sky = nt.nodes.new("ShaderNodeTexSky")
    for k, v in settings.items():
        setattr(sky, k, v)
    geometry = nt.nodes.new("ShaderNodeNewGeometry")
    # The camera is at the centre: the point's direction is the view ray's.
    direction = nt.nodes.new("ShaderNodeVectorMath")
    direction.operation = "NORMALIZE"
    nt.links.new(geometry.outputs["Position"], direction.inputs[0])
    # By index: after some settings change, Blender 5.0 no longer finds the socket by name.
    nt.links.new(direction.outputs["Vector"], sky.inputs[0])
    nt.links.new(sky.outputs["Color"], emission.inputs["Color"])
    nt.links.new(emission.outputs[0], out.inputs["Surface"])
    bpy.context.object.data.materials.append(mat)
    return scene


def render_pair(raytracer, tmp_path, scene):
    """FLIP of the two PNGs and both linear EXRs' pixels, at this file's SPP."""
    f, cycles, ours = materials_pair(raytracer, tmp_path, scene, "TexSky", spp=SPP)
    return f, exr_pixels(cycles), exr_pixels(ours)


DEG = math.pi / 180.0
# name: (node settings, camera elevation, lens, exposure: the sky's mean about 1 in the PNG)
WIDE = {
    "multiple-15": ({"sky_type": "MULTIPLE_SCATTERING", "sun_disc": False, "sun_elevation": 15 * DEG}, 20, 18, -3),
    "multiple-3": ({"sky_type": "MULTIPLE_SCATTERING", "sun_disc": False, "sun_elevation": 3 * DEG}, 20, 18, -2),
    "multiple-atmosphere": ({"sky_type": "MULTIPLE_SCATTERING", "sun_disc": False, "sun_elevation": 25 * DEG,
                             "sun_rotation": 30 * DEG, "altitude": 2000.0, "air_density": 2.0,
                             "aerosol_density": 0.4, "ozone_density": 3.0}, 20, 18, -3),
    # Past the zenith: Cycles wraps it to 10° with the Sun turned half round.
    "multiple-wrapped": ({"sky_type": "MULTIPLE_SCATTERING", "sun_disc": False, "sun_elevation": 170 * DEG,
                          "sun_rotation": 200 * DEG}, 20, 18, -2),
    "single-15": ({"sky_type": "SINGLE_SCATTERING", "sun_disc": False, "sun_elevation": 15 * DEG}, 20, 18, -3),
    "single-4": ({"sky_type": "SINGLE_SCATTERING", "sun_disc": False, "sun_elevation": 4 * DEG,
                  "sun_rotation": -20 * DEG}, 20, 18, -2),
    "preetham": ({"sky_type": "PREETHAM", "sun_direction": (0.0, 0.9, 0.35), "turbidity": 2.2}, 20, 18, -1),
    "preetham-hazy": ({"sky_type": "PREETHAM", "sun_direction": (0.4, 0.7, 0.6), "turbidity": 5.0}, 20, 18, -1),
    "hosek": ({"sky_type": "HOSEK_WILKIE", "sun_direction": (0.0, 0.9, 0.35), "turbidity": 2.2,
               "ground_albedo": 0.3}, 20, 18, 1.5),
    "hosek-hazy": ({"sky_type": "HOSEK_WILKIE", "sun_direction": (0.4, 0.7, 0.6), "turbidity": 6.5,
                    "ground_albedo": 0.8}, 20, 18, 1),
}
# With its Sun disc on, Blender 5.0 hides the Sky's Vector and Cycles reads Generated
# coordinates instead, even on a surface: the sphere's g = (u + 1)/2 (u its unit direction),
# which the kernel takes as a direction as it is. It is a unit vector pointing at the Sun
# where g·(1, 1, 1) = 3/2: so the Sun is put at (a, a, b) with 2a + b = 3/2 (elevation 65°,
# rotation 45°), and the camera looks along u = 2g − 1 there through a longer lens (the disc
# some 14 pixels across), the sky around it dimmed by the exposure the disc needs.
SUN_A = (6 - math.sqrt(6)) / 12
SUN_B = 1.5 - 2 * SUN_A
DISC_SUN = {"sun_elevation": math.asin(SUN_B), "sun_rotation": 45 * DEG, "sun_size": 1.5 * DEG}
DISC_LOOK = math.degrees(math.asin(2 * SUN_B - 1))
DISC = {
    "multiple-disc": ({"sky_type": "MULTIPLE_SCATTERING", **DISC_SUN}, DISC_LOOK, 100, -12),
    "single-disc": ({"sky_type": "SINGLE_SCATTERING", **DISC_SUN}, DISC_LOOK, 100, -12),
}


@pytest.mark.parametrize("name", list(WIDE))
def test_sky_matches_cycles(raytracer, tmp_path, name):
    settings, elevation, lens, exposure = WIDE[name]
    scene = sky_scene(settings, elevation, lens=lens, exposure=exposure)
    f, cyc, ours = render_pair(raytracer, tmp_path, scene)
    cm, om = cyc.mean(axis=(0, 1)), ours.mean(axis=(0, 1))
    print(f"{name}: FLIP {f:.4f}, mean cycles {cm}, ours {om}")
    assert f <= FLIP_MAX, f"{name}: FLIP {f}"
    assert np.allclose(om, cm, rtol=MEAN_TOL, atol=1e-4), f"{name}: means {om} vs Cycles {cm}"


@pytest.mark.parametrize("name", list(DISC))
def test_sun_disc_matches_cycles(raytracer, tmp_path, name):
    settings, elevation, lens, exposure = DISC[name]
    scene = sky_scene(settings, elevation, look_rotation=135, lens=lens, exposure=exposure)
    f, cyc, ours = render_pair(raytracer, tmp_path, scene)
    disc = cyc.mean(axis=2) > 100 * np.median(cyc.mean(axis=2))
    assert disc.sum() >= 9, "the disc covers some pixels"
    cm, om = cyc.mean(axis=(0, 1)), ours.mean(axis=(0, 1))
    cd, od = cyc[disc].mean(axis=0), ours[disc].mean(axis=0)
    print(f"{name}: FLIP {f:.4f}, mean cycles {cm}, ours {om}; disc cycles {cd}, ours {od}")
    assert f <= FLIP_MAX, f"{name}: FLIP {f}"
    assert np.allclose(om, cm, rtol=MEAN_TOL), f"{name}: means {om} vs Cycles {cm}"
    assert np.allclose(od, cd, rtol=MEAN_TOL), f"{name}: disc {od} vs Cycles {cd}"
