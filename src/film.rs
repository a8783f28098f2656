//! The image being rendered: linear radiance per pixel in f32, encoded only when written.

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
}

impl Film {
    pub fn new(width: u32, height: u32) -> Self {
        // Filled in parallel: a 1080p film is 25 MB, and writing it (page faults included)
        // from one thread took 6 ms, a fifth of a normals render.
        let n = width as usize * height as usize;
        Film {
            width,
            height,
            pixels: (0..n).into_par_iter().map(|_| Vec3::ZERO).collect(),
            display_referred: false,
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

/// Encodes a display-referred film to 8 bits (clip, round to nearest).
pub fn to_rgb8(film: &Film) -> image::RgbImage {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    image::RgbImage::from_fn(film.width, film.height, |x, y| {
        let p = film.get(x, y);
        image::Rgb([q(p.x), q(p.y), q(p.z)])
    })
}
