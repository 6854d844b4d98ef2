//! The raw draws the noise is shaped from: standard normals, optionally normal-log-normal
//! (heavy-tailed, log-MPPI), and coloured (1/f^beta in time) or interpolated from knots
//! ([`crate::sampling`]), before the channel factor `L`.

use crate::error::{ConfigError, ensure};
use crate::math;
use crate::sampling::{Generator, NoiseKey, NoiseLayout, with_generator};
use crate::sampling::{NoiseKnots, StepWeights};

/// The draw stage of a [`crate::sampling::NoiseShape`], derived from the config once.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Draws {
    /// `(s, mu)` of the log-normal factor; `None`: plain normals.
    log_normal: Option<(f32, f32)>,
    /// The FIR taps `h_0..h_{T-1}`; empty: white in time.
    taps: Vec<f32>,
    /// The per-step normalisation `a_t`.
    tap_scale: Vec<f32>,
    /// Per step, the knots' interpolation terms; empty: a draw per step.
    knots: Vec<StepWeights>,
    /// The same terms as floats, per step four knots then four weights (for a GPU twin).
    knot_table: Vec<f32>,
}

impl Draws {
    /// Draws with log-normal spread `log_normal_sigma` (0: plain normals), colour exponent
    /// `beta` (0: white) and `knots` (none: a draw per step) over `horizon` steps; errors name
    /// the config field.
    pub fn new(
        log_normal_sigma: f32,
        beta: f32,
        knots: Option<NoiseKnots>,
        horizon: usize,
    ) -> Result<Self, ConfigError> {
        ensure(
            log_normal_sigma.is_finite() && (0.0..=1.0).contains(&log_normal_sigma),
            "noise_log_normal_sigma",
            log_normal_sigma,
            "must be in [0, 1]",
        )?;
        ensure(
            beta.is_finite() && (0.0..=2.0).contains(&beta),
            "noise_colour_exponent",
            beta,
            "must be in [0, 2]",
        )?;
        if let Some(k) = knots {
            k.check(horizon)?;
            ensure(
                beta == 0.0,
                "noise_knots",
                k,
                "cannot be combined with noise_colour_exponent",
            )?;
        }
        let terms = knots.map(|k| k.weights(horizon)).unwrap_or_default();
        let log_normal = (log_normal_sigma > 0.0).then(|| (log_normal_sigma, -log_normal_sigma * log_normal_sigma));
        let (taps, tap_scale) = if beta > 0.0 {
            fir(beta, horizon)
        } else {
            Default::default()
        };
        Ok(Self {
            log_normal,
            taps,
            tap_scale,
            knot_table: terms.iter().flat_map(knot_row).collect(),
            knots: terms,
        })
    }

    /// True when the draws are plain white standard normals.
    pub fn is_plain(&self) -> bool {
        self.log_normal.is_none() && self.taps.is_empty() && self.knots.is_empty()
    }

    /// The knots' interpolation terms per step (empty without knots).
    pub fn knots(&self) -> &[StepWeights] {
        &self.knots
    }

    /// [`Draws::knots`] as floats, per step the four knots then their four weights (empty
    /// without knots), for a GPU twin.
    pub fn knot_table(&self) -> &[f32] {
        &self.knot_table
    }

    /// `(s, mu)` of the log-normal factor, for a GPU twin.
    pub fn log_normal(&self) -> Option<(f32, f32)> {
        self.log_normal
    }

    /// The FIR taps and per-step scales (empty when white), for a GPU twin.
    pub fn fir(&self) -> Option<(&[f32], &[f32])> {
        (!self.taps.is_empty()).then_some((&self.taps[..], &self.tap_scale[..]))
    }

    /// The two draws (channels `channel` and `channel + 1`) of `step` of `rollout`: the pair at
    /// the step's own counter, or, with knots or taps, the sum from 0 of `w * pair` over
    /// [`Draws::terms`] in order, times [`Draws::scale`].
    #[inline(always)]
    pub fn pair(&self, key: NoiseKey, layout: NoiseLayout, rollout: u32, step: u32, channel: u32) -> (f32, f32) {
        let Some(terms) = self.terms(step) else {
            return self.at(key, layout.counter(rollout, step, channel));
        };
        let (mut a, mut b) = (0.0f32, 0.0f32);
        for (counter_step, w) in terms {
            let (x, y) = self.at(key, layout.counter(rollout, counter_step, channel));
            a += w * x;
            b += w * y;
        }
        match self.scale(step) {
            Some(scale) => (a * scale, b * scale),
            None => (a, b),
        }
    }

    /// The `(counter step, weight)` terms whose pairs make the draws of `step`: its knots' or
    /// its FIR taps' (`step - i` weighted `h_i`); `None`: the step's own pair, unweighted.
    #[inline(always)]
    pub fn terms(&self, step: u32) -> Option<impl Iterator<Item = (u32, f32)> + '_> {
        let s = step as usize;
        if self.knots.is_empty() && self.taps.is_empty() {
            return None;
        }
        // A zero weight adds a signed zero, which leaves a sum that starts at +0 unchanged
        // (it never becomes -0), so skipping it saves the draw and keeps the bits.
        let knots = self
            .knots
            .get(s)
            .into_iter()
            .flatten()
            .copied()
            .filter(|&(_, w)| w != 0.0);
        let taps = self
            .taps
            .get(..=s)
            .filter(|_| self.knots.is_empty())
            .unwrap_or_default();
        Some(knots.chain(taps.iter().enumerate().map(move |(i, &h)| (step - i as u32, h))))
    }

    /// The factor applied to the sum of [`Draws::terms`] of `step`: the FIR's unit-variance
    /// scale, `None` without taps.
    #[inline(always)]
    pub fn scale(&self, step: u32) -> Option<f32> {
        self.tap_scale.get(step as usize).copied()
    }

    /// The (normal-log-normal) pair at one counter, with the key's generator.
    #[inline(always)]
    pub fn at(&self, key: NoiseKey, counter: u32) -> (f32, f32) {
        with_generator!(key.generator(), G => self.at_with::<G>(key, counter))
    }

    /// [`Draws::at`] with the generator as a type, `G` the key's generator: for loops over
    /// many counters, which choose it once.
    #[inline(always)]
    pub fn at_with<G: Generator>(&self, key: NoiseKey, counter: u32) -> (f32, f32) {
        let (a, b) = G::normal_pair(key, counter);
        match self.log_normal {
            None => (a, b),
            Some((s, mu)) => {
                let (c, d) = G::normal_pair(key.log_normal(), counter);
                (a * math::exp(mu + s * c), b * math::exp(mu + s * d))
            }
        }
    }
}

/// One step's terms as four knots (exact as floats) then four weights.
fn knot_row(terms: &StepWeights) -> [f32; 8] {
    std::array::from_fn(|i| if i < 4 { terms[i].0 as f32 } else { terms[i - 4].1 })
}

/// Kasdin's taps for exponent `beta` and the unit-variance scale of each step.
fn fir(beta: f32, horizon: usize) -> (Vec<f32>, Vec<f32>) {
    let mut taps = Vec::with_capacity(horizon);
    let (mut h, mut energy) = (1.0f64, 0.0f64);
    let mut scale = Vec::with_capacity(horizon);
    for i in 0..horizon {
        if i > 0 {
            h *= (i as f64 - 1.0 + f64::from(beta) / 2.0) / i as f64;
        }
        energy += h * h;
        taps.push(h as f32);
        scale.push((1.0 / energy.sqrt()) as f32);
    }
    (taps, scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taps_follow_the_fractional_integration_recursion() {
        let (taps, scale) = fir(1.0, 4);
        // h = 1, 1/2, 1/2 * 3/4, 3/8 * 5/6 (hand-computed).
        assert_eq!(taps, [1.0, 0.5, 0.375, 0.3125]);
        assert_eq!(scale[0], 1.0);
        assert!((scale[1] - 1.25f32.sqrt().recip()).abs() < 1e-7);
        // beta = 2: a random walk.
        assert_eq!(fir(2.0, 3).0, [1.0, 1.0, 1.0]);
    }

    #[test]
    fn normal_log_normal_draws_have_the_stated_moments() {
        let s = 0.5f64;
        let draws = Draws::new(s as f32, 0.0, None, 1).unwrap();
        let (key, layout) = (NoiseKey::new(4, 2), NoiseLayout::new(200_000, 1, 2).unwrap());
        let xs: Vec<f64> = (0..200_000)
            .flat_map(|k| {
                let (a, b) = draws.pair(key, layout, k, 0, 0);
                [f64::from(a), f64::from(b)]
            })
            .collect();
        let n = xs.len() as f64;
        let moment = |p: i32| xs.iter().map(|x| x.powi(p)).sum::<f64>() / n;
        let abs_mean = xs.iter().map(|x| x.abs()).sum::<f64>() / n;
        assert!(moment(1).abs() < 0.01, "mean {}", moment(1));
        assert!((moment(2) - 1.0).abs() < 0.03, "variance {}", moment(2));
        let want_abs = (2.0 / std::f64::consts::PI).sqrt() * (-s * s / 2.0).exp();
        assert!(
            (abs_mean / want_abs - 1.0).abs() < 0.01,
            "E|x| {abs_mean} vs {want_abs}"
        );
        let kurtosis = moment(4) / moment(2).powi(2);
        let want = 3.0 * (4.0 * s * s).exp();
        assert!((kurtosis / want - 1.0).abs() < 0.1, "kurtosis {kurtosis} vs {want}");
    }

    /// The log-log slope of the averaged periodogram of `beta` noise over `steps` steps.
    fn spectrum_slope(beta: f32, steps: usize) -> (f64, Vec<f64>) {
        let draws = Draws::new(0.0, beta, None, steps).unwrap();
        let runs = 1500;
        let (key, layout) = (NoiseKey::new(8, 1), NoiseLayout::new(runs, steps, 1).unwrap());
        let bins = steps / 2;
        let (mut power, mut variance) = (vec![0.0f64; bins + 1], vec![0.0f64; steps]);
        for k in 0..runs {
            let series: Vec<f64> = (0..steps)
                .map(|t| f64::from(draws.pair(key, layout, k as u32, t as u32, 0).0))
                .collect();
            for (v, x) in variance.iter_mut().zip(&series) {
                *v += x * x / runs as f64;
            }
            for (f, p) in power.iter_mut().enumerate() {
                let w = 2.0 * std::f64::consts::PI * f as f64 / steps as f64;
                let (re, im) = series.iter().enumerate().fold((0.0, 0.0), |(re, im), (t, x)| {
                    (re + x * (w * t as f64).cos(), im - x * (w * t as f64).sin())
                });
                *p += re * re + im * im;
            }
        }
        // Least squares of ln P on ln f over the bins 1..=steps / 4, below the taps' f^-beta
        // approximation's upper end.
        let points: Vec<(f64, f64)> = (1..=steps / 4).map(|f| ((f as f64).ln(), power[f].ln())).collect();
        let (mx, my) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
            (a + x / points.len() as f64, b + y / points.len() as f64)
        });
        let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
        let sxx: f64 = points.iter().map(|(x, _)| (x - mx).powi(2)).sum();
        (sxy / sxx, variance)
    }

    #[test]
    fn coloured_draws_have_the_stated_spectrum_slope_and_unit_variance() {
        for beta in [0.0f32, 1.0, 1.5] {
            let (slope, variance) = spectrum_slope(beta, 64);
            assert!((slope + f64::from(beta)).abs() < 0.15, "beta {beta}: slope {slope}");
            let mean = variance.iter().sum::<f64>() / variance.len() as f64;
            assert!((mean - 1.0).abs() < 0.06, "beta {beta}: mean variance {mean}");
            for (t, v) in variance.iter().enumerate() {
                assert!((v - 1.0).abs() < 0.15, "beta {beta} step {t}: variance {v}");
            }
        }
    }

    #[test]
    fn bad_parameters_name_their_field() {
        let field = |s: f32, beta: f32| Draws::new(s, beta, None, 4).unwrap_err().field().unwrap().to_string();
        assert_eq!(field(-0.1, 0.0), "noise_log_normal_sigma");
        assert_eq!(field(f32::NAN, 0.0), "noise_log_normal_sigma");
        assert_eq!(field(0.0, 2.5), "noise_colour_exponent");
        assert!(Draws::new(0.0, 0.0, None, 4).unwrap().is_plain());
        assert!(!Draws::new(0.3, 0.0, None, 4).unwrap().is_plain());
        let linear = NoiseKnots {
            count: 3,
            interpolation: crate::sampling::Interpolation::Linear,
            nominal: false,
        };
        let knotted = Draws::new(0.0, 1.0, Some(linear), 4).unwrap_err();
        assert_eq!(knotted.field(), Some("noise_knots"));
        assert!(!Draws::new(0.0, 0.0, Some(linear), 4).unwrap().is_plain());
    }
}
