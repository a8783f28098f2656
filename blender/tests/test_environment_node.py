"""The Environment Texture node in a material: its settings on a `TexEnvironment` line, the
vector left out when unlinked (the renderer then reads the point's position, as Cycles),
packed images written out beside the scene, and Cycles' magenta for a missing image."""
import os

from conftest import bpy, export

from test_image_node import _emission_of, _packed, _png, _renders, _scene
from test_materials_motion import mesh_object, node_material


def _env_material(name, image, **settings):
    mat, tree, out = node_material(name)
    env = tree.nodes.new("ShaderNodeTexEnvironment")
    env.image = image
    for k, v in settings.items():
        setattr(env, k, v)
    _emission_of(tree, out, env.outputs["Color"])
    return mat, tree, env


def _line(text, kind=" TexEnvironment "):
    return next(l for l in text.splitlines() if kind in l)


def test_settings_and_a_mapped_vector(tmp_path):
    """Every setting of the node, and its vector from a Mapping of the Geometry's Normal."""
    _scene()
    img = bpy.data.images.load(str(_png(tmp_path / "sky.png")))
    img.alpha_mode = "PREMUL"
    mat, tree, env = _env_material("Sky", img, interpolation="Cubic", projection="MIRROR_BALL")
    geometry = tree.nodes.new("ShaderNodeNewGeometry")
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.vector_type = "VECTOR"
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, 0.5)
    tree.links.new(geometry.outputs["Normal"], mapping.inputs["Vector"])
    tree.links.new(mapping.outputs["Vector"], env.inputs["Vector"])
    mesh_object("Thing", mat)
    scene, warnings = export(tmp_path / "sky.txt", primitives="mesh")
    assert warnings == []
    text = (tmp_path / "sky.txt").read_text()
    mapping_line = _line(text, " Mapping ")
    assert "vector_type=VECTOR" in mapping_line and "rotation=0,0,0.5" in mapping_line
    assert ("TexEnvironment image=sky.png colorspace=sRGB interpolation=Cubic "
            f"projection=MIRROR_BALL alpha_mode=PREMUL vector=@{mapping_line.split()[0]}.Vector"
            ) in _line(text)
    _renders(tmp_path / "sky.txt", scene)


def test_an_unlinked_vector_is_left_out_and_packed_images_are_written(tmp_path):
    _scene()
    src = tmp_path / "src"
    src.mkdir()
    img = _packed(_png(src / "studio hdri.png"))
    mat, tree, env = _env_material("Studio", img)
    mesh_object("Thing", mat)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    scene, warnings = export(out_dir / "scene.txt", primitives="mesh")
    assert warnings == []
    line = _line((out_dir / "scene.txt").read_text())
    assert line.endswith("TexEnvironment image=studio_hdri.png colorspace=sRGB "
                         "interpolation=Linear projection=EQUIRECTANGULAR alpha_mode=STRAIGHT")
    assert (out_dir / "studio_hdri.png").read_bytes() == img.packed_file.data
    _renders(out_dir / "scene.txt", scene)


def test_missing_images_are_magenta(tmp_path):
    """No image, or a file that is gone: Cycles' magenta, with a warning; the nodes behind
    the vector are dropped with a warning of their own."""
    _scene()
    img = bpy.data.images.load(str(_png(tmp_path / "gone.png")))
    os.remove(tmp_path / "gone.png")
    gone, tree, env = _env_material("Gone", img)
    coords = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(coords.outputs["Normal"], env.inputs["Vector"])
    mesh_object("Gone", gone)
    empty, _, _ = _env_material("Empty", None)
    mesh_object("Empty", empty, location=(3, 0, 0))
    scene, warnings = export(tmp_path / "gone.txt", primitives="mesh")
    text = "\n".join(warnings)
    assert "texture file not found" in text and "Environment Texture has no image" in text
    assert "ShaderNodeTexCoord feeds" in text
    out = (tmp_path / "gone.txt").read_text()
    assert out.count("RGB color=1,0,1") == 2 and "TexEnvironment" not in out
    _renders(tmp_path / "gone.txt", scene)
