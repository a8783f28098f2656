"""Generate tests/data/color/blender_views.json: Blender's own 8-bit output for known linear
colours under several view transforms (used by tests/color_vs_blender.rs).

Run with the project venv (bpy 5.0.1):
    .venv/bin/python scripts/color/blender_views.py [--out tests/data/color/blender_views.json]

How: a 32x32 float texture (linear Rec.709) holds the test colours; Cycles renders it through an
emission shader on a plane that exactly fills an orthographic camera (1 spp, filter width 0.01,
'Closest' interpolation, dither 0), so each output pixel is one input texel. The render is saved
as an 8-bit PNG, which applies the scene's view transform, exposure and gamma exactly as any
Blender render does. A 32-bit EXR render of the same scene checks that the texels arrive
unchanged (EXR output is scene-linear, the view transform does not reach it).
"""
import argparse
import json
import os
import sys
import tempfile

import numpy as np

import bpy  # noqa: E402  (after numpy on purpose: bpy pins its own numpy ABI)

N = 32
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# (view, exposure, gamma) combinations; names are Blender's.
VIEWS = [
    ('AgX', 0.0, 1.0),
    ('AgX', 1.5, 1.0),
    ('AgX', -1.0, 1.8),
    ('Standard', 0.0, 1.0),
    ('Standard', 1.0, 1.0),
    ('Standard', 0.0, 2.0),
    ('Raw', 0.0, 1.0),
]


def make_inputs():
    rng = np.random.default_rng(2024)
    vals = []
    groups = {}

    def add(name, rows):
        start = len(vals)
        vals.extend([list(map(float, r)) for r in rows])
        groups[name] = [start, len(vals)]

    add('grey_ramp', [[g, g, g] for g in 2.0 ** np.linspace(-14, 10, 256)])
    add('linear_ramp', [[g, g, g] for g in np.linspace(0, 1, 64)])
    named = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [10, 0, 0],
             [0.001] * 3, [0.0101] * 3, [0.0504] * 3, [0.1791] * 3, [0.499] * 3,
             [1.0041] * 3, [1.9878] * 3, [4.0] * 3, [15.94] * 3, [0.18] * 3]
    for k in range(-6, 7):
        s = 2.0 ** k
        for c in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 1, 1], [1, 0, 1], [1, 1, 0]):
            named.append([s * v for v in c])
    add('named', named)
    k = N * N - len(vals)
    c = rng.random((k, 3)) ** 3
    c[: k // 3, 0] = 0.0               # a zero channel: outside-gamut-ish saturated colours
    c[k // 3: 2 * k // 3, 1] *= 0.02   # one very small channel
    c *= 2.0 ** rng.uniform(-6, 6, (k, 1))
    add('random_hdr', c)
    arr = np.array(vals, dtype=np.float32)
    assert arr.shape == (N * N, 3)
    return arr, groups


def setup_scene(tex_rows, view, exposure, gamma):
    """tex_rows: (N, N, 3) float32, row 0 = top of the rendered image."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    sc = bpy.context.scene
    sc.render.engine = 'CYCLES'
    sc.cycles.device = 'CPU'
    sc.cycles.samples = 1
    sc.cycles.use_denoising = False
    sc.cycles.use_adaptive_sampling = False
    sc.cycles.max_bounces = 0
    sc.cycles.filter_width = 0.01
    sc.render.threads_mode = 'FIXED'
    sc.render.threads = 2
    sc.render.resolution_x = sc.render.resolution_y = N
    sc.render.resolution_percentage = 100
    sc.render.dither_intensity = 0.0
    sc.view_settings.view_transform = view
    sc.view_settings.look = 'None'
    sc.view_settings.exposure = exposure
    sc.view_settings.gamma = gamma
    sc.display_settings.display_device = 'sRGB'
    w = bpy.data.worlds.new('W')
    sc.world = w
    w.use_nodes = True
    bg = w.node_tree.nodes['Background']
    bg.inputs['Color'].default_value = (0, 0, 0, 1)
    bg.inputs['Strength'].default_value = 0.0

    cam = bpy.data.cameras.new('Cam')
    cam.type = 'ORTHO'
    cam.ortho_scale = 2.0
    co = bpy.data.objects.new('Cam', cam)
    sc.collection.objects.link(co)
    co.location = (0, 0, 5)
    sc.camera = co

    img = bpy.data.images.new('vals', N, N, alpha=True, float_buffer=True)
    img.colorspace_settings.name = 'Linear Rec.709'
    rgba = np.ones((N, N, 4), np.float32)
    rgba[..., :3] = tex_rows[::-1]          # Blender image rows start at the bottom
    img.pixels.foreach_set(rgba.ravel())

    m = bpy.data.materials.new('T')
    m.use_nodes = True
    nt = m.node_tree
    nt.nodes.clear()
    out = nt.nodes.new('ShaderNodeOutputMaterial')
    em = nt.nodes.new('ShaderNodeEmission')
    em.inputs['Strength'].default_value = 1.0
    it = nt.nodes.new('ShaderNodeTexImage')
    it.image = img
    it.interpolation = 'Closest'
    tc = nt.nodes.new('ShaderNodeTexCoord')
    nt.links.new(tc.outputs['UV'], it.inputs['Vector'])
    nt.links.new(it.outputs['Color'], em.inputs['Color'])
    nt.links.new(em.outputs[0], out.inputs['Surface'])

    me = bpy.data.meshes.new('P')
    me.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    me.update()
    uvl = me.uv_layers.new(name='UVMap')
    uv = [(0, 0), (1, 0), (1, 1), (0, 1)]
    for li, loop in enumerate(me.loops):
        uvl.data[li].uv = uv[loop.vertex_index]
    me.materials.append(m)
    sc.collection.objects.link(bpy.data.objects.new('P', me))
    return sc


def render(sc, path, fmt):
    s = sc.render.image_settings
    if fmt == 'PNG':
        s.file_format = 'PNG'
        s.color_depth = '8'
        s.color_mode = 'RGB'
    else:
        s.file_format = 'OPEN_EXR'
        s.color_depth = '32'
        s.exr_codec = 'NONE'
        s.color_mode = 'RGB'
    sc.render.filepath = path
    bpy.ops.render.render(write_still=True)
    if fmt == 'PNG':
        from PIL import Image
        return np.asarray(Image.open(path).convert('RGB')).astype(int)
    im = bpy.data.images.load(path)
    w, h = im.size
    px = np.array(im.pixels[:], dtype=np.float32).reshape(h, w, -1)[::-1, :, :3]
    bpy.data.images.remove(im)
    return px


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--out', default=os.path.join(ROOT, 'tests', 'data', 'color', 'blender_views.json'))
    args = ap.parse_args(sys.argv[sys.argv.index('--') + 1:] if '--' in sys.argv else sys.argv[1:])
    inputs, groups = make_inputs()
    tex = inputs.reshape(N, N, 3)
    tmp = tempfile.mkdtemp(prefix='blender_views_')

    sc = setup_scene(tex, 'AgX', 0.0, 1.0)
    lin = render(sc, os.path.join(tmp, 'check.exr'), 'EXR')
    err = float(np.abs(lin - tex).max())
    rel = float((np.abs(lin - tex) / np.maximum(np.abs(tex), 1e-6)).max())
    print(f'EXR readback: max |EXR - input| = {err:.3g}, max relative {rel:.3g}')
    assert rel < 1e-4, 'texels do not reach the film unchanged; fixture would be meaningless'

    outputs = []
    for view, exposure, gamma in VIEWS:
        sc = setup_scene(tex, view, exposure, gamma)
        px = render(sc, os.path.join(tmp, f'{view}_{exposure}_{gamma}.png'), 'PNG')
        outputs.append({'view': view, 'exposure': exposure, 'gamma': gamma,
                        'rgb8': px.reshape(-1).tolist()})
        print('rendered', view, exposure, gamma)

    doc = {
        'about': 'Blender 5.0.1 (bpy) 8-bit sRGB-display output for linear Rec.709 inputs; '
                 'generated by scripts/color/blender_views.py (Cycles emission render, dither 0).',
        'blender_version': bpy.app.version_string,
        'inputs': [[float(f'{v:.9g}') for v in row] for row in inputs.tolist()],
        'groups': groups,
        'outputs': outputs,
    }
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, 'w') as f:
        json.dump(doc, f, separators=(',', ':'))
        f.write('\n')
    print('wrote', args.out, os.path.getsize(args.out), 'bytes')


if __name__ == '__main__':
    main()
