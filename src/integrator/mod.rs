//! Integrators: from a camera ray to the value stored in the film.

mod normals;
mod path;
mod path_lanes;
mod shadows;
mod whitted;

pub use normals::Normals;
pub use path::PassScratch;
pub use path::PathBatch;
pub use path::{Bounces, PathTracer};
pub use whitted::{Whitted, WhittedBatch, DEFAULT_MIN_WEIGHT};

use crate::accel::{Hit, TraversalStats};
use crate::film::PixelPasses;
use crate::math::{Ray, Vec3};
use crate::sampling::sampler::{Rng, Sobol};
use crate::scene::Scene;

/// Which integrator `--integrator` names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    Normals,
    Whitted,
    Path,
}

impl std::str::FromStr for IntegratorKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "normals" => Ok(IntegratorKind::Normals),
            "whitted" => Ok(IntegratorKind::Whitted),
            "path" => Ok(IntegratorKind::Path),
            _ => Err(format!("unknown integrator `{s}` (expected normals, whitted or path)")),
        }
    }
}

/// Counters one render thread accumulates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayStats {
    pub rays: u64,
    pub hits: u64,
    pub traversal: TraversalStats,
}

impl RayStats {
    pub fn add(&mut self, o: &RayStats) {
        self.rays += o.rays;
        self.hits += o.hits;
        self.traversal.node_visits += o.traversal.node_visits;
        self.traversal.intersection_tests += o.traversal.intersection_tests;
    }
}

/// A batch of camera rays and their closest hits, found together, as the renderer hands
/// them to an integrator. The integrator may take the two buffers over as its own: what they
/// hold afterwards is unspecified.
pub struct CameraRays<'a> {
    pub rays: &'a mut Vec<Ray>,
    pub hits: &'a mut Vec<Option<Hit>>,
}

/// What the camera rays of a batch leave transparent: Cycles' `transparent`, the share of
/// each sample that is a hole in the image (the film's alpha is 1 minus its mean).
pub struct Transparency<'a> {
    /// Per camera ray of the batch, added to: the throughput-weighted holdouts that the
    /// ray meets through transparent surfaces only and, with `world`, the world it sees
    /// that way. Empty when the film has no alpha.
    pub out: &'a mut [f32],
    /// Film > Transparent: the world those rays see is left out of the image and counts
    /// as transparent instead.
    pub world: bool,
}

impl Transparency<'_> {
    /// Nothing is transparent, and nothing is recorded.
    pub fn none() -> Transparency<'static> {
        Transparency {
            out: &mut [],
            world: false,
        }
    }

    /// Adds `t` to camera ray `i`'s transparency.
    #[inline]
    pub fn add(&mut self, i: u32, t: f32) {
        if let Some(x) = self.out.get_mut(i as usize) {
            *x += t;
        }
    }
}

/// The integrators' buffers for batches of camera rays, kept by the caller from batch to
/// batch so that rendering allocates nothing per tile.
#[derive(Default)]
pub struct BatchBuffers {
    whitted: WhittedBatch,
    path: PathBatch,
    passes: PassScratch,
}

/// Where an integrator's samples draw their random numbers from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SampleSequence {
    /// Stateless hashed jitter per pixel and sample, and an [`Rng`] stream for the lens
    /// and the shutter (Whitted, normals: deterministic once the ray is chosen).
    Jitter,
    /// An Owen-scrambled Sobol stream per pixel and sample, which the whole path draws
    /// from (the path tracer).
    Sobol,
}

/// A ready integrator. An enum rather than a trait object: the set is closed and the call
/// happens per camera ray.
#[derive(Clone, Debug)]
pub enum Integrator {
    Normals(Normals),
    Whitted(Whitted),
    Path(PathTracer),
}

impl Integrator {
    /// Builds the integrator `kind` for `scene`, or explains why it is not available.
    pub fn new(kind: IntegratorKind, scene: &Scene, max_depth: u32) -> Result<Self, String> {
        match kind {
            IntegratorKind::Normals => Ok(Integrator::Normals(Normals::new(scene))),
            IntegratorKind::Whitted => Ok(Integrator::Whitted(Whitted::new(scene, max_depth))),
            IntegratorKind::Path => Ok(Integrator::Path(PathTracer::new(scene))),
        }
    }

    /// What every camera ray that meets nothing adds to its pixel, exactly as tracing it
    /// would, when that is the same for all of them: the renderer then skips tracing the
    /// tiles whose rays cannot meet anything.
    pub fn camera_miss(&self, scene: &Scene) -> Option<Vec3> {
        match self {
            Integrator::Normals(n) => Some(n.camera_miss()),
            Integrator::Whitted(w) => w.camera_miss(),
            Integrator::Path(p) => p.camera_miss(scene),
        }
    }

    /// What a camera ray that meets nothing adds from the world alone (a transparent film
    /// leaves it out; lights that camera rays may meet are not part of it).
    pub fn camera_world(&self, scene: &Scene) -> Option<Vec3> {
        match self {
            Integrator::Normals(n) => Some(n.camera_miss()),
            Integrator::Whitted(w) => w.camera_miss(),
            Integrator::Path(p) => p.camera_world(scene),
        }
    }

    /// Whether the film holds display values rather than scene-linear radiance.
    pub fn display_referred(&self) -> bool {
        matches!(self, Integrator::Normals(_))
    }

    /// Where the integrator's samples draw from.
    pub fn sequence(&self) -> SampleSequence {
        match self {
            Integrator::Path(_) => SampleSequence::Sobol,
            Integrator::Normals(_) | Integrator::Whitted(_) => SampleSequence::Jitter,
        }
    }

    /// Adds to `sums[i]` the radiance along camera ray `i` of the batch, and to
    /// `alpha.out[i]` what of it is transparent. `sobols` are the samples' streams past the
    /// camera's dimensions ([`SampleSequence::Sobol`] only).
    #[allow(clippy::too_many_arguments)] // the batch, what it adds to, and the buffers
    pub fn li_batch(
        &self,
        scene: &Scene,
        camera: CameraRays,
        sobols: &mut [Sobol],
        sums: &mut [Vec3],
        alpha: Transparency,
        buffers: &mut BatchBuffers,
        stats: &mut RayStats,
    ) {
        match self {
            Integrator::Path(p) => p.li_batch(scene, camera, sobols, sums, alpha, &mut buffers.path, stats),
            Integrator::Whitted(w) => w.li_batch(scene, camera, sums, alpha, &mut buffers.whitted, stats),
            Integrator::Normals(normals) => normals.li_batch(scene, camera, sums, alpha, stats),
        }
    }

    /// Whether the integrator makes the passes besides the colour ([`Integrator::passes`]):
    /// the path tracer only, as in Cycles.
    pub fn has_passes(&self) -> bool {
        matches!(self, Integrator::Path(_))
    }

    /// Adds to `out[i]` the passes of camera ray `i` of the batch (`rays`, with their
    /// closest `hits`): it draws its choices from `rng(i)` and is its pixel's sample
    /// `sample(i)`. Nothing for integrators without passes.
    #[allow(clippy::too_many_arguments)] // the batch, what it adds to, and the buffers
    pub fn passes(
        &self,
        scene: &Scene,
        rays: &[Ray],
        hits: &[Option<Hit>],
        (rng, sample): (impl Fn(usize) -> Rng, impl Fn(usize) -> u32),
        transparent_film: bool,
        out: &mut [PixelPasses],
        buffers: &mut BatchBuffers,
    ) {
        let Integrator::Path(p) = self else {
            return;
        };
        for (i, (ray, &hit)) in rays.iter().zip(hits).enumerate() {
            let first = sample(i) == 0;
            out[i] += p.passes(
                scene,
                ray,
                hit,
                &mut rng(i),
                (first, transparent_film),
                &mut buffers.passes,
            );
        }
    }

    #[inline]
    pub fn li(&self, scene: &Scene, ray: &Ray, rng: &mut Rng, stats: &mut RayStats) -> Vec3 {
        match self {
            Integrator::Normals(n) => n.li(scene, ray, rng, stats),
            Integrator::Whitted(w) => w.li(scene, ray, stats),
            Integrator::Path(p) => p.li(scene, ray, rng, stats),
        }
    }
}
