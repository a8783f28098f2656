//! The file an interrupted render leaves to go on from: the whole frame as a multilayer
//! EXR (Blender's names, so it opens as a picture too), each pixel's sample count in Debug
//! Sample Count, under adaptive sampling its state in two channels of ours, and the stamp
//! marked interrupted.

use super::image_io::{self, ImageIoError};
use super::part::{read_part, Stamp};
use super::Film;
use crate::math::Vec3;
use crate::render::{AdaptiveState, Resume, Stopped};
use std::path::Path;

/// The layer the file's channels are under.
const LAYER: &str = "ViewLayer";
/// Adaptive sampling's state: 1 where a pixel still takes samples, and twice its class-A
/// samples' sum (as rendered, not a mean).
const ACTIVE: &str = "Resume Active.X";
const CLASS_A: [&str; 3] = ["Resume Class A.R", "Resume Class A.G", "Resume Class A.B"];
/// 1 where a pixel's tile had not taken the pass the render was stopped in.
const PENDING: &str = "Resume Pending.X";

/// Writes an interrupted render's film (means, with `samples`) and where it was stopped.
pub fn write_unfinished(path: &Path, film: &Film, stopped: &Stopped, stamp: &Stamp) -> Result<(), ImageIoError> {
    let mut channels = image_io::film_channels(film, Some(LAYER));
    let named = |n: &str| format!("{LAYER}.{n}");
    let flags = |v: &[bool]| v.iter().map(|&a| a as u8 as f32).collect();
    channels.push((named(PENDING), flags(&stopped.pending)));
    if let Some(s) = &stopped.adaptive {
        channels.push((named(ACTIVE), flags(&s.active)));
        for (c, name) in CLASS_A.iter().enumerate() {
            channels.push((named(name), s.class_a.iter().map(|v| v[c]).collect()));
        }
    }
    let stamp = Stamp {
        interrupted: Some(stopped.pass),
        denoised: false,
        ..stamp.clone()
    };
    // The film is the whole frame: no window.
    image_io::write_channels_exr(path, (film.width, film.height), channels, None, Some(&stamp))
}

/// Why a file is not an interrupted render to go on from.
#[derive(Debug, thiserror::Error)]
pub enum UnfinishedError {
    #[error(transparent)]
    Io(#[from] ImageIoError),
    #[error("{path}: not an interrupted render (its header has no raytracer/interrupted): only the file an interrupted `raytracer render` wrote can be resumed")]
    NotInterrupted { path: String },
    #[error("{path}: {what}")]
    Incomplete { path: String, what: &'static str },
}

/// Reads what [`write_unfinished`] wrote: the stamp, and the render to resume.
pub fn read_unfinished(path: &Path) -> Result<(Stamp, Resume), UnfinishedError> {
    let part = read_part(path)?;
    let name = path.display().to_string();
    let Some(pass) = part.stamp.interrupted else {
        return Err(UnfinishedError::NotInterrupted { path: name });
    };
    let incomplete = |what| UnfinishedError::Incomplete {
        path: name.clone(),
        what,
    };
    if part.region.x0 != 0 || part.region.y0 != 0 || (part.region.x1, part.region.y1) != part.frame {
        return Err(incomplete(
            "the file holds part of the frame, an interrupted render's holds all of it",
        ));
    }
    let mut film = part
        .to_film()
        .ok_or_else(|| incomplete("the colour channels are missing"))?;
    let channel = |n: &str| part.channel(&format!("{LAYER}.{n}"));
    // Its alpha as written, even an opaque 1 (a transparent render's coverage so far).
    film.alpha = channel("Combined.A").map(<[f32]>::to_vec);
    if film.samples.is_none() {
        return Err(incomplete("Debug Sample Count (each pixel's samples) is missing"));
    }
    let adaptive = match (channel(ACTIVE), CLASS_A.map(channel)) {
        (Some(active), [Some(r), Some(g), Some(b)]) => Some(AdaptiveState {
            active: active.iter().map(|&a| a > 0.5).collect(),
            class_a: (0..active.len()).map(|i| Vec3::new(r[i], g[i], b[i])).collect(),
        }),
        _ => None,
    };
    let pending = channel(PENDING)
        .ok_or_else(|| incomplete("the pixels still to take their samples (Resume Pending) are missing"))?;
    let stopped = Stopped {
        pass,
        pending: pending.iter().map(|&p| p > 0.5).collect(),
        adaptive,
    };
    Ok((part.stamp.clone(), Resume { film, stopped }))
}
