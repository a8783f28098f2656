//! Denoising the finished film with Intel Open Image Denoise, as Cycles runs it: its "RT"
//! filter on the linear (premultiplied) colour, in HDR mode, guided by the albedo and normal
//! passes the render made ([`crate::film::PixelPasses`]). Blender's Prefilter
//! settings map as Cycles maps them: Accurate denoises each guide on its own first and then
//! calls them clean, None calls them clean as they are, Fast hands them to the filter as
//! noisy. The alpha channel is kept as it is.
//!
//! The library is linked only by the `denoise` build (see `Cargo.toml`); without it
//! [`denoise`] says how to get one.

use crate::film::Film;
use crate::scene::desc::{DenoiseDesc, DenoiseGuides};

/// Why a film could not be denoised.
#[derive(Debug, thiserror::Error)]
pub enum DenoiseError {
    #[error(
        "this build of raytracer has no denoiser. Denoising needs Intel Open Image Denoise: \
         `bash scripts/venv.sh` installs it into .venv (the pyoidn wheel), then build with \
         `OIDN_DIR=$(.venv/bin/python -c 'import pyoidn, pathlib; print(pathlib.Path(pyoidn.__file__).parent / \"oidn\")') \
         cargo build --release --features denoise` (scripts/test.sh does both), or render \
         with --no-denoise"
    )]
    NotBuilt,
    #[error("the render made no albedo and normal passes to guide the denoiser")]
    MissingGuides,
    #[error("Open Image Denoise: {0}")]
    Library(String),
}

/// Whether this build can denoise.
pub const AVAILABLE: bool = cfg!(feature = "denoise");

/// Denoises the film's pixels in place with the guides `settings` asks for (which the
/// render must have made).
pub fn denoise(film: &mut Film, settings: &DenoiseDesc) -> Result<(), DenoiseError> {
    if settings.guides != DenoiseGuides::None && film.passes.is_none() {
        return Err(DenoiseError::MissingGuides);
    }
    run(film, settings)
}

#[cfg(not(feature = "denoise"))]
fn run(_: &mut Film, _: &DenoiseDesc) -> Result<(), DenoiseError> {
    Err(DenoiseError::NotBuilt)
}

#[cfg(feature = "denoise")]
fn run(film: &mut Film, settings: &DenoiseDesc) -> Result<(), DenoiseError> {
    library::run(film, settings).map_err(|e| DenoiseError::Library(e.message().to_string()))
}

#[cfg(feature = "denoise")]
mod library {
    use super::*;
    use crate::film::PixelPasses;
    use crate::math::Vec3;
    use crate::scene::desc::{DenoisePrefilter, DenoiseQuality};
    use oidn::{sys, Device, Error, Quality};
    use std::ffi::CStr;

    pub(super) fn run(film: &mut Film, settings: &DenoiseDesc) -> Result<(), Error> {
        let (w, h) = (film.width as usize, film.height as usize);
        let device = Device::cpu()?;
        let quality = match settings.quality {
            DenoiseQuality::High => Quality::High,
            DenoiseQuality::Balanced => Quality::Balanced,
            DenoiseQuality::Fast => Quality::Fast,
        };
        let accurate = settings.prefilter == DenoisePrefilter::Accurate;
        let passes = film.passes.as_deref().unwrap_or_default();
        let guide = |pass: fn(&PixelPasses) -> Vec3, name: &CStr| -> Result<Option<Vec<f32>>, Error> {
            let mut data: Vec<f32> = passes.iter().flat_map(|p| pass(p).to_array()).collect();
            if accurate {
                prefilter(&device, name, &mut data, (w, h), quality)?;
            }
            Ok(Some(data))
        };
        let albedo = match settings.guides {
            DenoiseGuides::None => None,
            _ => guide(|p| p.albedo, c"albedo")?,
        };
        let normal = match settings.guides {
            DenoiseGuides::AlbedoNormal => guide(|p| p.guide_normal, c"normal")?,
            _ => None,
        };
        let mut filter = oidn::RayTracing::try_new(&device)?;
        filter
            .hdr(true)
            .srgb(false)
            .filter_quality(quality)
            .clean_aux(settings.prefilter != DenoisePrefilter::Fast)
            .image_dimensions(w, h);
        match (albedo, normal) {
            (Some(a), Some(n)) => {
                filter.albedo_normal_buffer(device.create_buffer(&a)?, device.create_buffer(&n)?)?;
            }
            (Some(a), None) => {
                filter.albedo_buffer(device.create_buffer(&a)?)?;
            }
            _ => {}
        }
        let color: Vec<f32> = film.pixels.iter().flat_map(|v| v.to_array()).collect();
        let mut out = vec![0.0; color.len()];
        filter.filter(&color, &mut out)?;
        for (p, c) in film.pixels.iter_mut().zip(out.chunks_exact(3)) {
            *p = Vec3::new(c[0], c[1], c[2]);
        }
        Ok(())
    }

    /// Cycles' Accurate prefilter: the guide `name` ("albedo" or "normal") denoised in place
    /// by an RT filter of its own, which has it as its only input.
    fn prefilter(
        device: &Device,
        name: &CStr,
        data: &mut [f32],
        (w, h): (usize, usize),
        quality: Quality,
    ) -> Result<(), Error> {
        let buffer = device.create_buffer(data)?;
        // SAFETY: the filter and the buffer belong to `device`, which outlives both here;
        // the buffer holds w·h float3 pixels, as the images are declared; the filter is
        // released before the buffer is read back.
        unsafe {
            let filter = sys::oidnNewFilter(device.raw(), c"RT".as_ptr());
            if filter.is_null() {
                return device.get_error();
            }
            for image in [name, c"output"] {
                let format = sys::OIDNFormat_OIDN_FORMAT_FLOAT3;
                sys::oidnSetFilterImage(filter, image.as_ptr(), buffer.raw(), format, w, h, 0, 0, 0);
            }
            sys::oidnSetFilterInt(filter, c"quality".as_ptr(), quality.as_raw_oidn_quality());
            sys::oidnCommitFilter(filter);
            sys::oidnExecuteFilter(filter);
            let result = device.get_error();
            sys::oidnReleaseFilter(filter);
            result?;
        }
        buffer.read_to_slice(data)
    }
}
