//! Cycles' hashes (`util/hash.h`): Jenkins' lookup3 of one to four 32-bit keys, floats
//! hashed by their bits into [0, 1], and the signed PCG hashes of integer cells that
//! Voronoi uses.

use glam::{Vec3, Vec4};

#[inline(always)]
fn rot(x: u32, k: u32) -> u32 {
    x.rotate_left(k)
}

/// lookup3's `final`.
#[inline(always)]
fn finish(mut a: u32, mut b: u32, mut c: u32) -> u32 {
    c ^= b;
    c = c.wrapping_sub(rot(b, 14));
    a ^= c;
    a = a.wrapping_sub(rot(c, 11));
    b ^= a;
    b = b.wrapping_sub(rot(a, 25));
    c ^= b;
    c = c.wrapping_sub(rot(b, 16));
    a ^= c;
    a = a.wrapping_sub(rot(c, 4));
    b ^= a;
    b = b.wrapping_sub(rot(a, 14));
    c ^= b;
    c.wrapping_sub(rot(b, 24))
}

/// lookup3's `mix`.
#[inline(always)]
fn mix(mut a: u32, mut b: u32, mut c: u32) -> (u32, u32, u32) {
    a = a.wrapping_sub(c);
    a ^= rot(c, 4);
    c = c.wrapping_add(b);
    b = b.wrapping_sub(a);
    b ^= rot(a, 6);
    a = a.wrapping_add(c);
    c = c.wrapping_sub(b);
    c ^= rot(b, 8);
    b = b.wrapping_add(a);
    a = a.wrapping_sub(c);
    a ^= rot(c, 16);
    c = c.wrapping_add(b);
    b = b.wrapping_sub(a);
    b ^= rot(a, 19);
    a = a.wrapping_add(c);
    c = c.wrapping_sub(b);
    c ^= rot(b, 4);
    b = b.wrapping_add(a);
    (a, b, c)
}

const SEED: u32 = 0xdeadbeef;

#[inline]
pub fn hash_uint(kx: u32) -> u32 {
    let a = SEED.wrapping_add((1 << 2) + 13);
    finish(a.wrapping_add(kx), a, a)
}

#[inline]
pub fn hash_uint2(kx: u32, ky: u32) -> u32 {
    let a = SEED.wrapping_add((2 << 2) + 13);
    finish(a.wrapping_add(kx), a.wrapping_add(ky), a)
}

#[inline]
pub fn hash_uint3(kx: u32, ky: u32, kz: u32) -> u32 {
    let a = SEED.wrapping_add((3 << 2) + 13);
    finish(a.wrapping_add(kx), a.wrapping_add(ky), a.wrapping_add(kz))
}

#[inline]
pub fn hash_uint4(kx: u32, ky: u32, kz: u32, kw: u32) -> u32 {
    let s = SEED.wrapping_add((4 << 2) + 13);
    let (a, b, c) = mix(s.wrapping_add(kx), s.wrapping_add(ky), s.wrapping_add(kz));
    finish(a.wrapping_add(kw), b, c)
}

/// [0, u32::MAX] to [0, 1] (`uint_to_float_incl`).
#[inline]
fn to_unit(n: u32) -> f32 {
    n as f32 * (1.0 / u32::MAX as f32)
}

#[inline]
pub fn float_to_float(k: f32) -> f32 {
    to_unit(hash_uint(k.to_bits()))
}

#[inline]
pub fn float2_to_float(x: f32, y: f32) -> f32 {
    to_unit(hash_uint2(x.to_bits(), y.to_bits()))
}

#[inline]
pub fn float3_to_float(x: f32, y: f32, z: f32) -> f32 {
    to_unit(hash_uint3(x.to_bits(), y.to_bits(), z.to_bits()))
}

#[inline]
pub fn float4_to_float(k: Vec4) -> f32 {
    to_unit(hash_uint4(k.x.to_bits(), k.y.to_bits(), k.z.to_bits(), k.w.to_bits()))
}

pub fn float_to_float3(k: f32) -> Vec3 {
    Vec3::new(float_to_float(k), float2_to_float(k, 1.0), float2_to_float(k, 2.0))
}

pub fn float2_to_float3(x: f32, y: f32) -> Vec3 {
    Vec3::new(
        float2_to_float(x, y),
        float3_to_float(x, y, 1.0),
        float3_to_float(x, y, 2.0),
    )
}

pub fn float3_to_float3(k: Vec3) -> Vec3 {
    Vec3::new(
        float3_to_float(k.x, k.y, k.z),
        float4_to_float(k.extend(1.0)),
        float4_to_float(k.extend(2.0)),
    )
}

pub fn float4_to_float3(k: Vec4) -> Vec3 {
    Vec3::new(
        float4_to_float(k),
        float4_to_float(Vec4::new(k.z, k.x, k.w, k.y)),
        float4_to_float(Vec4::new(k.w, k.z, k.y, k.x)),
    )
}

const PCG_MUL: i32 = 1664525;
const PCG_ADD: i32 = 1013904223;

/// `hash_pcg2d_i`.
pub fn pcg2(v: [i32; 2]) -> [i32; 2] {
    let [mut x, mut y] = v.map(|c| c.wrapping_mul(PCG_MUL).wrapping_add(PCG_ADD));
    x = x.wrapping_add(y.wrapping_mul(PCG_MUL));
    y = y.wrapping_add(x.wrapping_mul(PCG_MUL));
    x ^= x >> 16;
    y ^= y >> 16;
    x = x.wrapping_add(y.wrapping_mul(PCG_MUL));
    y = y.wrapping_add(x.wrapping_mul(PCG_MUL));
    [x & 0x7FFF_FFFF, y & 0x7FFF_FFFF]
}

/// `hash_pcg3d_i`.
pub fn pcg3(v: [i32; 3]) -> [i32; 3] {
    let [mut x, mut y, mut z] = v.map(|c| c.wrapping_mul(PCG_MUL).wrapping_add(PCG_ADD));
    x = x.wrapping_add(y.wrapping_mul(z));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    x ^= x >> 16;
    y ^= y >> 16;
    z ^= z >> 16;
    x = x.wrapping_add(y.wrapping_mul(z));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    [x & 0x7FFF_FFFF, y & 0x7FFF_FFFF, z & 0x7FFF_FFFF]
}

/// `hash_pcg4d_i`.
pub fn pcg4(v: [i32; 4]) -> [i32; 4] {
    let [mut x, mut y, mut z, mut w] = v.map(|c| c.wrapping_mul(PCG_MUL).wrapping_add(PCG_ADD));
    x = x.wrapping_add(y.wrapping_mul(w));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    w = w.wrapping_add(y.wrapping_mul(z));
    x ^= x >> 16;
    y ^= y >> 16;
    z ^= z >> 16;
    w ^= w >> 16;
    x = x.wrapping_add(y.wrapping_mul(w));
    y = y.wrapping_add(z.wrapping_mul(x));
    z = z.wrapping_add(x.wrapping_mul(y));
    w = w.wrapping_add(y.wrapping_mul(z));
    [x, y, z, w].map(|c| c & 0x7FFF_FFFF)
}

/// A PCG hash's components into [0, 1] (`hash_int*_to_float*`).
#[inline]
pub fn pcg_unit<const N: usize>(h: [i32; N]) -> [f32; N] {
    h.map(|c| c as f32 * (1.0 / 0x7FFF_FFFFu32 as f32))
}

pub fn float3_to_float2(k: Vec3) -> [f32; 2] {
    [float3_to_float(k.x, k.y, k.z), float3_to_float(k.z, k.x, k.y)]
}

pub fn float4_to_float2(k: Vec4) -> [f32; 2] {
    [float4_to_float(k), float4_to_float(Vec4::new(k.z, k.x, k.w, k.y))]
}
