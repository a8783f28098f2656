//! Cycles' White Noise Texture (`svm/white_noise.h`): the bits of the point hashed into a
//! value and a colour in [0, 1].

use glam::Vec3;

use super::hash;

/// Value and Color of a White Noise of `dims` dimensions at `v` and `w`.
pub fn white_noise(dims: u8, v: Vec3, w: f32) -> (f32, Vec3) {
    match dims {
        1 => (hash::float_to_float(w), hash::float_to_float3(w)),
        2 => (hash::float2_to_float(v.x, v.y), hash::float2_to_float3(v.x, v.y)),
        4 => {
            let p = v.extend(w);
            (hash::float4_to_float(p), hash::float4_to_float3(p))
        }
        _ => (hash::float3_to_float(v.x, v.y, v.z), hash::float3_to_float3(v)),
    }
}
