"""The engine's panels: its own settings, and the panels of Blender and Cycles that apply to
it (output, colour management, cameras, materials and worlds as nodes, Light Paths, Film,
Motion Blur), shown for it by adding it to their ``COMPAT_ENGINES``."""
import bpy

from .properties import ENGINE_ID

# Blender's panels for every engine that are not this engine's business: EEVEE's layer
# passes and filters do not apply, nor Simplify (the exporter does not read it).
EXCLUDED = {"VIEWLAYER_PT_filter", "VIEWLAYER_PT_layer_passes", "RENDER_PT_simplify"}
# EEVEE's node panels, which draw Blender's shader nodes as Cycles' do, and its material
# preview: previews are EEVEE's for an engine without bl_use_preview.
EEVEE_NODE_PANELS = ("MATERIAL_PT_preview", "EEVEE_MATERIAL_PT_context_material", "EEVEE_MATERIAL_PT_surface",
                     "EEVEE_MATERIAL_PT_volume", "EEVEE_WORLD_PT_surface",
                     "DATA_PT_camera_dof", "DATA_PT_camera_dof_aperture")
# Cycles' panels whose settings the exporter reads for this engine.
CYCLES_PANELS = ("CYCLES_RENDER_PT_light_paths", "CYCLES_RENDER_PT_light_paths_max_bounces",
                 "CYCLES_RENDER_PT_light_paths_clamping", "CYCLES_RENDER_PT_light_paths_caustics",
                 "CYCLES_RENDER_PT_film", "CYCLES_RENDER_PT_film_transparency",
                 "CYCLES_RENDER_PT_film_pixel_filter", "CYCLES_RENDER_PT_motion_blur",
                 "CYCLES_RENDER_PT_motion_blur_curve")


class RaytracerPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    COMPAT_ENGINES = {ENGINE_ID}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


class RAYTRACER_RENDER_PT_settings(RaytracerPanel, bpy.types.Panel):
    bl_label = "Raytracer"
    bl_context = "render"
    bl_order = 0

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.raytracer
        layout.prop(settings, "integrator")
        col = layout.column()
        col.prop(settings, "samples")
        col.prop(settings, "time_limit")
        path = settings.integrator == "PATH"
        row = layout.row(heading="Noise Threshold")
        row.active = path
        row.prop(settings, "use_adaptive_sampling", text="")
        sub = row.row()
        sub.active = settings.use_adaptive_sampling
        sub.prop(settings, "adaptive_threshold", text="")
        sub = layout.column()
        sub.active = path and settings.use_adaptive_sampling
        sub.prop(settings, "adaptive_min_samples")
        sub = layout.column()
        sub.active = path
        sub.prop(settings, "use_denoising")
        row = layout.row(align=True)
        row.prop(settings, "seed")
        row.prop(settings, "use_animated_seed", text="", icon="TIME")
        layout.prop(settings, "threads")
        if path:
            layout.label(text="Bounces: Light Paths below", icon="INFO")


class RAYTRACER_RENDER_PT_passes(RaytracerPanel, bpy.types.Panel):
    bl_label = "Passes"
    bl_context = "view_layer"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        view_layer = context.view_layer
        col = layout.column(heading="Include", align=True)
        col.active = context.scene.raytracer.integrator == "PATH"
        col.prop(view_layer, "use_pass_z")
        col.prop(view_layer, "use_pass_normal")
        col.prop(view_layer, "use_pass_object_index")
        cycles = getattr(view_layer, "cycles", None)
        if cycles is not None:
            col.prop(cycles, "denoising_store_passes", text="Denoising Data")
        if context.scene.raytracer.integrator != "PATH":
            layout.label(text="Passes are made by the path tracer", icon="INFO")


classes = (RAYTRACER_RENDER_PT_settings, RAYTRACER_RENDER_PT_passes)


def compatible_panels():
    """The existing panels shown for this engine too."""
    out = []
    for panel in bpy.types.Panel.__subclasses__():
        engines = getattr(panel, "COMPAT_ENGINES", None)
        name = panel.__name__
        if engines is None:
            continue
        if ("BLENDER_RENDER" in engines and name not in EXCLUDED) or \
                name in EEVEE_NODE_PANELS or name in CYCLES_PANELS:
            out.append(panel)
    return out


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    for panel in compatible_panels():
        # A set of the panel's own: Cycles' panels share their base class's set, and adding
        # to it would show every Cycles panel for this engine.
        panel.COMPAT_ENGINES = set(panel.COMPAT_ENGINES) | {ENGINE_ID}


def unregister():
    for panel in compatible_panels():
        if ENGINE_ID in panel.COMPAT_ENGINES:
            panel.COMPAT_ENGINES = set(panel.COMPAT_ENGINES) - {ENGINE_ID}
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
