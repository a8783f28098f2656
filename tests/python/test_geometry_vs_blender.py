"""Geometry against Blender: rays through a grid of pixels of the scene camera, cast with
Blender's own `scene.ray_cast` on the course .blend files and with our `raytracer probe` on
the seed's export of the same scene. Blender intersects tessellated meshes, we intersect the
exact analytic shapes, so distances and normals agree only to the tessellation error; the
thresholds below say how closely, and the test prints the error distribution."""
import json
import math
import os
import tempfile

import bpy
import numpy as np
import pytest
from mathutils import Vector

from conftest import run

GRID = (96, 54)


def camera_rays(scene, grid):
    """World-space rays through pixel centres of a grid laid over the camera's frame."""
    cam = scene.camera
    frame = [cam.matrix_world @ v for v in cam.data.view_frame(scene=scene)]
    # view_frame order: top-right, bottom-right, bottom-left, top-left
    tr, br, bl, tl = frame
    origin = cam.matrix_world.translation
    rays = []
    for j in range(grid[1]):
        for i in range(grid[0]):
            u, v = (i + 0.5) / grid[0], (j + 0.5) / grid[1]
            top = tl.lerp(tr, u)
            bottom = bl.lerp(br, u)
            p = top.lerp(bottom, v)
            rays.append((origin.copy(), (p - origin).normalized()))
    return rays


def blender_hits(blend, grid):
    bpy.ops.wm.open_mainfile(filepath=str(blend))
    scene = bpy.context.scene
    depsgraph = bpy.context.evaluated_depsgraph_get()
    out = []
    rays = camera_rays(scene, grid)
    for o, d in rays:
        hit, loc, _normal, index, obj, matrix = scene.ray_cast(depsgraph, o, d)
        if hit:
            # scene.ray_cast's own normal is the object-space face normal rotated by the
            # object matrix, which is wrong under non-uniform scale; transform the face
            # normal by the inverse transpose instead.
            mesh = obj.evaluated_get(depsgraph).data
            n_obj = mesh.polygons[index].normal
            n = (matrix.to_3x3().inverted().transposed() @ n_obj).normalized()
            out.append({"hit": True, "object": obj.name, "t": (loc - o).length, "normal": list(n)})
        else:
            out.append({"hit": False})
    return rays, out


def our_hits(raytracer, scene_txt, rays):
    with tempfile.NamedTemporaryFile("w", suffix=".rays", delete=False) as f:
        for o, d in rays:
            f.write(f"{o.x!r} {o.y!r} {o.z!r} {d.x!r} {d.y!r} {d.z!r}\n")
        path = f.name
    try:
        p = run([raytracer, "probe", scene_txt, "--rays", path])
    finally:
        os.unlink(path)
    return [json.loads(line) for line in p.stdout.splitlines()]


@pytest.mark.parametrize("name", ["def_scene", "Test1"])
def test_rays_match_blender_ray_cast(raytracer, shared, name):
    rays, theirs = blender_hits(shared / "scenes" / "course" / f"{name}.blend", GRID)
    ours = our_hits(raytracer, shared / "scenes" / "seed-ascii" / f"{name}.txt", rays)
    assert len(ours) == len(theirs)

    both = [(a, b) for a, b in zip(theirs, ours) if a["hit"] and b["hit"]]
    agree_hit = sum(a["hit"] == b["hit"] for a, b in zip(theirs, ours)) / len(rays)
    same_obj = sum(a["object"] == b["object"] for a, b in both) / max(len(both), 1)
    rel = np.array([abs(a["t"] - b["t"]) / a["t"] for a, b in both if a["object"] == b["object"]])
    ang = np.array(
        [
            math.degrees(math.acos(max(-1.0, min(1.0, abs(np.dot(a["normal"], b["normal"]))))))
            for a, b in both
            if a["object"] == b["object"]
        ]
    )
    print(
        f"\n{name}: {len(rays)} rays, {len(both)} hit in both; hit/miss agree {agree_hit:.4f}, "
        f"same object {same_obj:.4f}; |dt|/t median {np.median(rel):.2e} p95 {np.percentile(rel, 95):.2e} "
        f"max {rel.max():.2e}; normal angle median {np.median(ang):.2f} p95 {np.percentile(ang, 95):.2f} "
        f"max {ang.max():.2f} deg"
    )
    # Disagreements are confined to silhouettes, where tessellated and exact outlines differ.
    assert agree_hit >= 0.99
    assert same_obj >= 0.99
    # A 32-segment UV sphere deviates from the true sphere by up to r(1 - cos(pi/32)) ~ 0.5 %.
    assert np.median(rel) < 2e-3
    assert np.percentile(rel, 95) < 1e-2
    # Blender reports the flat face normal: up to ~half a facet (5.6 deg) from the exact one.
    assert np.median(ang) < 4.0
    assert np.percentile(ang, 95) < 8.0
