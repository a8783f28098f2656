"""Every warning path: a scene that triggers it, and the exported fallback."""
import os

from conftest import bpy, empty_scene, export

import scene_reader
from test_materials_motion import close, mesh_object, node_material


def _diffuse_fed_by(tree, out, node, output="Color"):
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(node.outputs[output], diffuse.inputs["Color"])
    tree.links.new(diffuse.outputs[0], out.inputs["Surface"])
    return diffuse


def test_unsupported_node_warns_with_object_material_node(tmp_path):
    empty_scene()
    mat, tree, out = node_material("Noisy")
    noise = tree.nodes.new("ShaderNodeAmbientOcclusion")  # a node the renderer does not evaluate
    noise.name = "My Noise"
    diffuse = _diffuse_fed_by(tree, out, noise)
    diffuse.inputs["Color"].default_value = (0.3, 0.6, 0.9, 1)
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "n.txt")
    assert len(warnings) == 1
    assert warnings[0].startswith("warning: object 'Thing', material 'Noisy', node 'My Noise': ")
    e = f.by_name("MESHES")["Thing"]
    assert close(e["material_diffuse"], [0.3, 0.6, 0.9])  # the socket's own value


def test_color_ramp_is_a_node_graph(tmp_path):
    empty_scene()
    mat, tree, out = node_material("Ramp")
    ramp = tree.nodes.new("ShaderNodeValToRGB")  # black -> white
    _diffuse_fed_by(tree, out, ramp)
    mesh_object("Thing", mat)
    _, warnings = export(tmp_path / "r.txt")
    assert not warnings
    assert "ValToRGB interpolation=LINEAR stops=0:0,0,0,1;1:1,1,1,1 fac=0.5" in (tmp_path / "r.txt").read_text()


def test_a_b_spline_color_ramp_is_baked_by_blender(tmp_path):
    """Interpolations the renderer does not compute from stops: Blender evaluates the ramp
    and the file carries its table, as Cycles bakes it."""
    empty_scene()
    mat, tree, out = node_material("Ramp")
    ramp = tree.nodes.new("ShaderNodeValToRGB")  # black -> white
    ramp.color_ramp.interpolation = "B_SPLINE"
    _diffuse_fed_by(tree, out, ramp)
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "r.txt")
    assert not warnings
    line = next(l for l in (tmp_path / "r.txt").read_text().splitlines() if " ValToRGB " in l)
    table = line.split("table=")[1].split()[0].split(";")
    assert len(table) == 256
    middle = [float(v) for v in table[128].split(",")]
    assert close(middle, list(ramp.color_ramp.evaluate(128 / 255)), 1e-6)


def test_unsupported_shader_and_linked_mix_factor(tmp_path):
    empty_scene()
    mat, tree, out = node_material("Odd")
    mix = tree.nodes.new("ShaderNodeMixShader")
    fresnel = tree.nodes.new("ShaderNodeFresnel")
    toon = tree.nodes.new("ShaderNodeBsdfToon")
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(fresnel.outputs[0], mix.inputs[0])
    tree.links.new(diffuse.outputs[0], mix.inputs[1])
    tree.links.new(toon.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], out.inputs["Surface"])
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "o.txt")
    text = "\n".join(warnings)
    assert "node 'Fresnel'" in text and "node 'Toon BSDF'" in text
    lobes = scene_reader.lobes(f.by_name("MESHES")["Thing"])
    assert [kind for kind, _ in lobes] == ["DIFFUSE", "DIFFUSE"]
    assert close([row[0] for _, row in lobes], [0.5, 0.5])  # the factor socket's value 0.5


def _image_material(name, filepath):
    mat, tree, out = node_material(name)
    tex = tree.nodes.new("ShaderNodeTexImage")
    img = bpy.data.images.new("img", 4, 4)
    img.source = "FILE"
    img.filepath = filepath
    tex.image = img
    _diffuse_fed_by(tree, out, tex)
    return mat


def test_missing_texture(tmp_path):
    empty_scene()
    mat = _image_material("Textured", "/nonexistent/dir/missing_tex.png")
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "t.txt")
    assert len(warnings) == 1
    assert warnings[0].startswith("warning: object 'Thing', material 'Textured', "
                                  "node 'Image Texture': texture file not found")
    assert "missing_tex.png" in warnings[0]
    assert "material_texture" not in f.by_name("MESHES")["Thing"]


def test_texture_found_by_name_next_to_blend_and_copied(tmp_path):
    from PIL import Image
    empty_scene()
    Image.new("RGB", (4, 4), (200, 100, 50)).save(tmp_path / "wood.png")
    mat = _image_material("Textured", "/Users/somebody/elsewhere/wood.png")
    mesh_object("Thing", mat)
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "scene.blend"))
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    f, warnings = export(out_dir / "t.txt", copy_textures=True)
    assert warnings == []
    e = f.by_name("MESHES")["Thing"]
    assert e["material_texture"] == "wood.png" and os.path.isfile(out_dir / "wood.png")
    assert e["material_texture_coordinates"] == "UV"
    assert e["material_bsdf_diffuse"][0][-1] == 1  # the diffuse colour is textured
    f2, _ = export(out_dir / "t2.txt")  # without copying: a path relative to the output
    assert f2.by_name("MESHES")["Thing"]["material_texture"] == os.path.join("..", "wood.png")


def test_fake_sphere_exported_as_mesh(tmp_path):
    empty_scene()
    bpy.ops.mesh.primitive_cube_add()
    ob = bpy.context.active_object
    ob.name = "Sphere_fake"
    bpy.ops.mesh.primitive_uv_sphere_add(location=(3, 0, 0))
    real = bpy.context.active_object
    real.name = "Sphere_real"
    real.data.vertices[0].co.x += 0.5  # dented: no longer a sphere
    real.name = "Sphere_dented"
    f, warnings = export(tmp_path / "s.txt")
    assert sorted(e["name"] for e in f.entries("MESHES")) == ["Sphere_dented", "Sphere_fake"]
    assert f.entries("SPHERES") == []
    assert len(warnings) == 2
    assert all("the name says 'sphere' but the mesh is not Blender's sphere primitive" in w
               for w in warnings)
    assert any(w.startswith("warning: object 'Sphere_fake': ") for w in warnings)


def test_modifier_breaks_primitive(tmp_path):
    empty_scene()
    bpy.ops.mesh.primitive_cube_add()
    ob = bpy.context.active_object
    ob.name = "Cube_bevelled"
    ob.modifiers.new("bevel", "BEVEL")
    f, warnings = export(tmp_path / "b.txt")
    assert [e["name"] for e in f.entries("MESHES")] == ["Cube_bevelled"]
    assert "8 vertices" not in warnings[0] and "cube" in warnings[0]
    f, warnings = export(tmp_path / "b2.txt", apply_modifiers=False)
    assert [e["name"] for e in f.entries("CUBES")] == ["Cube_bevelled"] and warnings == []


def test_world_environment_texture_warns(tmp_path):
    scene = empty_scene()
    world = bpy.data.worlds.new("Sky")
    scene.world = world
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True
    tree = world.node_tree
    env = tree.nodes.new("ShaderNodeTexEnvironment")
    tree.links.new(env.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    # No image: Cycles shows its missing-image magenta, and so does the export's graph.
    f, warnings = export(tmp_path / "w.txt")
    assert len(warnings) == 1
    assert warnings[0].startswith("warning: world 'Sky', node 'Environment Texture': ")
    assert "magenta" in warnings[0]
    assert "RGB color=1,0,1" in (tmp_path / "w.txt").read_text()
    # An image that exists: the world is its graph, the image written beside the scene.
    from PIL import Image
    Image.new("RGB", (4, 2), (10, 20, 30)).save(tmp_path / "sky.png")
    env.image = bpy.data.images.load(str(tmp_path / "sky.png"))
    f, warnings = export(tmp_path / "w2.txt")
    text = (tmp_path / "w2.txt").read_text()
    assert warnings == [] and " TexEnvironment image=" in text and "world_nodes" in text
    # The background keys keep the Background's own colour, for the seed's readers.
    assert close(f.settings["background_color"],
                 list(tree.nodes["Background"].inputs["Color"].default_value)[:3])


def test_primitive_word_in_mesh_name_with_modifier(tmp_path):
    """The mesh (not the object) is named Sphere; a modifier makes it something else.
    Blender 5 renames evaluated meshes, so the word must come from the original data."""
    empty_scene()
    bpy.ops.mesh.primitive_uv_sphere_add()
    ob = bpy.context.active_object
    ob.name = "Thing"
    assert ob.data.name.startswith("Sphere")
    f, warnings = export(tmp_path / "a.txt")
    assert [e["name"] for e in f.entries("SPHERES")] == ["Thing"] and warnings == []
    ob.modifiers.new("subsurf", "SUBSURF").levels = 1  # pulls vertices inside the sphere
    bpy.context.view_layer.update()
    f, warnings = export(tmp_path / "b.txt")
    assert [e["name"] for e in f.entries("MESHES")] == ["Thing"]
    assert len(warnings) == 1 and "the name says 'sphere'" in warnings[0]


def test_procedural_textures_are_a_node_graph(tmp_path):
    """A Noise into a Voronoi's vector, its Distance into a colour: written as lines with
    Blender's settings and the textures' enabled inputs; a 1D Noise writes no vector."""
    empty_scene()
    mat, tree, out = node_material("Procedural")
    noise = tree.nodes.new("ShaderNodeTexNoise")
    noise.noise_type = "RIDGED_MULTIFRACTAL"
    voronoi = tree.nodes.new("ShaderNodeTexVoronoi")
    voronoi.feature = "F2"
    tree.links.new(noise.outputs["Color"], voronoi.inputs["Vector"])
    one_d = tree.nodes.new("ShaderNodeTexNoise")
    one_d.noise_dimensions = "1D"
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    tree.links.new(one_d.outputs[0], mix.inputs[0])  # Factor: Noise's Fac ("Factor" in 5.0)
    tree.links.new(voronoi.outputs["Distance"], mix.inputs[6])
    _diffuse_fed_by(tree, out, mix, 2)
    mesh_object("Thing", mat)
    _, warnings = export(tmp_path / "p.txt")
    assert not warnings
    text = (tmp_path / "p.txt").read_text()
    assert "0 TexNoise noise_dimensions=1D noise_type=FBM normalize=1 w=0 scale=5 detail=2 " in text
    assert "2 TexNoise noise_dimensions=3D noise_type=RIDGED_MULTIFRACTAL normalize=1 vector=@1.Generated" in text
    assert "3 TexVoronoi voronoi_dimensions=3D feature=F2 distance=EUCLIDEAN normalize=0 vector=@2.Color" in text
    assert "factor=@0.Fac a=@3.Distance" in text


def test_a_textures_own_mapping_is_named_as_dropped(tmp_path):
    empty_scene()
    mat, tree, out = node_material("Moved")
    wave = tree.nodes.new("ShaderNodeTexWave")
    wave.texture_mapping.translation = (0.5, 0, 0)
    _diffuse_fed_by(tree, out, wave)
    mesh_object("Thing", mat)
    _, warnings = export(tmp_path / "m.txt")
    assert any("Texture Mapping is not exported" in w for w in warnings)
    assert "TexWave wave_type=BANDS" in (tmp_path / "m.txt").read_text()


def test_denoising_settings_are_written(tmp_path):
    """Render > Denoise travels with its passes, prefilter and quality. (Files that name the
    OptiX denoiser get a warning that Open Image Denoise is used; this Blender, without an
    NVIDIA GPU, cannot set it.)"""
    empty_scene()
    cycles = bpy.context.scene.cycles
    cycles.use_denoising = True
    cycles.denoising_input_passes = "RGB_ALBEDO"
    cycles.denoising_prefilter = "FAST"
    cycles.denoising_quality = "BALANCED"
    _, warnings = export(tmp_path / "d.txt")
    lines = (tmp_path / "d.txt").read_text().splitlines()
    for line in ("denoising 1", "denoising_input_passes RGB_ALBEDO", "denoising_prefilter FAST",
                 "denoising_quality BALANCED"):
        assert line in lines
    assert not warnings
