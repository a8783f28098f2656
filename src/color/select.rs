//! From the names a scene or the command line gives (display, view, look) to a
//! [`ViewTransform`]: AgX, Standard and Raw on the sRGB display without a look are built in;
//! everything else is compiled from Blender's OCIO config ([`super::ocio`]).

use super::ocio::{self, Config, OcioError};
use super::view::{ParseViewError, ViewTransform};
use std::sync::Arc;

/// Why a view could not be had.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SelectViewError {
    #[error(transparent)]
    Parse(#[from] ParseViewError),
    #[error(
        "{what} needs Blender's colour configuration: set OCIO to the config.ocio of a Blender \
         installation (datafiles/colormanagement/config.ocio), or export the scene with the \
         add-on, which writes its path as `ocio_config`"
    )]
    NoConfig { what: String },
    #[error("{what}: {source}")]
    Config { what: String, source: OcioError },
}

/// Blender's names for what the scene asks: `display` (None: sRGB), `view`, `look` (None
/// or "None": no look). `config_hint` is the `ocio_config` the exporter wrote; `$OCIO` wins
/// over it, as in every OCIO application.
pub fn select_view(
    display: Option<&str>,
    view: &str,
    look: Option<&str>,
    config_hint: Option<&str>,
) -> Result<ViewTransform, SelectViewError> {
    let display = display.unwrap_or("sRGB");
    let look = look.filter(|l| !l.trim().is_empty() && !l.eq_ignore_ascii_case("none"));
    let srgb = display.eq_ignore_ascii_case("srgb");
    if srgb && look.is_none() {
        if let Ok(builtin) = view.parse::<ViewTransform>() {
            return Ok(builtin);
        }
    }
    let what = match look {
        Some(l) => format!("view transform {view:?} with look {l:?} on display {display:?}"),
        None => format!("view transform {view:?} on display {display:?}"),
    };
    // Our own "gamma" view is not Blender's: no config has it.
    if view.trim().to_ascii_lowercase().starts_with("gamma") {
        return Err(ParseViewError(format!("{view} (only on the sRGB display, without a look)")).into());
    }
    let path = ocio::config_path(config_hint).ok_or_else(|| SelectViewError::NoConfig { what: what.clone() })?;
    let config = Config::load(&path).map_err(|source| SelectViewError::Config {
        what: what.clone(),
        source,
    })?;
    let processor = config
        .processor(display, view, look)
        .map_err(|source| SelectViewError::Config { what, source })?;
    Ok(ViewTransform::Config(Arc::new(processor)))
}

/// Everything that turns a linear film into a picture, by Blender's names: what a render
/// records in its EXR so that parts rendered apart are encoded once merged, as the whole
/// render would have been.
#[derive(Clone, Debug, PartialEq)]
pub struct DisplaySettings {
    pub view: String,
    /// `None`: no look.
    pub look: Option<String>,
    /// `None`: sRGB.
    pub device: Option<String>,
    /// The exporter's `ocio_config` (`$OCIO` wins over it).
    pub ocio_config: Option<String>,
    /// Stops, before the view transform.
    pub exposure: f32,
    pub gamma: f32,
    pub dither: f32,
}

impl DisplaySettings {
    /// The display these name; compiling a view of Blender's config reads it from disk.
    pub fn compile(&self) -> Result<super::Display, SelectViewError> {
        let view = select_view(
            self.device.as_deref(),
            &self.view,
            self.look.as_deref(),
            self.ocio_config.as_deref(),
        )?;
        Ok(super::Display::new(view)
            .with_exposure(self.exposure)
            .with_gamma(self.gamma)
            .with_dither(self.dither))
    }
}
