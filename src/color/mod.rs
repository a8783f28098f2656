//! Film colour pipeline: Blender's view transforms for the sRGB display and 8-bit encoding.
//!
//! * [`srgb`]: the piecewise sRGB OETF/EOTF and 8-bit helpers (also used for textures).
//! * [`agx`]: Blender's AgX view, generated from the published AgX formula (no Blender data);
//!   the formula (`agx_formula.rs`) is also compiled into `build.rs`, which bakes the table.
//! * [`ocio`]: every other view, look and display, compiled from Blender's own OCIO config
//!   read at run time.
//! * `select`: [`select_view`], from Blender's display, view and look names to a view.
//! * [`view`]: [`ViewTransform`] and [`Display`] (exposure, view, gamma, quantisation), with a
//!   parallel bulk encoder.
//!
//! ```
//! use raytracer::color::{Display, ViewTransform};
//! let d = Display::new("AgX".parse::<ViewTransform>().unwrap());
//! assert_eq!(d.encode(glam::Vec3::new(1.0, 0.0, 0.0)), [219, 57, 33]); // Blender 5.0.1
//! ```

pub mod agx;
pub mod ocio;
// Also `#[path]`-included by build.rs, so it may use only std and glam.
mod agx_formula;
mod select;
pub mod srgb;
pub mod view;

pub use select::{select_view, DisplaySettings, SelectViewError};
pub use srgb::{
    linear_to_srgb, linear_to_srgb8, quantize_u8, srgb8_to_linear, srgb_to_linear, srgb_to_linear_interpolated,
    srgb_to_linear_interpolated3,
};
pub use view::{Display, Encoder, ParseViewError, ViewTransform};
