//! Counter-based noise: every draw is a pure function of (seed, solve, rollout, step, channel).
//!
//! Because no draw depends on another, chunks of rollouts need no shared generator state,
//! results do not depend on how rollouts are split across threads, the weighted update can
//! regenerate any rollout's noise instead of storing it, and a GPU kernel computes the very
//! same 32-bit words.
//!
//! The generator is a two-round keyed integer hash (Wellons' `lowbias32` finaliser, a bijection
//! of u32 with strong avalanche). A counter addresses one pair of standard normals (a
//! Box-Muller pair), so channels `2j` and `2j + 1` of a step share one counter.
//!
//! ```
//! use mppi::noise::NoiseKey;
//! let key = NoiseKey::new(7, 0);
//! // The same address always gives the same normal.
//! assert_eq!(key.normal_pair(42), key.normal_pair(42));
//! ```

use std::convert::Infallible;

use rand::TryRng;

use crate::math;

/// `lowbias32`: a u32 bijection with low bias (C. Wellons, "Prospecting for hash functions").
#[inline(always)]
pub fn mix32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Distinguishes the second word of a counter from the first.
const SECOND_WORD: u32 = 0xa511_e9b3;

/// Derives [`NoiseKey::log_normal`] from a key.
const LOG_NORMAL_KEY: u32 = 0x6c8e_9cf5;

/// The key of one solve's noise: derived from the user's seed and the solve index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoiseKey {
    k0: u32,
    k1: u32,
}

impl NoiseKey {
    /// Key for solve number `solve` of a controller seeded with `seed`.
    pub fn new(seed: u64, solve: u64) -> Self {
        let s = mix32(mix32(seed as u32 ^ 0x9e37_79b9) ^ (seed >> 32) as u32);
        let k0 = mix32(s ^ solve as u32);
        let k1 = mix32(k0 ^ (solve >> 32) as u32 ^ 0x85eb_ca6b);
        Self { k0, k1 }
    }

    /// The key of the log-normal factors of normal-log-normal noise (see [`crate::draws`]):
    /// independent of this key's normals at the same counters.
    pub fn log_normal(self) -> Self {
        Self {
            k0: mix32(self.k0 ^ LOG_NORMAL_KEY),
            k1: self.k1,
        }
    }

    /// The key's two words `(k0, k1)`, for a GPU twin of [`NoiseKey::words`].
    pub fn raw(self) -> [u32; 2] {
        [self.k0, self.k1]
    }

    /// The two raw words of `counter`.
    #[inline(always)]
    pub fn words(self, counter: u32) -> (u32, u32) {
        (
            mix32(mix32(counter ^ self.k0) ^ self.k1),
            mix32(mix32(counter ^ self.k0 ^ SECOND_WORD) ^ self.k1),
        )
    }

    /// Two independent standard normals at `counter` (Box-Muller with the math module).
    #[inline(always)]
    pub fn normal_pair(self, counter: u32) -> (f32, f32) {
        let (a, b) = self.words(counter);
        box_muller(a, b)
    }

    /// A stream of words starting at `counter`, usable with any of rand's distributions.
    pub fn stream(self, counter: u32) -> NoiseStream {
        NoiseStream {
            key: self,
            counter,
            spare: None,
        }
    }
}

/// Uniform in (0, 1), never 0: 23 bits and a half-step offset (exact in f32).
#[inline(always)]
pub fn open_unit(word: u32) -> f32 {
    ((word >> 9) as i32 as f32 + 0.5) * (1.0 / 8_388_608.0)
}

/// Uniform in [0, 1) with 24 bits.
#[inline(always)]
pub fn half_open_unit(word: u32) -> f32 {
    (word >> 8) as i32 as f32 * (1.0 / 16_777_216.0)
}

/// Box-Muller transform of two words into two standard normals.
#[inline(always)]
pub fn box_muller(a: u32, b: u32) -> (f32, f32) {
    let radius = math::sqrt(-2.0 * math::ln(open_unit(a)));
    let (s, c) = math::sincos_turns(half_open_unit(b));
    (radius * c, radius * s)
}

/// Where the noise of one rollout step lives in the counter space.
///
/// Counter = (rollout * steps + step) * pairs + channel / 2, which must fit in u32: checked by
/// [`NoiseLayout::new`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoiseLayout {
    steps: u32,
    pairs: u32,
}

impl NoiseLayout {
    /// Layout for `rollouts` samples of `steps` controls with `channels` components, or `None`
    /// when the counter space (2^32 pairs) is too small.
    pub fn new(rollouts: usize, steps: usize, channels: usize) -> Option<Self> {
        let pairs = channels.div_ceil(2);
        let total = (rollouts as u64).checked_mul(steps as u64)?.checked_mul(pairs as u64)?;
        (total <= u64::from(u32::MAX)).then_some(Self {
            steps: steps as u32,
            pairs: pairs as u32,
        })
    }

    /// Counter distance between the same (step, channel) of consecutive rollouts.
    #[inline(always)]
    pub fn rollout_stride(self) -> u32 {
        self.steps * self.pairs
    }

    /// Counter of the pair holding `channel` of `step` of `rollout`.
    #[inline(always)]
    pub fn counter(self, rollout: u32, step: u32, channel: u32) -> u32 {
        (rollout * self.steps + step) * self.pairs + channel / 2
    }
}

/// Sequential words of a counter-based key, exposed through rand's [`TryRng`] (and so
/// [`rand::Rng`] and [`rand::RngExt`]). Handy for CPU-side utilities that want a reproducible
/// stream; the hot loop addresses counters directly.
#[derive(Debug, Clone)]
pub struct NoiseStream {
    key: NoiseKey,
    counter: u32,
    spare: Option<u32>,
}

impl TryRng for NoiseStream {
    type Error = Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        if let Some(w) = self.spare.take() {
            return Ok(w);
        }
        let (a, b) = self.key.words(self.counter);
        self.counter = self.counter.wrapping_add(1);
        self.spare = Some(b);
        Ok(a)
    }

    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        let lo = self.try_next_u32()?;
        let hi = self.try_next_u32()?;
        Ok(u64::from(hi) << 32 | u64::from(lo))
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for chunk in dst.chunks_mut(4) {
            let w = self.try_next_u32()?.to_le_bytes();
            chunk.copy_from_slice(&w[..chunk.len()]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, RngExt};

    #[test]
    fn mix32_known_values() {
        // Computed independently (Python big integers masked to 32 bits).
        assert_eq!(mix32(0), 0);
        assert_eq!(mix32(1), 0x6889_90c0);
        assert_eq!(mix32(0xdead_beef), 0xe628_c683);
    }

    #[test]
    fn keys_differ_by_seed_and_solve() {
        let a = NoiseKey::new(1, 0);
        assert_ne!(a, NoiseKey::new(2, 0));
        assert_ne!(a, NoiseKey::new(1, 1));
        assert_ne!(a, NoiseKey::new(1 << 32 | 1, 0));
        assert_ne!(a, a.log_normal());
        assert_eq!(a.log_normal().raw()[1], a.raw()[1]);
        assert_eq!(a, NoiseKey::new(1, 0));
    }

    #[test]
    fn normals_have_unit_moments_and_no_lag_correlation() {
        let key = NoiseKey::new(3, 5);
        let n = 200_000u32;
        let xs: Vec<f32> = (0..n)
            .flat_map(|c| {
                let (a, b) = key.normal_pair(c);
                [a, b]
            })
            .collect();
        let len = xs.len() as f64;
        let mean = xs.iter().map(|&x| x as f64).sum::<f64>() / len;
        let var = xs.iter().map(|&x| (x as f64 - mean).powi(2)).sum::<f64>() / len;
        let kurt = xs.iter().map(|&x| (x as f64 - mean).powi(4)).sum::<f64>() / len / var.powi(2);
        let lag1 = xs.windows(2).map(|w| w[0] as f64 * w[1] as f64).sum::<f64>() / len;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.01, "variance {var}");
        assert!((kurt - 3.0).abs() < 0.05, "kurtosis {kurt}");
        assert!(lag1.abs() < 0.01, "lag-1 correlation {lag1}");
        assert!(xs.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn uniforms_stay_in_their_intervals() {
        for w in [0, 1, 511, 512, u32::MAX - 1, u32::MAX] {
            let u = open_unit(w);
            assert!(u > 0.0 && u < 1.0, "{w} -> {u}");
            let h = half_open_unit(w);
            assert!((0.0..1.0).contains(&h));
        }
    }

    #[test]
    fn layout_addresses_are_distinct_and_bounded() {
        let layout = NoiseLayout::new(4, 3, 3).unwrap();
        let mut seen = std::collections::HashSet::new();
        for k in 0..4 {
            for t in 0..3 {
                for ch in [0, 2] {
                    assert!(seen.insert(layout.counter(k, t, ch)));
                }
                assert_eq!(layout.counter(k, t, 0), layout.counter(k, t, 1));
            }
        }
        assert!(NoiseLayout::new(1 << 20, 1 << 10, 16).is_none());
    }

    #[test]
    fn stream_works_with_rand_traits() {
        let key = NoiseKey::new(9, 9);
        let mut s = key.stream(0);
        let (a, b) = key.words(0);
        assert_eq!(s.next_u32(), a);
        assert_eq!(s.next_u32(), b);
        let x: f64 = s.random();
        assert!((0.0..1.0).contains(&x));
        let mut bytes = [0u8; 7];
        s.fill_bytes(&mut bytes);
        assert!(s.random_range(0..10) < 10);
    }
}
