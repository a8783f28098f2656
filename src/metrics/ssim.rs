//! SSIM (Wang, Bovik, Sheikh, Simoncelli 2004) on luma, the standard parameterisation:
//! 11×11 Gaussian window with σ = 1.5 (normalised), K1 = 0.01, K2 = 0.03, dynamic range
//! L = 1, mean of the SSIM map over the positions where the window fits inside the image
//! ("valid" region, as in the authors' `ssim_index.m`). Images smaller than the window are
//! filtered with clamp-to-edge instead.

use super::RgbImage32;

const RADIUS: usize = 5;
const SIGMA: f64 = 1.5;
const K1: f64 = 0.01;
const K2: f64 = 0.03;

fn window() -> [f64; 2 * RADIUS + 1] {
    let mut w = [0.0; 2 * RADIUS + 1];
    for (i, v) in w.iter_mut().enumerate() {
        let x = i as f64 - RADIUS as f64;
        *v = (-x * x / (2.0 * SIGMA * SIGMA)).exp();
    }
    let s: f64 = w.iter().sum();
    w.map(|v| v / s)
}

/// Mean SSIM of two single-channel images (values nominally in [0, 1]), row-major.
///
/// Panics if the slices do not hold `width·height` values.
pub fn ssim_gray(a: &[f32], b: &[f32], width: usize, height: usize) -> f32 {
    assert_eq!(a.len(), width * height);
    assert_eq!(b.len(), width * height);
    if width == 0 || height == 0 {
        return 1.0;
    }
    let win = window();
    let valid = width > 2 * RADIUS && height > 2 * RADIUS;
    let (ow, oh, off) = if valid {
        (width - 2 * RADIUS, height - 2 * RADIUS, RADIUS as isize)
    } else {
        (width, height, 0)
    };
    let at = |img: &[f32], x: isize, y: isize| -> f64 {
        let x = x.clamp(0, width as isize - 1) as usize;
        let y = y.clamp(0, height as isize - 1) as usize;
        img[y * width + x] as f64
    };
    // Horizontal pass over all rows: five moments per output column.
    let mut hpass = vec![[0.0f64; 5]; ow * height];
    for y in 0..height {
        for ox in 0..ow {
            let cx = ox as isize + off;
            let mut m = [0.0f64; 5];
            for (k, wk) in win.iter().enumerate() {
                let x = cx + k as isize - RADIUS as isize;
                let (p, q) = (at(a, x, y as isize), at(b, x, y as isize));
                m[0] += wk * p;
                m[1] += wk * q;
                m[2] += wk * p * p;
                m[3] += wk * q * q;
                m[4] += wk * p * q;
            }
            hpass[y * ow + ox] = m;
        }
    }
    let c1 = (K1 * 1.0).powi(2);
    let c2 = (K2 * 1.0).powi(2);
    let mut sum = 0.0f64;
    for oy in 0..oh {
        let cy = oy as isize + off;
        for ox in 0..ow {
            let mut m = [0.0f64; 5];
            for (k, wk) in win.iter().enumerate() {
                let y = (cy + k as isize - RADIUS as isize).clamp(0, height as isize - 1) as usize;
                let h = hpass[y * ow + ox];
                for c in 0..5 {
                    m[c] += wk * h[c];
                }
            }
            let (mx, my) = (m[0], m[1]);
            let vx = m[2] - mx * mx;
            let vy = m[3] - my * my;
            let cxy = m[4] - mx * my;
            sum += ((2.0 * mx * my + c1) * (2.0 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
        }
    }
    (sum / (ow * oh) as f64) as f32
}

/// Mean SSIM of the Rec.601 luma (`0.299 R + 0.587 G + 0.114 B`) of two images, computed on
/// their stored (sRGB-encoded) values in [0, 1].
///
/// Panics if the images differ in size.
pub fn ssim(a: &RgbImage32, b: &RgbImage32) -> f32 {
    assert_eq!(
        (a.width, a.height),
        (b.width, b.height),
        "SSIM needs images of the same size"
    );
    ssim_gray(&a.luma(), &b.luma(), a.width as usize, a.height as usize)
}
