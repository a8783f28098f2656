//! Light selection for next-event estimation: which one light a vertex samples. With few
//! lights (lamps and emissive surfaces together, up to [`LOCAL_SELECTION_MAX`]) each vertex
//! weighs every light by its importance there, like the leaves of Cycles' light tree, so a
//! light behind the surface is never picked; beyond, one is picked by power alone, which
//! costs nothing per vertex. The weighted pick is written once, for `N` vertices at a
//! time: the path tracer's scalar route calls it with one, its lanes with
//! [`crate::math::lanes::LANES`].

/// Up to this many emitters a vertex picks by importance.
pub const LOCAL_SELECTION_MAX: usize = 64;

/// How a scene's emitters are picked.
#[derive(Clone, Debug)]
pub struct LightSelection {
    /// Probability of picking each emitter by power.
    by_power: Vec<f32>,
    /// Whether vertices pick by importance instead.
    local: bool,
}

impl LightSelection {
    /// The selection among emitters of these powers (each at least 1e-6, so every emitter
    /// can be picked).
    pub fn new(powers: impl IntoIterator<Item = f32>) -> Self {
        let powers: Vec<f32> = powers.into_iter().map(|p| p.max(1e-6)).collect();
        let total: f32 = powers.iter().sum();
        LightSelection {
            local: powers.len() <= LOCAL_SELECTION_MAX,
            by_power: powers.iter().map(|p| p / total).collect(),
        }
    }

    /// The number of emitters.
    pub fn len(&self) -> usize {
        self.by_power.len()
    }

    pub fn is_empty(&self) -> bool {
        self.by_power.is_empty()
    }

    /// Whether vertices weigh the emitters by their importance ([`pick_weighted`]).
    pub fn local(&self) -> bool {
        self.local
    }

    /// The probability of picking emitter `i` by power.
    pub fn power_pdf(&self, i: usize) -> f32 {
        self.by_power[i]
    }

    /// An emitter picked by `u` in proportion to power, and its probability; `None`
    /// without emitters.
    pub fn by_power(&self, u: f32) -> Option<(usize, f32)> {
        let last = self.by_power.len().checked_sub(1)?;
        let mut acc = 0.0;
        for (i, &p) in self.by_power.iter().enumerate() {
            acc += p;
            if u < acc {
                return Some((i, p));
            }
        }
        Some((last, self.by_power[last]))
    }
}

/// What [`pick_weighted`] picked in each of `N` lanes: the emitter, the probability of
/// having picked it, and whether there was anything to pick.
#[derive(Clone, Copy, Debug)]
pub struct Picked<const N: usize> {
    pub index: [u32; N],
    pub select: [f32; N],
    pub some: [bool; N],
}

/// Picks an emitter in each lane `i` in proportion to the weights `weights[k][i]` of the
/// emitters `k`, by `u[i]`: the last positive weight up to the one whose running sum
/// passes `u × total`. Nothing is picked in a lane whose weights are all 0. Selects, not
/// branches, so that lanes run together; the terms are summed in emitter order either way,
/// so one vertex gets the same bits alone as in a group.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // lane `i` of several arrays at once
pub fn pick_weighted<const N: usize>(weights: &[[f32; N]], u: &[f32; N]) -> Picked<N> {
    let mut total = [0.0f32; N];
    for w in weights {
        for i in 0..N {
            total[i] += w[i];
        }
    }
    let mut picked = Picked {
        index: [0; N],
        select: [0.0; N],
        some: [false; N],
    };
    let (mut acc, mut done) = ([0.0f32; N], [false; N]);
    for (k, w) in weights.iter().enumerate() {
        for i in 0..N {
            let take = !done[i] && w[i] > 0.0;
            let sum = acc[i] + w[i];
            acc[i] = if take { sum } else { acc[i] };
            picked.index[i] = if take { k as u32 } else { picked.index[i] };
            picked.select[i] = if take { w[i] / total[i] } else { picked.select[i] };
            picked.some[i] |= take;
            done[i] = if take { u[i] * total[i] < sum } else { done[i] };
        }
    }
    for i in 0..N {
        picked.some[i] &= total[i] > 0.0;
    }
    picked
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_picks_follow_the_weights_and_skip_zeros() {
        let weights = [[1.0], [0.0], [3.0]];
        let at = |u: f32| {
            let p = pick_weighted(&weights, &[u]);
            (p.some[0], p.index[0], p.select[0])
        };
        assert_eq!(at(0.1), (true, 0, 0.25));
        assert_eq!(at(0.3), (true, 2, 0.75));
        assert_eq!(at(0.999), (true, 2, 0.75));
        assert!(!pick_weighted(&[[0.0], [0.0]], &[0.5]).some[0]);
        assert!(!pick_weighted::<1>(&[], &[0.5]).some[0]);
    }

    #[test]
    fn lanes_pick_as_one_vertex_does() {
        let weights = [[0.5, 0.0, 2.0, 1.0], [0.25, 0.0, 0.0, 1.0], [1.0, 0.0, 1.0, 0.0]];
        let u = [0.2, 0.5, 0.9, 0.7];
        let group = pick_weighted(&weights, &u);
        for i in 0..4 {
            let one: Vec<[f32; 1]> = weights.iter().map(|w| [w[i]]).collect();
            let alone = pick_weighted(&one, &[u[i]]);
            assert_eq!(
                (alone.some[0], alone.index[0], alone.select[0].to_bits()),
                (group.some[i], group.index[i], group.select[i].to_bits())
            );
        }
    }

    #[test]
    fn power_picks_cover_the_unit_interval() {
        let s = LightSelection::new([1.0, 3.0]);
        assert_eq!(s.by_power(0.2), Some((0, 0.25)));
        assert_eq!(s.by_power(0.5), Some((1, 0.75)));
        assert_eq!(s.by_power(1.0), Some((1, 0.75)));
        assert_eq!(LightSelection::new([]).by_power(0.5), None);
    }
}
