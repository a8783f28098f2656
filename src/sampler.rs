//! Deterministic random numbers: every pixel sample has its own stream, seeded from the
//! pixel, the sample index and the user's seed, so an image does not depend on how pixels
//! are scheduled over threads.

use crate::math::Vec2;

/// A small PCG32 generator (O'Neill 2014).
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
    inc: u64,
}

/// SplitMix64 finaliser: turns structured integers into well-mixed seeds.
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Rng {
    /// The stream of sample `sample` of pixel `(x, y)` for `seed`.
    pub fn for_sample(x: u32, y: u32, sample: u32, seed: u64) -> Self {
        let pixel = ((y as u64) << 32) | x as u64;
        let state = mix64(pixel ^ mix64(seed));
        let inc = (mix64(sample as u64 ^ seed.rotate_left(17)) << 1) | 1;
        let mut r = Rng { state: 0, inc };
        r.next_u32();
        r.state = r.state.wrapping_add(state);
        r.next_u32();
        r
    }

    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }

    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        Vec2::new(self.next_f32(), self.next_f32())
    }
}

/// Position inside the pixel of sample `index` out of `count`: the centre for a single
/// sample, otherwise jittered in a `k×k` grid of strata (`k = ⌊√count⌋`), and uniformly
/// jittered for the samples beyond `k²`.
pub fn pixel_offset(index: u32, count: u32, rng: &mut Rng) -> Vec2 {
    if count <= 1 {
        return Vec2::splat(0.5);
    }
    let k = (count as f32).sqrt() as u32;
    let j = rng.next_2d();
    if index < k * k {
        let (sx, sy) = (index % k, index / k);
        (Vec2::new(sx as f32, sy as f32) + j) / k as f32
    } else {
        j
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_deterministic_and_distinct() {
        let a: Vec<u32> = (0..4).map(|_| Rng::for_sample(3, 4, 0, 7).next_u32()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let b = Rng::for_sample(3, 4, 1, 7).next_u32();
        let c = Rng::for_sample(4, 3, 0, 7).next_u32();
        let d = Rng::for_sample(3, 4, 0, 8).next_u32();
        assert!(a[0] != b && a[0] != c && a[0] != d);
    }

    #[test]
    fn uniform_mean_and_strata() {
        let mut r = Rng::for_sample(0, 0, 0, 0);
        let mean: f32 = (0..100_000).map(|_| r.next_f32()).sum::<f32>() / 100_000.0;
        assert!((mean - 0.5).abs() < 0.01);
        // each of 16 samples falls in its own stratum
        let mut seen = [false; 16];
        for i in 0..16 {
            let o = pixel_offset(i, 16, &mut r);
            let cell = (o.y * 4.0) as usize * 4 + (o.x * 4.0) as usize;
            seen[cell] = true;
        }
        assert!(seen.iter().all(|&s| s));
    }
}
