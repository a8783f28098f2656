"""Writes src/material/thin_film_cmf.in and src/material/thin_film_xyz_to_rgb.in, what
Cycles 5.0 builds its thin-film sensitivity table (`thin_film_table`, ShaderManager::
compute_thin_film_table in intern/cycles/scene/shader.cpp) from:

- `table_thin_film_cmf[512][6]` of intern/cycles/scene/shader.tables (Apache-2.0, Blender
  Foundation): the real FFT of the CIE 1931 XYZ matching functions resampled over frequency
  (intern/cycles/doc/precompute/thin_film_table.py), rows of Re X, Re Y, Re Z, Im X, Im Y,
  Im Z. Read from the bpy binary that the test venv installs, so that it is Cycles' own
  floats bit for bit. It is found as the only place where three floats near 2.04 (the DC
  terms: the CMF integrals of about 106.9 nm over the frequency step π/60) are followed by
  three zeros, and checked against a transform of Wyman, Sloan and Shirley's analytic fit of
  the CMFs (2013), which must agree to a few percent of the DC term in every entry.
- the XYZ-to-scene-linear matrix Cycles passes it. With Blender's OCIO config (scene_linear
  = Linear Rec.709, aces_interchange = ACES2065-1) Cycles' init_xyz_transforms takes
  `aces_to_rgb · inverse(ACES_AP0_to_xyz_D65)`, where `aces_to_rgb` is OCIO's ACES2065-1 to
  Linear Rec.709 (the config's XYZ-D65 to Rec.709 matrix after OCIO's builtin
  ACES-AP0_to_CIE-XYZ-D65_BFD, Bradford-adapted from the AP0 primaries) and the second is
  Cycles' own six-digit copy of that builtin. Computed here in double, as OCIO does, and
  rounded to f32; the renderer applies it in f32 as Cycles does.

    .venv/bin/python scripts/extract_thin_film_table.py
"""
import pathlib
import re
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
SIZE = 512


def cycles_table():
    import importlib.util

    # The module's binary, found without importing it (that would start Blender).
    binary = pathlib.Path(importlib.util.find_spec("bpy").origin).read_bytes()
    zeros = np.zeros(3, np.float32).tobytes()
    found = []
    at = binary.find(zeros)
    np.seterr(invalid="ignore")  # most of the binary is not floats
    while at >= 0:
        if at % 4 == 0 and at >= 12:
            dc = np.frombuffer(binary[at - 12:at], np.float32).astype(np.float64)
            if np.all(np.abs(np.nan_to_num(dc) - 2.04) < 0.01):
                found.append(at - 12)
        at = binary.find(zeros, at + 1)
    if len(found) != 1:
        sys.exit(f"table_thin_film_cmf not found exactly once in bpy's binary ({len(found)})")
    return np.frombuffer(binary[found[0]:found[0] + SIZE * 6 * 4], np.float32).reshape(SIZE, 6)


def wyman_cmf(lam):
    """The CIE 1931 CMFs as Wyman, Sloan and Shirley's multi-lobe Gaussian fit."""
    def g(mu, s1, s2):
        s = np.where(lam < mu, s1, s2)
        return np.exp(-0.5 * ((lam - mu) / s) ** 2)
    x = 1.056 * g(599.8, 37.9, 31.0) + 0.362 * g(442.0, 16.0, 26.7) - 0.065 * g(501.1, 20.4, 26.2)
    y = 0.821 * g(568.8, 46.9, 40.5) + 0.286 * g(530.9, 16.3, 31.1)
    z = 1.217 * g(437.0, 11.8, 36.0) + 0.681 * g(459.0, 26.0, 13.8)
    return x, y, z


def check_table(t):
    """The table is the precompute's transform: the same resampling and FFT of the fit."""
    n, endfreq = 1022, 60
    freqs = np.clip(np.linspace(0, np.pi * (n - 1) / endfreq, n), 1e-40, None)
    lam = 1000 / freqs
    inside = (lam >= 359) & (lam <= 831)
    ref = []
    for c in wyman_cmf(lam):
        s = np.where(inside, c, 0.0) / (freqs * freqs)
        ref.append(np.fft.rfft(s))
    ref = np.stack([ref[0].real, ref[1].real, ref[2].real, ref[0].imag, ref[1].imag, ref[2].imag], 1)
    err = np.abs(ref - t).max(0) / t[0, :3].repeat(2)
    assert ref.shape == t.shape and np.all(err < 0.03), err
    assert np.all(t[0, 3:] == 0) and np.all(t[-1, 3:] == 0), "the DC and Nyquist terms are real"
    print("largest difference to the fit's transform, per column, over the DC term:", err)


def bradford_ap0_to_xyz_d65():
    """OCIO's builtin ACES-AP0_to_CIE-XYZ-D65_BFD (ColorMatrixHelpers: rgb2xyz_from_xy
    and build_vonkries_adapt with the Bradford cone matrix)."""
    prims = np.array([[0.7347, 0.2653], [0.0, 1.0], [0.0001, -0.0770]])
    white, d65 = np.array([0.32168, 0.33767]), np.array([0.3127, 0.3290])

    def xyz(xy):
        return np.array([xy[0] / xy[1], 1.0, (1 - xy[0] - xy[1]) / xy[1]])

    m = np.stack([xyz(p) for p in prims], 1)
    m = m * np.linalg.solve(m, xyz(white))
    bradford = np.array([[0.8951, 0.2664, -0.1614], [-0.7502, 1.7135, 0.0367],
                         [0.0389, -0.0685, 1.0296]])
    gain = (bradford @ xyz(d65)) / (bradford @ xyz(white))
    return np.linalg.inv(bradford) @ np.diag(gain) @ bradford @ m


def xyz_to_rgb():
    import importlib.util

    bpy = pathlib.Path(importlib.util.find_spec("bpy").origin).parent
    ocio = (bpy / "5.0/datafiles/colormanagement/config.ocio").read_text()
    block = ocio[ocio.index("name: Linear Rec.709"):]
    values = re.search(r"MatrixTransform> \{matrix: \[([^\]]*)\]", block).group(1)
    m709 = np.array([float(v) for v in values.split(",")]).reshape(4, 4)[:3, :3]
    bfd = bradford_ap0_to_xyz_d65()
    # Cycles' copy (init_xyz_transforms): six digits of the same matrix.
    cycles_bfd = np.array([[0.938280, -0.004451, 0.016628], [0.337369, 0.729522, -0.066890],
                           [0.001174, -0.003711, 1.091595]])
    assert np.abs(bfd - cycles_bfd).max() < 1e-6, bfd
    m = m709 @ bfd @ np.linalg.inv(cycles_bfd)
    print("XYZ to Rec.709, as Cycles has it, less the config's matrix:", np.abs(m - m709).max())
    return m.astype(np.float32)


def literal(x):
    # Shortest digits that give the f32 back (Rust rounds literals correctly); `1.e-3` is not
    # a Rust literal.
    return np.format_float_scientific(np.float32(x), unique=True, exp_digits=1).replace(".e", ".0e")


def main():
    t = cycles_table()
    check_table(t)
    head = [
        "// Cycles' `table_thin_film_cmf` (intern/cycles/scene/shader.tables, Apache-2.0, Blender",
        "// Foundation): the real FFT of the CIE 1931 XYZ matching functions over frequency, 512",
        "// rows of Re X, Re Y, Re Z, Im X, Im Y, Im Z. Extracted from the bpy binary by",
        "// scripts/extract_thin_film_table.py.",
        "[",
    ]
    rows = ["    " + " ".join(f"{literal(x)}," for x in row) for row in t]
    (ROOT / "src/material/thin_film_cmf.in").write_text("\n".join(head + rows + ["]"]) + "\n")
    m = xyz_to_rgb()
    head = [
        "// The XYZ to Linear Rec.709 matrix Cycles builds its thin-film table with under",
        "// Blender's OCIO config, row-major; written by scripts/extract_thin_film_table.py.",
        "[",
    ]
    rows = ["    " + " ".join(f"{literal(x)}," for x in row) for row in m]
    (ROOT / "src/material/thin_film_xyz_to_rgb.in").write_text("\n".join(head + rows + ["]"]) + "\n")
    print("wrote src/material/thin_film_cmf.in and thin_film_xyz_to_rgb.in")


main()
