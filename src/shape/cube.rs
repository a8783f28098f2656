//! The canonical cube: slab test, face normals and Blender's default cube unwrap.

use super::LocalSurface;
use crate::math::{Aabb, Vec2, Vec3};

/// The cube [-1, 1]³. UVs reproduce Blender's default cube unwrap (a cross of six
/// quarter-width squares: −X, +Y, +X, −Y stacked in the column u ∈ [0.375, 0.625], −Z and +Z
/// beside +X).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cube;

impl Cube {
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        let inv = d.recip();
        let t0 = (Vec3::splat(-1.0) - o) * inv;
        let t1 = (Vec3::splat(1.0) - o) * inv;
        let near = t0.min(t1).max_element();
        let far = t0.max(t1).min_element();
        if near > far {
            return None;
        }
        super::nearest_root(near, far, t_max)
    }

    pub fn surface(&self, p: Vec3) -> LocalSurface {
        // Each face: (normal, tangent along +u, uv). Coordinates are clamped so that points a
        // rounding error off the face still map inside their square.
        let (x, y, z) = (p.x.clamp(-1.0, 1.0), p.y.clamp(-1.0, 1.0), p.z.clamp(-1.0, 1.0));
        let q = 0.125;
        let (normal, dpdu, uv) = match face(p) {
            Face::NegX => (-Vec3::X, Vec3::Z, Vec2::new(0.375 + q * (z + 1.0), q * (y + 1.0))),
            Face::PosX => (Vec3::X, Vec3::Z, Vec2::new(0.375 + q * (z + 1.0), 0.5 + q * (1.0 - y))),
            Face::NegY => (
                -Vec3::Y,
                Vec3::Z,
                Vec2::new(0.375 + q * (z + 1.0), 0.75 + q * (1.0 - x)),
            ),
            Face::PosY => (Vec3::Y, Vec3::Z, Vec2::new(0.375 + q * (z + 1.0), 0.25 + q * (x + 1.0))),
            Face::NegZ => (-Vec3::Z, Vec3::X, Vec2::new(0.125 + q * (x + 1.0), 0.5 + q * (1.0 - y))),
            Face::PosZ => (Vec3::Z, -Vec3::X, Vec2::new(0.625 + q * (1.0 - x), 0.5 + q * (1.0 - y))),
        };
        // A face spans 2 units of object space and 1/4 of the unwrap's width: |∂p/∂u| = 8.
        LocalSurface {
            normal,
            dpdu: dpdu * 8.0,
            uv,
        }
    }

    /// UV at `p` from a per-face table: face order −X, +X, −Y, +Y, −Z, +Z; corners at
    /// face coordinates (s, t) = (0,0), (1,0), (0,1), (1,1), where s and t run along the
    /// face's two other axes in x, y, z order (an X face: s along y, t along z), bilinearly
    /// interpolated.
    pub fn face_uv(faces: &[[Vec2; 4]; 6], p: Vec3) -> Vec2 {
        let (index, a, b) = match face(p) {
            Face::NegX => (0, p.y, p.z),
            Face::PosX => (1, p.y, p.z),
            Face::NegY => (2, p.x, p.z),
            Face::PosY => (3, p.x, p.z),
            Face::NegZ => (4, p.x, p.y),
            Face::PosZ => (5, p.x, p.y),
        };
        let (s, t) = (0.5 * (a.clamp(-1.0, 1.0) + 1.0), 0.5 * (b.clamp(-1.0, 1.0) + 1.0));
        let c = &faces[index];
        c[0].lerp(c[1], s).lerp(c[2].lerp(c[3], s), t)
    }

    /// ∂p/∂v of the face containing `p` (|∂p/∂v| = 8, like ∂p/∂u).
    pub fn dpdv(&self, p: Vec3) -> Vec3 {
        8.0 * match face(p) {
            Face::NegX => Vec3::Y,
            Face::PosX => -Vec3::Y,
            Face::NegY => -Vec3::X,
            Face::PosY => Vec3::X,
            Face::NegZ | Face::PosZ => -Vec3::Y,
        }
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0))
    }
}

enum Face {
    NegX,
    PosX,
    NegY,
    PosY,
    NegZ,
    PosZ,
}

/// The face a surface point lies on: its largest coordinate.
fn face(p: Vec3) -> Face {
    let a = p.abs();
    if a.x >= a.y && a.x >= a.z {
        if p.x < 0.0 {
            Face::NegX
        } else {
            Face::PosX
        }
    } else if a.y >= a.z {
        if p.y < 0.0 {
            Face::NegY
        } else {
            Face::PosY
        }
    } else if p.z < 0.0 {
        Face::NegZ
    } else {
        Face::PosZ
    }
}

#[cfg(test)]
mod tests {
    use super::super::{test_util::*, Shape};
    use super::*;

    #[test]
    fn slab_hits() {
        let c = Cube;
        assert_eq!(
            c.intersect(Vec3::new(-3.0, 0.2, 0.3), Vec3::X, f32::INFINITY),
            Some(2.0)
        );
        assert_eq!(c.intersect(Vec3::new(0.0, 0.0, 0.0), Vec3::X, f32::INFINITY), Some(1.0));
        assert_eq!(c.intersect(Vec3::new(-3.0, 1.2, 0.3), Vec3::X, f32::INFINITY), None);
        assert_eq!(c.intersect(Vec3::new(3.0, 0.0, 0.0), Vec3::X, f32::INFINITY), None);
        // axis-parallel, inside the slab of the other axes
        assert_eq!(
            c.intersect(Vec3::new(0.5, 0.5, 5.0), -Vec3::Z, f32::INFINITY),
            Some(4.0)
        );
    }

    #[test]
    fn faces_normals_and_blender_uvs() {
        let s = Cube.surface(Vec3::new(-1.0, -1.0 + 1e-4, -1.0 + 2e-4));
        assert_eq!(s.normal, -Vec3::X);
        let check = |p: Vec3, uv: Vec2| {
            let got = Cube.surface(p).uv;
            assert!((got - uv).length() < 1e-4, "{p}: {got} vs {uv}");
        };
        // corners read off Blender 5.0's default cube
        check(Vec3::new(-1.0, 1.0, 0.9999), Vec2::new(0.625, 0.25)); // -X face
        check(Vec3::new(0.9999, 1.0, -1.0 + 1e-4), Vec2::new(0.375, 0.5)); // +Y face
        check(Vec3::new(1.0, -0.9999, 0.9999), Vec2::new(0.625, 0.75)); // +X face
        check(Vec3::new(-0.9999, -1.0, 0.9999), Vec2::new(0.625, 1.0)); // -Y face
        check(Vec3::new(0.9999, -0.9999, -1.0), Vec2::new(0.375, 0.75)); // -Z face
        check(Vec3::new(-0.9999, 0.9999, 1.0), Vec2::new(0.875, 0.5)); // +Z face
        assert_unit_normal_points_outward(&Shape::Cube(Cube), Vec3::new(0.3, -0.2, 1.0));
    }
}
