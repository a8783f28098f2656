"""Render round trip (issue 4): export -> our render -> compare with a Cycles render.

For a small scene built with bpy (primitives, a mesh, point/sun/area lights, diffuse and
glossy materials) and for the course scenes Test1-3, the test exports with ``export_cli.py``,
renders with our normals and Whitted integrators at 160x90, renders Cycles
(``cycles_reference.py --width 160 --samples 32``) and compares:

* silhouette IoU: mask = pixels differing from the top-left (background) pixel by more than
  3/255; our normals render against Cycles' render;
* FLIP (``raytracer compare``): our Whitted render against Cycles'.

For the course scenes also against ``expected/TestN.png`` (Cycles, 1920x1080, AgX): normals IoU
at 480x270 (the expected mask reduced by majority vote of 4x4 blocks, as tests/silhouette.rs)
and Whitted FLIP at 960x540, 16 spp, against the issue's targets. A target that is not met is
printed as a gap and the measured value is asserted with a margin instead (see KNOWN_GAPS).

Thresholds, set from the values measured when the test was written (Dec 2026) plus a margin
for noise and renderer changes; the measured values are in the comments.
"""
import math
import os

import pytest
from conftest import bpy, empty_scene

import render_util as ru

SMALL = (160, 90)

# 160x90, our normals vs Cycles 32 spp: a 160-pixel-wide mask has many edge pixels, and
# Cycles anti-aliases its edges where ours (1 spp) does not.
IOU_160 = {"Built": 0.965, "Test1": 0.95, "Test2": 0.95, "Test3": 0.95}
#            measured:  Built 0.9862, Test1 0.9665, Test2 0.9781, Test3 0.9651
# 160x90, our Whitted (1 spp) vs Cycles 32 spp
FLIP_160 = {"Built": 0.165, "Test1": 0.085, "Test2": 0.14, "Test3": 0.09}
#            measured:  Built 0.1374, Test1 0.0610, Test2 0.1010, Test3 0.0611
#            (earlier renderer builds the same day: Built 0.1245, Test1 0.0587, Test2 0.1438,
#            Test3 0.0728)
# (Built: Whitted renders the rough glossy sphere and Suzanne as sharp mirrors of the dark
# background, where Cycles blurs the lit floor into them; the largest part of its FLIP.)

# against expected/TestN.png, the targets
IOU_TARGET = 0.98  # measured at 480x270: Test1 0.9962, Test2 0.9967, Test3 0.9982
FLIP_TARGET = {"Test1": 0.08, "Test2": 0.12, "Test3": 0.15}
#               measured at 960x540 16 spp: Test1 0.0591, Test2 0.1136, Test3 0.0571
# Targets not met: {scene: (measured, allowed)}; none since the renderer of 00:18 UTC (before
# it, Test2 measured 0.1365: whole cube tops blown to white). Test2's remaining error is mostly
# its cube UVs (test_analytic_cube_keeps_mesh_uvs): with the cubes exported as meshes it
# measures 0.0844 instead of 0.1136.
KNOWN_GAPS = {}
COURSE = ["Test1", "Test2", "Test3"]


# ---- the built scene ----

def _material(name, kind, color, roughness=0.0):
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True  # always on (and deprecated) in 5.0
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    for n in list(nodes):
        nodes.remove(n)
    out = nodes.new("ShaderNodeOutputMaterial")
    if kind == "diffuse":
        bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    else:
        try:
            bsdf = nodes.new("ShaderNodeBsdfAnisotropic")  # "Glossy BSDF" since 4.0
        except RuntimeError:
            bsdf = nodes.new("ShaderNodeBsdfGlossy")
    bsdf.inputs["Color"].default_value = (*color, 1.0)
    bsdf.inputs["Roughness"].default_value = roughness
    links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return mat


def build_scene(blend_path):
    scene = empty_scene()
    m = bpy.ops.mesh
    specs = [
        (m.primitive_plane_add, "Plane", dict(size=14.0), (0, 0, 0), (0, 0, 0),
         _material("Floor", "diffuse", (0.6, 0.6, 0.6))),
        (m.primitive_uv_sphere_add, "Sphere", dict(radius=1.0), (-2.6, 0.3, 1.0), (0, 0, 0),
         _material("Gloss", "glossy", (0.9, 0.8, 0.6), 0.2)),
        (m.primitive_cube_add, "Cube", dict(size=1.4), (0.0, 1.2, 0.7), (0, 0, 0.5),
         _material("Red", "diffuse", (0.8, 0.1, 0.08))),
        (m.primitive_cylinder_add, "Cylinder", dict(radius=0.6, depth=1.6), (2.6, 0.6, 0.8),
         (0, 0, 0), _material("Blue", "diffuse", (0.1, 0.2, 0.8))),
        (m.primitive_monkey_add, "Suzanne", dict(size=1.4), (0.4, -1.3, 0.75),
         (-0.4, 0, 0.3), _material("Mirrorish", "glossy", (0.3, 0.8, 0.3), 0.35)),
    ]
    for op, name, kw, loc, rot, mat in specs:
        op(location=loc, rotation=rot, **kw)
        ob = bpy.context.active_object
        ob.name = name
        ob.data.materials.append(mat)
        if name == "Suzanne":
            ob.modifiers.new("subsurf", "SUBSURF").levels = 1
            for p in ob.data.polygons:
                p.use_smooth = True
    for kind, loc, energy in (("POINT", (3.0, -3.0, 4.0), 600.0), ("SUN", (0, 0, 10), 2.0),
                              ("AREA", (-3.0, -2.0, 5.0), 300.0)):
        data = bpy.data.lights.new(kind.title(), kind)
        data.energy = energy
        if kind == "AREA":
            data.size = 1.5
        ob = bpy.data.objects.new(kind.title(), data)
        ob.location = loc
        ob.rotation_euler = (0.5, -0.3, 0.0) if kind != "POINT" else (0, 0, 0)
        scene.collection.objects.link(ob)
    world = bpy.data.worlds.new("World")
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True
    bg = world.node_tree.nodes.get("Background")
    bg.inputs["Color"].default_value = (0.05, 0.05, 0.06, 1.0)
    bg.inputs["Strength"].default_value = 1.0
    scene.world = world
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location, cam.rotation_euler = (0.0, -10.0, 4.2), (math.radians(72), 0, 0)
    cam.data.lens = 40
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = 1920, 1080
    bpy.ops.wm.save_as_mainfile(filepath=str(blend_path))


# ---- rendering, once per scene ----

def _render_set(blend, out_dir, name, course):
    out = {}
    txt = os.path.join(out_dir, f"{name}.txt")
    out["warnings"] = ru.export_blend(blend, txt, "--primitives", "analytic")
    out["txt"] = txt
    out["cycles160"] = ru.cycles(blend, os.path.join(out_dir, f"{name}-cycles160.png"),
                                 width=SMALL[0], samples=32)
    out["normals160"] = ru.render(txt, os.path.join(out_dir, f"{name}-normals160.png"), SMALL,
                                  integrator="normals")
    out["whitted160"] = ru.render(txt, os.path.join(out_dir, f"{name}-whitted160.png"), SMALL)
    if course:
        out["normals480"] = ru.render(txt, os.path.join(out_dir, f"{name}-normals480.png"),
                                      (480, 270), integrator="normals")
        out["whitted960"] = ru.render(txt, os.path.join(out_dir, f"{name}-whitted960.png"),
                                      (960, 540), spp=16)
    return out


@pytest.fixture(scope="module")
def out_dir(tmp_path_factory):
    ru.need_raytracer()
    return str(tmp_path_factory.mktemp("roundtrip"))


@pytest.fixture(scope="module")
def built(out_dir):
    blend = os.path.join(out_dir, "Built.blend")
    build_scene(blend)
    return _render_set(blend, out_dir, "Built", course=False)


_course_cache = {}


@pytest.fixture(params=COURSE)
def course(request, out_dir):
    name = request.param
    if name not in _course_cache:
        blend = os.path.join(ru.COURSE, f"{name}.blend")
        _course_cache[name] = _render_set(blend, out_dir, name, course=True)
    return name, _course_cache[name]


def _vs_cycles(name, r):
    ours = ru.mask(ru.load_rgb8(r["normals160"]))
    ref = ru.mask(ru.load_rgb8(r["cycles160"]))
    score = ru.iou(ours, ref)
    f = ru.compare(r["cycles160"], r["whitted160"])
    print(f"\n{name} 160x90 vs Cycles 32 spp: silhouette IoU {score:.4f} (ours {ours.sum()} px, "
          f"Cycles {ref.sum()} px); Whitted FLIP {f['FLIP']:.4f} PSNR {f['PSNR']:.2f} dB "
          f"SSIM {f['SSIM']:.4f}; export warnings {len(r['warnings'])}")
    return score, f["FLIP"]


def test_built_scene_vs_cycles(built):
    score, flip = _vs_cycles("Built", built)
    assert built["warnings"] == [], built["warnings"]
    assert score >= IOU_160["Built"]
    assert flip <= FLIP_160["Built"]


def test_course_vs_cycles(course):
    name, r = course
    score, flip = _vs_cycles(name, r)
    assert score >= IOU_160[name]
    assert flip <= FLIP_160[name]


def test_course_vs_expected(course):
    name, r = course
    exp_path = os.path.join(ru.EXPECTED, f"{name}.png")
    ours = ru.mask(ru.load_rgb8(r["normals480"]))
    ref = ru.block_majority(ru.mask(ru.load_rgb8(exp_path)), 480, 270)
    score = ru.iou(ours, ref)
    f = ru.compare(exp_path, r["whitted960"])
    target = FLIP_TARGET[name]
    print(f"\n{name} vs expected/{name}.png: normals IoU 480x270 {score:.4f} (target "
          f">= {IOU_TARGET}); Whitted 960x540 16 spp FLIP {f['FLIP']:.4f} (target <= {target}) "
          f"PSNR {f['PSNR']:.2f} dB SSIM {f['SSIM']:.4f}")
    assert score >= IOU_TARGET
    if f["FLIP"] <= target:
        return
    recorded, allowed = KNOWN_GAPS.get(name, (None, target))
    print(f"GAP: {name} Whitted FLIP {f['FLIP']:.4f} misses the issue's target {target} by "
          f"{f['FLIP'] - target:.4f} (recorded {recorded}; allowed up to {allowed})")
    assert f["FLIP"] <= allowed, f"{name}: FLIP {f['FLIP']:.4f} > {allowed} (target {target})"


# ---- a cube whose UVs are not Blender's default unwrap ----

def _textured_cube_scene(blend_path, name, texture):
    """One cube with the whole texture on every face (Test2's cubes), a sun, a camera."""
    scene = empty_scene()
    bpy.ops.mesh.primitive_cube_add(size=2.0, rotation=(0.3, 0.2, 0.6))
    ob = bpy.context.active_object
    ob.name = ob.data.name = name
    uv = ob.data.uv_layers.active.data
    for poly in ob.data.polygons:
        for li, corner in zip(poly.loop_indices, ((0, 0), (1, 0), (1, 1), (0, 1))):
            uv[li].uv = corner
    mat = bpy.data.materials.new("Tex")
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = bpy.data.images.load(texture)
    links.new(tex.outputs["Color"], nodes["Principled BSDF"].inputs["Base Color"])
    ob.data.materials.append(mat)
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    sun.rotation_euler = (0.6, 0.4, 0.0)
    scene.collection.objects.link(sun)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location, cam.rotation_euler = (0.0, -6.0, 2.0), (math.radians(73), 0, 0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = 1920, 1080
    bpy.ops.wm.save_as_mainfile(filepath=str(blend_path))


def test_analytic_cube_keeps_mesh_uvs(out_dir):
    texture = os.path.join(ru.COURSE, "tex2.jpg")
    renders = {}
    for name in ("Cube", "Box"):  # "Box": no primitive word, exported as a mesh
        blend = os.path.join(out_dir, f"uv-{name}.blend")
        _textured_cube_scene(blend, name, texture)
        txt = os.path.join(out_dir, f"uv-{name}.txt")
        ru.export_blend(blend, txt, "--primitives", "analytic")
        # "Cube" stays an analytic cube and carries its own UVs (the whole texture on every
        # face, like Test2's) in `face_uvs`; "Box" is a mesh: both must texture alike.
        lines = open(txt, encoding="utf-8").read().splitlines()
        assert ("CUBES 1" if name == "Cube" else "MESHES 1") in lines
        assert ("face_uvs 6" in lines) == (name == "Cube")
        renders[name] = ru.render(txt, os.path.join(out_dir, f"uv-{name}.png"), (320, 180),
                                  spp=4)
    f = ru.compare(renders["Box"], renders["Cube"])
    print(f"\nper-face-UV cube: analytic CUBES vs MESHES render FLIP {f['FLIP']:.4f} "
          f"PSNR {f['PSNR']:.2f} dB")
    assert f["FLIP"] <= 0.02
