"""A scene built with bpy: every primitive, a mirror, a modifier, instances, a curve,
every light type, two cameras, motion blur, node materials."""
import math
import random

import pytest
from conftest import (added_keys, bpy, check_with_raytracer, empty_scene, export, spec_keys,
                      written_keys)
from mathutils import Euler, Matrix, Vector

TOL = 1e-5


def close(a, b, tol=TOL):
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(close(x, y, tol) for x, y in zip(a, b))
    return abs(a - b) <= tol


def mat_rows(m):
    return [[m[r][c] for c in range(4)] for r in range(4)]


def _place(ob, rng, mirror=False):
    ob.location = [rng.uniform(-3, 3) for _ in range(3)]
    ob.rotation_euler = [rng.uniform(-math.pi, math.pi) for _ in range(3)]
    ob.scale = [rng.uniform(0.3, 2.0) for _ in range(3)]
    if mirror:
        ob.scale[1] = -ob.scale[1]


def _add(op, name, rng, mirror=False, **kwargs):
    op(**kwargs)
    ob = bpy.context.active_object
    ob.name = name
    _place(ob, rng, mirror)
    return ob


def build_scene():
    scene = empty_scene()
    rng = random.Random(4)
    mesh_ops = bpy.ops.mesh
    objs = {
        "Sphere_A": _add(mesh_ops.primitive_uv_sphere_add, "Sphere_A", rng, radius=1.7),
        "Cube_A": _add(mesh_ops.primitive_cube_add, "Cube_A", rng, size=0.8),
        "Cube_Mirror": _add(mesh_ops.primitive_cube_add, "Cube_Mirror", rng, mirror=True),
        "Plane_A": _add(mesh_ops.primitive_plane_add, "Plane_A", rng, size=3.0),
        "Torus_A": _add(mesh_ops.primitive_torus_add, "Torus_A", rng, major_radius=1.5,
                        minor_radius=0.3),
        "Cylinder_A": _add(mesh_ops.primitive_cylinder_add, "Cylinder_A", rng, radius=0.5,
                           depth=3.0),
        "Cone_A": _add(mesh_ops.primitive_cone_add, "Cone_A", rng, radius1=0.7, depth=1.2),
    }
    # a mesh with a modifier, and a flat-shaded box without one (no primitive word)
    rounded = _add(mesh_ops.primitive_cube_add, "Rounded", rng)
    rounded.data.name = "RoundedMesh"  # not a cube once subdivided
    rounded.modifiers.new("subsurf", "SUBSURF").levels = 1
    objs["Rounded"] = rounded
    objs["Boxy"] = _add(mesh_ops.primitive_cube_add, "Boxy", rng)
    objs["Boxy"].data.name = "BoxyMesh"
    objs["Ball"] = _add(mesh_ops.primitive_ico_sphere_add, "Ball", rng, subdivisions=2,
                        calc_uvs=False)
    objs["Ball"].data.name = "BallMesh"
    for poly in objs["Ball"].data.polygons:
        poly.use_smooth = True
    # a curve with a bevel evaluates to a mesh
    bpy.ops.curve.primitive_bezier_circle_add()
    wire = bpy.context.active_object
    wire.name = "Wire"
    wire.data.bevel_depth = 0.1
    objs["Wire"] = wire
    # an instanced collection, excluded from the view layer, instanced twice
    props = bpy.data.collections.new("Props")
    scene.collection.children.link(props)
    bpy.ops.mesh.primitive_torus_add(major_radius=1.0, minor_radius=0.25)
    donut = bpy.context.active_object
    donut.name = "Donut_torus"
    donut.location = (0.5, 0.0, 0.0)
    for c in donut.users_collection:
        c.objects.unlink(donut)
    props.objects.link(donut)
    bpy.context.view_layer.layer_collection.children["Props"].exclude = True
    for name, loc in (("Inst_A", (5, 0, 0)), ("Inst_B", (0, 5, 1))):
        empty = bpy.data.objects.new(name, None)
        empty.instance_type = "COLLECTION"
        empty.instance_collection = props
        empty.location = loc
        empty.rotation_euler = (0.3, 0.2, 0.1)
        empty.scale = (1.0, 2.0, 0.5)
        scene.collection.objects.link(empty)
    # hidden objects are skipped
    hidden = _add(mesh_ops.primitive_uv_sphere_add, "Sphere_hidden_render", rng)
    hidden.hide_render = True
    eye = _add(mesh_ops.primitive_uv_sphere_add, "Sphere_hidden_eye", rng)
    eye.hide_set(True)
    # lights
    light_defs = {
        "L_point": ("POINT", dict(energy=123.0, shadow_soft_size=0.25, use_soft_falloff=False,
                                  color=(1.0, 0.5, 0.25), exposure=1.5)),
        "L_sun": ("SUN", dict(energy=3.0, angle=0.1, use_shadow=False)),
        "L_spot": ("SPOT", dict(energy=500.0, spot_size=0.9, spot_blend=0.3,
                                shadow_soft_size=0.1)),
        "L_area": ("AREA", dict(energy=80.0, shape="RECTANGLE", size=2.0, size_y=0.5)),
    }
    for name, (kind, props_) in light_defs.items():
        data = bpy.data.lights.new(name, kind)
        for k, v in props_.items():
            if hasattr(data, k):  # Light.exposure is newer than Blender 4.2
                setattr(data, k, v)
        ob = bpy.data.objects.new(name, data)
        _place(ob, rng)
        ob.scale = (1, 1, 1)
        scene.collection.objects.link(ob)
        objs[name] = ob
    objs["L_area"].visible_camera = True
    # two cameras; the scene camera sorts after the other by name
    for name, lens in (("ACam", 35.0), ("MainCam", 50.0)):
        cam = bpy.data.cameras.new(name)
        cam.lens = lens
        ob = bpy.data.objects.new(name, cam)
        _place(ob, rng)
        ob.scale = (1, 1, 1)
        scene.collection.objects.link(ob)
        objs[name] = ob
    scene.camera = objs["MainCam"]
    aim = objs["Sphere_A"].location + Vector((0.5, -0.3, 0.2)) - objs["MainCam"].location
    objs["MainCam"].rotation_euler = aim.to_track_quat("-Z", "Y").to_euler()
    objs["MainCam"].data.dof.use_dof = True
    objs["MainCam"].data.dof.focus_object = objs["Sphere_A"]
    objs["MainCam"].data.sensor_fit = "VERTICAL"
    objs["MainCam"].data.shift_x = 0.1
    objs["ACam"].data.dof.focus_distance = 4.5
    scene.render.resolution_x, scene.render.resolution_y = 640, 480
    scene.render.resolution_percentage = 50
    return scene, objs


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    scene, objs = build_scene()
    bpy.context.view_layer.update()
    facts = {name: mat_rows(ob.matrix_world) for name, ob in objs.items()}
    path = tmp_path_factory.mktemp("built") / "built.txt"
    result, warnings = export(path)
    return result, warnings, facts, objs, path


def test_no_warnings(built):
    assert built[1] == []


def test_recognised_types(built):
    f = built[0]
    names = {s: sorted(e["name"] for e in f.entries(s)) for s in f.sections}
    assert names["SPHERES"] == ["Sphere_A"]
    assert names["CUBES"] == ["Cube_A", "Cube_Mirror"]
    assert names["PLANES"] == ["Plane_A"]
    assert names["TORUSES"] == ["Inst_A/Donut_torus", "Inst_B/Donut_torus", "Torus_A"]
    assert names["CYLINDERS"] == ["Cylinder_A"]
    assert names["CONES"] == ["Cone_A"]
    assert names["MESHES"] == ["Ball", "Boxy", "Rounded", "Wire"]


def test_primitive_matrices_and_sizes(built):
    f, _, facts, _, _ = built
    sphere = f.by_name("SPHERES")["Sphere_A"]
    expected = (Matrix(facts["Sphere_A"]) @ Matrix.Diagonal((1.7, 1.7, 1.7, 1.0)))
    assert close(sphere["matrix"], mat_rows(expected), 1e-5)
    assert "radius" not in sphere  # the radius is folded into scale and matrix
    cube = f.by_name("CUBES")["Cube_A"]
    assert close(cube["matrix"], mat_rows(Matrix(facts["Cube_A"]) @
                                          Matrix.Diagonal((0.4, 0.4, 0.4, 1.0))), 1e-5)
    for name in ("Cube_Mirror",):
        assert close(f.by_name("CUBES")[name]["matrix"], facts[name], 1e-6)
    for section, name in (("TORUSES", "Torus_A"), ("CYLINDERS", "Cylinder_A"),
                          ("CONES", "Cone_A")):
        assert close(f.by_name(section)[name]["matrix"], facts[name], 1e-6), name
    torus = f.by_name("TORUSES")["Torus_A"]
    assert close(torus["major_radius"], 1.5, 1e-5) and close(torus["minor_radius"], 0.3, 1e-5)
    cyl = f.by_name("CYLINDERS")["Cylinder_A"]
    assert close(cyl["radius"], 0.5, 1e-6) and close(cyl["depth"], 3.0, 1e-6)
    cone = f.by_name("CONES")["Cone_A"]
    assert close(cone["radius"], 0.7, 1e-6) and close(cone["depth"], 1.2, 1e-6)


def test_location_rotation_scale_reproduce_matrix(built):
    f = built[0]
    for section in ("SPHERES", "CUBES", "TORUSES", "CYLINDERS", "CONES"):
        for e in f.entries(section):
            loc = e.get("location", e.get("translation"))
            m = Matrix.LocRotScale(Vector(loc), Euler(e["rotation"], "XYZ"), Vector(e["scale"]))
            assert close(mat_rows(m), e["matrix"], 1e-5), e["name"]
    mirror = f.by_name("CUBES")["Cube_Mirror"]
    assert all(s < 0 for s in mirror["scale"])  # negative determinant: all scales negated


def test_plane_corners_world_space(built):
    f, _, facts, objs, _ = built
    plane = f.by_name("PLANES")["Plane_A"]
    m = Matrix(facts["Plane_A"])
    expected = [list(m @ Vector((x * 1.5, y * 1.5, 0.0)))
                for x, y in ((-1, -1), (1, -1), (-1, 1), (1, 1))]
    assert close(plane["points"], expected, 1e-5)


def test_instances_expanded(built):
    f = built[0]
    tori = f.by_name("TORUSES")
    for name, loc in (("Inst_A", (5, 0, 0)), ("Inst_B", (0, 5, 1))):
        inst = Matrix.LocRotScale(Vector(loc), Euler((0.3, 0.2, 0.1)), Vector((1, 2, 0.5)))
        expected = inst @ Matrix.Translation((0.5, 0.0, 0.0))
        e = tori[f"{name}/Donut_torus"]
        assert close(e["matrix"], mat_rows(expected), 1e-5)
        assert close(e["major_radius"], 1.0, 1e-5)


def test_meshes(built):
    f, _, facts, _, _ = built
    meshes = f.by_name("MESHES")
    for name, e in meshes.items():
        n = len(e["vertices"])
        assert len(e["normals"]) == n
        assert all(close(math.sqrt(sum(c * c for c in v)), 1.0, 1e-4) for v in e["normals"])
        assert all(0 <= i < n for face in e["faces"] for i in face)
        if name != "Wire":
            assert close(e["matrix"], facts[name], 1e-6)
    # flat box: every face gets its own 4 corners
    assert len(meshes["Boxy"]["vertices"]) == 24 and len(meshes["Boxy"]["faces"]) == 12
    assert len(meshes["Boxy"]["uvs"]) == 24
    # smooth ico sphere without UVs: shared vertices, normals along the position
    ball = meshes["Ball"]
    assert len(ball["vertices"]) == 42 and "uvs" not in ball
    for p, n in zip(ball["vertices"], ball["normals"]):
        r = math.sqrt(sum(c * c for c in p))
        assert close([c / r for c in p], n, 1e-2)
    # the subdivision modifier is applied
    assert len(meshes["Rounded"]["faces"]) == 48


def test_hidden_objects_skipped(built):
    names = [e["name"] for s in built[0].sections.values() for e in s]
    assert "Sphere_hidden_render" not in names and "Sphere_hidden_eye" not in names


def test_lights(built):
    f, _, facts, objs, _ = built
    lights = f.by_name("LIGHTS")
    assert [e["name"] for e in f.entries("LIGHTS")] == sorted(lights)
    p = lights["L_point"]
    assert p["light_type"] == "POINT" and close(p["intensity"], 123.0)
    assert close(p["color"], [1.0, 0.5, 0.25]) and close(p["shadow_soft_size"], 0.25)
    assert p["use_soft_falloff"] == 0 and p["cast_shadows"] == 1
    # Light.exposure is newer than Blender 4.2: there the exporter writes 0
    assert close(p["exposure"], getattr(objs["L_point"].data, "exposure", 0.0))
    s = lights["L_sun"]
    assert s["light_type"] == "SUN" and close(s["angle"], 0.1) and s["cast_shadows"] == 0
    sp = lights["L_spot"]
    assert close(sp["spot_size"], 0.9) and close(sp["spot_blend"], 0.3)
    a = lights["L_area"]
    assert a["area_shape"] == "RECTANGLE" and close(a["area_size"], 2.0)
    assert close(a["area_size_y"], 0.5) and a["visible_camera"] == 1
    assert close(a["matrix"], facts["L_area"], 1e-6)
    for name in ("L_sun", "L_spot", "L_area"):
        m = Matrix(facts[name])
        down = (m.to_3x3() @ Vector((0, 0, -1))).normalized()
        assert close(lights[name]["direction"], list(down), 1e-6), name
    for name, e in lights.items():
        assert close(e["location"], [row[3] for row in facts[name][:3]], 1e-6)


def test_cameras(built):
    f, _, facts, objs, _ = built
    cams = f.entries("CAMERAS")
    assert [c["name"] for c in cams] == ["MainCam", "ACam"]
    main, other = cams
    for cam in cams:
        m = Matrix(facts[cam["name"]])
        assert close(cam["location"], list(m.translation), 1e-6)
        assert close(cam["gaze"], list((m.to_3x3() @ Vector((0, 0, -1))).normalized()), 1e-6)
        assert close(cam["up"], list((m.to_3x3() @ Vector((0, 1, 0))).normalized()), 1e-6)
        assert cam["resolution"] == [320, 240]
    assert close(main["focal"], 50.0) and close(other["focal"], 35.0)
    assert main["sensor_fit"] == "VERTICAL" and close(main["shift"], [0.1, 0.0])
    gaze = Vector(main["gaze"])
    target = Matrix(facts["Sphere_A"]).translation
    assert main["dof_enabled"] == 1 and main["focus_distance"] > 0
    assert close(main["focus_distance"], (target - Vector(main["location"])).dot(gaze), 1e-5)
    assert close(other["focus_distance"], 4.5)


def test_apply_modifiers_off(built, tmp_path):
    result, _ = export(tmp_path / "nomod.txt", apply_modifiers=False)
    rounded = result.by_name("MESHES")["Rounded"]
    assert len(rounded["faces"]) == 12 and len(rounded["vertices"]) == 24


def test_selection_only(built, tmp_path):
    objs = built[3]
    for ob in bpy.context.view_layer.objects:
        ob.select_set(False)
    objs["Cone_A"].select_set(True)
    objs["L_sun"].select_set(True)
    result, _ = export(tmp_path / "sel.txt", selection_only=True)
    counts = {s: len(v) for s, v in result.sections.items() if s != "SCENE_SETTINGS"}
    assert counts == {"CAMERAS": 0, "LIGHTS": 1, "SPHERES": 0, "CUBES": 0, "PLANES": 0,
                      "TORUSES": 0, "CYLINDERS": 0, "CONES": 1, "MESHES": 0}


def test_every_written_key_is_documented(built):
    assert written_keys(built[4]) - (spec_keys() | added_keys()) == set()


def test_raytracer_info_reads_built_scene(built):
    info = check_with_raytracer(built[4], built[0])
    if "triangles" in info:
        assert info["triangles"] == sum(len(e["faces"]) for e in built[0].entries("MESHES"))


def test_geometry_nodes_instances(tmp_path):
    """Instance on Points of an object: three spheres, expanded with their matrices."""
    scene = empty_scene()
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5)
    src = bpy.context.active_object
    src.name = "Sphere_src"
    src.hide_render = True  # only its instances render
    owner = bpy.data.objects.new("Scatter", bpy.data.meshes.new("ScatterMesh"))
    scene.collection.objects.link(owner)
    owner.location = (0, 0, 2)
    tree = bpy.data.node_groups.new("scatter", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    line = tree.nodes.new("GeometryNodeMeshLine")
    line.inputs["Count"].default_value = 3
    line.inputs["Offset"].default_value = (2.0, 0.0, 0.0)
    points = tree.nodes.new("GeometryNodeMeshToPoints")
    info = tree.nodes.new("GeometryNodeObjectInfo")
    info.inputs["Object"].default_value = src
    inst = tree.nodes.new("GeometryNodeInstanceOnPoints")
    out = tree.nodes.new("NodeGroupOutput")
    tree.links.new(line.outputs["Mesh"], points.inputs["Mesh"])
    tree.links.new(points.outputs["Points"], inst.inputs["Points"])
    tree.links.new(info.outputs["Geometry"], inst.inputs["Instance"])
    tree.links.new(inst.outputs["Instances"], out.inputs[0])
    owner.modifiers.new("scatter", "NODES").node_group = tree
    f, warnings = export(tmp_path / "gn.txt")
    spheres = f.entries("SPHERES")
    assert len(spheres) == 3, (warnings, [e["name"] for s in f.sections.values() for e in s])
    assert sorted(e["name"] for e in spheres) == ["Scatter/Sphere", "Scatter/Sphere.1",
                                                  "Scatter/Sphere.2"]
    xs = sorted(e["location"][0] for e in spheres)
    assert close(xs, [0.0, 2.0, 4.0], 1e-6)
    assert all(close(e["location"][2], 2.0, 1e-6) and close(e["scale"], [0.5] * 3, 1e-6)
               for e in spheres)
