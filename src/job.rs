//! The one call from a scene to an image. A [`RenderJob`] joins what the scene file asks
//! for (its Blender settings) with what the caller overrides ([`RenderOptions`]: the CLI's
//! flags, a test's settings, the Blender engine's panel), builds the camera, the integrator
//! and the render settings once, and [`RenderJob::run`] returns the film with its
//! statistics. The CLI, the tests, the benchmarks and the Blender engine all go through it,
//! so a setting means the same everywhere; encoding the film is the caller's (see
//! [`RenderJob::display`]).

use crate::accel::AccelKind;
use crate::camera::Camera;
use crate::color::{Display, DisplaySettings, SelectViewError};
use crate::film::image_io::SampleCount;
use crate::film::part::{self, Stamp, Window};
use crate::film::{denoise, Film};
use crate::integrator::{Integrator, IntegratorKind};
use crate::render::{
    render_resumable, AdaptiveSampling, PixelRegion, Preview, RenderReport, RenderSettings, Resume, Stopped, Watch,
};
use crate::scene::desc::{CameraDesc, DenoiseDesc, DenoiseGuides, SceneDesc, SettingsDesc};
use crate::scene::{BuildOptions, Scene, SceneError};
use std::time::Duration;

/// What a render overrides of the scene's own settings; `None` (or `false`) keeps the
/// scene's.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub integrator: IntegratorKind,
    pub accel: AccelKind,
    /// The camera's name (default: the scene's first camera).
    pub camera: Option<String>,
    pub resolution: Option<(u32, u32)>,
    /// Samples per pixel (default: the path tracer takes the scene's, the others 1).
    pub spp: Option<u32>,
    /// Seed of the sample streams (default: the scene's Cycles seed, animated with the
    /// frame when the scene says so).
    pub seed: Option<u64>,
    /// Path tracer: stop adding samples after this long (default: the scene's limit).
    pub time_limit: Option<Duration>,
    /// Take only samples `[first, end)` of the `spp`-sample sequence (Cycles' sample
    /// subset): renders of disjoint subsets combine into the whole render.
    pub samples: Option<[u32; 2]>,
    /// Whitted and normals: the recursion depth of secondary rays.
    pub max_depth: u32,
    /// Whitted: the weight below which rays go on by Russian roulette.
    pub min_weight: Option<f32>,
    /// Path tracer: the Light Paths bounce limits.
    pub bounces: Bounces,
    /// Film > Transparent, whatever the scene says.
    pub transparent: bool,
    /// Full-resolution pixel bounds to render (default: the scene's render region).
    pub region: Option<PixelRegion>,
    /// Return only the region's pixels (default: the scene's "Crop to Render Region",
    /// which applies to the scene's own region only).
    pub crop: bool,
    /// Worker threads (default: rayon's pool, all cores). The image does not depend on it.
    pub threads: Option<usize>,
    /// View transform, look and display device by Blender's names, exposure in stops
    /// and dither intensity (defaults: the scene's, else AgX on sRGB).
    pub view: Option<String>,
    pub look: Option<String>,
    pub display: Option<String>,
    pub exposure: Option<f32>,
    pub dither: Option<f32>,
    /// Path tracer: sample adaptively (`Some(true)`), or not (default: the scene's Render >
    /// Sampling > Noise Threshold).
    pub adaptive: Option<bool>,
    /// Path tracer: make the passes besides the colour (the film's
    /// [`crate::film::PixelPasses`]), which the denoiser's guides are part of.
    pub passes: bool,
    /// Path tracer: denoise the image (`Some(true)`: it is an error when this build has no
    /// denoiser), or not (default: the scene's Render > Denoise).
    pub denoise: Option<bool>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            integrator: IntegratorKind::Path,
            accel: AccelKind::default(),
            camera: None,
            resolution: None,
            spp: None,
            samples: None,
            seed: None,
            time_limit: None,
            max_depth: 5,
            min_weight: None,
            bounces: Bounces::default(),
            transparent: false,
            region: None,
            crop: false,
            threads: None,
            view: None,
            look: None,
            display: None,
            exposure: None,
            dither: None,
            adaptive: None,
            passes: false,
            denoise: None,
        }
    }
}

/// Overrides of the scene's Light Paths limits.
#[derive(Clone, Copy, Debug, Default)]
pub struct Bounces {
    pub max: Option<u32>,
    pub diffuse: Option<u32>,
    pub glossy: Option<u32>,
    pub transmission: Option<u32>,
}

/// Why a job cannot be made. Every case is a fault of the scene or of the options.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("the scene has no camera")]
    NoCamera,
    #[error("no camera named `{wanted}` (the scene has: {})", available.join(", "))]
    UnknownCamera { wanted: String, available: Vec<String> },
    #[error("{0}")]
    Integrator(String),
    #[error("--region {},{},{},{} reaches outside the {width}x{height} frame", region.x0, region.y0, region.x1, region.y1)]
    RegionOutside {
        region: PixelRegion,
        width: u32,
        height: u32,
    },
    #[error("--samples {}..{} is not a range of samples of a {spp}-sample render (0 <= first < end <= spp)", range[0], range[1])]
    SampleRange { range: [u32; 2], spp: u32 },
    #[error("{file}: the scene's render region is empty at {width}x{height}")]
    EmptySceneRegion { file: String, width: u32, height: u32 },
    #[error("{file}: {error}")]
    View { file: String, error: SelectViewError },
    #[error(transparent)]
    Denoise(#[from] denoise::DenoiseError),
    #[error("cannot start {threads} worker threads: {error}")]
    Threads {
        threads: usize,
        error: rayon::ThreadPoolBuildError,
    },
}

/// A scene ready to render with its camera, integrator and settings.
pub struct RenderJob {
    pub scene: Scene,
    pub camera: Camera,
    pub integrator: Integrator,
    pub settings: RenderSettings,
    options: RenderOptions,
    /// The region to crop the film to once rendered.
    crop: Option<PixelRegion>,
    /// Denoise the film once rendered, with these settings.
    denoise: Option<DenoiseDesc>,
}

/// A finished render: the linear film (cropped if the job asked) and what it took. An
/// interrupted one ([`RenderReport::interrupted`]): the whole frame's film as it stood,
/// neither cropped nor denoised, with what [`RenderJob::resume`] needs to go on.
pub struct Rendered {
    pub film: Film,
    pub report: RenderReport,
    /// Where an interrupted render was stopped.
    pub stopped: Option<Stopped>,
}

impl RenderJob {
    /// Builds the scene of `desc` (its acceleration structure too) and the job.
    pub fn new(desc: &SceneDesc, options: RenderOptions) -> Result<RenderJob, JobError> {
        let scene = Scene::build(desc, BuildOptions { accel: options.accel })?;
        RenderJob::for_scene(scene, options)
    }

    /// The job for a scene already built.
    pub fn for_scene(mut scene: Scene, options: RenderOptions) -> Result<RenderJob, JobError> {
        override_bounces(&mut scene, &options.bounces);
        let camera = Camera::new(pick_camera(&scene.cameras, &options.camera)?, options.resolution);
        scene.set_shading_camera(camera.shading_space());
        let integrator = match Integrator::new(options.integrator, &scene, options.max_depth) {
            Ok(Integrator::Whitted(w)) if options.min_weight.is_some() => {
                Integrator::Whitted(w.with_min_weight(options.min_weight.unwrap_or_default()))
            }
            Ok(other) => other,
            Err(e) => return Err(JobError::Integrator(e)),
        };
        let denoise = denoising(&scene, &options)?;
        let mut settings = render_settings(&scene, &camera, &options)?;
        settings.passes = options.passes || denoise.is_some_and(|d| d.guides != DenoiseGuides::None);
        let crop = settings
            .region
            .filter(|_| options.crop || (options.region.is_none() && scene.settings.crop_to_region));
        Ok(RenderJob {
            scene,
            camera,
            integrator,
            settings,
            options,
            crop,
            denoise,
        })
    }

    /// What the scene asks for that this render will not do, one line each.
    pub fn warnings(&self) -> Vec<String> {
        let o = &self.options;
        let mut out = unrendered_settings(&self.scene, Some(o.integrator), o.spp.is_some());
        // Any time limit leaves adaptive sampling out; `unrendered_settings` said so already
        // when both came from the scene.
        let s = &self.scene.settings;
        let adaptive = o.integrator == IntegratorKind::Path && o.adaptive.unwrap_or(s.adaptive_sampling);
        let said = s.adaptive_sampling && s.time_limit > 0.0;
        if adaptive && self.settings.time_limit.is_some() && !said {
            out.push(ADAPTIVE_UNDER_TIME_LIMIT.into());
        }
        if adaptive && self.settings.subset.is_some() && self.settings.time_limit.is_none() {
            out.push(
                "adaptive sampling of a sample subset is not implemented: every pixel takes the subset's samples"
                    .into(),
            );
        }
        if o.denoise.unwrap_or(s.denoising.enabled) && o.integrator != IntegratorKind::Path {
            out.push("denoising applies to the path tracer (as in Cycles): this image is not denoised".into());
        }
        out
    }

    /// The view transform, exposure, gamma and dither that turn the film into a picture, by
    /// name: options first, then the scene's.
    pub fn display_settings(&self) -> DisplaySettings {
        let s = &self.scene.settings;
        let o = &self.options;
        DisplaySettings {
            view: o
                .view
                .clone()
                .or(s.view_transform.clone())
                .unwrap_or_else(|| "AgX".into()),
            look: o.look.clone().or(s.look.clone()),
            device: o.display.clone().or(s.display_device.clone()),
            ocio_config: s.ocio_config.clone(),
            // Cycles' film exposure is a linear multiplier that reaches EXR too; fold it into
            // the view exposure for 8-bit output.
            exposure: o.exposure.unwrap_or(s.exposure) + s.film_exposure.max(1e-30).log2(),
            gamma: if s.gamma > 0.0 { s.gamma } else { 1.0 },
            dither: o.dither.unwrap_or(s.dither),
        }
    }

    /// [`RenderJob::display_settings`] compiled. Compiling a view of Blender's OCIO config
    /// reads it from disk, so callers that encode ask for this before rendering, to fail
    /// early.
    pub fn display(&self) -> Result<Display, JobError> {
        self.display_settings().compile().map_err(|error| JobError::View {
            file: self.scene.source.display().to_string(),
            error,
        })
    }

    /// The fingerprint of this render for [`Stamp::scene`]: of the scene file's bytes and
    /// of every setting that shapes the pixels, but the region and the samples taken
    /// (what parts of one render differ in) and the thread count and time limit (which do
    /// not change a sample). Textures are named by the scene file, not hashed.
    pub fn fingerprint(&self, scene_file: &[u8]) -> String {
        let o = &self.options;
        let r = &self.settings;
        let settings = format!(
            "{:?}|{:?}|{}x{}|spp {} seed {} filter {} transparent {} adaptive {:?} passes {} depth {} weight {:?}|{:?}",
            o.integrator,
            o.camera,
            self.camera.width,
            self.camera.height,
            r.spp,
            r.seed,
            r.filter_width,
            r.transparent,
            o.adaptive,
            r.passes,
            o.max_depth,
            o.min_weight,
            self.scene.settings,
        );
        part::fingerprint(&[scene_file, settings.as_bytes()])
    }

    /// What an EXR of this render says about it: the fingerprint of `scene_file`'s bytes,
    /// the display, the denoising the scene asks for and whether it was done, and `taken`
    /// samples of the sequence.
    pub fn stamp(&self, scene_file: &[u8], taken: u32) -> Stamp {
        let path = self.options.integrator == IntegratorKind::Path;
        Stamp {
            samples: Some(SampleCount {
                taken,
                first: self.settings.sample_range().start,
                spp: self.settings.spp,
            }),
            scene: Some(self.fingerprint(scene_file)),
            display: Some(self.display_settings()),
            display_referred: self.integrator.display_referred(),
            denoise: path.then_some(self.scene.settings.denoising),
            denoised: self.denoise.is_some(),
            interrupted: None,
        }
    }

    /// Where the result lies in the frame when it holds a region of it: the region,
    /// unless the result is cropped to it (then it is a picture of its own).
    pub fn window(&self) -> Option<Window> {
        let region = self.settings.region.filter(|_| self.crop.is_none())?;
        Some(Window {
            frame: (self.camera.width, self.camera.height),
            origin: (region.x0, region.y0),
        })
    }

    /// The pixel samples the render takes in all (its progress counts up to this).
    pub fn total_samples(&self) -> u64 {
        let (w, h) = self
            .settings
            .traced_region(self.camera.width, self.camera.height)
            .map_or((self.camera.width, self.camera.height), |r| (r.width(), r.height()));
        w as u64 * h as u64 * self.settings.sample_range().len() as u64
    }

    /// Renders. `progress` is called from worker threads with the pixel samples done.
    pub fn run(&self, progress: &(dyn Fn(u64) + Sync)) -> Result<Rendered, JobError> {
        self.run_watched(progress, None)
    }

    /// [`RenderJob::run`], calling `preview` after each pass but the last with the image so
    /// far (cropped as the result will be, not denoised) and its samples per pixel.
    pub fn run_watched(&self, progress: &(dyn Fn(u64) + Sync), preview: Option<Preview>) -> Result<Rendered, JobError> {
        self.resume(progress, preview, None, None)
    }

    /// [`RenderJob::run_watched`] that `stop` can interrupt (then the result holds what the
    /// render had), going on from `from` when given: the film and state of an interrupted
    /// render of this job ([`Rendered`]), whose samples are not taken again.
    pub fn resume(
        &self,
        progress: &(dyn Fn(u64) + Sync),
        preview: Option<Preview>,
        stop: Option<&std::sync::atomic::AtomicBool>,
        from: Option<Resume>,
    ) -> Result<Rendered, JobError> {
        let cropped = |film: &Film, samples: u32| match (preview, self.crop) {
            (Some(show), Some(r)) => show(&film.crop(r.x0, r.y0, r.width(), r.height()), samples),
            (Some(show), None) => show(film, samples),
            (None, _) => {}
        };
        let watch = Watch {
            progress,
            preview: preview.map(|_| &cropped as Preview),
            stop,
        };
        let go = || render_resumable(&self.scene, &self.camera, &self.integrator, &self.settings, watch, from);
        let (mut film, mut report, stopped) = match self.options.threads {
            None => go(),
            Some(threads) => rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|error| JobError::Threads { threads, error })?
                .install(go),
        };
        if report.interrupted {
            return Ok(Rendered { film, report, stopped });
        }
        if let Some(settings) = &self.denoise {
            let start = std::time::Instant::now();
            if self.options.passes {
                film.noisy = Some(film.pixels.clone());
            }
            denoise::denoise(&mut film, settings)?;
            report.denoise_time = Some(start.elapsed());
        }
        let film = match self.crop {
            Some(r) => film.crop(r.x0, r.y0, r.width(), r.height()),
            None => film,
        };
        Ok(Rendered { film, report, stopped })
    }
}

/// Whether and how the render is denoised: the option, else the scene's Render > Denoise,
/// for the path tracer only (as in Cycles). A denoiser this build lacks is an error when the
/// option asks for it; when only the scene does, the image is rendered without (and
/// [`RenderJob::warnings`] says so).
fn denoising(scene: &Scene, options: &RenderOptions) -> Result<Option<DenoiseDesc>, JobError> {
    let settings = scene.settings.denoising;
    if options.denoise == Some(true) && !denoise::AVAILABLE {
        return Err(denoise::DenoiseError::NotBuilt.into());
    }
    let wanted = options.denoise.unwrap_or(settings.enabled);
    let path = options.integrator == IntegratorKind::Path;
    Ok((wanted && path && denoise::AVAILABLE).then_some(settings))
}

/// The bounce flags replace the scene's Light Paths settings.
fn override_bounces(scene: &mut Scene, bounces: &Bounces) {
    let s = &mut scene.settings;
    for (flag, field) in [
        (bounces.max, &mut s.max_bounces),
        (bounces.diffuse, &mut s.diffuse_bounces),
        (bounces.glossy, &mut s.glossy_bounces),
        (bounces.transmission, &mut s.transmission_bounces),
    ] {
        if let Some(v) = flag {
            *field = v;
        }
    }
}

/// Samples, seed, time limit, pixel filter, transparency and region: options first, then
/// the scene's Blender settings.
fn render_settings(scene: &Scene, camera: &Camera, options: &RenderOptions) -> Result<RenderSettings, JobError> {
    let s = &scene.settings;
    let path = options.integrator == IntegratorKind::Path;
    let spp = samples_per_pixel(s, options);
    let seed = options.seed.unwrap_or_else(|| {
        let seed = s.seed.unwrap_or(0);
        // Cycles' animated seed: a different noise pattern on every frame.
        if s.animated_seed {
            seed ^ (s.frame_current as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
        } else {
            seed
        }
    });
    let time_limit = options
        .time_limit
        .or((path && s.time_limit > 0.0).then(|| Duration::from_secs_f64(s.time_limit as f64)));
    Ok(RenderSettings {
        spp,
        seed,
        filter_width: if path { s.filter_width } else { 0.0 },
        time_limit,
        transparent: options.transparent || s.film_transparent,
        region: region(scene, camera, options.region)?,
        passes: false,
        // Not with a time limit, whose passes double their samples, nor with a sample
        // subset ([`RenderJob::warnings`]).
        adaptive: (path
            && options.adaptive.unwrap_or(s.adaptive_sampling)
            && time_limit.is_none()
            && options.samples.is_none())
        .then(|| AdaptiveSampling::new(s.adaptive_threshold, s.adaptive_min_samples, spp, s.film_exposure)),
        subset: match options.samples {
            Some([first, end]) if first >= end || end > spp => {
                return Err(JobError::SampleRange {
                    range: [first, end],
                    spp,
                })
            }
            subset => subset,
        },
    })
}

/// The samples per pixel: the option's, else the scene's. Cycles' samples are path-tracer
/// samples; a file that names its integrator (the add-on's engine settings) gives that
/// integrator's samples.
fn samples_per_pixel(s: &SettingsDesc, options: &RenderOptions) -> u32 {
    let own = options.integrator == IntegratorKind::Path || s.integrator.is_some();
    options.spp.or(if own { s.samples } else { None }).unwrap_or(1).max(1)
}

/// The frame size and samples per pixel a render of `desc` with `options` has, without
/// building the scene: what a plan of its parts needs.
pub fn frame_and_samples(desc: &SceneDesc, options: &RenderOptions) -> Result<(u32, u32, u32), JobError> {
    let camera = pick_camera(&desc.cameras, &options.camera)?;
    let (width, height) = options.resolution.unwrap_or(camera.resolution);
    Ok((width, height, samples_per_pixel(&desc.settings, options)))
}

/// The camera named `wanted`, else the first.
fn pick_camera<'a>(cameras: &'a [CameraDesc], wanted: &Option<String>) -> Result<&'a CameraDesc, JobError> {
    let found = match wanted {
        Some(name) => cameras.iter().find(|c| &c.name == name),
        None => cameras.first(),
    };
    found.ok_or_else(|| match wanted {
        Some(wanted) if !cameras.is_empty() => JobError::UnknownCamera {
            wanted: wanted.clone(),
            available: cameras.iter().map(|c| c.name.clone()).collect(),
        },
        _ => JobError::NoCamera,
    })
}

/// The pixels to render: the option's region, else the scene's render region.
fn region(scene: &Scene, camera: &Camera, asked: Option<PixelRegion>) -> Result<Option<PixelRegion>, JobError> {
    let (width, height) = (camera.width, camera.height);
    match (asked, scene.settings.render_region) {
        (Some(r), _) if r.x1 > width || r.y1 > height => Err(JobError::RegionOutside {
            region: r,
            width,
            height,
        }),
        (Some(r), _) => Ok(Some(r)),
        (None, Some(border)) => PixelRegion::from_border(border, width, height)
            .map(Some)
            .ok_or_else(|| JobError::EmptySceneRegion {
                file: scene.source.display().to_string(),
                width,
                height,
            }),
        (None, None) => Ok(None),
    }
}

const ADAPTIVE_UNDER_TIME_LIMIT: &str =
    "adaptive sampling under a time limit is not implemented: every pixel takes the same samples";

/// What the scene asks for that a render will not do, one line each. `integrator` is the
/// render's (None: any, as `info` reports), `spp_given` whether the caller overrides the
/// scene's samples.
pub fn unrendered_settings(scene: &Scene, integrator: Option<IntegratorKind>, spp_given: bool) -> Vec<String> {
    let s = &scene.settings;
    let path = integrator.is_none_or(|k| k == IntegratorKind::Path);
    let mut out = Vec::new();
    if path && s.adaptive_sampling && s.time_limit > 0.0 {
        out.push(ADAPTIVE_UNDER_TIME_LIMIT.into());
    }
    if path && s.denoising.enabled && !denoise::AVAILABLE {
        out.push(format!(
            "the scene asks for denoising, and {}",
            denoise::DenoiseError::NotBuilt
        ));
    }
    if path && !(s.caustics_reflective && s.caustics_refractive) {
        out.push("Light Paths > Caustics off is not implemented: caustic paths are rendered".into());
    }
    if s.film_transparent_glass {
        out.push("Film > Transparent Glass is not implemented: glass shows what is behind it".into());
    }
    match s.pixel_filter_type.as_deref() {
        Some(f) if path && f != "BLACKMAN_HARRIS" => out.push(format!(
            "pixel filter {f} is not implemented: Blackman-Harris of width {} is used",
            s.filter_width
        )),
        _ => {}
    }
    let cycles_samples = s.integrator.is_none() && s.samples.is_some_and(|n| n > 1);
    if integrator.is_some() && !path && !spp_given && cycles_samples {
        out.push(format!(
            "the scene's {} samples are path-tracer samples; this integrator takes 1 (--spp N for more)",
            s.samples.unwrap_or(1)
        ));
    }
    out
}
