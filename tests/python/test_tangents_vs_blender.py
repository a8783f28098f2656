"""The renderer's MikkTSpace tangents against Blender's own (`mesh.calc_tangents`, then each
loop's `tangent` and `bitangent_sign`): a smooth UV sphere, and a subdivided, unwrapped,
turned and non-uniformly scaled flat cube, exported with a tangent-space Normal Map. A ray
through the centroid of every triangle (`raytracer probe`) gives the renderer's frame
there (the corners' tangents, signs and normals interpolated, in world space); Blender's
is the mean of the triangle's three loops, taken to world space the same way.

Blender computes MikkTSpace on its polygons (quads here), the renderer, like Cycles, on the
triangles the exporter writes; the test prints by how much that changes the frames. Measured:
the sphere's 528 triangles within 1.6e-4 degrees (median 2e-5), the cube's 108 within 2e-5:
float rounding, the quads make no difference.
"""
import json
import math
import sys

import bpy
import numpy as np
from mathutils import Vector

from conftest import ROOT, run
from test_path_vs_cycles import new_scene


def normal_map_material():
    mat = bpy.data.materials.new("Mapped")
    mat.use_nodes = True
    nt = mat.node_tree
    bsdf = nt.nodes["Principled BSDF"]
    nm = nt.nodes.new("ShaderNodeNormalMap")
    nm.inputs["Color"].default_value = (0.6, 0.45, 0.9, 1.0)
    nt.links.new(nm.outputs[0], bsdf.inputs["Normal"])
    return mat


def make_objects():
    new_scene()
    mat = normal_map_material()
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1, location=(-2, 0, 1), segments=24, ring_count=12)
    sphere = bpy.context.object
    bpy.ops.object.shade_smooth()
    bpy.ops.mesh.primitive_cube_add(size=1.5, location=(2, 0, 1), rotation=(0.3, 0.2, 0.7))
    cube = bpy.context.object
    cube.scale = (1.6, 0.7, 1.0)
    import bmesh  # importable once bpy is

    bm = bmesh.new()
    bm.from_mesh(cube.data)
    bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=2, use_grid_fill=True)
    bm.to_mesh(cube.data)
    bm.free()
    bpy.context.view_layer.objects.active = cube
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    bpy.ops.uv.smart_project(angle_limit=math.radians(66), island_margin=0.02)
    bpy.ops.object.mode_set(mode="OBJECT")
    for o in (sphere, cube):
        o.data.materials.append(mat)
    return [sphere, cube]


def blender_frames(obj):
    """Per loop triangle: its world centroid and face normal, and Blender's frame there
    (tangent, bitangent, normal in world space, as the renderer's)."""
    mesh = obj.data
    mesh.calc_tangents(uvmap=mesh.uv_layers.active.name)
    mesh.calc_loop_triangles()
    m = obj.matrix_world
    nm = m.to_3x3().inverted().transposed()
    out = []
    for tri in mesh.loop_triangles:
        loops = [mesh.loops[i] for i in tri.loops]
        t = sum((Vector(lp.tangent) for lp in loops), Vector()) / 3
        sign = sum(lp.bitangent_sign for lp in loops) / 3
        n = sum((Vector(lp.normal) for lp in loops), Vector()) / 3
        b = sign * n.cross(t)
        centre = m @ (sum((mesh.vertices[v].co for v in tri.vertices), Vector()) / 3)
        face_n = (nm @ tri.normal).normalized()
        out.append((centre, face_n, [nm @ t, nm @ b, nm @ n]))
    return out


def angle(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    c = a.dot(b) / (np.linalg.norm(a) * np.linalg.norm(b))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def test_tangents_match_blender(raytracer, tmp_path):
    objects = make_objects()
    blend = tmp_path / "tangents.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    text = tmp_path / "tangents.txt"
    run([sys.executable, ROOT / "blender" / "export_cli.py", blend, text])
    for obj in objects:
        frames = blender_frames(obj)
        rays = tmp_path / f"{obj.name}.rays"
        with open(rays, "w") as f:
            for centre, n, _ in frames:
                o = centre + 1e-3 * n
                f.write(f"{o.x!r} {o.y!r} {o.z!r} {-n.x!r} {-n.y!r} {-n.z!r}\n")
        hits = [json.loads(line) for line in run([raytracer, "probe", text, "--rays", rays]).stdout.splitlines()]
        assert all(h["hit"] and "tangent" in h for h in hits), obj.name
        t_err = [angle(h["tangent"][0], f[2][0]) for h, f in zip(hits, frames)]
        b_err = [angle(h["tangent"][1], f[2][1]) for h, f in zip(hits, frames)]
        n_err = [angle(h["tangent"][2], f[2][2]) for h, f in zip(hits, frames)]
        print(f"{obj.name}: {len(hits)} triangles; tangent angle to Blender's median "
              f"{np.median(t_err):.2e} deg, 99% {np.percentile(t_err, 99):.2e}, max {max(t_err):.2e}; "
              f"bitangent max {max(b_err):.2e}; normal max {max(n_err):.2e}")
        # The same sign everywhere (a flipped bitangent would be 180 degrees off).
        assert max(b_err) < 1e-2 and max(n_err) < 1e-2, obj.name
        assert np.median(t_err) < 1e-3 and max(t_err) < 1e-2, obj.name
