//! Image comparison metrics for matching Blender renders: NVIDIA's LDR-FLIP ([`fn@flip`]), SSIM
//! ([`fn@ssim`]) and PSNR ([`psnr`]), on a small float RGB image type.
//!
//! All metrics take display-encoded images (e.g. 8-bit PNGs divided by 255), which is what
//! FLIP's LDR mode expects.

pub mod flip;
pub mod ssim;

pub use self::flip::{flip, flip_heatmap, FlipResult, DEFAULT_PPD};
pub use self::ssim::{ssim, ssim_gray};

use image::imageops::FilterType;
use std::path::Path;

/// A float RGB image, row-major, top row first. For the metrics the values are display
/// encoded (sRGB) in [0, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct RgbImage32 {
    pub width: u32,
    pub height: u32,
    pub data: Vec<[f32; 3]>,
}

impl RgbImage32 {
    /// A black image.
    pub fn new(width: u32, height: u32) -> Self {
        RgbImage32 {
            width,
            height,
            data: vec![[0.0; 3]; width as usize * height as usize],
        }
    }

    /// An image from a function of (x, y).
    pub fn from_fn(width: u32, height: u32, mut f: impl FnMut(u32, u32) -> [f32; 3]) -> Self {
        let mut data = Vec::with_capacity(width as usize * height as usize);
        for y in 0..height {
            for x in 0..width {
                data.push(f(x, y));
            }
        }
        RgbImage32 { width, height, data }
    }

    /// 8-bit values divided by 255 (no decoding: sRGB stays sRGB).
    pub fn from_rgb8(img: &image::RgbImage) -> Self {
        RgbImage32 {
            width: img.width(),
            height: img.height(),
            data: img.pixels().map(|p| p.0.map(|v| v as f32 / 255.0)).collect(),
        }
    }

    /// Any decoded image: converted to 8-bit RGB (alpha dropped), then as [`Self::from_rgb8`].
    pub fn from_dynamic(img: &image::DynamicImage) -> Self {
        Self::from_rgb8(&img.to_rgb8())
    }

    /// Load a PNG/JPEG/PNM file.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, image::ImageError> {
        Ok(Self::from_dynamic(&image::open(path)?))
    }

    /// Back to 8 bits (clamped, rounded to nearest).
    pub fn to_rgb8(&self) -> image::RgbImage {
        let mut out = image::RgbImage::new(self.width, self.height);
        for (px, c) in out.pixels_mut().zip(&self.data) {
            *px = image::Rgb(c.map(crate::color::quantize_u8));
        }
        out
    }

    pub fn get(&self, x: u32, y: u32) -> [f32; 3] {
        self.data[y as usize * self.width as usize + x as usize]
    }

    /// Rec.601 luma of the stored values.
    pub fn luma(&self) -> Vec<f32> {
        self.data
            .iter()
            .map(|c| 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2])
            .collect()
    }

    /// Resize with a triangle (bilinear) filter, on the stored (display-encoded) values.
    ///
    /// This is the choice for comparing a 1920×1080 Blender reference with a 960×540 render:
    /// `image`'s triangle filter widens its support with the scale factor, so a 2× reduction
    /// is a smooth 4-tap average per axis, with no ringing (Lanczos3 would sharpen edges and
    /// overshoot) and no aliasing (nearest would). Averaging encoded rather than linear values
    /// darkens high-contrast edges slightly; both images of a comparison should go through
    /// the same resize, which cancels most of it.
    pub fn resize(&self, width: u32, height: u32) -> Self {
        self.resize_with(width, height, FilterType::Triangle)
    }

    /// Resize with any of `image`'s filters (results clamped to [0, 1]).
    pub fn resize_with(&self, width: u32, height: u32, filter: FilterType) -> Self {
        let flat: Vec<f32> = self.data.iter().flatten().copied().collect();
        let src = image::Rgb32FImage::from_raw(self.width, self.height, flat).expect("buffer size matches");
        let dst = image::imageops::resize(&src, width, height, filter);
        RgbImage32 {
            width,
            height,
            data: dst.pixels().map(|p| p.0.map(|v| v.clamp(0.0, 1.0))).collect(),
        }
    }
}

/// Mean squared error over all pixels and channels.
///
/// Panics if the images differ in size.
pub fn mse(a: &RgbImage32, b: &RgbImage32) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height), "images differ in size");
    let n = a.data.len() * 3;
    if n == 0 {
        return 0.0;
    }
    let s: f64 = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(p, q)| {
            (0..3)
                .map(|c| {
                    let d = p[c] as f64 - q[c] as f64;
                    d * d
                })
                .sum::<f64>()
        })
        .sum();
    s / n as f64
}

/// PSNR in dB over all pixels and channels, for values in [0, 1] (peak 1). For images read
/// from 8-bit files ([`RgbImage32::from_rgb8`]) this equals the usual 8-bit PSNR with peak
/// 255. Identical images give `f32::INFINITY`.
pub fn psnr(a: &RgbImage32, b: &RgbImage32) -> f32 {
    let m = mse(a, b);
    if m == 0.0 {
        f32::INFINITY
    } else {
        (10.0 * (1.0 / m).log10()) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pattern(w: u32, h: u32, seed: u32) -> RgbImage32 {
        let mut s = seed.wrapping_mul(2654435761).max(1);
        RgbImage32::from_fn(w, h, |x, y| {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            let n = (s % 1000) as f32 / 1000.0;
            let v = ((x as f32 * 0.1).sin() * 0.5 + 0.5) * 0.8 + 0.2 * n;
            [v, (y as f32 / h as f32), 1.0 - v]
        })
    }

    #[test]
    fn psnr_identical_is_infinite() {
        let a = pattern(40, 30, 1);
        assert_eq!(psnr(&a, &a), f32::INFINITY);
    }

    #[test]
    fn psnr_known_value() {
        let a = RgbImage32::from_fn(8, 8, |_, _| [0.5; 3]);
        let b = RgbImage32::from_fn(8, 8, |_, _| [0.6; 3]);
        // MSE 0.01 -> 20 dB.
        assert!((psnr(&a, &b) - 20.0).abs() < 1e-3);
    }

    #[test]
    fn ssim_identical_is_one() {
        let a = pattern(64, 48, 3);
        assert!((ssim(&a, &a) - 1.0).abs() < 1e-6);
        let small = pattern(7, 5, 3);
        assert!((ssim(&small, &small) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn ssim_drops_with_noise() {
        let a = pattern(64, 48, 3);
        let b = pattern(64, 48, 99);
        let s = ssim(&a, &b);
        assert!(s < 0.99 && s > 0.0, "{s}");
    }

    #[test]
    fn flip_identical_is_zero() {
        let a = pattern(50, 40, 5);
        let r = flip(&a, &a, DEFAULT_PPD);
        assert_eq!(r.mean, 0.0);
        assert_eq!(r.error_map.len(), 50 * 40);
    }

    #[test]
    fn flip_black_vs_white_is_large() {
        let a = RgbImage32::from_fn(32, 32, |_, _| [0.0; 3]);
        let b = RgbImage32::from_fn(32, 32, |_, _| [1.0; 3]);
        let r = flip(&a, &b, DEFAULT_PPD);
        assert!(r.mean > 0.8, "{}", r.mean);
    }

    #[test]
    fn default_ppd() {
        assert!((DEFAULT_PPD - 67.0206).abs() < 1e-3);
        assert!((flip::ppd(0.7, 3840.0, 0.7) - DEFAULT_PPD).abs() < 1e-4);
    }

    #[test]
    fn rgb8_round_trip_and_resize() {
        let a = pattern(40, 20, 7);
        let b = RgbImage32::from_rgb8(&a.to_rgb8());
        assert!(psnr(&a, &b) > 50.0);
        let r = a.resize(20, 10);
        assert_eq!((r.width, r.height, r.data.len()), (20, 10, 200));
        let flat = RgbImage32::from_fn(16, 16, |_, _| [0.25, 0.5, 0.75]);
        let fr = flat.resize(8, 8);
        assert!(fr.data.iter().all(|p| (p[1] - 0.5).abs() < 1e-5));
    }

    #[test]
    fn heatmap_ends_of_the_map() {
        let img = flip_heatmap(&[0.0, 1.0], 2, 1);
        assert_eq!(img.get_pixel(0, 0).0, [0, 0, 4]);
        assert_eq!(img.get_pixel(1, 0).0, [252, 253, 191]);
    }
}
