//! The Environment Texture node as Cycles' `svm_node_tex_environment` evaluates it: the
//! vector normalised and projected onto the picture (equirectangular or mirror ball), the
//! image filtered with REPEAT wrapping ([`ImageTexture::eval`]), Color and Alpha out.
//!
//! The node works in any graph: its unlinked vector is the shading point's position,
//! which for Cycles' world background is the ray's direction.

use super::{NodeArgs, Op};
use crate::material::texture::{Extension, ImageTexture, Interpolation};
use crate::math::{Vec2, Vec3};
use glam::Vec4;
use std::f32::consts::PI;

/// Cycles' colour of a missing image.
const MISSING_RGBA: Vec4 = Vec4::new(1.0, 0.0, 1.0, 1.0);

/// How a direction becomes a point of the picture (Blender's `projection`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnvProjection {
    /// Longitude along u (+x in the middle, −x at the seam), latitude along v
    /// ([`direction_to_equirectangular`]).
    #[default]
    Equirectangular,
    /// A photograph of a mirror ball seen along +y.
    MirrorBall,
}

/// The op of an Environment Texture line whose image is loaded (as its colour space and
/// alpha mode say, by the compiler's image loader).
pub(super) fn compile(node: &NodeArgs, image: u32, out: u16) -> Result<Op, String> {
    Ok(Op::Environment {
        vector: node.value("vector").map(|_| node.input("vector")).transpose()?,
        image,
        out,
        interpolation: node.word("interpolation")?.parse()?,
        projection: match node.word("projection")? {
            "MIRROR_BALL" => EnvProjection::MirrorBall,
            _ => EnvProjection::Equirectangular,
        },
    })
}

/// The node's colour and alpha for vector `co` (`img`: the scene's image, `None` when it
/// is missing). Cycles never divides an environment's colour by its alpha (its node has
/// no unassociate flag), and always wraps its image around (REPEAT: the longitude is
/// periodic, and across the poles the filters blend the top and bottom rows, as Cycles'
/// do).
#[inline]
pub(super) fn eval(
    img: Option<&ImageTexture>,
    co: Vec3,
    interpolation: Interpolation,
    projection: EnvProjection,
) -> Vec4 {
    let Some(img) = img else {
        return MISSING_RGBA;
    };
    let dir = safe_normalize(co);
    let uv = match projection {
        EnvProjection::Equirectangular => direction_to_equirectangular(dir),
        EnvProjection::MirrorBall => direction_to_mirrorball(dir),
    };
    img.eval(uv, interpolation, Extension::Repeat, false)
}

/// Cycles' `safe_normalize`: a zero vector stays zero.
fn safe_normalize(v: Vec3) -> Vec3 {
    let len = v.length();
    if len != 0.0 {
        v * (1.0 / len)
    } else {
        v
    }
}

/// Cycles' `direction_to_equirectangular`: u = 0.5 − atan2(y, x)/2π (−x is u = 0 and 1,
/// +x the middle, +y u = 0.25), v = 1 − θ/π for θ the angle from +z (the top row is +z).
/// The zero vector is (0, 0).
pub fn direction_to_equirectangular(dir: Vec3) -> Vec2 {
    if dir == Vec3::ZERO {
        return Vec2::ZERO;
    }
    // Cycles' range form, (angle − offset)/scale, kept for its rounding.
    let u = (dir.y.atan2(dir.x) - PI) / (-2.0 * PI);
    // Clamped: rounding may put z/|dir| past ±1, where acos is NaN.
    let v = ((dir.z / dir.length()).clamp(-1.0, 1.0).acos() - PI) / -PI;
    Vec2::new(u, v)
}

/// Cycles' `equirectangular_to_direction`, the inverse of [`direction_to_equirectangular`]
/// (a unit vector).
pub fn equirectangular_to_direction(uv: Vec2) -> Vec3 {
    let phi = -2.0 * PI * uv.x + PI;
    let theta = -PI * uv.y + PI;
    let (sin_theta, cos_theta) = theta.sin_cos();
    let (sin_phi, cos_phi) = phi.sin_cos();
    Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, cos_theta)
}

/// Cycles' `direction_to_mirrorball`: the point of a mirror ball, seen from −y far away,
/// that reflects `dir` (unit) towards the viewer, its x and z mapped from [−1, 1] to
/// [0, 1]. Straight back (−y) is the rim, undefined: Cycles gives the ball's middle.
pub fn direction_to_mirrorball(dir: Vec3) -> Vec2 {
    // The ball's normal is halfway between `dir` and the view ray (+y): dir − y over its
    // length, which for a unit `dir` is Cycles' 2·√(−½·(dir.y − 1)).
    let mut d = Vec3::new(dir.x, dir.y - 1.0, dir.z);
    let div = 2.0 * (-0.5 * d.y).max(0.0).sqrt();
    if div > 0.0 {
        d /= div;
    }
    Vec2::new(0.5 * (d.x + 1.0), 0.5 * (d.z + 1.0))
}

/// Cycles' `mirrorball_to_direction`, the inverse of [`direction_to_mirrorball`]; zero
/// outside the ball.
pub fn mirrorball_to_direction(uv: Vec2) -> Vec3 {
    let (x, z) = (2.0 * uv.x - 1.0, 2.0 * uv.y - 1.0);
    if x * x + z * z > 1.0 {
        return Vec3::ZERO;
    }
    let n = Vec3::new(x, -(1.0 - x * x - z * z).max(0.0).sqrt(), z);
    // The view ray, towards +y, mirrored about the ball's normal.
    let i = Vec3::new(0.0, -1.0, 0.0);
    2.0 * n.dot(i) * n - i
}

#[cfg(test)]
mod tests {
    use super::*;

    fn near(a: Vec2, b: Vec2) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    #[test]
    fn equirectangular_puts_minus_x_at_the_seam_and_plus_z_on_top() {
        // Cycles' formula: u = 0.5 − atan2(y, x)/2π, v = 1 − acos(z)/π.
        assert!(near(direction_to_equirectangular(Vec3::X), Vec2::new(0.5, 0.5)));
        assert!(near(direction_to_equirectangular(Vec3::Y), Vec2::new(0.25, 0.5)));
        assert!(near(direction_to_equirectangular(-Vec3::Y), Vec2::new(0.75, 0.5)));
        // atan2(0, −1) is π: the seam is u = 0 (u = 1 for y just below 0).
        assert!(near(
            direction_to_equirectangular(Vec3::new(-1.0, 0.0, 0.0)),
            Vec2::new(0.0, 0.5)
        ));
        let below = direction_to_equirectangular(Vec3::new(-1.0, -1e-4, 0.0));
        assert!((below.x - 1.0).abs() < 1e-4, "{below}");
        assert!(near(direction_to_equirectangular(Vec3::Z), Vec2::new(0.5, 1.0)));
        assert!(near(
            direction_to_equirectangular(Vec3::new(0.0, 0.0, -1.0)),
            Vec2::new(0.5, 0.0)
        ));
        // atan2 reads the sign of a zero, as Cycles' atan2f does: −0 is past the seam.
        assert!(near(direction_to_equirectangular(-Vec3::Z), Vec2::new(1.0, 0.0)));
        // 45° up from +x: v = 1 − (π/4)/π; a longer vector gives the same.
        let up = direction_to_equirectangular(Vec3::new(3.0, 0.0, 3.0));
        assert!(near(up, Vec2::new(0.5, 0.75)), "{up}");
        assert_eq!(direction_to_equirectangular(Vec3::ZERO), Vec2::ZERO);
    }

    #[test]
    fn equirectangular_round_trips() {
        for k in 0..64 {
            let uv = Vec2::new((k % 8) as f32 / 8.0 + 0.03, (k / 8) as f32 / 8.0 + 0.05);
            let dir = equirectangular_to_direction(uv);
            assert!((dir.length() - 1.0).abs() < 1e-5);
            let back = direction_to_equirectangular(dir);
            assert!((back - uv).abs().max_element() < 2e-5, "{uv} -> {dir} -> {back}");
        }
    }

    #[test]
    fn mirror_ball_maps_the_view_to_the_middle_and_the_sides_to_the_rim() {
        // Seen from −y, the ball's middle reflects the viewer's own direction (−y)...
        assert!(near(direction_to_mirrorball(-Vec3::Y), Vec2::new(0.5, 0.5)));
        // ... x and z at 45° on the ball (its normal halfway to the view) reflect ±x, ±z.
        let s = std::f32::consts::FRAC_1_SQRT_2;
        assert!(near(direction_to_mirrorball(Vec3::X), Vec2::new(0.5 + 0.5 * s, 0.5)));
        assert!(near(direction_to_mirrorball(-Vec3::Z), Vec2::new(0.5, 0.5 - 0.5 * s)));
        // Straight away from the viewer (+y) is the rim, where Cycles' division is skipped.
        assert!(near(direction_to_mirrorball(Vec3::Y), Vec2::new(0.5, 0.5)));
    }

    #[test]
    fn mirror_ball_round_trips_inside_the_ball() {
        for k in 0..64 {
            let uv = Vec2::new((k % 8) as f32 / 8.0 + 0.06, (k / 8) as f32 / 8.0 + 0.06);
            let dir = mirrorball_to_direction(uv);
            if dir == Vec3::ZERO || dir.y > 0.999 {
                continue; // outside the ball, or the rim where every point is +y
            }
            let back = direction_to_mirrorball(dir);
            assert!((back - uv).abs().max_element() < 1e-4, "{uv} -> {dir} -> {back}");
        }
        assert_eq!(mirrorball_to_direction(Vec2::new(0.0, 0.0)), Vec3::ZERO);
    }
}
