//! The flat list of colour operations a display/view/look compiles to, and how each one
//! changes a pixel. Everything a config's transforms say becomes one of these, in either
//! direction, so that a processor is a plain loop over a `Vec<Op>`.

use super::lut::{Lut1d, Lut3d};
use glam::{DMat3, DVec3, Mat3, Vec3};
use std::sync::Arc;

/// The smallest value `log2` is taken of: OCIO clamps non-positive input to the smallest
/// normal float before its log ops.
const LOG_MIN: f32 = f32::MIN_POSITIVE;

/// One operation on linear or encoded RGB.
#[derive(Debug, Clone)]
pub enum Op {
    /// `m·rgb + offset`.
    Matrix {
        m: Mat3,
        offset: Vec3,
    },
    /// `log2(max(x, MIN_POSITIVE))` per channel.
    Log2,
    /// `2^x` per channel.
    Exp2,
    /// `max(x, 0)^e` per channel (OCIO's default negative style, "clamp").
    Power(Vec3),
    /// The sRGB-like curve with a linear toe (`ExponentWithLinearTransform`), from encoded
    /// to linear (`to_linear`) or back; negative values follow the linear part, as with
    /// OCIO's default negative style.
    MonCurve {
        gamma: Vec3,
        offset: Vec3,
        to_linear: bool,
    },
    Lut1d {
        lut: Arc<Lut1d>,
        inverse: bool,
    },
    Lut3d {
        lut: Arc<Lut3d>,
        tetrahedral: bool,
    },
    /// ASC CDL in OCIO v2's default "no clamp" style: `x·slope + offset`, the power on
    /// non-negative values only (NaN becomes 0), then saturation about Rec.709 luma.
    Cdl {
        slope: Vec3,
        offset: Vec3,
        power: Vec3,
        saturation: f32,
    },
    /// OCIO's `GradingPrimaryTransform`, log style, forward.
    GradingLog(super::grading::PrimaryLog),
    /// OCIO's `GradingToneTransform`, forward.
    GradingTone(super::grading::Tone),
}

impl Op {
    /// An affine map in f64 (folded with its neighbours before it becomes an [`Op::Matrix`]).
    pub fn matrix(m: DMat3, offset: DVec3) -> Op {
        Op::Matrix {
            m: m.as_mat3(),
            offset: offset.as_vec3(),
        }
    }

    #[inline]
    pub fn apply(&self, x: Vec3) -> Vec3 {
        match self {
            Op::Matrix { m, offset } => *m * x + *offset,
            Op::Log2 => x.max(Vec3::splat(LOG_MIN)).map(f32::log2),
            Op::Exp2 => x.map(f32::exp2),
            Op::Power(e) => Vec3::new(x.x.max(0.0).powf(e.x), x.y.max(0.0).powf(e.y), x.z.max(0.0).powf(e.z)),
            Op::MonCurve {
                gamma,
                offset,
                to_linear,
            } => {
                let f = |v: f32, g: f32, o: f32| mon_curve(v, g, o, *to_linear);
                Vec3::new(
                    f(x.x, gamma.x, offset.x),
                    f(x.y, gamma.y, offset.y),
                    f(x.z, gamma.z, offset.z),
                )
            }
            Op::Lut1d { lut, inverse } => {
                if *inverse {
                    lut.apply_inverse(x)
                } else {
                    lut.apply(x)
                }
            }
            Op::Lut3d { lut, tetrahedral } => {
                if *tetrahedral {
                    lut.tetrahedral(x)
                } else {
                    lut.trilinear(x)
                }
            }
            Op::Cdl {
                slope,
                offset,
                power,
                saturation,
            } => {
                let v = x * *slope + *offset;
                let p = |v: f32, e: f32| {
                    if v.is_nan() {
                        0.0
                    } else if v < 0.0 {
                        v
                    } else {
                        v.powf(e)
                    }
                };
                let v = Vec3::new(p(v.x, power.x), p(v.y, power.y), p(v.z, power.z));
                let luma = v.dot(Vec3::new(0.2126, 0.7152, 0.0722));
                Vec3::splat(luma) + (v - Vec3::splat(luma)) * *saturation
            }
            Op::GradingLog(g) => g.apply(x),
            Op::GradingTone(t) => t.apply(x),
        }
    }
}

/// The "monitor curve" of `ExponentWithLinearTransform`: `((v + o)/(1 + o))^g` above the
/// break point, the tangent line through the origin at and below it (negatives included).
fn mon_curve(v: f32, gamma: f32, offset: f32, to_linear: bool) -> f32 {
    // OCIO nudges the parameters off their singular values, and works in f64.
    let g = (gamma as f64).max(1.0 + 1e-6);
    let o = (offset as f64).max(1e-6);
    let brk_enc = o / (g - 1.0);
    let brk_lin = ((brk_enc + o) / (1.0 + o)).powf(g);
    let slope = brk_lin / brk_enc;
    let v64 = v as f64;
    let r = if to_linear {
        if v64 <= brk_enc {
            v64 * slope
        } else {
            ((v64 + o) / (1.0 + o)).powf(g)
        }
    } else if v64 <= brk_lin {
        v64 / slope
    } else {
        (1.0 + o) * v64.powf(1.0 / g) - o
    };
    r as f32
}

/// Appends `op`, folding it into a preceding affine map where both are affine; affine maps
/// are kept in f64 until [`finish`].
pub fn push(ops: &mut Vec<Pending>, op: Pending) {
    if let (Some(Pending::Affine(m0, o0)), Pending::Affine(m1, o1)) = (ops.last(), &op) {
        let (m, o) = (*m1 * *m0, *m1 * *o0 + *o1);
        ops.pop();
        ops.push(Pending::Affine(m, o));
        return;
    }
    ops.push(op);
}

/// An op while a processor is being compiled: affine maps in f64, to be folded.
#[derive(Debug, Clone)]
pub enum Pending {
    Affine(DMat3, DVec3),
    Op(Op),
}

/// The compiled ops, identity affine maps dropped.
pub fn finish(ops: Vec<Pending>) -> Vec<Op> {
    ops.into_iter()
        .filter_map(|p| match p {
            Pending::Affine(m, o) => {
                let identity = (m - DMat3::IDENTITY).to_cols_array().iter().all(|v| v.abs() < 1e-12)
                    && o.abs().max_element() < 1e-12;
                (!identity).then(|| Op::matrix(m, o))
            }
            Pending::Op(op) => Some(op),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mon_curve_is_the_srgb_curve_and_inverts() {
        for v in [0.0f32, 0.001, 0.02, 0.2, 0.5, 1.0, -0.3] {
            let lin = mon_curve(v, 2.4, 0.055, true);
            let want = if v < 0.0 {
                v / 12.92321
            } else {
                crate::color::srgb_to_linear(v)
            };
            assert!((lin - want).abs() < 2e-6, "{v}: {lin} vs {want}");
            assert!((mon_curve(lin, 2.4, 0.055, false) - v).abs() < 2e-6);
        }
    }

    #[test]
    fn affine_maps_fold() {
        let mut ops = Vec::new();
        push(
            &mut ops,
            Pending::Affine(DMat3::from_diagonal(DVec3::splat(2.0)), DVec3::ONE),
        );
        push(
            &mut ops,
            Pending::Affine(DMat3::from_diagonal(DVec3::splat(0.5)), DVec3::splat(-0.5)),
        );
        assert!(finish(ops).is_empty()); // 0.5·(2x + 1) − 0.5 = x
    }
}
