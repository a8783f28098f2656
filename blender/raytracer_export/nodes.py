"""Shader-node graphs written as ``material_nodes`` blocks (docs/scene-format.md, "Shader
nodes"): one node a line, each after the nodes it reads, so the renderer compiles the block
in one pass. Reroutes and muted nodes are followed as Blender evaluates them (``follow``).

A colour input goes through this writer when every node behind it is one the renderer
evaluates and the older one-texture path would not be exact (a Math node, a blend mode other
than Mix/Multiply/Add, a linked factor, two textures mixed...). Otherwise the older path is
kept, so the files it wrote stay as they were.
"""
from .sockets import follow
from .textures import Missing, export_image

# Blender output socket identifiers as the block names them (only Mix renames: Result_Color
# -> Result); a node type's supported outputs.
_OUTPUTS = {
    "ShaderNodeTexCoord": ("UV", "Generated", "Object"),
    "ShaderNodeValue": ("Value",),
    "ShaderNodeRGB": ("Color",),
    "ShaderNodeMath": ("Value",),
    "ShaderNodeMix": ("Result",),
    "ShaderNodeMixRGB": ("Color",),
    "ShaderNodeInvert": ("Color",),
    "ShaderNodeSeparateXYZ": ("X", "Y", "Z"),
    "ShaderNodeCombineXYZ": ("Vector",),
    "ShaderNodeSeparateColor": ("Red", "Green", "Blue"),
    "ShaderNodeCombineColor": ("Color",),
    "ShaderNodeRGBToBW": ("Val",),
    "ShaderNodeClamp": ("Result",),
    "ShaderNodeTexChecker": ("Color", "Fac"),
    "ShaderNodeValToRGB": ("Color", "Alpha"),
    "ShaderNodeTexImage": ("Color",),
    "ShaderNodeMapping": ("Vector",),
    "ShaderNodeGamma": ("Color",),
    "ShaderNodeBrightContrast": ("Color",),
    "ShaderNodeHueSaturation": ("Color",),
    "ShaderNodeMapRange": ("Result",),
    "ShaderNodeVectorMath": ("Vector", "Value"),
    "ShaderNodeTexNoise": ("Fac", "Color"),
    "ShaderNodeTexWhiteNoise": ("Value", "Color"),
    "ShaderNodeTexVoronoi": ("Distance", "Color", "Position", "W", "Radius"),
    "ShaderNodeTexGradient": ("Color", "Fac"),
    "ShaderNodeTexMagic": ("Color", "Fac"),
    "ShaderNodeTexWave": ("Color", "Fac"),
    "ShaderNodeTexBrick": ("Color", "Fac"),
    "ShaderNodeTexGabor": ("Value", "Phase", "Intensity"),
}

# The procedural textures' inputs: (our name, Blender identifier), the vector aside.
_TEXTURE_INPUTS = {
    "ShaderNodeTexNoise": [("w", "W"), ("scale", "Scale"), ("detail", "Detail"),
                           ("roughness", "Roughness"), ("lacunarity", "Lacunarity"),
                           ("offset", "Offset"), ("gain", "Gain"), ("distortion", "Distortion")],
    "ShaderNodeTexWhiteNoise": [("w", "W")],
    "ShaderNodeTexVoronoi": [("w", "W"), ("scale", "Scale"), ("detail", "Detail"),
                             ("roughness", "Roughness"), ("lacunarity", "Lacunarity"),
                             ("smoothness", "Smoothness"), ("exponent", "Exponent"),
                             ("randomness", "Randomness")],
    "ShaderNodeTexGradient": [],
    "ShaderNodeTexMagic": [("scale", "Scale"), ("distortion", "Distortion")],
    "ShaderNodeTexWave": [("scale", "Scale"), ("distortion", "Distortion"), ("detail", "Detail"),
                          ("detail_scale", "Detail Scale"), ("detail_roughness", "Detail Roughness"),
                          ("phase_offset", "Phase Offset")],
    "ShaderNodeTexBrick": [("color1", "Color1"), ("color2", "Color2"), ("mortar", "Mortar"),
                           ("scale", "Scale"), ("mortar_size", "Mortar Size"),
                           ("mortar_smooth", "Mortar Smooth"), ("bias", "Bias"),
                           ("brick_width", "Brick Width"), ("row_height", "Row Height")],
    "ShaderNodeTexGabor": [("scale", "Scale"), ("frequency", "Frequency"), ("anisotropy", "Anisotropy"),
                           ("orientation_2d", "Orientation 2D"), ("orientation_3d", "Orientation 3D")],
}

# Their settings as the block names them (Blender's property names).
_TEXTURE_SETTINGS = {
    "ShaderNodeTexNoise": ("noise_dimensions", "noise_type", "normalize"),
    "ShaderNodeTexWhiteNoise": ("noise_dimensions",),
    "ShaderNodeTexVoronoi": ("voronoi_dimensions", "feature", "distance", "normalize"),
    "ShaderNodeTexGradient": ("gradient_type",),
    "ShaderNodeTexMagic": ("turbulence_depth",),
    "ShaderNodeTexWave": ("wave_type", "bands_direction", "rings_direction", "wave_profile"),
    "ShaderNodeTexBrick": ("offset", "offset_frequency", "squash", "squash_frequency"),
    "ShaderNodeTexGabor": ("gabor_type",),
}

# The node types the renderer evaluates (a colour input fed by them is written as a graph).
EVALUATED = frozenset(_OUTPUTS)

# The older path is exact for these blends of constants and one texture.
_SIMPLE_BLENDS = ("MIX", "MULTIPLY", "ADD")


def _fmt(v):
    return f"{float(v):.9g}"


def _setting(v):
    """A node property as a line writes it: a flag 0/1, a number, or an enum's word."""
    if isinstance(v, (bool, int)):
        return str(int(v))
    return _fmt(v) if isinstance(v, float) else v


def _output_name(node, out):
    # By identifier: Blender 5 names some outputs otherwise (a texture's Fac is "Factor").
    return "Result" if node.bl_idname == "ShaderNodeMix" else out.identifier


def _mix_sockets(node):
    """The Mix node's factor, A and B identifiers for its data type."""
    kind = {"FLOAT": "Float", "VECTOR": "Vector", "RGBA": "Color"}[node.data_type]
    return "Factor_Float", f"A_{kind}", f"B_{kind}"


def _supported_node(node):
    idname = node.bl_idname
    if idname not in _OUTPUTS:
        return False
    if idname == "ShaderNodeMix" and node.data_type == "VECTOR" and node.factor_mode != "UNIFORM":
        return False
    if idname in ("ShaderNodeSeparateColor", "ShaderNodeCombineColor") and node.mode == "HSL":
        return False
    if idname == "ShaderNodeMapRange" and node.data_type != "FLOAT":
        return False
    if idname == "ShaderNodeValToRGB":
        ramp = node.color_ramp
        return ramp.color_mode == "RGB" and ramp.interpolation in ("LINEAR", "EASE", "CONSTANT")
    return True


def _identity_mapping(node):
    """Whether a texture node's own Texture Mapping (its sidebar's) leaves the vector as is."""
    tm = getattr(node, "texture_mapping", None)
    if tm is None:
        return True
    return (tuple(tm.translation) == (0, 0, 0) and tuple(tm.rotation) == (0, 0, 0)
            and tuple(tm.scale) == (1, 1, 1) and not tm.use_min and not tm.use_max
            and (tm.mapping_x, tm.mapping_y, tm.mapping_z) == ("X", "Y", "Z"))


def _upstream(socket, seen=None):
    """Every (node, output) that feeds ``socket``, directly or not."""
    seen = set() if seen is None else seen
    node, out = follow(socket)
    if node is None:
        return []
    found = [(node, out)]
    if node.name in seen:
        return found
    seen.add(node.name)
    for sock in node.inputs:
        if sock.enabled:
            found.extend(_upstream(sock, seen))
    return found


def _old_path_exact(socket):
    """Whether the one-texture path renders this colour exactly (see the module's text)."""
    node, _ = follow(socket)
    leaf = lambda n: n is None or n.bl_idname in (  # noqa: E731
        "ShaderNodeRGB", "ShaderNodeTexImage", "ShaderNodeTexChecker")
    if leaf(node):
        return True
    if node.bl_idname not in ("ShaderNodeMix", "ShaderNodeMixRGB"):
        return False
    if node.bl_idname == "ShaderNodeMix":
        if node.data_type != "RGBA":
            return False
        fac, a, b = (node.inputs[i] for i in _ids(node, _mix_sockets(node)))
    else:
        fac, a, b = (node.inputs[i] for i in _ids(node, ("Fac", "Color1", "Color2")))
    if node.blend_type not in _SIMPLE_BLENDS or follow(fac)[0] is not None:
        return False
    (na, _), (nb, _) = follow(a), follow(b)
    textures = [n for n in (na, nb) if n is not None and n.bl_idname != "ShaderNodeRGB"]
    return leaf(na) and leaf(nb) and len(textures) <= 1


def _ids(node, identifiers):
    index = {s.identifier: i for i, s in enumerate(node.inputs)}
    return [index[i] for i in identifiers]


def wanted(socket):
    """Whether ``socket``'s colour should be written as a node graph."""
    if follow(socket)[0] is None or _old_path_exact(socket):
        return False
    return all(_supported_node(n) and _output_name(n, o) in _OUTPUTS[n.bl_idname]
               for n, o in _upstream(socket))


class GraphWriter:
    """Writes the nodes behind one socket, each once, inputs first."""

    def __init__(self, mctx):
        self.mctx = mctx
        self.lines = []
        self.index = {}  # node name -> line number
        self.tex_coord = None  # the line of a Texture Coordinate node, once there is one

    def write(self, socket):
        """The lines of the graph that gives ``socket``'s colour, ending with its Output."""
        value = self.value(socket)
        self.lines.append(f"{len(self.lines)} Output color={value}")
        return self.lines

    def value(self, socket):
        """``@n.Output`` for a linked socket (writing its node first), else its value."""
        node, out = follow(socket)
        if node is None:
            return self.constant(socket.default_value)
        n = self.node(node)
        return f"@{n}.{_output_name(node, out)}"

    @staticmethod
    def constant(v):
        try:
            items = list(v)[:3]
        except TypeError:
            return _fmt(v)
        return ",".join(_fmt(x) for x in items)

    @staticmethod
    def constant_rgba(v):
        return ",".join(_fmt(x) for x in list(v)[:4])

    def coordinates(self, output):
        """An output of the graph's Texture Coordinate node (written now if there is none
        yet), for a texture whose vector is not linked: Generated, or an image's UV."""
        if self.tex_coord is None:
            self.tex_coord = len(self.lines)
            self.lines.append(f"{self.tex_coord} TexCoord")
        return f"@{self.tex_coord}.{output}"

    def node(self, node):
        if node.name in self.index:
            return self.index[node.name]
        kind = node.bl_idname[len("ShaderNode"):]
        if node.bl_idname == "ShaderNodeTexImage":
            kind, args = self.image(node)
        else:
            args = self.args(node)  # writes the inputs first
        n = len(self.lines)
        self.index[node.name] = n
        if kind == "TexCoord":
            self.tex_coord = n if self.tex_coord is None else self.tex_coord
        self.lines.append(" ".join([str(n), kind, *args]))
        return n

    def image(self, node):
        """An Image Texture's line (its file exported as the one-texture path exports it), or
        where the image cannot be had, an RGB node of what Cycles shows instead."""
        if node.projection != "FLAT":
            self.mctx.warn(f"image projection {node.projection} is exported as FLAT", node)
        if node.image is None:
            self.mctx.warn("Image Texture has no image; Cycles renders it magenta, and so does "
                           "this export", node)
            return "RGB", ["color=1,0,1"]
        path = export_image(self.mctx, node, node.image)
        if path is Missing:
            return "RGB", ["color=1,0,1"]
        if path is None:
            return "RGB", ["color=1,1,1"]
        vector = self.mctx.input(node, "Vector")
        v = self.value(vector) if follow(vector)[0] is not None else self.coordinates("UV")
        encode = lambda s: s.replace("%", "%25").replace(" ", "%20").replace("\t", "%09")  # noqa: E731
        return "TexImage", [f"image={encode(path)}",
                            f"colorspace={encode(node.image.colorspace_settings.name)}",
                            f"extension={node.extension}", f"vector={v}"]

    def inputs(self, node, pairs):
        """``name=value`` for each (our name, Blender identifier) pair."""
        return [f"{name}={self.value(self.mctx.input(node, ident))}" for name, ident in pairs]

    def texture(self, node):
        """A procedural texture's settings and enabled inputs; an unlinked vector reads
        Generated coordinates (White Noise's, like Cycles', keeps its value)."""
        idname = node.bl_idname
        if not _identity_mapping(node):
            self.mctx.warn("the texture's own Texture Mapping is not exported (left as identity)", node)
        args = [f"{name}={_setting(getattr(node, name))}" for name in _TEXTURE_SETTINGS[idname]]
        vector = self.mctx.input(node, "Vector")
        if vector.enabled:
            if follow(vector)[0] is None and idname != "ShaderNodeTexWhiteNoise":
                args.append(f"vector={self.coordinates('Generated')}")
            else:
                args.append(f"vector={self.value(vector)}")
        pairs = [(n, i) for n, i in _TEXTURE_INPUTS[idname] if self.mctx.input(node, i).enabled]
        return args + self.inputs(node, pairs)

    def args(self, node):
        idname = node.bl_idname
        if idname in _TEXTURE_INPUTS:
            return self.texture(node)
        if idname == "ShaderNodeTexCoord":
            return []
        if idname == "ShaderNodeValue":
            return [f"value={_fmt(node.outputs[0].default_value)}"]
        if idname == "ShaderNodeRGB":
            return [f"color={self.constant(node.outputs[0].default_value)}"]
        if idname == "ShaderNodeMath":
            return [f"operation={node.operation}", f"use_clamp={int(node.use_clamp)}",
                    *self.inputs(node, (("a", "Value"), ("b", "Value_001"), ("c", "Value_002")))]
        if idname == "ShaderNodeMix":
            fac, a, b = _mix_sockets(node)
            return [f"data_type={node.data_type}", f"blend_type={node.blend_type}",
                    f"clamp_factor={int(node.clamp_factor)}", f"clamp_result={int(node.clamp_result)}",
                    *self.inputs(node, (("factor", fac), ("a", a), ("b", b)))]
        if idname == "ShaderNodeMixRGB":
            return [f"blend_type={node.blend_type}", f"use_clamp={int(node.use_clamp)}",
                    *self.inputs(node, (("fac", "Fac"), ("color1", "Color1"), ("color2", "Color2")))]
        if idname == "ShaderNodeInvert":
            return self.inputs(node, (("fac", "Fac"), ("color", "Color")))
        if idname == "ShaderNodeSeparateXYZ":
            return self.inputs(node, (("vector", "Vector"),))
        if idname == "ShaderNodeCombineXYZ":
            return self.inputs(node, (("x", "X"), ("y", "Y"), ("z", "Z")))
        if idname == "ShaderNodeSeparateColor":
            return [f"mode={node.mode}", *self.inputs(node, (("color", "Color"),))]
        if idname == "ShaderNodeCombineColor":
            return [f"mode={node.mode}",
                    *self.inputs(node, (("red", "Red"), ("green", "Green"), ("blue", "Blue")))]
        if idname == "ShaderNodeRGBToBW":
            return self.inputs(node, (("color", "Color"),))
        if idname == "ShaderNodeClamp":
            return [f"clamp_type={node.clamp_type}",
                    *self.inputs(node, (("value", "Value"), ("min", "Min"), ("max", "Max")))]
        if idname == "ShaderNodeTexChecker":
            vector = self.mctx.input(node, "Vector")
            v = self.value(vector) if follow(vector)[0] is not None else self.coordinates("Generated")
            return [f"vector={v}",
                    *self.inputs(node, (("color1", "Color1"), ("color2", "Color2"), ("scale", "Scale")))]
        if idname == "ShaderNodeVectorMath":
            return [f"operation={node.operation}",
                    *self.inputs(node, (("a", "Vector"), ("b", "Vector_001"), ("c", "Vector_002"),
                                        ("scale", "Scale")))]
        if idname == "ShaderNodeGamma":
            return self.inputs(node, (("color", "Color"), ("gamma", "Gamma")))
        if idname == "ShaderNodeBrightContrast":
            return self.inputs(node, (("color", "Color"), ("bright", "Bright"), ("contrast", "Contrast")))
        if idname == "ShaderNodeHueSaturation":
            return self.inputs(node, (("hue", "Hue"), ("saturation", "Saturation"), ("value", "Value"),
                                      ("fac", "Fac"), ("color", "Color")))
        if idname == "ShaderNodeMapRange":
            pairs = [("value", "Value"), ("from_min", "From Min"), ("from_max", "From Max"),
                     ("to_min", "To Min"), ("to_max", "To Max")]
            if node.interpolation_type == "STEPPED":
                pairs.append(("steps", "Steps"))
            return [f"interpolation_type={node.interpolation_type}", f"clamp={int(node.clamp)}",
                    *self.inputs(node, pairs)]
        if idname == "ShaderNodeMapping":
            pairs = [("vector", "Vector")]
            if node.vector_type != "NORMAL" and node.vector_type != "VECTOR":
                pairs.append(("location", "Location"))
            pairs += [("rotation", "Rotation"), ("scale", "Scale")]
            return [f"vector_type={node.vector_type}", *self.inputs(node, pairs)]
        if idname == "ShaderNodeValToRGB":
            ramp = node.color_ramp
            stops = ";".join(f"{_fmt(e.position)}:{self.constant_rgba(e.color)}" for e in ramp.elements)
            return [f"interpolation={ramp.interpolation}", f"stops={stops}",
                    *self.inputs(node, (("fac", "Fac"),))]
        raise AssertionError(f"{idname} passed wanted() but has no writer")
