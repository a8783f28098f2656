//! Isotropic GGX microfacets as Cycles uses them (conventions §7): α = roughness²,
//! height-correlated Smith masking, visible-normal sampling, and the directional-albedo
//! tables behind the multiscatter energy compensation (§7.3) and Principled layering (§7.5).
//! Directions are local (z = normal).

use crate::material::bsdf::fresnel_dielectric;
use crate::math::{fast, Vec2, Vec3};
use std::f32::consts::PI;
use std::sync::OnceLock;

/// Below this α a lobe is treated as a perfect mirror / smooth interface.
pub const SMOOTH_ALPHA: f32 = 1e-4;

#[inline]
pub fn d(h: Vec3, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let c2 = h.z * h.z;
    let t = c2 * (a2 - 1.0) + 1.0;
    a2 / (PI * t * t)
}

#[inline]
pub fn lambda(w: Vec3, alpha: f32) -> f32 {
    let c2 = w.z * w.z;
    if c2 <= 0.0 {
        return f32::INFINITY;
    }
    let tan2 = ((1.0 - c2) / c2).max(0.0);
    0.5 * ((1.0 + alpha * alpha * tan2).sqrt() - 1.0)
}

#[inline]
pub fn g1(w: Vec3, alpha: f32) -> f32 {
    1.0 / (1.0 + lambda(w, alpha))
}

/// Height-correlated Smith G2.
#[inline]
pub fn g2(wi: Vec3, wo: Vec3, alpha: f32) -> f32 {
    1.0 / (1.0 + lambda(wi, alpha) + lambda(wo, alpha))
}

/// A visible normal for `wo` (Heitz 2018, "Sampling the GGX Distribution of Visible
/// Normals"); `wo.z > 0`.
pub fn sample_vndf(wo: Vec3, alpha: f32, u: Vec2) -> Vec3 {
    let (sin, cos) = crate::math::fast::sin_cos(vndf_angle(u));
    sample_vndf_at(wo, alpha, u, cos, sin)
}

/// The angle whose cosine and sine [`sample_vndf_at`] takes.
#[inline(always)]
pub fn vndf_angle(u: Vec2) -> f32 {
    2.0 * PI * u.y
}

/// [`sample_vndf`] with the trigonometry of [`vndf_angle`] done by the caller (a loop over
/// many samples takes it apart, so that the rest vectorises).
#[inline(always)]
pub fn sample_vndf_at(wo: Vec3, alpha: f32, u: Vec2, cos_phi: f32, sin_phi: f32) -> Vec3 {
    let vh = Vec3::new(alpha * wo.x, alpha * wo.y, wo.z).normalize();
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let t1 = if len2 > 0.0 {
        Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
    } else {
        Vec3::X
    };
    let t2 = vh.cross(t1);
    let r = u.x.sqrt();
    let p1 = r * cos_phi;
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * sin_phi;
    let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(1e-6)).normalize()
}

/// Density of [`sample_vndf`] over half vectors.
#[inline]
pub fn pdf_vndf(wo: Vec3, h: Vec3, alpha: f32) -> f32 {
    if wo.z <= 0.0 {
        return 0.0;
    }
    g1(wo, alpha) * wo.dot(h).max(0.0) * d(h, alpha) / wo.z
}

/// Single-scatter reflection without Fresnel: `D·G2/(4 cos θi cos θo)`.
#[inline]
pub fn reflection(wi: Vec3, wo: Vec3, alpha: f32) -> f32 {
    if wi.z <= 0.0 || wo.z <= 0.0 {
        return 0.0;
    }
    let h = (wi + wo).normalize();
    d(h, alpha) * g2(wi, wo, alpha) / (4.0 * wi.z * wo.z)
}

/// Solid-angle pdf of reflection directions from VNDF sampling.
#[inline]
pub fn reflection_pdf(wi: Vec3, wo: Vec3, alpha: f32) -> f32 {
    if wi.z <= 0.0 || wo.z <= 0.0 {
        return 0.0;
    }
    let h = (wi + wo).normalize();
    pdf_vndf(wo, h, alpha) / (4.0 * wo.dot(h).abs().max(1e-8))
}

/// Both of the above in one pass (the light-sampling hot path): with VNDF sampling the
/// reflection pdf reduces to `G1(wo)·D/(4 cos θo)`.
///
/// Written with two divisions and two square roots instead of six and three, a chain
/// that every light sample waited on. With `v = wi + wo` (so `cos²θh = (zi+zo)²/|v|²`),
/// `D = α²|v|⁴ / (π((zi+zo)²(α²−1) + |v|²)²)`; with `S(w) = √(z² + α²(1−z²))`,
/// `1 + 2Λ(w) = S(w)/z`, so `4 zi zo (1 + Λi + Λo) = 2(zo·S(wi) + zi·S(wo))` and
/// `4 zo (1 + Λo) = 2(zo + S(wo))`.
#[inline]
pub fn reflection_eval(wi: Vec3, wo: Vec3, alpha: f32) -> (f32, f32) {
    if wi.z <= 0.0 || wo.z <= 0.0 {
        return (0.0, 0.0);
    }
    let a2 = alpha * alpha;
    let v = wi + wo;
    let l2 = v.length_squared();
    let zh = wi.z + wo.z;
    let t = zh * zh * (a2 - 1.0) + l2;
    let dh = a2 * l2 * l2 / (PI * t * t);
    let s = |z: f32| (z * z + a2 * (1.0 - z * z)).max(0.0).sqrt();
    let (si, so) = (s(wi.z), s(wo.z));
    let half_dh = 0.5 * dh;
    (half_dh / (wo.z * si + wi.z * so), half_dh / (wo.z + so))
}

/// The Beckmann distribution as Cycles evaluates it (its "Beckmann" choice on Glossy, Glass,
/// Refraction and Metallic): the same α = roughness², Smith masking with Walter et al.'s
/// rational approximation of Λ (Cycles' `bsdf_lambda`), and no multiscatter compensation.
/// Sampled by `D·cos θh` (not by visible normals): simpler, and its pdf is exact for it.
pub mod beckmann {
    use crate::math::{Vec2, Vec3};
    use std::f32::consts::PI;

    #[inline]
    pub fn d(h: Vec3, alpha: f32) -> f32 {
        let a2 = alpha * alpha;
        let c2 = (h.z * h.z).min(1.0);
        if c2 <= 0.0 {
            return 0.0;
        }
        (-(1.0 - c2) / (c2 * a2)).exp() / (PI * a2 * c2 * c2)
    }

    /// Cycles' Λ: 0 where `a = 1/(α tan θ) ≥ 1.6`, a rational fit below.
    #[inline]
    pub fn lambda(w: Vec3, alpha: f32) -> f32 {
        let c2 = w.z * w.z;
        if c2 <= 0.0 {
            return f32::INFINITY;
        }
        let x = alpha * alpha * (1.0 / c2 - 1.0).max(0.0);
        if x < 0.39 {
            return 0.0;
        }
        let a = x.sqrt().recip();
        ((0.396 * a - 1.259) * a + 1.0) / ((2.181 * a + 3.535) * a)
    }

    /// Height-correlated Smith G2, as for GGX.
    #[inline]
    pub fn g2(wi: Vec3, wo: Vec3, alpha: f32) -> f32 {
        1.0 / (1.0 + lambda(wi, alpha) + lambda(wo, alpha))
    }

    /// A facet normal drawn with density [`pdf_h`] (`tan²θ = −α² ln(1 − u)`).
    pub fn sample_h(alpha: f32, u: Vec2) -> Vec3 {
        let tan2 = -alpha * alpha * (1.0 - u.x).max(1e-12).ln();
        let cos = (1.0 + tan2).sqrt().recip();
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let (s, c) = (2.0 * PI * u.y).sin_cos();
        Vec3::new(sin * c, sin * s, cos)
    }

    /// Density of [`sample_h`] over facet normals: `D(h)·cos θh`.
    #[inline]
    pub fn pdf_h(h: Vec3, alpha: f32) -> f32 {
        d(h, alpha) * h.z.max(0.0)
    }

    /// Reflection without Fresnel, `D·G2/(4 cos θi cos θo)`, and the pdf of `wi`.
    pub fn reflection_eval(wi: Vec3, wo: Vec3, alpha: f32) -> (f32, f32) {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return (0.0, 0.0);
        }
        let h = (wi + wo).normalize();
        let f = d(h, alpha) * g2(wi, wo, alpha) / (4.0 * wi.z * wo.z);
        (f, pdf_h(h, alpha) / (4.0 * wo.dot(h).abs().max(1e-8)))
    }
}

const N_MU: usize = 32;
const N_ALPHA: usize = 32;
const N_F0: usize = 8;
/// √F0 spanned by the dielectric table (IOR up to ≈ 4).
const MAX_SQRT_F0: f32 = 0.6;

const fn axis(i: usize, n: usize) -> f32 {
    i as f32 / (n - 1) as f32
}

fn eta_from_sqrt_f0(s: f32) -> f32 {
    let s = s.min(0.999);
    (1.0 + s) / (1.0 - s)
}

/// Monte Carlo directional albedo with `n×n` stratified VNDF samples (f·cos/pdf = F·G2/G1).
fn albedo(mu: f32, alpha: f32, eta: Option<f32>, n: usize) -> f32 {
    albedo_with(mu, alpha, |c| eta.map_or(1.0, |e| fresnel_dielectric(c, e)), n)
}

/// [`albedo`] under the Fresnel term `fresnel` of the cosine to the microfacet normal.
fn albedo_with(mu: f32, alpha: f32, fresnel: impl Fn(f32) -> f32, n: usize) -> f32 {
    let mu = mu.max(1e-3);
    let alpha = alpha.max(SMOOTH_ALPHA);
    let wo = Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
    let g1o = g1(wo, alpha);
    let mut sum = 0.0;
    for i in 0..n * n {
        let u = Vec2::new(((i % n) as f32 + 0.5) / n as f32, ((i / n) as f32 + 0.5) / n as f32);
        let h = sample_vndf(wo, alpha, u);
        let wi = 2.0 * wo.dot(h) * h - wo;
        if wi.z <= 0.0 {
            continue;
        }
        sum += fresnel(wo.dot(h)) * g2(wi, wo, alpha) / g1o;
    }
    sum / (n * n) as f32
}

/// One α row of a table over μ, computed in parallel over rows at first use.
fn table(rows: usize, row: impl Fn(usize, f32) -> f32 + Sync) -> Vec<f32> {
    use rayon::prelude::*;
    (0..rows)
        .into_par_iter()
        .flat_map_iter(|r| (0..N_MU).map(move |m| (r, m)).collect::<Vec<_>>())
        .map(|(r, m)| row(r, axis(m, N_MU)))
        .collect()
}

/// Precomputed offline: at runtime 16² samples per entry leave a 0.5% bias (the stratified
/// grid converges as 1/n through the VNDF warp), and 256² would take seconds.
const E_TABLE: [f32; N_MU * N_ALPHA] = include!("ggx_albedo.in");

/// E_avg(α) = 2∫E μ dμ by the trapezoid rule on the μ grid, evaluated at compile time: a
/// table built at first use cost every lookup a check of its `OnceLock`, one more step in
/// the chain of building a BSDF.
const E_AVG_TABLE: [f32; N_ALPHA] = {
    let mut t = [0.0; N_ALPHA];
    let mut a = 0;
    while a < N_ALPHA {
        let mut s = 0.0;
        let mut m = 0;
        while m < N_MU - 1 {
            let f0 = E_TABLE[a * N_MU + m] * axis(m, N_MU);
            let f1 = E_TABLE[a * N_MU + m + 1] * axis(m + 1, N_MU);
            s += 0.5 * (f0 + f1);
            m += 1;
        }
        t[a] = 2.0 * s / (N_MU - 1) as f32;
        a += 1;
    }
    t
};

/// E_F(μ, α, √F0): albedo with exact dielectric Fresnel at η(F0), rows (√F0, α).
fn dielectric_table() -> &'static [f32] {
    static T: OnceLock<Vec<f32>> = OnceLock::new();
    T.get_or_init(|| {
        table(N_F0 * N_ALPHA, |r, mu| {
            let eta = eta_from_sqrt_f0(axis(r / N_ALPHA, N_F0) * MAX_SQRT_F0);
            albedo(mu, axis(r % N_ALPHA, N_ALPHA), Some(eta), 8)
        })
    })
}

/// Position of `x ∈ [0, 1]` on an `n`-point grid: lower index and weight of the upper one.
#[inline]
fn cell(x: f32, n: usize) -> (usize, f32) {
    fast::table_cell(x.clamp(0.0, 1.0) * (n - 1) as f32, n as u32 - 2)
}

/// A 32 × 32 table (rows of α, each of μ, both over [0, 1]) at `(mu, alpha)`: Cycles'
/// `lookup_table_read_2D` (the sheen's table is laid out the same).
#[inline]
pub(crate) fn bilinear(t: &[f32], mu: f32, alpha: f32) -> f32 {
    let (m, fm) = cell(mu, N_MU);
    let (a, fa) = cell(alpha, N_ALPHA);
    let at = |a: usize, m: usize| t[a * N_MU + m];
    let lo = at(a, m) * (1.0 - fm) + at(a, m + 1) * fm;
    let hi = at(a + 1, m) * (1.0 - fm) + at(a + 1, m + 1) * fm;
    lo * (1.0 - fa) + hi * fa
}

/// Directional albedo of single-scatter GGX with F = 1.
pub fn albedo_e(mu: f32, alpha: f32) -> f32 {
    bilinear(&E_TABLE, mu, alpha).clamp(1e-3, 1.0)
}

pub fn albedo_avg(alpha: f32) -> f32 {
    let (a, fa) = cell(alpha, N_ALPHA);
    let t = &E_AVG_TABLE;
    (t[a] * (1.0 - fa) + t[a + 1] * fa).clamp(1e-3, 1.0)
}

/// Directional albedo of single-scatter GGX reflection with dielectric Fresnel of `eta`.
pub fn albedo_dielectric(mu: f32, alpha: f32, eta: f32) -> f32 {
    let s = ((eta - 1.0) / (eta + 1.0)).abs() / MAX_SQRT_F0;
    let (i, fs) = cell(s, N_F0);
    let t = dielectric_table();
    let stride = N_MU * N_ALPHA;
    let lo = bilinear(&t[i * stride..(i + 1) * stride], mu, alpha);
    let hi = bilinear(&t[(i + 1) * stride..(i + 2) * stride], mu, alpha);
    lo * (1.0 - fs) + hi * fs
}

/// Cycles' `ggx_gen_schlick_s` at Schlick's exponent 5: how far from F0 towards 1 the
/// directional albedo of an energy-preserving GGX lobe under Schlick's Fresnel has gone,
/// so that its albedo is `F0 + (1 − F0)·s` (what Cycles estimates a metal's albedo by).
pub fn schlick_share(mu: f32, alpha: f32) -> f32 {
    static T: OnceLock<Vec<f32>> = OnceLock::new();
    let t = T.get_or_init(|| {
        table(N_ALPHA, |r, mu| {
            let alpha = axis(r, N_ALPHA);
            let schlick = albedo_with(mu, alpha, |c| (1.0 - c.clamp(0.0, 1.0)).powi(5), 16);
            schlick / albedo(mu, alpha, None, 16).max(1e-6)
        })
    });
    bilinear(t, mu, alpha).clamp(0.0, 1.0)
}

/// Cycles' `ggx_gen_schlick_ior_s` estimate: the directional albedo of an energy-preserving
/// GGX lobe under the dielectric Fresnel of `eta` (single scattering with Fresnel over
/// single scattering without).
pub fn dielectric_reflectance(mu: f32, alpha: f32, eta: f32) -> f32 {
    (albedo_dielectric(mu, alpha, eta) / albedo_e(mu, alpha)).clamp(0.0, 1.0)
}

/// Cycles' multiscatter factor `1 + F_ms·(1 − E(μo))/E(μo)` (§7.3) for mean Fresnel `f_avg`.
#[inline]
pub fn multiscatter(mu_o: f32, alpha: f32, f_avg: Vec3) -> Vec3 {
    if alpha < SMOOTH_ALPHA {
        return Vec3::ONE;
    }
    let e = albedo_e(mu_o, alpha);
    let ea = albedo_avg(alpha);
    let f_ms = f_avg * ea / (Vec3::ONE - f_avg * (1.0 - ea));
    Vec3::ONE + f_ms * ((1.0 - e) / e)
}

const N_ETA: usize = 128;
/// log2 η spanned by the average-Fresnel table (η from 1/4 to 4).
const LOG2_ETA_RANGE: f32 = 2.0;

/// Hemispherical average of dielectric Fresnel, `2∫F(μ)μ dμ`, from a table over log η
/// (the integrand is steep near grazing, so each entry uses 2048 points in μ).
pub fn fresnel_avg(eta: f32) -> f32 {
    static T: OnceLock<Vec<f32>> = OnceLock::new();
    let t = T.get_or_init(|| {
        (0..N_ETA)
            .map(|i| {
                let eta = (LOG2_ETA_RANGE * (2.0 * axis(i, N_ETA) - 1.0)).exp2();
                const N: usize = 2048;
                let sum: f32 = (0..N)
                    .map(|j| (j as f32 + 0.5) / N as f32)
                    .map(|mu| fresnel_dielectric(mu, eta) * mu)
                    .sum();
                2.0 * sum / N as f32
            })
            .collect()
    });
    let x = 0.5 * (eta.log2() / LOG2_ETA_RANGE + 1.0);
    let (i, f) = cell(x, N_ETA);
    t[i] * (1.0 - f) + t[i + 1] * f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-pass form agrees with the textbook `D·G2/(4 cos cos)` and VNDF pdf.
    #[test]
    fn reflection_eval_matches_its_parts() {
        let mut rng = crate::sampling::sampler::Rng::for_sample(5, 6, 7, 8);
        for _ in 0..20000 {
            let alpha = 0.01 + 0.99 * rng.next_f32();
            let wi = crate::sampling::uniform_sphere(rng.next_2d());
            let wo = crate::sampling::uniform_sphere(rng.next_2d());
            let (f, pdf) = reflection_eval(wi, wo, alpha);
            let (f0, pdf0) = (reflection(wi, wo, alpha), reflection_pdf(wi, wo, alpha));
            let close = |a: f32, b: f32| (a - b).abs() <= 2e-4 * b.abs().max(1e-3);
            assert!(
                close(f, f0) && close(pdf, pdf0),
                "α {alpha} wi {wi} wo {wo}: {f} vs {f0}, {pdf} vs {pdf0}"
            );
        }
    }

    #[test]
    fn albedo_matches_the_measured_multiscatter_ratio() {
        // §7.3: α = 0.25, white: ratio 1/E(μo) = 1.0919 / 1.1055 / 1.1586 at μo 1 / .871 / .541
        for (mu, want) in [(1.0, 1.0919), (0.871, 1.1055), (0.541, 1.1586)] {
            let got = multiscatter(mu, 0.25, Vec3::ONE).x;
            assert!((got - want).abs() < 0.004, "μ {mu}: {got} vs {want}");
        }
        assert!((albedo_avg(0.25) - 0.8823).abs() < 0.004, "{}", albedo_avg(0.25));
        let half = multiscatter(1.0, 0.25, Vec3::splat(0.5)).x;
        assert!((half - 1.0431).abs() < 0.003, "{half}");
    }

    #[test]
    fn vndf_pdf_integrates_to_one() {
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let alpha = 0.3;
        // ∫ pdf_h dω_h over the hemisphere by a uniform-hemisphere grid
        let n = 400;
        let mut s = 0.0;
        for i in 0..n {
            for j in 0..n {
                let z = (i as f32 + 0.5) / n as f32;
                let phi = 2.0 * PI * (j as f32 + 0.5) / n as f32;
                let r = (1.0 - z * z).sqrt();
                let h = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                s += pdf_vndf(wo, h, alpha);
            }
        }
        let integral = s * 2.0 * PI / (n * n) as f32;
        assert!((integral - 1.0).abs() < 0.01, "{integral}");
    }

    #[test]
    fn dielectric_average_fresnel() {
        // §7.5: F_avg = 0.0918 for η = 1.5
        assert!((fresnel_avg(1.5) - 0.0918).abs() < 0.001, "{}", fresnel_avg(1.5));
    }
}
#[cfg(test)]
mod table_maker {
    /// Writes the body of `ggx_albedo.in`.
    #[test]
    #[ignore]
    fn print_albedo_table() {
        use rayon::prelude::*;
        let v: Vec<f32> = (0..super::N_ALPHA * super::N_MU)
            .into_par_iter()
            .map(|i| {
                super::albedo(
                    super::axis(i % super::N_MU, super::N_MU),
                    super::axis(i / super::N_MU, super::N_ALPHA),
                    None,
                    256,
                )
            })
            .collect();
        let body: Vec<String> = v
            .chunks(8)
            .map(|c| c.iter().map(|x| format!("{x:.6},")).collect::<Vec<_>>().join(" "))
            .collect();
        std::fs::write("ggx_albedo.txt", body.join("\n")).unwrap();
    }
}
