"""LIGHTS: point, sun, spot and area lights with Blender's parameters."""
from mathutils import Vector

from . import compat


def write_light(ctx, name, ob, matrix_world):
    light = ob.data
    kind = light.type
    ctx.text("name", name)
    ctx.line("location", *matrix_world.translation)
    ctx.line("intensity", float(light.energy))
    ctx.line("color", *tuple(light.color)[:3])
    ctx.line("light_type", kind)
    ctx.line("cast_shadows", bool(getattr(light, "use_shadow", True)))
    if kind in ("POINT", "SPOT"):
        ctx.line("shadow_soft_size", float(light.shadow_soft_size))
        ctx.line("use_soft_falloff", compat.light_soft_falloff(light))
    if kind in ("SUN", "SPOT", "AREA"):
        direction = (matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))).normalized()
        ctx.line("direction", *direction)
    if kind == "SUN":
        ctx.line("angle", float(light.angle))
    elif kind == "SPOT":
        ctx.line("spot_size", float(light.spot_size))
        ctx.line("spot_blend", float(light.spot_blend))
    elif kind == "AREA":
        ctx.line("area_shape", light.shape)
        ctx.line("area_size", float(light.size))
        ctx.line("area_size_y", float(light.size_y))
        ctx.matrix("matrix", matrix_world)
        if not getattr(light, "normalize", True):
            ctx.line("area_normalize", False)
        if getattr(light, "spread", 3.141592653589793) < 3.14159:
            ctx.warn("area light spread below 180 degrees is not exported", object=name)
    elif kind not in ("POINT",):
        ctx.warn(f"light type {kind} is not supported", object=name)
    ctx.line("exposure", float(getattr(light, "exposure", 0.0)))
    ctx.line("visible_camera", bool(getattr(ob, "visible_camera", False)))


def write_lights(ctx, entries):
    """``entries``: (name, lines) per light, written by name."""
    entries = sorted(entries, key=lambda e: e[0])
    ctx.line(f"LIGHTS {len(entries)}")
    for _name, lines in entries:
        ctx.lines.extend(lines)
