//! Blender's colour management read from its own OpenColorIO configuration at run time, as
//! OCIO applications do: the `config.ocio` that Blender ships (or the one `$OCIO` names) is
//! parsed, and a display, view and look compile into a [`Processor`], a flat list of
//! operations ([`ops::Op`]) run per pixel.
//!
//! This is the subset of OCIO v2 that Blender's config uses for its SDR displays:
//! colour spaces (scene- and display-referred, with aliases and roles), view transforms,
//! looks with a process space, and the transforms `Group`, `ColorSpace`, `File` (`.spi1d`,
//! `.spimtx`, `.cube`), `Allocation`, `Matrix`, `Exponent`, `ExponentWithLinear`, `CDL`,
//! `GradingPrimary` (log) and `GradingTone`. Anything else (the ACES `BuiltinTransform`s)
//! is a clear error naming the transform and the config line. Nothing of Blender's is
//! copied into this repository: the LUT files are read where Blender installed them.
//!
//! How a view is assembled (Blender's `OCIO_createDisplayProcessor`): scene linear → the
//! look's process space → the look → the scene reference → the view transform → the display
//! colour space. Exposure (before) and display gamma (after) stay in [`super::Display`].

mod config;
pub mod grading;
pub mod lut;
pub mod ops;
pub mod yaml;

pub use config::Config;

use glam::Vec3;
use std::path::PathBuf;

/// A problem with a config or a file it names: `path:line: message` (line 0: the whole file).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {message}", path.display(), if *line > 0 { format!(":{line}") } else { String::new() })]
pub struct OcioError {
    pub path: PathBuf,
    pub line: usize,
    pub message: String,
}

/// One display/view/look of a config, compiled.
#[derive(Debug, Clone)]
pub struct Processor {
    ops: Vec<ops::Op>,
    /// `display / view / look` as asked for, for messages.
    pub name: String,
}

impl Processor {
    /// Scene-linear Rec.709 (Blender's scene linear) to display-encoded RGB, unclipped.
    #[inline]
    pub fn apply(&self, rgb: Vec3) -> Vec3 {
        self.ops.iter().fold(rgb, |x, op| op.apply(x))
    }

    /// How many operations the pixel loop runs (after affine maps are folded).
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }
}

/// Where the config is: `$OCIO`, else `fallback` (the path the exporter wrote, Blender's own).
pub fn config_path(fallback: Option<&str>) -> Option<PathBuf> {
    std::env::var_os("OCIO")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| fallback.map(PathBuf::from))
}
