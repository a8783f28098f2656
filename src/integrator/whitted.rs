//! The Whitted integrator of the course report: Blinn-Phong direct light with shadows,
//! mirror reflection and refraction, ray trees walked level by level with their hits shaded
//! in lanes, Russian roulette below a weight.

use super::shadows::ShadowQueue;
use super::{CameraRays, RayStats, Transparency};
use crate::accel::{CoherentScratch, Hit};
use crate::light::{IncidentLanes, SceneLight};
use crate::material::bsdf::{fresnel_dielectric, reflect, refract};
use crate::material::nodes::PathInfo;
use crate::material::Material;
use crate::math::{fast, offset_ray_origin, ray_offset, Ray, Vec3};
use crate::sampling::sampler::hash_to_unit;
use crate::scene::Scene;
use crate::shape::SurfaceInteraction;
use std::f32::consts::PI;

/// Whitted-style recursive ray tracing with the report's composite BRDF: Lambertian
/// diffuse plus normalised Blinn-Phong specular per light, an ambient term from the world,
/// emission, and mirror reflection and refraction blended as
/// `w_local·L_local + k_r·L_reflected + k_t·L_refracted` with `w_local = 1 − k_r − k_t`.
/// Transmission is split by exact dielectric Fresnel.
#[derive(Clone, Debug)]
pub struct Whitted {
    max_depth: u32,
    /// Reflected and refracted rays whose weight in their pixel is below this go on by
    /// Russian roulette ([`Whitted::roulette`]).
    min_weight: f32,
    /// What rays that leave the scene meet when it is the same for all (else the world is
    /// evaluated along each).
    background: Option<Vec3>,
    /// Light of a uniform world on an unoccluded diffuse surface is `albedo × world`;
    /// with a black world the file's ambient colours stand in for it (in
    /// [`Coefficients::glow`]).
    world_ambient: Option<Vec3>,
    /// Shadow rays can skip the loop through transparent occluders when there are none.
    any_transparent: bool,
    /// Some material has a colour texture: the records and albedos of a level are then
    /// made before its hits are gathered, each in one loop over all of them (see
    /// [`Whitted::li_batch`]).
    textured: bool,
    /// What shading reads of each material, by material index.
    coefficients: Vec<Coefficients>,
    /// Some material may be a holdout.
    holdouts: bool,
}

/// The constants of one material's shading, found once per scene rather than at every hit.
#[derive(Clone, Copy, Debug)]
struct Coefficients {
    /// The Lambertian weight (the term is `diffuse_weight · albedo / π`).
    diffuse_weight: f32,
    /// The Blinn-Phong factor `specular_weight · specular · (s + 8)/(8π)` of `(n·h)^s`.
    ks: Vec3,
    shininess: f32,
    /// k_r and k_t.
    reflectivity: f32,
    transparency: f32,
    /// Emission, plus the file's ambient term when the world is black (the part of the
    /// local light that does not depend on the albedo).
    glow: Vec3,
    /// The diffuse colour, and whether it is the albedo everywhere and nothing else of
    /// the material needs a full surface record (no texture, no bump map, opaque).
    diffuse: Vec3,
    plain: bool,
}

impl Coefficients {
    fn new(m: &Material, world_ambient: Option<Vec3>, ambient_light: Vec3) -> Self {
        Coefficients {
            diffuse_weight: m.diffuse_weight,
            ks: m.specular_weight * m.specular * ((m.shininess + 8.0) / (8.0 * PI)),
            shininess: m.shininess,
            reflectivity: m.reflectivity,
            transparency: m.transparency,
            glow: match world_ambient {
                Some(_) => m.emission,
                None => m.emission + m.ambient * ambient_light,
            },
            diffuse: m.diffuse,
            plain: m.texture.is_none() && m.graph.is_none() && m.bump.is_none() && m.transparency <= 0.0,
        }
    }
}

/// A segment of the ray tree: the pixel (index into the batch) it adds to and its weight
/// there, the product of the reflection and transmission weights above it.
#[derive(Clone, Copy, Debug)]
struct Segment {
    pixel: u32,
    weight: f32,
}

/// The segments of one level of the ray tree and their rays.
#[derive(Clone, Debug, Default)]
struct Level {
    segments: Vec<Segment>,
    rays: Vec<Ray>,
}

impl Level {
    fn clear(&mut self) {
        self.segments.clear();
        self.rays.clear();
    }

    fn push(&mut self, segment: Segment, ray: Ray) {
        self.segments.push(segment);
        self.rays.push(ray);
    }
}

/// The buffers of [`Whitted::li_batch`], kept by the caller from tile to tile.
#[derive(Clone, Debug, Default)]
pub struct WhittedBatch {
    level: Level,
    next: Level,
    hits: Vec<Option<Hit>>,
    /// The surface records of the level's hits, in order (one slot for each, written
    /// for the hits that need a full record, see [`Whitted::gather`]; the rest hold older
    /// ones), and in a textured scene their albedos.
    surfaces: Vec<SurfaceInteraction>,
    albedos: Vec<Vec3>,
    /// The indices of the level's segments that hit something, in order (those of its
    /// surface records).
    hit_segments: Vec<u32>,
    lanes: HitLanes,
    lights: LightQueues,
    scratch: CoherentScratch,
}

impl WhittedBatch {
    /// A textured scene's surface records and albedos of the level's `count` hits, in the
    /// order of the hits. All records first: one short loop whose iterations overlap, each
    /// record written in place (see `Accel::surface_for`). Then the albedos: a texture
    /// larger than the cache misses on most lookups, and in a loop of their own the lookups
    /// of many hits wait for memory together (groups of eight were slower: bench/RESULTS.md).
    fn records(&mut self, scene: &Scene, count: usize) {
        let hits = self.level.rays.iter().zip(&self.hits);
        let hits = hits.filter_map(|(ray, hit)| hit.map(|hit| (ray, hit)));
        for ((ray, hit), slot) in hits.zip(&mut self.surfaces) {
            scene.surface_into(ray, hit, slot);
        }
        self.albedos.clear();
        self.albedos.extend(self.surfaces[..count].iter().map(|si| {
            let m = &scene.materials[si.material as usize];
            m.base_color(si, &scene.images, scene.hit_space(si))
        }));
    }
}

/// What [`Whitted::light_group`] writes to: each light's shadow rays, and the terms of the
/// lights it computes together.
#[derive(Clone, Debug, Default)]
struct LightQueues {
    shadows: Vec<ShadowQueue>,
    /// Kept here and overwritten: a fresh array was zeroed for every group of points (a
    /// `memset` of 1.5 KB for slots a two-light scene never reads; bench/RESULTS.md).
    terms: [LightTerms; LIGHTS_AT_ONCE],
}

// Hits per [`LitLanes`] group.
use crate::math::lanes::{get, Lanes3, LANES};

/// Up to [`LANES`] hits of one level, with what shading and the light loop need of each
/// as component arrays, so that those loops run over all of them at once. One group is
/// refilled without being cleared: lanes past `len` hold old points, which the loops
/// compute and ignore.
#[derive(Clone, Copy, Debug, Default)]
struct LitLanes {
    p: Lanes3,
    /// The shading normal and the geometric one, both on the side the ray arrived from.
    n: Lanes3,
    ng: Lanes3,
    wo: Lanes3,
    /// The Lambertian term `diffuse_weight · albedo / π`, and the Blinn-Phong factor
    /// `specular_weight · specular · (s + 8)/(8π)` of `(n·h)^s`.
    kd: Lanes3,
    ks: Lanes3,
    shininess: [f32; LANES],
    /// The weight of the point's local light in its pixel (0: no light is computed for
    /// it), which pixel, and the point's surface record (an index into the level's).
    weight: [f32; LANES],
    pixel: [u32; LANES],
    surface: [u32; LANES],
    /// What its shadow rays need of the record: [`ray_offset`] of the point, and the time.
    offset: [f32; LANES],
    time: [f32; LANES],
    len: usize,
}

/// Up to [`LANES`] consecutive hits of a level: their segments' indices, and the index of
/// the first one's surface record (the others follow it).
#[derive(Clone, Copy, Debug)]
struct HitGroup<'a> {
    segments: &'a [u32],
    first: usize,
}

/// What [`Whitted::shade`] works with besides its [`LitLanes`]: each hit's material
/// weights and local light, and its mirror ray (origin, direction, the weight it is traced
/// with and whether it is traced at all, see [`Whitted::roulette`]). Kept from group to
/// group and overwritten, like the group.
#[derive(Clone, Copy, Debug, Default)]
struct ShadeLanes {
    /// +1 where the ray arrived on the outward side, −1 elsewhere.
    sign: [f32; LANES],
    /// The segment's weight in its pixel, k_r, k_t and the Lambertian weight.
    weight: [f32; LANES],
    kr: [f32; LANES],
    kt: [f32; LANES],
    diffuse_weight: [f32; LANES],
    albedo: Lanes3,
    /// [`Coefficients::glow`], then the local light the hit adds to its pixel.
    glow: Lanes3,
    local: Lanes3,
    origin: Lanes3,
    dir: Lanes3,
    mirror_weight: [f32; LANES],
    mirror_kept: [bool; LANES],
}

/// A group of hits in lanes: what the light loop reads ([`LitLanes`]) and what only
/// shading does ([`ShadeLanes`]).
#[derive(Clone, Copy, Debug, Default)]
struct HitLanes {
    lit: LitLanes,
    shade: ShadeLanes,
}

/// Where a hit goes in a group: its lane, its segment of the level, and its surface record
/// (its index among the level's hits).
#[derive(Clone, Copy, Debug)]
struct Slot {
    lane: usize,
    segment: u32,
    record: usize,
}

/// A hit as a lane takes it: the point, the geometric and shading normals (outward), the
/// side the ray met, the material and the albedo.
#[derive(Clone, Copy, Debug)]
struct LaneInput {
    p: Vec3,
    ng: Vec3,
    ns: Vec3,
    front_face: bool,
    material: u32,
    albedo: Vec3,
}

/// Lights whose terms on a [`LitLanes`] group are computed together.
const LIGHTS_AT_ONCE: usize = 4;

/// What one light gives the points of a [`LitLanes`] group before shadows: the light
/// arriving at each, whether it can arrive at all, and its Blinn-Phong term.
#[derive(Clone, Copy, Debug)]
struct LightTerms {
    incident: IncidentLanes<LANES>,
    lit: [bool; LANES],
    term: Lanes3,
}

impl Default for LightTerms {
    fn default() -> Self {
        LightTerms {
            incident: IncidentLanes::default(),
            lit: [false; LANES],
            term: [[0.0; LANES]; 3],
        }
    }
}

/// The terms of `light` on every lane of `lanes` (stale lanes included), written over all
/// of `r`: straight-line vector code with no branch, written component by component so
/// that it vectorises across the lanes (see [`crate::light::Light::incident_lanes`]).
/// The lit flags and terms are built in local arrays and stored at the end: written into
/// `r` lane by lane, beside the `r.incident` they read, the loop stayed scalar.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // lane `i` of several arrays at once
fn light_terms(light: &SceneLight, lanes: &LitLanes, r: &mut LightTerms) {
    light.light.incident_lanes_into(&lanes.p, &mut r.incident);
    let inc = &r.incident;
    let (mut lit, mut term) = ([false; LANES], [[0.0; LANES]; 3]);
    let dot = |a: &Lanes3, b: &Lanes3, i: usize| a[0][i] * b[0][i] + a[1][i] * b[1][i] + a[2][i] * b[2][i];
    for i in 0..LANES {
        let cos = dot(&lanes.n, &inc.wi, i);
        // Light from below the geometric surface cannot arrive, whatever the bump says.
        lit[i] = inc.lit[i] && cos > 0.0 && dot(&lanes.ng, &inc.wi, i) > 0.0 && lanes.weight[i] > 0.0;
        // `(n·h)^s` with `h` the unit half vector, as `((n·h')² / |h'|²)^(s/2)` of the
        // unnormalised one: no square root in the chain.
        let half = [0, 1, 2].map(|k| inc.wi[k][i] + lanes.wo[k][i]);
        let cos_h = (lanes.n[0][i] * half[0] + lanes.n[1][i] * half[1] + lanes.n[2][i] * half[2]).max(0.0);
        let len2 = half[0] * half[0] + half[1] * half[1] + half[2] * half[2];
        let specular = fast::pow(cos_h * cos_h / len2, 0.5 * lanes.shininess[i]);
        let scale = cos * lanes.weight[i];
        for k in 0..3 {
            term[k][i] = (lanes.kd[k][i] + lanes.ks[k][i] * specular) * inc.irradiance[k][i] * scale;
        }
    }
    (r.lit, r.term) = (lit, term);
}

/// The shadow ray towards a light in direction `wi` at `distance` from a surface point,
/// whose origin `origin` is the point moved off the surface by `offset`: it stops just
/// short of the light, so a light on a surface is not shadowed by it.
#[inline]
fn shadow_segment(origin: Vec3, offset: f32, wi: Vec3, distance: f32, time: f32) -> Ray {
    Ray {
        origin,
        dir: wi,
        t_max: distance * (1.0 - 1e-4) - offset,
        time,
    }
}

/// Shadow rays pass through at most this many transparent surfaces.
const MAX_TRANSPARENT_HITS: u32 = 16;

/// `Whitted::min_weight` by default: one step of an 8-bit display (POV-Ray's
/// `adc_bailout`, which cuts such rays off; here they play roulette, which keeps the image
/// unbiased). Deep rays of the course scenes weigh less (Test2's second reflections
/// 0.0036), and the roulette leaves most of them untraced (the saving: bench/RESULTS.md).
/// `tests/whitted_roulette.rs` measures what it changes in the image.
pub const DEFAULT_MIN_WEIGHT: f32 = 1.0 / 255.0;

impl Whitted {
    pub fn new(scene: &Scene, max_depth: u32) -> Self {
        let bg = scene.background();
        let world_ambient = (bg.max_element() > 0.0).then_some(bg);
        let ambient_light = scene.settings.ambient_light;
        Whitted {
            max_depth,
            min_weight: DEFAULT_MIN_WEIGHT,
            background: scene.world.constant(),
            world_ambient,
            any_transparent: scene.materials.iter().any(|m| m.transparency > 0.0),
            textured: scene.materials.iter().any(|m| m.texture.is_some()),
            coefficients: (scene.materials.iter())
                .map(|m| Coefficients::new(m, world_ambient, ambient_light))
                .collect(),
            holdouts: scene.has_holdout(),
        }
    }

    /// The same with Russian roulette for rays of weight below `min_weight` (0 traces the
    /// whole tree down to the maximum depth).
    pub fn with_min_weight(self, min_weight: f32) -> Self {
        Whitted { min_weight, ..self }
    }

    /// What [`Whitted::li_batch`] adds for a camera ray that meets nothing, when it is the
    /// same for all: the background (at the camera ray's weight of 1, which leaves it as it
    /// is).
    pub fn camera_miss(&self) -> Option<Vec3> {
        self.background
    }

    /// The radiance along one ray (tools and tests; the renderer traces whole tiles with
    /// [`Whitted::li_batch`]).
    pub fn li(&self, scene: &Scene, ray: &Ray, stats: &mut RayStats) -> Vec3 {
        let hit = scene.intersect(ray, &mut stats.traversal);
        let mut l = [Vec3::ZERO];
        let camera = CameraRays {
            rays: &mut vec![*ray],
            hits: &mut vec![hit],
        };
        let work = &mut WhittedBatch::default();
        self.li_batch(scene, camera, &mut l, Transparency::none(), work, stats);
        l[0]
    }

    /// Adds to `out[i]` the radiance along the camera ray `i` of `camera`, and to
    /// `alpha.out[i]` its transparency. Its buffers are taken over as the first level's,
    /// not copied.
    ///
    /// The ray tree is walked level by level rather than depth first: every radiance term
    /// is a product of weights down the tree, so the terms can be summed in any order.
    /// That lets each level's reflected and refracted rays, and its shadow rays towards
    /// each light, be traced together by the coherent queries of the scene.
    pub fn li_batch(
        &self,
        scene: &Scene,
        camera: CameraRays,
        out: &mut [Vec3],
        mut alpha: Transparency,
        work: &mut WhittedBatch,
        stats: &mut RayStats,
    ) {
        work.next.clear();
        std::mem::swap(&mut work.next.rays, camera.rays);
        let first = (0..work.next.rays.len() as u32).map(|pixel| Segment { pixel, weight: 1.0 });
        work.next.segments.extend(first);
        std::mem::swap(&mut work.hits, camera.hits);
        work.lights
            .shadows
            .resize_with(scene.lights.len(), ShadowQueue::default);
        for depth in 0..=self.max_depth {
            if work.next.segments.is_empty() {
                break;
            }
            std::mem::swap(&mut work.level, &mut work.next);
            work.next.clear();
            if depth > 0 {
                scene.intersect_coherent(
                    &work.level.rays,
                    &mut work.hits,
                    &mut work.scratch,
                    &mut stats.traversal,
                );
            }
            // The segments that hit something, whose records follow in this order.
            work.hit_segments.clear();
            let hit_segments = (work.hits.iter().enumerate()).filter(|(_, h)| h.is_some());
            work.hit_segments.extend(hit_segments.map(|(k, _)| k as u32));
            let count = work.hit_segments.len();
            stats.rays += work.level.segments.len() as u64;
            stats.hits += count as u64;
            if work.surfaces.len() < count {
                work.surfaces.resize(count, SurfaceInteraction::EMPTY);
            }
            if self.textured {
                work.records(scene, count);
            }
            work.lights.shadows.iter_mut().for_each(ShadowQueue::clear);
            if depth == 0 && self.holdouts {
                self.hold_out(scene, &mut work.level, &work.hits, &mut alpha);
            }
            let level = &work.level;
            self.misses(scene, (level, depth), &work.hits, out, &mut alpha);
            // The hits in groups of [`LANES`]: each is gathered and shaded, then every light
            // shines on it before the next one starts. The group stays in the L1 cache, and
            // the shadow rays still reach each light's queue in the order of the points.
            let lanes = &mut work.lanes;
            for (c, ks) in work.hit_segments.chunks(LANES).enumerate() {
                let hits = HitGroup {
                    segments: ks,
                    first: c * LANES,
                };
                if self.textured {
                    self.gather_records(scene, level, hits, &work.surfaces, &work.albedos, lanes);
                } else {
                    self.gather(scene, level, &work.hits, hits, &mut work.surfaces, lanes);
                }
                self.shade(scene, depth, &work.surfaces, out, lanes, &mut work.next);
                if !scene.lights.is_empty() {
                    self.light_group(scene, &lanes.lit, &work.surfaces, out, &mut work.lights, stats);
                }
            }
            for shadows in &mut work.lights.shadows {
                shadows.resolve(scene, out, &mut work.scratch, stats);
            }
        }
    }

    /// What the segments of `level` that meet nothing add: the background, or with
    /// `transparent` (camera rays on a transparent film) their weight to the transparency.
    fn misses(
        &self,
        scene: &Scene,
        (level, depth): (&Level, u32),
        hits: &[Option<Hit>],
        out: &mut [Vec3],
        alpha: &mut Transparency,
    ) {
        let transparent = depth == 0 && alpha.world;
        // The world's Light Path reads camera rays first, then mirror-like bounces.
        let path = PathInfo {
            flags: if depth == 0 {
                PathInfo::CAMERA
            } else {
                PathInfo::GLOSSY | PathInfo::REFLECT | PathInfo::SINGULAR
            },
            ray_length: f32::MAX,
            depth: depth.min(u16::MAX as u32) as u16,
            ..PathInfo::default()
        };
        for ((seg, hit), ray) in level.segments.iter().zip(hits).zip(&level.rays) {
            match hit {
                Some(_) => {}
                None if transparent => alpha.add(seg.pixel, seg.weight),
                None => {
                    let world = self.background.unwrap_or_else(|| scene.world_radiance(ray.dir, path));
                    out[seg.pixel as usize] += seg.weight * world
                }
            }
        }
    }

    /// The camera rays of `level` that meet a holdout: its weight (the material's
    /// [`Material::holdout_at_rest`], Whitted's summary of the surface) is transparent, and
    /// the rest of the ray's weight is shaded.
    #[cold]
    fn hold_out(&self, scene: &Scene, level: &mut Level, hits: &[Option<Hit>], alpha: &mut Transparency) {
        for ((seg, ray), hit) in level.segments.iter_mut().zip(&level.rays).zip(hits) {
            let Some(hit) = *hit else { continue };
            let m = &scene.materials[scene.surface(ray, hit).material as usize];
            let h = m.holdout_at_rest();
            if h != 0.0 {
                alpha.add(seg.pixel, h * seg.weight);
                seg.weight *= 1.0 - h;
            }
        }
    }

    /// Gathers the hits `hits` of `level` (rays and closest hits) into `lanes`, as they
    /// are, for [`Whitted::shade`]: the commonest hits (a plain point, see
    /// [`Scene::plain_point`], of a [`Coefficients::plain`] material) straight from the
    /// hit, every other one through its full surface record, written to `surfaces` at its
    /// index in the level. Only refraction and shadow rays through transparent surfaces
    /// read the records later, and neither meets a plain hit: with transparent materials
    /// in the scene, every hit gets a record.
    fn gather(
        &self,
        scene: &Scene,
        level: &Level,
        found: &[Option<Hit>],
        hits: HitGroup,
        surfaces: &mut [SurfaceInteraction],
        lanes: &mut HitLanes,
    ) {
        // The lanes whose hits get a full record.
        let mut full = 0u32;
        for (i, &k) in hits.segments.iter().enumerate() {
            let s = hits.first + i;
            let at = Slot {
                lane: i,
                segment: k,
                record: s,
            };
            let (ray, Some(hit)) = (&level.rays[k as usize], found[k as usize]) else {
                continue;
            };
            let plain = scene
                .plain_point(ray, hit)
                .filter(|&(_, _, m)| !self.any_transparent && self.coefficients[m as usize].plain);
            match plain {
                // What `Accel::surface_for` and `Material::base_color` give it.
                Some((p, ng, m)) => {
                    let hit = LaneInput {
                        p,
                        ng,
                        ns: ng,
                        front_face: ray.dir.dot(ng) < 0.0,
                        material: m,
                        albedo: self.coefficients[m as usize].diffuse,
                    };
                    self.lane(lanes, level, at, hit);
                }
                None => {
                    scene.surface_into(ray, hit, &mut surfaces[s]);
                    full |= 1 << i;
                }
            }
        }
        // Then the records' albedos, in a loop of their own: a texture larger than the
        // cache misses on most lookups, and here the lookups of the group wait together.
        while full != 0 {
            let i = full.trailing_zeros() as usize;
            full &= full - 1;
            let at = Slot {
                lane: i,
                segment: hits.segments[i],
                record: hits.first + i,
            };
            let si = &surfaces[at.record];
            let m = &scene.materials[si.material as usize];
            let albedo = m.base_color(si, &scene.images, scene.hit_space(si));
            self.record_lane(scene, lanes, level, at, si, albedo);
        }
        lanes.lit.len = hits.segments.len();
    }

    /// [`Whitted::gather`] of hits whose records and albedos are ready in `records`.
    fn gather_records(
        &self,
        scene: &Scene,
        level: &Level,
        hits: HitGroup,
        surfaces: &[SurfaceInteraction],
        albedos: &[Vec3],
        lanes: &mut HitLanes,
    ) {
        for (i, &k) in hits.segments.iter().enumerate() {
            let at = Slot {
                lane: i,
                segment: k,
                record: hits.first + i,
            };
            self.record_lane(scene, lanes, level, at, &surfaces[at.record], albedos[at.record]);
        }
        lanes.lit.len = hits.segments.len();
    }

    /// [`Whitted::lane`] of a hit with its full surface record and albedo (its shading
    /// normal after any bump map).
    #[inline(always)]
    fn record_lane(
        &self,
        scene: &Scene,
        lanes: &mut HitLanes,
        level: &Level,
        at: Slot,
        si: &SurfaceInteraction,
        albedo: Vec3,
    ) {
        let ns = scene.materials[si.material as usize].shading_normal(si, &scene.images);
        let hit = LaneInput {
            p: si.p,
            ng: si.ng,
            ns,
            front_face: si.front_face,
            material: si.material,
            albedo,
        };
        self.lane(lanes, level, at, hit);
    }

    /// Writes the lane `at.lane` of `lanes`: the hit `hit` of segment `at.segment` of
    /// `level`, whose surface record is `at.record`.
    #[inline(always)]
    fn lane(&self, lanes: &mut HitLanes, level: &Level, at: Slot, hit: LaneInput) {
        let LaneInput {
            p,
            ng,
            ns,
            front_face,
            material,
            albedo,
        } = hit;
        let (g, h, i, k, s) = (
            &mut lanes.lit,
            &mut lanes.shade,
            at.lane,
            at.segment as usize,
            at.record,
        );
        let (c, dir) = (&self.coefficients[material as usize], level.rays[k].dir);
        for j in 0..3 {
            g.p[j][i] = p[j];
            g.n[j][i] = ns[j];
            g.ng[j][i] = ng[j];
            g.wo[j][i] = dir[j];
            g.ks[j][i] = c.ks[j];
            h.albedo[j][i] = albedo[j];
            h.glow[j][i] = c.glow[j];
        }
        h.sign[i] = if front_face { 1.0 } else { -1.0 };
        h.weight[i] = level.segments[k].weight;
        (h.kr[i], h.kt[i], h.diffuse_weight[i]) = (c.reflectivity, c.transparency, c.diffuse_weight);
        g.shininess[i] = c.shininess;
        g.pixel[i] = level.segments[k].pixel;
        g.surface[i] = s as u32;
        g.time[i] = level.rays[k].time;
    }

    /// Shades a group of hits gathered in `lanes` (the full surface records in
    /// `surfaces`): adds emission and ambient light to `out`, makes `lanes.lit` the points
    /// for the light loop, and queues their reflected and refracted rays in `next`. The
    /// arithmetic runs over all [`LANES`] at once; only what varies from hit to hit in kind
    /// (refraction, which rays survive) is decided one by one.
    #[allow(clippy::needless_range_loop)] // lane `i` of several arrays at once
    fn shade(
        &self,
        scene: &Scene,
        depth: u32,
        surfaces: &[SurfaceInteraction],
        out: &mut [Vec3],
        lanes: &mut HitLanes,
        next: &mut Level,
    ) {
        let (g, h) = (&mut lanes.lit, &mut lanes.shade);
        let n = g.len;
        // The lanes: the side the ray arrived on, the weights, the local light and the
        // mirror ray.
        let world = self.world_ambient.unwrap_or(Vec3::ZERO);
        for i in 0..LANES {
            let ng_raw = [0, 1, 2].map(|j| g.ng[j][i]);
            let w = h.weight[i] * (1.0 - h.kr[i] - h.kt[i]).max(0.0);
            g.weight[i] = w;
            for j in 0..3 {
                g.n[j][i] *= h.sign[i];
                g.ng[j][i] *= h.sign[i];
                g.wo[j][i] = -g.wo[j][i];
                g.kd[j][i] = h.diffuse_weight[i] * h.albedo[j][i] / PI;
                h.local[j][i] = w * (h.glow[j][i] + h.albedo[j][i] * world[j]);
            }
            let p = get(&g.p, i);
            g.offset[i] = ray_offset(p);
            // The mirror ray as `SurfaceInteraction::spawn_ray` makes it.
            let dir = reflect(get(&g.wo, i), get(&g.n, i));
            let origin = offset_ray_origin(p, Vec3::from(ng_raw), dir);
            for j in 0..3 {
                (h.origin[j][i], h.dir[j][i]) = (origin[j], dir[j]);
            }
            let w = h.weight[i] * h.kr[i];
            (h.mirror_weight[i], h.mirror_kept[i]) = self.roulette_lane(w, origin.to_array(), dir.to_array());
        }
        let secondary = depth < self.max_depth;
        for i in 0..n {
            let pixel = g.pixel[i];
            out[pixel as usize] += get(&h.local, i);
            if !secondary || h.kr[i] + h.kt[i] <= 0.0 {
                continue;
            }
            if h.kt[i] > 0.0 {
                let si = &surfaces[g.surface[i] as usize];
                let (n, wo) = (get(&g.n, i), get(&g.wo, i));
                let seg = Segment {
                    pixel,
                    weight: h.weight[i],
                };
                self.transmit(scene, si, seg, n, wo, next);
            } else if h.mirror_kept[i] {
                let ray = Ray {
                    origin: get(&h.origin, i),
                    dir: get(&h.dir, i),
                    t_max: f32::INFINITY,
                    time: g.time[i],
                };
                next.push(
                    Segment {
                        pixel,
                        weight: h.mirror_weight[i],
                    },
                    ray,
                );
            }
        }
    }

    /// The secondary rays of a transparent hit `si` of the segment `seg`, with shading
    /// normal `n` and outgoing direction `wo` on the arriving side: transmission splits by
    /// Fresnel, and what the interface reflects joins the mirror term.
    fn transmit(&self, scene: &Scene, si: &SurfaceInteraction, seg: Segment, n: Vec3, wo: Vec3, next: &mut Level) {
        let Segment { pixel, weight } = seg;
        let m = &scene.materials[si.material as usize];
        let (kr, kt) = (m.reflectivity, m.transparency);
        let eta = if si.front_face { m.ior } else { 1.0 / m.ior };
        let f = fresnel_dielectric(wo.dot(n), eta);
        let refl_w = kr + kt * f;
        if refl_w > 0.0 {
            self.spawn(si, pixel, weight * refl_w, reflect(wo, n), next);
        }
        if let Some(d) = refract(wo, n, eta) {
            self.spawn(si, pixel, weight * (kt * (1.0 - f)), d, next);
        }
    }

    /// Queues the ray from `si` along `dir`, of weight `weight` in pixel `pixel`, unless
    /// the roulette ends it.
    #[inline(always)]
    fn spawn(&self, si: &SurfaceInteraction, pixel: u32, weight: f32, dir: Vec3, next: &mut Level) {
        let ray = si.spawn_ray(dir);
        if let Some(weight) = self.roulette(weight, &ray) {
            next.push(Segment { pixel, weight }, ray);
        }
    }

    /// The weight `ray`, of weight `w` in its pixel, is traced with, if at all: `w` itself
    /// at or above [`Whitted::min_weight`]; below it, Russian roulette keeps it with
    /// probability `w / min_weight` at weight `min_weight`, so that its expected weight
    /// is still `w`. The choice is a hash of the ray, which depends only on its pixel
    /// and sample: the same on any thread.
    fn roulette(&self, w: f32, ray: &Ray) -> Option<f32> {
        let (weight, kept) = self.roulette_lane(w, ray.origin.to_array(), ray.dir.to_array());
        kept.then_some(weight)
    }

    /// [`Whitted::roulette`] as a weight and whether the ray is traced, with selects
    /// rather than branches, for loops over lanes.
    #[inline(always)]
    fn roulette_lane(&self, w: f32, origin: [f32; 3], dir: [f32; 3]) -> (f32, bool) {
        let [ox, oy, oz] = origin.map(f32::to_bits);
        let [dx, dy, dz] = dir.map(f32::to_bits);
        let u = hash_to_unit(&[ox, oy, oz, dx, dy, dz]);
        let heavy = w >= self.min_weight;
        let kept = if heavy { w > 0.0 } else { u * self.min_weight < w };
        (if heavy { w } else { self.min_weight }, kept)
    }

    /// Every light on the points `lanes`, each light's shadow rays queued in its own of
    /// `queues.shadows`. The lights' terms are computed [`LIGHTS_AT_ONCE`] at a time before
    /// any of them is queued: each light's term is one long chain of dependent vector steps
    /// (a square root, three divisions, a `pow`), and the chains of different lights
    /// overlap only when no branchy queueing loop stands between them.
    fn light_group(
        &self,
        scene: &Scene,
        lanes: &LitLanes,
        surfaces: &[SurfaceInteraction],
        out: &mut [Vec3],
        queues: &mut LightQueues,
        stats: &mut RayStats,
    ) {
        let LightQueues { shadows, terms } = queues;
        let lights = scene.lights.chunks(LIGHTS_AT_ONCE);
        for (lights, shadows) in lights.zip(shadows.chunks_mut(LIGHTS_AT_ONCE)) {
            for (light, terms) in lights.iter().zip(terms.iter_mut()) {
                light_terms(light, lanes, terms);
            }
            for ((light, terms), shadows) in lights.iter().zip(terms.iter()).zip(shadows) {
                self.direct(scene, light, lanes, terms, surfaces, out, shadows, stats);
            }
        }
    }

    /// Adds the light of `light` on the points `lanes` (whose surface records are in
    /// `surfaces`, and whose terms from it are `terms`) to their pixels: at once where the
    /// light casts no shadow or where shadow rays may pass transparent surfaces, otherwise
    /// through `shadows`, which tests all their shadow rays together.
    #[allow(clippy::too_many_arguments)]
    fn direct(
        &self,
        scene: &Scene,
        light: &SceneLight,
        lanes: &LitLanes,
        terms: &LightTerms,
        surfaces: &[SurfaceInteraction],
        out: &mut [Vec3],
        shadows: &mut ShadowQueue,
        stats: &mut RayStats,
    ) {
        let (inc, term) = (&terms.incident, &terms.term);
        // The lit lanes as the set bits of a mask: whether a point faces a light is as
        // good as random from one to the next, and a branch on each lane mispredicted.
        let lit = terms
            .lit
            .iter()
            .enumerate()
            .fold(0u32, |m, (i, &l)| m | (l as u32) << i);
        let mut lit = lit & ((1u32 << lanes.len) - 1);
        while lit != 0 {
            let i = lit.trailing_zeros() as usize;
            lit &= lit - 1;
            let pixel = lanes.pixel[i];
            let term = Vec3::new(term[0][i], term[1][i], term[2][i]);
            let wi = Vec3::new(inc.wi[0][i], inc.wi[1][i], inc.wi[2][i]);
            let distance = inc.distance[i];
            if !light.cast_shadows {
                out[pixel as usize] += term;
            } else if self.any_transparent {
                let si = &surfaces[lanes.surface[i] as usize];
                let visibility = self.transmittance(scene, si, wi, distance, stats);
                if visibility > 0.0 {
                    out[pixel as usize] += term * visibility;
                }
            } else {
                stats.rays += 1;
                // `shadow_ray` from the lanes: a lit point sees the light on the side of its
                // facing geometric normal, the side `offset_ray_origin` moves it to.
                let s = lanes.offset[i];
                let origin = Vec3::new(lanes.p[0][i], lanes.p[1][i], lanes.p[2][i])
                    + Vec3::new(lanes.ng[0][i], lanes.ng[1][i], lanes.ng[2][i]) * s;
                shadows.push(shadow_segment(origin, s, wi, distance, lanes.time[i]), pixel, term);
            }
        }
    }

    /// The shadow ray from `from` towards a light in direction `wi` at `distance`.
    fn shadow_ray(&self, from: &SurfaceInteraction, wi: Vec3, distance: f32) -> Ray {
        let origin = offset_ray_origin(from.p, from.ng, wi);
        shadow_segment(origin, ray_offset(from.p), wi, distance, from.time)
    }

    /// Fraction of the light that reaches `from` along `wi`: 0 behind an opaque occluder,
    /// reduced by each transparent one (its transparency times its Fresnel transmission).
    fn transmittance(
        &self,
        scene: &Scene,
        from: &SurfaceInteraction,
        wi: Vec3,
        distance: f32,
        stats: &mut RayStats,
    ) -> f32 {
        let mut ray = self.shadow_ray(from, wi, distance);
        let mut remaining = ray.t_max;
        stats.rays += 1;
        let mut t = 1.0;
        for _ in 0..MAX_TRANSPARENT_HITS {
            let Some(hit) = scene.intersect(&ray, &mut stats.traversal) else {
                return t;
            };
            let si = scene.surface(&ray, hit);
            let m = &scene.materials[si.material as usize];
            if m.transparency <= 0.0 {
                return 0.0;
            }
            let eta = if si.front_face { m.ior } else { 1.0 / m.ior };
            let cos = wi.dot(si.ng).abs();
            t *= m.transparency * (1.0 - fresnel_dielectric(cos, eta));
            remaining -= hit.t;
            ray = si.spawn_segment(wi, remaining);
        }
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::sampler::Rng;
    use crate::scene::{self, BuildOptions};

    fn whitted(min_weight: f32) -> Whitted {
        let text = include_str!("../../scenes/default.txt");
        let parsed = scene::parse_str(text, std::path::Path::new("default.txt")).unwrap();
        let scene = Scene::build(&parsed.desc, BuildOptions::default()).unwrap();
        Whitted::new(&scene, 5).with_min_weight(min_weight)
    }

    fn random_ray(rng: &mut Rng) -> Ray {
        let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
        Ray::new(v * 10.0, (v - Vec3::splat(0.5)).normalize())
    }

    /// Weights at or above the cut-off are traced as they are; below it the roulette keeps
    /// the expected weight, so the image stays unbiased.
    #[test]
    fn roulette_keeps_the_expected_weight() {
        let w = whitted(DEFAULT_MIN_WEIGHT);
        let mut rng = Rng::for_sample(1, 2, 3, 4);
        for weight in [DEFAULT_MIN_WEIGHT, 0.01, 0.5, 1.0] {
            assert_eq!(w.roulette(weight, &random_ray(&mut rng)), Some(weight));
        }
        assert_eq!(w.roulette(0.0, &random_ray(&mut rng)), None);
        for weight in [0.0036f32, 0.001, 0.0002] {
            let n = 200_000;
            let mut sum = 0.0f64;
            for _ in 0..n {
                sum += w.roulette(weight, &random_ray(&mut rng)).unwrap_or(0.0) as f64;
            }
            // Each ray's weight is min_weight with probability p = weight/min_weight.
            let p = (weight / DEFAULT_MIN_WEIGHT) as f64;
            let sigma = DEFAULT_MIN_WEIGHT as f64 * (p * (1.0 - p) / n as f64).sqrt();
            let mean = sum / n as f64;
            assert!(
                (mean - weight as f64).abs() < 4.0 * sigma,
                "weight {weight}: mean {mean}, sigma {sigma}"
            );
        }
    }

    /// Without a cut-off every ray of positive weight is traced; the same ray always gets
    /// the same answer.
    #[test]
    fn roulette_is_off_at_zero_and_repeatable() {
        let (off, on) = (whitted(0.0), whitted(DEFAULT_MIN_WEIGHT));
        let mut rng = Rng::for_sample(5, 6, 7, 8);
        for _ in 0..1000 {
            let ray = random_ray(&mut rng);
            assert_eq!(off.roulette(1e-6, &ray), Some(1e-6));
            assert_eq!(on.roulette(0.002, &ray), on.roulette(0.002, &ray));
        }
    }
}
