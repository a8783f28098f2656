"""Render Properties > Render Engine > Raytracer: F12 and animation renders by the renderer.

Each view layer of each frame is exported from the depsgraph Blender gives the engine into a
scene file in a temporary directory, rendered there by the `raytracer` program (a child
process, so a crash or a cancel never takes Blender down), and read back as a multilayer EXR
in linear light into Blender's render result, whose colour management then makes the
picture. The renderer reports progress as lines on stderr and writes a preview EXR after
each pass, which the engine shows while the render refines.
"""
import os
import queue
import shutil
import subprocess
import sys
import tempfile
import threading

import bpy

from . import properties
from .context import ExportOptions, summarize
from .exporter import export_depsgraph, write_file

BINARY_NAME = "raytracer.exe" if sys.platform == "win32" else "raytracer"
PREVIEW_INTERVAL = 1.0  # seconds between the previews the renderer writes
KILL_AFTER = 0.5  # seconds a cancelled renderer has to exit before it is killed


class BinaryNotFound(Exception):
    pass


def find_binary(context=None):
    """The renderer program: the add-on's preference, else the RAYTRACER environment
    variable, else `raytracer` beside the add-on (or in its `bin/`), else on the PATH."""
    prefs = properties.preferences(context)
    chosen = bpy.path.abspath(prefs.binary) if prefs is not None and prefs.binary else ""
    if chosen:
        if os.path.isfile(chosen) and os.access(chosen, os.X_OK):
            return chosen
        raise BinaryNotFound(f"the renderer set in the add-on's preferences is not an "
                             f"executable file: {chosen}")
    env = os.environ.get("RAYTRACER", "")
    here = os.path.dirname(os.path.abspath(__file__))
    bundled = [os.path.join(here, BINARY_NAME), os.path.join(here, "bin", BINARY_NAME)]
    looked = ([env] if env else []) + bundled
    for path in looked:
        if path in bundled and os.path.isfile(path) and not os.access(path, os.X_OK):
            _make_executable(path)
        if os.path.isfile(path) and os.access(path, os.X_OK):
            return path
    on_path = shutil.which(BINARY_NAME)
    if on_path:
        return on_path
    raise BinaryNotFound(
        f"the renderer program `{BINARY_NAME}` was not found (looked in: "
        f"{', '.join(looked + ['PATH'])}); build it with `cargo build --release` and set its "
        f"path in Preferences > Add-ons > Raytracer")


def _make_executable(path):
    """Blender's extension installer unzips without file modes: a renderer bundled in the
    zip (build_zip.py --binary) arrives not executable."""
    try:
        os.chmod(path, os.stat(path).st_mode | 0o111)
    except OSError:
        pass  # not ours to change: find_binary goes on looking


def wanted_passes(scene, view_layer):
    """The passes besides Combined that the view layer asks for and this engine makes:
    (name, channels, channel ids, type) as Blender registers them."""
    out = []
    settings = scene.raytracer if hasattr(scene, "raytracer") else None
    if settings is None or settings.integrator != "PATH":
        return out
    if view_layer.use_pass_z:
        out.append(("Depth", 1, "Z", "VALUE"))
    if view_layer.use_pass_normal:
        out.append(("Normal", 3, "XYZ", "VECTOR"))
    if view_layer.use_pass_object_index:
        out.append(("Object Index", 1, "X", "VALUE"))
    cycles = getattr(view_layer, "cycles", None)
    if cycles is not None and getattr(cycles, "denoising_store_passes", False):
        if settings.use_denoising:
            out.append(("Noisy Image", 4, "RGBA", "COLOR"))
        out += [("Denoising Normal", 3, "XYZ", "VECTOR"), ("Denoising Albedo", 3, "RGB", "COLOR"),
                ("Denoising Depth", 1, "Z", "VALUE")]
    return out


def render_arguments(scene, view_layer, scene_path, output, preview=None):
    """The renderer's command line (without the program) for one view layer: everything
    else travels in the scene file, so the CLI given these arguments renders the same
    image."""
    args = ["render", scene_path, "-o", output, "--layer", view_layer.name]
    if wanted_passes(scene, view_layer):
        args.append("--passes")
    if scene.render.use_border:
        # Blender's render result is the region, cropped or not (it pastes it back itself).
        args.append("--crop")
    if preview is not None:
        args += ["--preview", preview, "--preview-interval", str(PREVIEW_INTERVAL),
                 "--progress-lines"]
    return args


def _read_lines(stream, out):
    for line in stream:
        out.put(line.rstrip("\n"))
    out.put(None)


class RaytracerRenderEngine(bpy.types.RenderEngine):
    bl_idname = properties.ENGINE_ID
    bl_label = "Raytracer"
    # Material and world previews are Blender's own (EEVEE): they re-render on every edit,
    # where starting a process and exporting the preview scene each time would lag behind.
    bl_use_preview = False
    bl_use_postprocess = True
    bl_use_eevee_viewport = True  # Material Preview shading in the viewport
    bl_use_shading_nodes_custom = False  # materials are Blender's shader nodes, as Cycles'

    def update_render_passes(self, scene=None, renderlayer=None):
        self.register_pass(scene, renderlayer, "Combined", 4, "RGBA", "COLOR")
        for name, channels, ids, kind in wanted_passes(scene, renderlayer):
            self.register_pass(scene, renderlayer, name, channels, ids, kind)

    def render(self, depsgraph):
        scene, view_layer = depsgraph.scene, depsgraph.view_layer
        try:
            binary = find_binary()
        except BinaryNotFound as exc:
            self.report({"ERROR"}, f"Raytracer: {exc}")
            return
        keep = properties.keep_directory(scene, view_layer)
        tmp = keep or tempfile.mkdtemp(prefix="raytracer-")
        try:
            self._render_in(tmp, binary, depsgraph, scene, view_layer)
        finally:
            if not keep:
                shutil.rmtree(tmp, ignore_errors=True)

    def _render_in(self, tmp, binary, depsgraph, scene, view_layer):
        self.update_stats("", "Raytracer | Exporting")
        scene_path = os.path.join(tmp, "scene.txt")
        try:
            ctx = export_depsgraph(depsgraph, scene_path, ExportOptions(), self.frame_set)
            write_file(scene_path, ctx)
        except OSError as exc:
            self.report({"ERROR"}, f"Raytracer: cannot write the scene to {tmp}: {exc}")
            return
        for line in summarize(ctx.warnings):
            self.report({"WARNING"}, line)
        output = os.path.join(tmp, "render.exr")
        preview = os.path.join(tmp, "preview.exr")
        args = render_arguments(scene, view_layer, scene_path, output, preview)
        # The final size (percentage applied); Blender clips it to the render region.
        result = self.begin_result(0, 0, self.resolution_x, self.resolution_y,
                                   layer=view_layer.name)
        shown = self._run([binary] + args, result, preview)
        if shown == "done" and os.path.isfile(output):
            result.load_from_file(output)
            self.hand_over(result)
        else:
            # A cancelled render keeps the last preview, as Cycles keeps what it has.
            self.hand_over(result, cancel=shown != "preview")

    def cancelled(self):
        """Whether the user asked the render to stop (Esc: Blender's test_break)."""
        return self.test_break()

    def hand_over(self, result, cancel=False):
        """Gives Blender the finished result (the one place it leaves the engine)."""
        self.end_result(result, cancel=cancel)

    def _run(self, command, result, preview):
        """Runs the renderer, showing progress and previews; "done", or after a cancel or a
        failure "preview" when a preview was shown, else "nothing"."""
        shown = "nothing"
        try:
            proc = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.PIPE, text=True, bufsize=1)
        except OSError as exc:
            self.report({"ERROR"}, f"Raytracer: cannot start {command[0]}: {exc}")
            return shown
        lines = queue.Queue()
        reader = threading.Thread(target=_read_lines, args=(proc.stderr, lines), daemon=True)
        reader.start()
        errors, samples = [], 0
        try:
            while True:
                if self.cancelled():
                    _stop(proc)
                    return shown
                try:
                    line = lines.get(timeout=0.05)
                except queue.Empty:
                    continue
                if line is None:
                    break
                words = line.split()
                if words[:1] == ["progress"] and len(words) == 3:
                    done, total = int(words[1]), max(1, int(words[2]))
                    self.update_progress(min(1.0, done / total))
                    self.update_stats("", f"Raytracer | Rendering {100 * done // total}%"
                                          + (f" | {samples} samples shown" if samples else ""))
                elif words[:1] == ["preview"] and len(words) == 2:
                    samples = int(words[1])
                    result.load_from_file(preview)
                    self.update_result(result)
                    shown = "preview"
                elif "warning:" in line:
                    self.report({"WARNING"}, f"Raytracer: {line}")
                elif line.strip():
                    errors.append(line)
            code = proc.wait()
        finally:
            if proc.poll() is None:
                _stop(proc)
            proc.stderr.close()
        if code != 0:
            message = "; ".join(errors[-5:]) or f"exit code {code}"
            self.report({"ERROR"}, f"Raytracer: the render failed: {message}")
            return shown
        return "done"


def _stop(proc):
    """Ends a renderer promptly: asked to stop, then killed, and always waited for, so that
    no process is left behind."""
    proc.terminate()
    try:
        proc.wait(timeout=KILL_AFTER)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def register():
    bpy.utils.register_class(RaytracerRenderEngine)


def unregister():
    bpy.utils.unregister_class(RaytracerRenderEngine)
