"""Moving objects against Blender's own ray caster at times inside the shutter.

A scene with motion blur on (shutter 0.5 frames, CENTER, frame 5) holds objects animated with
linear keys in location, one rotation axis and scale: an analytic sphere of radius 0.5, a cube
of size 1 with a non-uniform scale, a mirrored cube, a plane of size 3 turning about X, a
triangle mesh (an ico sphere) and a static cylinder. It is exported with ``export_cli.py``.
Every ray gets a shutter time u; Blender casts it with ``scene.ray_cast`` after
``frame_set(frame - shutter/2 + u * shutter)``, we with ``raytracer probe`` and u in the
ray's seventh column.

Linear keys on one Euler axis, location and scale are exactly what the renderer's
interpolation reproduces (translation and scale lerp; a rotation about one axis is a
geodesic, which slerp follows), so the two sides differ only by the tessellation of the
sphere (and cylinder) in Blender, as in test_raycast_probe.py. The export must also fold each
primitive's size into ``matrix_t0``/``matrix_t1``, or the sphere of radius 0.5 and the plane of
size 3 come out at the canonical size.
"""
import json
import math

import numpy as np
import pytest
from conftest import bpy, empty_scene, linear_keys
from mathutils import Vector

import render_util as ru

FRAME, SHUTTER = 5, 0.5
TIMES = 12
N_RAYS = 6000
SEED = 20261215
SPHERE_DELTA = 1.0 - math.cos(math.pi / 32) ** 2
RIM_DELTA = 1.0 - math.cos(math.pi / 32)
# Object-space tessellation bound times the object's largest scale (see test_raycast_probe).
DELTA = {"Sphere": 0.5 * SPHERE_DELTA, "Cube": 0.0, "Cube.Mirror": 0.0, "Plane": 0.0,
         "Gem": 0.0, "Cylinder": 0.8 * RIM_DELTA}
MOVING = {"Sphere", "Cube", "Cube.Mirror", "Plane", "Gem"}


def _keys(ob, frame_a, frame_b, **values):
    """Keys at two frames: values are (at frame_a, at frame_b) per property."""
    for frame, i in ((frame_a, 0), (frame_b, 1)):
        for prop, pair in values.items():
            setattr(ob, prop, pair[i])
            ob.keyframe_insert(prop, frame=frame)
    linear_keys(ob)


def _add(op, name, data_name=None, **kwargs):
    op(**kwargs)
    ob = bpy.context.active_object
    ob.name = name
    if data_name is not None:
        ob.data.name = data_name
    return ob


def build_scene():
    scene = empty_scene()
    m = bpy.ops.mesh
    sphere = _add(m.primitive_uv_sphere_add, "Sphere", radius=0.5)
    _keys(sphere, 4, 6, location=((-5.0, -1.5, 0.0), (3.0, -1.5, 0.5)))
    cube = _add(m.primitive_cube_add, "Cube", size=1.0)
    cube.scale = (1.5, 0.7, 1.0)
    _keys(cube, 4, 6, location=((-1.0, 1.5, 0.0), (1.0, 1.5, 0.0)), rotation_euler=((0, 0, 0), (0, 0, 2.0)))
    mirror = _add(m.primitive_cube_add, "Cube.Mirror", size=1.0)
    mirror.rotation_euler = (0.4, 0.0, 0.0)
    _keys(mirror, 4, 6, scale=((-0.6, 0.6, 0.6), (-0.9, 0.6, 1.2)),
          location=((3.5, 1.5, 0.0), (3.5, 1.5, 1.0)))
    plane = _add(m.primitive_plane_add, "Plane", size=3.0, location=(0.0, -4.0, 0.0))
    _keys(plane, 4, 6, rotation_euler=((0.2, 0.0, 0.3), (1.8, 0.0, 0.3)))
    gem = _add(m.primitive_ico_sphere_add, "Gem", data_name="GemMesh", subdivisions=2)
    _keys(gem, 4, 6, location=((-4.0, 4.0, 0.0), (-2.0, 4.0, 0.0)),
          rotation_euler=((0.0, 0.0, 0.0), (0.0, 1.6, 0.0)), scale=((0.5, 0.5, 0.5), (1.0, 0.8, 0.8)))
    cyl = _add(m.primitive_cylinder_add, "Cylinder", location=(4.0, -3.5, 0.0))
    cyl.scale = (0.8, 0.8, 0.5)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location, cam.rotation_euler = (0.0, -14.0, 8.0), (math.radians(60), 0, 0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.use_motion_blur = True
    scene.render.motion_blur_shutter = SHUTTER
    scene.frame_set(FRAME)
    return scene


def rays_with_times(n, seed):
    rng = np.random.default_rng(seed)
    rays = []
    for i in range(n):
        o = rng.normal(size=3)
        o = 12.0 * o / np.linalg.norm(o)
        target = rng.uniform((-5, -4.5, -1), (5, 4.5, 1))
        d = (target - o) / np.linalg.norm(target - o)
        rays.append((Vector(o), Vector(d), (i % TIMES + 0.5) / TIMES))
    return rays


def blender_hits(scene, rays):
    out = [None] * len(rays)
    for k in range(TIMES):
        u = (k + 0.5) / TIMES
        t = FRAME - SHUTTER / 2 + u * SHUTTER
        scene.frame_set(int(math.floor(t)), subframe=t - math.floor(t))
        dg = bpy.context.evaluated_depsgraph_get()
        for i, (o, d, time) in enumerate(rays):
            if time != u:
                continue
            hit, loc, _n, _index, obj, _m = scene.ray_cast(dg, o, d)
            out[i] = {"hit": True, "object": obj.name, "t": (loc - o).length} if hit else {"hit": False}
    scene.frame_set(FRAME)
    return out


def probe_hits(scene_txt, rays, rays_path):
    with open(rays_path, "w") as f:
        for o, d, time in rays:
            f.write(f"{o.x!r} {o.y!r} {o.z!r} {d.x!r} {d.y!r} {d.z!r} {time!r}\n")
    p = ru.run([ru.need_raytracer(), "probe", scene_txt, "--rays", rays_path])
    return [json.loads(line) for line in p.stdout.splitlines() if line.strip()]


@pytest.fixture(scope="module")
def probed(tmp_path_factory):
    ru.need_raytracer()
    tmp = tmp_path_factory.mktemp("motion_probe")
    scene = build_scene()
    blend = str(tmp / "motion.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    txt = str(tmp / "motion.txt")
    warnings = ru.export_blend(blend, txt)
    bpy.ops.wm.open_mainfile(filepath=blend)
    scene = bpy.context.scene
    rays = rays_with_times(N_RAYS, SEED)
    theirs = blender_hits(scene, rays)
    ours = probe_hits(txt, rays, str(tmp / "motion.rays"))
    # the same rays all at shutter open: what a renderer without motion would see
    still = probe_hits(txt, [(o, d, 0.0) for o, d, _ in rays], str(tmp / "still.rays"))
    with open(txt) as f:
        text = f.read()
    return {"txt": text, "warnings": warnings, "rays": rays, "theirs": theirs, "ours": ours,
            "still": still}


def test_moving_objects_are_exported_with_their_size(probed):
    assert probed["warnings"] == []
    assert probed["txt"].count("motion_blur 1") == len(MOVING) + 1  # + SCENE_SETTINGS


def _agreement(rays, theirs, ours):
    n = len(rays)
    same = [i for i in range(n) if theirs[i]["hit"] and ours[i]["hit"]
            and theirs[i]["object"] == ours[i]["object"]]
    agree = sum(theirs[i]["hit"] == ours[i]["hit"] and (not theirs[i]["hit"] or i in same)
                for i in range(n)) / n
    return agree, same


def test_probe_matches_blender_inside_the_shutter(probed):
    rays, theirs, ours = probed["rays"], probed["theirs"], probed["ours"]
    agree, same = _agreement(rays, theirs, ours)
    seen = {theirs[i]["object"] for i in same}
    over, worst = 0, {}
    for i in same:
        name = theirs[i]["object"]
        # off-facet distance along the normal, away from grazing incidence
        n = np.array(ours[i]["normal"], dtype=float)
        cos = abs(float(np.array(rays[i][1]) @ n)) / np.linalg.norm(n)
        if cos < 0.2:
            continue
        dt = abs(theirs[i]["t"] - ours[i]["t"]) * cos
        worst[name] = max(worst.get(name, 0.0), dt)
        over += dt > 1.5 * DELTA[name] + 2e-4 * theirs[i]["t"]
    still_agree, _ = _agreement(rays, theirs, probed["still"])
    print(f"\n{len(rays)} rays at {TIMES} shutter times: hit and object agree {agree:.4f} "
          f"(all at shutter open: {still_agree:.4f}); {len(same)} common hits, {over} beyond "
          f"the tessellation bound; largest |dt|·cos per object: "
          + ", ".join(f"{k} {v:.1e}" for k, v in sorted(worst.items())))
    assert seen >= MOVING | {"Cylinder"}, seen
    assert agree >= 0.995
    assert over <= 0.002 * len(same)
    # the rays see the motion: frozen at shutter open, many of them disagree
    assert still_agree < 0.97
