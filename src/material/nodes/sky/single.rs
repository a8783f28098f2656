//! The Single Scattering sky (Nishita's model, Blender's "Nishita" before 5.0), as Cycles
//! precomputes it (`intern/sky/source/sky_single_scattering.cpp`): Rayleigh and Mie
//! in-scattering of the Sun's light along each texel's ray over 21 wavelengths, ozone
//! absorption, the lower hemisphere faded out from the horizon row, and the Sun's two disc
//! pixels. In f32 as Cycles computes it. Distances are metres.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::Vec3;
use rayon::prelude::*;

use super::{Atmosphere, SunPixels, HEIGHT, WIDTH};

const RAYLEIGH_SCALE: f32 = 8e3;
const MIE_SCALE: f32 = 1.2e3;
const MIE_COEFF: f32 = 2e-5;
const MIE_G: f32 = 0.76;
const SQR_G: f32 = MIE_G * MIE_G;
const EARTH_RADIUS: f32 = 6360e3;
const ATMOSPHERE_RADIUS: f32 = 6420e3;
/// Segments of the primary ray.
const STEPS: usize = 32;
const WAVELENGTHS: usize = 21;
/// nm between the sampled wavelengths (380 to 780).
const STEP_LAMBDA: f32 = 20.0;

/// The Sun's irradiance at the top of the atmosphere (W·m⁻²·nm⁻¹).
#[allow(clippy::excessive_precision)]
const IRRADIANCE: [f32; WAVELENGTHS] = [
    1.45756829855592995315,
    1.56596305559738380175,
    1.65148449067670455293,
    1.71496242737209314555,
    1.75797983805020541226,
    1.78256407885924539336,
    1.79095108475838560302,
    1.78541550133410664714,
    1.76815554864306845317,
    1.74122069647250410362,
    1.70647127164943679389,
    1.66556087452739887134,
    1.61993437242451854274,
    1.57083597368892080581,
    1.51932335059305478886,
    1.46628494965214395407,
    1.41245852740172450623,
    1.35844961970384092709,
    1.30474913844739281998,
    1.25174963272610817455,
    1.19975998755420620867,
];
/// Rayleigh scattering coefficients (m⁻¹).
#[allow(clippy::excessive_precision)]
const RAYLEIGH_COEFF: [f32; WAVELENGTHS] = [
    0.00005424820087636473,
    0.00004418549866505454,
    0.00003635151910165377,
    0.00003017929012024763,
    0.00002526320226989157,
    0.00002130859310621843,
    0.00001809838025320633,
    0.00001547057129129042,
    0.00001330284977336850,
    0.00001150184784075764,
    0.00000999557429990163,
    0.00000872799973630707,
    0.00000765513700977967,
    0.00000674217203751443,
    0.00000596134125832052,
    0.00000529034598065810,
    0.00000471115687557433,
    0.00000420910481110487,
    0.00000377218381260133,
    0.00000339051255477280,
    0.00000305591531679811,
];
/// Ozone absorption coefficients (m⁻¹).
#[allow(clippy::excessive_precision)]
const OZONE_COEFF: [f32; WAVELENGTHS] = [
    0.00000000325126849861,
    0.00000000585395365047,
    0.00000001977191155085,
    0.00000007309568762914,
    0.00000020084561514287,
    0.00000040383958096161,
    0.00000063551335912363,
    0.00000096707041180970,
    0.00000154797400424410,
    0.00000209038647223331,
    0.00000246128056164565,
    0.00000273551299461512,
    0.00000215125863128643,
    0.00000159051840791988,
    0.00000112356197979857,
    0.00000073527551487574,
    0.00000046450130357806,
    0.00000033096079921048,
    0.00000022512612292678,
    0.00000014879129266490,
    0.00000016828623364192,
];
/// The CIE 1931 colour matching functions at the sampled wavelengths.
#[allow(clippy::excessive_precision)]
const CMF_XYZ: [[f32; 3]; WAVELENGTHS] = [
    [0.00136800000, 0.00003900000, 0.00645000100],
    [0.01431000000, 0.00039600000, 0.06785001000],
    [0.13438000000, 0.00400000000, 0.64560000000],
    [0.34828000000, 0.02300000000, 1.74706000000],
    [0.29080000000, 0.06000000000, 1.66920000000],
    [0.09564000000, 0.13902000000, 0.81295010000],
    [0.00490000000, 0.32300000000, 0.27200000000],
    [0.06327000000, 0.71000000000, 0.07824999000],
    [0.29040000000, 0.95400000000, 0.02030000000],
    [0.59450000000, 0.99500000000, 0.00390000000],
    [0.91630000000, 0.87000000000, 0.00165000100],
    [1.06220000000, 0.63100000000, 0.00080000000],
    [0.85444990000, 0.38100000000, 0.00019000000],
    [0.44790000000, 0.17500000000, 0.00002000000],
    [0.16490000000, 0.06100000000, 0.00000000000],
    [0.04677000000, 0.01700000000, 0.00000000000],
    [0.01135916000, 0.00410200000, 0.00000000000],
    [0.00289932700, 0.00104700000, 0.00000000000],
    [0.00069007860, 0.00024920000, 0.00000000000],
    [0.00016615050, 0.00006000000, 0.00000000000],
    [0.00004150994, 0.00001499000, 0.00000000000],
];

/// Gauss–Laguerre nodes (scaled to the ray) and weights (times e^x) of the optical depth
/// towards the Sun, whose density falls off about exponentially. (The digits are Cycles'.)
#[allow(clippy::excessive_precision)]
const QUADRATURE_NODES: [f32; 8] = [
    0.006811185292,
    0.03614807107,
    0.09004346519,
    0.1706680068,
    0.2818362161,
    0.4303406404,
    0.6296271457,
    0.9145252695,
];
#[allow(clippy::excessive_precision)]
const QUADRATURE_WEIGHTS: [f32; 8] = [
    0.01750893642,
    0.04135477391,
    0.06678839063,
    0.09507698807,
    0.1283416365,
    0.1707430204,
    0.2327233347,
    0.3562490486,
];

fn geographical_to_direction(lat: f32, lon: f32) -> Vec3 {
    Vec3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin())
}

fn spec_to_xyz(spectrum: &[f32; WAVELENGTHS]) -> Vec3 {
    let mut xyz = Vec3::ZERO;
    for (s, cmf) in spectrum.iter().zip(CMF_XYZ) {
        xyz += Vec3::from(cmf) * *s;
    }
    xyz * STEP_LAMBDA
}

/// Rayleigh, Mie and ozone densities at a height.
fn density(height: f32) -> Vec3 {
    let ozone = (1.0 - ((height as f64 - 25000.0).abs() / 15000.0)).max(0.0) as f32;
    Vec3::new((-height / RAYLEIGH_SCALE).exp(), (-height / MIE_SCALE).exp(), ozone)
}

fn phase_rayleigh(mu: f32) -> f32 {
    (0.1875 / PI) * (1.0 + mu * mu)
}

fn phase_mie(mu: f32) -> f32 {
    (3.0 * (1.0 - SQR_G) * (1.0 + mu * mu)) / (8.0 * PI * (2.0 + SQR_G) * (1.0 + SQR_G - 2.0 * MIE_G * mu).powf(1.5))
}

/// Whether the Earth is in the way from `pos` along `dir`.
fn surface_intersection(pos: Vec3, dir: Vec3) -> bool {
    if dir.z >= 0.0 {
        return false;
    }
    let b = -2.0 * dir.dot(-pos);
    let c = pos.length_squared() - EARTH_RADIUS * EARTH_RADIUS;
    b * b - 4.0 * c >= 0.0
}

fn atmosphere_intersection(pos: Vec3, dir: Vec3) -> Vec3 {
    let b = -2.0 * dir.dot(-pos);
    let c = pos.length_squared() - ATMOSPHERE_RADIUS * ATMOSPHERE_RADIUS;
    let t = (-b + (b * b - 4.0 * c).sqrt()) / 2.0;
    pos + dir * t
}

/// The Rayleigh, Mie and ozone optical depths (in density·m) from `origin` to the top of
/// the atmosphere.
fn ray_optical_depth(origin: Vec3, dir: Vec3) -> Vec3 {
    let length = origin.distance(atmosphere_intersection(origin, dir));
    let segment = length * dir;
    let mut depth = Vec3::ZERO;
    for (node, weight) in QUADRATURE_NODES.iter().zip(QUADRATURE_WEIGHTS) {
        let p = origin + *node * segment;
        depth += density(p.length() - EARTH_RADIUS) * weight;
    }
    depth * length
}

/// The spectrum scattered once into the ray towards `origin`.
fn single_scattering(air: &Atmosphere, dir: Vec3, sun_dir: Vec3, origin: Vec3) -> [f32; WAVELENGTHS] {
    let length = origin.distance(atmosphere_intersection(origin, dir));
    let segment_length = length / STEPS as f32;
    let segment = segment_length * dir;
    let mut depth = Vec3::ZERO;
    let mut spectrum = [0.0; WAVELENGTHS];
    let mu = dir.dot(sun_dir);
    let phase = Vec3::new(phase_rayleigh(mu), phase_mie(mu), 0.0);
    let scale = Vec3::new(air.air, air.aerosol, air.ozone);
    // Each segment's density and in-scattering are taken at its middle.
    let mut p = origin + 0.5 * segment;
    for _ in 0..STEPS {
        let density = scale * density(p.length() - EARTH_RADIUS);
        depth += segment_length * density;
        if !surface_intersection(p, sun_dir) {
            let total = depth + scale * ray_optical_depth(p, sun_dir);
            for (wl, s) in spectrum.iter_mut().enumerate() {
                let extinction = total * Vec3::new(RAYLEIGH_COEFF[wl], 1.11 * MIE_COEFF, OZONE_COEFF[wl]);
                let attenuation = (-extinction.element_sum()).exp();
                let scattering = density * Vec3::new(RAYLEIGH_COEFF[wl], MIE_COEFF, 0.0);
                *s += attenuation * (phase * scattering).element_sum() * IRRADIANCE[wl] * segment_length;
            }
        }
        p += segment;
    }
    spectrum
}

/// The sky image (XYZ, rows from the bottom, `WIDTH`×`HEIGHT`): row `y` of the upper half
/// is at latitude `(y/(H/2) − 1)²·π/2`; the lower half fades the horizon row out.
pub(super) fn texture(air: &Atmosphere, sun_elevation: f32, altitude: f32) -> Vec<Vec3> {
    let altitude = altitude.clamp(1.0, 59999.0);
    let half_height = HEIGHT / 2;
    let origin = Vec3::new(0.0, 0.0, EARTH_RADIUS + altitude);
    let sun_dir = geographical_to_direction(sun_elevation, 0.0);
    let longitude_step = TAU / WIDTH as f32;
    let latitude = |y: usize| FRAC_PI_2 * (y as f32 / half_height as f32 - 1.0).powi(2);
    let mut pixels = vec![Vec3::ZERO; WIDTH * HEIGHT];
    pixels[half_height * WIDTH..]
        .par_chunks_mut(WIDTH)
        .enumerate()
        .for_each(|(k, row)| {
            let lat = latitude(half_height + k);
            for x in 0..WIDTH / 2 {
                let dir = geographical_to_direction(lat, longitude_step * x as f32 - PI);
                let xyz = spec_to_xyz(&single_scattering(air, dir, sun_dir, origin));
                row[x] = xyz;
                row[WIDTH - x - 1] = xyz;
            }
        });
    let (below, above) = pixels.split_at_mut(half_height * WIDTH);
    let horizon = &above[..WIDTH];
    for (y, row) in below.chunks_mut(WIDTH).enumerate() {
        let z = geographical_to_direction(latitude(y), 0.0).z;
        let fade = if z < 0.4 { (1.0 - z * 2.5).powi(3) } else { 0.0 };
        for (p, h) in row.iter_mut().zip(horizon) {
            *p = *h * fade;
        }
    }
    pixels
}

/// The radiance (XYZ) of the Sun disc's lowest and highest points (black below the
/// horizon): the Sun's irradiance through the atmosphere, over the disc's solid angle.
pub(super) fn sun(air: &Atmosphere, sun_elevation: f32, angular_diameter: f32, altitude: f32) -> SunPixels {
    let altitude = altitude.clamp(1.0, 59999.0);
    let half = angular_diameter / 2.0;
    let solid_angle = TAU * (1.0 - half.cos());
    let bottom = (sun_elevation - half).max(0.0);
    let top = (sun_elevation + half).max(0.0);
    if top <= 0.0 {
        return SunPixels {
            bottom: Vec3::ZERO,
            top: Vec3::ZERO,
        };
    }
    let at = |elevation: f32| {
        let origin = Vec3::new(0.0, 0.0, EARTH_RADIUS + altitude);
        let depth = ray_optical_depth(origin, geographical_to_direction(elevation, 0.0));
        let mut spectrum = [0.0; WAVELENGTHS];
        for (i, s) in spectrum.iter_mut().enumerate() {
            let t = RAYLEIGH_COEFF[i] * depth.x * air.air + 1.11 * MIE_COEFF * depth.y * air.aerosol;
            *s = IRRADIANCE[i] * (-t).exp() / solid_angle;
        }
        spec_to_xyz(&spectrum)
    };
    SunPixels {
        bottom: at(bottom),
        top: at(top),
    }
}
