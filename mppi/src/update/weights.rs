//! Softmin weights of the rollouts, their effective sample size, and the adaptive temperature.

use crate::config::AdaptiveTemperature;
use crate::error::SolveError;

/// Weights below `exp(-WEIGHT_CUTOFF)` of the best are set to exactly zero: they change the
/// update by less than K * 1e-13 relative (below f32 resolution) and would otherwise put the
/// weighted sums on denormals and regenerate noise for nothing.
pub const WEIGHT_CUTOFF: f32 = 30.0;

/// Summary of one solve's weights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightStats {
    /// Index of the lowest finite cost.
    pub best: usize,
    /// Lowest finite cost.
    pub min: f32,
    /// Mean finite cost.
    pub mean: f32,
    /// Effective sample size.
    pub ess: f32,
    /// Number of non-finite costs.
    pub non_finite: usize,
    /// Temperature used.
    pub temperature: f32,
}

/// `weights[k] = exp(-(costs[k] - min) * inv)`, or 0 for a non-finite cost or one beyond the
/// cutoff. The slices come in as arguments, which tells the compiler they do not alias: captured
/// by the closure given to `vectorized` they might, and the loop stays scalar.
#[inline(always)]
fn fill_raw_weights(costs: &[f32], min: f32, inv: f32, weights: &mut [f32]) {
    for (w, &c) in weights.iter_mut().zip(costs) {
        // The best cost gets exp(0) even where 1 / temperature overflows (0 * inf is NaN).
        let arg = if c == min { 0.0 } else { (c - min) * inv };
        *w = if c.is_finite() && arg <= WEIGHT_CUTOFF {
            crate::math::exp(-arg)
        } else {
            0.0
        };
    }
}

/// Unnormalised weights `exp(-(S - min) / lambda)` (0 for non-finite costs and below the
/// cutoff); returns their sum and sum of squares.
fn raw_weights(costs: &[f32], min: f32, temperature: f32, weights: &mut [f32]) -> (f64, f64) {
    let inv = 1.0 / temperature;
    crate::math::vectorized(
        #[inline(always)]
        || fill_raw_weights(costs, min, inv, weights),
    );
    weights.iter().fold((0.0, 0.0), |(s, q), &w| {
        (s + f64::from(w), q + f64::from(w) * f64::from(w))
    })
}

/// The temperature in `[a.min, a.max]` whose effective sample size is nearest
/// `a.target_ess * K`: bisection on `ln lambda` (the ESS grows monotonically with lambda).
fn adapt(costs: &[f32], min: f32, a: AdaptiveTemperature, weights: &mut [f32]) -> f32 {
    let target = f64::from(a.target_ess) * costs.len() as f64;
    let ess = |lambda: f32, weights: &mut [f32]| {
        let (s, q) = raw_weights(costs, min, lambda, weights);
        s * s / q
    };
    let (mut lo, mut hi) = (a.min.ln(), a.max.ln());
    if ess(a.max, weights) <= target {
        return a.max;
    }
    if ess(a.min, weights) >= target {
        return a.min;
    }
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if ess(mid.exp(), weights) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi)).exp()
}

/// Normalised softmin weights `exp(-(S - min S) / lambda)`; non-finite costs get weight 0.
/// With `adaptive`, lambda is chosen for the target effective sample size instead of
/// `temperature`. All reductions run in index order (deterministic).
pub fn weigh(
    costs: &[f32],
    temperature: f32,
    adaptive: Option<AdaptiveTemperature>,
    weights: &mut [f32],
) -> Result<WeightStats, SolveError> {
    let mut best = usize::MAX;
    let mut min = f32::INFINITY;
    let mut sum = 0.0f64;
    let mut non_finite = 0;
    for (k, &c) in costs.iter().enumerate() {
        if !c.is_finite() {
            non_finite += 1;
        } else {
            sum += f64::from(c);
            if c < min || best == usize::MAX {
                min = c;
                best = k;
            }
        }
    }
    if best == usize::MAX {
        weights.fill(0.0);
        return Err(SolveError::AllNonFinite { samples: costs.len() });
    }
    let temperature = adaptive.map_or(temperature, |a| adapt(costs, min, a, weights));
    let (total, _) = raw_weights(costs, min, temperature, weights);
    let mut sum_sq = 0.0f64;
    for w in weights.iter_mut() {
        let normalised = f64::from(*w) / total;
        sum_sq += normalised * normalised;
        *w = normalised as f32;
    }
    Ok(WeightStats {
        best,
        min,
        mean: (sum / (costs.len() - non_finite) as f64) as f32,
        ess: (1.0 / sum_sq) as f32,
        non_finite,
        temperature,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_a_distribution_even_with_bad_costs() {
        let costs = [3.0, f32::NAN, 1.0, f32::INFINITY, 2.0, f32::NEG_INFINITY, 1.0e9];
        let mut w = [0.0; 7];
        let s = weigh(&costs, 1.0, None, &mut w).unwrap();
        assert_eq!(s.non_finite, 3);
        assert_eq!(s.best, 2);
        assert_eq!(s.min, 1.0);
        assert!(w.iter().all(|w| w.is_finite() && *w >= 0.0));
        assert!((w.iter().map(|&w| w as f64).sum::<f64>() - 1.0).abs() < 1e-6);
        assert_eq!([w[1], w[3], w[5], w[6]], [0.0; 4]);
        // Hand-computed: exp(-2), exp(0), exp(-1) normalised.
        let z = (-2f64).exp() + 1.0 + (-1f64).exp();
        assert!((w[0] as f64 - (-2f64).exp() / z).abs() < 1e-6);
        assert!((w[2] as f64 - 1.0 / z).abs() < 1e-6);
        let ess = 1.0 / (((-2f64).exp() / z).powi(2) + (1.0 / z).powi(2) + ((-1f64).exp() / z).powi(2));
        assert!((s.ess as f64 - ess).abs() < 1e-4);
    }

    #[test]
    fn all_non_finite_is_an_error() {
        let mut w = [0.0; 2];
        assert_eq!(
            weigh(&[f32::NAN, f32::INFINITY], 1.0, None, &mut w).unwrap_err(),
            SolveError::AllNonFinite { samples: 2 }
        );
    }

    #[test]
    fn equal_costs_give_uniform_weights() {
        let mut w = [0.0; 4];
        let s = weigh(&[5.0; 4], 10.0, None, &mut w).unwrap();
        assert_eq!(w, [0.25; 4]);
        assert!((s.ess - 4.0).abs() < 1e-5);
    }

    #[test]
    fn adaptive_temperature_hits_its_effective_sample_size() {
        let costs: Vec<f32> = (0..512).map(|k| ((k * 7919) % 512) as f32 * 37.0 + 1e5).collect();
        let mut w = vec![0.0; 512];
        for target in [0.01f32, 0.1, 0.5] {
            let a = AdaptiveTemperature {
                target_ess: target,
                min: 1e-3,
                max: 1e9,
            };
            let s = weigh(&costs, 1.0, Some(a), &mut w).unwrap();
            let want = target * 512.0;
            assert!(
                (s.ess - want).abs() < 0.01 * want + 0.05,
                "target {want}, got {} at lambda {}",
                s.ess,
                s.temperature
            );
        }
        // Out of reach: the bound is returned.
        let a = AdaptiveTemperature {
            target_ess: 0.5,
            min: 1e-3,
            max: 1e-2,
        };
        assert_eq!(weigh(&costs, 1.0, Some(a), &mut w).unwrap().temperature, 1e-2);
    }
}
