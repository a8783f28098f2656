"""The corpus of real .blend files nobody on the project wrote: ../shared/scenes/wild, and the
.blend files Blender itself ships in the bpy module (its app templates: 2D animation with
grease pencil, sculpting, VFX, video editing, storyboarding; its brush and node asset
libraries). Every file exports with exit 0, every file with a camera renders, and the
warnings are the ones committed in data/wild_warnings.txt, so that a new warning or a lost
one fails here.

After a change that is meant to alter the warnings, regenerate the list and review its diff:
    WILD_UPDATE=1 .venv/bin/python -m pytest blender/tests/test_wild.py
"""
import os
import subprocess
import sys

import pytest

from conftest import BLENDER_DIR, PROJECT, RAYTRACER, SHARED, bpy

WILD = os.path.join(SHARED, "scenes", "wild")
# Blender's own files, under the bpy module of the venv ("bpy/<path below bpy/5.0>").
BPY_ROOT = os.path.dirname(bpy.utils.system_resource("DATAFILES"))
EXPECTED = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "wild_warnings.txt")


def _files():
    found = []
    for base, prefix in ((WILD, ""), (BPY_ROOT, "bpy/")):
        for root, _dirs, names in os.walk(base):
            found += [prefix + os.path.relpath(os.path.join(root, n), base) for n in names
                      if n.endswith(".blend")]
    return sorted(found)


def _path(blend):
    if blend.startswith("bpy/"):
        return os.path.join(BPY_ROOT, blend[len("bpy/"):])
    return os.path.join(WILD, blend)


FILES = _files()


def _export(blend, out):
    """The CLI, in its own process, as a user runs it: (exit code, warning lines)."""
    p = subprocess.run([sys.executable, os.path.join(BLENDER_DIR, "export_cli.py"),
                        _path(blend), str(out), "--verbose"],
                       capture_output=True, text=True, cwd=PROJECT, timeout=600)
    warnings = [line for line in p.stderr.splitlines() if line.startswith("warning: ")]
    return p, warnings


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    d = tmp_path_factory.mktemp("wild")
    results = {}
    for blend in FILES:
        out = d / (blend.replace("/", "_").replace(os.sep, "_").replace(".blend", ".txt"))
        p, warnings = _export(blend, out)
        results[blend] = (p, warnings, out)
    return results


def test_corpus_is_there():
    assert len([f for f in FILES if not f.startswith("bpy/")]) >= 17, FILES
    assert len([f for f in FILES if f.startswith("bpy/")]) >= 18, FILES


@pytest.mark.parametrize("blend", FILES)
def test_exports_with_exit_0(exported, blend):
    p, _warnings, out = exported[blend]
    assert p.returncode == 0, p.stderr[-3000:]
    assert out.is_file()


@pytest.mark.parametrize("blend", FILES)
def test_renders_when_it_has_a_camera(exported, blend, tmp_path):
    _p, _warnings, out = exported[blend]
    text = out.read_text()
    has_camera = "\nCAMERAS 0\n" not in text
    png = tmp_path / "out.png"
    r = subprocess.run([RAYTRACER, "render", str(out), "-o", str(png), "--resolution", "96x54",
                        "--spp", "2", "--integrator", "path", "--quiet"],
                       capture_output=True, text=True, timeout=600)
    if has_camera:
        assert r.returncode == 0, r.stderr
        assert png.is_file()
    else:
        # Blender cannot render these either ("no camera found in scene"): a clear error.
        assert r.returncode == 2 and "no camera" in r.stderr and not png.exists(), r.stderr


def test_warnings_are_the_committed_ones(exported):
    got = []
    for blend in FILES:
        got += [f"{blend}: {w}" for w in exported[blend][1]]
    got = sorted(got)
    if os.environ.get("WILD_UPDATE"):
        os.makedirs(os.path.dirname(EXPECTED), exist_ok=True)
        with open(EXPECTED, "w", encoding="utf-8") as f:
            f.write("\n".join(got) + "\n")
    with open(EXPECTED, encoding="utf-8") as f:
        want = [line for line in f.read().splitlines() if line]
    new = sorted(set(got) - set(want))
    lost = sorted(set(want) - set(got))
    assert not new and not lost, ("warnings changed (WILD_UPDATE=1 rewrites the list):\n"
                                  + "\n".join([f"+ {w}" for w in new] + [f"- {w}" for w in lost]))
