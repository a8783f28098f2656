//! The scene description: plain data exactly as the file states it, with the location of
//! every object so later stages can still point at the file. Parsing produces it
//! (`parse`), building turns it into a renderable [`crate::scene::Scene`].
//!
//! Units are Blender's: metres, radians, watts, millimetres for lens and sensor.

use glam::{Mat4, Vec3};
use std::path::PathBuf;

/// A position in a scene file, 1-based.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
pub struct Span {
    pub line: u32,
    pub col: u32,
}

/// Which dialect a file is written in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dialect {
    /// Files without a `FORMAT` line: the original program's exporter.
    Seed,
    /// `FORMAT raytracer N`: our exporter.
    Raytracer(u32),
}

#[derive(Clone, Debug)]
pub struct SceneDesc {
    /// The file the scene came from; relative texture and mesh paths resolve against its
    /// directory.
    pub source: PathBuf,
    pub dialect: Dialect,
    pub settings: SettingsDesc,
    pub cameras: Vec<CameraDesc>,
    pub lights: Vec<LightDesc>,
    pub objects: Vec<ObjectDesc>,
    pub meshes: Vec<MeshDesc>,
}

/// `SCENE_SETTINGS`: world and render settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingsDesc {
    pub background_color: Vec3,
    pub background_strength: f32,
    pub ambient_light: Vec3,
    pub frame_current: i32,
    pub frame_start: i32,
    pub frame_end: i32,
    pub fps: f32,
    pub max_bounces: u32,
    pub diffuse_bounces: u32,
    pub glossy_bounces: u32,
    pub transmission_bounces: u32,
    /// Keys the renderer does not interpret yet but keeps (name, numbers or words).
    pub extra: Vec<(String, Vec<String>)>,
}

impl Default for SettingsDesc {
    fn default() -> Self {
        // Blender 5.0's defaults for a new scene.
        SettingsDesc {
            background_color: Vec3::splat(0.050876),
            background_strength: 1.0,
            ambient_light: Vec3::ZERO,
            frame_current: 1,
            frame_start: 1,
            frame_end: 250,
            fps: 24.0,
            max_bounces: 12,
            diffuse_bounces: 4,
            glossy_bounces: 4,
            transmission_bounces: 12,
            extra: Vec::new(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorFit {
    Auto,
    Horizontal,
    Vertical,
}

/// One entry of `CAMERAS`.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraDesc {
    pub span: Span,
    pub name: String,
    pub location: Vec3,
    /// Unit viewing direction in world space.
    pub gaze: Vec3,
    /// Unit up direction in world space (perpendicular to `gaze`).
    pub up: Vec3,
    /// Focal length, mm.
    pub focal_mm: f32,
    /// Sensor width and height, mm.
    pub sensor_mm: (f32, f32),
    pub sensor_fit: SensorFit,
    /// Lens shift in units of the fitted sensor dimension.
    pub shift: (f32, f32),
    pub resolution: (u32, u32),
    pub clip_start: f32,
    pub clip_end: f32,
    pub dof_enabled: bool,
    pub focus_distance: f32,
    pub aperture_fstop: f32,
    pub aperture_blades: u32,
    /// `PERSP` for the seed's files; kept for `ORTHO`/`PANO` which are refused at build.
    pub camera_type: String,
}

#[derive(Clone, Debug, PartialEq)]
pub enum LightKind {
    Point,
    Sun,
    /// Full cone angle (radians) and blend in [0, 1].
    Spot { size: f32, blend: f32 },
    /// Shape and size (x, y) in metres.
    Area { shape: AreaShape, size: (f32, f32) },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AreaShape {
    Square,
    Rectangle,
    Disk,
    Ellipse,
}

/// One entry of `LIGHTS`.
#[derive(Clone, Debug, PartialEq)]
pub struct LightDesc {
    pub span: Span,
    pub name: String,
    pub kind: LightKind,
    pub location: Vec3,
    /// Unit direction the light points to (sun, spot, area: local −Z in world space).
    pub direction: Vec3,
    /// Blender's power: watts for point/spot/area, W/m² (strength) for sun.
    pub power: f32,
    pub color: Vec3,
    pub cast_shadows: bool,
    /// Point/spot radius or sun angle (radians), Blender's `shadow_soft_size`/`angle`.
    pub soft_size: f32,
    /// Full object matrix when the file gives one (area light orientation).
    pub matrix: Option<Mat4>,
}

/// The material keys every object section accepts (`material_*`).
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialDesc {
    pub diffuse: Vec3,
    pub specular: Vec3,
    pub ambient: Vec3,
    pub shininess: f32,
    pub glossiness: f32,
    pub reflectivity: f32,
    pub transparency: f32,
    pub refractive_index: f32,
    pub texture: Option<String>,
    pub bump_map: Option<String>,
    pub bump_strength: f32,
    pub emission: Vec3,
    pub emission_strength: f32,
    /// `material_*` keys of our exporter that no stage interprets yet.
    pub extra: Vec<(String, Vec<String>)>,
}

impl Default for MaterialDesc {
    fn default() -> Self {
        MaterialDesc {
            diffuse: Vec3::splat(0.8),
            specular: Vec3::ONE,
            ambient: Vec3::ZERO,
            shininess: 32.0,
            glossiness: 0.0,
            reflectivity: 0.0,
            transparency: 0.0,
            refractive_index: 1.0,
            texture: None,
            bump_map: None,
            bump_strength: 0.0,
            emission: Vec3::ZERO,
            emission_strength: 0.0,
            extra: Vec::new(),
        }
    }
}

/// The analytic primitives, with their object-space parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PrimitiveKind {
    /// Unit sphere; `scale` gives the semi-axes.
    Sphere,
    /// The cube [-1, 1]³; `scale` gives half the size per axis.
    Cube,
    /// A parallelogram given by four world-space corners in Blender's vertex order.
    Plane { corners: [Vec3; 4] },
    Torus { major_radius: f32, minor_radius: f32 },
    Cylinder { radius: f32, depth: f32 },
    /// Base of `radius` at z = −depth/2, apex at z = +depth/2.
    Cone { radius: f32, depth: f32 },
}

/// One object of `SPHERES`, `CUBES`, `PLANES`, `TORUSES`, `CYLINDERS` or `CONES`.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectDesc {
    pub span: Span,
    pub name: String,
    pub kind: PrimitiveKind,
    pub location: Vec3,
    /// Blender XYZ Euler, radians.
    pub rotation: Vec3,
    pub scale: Vec3,
    /// The full world matrix when the file gives one; overrides location/rotation/scale.
    pub matrix: Option<Mat4>,
    pub visible: bool,
    pub material: MaterialDesc,
    /// World matrices at shutter open and close (`motion_blur 1`).
    pub motion: Option<(Mat4, Mat4)>,
}

/// One entry of `MESHES`.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshDesc {
    pub span: Span,
    pub name: String,
    pub data: MeshData,
    /// Object-to-world matrix applied to the vertices (identity when absent).
    pub matrix: Mat4,
    pub visible: bool,
    pub material: MaterialDesc,
    pub motion: Option<(Mat4, Mat4)>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum MeshData {
    Inline {
        positions: Vec<Vec3>,
        /// Per-vertex normals (same length as positions) or empty for flat shading.
        normals: Vec<Vec3>,
        /// Per-vertex UVs or empty.
        uvs: Vec<glam::Vec2>,
        /// Triangles as vertex indices (already validated against `positions`).
        triangles: Vec<[u32; 3]>,
    },
    /// A Wavefront OBJ file, path as written in the scene file.
    Obj { path: String },
}
