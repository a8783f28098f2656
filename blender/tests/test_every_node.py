"""The exporter never dies on a node graph: every ShaderNode type bpy offers, in every socket
role the exporter reads, converts without an exception, and whatever it drops is named.

A *role* is an input socket that the converters interpret (an input of the Material Output,
of a BSDF, of a Mix node, of a texture's vector chain, of the world's Background). Each output
of each node type is linked into each role, in turn, and the material (or world) converted.
A conversion passes when it
- ends normally, without the catch-all fallback ("could not be converted"), and
- either warns about the node by name, or writes it into the material's node graph
  (``material_nodes``: a colour graph or a surface graph), or the link is one Blender itself ignores (an invalid link), or the
  node type is one the exporter reads in that kind of socket (KNOWN below).
"""
import pytest

from conftest import bpy, empty_scene

from raytracer_export import materials, world
from raytracer_export.context import ExportContext, ExportOptions

# Node types whose output the converters read, by the type of the socket they feed.
KNOWN = {
    "SHADER": set(materials.LEAF_CONVERTERS) | {"ShaderNodeMixShader", "ShaderNodeAddShader",
                                                 "ShaderNodeBackground"},
    "RGBA": {"ShaderNodeRGB", "ShaderNodeTexImage", "ShaderNodeTexChecker", "ShaderNodeMix",
             "ShaderNodeMixRGB"},
    "VALUE": {"ShaderNodeValue"},
    "VECTOR": {"ShaderNodeBump", "ShaderNodeMapping", "ShaderNodeTexCoord", "ShaderNodeUVMap"},
}

# The nodes whose inputs the converters read; each input of each is a role.
MATERIAL_ROLE_NODES = ["ShaderNodeOutputMaterial", "ShaderNodeMixShader", "ShaderNodeAddShader",
                       *sorted(materials.LEAF_CONVERTERS), "ShaderNodeMix", "ShaderNodeMixRGB",
                       "ShaderNodeBump", "ShaderNodeTexImage", "ShaderNodeTexChecker",
                       "ShaderNodeMapping"]
WORLD_ROLE_NODES = ["ShaderNodeOutputWorld", "ShaderNodeBackground"]


def _shader_node_types():
    names = []
    probe = bpy.data.materials.new("probe").node_tree
    for name in sorted(dir(bpy.types)):
        if not name.startswith("ShaderNode"):
            continue
        try:
            probe.nodes.remove(probe.nodes.new(name))
        except RuntimeError:  # abstract bases (ShaderNode, ShaderNodeTree, CustomGroup)
            continue
        names.append(name)
    return names


def _output(tree):
    # Looked up each time: removing nodes moves them in memory, so older Python
    # references to a node of the tree go stale.
    return next(n for n in tree.nodes if n.bl_idname.startswith("ShaderNodeOutput"))


def _sink(tree, role_idname):
    """A chain from a node of ``role_idname`` to the tree's output, so that the converters
    reach its inputs. Returns the role node."""
    nodes, links, out = tree.nodes, tree.links, _output(tree)
    if role_idname in ("ShaderNodeOutputMaterial", "ShaderNodeOutputWorld"):
        return out
    role = nodes.new(role_idname)
    role.name = "ROLE"
    if role_idname == "ShaderNodeMix":
        role.data_type = "RGBA"
    shader_in = out.inputs[0]  # Surface
    if role.outputs[0].type == "SHADER":
        links.new(role.outputs[0], shader_in)
        return role
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    links.new(diffuse.outputs[0], shader_in)
    if role_idname == "ShaderNodeBump":
        links.new(role.outputs[0], diffuse.inputs["Normal"])
    elif role_idname == "ShaderNodeMapping":
        image = nodes.new("ShaderNodeTexImage")
        links.new(image.outputs[0], diffuse.inputs["Color"])
        links.new(role.outputs[0], image.inputs["Vector"])
    else:
        result = next(s for s in role.outputs if s.type == "RGBA" and s.enabled)
        links.new(result, diffuse.inputs["Color"])
    return role


def _roles(tree, role_nodes):
    """(role node type, input identifier) for every input of every role node, with the
    chain that reaches it built in ``tree`` while the caller works on it."""
    for role_idname in role_nodes:
        _sink(tree, role_idname)
        role = _role_node(tree, role_idname)
        for ident in [s.identifier for s in role.inputs if s.enabled]:
            yield role_idname, ident
        for n in [n for n in tree.nodes if not n.bl_idname.startswith("ShaderNodeOutput")]:
            tree.nodes.remove(n)


def _role_node(tree, role_idname):
    if role_idname.startswith("ShaderNodeOutput"):
        return _output(tree)
    return tree.nodes["ROLE"]


def _check(convert, tree, role_label, ident, types, failures, counts):
    for idname in types:
        sock = next(s for s in _role_node(tree, role_label).inputs if s.identifier == ident)
        node = tree.nodes.new(idname)
        node.name = f"N_{idname}"
        for output in node.outputs:
            if not output.enabled:
                continue
            link = tree.links.new(output, sock)
            valid = link.is_valid
            warnings, graph = convert()
            counts["conversions"] += 1
            text = "\n".join(str(w) for w in warnings)
            where = f"{idname}.{output.identifier} -> {role_label}.{sock.identifier}"
            if "could not be converted" in text:
                failures.append(f"{where}: fell back: {text}")
            elif (valid and f"node '{node.name}'" not in text
                  and f" {idname[len('ShaderNode'):]} " not in graph
                  and idname not in KNOWN.get(sock.type, ())):
                failures.append(f"{where}: dropped without a warning")
            tree.links.remove(link)
        tree.nodes.remove(node)
        sock = next(s for s in _role_node(tree, role_label).inputs if s.identifier == ident)


def _run_roles(new_idblock, output_idname, role_nodes, convert_one):
    """Every node type into every role of ``role_nodes`` in the tree of a new material or
    world (``new_idblock()``, emptied to its output); returns (failures, conversions)."""
    empty_scene()
    idblock = new_idblock()
    types = _shader_node_types()
    assert len(types) > 90  # bpy 5.0.1 offers about a hundred
    if bpy.app.version < (5, 0, 0):
        idblock.use_nodes = True
    tree = idblock.node_tree
    for n in list(tree.nodes):
        if n.bl_idname != output_idname:
            tree.nodes.remove(n)

    def convert():
        """The warnings, and the lines of the material's node graph (with spaces around
        each line's words, to look node types up in)."""
        ctx = ExportContext(ExportOptions(), "/tmp/unused.txt")
        desc = convert_one(ctx, idblock)
        tex = getattr(desc, "texture", None)
        lines = tex.nodes if tex is not None and tex.kind == "NODES" else []
        lines = lines + (getattr(desc, "graph", None) or [])
        return ctx.warnings, "".join(f" {line} \n" for line in lines)

    failures, counts = [], {"conversions": 0}
    for role_idname, ident in _roles(tree, role_nodes):
        _check(convert, tree, role_idname, ident, types, failures, counts)
    return failures, counts["conversions"]


def test_every_node_type_in_every_material_role():
    failures, n = _run_roles(lambda: bpy.data.materials.new("M"), "ShaderNodeOutputMaterial",
                             MATERIAL_ROLE_NODES,
                             lambda ctx, m: materials.convert_material(ctx, "Obj", m))
    assert n > 10000
    assert not failures, f"{len(failures)} of {n}:\n" + "\n".join(failures)


def test_every_node_type_in_every_world_role():
    failures, n = _run_roles(lambda: bpy.data.worlds.new("W"), "ShaderNodeOutputWorld",
                             WORLD_ROLE_NODES, world.world_background)
    assert n > 100
    assert not failures, f"{len(failures)} of {n}:\n" + "\n".join(failures)


@pytest.mark.parametrize("data_type", ["FLOAT", "VECTOR", "RGBA"])
def test_mix_node_of_every_data_type_exports(tmp_path, data_type):
    """The crash of the corpus: the Mix node (3.4+) looked up by socket name."""
    from conftest import export
    from test_materials_motion import mesh_object, node_material

    empty_scene()
    mat, tree, out = node_material("Mixed")
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type = data_type
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    result = next(s for s in mix.outputs if s.enabled)
    tree.links.new(result, diffuse.inputs["Color"])
    tree.links.new(diffuse.outputs[0], out.inputs["Surface"])
    if data_type == "RGBA":
        next(s for s in mix.inputs if s.identifier == "A_Color").default_value = (1, 0, 0, 1)
        next(s for s in mix.inputs if s.identifier == "B_Color").default_value = (0, 0, 1, 1)
    mesh_object("Thing", mat)
    f, warnings = export(tmp_path / "m.txt")
    entry = f.by_name("MESHES")["Thing"]
    assert not warnings
    if data_type == "RGBA":
        assert entry["material_diffuse"] == pytest.approx([0.5, 0.0, 0.5])
    else:
        # A float or vector mix into a colour: the renderer evaluates it as a node graph.
        assert f"Mix data_type={data_type}" in (tmp_path / "m.txt").read_text()
