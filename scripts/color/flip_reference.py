"""Generate the FLIP fixtures of tests/flip_vs_nvidia.rs: small reference/test PNG pairs and
NVIDIA flip-evaluator's LDR-FLIP means for them (tests/data/flip/flip_reference.json).

Run with the project venv (flip-evaluator, pillow, numpy; bpy for the re-rendered tests):
    .venv/bin/python scripts/color/flip_reference.py            # regenerate images + values
    .venv/bin/python scripts/color/flip_reference.py --values   # only recompute the values

References are 256x144 Lanczos reductions of the course's expected Blender renders
(/work/shared/scenes/course/expected/TestN.png). Tests are degraded versions (blur, noise,
colour shift, JPEG, 1-pixel shift) and genuinely different renders: the same .blend rendered
by Cycles at 256x144 with 24 samples, no denoising.
"""
import argparse
import json
import os

import numpy as np
from PIL import Image, ImageFilter

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
OUT = os.path.join(ROOT, 'tests', 'data', 'flip')
COURSE = '/work/shared/scenes/course'
W, H = 256, 144

# (reference scene, test kind) pairs.
PAIRS = [
    (1, 'blur'), (1, 'noise'), (1, 'render'),
    (2, 'colour'), (2, 'jpeg'), (2, 'render'),
    (3, 'shift'), (3, 'noise_low'), (3, 'render'),
]


def ref_name(n):
    return f'ref_test{n}.png'


def test_name(n, kind):
    return f'test{n}_{kind}.png'


def make_reference(n):
    im = Image.open(os.path.join(COURSE, 'expected', f'Test{n}.png')).convert('RGB')
    return im.resize((W, H), Image.LANCZOS)


def render_small(n, samples=24):
    import bpy
    bpy.ops.wm.open_mainfile(filepath=os.path.join(COURSE, f'Test{n}.blend'))
    bpy.ops.file.find_missing_files(directory=COURSE)   # textures sit next to the .blend files
    sc = bpy.context.scene
    sc.render.resolution_x, sc.render.resolution_y, sc.render.resolution_percentage = W, H, 100
    sc.cycles.samples = samples
    sc.cycles.use_denoising = False
    sc.cycles.device = 'CPU'
    sc.cycles.seed = 7
    sc.render.threads_mode = 'FIXED'
    sc.render.threads = 2
    s = sc.render.image_settings
    s.file_format = 'PNG'
    s.color_mode = 'RGB'
    s.color_depth = '8'
    path = os.path.join(OUT, test_name(n, 'render'))
    sc.render.filepath = path
    bpy.ops.render.render(write_still=True)
    return Image.open(path).convert('RGB')


def degrade(ref, kind, rng):
    a = np.asarray(ref).astype(np.float64)
    if kind == 'blur':
        return ref.filter(ImageFilter.GaussianBlur(1.5))
    if kind == 'noise':
        a = a + rng.normal(0, 10.0, a.shape)
    elif kind == 'noise_low':
        a = a + rng.normal(0, 3.0, a.shape)
    elif kind == 'colour':
        a = 255.0 * (a / 255.0) ** 1.1 * np.array([1.06, 0.98, 0.90])
    elif kind == 'shift':
        a = np.roll(a, 1, axis=1)
        a[:, 0] = a[:, 1]
    elif kind == 'jpeg':
        import io
        buf = io.BytesIO()
        ref.save(buf, 'JPEG', quality=15)
        return Image.open(buf).convert('RGB')
    else:
        raise ValueError(kind)
    return Image.fromarray(np.clip(np.rint(a), 0, 255).astype(np.uint8))


def ssim_numpy(a, b):
    """Independent SSIM (Wang et al. 2004): Rec.601 luma, 11x11 Gaussian sigma 1.5, K1 0.01,
    K2 0.03, L = 1, mean over the 'valid' region."""
    def luma(x):
        return (0.299 * x[..., 0] + 0.587 * x[..., 1] + 0.114 * x[..., 2]).astype(np.float64)
    g = np.exp(-np.arange(-5, 6) ** 2 / (2 * 1.5 ** 2))
    g /= g.sum()

    def filt(x):
        x = np.apply_along_axis(lambda r: np.convolve(r, g, mode='valid'), 1, x)
        return np.apply_along_axis(lambda c: np.convolve(c, g, mode='valid'), 0, x)
    x, y = luma(a), luma(b)
    mx, my = filt(x), filt(y)
    vx, vy, cxy = filt(x * x) - mx ** 2, filt(y * y) - my ** 2, filt(x * y) - mx * my
    c1, c2 = 0.01 ** 2, 0.03 ** 2
    m = ((2 * mx * my + c1) * (2 * cxy + c2)) / ((mx ** 2 + my ** 2 + c1) * (vx + vy + c2))
    return float(m.mean())


def psnr_numpy(a, b):
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return float('inf') if mse == 0 else 10 * np.log10(1.0 / mse)


def as_float(path):
    return np.asarray(Image.open(path).convert('RGB')).astype(np.float32) / 255.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--values', action='store_true', help='only recompute the FLIP values')
    args = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    if not args.values:
        rng = np.random.default_rng(11)
        for n in sorted({p[0] for p in PAIRS}):
            make_reference(n).save(os.path.join(OUT, ref_name(n)), optimize=True)
        for n, kind in PAIRS:
            ref = Image.open(os.path.join(OUT, ref_name(n))).convert('RGB')
            if kind == 'render':
                img = render_small(n)
            else:
                img = degrade(ref, kind, rng)
            img.save(os.path.join(OUT, test_name(n, kind)), optimize=True)

    import flip_evaluator as flip
    pairs = []
    for i, (n, kind) in enumerate(PAIRS):
        r = as_float(os.path.join(OUT, ref_name(n)))
        t = as_float(os.path.join(OUT, test_name(n, kind)))
        # evaluate() linearises its inputs in place: pass copies.
        emap, mean, params = flip.evaluate(r.copy(), t.copy(), 'LDR', applyMagma=False)
        emap = np.asarray(emap, dtype=np.float32).reshape(r.shape[:2])
        pairs.append({'reference': ref_name(n), 'test': test_name(n, kind), 'mean': float(mean),
                      'p50': float(np.quantile(emap, 0.5)), 'p99': float(np.quantile(emap, 0.99)),
                      'max': float(emap.max()), 'psnr': psnr_numpy(r, t), 'ssim': ssim_numpy(r, t)})
        print(f'{test_name(n, kind):24s} FLIP mean {mean:.6f}  (ppd {params["ppd"]:.4f})')
        if i == 0:
            # Keep one full error map (16-bit) to compare per pixel, and the magma colours the
            # tool produced for it (index round(255 e) -> colour).
            Image.fromarray(np.rint(np.clip(emap, 0, 1) * 65535).astype(np.uint16)).save(
                os.path.join(OUT, 'errormap_' + test_name(n, kind)))
            magma, _, _ = flip.evaluate(r.copy(), t.copy(), 'LDR', applyMagma=True)
            idx = (np.clip(emap, 0, 1) * 255 + 0.5).astype(int) % 256
            samples = {}
            for k, c in zip(idx.ravel(), magma.reshape(-1, 3)):
                samples.setdefault(int(k), [float(v) for v in c])
    doc = {
        'about': 'NVIDIA flip-evaluator LDR-FLIP means; generated by scripts/color/flip_reference.py',
        'flip_evaluator_version': __import__('importlib.metadata').metadata.version('flip-evaluator'),
        'ppd': float(params['ppd']),
        'pairs': pairs,
        'errormap': {'file': 'errormap_' + test_name(*PAIRS[0]), 'reference': ref_name(PAIRS[0][0]),
                     'test': test_name(*PAIRS[0]), 'scale': 65535},
        'magma_samples': {str(k): v for k, v in sorted(samples.items())},
    }
    with open(os.path.join(OUT, 'flip_reference.json'), 'w') as f:
        json.dump(doc, f, indent=1)
        f.write('\n')
    total = sum(os.path.getsize(os.path.join(OUT, p)) for p in os.listdir(OUT))
    print(f'fixtures in {OUT}: {total / 1e6:.2f} MB')


if __name__ == '__main__':
    main()
