//! Blender's "AgX" view transform (Blender 4.0 – 5.0, display "sRGB"), built from the
//! published formula.
//!
//! # What Blender does (read from its `config.ocio`)
//!
//! ```text
//! eg  = M_709→E-Gamut · rgb                      (the XYZ E↔D65 adaptations cancel)
//! t   = (log2(clamp(eg, 2^lo, 2^hi)) − lo) / (hi − lo),  lo = −12.47393, hi = 12.5260688117
//! d   = tetrahedral(AgX_Base_sRGB.cube (57³), t)  (output is Rec.1886, i.e. 2.4-power encoded)
//! out = sRGB_OETF(d^2.4)
//! ```
//!
//! # How the LUT is made (the AgX formula)
//!
//! The `.cube` file is baked by Eary Chow's `AgXBasesRGB.py` (github.com/EaryChow/AgX_LUT_Gen),
//! which develops Troy Sobotka's original AgX (github.com/sobotka/SB2383-Configuration-Generation).
//! For each grid point `t` (E-Gamut, log2 from −10 to +15 stops around 0.18):
//!
//! 1. decode `c = 0.18·2^(25t − 10)`, E-Gamut → XYZ D65 → Rec.2020;
//! 2. Rec.2020 lower "guard rail": offset negative components away, keeping luminance;
//! 3. inset matrix (chroma inset and rotation of the primaries);
//! 4. remember the HSV hue; log2 encode over −10 .. +6.5 stops around 0.18;
//! 5. Jed Smith's tunable sigmoid (pivot (10/16.5, 0.18^(1/2.4)), slope 2.4, toe and shoulder
//!    powers 1.5), then `^2.4` (linearise; negatives become 0);
//! 6. restore 60 % of the pre-formation hue (HSV hue lerped 40 % towards the formed hue);
//! 7. outset matrix (inverse of a second inset matrix), Rec.2020 → XYZ → Rec.709;
//! 8. Rec.709 lower guard rail, `^(1/2.4)`, clip to [0, 1].
//!
//! Blender 5.0.1's LUT was generated with the luminance weights of the *earlier* (pre June 2025)
//! generator (`0.2658…, 0.5985…, 0.1357…`); with them [`formation`] reproduces every one of the
//! 57³ entries to 1.7e-6 (the file has 7 decimals). This module evaluates that formula on the
//! same 57³ grid once, at first use, and interpolates it exactly the way OCIO does
//! (tetrahedral), so it matches Blender's pixels and not just its curve.

use glam::{DMat3, DVec3, Vec3, Vec3A};
use rayon::prelude::*;
use std::sync::OnceLock;

/// Grid size of Blender's `AgX_Base_sRGB.cube` (and of ours).
pub const LUT_SIZE: usize = 57;

/// OCIO `AllocationTransform lg2` range in front of the LUT (log2 of E-Gamut values):
/// `vars: [-12.47393, 12.5260688117]` in Blender's `config.ocio` (nearest f32 below).
pub const LG2_MIN: f32 = -12.473_93;
pub const LG2_MAX: f32 = 12.526_069;

const MID_GREY: f64 = 0.18;
/// Log range of the formation (stops around middle grey).
const LOG_MIN: f64 = -10.0;
const LOG_MAX: f64 = 6.5;
/// Log range of the LUT input encoding (stops around middle grey).
const LUT_LOG_MIN: f64 = -10.0;
const LUT_LOG_MAX: f64 = 15.0;
/// Share of the post-formation hue kept (the rest is the pre-formation hue).
const HUE_MIX: f64 = 0.4;
const SIGMOID_SLOPE: f64 = 2.4;
const SIGMOID_POWER: f64 = 1.5;

/// Row-major 3x3 matrix literal to glam's column-major `DMat3`.
fn rows(m: [[f64; 3]; 3]) -> DMat3 {
    DMat3::from_cols_array_2d(&m).transpose()
}

/// Matrices of Blender's `config.ocio` (what OCIO applies to the pixels).
fn config_709_to_egamut() -> DMat3 {
    // XYZ D65 -> Rec.709 ("Linear Rec.709" colour space).
    let xyz_to_709 = rows([
        [3.2409699, -1.5373832, -0.4986108],
        [-0.9692436, 1.8759675, 0.0415551],
        [0.0556301, -0.2039770, 1.0569715],
    ]);
    // XYZ D65 -> E-Gamut ("Linear FilmLight E-Gamut").
    let xyz_to_eg = rows([
        [1.5250528, -0.3159135, -0.1226583],
        [-0.5091526, 1.3333274, 0.1382844],
        [0.0957153, 0.0508974, 0.7879558],
    ]);
    xyz_to_eg * xyz_to_709.inverse()
}

/// Matrices and constants of the LUT generator (AgX_LUT_Gen).
struct Generator {
    eg_to_2020: DMat3,
    inset: DMat3,
    outset: DMat3,
    r2020_to_709: DMat3,
    r709_to_2020: DMat3,
    lum: DVec3,
    pivot_x: f64,
    pivot_y: f64,
    scale_toe: f64,
    scale_shoulder: f64,
}

impl Generator {
    fn new() -> Self {
        let eg_to_xyz = rows([
            [0.7053968501, 0.1640413283, 0.08101774865],
            [0.2801307241, 0.8202066415, -0.1003373656],
            [-0.1037815116, -0.07290725703, 1.265746519],
        ]);
        let xyz_to_2020 = rows([
            [1.7166634277958805, -0.3556733197301399, -0.2533680878902478],
            [-0.6666738361988869, 1.6164557398246981, 0.0157682970961337],
            [0.0176424817849772, -0.0427769763827532, 0.9422432810184308],
        ]);
        let r2020_to_xyz = rows([
            [0.636953506785074, 0.1446191846692331, 0.1688558539228734],
            [0.262698338956556, 0.6780087657728165, 0.0592928952706273],
            [0.0, 0.028073135847557, 1.0608272349505707],
        ]);
        let xyz_to_709 = rows([
            [3.241003232976359, -1.537398969488786, -0.498615881996363],
            [-0.969224252202516, 1.875929983695176, 0.041554226340085],
            [0.055639419851975, -0.204011206123910, 1.057148977187533],
        ]);
        // Troy Sobotka's SB2383 inset (as regenerated for Rec.2020 by Eary Chow).
        let inset = rows([
            [0.856627153315983, 0.0951212405381588, 0.0482516061458583],
            [0.137318972929847, 0.761241990602591, 0.101439036467562],
            [0.11189821299995, 0.0767994186031903, 0.811302368396859],
        ]);
        let outset = rows([
            [0.899796955911611, 0.0871996192028351, 0.013003424885555],
            [0.11142098895748, 0.875575586156966, 0.0130034248855548],
            [0.11142098895748, 0.0871996192028349, 0.801379391839686],
        ])
        .inverse();
        let pivot_x = -LOG_MIN / (LOG_MAX - LOG_MIN);
        let pivot_y = MID_GREY.powf(1.0 / 2.4);
        Generator {
            eg_to_2020: xyz_to_2020 * eg_to_xyz,
            inset,
            outset,
            r2020_to_709: xyz_to_709 * r2020_to_xyz,
            r709_to_2020: xyz_to_2020 * xyz_to_709.inverse(),
            // Rec.2020 luminance weights (CIE 2015 CMFs) used by the generator that baked
            // Blender 5.0's LUT.
            lum: DVec3::new(0.2658180370250449, 0.59846986045365, 0.1357121025213052),
            pivot_x,
            pivot_y,
            // Toe: limit (0,0); shoulder: limit (1,1); transition lengths 0.
            scale_toe: -sigmoid_scale(pivot_x, pivot_y),
            scale_shoulder: sigmoid_scale(1.0 - pivot_x, 1.0 - pivot_y),
        }
    }

    /// Jed Smith's tunable sigmoid as used by AgX (zero-length linear section).
    fn sigmoid(&self, x: f64) -> f64 {
        let hyperbolic = |u: f64| u / (1.0 + u.powf(SIGMOID_POWER)).powf(1.0 / SIGMOID_POWER);
        let d = x - self.pivot_x;
        if x < self.pivot_x {
            self.scale_toe * hyperbolic(SIGMOID_SLOPE * d / self.scale_toe) + self.pivot_y
        } else if x <= self.pivot_x {
            SIGMOID_SLOPE * d + self.pivot_y
        } else {
            self.scale_shoulder * hyperbolic(SIGMOID_SLOPE * d / self.scale_shoulder) + self.pivot_y
        }
    }

    /// Rec.2020 lower guard rail (`luminance_compenstation_bt2020.compensate_low_side`).
    fn guard_2020(&self, c: DVec3) -> DVec3 {
        let y = c.dot(self.lum);
        let inv = DVec3::splat(c.max_element()) - c;
        let y_comp = inv.max_element() - inv.dot(self.lum) + y;
        let offset = (-c.min_element()).max(0.0);
        let co = c + DVec3::splat(offset);
        let invo = DVec3::splat(co.max_element()) - co;
        let y_new = invo.max_element() - invo.dot(self.lum) + co.dot(self.lum);
        let ratio = if y_new > y_comp { y_comp / y_new } else { 1.0 };
        co * ratio
    }

    /// Rec.709 lower guard rail (`luminance_compenstation_srgb.compensate_low_side`): the
    /// compensation is faded out with `Y^0.08`. A negative luminance gives NaN there, which
    /// in the original leaves the colour unscaled (the comparison below is then false).
    fn guard_709(&self, c: DVec3) -> DVec3 {
        let lum = |x: DVec3| (self.r709_to_2020 * x).dot(self.lum);
        let lerp = |w: f64, a: f64, b: f64| a + w * (b - a);
        let mut y = lum(c);
        let inv = DVec3::splat(c.max_element()) - c;
        let y_comp = inv.max_element() - lum(inv) + y;
        y = lerp(y.powf(0.08).clamp(0.0, 1.0), y_comp, y);
        let offset = (-c.min_element()).max(0.0);
        let co = c + DVec3::splat(offset);
        let invo = DVec3::splat(co.max_element()) - co;
        let mut y_new = lum(co);
        let y_new_comp = invo.max_element() - lum(invo) + y_new;
        y_new = lerp(y_new.powf(0.08).clamp(0.0, 1.0), y_new_comp, y_new);
        let ratio = if y_new > y { y / y_new.max(1e-100) } else { 1.0 };
        co * ratio
    }

    /// One LUT entry: E-Gamut log input `t` (−10..+15 stops) to the 2.4-encoded Rec.709 output.
    fn formation(&self, t: DVec3) -> DVec3 {
        let lut_range = LUT_LOG_MAX - LUT_LOG_MIN;
        let mut c = (t * lut_range + DVec3::splat(LUT_LOG_MIN)).map(|e| MID_GREY * e.exp2());
        c = self.eg_to_2020 * c;
        c = self.guard_2020(c);
        c = self.inset * c;
        let pre_hue = rgb_to_hsv(c).x;
        let log = c.map(|v| ((v / MID_GREY).log2() - LOG_MIN) / (LOG_MAX - LOG_MIN));
        c = log.map(|v| {
            let s = self.sigmoid(v);
            // `basicFwd` exponent: negatives (and NaN) become 0.
            if s >= 0.0 {
                s.powf(2.4)
            } else {
                0.0
            }
        });
        let mut hsv = rgb_to_hsv(c);
        hsv.x = pre_hue + HUE_MIX * (hsv.x - pre_hue);
        c = hsv_to_rgb(hsv);
        c = self.outset * c;
        c = self.r2020_to_709 * c;
        c = self.guard_709(c);
        c.map(|v| if v >= 0.0 { v.powf(1.0 / 2.4).min(1.0) } else { 0.0 })
    }
}

/// Scale of one half of the sigmoid so that it passes through its limit point; `dx`, `dy` are
/// the distances from the pivot to the limit.
fn sigmoid_scale(dx: f64, dy: f64) -> f64 {
    let p = SIGMOID_POWER;
    let s = SIGMOID_SLOPE;
    ((s * dx).powf(-p) * ((s * dx / dy).powf(p) - 1.0)).powf(-1.0 / p)
}

/// HSV as `colour.RGB_to_HSV` computes it (hue in [0,1]).
fn rgb_to_hsv(c: DVec3) -> DVec3 {
    let mx = c.max_element();
    let d = mx - c.min_element();
    let s = if mx != 0.0 { d / mx } else { 0.0 };
    if d == 0.0 {
        return DVec3::new(0.0, s, mx);
    }
    let dr = ((mx - c.x) / 6.0 + d / 2.0) / d;
    let dg = ((mx - c.y) / 6.0 + d / 2.0) / d;
    let db = ((mx - c.z) / 6.0 + d / 2.0) / d;
    let mut h = db - dg;
    if mx == c.y {
        h = 1.0 / 3.0 + dr - db;
    }
    if mx == c.z {
        h = 2.0 / 3.0 + dg - dr;
    }
    if h < 0.0 {
        h += 1.0;
    }
    if h > 1.0 {
        h -= 1.0;
    }
    DVec3::new(h, s, mx)
}

/// Inverse of [`rgb_to_hsv`] (`colour.HSV_to_RGB`).
fn hsv_to_rgb(hsv: DVec3) -> DVec3 {
    let (s, v) = (hsv.y, hsv.z);
    let mut h = hsv.x * 6.0;
    if h == 6.0 {
        h = 0.0;
    }
    let i = h.floor();
    let f = h - i;
    let j = v * (1.0 - s);
    let k = v * (1.0 - s * f);
    let l = v * (1.0 - s * (1.0 - f));
    match i as i32 {
        0 => DVec3::new(v, l, j),
        1 => DVec3::new(k, v, j),
        2 => DVec3::new(j, v, l),
        3 => DVec3::new(j, k, v),
        4 => DVec3::new(l, j, v),
        5 => DVec3::new(v, j, k),
        _ => DVec3::ZERO,
    }
}

/// The AgX formation formula evaluated exactly (no table): LUT-domain input `t` (E-Gamut,
/// log2 over −10..+15 stops around 0.18, each in [0,1]) to the Rec.1886-encoded (2.4 power)
/// Rec.709 display value in [0,1]. This is what each entry of Blender's LUT holds.
pub fn formation(t: [f64; 3]) -> [f64; 3] {
    static GEN: OnceLock<Generator> = OnceLock::new();
    GEN.get_or_init(Generator::new)
        .formation(DVec3::from_array(t))
        .to_array()
}

/// The formation formula tabulated on the 57³ grid, with OCIO's tetrahedral interpolation.
pub struct AgxLut {
    /// `data[(b·N + g)·N + r]`, as in a `.cube` file (red fastest); 16-byte entries for
    /// single-load SIMD fetches.
    data: Vec<Vec3A>,
    /// E-Gamut-from-linear-Rec.709 matrix, f32.
    to_egamut: glam::Mat3,
}

impl std::fmt::Debug for AgxLut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "AgxLut({0}x{0}x{0})", LUT_SIZE)
    }
}

impl AgxLut {
    fn build() -> Self {
        let gen = Generator::new();
        let n = LUT_SIZE;
        let step = 1.0 / (n - 1) as f64;
        let mut data = vec![Vec3A::ZERO; n * n * n];
        data.par_chunks_mut(n * n).enumerate().for_each(|(b, plane)| {
            for g in 0..n {
                for r in 0..n {
                    let t = DVec3::new(r as f64 * step, g as f64 * step, b as f64 * step);
                    plane[g * n + r] = gen.formation(t).as_vec3().into();
                }
            }
        });
        AgxLut {
            data,
            to_egamut: config_709_to_egamut().as_mat3(),
        }
    }

    /// The table entry at grid index (r, g, b).
    pub fn entry(&self, r: usize, g: usize, b: usize) -> [f32; 3] {
        Vec3::from(self.data[(b * LUT_SIZE + g) * LUT_SIZE + r]).to_array()
    }

    /// Linear Rec.709 to the LUT input: E-Gamut, then OCIO's lg2 allocation.
    #[inline(always)]
    pub fn log_encode(&self, rgb: Vec3) -> Vec3 {
        let eg = self.to_egamut * rgb;
        let lo = LG2_MIN.exp2();
        let hi = LG2_MAX.exp2();
        let inv_range = 1.0 / (LG2_MAX - LG2_MIN);
        // f32::max/min map NaN to the bound (NaN pixels come out black).
        let clamp = |v: f32| v.max(lo).min(hi);
        let l = fast_log2(Vec3::new(clamp(eg.x), clamp(eg.y), clamp(eg.z)));
        ((l - Vec3A::splat(LG2_MIN)) * inv_range).into()
    }

    /// Tetrahedral interpolation of the table at `t` ∈ [0,1]³ (clamped).
    #[inline(always)]
    pub fn sample(&self, t: Vec3) -> Vec3 {
        const N: usize = LUT_SIZE;
        let p = Vec3A::from(t).clamp(Vec3A::ZERO, Vec3A::ONE) * (N - 1) as f32;
        // Lower cell corner, at most N-2 so that the upper corner exists (fraction 1 at t = 1).
        // p >= 0, so truncation is floor (via i32: much cheaper than a saturating f32->usize).
        let ri = (p.x as i32).min(N as i32 - 2) as usize;
        let gi = (p.y as i32).min(N as i32 - 2) as usize;
        let bi = (p.z as i32).min(N as i32 - 2) as usize;
        let fr = p.x - ri as f32;
        let fg = p.y - gi as f32;
        let fb = p.z - bi as f32;
        let base = (bi * N + gi) * N + ri;
        let d = &self.data[base..base + N * N + N + 2];
        const R: usize = 1;
        const G: usize = N;
        const B: usize = N * N;
        // Sort the axes by fraction (largest first); the walk from corner 000 to 111 goes
        // along them in that order (the tetrahedron containing the point). Ties give the same
        // value whichever way they are broken. Branch-free (selects), since the order is
        // unpredictable on real images.
        let mut a = (fr, R);
        let mut m = (fg, G);
        let mut c = (fb, B);
        if m.0 > a.0 {
            std::mem::swap(&mut a, &mut m);
        }
        if c.0 > m.0 {
            std::mem::swap(&mut m, &mut c);
        }
        if m.0 > a.0 {
            std::mem::swap(&mut a, &mut m);
        }
        let v = d[0] * (1.0 - a.0) + d[a.1] * (a.0 - m.0) + d[a.1 + m.1] * (m.0 - c.0) + d[R + G + B] * c.0;
        v.into()
    }

    /// Linear Rec.709 to the AgX display value, Rec.1886 encoded (raise to 2.4 for
    /// display-linear).
    #[inline]
    pub fn apply_encoded(&self, rgb: Vec3) -> Vec3 {
        self.sample(self.log_encode(rgb))
    }
}

/// log2 of three positive normal floats, to about 1e-7 absolute (libm's `log2f` would cost
/// a third of the AgX encode time). `x = 2^e·m` with `m ∈ [√½, √2)`, then
/// `ln m = 2·atanh(z)`, `z = (m−1)/(m+1)`, by its series (|z| ≤ 0.172, truncation error
/// below 1e-9); the series runs on the three lanes at once.
#[inline(always)]
fn fast_log2(x: Vec3) -> Vec3A {
    const SQRT_HALF_BITS: u32 = 0x3f35_04f3;
    let split = |v: f32| {
        let bits = v.to_bits();
        let e = (bits.wrapping_sub(SQRT_HALF_BITS) as i32) >> 23;
        (e as f32, f32::from_bits(bits.wrapping_sub((e as u32) << 23)))
    };
    let (ex, mx) = split(x.x);
    let (ey, my) = split(x.y);
    let (ez, mz) = split(x.z);
    let e = Vec3A::new(ex, ey, ez);
    let m = Vec3A::new(mx, my, mz);
    let z = (m - Vec3A::ONE) / (m + Vec3A::ONE);
    let z2 = z * z;
    let p = Vec3A::splat(1.0 / 7.0) + z2 * (1.0 / 9.0);
    let p = Vec3A::splat(1.0 / 5.0) + z2 * p;
    let p = Vec3A::splat(1.0 / 3.0) + z2 * p;
    let p = Vec3A::ONE + z2 * p;
    e + z * p * (2.0 * std::f32::consts::LOG2_E)
}

/// The shared table, built on first use (about 185k formula evaluations, in parallel).
pub fn lut() -> &'static AgxLut {
    static LUT: OnceLock<AgxLut> = OnceLock::new();
    LUT.get_or_init(AgxLut::build)
}

/// Blender's AgX view for the sRGB display: linear Rec.709 to the sRGB-encoded value in [0,1]
/// (before 8-bit quantisation).
#[inline]
pub fn agx_srgb(rgb: Vec3) -> Vec3 {
    let d = lut().apply_encoded(rgb);
    let f = |v: f32| super::srgb::linear_to_srgb(v.max(0.0).powf(2.4));
    Vec3::new(f(d.x), f(d.y), f(d.z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::srgb::quantize_u8;

    fn agx8(rgb: [f32; 3]) -> [u8; 3] {
        let v = agx_srgb(Vec3::from_array(rgb));
        [quantize_u8(v.x), quantize_u8(v.y), quantize_u8(v.z)]
    }

    #[test]
    fn fast_log2_is_accurate() {
        let lo = LG2_MIN.exp2();
        let hi = LG2_MAX.exp2();
        let mut x = lo;
        let mut worst = 0.0f64;
        let err = |x: f32| {
            let l = fast_log2(Vec3::new(x, x * 1.5, x * 0.75));
            let e = |got: f32, v: f32| (got as f64 - (v as f64).log2()).abs();
            e(l.x, x).max(e(l.y, x * 1.5)).max(e(l.z, x * 0.75))
        };
        while x <= hi / 1.5 {
            worst = worst.max(err(x));
            x *= 1.000_37;
        }
        for x in [lo / 0.75, 1.0, 0.5, 2.0, std::f32::consts::FRAC_1_SQRT_2, 0.18] {
            worst = worst.max(err(x));
        }
        assert!(worst < 2e-6, "{worst}");
    }

    #[test]
    fn hsv_round_trip() {
        for c in [
            DVec3::new(0.2, 0.5, 0.9),
            DVec3::new(0.9, 0.1, 0.4),
            DVec3::new(0.3, 0.3, 0.3),
            DVec3::new(0.0, 0.7, 0.1),
        ] {
            let back = hsv_to_rgb(rgb_to_hsv(c));
            assert!((back - c).abs().max_element() < 1e-12, "{c} {back}");
        }
    }

    #[test]
    fn sigmoid_hits_pivot_and_limits() {
        let g = Generator::new();
        assert!((g.sigmoid(g.pivot_x) - g.pivot_y).abs() < 1e-12);
        assert!(g.sigmoid(0.0).abs() < 1e-9);
        assert!((g.sigmoid(1.0) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn grey_stays_grey_and_matches_blender_diagonal() {
        // Diagonal of Blender's LUT at a few grid points (docs/blender-conventions.md §9).
        for (i, want) in [
            (0, 0.0),
            (10, 0.07399),
            (18, 0.25656),
            (20, 0.34701),
            (28, 0.78531),
            (36, 0.98595),
        ] {
            let t = i as f64 / 56.0;
            let d = formation([t, t, t]);
            // Grey stays grey to the precision of the generator's matrices.
            assert!((d[0] - d[1]).abs() < 5e-5 && (d[1] - d[2]).abs() < 5e-5, "{d:?}");
            assert!((d[1] - want).abs() < 1e-5, "i={i}: {} vs {want}", d[1]);
        }
    }

    #[test]
    fn documented_blender_values() {
        // Blender 5.0.1 8-bit output, docs/blender-conventions.md §9.
        let cases: [([f32; 3], [u8; 3]); 7] = [
            ([1.0, 0.0, 0.0], [219, 57, 33]),
            ([0.0, 1.0, 0.0], [110, 197, 81]),
            ([0.0, 0.0, 1.0], [20, 86, 209]),
            ([10.0, 0.0, 0.0], [255, 190, 181]),
            ([0.1791; 3], [117; 3]),
            ([1.0041; 3], [197; 3]),
            ([15.94; 3], [255; 3]),
        ];
        for (rgb, want) in cases {
            let got = agx8(rgb);
            for c in 0..3 {
                assert!(
                    (got[c] as i32 - want[c] as i32).abs() <= 1,
                    "{rgb:?}: got {got:?}, Blender {want:?}"
                );
            }
        }
    }

    #[test]
    fn lut_interpolation_reproduces_grid() {
        let l = lut();
        let n = (LUT_SIZE - 1) as f32;
        for (r, g, b) in [(0, 0, 0), (3, 40, 17), (56, 56, 56), (20, 21, 22)] {
            let t = Vec3::new(r as f32 / n, g as f32 / n, b as f32 / n);
            let got = l.sample(t);
            let want = Vec3::from_array(l.entry(r, g, b));
            assert!((got - want).abs().max_element() < 1e-5);
        }
    }
}
