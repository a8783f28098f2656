//! Blender's shader nodes, evaluated at render time. The scene file lists a material's
//! graph one node a line, in an order where every link points to an earlier node
//! (docs/scene-format.md, "Shader nodes"); [`NodeProgram::compile`] turns the lines into a
//! flat program once per material, as Cycles' SVM compiles its graphs: each node becomes
//! one [`Op`] that reads constants or the registers earlier ops wrote, converts between
//! kinds of sockets as Blender does, and writes its outputs to registers of its own. At a
//! shading point [`NodeProgram::eval`] runs the ops in order; nothing is allocated there.
//!
//! A graph gives either the colour of the material's textured lobes (its Output's `color`:
//! where an image or a checker used to be the only choice) or the whole surface (its
//! Output's `surface`: `shader` flattens the closure tree into weighted leaves whose
//! every input is an operand), which [`NodeProgram::shade`] turns into lobes at a point.

mod environment;
mod image;
mod input;
mod light;
mod normal_map;
mod ops;
mod procedural;
mod shader;
mod sky;
mod spec;

pub use input::{object_random, CameraSpace, ObjectInfo};
pub use ops::{hsv_to_rgb, rgb_to_hsv, Blend, MathOp, VectorOp};
pub use shader::{GraphLobes, LobeGeometry, MAX_GRAPH_LOBES};
use spec::{Kind, NodeKind, NodeSpec, Prop};

use crate::material::texture::{Checker, Extension, ImageParams, ImageTexture, Interpolation};
use crate::math::{EulerRotation, Mat3, Mat4, Transform, Vec3};
use crate::scene::desc::{NodeLine, Span};
pub use environment::{
    direction_to_equirectangular, direction_to_mirrorball, equirectangular_to_direction, mirrorball_to_direction,
    EnvProjection,
};
pub use image::Projection;

/// Most registers a program may use (a register per node output): evaluation keeps them
/// on the stack.
pub const MAX_REGISTERS: usize = 256;

/// Most mesh attributes (Attribute and Color Attribute nodes' names) a program reads.
pub const MAX_ATTRIBUTES: usize = 4;

/// The settings of a Geometry node that read the attributes its Pointiness and Random Per
/// Island outputs come from, and the attributes' names (the exporter writes them so).
const GEOMETRY_ATTRIBUTES: [(&str, &str); 2] = [
    ("pointiness", ".pointiness"),
    ("random_per_island", ".random_per_island"),
];

/// Registers of the graphs that [`NodeProgram::eval`] keeps in a smaller array.
const SMALL_REGISTERS: usize = 32;

/// Where an op reads a value: a constant, or a register, converted as Blender converts
/// between the kinds of sockets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Operand {
    Const(Vec3),
    Reg(u16, Conversion),
}

/// Blender's implicit conversions between sockets: a colour into a float input reads its
/// luminance, a vector its average; a float into a colour or vector input is grey (floats
/// are kept in all three components, so that costs nothing).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Conversion {
    None,
    Luminance,
    Average,
}

/// Linear Rec.709 luminance weights, Blender's scene-linear default (`rgb_to_bw`).
const LUMINANCE: Vec3 = Vec3::new(0.2126729, 0.7151522, 0.072175);

/// What a program reads of the shading point. Directions are Cycles': the normals face
/// the side the ray came from, and `incoming` points back along the ray.
#[derive(Clone, Copy, Debug, Default)]
pub struct ShadingPoint {
    /// Texture Coordinate outputs: UV (z = 0), Generated (object space over its bounds),
    /// Object (object space).
    pub uv: Vec3,
    pub generated: Vec3,
    pub object: Vec3,
    /// World-space position, shading normal and true (geometric) normal.
    pub p: Vec3,
    pub n: Vec3,
    pub ng: Vec3,
    pub incoming: Vec3,
    /// The ray met the surface from its inner side.
    pub backfacing: bool,
    pub path: PathInfo,
    /// The two points beside this one where a Bump node reads its height (their
    /// coordinates; only for graphs with a Bump node, see [`PointNeeds`]).
    pub offsets: [BumpPoint; 2],
    /// What a Normal Map reads (only for graphs with one, see [`PointNeeds`]): the
    /// tangent-space frame (`None`: Cycles' fallback to the unperturbed normal) and the
    /// object's normal-to-world matrix.
    pub tangent: Option<crate::shape::TangentFrame>,
    pub object_to_world_normal: Mat3,
    /// The mesh attributes the program reads ([`NodeProgram::attribute_names`], in that
    /// order), RGBA, interpolated at the point; zero where the surface has none.
    pub attributes: [[f32; 4]; MAX_ATTRIBUTES],
    /// The hit's object (only for graphs that read it, see [`PointNeeds`]): its Object
    /// Info values, its object-to-world transform at the hit's time, and the render camera.
    pub info: ObjectInfo,
    pub transform: Transform,
    pub camera: CameraSpace,
    /// Geometry's Parametric: Cycles' barycentrics (1 − u − v, u, 0) on a mesh's triangle.
    pub parametric: Vec3,
    /// The shading normal `n` in the object's space (Cycles' `object_inverse_normal_transform`),
    /// unit; only for graphs that read it, see [`PointNeeds`].
    pub object_normal: Vec3,
    /// The point is the world's, seen along `p` (a direction), as
    /// [`ShadingPoint::background`] makes it.
    pub background: bool,
}

/// A point beside the shading point, as a Bump node's height reads it.
#[derive(Clone, Copy, Debug, Default)]
pub struct BumpPoint {
    pub p: Vec3,
    pub uv: Vec3,
    pub generated: Vec3,
    pub object: Vec3,
}

impl ShadingPoint {
    /// The world seen along the unit direction `dir`, as Cycles' `shader_setup_from_background`
    /// sets it up: the point is the direction (so Generated, Object and Position are too),
    /// the normals and the incoming direction point back along it, and there is no UV.
    pub fn background(dir: Vec3, path: PathInfo, camera: CameraSpace) -> ShadingPoint {
        ShadingPoint {
            p: dir,
            generated: dir,
            object: dir,
            n: -dir,
            ng: -dir,
            incoming: -dir,
            object_normal: -dir,
            path,
            camera,
            background: true,
            ..ShadingPoint::default()
        }
    }

    /// The point moved to `to` (its normals and the ray stay).
    fn moved(&self, to: &BumpPoint) -> ShadingPoint {
        ShadingPoint {
            p: to.p,
            uv: to.uv,
            generated: to.generated,
            object: to.object,
            ..*self
        }
    }
}

/// What a program needs of the shading point beyond its cheap parts: the object-space
/// point (a transform), and the Bump node's points beside it (two more).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PointNeeds {
    pub object_space: bool,
    pub offsets: bool,
    /// A Normal Map's [`ShadingPoint::tangent`] and [`ShadingPoint::object_to_world_normal`].
    pub tangents: bool,
    /// [`ShadingPoint::attributes`].
    pub attributes: bool,
    /// [`ShadingPoint::info`], [`ShadingPoint::transform`], [`ShadingPoint::camera`] and
    /// [`ShadingPoint::parametric`].
    pub object_info: bool,
    pub transform: bool,
    pub camera: bool,
    pub parametric: bool,
    /// [`ShadingPoint::object_normal`] (a Box-projected image).
    pub object_normal: bool,
}

/// What the Light Path node reads: the kind of ray that found the point (Cycles'
/// `PATH_RAY_*` flags), its length and the bounces before it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathInfo {
    pub flags: u8,
    pub ray_length: f32,
    pub depth: u16,
    pub diffuse_depth: u16,
    pub glossy_depth: u16,
    pub transparent_depth: u16,
    pub transmission_depth: u16,
}

impl PathInfo {
    pub const CAMERA: u8 = 1;
    pub const SHADOW: u8 = 2;
    pub const DIFFUSE: u8 = 4;
    pub const GLOSSY: u8 = 8;
    pub const SINGULAR: u8 = 16;
    pub const REFLECT: u8 = 32;
    pub const TRANSMIT: u8 = 64;

    /// A camera ray's first hit.
    pub fn camera(ray_length: f32) -> PathInfo {
        PathInfo {
            flags: PathInfo::CAMERA,
            ray_length,
            ..PathInfo::default()
        }
    }
}

/// One compiled node.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    /// Texture Coordinate: writes UV, Generated, Object and Reflection from `out`, and
    /// Normal, Camera and Window after them when `extra` (some link reads them). With
    /// `object` (its world-to-object matrix), Object is in that object's space.
    TexCoord {
        out: u16,
        extra: bool,
        object: Option<Mat4>,
    },
    /// Geometry: Position, Normal, True Normal, Incoming, Backfacing, Tangent (computed when
    /// `tangent`), Parametric, and Pointiness and Random Per Island (from the attributes in
    /// those slots, else 0) from `out`.
    Geometry {
        out: u16,
        tangent: bool,
        pointiness: Option<u8>,
        island: Option<u8>,
    },
    /// Fresnel: dielectric reflectance of index `ior` seen along Incoming (`None`: about
    /// the shading normal).
    Fresnel {
        ior: Operand,
        normal: Option<Operand>,
        out: u16,
    },
    /// Layer Weight: Fresnel to `out`, Facing to `out + 1`.
    LayerWeight {
        blend: Operand,
        normal: Option<Operand>,
        out: u16,
    },
    /// Light Path: its thirteen outputs from `out`.
    LightPath {
        out: u16,
    },
    /// Blackbody (`wavelength` false: `value` in kelvin) or Wavelength (in nanometres).
    LightColor {
        value: Operand,
        wavelength: bool,
        out: u16,
    },
    /// RGB, Vector and Float Curves, as Cycles' `svm_node_curves`: each channel of `input`
    /// looked up in its column of the table over [min_x, max_x] (linearly past the ends
    /// when `extrapolate`), mixed with the input by `fac`.
    Curves {
        fac: Operand,
        input: Operand,
        table: Box<[Vec3]>,
        min_x: f32,
        max_x: f32,
        extrapolate: bool,
        out: u16,
    },
    /// Bump: the normal tilted by the gradient of `height`, which the program evaluates
    /// again at the two points beside the shading point (the ops before this one).
    Bump {
        height: Operand,
        strength: Operand,
        distance: Operand,
        invert: bool,
        normal: Option<Operand>,
        out: u16,
    },
    Math {
        op: MathOp,
        clamp: bool,
        a: Operand,
        b: Operand,
        c: Operand,
        out: u16,
    },
    /// Mix (colour) and MixRGB: `blend` of `a` and `b` by `factor`.
    MixColor {
        blend: Blend,
        clamp_factor: bool,
        clamp_result: bool,
        factor: Operand,
        a: Operand,
        b: Operand,
        out: u16,
    },
    /// Mix (float and vector): linear interpolation.
    MixLinear {
        clamp_factor: bool,
        factor: Operand,
        a: Operand,
        b: Operand,
        out: u16,
    },
    Invert {
        factor: Operand,
        color: Operand,
        out: u16,
    },
    /// Separate XYZ and Separate Color (RGB, HSV or HSL): three outputs.
    Separate {
        value: Operand,
        model: ColorModel,
        out: u16,
    },
    /// Combine XYZ and Combine Color.
    Combine {
        x: Operand,
        y: Operand,
        z: Operand,
        model: ColorModel,
        out: u16,
    },
    RgbToBw {
        color: Operand,
        out: u16,
    },
    /// Clamp between `min` and `max` (with `range`, whichever order they come in).
    Clamp {
        range: bool,
        value: Operand,
        min: Operand,
        max: Operand,
        out: u16,
    },
    /// Checker texture: Color to `out`, Fac to `out + 1`.
    Checker {
        vector: Operand,
        color1: Operand,
        color2: Operand,
        scale: Operand,
        out: u16,
    },
    /// ColorRamp, baked as Cycles bakes it: a table of [`RAMP_TABLE_SIZE`] colours and
    /// alphas, looked up at `fac` (linearly between entries unless the ramp is constant).
    /// Color to `out`, Alpha to `out + 1`.
    Ramp {
        fac: Operand,
        table: Box<[[f32; 4]]>,
        interpolate: bool,
        out: u16,
    },
    /// Image Texture: Color to `out`, Alpha to `out + 1`; `unassociate` divides the colour
    /// by alpha (its Alpha output is read, and the image's alpha is associated).
    Image {
        vector: Operand,
        image: u32,
        extension: Extension,
        out: u16,
        interpolation: Interpolation,
        projection: Projection,
        unassociate: bool,
    },
    /// Mapping: `vector` moved, turned (XYZ Euler) and scaled as its type says.
    Mapping {
        kind: MappingKind,
        vector: Operand,
        location: Operand,
        rotation: Operand,
        scale: Operand,
        out: u16,
    },
    /// Gamma: each positive channel to the power `gamma` (all 1 for gamma 0).
    Gamma {
        color: Operand,
        gamma: Operand,
        out: u16,
    },
    /// Brightness/Contrast: `max((1 + contrast)·c + brightness − contrast/2, 0)`.
    BrightContrast {
        color: Operand,
        bright: Operand,
        contrast: Operand,
        out: u16,
    },
    /// Hue/Saturation/Value: hue turned by `hue − 0.5`, saturation and value scaled, mixed
    /// with the input by `fac`.
    HueSaturation {
        hue: Operand,
        saturation: Operand,
        value: Operand,
        fac: Operand,
        color: Operand,
        out: u16,
    },
    /// Vector Math: Vector to `out`, Value to `out + 1`.
    VectorMath {
        op: VectorOp,
        a: Operand,
        b: Operand,
        c: Operand,
        scale: Operand,
        out: u16,
    },
    /// Map Range (float).
    MapRange {
        kind: RangeKind,
        clamp: bool,
        /// value, from min, from max, to min, to max, steps.
        inputs: [Operand; 6],
        out: u16,
    },
    /// A constant output (RGB, Value), copied once per evaluation.
    Constant {
        value: Vec3,
        out: u16,
    },
    /// A procedural texture (Noise, Voronoi, Wave...): `procedural/`.
    Procedural(Box<procedural::Procedural>),
    /// Normal Map: `normal_map.rs`.
    NormalMap {
        space: normal_map::NormalMapSpace,
        color: Operand,
        strength: Operand,
        out: u16,
    },
    /// Attribute (Color, Vector, Fac, Alpha from `out`) or Color Attribute (`vertex_color`:
    /// Color, Alpha) of the attribute in `slot` of [`ShadingPoint::attributes`].
    Attribute {
        slot: u8,
        vertex_color: bool,
        out: u16,
    },
    /// Object Info: Location, Color, Alpha, Object Index, Material Index, Random from `out`.
    ObjectInfo {
        out: u16,
    },
    /// UV Map: the named UV layer, the attribute in `slot` (`None`: the render UV).
    UvMap {
        slot: Option<u8>,
        out: u16,
    },
    /// Camera Data: View Vector, View Z Depth, View Distance from `out`.
    CameraData {
        out: u16,
    },
    /// Vector Rotate; inputs vector, center, axis, angle, rotation.
    VectorRotate {
        kind: input::RotateKind,
        invert: bool,
        inputs: [Operand; 5],
        out: u16,
    },
    /// Vector Transform between world, object and camera space.
    VectorTransform {
        kind: input::TransformKind,
        from: input::Space,
        to: input::Space,
        vector: Operand,
        out: u16,
    },
    /// Map Range (vector); inputs as [`Op::MapRange`]'s, per component.
    MapRangeVector {
        kind: RangeKind,
        clamp: bool,
        inputs: [Operand; 6],
        out: u16,
    },
    /// Mix (vector, non-uniform): each component by its own factor.
    MixVector {
        clamp_factor: bool,
        factor: Operand,
        a: Operand,
        b: Operand,
        out: u16,
    },
    /// Tangent: radial around an object axis, or the UV map's (MikkTSpace) tangent, made
    /// orthogonal to the normal. An anisotropic BSDF without a linked Tangent reads one
    /// of these around Z, as Cycles links its default.
    Tangent {
        kind: input::TangentKind,
        out: u16,
    },
    /// Environment Texture: Color to `out`, Alpha to `out + 1`, the image looked up along
    /// `vector` (`None`: the shading point's position, a world graph's ray direction).
    Environment {
        vector: Option<Operand>,
        image: u32,
        out: u16,
        interpolation: Interpolation,
        projection: EnvProjection,
    },
    /// Sky Texture: `sky/`, its precomputed sky kept with it.
    Sky(Box<sky::Sky>),
}

/// Separate and Combine Color's modes (XYZ is RGB).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorModel {
    Rgb,
    Hsv,
    Hsl,
}

impl ColorModel {
    fn from_word(word: &str) -> ColorModel {
        match word {
            "HSV" => ColorModel::Hsv,
            "HSL" => ColorModel::Hsl,
            _ => ColorModel::Rgb,
        }
    }
}

/// Map Range's interpolations.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RangeKind {
    Linear,
    Stepped,
    Smoothstep,
    Smootherstep,
}

/// The Mapping node's types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MappingKind {
    Point,
    Texture,
    Vector,
    Normal,
}

/// A material's compiled graph, the operand that is its colour and the terms of its surface.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeProgram {
    ops: Vec<Op>,
    registers: usize,
    output: Option<Operand>,
    leaves: Vec<shader::Leaf>,
    /// `None` for a graph that only gives a colour.
    surface: Option<Vec<shader::Term>>,
    /// The normal of the leaves without one of their own (the Output's `normal`: Cycles'
    /// bump from a displacement).
    default_normal: Option<Operand>,
    /// Whether it has a Texture Coordinate node (its Generated and Object outputs need the
    /// object-space point, which costs a transform per evaluation).
    reads_object_space: bool,
    /// Whether any op reads the shading point (else every point gives the same values).
    reads_point: bool,
    /// The names of the mesh attributes it reads, by slot.
    attributes: Vec<String>,
    /// Per Bump op (by op index): the ops before it that its height depends on, which it
    /// runs again beside the shading point.
    bump_cones: Vec<(usize, Box<[u16]>)>,
    /// Whether its lobes may need frames of their own ([`shader::lobe_frames`]).
    lobe_frames: bool,
}

impl NodeProgram {
    /// Compiles the lines of a graph without images (tools and tests).
    pub fn compile(lines: &[NodeLine]) -> Result<NodeProgram, String> {
        NodeProgram::compile_with(lines, &mut |path, _| Err(format!("cannot load `{path}` here")))
    }

    /// Compiles the lines of a `material_nodes` block; `load` finds and loads an image
    /// (sRGB or not) and gives its index. Errors name the line.
    pub fn compile_with(lines: &[NodeLine], load: &mut ImageLoader) -> Result<NodeProgram, String> {
        let mut c = Compiler {
            load: Some(load),
            ..Default::default()
        };
        for (index, line) in lines.iter().enumerate() {
            c.node(index, line)
                .map_err(|e| format!("material_nodes line {}: {e}", line.span.line))?;
        }
        if c.output.is_none() && c.surface.is_none() {
            return Err("material_nodes has no Output node with a color or a surface".into());
        }
        let reads_point = c.ops.iter().any(|op| {
            matches!(
                op,
                Op::TexCoord { .. }
                    | Op::Geometry { .. }
                    | Op::Fresnel { .. }
                    | Op::LayerWeight { .. }
                    | Op::LightPath { .. }
                    | Op::Bump { .. }
                    | Op::NormalMap { .. }
                    | Op::Attribute { .. }
                    | Op::ObjectInfo { .. }
                    | Op::UvMap { .. }
                    | Op::CameraData { .. }
                    | Op::VectorTransform { .. }
                    | Op::Tangent { .. }
                    | Op::Environment { vector: None, .. }
            )
        });
        procedural::skip_unread_outputs(&mut c.ops, &c.nodes, lines);
        skip_unread_inputs(&mut c.ops, &c.nodes, lines);
        image::mark_alpha_reads(&mut c.ops, &c.nodes, lines);
        let bump_cones = bump_cones(&c.ops, &c.op_nodes, &c.nodes, lines);
        Ok(NodeProgram {
            bump_cones,
            lobe_frames: shader::lobe_frames(&c.leaves, c.default_normal),
            reads_object_space: c.ops.iter().any(|op| {
                matches!(
                    op,
                    Op::TexCoord { .. } | Op::Geometry { tangent: true, .. } | Op::Tangent { .. }
                )
            }),
            reads_point,
            ops: c.ops,
            registers: c.registers,
            output: c.output,
            leaves: c.leaves,
            surface: c.surface,
            default_normal: c.default_normal,
            attributes: c.attributes,
        })
    }

    /// The names of the mesh attributes it reads, in the order of
    /// [`ShadingPoint::attributes`].
    pub fn attribute_names(&self) -> &[String] {
        &self.attributes
    }

    /// Whether some point of the surface may let light straight through (shadow rays
    /// then evaluate the graph).
    pub fn may_be_transparent(&self) -> bool {
        shader::may_be_transparent(&self.leaves)
    }

    /// Whether some point of the surface may be a holdout (a Holdout node behind the
    /// Output).
    pub fn may_hold_out(&self) -> bool {
        shader::may_hold_out(&self.leaves)
    }

    /// Whether the graph gives the whole surface (its Output's `surface` is linked).
    pub fn has_surface(&self) -> bool {
        self.surface.is_some()
    }

    /// Whether every shading point gives the same values (no op reads the point).
    pub fn is_constant(&self) -> bool {
        !self.reads_point
    }

    /// The surface's lobes at a shading point (none for a colour-only graph).
    pub fn shade(&self, at: &ShadingPoint, images: &[ImageTexture], out: &mut GraphLobes) {
        let terms = self.surface.as_deref().unwrap_or_default();
        let finish = |regs: &[Vec3]| {
            let point = (regs, at.n, self.lobe_frames);
            shader::lobes(&self.leaves, terms, self.default_normal, point, out);
            // Cycles' closures lift a normal from the graph that would reflect below the
            // surface.
            out.fix_normals(|n| normal_map::ensure_valid_specular_reflection(at.ng, at.incoming, n));
        };
        if self.registers <= SMALL_REGISTERS {
            self.run_in(at, images, &mut [Vec3::ZERO; SMALL_REGISTERS], finish)
        } else {
            self.run_in(at, images, &mut [Vec3::ZERO; MAX_REGISTERS], finish)
        }
    }

    /// The light the graph emits at a shading point: its Emission and Background shaders,
    /// each times its Mix Shader weights (what Cycles sums into one emission closure). A
    /// world's graph is read by this alone.
    pub fn emission(&self, at: &ShadingPoint, images: &[ImageTexture]) -> Vec3 {
        let terms = self.surface.as_deref().unwrap_or_default();
        let finish = |regs: &[Vec3]| shader::emission(&self.leaves, terms, regs);
        if self.registers <= SMALL_REGISTERS {
            self.run_in(at, images, &mut [Vec3::ZERO; SMALL_REGISTERS], finish)
        } else {
            self.run_in(at, images, &mut [Vec3::ZERO; MAX_REGISTERS], finish)
        }
    }

    /// Whether [`ShadingPoint::generated`] and [`ShadingPoint::object`] are read (else
    /// they may be left at zero), and [`ShadingPoint::offsets`].
    pub fn point_needs(&self) -> PointNeeds {
        PointNeeds {
            object_space: self.reads_object_space,
            offsets: self.ops.iter().any(|op| matches!(op, Op::Bump { .. })),
            tangents: self.ops.iter().any(|op| {
                matches!(
                    op,
                    Op::NormalMap { .. }
                        | Op::Tangent {
                            kind: input::TangentKind::UvMap,
                            ..
                        }
                )
            }),
            attributes: !self.attributes.is_empty(),
            object_info: self.ops.iter().any(|op| matches!(op, Op::ObjectInfo { .. })),
            transform: self.ops.iter().any(|op| {
                matches!(
                    op,
                    Op::TexCoord { extra: true, .. }
                        | Op::Geometry { tangent: true, .. }
                        | Op::ObjectInfo { .. }
                        | Op::VectorTransform { .. }
                        | Op::Tangent { .. }
                )
            }),
            camera: self.ops.iter().any(|op| {
                matches!(
                    op,
                    Op::TexCoord { extra: true, .. } | Op::CameraData { .. } | Op::VectorTransform { .. }
                )
            }),
            parametric: self.ops.iter().any(|op| matches!(op, Op::Geometry { .. })),
            object_normal: self.ops.iter().any(|op| {
                matches!(
                    op,
                    Op::Image {
                        projection: Projection::Box { .. },
                        ..
                    }
                )
            }),
        }
    }

    /// The widest and the tallest of the images its Environment Textures read (Cycles
    /// sizes the world's importance map by them), or `None` without one.
    pub fn environment_size(&self, images: &[ImageTexture]) -> Option<(u32, u32)> {
        let sizes = self.ops.iter().filter_map(|op| match op {
            Op::Environment { image, .. } => images.get(*image as usize).map(|t| (t.width, t.height)),
            _ => None,
        });
        sizes.reduce(|a, b| (a.0.max(b.0), a.1.max(b.1)))
    }

    /// The Sun disc of the graph's Sky Texture (its direction and angular radius), when
    /// there is one Sky with a disc and it reads the direction as it comes (Texture
    /// Coordinate's Generated, as Cycles requires before it samples the Sun on its own: a
    /// transformed vector moves the disc away from where the sampling would look).
    pub fn sun_disc(&self) -> Option<(Vec3, f32)> {
        let mut skies = self.ops.iter().filter_map(|op| match op {
            Op::Sky(s) => Some(s),
            _ => None,
        });
        let sky = skies.next()?;
        if skies.next().is_some() {
            return None;
        }
        let Operand::Reg(r, Conversion::None) = sky.vector else {
            return None;
        };
        let generated = |op: &Op| matches!(op, Op::TexCoord { out, .. } if r == out + 1);
        self.ops.iter().any(generated).then(|| sky.sun_disc()).flatten()
    }

    /// Whether it looks up images (a program evaluated without the scene's images gives
    /// magenta for them, Cycles' colour of a missing image).
    pub fn reads_images(&self) -> bool {
        self.ops
            .iter()
            .any(|op| matches!(op, Op::Image { .. } | Op::Environment { .. }))
    }

    /// The graph's colour at a shading point (black for a surface graph without one);
    /// `images` are the scene's.
    pub fn eval(&self, at: &ShadingPoint, images: &[ImageTexture]) -> Vec3 {
        let output = self.output.unwrap_or(Operand::Const(Vec3::ZERO));
        // The registers are zeroed on every evaluation: most graphs fit in a few, and
        // zeroing all of them was most of a small graph's cost.
        if self.registers <= SMALL_REGISTERS {
            self.run_in(at, images, &mut [Vec3::ZERO; SMALL_REGISTERS], |r| read(output, r))
        } else {
            self.run_in(at, images, &mut [Vec3::ZERO; MAX_REGISTERS], |r| read(output, r))
        }
    }

    #[inline(always)]
    fn run_in<R>(
        &self,
        at: &ShadingPoint,
        images: &[ImageTexture],
        regs: &mut [Vec3],
        finish: impl FnOnce(&[Vec3]) -> R,
    ) -> R {
        let regs = &mut regs[..self.registers];
        for (i, op) in self.ops.iter().enumerate() {
            match op {
                Op::Bump { .. } => self.bump(i, at, images, regs),
                _ => run(op, at, images, regs),
            }
        }
        finish(regs)
    }

    /// Runs the Bump op `self.ops[index]`: its height at the two points beside `at` comes
    /// from running the ops its height depends on there (its cone: a colour branch beside
    /// the height is left alone), then again at `at` to restore their registers. Cycles'
    /// `svm_node_set_bump` then tilts the normal.
    #[inline(never)]
    fn bump(&self, index: usize, at: &ShadingPoint, images: &[ImageTexture], regs: &mut [Vec3]) {
        let Op::Bump {
            height,
            strength,
            distance,
            invert,
            normal,
            out,
        } = &self.ops[index]
        else {
            return;
        };
        let cone = self
            .bump_cones
            .iter()
            .find(|(i, _)| *i == index)
            .map_or(&[][..], |c| &c.1);
        let height_at = |to: &ShadingPoint, regs: &mut [Vec3]| {
            for &k in cone {
                run(&self.ops[k as usize], to, images, regs);
            }
            read(*height, regs).x
        };
        let h_x = height_at(&at.moved(&at.offsets[0]), regs);
        let h_y = height_at(&at.moved(&at.offsets[1]), regs);
        let h_c = height_at(at, regs);
        let n = normal.map_or(at.n, |n| read(n, regs));
        let (dx, dy) = (at.offsets[0].p - at.p, at.offsets[1].p - at.p);
        let (rx, ry) = (dy.cross(n), n.cross(dx));
        let det = dx.dot(rx);
        let surfgrad = (h_x - h_c) * rx + (h_y - h_c) * ry;
        let scale = read(*distance, regs).x * if *invert { -1.0 } else { 1.0 };
        let strength = read(*strength, regs).x.max(0.0);
        let tilted = (det.abs() * n - scale * det.signum() * surfgrad).normalize_or_zero();
        regs[*out as usize] = if tilted == Vec3::ZERO {
            n
        } else {
            (strength * tilted + (1.0 - strength) * n).normalize_or(n)
        };
    }
}

#[inline]
fn read(o: Operand, regs: &[Vec3]) -> Vec3 {
    match o {
        Operand::Const(v) => v,
        Operand::Reg(r, Conversion::None) => regs[r as usize],
        Operand::Reg(r, Conversion::Luminance) => Vec3::splat(regs[r as usize].dot(LUMINANCE)),
        Operand::Reg(r, Conversion::Average) => Vec3::splat(regs[r as usize].element_sum() / 3.0),
    }
}

/// Runs one op: reads its operands, writes its outputs. Longer than 80 lines: one short
/// arm per op, the interpreter's whole instruction set in one place.
fn run(op: &Op, at: &ShadingPoint, images: &[ImageTexture], regs: &mut [Vec3]) {
    let f = |o: &Operand, regs: &[Vec3]| read(*o, regs).x;
    match op {
        Op::TexCoord { out, extra, object } => {
            let o = *out as usize;
            // Cycles' Reflection: the incoming direction mirrored about the normal.
            let reflection = 2.0 * at.n.dot(at.incoming) * at.n - at.incoming;
            let in_object = object.map_or(at.object, |m| m.transform_point3(at.p));
            regs[o..o + 4].copy_from_slice(&[at.uv, at.generated, in_object, reflection]);
            if *extra {
                regs[o + 4..o + 7].copy_from_slice(&input::tex_coord_extra(at));
            }
        }
        Op::Geometry {
            out,
            tangent,
            pointiness,
            island,
        } => {
            let o = *out as usize;
            let back = Vec3::splat(if at.backfacing { 1.0 } else { 0.0 });
            regs[o..o + 5].copy_from_slice(&[at.p, at.n, at.ng, at.incoming, back]);
            let attribute = |slot: &Option<u8>| Vec3::splat(slot.map_or(0.0, |k| at.attributes[k as usize][0]));
            let t = if *tangent {
                input::geometry_tangent(at)
            } else {
                Vec3::ZERO
            };
            regs[o + 5..o + 9].copy_from_slice(&[t, at.parametric, attribute(pointiness), attribute(island)]);
        }
        Op::Fresnel { ior, normal, out } => {
            let n = normal.map_or(at.n, |n| read(n, regs));
            let eta = f(ior, regs).max(1e-5);
            let eta = if at.backfacing { 1.0 / eta } else { eta };
            regs[*out as usize] = Vec3::splat(fresnel_dielectric_cos(at.incoming.dot(n), eta));
        }
        Op::LayerWeight { blend, normal, out } => {
            let n = normal.map_or(at.n, |n| read(n, regs));
            let (fresnel, facing) = layer_weight(f(blend, regs), at.incoming.dot(n), at.backfacing);
            let o = *out as usize;
            regs[o..o + 2].copy_from_slice(&[Vec3::splat(fresnel), Vec3::splat(facing)]);
        }
        Op::LightPath { out } => {
            let o = *out as usize;
            regs[o..o + 13].copy_from_slice(&light_path(&at.path));
        }
        // Run by the program, which evaluates the height beside the point too.
        Op::Bump { .. } => {}
        Op::LightColor { value, wavelength, out } => {
            let x = f(value, regs);
            regs[*out as usize] = if *wavelength {
                light::wavelength(x)
            } else {
                light::blackbody(x)
            };
        }
        Op::Curves {
            fac,
            input,
            table,
            min_x,
            max_x,
            extrapolate,
            out,
        } => {
            let (t, v) = (f(fac, regs), read(*input, regs));
            let rel = (v - Vec3::splat(*min_x)) / (*max_x - *min_x);
            let channel = |x: f32, k: usize| curve_lookup(table, k, x, *extrapolate);
            let c = Vec3::new(channel(rel.x, 0), channel(rel.y, 1), channel(rel.z, 2));
            regs[*out as usize] = (1.0 - t) * v + t * c;
        }
        Op::Math {
            op,
            clamp,
            a,
            b,
            c,
            out,
        } => {
            let v = op.eval(f(a, regs), f(b, regs), f(c, regs));
            regs[*out as usize] = Vec3::splat(if *clamp { v.clamp(0.0, 1.0) } else { v });
        }
        Op::MixColor {
            blend,
            clamp_factor,
            clamp_result,
            factor,
            a,
            b,
            out,
        } => {
            let t = f(factor, regs);
            let t = if *clamp_factor { t.clamp(0.0, 1.0) } else { t };
            let c = blend.eval(t, read(*a, regs), read(*b, regs));
            regs[*out as usize] = if *clamp_result {
                c.clamp(Vec3::ZERO, Vec3::ONE)
            } else {
                c
            };
        }
        Op::MixLinear {
            clamp_factor,
            factor,
            a,
            b,
            out,
        } => {
            let t = f(factor, regs);
            let t = if *clamp_factor { t.clamp(0.0, 1.0) } else { t };
            let (a, b) = (read(*a, regs), read(*b, regs));
            regs[*out as usize] = a * (1.0 - t) + b * t;
        }
        Op::Invert { factor, color, out } => {
            let (t, c) = (f(factor, regs), read(*color, regs));
            regs[*out as usize] = c + (Vec3::ONE - c - c) * t;
        }
        Op::Separate { value, model, out } => {
            let v = read(*value, regs);
            let v = match model {
                ColorModel::Rgb => v,
                ColorModel::Hsv => rgb_to_hsv(v),
                ColorModel::Hsl => input::rgb_to_hsl(v),
            };
            let o = *out as usize;
            regs[o..o + 3].copy_from_slice(&[Vec3::splat(v.x), Vec3::splat(v.y), Vec3::splat(v.z)]);
        }
        Op::Combine { x, y, z, model, out } => {
            let v = Vec3::new(f(x, regs), f(y, regs), f(z, regs));
            regs[*out as usize] = match model {
                ColorModel::Rgb => v,
                ColorModel::Hsv => hsv_to_rgb(v),
                ColorModel::Hsl => input::hsl_to_rgb(v),
            };
        }
        Op::RgbToBw { color, out } => regs[*out as usize] = Vec3::splat(read(*color, regs).dot(LUMINANCE)),
        Op::Clamp {
            range,
            value,
            min,
            max,
            out,
        } => {
            let (v, lo, hi) = (f(value, regs), f(min, regs), f(max, regs));
            let (lo, hi) = if *range && lo > hi { (hi, lo) } else { (lo, hi) };
            regs[*out as usize] = Vec3::splat(v.max(lo).min(hi));
        }
        Op::Checker {
            vector,
            color1,
            color2,
            scale,
            out,
        } => {
            let checker = Checker {
                color1: read(*color1, regs),
                color2: read(*color2, regs),
                scale: f(scale, regs),
            };
            let first = checker.is_first(read(*vector, regs));
            let (c, fac) = if first {
                (checker.color1, 1.0)
            } else {
                (checker.color2, 0.0)
            };
            let o = *out as usize;
            regs[o..o + 2].copy_from_slice(&[c, Vec3::splat(fac)]);
        }
        Op::Ramp {
            fac,
            table,
            interpolate,
            out,
        } => {
            let rgba = ramp_lookup(table, *interpolate, f(fac, regs));
            let o = *out as usize;
            regs[o..o + 2].copy_from_slice(&[Vec3::new(rgba[0], rgba[1], rgba[2]), Vec3::splat(rgba[3])]);
        }
        Op::Image {
            vector,
            image,
            extension,
            out,
            interpolation,
            projection,
            unassociate,
        } => {
            let img = images.get(*image as usize);
            let co = read(*vector, regs);
            let c = image::eval(img, co, at, *interpolation, *extension, *projection, *unassociate);
            let o = *out as usize;
            regs[o..o + 2].copy_from_slice(&[c.truncate(), Vec3::splat(c.w)]);
        }
        Op::Mapping {
            kind,
            vector,
            location,
            rotation,
            scale,
            out,
        } => {
            let (v, l, r, s) = (
                read(*vector, regs),
                read(*location, regs),
                read(*rotation, regs),
                read(*scale, regs),
            );
            regs[*out as usize] = mapping(*kind, v, l, r, s);
        }
        Op::VectorMath {
            op,
            a,
            b,
            c,
            scale,
            out,
        } => {
            let (v, x) = ops::vector_math(*op, read(*a, regs), read(*b, regs), read(*c, regs), f(scale, regs));
            let o = *out as usize;
            regs[o..o + 2].copy_from_slice(&[v, Vec3::splat(x)]);
        }
        Op::Gamma { color, gamma, out } => {
            let (c, g) = (read(*color, regs), f(gamma, regs));
            regs[*out as usize] = if g == 0.0 {
                Vec3::ONE
            } else {
                Vec3::select(c.cmpgt(Vec3::ZERO), c.powf(g), c)
            };
        }
        Op::BrightContrast {
            color,
            bright,
            contrast,
            out,
        } => {
            let (c, b, k) = (read(*color, regs), f(bright, regs), f(contrast, regs));
            regs[*out as usize] = ((1.0 + k) * c + Vec3::splat(b - k * 0.5)).max(Vec3::ZERO);
        }
        Op::HueSaturation {
            hue,
            saturation,
            value,
            fac,
            color,
            out,
        } => {
            let c = read(*color, regs);
            let mut hsv = rgb_to_hsv(c);
            let h = hsv.x + f(hue, regs) + 0.5;
            hsv.x = h - h.floor();
            hsv.y = (hsv.y * f(saturation, regs)).clamp(0.0, 1.0);
            hsv.z *= f(value, regs);
            let t = f(fac, regs);
            regs[*out as usize] = (c + (hsv_to_rgb(hsv) - c) * t).max(Vec3::ZERO);
        }
        Op::MapRange {
            kind,
            clamp,
            inputs,
            out,
        } => {
            let [v, a, b, c, d, steps] = inputs.map(|o| read(o, regs).x);
            regs[*out as usize] = Vec3::splat(map_range(*kind, *clamp, v, a, b, c, d, steps));
        }
        Op::Constant { value, out } => regs[*out as usize] = *value,
        Op::Procedural(tex) => tex.run(regs),
        Op::NormalMap {
            space,
            color,
            strength,
            out,
        } => regs[*out as usize] = normal_map::normal_map(*space, read(*color, regs), f(strength, regs), at),
        Op::Attribute {
            slot,
            vertex_color,
            out,
        } => {
            let [r, g, b, a] = at.attributes[*slot as usize];
            let (o, c) = (*out as usize, Vec3::new(r, g, b));
            if *vertex_color {
                regs[o..o + 2].copy_from_slice(&[c, Vec3::splat(a)]);
            } else {
                // Cycles' svm_node_attr: Fac is the colour's average.
                regs[o..o + 4].copy_from_slice(&[c, c, Vec3::splat((r + g + b) / 3.0), Vec3::splat(a)]);
            }
        }
        Op::ObjectInfo { out } => {
            let o = *out as usize;
            regs[o..o + 6].copy_from_slice(&input::object_info(at));
        }
        Op::Tangent { kind, out } => regs[*out as usize] = input::tangent(*kind, at),
        Op::UvMap { slot, out } => {
            regs[*out as usize] = match slot {
                None => at.uv,
                Some(k) => {
                    let [u, v, ..] = at.attributes[*k as usize];
                    Vec3::new(u, v, 0.0)
                }
            }
        }
        Op::CameraData { out } => {
            let o = *out as usize;
            regs[o..o + 3].copy_from_slice(&input::camera_data(at));
        }
        Op::VectorRotate {
            kind,
            invert,
            inputs,
            out,
        } => {
            let [v, center, axis, angle, rotation] = inputs.map(|o| read(o, regs));
            regs[*out as usize] = input::vector_rotate(*kind, *invert, v, center, axis, angle.x, rotation);
        }
        Op::VectorTransform {
            kind,
            from,
            to,
            vector,
            out,
        } => regs[*out as usize] = input::vector_transform(*kind, *from, *to, read(*vector, regs), at),
        Op::MapRangeVector {
            kind,
            clamp,
            inputs,
            out,
        } => regs[*out as usize] = input::map_range_vector(*kind, *clamp, inputs.map(|o| read(o, regs))),
        Op::MixVector {
            clamp_factor,
            factor,
            a,
            b,
            out,
        } => {
            let t = read(*factor, regs);
            let t = if *clamp_factor {
                t.clamp(Vec3::ZERO, Vec3::ONE)
            } else {
                t
            };
            let (a, b) = (read(*a, regs), read(*b, regs));
            regs[*out as usize] = a * (Vec3::ONE - t) + b * t;
        }
        Op::Environment {
            vector,
            image,
            out,
            interpolation,
            projection,
        } => {
            let co = vector.map_or(at.p, |v| read(v, regs));
            let c = environment::eval(images.get(*image as usize), co, *interpolation, *projection);
            let o = *out as usize;
            regs[o..o + 2].copy_from_slice(&[c.truncate(), Vec3::splat(c.w)]);
        }
        Op::Sky(sky) => regs[sky.out as usize] = sky.eval(read(sky.vector, regs)),
    }
}

/// Marks the Texture Coordinate and Geometry outputs that cost more than a copy (Normal,
/// Camera, Window; Tangent) as computed only where a link reads them.
fn skip_unread_inputs(ops: &mut [Op], nodes: &[(&'static NodeSpec, u16)], lines: &[NodeLine]) {
    let read: Vec<u16> = lines
        .iter()
        .flat_map(|l| l.tokens.iter())
        .filter_map(|(token, _)| {
            let (node, output) = token.split_once("=@")?.1.split_once('.')?;
            let &(spec, first) = nodes.get(node.parse::<usize>().ok()?)?;
            let output = decode_path(output);
            let k = spec.outputs.iter().position(|o| o.0 == output)?;
            Some(first + k as u16)
        })
        .collect();
    for op in ops {
        match op {
            Op::TexCoord { out, extra, .. } => *extra = (4..7).any(|k| read.contains(&(*out + k))),
            Op::Geometry { out, tangent, .. } => *tangent = read.contains(&(*out + 5)),
            _ => {}
        }
    }
}

/// Cycles' `rgb_ramp_lookup` of column `k` at `f`: linear between entries, and past
/// [0, 1] either the end entry or (`extrapolate`) the line through the last two.
fn curve_lookup(table: &[Vec3], k: usize, f: f32, extrapolate: bool) -> f32 {
    let n = table.len();
    if extrapolate && !(0.0..=1.0).contains(&f) {
        let (t0, t1, d) = if f < 0.0 {
            (table[0][k], table[1][k], -f)
        } else {
            (table[n - 1][k], table[n - 2][k], f - 1.0)
        };
        return t0 + (t0 - t1) * d * (n - 1) as f32;
    }
    let x = f.clamp(0.0, 1.0) * (n - 1) as f32;
    let i = (x as usize).min(n - 1);
    let t = x - i as f32;
    let a = table[i][k];
    if t > 0.0 {
        (1.0 - t) * a + t * table[(i + 1).min(n - 1)][k]
    } else {
        a
    }
}

/// A curve node's table: entries `r,g,b` (or one value for a Float Curve, kept in every
/// column) separated by `;`, at least two.
fn curve_table(text: &str) -> Result<Box<[Vec3]>, String> {
    let entry = |e: &str| -> Option<Vec3> {
        let v: Vec<f32> = e.split(',').map(|x| x.parse().ok()).collect::<Option<_>>()?;
        match *v.as_slice() {
            [x] if x.is_finite() => Some(Vec3::splat(x)),
            [x, y, z] if [x, y, z].iter().all(|c| c.is_finite()) => Some(Vec3::new(x, y, z)),
            _ => None,
        }
    };
    let table: Option<Vec<Vec3>> = text.split(';').map(entry).collect();
    match table {
        Some(t) if t.len() >= 2 => Ok(t.into_boxed_slice()),
        _ => Err(format!(
            "expected a table of at least two entries v or r,g,b separated by `;`, found `{text}`"
        )),
    }
}

/// Cycles' `fresnel_dielectric_cos`: the reflectance of a dielectric of relative index
/// `eta` at incidence cosine `cos_i` (of either sign); 1 under total internal reflection.
fn fresnel_dielectric_cos(cos_i: f32, eta: f32) -> f32 {
    let c = cos_i.abs();
    let g = eta * eta - 1.0 + c * c;
    if g <= 0.0 {
        return 1.0;
    }
    let g = g.sqrt();
    let a = (g - c) / (g + c);
    let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    0.5 * a * a * (1.0 + b * b)
}

/// Cycles' `svm_node_layer_weight`: the Fresnel and Facing outputs for `blend` where the
/// incoming direction makes the cosine `cos_i` with the normal.
fn layer_weight(blend: f32, cos_i: f32, backfacing: bool) -> (f32, f32) {
    let eta = (1.0 - blend).max(1e-5);
    let eta = if backfacing { eta } else { 1.0 / eta };
    let fresnel = fresnel_dielectric_cos(cos_i, eta);
    let mut facing = cos_i.abs();
    if blend != 0.5 {
        let b = blend.clamp(0.0, 1.0 - 1e-5);
        let b = if b < 0.5 { 2.0 * b } else { 0.5 / (1.0 - b) };
        facing = facing.powf(b);
    }
    (fresnel, 1.0 - facing)
}

/// The Light Path node's outputs, in its order.
fn light_path(p: &PathInfo) -> [Vec3; 13] {
    let flag = |bit: u8| Vec3::splat(if p.flags & bit != 0 { 1.0 } else { 0.0 });
    let count = |n: u16| Vec3::splat(n as f32);
    // Cycles counts the bounce a shadow ray leaves from.
    let depth = p.depth + u16::from(p.flags & PathInfo::SHADOW != 0);
    [
        flag(PathInfo::CAMERA),
        flag(PathInfo::SHADOW),
        flag(PathInfo::DIFFUSE),
        flag(PathInfo::GLOSSY),
        flag(PathInfo::SINGULAR),
        flag(PathInfo::REFLECT),
        flag(PathInfo::TRANSMIT),
        Vec3::splat(p.ray_length),
        count(depth),
        count(p.diffuse_depth),
        count(p.glossy_depth),
        count(p.transparent_depth),
        count(p.transmission_depth),
    ]
}

/// Cycles' float Map Range: `value` from `[from_min, from_max]` to `[to_min, to_max]`.
#[allow(clippy::too_many_arguments)] // the node's six inputs and its two settings
fn map_range(
    kind: RangeKind,
    clamp: bool,
    value: f32,
    from_min: f32,
    from_max: f32,
    to_min: f32,
    to_max: f32,
    steps: f32,
) -> f32 {
    let safe_div = |a: f32, b: f32| if b != 0.0 { a / b } else { 0.0 };
    let smoothstep = |e0: f32, e1: f32, x: f32| {
        if x < e0 {
            0.0
        } else if x >= e1 {
            1.0
        } else {
            let t = (x - e0) / (e1 - e0);
            t * t * (3.0 - 2.0 * t)
        }
    };
    let smootherstep = |e0: f32, e1: f32, x: f32| {
        let t = safe_div(x - e0, e1 - e0).clamp(0.0, 1.0);
        t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
    };
    let factor = match kind {
        RangeKind::Linear => safe_div(value - from_min, from_max - from_min),
        RangeKind::Stepped => {
            let f = safe_div(value - from_min, from_max - from_min);
            if steps > 0.0 {
                (f * (steps + 1.0)).floor() / steps
            } else {
                0.0
            }
        }
        RangeKind::Smoothstep | RangeKind::Smootherstep => {
            let step = |e0, e1, x| {
                if kind == RangeKind::Smoothstep {
                    smoothstep(e0, e1, x)
                } else {
                    smootherstep(e0, e1, x)
                }
            };
            if from_min > from_max {
                1.0 - step(from_max, from_min, value)
            } else {
                step(from_min, from_max, value)
            }
        }
    };
    // Cycles gives 0 for an empty range (before its clamp).
    let result = if from_max != from_min {
        to_min + factor * (to_max - to_min)
    } else {
        0.0
    };
    if clamp && matches!(kind, RangeKind::Linear | RangeKind::Stepped) {
        if to_min > to_max {
            result.clamp(to_max, to_min)
        } else {
            result.clamp(to_min, to_max)
        }
    } else {
        result
    }
}

/// Cycles' `svm_mapping`: Blender's XYZ Euler rotation is `Rz·Ry·Rx`; divisions by a zero
/// scale give 0.
fn mapping(kind: MappingKind, v: Vec3, location: Vec3, rotation: Vec3, scale: Vec3) -> Vec3 {
    let r = Mat3::from_euler(EulerRotation::ZYX, rotation.z, rotation.y, rotation.x);
    let safe_div = |a: Vec3, b: Vec3| Vec3::select(b.cmpeq(Vec3::ZERO), Vec3::ZERO, a / b);
    match kind {
        MappingKind::Point => r * (v * scale) + location,
        MappingKind::Texture => safe_div(r.transpose() * (v - location), scale),
        MappingKind::Vector => r * (v * scale),
        MappingKind::Normal => {
            let n = r * safe_div(v, scale);
            let len = n.length();
            if len > 0.0 {
                n / len
            } else {
                Vec3::ZERO
            }
        }
    }
}

/// A path written in a node line, where `%20` stands for a space and `%25` for `%`.
fn decode_path(text: &str) -> String {
    text.replace("%20", " ").replace("%09", "\t").replace("%25", "%")
}

/// Entries of a baked ColorRamp (Cycles' `RAMP_TABLE_SIZE`).
pub const RAMP_TABLE_SIZE: usize = 256;

/// Cycles' `svm_ramp`: the table at `f` in [0, 1].
fn ramp_lookup(table: &[[f32; 4]], interpolate: bool, f: f32) -> [f32; 4] {
    let last = table.len() - 1;
    let f = f.clamp(0.0, 1.0) * last as f32;
    let i = (f as usize).min(last);
    let t = f - i as f32;
    let a = table[i];
    if interpolate && t > 0.0 {
        let b = table[(i + 1).min(last)];
        std::array::from_fn(|k| (1.0 - t) * a[k] + t * b[k])
    } else {
        a
    }
}

/// A ColorRamp baked by Blender: entries `r,g,b,a` separated by `;`, at least two.
fn ramp_table(text: &str) -> Result<Box<[[f32; 4]]>, String> {
    let entry = |e: &str| -> Option<[f32; 4]> {
        let v: Vec<f32> = e.split(',').map(|x| x.parse().ok()).collect::<Option<_>>()?;
        (v.len() == 4 && v.iter().all(|c| c.is_finite())).then(|| [v[0], v[1], v[2], v[3]])
    };
    match text.split(';').map(entry).collect::<Option<Vec<_>>>() {
        Some(t) if t.len() >= 2 => Ok(t.into_boxed_slice()),
        _ => Err(format!(
            "expected a table of at least two entries r,g,b,a separated by `;`, found `{text}`"
        )),
    }
}

/// A ColorRamp's stops (position, RGBA), in the order written.
fn ramp_stops(text: &str) -> Result<Vec<(f32, [f32; 4])>, String> {
    let mut stops = Vec::new();
    for stop in text.split(';') {
        let parse = || -> Option<(f32, [f32; 4])> {
            let (pos, color) = stop.split_once(':')?;
            let c: Vec<f32> = color.split(',').map(|v| v.parse().ok()).collect::<Option<_>>()?;
            let pos: f32 = pos.parse().ok()?;
            (c.len() == 4 && pos.is_finite() && c.iter().all(|v| v.is_finite()))
                .then(|| (pos, [c[0], c[1], c[2], c[3]]))
        };
        stops.push(parse().ok_or_else(|| format!("expected stops as pos:r,g,b,a;..., found `{stop}`"))?);
    }
    // Kept in the file's order: Blender evaluates its stops in the order it stores them
    // (its editor keeps them sorted), and Cycles bakes what Blender evaluates.
    Ok(stops)
}

/// Blender's colour band at `x` (BKE_colorband_evaluate for linear, ease and constant
/// ramps): the first stop's colour up to it, the last one's past it, and between two
/// stops their blend (smoothstepped for ease; the left stop's colour when constant).
fn colorband(stops: &[(f32, [f32; 4])], interpolation: &str, x: f32) -> [f32; 4] {
    let first = stops[0];
    if stops.len() == 1 || x <= first.0 {
        return first.1;
    }
    let Some(right) = stops.iter().position(|s| s.0 > x) else {
        return stops[stops.len() - 1].1;
    };
    let (l, r) = (stops[right - 1], stops[right]);
    if interpolation == "CONSTANT" {
        return l.1;
    }
    let mut t = if r.0 != l.0 { (x - l.0) / (r.0 - l.0) } else { 1.0 };
    if interpolation == "EASE" {
        t = t * t * (3.0 - 2.0 * t);
    }
    std::array::from_fn(|k| (1.0 - t) * l.1[k] + t * r.1[k])
}

/// Finds and loads an image (read as its colour space and alpha mode say) and gives its
/// index among the scene's images.
pub type ImageLoader<'l> = dyn FnMut(&str, ImageParams) -> Result<u32, String> + 'l;

/// The state of compiling a block: the ops so far and where each node's outputs went.
#[derive(Default)]
struct Compiler<'l> {
    load: Option<&'l mut ImageLoader<'l>>,
    ops: Vec<Op>,
    registers: usize,
    /// Per node: its spec and its first register.
    nodes: Vec<(&'static NodeSpec, u16)>,
    output: Option<Operand>,
    /// The shader nodes' leaves, and per node the terms of its output (empty for nodes
    /// that are not shaders).
    leaves: Vec<shader::Leaf>,
    shaders: Vec<Vec<shader::Term>>,
    surface: Option<Vec<shader::Term>>,
    default_normal: Option<Operand>,
    attributes: Vec<String>,
    /// Per op: the node (line) that wrote it.
    op_nodes: Vec<usize>,
    /// The Tangent op that anisotropic BSDFs without a linked tangent read.
    default_tangent: Option<Operand>,
}

/// Per Bump op: the indices of the ops before it that its `height` depends on, found from
/// the lines' links back from the Bump's `height` (other Bumps excluded: their normals
/// are read as computed at the shading point).
fn bump_cones(
    ops: &[Op],
    op_nodes: &[usize],
    nodes: &[(&'static NodeSpec, u16)],
    lines: &[NodeLine],
) -> Vec<(usize, Box<[u16]>)> {
    let first_tex_coord = nodes.iter().position(|(s, _)| s.kind == NodeKind::TexCoord);
    // The nodes that line `l`'s input `only` (or all its inputs) link to, and for a texture
    // whose vector is not given, the Texture Coordinate node it reads instead.
    let links = |l: usize, only: Option<&str>| -> Vec<usize> {
        let given = |name: &str| {
            lines[l].tokens[2..]
                .iter()
                .any(|(t, _)| t.split_once('=').is_some_and(|(n, _)| n == name))
        };
        let implicit =
            nodes[l].0.inputs.iter().any(|&(name, _, default)| {
                matches!(default, spec::Default::Generated | spec::Default::Uv) && !given(name)
            });
        lines[l].tokens[2..]
            .iter()
            .filter_map(|(t, _)| t.split_once("=@"))
            .filter(|(name, _)| only.is_none_or(|o| *name == o))
            .filter_map(|(_, link)| link.split_once('.').map_or(link, |(n, _)| n).parse().ok())
            .chain(first_tex_coord.filter(|_| implicit && only.is_none()))
            .collect()
    };
    let mut cones = Vec::new();
    for (i, op) in ops.iter().enumerate() {
        if !matches!(op, Op::Bump { .. }) {
            continue;
        }
        let mut wanted = vec![false; lines.len()];
        let mut stack = links(op_nodes[i], Some("height"));
        while let Some(n) = stack.pop() {
            if n < wanted.len() && !wanted[n] {
                wanted[n] = true;
                stack.extend(links(n, None));
            }
        }
        let cone = (0..i)
            .filter(|&k| wanted[op_nodes[k]] && !matches!(ops[k], Op::Bump { .. }))
            .map(|k| k as u16)
            .collect();
        cones.push((i, cone));
    }
    cones
}

impl Compiler<'_> {
    fn node(&mut self, index: usize, line: &NodeLine) -> Result<(), String> {
        let tokens = &line.tokens;
        let number = tokens.first().map(|t| t.0.as_str()).unwrap_or("");
        if number.parse::<usize>().ok() != Some(index) {
            return Err(format!("expected the node number {index} first, found `{number}`"));
        }
        let Some((type_name, _)) = tokens.get(1) else {
            return Err("expected a node type after the number".into());
        };
        let spec = spec::find(type_name)?;
        let mut given: Vec<(&str, &str, Span)> = Vec::new();
        for (token, span) in &tokens[2..] {
            let Some((name, value)) = token.split_once('=') else {
                return Err(format!("expected name=value, found `{token}`"));
            };
            if given.iter().any(|g| g.0 == name) {
                return Err(format!("`{name}` is given twice"));
            }
            given.push((name, value, *span));
        }
        for (name, _, _) in &given {
            let known = spec.inputs.iter().any(|i| i.0 == *name) || spec.props.iter().any(|p| p.name() == *name);
            if !known {
                return Err(format!(
                    "{} has no input or setting `{name}` ({})",
                    spec.name,
                    spec.describe()
                ));
            }
        }
        let out = self.registers;
        if out + spec.outputs.len() > MAX_REGISTERS {
            return Err(format!("the graph needs more than {MAX_REGISTERS} registers"));
        }
        let (image, slots) = self.resources(spec, &given)?;
        let node = NodeArgs {
            spec,
            given: &given,
            compiler: self,
            image,
            slots,
        };
        let mut terms = Vec::new();
        if spec.kind == NodeKind::Output {
            // Its colour and its surface are the program's.
            let surface = node.value("surface").map(|_| node.shader("surface")).transpose()?;
            let color = (node.value("color").is_some() || surface.is_none())
                .then(|| node.input("color"))
                .transpose()?;
            let normal = node.value("normal").map(|_| node.input("normal")).transpose()?;
            self.output = color;
            self.surface = surface;
            self.default_normal = normal;
        } else if spec.kind.is_shader() {
            terms = self.shader_node(spec, &given)?;
        } else {
            let op = node.op(out as u16)?;
            self.ops.push(op);
        }
        self.op_nodes.resize(self.ops.len(), index);
        // A shader's output register is never read: the terms stand for it.
        self.registers += spec.outputs.len();
        self.nodes.push((spec, out as u16));
        self.shaders.push(terms);
        Ok(())
    }

    /// What a node line loads or reads besides its operands: an Image or Environment
    /// Texture's image, an attribute's slot (Attribute, Color Attribute, a named UV Map),
    /// and a Geometry node's Pointiness and Random Per Island slots (attributes the
    /// exporter computed, as Cycles computes them when the scene loads).
    #[allow(clippy::type_complexity)] // the two kinds of resources a node line may have
    fn resources(
        &mut self,
        spec: &NodeSpec,
        given: &[(&str, &str, Span)],
    ) -> Result<(Option<u32>, [Option<u8>; 2]), String> {
        let image = match spec.kind {
            NodeKind::TexImage | NodeKind::TexEnvironment => Some(self.load_image(spec, given)?),
            NodeKind::Attribute | NodeKind::VertexColor => Some(self.attribute_slot(spec, given)?),
            NodeKind::UvMap => match given.iter().find(|g| g.0 == "uv_map").map(|g| decode_path(g.1)) {
                Some(name) if !name.is_empty() => Some(self.named_slot(name)?),
                _ => None,
            },
            _ => None,
        };
        let mut slots = [None; 2];
        if spec.kind == NodeKind::Geometry {
            for (slot, (flag, name)) in slots.iter_mut().zip(GEOMETRY_ATTRIBUTES) {
                if given.iter().any(|g| g.0 == flag && g.1 == "1") {
                    *slot = Some(self.named_slot(name.to_string())? as u8);
                }
            }
        }
        Ok((image, slots))
    }

    /// A register for an op the compiler adds (a Mix Shader's weights).
    fn temp(&mut self) -> Result<u16, String> {
        if self.registers >= MAX_REGISTERS {
            return Err(format!("the graph needs more than {MAX_REGISTERS} registers"));
        }
        self.registers += 1;
        Ok((self.registers - 1) as u16)
    }

    /// The image an Image or Environment Texture line names, loaded as its colour space
    /// and alpha mode say.
    fn load_image(&mut self, spec: &NodeSpec, given: &[(&str, &str, Span)]) -> Result<u32, String> {
        let value = |name: &str| given.iter().find(|g| g.0 == name).map(|g| decode_path(g.1));
        let path = value("image").ok_or_else(|| format!("{} needs its image=<path>", spec.name))?;
        let params = image::params(value)?;
        let load = self.load.as_mut().ok_or("images cannot be loaded here")?;
        load(&path, params)
    }

    /// The slot of the attribute an Attribute (`name`) or Color Attribute (`layer_name`;
    /// empty: the mesh's default colour attribute, slot name "") line reads.
    fn attribute_slot(&mut self, spec: &NodeSpec, given: &[(&str, &str, Span)]) -> Result<u32, String> {
        let key = if spec.kind == NodeKind::Attribute {
            "name"
        } else {
            "layer_name"
        };
        let name = decode_path(given.iter().find(|g| g.0 == key).map_or("", |g| g.1));
        self.named_slot(name)
    }

    /// The slot of the mesh attribute `name`, added if new.
    fn named_slot(&mut self, name: String) -> Result<u32, String> {
        if let Some(k) = self.attributes.iter().position(|a| *a == name) {
            return Ok(k as u32);
        }
        if self.attributes.len() == MAX_ATTRIBUTES {
            return Err(format!("the graph reads more than {MAX_ATTRIBUTES} attributes"));
        }
        self.attributes.push(name);
        Ok(self.attributes.len() as u32 - 1)
    }

    /// The register of `@node.Output` and the conversion into an input of kind `want`.
    fn link(&self, link: &str, want: Kind) -> Result<Operand, String> {
        let (node, output) = link
            .split_once('.')
            .ok_or_else(|| format!("expected @node.Output, found `@{link}`"))?;
        let node: usize = node
            .parse()
            .map_err(|_| format!("expected a node number in `@{link}`"))?;
        let Some(&(spec, first)) = self.nodes.get(node) else {
            return Err(format!("`@{link}` links to node {node}, which is not an earlier line"));
        };
        // Blender's output names have spaces, written %20.
        let output = decode_path(output);
        let Some(k) = spec.outputs.iter().position(|o| o.0 == output) else {
            let names: Vec<_> = spec.outputs.iter().map(|o| o.0).collect();
            return Err(format!(
                "{} has no output `{output}` (it has {})",
                spec.name,
                names.join(", ")
            ));
        };
        let from = spec.outputs[k].1;
        if (from == Kind::Shader) != (want == Kind::Shader) {
            return Err(if from == Kind::Shader {
                format!("`@{link}` is a shader, which only a shader input takes")
            } else {
                format!("`@{link}` is a value, where a shader was expected")
            });
        }
        let conversion = match (from, want) {
            (Kind::Color, Kind::Float) => Conversion::Luminance,
            (Kind::Vector, Kind::Float) => Conversion::Average,
            _ => Conversion::None,
        };
        Ok(Operand::Reg(first + k as u16, conversion))
    }
}

/// One node line being compiled: its spec and the name=value pairs it gave.
struct NodeArgs<'a, 'l> {
    spec: &'static NodeSpec,
    given: &'a [(&'a str, &'a str, Span)],
    compiler: &'a Compiler<'l>,
    /// An Image or Environment Texture's image, loaded; an attribute's slot.
    image: Option<u32>,
    /// A Geometry node's Pointiness and Random Per Island attribute slots.
    slots: [Option<u8>; 2],
}

impl NodeArgs<'_, '_> {
    fn value(&self, name: &str) -> Option<&str> {
        self.given.iter().find(|g| g.0 == name).map(|g| g.1)
    }

    /// Input `name`: a link, a constant, or its default.
    fn input(&self, name: &str) -> Result<Operand, String> {
        let &(_, kind, default) = self
            .spec
            .inputs
            .iter()
            .find(|i| i.0 == name)
            .ok_or_else(|| format!("{} has no input `{name}`", self.spec.name))?;
        match self.value(name) {
            None => match default {
                spec::Default::Value(v) => Ok(Operand::Const(Vec3::from(v))),
                // Textures read Generated coordinates (images: UV) when their Vector is not
                // linked.
                spec::Default::Generated => Ok(Operand::Reg(self.tex_coord()? + 1, Conversion::None)),
                spec::Default::Uv => Ok(Operand::Reg(self.tex_coord()?, Conversion::None)),
                spec::Default::Unlinked | spec::Default::Position => {
                    Err(format!("{} reads {name} only when it is linked", self.spec.name))
                }
            },
            Some(v) if v.starts_with('@') => self.compiler.link(&v[1..], kind),
            Some(v) => constant(v, kind)
                .map(Operand::Const)
                .map_err(|e| format!("{name}: {e}")),
        }
    }

    /// The first register of the graph's first Texture Coordinate node (for an unlinked
    /// texture vector), so the exporter writes one when it needs it.
    fn tex_coord(&self) -> Result<u16, String> {
        let tex_coord = self.compiler.nodes.iter().find(|(s, _)| s.kind == NodeKind::TexCoord);
        tex_coord.map(|&(_, first)| first).ok_or_else(|| {
            format!(
                "{}'s vector is not linked: a Texture Coordinate node must come before it",
                self.spec.name
            )
        })
    }

    /// The spec of setting `name` (the compiler asks only for its node type's settings).
    fn prop(&self, name: &str) -> Result<&'static Prop, String> {
        let spec = self.spec;
        spec.props
            .iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| format!("{} has no setting `{name}`", spec.name))
    }

    /// Input `name` of a node that holds a constant (Value, RGB): a link is an error.
    fn constant(&self, name: &str) -> Result<Vec3, String> {
        match self.input(name)? {
            Operand::Const(v) => Ok(v),
            Operand::Reg(..) => Err(format!("{}'s {name} is a constant, not a link", self.spec.name)),
        }
    }

    /// A Map Range's inputs: the one it maps (`first`), the two ranges and the steps.
    fn range_inputs(&self, first: &str) -> Result<[Operand; 6], String> {
        let names = [first, "from_min", "from_max", "to_min", "to_max", "steps"];
        let mut inputs = [Operand::Const(Vec3::ZERO); 6];
        for (input, name) in inputs.iter_mut().zip(names) {
            *input = self.input(name)?;
        }
        Ok(inputs)
    }

    /// Setting `name`: one of its words, or its default.
    fn word(&self, name: &str) -> Result<&'static str, String> {
        let &Prop::Word(_, choices) = self.prop(name)? else {
            return Err(format!("{} setting `{name}` is not a word", self.spec.name));
        };
        match self.value(name) {
            None => Ok(choices[0]),
            Some(v) => choices
                .iter()
                .find(|c| **c == v)
                .copied()
                .ok_or_else(|| format!("{name} must be one of {}, found `{v}`", choices.join(", "))),
        }
    }

    /// Setting `name`: 0 or 1, or its default.
    fn flag(&self, name: &str) -> Result<bool, String> {
        let &Prop::Flag(_, default) = self.prop(name)? else {
            return Err(format!("{} setting `{name}` is not a flag", self.spec.name));
        };
        match self.value(name) {
            None => Ok(default),
            Some("0") => Ok(false),
            Some("1") => Ok(true),
            Some(v) => Err(format!("{name} must be 0 or 1, found `{v}`")),
        }
    }

    /// The op of this node (the Output node has none). Longer than 80 lines: one short
    /// arm per node type, beside each other so that a new node is one more arm.
    fn op(&self, out: u16) -> Result<Op, String> {
        let i = |name| self.input(name);
        Ok(match self.spec.kind {
            NodeKind::Output => return Err("the Output node has no op".into()),
            NodeKind::BsdfDiffuse
            | NodeKind::BsdfGlossy
            | NodeKind::BsdfGlass
            | NodeKind::BsdfRefraction
            | NodeKind::BsdfTransparent
            | NodeKind::BsdfTranslucent
            | NodeKind::Emission
            | NodeKind::BsdfPrincipled
            | NodeKind::MixShader
            | NodeKind::AddShader
            | NodeKind::BsdfMetallic
            | NodeKind::BsdfSheen
            | NodeKind::Holdout
            | NodeKind::Background => return Err(format!("{} is a shader, which has no op", self.spec.name)),
            NodeKind::TexCoord => Op::TexCoord {
                out,
                extra: true,
                object: self.value("object_matrix").map(object_matrix).transpose()?,
            },
            NodeKind::Geometry => Op::Geometry {
                out,
                tangent: true,
                pointiness: self.slots[0],
                island: self.slots[1],
            },
            NodeKind::LightPath => Op::LightPath { out },
            NodeKind::Fresnel => Op::Fresnel {
                ior: i("ior")?,
                normal: self.value("normal").map(|_| i("normal")).transpose()?,
                out,
            },
            NodeKind::Blackbody | NodeKind::Wavelength => Op::LightColor {
                wavelength: self.spec.kind == NodeKind::Wavelength,
                value: i(if self.spec.kind == NodeKind::Wavelength {
                    "wavelength"
                } else {
                    "temperature"
                })?,
                out,
            },
            NodeKind::RgbCurve | NodeKind::VectorCurve | NodeKind::FloatCurve => {
                let input = match self.spec.kind {
                    NodeKind::RgbCurve => "color",
                    NodeKind::VectorCurve => "vector",
                    _ => "value",
                };
                let table = curve_table(self.value("table").ok_or("a curve needs its table")?)?;
                let range = self.value("range").ok_or("a curve needs its range=min,max")?;
                let bad = || format!("expected range=min,max with min < max, found `{range}`");
                let (lo, hi) = range.split_once(',').ok_or_else(bad)?;
                let (min_x, max_x) = (
                    lo.parse::<f32>().map_err(|_| bad())?,
                    hi.parse::<f32>().map_err(|_| bad())?,
                );
                if !(min_x.is_finite() && max_x.is_finite() && min_x < max_x) {
                    return Err(bad());
                }
                Op::Curves {
                    fac: i("fac")?,
                    input: i(input)?,
                    table,
                    min_x,
                    max_x,
                    extrapolate: self.flag("extrapolate")?,
                    out,
                }
            }
            NodeKind::Bump => Op::Bump {
                height: i("height")?,
                strength: i("strength")?,
                distance: i("distance")?,
                invert: self.flag("invert")?,
                normal: self.value("normal").map(|_| i("normal")).transpose()?,
                out,
            },
            NodeKind::LayerWeight => Op::LayerWeight {
                blend: i("blend")?,
                normal: self.value("normal").map(|_| i("normal")).transpose()?,
                out,
            },
            NodeKind::Value => Op::Constant {
                value: self.constant("value")?,
                out,
            },
            NodeKind::Rgb => Op::Constant {
                value: self.constant("color")?,
                out,
            },
            NodeKind::Math => Op::Math {
                op: {
                    let name = self.word("operation")?;
                    MathOp::ALL.iter().find(|m| m.0 == name).map_or(MathOp::Add, |m| m.1)
                },
                clamp: self.flag("use_clamp")?,
                a: i("a")?,
                b: i("b")?,
                c: i("c")?,
                out,
            },
            NodeKind::Mix | NodeKind::MixRgb => self.mix(out)?,
            NodeKind::Invert => Op::Invert {
                factor: i("fac")?,
                color: i("color")?,
                out,
            },
            NodeKind::SeparateXyz | NodeKind::SeparateColor => Op::Separate {
                value: i(if self.spec.kind == NodeKind::SeparateXyz {
                    "vector"
                } else {
                    "color"
                })?,
                model: match self.spec.kind {
                    NodeKind::SeparateColor => ColorModel::from_word(self.word("mode")?),
                    _ => ColorModel::Rgb,
                },
                out,
            },
            NodeKind::CombineXyz => Op::Combine {
                x: i("x")?,
                y: i("y")?,
                z: i("z")?,
                model: ColorModel::Rgb,
                out,
            },
            NodeKind::CombineColor => Op::Combine {
                x: i("red")?,
                y: i("green")?,
                z: i("blue")?,
                model: ColorModel::from_word(self.word("mode")?),
                out,
            },
            NodeKind::RgbToBw => Op::RgbToBw {
                color: i("color")?,
                out,
            },
            NodeKind::Clamp => Op::Clamp {
                range: self.word("clamp_type")? == "RANGE",
                value: i("value")?,
                min: i("min")?,
                max: i("max")?,
                out,
            },
            NodeKind::ValToRgb => {
                let interpolation = self.word("interpolation")?;
                let table = match (self.value("table"), self.value("stops")) {
                    // Baked by Blender: any interpolation and colour mode.
                    (Some(table), _) => ramp_table(table)?,
                    (None, Some(stops)) if matches!(interpolation, "LINEAR" | "EASE" | "CONSTANT") => {
                        let stops = ramp_stops(stops)?;
                        (0..RAMP_TABLE_SIZE)
                            .map(|k| colorband(&stops, interpolation, k as f32 / (RAMP_TABLE_SIZE - 1) as f32))
                            .collect()
                    }
                    _ => {
                        return Err(format!(
                            "ValToRGB ({interpolation}) needs its table (or stops, for LINEAR, EASE or CONSTANT)"
                        ))
                    }
                };
                Op::Ramp {
                    fac: i("fac")?,
                    table,
                    interpolate: interpolation != "CONSTANT",
                    out,
                }
            }
            NodeKind::TexImage => image::compile(self, self.image.ok_or("TexImage without its image")?, out)?,
            NodeKind::Mapping => Op::Mapping {
                kind: match self.word("vector_type")? {
                    "TEXTURE" => MappingKind::Texture,
                    "VECTOR" => MappingKind::Vector,
                    "NORMAL" => MappingKind::Normal,
                    _ => MappingKind::Point,
                },
                vector: i("vector")?,
                location: i("location")?,
                rotation: i("rotation")?,
                scale: i("scale")?,
                out,
            },
            NodeKind::VectorMath => Op::VectorMath {
                op: {
                    let name = self.word("operation")?;
                    VectorOp::ALL
                        .iter()
                        .find(|o| o.0 == name)
                        .map_or(VectorOp::Add, |o| o.1)
                },
                a: i("a")?,
                b: i("b")?,
                c: i("c")?,
                scale: i("scale")?,
                out,
            },
            NodeKind::Gamma => Op::Gamma {
                color: i("color")?,
                gamma: i("gamma")?,
                out,
            },
            NodeKind::BrightContrast => Op::BrightContrast {
                color: i("color")?,
                bright: i("bright")?,
                contrast: i("contrast")?,
                out,
            },
            NodeKind::HueSaturation => Op::HueSaturation {
                hue: i("hue")?,
                saturation: i("saturation")?,
                value: i("value")?,
                fac: i("fac")?,
                color: i("color")?,
                out,
            },
            NodeKind::MapRange => Op::MapRange {
                kind: range_kind(self.word("interpolation_type")?),
                clamp: self.flag("clamp")?,
                inputs: self.range_inputs("value")?,
                out,
            },
            NodeKind::TexChecker => Op::Checker {
                vector: i("vector")?,
                color1: i("color1")?,
                color2: i("color2")?,
                scale: i("scale")?,
                out,
            },
            NodeKind::TexNoise
            | NodeKind::TexWhiteNoise
            | NodeKind::TexVoronoi
            | NodeKind::TexGradient
            | NodeKind::TexMagic
            | NodeKind::TexWave
            | NodeKind::TexBrick
            | NodeKind::TexGabor => procedural::compile(self, out)?,
            NodeKind::Attribute | NodeKind::VertexColor => Op::Attribute {
                slot: self.image.ok_or("an attribute without its slot")? as u8,
                vertex_color: self.spec.kind == NodeKind::VertexColor,
                out,
            },
            NodeKind::NormalMap => Op::NormalMap {
                space: normal_map::NormalMapSpace::from_word(self.word("space")?),
                color: i("color")?,
                strength: i("strength")?,
                out,
            },
            NodeKind::ObjectInfo => Op::ObjectInfo { out },
            NodeKind::Tangent => Op::Tangent {
                kind: match (self.word("direction_type")?, self.word("axis")?) {
                    ("UV_MAP", _) => input::TangentKind::UvMap,
                    (_, "X") => input::TangentKind::RadialX,
                    (_, "Y") => input::TangentKind::RadialY,
                    _ => input::TangentKind::RadialZ,
                },
                out,
            },
            NodeKind::UvMap => Op::UvMap {
                slot: self.image.map(|k| k as u8),
                out,
            },
            NodeKind::CameraData => Op::CameraData { out },
            NodeKind::VectorRotate => Op::VectorRotate {
                kind: input::RotateKind::from_word(self.word("rotation_type")?),
                invert: self.flag("invert")?,
                inputs: [i("vector")?, i("center")?, i("axis")?, i("angle")?, i("rotation")?],
                out,
            },
            NodeKind::VectorTransform => Op::VectorTransform {
                kind: match self.word("vector_type")? {
                    "POINT" => input::TransformKind::Point,
                    "NORMAL" => input::TransformKind::Normal,
                    _ => input::TransformKind::Vector,
                },
                from: input::Space::from_word(self.word("convert_from")?),
                to: input::Space::from_word(self.word("convert_to")?),
                vector: i("vector")?,
                out,
            },
            NodeKind::MapRangeVector => Op::MapRangeVector {
                kind: range_kind(self.word("interpolation_type")?),
                clamp: self.flag("clamp")?,
                inputs: self.range_inputs("vector")?,
                out,
            },
            NodeKind::TexEnvironment => {
                environment::compile(self, self.image.ok_or("TexEnvironment without its image")?, out)?
            }
            NodeKind::TexSky => sky::compile(self, out)?,
        })
    }

    /// Mix (its data type picks colour blends or linear interpolation) and MixRGB.
    fn mix(&self, out: u16) -> Result<Op, String> {
        let i = |name| self.input(name);
        if self.spec.kind == NodeKind::MixRgb {
            let blend = self.word("blend_type")?;
            return Ok(Op::MixColor {
                blend: Blend::ALL.iter().find(|b| b.0 == blend).map_or(Blend::Mix, |b| b.1),
                clamp_factor: true,
                clamp_result: self.flag("use_clamp")?,
                factor: i("fac")?,
                a: i("color1")?,
                b: i("color2")?,
                out,
            });
        }
        let clamp_factor = self.flag("clamp_factor")?;
        match self.word("data_type")? {
            "RGBA" => {
                let blend = self.word("blend_type")?;
                Ok(Op::MixColor {
                    blend: Blend::ALL.iter().find(|b| b.0 == blend).map_or(Blend::Mix, |b| b.1),
                    clamp_factor,
                    clamp_result: self.flag("clamp_result")?,
                    factor: i("factor")?,
                    a: i("a")?,
                    b: i("b")?,
                    out,
                })
            }
            "VECTOR" if self.word("factor_mode")? == "NON_UNIFORM" => Ok(Op::MixVector {
                clamp_factor,
                factor: i("factor_vector")?,
                a: i("a")?,
                b: i("b")?,
                out,
            }),
            _ => Ok(Op::MixLinear {
                clamp_factor,
                factor: i("factor")?,
                a: i("a")?,
                b: i("b")?,
                out,
            }),
        }
    }
}

/// Map Range's interpolation by Blender's name.
fn range_kind(word: &str) -> RangeKind {
    match word {
        "STEPPED" => RangeKind::Stepped,
        "SMOOTHSTEP" => RangeKind::Smoothstep,
        "SMOOTHERSTEP" => RangeKind::Smootherstep,
        _ => RangeKind::Linear,
    }
}

/// A Texture Coordinate's `object_matrix`: the first three rows of the world-to-object
/// matrix of its object, 12 numbers separated by commas, row by row.
fn object_matrix(text: &str) -> Result<Mat4, String> {
    let v: Option<Vec<f32>> = text.split(',').map(|x| x.parse().ok()).collect();
    match v {
        Some(v) if v.len() == 12 && v.iter().all(|x| x.is_finite()) => {
            let mut rows = [0.0; 16];
            rows[..12].copy_from_slice(&v);
            rows[15] = 1.0;
            Ok(Mat4::from_cols_array(&rows).transpose())
        }
        _ => Err(format!(
            "expected object_matrix=12 numbers (3 rows of 4) separated by `,`, found `{text}`"
        )),
    }
}

/// A constant written in a node line: one number (a float, or grey) or three (a colour or
/// vector; a fourth, alpha, is dropped).
fn constant(text: &str, kind: Kind) -> Result<Vec3, String> {
    let parts: Result<Vec<f32>, _> = text.split(',').map(str::parse::<f32>).collect();
    let parts = parts.map_err(|_| format!("expected a number or x,y,z, found `{text}`"))?;
    if parts.iter().any(|v| !v.is_finite()) {
        return Err(format!("expected finite numbers, found `{text}`"));
    }
    match (parts.as_slice(), kind) {
        (&[v], _) => Ok(Vec3::splat(v)),
        (&[x, y, z] | &[x, y, z, _], Kind::Color | Kind::Vector) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("expected {}, found `{text}`", kind.noun())),
    }
}

#[cfg(test)]
mod tests;
