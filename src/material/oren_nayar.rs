//! Rough diffuse reflection as Cycles 5.0 renders a Diffuse BSDF's (and Principled's
//! Diffuse) Roughness: Fujii's improved Oren-Nayar model with the energy-preserving
//! multiple-scattering term of the OpenPBR specification (Cycles' `bsdf_oren_nayar.h`).
//! Directions are local (z = normal); sampled by cosine, as Cycles does.

use crate::math::Vec3;
use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, PI};

/// The closure's constants: Fujii's `A` and `B` for the roughness σ, and the multiple
/// scattering term for the albedo and the view (all but its `1 − E(μi)` factor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrenNayar {
    pub a: f32,
    pub b: f32,
    pub ms: Vec3,
}

/// Cycles' `bsdf_oren_nayar_G`: the directional albedo's angular part.
fn g(cos: f32) -> f32 {
    if cos < 1e-6 {
        // tan θ misbehaves at grazing angles: Cycles' Taylor expansion.
        return (FRAC_PI_2 - 2.0 / 3.0) - cos;
    }
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let theta = cos.clamp(-1.0, 1.0).acos();
    sin * (theta - 2.0 / 3.0 - sin * cos) + 2.0 / 3.0 * (sin / cos) * (1.0 - sin * sin * sin)
}

impl OrenNayar {
    /// Cycles' `bsdf_oren_nayar_setup` for roughness `sigma`, albedo `albedo` (clamped to
    /// [0, 1]) and the view's cosine `mu_o`.
    pub fn new(sigma: f32, albedo: Vec3, mu_o: f32) -> Self {
        let sigma = sigma.clamp(0.0, 1.0);
        let a = 1.0 / (PI + sigma * (FRAC_PI_2 - 2.0 / 3.0));
        let b = sigma * a;
        if b <= 0.0 {
            // Lambert (Cycles' eval takes that branch; the term below would be ∞·0).
            return OrenNayar { a, b, ms: Vec3::ZERO };
        }
        let albedo = albedo.clamp(Vec3::ZERO, Vec3::ONE);
        let e_avg = a * PI + ((2.0 * PI - 5.6) / 3.0) * b;
        let e_ms = FRAC_1_PI * albedo * albedo * (e_avg / (1.0 - e_avg)) / (Vec3::ONE - albedo * (1.0 - e_avg));
        let e_view = a * PI + b * g(mu_o.max(0.0));
        OrenNayar {
            a,
            b,
            ms: e_ms * (1.0 - e_view),
        }
    }

    /// `f(wo, wi)` without the cosine (zero below the surface).
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        if wi.z <= 0.0 || wo.z <= 0.0 {
            return Vec3::ZERO;
        }
        if self.b <= 0.0 {
            return Vec3::splat(FRAC_1_PI);
        }
        let (nl, nv) = (wi.z, wo.z);
        let mut t = wi.dot(wo) - nl * nv;
        if t > 0.0 {
            t /= nl.max(nv) + f32::MIN_POSITIVE;
        }
        let single = self.a + self.b * t;
        let e_light = self.a * PI + self.b * g(nl);
        Vec3::splat(single) + self.ms * (1.0 - e_light)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::cosine_hemisphere;
    use crate::sampling::sampler::Rng;

    /// Directional albedo `∫ f cos dωi` by cosine sampling.
    fn albedo(on: &OrenNayar, wo: Vec3) -> Vec3 {
        let mut rng = Rng::for_sample(3, 1, 4, 1);
        let n = 200_000;
        let mut sum = Vec3::ZERO;
        for _ in 0..n {
            let wi = cosine_hemisphere(rng.next_2d());
            sum += on.eval(wo, wi) * PI; // f·cos/pdf with pdf = cos/π
        }
        sum / n as f32
    }

    /// White is kept (the multiple-scattering term's purpose) at every roughness and view;
    /// roughness 0 is Lambert.
    #[test]
    fn white_furnace_and_lambert_limit() {
        for sigma in [0.0, 0.3, 0.7, 1.0] {
            for deg in [0.0f32, 40.0, 75.0] {
                let wo = Vec3::new(deg.to_radians().sin(), 0.0, deg.to_radians().cos());
                let on = OrenNayar::new(sigma, Vec3::ONE, wo.z);
                let e = albedo(&on, wo).x;
                assert!((e - 1.0).abs() < 0.01, "σ {sigma} θ {deg}: albedo {e}");
            }
        }
        let lambert = OrenNayar::new(0.0, Vec3::splat(0.5), 0.7);
        let f = lambert.eval(
            Vec3::new(0.3, 0.0, 0.95).normalize(),
            Vec3::new(-0.5, 0.2, 0.8).normalize(),
        );
        assert!((f - Vec3::splat(FRAC_1_PI)).abs().max_element() < 1e-6, "{f}");
    }

    /// Rough surfaces are brighter towards the light (back-scattering) than Lambert.
    #[test]
    fn rough_surfaces_scatter_back() {
        let on = OrenNayar::new(1.0, Vec3::splat(0.8), 0.5);
        let wo = Vec3::new(0.866, 0.0, 0.5);
        let back = on.eval(wo, wo);
        let forward = on.eval(wo, Vec3::new(-0.866, 0.0, 0.5));
        assert!(back.x > 1.5 * forward.x, "back {back} forward {forward}");
    }
}
