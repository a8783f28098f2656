//! The passes besides the colour, as Cycles writes them ([`PixelPasses`]).
//!
//! The denoiser's guides ("Denoising Albedo", "Denoising Normal") are the albedo and normal
//! of the first surface of each camera path that is not mostly specular. A path goes on
//! through mirrors, glass and other surfaces of which at least three quarters of the
//! closures' weight is specular (rougher than 0.075 counts as diffuse), multiplying the
//! albedo it carries by their specular albedo, so that the guides show what a mirror
//! reflects; the world and emission it meets before it stops add to the albedo. The normal
//! is the closures' weighted mean, in camera space.
//!
//! The data passes ("Depth", "Normal", "Object Index") are those of the first surface that
//! is less than half transparent.
//!
//! Traced as a pass of its own over the render's camera rays and hits: the paths go on as
//! the render's do (the BSDF sampled, the bounce limits and Russian roulette, through the
//! path tracer's own `next_ray`), so the passes have the same expected value as Cycles',
//! and the render's hot loop carries nothing for them.

use super::{shade_met, PathState, PathTracer, ScalarVertex, Shaded};
use crate::accel::{Hit, TraversalStats};
use crate::film::PixelPasses;
use crate::material::bsdf::{Bsdf, Closure};
use crate::material::closures::Shading;
use crate::material::nodes::GraphLobes;
use crate::material::HitSpace;
use crate::math::{Ray, Vec3};
use crate::sampling::sampler::Rng;
use crate::scene::Scene;
use crate::shape::SurfaceInteraction;

/// The buffers of [`PathTracer::passes`], kept by the caller from tile to tile.
#[derive(Clone, Debug, Default)]
pub struct PassScratch {
    surface: SurfaceInteraction,
    shading: Shading,
    graph: GraphLobes,
}

/// Cycles' `pass_alpha_threshold`: the data passes skip surfaces more transparent.
const ALPHA_THRESHOLD: f32 = 0.5;

impl PathTracer {
    /// The passes of the path that starts with `ray` (whose closest hit is `hit`), drawing
    /// its random choices from `rng`. `first`: the ray is its pixel's first sample, which
    /// alone writes the depth and the object index; `transparent_film`: a camera ray that
    /// meets nothing shows no world, and adds no albedo.
    pub fn passes(
        &self,
        scene: &Scene,
        ray: &Ray,
        hit: Option<Hit>,
        rng: &mut Rng,
        (first, transparent_film): (bool, bool),
        work: &mut PassScratch,
    ) -> PixelPasses {
        let mut out = PixelPasses::default();
        let mut st = PathState::new(0);
        // What Cycles calls `denoising_feature_throughput`; `st.throughput` is the path's.
        let mut carried = Vec3::ONE;
        // Whether the guides, and the data passes, are still to be written.
        let (mut guides, mut data) = (true, true);
        let (mut ray, mut hit) = (*ray, hit);
        let mut stats = TraversalStats::default();
        loop {
            // The light this segment meets (lights, the world, emission), as the render
            // adds it, joins the albedo while the guides are still to be taken.
            let before = st.l;
            if guides {
                self.light_hits(scene, &ray, hit.map_or(f32::INFINITY, |h| h.t), &mut st);
            }
            let Some(h) = hit else {
                if guides && !(st.depth == 0 && transparent_film) {
                    self.add_world(scene, &mut st, ray.dir);
                    out.albedo += carried * (st.l - before);
                }
                break;
            };
            let si = &mut work.surface;
            let met = self.meet(scene, &ray, h, st.path_info(h.t), si, &mut work.graph);
            let at = shade_met(
                scene,
                si,
                &met,
                self.blur_alpha(st.min_ray_pdf),
                &work.graph,
                &mut work.shading,
            );
            let shading = &work.shading;
            let bsdf = &shading.bsdf;
            if data && st.depth == 0 && opacity(bsdf) >= ALPHA_THRESHOLD {
                data = false;
                out.normal = at.frame.to_world(mean_normal(bsdf).unwrap_or(Vec3::Z));
                if first {
                    out.depth = scene.camera_space().to_camera.transform_point3(si.p).z;
                    out.object = scene.hit_space(si).object_info().pass_index;
                }
            }
            if guides {
                out.guide_depth += carried.element_sum() / 3.0 * h.t;
                if shading.emission != Vec3::ZERO {
                    let w = self.emission_weight(scene, si, &st);
                    let arrival = st.depth as i32 - 1;
                    self.add(&mut st, shading.emission * w, arrival);
                }
                out.albedo += carried * (st.l - before);
                match self.guide_vertex(scene, bsdf, &at, &mut out, carried) {
                    Some(specular) => carried *= specular,
                    None => guides = false,
                }
            }
            // The path goes on while the guides or the data passes wait for a surface.
            if !(guides || data && st.depth == 0) || !st.scatter_ok {
                break;
            }
            let here = Shaded::of(si, at.n, bsdf);
            let u = (rng.next_f32(), rng.next_2d());
            let Some(next) = self.next_ray(&mut st, rng, (si, &at, bsdf, here), u) else {
                break;
            };
            ray = next;
            hit = scene.intersect(&ray, &mut stats);
        }
        out
    }

    /// Cycles' `film_write_denoising_features_surface` at a vertex: when no more than
    /// three quarters of the closures' weight is specular, writes the guides to `out`
    /// (`carried` times the diffuse albedo; the mean normal in camera space) and returns
    /// `None`; otherwise the specular albedo the guides carry on with.
    fn guide_vertex(
        &self,
        scene: &Scene,
        bsdf: &Bsdf,
        at: &ScalarVertex,
        out: &mut PixelPasses,
        carried: Vec3,
    ) -> Option<Vec3> {
        let (mut normal, mut weight, mut diffuse_weight) = (Vec3::ZERO, 0.0, 0.0);
        let (mut diffuse, mut specular) = (Vec3::ZERO, Vec3::ZERO);
        for i in 0..bsdf.lobes().len() {
            let lobe = bsdf.guide_lobe(i, at.wo_l);
            // Cycles' `sample_weight`: the closure's average albedo.
            let w = lobe.albedo.element_sum() / 3.0;
            normal += lobe.normal * w;
            weight += w;
            if lobe.diffuse {
                diffuse += lobe.albedo;
                diffuse_weight += w;
            } else {
                specular += lobe.albedo;
            }
        }
        if weight != 0.0 && diffuse_weight * 4.0 <= weight {
            return Some(specular);
        }
        if weight != 0.0 {
            let n = at.frame.to_world(normal / weight);
            out.guide_normal = scene.camera_space().to_camera.transform_vector3(n);
        }
        out.albedo += carried * diffuse;
        None
    }
}

/// One less the share of the closures' weight that is Transparent.
fn opacity(bsdf: &Bsdf) -> f32 {
    let through: Vec3 = bsdf
        .lobes()
        .iter()
        .filter(|l| l.closure == Closure::Transparent)
        .map(|l| l.weight)
        .sum();
    1.0 - through.element_sum() / 3.0
}

/// Cycles' `surface_shader_average_normal`: the closures' normals weighted by their mean
/// weight, unit, in the shading frame (`None` without closures).
fn mean_normal(bsdf: &Bsdf) -> Option<Vec3> {
    let n: Vec3 = (0..bsdf.lobes().len())
        .map(|i| bsdf.lobe_normal(i) * (bsdf.lobes()[i].weight.element_sum() / 3.0).abs())
        .sum();
    (n != Vec3::ZERO).then(|| n.normalize())
}
