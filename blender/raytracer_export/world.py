"""SCENE_SETTINGS: world background, colour management and render settings."""
import os

import bpy

from . import compat, nodes, properties
from .materials import MaterialContext
from .sockets import follow, inp
from .textures import MISSING_COLOR, resolve_image_path

# The seed's exporter always wrote this ambient term; Blender has no equivalent.
AMBIENT_LIGHT = (0.1, 0.1, 0.1)
DEFAULT_BACKGROUND = (0.05087608844041824,) * 3


class WorldExport:
    """What the export writes of a world: the constant colour and strength that the
    ``background_*`` keys hold (the whole world when ``graph`` is None), and the lines of
    its node graph (``world_nodes``) when it is evaluated per direction."""

    def __init__(self, color, strength, graph=None):
        self.color, self.strength, self.graph = color, strength, graph


class _WorldContext(MaterialContext):
    """The node writer's context for a world graph: warnings name the world."""

    def __init__(self, ctx, world_name):
        super().__init__(ctx, None, None)
        self.world = world_name

    def warn(self, message, node=None):
        self.ctx.warn(message, world=self.world, node=node.name if node is not None else None)


def world_background(ctx, world):
    """The world as Cycles sees it (a :class:`WorldExport`), warning about what is lost. A
    Background of constant inputs is the ``background_*`` keys alone; any other graph
    whose nodes the renderer evaluates is written whole."""
    if world is None:
        return WorldExport((0.0, 0.0, 0.0), 0.0)
    tree = compat.node_tree(world)
    if tree is None:
        return WorldExport(tuple(world.color), 1.0)
    output = _active_output(tree)
    if output is None:
        ctx.warn("no World Output node; the background is black", world=world.name)
        return WorldExport((0.0, 0.0, 0.0), 0.0)
    volume, _ = follow(inp(output, "Volume"))
    if volume is not None:
        ctx.warn(f"world volume {volume.bl_idname} is not rendered (no volumes yet)",
                 world=world.name, node=volume.name)
    surface = inp(output, "Surface")
    node, _ = follow(surface)
    if node is None:
        return WorldExport((0.0, 0.0, 0.0), 0.0)
    constant = node.bl_idname == "ShaderNodeBackground" and all(
        follow(inp(node, name))[0] is None for name in ("Color", "Strength"))
    if not constant and nodes.surface_supported(surface):
        wctx = _WorldContext(ctx, world.name)
        graph = nodes.GraphWriter(wctx).write_surface(surface)
        wctx.warn_unread_links()
        color, strength = _constant_background(ctx, world, node, quiet=True)
        return WorldExport(color, strength, graph)
    color, strength = _constant_background(ctx, world, node)
    return WorldExport(color, strength)


def _constant_background(ctx, world, node, quiet=False):
    """(colour, strength) of the Surface's shader ``node`` read as one constant Background;
    ``quiet`` when a graph says the world exactly (what this drops is then not lost)."""
    def warn(*args, **kwargs):
        if not quiet:
            ctx.warn(*args, **kwargs)

    if node.bl_idname != "ShaderNodeBackground":
        warn(f"{node.bl_idname} drives the world surface; only a Background node is "
                 "exported, the background falls back to the world colour",
                 world=world.name, node=node.name)
        return tuple(world.color), 1.0
    color_in, strength_in = inp(node, "Color"), inp(node, "Strength")
    color = tuple(color_in.default_value)[:3]
    strength = float(strength_in.default_value)
    for sock in (color_in, strength_in):
        src, _ = follow(sock)
        if src is None:
            continue
        missing = _missing_image(ctx, src)
        if missing is not None:
            warn(f"environment texture file not found: '{missing}'; Cycles renders the "
                     "world magenta, its missing-image colour, and so does this export",
                     world=world.name, node=src.name)
            if sock is color_in:
                color = MISSING_COLOR
            continue
        warn(f"{src.bl_idname} connected to Background {sock.name} cannot be "
                 f"exported; using the socket's value instead",
                 world=world.name, node=src.name)
    return color, strength


def write_world(ctx, world, export):
    """The ``world_*`` keys: the graph, the ray visibility and how Cycles samples it."""
    if export.graph is not None:
        ctx.lines.append(f"world_nodes {len(export.graph)}")
        ctx.lines.extend(export.graph)
    if world is None:
        return
    vis = getattr(world, "visibility", None) or getattr(world, "cycles_visibility", None)
    if vis is not None:
        for kind in ("camera", "diffuse", "glossy", "transmission"):
            ctx.line(f"world_visible_{kind}", bool(getattr(vis, kind, True)))
    cycles = getattr(world, "cycles", None)
    if cycles is not None:
        method = getattr(cycles, "sampling_method", "AUTOMATIC")
        ctx.text("world_sampling", method)
        if method == "MANUAL":
            ctx.line("world_map_resolution", int(cycles.sample_map_resolution))


def _missing_image(ctx, node):
    """The stored path of an Environment Texture's image file when it cannot be found."""
    if node.bl_idname != "ShaderNodeTexEnvironment":
        return None
    image = node.image
    if image is None:
        return "(no image)"
    if image.source != "FILE" or image.packed_file is not None:
        return None
    if resolve_image_path(image, ctx.blend_dir) is not None:
        return None
    return image.filepath


def _active_output(tree):
    outputs = [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputWorld"]
    for n in outputs:
        if n.is_active_output:
            return n
    return outputs[0] if outputs else None


def ocio_config_path():
    """The OCIO config this Blender uses: ``$OCIO`` when set (Blender honours it), else
    the one it ships. None when neither is a file."""
    env = os.environ.get("OCIO")
    if env and os.path.isfile(env):
        return os.path.abspath(env)
    datafiles = bpy.utils.system_resource("DATAFILES") or ""
    path = os.path.join(datafiles, "colormanagement", "config.ocio")
    return os.path.abspath(path) if datafiles and os.path.isfile(path) else None


SHUTTER_CURVE_SAMPLES = 65


def write_shutter_curve(ctx, render):
    """``shutter_curve``: the shutter's openness at evenly spaced times, when it is not fully
    open throughout (Blender's default curve)."""
    curve = render.motion_blur_shutter_curve
    curve.initialize()
    values = [max(0.0, float(curve.evaluate(curve.curves[0], i / (SHUTTER_CURVE_SAMPLES - 1))))
              for i in range(SHUTTER_CURVE_SAMPLES)]
    if any(abs(v - values[0]) > 1e-6 for v in values):
        ctx.block("shutter_curve", [(v,) for v in values])


def write_scene_settings(ctx, scene, frame):
    export = world_background(ctx, scene.world)
    color, strength = export.color, export.strength
    r = scene.render
    cycles = getattr(scene, "cycles", None)

    def cy(name, default):
        return getattr(cycles, name, default) if cycles is not None else default

    # With this engine chosen, its own settings replace Cycles' sampling settings.
    engine = properties.engine_settings(scene)
    ours = {} if engine is None else {
        "samples": engine.samples, "seed": engine.seed,
        "use_animated_seed": engine.use_animated_seed, "time_limit": engine.time_limit,
        "use_adaptive_sampling": engine.use_adaptive_sampling,
        "adaptive_threshold": engine.adaptive_threshold,
        "adaptive_min_samples": engine.adaptive_min_samples,
        # Only the path tracer is denoised (as in Cycles); the panel greys it out otherwise.
        "use_denoising": engine.use_denoising and engine.integrator == "PATH"}

    def setting(name, default):
        return ours[name] if name in ours else cy(name, default)

    vs = scene.view_settings
    ctx.line("SCENE_SETTINGS")
    ctx.line("background_color", *color)
    ctx.line("background_strength", strength)
    ctx.line("ambient_light", *AMBIENT_LIGHT)
    ctx.line("frame_current", int(frame))
    ctx.line("frame_start", int(scene.frame_start))
    ctx.line("frame_end", int(scene.frame_end))
    ctx.line("fps", int(r.fps) if r.fps_base == 1.0 else r.fps / r.fps_base)
    ctx.line("max_bounces", int(cy("max_bounces", 12)))
    ctx.line("diffuse_bounces", int(cy("diffuse_bounces", 4)))
    ctx.line("glossy_bounces", int(cy("glossy_bounces", 4)))
    ctx.line("transmission_bounces", int(cy("transmission_bounces", 12)))
    ctx.line("transparent_bounces", int(cy("transparent_max_bounces", 8)))
    ctx.text("view_transform", vs.view_transform)
    ctx.text("look", vs.look)
    ctx.text("display_device", scene.display_settings.display_device)
    config = ocio_config_path()
    if config is not None:
        ctx.text("ocio_config", config)
    ctx.line("exposure", float(vs.exposure))
    ctx.line("gamma", float(vs.gamma))
    ctx.line("samples", int(setting("samples", 64)))
    if engine is not None:
        ctx.text("integrator", engine.integrator.lower())
        ctx.line("threads", int(engine.threads))
    ctx.line("clamp_direct", float(cy("sample_clamp_direct", 0.0)))
    ctx.line("clamp_indirect", float(cy("sample_clamp_indirect", 10.0)))
    ctx.line("filter_width", float(cy("filter_width", 1.5)))
    ctx.line("blur_glossy", float(cy("blur_glossy", 1.0)))
    ctx.line("caustics_reflective", bool(cy("caustics_reflective", True)))
    ctx.line("caustics_refractive", bool(cy("caustics_refractive", True)))
    ctx.line("motion_blur", bool(r.use_motion_blur))
    ctx.line("motion_blur_shutter", float(r.motion_blur_shutter))
    ctx.text("motion_blur_position", compat.motion_blur_position(scene))
    if r.use_motion_blur:
        write_shutter_curve(ctx, r)
        if cy("rolling_shutter_type", "NONE") != "NONE":
            ctx.warn("rolling shutter is not exported; the whole frame is exposed at once")
    ctx.line("film_exposure", float(cy("film_exposure", 1.0)))
    ctx.line("dither_intensity", float(r.dither_intensity))
    ctx.line("film_transparent", bool(r.film_transparent))
    ctx.line("film_transparent_glass", bool(cy("film_transparent_glass", False)))
    if r.use_border:
        ctx.line("render_region", float(r.border_min_x), float(r.border_min_y),
                 float(r.border_max_x), float(r.border_max_y))
        ctx.line("crop_to_region", bool(r.use_crop_to_border))
    ctx.line("seed", int(setting("seed", 0)))
    ctx.line("animated_seed", bool(setting("use_animated_seed", False)))
    ctx.line("time_limit", float(setting("time_limit", 0.0)))
    ctx.line("adaptive_sampling", bool(setting("use_adaptive_sampling", False)))
    ctx.line("adaptive_threshold", float(setting("adaptive_threshold", 0.01)))
    ctx.line("adaptive_min_samples", int(setting("adaptive_min_samples", 0)))
    ctx.line("denoising", bool(setting("use_denoising", False)))
    ctx.text("denoising_input_passes", str(cy("denoising_input_passes", "RGB_ALBEDO_NORMAL")))
    ctx.text("denoising_prefilter", str(cy("denoising_prefilter", "ACCURATE")))
    ctx.text("denoising_quality", str(cy("denoising_quality", "HIGH")))
    if engine is None and cy("use_denoising", False) and cy("denoiser", "OPENIMAGEDENOISE") == "OPTIX":
        ctx.warn("the OptiX denoiser is not available (it runs on NVIDIA GPUs): Open Image Denoise is used")
    ctx.line("pixel_filter_type", str(cy("pixel_filter_type", "BLACKMAN_HARRIS")))
    write_world(ctx, scene.world, export)
    if cy("use_fast_gi", False):
        ctx.warn("Fast GI Approximation (the world's ambient occlusion) is not rendered; "
                 "light bounces in full, as with it off")
    ctx.lines.append("")
