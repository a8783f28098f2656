"""Raytracer for Blender: a render engine (Render Properties > Render Engine > Raytracer)
and File > Export > Raytracer scene (.txt)."""

bl_info = {
    "name": "Raytracer",
    "author": "Raytracer project",
    "version": (1, 1, 0),
    "blender": (4, 2, 0),
    "location": "Render Properties > Render Engine; File > Export > Raytracer scene (.txt)",
    "description": "Render with the raytracer from Blender, or export the scene to its "
                   "text scene format",
    "category": "Render",
}


def _modules():
    from . import engine, export_operator, properties, ui
    return (properties, engine, ui, export_operator)


def register():
    for module in _modules():
        module.register()


def unregister():
    for module in reversed(_modules()):
        module.unregister()
