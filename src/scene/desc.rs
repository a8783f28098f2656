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
    pub transparent_bounces: u32,
    /// View transform as written (`AgX`, `Standard`, `Filmic`, `Raw`, …); `None` when the
    /// file does not say (the renderer then uses AgX, Blender's default).
    pub view_transform: Option<String>,
    /// View look as written (`None` for Blender's "None" look is kept as `Some("None")`).
    pub look: Option<String>,
    /// Blender's display device (`sRGB`, `Display P3`, `Rec.1886`, …); `None`: sRGB.
    pub display_device: Option<String>,
    /// The OCIO config of the Blender that exported the scene (views other than AgX,
    /// Standard and Raw are read from it unless `$OCIO` names another).
    pub ocio_config: Option<String>,
    /// View exposure in stops.
    pub exposure: f32,
    /// Display gamma.
    pub gamma: f32,
    /// Samples per pixel (Cycles' Render > Samples); `None` when the file does not say.
    pub samples: Option<u32>,
    /// The integrator the file asks for (`path`, `whitted`, `normals`: the engine settings
    /// of the Blender add-on), the default of `render --integrator`.
    pub integrator: Option<String>,
    /// Worker threads the file asks for (0: all cores), the default of `render --threads`.
    pub threads: u32,
    /// Cycles sample clamps; 0 disables a clamp.
    pub clamp_direct: f32,
    pub clamp_indirect: f32,
    /// Pixel filter width in pixels (Blackman–Harris).
    pub filter_width: f32,
    /// Cycles "Filter Glossy".
    pub blur_glossy: f32,
    pub caustics_reflective: bool,
    pub caustics_refractive: bool,
    /// Render motion blur.
    pub motion_blur: bool,
    /// Shutter length in frames.
    pub motion_blur_shutter: f32,
    /// Cycles film exposure, a linear multiplier.
    pub film_exposure: f32,
    /// Blender's `render.dither_intensity`: noise added before 8-bit quantisation.
    pub dither: f32,
    /// Blender's shutter curve: the shutter's openness at evenly spaced times from open to
    /// close (`None`: fully open throughout).
    pub shutter_curve: Option<Vec<f32>>,
    /// Film > Transparent: camera rays that meet nothing leave the pixel transparent.
    pub film_transparent: bool,
    /// Film > Transparent Glass (not rendered yet; reported).
    pub film_transparent_glass: bool,
    /// Render region as Blender's border: `[min_x, min_y, max_x, max_y]` in fractions of
    /// the frame, y from the bottom; `None`: the whole frame.
    pub render_region: Option<[f32; 4]>,
    /// Output only the region (Blender's "Crop to Render Region").
    pub crop_to_region: bool,
    /// Cycles' seed, and whether it changes with the frame.
    pub seed: Option<u64>,
    pub animated_seed: bool,
    /// Cycles' time limit in seconds (0: none).
    pub time_limit: f32,
    /// Cycles' adaptive sampling: on, its Noise Threshold and Min Samples (0: automatic).
    pub adaptive_sampling: bool,
    pub adaptive_threshold: f32,
    pub adaptive_min_samples: u32,
    /// Render > Sampling > Denoise and its settings (`denoising*` keys).
    pub denoising: DenoiseDesc,
    /// Cycles' pixel filter: `BLACKMAN_HARRIS` (rendered), `GAUSSIAN` or `BOX` (reported).
    pub pixel_filter_type: Option<String>,
    /// The world's shader graph, visibility and sampling (`world_*` keys).
    pub world: WorldDesc,
    /// Keys the renderer does not interpret yet but keeps (name, numbers or words).
    pub extra: Vec<(String, Vec<String>)>,
}

/// The world as Blender's World datablock gives it: a shader graph evaluated per direction
/// (absent: `background_color` × `background_strength` everywhere), which rays see it, and
/// how next-event estimation samples it.
#[derive(Clone, Debug, PartialEq)]
pub struct WorldDesc {
    /// `world_nodes`: the graph, whose Output's `surface` is the world's shader.
    pub nodes: Vec<NodeLine>,
    /// Ray visibility (World > Settings > Ray Visibility): a ray of a hidden kind that
    /// leaves the scene meets black.
    pub camera: bool,
    pub diffuse: bool,
    pub glossy: bool,
    pub transmission: bool,
    pub sampling: WorldSampling,
}

impl Default for WorldDesc {
    fn default() -> Self {
        WorldDesc {
            nodes: Vec::new(),
            camera: true,
            diffuse: true,
            glossy: true,
            transmission: true,
            sampling: WorldSampling::Automatic,
        }
    }
}

/// Render > Sampling > Denoise, as Cycles' Open Image Denoise runs it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DenoiseDesc {
    /// `denoising`: denoise the final image.
    pub enabled: bool,
    /// `denoising_input_passes`: the guide passes the denoiser reads beside the colour.
    pub guides: DenoiseGuides,
    /// `denoising_prefilter`: how the guide passes' own noise is treated.
    pub prefilter: DenoisePrefilter,
    /// `denoising_quality`.
    pub quality: DenoiseQuality,
}

impl DenoiseDesc {
    /// The settings from Blender's names of guides, prefilter and quality (`None` or an
    /// unknown name: Blender's default); `enabled` stays false.
    pub fn from_names(guides: Option<&str>, prefilter: Option<&str>, quality: Option<&str>) -> DenoiseDesc {
        let d = DenoiseDesc::default();
        DenoiseDesc {
            enabled: false,
            guides: match guides {
                Some("RGB") => DenoiseGuides::None,
                Some("RGB_ALBEDO") => DenoiseGuides::Albedo,
                _ => d.guides,
            },
            prefilter: match prefilter {
                Some("NONE") => DenoisePrefilter::None,
                Some("FAST") => DenoisePrefilter::Fast,
                _ => d.prefilter,
            },
            quality: match quality {
                Some("BALANCED") => DenoiseQuality::Balanced,
                Some("FAST") => DenoiseQuality::Fast,
                _ => d.quality,
            },
        }
    }

    /// Blender's names of the guides, prefilter and quality, as [`DenoiseDesc::from_names`]
    /// reads them.
    pub fn names(&self) -> [&'static str; 3] {
        [
            match self.guides {
                DenoiseGuides::None => "RGB",
                DenoiseGuides::Albedo => "RGB_ALBEDO",
                DenoiseGuides::AlbedoNormal => "RGB_ALBEDO_NORMAL",
            },
            match self.prefilter {
                DenoisePrefilter::None => "NONE",
                DenoisePrefilter::Fast => "FAST",
                DenoisePrefilter::Accurate => "ACCURATE",
            },
            match self.quality {
                DenoiseQuality::High => "HIGH",
                DenoiseQuality::Balanced => "BALANCED",
                DenoiseQuality::Fast => "FAST",
            },
        ]
    }
}

/// Cycles' Denoise > Passes (`RGB`, `RGB_ALBEDO`, `RGB_ALBEDO_NORMAL`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DenoiseGuides {
    None,
    Albedo,
    #[default]
    AlbedoNormal,
}

/// Cycles' Denoise > Prefilter (`NONE`, `FAST`, `ACCURATE`): the guides are taken as noise
/// free, given to the denoiser as noisy, or denoised first on their own.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DenoisePrefilter {
    None,
    Fast,
    #[default]
    Accurate,
}

/// Cycles' Denoise > Quality (`HIGH`, `BALANCED`, `FAST`), Open Image Denoise's own.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DenoiseQuality {
    #[default]
    High,
    Balanced,
    Fast,
}

/// Cycles' World > Settings > Sampling: how the world is sampled as a light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorldSampling {
    /// An importance map as large as the biggest environment image (1024 × 512 without one).
    Automatic,
    /// An importance map `resolution` wide and half as high.
    Manual(u32),
    /// Not sampled as a light: only rays that leave the scene find it.
    None,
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
            transparent_bounces: 8,
            world: WorldDesc::default(),
            view_transform: None,
            look: None,
            display_device: None,
            ocio_config: None,
            exposure: 0.0,
            gamma: 1.0,
            samples: None,
            integrator: None,
            threads: 0,
            shutter_curve: None,
            film_transparent: false,
            film_transparent_glass: false,
            render_region: None,
            crop_to_region: false,
            seed: None,
            animated_seed: false,
            time_limit: 0.0,
            adaptive_sampling: false,
            adaptive_threshold: 0.0,
            adaptive_min_samples: 0,
            denoising: DenoiseDesc::default(),
            pixel_filter_type: None,
            clamp_direct: 0.0,
            clamp_indirect: 10.0,
            filter_width: 1.5,
            blur_glossy: 1.0,
            caustics_reflective: true,
            caustics_refractive: true,
            motion_blur: false,
            motion_blur_shutter: 0.5,
            film_exposure: 1.0,
            // Blender's default, which the course's scenes keep.
            dither: 1.0,
            extra: Vec::new(),
        }
    }
}

/// How a camera maps the film to rays: Blender's camera types but the panoramic ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Projection {
    /// `PERSP`: rays from the camera's position through the image plane.
    Perspective,
    /// `ORTHO`: parallel rays along the view axis from a rectangle `ortho_scale` wide (in
    /// the fitted dimension).
    Orthographic,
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
    /// `camera_type`: `PERSP` (the seed's files) or `ORTHO`.
    pub projection: Projection,
    /// Orthographic Scale: the film's fitted dimension in world units.
    pub ortho_scale: f32,
    /// Camera motion blur: the camera object's world matrix at the frame (what `location`,
    /// `gaze` and `up` describe) and its matrices over the shutter, as for objects.
    pub matrix: Option<Mat4>,
    pub motion: Option<Vec<Mat4>>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum LightKind {
    Point,
    Sun,
    /// Full cone angle (radians) and blend in [0, 1].
    Spot {
        size: f32,
        blend: f32,
    },
    /// Shape and size (x, y) in metres.
    Area {
        shape: AreaShape,
        size: (f32, f32),
    },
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
    /// Sun angular diameter, radians, as written (`soft_size` of a sun holds the same).
    pub angle: f32,
    /// Power multiplier 2^exposure (not folded into `power`).
    pub exposure: f32,
    pub use_soft_falloff: bool,
    /// The light's own surface is seen by camera rays.
    pub visible_camera: bool,
    /// Area lights spread their power over their area (Blender's Normalize, default on):
    /// radiance P/(πA); off: P/π (`area_normalize`).
    pub area_normalize: bool,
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
    /// Our exporter's exact description: the leaves of the material's Mix/Add shader tree
    /// with their weights (`material_bsdf_*` blocks). Empty for the seed dialect.
    pub lobes: Vec<LobeDesc>,
    /// Constant colour multiplying the colour texture (`material_texture_tint`).
    pub texture_tint: Vec3,
    /// `sRGB` (default) or `Non-Color` etc. (`material_texture_colorspace`).
    pub texture_colorspace: Option<String>,
    /// `REPEAT` (default), `EXTEND`, `CLIP`, `MIRROR` (`material_texture_extension`).
    pub texture_extension: Option<String>,
    /// `UV` (default), `GENERATED`, `OBJECT` (`material_texture_coordinates`).
    pub texture_coordinates: Option<String>,
    /// Mapping node: location, XYZ Euler rotation, scale (`material_texture_mapping_*`).
    pub texture_mapping: Option<(Vec3, Vec3, Vec3)>,
    /// Checker texture instead of an image: colour 1, colour 2, scale (`material_checker_*`).
    pub checker: Option<(Vec3, Vec3, f32)>,
    /// Bump node distance and invert (`material_bump_distance`, `material_bump_invert`).
    pub bump_distance: f32,
    pub bump_invert: bool,
    /// The shader-node graph behind the textured lobes' colour (`material_nodes`), one
    /// node a line; empty without one.
    pub nodes: Vec<NodeLine>,
    /// `material_*` keys of our exporter that no stage interprets yet.
    pub extra: Vec<(String, Vec<String>)>,
}

/// One line of a `material_nodes` block: its tokens with their locations.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeLine {
    pub span: Span,
    pub tokens: Vec<(String, Span)>,
}

/// One BSDF of a material, with its weight in the flattened Mix/Add tree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeDesc {
    pub weight: f32,
    /// The BSDF's colour (Principled: base colour; Emission: emission colour).
    pub color: Vec3,
    /// The material's colour texture drives `color` (the texture times `texture_tint`).
    pub textured: bool,
    pub kind: LobeKind,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LobeKind {
    Diffuse {
        roughness: f32,
    },
    /// A microfacet reflection with α = roughness², F = colour.
    Glossy {
        roughness: f32,
        distribution: Distribution,
    },
    Glass {
        roughness: f32,
        ior: f32,
        distribution: Distribution,
        thin_film: ThinFilmDesc,
    },
    Refraction {
        roughness: f32,
        ior: f32,
        distribution: Distribution,
    },
    Transparent,
    /// Diffuse transmission (Blender's Translucent BSDF).
    Translucent,
    Emission {
        strength: f32,
    },
    Principled(PrincipledDesc),
    /// Blender's Metallic BSDF: GGX with α = roughness² and a metal's Fresnel.
    Metallic {
        roughness: f32,
        fresnel: MetalFresnel,
        distribution: Distribution,
        thin_film: ThinFilmDesc,
    },
    /// Blender's Sheen BSDF.
    Sheen {
        roughness: f32,
        model: SheenModel,
    },
    /// Blender's Holdout: a hole in the image where a camera ray (through transparent
    /// surfaces only) meets it, weighted by `colour × weight`; to other rays it absorbs.
    Holdout,
}

/// A microfacet lobe's distribution, as Blender names them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Distribution {
    /// GGX with Cycles' multiple-scattering energy compensation (Blender 4's default).
    #[default]
    MultiGgx,
    /// Single-scattering GGX: rough surfaces lose the energy of the bounces between facets.
    Ggx,
    /// Single-scattering Beckmann.
    Beckmann,
}

/// The Sheen BSDF's models.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SheenModel {
    /// Zeltner, Burley and Chiang's microfiber sheen (Blender's default).
    Microfiber,
    /// Ashikhmin velvet.
    Ashikhmin,
}

/// A thin film on a BSDF (Blender's Thin Film Thickness and IOR inputs): its thickness in
/// nanometres (none at all up to 0.1 nm) and its IOR.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinFilmDesc {
    pub thickness: f32,
    pub ior: f32,
}

impl ThinFilmDesc {
    /// Blender's defaults: no film.
    pub const NONE: ThinFilmDesc = ThinFilmDesc {
        thickness: 0.0,
        ior: 1.33,
    };
}

/// The Metallic BSDF's Fresnel models.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MetalFresnel {
    /// F82-tint: the colour at normal incidence and the tint near grazing.
    F82 { base: Vec3, edge_tint: Vec3 },
    /// A physical conductor of complex index `ior + i·extinction` per channel.
    Conductor { ior: Vec3, extinction: Vec3 },
}

/// The Principled BSDF inputs the exporter writes (besides weight, base colour, textured).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipledDesc {
    pub metallic: f32,
    pub roughness: f32,
    pub ior: f32,
    pub transmission: f32,
    pub specular_ior_level: f32,
    pub coat_weight: f32,
    pub coat_roughness: f32,
    pub coat_ior: f32,
    pub emission: Vec3,
    pub emission_strength: f32,
    pub alpha: f32,
    /// The metal's edge colour (F82 tint; 1 = Schlick) and the coat's colour at normal
    /// incidence (graphs only: the rows leave them at 1).
    pub specular_tint: Vec3,
    pub coat_tint: Vec3,
    /// The microfiber sheen on top: its weight, roughness and tint (graphs only).
    pub sheen_weight: f32,
    pub sheen_roughness: f32,
    pub sheen_tint: Vec3,
    /// Multiscatter GGX or GGX (Principled offers no other).
    pub distribution: Distribution,
    /// On the metal, the specular layer and the transmission (graphs only).
    pub thin_film: ThinFilmDesc,
    /// The diffuse's Oren-Nayar roughness (graphs only).
    pub diffuse_roughness: f32,
}

/// Blender's default Principled BSDF (the base colour is the lobe's).
impl Default for PrincipledDesc {
    fn default() -> Self {
        PrincipledDesc {
            metallic: 0.0,
            roughness: 0.5,
            ior: 1.5,
            transmission: 0.0,
            specular_ior_level: 0.5,
            coat_weight: 0.0,
            coat_roughness: 0.03,
            coat_ior: 1.5,
            emission: Vec3::ONE,
            emission_strength: 0.0,
            alpha: 1.0,
            specular_tint: Vec3::ONE,
            coat_tint: Vec3::ONE,
            sheen_weight: 0.0,
            sheen_roughness: 0.5,
            sheen_tint: Vec3::ONE,
            distribution: Distribution::MultiGgx,
            thin_film: ThinFilmDesc::NONE,
            diffuse_roughness: 0.0,
        }
    }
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
            lobes: Vec::new(),
            texture_tint: Vec3::ONE,
            texture_colorspace: None,
            texture_extension: None,
            texture_coordinates: None,
            texture_mapping: None,
            checker: None,
            bump_distance: 1.0,
            bump_invert: false,
            nodes: Vec::new(),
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
    Plane {
        corners: [Vec3; 4],
    },
    Torus {
        major_radius: f32,
        minor_radius: f32,
    },
    Cylinder {
        radius: f32,
        depth: f32,
    },
    /// Base of `radius` at z = −depth/2, apex at z = +depth/2.
    Cone {
        radius: f32,
        depth: f32,
    },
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
    /// `object_matrix`: the Blender object's world matrix at the frame, where the canonical
    /// shape is not the object (the exporter folds a primitive's size into `matrix`; a
    /// plane's frame is its corners'), for the shading nodes that read object space.
    /// Absent: object space is the canonical shape's.
    pub object_matrix: Option<Mat4>,
    pub visible: bool,
    pub material: MaterialDesc,
    /// World matrices at evenly spaced times from shutter open to close (`motion_blur 1`):
    /// `matrix_t0`, the `matrix_steps` between, `matrix_t1`.
    pub motion: Option<Vec<Mat4>>,
    /// Cubes only: a UV map other than Blender's default unwrap, as the UVs of each face's
    /// corners (`face_uvs`).
    pub face_uvs: Option<[[glam::Vec2; 4]; 6]>,
    /// What the Object Info node reads (`object_color`, `pass_index`, ...).
    pub info: ObjectInfo,
    /// The object is a holdout (`holdout`): camera rays that meet it leave a hole.
    pub holdout: bool,
}

/// An entry's Object Info values; the random number defaults to Cycles' hash of the
/// entry's name.
pub type ObjectInfo = crate::material::nodes::ObjectInfo;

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
    /// As [`ObjectDesc::motion`].
    pub motion: Option<Vec<Mat4>>,
    /// Colour attributes (`color_names`, `colors`, `color_default`).
    pub colors: MeshColors,
    /// As [`ObjectDesc::info`].
    pub info: ObjectInfo,
    /// As [`ObjectDesc::holdout`].
    pub holdout: bool,
}

/// A mesh's attributes for Attribute and Color Attribute nodes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshColors {
    /// Per name, RGBA (linear) per vertex.
    pub layers: Vec<(String, Vec<[f32; 4]>)>,
    /// The name of the mesh's default colour attribute (`color_default`), if any.
    pub default: Option<String>,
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
    /// `instance_of NAME`: the data (and colour attributes) of the entry of MESHES called
    /// `name`, shared: `of` is its index in [`SceneDesc::meshes`], an entry with data of its
    /// own (resolved once the whole file is read).
    Instance { name: String, of: usize, span: Span },
}
