//! Blender's Sky Texture node, as Cycles makes it. When the graph compiles, the model's
//! data is precomputed as Cycles' `SkyTextureNode::compile` does: Preetham's and
//! Hosek–Wilkie's coefficients for the Sun's direction (`perez.rs`), or for the Single and
//! Multiple Scattering models an image of the sky over elevation and azimuth and the Sun
//! disc's radiance (`single.rs`, `multiple.rs`; Cycles' `SkyLoader` image, 512×256, kept
//! with the op). Each direction is then evaluated as `svm_node_tex_sky` does, in f32 and
//! without allocating.
//!
//! The direction is the node's vector as it comes (Cycles does not normalize it either),
//! z up; the Sun's elevation and rotation are wrapped as Cycles' `simplify_settings` does.

mod multiple;
mod perez;
mod single;

#[cfg(test)]
mod tests;

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::Vec3;

use super::light::XYZ_TO_REC709;
use super::{NodeArgs, Op, Operand};

/// The scattering models' sky image, as Cycles' `SkyLoader` sizes it.
const WIDTH: usize = 512;
const HEIGHT: usize = 256;

/// The Sky Texture node's models (`sky_type`), the default first.
pub(super) const SKY_TYPES: &[&str] = &["MULTIPLE_SCATTERING", "SINGLE_SCATTERING", "PREETHAM", "HOSEK_WILKIE"];

/// The densities the scattering models scale their air, aerosols (dust) and ozone by.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Atmosphere {
    air: f32,
    aerosol: f32,
    ozone: f32,
}

/// The Sun disc's radiance (XYZ) at its lowest and highest points.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SunPixels {
    bottom: Vec3,
    top: Vec3,
}

/// A Sky Texture node: its model's data, its vector and its Color register.
#[derive(Clone, Debug, PartialEq)]
pub struct Sky {
    model: Model,
    pub(super) vector: Operand,
    pub(super) out: u16,
}

#[derive(Clone, Debug, PartialEq)]
enum Model {
    Preetham(perez::Perez),
    Hosek(perez::Perez),
    Scattering(Box<Scattering>),
}

/// What `sky_radiance_nishita` reads: the Sun, and the sky image (XYZ, rows from the
/// bottom).
#[derive(Clone, Debug, PartialEq)]
struct Scattering {
    sun: SunPixels,
    sun_elevation: f32,
    sun_rotation: f32,
    /// The Sun's direction, from its elevation and rotation.
    sun_dir: Vec3,
    /// The disc's angular diameter, negative without a disc.
    angular_diameter: f32,
    sun_intensity: f32,
    /// The lowest elevation the disc shows at (below it the Earth is in the way): minus
    /// the angle below the horizon at which the ground is met.
    lowest_elevation: f32,
    image: Box<[Vec3]>,
}

/// Cycles' `simplify_settings`: the elevation into [−π/2, π/2] with the same position (the
/// rotation turned half round when it passes a pole), the rotation into [0, 2π) and
/// reversed (2π − r), as the kernel reads it.
fn wrap_sun(elevation: f32, rotation: f32) -> (f32, f32) {
    let mut elevation = elevation % TAU;
    let mut rotation = rotation;
    if elevation.abs() >= PI {
        elevation -= 2.0f32.copysign(elevation) * PI;
    }
    if elevation >= FRAC_PI_2 || elevation <= -FRAC_PI_2 {
        elevation = PI.copysign(elevation) - elevation;
        rotation += PI;
    }
    rotation %= TAU;
    if rotation < 0.0 {
        rotation += TAU;
    }
    (elevation, TAU - rotation)
}

/// The op of a Sky Texture line: its settings (a word, a flag and constants) and the
/// model's precomputed data.
pub(super) fn compile(node: &NodeArgs, out: u16) -> Result<Op, String> {
    let number = |name: &str| node.constant(name).map(|v| v.x);
    let model = match node.word("sky_type")? {
        "PREETHAM" => Model::Preetham(perez::preetham(node.constant("sun_direction")?, number("turbidity")?)),
        "HOSEK_WILKIE" => Model::Hosek(perez::hosek(
            node.constant("sun_direction")?,
            number("turbidity")?,
            number("ground_albedo")?,
        )),
        kind => {
            let multiple = kind == "MULTIPLE_SCATTERING";
            let (sun_elevation, sun_rotation) = wrap_sun(number("sun_elevation")?, number("sun_rotation")?);
            // Cycles' `get_sun_size`: a smaller disc loses precision.
            let sun_size = number("sun_size")?.max(0.0005);
            let altitude = number("altitude")?;
            let air = Atmosphere {
                air: number("air_density")?,
                aerosol: number("aerosol_density")?,
                ozone: number("ozone_density")?,
            };
            let (sun, image) = if multiple {
                let sun = multiple::sun(&air, sun_elevation, sun_size, altitude);
                (sun, multiple::texture(&air, sun_elevation, altitude))
            } else {
                let sun = single::sun(&air, sun_elevation, sun_size, altitude);
                (sun, single::texture(&air, sun_elevation, altitude))
            };
            Model::Scattering(Box::new(Scattering {
                sun,
                sun_elevation,
                sun_rotation,
                sun_dir: spherical_to_direction(sun_elevation - FRAC_PI_2, sun_rotation - FRAC_PI_2),
                angular_diameter: if node.flag("sun_disc")? { sun_size } else { -1.0 },
                sun_intensity: number("sun_intensity")?,
                lowest_elevation: -multiple::earth_intersection_angle(altitude),
                image: image.into_boxed_slice(),
            }))
        }
    };
    Ok(Op::Sky(Box::new(Sky {
        model,
        vector: node.input("vector")?,
        out,
    })))
}

/// Cycles' `direction_to_spherical`: the polar angle from +z and the azimuth from +x.
fn direction_to_spherical(dir: Vec3) -> (f32, f32) {
    (dir.z.clamp(-1.0, 1.0).acos(), dir.y.atan2(dir.x))
}

fn spherical_to_direction(theta: f32, phi: f32) -> Vec3 {
    Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
}

/// XYZ to the scene's linear Rec.709, negative channels clamped (`xyz_to_rgb_clamped`).
fn xyz_to_rgb(xyz: Vec3) -> Vec3 {
    let m = XYZ_TO_REC709;
    Vec3::new(
        Vec3::from(m[0]).dot(xyz),
        Vec3::from(m[1]).dot(xyz),
        Vec3::from(m[2]).dot(xyz),
    )
    .max(Vec3::ZERO)
}

impl Sky {
    /// The Sun disc's direction and angular radius, when the model draws one (the world
    /// samples it as a light of its own, as Cycles' sun-in-sky sampling does).
    pub fn sun_disc(&self) -> Option<(Vec3, f32)> {
        match &self.model {
            Model::Scattering(s) if s.angular_diameter > 0.0 => Some((s.sun_dir, 0.5 * s.angular_diameter)),
            _ => None,
        }
    }

    /// The sky's colour in direction `dir`.
    #[inline]
    pub fn eval(&self, dir: Vec3) -> Vec3 {
        match &self.model {
            Model::Preetham(p) => p.preetham(dir),
            Model::Hosek(p) => p.hosek(dir),
            Model::Scattering(s) => s.eval(dir),
        }
    }
}

impl Scattering {
    /// `sky_radiance_nishita`: the Sun disc (limb-darkened) where `dir` meets it above the
    /// ground, plus the sky image.
    fn eval(&self, dir: Vec3) -> Vec3 {
        let (theta, phi) = direction_to_spherical(dir);
        // Cycles' `precise_angle`, exact near the Sun where acos of a dot is not.
        let sun_angle = 2.0 * (dir - self.sun_dir).length().atan2((dir + self.sun_dir).length());
        let half = self.angular_diameter * 0.5;
        let elevation = FRAC_PI_2 - theta;
        let mut xyz = Vec3::ZERO;
        if self.angular_diameter >= 0.0 && sun_angle < half && elevation > self.lowest_elevation {
            let y = (elevation - self.sun_elevation) / self.angular_diameter + 0.5;
            let limb_darkening = 1.0 - 0.6 * (1.0 - (1.0 - (sun_angle / half).powi(2)).sqrt());
            let sun = self.sun.bottom + (self.sun.top - self.sun.bottom) * y;
            xyz = sun * self.sun_intensity * limb_darkening;
        }
        xyz_to_rgb(xyz + self.sky(phi, elevation))
    }

    /// The sky image (XYZ) at azimuth `phi` and `elevation`.
    fn sky(&self, phi: f32, elevation: f32) -> Vec3 {
        let x = (-phi - FRAC_PI_2 + self.sun_rotation) * (1.0 / TAU);
        let x = x - x.floor();
        // The image has more rows near the horizon: undo its elevation mapping.
        let y = (elevation.abs() * (2.0 / PI)).sqrt().copysign(elevation) * 0.5 + 0.5;
        self.lookup(x, y)
    }

    /// The sky image (XYZ) in direction `dir`, without the Sun.
    #[cfg(test)]
    fn lookup_dir(&self, dir: Vec3) -> Vec3 {
        let (theta, phi) = direction_to_spherical(dir);
        self.sky(phi, FRAC_PI_2 - theta)
    }

    /// Cycles' bilinear image lookup with Extend (texel centres at (i + ½)/W).
    fn lookup(&self, u: f32, v: f32) -> Vec3 {
        let x = u * WIDTH as f32 - 0.5;
        let y = v * HEIGHT as f32 - 0.5;
        let (fx, fy) = (x.floor(), y.floor());
        let (tx, ty) = (x - fx, y - fy);
        let clamp = |i: f32, n: usize| (i.max(0.0) as usize).min(n - 1);
        let (x0, x1) = (clamp(fx, WIDTH), clamp(fx + 1.0, WIDTH));
        let (y0, y1) = (clamp(fy, HEIGHT), clamp(fy + 1.0, HEIGHT));
        let at = |x: usize, y: usize| self.image[y * WIDTH + x];
        (1.0 - ty) * ((1.0 - tx) * at(x0, y0) + tx * at(x1, y0)) + ty * ((1.0 - tx) * at(x0, y1) + tx * at(x1, y1))
    }
}
