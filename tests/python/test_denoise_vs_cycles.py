"""Denoising and the render passes against Cycles, same file, same samples.

The course scenes and two scenes built here (a mirror ball, a glass ball and a textured
floor under an area light; a rough metal and a checker-textured plane under a sun) are
rendered by Cycles and by the renderer from our export at 320x180, 16 spp, adaptive sampling
off, denoising on (Open Image Denoise with albedo and normal guides, Accurate prefilter:
Blender's defaults). Checked:
- the denoised picture against Cycles' denoised one by FLIP (at most 0.05), beside the noisy
  picture's FLIP against the same reference (denoising must not take ours further), and for
  the course scenes against `expected/TestN.png` too, where ours must be as close as Cycles'
  own 16-spp denoised render (within 0.005);
- the guide passes against Cycles' ("Denoising Albedo", "Denoising Normal" of the multilayer
  EXR): the image means within 1% (albedo, relative) and 0.01 (normal, absolute);
- the pass names of `--passes` are those of Blender's multilayer EXR.
The numbers go to target/test-output/denoise/results.md.
"""
import math
import sys

import bpy
import numpy as np
import OpenEXR
import pytest
from PIL import Image

from conftest import ROOT, SHARED, material, run
from test_materials_vs_cycles import flip

W, H = 320, 180
SPP = 16
OUT = ROOT / "target" / "test-output" / "denoise"
# Blender's names for the passes of a multilayer EXR, which `--passes` writes too.
PASSES = ["Combined", "Denoising Albedo", "Denoising Depth", "Denoising Normal", "Depth", "Noisy Image", "Normal",
          "Object Index"]


def prepare(scene):
    """Cycles on the CPU at the test's size and samples, denoised as Blender's defaults
    denoise, writing the guide and data passes."""
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = SPP
    scene.cycles.use_adaptive_sampling = False
    scene.cycles.use_denoising = True
    scene.cycles.denoiser = "OPENIMAGEDENOISE"
    scene.cycles.denoising_input_passes = "RGB_ALBEDO_NORMAL"
    scene.cycles.denoising_prefilter = "ACCURATE"
    scene.cycles.denoising_quality = "HIGH"
    scene.cycles.seed = 0
    scene.render.resolution_x, scene.render.resolution_y = W, H
    scene.render.resolution_percentage = 100
    scene.render.threads_mode, scene.render.threads = "FIXED", 2
    layer = scene.view_layers[0]
    layer.use_pass_z = layer.use_pass_normal = layer.use_pass_object_index = True
    layer.cycles.denoising_store_passes = True


def empty_world(color, location, tilt):
    """A new scene with a world of one colour and a camera at `location` looking `tilt`
    degrees down from the zenith."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    world = bpy.data.worlds.new("World")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (*color, 1)
    scene.world = world
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location, cam.rotation_euler = location, (math.radians(tilt), 0, 0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    return scene


def checker_floor(shader, socket, scale, **inputs):
    """A 12 m floor of `shader` whose `socket` a checker of `scale` feeds."""
    bpy.ops.mesh.primitive_plane_add(size=12)
    floor = material("Floor", shader, **inputs)
    nodes = floor.node_tree.nodes
    checker = nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = scale
    shader_node = next(n for n in nodes if n.type not in ("OUTPUT_MATERIAL", "TEX_CHECKER"))
    floor.node_tree.links.new(checker.outputs["Color"], shader_node.inputs[socket])
    bpy.context.object.data.materials.append(floor)


def mirror_glass():
    scene = empty_world((0.2, 0.25, 0.3), (0, -7, 2.5), 75)
    checker_floor("ShaderNodeBsdfDiffuse", "Color", 12.0)
    for x, mat in ((-1.6, material("Mirror", "ShaderNodeBsdfGlossy", Roughness=0.0)),
                   (0.0, material("Glass", "ShaderNodeBsdfGlass", Roughness=0.0, IOR=1.45)),
                   (1.6, material("Plastic", "ShaderNodeBsdfPrincipled",
                                  **{"Base Color": (0.7, 0.2, 0.1, 1), "Roughness": 0.3}))):
        bpy.ops.mesh.primitive_uv_sphere_add(radius=0.7, location=(x, 0, 0.7), segments=48, ring_count=24)
        bpy.ops.object.shade_smooth()
        bpy.context.object.data.materials.append(mat)
        bpy.context.object.pass_index = 3
    light = bpy.data.lights.new("Area", "AREA")
    light.energy, light.size = 400.0, 2.0
    obj = bpy.data.objects.new("Area", light)
    obj.location, obj.rotation_euler = (2, -2, 5), (math.radians(30), 0, math.radians(30))
    scene.collection.objects.link(obj)
    return scene


def metal_sun():
    scene = empty_world((0.05, 0.06, 0.08), (0, -6, 3), 65)
    checker_floor("ShaderNodeBsdfPrincipled", "Base Color", 8.0, Roughness=0.6)
    bpy.ops.mesh.primitive_torus_add(location=(0, 0, 0.6), major_radius=1.2, minor_radius=0.45)
    bpy.ops.object.shade_smooth()
    bpy.context.object.data.materials.append(material("Gold", "ShaderNodeBsdfPrincipled", Metallic=1.0,
                                                      Roughness=0.25, **{"Base Color": (0.9, 0.6, 0.2, 1)}))
    sun = bpy.data.lights.new("Sun", "SUN")
    sun.energy, sun.angle = 3.0, math.radians(5)
    obj = bpy.data.objects.new("Sun", sun)
    obj.rotation_euler = (math.radians(40), 0, math.radians(-30))
    scene.collection.objects.link(obj)
    return scene


def course(name):
    def load():
        bpy.ops.wm.open_mainfile(filepath=str(SHARED / "scenes" / "course" / f"{name}.blend"))
        return bpy.context.scene
    return load


SCENES = {"Test1": course("Test1"), "Test2": course("Test2"), "Test3": course("Test3"),
          "mirror_glass": mirror_glass, "metal_sun": metal_sun}


def channels(path):
    """The channels of an EXR as arrays (RGB(A) groups together, as OpenEXR reads them),
    keyed by name without the view layer, from all its parts (Blender writes one part, or
    one per pass)."""
    parts = OpenEXR.File(str(path)).parts
    return {k.split(".", 1)[1]: v.pixels for part in parts for k, v in part.channels.items()}


def vector(ch, name):
    return np.stack([ch[f"{name}.{c}"] for c in "XYZ"], -1)


def png(path):
    return np.asarray(Image.open(path).convert("RGB"), np.float32) / 255


def cycles_render(scene, tmp):
    """Cycles' denoised and noisy pictures (PNG through the file's view) and its passes."""
    scene.render.image_settings.file_format = "OPEN_EXR"
    scene.render.image_settings.media_type = "MULTI_LAYER_IMAGE"
    scene.render.image_settings.color_depth = "32"
    scene.render.filepath = str(tmp / "cycles.exr")
    bpy.ops.render.render(write_still=True)
    scene.render.image_settings.media_type = "IMAGE"
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_depth = "8"
    bpy.data.images["Render Result"].save_render(str(tmp / "cycles.png"), scene=scene)
    scene.cycles.use_denoising = False
    bpy.ops.render.render()
    bpy.data.images["Render Result"].save_render(str(tmp / "cycles-noisy.png"), scene=scene)
    scene.cycles.use_denoising = True
    return channels(tmp / "cycles.exr")


@pytest.fixture(scope="module")
def results():
    rows = []
    yield rows
    OUT.mkdir(parents=True, exist_ok=True)
    lines = ["| scene | FLIP ours noisy vs Cycles denoised | ours denoised vs Cycles denoised | "
             "Cycles noisy vs Cycles denoised | ours denoised vs expected | Cycles denoised vs expected | "
             "albedo mean error | normal mean error |", "|---|---|---|---|---|---|---|---|"]
    lines += ["| " + " | ".join(str(v) for v in row) + " |" for row in rows]
    (OUT / "results.md").write_text("\n".join(lines) + "\n")


RENDERS = {}


def renders(name, raytracer, tmp_path):
    """Both renderers' pictures and passes of scene `name`, made once for the module's tests:
    Cycles' passes, ours, and the FLIPs against Cycles' denoised picture (and the course's
    expected image)."""
    if name in RENDERS:
        return RENDERS[name]
    scene = SCENES[name]()
    prepare(scene)
    blend = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    theirs = cycles_render(scene, tmp_path)
    text = tmp_path / "scene.txt"
    run([sys.executable, ROOT / "blender" / "export_cli.py", blend, text])
    assert "denoising 1" in text.read_text().splitlines(), "the export asks for denoising"
    common = [raytracer, "render", text, "--integrator", "path", "--spp", SPP, "--quiet"]
    run(common + ["-o", tmp_path / "ours.png"])
    run(common + ["-o", tmp_path / "ours-noisy.png", "--no-denoise"])
    run(common + ["-o", tmp_path / "ours.exr", "--passes"])
    cyc = tmp_path / "cycles.png"
    flips = {k: flip(raytracer, cyc, tmp_path / f"{k}.png") for k in ("ours-noisy", "ours", "cycles-noisy")}
    if name.startswith("Test"):
        expected = Image.open(SHARED / "scenes" / "course" / "expected" / f"{name}.png").convert("RGB")
        expected.resize((W, H), Image.BOX).save(tmp_path / "expected.png")
        for k in ("ours", "cycles"):
            flips[f"{k} vs expected"] = flip(raytracer, tmp_path / "expected.png", tmp_path / f"{k}.png")
    RENDERS[name] = (theirs, channels(tmp_path / "ours.exr"), flips)
    return RENDERS[name]


@pytest.mark.parametrize("name", SCENES)
def test_denoised_like_cycles(name, raytracer, tmp_path, results):
    theirs, ours, f = renders(name, raytracer, tmp_path)
    albedo_error, normal_error = guide_errors(theirs, ours)
    results.append([name, *(round(f[k], 4) if k in f else "" for k in
                            ("ours-noisy", "ours", "cycles-noisy", "ours vs expected", "cycles vs expected")),
                    round(albedo_error, 4), round(normal_error, 4)])
    # Where our picture differs from Cycles' beyond noise (Test3's highlights on its bumps),
    # denoising cannot bring it closer; it must not take it further.
    assert f["ours"] <= f["ours-noisy"] + 0.002, f"{name}: denoised FLIP {f['ours']:.4f}, noisy {f['ours-noisy']:.4f}"
    assert f["ours"] <= 0.05, f"{name}: denoised FLIP {f['ours']:.4f} against Cycles' denoised"
    if name.startswith("Test"):
        # As close to the course's picture as Cycles' own 16-spp denoised render is.
        assert f["ours vs expected"] <= f["cycles vs expected"] + 0.005, f


def guide_errors(theirs, ours):
    """The largest relative error of the albedo's channel means, and the largest absolute
    error of the Denoising Normal's component means."""
    albedo_ours, albedo_cyc = ours["Denoising Albedo"][..., :3], theirs["Denoising Albedo"][..., :3]
    mean_ours, mean_cyc = albedo_ours.mean(axis=(0, 1)), albedo_cyc.mean(axis=(0, 1))
    albedo = np.abs(mean_ours / np.maximum(mean_cyc, 1e-6) - 1).max()
    normal = np.abs(vector(ours, "Denoising Normal").mean(axis=(0, 1))
                    - vector(theirs, "Denoising Normal").mean(axis=(0, 1))).max()
    return float(albedo), float(normal)


# The rough Principled floor's albedo is 3.4% bright: Cycles estimates its specular
# layer's albedo from a table of generalized-Schlick Fresnel (`ggx_gen_schlick_ior_s`)
# that ours approximates by the ratio of single-scatter albedos. Strict: the day it
# passes, this mark must go.
GUIDES_KNOWN = {"metal_sun": "a rough Principled layer's specular albedo estimate differs from Cycles' table"}


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.xfail(reason=GUIDES_KNOWN[n], strict=True))
                                  if n in GUIDES_KNOWN else n for n in SCENES])
def test_guides_like_cycles(name, raytracer, tmp_path):
    theirs, ours, _ = renders(name, raytracer, tmp_path)
    assert sorted({k.split(".")[0] for k in theirs}) == PASSES, "Blender's passes are these"
    assert sorted({k.split(".")[0] for k in ours}) == PASSES, "--passes writes them, named as Blender names them"
    albedo_error, normal_error = guide_errors(theirs, ours)
    assert albedo_error <= 0.01, f"{name}: albedo means off by {albedo_error:.2%}"
    assert normal_error <= 0.01, f"{name}: Denoising Normal mean off by {normal_error:.4f}"
