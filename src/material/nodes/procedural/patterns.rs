//! Cycles' Gradient, Magic, Wave and Brick textures (`svm/gradient.h`, `magic.h`,
//! `wave.h`, `brick.h`).

use std::f32::consts::{FRAC_PI_2, TAU};

use glam::{Vec2, Vec3};

use super::noise::fbm;

/// The Gradient Texture's types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GradientType {
    Linear,
    Quadratic,
    Easing,
    Diagonal,
    Spherical,
    QuadraticSphere,
    Radial,
}

/// `svm_gradient`, clamped to [0, 1] as the node clamps it.
pub fn gradient(kind: GradientType, p: Vec3) -> f32 {
    let (x, y, z) = (p.x, p.y, p.z);
    let f = match kind {
        GradientType::Linear => x,
        GradientType::Quadratic => {
            let r = x.max(0.0);
            r * r
        }
        GradientType::Easing => {
            #[allow(clippy::manual_clamp)] // NaN gives 0, as Cycles' fminf(fmaxf())
            let r = x.max(0.0).min(1.0);
            let t = r * r;
            3.0 * t - 2.0 * t * r
        }
        GradientType::Diagonal => (x + y) * 0.5,
        GradientType::Radial => y.atan2(x) / TAU + 0.5,
        GradientType::Spherical | GradientType::QuadraticSphere => {
            // Biased so that a unit vector gives exactly zero.
            let r = (0.999999 - (x * x + y * y + z * z).sqrt()).max(0.0);
            if kind == GradientType::Spherical {
                r
            } else {
                r * r
            }
        }
    };
    f.clamp(0.0, 1.0)
}

/// One turn of Magic's distortion: the coordinate it rewrites (0 x, 1 y, 2 z) and how.
type Turn = fn(f32, f32, f32) -> (usize, f32);

/// `svm_magic`: the Magic Texture's colour for `depth` turns of distortion.
pub fn magic(p: Vec3, scale: f32, depth: i32, mut distortion: f32) -> Vec3 {
    // Cycles takes the coordinates modulo 2π first, against precision loss and NaNs.
    let (px, py, pz) = (p.x % TAU, p.y % TAU, p.z % TAU);
    let mut x = ((px + py + pz) * 5.0 * scale).sin();
    let mut y = ((-px + py - pz) * 5.0 * scale).cos();
    let mut z = -((-px - py + pz) * 5.0 * scale).cos();
    let d = distortion;
    // Each turn rewrites one coordinate from all three, in Cycles' order.
    let turns: [Turn; 10] = [
        |x, y, z| (1, -(x - y + z).cos()),
        |x, y, z| (0, (x - y - z).cos()),
        |x, y, z| (2, (-x - y - z).sin()),
        |x, y, z| (0, -(-x + y - z).cos()),
        |x, y, z| (1, -(-x + y + z).sin()),
        |x, y, z| (1, -(-x + y + z).cos()),
        |x, y, z| (0, (x + y + z).cos()),
        |x, y, z| (2, (x + y - z).sin()),
        |x, y, z| (0, -(-x - y + z).cos()),
        |x, y, z| (1, -(x - y + z).sin()),
    ];
    if depth > 0 {
        x *= d;
        y *= d;
        z *= d;
    }
    for turn in turns.iter().take(depth.clamp(0, 10) as usize) {
        let (axis, v) = turn(x, y, z);
        match axis {
            0 => x = v * d,
            1 => y = v * d,
            _ => z = v * d,
        }
    }
    if distortion != 0.0 {
        distortion *= 2.0;
        x /= distortion;
        y /= distortion;
        z /= distortion;
    }
    Vec3::new(0.5 - x, 0.5 - y, 0.5 - z)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaveType {
    Bands,
    Rings,
}

/// Bands' and rings' directions: X, Y, Z, and Diagonal (bands) or Spherical (rings).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaveDirection {
    X,
    Y,
    Z,
    Other,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaveProfile {
    Sin,
    Saw,
    Tri,
}

/// The Wave Texture's settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Wave {
    pub kind: WaveType,
    pub bands: WaveDirection,
    pub rings: WaveDirection,
    pub profile: WaveProfile,
}

/// `svm_wave` at `p` (scaled already); `inputs` are distortion, detail, detail scale,
/// detail roughness and phase offset.
pub fn wave(w: &Wave, p: Vec3, inputs: [f32; 5]) -> f32 {
    let [distortion, detail, dscale, droughness, phase] = inputs;
    // Against precision issues on unit coordinates.
    let p = (p + Vec3::splat(0.000001)) * 0.999999;
    let mut n = match w.kind {
        WaveType::Bands => match w.bands {
            WaveDirection::X => p.x * 20.0,
            WaveDirection::Y => p.y * 20.0,
            WaveDirection::Z => p.z * 20.0,
            WaveDirection::Other => (p.x + p.y + p.z) * 10.0,
        },
        WaveType::Rings => {
            let rp = match w.rings {
                WaveDirection::X => p * Vec3::new(0.0, 1.0, 1.0),
                WaveDirection::Y => p * Vec3::new(1.0, 0.0, 1.0),
                WaveDirection::Z => p * Vec3::new(1.0, 1.0, 0.0),
                WaveDirection::Other => p,
            };
            rp.length() * 20.0
        }
    };
    n += phase;
    if distortion != 0.0 {
        // Blender's Detail stops at 15; Cycles does not clamp a linked one, but octaves past
        // 15 weigh roughness^16 and more, and a huge value would never end.
        let detail = detail.min(15.0);
        n += distortion * (fbm(p * dscale, detail, droughness, 2.0, true) * 2.0 - 1.0);
    }
    match w.profile {
        WaveProfile::Sin => 0.5 + 0.5 * (n - FRAC_PI_2).sin(),
        WaveProfile::Saw => {
            let n = n / TAU;
            n - n.floor()
        }
        WaveProfile::Tri => {
            let n = n / TAU;
            (n - (n + 0.5).floor()).abs() * 2.0
        }
    }
}

/// The Brick Texture's settings (node properties, not sockets).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Brick {
    pub offset: f32,
    pub offset_frequency: i32,
    pub squash: f32,
    pub squash_frequency: i32,
}

/// Cycles' fast integer noise of a brick's number, in [0, 1).
fn brick_noise(n: u32) -> f32 {
    let n = n.wrapping_add(1013) & 0x7fff_ffff;
    let n = (n >> 13) ^ n;
    let nn = n
        .wrapping_mul(n.wrapping_mul(n).wrapping_mul(60493).wrapping_add(19990303))
        .wrapping_add(1376312589)
        & 0x7fff_ffff;
    0.5 * (nn as f32 / 1073741824.0)
}

/// `svm_brick` at `p` (scaled already): the brick's tint and the mortar's weight.
/// `inputs` are mortar size, mortar smooth, bias, brick width and row height.
pub fn brick(b: &Brick, p: Vec3, inputs: [f32; 5]) -> Vec2 {
    let [mortar_size, mortar_smooth, bias, mut brick_width, row_height] = inputs;
    let rownum = (p.y / row_height).floor() as i32;
    let mut offset = 0.0;
    if b.offset_frequency != 0 && b.squash_frequency != 0 {
        if rownum.wrapping_rem(b.squash_frequency) == 0 {
            brick_width *= b.squash;
        }
        if rownum.wrapping_rem(b.offset_frequency) == 0 {
            offset = brick_width * b.offset;
        }
    }
    let bricknum = ((p.x + offset) / brick_width).floor() as i32;
    let x = (p.x + offset) - brick_width * bricknum as f32;
    let y = p.y - row_height * rownum as f32;
    let seed = ((rownum as u32) << 16).wrapping_add((bricknum & 0xFFFF) as u32);
    let tint = (brick_noise(seed) + bias).clamp(0.0, 1.0);
    let mut min_dist = x.min(y).min((brick_width - x).min(row_height - y));
    let mortar = if min_dist >= mortar_size {
        0.0
    } else if mortar_smooth == 0.0 {
        1.0
    } else {
        min_dist = 1.0 - min_dist / mortar_size;
        smoothstepf(min_dist / mortar_smooth)
    };
    Vec2::new(tint, mortar)
}

fn smoothstepf(f: f32) -> f32 {
    if f <= 0.0 {
        0.0
    } else if f >= 1.0 {
        1.0
    } else {
        let ff = f * f;
        3.0 * ff - 2.0 * ff * f
    }
}
