"""The add-on as a render engine, in real Blender (bpy): F12 (`bpy.ops.render.render()`) on
the course scenes and on files of ../shared/scenes/wild gives the Render Result the CLI
gives for the same exported file; animation renders write Blender's frames; passes, render
regions, resolution percentage, view layers and motion blur arrive as Blender expects; a
cancel returns within a second and leaves no process or temporary file behind.

The engine keeps its files (the add-on's "Keep Files In" preference) so that each test can
render the exported scene again with the CLI, with the engine's own arguments."""
import glob
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest

from conftest import COURSE, PROJECT, RAYTRACER, SHARED, bpy

OpenEXR = pytest.importorskip("OpenEXR")
addon_utils = pytest.importorskip("addon_utils")

WILD = os.path.join(SHARED, "scenes", "wild")
PICTURES = os.path.join(PROJECT, "target", "engine-renders")  # what the README shows


@pytest.fixture
def engine(tmp_path, monkeypatch):
    """The add-on enabled as Blender enables it, rendering with target/release/raytracer
    and keeping its files in tmp_path/keep."""
    if not os.path.isfile(RAYTRACER):
        pytest.skip("target/release/raytracer is not built")
    monkeypatch.setenv("RAYTRACER", RAYTRACER)
    module = addon_utils.enable("raytracer_export", default_set=True)
    assert module is not None, "the add-on did not enable"
    prefs = bpy.context.preferences.addons["raytracer_export"].preferences
    prefs.keep_files = str(tmp_path / "keep")
    from raytracer_export import engine as engine_module
    yield engine_module
    prefs.keep_files = ""
    addon_utils.disable("raytracer_export", default_set=True)


def open_scene(path, percentage=None):
    bpy.ops.wm.open_mainfile(filepath=path)
    scene = bpy.context.scene
    scene.render.engine = "RAYTRACER"
    if percentage is not None:
        scene.render.resolution_percentage = percentage
    return scene


def small(scene, width=160):
    """Render at about `width` pixels across (Blender's resolution percentage)."""
    scene.render.resolution_percentage = max(1, round(100 * width / scene.render.resolution_x))


def read_exr(path):
    """{channel group: array (h, w[, c])} of an EXR."""
    return {k: np.array(v.pixels) for k, v in OpenEXR.File(str(path)).channels().items()}


def render_result(scene, path):
    """F12 in the background: the Render Result saved as a linear 32-bit EXR (RGBA)."""
    bpy.ops.render.render()
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth = "OPEN_EXR", "32"
    bpy.data.images["Render Result"].save_render(str(path))
    return read_exr(path)["RGBA"]


def kept_scenes(tmp_path):
    return sorted(glob.glob(str(tmp_path / "keep" / "*" / "scene.txt")))


def cli_render(engine, scene, view_layer, scene_txt, out):
    """The CLI on the engine's exported file with the engine's arguments."""
    args = engine.render_arguments(scene, view_layer, scene_txt, str(out),
                                   str(out) + ".preview.exr")
    proc = subprocess.run([RAYTRACER] + args, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return read_exr(out)


def assert_matches_cli(engine, scene, tmp_path, name):
    result = render_result(scene, tmp_path / f"{name}_result.exr")
    (scene_txt,) = kept_scenes(tmp_path)
    cli = cli_render(engine, scene, bpy.context.view_layer, scene_txt, tmp_path / f"{name}_cli.exr")
    combined = cli[f"{bpy.context.view_layer.name}.Combined"]
    assert result.shape == combined.shape
    assert np.abs(result - combined).max() <= 1e-5
    assert result[..., :3].max() > 0.0, "the render is black"
    return result


def test_engine_is_registered_with_its_panels(engine):
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "RAYTRACER"  # an engine Blender does not know is refused
    assert scene.render.engine == "RAYTRACER"
    assert engine.RaytracerRenderEngine.bl_label == "Raytracer"
    assert scene.raytracer.integrator == "PATH" and scene.raytracer.samples == 128
    shown = {name for name in ("RENDER_PT_color_management", "RENDER_PT_format",
                               "CYCLES_RENDER_PT_light_paths_max_bounces",
                               "CYCLES_RENDER_PT_film_transparency", "EEVEE_MATERIAL_PT_surface",
                               "EEVEE_WORLD_PT_surface", "RAYTRACER_RENDER_PT_settings")
             if "RAYTRACER" in getattr(bpy.types, name).COMPAT_ENGINES}
    assert len(shown) == 7, shown
    # Cycles' own sampling panel is not: the engine has its own settings.
    assert "RAYTRACER" not in bpy.types.CYCLES_RENDER_PT_sampling.COMPAT_ENGINES
    assert "RAYTRACER" not in bpy.types.CYCLES_RENDER_PT_light_paths_fast_gi.COMPAT_ENGINES


class FakeLayout:
    """Stands in for a panel's layout (there is no UI in the background): records what a
    draw function shows and checks that every property it names exists."""

    def __init__(self, shown):
        self.shown = shown
        self.use_property_split = self.use_property_decorate = self.active = self.enabled = True

    def prop(self, data, name, **_kwargs):
        assert name in data.bl_rna.properties, f"{data.bl_rna.identifier} has no {name}"
        self.shown.append(name)

    def label(self, **_kwargs):
        pass

    def row(self, **_kwargs):
        return FakeLayout(self.shown)

    column = row


@pytest.mark.parametrize("integrator", ["PATH", "WHITTED"])
def test_panels_draw_the_settings(engine, integrator):
    from raytracer_export import ui
    scene = open_scene(os.path.join(COURSE, "def_scene.blend"))
    scene.raytracer.integrator = integrator
    shown = []
    for panel in ui.classes:
        panel.draw(type("Panel", (), {"layout": FakeLayout(shown)})(), bpy.context)
    for name in ("integrator", "samples", "time_limit", "use_adaptive_sampling",
                 "adaptive_threshold", "use_denoising", "seed", "threads", "use_pass_z",
                 "use_pass_normal", "use_pass_object_index", "denoising_store_passes"):
        assert name in shown, name


@pytest.mark.parametrize("blend", ["Test1", "Test2", "Test3", "def_scene"])
def test_f12_on_course_scene_equals_cli(engine, tmp_path, blend):
    scene = open_scene(os.path.join(COURSE, f"{blend}.blend"))
    small(scene)
    scene.raytracer.samples = 16
    result = assert_matches_cli(engine, scene, tmp_path, blend)
    r = scene.render
    assert result.shape[:2] == (r.resolution_y * r.resolution_percentage // 100,
                                r.resolution_x * r.resolution_percentage // 100)
    if blend == "Test1":
        os.makedirs(PICTURES, exist_ok=True)
        bigger = open_scene(os.path.join(COURSE, "Test1.blend"), percentage=25)
        bigger.raytracer.samples = 64
        bpy.ops.render.render()
        settings = bigger.render.image_settings
        settings.file_format, settings.color_depth = "PNG", "8"
        bpy.data.images["Render Result"].save_render(os.path.join(PICTURES, "Test1.png"))


@pytest.mark.parametrize("blend", ["classroom/assets/lamps/lamps.blend",
                                   "gltf-blender-io/tests/scenes/04_lights.blend",
                                   "gltf-blender-io/tests/scenes/22_simple_GN.blend"])
def test_f12_on_wild_file_equals_cli(engine, tmp_path, blend):
    path = os.path.join(WILD, blend)
    if not os.path.isfile(path):
        pytest.skip(f"{path} is not in the corpus")
    scene = open_scene(path)
    small(scene)
    scene.raytracer.samples = 8
    assert_matches_cli(engine, scene, tmp_path, os.path.basename(blend))


def test_settings_travel_in_the_scene_file(engine, tmp_path):
    """The engine's settings are the scene file's: the CLI renders what F12 renders."""
    scene = open_scene(os.path.join(COURSE, "Test2.blend"), percentage=5)
    rt = scene.raytracer
    rt.integrator, rt.samples, rt.seed, rt.threads, rt.time_limit = "WHITTED", 3, 7, 1, 0.0
    rt.use_denoising = True  # written off: only the path tracer is denoised
    bpy.ops.render.render()
    (scene_txt,) = kept_scenes(tmp_path)
    lines = open(scene_txt, encoding="utf-8").read().splitlines()
    for line in ("integrator whitted", "samples 3", "seed 7", "threads 1", "denoising 0"):
        assert line in lines, line
    # They are stored in the .blend, and the exporter's CLI (without the add-on) reads them.
    blend = tmp_path / "saved.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    out = tmp_path / "cli.txt"
    proc = subprocess.run([sys.executable, os.path.join(PROJECT, "blender", "export_cli.py"),
                           str(blend), str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    text = out.read_text().splitlines()
    for line in ("integrator whitted", "samples 3", "seed 7", "threads 1", "denoising 0"):
        assert line in text, line
    # With another engine chosen, Cycles' settings are written, as before.
    scene.render.engine = "CYCLES"
    from raytracer_export.exporter import export_scene, write_file
    out = tmp_path / "cycles.txt"
    write_file(str(out), export_scene(bpy.context, str(out)))
    text = out.read_text().splitlines()
    assert not any(line.startswith("integrator") for line in text)
    assert f"samples {scene.cycles.samples}" in text


def test_passes_reach_the_view_layer(engine, tmp_path, monkeypatch):
    """Depth, Normal, Object Index and the denoising data are registered and filled."""
    scene = open_scene(os.path.join(COURSE, "Test3.blend"))
    small(scene, 96)
    scene.raytracer.samples = 4
    layer = bpy.context.view_layer
    layer.use_pass_z = layer.use_pass_normal = layer.use_pass_object_index = True
    layer.cycles.denoising_store_passes = True
    seen = {}
    original = engine.RaytracerRenderEngine.hand_over

    def hand_over(self, result, **kwargs):
        for p in result.layers[0].passes:
            values = np.empty(len(p.rect) * p.channels, dtype=np.float32)
            p.rect.foreach_get(values)
            seen[p.name] = values.reshape(-1, p.channels)
        return original(self, result, **kwargs)

    monkeypatch.setattr(engine.RaytracerRenderEngine, "hand_over", hand_over)
    bpy.ops.render.render()
    for name in ("Combined", "Depth", "Normal", "Object Index", "Denoising Albedo",
                 "Denoising Normal", "Denoising Depth"):
        assert name in seen, (name, sorted(seen))
    (scene_txt,) = kept_scenes(tmp_path)
    cli = cli_render(engine, scene, layer, scene_txt, tmp_path / "passes.exr")
    depth = cli["ViewLayer.Depth.Z"]
    # Blender's passes run bottom-up, the EXR's rows top-down.
    assert np.allclose(seen["Depth"][:, 0], np.flipud(depth).ravel(), rtol=1e-6)
    normal = np.stack([cli[f"ViewLayer.Normal.{c}"] for c in "XYZ"], axis=-1)
    assert np.allclose(seen["Normal"], np.flipud(normal).reshape(-1, 3), atol=1e-6)
    assert seen["Object Index"].max() >= 0.0


def test_region_crop_and_percentage(engine, tmp_path):
    scene = open_scene(os.path.join(COURSE, "Test1.blend"))
    small(scene, 128)
    scene.raytracer.samples = 4
    r = scene.render
    r.use_border, r.border_min_x, r.border_max_x = True, 0.25, 0.75
    r.border_min_y, r.border_max_y = 0.5, 1.0
    w, h = r.resolution_x * r.resolution_percentage // 100, r.resolution_y * r.resolution_percentage // 100
    for crop in (True, False):
        shutil.rmtree(tmp_path / "keep", ignore_errors=True)
        r.use_crop_to_border = crop
        result = render_result(scene, tmp_path / f"crop{crop}.exr")
        (scene_txt,) = kept_scenes(tmp_path)
        region = cli_render(engine, scene, bpy.context.view_layer, scene_txt,
                            tmp_path / f"cli{crop}.exr")["ViewLayer.Combined"]
        x0, x1, y0 = int(0.25 * w), int(0.75 * w), h - int(1.0 * h)
        assert region.shape[:2] == (int(1.0 * h) - int(0.5 * h), x1 - x0)
        if crop:
            assert np.abs(result - region).max() <= 1e-5
        else:
            assert result.shape[:2] == (h, w)
            inside = result[y0:y0 + region.shape[0], x0:x1]
            assert np.abs(inside - region).max() <= 1e-5
            outside = result.copy()
            outside[y0:y0 + region.shape[0], x0:x1] = 0
            assert outside.max() == 0.0


def test_view_layers_render_each(engine, tmp_path, monkeypatch):
    """Each view layer is rendered with its own visibility, into its own layer."""
    scene = open_scene(os.path.join(COURSE, "def_scene.blend"))
    small(scene, 96)
    scene.raytracer.samples = 2
    first = scene.view_layers[0]
    second = scene.view_layers.new("Without")
    hidden = next(ob for ob in scene.objects if ob.type == "MESH")
    coll = bpy.data.collections.new("Hidden")
    scene.collection.children.link(coll)
    for c in list(hidden.users_collection):
        c.objects.unlink(hidden)
    coll.objects.link(hidden)
    second.layer_collection.children["Hidden"].exclude = True
    seen = {}
    original = engine.RaytracerRenderEngine.hand_over

    def hand_over(self, result, **kwargs):
        for layer in result.layers:
            p = layer.passes["Combined"]
            values = np.empty(len(p.rect) * 4, dtype=np.float32)
            p.rect.foreach_get(values)
            seen[layer.name] = values
        return original(self, result, **kwargs)

    monkeypatch.setattr(engine.RaytracerRenderEngine, "hand_over", hand_over)
    bpy.ops.render.render()
    assert set(seen) == {first.name, "Without"}
    assert np.abs(seen[first.name] - seen["Without"]).max() > 0.01
    scenes = kept_scenes(tmp_path)
    assert len(scenes) == 2
    counts = [open(s, encoding="utf-8").read().count(hidden.name) for s in scenes]
    assert sorted(c > 0 for c in counts) == [False, True]


def move_first_mesh(scene, keys):
    """Keyframes the x location of the scene's first mesh: (frame, x) pairs."""
    ob = next(o for o in scene.objects if o.type == "MESH")
    for frame, x in keys:
        ob.location.x = x
        ob.keyframe_insert("location", index=0, frame=frame)


def test_animation_writes_blenders_frames(engine, tmp_path):
    scene = open_scene(os.path.join(COURSE, "def_scene.blend"))
    small(scene, 64)
    scene.raytracer.samples = 2
    move_first_mesh(scene, ((1, 0.0), (3, 2.0)))
    scene.frame_start, scene.frame_end = 1, 3
    scene.render.filepath = str(tmp_path / "frames" / "f_####")
    scene.render.image_settings.file_format = "PNG"
    bpy.ops.render.render(animation=True)
    frames = sorted(os.listdir(tmp_path / "frames"))
    assert frames == ["f_0001.png", "f_0002.png", "f_0003.png"]
    assert len(kept_scenes(tmp_path)) == 3
    images = [open(tmp_path / "frames" / f, "rb").read() for f in frames]
    assert images[0] != images[2]


def test_motion_blur_is_exported_through_the_engine(engine, tmp_path):
    scene = open_scene(os.path.join(COURSE, "def_scene.blend"))
    small(scene, 64)
    scene.raytracer.samples = 4
    move_first_mesh(scene, ((1, 0.0), (2, 1.0)))
    scene.frame_set(1)
    scene.render.use_motion_blur = True
    assert_matches_cli(engine, scene, tmp_path, "blur")
    (scene_txt,) = kept_scenes(tmp_path)
    assert "matrix_t1" in open(scene_txt, encoding="utf-8").read()
    assert scene.frame_current == 1 and scene.frame_subframe == 0.0


def _children():
    """Processes whose parent is this one."""
    me, out = os.getpid(), []
    for stat in glob.glob("/proc/[0-9]*/stat"):
        try:
            fields = open(stat).read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == me:
            out.append(stat)
    return out


@pytest.mark.skipif(not os.path.isdir("/proc"), reason="needs /proc to list processes")
def test_cancel_returns_within_a_second_and_cleans_up(engine, tmp_path, monkeypatch):
    scene = open_scene(os.path.join(COURSE, "Test3.blend"))
    small(scene, 480)
    scene.raytracer.samples = 100000
    scene.raytracer.use_adaptive_sampling = False
    scene.raytracer.time_limit = 30.0  # should the cancel not work
    bpy.context.preferences.addons["raytracer_export"].preferences.keep_files = ""
    before = set(glob.glob(os.path.join(tempfile.gettempdir(), "raytracer-*")))
    started = {}

    def cancelled(self):
        # Esc a second after the renderer started.
        if _children():
            started.setdefault("t", time.monotonic())
        return "t" in started and time.monotonic() - started["t"] > 1.0

    monkeypatch.setattr(engine.RaytracerRenderEngine, "cancelled", cancelled)
    bpy.ops.render.render()
    returned = time.monotonic()
    assert "t" in started, "the renderer never started"
    assert returned - (started["t"] + 1.0) < 1.0
    assert _children() == []
    assert set(glob.glob(os.path.join(tempfile.gettempdir(), "raytracer-*"))) == before
    # The render refined before the cancel, and keeps the image it had reached.
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth = "OPEN_EXR", "32"
    bpy.data.images["Render Result"].save_render(str(tmp_path / "cancelled.exr"))
    assert read_exr(tmp_path / "cancelled.exr")["RGBA"][..., :3].max() > 0.0


def test_missing_renderer_is_a_clear_error(engine, monkeypatch):
    monkeypatch.setenv("RAYTRACER", "/nonexistent/raytracer")
    monkeypatch.setenv("PATH", "/nonexistent")
    small(open_scene(os.path.join(COURSE, "def_scene.blend")), 32)
    with pytest.raises(RuntimeError, match="renderer program `raytracer` was not found"):
        bpy.ops.render.render()
    prefs = bpy.context.preferences.addons["raytracer_export"].preferences
    prefs.binary = "/nonexistent/mine"
    try:
        with pytest.raises(RuntimeError, match="preferences is not an executable file: "
                                               "/nonexistent/mine"):
            bpy.ops.render.render()
    finally:
        prefs.binary = ""


def test_failed_render_reports_the_renderers_error(engine, tmp_path):
    """A renderer that fails: its error is Blender's error, and nothing is left behind."""
    fake = tmp_path / "failing"
    fake.write_text("#!/bin/sh\necho 'error: simulated failure' >&2\nexit 2\n")
    fake.chmod(0o755)
    prefs = bpy.context.preferences.addons["raytracer_export"].preferences
    prefs.binary = str(fake)
    try:
        scene = open_scene(os.path.join(COURSE, "def_scene.blend"))
        small(scene, 32)
        with pytest.raises(RuntimeError, match="the render failed: error: simulated failure"):
            bpy.ops.render.render()
    finally:
        prefs.binary = ""
    assert _children() == []
