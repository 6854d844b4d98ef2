//! Noise on knots: each rollout's raw draws live on `N` knots spread over the horizon and are
//! interpolated to the `T` control steps, so every sample is a smooth (or piecewise-constant)
//! curve. By default the nominal stays per step, so the warm-start shift, Savitzky-Golay
//! smoothing and the update keep their per-step meaning; with `nominal = true` it is a spline
//! through the same knots too (each iteration's per-step update projected onto them, the shift
//! the spline re-sampled one step later: see [`crate::sampling`]). Either way the
//! interpolated draws go through the channel factor, the AR(1) filter (per step), the spread,
//! and clipping after interpolation (so a cubic's overshoot is clipped), and the control cost
//! charges each step's clipped perturbation.

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, ensure};

/// How knots are interpolated to the control steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Piecewise constant.
    ZeroOrderHold,
    /// Piecewise linear.
    Linear,
    /// Uniform Catmull-Rom cubic.
    CatmullRom,
}

/// The noise's knots (config `noise_knots`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseKnots {
    /// Number of knots N, in [2, horizon].
    pub count: usize,
    /// The interpolation scheme.
    pub interpolation: Interpolation,
    /// The nominal is also a spline through the N knots (see [`crate::sampling`]);
    /// `false`: it stays per step.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub nominal: bool,
}

/// Up to four `(knot, weight)` terms of one step, summed in order.
pub type StepWeights = [(u32, f32); 4];

impl NoiseKnots {
    /// Checks the knot count against `horizon`, naming the field.
    pub fn check(&self, horizon: usize) -> Result<(), ConfigError> {
        ensure(
            self.count >= 2 && self.count <= horizon,
            "noise_knots.count",
            self.count,
            "must be in [2, horizon]",
        )
    }

    /// The interpolation weights of every step of `horizon`.
    pub fn weights(&self, horizon: usize) -> Vec<StepWeights> {
        (0..horizon).map(|t| self.weights_at(t as f64, horizon)).collect()
    }

    /// The interpolation weights at `position` (in steps, in `[0, horizon - 1]`): at a whole
    /// step `t`, exactly step `t`'s.
    pub fn weights_at(&self, position: f64, horizon: usize) -> StepWeights {
        let n = self.count;
        if self.interpolation == Interpolation::ZeroOrderHold {
            // At a whole step t, floor(t N / T) in f64 is the integer division: a quotient
            // short of an integer is short by at least 1 / T, far above the rounding.
            let knot = ((position * n as f64 / horizon as f64).floor() as usize).min(n - 1);
            return [(knot as u32, 1.0), (0, 0.0), (0, 0.0), (0, 0.0)];
        }
        let s = if horizon > 1 {
            position * (n - 1) as f64 / (horizon - 1) as f64
        } else {
            0.0
        };
        let i = (s.floor() as usize).min(n - 2);
        let u = s - i as f64;
        let knot = |j: isize| j.clamp(0, n as isize - 1) as u32;
        let i = i as isize;
        let w = |v: f64| v as f32;
        if self.interpolation == Interpolation::Linear {
            return [(knot(i), w(1.0 - u)), (knot(i + 1), w(u)), (0, 0.0), (0, 0.0)];
        }
        let (u2, u3) = (u * u, u * u * u);
        [
            (knot(i - 1), w((-u3 + 2.0 * u2 - u) / 2.0)),
            (knot(i), w((3.0 * u3 - 5.0 * u2 + 2.0) / 2.0)),
            (knot(i + 1), w((-3.0 * u3 + 4.0 * u2 + u) / 2.0)),
            (knot(i + 2), w((u3 - u2) / 2.0)),
        ]
    }

    /// Knot `j`'s position in steps: `j (T - 1) / (N - 1)` for linear and Catmull-Rom, the
    /// first step of its hold (the smallest `t` with `floor(t N / T) = j`) for zero-order hold.
    pub fn position(&self, j: usize, horizon: usize) -> f64 {
        match self.interpolation {
            Interpolation::ZeroOrderHold => (j * horizon).div_ceil(self.count) as f64,
            _ => j as f64 * (horizon - 1) as f64 / (self.count - 1) as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knots(count: usize, interpolation: Interpolation) -> NoiseKnots {
        NoiseKnots {
            count,
            interpolation,
            nominal: false,
        }
    }

    /// The interpolation of `p` sampled at the knots, at every step of `horizon`.
    fn interpolate(k: NoiseKnots, horizon: usize, p: impl Fn(f64) -> f64) -> Vec<f64> {
        k.weights(horizon)
            .iter()
            .map(|terms| terms.iter().map(|&(j, w)| f64::from(w) * p(f64::from(j))).sum())
            .collect()
    }

    #[test]
    fn each_scheme_reproduces_the_polynomials_it_claims() {
        let (n, horizon) = (6, 26);
        let position = |t: usize| t as f64 * (n - 1) as f64 / (horizon - 1) as f64;
        let constant = |_: f64| 0.7;
        for scheme in [
            Interpolation::ZeroOrderHold,
            Interpolation::Linear,
            Interpolation::CatmullRom,
        ] {
            for v in interpolate(knots(n, scheme), horizon, constant) {
                assert!((v - 0.7).abs() < 1e-6, "{scheme:?}: {v}");
            }
        }
        let line = |x: f64| 0.3 - 0.8 * x;
        for scheme in [Interpolation::Linear, Interpolation::CatmullRom] {
            let got = interpolate(knots(n, scheme), horizon, line);
            // Catmull-Rom's repeated end knots bend its first and last segments.
            let interior = |t: usize| scheme == Interpolation::Linear || (1.0..4.0).contains(&position(t));
            for (t, v) in got.iter().enumerate().filter(|(t, _)| interior(*t)) {
                assert!((v - line(position(t))).abs() < 1e-5, "{scheme:?} step {t}: {v}");
            }
        }
        let quadratic = |x: f64| 1.0 + 0.5 * x - 0.25 * x * x;
        let cr = interpolate(knots(n, Interpolation::CatmullRom), horizon, quadratic);
        for (t, v) in cr
            .iter()
            .enumerate()
            .filter(|(t, _)| (1.0..4.0).contains(&position(*t)))
        {
            assert!((v - quadratic(position(t))).abs() < 1e-5, "step {t}: {v}");
        }
        // Not degree 3, and linear not degree 2: the claims are tight.
        let cubic = |x: f64| x * x * x;
        let off = |k, p: &dyn Fn(f64) -> f64| {
            let got = interpolate(knots(n, k), horizon, p);
            (0..horizon)
                .map(|t| (got[t] - p(position(t))).abs())
                .fold(0.0, f64::max)
        };
        assert!(off(Interpolation::CatmullRom, &cubic) > 0.01);
        assert!(off(Interpolation::Linear, &quadratic) > 0.01);
    }

    #[test]
    fn knots_are_hit_and_holds_are_equal() {
        let cr = knots(4, Interpolation::CatmullRom).weights(10);
        // Knot j at step 3 j: weight 1 on knot j alone.
        for (j, terms) in [(0, cr[0]), (1, cr[3]), (2, cr[6]), (3, cr[9])] {
            let on: f32 = terms.iter().filter(|t| t.0 == j).map(|t| t.1).sum();
            assert!((on - 1.0).abs() < 1e-6, "knot {j}: {terms:?}");
        }
        let zoh: Vec<u32> = knots(3, Interpolation::ZeroOrderHold)
            .weights(6)
            .iter()
            .map(|w| w[0].0)
            .collect();
        assert_eq!(zoh, [0, 0, 1, 1, 2, 2]);
    }

    #[test]
    fn each_knot_sits_at_its_position() {
        for scheme in [
            Interpolation::ZeroOrderHold,
            Interpolation::Linear,
            Interpolation::CatmullRom,
        ] {
            for (n, horizon) in [(2, 10), (5, 40), (8, 8), (6, 25)] {
                let k = knots(n, scheme);
                for j in 0..n {
                    let terms = k.weights_at(k.position(j, horizon), horizon);
                    let on: f32 = terms.iter().filter(|t| t.0 == j as u32).map(|t| t.1).sum();
                    assert!((on - 1.0).abs() < 1e-6, "{scheme:?} {n}/{horizon} knot {j}: {terms:?}");
                }
            }
        }
        // The hold's first step: knot 1 of 3 over 7 steps holds steps 3 and 4.
        assert_eq!(knots(3, Interpolation::ZeroOrderHold).position(1, 7), 3.0);
    }

    #[test]
    fn zero_order_hold_in_f64_is_the_integer_hold_at_whole_steps() {
        for horizon in 2..=64 {
            for n in 2..=horizon {
                let k = knots(n, Interpolation::ZeroOrderHold);
                for (t, terms) in k.weights(horizon).iter().enumerate() {
                    assert_eq!(terms[0], ((t * n / horizon) as u32, 1.0), "{n}/{horizon} step {t}");
                }
            }
        }
    }

    #[test]
    fn the_knot_count_is_checked_against_the_horizon() {
        let field = |count, horizon| {
            knots(count, Interpolation::Linear)
                .check(horizon)
                .unwrap_err()
                .field()
                .unwrap()
                .to_string()
        };
        assert_eq!(field(1, 10), "noise_knots.count");
        assert_eq!(field(11, 10), "noise_knots.count");
        assert!(knots(10, Interpolation::Linear).check(10).is_ok());
    }
}
