"""Holdout against Cycles: the ball scene of the material tests with the ball a Holdout
shader (alone, or mixed with a Principled BSDF by a checker), a holdout object (Object >
Holdout, or a collection set to Holdout in the view layer, also over Film > Transparent),
and a holdout object whose material lets half the light through. Both renderers write
RGBA: our alpha must match Cycles' per pixel (mean absolute error at most 0.01), and the
images within FLIP 0.03 (the PNGs through the same view, their straight colours).
"""
import bpy
import numpy as np
import pytest

from test_materials_vs_cycles import FLIP_MAX, ball_scene, checker, new_material, render_pair

ALPHA_MAX = 0.01


def rgba_pixels(path):
    img = bpy.data.images.load(str(path))
    w, h = img.size
    px = np.array(img.pixels[:]).reshape(h, w, 4)
    bpy.data.images.remove(img)
    return px


def holdout_shader(scene, ball):
    nt, _, out = new_material(ball)
    holdout = nt.nodes.new("ShaderNodeHoldout")
    nt.links.new(holdout.outputs[0], out.inputs["Surface"])


def holdout_mix(scene, ball):
    nt, bsdf, out = new_material(ball)
    bsdf.inputs["Base Color"].default_value = (0.8, 0.2, 0.1, 1)
    tex = checker(nt, 5.0)
    holdout = nt.nodes.new("ShaderNodeHoldout")
    mix = nt.nodes.new("ShaderNodeMixShader")
    nt.links.new(tex.outputs["Fac"], mix.inputs["Fac"])
    nt.links.new(holdout.outputs[0], mix.inputs[1])
    nt.links.new(bsdf.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])


def holdout_object(scene, ball):
    _, bsdf, _ = new_material(ball)
    bsdf.inputs["Base Color"].default_value = (0.1, 0.3, 0.8, 1)
    ball.is_holdout = True


def holdout_collection_transparent(scene, ball):
    """A collection set to Holdout over Film > Transparent: the world is a hole too."""
    _, bsdf, _ = new_material(ball)
    bsdf.inputs["Base Color"].default_value = (0.1, 0.8, 0.3, 1)
    matte = bpy.data.collections.new("Matte")
    scene.collection.children.link(matte)
    for c in ball.users_collection:
        c.objects.unlink(ball)
    matte.objects.link(ball)
    bpy.context.view_layer.layer_collection.children["Matte"].holdout = True
    scene.render.film_transparent = True


def holdout_object_see_through(scene, ball):
    """A holdout object keeps its transparency: half of the floor shows through it."""
    _, bsdf, _ = new_material(ball)
    bsdf.inputs["Alpha"].default_value = 0.5
    ball.is_holdout = True


CASES = {
    "holdout-shader": (holdout_shader, "Holdout"),
    "holdout-mix": (holdout_mix, "Holdout"),
    "holdout-object": (holdout_object, "holdout 1"),
    "holdout-collection-transparent": (holdout_collection_transparent, "holdout 1"),
    "holdout-object-see-through": (holdout_object_see_through, "holdout 1"),
}


def render_both(raytracer, tmp_path, build, written):
    """The ball scene as `build` makes it, through `render_pair` in RGBA: FLIP, the mean
    absolute alpha error, and both images' RGBA means."""
    scene, ball = ball_scene()
    build(scene, ball)
    f, cycles, ours = render_pair(raytracer, tmp_path, scene, written, rgba=True)
    cyc, ours = rgba_pixels(cycles), rgba_pixels(ours)
    alpha_error = float(np.abs(cyc[:, :, 3] - ours[:, :, 3]).mean())
    return f, alpha_error, cyc.mean(axis=(0, 1)), ours.mean(axis=(0, 1))


_RENDERS = {}


def rendered(raytracer, tmp_path_factory, case):
    """`render_both` of a case, once for both tests."""
    if case not in _RENDERS:
        build, written = CASES[case]
        _RENDERS[case] = render_both(raytracer, tmp_path_factory.mktemp(case), build, written)
    return _RENDERS[case]


@pytest.mark.parametrize("case", list(CASES))
def test_holdout_alpha_matches_cycles(raytracer, tmp_path_factory, case):
    f, alpha_error, c, o = rendered(raytracer, tmp_path_factory, case)
    print(f"\n{case}: FLIP {f:.4f}, alpha error {alpha_error:.4f}; RGBA mean Cycles {c.round(4)}, "
          f"ours {o.round(4)}")
    assert c[3] < 0.97, f"{case}: Cycles' image should have holes (alpha mean {c[3]:.3f})"
    assert alpha_error <= ALPHA_MAX, f"{case}: alpha error {alpha_error:.4f}"


@pytest.mark.parametrize("case", list(CASES))
def test_holdout_image_matches_cycles(raytracer, tmp_path_factory, case):
    f, _, c, o = rendered(raytracer, tmp_path_factory, case)
    assert f <= FLIP_MAX, f"{case}: FLIP {f:.4f}"
    assert np.all(np.abs(o[:3] / c[:3] - 1.0) < 0.03), f"{case}: mean {o} vs {c}"
