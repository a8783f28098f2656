//! The Multiple Scattering sky (Blender 5.0's default): Fernando García Liñán's spectral
//! atmosphere with four wavelengths and a fitted multiple-scattering term, as Cycles
//! precomputes it (`intern/sky/source/sky_multiple_scattering.cpp`): a transmittance table,
//! then the in-scattered light of every texel of the sky image, and the Sun's two disc
//! pixels. In f32 as Cycles computes it, so that the texels are Cycles'. Distances are km.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::{Vec3, Vec4};
use rayon::prelude::*;

use super::{Atmosphere, SunPixels, HEIGHT, WIDTH};

const GROUND_ALBEDO: f32 = 0.3;
const PHASE_ISOTROPIC: f32 = 1.0 / (4.0 * PI);
const RAYLEIGH_PHASE_SCALE: f32 = (3.0 / 16.0) / PI;
/// Aerosols' anisotropy.
const G: f32 = 0.8;
const EARTH_RADIUS: f32 = 6371.0;
const ATMOSPHERE_THICKNESS: f32 = 100.0;
const ATMOSPHERE_RADIUS: f32 = EARTH_RADIUS + ATMOSPHERE_THICKNESS;
const TRANSMITTANCE_STEPS: usize = 64;
const IN_SCATTERING_STEPS: usize = 64;
const LUT_X: usize = 256;
const LUT_Y: usize = 64;

// Spectral data at 630, 560, 490 and 430 nm (an urban area).
const SUN_SPECTRAL_IRRADIANCE: Vec4 = Vec4::new(1.679, 1.828, 1.986, 1.307);
const MOLECULAR_SCATTERING_BASE: Vec4 = Vec4::new(6.605e-3, 1.067e-2, 1.842e-2, 3.156e-2);
const OZONE_ABSORPTION_CROSS_SECTION: Vec4 = Vec4::new(3.472e-25, 3.914e-25, 1.349e-25, 11.03e-27);
/// The mean of monthly mean ozone columns (Dobson units).
const OZONE_MEAN_DOBSON: f32 = 334.5;
const AEROSOL_ABSORPTION_CROSS_SECTION: Vec4 = Vec4::new(2.8722e-24, 4.6168e-24, 7.9706e-24, 1.3578e-23);
const AEROSOL_SCATTERING_CROSS_SECTION: Vec4 = Vec4::new(1.5908e-22, 1.7711e-22, 2.0942e-22, 2.4033e-22);
const AEROSOL_BASE_DENSITY: f32 = 1.3681e20;
const AEROSOL_BACKGROUND_DENSITY: f32 = 2e6;
const AEROSOL_HEIGHT_SCALE: f32 = 0.73;
/// The four wavelengths to XYZ.
#[allow(clippy::excessive_precision)]
const SPECTRAL_XYZ: [Vec3; 4] = [
    Vec3::new(53.386917738564668023, 22.981337506691024754, 0.0),
    Vec3::new(43.904844466369358263, 71.347795700053393866, 0.102506867965741307),
    Vec3::new(1.6137278251608962005, 18.422960591455485011, 31.742921188390805758),
    Vec3::new(20.762668673810577145, 2.3614213523314368527, 110.48009643252140334),
];

fn sqr(x: f32) -> f32 {
    x * x
}

fn mix4(a: Vec4, b: Vec4, t: f32) -> Vec4 {
    a + t * (b - a)
}

fn exp4(v: Vec4) -> Vec4 {
    Vec4::new(v.x.exp(), v.y.exp(), v.z.exp(), v.w.exp())
}

fn spectral_to_xyz(l: Vec4) -> Vec3 {
    let mut xyz = Vec3::ZERO;
    for (i, row) in SPECTRAL_XYZ.iter().enumerate() {
        xyz += *row * l[i];
    }
    xyz
}

/// The Sun's direction at a zenith cosine, in the xz plane (azimuth π).
fn sun_direction(cos_theta: f32) -> Vec3 {
    Vec3::new(-(1.0 - cos_theta * cos_theta).sqrt(), 0.0, cos_theta)
}

/// The distance along `dir` to the sphere of `radius` about the Earth's centre: the far
/// side from inside, the near side from outside, −1 for a miss.
pub(super) fn ray_sphere_intersection(pos: Vec3, dir: Vec3, radius: f32) -> f32 {
    let b = pos.dot(dir);
    let c = pos.dot(pos) - radius * radius;
    if c > 0.0 && b > 0.0 {
        return -1.0;
    }
    let d = b * b - c;
    if d < 0.0 {
        return -1.0;
    }
    if d >= b * b {
        -b + d.sqrt()
    } else {
        -b - d.sqrt()
    }
}

/// The absorption and scattering coefficients at an altitude: aerosol absorption, aerosol
/// scattering, molecular (ozone) absorption, molecular scattering. (The fits' digits are
/// Cycles'.)
#[allow(clippy::excessive_precision)]
fn coefficients(air: &Atmosphere, altitude: f32) -> [Vec4; 4] {
    let aerosol = AEROSOL_BASE_DENSITY
        * ((-altitude / AEROSOL_HEIGHT_SCALE).exp() + AEROSOL_BACKGROUND_DENSITY / AEROSOL_BASE_DENSITY)
        * air.aerosol;
    let log_h = altitude.max(1e-4).ln();
    let ozone = 3.78547397e20 * (-sqr(log_h - 3.22261) * 5.55555555 - log_h).exp();
    [
        AEROSOL_ABSORPTION_CROSS_SECTION * aerosol,
        AEROSOL_SCATTERING_CROSS_SECTION * aerosol,
        OZONE_ABSORPTION_CROSS_SECTION * OZONE_MEAN_DOBSON * ozone * air.ozone,
        MOLECULAR_SCATTERING_BASE * (-0.07771971 * altitude.powf(1.16364243)).exp() * air.air,
    ]
}

/// The transmittance from a normalized altitude towards the Sun at a zenith cosine.
fn transmittance(air: &Atmosphere, cos_theta: f32, normalized_altitude: f32) -> Vec4 {
    let sun_dir = sun_direction(cos_theta);
    let distance = EARTH_RADIUS + normalized_altitude * (ATMOSPHERE_RADIUS - EARTH_RADIUS);
    let origin = Vec3::new(0.0, 0.0, distance);
    let t_step = ray_sphere_intersection(origin, sun_dir, ATMOSPHERE_RADIUS) / TRANSMITTANCE_STEPS as f32;
    let mut depth = Vec4::ZERO;
    for step in 0..TRANSMITTANCE_STEPS {
        let x = origin + sun_dir * ((step as f32 + 0.5) * t_step);
        let altitude = (x.length() - EARTH_RADIUS).max(0.0);
        let [a, b, c, d] = coefficients(air, altitude);
        depth += (a + b + c + d) * t_step;
    }
    exp4(-depth)
}

/// The transmittance table over the zenith cosine (x, −1 to 1) and the normalized
/// altitude (y, 0 to 1), looked up bilinearly.
struct Transmittance(Vec<Vec4>);

impl Transmittance {
    fn new(air: &Atmosphere) -> Self {
        let rows: Vec<Vec4> = (0..LUT_Y)
            .into_par_iter()
            .flat_map_iter(|y| {
                (0..LUT_X).map(move |x| {
                    let u = x as f32 / (LUT_X - 1) as f32;
                    let v = y as f32 / (LUT_Y - 1) as f32;
                    transmittance(air, u * 2.0 - 1.0, v)
                })
            })
            .collect();
        Transmittance(rows)
    }

    fn at(&self, x: usize, y: usize) -> Vec4 {
        self.0[y * LUT_X + x]
    }

    fn lookup(&self, cos_theta: f32, normalized_altitude: f32) -> Vec4 {
        let x = (LUT_X - 1) as f32 * (cos_theta * 0.5 + 0.5).clamp(0.0, 1.0);
        let y = (LUT_Y - 1) as f32 * normalized_altitude.clamp(0.0, 1.0);
        let (x1, y1) = (x as usize, y as usize);
        let (x2, y2) = ((x1 + 1).min(LUT_X - 1), (y1 + 1).min(LUT_Y - 1));
        let (fx, fy) = (x - x1 as f32, y - y1 as f32);
        let bottom = mix4(self.at(x1, y1), self.at(x2, y1), fx);
        let top = mix4(self.at(x1, y2), self.at(x2, y2), fx);
        mix4(bottom, top, fy)
    }

    fn at_ground(&self, cos_theta: f32) -> Vec4 {
        let x = (LUT_X - 1) as f32 * (cos_theta * 0.5 + 0.5).clamp(0.0, 1.0);
        let x1 = x as usize;
        let x2 = (x1 + 1).min(LUT_X - 1);
        mix4(self.at(x1, 0), self.at(x2, 0), x - x1 as f32)
    }

    fn to_zenith(&self, normalized_altitude: f32) -> Vec4 {
        let y = (LUT_Y - 1) as f32 * normalized_altitude.clamp(0.0, 1.0);
        let y1 = y as usize;
        let y2 = (y1 + 1).min(LUT_Y - 1);
        mix4(self.at(LUT_X - 1, y1), self.at(LUT_X - 1, y2), y - y1 as f32)
    }

    /// Light scattered more than once: the ground's bounce (second order) and the fit of
    /// the rest of the atmosphere's.
    fn multiscattering(&self, cos_theta: f32, normalized_height: f32, d: f32) -> Vec4 {
        // The solid angle of the planet seen from `d` from its centre.
        let omega = TAU * (1.0 - (1.0 - sqr(EARTH_RADIUS / d)).max(0.0).sqrt());
        let to_ground = self.at_ground(cos_theta);
        // T(ground, sun) = T(ground, sample)·T(sample, sun), so the ratio is the path below.
        let ground_to_sample = self.to_zenith(0.0) / self.to_zenith(normalized_height);
        let ground = PHASE_ISOTROPIC
            * omega
            * (Vec4::splat(GROUND_ALBEDO) * (1.0 / PI))
            * to_ground
            * ground_to_sample
            * cos_theta;
        let ms = 0.02 * Vec4::new(0.217, 0.347, 0.594, 1.0) * (1.0 / (1.0 + 5.0 * (-17.92 * cos_theta).exp()));
        ms + ground
    }
}

/// The light scattered into a ray towards its origin over `t_d` km.
fn inscattering(air: &Atmosphere, lut: &Transmittance, sun_dir: Vec3, origin: Vec3, dir: Vec3, t_d: f32) -> Vec4 {
    let cos_theta = (-dir).dot(sun_dir);
    let molecular_phase = RAYLEIGH_PHASE_SCALE * (1.0 + sqr(cos_theta));
    let den = 1.0 + G * G + 2.0 * G * cos_theta;
    let aerosol_phase = PHASE_ISOTROPIC * (1.0 - G * G) / (den * den.sqrt());
    let dt = t_d / IN_SCATTERING_STEPS as f32;
    let mut light = Vec4::ZERO;
    let mut transmittance = Vec4::ONE;
    for i in 0..IN_SCATTERING_STEPS {
        let x = origin + dir * ((i as f32 + 0.5) * dt);
        let distance = x.length();
        let zenith = x / distance;
        let altitude = (distance - EARTH_RADIUS).max(0.0);
        let normalized_altitude = altitude / ATMOSPHERE_THICKNESS;
        let sample_cos_theta = zenith.dot(sun_dir);
        let [aerosol_absorption, aerosol_scattering, molecular_absorption, molecular_scattering] =
            coefficients(air, altitude);
        let extinction = aerosol_absorption + aerosol_scattering + molecular_absorption + molecular_scattering;
        let to_sun = lut.lookup(sample_cos_theta, normalized_altitude);
        let ms = lut.multiscattering(sample_cos_theta, normalized_altitude, distance);
        let s = SUN_SPECTRAL_IRRADIANCE
            * (molecular_scattering * (molecular_phase * to_sun + ms)
                + aerosol_scattering * (aerosol_phase * to_sun + ms));
        let step = exp4(-dt * extinction);
        // Hillaire's energy-conserving integration over the step.
        let s_int = (s - s * step) / extinction.max(Vec4::splat(1e-7));
        light += transmittance * s_int;
        transmittance *= step;
    }
    light
}

/// The sky image (XYZ, rows from the bottom, `WIDTH`×`HEIGHT`): the elevation of row
/// centre `v` is `sign(l)·l²·π/2` with `l = 2v − 1`, the azimuth from the Sun's side.
pub(super) fn texture(air: &Atmosphere, sun_elevation: f32, altitude: f32) -> Vec<Vec3> {
    let lut = Transmittance::new(air);
    let altitude = altitude.clamp(1.0, 99999.0) / 1000.0;
    let sun_dir = sun_direction((FRAC_PI_2 - sun_elevation).cos());
    let origin = Vec3::new(0.0, 0.0, EARTH_RADIUS + altitude);
    let mut pixels = vec![Vec3::ZERO; WIDTH * HEIGHT];
    pixels.par_chunks_mut(WIDTH).enumerate().for_each(|(y, row)| {
        for x in 0..WIDTH / 2 {
            let azimuth = TAU * ((x as f32 + 0.5) / WIDTH as f32);
            let l = ((y as f32 + 0.5) / HEIGHT as f32) * 2.0 - 1.0;
            let elevation = (l * l).copysign(l) * FRAC_PI_2;
            let dir = Vec3::new(
                elevation.cos() * azimuth.cos(),
                elevation.cos() * azimuth.sin(),
                elevation.sin(),
            );
            let atmosphere = ray_sphere_intersection(origin, dir, ATMOSPHERE_RADIUS);
            let ground = ray_sphere_intersection(origin, dir, EARTH_RADIUS);
            let t_d = if ground < 0.0 { atmosphere } else { ground };
            let xyz = spectral_to_xyz(inscattering(air, &lut, sun_dir, origin, dir, t_d));
            row[x] = xyz;
            row[WIDTH - x - 1] = xyz;
        }
    });
    pixels
}

/// The radiance (XYZ) of the Sun disc's lowest and highest points.
pub(super) fn sun(air: &Atmosphere, sun_elevation: f32, angular_diameter: f32, altitude: f32) -> SunPixels {
    let altitude = altitude.clamp(1.0, 99999.0) / 1000.0;
    let half = angular_diameter / 2.0;
    let solid_angle = TAU * (1.0 - half.cos());
    let normalized_altitude = altitude / ATMOSPHERE_THICKNESS;
    let at = |elevation: f32| {
        let t = transmittance(air, (FRAC_PI_2 - elevation).cos(), normalized_altitude);
        spectral_to_xyz(SUN_SPECTRAL_IRRADIANCE * t / solid_angle)
    };
    SunPixels {
        bottom: at(sun_elevation - half),
        top: at(sun_elevation + half),
    }
}

/// The angle below the horizon at which the view from `altitude` (m) meets the Earth.
pub(super) fn earth_intersection_angle(altitude: f32) -> f32 {
    FRAC_PI_2 - (EARTH_RADIUS / (EARTH_RADIUS + altitude / 1000.0)).asin()
}
