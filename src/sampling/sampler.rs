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
        Self::from_keys(Self::pixel_key(x, y, seed), Self::sample_key(sample, seed))
    }

    /// The part of [`Rng::for_sample`] that depends on the pixel, and the part that
    /// depends on the sample index, so a loop over many pixels of one sample index (or the
    /// other way round) computes each once.
    #[inline]
    pub fn pixel_key(x: u32, y: u32, seed: u64) -> u64 {
        let pixel = ((y as u64) << 32) | x as u64;
        mix64(pixel ^ mix64(seed))
    }

    #[inline]
    pub fn sample_key(sample: u32, seed: u64) -> u64 {
        (mix64(sample as u64 ^ seed.rotate_left(17)) << 1) | 1
    }

    /// The stream of [`Rng::pixel_key`] and [`Rng::sample_key`].
    #[inline]
    pub fn from_keys(pixel: u64, sample: u64) -> Self {
        let mut r = Rng { state: 0, inc: sample };
        r.next_u32();
        r.state = r.state.wrapping_add(pixel);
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
    PixelStratum::new(index, count).sample(rng)
}

/// The stratum of [`pixel_offset`] for sample `index` out of `count`, which is the same in
/// every pixel: found once per sample index, then jittered per pixel. A point `u` of the
/// unit square goes to `origin + u·size`, so the centre, a cell of the grid and the whole
/// pixel are one formula without a branch (loops over pixels vectorise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelStratum {
    origin: Vec2,
    size: f32,
}

impl PixelStratum {
    /// The whole pixel.
    pub const UNIFORM: PixelStratum = PixelStratum {
        origin: Vec2::ZERO,
        size: 1.0,
    };

    pub fn new(index: u32, count: u32) -> Self {
        if count <= 1 {
            return PixelStratum {
                origin: Vec2::splat(0.5),
                size: 0.0,
            };
        }
        let k = (count as f32).sqrt() as u32;
        if index < k * k {
            // Exact for the powers of two `k` of 4, 16, 64... samples.
            let size = 1.0 / k as f32;
            let (sx, sy) = (index % k, index / k);
            PixelStratum {
                origin: Vec2::new(sx as f32, sy as f32) * size,
                size,
            }
        } else {
            PixelStratum::UNIFORM
        }
    }

    /// The point of the stratum at `u` in the unit square.
    #[inline(always)]
    pub fn place(self, u: Vec2) -> Vec2 {
        self.origin + u * self.size
    }

    #[inline]
    pub fn sample(self, rng: &mut Rng) -> Vec2 {
        self.place(rng.next_2d())
    }
}

/// Keys of sample `s` for [`jitter`]: found once per sample index and seed.
#[derive(Clone, Copy, Debug)]
pub struct JitterKeys([u32; 2]);

impl JitterKeys {
    pub fn new(sample: u32, seed: u64) -> Self {
        let k = mix64(sample as u64 ^ seed.rotate_left(29) ^ 0x6a09_e667_f3bc_c908);
        JitterKeys([k as u32, (k >> 32) as u32])
    }
}

/// A uniform point of the unit square for the pixel with key `pixel` ([`Rng::pixel_key`],
/// truncated) and the sample of `keys`. Stateless: each coordinate is one 32-bit hash, so
/// a loop over a row of pixels runs in vector lanes. A PCG stream per sample is a chain of
/// 64-bit multiplies that no vector unit here has, and took a tenth of a Whitted render.
#[inline(always)]
pub fn jitter(pixel: u32, keys: JitterKeys) -> Vec2 {
    Vec2::new(to_unit(hash32(pixel ^ keys.0[0])), to_unit(hash32(pixel ^ keys.0[1])))
}

/// Shutter time of sample `index` out of `count` of pixel `(x, y)` (Whitted and normals;
/// the path tracer takes a Sobol dimension): jittered in `count` strata of [0, 1), each
/// sample of the pixel in its own, which stratum by a permutation of the pixel's own so that
/// the time does not follow the order of the position strata ([`pixel_offset`]). Without a
/// final count (`count ≤ 1`: one sample, or a time-limited render) it is uniform.
pub fn shutter_time(x: u32, y: u32, seed: u64, index: u32, count: u32, rng: &mut Rng) -> f32 {
    let j = rng.next_f32();
    if count <= 1 || index >= count {
        return j;
    }
    let key = mix64((((y as u64) << 32) | x as u64) ^ mix64(seed ^ 0x7133_5eed)) as u32;
    let stratum = permute(index, count, key);
    // the largest float below 1 bounds the rounding of the last stratum
    ((stratum as f32 + j) / count as f32).min(1.0 - f32::EPSILON / 2.0)
}

/// A pseudo-random permutation of `[0, n)` chosen by `key` (Kensler 2013, "Correlated
/// Multi-Jittered Sampling": a hash that is a bijection on the next power of two, walked
/// until it lands below `n`).
fn permute(mut i: u32, n: u32, key: u32) -> u32 {
    let mut w = n - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    let p = key;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            return (i.wrapping_add(p)) % n;
        }
    }
}

/// What the path tracer draws its random numbers from: a plain stream or a low-discrepancy
/// sequence (static dispatch; the integrator is generic over it).
pub trait PathRandom {
    fn next_f32(&mut self) -> f32;
    fn next_2d(&mut self) -> Vec2;

    /// The numbers of one scattering vertex, drawn together.
    #[inline]
    fn vertex(&mut self) -> VertexRandom {
        VertexRandom {
            pick_lobe: self.next_2d(),
            light: self.next_2d(),
            bsdf: self.next_2d(),
        }
    }

    /// `out[k]` = `streams[pixels[k]].vertex()` for every `k` (no pixel twice): a round of
    /// paths draws its vertices' numbers in one pass, which a sequence can run in lanes.
    fn vertices(streams: &mut [Self], pixels: &[u32], out: &mut Vec<VertexRandom>)
    where
        Self: Sized,
    {
        out.clear();
        out.extend(pixels.iter().map(|&p| streams[p as usize].vertex()));
    }
}

/// What a path vertex draws: the light to sample and the BSDF lobe (two numbers of one
/// pair, each stratified on its own), a point on that light, and a direction of that lobe.
#[derive(Clone, Copy, Debug, Default)]
pub struct VertexRandom {
    pub pick_lobe: Vec2,
    pub light: Vec2,
    pub bsdf: Vec2,
}

impl PathRandom for Rng {
    #[inline]
    fn next_f32(&mut self) -> f32 {
        Rng::next_f32(self)
    }
    #[inline]
    fn next_2d(&mut self) -> Vec2 {
        Rng::next_2d(self)
    }
}

/// Owen-scrambled Sobol points (Burley 2020, "Practical Hash-based Owen Scrambling"): every
/// call takes the next dimension pair of the (0,2)-sequence, with the sample index shuffled
/// and the digits scrambled by hashes of the pixel and the dimension, so the first 2^m
/// samples of each pair form a stratified (0,m,2)-net and dimensions are decorrelated.
#[derive(Clone, Debug)]
pub struct Sobol {
    seed: u32,
    /// The sample index, bit-reversed (the form the scrambling starts from).
    index_reversed: u32,
    dim: u32,
}

impl Sobol {
    pub fn new(x: u32, y: u32, sample: u32, seed: u64) -> Self {
        Self::from_key(Self::pixel_key(x, y, seed), sample)
    }

    /// What [`Sobol::new`] takes from the pixel and the seed, for loops that reuse it over
    /// many samples.
    #[inline]
    pub fn pixel_key(x: u32, y: u32, seed: u64) -> u32 {
        mix64((((y as u64) << 32) | x as u64) ^ mix64(seed.wrapping_add(0x5eed))) as u32
    }

    #[inline]
    pub fn from_key(pixel: u32, sample: u32) -> Self {
        Sobol {
            seed: pixel,
            index_reversed: sample.reverse_bits(),
            dim: 0,
        }
    }

    /// The next dimension pair:
    /// `i = owen(index)`, `x = owen(reverse(i))`, `y = owen(sobol_second(i))`, with
    /// [`owen_scramble`] written out as `reverse ∘ laine_karras ∘ reverse` so that
    /// back-to-back reversals cancel: `x = reverse(laine_karras(i))`, the index is kept
    /// reversed, and `sobol_second` comes out of its tables reversed.
    /// Three bit reversals instead of seven, same values.
    #[inline]
    fn pair(&mut self) -> (u32, u32) {
        let p = pair_at(self.seed, self.index_reversed, self.dim);
        self.dim += 1;
        p
    }

    /// Moves past the next pair without computing it (a thin lens's pair when there is
    /// none, so that the later pairs keep their dimensions).
    #[inline]
    pub fn skip_2d(&mut self) {
        self.dim += 1;
    }
}

/// [`Sobol::pair`] of dimension pair `dim` for pixel seed `seed` and reversed index.
#[inline(always)]
fn pair_at(seed: u32, index_reversed: u32, dim: u32) -> (u32, u32) {
    scrambled_pair(seed, index_reversed, dimension_hash(dim))
}

/// [`pair_at`] given `hash32(dim)`.
#[inline(always)]
fn scrambled_pair(seed: u32, index_reversed: u32, dim_hash: u32) -> (u32, u32) {
    let s = hash32(seed ^ dim_hash);
    let i_reversed = laine_karras(index_reversed, s);
    let i = i_reversed.reverse_bits();
    let x = laine_karras(i, hash32(s ^ 0x68bc_21eb)).reverse_bits();
    let y = laine_karras(sobol_second_reversed(i), hash32(s ^ 0x02e5_be93)).reverse_bits();
    (x, y)
}

impl PathRandom for Sobol {
    #[inline]
    fn next_f32(&mut self) -> f32 {
        to_unit(self.pair().0)
    }
    #[inline]
    fn next_2d(&mut self) -> Vec2 {
        let (x, y) = self.pair();
        Vec2::new(to_unit(x), to_unit(y))
    }

    /// Sixteen streams at a time, one lane each: the scrambling is integer multiplies,
    /// shifts and bit reversals, which run in vector registers once the streams' state is
    /// gathered into arrays (a vertex's three pairs, drawn one path at a time, were a
    /// tenth of a path-traced render).
    fn vertices(streams: &mut [Self], pixels: &[u32], out: &mut Vec<VertexRandom>) {
        use crate::math::lanes::LANES;
        out.clear();
        for chunk in pixels.chunks(LANES) {
            let (mut seed, mut index, mut dim) = ([0u32; LANES], [0u32; LANES], [0u32; LANES]);
            for (k, &p) in chunk.iter().enumerate() {
                let s = &mut streams[p as usize];
                (seed[k], index[k], dim[k]) = (s.seed, s.index_reversed, s.dim);
                s.dim += 3;
            }
            let mut u = [[0.0f32; LANES]; 6];
            for pair in 0..3 {
                for k in 0..LANES {
                    let d = dim[k] + pair as u32;
                    let (x, y) = scrambled_pair(seed[k], index[k], hash32(d));
                    u[2 * pair][k] = to_unit(x);
                    u[2 * pair + 1][k] = to_unit(y);
                }
            }
            out.extend((0..chunk.len()).map(|k| VertexRandom {
                pick_lobe: Vec2::new(u[0][k], u[1][k]),
                light: Vec2::new(u[2][k], u[3][k]),
                bsdf: Vec2::new(u[4][k], u[5][k]),
            }));
        }
    }
}

/// A uniform number in [0, 1) that depends only on `words` (the bits of a ray, say): for
/// random choices that must come out the same on any thread where no stream is at hand.
#[inline]
pub fn hash_to_unit(words: &[u32]) -> f32 {
    to_unit(words.iter().fold(0x9e37_79b9, |h, &w| hash32(h ^ w)))
}

#[inline]
fn to_unit(v: u32) -> f32 {
    (v >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// `hash32(dim)`, from a table for the dimensions paths use.
#[inline]
fn dimension_hash(dim: u32) -> u32 {
    match DIMENSION_HASHES.get(dim as usize) {
        Some(&h) => h,
        None => hash32(dim),
    }
}

static DIMENSION_HASHES: [u32; 256] = {
    let mut t = [0u32; 256];
    let mut d = 0;
    while d < 256 {
        t[d] = hash32(d as u32);
        d += 1;
    }
    t
};

#[inline]
const fn hash32(mut x: u32) -> u32 {
    // lowbias32 (Wellons)
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}

/// Second Sobol dimension (primitive polynomial x + 1) as a 32-bit radical-inverse value.
#[cfg(test)]
fn sobol_second(i: u32) -> u32 {
    sobol_second_reversed(i).reverse_bits()
}

/// `sobol_second(i).reverse_bits()` in five shift-and-xor steps. The direction numbers are
/// the rows of Pascal's triangle mod 2, so by Lucas' theorem bit `k` of the reversed value
/// is the XOR of the index bits `j` whose positions are supersets of `k`'s (`j & k == k`):
/// a superset-XOR transform over the five bits of the position. No table lookups, so it runs
/// in vector lanes ([`PathRandom::vertices`]).
#[inline(always)]
fn sobol_second_reversed(i: u32) -> u32 {
    let mut a = i;
    a ^= (a >> 1) & 0x5555_5555;
    a ^= (a >> 2) & 0x3333_3333;
    a ^= (a >> 4) & 0x0f0f_0f0f;
    a ^= (a >> 8) & 0x00ff_00ff;
    a ^ (a >> 16)
}

/// Nested uniform (Owen) scrambling of a radical-inverse value: each digit is flipped by a
/// hash of the more significant ones (Laine–Karras permutation on the reversed bits).
#[cfg(test)]
fn owen_scramble(x: u32, seed: u32) -> u32 {
    laine_karras(x.reverse_bits(), seed).reverse_bits()
}

/// The Laine–Karras permutation: on bit-reversed values it flips each digit by a hash of
/// the digits above it.
#[inline]
fn laine_karras(mut v: u32, seed: u32) -> u32 {
    v = v.wrapping_add(seed);
    v ^= v.wrapping_mul(0x6c50_b47c);
    v ^= v.wrapping_mul(0xb82f_1e52);
    v ^= v.wrapping_mul(0xc7af_e638);
    v ^= v.wrapping_mul(0x8d22_f6e6);
    v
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
    fn sobol_second_matches_the_bit_loop() {
        let slow = |mut i: u32| {
            let (mut v, mut r) = (1u32 << 31, 0u32);
            while i != 0 {
                if i & 1 != 0 {
                    r ^= v;
                }
                i >>= 1;
                v ^= v >> 1;
            }
            r
        };
        for i in [0u32, 1, 2, 3, 255, 256, 0xdead_beef, u32::MAX, 12345678] {
            assert_eq!(sobol_second(i), slow(i), "{i}");
        }
        let mut rng = Rng::for_sample(1, 2, 3, 4);
        for _ in 0..10_000 {
            let i = rng.next_u32();
            assert_eq!(sobol_second(i), slow(i), "{i}");
        }
    }

    /// `pair` is the textbook composition of Owen scramblings, with the reversals merged.
    #[test]
    fn sobol_pairs_equal_the_unmerged_scrambling() {
        let mut rng = Rng::for_sample(5, 6, 7, 8);
        for _ in 0..2000 {
            let (index, seed, dim) = (rng.next_u32(), rng.next_u32(), rng.next_u32() % 64);
            let mut sobol = Sobol {
                seed,
                index_reversed: index.reverse_bits(),
                dim,
            };
            let s = hash32(seed ^ hash32(dim));
            let i = owen_scramble(index, s);
            let x = owen_scramble(i.reverse_bits(), hash32(s ^ 0x68bc_21eb));
            let y = owen_scramble(sobol_second(i), hash32(s ^ 0x02e5_be93));
            assert_eq!(sobol.pair(), (x, y));
        }
    }

    /// The batched draw gives each stream what its own `vertex` (three `next_2d`) gives,
    /// and moves it on alike.
    #[test]
    fn batched_vertices_equal_one_at_a_time() {
        let make = || -> Vec<Sobol> { (0..37).map(|i| Sobol::new(i % 7, i / 7, i * 3, 9)).collect() };
        let (mut batched, mut single) = (make(), make());
        for k in (0..37).step_by(3) {
            batched[k].skip_2d();
            single[k].skip_2d();
        }
        let pixels: Vec<u32> = (0..37).rev().filter(|i| i % 5 != 2).collect();
        let mut out = Vec::new();
        for _ in 0..3 {
            Sobol::vertices(&mut batched, &pixels, &mut out);
            for (&p, got) in pixels.iter().zip(&out) {
                let want = single[p as usize].vertex();
                assert_eq!(
                    (got.pick_lobe, got.light, got.bsdf),
                    (want.pick_lobe, want.light, want.bsdf)
                );
            }
        }
        for (a, b) in batched.iter_mut().zip(&mut single) {
            assert_eq!(PathRandom::next_2d(a), PathRandom::next_2d(b));
        }
    }

    #[test]
    fn sobol_pairs_are_stratified_nets() {
        // The first 16 points of any dimension pair fill each of the 4×4 strata once, and
        // 1D projections fill each of 16 intervals once ((0,4,2)-net).
        for dim in 0..6 {
            let mut cells = [0; 16];
            let (mut xs, mut ys) = ([0; 16], [0; 16]);
            for i in 0..16 {
                let mut s = Sobol::new(3, 7, i, 1);
                for _ in 0..dim {
                    s.next_2d();
                }
                let p = PathRandom::next_2d(&mut s);
                cells[(p.y * 4.0) as usize * 4 + (p.x * 4.0) as usize] += 1;
                xs[(p.x * 16.0) as usize] += 1;
                ys[(p.y * 16.0) as usize] += 1;
            }
            assert!(cells.iter().all(|&c| c == 1), "dim {dim}: {cells:?}");
            assert!(xs.iter().all(|&c| c == 1) && ys.iter().all(|&c| c == 1), "dim {dim}");
        }
        // Different pixels get different points.
        let a = PathRandom::next_2d(&mut Sobol::new(0, 0, 0, 0));
        let b = PathRandom::next_2d(&mut Sobol::new(1, 0, 0, 0));
        assert_ne!(a, b);
    }

    #[test]
    fn shutter_times_fill_their_strata() {
        for count in [1u32, 5, 16, 64] {
            let mut seen = vec![0; count as usize];
            for i in 0..count {
                let mut rng = Rng::for_sample(2, 9, i, 3);
                let t = shutter_time(2, 9, 3, i, count, &mut rng);
                assert!((0.0..1.0).contains(&t));
                seen[(t * count as f32) as usize] += 1;
            }
            assert!(seen.iter().all(|&c| c == 1), "{count}: {seen:?}");
        }
        // the permutation differs between pixels
        let order = |x| (0..16).map(|i| permute(i, 16, x)).collect::<Vec<_>>();
        assert_ne!(order(1), order(2));
        let mut sorted = order(7);
        sorted.sort_unstable();
        assert_eq!(sorted, (0..16).collect::<Vec<_>>());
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

    /// The stateless jitter is uniform over the square, its coordinates are uncorrelated,
    /// and it differs between pixels and between samples.
    #[test]
    fn jitter_is_uniform_and_independent() {
        let n = 200_000u32;
        let keys = JitterKeys::new(3, 11);
        let pts: Vec<Vec2> = (0..n)
            .map(|i| jitter(Rng::pixel_key(i % 640, i / 640, 11) as u32, keys))
            .collect();
        let mean = pts.iter().fold(Vec2::ZERO, |a, &p| a + p) / n as f32;
        assert!((mean - Vec2::splat(0.5)).abs().max_element() < 0.005, "{mean}");
        let cov = pts.iter().map(|p| (p.x - 0.5) * (p.y - 0.5)).sum::<f32>() / n as f32;
        assert!(cov.abs() < 0.002, "covariance {cov}");
        // a 16x16 histogram of the points is flat within a few standard deviations
        let mut bins = [0u32; 256];
        for p in &pts {
            bins[(p.y * 16.0) as usize * 16 + (p.x * 16.0) as usize] += 1;
        }
        let expect = n as f32 / 256.0;
        let worst = bins.iter().map(|&b| (b as f32 - expect).abs()).fold(0.0, f32::max);
        assert!(worst < 5.0 * expect.sqrt(), "worst bin off by {worst}");
        let other = JitterKeys::new(4, 11);
        let same = (0..1000).filter(|&i| jitter(i, keys) == jitter(i, other)).count();
        assert_eq!(same, 0);
        assert_ne!(jitter(1, keys), jitter(2, keys));
    }
}
