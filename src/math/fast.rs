//! `pow` for shading loops: branch-free, so a loop over many lanes vectorises, and without
//! the slow underflow path of libm's `powf` (a Blinn-Phong lobe of exponent 100 underflows
//! for most half vectors, and libm then spends longer than on the result itself).

/// `x^y` for `x ≥ 0` and `y > 0`, as `2^(y·log2 x)`. Relative error about
/// `1e-7·|y·log2 x|`, so below 1e-5 wherever the result is above 1e-30; 0 when the result
/// is below f32's normal range or `x ≤ 0`.
#[inline(always)]
pub fn pow(x: f32, y: f32) -> f32 {
    let e = y * log2(x.max(f32::MIN_POSITIVE));
    let r = exp2(e.max(-126.0));
    if x > 0.0 && e > -126.0 {
        r
    } else {
        0.0
    }
}

/// `log2 x` for normal positive `x`: the exponent plus `ln m / ln 2` of the mantissa
/// `m ∈ [√½, √2)` by the series `ln m = 2·atanh t`, `t = (m − 1)/(m + 1)`, `|t| < 0.172`,
/// whose terms after `t⁹/9` are below 3e-10.
#[inline(always)]
pub fn log2(x: f32) -> f32 {
    let bits = x.to_bits();
    // Split so that the mantissa lands in [√½, √2): subtracting the bits of √½ first moves
    // the exponent boundary to √2.
    let offset = bits.wrapping_sub(0x3f35_04f3);
    let exponent = (offset as i32) >> 23;
    let m = f32::from_bits(bits.wrapping_sub((exponent as u32) << 23));
    let t = (m - 1.0) / (m + 1.0);
    // `2·atanh t / ln 2`: the series' coefficients `2/(2k + 1)` carry the `1/ln 2`.
    const C: [f32; 5] = {
        let s = 2.0 * std::f32::consts::LOG2_E;
        [s, s / 3.0, s / 5.0, s / 7.0, s / 9.0]
    };
    mul_add(t, horner(t * t, &C), exponent as f32)
}

/// `2^x` for `x ∈ [-126, 128)`: the integer part goes to the exponent bits, `2^f` of the
/// rest `f ∈ [-½, ½]` by its Taylor series to degree 7 (error below 1e-8).
#[inline(always)]
pub fn exp2(x: f32) -> f32 {
    // Adding 1.5·2^23 rounds `x` to an integer held in the low mantissa bits (the sum stays
    // in [2^23, 2^24), where the spacing is 1). `x.round() as i32` would do the same, but
    // the cast saturates, and its checks were compiled lane by lane, scalar, in the middle
    // of the vectorised Blinn-Phong loop.
    const ROUNDER: f32 = 12_582_912.0;
    let shifted = x + ROUNDER;
    let i = shifted - ROUNDER;
    let exponent = shifted.to_bits().wrapping_sub(ROUNDER.to_bits()) as i32;
    // `2^g = e^(g·ln 2)`, the Taylor coefficients carrying the powers of `ln 2`.
    const C: [f32; 8] = {
        let l = std::f32::consts::LN_2;
        let mut c = [1.0f32; 8];
        let mut k = 1;
        while k < 8 {
            c[k] = c[k - 1] * l / k as f32;
            k += 1;
        }
        c
    };
    horner(x - i, &C) * f32::from_bits(((exponent + 127) as u32) << 23)
}

/// `(i, f)` with `i = min(floor x, last)` and `f = x − i`, for `x ∈ [0, last + 1]`: the
/// cell of a table lookup at `x` and the weight of its upper entry. `floor x` is `x − ½`
/// rounded to an integer in the low mantissa bits of a sum with 1.5·2^23 (the trick of
/// [`exp2`]): `x as usize` saturates, and its checks were a third of a lookup. At an
/// integer `x` the tie may round down, which gives `f = 1`, the same interpolated value.
#[inline(always)]
pub fn table_cell(x: f32, last: u32) -> (usize, f32) {
    const ROUNDER: f32 = 12_582_912.0;
    let i = ((x - 0.5) + ROUNDER)
        .to_bits()
        .wrapping_sub(ROUNDER.to_bits())
        .min(last);
    (i as usize, x - i as f32)
}

/// `(sin x, cos x)` for `|x| ≤ 1e5`, within 2e-7 of the exact values: branch-free, so
/// that a loop over many sample angles vectorises (libm's `sinf`/`cosf` are calls, one
/// lane at a time, a measurable share of a path render: bench/RESULTS.md). `x` is reduced to `r ∈ [-π/4, π/4]` about
/// the nearest multiple `q` of π/2 (π/2 split in two parts, Cody and Waite), and the
/// quadrant `q mod 4` swaps and negates the minimax polynomials of `r` (Cephes'
/// `sinf`/`cosf` coefficients).
#[inline(always)]
pub fn sin_cos(x: f32) -> (f32, f32) {
    const ROUNDER: f32 = 12_582_912.0;
    const PIO2_HI: f32 = 1.570_796_4;
    const PIO2_LO: f32 = -4.371_139e-8;
    let shifted = mul_add(x, std::f32::consts::FRAC_2_PI, ROUNDER);
    let q = shifted - ROUNDER;
    let quadrant = shifted.to_bits().wrapping_sub(ROUNDER.to_bits());
    let r = mul_add(-q, PIO2_LO, mul_add(-q, PIO2_HI, x));
    let r2 = r * r;
    let s = mul_add(r * r2, horner(r2, &[-1.666_665_5e-1, 8.332_161e-3, -1.951_529_6e-4]), r);
    let c = mul_add(
        r2 * r2,
        horner(r2, &[4.166_664_6e-2, -1.388_731_6e-3, 2.443_315_7e-5]),
        mul_add(-0.5, r2, 1.0),
    );
    // Quadrant 1 is (c, −s), 2 is (−s, −c), 3 is (−c, s).
    let (sin, cos) = if quadrant & 1 == 0 { (s, c) } else { (c, s) };
    let sin_sign = (quadrant & 2) << 30;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 30;
    (
        f32::from_bits(sin.to_bits() ^ sin_sign),
        f32::from_bits(cos.to_bits() ^ cos_sign),
    )
}

/// `Σ c[k]·x^k` by Horner's rule.
#[inline(always)]
fn horner<const N: usize>(x: f32, c: &[f32; N]) -> f32 {
    c.iter().rev().fold(0.0, |acc, &ck| mul_add(acc, x, ck))
}

/// `a·b + c`, fused where the CPU has FMA: a polynomial's chain of dependent steps is what
/// the vectorised shading loops wait on, and a fused step takes half as long.
#[inline(always)]
fn mul_add(a: f32, b: f32, c: f32) -> f32 {
    #[cfg(target_feature = "fma")]
    {
        a.mul_add(b, c)
    }
    #[cfg(not(target_feature = "fma"))]
    {
        a * b + c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log2_and_exp2_match_std_over_their_ranges() {
        for k in 0..100_000 {
            let x = f32::MIN_POSITIVE * 1.000_37f32.powi(k * 2);
            if !x.is_finite() {
                break;
            }
            let (ours, std) = (log2(x), x.log2());
            assert!(
                (ours - std).abs() <= 2e-6 * std.abs().max(1.0),
                "log2 {x}: {ours} vs {std}"
            );
        }
        for k in -126_000..127_000 {
            let x = k as f32 * 1e-3;
            let (ours, std) = (exp2(x), x.exp2());
            assert!((ours / std - 1.0).abs() < 1e-6, "exp2 {x}: {ours} vs {std}");
        }
    }

    /// A lookup through `table_cell` interpolates to the bits of one through `floor`, at
    /// every integer (where the tie may round down), next to them, and in between.
    #[test]
    fn table_cell_interpolates_as_the_floor_does() {
        let last = 63u32;
        let table: Vec<f32> = (0..=last + 1).map(|k| ((k * 7919) % 101) as f32 / 37.0).collect();
        let lerp = |(i, f): (usize, f32)| table[i] * (1.0 - f) + table[i + 1] * f;
        let by_floor = |x: f32| {
            let i = (x.floor() as u32).min(last);
            (i as usize, x - i as f32)
        };
        let mut xs: Vec<f32> = (0..=200_000)
            .map(|k| k as f32 * (last + 1) as f32 / 200_000.0)
            .collect();
        for k in 0..=last + 1 {
            let x = k as f32;
            xs.extend([
                x,
                f32::from_bits(x.to_bits().saturating_sub(1)),
                f32::from_bits(x.to_bits() + 1),
            ]);
        }
        for x in xs.into_iter().filter(|&x| (0.0..=(last + 1) as f32).contains(&x)) {
            let (i, f) = table_cell(x, last);
            assert!(
                i as u32 <= last && (0.0..=1.0).contains(&f),
                "{x}: cell {i}, weight {f}"
            );
            assert_eq!(lerp((i, f)).to_bits(), lerp(by_floor(x)).to_bits(), "{x}");
        }
    }

    #[test]
    fn sin_cos_matches_std() {
        let mut worst = 0.0f32;
        for k in -2_000_000..=2_000_000 {
            let x = k as f32 * 1e-5;
            let (s, c) = sin_cos(x);
            let (es, ec) = (x as f64).sin_cos();
            worst = worst.max((s as f64 - es).abs().max((c as f64 - ec).abs()) as f32);
        }
        for &x in &[1e3f32, -4321.5, 1e5, 12345.678] {
            let (s, c) = sin_cos(x);
            let (es, ec) = (x as f64).sin_cos();
            worst = worst.max((s as f64 - es).abs().max((c as f64 - ec).abs()) as f32);
        }
        assert!(worst < 2e-7, "worst error {worst}");
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn pow_matches_std_for_shading_exponents() {
        for &y in &[0.5f32, 1.0, 2.0, 8.0, 50.0, 96.4, 500.0] {
            for k in 0..=10_000 {
                let x = k as f32 / 10_000.0;
                let (ours, std) = (pow(x, y), x.powf(y));
                if std < 1e-37 {
                    assert!(ours < 1e-37, "pow({x}, {y}) = {ours}, std {std}");
                } else {
                    let tolerance = 2e-7 * (y * x.log2()).abs().max(8.0);
                    assert!(
                        (ours / std - 1.0).abs() < tolerance,
                        "pow({x}, {y}) = {ours}, std {std}"
                    );
                }
            }
        }
        assert_eq!(pow(0.0, 3.0), 0.0);
        assert_eq!(pow(-1.0, 3.0), 0.0);
        assert_eq!(pow(1.0, 77.0), 1.0);
    }
}
