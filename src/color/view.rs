//! View transforms and the display encoding of the film (Blender's colour management for the
//! "sRGB" display, 8-bit output).
//!
//! Order of operations, as in Blender (`docs/blender-conventions.md` §9):
//! `x · 2^exposure` → view transform → `v^(1/gamma)` → `round(255·v)`.
//! Blender's dither (`render.dither_intensity`) adds noise of up to ±0.84 levels before the
//! rounding ([`Display::with_dither`]), so that smooth gradients and flat areas keep their
//! mean level instead of snapping to the nearest one.

use super::agx;
use super::ocio::Processor;
use super::srgb::{linear_to_srgb, quantize_u8, srgb_to_linear_f64};
use glam::Vec3;
use rayon::prelude::*;
use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

/// How scene-linear Rec.709 values become display values.
#[derive(Clone, Debug, Default)]
pub enum ViewTransform {
    /// Blender's default "AgX" (AgX Base, sRGB display).
    #[default]
    AgX,
    /// Blender's "Standard": the sRGB OETF of the clipped value.
    Standard,
    /// A plain power `clip(x)^(1/γ)` (not a Blender view; γ = 2.2 by default).
    Gamma(f32),
    /// Blender's "Raw": the clipped value, no encoding.
    Raw,
    /// Any display, view and look of an OCIO config (Filmic, Khronos PBR Neutral, False
    /// Color, the looks, Display P3, ...): see [`super::ocio`].
    Config(Arc<Processor>),
}

impl PartialEq for ViewTransform {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (ViewTransform::Config(a), ViewTransform::Config(b)) => Arc::ptr_eq(a, b),
            (ViewTransform::Gamma(a), ViewTransform::Gamma(b)) => a == b,
            (a, b) => std::mem::discriminant(a) == std::mem::discriminant(b),
        }
    }
}

impl ViewTransform {
    /// Exponent of [`ViewTransform::Gamma`] when none is given.
    pub const DEFAULT_GAMMA: f32 = 2.2;
}

impl fmt::Display for ViewTransform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ViewTransform::AgX => write!(f, "AgX"),
            ViewTransform::Standard => write!(f, "Standard"),
            ViewTransform::Gamma(g) => write!(f, "gamma={g}"),
            ViewTransform::Raw => write!(f, "Raw"),
            ViewTransform::Config(p) => write!(f, "{}", p.name),
        }
    }
}

/// Error of [`ViewTransform::from_str`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("unknown view transform {0:?} (expected agx, standard, raw, gamma or gamma=<exponent>)")]
pub struct ParseViewError(pub String);

impl FromStr for ViewTransform {
    type Err = ParseViewError;

    /// Case-insensitive: `agx`, `standard`, `raw`, `gamma` (γ = 2.2), `gamma=2.4`,
    /// `gamma:2.4` or `gamma2.4`. Blender's names "AgX", "Standard", "Raw" parse as well.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let t = s.trim().to_ascii_lowercase();
        let err = || ParseViewError(s.to_string());
        match t.as_str() {
            "agx" | "agx base" | "agx base srgb" => return Ok(ViewTransform::AgX),
            "standard" => return Ok(ViewTransform::Standard),
            "raw" => return Ok(ViewTransform::Raw),
            "gamma" => return Ok(ViewTransform::Gamma(Self::DEFAULT_GAMMA)),
            _ => {}
        }
        if let Some(rest) = t.strip_prefix("gamma") {
            let num = rest.trim_start_matches(['=', ':', ' ']);
            let g: f32 = num.parse().map_err(|_| err())?;
            if g.is_finite() && g > 0.0 {
                return Ok(ViewTransform::Gamma(g));
            }
        }
        Err(err())
    }
}

/// Film-to-display settings: Blender's view transform, view exposure (stops), display
/// gamma (`view_settings.gamma`, 1 by default) and dither intensity (0 here; Blender's
/// default, 1, comes with the scene).
#[derive(Clone, Debug, PartialEq)]
pub struct Display {
    pub view: ViewTransform,
    pub exposure_ev: f32,
    pub gamma: f32,
    pub dither: f32,
}

impl Default for Display {
    fn default() -> Self {
        Display {
            view: ViewTransform::AgX,
            exposure_ev: 0.0,
            gamma: 1.0,
            dither: 0.0,
        }
    }
}

/// Blender's dither amplitude at intensity 1, in display units (`0.0033`, about 0.84 of an
/// 8-bit level; `imbuf`'s `float_to_byte_dither`).
const DITHER_SCALE: f32 = 0.0033;

/// Blender's dither noise for pixel `index`: a triangular distribution on (−1, 1) (from a
/// uniform one by `sign(o)·(√|o| − 1)`), the same for the three channels. Blender hashes
/// the pixel's coordinates; any well-mixed hash of the position gives the same statistics,
/// and a pure function of it keeps the image independent of the thread count.
#[inline]
fn dither_noise(index: u32) -> f32 {
    let u = crate::sampling::sampler::hash_to_unit(&[index, 0x6469_7468]);
    let o = 2.0 * u - 1.0;
    (o.abs().sqrt() - 1.0).copysign(o)
}

impl Display {
    pub fn new(view: ViewTransform) -> Self {
        Display {
            view,
            ..Display::default()
        }
    }

    pub fn with_exposure(mut self, exposure_ev: f32) -> Self {
        self.exposure_ev = exposure_ev;
        self
    }

    pub fn with_gamma(mut self, gamma: f32) -> Self {
        self.gamma = gamma;
        self
    }

    /// Blender's `render.dither_intensity` (0 = off, 1 = Blender's default): the bulk
    /// encoders ([`Display::encoder`]) add its noise before rounding. [`Display::encode`],
    /// which has no pixel position, does not.
    pub fn with_dither(mut self, intensity: f32) -> Self {
        self.dither = intensity.max(0.0);
        self
    }

    /// The display value in [0, 1] of one linear Rec.709 colour, before quantisation.
    pub fn apply(&self, linear_rgb: Vec3) -> Vec3 {
        let x = linear_rgb * self.exposure_ev.exp2();
        let clip = |x: Vec3| Vec3::new(clip01(x.x), clip01(x.y), clip01(x.z));
        let v = match &self.view {
            ViewTransform::AgX => agx::agx_srgb(x),
            ViewTransform::Standard => clip(x).map(linear_to_srgb),
            ViewTransform::Gamma(g) => clip(x).map(|c| c.powf(1.0 / *g)),
            ViewTransform::Raw => clip(x),
            ViewTransform::Config(p) => p.apply(x),
        };
        if self.gamma != 1.0 {
            let inv = 1.0 / self.gamma;
            v.map(|c| c.max(0.0).powf(inv))
        } else {
            v
        }
    }

    /// One linear Rec.709 colour to 8-bit display RGB (round to nearest, no dither).
    pub fn encode(&self, linear_rgb: Vec3) -> [u8; 3] {
        let v = self.apply(linear_rgb);
        [quantize_u8(v.x), quantize_u8(v.y), quantize_u8(v.z)]
    }

    /// Precomputed encoder for many pixels (see [`Encoder`]).
    pub fn encoder(&self) -> Encoder {
        Encoder::new(self.clone())
    }

    /// A whole buffer to interleaved RGB8 (`3·pixels.len()` bytes), in parallel.
    pub fn encode_buffer(&self, pixels: &[Vec3]) -> Vec<u8> {
        let mut out = vec![0u8; pixels.len() * 3];
        self.encoder().encode_into(pixels, &mut out);
        out
    }

    /// A whole buffer (row-major, top row first) to an `image::RgbImage`.
    ///
    /// Panics if `pixels.len() != width·height`.
    pub fn encode_image(&self, pixels: &[Vec3], width: u32, height: u32) -> image::RgbImage {
        assert_eq!(pixels.len(), width as usize * height as usize);
        let buf = self.encode_buffer(pixels);
        image::RgbImage::from_raw(width, height, buf).expect("buffer size matches")
    }
}

#[inline]
#[allow(clippy::manual_clamp)] // unlike clamp, max/min turn NaN into 0
fn clip01(x: f32) -> f32 {
    x.max(0.0).min(1.0)
}

/// A [`Display`] prepared for bulk encoding.
///
/// Each channel's last monotonic stage (everything after the AgX table, or the whole transfer
/// function for the other views) is replaced by its 255 exact decision thresholds: the input
/// at which the output crosses `k + ½` levels. A table indexed by the top bits of the float
/// gives the level at the start of a bucket 2^-10 wide (relative), and at most a step or two
/// against the thresholds finishes it: no `powf` per pixel. For AgX the remaining per-pixel
/// work is the E-Gamut matrix, three `log2` and a tetrahedral lookup. Results equal
/// [`Display::encode`] except, rarely, for a value within float rounding of a decision
/// threshold (then they differ by one level).
#[derive(Clone, Debug)]
pub struct Encoder {
    /// The AgX table, for the AgX view.
    agx: Option<&'static agx::AgxLut>,
    /// The compiled OCIO view, for [`ViewTransform::Config`].
    config: Option<Arc<Processor>>,
    scale: f32,
    levels: LevelTable,
    /// Dither amplitude in levels (0 = off).
    dither_levels: f32,
}

/// Monotonic scalar -> 8-bit level, from sorted decision thresholds.
#[derive(Clone, Debug)]
struct LevelTable {
    /// `thresholds[k]`: smallest input giving level k+1; padded with +inf after index 254.
    thresholds: Vec<f32>,
    /// Bucket keys (`bits >> BUCKET_SHIFT`) covered by `start`.
    lo_key: u32,
    hi_key: u32,
    /// Level at the start of each bucket.
    start: Vec<u8>,
    /// Most thresholds inside one bucket (usually 1).
    steps: usize,
    /// `low[j]`: the input whose display value is `j/64` of a level, up to `low[32]` =
    /// `thresholds[0]`. Inside level 0 the transfer curve is far from straight (AgX's
    /// `d^2.4`), and the dither needs the value there ([`LevelTable::dithered`]).
    low: [f32; LOW_STEPS + 1],
    /// For level `l ≥ 1`: the reciprocal of the level's width in the input (from
    /// `thresholds[l - 1]` up), so that the dither's interpolation needs no division.
    inv_width: Vec<f32>,
}

/// Steps of [`LevelTable::low`] across the lower half of level 0.
const LOW_STEPS: usize = 32;

/// Keep 10 mantissa bits: buckets are 2^-10 wide relative to the value.
const BUCKET_SHIFT: u32 = 13;
/// Below this the table is not extended (only reached with extreme display gammas).
const TABLE_FLOOR: f32 = 1e-18;

impl LevelTable {
    fn new(th: [f32; 255], low: [f32; LOW_STEPS + 1]) -> Self {
        let lo = th[0].max(TABLE_FLOOR);
        let lo_key = lo.to_bits() >> BUCKET_SHIFT;
        let hi_key = th[254].max(lo).to_bits() >> BUCKET_SHIFT;
        let mut start = Vec::with_capacity((hi_key - lo_key + 1) as usize);
        let mut l = 0usize;
        for key in lo_key..=hi_key {
            let v = f32::from_bits(key << BUCKET_SHIFT);
            while l < 255 && v >= th[l] {
                l += 1;
            }
            start.push(l as u8);
        }
        // Thresholds counted from a bucket's start: all of that bucket's, and for the lowest
        // bucket also those below TABLE_FLOOR.
        let mut steps = 1;
        for (i, &s0) in start.iter().enumerate() {
            let next = start.get(i + 1).map_or(255, |&n| n as usize);
            steps = steps.max(next - s0 as usize);
        }
        // The lowest bucket is counted from level 0 (it may hold values below TABLE_FLOOR).
        steps = steps.max(start.get(1).map_or(255, |&n| n as usize));
        let mut thresholds = vec![f32::INFINITY; 255 + steps];
        thresholds[..255].copy_from_slice(&th);
        // Level 255 has no upper threshold: the width of the level below stands in.
        let above = |l: usize| if l < 255 { th[l] } else { th[254] + (th[254] - th[253]) };
        let inv_width = (0..256)
            .map(|l| if l == 0 { 0.0 } else { 1.0 / (above(l) - th[l - 1]) })
            .collect();
        LevelTable {
            thresholds,
            lo_key,
            hi_key,
            start,
            steps,
            low,
            inv_width,
        }
    }

    #[inline]
    #[allow(clippy::manual_clamp)] // unlike clamp, max/min turn NaN into 0
    fn level(&self, s: f32) -> u8 {
        // NaN and negatives to 0 (f32::max ignores NaN); +inf to the largest finite value so
        // that it does not count the +inf padding.
        let s = s.max(0.0).min(f32::MAX);
        let key = (s.to_bits() >> BUCKET_SHIFT).clamp(self.lo_key, self.hi_key) - self.lo_key;
        let l0 = if key == 0 { 0 } else { self.start[key as usize] as usize };
        let mut l = l0;
        for &t in &self.thresholds[l0..l0 + self.steps] {
            l += (s >= t) as usize;
        }
        l as u8
    }

    /// The level of `s` after adding `noise` levels (|noise| < 1) to its exact display
    /// value. That value comes from where `s` sits between the two decision thresholds
    /// around its level (the transfer curve is as good as straight across one level); at
    /// the ends the neighbouring level's width stands in for the missing threshold.
    #[allow(clippy::manual_clamp)] // as in `level`: NaN to 0
    #[inline]
    fn dithered(&self, s: f32, noise: f32) -> u8 {
        let s = s.max(0.0).min(f32::MAX);
        let l = self.level(s) as usize;
        // The display value, in levels.
        let v = if l == 0 {
            let j = (self.low.partition_point(|&t| t <= s).max(1) - 1).min(LOW_STEPS - 1);
            let (lo, hi) = (self.low[j], self.low[j + 1]);
            let frac = if hi > lo {
                ((s - lo) / (hi - lo)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (j as f32 + frac) / (2 * LOW_STEPS) as f32
        } else {
            l as f32 - 0.5 + ((s - self.thresholds[l - 1]) * self.inv_width[l]).clamp(0.0, 1.0)
        };
        (v + noise + 0.5).floor().clamp(0.0, 255.0) as u8
    }
}

impl Encoder {
    pub fn new(display: Display) -> Self {
        let g = display.gamma as f64;
        // The input of the last stage at which the display shows `level` (of 255).
        let input_at = |level: f64| {
            let y = (level / 255.0).powf(g);
            (match display.view {
                // On the LUT output d, where out = OETF(d^2.4).
                ViewTransform::AgX => srgb_to_linear_f64(y).powf(1.0 / 2.4),
                ViewTransform::Standard => srgb_to_linear_f64(y),
                ViewTransform::Gamma(vg) => y.powf(vg as f64),
                ViewTransform::Raw | ViewTransform::Config(_) => y,
            }) as f32
        };
        // The output rounds up to level k+1 at k + ½.
        let thresholds = std::array::from_fn(|k| input_at(k as f64 + 0.5));
        let low = std::array::from_fn(|j| input_at(j as f64 / (2 * LOW_STEPS) as f64));
        Encoder {
            agx: matches!(display.view, ViewTransform::AgX).then(agx::lut),
            config: match &display.view {
                ViewTransform::Config(p) => Some(p.clone()),
                _ => None,
            },
            scale: display.exposure_ev.exp2(),
            levels: LevelTable::new(thresholds, low),
            dither_levels: DITHER_SCALE * 255.0 * display.dither,
        }
    }

    #[inline]
    fn level(&self, s: f32) -> u8 {
        self.levels.level(s)
    }

    /// One linear Rec.709 colour to 8-bit display RGB.
    #[inline]
    pub fn encode(&self, linear_rgb: Vec3) -> [u8; 3] {
        let x = linear_rgb * self.scale;
        let s = match (self.agx, &self.config) {
            (Some(lut), _) => lut.apply_encoded(x),
            (None, Some(p)) => p.apply(x),
            (None, None) => x,
        };
        [self.level(s.x), self.level(s.y), self.level(s.z)]
    }

    /// Encode `pixels` into `out` (interleaved RGB8, `3·pixels.len()` bytes), in parallel.
    /// With dither, pixel `i`'s noise depends on `i` only.
    ///
    /// Panics if `out` has the wrong length.
    pub fn encode_into(&self, pixels: &[Vec3], out: &mut [u8]) {
        assert_eq!(out.len(), pixels.len() * 3, "output must hold 3 bytes per pixel");
        const CHUNK: usize = 8192;
        out.par_chunks_mut(CHUNK * 3)
            .zip(pixels.par_chunks(CHUNK))
            .enumerate()
            .for_each(|(k, (o, p))| self.encode_run(k * CHUNK, p, o));
    }

    /// Single-threaded bulk encode (what each thread of [`Self::encode_into`] runs).
    ///
    /// Works in blocks of 64 pixels, one stage at a time: short loops with independent
    /// iterations keep the CPU's out-of-order window full, while the whole AgX chain of one
    /// pixel is too long to overlap with the next (this halves the time).
    ///
    /// Panics if `out` has the wrong length.
    pub fn encode_serial(&self, pixels: &[Vec3], out: &mut [u8]) {
        self.encode_run(0, pixels, out)
    }

    /// [`Encoder::encode_serial`] of pixels numbered from `first` (for the dither).
    fn encode_run(&self, first: usize, pixels: &[Vec3], out: &mut [u8]) {
        assert_eq!(out.len(), pixels.len() * 3, "output must hold 3 bytes per pixel");
        const BLOCK: usize = 64;
        let mut tmp = [Vec3::ZERO; BLOCK];
        let blocks = pixels.chunks(BLOCK).zip(out.chunks_mut(BLOCK * 3));
        for (b, (p, o)) in blocks.enumerate() {
            let tmp = &mut tmp[..p.len()];
            match (self.agx, &self.config) {
                (Some(lut), _) => {
                    for (t, &x) in tmp.iter_mut().zip(p) {
                        *t = lut.log_encode(x * self.scale);
                    }
                    for t in tmp.iter_mut() {
                        *t = lut.sample(*t);
                    }
                }
                (None, Some(proc)) => {
                    for (t, &x) in tmp.iter_mut().zip(p) {
                        *t = proc.apply(x * self.scale);
                    }
                }
                (None, None) => {
                    for (t, &x) in tmp.iter_mut().zip(p) {
                        *t = x * self.scale;
                    }
                }
            }
            if self.dither_levels > 0.0 {
                let first = first + b * BLOCK;
                for (i, (dst, s)) in o.chunks_exact_mut(3).zip(tmp.iter()).enumerate() {
                    let noise = self.dither_levels * dither_noise((first + i) as u32);
                    dst[0] = self.levels.dithered(s.x, noise);
                    dst[1] = self.levels.dithered(s.y, noise);
                    dst[2] = self.levels.dithered(s.z, noise);
                }
                continue;
            }
            for (dst, s) in o.chunks_exact_mut(3).zip(tmp.iter()) {
                dst[0] = self.level(s.x);
                dst[1] = self.level(s.y);
                dst[2] = self.level(s.z);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::srgb::linear_to_srgb8;

    /// Dither keeps the mean of a flat area at its exact display level (Blender measured
    /// 123.56 against an exact 123.55, conventions §9), spreads it over the two or three
    /// levels around it, and is off at intensity 0.
    #[test]
    fn dither_keeps_the_mean_level() {
        for view in [ViewTransform::AgX, ViewTransform::Standard] {
            let display = Display::new(view.clone());
            for x in [0.0f32, 0.002, 0.0509, 0.18, 0.7] {
                let exact = 255.0 * display.apply(Vec3::splat(x)).x;
                let pixels = vec![Vec3::splat(x); 200_000];
                let plain = display.encode_buffer(&pixels);
                assert!(plain.iter().all(|&b| b == plain[0]), "no dither by default");
                let out = display.clone().with_dither(1.0).encode_buffer(&pixels);
                let mean = out.iter().map(|&b| b as f64).sum::<f64>() / out.len() as f64;
                if x > 0.0 {
                    assert!(
                        (mean - exact as f64).abs() < 0.02,
                        "{view} {x}: mean {mean}, exact {exact}"
                    );
                }
                let (lo, hi) = (out.iter().min().unwrap(), out.iter().max().unwrap());
                assert!(
                    *hi as f32 - exact < 1.4 && exact - *lo as f32 <= 1.4,
                    "{view} {x}: {lo}..{hi}"
                );
                assert!(lo < hi, "{view} {x}: the noise shows");
                // One noise value per pixel: the three channels of a grey stay equal (AgX's
                // table leaves greys a hair off neutral, so only for Standard).
                if view == ViewTransform::Standard {
                    assert!(out.chunks(3).all(|c| c[0] == c[1] && c[1] == c[2]));
                }
            }
        }
    }

    /// A pixel's dither depends on its position alone, so the parallel encoder gives the
    /// serial one's bytes.
    #[test]
    fn dither_is_independent_of_the_chunking() {
        let display = Display::new(ViewTransform::AgX).with_dither(1.0);
        let pixels: Vec<Vec3> = (0..20_000).map(|i| Vec3::splat(i as f32 / 20_000.0)).collect();
        let mut serial = vec![0u8; pixels.len() * 3];
        display.encoder().encode_serial(&pixels, &mut serial);
        assert_eq!(display.encode_buffer(&pixels), serial);
    }

    #[test]
    fn parse_names() {
        let p = |s: &str| s.parse::<ViewTransform>();
        assert_eq!(p("AgX"), Ok(ViewTransform::AgX));
        assert_eq!(p("agx"), Ok(ViewTransform::AgX));
        assert_eq!(p("Standard"), Ok(ViewTransform::Standard));
        assert_eq!(p("STANDARD"), Ok(ViewTransform::Standard));
        assert_eq!(p("Raw"), Ok(ViewTransform::Raw));
        assert_eq!(p("gamma"), Ok(ViewTransform::Gamma(2.2)));
        assert_eq!(p("gamma=2.4"), Ok(ViewTransform::Gamma(2.4)));
        assert_eq!(p("Gamma:1.8"), Ok(ViewTransform::Gamma(1.8)));
        assert!(p("filmic").is_err());
        assert!(p("gamma=-1").is_err());
        for v in [
            ViewTransform::AgX,
            ViewTransform::Standard,
            ViewTransform::Raw,
            ViewTransform::Gamma(2.4),
        ] {
            assert_eq!(p(&v.to_string()), Ok(v));
        }
    }

    #[test]
    fn standard_is_the_oetf() {
        let d = Display::new(ViewTransform::Standard);
        for i in 0..=2000 {
            let x = i as f32 / 1600.0; // includes values above 1
            let want = linear_to_srgb8(x);
            assert_eq!(d.encode(Vec3::splat(x)), [want; 3], "x={x}");
        }
        assert_eq!(d.encode(Vec3::new(-1.0, 2.0, f32::NAN)), [0, 255, 0]);
    }

    #[test]
    fn exposure_and_gamma() {
        let d = Display::new(ViewTransform::Standard).with_exposure(1.0);
        assert_eq!(d.encode(Vec3::splat(0.09)), [linear_to_srgb8(0.18); 3]);
        let d = Display::new(ViewTransform::Raw).with_gamma(2.0);
        assert_eq!(d.encode(Vec3::splat(0.25)), [128; 3]);
        let d = Display::new(ViewTransform::Gamma(2.0));
        assert_eq!(d.encode(Vec3::splat(0.25)), [128; 3]);
    }

    #[test]
    fn level_table_matches_threshold_count() {
        for display in [
            Display::new(ViewTransform::AgX),
            Display::new(ViewTransform::Standard),
            Display::new(ViewTransform::Raw).with_gamma(12.0),
            Display::new(ViewTransform::Gamma(0.5)),
        ] {
            let enc = display.encoder();
            let th = &enc.levels.thresholds[..255];
            for i in 0..100_000 {
                let s = (i as f32 / 100_000.0 * 80.0 - 75.0).exp2();
                let want = th.iter().filter(|&&t| s >= t).count();
                assert_eq!(enc.level(s) as usize, want, "{display:?} s={s}");
                let s = th[i % 255];
                let want = th.iter().filter(|&&t| s >= t).count();
                assert_eq!(enc.level(s) as usize, want, "{display:?} s={s}");
            }
            assert_eq!(enc.level(f32::NAN), 0);
            assert_eq!(enc.level(-1.0), 0);
            assert_eq!(enc.level(f32::INFINITY), 255, "{display:?}");
            assert_eq!(enc.level(f32::MAX), 255, "{display:?}");
        }
    }

    #[test]
    fn encoder_matches_direct_encode() {
        let mut state = 0x1234_5678u32;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as f32 / u32::MAX as f32
        };
        let pixels: Vec<Vec3> = (0..20000)
            .map(|_| Vec3::new(rnd(), rnd(), rnd()) * (rnd() * 12.0 - 6.0).exp2())
            .collect();
        for display in [
            Display::new(ViewTransform::AgX),
            Display::new(ViewTransform::AgX).with_exposure(1.5).with_gamma(1.3),
            Display::new(ViewTransform::Standard),
            Display::new(ViewTransform::Standard).with_gamma(2.0),
            Display::new(ViewTransform::Gamma(2.2)),
            Display::new(ViewTransform::Raw),
        ] {
            let buf = display.encode_buffer(&pixels);
            let mut off_by_one = 0;
            for (p, got) in pixels.iter().zip(buf.chunks_exact(3)) {
                let want = display.encode(*p);
                for c in 0..3 {
                    let d = (got[c] as i32 - want[c] as i32).abs();
                    assert!(d <= 1, "{display:?} {p}: {got:?} vs {want:?}");
                    off_by_one += d;
                }
            }
            assert!(off_by_one <= 3, "{display:?}: {off_by_one} values differ");
        }
    }
}
