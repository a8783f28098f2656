//! Shape tests of many rays at once, for the camera rays of a tile. The rays are given as
//! separate arrays of components and each test is a plain loop over them that the compiler
//! vectorises, so the divisions and square roots of 16 rays overlap instead of following
//! one another. Every lane performs exactly the operations of the one-ray test
//! ([`Object::intersect`](super::Object::intersect)), in the same order, so the distances
//! are bit-identical to it (the coherent-query tests compare them for equality).

use super::Shape;
use crate::math::{Mat4, Vec3};

/// Rays as component arrays (all of the same length), and which of them to test.
pub struct RayArrays<'a> {
    pub org: [&'a [f32]; 3],
    pub dir: [&'a [f32]; 3],
    pub t_max: &'a [f32],
    pub active: &'a [bool],
}

/// Tests the active rays against a static object `shape` placed by `to_object` (its
/// world-to-object matrix): `t[i]` becomes ray `i`'s hit distance in `(0, t_max[i])`, or
/// infinity. Returns false, and leaves `t` alone, for shapes without a many-ray test.
pub fn intersect(shape: &Shape, to_object: &Mat4, rays: &RayArrays, t: &mut [f32]) -> bool {
    let c = columns(to_object);
    let r = rays.cut(t.len());
    match shape {
        Shape::Sphere(_) => every(&r, t, |i| sphere(&c, &r, i)),
        Shape::Plane(_) => every(&r, t, |i| plane(&c, &r, i)),
        Shape::Cube(_) => every(&r, t, |i| cube(&c, &r, i)),
        _ => return false,
    }
    true
}

/// [`intersect`] of the rays `ids` only (those that cross a leaf few rays cross): `t[i]`
/// is written for `i` in `ids`, the rest left alone. The same arithmetic, so the same
/// distances; what it saves over [`Shape::intersect`] ray by ray is the dispatch and the
/// call for each ray.
pub fn intersect_listed(shape: &Shape, to_object: &Mat4, rays: &RayArrays, ids: &[u32], t: &mut [f32]) -> bool {
    let c = columns(to_object);
    match shape {
        Shape::Sphere(_) => listed(ids, t, |i| sphere(&c, rays, i)),
        Shape::Plane(_) => listed(ids, t, |i| plane(&c, rays, i)),
        Shape::Cube(_) => listed(ids, t, |i| cube(&c, rays, i)),
        _ => return false,
    }
    true
}

/// `t[i] = hit(i)` for every active ray, infinity for the others: one branch-free loop
/// over all of them, which runs in vector lanes.
#[inline(always)]
fn every(r: &RayArrays, t: &mut [f32], hit: impl Fn(usize) -> f32) {
    for (i, t) in t.iter_mut().enumerate() {
        let h = hit(i);
        *t = if r.active[i] { h } else { f32::INFINITY };
    }
}

/// `t[i] = hit(i)` for `i` in `ids`.
#[inline(always)]
fn listed(ids: &[u32], t: &mut [f32], hit: impl Fn(usize) -> f32) {
    for &i in ids {
        let i = i as usize;
        t[i] = hit(i);
    }
}

impl<'a> RayArrays<'a> {
    /// The same arrays cut to `n` rays, so that loops up to `n` need no bounds checks.
    #[inline(always)]
    fn cut(&self, n: usize) -> RayArrays<'a> {
        RayArrays {
            org: self.org.map(|a| &a[..n]),
            dir: self.dir.map(|a| &a[..n]),
            t_max: &self.t_max[..n],
            active: &self.active[..n],
        }
    }

    #[inline(always)]
    fn origin(&self, i: usize) -> [f32; 3] {
        [self.org[0][i], self.org[1][i], self.org[2][i]]
    }

    #[inline(always)]
    fn dir(&self, i: usize) -> [f32; 3] {
        [self.dir[0][i], self.dir[1][i], self.dir[2][i]]
    }

    /// Ray `i` in the object space of the world-to-object `columns`.
    #[inline(always)]
    fn to_object(&self, columns: &[[f32; 3]; 4], i: usize) -> ([f32; 3], [f32; 3]) {
        (
            to_object(columns, self.origin(i), true),
            to_object(columns, self.dir(i), false),
        )
    }
}

/// The world-to-object columns as plain numbers: `[x, y, z, w][row]`.
fn columns(m: &Mat4) -> [[f32; 3]; 4] {
    [m.x_axis, m.y_axis, m.z_axis, m.w_axis].map(|c| [c.x, c.y, c.z])
}

/// `Mat4::transform_point3` and `transform_vector3` of one lane, in glam's order of
/// operations: `w + (z·p.z + (y·p.y + x·p.x))`.
#[inline(always)]
fn to_object(c: &[[f32; 3]; 4], p: [f32; 3], point: bool) -> [f32; 3] {
    std::array::from_fn(|k| {
        let r = c[2][k] * p[2] + (c[1][k] * p[1] + c[0][k] * p[0]);
        if point {
            c[3][k] + r
        } else {
            r
        }
    })
}

#[inline(always)]
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// [`Sphere::intersect`](super::sphere::Sphere::intersect) of ray `i`, world-to-object
/// columns `c` (infinity for no hit).
#[inline(always)]
fn sphere(c: &[[f32; 3]; 4], r: &RayArrays, i: usize) -> f32 {
    let (o, d) = r.to_object(c, i);
    let a = dot(d, d);
    let b = -dot(o, d) / a;
    let perp = [o[0] + d[0] * b, o[1] + d[1] * b, o[2] + d[2] * b];
    let disc = 1.0 - dot(perp, perp);
    let h = (disc / a).sqrt();
    let (t0, t1) = (b - h, b + h);
    let root = if t0 > 0.0 && t0 < r.t_max[i] {
        t0
    } else if t1 > 0.0 && t1 < r.t_max[i] {
        t1
    } else {
        f32::INFINITY
    };
    if disc >= 0.0 {
        root
    } else {
        f32::INFINITY
    }
}

/// [`Plane::intersect`](super::plane::Plane::intersect) of ray `i`.
#[inline(always)]
fn plane(c: &[[f32; 3]; 4], r: &RayArrays, i: usize) -> f32 {
    let (o, d) = r.to_object(c, i);
    let s = -o[2] / d[2];
    let (px, py) = (o[0] + d[0] * s, o[1] + d[1] * s);
    let inside = s > 0.0 && s < r.t_max[i] && px.abs() <= 1.0 && py.abs() <= 1.0;
    if inside {
        s
    } else {
        f32::INFINITY
    }
}

/// [`Cube::intersect`](super::cube::Cube::intersect) of ray `i` (glam's `min`, `max` and
/// `*_element` are these comparisons).
#[inline(always)]
fn cube(c: &[[f32; 3]; 4], r: &RayArrays, i: usize) -> f32 {
    let min = |a: f32, b: f32| if a < b { a } else { b };
    let max = |a: f32, b: f32| if a > b { a } else { b };
    let (o, d) = r.to_object(c, i);
    let slab = |k: usize| {
        let inv = 1.0 / d[k];
        let (t0, t1) = ((-1.0 - o[k]) * inv, (1.0 - o[k]) * inv);
        (min(t0, t1), max(t0, t1))
    };
    let ((n0, f0), (n1, f1), (n2, f2)) = (slab(0), slab(1), slab(2));
    let near = max(n0, max(n1, n2));
    let far = min(f0, min(f1, f2));
    let root = if near > 0.0 && near < r.t_max[i] {
        near
    } else if far > 0.0 && far < r.t_max[i] {
        far
    } else {
        f32::INFINITY
    };
    if near <= far {
        root
    } else {
        f32::INFINITY
    }
}

/// [`intersect_triangle`](super::intersect_triangle) lane by lane, for a world-space
/// triangle `v0`, `e1 = v1 − v0`, `e2 = v2 − v0`.
pub fn triangle(v0: Vec3, e1: Vec3, e2: Vec3, rays: &RayArrays, t: &mut [f32]) {
    let r = rays.cut(t.len());
    // glam's cross product, component by component.
    let cross = |a: [f32; 3], b: [f32; 3]| {
        [
            a[1] * b[2] - b[1] * a[2],
            a[2] * b[0] - b[2] * a[0],
            a[0] * b[1] - b[0] * a[1],
        ]
    };
    let (e1, e2) = (e1.to_array(), e2.to_array());
    for (i, t) in t.iter_mut().enumerate() {
        let (o, d) = (r.origin(i), r.dir(i));
        let p = cross(d, e2);
        let det = dot(e1, p);
        let inv = 1.0 / det;
        let s = [o[0] - v0.x, o[1] - v0.y, o[2] - v0.z];
        let b1 = dot(s, p) * inv;
        let q = cross(s, e1);
        let b2 = dot(d, q) * inv;
        let h = dot(e2, q) * inv;
        let inside = det != 0.0 && (0.0..=1.0).contains(&b1) && !(b2 < 0.0 || b1 + b2 > 1.0);
        *t = if r.active[i] && inside && h > 0.0 && h < r.t_max[i] {
            h
        } else {
            f32::INFINITY
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Ray, Transform, Vec3};
    use crate::sampling::sampler::Rng;
    use crate::shape::{Cube, Object, Plane, Sphere};

    /// Rays split into component arrays.
    struct Split {
        org: [Vec<f32>; 3],
        dir: [Vec<f32>; 3],
        t_max: Vec<f32>,
    }

    impl Split {
        fn new(rays: &[Ray]) -> Split {
            let comp = |f: fn(&Ray) -> Vec3, k: usize| rays.iter().map(|r| f(r)[k]).collect::<Vec<f32>>();
            Split {
                org: std::array::from_fn(|k| comp(|r| r.origin, k)),
                dir: std::array::from_fn(|k| comp(|r| r.dir, k)),
                t_max: rays.iter().map(|r| r.t_max).collect(),
            }
        }

        fn arrays<'a>(&'a self, active: &'a [bool]) -> RayArrays<'a> {
            RayArrays {
                org: [&self.org[0], &self.org[1], &self.org[2]],
                dir: [&self.dir[0], &self.dir[1], &self.dir[2]],
                t_max: &self.t_max,
                active,
            }
        }
    }

    /// Bit-identical to the one-ray test for random placements (rotated, non-uniformly and
    /// negatively scaled) and rays from outside, inside and along the surface, with and
    /// without a `t_max` below the hit.
    #[test]
    fn equals_the_one_ray_test() {
        let mut rng = Rng::for_sample(5, 4, 3, 2);
        let mut r3 = |s: f32| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * s - Vec3::splat(s / 2.0);
        let mut hits = 0;
        for k in 0..200 {
            let scale = r3(4.0);
            let scale = scale.signum() * (scale.abs() + Vec3::splat(0.05));
            let transform = Transform::from_trs(r3(2.0), r3(6.0), scale).unwrap();
            let shape = match k % 3 {
                0 => Shape::Sphere(Sphere),
                1 => Shape::Plane(Plane),
                _ => Shape::Cube(Cube),
            };
            let object = Object {
                name: String::new(),
                shape,
                transform,
                motion: None,
                material: 0,
                face_uvs: None,
            };
            let rays: Vec<Ray> = (0..64)
                .map(|i| {
                    let o = r3(if i % 4 == 0 { 1.0 } else { 12.0 });
                    let mut ray = Ray::new(o, (r3(2.0) - o).normalize());
                    if i % 3 == 0 {
                        ray.t_max = r3(1.0).x.abs() * 10.0;
                    }
                    ray
                })
                .collect();
            let active: Vec<bool> = (0..rays.len()).map(|i| i % 7 != 3).collect();
            let split = Split::new(&rays);
            let mut t = vec![0.0; rays.len()];
            assert!(intersect(
                &object.shape,
                &object.transform.to_object,
                &split.arrays(&active),
                &mut t
            ));
            for (i, r) in rays.iter().enumerate() {
                let one = if active[i] { object.intersect(r, r.t_max) } else { None };
                assert_eq!(t[i].to_bits(), one.unwrap_or(f32::INFINITY).to_bits(), "{k} ray {i}");
                hits += one.is_some() as u32;
            }
            // The listed form writes the listed rays alone, with the same bits.
            let ids: Vec<u32> = (0..rays.len() as u32).filter(|i| i % 5 != 1).collect();
            let mut listed = vec![-1.0; rays.len()];
            let all = vec![true; rays.len()];
            let arrays = split.arrays(&all);
            assert!(intersect_listed(
                &object.shape,
                &object.transform.to_object,
                &arrays,
                &ids,
                &mut listed
            ));
            for (i, r) in rays.iter().enumerate() {
                let want = match i % 5 {
                    1 => -1.0,
                    _ => object.intersect(r, r.t_max).unwrap_or(f32::INFINITY),
                };
                assert_eq!(listed[i].to_bits(), want.to_bits(), "{k} listed ray {i}");
            }
        }
        assert!(hits > 1000, "{hits}");
    }

    #[test]
    fn triangles_equal_the_one_ray_test() {
        let mut rng = Rng::for_sample(9, 9, 9, 9);
        let mut r3 = |s: f32| Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * s - Vec3::splat(s / 2.0);
        let mut hits = 0;
        for k in 0..300 {
            let (v0, v1, v2) = (r3(4.0), r3(4.0), r3(4.0));
            let (e1, e2) = (v1 - v0, v2 - v0);
            let rays: Vec<Ray> = (0..64)
                .map(|i| {
                    let o = r3(10.0);
                    let target = v0 + e1 * r3(1.0).x.abs() + e2 * r3(1.0).y.abs();
                    let t_max = if i % 3 == 0 {
                        r3(1.0).z.abs() * 10.0
                    } else {
                        f32::INFINITY
                    };
                    Ray::segment(o, (target - o).normalize(), t_max)
                })
                .collect();
            let active = vec![true; rays.len()];
            let split = Split::new(&rays);
            let mut t = vec![0.0; rays.len()];
            triangle(v0, e1, e2, &split.arrays(&active), &mut t);
            for (i, r) in rays.iter().enumerate() {
                let one = crate::shape::intersect_triangle(r.origin, r.dir, r.t_max, v0, e1, e2).map(|h| h.t);
                assert_eq!(t[i].to_bits(), one.unwrap_or(f32::INFINITY).to_bits(), "{k} ray {i}");
                hits += one.is_some() as u32;
            }
        }
        assert!(hits > 5000, "{hits}");
    }
}
