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
    "ShaderNodeTexCoord": ("UV", "Generated", "Object", "Reflection", "Normal", "Camera", "Window"),
    "ShaderNodeNewGeometry": ("Position", "Normal", "True Normal", "Incoming", "Backfacing", "Tangent",
                              "Parametric", "Pointiness", "Random Per Island"),
    "ShaderNodeFresnel": ("Fac",),
    "ShaderNodeTangent": ("Tangent",),
    "ShaderNodeBump": ("Normal",),
    "ShaderNodeNormalMap": ("Normal",),
    "ShaderNodeAttribute": ("Color", "Vector", "Fac", "Alpha"),
    "ShaderNodeVertexColor": ("Color", "Alpha"),
    "ShaderNodeRGBCurve": ("Color",),
    "ShaderNodeBlackbody": ("Color",),
    "ShaderNodeWavelength": ("Color",),
    "ShaderNodeVectorCurve": ("Vector",),
    "ShaderNodeFloatCurve": ("Value",),
    "ShaderNodeLayerWeight": ("Fresnel", "Facing"),
    "ShaderNodeLightPath": ("Is Camera Ray", "Is Shadow Ray", "Is Diffuse Ray", "Is Glossy Ray",
                            "Is Singular Ray", "Is Reflection Ray", "Is Transmission Ray",
                            "Ray Length", "Ray Depth", "Diffuse Depth", "Glossy Depth",
                            "Transparent Depth", "Transmission Depth"),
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
    "ShaderNodeTexImage": ("Color", "Alpha"),
    "ShaderNodeMapping": ("Vector",),
    "ShaderNodeGamma": ("Color",),
    "ShaderNodeBrightContrast": ("Color",),
    "ShaderNodeHueSaturation": ("Color",),
    "ShaderNodeMapRange": ("Result", "Vector"),
    "ShaderNodeVectorMath": ("Vector", "Value"),
    "ShaderNodeTexNoise": ("Fac", "Color"),
    "ShaderNodeTexWhiteNoise": ("Value", "Color"),
    "ShaderNodeTexVoronoi": ("Distance", "Color", "Position", "W", "Radius"),
    "ShaderNodeTexGradient": ("Color", "Fac"),
    "ShaderNodeTexMagic": ("Color", "Fac"),
    "ShaderNodeTexWave": ("Color", "Fac"),
    "ShaderNodeTexBrick": ("Color", "Fac"),
    "ShaderNodeTexGabor": ("Value", "Phase", "Intensity"),
    "ShaderNodeObjectInfo": ("Location", "Color", "Alpha", "Object Index", "Material Index", "Random"),
    "ShaderNodeUVMap": ("UV",),
    "ShaderNodeCameraData": ("View Vector", "View Z Depth", "View Distance"),
    "ShaderNodeVectorRotate": ("Vector",),
    "ShaderNodeVectorTransform": ("Vector",),
    "ShaderNodeTexSky": ("Color",),
    # Not rendered: written as 0, with a warning, so that the rest of the graph is.
    "ShaderNodeWireframe": ("Fac",),
    # Blender 5.0's node shows only Color; Cycles' has an Alpha too, which the block keeps.
    "ShaderNodeTexEnvironment": ("Color", "Alpha"),
}

# The mesh attributes a Geometry node's Pointiness and Random Per Island read (the
# exporter computes them as Cycles does), by the node's setting that asks for them.
GEOMETRY_ATTRIBUTES = {"pointiness": ".pointiness", "random_per_island": ".random_per_island"}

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
    "ShaderNodeTexSky": [],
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
    # Every model's settings are written, whichever the model reads.
    "ShaderNodeTexSky": ("sky_type", "sun_disc", "sun_size", "sun_intensity", "sun_elevation",
                         "sun_rotation", "altitude", "air_density", "aerosol_density", "ozone_density",
                         "sun_direction", "turbidity", "ground_albedo"),
}

# The node types the renderer evaluates (a colour input fed by them is written as a graph).
EVALUATED = frozenset(_OUTPUTS)

# Shader nodes a surface graph may hold: Blender's type -> the block's type and its inputs
# (our name, Blender's identifier). Glossy is ShaderNodeBsdfAnisotropic since Blender 4.0.
_THIN_FILM = (("thin_film_thickness", "Thin Film Thickness"), ("thin_film_ior", "Thin Film IOR"))
_SHADERS = {
    "ShaderNodeBsdfDiffuse": ("BsdfDiffuse", (("color", "Color"), ("roughness", "Roughness"))),
    "ShaderNodeBsdfAnisotropic": ("BsdfGlossy", (("color", "Color"), ("roughness", "Roughness"),
                                                 ("anisotropy", "Anisotropy"), ("rotation", "Rotation"))),
    "ShaderNodeBsdfGlossy": ("BsdfGlossy", (("color", "Color"), ("roughness", "Roughness"),
                                            ("anisotropy", "Anisotropy"), ("rotation", "Rotation"))),
    "ShaderNodeBsdfGlass": ("BsdfGlass", (("color", "Color"), ("roughness", "Roughness"),
                                          ("ior", "IOR")) + _THIN_FILM),
    "ShaderNodeBsdfRefraction": ("BsdfRefraction", (("color", "Color"), ("roughness", "Roughness"),
                                                    ("ior", "IOR"))),
    "ShaderNodeBsdfTransparent": ("BsdfTransparent", (("color", "Color"),)),
    "ShaderNodeBsdfTranslucent": ("BsdfTranslucent", (("color", "Color"),)),
    "ShaderNodeEmission": ("Emission", (("color", "Color"), ("strength", "Strength"))),
    "ShaderNodeBsdfPrincipled": ("BsdfPrincipled", (
        ("base_color", "Base Color"), ("metallic", "Metallic"), ("roughness", "Roughness"),
        ("ior", "IOR"), ("alpha", "Alpha"), ("specular_ior_level", "Specular IOR Level"),
        ("transmission_weight", "Transmission Weight"), ("coat_weight", "Coat Weight"),
        ("coat_roughness", "Coat Roughness"), ("coat_ior", "Coat IOR"),
        ("emission_color", "Emission Color"), ("emission_strength", "Emission Strength"),
        ("specular_tint", "Specular Tint"), ("coat_tint", "Coat Tint"),
        ("sheen_weight", "Sheen Weight"), ("sheen_roughness", "Sheen Roughness"),
        ("sheen_tint", "Sheen Tint"), ("anisotropic", "Anisotropic"),
        ("anisotropic_rotation", "Anisotropic Rotation"), ("diffuse_roughness", "Diffuse Roughness"))
        + _THIN_FILM),
    "ShaderNodeBsdfMetallic": ("BsdfMetallic", (
        ("base_color", "Base Color"), ("edge_tint", "Edge Tint"), ("ior", "IOR"),
        ("extinction", "Extinction"), ("roughness", "Roughness"), ("anisotropy", "Anisotropy"),
        ("rotation", "Rotation")) + _THIN_FILM),
    "ShaderNodeBsdfSheen": ("BsdfSheen", (("color", "Color"), ("roughness", "Roughness"))),
    "ShaderNodeMixShader": ("MixShader", (("fac", "Fac"),)),
    "ShaderNodeAddShader": ("AddShader", ()),
    # Its hidden Weight socket is not Cycles' holdout weight: the Mix Shaders give that.
    "ShaderNodeHoldout": ("Holdout", ()),
    # The world's shader (in a material Cycles emits it as an Emission).
    "ShaderNodeBackground": ("Background", (("color", "Color"), ("strength", "Strength"))),
}

# The colour spaces the renderer converts as Cycles does (their names and the aliases
# Blender's config gives them); any other is read as sRGB, with a warning.
_IMAGE_COLORSPACES = ("sRGB", "Non-Color", "Linear Rec.709", "Raw", "Linear", "Generic Data",
                      "Non-Colour Data", "scene_linear")

# The older path is exact for these blends of constants and one texture.
_SIMPLE_BLENDS = ("MIX", "MULTIPLY", "ADD")


def warn_subsurface(mctx, node):
    """Subsurface is rendered as the diffuse of the base colour (docs/scene-format.md): a
    warning says so, as the light carried beneath the surface is missing."""
    sock = mctx.input_get(node, "Subsurface Weight")
    if sock is None:
        return
    src = follow(sock)[0]
    if src is not None or float(sock.default_value) != 0.0:
        # A linked weight names what feeds it: that is what the export drops.
        mctx.warn(f"{node.name}'s subsurface scattering is rendered as diffuse of the base "
                  "colour (no light travels beneath the surface)", src or node)


def _fmt(v):
    return f"{float(v):.9g}"


def _setting(v):
    """A node property as a line writes it: a flag 0/1, a number, an enum's word, or a
    vector's numbers with commas."""
    if isinstance(v, (bool, int)):
        return str(int(v))
    if isinstance(v, float):
        return _fmt(v)
    if isinstance(v, str):
        return v
    return ",".join(_fmt(x) for x in v)


def _output_name(node, out):
    # Blender 5 names Fac outputs "Factor" (identifier Fac); Mix's are Result_<type>.
    if node.bl_idname == "ShaderNodeMix":
        return "Result"
    return "Fac" if out.identifier == "Fac" else out.name


def _mix_sockets(node):
    """The Mix node's factor, A and B identifiers for its data type."""
    kind = {"FLOAT": "Float", "VECTOR": "Vector", "RGBA": "Color"}[node.data_type]
    return "Factor_Float", f"A_{kind}", f"B_{kind}"


def _matrix_rows(m, rows=4):
    """The first ``rows`` rows of a matrix, row by row, separated by commas."""
    return ",".join(_fmt(m[r][c]) for r in range(rows) for c in range(4))


def _supported_node(node):
    idname = node.bl_idname
    if idname in _SHADERS:
        return True
    if idname not in _OUTPUTS:
        return False
    if idname == "ShaderNodeMapRange" and node.data_type not in ("FLOAT", "FLOAT_VECTOR"):
        return False
    if idname == "ShaderNodeAttribute" and node.attribute_type != "GEOMETRY":
        return False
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


def _coordinates_exact(socket):
    """Whether the one-texture path reads a texture's Vector exactly: unlinked, a Texture
    Coordinate's UV, Generated or own Object, the render UV map, or a POINT Mapping of
    one of those with constant location, rotation and scale."""
    node, out = follow(socket)
    if node is None:
        return True
    idname = node.bl_idname
    if idname == "ShaderNodeTexCoord":
        return (out.name in ("UV", "Generated", "Object") and node.object is None
                and not node.from_instancer)
    if idname == "ShaderNodeUVMap":
        return not node.uv_map and not node.from_instancer
    if idname == "ShaderNodeMapping" and node.vector_type == "POINT":
        fixed = all(follow(sock)[0] is None for sock in node.inputs
                    if sock.enabled and sock.identifier != "Vector")
        return fixed and _coordinates_exact(next(s for s in node.inputs if s.identifier == "Vector"))
    return False


def _image_old_path_exact(node, out=None):
    """Whether the one-texture keys say this Image Texture (its Color) exactly: a flat,
    linearly filtered image whose alpha is straight, without a mapping of its own."""
    return ((out is None or out.identifier == "Color") and node.projection == "FLAT"
            and node.interpolation == "Linear" and _identity_mapping(node)
            and (node.image is None or node.image.alpha_mode == "STRAIGHT"))


def _old_path_exact(socket):
    """Whether the one-texture path renders this colour exactly (see the module's text)."""
    node, out = follow(socket)

    def vector_exact(n):
        return _coordinates_exact(next(s for s in n.inputs if s.identifier == "Vector"))

    def leaf(n, o=None):
        if n is not None and n.bl_idname == "ShaderNodeTexImage":
            return _image_old_path_exact(n, o) and vector_exact(n)
        if n is not None and n.bl_idname == "ShaderNodeTexChecker":
            return vector_exact(n)
        return n is None or n.bl_idname == "ShaderNodeRGB"
    if leaf(node, out):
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
    (na, oa), (nb, ob) = follow(a), follow(b)
    textures = [n for n in (na, nb) if n is not None and n.bl_idname != "ShaderNodeRGB"]
    return leaf(na, oa) and leaf(nb, ob) and len(textures) <= 1


def _ids(node, identifiers):
    index = {s.identifier: i for i, s in enumerate(node.inputs)}
    return [index[i] for i in identifiers]


def wanted(socket):
    """Whether ``socket``'s colour should be written as a node graph."""
    if follow(socket)[0] is None or _old_path_exact(socket):
        return False
    return all(_supported_node(n) and _output_name(n, o) in _OUTPUTS[n.bl_idname]
               for n, o in _upstream(socket))


# The curve nodes: the block's type, their value input, and how many curves they bake.
_CURVES = {
    "ShaderNodeRGBCurve": ("RGBCurve", ("color", "Color"), 4),
    "ShaderNodeVectorCurve": ("VectorCurve", ("vector", "Vector"), 3),
    "ShaderNodeFloatCurve": ("FloatCurve", ("value", "Value"), 1),
}


def _fac_id(node):
    return "Fac" if any(s.identifier == "Fac" for s in node.inputs) else "Factor"


def surface_supported(socket, displacement=None):
    """Whether every node behind a Material Output's Surface (and its Displacement, when
    given) is one a surface graph holds."""
    def ok(node, out):
        if node.bl_idname in _SHADERS:
            return True
        return _supported_node(node) and _output_name(node, out) in _OUTPUTS[node.bl_idname]
    behind = _upstream(socket)
    if displacement is not None:
        node, _ = follow(displacement)
        if node is not None:
            if node.bl_idname != "ShaderNodeDisplacement":
                return False
            behind += [x for sock in node.inputs if sock.enabled for x in _upstream(sock)]
    return follow(socket)[0] is not None and all(ok(n, o) for n, o in behind)


def _encode(text):
    return text.replace("%", "%25").replace(" ", "%20").replace("\t", "%09")


def _decode(text):
    return text.replace("%20", " ").replace("%09", "\t").replace("%25", "%")


def attribute_names(lines):
    """The mesh attributes the ``material_nodes`` lines read, by name ("": the mesh's
    default colour attribute, a Color Attribute node with no layer named)."""
    names = []
    for line in lines or ():
        parts = line.split(" ")
        if len(parts) > 1 and parts[1] in ("Attribute", "VertexColor", "UVMap", "NewGeometry"):
            for p in parts[2:]:
                key, _, value = p.partition("=")
                if key in ("name", "layer_name", "uv_map"):
                    name = _decode(value)
                elif key in GEOMETRY_ATTRIBUTES and value == "1":
                    name = GEOMETRY_ATTRIBUTES[key]
                else:
                    continue
                if name not in names:
                    names.append(name)
    return names


class GraphWriter:
    """Writes the nodes behind one socket, each once, inputs first."""

    def __init__(self, mctx):
        self.mctx = mctx
        self.lines = []
        self.index = {}  # node name -> line number
        self.tex_coord = None  # the line of a Texture Coordinate node, once there is one
        # Outputs of nodes written as a constant instead (an image that cannot be had is an
        # RGB line): node name -> {output: value}.
        self.constant_outputs = {}

    def write(self, socket):
        """The lines of the graph that gives ``socket``'s colour, ending with its Output."""
        value = self.value(socket)
        self.lines.append(f"{len(self.lines)} Output color={value}")
        return self.lines

    def write_surface(self, socket, displacement=None, method="BUMP"):
        """The lines of the graph behind a Material Output's Surface, ending with its Output.
        A Displacement node on the output becomes the normal of the shaders without one,
        as Cycles' "Bump Only" makes it."""
        value = self.shader_value(socket)
        normal = self.displacement_bump(displacement, method) if displacement is not None else None
        extra = f" normal={normal}" if normal is not None else ""
        self.lines.append(f"{len(self.lines)} Output surface={value}{extra}")
        return self.lines

    def displacement_bump(self, socket, method):
        """``@n.Normal`` of the Bump a Displacement node makes (its height `(height −
        midlevel)·scale` along the normal, distance 1), or None without one."""
        node, _ = follow(socket)
        if node is None:
            return None
        if method not in ("BUMP", "BOTH"):
            self.mctx.warn(f"displacement method {method} is rendered as Bump Only", node)
        if node.space != "OBJECT" and node.space != "WORLD":
            self.mctx.warn(f"displacement space {node.space} is rendered as WORLD", node)
        height = self.value(self.mctx.input(node, "Height"))
        midlevel = self.value(self.mctx.input(node, "Midlevel"))
        scale = self.value(self.mctx.input(node, "Scale"))
        normal = self.mctx.input(node, "Normal")
        n = len(self.lines)
        self.lines.append(f"{n} Math operation=SUBTRACT a={height} b={midlevel}")
        self.lines.append(f"{n + 1} Math operation=MULTIPLY a=@{n}.Value b={scale}")
        bump = f"{n + 2} Bump height=@{n + 1}.Value distance=1 strength=1"
        if follow(normal)[0] is not None:
            bump += f" normal={self.value(normal)}"
        self.lines.append(bump)
        return f"@{n + 2}.Normal"

    def shader_value(self, socket):
        """``@n.Output`` of the shader behind a shader socket. A value linked there becomes
        an Emission, as Cycles converts it: a float gives the strength, a colour or vector
        the colour."""
        node, out = follow(socket)
        if node.bl_idname in _SHADERS:
            return self.value(socket)
        source = self.value(socket)
        given = "strength" if out.type == "VALUE" else "color"
        n = len(self.lines)
        self.lines.append(f"{n} Emission {given}={source}")
        return f"@{n}.Emission"

    def value(self, socket):
        """``@n.Output`` for a linked socket (writing its node first), else its value."""
        node, out = follow(socket)
        if node is None:
            return self.constant(socket.default_value)
        if node.bl_idname == "ShaderNodeWireframe":
            self.mctx.warn("Wireframe is not rendered; its Fac reads 0", node)
            return "0"
        n = self.node(node)
        name = _output_name(node, out)
        constant = self.constant_outputs.get(node.name, {}).get(name)
        if constant is not None:
            return constant
        return f"@{n}.{_encode(name)}"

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
        if node.bl_idname in _SHADERS:
            kind, args = self.shader(node)
        elif node.bl_idname == "ShaderNodeNewGeometry":
            kind, args = "NewGeometry", self.geometry(node)
        elif node.bl_idname == "ShaderNodeMapRange" and node.data_type == "FLOAT_VECTOR":
            kind, args = "MapRangeVector", self.map_range_vector(node)
        elif node.bl_idname == "ShaderNodeTexImage":
            kind, args = self.image(node)
        elif node.bl_idname == "ShaderNodeTexEnvironment":
            kind, args = self.environment(node)
        else:
            args = self.args(node)  # writes the inputs first
        n = len(self.lines)
        self.index[node.name] = n
        if kind == "TexCoord":
            self.tex_coord = n if self.tex_coord is None else self.tex_coord
        self.lines.append(" ".join([str(n), kind, *args]))
        return n

    def geometry(self, node):
        """A Geometry node: the attributes its linked Pointiness and Random Per Island read."""
        return [f"{key}=1" for key, output in (("pointiness", "Pointiness"),
                                               ("random_per_island", "Random Per Island"))
                if any(o.name == output and getattr(o, "is_linked", True) for o in node.outputs)]

    def tex_coord_args(self, node):
        """A Texture Coordinate node: its Object output in the space of its object, when it
        names one (that object's world-to-object matrix, as Cycles takes it)."""
        if node.from_instancer:
            self.mctx.warn("Texture Coordinate From Instancer is not exported; the instance's "
                           "own coordinates are used", node)
        if node.object is None:
            return []
        return [f"object_matrix={_matrix_rows(node.object.matrix_world.inverted_safe(), 3)}"]

    def map_range_vector(self, node):
        """A vector Map Range (its steps only when stepped)."""
        pairs = [("vector", "Vector"), ("from_min", "From_Min_FLOAT3"), ("from_max", "From_Max_FLOAT3"),
                 ("to_min", "To_Min_FLOAT3"), ("to_max", "To_Max_FLOAT3")]
        if node.interpolation_type == "STEPPED":
            pairs.append(("steps", "Steps_FLOAT3"))
        return [f"interpolation_type={node.interpolation_type}", f"clamp={int(node.clamp)}",
                *self.inputs(node, pairs)]

    def image_file(self, node, label):
        """``(path, None)``: the name to write for an image node's file (exported as the
        one-texture path exports it), with warnings for what the line cannot say; or
        ``(None, colour)`` of what Cycles shows where the image cannot be had."""
        if node.image is None:
            self.mctx.warn(f"{label} has no image; Cycles renders it magenta, and so does "
                           "this export", node)
            return None, "1,0,1"
        path = export_image(self.mctx, node, node.image)
        if path is Missing:
            return None, "1,0,1"
        if path is None:
            return None, "1,1,1"
        if not _identity_mapping(node):
            self.mctx.warn("the texture's own Texture Mapping is not exported (left as identity)", node)
        name = node.image.colorspace_settings.name
        if name not in _IMAGE_COLORSPACES:
            self.mctx.warn(f"image colour space {name} is read as sRGB "
                           "(only sRGB, Linear Rec.709 and Non-Color are converted)", node)
        return path, None

    def image(self, node):
        """An Image Texture's line, or where the image cannot be had, an RGB node of what
        Cycles shows instead (its Alpha then 1, written where it is read)."""
        path, fallback = self.image_file(node, "Image Texture")
        if path is None:
            return self.image_fallback(node, fallback)
        image = node.image
        vector = self.mctx.input(node, "Vector")
        v = self.value(vector) if follow(vector)[0] is not None else self.coordinates("UV")
        args = [f"image={_encode(path)}", f"colorspace={_encode(image.colorspace_settings.name)}",
                f"extension={node.extension}", f"interpolation={node.interpolation}",
                f"projection={node.projection}", f"alpha_mode={image.alpha_mode}"]
        if node.projection == "BOX":
            args.append(f"projection_blend={_fmt(node.projection_blend)}")
        return "TexImage", args + [f"vector={v}"]

    def environment(self, node):
        """An Environment Texture's line, as an Image Texture's (without an extension:
        Cycles always wraps it); an unlinked vector is left out, the renderer then reading
        the point's position as Cycles does."""
        path, fallback = self.image_file(node, "Environment Texture")
        if path is None:
            return self.image_fallback(node, fallback)
        image = node.image
        args = [f"image={_encode(path)}", f"colorspace={_encode(image.colorspace_settings.name)}",
                f"interpolation={node.interpolation}", f"projection={node.projection}",
                f"alpha_mode={image.alpha_mode}"]
        vector = self.mctx.input(node, "Vector")
        if follow(vector)[0] is not None:
            args.append(f"vector={self.value(vector)}")
        return "TexEnvironment", args

    def image_fallback(self, node, color):
        """An RGB line of ``color`` for an image that cannot be had; its Alpha reads 1."""
        self.constant_outputs[node.name] = {"Alpha": "1"}
        return "RGB", [f"color={color}"] + self.unused_vector(node)

    def shader(self, node):
        """A shader node's type and arguments; its linked shader inputs are written first."""
        kind, pairs = _SHADERS[node.bl_idname]
        args = self.inputs(node, pairs)
        if node.bl_idname == "ShaderNodeBsdfMetallic":
            args.insert(0, f"fresnel_type={node.fresnel_type}")
        distribution = getattr(node, "distribution", None)
        if distribution == "ASHIKHMIN_SHIRLEY":
            self.mctx.warn(f"{node.name}'s distribution {distribution} is rendered as "
                           "multiscatter GGX", node)
            distribution = "MULTI_GGX"
        if distribution is not None:
            args.insert(0, f"distribution={distribution}")
        if node.bl_idname == "ShaderNodeBsdfPrincipled":
            warn_subsurface(self.mctx, node)
        if node.bl_idname in ("ShaderNodeMixShader", "ShaderNodeAddShader"):
            for name, ident in (("shader1", "Shader"), ("shader2", "Shader_001")):
                sock = self.mctx.input(node, ident)
                if follow(sock)[0] is not None:
                    args.append(f"{name}={self.shader_value(sock)}")
        # Vectors read only when linked (unlinked: the surface's normal, Cycles' default
        # tangent).
        for name, ident in (("normal", "Normal"), ("tangent", "Tangent"), ("coat_normal", "Coat Normal")):
            sock = self.mctx.input_get(node, ident)
            if sock is not None and follow(sock)[0] is not None:
                args.append(f"{name}={self.value(sock)}")
        return kind, args

    def curve(self, node, curves):
        """A curve node's settings: its curves baked as Cycles bakes them (RAMP_TABLE_SIZE
        entries over the x range of its curves' end points, each evaluated by Blender)."""
        mapping = node.mapping
        mapping.initialize()
        used = list(mapping.curves)[:curves]
        lo = min(c.points[0].location[0] for c in used)
        hi = max(c.points[len(c.points) - 1].location[0] for c in used)
        size = 256
        rows = []
        for i in range(size):
            t = lo + i / (size - 1) * (hi - lo)
            if curves == 4:  # RGB: each channel's curve after the combined one
                c = mapping.evaluate(used[3], t)
                row = [mapping.evaluate(used[k], c) for k in range(3)]
            else:
                row = [mapping.evaluate(curve, t) for curve in used]
            rows.append(",".join(_fmt(v) for v in row))
        return [f"range={_fmt(lo)},{_fmt(hi)}", f"extrapolate={int(mapping.extend == 'EXTRAPOLATED')}",
                f"table={';'.join(rows)}"]

    def normal(self, node):
        """``normal=...`` when the node's Normal is linked (unlinked, it is the surface's)."""
        sock = self.mctx.input(node, "Normal")
        return [f"normal={self.value(sock)}"] if follow(sock)[0] is not None else []

    def normal_map(self, node):
        """A Normal Map: its space, strength and colour. Tangent space reads the tangents of
        the UV map the mesh is written with (its active one), whatever ``uv_map`` names."""
        return [f"space={node.space}",
                *self.inputs(node, (("strength", "Strength"), ("color", "Color")))]

    def tangent(self, node):
        """A Tangent node: radial around an axis, or the UV map's tangent, which is the UV
        map the mesh is written with (its render one), whatever ``uv_map`` names."""
        return [f"direction_type={node.direction_type}", f"axis={node.axis}"]

    def unused_vector(self, node):
        """Warns about each node behind an image's Vector when the image itself is not there
        (its colour does not depend on them); no arguments."""
        for src, _ in _upstream(self.mctx.input(node, "Vector")):
            self.mctx.warn(f"{src.bl_idname} feeds {node.name}, whose image is not exported; "
                           "it is dropped", src)
        return []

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
        if not vector.enabled and idname == "ShaderNodeTexSky":
            # Blender 5.0 hides the Sky's Vector while its Sun disc is on; Cycles then reads
            # its default, Generated (a world's: the ray direction), whatever is linked.
            args.append(f"vector={self.coordinates('Generated')}")
        elif vector.enabled:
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
            return self.tex_coord_args(node)
        if idname in ("ShaderNodeLightPath", "ShaderNodeObjectInfo", "ShaderNodeCameraData"):
            return []
        if idname == "ShaderNodeUVMap":
            if node.from_instancer:
                self.mctx.warn("UV Map From Instancer is not exported; the instance's own UV "
                               "map is used", node)
            return [f"uv_map={_encode(node.uv_map)}"] if node.uv_map else []
        if idname == "ShaderNodeVectorRotate":
            return [f"rotation_type={node.rotation_type}", f"invert={int(node.invert)}",
                    *self.inputs(node, (("vector", "Vector"), ("center", "Center"), ("axis", "Axis"),
                                        ("angle", "Angle"), ("rotation", "Rotation")))]
        if idname == "ShaderNodeVectorTransform":
            return [f"vector_type={node.vector_type}", f"convert_from={node.convert_from}",
                    f"convert_to={node.convert_to}", *self.inputs(node, (("vector", "Vector"),))]
        if idname == "ShaderNodeBlackbody":
            return self.inputs(node, (("temperature", "Temperature"),))
        if idname == "ShaderNodeWavelength":
            return self.inputs(node, (("wavelength", "Wavelength"),))
        if idname in _CURVES:
            kind, value, curves = _CURVES[idname]
            return self.curve(node, curves) + self.inputs(node, (("fac", _fac_id(node)), value))
        if idname == "ShaderNodeBump":
            pairs = (("strength", "Strength"), ("distance", "Distance"), ("height", "Height"))
            return [f"invert={int(node.invert)}", *self.inputs(node, pairs)] + self.normal(node)
        if idname == "ShaderNodeNormalMap":
            return self.normal_map(node)
        if idname == "ShaderNodeTangent":
            return self.tangent(node)
        if idname == "ShaderNodeAttribute":
            # An empty name reads nothing (black in Cycles): a name no mesh writes.
            return [f"name={_encode(node.attribute_name) or '%00'}"]
        if idname == "ShaderNodeVertexColor":
            return [f"layer_name={_encode(node.layer_name)}"]
        if idname == "ShaderNodeFresnel":
            return self.inputs(node, (("ior", "IOR"),)) + self.normal(node)
        if idname == "ShaderNodeLayerWeight":
            return self.inputs(node, (("blend", "Blend"),)) + self.normal(node)
        if idname == "ShaderNodeValue":
            return [f"value={_fmt(node.outputs[0].default_value)}"]
        if idname == "ShaderNodeRGB":
            return [f"color={self.constant(node.outputs[0].default_value)}"]
        if idname == "ShaderNodeMath":
            return [f"operation={node.operation}", f"use_clamp={int(node.use_clamp)}",
                    *self.inputs(node, (("a", "Value"), ("b", "Value_001"), ("c", "Value_002")))]
        if idname == "ShaderNodeMix":
            fac, a, b = _mix_sockets(node)
            if node.data_type == "VECTOR" and node.factor_mode == "NON_UNIFORM":
                fac = ("factor_vector", "Factor_Vector")
                extra = ["factor_mode=NON_UNIFORM"]
            else:
                fac, extra = ("factor", fac), []
            return [f"data_type={node.data_type}", f"blend_type={node.blend_type}",
                    f"clamp_factor={int(node.clamp_factor)}", f"clamp_result={int(node.clamp_result)}",
                    *extra, *self.inputs(node, (fac, ("a", a), ("b", b)))]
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
            fac = self.inputs(node, (("fac", "Fac"),))
            if ramp.color_mode == "RGB" and ramp.interpolation in ("LINEAR", "EASE", "CONSTANT"):
                stops = ";".join(f"{_fmt(e.position)}:{self.constant_rgba(e.color)}" for e in ramp.elements)
                return [f"interpolation={ramp.interpolation}", f"stops={stops}", *fac]
            # Other interpolations and the HSV/HSL modes: baked as Cycles bakes it, by
            # Blender's own evaluation at RAMP_TABLE_SIZE points.
            size = 256
            table = ";".join(self.constant_rgba(ramp.evaluate(i / (size - 1))) for i in range(size))
            interpolation = "LINEAR" if ramp.interpolation != "CONSTANT" else "CONSTANT"
            return [f"interpolation={interpolation}", f"table={table}", *fac]
        raise AssertionError(f"{idname} passed wanted() but has no writer")
