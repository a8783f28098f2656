//! The image being rendered: linear radiance (and, for a transparent film, coverage) per
//! pixel in f32, encoded only when written, through [`image_io`] to files.

pub mod image_io;

use crate::math::Vec3;
use rayon::prelude::*;

#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    /// Row-major from the top-left.
    pub pixels: Vec<Vec3>,
    /// The values are already display-referred (normals, debugging views) and are
    /// written without a view transform.
    pub display_referred: bool,
    /// Coverage of each pixel (a transparent film only): the share of its samples whose
    /// camera ray met something. The pixels are then premultiplied by it, as Cycles'.
    pub alpha: Option<Vec<f32>>,
}

impl Film {
    pub fn new(width: u32, height: u32) -> Self {
        // Filled in parallel: a 1080p film is 25 MB, and writing it (page faults included)
        // from one thread was a large share of a normals render (bench/RESULTS.md).
        let n = width as usize * height as usize;
        Film {
            width,
            height,
            pixels: (0..n).into_par_iter().map(|_| Vec3::ZERO).collect(),
            display_referred: false,
            alpha: None,
        }
    }

    /// The film's rectangle `[x0, x0 + w) × [y0, y0 + h)` as a film of its own (Blender's
    /// "Crop to Render Region").
    pub fn crop(&self, x0: u32, y0: u32, w: u32, h: u32) -> Film {
        fn rows<T: Copy>(v: &[T], stride: u32, x0: u32, y0: u32, w: u32, h: u32) -> Vec<T> {
            (y0..y0 + h)
                .flat_map(|y| v[(y * stride + x0) as usize..][..w as usize].iter().copied())
                .collect()
        }
        Film {
            width: w,
            height: h,
            pixels: rows(&self.pixels, self.width, x0, y0, w, h),
            display_referred: self.display_referred,
            alpha: self.alpha.as_ref().map(|a| rows(a, self.width, x0, y0, w, h)),
        }
    }

    #[inline]
    pub fn get(&self, x: u32, y: u32) -> Vec3 {
        self.pixels[(y * self.width + x) as usize]
    }
}

/// Encodes the film for an 8-bit file: through `display` (view transform, exposure), or
/// directly when the film is already display-referred.
pub fn encode(film: &Film, display: &crate::color::Display) -> image::RgbImage {
    if film.display_referred {
        to_rgb8(film)
    } else {
        display.encode_image(&film.pixels, film.width, film.height)
    }
}

/// Encodes a transparent film for an 8-bit RGBA file as Blender saves one: the colour of
/// each pixel is un-premultiplied before the view transform (the display sees the covered
/// part's colour) and the alpha is stored straight, rounded to 8 bits.
pub fn encode_rgba(film: &Film, display: &crate::color::Display) -> image::RgbaImage {
    let alpha = film.alpha.as_deref().unwrap_or(&[]);
    let straight: Vec<Vec3> = film
        .pixels
        .par_iter()
        .enumerate()
        .map(|(i, &p)| match alpha.get(i) {
            Some(&a) if a > 0.0 => p / a,
            Some(_) => Vec3::ZERO,
            None => p,
        })
        .collect();
    let rgb = if film.display_referred {
        clipped_rgb8(&straight, film.width, film.height)
    } else {
        display.encode_image(&straight, film.width, film.height)
    };
    let q = |a: f32| (a.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    image::RgbaImage::from_fn(film.width, film.height, |x, y| {
        let [r, g, b] = rgb.get_pixel(x, y).0;
        let a = alpha.get((y * film.width + x) as usize).map_or(255, |&a| q(a));
        image::Rgba([r, g, b, a])
    })
}

/// Encodes a display-referred film to 8 bits (clip, round to nearest).
pub fn to_rgb8(film: &Film) -> image::RgbImage {
    clipped_rgb8(&film.pixels, film.width, film.height)
}

/// Display values (row-major from the top-left) to 8 bits: clip, round to nearest.
fn clipped_rgb8(pixels: &[Vec3], width: u32, height: u32) -> image::RgbImage {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    image::RgbImage::from_fn(width, height, |x, y| {
        let p = pixels[(y * width + x) as usize];
        image::Rgb([q(p.x), q(p.y), q(p.z)])
    })
}
