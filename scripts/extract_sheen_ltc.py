"""Writes src/material/sheen_ltc.in: Cycles' table of linearly transformed cosines for the
microfiber sheen of Zeltner, Burley and Chiang (2022), `table_sheen_ltc[3072]` of
intern/cycles/scene/shader.tables (Apache-2.0, Blender Foundation), as compiled into the bpy
module that the test venv installs. The table is fitted data, not derivable here; reading it
from Blender's own binary keeps it bit-exact. It is found by its second row, whose first
six entries are unique in the binary, and checked against entries quoted from the source.

    .venv/bin/python scripts/extract_sheen_ltc.py
"""
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    import importlib.util

    # The module's binary, found without importing it (that would start Blender).
    binary = pathlib.Path(importlib.util.find_spec("bpy").origin).read_bytes()
    row1 = np.array([0.01941, 0.01741, 0.04610, 0.10367, 0.06244, 0.23927], np.float32)
    at = binary.find(row1.tobytes())
    if at < 0 or binary.count(row1.tobytes()) != 1:
        sys.exit("table_sheen_ltc not found (exactly once) in bpy's binary")
    start = at - 32 * 4
    t = np.frombuffer(binary[start:start + 3072 * 4], np.float32)
    # Entries of the source: row 0 starts 0.01415, 0 ...; row 20 starts 0.35603, 0.39159.
    assert t[0] == np.float32(0.01415) and t[1] == 0.0
    assert t[20 * 32] == np.float32(0.35603) and t[20 * 32 + 1] == np.float32(0.39159)
    lines = [
        "// Cycles' sheen LTC table (`table_sheen_ltc`, intern/cycles/scene/shader.tables,",
        "// Apache-2.0, Blender Foundation): three 32x32 tables, the LTC's `a`, its `b` and the",
        "// albedo, rows of roughness i/31, each 32 values of cos θo = j/31. Extracted from the",
        "// bpy binary by scripts/extract_sheen_ltc.py.",
        "[",
    ]
    for r in range(0, 3072, 8):
        lines.append("    " + " ".join(f"{float(x):.5f}," for x in t[r:r + 8]))
    lines.append("]")
    out = ROOT / "src/material/sheen_ltc.in"
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


main()
