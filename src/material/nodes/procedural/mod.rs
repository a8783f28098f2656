//! Blender's procedural textures (Noise, White Noise, Voronoi, Gradient, Magic, Wave,
//! Brick, Gabor) as one op of the node program: their compile step and their evaluation, ported
//! from Cycles' SVM kernels so that they give Cycles' values.

mod gabor;
pub(super) mod hash;
mod noise;
mod patterns;
mod voronoi;
mod white_noise;

#[cfg(test)]
mod tests;

use glam::{Vec2, Vec3};

use super::spec::{NodeKind, NodeSpec};
use super::{read, NodeArgs, Op, Operand};
use crate::scene::desc::NodeLine;
use noise::{Fractal, NoiseType};
use patterns::{Brick, GradientType, Wave, WaveDirection, WaveProfile, WaveType};
use voronoi::{Feature, Metric};

/// One procedural texture node: its settings, its inputs, and its first output register.
#[derive(Clone, Debug, PartialEq)]
pub enum Procedural {
    /// Fac to `out`, Color to `out + 1`. Inputs: W, scale, detail, roughness, lacunarity,
    /// offset, gain, distortion.
    Noise {
        dims: u8,
        kind: NoiseType,
        normalize: bool,
        /// Whether a line reads Color (two more fractal sums): see [`skip_unread_outputs`].
        color: bool,
        vector: Operand,
        inputs: [Operand; 8],
        out: u16,
    },
    /// Value to `out`, Color to `out + 1`.
    WhiteNoise {
        dims: u8,
        vector: Operand,
        w: Operand,
        out: u16,
    },
    /// Distance, Color, Position, W, Radius from `out`. Inputs: W, scale, detail,
    /// roughness, lacunarity, smoothness, exponent, randomness.
    Voronoi {
        dims: u8,
        feature: Feature,
        metric: Metric,
        normalize: bool,
        vector: Operand,
        inputs: [Operand; 8],
        out: u16,
    },
    /// Color to `out`, Fac to `out + 1` (so for the rest).
    Gradient {
        kind: GradientType,
        vector: Operand,
        out: u16,
    },
    Magic {
        depth: i32,
        vector: Operand,
        scale: Operand,
        distortion: Operand,
        out: u16,
    },
    /// Inputs: scale, distortion, detail, detail scale, detail roughness, phase offset.
    Wave {
        wave: Wave,
        vector: Operand,
        inputs: [Operand; 6],
        out: u16,
    },
    /// Value, Phase, Intensity from `out`. Inputs: scale, frequency, anisotropy,
    /// orientation (2D).
    Gabor {
        three_d: bool,
        vector: Operand,
        inputs: [Operand; 4],
        orientation_3d: Operand,
        out: u16,
    },
    /// Colors: color 1, color 2, mortar. Inputs: scale, mortar size, mortar smooth, bias,
    /// brick width, row height.
    Brick {
        brick: Brick,
        vector: Operand,
        colors: [Operand; 3],
        inputs: [Operand; 6],
        out: u16,
    },
}

/// The word `word` among `table`'s (the spec has checked it is one of them).
fn pick<T: Copy>(word: &str, table: &[(&str, T)]) -> T {
    table.iter().find(|e| e.0 == word).map_or(table[0].1, |e| e.1)
}

/// `1D` … `4D` as a number.
fn dimensions(word: &str) -> u8 {
    word.as_bytes()
        .first()
        .map_or(3, |b| b.saturating_sub(b'0'))
        .clamp(1, 4)
}

const NOISE_TYPES: &[(&str, NoiseType)] = &[
    ("FBM", NoiseType::Fbm),
    ("MULTIFRACTAL", NoiseType::Multifractal),
    ("RIDGED_MULTIFRACTAL", NoiseType::RidgedMultifractal),
    ("HYBRID_MULTIFRACTAL", NoiseType::HybridMultifractal),
    ("HETERO_TERRAIN", NoiseType::HeteroTerrain),
];

const FEATURES: &[(&str, Feature)] = &[
    ("F1", Feature::F1),
    ("F2", Feature::F2),
    ("SMOOTH_F1", Feature::SmoothF1),
    ("DISTANCE_TO_EDGE", Feature::DistanceToEdge),
    ("N_SPHERE_RADIUS", Feature::NSphereRadius),
];

const METRICS: &[(&str, Metric)] = &[
    ("EUCLIDEAN", Metric::Euclidean),
    ("MANHATTAN", Metric::Manhattan),
    ("CHEBYCHEV", Metric::Chebychev),
    ("MINKOWSKI", Metric::Minkowski),
];

const GRADIENTS: &[(&str, GradientType)] = &[
    ("LINEAR", GradientType::Linear),
    ("QUADRATIC", GradientType::Quadratic),
    ("EASING", GradientType::Easing),
    ("DIAGONAL", GradientType::Diagonal),
    ("SPHERICAL", GradientType::Spherical),
    ("QUADRATIC_SPHERE", GradientType::QuadraticSphere),
    ("RADIAL", GradientType::Radial),
];

const DIRECTIONS: &[(&str, WaveDirection)] = &[
    ("X", WaveDirection::X),
    ("Y", WaveDirection::Y),
    ("Z", WaveDirection::Z),
    ("DIAGONAL", WaveDirection::Other),
    ("SPHERICAL", WaveDirection::Other),
];

const PROFILES: &[(&str, WaveProfile)] = &[
    ("SIN", WaveProfile::Sin),
    ("SAW", WaveProfile::Saw),
    ("TRI", WaveProfile::Tri),
];

/// The op of a procedural texture's line.
pub(super) fn compile(node: &NodeArgs, out: u16) -> Result<Op, String> {
    let i = |name: &str| node.input(name);
    let inputs = |names: &[&str]| -> Result<Vec<Operand>, String> { names.iter().map(|n| node.input(n)).collect() };
    // One dimension reads only W: its vector (hidden in Blender) needs no coordinates.
    let vector = |dims: u8| {
        if dims == 1 {
            Ok(Operand::Const(Vec3::ZERO))
        } else {
            i("vector")
        }
    };
    let tex = match node.spec.kind {
        NodeKind::TexNoise => Procedural::Noise {
            dims: dimensions(node.word("noise_dimensions")?),
            vector: vector(dimensions(node.word("noise_dimensions")?))?,
            kind: pick(node.word("noise_type")?, NOISE_TYPES),
            normalize: node.flag("normalize")?,
            color: true,
            inputs: array(inputs(&[
                "w",
                "scale",
                "detail",
                "roughness",
                "lacunarity",
                "offset",
                "gain",
                "distortion",
            ])?),
            out,
        },
        NodeKind::TexWhiteNoise => Procedural::WhiteNoise {
            dims: dimensions(node.word("noise_dimensions")?),
            vector: i("vector")?,
            w: i("w")?,
            out,
        },
        NodeKind::TexVoronoi => Procedural::Voronoi {
            dims: dimensions(node.word("voronoi_dimensions")?),
            vector: vector(dimensions(node.word("voronoi_dimensions")?))?,
            feature: pick(node.word("feature")?, FEATURES),
            metric: pick(node.word("distance")?, METRICS),
            normalize: node.flag("normalize")?,
            inputs: array(inputs(&[
                "w",
                "scale",
                "detail",
                "roughness",
                "lacunarity",
                "smoothness",
                "exponent",
                "randomness",
            ])?),
            out,
        },
        NodeKind::TexGradient => Procedural::Gradient {
            kind: pick(node.word("gradient_type")?, GRADIENTS),
            vector: i("vector")?,
            out,
        },
        NodeKind::TexMagic => Procedural::Magic {
            depth: node.constant("turbulence_depth")?.x as i32,
            vector: i("vector")?,
            scale: i("scale")?,
            distortion: i("distortion")?,
            out,
        },
        NodeKind::TexGabor => Procedural::Gabor {
            three_d: node.word("gabor_type")? == "3D",
            vector: i("vector")?,
            inputs: array(inputs(&["scale", "frequency", "anisotropy", "orientation_2d"])?),
            orientation_3d: i("orientation_3d")?,
            out,
        },
        NodeKind::TexWave => compile_wave(node, out)?,
        NodeKind::TexBrick => compile_brick(node, out)?,
        _ => return Err(format!("{} is not a procedural texture", node.spec.name)),
    };
    Ok(Op::Procedural(Box::new(tex)))
}

/// Turns off what costs extra to compute for an output that no line links to: Noise's
/// Color (two more fractal sums). `nodes` are the compiled lines' specs and first
/// registers; runs once per material, after the last line.
pub(super) fn skip_unread_outputs(ops: &mut [Op], nodes: &[(&'static NodeSpec, u16)], lines: &[NodeLine]) {
    let read = |register: u16| {
        lines.iter().flat_map(|l| l.tokens.iter()).any(|(token, _)| {
            let link = token.split_once("=@").and_then(|(_, l)| l.split_once('.'));
            let Some((node, output)) = link else {
                return false;
            };
            let Some(&(spec, first)) = node.parse::<usize>().ok().and_then(|n| nodes.get(n)) else {
                return false;
            };
            let k = spec.outputs.iter().position(|o| o.0 == output);
            k.is_some_and(|k| first as usize + k == register as usize)
        })
    };
    for op in ops {
        if let Op::Procedural(tex) = op {
            if let Procedural::Noise { color, out, .. } = tex.as_mut() {
                *color = read(*out + 1);
            }
        }
    }
}

/// The first N operands (the callers give exactly N).
fn array<const N: usize>(v: Vec<Operand>) -> [Operand; N] {
    std::array::from_fn(|k| v[k])
}

fn compile_wave(node: &NodeArgs, out: u16) -> Result<Procedural, String> {
    let names = [
        "scale",
        "distortion",
        "detail",
        "detail_scale",
        "detail_roughness",
        "phase_offset",
    ];
    let inputs: Result<Vec<Operand>, String> = names.iter().map(|n| node.input(n)).collect();
    Ok(Procedural::Wave {
        wave: Wave {
            kind: if node.word("wave_type")? == "RINGS" {
                WaveType::Rings
            } else {
                WaveType::Bands
            },
            bands: pick(node.word("bands_direction")?, DIRECTIONS),
            rings: pick(node.word("rings_direction")?, DIRECTIONS),
            profile: pick(node.word("wave_profile")?, PROFILES),
        },
        vector: node.input("vector")?,
        inputs: array(inputs?),
        out,
    })
}

fn compile_brick(node: &NodeArgs, out: u16) -> Result<Procedural, String> {
    let names = [
        "scale",
        "mortar_size",
        "mortar_smooth",
        "bias",
        "brick_width",
        "row_height",
    ];
    let inputs: Result<Vec<Operand>, String> = names.iter().map(|n| node.input(n)).collect();
    let colors: Result<Vec<Operand>, String> = ["color1", "color2", "mortar"].iter().map(|n| node.input(n)).collect();
    Ok(Procedural::Brick {
        brick: Brick {
            offset: node.constant("offset")?.x,
            offset_frequency: node.constant("offset_frequency")?.x as i32,
            squash: node.constant("squash")?.x,
            squash_frequency: node.constant("squash_frequency")?.x as i32,
        },
        vector: node.input("vector")?,
        colors: array(colors?),
        inputs: array(inputs?),
        out,
    })
}

/// Writes `values` to the registers from `out` on.
#[inline]
fn put<const N: usize>(regs: &mut [Vec3], out: u16, values: [Vec3; N]) {
    let o = out as usize;
    regs[o..o + N].copy_from_slice(&values);
}

impl Procedural {
    /// Evaluates the texture: reads its operands, writes its outputs.
    pub fn run(&self, regs: &mut [Vec3]) {
        let f = |o: &Operand, regs: &[Vec3]| read(*o, regs).x;
        let floats = |ops: &[Operand], regs: &[Vec3]| -> [f32; 8] {
            let mut v = [0.0; 8];
            for (k, o) in ops.iter().enumerate() {
                v[k] = read(*o, regs).x;
            }
            v
        };
        match self {
            Procedural::Noise {
                dims,
                kind,
                normalize,
                color,
                vector,
                inputs,
                out,
            } => {
                let v = read(*vector, regs);
                let settings = (*dims, *kind, *normalize, *color);
                let (fac, color) = noise_texture(settings, v, floats(inputs, regs));
                put(regs, *out, [Vec3::splat(fac), color]);
            }
            Procedural::WhiteNoise { dims, vector, w, out } => {
                let (value, color) = white_noise::white_noise(*dims, read(*vector, regs), f(w, regs));
                put(regs, *out, [Vec3::splat(value), color]);
            }
            Procedural::Voronoi {
                dims,
                feature,
                metric,
                normalize,
                vector,
                inputs,
                out,
            } => {
                let [w, scale, detail, roughness, lacunarity, smoothness, exponent, randomness] = floats(inputs, regs);
                let params = voronoi::Params {
                    feature: *feature,
                    metric: *metric,
                    normalize: *normalize,
                    scale,
                    detail,
                    roughness,
                    lacunarity,
                    smoothness,
                    exponent,
                    randomness,
                    max_distance: 0.0,
                };
                let (d, color, position, w, radius) = voronoi::voronoi(*dims, params, read(*vector, regs), w);
                let s = Vec3::splat;
                put(regs, *out, [s(d), color, position, s(w), s(radius)]);
            }
            Procedural::Gradient { kind, vector, out } => {
                let fac = patterns::gradient(*kind, read(*vector, regs));
                put(regs, *out, [Vec3::splat(fac), Vec3::splat(fac)]);
            }
            Procedural::Magic {
                depth,
                vector,
                scale,
                distortion,
                out,
            } => {
                let color = patterns::magic(read(*vector, regs), f(scale, regs), *depth, f(distortion, regs));
                put(regs, *out, [color, Vec3::splat(color.element_sum() * (1.0 / 3.0))]);
            }
            Procedural::Wave {
                wave,
                vector,
                inputs,
                out,
            } => {
                let [scale, distortion, detail, dscale, droughness, phase, ..] = floats(inputs, regs);
                let p = read(*vector, regs) * scale;
                let fac = patterns::wave(wave, p, [distortion, detail, dscale, droughness, phase]);
                put(regs, *out, [Vec3::splat(fac), Vec3::splat(fac)]);
            }
            Procedural::Gabor {
                three_d,
                vector,
                inputs,
                orientation_3d,
                out,
            } => {
                let [scale, frequency, anisotropy, orientation, ..] = floats(inputs, regs);
                let v = read(*vector, regs);
                let o = read(*orientation_3d, regs);
                let out_values = gabor::gabor(*three_d, v, [scale, frequency, anisotropy, orientation], o);
                put(regs, *out, out_values.map(Vec3::splat));
            }
            Procedural::Brick {
                brick,
                vector,
                colors,
                inputs,
                out,
            } => {
                let [scale, size, smooth, bias, width, height, ..] = floats(inputs, regs);
                let p = read(*vector, regs) * scale;
                let Vec2 { x: tint, y: mortar } = patterns::brick(brick, p, [size, smooth, bias, width, height]);
                let [mut c1, c2, m] = colors.map(|c| read(c, regs));
                if mortar != 1.0 {
                    c1 = (1.0 - tint) * c1 + tint * c2;
                }
                put(regs, *out, [c1 * (1.0 - mortar) + m * mortar, Vec3::splat(mortar)]);
            }
        }
    }
}

/// `svm_node_tex_noise`: Fac and Color (its green and blue 0 unless `settings`' last,
/// whether Color is read, says otherwise). `settings` are the dimensions, type, normalize
/// and that flag; `inputs` are W, scale, detail, roughness, lacunarity, offset, gain,
/// distortion.
fn noise_texture(settings: (u8, NoiseType, bool, bool), v: Vec3, inputs: [f32; 8]) -> (f32, Vec3) {
    let (dims, kind, normalize, color) = settings;
    let [w, scale, detail, roughness, lacunarity, offset, gain, distortion] = inputs;
    let fractal = Fractal {
        kind,
        detail: detail.clamp(0.0, 15.0),
        roughness: roughness.max(0.0),
        lacunarity,
        offset,
        gain,
        normalize,
    };
    let (v, w) = (v * scale, w * scale);
    match dims {
        1 => noise::texture(w, distortion, &fractal, color),
        2 => noise::texture(Vec2::new(v.x, v.y), distortion, &fractal, color),
        4 => noise::texture(v.extend(w), distortion, &fractal, color),
        _ => noise::texture(v, distortion, &fractal, color),
    }
}
