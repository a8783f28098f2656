"""Speed to quality under an HDRI world (issue 28): wall time until FLIP against a converged
Cycles reference falls to 0.05, ours against Cycles, same machine, same run. The scene is
the world tests' balls on a floor, lit only by an Environment Texture: a 1024 x 512 OpenEXR
of a dim sky with a 3-degree disc of radiance 3000 (a sun in the map), written here. Both
render at 480 x 270 with the file's view (AgX); Cycles on the CPU with 2 threads, timed
around its render call; ours as the whole process (parse, map, BVH, render, PNG).
Appends the table to bench/RESULTS.md.

    cargo build --release && $(bash scripts/venv.sh) bench/world_speed.py [--ref-spp 1024]
"""
import argparse
import math
import pathlib
import subprocess
import sys
import time

import bpy
import numpy as np

# The table and FLIP of the Test1 benchmark (this script's folder is on sys.path).
from speed_to_quality import flip, report

ROOT = pathlib.Path(__file__).resolve().parents[1]
BIN = ROOT / "target" / "release" / "raytracer"
WORK = ROOT / "target" / "bench" / "world"
RES = (480, 270)
MAP = (1024, 512)


def disc_map():
    """0.05 everywhere, a 3-degree disc at 40 degrees elevation of radiance ~3000."""
    w, h = MAP
    i, j = np.meshgrid(np.arange(w), np.arange(h))
    u, v = (i + 0.5) / w, 1.0 - (j + 0.5) / h
    theta, phi = math.pi - math.pi * v, math.pi - 2 * math.pi * u
    d = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)
    e = math.radians(40)
    sun = np.array([math.cos(e) * math.cos(0.6), math.cos(e) * math.sin(0.6), math.sin(e)])
    rgb = np.full((h, w, 3), 0.05, np.float32)
    rgb[d @ sun > math.cos(math.radians(1.5))] = (3000.0, 2800.0, 2500.0)
    rgba = np.concatenate([rgb, np.ones((h, w, 1), np.float32)], -1)
    img = bpy.data.images.new("world", w, h, alpha=True, float_buffer=True)
    img.pixels.foreach_set(rgba[::-1].ravel())
    path = WORK / "world.exr"
    img.filepath_raw, img.file_format = str(path), "OPEN_EXR"
    img.save()
    bpy.data.images.remove(img)
    return bpy.data.images.load(str(path))


def material(name, shader, **inputs):
    mat = bpy.data.materials.new(name)
    nt = mat.node_tree
    nt.nodes.clear()
    node = nt.nodes.new(shader)
    for k, value in inputs.items():
        node.inputs[k].default_value = value
    nt.links.new(node.outputs[0], nt.nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    return mat


def build():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.use_denoising = False
    scene.cycles.use_adaptive_sampling = False
    scene.render.resolution_x, scene.render.resolution_y = RES
    scene.render.resolution_percentage = 100
    scene.render.threads_mode, scene.render.threads = "FIXED", 2
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location, cam.rotation_euler = (0, -7, 2.2), (math.radians(80), 0, 0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    bpy.ops.mesh.primitive_plane_add(size=8)
    bpy.context.object.data.materials.append(material("Floor", "ShaderNodeBsdfDiffuse", Color=(0.5, 0.5, 0.5, 1)))
    for x, mat in ((-1.1, material("Matte", "ShaderNodeBsdfDiffuse", Color=(0.8, 0.8, 0.8, 1))),
                   (1.1, material("Shiny", "ShaderNodeBsdfPrincipled", **{"Base Color": (0.2, 0.3, 0.6, 1),
                                                                         "Roughness": 0.15}))):
        bpy.ops.mesh.primitive_uv_sphere_add(radius=1, location=(x, 0, 1), segments=48, ring_count=24)
        bpy.ops.object.shade_smooth()
        bpy.context.object.data.materials.append(mat)
    world = bpy.data.worlds.new("World")
    scene.world = world
    nt = world.node_tree
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    env.image = disc_map()
    env.image.colorspace_settings.name = "Linear Rec.709"
    nt.links.new(env.outputs["Color"], nt.nodes["Background"].inputs["Color"])
    blend = WORK / "world.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    text = WORK / "world.txt"
    subprocess.run([sys.executable, str(ROOT / "blender" / "export_cli.py"), str(blend), str(text)], check=True,
                   capture_output=True)
    return scene, text


def cycles(scene, out, spp, seed=0):
    """Cycles' render of `spp` samples; the reference takes another seed, or its first
    samples would be the curve's own and flatter Cycles."""
    scene.cycles.samples = spp
    scene.cycles.seed = seed
    start = time.perf_counter()
    bpy.ops.render.render()
    t = time.perf_counter() - start
    bpy.data.images["Render Result"].save_render(str(out), scene=scene)
    return t


def ours(text, out, spp):
    start = time.perf_counter()
    subprocess.run([str(BIN), "render", str(text), "-o", str(out), "--integrator", "path", "--spp", str(spp),
                    "--quiet"], check=True)
    return time.perf_counter() - start


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ref-spp", type=int, default=1024)
    a = ap.parse_args()
    WORK.mkdir(parents=True, exist_ok=True)
    scene, text = build()
    ref = WORK / "reference.png"
    ref_time = cycles(scene, ref, a.ref_spp, seed=1)
    curves = {"cycles": [], "ours": []}
    for spp in (4, 8, 16, 32, 64, 128):
        img = WORK / f"cycles-{spp}.png"
        curves["cycles"].append((spp, cycles(scene, img, spp), flip(ref, WORK / f"cycles-{spp}.png")))
    for spp in (4, 8, 16, 32, 64, 128, 256):
        img = WORK / f"ours-{spp}.png"
        curves["ours"].append((spp, ours(text, img, spp), flip(ref, img)))
    report(f"speed to quality under an HDRI world (issue 28), {RES[0]}x{RES[1]}; reference: Cycles "
           f"{a.ref_spp} spp ({ref_time:.1f} s, another seed), no denoising", curves,
           "parse, importance map, BVH, render, PNG")

if __name__ == "__main__":
    main()
