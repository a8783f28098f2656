"""A small pure-Python reader of the scene format, for the exporter's tests.

It follows docs/scene-format.md: sections with counts, entries starting at ``name``,
N-line blocks (``points n``, ``vertices n``, ``normals n``, ``uvs n``, ``faces n``,
``material_bsdf_<kind> n``) and 4-line matrices (``matrix``, ``matrix_t0``, ``matrix_t1``).
"""

SECTIONS = ("SCENE_SETTINGS", "CAMERAS", "LIGHTS", "SPHERES", "CUBES", "PLANES", "TORUSES",
            "CYLINDERS", "CONES", "MESHES")
MATRIX_KEYS = ("matrix", "matrix_t0", "matrix_t1", "object_matrix")
LOBE_KINDS = ("diffuse", "glossy", "glass", "refraction", "transparent", "emission",
              "principled")
COUNTED_BLOCKS = ("points", "vertices", "normals", "uvs", "faces", "face_uvs", "colors") + tuple(
    f"material_bsdf_{k}" for k in LOBE_KINDS)
TEXT_KEYS = ("name", "view_transform", "look", "material_texture", "material_bump_map",
             "material_name", "material_texture_colorspace", "material_bump_colorspace", "obj",
             "motion_blur_position", "color_names", "color_default")


class SceneFile:
    def __init__(self):
        self.format = None
        self.settings = {}
        self.sections = {}  # name -> list of entries (dict key -> value)
        self.counts = {}

    def entries(self, section):
        return self.sections.get(section, [])

    def by_name(self, section):
        return {e["name"]: e for e in self.entries(section)}


def _value(key, tokens):
    if key in TEXT_KEYS:
        return " ".join(tokens)
    out = []
    for t in tokens:
        try:
            out.append(int(t) if t.lstrip("-").isdigit() else float(t))
        except ValueError:
            out.append(t)
    return out[0] if len(out) == 1 else out


def _row(line):
    vals = []
    for t in line.split():
        try:
            vals.append(int(t) if t.lstrip("-").isdigit() else float(t))
        except ValueError:
            vals.append(t)
    return vals


def parse(text):
    scene = SceneFile()
    lines = [l.strip() for l in text.splitlines()]
    i, section, entry = 0, None, None
    if lines and lines[0].startswith("FORMAT"):
        scene.format = lines[0].split()[1:]
        i = 1
    while i < len(lines):
        line = lines[i]
        i += 1
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        head = parts[0]
        if head in SECTIONS:
            if head in scene.sections:
                raise ValueError(f"section {head} given twice")
            section = head
            scene.sections[head] = []
            scene.counts[head] = int(parts[1]) if len(parts) > 1 else None
            entry = scene.settings if head == "SCENE_SETTINGS" else None
            continue
        if section is None:
            raise ValueError(f"line {i}: key outside a section: {line}")
        if head == "name" and section != "SCENE_SETTINGS":
            entry = {}
            scene.sections[section].append(entry)
        if entry is None:
            raise ValueError(f"line {i}: key before the first name: {line}")
        if head in MATRIX_KEYS:
            entry[head] = [_row(lines[i + k]) for k in range(4)]
            i += 4
        elif head in COUNTED_BLOCKS and len(parts) == 2:
            n = int(parts[1])
            entry[head] = [_row(lines[i + k]) for k in range(n)]
            i += n
        else:
            if head in entry and head != "name":
                raise ValueError(f"line {i}: key {head} given twice")
            entry[head] = _value(head, line.split(None, 1)[1].split() if head not in TEXT_KEYS
                                 else [line.split(None, 1)[1] if len(parts) > 1 else ""])
    for name, count in scene.counts.items():
        if count is not None and count != len(scene.sections[name]):
            raise ValueError(f"section {name}: count {count} but {len(scene.sections[name])} "
                             "entries")
    return scene


def lobes(entry):
    """[(KIND, row), ...] over the entry's material_bsdf_* blocks, in block order."""
    out = []
    for kind in LOBE_KINDS:
        for row in entry.get(f"material_bsdf_{kind}", []):
            out.append((kind.upper(), row))
    return out


def read(path):
    with open(path, encoding="utf-8") as f:
        return parse(f.read())
