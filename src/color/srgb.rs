//! The sRGB transfer functions (IEC 61966-2-1, piecewise), and 8-bit quantisation.
//!
//! * `linear_to_srgb` is the OETF: `12.92·x` below 0.0031308, else `1.055·x^(1/2.4) − 0.055`.
//! * `srgb_to_linear` is its inverse (the EOTF): `v/12.92` up to 0.04045, else
//!   `((v + 0.055)/1.055)^2.4`.
//!
//! Blender's "Standard" view is exactly `linear_to_srgb(clamp(x, 0, 1))`, and 8-bit files
//! round to nearest (`floor(255·v + 0.5)`), see `docs/blender-conventions.md` §9.

use crate::math::Vec3;
use std::sync::OnceLock;

/// sRGB OETF: scene/display-linear value to the sRGB-encoded value. Not clamped: values above
/// 1 encode above 1 and negative values follow the linear segment.
#[inline]
pub fn linear_to_srgb(x: f32) -> f32 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// sRGB EOTF: sRGB-encoded value (nominally in [0, 1]) to linear. Not clamped.
#[inline]
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// f64 EOTF, used to build tables and thresholds.
#[inline]
pub(crate) fn srgb_to_linear_f64(v: f64) -> f64 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear value of an 8-bit sRGB code (table lookup, exact to f32 precision).
#[inline]
pub fn srgb8_to_linear(v: u8) -> f32 {
    static TABLE: OnceLock<[f32; 256]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = [0.0f32; 256];
        for (i, e) in t.iter_mut().enumerate() {
            *e = srgb_to_linear_f64(i as f64 / 255.0) as f32;
        }
        t
    })[v as usize]
}

/// Entries of [`srgb_to_linear_interpolated`]'s table over [0, 1].
const DECODE_STEPS: usize = 4096;

/// [`srgb_to_linear`] from a table of 4097 points with linear interpolation, for values in
/// [0, 1] such as bilinearly filtered 8-bit texels (others take the formula). The error is
/// below 1e-7: the curve's second derivative is at most 2.1 there, so a chord of width
/// 1/4096 is within 2.1/(8·4096²) of it. A texture lookup decodes three channels, and
/// `powf` for each was a sixth of a textured render.
#[inline]
pub fn srgb_to_linear_interpolated(v: f32) -> f32 {
    decode_interpolated(decode_table(), v)
}

/// [`srgb_to_linear_interpolated`] of each channel, with one look at the table.
#[inline]
pub fn srgb_to_linear_interpolated3(v: Vec3) -> Vec3 {
    let t = decode_table();
    Vec3::new(
        decode_interpolated(t, v.x),
        decode_interpolated(t, v.y),
        decode_interpolated(t, v.z),
    )
}

/// The table of [`srgb_to_linear_interpolated`]: its length is part of the type, so
/// lookups need no bounds checks.
fn decode_table() -> &'static [f32; DECODE_STEPS + 1] {
    static TABLE: OnceLock<Box<[f32; DECODE_STEPS + 1]>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut t = Box::new([0.0f32; DECODE_STEPS + 1]);
        for (i, e) in t.iter_mut().enumerate() {
            *e = srgb_to_linear_f64(i as f64 / DECODE_STEPS as f64) as f32;
        }
        t
    })
}

#[inline(always)]
fn decode_interpolated(t: &[f32; DECODE_STEPS + 1], v: f32) -> f32 {
    if !(0.0..=1.0).contains(&v) {
        return srgb_to_linear(v);
    }
    let x = v * DECODE_STEPS as f32;
    // Through `i32`: its saturating conversion is a third of `usize`'s.
    let i = (x as i32).clamp(0, DECODE_STEPS as i32 - 1) as usize;
    let f = x - i as f32;
    t[i] + (t[i + 1] - t[i]) * f
}

/// Round an encoded value in [0, 1] to the nearest 8-bit code (clamped; NaN gives 0).
#[inline]
pub fn quantize_u8(v: f32) -> u8 {
    // `as u8` saturates and maps NaN to 0.
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// Linear value to its 8-bit sRGB code: `round(255·OETF(clamp(x,0,1)))`.
#[inline]
pub fn linear_to_srgb8(x: f32) -> u8 {
    quantize_u8(linear_to_srgb(x.clamp(0.0, 1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_f32() {
        for i in 0..=1000 {
            let x = i as f32 / 1000.0;
            let back = srgb_to_linear(linear_to_srgb(x));
            assert!((back - x).abs() <= 2e-6 + 1e-5 * x, "{x} -> {back}");
        }
    }

    #[test]
    fn interpolated_decoding_matches_the_formula() {
        let mut worst = 0.0f64;
        for i in 0..=1_000_000 {
            let v = i as f32 / 1_000_000.0;
            let exact = srgb_to_linear_f64(v as f64);
            worst = worst.max((srgb_to_linear_interpolated(v) as f64 - exact).abs());
        }
        assert!(worst < 2e-7, "worst error {worst}");
        assert_eq!(srgb_to_linear_interpolated(0.0), 0.0);
        assert_eq!(srgb_to_linear_interpolated(1.0), 1.0);
        assert_eq!(srgb_to_linear_interpolated(1.5), srgb_to_linear(1.5));
        assert_eq!(srgb_to_linear_interpolated(-0.5), srgb_to_linear(-0.5));
    }

    #[test]
    fn round_trip_u8_is_exact() {
        for v in 0..=255u8 {
            assert_eq!(linear_to_srgb8(srgb8_to_linear(v)), v);
        }
    }

    #[test]
    fn known_values() {
        assert_eq!(linear_to_srgb(0.0), 0.0);
        assert!((linear_to_srgb(1.0) - 1.0).abs() < 1e-6);
        // 18% grey encodes to 118/255 (0.4613...).
        assert!((linear_to_srgb(0.18) - 0.461_356).abs() < 1e-5);
        assert_eq!(linear_to_srgb8(0.18), 118);
        // The two pieces meet continuously.
        let a = 0.003_130_8f32;
        assert!((12.92 * a - (1.055 * a.powf(1.0 / 2.4) - 0.055)).abs() < 1e-6);
        assert!((srgb8_to_linear(128) - 0.215_861).abs() < 1e-5);
    }

    #[test]
    fn quantize_rounds_to_nearest() {
        assert_eq!(quantize_u8(0.5 / 255.0 - 1e-6), 0);
        assert_eq!(quantize_u8(0.5 / 255.0 + 1e-6), 1);
        assert_eq!(quantize_u8(2.0), 255);
        assert_eq!(quantize_u8(-1.0), 0);
        assert_eq!(quantize_u8(f32::NAN), 0);
    }
}
