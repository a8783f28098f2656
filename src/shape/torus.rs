//! The canonical torus (Blender's torus primitive): its quartic ray test, normal and UVs.

use super::{longitude, LocalSurface};
use crate::math::{roots::first_quartic_root_in, Aabb, Vec2, Vec3};
use glam::DVec3;
use std::f32::consts::TAU;

/// A torus around the Z axis, as Blender's torus primitive: the circle of radius
/// `major_radius` (R) in the XY plane swept by a disc of radius `minor_radius` (r), i.e. the
/// zero set of `(x² + y² + z² + R² − r²)² − 4R²(x² + y²)`. Meant for `r < R`; with `r ≥ R`
/// the same quartic also has the self-intersecting inner part, and that is what is hit.
///
/// UVs: with `φ = 2πu`, `θ = 2πv`, a surface point is
/// `((R + r cos θ) cos φ, (R + r cos θ) sin φ, r sin θ)`, so `u` is the longitude around Z
/// (0 at +X, counter-clockwise seen from +Z) and `v` the angle around the tube (0 on the
/// outer equator, 0.25 on the top circle, 0.5 on the inner equator), both in `[0, 1)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Torus {
    pub major_radius: f32,
    pub minor_radius: f32,
}

/// How far, in units of `R + r`, the quartic's search interval overhangs the bounding
/// volume. The torus touches its bounds along the outer equator and the top and bottom
/// circles, and a hit there must not fall just outside the interval through rounding.
const BOUNDS_PAD: f64 = 1e-3;

impl Torus {
    pub fn new(major_radius: f32, minor_radius: f32) -> Self {
        Torus {
            major_radius,
            minor_radius,
        }
    }

    /// Bounding slab and cylinder first, then the first root of the quartic along the ray,
    /// isolated in f64 by [`first_quartic_root_in`] rather than solved in closed form.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<f32> {
        // Work in f64, in units of R + r and along the unit direction, so that the quartic's
        // coefficients are O(1) whatever the torus size and ray length, and tolerances can
        // be absolute. `s` is that parameter; `t = s * t_per_s`.
        let extent = f64::from(self.major_radius) + f64::from(self.minor_radius);
        let inv_extent = 1.0 / extent;
        let big_r = f64::from(self.major_radius) * inv_extent;
        let small_r = f64::from(self.minor_radius) * inv_extent;
        let d = d.as_dvec3();
        let len = d.length();
        let inv_len = 1.0 / len;
        let t_per_s = extent * inv_len;
        let s_max = f64::from(t_max) * len * inv_extent;
        if !(s_max > 0.0 && t_per_s.is_finite()) {
            return None;
        }
        let d = d * inv_len;
        let o = o.as_dvec3() * inv_extent;

        let (enter, exit) = bounds_along(o, d, small_r, s_max)?;

        // The squared distance from the Z axis is convex along the ray, so a clipped segment
        // whose two ends are inside the hole (ρ < R − r) stays there and can hit nothing. This
        // makes rays through the hole as cheap as rays that miss the bounds.
        let hole = big_r - small_r;
        if hole > 0.0 {
            let rho2 = |s: f64| {
                let (x, y) = (o.x + s * d.x, o.y + s * d.y);
                x * x + y * y
            };
            let h2 = hole * hole * (1.0 - 1e-9);
            if rho2(enter) < h2 && rho2(exit) < h2 {
                return None;
            }
        }

        // Restart the ray just before the bounds: with the origin at distance O(1) from the
        // centre the quartic's coefficients carry no cancellation from a far origin, which is
        // what otherwise causes speckles.
        let s0 = (enter - BOUNDS_PAD).max(0.0);
        let s1 = (exit + BOUNDS_PAD).min(s_max);
        let q = o + d * s0;
        let b = q.dot(d);
        let k = q.length_squared() + big_r * big_r - small_r * small_r;
        let four_r2 = 4.0 * big_r * big_r;
        let a = d.x * d.x + d.y * d.y;
        // (u² + 2bu + k)² − 4R²(a u² + 2(q_xy·d_xy) u + |q_xy|²), u = s − s0
        let c3 = 4.0 * b;
        let c2 = 4.0 * b * b + 2.0 * k - four_r2 * a;
        let c1 = 4.0 * b * k - 2.0 * four_r2 * (q.x * d.x + q.y * d.y);
        let c0 = k * k - four_r2 * (q.x * q.x + q.y * q.y);
        let u = first_quartic_root_in(c3, c2, c1, c0, 0.0, s1 - s0)?;
        let t = ((s0 + u) * t_per_s) as f32;
        (t > 0.0 && t < t_max).then_some(t)
    }

    pub fn surface(&self, p: Vec3) -> LocalSurface {
        let (big_r, rho) = (self.major_radius, (p.x * p.x + p.y * p.y).sqrt());
        // p minus the nearest point of the core circle: exact on the surface, and still the
        // right direction for hit points that rounding left slightly off it.
        let normal = if rho > 0.0 {
            let radial = (rho - big_r) / rho;
            Vec3::new(p.x * radial, p.y * radial, p.z)
        } else {
            Vec3::new(0.0, 0.0, if p.z < 0.0 { -1.0 } else { 1.0 })
        };
        LocalSurface {
            normal,
            dpdu: Vec3::new(-p.y, p.x, 0.0) * TAU,
            uv: Vec2::new(turns(p.x, p.y), turns(rho - big_r, p.z)),
        }
    }

    pub fn bounds(&self) -> Aabb {
        let (a, b) = (self.major_radius + self.minor_radius, self.minor_radius);
        Aabb::new(Vec3::new(-a, -a, -b), Vec3::new(a, a, b))
    }
}

/// [`longitude`] kept inside `[0, 1)`: for a tiny negative angle `angle + 1` rounds to 1.
#[inline]
fn turns(x: f32, y: f32) -> f32 {
    let u = longitude(x, y);
    if u < 1.0 {
        u
    } else {
        0.0
    }
}

/// Where the unit-direction ray `o + s d` (in units of R + r) is inside the torus's
/// bounds within `[0, s_max]`: the slab |z| <= r and the cylinder x² + y² <= 1, tighter
/// than the box for oblique rays and as cheap. `None` when it misses them.
#[inline]
fn bounds_along(o: DVec3, d: DVec3, small_r: f64, s_max: f64) -> Option<(f64, f64)> {
    let (z0, z1) = if d.z != 0.0 {
        let inv = 1.0 / d.z;
        let (a, b) = ((-small_r - o.z) * inv, (small_r - o.z) * inv);
        (a.min(b), a.max(b))
    } else if o.z.abs() <= small_r {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        return None;
    };
    let a = d.x * d.x + d.y * d.y;
    let (c0, c1) = if a > 1e-20 {
        // From the point of closest approach to the axis, so that a far origin loses no
        // precision to cancellation (Ray Tracing Gems ch. 7, as for the sphere).
        let inv_a = 1.0 / a;
        let b = -(o.x * d.x + o.y * d.y) * inv_a;
        let (px, py) = (o.x + d.x * b, o.y + d.y * b);
        let disc = 1.0 - (px * px + py * py);
        if disc < 0.0 {
            return None;
        }
        let h = (disc * inv_a).sqrt();
        (b - h, b + h)
    } else if o.x * o.x + o.y * o.y <= 1.0 {
        (f64::NEG_INFINITY, f64::INFINITY)
    } else {
        return None;
    };
    let enter = z0.max(c0).max(0.0);
    let exit = z1.min(c1).min(s_max);
    (enter < exit).then_some((enter, exit))
}

#[cfg(test)]
mod tests {
    use super::super::{test_util::*, Shape};
    use super::*;
    use glam::DVec3;
    use std::f64::consts::TAU as TAU64;

    /// Receives one ray `(origin, direction, t_max)` of a test grid.
    type Emit<'a> = dyn FnMut(DVec3, DVec3, f64) + 'a;

    const INF: f32 = f32::INFINITY;

    /// Ratio-4, ratio-2 and ratio-1.2 tori, at different scales.
    const TORI: [(f32, f32); 3] = [(1.0, 0.25), (2.5, 1.25), (0.6, 0.5)];

    fn close(a: Option<f32>, b: f32, tol: f32) -> bool {
        a.is_some_and(|a| (a - b).abs() <= tol)
    }

    #[test]
    fn hits_the_hole_and_from_inside() {
        let t = Torus::new(1.0, 0.25);
        // along X through both sides of the ring
        assert!(close(t.intersect(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, INF), 3.75, 1e-5));
        assert!(close(t.intersect(Vec3::new(-1.0, 0.0, 0.0), Vec3::X, INF), 0.25, 1e-6));
        assert!(close(t.intersect(Vec3::new(0.0, 0.0, 0.0), Vec3::X, INF), 0.75, 1e-6));
        // non-unit direction: t scales
        assert!(close(
            t.intersect(Vec3::new(-5.0, 0.0, 0.0), Vec3::X * 2.0, INF),
            1.875,
            1e-5
        ));
        assert!(close(
            t.intersect(Vec3::new(-5.0, 0.0, 0.0), Vec3::X * 0.01, INF),
            375.0,
            1e-3
        ));
        // down onto the top of the tube
        assert!(close(t.intersect(Vec3::new(0.0, 1.0, 5.0), -Vec3::Z, INF), 4.75, 1e-5));
        // the hole: down the axis, and off-axis but inside the hole
        assert!(t.intersect(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, INF).is_none());
        assert!(t.intersect(Vec3::new(0.5, -0.4, 5.0), -Vec3::Z, INF).is_none());
        assert!(t.intersect(Vec3::new(0.0, 0.0, 0.0), Vec3::Z, INF).is_none());
        // from inside the tube: the exit, whichever way
        let core = Vec3::new(0.0, 1.0, 0.0);
        for d in [Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z, Vec3::new(0.0, -0.5, 0.8)] {
            assert!(close(t.intersect(core, d, INF), 0.25 / d.length(), 1e-6), "{d}");
        }
        // along the ring's tangent the exit is where x² + 1 = 1.25²
        assert!(close(t.intersect(core, -Vec3::X, INF), 0.75, 1e-6));
        let inside = Vec3::new(0.0, 0.8, 0.0);
        assert!(close(t.intersect(inside, -Vec3::Y, INF), 0.05, 1e-6));
        assert!(close(t.intersect(inside, Vec3::Y, INF), 0.45, 1e-6));
        // t_max, behind, far miss, degenerate direction
        assert!(t.intersect(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 3.74).is_none());
        assert!(close(t.intersect(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 3.76), 3.75, 1e-5));
        assert!(t.intersect(Vec3::new(-5.0, 0.0, 0.0), -Vec3::X, INF).is_none());
        assert!(t.intersect(Vec3::new(-5.0, 0.0, 0.3), Vec3::X, INF).is_none());
        assert!(t.intersect(Vec3::new(-5.0, 0.0, 0.0), Vec3::ZERO, INF).is_none());
        assert!(t.intersect(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 0.0).is_none());
        // a far origin keeps its precision
        let far = t.intersect(Vec3::new(1.0, 0.0, 1.0e4), -Vec3::Z, INF);
        assert!(close(far, 1.0e4 - 0.25, 2e-3), "{far:?}");
    }

    #[test]
    fn grazing_the_top_circle_from_the_side() {
        // Horizontal rays just under the top (z = r) cut the tube in short chords on the
        // near side of the ring; just above, they miss.
        let t = Torus::new(1.0, 0.25);
        for dz in [1e-2, 1e-3, 1e-4] {
            let z = 0.25 - dz;
            let hit = t
                .intersect(Vec3::new(-5.0, 0.0, z), Vec3::X, INF)
                .expect("just under the top");
            let half_chord = (0.25f32 * 0.25 - z * z).sqrt();
            assert!((hit - (4.0 - half_chord)).abs() < 2e-4, "dz {dz}: {hit}");
            assert!(t.intersect(Vec3::new(-5.0, 0.0, 0.25 + dz), Vec3::X, INF).is_none());
        }
    }

    /// The surface point at parameters `(u, v)` from the documented parameterisation.
    fn point_at(t: &Torus, u: f64, v: f64) -> DVec3 {
        let (big, small) = (t.major_radius as f64, t.minor_radius as f64);
        let (phi, theta) = (TAU64 * u, TAU64 * v);
        let ring = big + small * theta.cos();
        DVec3::new(ring * phi.cos(), ring * phi.sin(), small * theta.sin())
    }

    #[test]
    fn surface_uv_normal_and_tangent() {
        let t = Torus::new(1.0, 0.25);
        let uv = |p: Vec3| t.surface(p).uv;
        assert!((uv(Vec3::new(1.25, 0.0, 0.0)) - Vec2::new(0.0, 0.0)).length() < 1e-6);
        assert!((uv(Vec3::new(0.0, 1.25, 0.0)) - Vec2::new(0.25, 0.0)).length() < 1e-6);
        assert!((uv(Vec3::new(1.0, 0.0, 0.25)) - Vec2::new(0.0, 0.25)).length() < 1e-6);
        assert!((uv(Vec3::new(0.75, 0.0, 0.0)) - Vec2::new(0.0, 0.5)).length() < 1e-6);
        assert!((uv(Vec3::new(0.0, -1.0, -0.25)) - Vec2::new(0.75, 0.75)).length() < 1e-6);
        // just below +X, both angles stay in [0, 1)
        let p = Vec3::new(1.25, -1e-9, -1e-9);
        assert!(uv(p).x < 1.0 && uv(p).y < 1.0);

        for &(big, small) in &TORI {
            let t = Torus::new(big, small);
            for i in 0..16 {
                for j in 0..16 {
                    let (u, v) = ((i as f64 + 0.3) / 16.0, (j as f64 + 0.6) / 16.0);
                    let p = point_at(&t, u, v);
                    let s = t.surface(p.as_vec3());
                    assert!(
                        (s.uv.as_dvec2() - glam::DVec2::new(u, v)).length() < 1e-5,
                        "{u} {v}: {}",
                        s.uv
                    );
                    let (phi, theta) = (TAU64 * u, TAU64 * v);
                    let n = DVec3::new(theta.cos() * phi.cos(), theta.cos() * phi.sin(), theta.sin());
                    let got = s.normal.as_dvec3();
                    assert!((got.normalize() - n).length() < 1e-5, "normal at {u} {v}");
                    assert!((got.length() - small as f64).abs() < 1e-5);
                    let h = 1e-5;
                    let dpdu = (point_at(&t, u + h, v) - point_at(&t, u - h, v)) / (2.0 * h);
                    assert!(
                        (s.dpdu.as_dvec3() - dpdu).length() < 1e-4 * dpdu.length(),
                        "dpdu at {u} {v}"
                    );
                }
            }
            let shape = Shape::Torus(t);
            for (u, v) in [
                (0.0, 0.0),
                (0.1, 0.25),
                (0.3, 0.5),
                (0.45, 0.4),
                (0.7, 0.75),
                (0.9, 0.6),
            ] {
                assert_unit_normal_points_outward(&shape, point_at(&t, u, v).as_vec3());
            }
        }
    }

    /// Independent reference in f64: march along the ray, never further than half the exact
    /// distance to the surface (so no crossing is stepped over) but at least `r · 1e-3` (so
    /// only chords shorter than that, rays within ~1e-7 r of tangency, can be missed), take
    /// the first sign change of the implicit quartic and bisect it to full precision.
    fn reference_hit(t: &Torus, o: DVec3, d: DVec3, t_max: f64) -> Option<f64> {
        let (big, small) = (t.major_radius as f64, t.minor_radius as f64);
        let f = |p: DVec3| {
            let s = p.length_squared() + big * big - small * small;
            s * s - 4.0 * big * big * (p.x * p.x + p.y * p.y)
        };
        let dist = |p: DVec3| {
            let q = (p.x * p.x + p.y * p.y).sqrt() - big;
            (q * q + p.z * p.z).sqrt() - small
        };
        let len = d.length();
        let (dn, s_max) = (d / len, t_max * len);
        let lim = DVec3::new(big + small, big + small, small) * 1.01;
        let (mut s, mut s_end) = (0.0f64, s_max);
        for i in 0..3 {
            if dn[i] != 0.0 {
                let (a, b) = ((-lim[i] - o[i]) / dn[i], (lim[i] - o[i]) / dn[i]);
                s = s.max(a.min(b));
                s_end = s_end.min(a.max(b));
            } else if o[i].abs() > lim[i] {
                return None;
            }
        }
        let h_min = 1e-3 * small;
        let inside = f(o + dn * s) < 0.0;
        while s < s_end {
            let next = (s + (0.5 * dist(o + dn * s).abs()).max(h_min)).min(s_end);
            if (f(o + dn * next) < 0.0) != inside {
                let (mut a, mut b) = (s, next);
                loop {
                    let m = 0.5 * (a + b);
                    if m <= a || m >= b {
                        break;
                    }
                    if (f(o + dn * m) < 0.0) == inside {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                return Some(b / len).filter(|&t| t > 0.0 && t < t_max);
            }
            s = next;
        }
        None
    }

    struct Tally {
        rays: usize,
        hits: usize,
        near_tangent: usize,
        failures: usize,
        examples: Vec<String>,
    }

    impl Tally {
        fn new() -> Self {
            Tally {
                rays: 0,
                hits: 0,
                near_tangent: 0,
                failures: 0,
                examples: Vec::new(),
            }
        }
    }

    /// Compares `intersect` with the reference for one ray. A disagreement is excused only if
    /// the reference itself jumps between rays within 1e-4 (R + r) of this one — it is that
    /// close to a tangency — and one of those nearby rays agrees with `intersect`.
    fn compare(t: &Torus, label: &str, o: DVec3, d: DVec3, t_max: f64, tally: &mut Tally) {
        let (o32, d32, t_max32) = (o.as_vec3(), d.as_vec3(), t_max as f32);
        let (o, d, t_max) = (o32.as_dvec3(), d32.as_dvec3(), t_max32 as f64);
        let ours = t.intersect(o32, d32, t_max32).map(f64::from);
        let exact = reference_hit(t, o, d, t_max);
        tally.rays += 1;
        tally.hits += ours.is_some() as usize;
        let extent = (t.major_radius + t.minor_radius) as f64;
        let agree = |a: Option<f64>, b: Option<f64>, tol: f64| match (a, b) {
            (None, None) => true,
            (Some(a), Some(b)) => (a - b).abs() <= tol * b + 1e-6 * extent / d.length(),
            _ => false,
        };
        if agree(ours, exact, 1e-4) {
            return;
        }
        let dn = d.normalize();
        let e1 = dn.any_orthonormal_vector();
        let e2 = dn.cross(e1);
        let eps = 1e-4 * extent;
        let nearby = [e1, -e1, e2, -e2, dn, -dn].map(|e| reference_hit(t, o + e * eps, d, t_max));
        // Loose tolerance: the far side of a grazing chord moves by ~sqrt(eps · radius).
        let loose = 0.03 * extent / d.length();
        let agree_loose = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => (a - b).abs() <= loose,
            (a, b) => a.is_none() && b.is_none(),
        };
        // A jump, not the continuous change of t a shifted ray sees on an oblique surface:
        // a hit/miss flip, or t moving by more than 100 times the shift.
        let jumps = nearby.iter().any(|&n| match (n, exact) {
            (Some(a), Some(b)) => (a - b).abs() * d.length() > 100.0 * eps,
            (a, b) => a.is_some() != b.is_some(),
        });
        if jumps && nearby.iter().any(|&n| agree_loose(ours, n)) {
            tally.near_tangent += 1;
        } else {
            tally.failures += 1;
            if tally.examples.len() < 20 {
                tally
                    .examples
                    .push(format!("{label}: o {o} d {d} t_max {t_max}: {ours:?} vs {exact:?}"));
            }
        }
    }

    /// `n x n` rays over `[a0, a1] x [b0, b1]`, cell centres.
    fn grid(n: usize, a: (f64, f64), b: (f64, f64), mut ray: impl FnMut(f64, f64)) {
        for i in 0..n {
            for j in 0..n {
                let fa = (i as f64 + 0.5) / n as f64;
                let fb = (j as f64 + 0.5) / n as f64;
                ray(a.0 + (a.1 - a.0) * fa, b.0 + (b.1 - b.0) * fb);
            }
        }
    }

    /// Unit direction from `cos θ` (uniform in (−1, 1)) and `φ`.
    fn direction(cos_theta: f64, phi: f64) -> DVec3 {
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        DVec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta)
    }

    #[test]
    fn dense_grids_agree_with_ray_marching() {
        const N: usize = 200;
        let mut total = Tally::new();
        for &(big32, small32) in &TORI {
            let t = Torus::new(big32, small32);
            let (big, small) = (big32 as f64, small32 as f64);
            let e = big + small;
            let run = |name: &str, total: &mut Tally, f: &mut dyn FnMut(&mut Emit)| {
                let label = format!("R/r {:.1} {name}", big / small);
                let mut tally = Tally::new();
                f(&mut |o, d, t_max| compare(&t, &label, o, d, t_max, &mut tally));
                println!(
                    "{label}: {} rays, {} hits, {} excused near tangency, {} failures",
                    tally.rays, tally.hits, tally.near_tangent, tally.failures
                );
                total.rays += tally.rays;
                total.hits += tally.hits;
                total.near_tangent += tally.near_tangent;
                total.failures += tally.failures;
                total.examples.extend(tally.examples);
            };
            let ortho = |w: DVec3, e1: DVec3, e2: DVec3, a, b, d_len: f64, t_max: f64| {
                move |emit: &mut Emit| grid(N, a, b, |x, y| emit(e1 * x + e2 * y - w * (3.0 * e), w * d_len, t_max))
            };
            let (x, y, z) = (DVec3::X, DVec3::Y, DVec3::Z);
            let inf = f64::INFINITY;
            let full = (-1.05 * e, 1.05 * e);
            run("down the axis", &mut total, &mut ortho(-z, x, y, full, full, 0.7, inf));
            run(
                "edge-on",
                &mut total,
                &mut ortho(x, y, z, full, (-1.05 * small, 1.05 * small), 1.0, inf),
            );
            let w = DVec3::new(-1.0, -0.3, -1.0).normalize();
            let e1 = w.cross(z).normalize();
            let e2 = e1.cross(w);
            run("45 degrees", &mut total, &mut ortho(w, e1, e2, full, full, 2.3, inf));
            run(
                "45 degrees, t_max at the centre",
                &mut total,
                &mut ortho(w, e1, e2, full, full, 1.0, 3.0 * e),
            );
            let band = (big, e + 0.02 * small);
            run(
                "grazing the outer silhouette",
                &mut total,
                &mut ortho(x, y, z, band, (0.0, 1.02 * small), 1.0, inf),
            );
            let top = (0.95 * small, 1.01 * small);
            run(
                "grazing the top circle",
                &mut total,
                &mut ortho(x, y, z, full, top, 1.0, inf),
            );
            let rim = (e - 0.03 * small, e + 0.01 * small);
            let inner = (big - small - 0.01 * small, big - small + 0.03 * small);
            run(
                "grazing the outer rim from above",
                &mut total,
                &mut ortho(-z, x, y, rim, (-0.3 * e, 0.3 * e), 1.0, inf),
            );
            run(
                "grazing the inner rim from above",
                &mut total,
                &mut ortho(-z, x, y, inner, (-0.3 * e, 0.3 * e), 1.0, inf),
            );
            for (name, distance) in [
                ("perspective from far away", 20.0),
                ("perspective from very far away", 1000.0),
            ] {
                run(name, &mut total, &mut |emit| {
                    let eye = direction(0.5, 0.35) * (distance * e);
                    let w = -eye.normalize();
                    let e1 = w.cross(z).normalize();
                    let e2 = e1.cross(w);
                    let span = (-1.2 / distance, 1.2 / distance);
                    grid(N, span, span, |a, b| emit(eye, w + e1 * a + e2 * b, inf));
                });
            }
            let sphere = (-1.0, 1.0);
            let around = (0.0, TAU64);
            for (name, o) in [
                (
                    "inside the tube",
                    direction(0.0, 0.3) * (big + 0.5 * small) + z * (0.3 * small),
                ),
                (
                    "inside the tube near the wall",
                    direction(0.0, 1.1) * (big - 0.97 * small) + z * (0.05 * small),
                ),
                (
                    "in the hole",
                    DVec3::new(0.3, -0.2, 0.0) * (big - small) + z * (0.4 * small),
                ),
            ] {
                let inside = name.starts_with("inside");
                let before = total.rays - total.hits;
                run(name, &mut total, &mut |emit| {
                    grid(N, sphere, around, |c, p| emit(o, direction(c, p), inf))
                });
                if inside {
                    assert_eq!(
                        total.rays - total.hits,
                        before,
                        "{name}: every ray from inside the tube exits"
                    );
                }
            }
        }
        println!(
            "total: {} rays, {} hits, {} excused near tangency, {} failures",
            total.rays, total.hits, total.near_tangent, total.failures
        );
        assert!(total.failures == 0, "{}", total.examples.join("\n"));
        assert!(
            total.near_tangent * 1000 < total.rays,
            "too many near-tangent disagreements"
        );
    }
}
