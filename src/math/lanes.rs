//! The width of the project's structure-of-arrays loops: how many rays, hits or path
//! vertices are processed side by side, each in its own lane of a vector register.

/// One 512-bit register of `f32`s where the CPU has AVX-512, two of AVX2's. The path tracer's
/// vertex groups, Whitted's hit groups and the sampler's streams all use it, so that a group
/// fills the same registers wherever it goes (bench/RESULTS.md has what 16 gained over 8).
pub const LANES: usize = 16;
