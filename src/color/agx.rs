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
//! 57³ entries to 1.7e-6 (the file has 7 decimals). The formula lives in `agx_formula.rs`;
//! the package's `build.rs` evaluates it on the same 57³ grid at compile time and this module
//! embeds the result, so the table costs nothing at run time (evaluating it at first use took
//! about 40 ms of wall time on 2 threads, more than the PNG encoding of a 960x540 image). The
//! table is interpolated exactly the way OCIO does (tetrahedral), so it matches Blender's
//! pixels and not just its curve.

use super::agx_formula::{config_709_to_egamut, Generator};
use glam::{DVec3, Vec3, Vec3A};
use std::sync::OnceLock;

pub use super::agx_formula::LUT_SIZE;

const LUT_LEN: usize = LUT_SIZE * LUT_SIZE * LUT_SIZE;

/// The table as `build.rs` wrote it: `LUT_LEN` entries of four little-endian f32 (r, g, b, 0),
/// in `.cube` order (red fastest).
static LUT_BYTES: &[u8; LUT_LEN * 16] = include_bytes!(concat!(env!("OUT_DIR"), "/agx_lut.bin"));

/// [`LUT_BYTES`] decoded into the table's entries. Decoding costs ~1.5 ms once per process
/// (mostly page faults on the new 3 MB); using the bytes in place would need `unsafe`,
/// which nothing else in the crate does, for a saving that is lost in any render.
fn embedded_table() -> Vec<Vec3A> {
    LUT_BYTES
        .chunks_exact(16)
        .map(|e| {
            let f = |k: usize| f32::from_le_bytes([e[4 * k], e[4 * k + 1], e[4 * k + 2], e[4 * k + 3]]);
            Vec3A::new(f(0), f(1), f(2))
        })
        .collect()
}

/// OCIO `AllocationTransform lg2` range in front of the LUT (log2 of E-Gamut values):
/// `vars: [-12.47393, 12.5260688117]` in Blender's `config.ocio` (nearest f32 below).
pub const LG2_MIN: f32 = -12.473_93;
pub const LG2_MAX: f32 = 12.526_069;

/// The AgX formation formula evaluated exactly (no table): LUT-domain input `t` (E-Gamut,
/// log2 over −10..+15 stops around 0.18, each in [0, 1]) to the Rec.1886-encoded (2.4 power)
/// Rec.709 display value in [0, 1]. This is what each entry of Blender's LUT holds.
pub fn formation(t: [f64; 3]) -> [f64; 3] {
    static GEN: OnceLock<Generator> = OnceLock::new();
    GEN.get_or_init(Generator::new)
        .formation(DVec3::from_array(t))
        .to_array()
}

/// The formation formula tabulated on the 57³ grid, with OCIO's tetrahedral interpolation.
pub struct AgxLut {
    /// `data[(b·N + g)·N + r]`, as in a `.cube` file (red fastest); 16-byte entries for
    /// single-load SIMD fetches. Baked by `build.rs`, embedded in the binary.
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
    /// The embedded table (no formula evaluation) and the input matrix.
    fn build() -> Self {
        AgxLut {
            data: embedded_table(),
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

    /// Tetrahedral interpolation of the table at `t` ∈ [0, 1]³ (clamped).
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

/// The shared table (the embedded entries and the input matrix, set up on first use).
pub fn lut() -> &'static AgxLut {
    static LUT: OnceLock<AgxLut> = OnceLock::new();
    LUT.get_or_init(AgxLut::build)
}

/// Blender's AgX view for the sRGB display: linear Rec.709 to the sRGB-encoded value in [0, 1]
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
    fn embedded_table_is_the_formula() {
        // build.rs baked the table; it must hold exactly the formula's f32 values.
        let want = crate::color::agx_formula::table();
        let got = embedded_table();
        assert_eq!(got.len(), want.len());
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            assert_eq!(g.to_array().map(f32::to_bits), w.map(f32::to_bits), "entry {i}");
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
