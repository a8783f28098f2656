//! The Normal Map node, as Cycles 5.0's `svm_node_normal_map` computes it (tangent, object
//! and world spaces, Blender's own object and world conventions, strength), and Cycles'
//! `ensure_valid_specular_reflection`, which its closures apply to a normal from the graph.

use super::ShadingPoint;
use crate::math::Vec3;

/// The node's `space` setting.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalMapSpace {
    Tangent,
    Object,
    World,
    BlenderObject,
    BlenderWorld,
}

impl NormalMapSpace {
    pub fn from_word(word: &str) -> NormalMapSpace {
        match word {
            "OBJECT" => NormalMapSpace::Object,
            "WORLD" => NormalMapSpace::World,
            "BLENDER_OBJECT" => NormalMapSpace::BlenderObject,
            "BLENDER_WORLD" => NormalMapSpace::BlenderWorld,
            _ => NormalMapSpace::Tangent,
        }
    }
}

/// Cycles' `safe_normalize`: zero for a zero vector.
fn safe_normalize(v: Vec3) -> Vec3 {
    let len = v.length();
    if len != 0.0 {
        v / len
    } else {
        v
    }
}

/// The Normal Map's output at `at` for colour `color` and `strength`: on the side the ray
/// came from, as the graph's normals are. Tangent space reads [`ShadingPoint::tangent`]
/// (none: the unperturbed normal, Cycles' fallback); object space reads
/// [`ShadingPoint::object_to_world_normal`].
pub fn normal_map(space: NormalMapSpace, color: Vec3, strength: f32, at: &ShadingPoint) -> Vec3 {
    let mut c = 2.0 * (color - Vec3::splat(0.5));
    let flip = |n: Vec3| if at.backfacing { -n } else { n };
    let n = if space == NormalMapSpace::Tangent {
        let Some(f) = at.tangent else {
            return at.n;
        };
        c.x *= strength;
        c.y *= strength;
        c.z = 1.0 + (c.z - 1.0) * strength.clamp(0.0, 1.0);
        // The frame is in world space already (Cycles' object_normal_transform applied
        // to each axis: the sum is linear).
        return valid_or(flip(safe_normalize(c.x * f.t + c.y * f.b + c.z * f.n)), at.n);
    } else {
        if matches!(space, NormalMapSpace::BlenderObject | NormalMapSpace::BlenderWorld) {
            c.y = -c.y;
            c.z = -c.z;
        }
        let n = if matches!(space, NormalMapSpace::Object | NormalMapSpace::BlenderObject) {
            // Cycles' object_normal_transform normalises.
            safe_normalize(at.object_to_world_normal * c)
        } else {
            safe_normalize(c)
        };
        flip(n)
    };
    // Outside tangent space, strength blends linearly with the unperturbed normal.
    let n = if strength != 1.0 {
        safe_normalize(at.n + (n - at.n) * strength.max(0.0))
    } else {
        n
    };
    valid_or(n, at.n)
}

fn valid_or(n: Vec3, fallback: Vec3) -> Vec3 {
    if n == Vec3::ZERO || !n.is_finite() {
        fallback
    } else {
        n
    }
}

/// Cycles' `ensure_valid_specular_reflection`: `n` turned towards the geometric normal
/// `ng` (both on the side of `i`, the unit direction back along the ray) just enough that
/// the mirror reflection of `i` stays above the surface.
pub fn ensure_valid_specular_reflection(ng: Vec3, i: Vec3, n: Vec3) -> Vec3 {
    let r = 2.0 * n.dot(i) * n - i;
    let iz = i.dot(ng);
    let threshold = (0.9 * iz).min(0.01);
    if ng.dot(r) >= threshold {
        return n;
    }
    let x = (n - n.dot(ng) * ng).try_normalize().unwrap_or(n);
    let ix = i.dot(x);
    let a = ix * ix + iz * iz;
    let b = 2.0 * (a + iz * threshold);
    let c = (threshold + iz) * (threshold + iz);
    let root = (b * b - 4.0 * a * c).max(0.0).sqrt();
    let nz2 = if ix < 0.0 {
        0.25 * (b + root) / a
    } else {
        0.25 * (b - root) / a
    };
    let nx = (1.0 - nz2).max(0.0).sqrt();
    let nz = nz2.max(0.0).sqrt();
    nx * x + nz * ng
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::TangentFrame;

    fn point() -> ShadingPoint {
        ShadingPoint {
            n: Vec3::Z,
            ng: Vec3::Z,
            incoming: Vec3::Z,
            object_to_world_normal: crate::math::Mat3::IDENTITY,
            tangent: Some(TangentFrame {
                t: Vec3::X,
                b: Vec3::Y,
                n: Vec3::Z,
            }),
            ..Default::default()
        }
    }

    #[test]
    fn flat_colour_keeps_the_normal_and_strength_scales_the_tilt() {
        let at = point();
        let n = normal_map(NormalMapSpace::Tangent, Vec3::new(0.5, 0.5, 1.0), 1.0, &at);
        assert!((n - Vec3::Z).length() < 1e-6);
        let c = Vec3::new(1.0, 0.5, 0.5);
        let n = normal_map(NormalMapSpace::Tangent, c, 1.0, &at);
        assert!((n - Vec3::X).length() < 1e-6, "{n}");
        let n = normal_map(NormalMapSpace::Tangent, c, 0.5, &at);
        // x scaled to 0.5, z mixed from 1 to 0.5.
        assert!((n - Vec3::new(1.0, 0.0, 1.0).normalize()).length() < 1e-6, "{n}");
        // No tangents: the unperturbed normal.
        let at = ShadingPoint { tangent: None, ..at };
        assert_eq!(normal_map(NormalMapSpace::Tangent, c, 1.0, &at), Vec3::Z);
    }

    #[test]
    fn blender_spaces_flip_y_and_z() {
        let at = point();
        let n = normal_map(NormalMapSpace::BlenderWorld, Vec3::new(0.5, 0.0, 0.5), 1.0, &at);
        assert!((n - Vec3::Y).length() < 1e-6, "{n}");
        let n = normal_map(NormalMapSpace::World, Vec3::new(0.5, 0.0, 0.5), 1.0, &at);
        assert!((n + Vec3::Y).length() < 1e-6, "{n}");
    }

    #[test]
    fn grazing_normals_are_lifted() {
        let ng = Vec3::Z;
        let i = Vec3::new(1.0, 0.0, 0.2).normalize();
        let n = Vec3::new(1.0, 0.0, 0.3).normalize();
        let fixed = ensure_valid_specular_reflection(ng, i, n);
        let r = 2.0 * fixed.dot(i) * fixed - i;
        assert!(r.z >= 0.01 - 1e-4, "{fixed} reflects to {r}");
        assert_eq!(ensure_valid_specular_reflection(ng, Vec3::Z, Vec3::Z), Vec3::Z);
    }
}
