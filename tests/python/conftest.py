"""Shared fixtures for the tests that compare the renderer with Blender itself.

They run with the venv's python (bpy 5.0.1 as a module) and drive the release binary.
"""
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = (ROOT / ".." / "shared").resolve()
BIN = ROOT / "target" / "release" / "raytracer"

# Keyframe helpers are shared with the exporter's tests.
sys.path.append(str(ROOT / "blender" / "tests"))
from keyframes import linear_keys  # noqa: E402,F401 (re-exported for the tests)


@pytest.fixture(scope="session")
def raytracer():
    """Path of the release binary (built by scripts/test.sh before pytest runs)."""
    if not BIN.exists():
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    return BIN


@pytest.fixture(scope="session")
def shared():
    assert SHARED.is_dir(), f"{SHARED} is missing: the tests need ../shared beside the checkout"
    return SHARED


def run(cmd, **kw):
    """Runs a command, failing the test with its stderr when it fails."""
    p = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)
    if p.returncode != 0:
        raise AssertionError(f"{cmd} exited {p.returncode}\n{p.stderr}")
    return p


def material(name, shader, **inputs):
    """A Blender material whose output is one shader node with the given input values."""
    import bpy

    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    node = nt.nodes.new(shader)
    for k, v in inputs.items():
        node.inputs[k].default_value = v
    nt.links.new(node.outputs[0], out.inputs["Surface"])
    return mat
