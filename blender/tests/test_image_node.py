"""The Image Texture node: its settings on the graph line, packed images written out beside
the scene, the Alpha output, and what stays on the one-texture keys."""
import os
import subprocess

from conftest import RAYTRACER, bpy, check_with_raytracer, empty_scene, export

from test_materials_motion import mesh_object, node_material


def _scene():
    """An empty scene with a camera (the renderer needs one)."""
    empty_scene()
    bpy.ops.object.camera_add(location=(0, -10, 0), rotation=(1.5708, 0, 0))
    bpy.context.scene.camera = bpy.context.active_object


def _renders(path, scene):
    """The renderer loads the scene, its images included, and renders it."""
    check_with_raytracer(path, scene)
    out = path.with_suffix(".exr")
    proc = subprocess.run([RAYTRACER, "render", str(path), "-o", str(out), "--resolution", "8x8",
                           "--spp", "1", "--quiet"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr


def _png(path, color=(200, 100, 50, 128)):
    from PIL import Image
    Image.new("RGBA", (4, 4), color).save(path)
    return path


def _emission_of(tree, out, socket):
    em = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(socket, em.inputs["Color"])
    tree.links.new(em.outputs[0], out.inputs["Surface"])


def _packed(path, name=None):
    """An image loaded from `path`, packed into the .blend, its file then deleted."""
    img = bpy.data.images.load(str(path), check_existing=False)
    if name is not None:
        img.name = name
    img.pack()
    os.remove(path)
    return img


def _image_material(name, image, **settings):
    mat, tree, out = node_material(name)
    tex = tree.nodes.new("ShaderNodeTexImage")
    tex.image = image
    for k, v in settings.items():
        setattr(tex, k, v)
    return mat, tree, out, tex


def test_packed_images_are_written_beside_the_scene(tmp_path):
    """Packed and generated images become files next to the scene (the name they were
    packed from, or the image's, sanitised; numbered when two share it or a different file
    has it), which the renderer loads."""
    _scene()
    src = tmp_path / "src"
    src.mkdir()
    a = _packed(_png(src / "wood grain.png"))
    (src / "b").mkdir()
    b = _packed(_png(src / "b" / "wood grain.png", (10, 20, 30, 255)))
    generated = bpy.data.images.new("Räd/tex:1", 4, 4)
    generated.generated_type = "COLOR_GRID"
    grid = bpy.data.images.new("Grid", 4, 4)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "R_d_tex_1.png").write_bytes(b"someone else's file")
    for k, img in enumerate((a, b, generated, grid)):
        mat, tree, out, tex = _image_material(f"M{k}", img, interpolation="Closest")
        _emission_of(tree, out, tex.outputs["Color"])
        mesh_object(f"Thing{k}", mat, location=(3 * k, 0, 0))
    scene, warnings = export(out_dir / "scene.txt", primitives="mesh")
    assert warnings == []
    text = (out_dir / "scene.txt").read_text()
    assert "TexImage image=wood_grain.png " in text and "TexImage image=wood_grain_1.png " in text
    assert "TexImage image=R_d_tex_1_1.png " in text
    assert (out_dir / "R_d_tex_1.png").read_bytes() == b"someone else's file"
    assert (out_dir / "wood_grain.png").read_bytes() == a.packed_file.data
    assert (out_dir / "wood_grain_1.png").read_bytes() == b.packed_file.data
    # generated images: their pixels saved as PNG, the scene's image left generated
    assert (out_dir / "R_d_tex_1_1.png").read_bytes().startswith(b"\x89PNG")
    assert "TexImage image=Grid.png " in text and (out_dir / "Grid.png").is_file()
    assert generated.source == grid.source == "GENERATED" and len(bpy.data.images) == 4
    _renders(out_dir / "scene.txt", scene)


def test_image_settings_and_alpha_into_principled(tmp_path):
    """Image into Alpha: a Box-projected, cubic image whose Alpha drives Principled's
    Alpha is written as a surface graph with every setting of the node."""
    _scene()
    img = bpy.data.images.load(str(_png(tmp_path / "leaf.png")))
    img.alpha_mode = "CHANNEL_PACKED"
    mat, tree, out, tex = _image_material("Leaf", img, interpolation="Cubic", projection="BOX",
                                          projection_blend=0.25, extension="MIRROR")
    coords = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(coords.outputs["Object"], tex.inputs["Vector"])
    bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
    tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    tree.links.new(tex.outputs["Alpha"], bsdf.inputs["Alpha"])
    tree.links.new(bsdf.outputs[0], out.inputs["Surface"])
    mesh_object("Thing", mat)
    scene, warnings = export(tmp_path / "leaf.txt", primitives="mesh")
    assert warnings == []
    text = (tmp_path / "leaf.txt").read_text()
    line = next(l for l in text.splitlines() if " TexImage " in l)
    n = line.split()[0]
    assert ("TexImage image=leaf.png colorspace=sRGB extension=MIRROR interpolation=Cubic "
            "projection=BOX alpha_mode=CHANNEL_PACKED projection_blend=0.25 vector=@0.Object") in line
    assert f"base_color=@{n}.Color" in text and f"alpha=@{n}.Alpha" in text
    assert "Output surface=" in text
    _renders(tmp_path / "leaf.txt", scene)


def test_a_missing_images_alpha_is_one(tmp_path):
    """A missing file renders magenta, as Cycles does, and its Alpha reads 1."""
    _scene()
    img = bpy.data.images.load(str(_png(tmp_path / "gone.png")))
    os.remove(tmp_path / "gone.png")
    mat, tree, out, tex = _image_material("Gone", img)
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    tree.links.new(tex.outputs["Alpha"], mix.inputs[0])
    tree.links.new(tex.outputs["Color"], mix.inputs[7])
    _emission_of(tree, out, mix.outputs[2])
    mesh_object("Thing", mat)
    scene, warnings = export(tmp_path / "gone.txt", primitives="mesh")
    assert len(warnings) == 1 and "texture file not found" in warnings[0]
    text = (tmp_path / "gone.txt").read_text()
    assert "RGB color=1,0,1" in text and "factor=1 " in text and "TexImage" not in text
    _renders(tmp_path / "gone.txt", scene)


def test_a_plain_image_keeps_the_one_texture_keys(tmp_path):
    """Flat, Linear, straight alpha: the older keys say it exactly, and stay; any other
    setting makes it a graph."""
    _scene()
    img = bpy.data.images.load(str(_png(tmp_path / "plain.png")))
    plain, tree, out, tex = _image_material("Plain", img)
    _emission_of(tree, out, tex.outputs["Color"])
    mesh_object("Plain", plain)
    closest, tree, out, tex = _image_material("Closest", img, interpolation="Closest")
    _emission_of(tree, out, tex.outputs["Color"])
    mesh_object("Closest", closest, location=(3, 0, 0))
    scene, warnings = export(tmp_path / "plain.txt", primitives="mesh")
    assert warnings == []
    meshes = scene.by_name("MESHES")
    assert meshes["Plain"]["material_texture"] == "plain.png"
    assert "material_texture" not in meshes["Closest"]
    assert "interpolation=Closest" in (tmp_path / "plain.txt").read_text()
