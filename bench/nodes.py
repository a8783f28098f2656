"""What a shader-node graph costs per shading point.

Renders one plane that fills the frame, lit by nothing, with an Emission material: once with
a constant colour and once with a 10-node graph giving that colour (Texture Coordinate,
Separate XYZ, four Math nodes, Combine Color, Mix (OVERLAY), ColorRamp, Output). Every camera
ray meets the plane once and the path ends there, so the difference of the two render times
over the number of camera rays is the graph's cost per evaluation. The two are run in turn,
round after round (the machines here drift), on one thread; the median difference is quoted.

    python3 bench/nodes.py [--rounds 9] [--binary target/release/raytracer]
"""
import argparse
import json
import statistics
import subprocess
import tempfile
from pathlib import Path

RES, SPP = 512, 16

SCENE = """FORMAT raytracer 1
SCENE_SETTINGS
background_color 0 0 0
background_strength 0
filter_width 0.01
CAMERAS 1
name Camera
location 0 0 2
gaze 0 0 -1
up 0 1 0
focal 30
sensor 36 36
resolution {res} {res}
clip_start 0.1
clip_end 100
PLANES 1
name Plane
points 4
-2 -2 0
2 -2 0
-2 2 0
2 2 0
material_bsdf_emission 1
1 0.5 0.5 0.5 1 {textured}
{nodes}"""

GRAPH = """material_nodes 10
0 TexCoord
1 SeparateXYZ vector=@0.Generated
2 Math operation=MULTIPLY a=@1.X b=3
3 Math operation=SINE a=@2.Value
4 Math operation=MULTIPLY_ADD a=@3.Value b=0.5 c=0.5
5 Math operation=POWER a=@1.Y b=2.2
6 CombineColor red=@4.Value green=@5.Value blue=0.3
7 Mix data_type=RGBA blend_type=OVERLAY factor=0.6 a=@6.Color b=0.2,0.5,0.8
8 ValToRGB fac=@4.Value stops=0:1,0,0,1;0.5:0,1,0,1;1:0,0,1,1
9 Output color=@7.Result
"""


def render_ms(binary, scene, work):
    stats = work / "s.json"
    subprocess.run([binary, "render", scene, "-o", work / "o.exr", "--stats-json", stats, "--threads", "1",
                    "--spp", str(SPP), "--integrator", "path", "--quiet"], check=True)
    return json.loads(stats.read_text())["render_ms"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--binary", default="target/release/raytracer")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        plain, graph = work / "plain.txt", work / "graph.txt"
        plain.write_text(SCENE.format(res=RES, textured=0, nodes=""))
        graph.write_text(SCENE.format(res=RES, textured=1, nodes=GRAPH))
        rays = RES * RES * SPP
        diffs, times = [], []
        for _ in range(a.rounds):
            t0, t1 = render_ms(a.binary, plain, work), render_ms(a.binary, graph, work)
            times.append((t0, t1))
            diffs.append((t1 - t0) * 1e6 / rays)
    p, g = statistics.median(t[0] for t in times), statistics.median(t[1] for t in times)
    print(f"path tracer, {RES}x{RES}, {SPP} spp, 1 thread, {a.rounds} rounds: constant colour {p:.0f} ms, "
          f"10-node graph {g:.0f} ms (medians)")
    print(f"graph cost: {statistics.median(diffs):.1f} ns per shading point (median of the paired "
          f"differences; quartiles {statistics.quantiles(diffs, n=4)[0]:.1f}-{statistics.quantiles(diffs, n=4)[2]:.1f})")


if __name__ == "__main__":
    main()
