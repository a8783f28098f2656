//! The world: the light that arrives from every direction a ray leaves the scene by, as
//! Blender's World gives it. Its shader graph is evaluated per direction (a constant graph
//! once), hidden from the ray kinds its visibility excludes, and, when it varies over
//! directions, sampled as a light through an importance map, as Cycles' background light is:
//! the graph evaluated at the centres of an equirectangular grid, weighted by the rows'
//! solid angle, sampled as a piecewise-constant distribution.

use crate::material::nodes::{CameraSpace, NodeProgram, PathInfo, ShadingPoint};
use crate::material::texture::ImageTexture;
use crate::math::{Vec2, Vec3};
use crate::sampling::distribution::Distribution2D;
use crate::scene::desc::{SettingsDesc, WorldSampling};
use rayon::prelude::*;
use std::f32::consts::PI;
use std::sync::Arc;

/// Cycles' map width when no environment image sets its size (`Sampling Method: Auto`);
/// the height is half.
const DEFAULT_MAP_WIDTH: u32 = 1024;

#[derive(Clone, Debug)]
pub struct World {
    /// The radiance in every direction, when the graph does not depend on it (or there is
    /// none: the settings' background colour × strength).
    constant: Option<Vec3>,
    graph: Option<Arc<NodeProgram>>,
    /// Which kinds of rays see it (Cycles' `SHADER_EXCLUDE_*` of the background).
    camera: bool,
    diffuse: bool,
    glossy: bool,
    transmission: bool,
    sampling: WorldSampling,
    map: Option<ImportanceMap>,
}

/// The world's radiance tabulated over the equirectangular grid, as a distribution.
#[derive(Clone, Debug)]
struct ImportanceMap {
    distribution: Distribution2D,
    /// The mean radiance over the sphere (of the channels' average).
    mean: f32,
}

impl World {
    /// The world of the settings; `load` loads an image a graph names (into the scene's
    /// list). Errors are the graph compiler's.
    pub fn new(settings: &SettingsDesc, load: &mut crate::material::nodes::ImageLoader) -> Result<World, String> {
        let d = &settings.world;
        let mut world = World {
            constant: Some(settings.background_color * settings.background_strength),
            graph: None,
            camera: d.camera,
            diffuse: d.diffuse,
            glossy: d.glossy,
            transmission: d.transmission,
            sampling: d.sampling,
            map: None,
        };
        if !d.nodes.is_empty() {
            let program = NodeProgram::compile_with(&d.nodes, load)?;
            if program.is_constant() {
                let at = ShadingPoint::background(Vec3::Z, PathInfo::default(), CameraSpace::default());
                world.constant = Some(program.emission(&at, &[]));
            } else {
                world.constant = None;
                world.graph = Some(Arc::new(program));
            }
        }
        Ok(world)
    }

    /// Builds the importance map once the scene's images are loaded, when the world varies
    /// over directions, is sampled, and every ray kind sees it. A world hidden from some
    /// rays is left to the rays that leave the scene, where the visibility test is exact.
    pub fn prepare(&mut self, images: &[ImageTexture], camera: CameraSpace) {
        let Some(graph) = self.graph.as_deref() else {
            return;
        };
        let (w, h) = match self.sampling {
            WorldSampling::None => return,
            WorldSampling::Manual(w) => (w.max(2), (w / 2).max(1)),
            WorldSampling::Automatic => graph
                .environment_size(images)
                .filter(|&(w, h)| w > 0 && h > 0)
                .unwrap_or((DEFAULT_MAP_WIDTH, DEFAULT_MAP_WIDTH / 2)),
        };
        if !(self.diffuse && self.glossy && self.transmission) {
            return;
        }
        let (w, h) = (w as usize, h as usize);
        let values: Vec<f32> = (0..h)
            .into_par_iter()
            .flat_map_iter(|y| {
                let v = (y as f32 + 0.5) / h as f32;
                let sin_theta = (PI * v).sin();
                (0..w).map(move |x| {
                    let u = (x as f32 + 0.5) / w as f32;
                    let at = ShadingPoint::background(equirectangular_to_direction(u, v), PathInfo::default(), camera);
                    // Cycles weighs by the channels' average, so coloured maps keep their hues'
                    // share of the samples.
                    graph.emission(&at, images).element_sum() / 3.0 * sin_theta
                })
            })
            .collect();
        let distribution = Distribution2D::new(&values, w, h);
        // A map of one value everywhere (a Light Path mix: the map sees no camera ray)
        // would only sample uniformly, which BSDF sampling already does better; Cycles keeps
        // its background light off for worlds that do not vary over space.
        if distribution.integral() <= 0.0 || uniform_rows(&values, w, h) {
            return;
        }
        // ∫ L dω = 2π² ∫∫ L sin θ du dv.
        let mean = 2.0 * PI * PI * distribution.integral() / (4.0 * PI);
        self.map = Some(ImportanceMap { distribution, mean });
    }

    /// Whether next-event estimation samples the world.
    pub fn is_light(&self) -> bool {
        self.map.is_some()
    }

    /// Whether the radiance is the same in every direction for every ray.
    pub fn constant(&self) -> Option<Vec3> {
        self.constant
            .filter(|_| self.camera && self.diffuse && self.glossy && self.transmission)
    }

    /// The radiance a camera ray that leaves the scene meets, when it is the same for all.
    pub fn camera_constant(&self) -> Option<Vec3> {
        if !self.camera {
            return Some(Vec3::ZERO);
        }
        self.constant
    }

    /// A direction-independent stand-in for the world (its mean radiance over the sphere,
    /// or the constant), for what reads the world as one colour (Whitted's ambient term).
    pub fn average(&self, images: &[ImageTexture], camera: CameraSpace) -> Vec3 {
        if let Some(c) = self.constant {
            return c;
        }
        let graph = self.graph.as_deref().expect("a world without a constant has a graph");
        // A coarse grid over the sphere, weighted by solid angle.
        let (w, h) = (64, 32);
        let (mut sum, mut weight) = (Vec3::ZERO, 0.0);
        for y in 0..h {
            let v = (y as f32 + 0.5) / h as f32;
            let s = (PI * v).sin();
            for x in 0..w {
                let u = (x as f32 + 0.5) / w as f32;
                let at = ShadingPoint::background(equirectangular_to_direction(u, v), PathInfo::default(), camera);
                sum += graph.emission(&at, images) * s;
                weight += s;
            }
        }
        sum / weight
    }

    /// The radiance along the unit direction `dir` for a ray of kind `path` (black for a
    /// kind the world is hidden from).
    #[inline]
    pub fn radiance(&self, dir: Vec3, path: PathInfo, images: &[ImageTexture], camera: CameraSpace) -> Vec3 {
        if !self.visible_to(path.flags) {
            return Vec3::ZERO;
        }
        self.eval(dir, path, images, camera)
    }

    /// The radiance along `dir` as next-event estimation reads it (Cycles evaluates the
    /// light's shader with no ray kind).
    #[inline]
    pub fn eval(&self, dir: Vec3, path: PathInfo, images: &[ImageTexture], camera: CameraSpace) -> Vec3 {
        match (&self.constant, &self.graph) {
            (Some(c), _) => *c,
            (None, Some(g)) => g.emission(&ShadingPoint::background(dir, path, camera), images),
            (None, None) => Vec3::ZERO,
        }
    }

    /// Cycles' `is_light_shader_visible_to_path` for the background.
    #[inline]
    fn visible_to(&self, flags: u8) -> bool {
        let has = |f: u8| flags & f != 0;
        !((!self.camera && has(PathInfo::CAMERA))
            || (!self.diffuse && has(PathInfo::DIFFUSE))
            || (!self.glossy && has(PathInfo::GLOSSY) && has(PathInfo::REFLECT))
            || (!self.transmission && has(PathInfo::TRANSMIT)))
    }

    /// A direction drawn by `u` in proportion to the importance map, and its solid-angle
    /// pdf; `None` when the world is not a light or the sample falls where the map is 0.
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        let map = self.map.as_ref()?;
        let (uv, pdf) = map.distribution.sample(u);
        let sin_theta = (PI * uv.y).sin();
        if pdf <= 0.0 || sin_theta <= 0.0 {
            return None;
        }
        Some((
            equirectangular_to_direction(uv.x, uv.y),
            pdf / (2.0 * PI * PI * sin_theta),
        ))
    }

    /// The solid-angle pdf of [`World::sample`] drawing `dir`.
    #[inline]
    pub fn pdf(&self, dir: Vec3) -> f32 {
        let Some(map) = self.map.as_ref() else {
            return 0.0;
        };
        let uv = direction_to_equirectangular(dir);
        let sin_theta = (PI * uv.y).sin();
        if sin_theta <= 0.0 {
            return 0.0;
        }
        map.distribution.pdf(uv) / (2.0 * PI * PI * sin_theta)
    }

    /// How much light the world gives a surface, for light selection: the irradiance a
    /// uniform world of its mean radiance gives a plane (π × mean).
    pub fn importance(&self) -> f32 {
        self.map.as_ref().map_or(0.0, |m| PI * m.mean)
    }

    /// Its power as light selection by power weighs it: that irradiance over the scene's
    /// cross-section, as the sun's is.
    pub fn power(&self, scene_radius: f32) -> f32 {
        self.importance() * PI * scene_radius * scene_radius
    }
}

/// Whether every row of the grid holds one value (the sin θ weights aside, which differ
/// between rows): a world that is the same in every direction.
fn uniform_rows(values: &[f32], w: usize, h: usize) -> bool {
    let unweighted = |y: usize, x: usize| values[y * w + x] / (PI * (y as f32 + 0.5) / h as f32).sin();
    let first = unweighted(0, 0);
    (0..h).all(|y| (0..w).all(|x| (unweighted(y, x) - first).abs() <= 1e-6 * first.abs()))
}

/// Cycles' `equirectangular_to_direction`: u = 0 and 1 look along −X, 0.25 along +Y and
/// 0.5 along +X; v = 0 at −Z and 1 at +Z.
#[inline]
pub fn equirectangular_to_direction(u: f32, v: f32) -> Vec3 {
    let phi = PI - 2.0 * PI * u;
    let theta = PI - PI * v;
    let (sin_t, cos_t) = theta.sin_cos();
    let (sin_p, cos_p) = phi.sin_cos();
    Vec3::new(sin_t * cos_p, sin_t * sin_p, cos_t)
}

/// Cycles' `direction_to_equirectangular`, the inverse of [`equirectangular_to_direction`].
#[inline]
pub fn direction_to_equirectangular(dir: Vec3) -> Vec2 {
    let len = dir.length();
    if len == 0.0 {
        return Vec2::ZERO;
    }
    let u = (dir.y.atan2(dir.x) - PI) / (-2.0 * PI);
    let v = ((dir.z / len).clamp(-1.0, 1.0).acos() - PI) / -PI;
    Vec2::new(u, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equirectangular_round_trips_and_matches_cycles_axes() {
        // The image's centre looks along +X.
        let d = equirectangular_to_direction(0.5, 0.5);
        assert!((d - Vec3::X).length() < 1e-6, "{d}");
        assert!((equirectangular_to_direction(0.25, 0.5) - Vec3::Y).length() < 1e-6);
        assert!((equirectangular_to_direction(0.3, 1.0) - Vec3::Z).length() < 1e-6);
        for (u, v) in [(0.1, 0.2), (0.7, 0.9), (0.45, 0.5)] {
            let uv = direction_to_equirectangular(equirectangular_to_direction(u, v));
            assert!((uv - Vec2::new(u, v)).length() < 1e-5, "{uv}");
        }
    }
}
