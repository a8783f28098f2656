"""One small scene per remaining warning of the converters (test_warnings.py has the main ones).

Each case builds a material (or a light, camera, world, object) that triggers exactly the
situation, and checks the warning names the object, material and node.
"""
import pytest
from conftest import bpy, empty_scene, export
from test_materials_motion import mesh_object, node_material


@pytest.fixture
def png(tmp_path):
    from PIL import Image
    path = tmp_path / "t.png"
    Image.new("RGB", (2, 2), (10, 20, 30)).save(path)
    return str(path)


def _image(tree, png):
    node = tree.nodes.new("ShaderNodeTexImage")
    node.image = bpy.data.images.load(png, check_existing=True)
    return node


def _unheld(tree):
    """The output of a node a graph does not hold (Particle Info), so that a material
    using it takes the one-texture or lobes path and its warnings."""
    return tree.nodes.new("ShaderNodeParticleInfo").outputs["Location"]


def _image_through_uv_map(tree, png):
    """An image looked up through a node the renderer does not evaluate in a graph, so the
    material takes the one-texture path and its warnings."""
    node = _image(tree, png)
    tree.links.new(_unheld(tree), node.inputs["Vector"])
    return node


def _diffuse(tree, out):
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(d.outputs[0], out.inputs["Surface"])
    return d


def case_mapping_type(tree, out, png):
    d, img = _diffuse(tree, out), _image(tree, png)
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.vector_type = "TEXTURE"
    # Through a node a graph does not hold: the one-texture path (a graph would say TEXTURE
    # exactly).
    tree.links.new(_unheld(tree), mapping.inputs["Vector"])
    tree.links.new(mapping.outputs[0], img.inputs["Vector"])
    tree.links.new(img.outputs["Color"], d.inputs["Color"])
    return "Mapping", "Mapping type TEXTURE is treated as POINT"


def case_uv_map_node(tree, out, png):
    d, img = _diffuse(tree, out), _image(tree, png)
    uv = tree.nodes.new("ShaderNodeUVMap")
    uv.uv_map = "Second"
    # Through a Mapping whose scale a graph does not hold: the one-texture path, which
    # reads one UV map.
    mapping = tree.nodes.new("ShaderNodeMapping")
    tree.links.new(uv.outputs[0], mapping.inputs["Vector"])
    tree.links.new(_unheld(tree), mapping.inputs["Scale"])
    tree.links.new(mapping.outputs[0], img.inputs["Vector"])
    tree.links.new(img.outputs["Color"], d.inputs["Color"])
    return "UV Map", "is exported as the active UV map"


def case_vector_from_other_node(tree, out, png):
    d, img = _diffuse(tree, out), _image(tree, png)
    # Particle Info: a node a graph does not hold (Geometry would be written as a graph).
    tree.links.new(_unheld(tree), img.inputs["Vector"])
    tree.links.new(img.outputs["Color"], d.inputs["Color"])
    return "Particle Info", "as texture vector is not supported"


def case_projection(tree, out, png):
    # On the one-texture path (a graph says every projection exactly).
    d, img = _diffuse(tree, out), _image_through_uv_map(tree, png)
    img.projection = "BOX"
    tree.links.new(img.outputs["Color"], d.inputs["Color"])
    return "Image Texture", "image projection BOX is exported as FLAT"


def case_no_image(tree, out, png):
    d = _diffuse(tree, out)
    img = tree.nodes.new("ShaderNodeTexImage")
    tree.links.new(img.outputs["Color"], d.inputs["Color"])
    return "Image Texture", "Image Texture has no image"


def case_image_sequence(tree, out, png):
    # (Generated images are written out as files, as packed ones are.)
    d = _diffuse(tree, out)
    img = tree.nodes.new("ShaderNodeTexImage")
    img.image = bpy.data.images.load(png, check_existing=False)
    img.image.source = "SEQUENCE"
    tree.links.new(img.outputs["Color"], d.inputs["Color"])
    return "Image Texture", "has source SEQUENCE"


def case_two_textures(tree, out, png):
    mix = tree.nodes.new("ShaderNodeMixShader")
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    g = tree.nodes.new("ShaderNodeBsdfAnisotropic")
    tree.links.new(_image_through_uv_map(tree, png).outputs["Color"], d.inputs["Color"])
    tree.links.new(tree.nodes.new("ShaderNodeTexChecker").outputs["Color"], g.inputs["Color"])
    tree.links.new(d.outputs[0], mix.inputs[1])
    tree.links.new(g.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], out.inputs["Surface"])
    return "Glossy BSDF", "only one colour texture per material"


def _mix_color(tree, out, blend, fac, a, b):
    d = _diffuse(tree, out)
    mix = tree.nodes.new("ShaderNodeMixRGB")
    mix.blend_type = blend
    mix.inputs["Fac"].default_value = fac
    for sock, src in (("Color1", a), ("Color2", b)):
        if src is not None:
            tree.links.new(src.outputs["Color"], mix.inputs[sock])
    tree.links.new(mix.outputs[0], d.inputs["Color"])
    return mix


def case_mix_two_textures(tree, out, png):
    _mix_color(tree, out, "MULTIPLY", 1.0, _image_through_uv_map(tree, png),
               tree.nodes.new("ShaderNodeTexChecker"))
    return "Mix (Legacy)", "mixing two textures is not supported"


def case_partial_mix(tree, out, png):
    _mix_color(tree, out, "MIX", 0.5, _image_through_uv_map(tree, png), None)
    return "Mix (Legacy)", "exported as the texture alone"


def case_multiply_second_partial(tree, out, png):
    _mix_color(tree, out, "MULTIPLY", 0.5, None, _image_through_uv_map(tree, png))
    return "Mix (Legacy)", "second input of MULTIPLY at a factor below 1"


def case_blend_type(tree, out, png):
    # With nodes the renderer evaluates, the graph is exported as nodes; with one it does
    # not (a UV Map node) the one-texture path warns.
    _mix_color(tree, out, "SCREEN", 0.5, _image_through_uv_map(tree, png), None)
    return "Mix (Legacy)", "colour mix blend type SCREEN is not supported"


def case_bump_not_image(tree, out, png):
    d = _diffuse(tree, out)
    bump = tree.nodes.new("ShaderNodeBump")
    # a node the renderer does not evaluate (a Noise would make a surface graph)
    tree.links.new(tree.nodes.new("ShaderNodeAmbientOcclusion").outputs[0], bump.inputs["Height"])
    tree.links.new(bump.outputs[0], d.inputs["Normal"])
    return "Ambient Occlusion", "as Bump height is not supported"


def case_normal_map(tree, out, png):
    # A Normal Map is a graph node now; a Particle Info into Normal is not.
    d = _diffuse(tree, out)
    nm = tree.nodes.new("ShaderNodeParticleInfo")
    nm.name = "Normal Map"
    tree.links.new(nm.outputs["Location"], d.inputs["Normal"])
    return "Normal Map", "connected to Normal is not supported"


def case_unknown_attribute(tree, out, png):
    d = _diffuse(tree, out)
    attr = tree.nodes.new("ShaderNodeAttribute")
    attr.attribute_name = "Nope"
    tree.links.new(attr.outputs["Color"], d.inputs["Color"])
    return None, "attribute 'Nope' is not exported (the mesh has no such attribute); it renders black"


def case_anisotropy(tree, out, png):
    # The graph renders anisotropy; the rows do not, so with a node the graph cannot hold
    # beside it (into the colour) the rows are written and say so.
    g = tree.nodes.new("ShaderNodeBsdfAnisotropic")
    g.inputs["Anisotropy"].default_value = 0.5
    tree.links.new(_unheld(tree), g.inputs["Color"])
    tree.links.new(g.outputs[0], out.inputs["Surface"])
    return "Glossy BSDF", "glossy anisotropy is not exported in the lobe rows"


def case_subsurface(tree, out, png):
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    p.inputs["Subsurface Weight"].default_value = 0.5
    tree.links.new(p.outputs[0], out.inputs["Surface"])
    return "Principled BSDF", "subsurface scattering is rendered as diffuse of the base colour"


def case_thin_film_in_rows(tree, out, png):
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    p.inputs["Thin Film Thickness"].default_value = 400.0
    # Fed by a node a graph does not hold: the lobes path, which has no film.
    tree.links.new(_unheld(tree), p.inputs["Roughness"])
    tree.links.new(p.outputs[0], out.inputs["Surface"])
    return "Principled BSDF", "Principled BSDF's thin film is not exported in the lobe rows"


def case_emission_texture(tree, out, png):
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    tree.links.new(_image_through_uv_map(tree, png).outputs["Color"], p.inputs["Emission Color"])
    tree.links.new(p.outputs[0], out.inputs["Surface"])
    return "Image Texture", "ShaderNodeTexImage on Principled Emission Color is not exported"


def case_displacement(tree, out, png):
    _diffuse(tree, out)
    # Vector displacement: not a node a graph turns into a bump (Displacement is).
    disp = tree.nodes.new("ShaderNodeVectorDisplacement")
    disp.name = "Displacement"
    tree.links.new(disp.outputs[0], out.inputs["Displacement"])
    return "Displacement", "displacement is not exported"


def case_linked_float(tree, out, png):
    d = _diffuse(tree, out)
    math = tree.nodes.new("ShaderNodeMath")
    # Fed by a node a graph does not hold: the lobes path and its warning.
    tree.links.new(_unheld(tree), math.inputs[0])
    tree.links.new(math.outputs[0], d.inputs["Roughness"])
    return "Math", "connected to Diffuse BSDF.Roughness cannot be exported"


def case_no_output(tree, out, png):
    tree.nodes.remove(out)
    return None, "no Material Output node"


CASES = [case_mapping_type, case_uv_map_node, case_vector_from_other_node, case_projection,
         case_no_image, case_image_sequence, case_two_textures, case_mix_two_textures,
         case_partial_mix, case_multiply_second_partial, case_blend_type,
         case_bump_not_image, case_normal_map, case_unknown_attribute, case_anisotropy, case_subsurface, case_thin_film_in_rows, case_emission_texture, case_displacement,
         case_linked_float, case_no_output]


@pytest.mark.parametrize("case", CASES, ids=[c.__name__[5:] for c in CASES])
def test_material_warning(case, png, tmp_path):
    empty_scene()
    mat, tree, out = node_material("M")
    node, text = case(tree, out, png)
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "w.txt")
    if case is case_no_output:  # black: an empty lobe list, not the default grey
        thing = f.by_name("MESHES")["Thing"]
        assert thing["material_bsdf_diffuse"] == [] and thing["material_diffuse"] == [0.0] * 3
    where = "warning: object 'Thing', material 'M'" + (f", node '{node}'" if node else "") + ": "
    assert any(w.startswith(where) and text in w for w in warnings), warnings


def test_world_surface_not_background(tmp_path):
    """An Emission drives the world as a Background does (Cycles sums both into one
    emission), so it is written as a graph; a node the renderer does not evaluate behind the
    world's Surface is reported, naming the world and the node."""
    scene = empty_scene()
    scene.world = world = bpy.data.worlds.new("W")
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True
    tree = world.node_tree
    emission = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(emission.outputs[0], tree.nodes["World Output"].inputs["Surface"])
    _, warnings = export(tmp_path / "w.txt")
    assert warnings == [] and " Emission " in (tmp_path / "w.txt").read_text()
    ao = tree.nodes.new("ShaderNodeAmbientOcclusion")
    tree.links.new(ao.outputs["Color"], emission.inputs["Color"])
    _, warnings = export(tmp_path / "w2.txt")
    assert warnings and warnings[0].startswith("warning: world 'W', node 'Emission': ")


def test_light_camera_and_object_type_warnings(tmp_path):
    scene = empty_scene()
    area = bpy.data.lights.new("Panel", "AREA")
    area.spread = 1.0
    scene.collection.objects.link(bpy.data.objects.new("Panel", area))
    cam = bpy.data.cameras.new("Pano")
    cam.type = "PANO"
    scene.collection.objects.link(bpy.data.objects.new("Pano", cam))
    ortho = bpy.data.cameras.new("Ortho")
    ortho.type = "ORTHO"
    scene.collection.objects.link(bpy.data.objects.new("Ortho", ortho))
    scene.collection.objects.link(bpy.data.objects.new("Fog", bpy.data.volumes.new("Fog")))
    _, warnings = export(tmp_path / "w.txt")
    assert "warning: object 'Panel': area light spread below 180 degrees is not exported" \
        in warnings
    assert any(w.startswith("warning: object 'Pano': camera type PANO") for w in warnings)
    assert not any("'Ortho'" in w for w in warnings), warnings
    assert "warning: object 'Fog': object type VOLUME is not exported" in warnings


def graph_vector_from_geometry(tree, out, png):
    """An image through Geometry's Position: a colour graph (the colour alone needs one)."""
    d, img = _diffuse(tree, out), _image(tree, png)
    tree.links.new(tree.nodes.new("ShaderNodeNewGeometry").outputs["Position"], img.inputs["Vector"])
    tree.links.new(img.outputs["Color"], d.inputs["Color"])


def graph_two_textures(tree, out, png):
    mix = tree.nodes.new("ShaderNodeMixShader")
    d = tree.nodes.new("ShaderNodeBsdfDiffuse")
    g = tree.nodes.new("ShaderNodeBsdfAnisotropic")
    tree.links.new(_image(tree, png).outputs["Color"], d.inputs["Color"])
    tree.links.new(tree.nodes.new("ShaderNodeTexChecker").outputs["Color"], g.inputs["Color"])
    tree.links.new(d.outputs[0], mix.inputs[1])
    tree.links.new(g.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], out.inputs["Surface"])


def graph_emission_texture(tree, out, png):
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    tree.links.new(_image(tree, png).outputs["Color"], p.inputs["Emission Color"])
    tree.links.new(p.outputs[0], out.inputs["Surface"])


def graph_thin_films(tree, out, png):
    # Principled, Metallic and Glass with films: the lobe rows carry none.
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    metal = tree.nodes.new("ShaderNodeBsdfMetallic")
    glass = tree.nodes.new("ShaderNodeBsdfGlass")
    for node, thickness in ((p, 500.0), (metal, 300.0), (glass, 250.0)):
        node.inputs["Thin Film Thickness"].default_value = thickness
        node.inputs["Thin Film IOR"].default_value = 1.4
    mix, add = tree.nodes.new("ShaderNodeMixShader"), tree.nodes.new("ShaderNodeAddShader")
    tree.links.new(p.outputs[0], mix.inputs[1])
    tree.links.new(metal.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], add.inputs[0])
    tree.links.new(glass.outputs[0], add.inputs[1])
    tree.links.new(add.outputs[0], out.inputs["Surface"])


def graph_linked_float(tree, out, png):
    d = _diffuse(tree, out)
    tree.links.new(tree.nodes.new("ShaderNodeMath").outputs[0], d.inputs["Roughness"])


def graph_value_into_surface(tree, out, png):
    # Cycles makes a colour linked to a shader socket an Emission of that colour.
    tree.links.new(tree.nodes.new("ShaderNodeRGB").outputs[0], out.inputs["Surface"])


def graph_displacement_as_bump(tree, out, png):
    _diffuse(tree, out)
    disp = tree.nodes.new("ShaderNodeDisplacement")
    checker = tree.nodes.new("ShaderNodeTexChecker")
    tree.links.new(checker.outputs["Fac"], disp.inputs["Height"])
    tree.links.new(disp.outputs[0], out.inputs["Displacement"])


def graph_bump_from_a_ramp(tree, out, png):
    d = _diffuse(tree, out)
    bump = tree.nodes.new("ShaderNodeBump")
    ramp = tree.nodes.new("ShaderNodeValToRGB")
    tree.links.new(tree.nodes.new("ShaderNodeTexChecker").outputs["Fac"], ramp.inputs["Fac"])
    tree.links.new(ramp.outputs["Color"], bump.inputs["Height"])
    tree.links.new(bump.outputs[0], d.inputs["Normal"])


def graph_normal_map(tree, out, png):
    d = _diffuse(tree, out)
    nm = tree.nodes.new("ShaderNodeNormalMap")
    tex = tree.nodes.new("ShaderNodeTexImage")
    tex.image = bpy.data.images.load(png)
    tree.links.new(tex.outputs["Color"], nm.inputs["Color"])
    tree.links.new(nm.outputs[0], d.inputs["Normal"])


def graph_vertex_color_into_color(tree, out, png):
    d = _diffuse(tree, out)
    vc = tree.nodes.new("ShaderNodeAttribute")
    vc.attribute_name = "UVMap"  # the plane's UV map: an attribute every mesh_object has
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    mix.blend_type = "SCREEN"
    tree.links.new(vc.outputs["Color"], mix.inputs[6])
    tree.links.new(mix.outputs[2], d.inputs["Color"])
    tree.links.new(vc.outputs["Fac"], d.inputs["Roughness"])


GRAPH_CASES = [graph_normal_map, graph_vertex_color_into_color, graph_displacement_as_bump, graph_bump_from_a_ramp, graph_vector_from_geometry, graph_two_textures, graph_emission_texture,
               graph_thin_films, graph_linked_float, graph_value_into_surface]


@pytest.mark.parametrize("case", GRAPH_CASES, ids=[c.__name__[6:] for c in GRAPH_CASES])
def test_what_the_lobes_would_drop_is_written_as_a_surface_graph(case, png, tmp_path):
    empty_scene()
    mat, tree, out = node_material("M")
    case(tree, out, png)
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "w.txt")
    assert not warnings
    text = (tmp_path / "w.txt").read_text()
    if case is graph_vector_from_geometry:
        assert "Output color=" in text
        return
    assert "Output surface=" in text
    assert "material_bsdf_" not in text  # the graph gives the lobes
    if case is graph_thin_films:
        for thickness in ("500", "300", "250"):
            assert f"thin_film_thickness={thickness}" in text, text
