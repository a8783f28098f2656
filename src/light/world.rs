//! The world: the light that arrives from every direction a ray leaves the scene by, as
//! Blender's World gives it. Its shader graph is evaluated per direction (a constant graph
//! once), hidden from the ray kinds its visibility excludes, and, when it varies over
//! directions, sampled as a light through an importance map, as Cycles' background light is:
//! the graph evaluated at the centres of an equirectangular grid, weighted by the rows'
//! solid angle, sampled as a piecewise-constant distribution.

use crate::material::bsdf::Excluded;
use crate::material::nodes::{
    direction_to_equirectangular, equirectangular_to_direction, CameraSpace, NodeProgram, PathInfo, ShadingPoint,
};
use crate::material::texture::ImageTexture;
use crate::math::{Frame, Vec2, Vec3};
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

/// How next-event estimation draws the world: the importance map (the world's radiance
/// tabulated over the equirectangular grid) and, for a Sky Texture's Sun disc, the disc's
/// cone, each chosen in proportion to the light it holds.
#[derive(Clone, Debug)]
struct ImportanceMap {
    /// `None` when the Sun holds all the light.
    distribution: Option<Distribution2D>,
    sun: Option<SunCone>,
    /// The probability of drawing from the Sun's cone rather than the map.
    p_sun: f32,
    /// The mean radiance over the sphere (of the channels' average).
    mean: f32,
}

/// The Sun disc as a cone of directions: the frame about its axis and its angular radius.
/// The map leaves its texels out, so that each holds light once. The disc is a fraction of
/// a degree across, where `1 − cos` loses most of an f32's digits: the cone is sampled and
/// tested by half-angle sines instead, so that every direction it draws is inside it.
#[derive(Clone, Copy, Debug)]
struct SunCone {
    frame: Frame,
    radius: f32,
    /// sin(radius / 2).
    sin_half: f32,
}

impl SunCone {
    fn new(axis: Vec3, radius: f32) -> SunCone {
        SunCone {
            frame: Frame::from_normal(axis),
            radius,
            sin_half: (0.5 * radius).sin(),
        }
    }

    /// Whether `dir` is inside, by Cycles' `precise_angle`.
    #[inline]
    fn contains(&self, dir: Vec3) -> bool {
        let c = self.frame.z;
        2.0 * (dir - c).length().atan2((dir + c).length()) < self.radius
    }

    /// Uniform over the cone's solid angle: 1 − cos θ = u·(1 − cos r), as sin²(θ/2).
    #[inline]
    fn sample(&self, u: Vec2) -> Vec3 {
        let s = u.x.sqrt() * self.sin_half;
        let (cos_t, sin_t) = (1.0 - 2.0 * s * s, 2.0 * s * (1.0 - s * s).max(0.0).sqrt());
        let (sin_p, cos_p) = (2.0 * PI * u.y).sin_cos();
        // Rounding may put a rim sample a hair outside, where `pdf` would not count it: the
        // axis stands in for it.
        let d = self.frame.to_world(Vec3::new(sin_t * cos_p, sin_t * sin_p, cos_t));
        if self.contains(d) {
            d
        } else {
            self.frame.z
        }
    }

    /// 2π(1 − cos r) = 4π sin²(r/2).
    #[inline]
    fn solid_angle(&self) -> f32 {
        4.0 * PI * self.sin_half * self.sin_half
    }
}

impl World {
    /// The world of the settings; `load` loads an image a graph names (into the scene's
    /// list). Errors are the graph compiler's. [`World::prepare`] must follow.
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
            world.constant = None;
            world.graph = Some(Arc::new(NodeProgram::compile_with(&d.nodes, load)?));
        }
        Ok(world)
    }

    /// Once the scene's images are loaded: folds a graph that is the same in every
    /// direction into its constant (with its images: a constant vector may look one up),
    /// and builds the importance map when the world varies over directions and is sampled.
    pub fn prepare(&mut self, images: &[ImageTexture], camera: CameraSpace) {
        let Some(graph) = self.graph.as_deref() else {
            return;
        };
        if graph.is_constant() {
            let at = ShadingPoint::background(Vec3::Z, PathInfo::default(), camera);
            self.constant = Some(graph.emission(&at, images));
            self.graph = None;
            return;
        }
        let (w, h) = match self.sampling {
            WorldSampling::None => return,
            WorldSampling::Manual(w) => (w.max(2), (w / 2).max(1)),
            WorldSampling::Automatic => graph
                .environment_size(images)
                .filter(|&(w, h)| w > 0 && h > 0)
                .unwrap_or((DEFAULT_MAP_WIDTH, DEFAULT_MAP_WIDTH / 2)),
        };
        let (w, h) = (w as usize, h as usize);
        let sun = graph.sun_disc().map(|(dir, radius)| SunCone::new(dir, radius));
        let in_sun = |d: Vec3| sun.is_some_and(|s| s.contains(d));
        let values: Vec<f32> = (0..h)
            .into_par_iter()
            .flat_map_iter(|y| {
                (0..w).map(move |x| {
                    let (d, sin_theta) = cell_centre(x, y, w, h);
                    if in_sun(d) {
                        return 0.0;
                    }
                    let at = ShadingPoint::background(d, PathInfo::default(), camera);
                    // Cycles weighs by the channels' average, so coloured maps keep their hues'
                    // share of the samples.
                    graph.emission(&at, images).element_sum() / 3.0 * sin_theta
                })
            })
            .collect();
        let distribution = Distribution2D::new(&values, w, h);
        // ∫ L dω = 2π² ∫∫ L sin θ du dv.
        let map_power = 2.0 * PI * PI * distribution.integral();
        // The Sun's light: its centre's radiance over its solid angle.
        let sun_power = sun.map_or(0.0, |s| {
            let at = ShadingPoint::background(s.frame.z, PathInfo::default(), camera);
            graph.emission(&at, images).element_sum() / 3.0 * s.solid_angle()
        });
        // A map of one value everywhere (a Light Path mix: the map sees no camera ray)
        // would only sample uniformly, which BSDF sampling already does better; Cycles keeps
        // its background light off for worlds that do not vary over space.
        let map_useful = distribution.integral() > 0.0 && !uniform_rows(&values, w, h);
        if !map_useful && sun_power <= 0.0 {
            return;
        }
        let sun_power = sun_power.max(0.0);
        self.map = Some(ImportanceMap {
            p_sun: sun_power / (sun_power + map_power),
            sun: sun.filter(|_| sun_power > 0.0),
            distribution: (distribution.integral() > 0.0).then_some(distribution),
            mean: (map_power + sun_power) / (4.0 * PI),
        });
    }

    /// The kinds of closures next-event estimation of the world leaves out: those of the
    /// rays it is hidden from.
    pub fn excluded(&self) -> Excluded {
        Excluded {
            diffuse: !self.diffuse,
            glossy: !self.glossy,
            transmission: !self.transmission,
        }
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
            for x in 0..w {
                let (d, sin_theta) = cell_centre(x, y, w, h);
                sum += graph.emission(&ShadingPoint::background(d, PathInfo::default(), camera), images) * sin_theta;
                weight += sin_theta;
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

    /// A direction drawn by `u` (from the Sun's cone or the importance map) and its
    /// solid-angle pdf, which counts both ways of drawing it; `None` when the world is not
    /// a light or the sample falls where it has no light.
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        let m = self.map.as_ref()?;
        let (dir, pdf) = match (m.sun, &m.distribution) {
            (Some(sun), _) if u.x < m.p_sun => {
                let u = Vec2::new((u.x / m.p_sun).min(1.0 - f32::EPSILON), u.y);
                let dir = sun.sample(u);
                (dir, m.pdf(dir))
            }
            (_, Some(d)) => {
                let u = Vec2::new(((u.x - m.p_sun) / (1.0 - m.p_sun)).clamp(0.0, 1.0 - f32::EPSILON), u.y);
                // The map's density comes with its sample: no trip back through atan2 and acos.
                let (uv, pdf_uv) = d.sample(u);
                let dir = equirectangular_to_direction(uv);
                (dir, m.sun_pdf(dir) + (1.0 - m.p_sun) * map_density(pdf_uv, uv.y))
            }
            _ => return None,
        };
        (pdf > 0.0).then_some((dir, pdf))
    }

    /// The solid-angle pdf of [`World::sample`] drawing `dir`.
    #[inline]
    pub fn pdf(&self, dir: Vec3) -> f32 {
        self.map.as_ref().map_or(0.0, |m| m.pdf(dir))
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

impl ImportanceMap {
    /// The mixture of the Sun's uniform cone and the map's density at `dir`.
    #[inline]
    fn pdf(&self, dir: Vec3) -> f32 {
        let map = self.distribution.as_ref().map_or(0.0, |d| {
            let uv = direction_to_equirectangular(dir);
            map_density(d.pdf(uv), uv.y)
        });
        self.sun_pdf(dir) + (1.0 - self.p_sun) * map
    }

    /// The Sun's share of the mixture's density at `dir`.
    #[inline]
    fn sun_pdf(&self, dir: Vec3) -> f32 {
        match self.sun {
            Some(s) if s.contains(dir) => self.p_sun / s.solid_angle(),
            _ => 0.0,
        }
    }
}

/// The solid-angle density of the map's density `pdf_uv` over the unit square at height
/// `v`: dω = 2π² sin θ du dv.
#[inline]
fn map_density(pdf_uv: f32, v: f32) -> f32 {
    let sin_theta = (PI * v).sin();
    if sin_theta > 0.0 {
        pdf_uv / (2.0 * PI * PI * sin_theta)
    } else {
        0.0
    }
}

/// The direction through the centre of cell `(x, y)` of a `w` × `h` equirectangular grid
/// (rows from v = 0, the nadir), and sin θ there, the cell's share of solid angle.
#[inline]
fn cell_centre(x: usize, y: usize, w: usize, h: usize) -> (Vec3, f32) {
    let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
    (equirectangular_to_direction(uv), row_sin(y, h))
}

/// sin θ at the centre of row `y` of `h`.
#[inline]
fn row_sin(y: usize, h: usize) -> f32 {
    (PI * ((y as f32 + 0.5) / h as f32)).sin()
}

/// Whether every row of the grid holds one value (the sin θ weights aside, which differ
/// between rows): a world that is the same in every direction.
fn uniform_rows(values: &[f32], w: usize, h: usize) -> bool {
    let unweighted = |y: usize, x: usize| values[y * w + x] / row_sin(y, h);
    let first = unweighted(0, 0);
    (0..h).all(|y| (0..w).all(|x| (unweighted(y, x) - first).abs() <= 1e-6 * first.abs()))
}
