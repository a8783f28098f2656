//! Cycles' Gabor Texture (`svm/gabor.h`): sparse Gabor convolution with eight impulses a
//! cell, windowed kernels and Bernoulli weights, summed as phasors so that the Phase and
//! Intensity come with the Value.

use std::f32::consts::{PI, SQRT_2};

use glam::{Vec2, Vec3};

use super::hash;

const IMPULSES: usize = 8;

/// The Hann-windowed Gaussian kernel at squared distance `distance_squared` from its
/// centre, as a phasor of `phase` turns (the point's dot product with the frequency vector).
fn kernel(distance_squared: f32, phase: f32) -> Vec2 {
    let hann_window = 0.5 + 0.5 * (PI * distance_squared).cos();
    let gaussian = (-PI * distance_squared).exp();
    let r = gaussian * hann_window;
    let angle = 2.0 * PI * phase;
    Vec2::new(r * angle.cos(), r * angle.sin())
}

fn noise_2d(coords: Vec2, frequency: f32, isotropy: f32, base_orientation: f32) -> Vec2 {
    let cell = coords.floor();
    let local = coords - cell;
    let mut sum = Vec2::ZERO;
    for j in -1..=1 {
        for i in -1..=1 {
            let offset = Vec2::new(i as f32, j as f32);
            let (c, position) = (cell + offset, local - offset);
            for k in 0..IMPULSES {
                let seed = |n: usize| Vec3::new(c.x, c.y, (k * 3 + n) as f32);
                let random_orientation = (hash::float3_to_float(c.x, c.y, (k * 3) as f32) - 0.5) * PI;
                let orientation = base_orientation + random_orientation * isotropy;
                let p = position - Vec2::from_array(hash::float3_to_float2(seed(1)));
                let d2 = p.dot(p);
                if d2 >= 1.0 {
                    continue;
                }
                let weight = if hash::float3_to_float(c.x, c.y, (k * 3 + 2) as f32) < 0.5 {
                    -1.0
                } else {
                    1.0
                };
                let f = Vec2::new(frequency * orientation.cos(), frequency * orientation.sin());
                sum += weight * kernel(d2, p.dot(f));
            }
        }
    }
    sum
}

/// `compute_3d_orientation`: the base direction, turned at random by `isotropy`.
fn orientation_3d(orientation: Vec3, isotropy: f32, seed: glam::Vec4) -> Vec3 {
    if isotropy == 0.0 {
        return orientation;
    }
    let mut inclination = orientation.z.acos();
    let sign = if orientation.y < 0.0 { -1.0 } else { 1.0 };
    let mut azimuth = sign * (orientation.x / Vec2::new(orientation.x, orientation.y).length()).acos();
    let [a, b] = hash::float4_to_float2(seed);
    inclination += a * PI * isotropy;
    azimuth += b * PI * isotropy;
    Vec3::new(
        inclination.sin() * azimuth.cos(),
        inclination.sin() * azimuth.sin(),
        inclination.cos(),
    )
}

fn noise_3d(coords: Vec3, frequency: f32, isotropy: f32, base_orientation: Vec3) -> Vec2 {
    let cell = coords.floor();
    let local = coords - cell;
    let mut sum = Vec2::ZERO;
    for n in 0..27 {
        let offset = Vec3::new((n % 3 - 1) as f32, (n / 3 % 3 - 1) as f32, (n / 9 - 1) as f32);
        let (c, position) = (cell + offset, local - offset);
        for k in 0..IMPULSES {
            let seed = |m: usize| c.extend((k * 3 + m) as f32);
            let orientation = orientation_3d(base_orientation, isotropy, seed(0));
            let p = position - hash::float4_to_float3(seed(1));
            let d2 = p.dot(p);
            if d2 >= 1.0 {
                continue;
            }
            let weight = if hash::float4_to_float(seed(2)) < 0.5 {
                -1.0
            } else {
                1.0
            };
            sum += weight * kernel(d2, p.dot(frequency * orientation));
        }
    }
    sum
}

/// `svm_node_tex_gabor`: Value, Phase and Intensity at `coords` (unscaled).
pub fn gabor(three_d: bool, coords: Vec3, inputs: [f32; 4], orientation: Vec3) -> [f32; 3] {
    let [scale, frequency, anisotropy, orientation_2d] = inputs;
    let p = coords * scale;
    let isotropy = 1.0 - anisotropy.clamp(0.0, 1.0);
    let frequency = frequency.max(0.001);
    let (phasor, integral) = if three_d {
        (
            noise_3d(p, frequency, isotropy, orientation.normalize()),
            1.0 / (4.0 * SQRT_2),
        )
    } else {
        (noise_2d(Vec2::new(p.x, p.y), frequency, isotropy, orientation_2d), 0.25)
    };
    let standard_deviation = (IMPULSES as f32 * 0.5 * integral).sqrt();
    let normalization = 6.0 * standard_deviation;
    [
        (phasor.y / normalization) * 0.5 + 0.5,
        (phasor.y.atan2(phasor.x) + PI) / (2.0 * PI),
        phasor.length() / normalization,
    ]
}
