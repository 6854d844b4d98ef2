//! Split conformal calibration of a predictor's errors per horizon step.
//!
//! A predictor's *residual* at step `k` is the distance between the position it predicted `k`
//! steps ahead and the position later observed for the same agent ([`ResidualLog`] pairs
//! them). Split conformal prediction (Vovk, Gammerman & Shafer, *Algorithmic Learning in a
//! Random World*, 2005; the finite-sample form as in Angelopoulos & Bates, *A Gentle
//! Introduction to Conformal Prediction and Distribution-Free Uncertainty Quantification*,
//! 2021, section 1) takes the `n` residuals of a calibration set at step `k`, sorts them and
//! keeps the `ceil((n + 1)(1 - alpha))`-th smallest as the step's radius `r_k`. If a fresh
//! residual is exchangeable with the calibration ones, the disc of radius `r_k` around the
//! prediction holds the later observation with probability at least `1 - alpha` (and at most
//! `1 - alpha + 1 / (n + 1)` for continuous residuals): a guarantee on average over
//! calibration sets, with no assumption on the error's distribution. With fewer than
//! `1 / alpha - 1` samples the index passes `n` and no finite radius has the guarantee
//! ([`CalibrationError::TooFewSamples`]).
//!
//! [`AdaptiveConformal`] is the online form (adaptive conformal inference, Gibbs & Candes
//! 2021): one step's radius, re-levelled after every residual, for residuals whose
//! distribution shifts.
//!
//! [`Calibration::isotropic_sigma`] turns a radius into the standard deviation of the 2-D
//! isotropic Gaussian whose error disc of that radius holds `1 - alpha`:
//! `sigma = r / sqrt(-2 ln alpha)` (the error's norm is Rayleigh distributed). [`Calibrated`]
//! wraps a predictor so that its predictions carry that spread at every time
//! ([`AgentPredictions::spread`]).
//!
//! ```
//! use mppi_predictors::conformal::{Calibration, quantile_index};
//! // 9 residuals at step 1, 19 at step 2 (steps of 0.5 s); alpha = 0.2.
//! let step1: Vec<f64> = (1..=9).map(f64::from).collect();
//! let step2: Vec<f64> = (1..=19).map(|r| 2.0 * f64::from(r)).collect();
//! // (9 + 1)(1 - 0.2) = 8: the 8th smallest; (19 + 1) 0.8 = 16: the 16th.
//! assert_eq!(quantile_index(9, 0.2), Some(8));
//! let c = Calibration::split(&[step1, step2], 0.2, 0.5).unwrap();
//! assert_eq!(c.radii, [8.0, 32.0]);
//! assert_eq!(c.radius_at(0.75), 20.0); // halfway between the steps at 0.5 s and 1 s
//! // The spread of the 2-D Gaussian whose 8 m disc holds 80 %: 8 / sqrt(-2 ln 0.2).
//! assert!((c.isotropic_sigma()[0] - 4.4590).abs() < 1e-4);
//! ```

use std::collections::HashMap;

use mppi::AgentPredictions;
use serde::{Deserialize, Serialize};

use crate::{PredictError, Predictor, Track};

/// Why a calibration could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CalibrationError {
    /// The miscoverage level is not in (0, 1).
    #[error("miscoverage level alpha = {alpha} must be in (0, 1)")]
    Alpha {
        /// The level given.
        alpha: f64,
    },
    /// An adaptive calibration's step size is not positive or its window is empty.
    #[error(
        "adaptive conformal inference needs gamma > 0 and a window of at least 1 (gamma = {gamma}, window = {window})"
    )]
    Adaptive {
        /// The step size given.
        gamma: f64,
        /// The window given.
        window: usize,
    },
    /// No horizon steps were given, or the step's duration is not positive.
    #[error("a calibration needs at least one horizon step of positive duration (dt = {dt})")]
    NoSteps {
        /// The step's duration given (s).
        dt: f64,
    },
    /// A step has too few residuals for the quantile at this level.
    #[error("step {step}: {samples} residuals, the level needs at least {needed}")]
    TooFewSamples {
        /// The horizon step (1 = one step ahead).
        step: usize,
        /// Residuals at that step.
        samples: usize,
        /// Residuals the level needs.
        needed: usize,
    },
    /// A residual is negative or not finite.
    #[error("step {step}: residual {value} is not a finite distance")]
    BadResidual {
        /// The horizon step (1 = one step ahead).
        step: usize,
        /// The residual.
        value: f64,
    },
}

/// The 1-based rank `ceil((n + 1)(1 - alpha))` of the split-conformal quantile among `n`
/// sorted residuals, or `None` when it passes `n` (too few residuals for the level).
pub fn quantile_index(n: usize, alpha: f64) -> Option<usize> {
    // A tiny tolerance keeps exact products such as 10 * 0.8 from rounding up to 9.
    let k = ((n as f64 + 1.0) * (1.0 - alpha) - 1e-9).ceil().max(1.0) as usize;
    (k <= n).then_some(k)
}

/// The split-conformal quantile of `residuals` at miscoverage `alpha` (see the module docs);
/// `step` names the horizon step in errors.
pub fn conformal_quantile(residuals: &[f64], alpha: f64, step: usize) -> Result<f64, CalibrationError> {
    check_alpha(alpha)?;
    if let Some(&value) = residuals.iter().find(|r| !(r.is_finite() && **r >= 0.0)) {
        return Err(CalibrationError::BadResidual { step, value });
    }
    let n = residuals.len();
    let k = quantile_index(n, alpha).ok_or(CalibrationError::TooFewSamples {
        step,
        samples: n,
        needed: ((1.0 - alpha) / alpha).ceil() as usize,
    })?;
    let mut sorted = residuals.to_vec();
    sorted.sort_by(f64::total_cmp);
    Ok(sorted[k - 1])
}

fn check_alpha(alpha: f64) -> Result<(), CalibrationError> {
    if alpha > 0.0 && alpha < 1.0 {
        Ok(())
    } else {
        Err(CalibrationError::Alpha { alpha })
    }
}

fn check_steps(steps: usize, dt: f64) -> Result<(), CalibrationError> {
    let positive = dt.is_finite() && dt > 0.0;
    if steps > 0 && positive {
        Ok(())
    } else {
        Err(CalibrationError::NoSteps { dt })
    }
}

/// Per-step radii of a split-conformal calibration, as stored in a config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// Miscoverage level: each radius holds the later observation with probability at least
    /// `1 - alpha`.
    pub alpha: f64,
    /// Duration of one horizon step (s): radius `k` (from 0) is for `(k + 1) * dt` ahead.
    pub dt: f64,
    /// Radius per horizon step (m), from one step ahead.
    pub radii: Vec<f64>,
    /// Residuals each radius was calibrated on.
    pub samples: Vec<usize>,
}

impl Calibration {
    /// Calibrates on `residuals[k]`, the residuals `k + 1` steps of `dt` ahead, at
    /// miscoverage `alpha`.
    pub fn split(residuals: &[Vec<f64>], alpha: f64, dt: f64) -> Result<Self, CalibrationError> {
        check_alpha(alpha)?;
        check_steps(residuals.len(), dt)?;
        let radii = residuals
            .iter()
            .enumerate()
            .map(|(k, r)| conformal_quantile(r, alpha, k + 1))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            alpha,
            dt,
            radii,
            samples: residuals.iter().map(Vec::len).collect(),
        })
    }

    /// Checks a stored calibration: the level, the step and finite, non-negative radii.
    pub fn validate(&self) -> Result<(), CalibrationError> {
        check_alpha(self.alpha)?;
        check_steps(self.radii.len(), self.dt)?;
        match self.radii.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
            Some(k) => Err(CalibrationError::BadResidual {
                step: k + 1,
                value: self.radii[k],
            }),
            None => Ok(()),
        }
    }

    /// The radius `lookahead` seconds ahead: 0 now, linear between the steps, the last
    /// step's beyond it.
    pub fn radius_at(&self, lookahead: f64) -> f64 {
        let x = (lookahead / self.dt).max(0.0);
        let k = x.floor() as usize;
        let at = |k: usize| {
            if k == 0 {
                0.0
            } else {
                self.radii[(k - 1).min(self.radii.len() - 1)]
            }
        };
        let w = x - k as f64;
        (1.0 - w) * at(k) + w * at(k + 1)
    }

    /// The factor `sqrt(-2 ln alpha)` between a radius and the spread of the 2-D isotropic
    /// Gaussian whose disc of that radius holds `1 - alpha`.
    pub fn rayleigh_factor(&self) -> f64 {
        (-2.0 * self.alpha.ln()).sqrt()
    }

    /// The isotropic Gaussian spread per step, `r_k / sqrt(-2 ln alpha)` (m).
    pub fn isotropic_sigma(&self) -> Vec<f64> {
        let f = self.rayleigh_factor();
        self.radii.iter().map(|r| r / f).collect()
    }

    /// The share of `residuals[k]` within radius `k`, per step (NaN for a step without
    /// residuals; steps beyond the radii are not counted).
    pub fn coverage(&self, residuals: &[Vec<f64>]) -> Vec<f64> {
        self.hits(residuals).map(|(hit, n)| hit as f64 / n as f64).collect()
    }

    /// The share of every step's residuals within its step's radius, pooled over the steps.
    pub fn pooled_coverage(&self, residuals: &[Vec<f64>]) -> f64 {
        let (hit, n) = self.hits(residuals).fold((0, 0), |(h, n), (a, b)| (h + a, n + b));
        hit as f64 / n as f64
    }

    /// Per step: the residuals within the radius and all of them.
    fn hits<'a>(&'a self, residuals: &'a [Vec<f64>]) -> impl Iterator<Item = (usize, usize)> + 'a {
        (self.radii.iter().zip(residuals)).map(|(r, s)| (s.iter().filter(|e| *e <= r).count(), s.len()))
    }
}

/// Adaptive conformal inference (Gibbs & Candes, *Adaptive Conformal Inference Under
/// Distribution Shift*, NeurIPS 2021) for one horizon step, online: the radius is the
/// finite-sample quantile at level `alpha_t` of the last `window` residuals, and after each
/// new residual `alpha_t += gamma (alpha - err_t)` (`err_t` = 1 when the residual was outside
/// the radius). Whatever the residuals, the long-run miscoverage over `T` updates is within
/// `(max(alpha_1, 1 - alpha_1) + gamma) / (gamma T)` of `alpha` (their Proposition 4.1): the
/// radius follows a shift that a split-conformal table cannot.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveConformal {
    alpha: f64,
    gamma: f64,
    level: f64,
    window: usize,
    recent: std::collections::VecDeque<f64>,
}

impl AdaptiveConformal {
    /// Targets miscoverage `alpha` with step size `gamma` (> 0) over the last `window`
    /// residuals (at least 1), starting at level `alpha`.
    pub fn new(alpha: f64, gamma: f64, window: usize) -> Result<Self, CalibrationError> {
        check_alpha(alpha)?;
        if !(gamma.is_finite() && gamma > 0.0) || window == 0 {
            return Err(CalibrationError::Adaptive { gamma, window });
        }
        Ok(Self {
            alpha,
            gamma,
            level: alpha,
            window,
            recent: std::collections::VecDeque::with_capacity(window),
        })
    }

    /// The current level `alpha_t`.
    pub fn level(&self) -> f64 {
        self.level
    }

    /// The current radius: infinite at a level of 0 or less or with too few residuals, 0 at a
    /// level of 1 or more.
    pub fn radius(&self) -> f64 {
        if self.level >= 1.0 {
            return 0.0;
        }
        let scores: Vec<f64> = self.recent.iter().copied().collect();
        let level = self.level.max(f64::MIN_POSITIVE);
        conformal_quantile(&scores, level, 1).unwrap_or(f64::INFINITY)
    }

    /// Scores the radius against a new `residual`, updates the level and keeps the residual;
    /// returns whether it was covered.
    pub fn update(&mut self, residual: f64) -> bool {
        let covered = residual <= self.radius();
        self.level += self.gamma * (self.alpha - if covered { 0.0 } else { 1.0 });
        if self.recent.len() == self.window {
            self.recent.pop_front();
        }
        self.recent.push_back(residual);
        covered
    }
}

/// Pairs each prediction `k` steps ahead with the later observation of the same agent and
/// keeps the distance between them per step: the residuals a [`Calibration`] is made of.
#[derive(Debug, Clone, Default)]
pub struct ResidualLog {
    /// Predictions waiting for their observations: `(step made, agent id)` to positions at
    /// the next steps.
    pending: HashMap<(usize, usize), Vec<[f32; 2]>>,
    residuals: Vec<Vec<f64>>,
}

impl ResidualLog {
    /// A log of `horizon` steps.
    pub fn new(horizon: usize) -> Self {
        Self {
            pending: HashMap::new(),
            residuals: vec![Vec::new(); horizon],
        }
    }

    /// Agent `id`'s predicted positions at steps `step + 1 ..` (at most the horizon's).
    pub fn predicted(&mut self, step: usize, id: usize, positions: &[[f32; 2]]) {
        let kept = positions.len().min(self.residuals.len());
        self.pending.insert((step, id), positions[..kept].to_vec());
    }

    /// Agent `id` observed at `position` at step `step`: every earlier prediction of it for
    /// this step gives a residual.
    pub fn observed(&mut self, step: usize, id: usize, position: [f32; 2]) {
        for (k, out) in self.residuals.iter_mut().enumerate() {
            let Some(made) = step.checked_sub(k + 1) else { break };
            if let Some(p) = self.pending.get(&(made, id)).and_then(|p| p.get(k)) {
                out.push(f64::from(p[0] - position[0]).hypot(f64::from(p[1] - position[1])));
            }
        }
        // Predictions made `horizon` steps ago may still meet other agents' observations now.
        let horizon = self.residuals.len();
        self.pending.retain(|&(made, _), _| made + horizon >= step);
    }

    /// The residuals per step (index 0: one step ahead).
    pub fn residuals(&self) -> &[Vec<f64>] {
        &self.residuals
    }

    /// Appends `other`'s residuals (same horizon) to this log's.
    pub fn extend(&mut self, other: &Self) {
        for (mine, theirs) in self.residuals.iter_mut().zip(&other.residuals) {
            mine.extend_from_slice(theirs);
        }
    }
}

/// A predictor whose predictions carry a calibrated spread: after the wrapped predictor fills
/// them, [`Predictor::predict_all`] sets [`AgentPredictions::spread`] at every prediction time
/// to [`Calibration::isotropic_sigma`] there, the look-ahead counted from the latest
/// observation of the tracks.
#[derive(Debug)]
pub struct Calibrated<P> {
    /// The wrapped predictor.
    pub predictor: P,
    /// Its calibration.
    pub calibration: Calibration,
}

impl<P: Predictor> Calibrated<P> {
    /// The spread (m) `lookahead` seconds ahead: the calibrated radius over
    /// [`Calibration::rayleigh_factor`].
    pub fn spread_at(&self, lookahead: f64) -> f64 {
        self.calibration.radius_at(lookahead) / self.calibration.rayleigh_factor()
    }
}

impl<P: Predictor> Predictor for Calibrated<P> {
    fn name(&self) -> &str {
        self.predictor.name()
    }

    fn predict(&self, track: &Track<'_>, times: &[f32], out: &mut [mppi::AgentState]) -> Result<(), PredictError> {
        self.predictor.predict(track, times, out)
    }

    fn predict_all(&self, tracks: &[Track<'_>], agents: &mut AgentPredictions) -> Result<(), PredictError> {
        self.predictor.predict_all(tracks, agents)?;
        let latest = tracks
            .iter()
            .filter_map(|t| t.times.last())
            .fold(f32::NEG_INFINITY, |a, &b| a.max(b));
        if latest.is_finite() {
            agents.set_spread_with(|_, t| self.spread_at(f64::from(t - latest)) as f32);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ConstantVelocity;
    use mppi::AgentState;
    use mppi::sampling::NoiseKey;

    /// `n` norms of 2-D standard normal errors times `sigma` (Rayleigh), from `seed`.
    fn rayleigh(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
        let key = NoiseKey::new(seed, 0);
        (0..n as u32)
            .map(|i| {
                let (x, y) = key.normal_pair(i);
                sigma * f64::from(x).hypot(f64::from(y))
            })
            .collect()
    }

    /// `n` absolute values of Laplace(0, b) errors (exponential with mean b): `z1 z2 + z3 z4`
    /// of standard normals is Laplace(0, 1).
    fn abs_laplace(n: usize, b: f64, seed: u64) -> Vec<f64> {
        let key = NoiseKey::new(seed, 1);
        (0..n as u32)
            .map(|i| {
                let ((a, c), (d, e)) = (key.normal_pair(2 * i), key.normal_pair(2 * i + 1));
                b * (f64::from(a) * f64::from(c) + f64::from(d) * f64::from(e)).abs()
            })
            .collect()
    }

    /// Four binomial standard deviations of a share `p` estimated from `m` samples, widened by
    /// the spread of the calibration's own coverage (`n` calibration samples).
    fn tolerance(p: f64, n: usize, m: usize) -> f64 {
        4.0 * (p * (1.0 - p) * (1.0 / n as f64 + 1.0 / m as f64)).sqrt()
    }

    #[test]
    fn radius_covers_one_minus_alpha_of_fresh_gaussian_and_laplace_errors() {
        let (n, m) = (2000, 20000);
        for alpha in [0.05, 0.1, 0.2] {
            let calibration = vec![rayleigh(n, 0.3, 1), abs_laplace(n, 0.2, 2)];
            let fresh = vec![rayleigh(m, 0.3, 3), abs_laplace(m, 0.2, 4)];
            let c = Calibration::split(&calibration, alpha, 0.1).unwrap();
            let coverage = c.coverage(&fresh);
            assert!((c.pooled_coverage(&fresh) - (coverage[0] + coverage[1]) / 2.0).abs() < 1e-12);
            let tol = tolerance(1.0 - alpha, n, m);
            for (k, got) in coverage.iter().enumerate() {
                assert!(
                    (got - (1.0 - alpha)).abs() < tol,
                    "alpha {alpha} step {k}: {got} (tol {tol})"
                );
            }
            // Against the known distributions: the true share within each radius.
            let (r, l) = (c.radii[0], c.radii[1]);
            let truth = [1.0 - (-r * r / (2.0 * 0.09)).exp(), 1.0 - (-l / 0.2).exp()];
            let tol = tolerance(1.0 - alpha, n, usize::MAX);
            for (k, t) in truth.iter().enumerate() {
                assert!(
                    (t - (1.0 - alpha)).abs() < tol,
                    "alpha {alpha} step {k}: {t} (tol {tol})"
                );
            }
            // A Gaussian's spread is recovered from its radius.
            assert!(
                (c.isotropic_sigma()[0] / 0.3 - 1.0).abs() < 0.06,
                "{:?}",
                c.isotropic_sigma()
            );
        }
    }

    #[test]
    fn coverage_averaged_over_small_calibration_sets_is_the_finite_sample_rank() {
        // n = 14, alpha = 0.1: rank ceil(15 * 0.9) = 14, expected coverage 14 / 15 = 0.933;
        // the plain n (1 - alpha) rank 13 would give 0.867.
        let (n, repeats) = (14, 4000);
        let mut covered = 0;
        for r in 0..repeats {
            let data = rayleigh(n + 1, 1.0, 100 + r);
            let c = Calibration::split(&[data[..n].to_vec()], 0.1, 0.1).unwrap();
            covered += usize::from(data[n] <= c.radii[0]);
        }
        let share = covered as f64 / repeats as f64;
        let p = 14.0 / 15.0;
        let tol = 4.0 * (p * (1.0 - p) / repeats as f64).sqrt();
        assert!((share - p).abs() < tol, "{share} vs {p} (tol {tol})");
    }

    #[test]
    fn adaptive_inference_keeps_its_level_through_a_shift_that_breaks_a_fixed_table() {
        // The error's spread triples halfway.
        let (alpha, gamma, half) = (0.1, 0.02, 3000);
        let mut stream = rayleigh(half, 0.2, 7);
        stream.extend(rayleigh(half, 0.6, 8));
        let fixed = Calibration::split(&[rayleigh(1000, 0.2, 9)], alpha, 0.1).unwrap();
        let late = fixed.coverage(&[stream[half..].to_vec()])[0];
        assert!(late < 0.5, "a table of the first regime covers {late} of the second");
        let mut aci = AdaptiveConformal::new(alpha, gamma, 200).unwrap();
        let missed = stream.iter().filter(|&&r| !aci.update(r)).count();
        let t = stream.len() as f64;
        let bound = (0.9f64.max(0.1) + gamma) / (gamma * t);
        let rate = missed as f64 / t;
        assert!((rate - alpha).abs() <= bound, "miscoverage {rate}, bound {bound}");
        // The second regime's own miscoverage is near the target too (not part of the bound).
        let mut again = AdaptiveConformal::new(alpha, gamma, 200).unwrap();
        let late_missed = (stream.iter().enumerate())
            .filter(|(i, r)| !again.update(**r) && *i >= 2 * half - 2000)
            .count();
        assert!((late_missed as f64 / 2000.0 - alpha).abs() < 0.04, "{late_missed}");
        let bad = CalibrationError::Adaptive { gamma: 0.0, window: 10 };
        assert_eq!(AdaptiveConformal::new(alpha, 0.0, 10), Err(bad));
        assert!(AdaptiveConformal::new(alpha, 0.1, 0).is_err() && AdaptiveConformal::new(1.0, 0.1, 10).is_err());
    }

    #[test]
    fn quantile_index_by_hand() {
        // ceil((n + 1)(1 - alpha)).
        assert_eq!(quantile_index(8, 0.1), None); // ceil(8.1) = 9: the 9th of 8
        assert_eq!(quantile_index(9, 0.1), Some(9)); // exactly 9
        assert_eq!(quantile_index(19, 0.1), Some(18));
        assert_eq!(quantile_index(4, 0.5), Some(3)); // ceil(2.5)
        assert_eq!(quantile_index(3, 0.5), Some(2)); // exactly 2
        assert_eq!(quantile_index(14, 0.1), Some(14)); // ceil(13.5)
        assert_eq!(quantile_index(1, 0.9), Some(1)); // ceil(0.2)
        let r = [0.5, 0.1, 0.4, 0.2, 0.3];
        // n = 5, alpha = 0.4: ceil(6 * 0.6) = 4: the 4th smallest, 0.4.
        assert_eq!(conformal_quantile(&r, 0.4, 1), Ok(0.4));
        assert_eq!(conformal_quantile(&r, 0.2, 1), Ok(0.5)); // ceil(4.8) = 5
    }

    #[test]
    fn bad_inputs_are_errors() {
        let r = vec![vec![0.1; 50]];
        for alpha in [0.0, 1.0, -0.1, 1.5, f64::NAN] {
            assert!(matches!(
                Calibration::split(&r, alpha, 0.1),
                Err(CalibrationError::Alpha { .. })
            ));
        }
        assert_eq!(
            Calibration::split(&[], 0.1, 0.1),
            Err(CalibrationError::NoSteps { dt: 0.1 })
        );
        assert_eq!(
            Calibration::split(&r, 0.1, 0.0),
            Err(CalibrationError::NoSteps { dt: 0.0 })
        );
        let short = vec![vec![0.1; 50], vec![0.1; 5]];
        assert_eq!(
            Calibration::split(&short, 0.1, 0.1),
            Err(CalibrationError::TooFewSamples {
                step: 2,
                samples: 5,
                needed: 9
            })
        );
        let empty = vec![vec![0.1; 50], vec![]];
        assert!(matches!(
            Calibration::split(&empty, 0.1, 0.1),
            Err(CalibrationError::TooFewSamples {
                step: 2,
                samples: 0,
                ..
            })
        ));
        assert!(matches!(
            conformal_quantile(&[0.1, -1.0], 0.5, 3),
            Err(CalibrationError::BadResidual { step: 3, .. })
        ));
        let mut stored = Calibration::split(&r, 0.1, 0.1).unwrap();
        assert_eq!(stored.validate(), Ok(()));
        stored.radii[0] = f64::INFINITY;
        assert!(matches!(
            stored.validate(),
            Err(CalibrationError::BadResidual { step: 1, .. })
        ));
    }

    #[test]
    fn log_pairs_predictions_with_later_observations() {
        let mut log = ResidualLog::new(2);
        log.predicted(0, 7, &[[1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]);
        log.predicted(1, 7, &[[2.5, 0.0], [3.5, 0.0]]);
        log.predicted(1, 8, &[[0.0, 0.0], [0.0, 0.0]]);
        log.observed(1, 7, [1.0, 1.0]); // 1 ahead of step 0: 1
        log.observed(2, 7, [2.0, 3.0]); // 2 ahead of 0: 3; 1 ahead of 1: hypot(0.5, 3)
        log.observed(3, 7, [3.5, 0.0]); // 2 ahead of 1: 0; step 0's 3rd point is past the horizon
        log.observed(3, 8, [0.0, 1.0]); // 2 ahead of 1, another agent at the same step: 1
        log.observed(4, 7, [9.0, 9.0]); // nothing made 1 or 2 steps before
        assert_eq!(log.residuals()[0], [1.0, 0.5f64.hypot(3.0)]);
        assert_eq!(log.residuals()[1], [3.0, 0.0, 1.0]);
        let mut all = ResidualLog::new(2);
        all.extend(&log);
        all.extend(&log);
        assert_eq!(all.residuals()[1].len(), 6);
    }

    #[test]
    fn calibrated_predictions_carry_the_spread_per_time() {
        let c = Calibration {
            alpha: 0.1,
            dt: 0.5,
            radii: vec![1.0, 3.0],
            samples: vec![100, 100],
        };
        assert_eq!(c.radius_at(0.25), 0.5);
        assert_eq!(c.radius_at(0.75), 2.0);
        assert_eq!(c.radius_at(5.0), 3.0);
        let calibrated = Calibrated {
            predictor: ConstantVelocity::default(),
            calibration: c,
        };
        let track = Track {
            id: 0,
            times: &[0.0, 1.0],
            positions: &[[0.0, 0.0], [1.0, 0.0]],
        };
        let mut agents = AgentPredictions::new();
        agents.reset(&[1.5, 2.0], &[AgentState::default()]);
        calibrated.predict_all(&[track], &mut agents).unwrap();
        let f = (-2.0 * 0.1f64.ln()).sqrt();
        let hand = [(1.0 / f) as f32, (3.0 / f) as f32];
        assert_eq!(agents.spread(), Some(&hand[..]));
        assert_eq!(agents.at(0, 1).position, [2.0, 0.0]);
    }
}
