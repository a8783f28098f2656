"""Geometry round trip against Blender's own ray caster (issue 4).

The test builds a scene with bpy (every primitive with a seeded random non-uniform scale and
rotation, a mirrored object, a mesh with a modifier, two instances of a collection, a bevelled
Bezier curve, every light type, two cameras), exports it with ``export_cli.py`` and casts the
same rays with Blender's ``scene.ray_cast`` and with ``raytracer probe`` on the export: a
120x68 grid through the scene camera plus random rays from points around the scene.

Blender intersects the tessellated meshes, we intersect the exact analytic primitives, so
distances agree only to the tessellation error. For Blender's default tessellations, in object
space (before the object's scale; the world bound multiplies by the largest |scale|):

* UV sphere, 32 segments x 16 rings, radius r: a quad spans pi/16 in longitude and latitude,
  its centre lies r cos^2(pi/32) from the centre: delta = r (1 - cos^2(pi/32)) = 0.0096 r
  (an edge midpoint alone: r (1 - cos(pi/32)) = 0.0048 r).
* Torus, 48 x 12 segments, R = 1, r = 0.25: delta <= r (1 - cos(pi/12)) + (R + r)(1 - cos(pi/48))
  = 0.0085 + 0.0027 = 0.0112.
* Cylinder and cone, 32 vertices, radius r: delta = r (1 - cos(pi/32)) = 0.0048 r (caps exact).
* Cube, plane and every triangle mesh (the modifier mesh, the curve, the instanced ico
  sphere): both sides intersect the same triangles, delta = 0 up to float32 rounding.

Normals: Blender reports the flat facet normal, we the exact one. In object space a facet's
normal is off by at most the angle from its centre to its corners: sqrt(2) pi/32 = 8.0 deg on
the UV sphere, sqrt((pi/12)^2 + (pi/48)^2) = 15.5 deg on the torus, pi/32 = 5.6 deg around
cylinders and cones (plus the cone's slope: the same). A linear map with singular values
s_max >= s_min changes an angle b to at most atan((s_max/s_min) tan b). Triangle meshes share
the triangles, but Blender's polygon normal of a non-planar quad (subdivision, bevel) is not
the normal of the triangle hit: 4 deg allowed for those.

A ray hitting a facet at incidence cos(theta) = |d . n| is off by at most about delta/cos(theta)
along the ray, so the test bounds |dt| cos(theta) by delta (plus 1e-4 of t for float32
rounding and the curvature of the exact surface between the facet and the hit).
"""
import json
import math
import random

import numpy as np
import pytest
from conftest import bpy, empty_scene
from mathutils import Vector

import render_util as ru

GRID = (120, 68)
N_RANDOM = 3000
SEED = 20261214

SPHERE_DELTA = 1.0 - math.cos(math.pi / 32) ** 2
TORUS_DELTA = 0.25 * (1 - math.cos(math.pi / 12)) + 1.25 * (1 - math.cos(math.pi / 48))
RIM_DELTA = 1.0 - math.cos(math.pi / 32)
# Object-space tessellation bound per exported object (default-sized primitives, radius 1).
LOCAL_DELTA = {"Sphere": SPHERE_DELTA, "Cube.001": 0.0, "Plane": 0.0, "Torus": TORUS_DELTA,
               "Cylinder": RIM_DELTA, "Cone": RIM_DELTA, "Cone.Mirror": RIM_DELTA,
               "Sphere.Mirror": SPHERE_DELTA, "Blob": 0.0, "Tube": 0.0,
               "InstA/Gem": 0.0, "InstB/Gem": 0.0, "InstA/Cube.Part": 0.0,
               "InstB/Cube.Part": 0.0}
SPHERE_ANGLE = math.sqrt(2) * math.pi / 32
TORUS_ANGLE = math.hypot(math.pi / 12, math.pi / 48)
RIM_ANGLE = math.pi / 32
QUAD_ANGLE = math.radians(4.0)
LOCAL_ANGLE = {"Sphere": SPHERE_ANGLE, "Cube.001": 0.0, "Plane": 0.0, "Torus": TORUS_ANGLE,
               "Cylinder": RIM_ANGLE, "Cone": RIM_ANGLE, "Cone.Mirror": RIM_ANGLE,
               "Sphere.Mirror": SPHERE_ANGLE, "Blob": QUAD_ANGLE, "Tube": QUAD_ANGLE,
               "InstA/Gem": 0.0, "InstB/Gem": 0.0, "InstA/Cube.Part": 0.0,
               "InstB/Cube.Part": 0.0}


def angle_bound(name, smax, smin):
    """World-space bound (deg) on the facet-vs-exact normal angle, plus 0.5 deg rounding."""
    b = LOCAL_ANGLE[name]
    return math.degrees(math.atan((smax / smin) * math.tan(b))) + 0.5


def _place(ob, rng, location, mirror_axis=None):
    ob.location = location
    ob.rotation_euler = [rng.uniform(-math.pi, math.pi) for _ in range(3)]
    ob.scale = [rng.uniform(0.6, 1.4) for _ in range(3)]
    if mirror_axis is not None:
        ob.scale[mirror_axis] = -ob.scale[mirror_axis]


def _add(op, name, rng, location, mirror_axis=None, **kwargs):
    op(**kwargs)
    ob = bpy.context.active_object
    ob.name = name
    _place(ob, rng, location, mirror_axis)
    return ob


def build_scene():
    """The test scene; returns {exported name: (largest, smallest) singular value of its world
    matrix}."""
    scene = empty_scene()
    rng = random.Random(SEED)
    m = bpy.ops.mesh
    spots = [(x, y, 0.0) for y in (-1.6, 1.6) for x in (-5.0, -2.5, 0.0, 2.5, 5.0)]
    _add(m.primitive_uv_sphere_add, "Sphere", rng, spots[0])
    _add(m.primitive_cube_add, "Cube.001", rng, spots[1])
    _add(m.primitive_plane_add, "Plane", rng, spots[2])
    _add(m.primitive_torus_add, "Torus", rng, spots[3])
    _add(m.primitive_cylinder_add, "Cylinder", rng, spots[4])
    _add(m.primitive_cone_add, "Cone", rng, spots[5])
    # mirrored (negative scale, determinant < 0)
    _add(m.primitive_cone_add, "Cone.Mirror", rng, spots[6], mirror_axis=2)
    _add(m.primitive_uv_sphere_add, "Sphere.Mirror", rng, spots[7], mirror_axis=0)
    # a mesh with a modifier: a subdivided cube, no primitive word in its names
    blob = _add(m.primitive_cube_add, "Blob", rng, spots[8])
    blob.data.name = "BlobMesh"
    blob.modifiers.new("subsurf", "SUBSURF").levels = 2
    bevel = blob.modifiers.new("bevel", "BEVEL")
    bevel.width = 0.05
    # an instanced collection (excluded from the view layer), two instances
    parts = bpy.data.collections.new("Parts")
    scene.collection.children.link(parts)
    for op, name, loc in ((m.primitive_ico_sphere_add, "Gem", (0, 0, 0.5)),
                          (m.primitive_cube_add, "Cube.Part", (0.9, 0, 0))):
        op(location=loc)
        ob = bpy.context.active_object
        ob.name = name
        ob.data.name = name + "Mesh"  # "Icosphere" would make it an analytic sphere
        ob.scale = (0.5, 0.35, 0.4)
        for c in list(ob.users_collection):
            c.objects.unlink(ob)
        parts.objects.link(ob)
    bpy.context.view_layer.layer_collection.children["Parts"].exclude = True
    for name, loc in (("InstA", spots[9]), ("InstB", (-1.2, 3.8, 0.3))):
        e = bpy.data.objects.new(name, None)
        e.instance_type = "COLLECTION"
        e.instance_collection = parts
        _place(e, rng, loc)
        scene.collection.objects.link(e)
    # a bevelled Bezier curve
    cu = bpy.data.curves.new("TubeCurve", "CURVE")
    cu.dimensions = "3D"
    sp = cu.splines.new("BEZIER")
    sp.bezier_points.add(2)
    for p, co in zip(sp.bezier_points, ((-4.5, 3.6, -0.3), (-3.0, 4.4, 0.8), (-1.5, 3.4, 0.0))):
        p.co = co
        p.handle_left_type = p.handle_right_type = "AUTO"
    cu.bevel_depth = 0.25
    cu.bevel_resolution = 3
    tube = bpy.data.objects.new("Tube", cu)
    scene.collection.objects.link(tube)
    # every light type, above the scene
    for kind, loc in (("POINT", (-4, -3, 7)), ("SUN", (0, 0, 9)), ("SPOT", (4, -3, 7)),
                      ("AREA", (0, 6, 7))):
        data = bpy.data.lights.new(kind.title(), kind)
        ob = bpy.data.objects.new(f"Light.{kind.title()}", data)
        ob.location = loc
        scene.collection.objects.link(ob)
    # two cameras, the first is the scene's
    for name, loc, rot in (("Camera", (0.0, -10.5, 6.5), (math.radians(60), 0, 0)),
                           ("Camera.Side", (14.0, 0.0, 4.0), (math.radians(75), 0,
                                                              math.radians(90)))):
        ob = bpy.data.objects.new(name, bpy.data.cameras.new(name))
        ob.location, ob.rotation_euler = loc, rot
        ob.data.lens = 32
        scene.collection.objects.link(ob)
    scene.camera = bpy.data.objects["Camera"]
    scene.render.resolution_x, scene.render.resolution_y = 1920, 1080
    bpy.context.view_layer.update()

    scales = {}
    dg = bpy.context.evaluated_depsgraph_get()
    for inst in dg.object_instances:
        if inst.object.type not in {"MESH", "CURVE"}:
            continue
        if inst.is_instance and inst.object.original == inst.parent.original:
            continue  # a curve's own evaluated mesh
        name = (f"{inst.parent.original.name}/{inst.object.name}" if inst.is_instance
                else inst.object.original.name)
        lin = np.array(inst.matrix_world.to_3x3())
        sv = np.linalg.svd(lin, compute_uv=False)
        scales[name] = (float(sv.max()), float(sv.min()))
    return scene, scales


def random_rays(n, seed):
    """Rays from random points on a sphere of radius 12 around the scene towards random
    points inside the scene's box."""
    rng = np.random.default_rng(seed)
    rays = []
    for _ in range(n):
        o = rng.normal(size=3)
        o = 12.0 * o / np.linalg.norm(o)
        target = rng.uniform((-6, -3, -1.5), (6, 5, 1.5))
        d = target - o
        rays.append((Vector(o), Vector(d / np.linalg.norm(d))))
    return rays


def instance_names(depsgraph):
    """[(object name, world matrix, exported name)] of the instances: exported as
    INSTANCER/OBJECT (docs/exporter.md)."""
    out = []
    for inst in depsgraph.object_instances:
        if (inst.is_instance and inst.object.type == "MESH"
                and inst.object.original != inst.parent.original):  # not a curve's own mesh
            out.append((inst.object.name, inst.matrix_world.copy(),
                        f"{inst.parent.original.name}/{inst.object.name}"))
    return out


def blender_hits(scene, rays):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    instances = instance_names(depsgraph)
    meshes = {}
    out = []
    for o, d in rays:
        hit, loc, _normal, index, obj, matrix = scene.ray_cast(depsgraph, o, d)
        if not hit:
            out.append({"hit": False})
            continue
        name = obj.name
        cands = [(sum(abs(mat[r][c] - matrix[r][c]) for r in range(4) for c in range(4)), exp)
                 for oname, mat, exp in instances if oname == obj.name]
        if cands:
            name = min(cands)[1]
        # scene.ray_cast's normal is the object-space face normal rotated by the object
        # matrix, wrong under non-uniform scale: use the evaluated mesh's polygon normal
        # through the inverse transpose.
        key = obj.name
        if key not in meshes:
            ev = obj.evaluated_get(depsgraph)
            mesh = ev.data if obj.type == "MESH" else ev.to_mesh()
            meshes[key] = [tuple(p.normal) for p in mesh.polygons]
        n_obj = Vector(meshes[key][index])
        n = (matrix.to_3x3().inverted().transposed() @ n_obj).normalized()
        out.append({"hit": True, "object": name, "t": (loc - o).length, "normal": list(n)})
    return out


def probe_hits(scene_txt, rays, rays_path):
    with open(rays_path, "w") as f:
        for o, d in rays:
            f.write(f"{o.x!r} {o.y!r} {o.z!r} {d.x!r} {d.y!r} {d.z!r}\n")
    p = ru.run([ru.need_raytracer(), "probe", scene_txt, "--rays", rays_path])
    return [json.loads(line) for line in p.stdout.splitlines() if line.strip()]


def _stats(x):
    x = np.asarray(x, dtype=float)
    if len(x) == 0:
        return "n/a"
    return f"median {np.median(x):.2e} p95 {np.percentile(x, 95):.2e} max {x.max():.2e}"


@pytest.fixture(scope="module")
def probed(tmp_path_factory):
    ru.need_raytracer()
    tmp = tmp_path_factory.mktemp("raycast_probe")
    scene, scales = build_scene()
    blend = str(tmp / "probe_scene.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    txt = str(tmp / "probe_scene.txt")
    warnings = ru.export_blend(blend, txt, "--primitives", "analytic")
    bpy.ops.wm.open_mainfile(filepath=blend)
    scene = bpy.context.scene
    sets = {"camera": ru.camera_rays(scene, GRID), "random": random_rays(N_RANDOM, SEED)}
    results = {}
    for label, rays in sets.items():
        theirs = blender_hits(scene, rays)
        ours = probe_hits(txt, rays, str(tmp / f"{label}.rays"))
        assert len(ours) == len(rays), f"probe printed {len(ours)} lines for {len(rays)} rays"
        results[label] = (rays, theirs, ours)
    return {"txt": txt, "warnings": warnings, "scales": scales, "results": results}


def test_export_is_clean(probed):
    info = ru.run([ru.RAYTRACER, "info", probed["txt"], "--json"]).stdout
    info = json.loads(info)
    print(f"\nexport warnings: {probed['warnings']}")
    print("info: " + ", ".join(f"{k} {info[k]}" for k in ("cameras", "lights", "spheres", "cubes",
                                                            "planes", "tori", "cylinders",
                                                            "cones", "meshes") if k in info))
    assert probed["warnings"] == []
    assert info.get("cameras") == 2 and info.get("lights") == 4
    assert info.get("spheres") == 2 and info.get("cones") == 2 and info.get("tori") == 1
    assert info.get("cylinders") == 1 and info.get("planes") == 1
    assert info.get("cubes") == 3  # Cube.001 and the two instances of Cube.Part
    assert info.get("meshes") == 4  # Blob, Tube, InstA/Gem, InstB/Gem


@pytest.mark.parametrize("label", ["camera", "random"])
def test_probe_matches_blender_ray_cast(probed, label):
    rays, theirs, ours = probed["results"][label]
    scales = probed["scales"]
    n = len(rays)
    b_hits = [i for i in range(n) if theirs[i]["hit"]]
    agree = sum(theirs[i]["hit"] == ours[i]["hit"] for i in range(n)) / n
    same = [i for i in b_hits if ours[i]["hit"] and ours[i]["object"] == theirs[i]["object"]]
    same_frac = len(same) / max(len(b_hits), 1)
    seen = sorted({theirs[i]["object"] for i in b_hits})
    unknown = sorted({ours[i]["object"] for i in range(n) if ours[i]["hit"]} - set(LOCAL_DELTA))
    mism = {}
    for i in range(n):
        a, b = theirs[i], ours[i]
        if a["hit"] != b["hit"] or (a["hit"] and a["object"] != b["object"]):
            k = (a.get("object", "-"), b.get("object", "-"))
            mism[k] = mism.get(k, 0) + 1

    rel, ang, excess, ang_over = [], [], [], []
    per_obj = {}
    for i in same:
        a, b = theirs[i], ours[i]
        d = np.array(rays[i][1])
        nb = np.array(b["normal"], dtype=float)
        nb /= np.linalg.norm(nb)
        cos = abs(float(d @ nb))
        dt = abs(a["t"] - b["t"])
        rel.append(dt / a["t"])
        ang.append(math.degrees(math.acos(min(1.0, abs(float(np.dot(a["normal"], nb)))))))
        smax, smin = scales[a["object"]]
        bound = LOCAL_DELTA[a["object"]] * smax + 1e-4 * a["t"]
        ang_over.append(ang[-1] > angle_bound(a["object"], smax, smin))
        # off-facet distance along the normal, over the bound; only where the incidence is
        # not grazing (at grazing incidence a facet and the exact surface diverge along the ray)
        if cos >= 0.2:
            excess.append(dt * cos / bound)
            if dt * cos > bound:
                over = per_obj.setdefault("_over", {})
                over[a["object"]] = over.get(a["object"], 0) + 1
        po = per_obj.setdefault(a["object"], [[], []])
        po[0].append(dt * cos)
        po[1].append(ang[-1])
    excess = np.array(excess)
    print(f"\n{label}: {n} rays, {len(b_hits)} hit in Blender, {sum(o['hit'] for o in ours)} "
          f"hit in ours; hit/miss agree {agree:.4f}; same object {same_frac:.4f} of Blender's "
          f"hits; disagreements (blender, ours): {mism}")
    print(f"{label}: |dt|/t {_stats(rel)}; normal angle (deg) {_stats(ang)}; "
          f"|dt|cos/bound {_stats(excess)}, {np.mean(excess > 1):.4f} over")
    ang_over = np.array(ang_over)
    print(f"{label}: over the distance bound per object: {per_obj.pop('_over', {})}; "
          f"normal angle over its bound: {np.mean(ang_over):.4f}")
    for name in sorted(per_obj):
        dcos, a = per_obj[name]
        smax, smin = scales[name]
        print(f"  {name:16s} hits {len(a):5d}  |dt|cos max {max(dcos):.2e} (bound "
              f"{LOCAL_DELTA[name] * smax:.2e})  normal angle median {np.median(a):.2f} "
              f"p95 {np.percentile(a, 95):.2f} max {max(a):.2f} deg (bound "
              f"{angle_bound(name, smax, smin):.1f})")
    assert not unknown, f"probe names objects the scene does not have: {unknown}"
    if label == "camera":
        assert set(seen) >= set(LOCAL_DELTA) - {"InstB/Cube.Part"}, seen
    assert agree >= 0.995
    assert same_frac >= 0.995
    # distances within the tessellation bound, away from grazing incidence
    assert np.mean(excess > 1.0) <= 0.002
    assert np.median(rel) < 2e-3
    # normals within the facet bound, except where the two sides hit different faces of the
    # same object near an edge (a cylinder's rim: cap in Blender, side in ours)
    assert np.mean(ang_over) <= 0.005
    assert np.median(ang) < 3.0
