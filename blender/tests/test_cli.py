"""The headless CLI (`python blender/export_cli.py ...`), its exit codes, the zip."""
import os
import re
import shutil
import subprocess
import sys
import zipfile

import pytest
from conftest import BLENDER_DIR, COURSE, bpy, empty_scene

import scene_reader

CLI = os.path.join(BLENDER_DIR, "export_cli.py")


def run_cli(*args):
    return subprocess.run([sys.executable, CLI, *map(str, args)], capture_output=True,
                          text=True, timeout=120)


def test_cli_exports_course_scene(tmp_path):
    out = tmp_path / "Test2.txt"
    proc = run_cli(os.path.join(COURSE, "Test2.blend"), out, "--copy-textures", "--frame", "1",
                   "--primitives", "analytic")
    assert proc.returncode == 0, proc.stderr
    scene = scene_reader.read(out)
    assert scene.format == ["raytracer", "1"] and len(scene.entries("CUBES")) == 140
    assert (tmp_path / "tex2.jpg").is_file()


def test_cli_exports_meshes_by_default(tmp_path):
    """The default is the geometry Blender renders: the course's 140 cubes as 141 meshes
    (with the floor plane), no analytic shapes."""
    out = tmp_path / "Test2.txt"
    proc = run_cli(os.path.join(COURSE, "Test2.blend"), out)
    assert proc.returncode == 0, proc.stderr
    scene = scene_reader.read(out)
    assert len(scene.entries("MESHES")) == 141
    assert all(not scene.entries(s) for s in ("SPHERES", "CUBES", "PLANES", "TORUSES",
                                              "CYLINDERS", "CONES"))


def test_cli_prints_warnings_to_stderr(tmp_path):
    empty_scene()
    bpy.ops.mesh.primitive_cube_add()
    bpy.context.active_object.name = "Sphere_fake"
    blend = tmp_path / "fake.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    proc = run_cli(blend, tmp_path / "fake.txt", "--no-apply-modifiers", "--selection-only",
                   "--primitives", "analytic")
    assert proc.returncode == 0, proc.stderr
    assert "warning: object 'Sphere_fake': the name says 'sphere'" in proc.stderr


def test_cli_missing_scene_file(tmp_path):
    proc = run_cli(tmp_path / "nope.blend", tmp_path / "out.txt")
    assert proc.returncode == 2
    assert "error: scene file not found" in proc.stderr
    assert not (tmp_path / "out.txt").exists()


@pytest.mark.parametrize("where", ["missing_dir", "is_directory"])
def test_cli_unwritable_output(tmp_path, where):
    out = tmp_path / "no" / "such" / "dir" / "out.txt" if where == "missing_dir" else tmp_path
    proc = run_cli(os.path.join(COURSE, "def_scene.blend"), out)
    assert proc.returncode == 1
    assert proc.stderr.startswith("error: output")


def test_cli_bad_arguments():
    proc = run_cli("only_one_argument.blend")
    assert proc.returncode == 2 and "usage" not in proc.stdout
    assert "export_cli.py:" in proc.stderr


def test_cli_inside_blender(tmp_path):
    blender = shutil.which("blender")
    if blender is None:
        pytest.skip("the blender executable is not installed (bpy module only)")
    out = tmp_path / "def.txt"
    proc = subprocess.run([blender, "-b", os.path.join(COURSE, "def_scene.blend"),
                           "--python-exit-code", "1", "--python", CLI, "--", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert len(scene_reader.read(out).entries("SPHERES")) == 1


def test_build_zip(tmp_path):
    proc = subprocess.run([sys.executable, os.path.join(BLENDER_DIR, "build_zip.py"),
                           tmp_path], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    path = proc.stdout.strip()
    assert os.path.basename(path) == "raytracer_export-1.1.0.zip"
    names = zipfile.ZipFile(path).namelist()
    for required in ("blender_manifest.toml", "__init__.py", "export_operator.py", "engine.py",
                     "properties.py", "ui.py", "camera.py",
                     "lights.py", "world.py", "materials.py", "geometry.py", "context.py"):
        assert required in names
    assert not any("__pycache__" in n for n in names)


def test_addon_registers():
    """The package registers its operator, File > Export entry and render engine (bpy as a
    module), and unregisters them all."""
    sys.path.insert(0, BLENDER_DIR)
    import raytracer_export
    raytracer_export.register()
    try:
        assert hasattr(bpy.ops.export_scene, "raytracer")
        assert raytracer_export.bl_info["blender"] == (4, 2, 0)
        assert hasattr(bpy.types.Scene, "raytracer")
        assert "RAYTRACER" in bpy.types.RENDER_PT_color_management.COMPAT_ENGINES
    finally:
        raytracer_export.unregister()
    assert not hasattr(bpy.types.Scene, "raytracer")
    assert "RAYTRACER" not in bpy.types.RENDER_PT_color_management.COMPAT_ENGINES


def test_operator_exports(tmp_path):
    sys.path.insert(0, BLENDER_DIR)
    import raytracer_export
    bpy.ops.wm.open_mainfile(filepath=os.path.join(COURSE, "def_scene.blend"))
    raytracer_export.register()
    try:
        out = tmp_path / "op.txt"
        assert bpy.ops.export_scene.raytracer(filepath=str(out),
                                              primitives="ANALYTIC") == {"FINISHED"}
        assert len(scene_reader.read(out).entries("PLANES")) == 1
    finally:
        raytracer_export.unregister()


def test_cli_unreadable_blend(tmp_path):
    bad = tmp_path / "broken.blend"
    bad.write_text("this is not a blend file")
    proc = run_cli(bad, tmp_path / "out.txt")
    assert proc.returncode == 2 and "error: cannot open" in proc.stderr


def test_cli_blender_style_arguments_in_process(tmp_path, capsys):
    """`blender -b SCENE --python export_cli.py -- OUT [options]`: the scene is already open
    and only the arguments after `--` are ours. Run main() as Blender would."""
    sys.path.insert(0, BLENDER_DIR)
    import export_cli
    bpy.ops.wm.open_mainfile(filepath=os.path.join(COURSE, "Test3.blend"))
    out = tmp_path / "t3.txt"
    argv = ["blender", "-b", os.path.join(COURSE, "Test3.blend"), "--python", CLI, "--",
            str(out), "--copy-textures", "--primitives", "analytic"]
    assert export_cli.main(argv) == 0
    assert (tmp_path / "tex3.jpg").is_file()
    assert scene_reader.read(out).entries("SPHERES")[0]["material_bump_map"] == "tex3.jpg"
    assert export_cli.main(["blender", "-b", "--python", CLI, "--"]) == 2
    assert "export_cli.py:" in capsys.readouterr().err


def test_cli_unexpected_error_exits_1(tmp_path, capsys, monkeypatch):
    sys.path.insert(0, BLENDER_DIR)
    import export_cli
    import raytracer_export.exporter as exporter

    def boom(*args, **kwargs):
        raise ValueError("simulated failure")

    monkeypatch.setattr(exporter, "export_scene", boom)
    bpy.ops.wm.open_mainfile(filepath=os.path.join(COURSE, "def_scene.blend"))
    assert export_cli.main(["blender", "--", str(tmp_path / "x.txt")]) == 1
    assert "error: export failed: simulated failure" in capsys.readouterr().err


def _blender_ext():
    """Blender's own extension tool (validate / install), shipped with the bpy scripts."""
    scripts = os.path.dirname(os.path.dirname(os.path.dirname(bpy.__file__)))  # .../5.0/scripts
    path = os.path.join(scripts, "addons_core", "bl_pkg", "cli", "blender_ext.py")
    if not os.path.isfile(path):
        pytest.skip("blender_ext.py is not part of this bpy installation")
    return path


def test_zip_validates_and_installs_for_4_2_and_5_0(tmp_path):
    tool = _blender_ext()
    zip_path = subprocess.run([sys.executable, os.path.join(BLENDER_DIR, "build_zip.py"),
                               tmp_path], capture_output=True, text=True,
                              check=True).stdout.strip()
    proc = subprocess.run([sys.executable, tool, "validate", zip_path], capture_output=True,
                          text=True)
    assert proc.returncode == 0 and "Success" in proc.stdout, proc.stdout + proc.stderr
    for version, ok in (("4.2.0", True), ("5.0.1", True), ("4.1.0", False)):
        local = tmp_path / f"ext-{version}"
        local.mkdir()
        proc = subprocess.run([sys.executable, tool, "install-files", "--local-dir", local,
                               "--blender-version", version, zip_path],
                              capture_output=True, text=True)
        installed = (local / "raytracer_export" / "__init__.py").is_file()
        assert installed == ok, (version, proc.stdout, proc.stderr)
    # the installed copy imports as a package and registers File > Export
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import bpy, raytracer_export as r; "
            "r.register(); assert hasattr(bpy.ops.export_scene, 'raytracer'); "
            "s = bpy.context.scene; s.render.engine = 'RAYTRACER'; "
            "assert s.render.engine == 'RAYTRACER' and s.raytracer.integrator == 'PATH'; "
            "r.unregister(); print(r.__file__)")
    proc = subprocess.run([sys.executable, "-c", code, str(tmp_path / "ext-5.0.1")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().startswith(str(tmp_path / "ext-5.0.1"))


def test_zip_with_the_renderer_inside(tmp_path):
    """build_zip.py --binary bundles the program: the zip names its platform, installs, and
    the installed engine finds the program there without any setting."""
    from conftest import RAYTRACER
    if not os.path.isfile(RAYTRACER):
        pytest.skip("target/release/raytracer is not built")
    tool = _blender_ext()
    zip_path = subprocess.run([sys.executable, os.path.join(BLENDER_DIR, "build_zip.py"),
                               tmp_path, "--binary", RAYTRACER], capture_output=True, text=True,
                              check=True).stdout.strip()
    assert re.search(r"raytracer_export-[0-9.]+-(linux|macos|windows)_(x64|arm64)\.zip$", zip_path)
    proc = subprocess.run([sys.executable, tool, "validate", zip_path], capture_output=True,
                          text=True)
    assert proc.returncode == 0 and "Success" in proc.stdout, proc.stdout + proc.stderr
    local = tmp_path / "ext"
    local.mkdir()
    proc = subprocess.run([sys.executable, tool, "install-files", "--local-dir", local,
                           "--blender-version", "5.0.1", zip_path], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    code = ("import sys; sys.path.insert(0, sys.argv[1]); import raytracer_export.engine as e; "
            "print(e.find_binary())")
    env = {k: v for k, v in os.environ.items() if k != "RAYTRACER"}
    env["PATH"] = "/nonexistent"
    proc = subprocess.run([sys.executable, "-c", code, str(local)], capture_output=True,
                          text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    found = proc.stdout.strip().splitlines()[-1]
    assert found == str(local / "raytracer_export" / "bin" / "raytracer")
    version = subprocess.run([found, "--version"], capture_output=True, text=True)
    assert version.returncode == 0 and version.stdout.startswith("raytracer")


def test_frames_export_and_render_as_one_by_one(tmp_path):
    """A 5-frame animation (a moving object, motion blur on): `--frames 1-5` exports five
    files equal to the frames exported one by one, and the renderer's `--frames 1-5` writes
    five images equal to the frames rendered one by one."""
    from conftest import RAYTRACER
    if not os.path.isfile(RAYTRACER):
        pytest.skip("target/release/raytracer is not built")
    bpy.ops.wm.open_mainfile(filepath=os.path.join(COURSE, "def_scene.blend"))
    scene = bpy.context.scene
    ob = next(o for o in scene.objects if o.type == "MESH")
    for frame, x in ((1, -1.0), (5, 1.0)):
        ob.location.x = x
        ob.keyframe_insert("location", index=0, frame=frame)
    scene.render.use_motion_blur = True
    blend = tmp_path / "anim.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    proc = run_cli(blend, tmp_path / "all_####.txt", "--frames", "1-5")
    assert proc.returncode == 0, proc.stderr
    texts = []
    for f in range(1, 6):
        one = tmp_path / f"one_{f}.txt"
        assert run_cli(blend, one, "--frame", f).returncode == 0
        texts.append((tmp_path / f"all_{f:04d}.txt").read_text())
        assert texts[-1] == one.read_text(), f
    assert texts[0] != texts[4]
    render = [RAYTRACER, "render", "--integrator", "path", "--spp", "4", "--resolution", "64x36"]
    proc = subprocess.run(render + [str(tmp_path / "all_####.txt"), "--frames", "1-5", "-o",
                                    str(tmp_path / "img_##.png")], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    for f in range(1, 6):
        single = tmp_path / f"single_{f}.png"
        subprocess.run(render + [str(tmp_path / f"one_{f}.txt"), "-o", str(single)], check=True,
                       capture_output=True)
        assert (tmp_path / f"img_{f:02d}.png").read_bytes() == single.read_bytes(), f
    # A pattern is needed to write several files.
    proc = run_cli(blend, tmp_path / "flat.txt", "--frames", "1-2")
    assert proc.returncode == 2 and "run of #" in proc.stderr
    proc = run_cli(blend, tmp_path / "x_#.txt", "--frames", "3-1")
    assert proc.returncode == 2 and "low-high" in proc.stderr


def test_info_shows_what_the_export_lost(tmp_path):
    """The exporter's warnings travel in the file as comment lines; `raytracer info` lists
    them with what the renderer itself will not do."""
    import json

    from conftest import RAYTRACER
    empty_scene()
    bpy.ops.mesh.primitive_cube_add()
    mat = bpy.data.materials.new("Noisy")
    tree = mat.node_tree
    noise = tree.nodes.new("ShaderNodeAmbientOcclusion")  # a node the renderer does not evaluate
    tree.links.new(noise.outputs["Color"], tree.nodes["Principled BSDF"].inputs["Base Color"])
    bpy.context.active_object.data.materials.append(mat)
    bpy.context.scene.cycles.pixel_filter_type = "GAUSSIAN"
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam
    blend = tmp_path / "lost.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    out = tmp_path / "lost.txt"
    assert run_cli(blend, out).returncode == 0
    assert out.read_text().splitlines()[1].startswith("# warning: object 'Cube', material 'Noisy'")
    info = subprocess.run([RAYTRACER, "info", str(out), "--json"], capture_output=True, text=True)
    assert info.returncode == 0, info.stderr
    doc = json.loads(info.stdout)
    assert any("ShaderNodeAmbientOcclusion" in w for w in doc["export_warnings"])
    assert any("pixel filter GAUSSIAN" in w for w in doc["not_rendered"])
