use super::shadows::ShadowQueue;
use super::RayStats;
use crate::accel::{CoherentScratch, Hit};
use crate::bsdf::{fresnel_dielectric, reflect, refract};
use crate::light::Incident;
use crate::material::Material;
use crate::math::{Ray, Vec3};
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
    background: Vec3,
    /// Light of a uniform world on an unoccluded diffuse surface is `albedo × world`;
    /// with a black world the file's ambient colours stand in for it.
    world_ambient: Option<Vec3>,
    ambient_light: Vec3,
    /// Shadow rays can skip the loop through transparent occluders when there are none.
    any_transparent: bool,
}

/// A segment of the ray tree: the pixel (index into the batch) it adds to and its weight
/// there, the product of the reflection and transmission weights above it.
#[derive(Clone, Copy, Debug)]
struct Segment {
    pixel: u32,
    weight: f32,
}

/// The buffers of [`Whitted::li_batch`], kept by the caller from tile to tile.
#[derive(Clone, Debug, Default)]
pub struct WhittedBatch {
    level: Vec<Segment>,
    level_rays: Vec<Ray>,
    next: Vec<Segment>,
    next_rays: Vec<Ray>,
    hits: Vec<Option<Hit>>,
    /// Shadow rays towards each light.
    shadows: Vec<ShadowQueue>,
    scratch: CoherentScratch,
}

/// Shadow rays pass through at most this many transparent surfaces.
const MAX_TRANSPARENT_HITS: u32 = 16;

impl Whitted {
    pub fn new(scene: &Scene, max_depth: u32) -> Self {
        let bg = scene.background();
        Whitted {
            max_depth,
            background: bg,
            world_ambient: (bg.max_element() > 0.0).then_some(bg),
            ambient_light: scene.settings.ambient_light,
            any_transparent: scene.materials.iter().any(|m| m.transparency > 0.0),
        }
    }

    /// The radiance along one ray (tools and tests; the renderer traces whole tiles with
    /// [`Whitted::li_batch`]).
    pub fn li(&self, scene: &Scene, ray: &Ray, stats: &mut RayStats) -> Vec3 {
        let hit = scene.intersect(ray, &mut stats.traversal);
        let mut l = [Vec3::ZERO];
        self.li_batch(scene, &[*ray], &[hit], &mut l, &mut WhittedBatch::default(), stats);
        l[0]
    }

    /// Adds to `out[i]` the radiance along `rays[i]`, whose closest hit is `hits[i]`.
    ///
    /// The ray tree is walked level by level rather than depth first: every radiance term
    /// is a product of weights down the tree, so the terms can be summed in any order.
    /// That lets each level's reflected and refracted rays, and its shadow rays towards
    /// each light, be traced together by the coherent queries of the scene.
    pub fn li_batch(
        &self,
        scene: &Scene,
        rays: &[Ray],
        hits: &[Option<Hit>],
        out: &mut [Vec3],
        work: &mut WhittedBatch,
        stats: &mut RayStats,
    ) {
        work.next.clear();
        work.next_rays.clear();
        for (i, ray) in rays.iter().enumerate() {
            work.next.push(Segment {
                pixel: i as u32,
                weight: 1.0,
            });
            work.next_rays.push(*ray);
        }
        work.hits.clear();
        work.hits.extend_from_slice(hits);
        work.shadows.resize_with(scene.lights.len(), ShadowQueue::default);
        for depth in 0..=self.max_depth {
            if work.next.is_empty() {
                break;
            }
            std::mem::swap(&mut work.level, &mut work.next);
            std::mem::swap(&mut work.level_rays, &mut work.next_rays);
            work.next.clear();
            work.next_rays.clear();
            if depth > 0 {
                scene.intersect_coherent(
                    &work.level_rays,
                    &mut work.hits,
                    &mut work.scratch,
                    &mut stats.traversal,
                );
            }
            for shadows in &mut work.shadows {
                shadows.clear();
            }
            for k in 0..work.level.len() {
                let (seg, ray, hit) = (work.level[k], work.level_rays[k], work.hits[k]);
                self.shade(scene, &ray, hit, seg, depth, out, work, stats);
            }
            for shadows in &mut work.shadows {
                shadows.resolve(scene, out, &mut work.scratch, stats);
            }
        }
    }

    /// Adds what one segment of the ray tree sees directly to `out`, queues its shadow
    /// rays, and queues its reflected and refracted rays for the next level.
    #[allow(clippy::too_many_arguments)]
    fn shade(
        &self,
        scene: &Scene,
        ray: &Ray,
        hit: Option<Hit>,
        seg: Segment,
        depth: u32,
        out: &mut [Vec3],
        work: &mut WhittedBatch,
        stats: &mut RayStats,
    ) {
        stats.rays += 1;
        let pixel = seg.pixel as usize;
        let Some(hit) = hit else {
            out[pixel] += seg.weight * self.background;
            return;
        };
        stats.hits += 1;
        let si = scene.surface(ray, hit);
        let m = &scene.materials[si.material as usize];
        let ns = m.shading_normal(&si, &scene.images);
        // Shade the side the ray arrived on.
        let (n, ng) = if si.front_face { (ns, si.ng) } else { (-ns, -si.ng) };
        let wo = -ray.dir;

        let (kr, kt) = (m.reflectivity, m.transparency);
        let w_local = (1.0 - kr - kt).max(0.0);
        let w = seg.weight * w_local;
        out[pixel] += w * self.local(scene, &si, m, n, ng, wo, seg.pixel, w, &mut work.shadows, stats);
        if depth >= self.max_depth || kr + kt <= 0.0 {
            return;
        }
        // Transmission splits by Fresnel; what the interface reflects joins the mirror term.
        let eta = if si.front_face { m.ior } else { 1.0 / m.ior };
        let (refl_w, refr) = if kt > 0.0 {
            let f = fresnel_dielectric(wo.dot(n), eta);
            (kr + kt * f, refract(wo, n, eta).map(|d| (kt * (1.0 - f), d)))
        } else {
            (kr, None)
        };
        if refl_w > 0.0 {
            work.next.push(Segment {
                pixel: seg.pixel,
                weight: seg.weight * refl_w,
            });
            work.next_rays.push(si.spawn_ray(reflect(wo, n)));
        }
        if let Some((wt, d)) = refr {
            work.next.push(Segment {
                pixel: seg.pixel,
                weight: seg.weight * wt,
            });
            work.next_rays.push(si.spawn_ray(d));
        }
    }

    /// Emission, ambient and direct light from every light (with shadows).
    #[allow(clippy::too_many_arguments)]
    ///
    /// Light that needs an opaque-only shadow test is not included: its shadow ray and its
    /// term (times `weight`, the segment's weight in the pixel) go to `shadows`, one list
    /// per light, for pixel `pixel`.
    fn local(
        &self,
        scene: &Scene,
        si: &SurfaceInteraction,
        m: &Material,
        n: Vec3,
        ng: Vec3,
        wo: Vec3,
        pixel: u32,
        weight: f32,
        shadows: &mut [ShadowQueue],
        stats: &mut RayStats,
    ) -> Vec3 {
        let albedo = m.base_color(si, &scene.images, || scene.object_space(si));
        let ambient = match self.world_ambient {
            Some(world) => albedo * world,
            None => m.ambient * self.ambient_light,
        };
        let mut l = m.emission + ambient;
        for (light, queue) in scene.lights.iter().zip(shadows) {
            let Some(inc) = light.light.incident(si.p) else {
                continue;
            };
            let cos = n.dot(inc.wi);
            // Light from below the geometric surface cannot arrive, whatever the bump says.
            if cos <= 0.0 || ng.dot(inc.wi) <= 0.0 {
                continue;
            }
            let h = (inc.wi + wo).normalize();
            let specular = m.specular * ((m.shininess + 8.0) / (8.0 * PI) * n.dot(h).max(0.0).powf(m.shininess));
            let term = |visibility: f32| {
                (m.diffuse_weight * albedo / PI + m.specular_weight * specular) * inc.irradiance * (cos * visibility)
            };
            if !light.cast_shadows {
                l += term(1.0);
            } else if self.any_transparent {
                let visibility = self.transmittance(scene, si, &inc, stats);
                if visibility > 0.0 {
                    l += term(visibility);
                }
            } else {
                stats.rays += 1;
                queue.push(self.shadow_ray(si, &inc), pixel, weight * term(1.0));
            }
        }
        l
    }

    /// The shadow ray from `from` towards a light seen as `inc`.
    fn shadow_ray(&self, from: &SurfaceInteraction, inc: &Incident) -> Ray {
        let mut ray = from.spawn_ray(inc.wi);
        // Stop just short of the light so a light on a surface is not shadowed by it.
        ray.t_max = inc.distance * (1.0 - 1e-4) - (ray.origin - from.p).length();
        ray
    }

    /// Fraction of the light that reaches `p` along `inc.wi`: 0 behind an opaque occluder,
    /// reduced by each transparent one (its transparency times its Fresnel transmission).
    fn transmittance(&self, scene: &Scene, from: &SurfaceInteraction, inc: &Incident, stats: &mut RayStats) -> f32 {
        let mut ray = self.shadow_ray(from, inc);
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
            let cos = inc.wi.dot(si.ng).abs();
            t *= m.transparency * (1.0 - fresnel_dielectric(cos, eta));
            remaining -= hit.t;
            ray = si.spawn_segment(inc.wi, remaining);
        }
        0.0
    }
}
