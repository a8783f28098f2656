//! The ray–triangle test of the mesh leaves (Möller–Trumbore on precomputed edges).

use crate::math::Vec3;

/// Barycentric hit of a triangle: `t` and the weights of vertices 1 and 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    pub t: f32,
    pub b1: f32,
    pub b2: f32,
}

/// Möller–Trumbore against a triangle given by `v0` and the edges `e1 = v1 − v0`,
/// `e2 = v2 − v0` (precomputed at build time). Two-sided.
#[inline(always)]
pub fn intersect_triangle(o: Vec3, d: Vec3, t_max: f32, v0: Vec3, e1: Vec3, e2: Vec3) -> Option<TriangleHit> {
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - v0;
    let b1 = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let q = s.cross(e1);
    let b2 = d.dot(q) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0 && t < t_max).then_some(TriangleHit { t, b1, b2 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn barycentrics_and_edges() {
        let (v0, v1, v2) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let (e1, e2) = (v1 - v0, v2 - v0);
        let h = intersect_triangle(Vec3::new(0.25, 0.5, 1.0), -Vec3::Z, f32::INFINITY, v0, e1, e2).unwrap();
        assert!((h.t - 1.0).abs() < 1e-6 && (h.b1 - 0.25).abs() < 1e-6 && (h.b2 - 0.5).abs() < 1e-6);
        // from behind (two-sided)
        assert!(intersect_triangle(Vec3::new(0.25, 0.5, -1.0), Vec3::Z, f32::INFINITY, v0, e1, e2).is_some());
        assert!(intersect_triangle(Vec3::new(0.75, 0.5, 1.0), -Vec3::Z, f32::INFINITY, v0, e1, e2).is_none());
        assert!(intersect_triangle(Vec3::new(0.25, 0.5, 1.0), Vec3::X, f32::INFINITY, v0, e1, e2).is_none());
    }
}
