//! Object motion over the shutter: world matrices at evenly spaced times from shutter open to
//! close (two, or Cycles' 2^steps + 1 motion steps), interpolated the way Cycles
//! interpolates them.
//!
//! Cycles (`transform_motion_decompose`, `transform_motion_array_interpolate`) splits each
//! matrix into a translation, a rotation quaternion and an upper-triangular scale/shear
//! matrix (Gram–Schmidt on the columns), makes consecutive quaternions lie in the same
//! hemisphere, then lerps translation and scale/shear and slerps the rotation (normalised
//! lerp when the quaternions are within `cos θ > 0.9995`). A mirrored matrix keeps a proper
//! rotation and carries the reflection in the scale (here the whole scale/shear block is
//! negated, which also reproduces a mirrored *sheared* matrix; Cycles negates the diagonal
//! only, which differs from this only when shear and a negative scale meet).

use super::{Aabb, Transform};
use glam::{Mat3, Mat4, Quat, Vec3, Vec4};

/// One motion step split for interpolation: `M = T · R(rotation) · scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Decomposed {
    translation: Vec3,
    rotation: Quat,
    /// Upper triangular: scales on the diagonal, shears above it.
    scale: Mat3,
}

impl Decomposed {
    fn new(m: &Mat4) -> (Self, bool) {
        let m = *m;
        let div = |v: Vec3, s: f32| if s != 0.0 { v / s } else { Vec3::ZERO };
        let (mut x, mut y, mut z) = (m.x_axis.truncate(), m.y_axis.truncate(), m.z_axis.truncate());
        let sx = x.length();
        x = div(x, sx);
        let shz = x.dot(y);
        y -= shz * x;
        let sy = y.length();
        y = div(y, sy);
        let shy = x.dot(z);
        z -= shy * x;
        let shx = y.dot(z);
        z -= shx * y;
        let sz = z.length();
        z = div(z, sz);
        let mut r = Mat3::from_cols(x, y, z);
        let mut scale = Mat3::from_cols(
            Vec3::new(sx, 0.0, 0.0),
            Vec3::new(shz, sy, 0.0),
            Vec3::new(shy, shx, sz),
        );
        if r.determinant() < 0.0 {
            r = -r;
            scale = -scale;
        }
        // A zero scale leaves no rotation to extract; the caller takes the other step's.
        let degenerate = sx * sy * sz == 0.0 || !(sx * sy * sz).is_finite();
        let rotation = if degenerate {
            Quat::IDENTITY
        } else {
            Quat::from_mat3(&r).normalize()
        };
        (
            Decomposed {
                translation: m.w_axis.truncate(),
                rotation,
                scale,
            },
            degenerate,
        )
    }
}

/// Cycles' `quat_interpolate` (CPU) with its angle and perpendicular precomputed (the
/// optimisation its comment suggests): slerp, or normalised lerp for nearly equal rotations.
#[derive(Clone, Copy, Debug, PartialEq)]
enum QuatPath {
    Nlerp(Vec4, Vec4),
    /// `q0`, the unit quaternion perpendicular to it towards `q1`, and their angle.
    Slerp(Vec4, Vec4, f32),
}

impl QuatPath {
    /// The quaternions must already be in the same hemisphere.
    fn new(q0: Quat, q1: Quat) -> QuatPath {
        let cos = q0.dot(q1);
        if cos > 0.9995 {
            return QuatPath::Nlerp(q0.into(), q1.into());
        }
        let theta = cos.clamp(-1.0, 1.0).acos();
        let perp = (Vec4::from(q1) - Vec4::from(q0) * cos).normalize();
        QuatPath::Slerp(q0.into(), perp, theta)
    }

    #[inline]
    fn at(&self, t: f32) -> Quat {
        match *self {
            QuatPath::Nlerp(a, b) => Quat::from_vec4(a.lerp(b, t).normalize()),
            QuatPath::Slerp(a, perp, theta) => {
                let (sin, cos) = (theta * t).sin_cos();
                Quat::from_vec4(a * cos + perp * sin)
            }
        }
    }
}

/// The motion of one object over the shutter: its object-to-world matrix at any time
/// `t ∈ [0, 1]` (0 = shutter open, 1 = close).
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// The decomposed matrices at `k / (n − 1)`, `n ≥ 2`.
    steps: Vec<Decomposed>,
    /// The rotation path of each segment between consecutive steps.
    rotations: Vec<QuatPath>,
}

impl Motion {
    /// The motion from `m0` (shutter open) to `m1` (close), or `None` when the matrices are
    /// equal: such an object does not move, and the caller places it statically at `m0`.
    pub fn new(m0: Mat4, m1: Mat4) -> Option<Motion> {
        Motion::from_steps(&[m0, m1])
    }

    /// The motion through `steps` (at least two matrices at evenly spaced times from
    /// shutter open to close), or `None` when they are all equal or fewer than two.
    pub fn from_steps(steps: &[Mat4]) -> Option<Motion> {
        if steps.len() < 2 || steps.iter().all(|m| *m == steps[0]) {
            return None;
        }
        let mut d: Vec<(Decomposed, bool)> = steps.iter().map(Decomposed::new).collect();
        // Cycles copies the rotation of a degenerate (zero scale) step from a neighbour.
        for i in 0..d.len() {
            if d[i].1 {
                let near = (1..d.len()).find_map(|k| {
                    [i.checked_sub(k), Some(i + k)]
                        .into_iter()
                        .flatten()
                        .find(|&j| j < d.len() && !d[j].1)
                });
                if let Some(j) = near {
                    d[i].0.rotation = d[j].0.rotation;
                }
            }
        }
        let mut steps: Vec<Decomposed> = d.into_iter().map(|(s, _)| s).collect();
        // q and −q are the same rotation: interpolate the short way round.
        for i in 1..steps.len() {
            if steps[i - 1].rotation.dot(steps[i].rotation) < 0.0 {
                steps[i].rotation = -steps[i].rotation;
            }
        }
        let rotations = steps
            .windows(2)
            .map(|w| QuatPath::new(w[0].rotation, w[1].rotation))
            .collect();
        Some(Motion { steps, rotations })
    }

    /// The segment of `t` and the time within it (Cycles' `transform_motion_array_interpolate`).
    #[inline]
    fn segment(&self, t: f32) -> (usize, f32) {
        let last = self.steps.len() - 2;
        if last == 0 {
            return (0, t);
        }
        let x = t * (last + 1) as f32;
        let i = (x.max(0.0) as usize).min(last);
        (i, x - i as f32)
    }

    #[inline]
    fn decomposed_at(&self, t: f32) -> (Vec3, Quat, Mat3) {
        let (i, t) = self.segment(t);
        let (a, b) = (&self.steps[i], &self.steps[i + 1]);
        let s = |x: Vec3, y: Vec3| x + (y - x) * t;
        (
            s(a.translation, b.translation),
            self.rotations[i].at(t),
            Mat3::from_cols(
                s(a.scale.x_axis, b.scale.x_axis),
                s(a.scale.y_axis, b.scale.y_axis),
                s(a.scale.z_axis, b.scale.z_axis),
            ),
        )
    }

    /// The object-to-world matrix at time `t`.
    pub fn matrix_at(&self, t: f32) -> Mat4 {
        let (tr, r, s) = self.decomposed_at(t);
        let l = Mat3::from_quat(r) * s;
        Mat4::from_cols(
            l.x_axis.extend(0.0),
            l.y_axis.extend(0.0),
            l.z_axis.extend(0.0),
            tr.extend(1.0),
        )
    }

    /// The world-to-object matrix at time `t`: `S⁻¹ · Rᵀ · (x − T)`, without a general 4×4
    /// inverse (what a moving object's ray test needs). Non-finite at a time where the
    /// object has zero scale, where it then has no area to hit either.
    #[inline]
    pub fn to_object_at(&self, t: f32) -> Mat4 {
        let (tr, r, s) = self.decomposed_at(t);
        let l = s.inverse() * Mat3::from_quat(r.conjugate());
        Mat4::from_cols(
            l.x_axis.extend(0.0),
            l.y_axis.extend(0.0),
            l.z_axis.extend(0.0),
            (-(l * tr)).extend(1.0),
        )
    }

    /// The full transform (with inverse and normal matrix) at time `t`, for surface records.
    /// A zero scale at `t` gives the identity: no ray hits the object then.
    pub fn transform_at(&self, t: f32) -> Transform {
        Transform::from_matrix(self.matrix_at(t)).unwrap_or_default()
    }

    /// World bounds of everything the object-space box `b` covers over the whole shutter.
    ///
    /// Why this is conservative: a point `p` of the box moves along
    /// `f(t) = T(t) + R(t)·S(t)·p`, with `T` and `S` linear in `t` and `R` turning at an
    /// angular speed of at most `ω = 4·tan(θ/2)`, `θ` the angle between the two
    /// quaternions (slerp turns at `2θ`; the normalised lerp fastest at its midpoint, at
    /// `sin θ / cos²(θ/2) · 2 = 4·tan(θ/2) ≥ 2θ`). So
    /// `|f'(t)| ≤ |ΔT| + ω·max|S(t)·p| + max|ΔS·p| = v`, where both maxima, of convex
    /// functions of `p` (and of `t`), are reached at the box corners and the shutter ends.
    /// Every `t` is within `h/2` of one of the sample times `k·h` (`h = 1/N`), and at a
    /// sample time the box maps to the parallelepiped spanned by its transformed corners,
    /// so the union of those corners' boxes grown by `v·h/2` (plus a relative margin for
    /// rounding) contains the swept object.
    pub fn swept_bounds(&self, b: Aabb) -> Aabb {
        let mut out = Aabb::EMPTY;
        let segments = self.rotations.len();
        for i in 0..segments {
            let part = self.segment_bounds(i, b);
            out = Aabb::new(out.min.min(part.min), out.max.max(part.max));
        }
        out
    }

    /// [`Motion::swept_bounds`] over segment `i` alone (from step `i` to step `i + 1`).
    fn segment_bounds(&self, i: usize, b: Aabb) -> Aabb {
        const N: usize = 64;
        let (s0, s1) = (&self.steps[i], &self.steps[i + 1]);
        let corners = b.corners();
        let ds = Mat3::from_cols(
            s1.scale.x_axis - s0.scale.x_axis,
            s1.scale.y_axis - s0.scale.y_axis,
            s1.scale.z_axis - s0.scale.z_axis,
        );
        let max_over = |f: &dyn Fn(Vec3) -> f32| corners.iter().map(|&c| f(c)).fold(0.0f32, f32::max);
        let reach = max_over(&|c| (s0.scale * c).length().max((s1.scale * c).length()));
        let stretch = max_over(&|c| (ds * c).length());
        let half_theta = s0.rotation.dot(s1.rotation).clamp(-1.0, 1.0).acos() * 0.5;
        let omega = 4.0 * half_theta.tan();
        let v = (s1.translation - s0.translation).length() + omega * reach + stretch;
        let segments = self.rotations.len() as f32;
        let mut out = Aabb::EMPTY;
        for k in 0..=N {
            let t = (i as f32 + k as f32 / N as f32) / segments;
            let m = self.matrix_at(t.min(1.0));
            for &c in &corners {
                out = out.grow(m.transform_point3(c));
            }
        }
        let pad =
            v * (0.5 / N as f32) + 1e-5 * (out.extent().max_element() + out.min.abs().max(out.max.abs()).max_element());
        Aabb::new(out.min - Vec3::splat(pad), out.max + Vec3::splat(pad))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::EulerRot;
    use std::f32::consts::{FRAC_PI_2, FRAC_PI_4};

    fn close(a: Mat4, b: Mat4, tol: f32) -> bool {
        a.to_cols_array()
            .iter()
            .zip(b.to_cols_array())
            .all(|(x, y)| (x - y).abs() <= tol)
    }

    fn trs(loc: Vec3, euler: Vec3, scale: Vec3) -> Mat4 {
        Mat4::from_scale_rotation_translation(scale, Quat::from_euler(EulerRot::ZYX, euler.z, euler.y, euler.x), loc)
    }

    #[test]
    fn ends_reproduce_the_matrices() {
        let cases = [
            (
                trs(
                    Vec3::new(1.0, 2.0, 3.0),
                    Vec3::new(0.3, -0.2, 1.0),
                    Vec3::new(1.0, 2.0, 0.5),
                ),
                trs(
                    Vec3::new(-1.0, 0.5, 2.0),
                    Vec3::new(1.3, 0.4, -2.0),
                    Vec3::new(2.0, 1.0, 1.5),
                ),
            ),
            // mirrored, and sheared (a parent's non-uniform scale over a rotated child)
            (
                trs(Vec3::ZERO, Vec3::new(0.0, 0.0, 0.5), Vec3::new(-1.0, 1.0, 1.0)),
                Mat4::from_scale(Vec3::new(2.0, 1.0, 1.0))
                    * trs(Vec3::X, Vec3::new(0.0, 0.0, 0.7), Vec3::new(-1.0, 1.0, 1.0)),
            ),
            // a quaternion sign flip between the steps (rotations of 170° and −170°)
            (
                trs(Vec3::ZERO, Vec3::new(0.0, 0.0, 2.967), Vec3::ONE),
                trs(Vec3::ZERO, Vec3::new(0.0, 0.0, -2.967), Vec3::ONE),
            ),
        ];
        for (m0, m1) in cases {
            let m = Motion::new(m0, m1).unwrap();
            assert!(close(m.matrix_at(0.0), m0, 1e-5), "{:?}\n{m0:?}", m.matrix_at(0.0));
            assert!(close(m.matrix_at(1.0), m1, 1e-5), "{:?}\n{m1:?}", m.matrix_at(1.0));
            for t in [0.0, 0.3, 1.0] {
                let inv = m.to_object_at(t) * m.matrix_at(t);
                assert!(close(inv, Mat4::IDENTITY, 1e-5), "{inv:?}");
            }
        }
    }

    #[test]
    fn translation_midpoint_and_rotation_halfway() {
        let m = Motion::new(
            Mat4::from_translation(Vec3::ZERO),
            Mat4::from_translation(Vec3::new(2.0, -4.0, 6.0)),
        )
        .unwrap();
        assert!(close(
            m.matrix_at(0.5),
            Mat4::from_translation(Vec3::new(1.0, -2.0, 3.0)),
            1e-6
        ));
        let m = Motion::new(Mat4::IDENTITY, Mat4::from_rotation_z(FRAC_PI_2)).unwrap();
        assert!(close(m.matrix_at(0.5), Mat4::from_rotation_z(FRAC_PI_4), 1e-6));
        // the short way round: 170° to −170° passes through 180°, not 0°
        let m = Motion::new(Mat4::from_rotation_z(2.967), Mat4::from_rotation_z(-2.967)).unwrap();
        let x = m.matrix_at(0.5).transform_vector3(Vec3::X);
        assert!((x - -Vec3::X).length() < 1e-5, "{x}");
        // location and rotation together: the origin follows the translation line
        let m = Motion::new(
            Mat4::from_translation(Vec3::ZERO),
            Mat4::from_translation(Vec3::new(4.0, 0.0, 0.0)) * Mat4::from_rotation_z(FRAC_PI_2),
        )
        .unwrap();
        let mid = m.matrix_at(0.5);
        assert!((mid.transform_point3(Vec3::ZERO) - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-6);
        assert!((mid.transform_vector3(Vec3::X) - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-6);
    }

    /// Three steps (Cycles' default): each matrix at its time, each segment interpolated
    /// on its own (an object that starts moving at the shutter's middle is still before).
    #[test]
    fn three_steps_are_three_keys() {
        let m0 = Mat4::from_translation(Vec3::ZERO);
        let m2 = trs(Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0), Vec3::splat(1.5));
        let m = Motion::from_steps(&[m0, m0, m2]).unwrap();
        assert!(close(m.matrix_at(0.0), m0, 1e-6));
        assert!(close(m.matrix_at(0.25), m0, 1e-6));
        assert!(close(m.matrix_at(0.5), m0, 1e-6));
        assert!(close(m.matrix_at(1.0), m2, 1e-5));
        let half = Motion::new(m0, m2).unwrap();
        assert!(close(m.matrix_at(0.75), half.matrix_at(0.5), 1e-5));
        let b = Aabb::new(Vec3::splat(-1.0), Vec3::ONE);
        let sb = m.swept_bounds(b);
        for k in 0..=100 {
            let w = m.matrix_at(k as f32 / 100.0);
            for c in b.corners() {
                let p = w.transform_point3(c);
                assert!(p.cmpge(sb.min).all() && p.cmple(sb.max).all());
            }
        }
        assert!(Motion::from_steps(&[m2, m2, m2]).is_none());
    }

    #[test]
    fn equal_matrices_do_not_move() {
        let m = trs(Vec3::ONE, Vec3::new(0.1, 0.2, 0.3), Vec3::splat(2.0));
        assert!(Motion::new(m, m).is_none());
    }

    #[test]
    fn scale_interpolates_linearly() {
        let m = Motion::new(
            Mat4::from_scale(Vec3::splat(1.0)),
            Mat4::from_scale(Vec3::new(3.0, 1.0, 2.0)),
        )
        .unwrap();
        assert!(close(
            m.matrix_at(0.5),
            Mat4::from_scale(Vec3::new(2.0, 1.0, 1.5)),
            1e-6
        ));
    }

    #[test]
    fn zero_scale_step_stays_finite() {
        let m1 = trs(Vec3::X, Vec3::new(0.0, 0.0, 1.0), Vec3::ONE);
        let m = Motion::new(Mat4::from_scale(Vec3::ZERO), m1).unwrap();
        assert!(close(m.matrix_at(1.0), m1, 1e-5));
        assert!(m.matrix_at(0.5).is_finite());
        let b = m.swept_bounds(Aabb::new(Vec3::splat(-1.0), Vec3::ONE));
        assert!(b.min.is_finite() && b.max.is_finite());
    }

    /// Random motions and random object-space points: the point at a random time is inside
    /// the swept bounds.
    #[test]
    fn swept_bounds_contain_every_pose() {
        let mut seed = 99u32;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32
        };
        let b = Aabb::new(Vec3::new(-1.0, -0.5, -2.0), Vec3::new(1.0, 0.5, 0.0));
        for _ in 0..300 {
            let mut r3 = |s: f32| (Vec3::new(rnd(), rnd(), rnd()) - Vec3::splat(0.5)) * s;
            let m0 = trs(r3(4.0), r3(7.0), r3(2.0) + Vec3::splat(1.2));
            let m1 = trs(r3(4.0), r3(7.0), r3(2.0) + Vec3::splat(1.2));
            let m = Motion::new(m0, m1).unwrap();
            let sb = m.swept_bounds(b);
            for _ in 0..200 {
                let p = b.min + (b.max - b.min) * Vec3::new(rnd(), rnd(), rnd());
                let w = m.matrix_at(rnd()).transform_point3(p);
                assert!(w.cmpge(sb.min).all() && w.cmple(sb.max).all(), "{w} outside {sb:?}");
            }
        }
    }
}
