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


def export(out_path, **options):
    """Export the current bpy scene to ``out_path``; returns (SceneFile, warnings)."""
    ctx = export_scene(bpy.context, str(out_path), ExportOptions(**options))
    write_file(str(out_path), ctx)
    return scene_reader.read(str(out_path)), [str(w) for w in ctx.warnings]


def empty_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return bpy.context.scene


@pytest.fixture
def exporter():
    return export
