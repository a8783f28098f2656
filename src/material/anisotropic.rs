//! Anisotropic microfacets, as Cycles' Glossy, Metallic and Principled BSDFs use them when
//! their Anisotropy is not 0: GGX or Beckmann with roughnesses `αx` along the tangent and
//! `αy` across it (Cycles' `bsdf_aniso_D`, `bsdf_aniso_lambda`), in the lobe's own frame
//! where x is the tangent and z the normal. The isotropic case stays in
//! [`crate::material::microfacet`], whose formulas this reduces to when `αx = αy`.

use crate::math::{Vec2, Vec3};
use std::f32::consts::PI;

/// Roughnesses along the tangent and across it, and which distribution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aniso {
    pub ax: f32,
    pub ay: f32,
    pub beckmann: bool,
}

/// Principled's and the Metallic BSDF's αx, αy from `α = roughness²` and Anisotropy in
/// [0, 1]: the tangent's α is raised by `1/√(1 − 0.9·a)`, the other lowered by as much.
pub fn principled_alphas(alpha: f32, anisotropy: f32) -> (f32, f32) {
    let aspect = (1.0 - anisotropy.clamp(0.0, 1.0) * 0.9).sqrt();
    clamp_alphas(alpha / aspect, alpha * aspect)
}

/// The Glossy BSDF's αx, αy from `α = roughness²` and Anisotropy in (−1, 1): a positive
/// one lowers the tangent's α by `1 − a` and raises the other's, a negative one the
/// reverse (Cycles clamps it to ±0.99).
pub fn glossy_alphas(alpha: f32, anisotropy: f32) -> (f32, f32) {
    let a = anisotropy.clamp(-0.99, 0.99);
    if a < 0.0 {
        clamp_alphas(alpha / (1.0 + a), alpha * (1.0 + a))
    } else {
        clamp_alphas(alpha * (1.0 - a), alpha / (1.0 - a))
    }
}

/// Cycles' microfacet setup saturates each α.
fn clamp_alphas(ax: f32, ay: f32) -> (f32, f32) {
    (ax.clamp(0.0, 1.0), ay.clamp(0.0, 1.0))
}

impl Aniso {
    /// The isotropic α with the same multiscatter albedo (Cycles' `sqrt(αx·αy)`).
    pub fn mean_alpha(self) -> f32 {
        (self.ax * self.ay).sqrt()
    }

    /// `α² tan²θ` of `w` in the direction it leans.
    #[inline]
    fn alpha2_tan2(self, w: Vec3) -> f32 {
        let (x, y) = (self.ax * w.x, self.ay * w.y);
        (x * x + y * y) / (w.z * w.z)
    }

    #[inline]
    pub fn d(self, h: Vec3) -> f32 {
        if h.z <= 0.0 {
            return 0.0;
        }
        let s = Vec3::new(h.x / self.ax, h.y / self.ay, h.z);
        let c2 = s.z * s.z;
        let a2 = self.ax * self.ay;
        if self.beckmann {
            (-(s.x * s.x + s.y * s.y) / c2).exp() / (PI * a2 * c2 * c2)
        } else {
            let l2 = s.length_squared();
            1.0 / (PI * a2 * l2 * l2)
        }
    }

    /// Smith's Λ: GGX's closed form, or Cycles' rational fit for Beckmann.
    #[inline]
    pub fn lambda(self, w: Vec3) -> f32 {
        if w.z <= 0.0 {
            return f32::INFINITY;
        }
        let x = self.alpha2_tan2(w);
        if !self.beckmann {
            return 0.5 * ((1.0 + x).sqrt() - 1.0);
        }
        if x < 0.39 {
            return 0.0;
        }
        let a = x.sqrt().recip();
        ((0.396 * a - 1.259) * a + 1.0) / ((2.181 * a + 3.535) * a)
    }

    /// A facet normal for `wo`: GGX's visible normals (Heitz 2018, stretched by αx, αy),
    /// or Beckmann's slopes drawn by `D·cos θh` (a Gaussian in slope space).
    pub fn sample_h(self, wo: Vec3, u: Vec2) -> Vec3 {
        let (ax, ay) = (self.ax, self.ay);
        if self.beckmann {
            let r = (-(1.0 - u.x).max(1e-12).ln()).sqrt();
            let (s, c) = (2.0 * PI * u.y).sin_cos();
            return Vec3::new(-ax * r * c, -ay * r * s, 1.0).normalize();
        }
        let vh = Vec3::new(ax * wo.x, ay * wo.y, wo.z).normalize();
        let len2 = vh.x * vh.x + vh.y * vh.y;
        let t1 = if len2 > 1e-7 {
            Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
        } else {
            Vec3::X
        };
        let t2 = vh.cross(t1);
        let r = u.x.sqrt();
        let (sin, cos) = (2.0 * PI * u.y).sin_cos();
        let p1 = r * cos;
        let s = 0.5 * (1.0 + vh.z);
        let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * sin;
        let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
        Vec3::new(ax * nh.x, ay * nh.y, nh.z.max(1e-6)).normalize()
    }

    /// Density of [`Aniso::sample_h`] over facet normals.
    #[inline]
    pub fn pdf_h(self, wo: Vec3, h: Vec3) -> f32 {
        if self.beckmann {
            self.d(h) * h.z.max(0.0)
        } else if wo.z <= 0.0 {
            0.0
        } else {
            wo.dot(h).max(0.0) * self.d(h) / (wo.z * (1.0 + self.lambda(wo)))
        }
    }

    /// Reflection without Fresnel, `D·G2/(4 cos θi cos θo)`, and the pdf of `wi` when
    /// sampled by [`Aniso::sample_h`] from `wo`.
    pub fn reflection_eval(self, wi: Vec3, wo: Vec3) -> (f32, f32) {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return (0.0, 0.0);
        }
        let h = (wi + wo).normalize();
        let g2 = 1.0 / (1.0 + self.lambda(wi) + self.lambda(wo));
        let f = self.d(h) * g2 / (4.0 * wi.z * wo.z);
        (f, self.pdf_h(wo, h) / (4.0 * wo.dot(h).abs().max(1e-8)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::microfacet as mf;
    use crate::sampling::sampler::Rng;

    /// With αx = αy the anisotropic formulas are the isotropic ones.
    #[test]
    fn equal_alphas_give_the_isotropic_lobe() {
        let mut rng = Rng::for_sample(1, 2, 3, 4);
        for _ in 0..5000 {
            let alpha = 0.05 + 0.9 * rng.next_f32();
            let wi = crate::sampling::uniform_sphere(rng.next_2d());
            let wo = crate::sampling::uniform_sphere(rng.next_2d());
            let close = |a: f32, b: f32| (a - b).abs() <= 1e-3 * b.abs().max(1e-2);
            let ggx = Aniso {
                ax: alpha,
                ay: alpha,
                beckmann: false,
            };
            let (f, pdf) = ggx.reflection_eval(wi, wo);
            let (f0, pdf0) = mf::reflection_eval(wi, wo, alpha);
            assert!(close(f, f0) && close(pdf, pdf0), "GGX α {alpha}: {f} {f0} {pdf} {pdf0}");
            let beckmann = Aniso { beckmann: true, ..ggx };
            let (f, pdf) = beckmann.reflection_eval(wi, wo);
            let (f0, pdf0) = mf::beckmann::reflection_eval(wi, wo, alpha);
            assert!(
                close(f, f0) && close(pdf, pdf0),
                "Beckmann α {alpha}: {f} {f0} {pdf} {pdf0}"
            );
        }
    }

    /// Calls `f(h, dω)` over a grid of the upper hemisphere, denser near the pole where
    /// narrow lobes live (`z = 1 − t²`).
    fn hemisphere(n: usize, mut f: impl FnMut(Vec3, f32)) {
        for i in 0..n {
            for j in 0..n {
                let t = (i as f32 + 0.5) / n as f32;
                let z = 1.0 - t * t;
                let phi = 2.0 * PI * (j as f32 + 0.5) / n as f32;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let h = Vec3::new(r * phi.cos(), r * phi.sin(), z);
                f(h, (2.0 * t / n as f32) * 2.0 * PI / n as f32);
            }
        }
    }

    /// The normal distribution projects to unit area, `∫D(h) cos θh dω = 1`, and the
    /// sampling density integrates to 1, for stretched lobes too.
    #[test]
    fn distribution_and_pdf_are_normalised() {
        let wo = Vec3::new(0.5, 0.3, 0.81).normalize();
        for beckmann in [false, true] {
            let a = Aniso {
                ax: 0.5,
                ay: 0.12,
                beckmann,
            };
            let (mut projected, mut pdf) = (0.0, 0.0);
            hemisphere(600, |h, dw| {
                projected += a.d(h) * h.z * dw;
                pdf += a.pdf_h(wo, h) * dw;
            });
            assert!(
                (projected - 1.0).abs() < 0.01,
                "beckmann {beckmann}: ∫D cos = {projected}"
            );
            assert!((pdf - 1.0).abs() < 0.01, "beckmann {beckmann}: ∫pdf = {pdf}");
        }
    }

    /// Sampled facets have the histogram [`Aniso::pdf_h`] predicts: the mean of h is the
    /// pdf-weighted mean (a stretched lobe leans its facets along the tangent).
    #[test]
    fn samples_follow_the_pdf() {
        let wo = Vec3::new(0.4, -0.2, 0.89).normalize();
        for beckmann in [false, true] {
            let a = Aniso {
                ax: 0.6,
                ay: 0.15,
                beckmann,
            };
            let mut rng = Rng::for_sample(9, 8, 7, 6);
            let n = 200_000;
            let (mut x2, mut y2) = (0.0f64, 0.0f64);
            for _ in 0..n {
                let h = a.sample_h(wo, rng.next_2d());
                x2 += (h.x * h.x) as f64;
                y2 += (h.y * h.y) as f64;
            }
            // By the pdf: ∫ h.x² pdf dω, ∫ h.y² pdf dω on a grid.
            let (mut ex2, mut ey2) = (0.0f64, 0.0f64);
            hemisphere(500, |h, dw| {
                let p = (a.pdf_h(wo, h) * dw) as f64;
                ex2 += p * (h.x * h.x) as f64;
                ey2 += p * (h.y * h.y) as f64;
            });
            let (x2, y2) = (x2 / n as f64, y2 / n as f64);
            assert!(
                (x2 / ex2 - 1.0).abs() < 0.02,
                "beckmann {beckmann}: E[hx²] {x2} vs {ex2}"
            );
            assert!(
                (y2 / ey2 - 1.0).abs() < 0.03,
                "beckmann {beckmann}: E[hy²] {y2} vs {ey2}"
            );
            assert!(x2 > 4.0 * y2, "the lobe is stretched along the tangent");
        }
    }
}
