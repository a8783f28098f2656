"""The File > Export operator and its menu entry."""
import bpy
from bpy.props import BoolProperty, EnumProperty, IntProperty, StringProperty
from bpy_extras.io_utils import ExportHelper

from .context import ExportOptions
from .exporter import export_scene, write_file


class EXPORT_SCENE_OT_raytracer(bpy.types.Operator, ExportHelper):
    """Export the scene to the raytracer's text scene format"""

    bl_idname = "export_scene.raytracer"
    bl_label = "Export Raytracer Scene"
    bl_options = {"PRESET"}

    filename_ext = ".txt"
    filter_glob: StringProperty(default="*.txt", options={"HIDDEN"})

    use_selection: BoolProperty(name="Selection Only",
                                description="Export only the selected objects", default=False)
    apply_modifiers: BoolProperty(name="Apply Modifiers",
                                  description="Export meshes after their modifiers",
                                  default=True)
    copy_textures: BoolProperty(name="Copy Textures",
                                description="Copy image textures next to the scene file and "
                                            "refer to them by name", default=False)
    primitives: EnumProperty(
        name="Primitives",
        description="How meshes that are exactly a primitive named in their name are exported",
        items=(("ANALYTIC", "Analytic", "The exact sphere, cube, plane, torus, cylinder or cone "
                                        "(the seed's format and the course work)"),
               ("MESH", "Mesh", "The triangles Blender renders (smooth shading, facets)")),
        default="MESH")
    use_current_frame: BoolProperty(name="Current Frame",
                                    description="Export the current frame", default=True)
    frame: IntProperty(name="Frame", description="Frame to export when not the current one",
                       default=1)

    def execute(self, context):
        options = ExportOptions(selection_only=self.use_selection,
                                apply_modifiers=self.apply_modifiers,
                                copy_textures=self.copy_textures,
                                frame=None if self.use_current_frame else self.frame,
                                primitives=self.primitives.lower())
        try:
            ctx = export_scene(context, self.filepath, options)
            write_file(self.filepath, ctx)
        except OSError as exc:
            self.report({"ERROR"}, f"cannot write {self.filepath}: {exc}")
            return {"CANCELLED"}
        for w in ctx.warnings:
            self.report({"WARNING"}, str(w))
        self.report({"INFO"}, f"exported {self.filepath} ({len(ctx.warnings)} warnings)")
        return {"FINISHED"}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "use_selection")
        layout.prop(self, "apply_modifiers")
        layout.prop(self, "copy_textures")
        layout.prop(self, "primitives")
        layout.prop(self, "use_current_frame")
        row = layout.row()
        row.enabled = not self.use_current_frame
        row.prop(self, "frame")


def menu_func_export(self, context):
    self.layout.operator(EXPORT_SCENE_OT_raytracer.bl_idname, text="Raytracer scene (.txt)")


def register():
    bpy.utils.register_class(EXPORT_SCENE_OT_raytracer)
    bpy.types.TOPBAR_MT_file_export.append(menu_func_export)


def unregister():
    bpy.types.TOPBAR_MT_file_export.remove(menu_func_export)
    bpy.utils.unregister_class(EXPORT_SCENE_OT_raytracer)
