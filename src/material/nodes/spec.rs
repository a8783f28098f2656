//! The node types a `material_nodes` block may use: for each, its inputs (kind and
//! Blender's default), its outputs in register order, and its settings.

/// The kind of a socket, which decides the implicit conversions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Float,
    Vector,
    Color,
    /// A closure: a BSDF, an emission, or a Mix/Add of them.
    Shader,
}

impl Kind {
    pub fn noun(self) -> &'static str {
        match self {
            Kind::Float => "a number",
            Kind::Vector => "a number or x,y,z",
            Kind::Color => "a number or r,g,b",
            Kind::Shader => "a link to a shader",
        }
    }
}

/// An unlinked input's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Default {
    Value([f32; 3]),
    /// Procedural textures' vectors read Generated coordinates...
    Generated,
    /// ... and images' read the UV.
    Uv,
    /// Read only when linked (a shader's normal, a shader input): unlinked, the shading
    /// point's own normal or no closure.
    Unlinked,
    /// Unlinked, the shading point's position (Cycles' `LINK_POSITION`; for the world
    /// background, the ray's direction): the op reads it itself.
    Position,
}

/// A setting: a word among choices (the first is the default), a 0/1 flag, or a text in
/// its own syntax (an image's path, a ColorRamp's stops).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Prop {
    Word(&'static str, &'static [&'static str]),
    Flag(&'static str, bool),
    Text(&'static str),
}

impl Prop {
    pub fn name(&self) -> &'static str {
        match self {
            Prop::Word(n, _) | Prop::Flag(n, _) | Prop::Text(n) => n,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    Output,
    TexCoord,
    Value,
    Rgb,
    Math,
    Mix,
    MixRgb,
    Invert,
    SeparateXyz,
    CombineXyz,
    SeparateColor,
    CombineColor,
    RgbToBw,
    Clamp,
    TexChecker,
    ValToRgb,
    TexImage,
    Mapping,
    Gamma,
    BrightContrast,
    HueSaturation,
    MapRange,
    VectorMath,
    Geometry,
    Fresnel,
    LayerWeight,
    LightPath,
    Bump,
    RgbCurve,
    VectorCurve,
    FloatCurve,
    Blackbody,
    Wavelength,
    BsdfDiffuse,
    BsdfGlossy,
    BsdfGlass,
    BsdfRefraction,
    BsdfTransparent,
    BsdfTranslucent,
    Emission,
    BsdfPrincipled,
    MixShader,
    AddShader,
    BsdfMetallic,
    TexNoise,
    TexWhiteNoise,
    TexVoronoi,
    TexGradient,
    TexMagic,
    TexWave,
    TexBrick,
    TexGabor,
    NormalMap,
    Attribute,
    VertexColor,
    BsdfSheen,
    ObjectInfo,
    UvMap,
    CameraData,
    VectorRotate,
    VectorTransform,
    MapRangeVector,
    Tangent,
    Holdout,
    Background,
    TexEnvironment,
    TexSky,
}

impl NodeKind {
    /// Whether the node is a closure or combines closures (its output is a shader).
    pub fn is_shader(self) -> bool {
        use NodeKind::*;
        matches!(
            self,
            BsdfDiffuse
                | BsdfGlossy
                | BsdfGlass
                | BsdfRefraction
                | BsdfTransparent
                | BsdfTranslucent
                | Emission
                | BsdfPrincipled
                | MixShader
                | AddShader
                | BsdfMetallic
                | BsdfSheen
                | Holdout
                | Background
        )
    }
}

pub struct NodeSpec {
    /// Blender's type name without the `ShaderNode` prefix.
    pub name: &'static str,
    pub kind: NodeKind,
    pub inputs: &'static [(&'static str, Kind, Default)],
    pub outputs: &'static [(&'static str, Kind)],
    pub props: &'static [Prop],
}

impl NodeSpec {
    /// The names it takes, for error messages.
    pub fn describe(&self) -> String {
        let inputs = self.inputs.iter().map(|i| i.0);
        let props = self.props.iter().map(Prop::name);
        let names: Vec<_> = inputs.chain(props).collect();
        if names.is_empty() {
            "it takes none".into()
        } else {
            format!("it takes {}", names.join(", "))
        }
    }
}

const fn v(x: f32) -> Default {
    Default::Value([x, x, x])
}

const fn c(r: f32, g: f32, b: f32) -> Default {
    Default::Value([r, g, b])
}

use Kind::{Color, Float, Shader, Vector};

const NORMAL: (&str, Kind, Default) = ("normal", Vector, Default::Unlinked);
/// An anisotropic BSDF's tangent: unlinked, Cycles' default, the radial tangent around the
/// object's Z axis (a Tangent node's).
const TANGENT: (&str, Kind, Default) = ("tangent", Vector, Default::Unlinked);

/// The curve nodes' settings: the curves baked over `range` (min,max of x) as Blender
/// evaluates them, and whether they extend past it linearly.
const CURVE_PROPS: &[Prop] = &[
    Prop::Text("table"),
    Prop::Text("range"),
    Prop::Flag("extrapolate", true),
];

const MATH_OPS: &[&str] = &[
    "ADD",
    "SUBTRACT",
    "MULTIPLY",
    "DIVIDE",
    "MULTIPLY_ADD",
    "POWER",
    "LOGARITHM",
    "SQRT",
    "INVERSE_SQRT",
    "ABSOLUTE",
    "EXPONENT",
    "MINIMUM",
    "MAXIMUM",
    "LESS_THAN",
    "GREATER_THAN",
    "SIGN",
    "COMPARE",
    "SMOOTH_MIN",
    "SMOOTH_MAX",
    "ROUND",
    "FLOOR",
    "CEIL",
    "TRUNC",
    "FRACT",
    "MODULO",
    "FLOORED_MODULO",
    "WRAP",
    "SNAP",
    "PINGPONG",
    "SINE",
    "COSINE",
    "TANGENT",
    "ARCSINE",
    "ARCCOSINE",
    "ARCTANGENT",
    "ARCTAN2",
    "SINH",
    "COSH",
    "TANH",
    "RADIANS",
    "DEGREES",
];

const VECTOR_OPS: &[&str] = &[
    "ADD",
    "SUBTRACT",
    "MULTIPLY",
    "DIVIDE",
    "MULTIPLY_ADD",
    "CROSS_PRODUCT",
    "PROJECT",
    "REFLECT",
    "REFRACT",
    "FACEFORWARD",
    "DOT_PRODUCT",
    "DISTANCE",
    "LENGTH",
    "SCALE",
    "NORMALIZE",
    "SNAP",
    "FLOOR",
    "CEIL",
    "MODULO",
    "WRAP",
    "FRACTION",
    "ABSOLUTE",
    "MINIMUM",
    "MAXIMUM",
    "SINE",
    "COSINE",
    "TANGENT",
];

const BLENDS: &[&str] = &[
    "MIX",
    "DARKEN",
    "MULTIPLY",
    "BURN",
    "LIGHTEN",
    "SCREEN",
    "DODGE",
    "ADD",
    "OVERLAY",
    "SOFT_LIGHT",
    "LINEAR_LIGHT",
    "DIFFERENCE",
    "EXCLUSION",
    "SUBTRACT",
    "DIVIDE",
    "HUE",
    "SATURATION",
    "COLOR",
    "VALUE",
];

/// Noise, White Noise and Voronoi's dimensions (3D first: Blender's default).
const DIMENSIONS: &[&str] = &["3D", "1D", "2D", "4D"];

pub const NODES: &[NodeSpec] = &[
    NodeSpec {
        name: "Output",
        kind: NodeKind::Output,
        inputs: &[
            ("color", Color, v(0.0)),
            ("surface", Shader, Default::Unlinked),
            ("normal", Vector, Default::Unlinked),
        ],
        outputs: &[],
        props: &[],
    },
    NodeSpec {
        name: "TexCoord",
        kind: NodeKind::TexCoord,
        inputs: &[],
        outputs: &[
            ("UV", Vector),
            ("Generated", Vector),
            ("Object", Vector),
            ("Reflection", Vector),
            ("Normal", Vector),
            ("Camera", Vector),
            ("Window", Vector),
        ],
        props: &[Prop::Text("object_matrix")],
    },
    NodeSpec {
        name: "Value",
        kind: NodeKind::Value,
        inputs: &[("value", Float, v(0.5))],
        outputs: &[("Value", Float)],
        props: &[],
    },
    NodeSpec {
        name: "RGB",
        kind: NodeKind::Rgb,
        inputs: &[("color", Color, v(0.5))],
        outputs: &[("Color", Color)],
        props: &[],
    },
    NodeSpec {
        name: "Math",
        kind: NodeKind::Math,
        inputs: &[("a", Float, v(0.5)), ("b", Float, v(0.5)), ("c", Float, v(0.5))],
        outputs: &[("Value", Float)],
        props: &[Prop::Word("operation", MATH_OPS), Prop::Flag("use_clamp", false)],
    },
    NodeSpec {
        name: "Mix",
        kind: NodeKind::Mix,
        inputs: &[
            ("factor", Float, v(0.5)),
            ("a", Color, v(0.5)),
            ("b", Color, v(0.5)),
            ("factor_vector", Vector, v(0.5)),
        ],
        outputs: &[("Result", Color)],
        props: &[
            Prop::Word("data_type", &["FLOAT", "VECTOR", "RGBA"]),
            Prop::Word("blend_type", BLENDS),
            Prop::Flag("clamp_factor", true),
            Prop::Flag("clamp_result", false),
            Prop::Word("factor_mode", &["UNIFORM", "NON_UNIFORM"]),
        ],
    },
    NodeSpec {
        name: "MixRGB",
        kind: NodeKind::MixRgb,
        inputs: &[
            ("fac", Float, v(0.5)),
            ("color1", Color, v(0.5)),
            ("color2", Color, v(0.5)),
        ],
        outputs: &[("Color", Color)],
        props: &[Prop::Word("blend_type", BLENDS), Prop::Flag("use_clamp", false)],
    },
    NodeSpec {
        name: "Invert",
        kind: NodeKind::Invert,
        inputs: &[("fac", Float, v(1.0)), ("color", Color, v(0.0))],
        outputs: &[("Color", Color)],
        props: &[],
    },
    NodeSpec {
        name: "SeparateXYZ",
        kind: NodeKind::SeparateXyz,
        inputs: &[("vector", Vector, v(0.0))],
        outputs: &[("X", Float), ("Y", Float), ("Z", Float)],
        props: &[],
    },
    NodeSpec {
        name: "CombineXYZ",
        kind: NodeKind::CombineXyz,
        inputs: &[("x", Float, v(0.0)), ("y", Float, v(0.0)), ("z", Float, v(0.0))],
        outputs: &[("Vector", Vector)],
        props: &[],
    },
    NodeSpec {
        name: "SeparateColor",
        kind: NodeKind::SeparateColor,
        inputs: &[("color", Color, c(0.8, 0.8, 0.8))],
        outputs: &[("Red", Float), ("Green", Float), ("Blue", Float)],
        props: &[Prop::Word("mode", &["RGB", "HSV", "HSL"])],
    },
    NodeSpec {
        name: "CombineColor",
        kind: NodeKind::CombineColor,
        inputs: &[
            ("red", Float, v(0.0)),
            ("green", Float, v(0.0)),
            ("blue", Float, v(0.0)),
        ],
        outputs: &[("Color", Color)],
        props: &[Prop::Word("mode", &["RGB", "HSV", "HSL"])],
    },
    NodeSpec {
        name: "RGBToBW",
        kind: NodeKind::RgbToBw,
        inputs: &[("color", Color, v(0.5))],
        outputs: &[("Val", Float)],
        props: &[],
    },
    NodeSpec {
        name: "Clamp",
        kind: NodeKind::Clamp,
        inputs: &[("value", Float, v(1.0)), ("min", Float, v(0.0)), ("max", Float, v(1.0))],
        outputs: &[("Result", Float)],
        props: &[Prop::Word("clamp_type", &["MINMAX", "RANGE"])],
    },
    NodeSpec {
        name: "TexChecker",
        kind: NodeKind::TexChecker,
        inputs: &[
            ("vector", Vector, Default::Generated),
            ("color1", Color, v(0.8)),
            ("color2", Color, v(0.2)),
            ("scale", Float, v(5.0)),
        ],
        outputs: &[("Color", Color), ("Fac", Float)],
        props: &[],
    },
    NodeSpec {
        name: "TexImage",
        kind: NodeKind::TexImage,
        inputs: &[("vector", Vector, Default::Uv)],
        outputs: &[("Color", Color), ("Alpha", Float)],
        props: &[
            Prop::Text("image"),
            Prop::Text("colorspace"),
            Prop::Word("extension", &["REPEAT", "EXTEND", "CLIP", "MIRROR"]),
            Prop::Word("interpolation", &["Linear", "Closest", "Cubic", "Smart"]),
            Prop::Word("projection", &["FLAT", "BOX", "SPHERE", "TUBE"]),
            Prop::Text("projection_blend"),
            Prop::Word("alpha_mode", &["STRAIGHT", "PREMUL", "CHANNEL_PACKED", "NONE"]),
        ],
    },
    NodeSpec {
        name: "Mapping",
        kind: NodeKind::Mapping,
        inputs: &[
            ("vector", Vector, v(0.0)),
            ("location", Vector, v(0.0)),
            ("rotation", Vector, v(0.0)),
            ("scale", Vector, v(1.0)),
        ],
        outputs: &[("Vector", Vector)],
        props: &[Prop::Word("vector_type", &["POINT", "TEXTURE", "VECTOR", "NORMAL"])],
    },
    NodeSpec {
        name: "VectorMath",
        kind: NodeKind::VectorMath,
        inputs: &[
            ("a", Vector, v(0.0)),
            ("b", Vector, v(0.0)),
            ("c", Vector, v(0.0)),
            ("scale", Float, v(1.0)),
        ],
        outputs: &[("Vector", Vector), ("Value", Float)],
        props: &[Prop::Word("operation", VECTOR_OPS)],
    },
    NodeSpec {
        name: "Gamma",
        kind: NodeKind::Gamma,
        inputs: &[("color", Color, v(1.0)), ("gamma", Float, v(1.0))],
        outputs: &[("Color", Color)],
        props: &[],
    },
    NodeSpec {
        name: "BrightContrast",
        kind: NodeKind::BrightContrast,
        inputs: &[
            ("color", Color, v(1.0)),
            ("bright", Float, v(0.0)),
            ("contrast", Float, v(0.0)),
        ],
        outputs: &[("Color", Color)],
        props: &[],
    },
    NodeSpec {
        name: "HueSaturation",
        kind: NodeKind::HueSaturation,
        inputs: &[
            ("hue", Float, v(0.5)),
            ("saturation", Float, v(1.0)),
            ("value", Float, v(1.0)),
            ("fac", Float, v(1.0)),
            ("color", Color, c(0.8, 0.8, 0.8)),
        ],
        outputs: &[("Color", Color)],
        props: &[],
    },
    NodeSpec {
        name: "MapRange",
        kind: NodeKind::MapRange,
        inputs: &[
            ("value", Float, v(1.0)),
            ("from_min", Float, v(0.0)),
            ("from_max", Float, v(1.0)),
            ("to_min", Float, v(0.0)),
            ("to_max", Float, v(1.0)),
            ("steps", Float, v(4.0)),
        ],
        outputs: &[("Result", Float)],
        props: &[
            Prop::Word(
                "interpolation_type",
                &["LINEAR", "STEPPED", "SMOOTHSTEP", "SMOOTHERSTEP"],
            ),
            Prop::Flag("clamp", true),
        ],
    },
    NodeSpec {
        name: "ValToRGB",
        kind: NodeKind::ValToRgb,
        inputs: &[("fac", Float, v(0.5))],
        outputs: &[("Color", Color), ("Alpha", Float)],
        props: &[
            Prop::Word("interpolation", &["LINEAR", "EASE", "CONSTANT", "B_SPLINE", "CARDINAL"]),
            Prop::Text("stops"),
            Prop::Text("table"),
        ],
    },
    NodeSpec {
        name: "NewGeometry",
        kind: NodeKind::Geometry,
        inputs: &[],
        outputs: &[
            ("Position", Vector),
            ("Normal", Vector),
            ("True Normal", Vector),
            ("Incoming", Vector),
            ("Backfacing", Float),
            ("Tangent", Vector),
            ("Parametric", Vector),
            ("Pointiness", Float),
            ("Random Per Island", Float),
        ],
        props: &[Prop::Flag("pointiness", false), Prop::Flag("random_per_island", false)],
    },
    NodeSpec {
        name: "Fresnel",
        kind: NodeKind::Fresnel,
        inputs: &[("ior", Float, v(1.5)), NORMAL],
        outputs: &[("Fac", Float)],
        props: &[],
    },
    NodeSpec {
        name: "LayerWeight",
        kind: NodeKind::LayerWeight,
        inputs: &[("blend", Float, v(0.5)), NORMAL],
        outputs: &[("Fresnel", Float), ("Facing", Float)],
        props: &[],
    },
    NodeSpec {
        name: "LightPath",
        kind: NodeKind::LightPath,
        inputs: &[],
        outputs: &[
            ("Is Camera Ray", Float),
            ("Is Shadow Ray", Float),
            ("Is Diffuse Ray", Float),
            ("Is Glossy Ray", Float),
            ("Is Singular Ray", Float),
            ("Is Reflection Ray", Float),
            ("Is Transmission Ray", Float),
            ("Ray Length", Float),
            ("Ray Depth", Float),
            ("Diffuse Depth", Float),
            ("Glossy Depth", Float),
            ("Transparent Depth", Float),
            ("Transmission Depth", Float),
        ],
        props: &[],
    },
    NodeSpec {
        name: "Blackbody",
        kind: NodeKind::Blackbody,
        inputs: &[("temperature", Float, v(6500.0))],
        outputs: &[("Color", Color)],
        props: &[],
    },
    NodeSpec {
        name: "Wavelength",
        kind: NodeKind::Wavelength,
        inputs: &[("wavelength", Float, v(500.0))],
        outputs: &[("Color", Color)],
        props: &[],
    },
    NodeSpec {
        name: "RGBCurve",
        kind: NodeKind::RgbCurve,
        inputs: &[("fac", Float, v(1.0)), ("color", Color, v(1.0))],
        outputs: &[("Color", Color)],
        props: CURVE_PROPS,
    },
    NodeSpec {
        name: "VectorCurve",
        kind: NodeKind::VectorCurve,
        inputs: &[("fac", Float, v(1.0)), ("vector", Vector, v(0.0))],
        outputs: &[("Vector", Vector)],
        props: CURVE_PROPS,
    },
    NodeSpec {
        name: "FloatCurve",
        kind: NodeKind::FloatCurve,
        inputs: &[("fac", Float, v(1.0)), ("value", Float, v(1.0))],
        outputs: &[("Value", Float)],
        props: CURVE_PROPS,
    },
    NodeSpec {
        name: "Bump",
        kind: NodeKind::Bump,
        inputs: &[
            ("strength", Float, v(1.0)),
            ("distance", Float, v(0.001)),
            ("filter_width", Float, v(0.1)),
            ("height", Float, v(1.0)),
            NORMAL,
        ],
        outputs: &[("Normal", Vector)],
        props: &[Prop::Flag("invert", false)],
    },
    NodeSpec {
        name: "BsdfDiffuse",
        kind: NodeKind::BsdfDiffuse,
        inputs: &[("color", Color, v(0.8)), ("roughness", Float, v(0.0)), NORMAL],
        outputs: &[("BSDF", Shader)],
        props: &[],
    },
    NodeSpec {
        name: "BsdfGlossy",
        kind: NodeKind::BsdfGlossy,
        inputs: &[
            ("color", Color, v(0.8)),
            ("roughness", Float, v(0.5)),
            NORMAL,
            ("anisotropy", Float, v(0.0)),
            ("rotation", Float, v(0.0)),
            TANGENT,
        ],
        outputs: &[("BSDF", Shader)],
        props: &[Prop::Word("distribution", MICROFACETS)],
    },
    NodeSpec {
        name: "BsdfGlass",
        kind: NodeKind::BsdfGlass,
        inputs: &[
            ("color", Color, v(1.0)),
            ("roughness", Float, v(0.0)),
            ("ior", Float, v(1.5)),
            NORMAL,
            ("thin_film_thickness", Float, v(0.0)),
            ("thin_film_ior", Float, v(1.33)),
        ],
        outputs: &[("BSDF", Shader)],
        props: &[Prop::Word("distribution", MICROFACETS)],
    },
    NodeSpec {
        name: "BsdfRefraction",
        kind: NodeKind::BsdfRefraction,
        inputs: &[
            ("color", Color, v(1.0)),
            ("roughness", Float, v(0.0)),
            ("ior", Float, v(1.45)),
            NORMAL,
        ],
        outputs: &[("BSDF", Shader)],
        props: &[Prop::Word("distribution", MICROFACETS)],
    },
    NodeSpec {
        name: "BsdfTransparent",
        kind: NodeKind::BsdfTransparent,
        inputs: &[("color", Color, v(1.0))],
        outputs: &[("BSDF", Shader)],
        props: &[],
    },
    NodeSpec {
        name: "BsdfTranslucent",
        kind: NodeKind::BsdfTranslucent,
        inputs: &[("color", Color, v(0.8)), NORMAL],
        outputs: &[("BSDF", Shader)],
        props: &[],
    },
    NodeSpec {
        name: "Emission",
        kind: NodeKind::Emission,
        inputs: &[("color", Color, v(1.0)), ("strength", Float, v(1.0))],
        outputs: &[("Emission", Shader)],
        props: &[],
    },
    NodeSpec {
        name: "BsdfPrincipled",
        kind: NodeKind::BsdfPrincipled,
        inputs: &[
            ("base_color", Color, v(0.8)),
            ("metallic", Float, v(0.0)),
            ("roughness", Float, v(0.5)),
            ("ior", Float, v(1.5)),
            ("alpha", Float, v(1.0)),
            NORMAL,
            ("specular_ior_level", Float, v(0.5)),
            ("transmission_weight", Float, v(0.0)),
            ("coat_weight", Float, v(0.0)),
            ("coat_roughness", Float, v(0.03)),
            ("coat_ior", Float, v(1.5)),
            ("emission_color", Color, v(1.0)),
            ("emission_strength", Float, v(0.0)),
            ("specular_tint", Color, v(1.0)),
            ("coat_tint", Color, v(1.0)),
            ("sheen_weight", Float, v(0.0)),
            ("sheen_roughness", Float, v(0.5)),
            ("sheen_tint", Color, v(1.0)),
            ("anisotropic", Float, v(0.0)),
            ("anisotropic_rotation", Float, v(0.0)),
            TANGENT,
            ("coat_normal", Vector, Default::Unlinked),
            ("diffuse_roughness", Float, v(0.0)),
            ("thin_film_thickness", Float, v(0.0)),
            ("thin_film_ior", Float, v(1.33)),
        ],
        outputs: &[("BSDF", Shader)],
        props: &[Prop::Word("distribution", &["MULTI_GGX", "GGX"])],
    },
    NodeSpec {
        name: "BsdfMetallic",
        kind: NodeKind::BsdfMetallic,
        inputs: &[
            ("base_color", Color, c(0.617, 0.577, 0.540)),
            ("edge_tint", Color, c(0.695, 0.726, 0.770)),
            ("ior", Color, c(2.757, 2.513, 2.231)),
            ("extinction", Color, c(3.867, 3.404, 3.009)),
            ("roughness", Float, v(0.5)),
            NORMAL,
            ("anisotropy", Float, v(0.0)),
            ("rotation", Float, v(0.0)),
            TANGENT,
            ("thin_film_thickness", Float, v(0.0)),
            ("thin_film_ior", Float, v(1.33)),
        ],
        outputs: &[("BSDF", Shader)],
        props: &[
            Prop::Word("fresnel_type", &["F82", "PHYSICAL_CONDUCTOR"]),
            Prop::Word("distribution", MICROFACETS),
        ],
    },
    NodeSpec {
        name: "MixShader",
        kind: NodeKind::MixShader,
        inputs: &[
            ("fac", Float, v(0.5)),
            ("shader1", Shader, Default::Unlinked),
            ("shader2", Shader, Default::Unlinked),
        ],
        outputs: &[("Shader", Shader)],
        props: &[],
    },
    NodeSpec {
        name: "AddShader",
        kind: NodeKind::AddShader,
        inputs: &[
            ("shader1", Shader, Default::Unlinked),
            ("shader2", Shader, Default::Unlinked),
        ],
        outputs: &[("Shader", Shader)],
        props: &[],
    },
    NodeSpec {
        name: "TexNoise",
        kind: NodeKind::TexNoise,
        inputs: &[
            ("vector", Vector, Default::Generated),
            ("w", Float, v(0.0)),
            ("scale", Float, v(5.0)),
            ("detail", Float, v(2.0)),
            ("roughness", Float, v(0.5)),
            ("lacunarity", Float, v(2.0)),
            ("offset", Float, v(0.0)),
            ("gain", Float, v(1.0)),
            ("distortion", Float, v(0.0)),
        ],
        outputs: &[("Fac", Float), ("Color", Color)],
        props: &[
            Prop::Word("noise_dimensions", DIMENSIONS),
            Prop::Word(
                "noise_type",
                &[
                    "FBM",
                    "MULTIFRACTAL",
                    "RIDGED_MULTIFRACTAL",
                    "HYBRID_MULTIFRACTAL",
                    "HETERO_TERRAIN",
                ],
            ),
            Prop::Flag("normalize", true),
        ],
    },
    NodeSpec {
        name: "TexWhiteNoise",
        kind: NodeKind::TexWhiteNoise,
        // Cycles gives White Noise no texture coordinates: unlinked, its vector is 0.
        inputs: &[("vector", Vector, v(0.0)), ("w", Float, v(0.0))],
        outputs: &[("Value", Float), ("Color", Color)],
        props: &[Prop::Word("noise_dimensions", DIMENSIONS)],
    },
    NodeSpec {
        name: "TexVoronoi",
        kind: NodeKind::TexVoronoi,
        inputs: &[
            ("vector", Vector, Default::Generated),
            ("w", Float, v(0.0)),
            ("scale", Float, v(5.0)),
            ("detail", Float, v(0.0)),
            ("roughness", Float, v(0.5)),
            ("lacunarity", Float, v(2.0)),
            ("smoothness", Float, v(1.0)),
            ("exponent", Float, v(0.5)),
            ("randomness", Float, v(1.0)),
        ],
        outputs: &[
            ("Distance", Float),
            ("Color", Color),
            ("Position", Vector),
            ("W", Float),
            ("Radius", Float),
        ],
        props: &[
            Prop::Word("voronoi_dimensions", DIMENSIONS),
            Prop::Word(
                "feature",
                &["F1", "F2", "SMOOTH_F1", "DISTANCE_TO_EDGE", "N_SPHERE_RADIUS"],
            ),
            Prop::Word("distance", &["EUCLIDEAN", "MANHATTAN", "CHEBYCHEV", "MINKOWSKI"]),
            Prop::Flag("normalize", false),
        ],
    },
    NodeSpec {
        name: "TexGradient",
        kind: NodeKind::TexGradient,
        inputs: &[("vector", Vector, Default::Generated)],
        outputs: &[("Color", Color), ("Fac", Float)],
        props: &[Prop::Word(
            "gradient_type",
            &[
                "LINEAR",
                "QUADRATIC",
                "EASING",
                "DIAGONAL",
                "SPHERICAL",
                "QUADRATIC_SPHERE",
                "RADIAL",
            ],
        )],
    },
    NodeSpec {
        name: "TexMagic",
        kind: NodeKind::TexMagic,
        // turbulence_depth is a setting in Blender; here a constant input.
        inputs: &[
            ("vector", Vector, Default::Generated),
            ("scale", Float, v(5.0)),
            ("distortion", Float, v(1.0)),
            ("turbulence_depth", Float, v(2.0)),
        ],
        outputs: &[("Color", Color), ("Fac", Float)],
        props: &[],
    },
    NodeSpec {
        name: "TexWave",
        kind: NodeKind::TexWave,
        inputs: &[
            ("vector", Vector, Default::Generated),
            ("scale", Float, v(5.0)),
            ("distortion", Float, v(0.0)),
            ("detail", Float, v(2.0)),
            ("detail_scale", Float, v(1.0)),
            ("detail_roughness", Float, v(0.5)),
            ("phase_offset", Float, v(0.0)),
        ],
        outputs: &[("Color", Color), ("Fac", Float)],
        props: &[
            Prop::Word("wave_type", &["BANDS", "RINGS"]),
            Prop::Word("bands_direction", &["X", "Y", "Z", "DIAGONAL"]),
            Prop::Word("rings_direction", &["X", "Y", "Z", "SPHERICAL"]),
            Prop::Word("wave_profile", &["SIN", "SAW", "TRI"]),
        ],
    },
    NodeSpec {
        name: "TexBrick",
        kind: NodeKind::TexBrick,
        // offset, offset_frequency, squash and squash_frequency are settings in Blender;
        // here constant inputs.
        inputs: &[
            ("vector", Vector, Default::Generated),
            ("color1", Color, v(0.8)),
            ("color2", Color, v(0.2)),
            ("mortar", Color, v(0.0)),
            ("scale", Float, v(5.0)),
            ("mortar_size", Float, v(0.02)),
            ("mortar_smooth", Float, v(0.1)),
            ("bias", Float, v(0.0)),
            ("brick_width", Float, v(0.5)),
            ("row_height", Float, v(0.25)),
            ("offset", Float, v(0.5)),
            ("offset_frequency", Float, v(2.0)),
            ("squash", Float, v(1.0)),
            ("squash_frequency", Float, v(2.0)),
        ],
        outputs: &[("Color", Color), ("Fac", Float)],
        props: &[],
    },
    NodeSpec {
        name: "TexGabor",
        kind: NodeKind::TexGabor,
        inputs: &[
            ("vector", Vector, Default::Generated),
            ("scale", Float, v(5.0)),
            ("frequency", Float, v(2.0)),
            ("anisotropy", Float, v(1.0)),
            ("orientation_2d", Float, v(std::f32::consts::FRAC_PI_4)),
            (
                "orientation_3d",
                Vector,
                c(std::f32::consts::SQRT_2, std::f32::consts::SQRT_2, 0.0),
            ),
        ],
        outputs: &[("Value", Float), ("Phase", Float), ("Intensity", Float)],
        props: &[Prop::Word("gabor_type", &["2D", "3D"])],
    },
    NodeSpec {
        name: "NormalMap",
        kind: NodeKind::NormalMap,
        inputs: &[("strength", Float, v(1.0)), ("color", Color, c(0.5, 0.5, 1.0))],
        outputs: &[("Normal", Vector)],
        props: &[Prop::Word(
            "space",
            &["TANGENT", "OBJECT", "WORLD", "BLENDER_OBJECT", "BLENDER_WORLD"],
        )],
    },
    NodeSpec {
        name: "Attribute",
        kind: NodeKind::Attribute,
        inputs: &[],
        outputs: &[("Color", Color), ("Vector", Vector), ("Fac", Float), ("Alpha", Float)],
        props: &[Prop::Text("name"), Prop::Word("attribute_type", &["GEOMETRY"])],
    },
    NodeSpec {
        name: "VertexColor",
        kind: NodeKind::VertexColor,
        inputs: &[],
        outputs: &[("Color", Color), ("Alpha", Float)],
        props: &[Prop::Text("layer_name")],
    },
    NodeSpec {
        name: "BsdfSheen",
        kind: NodeKind::BsdfSheen,
        inputs: &[("color", Color, v(0.8)), ("roughness", Float, v(0.5)), NORMAL],
        outputs: &[("BSDF", Shader)],
        props: &[Prop::Word("distribution", &["MICROFIBER", "ASHIKHMIN"])],
    },
    NodeSpec {
        name: "ObjectInfo",
        kind: NodeKind::ObjectInfo,
        inputs: &[],
        outputs: &[
            ("Location", Vector),
            ("Color", Color),
            ("Alpha", Float),
            ("Object Index", Float),
            ("Material Index", Float),
            ("Random", Float),
        ],
        props: &[],
    },
    NodeSpec {
        name: "Tangent",
        kind: NodeKind::Tangent,
        inputs: &[],
        outputs: &[("Tangent", Vector)],
        props: &[
            Prop::Word("direction_type", &["RADIAL", "UV_MAP"]),
            Prop::Word("axis", &["Z", "X", "Y"]),
            Prop::Text("uv_map"),
        ],
    },
    NodeSpec {
        name: "UVMap",
        kind: NodeKind::UvMap,
        inputs: &[],
        outputs: &[("UV", Vector)],
        props: &[Prop::Text("uv_map")],
    },
    NodeSpec {
        name: "CameraData",
        kind: NodeKind::CameraData,
        inputs: &[],
        outputs: &[
            ("View Vector", Vector),
            ("View Z Depth", Float),
            ("View Distance", Float),
        ],
        props: &[],
    },
    NodeSpec {
        name: "VectorRotate",
        kind: NodeKind::VectorRotate,
        inputs: &[
            ("vector", Vector, v(0.0)),
            ("center", Vector, v(0.0)),
            ("axis", Vector, c(0.0, 0.0, 1.0)),
            ("angle", Float, v(0.0)),
            ("rotation", Vector, v(0.0)),
        ],
        outputs: &[("Vector", Vector)],
        props: &[
            Prop::Word(
                "rotation_type",
                &["AXIS_ANGLE", "X_AXIS", "Y_AXIS", "Z_AXIS", "EULER_XYZ"],
            ),
            Prop::Flag("invert", false),
        ],
    },
    NodeSpec {
        name: "VectorTransform",
        kind: NodeKind::VectorTransform,
        inputs: &[("vector", Vector, v(0.5))],
        outputs: &[("Vector", Vector)],
        props: &[
            Prop::Word("vector_type", &["VECTOR", "POINT", "NORMAL"]),
            Prop::Word("convert_from", &["WORLD", "OBJECT", "CAMERA"]),
            Prop::Word("convert_to", &["OBJECT", "WORLD", "CAMERA"]),
        ],
    },
    NodeSpec {
        name: "MapRangeVector",
        kind: NodeKind::MapRangeVector,
        inputs: &[
            ("vector", Vector, v(0.0)),
            ("from_min", Vector, v(0.0)),
            ("from_max", Vector, v(1.0)),
            ("to_min", Vector, v(0.0)),
            ("to_max", Vector, v(1.0)),
            ("steps", Vector, v(4.0)),
        ],
        outputs: &[("Vector", Vector)],
        props: &[
            Prop::Word(
                "interpolation_type",
                &["LINEAR", "STEPPED", "SMOOTHSTEP", "SMOOTHERSTEP"],
            ),
            Prop::Flag("clamp", true),
        ],
    },
    // Cycles' holdout closure has no inputs of its own: its weight is the Mix Shader
    // weights on its way to the Output.
    NodeSpec {
        name: "Holdout",
        kind: NodeKind::Holdout,
        inputs: &[],
        outputs: &[("Holdout", Shader)],
        props: &[],
    },
    // The world's shader; Cycles adds its weight to the same emission as Emission's.
    NodeSpec {
        name: "Background",
        kind: NodeKind::Background,
        inputs: &[("color", Color, v(0.8)), ("strength", Float, v(1.0))],
        outputs: &[("Background", Shader)],
        props: &[],
    },
    // Cycles always wraps an environment's image (REPEAT): it has no extension setting.
    NodeSpec {
        name: "TexEnvironment",
        kind: NodeKind::TexEnvironment,
        inputs: &[("vector", Vector, Default::Position)],
        outputs: &[("Color", Color), ("Alpha", Float)],
        props: &[
            Prop::Text("image"),
            Prop::Text("colorspace"),
            Prop::Word("interpolation", &["Linear", "Closest", "Cubic", "Smart"]),
            Prop::Word("projection", &["EQUIRECTANGULAR", "MIRROR_BALL"]),
            Prop::Word("alpha_mode", &["STRAIGHT", "PREMUL", "CHANNEL_PACKED", "NONE"]),
        ],
    },
    // The Sky Texture's numbers are settings in Blender; here constant inputs. Cycles'
    // defaults; the vector, as Cycles links it, Generated coordinates.
    NodeSpec {
        name: "TexSky",
        kind: NodeKind::TexSky,
        inputs: &[
            ("vector", Vector, Default::Generated),
            ("sun_size", Float, v(0.009512)),
            ("sun_intensity", Float, v(1.0)),
            ("sun_elevation", Float, v(15.0 * std::f32::consts::PI / 180.0)),
            ("sun_rotation", Float, v(0.0)),
            ("altitude", Float, v(100.0)),
            ("air_density", Float, v(1.0)),
            ("aerosol_density", Float, v(1.0)),
            ("ozone_density", Float, v(1.0)),
            ("sun_direction", Vector, c(0.0, 0.0, 1.0)),
            ("turbidity", Float, v(2.2)),
            ("ground_albedo", Float, v(0.3)),
        ],
        outputs: &[("Color", Color)],
        props: &[
            Prop::Word("sky_type", super::sky::SKY_TYPES),
            Prop::Flag("sun_disc", true),
        ],
    },
];

/// The microfacet distributions of Glossy, Glass, Refraction and Metallic, the default first.
const MICROFACETS: &[&str] = &["MULTI_GGX", "GGX", "BECKMANN"];

/// The spec of node type `name`.
pub fn find(name: &str) -> Result<&'static NodeSpec, String> {
    NODES.iter().find(|s| s.name == name).ok_or_else(|| {
        let names: Vec<_> = NODES.iter().map(|s| s.name).collect();
        format!("unknown node type `{name}` (the types are {})", names.join(", "))
    })
}
