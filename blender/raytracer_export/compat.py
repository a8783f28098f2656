"""Guards for the parts of the Blender API that changed between 4.2 LTS and 5.0."""
import bpy

VERSION = bpy.app.version

# Blender 5.0 always uses nodes for materials and worlds; ``use_nodes`` is deprecated.
NODES_ALWAYS = VERSION >= (5, 0, 0)

# The Glossy BSDF node became ShaderNodeBsdfAnisotropic in 4.0; older files may still
# name it ShaderNodeBsdfGlossy.
GLOSSY_IDNAMES = {"ShaderNodeBsdfAnisotropic", "ShaderNodeBsdfGlossy"}


def node_tree(idblock):
    """The node tree a material or world renders with, or None."""
    tree = getattr(idblock, "node_tree", None)
    if tree is None:
        return None
    if NODES_ALWAYS:
        return tree
    return tree if getattr(idblock, "use_nodes", False) else None


def corner_normals(mesh):
    """Per-corner (loop) normals as a flat list of floats, 3 per corner."""
    import numpy as np

    n = len(mesh.loops)
    out = np.empty(n * 3, dtype=np.float64)
    if VERSION >= (4, 1, 0):
        mesh.corner_normals.foreach_get("vector", out)
    else:  # pragma: no cover - Blender < 4.1
        mesh.calc_normals_split()
        mesh.loops.foreach_get("normal", out)
    return out.reshape(n, 3)


def motion_blur_position(scene):
    """Where the shutter sits around the frame: START, CENTER or END."""
    render = scene.render
    if hasattr(render, "motion_blur_position"):
        return render.motion_blur_position
    cycles = getattr(scene, "cycles", None)
    return getattr(cycles, "motion_blur_position", "CENTER")


def light_soft_falloff(light):
    return bool(getattr(light, "use_soft_falloff", True))
