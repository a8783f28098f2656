use super::RayStats;
use crate::accel::Hit;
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

    #[inline]
    pub fn li(&self, scene: &Scene, ray: &Ray, stats: &mut RayStats) -> Vec3 {
        self.trace(scene, ray, 0, stats)
    }

    /// [`Whitted::li`] for a camera ray whose closest hit is already known.
    #[inline]
    pub fn li_hit(&self, scene: &Scene, ray: &Ray, hit: Option<Hit>, stats: &mut RayStats) -> Vec3 {
        self.shade(scene, ray, hit, 0, stats)
    }

    fn trace(&self, scene: &Scene, ray: &Ray, depth: u32, stats: &mut RayStats) -> Vec3 {
        let hit = scene.intersect(ray, &mut stats.traversal);
        self.shade(scene, ray, hit, depth, stats)
    }

    /// The radiance along `ray`, which first meets `hit`.
    fn shade(&self, scene: &Scene, ray: &Ray, hit: Option<Hit>, depth: u32, stats: &mut RayStats) -> Vec3 {
        stats.rays += 1;
        let Some(hit) = hit else {
            return self.background;
        };
        stats.hits += 1;
        let si = scene.surface(ray, hit);
        let m = &scene.materials[si.material as usize];
        let ns = m.shading_normal(&si, &scene.images);
        // Shade the side the ray arrived on.
        let (n, ng) = if si.front_face { (ns, si.ng) } else { (-ns, -si.ng) };
        let wo = -ray.dir;

        let local = self.local(scene, &si, m, n, ng, wo, stats);
        let (kr, kt) = (m.reflectivity, m.transparency);
        let w_local = (1.0 - kr - kt).max(0.0);
        if depth >= self.max_depth || kr + kt <= 0.0 {
            return w_local * local;
        }
        // Transmission splits by Fresnel; what the interface reflects joins the mirror term.
        let eta = if si.front_face { m.ior } else { 1.0 / m.ior };
        let (refl_w, refr) = if kt > 0.0 {
            let f = fresnel_dielectric(wo.dot(n), eta);
            (kr + kt * f, refract(wo, n, eta).map(|d| (kt * (1.0 - f), d)))
        } else {
            (kr, None)
        };
        let mut l = w_local * local;
        if refl_w > 0.0 {
            let d = reflect(wo, n);
            l += refl_w * self.trace(scene, &si.spawn_ray(d), depth + 1, stats);
        }
        if let Some((w, d)) = refr {
            l += w * self.trace(scene, &si.spawn_ray(d), depth + 1, stats);
        }
        l
    }

    /// Emission, ambient and direct light from every light (with shadows).
    #[allow(clippy::too_many_arguments)]
    fn local(
        &self,
        scene: &Scene,
        si: &SurfaceInteraction,
        m: &Material,
        n: Vec3,
        ng: Vec3,
        wo: Vec3,
        stats: &mut RayStats,
    ) -> Vec3 {
        let albedo = m.base_color(si, &scene.images, || scene.object_space(si));
        let ambient = match self.world_ambient {
            Some(world) => albedo * world,
            None => m.ambient * self.ambient_light,
        };
        let mut l = m.emission + ambient;
        for light in &scene.lights {
            let Some(inc) = light.light.incident(si.p) else {
                continue;
            };
            let cos = n.dot(inc.wi);
            // Light from below the geometric surface cannot arrive, whatever the bump says.
            if cos <= 0.0 || ng.dot(inc.wi) <= 0.0 {
                continue;
            }
            let visibility = if light.cast_shadows {
                self.transmittance(scene, si, &inc, stats)
            } else {
                1.0
            };
            if visibility <= 0.0 {
                continue;
            }
            let h = (inc.wi + wo).normalize();
            let specular = m.specular * ((m.shininess + 8.0) / (8.0 * PI) * n.dot(h).max(0.0).powf(m.shininess));
            l += (m.diffuse_weight * albedo / PI + m.specular_weight * specular) * inc.irradiance * (cos * visibility);
        }
        l
    }

    /// Fraction of the light that reaches `p` along `inc.wi`: 0 behind an opaque occluder,
    /// reduced by each transparent one (its transparency times its Fresnel transmission).
    fn transmittance(&self, scene: &Scene, from: &SurfaceInteraction, inc: &Incident, stats: &mut RayStats) -> f32 {
        let mut ray = from.spawn_ray(inc.wi);
        // Stop just short of the light so a light on a surface is not shadowed by it.
        let mut remaining = inc.distance * (1.0 - 1e-4) - (ray.origin - from.p).length();
        ray.t_max = remaining;
        stats.rays += 1;
        if !self.any_transparent {
            return if scene.occluded(&ray, &mut stats.traversal) {
                0.0
            } else {
                1.0
            };
        }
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
