//! Adaptive sampling as Cycles does it (Render > Sampling > Noise Threshold): after the
//! minimum samples and then every 16, each pixel's error is estimated by comparing its mean
//! with the mean of half of its samples (Cycles' "class A", a stratified half of the
//! sequence), and pixels whose error is below the threshold stop taking samples. Before that,
//! every pixel that has not converged wakes the 3×3 box around it (a box filter in x, then
//! in y), so that noise at the edge of a converged region still gets samples.

use crate::math::Vec3;

/// Cycles' adaptive sampling settings, as its integrator derives them from the scene's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveSampling {
    /// The error below which a pixel stops: the scene's Noise Threshold times 5 (Cycles'
    /// scaling), or `max(0.001, 1/samples)` times 5 when the scene's is 0.
    pub threshold: f32,
    /// Samples every pixel takes before the first check.
    pub min_samples: u32,
    /// The film exposure the error is measured at.
    pub exposure: f32,
}

/// Samples between two convergence checks (a power of two).
pub const STEP: u32 = 16;

impl AdaptiveSampling {
    /// Cycles' `Integrator::get_adaptive_sampling` for Noise Threshold `threshold` (0:
    /// automatic), Min Samples `min_samples` (0: automatic) and `samples` in all.
    pub fn new(threshold: f32, min_samples: u32, samples: u32, exposure: f32) -> Self {
        let threshold = if threshold > 0.0 {
            threshold
        } else {
            (1.0 / samples.max(1) as f32).max(0.001)
        };
        let min_samples = match min_samples {
            // "Threshold 0.1 -> 32, 0.01 -> 64, 0.001 -> 128."
            0 => ((16.0 / threshold.powf(0.3)).ceil() as u32).max(4),
            n => n.max(4),
        };
        AdaptiveSampling {
            threshold: threshold * 5.0,
            min_samples,
            exposure,
        }
    }

    /// The sample count at which the render next checks convergence, after `done` samples
    /// of `total`: Cycles filters after the 0-based sample `s` when `s > min_samples` and
    /// `s` is one less than a multiple of `STEP` (16).
    pub fn next_check(&self, done: u32, total: u32) -> u32 {
        let first = ((self.min_samples + 1) | (STEP - 1)) + 1;
        let next = if done < first { first } else { (done | (STEP - 1)) + 1 };
        next.min(total)
    }

    /// How many convergence checks a render of `total` samples makes. Each check lets a
    /// pixel's state reach its neighbours one pixel further (the 3×3 wake-up), so a pixel's
    /// final value depends on the pixels up to this many away.
    pub fn checks(&self, total: u32) -> u32 {
        let (mut done, mut checks) = (0, 0);
        while done < total {
            done = self.next_check(done, total);
            checks += u32::from(done < total);
        }
        checks
    }
}

/// Cycles' `sample_is_class_A`: the half of the samples whose error estimate is compared
/// with the whole (Christensen et al., "Progressive Multi-Jittered Sample Sequences", §10.2.1;
/// it splits Owen-scrambled Sobol samples as well).
#[inline]
pub fn class_a(sample: u32) -> bool {
    (sample & 0xaaaa_aaaa).count_ones() & 1 == 1
}

/// Cycles' `film_adaptive_sampling_convergence_check` over the film, then its filters: each
/// `active` pixel whose error is below the threshold stops, then every pixel still active
/// wakes its neighbours left and right, and then every pixel active after that wakes those
/// above and below it. `sums` are the pixels' sums of
/// samples, `class_a` twice the sums of their class-A samples, `counts` their sample counts;
/// rows of `width` pixels.
pub fn check(
    settings: &AdaptiveSampling,
    sums: &[Vec3],
    class_a: &[Vec3],
    counts: &[u32],
    active: &mut [bool],
    width: usize,
) {
    for (i, on) in active.iter_mut().enumerate() {
        if *on && counts[i] > 0 {
            *on = error(settings, sums[i], class_a[i], counts[i]) >= settings.threshold;
        }
    }
    for row in active.chunks_mut(width) {
        dilate(row);
    }
    let height = active.len() / width.max(1);
    let mut column = vec![false; height];
    for x in 0..width {
        for (y, c) in column.iter_mut().enumerate() {
            *c = active[y * width + x];
        }
        dilate(&mut column);
        for (y, &c) in column.iter().enumerate() {
            active[y * width + x] = c;
        }
    }
}

/// Cycles' `film_adaptive_sampling_filter_x` along a line of pixels: an active pixel wakes
/// the converged pixel before it and the one after it.
fn dilate(line: &mut [bool]) {
    let mut prev = false;
    for i in 0..line.len() {
        if line[i] {
            if i > 0 && !prev {
                line[i - 1] = true;
            }
            prev = true;
        } else {
            if prev {
                line[i] = true;
            }
            prev = false;
        }
    }
}

/// The error estimate of a pixel of `n` samples summing to `sum`, twice its class-A samples
/// summing to `a` ("A hierarchical automatic stopping condition for Monte Carlo global
/// illumination", §2.1, normalised as Cycles does: by the square root of the intensity
/// below 1, by the intensity above).
fn error(settings: &AdaptiveSampling, sum: Vec3, a: Vec3, n: u32) -> f32 {
    let scale = settings.exposure / n as f32;
    let difference = (sum - a).abs().element_sum() * scale;
    let intensity = sum.element_sum() * scale;
    let normalize = if intensity < 1.0 {
        intensity.max(0.0).sqrt()
    } else {
        intensity
    };
    difference / (1e-4 + normalize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_follow_cycles() {
        let a = AdaptiveSampling::new(0.01, 0, 4096, 1.0);
        assert_eq!(a.min_samples, 64);
        assert!((a.threshold - 0.05).abs() < 1e-7);
        assert_eq!(AdaptiveSampling::new(0.1, 0, 100, 1.0).min_samples, 32);
        assert_eq!(AdaptiveSampling::new(0.001, 0, 100, 1.0).min_samples, 128);
        assert_eq!(AdaptiveSampling::new(0.01, 2, 100, 1.0).min_samples, 4);
        // automatic threshold: 1/samples, at least 0.001
        assert!((AdaptiveSampling::new(0.0, 0, 200, 1.0).threshold - 0.025).abs() < 1e-6);
    }

    #[test]
    fn checks_come_after_the_minimum_then_every_step() {
        let a = AdaptiveSampling::new(0.01, 0, 4096, 1.0);
        // min 64: the first check after sample index 79, i.e. 80 samples.
        assert_eq!(a.next_check(0, 4096), 80);
        assert_eq!(a.next_check(80, 4096), 96);
        assert_eq!(a.next_check(96, 100), 100);
        let b = AdaptiveSampling::new(0.01, 4, 64, 1.0);
        assert_eq!(b.next_check(0, 64), 16);
    }

    #[test]
    fn checks_are_counted() {
        let a = AdaptiveSampling::new(0.01, 4, 64, 1.0);
        // After 16, 32 and 48 samples; not after the last.
        assert_eq!(a.checks(64), 3);
        assert_eq!(a.checks(16), 0);
        assert_eq!(a.checks(17), 1);
    }

    #[test]
    fn class_a_is_half_of_every_aligned_run() {
        for start in (0..256).step_by(4) {
            let n = (start..start + 4).filter(|&s| class_a(s)).count();
            assert_eq!(n, 2, "samples {start}..{}", start + 4);
        }
    }

    #[test]
    fn converged_pixels_stop_and_active_ones_wake_their_neighbours() {
        let settings = AdaptiveSampling::new(0.01, 0, 1024, 1.0);
        let (w, h) = (5, 5);
        // Every pixel's half agrees with its whole but the centre's.
        let sums = vec![Vec3::splat(50.0); w * h];
        let mut a = sums.clone();
        a[12] = Vec3::splat(80.0);
        let counts = vec![100; w * h];
        let mut active = vec![true; w * h];
        check(&settings, &sums, &a, &counts, &mut active, w);
        let on: Vec<usize> = (0..w * h).filter(|&i| active[i]).collect();
        assert_eq!(
            on,
            vec![6, 7, 8, 11, 12, 13, 16, 17, 18],
            "the centre and the 3x3 box around it"
        );
    }
}
