//! LDR-FLIP (Andersson et al., "FLIP: A Difference Evaluator for Alternating Images", HPG 2020),
//! following NVIDIA's reference implementation (`flip-evaluator`, FLIP.h v1.x) step by step and
//! in f32, so that the numbers agree with it (see `tests/flip_vs_nvidia.rs`):
//!
//! 1. sRGB-encoded input → linear RGB (clamped to [0, 1]) → XYZ → YCxCz (opponent space).
//! 2. Colour pipeline: contrast-sensitivity filtering (separable Gaussians in degrees of visual
//!    angle; the blue-yellow CSF is a sum of two Gaussians, filtered as two separable parts),
//!    back to linear RGB and clamp, CIELAB, Hunt adjustment (`a, b ·= L/100`), HyAB distance,
//!    `^0.7`, and the two-segment remap (`[0, 0.4·cmax] → [0, 0.95]`, rest to `(0.95, 1]`).
//! 3. Feature pipeline on the achromatic channel: 1st and 2nd derivative-of-Gaussian filters
//!    (σ = ½·0.082 degrees), edge and point magnitudes, `(max(|Δedge|, |Δpoint|)/√2)^0.5`.
//! 4. Per pixel `ΔE_c^(1 − ΔE_f)`; the mean over pixels is the FLIP score.

use super::RgbImage32;
use crate::color::srgb_to_linear;
use rayon::prelude::*;
use std::f32::consts::PI;

/// Pixels per degree of `flip-evaluator`'s default viewing conditions: 0.7 m from a 0.7 m
/// wide monitor with 3840 pixels across (≈ 67.0206).
pub const DEFAULT_PPD: f32 = 0.7 * (3840.0 / 0.7) * (PI / 180.0);

/// Pixels per degree for a viewing distance, monitor width in pixels and in metres.
pub fn ppd(distance_m: f32, resolution_x: f32, monitor_width_m: f32) -> f32 {
    distance_m * (resolution_x / monitor_width_m) * (PI / 180.0)
}

/// Output of [`flip`].
#[derive(Clone, Debug)]
pub struct FlipResult {
    /// Mean FLIP error over all pixels, in [0, 1] (0 = identical).
    pub mean: f32,
    /// Per-pixel FLIP error, row-major, top row first.
    pub error_map: Vec<f32>,
}

// FLIP constants.
const GQC: f32 = 0.7;
const GPC: f32 = 0.4;
const GPT: f32 = 0.95;
const GW: f32 = 0.082;
const GQF: f32 = 0.5;
// CSF Gaussians (a, b) per channel (Y, Cx, Cz); the second is used by Cz only.
const A1: [f32; 3] = [1.0, 1.0, 34.1];
const B1: [f32; 3] = [0.0047, 0.0053, 0.04];
const A2: [f32; 3] = [0.0, 0.0, 13.5];
const B2: [f32; 3] = [1.0e-5, 1.0e-5, 0.025];

const ILLUMINANT: [f32; 3] = [0.950_428_56, 1.0, 1.088_900_4];
const INV_ILLUMINANT: [f32; 3] = [1.052_156_9, 1.0, 0.918_357_7];

#[inline]
fn linear_rgb_to_xyz(c: [f32; 3]) -> [f32; 3] {
    let a11 = 10135552.0f32 / 24577794.0;
    let a12 = 8788810.0f32 / 24577794.0;
    let a13 = 4435075.0f32 / 24577794.0;
    let a21 = 2613072.0f32 / 12288897.0;
    let a22 = 8788810.0f32 / 12288897.0;
    let a23 = 887015.0f32 / 12288897.0;
    let a31 = 1425312.0f32 / 73733382.0;
    let a32 = 8788810.0f32 / 73733382.0;
    let a33 = 70074185.0f32 / 73733382.0;
    [
        a11 * c[0] + a12 * c[1] + a13 * c[2],
        a21 * c[0] + a22 * c[1] + a23 * c[2],
        a31 * c[0] + a32 * c[1] + a33 * c[2],
    ]
}

#[inline]
fn xyz_to_linear_rgb(c: [f32; 3]) -> [f32; 3] {
    [
        3.241_003_3 * c[0] - 1.537_398_9 * c[1] - 0.498_615_87 * c[2],
        -0.969_224_3 * c[0] + 1.875_930_1 * c[1] + 0.041_554_224 * c[2],
        0.055_639_423 * c[0] - 0.204_011_2 * c[1] + 1.057_148_9 * c[2],
    ]
}

#[inline]
fn xyz_to_ycxcz(c: [f32; 3]) -> [f32; 3] {
    let x = c[0] * INV_ILLUMINANT[0];
    let y = c[1] * INV_ILLUMINANT[1];
    let z = c[2] * INV_ILLUMINANT[2];
    [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
}

#[inline]
fn ycxcz_to_xyz(c: [f32; 3]) -> [f32; 3] {
    let y = (c[0] + 16.0) / 116.0;
    let cx = c[1] / 500.0;
    let cz = c[2] / 200.0;
    [(y + cx) * ILLUMINANT[0], y * ILLUMINANT[1], (y - cz) * ILLUMINANT[2]]
}

#[inline]
fn xyz_to_cielab(c: [f32; 3]) -> [f32; 3] {
    let delta = 6.0f32 / 29.0;
    let delta_square = delta * delta;
    let delta_cube = delta * delta_square;
    let factor = 1.0 / (3.0 * delta_square);
    let term = 4.0f32 / 29.0;
    let f = |t: f32| {
        if t > delta_cube {
            t.powf(1.0 / 3.0)
        } else {
            factor * t + term
        }
    };
    let x = f(c[0] * INV_ILLUMINANT[0]);
    let y = f(c[1] * INV_ILLUMINANT[1]);
    let z = f(c[2] * INV_ILLUMINANT[2]);
    [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
}

/// Hunt-adjusted CIELAB of a linear RGB colour (already clamped).
#[inline]
fn hunt_lab(rgb: [f32; 3]) -> [f32; 3] {
    let lab = xyz_to_cielab(linear_rgb_to_xyz(rgb));
    [lab[0], 0.01 * lab[0] * lab[1], 0.01 * lab[0] * lab[2]]
}

#[inline]
fn hyab(a: [f32; 3], b: [f32; 3]) -> f32 {
    let dl = (a[0] - b[0]).abs();
    let da = a[1] - b[1];
    let db = a[2] - b[2];
    dl + (da * da + db * db).sqrt()
}

/// `cmax`: the (`^0.7`) HyAB distance between Hunt-adjusted green and blue.
fn max_distance() -> f32 {
    hyab(hunt_lab([0.0, 1.0, 0.0]), hunt_lab([0.0, 0.0, 1.0])).powf(GQC)
}

#[inline]
fn gaussian_ab(x2: f32, a: f32, b: f32) -> f32 {
    let pi_sq = PI * PI;
    a * (PI / b).sqrt() * (-pi_sq * x2 / b).exp()
}

#[inline]
fn gaussian_sqrt(x2: f32, a: f32, b: f32) -> f32 {
    let pi_sq = PI * PI;
    (a * (PI / b).sqrt()).sqrt() * (-pi_sq * x2 / b).exp()
}

fn spatial_filter_radius(ppd: f32) -> usize {
    let pi_sq = PI * PI;
    let max_b = B1.iter().chain(B2.iter()).fold(0.0f32, |m, &b| m.max(b));
    (3.0 * (max_b / (2.0 * pi_sq)).sqrt() * ppd).ceil() as usize
}

/// 1D CSF filters: `[Y, Cx, Cz part 1, Cz part 2]` per tap.
fn spatial_filters(ppd: f32) -> Vec<[f32; 4]> {
    let radius = spatial_filter_radius(ppd) as i32;
    let dx = 1.0 / ppd;
    let mut taps: Vec<[f32; 4]> = (-radius..=radius)
        .map(|i| {
            let x = i as f32 * dx;
            let x2 = x * x;
            [
                gaussian_ab(x2, A1[0], B1[0]),
                gaussian_ab(x2, A1[1], B1[1]),
                gaussian_sqrt(x2, A1[2], B1[2]),
                gaussian_sqrt(x2, A2[2], B2[2]),
            ]
        })
        .collect();
    let mut sum = [0.0f32; 4];
    for t in &taps {
        for c in 0..4 {
            sum[c] += t[c];
        }
    }
    let norm_cz = 1.0 / (sum[2] * sum[2] + sum[3] * sum[3]).sqrt();
    for t in &mut taps {
        t[0] /= sum[0];
        t[1] /= sum[1];
        t[2] *= norm_cz;
        t[3] *= norm_cz;
    }
    taps
}

/// 1D feature filters: `[Gaussian, 1st derivative, 2nd derivative]` per tap.
fn feature_filter(ppd: f32) -> Vec<[f32; 3]> {
    let sd = 0.5 * GW * ppd;
    let radius = (3.0 * sd).ceil() as i32;
    let mut g_sum = 0.0f32;
    let (mut dg_neg, mut dg_pos, mut ddg_neg, mut ddg_pos) = (0.0f32, 0.0f32, 0.0f32, 0.0f32);
    let mut taps: Vec<[f32; 3]> = (-radius..=radius)
        .map(|i| {
            let x = i as f32;
            let g = (-(x * x) / (2.0 * sd * sd)).exp();
            g_sum += g;
            let dg = -x * g;
            if dg > 0.0 {
                dg_pos += dg;
            } else {
                dg_neg -= dg;
            }
            let ddg = (x * x / (sd * sd) - 1.0) * g;
            if ddg > 0.0 {
                ddg_pos += ddg;
            } else {
                ddg_neg -= ddg;
            }
            [g, dg, ddg]
        })
        .collect();
    for t in &mut taps {
        t[0] /= g_sum;
        t[1] /= if t[1] > 0.0 { dg_pos } else { dg_neg };
        t[2] /= if t[2] > 0.0 { ddg_pos } else { ddg_neg };
    }
    taps
}

/// Separable convolution with clamp-to-edge: `f` maps a source pixel to N channels and
/// the filter tap to per-channel weights. First pass along x.
fn convolve_x<const N: usize, T: Sync>(
    src: &[T],
    w: usize,
    h: usize,
    radius: usize,
    weight: impl Fn(usize, &T) -> [f32; N] + Sync,
) -> Vec<[f32; N]> {
    let mut out = vec![[0.0f32; N]; w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let src_row = &src[y * w..(y + 1) * w];
        for (x, o) in row.iter_mut().enumerate() {
            let mut acc = [0.0f32; N];
            for k in 0..=2 * radius {
                let xx = (x as isize + k as isize - radius as isize).clamp(0, w as isize - 1);
                let v = weight(k, &src_row[xx as usize]);
                for c in 0..N {
                    acc[c] += v[c];
                }
            }
            *o = acc;
        }
    });
    out
}

/// Second pass along y, returning the filtered value of each pixel to `finish`.
fn convolve_y<const N: usize, R: Send + Default + Clone>(
    src: &[[f32; N]],
    w: usize,
    h: usize,
    radius: usize,
    weight: impl Fn(usize, &[f32; N]) -> [f32; N] + Sync,
    finish: impl Fn(usize, [f32; N]) -> R + Sync,
) -> Vec<R> {
    let mut out = vec![R::default(); w * h];
    out.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, o) in row.iter_mut().enumerate() {
            let mut acc = [0.0f32; N];
            for k in 0..=2 * radius {
                let yy = (y as isize + k as isize - radius as isize).clamp(0, h as isize - 1);
                let v = weight(k, &src[yy as usize * w + x]);
                for c in 0..N {
                    acc[c] += v[c];
                }
            }
            *o = finish(y * w + x, acc);
        }
    });
    out
}

/// LDR-FLIP between two sRGB-encoded images with values in [0, 1] (values outside are clamped
/// after linearisation, as NVIDIA's tool does). `ppd`: pixels per degree of visual angle, use
/// [`DEFAULT_PPD`] to match `flip-evaluator`'s default.
///
/// Panics if the two images differ in size.
pub fn flip(reference: &RgbImage32, test: &RgbImage32, ppd: f32) -> FlipResult {
    assert_eq!(
        (reference.width, reference.height),
        (test.width, test.height),
        "FLIP needs images of the same size"
    );
    let (w, h) = (reference.width as usize, reference.height as usize);
    if w == 0 || h == 0 {
        return FlipResult {
            mean: 0.0,
            error_map: Vec::new(),
        };
    }
    let to_ycxcz = |img: &RgbImage32| -> Vec<[f32; 3]> {
        img.data
            .par_iter()
            .map(|p| {
                let lin = p.map(|v| srgb_to_linear(v).clamp(0.0, 1.0));
                xyz_to_ycxcz(linear_rgb_to_xyz(lin))
            })
            .collect()
    };
    // Reference and test interleaved, so that one pass filters both.
    let both: Vec<[[f32; 3]; 2]> = to_ycxcz(reference)
        .into_iter()
        .zip(to_ycxcz(test))
        .map(|(a, b)| [a, b])
        .collect();
    let color_diff = color_differences(&both, w, h, ppd);
    let error_map = feature_errors(&both, &color_diff, w, h, ppd);
    let mean = (error_map.iter().map(|&e| e as f64).sum::<f64>() / (w * h) as f64) as f32;
    FlipResult { mean, error_map }
}

/// FLIP's colour pipeline: both images filtered by the contrast sensitivity functions
/// (separably, x then y), then per pixel the HyAB difference in Hunt-adjusted L*a*b*,
/// compressed to [0, 1].
fn color_differences(both: &[[[f32; 3]; 2]], w: usize, h: usize, ppd: f32) -> Vec<f32> {
    let sf = spatial_filters(ppd);
    let sr = spatial_filter_radius(ppd);
    let cmax = max_distance();
    let pccmax = GPC * cmax;
    let pass_x = convolve_x::<8, _>(both, w, h, sr, |k, p| {
        let f = sf[k];
        let [a, b] = *p;
        [
            f[0] * a[0],
            f[1] * a[1],
            f[2] * a[2],
            f[3] * a[2],
            f[0] * b[0],
            f[1] * b[1],
            f[2] * b[2],
            f[3] * b[2],
        ]
    });
    convolve_y(
        &pass_x,
        w,
        h,
        sr,
        |k, v| {
            let f = sf[k];
            [
                f[0] * v[0],
                f[1] * v[1],
                f[2] * v[2],
                f[3] * v[3],
                f[0] * v[4],
                f[1] * v[5],
                f[2] * v[6],
                f[3] * v[7],
            ]
        },
        |_, v| {
            let lab = |y: f32, cx: f32, cz: f32| {
                let rgb = xyz_to_linear_rgb(ycxcz_to_xyz([y, cx, cz])).map(|c| c.clamp(0.0, 1.0));
                hunt_lab(rgb)
            };
            let a = lab(v[0], v[1], v[2] + v[3]);
            let b = lab(v[4], v[5], v[6] + v[7]);
            let d = hyab(a, b).powf(GQC);
            if d < pccmax {
                d * (GPT / pccmax)
            } else {
                GPT + ((d - pccmax) / (cmax - pccmax)) * (1.0 - GPT)
            }
        },
    )
}

/// FLIP's feature pipeline on the normalised achromatic channel: edges and points of both
/// images (first and second derivatives of a Gaussian), whose difference raises the colour
/// difference `color_diff` to the final error of each pixel.
fn feature_errors(both: &[[[f32; 3]; 2]], color_diff: &[f32], w: usize, h: usize, ppd: f32) -> Vec<f32> {
    let ff = feature_filter(ppd);
    let fr = ff.len() / 2;
    let pass_x = convolve_x::<6, _>(both, w, h, fr, |k, p| {
        let f = ff[k];
        let a = p[0][0] * (1.0 / 116.0) + 16.0 / 116.0;
        let b = p[1][0] * (1.0 / 116.0) + 16.0 / 116.0;
        [f[1] * a, f[2] * a, f[0] * a, f[1] * b, f[2] * b, f[0] * b]
    });
    let norm = 1.0 / 2.0f32.sqrt();
    // y pass: per image dx·g, ddx·g (from the x derivatives) and dy, ddy (from the x
    // Gaussian), then the feature difference and the final error.
    let mut error_map = vec![0.0f32; w * h];
    error_map.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, o) in row.iter_mut().enumerate() {
            let mut s = [0.0f32; 8];
            for (k, f) in ff.iter().enumerate() {
                let yy = (y as isize + k as isize - fr as isize).clamp(0, h as isize - 1);
                let v = pass_x[yy as usize * w + x];
                // reference: dx, ddx, dy, ddy; then the test's
                s[0] += f[0] * v[0];
                s[1] += f[0] * v[1];
                s[2] += f[1] * v[2];
                s[3] += f[2] * v[2];
                s[4] += f[0] * v[3];
                s[5] += f[0] * v[4];
                s[6] += f[1] * v[5];
                s[7] += f[2] * v[5];
            }
            let edge_r = (s[0] * s[0] + s[2] * s[2]).sqrt();
            let edge_t = (s[4] * s[4] + s[6] * s[6]).sqrt();
            let point_r = (s[1] * s[1] + s[3] * s[3]).sqrt();
            let point_t = (s[5] * s[5] + s[7] * s[7]).sqrt();
            let fd = (norm * (edge_r - edge_t).abs().max((point_r - point_t).abs())).powf(GQF);
            let cd = color_diff[y * w + x];
            *o = cd.powf(1.0 - fd);
        }
    });
    error_map
}

/// FLIP's magma colour map (matplotlib's "magma", CC0; the table NVIDIA's tool uses).
#[rustfmt::skip]
pub const MAGMA: [[f32; 3]; 256] = [
    [0.001462, 0.000466, 0.013866], [0.002258, 0.001295, 0.018331], [0.003279, 0.002305, 0.023708], [0.004512, 0.003490, 0.029965],
    [0.005950, 0.004843, 0.037130], [0.007588, 0.006356, 0.044973], [0.009426, 0.008022, 0.052844], [0.011465, 0.009828, 0.060750],
    [0.013708, 0.011771, 0.068667], [0.016156, 0.013840, 0.076603], [0.018815, 0.016026, 0.084584], [0.021692, 0.018320, 0.092610],
    [0.024792, 0.020715, 0.100676], [0.028123, 0.023201, 0.108787], [0.031696, 0.025765, 0.116965], [0.035520, 0.028397, 0.125209],
    [0.039608, 0.031090, 0.133515], [0.043830, 0.033830, 0.141886], [0.048062, 0.036607, 0.150327], [0.052320, 0.039407, 0.158841],
    [0.056615, 0.042160, 0.167446], [0.060949, 0.044794, 0.176129], [0.065330, 0.047318, 0.184892], [0.069764, 0.049726, 0.193735],
    [0.074257, 0.052017, 0.202660], [0.078815, 0.054184, 0.211667], [0.083446, 0.056225, 0.220755], [0.088155, 0.058133, 0.229922],
    [0.092949, 0.059904, 0.239164], [0.097833, 0.061531, 0.248477], [0.102815, 0.063010, 0.257854], [0.107899, 0.064335, 0.267289],
    [0.113094, 0.065492, 0.276784], [0.118405, 0.066479, 0.286321], [0.123833, 0.067295, 0.295879], [0.129380, 0.067935, 0.305443],
    [0.135053, 0.068391, 0.315000], [0.140858, 0.068654, 0.324538], [0.146785, 0.068738, 0.334011], [0.152839, 0.068637, 0.343404],
    [0.159018, 0.068354, 0.352688], [0.165308, 0.067911, 0.361816], [0.171713, 0.067305, 0.370771], [0.178212, 0.066576, 0.379497],
    [0.184801, 0.065732, 0.387973], [0.191460, 0.064818, 0.396152], [0.198177, 0.063862, 0.404009], [0.204935, 0.062907, 0.411514],
    [0.211718, 0.061992, 0.418647], [0.218512, 0.061158, 0.425392], [0.225302, 0.060445, 0.431742], [0.232077, 0.059889, 0.437695],
    [0.238826, 0.059517, 0.443256], [0.245543, 0.059352, 0.448436], [0.252220, 0.059415, 0.453248], [0.258857, 0.059706, 0.457710],
    [0.265447, 0.060237, 0.461840], [0.271994, 0.060994, 0.465660], [0.278493, 0.061978, 0.469190], [0.284951, 0.063168, 0.472451],
    [0.291366, 0.064553, 0.475462], [0.297740, 0.066117, 0.478243], [0.304081, 0.067835, 0.480812], [0.310382, 0.069702, 0.483186],
    [0.316654, 0.071690, 0.485380], [0.322899, 0.073782, 0.487408], [0.329114, 0.075972, 0.489287], [0.335308, 0.078236, 0.491024],
    [0.341482, 0.080564, 0.492631], [0.347636, 0.082946, 0.494121], [0.353773, 0.085373, 0.495501], [0.359898, 0.087831, 0.496778],
    [0.366012, 0.090314, 0.497960], [0.372116, 0.092816, 0.499053], [0.378211, 0.095332, 0.500067], [0.384299, 0.097855, 0.501002],
    [0.390384, 0.100379, 0.501864], [0.396467, 0.102902, 0.502658], [0.402548, 0.105420, 0.503386], [0.408629, 0.107930, 0.504052],
    [0.414709, 0.110431, 0.504662], [0.420791, 0.112920, 0.505215], [0.426877, 0.115395, 0.505714], [0.432967, 0.117855, 0.506160],
    [0.439062, 0.120298, 0.506555], [0.445163, 0.122724, 0.506901], [0.451271, 0.125132, 0.507198], [0.457386, 0.127522, 0.507448],
    [0.463508, 0.129893, 0.507652], [0.469640, 0.132245, 0.507809], [0.475780, 0.134577, 0.507921], [0.481929, 0.136891, 0.507989],
    [0.488088, 0.139186, 0.508011], [0.494258, 0.141462, 0.507988], [0.500438, 0.143719, 0.507920], [0.506629, 0.145958, 0.507806],
    [0.512831, 0.148179, 0.507648], [0.519045, 0.150383, 0.507443], [0.525270, 0.152569, 0.507192], [0.531507, 0.154739, 0.506895],
    [0.537755, 0.156894, 0.506551], [0.544015, 0.159033, 0.506159], [0.550287, 0.161158, 0.505719], [0.556571, 0.163269, 0.505230],
    [0.562866, 0.165368, 0.504692], [0.569172, 0.167454, 0.504105], [0.575490, 0.169530, 0.503466], [0.581819, 0.171596, 0.502777],
    [0.588158, 0.173652, 0.502035], [0.594508, 0.175701, 0.501241], [0.600868, 0.177743, 0.500394], [0.607238, 0.179779, 0.499492],
    [0.613617, 0.181811, 0.498536], [0.620005, 0.183840, 0.497524], [0.626401, 0.185867, 0.496456], [0.632805, 0.187893, 0.495332],
    [0.639216, 0.189921, 0.494150], [0.645633, 0.191952, 0.492910], [0.652056, 0.193986, 0.491611], [0.658483, 0.196027, 0.490253],
    [0.664915, 0.198075, 0.488836], [0.671349, 0.200133, 0.487358], [0.677786, 0.202203, 0.485819], [0.684224, 0.204286, 0.484219],
    [0.690661, 0.206384, 0.482558], [0.697098, 0.208501, 0.480835], [0.703532, 0.210638, 0.479049], [0.709962, 0.212797, 0.477201],
    [0.716387, 0.214982, 0.475290], [0.722805, 0.217194, 0.473316], [0.729216, 0.219437, 0.471279], [0.735616, 0.221713, 0.469180],
    [0.742004, 0.224025, 0.467018], [0.748378, 0.226377, 0.464794], [0.754737, 0.228772, 0.462509], [0.761077, 0.231214, 0.460162],
    [0.767398, 0.233705, 0.457755], [0.773695, 0.236249, 0.455289], [0.779968, 0.238851, 0.452765], [0.786212, 0.241514, 0.450184],
    [0.792427, 0.244242, 0.447543], [0.798608, 0.247040, 0.444848], [0.804752, 0.249911, 0.442102], [0.810855, 0.252861, 0.439305],
    [0.816914, 0.255895, 0.436461], [0.822926, 0.259016, 0.433573], [0.828886, 0.262229, 0.430644], [0.834791, 0.265540, 0.427671],
    [0.840636, 0.268953, 0.424666], [0.846416, 0.272473, 0.421631], [0.852126, 0.276106, 0.418573], [0.857763, 0.279857, 0.415496],
    [0.863320, 0.283729, 0.412403], [0.868793, 0.287728, 0.409303], [0.874176, 0.291859, 0.406205], [0.879464, 0.296125, 0.403118],
    [0.884651, 0.300530, 0.400047], [0.889731, 0.305079, 0.397002], [0.894700, 0.309773, 0.393995], [0.899552, 0.314616, 0.391037],
    [0.904281, 0.319610, 0.388137], [0.908884, 0.324755, 0.385308], [0.913354, 0.330052, 0.382563], [0.917689, 0.335500, 0.379915],
    [0.921884, 0.341098, 0.377376], [0.925937, 0.346844, 0.374959], [0.929845, 0.352734, 0.372677], [0.933606, 0.358764, 0.370541],
    [0.937221, 0.364929, 0.368567], [0.940687, 0.371224, 0.366762], [0.944006, 0.377643, 0.365136], [0.947180, 0.384178, 0.363701],
    [0.950210, 0.390820, 0.362468], [0.953099, 0.397563, 0.361438], [0.955849, 0.404400, 0.360619], [0.958464, 0.411324, 0.360014],
    [0.960949, 0.418323, 0.359630], [0.963310, 0.425390, 0.359469], [0.965549, 0.432519, 0.359529], [0.967671, 0.439703, 0.359810],
    [0.969680, 0.446936, 0.360311], [0.971582, 0.454210, 0.361030], [0.973381, 0.461520, 0.361965], [0.975082, 0.468861, 0.363111],
    [0.976690, 0.476226, 0.364466], [0.978210, 0.483612, 0.366025], [0.979645, 0.491014, 0.367783], [0.981000, 0.498428, 0.369734],
    [0.982279, 0.505851, 0.371874], [0.983485, 0.513280, 0.374198], [0.984622, 0.520713, 0.376698], [0.985693, 0.528148, 0.379371],
    [0.986700, 0.535582, 0.382210], [0.987646, 0.543015, 0.385210], [0.988533, 0.550446, 0.388365], [0.989363, 0.557873, 0.391671],
    [0.990138, 0.565296, 0.395122], [0.990871, 0.572706, 0.398714], [0.991558, 0.580107, 0.402441], [0.992196, 0.587502, 0.406299],
    [0.992785, 0.594891, 0.410283], [0.993326, 0.602275, 0.414390], [0.993834, 0.609644, 0.418613], [0.994309, 0.616999, 0.422950],
    [0.994738, 0.624350, 0.427397], [0.995122, 0.631696, 0.431951], [0.995480, 0.639027, 0.436607], [0.995810, 0.646344, 0.441361],
    [0.996096, 0.653659, 0.446213], [0.996341, 0.660969, 0.451160], [0.996580, 0.668256, 0.456192], [0.996775, 0.675541, 0.461314],
    [0.996925, 0.682828, 0.466526], [0.997077, 0.690088, 0.471811], [0.997186, 0.697349, 0.477182], [0.997254, 0.704611, 0.482635],
    [0.997325, 0.711848, 0.488154], [0.997351, 0.719089, 0.493755], [0.997351, 0.726324, 0.499428], [0.997341, 0.733545, 0.505167],
    [0.997285, 0.740772, 0.510983], [0.997228, 0.747981, 0.516859], [0.997138, 0.755190, 0.522806], [0.997019, 0.762398, 0.528821],
    [0.996898, 0.769591, 0.534892], [0.996727, 0.776795, 0.541039], [0.996571, 0.783977, 0.547233], [0.996369, 0.791167, 0.553499],
    [0.996162, 0.798348, 0.559820], [0.995932, 0.805527, 0.566202], [0.995680, 0.812706, 0.572645], [0.995424, 0.819875, 0.579140],
    [0.995131, 0.827052, 0.585701], [0.994851, 0.834213, 0.592307], [0.994524, 0.841387, 0.598983], [0.994222, 0.848540, 0.605696],
    [0.993866, 0.855711, 0.612482], [0.993545, 0.862859, 0.619299], [0.993170, 0.870024, 0.626189], [0.992831, 0.877168, 0.633109],
    [0.992440, 0.884330, 0.640099], [0.992089, 0.891470, 0.647116], [0.991688, 0.898627, 0.654202], [0.991332, 0.905763, 0.661309],
    [0.990930, 0.912915, 0.668481], [0.990570, 0.920049, 0.675675], [0.990175, 0.927196, 0.682926], [0.989815, 0.934329, 0.690198],
    [0.989434, 0.941470, 0.697519], [0.989077, 0.948604, 0.704863], [0.988717, 0.955742, 0.712242], [0.988367, 0.962878, 0.719649],
    [0.988033, 0.970012, 0.727077], [0.987691, 0.977154, 0.734536], [0.987387, 0.984288, 0.742002], [0.987053, 0.991438, 0.749504],
];

/// Heat map of a FLIP error map with the magma colour map, as NVIDIA's tool draws it
/// (entry `round(255·e)`).
///
/// Panics if `error_map.len() != width·height`.
pub fn flip_heatmap(error_map: &[f32], width: u32, height: u32) -> image::RgbImage {
    assert_eq!(error_map.len(), width as usize * height as usize);
    let mut img = image::RgbImage::new(width, height);
    for (px, &e) in img.pixels_mut().zip(error_map) {
        let i = (e.clamp(0.0, 1.0) * 255.0 + 0.5) as usize % 256;
        let c = MAGMA[i];
        *px = image::Rgb(c.map(crate::color::quantize_u8));
    }
    img
}
