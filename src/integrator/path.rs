//! Unidirectional path tracing as Cycles does it: an iterative throughput loop with
//! next-event estimation at every vertex, MIS (power heuristic) against BSDF sampling,
//! Blender's bounce semantics and limits, sample clamping and Filter Glossy (conventions §10).

use super::RayStats;
use crate::bsdf::{BounceKind, Bsdf};
use crate::light::Emitter;
use crate::lobe::{shade, ShadingContext};
use crate::math::{Frame, Ray, Vec3};
use crate::sampler::PathRandom;
use crate::sampling::{power_heuristic, uniform_sphere, UNIFORM_SPHERE_PDF};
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

/// Up to this many lights every vertex samples them all; beyond, one is picked by power
/// (as Cycles does). Picking one measured better per ray: Test1 16 spp FLIP 0.0224 with 15%
/// fewer rays (0.0221 sampling both lights), Test3 0.0470 vs 0.0476 with 22% fewer rays.
const SAMPLE_ALL_LIGHTS: usize = 1;
/// Russian roulette starts at this vertex.
const RR_DEPTH: u32 = 3;
const SHADOW_TRANSPARENT_HITS: u32 = 16;

#[derive(Clone, Debug)]
pub struct PathTracer {
    bounces: Bounces,
    clamp_direct: f32,
    clamp_indirect: f32,
    blur_glossy: f32,
    world: Vec3,
    /// Light-selection probability of each scene light (1 each when all are sampled).
    select: Vec<f32>,
    sample_all: bool,
    /// Sample the world at every vertex; off when its light is negligible next to the
    /// lights' (BSDF rays still find it, then with full weight).
    sample_world: bool,
    any_transparent: bool,
}

/// The world gets next-event estimation when its share of the light power exceeds this.
const WORLD_NEE_SHARE: f32 = 0.1;

/// Scales `l` so the mean of its channels does not exceed `limit` (0 = off), §10.
#[inline]
fn clamp_mean(l: Vec3, limit: f32) -> Vec3 {
    let mean = l.element_sum() / 3.0;
    if limit > 0.0 && mean > limit {
        l * (limit / mean)
    } else {
        l
    }
}

/// The state of one path between vertices.
struct PathState {
    l: Vec3,
    throughput: Vec3,
    /// Pdf of the BSDF sample that made the current ray (infinite for delta or camera).
    ray_pdf: f32,
    /// Smallest non-delta BSDF pdf so far (Filter Glossy).
    min_ray_pdf: f32,
    /// Scattering vertices so far (transparent ones excluded).
    depth: u32,
    counts: Counts,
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
        let sample_all = scene.lights.len() <= SAMPLE_ALL_LIGHTS;
        let powers: Vec<f32> = scene.lights.iter().map(|l| l.emitter.power(radius).max(1e-6)).collect();
        let total: f32 = powers.iter().sum();
        let select = powers
            .iter()
            .map(|p| if sample_all { 1.0 } else { p / total })
            .collect();
        let any_transparent = scene.materials.iter().any(|m| {
            m.lobes.iter().any(|l| match &l.kind {
                crate::scene::desc::LobeKind::Transparent => true,
                crate::scene::desc::LobeKind::Principled(p) => p.alpha < 1.0,
                _ => false,
            })
        });
        let world = scene.background();
        let world_power =
            world.element_sum() / 3.0 * 4.0 * std::f32::consts::PI * std::f32::consts::PI * radius * radius;
        let sample_world = world.max_element() > 0.0 && world_power > WORLD_NEE_SHARE * (world_power + total);
        PathTracer {
            bounces,
            clamp_direct: s.clamp_direct,
            clamp_indirect: s.clamp_indirect,
            blur_glossy: s.blur_glossy,
            world,
            select,
            sample_all,
            sample_world,
            any_transparent,
        }
    }

    pub fn bounces(&self) -> Bounces {
        self.bounces
    }

    /// Adds light arriving at vertex `arrival` (−1 for the camera) with clamping.
    #[inline]
    fn add(&self, st: &mut PathState, radiance: Vec3, arrival: i32) {
        let limit = if arrival <= 0 {
            self.clamp_direct
        } else {
            self.clamp_indirect
        };
        st.l += clamp_mean(st.throughput * radiance, limit);
    }

    pub fn li<R: PathRandom>(&self, scene: &Scene, camera_ray: &Ray, rng: &mut R, stats: &mut RayStats) -> Vec3 {
        let mut st = PathState {
            l: Vec3::ZERO,
            throughput: Vec3::ONE,
            ray_pdf: f32::INFINITY,
            min_ray_pdf: f32::INFINITY,
            depth: 0,
            counts: Counts::default(),
        };
        let mut ray = *camera_ray;
        let mut scatter_ok = true;
        loop {
            stats.rays += 1;
            let hit = scene.intersect(&ray, &mut stats.traversal);
            let t_hit = hit.map_or(f32::INFINITY, |h| h.t);
            // Lights are invisible to camera rays (Blender's default) but not to BSDF rays.
            self.light_hits(scene, &ray, t_hit, &mut st);
            let Some(hit) = hit else {
                let w = if st.ray_pdf.is_finite() && self.sample_world {
                    power_heuristic(st.ray_pdf, UNIFORM_SPHERE_PDF)
                } else {
                    1.0
                };
                let arrival = st.depth as i32 - 1;
                self.add(&mut st, self.world * w, arrival);
                break;
            };
            stats.hits += 1;
            let si = scene.surface(&ray, hit);
            let m = &scene.materials[si.material as usize];
            let wo = -ray.dir;
            let ng = if si.front_face { si.ng } else { -si.ng };
            let mut n = m.shading_normal(&si, &scene.images);
            n = if si.front_face { n } else { -n };
            if n.dot(wo) <= 1e-4 {
                n = ng;
            }
            let frame = Frame::from_normal(n);
            let wo_l = frame.to_local(wo);
            let alpha_min = self.blur_alpha(st.min_ray_pdf);
            let texture = m.texture_color(&si, &scene.images, || scene.object_space(&si));
            let ctx = ShadingContext {
                mu_o: wo_l.z.clamp(0.0, 1.0),
                front_face: si.front_face,
                alpha_min,
                texture,
            };
            let shading = shade(m, &ctx);
            if shading.emission.max_element() > 0.0 {
                let arrival = st.depth as i32 - 1;
                self.add(&mut st, shading.emission, arrival);
            }
            if !scatter_ok {
                break;
            }
            let bsdf = &shading.bsdf;
            if !bsdf.all_delta() {
                self.direct(scene, &si, ng, &frame, wo_l, bsdf, rng, &mut st, stats);
            }
            let u_lobe = rng.next_f32();
            let Some(s) = bsdf.sample(wo_l, u_lobe, rng.next_2d()) else {
                break;
            };
            let wi = frame.to_world(s.wi);
            // The sampled side must agree with the geometry (no light leaks through bumps).
            let transmit = s.kind == BounceKind::Transmission || s.kind == BounceKind::Transparent;
            if (wi.dot(ng) < 0.0) != transmit || s.weight.max_element() <= 0.0 {
                break;
            }
            st.throughput *= s.weight;
            scatter_ok = st.counts.bump(s.kind, &self.bounces);
            if s.kind != BounceKind::Transparent {
                st.depth += 1;
                st.ray_pdf = s.pdf;
                if !s.delta {
                    st.min_ray_pdf = st.min_ray_pdf.min(s.pdf);
                }
            }
            if st.depth >= RR_DEPTH {
                let q = st.throughput.max_element().sqrt().min(1.0);
                if rng.next_f32() >= q {
                    break;
                }
                st.throughput /= q;
            }
            ray = si.spawn_ray(wi);
        }
        st.l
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
    fn light_hits(&self, scene: &Scene, ray: &Ray, t_hit: f32, st: &mut PathState) {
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
                power_heuristic(st.ray_pdf, self.select[i] * lh.pdf)
            } else {
                1.0
            };
            let arrival = st.depth as i32 - 1;
            self.add(st, lh.radiance * w, arrival);
        }
    }

    /// Next-event estimation at a vertex: the lights and the world, MIS-weighted.
    #[allow(clippy::too_many_arguments)]
    fn direct<R: PathRandom>(
        &self,
        scene: &Scene,
        si: &SurfaceInteraction,
        ng: Vec3,
        frame: &Frame,
        wo_l: Vec3,
        bsdf: &Bsdf,
        rng: &mut R,
        st: &mut PathState,
        stats: &mut RayStats,
    ) {
        let arrival = st.depth as i32;
        // Every light (pdf 1), or one chosen by power with its selection probability.
        let (first, count, p) = if self.sample_all {
            (0, scene.lights.len(), 1.0)
        } else if scene.lights.is_empty() {
            (0, 0, 1.0)
        } else {
            let (i, p) = self.pick(rng.next_f32());
            (i, 1, p)
        };
        for light in &scene.lights[first..first + count] {
            let u = rng.next_2d();
            let emitter = &light.emitter;
            if let Some(c) = self.light_sample(
                scene,
                si,
                ng,
                frame,
                wo_l,
                bsdf,
                emitter,
                light.cast_shadows,
                p,
                u,
                stats,
            ) {
                self.add(st, c, arrival);
            }
        }
        if self.sample_world {
            let wi = uniform_sphere(rng.next_2d());
            if let Some(c) = self.unoccluded(scene, si, ng, frame, wo_l, bsdf, wi, f32::INFINITY, true, stats) {
                let (f, pdf) = c;
                let w = power_heuristic(UNIFORM_SPHERE_PDF, pdf);
                self.add(st, f * self.world * (w / UNIFORM_SPHERE_PDF), arrival);
            }
        }
    }

    fn pick(&self, u: f32) -> (usize, f32) {
        let mut acc = 0.0;
        for (i, &p) in self.select.iter().enumerate() {
            acc += p;
            if u < acc {
                return (i, p);
            }
        }
        let last = self.select.len() - 1;
        (last, self.select[last])
    }

    /// One light sample's contribution `f·cos·L/pdf·w_MIS` (before the path throughput).
    #[allow(clippy::too_many_arguments)]
    fn light_sample(
        &self,
        scene: &Scene,
        si: &SurfaceInteraction,
        ng: Vec3,
        frame: &Frame,
        wo_l: Vec3,
        bsdf: &Bsdf,
        e: &Emitter,
        shadows: bool,
        select: f32,
        u: crate::math::Vec2,
        stats: &mut RayStats,
    ) -> Option<Vec3> {
        let ls = e.sample(si.p, u)?;
        let (f, bsdf_pdf) = self.unoccluded(scene, si, ng, frame, wo_l, bsdf, ls.wi, ls.distance, shadows, stats)?;
        let light_pdf = select * ls.pdf;
        let w = if ls.delta {
            1.0
        } else {
            power_heuristic(light_pdf, bsdf_pdf)
        };
        Some(f * ls.radiance * (w / light_pdf))
    }

    /// `f·|cos|` and the BSDF pdf towards `wi`, or `None` when it is black or blocked.
    #[allow(clippy::too_many_arguments)]
    fn unoccluded(
        &self,
        scene: &Scene,
        si: &SurfaceInteraction,
        ng: Vec3,
        frame: &Frame,
        wo_l: Vec3,
        bsdf: &Bsdf,
        wi: Vec3,
        dist: f32,
        shadows: bool,
        stats: &mut RayStats,
    ) -> Option<(Vec3, f32)> {
        let wi_l = frame.to_local(wi);
        // Shading and geometric normals must agree on the side of `wi`.
        if (wi_l.z > 0.0) != (wi.dot(ng) > 0.0) {
            return None;
        }
        let (f, pdf) = bsdf.eval(wo_l, wi_l);
        let fc = f * wi_l.z.abs();
        if fc.max_element() <= 0.0 {
            return None;
        }
        if !shadows {
            return Some((fc, pdf));
        }
        let t = self.transmittance(scene, si, wi, dist, stats);
        (t.max_element() > 0.0).then_some((fc * t, pdf))
    }

    /// What reaches `p` from distance `dist` along `wi`: 0 behind an opaque surface,
    /// the Transparent colour through transparent ones.
    fn transmittance(
        &self,
        scene: &Scene,
        from: &SurfaceInteraction,
        wi: Vec3,
        dist: f32,
        stats: &mut RayStats,
    ) -> Vec3 {
        let mut ray = from.spawn_ray(wi);
        let mut remaining = if dist.is_finite() {
            dist * (1.0 - 1e-4) - (ray.origin - from.p).length()
        } else {
            f32::INFINITY
        };
        ray.t_max = remaining;
        stats.rays += 1;
        if !self.any_transparent {
            return if scene.occluded(&ray, &mut stats.traversal) {
                Vec3::ZERO
            } else {
                Vec3::ONE
            };
        }
        let mut t = Vec3::ONE;
        for _ in 0..SHADOW_TRANSPARENT_HITS {
            let Some(hit) = scene.intersect(&ray, &mut stats.traversal) else {
                return t;
            };
            let si = scene.surface(&ray, hit);
            let m = &scene.materials[si.material as usize];
            let ctx = ShadingContext {
                mu_o: 1.0,
                front_face: si.front_face,
                alpha_min: 0.0,
                texture: None,
            };
            let pass: Vec3 = shade(m, &ctx)
                .bsdf
                .lobes()
                .iter()
                .filter(|l| l.closure == crate::bsdf::Closure::Transparent)
                .map(|l| l.weight)
                .sum();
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

/// Half the diagonal of the scene's bounds (for the sun's share of light selection).
fn scene_radius(scene: &Scene) -> f32 {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for o in &scene.objects {
        let b = o.world_bounds();
        lo = lo.min(b.min);
        hi = hi.max(b.max);
    }
    for m in &scene.meshes {
        lo = lo.min(m.bounds.min);
        hi = hi.max(m.bounds.max);
    }
    if lo.x > hi.x {
        return 1.0;
    }
    (0.5 * (hi - lo).length()).clamp(1e-3, 1e6)
}
