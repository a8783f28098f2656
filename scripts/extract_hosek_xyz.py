"""Writes src/material/nodes/sky/hosek_xyz.in and hosek_xyz_rad.in: Hosek and Wilkie's
fitted XYZ sky-model datasets (`datasetXYZ1..3`, 1080 doubles each, and `datasetXYZRad1..3`,
120 each) of intern/sky/source/sky_hosek_data.h (BSD-3-Clause, Lukas Hosek and Alexander
Wilkie), as compiled into the bpy module that the test venv installs. The data is fitted,
not derivable; reading it from Blender's own binary keeps it bit-exact. Each array is found
by entries quoted from the source (its first ones, or for datasetXYZ3 its last ones), and
datasetXYZRad2, which has no quote here, by the layout the others show: the compiler keeps
the six arrays back to back in reverse order (Rad3, XYZ3, Rad2, XYZ2, Rad1, XYZ1).

    .venv/bin/python scripts/extract_hosek_xyz.py
"""
import importlib.util
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "src/material/nodes/sky"

# Entries of sky_hosek_data.h.
XYZ1_FIRST = [-1.117001e+000, -1.867262e-001, -1.113505e+001, 1.259865e+001, -3.937339e-002,
              1.167571e+000, 7.100686e-003, 3.592678e+000, 6.083296e-001]
XYZ2_FIRST = [-1.127942e+000, -1.905548e-001, -1.252356e+001, 1.375799e+001, -3.624732e-002,
              1.055453e+000, 1.385036e-002, 4.176970e+000, 5.928345e-001]
XYZ3_LAST = [-9.863181e-001, -1.803364e-001, 5.810824e-001, 4.580570e+000, -3.863454e+000,
             5.328174e-001, 2.272821e-001, 1.771114e+000, 6.791814e-001]
RAD1_FIRST = [1.560219e+000, 1.417388e+000, 1.206927e+000, 1.091949e+001, 5.931416e+000, 7.304788e+000]
RAD1_LAST = [8.574294e-001, 1.865155e+000, -2.364707e+000, 4.337793e+000, 5.092831e+001, 2.523432e+001]
RAD3_FIRST = [1.168084e+000, 2.156455e+000, -3.980314e+000, 1.989302e+001, 1.328335e+001, 1.435621e+001]
RAD3_LAST = [8.640731e-001, 9.858301e-001, 1.854956e+000, -6.798097e+000, 5.936468e+001, 3.110255e+001]

XYZ = 2 * 10 * 6 * 9
RAD = 2 * 10 * 6


def find(binary, values):
    key = np.array(values, np.float64).tobytes()
    if binary.count(key) != 1:
        sys.exit(f"entries {values[:2]}... not found exactly once in bpy's binary")
    return binary.find(key)


def read(binary, at, n):
    return np.frombuffer(binary[at:at + 8 * n], np.float64)


def write(name, comment, arrays):
    lines = [f"// {line}" for line in comment] + ["["]
    for a in arrays:
        lines.append("    [")
        for r in range(0, len(a), 9):
            lines.append("        " + " ".join(f"{float(x)!r}," for x in a[r:r + 9]))
        lines.append("    ],")
    lines.append("]")
    (OUT / name).write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT / name}")


def main():
    # The module's binary, found without importing it (that would start Blender).
    binary = pathlib.Path(importlib.util.find_spec("bpy").origin).read_bytes()
    xyz1 = find(binary, XYZ1_FIRST)
    xyz2 = find(binary, XYZ2_FIRST)
    xyz3 = find(binary, XYZ3_LAST) - 8 * (XYZ - 9)
    rad1 = find(binary, RAD1_FIRST)
    rad3 = find(binary, RAD3_FIRST)
    # The layout, from the arrays found by their own entries.
    assert rad1 == xyz2 + 8 * XYZ and xyz1 == rad1 + 8 * RAD, "unexpected layout"
    assert xyz3 == rad3 + 8 * RAD, "unexpected layout"
    rad2 = xyz3 + 8 * XYZ
    assert rad2 + 8 * RAD == xyz2, "datasetXYZRad2 does not fill the gap before datasetXYZ2"
    datasets = [read(binary, at, XYZ) for at in (xyz1, xyz2, xyz3)]
    radiances = [read(binary, at, RAD) for at in (rad1, rad2, rad3)]
    assert list(radiances[0][-6:]) == RAD1_LAST and list(radiances[2][-6:]) == RAD3_LAST
    for a in datasets + radiances:
        assert np.all(np.isfinite(a)) and np.abs(a).max() < 100, "not a dataset"
    source = "intern/sky/source/sky_hosek_data.h (BSD-3-Clause, Lukas Hosek and Alexander Wilkie)"
    write("hosek_xyz.in", [
        "Hosek and Wilkie's XYZ sky datasets datasetXYZ1..3 of",
        f"{source}:",
        "per albedo (0, 1), per turbidity (1..10), six Bezier control points of nine",
        "coefficients. Read from the bpy binary by scripts/extract_hosek_xyz.py.",
    ], datasets)
    write("hosek_xyz_rad.in", [
        "Hosek and Wilkie's XYZ radiance datasets datasetXYZRad1..3 of",
        f"{source}:",
        "per albedo (0, 1), per turbidity (1..10), six Bezier control points. Read from the",
        "bpy binary by scripts/extract_hosek_xyz.py.",
    ], radiances)


main()
