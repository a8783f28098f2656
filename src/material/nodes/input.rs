//! The input and vector nodes that read the object, the camera or a transform, as Cycles
//! 5.0 computes them: Texture Coordinate's Normal, Camera and Window outputs
//! (`svm_node_tex_coord`), Geometry's Tangent (`primitive_tangent`), Object Info
//! (`svm_node_object_info`), Camera Data (`svm_node_camera`), Vector Rotate
//! (`svm_node_vector_rotate`), Vector Transform (`svm_node_vector_transform`), the vector
//! Map Range (`svm_node_vector_map_range`) and the HSL conversions (`rgb_to_hsl`,
//! `hsl_to_rgb`).

use super::procedural::hash::hash_uint2;
use super::{RangeKind, ShadingPoint};
use crate::math::{EulerRotation, Mat3, Mat4, Vec2, Vec3};

/// What the Object Info node reads of the hit's object (besides its location, which is
/// its transform's translation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectInfo {
    /// Blender's object colour, RGBA.
    pub color: [f32; 4],
    /// The object's and its material's pass indices.
    pub pass_index: f32,
    pub material_index: f32,
    /// Cycles' per-object random number in [0, 1].
    pub random: f32,
}

impl Default for ObjectInfo {
    fn default() -> Self {
        ObjectInfo {
            color: [1.0; 4],
            pass_index: 0.0,
            material_index: 0.0,
            random: 0.0,
        }
    }
}

/// Cycles' random number of an object called `name` (not an instance):
/// `hash_uint2(hash_string(name), 0)` scaled by 1/(2³²−1).
pub fn object_random(name: &str) -> f32 {
    // The name's UTF-8 bytes, unsigned (measured: a name with `ö` gives Cycles' value
    // only so).
    let h = name
        .bytes()
        .fold(0u32, |i, c| i.wrapping_mul(37).wrapping_add(c as u32));
    (hash_uint2(h, 0) as f32) * (1.0 / u32::MAX as f32)
}

/// The render camera as shading reads it: Cycles' camera space (x right, y up, z along
/// the view) and what maps it to the image (Window coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSpace {
    pub to_camera: Mat4,
    pub to_world: Mat4,
    /// Image-plane units (tan of the angle) per pixel, the lens shift in those units, and
    /// the image size in pixels.
    pub scale: f32,
    pub shift: Vec2,
    pub size: Vec2,
    /// An orthographic camera: `scale` and `shift` are in world units, and the image does
    /// not divide by depth.
    pub ortho: bool,
}

impl Default for CameraSpace {
    fn default() -> Self {
        CameraSpace {
            to_camera: Mat4::IDENTITY,
            to_world: Mat4::IDENTITY,
            scale: 1.0,
            shift: Vec2::ZERO,
            size: Vec2::ONE,
            ortho: false,
        }
    }
}

impl CameraSpace {
    /// Cycles' `camera_world_to_ndc` (z = 0): the frame from (0, 0) at its bottom left to
    /// (1, 1) at its top right.
    pub fn window(&self, p: Vec3) -> Vec3 {
        let c = self.to_camera.transform_point3(p);
        let depth = if self.ortho { 1.0 } else { c.z };
        if depth == 0.0 {
            return Vec3::ZERO;
        }
        let film = (Vec2::new(c.x, c.y) / depth - self.shift) / self.scale + 0.5 * self.size;
        (film / self.size).extend(0.0)
    }
}

/// Texture Coordinate's Normal, Camera and Window at `at` (its point `p`).
pub fn tex_coord_extra(at: &ShadingPoint) -> [Vec3; 3] {
    // object_inverse_normal_transform: the transposed object-to-world, normalised.
    let normal = safe_normalize(Mat3::from_mat4(at.transform.to_world).transpose() * at.n);
    // The world's point is its direction: Cycles places it at the camera for these two,
    // but for an orthographic camera's Window.
    let p = if at.background {
        at.p + at.camera.to_world.w_axis.truncate()
    } else {
        at.p
    };
    let camera = at.camera.to_camera.transform_point3(p);
    let window = if at.background && at.camera.ortho {
        at.camera.window(at.p)
    } else {
        at.camera.window(p)
    };
    [normal, camera, window]
}

/// Geometry's Tangent: Cycles' radial tangent around the object's Z axis, from the
/// Generated coordinates taken to world space as a normal, made orthogonal to the normal.
pub fn geometry_tangent(at: &ShadingPoint) -> Vec3 {
    tangent(TangentKind::RadialZ, at)
}

/// The Tangent node's directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TangentKind {
    RadialX,
    RadialY,
    RadialZ,
    /// The render UV map's MikkTSpace tangent (zero where the mesh has none).
    UvMap,
}

/// Cycles' `svm_node_tangent`: the direction in object space (around an axis through the
/// bounds' centre, from the Generated coordinates), taken to world space as a normal is,
/// then made orthogonal to the shading normal.
pub fn tangent(kind: TangentKind, at: &ShadingPoint) -> Vec3 {
    let g = at.generated - Vec3::splat(0.5);
    let t = match kind {
        TangentKind::RadialX => at.transform.normal * Vec3::new(0.0, -g.z, g.y),
        TangentKind::RadialY => at.transform.normal * Vec3::new(-g.z, 0.0, g.x),
        TangentKind::RadialZ => at.transform.normal * Vec3::new(-g.y, g.x, 0.0),
        // The frame is in world space already.
        TangentKind::UvMap => match at.tangent {
            Some(f) => f.t,
            None => return Vec3::ZERO,
        },
    };
    at.n.cross(t.normalize_or_zero().cross(at.n).normalize_or_zero())
}

/// Object Info's six outputs.
pub fn object_info(at: &ShadingPoint) -> [Vec3; 6] {
    let i = &at.info;
    let [r, g, b, a] = i.color;
    [
        at.transform.to_world.w_axis.truncate(),
        Vec3::new(r, g, b),
        Vec3::splat(a),
        Vec3::splat(i.pass_index),
        Vec3::splat(i.material_index),
        Vec3::splat(i.random),
    ]
}

/// Camera Data: View Vector, View Z Depth, View Distance.
pub fn camera_data(at: &ShadingPoint) -> [Vec3; 3] {
    let v = at.camera.to_camera.transform_point3(at.p);
    [v.normalize_or_zero(), Vec3::splat(v.z), Vec3::splat(v.length())]
}

fn safe_normalize(v: Vec3) -> Vec3 {
    let len = v.length();
    if len != 0.0 {
        v / len
    } else {
        v
    }
}

/// Vector Rotate's types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RotateKind {
    AxisAngle,
    X,
    Y,
    Z,
    Euler,
}

impl RotateKind {
    pub fn from_word(word: &str) -> RotateKind {
        match word {
            "X_AXIS" => RotateKind::X,
            "Y_AXIS" => RotateKind::Y,
            "Z_AXIS" => RotateKind::Z,
            "EULER_XYZ" => RotateKind::Euler,
            _ => RotateKind::AxisAngle,
        }
    }
}

/// Vector Rotate of `v` about `center`: by `angle` about `axis` (or a coordinate axis), or by
/// the XYZ Euler `rotation`; `invert` turns the other way.
pub fn vector_rotate(
    kind: RotateKind,
    invert: bool,
    v: Vec3,
    center: Vec3,
    axis: Vec3,
    angle: f32,
    rotation: Vec3,
) -> Vec3 {
    let axis = match kind {
        RotateKind::Euler => {
            let r = Mat3::from_euler(EulerRotation::ZYX, rotation.z, rotation.y, rotation.x);
            let r = if invert { r.transpose() } else { r };
            return r * (v - center) + center;
        }
        RotateKind::X => Vec3::X,
        RotateKind::Y => Vec3::Y,
        RotateKind::Z => Vec3::Z,
        RotateKind::AxisAngle => axis,
    };
    let len = axis.length();
    if len == 0.0 {
        return v;
    }
    let angle = if invert { -angle } else { angle };
    rotate_around_axis(v - center, axis / len, angle) + center
}

/// Cycles' `rotate_around_axis` (Rodrigues' rotation matrix, written out as Cycles does).
fn rotate_around_axis(p: Vec3, a: Vec3, angle: f32) -> Vec3 {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    Vec3::new(
        (c + t * a.x * a.x) * p.x + (t * a.x * a.y - a.z * s) * p.y + (t * a.x * a.z + a.y * s) * p.z,
        (t * a.x * a.y + a.z * s) * p.x + (c + t * a.y * a.y) * p.y + (t * a.y * a.z - a.x * s) * p.z,
        (t * a.x * a.z - a.y * s) * p.x + (t * a.y * a.z + a.x * s) * p.y + (c + t * a.z * a.z) * p.z,
    )
}

/// Vector Transform's types and spaces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransformKind {
    Point,
    Vector,
    Normal,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    World,
    Object,
    Camera,
}

impl Space {
    pub fn from_word(word: &str) -> Space {
        match word {
            "OBJECT" => Space::Object,
            "CAMERA" => Space::Camera,
            _ => Space::World,
        }
    }
}

/// `m` applied to `v` as a point, a direction or a normal (the transpose of `inverse`,
/// the inverse of `m`, normalised), as Cycles' transforms are.
fn apply(kind: TransformKind, m: &Mat4, inverse: &Mat4, v: Vec3) -> Vec3 {
    match kind {
        TransformKind::Point => m.transform_point3(v),
        TransformKind::Vector => m.transform_vector3(v),
        TransformKind::Normal => (Mat3::from_mat4(*inverse).transpose() * v).normalize_or_zero(),
    }
}

/// Vector Transform of `v` from space `from` to `to` at `at`.
pub fn vector_transform(kind: TransformKind, from: Space, to: Space, v: Vec3, at: &ShadingPoint) -> Vec3 {
    let (object, camera) = (&at.transform, &at.camera);
    let to_object = |v| apply(kind, &object.to_object, &object.to_world, v);
    let to_world_from_object = |v| apply(kind, &object.to_world, &object.to_object, v);
    let to_camera = |v| apply(kind, &camera.to_camera, &camera.to_world, v);
    let to_world_from_camera = |v| apply(kind, &camera.to_world, &camera.to_camera, v);
    match (from, to) {
        (Space::World, Space::Object) => to_object(v),
        (Space::World, Space::Camera) => to_camera(v),
        (Space::Camera, Space::World) => to_world_from_camera(v),
        (Space::Camera, Space::Object) => to_object(to_world_from_camera(v)),
        (Space::Object, Space::World) => to_world_from_object(v),
        (Space::Object, Space::Camera) => to_camera(to_world_from_object(v)),
        _ => v,
    }
}

/// Cycles' vector Map Range, per component (its clamp only for linear and stepped).
pub fn map_range_vector(kind: RangeKind, clamp: bool, [v, a, b, c, d, steps]: [Vec3; 6]) -> Vec3 {
    let safe_div = |x: Vec3, y: Vec3| Vec3::select(y.cmpeq(Vec3::ZERO), Vec3::ZERO, x / y);
    let t = safe_div(v - a, b - a);
    let factor = match kind {
        RangeKind::Linear => t,
        RangeKind::Stepped => {
            let step = |t: f32, n: f32| if n > 0.0 { (t * (n + 1.0)).floor() / n } else { 0.0 };
            Vec3::new(step(t.x, steps.x), step(t.y, steps.y), step(t.z, steps.z))
        }
        RangeKind::Smoothstep => {
            let t = t.clamp(Vec3::ZERO, Vec3::ONE);
            (Vec3::splat(3.0) - 2.0 * t) * (t * t)
        }
        RangeKind::Smootherstep => {
            let t = t.clamp(Vec3::ZERO, Vec3::ONE);
            t * t * t * (t * (t * 6.0 - Vec3::splat(15.0)) + Vec3::splat(10.0))
        }
    };
    let result = c + factor * (d - c);
    if clamp && matches!(kind, RangeKind::Linear | RangeKind::Stepped) {
        result.clamp(c.min(d), c.max(d))
    } else {
        result
    }
}

/// Cycles' `rgb_to_hsl`.
pub fn rgb_to_hsl(rgb: Vec3) -> Vec3 {
    let cmax = rgb.x.max(rgb.y.max(rgb.z));
    let cmin = rgb.x.min(rgb.y.min(rgb.z));
    let l = ((cmax + cmin) / 2.0).min(1.0);
    if cmax == cmin {
        return Vec3::new(0.0, 0.0, l);
    }
    let d = cmax - cmin;
    let s = if l > 0.5 {
        d / (2.0 - cmax - cmin)
    } else {
        d / (cmax + cmin)
    };
    let h = if cmax == rgb.x {
        (rgb.y - rgb.z) / d + if rgb.y < rgb.z { 6.0 } else { 0.0 }
    } else if cmax == rgb.y {
        (rgb.z - rgb.x) / d + 2.0
    } else {
        (rgb.x - rgb.y) / d + 4.0
    };
    Vec3::new(h / 6.0, s, l)
}

/// Cycles' `hsl_to_rgb`.
pub fn hsl_to_rgb(hsl: Vec3) -> Vec3 {
    let (h, s, l) = (hsl.x, hsl.y, hsl.z);
    let r = ((h * 6.0 - 3.0).abs() - 1.0).clamp(0.0, 1.0);
    let g = (2.0 - (h * 6.0 - 2.0).abs()).clamp(0.0, 1.0);
    let b = (2.0 - (h * 6.0 - 4.0).abs()).clamp(0.0, 1.0);
    let chroma = (1.0 - (2.0 * l - 1.0).abs()) * s;
    (Vec3::new(r, g, b) - Vec3::splat(0.5)) * chroma + Vec3::splat(l)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_PI_2;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn axis_rotations_turn_a_quarter() {
        let r = |k, v| vector_rotate(k, false, v, Vec3::ZERO, Vec3::ZERO, FRAC_PI_2, Vec3::ZERO);
        assert!(close(r(RotateKind::Z, Vec3::X), Vec3::Y));
        assert!(close(r(RotateKind::X, Vec3::Y), Vec3::Z));
        assert!(close(r(RotateKind::Y, Vec3::Z), Vec3::X));
        // About a centre, and inverted.
        let c = Vec3::new(1.0, 1.0, 0.0);
        let v = vector_rotate(
            RotateKind::Z,
            true,
            Vec3::new(2.0, 1.0, 5.0),
            c,
            Vec3::ZERO,
            FRAC_PI_2,
            Vec3::ZERO,
        );
        assert!(close(v, Vec3::new(1.0, 0.0, 5.0)), "{v}");
    }

    #[test]
    fn axis_angle_matches_the_euler_rotation_and_inverts() {
        let (v, axis, angle) = (Vec3::new(0.3, -1.2, 0.7), Vec3::new(0.0, 0.0, 2.0), 0.8);
        let a = vector_rotate(RotateKind::AxisAngle, false, v, Vec3::ZERO, axis, angle, Vec3::ZERO);
        let e = vector_rotate(
            RotateKind::Euler,
            false,
            v,
            Vec3::ZERO,
            axis,
            0.0,
            Vec3::new(0.0, 0.0, angle),
        );
        assert!(close(a, e), "{a} {e}");
        let euler = Vec3::new(0.4, -1.1, 2.3);
        let there = vector_rotate(RotateKind::Euler, false, v, Vec3::ONE, axis, 0.0, euler);
        let back = vector_rotate(RotateKind::Euler, true, there, Vec3::ONE, axis, 0.0, euler);
        assert!(close(back, v), "{back}");
        let there = vector_rotate(RotateKind::AxisAngle, false, v, Vec3::ONE, Vec3::ONE, 1.3, euler);
        let back = vector_rotate(RotateKind::AxisAngle, true, there, Vec3::ONE, Vec3::ONE, 1.3, euler);
        assert!(close(back, v), "{back}");
        // A zero axis leaves the vector.
        assert_eq!(
            vector_rotate(RotateKind::AxisAngle, false, v, Vec3::ONE, Vec3::ZERO, 1.0, euler),
            v
        );
    }

    #[test]
    fn hsl_round_trips() {
        for rgb in [
            Vec3::new(0.9, 0.2, 0.4),
            Vec3::new(0.1, 0.7, 0.3),
            Vec3::new(0.2, 0.3, 0.95),
            Vec3::new(0.5, 0.5, 0.5),
            Vec3::new(0.8, 0.9, 0.1),
        ] {
            let hsl = rgb_to_hsl(rgb);
            assert!(close(hsl_to_rgb(hsl), rgb), "{rgb} -> {hsl}");
        }
        assert!(close(rgb_to_hsl(Vec3::new(1.0, 0.0, 0.0)), Vec3::new(0.0, 1.0, 0.5)));
        assert!(close(hsl_to_rgb(Vec3::new(1.0 / 3.0, 1.0, 0.5)), Vec3::Y));
    }

    #[test]
    fn vector_transforms_invert_each_other() {
        let m = Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, 0.5, 1.5),
            glam::Quat::from_euler(EulerRotation::ZYX, 0.3, 0.2, 0.1),
            Vec3::new(1.0, -2.0, 3.0),
        );
        let at = ShadingPoint {
            transform: crate::math::Transform::from_matrix(m).unwrap(),
            ..Default::default()
        };
        let v = Vec3::new(0.4, 0.1, -0.7);
        for kind in [TransformKind::Point, TransformKind::Vector] {
            let o = vector_transform(kind, Space::World, Space::Object, v, &at);
            assert!(close(vector_transform(kind, Space::Object, Space::World, o, &at), v));
        }
        let n = vector_transform(TransformKind::Normal, Space::Object, Space::World, Vec3::Z, &at);
        assert!((n.length() - 1.0).abs() < 1e-6);
        // A normal stays orthogonal to the transformed surface's vectors.
        assert!(n.dot(m.transform_vector3(Vec3::X)).abs() < 1e-5);
    }

    #[test]
    fn object_random_is_cycles_hash() {
        // Deterministic, in [0, 1], and different for different names.
        let (a, b) = (object_random("Cube"), object_random("Cube.001"));
        assert!((0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) && a != b);
        assert_eq!(hash_uint2(0, 0), hash_uint2(0, 0));
    }

    #[test]
    fn vector_map_range_per_component() {
        let r = map_range_vector(
            RangeKind::Linear,
            true,
            [
                Vec3::new(0.5, 2.0, -1.0),
                Vec3::ZERO,
                Vec3::ONE,
                Vec3::ZERO,
                Vec3::splat(10.0),
                Vec3::ONE,
            ],
        );
        assert!(close(r, Vec3::new(5.0, 10.0, 0.0)), "{r}");
    }
}
