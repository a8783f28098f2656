//! From a hit to its world-space surface record, for each kind of primitive: an analytic
//! object (with only what its material reads: see [`SurfaceNeeds`]) and a triangle of a
//! mesh (static meshes are in world space, a moving one is placed at the ray's time). The
//! accelerator finds the hit and calls these; what a record holds is the shape's business.

use super::{Mesh, Object, Owner, SurfaceInteraction, SurfaceNeeds};
use crate::math::{Ray, Transform, Vec2, Vec3};

/// What records on material `material` need: materials beyond `needs` get everything.
#[inline(always)]
pub fn need(needs: &[SurfaceNeeds], material: u32) -> SurfaceNeeds {
    *needs.get(material as usize).unwrap_or(&SurfaceNeeds::Tangents)
}

/// Writes the record of a hit at `t`, point `p`, with unit normal `ng`, on object `object`
/// of material `material`, without UV and tangents.
#[inline(always)]
pub fn write_plain(out: &mut SurfaceInteraction, ray: &Ray, t: f32, p: Vec3, ng: Vec3, material: u32, object: u32) {
    *out = SurfaceInteraction {
        t,
        p,
        ng,
        ns: ng,
        uv: Vec2::ZERO,
        dpdu: Vec3::ZERO,
        dpdv: Vec3::ZERO,
        front_face: ray.dir.dot(ng) < 0.0,
        material,
        owner: Owner::Object(object),
        time: ray.time,
    };
}

/// Writes the record of the hit at `t` of `ray` on the analytic object `o` (number
/// `index`), with what `needs` asks for. Stored into `out` in place: a record returned by
/// value was built on the stack and copied, and the copy's wide loads stalled on the
/// narrow stores just made.
#[inline(always)]
pub fn object_surface(o: &Object, index: u32, ray: &Ray, t: f32, needs: SurfaceNeeds, out: &mut SurfaceInteraction) {
    if needs == SurfaceNeeds::Plain {
        write_plain(out, ray, t, ray.at(t), o.world_normal(ray, t), o.material, index);
        return;
    }
    let (p_obj, local) = o.local_surface(ray, t);
    let xf = o.transform_at(ray.time);
    let ng = xf.normal_to_world(local.normal);
    let (dpdu, dpdv) = match needs {
        SurfaceNeeds::Tangents => (xf.vector_to_world(local.dpdu), xf.vector_to_world(o.shape.dpdv(p_obj))),
        _ => (Vec3::ZERO, Vec3::ZERO),
    };
    *out = SurfaceInteraction {
        t,
        p: ray.at(t),
        ng,
        ns: ng,
        uv: o.uv(p_obj, local.uv),
        dpdu,
        dpdv,
        front_face: ray.dir.dot(ng) < 0.0,
        material: o.material,
        owner: Owner::Object(index),
        time: ray.time,
    };
}

/// Where a ray met a triangle: the barycentrics of the hit, the triangle's world-space
/// edges, and which triangle of which mesh it is.
#[derive(Clone, Copy, Debug)]
pub struct TrianglePoint {
    pub b1: f32,
    pub b2: f32,
    pub e1: Vec3,
    pub e2: Vec3,
    pub mesh: u32,
    pub triangle: u32,
}

/// The surface record of a triangle hit at `t` of `ray`. `placement` is the transform of
/// a moving mesh at the ray's time (its normals are in object space); static meshes are in
/// world space already.
#[inline(always)]
pub fn triangle_surface(
    m: &Mesh,
    ray: &Ray,
    t: f32,
    at: TrianglePoint,
    placement: Option<&Transform>,
) -> SurfaceInteraction {
    let TrianglePoint {
        b1,
        b2,
        e1,
        e2,
        mesh,
        triangle,
    } = at;
    let b0 = 1.0 - b1 - b2;
    let g = &*m.geometry;
    // Only smooth or UV-mapped meshes need the vertex indices: on a large flat mesh this
    // load is a cache miss per hit.
    let corners = || g.triangles[triangle as usize].map(|i| i as usize);
    let mut ng = e1.cross(e2).normalize();
    if m.mirrored {
        ng = -ng;
    }
    let ns = if g.normals.is_empty() {
        ng
    } else {
        let [ia, ib, ic] = corners();
        let n = g.normals[ia] * b0 + g.normals[ib] * b1 + g.normals[ic] * b2;
        let n = match placement {
            None => n,
            Some(xf) => xf.normal * n,
        };
        let n = n.normalize_or(ng);
        // Keep the geometric normal on the side the vertex normals say is outside.
        if n.dot(ng) < 0.0 {
            ng = -ng;
        }
        n
    };
    let (uv, (dpdu, dpdv)) = if g.uvs.is_empty() {
        (Vec2::new(b1, b2), (e1, e2))
    } else {
        let [ia, ib, ic] = corners();
        let (ua, ub, uc) = (g.uvs[ia], g.uvs[ib], g.uvs[ic]);
        (ua * b0 + ub * b1 + uc * b2, triangle_tangents(e1, e2, ub - ua, uc - ua))
    };
    SurfaceInteraction {
        t,
        p: ray.at(t),
        ng,
        ns,
        uv,
        dpdu,
        dpdv,
        front_face: ray.dir.dot(ng) < 0.0,
        material: m.material,
        owner: Owner::Mesh { mesh, triangle },
        time: ray.time,
    }
}

/// ∂p/∂u and ∂p/∂v from the UV parameterisation of a triangle (the edges when the UVs are
/// degenerate).
fn triangle_tangents(e1: Vec3, e2: Vec3, duv1: Vec2, duv2: Vec2) -> (Vec3, Vec3) {
    let det = duv1.x * duv2.y - duv1.y * duv2.x;
    if det.abs() < 1e-12 {
        return (e1, e2);
    }
    ((e1 * duv2.y - e2 * duv1.y) / det, (e2 * duv1.x - e1 * duv2.x) / det)
}
