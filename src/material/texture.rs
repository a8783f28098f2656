//! Textures: images (PPM, PNG, JPEG) and Blender's Checker, evaluated at a surface point.
//!
//! Image lookups follow Blender (conventions doc §8): UV (0,0) is the bottom-left of the
//! picture, texel centres are at ((i+½)/W, (j+½)/H), bilinear filtering, REPEAT wrapping by
//! default, and 8-bit sRGB images are interpolated on their *encoded* values and decoded
//! afterwards.

use crate::color::srgb_to_linear_interpolated3;
use crate::math::{Vec2, Vec3};
use glam::Vec4;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// What happens outside [0, 1]² (Blender's image extension).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Extension {
    #[default]
    Repeat,
    Extend,
    Clip,
    Mirror,
}

impl std::str::FromStr for Extension {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_uppercase().as_str() {
            "REPEAT" => Ok(Extension::Repeat),
            "EXTEND" => Ok(Extension::Extend),
            "CLIP" => Ok(Extension::Clip),
            "MIRROR" => Ok(Extension::Mirror),
            _ => Err(format!(
                "unknown texture extension `{s}` (expected REPEAT, EXTEND, CLIP or MIRROR)"
            )),
        }
    }
}

/// An 8-bit image kept as its stored codes (a quarter of the memory of floats, which
/// matters for the cache), rows from the bottom; lookups scale them to [0, 1].
///
/// The texels are stored in blocks of 4×4 (see `Block`), so that the four texels of a
/// bilinear lookup are usually in one cache line, and lookups of neighbouring pixels that
/// step over a heavily minified texture land in few lines; row by row, every lookup
/// touched two lines a row apart, and large textures missed the cache on most lookups.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageTexture {
    pub width: u32,
    pub height: u32,
    /// Blocks row by row, `blocks_per_row` of them to a row of blocks.
    blocks: Vec<Block>,
    blocks_per_row: usize,
    /// Decode with the sRGB EOTF after interpolation (Blender's `sRGB` colour space);
    /// `false` is `Non-Color`.
    pub srgb: bool,
}

impl ImageTexture {
    pub fn load(path: &Path, srgb: bool) -> Result<Self, String> {
        let img = crate::film::image_io::read_rgb8(path).map_err(|e| e.to_string())?;
        Ok(Self::from_rgb8(&img, srgb))
    }

    pub fn from_rgb8(img: &image::RgbImage, srgb: bool) -> Self {
        let (width, height) = img.dimensions();
        let blocks_per_row = (width as usize).div_ceil(BLOCK);
        let rows = (height as usize).div_ceil(BLOCK);
        let mut blocks = vec![Block::default(); blocks_per_row * rows];
        for y in 0..height {
            // Row 0 of the texture is the bottom of the picture.
            let j = (height - 1 - y) as usize;
            for x in 0..width {
                let p = img.get_pixel(x, y).0;
                let (block, k) = block_index(x as usize, j, blocks_per_row);
                blocks[block].0[k] = [p[0], p[1], p[2], 0];
            }
        }
        ImageTexture {
            width,
            height,
            blocks,
            blocks_per_row,
            srgb,
        }
    }

    /// Texel `(i, j)` (column, row from the bottom), both inside the image, with 0 in the
    /// fourth lane: the filter's lerps then take one vector operation each.
    #[inline(always)]
    fn texel(&self, i: usize, j: usize) -> Vec4 {
        let (block, k) = block_index(i, j, self.blocks_per_row);
        let [r, g, b, _] = self.blocks[block].0[k];
        Vec4::new(r as f32, g as f32, b as f32, 0.0)
    }

    /// Bilinearly filtered colour (linear RGB) at `uv`.
    pub fn sample(&self, uv: Vec2, ext: Extension) -> Vec3 {
        if ext == Extension::Clip && !((0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)) {
            return Vec3::ZERO;
        }
        let (w, h) = (self.width as i64, self.height as i64);
        let x = uv.x * w as f32 - 0.5;
        let y = uv.y * h as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, x1) = wrap_pair(x0 as i64, w, ext);
        let (y0, y1) = wrap_pair(y0 as i64, h, ext);
        let texel = |i: i64, j: i64| self.texel(i as usize, j as usize);
        let top = texel(x0, y1).lerp(texel(x1, y1), fx);
        let bottom = texel(x0, y0).lerp(texel(x1, y0), fx);
        let v = (bottom.lerp(top, fy) * (1.0 / 255.0)).truncate();
        if self.srgb {
            srgb_to_linear_interpolated3(v)
        } else {
            v
        }
    }
}

/// Side of a block of texels.
const BLOCK: usize = 4;

/// 4×4 texels, row by row within the block, as RGB plus a pad byte: 64 bytes, one cache
/// line.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(align(64))]
struct Block([[u8; 4]; BLOCK * BLOCK]);

/// The block of texel `(i, j)` and its place in the block.
#[inline(always)]
fn block_index(i: usize, j: usize, blocks_per_row: usize) -> (usize, usize) {
    let block = (j / BLOCK) * blocks_per_row + i / BLOCK;
    (block, (j % BLOCK) * BLOCK + i % BLOCK)
}

/// The texels `i` and `i + 1` of a row or column of `n` under `ext`; without a division
/// when both are inside, as they are for most lookups.
#[inline]
fn wrap_pair(i: i64, n: i64, ext: Extension) -> (i64, i64) {
    if i >= 0 && i + 1 < n {
        (i, i + 1)
    } else {
        (wrap(i, n, ext), wrap(i + 1, n, ext))
    }
}

fn wrap(i: i64, n: i64, ext: Extension) -> i64 {
    match ext {
        Extension::Repeat => i.rem_euclid(n),
        Extension::Extend | Extension::Clip => i.clamp(0, n - 1),
        Extension::Mirror => {
            let m = i.rem_euclid(2 * n);
            if m < n {
                m
            } else {
                2 * n - 1 - m
            }
        }
    }
}

/// Blender's Checker texture (conventions doc §8): Color1 where ⌊x⌋+⌊y⌋+⌊z⌋ of the scaled
/// point is odd, with Cycles' `(p·s + 1e-6)·0.999999` nudge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checker {
    pub color1: Vec3,
    pub color2: Vec3,
    pub scale: f32,
}

impl Checker {
    pub fn eval(&self, p: Vec3) -> Vec3 {
        if self.is_first(p) {
            self.color1
        } else {
            self.color2
        }
    }

    /// Whether `p` falls on a square of colour 1 (the node's Fac output is 1 there).
    pub fn is_first(&self, p: Vec3) -> bool {
        let q = (p * self.scale + Vec3::splat(1e-6)) * 0.999_999;
        let sum = q.x.floor() as i64 + q.y.floor() as i64 + q.z.floor() as i64;
        sum.rem_euclid(2) == 1
    }
}

/// Images loaded once per (file, colour space), shared by all materials that use them.
#[derive(Debug, Default)]
pub struct TextureCache {
    index: HashMap<(PathBuf, bool), u32>,
    pub images: Vec<ImageTexture>,
}

impl TextureCache {
    /// Loads (or reuses) the image at `path`; returns its index in `images`.
    pub fn image(&mut self, path: &Path, srgb: bool) -> Result<u32, String> {
        let key = (path.to_path_buf(), srgb);
        if let Some(&i) = self.index.get(&key) {
            return Ok(i);
        }
        let img = ImageTexture::load(path, srgb)?;
        self.images.push(img);
        let i = (self.images.len() - 1) as u32;
        self.index.insert(key, i);
        Ok(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_by_two() -> ImageTexture {
        // PNG rows top to bottom: top row red, green; bottom row blue, white.
        let img = image::RgbImage::from_fn(2, 2, |x, y| match (x, y) {
            (0, 0) => image::Rgb([255, 0, 0]),
            (1, 0) => image::Rgb([0, 255, 0]),
            (0, 1) => image::Rgb([0, 0, 255]),
            _ => image::Rgb([255, 255, 255]),
        });
        ImageTexture::from_rgb8(&img, false)
    }

    #[test]
    fn v_points_up_and_texel_centres_are_exact() {
        let t = two_by_two();
        assert_eq!(
            t.sample(Vec2::new(0.25, 0.25), Extension::Repeat),
            Vec3::new(0.0, 0.0, 1.0)
        ); // bottom-left
        assert_eq!(
            t.sample(Vec2::new(0.25, 0.75), Extension::Repeat),
            Vec3::new(1.0, 0.0, 0.0)
        ); // top-left
        assert_eq!(t.sample(Vec2::new(0.75, 0.25), Extension::Repeat), Vec3::ONE);
        // halfway between the two bottom texels
        let m = t.sample(Vec2::new(0.5, 0.25), Extension::Repeat);
        assert!((m - Vec3::new(0.5, 0.5, 1.0)).length() < 1e-6);
        // repeat: u = 0 sits between the last and first texel
        let r = t.sample(Vec2::new(0.0, 0.25), Extension::Repeat);
        assert!((r - Vec3::new(0.5, 0.5, 1.0)).length() < 1e-6);
        assert_eq!(
            t.sample(Vec2::new(0.0, 0.25), Extension::Extend),
            Vec3::new(0.0, 0.0, 1.0)
        );
        assert_eq!(t.sample(Vec2::new(1.5, 0.25), Extension::Clip), Vec3::ZERO);
    }

    /// Every texel centre of an image whose sides are not multiples of the block side
    /// gives that pixel back (rows counted from the bottom), across blocks and at the
    /// padded edges.
    #[test]
    fn texel_centres_give_the_pixels_back_across_blocks() {
        let (w, h) = (7u32, 5u32);
        let code = |x: u32, y: u32| [(x * 30) as u8, (y * 50) as u8, (x * 7 + y * 11) as u8];
        let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb(code(x, y)));
        let t = ImageTexture::from_rgb8(&img, false);
        for y in 0..h {
            for x in 0..w {
                let uv = Vec2::new((x as f32 + 0.5) / w as f32, 1.0 - (y as f32 + 0.5) / h as f32);
                let expect = Vec3::from(code(x, y).map(|c| c as f32 / 255.0));
                let got = t.sample(uv, Extension::Extend);
                assert!(
                    (got - expect).abs().max_element() < 1e-6,
                    "({x}, {y}): {got} vs {expect}"
                );
            }
        }
    }

    #[test]
    fn srgb_is_decoded_after_interpolation() {
        let img = image::RgbImage::from_fn(2, 1, |x, _| {
            if x == 0 {
                image::Rgb([0, 0, 0])
            } else {
                image::Rgb([255, 255, 255])
            }
        });
        let t = ImageTexture::from_rgb8(&img, true);
        let mid = t.sample(Vec2::new(0.5, 0.5), Extension::Extend).x;
        // interpolate-then-decode gives EOTF(0.5) = 0.214, not 0.5
        assert!((mid - crate::color::srgb_to_linear(0.5)).abs() < 1e-6);
    }

    #[test]
    fn checker_parity_matches_blender() {
        let c = Checker {
            color1: Vec3::ONE,
            color2: Vec3::ZERO,
            scale: 5.0,
        };
        // UV (0,0) is in a Color2 cell (z = 0)
        assert_eq!(c.eval(Vec3::new(0.01, 0.01, 0.0)), Vec3::ZERO);
        assert_eq!(c.eval(Vec3::new(0.21, 0.01, 0.0)), Vec3::ONE);
        // Generated coordinates on a flat plane have z = 0.5: with scale 4, k = 1 flips it
        let c4 = Checker { scale: 4.0, ..c };
        assert_eq!(c4.eval(Vec3::new(0.01, 0.01, 0.5)), Vec3::ONE);
        // negative coordinates use floor
        assert_eq!(c.eval(Vec3::new(-0.01, 0.01, 0.0)), Vec3::ONE);
    }
}
