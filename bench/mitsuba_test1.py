"""Mitsuba 3 (llvm_ad_rgb, its `direct` integrator) rendering a seed-format scene's spheres,
planes and point lights: the yardstick the Whitted time target was set beside (the issue
measured Mitsuba at 0.65 s for Test1 at 1920x1080, 16 spp, where the target is 0.5 s).

    $(bash scripts/venv.sh) bench/mitsuba_test1.py ../shared/scenes/seed-ascii/Test1.txt \
        --width 1920 --spp 16 --runs 3 [--out m.exr]

Prints one line per run, `mitsuba: render N.NNN s`: the time of `mi.render` after one
warm-up render at the same settings, so that Dr.Jit's kernel compilation (cached from the
first render on) is left out, as a renderer's start-up is. Installs Mitsuba into the
running venv when it is missing.

The scene is Test1-like rather than identical: Mitsuba's diffuse BSDF in place of the
report's Blinn-Phong, no mirror bounce (its `direct` integrator stops at the first hit),
each ellipsoid as the sphere of its volume (Mitsuba's analytic sphere takes no non-uniform
scale), and the same planes, camera and lights (a point light of P watts has P/(4π) W/sr).
"""
import argparse
import math
import subprocess
import sys
import time

MITSUBA = "mitsuba==3.5.2"


def load_mitsuba():
    try:
        import mitsuba  # noqa: F401
    except ImportError:
        subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", MITSUBA], check=True)
    import mitsuba as mi

    mi.set_variant("llvm_ad_rgb")
    return mi


def sections(path):
    """The seed format's blocks: {"SPHERES": [ {key: [values]} ], ...}; settings blocks are
    skipped. Each element starts at its `name` line; a `points N` line is followed by N
    bare coordinate lines, kept as the element's "points"."""
    out, kind, corners = {}, None, 0
    for line in open(path):
        words = line.split()
        if not words:
            continue
        if corners:
            out[kind][-1]["points"].append(floats(words))
            corners -= 1
            continue
        if len(words) == 2 and words[0].isupper() and words[1].isdigit():
            kind = words[0]
            out.setdefault(kind, [])
            continue
        if words[0].isupper():  # a block without a count (SCENE_SETTINGS)
            kind = None
        if kind is None:
            continue
        if words[0] == "name":
            out[kind].append({})
        if not out[kind]:
            continue
        if words[0] == "points":
            out[kind][-1]["points"], corners = [], int(words[1])
        else:
            out[kind][-1][words[0]] = words[1:]
    return out


def floats(v):
    return [float(x) for x in v]


def scene_dict(mi, path, width, spp):
    s = sections(path)
    cam = s["CAMERAS"][0]
    w, h = (int(x) for x in cam["resolution"])
    height = round(width * h / w)
    focal, sensor = float(cam["focal"][0]), floats(cam["sensor"])
    pos, gaze, up = floats(cam["location"]), floats(cam["gaze"]), floats(cam["up"])
    target = [p + g for p, g in zip(pos, gaze)]
    # Blender's sensor fit AUTO spans the sensor width along the longer image side.
    fov = math.degrees(2 * math.atan(0.5 * sensor[0] / focal))
    d = {
        "type": "scene",
        # Its defaults: one emitter sample and one BSDF sample per camera sample, with MIS.
        "integrator": {"type": "direct"},
        "sensor": {
            "type": "perspective",
            "fov": fov,
            "fov_axis": "x" if width >= height else "y",
            "near_clip": float(cam.get("clip_start", ["0.1"])[0]),
            "far_clip": float(cam.get("clip_end", ["1000"])[0]),
            "to_world": mi.ScalarTransform4f.look_at(origin=pos, target=target, up=up),
            "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": spp},
        },
    }
    bsdf = lambda o: {"type": "diffuse", "reflectance": {"type": "rgb", "value": floats(o["material_diffuse"])}}
    for i, o in enumerate(s.get("SPHERES", [])):
        # Mitsuba's analytic sphere takes no non-uniform scale: each ellipsoid becomes the
        # sphere of its volume, in the same place.
        loc, scale = floats(o["location"]), floats(o["scale"])
        radius = (scale[0] * scale[1] * scale[2]) ** (1 / 3)
        d[f"sphere{i}"] = {"type": "sphere", "center": loc, "radius": radius, "bsdf": bsdf(o)}
    for i, o in enumerate(s.get("PLANES", [])):
        # Corners p0, p1 along one edge and p2 along the other from p0 (p3 opposite p0).
        pts = o["points"]
        c = [sum(q[k] for q in pts) / 4 for k in range(3)]
        u = [(pts[1][k] - pts[0][k]) / 2 for k in range(3)]
        v = [(pts[2][k] - pts[0][k]) / 2 for k in range(3)]
        n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        m = [[u[k], v[k], n[k], c[k]] for k in range(3)] + [[0, 0, 0, 1]]
        d[f"plane{i}"] = {"type": "rectangle", "to_world": mi.ScalarTransform4f(m), "bsdf": bsdf(o)}
    for i, o in enumerate(s.get("LIGHTS", [])):
        if o.get("light_type", ["POINT"])[0] != "POINT":
            continue
        power, color = float(o["intensity"][0]), floats(o["color"])
        d[f"light{i}"] = {
            "type": "point",
            "position": floats(o["location"]),
            "intensity": {"type": "rgb", "value": [c * power / (4 * math.pi) for c in color]},
        }
    return d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--out")
    a = ap.parse_args()
    mi = load_mitsuba()
    import drjit as dr

    scene = mi.load_dict(scene_dict(mi, a.scene, a.width, a.spp))
    img = mi.render(scene, spp=a.spp)  # compiles the kernels
    dr.eval(img)
    dr.sync_thread()
    for _ in range(a.runs):
        t0 = time.perf_counter()
        img = mi.render(scene, spp=a.spp)
        dr.eval(img)
        dr.sync_thread()
        print(f"mitsuba: render {time.perf_counter() - t0:.3f} s", flush=True)
    if a.out:
        mi.util.write_bitmap(a.out, img)


if __name__ == "__main__":
    main()
