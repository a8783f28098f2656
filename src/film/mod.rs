//! The image being rendered: linear radiance (and, for a transparent film, coverage) per
//! pixel in f32, encoded only when written, through [`image_io`] to files.

pub mod denoise;
pub mod image_io;
pub mod merge;
pub mod part;
pub mod unfinished;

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
    /// The passes besides the colour, when the render made them ([`PixelPasses`]).
    pub passes: Option<Vec<PixelPasses>>,
    /// The colour before denoising, kept beside the passes of a denoised film (Cycles'
    /// "Noisy Image").
    pub noisy: Option<Vec<Vec3>>,
    /// Each pixel's sample count, when adaptive sampling made them differ.
    pub samples: Option<Vec<u32>>,
}

/// What one pixel holds besides its colour, as Cycles' passes define it. While the render
/// runs these are sums over the pixel's samples; the film holds the means.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelPasses {
    /// "Denoising Albedo" and "Denoising Normal" (camera space): the denoiser's guides,
    /// taken at the first surface that is not mostly specular.
    pub albedo: Vec3,
    pub guide_normal: Vec3,
    /// "Denoising Depth": the length of the path up to where the guides were taken, each
    /// segment weighted by the mean albedo carried along it.
    pub guide_depth: f32,
    /// "Normal": the mean closure normal of the first visible surface, in world space.
    pub normal: Vec3,
    /// "Depth" (the camera-space z of the first visible surface, 0 where there is none) and
    /// "Object Index" (its object's pass index): of the pixel's first sample only, as
    /// Cycles writes them, so the sums of the other samples' are 0.
    pub depth: f32,
    pub object: f32,
}

impl std::ops::AddAssign for PixelPasses {
    fn add_assign(&mut self, o: PixelPasses) {
        self.albedo += o.albedo;
        self.guide_normal += o.guide_normal;
        self.guide_depth += o.guide_depth;
        self.normal += o.normal;
        self.depth += o.depth;
        self.object += o.object;
    }
}

impl PixelPasses {
    /// The sums of `n` samples of these means, the inverse of [`PixelPasses::mean_of`].
    pub fn sum_of(self, n: f32) -> PixelPasses {
        PixelPasses {
            albedo: self.albedo * n,
            guide_normal: self.guide_normal * n,
            guide_depth: self.guide_depth * n,
            normal: self.normal * n,
            ..self
        }
    }

    /// The means of `n` samples' sums (the first-sample passes stay as they are).
    pub fn mean_of(self, n: f32) -> PixelPasses {
        PixelPasses {
            albedo: self.albedo / n,
            guide_normal: self.guide_normal / n,
            guide_depth: self.guide_depth / n,
            normal: self.normal / n,
            ..self
        }
    }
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
            passes: None,
            noisy: None,
            samples: None,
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
            passes: self.passes.as_ref().map(|p| rows(p, self.width, x0, y0, w, h)),
            noisy: self.noisy.as_ref().map(|n| rows(n, self.width, x0, y0, w, h)),
            samples: self.samples.as_ref().map(|n| rows(n, self.width, x0, y0, w, h)),
        }
    }

    /// Clears everything outside `region` to what an unrendered pixel holds (0).
    pub fn keep_only(&mut self, region: crate::render::PixelRegion) {
        let width = self.width;
        let outside = |i: usize| {
            let (x, y) = (i as u32 % width, i as u32 / width);
            !((region.x0..region.x1).contains(&x) && (region.y0..region.y1).contains(&y))
        };
        fn clear<T: Default>(v: Option<&mut [T]>, outside: &dyn Fn(usize) -> bool) {
            for (i, p) in v.into_iter().flatten().enumerate() {
                if outside(i) {
                    *p = T::default();
                }
            }
        }
        clear(Some(&mut self.pixels), &outside);
        clear(self.alpha.as_deref_mut(), &outside);
        clear(self.passes.as_deref_mut(), &outside);
        clear(self.noisy.as_deref_mut(), &outside);
        clear(self.samples.as_deref_mut(), &outside);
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
