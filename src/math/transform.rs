//! Affine object-to-world transforms with their inverse and normal matrix precomputed.

use super::Aabb;
use glam::{EulerRot, Mat3, Mat4, Quat, Vec3};

/// An object-to-world affine transform with its inverse and normal matrix precomputed, so
/// shapes can live in a canonical object space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub to_world: Mat4,
    pub to_object: Mat4,
    /// Inverse transpose of the linear part: maps object-space normals to world space,
    /// correct under non-uniform and negative scale.
    pub normal: Mat3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform::IDENTITY
    }
}

/// Error for a transform that cannot be inverted (a zero scale).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("transform is singular (determinant {0:e}); a scale component is zero")]
pub struct SingularTransform(pub f32);

impl Transform {
    pub const IDENTITY: Transform = Transform {
        to_world: Mat4::IDENTITY,
        to_object: Mat4::IDENTITY,
        normal: Mat3::IDENTITY,
    };

    /// Builds `T·R·S` from a location, Blender's XYZ Euler rotation in radians (applied X
    /// first, so `R = Rz·Ry·Rx`) and a per-axis scale.
    pub fn from_trs(location: Vec3, euler_xyz: Vec3, scale: Vec3) -> Result<Self, SingularTransform> {
        let r = Quat::from_euler(EulerRot::ZYX, euler_xyz.z, euler_xyz.y, euler_xyz.x);
        Transform::from_matrix(Mat4::from_scale_rotation_translation(scale, r, location))
    }

    pub fn from_matrix(m: Mat4) -> Result<Self, SingularTransform> {
        let det = m.determinant();
        // Relative to the matrix's own scale, so tiny but valid objects are still accepted.
        let size = m.x_axis.truncate().length() * m.y_axis.truncate().length() * m.z_axis.truncate().length();
        if !det.is_finite() || det.abs() <= 1e-12 * size.max(f32::MIN_POSITIVE) || size == 0.0 {
            return Err(SingularTransform(det));
        }
        let inv = m.inverse();
        Ok(Transform {
            to_world: m,
            to_object: inv,
            normal: Mat3::from_mat4(inv).transpose(),
        })
    }

    #[inline]
    pub fn point_to_object(&self, p: Vec3) -> Vec3 {
        self.to_object.transform_point3(p)
    }

    #[inline]
    pub fn vector_to_object(&self, v: Vec3) -> Vec3 {
        self.to_object.transform_vector3(v)
    }

    #[inline]
    pub fn point_to_world(&self, p: Vec3) -> Vec3 {
        self.to_world.transform_point3(p)
    }

    #[inline]
    pub fn vector_to_world(&self, v: Vec3) -> Vec3 {
        self.to_world.transform_vector3(v)
    }

    /// Object-space normal to a unit world-space normal.
    #[inline]
    pub fn normal_to_world(&self, n: Vec3) -> Vec3 {
        (self.normal * n).normalize()
    }

    /// True when the transform mirrors space (odd number of negative scales).
    pub fn flips_handedness(&self) -> bool {
        self.to_world.determinant() < 0.0
    }

    /// World bounds of an object-space box: the box of its eight transformed corners.
    pub fn bounds_to_world(&self, b: Aabb) -> Aabb {
        b.corners()
            .iter()
            .fold(Aabb::EMPTY, |acc, &c| acc.grow(self.point_to_world(c)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn blender_euler_applies_x_then_y_then_z() {
        // 90 deg about X then 90 deg about Z: +Y -> +Z (by X) -> +Z (Z leaves it)
        let t = Transform::from_trs(
            Vec3::ZERO,
            Vec3::new(std::f32::consts::FRAC_PI_2, 0.0, std::f32::consts::FRAC_PI_2),
            Vec3::ONE,
        )
        .unwrap();
        assert!(close(t.vector_to_world(Vec3::Y), Vec3::Z));
        // +X -> +X (by X) -> +Y (by Z)
        assert!(close(t.vector_to_world(Vec3::X), Vec3::Y));
    }

    #[test]
    fn trs_order_and_inverse() {
        let t = Transform::from_trs(
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(0.0, 0.0, std::f32::consts::FRAC_PI_2),
            Vec3::new(2.0, 1.0, 1.0),
        )
        .unwrap();
        // scale first (x2 on X), then rotate X->Y, then translate
        assert!(close(t.point_to_world(Vec3::X), Vec3::new(1.0, 4.0, 3.0)));
        assert!(close(t.point_to_object(Vec3::new(1.0, 4.0, 3.0)), Vec3::X));
    }

    #[test]
    fn normals_stay_perpendicular_under_nonuniform_and_negative_scale() {
        let t = Transform::from_trs(Vec3::ZERO, Vec3::new(0.3, -0.7, 1.1), Vec3::new(3.0, -0.5, 0.2)).unwrap();
        let tangent = Vec3::new(1.0, 1.0, 0.0);
        let n = Vec3::new(1.0, -1.0, 0.0);
        let wt = t.vector_to_world(tangent);
        let wn = t.normal_to_world(n);
        assert!(wt.dot(wn).abs() < 1e-5);
        assert!(t.flips_handedness());
    }

    #[test]
    fn zero_scale_is_rejected() {
        assert!(Transform::from_trs(Vec3::ZERO, Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0)).is_err());
        // tiny but valid
        assert!(Transform::from_trs(Vec3::ZERO, Vec3::ZERO, Vec3::splat(1e-3)).is_ok());
    }
}
