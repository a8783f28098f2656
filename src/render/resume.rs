//! Going on with an interrupted render: what it had (the mean of each pixel's samples and
//! their count, and under adaptive sampling which pixels were still sampling), turned back
//! into the sums a render accumulates.

use crate::film::Film;
use crate::math::Vec3;

/// Adaptive sampling's state between passes: which pixels still take samples, and twice the
/// sums of their class-A samples (the half of the samples Cycles sets apart), from which
/// their error is estimated at the next check.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveState {
    pub active: Vec<bool>,
    pub class_a: Vec<Vec3>,
}

/// Where a render was stopped: the samples of the pass it was in, the pixels whose tiles
/// had not taken them yet (tiles take a pass whole or not at all), and under adaptive
/// sampling its state then.
#[derive(Clone, Debug, PartialEq)]
pub struct Stopped {
    pub pass: [u32; 2],
    pub pending: Vec<bool>,
    pub adaptive: Option<AdaptiveState>,
}

/// An interrupted render to go on from: its film of the whole frame (means, with each
/// pixel's samples taken in `samples`) and where it was stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct Resume {
    pub film: Film,
    pub stopped: Stopped,
}

impl Resume {
    /// The film's sums (mean × count, as the render held them) and where it was stopped.
    pub(super) fn into_sums(self) -> (Film, Stopped) {
        let Resume { mut film, stopped } = self;
        let counts = film.samples.clone().unwrap_or_else(|| vec![0; film.pixels.len()]);
        for (i, &n) in counts.iter().enumerate() {
            let n = n as f32;
            film.pixels[i] *= n;
            if let Some(a) = &mut film.alpha {
                a[i] *= n;
            }
            if let Some(p) = &mut film.passes {
                p[i] = p[i].sum_of(n);
            }
        }
        film.samples = Some(counts);
        film.noisy = None;
        (film, stopped)
    }
}
