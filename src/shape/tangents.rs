//! MikkTSpace tangents of a mesh (the frame a tangent-space Normal Map reads), computed at
//! load from the object-space triangles as Cycles computes them on its triangulated mesh,
//! and the tangent frame at a point of a triangle, interpolated as Cycles interpolates it.

use super::MeshGeometry;
use crate::math::{Mat3, Transform, Vec2, Vec3};

/// What a Normal Map reads of a mesh, per corner of each triangle (three per triangle, in
/// order): the object-space MikkTSpace tangent and its bitangent sign, and the object-space
/// vertex normal (the face normal on a flat mesh); both empty without UVs. Only meshes
/// whose material has a Normal Map carry one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshTangents {
    /// xyz: the tangent; w: the bitangent sign (±1).
    pub tangents: Vec<[f32; 4]>,
    pub normals: Vec<Vec3>,
    /// Object-space normals to the space of the mesh's positions: the inverse transpose of
    /// the object matrix for a static mesh (stored in world space), identity for a moving
    /// one (its placement at the ray's time is applied at the hit).
    pub normal_to_world: Mat3,
}

/// The frame at a point, in world space: Cycles' `tangent`, `sign·cross(normal, tangent)`
/// and `normal`, each taken to world space as a normal (the inverse transpose), not
/// normalised: the Normal Map combines them and normalises the sum.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TangentFrame {
    pub t: Vec3,
    pub b: Vec3,
    pub n: Vec3,
}

/// The mesh as MikkTSpace reads it.
struct Corners<'a> {
    positions: &'a [Vec3],
    normals: &'a [Vec3],
    uvs: &'a [Vec2],
    triangles: &'a [[u32; 3]],
    out: Vec<[f32; 4]>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.triangles[face][vert] as usize
    }

    fn face_normal(&self, face: usize) -> Vec3 {
        let [a, b, c] = self.triangles[face].map(|i| self.positions[i as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    }
}

impl mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.triangles.len()
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.positions[self.vertex(face, vert)].to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        if self.normals.is_empty() {
            self.face_normal(face).to_array()
        } else {
            self.normals[self.vertex(face, vert)].to_array()
        }
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.uvs[self.vertex(face, vert)].to_array()
    }
    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        self.out[3 * face + vert] = tangent;
    }
}

impl MeshTangents {
    /// The tangents of object-space triangles (`normals` per vertex, or empty for a flat
    /// mesh; `uvs` per vertex), `normal_to_world` as for the field. Without UVs there are
    /// no tangents (Cycles then falls back to the unperturbed normal).
    pub fn compute(
        positions: &[Vec3],
        normals: &[Vec3],
        uvs: &[Vec2],
        triangles: &[[u32; 3]],
        normal_to_world: Mat3,
    ) -> MeshTangents {
        if uvs.len() != positions.len() || triangles.is_empty() {
            return MeshTangents {
                normal_to_world,
                ..Default::default()
            };
        }
        let mut c = Corners {
            positions,
            normals,
            uvs,
            triangles,
            out: vec![[1.0, 0.0, 0.0, 1.0]; 3 * triangles.len()],
        };
        mikktspace::generate_tangents(&mut c);
        let corner_normals = (0..3 * triangles.len())
            .map(|k| Vec3::from(mikktspace::Geometry::normal(&c, k / 3, k % 3)))
            .collect();
        MeshTangents {
            tangents: c.out,
            normals: corner_normals,
            normal_to_world,
        }
    }

    /// The frame at world point `p` of triangle `triangle` of `mesh` (placed by
    /// `placement` when its vertices are in object space). As Cycles: the tangent, its sign and the normal are
    /// interpolated with the barycentrics and not normalised; the bitangent is
    /// `sign·cross(normal, tangent)`. A flat mesh's normal is its face normal. `None`
    /// without tangents.
    pub fn frame(
        &self,
        mesh: &MeshGeometry,
        triangle: usize,
        p: Vec3,
        placement: Option<&Transform>,
    ) -> Option<TangentFrame> {
        if self.tangents.is_empty() {
            return None;
        }
        let [a, b, c] = mesh.triangle(triangle);
        let q = match placement {
            None => p,
            Some(xf) => xf.point_to_object(p),
        };
        let (b1, b2) = barycentrics(a, b, c, q);
        let b0 = 1.0 - b1 - b2;
        let k = 3 * triangle;
        let [ta, tb, tc] = [self.tangents[k], self.tangents[k + 1], self.tangents[k + 2]];
        let t = |i: usize| Vec3::new(ta[i], tb[i], tc[i]).dot(Vec3::new(b0, b1, b2));
        let tangent = Vec3::new(t(0), t(1), t(2));
        let sign = t(3);
        let normal = self.normals[k] * b0 + self.normals[k + 1] * b1 + self.normals[k + 2] * b2;
        let bitangent = sign * normal.cross(tangent);
        let m = match placement {
            None => self.normal_to_world,
            Some(xf) => xf.normal,
        };
        Some(TangentFrame {
            t: m * tangent,
            b: m * bitangent,
            n: m * normal,
        })
    }
}

/// Barycentrics (of the second and third corners) of point `p` in the plane of triangle
/// `a b c`.
pub(super) fn barycentrics(a: Vec3, b: Vec3, c: Vec3, p: Vec3) -> (f32, f32) {
    let (e1, e2, d) = (b - a, c - a, p - a);
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (d1, d2) = (d.dot(e1), d.dot(e2));
    let det = d11 * d22 - d12 * d12;
    if det.abs() <= f32::MIN_POSITIVE {
        return (0.0, 0.0);
    }
    ((d22 * d1 - d12 * d2) / det, (d11 * d2 - d12 * d1) / det)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quad in the XY plane, UV along x and y: tangent +x, sign +1.
    #[test]
    fn planar_quad_has_the_uv_frame() {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
            Vec3::new(2.0, 2.0, 0.0),
        ];
        let uvs = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
        ];
        let triangles = vec![[0, 1, 3], [0, 3, 2]];
        let t = MeshTangents::compute(&positions, &[], &uvs, &triangles, Mat3::IDENTITY);
        for x in &t.tangents {
            assert!((Vec3::new(x[0], x[1], x[2]) - Vec3::X).length() < 1e-5, "{x:?}");
            assert_eq!(x[3], 1.0);
        }
        let mesh = MeshGeometry {
            positions,
            uvs,
            triangles,
            ..Default::default()
        };
        let f = t.frame(&mesh, 0, Vec3::new(1.5, 0.5, 0.0), None).unwrap();
        assert!((f.t - Vec3::X).length() < 1e-5 && (f.b - Vec3::Y).length() < 1e-5);
        assert!((f.n - Vec3::Z).length() < 1e-5);
        // Mirrored UVs flip the sign.
        let flipped: Vec<Vec2> = mesh.uvs.iter().map(|uv| Vec2::new(uv.x, 1.0 - uv.y)).collect();
        let t = MeshTangents::compute(&mesh.positions, &[], &flipped, &mesh.triangles, Mat3::IDENTITY);
        assert!(t.tangents.iter().all(|x| x[3] == -1.0));
    }

    #[test]
    fn barycentrics_of_the_corners() {
        let (a, b, c) = (Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 1.0));
        assert_eq!(barycentrics(a, b, c, a), (0.0, 0.0));
        let (u, v) = barycentrics(a, b, c, c);
        assert!((u - 0.0).abs() < 1e-6 && (v - 1.0).abs() < 1e-6);
    }
}
