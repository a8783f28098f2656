//! A render's EXR as one part of a larger render. Renders split across machines (regions of
//! the frame, ranges of the sample sequence) write EXRs that say what they are: a
//! [`Stamp`] in the header (which scene and settings, which samples, how the whole is to
//! be displayed) and the region as the EXR's data window inside the frame's display
//! window. [`read_part`] reads one back for [`super::merge`].

use super::image_io::{ImageIoError, SampleCount};
use super::{Film, PixelPasses};
use crate::color::DisplaySettings;
use crate::math::Vec3;
use crate::render::PixelRegion;
use crate::scene::desc::DenoiseDesc;
use exr::meta::attribute::{AttributeValue, Text};
use std::collections::HashMap;
use std::path::Path;

/// What an EXR of ours records about the render it is (part of), in its header.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stamp {
    /// `raytracer/samples`, `raytracer/first_sample`, `raytracer/spp`.
    pub samples: Option<SampleCount>,
    /// `raytracer/scene`: the fingerprint of the scene file and of the settings that shape
    /// its pixels ([`fingerprint`]); parts of one render share it.
    pub scene: Option<String>,
    /// `raytracer/view`, `look`, `display`, `ocio_config`, `exposure`, `gamma`, `dither`:
    /// how the whole render becomes a picture.
    pub display: Option<DisplaySettings>,
    /// `raytracer/display_referred`: the values are a picture already (normals).
    pub display_referred: bool,
    /// `raytracer/denoise`: the scene's Denoise settings (`on` or `off`, then Blender's
    /// names of guides, prefilter and quality; path tracer only), and `raytracer/denoised`
    /// whether these pixels had it.
    pub denoise: Option<DenoiseDesc>,
    pub denoised: bool,
    /// `raytracer/interrupted`: the render was stopped before it took all its samples, in
    /// the pass of these samples; the file holds the whole frame, each pixel's count, and
    /// what `render --resume` needs.
    pub interrupted: Option<[u32; 2]>,
}

/// FNV-1a, 64 bits: a hash whose value is fixed by its definition (std's `DefaultHasher`
/// may change between Rust releases), for fingerprints compared across machines.
pub fn fingerprint(parts: &[&[u8]]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for part in parts {
        // The length first, so that ("ab", "c") and ("a", "bc") differ.
        for &b in (part.len() as u64).to_le_bytes().iter().chain(part.iter()) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

fn text(s: &str) -> AttributeValue {
    // UTF-8 bytes, as Blender stores its strings in EXR headers.
    AttributeValue::Text(Text::from_slice_unchecked(s.as_bytes()))
}

impl Stamp {
    /// The header attributes.
    pub(super) fn attributes(&self) -> Vec<(&'static str, AttributeValue)> {
        let mut out = Vec::new();
        if let Some(s) = &self.samples {
            let i = |v: u32| AttributeValue::I32(v.min(i32::MAX as u32) as i32);
            out.push(("raytracer/samples", i(s.taken)));
            out.push(("raytracer/first_sample", i(s.first)));
            out.push(("raytracer/spp", i(s.spp)));
        }
        if let Some(scene) = &self.scene {
            out.push(("raytracer/scene", text(scene)));
        }
        if let Some(d) = &self.display {
            out.push(("raytracer/view", text(&d.view)));
            for (name, value) in [
                ("raytracer/look", &d.look),
                ("raytracer/display", &d.device),
                ("raytracer/ocio_config", &d.ocio_config),
            ] {
                if let Some(v) = value {
                    out.push((name, text(v)));
                }
            }
            out.push(("raytracer/exposure", AttributeValue::F32(d.exposure)));
            out.push(("raytracer/gamma", AttributeValue::F32(d.gamma)));
            out.push(("raytracer/dither", AttributeValue::F32(d.dither)));
        }
        if self.display_referred {
            out.push(("raytracer/display_referred", AttributeValue::I32(1)));
        }
        if let Some(d) = &self.denoise {
            let on = if d.enabled { "on" } else { "off" };
            out.push(("raytracer/denoise", text(&format!("{on} {}", d.names().join(" ")))));
        }
        if self.denoised {
            out.push(("raytracer/denoised", AttributeValue::I32(1)));
        }
        if let Some([a, b]) = self.interrupted {
            out.push(("raytracer/interrupted", text(&format!("{a}..{b}"))));
        }
        out
    }

    /// The stamp in the header of an EXR (unset where this project did not write it).
    pub fn read(path: &Path) -> Result<Stamp, ImageIoError> {
        let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| ImageIoError::Exr {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let Some(header) = meta.headers.first() else {
            return Ok(Stamp::default());
        };
        Ok(Stamp::from_attributes(|name| {
            let name = Text::from_slice_unchecked(name.as_bytes());
            let shared = header.shared_attributes.other.get(&name);
            shared.or(header.own_attributes.other.get(&name)).cloned()
        }))
    }

    /// The stamp in a header's attributes; what is missing stays unset.
    fn from_attributes(get: impl Fn(&str) -> Option<AttributeValue>) -> Stamp {
        let int = |name: &str| match get(name) {
            Some(AttributeValue::I32(v)) => u32::try_from(v).ok(),
            _ => None,
        };
        let float = |name: &str| match get(name) {
            Some(AttributeValue::F32(v)) => Some(v),
            _ => None,
        };
        let string = |name: &str| match get(name) {
            Some(AttributeValue::Text(t)) => Some(String::from_utf8_lossy(t.bytes()).into_owned()),
            _ => None,
        };
        let samples = match (
            int("raytracer/samples"),
            int("raytracer/first_sample"),
            int("raytracer/spp"),
        ) {
            (Some(taken), Some(first), Some(spp)) => Some(SampleCount { taken, first, spp }),
            _ => None,
        };
        let display = string("raytracer/view").map(|view| DisplaySettings {
            view,
            look: string("raytracer/look"),
            device: string("raytracer/display"),
            ocio_config: string("raytracer/ocio_config"),
            exposure: float("raytracer/exposure").unwrap_or(0.0),
            gamma: float("raytracer/gamma").unwrap_or(1.0),
            dither: float("raytracer/dither").unwrap_or(0.0),
        });
        let denoise = string("raytracer/denoise").map(|names| {
            let mut n = names.split_whitespace();
            DenoiseDesc {
                enabled: n.next() == Some("on"),
                ..DenoiseDesc::from_names(n.next(), n.next(), n.next())
            }
        });
        Stamp {
            samples,
            scene: string("raytracer/scene"),
            display,
            display_referred: int("raytracer/display_referred") == Some(1),
            denoise,
            denoised: int("raytracer/denoised") == Some(1),
            interrupted: string("raytracer/interrupted").and_then(|t| {
                let (a, b) = t.split_once("..")?;
                Some([a.trim().parse().ok()?, b.trim().parse().ok()?])
            }),
        }
    }
}

/// Where a film lies in its frame: the EXR's data window inside its display window.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// The whole frame's size.
    pub frame: (u32, u32),
    /// The film's top-left pixel in the frame.
    pub origin: (u32, u32),
}

/// One EXR read back: its frame, the region of it the file holds, its stamp and its
/// channels by name (row-major over the region).
#[derive(Clone, Debug)]
pub struct Part {
    pub frame: (u32, u32),
    pub region: PixelRegion,
    pub stamp: Stamp,
    pub channels: Vec<(String, Vec<f32>)>,
}

/// Reads the first layer of an EXR, every channel as f32, with its header.
pub fn read_part(path: &Path) -> Result<Part, ImageIoError> {
    use exr::prelude::*;
    let err = |message: String| ImageIoError::Exr {
        path: path.to_path_buf(),
        message,
    };
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| err(e.to_string()))?;
    let layer = &image.layer_data;
    let mut other: HashMap<Text, AttributeValue> = image.attributes.other.clone();
    other.extend(layer.attributes.other.clone());
    let stamp = Stamp::from_attributes(|name| other.get(&Text::from_slice_unchecked(name.as_bytes())).cloned());
    let display = image.attributes.display_window;
    let position = layer.attributes.layer_position;
    let (x0, y0) = (position.x() - display.position.x(), position.y() - display.position.y());
    let size = layer.size;
    let frame = (display.size.width() as u32, display.size.height() as u32);
    let inside = x0 >= 0
        && y0 >= 0
        && x0 as usize + size.width() <= frame.0 as usize
        && y0 as usize + size.height() <= frame.1 as usize;
    if !inside {
        return Err(err(format!(
            "the data window ({x0}, {y0}) + {}x{} reaches outside the {}x{} display window",
            size.width(),
            size.height(),
            frame.0,
            frame.1
        )));
    }
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let values = match &c.sample_data {
                FlatSamples::F16(v) => v.iter().map(|h| h.to_f32()).collect(),
                FlatSamples::F32(v) => v.clone(),
                FlatSamples::U32(v) => v.iter().map(|&u| u as f32).collect(),
            };
            (String::from_utf8_lossy(c.name.bytes()).into_owned(), values)
        })
        .collect();
    Ok(Part {
        frame,
        region: PixelRegion {
            x0: x0 as u32,
            y0: y0 as u32,
            x1: x0 as u32 + size.width() as u32,
            y1: y0 as u32 + size.height() as u32,
        },
        stamp,
        channels,
    })
}

impl Part {
    /// The view layer of Blender's multilayer names (`LAYER.Combined.R`), `None` for plain
    /// `R`, `G`, `B`.
    pub fn layer(&self) -> Option<&str> {
        self.channels
            .iter()
            .find_map(|(name, _)| name.strip_suffix(".Combined.R"))
    }

    /// The values of the channel named `name`.
    pub fn channel(&self, name: &str) -> Option<&[f32]> {
        self.channels.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice())
    }

    /// The film these channels are, as [`super::image_io::film_channels`] wrote it (a
    /// multilayer file's alpha of exactly 1 everywhere is taken for an opaque film). `None`
    /// when the colour channels are not all there.
    pub fn to_film(&self) -> Option<Film> {
        let (w, h) = (self.region.width(), self.region.height());
        let prefix = self.layer().map(|l| format!("{l}.")).unwrap_or_default();
        let named = |pass: &str, c: &str| match prefix.as_str() {
            "" => c.to_string(),
            p => format!("{p}{pass}.{c}"),
        };
        let vec3 = |pass: &str, names: [&str; 3]| -> Option<Vec<Vec3>> {
            let [x, y, z] = names.map(|c| self.channel(&named(pass, c)));
            let (x, y, z) = (x?, y?, z?);
            Some((0..x.len()).map(|i| Vec3::new(x[i], y[i], z[i])).collect())
        };
        let scalar = |pass: &str, c: &str| self.channel(&named(pass, c)).map(<[f32]>::to_vec);
        let mut film = Film::new(w, h);
        film.pixels = vec3("Combined", ["R", "G", "B"])?;
        if film.pixels.len() != w as usize * h as usize {
            return None;
        }
        film.display_referred = self.stamp.display_referred;
        film.alpha = scalar("Combined", "A").filter(|a| prefix.is_empty() || a.iter().any(|&v| v != 1.0));
        if !prefix.is_empty() {
            film.noisy = vec3("Noisy Image", ["R", "G", "B"]);
            film.samples = scalar("Debug Sample Count", "X").map(|v| v.iter().map(|&n| n as u32).collect());
            if let (Some(albedo), Some(guide), Some(guide_depth), Some(normal), Some(depth), Some(object)) = (
                vec3("Denoising Albedo", ["R", "G", "B"]),
                vec3("Denoising Normal", ["X", "Y", "Z"]),
                scalar("Denoising Depth", "Z"),
                vec3("Normal", ["X", "Y", "Z"]),
                scalar("Depth", "Z"),
                scalar("Object Index", "X"),
            ) {
                let pass = |i: usize| PixelPasses {
                    albedo: albedo[i],
                    guide_normal: guide[i],
                    guide_depth: guide_depth[i],
                    normal: normal[i],
                    // Written as 10¹⁰ where nothing was met, held as 0.
                    depth: if depth[i] >= 1e10 { 0.0 } else { depth[i] },
                    object: object[i],
                };
                film.passes = Some((0..albedo.len()).map(pass).collect());
            }
        }
        Some(film)
    }
}
