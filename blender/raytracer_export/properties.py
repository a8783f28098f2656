"""The engine's settings, stored in the .blend file (``scene.raytracer``), and the add-on's
preferences (where the renderer binary is)."""
import os

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

ENGINE_ID = "RAYTRACER"


class RaytracerRenderSettings(bpy.types.PropertyGroup):
    """What Render Properties > Raytracer sets. The exporter writes these into the scene file
    when the scene's render engine is Raytracer (Cycles' own settings otherwise), so the
    command-line export renders as F12 does."""

    integrator: EnumProperty(
        name="Integrator",
        description="How light is computed",
        items=(("PATH", "Path Tracing", "Unbiased path tracing as Cycles does it"),
               ("WHITTED", "Whitted", "Recursive mirror and glass rays with direct light, "
                                      "the course's raytracer"),
               ("NORMALS", "Normals", "The shading normal of the first surface, as colour")),
        default="PATH")
    samples: IntProperty(name="Samples", description="Samples per pixel (path tracing)",
                         default=128, min=1, soft_max=4096)
    time_limit: FloatProperty(name="Time Limit",
                              description="Stop adding samples after this long (0: no limit)",
                              default=0.0, min=0.0, subtype="TIME_ABSOLUTE", unit="TIME_ABSOLUTE")
    use_adaptive_sampling: BoolProperty(
        name="Noise Threshold", description="Stop sampling pixels once their noise is below "
                                            "the threshold, as Cycles does", default=True)
    adaptive_threshold: FloatProperty(name="Noise Threshold",
                                      description="Noise level at which a pixel stops",
                                      default=0.01, min=0.0, max=1.0, precision=4)
    adaptive_min_samples: IntProperty(name="Min Samples",
                                      description="Samples before a pixel may stop "
                                                  "(0: automatic, from the threshold)",
                                      default=0, min=0, soft_max=4096)
    use_denoising: BoolProperty(name="Denoise",
                                description="Denoise with Intel Open Image Denoise, guided "
                                            "by albedo and normal, as Cycles does",
                                default=True)
    seed: IntProperty(name="Seed", description="Seed of the sample patterns", default=0, min=0)
    use_animated_seed: BoolProperty(name="Animated Seed",
                                    description="Change the seed with the frame", default=False)
    threads: IntProperty(name="Threads", description="Worker threads (0: all cores)",
                         default=0, min=0, max=1024)


def engine_settings(scene):
    """``scene.raytracer`` when the scene renders with this engine, else None."""
    if scene.render.engine != ENGINE_ID:
        return None
    return getattr(scene, "raytracer", None)


class RaytracerPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    binary: StringProperty(
        name="Renderer",
        description="The raytracer program; empty: the RAYTRACER environment variable, then a "
                    "raytracer beside the add-on, then the PATH",
        subtype="FILE_PATH", default="")

    keep_files: StringProperty(
        name="Keep Files In",
        description="Keep each render's exported scene and images in a folder of this "
                    "directory (to render them again from the command line, or for a bug "
                    "report); empty: a temporary directory, removed after the render",
        subtype="DIR_PATH", default="")

    def draw(self, context):
        self.layout.prop(self, "binary")
        self.layout.prop(self, "keep_files")


def preferences(context=None):
    """The add-on's preferences, or None when it runs without being enabled as an add-on
    (a script that imports the package)."""
    context = context or bpy.context
    addon = context.preferences.addons.get(__package__)
    return addon.preferences if addon is not None else None


def keep_directory(scene, view_layer):
    """Where a render keeps its files (created), when the preferences say so; else None."""
    prefs = preferences()
    if prefs is None or not prefs.keep_files:
        return None
    name = bpy.path.clean_name(f"{scene.name}_{view_layer.name}_{scene.frame_current:04d}")
    path = os.path.join(bpy.path.abspath(prefs.keep_files), name)
    os.makedirs(path, exist_ok=True)
    return path


def register_settings():
    """Makes ``scene.raytracer`` readable: what the .blend stores for it stays in the file
    while the add-on is not registered, and reappears with the class (export_cli.py, which
    runs without the add-on enabled, reads it this way)."""
    bpy.utils.register_class(RaytracerRenderSettings)
    bpy.types.Scene.raytracer = bpy.props.PointerProperty(type=RaytracerRenderSettings)


def unregister_settings():
    del bpy.types.Scene.raytracer
    bpy.utils.unregister_class(RaytracerRenderSettings)


def register():
    register_settings()
    bpy.utils.register_class(RaytracerPreferences)


def unregister():
    bpy.utils.unregister_class(RaytracerPreferences)
    unregister_settings()
