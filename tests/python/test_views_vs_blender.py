"""Every view transform, look and SDR display of Blender 5.0 against Blender's own 8-bit
output, computed here by Blender.

A 32x32 float image holds test colours: a grey ramp from 1e-4 to 1e4, saturated primaries and
secondaries from 1e-3 to 1e3, and random HDR colours with a zero or tiny channel. Cycles
renders it through an emission shader that exactly fills an orthographic camera (1 spp,
filter width 0.01, closest-texel lookup, dither 0), once as a linear EXR (the input of ours)
and once as an 8-bit PNG per view, which applies the scene's view, look, exposure, gamma and
display as any Blender render does. `raytracer encode` turns the EXR into a PNG with the same
settings; every channel of every pixel must be within 1/255 of Blender's.

Where a view has a step (False Color's bands are steps of up to 255 levels from one LUT entry
to the next), a change of the input in its sixth digit moves the output by many levels, and
OCIO's SSE approximations of log and pow (about 15 bits) decide where Blender lands. There
Blender's value must lie within 1/255 of the range ours covers over the input ±0.002%
(exposure ±3e-5 stops), and the test counts such pixels.
"""
import os
import sys

import numpy as np
import pytest

from conftest import ROOT, run

bpy = pytest.importorskip("bpy")

sys.path.insert(0, str(ROOT / "scripts" / "color"))
import blender_views  # noqa: E402  (the generator of tests/data/color/blender_views.json)

N = blender_views.N

# (display, view, look, exposure, gamma)
CASES = [
    ("sRGB", "Standard", "None", 0.0, 1.0),
    ("sRGB", "Standard", "None", 1.5, 1.0),
    ("sRGB", "Khronos PBR Neutral", "None", 0.0, 1.0),
    ("sRGB", "Khronos PBR Neutral", "None", -1.0, 1.4),
    ("sRGB", "AgX", "None", 0.0, 1.0),
    ("sRGB", "Filmic", "None", 0.0, 1.0),
    ("sRGB", "Filmic", "None", 1.5, 1.0),
    ("sRGB", "Filmic", "None", -1.0, 1.8),
    ("sRGB", "Filmic Log", "None", 0.0, 1.0),
    ("sRGB", "False Color", "None", 0.0, 1.0),
    ("sRGB", "Raw", "None", 0.0, 1.0),
    *[("sRGB", "AgX", f"AgX - {look}", 0.0, 1.0) for look in (
        "Punchy", "Greyscale", "Very High Contrast", "High Contrast", "Medium High Contrast",
        "Base Contrast", "Medium Low Contrast", "Low Contrast", "Very Low Contrast")],
    *[("sRGB", "Filmic", look, 0.0, 1.0) for look in (
        "Very High Contrast", "High Contrast", "Medium High Contrast", "Medium Contrast",
        "Medium Low Contrast", "Low Contrast", "Very Low Contrast")],
    ("sRGB", "False Color", "False Color - Punchy", 0.0, 1.0),
    ("sRGB", "False Color", "False Color - High Contrast", 0.0, 1.0),
    ("Display P3", "Standard", "None", 0.0, 1.0),
    ("Display P3", "AgX", "None", 0.0, 1.0),
    ("Display P3", "AgX", "AgX - Punchy", 0.0, 1.0),
    ("Rec.1886", "Standard", "None", 0.0, 1.0),
    ("Rec.1886", "AgX", "None", 0.0, 1.0),
]


def _inputs():
    rng = np.random.default_rng(26)
    rows = [[g, g, g] for g in np.geomspace(1e-4, 1e4, 200)]
    for s in np.geomspace(1e-3, 1e3, 25):
        for c in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 1, 1], [1, 0, 1], [1, 1, 0]):
            rows.append([s * v for v in c])
    rows += [[0, 0, 0], [0.18, 0.18, 0.18], [1, 1, 1]]
    k = N * N - len(rows)
    c = rng.random((k, 3)) ** 3
    c[: k // 3, 0] = 0.0
    c[k // 3: 2 * k // 3, 1] *= 0.02
    c *= 2.0 ** rng.uniform(-8, 8, (k, 1))
    rows += c.tolist()
    return np.array(rows, dtype=np.float32).reshape(N, N, 3)


def _scene(tex):
    """The fixture generator's scene: the texture on an emission plane that exactly fills
    an orthographic camera, 1 spp, dither 0."""
    return blender_views.setup_scene(tex, "AgX", 0.0, 1.0)


def _render(sc, path, exr):
    s = sc.render.image_settings
    s.file_format = "OPEN_EXR" if exr else "PNG"
    s.color_depth = "32" if exr else "8"
    s.color_mode = "RGB"
    if exr:
        s.exr_codec = "NONE"
    sc.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)


def _png(path):
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")).astype(int)


@pytest.fixture(scope="module")
def linear(tmp_path_factory):
    d = tmp_path_factory.mktemp("views")
    tex = _inputs()
    sc = _scene(tex)
    _render(sc, d / "in.exr", exr=True)
    return d, sc


@pytest.mark.parametrize("display,view,look,exposure,gamma", CASES,
                         ids=[f"{c[0]}-{c[1]}-{c[2]}-{c[3]}-{c[4]}" for c in CASES])
def test_view_matches_blender(linear, raytracer, display, view, look, exposure, gamma):
    d, sc = linear
    sc.display_settings.display_device = display
    sc.view_settings.view_transform = view
    sc.view_settings.look = look
    assert (sc.view_settings.view_transform, sc.view_settings.look) == (view, look)
    sc.view_settings.exposure = exposure
    sc.view_settings.gamma = gamma
    tag = f"{display}_{view}_{look}_{exposure}_{gamma}".replace(" ", "_")
    blender = d / f"blender_{tag}.png"
    _render(sc, blender, exr=False)
    config = os.path.join(bpy.utils.system_resource("DATAFILES"), "colormanagement", "config.ocio")
    env = {**os.environ, "OCIO": config}

    def ours(ev, name):
        path = d / f"{name}_{tag}.png"
        run([raytracer, "encode", d / "in.exr", "-o", path, "--view", view, "--look", look,
             "--display", display, f"--exposure={ev!r}", "--gamma", gamma], env=env)
        return _png(path)

    a = _png(blender)
    b = ours(exposure, "ours")
    near = np.stack([b, ours(exposure - 3e-5, "lo"), ours(exposure + 3e-5, "hi")])
    lo, hi = near.min(axis=0) - 1, near.max(axis=0) + 1
    steep = np.count_nonzero(near.max(axis=0) - near.min(axis=0) > 1)
    bad = (a < lo) | (a > hi)
    diff = np.abs(a - b)
    worst = np.unravel_index(np.argmax(np.where(bad, diff, 0)), diff.shape)
    tex = _inputs()
    assert not bad.any(), (f"{diff[worst]} levels at pixel {worst[:2]} channel {worst[2]} "
                           f"(input {tex[worst[0], worst[1]]}): Blender {a[worst[:2]]}, "
                           f"ours {b[worst[:2]]}; {np.count_nonzero(bad)} values off")
    assert steep <= 8, f"{steep} values sit on a step of the view; the check is too loose"
