"""Export state shared by the converters: options, output lines, warnings.

The converters never write files or print; they append lines to an
:class:`ExportContext` and report problems through :meth:`ExportContext.warn`.
The caller (operator or CLI) decides what to do with both.
"""
import math
import numbers
import re
from dataclasses import dataclass, field

FORMAT_LINE = "FORMAT raytracer 1"


@dataclass
class ExportOptions:
    """What the user chose in the export dialog or on the command line."""

    selection_only: bool = False
    apply_modifiers: bool = True
    copy_textures: bool = False
    frame: int | None = None  # None = the scene's current frame
    # "analytic": a mesh that is exactly a named primitive becomes that analytic shape (the
    # seed's format); "mesh": every mesh is exported as the triangles Blender renders.
    primitives: str = "mesh"


@dataclass
class ExportWarning:
    """One problem found while converting; it names what it is about."""

    message: str
    object: str | None = None
    material: str | None = None
    node: str | None = None
    world: str | None = None

    def __str__(self):
        parts = []
        if self.world is not None:
            parts.append(f"world '{self.world}'")
        if self.object is not None:
            parts.append(f"object '{self.object}'")
        if self.material is not None:
            parts.append(f"material '{self.material}'")
        if self.node is not None:
            parts.append(f"node '{self.node}'")
        where = ", ".join(parts)
        return f"warning: {where}: {self.message}" if where else f"warning: {self.message}"


def _kind(warning):
    """What makes two warnings the same problem: the message with names and numbers taken
    out, so that 240 meshes that are not cubes make one kind."""
    text = re.sub(r"'[^']*'", "''", warning.message)
    return re.sub(r"\d+(\.\d+)?(e-?\d+)?", "N", text)


def _subject(warning):
    return warning.object or warning.material or warning.world or warning.node or "?"


def summarize(warnings, names=3):
    """One line per kind of problem: the first warning of the kind in full, then how many
    more there are and a few of the objects they are about (``--verbose`` lists each)."""
    kinds = {}
    for w in warnings:
        kinds.setdefault(_kind(w), []).append(w)
    lines = []
    for group in kinds.values():
        line = str(group[0])
        if len(group) > 1:
            others = list(dict.fromkeys(_subject(w) for w in group[1:]))
            shown = ", ".join(f"'{n}'" for n in others[:names])
            more = len(group) - 1 - min(names, len(others))
            tail = f" and {more} more" if more > 0 else ""
            line += f" [{len(group)} times; also {shown}{tail}]"
        lines.append(line)
    return lines


@dataclass
class ExportContext:
    """Accumulates the output of one export.

    ``scene_dir``/``blend_dir`` are used to resolve and copy texture files;
    ``textures`` maps a resolved source path to the name written in the file.
    """

    options: ExportOptions
    out_path: str
    blend_dir: str = ""
    lines: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    textures: dict = field(default_factory=dict)
    _warned: set = field(default_factory=set)

    # ---- warnings ----
    def warn(self, message, *, object=None, material=None, node=None, world=None):
        w = ExportWarning(message, object, material, node, world)
        key = str(w)
        if key not in self._warned:  # one line per distinct problem
            self._warned.add(key)
            self.warnings.append(w)
        return w

    def sub(self):
        """A context for one entry: its own lines, this context's warnings and textures."""
        return ExportContext(self.options, self.out_path, self.blend_dir, lines=[],
                             warnings=self.warnings, textures=self.textures,
                             _warned=self._warned)

    # ---- output ----
    def line(self, key, *values):
        """Append ``key v1 v2 ...``; floats are printed as Python prints them."""
        if values:
            self.lines.append(key + " " + " ".join(fmt(v) for v in values))
        else:
            self.lines.append(key)

    def text(self, key, value):
        """Append a text value (rest of the line)."""
        self.lines.append(f"{key} {value}")

    def matrix(self, key, m):
        """Append ``key`` and four rows of a 4x4 matrix, row-major."""
        self.lines.append(key)
        for row in range(4):
            self.lines.append(" ".join(fmt(float(m[row][col])) for col in range(4)))

    def block(self, key, rows):
        """Append ``key n`` then one line per row (a sequence of values)."""
        self.lines.append(f"{key} {len(rows)}")
        for row in rows:
            self.lines.append(" ".join(fmt(v) for v in row))

    def array_block(self, key, array):
        """Like :meth:`block` for a 2-D numpy array of floats or integers (fast path)."""
        import numpy as np

        array = np.asarray(array)
        self.lines.append(f"{key} {len(array)}")
        if array.dtype.kind in "iu":
            self.lines.extend(" ".join(map(str, row)) for row in array.tolist())
            return
        array = np.where(np.isfinite(array), array, 0.0).astype(np.float64)
        self.lines.extend(" ".join(map(repr, row)) for row in array.tolist())

    def result(self):
        return "\n".join(self.lines) + "\n"


def fmt(v):
    """Format one value: bools as 0/1, ints as ints, floats via repr (no NaN/inf)."""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, str):
        return v
    f = float(v)
    if not math.isfinite(f):
        f = 0.0
    return repr(f)
