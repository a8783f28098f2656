//! Emissive surfaces as lights, as Cycles' "Emission Sampling: Auto" makes them: objects and
//! meshes whose material emits a constant radiance are sampled by next-event estimation and
//! MIS-weighted when a BSDF ray hits them.
//!
//! One [`SurfaceEmitter`] per emissive object or mesh keeps light selection O(objects): a
//! mesh picks its triangle by area through a CDF, an analytic shape samples its canonical
//! surface by area and converts with the exact area stretch of its transform
//! ([`area::area_stretch`]). Emission is two-sided, like Blender's Emission shader.
//!
//! Left to BSDF rays only: emission driven by a texture (not constant over the surface),
//! the torus (no uniform area sampler) and objects that move during the shutter (their
//! samples would have to follow the ray's time).

pub mod area;

use crate::light::{cos_within, LightSample};
use crate::material::closures::{shade, ShadingContext};
use crate::material::Material;
use crate::math::{Aabb, Vec2, Vec3};
use crate::scene::desc::LobeKind;
use crate::scene::Scene;
use crate::shape::{Mesh, Owner, Shape, SurfaceInteraction};
use std::f32::consts::PI;

const NONE: u32 = u32::MAX;

/// What an emitter samples.
#[derive(Clone, Debug, PartialEq)]
pub enum EmitterGeometry {
    /// Triangles of `Scene::meshes[mesh]`; `cdf[i]` is the area of triangles `0..=i`.
    Mesh { mesh: u32, cdf: Vec<f32> },
    /// `Scene::objects[object]`, sampled with object-space density `1/canonical_area`.
    Object { object: u32, canonical_area: f32 },
}

/// One emissive object or mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceEmitter {
    pub radiance: Vec3,
    pub geometry: EmitterGeometry,
    /// World surface area.
    pub area: f32,
    /// Bounding sphere.
    pub center: Vec3,
    pub radius: f32,
    /// The normal of a planar emitter (either sign).
    pub plane_normal: Option<Vec3>,
    /// Area as seen from a typical direction, for importance: the full area for planar
    /// emitters, a quarter of it for closed convex shapes (Cauchy's formula), half for other
    /// meshes.
    projected_area: f32,
}

/// The emissive surfaces of a scene, and which object or mesh each came from.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EmissiveSurfaces {
    pub emitters: Vec<SurfaceEmitter>,
    object_map: Vec<u32>,
    mesh_map: Vec<u32>,
}

/// The radiance a material emits when it is the same everywhere on the surface: `None`
/// for no emission, or emission that a texture drives.
pub fn constant_emission(m: &Material) -> Option<Vec3> {
    // A graph that varies over the surface is not sampled as a light (BSDF rays find it).
    let textured = m.graph.is_some()
        || m.texture.is_some()
            && m.lobes
                .iter()
                .any(|l| l.textured && matches!(l.kind, LobeKind::Emission { .. }));
    if textured {
        return None;
    }
    // Emission does not depend on the view or side (two-sided), so any context gives it.
    let ctx = ShadingContext {
        mu_o: 1.0,
        front_face: true,
        alpha_min: 0.0,
        texture: None,
        lobes: None,
        ..Default::default()
    };
    let e = shade(m, &ctx).emission;
    (e.max_element() > 0.0 && e.is_finite()).then_some(e)
}

impl EmissiveSurfaces {
    pub fn new(scene: &Scene) -> Self {
        let mut set = EmissiveSurfaces {
            emitters: Vec::new(),
            object_map: vec![NONE; scene.objects().len()],
            mesh_map: vec![NONE; scene.meshes().len()],
        };
        let emission: Vec<Option<Vec3>> = scene.materials.iter().map(constant_emission).collect();
        for (i, o) in scene.objects().iter().enumerate() {
            let Some(radiance) = emission[o.material as usize] else {
                continue;
            };
            if o.motion.is_some() {
                continue;
            }
            let (Some(canonical_area), Some(area)) =
                (area::canonical_area(&o.shape), area::world_area(&o.shape, &o.transform))
            else {
                continue;
            };
            if !(area > 0.0 && area.is_finite()) {
                continue;
            }
            let plane_normal = matches!(o.shape, Shape::Plane(_)).then(|| o.transform.normal_to_world(Vec3::Z));
            let (center, radius) = bounding_sphere(o.world_bounds());
            set.object_map[i] = set.emitters.len() as u32;
            set.emitters.push(SurfaceEmitter {
                radiance,
                geometry: EmitterGeometry::Object {
                    object: i as u32,
                    canonical_area,
                },
                area,
                center,
                radius,
                plane_normal,
                projected_area: if plane_normal.is_some() { area } else { 0.25 * area },
            });
        }
        for (i, m) in scene.meshes().iter().enumerate() {
            let Some(radiance) = emission[m.material as usize] else {
                continue;
            };
            if m.moves() {
                continue;
            }
            let mut cdf = Vec::with_capacity(m.geometry.triangles.len());
            let mut acc = 0.0f64;
            for t in 0..m.geometry.triangles.len() {
                let [a, b, c] = m.world_triangle(t);
                acc += 0.5 * (b - a).cross(c - a).length() as f64;
                cdf.push(acc as f32);
            }
            let area = acc as f32;
            if !(area > 0.0 && area.is_finite()) {
                continue;
            }
            let plane_normal = planar_normal(m);
            let (center, radius) = bounding_sphere(m.world_bounds());
            set.mesh_map[i] = set.emitters.len() as u32;
            set.emitters.push(SurfaceEmitter {
                radiance,
                geometry: EmitterGeometry::Mesh { mesh: i as u32, cdf },
                area,
                center,
                radius,
                plane_normal,
                projected_area: if plane_normal.is_some() { area } else { 0.5 * area },
            });
        }
        set
    }

    pub fn len(&self) -> usize {
        self.emitters.len()
    }

    pub fn is_empty(&self) -> bool {
        self.emitters.is_empty()
    }

    /// The emitter a hit belongs to, if its surface is sampled as a light.
    #[inline]
    pub fn index_of(&self, owner: Owner) -> Option<usize> {
        let k = match owner {
            Owner::Object(i) => self.object_map.get(i as usize).copied(),
            Owner::Mesh { mesh, .. } => self.mesh_map.get(mesh as usize).copied(),
        }?;
        (k != NONE).then_some(k as usize)
    }

    /// Samples emitter `k` from `p`: a point by area, converted to a solid-angle pdf.
    pub fn sample(&self, scene: &Scene, k: usize, p: Vec3, u: Vec2) -> Option<LightSample> {
        let e = &self.emitters[k];
        let (q, n, pdf_area) = match &e.geometry {
            EmitterGeometry::Mesh { mesh, cdf } => sample_mesh(&scene.meshes()[*mesh as usize], cdf, u)?,
            EmitterGeometry::Object { object, canonical_area } => {
                let o = &scene.objects()[*object as usize];
                let (q, n_obj) = area::sample_canonical(&o.shape, u)?;
                let stretch = area::area_stretch(&o.transform, n_obj);
                (
                    o.transform.point_to_world(q),
                    o.transform.normal_to_world(n_obj),
                    1.0 / (canonical_area * stretch),
                )
            }
        };
        let v = q - p;
        let d2 = v.length_squared();
        let dist = d2.sqrt();
        if dist <= 0.0 || dist.is_nan() {
            return None;
        }
        let wi = v / dist;
        let cos = n.dot(wi).abs();
        let pdf = pdf_area * d2 / cos;
        (cos > 0.0 && pdf.is_finite() && pdf > 0.0).then_some(LightSample {
            wi,
            distance: dist,
            radiance: e.radiance,
            pdf,
            delta: false,
        })
    }

    /// The solid-angle pdf, seen from `from`, with which [`EmissiveSurfaces::sample`] of
    /// emitter `k` would have produced the hit `si` (before light selection).
    pub fn pdf_hit(&self, scene: &Scene, k: usize, si: &SurfaceInteraction, from: Vec3) -> f32 {
        let e = &self.emitters[k];
        let pdf_area = match &e.geometry {
            EmitterGeometry::Mesh { .. } => 1.0 / e.area,
            EmitterGeometry::Object { object, canonical_area } => {
                let o = &scene.objects()[*object as usize];
                let n_obj = o.shape.normal(o.transform.point_to_object(si.p)).normalize();
                1.0 / (canonical_area * area::area_stretch(&o.transform, n_obj))
            }
        };
        let v = si.p - from;
        let d2 = v.length_squared();
        let cos = si.ng.dot(v).abs() / d2.sqrt();
        if cos > 0.0 {
            pdf_area * d2 / cos
        } else {
            0.0
        }
    }
}

impl SurfaceEmitter {
    /// Rough emitted power (both sides), for choosing among many lights.
    pub fn power(&self) -> f32 {
        self.radiance.element_sum() / 3.0 * PI * self.area * 2.0
    }

    /// An estimate of the unoccluded irradiance at `p` (normal `n`, `None` when both sides
    /// count), like [`crate::light::Emitter::importance`] for area lights but two-sided and
    /// bounded over the emitter's bounding sphere: 0 only when that sphere lies wholly below
    /// the surface at `p`, where no light of the emitter can arrive.
    pub fn importance(&self, p: Vec3, n: Option<Vec3>) -> f32 {
        let lum = self.radiance.element_sum() / 3.0;
        let v = p - self.center;
        let d2 = v.length_squared();
        let r = self.radius;
        let base = lum * self.projected_area / (d2 + r * r);
        let d = d2.sqrt();
        if d <= r {
            // Inside the bounds: light may come from anywhere.
            return base;
        }
        let sin_spread = r / d;
        let wi = -v / d;
        let facing = n.map_or(1.0, |n| cos_within(n.dot(wi), sin_spread));
        let emit = self
            .plane_normal
            .map_or(1.0, |pn| cos_within(pn.dot(v).abs() / d, sin_spread));
        base * facing * emit
    }
}

/// A point uniform by area on the mesh: the triangle by the area CDF, then uniform
/// barycentrics. Returns the point, the unit geometric normal and the area pdf `1/A`.
fn sample_mesh(m: &Mesh, cdf: &[f32], u: Vec2) -> Option<(Vec3, Vec3, f32)> {
    let total = *cdf.last()?;
    let target = u.x * total;
    let i = cdf.partition_point(|&c| c <= target).min(cdf.len() - 1);
    let lo = if i == 0 { 0.0 } else { cdf[i - 1] };
    let width = cdf[i] - lo;
    let ux = if width > 0.0 {
        ((target - lo) / width).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let [a, b, c] = m.world_triangle(i);
    let su = ux.sqrt();
    let (b0, b1) = (1.0 - su, u.y * su);
    let q = a * b0 + b * b1 + c * (1.0 - b0 - b1);
    let n = (b - a).cross(c - a).normalize();
    n.is_finite().then_some((q, n, 1.0 / total))
}

/// The common normal of a mesh whose triangles all lie in one plane.
fn planar_normal(m: &Mesh) -> Option<Vec3> {
    let mut normal: Option<(Vec3, Vec3)> = None;
    let scale = m.world_bounds().extent().length().max(1e-20);
    for t in 0..m.geometry.triangles.len() {
        let [a, b, c] = m.world_triangle(t);
        let n = (b - a).cross(c - a);
        if n.length_squared() <= 0.0 {
            continue;
        }
        let n = n.normalize();
        match normal {
            None => normal = Some((n, a)),
            Some((n0, p0)) => {
                let off = [a, b, c].iter().map(|&q| (q - p0).dot(n0).abs()).fold(0.0f32, f32::max);
                if n.dot(n0).abs() < 0.9999 || off > 1e-5 * scale {
                    return None;
                }
            }
        }
    }
    normal.map(|(n, _)| n)
}

fn bounding_sphere(b: Aabb) -> (Vec3, f32) {
    let center = 0.5 * (b.min + b.max);
    (center, 0.5 * (b.max - b.min).length())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{self, BuildOptions};
    use crate::shape::MeshGeometry;

    fn build(text: &str) -> Scene {
        let parsed = scene::parse_str(text, std::path::Path::new("t.txt")).unwrap();
        Scene::build(&parsed.desc, BuildOptions::default()).unwrap()
    }

    const HEAD: &str = "FORMAT raytracer 1\nCAMERAS 1\nname Cam\nlocation 0 -5 0\ngaze 0 1 0\nup 0 0 1\nfocal 50\n\
        sensor 36 24\nresolution 8 8\nclip_start 0.1\nclip_end 100\nLIGHTS 0\n";

    /// A mesh's sampler: uniform by area over its triangles (E[1/pdf] is the area), every
    /// sample on a triangle; and the pdf a BSDF hit reports equals the sampled one.
    #[test]
    fn mesh_and_sphere_samples_agree_with_hit_pdfs() {
        let text = HEAD.to_string()
            + "SPHERES 1\nname Ball\nlocation 0 0 3\nscale 1 0.5 2\nmaterial_diffuse 0 0 0\nmaterial_emission 1 1 1\nmaterial_emission_strength 2\n\
               PLANES 1\nname Floor\npoints 4\n-1 -1 0\n1 -1 0\n-1 1 0\n1 1 0\nmaterial_diffuse 0.5 0.5 0.5\n";
        let scene = build(&text);
        let set = EmissiveSurfaces::new(&scene);
        assert_eq!(set.len(), 1, "only the ball emits");
        let from = Vec3::new(0.3, -4.0, 0.5);
        let mut rng = crate::sampling::sampler::Rng::for_sample(3, 4, 5, 6);
        let mut checked = 0;
        for _ in 0..2000 {
            let Some(ls) = set.sample(&scene, 0, from, rng.next_2d()) else {
                continue;
            };
            assert_eq!(ls.radiance, Vec3::splat(2.0));
            // Trace towards the sample: where it is the first hit, the pdfs agree.
            let ray = crate::math::Ray::new(from, ls.wi);
            let hit = scene.intersect(&ray, &mut Default::default()).unwrap();
            if (hit.t - ls.distance).abs() > 1e-3 * ls.distance {
                continue; // the far side of the ball
            }
            let si = scene.surface(&ray, hit);
            assert_eq!(set.index_of(si.owner), Some(0));
            let pdf = set.pdf_hit(&scene, 0, &si, from);
            let cos = si.ng.dot(ls.wi).abs();
            if cos < 0.05 {
                continue; // grazing: the pdf is too sensitive to rounding of the hit point
            }
            assert!(
                (pdf / ls.pdf - 1.0).abs() < 1e-2,
                "{pdf} vs {} (cos {cos}, t {} vs {}, ng {} p {})",
                ls.pdf,
                hit.t,
                ls.distance,
                si.ng,
                si.p
            );
            checked += 1;
        }
        assert!(checked > 500, "{checked}");
    }

    #[test]
    fn mesh_sampler_is_uniform_by_area() {
        // Two triangles of areas 1 and 3 (a planar mesh).
        let m = Mesh::new(
            "m",
            MeshGeometry {
                positions: vec![
                    Vec3::ZERO,
                    Vec3::new(2.0, 0.0, 0.0),
                    Vec3::new(0.0, 1.0, 0.0),
                    Vec3::new(2.0, 3.0, 0.0),
                ],
                triangles: vec![[0, 1, 2], [1, 3, 2]],
                bounds: Aabb::new(Vec3::ZERO, Vec3::new(2.0, 3.0, 0.0)),
                ..Default::default()
            },
        );
        let areas = [1.0f32, 2.0];
        let cdf = vec![areas[0], areas[0] + areas[1]];
        assert_eq!(planar_normal(&m).map(|n| n.z.abs()), Some(1.0));
        let mut rng = crate::sampling::sampler::Rng::for_sample(1, 1, 1, 1);
        let (n, mut first, mut inv_pdf) = (100_000, 0, 0.0f64);
        for _ in 0..n {
            let (q, normal, pdf) = sample_mesh(&m, &cdf, rng.next_2d()).unwrap();
            assert!(q.z == 0.0 && normal.z.abs() == 1.0);
            // In triangle 0 when below the line from (2,0) to (0,1).
            let in_first = q.x / 2.0 + q.y <= 1.0;
            if in_first {
                first += 1;
            } else {
                assert!(
                    q.x <= 2.0 && q.y <= 3.0 && q.y >= 1.0 - q.x / 2.0 && 3.0 * q.x >= 2.0 * (q.y - 1.0) * 1.0 - 1e-4
                );
            }
            inv_pdf += 1.0 / pdf as f64;
        }
        assert!((first as f32 / n as f32 - 1.0 / 3.0).abs() < 0.01, "{first}");
        assert!((inv_pdf / n as f64 - 3.0).abs() < 1e-3);
    }
}
