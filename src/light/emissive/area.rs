//! Uniform-by-area points on the canonical analytic shapes, and the exact area stretch of an
//! object transform, so a world-space area pdf stays exact under non-uniform scale.

use crate::math::{Mat3, Transform, Vec2, Vec3};
use crate::sampling::{concentric_disk, uniform_sphere};
use crate::shape::Shape;
use std::f32::consts::{PI, TAU};

/// Object-space surface area of a canonical shape, or `None` where uniform area sampling is
/// not implemented (the torus: its area element varies as `R + r cos φ`, so it stays lit by
/// BSDF rays only).
pub fn canonical_area(shape: &Shape) -> Option<f32> {
    match *shape {
        Shape::Sphere(_) => Some(4.0 * PI),
        Shape::Plane(_) => Some(4.0),
        Shape::Cube(_) => Some(24.0),
        Shape::Cylinder(c) => {
            let (r, h) = (c.radius, c.half_depth);
            Some(TAU * r * 2.0 * h + 2.0 * PI * r * r)
        }
        Shape::Cone(c) => {
            let (r, h) = (c.radius, c.half_depth);
            Some(PI * r * (r * r + 4.0 * h * h).sqrt() + PI * r * r)
        }
        Shape::Torus(_) => None,
    }
}

/// A point uniformly distributed by object-space area on the shape (density
/// `1/canonical_area`) and its unit outward object-space normal.
pub fn sample_canonical(shape: &Shape, u: Vec2) -> Option<(Vec3, Vec3)> {
    match *shape {
        Shape::Sphere(_) => {
            let p = uniform_sphere(u);
            Some((p, p))
        }
        Shape::Plane(_) => Some((Vec3::new(2.0 * u.x - 1.0, 2.0 * u.y - 1.0, 0.0), Vec3::Z)),
        Shape::Cube(_) => {
            // Six faces of equal area: the face from u.x, the point from the rest.
            let f = ((u.x * 6.0) as usize).min(5);
            let s = 2.0 * (u.x * 6.0 - f as f32) - 1.0;
            let t = 2.0 * u.y - 1.0;
            let sign = if f.is_multiple_of(2) { -1.0 } else { 1.0 };
            let (p, n) = match f / 2 {
                0 => (Vec3::new(sign, s, t), Vec3::X * sign),
                1 => (Vec3::new(s, sign, t), Vec3::Y * sign),
                _ => (Vec3::new(s, t, sign), Vec3::Z * sign),
            };
            Some((p, n))
        }
        Shape::Cylinder(c) => {
            let (r, h) = (c.radius, c.half_depth);
            let side = TAU * r * 2.0 * h;
            let cap = PI * r * r;
            let x = u.x * (side + 2.0 * cap);
            if x < side {
                let phi = TAU * (x / side);
                let (s, co) = phi.sin_cos();
                Some((Vec3::new(r * co, r * s, h * (2.0 * u.y - 1.0)), Vec3::new(co, s, 0.0)))
            } else {
                let top = x >= side + cap;
                let ux = ((x - side - if top { cap } else { 0.0 }) / cap).clamp(0.0, 1.0);
                let d = concentric_disk(Vec2::new(ux, u.y)) * r;
                let z = if top { h } else { -h };
                Some((Vec3::new(d.x, d.y, z), Vec3::Z * z.signum()))
            }
        }
        Shape::Cone(c) => {
            let (r, h) = (c.radius, c.half_depth);
            let slant = (r * r + 4.0 * h * h).sqrt();
            let side = PI * r * slant;
            let base = PI * r * r;
            let x = u.x * (side + base);
            if x < side {
                // Area grows linearly with the distance from the apex: that distance is
                // slant·√v.
                let phi = TAU * (x / side);
                let (s, co) = phi.sin_cos();
                let f = u.y.sqrt();
                let p = Vec3::new(r * f * co, r * f * s, h - 2.0 * h * f);
                let n = Vec3::new(2.0 * h * co, 2.0 * h * s, r) / slant;
                Some((p, n))
            } else {
                let ux = ((x - side) / base).clamp(0.0, 1.0);
                let d = concentric_disk(Vec2::new(ux, u.y)) * r;
                Some((Vec3::new(d.x, d.y, -h), -Vec3::Z))
            }
        }
        Shape::Torus(_) => None,
    }
}

/// World area per object-space area at a point with unit object normal `n_obj`:
/// `|det M|·|M^{-T} n_obj|`.
#[inline]
pub fn area_stretch(t: &Transform, n_obj: Vec3) -> f32 {
    Mat3::from_mat4(t.to_world).determinant().abs() * (t.normal * n_obj).length()
}

/// World surface area of a shape under a transform: exact for the planar faces (plane,
/// cube) where the stretch is constant per face, a stratified estimate (well under 0.1%) for
/// the curved ones. Used for light power and importance only, never for pdfs.
pub fn world_area(shape: &Shape, t: &Transform) -> Option<f32> {
    let a = canonical_area(shape)?;
    // A multiple of 6 so each cube face gets the same share of the grid.
    const N: usize = 96;
    let mut sum = 0.0f64;
    for i in 0..N {
        for j in 0..N {
            let u = Vec2::new((i as f32 + 0.5) / N as f32, (j as f32 + 0.5) / N as f32);
            let (_, n) = sample_canonical(shape, u)?;
            sum += area_stretch(t, n) as f64;
        }
    }
    Some(a * (sum / (N * N) as f64) as f32)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Mat4;
    use crate::sampling::sampler::Rng;
    use crate::shape::{Cone, Cube, Cylinder, Plane, Sphere};

    /// Monte Carlo estimate of the world area as E[1/pdf] with pdf = 1/(A_obj·stretch),
    /// checking on the way that every sample lies on the surface with the shape's normal.
    fn mc_area(shape: &Shape, t: &Transform, n: usize) -> f64 {
        let a = canonical_area(shape).unwrap();
        let mut rng = Rng::for_sample(7, 1, 2, 3);
        let mut sum = 0.0f64;
        for _ in 0..n {
            let (p, n_obj) = sample_canonical(shape, rng.next_2d()).unwrap();
            assert!((n_obj.length() - 1.0).abs() < 1e-4, "{shape:?}: normal {n_obj}");
            // On the surface: a ray from just outside along −n meets it right there.
            let o = p + n_obj * 1e-3;
            let hit = shape.intersect(o, -n_obj, 1.0);
            assert!(
                hit.is_some_and(|d| (d - 1e-3).abs() < 2e-4),
                "{shape:?}: {p} is not on the surface ({hit:?})"
            );
            // The sampler's normal is the shape's.
            let shape_n = shape.normal(p).normalize();
            assert!(
                shape_n.dot(n_obj) > 0.999 || p.abs().max_element() > 0.999,
                "{shape:?} {p}"
            );
            // The world point, from the world side, is on the world surface too.
            let pw = t.point_to_world(p);
            let nw = t.normal_to_world(n_obj);
            let ow = t.point_to_object(pw + nw * 1e-3);
            let dw = t.vector_to_object(-nw);
            assert!(
                shape.intersect(ow, dw, 1.0).is_some(),
                "{shape:?}: world point off the surface"
            );
            let pdf = 1.0 / (a * area_stretch(t, n_obj));
            sum += 1.0 / pdf as f64;
        }
        sum / n as f64
    }

    fn skewed() -> Transform {
        // Rotation, non-uniform scale and a shear (rotation after scale after rotation).
        let r = Mat4::from_rotation_x(0.6) * Mat4::from_rotation_y(-0.3);
        let m = Transform::from_trs(
            Vec3::new(1.0, -2.0, 3.0),
            Vec3::new(1.1, -0.7, 0.4),
            Vec3::new(2.0, 0.5, 1.3),
        )
        .unwrap()
        .to_world
            * r;
        Transform::from_matrix(m).unwrap()
    }

    /// Area of an ellipsoid with semi-axes `a` from a fine triangulation of its UV sphere.
    fn ellipsoid_area_by_triangles(t: &Transform) -> f64 {
        let (nu, nv) = (1024, 512);
        let pt = |i: usize, j: usize| {
            let phi = std::f64::consts::TAU * i as f64 / nu as f64;
            let theta = std::f64::consts::PI * j as f64 / nv as f64;
            let p = Vec3::new(
                (theta.sin() * phi.cos()) as f32,
                (theta.sin() * phi.sin()) as f32,
                theta.cos() as f32,
            );
            t.point_to_world(p).as_dvec3()
        };
        let mut area = 0.0;
        for i in 0..nu {
            for j in 0..nv {
                let (a, b, c, d) = (pt(i, j), pt(i + 1, j), pt(i, j + 1), pt(i + 1, j + 1));
                area += 0.5 * (b - a).cross(c - a).length() + 0.5 * (b - d).cross(c - d).length();
            }
        }
        area
    }

    fn close(got: f64, want: f64, tol: f64, what: &str) {
        assert!((got / want - 1.0).abs() < tol, "{what}: {got} vs {want}");
    }

    #[test]
    fn plane_cube_cylinder_cone_areas_under_a_non_uniform_transform() {
        let t = skewed();
        let n = 40_000;
        // Planar faces: the world area is the parallelogram area of the transformed edges.
        let m = Mat3::from_mat4(t.to_world);
        let face = |a: Vec3, b: Vec3| (m * a).cross(m * b).length() as f64;
        let plane = face(2.0 * Vec3::X, 2.0 * Vec3::Y);
        close(mc_area(&Shape::Plane(Plane), &t, n), plane, 0.01, "plane");
        let cube = 2.0
            * (face(2.0 * Vec3::X, 2.0 * Vec3::Y)
                + face(2.0 * Vec3::Y, 2.0 * Vec3::Z)
                + face(2.0 * Vec3::X, 2.0 * Vec3::Z));
        close(mc_area(&Shape::Cube(Cube), &t, n), cube, 0.01, "cube");
        close(
            world_area(&Shape::Cube(Cube), &t).unwrap() as f64,
            cube,
            1e-4,
            "cube, stratified",
        );
        // Under a uniform scale s the curved shapes' areas are s² times the closed forms.
        let s = 1.7f32;
        let u = Transform::from_trs(Vec3::new(0.5, 0.0, -1.0), Vec3::new(0.3, 0.2, 0.1), Vec3::splat(s)).unwrap();
        let (r, depth) = (0.6f32, 1.8f32);
        let cyl = (2.0 * PI * r * depth + 2.0 * PI * r * r) * s * s;
        close(
            mc_area(&Shape::Cylinder(Cylinder::new(r, depth)), &u, n),
            cyl as f64,
            0.01,
            "cylinder",
        );
        let cone = (PI * r * (r * r + depth * depth).sqrt() + PI * r * r) * s * s;
        close(
            mc_area(&Shape::Cone(Cone::new(r, depth)), &u, n),
            cone as f64,
            0.01,
            "cone",
        );
        // Non-uniformly scaled: the side of a cylinder scaled (a, a, c) is 2π·a·r·depth·c
        // plus caps π(ar)².
        let (a, c) = (1.5f32, 0.4f32);
        let v = Transform::from_trs(Vec3::ZERO, Vec3::new(0.0, 0.0, 0.9), Vec3::new(a, a, c)).unwrap();
        let cyl2 = 2.0 * PI * a * r * depth * c + 2.0 * PI * (a * r) * (a * r);
        close(
            mc_area(&Shape::Cylinder(Cylinder::new(r, depth)), &v, n),
            cyl2 as f64,
            0.01,
            "scaled cylinder",
        );
    }

    #[test]
    fn ellipsoid_area_matches_closed_form_and_triangulation() {
        let n = 100_000;
        // Oblate spheroid a = b = 2, c = 1: S = 2πa²(1 + (1−e²)/e·atanh e), e² = 1 − c²/a².
        let t = Transform::from_trs(Vec3::new(0.0, 1.0, 0.0), Vec3::ZERO, Vec3::new(2.0, 2.0, 1.0)).unwrap();
        let (a, c) = (2.0f64, 1.0f64);
        let e = (1.0 - c * c / (a * a)).sqrt();
        let want = 2.0 * std::f64::consts::PI * a * a * (1.0 + (1.0 - e * e) / e * e.atanh());
        close(mc_area(&Shape::Sphere(Sphere), &t, n), want, 0.01, "spheroid");
        close(
            world_area(&Shape::Sphere(Sphere), &t).unwrap() as f64,
            want,
            1e-3,
            "spheroid, stratified",
        );
        // A rotated triaxial ellipsoid against a fine triangulation of it.
        let t = skewed();
        let want = ellipsoid_area_by_triangles(&t);
        close(mc_area(&Shape::Sphere(Sphere), &t, n), want, 0.01, "ellipsoid");
    }

    #[test]
    fn torus_is_not_area_sampled() {
        let torus = Shape::Torus(crate::shape::Torus::new(1.0, 0.25));
        assert!(canonical_area(&torus).is_none());
        assert!(sample_canonical(&torus, Vec2::splat(0.5)).is_none());
    }
}
