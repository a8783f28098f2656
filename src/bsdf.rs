//! Scattering helpers shared by the integrators: mirror and Snell directions and exact
//! dielectric Fresnel. Directions point away from the surface; `n` is on the side of `wo`.

use crate::math::Vec3;

/// Mirror direction of `wo` about `n`.
#[inline]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    2.0 * wo.dot(n) * n - wo
}

/// Refraction of `wo` through a surface with normal `n` (on `wo`'s side) and relative index
/// `eta = n_transmitted / n_incident`; `None` on total internal reflection.
#[inline]
pub fn refract(wo: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = wo.dot(n);
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some((-wo / eta + (cos_i / eta - cos_t) * n).normalize())
}

/// Unpolarised Fresnel reflectance of a dielectric interface for incidence cosine `cos_i`
/// and relative index `eta = n_t / n_i`; 1 under total internal reflection.
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_matches_the_measured_glass_table() {
        // conventions doc §7.6: R at 0°, 60°, 80° for IOR 1.5, and from inside at 40°
        let f = |deg: f32, eta: f32| fresnel_dielectric(deg.to_radians().cos(), eta);
        assert!((f(0.0, 1.5) - 0.04).abs() < 1e-5);
        assert!((f(60.0, 1.5) - 0.08919).abs() < 1e-4);
        assert!((f(80.0, 1.5) - 0.38770).abs() < 1e-4);
        assert!((f(40.0, 1.0 / 1.5) - 0.24529).abs() < 1e-4);
        assert_eq!(f(45.0, 1.0 / 1.5), 1.0);
    }

    #[test]
    fn snell_and_tir() {
        let n = Vec3::Z;
        let wo = Vec3::new(30f32.to_radians().sin(), 0.0, 30f32.to_radians().cos());
        let t = refract(wo, n, 1.5).unwrap();
        // sin θt = sin 30° / 1.5, on the far side, bent towards the normal
        assert!((t.x + 0.5 / 1.5).abs() < 1e-6 && t.z < 0.0);
        let steep = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
        assert!(refract(steep, n, 1.0 / 1.5).is_none());
        assert!((reflect(wo, n) - Vec3::new(-wo.x, 0.0, wo.z)).length() < 1e-6);
    }
}
