//! Unidirectional path tracing as Cycles does it: an iterative throughput loop with
//! next-event estimation at every vertex, MIS (power heuristic) against BSDF sampling,
//! Blender's bounce semantics and limits, sample clamping and Filter Glossy (conventions §10).

mod passes;

pub use passes::PassScratch;

use super::path_lanes::{LaneQueue, LaneResult, LaneSample, LaneVertex, LightChoice, LitTerm, PointLight};
use super::shadows::ShadowQueue;
use super::{CameraRays, RayStats, Transparency};
use crate::accel::{CoherentScratch, Hit};
use crate::light::emissive::EmissiveSurfaces;
use crate::light::pick::{pick_weighted, LightSelection, LOCAL_SELECTION_MAX};
use crate::light::LightSample;
use crate::material::bsdf::{BounceKind, Bsdf, Closure, Excluded};
use crate::material::closures::{shade, shade_into, Recipe, RecipeInputs, Shading, ShadingContext};
use crate::material::nodes::{GraphLobes, PathInfo};
use crate::material::shading_point;
use crate::math::lanes::{get as lane, Lanes, Lanes3};
use crate::math::{shadow_ray_to, Frame, Ray, Vec2, Vec3};
use crate::sampling::power_heuristic;
use crate::sampling::sampler::{PathRandom, VertexRandom};
use crate::scene::desc::LobeDesc;
use crate::scene::Scene;
use crate::shape::SurfaceInteraction;

/// Blender's per-type bounce limits (`n` bounces = `n + 1` vertices with NEE, §10).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bounces {
    pub total: u32,
    pub diffuse: u32,
    pub glossy: u32,
    pub transmission: u32,
    pub transparent: u32,
}

#[derive(Clone, Copy, Debug, Default)]
struct Counts {
    total: u32,
    diffuse: u32,
    glossy: u32,
    transmission: u32,
    transparent: u32,
}

impl Counts {
    /// Counts a scattering event; false when it exceeds a limit, so the next hit only
    /// collects emission.
    fn bump(&mut self, kind: BounceKind, lim: &Bounces) -> bool {
        let (c, l) = match kind {
            BounceKind::Diffuse => (&mut self.diffuse, lim.diffuse),
            BounceKind::Glossy => (&mut self.glossy, lim.glossy),
            BounceKind::Transmission => (&mut self.transmission, lim.transmission),
            BounceKind::Transparent => {
                self.transparent += 1;
                return self.transparent <= lim.transparent;
            }
        };
        *c += 1;
        self.total += 1;
        *c <= l && self.total <= lim.total
    }
}

/// Light counts up to which [`PathTracer::pick_local`] keeps its weights in a short array.
const FEW_LIGHTS: usize = 8;
/// Russian roulette starts at this vertex.
const RR_DEPTH: u32 = 3;
const SHADOW_TRANSPARENT_HITS: u32 = 16;

#[derive(Clone, Debug)]
pub struct PathTracer {
    bounces: Bounces,
    clamp_direct: f32,
    clamp_indirect: f32,
    blur_glossy: f32,
    /// How next-event estimation picks an emitter: the scene lights, then the emissive
    /// surfaces, then the world when it is sampled as a light ([`PathTracer::world_light`]).
    lights: LightSelection,
    /// The world's emitter index, when next-event estimation samples it, and the kinds of
    /// closures it is hidden from there.
    world_light: Option<usize>,
    world_excluded: Excluded,
    /// The world's radiance when it is the same along every ray (most scenes): a miss then
    /// evaluates nothing.
    world_constant: Option<Vec3>,
    /// Emissive objects and meshes sampled as lights; emitter `scene.lights.len() + k` is
    /// `emissive.emitters[k]`.
    emissive: EmissiveSurfaces,
    any_transparent: bool,
    /// Whether any scene light has a shape that rays can meet (not all are points).
    hittable_lights: bool,
    /// The materials' [`Recipe`]s, by material index: vertices with one go through the
    /// lanes ([`super::path_lanes`]), when `lanes` (the same image either way; off only to
    /// test that).
    recipes: Vec<Option<Recipe>>,
    lanes: bool,
    /// When every emitter is a point light without a cone: each one's position, intensity
    /// and whether it casts shadows ([`LightChoice::points`]).
    points: Option<Vec<PointLight>>,
}

/// Scales `l` so the mean of its channels does not exceed `limit` (0 = off), §10.
///
/// The scaling is out of line so that this is a branch, which is rarely taken and so
/// well predicted: inlined, it became a select that always waited for both divisions
/// before the light could be added (the add after them stalled: bench/RESULTS.md).
#[inline]
fn clamp_mean(l: Vec3, limit: f32) -> Vec3 {
    if limit > 0.0 {
        let mean = l.element_sum() / 3.0;
        if mean > limit {
            return scale_to_mean(l, limit, mean);
        }
    }
    l
}

#[cold]
#[inline(never)]
fn scale_to_mean(l: Vec3, limit: f32, mean: f32) -> Vec3 {
    l * (limit / mean)
}

/// A scattering vertex as light selection sees it: its position, and its shading normal
/// unless the BSDF also transmits (then light from both sides counts).
#[derive(Clone, Copy, Debug)]
struct Shaded {
    p: Vec3,
    n: Option<Vec3>,
}

impl Shaded {
    /// The vertex of `si` with shading normal `n` and BSDF `bsdf`.
    #[inline]
    fn of(si: &SurfaceInteraction, n: Vec3, bsdf: &Bsdf) -> Self {
        Shaded {
            p: si.p,
            n: (!bsdf.transmits()).then_some(n),
        }
    }
}

/// A hit that scatters on the scalar route, as [`PathTracer::begin`] leaves it: the
/// shading normal and the geometric one (both on the side of `wo`), the shading frame, and
/// `wo` in it.
#[derive(Clone, Copy, Debug)]
pub(super) struct ScalarVertex {
    n: Vec3,
    ng: Vec3,
    frame: Frame,
    wo_l: Vec3,
}

/// A hit as [`PathTracer::meet`] leaves it, before its BSDF: the shading normal and the
/// geometric one (both on the side of `wo`), `wo`, the texture colour, and whether the
/// material's node graph filled the round's [`GraphLobes`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Met {
    n: Vec3,
    ng: Vec3,
    wo: Vec3,
    texture: Option<Vec3>,
    graph: bool,
}

/// The BSDF and emission of a hit that [`PathTracer::meet`] prepared, built in full into
/// `shading` (the scalar route), and the vertex it scatters from. `alpha_min` is Filter
/// Glossy's least roughness.
#[inline(always)]
pub(super) fn shade_met(
    scene: &Scene,
    si: &SurfaceInteraction,
    met: &Met,
    alpha_min: f32,
    graph: &GraphLobes,
    shading: &mut Shading,
) -> ScalarVertex {
    let m = &scene.materials[si.material as usize];
    let graph = met.graph.then_some(graph);
    let frame = Frame::from_normal(met.n);
    let wo_l = frame.to_local(met.wo);
    let ctx = ShadingContext {
        mu_o: wo_l.z.clamp(0.0, 1.0),
        front_face: si.front_face,
        alpha_min,
        texture: met.texture,
        lobes: graph.map(GraphLobes::lobes),
        geometry: graph.map_or(&[], GraphLobes::geometry),
        frame,
        wo: wo_l,
        ..Default::default()
    };
    shade_into(m, &ctx, shading);
    ScalarVertex {
        n: met.n,
        ng: met.ng,
        frame,
        wo_l,
    }
}

/// What the steps of a vertex share within a round: the scene, the round's next-event
/// terms that wait for an opaque shadow test, and the counters.
struct Round<'a, 'b> {
    scene: &'a Scene,
    shadows: &'a mut ShadowQueue,
    stats: &'a mut RayStats,
    /// The lobes of the vertex being shaded when its material has a node graph.
    graph: &'a mut GraphLobes,
    /// Where the paths' transparency goes.
    alpha: &'a mut Transparency<'b>,
}

/// A vertex on the scalar route with its BSDF built: its record, normals and frame
/// ([`ScalarVertex`]), and the BSDF.
#[derive(Clone, Copy)]
struct Surface<'a> {
    si: &'a SurfaceInteraction,
    at: &'a ScalarVertex,
    bsdf: &'a Bsdf,
}

/// A BSDF sample as the path's state takes it.
#[derive(Clone, Copy, Debug)]
struct Step {
    /// `f·|cos θ|/pdf`.
    weight: Vec3,
    pdf: f32,
    delta: bool,
    kind: BounceKind,
}

/// A hit for the lanes, as [`PathTracer::begin`] leaves it: the shading normal and the
/// geometric one (both on the side of `wo`), and `wo` (the lanes build the frame).
#[derive(Clone, Copy, Debug)]
struct LaneHit {
    n: Vec3,
    ng: Vec3,
    wo: Vec3,
}

/// How [`PathTracer::begin`] leaves a vertex that scatters.
#[derive(Clone, Copy, Debug)]
enum Scattering {
    /// With its BSDF built in [`PathBatch::shading`].
    Shaded(ScalarVertex),
    /// For the lanes, with what they build its BSDF from.
    Lanes(LaneHit, RecipeInputs),
}

/// A vertex waiting for the lanes: its path and where it is.
#[derive(Clone, Copy, Debug)]
struct Pending {
    path: u32,
    here: Shaded,
    /// The shutter time of the vertex's record, which its rays inherit.
    time: f32,
}

/// The path tracer's light selection, for the lanes.
struct Lights<'a> {
    tracer: &'a PathTracer,
    scene: &'a Scene,
}

impl LightChoice for Lights<'_> {
    fn weighed(&self) -> Option<usize> {
        let lights = &self.tracer.lights;
        lights.local().then_some(lights.len())
    }

    fn importance_lanes(&self, k: usize, p: &Lanes3, n: &Lanes3, out: &mut Lanes) {
        let lights = &self.scene.lights;
        match lights.get(k) {
            Some(l) => l.emitter.importance_lanes(p, n, out),
            None if Some(k) == self.tracer.world_light => out.fill(self.scene.world.importance()),
            None => {
                let e = &self.tracer.emissive.emitters[k - lights.len()];
                for (i, w) in out.iter_mut().enumerate() {
                    *w = e.importance(lane(p, i), Some(lane(n, i)));
                }
            }
        }
    }

    fn pick(&self, u: f32) -> Option<(usize, f32)> {
        self.tracer.lights.by_power(u)
    }

    fn sample(&self, k: usize, p: Vec3, u: Vec2) -> Option<(LightSample, bool)> {
        self.tracer.sample_light(self.scene, k, p, u)
    }

    fn points(&self) -> Option<&[PointLight]> {
        self.tracer.points.as_deref()
    }
}

/// The state of one path between vertices.
#[derive(Clone, Copy, Debug)]
struct PathState {
    /// Which of the batch's camera rays the path started from.
    pixel: u32,
    /// Light gathered so far (shadow-tested terms go straight to the pixel).
    l: Vec3,
    throughput: Vec3,
    /// Pdf of the BSDF sample that made the current ray (infinite for delta or camera).
    ray_pdf: f32,
    /// Smallest non-delta BSDF pdf so far (Filter Glossy).
    min_ray_pdf: f32,
    /// Scattering vertices so far (transparent ones excluded).
    depth: u32,
    /// Where the current ray's BSDF sample was taken: the light-selection pdf there weighs
    /// a light the ray hits against next-event estimation.
    vertex: Shaded,
    counts: Counts,
    /// Whether the bounce limits allow another scattering event.
    scatter_ok: bool,
    /// The kind of the current ray, as the Light Path node reads it ([`PathInfo`] flags).
    ray_flags: u8,
}

impl PathState {
    fn new(pixel: u32) -> Self {
        PathState {
            pixel,
            l: Vec3::ZERO,
            throughput: Vec3::ONE,
            ray_pdf: f32::INFINITY,
            min_ray_pdf: f32::INFINITY,
            depth: 0,
            vertex: Shaded { p: Vec3::ZERO, n: None },
            counts: Counts::default(),
            scatter_ok: true,
            ray_flags: PathInfo::CAMERA,
        }
    }

    /// What the Light Path node reads at the end of a ray of length `length`.
    fn path_info(&self, length: f32) -> PathInfo {
        let c = &self.counts;
        let short = |n: u32| n.min(u16::MAX as u32) as u16;
        PathInfo {
            flags: self.ray_flags,
            ray_length: length,
            depth: short(c.total),
            diffuse_depth: short(c.diffuse),
            glossy_depth: short(c.glossy),
            transparent_depth: short(c.transparent),
            transmission_depth: short(c.transmission),
        }
    }
}

/// The buffers of [`PathTracer::li_batch`], kept by the caller from tile to tile.
#[derive(Clone, Debug, Default)]
pub struct PathBatch {
    paths: Vec<PathState>,
    rays: Vec<Ray>,
    hits: Vec<Option<Hit>>,
    /// Whether each path of the round goes on.
    going_on: Vec<bool>,
    /// This round's next-event terms that wait for an opaque shadow test (clamped and
    /// weighted by the path throughput already).
    shadows: ShadowQueue,
    /// The BSDF of the vertex being shaded, reused from vertex to vertex.
    shading: Shading,
    /// Each path's stream (`pixel`) and the numbers its vertex this round draws from it.
    pixels: Vec<u32>,
    randoms: Vec<VertexRandom>,
    scratch: CoherentScratch,
    /// The surface record of the vertex being shaded, and its graph's lobes.
    surface: SurfaceInteraction,
    graph: GraphLobes,
    /// This round's vertices with a [`Recipe`], and what their second part needs (in the
    /// same order).
    lanes: LaneQueue,
    pending: Vec<Pending>,
}

impl PathBatch {
    /// Draws this round's numbers for every path whose ray met a surface, also those that
    /// then end before they scatter: those never draw again, so each path still sees the
    /// numbers it would alone. A path whose ray met nothing ends without drawing (most
    /// camera rays of the course scenes see only the world).
    fn draw<R: PathRandom>(&mut self, rngs: &mut [R]) {
        self.pixels.clear();
        let met = self.paths.iter().zip(&self.hits).filter(|(_, h)| h.is_some());
        self.pixels.extend(met.map(|(st, _)| st.pixel));
        R::vertices(rngs, &self.pixels, &mut self.randoms);
    }

    /// The paths that go on move up, in a pass of their own: a state copied right after a
    /// vertex wrote it field by field waited for those stores.
    fn compact(&mut self) {
        let mut alive = 0;
        for k in 0..self.paths.len() {
            if self.going_on[k] {
                self.paths[alive] = self.paths[k];
                self.rays[alive] = self.rays[k];
                alive += 1;
            }
        }
        self.paths.truncate(alive);
        self.rays.truncate(alive);
    }
}

impl PathTracer {
    pub fn new(scene: &Scene) -> Self {
        let s = &scene.settings;
        let bounces = Bounces {
            total: s.max_bounces,
            diffuse: s.diffuse_bounces,
            glossy: s.glossy_bounces,
            transmission: s.transmission_bounces,
            transparent: s.transparent_bounces,
        };
        let radius = scene_radius(scene);
        let emissive = EmissiveSurfaces::new(scene);
        let world_light = scene
            .world
            .is_light()
            .then_some(scene.lights.len() + emissive.emitters.len());
        let world_excluded = scene.world.excluded();
        let points = (emissive.is_empty() && world_light.is_none())
            .then(|| scene.lights.iter().map(spotless_point).collect())
            .flatten();
        let powers = (scene.lights.iter().map(|l| l.emitter.power(radius)))
            .chain(emissive.emitters.iter().map(|e| e.power()))
            .chain(world_light.map(|_| scene.world.power(radius)));
        let lights = LightSelection::new(powers);
        let any_transparent = scene.materials.iter().any(|m| {
            m.graph.as_ref().is_some_and(|g| g.may_be_transparent())
                || m.lobes.iter().any(|l| match &l.kind {
                    crate::scene::desc::LobeKind::Transparent => true,
                    crate::scene::desc::LobeKind::Principled(p) => p.alpha < 1.0,
                    _ => false,
                })
        });
        PathTracer {
            bounces,
            clamp_direct: s.clamp_direct,
            clamp_indirect: s.clamp_indirect,
            blur_glossy: s.blur_glossy,
            world_light,
            world_excluded,
            world_constant: scene.world.constant(),
            lights,
            emissive,
            any_transparent,
            hittable_lights: scene.lights.iter().any(|l| l.emitter.can_be_hit()),
            recipes: scene.materials.iter().map(Recipe::of).collect(),
            points,
            // The lanes' BSDFs cannot leave out some of their closures for one light.
            lanes: !(world_light.is_some() && world_excluded.any()),
        }
    }

    /// The tracer with the lanes of [`Recipe`] vertices turned off or on (for tests:
    /// both give the same image).
    pub fn with_lanes(self, lanes: bool) -> Self {
        PathTracer { lanes, ..self }
    }

    pub fn bounces(&self) -> Bounces {
        self.bounces
    }

    /// What [`PathTracer::li_batch`] adds for a camera ray that meets nothing: the world,
    /// clamped as direct light, unless a light that camera rays can see may be met (then it
    /// depends on the ray).
    pub fn camera_miss(&self, scene: &Scene) -> Option<Vec3> {
        let seen = |l: &crate::light::SceneLight| l.visible_camera && l.emitter.can_be_hit();
        if scene.lights.iter().any(seen) {
            return None;
        }
        self.camera_world(scene)
    }

    /// What the world adds to a camera ray that meets nothing, clamped as direct light,
    /// when that is the same for every ray.
    pub fn camera_world(&self, scene: &Scene) -> Option<Vec3> {
        let st = PathState::new(0);
        let world = scene.world.camera_constant()?;
        Some(Vec3::ZERO + self.clamped(&st, world, -1))
    }

    /// Adds light arriving at vertex `arrival` (−1 for the camera) with clamping.
    #[inline]
    fn add(&self, st: &mut PathState, radiance: Vec3, arrival: i32) {
        st.l += self.clamped(st, radiance, arrival);
    }

    /// What [`PathTracer::add`] adds.
    #[inline]
    fn clamped(&self, st: &PathState, radiance: Vec3, arrival: i32) -> Vec3 {
        let limit = if arrival <= 0 {
            self.clamp_direct
        } else {
            self.clamp_indirect
        };
        clamp_mean(st.throughput * radiance, limit)
    }

    /// The radiance along one camera ray (tools and tests; the renderer traces whole
    /// tiles with [`PathTracer::li_batch`]).
    pub fn li<R: PathRandom>(&self, scene: &Scene, camera_ray: &Ray, rng: &mut R, stats: &mut RayStats) -> Vec3 {
        let hit = scene.intersect(camera_ray, &mut stats.traversal);
        let mut l = [Vec3::ZERO];
        let camera = CameraRays {
            rays: &mut vec![*camera_ray],
            hits: &mut vec![hit],
        };
        let rngs = std::slice::from_mut(rng);
        let work = &mut PathBatch::default();
        self.li_batch(scene, camera, rngs, &mut l, Transparency::none(), work, stats);
        l[0]
    }

    /// Adds to `out[i]` the radiance of a path from the camera ray `i` of `camera`, and to
    /// `alpha.out[i]` its transparency, drawing from `rngs[i]`. The camera's buffers are
    /// taken over as the first round's, not copied.
    ///
    /// The paths advance together, one vertex per round: each round's shadow rays and
    /// then its continuation rays are traced by the scene's coherent queries. A path draws
    /// the same numbers in the same order as it would alone (a shadow ray's outcome only
    /// decides whether its term is added), so only the order of the additions differs.
    #[allow(clippy::too_many_arguments)] // the batch, what it adds to, and the buffers
    pub fn li_batch<R: PathRandom>(
        &self,
        scene: &Scene,
        camera: CameraRays,
        rngs: &mut [R],
        out: &mut [Vec3],
        mut alpha: Transparency,
        work: &mut PathBatch,
        stats: &mut RayStats,
    ) {
        // Copies of one state, then the pixels: states built one by one were assembled on
        // the stack through narrow stores and copied out with wide loads that waited.
        work.paths.clear();
        work.paths.resize(camera.rays.len(), PathState::new(0));
        for (i, st) in work.paths.iter_mut().enumerate() {
            st.pixel = i as u32;
        }
        std::mem::swap(&mut work.rays, camera.rays);
        std::mem::swap(&mut work.hits, camera.hits);
        loop {
            work.shadows.clear();
            work.going_on.clear();
            work.draw(rngs);
            self.advance(scene, work, rngs, out, &mut alpha, stats);
            self.finish_pending(scene, work, rngs, out, &mut alpha, stats);
            work.compact();
            work.shadows.resolve(scene, out, &mut work.scratch, stats);
            if work.paths.is_empty() {
                break;
            }
            scene.intersect_coherent(&work.rays, &mut work.hits, &mut work.scratch, &mut stats.traversal);
        }
    }

    /// Each path of the round advances in place: a vertex whose material has a recipe up
    /// to its BSDF (queued for the lanes), any other to the end. A path that ends adds its
    /// light to its pixel.
    fn advance<R: PathRandom>(
        &self,
        scene: &Scene,
        work: &mut PathBatch,
        rngs: &mut [R],
        out: &mut [Vec3],
        alpha: &mut Transparency,
        stats: &mut RayStats,
    ) {
        let mut drawn = 0;
        work.lanes.clear();
        work.pending.clear();
        let mut round = Round {
            scene,
            shadows: &mut work.shadows,
            stats,
            graph: &mut work.graph,
            alpha,
        };
        for (k, (st, ray)) in work.paths.iter_mut().zip(&mut work.rays).enumerate() {
            // One record, rewritten for every vertex: what the lanes need of it goes
            // with them, and a buffer of records, one per pending vertex, was stored
            // to and read back from beyond the L1 cache.
            let si = &mut work.surface;
            // A path that met nothing drew nothing, and ends without reading `u`.
            let u = match work.hits[k] {
                Some(_) => {
                    drawn += 1;
                    work.randoms[drawn - 1]
                }
                None => VertexRandom::default(),
            };
            let goes_on = match self.begin(&mut round, st, ray, work.hits[k], si, &mut work.shading) {
                Some(Scattering::Lanes(at, bsdf)) => {
                    let p = self.queue_lanes(k, si, &at, bsdf, u, &mut work.lanes);
                    work.pending.push(p);
                    work.going_on.push(true);
                    continue;
                }
                Some(Scattering::Shaded(at)) => {
                    let rng = &mut rngs[st.pixel as usize];
                    let bsdf = &work.shading.bsdf;
                    self.scatter(&mut round, st, ray, Surface { si, at: &at, bsdf }, u, rng)
                }
                None => false,
            };
            if !goes_on {
                out[st.pixel as usize] += st.l;
            }
            work.going_on.push(goes_on);
        }
    }

    /// The lanes shade the round's queued vertices, and each one's path takes what they
    /// found: the light sample's term and the next ray.
    fn finish_pending<R: PathRandom>(
        &self,
        scene: &Scene,
        work: &mut PathBatch,
        rngs: &mut [R],
        out: &mut [Vec3],
        alpha: &mut Transparency,
        stats: &mut RayStats,
    ) {
        work.lanes.run(&Lights { tracer: self, scene });
        let mut round = Round {
            scene,
            shadows: &mut work.shadows,
            stats,
            graph: &mut work.graph,
            alpha,
        };
        for (slot, p) in work.pending.iter().enumerate() {
            let k = p.path as usize;
            let st = &mut work.paths[k];
            let rng = &mut rngs[st.pixel as usize];
            let r = work.lanes.result(slot);
            let ray = &mut work.rays[k];
            let goes_on = self.finish_lanes(&mut round, st, ray, p, r, rng);
            if !goes_on {
                out[st.pixel as usize] += st.l;
            }
            work.going_on[k] = goes_on;
        }
    }

    /// The part of a vertex before it scatters: the light its ray meets (lights, the world,
    /// emission), the surface record in `si`, and the BSDF in `shading` or, for a material
    /// with a [`Recipe`], what the lanes build it from. `None` when the path ends here.
    fn begin(
        &self,
        cx: &mut Round,
        st: &mut PathState,
        ray: &Ray,
        hit: Option<Hit>,
        si: &mut SurfaceInteraction,
        shading: &mut Shading,
    ) -> Option<Scattering> {
        let scene = cx.scene;
        let stats = &mut *cx.stats;
        stats.rays += 1;
        let t_hit = hit.map_or(f32::INFINITY, |h| h.t);
        // Lights are invisible to camera rays (Blender's default) but not to BSDF rays.
        self.light_hits(scene, ray, t_hit, st);
        let Some(hit) = hit else {
            self.miss(cx, st, ray.dir);
            return None;
        };
        stats.hits += 1;
        let met = self.meet(scene, ray, hit, st.path_info(hit.t), si, cx.graph);
        let alpha_min = self.blur_alpha(st.min_ray_pdf);
        if let Some(recipe) = self.recipes[si.material as usize].as_ref().filter(|_| self.lanes) {
            // No emission, and the frame and the BSDF are built in the lanes.
            let facing = LaneHit {
                n: met.n,
                ng: met.ng,
                wo: met.wo,
            };
            return st
                .scatter_ok
                .then(|| Scattering::Lanes(facing, recipe.inputs(met.texture, alpha_min)));
        }
        let at = shade_met(scene, si, &met, alpha_min, cx.graph, shading);
        let m = &scene.materials[si.material as usize];
        // Only paths that have crossed transparent surfaces alone (depth 0) hold out, as
        // Cycles' PATH_RAY_TRANSPARENT_BACKGROUND.
        if st.depth == 0 && m.may_hold_out() && !self.hold_out(cx, st, m.object_holdout, shading) {
            return None;
        }
        // Any emission, also a negative one (a node graph can make it): Cycles adds it too.
        if shading.emission != Vec3::ZERO {
            let arrival = st.depth as i32 - 1;
            let w = self.emission_weight(scene, si, st);
            self.add(st, shading.emission * w, arrival);
        }
        st.scatter_ok.then_some(Scattering::Shaded(at))
    }

    /// The surface record of `hit` in `si`, and what its material makes of it before a BSDF
    /// is built: the normals facing the ray, the texture colour, and the node graph's lobes
    /// in `graph` (for a material with a graph). `info` is the path as the graph reads it.
    // Always inlined: `begin` was one function with it. Called from the passes too, it
    // was left out of line (with `add_world` and `light_hits`), and the path tracer ran
    // 4.4% more instructions (callgrind, the seed's Test1).
    #[inline(always)]
    pub(super) fn meet(
        &self,
        scene: &Scene,
        ray: &Ray,
        hit: Hit,
        info: PathInfo,
        si: &mut SurfaceInteraction,
        graph: &mut GraphLobes,
    ) -> Met {
        // Filled in place: a record returned by value was copied, stalling (see
        // `Accel::surface_for`).
        scene.surface_into(ray, hit, si);
        let m = &scene.materials[si.material as usize];
        let wo = -ray.dir;
        let ng = if si.front_face { si.ng } else { -si.ng };
        let at = || shading_point(si, wo, info, m.point_needs(), scene.hit_space(si));
        let has_graph = m.graph_lobes(at, &scene.images, graph);
        // A graph's normal faces the ray already.
        let mut n = match graph.normal.filter(|_| has_graph) {
            Some(n) => n,
            None if si.front_face => m.shading_normal(si, &scene.images),
            None => -m.shading_normal(si, &scene.images),
        };
        if n.dot(wo) <= 1e-4 {
            n = ng;
        }
        let texture = m.texture_color(si, &scene.images, scene.hit_space(si), (wo, info));
        Met {
            n,
            ng,
            wo,
            texture,
            graph: has_graph,
        }
    }

    /// A ray along `dir` that leaves the scene: it meets the world.
    fn miss(&self, cx: &mut Round, st: &mut PathState, dir: Vec3) {
        if st.depth == 0 && cx.alpha.world {
            // Cycles' transparent background: what the world would add is a hole.
            cx.alpha.add(st.pixel, st.throughput.element_sum() / 3.0);
            return;
        }
        self.add_world(cx.scene, st, dir);
    }

    /// Adds to the path the world it meets along `dir`.
    #[inline(always)]
    fn add_world(&self, scene: &Scene, st: &mut PathState, dir: Vec3) {
        let radiance = match self.world_constant {
            Some(c) => c,
            None => scene.world_radiance(dir, st.path_info(f32::MAX)),
        };
        // A constant world gets no next-event estimation (Cycles disables its background
        // light unless the shader varies over directions), so BSDF rays carry all of it:
        // cosine sampling is close to ideal for it. A sampled one is weighed against the
        // chance that next-event estimation drew this direction.
        let w = match self.world_light {
            Some(k) if st.ray_pdf.is_finite() && radiance != Vec3::ZERO => {
                let light_pdf = self.selection_pdf(scene, k, st.vertex) * scene.world.pdf(dir);
                power_heuristic(st.ray_pdf, light_pdf)
            }
            _ => 1.0,
        };
        let arrival = st.depth as i32 - 1;
        self.add(st, radiance * w, arrival);
    }

    /// Cycles' `integrate_surface_holdout` at a camera path's vertex: the holdout weight
    /// times the throughput becomes transparency, and the path goes on with the other
    /// closures unless it was all holdout (false). A holdout object is all holdout but
    /// what its Transparent closures let through, which alone it keeps.
    #[cold]
    #[inline(never)]
    fn hold_out(&self, cx: &mut Round, st: &PathState, object: bool, shading: &mut Shading) -> bool {
        let weight = if object {
            let lobes = shading.bsdf.lobes().iter();
            let through: Vec3 = lobes
                .filter(|l| l.closure == Closure::Transparent)
                .map(|l| l.weight)
                .sum();
            shading.bsdf.clear();
            shading.emission = Vec3::ZERO;
            if through != Vec3::ZERO {
                shading.bsdf.push(through, Closure::Transparent);
            }
            shading.bsdf.finish();
            Vec3::ONE - through
        } else {
            shading.holdout
        };
        if weight != Vec3::ZERO {
            cx.alpha.add(st.pixel, (weight * st.throughput).element_sum() / 3.0);
        }
        weight != Vec3::ONE
    }

    /// The rest of a vertex for any BSDF: next-event estimation, then the next ray.
    fn scatter<R: PathRandom>(
        &self,
        cx: &mut Round,
        st: &mut PathState,
        ray: &mut Ray,
        v: Surface,
        u: VertexRandom,
        rng: &mut R,
    ) -> bool {
        let (si, bsdf) = (v.si, v.bsdf);
        let here = Shaded::of(si, v.at.n, bsdf);
        if !bsdf.all_delta() {
            self.direct(cx, v, here, u.pick_lobe.x, u.light, st);
        }
        match self.next_ray(st, rng, (si, v.at, bsdf, here), (u.pick_lobe.y, u.bsdf)) {
            Some(next) => {
                *ray = next;
                true
            }
            None => false,
        }
    }

    /// The ray that goes on from the scalar vertex `at` of `si`, placed `here` (for MIS):
    /// a direction of `bsdf` drawn by `u_lobe` and `u`, with the path's state moved past it
    /// ([`PathTracer::bounce`]); `None` when the path ends there.
    #[inline(always)]
    fn next_ray<R: PathRandom>(
        &self,
        st: &mut PathState,
        rng: &mut R,
        (si, at, bsdf, here): (&SurfaceInteraction, &ScalarVertex, &Bsdf, Shaded),
        (u_lobe, u): (f32, Vec2),
    ) -> Option<Ray> {
        let s = bsdf.sample(at.wo_l, u_lobe, u)?;
        let wi = at.frame.to_world(s.wi);
        // The sampled side must agree with the geometry (no light leaks through bumps).
        let transmit = s.wi.z < 0.0;
        if (wi.dot(at.ng) < 0.0) != transmit || s.weight.max_element() <= 0.0 {
            return None;
        }
        let step = Step {
            weight: s.weight,
            pdf: s.pdf,
            delta: s.delta,
            kind: s.kind,
        };
        self.bounce(st, rng, here, step).then(|| si.spawn_ray(wi))
    }

    /// Moves the path's state past a BSDF sample taken at `here`; false when Russian
    /// roulette ends the path.
    #[inline]
    fn bounce<R: PathRandom>(&self, st: &mut PathState, rng: &mut R, here: Shaded, step: Step) -> bool {
        let Step {
            weight,
            pdf,
            delta,
            kind,
        } = step;
        st.throughput *= weight;
        st.scatter_ok = st.counts.bump(kind, &self.bounces);
        // Cycles' `path_state_next`: a transparent bounce keeps the ray's kind.
        if kind != BounceKind::Transparent {
            let scatter = match kind {
                BounceKind::Diffuse => PathInfo::DIFFUSE,
                _ => PathInfo::GLOSSY,
            };
            let side = match kind {
                BounceKind::Transmission => PathInfo::TRANSMIT,
                _ => PathInfo::REFLECT,
            };
            st.ray_flags = scatter | side | if delta { PathInfo::SINGULAR } else { 0 };
        }
        if kind != BounceKind::Transparent {
            st.depth += 1;
            st.ray_pdf = pdf;
            st.vertex = here;
            if !delta {
                st.min_ray_pdf = st.min_ray_pdf.min(pdf);
            }
        }
        if st.depth >= RR_DEPTH {
            let q = st.throughput.max_element().sqrt().min(1.0);
            if rng.next_f32() >= q {
                return false;
            }
            st.throughput /= q;
        }
        true
    }

    /// Queues in `lanes` what they need of a vertex with a [`Recipe`], and returns the
    /// vertex's [`Pending`] record.
    fn queue_lanes(
        &self,
        path: usize,
        si: &SurfaceInteraction,
        at: &LaneHit,
        bsdf: RecipeInputs,
        u: VertexRandom,
        lanes: &mut LaneQueue,
    ) -> Pending {
        // A standard BSDF does not transmit and is never all delta (an empty one takes
        // a light sample it does not use).
        lanes.push(&LaneVertex {
            n: at.n,
            ng: at.ng,
            wo: at.wo,
            bsdf,
            u_lobe: u.pick_lobe.y,
            u: u.bsdf,
            p: si.p,
            u_pick: u.pick_lobe.x,
            u_light: u.light,
            front_face: si.front_face,
        });
        Pending {
            path: path as u32,
            here: Shaded { p: si.p, n: Some(at.n) },
            time: si.time,
        }
    }

    /// The part of a [`Recipe`] vertex after the lanes: `scatter` with the lanes'
    /// results `r`.
    fn finish_lanes<R: PathRandom>(
        &self,
        cx: &mut Round,
        st: &mut PathState,
        ray: &mut Ray,
        p: &Pending,
        r: LaneResult,
        rng: &mut R,
    ) -> bool {
        if let Some(LitTerm {
            sample: ls,
            casts,
            fc,
            scale,
        }) = r.light
        {
            let arrival = st.depth as i32;
            if !casts {
                self.add(st, fc * ls.radiance * scale, arrival);
            } else {
                cx.stats.rays += 1;
                let ray = r.shadow.at_time(p.time);
                if !self.any_transparent {
                    let term = self.clamped(st, fc * ls.radiance * scale, arrival);
                    cx.shadows.push(ray, st.pixel, term);
                } else {
                    let t = self.transmittance(cx.scene, ray, cx.stats);
                    if t.max_element() > 0.0 {
                        self.add(st, (fc * t) * ls.radiance * scale, arrival);
                    }
                }
            }
        }
        let Some(LaneSample {
            wi,
            weight,
            pdf,
            glossy,
        }) = r.sample
        else {
            return false;
        };
        let kind = if glossy {
            BounceKind::Glossy
        } else {
            BounceKind::Diffuse
        };
        let step = Step {
            weight,
            pdf,
            delta: false,
            kind,
        };
        if !self.bounce(st, rng, p.here, step) {
            return false;
        }
        *ray = Ray::new(r.origin, wi).at_time(p.time);
        true
    }

    /// Filter Glossy (§10): after a rough bounce every microfacet α is at least
    /// `0.5·√(1 − min_ray_pdf/blur_glossy)` (Cycles applies it to α).
    fn blur_alpha(&self, min_ray_pdf: f32) -> f32 {
        if self.blur_glossy <= 0.0 || !min_ray_pdf.is_finite() {
            return 0.0;
        }
        let blur_pdf = min_ray_pdf / self.blur_glossy;
        if blur_pdf < 1.0 {
            0.5 * (1.0 - blur_pdf).sqrt()
        } else {
            0.0
        }
    }

    /// Emission of light surfaces in front of the closest hit, MIS-weighted against NEE.
    #[inline(always)]
    fn light_hits(&self, scene: &Scene, ray: &Ray, t_hit: f32, st: &mut PathState) {
        if !self.hittable_lights {
            return;
        }
        for (i, light) in scene.lights.iter().enumerate() {
            // Lights are invisible to camera rays unless the file says otherwise.
            if st.depth == 0 && !light.visible_camera {
                continue;
            }
            let Some(lh) = light.emitter.intersect(ray.origin, ray.dir) else {
                continue;
            };
            // The sun is at infinity: only a miss reaches it.
            if lh.t >= t_hit && t_hit.is_finite() {
                continue;
            }
            let w = if st.ray_pdf.is_finite() {
                power_heuristic(st.ray_pdf, self.selection_pdf(scene, i, st.vertex) * lh.pdf)
            } else {
                1.0
            };
            let arrival = st.depth as i32 - 1;
            self.add(st, lh.radiance * w, arrival);
        }
    }

    /// Next-event estimation at a vertex: the lights and the world, MIS-weighted.
    fn direct(&self, cx: &mut Round, v: Surface, here: Shaded, u_pick: f32, u: Vec2, st: &mut PathState) {
        let arrival = st.depth as i32;
        let Some((ls, casts, p, i)) = self.choose_light(cx.scene, here, u_pick, u) else {
            return;
        };
        let excluded = if Some(i) == self.world_light {
            self.world_excluded
        } else {
            Excluded::default()
        };
        match self.light_sample(cx, v, (&ls, excluded), casts, p) {
            Some((c, false)) => self.add(st, c, arrival),
            // The ray is built where it is queued: one built inside and returned was
            // copied through the stack, and the copy stalled on its narrow stores.
            Some((c, true)) => {
                let term = self.clamped(st, c, arrival);
                cx.shadows
                    .push(self.shadow_ray(v.si, ls.wi, ls.distance), st.pixel, term)
            }
            None => {}
        }
    }

    /// Next-event estimation's light sample at `here`: one light picked by `u_pick`
    /// (none when no light can reach the point), a point on it placed by `u`, whether it
    /// casts shadows, the probability of having picked it, and which it is.
    fn choose_light(
        &self,
        scene: &Scene,
        here: Shaded,
        u_pick: f32,
        u: Vec2,
    ) -> Option<(LightSample, bool, f32, usize)> {
        let (i, p) = if self.lights.local() {
            self.pick_local(scene, here, u_pick)?
        } else {
            self.lights.by_power(u_pick)?
        };
        let (ls, casts) = self.sample_light(scene, i, here.p, u)?;
        Some((ls, casts, p, i))
    }

    /// A sample of emitter `i` seen from `p`, placed by `u`, and whether it casts shadows.
    #[inline]
    fn sample_light(&self, scene: &Scene, i: usize, p: Vec3, u: Vec2) -> Option<(LightSample, bool)> {
        let (ls, casts) = match scene.lights.get(i) {
            Some(light) => (light.emitter.sample(p, u), light.cast_shadows),
            None if Some(i) == self.world_light => (world_sample(scene, u), true),
            None => (self.emissive.sample(scene, i - scene.lights.len(), p, u), true),
        };
        ls.map(|ls| (ls, casts))
    }

    /// The probability that next-event estimation at `at` picks emitter `i`.
    fn selection_pdf(&self, scene: &Scene, i: usize, at: Shaded) -> f32 {
        if !self.lights.local() {
            return self.lights.power_pdf(i);
        }
        let total: f32 = (0..self.lights.len()).map(|k| self.importance(scene, k, at)).sum();
        if total > 0.0 {
            self.importance(scene, i, at) / total
        } else {
            0.0
        }
    }

    /// Importance of emitter `k` at `at`: a scene light, or past them an emissive surface.
    #[inline]
    fn importance(&self, scene: &Scene, k: usize, at: Shaded) -> f32 {
        match scene.lights.get(k) {
            Some(l) => l.emitter.importance(at.p, at.n),
            None if Some(k) == self.world_light => scene.world.importance(),
            None => self.emissive.emitters[k - scene.lights.len()].importance(at.p, at.n),
        }
    }

    /// Picks an emitter in proportion to its importance at `at`: the emitter and its
    /// probability, or `None` when none can reach the point. At most
    /// [`LOCAL_SELECTION_MAX`] emitters.
    fn pick_local(&self, scene: &Scene, at: Shaded, u: f32) -> Option<(usize, f32)> {
        // The weights' buffer is zeroed at every vertex: most scenes need only a few.
        if self.lights.len() <= FEW_LIGHTS {
            self.pick_local_among::<FEW_LIGHTS>(scene, at, u)
        } else {
            self.pick_local_among::<LOCAL_SELECTION_MAX>(scene, at, u)
        }
    }

    /// [`PathTracer::pick_local`] with room for `N` weights.
    #[inline(always)]
    fn pick_local_among<const N: usize>(&self, scene: &Scene, at: Shaded, u: f32) -> Option<(usize, f32)> {
        let mut weights = [[0.0f32; 1]; N];
        let weights = &mut weights[..self.lights.len()];
        for (k, w) in weights.iter_mut().enumerate() {
            w[0] = self.importance(scene, k, at);
        }
        let picked = pick_weighted(weights, &[u]);
        picked.some[0].then_some((picked.index[0] as usize, picked.select[0]))
    }

    /// MIS weight of emission met by a BSDF ray: against the chance that next-event
    /// estimation at the ray's vertex sampled the same point. Camera rays, delta bounces and
    /// surfaces that are not sampled as lights (textured emission, tori) keep weight 1.
    fn emission_weight(&self, scene: &Scene, si: &SurfaceInteraction, st: &PathState) -> f32 {
        if !st.ray_pdf.is_finite() {
            return 1.0;
        }
        let Some(k) = self.emissive.index_of(si.owner) else {
            return 1.0;
        };
        let select = self.selection_pdf(scene, scene.lights.len() + k, st.vertex);
        if select <= 0.0 {
            return 1.0;
        }
        // From the vertex, not the ray origin: transparent hits in between do not move it.
        let light_pdf = select * self.emissive.pdf_hit(scene, k, si, st.vertex.p);
        power_heuristic(st.ray_pdf, light_pdf)
    }

    /// One light sample's contribution `f·cos·L/pdf·w_MIS` (before the path throughput),
    /// and whether it still waits for an opaque shadow test ([`PathTracer::shadow_ray`]).
    /// The closures the light is hidden from add nothing.
    fn light_sample(
        &self,
        cx: &mut Round,
        v: Surface,
        (ls, excluded): (&LightSample, Excluded),
        shadows: bool,
        select: f32,
    ) -> Option<(Vec3, bool)> {
        let (f, bsdf_pdf, test) = self.unoccluded(cx, v, (ls.wi, excluded), ls.distance, shadows)?;
        let light_pdf = select * ls.pdf;
        let w = if ls.delta {
            1.0
        } else {
            power_heuristic(light_pdf, bsdf_pdf)
        };
        Some((f * ls.radiance * (w / light_pdf), test))
    }

    /// `f·|cos|` and the BSDF pdf towards `wi`, or `None` when it is black or blocked;
    /// with only opaque occluders in the scene the shadow test is left to the caller (the
    /// flag: true when it must still trace [`PathTracer::shadow_ray`]).
    fn unoccluded(
        &self,
        cx: &mut Round,
        v: Surface,
        (wi, excluded): (Vec3, Excluded),
        dist: f32,
        shadows: bool,
    ) -> Option<(Vec3, f32, bool)> {
        let ScalarVertex { ng, frame, wo_l, .. } = *v.at;
        let wi_l = frame.to_local(wi);
        // Shading and geometric normals must agree on the side of `wi`.
        if (wi_l.z > 0.0) != (wi.dot(ng) > 0.0) {
            return None;
        }
        let (f, pdf) = if excluded.any() {
            v.bsdf.eval_excluding(wo_l, wi_l, excluded)
        } else {
            v.bsdf.eval(wo_l, wi_l)
        };
        let fc = f * wi_l.z.abs();
        if fc.max_element() <= 0.0 {
            return None;
        }
        if !shadows {
            return Some((fc, pdf, false));
        }
        cx.stats.rays += 1;
        if !self.any_transparent {
            return Some((fc, pdf, true));
        }
        let t = self.transmittance(cx.scene, self.shadow_ray(v.si, wi, dist), cx.stats);
        (t.max_element() > 0.0).then_some((fc * t, pdf, false))
    }

    /// The shadow ray from `from` towards the light point at distance `dist` along `wi`.
    fn shadow_ray(&self, from: &SurfaceInteraction, wi: Vec3, dist: f32) -> Ray {
        shadow_ray_to(from.p, from.ng, wi, dist).at_time(from.time)
    }

    /// What passes along the shadow ray `ray`: 0 behind an opaque surface, the
    /// Transparent colour through transparent ones.
    fn transmittance(&self, scene: &Scene, mut ray: Ray, stats: &mut RayStats) -> Vec3 {
        let mut remaining = ray.t_max;
        let wi = ray.dir;
        let mut t = Vec3::ONE;
        for _ in 0..SHADOW_TRANSPARENT_HITS {
            let Some(hit) = scene.intersect(&ray, &mut stats.traversal) else {
                return t;
            };
            let si = scene.surface(&ray, hit);
            let m = &scene.materials[si.material as usize];
            let pass = match m.graph.is_some() {
                true => graph_transparency(scene, &si, -wi, hit.t),
                false => transparency(m, si.front_face, None),
            };
            t *= pass;
            if t.max_element() <= 0.0 {
                return Vec3::ZERO;
            }
            remaining -= hit.t;
            ray = si.spawn_segment(wi, remaining);
        }
        Vec3::ZERO
    }
}

/// What a surface lets straight through: its Transparent lobes' weight (with `lobes`, a
/// graph's lobes at the point, in place of the material's).
fn transparency(m: &crate::material::Material, front_face: bool, lobes: Option<&[LobeDesc]>) -> Vec3 {
    let ctx = ShadingContext {
        mu_o: 1.0,
        front_face,
        alpha_min: 0.0,
        texture: None,
        lobes,
        ..Default::default()
    };
    shade(m, &ctx)
        .bsdf
        .lobes()
        .iter()
        .filter(|l| l.closure == crate::material::bsdf::Closure::Transparent)
        .map(|l| l.weight)
        .sum()
}

/// [`transparency`] of a material with a graph, which a shadow ray evaluates at the point it
/// crosses (out of line: its lobes buffer is filled only for such materials).
#[inline(never)]
fn graph_transparency(scene: &Scene, si: &SurfaceInteraction, wo: Vec3, length: f32) -> Vec3 {
    let m = &scene.materials[si.material as usize];
    let path = PathInfo {
        flags: PathInfo::SHADOW,
        ray_length: length,
        ..PathInfo::default()
    };
    let at = || shading_point(si, wo, path, m.point_needs(), scene.hit_space(si));
    let mut lobes = GraphLobes::default();
    m.graph_lobes(at, &scene.images, &mut lobes);
    transparency(m, si.front_face, Some(lobes.lobes()))
}

/// Next-event estimation's sample of the world, placed by `u`: a direction from its
/// importance map, at infinity.
fn world_sample(scene: &Scene, u: Vec2) -> Option<LightSample> {
    let (wi, pdf) = scene.world.sample(u)?;
    let radiance = scene.world_light(wi);
    (radiance != Vec3::ZERO).then_some(LightSample {
        wi,
        distance: f32::INFINITY,
        radiance,
        pdf,
        delta: false,
    })
}

/// A point light without a cone as [`LightChoice::points`] gives it.
fn spotless_point(l: &crate::light::SceneLight) -> Option<PointLight> {
    match l.emitter {
        crate::light::Emitter::Point {
            position,
            intensity,
            spot: None,
        } => Some(PointLight {
            position,
            intensity,
            casts: l.cast_shadows,
        }),
        _ => None,
    }
}

/// Half the diagonal of the scene's bounds (for the sun's share of light selection).
fn scene_radius(scene: &Scene) -> f32 {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for o in scene.objects() {
        let b = o.world_bounds();
        lo = lo.min(b.min);
        hi = hi.max(b.max);
    }
    for m in scene.meshes() {
        let b = m.world_bounds();
        lo = lo.min(b.min);
        hi = hi.max(b.max);
    }
    if lo.x > hi.x {
        return 1.0;
    }
    (0.5 * (hi - lo).length()).clamp(1e-3, 1e6)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{self, BuildOptions};

    /// Picking by importance chooses each light as often as the probability it reports (the
    /// one BSDF-hit MIS weights use), and never one behind the surface.
    #[test]
    fn local_pick_frequencies_match_its_pdf() {
        let text = "FORMAT raytracer 1\nCAMERAS 1\nname Cam\nlocation 0 -5 0\ngaze 0 1 0\nup 0 0 1\nfocal 50\n\
            sensor 36 24\nresolution 8 8\nclip_start 0.1\nclip_end 100\nLIGHTS 3\n\
            name A\nlocation 0 0 1\nintensity 10\nlight_type POINT\n\
            name B\nlocation 3 0 2\nintensity 40\nlight_type POINT\nshadow_soft_size 0.5\n\
            name C\nlocation 0 0 -1\nintensity 100\nlight_type POINT\n";
        let parsed = scene::parse_str(text, std::path::Path::new("t.txt")).unwrap();
        let scene = Scene::build(&parsed.desc, BuildOptions::default()).unwrap();
        let tracer = PathTracer::new(&scene);
        let at = Shaded {
            p: Vec3::ZERO,
            n: Some(Vec3::Z),
        };
        let n = 100_000;
        let mut counts = [0u32; 3];
        for k in 0..n {
            let (i, p) = tracer.pick_local(&scene, at, (k as f32 + 0.5) / n as f32).unwrap();
            assert!((p - tracer.selection_pdf(&scene, i, at)).abs() < 1e-6);
            counts[i] += 1;
        }
        assert_eq!(counts[2], 0, "light C is below the surface");
        for (i, &count) in counts.iter().enumerate().take(2) {
            let freq = count as f32 / n as f32;
            assert!((freq - tracer.selection_pdf(&scene, i, at)).abs() < 1e-3, "{i}: {freq}");
        }
        // Seen from a surface that also transmits, C counts too.
        let both = Shaded { n: None, ..at };
        assert!(tracer.selection_pdf(&scene, 2, both) > 0.0);
    }
}
