//! Textures: images (PPM, PNG, JPEG, OpenEXR, Radiance .hdr) and Blender's Checker, evaluated at a surface point.
//!
//! Image lookups follow Blender (conventions doc §8) and Cycles' CPU kernels: UV (0,0) is
//! the bottom-left of the picture, texel centres are at ((i+½)/W, (j+½)/H), closest,
//! bilinear or bicubic B-spline filtering, REPEAT wrapping by default, and 8-bit sRGB
//! images are interpolated on their *encoded* values and decoded afterwards. 8-bit files
//! are kept as their codes, high-bit-depth ones (EXR, .hdr, 16-bit PNG) as floats.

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

/// Blender's image interpolation (`Smart` is Cubic, as Cycles renders it on the CPU).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Interpolation {
    #[default]
    Linear,
    Closest,
    Cubic,
}

impl std::str::FromStr for Interpolation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_uppercase().as_str() {
            "LINEAR" => Ok(Interpolation::Linear),
            "CLOSEST" => Ok(Interpolation::Closest),
            "CUBIC" | "SMART" => Ok(Interpolation::Cubic),
            _ => Err(format!(
                "unknown interpolation `{s}` (expected Linear, Closest, Cubic or Smart)"
            )),
        }
    }
}

/// What an image's values are, as Cycles handles Blender's colour spaces: sRGB-encoded
/// colour, scene-linear colour (Linear Rec.709), or data (Non-Color), which is linear too
/// but never has its alpha associated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ColorSpace {
    #[default]
    Srgb,
    Linear,
    NonColor,
}

impl ColorSpace {
    /// A Blender colour space by name or by one of its aliases in Blender's OCIO config
    /// (`Raw` is Non-Color's, `Linear` Linear Rec.709's). Other spaces (ACEScg, Filmic
    /// Log...) are not converted: they read as sRGB, as this renderer always read them.
    pub fn from_blender(name: &str) -> ColorSpace {
        let n = name.trim();
        let any = |names: &[&str]| names.iter().any(|a| a.eq_ignore_ascii_case(n));
        if any(&["Non-Color", "Non-Colour Data", "Generic Data", "Raw", "Utility - Raw"]) {
            ColorSpace::NonColor
        } else if any(&[
            "Linear Rec.709",
            "Linear",
            "scene_linear",
            "lin_rec709_scene",
            "Linear BT.709",
            "Linear BT.709 I-D65",
            "Linear Tristimulus",
            "linrec709",
            "lin_rec709",
            "lin_srgb",
            "Linear Rec.709 (sRGB)",
            "Utility - Linear - sRGB",
            "Utility - Linear - Rec.709",
        ]) {
            ColorSpace::Linear
        } else {
            ColorSpace::Srgb
        }
    }
}

/// Blender's image alpha modes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AlphaMode {
    #[default]
    Straight,
    Premultiplied,
    ChannelPacked,
    /// Alpha ignored: 1 everywhere.
    None,
}

impl std::str::FromStr for AlphaMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "STRAIGHT" => Ok(AlphaMode::Straight),
            "PREMUL" => Ok(AlphaMode::Premultiplied),
            "CHANNEL_PACKED" => Ok(AlphaMode::ChannelPacked),
            "NONE" => Ok(AlphaMode::None),
            _ => Err(format!(
                "unknown alpha mode `{s}` (expected STRAIGHT, PREMUL, CHANNEL_PACKED or NONE)"
            )),
        }
    }
}

/// How an image file becomes texels: its colour space and alpha mode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ImageParams {
    pub colorspace: ColorSpace,
    pub alpha: AlphaMode,
}

impl ImageParams {
    /// sRGB (`srgb`) or Non-Color, straight alpha: what the older keys say.
    pub fn srgb(srgb: bool) -> ImageParams {
        ImageParams {
            colorspace: if srgb { ColorSpace::Srgb } else { ColorSpace::NonColor },
            alpha: AlphaMode::Straight,
        }
    }

    /// Cycles' "associate alpha": the colour is stored premultiplied, and an Image node
    /// whose Alpha output is used divides it back (not for data, channel-packed or
    /// ignored alpha).
    pub fn associates(self) -> bool {
        !(self.colorspace == ColorSpace::NonColor || matches!(self.alpha, AlphaMode::ChannelPacked | AlphaMode::None))
    }
}

/// An image as Cycles keeps it for its kernels, rows from the bottom: 8-bit files as their
/// codes ([`ByteTexels`], a quarter of the memory of floats, which matters for the cache),
/// high-bit-depth ones as floats ([`FloatTexels`]). Lookups ([`ImageTexture::eval`]) filter
/// the stored values; images in the sRGB colour space are filtered on their *encoded*
/// values and decoded afterwards, as Cycles does (for float files too, as Cycles reads
/// them: a float image is linear unless tagged sRGB).
#[derive(Clone, Debug, PartialEq)]
pub struct ImageTexture {
    pub width: u32,
    pub height: u32,
    texels: Texels,
    /// Decode with the sRGB EOTF after filtering (Cycles' `compress_as_srgb`: an image in
    /// the sRGB colour space).
    pub srgb: bool,
    pub params: ImageParams,
}

#[derive(Clone, Debug, PartialEq)]
enum Texels {
    Byte(ByteTexels),
    Float(FloatTexels),
}

impl ImageTexture {
    pub fn load(path: &Path, params: ImageParams) -> Result<Self, String> {
        use crate::film::image_io::{read_texture, TextureFile};
        Ok(match read_texture(path).map_err(|e| e.to_string())? {
            TextureFile::Rgb8(img) => Self::from_rgb8_with(&img, params),
            TextureFile::Rgba8(img) => Self::from_rgba8(&img, params),
            TextureFile::Rgba16(img) => Self::from_rgba16(&img, params),
            TextureFile::Float { width, height, pixels } => Self::from_float(width, height, &pixels, params),
        })
    }

    /// An 8-bit RGB image (alpha 1), sRGB or Non-Color.
    pub fn from_rgb8(img: &image::RgbImage, srgb: bool) -> Self {
        Self::from_rgb8_with(img, ImageParams::srgb(srgb))
    }

    /// An 8-bit RGB image (PNG rows, top first; alpha 1, so every alpha mode keeps the
    /// codes).
    pub fn from_rgb8_with(img: &image::RgbImage, params: ImageParams) -> Self {
        let (width, height) = img.dimensions();
        Self::from_bytes(width, height, params, |x, y| {
            let [r, g, b] = img.get_pixel(x, y).0;
            [r, g, b, 255]
        })
    }

    /// An 8-bit RGBA image (PNG rows, top first), its alpha handled as Blender loads it
    /// and Cycles then stores it: Blender keeps 8-bit colour as the file has it (for
    /// Straight and Premultiplied alike, as measured), Cycles multiplies it by alpha
    /// (`c·a/255`, truncated) unless the alpha is data or channel-packed; ignored alpha is
    /// 255.
    pub fn from_rgba8(img: &image::RgbaImage, params: ImageParams) -> Self {
        let (width, height) = img.dimensions();
        let associate = params.associates();
        let texel = |p: [u8; 4]| -> [u8; 4] {
            let [r, g, b, a] = p;
            if params.alpha == AlphaMode::None {
                return [r, g, b, 255];
            }
            if !associate {
                return p;
            }
            let [r, g, b] = [r, g, b].map(|c| ((c as u32 * a as u32) / 255) as u8);
            [r, g, b, a]
        };
        Self::from_bytes(width, height, params, |x, y| texel(img.get_pixel(x, y).0))
    }

    /// The texels of an 8-bit image whose pixel `(x, y)` (rows top first) is `pixel(x, y)`.
    fn from_bytes(width: u32, height: u32, params: ImageParams, pixel: impl Fn(u32, u32) -> [u8; 4]) -> Self {
        let mut texels = ByteTexels::new(width as usize, height as usize);
        for y in 0..height {
            // Row 0 of the texture is the bottom of the picture.
            let j = (height - 1 - y) as usize;
            for x in 0..width {
                texels.set(x as usize, j, pixel(x, y));
            }
        }
        ImageTexture {
            width,
            height,
            texels: Texels::Byte(texels),
            srgb: params.colorspace == ColorSpace::Srgb,
            params,
        }
    }

    /// A 16-bit RGBA image (PNG rows, top first), as Cycles reads one: its straight colour
    /// multiplied by alpha in 16-bit integers (`c·a/65535`, truncated) unless the alpha is
    /// data, channel-packed or ignored (then 1), kept as floats; sRGB decoded after
    /// filtering, as for 8-bit images.
    pub fn from_rgba16(img: &image::ImageBuffer<image::Rgba<u16>, Vec<u16>>, params: ImageParams) -> Self {
        let (width, height) = img.dimensions();
        let associate = params.associates();
        let pixels: Vec<[f32; 4]> = img
            .pixels()
            .map(|p| {
                let [r, g, b, a] = p.0;
                let a = if params.alpha == AlphaMode::None { 65535 } else { a };
                let c = [r, g, b].map(|c| {
                    if associate {
                        (c as u32 * a as u32 / 65535) as u16
                    } else {
                        c
                    }
                });
                [c[0], c[1], c[2], a].map(|v| v as f32 * (1.0 / 65535.0))
            })
            .collect();
        Self::from_texels(width, height, &pixels, params)
    }

    /// A float image (OpenEXR, Radiance .hdr; rows top first), as Cycles reads one: the
    /// file's colour as it is (OpenEXR colour is premultiplied already), ignored alpha 1,
    /// non-finite texels transparent black; an image in the sRGB colour space is decoded
    /// after filtering, as 8-bit ones are.
    pub fn from_float(width: u32, height: u32, pixels: &[[f32; 4]], params: ImageParams) -> Self {
        let pixels: Vec<[f32; 4]> = pixels
            .iter()
            .map(|&[r, g, b, a]| {
                let a = if params.alpha == AlphaMode::None { 1.0 } else { a };
                let v = [r, g, b, a];
                if v.iter().all(|c| c.is_finite()) {
                    v
                } else {
                    [0.0; 4]
                }
            })
            .collect();
        Self::from_texels(width, height, &pixels, params)
    }

    /// A float texture of these texels (rows top first).
    fn from_texels(width: u32, height: u32, pixels: &[[f32; 4]], params: ImageParams) -> Self {
        let mut texels = FloatTexels::new(width as usize, height as usize);
        for y in 0..height as usize {
            for x in 0..width as usize {
                let p = pixels[y * width as usize + x];
                texels.set(x, height as usize - 1 - y, Vec4::from(p));
            }
        }
        ImageTexture {
            width,
            height,
            texels: Texels::Float(texels),
            srgb: params.colorspace == ColorSpace::Srgb,
            params,
        }
    }

    /// Whether the texels are floats (a high-bit-depth file).
    pub fn is_float(&self) -> bool {
        matches!(self.texels, Texels::Float(_))
    }

    /// The filtered texels at `uv` (Cycles' `kernel_tex_image_interp`): RGBA as stored,
    /// premultiplied where the alpha is associated, and for 8-bit sRGB images still
    /// encoded.
    #[inline]
    pub fn lookup(&self, uv: Vec2, interpolation: Interpolation, ext: Extension) -> Vec4 {
        let (w, h) = (self.width as i64, self.height as i64);
        let (x, y) = (uv.x * w as f32, uv.y * h as f32);
        match &self.texels {
            Texels::Byte(t) => filter(t, w, h, x, y, interpolation, ext) * (1.0 / 255.0),
            Texels::Float(t) => filter(t, w, h, x, y, interpolation, ext),
        }
    }

    /// The Image Texture node's colour and alpha at `uv` (Cycles' `svm_image_texture`):
    /// the filtered texels, divided by their alpha when `unassociate` (the node's Alpha
    /// output is used, and [`ImageParams::associates`]), then sRGB-decoded.
    #[inline]
    pub fn eval(&self, uv: Vec2, interpolation: Interpolation, ext: Extension, unassociate: bool) -> Vec4 {
        let mut v = self.lookup(uv, interpolation, ext);
        let a = v.w;
        if unassociate && a != 1.0 && a != 0.0 {
            v = (v.truncate() / a).extend(a);
        }
        if self.srgb {
            // Cycles' `color_srgb_to_linear`: negative values are 0.
            srgb_to_linear_interpolated3(v.truncate().max(Vec3::ZERO)).extend(a)
        } else {
            v
        }
    }

    /// Bilinearly filtered colour (linear RGB) at `uv`, as the Color output of a Linear
    /// Image node whose Alpha is not used.
    #[inline]
    pub fn sample(&self, uv: Vec2, ext: Extension) -> Vec3 {
        self.eval(uv, Interpolation::Linear, ext, false).truncate()
    }
}

/// Texel storage a filter reads: texel `(i, j)` (column, row from the bottom), both
/// inside the image.
trait Fetch {
    fn fetch(&self, i: usize, j: usize) -> Vec4;
}

/// Side of a block of 8-bit texels.
const BLOCK: usize = 4;

/// 4×4 texels, row by row within the block, as RGBA bytes: 64 bytes, one cache line.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(align(64))]
struct Block([[u8; 4]; BLOCK * BLOCK]);

/// 8-bit RGBA texels in blocks of 4×4, so that the four texels of a bilinear lookup are
/// usually in one cache line, and lookups of neighbouring pixels that step over a heavily
/// minified texture land in few lines; row by row, every lookup touched two lines a row
/// apart, and large textures missed the cache on most lookups.
#[derive(Clone, Debug, PartialEq)]
pub struct ByteTexels {
    /// Blocks row by row, `blocks_per_row` of them to a row of blocks.
    blocks: Vec<Block>,
    blocks_per_row: usize,
}

impl ByteTexels {
    fn new(width: usize, height: usize) -> Self {
        let blocks_per_row = width.div_ceil(BLOCK);
        ByteTexels {
            blocks: vec![Block::default(); blocks_per_row * height.div_ceil(BLOCK)],
            blocks_per_row,
        }
    }

    fn set(&mut self, i: usize, j: usize, v: [u8; 4]) {
        let (block, k) = block_index::<BLOCK>(i, j, self.blocks_per_row);
        self.blocks[block].0[k] = v;
    }
}

impl Fetch for ByteTexels {
    /// The codes (0-255) as floats: the filter's lerps then take one vector operation each.
    #[inline(always)]
    fn fetch(&self, i: usize, j: usize) -> Vec4 {
        let (block, k) = block_index::<BLOCK>(i, j, self.blocks_per_row);
        let [r, g, b, a] = self.blocks[block].0[k];
        Vec4::new(r as f32, g as f32, b as f32, a as f32)
    }
}

/// Side of a block of float texels.
const FLOAT_BLOCK: usize = 2;

/// 2×2 float RGBA texels: 64 bytes, one cache line.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(align(64))]
struct FloatBlock([Vec4; FLOAT_BLOCK * FLOAT_BLOCK]);

/// Float RGBA texels in blocks of 2×2 (one cache line each, as [`ByteTexels`]' blocks).
#[derive(Clone, Debug, PartialEq)]
pub struct FloatTexels {
    blocks: Vec<FloatBlock>,
    blocks_per_row: usize,
}

impl FloatTexels {
    fn new(width: usize, height: usize) -> Self {
        let blocks_per_row = width.div_ceil(FLOAT_BLOCK);
        FloatTexels {
            blocks: vec![FloatBlock::default(); blocks_per_row * height.div_ceil(FLOAT_BLOCK)],
            blocks_per_row,
        }
    }

    fn set(&mut self, i: usize, j: usize, v: Vec4) {
        let (block, k) = block_index::<FLOAT_BLOCK>(i, j, self.blocks_per_row);
        self.blocks[block].0[k] = v;
    }
}

impl Fetch for FloatTexels {
    #[inline(always)]
    fn fetch(&self, i: usize, j: usize) -> Vec4 {
        let (block, k) = block_index::<FLOAT_BLOCK>(i, j, self.blocks_per_row);
        self.blocks[block].0[k]
    }
}

/// The block of texel `(i, j)` and its place in the block, for blocks of `SIDE`².
#[inline(always)]
fn block_index<const SIDE: usize>(i: usize, j: usize, blocks_per_row: usize) -> (usize, usize) {
    let block = (j / SIDE) * blocks_per_row + i / SIDE;
    (block, (j % SIDE) * SIDE + i % SIDE)
}

/// Cycles' `frac`: the integer part by truncation, one less for negative `x` (so for a
/// negative whole number it is one below `floor`), and what is left. Coordinates beyond
/// ±2³⁰ texels (an infinite vector) are held there, so that the texel arithmetic cannot
/// overflow.
#[inline(always)]
fn split(x: f32) -> (i64, f32) {
    let x = x.clamp(-1.0e9, 1.0e9);
    let i = x as i64 - (x < 0.0) as i64;
    (i, x - i as f32)
}

/// The image of `w`×`h` texels filtered at texel coordinates `(x, y)` (`uv` times the
/// size), as Cycles' CPU `TextureInterpolator` filters it for each extension.
#[inline(always)]
fn filter<T: Fetch>(t: &T, w: i64, h: i64, x: f32, y: f32, interpolation: Interpolation, ext: Extension) -> Vec4 {
    match interpolation {
        Interpolation::Linear => linear(t, w, h, x, y, ext),
        Interpolation::Closest => closest(t, w, h, x, y, ext),
        Interpolation::Cubic => cubic(t, w, h, x, y, ext),
    }
}

#[inline(always)]
fn closest<T: Fetch>(t: &T, w: i64, h: i64, x: f32, y: f32, ext: Extension) -> Vec4 {
    let (i, j) = (split(x).0, split(y).0);
    let inside = (0..w).contains(&i) && (0..h).contains(&j);
    if ext == Extension::Clip && !inside {
        return Vec4::ZERO;
    }
    t.fetch(wrap(i, w, ext) as usize, wrap(j, h, ext) as usize)
}

#[inline(always)]
fn linear<T: Fetch>(t: &T, w: i64, h: i64, x: f32, y: f32, ext: Extension) -> Vec4 {
    let (x0, fx) = split(x - 0.5);
    let (y0, fy) = split(y - 0.5);
    if ext == Extension::Clip {
        // Texels outside the image are transparent black.
        if x0 < -1 || x0 >= w || y0 < -1 || y0 >= h {
            return Vec4::ZERO;
        }
        let texel = |i: i64, j: i64| {
            if (0..w).contains(&i) && (0..h).contains(&j) {
                t.fetch(i as usize, j as usize)
            } else {
                Vec4::ZERO
            }
        };
        let top = texel(x0, y0 + 1).lerp(texel(x0 + 1, y0 + 1), fx);
        let bottom = texel(x0, y0).lerp(texel(x0 + 1, y0), fx);
        return bottom.lerp(top, fy);
    }
    let (x0, x1) = wrap_pair(x0, w, ext);
    let (y0, y1) = wrap_pair(y0, h, ext);
    let texel = |i: i64, j: i64| t.fetch(i as usize, j as usize);
    let top = texel(x0, y1).lerp(texel(x1, y1), fx);
    let bottom = texel(x0, y0).lerp(texel(x1, y0), fx);
    bottom.lerp(top, fy)
}

/// Cycles' bicubic B-spline: 4×4 texels around the point, weighted by the uniform cubic
/// B-spline (which smooths: at a texel centre it gives (1, 4, 1)/6 of the texel and its
/// neighbours, not the texel).
#[inline(never)]
fn cubic<T: Fetch>(t: &T, w: i64, h: i64, x: f32, y: f32, ext: Extension) -> Vec4 {
    let (x0, fx) = split(x - 0.5);
    let (y0, fy) = split(y - 0.5);
    if ext == Extension::Clip && (x0 < -2 || x0 > w || y0 < -2 || y0 > h) {
        return Vec4::ZERO;
    }
    let (u, v) = (cubic_weights(fx), cubic_weights(fy));
    let index = |i: i64, n: i64| -> Option<usize> {
        if ext == Extension::Clip {
            (0..n).contains(&i).then_some(i as usize)
        } else {
            Some(wrap(i, n, ext) as usize)
        }
    };
    let mut sum = Vec4::ZERO;
    for (b, &vb) in v.iter().enumerate() {
        let Some(j) = index(y0 - 1 + b as i64, h) else {
            continue;
        };
        let mut row = Vec4::ZERO;
        for (a, &ua) in u.iter().enumerate() {
            if let Some(i) = index(x0 - 1 + a as i64, w) {
                row += ua * t.fetch(i, j);
            }
        }
        sum += vb * row;
    }
    sum
}

/// The uniform cubic B-spline's weights of the four texels around a point `t` of the way
/// from the second to the third.
#[inline(always)]
fn cubic_weights(t: f32) -> [f32; 4] {
    [
        (((-1.0 / 6.0) * t + 0.5) * t - 0.5) * t + 1.0 / 6.0,
        ((0.5 * t - 1.0) * t) * t + 2.0 / 3.0,
        ((-0.5 * t + 0.5) * t + 0.5) * t + 1.0 / 6.0,
        (1.0 / 6.0) * t * t * t,
    ]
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

/// Images loaded once per (file, colour space, alpha mode), shared by all materials that
/// use them.
#[derive(Debug, Default)]
pub struct TextureCache {
    index: HashMap<(PathBuf, ImageParams), u32>,
    pub images: Vec<ImageTexture>,
}

impl TextureCache {
    /// Loads (or reuses) the image at `path`; returns its index in `images`.
    pub fn image(&mut self, path: &Path, params: ImageParams) -> Result<u32, String> {
        let key = (path.to_path_buf(), params);
        if let Some(&i) = self.index.get(&key) {
            return Ok(i);
        }
        let img = ImageTexture::load(path, params)?;
        self.images.push(img);
        let i = (self.images.len() - 1) as u32;
        self.index.insert(key, i);
        Ok(i)
    }

    /// The image files loaded, in the order first loaded.
    pub fn files(&self) -> Vec<PathBuf> {
        let mut by_index: Vec<(&u32, &PathBuf)> = self.index.iter().map(|((p, _), i)| (i, p)).collect();
        by_index.sort();
        let mut out: Vec<PathBuf> = Vec::new();
        for (_, p) in by_index {
            if !out.contains(p) {
                out.push(p.clone());
            }
        }
        out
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

    /// A 3×2 RGBA image (PNG rows, top first) of distinct codes.
    fn rgba3x2(params: ImageParams) -> ImageTexture {
        let img = image::RgbaImage::from_fn(3, 2, |x, y| {
            image::Rgba([40 * x as u8 + 10, 100 * y as u8 + 20, 200, 255 - 60 * x as u8])
        });
        ImageTexture::from_rgba8(&img, params)
    }

    fn centre(t: &ImageTexture, i: u32, j: u32) -> Vec2 {
        Vec2::new((i as f32 + 0.5) / t.width as f32, (j as f32 + 0.5) / t.height as f32)
    }

    fn close(a: Vec4, b: Vec4) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    /// Closest gives the texel the point falls in (its centre or anywhere inside), under
    /// every extension; outside the image each extension picks its own.
    #[test]
    fn closest_gives_the_texel_back() {
        let t = rgba3x2(ImageParams::srgb(false));
        let raw = |i: u32, j: u32| t.lookup(centre(&t, i, j), Interpolation::Linear, Extension::Extend);
        for ext in [Extension::Repeat, Extension::Extend, Extension::Clip, Extension::Mirror] {
            for j in 0..2 {
                for i in 0..3 {
                    let c = centre(&t, i, j);
                    assert_eq!(t.lookup(c, Interpolation::Closest, ext), raw(i, j));
                    let corner = c + Vec2::new(0.16, 0.24); // still inside the texel
                    assert_eq!(t.lookup(corner, Interpolation::Closest, ext), raw(i, j));
                }
            }
        }
        let left = Vec2::new(-0.1, 0.25); // just left of texel (0, 0)
        assert_eq!(t.lookup(left, Interpolation::Closest, Extension::Repeat), raw(2, 0));
        assert_eq!(t.lookup(left, Interpolation::Closest, Extension::Extend), raw(0, 0));
        assert_eq!(t.lookup(left, Interpolation::Closest, Extension::Mirror), raw(0, 0));
        assert_eq!(t.lookup(left, Interpolation::Closest, Extension::Clip), Vec4::ZERO);
        // the first texel's row starts at v = 0, the bottom of the picture
        assert!((raw(1, 0).y - 120.0 / 255.0).abs() < 1e-7);
    }

    /// The B-spline reproduces constants and linear ramps exactly (at texel centres too)
    /// and otherwise smooths: at a centre, (1, 4, 1)/6 of the texel and its neighbours.
    #[test]
    fn cubic_is_cycles_b_spline() {
        let ramp = image::RgbImage::from_fn(8, 8, |x, y| image::Rgb([20 * x as u8 + 30, 200, 10 * y as u8]));
        let t = ImageTexture::from_rgb8(&ramp, false);
        for (u, v) in [(0.3, 0.4), (0.5, 0.5), (0.45, 0.6), (0.31, 0.37)] {
            let uv = Vec2::new(u, v);
            let linear = t.lookup(uv, Interpolation::Linear, Extension::Extend);
            let cubic = t.lookup(uv, Interpolation::Cubic, Extension::Extend);
            assert!(close(linear, cubic), "{uv}: {linear} vs {cubic}");
        }
        let t = rgba3x2(ImageParams::srgb(false));
        let raw = |i: u32, j: u32| t.lookup(centre(&t, i, j), Interpolation::Closest, Extension::Repeat);
        let got = t.lookup(centre(&t, 1, 0), Interpolation::Cubic, Extension::Repeat);
        let mut expect = Vec4::ZERO;
        for (dj, wj) in [(-1i32, 1.0), (0, 4.0), (1, 1.0)] {
            for (di, wi) in [(-1i32, 1.0), (0, 4.0), (1, 1.0)] {
                let (i, j) = ((1 + di).rem_euclid(3) as u32, dj.rem_euclid(2) as u32);
                expect += wi * wj / 36.0 * raw(i, j);
            }
        }
        assert!(close(got, expect), "{got} vs {expect}");
        let weights = cubic_weights(0.37);
        assert!((weights.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }

    /// Clip reads transparent black outside: the bilinear filter fades to half at the
    /// edge and to nothing half a texel out; Mirror reflects.
    #[test]
    fn clip_fades_and_mirror_reflects() {
        let t = rgba3x2(ImageParams::srgb(false));
        let inside = t.lookup(centre(&t, 0, 0), Interpolation::Linear, Extension::Clip);
        let edge = t.lookup(Vec2::new(0.0, 0.25), Interpolation::Linear, Extension::Clip);
        assert!(close(edge, inside * 0.5), "{edge} vs {inside}");
        let out = Vec2::new(-0.5 / 3.0, 0.25);
        assert_eq!(t.lookup(out, Interpolation::Linear, Extension::Clip), Vec4::ZERO);
        assert!(t.lookup(out, Interpolation::Cubic, Extension::Clip).w > 0.0);
        assert_eq!(
            t.lookup(Vec2::new(-1.0, 0.25), Interpolation::Cubic, Extension::Clip),
            Vec4::ZERO
        );
        let mirrored = t.lookup(Vec2::new(-0.5 / 3.0, 0.25), Interpolation::Linear, Extension::Mirror);
        assert!(close(mirrored, inside));
        let mirrored = t.lookup(Vec2::new(-1.1, 0.25), Interpolation::Closest, Extension::Mirror);
        assert_eq!(
            mirrored,
            t.lookup(Vec2::new(0.9, 0.25), Interpolation::Closest, Extension::Repeat)
        );
    }

    /// A PNG's straight alpha is associated when it loads (`c·a/255`, truncated) unless
    /// the image is data, channel-packed or ignores its alpha; the node's Alpha output
    /// divides it back.
    #[test]
    fn png_alpha_is_associated_as_cycles_does() {
        let img = image::RgbaImage::from_fn(1, 1, |_, _| image::Rgba([200, 100, 7, 128]));
        let at = Vec2::splat(0.5);
        let code = |v: f32| (v * 255.0).round() as u32;
        for alpha in [AlphaMode::Straight, AlphaMode::Premultiplied] {
            let t = ImageTexture::from_rgba8(
                &img,
                ImageParams {
                    colorspace: ColorSpace::Linear,
                    alpha,
                },
            );
            let v = t.lookup(at, Interpolation::Linear, Extension::Repeat);
            assert_eq!([code(v.x), code(v.y), code(v.z), code(v.w)], [100, 50, 3, 128]);
            let straight = t.eval(at, Interpolation::Linear, Extension::Repeat, true);
            assert!((straight.x - 100.0 / 128.0).abs() < 1e-6, "{straight}");
        }
        let packed = ImageParams {
            colorspace: ColorSpace::Linear,
            alpha: AlphaMode::ChannelPacked,
        };
        let data = ImageParams {
            colorspace: ColorSpace::NonColor,
            alpha: AlphaMode::Straight,
        };
        for params in [packed, data] {
            let v = ImageTexture::from_rgba8(&img, params).lookup(at, Interpolation::Linear, Extension::Repeat);
            assert_eq!([code(v.x), code(v.w)], [200, 128]);
        }
        let ignored = ImageParams {
            colorspace: ColorSpace::Linear,
            alpha: AlphaMode::None,
        };
        let v = ImageTexture::from_rgba8(&img, ignored).lookup(at, Interpolation::Linear, Extension::Repeat);
        assert_eq!([code(v.x), code(v.w)], [200, 255]);
        assert!(!packed.associates() && !data.associates() && !ignored.associates());
    }

    /// 16-bit PNGs associate in 16-bit integers; float files keep their values (EXR is
    /// premultiplied already), an sRGB-tagged one is decoded after filtering, non-finite
    /// texels are transparent black.
    #[test]
    fn high_bit_depth_images_are_floats() {
        let img = image::ImageBuffer::from_fn(1, 1, |_, _| image::Rgba([60000u16, 1000, 0, 32768]));
        let t = ImageTexture::from_rgba16(
            &img,
            ImageParams {
                colorspace: ColorSpace::Linear,
                ..Default::default()
            },
        );
        assert!(t.is_float());
        let v = t.lookup(Vec2::splat(0.5), Interpolation::Closest, Extension::Repeat);
        assert_eq!(v.x, (60000u32 * 32768 / 65535) as f32 / 65535.0);
        let pixels = [[2.0, 0.5, 0.25, 0.5], [f32::NAN, 1.0, 1.0, 1.0]];
        let linear = ImageParams {
            colorspace: ColorSpace::Linear,
            ..Default::default()
        };
        let t = ImageTexture::from_float(2, 1, &pixels, linear);
        let at = |u: f32| Vec2::new(u, 0.5);
        assert_eq!(
            t.lookup(at(0.25), Interpolation::Linear, Extension::Extend),
            Vec4::new(2.0, 0.5, 0.25, 0.5)
        );
        assert_eq!(t.lookup(at(0.75), Interpolation::Linear, Extension::Extend), Vec4::ZERO);
        assert_eq!(t.eval(at(0.25), Interpolation::Linear, Extension::Extend, true).x, 4.0);
        let srgb = ImageTexture::from_float(2, 1, &pixels, ImageParams::srgb(true));
        let mid = srgb.eval(at(0.5), Interpolation::Linear, Extension::Extend, false);
        assert!((mid.y - crate::color::srgb_to_linear(0.25)).abs() < 1e-6, "{mid}");
    }

    /// Infinite or NaN coordinates (a graph's division by zero) give some value, never a
    /// panic.
    #[test]
    fn any_coordinate_is_looked_up() {
        let t = rgba3x2(ImageParams::default());
        for x in [f32::INFINITY, f32::NEG_INFINITY, f32::NAN, 3e30, -3e30] {
            for interpolation in [Interpolation::Closest, Interpolation::Linear, Interpolation::Cubic] {
                for ext in [Extension::Repeat, Extension::Extend, Extension::Clip, Extension::Mirror] {
                    let _ = t.eval(Vec2::new(x, 0.5), interpolation, ext, true);
                    let _ = t.eval(Vec2::new(0.5, x), interpolation, ext, true);
                }
            }
        }
    }

    #[test]
    fn colour_spaces_by_blenders_names_and_aliases() {
        for (name, space) in [
            ("sRGB", ColorSpace::Srgb),
            ("Non-Color", ColorSpace::NonColor),
            ("Raw", ColorSpace::NonColor),
            ("Linear Rec.709", ColorSpace::Linear),
            ("Linear", ColorSpace::Linear),
            ("ACEScg", ColorSpace::Srgb),
        ] {
            assert_eq!(ColorSpace::from_blender(name), space, "{name}");
        }
        assert_eq!("Smart".parse::<Interpolation>(), Ok(Interpolation::Cubic));
        assert!("Bilinear".parse::<Interpolation>().is_err());
        assert!("premul".parse::<AlphaMode>().is_err());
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
