//! The two analytic sky models, Preetham's ("A Practical Analytic Model for Daylight",
//! Preetham, Shirley and Smits 1999) and Hosek and Wilkie's ("An Analytic Model for Full
//! Spectral Sky-Dome Radiance", 2012, its XYZ version 1.4a): Perez-style functions of the
//! view's zenith angle and its angle to the Sun, whose coefficients depend on the Sun and
//! the turbidity. Precomputed as Cycles' `sky_texture_precompute_preetham` and
//! `sky_texture_precompute_hosek` do, evaluated as `sky_radiance_preetham` and
//! `sky_radiance_hosek`.

use std::f32::consts::{FRAC_PI_2, PI, TAU};

use glam::Vec3;

use super::{direction_to_spherical, xyz_to_rgb};

/// Hosek and Wilkie's fitted XYZ datasets (`datasetXYZ1..3`: per albedo 0 and 1, per
/// turbidity 1 to 10, six Bézier control points of nine coefficients) and their radiance
/// datasets (`datasetXYZRad1..3`: six control points per albedo and turbidity), read
/// from the bpy binary by scripts/extract_hosek_xyz.py. The digits are the source's.
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(super) static HOSEK_XYZ: [[f64; 1080]; 3] = include!("hosek_xyz.in");
#[allow(clippy::excessive_precision, clippy::approx_constant)]
pub(super) static HOSEK_XYZ_RAD: [[f64; 120]; 3] = include!("hosek_xyz_rad.in");

/// The Sun's direction and the per-channel zenith radiances and coefficients: Preetham's
/// Y, x, y (xyY) or Hosek–Wilkie's X, Y, Z.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Perez {
    sun_theta: f32,
    sun_phi: f32,
    radiance: [f32; 3],
    config: [[f32; 9]; 3],
}

/// Cycles' `sky_spherical_coordinates` of the Sun: its zenith angle and its azimuth from
/// +y towards +x.
fn sun_spherical(dir: Vec3) -> (f32, f32) {
    (dir.z.clamp(-1.0, 1.0).acos(), dir.x.atan2(dir.y))
}

fn perez_function(lam: &[f32; 9], theta: f32, gamma: f32) -> f32 {
    (1.0 + lam[0] * (lam[1] / theta.cos()).exp())
        * (1.0 + lam[2] * (lam[3] * gamma).exp() + lam[4] * gamma.cos() * gamma.cos())
}

/// Preetham's zenith luminance and chromaticity and its distribution coefficients for
/// the Sun's direction (normalized, as Blender passes it) and a turbidity.
pub(super) fn preetham(sun_direction: Vec3, turbidity: f32) -> Perez {
    let (theta, phi) = sun_spherical(sun_direction.normalize_or(Vec3::Z));
    let (theta2, theta3) = (theta * theta, theta * theta * theta);
    let t = turbidity;
    let t2 = t * t;
    let chi = (4.0 / 9.0 - t / 120.0) * (PI - 2.0 * theta);
    let zenith_y = ((4.0453 * t - 4.9710) * chi.tan() - 0.2155 * t + 2.4192) * 0.06;
    let zenith_x = (0.00166 * theta3 - 0.00375 * theta2 + 0.00209 * theta) * t2
        + (-0.02903 * theta3 + 0.06377 * theta2 - 0.03202 * theta + 0.00394) * t
        + (0.11693 * theta3 - 0.21196 * theta2 + 0.06052 * theta + 0.25886);
    let zenith_yc = (0.00275 * theta3 - 0.00610 * theta2 + 0.00317 * theta) * t2
        + (-0.04214 * theta3 + 0.08970 * theta2 - 0.04153 * theta + 0.00516) * t
        + (0.15346 * theta3 - 0.26756 * theta2 + 0.06670 * theta + 0.26688);
    let row = |c: [f32; 5]| [c[0], c[1], c[2], c[3], c[4], 0.0, 0.0, 0.0, 0.0];
    let config = [
        row([
            0.1787 * t - 1.4630,
            -0.3554 * t + 0.4275,
            -0.0227 * t + 5.3251,
            0.1206 * t - 2.5771,
            -0.0670 * t + 0.3703,
        ]),
        row([
            -0.0193 * t - 0.2592,
            -0.0665 * t + 0.0008,
            -0.0004 * t + 0.2125,
            -0.0641 * t - 0.8989,
            -0.0033 * t + 0.0452,
        ]),
        row([
            -0.0167 * t - 0.2608,
            -0.0950 * t + 0.0092,
            -0.0079 * t + 0.2102,
            -0.0441 * t - 1.6537,
            -0.0109 * t + 0.0529,
        ]),
    ];
    // The zenith values are divided by the distribution at the zenith, so that it gives them.
    let radiance = [zenith_y, zenith_x, zenith_yc];
    let radiance = std::array::from_fn(|k| radiance[k] / perez_function(&config[k], 0.0, theta));
    Perez {
        sun_theta: theta,
        sun_phi: phi,
        radiance,
        config,
    }
}

/// One channel's nine coefficients (or with `n = 1`, its radiance) from a Hosek–Wilkie
/// dataset: a quintic Bézier over the cube root of the Sun's elevation, interpolated
/// linearly in turbidity and albedo (`ArHosekSkyModel_CookConfiguration`).
fn cook(dataset: &[f64], n: usize, turbidity: f64, albedo: f64, elevation: f64, out: &mut [f64]) {
    let int_turbidity = turbidity as usize;
    let rem = turbidity - int_turbidity as f64;
    let s = (elevation / (std::f64::consts::PI / 2.0)).powf(1.0 / 3.0);
    let weights = [
        (1.0 - s).powf(5.0),
        5.0 * (1.0 - s).powf(4.0) * s,
        10.0 * (1.0 - s).powf(3.0) * s.powf(2.0),
        10.0 * (1.0 - s).powf(2.0) * s.powf(3.0),
        5.0 * (1.0 - s) * s.powf(4.0),
        s.powf(5.0),
    ];
    let mut add = |albedo_index: usize, turbidity_index: usize, factor: f64| {
        let base = n * 6 * (10 * albedo_index + turbidity_index);
        let m = &dataset[base..base + 6 * n];
        for (i, o) in out.iter_mut().enumerate().take(n) {
            let mut v = 0.0;
            for (k, w) in weights.iter().enumerate() {
                v += w * m[i + n * k];
            }
            *o += factor * v;
        }
    };
    add(0, int_turbidity - 1, (1.0 - albedo) * (1.0 - rem));
    add(1, int_turbidity - 1, albedo * (1.0 - rem));
    if int_turbidity < 10 {
        add(0, int_turbidity, (1.0 - albedo) * rem);
        add(1, int_turbidity, albedo * rem);
    }
}

/// Hosek and Wilkie's XYZ coefficients and radiances for the Sun's direction (its zenith
/// angle clamped to the horizon), a turbidity (1 to 10) and a ground albedo.
pub(super) fn hosek(sun_direction: Vec3, turbidity: f32, ground_albedo: f32) -> Perez {
    let (theta, phi) = sun_spherical(sun_direction.normalize_or(Vec3::Z));
    // Cycles clamps to 0..10; below 1 (or NaN) its tables have no row (Blender's minimum is 1).
    let turbidity = if turbidity.is_nan() {
        1.0
    } else {
        turbidity.clamp(1.0, 10.0) as f64
    };
    let albedo = ground_albedo.clamp(0.0, 1.0) as f64;
    let theta = theta.clamp(0.0, FRAC_PI_2);
    let elevation = (FRAC_PI_2 - theta) as f64;
    let mut config = [[0.0f32; 9]; 3];
    let mut radiance = [0.0f32; 3];
    for c in 0..3 {
        let mut coefficients = [0.0f64; 9];
        cook(&HOSEK_XYZ[c], 9, turbidity, albedo, elevation, &mut coefficients);
        config[c] = coefficients.map(|v| v as f32);
        let mut r = [0.0f64; 1];
        cook(&HOSEK_XYZ_RAD[c], 1, turbidity, albedo, elevation, &mut r);
        radiance[c] = r[0] as f32;
    }
    Perez {
        sun_theta: theta,
        sun_phi: phi,
        radiance,
        config,
    }
}

impl Perez {
    /// The view's zenith angle (clamped just above the horizon) and its angle to the Sun.
    fn angles(&self, dir: Vec3) -> (f32, f32) {
        let (theta, phi) = direction_to_spherical(dir);
        let phi = -phi + FRAC_PI_2;
        let cospsi =
            theta.sin() * self.sun_theta.sin() * (self.sun_phi - phi).cos() + theta.cos() * self.sun_theta.cos();
        let gamma = cospsi.clamp(-1.0, 1.0).acos();
        (theta.min(FRAC_PI_2 - 0.001), gamma)
    }

    /// `sky_radiance_preetham`: xyY from the three distributions, to RGB.
    pub(super) fn preetham(&self, dir: Vec3) -> Vec3 {
        let (theta, gamma) = self.angles(dir);
        let x = self.radiance[1] * perez_function(&self.config[1], theta, gamma);
        let y = self.radiance[2] * perez_function(&self.config[2], theta, gamma);
        let luminance = self.radiance[0] * perez_function(&self.config[0], theta, gamma);
        // Cycles' `xyY_to_xyz`.
        let big_x = if y != 0.0 { (x / y) * luminance } else { 0.0 };
        let big_z = if y != 0.0 && luminance != 0.0 {
            (1.0 - x - y) / y * luminance
        } else {
            0.0
        };
        xyz_to_rgb(Vec3::new(big_x, luminance, big_z))
    }

    /// `sky_radiance_hosek`: the three channels' radiance functions, to RGB, from W to the
    /// scene's units (2π/683).
    pub(super) fn hosek(&self, dir: Vec3) -> Vec3 {
        let (theta, gamma) = self.angles(dir);
        let channel = |k: usize| {
            let c = &self.config[k];
            let (ctheta, cgamma) = (theta.cos(), gamma.cos());
            let exp_m = (c[4] * gamma).exp();
            let ray_m = cgamma * cgamma;
            let mie_m = (1.0 + ray_m) / (1.0 + c[8] * c[8] - 2.0 * c[8] * cgamma).powf(1.5);
            let zenith = ctheta.sqrt();
            (1.0 + c[0] * (c[1] / (ctheta + 0.01)).exp())
                * (c[2] + c[3] * exp_m + c[5] * ray_m + c[6] * mie_m + c[7] * zenith)
                * self.radiance[k]
        };
        xyz_to_rgb(Vec3::new(channel(0), channel(1), channel(2))) * (TAU / 683.0)
    }
}
