//! Cycles' Perlin noise (`svm/noise.h`) in one to four dimensions, its fractal sums
//! (`svm/fractal_noise.h`) and the Noise Texture built on them (`svm/noisetex.h`), in the
//! same float arithmetic: the lerps, fade and gradients of Cycles' CPU (SSE) kernel.

use std::ops::{Add, Mul};

use glam::{Vec2, Vec3, Vec4};

use super::hash;

#[inline(always)]
fn floorfrac(x: f32) -> (i32, f32) {
    let f = x.floor();
    (f as i32, x - f)
}

#[inline(always)]
fn fade(t: f32) -> f32 {
    let a = t * 6.0 - 15.0;
    let b = t * a + 10.0;
    (t * t) * (t * b)
}

#[inline(always)]
pub(super) fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + t * (b - a)
}

#[inline(always)]
fn negate_if(v: f32, condition: u32) -> f32 {
    if condition != 0 {
        -v
    } else {
        v
    }
}

#[inline(always)]
fn grad1(hash: u32, x: f32) -> f32 {
    let h = hash & 15;
    let g = (1 + (h & 7)) as f32;
    negate_if(g, h & 8) * x
}

#[inline(always)]
fn grad2(hash: u32, x: f32, y: f32) -> f32 {
    let h = hash & 7;
    let u = if h < 4 { x } else { y };
    let v = 2.0 * if h < 4 { y } else { x };
    negate_if(u, h & 1) + negate_if(v, h & 2)
}

#[inline(always)]
fn grad3(hash: u32, x: f32, y: f32, z: f32) -> f32 {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let vt = if h == 12 || h == 14 { x } else { z };
    let v = if h < 4 { y } else { vt };
    negate_if(u, h & 1) + negate_if(v, h & 2)
}

#[inline(always)]
fn grad4(hash: u32, x: f32, y: f32, z: f32, w: f32) -> f32 {
    let h = hash & 31;
    let u = if h < 24 { x } else { y };
    let v = if h < 16 { y } else { z };
    let s = if h < 8 { z } else { w };
    negate_if(u, h & 1) + negate_if(v, h & 2) + negate_if(s, h & 4)
}

fn perlin_1d(x: f32) -> f32 {
    let (i, fx) = floorfrac(x);
    let u = fade(fx);
    let i = i as u32;
    lerp(
        grad1(hash::hash_uint(i), fx),
        grad1(hash::hash_uint(i.wrapping_add(1)), fx - 1.0),
        u,
    )
}

fn perlin_2d(x: f32, y: f32) -> f32 {
    let (ix, fx) = floorfrac(x);
    let (iy, fy) = floorfrac(y);
    let (ix, iy) = (ix as u32, iy as u32);
    let g = |dx: u32, dy: u32| {
        let h = hash::hash_uint2(ix.wrapping_add(dx), iy.wrapping_add(dy));
        grad2(h, fx - dx as f32, fy - dy as f32)
    };
    let (u, v) = (fade(fx), fade(fy));
    lerp(lerp(g(0, 0), g(1, 0), u), lerp(g(0, 1), g(1, 1), u), v)
}

fn perlin_3d(x: f32, y: f32, z: f32) -> f32 {
    let (ix, fx) = floorfrac(x);
    let (iy, fy) = floorfrac(y);
    let (iz, fz) = floorfrac(z);
    let (ix, iy, iz) = (ix as u32, iy as u32, iz as u32);
    let g = |dx: u32, dy: u32, dz: u32| {
        let h = hash::hash_uint3(ix.wrapping_add(dx), iy.wrapping_add(dy), iz.wrapping_add(dz));
        grad3(h, fx - dx as f32, fy - dy as f32, fz - dz as f32)
    };
    let (u, v, w) = (fade(fx), fade(fy), fade(fz));
    // x first, then y, then z, as the SSE kernel's tri_mix.
    let plane = |dz| lerp(lerp(g(0, 0, dz), g(1, 0, dz), u), lerp(g(0, 1, dz), g(1, 1, dz), u), v);
    lerp(plane(0), plane(1), w)
}

fn perlin_4d(x: f32, y: f32, z: f32, w: f32) -> f32 {
    let (ix, fx) = floorfrac(x);
    let (iy, fy) = floorfrac(y);
    let (iz, fz) = floorfrac(z);
    let (iw, fw) = floorfrac(w);
    let (ix, iy, iz, iw) = (ix as u32, iy as u32, iz as u32, iw as u32);
    let g = |dx: u32, dy: u32, dz: u32, dw: u32| {
        let h = hash::hash_uint4(
            ix.wrapping_add(dx),
            iy.wrapping_add(dy),
            iz.wrapping_add(dz),
            iw.wrapping_add(dw),
        );
        grad4(h, fx - dx as f32, fy - dy as f32, fz - dz as f32, fw - dw as f32)
    };
    let (u, v, t, s) = (fade(fx), fade(fy), fade(fz), fade(fw));
    let plane = |dz, dw| {
        lerp(
            lerp(g(0, 0, dz, dw), g(1, 0, dz, dw), u),
            lerp(g(0, 1, dz, dw), g(1, 1, dz, dw), u),
            v,
        )
    };
    let cube = |dw| lerp(plane(0, dw), plane(1, dw), t);
    lerp(cube(0), cube(1), s)
}

/// Cycles repeats the noise every 100000 on each axis (and shifts it by half a cell past a
/// million) to keep the floats precise.
#[inline(always)]
fn wrap(p: f32) -> f32 {
    let correction = if p.abs() >= 1_000_000.0 { 0.5 } else { 0.0 };
    p % 100_000.0 + correction
}

/// A point of noise space: a float or a 2-, 3- or 4-vector, with its signed noise in about
/// [-1, 1] (`snoise_*d`, scaled per dimension as OSL's developers measured).
pub trait Point: Copy + Add<Output = Self> + Mul<f32, Output = Self> {
    const DIMS: usize;
    fn snoise(self) -> f32;
    fn from_fn(f: impl FnMut(usize) -> f32) -> Self;
}

impl Point for f32 {
    const DIMS: usize = 1;
    fn snoise(self) -> f32 {
        0.25 * perlin_1d(wrap(self))
    }
    fn from_fn(mut f: impl FnMut(usize) -> f32) -> f32 {
        f(0)
    }
}

impl Point for Vec2 {
    const DIMS: usize = 2;
    fn snoise(self) -> f32 {
        0.6616 * perlin_2d(wrap(self.x), wrap(self.y))
    }
    fn from_fn(mut f: impl FnMut(usize) -> f32) -> Vec2 {
        Vec2::new(f(0), f(1))
    }
}

impl Point for Vec3 {
    const DIMS: usize = 3;
    fn snoise(self) -> f32 {
        0.9820 * perlin_3d(wrap(self.x), wrap(self.y), wrap(self.z))
    }
    fn from_fn(mut f: impl FnMut(usize) -> f32) -> Vec3 {
        Vec3::new(f(0), f(1), f(2))
    }
}

impl Point for Vec4 {
    const DIMS: usize = 4;
    fn snoise(self) -> f32 {
        0.8344 * perlin_4d(wrap(self.x), wrap(self.y), wrap(self.z), wrap(self.w))
    }
    fn from_fn(mut f: impl FnMut(usize) -> f32) -> Vec4 {
        Vec4::new(f(0), f(1), f(2), f(3))
    }
}

/// The Noise Texture's types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseType {
    Fbm,
    Multifractal,
    HybridMultifractal,
    RidgedMultifractal,
    HeteroTerrain,
}

/// A fractal sum's settings.
#[derive(Clone, Copy, Debug)]
pub struct Fractal {
    pub kind: NoiseType,
    pub detail: f32,
    pub roughness: f32,
    pub lacunarity: f32,
    pub offset: f32,
    pub gain: f32,
    pub normalize: bool,
}

/// Fractal Brownian motion (`noise_fbm`).
pub fn fbm<P: Point>(p: P, detail: f32, roughness: f32, lacunarity: f32, normalize: bool) -> f32 {
    let (mut fscale, mut amp, mut maxamp, mut sum) = (1.0f32, 1.0f32, 0.0f32, 0.0f32);
    for _ in 0..=detail as i32 {
        let t = (p * fscale).snoise();
        sum += t * amp;
        maxamp += amp;
        amp *= roughness;
        fscale *= lacunarity;
    }
    let rmd = detail - detail.floor();
    if rmd != 0.0 {
        let t = (p * fscale).snoise();
        let sum2 = sum + t * amp;
        return if normalize {
            lerp(0.5 * sum / maxamp + 0.5, 0.5 * sum2 / (maxamp + amp) + 0.5, rmd)
        } else {
            lerp(sum, sum2, rmd)
        };
    }
    if normalize {
        0.5 * sum / maxamp + 0.5
    } else {
        sum
    }
}

fn multi_fractal<P: Point>(mut p: P, f: &Fractal) -> f32 {
    let (mut value, mut pwr) = (1.0f32, 1.0f32);
    for _ in 0..=f.detail as i32 {
        value *= pwr * p.snoise() + 1.0;
        pwr *= f.roughness;
        p = p * f.lacunarity;
    }
    let rmd = f.detail - f.detail.floor();
    if rmd != 0.0 {
        value *= rmd * pwr * p.snoise() + 1.0;
    }
    value
}

fn hetero_terrain<P: Point>(mut p: P, f: &Fractal) -> f32 {
    let mut pwr = f.roughness;
    let mut value = f.offset + p.snoise();
    p = p * f.lacunarity;
    for _ in 1..=f.detail as i32 {
        let increment = (p.snoise() + f.offset) * pwr * value;
        value += increment;
        pwr *= f.roughness;
        p = p * f.lacunarity;
    }
    let rmd = f.detail - f.detail.floor();
    if rmd != 0.0 {
        let increment = (p.snoise() + f.offset) * pwr * value;
        value += rmd * increment;
    }
    value
}

fn hybrid_multi_fractal<P: Point>(mut p: P, f: &Fractal) -> f32 {
    let (mut pwr, mut value, mut weight) = (1.0f32, 0.0f32, 1.0f32);
    let mut i = 0;
    while weight > 0.001 && i <= f.detail as i32 {
        weight = weight.min(1.0);
        let signal = (p.snoise() + f.offset) * pwr;
        pwr *= f.roughness;
        value += weight * signal;
        weight *= f.gain * signal;
        p = p * f.lacunarity;
        i += 1;
    }
    let rmd = f.detail - f.detail.floor();
    if rmd != 0.0 && weight > 0.001 {
        weight = weight.min(1.0);
        let signal = (p.snoise() + f.offset) * pwr;
        value += rmd * weight * signal;
    }
    value
}

fn ridged_multi_fractal<P: Point>(mut p: P, f: &Fractal) -> f32 {
    let mut pwr = f.roughness;
    let mut signal = f.offset - p.snoise().abs();
    signal *= signal;
    let mut value = signal;
    for _ in 1..=f.detail as i32 {
        p = p * f.lacunarity;
        let weight = (signal * f.gain).clamp(0.0, 1.0);
        signal = f.offset - p.snoise().abs();
        signal *= signal;
        signal *= weight;
        value += signal * pwr;
        pwr *= f.roughness;
    }
    value
}

/// `noise_select`: the fractal of type `f.kind` at `p`.
fn select<P: Point>(p: P, f: &Fractal) -> f32 {
    match f.kind {
        NoiseType::Fbm => fbm(p, f.detail, f.roughness, f.lacunarity, f.normalize),
        NoiseType::Multifractal => multi_fractal(p, f),
        NoiseType::HybridMultifractal => hybrid_multi_fractal(p, f),
        NoiseType::RidgedMultifractal => ridged_multi_fractal(p, f),
        NoiseType::HeteroTerrain => hetero_terrain(p, f),
    }
}

/// `random_float*_offset`: a seed's offset of noise space, each component in [100, 200].
fn random_offset<P: Point>(seed: f32) -> P {
    if P::DIMS == 1 {
        P::from_fn(|_| 100.0 + hash::float_to_float(seed) * 100.0)
    } else {
        P::from_fn(|i| 100.0 + hash::float2_to_float(seed, i as f32) * 100.0)
    }
}

/// The Noise Texture at `co` (scaled already): Fac and Color (`noise_texture_*d`; only
/// its red, Fac, unless `color`).
pub fn texture<P: Point>(co: P, distortion: f32, f: &Fractal, color: bool) -> (f32, Vec3) {
    let mut p = co;
    if distortion != 0.0 {
        p = p + P::from_fn(|i| (p + random_offset::<P>(i as f32)).snoise() * distortion);
    }
    let value = select(p, f);
    if !color {
        return (value, Vec3::new(value, 0.0, 0.0));
    }
    let n = P::DIMS as f32;
    let g = select(p + random_offset::<P>(n), f);
    let b = select(p + random_offset::<P>(n + 1.0), f);
    (value, Vec3::new(value, g, b))
}
