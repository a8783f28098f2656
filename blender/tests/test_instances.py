"""Instances written once (issue 32): Geometry Nodes instances, linked duplicates and
collection instances export their mesh data once and every other user as ``instance_of``,
and the renderer hits them where Blender's own ``scene.ray_cast`` does.

The scene: 20 Geometry Nodes instances of a 20,480-triangle ico sphere on a grid's points,
each with a random rotation and non-uniform scale (409,600 triangles placed: past the
renderer's flattening limit, so they are traced as instances over one shared tree); three
linked duplicates of a subdivided Suzanne (62,976 triangles each), one mirrored; two
instances of a collection holding a cube (small: flattened). Both sides intersect the
same triangles, so distances agree to float32 rounding.
"""
import json
import math
import random

import numpy as np
import pytest
from conftest import bpy, empty_scene
from mathutils import Vector

import render_util as ru

ICO_TRIANGLES = 20 * 4 ** 5  # Subdivisions 6: five times split in four
SEED = 20261225


def _scatter(scene):
    """A 5x4 grid of points, each with an ico sphere instance turned and scaled at random."""
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=4, y_subdivisions=3, size=12, location=(0, 0, 0))
    grid = bpy.context.active_object
    grid.name = "Scatter"
    tree = bpy.data.node_groups.new("Scatter", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    nodes, links = tree.nodes, tree.links
    gi, go = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    ico = nodes.new("GeometryNodeMeshIcoSphere")
    ico.inputs["Radius"].default_value = 1.0
    ico.inputs["Subdivisions"].default_value = 6
    place = nodes.new("GeometryNodeInstanceOnPoints")
    rot = nodes.new("FunctionNodeRandomValue")
    rot.data_type = "FLOAT_VECTOR"
    rot.inputs["Min"].default_value = (-3.0, -3.0, -3.0)
    rot.inputs["Max"].default_value = (3.0, 3.0, 3.0)
    size = nodes.new("FunctionNodeRandomValue")
    size.data_type = "FLOAT_VECTOR"
    size.inputs["Min"].default_value = (0.4, 0.4, 0.4)
    size.inputs["Max"].default_value = (1.1, 0.8, 1.0)
    size.inputs["Seed"].default_value = 3
    links.new(gi.outputs[0], place.inputs["Points"])
    links.new(ico.outputs["Mesh"], place.inputs["Instance"])
    links.new(rot.outputs["Value"], place.inputs["Rotation"])
    links.new(size.outputs["Value"], place.inputs["Scale"])
    links.new(place.outputs["Instances"], go.inputs[0])
    grid.modifiers.new("GN", "NODES").node_group = tree


def build_scene():
    scene = empty_scene()
    _scatter(scene)
    bpy.ops.mesh.primitive_monkey_add(location=(0, 9, 0))
    monkey = bpy.context.active_object
    monkey.name, monkey.data.name = "Suzanne", "SuzanneMesh"
    monkey.modifiers.new("subsurf", "SUBSURF").levels = 3
    bpy.ops.object.modifier_apply(modifier="subsurf")
    for i, (loc, sx) in enumerate((((3.5, 9, 0.5), 1.0), ((-3.5, 9, 0), -1.2))):
        dup = monkey.copy()  # a linked duplicate: the same mesh data-block
        dup.location, dup.scale = loc, (sx, 1.0, 0.8)
        dup.rotation_euler = (0.3 * i, 0.5, 1.0 + i)
        scene.collection.objects.link(dup)
    parts = bpy.data.collections.new("Parts")
    scene.collection.children.link(parts)
    bpy.ops.mesh.primitive_cube_add(size=1.0)
    cube = bpy.context.active_object
    cube.name, cube.data.name = "Block", "BlockMesh"
    for c in list(cube.users_collection):
        c.objects.unlink(cube)
    parts.objects.link(cube)
    bpy.context.view_layer.layer_collection.children["Parts"].exclude = True
    for name, loc in (("PartsA", (-8, -8, 0)), ("PartsB", (8, -8, 1))):
        e = bpy.data.objects.new(name, None)
        e.instance_type, e.instance_collection = "COLLECTION", parts
        e.location, e.rotation_euler = loc, (0.4, 0.2, 0.7)
        scene.collection.objects.link(e)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location, cam.rotation_euler = (0.0, -22.0, 14.0), (math.radians(58), 0, 0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    scene.render.resolution_x, scene.render.resolution_y = 160, 90
    bpy.context.view_layer.update()
    return scene


def random_rays(n, seed):
    rng = random.Random(seed)
    rays = []
    for _ in range(n):
        o = Vector([rng.gauss(0, 1) for _ in range(3)]).normalized() * 25.0
        target = Vector((rng.uniform(-9, 9), rng.uniform(-9, 11), rng.uniform(-1.5, 1.5)))
        rays.append((o, (target - o).normalized()))
    return rays


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    ru.need_raytracer()
    tmp = tmp_path_factory.mktemp("instances")
    build_scene()
    blend = str(tmp / "instances.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    txt = str(tmp / "instances.txt")
    warnings = ru.export_blend(blend, txt)
    bpy.ops.wm.open_mainfile(filepath=blend)
    return {"tmp": tmp, "txt": txt, "warnings": warnings, "scene": bpy.context.scene}


def test_each_mesh_data_block_is_written_once(exported):
    text = open(exported["txt"], encoding="utf-8").read().splitlines()
    names = [line[5:] for line in text if line.startswith("name ")]
    instance_of = [line.split(" ", 1)[1] for line in text if line.startswith("instance_of ")]
    with_data = sum(1 for line in text if line.startswith("vertices "))
    print(f"\n{len(instance_of)} instances of {sorted(set(instance_of))}, {with_data} with data")
    assert exported["warnings"] == []
    assert with_data == 3  # the ico sphere, Suzanne, the block
    assert len(instance_of) == 19 + 2 + 1
    assert set(instance_of) <= set(names)
    # The renderer stores each geometry once and places the copies.
    js = exported["tmp"] / "stats.json"
    ru.run([ru.RAYTRACER, "render", exported["txt"], "-o", exported["tmp"] / "x.png", "--spp", "1",
            "--integrator", "normals", "--stats-json", js, "--quiet"])
    stats = json.loads(js.read_text())
    suzanne = 62_976
    assert stats["placed_triangles"] == 20 * ICO_TRIANGLES + 3 * suzanne + 2 * 12
    assert stats["triangles"] == ICO_TRIANGLES + suzanne + 2 * 12


@pytest.mark.parametrize("label", ["camera", "random"])
def test_instances_are_hit_where_blender_hits_them(exported, label):
    scene = exported["scene"]
    rays = ru.camera_rays(scene, (96, 54)) if label == "camera" else random_rays(3000, SEED)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    theirs = [scene.ray_cast(depsgraph, o, d) for o, d in rays]
    path = exported["tmp"] / f"{label}.rays"
    path.write_text("".join(f"{o.x!r} {o.y!r} {o.z!r} {d.x!r} {d.y!r} {d.z!r}\n" for o, d in rays))
    p = ru.run([ru.RAYTRACER, "probe", exported["txt"], "--rays", path])
    ours = [json.loads(line) for line in p.stdout.splitlines() if line.strip()]
    assert len(ours) == len(rays)
    agree = sum(bool(t[0]) == o["hit"] for t, o in zip(theirs, ours)) / len(rays)
    rel = [abs((t[1] - o_d[0]).length - o["t"]) / o["t"]
           for t, o, o_d in zip(theirs, ours, rays) if t[0] and o["hit"]]
    hits = len(rel)
    print(f"\n{label}: {hits} hits, agreement {agree:.4%}, |dt|/t median {np.median(rel):.1e} "
          f"p99 {np.percentile(rel, 99):.1e} max {max(rel):.1e}")
    assert hits > len(rays) // 8
    assert agree >= 0.998
    assert np.percentile(rel, 99) < 1e-4
