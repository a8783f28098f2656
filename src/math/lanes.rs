//! The width of the project's structure-of-arrays loops: how many rays, hits or path
//! vertices are processed side by side, each in its own lane of a vector register, and
//! the structure-of-arrays types and accessors those loops share.

use glam::Vec3;

/// One 512-bit register of `f32`s where the CPU has AVX-512, two of AVX2's. The path tracer's
/// vertex groups, Whitted's hit groups and the sampler's streams all use it, so that a group
/// fills the same registers wherever it goes (bench/RESULTS.md has what 16 gained over 8).
pub const LANES: usize = 16;

/// One `f32` per lane.
pub type Lanes = [f32; LANES];

/// A vector per lane, as three component arrays (x of every lane, then y, then z).
pub type Lanes3 = [Lanes; 3];

/// Lane `i` of `a` as a vector.
#[inline(always)]
pub fn get(a: &Lanes3, i: usize) -> Vec3 {
    Vec3::new(a[0][i], a[1][i], a[2][i])
}

/// Writes `v` to lane `i` of `a`.
#[inline(always)]
pub fn set(a: &mut Lanes3, i: usize, v: Vec3) {
    a[0][i] = v.x;
    a[1][i] = v.y;
    a[2][i] = v.z;
}
