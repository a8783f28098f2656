//! Sheen: the soft rim of cloth and dust, as Blender's Sheen BSDF and Principled sheen make
//! it. Two models, both in the shading frame (z = normal on `wo`'s side):
//!
//! - **Microfiber** (Blender's default, and Principled's sheen): the multiple-scattering
//!   sheen of Zeltner, Burley and Chiang, "Practical Multiple-Scattering Sheen Using
//!   Linearly Transformed Cosines" (2022). The lobe is a cosine distribution under a linear
//!   transform `[a 0 b; 0 a 0; 0 0 1]` in a frame turned towards `wo`; `a`, `b` and the
//!   lobe's albedo are Cycles' fitted table over (cos θo, roughness). Being a normalised
//!   distribution, it is sampled exactly: `f·cos/pdf` is the albedo.
//! - **Ashikhmin velvet** (older files' default): Ashikhmin, Premoze and Shirley's
//!   microfacet velvet, `D = exp(−cot²θh/σ²)/(π σ² sin⁴θh)` with a min-based shadowing,
//!   sampled uniformly over the hemisphere, as Cycles does.

use crate::material::microfacet::bilinear;
use crate::math::{Vec2, Vec3};
use crate::sampling::concentric_disk;
use std::f32::consts::FRAC_1_PI;

/// Cycles' `table_sheen_ltc`: `a`, then `b`, then the albedo, 32 × 32 each. (Fitted data:
/// an entry that happens to be close to ln 2 is not that constant.)
#[allow(clippy::approx_constant)]
const LTC: [f32; 3 * 32 * 32] = include!("sheen_ltc.in");
const N: usize = 32;

/// The microfiber sheen lobe at cos θo = `mu_o`: its transform `(a, b)` and its albedo, or
/// `None` where the fit is degenerate (Cycles then drops the closure).
pub fn microfiber(mu_o: f32, roughness: f32) -> Option<(f32, f32, f32)> {
    let r = roughness.clamp(1e-3, 1.0);
    // Cycles' `lookup_table_read_2D`, as the GGX albedo tables are read.
    let a = bilinear(&LTC[..N * N], mu_o, r);
    let b = bilinear(&LTC[N * N..2 * N * N], mu_o, r);
    let albedo = bilinear(&LTC[2 * N * N..], mu_o, r);
    (a.abs() >= 1e-5 && albedo >= 1e-5).then_some((a, b, albedo))
}

/// The frame of the lobe: x towards `wo`'s azimuth (Cycles' `make_orthonormals_safe_tangent`
/// of the normal and `wo`), as `(cos φ, sin φ)`.
fn azimuth(wo: Vec3) -> (f32, f32) {
    let len2 = wo.x * wo.x + wo.y * wo.y;
    if len2 < 1e-12 {
        return (1.0, 0.0);
    }
    let inv = len2.sqrt().recip();
    (wo.x * inv, wo.y * inv)
}

/// The transformed cosine's density at `l`, in the lobe's frame (Cycles' `bsdf_sheen_eval`).
fn ltc_density(l: Vec3, a: f32, b: f32) -> f32 {
    let len2 = (a * l.x + b * l.z).powi(2) + (a * l.y).powi(2) + l.z * l.z;
    FRAC_1_PI * l.z.max(0.0) * (a / len2).powi(2)
}

/// Microfiber sheen: the value without the cosine and the pdf of `wi` (the lobe's albedo
/// is in its weight).
pub fn microfiber_eval(wo: Vec3, wi: Vec3, a: f32, b: f32) -> (f32, f32) {
    if wi.z <= 0.0 || wo.z <= 0.0 {
        return (0.0, 0.0);
    }
    let (c, s) = azimuth(wo);
    let l = Vec3::new(c * wi.x + s * wi.y, -s * wi.x + c * wi.y, wi.z);
    let pdf = ltc_density(l, a, b);
    (pdf / wi.z, pdf)
}

/// A direction from the microfiber lobe (`None` below the surface).
pub fn microfiber_sample(wo: Vec3, a: f32, b: f32, u: Vec2) -> Option<Vec3> {
    let d = concentric_disk(u);
    let z = (1.0 - d.dot(d)).max(0.0).sqrt();
    let l = Vec3::new(d.x - z * b, d.y, z * a).normalize();
    let (c, s) = azimuth(wo);
    let wi = Vec3::new(c * l.x - s * l.y, s * l.x + c * l.y, l.z);
    (wi.z > 0.0).then_some(wi)
}

/// `1/σ²` of Ashikhmin velvet of roughness σ (Cycles keeps σ ≥ 0.01).
pub fn velvet_inv_sigma2(sigma: f32) -> f32 {
    let s = sigma.clamp(0.0, 1.0).max(0.01);
    1.0 / (s * s)
}

/// Ashikhmin velvet: the value without the cosine and the pdf of `wi` (uniform over the
/// hemisphere, as Cycles samples it).
pub fn velvet_eval(wo: Vec3, wi: Vec3, inv_sigma2: f32) -> (f32, f32) {
    if wo.z <= 0.0 || wi.z <= 0.0 {
        return (0.0, 0.0);
    }
    let h = (wo + wi).normalize();
    let (cos_nh, cos_hi) = (h.z, wo.dot(h).abs());
    if cos_nh.abs() >= 1.0 - 1e-5 || cos_hi <= 1e-5 {
        return (0.0, 0.0);
    }
    let ratio = (cos_nh / cos_hi).max(1e-5);
    let g = (2.0 * (ratio * wo.z).abs()).min(2.0 * (ratio * wi.z).abs()).min(1.0);
    let sin2 = 1.0 - cos_nh * cos_nh;
    let cot2 = cos_nh * cos_nh / sin2;
    let d = (-cot2 * inv_sigma2).exp() * inv_sigma2 * FRAC_1_PI / (sin2 * sin2);
    (0.25 * d * g / (wo.z * wi.z), 0.5 * FRAC_1_PI)
}

/// A direction for velvet: uniform over the hemisphere.
pub fn velvet_sample(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(theta: f32, phi: f32) -> Vec3 {
        Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos())
    }

    /// The table's corners are Cycles' (shader.tables): a(μ=0, r≈0) = 0.01415, and the
    /// albedo row of the roughest sheen rises towards grazing.
    #[test]
    fn lookups_read_the_table_at_its_nodes() {
        assert_eq!(bilinear(&LTC[..N * N], 0.0, 0.0), 0.01415);
        assert_eq!(bilinear(&LTC[..N * N], 1.0 / 31.0, 1.0 / 31.0), 0.01741);
        let albedo = |mu| microfiber(mu, 1.0).unwrap().2;
        assert!(albedo(0.1) > albedo(0.9), "{} {}", albedo(0.1), albedo(0.9));
    }

    /// The transformed cosine is a distribution: it integrates to 1 over the hemisphere (a
    /// little less where its tail dips under the horizon), whatever `wo`'s azimuth; samples
    /// follow it.
    #[test]
    fn microfiber_is_normalised_and_sampled_as_it_evaluates() {
        let n = 400;
        for (mu_o, r, phi_o) in [(0.8f32, 0.5f32, 0.0f32), (0.3, 0.2, 1.3), (0.1, 0.9, -2.0)] {
            let (a, b, _) = microfiber(mu_o, r).unwrap();
            let wo = dir(mu_o.acos(), phi_o);
            let mut total = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let z = (i as f32 + 0.5) / n as f32;
                    let phi = std::f32::consts::TAU * (j as f32 + 0.5) / n as f32;
                    let wi = dir(z.acos(), phi);
                    // d ω = dz dφ
                    total += microfiber_eval(wo, wi, a, b).1 * std::f32::consts::TAU / (n * n) as f32;
                }
            }
            assert!((0.9..1.0005).contains(&total), "μo {mu_o} r {r}: ∫pdf {total}");
            // f·cos = pdf, so the estimator's weight is 1 (times the albedo, in the lobe).
            let mut mean_z = 0.0;
            let mut count = 0;
            for k in 0..4096 {
                let u = Vec2::new((k % 64) as f32 / 64.0 + 0.0078, (k / 64) as f32 / 64.0 + 0.0078);
                if let Some(wi) = microfiber_sample(wo, a, b, u) {
                    let (f, pdf) = microfiber_eval(wo, wi, a, b);
                    assert!((f * wi.z / pdf - 1.0).abs() < 1e-4);
                    mean_z += wi.z;
                    count += 1;
                }
            }
            // The sampled mean cos θi against the density's, by quadrature.
            let mut quad = 0.0;
            for i in 0..n {
                for j in 0..n {
                    let z = (i as f32 + 0.5) / n as f32;
                    let phi = std::f32::consts::TAU * (j as f32 + 0.5) / n as f32;
                    let p = microfiber_eval(wo, dir(z.acos(), phi), a, b).1;
                    quad += z * p * std::f32::consts::TAU / (n * n) as f32;
                }
            }
            let sampled = mean_z / count as f32 * (count as f32 / 4096.0);
            assert!((sampled - quad).abs() < 0.01, "μo {mu_o}: {sampled} vs {quad}");
        }
    }

    /// Velvet is symmetric in its two directions and zero below the surface.
    #[test]
    fn velvet_is_reciprocal() {
        let s = velvet_inv_sigma2(0.4);
        for (a, b) in [(0.3f32, 1.1f32), (1.2, 0.2), (0.7, 0.7)] {
            let (wo, wi) = (dir(a, 0.3), dir(b, 2.5));
            let (f1, _) = velvet_eval(wo, wi, s);
            let (f2, _) = velvet_eval(wi, wo, s);
            assert!((f1 - f2).abs() <= 1e-5 * f1.max(1.0), "{f1} {f2}");
            assert!(f1 > 0.0);
        }
        assert_eq!(velvet_eval(dir(0.3, 0.0), dir(2.0, 0.0), s), (0.0, 0.0));
    }
}
