"""Node materials flattened into lobes, texture mapping, world, motion blur, frame."""

import pytest
from conftest import bpy, empty_scene, export, linear_keys

import scene_reader

TOL = 1e-6


def close(a, b, tol=TOL):
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(close(x, y, tol) for x, y in zip(a, b))
    return abs(a - b) <= tol


def node_material(name):
    mat = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        mat.use_nodes = True
    tree = mat.node_tree
    for n in list(tree.nodes):
        if n.bl_idname != "ShaderNodeOutputMaterial":
            tree.nodes.remove(n)
    return mat, tree, tree.nodes["Material Output"]


def mesh_object(name, material=None, location=(0, 0, 0)):
    bpy.ops.mesh.primitive_cube_add(location=location)
    ob = bpy.context.active_object
    ob.name = name
    ob.data.name = name + "Mesh"  # keeps "Thing" a mesh: the cube's data is named "Cube"
    if material is not None:
        ob.data.materials.append(material)
    return ob


def test_mix_add_principled_flattened(tmp_path):
    empty_scene()
    mat, tree, out = node_material("Layered")
    mix = tree.nodes.new("ShaderNodeMixShader")
    mix.inputs[0].default_value = 0.25
    add = tree.nodes.new("ShaderNodeAddShader")
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.1, 0.2, 0.3, 1)
    emit = tree.nodes.new("ShaderNodeEmission")
    emit.inputs["Color"].default_value = (1, 0.5, 0, 1)
    emit.inputs["Strength"].default_value = 4.0
    pr = tree.nodes.new("ShaderNodeBsdfPrincipled")
    values = {"Base Color": (0.9, 0.5, 0.2, 1), "Metallic": 0.7, "Roughness": 0.2, "IOR": 1.45,
              "Transmission Weight": 0.1, "Specular IOR Level": 0.4, "Coat Weight": 0.3,
              "Coat Roughness": 0.05, "Coat IOR": 1.6, "Emission Strength": 0.0, "Alpha": 0.9}
    for k, v in values.items():
        pr.inputs[k].default_value = v
    links = tree.links
    links.new(diffuse.outputs[0], add.inputs[0])
    links.new(emit.outputs[0], add.inputs[1])
    links.new(add.outputs[0], mix.inputs[1])
    links.new(pr.outputs[0], mix.inputs[2])
    links.new(mix.outputs[0], out.inputs["Surface"])
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "m.txt")
    assert warnings == []
    e = f.by_name("MESHES")["Thing"]
    lobes = scene_reader.lobes(e)
    assert [kind for kind, _ in lobes] == ["DIFFUSE", "EMISSION", "PRINCIPLED"]
    rows = [row for _, row in lobes]
    assert close([r[0] for r in rows], [0.75, 0.75, 0.25])
    assert close(rows[0][1:], [0.1, 0.2, 0.3, 0.0, 0])
    assert close(rows[1][1:], [1.0, 0.5, 0.0, 4.0, 0])
    assert close(rows[2][1:], [0.9, 0.5, 0.2, 0.7, 0.2, 1.45, 0.1, 0.4, 0.3, 0.05, 1.6,
                               1.0, 1.0, 1.0, 0.0, 0.9, 0], 1e-6)
    # Whitted keys (docs/exporter.md)
    assert close(e["material_emission_strength"], 3.0)
    assert close(e["material_emission"], [1.0, 0.5, 0.0])
    assert close(e["material_reflectivity"], 0.25 * 0.7 * 0.15)
    assert close(e["material_glossiness"], 0.8)
    assert close(e["material_shininess"], 120 * 0.8 ** 2.5, 1e-6)
    assert e["material_name"] == "Layered"


def test_sharp_glossy_and_glass_whitted_keys(tmp_path):
    empty_scene()
    mat, tree, out = node_material("Mirrorish")
    mix = tree.nodes.new("ShaderNodeMixShader")
    mix.inputs[0].default_value = 0.6
    glossy = tree.nodes.new("ShaderNodeBsdfAnisotropic")
    glossy.inputs["Roughness"].default_value = 0.0
    glossy.inputs["Color"].default_value = (0.9, 0.8, 0.7, 1)
    glass = tree.nodes.new("ShaderNodeBsdfGlass")
    glass.inputs["IOR"].default_value = 1.33
    tree.links.new(glass.outputs[0], mix.inputs[1])
    tree.links.new(glossy.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], out.inputs["Surface"])
    mesh_object("Thing", mat)
    e = export(tmp_path / "g.txt")[0].by_name("MESHES")["Thing"]
    assert close(e["material_reflectivity"], 0.6)  # a sharp glossy is a mirror
    assert close(e["material_specular"], [0.9, 0.8, 0.7])
    assert close(e["material_transparency"], 0.4)
    assert close(e["material_refractive_index"], 1.33)
    assert close(e["material_diffuse"], [0.0, 0.0, 0.0])
    assert [kind for kind, _ in scene_reader.lobes(e)] == ["GLOSSY", "GLASS"]


def test_checker_with_mapping_and_object_coordinates(tmp_path):
    empty_scene()
    mat, tree, out = node_material("Checkers")
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    checker = tree.nodes.new("ShaderNodeTexChecker")
    checker.inputs["Scale"].default_value = 7.0
    checker.inputs["Color1"].default_value = (1, 0, 0, 1)
    checker.inputs["Color2"].default_value = (0, 0, 1, 1)
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.inputs["Location"].default_value = (0.1, 0.2, 0.3)
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, 0.5)
    mapping.inputs["Scale"].default_value = (2.0, 2.0, 1.0)
    coords = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(coords.outputs["Object"], mapping.inputs["Vector"])
    tree.links.new(mapping.outputs[0], checker.inputs["Vector"])
    tree.links.new(checker.outputs["Color"], diffuse.inputs["Color"])
    tree.links.new(diffuse.outputs[0], out.inputs["Surface"])
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "c.txt")
    assert warnings == []
    e = f.by_name("MESHES")["Thing"]
    assert close(e["material_checker_color1"], [1, 0, 0]) and \
        close(e["material_checker_color2"], [0, 0, 1])
    assert close(e["material_checker_scale"], 7.0)
    assert e["material_texture_coordinates"] == "OBJECT"
    assert close(e["material_texture_mapping_location"], [0.1, 0.2, 0.3])
    assert close(e["material_texture_mapping_rotation"], [0.0, 0.0, 0.5])
    assert close(e["material_texture_mapping_scale"], [2.0, 2.0, 1.0])
    assert "material_texture" not in e


def test_checker_default_coordinates_are_generated(tmp_path):
    empty_scene()
    mat, tree, out = node_material("Checkers")
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    checker = tree.nodes.new("ShaderNodeTexChecker")
    tree.links.new(checker.outputs["Color"], diffuse.inputs["Color"])
    tree.links.new(diffuse.outputs[0], out.inputs["Surface"])
    mesh_object("Thing", mat)
    e = export(tmp_path / "c.txt")[0].by_name("MESHES")["Thing"]
    assert e["material_texture_coordinates"] == "GENERATED"


def test_world_background_and_colour_management(tmp_path):
    scene = empty_scene()
    world = bpy.data.worlds.new("W")
    scene.world = world
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True
    tree = world.node_tree
    if tree is None or "Background" not in tree.nodes:
        pytest.skip("cannot build a world node tree in this Blender")
    bg = tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0.2, 0.4, 0.8, 1)
    bg.inputs["Strength"].default_value = 2.5
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.exposure = 0.5
    scene.view_settings.gamma = 1.2
    scene.cycles.samples = 17
    scene.cycles.glossy_bounces = 7
    scene.cycles.sample_clamp_direct = 3.0
    scene.cycles.filter_width = 2.0
    scene.cycles.caustics_refractive = False
    f, warnings = export(tmp_path / "w.txt")
    s = f.settings
    assert warnings == []
    assert close(s["background_color"], [0.2, 0.4, 0.8]) and close(s["background_strength"], 2.5)
    assert s["view_transform"] == "Standard" and close(s["exposure"], 0.5)
    assert close(s["gamma"], 1.2) and s["samples"] == 17 and s["glossy_bounces"] == 7
    assert close(s["clamp_direct"], 3.0) and close(s["filter_width"], 2.0)
    assert s["caustics_refractive"] == 0 and s["caustics_reflective"] == 1


def test_world_graph_visibility_and_sampling(tmp_path):
    """A world whose Background reads a texture is written whole as a graph, with its ray
    visibility and Cycles' sampling method; Fast GI, which is not rendered, is reported."""
    scene = empty_scene()
    world = bpy.data.worlds.new("W")
    scene.world = world
    tree = world.node_tree
    grad = tree.nodes.new("ShaderNodeTexGradient")
    tree.links.new(grad.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    world.cycles_visibility.glossy = False
    world.cycles.sampling_method = "MANUAL"
    world.cycles.sample_map_resolution = 512
    scene.cycles.use_fast_gi = True
    f, warnings = export(tmp_path / "w.txt")
    text = (tmp_path / "w.txt").read_text()
    assert "world_nodes 4" in text and " TexGradient " in text and " Background color=@" in text
    assert "world_visible_glossy 0" in text and "world_visible_diffuse 1" in text
    assert "world_sampling MANUAL" in text and "world_map_resolution 512" in text
    assert [w for w in warnings if "Fast GI" in w], warnings
    assert len(warnings) == 1, warnings


def _animated_scene():
    scene = empty_scene()
    ob = mesh_object("Cube_moving")
    ob.location = (0, 0, 0)
    ob.keyframe_insert("location", frame=1)
    ob.location = (4, 0, 0)
    ob.keyframe_insert("location", frame=5)
    linear_keys(ob)
    mesh_object("Cube_still", location=(0, 3, 0))
    return scene, ob


def test_motion_blur_matrices(tmp_path):
    scene, ob = _animated_scene()
    scene.frame_set(3)
    scene.render.use_motion_blur = True
    scene.render.motion_blur_shutter = 0.5
    f, warnings = export(tmp_path / "mb.txt")
    cubes = f.by_name("CUBES")
    moving, still = cubes["Cube_moving"], cubes["Cube_still"]
    assert moving["motion_blur"] == 1
    assert close(moving["matrix_t0"][0][3], (2.75 - 1) * 1.0, 1e-5)  # x = (t-1) m/frame
    assert close(moving["matrix_t1"][0][3], (3.25 - 1) * 1.0, 1e-5)
    assert close(moving["matrix"][0][3], 2.0, 1e-5)
    assert "motion_blur" not in still
    assert f.settings["motion_blur"] == 1 and scene.frame_current == 3
    ob.cycles.use_motion_blur = False  # the object's own switch
    f, _ = export(tmp_path / "mb_off.txt")
    assert "motion_blur" not in f.by_name("CUBES")["Cube_moving"]


def test_frame_option(tmp_path):
    scene, ob = _animated_scene()
    scene.frame_set(1)
    f, _ = export(tmp_path / "f.txt", frame=5)
    assert close(f.by_name("CUBES")["Cube_moving"]["translation"][0], 4.0, 1e-6)
    assert f.settings["frame_current"] == 5
    assert scene.frame_current == 1  # the scene's frame is restored


def test_multi_material_mesh_split(tmp_path):
    empty_scene()
    red, _, _ = node_material("Red")
    blue, _, _ = node_material("Blue")
    ob = mesh_object("Dual")
    ob.data.materials.append(red)
    ob.data.materials.append(blue)
    for i, poly in enumerate(ob.data.polygons):
        poly.material_index = 1 if i < 2 else 0
    f, _ = export(tmp_path / "mm.txt")
    meshes = f.by_name("MESHES")
    assert sorted(meshes) == ["Dual.Blue", "Dual.Red"]
    assert len(meshes["Dual.Blue"]["faces"]) == 4 and len(meshes["Dual.Red"]["faces"]) == 8
    assert meshes["Dual.Blue"]["material_name"] == "Blue"


def test_text_and_metaball_become_meshes(tmp_path):
    scene = empty_scene()
    text = bpy.data.objects.new("Title", bpy.data.curves.new("Title", "FONT"))
    text.data.body = "Hi"
    scene.collection.objects.link(text)
    mball = bpy.data.metaballs.new("Blob")
    mball.elements.new()
    scene.collection.objects.link(bpy.data.objects.new("Blob", mball))
    f, warnings = export(tmp_path / "tm.txt")
    meshes = f.by_name("MESHES")
    assert sorted(meshes) == ["Blob", "Title"], warnings
    assert all(len(e["faces"]) > 10 for e in meshes.values())


@pytest.mark.skipif(bpy.app.version >= (5, 0, 0),
                    reason="Blender 5 always uses nodes for worlds and materials")
def test_world_and_material_without_nodes(tmp_path):
    """Blender 4.x: use_nodes off means world.color and material.diffuse_color."""
    scene = empty_scene()
    scene.world = world = bpy.data.worlds.new("Flat")
    world.use_nodes = False
    world.color = (0.1, 0.2, 0.3)
    mat = bpy.data.materials.new("Plain")
    mat.use_nodes = False
    mat.diffuse_color = (0.7, 0.6, 0.5, 1.0)
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "nn.txt")
    assert warnings == []
    assert close(f.settings["background_color"], [0.1, 0.2, 0.3])
    assert close(f.settings["background_strength"], 1.0)
    assert close(f.by_name("MESHES")["Thing"]["material_diffuse"], [0.7, 0.6, 0.5])
