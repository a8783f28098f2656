"""Raytracer scene exporter: File > Export > Raytracer scene (.txt)."""

bl_info = {
    "name": "Raytracer scene exporter",
    "author": "Raytracer project",
    "version": (1, 0, 0),
    "blender": (4, 2, 0),
    "location": "File > Export > Raytracer scene (.txt)",
    "description": "Export the scene to the raytracer's text scene format",
    "category": "Import-Export",
}


def register():
    from . import export_operator as operator
    operator.register()


def unregister():
    from . import export_operator as operator
    operator.unregister()
