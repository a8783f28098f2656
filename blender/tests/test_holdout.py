"""Holdouts: a Holdout shader is written in a surface graph without a warning, and an object
that is a holdout in the view layer (its own Holdout, its collection's, or its
instancer's) gets ``holdout 1``."""
from conftest import bpy, empty_scene, export

from test_materials_motion import mesh_object, node_material


def _holdout_material(name):
    mat, tree, out = node_material(name)
    holdout = tree.nodes.new("ShaderNodeHoldout")
    tree.links.new(holdout.outputs[0], out.inputs["Surface"])
    return mat


def test_a_holdout_shader_is_a_graph_node(tmp_path):
    empty_scene()
    mat, tree, out = node_material("Mixed")
    holdout = tree.nodes.new("ShaderNodeHoldout")
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    checker = tree.nodes.new("ShaderNodeTexChecker")
    mix = tree.nodes.new("ShaderNodeMixShader")
    tree.links.new(checker.outputs["Fac"], mix.inputs["Fac"])
    tree.links.new(holdout.outputs[0], mix.inputs[1])
    tree.links.new(diffuse.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], out.inputs["Surface"])
    mesh_object("Mixed", mat)
    mesh_object("Hole", _holdout_material("Hole"), location=(3, 0, 0))
    f, warnings = export(tmp_path / "h.txt")
    assert not warnings
    text = (tmp_path / "h.txt").read_text()
    assert "0 Holdout\n1 Output surface=@0.Holdout" in text
    assert "MixShader fac=@1.Fac shader1=@2.Holdout shader2=@3.BSDF" in text
    assert all("holdout" not in e for e in f.by_name("MESHES").values())


def test_holdout_objects_and_collections_are_written(tmp_path):
    empty_scene()
    scene = bpy.context.scene
    mesh_object("Plain")
    mesh_object("Own", location=(3, 0, 0)).is_holdout = True
    matte = bpy.data.collections.new("Matte")
    scene.collection.children.link(matte)
    ob = mesh_object("Collected", location=(6, 0, 0))
    for c in ob.users_collection:
        c.objects.unlink(ob)
    matte.objects.link(ob)
    bpy.context.view_layer.layer_collection.children["Matte"].holdout = True
    # An instance of a plain object takes its instancer's holdout, as Cycles does.
    source = bpy.data.collections.new("Source")
    source.objects.link(mesh_object("Source", location=(9, 0, 0)))
    instancer = bpy.data.objects.new("Instancer", None)
    instancer.instance_type = "COLLECTION"
    instancer.instance_collection = source
    instancer.is_holdout = True
    scene.collection.objects.link(instancer)
    f, warnings = export(tmp_path / "o.txt")
    assert not warnings
    meshes = f.by_name("MESHES")
    holdouts = {name for name, e in meshes.items() if e.get("holdout") == 1}
    assert holdouts == {"Own", "Collected", "Instancer/Source"}, sorted(meshes)
