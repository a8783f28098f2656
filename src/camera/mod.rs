//! Blender's perspective and orthographic cameras.
//!
//! The projection is the one measured in `shared/docs/blender-conventions.md` §6 (to 0.02 px):
//! the sensor's fitted dimension spans `F` pixels (`AUTO` fits `sensor_width` to the larger
//! image dimension), shift is in units of that dimension, and the camera looks along its
//! local −Z with +Y up. An orthographic camera's fitted dimension is `ortho_scale` world
//! units wide instead, and its rays are parallel (Cycles' `camera_sample_orthographic`).
//! `frustum` bounds the rays of a film rectangle.

use crate::math::{Aabb, Motion, Ray, Vec2, Vec3};
use crate::scene::desc::{CameraDesc, Projection, SensorFit};
use glam::Mat4;

mod frustum;
pub use frustum::Frustum;

/// A ready-to-use camera for a given output resolution.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub name: String,
    pub position: Vec3,
    /// Camera basis in world space: right, up, and the viewing direction.
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    pub width: u32,
    pub height: u32,
    /// Parallel rays (orthographic) rather than rays from the position.
    ortho: bool,
    /// Image-plane units per pixel: the tan of the angle, or world units when `ortho`.
    scale: f32,
    /// Lens shift already converted to image-plane units.
    shift: Vec2,
    pub clip_start: f32,
    pub clip_end: f32,
    /// Thin-lens aperture radius in metres (0 = pinhole), §6: `focal_mm·1e-3/(2·fstop)`,
    /// and `1/(2·fstop)` for an orthographic camera (Cycles' `aperturesize`).
    pub lens_radius: f32,
    /// Distance of the sharp plane along the view axis.
    pub focus_distance: f32,
    /// Camera motion blur: how the camera moves over the shutter.
    motion: Option<CameraMotion>,
}

/// The camera's motion, as a change of the rays it makes at the frame.
#[derive(Clone, Debug, PartialEq)]
struct CameraMotion {
    motion: Motion,
    /// World to camera at the frame: a ray of the frame's camera, taken to camera space and
    /// back out with the matrix at time `t`, is that time's ray.
    frame_inverse: Mat4,
}

impl Camera {
    /// Builds the camera; `resolution` overrides the file's resolution.
    pub fn new(desc: &CameraDesc, resolution: Option<(u32, u32)>) -> Self {
        let (width, height) = resolution.unwrap_or(desc.resolution);
        let fit_horizontal = match desc.sensor_fit {
            SensorFit::Horizontal => true,
            SensorFit::Vertical => false,
            SensorFit::Auto => width >= height,
        };
        let sensor = match desc.sensor_fit {
            SensorFit::Vertical => desc.sensor_mm.1,
            _ => desc.sensor_mm.0,
        };
        let fitted_px = if fit_horizontal { width } else { height } as f32;
        let ortho = desc.projection == Projection::Orthographic;
        // The image-plane extent of the fitted dimension.
        let tan_per_fitted = if ortho {
            desc.ortho_scale
        } else {
            sensor / desc.focal_mm
        };
        let forward = desc.gaze.normalize();
        let right = forward.cross(desc.up).normalize();
        let up = right.cross(forward);
        Camera {
            name: desc.name.clone(),
            position: desc.location,
            right,
            up,
            forward,
            width,
            height,
            ortho,
            scale: tan_per_fitted / fitted_px,
            shift: Vec2::new(desc.shift.0, desc.shift.1) * tan_per_fitted,
            clip_start: desc.clip_start,
            clip_end: desc.clip_end,
            lens_radius: if desc.dof_enabled && desc.aperture_fstop > 0.0 {
                let size = if ortho { 1.0 } else { desc.focal_mm * 1e-3 };
                size / (2.0 * desc.aperture_fstop)
            } else {
                0.0
            },
            focus_distance: desc.focus_distance,
            motion: match (&desc.motion, desc.matrix) {
                (Some(steps), Some(frame)) if frame.determinant().abs() > 0.0 => {
                    Motion::from_steps(steps).map(|motion| CameraMotion {
                        motion,
                        frame_inverse: frame.inverse(),
                    })
                }
                _ => None,
            },
        }
    }

    /// Whether the camera moves during the shutter (camera motion blur).
    pub fn moves(&self) -> bool {
        self.motion.is_some()
    }

    /// Moves a ray of the camera at the frame to where the camera is at the ray's time.
    #[inline]
    pub fn move_ray(&self, ray: &mut Ray) {
        if let Some(m) = &self.motion {
            let delta = m.motion.matrix_at(ray.time) * m.frame_inverse;
            ray.origin = delta.transform_point3(ray.origin);
            // The clip range is a distance along the ray: keep the direction's length.
            let len = ray.dir.length();
            ray.dir = delta.transform_vector3(ray.dir).normalize_or_zero() * len;
        }
    }

    /// Like [`Camera::ray`], through the point `lens ∈ [0, 1)²` of a thin lens: every ray
    /// through the film point meets the pinhole ray on the focus plane (a plane along the
    /// view axis, §6). A pinhole camera ignores `lens`.
    #[inline]
    pub fn ray_lens(&self, film: Vec2, lens: Vec2) -> Ray {
        let pinhole = self.ray(film);
        if self.lens_radius <= 0.0 {
            return pinhole;
        }
        let q = crate::sampling::concentric_disk(lens) * self.lens_radius;
        if self.ortho {
            // Cycles: the lens point moves the ray's start on the near plane, and the ray
            // aims at the focus distance beyond the pinhole ray's start.
            let offset = self.right * q.x + self.up * q.y;
            let d = (self.forward * self.focus_distance - offset).normalize();
            return Ray::segment(pinhole.origin + offset, d, self.clip_end - self.clip_start);
        }
        let cos = pinhole.dir.dot(self.forward);
        let focus = self.position + pinhole.dir * (self.focus_distance / cos);
        let origin = self.position + self.right * q.x + self.up * q.y;
        let d = (focus - origin).normalize();
        let cos = d.dot(self.forward);
        let start = self.clip_start / cos;
        Ray::segment(origin + d * start, d, (self.clip_end - self.clip_start) / cos)
    }

    /// The ray through a point of the image given in pixels from the top-left corner
    /// (pixel centres are at `i + 0.5`). Clipping follows Blender: distances are along the
    /// view axis, so the ray's range is scaled by its obliquity.
    #[inline]
    pub fn ray(&self, film: Vec2) -> Ray {
        if self.ortho {
            // Parallel rays from the near clipping plane (Cycles' orthographic rays start
            // there and run the clipping range).
            let v = self.through(film) - self.forward;
            let origin = self.position + v + self.forward * self.clip_start;
            return Ray::segment(origin, self.forward, self.clip_end - self.clip_start);
        }
        // `right` and `up` are orthogonal to the unit `forward`, so the unnormalised
        // direction has length 1/cos of its angle to the view axis: one square root and one
        // division serve both the normalisation and the obliquity.
        let v = self.through(film);
        let len = v.length();
        let d = v * (1.0 / len);
        Ray::segment(
            self.position + d * (self.clip_start * len),
            d,
            (self.clip_end - self.clip_start) * len,
        )
    }

    /// The unnormalised direction through a film point: its image-plane point at depth 1
    /// along the view axis, relative to the camera.
    #[inline(always)]
    fn through(&self, film: Vec2) -> Vec3 {
        let x = (film.x - 0.5 * self.width as f32) * self.scale + self.shift.x;
        let y = (0.5 * self.height as f32 - film.y) * self.scale + self.shift.y;
        self.right * x + self.up * y + self.forward
    }

    /// [`Camera::ray`] of each film position, appended to `out`: the same numbers, computed
    /// sixteen at a time so that the square roots and divisions overlap.
    pub fn rays(&self, films: &[Vec2], out: &mut Vec<Ray>) {
        if self.ortho {
            out.extend(films.iter().map(|&f| self.ray(f)));
            return;
        }
        const N: usize = 16;
        let (r, u, f, pos) = (self.right, self.up, self.forward, self.position);
        let (half_w, half_h) = (0.5 * self.width as f32, 0.5 * self.height as f32);
        let range = self.clip_end - self.clip_start;
        for chunk in films.chunks(N) {
            let mut x = [0.0f32; N];
            let mut y = [0.0f32; N];
            for (i, film) in chunk.iter().enumerate() {
                x[i] = (film.x - half_w) * self.scale + self.shift.x;
                y[i] = (half_h - film.y) * self.scale + self.shift.y;
            }
            // The operations of `ray`, in its order, lane by lane.
            let v: [[f32; N]; 3] = std::array::from_fn(|k| std::array::from_fn(|i| r[k] * x[i] + u[k] * y[i] + f[k]));
            let len: [f32; N] =
                std::array::from_fn(|i| (v[0][i] * v[0][i] + v[1][i] * v[1][i] + v[2][i] * v[2][i]).sqrt());
            let inv: [f32; N] = std::array::from_fn(|i| 1.0 / len[i]);
            out.extend((0..chunk.len()).map(|i| {
                let d = Vec3::new(v[0][i] * inv[i], v[1][i] * inv[i], v[2][i] * inv[i]);
                Ray::segment(pos + d * (self.clip_start * len[i]), d, range * len[i])
            }));
        }
    }

    /// The frustum that holds every pinhole ray through the film rectangle `lo`..`hi`
    /// (pixels from the top-left) between the clipping distances, cut off beyond the
    /// farthest point of `within` (the scene's bounds). `None` for a thin lens, whose rays
    /// start anywhere on the lens, for an orthographic camera, whose rays share no apex,
    /// and for empty bounds, which leave no depth to cut at.
    pub fn frustum(&self, lo: Vec2, hi: Vec2, within: &Aabb) -> Option<Frustum> {
        if within.is_empty() || self.lens_radius > 0.0 || self.ortho {
            return None;
        }
        // The unnormalised direction of [`Camera::ray`] is affine in the film point, so the
        // rays through a rectangle fill the pyramid over its four corner rays. Each has a
        // component of 1 along the view axis: `c·t` is the point at depth `t`.
        let v = |f: Vec2| self.through(f);
        let c = [v(lo), v(Vec2::new(hi.x, lo.y)), v(hi), v(Vec2::new(lo.x, hi.y))];
        let inside = c[0] + c[2];
        let sides = std::array::from_fn(|i| {
            let n = c[i].cross(c[(i + 1) % 4]);
            if n.dot(inside) < 0.0 {
                -n
            } else {
                n
            }
        });
        // A ray of `Camera::ray` spans exactly the clipping distances along the view axis;
        // the slack covers the rounding of its end points.
        let deepest = within.corners().map(|p| (p - self.position).dot(self.forward));
        let far = deepest.into_iter().fold(f32::NEG_INFINITY, f32::max).min(self.clip_end);
        let (near, far) = (self.clip_start * (1.0 - 1e-3), far * (1.0 + 1e-3));
        let far = far.max(near);
        let corners: [Vec3; 8] = std::array::from_fn(|i| c[i % 4] * if i < 4 { near } else { far });
        Some(Frustum {
            apex: self.position,
            sides,
            forward: self.forward,
            near,
            far,
            corners,
            reach: corners[4..].iter().map(|c| c.length()).fold(0.0, f32::max),
            edges: [c[0], c[1], c[2], c[3], self.right, self.up],
        })
    }

    /// The camera as shading nodes read it (Texture Coordinate's Camera and Window, Camera
    /// Data, Vector Transform): Cycles' camera space has x right, y up and z along the view.
    pub fn shading_space(&self) -> crate::material::nodes::CameraSpace {
        let to_world = Mat4::from_cols(
            self.right.extend(0.0),
            self.up.extend(0.0),
            self.forward.extend(0.0),
            self.position.extend(1.0),
        );
        crate::material::nodes::CameraSpace {
            to_camera: to_world.inverse(),
            to_world,
            scale: self.scale,
            shift: self.shift,
            size: Vec2::new(self.width as f32, self.height as f32),
            ortho: self.ortho,
        }
    }

    /// Projects a world point to film coordinates (pixels from the top-left), or `None` when
    /// it is behind the camera. The inverse of [`Camera::ray`]; used by tests.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        let v = p - self.position;
        let z = v.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let z = if self.ortho { 1.0 } else { z };
        let x = (v.dot(self.right) / z - self.shift.x) / self.scale + 0.5 * self.width as f32;
        let y = 0.5 * self.height as f32 - (v.dot(self.up) / z - self.shift.y) / self.scale;
        Some(Vec2::new(x, y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::desc::Span;

    pub(super) fn desc(res: (u32, u32), focal: f32, fit: SensorFit, shift: (f32, f32)) -> CameraDesc {
        CameraDesc {
            span: Span::default(),
            name: "Camera".into(),
            location: Vec3::ZERO,
            gaze: -Vec3::Z,
            up: Vec3::Y,
            focal_mm: focal,
            sensor_mm: (36.0, 24.0),
            sensor_fit: fit,
            shift,
            resolution: res,
            clip_start: 0.1,
            clip_end: 100.0,
            dof_enabled: false,
            focus_distance: 10.0,
            aperture_fstop: 2.8,
            aperture_blades: 0,
            projection: Projection::Perspective,
            ortho_scale: 6.0,
            matrix: None,
            motion: None,
        }
    }

    /// A camera moving along x: its rays at time t start from where it is then, in the
    /// directions it looks then.
    #[test]
    fn a_moving_camera_moves_its_rays() {
        let mut d = desc((64, 32), 50.0, SensorFit::Auto, (0.0, 0.0));
        let frame = Mat4::IDENTITY;
        d.matrix = Some(frame);
        d.motion = Some(vec![
            Mat4::from_translation(Vec3::new(-1.0, 0.0, 0.0)),
            frame,
            Mat4::from_translation(Vec3::new(1.0, 0.0, 0.0)) * Mat4::from_rotation_y(0.2),
        ]);
        let cam = Camera::new(&d, None);
        assert!(cam.moves());
        let still = cam.ray(Vec2::new(20.0, 10.0));
        for (t, origin) in [(0.0, -1.0), (0.25, -0.5), (0.5, 0.0)] {
            let mut r = still;
            r.time = t;
            cam.move_ray(&mut r);
            // Camera rays start at the clip distance: the whole ray moves with the camera.
            let want = still.origin + Vec3::new(origin, 0.0, 0.0);
            assert!((r.origin - want).length() < 1e-6, "{t}: {}", r.origin);
            assert!((r.dir - still.dir).length() < 1e-6);
        }
        let mut r = still;
        r.time = 1.0;
        cam.move_ray(&mut r);
        let want = Mat4::from_rotation_y(0.2).transform_vector3(still.dir);
        let origin = Vec3::X + Mat4::from_rotation_y(0.2).transform_vector3(still.origin);
        assert!((r.dir - want).length() < 1e-5 && (r.origin - origin).length() < 1e-6);
        assert!(!Camera::new(&desc((64, 32), 50.0, SensorFit::Auto, (0.0, 0.0)), None).moves());
    }

    /// Blender's measured edge positions (conventions doc §6): a point at camera-space
    /// (1, 0.5, −10) lands at x from the left and y from the BOTTOM.
    #[test]
    fn matches_blender_measurements() {
        let cases = [
            ((160, 90), 50.0, SensorFit::Auto, (0.0, 0.0), 102.222, 56.111),
            ((90, 160), 50.0, SensorFit::Auto, (0.0, 0.0), 67.222, 91.111),
            ((90, 160), 50.0, SensorFit::Horizontal, (0.0, 0.0), 57.500, 86.250),
            ((160, 90), 50.0, SensorFit::Vertical, (0.0, 0.0), 98.750, 54.375),
            ((90, 160), 35.0, SensorFit::Vertical, (0.0, 0.0), 68.333, 91.667),
            ((160, 90), 50.0, SensorFit::Auto, (0.1, 0.05), 86.222, 48.111),
            ((90, 160), 50.0, SensorFit::Auto, (0.1, 0.05), 51.222, 83.111),
            ((160, 90), 50.0, SensorFit::Vertical, (0.1, 0.05), 89.750, 49.875),
            ((128, 128), 20.0, SensorFit::Auto, (0.0, 0.0), 71.111, 67.556),
        ];
        for (res, focal, fit, shift, x, y_from_bottom) in cases {
            let cam = Camera::new(&desc(res, focal, fit, shift), None);
            let p = cam.project(Vec3::new(1.0, 0.5, -10.0)).unwrap();
            let y = res.1 as f32 - p.y;
            assert!(
                (p.x - x).abs() < 0.01 && (y - y_from_bottom).abs() < 0.01,
                "{res:?} {fit:?} {shift:?}: {p}"
            );
            // ray through that film point goes back through the world point
            let r = cam.ray(p);
            let back = r.origin + r.dir * ((Vec3::new(1.0, 0.5, -10.0) - r.origin).length());
            assert!((back - Vec3::new(1.0, 0.5, -10.0)).length() < 1e-3);
        }
    }

    /// The batched rays are bit for bit those of `ray`, partial chunks included.
    #[test]
    fn batched_rays_equal_single_rays() {
        let mut d = desc((97, 61), 35.0, SensorFit::Auto, (0.07, -0.03));
        d.location = Vec3::new(2.5, -2.5, 1.5);
        d.gaze = Vec3::new(-0.53, 0.8, -0.27).normalize();
        d.clip_start = 0.1;
        let cam = Camera::new(&d, None);
        let films: Vec<Vec2> = (0..97 * 61)
            .map(|i| Vec2::new((i % 97) as f32 + 0.37, (i / 97) as f32 + 0.81))
            .collect();
        let mut rays = Vec::new();
        cam.rays(&films[..1000 - 7], &mut rays);
        cam.rays(&films[1000 - 7..], &mut rays);
        assert_eq!(rays.len(), films.len());
        for (f, r) in films.iter().zip(&rays) {
            assert_eq!(*r, cam.ray(*f), "{f}");
        }
    }

    #[test]
    fn thin_lens_blur_matches_the_measured_radius() {
        // §6: fstop 1, focus 10, depth 0.5, lens 50 → blur radius 8.444 px at 128 px wide.
        let mut d = desc((128, 128), 50.0, SensorFit::Auto, (0.0, 0.0));
        d.dof_enabled = true;
        d.aperture_fstop = 1.0;
        d.focus_distance = 10.0;
        let cam = Camera::new(&d, None);
        assert!((cam.lens_radius - 0.025).abs() < 1e-7);
        let film = Vec2::new(64.0, 64.0);
        // Rays from the lens edge hit depth 0.5 displaced by R·|1/z − 1/d_f|·(lens/sensor)·F.
        let r = cam.ray_lens(film, Vec2::new(1.0, 0.5));
        let p = r.origin + r.dir * ((0.5 - (r.origin - cam.position).dot(-Vec3::Z)) / r.dir.dot(-Vec3::Z));
        let px = cam.project(p).unwrap();
        let blur = (px - film).length();
        assert!((blur - 8.444).abs() < 0.01, "{blur}");
        // On the focus plane every lens point lands on the same film point.
        let q = cam.ray_lens(film, Vec2::new(0.1, 0.9));
        let at_focus = q.origin + q.dir * ((10.0 - (q.origin - cam.position).dot(-Vec3::Z)) / q.dir.dot(-Vec3::Z));
        assert!((cam.project(at_focus).unwrap() - film).length() < 1e-3);
    }

    /// Blender's orthographic camera: the fitted dimension is `ortho_scale` wide, shift is
    /// in units of it, every ray runs along the view axis from the near clipping plane.
    #[test]
    fn orthographic_rays_are_parallel_and_span_ortho_scale() {
        let mut d = desc((160, 90), 50.0, SensorFit::Auto, (0.1, -0.05));
        d.projection = Projection::Orthographic;
        d.ortho_scale = 4.0;
        let cam = Camera::new(&d, None);
        // 4 units over 160 px; shift 0.1 × 4 = 0.4 right, −0.05 × 4 = 0.2 down.
        for (film, x, y) in [
            (Vec2::new(0.0, 0.0), -2.0 + 0.4, 1.125 - 0.2),
            (Vec2::new(160.0, 90.0), 2.0 + 0.4, -1.125 - 0.2),
            (Vec2::new(80.0, 45.0), 0.4, -0.2),
        ] {
            let r = cam.ray(film);
            assert_eq!(r.dir, -Vec3::Z);
            let want = Vec3::new(x, y, -0.1);
            assert!((r.origin - want).length() < 1e-5, "{film}: {}", r.origin);
            assert!((r.t_max - 99.9).abs() < 1e-4);
            assert!((cam.project(r.origin + r.dir * 7.0).unwrap() - film).length() < 1e-3);
        }
        let films: Vec<Vec2> = (0..40).map(|i| Vec2::new(i as f32 * 3.7, i as f32 * 2.1)).collect();
        let mut rays = Vec::new();
        cam.rays(&films, &mut rays);
        assert!(films.iter().zip(&rays).all(|(f, r)| *r == cam.ray(*f)));
        assert!(cam
            .frustum(Vec2::ZERO, Vec2::ONE, &Aabb::new(-Vec3::ONE, Vec3::ONE))
            .is_none());
        // Window coordinates do not divide by depth: a point's are those of its pixel.
        let space = cam.shading_space();
        let p = Vec3::new(1.0, 0.5, -10.0);
        let film = cam.project(p).unwrap();
        let window = space.window(p);
        let want = Vec2::new(film.x / 160.0, 1.0 - film.y / 90.0);
        assert!((window.truncate() - want).length() < 1e-5, "{window}");
    }

    /// Cycles' orthographic depth of field: an aperture of radius `1/(2·fstop)` (not scaled
    /// by the focal length), every lens ray through the film point meeting the pinhole ray
    /// the focus distance beyond its start.
    #[test]
    fn orthographic_lens_rays_meet_on_the_focus_plane() {
        let mut d = desc((64, 64), 50.0, SensorFit::Auto, (0.0, 0.0));
        d.projection = Projection::Orthographic;
        d.dof_enabled = true;
        d.aperture_fstop = 2.0;
        d.focus_distance = 5.0;
        let cam = Camera::new(&d, None);
        assert_eq!(cam.lens_radius, 0.25);
        let film = Vec2::new(20.0, 40.0);
        let pinhole = cam.ray(film);
        let focus = pinhole.origin + pinhole.dir * 5.0;
        for lens in [Vec2::new(0.1, 0.9), Vec2::new(0.99, 0.5), Vec2::new(0.5, 0.5)] {
            let r = cam.ray_lens(film, lens);
            let offset = r.origin - pinhole.origin;
            assert!(offset.z.abs() < 1e-6 && offset.length() <= 0.25 + 1e-6, "{offset}");
            let t = (focus - r.origin).dot(r.dir);
            assert!((r.origin + r.dir * t - focus).length() < 1e-5, "{lens}");
        }
    }

    #[test]
    fn clipping_is_along_the_view_axis() {
        let cam = Camera::new(&desc((100, 100), 18.0, SensorFit::Auto, (0.0, 0.0)), None);
        let r = cam.ray(Vec2::new(0.0, 0.0));
        let start_depth = (r.origin - cam.position).dot(-Vec3::Z);
        assert!((start_depth - 0.1).abs() < 1e-5);
        let end_depth = (r.at(r.t_max) - cam.position).dot(-Vec3::Z);
        assert!((end_depth - 100.0).abs() < 1e-2);
    }
}
