//! The AgX formation formula of Blender's `AgX_Base_sRGB.cube` (see [`super::agx`] for what it
//! is and where it comes from), and the 57³ table of it.
//!
//! This file depends on nothing but `std` and `glam` because it is compiled twice: by the
//! library (for [`Generator::formation`], which the tests compare the table against, and for
//! the `config.ocio` input matrix), and by the package's `build.rs` (`#[path]`-included), which
//! evaluates [`table`] at compile time and writes it to `$OUT_DIR/agx_lut.bin`. The renderer
//! then embeds the finished table (`include_bytes!`) instead of spending ~185k formula
//! evaluations (~20 libm `pow`/`exp2`/`log2` each, about 40 ms of wall time on 2 threads) at
//! the start of every AgX encode. The evaluation is plain f64 arithmetic (Rust never fuses it
//! into FMAs) plus libm's `pow`/`exp2`/`log2`, which the build script and the binary share
//! since the binary is built where it runs; so the baked table has the bits run-time
//! evaluation would give.

use glam::{DMat3, DVec3};

/// Grid size of Blender's `AgX_Base_sRGB.cube` (and of ours).
pub const LUT_SIZE: usize = 57;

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
pub fn config_709_to_egamut() -> DMat3 {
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
pub struct Generator {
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
    pub fn new() -> Self {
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
    pub fn formation(&self, t: DVec3) -> DVec3 {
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

/// HSV as `colour.RGB_to_HSV` computes it (hue in [0, 1]).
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

/// The formula on the `LUT_SIZE`³ grid, `t = index / (LUT_SIZE − 1)`, rounded to f32, in
/// `.cube` order: entry `(b·N + g)·N + r` (red fastest).
// build.rs calls it; the library only in its tests.
#[cfg_attr(not(test), allow(dead_code))]
pub fn table() -> Vec<[f32; 3]> {
    let gen = Generator::new();
    let n = LUT_SIZE;
    let step = 1.0 / (n - 1) as f64;
    let mut data = Vec::with_capacity(n * n * n);
    for b in 0..n {
        for g in 0..n {
            for r in 0..n {
                let t = DVec3::new(r as f64 * step, g as f64 * step, b as f64 * step);
                data.push(gen.formation(t).as_vec3().to_array());
            }
        }
    }
    data
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
