//! From a [`SceneDesc`] to a renderable [`Scene`]: object transforms, world-space meshes,
//! object motion (when the scene renders motion blur), the acceleration structure, and
//! validation that needs more than one line of the file.

use super::desc::{
    CameraDesc, MaterialDesc, MeshData, MeshDesc, ObjectDesc, PrimitiveKind, SceneDesc, SettingsDesc, Span,
};
use super::error::SceneError;
use super::meshes::MeshBuilder;
use crate::accel::{Accel, AccelKind, CoherentScratch, Hit, TraversalStats};
use crate::light::world::World;
use crate::light::SceneLight;
use crate::material::nodes::{CameraSpace, ObjectInfo, PathInfo, MAX_ATTRIBUTES};
use crate::material::texture::{ImageTexture, TextureCache};
use crate::material::{load_image, HitSpace, Material};
use crate::math::{Aabb, Mat3, Mat4, Motion, Ray, Region, Transform, Vec2, Vec3};
use crate::sampling::ShutterCurve;
use crate::shape::{
    Cone, Cube, Cylinder, Mesh, MeshGeometry, MeshTangents, Object, Owner, Plane, Shape, Sphere, SurfaceInteraction,
    SurfaceNeeds, TangentFrame, Torus,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Choices made when building, independent of the file.
#[derive(Clone, Copy, Debug, Default)]
pub struct BuildOptions {
    pub accel: AccelKind,
}

/// A scene ready to render: immutable and shared by all render threads.
#[derive(Clone, Debug)]
pub struct Scene {
    pub source: PathBuf,
    pub settings: SettingsDesc,
    pub cameras: Vec<CameraDesc>,
    pub lights: Vec<SceneLight>,
    /// Indexed by `Object::material` / `Mesh::material`.
    pub materials: Vec<Material>,
    /// Images the materials refer to by index.
    pub images: Vec<ImageTexture>,
    /// The light from rays that leave the scene.
    pub world: World,
    /// The files besides the scene file it read (images, OBJ meshes), as found: what a
    /// copy of the scene on another machine needs.
    pub files: Vec<PathBuf>,
    accel: Accel,
    /// Some object or mesh moves during the shutter: camera rays then draw a time.
    moving: bool,
    /// Blender's shutter curve, when motion blur is on and the curve is not flat.
    pub shutter: Option<ShutterCurve>,
    /// Per material: what shading reads of a surface record beyond its point and normals;
    /// hits on it skip computing the rest.
    needs: Vec<SurfaceNeeds>,
    /// Per object, and per mesh with its static object-to-world transform (meshes are
    /// stored in world space): what Object Info and the object-space nodes read. An
    /// object's transform, when it has one, maps its canonical shape into its Blender
    /// object's space (`object_matrix`); it moves with the shape.
    object_infos: Vec<(ObjectInfo, Option<Transform>)>,
    mesh_spaces: Vec<(ObjectInfo, Transform)>,
    /// The render camera as shading nodes read it: the scene's first camera at its own
    /// resolution, until a render sets its own ([`Scene::set_shading_camera`]).
    shading_camera: CameraSpace,
}

impl Scene {
    pub fn build(desc: &SceneDesc, options: BuildOptions) -> Result<Scene, SceneError> {
        let mut materials = Materials {
            list: Vec::new(),
            cache: TextureCache::default(),
            source: &desc.source,
        };
        let (mut objects, mut meshes) = (Vec::new(), Vec::new());
        let (mut object_infos, mut mesh_spaces) = (Vec::new(), Vec::new());
        // Objects move only when the scene renders motion blur (Blender's render setting);
        // otherwise they stay where they are at the frame.
        let blur = desc.settings.motion_blur;
        for o in desc.objects.iter().filter(|o| o.visible) {
            let material = materials
                .push(&o.material, o.holdout)
                .map_err(|e| SceneError::at(&desc.source, o.span, format!("object `{}`: {e}", o.name)))?;
            let motion = o.motion.as_deref().filter(|_| blur);
            match object_geometry(o, motion) {
                Ok(Geometry::Shape(shape, transform, motion)) => {
                    let face_uvs = o.face_uvs.filter(|_| matches!(shape, Shape::Cube(_))).map(Box::new);
                    objects.push(Object {
                        name: o.name.clone(),
                        shape,
                        transform,
                        motion,
                        material,
                        face_uvs,
                    });
                    let space = blender_object_space(o, &transform)
                        .map_err(|what| SceneError::at(&desc.source, o.span, what))?;
                    object_infos.push((o.info, space));
                }
                Ok(Geometry::Mesh(mut geometry)) => {
                    geometry.tangents = object_mesh_tangents(&geometry, &materials.list[material as usize]);
                    meshes.push(Mesh {
                        material,
                        ..Mesh::new(o.name.clone(), geometry)
                    });
                    mesh_spaces.push((o.info, Transform::IDENTITY));
                }
                Err(msg) => return Err(SceneError::at(&desc.source, o.span, msg)),
            }
        }
        entry_meshes(desc, &mut materials, &mut meshes, &mut mesh_spaces)?;
        if desc.cameras.is_empty() {
            return Err(SceneError::at(
                &desc.source,
                Span { line: 1, col: 1 },
                "the scene has no camera (a `CAMERAS 1` section with one entry is needed)".to_string(),
            ));
        }
        let shading_camera = crate::camera::Camera::new(&desc.cameras[0], None).shading_space();
        let moving = objects.iter().any(|o| o.motion.is_some()) || meshes.iter().any(Mesh::moves);
        let accel = Accel::build(objects, meshes, options.accel);
        Ok(Scene {
            world: scene_world(desc, &mut materials, shading_camera)?,
            files: files_read(desc, &materials.cache),
            source: desc.source.clone(),
            settings: desc.settings.clone(),
            cameras: scene_cameras(desc),
            lights: desc.lights.iter().map(SceneLight::from_desc).collect(),
            needs: materials.list.iter().map(Material::surface_needs).collect(),
            object_infos,
            mesh_spaces,
            shading_camera,
            materials: materials.list,
            images: materials.cache.images,
            accel,
            moving,
            shutter: desc
                .settings
                .shutter_curve
                .as_deref()
                .filter(|_| blur)
                .and_then(ShutterCurve::new),
        })
    }

    /// Whether a camera ray may meet a holdout (a Holdout shader or a holdout object): the
    /// film then has an alpha channel.
    pub fn has_holdout(&self) -> bool {
        self.materials.iter().any(Material::may_hold_out)
    }

    /// Whether anything moves during the shutter (motion blur on and an object with motion).
    /// A static scene draws no ray times, so its images do not change with motion support.
    pub fn has_motion(&self) -> bool {
        self.moving
    }

    pub fn accel(&self) -> &Accel {
        &self.accel
    }

    /// The analytic objects (owned by the accelerator, whose primitives refer to them).
    pub fn objects(&self) -> &[Object] {
        self.accel.objects()
    }

    /// The meshes (owned by the accelerator, as the objects).
    pub fn meshes(&self) -> &[Mesh] {
        self.accel.meshes()
    }

    /// Number of triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes().iter().map(|m| m.geometry.triangles.len()).sum()
    }

    /// The camera called `name`, or the first one.
    pub fn camera(&self, name: Option<&str>) -> Option<&CameraDesc> {
        match name {
            Some(n) => self.cameras.iter().find(|c| c.name == n),
            None => self.cameras.first(),
        }
    }

    /// The world as one colour (its mean radiance when it varies over directions), for
    /// what reads it so: Whitted's ambient term, the normals view's background.
    pub fn background(&self) -> Vec3 {
        self.world.average(&self.images, self.shading_camera)
    }

    /// The world's radiance along the unit direction `dir` for a ray of kind `path`.
    #[inline]
    pub fn world_radiance(&self, dir: Vec3, path: PathInfo) -> Vec3 {
        self.world.radiance(dir, path, &self.images, self.shading_camera)
    }

    /// The world's radiance along `dir` as next-event estimation reads it.
    #[inline]
    pub fn world_light(&self, dir: Vec3) -> Vec3 {
        self.world
            .eval(dir, PathInfo::default(), &self.images, self.shading_camera)
    }

    #[inline]
    pub fn intersect(&self, ray: &Ray, stats: &mut TraversalStats) -> Option<Hit> {
        self.accel.intersect(ray, stats)
    }

    /// Whether a region of space may hold part of an object (see [`Accel::may_meet`]).
    pub fn may_meet(&self, region: &impl Region) -> bool {
        self.accel.may_meet(region)
    }

    /// The bounds of every object and mesh (empty without an acceleration tree).
    pub fn bounds(&self) -> Aabb {
        self.accel.bounds()
    }

    /// The closest hits of `rays` into `hits` (cleared first), for rays that mostly meet
    /// the same objects, such as the camera rays of a tile: they are culled together.
    pub fn intersect_coherent(
        &self,
        rays: &[Ray],
        hits: &mut Vec<Option<Hit>>,
        scratch: &mut CoherentScratch,
        stats: &mut TraversalStats,
    ) {
        self.accel.intersect_coherent(rays, hits, scratch, stats)
    }

    /// Whether anything blocks each of `rays` (`blocked[i]` for `rays[i]`), for rays that
    /// go the same way, such as a tile's shadow rays towards one light.
    pub fn occluded_coherent(
        &self,
        rays: &[Ray],
        blocked: &mut Vec<bool>,
        scratch: &mut CoherentScratch,
        stats: &mut TraversalStats,
    ) {
        self.accel.occluded_coherent(rays, blocked, scratch, stats)
    }

    #[inline]
    pub fn occluded(&self, ray: &Ray, stats: &mut TraversalStats) -> bool {
        self.accel.occluded(ray, stats)
    }

    /// The unit shading normal of a hit, on the side the ray came from.
    #[inline]
    pub fn facing_normal(&self, ray: &Ray, hit: Hit) -> Vec3 {
        let n = self.accel.shading_normal(ray, hit);
        if n.dot(ray.dir) > 0.0 {
            -n
        } else {
            n
        }
    }

    #[inline]
    pub fn surface(&self, ray: &Ray, hit: Hit) -> SurfaceInteraction {
        let mut si = SurfaceInteraction::EMPTY;
        self.surface_into(ray, hit, &mut si);
        si
    }

    /// [`Scene::surface`] written to `out`, for loops that fill a buffer of records.
    #[inline(always)]
    pub fn surface_into(&self, ray: &Ray, hit: Hit, out: &mut SurfaceInteraction) {
        self.accel.surface_for(ray, hit, &self.needs, out)
    }

    /// [`Accel::plain_point`](crate::accel::Accel::plain_point): the point, unit outward
    /// normal and material of the commonest hits, `None` for those that need a full record.
    #[inline(always)]
    pub fn plain_point(&self, ray: &Ray, hit: Hit) -> Option<(Vec3, Vec3, u32)> {
        self.accel.plain_point(ray, hit, &self.needs)
    }

    /// World point `p` of the hit's surface in its object's space with that object's bounds
    /// (for Object and Generated texture coordinates; `p` is the hit point or one beside it,
    /// for a Bump node), at the hit's time for a moving object. A mesh's object space is its
    /// `matrix`'s, as Blender's (its bounds are the object-space vertices').
    pub fn object_space(&self, si: &SurfaceInteraction, p: Vec3) -> (Vec3, Vec3, Vec3) {
        match si.owner {
            Owner::Object(i) => {
                let o = &self.objects()[i as usize];
                let b = o.shape.bounds();
                let p = o.transform_at(si.time).point_to_object(p);
                match &self.object_infos[i as usize].1 {
                    None => (p, b.min, b.max),
                    Some(space) => {
                        let b = space.bounds_to_world(b);
                        // A flat shape (a plane) is flat in object space too: its rounding
                        // must not become a sliver that Generated divides by.
                        let flat = b.extent().cmple(Vec3::splat(1e-6 * b.extent().max_element()));
                        let c = b.centroid();
                        let (lo, hi) = (Vec3::select(flat, c, b.min), Vec3::select(flat, c, b.max));
                        (space.point_to_world(p), lo, hi)
                    }
                }
            }
            Owner::Mesh { mesh, .. } => {
                let m = &self.meshes()[mesh as usize];
                let b = m.geometry.bounds;
                let p = match &m.placement {
                    Some(placed) if placed.motion.is_some() => placed.to_object_at(si.time).transform_point3(p),
                    _ => self.mesh_spaces[mesh as usize].1.point_to_object(p),
                };
                (p, b.min, b.max)
            }
        }
    }

    /// The object-to-world transform of the hit's object at the hit's time.
    pub fn object_transform(&self, si: &SurfaceInteraction) -> Transform {
        match si.owner {
            Owner::Object(i) => {
                let shape = self.objects()[i as usize].transform_at(si.time);
                match &self.object_infos[i as usize].1 {
                    None => shape.into_owned(),
                    // Object to world: out of object space to the canonical shape, then out.
                    Some(space) => Transform::from_matrix(shape.to_world * space.to_object).unwrap_or(*shape),
                }
            }
            Owner::Mesh { mesh, .. } => match &self.meshes()[mesh as usize].placement {
                Some(placed) if placed.motion.is_some() => placed.transform_at(si.time),
                _ => self.mesh_spaces[mesh as usize].1,
            },
        }
    }

    /// The render camera for shading nodes (set by the render, which knows which camera
    /// and resolution it renders).
    pub fn set_shading_camera(&mut self, camera: CameraSpace) {
        self.shading_camera = camera;
    }

    /// The camera that shading reads ([`Scene::set_shading_camera`]).
    pub fn camera_space(&self) -> &CameraSpace {
        &self.shading_camera
    }

    /// World normal `n` at hit `si` in the space [`Scene::object_space`] maps points to
    /// (normals go by the inverse transpose of the linear part of its inverse: the transpose
    /// of the object-to-world one), unit: Cycles' `object_inverse_normal_transform`.
    pub fn object_normal(&self, si: &SurfaceInteraction, n: Vec3) -> Vec3 {
        let to_world = self.object_transform(si).to_world;
        (Mat3::from_mat4(to_world).transpose() * n).normalize_or(n)
    }

    /// What shading reads of the object of hit `si` (see [`HitSpace`]).
    pub fn hit_space<'s>(&'s self, si: &'s SurfaceInteraction) -> SceneHit<'s> {
        SceneHit { scene: self, si }
    }

    /// What a Normal Map reads at the hit: the tangent-space frame (a mesh's MikkTSpace
    /// tangents, `None` for a mesh without UVs; an analytic object's ∂p/∂u made orthogonal
    /// to its normal, with the bitangent `cross(normal, tangent)`), and the object's
    /// normal-to-world matrix (for object-space maps).
    pub fn tangent_frame(&self, si: &SurfaceInteraction) -> (Option<TangentFrame>, Mat3) {
        match si.owner {
            Owner::Object(_) => {
                let n = si.ns;
                let frame =
                    (si.dpdu - n * n.dot(si.dpdu))
                        .try_normalize()
                        .map(|t| TangentFrame { t, b: n.cross(t), n });
                (frame, self.object_transform(si).normal)
            }
            Owner::Mesh { mesh, triangle } => {
                let m = &self.meshes()[mesh as usize];
                let placement = m.transform_at(si.time);
                let Some(t) = m.geometry.tangents.as_ref() else {
                    return (None, Mat3::IDENTITY);
                };
                let frame = t.frame(&m.geometry, triangle as usize, si.p, placement.as_ref());
                (frame, placement.map_or(t.normal_to_world, |xf| xf.normal))
            }
        }
    }

    /// The name of the object or mesh a hit belongs to.
    pub fn owner_name(&self, owner: Owner) -> &str {
        match owner {
            Owner::Object(i) => &self.objects()[i as usize].name,
            Owner::Mesh { mesh, .. } => &self.meshes()[mesh as usize].name,
        }
    }
}

/// A hit of a scene, for what shading reads of its object.
pub struct SceneHit<'s> {
    scene: &'s Scene,
    si: &'s SurfaceInteraction,
}

impl HitSpace for SceneHit<'_> {
    fn object_point(&self, p: Vec3) -> (Vec3, Vec3, Vec3) {
        self.scene.object_space(self.si, p)
    }
    fn tangents(&self) -> (Option<TangentFrame>, Mat3) {
        self.scene.tangent_frame(self.si)
    }
    fn attributes(&self, out: &mut [[f32; 4]; MAX_ATTRIBUTES]) {
        if let Owner::Mesh { mesh, triangle } = self.si.owner {
            let m = &self.scene.meshes()[mesh as usize];
            let placement = m.transform_at(self.si.time);
            m.geometry
                .attributes_at(triangle as usize, self.si.p, placement.as_ref(), out);
        }
    }
    fn object_info(&self) -> ObjectInfo {
        match self.si.owner {
            Owner::Object(i) => self.scene.object_infos[i as usize].0,
            Owner::Mesh { mesh, .. } => self.scene.mesh_spaces[mesh as usize].0,
        }
    }
    fn object_transform(&self) -> Transform {
        self.scene.object_transform(self.si)
    }
    fn camera(&self) -> CameraSpace {
        self.scene.shading_camera
    }
    fn parametric(&self) -> Vec3 {
        let Owner::Mesh { mesh, triangle } = self.si.owner else {
            return Vec3::ZERO;
        };
        let m = &self.scene.meshes()[mesh as usize];
        let placement = m.transform_at(self.si.time);
        let (u, v) = m
            .geometry
            .barycentrics_at(triangle as usize, self.si.p, placement.as_ref());
        Vec3::new(1.0 - u - v, u, 0.0)
    }
    fn object_normal(&self, n: Vec3) -> Vec3 {
        self.scene.object_normal(self.si, n)
    }
}

/// The map from an analytic object's canonical shape, placed by `transform` at the frame,
/// into its Blender object's space (`object_matrix`), when the file gives that object.
fn blender_object_space(o: &ObjectDesc, transform: &Transform) -> Result<Option<Transform>, String> {
    match o.object_matrix {
        None => Ok(None),
        Some(m) if m.determinant().abs() > 0.0 => Ok(Transform::from_matrix(m.inverse() * transform.to_world).ok()),
        Some(_) => Err(format!("object `{}`: expected an invertible `object_matrix`", o.name)),
    }
}

/// Adds the visible MESHES entries to `meshes`, with what Object Info reads of each and its
/// static object-to-world transform to `spaces`.
fn entry_meshes(
    desc: &SceneDesc,
    materials: &mut Materials,
    meshes: &mut Vec<Mesh>,
    spaces: &mut Vec<(ObjectInfo, Transform)>,
) -> Result<(), SceneError> {
    let blur = desc.settings.motion_blur;
    let mut builder = MeshBuilder::new(desc);
    // Instances with their source's material share its compiled material.
    let mut source_material: HashMap<usize, (usize, u32)> = HashMap::new();
    for (i, m) in desc.meshes.iter().enumerate().filter(|(_, m)| m.visible) {
        let src = builder.source(i);
        let same = |&(j, _): &(usize, u32)| {
            let other: &MeshDesc = &desc.meshes[j];
            other.material == m.material && other.holdout == m.holdout
        };
        let material = match source_material.get(&src).filter(|k| same(k)) {
            Some(&(_, index)) => index,
            None => {
                let index = materials
                    .push(&m.material, m.holdout)
                    .map_err(|e| SceneError::at(&desc.source, m.span, format!("mesh `{}`: {e}", m.name)))?;
                source_material.entry(src).or_insert((i, index));
                index
            }
        };
        let motion = m.motion.as_deref().filter(|_| blur);
        meshes.push(builder.mesh(i, motion, &materials.list[material as usize], material)?);
        // A singular matrix flattens the mesh: its object space is then the world's.
        spaces.push((m.info, Transform::from_matrix(m.matrix).unwrap_or_default()));
    }
    Ok(())
}

/// The images loaded and the OBJ files named: [`Scene::files`].
fn files_read(desc: &SceneDesc, cache: &TextureCache) -> Vec<PathBuf> {
    let mut files = cache.files();
    for m in &desc.meshes {
        if let MeshData::Obj { path } = &m.data {
            files.extend(resolve_path(&desc.source, path).ok().filter(|f| !files.contains(f)));
        }
    }
    files
}

/// The materials being built, with the images they load.
struct Materials<'a> {
    list: Vec<Material>,
    cache: TextureCache,
    source: &'a Path,
}

impl Materials<'_> {
    /// The material of an entry (each has its own), with the entry's holdout flag.
    fn push(&mut self, d: &MaterialDesc, holdout: bool) -> Result<u32, String> {
        let (cache, source) = (&mut self.cache, self.source);
        let mut m = Material::from_desc(d, |path, params| load_image(cache, source, path, params))?;
        m.object_holdout = holdout;
        self.list.push(m);
        Ok((self.list.len() - 1) as u32)
    }
}

/// The scene's world, its graph's images loaded with the materials' and its importance map
/// built; an error in its graph is reported at the graph's first line.
fn scene_world(desc: &SceneDesc, materials: &mut Materials, camera: CameraSpace) -> Result<World, SceneError> {
    let (cache, source) = (&mut materials.cache, materials.source);
    let mut world = World::new(&desc.settings, &mut |path: &str, params| {
        load_image(cache, source, path, params)
    })
    .map_err(|e| {
        let at = desc
            .settings
            .world
            .nodes
            .first()
            .map_or(Span { line: 1, col: 1 }, |l| l.span);
        SceneError::at(&desc.source, at, format!("world_nodes: {e}"))
    })?;
    world.prepare(&materials.cache.images, camera);
    Ok(world)
}

/// The scene's cameras: they move only when the scene renders motion blur, as objects.
fn scene_cameras(desc: &SceneDesc) -> Vec<CameraDesc> {
    let blur = desc.settings.motion_blur;
    let still = |c: &CameraDesc| CameraDesc {
        motion: c.motion.clone().filter(|_| blur),
        ..c.clone()
    };
    desc.cameras.iter().map(still).collect()
}

enum Geometry {
    /// A shape, its static transform (at the frame) and its motion over the shutter.
    Shape(Shape, Transform, Option<Box<Motion>>),
    /// A plane whose corners are no parallelogram: two world-space triangles.
    Mesh(MeshGeometry),
}

/// Checks a shutter matrix: finite (a zero scale is allowed, the object then has no size
/// at that end of the shutter).
fn shutter_matrix(name: &str, key: &str, m: Mat4) -> Result<Mat4, String> {
    if m.is_finite() {
        Ok(m)
    } else {
        Err(format!("{name}: `{key}` has a non-finite entry"))
    }
}

/// The motion of an entry with `matrix_t0`, `matrix_steps`, `matrix_t1`; `None` when they
/// are all equal.
pub(super) fn shutter_motion(name: &str, steps: &[Mat4]) -> Result<Option<Motion>, String> {
    let last = steps.len() - 1;
    let checked = steps
        .iter()
        .enumerate()
        .map(|(i, &m)| {
            let key = match i {
                0 => "matrix_t0",
                i if i == last => "matrix_t1",
                _ => "matrix_steps",
            };
            shutter_matrix(name, key, m)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Motion::from_steps(&checked))
}

/// `motion`: the shutter matrices when the object moves (motion blur on). They map the
/// canonical shape to world like `matrix` (for a plane, the square [−1, 1]² at z = 0);
/// equal matrices leave the object static there.
fn object_geometry(o: &ObjectDesc, motion: Option<&[Mat4]>) -> Result<Geometry, String> {
    let singular = |e| format!("object `{}`: {e}", o.name);
    if let Some(steps) = motion {
        let name = format!("object `{}`", o.name);
        let m0 = steps[0];
        let Some(moving) = shutter_motion(&name, steps)? else {
            // Not moving during the shutter: static where it is then.
            let mut still = o.clone();
            still.matrix = Some(m0);
            still.kind = match o.kind {
                PrimitiveKind::Plane { .. } => {
                    let c = |x: f32, y: f32| m0.transform_point3(Vec3::new(x, y, 0.0));
                    PrimitiveKind::Plane {
                        corners: [c(-1.0, -1.0), c(1.0, -1.0), c(-1.0, 1.0), c(1.0, 1.0)],
                    }
                }
                k => k,
            };
            return object_geometry(&still, None);
        };
        let (shape, frame) = match object_geometry(o, None)? {
            Geometry::Shape(shape, frame, _) => (shape, frame),
            // A plane whose corners are not a parallelogram: moving, it is the square
            // the matrices place.
            Geometry::Mesh(_) => (
                Shape::Plane(Plane),
                Transform::from_matrix(moving.matrix_at(0.5)).unwrap_or_default(),
            ),
        };
        return Ok(Geometry::Shape(shape, frame, Some(Box::new(moving))));
    }
    let transform = || match o.matrix {
        Some(m) => Transform::from_matrix(m).map_err(singular),
        None => Transform::from_trs(o.location, o.rotation, o.scale).map_err(singular),
    };
    let positive = |what: &str, v: f32| {
        if v > 0.0 {
            Ok(v)
        } else {
            Err(format!("object `{}`: {what} must be positive, found {v}", o.name))
        }
    };
    let shape = match o.kind {
        PrimitiveKind::Sphere => Shape::Sphere(Sphere),
        PrimitiveKind::Cube => Shape::Cube(Cube),
        PrimitiveKind::Plane { corners } => return plane_geometry(&o.name, corners),
        PrimitiveKind::Torus {
            major_radius,
            minor_radius,
        } => Shape::Torus(Torus::new(
            positive("major_radius", major_radius)?,
            positive("minor_radius", minor_radius)?,
        )),
        PrimitiveKind::Cylinder { radius, depth } => {
            Shape::Cylinder(Cylinder::new(positive("radius", radius)?, positive("depth", depth)?))
        }
        PrimitiveKind::Cone { radius, depth } => {
            Shape::Cone(Cone::new(positive("radius", radius)?, positive("depth", depth)?))
        }
    };
    Ok(Geometry::Shape(shape, transform()?, None))
}

/// A plane's four corners in Blender's vertex order (−1,−1), (1,−1), (−1,1), (1,1) map the
/// canonical square onto a parallelogram. Corners given in cyclic order are accepted too;
/// any other quadrilateral becomes two triangles with the same corner UVs.
fn plane_geometry(name: &str, c: [Vec3; 4]) -> Result<Geometry, String> {
    let size = (c[1] - c[0]).length().max((c[2] - c[0]).length()).max(1e-30);
    let tol = 1e-4 * size;
    let blender_order = if (c[1] + c[2] - c[0] - c[3]).length() <= tol {
        Some([c[0], c[1], c[2]])
    } else if (c[1] + c[3] - c[0] - c[2]).length() <= tol {
        Some([c[0], c[1], c[3]])
    } else {
        None
    };
    if let Some([p0, p1, p2]) = blender_order {
        let (x, y) = (0.5 * (p1 - p0), 0.5 * (p2 - p0));
        let z = x.cross(y);
        if z.length() <= 1e-12 * size * size {
            return Err(format!("plane `{name}`: the corners are collinear"));
        }
        let m = Mat4::from_cols(
            x.extend(0.0),
            y.extend(0.0),
            z.normalize().extend(0.0),
            (0.5 * (p1 + p2)).extend(1.0),
        );
        let t = Transform::from_matrix(m).map_err(|e| format!("plane `{name}`: {e}"))?;
        return Ok(Geometry::Shape(Shape::Plane(Plane), t, None));
    }
    Ok(Geometry::Mesh(MeshGeometry {
        positions: c.to_vec(),
        uvs: vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
        ],
        triangles: vec![[0, 1, 3], [0, 3, 2]],
        bounds: crate::math::Aabb::from_points(&c),
        ..Default::default()
    }))
}

/// The tangents of an object that became a mesh (a plane given by its corners), from its
/// world triangles, when its material has a Normal Map.
fn object_mesh_tangents(mesh: &MeshGeometry, material: &Material) -> Option<Box<MeshTangents>> {
    let (p, n, uv, t) = (&mesh.positions, &mesh.normals, &mesh.uvs, &mesh.triangles);
    (material.point_needs().tangents).then(|| Box::new(MeshTangents::compute(p, n, uv, t, Mat3::IDENTITY)))
}

/// Finds a file named in a scene: as written (relative to the scene file's directory), then
/// by its file name next to the scene file (Blender exports often carry absolute paths from
/// another machine, possibly with Windows separators). Returns the places tried on failure.
pub fn resolve_path(scene_file: &Path, written: &str) -> Result<PathBuf, Vec<PathBuf>> {
    let dir = scene_file.parent().unwrap_or(Path::new("."));
    let as_written = dir.join(written);
    if as_written.is_file() {
        return Ok(as_written);
    }
    let mut tried = vec![as_written];
    if let Some(name) = written.rsplit(['/', '\\']).next().filter(|n| !n.is_empty()) {
        let beside = dir.join(name);
        if beside.is_file() {
            return Ok(beside);
        }
        if !tried.contains(&beside) {
            tried.push(beside);
        }
    }
    Err(tried)
}

/// Message for a file that could not be found: what, as written, and where we looked.
pub fn not_found(what: &str, written: &str, tried: &[PathBuf]) -> String {
    let places: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
    format!("{what} `{written}` not found (looked in: {})", places.join(", "))
}
