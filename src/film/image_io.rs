//! Reading and writing image files. Formats are chosen by extension; every output is
//! written to a temporary file beside the target and renamed over it, so an interrupted or
//! failed write never leaves a truncated image behind.

use image::codecs::pnm::{PnmEncoder, PnmSubtype, SampleEncoding};
use image::{ImageEncoder, RgbImage};
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::part::{Stamp, Window};

/// What went wrong reading or writing an image. Each message is whole: the underlying
/// error is part of it rather than a `source`, which reporters that print the chain
/// (`anyhow`'s `{:#}`) would print a second time.
#[derive(Debug, thiserror::Error)]
pub enum ImageIoError {
    #[error("{path}: unsupported image extension (expected .png, .ppm, .jpg or .exr)")]
    UnsupportedExtension { path: PathBuf },
    #[error("{path}: {error}")]
    Io { path: PathBuf, error: std::io::Error },
    #[error("{path}: {error}")]
    Image { path: PathBuf, error: image::ImageError },
    #[error("{path}: {message}")]
    Exr { path: PathBuf, message: String },
    /// Found before a render starts ([`check_writable`]).
    #[error("{path}: cannot be written: {reason}")]
    Unwritable { path: PathBuf, reason: String },
}

/// 8-bit output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Png,
    /// PPM P6 (binary) or, with `ascii`, P3.
    Ppm {
        ascii: bool,
    },
    Jpeg,
    /// Linear float OpenEXR.
    Exr,
}

impl Format {
    pub fn from_path(path: &Path, ppm_ascii: bool) -> Result<Format, ImageIoError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("ppm") => Ok(Format::Ppm { ascii: ppm_ascii }),
            Some("jpg") | Some("jpeg") => Ok(Format::Jpeg),
            Some("exr") => Ok(Format::Exr),
            _ => Err(ImageIoError::UnsupportedExtension {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// The directory `path` is written into (`.` for a bare file name).
fn directory_of(path: &Path) -> &Path {
    path.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// The temporary file [`write_atomically`] writes before renaming it to `path`.
fn temporary_for(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    directory_of(path).join(format!(".{name}.{}.tmp", std::process::id()))
}

/// Checks that [`write_atomically`] can write `path`, so that a render stops at once
/// rather than after its work when the output is not writable: the directory must exist,
/// `path` must not be one, and a file must be creatable beside it (the temporary file is
/// created and removed).
pub fn check_writable(path: &Path) -> Result<(), ImageIoError> {
    let unwritable = |reason: String| ImageIoError::Unwritable {
        path: path.to_path_buf(),
        reason,
    };
    let dir = directory_of(path);
    if !dir.is_dir() {
        let what = if dir.exists() {
            "is not a directory"
        } else {
            "does not exist"
        };
        return Err(unwritable(format!("the directory `{}` {what}", dir.display())));
    }
    if path.is_dir() {
        return Err(unwritable("it is a directory".into()));
    }
    let tmp = temporary_for(path);
    fs::File::create(&tmp).map_err(|e| unwritable(format!("cannot create a file in `{}`: {e}", dir.display())))?;
    let _ = fs::remove_file(&tmp);
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file in the same directory.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> Result<(), ImageIoError>,
) -> Result<(), ImageIoError> {
    let io = |error| ImageIoError::Io {
        path: path.to_path_buf(),
        error,
    };
    let tmp = temporary_for(path);
    let result = (|| {
        let file = fs::File::create(&tmp).map_err(io)?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        fs::rename(&tmp, path).map_err(io)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Writes an 8-bit image in `format` (not EXR; see [`write_exr`]).
pub fn write_rgb8(path: &Path, img: &RgbImage, format: Format) -> Result<(), ImageIoError> {
    let err = |error| ImageIoError::Image {
        path: path.to_path_buf(),
        error,
    };
    write_atomically(path, |w| {
        let (wd, ht) = img.dimensions();
        match format {
            Format::Png => image::codecs::png::PngEncoder::new(w)
                .write_image(img.as_raw(), wd, ht, image::ExtendedColorType::Rgb8)
                .map_err(err),
            Format::Jpeg => image::codecs::jpeg::JpegEncoder::new_with_quality(w, 95)
                .write_image(img.as_raw(), wd, ht, image::ExtendedColorType::Rgb8)
                .map_err(err),
            Format::Ppm { ascii } => {
                let enc = if ascii {
                    PnmSubtype::Pixmap(SampleEncoding::Ascii)
                } else {
                    PnmSubtype::Pixmap(SampleEncoding::Binary)
                };
                PnmEncoder::new(w)
                    .with_subtype(enc)
                    .write_image(img.as_raw(), wd, ht, image::ExtendedColorType::Rgb8)
                    .map_err(err)
            }
            Format::Exr => Err(ImageIoError::UnsupportedExtension {
                path: path.to_path_buf(),
            }),
        }
    })
}

/// Writes an 8-bit RGBA PNG (straight alpha, as PNG defines it).
pub fn write_rgba8(path: &Path, img: &image::RgbaImage) -> Result<(), ImageIoError> {
    let err = |error| ImageIoError::Image {
        path: path.to_path_buf(),
        error,
    };
    write_atomically(path, |w| {
        let (wd, ht) = img.dimensions();
        image::codecs::png::PngEncoder::new(w)
            .write_image(img.as_raw(), wd, ht, image::ExtendedColorType::Rgba8)
            .map_err(err)
    })
}

/// Which samples of a render an EXR holds, written into its header (see
/// [`super::part::Stamp`]) so that parts of one render can be told apart and combined: the
/// samples per pixel taken (the mean's weight), the first of them and the sequence's length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleCount {
    pub taken: u32,
    pub first: u32,
    pub spp: u32,
}

impl SampleCount {
    /// The sample count in the header of an EXR this project wrote, if it has one.
    pub fn read(path: &Path) -> Result<Option<SampleCount>, ImageIoError> {
        Ok(super::part::Stamp::read(path)?.samples)
    }
}

/// Writes linear RGB floats (row-major from the top-left) as a plain OpenEXR file, with an
/// alpha channel when `alpha` is given (the colours are then premultiplied by it, as
/// Cycles writes them).
pub fn write_exr(
    path: &Path,
    width: u32,
    height: u32,
    pixels: &[glam::Vec3],
    alpha: Option<&[f32]>,
) -> Result<(), ImageIoError> {
    let mut film = crate::film::Film::new(width, height);
    film.pixels = pixels.to_vec();
    film.alpha = alpha.map(<[f32]>::to_vec);
    write_film_exr(path, &film, &ExrLayout::default())
}

/// How a film is laid out in an EXR.
#[derive(Clone, Copy, Debug, Default)]
pub struct ExrLayout<'a> {
    /// Blender's multilayer channel names under this view layer, with the film's passes
    /// ([`write_film_exr`]); `None`: plain `R`, `G`, `B` (and `A`), the colour alone.
    pub layer: Option<&'a str>,
    /// Where the film lies in its frame (the data window in the display window); `None`:
    /// the film is the frame.
    pub window: Option<Window>,
    /// What the header says about the render.
    pub stamp: Option<&'a Stamp>,
}

/// How our EXRs are encoded. Blocks are compressed in parallel; written in the order they
/// finish, two runs of the same render gave different files. Increasing order makes the
/// file a function of the pixels.
fn exr_encoding() -> exr::prelude::Encoding {
    exr::prelude::Encoding {
        line_order: exr::prelude::LineOrder::Increasing,
        ..exr::prelude::Encoding::FAST_LOSSLESS
    }
}

/// Encodes an EXR with `encode` into memory (the exr crate wants a seekable writer), then
/// writes it to `path` atomically.
fn write_exr_with(
    path: &Path,
    encode: impl FnOnce(&mut std::io::Cursor<Vec<u8>>) -> exr::error::UnitResult,
) -> Result<(), ImageIoError> {
    let mut buf = std::io::Cursor::new(Vec::new());
    encode(&mut buf).map_err(|e| ImageIoError::Exr {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomically(path, |out| {
        out.write_all(buf.get_ref()).map_err(|error| ImageIoError::Io {
            path: path.to_path_buf(),
            error,
        })
    })
}

/// The channels of a film by name: plain `R`, `G`, `B` (`A`), or under `layer` Blender's
/// multilayer names ("ViewLayer.Combined.R", "ViewLayer.Denoising Albedo.R",
/// "ViewLayer.Depth.Z", ...), so that compositors read it as they read a Cycles render:
/// Combined (RGBA; alpha 1 for an opaque film), Noisy Image (the colour before denoising,
/// when it was denoised), Denoising Albedo, Denoising Normal, Denoising Depth, Depth (10¹⁰
/// where a pixel's first sample met nothing, as Blender writes it), Normal, Object Index,
/// and with adaptive sampling Debug Sample Count.
pub fn film_channels(film: &crate::film::Film, layer: Option<&str>) -> Vec<(String, Vec<f32>)> {
    let mut channels = Vec::new();
    let Some(layer) = layer else {
        for (c, name) in ["R", "G", "B"].iter().enumerate() {
            channels.push((name.to_string(), film.pixels.iter().map(|p| p[c]).collect()));
        }
        if let Some(alpha) = &film.alpha {
            channels.push(("A".into(), alpha.clone()));
        }
        return channels;
    };
    let passes = film.passes.as_deref().unwrap_or_default();
    let mut add = |name: &str, values: Vec<f32>| channels.push((format!("{layer}.{name}"), values));
    let rgb = |add: &mut dyn FnMut(&str, Vec<f32>), pass: &str, names: [&str; 3], v: &[glam::Vec3]| {
        for (c, name) in names.iter().enumerate() {
            add(&format!("{pass}.{name}"), v.iter().map(|p| p[c]).collect());
        }
    };
    rgb(&mut add, "Combined", ["R", "G", "B"], &film.pixels);
    let alpha = match &film.alpha {
        Some(a) => a.clone(),
        None => vec![1.0; film.pixels.len()],
    };
    if let Some(noisy) = &film.noisy {
        rgb(&mut add, "Noisy Image", ["R", "G", "B"], noisy);
        add("Noisy Image.A", alpha.clone());
    }
    add("Combined.A", alpha);
    if !passes.is_empty() {
        let of = |f: fn(&crate::film::PixelPasses) -> glam::Vec3| passes.iter().map(f).collect::<Vec<_>>();
        rgb(&mut add, "Denoising Albedo", ["R", "G", "B"], &of(|p| p.albedo));
        rgb(&mut add, "Denoising Normal", ["X", "Y", "Z"], &of(|p| p.guide_normal));
        add("Denoising Depth.Z", passes.iter().map(|p| p.guide_depth).collect());
        rgb(&mut add, "Normal", ["X", "Y", "Z"], &of(|p| p.normal));
        let depth = passes.iter().map(|p| if p.depth == 0.0 { 1e10 } else { p.depth });
        add("Depth.Z", depth.collect());
        add("Object Index.X", passes.iter().map(|p| p.object).collect());
    }
    if let Some(counts) = &film.samples {
        add("Debug Sample Count.X", counts.iter().map(|&n| n as f32).collect());
    }
    channels
}

/// Writes a film as an OpenEXR file laid out as `layout` says: its channels
/// ([`film_channels`]), its place in the frame and its stamp.
pub fn write_film_exr(path: &Path, film: &crate::film::Film, layout: &ExrLayout) -> Result<(), ImageIoError> {
    write_channels_exr(
        path,
        (film.width, film.height),
        film_channels(film, layout.layer),
        layout.window,
        layout.stamp,
    )
}

/// Writes named channels of `size` pixels (row-major) as one EXR layer, placed in its frame
/// by `window`, with `stamp` in the header.
pub fn write_channels_exr(
    path: &Path,
    size: (u32, u32),
    channels: Vec<(String, Vec<f32>)>,
    window: Option<Window>,
    stamp: Option<&Stamp>,
) -> Result<(), ImageIoError> {
    use exr::prelude::*;
    let list: Vec<AnyChannel<FlatSamples>> = channels
        .into_iter()
        .map(|(name, values)| AnyChannel::new(Text::from_slice_unchecked(name.as_bytes()), FlatSamples::F32(values)))
        .collect();
    let window = window.unwrap_or(Window {
        frame: size,
        origin: (0, 0),
    });
    let attributes = LayerAttributes {
        layer_position: Vec2(window.origin.0 as i32, window.origin.1 as i32),
        ..LayerAttributes::default()
    };
    let layer = Layer::new(
        (size.0 as usize, size.1 as usize),
        attributes,
        exr_encoding(),
        AnyChannels::sort(list.into()),
    );
    let mut image = Image::from_layer(layer);
    image.attributes.display_window = IntegerBounds::new((0, 0), (window.frame.0 as usize, window.frame.1 as usize));
    for (name, value) in stamp.map(Stamp::attributes).unwrap_or_default() {
        image.attributes.other.insert(Text::from(name), value);
    }
    write_exr_with(path, |buf| image.write().to_buffered(buf))
}

/// Reads the first RGB(A) layer of an OpenEXR file as linear floats (row-major from the
/// top-left of its data window): `(width, height, pixels)`.
pub fn read_exr(path: &Path) -> Result<(u32, u32, Vec<glam::Vec3>), ImageIoError> {
    use exr::prelude::*;
    let exr_err = |e: exr::error::Error| ImageIoError::Exr {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let image = read_first_rgba_layer_from_file(
        path,
        |resolution, _| (resolution.width(), vec![glam::Vec3::ZERO; resolution.area()]),
        |(w, pixels), p, (r, g, b, _a): (f32, f32, f32, f32)| pixels[p.y() * *w + p.x()] = glam::Vec3::new(r, g, b),
    )
    .map_err(exr_err)?;
    let size = image.layer_data.size;
    let (_, pixels) = image.layer_data.channel_data.pixels;
    Ok((size.width() as u32, size.height() as u32, pixels))
}

/// Reads any image the `image` crate understands (PNG, JPEG, PPM P3/P6 with comments) as
/// 8-bit RGB.
pub fn read_rgb8(path: &Path) -> Result<RgbImage, ImageIoError> {
    let reader = image::ImageReader::open(path).map_err(|error| ImageIoError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let reader = reader.with_guessed_format().map_err(|error| ImageIoError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    let img = reader.decode().map_err(|error| ImageIoError::Image {
        path: path.to_path_buf(),
        error,
    })?;
    Ok(img.to_rgb8())
}

/// An image file's pixels as a texture reads them, rows from the top: 8-bit files as their
/// RGB or RGBA codes, 16-bit ones (PNG) as RGBA codes, float ones (OpenEXR, Radiance .hdr)
/// as floats (without an alpha channel, alpha is 1).
#[derive(Clone, Debug, PartialEq)]
pub enum TextureFile {
    Rgb8(RgbImage),
    Rgba8(image::RgbaImage),
    Rgba16(image::ImageBuffer<image::Rgba<u16>, Vec<u16>>),
    Float {
        width: u32,
        height: u32,
        pixels: Vec<[f32; 4]>,
    },
}

/// Reads an image file for a texture: its format from its first bytes (OpenEXR, else what
/// the `image` crate recognises: PNG, JPEG, PPM, Radiance .hdr), whatever its extension
/// says, since a packed image may be written under its Blender name.
pub fn read_texture(path: &Path) -> Result<TextureFile, ImageIoError> {
    let io = |error| ImageIoError::Io {
        path: path.to_path_buf(),
        error,
    };
    let bytes = fs::read(path).map_err(io)?;
    if bytes.starts_with(&[0x76, 0x2f, 0x31, 0x01]) {
        return read_exr_rgba(path, &bytes);
    }
    let reader = image::ImageReader::new(std::io::Cursor::new(&bytes))
        .with_guessed_format()
        .map_err(io)?;
    let img = reader.decode().map_err(|error| ImageIoError::Image {
        path: path.to_path_buf(),
        error,
    })?;
    use image::DynamicImage as D;
    Ok(match img {
        D::ImageLuma8(_) | D::ImageRgb8(_) => TextureFile::Rgb8(img.into_rgb8()),
        D::ImageLumaA8(_) | D::ImageRgba8(_) => TextureFile::Rgba8(img.into_rgba8()),
        D::ImageLuma16(_) | D::ImageLumaA16(_) | D::ImageRgb16(_) | D::ImageRgba16(_) => {
            TextureFile::Rgba16(img.into_rgba16())
        }
        _ => {
            let f = img.to_rgba32f();
            let (width, height) = f.dimensions();
            TextureFile::Float {
                width,
                height,
                pixels: f.pixels().map(|p| p.0).collect(),
            }
        }
    })
}

/// The first RGB(A) layer of an OpenEXR file's bytes (alpha 1 where it has none).
fn read_exr_rgba(path: &Path, bytes: &[u8]) -> Result<TextureFile, ImageIoError> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |resolution, _| (resolution.width(), vec![[0.0f32; 4]; resolution.area()]),
            |(w, pixels), p, (r, g, b, a): (f32, f32, f32, f32)| pixels[p.y() * *w + p.x()] = [r, g, b, a],
        )
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| ImageIoError::Exr {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    let size = image.layer_data.size;
    let (_, pixels) = image.layer_data.channel_data.pixels;
    Ok(TextureFile::Float {
        width: size.width() as u32,
        height: size.height() as u32,
        pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmpdir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("raytracer-imgio-{tag}-{}", std::process::id()));
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn sample() -> RgbImage {
        RgbImage::from_fn(5, 3, |x, y| {
            image::Rgb([(x * 50) as u8, (y * 100) as u8, 255 - (x * 10) as u8])
        })
    }

    #[test]
    fn ppm_p6_and_p3_round_trip() {
        let d = tmpdir("rt");
        for ascii in [false, true] {
            let p = d.join(format!("a{ascii}.ppm"));
            write_rgb8(&p, &sample(), Format::Ppm { ascii }).unwrap();
            let head = fs::read(&p).unwrap();
            assert_eq!(&head[..2], if ascii { b"P3" } else { b"P6" });
            assert_eq!(read_rgb8(&p).unwrap(), sample());
        }
    }

    #[test]
    fn ppm_with_comments_reads() {
        let d = tmpdir("comments");
        let p = d.join("c.ppm");
        fs::write(
            &p,
            "P3\n# made by hand\n2 1 # width height\n# max next\n255\n255 0 0  0 0 255\n",
        )
        .unwrap();
        let img = read_rgb8(&p).unwrap();
        assert_eq!(img.get_pixel(0, 0).0, [255, 0, 0]);
        assert_eq!(img.get_pixel(1, 0).0, [0, 0, 255]);
        let mut bin = b"P6\n# binary with a comment\n2 1\n255\n".to_vec();
        bin.extend_from_slice(&[1, 2, 3, 4, 5, 6]);
        fs::write(&p, bin).unwrap();
        assert_eq!(read_rgb8(&p).unwrap().get_pixel(1, 0).0, [4, 5, 6]);
    }

    #[test]
    fn failed_write_leaves_no_file() {
        let d = tmpdir("fail");
        let p = d.join("x.png");
        let r = write_atomically(&p, |_| Err(ImageIoError::UnsupportedExtension { path: p.clone() }));
        assert!(r.is_err());
        assert!(!p.exists());
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0, "temporary file removed");
    }

    #[test]
    fn exr_writes() {
        let d = tmpdir("exr");
        let p = d.join("x.exr");
        write_exr(&p, 2, 2, &[glam::Vec3::new(0.5, 2.0, 100.0); 4], None).unwrap();
        let img = exr::prelude::read_first_rgba_layer_from_file(
            &p,
            |r, _| vec![(0.0f32, 0.0f32, 0.0f32); r.area()],
            |v: &mut Vec<(f32, f32, f32)>, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                v[pos.y() * 2 + pos.x()] = (r, g, b)
            },
        )
        .unwrap();
        assert_eq!(img.layer_data.channel_data.pixels[3], (0.5, 2.0, 100.0));
    }

    /// The same pixels give the same bytes, though the blocks are compressed in parallel
    /// (an image of many 64x64 blocks, written several times).
    #[test]
    fn exr_files_are_deterministic() {
        let d = tmpdir("exr-det");
        let (w, h) = (700, 450);
        let pixels: Vec<glam::Vec3> = (0..w * h)
            .map(|i| glam::Vec3::new((i % 977) as f32 * 0.01, (i % 13) as f32, (i / w) as f32 * 0.5))
            .collect();
        let bytes: Vec<Vec<u8>> = (0..4)
            .map(|k| {
                let p = d.join(format!("x{k}.exr"));
                write_exr(&p, w as u32, h as u32, &pixels, None).unwrap();
                fs::read(&p).unwrap()
            })
            .collect();
        assert!(bytes.windows(2).all(|b| b[0] == b[1]));
    }

    /// Texture files by their contents: an EXR under a PNG's name, 16-bit PNGs as codes,
    /// 8-bit ones as RGB or RGBA.
    #[test]
    fn texture_files_are_read_by_their_contents() {
        let d = tmpdir("texture");
        let exr = d.join("looks-like.png");
        let px = [glam::Vec3::new(2.5, 0.5, -1.0), glam::Vec3::ONE];
        write_exr(&exr, 2, 1, &px, Some(&[0.25, 1.0])).unwrap();
        match read_texture(&exr).unwrap() {
            TextureFile::Float {
                width: 2,
                height: 1,
                pixels,
            } => assert_eq!(pixels[0], [2.5, 0.5, -1.0, 0.25]),
            other => panic!("{other:?}"),
        }
        let png16 = d.join("deep.png");
        image::ImageBuffer::<image::Rgb<u16>, _>::from_fn(1, 1, |_, _| image::Rgb([1, 40000, 65535]))
            .save(&png16)
            .unwrap();
        match read_texture(&png16).unwrap() {
            TextureFile::Rgba16(img) => assert_eq!(img.get_pixel(0, 0).0, [1, 40000, 65535, 65535]),
            other => panic!("{other:?}"),
        }
        let png8 = d.join("rgba.png");
        image::RgbaImage::from_fn(1, 1, |_, _| image::Rgba([1, 2, 3, 4]))
            .save(&png8)
            .unwrap();
        assert!(matches!(read_texture(&png8).unwrap(), TextureFile::Rgba8(_)));
        assert!(matches!(
            read_texture(&d.join("none.png")),
            Err(ImageIoError::Io { .. })
        ));
        fs::remove_dir_all(d).unwrap();
    }
}
