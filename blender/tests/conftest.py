"""Shared fixtures: run the exporter in-process with bpy as a module."""
import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
BLENDER_DIR = os.path.dirname(HERE)
PROJECT = os.path.dirname(BLENDER_DIR)
SHARED = os.path.normpath(os.path.join(PROJECT, "..", "shared"))
COURSE = os.path.join(SHARED, "scenes", "course")
SEED = os.path.join(SHARED, "scenes", "seed-ascii")

for p in (BLENDER_DIR, HERE):
    if p not in sys.path:
        sys.path.insert(0, p)

bpy = pytest.importorskip("bpy")

from raytracer_export.context import ExportOptions  # noqa: E402
from raytracer_export.exporter import export_scene, write_file  # noqa: E402

import scene_reader  # noqa: E402
from keyframes import linear_keys  # noqa: E402,F401 (re-exported for the tests)


def export(out_path, **options):
    """Export the current bpy scene to ``out_path``; returns (SceneFile, warnings).

    Most exporter tests are about the analytic primitives (recognition, matrices, the
    seed's sections), so they export with ``primitives="analytic"`` unless they say
    otherwise; the exporter's own default, ``mesh``, is what the CLI tests and the corpus
    test (test_wild.py) use."""
    options.setdefault("primitives", "analytic")
    ctx = export_scene(bpy.context, str(out_path), ExportOptions(**options))
    write_file(str(out_path), ctx)
    return scene_reader.read(str(out_path)), [str(w) for w in ctx.warnings]


def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return bpy.context.scene


@pytest.fixture
def exporter():
    return export


# ---- the documented keys ----

DOCS = os.path.join(PROJECT, "docs")
RAYTRACER = os.path.join(PROJECT, "target", "release", "raytracer")


def _table_keys(path, start_heading=None, end_heading=None):
    """Backticked keys in the first column of the markdown tables of a doc (a section of it)."""
    import re
    keys, active = set(), start_heading is None
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("## "):
                if start_heading is not None:
                    active = line.strip() == start_heading
            if active and line.startswith("| `"):
                first = line.split("|")[1]
                for k in re.findall(r"`([a-z_0-9]+)(?: n| 4)?`", first):
                    keys.add(k)
    return keys


def spec_keys():
    return _table_keys(os.path.join(DOCS, "scene-format.md"))


def added_keys():
    return _table_keys(os.path.join(DOCS, "exporter.md"), "## Keys this exporter adds")


def written_keys(path):
    """Every key at the start of a line of an exported file, except rows and headers."""
    keys = set()
    with open(path, encoding="utf-8") as f:
        for line in f:
            tok = line.split(None, 1)[0] if line.strip() else ""
            if tok and tok[0].isalpha() and not tok[0].isupper():
                keys.add(tok)
    return keys


def raytracer_info(path):
    """`raytracer info PATH --json` as a dict, or skip when the renderer cannot say."""
    import json
    import subprocess
    if not os.path.isfile(RAYTRACER):
        pytest.skip("target/release/raytracer is not built")
    proc = subprocess.run([RAYTRACER, "info", str(path), "--json"], capture_output=True,
                          text=True, timeout=120)
    if proc.returncode != 0 and ("unrecognized" in proc.stderr or "Usage" in proc.stderr):
        pytest.skip(f"raytracer does not support `info --json`: {proc.stderr.strip()[:200]}")
    assert proc.returncode == 0, proc.stderr
    try:
        return json.loads(proc.stdout)
    except json.JSONDecodeError:
        pytest.skip("raytracer info --json does not print JSON")


def check_with_raytracer(path, scene):
    """The renderer reads the export with the same counts, warning only about added keys."""
    import re
    info = raytracer_info(path)
    names = {"CAMERAS": "cameras", "LIGHTS": "lights", "SPHERES": "spheres", "CUBES": "cubes",
             "PLANES": "planes", "TORUSES": "tori", "CYLINDERS": "cylinders",
             "CONES": "cones", "MESHES": "meshes"}
    for section, key in names.items():
        if key in info:
            assert info[key] == len(scene.entries(section)), section
    added = added_keys()
    for w in info.get("warnings", []):
        m = re.search(r"unknown key `([^`]+)`", w)
        assert m is not None and m.group(1) in added, w
    return info
