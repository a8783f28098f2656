"""Shader nodes against Cycles, node by node: a grid of planes seen from above, each plane's
Emission colour made by a node graph (one Math operation, Mix blend mode or ColorRamp per
plane), in a black world. Cycles and the renderer each write a linear EXR of the same export; the values
must agree per pixel.

The pixel filter is 0.01 px wide in both, so a pixel is the colour at its centre, and the
insides of the planes are compared pixel by pixel.
"""
import math
import sys

import bpy
import numpy as np
import pytest

from conftest import ROOT, run
from test_path_vs_cycles import exr_pixels, new_scene

SIZE = 40  # pixels per plane
SPP = 16
TOLERANCE = 1e-3

MATH_OPS = [
    "ADD", "SUBTRACT", "MULTIPLY", "DIVIDE", "MULTIPLY_ADD", "POWER", "LOGARITHM", "SQRT",
    "INVERSE_SQRT", "ABSOLUTE", "EXPONENT", "MINIMUM", "MAXIMUM", "LESS_THAN", "GREATER_THAN",
    "SIGN", "COMPARE", "SMOOTH_MIN", "SMOOTH_MAX", "ROUND", "FLOOR", "CEIL", "TRUNC", "FRACT",
    "MODULO", "FLOORED_MODULO", "WRAP", "SNAP", "PINGPONG", "SINE", "COSINE", "TANGENT",
    "ARCSINE", "ARCCOSINE", "ARCTANGENT", "ARCTAN2", "SINH", "COSH", "TANH", "RADIANS", "DEGREES",
]
VECTOR_OPS = [
    "ADD", "SUBTRACT", "MULTIPLY", "DIVIDE", "MULTIPLY_ADD", "CROSS_PRODUCT", "PROJECT", "REFLECT",
    "REFRACT", "FACEFORWARD", "DOT_PRODUCT", "DISTANCE", "LENGTH", "SCALE", "NORMALIZE", "SNAP",
    "FLOOR", "CEIL", "MODULO", "WRAP", "FRACTION", "ABSOLUTE", "MINIMUM", "MAXIMUM", "SINE",
    "COSINE", "TANGENT",
]
BLENDS = [
    "MIX", "DARKEN", "MULTIPLY", "BURN", "LIGHTEN", "SCREEN", "DODGE", "ADD", "OVERLAY",
    "SOFT_LIGHT", "LINEAR_LIGHT", "DIFFERENCE", "EXCLUSION", "SUBTRACT", "DIVIDE", "HUE",
    "SATURATION", "COLOR", "VALUE",
]


def grid_scene(count, ortho=False):
    """A black world, a camera looking straight down at a grid of `count` unit planes
    (through an orthographic camera when `ortho`)."""
    sc = new_scene()  # Cycles on the CPU, no denoising or adaptive sampling, black world
    sc.cycles.samples = SPP
    sc.cycles.filter_width = 0.01
    cols = math.ceil(math.sqrt(count))
    rows = math.ceil(count / cols)
    sc.render.resolution_x, sc.render.resolution_y = cols * SIZE, rows * SIZE
    sc.view_settings.view_transform = "Standard"
    obj = sc.camera
    cam = obj.data
    cam.sensor_fit = "HORIZONTAL"
    cam.sensor_width = 36.0
    distance = 20.0
    cam.lens = 36.0 * distance / cols  # the grid's width fills the frame
    if ortho:
        cam.type = "ORTHO"
        cam.ortho_scale = cols
    obj.location = (cols / 2, -rows / 2, distance)
    obj.rotation_euler = (0.0, 0.0, 0.0)
    cells = []
    for k in range(count):
        x, y = k % cols, k // cols
        # Planes of 0.8 in cells of 1: the gaps are black.
        bpy.ops.mesh.primitive_plane_add(size=0.8, location=(x + 0.5, -(y + 0.5), 0))
        cells.append(bpy.context.object)
    return sc, cells


def emission_material(name, build):
    """A material whose Emission colour is what `build(nodes, links, coords)` returns."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    em = nt.nodes.new("ShaderNodeEmission")
    coords = nt.nodes.new("ShaderNodeTexCoord")
    color = build(nt.nodes, nt.links, coords)
    nt.links.new(color, em.inputs["Color"])
    nt.links.new(em.outputs[0], out.inputs["Surface"])
    return mat


def separate(nodes, links, socket):
    sep = nodes.new("ShaderNodeSeparateXYZ")
    links.new(socket, sep.inputs[0])
    return sep


def math_node(nodes, links, op, a, b=None, c=None):
    m = nodes.new("ShaderNodeMath")
    m.operation = op
    for i, v in enumerate((a, b, c)):
        if v is None:
            continue
        if isinstance(v, (int, float)):
            m.inputs[i].default_value = v
        else:
            links.new(v, m.inputs[i])
    return m.outputs[0]


def math_graph(op):
    def build(nodes, links, coords):
        g = separate(nodes, links, coords.outputs["Generated"])
        # a over [-2.5, 2.5] and b over [-1.5, 2.5]: every operation's interesting range
        a = math_node(nodes, links, "MULTIPLY_ADD", g.outputs["X"], 5.0, -2.5)
        b = math_node(nodes, links, "MULTIPLY_ADD", g.outputs["Y"], 4.0, -1.5)
        r = math_node(nodes, links, op, a, b, 0.3)
        # squashed into (0, 1), the same way by both: atan(r)/pi + 0.5
        squash = math_node(nodes, links, "MULTIPLY_ADD", math_node(nodes, links, "ARCTANGENT", r), 1 / math.pi, 0.5)
        comb = nodes.new("ShaderNodeCombineColor")
        links.new(squash, comb.inputs["Red"])
        links.new(g.outputs["X"], comb.inputs["Green"])
        links.new(g.outputs["Y"], comb.inputs["Blue"])
        return comb.outputs[0]
    return build


def sep_x(nodes, links, vector):
    return separate(nodes, links, vector).outputs["X"]


def vector_graph(op):
    """Vector Math of a = Generated mapped to [-2, 2] and fixed b, c; both outputs squashed
    into (0, 1) by atan as for Math (the Value output in the blue channel)."""
    def build(nodes, links, coords):
        a = nodes.new("ShaderNodeVectorMath")
        a.operation = "MULTIPLY_ADD"
        links.new(coords.outputs["Generated"], a.inputs[0])
        a.inputs[1].default_value = (4.0, 3.0, 2.0)
        a.inputs[2].default_value = (-2.0, -1.5, -0.5)
        vm = nodes.new("ShaderNodeVectorMath")
        vm.operation = op
        links.new(a.outputs["Vector"], vm.inputs[0])
        vm.inputs[1].default_value = (0.7, -1.3, 0.4)
        vm.inputs[2].default_value = (0.3, 0.5, -0.9)
        vm.inputs[3].default_value = 0.8
        squash = lambda s: math_node(nodes, links, "MULTIPLY_ADD",  # noqa: E731
                                     math_node(nodes, links, "ARCTANGENT", s), 1 / math.pi, 0.5)
        comb = nodes.new("ShaderNodeCombineColor")
        if op in ("DOT_PRODUCT", "DISTANCE", "LENGTH"):  # these hide the Vector output
            links.new(squash(vm.outputs[1]), comb.inputs["Red"])
            links.new(sep_x(nodes, links, a.outputs[0]), comb.inputs["Green"])
        else:  # and the others the Value output
            sep = separate(nodes, links, vm.outputs[0])
            links.new(squash(math_node(nodes, links, "ADD", sep.outputs["X"], sep.outputs["Z"])),
                      comb.inputs["Red"])
            links.new(squash(sep.outputs["Y"]), comb.inputs["Green"])
        return comb.outputs[0]
    return build


def blend_graph(blend):
    def build(nodes, links, coords):
        g = separate(nodes, links, coords.outputs["Generated"])
        a = nodes.new("ShaderNodeCombineColor")
        links.new(g.outputs["X"], a.inputs["Red"])
        links.new(g.outputs["Y"], a.inputs["Green"])
        a.inputs["Blue"].default_value = 0.3
        checker = nodes.new("ShaderNodeTexChecker")
        checker.inputs["Scale"].default_value = 2.0
        checker.inputs["Color1"].default_value = (0.9, 0.2, 0.6, 1)
        checker.inputs["Color2"].default_value = (0.1, 0.7, 0.4, 1)
        mix = nodes.new("ShaderNodeMix")
        mix.data_type = "RGBA"
        mix.blend_type = blend
        mix.inputs["Factor"].default_value = 0.7
        links.new(a.outputs[0], mix.inputs[6])  # A (colour)
        links.new(checker.outputs["Color"], mix.inputs[7])  # B (colour)
        return mix.outputs[2]  # Result (colour)
    return build


RAMPS = [(interp, k) for interp in ("LINEAR", "EASE", "CONSTANT", "B_SPLINE", "CARDINAL")
         for k in range(3)] + [(f"LINEAR {mode} {hue}", k) for mode, hue in
                               (("HSV", "NEAR"), ("HSV", "FAR"), ("HSL", "CW"), ("HSL", "CCW"))
                               for k in (0, 1)]


def ramp_graph(interpolation, k):
    """A ColorRamp of Generated x: two, three or four stops, with alpha, one out of order."""
    stops = [
        [(0.2, (1, 0, 0, 1)), (0.8, (0, 0, 1, 0.5))],
        [(0.0, (0.1, 0.9, 0.2, 1)), (0.6, (0.9, 0.1, 0.7, 0.2)), (0.35, (1, 1, 0, 0.8))],
        [(0.1, (0, 0, 0, 0)), (0.4, (0.5, 0.2, 0.9, 1)), (0.4001, (0.2, 0.8, 0.3, 1)), (0.9, (1, 1, 1, 1))],
    ][k]

    def build(nodes, links, coords):
        g = separate(nodes, links, coords.outputs["Generated"])
        ramp = nodes.new("ShaderNodeValToRGB")
        interp, *mode = interpolation.split()
        ramp.color_ramp.interpolation = interp
        if mode:  # a colour mode: Blender bakes the table, the file carries it
            ramp.color_ramp.color_mode, ramp.color_ramp.hue_interpolation = mode
        elements = ramp.color_ramp.elements
        while len(elements) < len(stops):
            elements.new(0.5)
        for e, (pos, color) in zip(elements, stops):
            e.position, e.color = pos, color
        links.new(g.outputs["X"], ramp.inputs["Fac"])
        # the colour, with its alpha as a last mix towards white to show it
        mix = nodes.new("ShaderNodeMix")
        mix.data_type = "RGBA"
        links.new(ramp.outputs["Alpha"], mix.inputs[0])
        mix.inputs[6].default_value = (1, 1, 1, 1)
        links.new(ramp.outputs["Color"], mix.inputs[7])
        return mix.outputs[2]
    return build


IMAGE_CASES = [("OVERLAY", None), ("LIGHTEN", None), ("SOFT_LIGHT", None), ("DIFFERENCE", None),
               ("MIX", "POINT"), ("MIX", "TEXTURE"), ("MIX", "VECTOR"), ("MIX", "NORMAL")]


def gradient_png(path, non_color):
    """A smooth 64x64 image (8-bit): red across, green up, blue in waves."""
    from PIL import Image

    y, x = np.mgrid[0:64, 0:64] / 63.0
    rgb = np.stack([x, y, 0.5 + 0.5 * np.sin(6 * x + 3 * y)], axis=-1)
    Image.fromarray((rgb * 255 + 0.5).astype(np.uint8)).save(path)
    img = bpy.data.images.load(str(path))
    if non_color:
        img.colorspace_settings.name = "Non-Color"
    return img


def image_graph(image, blend, mapping):
    """An Image Texture blended over a colour of Generated coordinates, or looked up
    through a Mapping node of each type (moved, turned and scaled)."""
    def build(nodes, links, coords):
        tex = nodes.new("ShaderNodeTexImage")
        tex.image = image
        tex.extension = "REPEAT"
        if mapping is not None:
            m = nodes.new("ShaderNodeMapping")
            m.inputs["Location"].default_value = (0.2, -0.1, 0.0)
            m.inputs["Rotation"].default_value = (0.0, 0.0, 0.6)
            m.inputs["Scale"].default_value = (1.5, 0.8, 1.0)
            m.vector_type = mapping  # after: VECTOR and NORMAL hide the Location socket
            links.new(coords.outputs["UV"], m.inputs["Vector"])
            links.new(m.outputs["Vector"], tex.inputs["Vector"])
        g = separate(nodes, links, coords.outputs["Generated"])
        a = nodes.new("ShaderNodeCombineColor")
        links.new(g.outputs["Y"], a.inputs["Red"])
        links.new(g.outputs["X"], a.inputs["Blue"])
        a.inputs["Green"].default_value = 0.4
        mix = nodes.new("ShaderNodeMix")
        mix.data_type = "RGBA"
        mix.blend_type = blend
        mix.inputs[0].default_value = 0.8 if mapping is None else 1.0
        links.new(a.outputs[0], mix.inputs[6])
        links.new(tex.outputs["Color"], mix.inputs[7])
        return mix.outputs[2]
    return build


COLOR_CASES = ["GAMMA 0.4", "GAMMA 2.2", "GAMMA 0", "BRIGHT_CONTRAST", "HSV", "HSV half",
               "MAP LINEAR", "MAP STEPPED", "MAP SMOOTHSTEP", "MAP SMOOTHERSTEP", "MAP reversed clamp"]


def color_graph(case):
    """Gamma, Brightness/Contrast, Hue/Saturation/Value and Map Range on a colour (or value)
    that varies over the plane."""
    def build(nodes, links, coords):
        g = separate(nodes, links, coords.outputs["Generated"])
        base = nodes.new("ShaderNodeCombineColor")
        links.new(g.outputs["X"], base.inputs["Red"])
        links.new(g.outputs["Y"], base.inputs["Green"])
        base.inputs["Blue"].default_value = 0.6
        color = base.outputs[0]
        if case.startswith("GAMMA"):
            n = nodes.new("ShaderNodeGamma")
            n.inputs["Gamma"].default_value = float(case.split()[1])
            links.new(color, n.inputs["Color"])
            return n.outputs[0]
        if case == "BRIGHT_CONTRAST":
            n = nodes.new("ShaderNodeBrightContrast")
            n.inputs["Bright"].default_value = 0.1
            n.inputs["Contrast"].default_value = 0.7
            links.new(color, n.inputs["Color"])
            return n.outputs[0]
        if case.startswith("HSV"):
            n = nodes.new("ShaderNodeHueSaturation")
            n.inputs["Hue"].default_value = 0.8
            n.inputs["Saturation"].default_value = 1.6
            n.inputs["Value"].default_value = 0.7
            n.inputs["Fac"].default_value = 0.5 if case == "HSV half" else 1.0
            links.new(color, n.inputs["Color"])
            return n.outputs[0]
        n = nodes.new("ShaderNodeMapRange")
        kind = case.split()[1]
        n.interpolation_type = "LINEAR" if kind == "reversed" else kind
        links.new(g.outputs["X"], n.inputs["Value"])
        n.inputs["From Min"].default_value = 0.2 if kind != "reversed" else 0.8
        n.inputs["From Max"].default_value = 0.8 if kind != "reversed" else 0.2
        n.inputs["To Min"].default_value = 0.1
        n.inputs["To Max"].default_value = 0.9 if kind != "reversed" else 1.4
        if n.interpolation_type == "STEPPED":
            n.inputs["Steps"].default_value = 3.0
        n.clamp = True
        out = nodes.new("ShaderNodeCombineColor")
        links.new(n.outputs[0], out.inputs["Red"])
        links.new(g.outputs["Y"], out.inputs["Green"])
        return out.outputs[0]
    return build


CURVE_CASES = ["RGB", "RGB extended", "RGB half", "RGB vector-handle", "VECTOR", "FLOAT"]


def _shape(curve, points):
    """Sets a curve's points (the first two exist already)."""
    while len(curve.points) < len(points):
        curve.points.new(0.5, 0.5)
    for p, (x, y) in zip(curve.points, points):
        p.location = (x, y)


def curve_graph(case):
    """RGB, Vector and Float Curves on a colour that runs past the curves' x range (so that
    extrapolation shows), with the shapes and settings `case` names."""
    def build(nodes, links, coords):
        span = nodes.new("ShaderNodeVectorMath")  # Generated·1.6 − 0.3: from −0.3 to 1.3
        span.operation = "MULTIPLY_ADD"
        links.new(coords.outputs["Generated"], span.inputs[0])
        span.inputs[1].default_value = (1.6, 1.6, 0.0)
        span.inputs[2].default_value = (-0.3, -0.3, 0.4)
        if case == "FLOAT":
            n = nodes.new("ShaderNodeFloatCurve")
            _shape(n.mapping.curves[0], [(0.0, 1.0), (0.4, 0.2), (1.0, 0.7)])
            sep = separate(nodes, links, span.outputs[0])
            links.new(sep.outputs["X"], n.inputs["Value"])
            return n.outputs[0]
        if case == "VECTOR":
            n = nodes.new("ShaderNodeVectorCurve")
            _shape(n.mapping.curves[0], [(-1.0, -0.5), (0.2, 0.6), (1.0, 0.9)])
            _shape(n.mapping.curves[1], [(-1.0, 0.0), (1.0, 1.0)])
            links.new(span.outputs[0], n.inputs["Vector"])
            return n.outputs[0]
        n = nodes.new("ShaderNodeRGBCurve")
        curves = n.mapping.curves
        _shape(curves[3], [(0.0, 0.0), (0.3, 0.1), (0.7, 0.9), (1.0, 1.0)])
        _shape(curves[0], [(0.0, 0.2), (1.0, 0.8)])
        _shape(curves[2], [(0.0, 1.0), (0.5, 0.3), (1.0, 0.0)])
        if case == "RGB extended":
            n.mapping.extend = "HORIZONTAL"
        if case == "RGB half":
            n.inputs["Fac"].default_value = 0.5
        if case == "RGB vector-handle":
            curves[3].points[1].handle_type = "VECTOR"
        n.mapping.update()
        links.new(span.outputs[0], n.inputs["Color"])
        return n.outputs[0]
    return build


LIGHT_CASES = ["BLACKBODY 500-4000", "BLACKBODY 3000-15000", "WAVELENGTH 350-575", "WAVELENGTH 560-800"]


def light_graph(case):
    """Blackbody or Wavelength over a range of its input across the plane (Generated x)."""
    def build(nodes, links, coords):
        kind, span = case.split()
        lo, hi = (float(v) for v in span.split("-"))
        g = separate(nodes, links, coords.outputs["Generated"])
        value = nodes.new("ShaderNodeMapRange")
        value.inputs["To Min"].default_value, value.inputs["To Max"].default_value = lo, hi
        links.new(g.outputs["X"], value.inputs["Value"])
        n = nodes.new("ShaderNodeBlackbody" if kind == "BLACKBODY" else "ShaderNodeWavelength")
        links.new(value.outputs[0], n.inputs[0])
        return n.outputs[0]
    return build


# Normal Map: (space, strength, plane rotation about z in degrees, y scale, U mirrored).
NORMAL_MAP_CASES = [
    ("TANGENT", 1.0, 0, 1.0, False), ("TANGENT", 0.6, 35, 0.8, False), ("TANGENT", 2.0, -70, 1.0, True),
    ("TANGENT", -0.5, 120, 0.7, False), ("OBJECT", 1.0, 0, 1.0, False), ("OBJECT", 0.5, 35, 0.8, False),
    ("WORLD", 1.0, 0, 1.0, False), ("WORLD", 0.3, 20, 1.0, False), ("BLENDER_OBJECT", 1.0, 50, 0.9, False),
    ("BLENDER_WORLD", 0.8, 0, 1.0, False),
]


def normal_map_graph(case):
    """A Normal Map of a colour that varies over the plane (UV x, y; blue 0.75), its
    normal shown as n·0.5 + 0.5; the plane turned, squashed or its U mirrored first."""
    space, strength, angle, sy, mirror = case

    def build(nodes, links, coords):
        # UV, not Generated: the renderer's Generated on a turned mesh is in world space.
        g = separate(nodes, links, coords.outputs["UV"])
        nm = nodes.new("ShaderNodeNormalMap")
        nm.space = space
        nm.inputs["Strength"].default_value = strength
        links.new(combine(nodes, links, g.outputs["X"], g.outputs["Y"], 0.75), nm.inputs["Color"])
        show = nodes.new("ShaderNodeVectorMath")
        show.operation = "MULTIPLY_ADD"
        links.new(nm.outputs[0], show.inputs[0])
        show.inputs[1].default_value = (0.5, 0.5, 0.5)
        show.inputs[2].default_value = (0.5, 0.5, 0.5)
        return show.outputs[0]

    def prepare(cell):
        cell.rotation_euler = (0.0, 0.0, math.radians(angle))
        cell.scale = (1.0, sy, 1.0)
        if mirror:
            for loop in cell.data.uv_layers.active.data:
                loop.uv = (1.0 - loop.uv[0], loop.uv[1])
    build.prepare = prepare
    return build


# Attributes: (node, output, attribute type, domain, name); "" is the render colour.
ATTRIBUTE_CASES = [
    ("VertexColor", "Color", "BYTE_COLOR", "CORNER", ""), ("VertexColor", "Alpha", "BYTE_COLOR", "CORNER", ""),
    ("VertexColor", "Color", "FLOAT_COLOR", "POINT", "Paint"), ("Attribute", "Color", "FLOAT_COLOR", "CORNER", "Col"),
    ("Attribute", "Fac", "BYTE_COLOR", "POINT", "Col"), ("Attribute", "Alpha", "FLOAT_COLOR", "CORNER", "Col"),
    ("Attribute", "Vector", "FLOAT_VECTOR", "POINT", "Offset"), ("Attribute", "Fac", "FLOAT", "CORNER", "Weight"),
]
# Per corner of the plane (RGBA): strongly different, so the interpolation shows.
CORNER_VALUES = [(0.9, 0.1, 0.2, 0.3), (0.1, 0.8, 0.3, 0.9), (0.2, 0.3, 0.95, 0.6), (0.7, 0.6, 0.05, 0.1)]


def attribute_graph(case):
    """An attribute of the plane read by an Attribute or Color Attribute node, shown as its
    colour (0.1 added, so that no plane is black)."""
    node_type, output, kind, domain, name = case

    def build(nodes, links, coords):
        n = nodes.new(f"ShaderNode{node_type}")
        if node_type == "Attribute":
            n.attribute_name = name
        else:
            n.layer_name = name
        add = nodes.new("ShaderNodeVectorMath")
        links.new(n.outputs[output], add.inputs[0])
        add.inputs[1].default_value = (0.1, 0.1, 0.1)
        return add.outputs[0]

    def prepare(cell):
        mesh = cell.data
        if kind in ("FLOAT_COLOR", "BYTE_COLOR"):
            attr = mesh.color_attributes.new(name or "Render", kind, domain)
            if not name:
                mesh.color_attributes.render_color_index = mesh.color_attributes.find(attr.name)
        else:
            attr = mesh.attributes.new(name, kind, domain)
        for i, item in enumerate(attr.data):
            r, g, b, a = CORNER_VALUES[i % 4]
            if kind in ("FLOAT_COLOR", "BYTE_COLOR"):
                item.color = (r, g, b, a)
            elif kind == "FLOAT_VECTOR":
                item.vector = (r, g, b)
            else:
                item.value = r
    build.prepare = prepare
    return build


def show(nodes, links, v, scale=0.5, offset=0.5):
    """A vector shown as a colour: v·scale + offset."""
    n = nodes.new("ShaderNodeVectorMath")
    n.operation = "MULTIPLY_ADD"
    links.new(v, n.inputs[0])
    n.inputs[1].default_value = (scale,) * 3 if isinstance(scale, (int, float)) else scale
    n.inputs[2].default_value = (offset,) * 3 if isinstance(offset, (int, float)) else offset
    return n.outputs[0]


def squash_vector(nodes, links, v):
    """Each component of v into (0, 1) by atan(x)/pi + 0.5."""
    sep = separate(nodes, links, v)
    return combine(nodes, links, *(squash(nodes, links, sep.outputs[k]) for k in ("X", "Y", "Z")))


def placed(rotation=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0)):
    """A `prepare` that turns and scales the plane (its location stays)."""
    def prepare(cell):
        cell.rotation_euler = rotation
        cell.scale = scale
    return prepare


def with_prepare(build, prepare):
    build.prepare = prepare
    return build


# Object Info: (output, object name); the planes get colours, pass indices and names.
OBJECT_INFO_CASES = [("Location", "Plane"), ("Color", "Tinted"), ("Alpha", "Tinted"),
                     ("Object Index", "Indexed"), ("Material Index", "Indexed")] + [
    ("Random", name) for name in ("Cube", "Cube.001", "Suzanne", "Tree ö", "a", "Plane.123")]


def object_info_graph(case, k):
    output, name = case

    def build(nodes, links, coords):
        info = nodes.new("ShaderNodeObjectInfo")
        out = info.outputs[output]
        if output == "Location":
            return show(nodes, links, out, 0.2, 0.3)
        if output == "Color":
            return out
        if output in ("Object Index", "Material Index"):
            return combine(nodes, links, math_node(nodes, links, "DIVIDE", out, 10.0), 0.2, 0.4)
        return combine(nodes, links, out, 0.3, 0.6)

    def prepare(cell):
        cell.name = f"{name} {k}" if name in ("Tinted", "Indexed", "Plane") else name
        cell.color = (0.9, 0.3 + 0.05 * k, 0.2, 0.35 + 0.05 * k)
        cell.pass_index = 3 + k
        cell.data.materials[0].pass_index = 7 - k if cell.data.materials else 0
    build.prepare = prepare
    build.late = True  # after the material is on the mesh
    return build


# Texture Coordinate: (output, prepare).
TEXCOORD_CASES = [
    ("Normal", (0.3, 0.0, 0.5), (1.0, 0.7, 1.0)), ("Normal", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
    ("Camera", (0.0, 0.0, 0.3), (1.0, 1.0, 1.0)), ("Window", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
    ("Window", (0.4, 0.0, 0.0), (1.0, 1.0, 1.0)), ("Object", (0.0, 0.0, 0.6), (1.3, 0.8, 1.0)),
    ("Generated", (0.0, 0.0, 0.6), (1.3, 0.8, 1.0)), ("Object other", (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
    ("Object other", (0.2, 0.0, 0.9), (1.0, 1.0, 1.0)),
]


def texcoord_graph(case):
    output, rotation, scale = case

    def build(nodes, links, coords):
        if output == "Object other":
            coords.object = bpy.data.objects["Frame"]
            return show(nodes, links, coords.outputs["Object"], 0.25, 0.5)
        out = coords.outputs[output]
        if output == "Camera":
            return show(nodes, links, out, (0.08, 0.08, 0.03), (0.5, 0.5, 0.0))
        if output == "Object":
            return show(nodes, links, out, 1.0, 0.5)
        return show(nodes, links, out) if output == "Normal" else out
    build.prepare = placed(rotation, scale)
    return build


# Geometry: (output, mesh). The bumpy grid's faces are flat and not planar: their triangles
# are shaded with their own normals.
GEOMETRY_CASES = [("Normal", "bumpy"), ("Parametric", "plane"), ("Parametric", "grid"), ("Tangent", "plane"),
                  ("Tangent", "turned"), ("Tangent", "bumpy"), ("Pointiness", "bumpy"), ("Pointiness", "grid"),
                  ("Random Per Island", "islands"), ("Random Per Island", "plane")]


def _grid_mesh(name, bumpy=False, islands=False):
    """A 0.8 wide grid of 4x4 quads (bumpy: heights that vary; islands: four loose 2x2
    patches)."""
    import bmesh

    bm = bmesh.new()
    if islands:
        for dx, dy in ((-0.2, -0.2), (0.2, -0.2), (-0.2, 0.2), (0.2, 0.2)):
            made = bmesh.ops.create_grid(bm, x_segments=2, y_segments=2, size=0.18, calc_uvs=True)
            bmesh.ops.translate(bm, vec=(dx, dy, 0.0), verts=made["verts"])
    else:
        bmesh.ops.create_grid(bm, x_segments=4, y_segments=4, size=0.4, calc_uvs=True)
    if bumpy:
        for v in bm.verts:
            v.co.z = 0.15 * math.sin(7 * v.co.x + 1) * math.cos(5 * v.co.y)
    mesh = bpy.data.meshes.new(name)
    bm.to_mesh(mesh)
    bm.free()
    return mesh


def geometry_graph(case):
    output, shape = case

    def build(nodes, links, coords):
        geo = nodes.new("ShaderNodeNewGeometry")
        out = geo.outputs[output]
        if output in ("Tangent", "Normal"):
            return show(nodes, links, out)
        if output in ("Pointiness", "Random Per Island"):
            return combine(nodes, links, out, 0.3, 0.6)
        return out

    def prepare(cell):
        if shape in ("grid", "bumpy", "islands"):
            mats = list(cell.data.materials)
            cell.data = _grid_mesh(f"{shape}-{cell.name}", shape == "bumpy", shape == "islands")
            for m in mats:
                cell.data.materials.append(m)
        if shape == "turned":
            cell.rotation_euler = (0.0, 0.0, 0.7)
    build.prepare = prepare
    build.late = True
    return build


# The Tangent node: (direction, axis, mesh). Radial X on these meshes flips where the
# surface crosses the axis' plane (the tangent is then parallel to the normal).
TANGENT_CASES = [("RADIAL", "Z", "plane"), ("RADIAL", "Z", "turned"), ("RADIAL", "Z", "bumpy"),
                 ("RADIAL", "Y", "bumpy"), ("UV_MAP", "Z", "plane"), ("UV_MAP", "Z", "turned")]


def tangent_graph(case):
    direction, axis, shape = case
    mesh = geometry_graph(("Tangent", shape))

    def build(nodes, links, coords):
        t = nodes.new("ShaderNodeTangent")
        t.direction_type, t.axis = direction, axis
        if direction == "UV_MAP":
            t.uv_map = "UVMap"
        return show(nodes, links, t.outputs["Tangent"])
    build.prepare = mesh.prepare
    build.late = True
    return build


CAMERA_CASES = ["View Vector", "View Z Depth", "View Distance"]


def camera_graph(output):
    def build(nodes, links, coords):
        cam = nodes.new("ShaderNodeCameraData")
        out = cam.outputs[output]
        if output == "View Vector":
            return show(nodes, links, out)
        return combine(nodes, links, math_node(nodes, links, "MULTIPLY", out, 0.04), 0.2, 0.4)
    return build


ROTATE_CASES = [(k, inv) for k in ("AXIS_ANGLE", "X_AXIS", "Y_AXIS", "Z_AXIS", "EULER_XYZ") for inv in (False, True)]


def rotate_graph(case):
    kind, invert = case

    def build(nodes, links, coords):
        v = show(nodes, links, coords.outputs["Generated"], (2.0, 1.6, 1.0), (-1.0, -0.5, 0.3))
        r = nodes.new("ShaderNodeVectorRotate")
        r.rotation_type, r.invert = kind, invert
        links.new(v, r.inputs["Vector"])
        set_inputs(r, {"Center": (0.2, -0.1, 0.3), "Axis": (0.3, 1.0, 0.6), "Angle": 0.9,
                       "Rotation": (0.4, -0.7, 1.1)})
        return squash_vector(nodes, links, r.outputs[0])
    return build


TRANSFORM_CASES = [(t, a, b) for t in ("POINT", "VECTOR", "NORMAL")
                   for a, b in (("WORLD", "OBJECT"), ("OBJECT", "WORLD"), ("WORLD", "CAMERA"),
                                ("CAMERA", "WORLD"), ("OBJECT", "CAMERA"), ("CAMERA", "OBJECT"))]


def transform_graph(case):
    kind, src, dst = case

    def build(nodes, links, coords):
        v = show(nodes, links, coords.outputs["Generated"], (2.0, 1.6, 1.0), (-1.0, -0.5, 0.3))
        t = nodes.new("ShaderNodeVectorTransform")
        t.vector_type, t.convert_from, t.convert_to = kind, src, dst
        links.new(v, t.inputs[0])
        sc = nodes.new("ShaderNodeVectorMath")  # points far from the origin, brought near
        sc.operation = "SCALE"
        links.new(t.outputs[0], sc.inputs[0])
        sc.inputs["Scale"].default_value = 0.3 if kind == "POINT" else 1.0
        return squash_vector(nodes, links, sc.outputs[0])
    build.prepare = placed((0.3, -0.2, 0.8), (1.4, 0.7, 1.1))
    return build


CONVERT_CASES = ["SEPARATE HSL", "COMBINE HSL", "MAPV LINEAR", "MAPV STEPPED", "MAPV SMOOTHSTEP",
                 "MAPV SMOOTHERSTEP", "MAPV reversed", "MAPV noclamp", "MIX non-uniform",
                 "MIX non-uniform noclamp", "MAP empty range"]


def convert_graph(case):
    def build(nodes, links, coords):
        g = coords.outputs["Generated"]
        gs = separate(nodes, links, g)
        if case == "SEPARATE HSL":
            sep = nodes.new("ShaderNodeSeparateColor")
            sep.mode = "HSL"
            links.new(combine(nodes, links, gs.outputs["X"], gs.outputs["Y"], 0.35), sep.inputs[0])
            return combine(nodes, links, sep.outputs[0], sep.outputs[1], sep.outputs[2])
        if case == "COMBINE HSL":
            comb = nodes.new("ShaderNodeCombineColor")
            comb.mode = "HSL"
            links.new(gs.outputs["X"], comb.inputs[0])
            links.new(gs.outputs["Y"], comb.inputs[1])
            comb.inputs[2].default_value = 0.45
            return comb.outputs[0]
        if case.startswith("MAPV"):
            kind = case.split()[1]
            n = nodes.new("ShaderNodeMapRange")
            n.data_type = "FLOAT_VECTOR"
            n.interpolation_type = kind if kind not in ("reversed", "noclamp") else "LINEAR"
            n.clamp = kind != "noclamp"
            links.new(g, n.inputs["Vector"])
            ins = {s.identifier: s for s in n.inputs}
            ins["From_Min_FLOAT3"].default_value = (0.2, 0.8, 0.1) if kind != "reversed" else (0.8, 0.2, 0.0)
            ins["From_Max_FLOAT3"].default_value = (0.8, 0.1, 0.9) if kind != "reversed" else (0.2, 0.9, 1.0)
            ins["To_Min_FLOAT3"].default_value = (0.1, 0.0, 0.2)
            ins["To_Max_FLOAT3"].default_value = (0.9, 1.2, -0.3) if kind != "noclamp" else (0.6, 0.5, 0.4)
            ins["Steps_FLOAT3"].default_value = (3.0, 5.0, 2.0)
            return squash_vector(nodes, links, show(nodes, links, n.outputs["Vector"], 2.0, -1.0))
        if case.startswith("MIX"):
            mix = nodes.new("ShaderNodeMix")
            mix.data_type, mix.factor_mode = "VECTOR", "NON_UNIFORM"
            mix.clamp_factor = "noclamp" not in case
            ins = {s.identifier: s for s in mix.inputs}
            links.new(show(nodes, links, g, 1.6, -0.3), ins["Factor_Vector"])
            ins["A_Vector"].default_value = (0.1, 0.8, 0.3)
            ins["B_Vector"].default_value = (0.9, 0.2, 0.6)
            return mix.outputs[1]
        n = nodes.new("ShaderNodeMapRange")
        links.new(gs.outputs["X"], n.inputs["Value"])
        n.inputs["From Min"].default_value = n.inputs["From Max"].default_value = 0.5
        n.inputs["To Min"].default_value, n.inputs["To Max"].default_value = 0.3, 0.8
        return combine(nodes, links, n.outputs[0], gs.outputs["Y"], 0.5)
    return build


UVMAP_CASES = ["named second", "named first", "TexCoord render", "unnamed render"]


def uvmap_graph(case):
    """Planes with two UV maps (the second flipped and shrunk), the second active for
    rendering and the first in the editor."""
    def build(nodes, links, coords):
        if case == "TexCoord render":
            uv = coords.outputs["UV"]
        else:
            n = nodes.new("ShaderNodeUVMap")
            n.uv_map = {"named second": "Second", "named first": "UVMap"}.get(case, "")
            uv = n.outputs[0]
        return combine(nodes, links, sep_x(nodes, links, uv), separate(nodes, links, uv).outputs["Y"], 0.4)

    def prepare(cell):
        mesh = cell.data
        second = mesh.uv_layers.new(name="Second")
        for loop in second.data:
            loop.uv = (0.8 - 0.6 * loop.uv[1], 0.1 + 0.7 * loop.uv[0])
        second.active_render = True
        mesh.uv_layers.active = mesh.uv_layers["UVMap"]
    build.prepare = prepare
    return build


def input_cases(kind):
    """The names and graphs of the input, vector and converter kinds."""
    if kind == "objectinfo":
        return ([" ".join(c) for c in OBJECT_INFO_CASES],
                [object_info_graph(c, k) for k, c in enumerate(OBJECT_INFO_CASES)])
    if kind == "texcoord":
        return ([" ".join(str(x) for x in c) for c in TEXCOORD_CASES], [texcoord_graph(c) for c in TEXCOORD_CASES])
    if kind == "geometry":
        return [" ".join(c) for c in GEOMETRY_CASES], [geometry_graph(c) for c in GEOMETRY_CASES]
    if kind == "tangent":
        return [" ".join(c) for c in TANGENT_CASES], [tangent_graph(c) for c in TANGENT_CASES]
    if kind == "camera":
        return CAMERA_CASES, [camera_graph(c) for c in CAMERA_CASES]
    if kind == "rotate":
        return [f"{k} {int(i)}" for k, i in ROTATE_CASES], [rotate_graph(c) for c in ROTATE_CASES]
    if kind == "transform":
        return [" ".join(c) for c in TRANSFORM_CASES], [transform_graph(c) for c in TRANSFORM_CASES]
    if kind == "uvmap":
        return UVMAP_CASES, [uvmap_graph(c) for c in UVMAP_CASES]
    return CONVERT_CASES, [convert_graph(c) for c in CONVERT_CASES]


def render_both(raytracer, tmp, names, builds, image=None, ortho=False, analytic=False):
    sc, cells = grid_scene(len(builds), ortho)
    if image is not None:  # the image is loaded into the new scene, then the graphs made
        img = gradient_png(tmp / "gradient.png", image == "non-color")
        builds = [image_graph(img, b, m) for b, m in builds]
    # An object other Texture Coordinate nodes may name (turned, scaled, moved).
    frame = bpy.data.objects.new("Frame", None)
    frame.location, frame.rotation_euler, frame.scale = (1.0, -0.5, 0.3), (0.2, 0.4, 0.7), (1.5, 0.8, 1.2)
    sc.collection.objects.link(frame)
    for cell, name, build in zip(cells, names, builds):
        if hasattr(build, "prepare") and not getattr(build, "late", False):
            build.prepare(cell)
        cell.data.materials.append(emission_material(name, build))
        if getattr(build, "late", False):
            build.prepare(cell)
    blend = tmp / "nodes.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    sc.render.image_settings.file_format = "OPEN_EXR"
    sc.render.image_settings.color_depth = "32"
    sc.render.filepath = str(tmp / "cycles.exr")
    bpy.ops.render.render(write_still=True)
    cycles = exr_pixels(tmp / "cycles.exr")
    text = tmp / "nodes.txt"
    primitives = ["--primitives", "analytic"] if analytic else []
    exported = run([sys.executable, ROOT / "blender" / "export_cli.py", blend, text, *primitives])
    assert "not supported" not in exported.stderr and "not exported" not in exported.stderr, exported.stderr
    run([raytracer, "render", text, "-o", tmp / "ours.exr", "--integrator", "path", "--spp", SPP, "--quiet"])
    return cycles, exr_pixels(tmp / "ours.exr"), text.read_text(), int(math.ceil(math.sqrt(len(builds))))


# Both renderers sample within a hundredth of a pixel of its centre: where the value changes
# fast, that much of the change between neighbours is allowed on top of the tolerance.
SAMPLE_SPREAD = 0.02
# A sample may still fall on the other side of a step (a checker edge, MODULO, FLOOR...).
STRADDLING = 0.01


def local_step(img):
    """Per pixel, the largest difference to one of its four neighbours."""
    h, w = img.shape[:2]
    step = np.zeros((h, w))
    dx = np.abs(np.diff(img, axis=1)).max(axis=2)
    dy = np.abs(np.diff(img, axis=0)).max(axis=2)
    step[:, 1:] = np.maximum(step[:, 1:], dx)
    step[:, :-1] = np.maximum(step[:, :-1], dx)
    step[1:, :] = np.maximum(step[1:, :], dy)
    step[:-1, :] = np.maximum(step[:-1, :], dy)
    return step


# Geometry's Parametric jumps across every triangle's edges, which cross the planes: more of
# their pixels straddle a step (the values agree elsewhere; the median is checked). So do
# tangents on the bumpy grid, whose flat triangles' normals jump there.
EDGY = ("Parametric", "Tangent bumpy", "RADIAL Z bumpy", "RADIAL Y bumpy")
EDGY_STRADDLING = 0.12


def check_cells(cycles, ours, names, cols):
    """Each plane's inside (away from its edges) agrees pixel by pixel within TOLERANCE plus
    SAMPLE_SPREAD of the local step, but for at most STRADDLING of its pixels (EDGY_STRADDLING
    for the EDGY cases, whose median difference must be within TOLERANCE too)."""
    assert cycles.shape == ours.shape
    rows = cycles.shape[0] // SIZE
    inner = slice(SIZE // 2 - 14, SIZE // 2 + 14)  # the plane is 32 px wide, centred
    allowed = TOLERANCE + SAMPLE_SPREAD * local_step(cycles)
    bad = []
    for k, name in enumerate(names):
        y, x = k // cols, k % cols
        # rows of bpy's pixels go bottom-up; cells were laid out top-down
        cell = np.s_[(rows - 1 - y) * SIZE:(rows - y) * SIZE, x * SIZE:(x + 1) * SIZE]
        c, o = cycles[cell][inner, inner], ours[cell][inner, inner]
        assert c.max() > 0.0, f"{name}: Cycles' plane is black"
        diff = np.abs(c - o).max(axis=2)
        off = diff > allowed[cell][inner, inner]
        edgy = name.startswith(EDGY)
        if edgy and np.median(diff) > TOLERANCE:
            bad.append(f"{name}: median difference {np.median(diff):.1e}")
        if off.mean() > (EDGY_STRADDLING if edgy else STRADDLING):
            bad.append(f"{name}: {off.sum()} of {off.size} pixels off (worst {diff.max():.2e}, "
                       f"median {np.median(diff):.1e})")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("kind", ["math", "vector", "mix", "ramp", "image", "image-non-color", "color",
                                  "curves", "light", "normalmap", "attribute"])
def test_value_nodes_match_cycles(raytracer, tmp_path, kind):
    if kind == "math":
        names, builds = MATH_OPS, [math_graph(op) for op in MATH_OPS]
    elif kind == "mix":
        names, builds = BLENDS, [blend_graph(b) for b in BLENDS]
    elif kind == "vector":
        names, builds = VECTOR_OPS, [vector_graph(op) for op in VECTOR_OPS]
    elif kind == "color":
        names, builds = COLOR_CASES, [color_graph(c) for c in COLOR_CASES]
    elif kind == "light":
        names, builds = LIGHT_CASES, [light_graph(c) for c in LIGHT_CASES]
    elif kind == "attribute":
        names = [" ".join(c) for c in ATTRIBUTE_CASES]
        builds = [attribute_graph(c) for c in ATTRIBUTE_CASES]
    elif kind == "normalmap":
        names = [" ".join(str(x) for x in c) for c in NORMAL_MAP_CASES]
        builds = [normal_map_graph(c) for c in NORMAL_MAP_CASES]
    elif kind == "curves":
        names, builds = CURVE_CASES, [curve_graph(c) for c in CURVE_CASES]
    elif kind == "ramp":
        names, builds = [f"{i} {k}" for i, k in RAMPS], [ramp_graph(i, k) for i, k in RAMPS]
    else:
        names = [f"{b} {m}" for b, m in IMAGE_CASES]
        builds = [(b, m) for b, m in IMAGE_CASES]
    image = {"image": "srgb", "image-non-color": "non-color"}.get(kind)
    cycles, ours, text, cols = render_both(raytracer, tmp_path, names, builds, image)
    assert text.count("material_nodes") == len(names)
    check_cells(cycles, ours, names, cols)


@pytest.mark.parametrize("kind", ["objectinfo", "texcoord", "geometry", "tangent", "camera", "rotate",
                                  "transform", "convert", "uvmap", "texcoord-ortho", "camera-ortho",
                                  "texcoord-analytic", "transform-analytic"])
def test_input_nodes_match_cycles(raytracer, tmp_path, kind):
    """Object Info, Texture Coordinate's Normal/Camera/Window/Object of another object, UV
    Map, Geometry's Parametric/Tangent/Pointiness/Random Per Island, the Tangent node,
    Camera Data, Vector
    Rotate, Vector Transform, Separate/Combine HSL, vector Map Range, non-uniform Mix.
    The `-ortho` kinds look through an orthographic camera (Window, Camera Data); the
    `-analytic` ones export the planes as analytic planes, whose canonical square the
    exporter writes with their Blender object matrices (`object_matrix`)."""
    ortho, analytic = kind.endswith("-ortho"), kind.endswith("-analytic")
    names, builds = input_cases(kind.removesuffix("-ortho").removesuffix("-analytic"))
    cycles, ours, text, cols = render_both(raytracer, tmp_path, names, builds, ortho=ortho, analytic=analytic)
    assert ("camera_type ORTHO" in text) == ortho
    assert (text.count("\nobject_matrix\n") == len(names)) == analytic
    assert text.count("material_nodes") == len(names)
    check_cells(cycles, ours, names, cols)


# ---- Procedural textures ----

def squash(nodes, links, s):
    """atan(s)/pi + 0.5: any value into (0, 1), the same way by both."""
    return math_node(nodes, links, "MULTIPLY_ADD", math_node(nodes, links, "ARCTANGENT", s), 1 / math.pi, 0.5)


def combine(nodes, links, r, g, b):
    comb = nodes.new("ShaderNodeCombineColor")
    for socket, v in zip(("Red", "Green", "Blue"), (r, g, b)):
        if isinstance(v, (int, float)):
            comb.inputs[socket].default_value = v
        else:
            links.new(v, comb.inputs[socket])
    return comb.outputs[0]


def channel(nodes, links, color, name):
    sep = nodes.new("ShaderNodeSeparateColor")
    links.new(color, sep.inputs[0])
    return sep.outputs[name]


def set_inputs(node, values):
    """Input default values by identifier (an input the node's settings hide included)."""
    for sock in node.inputs:
        if sock.identifier in values:
            sock.default_value = values[sock.identifier]


def tex_coords(nodes, links, coords, scale=3.0):
    """A point that varies along all three axes over the plane, and a W that varies too."""
    g = separate(nodes, links, coords.outputs["Generated"])
    gx, gy = g.outputs["X"], g.outputs["Y"]
    xyz = nodes.new("ShaderNodeCombineXYZ")
    links.new(math_node(nodes, links, "MULTIPLY_ADD", gx, scale, -1.3), xyz.inputs["X"])
    links.new(math_node(nodes, links, "MULTIPLY_ADD", gy, scale, 0.45), xyz.inputs["Y"])
    z = math_node(nodes, links, "ADD", math_node(nodes, links, "MULTIPLY", gx, 0.8),
                  math_node(nodes, links, "MULTIPLY", gy, -0.6))
    links.new(math_node(nodes, links, "ADD", z, 0.35), xyz.inputs["Z"])
    w = math_node(nodes, links, "MULTIPLY_ADD", math_node(nodes, links, "SUBTRACT", gx, gy), 2.0, 0.6)
    return xyz.outputs[0], w


def link_coords(nodes, links, coords, tex, dims, scale=3.0):
    """Links the point into the texture's Vector and W where its dimensions read them."""
    v, w = tex_coords(nodes, links, coords, scale)
    if dims != "1D":
        links.new(v, tex.inputs["Vector"])
    if dims in ("1D", "4D"):
        links.new(w, tex.inputs["W"])


NOISE_TYPES = [("FBM", True, 0.0), ("FBM", False, 0.7), ("MULTIFRACTAL", True, 0.0),
               ("RIDGED_MULTIFRACTAL", True, 0.5), ("HYBRID_MULTIFRACTAL", True, 0.0),
               ("HETERO_TERRAIN", True, 0.4)]
NOISE_CASES = [(d, t, n, dist) for d in ("1D", "2D", "3D", "4D") for t, n, dist in NOISE_TYPES]


def noise_graph(dims, kind, normalize, distortion):
    """A Noise Texture of each type: Fac in red, Color's green and blue (squashed but for
    normalized fBM, whose values are in [0, 1] already)."""
    def build(nodes, links, coords):
        n = nodes.new("ShaderNodeTexNoise")
        n.noise_dimensions, n.noise_type, n.normalize = dims, kind, normalize
        link_coords(nodes, links, coords, n, dims)
        values = {"Scale": 1.3, "Detail": 2.5, "Roughness": 0.6, "Lacunarity": 2.1,
                  "Distortion": distortion, "Offset": {"HETERO_TERRAIN": 0.5}.get(kind, 0.8),
                  "Gain": 1.5 if kind == "HYBRID_MULTIFRACTAL" else 2.0}
        set_inputs(n, values)
        fac, color = n.outputs[0], n.outputs[1]
        keep = kind == "FBM" and normalize
        f = (lambda s: s) if keep else (lambda s: squash(nodes, links, s))  # noqa: E731
        return combine(nodes, links, f(fac), f(channel(nodes, links, color, "Green")),
                       f(channel(nodes, links, color, "Blue")))
    return build


VORONOI_CASES = (
    [(d, f, "EUCLIDEAN", 0.0, 1.0, False) for d in ("1D", "2D", "3D", "4D")
     for f in ("F1", "F2", "SMOOTH_F1", "DISTANCE_TO_EDGE", "N_SPHERE_RADIUS")]
    + [("2D", "F1", "MANHATTAN", 0.0, 0.8, False), ("3D", "F2", "CHEBYCHEV", 0.0, 1.0, False),
       ("4D", "F1", "MINKOWSKI", 0.0, 0.7, False), ("3D", "SMOOTH_F1", "MINKOWSKI", 0.0, 1.0, False),
       ("3D", "F1", "EUCLIDEAN", 1.5, 0.9, True), ("2D", "SMOOTH_F1", "EUCLIDEAN", 1.5, 1.0, True),
       ("3D", "DISTANCE_TO_EDGE", "EUCLIDEAN", 2.0, 0.8, True), ("1D", "F2", "EUCLIDEAN", 1.3, 1.0, True),
       ("4D", "F2", "MANHATTAN", 1.0, 1.0, True)]
)


def voronoi_graph(dims, feature, metric, detail, randomness, normalize):
    """A Voronoi Texture: its Distance (or Radius) in red, Color's green, and Position and
    W summed and squashed in blue."""
    def build(nodes, links, coords):
        n = nodes.new("ShaderNodeTexVoronoi")
        n.voronoi_dimensions, n.feature, n.distance, n.normalize = dims, feature, metric, normalize
        link_coords(nodes, links, coords, n, dims)
        # Few cells per plane where Color and Position jump at the cells' edges (a pixel's
        # samples may straddle one): fewer still with finer octaves.
        scale = 0.7 if feature == "DISTANCE_TO_EDGE" else 0.35 if detail else 0.45
        values = {"Scale": scale, "Detail": detail, "Roughness": 0.6, "Lacunarity": 1.8,
                  "Smoothness": 0.8, "Exponent": 1.5, "Randomness": randomness}
        set_inputs(n, values)
        if feature == "N_SPHERE_RADIUS":
            return combine(nodes, links, n.outputs[4], 0.3, 0.6)
        if feature == "DISTANCE_TO_EDGE":
            return combine(nodes, links, n.outputs[0], 0.6, 0.3)
        p = separate(nodes, links, n.outputs[2])
        s = math_node(nodes, links, "ADD", math_node(nodes, links, "ADD", p.outputs["X"], p.outputs["Y"]),
                      math_node(nodes, links, "ADD", p.outputs["Z"], n.outputs[3]))
        return combine(nodes, links, n.outputs[0], channel(nodes, links, n.outputs[1], "Green"),
                       squash(nodes, links, s))
    return build


def white_noise_graph(dims, linked):
    """White Noise of coordinates snapped to an 8x8 grid of cells (each sample of a pixel
    then hashes the same point); unlinked, Cycles' vector is 0."""
    def build(nodes, links, coords):
        n = nodes.new("ShaderNodeTexWhiteNoise")
        n.noise_dimensions = dims
        if linked:
            v, _ = tex_coords(nodes, links, coords, 8.0)
            snap = nodes.new("ShaderNodeVectorMath")
            snap.operation = "FLOOR"
            links.new(v, snap.inputs[0])
            sc = nodes.new("ShaderNodeVectorMath")
            sc.operation = "SCALE"
            links.new(snap.outputs[0], sc.inputs[0])
            sc.inputs["Scale"].default_value = 0.37
            p = separate(nodes, links, sc.outputs[0])
            # exact arithmetic only: a rounding apart, the hash is another
            w = math_node(nodes, links, "ADD", p.outputs["X"], math_node(nodes, links, "MULTIPLY", p.outputs["Y"], 2.0))
            if dims != "1D":
                links.new(sc.outputs[0], n.inputs["Vector"])
            if dims in ("1D", "4D"):
                links.new(w, n.inputs["W"])
        return combine(nodes, links, n.outputs[0], channel(nodes, links, n.outputs[1], "Green"),
                       channel(nodes, links, n.outputs[1], "Blue"))
    return build


def gradient_graph(kind):
    def build(nodes, links, coords):
        g = separate(nodes, links, coords.outputs["Generated"])
        xyz = nodes.new("ShaderNodeCombineXYZ")
        links.new(math_node(nodes, links, "MULTIPLY_ADD", g.outputs["X"], 2.4, -1.2), xyz.inputs["X"])
        links.new(math_node(nodes, links, "MULTIPLY_ADD", g.outputs["Y"], 2.4, -1.0), xyz.inputs["Y"])
        xyz.inputs["Z"].default_value = 0.2
        n = nodes.new("ShaderNodeTexGradient")
        n.gradient_type = kind
        links.new(xyz.outputs[0], n.inputs["Vector"])
        return combine(nodes, links, n.outputs[1], channel(nodes, links, n.outputs[0], "Green"), 0.5)
    return build


def magic_graph(depth, distortion):
    def build(nodes, links, coords):
        n = nodes.new("ShaderNodeTexMagic")
        n.turbulence_depth = depth
        link_coords(nodes, links, coords, n, "3D")
        n.inputs["Scale"].default_value = 0.8
        n.inputs["Distortion"].default_value = distortion
        return combine(nodes, links, channel(nodes, links, n.outputs[0], "Red"), n.outputs[1],
                       channel(nodes, links, n.outputs[0], "Blue"))
    return build


WAVE_CASES = [("BANDS", "X", "SIN", 0.0), ("BANDS", "Y", "SAW", 0.0), ("BANDS", "Z", "TRI", 0.0),
              ("BANDS", "DIAGONAL", "SIN", 3.0), ("RINGS", "X", "SIN", 0.0), ("RINGS", "Y", "SAW", 2.0),
              ("RINGS", "Z", "TRI", 0.0), ("RINGS", "SPHERICAL", "SIN", 5.0)]


def wave_graph(kind, direction, profile, distortion):
    def build(nodes, links, coords):
        n = nodes.new("ShaderNodeTexWave")
        n.wave_type, n.wave_profile = kind, profile
        if kind == "BANDS":
            n.bands_direction = direction
        else:
            n.rings_direction = direction
        link_coords(nodes, links, coords, n, "3D")
        values = {"Scale": 0.5, "Distortion": distortion, "Detail": 2.5, "Detail Scale": 1.5,
                  "Detail Roughness": 0.7, "Phase Offset": 1.3 if distortion else 0.0}
        set_inputs(n, values)
        return combine(nodes, links, n.outputs[1], channel(nodes, links, n.outputs[0], "Green"), 0.4)
    return build


BRICK_CASES = [{}, {"offset": 0.3, "offset_frequency": 3, "squash": 0.6, "squash_frequency": 2},
               {"Mortar Smooth": 0.0}, {"Bias": -0.3, "Mortar Size": 0.15, "Mortar Smooth": 0.5},
               {"Brick Width": 0.3, "Row Height": 0.15}, {"offset": 0.0, "squash": 1.5, "Bias": 0.4}]


def brick_graph(case):
    def build(nodes, links, coords):
        n = nodes.new("ShaderNodeTexBrick")
        link_coords(nodes, links, coords, n, "3D")
        # Bricks ten pixels wide and mortar two: its edges are not much sharper than a pixel.
        n.inputs["Scale"].default_value = 0.5
        n.inputs["Mortar Size"].default_value = 0.1
        n.inputs["Mortar Smooth"].default_value = 0.7
        n.inputs["Color1"].default_value = (0.9, 0.3, 0.1, 1)
        n.inputs["Color2"].default_value = (0.2, 0.5, 0.8, 1)
        n.inputs["Mortar"].default_value = (0.1, 0.1, 0.1, 1)
        for k, v in case.items():
            if k in n.inputs:
                n.inputs[k].default_value = v
            else:
                setattr(n, k, v)
        return combine(nodes, links, channel(nodes, links, n.outputs[0], "Red"), n.outputs[1],
                       channel(nodes, links, n.outputs[0], "Blue"))
    return build


GABOR_CASES = [("2D", 0.0, 0.5), ("2D", 1.0, 0.5), ("2D", 0.6, 2.0), ("3D", 0.0, 0.0),
               ("3D", 1.0, 0.0), ("3D", 0.5, 0.0)]


def gabor_graph(kind, anisotropy, orientation):
    """Gabor: Value in red, Phase in green, Intensity in blue."""
    def build(nodes, links, coords):
        n = nodes.new("ShaderNodeTexGabor")
        n.gabor_type = kind
        link_coords(nodes, links, coords, n, "3D")
        set_inputs(n, {"Scale": 1.2, "Frequency": 1.5, "Anisotropy": anisotropy,
                       "Orientation 2D": orientation, "Orientation 3D": (1.0, 0.5, 0.3)})
        return combine(nodes, links, n.outputs[0], n.outputs[1], n.outputs[2])
    return build


def procedural_cases(kind):
    if kind == "noise":
        return ([f"{d} {t} {int(n)} {dist}" for d, t, n, dist in NOISE_CASES],
                [noise_graph(*c) for c in NOISE_CASES])
    if kind == "voronoi":
        return ([" ".join(str(x) for x in c) for c in VORONOI_CASES], [voronoi_graph(*c) for c in VORONOI_CASES])
    names, builds = [], []
    for d in ("1D", "2D", "3D", "4D"):
        names.append(f"white {d}")
        builds.append(white_noise_graph(d, True))
    names.append("white unlinked")
    builds.append(white_noise_graph("3D", False))
    for g in ("LINEAR", "QUADRATIC", "EASING", "DIAGONAL", "SPHERICAL", "QUADRATIC_SPHERE", "RADIAL"):
        names.append(f"gradient {g}")
        builds.append(gradient_graph(g))
    for depth, distortion in ((0, 1.0), (1, 1.3), (2, 2.0), (4, 0.8), (7, -0.7), (10, 0.9)):
        names.append(f"magic {depth} {distortion}")
        builds.append(magic_graph(depth, distortion))
    for c in WAVE_CASES:
        names.append("wave " + " ".join(str(x) for x in c))
        builds.append(wave_graph(*c))
    for k, c in enumerate(BRICK_CASES):
        names.append(f"brick {k}")
        builds.append(brick_graph(c))
    for c in GABOR_CASES:
        names.append("gabor " + " ".join(str(x) for x in c))
        builds.append(gabor_graph(*c))
    return names, builds


@pytest.mark.parametrize("kind", ["noise", "voronoi", "patterns"])
def test_procedural_textures_match_cycles(raytracer, tmp_path, kind):
    """Noise (every type in 1D-4D), Voronoi (every feature in 1D-4D, the metrics, fractal
    octaves), and White Noise, Gradient, Magic, Wave, Brick and Gabor: one render each."""
    names, builds = procedural_cases(kind)
    cycles, ours, text, cols = render_both(raytracer, tmp_path, names, builds)
    assert text.count("material_nodes") == len(names)
    check_cells(cycles, ours, names, cols)


# ---- Image Texture: projections, interpolations, extensions, alpha, colour spaces, files ----

def write_png16(path, rgba):
    """A 16-bit RGBA PNG of `rgba` (rows top first, values in [0, 1]), written by hand: PIL
    writes no 16-bit colour PNGs."""
    import struct
    import zlib
    h, w, _ = rgba.shape
    codes = np.round(np.clip(rgba, 0, 1) * 65535).astype(">u2")
    raw = b"".join(b"\0" + codes[y].tobytes() for y in range(h))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 6, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
    path.write_bytes(png)


def test_rgba():
    """A 12x10 picture: smooth colours, random texels, alpha from 0 to 1 with fully
    transparent and opaque corners (rows top first, values in [0, 1])."""
    rng = np.random.default_rng(7)
    h, w = 10, 12
    y, x = np.mgrid[0:h, 0:w]
    rgba = np.empty((h, w, 4))
    rgba[..., 0] = x / (w - 1)
    rgba[..., 1] = rng.uniform(0, 1, (h, w))
    rgba[..., 2] = 0.5 + 0.5 * np.sin(x + 2 * y)
    rgba[..., 3] = np.clip((x + y) / (w + h - 4) + rng.uniform(-0.1, 0.1, (h, w)), 0, 1)
    rgba[:2, :2, 3] = 0.0
    rgba[-2:, -2:, 3] = 1.0
    return rgba


class ImageSet:
    """The images of one render, made and loaded after `grid_scene` (which resets the file),
    by key, once each."""

    def __init__(self, tmp):
        self.tmp, self.loaded = tmp, {}

    def get(self, key):
        if key in self.loaded:
            return self.loaded[key]
        from PIL import Image
        kind, _, setting = key.partition(" ")
        rgba = test_rgba()
        if kind == "rgb8":  # a bigger 8-bit RGB picture, random texels
            rng = np.random.default_rng(3)
            px = (rng.uniform(0, 1, (10, 10, 3)) * 255 + 0.5).astype(np.uint8)
            path = self.tmp / "rgb8.png"
            Image.fromarray(px).save(path)
        elif kind in ("rgba8", "packed"):
            path = self.tmp / f"{kind}.png"
            Image.fromarray((rgba * 255 + 0.5).astype(np.uint8), "RGBA").save(path)
        elif kind == "png16":
            path = self.tmp / "png16.png"
            write_png16(path, rgba)
        else:  # float files Blender writes: EXR (half and full float) and Radiance .hdr
            img = bpy.data.images.new(kind, rgba.shape[1], rgba.shape[0], alpha=True, float_buffer=True)
            img.colorspace_settings.name = "Linear Rec.709"  # written as they are
            hdr = rgba.copy()
            hdr[..., :3] = hdr[..., :3] ** 2 * 3.0  # values above 1
            if kind == "hdr":
                hdr[..., 3] = 1.0
            img.pixels = hdr[::-1].ravel()  # bpy rows bottom first
            path = self.tmp / f"{kind}.{'hdr' if kind == 'hdr' else 'exr'}"
            img.filepath_raw = str(path)
            img.file_format = "HDR" if kind == "hdr" else "OPEN_EXR"
            bpy.context.scene.render.image_settings.exr_codec = "ZIP"
            img.save()
            bpy.data.images.remove(img)
        img = bpy.data.images.load(str(path), check_existing=False)
        mode, _, space = setting.partition(" ")
        if mode:
            img.alpha_mode = mode
        if space:
            img.colorspace_settings.name = space.replace("_", " ")
        elif kind in ("exr", "hdr"):
            img.colorspace_settings.name = "Linear Rec.709"
        if kind == "packed":
            img.pack()
            path.unlink()  # only the .blend has it now
        self.loaded[key] = img
        return img


def image_case_graph(images, key, show="color", interpolation="Linear", extension="REPEAT",
                     projection="FLAT", blend=0.0, coords="UV", span=(1.0, 0.0)):
    """An Image Texture of the picture `key` names, its vector `coords` scaled by span[0]
    and moved by span[1]; shown as `show`: its Color, its Alpha (grey), or "mix" (the
    Color over a dark blue by Alpha: both outputs used, Cycles then unpremultiplies)."""
    def build(nodes, links, coords_node):
        tex = nodes.new("ShaderNodeTexImage")
        tex.image = images.get(key)
        tex.interpolation, tex.extension, tex.projection = interpolation, extension, projection
        tex.projection_blend = blend
        v = nodes.new("ShaderNodeVectorMath")
        v.operation = "MULTIPLY_ADD"
        links.new(coords_node.outputs[coords], v.inputs[0])
        v.inputs[1].default_value = (span[0],) * 3
        v.inputs[2].default_value = (span[1], span[1], 0.0 if coords == "UV" else span[1])
        links.new(v.outputs[0], tex.inputs["Vector"])
        if show == "alpha":
            return tex.outputs["Alpha"]
        if show == "color":
            return tex.outputs["Color"]
        mix = nodes.new("ShaderNodeMix")
        mix.data_type = "RGBA"
        links.new(tex.outputs["Alpha"], mix.inputs[0])
        mix.inputs[6].default_value = (0.05, 0.1, 0.3, 1.0)
        links.new(tex.outputs["Color"], mix.inputs[7])
        return mix.outputs[2]
    return build


def uv_sphere(cell):
    """Turns a grid cell into a smooth UV sphere of radius 0.4 (its mesh: object space is
    world space moved, for both renderers)."""
    import bmesh
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=48, v_segments=24, radius=0.4)
    for f in bm.faces:
        f.smooth = True
    mesh = bpy.data.meshes.new(f"sphere-{cell.name}")
    bm.to_mesh(mesh)
    bm.free()
    cell.data = mesh


IMAGE_INTERPOLATIONS = [(i, e) for i in ("Closest", "Linear", "Cubic", "Smart")
                        for e in ("REPEAT", "EXTEND", "CLIP", "MIRROR")]
IMAGE_PROJECTIONS = [("FLAT", 0.0), ("BOX", 0.0), ("BOX", 0.3), ("BOX", 1.0), ("SPHERE", 0.0), ("TUBE", 0.0)]
# (image key, what is shown): alpha modes, colour spaces and files.
IMAGE_ALPHA_CASES = [
    ("rgba8 STRAIGHT", "color"), ("rgba8 STRAIGHT", "alpha"), ("rgba8 STRAIGHT", "mix"),
    ("rgba8 PREMUL", "color"), ("rgba8 PREMUL", "mix"), ("rgba8 CHANNEL_PACKED", "mix"),
    ("rgba8 NONE", "mix"), ("rgba8 STRAIGHT Non-Color", "mix"), ("rgba8 STRAIGHT Linear_Rec.709", "color"),
    ("rgba8 STRAIGHT Linear_Rec.709", "mix"), ("packed", "mix"),
]
IMAGE_FILE_CASES = [
    ("png16", "color"), ("png16", "mix"), ("png16 STRAIGHT Non-Color", "mix"), ("exr", "color"),
    ("exr", "mix"), ("exr STRAIGHT", "mix"), ("exr CHANNEL_PACKED", "mix"), ("hdr", "color"),
    ("exr PREMUL sRGB", "color"),
]


def image_cases(kind, images):
    if kind == "interpolation":
        # a small picture magnified, its vector past [0, 1] on every side
        names = [f"{i} {e}" for i, e in IMAGE_INTERPOLATIONS]
        builds = [image_case_graph(images, "rgb8", interpolation=i, extension=e, span=(1.6, -0.3))
                  for i, e in IMAGE_INTERPOLATIONS]
        return names, builds
    if kind == "projection":
        names = [f"{p} {b}" for p, b in IMAGE_PROJECTIONS]
        builds = []
        for p, b in IMAGE_PROJECTIONS:
            build = image_case_graph(images, "rgb8", projection=p, blend=b, coords="Generated")
            build.prepare = uv_sphere
            builds.append(build)
        return names, builds
    cases = IMAGE_ALPHA_CASES if kind == "alpha" else IMAGE_FILE_CASES
    return ([f"{k} {s}" for k, s in cases], [image_case_graph(images, k, show=s) for k, s in cases])


def cell_errors(cycles, ours, names, cols):
    """Per cell: the largest and the mean per-pixel difference inside it."""
    rows = cycles.shape[0] // SIZE
    inner = slice(SIZE // 2 - 14, SIZE // 2 + 14)
    out = {}
    for k, name in enumerate(names):
        y, x = k // cols, k % cols
        cell = np.s_[(rows - 1 - y) * SIZE:(rows - y) * SIZE, x * SIZE:(x + 1) * SIZE]
        diff = np.abs(cycles[cell][inner, inner] - ours[cell][inner, inner]).max(axis=2)
        out[name] = (float(diff.max()), float(diff.mean()))
    return out


@pytest.mark.parametrize("kind", ["interpolation", "projection", "alpha", "files"])
def test_image_texture_matches_cycles(raytracer, tmp_path, kind):
    """Image Texture against Cycles: every interpolation with every extension (a small
    picture magnified, looked up past its edges), every projection (on spheres, Box with
    three blends), the alpha modes and the Alpha output, the colour spaces, a packed image,
    and the high-bit-depth files (16-bit PNG, half-float EXR, Radiance .hdr)."""
    images = ImageSet(tmp_path)
    names, builds = image_cases(kind, images)
    cycles, ours, text, cols = render_both(raytracer, tmp_path, names, builds)
    assert text.count("material_nodes") == len(names)
    for name, (worst, mean) in cell_errors(cycles, ours, names, cols).items():
        print(f"{kind}: {name}: max {worst:.2e} mean {mean:.2e}")
    check_cells(cycles, ours, names, cols)
