"""numpy implementation of the AgX Base (sRGB) formation formula, used to check the Rust
implementation (src/color/agx.rs) against Blender's baked LUT during development.

The formula is the published one (Troy Sobotka's AgX / SB2383 sigmoid, as further developed by
Eary Chow for Blender 4.0+): E-Gamut log2 grid (-10..+15 stops around 0.18) -> Rec.2020,
lower guard rail, inset matrix, log2 over -10..+6.5 stops, tunable sigmoid, 2.4 power,
40% hue restoration in HSV, outset matrix, Rec.709, sRGB lower guard rail, 1/2.4 power.

Usage: python agx_formula.py   (compares against Blender's LUT found in the bpy package; the
LUT is only read here for validation, never copied into the project)
"""
import numpy as np

EG_TO_XYZ = np.array([[0.7053968501, 0.1640413283, 0.08101774865],
                      [0.2801307241, 0.8202066415, -0.1003373656],
                      [-0.1037815116, -0.07290725703, 1.265746519]])
XYZ_TO_2020 = np.array([[1.7166634277958805, -0.3556733197301399, -0.2533680878902478],
                        [-0.6666738361988869, 1.6164557398246981, 0.0157682970961337],
                        [0.0176424817849772, -0.0427769763827532, 0.9422432810184308]])
R2020_TO_XYZ = np.array([[0.6369535067850740, 0.1446191846692331, 0.1688558539228734],
                         [0.2626983389565560, 0.6780087657728165, 0.0592928952706273],
                         [0.0000000000000000, 0.0280731358475570, 1.0608272349505707]])
XYZ_TO_709 = np.array([[3.24100323297635872776822907326277, -1.53739896948878551619088739244035, -0.49861588199636291962590917137277],
                       [-0.96922425220251640087809619217296, 1.87592998369517593992839010752505, 0.04155422634008471699518239006466],
                       [0.05563941985197547179797794569822, -0.20401120612390993835916219723003, 1.05714897718753331190555400098674]])
INSET = np.array([[0.856627153315983, 0.0951212405381588, 0.0482516061458583],
                  [0.137318972929847, 0.761241990602591, 0.101439036467562],
                  [0.11189821299995, 0.0767994186031903, 0.811302368396859]])
OUTSET = np.linalg.inv(np.array([[0.899796955911611, 0.0871996192028351, 0.013003424885555],
                                 [0.11142098895748, 0.875575586156966, 0.0130034248855548],
                                 [0.11142098895748, 0.0871996192028349, 0.801379391839686]]))
LUM_NEW = np.array([0.2589235355689848, 0.6104985346066525, 0.13057792982436284])
LUM_OLD = np.array([0.2658180370250449, 0.59846986045365, 0.1357121025213052])
R709_TO_2020 = XYZ_TO_2020 @ np.linalg.inv(XYZ_TO_709)   # dst_to_src in the sRGB guard rail

LO, HI, MID = -10.0, 6.5, 0.18
PX = -LO / (HI - LO)
PY = MID ** (1 / 2.4)
SLOPE = 2.4
POW = 1.5


def _scale(dx, dy, p=POW, s=SLOPE):
    return ((s * dx) ** -p * ((s * dx / dy) ** p - 1.0)) ** (-1.0 / p)


S_TOE = -_scale(PX, PY)
S_SH = _scale(1 - PX, 1 - PY)


def sigmoid(x):
    def ex(u, p=POW):
        return u / (1.0 + u ** p) ** (1.0 / p)
    with np.errstate(all='ignore'):
        toe = S_TOE * ex(SLOPE * (x - PX) / S_TOE) + PY
        sh = S_SH * ex(SLOPE * (x - PX) / S_SH) + PY
    lin = SLOPE * (x - PX) + PY
    return np.where(x < PX, toe, np.where(x <= PX, lin, sh))


def rgb_to_hsv(c):
    mx = c.max(-1); mn = c.min(-1); d = mx - mn
    r, g, b = c[..., 0], c[..., 1], c[..., 2]
    with np.errstate(all='ignore'):
        s = np.where(mx != 0, d / mx, 0)
        dr = ((mx - r) / 6 + d / 2) / d
        dg = ((mx - g) / 6 + d / 2) / d
        db = ((mx - b) / 6 + d / 2) / d
    h = db - dg
    h = np.where(mx == g, 1 / 3 + dr - db, h)
    h = np.where(mx == b, 2 / 3 + dg - dr, h)
    h = np.where(h < 0, h + 1, h); h = np.where(h > 1, h - 1, h)
    h = np.where(d == 0, 0, h)
    return np.stack([h, s, mx], -1)


def hsv_to_rgb(hsv):
    h, s, v = hsv[..., 0] * 6, hsv[..., 1], hsv[..., 2]
    h = np.where(h == 6, 0, h)
    i = np.floor(h); f = h - i
    j = v * (1 - s); k = v * (1 - s * f); l = v * (1 - s * (1 - f))
    opts = [np.stack(t, -1) for t in [(v, l, j), (k, v, j), (j, v, l), (j, k, v), (l, j, v), (v, j, k)]]
    out = np.zeros(hsv.shape)
    for n, o in enumerate(opts):
        out = np.where((i == n)[..., None], o, out)
    return out


def guard_2020(c, lum):
    Y = c @ lum
    inv = c.max(-1, keepdims=True) - c
    ycn = inv.max(-1) - inv @ lum + Y
    off = np.maximum(-c.min(-1, keepdims=True), 0)
    co = c + off
    invo = co.max(-1, keepdims=True) - co
    yn = invo.max(-1) - invo @ lum + co @ lum
    with np.errstate(all='ignore'):
        ratio = np.where(yn > ycn, ycn / yn, 1.0)
    return ratio[..., None] * co


def guard_709(c, lum):
    L = lambda x: (x @ R709_TO_2020.T) @ lum
    Y = L(c)
    inv = c.max(-1, keepdims=True) - c
    ycn = inv.max(-1) - L(inv) + Y
    with np.errstate(all='ignore'):
        w = np.clip(np.power(Y, 0.08), 0, 1)
    w = np.nan_to_num(w)
    Y = ycn + w * (Y - ycn)
    off = np.maximum(-c.min(-1, keepdims=True), 0)
    co = c + off
    invo = co.max(-1, keepdims=True) - co
    yn = L(co)
    yncn = invo.max(-1) - L(invo) + yn
    with np.errstate(all='ignore'):
        w2 = np.nan_to_num(np.clip(np.power(yn, 0.08), 0, 1))
    yn = yncn + w2 * (yn - yncn)
    with np.errstate(all='ignore'):
        ratio = np.where(yn > Y, Y / np.clip(yn, 1e-100, None), 1.0)
    return ratio[..., None] * co


def agx_lut_entry(t, lum=LUM_NEW, mix=0.4):
    """t: (...,3) LUT input (E-Gamut log2 -10..+15 stops) -> LUT output (sRGB LUT, 2.4-encoded)."""
    c = MID * 2.0 ** (t * 25.0 - 10.0)
    c = c @ (XYZ_TO_2020 @ EG_TO_XYZ).T
    c = guard_2020(c, lum)
    c = c @ INSET.T
    pre = rgb_to_hsv(c)
    with np.errstate(all='ignore'):
        lg = (np.log2(c / MID) - LO) / (HI - LO)
    c = sigmoid(lg)
    c = np.where(c >= 0, np.abs(c) ** 2.4, 0)
    c = np.nan_to_num(c)
    hsv = rgb_to_hsv(c)
    hsv[..., 0] = pre[..., 0] + mix * (hsv[..., 0] - pre[..., 0])
    c = hsv_to_rgb(hsv)
    c = c @ OUTSET.T
    c = c @ (XYZ_TO_709 @ R2020_TO_XYZ).T
    c = guard_709(c, lum)
    c = np.where(c >= 0, np.abs(c) ** (1 / 2.4), 0)
    return np.clip(np.nan_to_num(c), 0, 1)


if __name__ == '__main__':
    import importlib.util, os
    cm = os.path.join(os.path.dirname(importlib.util.find_spec('bpy').origin), '5.0', 'datafiles', 'colormanagement', 'luts', 'AgX_Base_sRGB.cube')
    rows = [list(map(float, l.split())) for l in open(cm) if l.strip() and (l[0].isdigit() or l[0] == '-')]
    lut = np.array(rows).reshape(57, 57, 57, 3)   # [b][g][r]
    n = 57
    g = np.arange(n) / (n - 1)
    B, G, R = np.meshgrid(g, g, g, indexing='ij')
    t = np.stack([R, G, B], -1)
    for name, lum in [('new lum', LUM_NEW), ('old lum', LUM_OLD)]:
        for mix in [0.4, 0.6]:
            ours = agx_lut_entry(t, lum, mix)
            d = np.abs(ours - lut)
            print(f'{name} mix {mix}: max {d.max():.2e} mean {d.mean():.2e} p99.9 {np.quantile(d, .999):.2e} n>1e-3 {(d > 1e-3).sum()}')
    ours = agx_lut_entry(t)
    d = np.abs(ours - lut).max(-1)
    idx = np.argsort(d.ravel())[::-1][:10]
    for i in idx:
        bi, gi, ri = np.unravel_index(i, d.shape)
        print((ri, gi, bi), lut[bi, gi, ri], ours[bi, gi, ri])
