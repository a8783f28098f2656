//! Sampling: pure warps from the unit square to directions and points, each paired with its
//! pdf (here; directions are in a local frame whose `z` is the normal or cone axis), the
//! pixel filter's warp, the shutter curve, and in [`sampler`] the deterministic random
//! numbers every pixel sample draws them with.

pub mod distribution;
pub mod sampler;

use crate::math::{fast, Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

/// Shirley–Chiu concentric map of the square onto the unit disk (keeps strata compact).
#[inline]
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let (r, phi) = concentric_polar(u);
    let (sin, cos) = fast::sin_cos(phi);
    Vec2::new(r * cos, r * sin)
}

/// The signed radius and the angle of [`concentric_disk`]'s point, so that loops over many
/// samples can take the sines and cosines apart from the rest (angle 0 at the centre).
#[inline(always)]
pub fn concentric_polar(u: Vec2) -> (f32, f32) {
    let (a, b) = (2.0 * u.x - 1.0, 2.0 * u.y - 1.0);
    let (r, phi) = if a.abs() > b.abs() {
        (a, PI / 4.0 * (b / a))
    } else {
        (b, PI / 2.0 - PI / 4.0 * (a / b))
    };
    if a == 0.0 && b == 0.0 {
        (0.0, 0.0)
    } else {
        (r, phi)
    }
}

/// Cosine-weighted hemisphere (Malley's method); pdf `cos θ / π`.
#[inline]
pub fn cosine_hemisphere(u: Vec2) -> Vec3 {
    lift_to_hemisphere(concentric_disk(u))
}

/// The point of the hemisphere above the disk point `d`.
#[inline(always)]
pub fn lift_to_hemisphere(d: Vec2) -> Vec3 {
    Vec3::new(d.x, d.y, (1.0 - d.length_squared()).max(0.0).sqrt())
}

#[inline]
pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta.max(0.0) * FRAC_1_PI
}

/// Uniform direction on the unit sphere; pdf `1/(4π)`.
#[inline]
pub fn uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (sin, cos) = fast::sin_cos(2.0 * PI * u.y);
    Vec3::new(r * cos, r * sin, z)
}

pub const UNIFORM_SPHERE_PDF: f32 = 0.25 * FRAC_1_PI;

/// Uniform direction in the cone `cos θ ≥ cos_max` around +z; pdf [`uniform_cone_pdf`].
#[inline]
pub fn uniform_cone(u: Vec2, cos_max: f32) -> Vec3 {
    let z = 1.0 - u.x * (1.0 - cos_max);
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (sin, cos) = fast::sin_cos(2.0 * PI * u.y);
    Vec3::new(r * cos, r * sin, z)
}

#[inline]
pub fn uniform_cone_pdf(cos_max: f32) -> f32 {
    1.0 / (2.0 * PI * (1.0 - cos_max))
}

/// Solid-angle pdf of a point sampled with area density `1/area` on a surface at distance
/// `dist` whose normal makes cosine `cos_surface` with the direction.
#[inline]
pub fn area_to_solid_angle(area: f32, dist: f32, cos_surface: f32) -> f32 {
    if cos_surface <= 0.0 || area <= 0.0 {
        return 0.0;
    }
    dist * dist / (cos_surface * area)
}

/// Veach's power heuristic (β = 2) for two strategies with pdfs `a` (the one used) and `b`.
#[inline]
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 <= 0.0 || !a2.is_finite() {
        return 1.0;
    }
    a2 / (a2 + b2)
}

/// Blackman–Harris window on `s ∈ [0, 1]` (Cycles' default pixel filter).
#[inline]
pub fn blackman_harris(s: f32) -> f32 {
    use std::f32::consts::TAU;
    0.35875 - 0.48829 * (TAU * s).cos() + 0.14128 * (2.0 * TAU * s).cos() - 0.01168 * (3.0 * TAU * s).cos()
}

const BH_TABLE: usize = 512;

/// Inverse CDF of the Blackman–Harris window, tabulated once.
fn blackman_harris_inverse() -> &'static [f32; BH_TABLE + 1] {
    use std::f64::consts::TAU;
    static T: std::sync::OnceLock<[f32; BH_TABLE + 1]> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let cdf = |s: f64| {
            (0.35875 * s - 0.48829 * (TAU * s).sin() / TAU + 0.14128 * (2.0 * TAU * s).sin() / (2.0 * TAU)
                - 0.01168 * (3.0 * TAU * s).sin() / (3.0 * TAU))
                / 0.35875
        };
        let mut t = [0.0; BH_TABLE + 1];
        for (i, v) in t.iter_mut().enumerate() {
            let target = i as f64 / BH_TABLE as f64;
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if cdf(mid) < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            *v = (0.5 * (lo + hi)) as f32;
        }
        t
    })
}

/// Warps `u ∈ [0, 1)` to `s ∈ [0, 1]` distributed as the Blackman–Harris window, so a pixel
/// filter of total width `2w` is sampled by importance as `x = (2s − 1)·w` (§10).
#[inline]
pub fn sample_blackman_harris(u: f32) -> f32 {
    BlackmanHarrisWarp::new().sample(u)
}

/// [`sample_blackman_harris`] with its table fetched once, for loops that warp many
/// samples: the lazy table checked on every call and a saturating cast for the cell made
/// the warp a visible share of a path render (bench/RESULTS.md).
#[derive(Clone, Copy, Debug)]
pub struct BlackmanHarrisWarp(&'static [f32; BH_TABLE + 1]);

impl BlackmanHarrisWarp {
    pub fn new() -> Self {
        BlackmanHarrisWarp(blackman_harris_inverse())
    }

    #[inline(always)]
    pub fn sample(self, u: f32) -> f32 {
        let t = self.0;
        let x = u.clamp(0.0, 1.0) * BH_TABLE as f32;
        let (i, f) = fast::table_cell(x, BH_TABLE as u32 - 1);
        t[i] * (1.0 - f) + t[i + 1] * f
    }
}

impl Default for BlackmanHarrisWarp {
    fn default() -> Self {
        Self::new()
    }
}

/// Blender's shutter curve (Render > Motion Blur > Shutter Curve): how open the shutter is
/// over its time. Times are drawn with a density proportional to that openness, as Cycles
/// does with its inverted-CDF table: `warp` maps a uniform number to a shutter time.
#[derive(Clone, Debug, PartialEq)]
pub struct ShutterCurve {
    /// The CDF at `k / (n − 1)`, from 0 to 1 (the openness, resampled, integrated).
    cdf: Vec<f32>,
}

impl ShutterCurve {
    /// `openness` at evenly spaced times from shutter open to close; `None` when it is flat
    /// (every time equally likely) or has no area.
    pub fn new(openness: &[f32]) -> Option<ShutterCurve> {
        if openness.len() < 2 || openness.iter().all(|&v| v == openness[0]) {
            return None;
        }
        // Resampled finely, as Cycles tabulates its curve (256 entries): within a cell the
        // inverse CDF is linear, which is exact only where the openness is flat.
        const FINE: usize = 1024;
        let last = (openness.len() - 1) as f64;
        let v: Vec<f64> = (0..=FINE)
            .map(|k| {
                let x = k as f64 / FINE as f64 * last;
                let i = (x as usize).min(openness.len() - 2);
                let f = x - i as f64;
                let (a, b) = (openness[i] as f64, openness[i + 1] as f64);
                (a + (b - a) * f).max(0.0)
            })
            .collect();
        let mut cdf = vec![0.0f64; v.len()];
        for i in 1..v.len() {
            cdf[i] = cdf[i - 1] + 0.5 * (v[i - 1] + v[i]);
        }
        let total = *cdf.last()?;
        if total <= 0.0 || !total.is_finite() {
            return None;
        }
        Some(ShutterCurve {
            cdf: cdf.iter().map(|c| (c / total) as f32).collect(),
        })
    }

    /// The shutter time (0 open, 1 close) of the uniform number `u`.
    pub fn warp(&self, u: f32) -> f32 {
        let n = self.cdf.len();
        let k = self.cdf.partition_point(|&c| c <= u).clamp(1, n - 1);
        let (a, b) = (self.cdf[k - 1], self.cdf[k]);
        let f = if b > a { (u - a) / (b - a) } else { 0.0 };
        ((k - 1) as f32 + f.clamp(0.0, 1.0)) / (n - 1) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: u32) -> impl Iterator<Item = Vec2> {
        (0..n * n).map(move |i| Vec2::new(((i % n) as f32 + 0.5) / n as f32, ((i / n) as f32 + 0.5) / n as f32))
    }

    #[test]
    fn warps_integrate_to_their_pdf() {
        // ∫ 1/pdf over samples estimates the domain's solid angle.
        let n = 256;
        let count = (n * n) as f32;
        let hemi: f32 = grid(n)
            .map(|u| 1.0 / cosine_hemisphere_pdf(cosine_hemisphere(u).z))
            .sum::<f32>()
            / count;
        assert!((hemi - 2.0 * PI).abs() < 0.05 * 2.0 * PI, "{hemi}");
        let cos_max = 0.8;
        let cone: f32 = grid(n)
            .map(|u| uniform_cone(u, cos_max))
            .filter(|d| d.z >= cos_max - 1e-5)
            .count() as f32;
        assert_eq!(cone, count);
        assert!((1.0 / uniform_cone_pdf(cos_max) - 2.0 * PI * 0.2).abs() < 1e-5);
        let mean_z: f32 = grid(n).map(|u| uniform_sphere(u).z).sum::<f32>() / count;
        assert!(mean_z.abs() < 1e-3);
        for u in grid(16) {
            assert!((cosine_hemisphere(u).length() - 1.0).abs() < 1e-5);
            assert!(concentric_disk(u).length() <= 1.0 + 1e-6);
        }
    }

    #[test]
    fn blackman_harris_warp_reproduces_the_window() {
        // Histogram of warped uniform samples against the normalised window.
        let n = 100_000;
        let bins = 10;
        let mut h = vec![0.0f32; bins];
        for i in 0..n {
            let s = sample_blackman_harris((i as f32 + 0.5) / n as f32);
            h[((s * bins as f32) as usize).min(bins - 1)] += 1.0 / n as f32;
        }
        for (b, v) in h.iter().enumerate() {
            let want: f32 = (0..100)
                .map(|k| blackman_harris((b as f32 + (k as f32 + 0.5) / 100.0) / bins as f32))
                .sum::<f32>()
                / 100.0
                / bins as f32
                / 0.35875;
            assert!((v - want).abs() < 2e-3, "bin {b}: {v} vs {want}");
        }
    }

    /// The table lookup's integer part by rounding is the floor, or at an integer the
    /// cell below with weight 1: the same values as interpolating at `floor(x)`.
    #[test]
    fn blackman_harris_lookup_interpolates_at_the_floor() {
        let t = blackman_harris_inverse();
        let by_floor = |u: f32| {
            let x = u.clamp(0.0, 1.0) * BH_TABLE as f32;
            let i = (x.floor() as usize).min(BH_TABLE - 1);
            let f = x - i as f32;
            t[i] * (1.0 - f) + t[i + 1] * f
        };
        let warp = BlackmanHarrisWarp::new();
        let cells = (0..=BH_TABLE).map(|k| k as f32 / BH_TABLE as f32);
        let spread = (0..200_000).map(|k| k as f32 / 200_000.0);
        for u in cells.chain(spread).chain([0.999_999_9, 1.0, 1.5, -0.25]) {
            assert_eq!(warp.sample(u), by_floor(u), "u = {u}");
        }
    }

    #[test]
    fn shutter_curve_draws_times_where_the_shutter_is_open() {
        assert!(ShutterCurve::new(&[1.0, 1.0, 1.0]).is_none());
        // Open only in the second half: no time before 0.5.
        let c = ShutterCurve::new(&[0.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
        let times: Vec<f32> = (0..1000).map(|i| c.warp((i as f32 + 0.5) / 1000.0)).collect();
        assert!(times.iter().all(|&t| (0.25..=1.0).contains(&t)));
        // The ramp from 0.25 to 0.5 holds 0.125 of the area 0.625: a fifth of the times.
        let early = times.iter().filter(|&&t| t < 0.5).count();
        assert!((195..=205).contains(&early), "{early}");
        let mean = times.iter().sum::<f32>() / 1000.0;
        assert!((mean - 0.6833).abs() < 0.002, "{mean}"); // the area's centroid
    }

    #[test]
    fn power_heuristic_is_a_partition() {
        assert!((power_heuristic(1.0, 3.0) + power_heuristic(3.0, 1.0) - 1.0).abs() < 1e-6);
        assert_eq!(power_heuristic(1.0, 0.0), 1.0);
    }
}
