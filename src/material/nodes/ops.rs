//! What the value nodes compute, as Cycles defines them: the Math node's operations with
//! their safe variants, the Mix node's colour blend modes, and the HSV conversions the
//! hue, saturation, value and colour blends go through.

use crate::math::Vec3;
use std::f32::consts::PI;

/// The Math node's operations, by Blender's names (`bpy` `operation` enum).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MathOp {
    Add,
    Subtract,
    Multiply,
    Divide,
    MultiplyAdd,
    Power,
    Logarithm,
    Sqrt,
    InverseSqrt,
    Absolute,
    Exponent,
    Minimum,
    Maximum,
    LessThan,
    GreaterThan,
    Sign,
    Compare,
    SmoothMin,
    SmoothMax,
    Round,
    Floor,
    Ceil,
    Trunc,
    Fract,
    Modulo,
    FlooredModulo,
    Wrap,
    Snap,
    PingPong,
    Sine,
    Cosine,
    Tangent,
    Arcsine,
    Arccosine,
    Arctangent,
    Arctan2,
    Sinh,
    Cosh,
    Tanh,
    Radians,
    Degrees,
}

impl MathOp {
    pub const ALL: [(&'static str, MathOp); 41] = [
        ("ADD", MathOp::Add),
        ("SUBTRACT", MathOp::Subtract),
        ("MULTIPLY", MathOp::Multiply),
        ("DIVIDE", MathOp::Divide),
        ("MULTIPLY_ADD", MathOp::MultiplyAdd),
        ("POWER", MathOp::Power),
        ("LOGARITHM", MathOp::Logarithm),
        ("SQRT", MathOp::Sqrt),
        ("INVERSE_SQRT", MathOp::InverseSqrt),
        ("ABSOLUTE", MathOp::Absolute),
        ("EXPONENT", MathOp::Exponent),
        ("MINIMUM", MathOp::Minimum),
        ("MAXIMUM", MathOp::Maximum),
        ("LESS_THAN", MathOp::LessThan),
        ("GREATER_THAN", MathOp::GreaterThan),
        ("SIGN", MathOp::Sign),
        ("COMPARE", MathOp::Compare),
        ("SMOOTH_MIN", MathOp::SmoothMin),
        ("SMOOTH_MAX", MathOp::SmoothMax),
        ("ROUND", MathOp::Round),
        ("FLOOR", MathOp::Floor),
        ("CEIL", MathOp::Ceil),
        ("TRUNC", MathOp::Trunc),
        ("FRACT", MathOp::Fract),
        ("MODULO", MathOp::Modulo),
        ("FLOORED_MODULO", MathOp::FlooredModulo),
        ("WRAP", MathOp::Wrap),
        ("SNAP", MathOp::Snap),
        ("PINGPONG", MathOp::PingPong),
        ("SINE", MathOp::Sine),
        ("COSINE", MathOp::Cosine),
        ("TANGENT", MathOp::Tangent),
        ("ARCSINE", MathOp::Arcsine),
        ("ARCCOSINE", MathOp::Arccosine),
        ("ARCTANGENT", MathOp::Arctangent),
        ("ARCTAN2", MathOp::Arctan2),
        ("SINH", MathOp::Sinh),
        ("COSH", MathOp::Cosh),
        ("TANH", MathOp::Tanh),
        ("RADIANS", MathOp::Radians),
        ("DEGREES", MathOp::Degrees),
    ];

    /// `a op b` (and `c` where the operation has a third input). Longer than 80 lines:
    /// one arm for each of the node's 41 operations.
    pub fn eval(self, a: f32, b: f32, c: f32) -> f32 {
        use MathOp::*;
        match self {
            Add => a + b,
            Subtract => a - b,
            Multiply => a * b,
            Divide => safe_divide(a, b),
            MultiplyAdd => a * b + c,
            Power => safe_pow(a, b),
            Logarithm => {
                if a <= 0.0 || b <= 0.0 {
                    0.0
                } else {
                    safe_divide(a.ln(), b.ln())
                }
            }
            Sqrt => a.max(0.0).sqrt(),
            InverseSqrt => {
                if a > 0.0 {
                    1.0 / a.sqrt()
                } else {
                    0.0
                }
            }
            Absolute => a.abs(),
            Exponent => a.exp(),
            Minimum => a.min(b),
            Maximum => a.max(b),
            LessThan => (a < b) as u8 as f32,
            GreaterThan => (a > b) as u8 as f32,
            Sign => {
                if a == 0.0 {
                    0.0
                } else {
                    a.signum()
                }
            }
            Compare => ((a == b) || (a - b).abs() <= c.max(f32::EPSILON)) as u8 as f32,
            SmoothMin => smooth_min(a, b, c),
            SmoothMax => -smooth_min(-a, -b, c),
            Round => (a + 0.5).floor(),
            Floor => a.floor(),
            Ceil => a.ceil(),
            Trunc => a.trunc(),
            Fract => a - a.floor(),
            Modulo => {
                if b != 0.0 {
                    a % b
                } else {
                    0.0
                }
            }
            FlooredModulo => {
                if b != 0.0 {
                    a - (a / b).floor() * b
                } else {
                    0.0
                }
            }
            Wrap => wrap(a, b, c),
            Snap => safe_divide(a, b).floor() * b,
            PingPong => {
                if b != 0.0 {
                    let t = (a - b) / (b * 2.0);
                    ((t - t.floor()) * b * 2.0 - b).abs()
                } else {
                    0.0
                }
            }
            Sine => a.sin(),
            Cosine => a.cos(),
            Tangent => a.tan(),
            Arcsine => a.clamp(-1.0, 1.0).asin(),
            Arccosine => a.clamp(-1.0, 1.0).acos(),
            Arctangent => a.atan(),
            Arctan2 => a.atan2(b),
            Sinh => a.sinh(),
            Cosh => a.cosh(),
            Tanh => a.tanh(),
            Radians => a * (PI / 180.0),
            Degrees => a * (180.0 / PI),
        }
    }
}

fn safe_divide(a: f32, b: f32) -> f32 {
    if b != 0.0 {
        a / b
    } else {
        0.0
    }
}

/// `a^b`, 0 where it is not real (a negative base with a fractional exponent) and for a
/// zero base (Cycles' `compatible_powf`).
fn safe_pow(a: f32, b: f32) -> f32 {
    if a < 0.0 && b != b.floor() {
        return 0.0;
    }
    if b == 0.0 {
        return 1.0;
    }
    if a < 0.0 {
        let p = (-a).powf(b);
        return if (-b) % 2.0 == 0.0 { p } else { -p };
    }
    if a == 0.0 {
        return 0.0;
    }
    a.powf(b)
}

fn smooth_min(a: f32, b: f32, k: f32) -> f32 {
    if k != 0.0 {
        let h = (k - (a - b).abs()).max(0.0) / k;
        a.min(b) - h * h * h * k * (1.0 / 6.0)
    } else {
        a.min(b)
    }
}

/// `value` wrapped into `[min, max)`.
fn wrap(value: f32, max: f32, min: f32) -> f32 {
    let range = max - min;
    if range != 0.0 {
        value - range * ((value - min) / range).floor()
    } else {
        min
    }
}

/// The Mix node's colour blend modes, by Blender's names (`blend_type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blend {
    Mix,
    Darken,
    Multiply,
    Burn,
    Lighten,
    Screen,
    Dodge,
    Add,
    Overlay,
    SoftLight,
    LinearLight,
    Difference,
    Exclusion,
    Subtract,
    Divide,
    Hue,
    Saturation,
    Color,
    Value,
}

impl Blend {
    pub const ALL: [(&'static str, Blend); 19] = [
        ("MIX", Blend::Mix),
        ("DARKEN", Blend::Darken),
        ("MULTIPLY", Blend::Multiply),
        ("BURN", Blend::Burn),
        ("LIGHTEN", Blend::Lighten),
        ("SCREEN", Blend::Screen),
        ("DODGE", Blend::Dodge),
        ("ADD", Blend::Add),
        ("OVERLAY", Blend::Overlay),
        ("SOFT_LIGHT", Blend::SoftLight),
        ("LINEAR_LIGHT", Blend::LinearLight),
        ("DIFFERENCE", Blend::Difference),
        ("EXCLUSION", Blend::Exclusion),
        ("SUBTRACT", Blend::Subtract),
        ("DIVIDE", Blend::Divide),
        ("HUE", Blend::Hue),
        ("SATURATION", Blend::Saturation),
        ("COLOR", Blend::Color),
        ("VALUE", Blend::Value),
    ];

    /// `a` blended with `b` by factor `t`.
    pub fn eval(self, t: f32, a: Vec3, b: Vec3) -> Vec3 {
        let lerp = |x: Vec3| a + (x - a) * t;
        let tm = 1.0 - t;
        let per = |f: &dyn Fn(f32, f32) -> f32| Vec3::new(f(a.x, b.x), f(a.y, b.y), f(a.z, b.z));
        match self {
            Blend::Mix => lerp(b),
            Blend::Add => lerp(a + b),
            Blend::Multiply => lerp(a * b),
            Blend::Subtract => lerp(a - b),
            Blend::Screen => Vec3::ONE - (Vec3::splat(tm) + t * (Vec3::ONE - b)) * (Vec3::ONE - a),
            Blend::Overlay => per(&|a, b| {
                if a < 0.5 {
                    a * (tm + 2.0 * t * b)
                } else {
                    1.0 - (tm + 2.0 * t * (1.0 - b)) * (1.0 - a)
                }
            }),
            Blend::Divide => per(&|a, b| if b != 0.0 { tm * a + t * a / b } else { a }),
            Blend::Difference => lerp((a - b).abs()),
            Blend::Exclusion => lerp(a + b - 2.0 * a * b).max(Vec3::ZERO),
            Blend::Darken => lerp(a.min(b)),
            Blend::Lighten => lerp(a.max(b)),
            Blend::Dodge => per(&|a, b| {
                if a == 0.0 {
                    return a;
                }
                let tmp = 1.0 - t * b;
                if tmp <= 0.0 {
                    1.0
                } else {
                    (a / tmp).min(1.0)
                }
            }),
            Blend::Burn => per(&|a, b| {
                let tmp = tm + t * b;
                if tmp <= 0.0 {
                    0.0
                } else {
                    (1.0 - (1.0 - a) / tmp).clamp(0.0, 1.0)
                }
            }),
            Blend::Hue => {
                let hsv_b = rgb_to_hsv(b);
                if hsv_b.y == 0.0 {
                    return a;
                }
                let mut hsv = rgb_to_hsv(a);
                hsv.x = hsv_b.x;
                lerp(hsv_to_rgb(hsv))
            }
            Blend::Saturation => {
                let mut hsv = rgb_to_hsv(a);
                if hsv.y == 0.0 {
                    return a;
                }
                hsv.y = tm * hsv.y + t * rgb_to_hsv(b).y;
                hsv_to_rgb(hsv)
            }
            Blend::Value => {
                let mut hsv = rgb_to_hsv(a);
                hsv.z = tm * hsv.z + t * rgb_to_hsv(b).z;
                hsv_to_rgb(hsv)
            }
            Blend::Color => {
                let hsv_b = rgb_to_hsv(b);
                if hsv_b.y == 0.0 {
                    return a;
                }
                let mut hsv = rgb_to_hsv(a);
                hsv.x = hsv_b.x;
                hsv.y = hsv_b.y;
                lerp(hsv_to_rgb(hsv))
            }
            Blend::SoftLight => {
                let screen = Vec3::ONE - (Vec3::ONE - b) * (Vec3::ONE - a);
                tm * a + t * ((Vec3::ONE - a) * b * a + a * screen)
            }
            Blend::LinearLight => a + t * (2.0 * b - Vec3::ONE),
        }
    }
}

/// Hue, saturation and value of a linear RGB colour (hue in [0, 1)), as Cycles converts.
pub fn rgb_to_hsv(rgb: Vec3) -> Vec3 {
    let cmax = rgb.max_element();
    let cmin = rgb.min_element();
    let cdelta = cmax - cmin;
    let v = cmax;
    let s = if cmax != 0.0 { cdelta / cmax } else { 0.0 };
    if s == 0.0 {
        return Vec3::new(0.0, 0.0, v);
    }
    let c = (Vec3::splat(cmax) - rgb) / cdelta;
    let mut h = if rgb.x == cmax {
        c.z - c.y
    } else if rgb.y == cmax {
        2.0 + c.x - c.z
    } else {
        4.0 + c.y - c.x
    };
    h /= 6.0;
    if h < 0.0 {
        h += 1.0;
    }
    Vec3::new(h, s, v)
}

/// The linear RGB colour of a hue, saturation and value.
pub fn hsv_to_rgb(hsv: Vec3) -> Vec3 {
    let (h, s, v) = (hsv.x, hsv.y, hsv.z);
    if s == 0.0 {
        return Vec3::splat(v);
    }
    let h = if h == 1.0 { 0.0 } else { h } * 6.0;
    let i = h.floor();
    let f = h - i;
    let p = v * (1.0 - s);
    let q = v * (1.0 - s * f);
    let t = v * (1.0 - s * (1.0 - f));
    match i as i32 {
        0 => Vec3::new(v, t, p),
        1 => Vec3::new(q, v, p),
        2 => Vec3::new(p, v, t),
        3 => Vec3::new(p, q, v),
        4 => Vec3::new(t, p, v),
        _ => Vec3::new(v, p, q),
    }
}

/// The Vector Math node's operations, by Blender's names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VectorOp {
    Add,
    Subtract,
    Multiply,
    Divide,
    MultiplyAdd,
    CrossProduct,
    Project,
    Reflect,
    Refract,
    Faceforward,
    DotProduct,
    Distance,
    Length,
    Scale,
    Normalize,
    Snap,
    Floor,
    Ceil,
    Modulo,
    Wrap,
    Fraction,
    Absolute,
    Minimum,
    Maximum,
    Sine,
    Cosine,
    Tangent,
}

impl VectorOp {
    pub const ALL: [(&'static str, VectorOp); 27] = [
        ("ADD", VectorOp::Add),
        ("SUBTRACT", VectorOp::Subtract),
        ("MULTIPLY", VectorOp::Multiply),
        ("DIVIDE", VectorOp::Divide),
        ("MULTIPLY_ADD", VectorOp::MultiplyAdd),
        ("CROSS_PRODUCT", VectorOp::CrossProduct),
        ("PROJECT", VectorOp::Project),
        ("REFLECT", VectorOp::Reflect),
        ("REFRACT", VectorOp::Refract),
        ("FACEFORWARD", VectorOp::Faceforward),
        ("DOT_PRODUCT", VectorOp::DotProduct),
        ("DISTANCE", VectorOp::Distance),
        ("LENGTH", VectorOp::Length),
        ("SCALE", VectorOp::Scale),
        ("NORMALIZE", VectorOp::Normalize),
        ("SNAP", VectorOp::Snap),
        ("FLOOR", VectorOp::Floor),
        ("CEIL", VectorOp::Ceil),
        ("MODULO", VectorOp::Modulo),
        ("WRAP", VectorOp::Wrap),
        ("FRACTION", VectorOp::Fraction),
        ("ABSOLUTE", VectorOp::Absolute),
        ("MINIMUM", VectorOp::Minimum),
        ("MAXIMUM", VectorOp::Maximum),
        ("SINE", VectorOp::Sine),
        ("COSINE", VectorOp::Cosine),
        ("TANGENT", VectorOp::Tangent),
    ];
}

/// Cycles' `svm_vector_math`: the Vector output and the Value output (0 where the operation
/// gives a vector, and the vector 0 where it gives a value).
pub fn vector_math(op: VectorOp, a: Vec3, b: Vec3, c: Vec3, scale: f32) -> (Vec3, f32) {
    let safe_div = |a: Vec3, b: Vec3| Vec3::select(b.cmpeq(Vec3::ZERO), Vec3::ZERO, a / b);
    let per = |f: &dyn Fn(f32, f32, f32) -> f32| Vec3::new(f(a.x, b.x, c.x), f(a.y, b.y, c.y), f(a.z, b.z, c.z));
    let v = |v: Vec3| (v, 0.0);
    match op {
        VectorOp::Add => v(a + b),
        VectorOp::Subtract => v(a - b),
        VectorOp::Multiply => v(a * b),
        VectorOp::Divide => v(safe_div(a, b)),
        VectorOp::MultiplyAdd => v(a * b + c),
        VectorOp::CrossProduct => v(a.cross(b)),
        VectorOp::Project => {
            let l2 = b.dot(b);
            v(if l2 != 0.0 { b * (a.dot(b) / l2) } else { Vec3::ZERO })
        }
        VectorOp::Reflect => {
            let n = b.normalize_or_zero();
            v(a - 2.0 * n * a.dot(n))
        }
        VectorOp::Refract => {
            let n = b.normalize_or_zero();
            let (d, eta) = (n.dot(a), scale);
            let k = 1.0 - eta * eta * (1.0 - d * d);
            v(if k < 0.0 {
                Vec3::ZERO
            } else {
                eta * a - (eta * d + k.sqrt()) * n
            })
        }
        VectorOp::Faceforward => v(if c.dot(b) < 0.0 { a } else { -a }),
        VectorOp::DotProduct => (Vec3::ZERO, a.dot(b)),
        VectorOp::Distance => (Vec3::ZERO, a.distance(b)),
        VectorOp::Length => (Vec3::ZERO, a.length()),
        VectorOp::Scale => v(a * scale),
        VectorOp::Normalize => {
            let l = a.length();
            v(if l != 0.0 { a / l } else { a })
        }
        VectorOp::Snap => v(safe_div(a, b).floor() * b),
        VectorOp::Floor => v(a.floor()),
        VectorOp::Ceil => v(a.ceil()),
        VectorOp::Modulo => v(per(&|a, b, _| MathOp::Modulo.eval(a, b, 0.0))),
        VectorOp::Wrap => v(per(&|a, b, c| MathOp::Wrap.eval(a, b, c))),
        VectorOp::Fraction => v(a - a.floor()),
        VectorOp::Absolute => v(a.abs()),
        VectorOp::Minimum => v(a.min(b)),
        VectorOp::Maximum => v(a.max(b)),
        VectorOp::Sine => v(per(&|a, _, _| a.sin())),
        VectorOp::Cosine => v(per(&|a, _, _| a.cos())),
        VectorOp::Tangent => v(per(&|a, _, _| a.tan())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safe_operations_give_zero_where_cycles_does() {
        assert_eq!(MathOp::Divide.eval(1.0, 0.0, 0.0), 0.0);
        assert_eq!(MathOp::Power.eval(-2.0, 0.5, 0.0), 0.0);
        assert_eq!(MathOp::Power.eval(-2.0, 3.0, 0.0), -8.0);
        assert!((MathOp::Logarithm.eval(8.0, 2.0, 0.0) - 3.0).abs() < 1e-6);
        assert_eq!(MathOp::Modulo.eval(-1.5, 1.0, 0.0), -0.5);
        assert_eq!(MathOp::FlooredModulo.eval(-1.5, 1.0, 0.0), 0.5);
        assert_eq!(MathOp::Wrap.eval(1.25, 1.0, 0.0), 0.25);
        assert_eq!(MathOp::PingPong.eval(1.25, 1.0, 0.0), 0.75);
        assert_eq!(MathOp::Compare.eval(0.5, 0.55, 0.1), 1.0);
    }

    #[test]
    fn hsv_round_trips() {
        for rgb in [
            Vec3::new(0.2, 0.5, 0.9),
            Vec3::new(0.9, 0.1, 0.3),
            Vec3::new(0.4, 0.8, 0.1),
        ] {
            let back = hsv_to_rgb(rgb_to_hsv(rgb));
            assert!((back - rgb).abs().max_element() < 1e-6, "{rgb} -> {back}");
        }
    }

    #[test]
    fn blends_at_factor_zero_keep_the_first_colour() {
        let (a, b) = (Vec3::new(0.2, 0.6, 0.4), Vec3::new(0.9, 0.1, 0.5));
        for (name, blend) in Blend::ALL {
            if matches!(blend, Blend::LinearLight) {
                continue; // a + t(2b − 1): also a at t = 0, below
            }
            let c = blend.eval(0.0, a, b);
            assert!((c - a).abs().max_element() < 1e-6, "{name}: {c}");
        }
        assert_eq!(Blend::LinearLight.eval(0.0, a, b), a);
        assert_eq!(Blend::Lighten.eval(1.0, a, b), a.max(b));
    }
}
