//! Counter-based noise: every draw is a pure function of (seed, solve, rollout, step, channel).

use std::convert::Infallible;

use rand::TryRng;
use serde::{Deserialize, Serialize};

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

/// Spreads a counter over all bits before the fast generator's single round (2^32 / phi, odd):
/// one `lowbias32` of `c ^ k0` alone leaves the top bits of counters 160 apart dependent.
const COUNTER_SPREAD: u32 = 0x9e37_79b9;

/// Derives [`NoiseKey::log_normal`] from a key.
const LOG_NORMAL_KEY: u32 = 0x6c8e_9cf5;

/// Which generator maps a key and a counter to a pair of normals (see the [module](crate::sampling)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseGenerator {
    /// Four hash rounds per pair and the accurate Box-Muller transform.
    #[default]
    Standard,
    /// Two hash rounds per pair and a lower-degree Box-Muller transform.
    Fast,
}

impl NoiseGenerator {
    /// True for the default generator (the config then leaves the field out).
    pub fn is_standard(&self) -> bool {
        *self == Self::Standard
    }
}

/// A generator as a type, so that a hot loop is compiled once per generator and chooses it
/// once per call (a match outside the loop) rather than per draw.
pub trait Generator {
    /// The two raw words of `counter` under `key`.
    fn words(key: NoiseKey, counter: u32) -> (u32, u32);

    /// The two standard normals of a counter's words.
    fn normals(words: (u32, u32)) -> (f32, f32);

    /// Two independent standard normals at `counter`.
    #[inline(always)]
    fn normal_pair(key: NoiseKey, counter: u32) -> (f32, f32) {
        Self::normals(Self::words(key, counter))
    }
}

/// [`NoiseGenerator::Standard`].
#[derive(Debug, Clone, Copy)]
pub struct Standard;

/// [`NoiseGenerator::Fast`].
#[derive(Debug, Clone, Copy)]
pub struct Fast;

impl Generator for Standard {
    #[inline(always)]
    fn words(key: NoiseKey, counter: u32) -> (u32, u32) {
        (
            mix32(mix32(counter ^ key.k0) ^ key.k1),
            mix32(mix32(counter ^ key.k0 ^ SECOND_WORD) ^ key.k1),
        )
    }

    #[inline(always)]
    fn normals((a, b): (u32, u32)) -> (f32, f32) {
        box_muller(a, b)
    }
}

impl Generator for Fast {
    #[inline(always)]
    fn words(key: NoiseKey, counter: u32) -> (u32, u32) {
        let a = mix32(counter.wrapping_mul(COUNTER_SPREAD) ^ key.k0);
        (a, mix32(a ^ key.k1))
    }

    #[inline(always)]
    fn normals((a, b): (u32, u32)) -> (f32, f32) {
        box_muller_with(a, b, math::fast_ln, math::fast_sincos_turns)
    }
}

/// Evaluates `$body` with the type `$g` naming the [`Generator`] of the [`NoiseGenerator`]
/// `$which`: one match outside the body, which is compiled once per generator.
macro_rules! with_generator {
    ($which:expr, $g:ident => $body:expr) => {
        match $which {
            $crate::sampling::NoiseGenerator::Standard => {
                type $g = $crate::sampling::Standard;
                $body
            }
            $crate::sampling::NoiseGenerator::Fast => {
                type $g = $crate::sampling::Fast;
                $body
            }
        }
    };
}
pub(crate) use with_generator;

/// The key of one solve's noise: derived from the user's seed and the solve index, and the
/// generator its draws use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoiseKey {
    k0: u32,
    k1: u32,
    generator: NoiseGenerator,
}

impl NoiseKey {
    /// Key for solve number `solve` of a controller seeded with `seed`, with the standard
    /// generator.
    pub fn new(seed: u64, solve: u64) -> Self {
        let s = mix32(mix32(seed as u32 ^ 0x9e37_79b9) ^ (seed >> 32) as u32);
        let k0 = mix32(s ^ solve as u32);
        let k1 = mix32(k0 ^ (solve >> 32) as u32 ^ 0x85eb_ca6b);
        Self {
            k0,
            k1,
            generator: NoiseGenerator::Standard,
        }
    }

    /// The same key drawing with `generator`.
    pub fn with_generator(self, generator: NoiseGenerator) -> Self {
        Self { generator, ..self }
    }

    /// The generator this key draws with.
    pub fn generator(self) -> NoiseGenerator {
        self.generator
    }

    /// The key of the log-normal factors of normal-log-normal noise (see [`crate::sampling`]):
    /// independent of this key's normals at the same counters, with the same generator.
    pub fn log_normal(self) -> Self {
        Self {
            k0: mix32(self.k0 ^ LOG_NORMAL_KEY),
            ..self
        }
    }

    /// The key's two words `(k0, k1)`, for a GPU twin of [`NoiseKey::words`].
    pub fn raw(self) -> [u32; 2] {
        [self.k0, self.k1]
    }

    /// The two raw words of `counter` (the key's generator's).
    #[inline(always)]
    pub fn words(self, counter: u32) -> (u32, u32) {
        with_generator!(self.generator, G => G::words(self, counter))
    }

    /// Two independent standard normals at `counter` (the key's generator's). A loop over many
    /// counters should choose the generator once, with [`Generator::normal_pair`].
    #[inline(always)]
    pub fn normal_pair(self, counter: u32) -> (f32, f32) {
        with_generator!(self.generator, G => G::normal_pair(self, counter))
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
    box_muller_with(a, b, math::ln, math::sincos_turns)
}

/// Box-Muller with the given `ln` and `sincos_turns` (each generator's pair; as generic
/// function items they are inlined into the vectorised loops).
#[inline(always)]
fn box_muller_with(a: u32, b: u32, ln: impl Fn(f32) -> f32, sincos_turns: impl Fn(f32) -> (f32, f32)) -> (f32, f32) {
    let radius = math::sqrt(-2.0 * ln(open_unit(a)));
    let (s, c) = sincos_turns(half_open_unit(b));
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

    /// The normals of `pairs` consecutive counters from 0, both of each pair in turn.
    fn fast_normals(key: NoiseKey, pairs: u32) -> Vec<f64> {
        (0..pairs)
            .flat_map(|c| {
                let (a, b) = Fast::normal_pair(key, c);
                [f64::from(a), f64::from(b)]
            })
            .collect()
    }

    /// Pearson correlation of the pairs' two values.
    fn correlation(pairs: impl Iterator<Item = (f64, f64)> + Clone) -> f64 {
        let n = pairs.clone().count() as f64;
        let (sx, sy) = pairs.clone().fold((0.0, 0.0), |(sx, sy), (x, y)| (sx + x, sy + y));
        let (mx, my) = (sx / n, sy / n);
        let (sxy, sxx, syy) = pairs.fold((0.0, 0.0, 0.0), |(sxy, sxx, syy), (x, y)| {
            (
                sxy + (x - mx) * (y - my),
                sxx + (x - mx).powi(2),
                syy + (y - my).powi(2),
            )
        });
        sxy / (sxx * syy).sqrt()
    }

    /// Pearson's chi-square statistic of `cells` against equal expected counts.
    fn chi_square(cells: &[u64]) -> f64 {
        let expected = cells.iter().sum::<u64>() as f64 / cells.len() as f64;
        cells.iter().map(|&o| (o as f64 - expected).powi(2) / expected).sum()
    }

    /// 256 cells: chi-square below mean 255 plus 5 standard deviations (22.6).
    const CHI_SQUARE_256: f64 = 255.0 + 5.0 * 22.6;

    #[test]
    fn fast_normals_have_normal_moments() {
        // 10^6 draws: the estimates' standard deviations are 1e-3 (mean), 1.4e-3 (variance),
        // 2.4e-3 (skewness) and 4.9e-3 (kurtosis); the tolerances are about 4 of them.
        let xs = fast_normals(NoiseKey::new(3, 5), 500_000);
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let central = |p: i32| xs.iter().map(|x| (x - mean).powi(p)).sum::<f64>() / n;
        let var = central(2);
        let skew = central(3) / var.powf(1.5);
        let kurt = central(4) / var.powi(2);
        assert!(mean.abs() < 0.004, "mean {mean}");
        assert!((var - 1.0).abs() < 0.006, "variance {var}");
        assert!(skew.abs() < 0.01, "skewness {skew}");
        assert!((kurt - 3.0).abs() < 0.02, "kurtosis {kurt}");
        assert!(xs.iter().all(|x| x.is_finite()));
        // The tails: P(|z| > 3) = 0.0027, its estimate's deviation 5.2e-5.
        let tail = xs.iter().filter(|x| x.abs() > 3.0).count() as f64 / n;
        assert!((tail - 0.0027).abs() < 2.5e-4, "P(|z| > 3) {tail}");
    }

    #[test]
    fn fast_normals_are_uncorrelated_along_counters_within_pairs_and_across_the_layout() {
        // 10^6 pairs: a correlation's standard deviation is 1e-3.
        let limit = 5e-3;
        let key = NoiseKey::new(11, 2);
        let xs = fast_normals(key, 1_000_000);
        let pairs = xs.chunks_exact(2).map(|p| (p[0], p[1]));
        let within = correlation(pairs.clone());
        assert!(within.abs() < limit, "the two normals of a pair: {within}");
        let squares = correlation(pairs.map(|(x, y)| (x * x, y * y)));
        assert!(squares.abs() < limit, "their squares: {squares}");
        // Along the counters, each normal of a pair and its square (a dependence that a linear
        // correlation misses).
        for lag in 1..=3 {
            for (name, offset) in [("first", 0), ("second", 1)] {
                let column = |i: usize| xs[2 * i + offset];
                let lagged = (0..xs.len() / 2 - lag).map(|i| (column(i), column(i + lag)));
                let c = correlation(lagged.clone());
                assert!(c.abs() < limit, "{name} normals at lag {lag}: {c}");
                let sq = correlation(lagged.map(|(x, y)| (x * x, y * y)));
                assert!(sq.abs() < limit, "{name} normals' squares at lag {lag}: {sq}");
            }
        }
        // Neighbouring rollouts and steps as the layout addresses them (K = 2500, T = 40, two
        // channels: steps one counter apart, rollouts 40).
        let layout = NoiseLayout::new(2500, 40, 2).unwrap();
        for (name, (dk, dt)) in [("rollouts", (1, 0)), ("steps", (0, 1)), ("both", (1, 1))] {
            let at = |k: u32, t: u32| f64::from(Fast::normal_pair(key, layout.counter(k, t, 0)).0);
            let cells = (0..2499u32).flat_map(|k| (0..39u32).map(move |t| (k, t)));
            let c = correlation(cells.map(|(k, t)| (at(k, t), at(k + dk, t + dt))));
            assert!(c.abs() < 0.015, "neighbouring {name}: {c}");
        }
    }

    #[test]
    fn fast_words_have_balanced_bits_and_uniform_cells() {
        let key = NoiseKey::new(5, 9);
        let n = 1u32 << 20;
        // The radius words of neighbouring counters, and of rollouts 80 and 160 counters apart
        // (T = 40, four channels), where a single round of `c ^ k0` fails.
        let offsets = [1u32, 80, 160];
        let (mut ones, mut top, mut joint) = ([[0u64; 32]; 2], [0u64; 256], [0u64; 256]);
        let mut apart = [[0u64; 256]; 3];
        for c in 0..n {
            let (a, b) = Fast::words(key, c);
            for (counts, word) in ones.iter_mut().zip([a, b]) {
                for (bit, count) in counts.iter_mut().enumerate() {
                    *count += u64::from((word >> bit) & 1);
                }
            }
            top[(a >> 24) as usize] += 1;
            joint[(((a >> 28) << 4) | (b >> 28)) as usize] += 1;
            for (cells, offset) in apart.iter_mut().zip(offsets) {
                let other = Fast::words(key, c.wrapping_add(offset)).0;
                cells[(((a >> 28) << 4) | (other >> 28)) as usize] += 1;
            }
        }
        // Each bit's frequency: standard deviation 4.9e-4.
        for (word, counts) in ["a", "b"].iter().zip(ones) {
            for (bit, &count) in counts.iter().enumerate() {
                let f = count as f64 / f64::from(n);
                assert!((f - 0.5).abs() < 2.5e-3, "word {word} bit {bit}: {f}");
            }
        }
        let named = [("top byte of a", top), ("a and b", joint)];
        let apart = offsets
            .iter()
            .zip(apart)
            .map(|(o, cells)| (format!("a, {o} counters apart"), cells));
        for (name, cells) in named.map(|(n, c)| (n.to_string(), c)).into_iter().chain(apart) {
            let chi = chi_square(&cells);
            assert!(chi < CHI_SQUARE_256, "{name}: chi-square {chi}");
        }
    }

    #[test]
    fn fast_normals_are_within_their_bound_of_the_exact_transform() {
        let key = NoiseKey::new(1, 1).with_generator(NoiseGenerator::Fast);
        let worst = (0..1_000_000u32)
            .map(|c| {
                let (a, b) = key.words(c);
                let radius = (-2.0 * f64::from(open_unit(a)).ln()).sqrt();
                let angle = std::f64::consts::TAU * f64::from(half_open_unit(b));
                let (z0, z1) = key.normal_pair(c);
                (f64::from(z0) - radius * angle.cos())
                    .abs()
                    .max((f64::from(z1) - radius * angle.sin()).abs())
            })
            .fold(0.0, f64::max);
        assert!(worst < 2e-5, "fast normals' worst error {worst}");
        // The extreme uniforms stay finite, the largest radius about 5.77.
        for w in [0, u32::MAX] {
            let (r, _) = Fast::normals((w, 0));
            assert!(r.is_finite() && r.abs() < 5.8, "{w}: {r}");
        }
    }

    #[test]
    fn the_key_carries_its_generator() {
        let key = NoiseKey::new(2, 3);
        let fast = key.with_generator(NoiseGenerator::Fast);
        assert_eq!(
            (key.generator(), fast.generator()),
            (NoiseGenerator::Standard, NoiseGenerator::Fast)
        );
        assert_eq!(key.raw(), fast.raw());
        assert_eq!(fast.log_normal().generator(), NoiseGenerator::Fast);
        assert_eq!(fast.words(4), Fast::words(key, 4));
        assert_eq!(key.words(4), Standard::words(key, 4));
        assert_eq!(fast.normal_pair(4), Fast::normal_pair(key, 4));
        assert_ne!(fast.normal_pair(4), key.normal_pair(4));
        let (a, b) = Fast::words(key, 4);
        assert_eq!(
            (a, b),
            (
                mix32(4u32.wrapping_mul(COUNTER_SPREAD) ^ key.raw()[0]),
                mix32(a ^ key.raw()[1])
            )
        );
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
