"""Material keys: the node tree flattened into a weighted list of BSDF lobes.

``convert_material`` walks the active Material Output's Surface input. Mix Shader and
Add Shader nodes with constant factors are flattened, so the result is a list of leaf
lobes with weights (written as ``material_bsdf_<kind>`` blocks) that reproduces the tree
exactly. The seed's Whitted keys are then derived from the lobes (``whitted_keys``);
docs/exporter.md gives the formulas.
"""
from dataclasses import dataclass, field

from . import compat, nodes
from .sockets import MissingSocket, follow, inp_get
from .textures import MISSING_COLOR, Missing, Texture, checker_texture, image_texture

DEFAULT_DIFFUSE = (0.8, 0.8, 0.8)  # Cycles' surface for objects without a material
SHARP_ROUGHNESS = 1e-3
ROUGH_REFLECTIVITY = 0.15  # the seed's mirror weight per unit of rough glossy


@dataclass
class Lobe:
    """One leaf BSDF with its weight in the flattened Mix/Add tree."""

    kind: str
    weight: float
    color: tuple = (0.8, 0.8, 0.8)
    roughness: float = 0.0
    ior: float = 1.5
    strength: float = 1.0
    principled: dict = field(default_factory=dict)
    textured: bool = False  # the colour is a tint on the material's texture

    def row(self):
        """The values of this lobe's row in its ``material_bsdf_<kind>`` block."""
        k, w, c, t = self.kind, self.weight, tuple(self.color), self.textured
        if k in ("DIFFUSE", "GLOSSY"):
            return (w, *c, self.roughness, t)
        if k in ("GLASS", "REFRACTION"):
            return (w, *c, self.roughness, self.ior, t)
        if k == "EMISSION":
            return (w, *c, self.strength, t)
        if k == "TRANSPARENT":
            return (w, *c, t)
        p = self.principled
        return (w, *c, p["metallic"], self.roughness, self.ior, p["transmission"],
                p["specular_ior_level"], p["coat_weight"], p["coat_roughness"], p["coat_ior"],
                *p["emission"], p["emission_strength"], p["alpha"], t)


# Lobe kinds in the order their blocks are written, and each row's width.
LOBE_BLOCKS = (("DIFFUSE", 6), ("GLOSSY", 6), ("GLASS", 7), ("REFRACTION", 7),
               ("TRANSPARENT", 5), ("EMISSION", 6), ("PRINCIPLED", 18))


@dataclass
class MaterialDesc:
    name: str | None
    lobes: list = field(default_factory=list)
    texture: Texture | None = None
    bump: dict | None = None
    # The lines of a surface graph (material_nodes with Output surface=...), when the lobes
    # cannot say the material exactly; the lobes then only give the Whitted keys.
    graph: list | None = None


class MaterialContext:
    """Converter state for one material: where warnings point."""

    def __init__(self, ctx, object_name, material_name):
        self.ctx = ctx
        self.object = object_name
        self.material = material_name
        self.desc = MaterialDesc(material_name)

        self.read = {}  # node name -> (node, identifiers of the inputs the converters read)

    def warn(self, message, node=None):
        self.ctx.warn(message, object=self.object, material=self.material,
                      node=node.name if node is not None else None)

    def input(self, node, identifier):
        """``node``'s input socket ``identifier``, noted as read by a converter."""
        sock = self.input_get(node, identifier)
        if sock is None:
            raise MissingSocket(node, identifier)
        return sock

    def input_get(self, node, identifier):
        """Like :meth:`input`, None when the node has no such socket."""
        self.read.setdefault(node.name, (node, set()))[1].add(identifier)
        return inp_get(node, identifier)

    def warn_unread_links(self):
        """One warning per linked input that no converter read: what feeds it is dropped."""
        for node, read in self.read.values():
            for sock in node.inputs:
                if not sock.enabled or sock.identifier in read:
                    continue
                src, _ = follow(sock)
                if src is not None:
                    self.warn(f"{src.bl_idname} connected to {node.name}.{sock.name} is not "
                              "exported; that input is left at its default", src)


# ---- value inputs ----

def eval_float(mctx, socket):
    node, out = follow(socket)
    if node is None:
        return float(socket.default_value)
    if node.bl_idname == "ShaderNodeValue":
        return float(out.default_value)
    mctx.warn(f"{node.bl_idname} connected to {socket.node.name}.{socket.name} cannot be "
              f"exported; using the socket's value {socket.default_value:g}", node)
    return float(socket.default_value)


def eval_color(mctx, socket):
    """(rgb, texture or None). A textured colour returns the texture's tint as rgb."""
    node, out = follow(socket)
    default = tuple(socket.default_value)[:3]
    if node is None:
        return default, None
    if nodes.wanted(socket):
        return (1.0, 1.0, 1.0), Texture("NODES", node.name, nodes=nodes.GraphWriter(mctx).write(socket))
    idname = node.bl_idname
    if idname == "ShaderNodeTexImage":
        if out.name != "Color":
            mctx.warn(f"Image Texture output {out.name} used as a colour", node)
        tex = image_texture(mctx, node)
        if tex is Missing:
            return MISSING_COLOR, None
        return (1.0, 1.0, 1.0), tex
    if idname == "ShaderNodeTexChecker":
        tex = checker_texture(mctx, node)
        return (1.0, 1.0, 1.0), tex
    if idname == "ShaderNodeRGB":
        return tuple(out.default_value)[:3], None
    if idname in ("ShaderNodeMixRGB", "ShaderNodeMix"):
        return _eval_mix_color(mctx, node, default)
    if idname == "ShaderNodeValToRGB":
        elements = node.color_ramp.elements
        avg = tuple(sum(e.color[i] for e in elements) / len(elements) for i in range(3))
        mctx.warn(f"ColorRamp is not supported; using the average colour of its stops "
                  f"({avg[0]:.3g}, {avg[1]:.3g}, {avg[2]:.3g})", node)
        return avg, None
    mctx.warn(f"{idname} is not supported; using {socket.node.name}.{socket.name}'s value "
              f"({default[0]:.3g}, {default[1]:.3g}, {default[2]:.3g})", node)
    return default, None


def _eval_mix_color(mctx, node, default):
    if node.bl_idname == "ShaderNodeMix":
        if node.data_type != "RGBA":
            mctx.warn(f"Mix node of type {node.data_type} used as a colour", node)
            return default, None
        fac_s, a_s, b_s = (mctx.input(node, "Factor_Float"), mctx.input(node, "A_Color"),
                           mctx.input(node, "B_Color"))
    else:
        fac_s, a_s, b_s = mctx.input(node, "Fac"), mctx.input(node, "Color1"), mctx.input(node, "Color2")
    fac = min(max(eval_float(mctx, fac_s), 0.0), 1.0)
    (a, ta), (b, tb) = eval_color(mctx, a_s), eval_color(mctx, b_s)
    blend = node.blend_type
    if ta is not None and tb is not None:
        mctx.warn("mixing two textures is not supported; using the first", node)
        tb = None
    tex = ta or tb
    if blend == "MULTIPLY":
        # A·(1 − f + f·B): with the texture as A the tint is exact; as B only for f = 1.
        if tb is not None and fac < 1.0:
            mctx.warn("a texture in the second input of MULTIPLY at a factor below 1 is "
                      "exported as texture × first colour", node)
            rgb = a
        else:
            rgb = tuple(x * (1.0 - fac + fac * y) for x, y in zip(a, b))
    elif blend == "MIX":
        if tex is not None and 0.0 < fac < 1.0:
            mctx.warn("a texture mixed with a colour at a partial factor is exported as "
                      "the texture alone", node)
            rgb = a if ta is not None else b
        else:
            rgb = tuple(x + fac * (y - x) for x, y in zip(a, b))
            if tex is not None and (fac == 0.0) != (ta is not None):
                tex = None  # the texture's side has weight 0
    elif blend == "ADD" and tex is None:
        rgb = tuple(x + fac * y for x, y in zip(a, b))
    else:
        mctx.warn(f"colour mix blend type {blend} is not supported; treated as MIX", node)
        rgb = tuple(x + fac * (y - x) for x, y in zip(a, b))
    if tex is not None:
        tex.tint = tuple(rgb)
    return rgb, tex


# ---- surface shaders ----

def _color_input(mctx, node, name, lobe_index):
    rgb, tex = eval_color(mctx, mctx.input(node, name))
    if tex is not None:
        desc = mctx.desc
        if desc.texture is None:
            desc.texture = tex
        elif (desc.texture.node != tex.node):
            mctx.warn("only one colour texture per material is exported; this one is "
                      "replaced by its fallback colour", node)
            return tex.fallback_color()
        desc.texture.lobes.append(lobe_index)
    return rgb


def _normal_input(mctx, node):
    sock = mctx.input_get(node, "Normal")
    if sock is None:
        return
    src, _ = follow(sock)
    if src is None:
        return
    if src.bl_idname != "ShaderNodeBump":
        mctx.warn(f"{src.bl_idname} connected to Normal is not supported; ignored", src)
        return
    if mctx.desc.bump is not None:
        return
    height_node, _ = follow(mctx.input(src, "Height"))
    if height_node is None:
        return  # an unlinked Height is flat: the bump does nothing
    if height_node.bl_idname != "ShaderNodeTexImage":
        mctx.warn(f"{height_node.bl_idname} as Bump height is not supported (only an Image "
                  "Texture is); bump ignored", height_node)
        return
    tex = image_texture(mctx, height_node)
    if tex is None or tex is Missing:  # a missing height image is flat magenta: no bump
        return
    if tex.coordinates != "UV" or tex.scale != (1.0, 1.0, 1.0) or tex.location != (0.0, 0.0, 0.0):
        mctx.warn("bump image mapping other than plain UV is not exported", height_node)
    if mctx.input(src, "Normal").is_linked:
        mctx.warn("Bump node's Normal input is ignored", src)
    mctx.desc.bump = dict(path=tex.path, strength=eval_float(mctx, mctx.input(src, "Strength")),
                          distance=eval_float(mctx, mctx.input(src, "Distance")),
                          invert=bool(src.invert), colorspace=tex.colorspace, node=src.name)


def flatten(mctx, socket, weight, lobes):
    """Append the leaf lobes behind a shader socket, scaled by ``weight``."""
    node, _ = follow(socket)
    if node is None or weight == 0.0:
        return
    idname = node.bl_idname
    if idname == "ShaderNodeMixShader":
        fac = eval_float(mctx, mctx.input(node, "Fac"))
        fac = min(max(fac, 0.0), 1.0)
        flatten(mctx, mctx.input(node, "Shader"), weight * (1.0 - fac), lobes)
        flatten(mctx, mctx.input(node, "Shader_001"), weight * fac, lobes)
        return
    if idname == "ShaderNodeAddShader":
        flatten(mctx, mctx.input(node, "Shader"), weight, lobes)
        flatten(mctx, mctx.input(node, "Shader_001"), weight, lobes)
        return
    converter = LEAF_CONVERTERS.get(idname)
    if converter is None:
        mctx.warn(f"shader {idname} is not supported; replaced by a grey diffuse", node)
        lobes.append(Lobe("DIFFUSE", weight, DEFAULT_DIFFUSE, 0.0))
        return
    if getattr(node, "distribution", "MULTI_GGX") != "MULTI_GGX":
        # The rows are Multiscatter GGX; the node graph carries the others.
        mctx.warn(f"{node.name}'s distribution {node.distribution} is rendered as multiscatter GGX",
                  node)
    lobe = converter(mctx, node, weight, len(lobes))
    tex = mctx.desc.texture
    lobe.textured = tex is not None and len(lobes) in tex.lobes
    _normal_input(mctx, node)
    lobes.append(lobe)


def _diffuse(mctx, node, w, i):
    return Lobe("DIFFUSE", w, _color_input(mctx, node, "Color", i),
                eval_float(mctx, mctx.input(node, "Roughness")))


def _glossy(mctx, node, w, i):
    aniso = mctx.input_get(node, "Anisotropy")
    if aniso is not None and eval_float(mctx, aniso) != 0.0:
        mctx.warn("glossy anisotropy is not exported in the lobe rows", node)
    return Lobe("GLOSSY", w, _color_input(mctx, node, "Color", i),
                eval_float(mctx, mctx.input(node, "Roughness")))


def _warn_thin_film(mctx, node):
    """The rows carry no thin film (Cycles has none up to 0.1 nm); a linked thickness is an
    unread link, warned as such."""
    sock = inp_get(node, "Thin Film Thickness")
    if sock is not None and follow(sock)[0] is None and sock.default_value > 0.1:
        mctx.warn(f"{node.name}'s thin film is not exported in the lobe rows", node)


def _glass(kind):
    def convert(mctx, node, w, i):
        _warn_thin_film(mctx, node)
        return Lobe(kind, w, _color_input(mctx, node, "Color", i),
                    eval_float(mctx, mctx.input(node, "Roughness")),
                    eval_float(mctx, mctx.input(node, "IOR")))
    return convert


def _emission(mctx, node, w, i):
    return Lobe("EMISSION", w, _color_input(mctx, node, "Color", i),
                strength=eval_float(mctx, mctx.input(node, "Strength")))


def _transparent(mctx, node, w, i):
    return Lobe("TRANSPARENT", w, _color_input(mctx, node, "Color", i))


def _principled(mctx, node, w, i):
    f = lambda name: eval_float(mctx, mctx.input(node, name))  # noqa: E731
    emission_socket = mctx.input(node, "Emission Color")
    emission, emission_tex = eval_color(mctx, emission_socket)
    if emission_tex is not None:
        src, _ = follow(emission_socket)
        mctx.warn(f"{src.bl_idname} on Principled Emission Color is not exported; using white",
                  src)
    p = dict(metallic=f("Metallic"), transmission=f("Transmission Weight"),
             specular_ior_level=f("Specular IOR Level"), coat_weight=f("Coat Weight"),
             coat_roughness=f("Coat Roughness"), coat_ior=f("Coat IOR"),
             emission=tuple(emission), emission_strength=f("Emission Strength"),
             alpha=f("Alpha"))
    for name in ("Sheen Weight", "Anisotropic", "Diffuse Roughness"):
        if mctx.input_get(node, name) is not None and f(name) != 0.0:
            mctx.warn(f"Principled {name} is not exported in the lobe rows", node)
    nodes.warn_subsurface(mctx, node)
    for name in ("Coat Tint", "Specular Tint"):
        sock = mctx.input_get(node, name)
        src = follow(sock)[0] if sock is not None else None
        if src is not None:
            mctx.warn(f"{src.bl_idname} connected to {node.name}.{name} is not exported in the "
                      "lobe rows", src)
        elif sock is not None and tuple(sock.default_value)[:3] != (1, 1, 1):
            mctx.warn(f"Principled {name} is not exported in the lobe rows", node)
    _warn_thin_film(mctx, node)
    return Lobe("PRINCIPLED", w, _color_input(mctx, node, "Base Color", i),
                f("Roughness"), f("IOR"), principled=p)


LEAF_CONVERTERS = {
    "ShaderNodeBsdfDiffuse": _diffuse,
    "ShaderNodeBsdfAnisotropic": _glossy,
    "ShaderNodeBsdfGlossy": _glossy,
    "ShaderNodeBsdfGlass": _glass("GLASS"),
    "ShaderNodeBsdfRefraction": _glass("REFRACTION"),
    "ShaderNodeEmission": _emission,
    "ShaderNodeBsdfTransparent": _transparent,
    "ShaderNodeBsdfPrincipled": _principled,
}


def _active_output(tree):
    outputs = [n for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial"]
    for n in outputs:
        if n.is_active_output and n.target in ("ALL", "CYCLES"):
            return n
    for n in outputs:
        if n.target in ("ALL", "CYCLES"):
            return n
    return outputs[0] if outputs else None


def convert_material(ctx, object_name, material):
    """A MaterialDesc for ``material`` (None = the object has no material).

    Never raises on what a node tree holds: a node or socket the converters did not expect
    becomes one warning, and the material falls back to Cycles' grey default surface.
    """
    if material is None:
        return MaterialDesc(None, [Lobe("DIFFUSE", 1.0, DEFAULT_DIFFUSE, 0.0)])
    mctx = MaterialContext(ctx, object_name, material.name)
    try:
        _convert_tree(mctx, material)
        mctx.warn_unread_links()
    except Exception as exc:  # noqa: BLE001 - an unknown graph must not end the export
        mctx.warn(f"the node tree could not be converted ({type(exc).__name__}: {exc}); "
                  "using a grey diffuse surface")
        mctx.desc = MaterialDesc(material.name, [Lobe("DIFFUSE", 1.0, DEFAULT_DIFFUSE, 0.0)])
    return mctx.desc


def _convert_tree(mctx, material):
    tree = compat.node_tree(material)
    if tree is None:
        mctx.desc.lobes = [Lobe("DIFFUSE", 1.0, tuple(material.diffuse_color)[:3], 0.0)]
        return
    output = _active_output(tree)
    if output is None:
        mctx.warn("no Material Output node; the surface is black")
        return
    displacement, _ = follow(mctx.input(output, "Displacement"))
    surface, _ = follow(mctx.input(output, "Surface"))
    volume, _ = follow(mctx.input(output, "Volume"))
    if volume is not None:
        if surface is None:
            # Cycles traces straight through the boundary of a volume-only material.
            mctx.warn(f"volume shader {volume.bl_idname} is not rendered (no volumes yet); "
                      "the object's boundary is left transparent", volume)
            mctx.desc.lobes = [Lobe("TRANSPARENT", 1.0, (1.0, 1.0, 1.0))]
            return
        mctx.warn(f"volume shader {volume.bl_idname} is not rendered (no volumes yet); "
                  "only the surface is exported", volume)
    surface = mctx.input(output, "Surface")
    trial = _TrialContext(mctx)
    lobes = []
    if displacement is not None:
        trial.warn("displacement is not exported", displacement)
    flatten(trial, surface, 1.0, lobes)
    trial.warn_unread_links()
    displacement_socket = mctx.input(output, "Displacement")
    if trial.warnings and nodes.surface_supported(surface, displacement_socket):
        # The lobes drop or approximate something: the graph is written when it drops less.
        graph_trial = _TrialContext(mctx)
        method = getattr(material, "displacement_method", "BUMP")
        graph = nodes.GraphWriter(graph_trial).write_surface(surface, displacement_socket, method)
        graph_trial.warn_unread_links()
        if len(graph_trial.warnings) < len(trial.warnings):
            for message, node in graph_trial.warnings:
                mctx.warn(message, node)
            mctx.desc.lobes = lobes
            mctx.desc.graph = graph
            return
    # The rows win: the trial's conversion is the export (its images already written), and
    # its warnings, unread links included, are reported in the order they were found.
    for message, node in trial.warnings:
        mctx.warn(message, node)
    trial.desc.lobes = lobes
    mctx.desc = trial.desc


class _TrialContext(MaterialContext):
    """A converter run that keeps its warnings instead of reporting them: whether the lobes
    say a material exactly."""

    def __init__(self, mctx):
        super().__init__(mctx.ctx, mctx.object, mctx.material)
        self.warnings = []

    def warn(self, message, node=None):
        self.warnings.append((message, node))


# ---- the seed's Whitted keys ----

def _wmean(pairs, default):
    total = sum(w for w, _ in pairs)
    if total <= 0.0:
        return default
    n = len(pairs[0][1])
    return tuple(sum(w * v[i] for w, v in pairs) / total for i in range(n))


def whitted_keys(desc):
    """Derive the seed dialect's material keys from the lobes (see docs/exporter.md)."""
    diffuse, specular, rough, reflect = [], [], [], 0.0
    transparency, ior, emission = 0.0, None, []
    for lobe in desc.lobes:
        w, c = lobe.weight, tuple(lobe.color)
        if lobe.kind == "DIFFUSE":
            diffuse.append((w, c))
        elif lobe.kind == "GLOSSY":
            specular.append((w, c))
            rough.append((w, (lobe.roughness,)))
            reflect += w * _mirror_factor(lobe.roughness)
        elif lobe.kind in ("GLASS", "REFRACTION"):
            transparency += w
            ior = lobe.ior if ior is None else ior
        elif lobe.kind == "TRANSPARENT":
            transparency += w  # straight through: no refraction
        elif lobe.kind == "EMISSION":
            emission.append((w * lobe.strength, c))
        elif lobe.kind == "PRINCIPLED":
            p = lobe.principled
            m, t = p["metallic"], p["transmission"]
            if m < 1.0 and t < 1.0:
                diffuse.append((w * (1.0 - m) * (1.0 - t), c))
            spec_color = tuple(1.0 + m * (x - 1.0) for x in c)
            specular.append((w, spec_color))
            rough.append((w, (lobe.roughness,)))
            reflect += w * m * _mirror_factor(lobe.roughness)
            if t > 0.0 and m < 1.0:
                transparency += w * t * (1.0 - m)
                ior = lobe.ior if ior is None else ior
            if p["alpha"] < 1.0:
                transparency += w * (1.0 - p["alpha"])  # alpha blends with straight-through
            if p["emission_strength"] > 0.0:
                emission.append((w * p["emission_strength"], p["emission"]))
    kd = _wmean(diffuse, (0.0, 0.0, 0.0))  # no material: convert_material gave a grey lobe
    if desc.texture is not None and any(i in desc.texture.lobes for i in
                                        range(len(desc.lobes))
                                        if desc.lobes[i].kind in ("DIFFUSE", "PRINCIPLED")):
        kd = (1.0, 1.0, 1.0)  # as the seed: the texture gives the colour
    keys = {"diffuse": kd, "specular": _wmean(specular, (1.0, 1.0, 1.0)),
            "ambient": tuple(0.1 * x for x in kd)}
    if rough:
        r = _wmean(rough, (0.0,))[0]
        keys["shininess"] = 120.0 * max(0.0, 1.0 - r) ** 2.5
        keys["glossiness"] = 1.0 - r
    else:
        keys["shininess"], keys["glossiness"] = 32.0, 0.0
    keys["reflectivity"] = min(reflect, 1.0)
    keys["transparency"] = min(transparency, 1.0)
    keys["refractive_index"] = ior if ior is not None else 1.0
    strength = sum(s for s, _ in emission)
    keys["emission"] = _wmean(emission, (0.0, 0.0, 0.0)) if strength > 0 else None
    keys["emission_strength"] = strength
    return keys


def _mirror_factor(roughness):
    return 1.0 if roughness < SHARP_ROUGHNESS else ROUGH_REFLECTIVITY


def write_material(ctx, desc):
    """Append the material keys of one object."""
    k = whitted_keys(desc)
    ctx.line("material_diffuse", *k["diffuse"])
    ctx.line("material_specular", *k["specular"])
    ctx.line("material_ambient", *k["ambient"])
    ctx.line("material_shininess", k["shininess"])
    ctx.line("material_glossiness", k["glossiness"])
    ctx.line("material_reflectivity", k["reflectivity"])
    ctx.line("material_transparency", k["transparency"])
    ctx.line("material_refractive_index", k["refractive_index"])
    if k["emission"] is not None:
        ctx.line("material_emission", *k["emission"])
        ctx.line("material_emission_strength", k["emission_strength"])
    tex = desc.texture
    if desc.graph is not None:
        ctx.lines.append(f"material_nodes {len(desc.graph)}")
        ctx.lines.extend(desc.graph)
    elif tex is not None and tex.kind == "NODES":
        ctx.lines.append(f"material_nodes {len(tex.nodes)}")
        ctx.lines.extend(tex.nodes)
        ctx.line("material_texture_tint", *tex.tint)
    elif tex is not None:
        if tex.kind == "IMAGE":
            ctx.text("material_texture", tex.path)
            ctx.text("material_texture_colorspace", tex.colorspace)
            ctx.line("material_texture_interpolation", tex.interpolation)
            ctx.line("material_texture_extension", tex.extension)
        else:
            ctx.line("material_checker_color1", *tex.color1)
            ctx.line("material_checker_color2", *tex.color2)
            ctx.line("material_checker_scale", tex.checker_scale)
        ctx.line("material_texture_tint", *tex.tint)
        ctx.line("material_texture_coordinates", tex.coordinates)
        ctx.line("material_texture_mapping_location", *tex.location)
        ctx.line("material_texture_mapping_rotation", *tex.rotation)
        ctx.line("material_texture_mapping_scale", *tex.scale)
    if desc.bump is not None:
        ctx.text("material_bump_map", desc.bump["path"])
        ctx.line("material_bump_strength", desc.bump["strength"])
        ctx.line("material_bump_distance", desc.bump["distance"])
        ctx.line("material_bump_invert", desc.bump["invert"])
        ctx.text("material_bump_colorspace", desc.bump["colorspace"])
    if desc.name is not None:
        ctx.text("material_name", desc.name)
    if desc.graph is not None:
        return  # the graph gives the lobes
    for kind, _width in LOBE_BLOCKS:
        rows = [lobe.row() for lobe in desc.lobes if lobe.kind == kind]
        if rows:
            ctx.block(f"material_bsdf_{kind.lower()}", rows)
    if not desc.lobes:  # a black surface: say so, rather than leave the lobes unknown
        ctx.block("material_bsdf_diffuse", [])
