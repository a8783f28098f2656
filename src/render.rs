//! Runs an integrator over the image: bands of tiles in parallel (rayon), each pixel's
//! samples from their own deterministic stream, so the result is the same for any number
//! of threads. Up to `SAMPLES_PER_BATCH` samples of every pixel of a tile are traced
//! together (a batch): the camera rays are made and intersected at once, and the
//! integrators advance the whole batch, which lets the scene answer coherent rays together.

use crate::accel::{CoherentScratch, Hit};
use crate::camera::Camera;
use crate::film::{Film, PixelPasses};
use crate::integrator::{BatchBuffers, CameraRays, Integrator, RayStats, SampleSequence, Transparency};
use crate::math::{Aabb, Ray, Vec2, Vec3};
use crate::sampling::sampler::{jitter, shutter_time, JitterKeys, PathRandom, PixelStratum, Rng, Sobol};
use crate::sampling::BlackmanHarrisWarp;
use crate::scene::Scene;
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

mod adaptive;
mod resume;

pub use adaptive::AdaptiveSampling;
pub use resume::{AdaptiveState, Resume, Stopped};

/// Tile side in pixels; a band is this many rows.
const TILE: u32 = 16;

/// Mixed into the pixel keys of the passes' streams, so that they differ from the render's.
const PASS_STREAMS: u64 = 0x6775_6964_6573_0001;

/// Most samples of a tile traced as one batch.
const SAMPLES_PER_BATCH: u32 = 4;

/// Settings of one render that do not come from the scene file.
#[derive(Clone, Copy, Debug)]
pub struct RenderSettings {
    pub spp: u32,
    pub seed: u64,
    /// Blackman–Harris pixel filter of this width in pixels (support ±width, Cycles'
    /// convention); 0 keeps the stratified box over the pixel.
    pub filter_width: f32,
    /// Progressive rendering: passes of doubling sample counts until the next pass would
    /// end after this limit (at least one sample, at most `spp`).
    pub time_limit: Option<Duration>,
    /// Blender's Film > Transparent: what camera rays that meet nothing would add from the
    /// world is left out, and the film gets an alpha channel (the share of samples that
    /// met something). A scene with holdouts has one anyway.
    pub transparent: bool,
    /// Render only these pixels (Blender's render region); the rest of the film stays 0.
    /// The pixels are exactly those of a render of the whole frame.
    pub region: Option<PixelRegion>,
    /// Make the passes besides the colour too (the film's [`PixelPasses`]), when the
    /// integrator has them ([`Integrator::has_passes`]).
    pub passes: bool,
    /// Stop sampling pixels that have converged (the path tracer, without a time limit).
    pub adaptive: Option<AdaptiveSampling>,
    /// Cycles' sample subset `[first, end)`: only these samples of the `spp`-sample
    /// sequence are taken (the film is their mean), so that renders of disjoint subsets
    /// combine into the `spp`-sample render. Not with adaptive sampling.
    pub subset: Option<[u32; 2]>,
}

impl RenderSettings {
    /// The pixels a render of a `width × height` frame traces: the region, and with
    /// adaptive sampling a margin around it as wide as the render has convergence checks,
    /// so that the region's pixels converge as they do in the whole frame (each check
    /// reaches one pixel further, [`AdaptiveSampling::checks`]). `None`: the whole frame.
    pub fn traced_region(&self, width: u32, height: u32) -> Option<PixelRegion> {
        let r = self.region?;
        let Some(adaptive) = &self.adaptive else {
            return Some(r);
        };
        let m = adaptive.checks(self.spp.max(1));
        Some(PixelRegion {
            x0: r.x0.saturating_sub(m),
            y0: r.y0.saturating_sub(m),
            x1: r.x1.saturating_add(m).min(width),
            y1: r.y1.saturating_add(m).min(height),
        })
    }

    /// The samples of the sequence this render takes.
    pub fn sample_range(&self) -> Range<u32> {
        let spp = self.spp.max(1);
        match self.subset {
            Some([first, end]) => first.min(spp)..end.clamp(first.min(spp), spp),
            None => 0..spp,
        }
    }
}

/// Pixel bounds `[x0, x1) × [y0, y1)` of the film, rows from the top.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelRegion {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

impl PixelRegion {
    /// Blender's border (`min_x, min_y, max_x, max_y` fractions, y from the bottom) on a
    /// `width × height` frame, truncated to pixels as Blender does; `None` if it is empty.
    pub fn from_border(border: [f32; 4], width: u32, height: u32) -> Option<PixelRegion> {
        let px = |f: f32, n: u32| ((f.clamp(0.0, 1.0) * n as f32) as u32).min(n);
        let (x0, x1) = (px(border[0], width), px(border[2], width));
        let (yb0, yb1) = (px(border[1], height), px(border[3], height));
        let r = PixelRegion {
            x0,
            x1,
            y0: height - yb1,
            y1: height - yb0,
        };
        (r.x1 > r.x0 && r.y1 > r.y0).then_some(r)
    }

    pub fn width(&self) -> u32 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> u32 {
        self.y1 - self.y0
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            spp: 1,
            seed: 0,
            filter_width: 0.0,
            time_limit: None,
            transparent: false,
            region: None,
            passes: false,
            adaptive: None,
            subset: None,
        }
    }
}

/// What a render produced besides the image.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderReport {
    pub stats: RayStats,
    pub render_time: Duration,
    /// Samples per pixel actually taken (less than asked when a time limit stopped it).
    pub samples: u32,
    /// How long denoising took, when the film was denoised.
    pub denoise_time: Option<Duration>,
    /// The render was stopped ([`Watch::stop`]) before it took all its samples: the film
    /// holds each pixel's count in `samples`.
    pub interrupted: bool,
}

/// Shown the image so far (the mean of the samples taken) and its samples per pixel.
pub type Preview<'a> = &'a (dyn Fn(&Film, u32) + Sync);

/// What a caller watches of a render while it runs.
#[derive(Clone, Copy)]
pub struct Watch<'a> {
    /// Called from worker threads with the pixel samples finished so far, over all passes.
    pub progress: &'a (dyn Fn(u64) + Sync),
    /// Called after each pass but the last with the image so far (the mean of the samples
    /// taken, not denoised) and the samples per pixel taken. A render watched this way
    /// takes its samples in passes of doubling size, as under a time limit, so that the
    /// image refines from the first sample on.
    pub preview: Option<Preview<'a>>,
    /// Set (from a signal handler, another thread) to stop the render: the tiles in flight
    /// finish, the others keep the samples they had, and the render returns what it has,
    /// each pixel's sample count in the film's `samples`, to [`Resume`] from.
    pub stop: Option<&'a AtomicBool>,
}

/// Renders the whole image. `progress` is called from worker threads with the number of
/// pixel samples finished so far, over all passes.
pub fn render(
    scene: &Scene,
    camera: &Camera,
    integrator: &Integrator,
    settings: &RenderSettings,
    progress: &(dyn Fn(u64) + Sync),
) -> (Film, RenderReport) {
    let watch = Watch {
        progress,
        preview: None,
        stop: None,
    };
    render_watched(scene, camera, integrator, settings, watch)
}

/// [`render`], showing the image to `watch` as it refines.
pub fn render_watched(
    scene: &Scene,
    camera: &Camera,
    integrator: &Integrator,
    settings: &RenderSettings,
    watch: Watch,
) -> (Film, RenderReport) {
    let (film, report, _) = render_resumable(scene, camera, integrator, settings, watch, None);
    (film, report)
}

/// [`render_watched`], going on from where an interrupted render of the same scene and
/// settings stopped (`from`), and returning with an interrupted render's film where it
/// stopped, for a later [`Resume`]. The samples each pixel takes are those of the
/// uninterrupted render, so the result equals it up to the rounding of the means `from`
/// held (and bit for bit where a pixel had none).
pub fn render_resumable(
    scene: &Scene,
    camera: &Camera,
    integrator: &Integrator,
    settings: &RenderSettings,
    watch: Watch,
    from: Option<Resume>,
) -> (Film, RenderReport, Option<Stopped>) {
    let start = Instant::now();
    let (w, h) = (camera.width, camera.height);
    let (mut film, from) = match from {
        Some(r) => {
            let (film, stopped) = r.into_sums();
            (film, Some(stopped))
        }
        None => (Film::new(w, h), None),
    };
    film.display_referred = integrator.display_referred();
    match settings.transparent || scene.has_holdout() {
        true if film.alpha.is_none() => film.alpha = Some(vec![0.0; film.pixels.len()]),
        true => {}
        // A resumed film read back from a file has the alpha the file had.
        false => film.alpha = None,
    }
    if settings.passes && integrator.has_passes() && film.passes.is_none() {
        film.passes = Some(vec![PixelPasses::default(); film.pixels.len()]);
    }
    let mut stats = RayStats::default();
    let adaptive = settings
        .adaptive
        .filter(|_| settings.time_limit.is_none() && settings.subset.is_none() && integrator.has_passes());
    let traced = RenderSettings {
        region: settings.traced_region(w, h),
        adaptive,
        ..*settings
    };
    let run = Run {
        scene,
        camera,
        integrator,
        settings: &traced,
        watch,
    };
    if adaptive.is_none() {
        // Outside adaptive sampling a pixel's count follows from its tile being pending or
        // not in the pass a render stopped in (`stopped_at`).
        film.samples = None;
    }
    let (done, stopped) = match adaptive {
        Some(a) => run.adaptive(&a, &mut film, &mut stats, from),
        None => run.progressive(&mut film, &mut stats, from),
    };
    let interrupted = stopped.is_some();
    to_mean(&mut film, done);
    if let Some(region) = settings.region.filter(|&r| traced.region != Some(r) && !interrupted) {
        film.keep_only(region);
    }
    let report = RenderReport {
        stats,
        render_time: start.elapsed(),
        samples: done,
        denoise_time: None,
        interrupted,
    };
    (film, report, stopped)
}

/// Divides the film's sums by each pixel's sample count (`done`, or the film's own counts
/// under adaptive sampling).
fn to_mean(film: &mut Film, done: u32) {
    let counts = film.samples.take();
    let count = |i: usize| counts.as_ref().map_or(done, |c| c[i]).max(1) as f32;
    if done > 1 {
        film.pixels.par_iter_mut().enumerate().for_each(|(i, p)| *p /= count(i));
        if let Some(alpha) = &mut film.alpha {
            alpha.par_iter_mut().enumerate().for_each(|(i, a)| *a /= count(i));
        }
        if let Some(passes) = &mut film.passes {
            passes
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, p)| *p = p.mean_of(count(i)));
        }
    }
    film.samples = counts;
}

/// One render's inputs, for the sample schedules.
struct Run<'a> {
    scene: &'a Scene,
    camera: &'a Camera,
    integrator: &'a Integrator,
    settings: &'a RenderSettings,
    watch: Watch<'a>,
}

impl Run<'_> {
    /// Which pixels' tiles have yet to take a pass: all of them, when the render may stop
    /// (empty, when it cannot).
    fn pending(&self, n: usize) -> Vec<bool> {
        match self.watch.stop {
            Some(_) => vec![true; n],
            None => Vec::new(),
        }
    }

    /// One pass; whether it was stopped before all its tiles were done.
    fn pass(&self, job: Job, film: &mut Film) -> (RayStats, bool) {
        let stopped = AtomicBool::new(false);
        let stats = render_pass(
            self.scene,
            self.camera,
            self.integrator,
            self.settings,
            job,
            film,
            (self.watch.progress, self.watch.stop, &stopped),
        );
        (stats, stopped.load(Ordering::Relaxed))
    }

    /// Shows the watcher the image after `done` samples, unless the render is over.
    fn show(&self, film: &Film, done: u32, last: bool) {
        if let (Some(preview), false) = (self.watch.preview, last) {
            let mut mean = film.clone();
            to_mean(&mut mean, done);
            preview(&mean, done);
        }
    }

    /// All samples in one pass; under a time limit in passes of doubling sample counts until
    /// the next would end after the limit; for a watcher of previews in passes that double
    /// the samples taken. The samples taken, and where the render was stopped if it was. A
    /// resumed render (`from`) first finishes the pass it was stopped in on the tiles still
    /// pending, then goes on with the same schedule.
    fn progressive(&self, film: &mut Film, stats: &mut RayStats, from: Option<Stopped>) -> (u32, Option<Stopped>) {
        let start = Instant::now();
        let settings = self.settings;
        let Range { start: first, end } = settings.sample_range();
        let previews = self.watch.preview.is_some();
        let (mut done, mut pass) = (first, 1);
        if let Some(Stopped {
            pass: [a, b],
            mut pending,
            ..
        }) = from
        {
            // The pass it was stopped in, for the tiles that had not taken it.
            let job = Job {
                samples: a..b,
                adaptive: None,
                pending: Some(&mut pending),
            };
            let (pass_stats, stopped) = self.pass(job, film);
            stats.add(&pass_stats);
            if stopped {
                return (b - first, Some(stopped_at([a, b], first, pending, film)));
            }
            done = b;
        }
        while done < end {
            let samples = match (settings.time_limit, previews) {
                (Some(_), _) => done..(done + pass).min(end),
                // The image after 1, 2, 4, ... samples.
                (None, true) => done..(first + 2 * (done - first)).clamp(first + 1, end),
                (None, false) => done..end,
            };
            let pass_start = Instant::now();
            let mut pending = self.pending(film.pixels.len());
            let job = Job {
                samples: samples.clone(),
                adaptive: None,
                pending: (!pending.is_empty()).then_some(&mut pending),
            };
            let (pass_stats, stopped) = self.pass(job, film);
            stats.add(&pass_stats);
            done = samples.end;
            if stopped {
                let pass = [samples.start, samples.end];
                return (done - first, Some(stopped_at(pass, first, pending, film)));
            }
            pass *= 2;
            // The next pass doubles the samples, so it takes about twice as long.
            let out_of_time = settings
                .time_limit
                .is_some_and(|limit| start.elapsed() + 2 * pass_start.elapsed() > limit);
            self.show(film, done - first, done >= end || out_of_time);
            if out_of_time {
                break;
            }
        }
        (done - first, None)
    }

    /// Adaptive sampling: passes up to each convergence check, the pixels that converged
    /// left out of the passes after it. The film's `samples` get each pixel's count; the
    /// largest count is returned, and where the render was stopped if it was (with which
    /// pixels still take samples). A resumed render (`from`) starts from that state, with
    /// the pass it was stopped in.
    fn adaptive(
        &self,
        adaptive: &AdaptiveSampling,
        film: &mut Film,
        stats: &mut RayStats,
        from: Option<Stopped>,
    ) -> (u32, Option<Stopped>) {
        let spp = self.settings.spp.max(1);
        let n = film.pixels.len();
        // Pixels outside the traced region take no samples, and wake none.
        let width = self.camera.width;
        let (mut resumed, state) = match from {
            Some(s) => (Some((s.pass, s.pending)), s.adaptive),
            None => (None, None),
        };
        let AdaptiveState {
            mut active,
            mut class_a,
        } = state.unwrap_or_else(|| AdaptiveState {
            active: match self.settings.region {
                Some(r) => (0..n as u32)
                    .map(|i| (r.x0..r.x1).contains(&(i % width)) && (r.y0..r.y1).contains(&(i / width)))
                    .collect(),
                None => vec![true; n],
            },
            class_a: vec![Vec3::ZERO; n],
        });
        film.samples.get_or_insert_with(|| vec![0; n]);
        let mut done = 0;
        while done < spp && active.contains(&true) {
            // A resumed render first finishes the pass it was stopped in.
            let (samples, mut pending) = match resumed.take() {
                Some(([a, b], pending)) => (a..b, pending),
                None => (done..adaptive.next_check(done, spp), self.pending(n)),
            };
            let job = Job {
                samples: samples.clone(),
                adaptive: Some((&active, &mut class_a)),
                pending: (!pending.is_empty()).then_some(&mut pending),
            };
            let (pass_stats, stopped) = self.pass(job, film);
            stats.add(&pass_stats);
            if stopped {
                let pass = [samples.start, samples.end];
                let adaptive = Some(AdaptiveState { active, class_a });
                return (
                    samples.end,
                    Some(Stopped {
                        pass,
                        pending,
                        adaptive,
                    }),
                );
            }
            done = samples.end;
            if done < spp {
                let counts = film.samples.as_deref().unwrap_or_default();
                adaptive::check(
                    adaptive,
                    &film.pixels,
                    &class_a,
                    counts,
                    &mut active,
                    self.camera.width as usize,
                );
            }
            self.show(film, done, done >= spp || !active.contains(&true));
        }
        (done, None)
    }
}

/// Where a render outside adaptive sampling was stopped, in the pass of samples `a..b` of
/// those from `first`: the film gets each pixel's count (`a - first` where its tile was
/// still pending, else `b - first`).
fn stopped_at([a, b]: [u32; 2], first: u32, pending: Vec<bool>, film: &mut Film) -> Stopped {
    film.samples = Some(pending.iter().map(|&p| if p { a - first } else { b - first }).collect());
    Stopped {
        pass: [a, b],
        pending,
        adaptive: None,
    }
}

/// The samples a pass adds, for adaptive sampling which pixels take them and where twice
/// their class-A samples are summed ([`adaptive::class_a`]), and for a render that may stop
/// which pixels' tiles are still to take them (cleared as tiles finish).
struct Job<'a> {
    samples: Range<u32>,
    adaptive: Option<(&'a [bool], &'a mut [Vec3])>,
    pending: Option<&'a mut [bool]>,
}

/// Adds samples `samples` of every pixel to `film`: bands of [`TILE`] rows in parallel,
/// each written in place tile by tile.
fn render_pass(
    scene: &Scene,
    camera: &Camera,
    integrator: &Integrator,
    settings: &RenderSettings,
    job: Job,
    film: &mut Film,
    (progress, stop, stopped): (&(dyn Fn(u64) + Sync), Option<&AtomicBool>, &AtomicBool),
) -> RayStats {
    let Job {
        samples,
        adaptive,
        pending,
    } = job;
    let (w, h) = (camera.width, camera.height);
    let done = AtomicU64::new(0);
    // Samples of earlier passes, and samples per pixel in this one.
    let base = (samples.start - settings.sample_range().start) as u64 * w as u64 * h as u64;
    let per_pixel = samples.len() as u64;
    let pass = Pass {
        alpha: film.alpha.is_some(),
        passes: film.passes.is_some(),
        adaptive: adaptive.is_some(),
        ..Pass::new(scene, camera, integrator, settings, samples)
    };
    let region = settings.region.unwrap_or(PixelRegion {
        x0: 0,
        y0: 0,
        x1: w,
        y1: h,
    });
    let band = (w * TILE) as usize;
    let band_job = |batch: &mut Batch, index: usize, mut rows: Band| {
        let ys = index as u32 * TILE..((index as u32 + 1) * TILE).min(h);
        let ys = ys.start.max(region.y0)..ys.end.min(region.y1);
        let mut stats = RayStats::default();
        if ys.is_empty() {
            return stats;
        }
        for x0 in (region.x0..region.x1).step_by(TILE as usize) {
            let xs = x0..(x0 + TILE).min(region.x1);
            let pixels = xs.len() as u64 * ys.len() as u64;
            let at = TileRows {
                xs: xs.start as usize..xs.end as usize,
                first_row: (ys.start - index as u32 * TILE) as usize,
                width: w as usize,
                pixels: pixels as usize,
            };
            if !pass.wants(&at, &rows) {
                continue;
            }
            if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                stopped.store(true, Ordering::Relaxed);
                continue;
            }
            pass.tile(xs, ys.clone(), index as u32 * TILE, &mut rows, batch, &mut stats);
            pass.took(&at, &mut rows);
            let finished = done.fetch_add(pixels, Ordering::Relaxed) + pixels;
            progress(base + finished * per_pixel);
        }
        stats
    };
    let sum = |mut a: RayStats, b: RayStats| {
        a.add(&b);
        a
    };
    // One batch for each of rayon's jobs rather than one per band: every band's fresh
    // buffers grew again through all their sizes (1.5k reallocations in a 480x270 path
    // render). A tile overwrites what it reads of them, so the image does not change.
    Band::split(film, band, adaptive, pending)
        .into_par_iter()
        .enumerate()
        .map_init(Batch::default, |batch, (i, rows)| band_job(batch, i, rows))
        .reduce(RayStats::default, sum)
}

/// The rows of one band of the film: its pixels, and its part of each pass the film has
/// (empty where it has none).
struct Band<'a> {
    pixels: &'a mut [Vec3],
    alpha: &'a mut [f32],
    passes: &'a mut [PixelPasses],
    /// Adaptive sampling: which pixels take samples, twice their class-A samples' sums and
    /// their sample counts.
    active: &'a [bool],
    class_a: &'a mut [Vec3],
    counts: &'a mut [u32],
    /// A render that may stop: which pixels' tiles are still to take the pass.
    pending: &'a mut [bool],
}

impl<'a> Band<'a> {
    /// The film cut into bands of `band` pixels, with the adaptive sampling state.
    fn split(
        film: &'a mut Film,
        band: usize,
        adaptive: Option<(&'a [bool], &'a mut [Vec3])>,
        pending: Option<&'a mut [bool]>,
    ) -> Vec<Band<'a>> {
        fn cut<T>(v: Option<&mut [T]>, band: usize, n: usize) -> Vec<&mut [T]> {
            match v {
                Some(v) => v.chunks_mut(band).collect(),
                None => (0..n).map(|_| Default::default()).collect(),
            }
        }
        let n = film.pixels.len().div_ceil(band);
        let mut alpha = cut(film.alpha.as_deref_mut(), band, n).into_iter();
        let mut passes = cut(film.passes.as_deref_mut(), band, n).into_iter();
        let mut counts = cut(film.samples.as_deref_mut(), band, n).into_iter();
        let (active, class_a) = adaptive.map_or((None, None), |(a, c)| (Some(a), Some(c)));
        let mut active = active
            .map_or_else(|| vec![&[][..]; n], |a| a.chunks(band).collect())
            .into_iter();
        let mut class_a = cut(class_a, band, n).into_iter();
        let mut pending = cut(pending, band, n).into_iter();
        film.pixels
            .chunks_mut(band)
            .map(|pixels| Band {
                pixels,
                alpha: alpha.next().unwrap_or_default(),
                passes: passes.next().unwrap_or_default(),
                active: active.next().unwrap_or_default(),
                class_a: class_a.next().unwrap_or_default(),
                counts: counts.next().unwrap_or_default(),
                pending: pending.next().unwrap_or_default(),
            })
            .collect()
    }
}

/// What every tile of a pass shares.
struct Pass<'a> {
    scene: &'a Scene,
    camera: &'a Camera,
    integrator: &'a Integrator,
    settings: &'a RenderSettings,
    samples: Range<u32>,
    sequence: SampleSequence,
    /// Ray times are drawn only when something moves, so static images stay as they were.
    moving: bool,
    /// Whether Whitted and normals samples draw random numbers at all (a pinhole camera's
    /// one sample per pixel of a static scene is the pixel centre).
    draws: bool,
    /// What a camera ray that meets nothing adds, when that does not depend on the ray
    /// ([`Integrator::camera_miss`]): then only the world, which a transparent film leaves
    /// out.
    miss: Option<Vec3>,
    /// The film has an alpha channel, and other passes; the pass samples adaptively.
    alpha: bool,
    passes: bool,
    adaptive: bool,
    /// The scene's bounds, where tile frusta end.
    bounds: Aabb,
    filter: BlackmanHarrisWarp,
}

/// A few samples of every pixel of a tile: where each looks, the camera rays, their closest
/// hits (found together, see [`Scene::intersect_coherent`]), each sample's random stream
/// and the integrators' buffers. Reused from tile to tile, so rendering allocates nothing
/// per tile.
#[derive(Default)]
struct Batch {
    /// Each pixel's part of its samples' random streams ([`Rng::pixel_key`] or
    /// [`Sobol::pixel_key`]), found once per tile.
    keys: Vec<u64>,
    samples: CameraSamples,
    rays: Vec<Ray>,
    hits: Vec<Option<Hit>>,
    scratch: CoherentScratch,
    /// The sums of the pass's samples of each pixel of the tile, row by row, one copy per
    /// sample of a batch (the batch's rays are sample by sample).
    sums: Vec<Vec3>,
    /// With an alpha channel: the transparency of those samples, in the same order.
    transparent: Vec<f32>,
    /// With passes: the samples' passes, in the same order.
    passes: Vec<PixelPasses>,
    /// Adaptive sampling in a tile some of whose pixels have converged: the tile's pixels
    /// (row-major indices) that still take samples, the only ones traced; `keys` are then
    /// theirs alone. Empty: the whole tile.
    subset: Vec<u32>,
    buffers: BatchBuffers,
}

/// Where the camera samples of a batch look.
#[derive(Default)]
struct CameraSamples {
    /// Film positions, lens positions (thin lens only) and times (moving scenes only).
    films: Vec<Vec2>,
    lens: Vec<Vec2>,
    times: Vec<f32>,
    /// The path tracer's stream of each sample, past the dimensions the camera took.
    sobols: Vec<Sobol>,
}

impl<'a> Pass<'a> {
    /// The pass of `samples` over a film without alpha or passes, not adaptive.
    fn new(
        scene: &'a Scene,
        camera: &'a Camera,
        integrator: &'a Integrator,
        settings: &'a RenderSettings,
        samples: Range<u32>,
    ) -> Self {
        Pass {
            scene,
            camera,
            integrator,
            settings,
            samples,
            sequence: integrator.sequence(),
            moving: scene.has_motion() || camera.moves(),
            draws: settings.spp > 1 || camera.lens_radius > 0.0 || scene.has_motion() || camera.moves(),
            // A moving camera's rays leave the frame's frustum, which the culling of tiles
            // that see nothing relies on.
            miss: integrator.camera_miss(scene).filter(|_| !camera.moves()),
            alpha: false,
            passes: false,
            adaptive: false,
            bounds: scene.bounds(),
            filter: BlackmanHarrisWarp::new(),
        }
    }

    /// Whether the tile at `at` takes this pass's samples: not when it has them already
    /// (a resumed render's pass it was stopped in), nor when adaptive sampling left none
    /// of its pixels active.
    fn wants(&self, at: &TileRows, rows: &Band) -> bool {
        let done = rows.pending.get(at.index(0)).is_some_and(|&p| !p);
        !done && (!self.adaptive || at.any(rows.active))
    }

    /// Marks the tile at `at` as having taken the pass (a render that may stop).
    fn took(&self, at: &TileRows, rows: &mut Band) {
        if !rows.pending.is_empty() {
            for p in 0..at.pixels {
                rows.pending[at.index(p)] = false;
            }
        }
    }

    /// Adds the sum of the pass's samples of the pixels `xs × ys` (in index order) to
    /// `rows`, the band of the film that starts at row `band_y`: their radiance to its
    /// pixels, and to each pass the film has their part of it (opacity, guides).
    fn tile(
        &self,
        xs: Range<u32>,
        ys: Range<u32>,
        band_y: u32,
        rows: &mut Band,
        batch: &mut Batch,
        stats: &mut RayStats,
    ) {
        let pixels = xs.len() * ys.len();
        let at = TileRows {
            xs: xs.start as usize..xs.end as usize,
            first_row: (ys.start - band_y) as usize,
            width: self.camera.width as usize,
            pixels,
        };
        if self.adaptive && !at.any(rows.active) {
            return;
        }
        batch.sums.clear();
        batch.transparent.clear();
        batch.passes.clear();
        self.pixel_keys(&xs, &ys, &mut batch.keys);
        batch.subset.clear();
        if self.adaptive && !at.all(rows.active) {
            batch
                .subset
                .extend((0..pixels as u32).filter(|&p| rows.active[at.index(p as usize)]));
            let keys = &mut batch.keys;
            for (j, &p) in batch.subset.iter().enumerate() {
                keys[j] = keys[p as usize];
            }
            keys.truncate(batch.subset.len());
        }
        let pixels = batch.keys.len();
        // Several samples of the tile make one batch: their rays have the same bounds as
        // one sample's, so each coherent query's fixed cost is shared by more rays.
        let per_batch = self.samples.len().min(SAMPLES_PER_BATCH as usize);
        batch.sums.resize(pixels * per_batch, Vec3::ZERO);
        if self.alpha {
            batch.transparent.resize(pixels * per_batch, 0.0);
        }
        if self.passes {
            batch.passes.resize(pixels * per_batch, PixelPasses::default());
        }
        let miss = self.miss.filter(|_| self.sees_nothing(&xs, &ys));
        for first in self.samples.clone().step_by(per_batch) {
            let these = first..(first + per_batch as u32).min(self.samples.end);
            if self.adaptive {
                // Each batch's samples go to the film on their own: a pixel takes those of
                // its samples it is active for, and the class-A ones count twice apart.
                batch.sums.fill(Vec3::ZERO);
                batch.transparent.fill(0.0);
                batch.passes.fill(PixelPasses::default());
            }
            match miss {
                Some(miss) => self.add_misses(batch, these.len() * pixels, miss, stats),
                None => self.trace(&xs, &ys, these.clone(), batch, stats),
            }
            if self.adaptive {
                at.add_samples(batch, these, rows);
            }
        }
        if self.adaptive {
            return;
        }
        // The film is written once per tile: its lines are far from the cache by now.
        at.add(&mut batch.sums, rows.pixels);
        if self.alpha {
            // Opacities: the samples less their transparencies. A sample without holdouts
            // is transparent exactly 0 or 1, so such pixels count their covered samples
            // exactly, as integers.
            let n = self.samples.len() as f32;
            at.add_with(&mut batch.transparent, rows.alpha, |a, t| *a += n - t);
        }
        if self.passes {
            at.add(&mut batch.passes, rows.passes);
        }
    }

    /// Adds to the first `rays` of the batch's sums what a camera ray that meets nothing adds
    /// (`miss`, which is also its albedo), or with a transparent film its transparency.
    fn add_misses(&self, batch: &mut Batch, rays: usize, miss: Vec3, stats: &mut RayStats) {
        if self.settings.transparent {
            batch.transparent[..rays].iter_mut().for_each(|t| *t += 1.0);
        } else {
            batch.sums[..rays].iter_mut().for_each(|sum| *sum += miss);
            if self.passes {
                batch.passes[..rays].iter_mut().for_each(|p| p.albedo += miss);
            }
        }
        stats.rays += rays as u64;
    }

    /// Each pixel's part of its samples' random streams, for the tile `xs × ys`.
    fn pixel_keys(&self, xs: &Range<u32>, ys: &Range<u32>, keys: &mut Vec<u64>) {
        keys.clear();
        let seed = self.settings.seed;
        match self.sequence {
            SampleSequence::Sobol => {
                for y in ys.clone() {
                    keys.extend(xs.clone().map(|x| Sobol::pixel_key(x, y, seed) as u64));
                }
            }
            _ if self.draws => {
                for y in ys.clone() {
                    keys.extend(xs.clone().map(|x| Rng::pixel_key(x, y, seed)));
                }
            }
            _ => keys.resize(xs.len() * ys.len(), 0),
        }
    }

    /// Traces the samples `samples_of_batch` of the tile `xs × ys` as one batch: their
    /// camera rays, the rays' closest hits found together, and the integrator, which adds
    /// to the batch's sums (and, with an alpha channel, to its transparencies).
    fn trace(
        &self,
        xs: &Range<u32>,
        ys: &Range<u32>,
        samples_of_batch: Range<u32>,
        batch: &mut Batch,
        stats: &mut RayStats,
    ) {
        let samples = &mut batch.samples;
        samples.films.clear();
        samples.lens.clear();
        samples.times.clear();
        samples.sobols.clear();
        let n = xs.len() as u32;
        for s in samples_of_batch.clone() {
            let stream = SampleStream::new(self.settings, s);
            if batch.subset.is_empty() {
                for (y, keys) in ys.clone().zip(batch.keys.chunks_exact(xs.len())) {
                    self.camera_samples(xs.clone(), y, s, keys, &stream, samples);
                }
            } else {
                for (&p, key) in batch.subset.iter().zip(batch.keys.chunks_exact(1)) {
                    let (x, y) = (xs.start + p % n, ys.start + p / n);
                    self.camera_samples(x..x + 1, y, s, key, &stream, samples);
                }
            }
        }
        self.camera_rays(batch);
        let Batch {
            samples,
            rays,
            hits,
            scratch,
            sums,
            transparent,
            buffers,
            keys,
            passes,
            ..
        } = batch;
        self.scene.intersect_coherent(rays, hits, scratch, &mut stats.traversal);
        if self.passes {
            // Ray `i` is sample `first + i / pixels` of pixel `i % pixels`; its pass path
            // draws from a stream of its own.
            let (first, pixels) = (samples_of_batch.start, keys.len());
            let seed = self.settings.seed;
            let sample_of = |i: usize| first + (i / pixels) as u32;
            let rng = |i: usize| Rng::from_keys(keys[i % pixels] ^ PASS_STREAMS, Rng::sample_key(sample_of(i), seed));
            let transparent = self.settings.transparent;
            self.integrator
                .passes(self.scene, rays, hits, (rng, sample_of), transparent, passes, buffers);
        }
        let camera = CameraRays { rays, hits };
        let sobols = &mut samples.sobols;
        let alpha = Transparency {
            out: transparent,
            world: self.settings.transparent,
        };
        self.integrator
            .li_batch(self.scene, camera, sobols, sums, alpha, buffers, stats);
    }

    /// Whether no camera ray of the pixels `xs × ys` can meet anything: the frustum of the
    /// film rectangle they sample, widened by the pixel filter and a pixel of slack, meets
    /// no shape of the scene ([`Scene::may_meet`]). Never for a thin lens or a scene
    /// without a tree.
    fn sees_nothing(&self, xs: &Range<u32>, ys: &Range<u32>) -> bool {
        let margin = 1.0 + self.settings.filter_width.max(0.0);
        let lo = Vec2::new(xs.start as f32, ys.start as f32) - Vec2::splat(margin);
        let hi = Vec2::new(xs.end as f32, ys.end as f32) + Vec2::splat(margin);
        match self.camera.frustum(lo, hi, &self.bounds) {
            Some(frustum) => !self.scene.may_meet(&frustum),
            None => false,
        }
    }

    /// Appends where sample `s` of the pixels `xs` of row `y` looks: each one's film
    /// position, lens position (thin-lens cameras) and time (moving scenes), and for the
    /// path tracer the stream that the rest of the sample draws from (the other
    /// integrators are deterministic once the ray is chosen). `keys` are the pixels' parts
    /// of their streams.
    #[inline(always)]
    fn camera_samples(
        &self,
        xs: Range<u32>,
        y: u32,
        s: u32,
        keys: &[u64],
        stream: &SampleStream,
        out: &mut CameraSamples,
    ) {
        if self.sequence == SampleSequence::Sobol {
            self.path_camera_samples(xs, y, s, keys, out);
            return;
        }
        let width = self.settings.filter_width;
        let filter = self.filter;
        let at = |x: u32, u: Vec2| Vec2::new(x as f32, y as f32) + filter_offset(filter, u, width);
        if !self.draws {
            out.films.extend(xs.map(|x| at(x, Vec2::splat(0.5))));
            return;
        }
        // Stateless jitter, so that these loops run in vector lanes.
        let (stratum, jitter_keys) = (stream.stratum, stream.jitter);
        let jittered = |key: u64| stratum.place(jitter(key as u32, jitter_keys));
        let pixels = xs.clone().zip(keys);
        // The box filter in a loop of its own: the compiler keeps the width test inside one
        // loop for both, which costs instructions (bench/RESULTS.md).
        if width <= 0.0 {
            out.films
                .extend(pixels.map(|(x, &key)| Vec2::new(x as f32, y as f32) + jittered(key)));
        } else {
            out.films.extend(pixels.map(|(x, &key)| at(x, jittered(key))));
        }
        let lens = self.camera.lens_radius > 0.0;
        if !lens && !self.moving {
            return;
        }
        let spp = self.settings.spp.max(1);
        for (x, &key) in xs.zip(keys) {
            let mut rng = Rng::from_keys(key, stream.key);
            if lens {
                out.lens.push(rng.next_2d());
            }
            if self.moving {
                let count = if self.settings.time_limit.is_some() { 1 } else { spp };
                out.times
                    .push(shutter_time(x, y, self.settings.seed, s, count, &mut rng));
            }
        }
    }

    /// [`Pass::camera_samples`] for the path tracer: the filter, the lens, the shutter
    /// time (moving scenes) and the path take successive Sobol dimensions. The film
    /// positions come first, in a loop of their own that pushes nothing.
    #[inline]
    fn path_camera_samples(&self, xs: Range<u32>, y: u32, s: u32, keys: &[u64], out: &mut CameraSamples) {
        let (filter, width) = (self.filter, self.settings.filter_width);
        out.films.extend(xs.clone().zip(keys).map(|(x, &key)| {
            let u = Sobol::from_key(key as u32, s).next_2d();
            Vec2::new(x as f32, y as f32) + filter_offset(filter, u, width)
        }));
        if self.camera.lens_radius <= 0.0 && !self.moving {
            // A pinhole camera of a static scene draws nothing more: its streams start
            // past the filter's pair and the lens's.
            out.sobols.extend(keys.iter().map(|&key| {
                let mut sobol = Sobol::from_key(key as u32, s);
                sobol.skip_2d();
                sobol.skip_2d();
                sobol
            }));
            return;
        }
        for &key in keys {
            self.path_camera_stream(s, key as u32, out);
        }
    }

    /// The rest of [`Pass::path_camera_samples`] for one pixel, past the filter's pair.
    #[inline]
    fn path_camera_stream(&self, s: u32, key: u32, out: &mut CameraSamples) {
        let mut sobol = Sobol::from_key(key, s);
        sobol.skip_2d();
        if self.camera.lens_radius > 0.0 {
            out.lens.push(sobol.next_2d());
        } else {
            sobol.skip_2d();
        }
        if self.moving {
            out.times.push(sobol.next_f32());
        }
        out.sobols.push(sobol);
    }

    /// The camera rays of the samples in `batch`.
    fn camera_rays(&self, batch: &mut Batch) {
        let Batch { samples, rays, .. } = batch;
        rays.clear();
        if self.camera.lens_radius > 0.0 {
            let lenses = samples.films.iter().zip(samples.lens.iter());
            rays.extend(lenses.map(|(&f, &l)| self.camera.ray_lens(f, l)));
        } else {
            self.camera.rays(&samples.films, rays);
        }
        match &self.scene.shutter {
            None => {
                for (ray, &t) in rays.iter_mut().zip(samples.times.iter()) {
                    ray.time = t;
                }
            }
            Some(curve) => {
                for (ray, &t) in rays.iter_mut().zip(samples.times.iter()) {
                    ray.time = curve.warp(t);
                }
            }
        }
        if self.camera.moves() {
            rays.iter_mut().for_each(|ray| self.camera.move_ray(ray));
        }
    }
}

/// Where a tile's pixels are in its band of the film.
struct TileRows {
    xs: Range<usize>,
    /// The tile's first row, counted from the band's.
    first_row: usize,
    /// The film's width, and the tile's pixel count.
    width: usize,
    pixels: usize,
}

impl TileRows {
    /// Adds to the band `rows` the tile's sums in `copies`: one copy of the tile per
    /// sample of a batch, each sample having added to its own (summed here in place).
    fn add<T: Copy + std::ops::AddAssign>(&self, copies: &mut [T], rows: &mut [T]) {
        self.add_with(copies, rows, |p, s| *p += s);
    }

    /// The index in the band of the tile's pixel `p`.
    #[inline]
    fn index(&self, p: usize) -> usize {
        let n = self.xs.len();
        (self.first_row + p / n) * self.width + self.xs.start + p % n
    }

    /// Whether any of the tile's pixels is set in the band `active`.
    fn any(&self, active: &[bool]) -> bool {
        (0..self.pixels).any(|p| active[self.index(p)])
    }

    /// Whether all of the tile's pixels are set in the band `active`.
    fn all(&self, active: &[bool]) -> bool {
        (0..self.pixels).all(|p| active[self.index(p)])
    }

    /// Adaptive sampling: adds the batch's samples `samples` (one copy each of the pixels
    /// traced, all active: the tile's, or its `batch.subset`) to their pixels of the band
    /// `rows`, counting them, the class-A ones twice into the band's class-A sums too.
    fn add_samples(&self, batch: &Batch, samples: Range<u32>, rows: &mut Band) {
        let traced = batch.keys.len();
        let pixel = |j: usize| batch.subset.get(j).map_or(j, |&p| p as usize);
        for (k, s) in samples.enumerate() {
            let class_a = adaptive::class_a(s);
            for j in 0..traced {
                let i = self.index(pixel(j));
                let ray = k * traced + j;
                let v = batch.sums[ray];
                rows.pixels[i] += v;
                if class_a {
                    rows.class_a[i] += 2.0 * v;
                }
                rows.counts[i] += 1;
                if !rows.alpha.is_empty() {
                    rows.alpha[i] += 1.0 - batch.transparent[ray];
                }
                if !rows.passes.is_empty() {
                    rows.passes[i] += batch.passes[ray];
                }
            }
        }
    }

    /// [`TileRows::add`], each pixel's sum taken into its pixel of `rows` by `take`.
    fn add_with<T: Copy + std::ops::AddAssign>(&self, copies: &mut [T], rows: &mut [T], take: impl Fn(&mut T, T)) {
        let n = self.xs.len();
        let (tile, others) = copies.split_at_mut(self.pixels);
        for copy in others.chunks_exact(self.pixels) {
            for (sum, &s) in tile.iter_mut().zip(copy) {
                *sum += s;
            }
        }
        for (j, sums) in tile.chunks_exact(n).enumerate() {
            let row = &mut rows[(self.first_row + j) * self.width + self.xs.start..][..n];
            for (p, &s) in row.iter_mut().zip(sums) {
                take(p, s);
            }
        }
    }
}

/// What the random streams of sample `s` share across pixels (Whitted and normals).
struct SampleStream {
    /// The sample's part of its [`Rng`] streams (lens and time) and of its jitter.
    key: u64,
    jitter: JitterKeys,
    stratum: PixelStratum,
}

impl SampleStream {
    fn new(settings: &RenderSettings, s: u32) -> Self {
        let spp = settings.spp.max(1);
        SampleStream {
            key: Rng::sample_key(s, settings.seed),
            jitter: JitterKeys::new(s, settings.seed),
            // Strata need the final count; a time-limited render may stop early, so it
            // jitters over the whole pixel.
            stratum: if settings.time_limit.is_some() && spp > 1 {
                PixelStratum::UNIFORM
            } else {
                PixelStratum::new(s, spp)
            },
        }
    }
}

/// Moves a stratified point of the pixel square to a filter-distributed offset from the
/// pixel corner: Cycles samples the filter by importance, separably in x and y.
#[inline]
fn filter_offset(filter: BlackmanHarrisWarp, u: Vec2, width: f32) -> Vec2 {
    if width <= 0.0 {
        return u;
    }
    let warp = |u: f32| 0.5 + (2.0 * filter.sample(u) - 1.0) * width;
    Vec2::new(warp(u.x), warp(u.y))
}
