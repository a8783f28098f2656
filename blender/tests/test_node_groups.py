"""Node groups are seen through, as Blender evaluates them: a material whose shader sits in a
group (nested groups too, with values passed in through Group Input) exports the same
material as the same nodes without the group."""
from conftest import bpy, empty_scene, export
from test_materials_motion import mesh_object, node_material


def _group_tree(name):
    tree = bpy.data.node_groups.new(name, "ShaderNodeTree")
    tree.interface.new_socket("Color", in_out="INPUT", socket_type="NodeSocketColor")
    tree.interface.new_socket("Roughness", in_out="INPUT", socket_type="NodeSocketFloat")
    tree.interface.new_socket("BSDF", in_out="OUTPUT", socket_type="NodeSocketShader")
    return tree, tree.nodes.new("NodeGroupInput"), tree.nodes.new("NodeGroupOutput")


def _inner_principled():
    """A group: Principled with Base Color and Roughness from the group's inputs."""
    tree, gin, gout = _group_tree("Inner")
    p = tree.nodes.new("ShaderNodeBsdfPrincipled")
    p.inputs["Metallic"].default_value = 0.3
    tree.links.new(gin.outputs["Color"], p.inputs["Base Color"])
    tree.links.new(gin.outputs["Roughness"], p.inputs["Roughness"])
    tree.links.new(p.outputs[0], gout.inputs["BSDF"])
    return tree


def _outer(inner):
    """A group holding the inner one, its Color from a checker, its Roughness passed on."""
    tree, gin, gout = _group_tree("Outer")
    g = tree.nodes.new("ShaderNodeGroup")
    g.node_tree = inner
    checker = tree.nodes.new("ShaderNodeTexChecker")
    tree.links.new(checker.outputs["Color"], g.inputs["Color"])
    tree.links.new(gin.outputs["Roughness"], g.inputs["Roughness"])
    tree.links.new(g.outputs[0], gout.inputs["BSDF"])
    return tree


def _material_text(tmp_path, build):
    empty_scene()
    mat, tree, out = node_material("M")
    build(tree, out)
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "m.txt")
    lines = [l for l in (tmp_path / "m.txt").read_text().splitlines() if l.startswith("material_")
             or l[:1].isdigit()]
    return lines, warnings


def test_a_grouped_principled_exports_as_the_plain_one(tmp_path):
    def grouped(tree, out):
        g = tree.nodes.new("ShaderNodeGroup")
        g.node_tree = _inner_principled()
        g.inputs["Color"].default_value = (0.8, 0.1, 0.2, 1.0)  # unlinked: the group's value
        g.inputs["Roughness"].default_value = 0.35
        tree.links.new(g.outputs[0], out.inputs["Surface"])

    def plain(tree, out):
        p = tree.nodes.new("ShaderNodeBsdfPrincipled")
        p.inputs["Metallic"].default_value = 0.3
        p.inputs["Base Color"].default_value = (0.8, 0.1, 0.2, 1.0)
        p.inputs["Roughness"].default_value = 0.35
        tree.links.new(p.outputs[0], out.inputs["Surface"])

    (a, wa), (b, wb) = _material_text(tmp_path, grouped), _material_text(tmp_path, plain)
    assert not wa and not wb
    assert a == b


def test_nested_groups_with_a_texture_and_a_math_input(tmp_path):
    def nested(tree, out):
        g = tree.nodes.new("ShaderNodeGroup")
        g.node_tree = _outer(_inner_principled())
        m = tree.nodes.new("ShaderNodeMath")
        m.operation = "MULTIPLY"
        m.inputs[0].default_value, m.inputs[1].default_value = 0.25, 2.0
        tree.links.new(m.outputs[0], g.inputs["Roughness"])
        tree.links.new(g.outputs[0], out.inputs["Surface"])

    def plain(tree, out):
        p = tree.nodes.new("ShaderNodeBsdfPrincipled")
        p.inputs["Metallic"].default_value = 0.3
        checker = tree.nodes.new("ShaderNodeTexChecker")
        m = tree.nodes.new("ShaderNodeMath")
        m.operation = "MULTIPLY"
        m.inputs[0].default_value, m.inputs[1].default_value = 0.25, 2.0
        tree.links.new(checker.outputs["Color"], p.inputs["Base Color"])
        tree.links.new(m.outputs[0], p.inputs["Roughness"])
        tree.links.new(p.outputs[0], out.inputs["Surface"])

    (a, wa), (b, wb) = _material_text(tmp_path, nested), _material_text(tmp_path, plain)
    assert not wa and not wb
    assert any("Output surface=" in line for line in a)
    # The same graph, node for node (the lines name no node of the groups).
    assert a == b
