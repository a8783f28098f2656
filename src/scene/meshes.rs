//! The scene's meshes, from the entries of MESHES: each geometry read once (inline data, an
//! OBJ file, or another entry's through `instance_of`; entries with equal data count as one
//! geometry), and each entry either flattened into world space or placed, as an instance,
//! over object-space geometry that it shares with the other entries showing it.

use super::build::{not_found, resolve_path};
use super::desc::{MeshData, MeshDesc, SceneDesc};
use super::error::SceneError;
use crate::material::Material;
use crate::math::{Aabb, Mat3, Mat4, Transform, Vec2, Vec3};
use crate::shape::{Mesh, MeshGeometry, MeshPlacement, MeshTangents};
use std::borrow::Cow;
use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::path::Path;
use std::sync::Arc;

/// Copies of one geometry holding at most this many triangles in all are flattened into
/// world space rather than instanced: flat triangles trace faster (no ray transform per
/// instance), and that many cost little memory (about 100 bytes each with their tree).
pub const FLATTEN_LIMIT: usize = 1 << 16;

/// A geometry's arrays as the file gives them, in object space: borrowed from the
/// description for inline data, read once for an OBJ file.
struct Arrays<'d> {
    positions: Cow<'d, [Vec3]>,
    normals: Cow<'d, [Vec3]>,
    uvs: Cow<'d, [Vec2]>,
    triangles: Cow<'d, [[u32; 3]]>,
}

/// What a material asks of its geometry beyond the file's arrays: tangents for a Normal
/// Map, and attributes in the order of its names. Instances with materials that ask the
/// same share one geometry.
#[derive(Clone, PartialEq, Eq, Hash)]
struct Asks {
    tangents: bool,
    attributes: Vec<String>,
}

/// Builds the meshes of a scene's visible MESHES entries.
pub(super) struct MeshBuilder<'d> {
    desc: &'d SceneDesc,
    /// Per entry, the entry whose data it shows: its own index, the one `instance_of`
    /// names, or the first entry with data equal to its own.
    source: Vec<usize>,
    /// Per source entry, how many visible entries show its data.
    users: Vec<usize>,
    arrays: HashMap<usize, Arc<Arrays<'d>>>,
    shared: HashMap<(usize, Asks), Arc<MeshGeometry>>,
}

impl<'d> MeshBuilder<'d> {
    pub fn new(desc: &'d SceneDesc) -> Self {
        let source = sources(&desc.meshes);
        let mut users = vec![0; desc.meshes.len()];
        for (i, m) in desc.meshes.iter().enumerate() {
            if m.visible {
                users[source[i]] += 1;
            }
        }
        MeshBuilder {
            desc,
            source,
            users,
            arrays: HashMap::new(),
            shared: HashMap::new(),
        }
    }

    /// The entry whose data entry `i` shows.
    pub fn source(&self, i: usize) -> usize {
        self.source[i]
    }

    /// Entry `i` as a mesh of material `index`. `motion`: its shutter matrices when the
    /// scene renders motion blur.
    pub fn mesh(
        &mut self,
        i: usize,
        motion: Option<&[Mat4]>,
        material: &Material,
        index: u32,
    ) -> Result<Mesh, SceneError> {
        let m = &self.desc.meshes[i];
        let err = |msg: String| SceneError::at(&self.desc.source, m.span, msg);
        let src = self.source[i];
        let arrays = self.arrays(src)?;
        // Where the mesh is when it does not move: at the frame, or where it stays during
        // the shutter when all its shutter matrices are equal.
        let (matrix, motion) = match motion {
            None => (m.matrix, None),
            Some(steps) => (
                steps[0],
                super::build::shutter_motion(&format!("mesh `{}`", m.name), steps).map_err(err)?,
            ),
        };
        let asks = Asks {
            tangents: material.point_needs().tangents,
            attributes: material.attribute_names().to_vec(),
        };
        let copies = self.users[src] * arrays.triangles.len();
        let frame = Transform::from_matrix(m.matrix);
        let placed = motion.is_some() || (self.users[src] > 1 && copies > FLATTEN_LIMIT && frame.is_ok());
        let (geometry, placement) = if placed {
            let geometry = match self.shared.get(&(src, asks.clone())) {
                Some(g) => Arc::clone(g),
                None => {
                    let g = Arc::new(self.geometry(src, &arrays, None, &asks)?);
                    self.shared.insert((src, asks), Arc::clone(&g));
                    g
                }
            };
            let placement = MeshPlacement {
                // A singular frame matrix (only a moving mesh gets here with one) leaves
                // the texture space the world's.
                frame: frame.unwrap_or_default(),
                motion,
            };
            (geometry, Some(Box::new(placement)))
        } else {
            (Arc::new(self.geometry(src, &arrays, Some(matrix), &asks)?), None)
        };
        Ok(Mesh {
            name: m.name.clone(),
            geometry,
            material: index,
            mirrored: matrix.determinant() < 0.0,
            placement,
        })
    }

    /// The arrays of source entry `src`, read once.
    fn arrays(&mut self, src: usize) -> Result<Arc<Arrays<'d>>, SceneError> {
        if let Some(a) = self.arrays.get(&src) {
            return Ok(Arc::clone(a));
        }
        let a = Arc::new(read_arrays(self.desc, &self.desc.meshes[src])?);
        self.arrays.insert(src, Arc::clone(&a));
        Ok(a)
    }

    /// The geometry of source entry `src`: in world space through `matrix`, or in object
    /// space without one; with the tangents and attributes `asks` names.
    fn geometry(&self, src: usize, a: &Arrays, matrix: Option<Mat4>, asks: &Asks) -> Result<MeshGeometry, SceneError> {
        let m = &self.desc.meshes[src];
        let unit: Vec<Vec3> = a.normals.iter().map(|&n| n.normalize_or_zero()).collect();
        let normal_to_world = matrix.map_or(Mat3::IDENTITY, |m| Mat3::from_mat4(m).inverse().transpose());
        // MikkTSpace runs on the object-space triangles, as Cycles computes it.
        let tangents = asks.tangents.then(|| {
            Box::new(MeshTangents::compute(
                &a.positions,
                &unit,
                &a.uvs,
                &a.triangles,
                normal_to_world,
            ))
        });
        let (positions, normals) = match matrix {
            None => (a.positions.to_vec(), unit),
            Some(matrix) => (
                a.positions.iter().map(|&p| matrix.transform_point3(p)).collect(),
                a.normals
                    .iter()
                    .map(|&n| (normal_to_world * n).normalize_or_zero())
                    .collect(),
            ),
        };
        Ok(MeshGeometry {
            bounds: Aabb::from_points(&a.positions),
            positions,
            normals,
            uvs: a.uvs.to_vec(),
            triangles: a.triangles.to_vec(),
            tangents,
            attributes: mesh_attributes(self.desc, m, &asks.attributes, a.positions.len())?,
        })
    }
}

/// Per entry, the entry whose data it shows (see [`MeshBuilder::source`]).
fn sources(meshes: &[MeshDesc]) -> Vec<usize> {
    let mut by_content: HashMap<u64, Vec<usize>> = HashMap::new();
    let mut source: Vec<usize> = (0..meshes.len()).collect();
    for (i, m) in meshes.iter().enumerate() {
        if let MeshData::Instance { of, .. } = m.data {
            source[i] = of;
            continue;
        }
        let same = by_content.entry(content_hash(m)).or_default();
        match same
            .iter()
            .find(|&&j| meshes[j].data == m.data && meshes[j].colors == m.colors)
        {
            Some(&j) => source[i] = j,
            None => same.push(i),
        }
    }
    // An instance of an entry whose data equals an earlier one's shows that one.
    for i in 0..meshes.len() {
        source[i] = source[source[i]];
    }
    source
}

/// A hash of an entry's data and colour attributes, to find entries with equal data.
fn content_hash(m: &MeshDesc) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let floats = |h: &mut std::collections::hash_map::DefaultHasher, v: &[f32]| {
        v.len().hash(h);
        v.iter().for_each(|x| x.to_bits().hash(h));
    };
    match &m.data {
        MeshData::Inline {
            positions,
            normals,
            uvs,
            triangles,
        } => {
            positions.iter().for_each(|p| floats(&mut h, &p.to_array()));
            normals.iter().for_each(|n| floats(&mut h, &n.to_array()));
            uvs.iter().for_each(|u| floats(&mut h, &u.to_array()));
            triangles.hash(&mut h);
        }
        MeshData::Obj { path } => path.hash(&mut h),
        MeshData::Instance { of, .. } => of.hash(&mut h),
    }
    for (name, values) in &m.colors.layers {
        name.hash(&mut h);
        values.iter().for_each(|v| floats(&mut h, v));
    }
    h.finish()
}

/// The arrays of an entry with data of its own, checked.
fn read_arrays<'d>(desc: &SceneDesc, m: &'d MeshDesc) -> Result<Arrays<'d>, SceneError> {
    let err = |msg: String| SceneError::at(&desc.source, m.span, msg);
    let (positions, normals, uvs, triangles) = match &m.data {
        MeshData::Inline {
            positions,
            normals,
            uvs,
            triangles,
        } => (
            Cow::Borrowed(positions.as_slice()),
            Cow::Borrowed(normals.as_slice()),
            Cow::Borrowed(uvs.as_slice()),
            Cow::Borrowed(triangles.as_slice()),
        ),
        MeshData::Obj { path } => {
            let file = resolve_path(&desc.source, path).map_err(|tried| err(not_found("mesh file", path, &tried)))?;
            let (p, n, uv, t) = read_obj(&file).map_err(|e| {
                err(format!(
                    "mesh `{}`: cannot read OBJ file {}: {e}",
                    m.name,
                    file.display()
                ))
            })?;
            (Cow::Owned(p), Cow::Owned(n), Cow::Owned(uv), Cow::Owned(t))
        }
        MeshData::Instance { name, .. } => {
            return Err(err(format!("mesh `{}`: `{name}` is an instance, not data", m.name)))
        }
    };
    if let Some(bad) = triangles.iter().flatten().find(|&&i| i as usize >= positions.len()) {
        return Err(err(format!(
            "mesh `{}`: face index {bad} is out of range ({} vertices)",
            m.name,
            positions.len()
        )));
    }
    Ok(Arrays {
        positions,
        normals,
        uvs,
        triangles,
    })
}

/// The mesh's colour attributes that a material reads, by its names (`""`: the mesh's
/// default one), one value per vertex; empty for a name the mesh lacks.
fn mesh_attributes(
    desc: &SceneDesc,
    m: &MeshDesc,
    names: &[String],
    vertices: usize,
) -> Result<Vec<Vec<[f32; 4]>>, SceneError> {
    if let Some((name, v)) = m.colors.layers.iter().find(|(_, v)| v.len() != vertices) {
        let msg = format!(
            "mesh `{}`: colour attribute `{name}` has {} values for {vertices} vertices",
            m.name,
            v.len()
        );
        return Err(SceneError::at(&desc.source, m.span, msg));
    }
    Ok(names
        .iter()
        .map(|n| {
            let n = if n.is_empty() {
                m.colors.default.as_deref().unwrap_or("")
            } else {
                n
            };
            m.colors
                .layers
                .iter()
                .find(|(c, _)| c == n)
                .map(|(_, v)| v.clone())
                .unwrap_or_default()
        })
        .collect())
}

type MeshArrays = (Vec<Vec3>, Vec<Vec3>, Vec<Vec2>, Vec<[u32; 3]>);

/// Reads all models of an OBJ file into one vertex-indexed mesh (tobj's single-index mode
/// splits vertices where normals or UVs differ).
fn read_obj(path: &Path) -> Result<MeshArrays, String> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _) = tobj::load_obj(path, &opts).map_err(|e| e.to_string())?;
    let (mut p, mut n, mut uv, mut tris) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let all_normals = models.iter().all(|m| m.mesh.normals.len() == m.mesh.positions.len());
    let all_uvs = models
        .iter()
        .all(|m| m.mesh.texcoords.len() / 2 == m.mesh.positions.len() / 3);
    for model in &models {
        let mesh = &model.mesh;
        let base = p.len() as u32;
        p.extend(mesh.positions.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])));
        if all_normals {
            n.extend(mesh.normals.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])));
        }
        if all_uvs {
            uv.extend(mesh.texcoords.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])));
        }
        tris.extend(
            mesh.indices
                .chunks_exact(3)
                .map(|c| [base + c[0], base + c[1], base + c[2]]),
        );
    }
    Ok((p, n, uv, tris))
}
