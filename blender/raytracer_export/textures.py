"""Texture nodes: Image Texture, Checker Texture, their coordinates and files."""
import os
import shutil
from dataclasses import dataclass, field

import bpy

from .sockets import follow, inp, inp_get


@dataclass
class Texture:
    """A colour texture as the renderer needs it."""

    kind: str  # IMAGE, CHECKER or NODES
    node: str
    path: str | None = None  # written name of the image (IMAGE)
    tint: tuple = (1.0, 1.0, 1.0)  # constant factor applied after lookup
    coordinates: str = "UV"  # UV, GENERATED or OBJECT
    location: tuple = (0.0, 0.0, 0.0)
    rotation: tuple = (0.0, 0.0, 0.0)
    scale: tuple = (1.0, 1.0, 1.0)
    interpolation: str = "Linear"
    extension: str = "REPEAT"
    colorspace: str = "sRGB"
    color1: tuple = (0.8, 0.8, 0.8)
    color2: tuple = (0.2, 0.2, 0.2)
    checker_scale: float = 5.0
    nodes: list = field(default_factory=list)  # NODES: the lines of its material_nodes block
    lobes: list = field(default_factory=list)

    def fallback_color(self):
        if self.kind == "NODES":
            return (0.8, 0.8, 0.8)
        if self.kind == "CHECKER":
            return tuple(0.5 * (a + b) for a, b in zip(self.color1, self.color2))
        return (1.0, 1.0, 1.0)


def texture_coordinates(mctx, socket, default):
    """Texture coordinates and POINT mapping feeding a texture's Vector input."""
    coords = dict(coordinates=default, location=(0.0, 0.0, 0.0),
                  rotation=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0))
    node, out = follow(socket)
    if node is not None and node.bl_idname == "ShaderNodeMapping":
        if node.vector_type != "POINT":
            mctx.warn(f"Mapping type {node.vector_type} is treated as POINT", node)
        for key, name in (("location", "Location"), ("rotation", "Rotation"), ("scale", "Scale")):
            sock = mctx.input_get(node, name)
            if sock is not None:
                src, _ = follow(sock)
                if src is not None:
                    mctx.warn(f"{src.bl_idname} connected to Mapping {name} cannot be "
                              "exported; using the socket's value", src)
                coords[key] = tuple(sock.default_value)
        node, out = follow(mctx.input(node, "Vector"))
        if node is None:  # Mapping with nothing plugged in: Cycles uses (0,0,0)
            coords["coordinates"] = default
    if node is None:
        return coords
    if node.bl_idname == "ShaderNodeTexCoord":
        kind = out.name.upper()
        if kind in ("UV", "GENERATED", "OBJECT"):
            coords["coordinates"] = kind
            if kind == "OBJECT" and getattr(node, "object", None) is not None:
                mctx.warn("Object coordinates of another object are exported as this object's",
                          node)
        else:
            mctx.warn(f"texture coordinate output {out.name} is not supported; using UV", node)
            coords["coordinates"] = "UV"
    elif node.bl_idname == "ShaderNodeUVMap":
        coords["coordinates"] = "UV"
        if node.uv_map:
            mctx.warn(f"UV Map '{node.uv_map}' is exported as the active UV map", node)
    else:
        mctx.warn(f"{node.bl_idname} as texture vector is not supported; using "
                  f"{default} coordinates", node)
    return coords


# Cycles' colour for an image it cannot load (or an Image Texture without an image).
MISSING_COLOR = (1.0, 0.0, 1.0)


class Missing:
    """What :func:`image_texture` returns when Cycles would render the missing-image
    magenta: the node has no image, or its file is not found."""


def image_texture(mctx, node):
    """The node's Texture; :class:`Missing` where Cycles shows magenta; None when the image
    cannot be exported (a sequence, a movie, a generated image)."""
    tex = Texture(kind="IMAGE", node=node.name)
    tex.__dict__.update(texture_coordinates(mctx, mctx.input(node, "Vector"), "UV"))
    tex.interpolation = node.interpolation
    tex.extension = node.extension
    if node.projection != "FLAT":
        mctx.warn(f"image projection {node.projection} is exported as FLAT", node)
    if node.interpolation != "Linear":
        mctx.warn(f"image interpolation {node.interpolation} is exported as Linear", node)
    image = node.image
    if image is None:
        mctx.warn("Image Texture has no image; Cycles renders it magenta, and so does this "
                  "export", node)
        return Missing
    tex.colorspace = image.colorspace_settings.name
    tex.path = export_image(mctx, node, image)
    if tex.path is Missing:
        return Missing
    return tex if tex.path is not None else None


def checker_texture(mctx, node):
    tex = Texture(kind="CHECKER", node=node.name)
    tex.__dict__.update(texture_coordinates(mctx, mctx.input(node, "Vector"), "GENERATED"))
    for attr, name in (("color1", "Color1"), ("color2", "Color2")):
        sock = mctx.input(node, name)
        _warn_linked_checker(mctx, sock)
        setattr(tex, attr, tuple(sock.default_value)[:3])
    sock = mctx.input(node, "Scale")
    _warn_linked_checker(mctx, sock)
    tex.checker_scale = float(sock.default_value)
    return tex


def _warn_linked_checker(mctx, sock):
    src, _ = follow(sock)
    if src is not None:
        mctx.warn(f"{src.bl_idname} connected to Checker Texture {sock.name} cannot be "
                  "exported; using the socket's value", src)


# ---- image files ----

def resolve_image_path(image, blend_dir):
    """The image file on disk, as Blender resolves it, else by name next to the .blend."""
    raw = image.filepath_raw or image.filepath
    if not raw:
        return None
    path = os.path.normpath(bpy.path.abspath(raw, library=image.library))
    if os.path.isfile(path):
        return path
    name = os.path.basename(raw.replace("\\", "/"))
    for base in (blend_dir,):
        if base:
            candidate = os.path.join(base, name)
            if os.path.isfile(candidate):
                return candidate
    return None


def export_image(mctx, node, image):
    """The name to write for ``image`` (copying it when asked); None when missing."""
    ctx = mctx.ctx
    out_dir = os.path.dirname(os.path.abspath(ctx.out_path))
    if image.source not in ("FILE", "GENERATED"):
        mctx.warn(f"image '{image.name}' has source {image.source}; only single image files "
                  "are exported", node)
        return None
    if image.packed_file is not None or image.source == "GENERATED":
        # Packed (its file's bytes) or generated (packed now, on a copy): written out.
        key = ("packed", image.name)
        if key not in ctx.textures:
            data = _packed_data(image)
            name = _unique_name(ctx, packed_file_name(image), out_dir, data)
            with open(os.path.join(out_dir, name), "wb") as f:
                f.write(data)
            ctx.textures[key] = name
        return ctx.textures[key]
    src = resolve_image_path(image, ctx.blend_dir)
    if src is None:
        mctx.warn(f"texture file not found: '{image.filepath}' (also looked for "
                  f"'{os.path.basename(image.filepath.replace(chr(92), '/'))}' next to the "
                  "blend file); Cycles renders it magenta, and so does this export", node)
        return Missing
    if src in ctx.textures:
        return ctx.textures[src]
    if ctx.options.copy_textures:
        name = _unique_name(ctx, os.path.basename(src))
        dst = os.path.join(out_dir, name)
        if not (os.path.exists(dst) and os.path.samefile(src, dst)):
            shutil.copyfile(src, dst)
        written = name
    else:
        written = _portable_path(src, out_dir)
    ctx.textures[src] = written
    return written


def _portable_path(src, out_dir):
    """Relative to the output's directory when they share more than the root."""
    try:
        common = os.path.commonpath([os.path.abspath(src), os.path.abspath(out_dir)])
        if os.path.dirname(common) == common:  # only the root (or drive) in common
            return os.path.abspath(src)
        return os.path.relpath(src, out_dir)
    except ValueError:  # another drive on Windows
        return os.path.abspath(src)


# File extensions of Blender's image formats, for a packed image whose name has none.
_FORMAT_EXTENSIONS = {"PNG": ".png", "JPEG": ".jpg", "OPEN_EXR": ".exr", "OPEN_EXR_MULTILAYER": ".exr",
                      "HDR": ".hdr", "TARGA": ".tga", "TARGA_RAW": ".tga", "BMP": ".bmp", "TIFF": ".tif",
                      "WEBP": ".webp", "JPEG2000": ".jp2", "CINEON": ".cin", "DPX": ".dpx"}


def _packed_data(image):
    """The bytes of a packed image's file; a generated image's pixels as Blender saves
    them (a PNG, or an EXR for a float image), saved from a copy so that the scene is left
    as it is."""
    if image.packed_file is not None:
        return bytes(image.packed_file.data)
    import tempfile
    copy = image.copy()
    copy.file_format = "OPEN_EXR" if image.is_float else "PNG"
    fd, path = tempfile.mkstemp(suffix=".exr" if image.is_float else ".png")
    os.close(fd)
    try:
        copy.save(filepath=path)
        with open(path, "rb") as f:
            return f.read()
    finally:
        os.remove(path)
        bpy.data.images.remove(copy)


def packed_file_name(image):
    """A portable file name for a packed image: the base name it was packed from (else the
    image's name), every character but letters, digits, ``-``, ``_`` and ``.`` replaced
    by ``_``, with its format's extension when it has none."""
    import re
    raw = (image.filepath_raw or "").replace("\\", "/")
    name = os.path.basename(raw) or image.name
    name = re.sub(r"[^A-Za-z0-9._-]", "_", name).strip(".") or "image"
    if not os.path.splitext(name)[1]:
        name += _FORMAT_EXTENSIONS.get(image.file_format, ".png")
    return name


def _unique_name(ctx, name, out_dir=None, data=None):
    """``name``, numbered when this export wrote it already, or (with ``data``) when a
    different file of that name is in ``out_dir``."""
    used = set(ctx.textures.values())

    def taken(candidate):
        if candidate in used:
            return True
        if data is None or out_dir is None:
            return False
        path = os.path.join(out_dir, candidate)
        if not os.path.exists(path):
            return False
        with open(path, "rb") as f:
            return f.read() != data

    stem, ext = os.path.splitext(name)
    candidate, i = name, 1
    while taken(candidate):
        candidate = f"{stem}_{i}{ext}"
        i += 1
    return candidate
