//! The nominal on knots (config `noise_knots.nominal = true`): the nominal is a spline through
//! the same `N` knots as the noise, with the same interpolation ([`crate::sampling`]), as in the
//! spline planners of hydrax and mujoco_mpc.

use crate::error::ConfigError;
use crate::math::linalg::{cholesky, inverse_from_cholesky};
use crate::sampling::{Interpolation, NoiseKnots, StepWeights};

/// The interpolation `W` of a nominal on knots (the noise's step weights), its least-squares
/// projection and its shift, built once (the projection in f64).
#[derive(Debug, Clone, PartialEq)]
pub struct SplineNominal {
    count: usize,
    /// `W`, sparse: per step its interpolation terms.
    interpolation: Vec<StepWeights>,
    /// `P = (W^T W)^-1 W^T`, `N x T` row-major.
    projection: Vec<f64>,
    /// `S`, sparse: per knot the terms of the spline one step after it.
    shift: Vec<StepWeights>,
}

impl SplineNominal {
    /// The spline of `knots` over `horizon` steps (`knots.check(horizon)` passed); fails,
    /// naming `noise_knots.count`, where the steps do not determine the knots (`W^T W` not
    /// positive definite).
    pub fn new(knots: NoiseKnots, horizon: usize) -> Result<Self, ConfigError> {
        let n = knots.count;
        let interpolation = knots.weights(horizon);
        let mut gram = vec![0.0f64; n * n];
        for row in &interpolation {
            for &(a, wa) in row {
                for &(b, wb) in row {
                    gram[a as usize * n + b as usize] += f64::from(wa) * f64::from(wb);
                }
            }
        }
        let factor = cholesky(&gram, n).ok_or_else(|| {
            ConfigError::invalid(
                "noise_knots.count",
                n,
                "the steps do not determine the knots (W^T W is not positive definite)",
            )
        })?;
        let inverse = inverse_from_cholesky(&factor, n);
        // Column t of P is (W^T W)^-1 times row t of W.
        let mut projection = vec![0.0f64; n * horizon];
        for (t, row) in interpolation.iter().enumerate() {
            for &(m, w) in row {
                for j in 0..n {
                    projection[j * horizon + t] += inverse[j * n + m as usize] * f64::from(w);
                }
            }
        }
        let end = (horizon - 1) as f64;
        let shift = (0..n)
            .map(|j| match knots.interpolation {
                Interpolation::ZeroOrderHold => hold_shift(&knots, j, horizon),
                _ => knots.weights_at((knots.position(j, horizon) + 1.0).min(end), horizon),
            })
            .collect();
        Ok(Self {
            count: n,
            interpolation,
            projection,
            shift,
        })
    }

    /// The number of knots N.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The least-squares knots of the per-step `nominal` (time-major, `T x channels`) into
    /// `knots` (time-major, `N x channels`).
    pub fn project(&self, nominal: &[f32], knots: &mut [f32]) {
        let horizon = self.interpolation.len();
        let nu = nominal.len() / horizon;
        for (j, row) in self.projection.chunks_exact(horizon).enumerate() {
            for ch in 0..nu {
                let steps = nominal.iter().skip(ch).step_by(nu);
                knots[j * nu + ch] = row.iter().zip(steps).map(|(p, &u)| p * f64::from(u)).sum::<f64>() as f32;
            }
        }
    }

    /// The spline's values at every step, `W knots`, into `nominal` (both time-major).
    pub fn expand(&self, knots: &[f32], nominal: &mut [f32]) {
        apply(&self.interpolation, knots, nominal);
    }

    /// The warm-start shift `knots = S knots` in place; `scratch` has the knots' length.
    pub fn shift(&self, knots: &mut [f32], scratch: &mut [f32]) {
        apply(&self.shift, knots, scratch);
        knots.copy_from_slice(scratch);
    }
}

/// Zero-order hold's shift of knot `j` of `knots` over `horizon` steps: the mean of the
/// one-step-shifted steps of its hold, `((L - 1) k_j + k_(j+1)) / L` for a hold of `L` steps
/// (the last hold keeps its knot, as the per-step shift holds the last control).
fn hold_shift(knots: &NoiseKnots, j: usize, horizon: usize) -> StepWeights {
    if j + 1 == knots.count {
        return [(j as u32, 1.0), (0, 0.0), (0, 0.0), (0, 0.0)];
    }
    // Hold j runs from knot j's position to knot j + 1's.
    let len = (knots.position(j + 1, horizon) - knots.position(j, horizon)) as f32;
    [
        (j as u32, (len - 1.0) / len),
        (j as u32 + 1, 1.0 / len),
        (0, 0.0),
        (0, 0.0),
    ]
}

/// `out = M knots` for the sparse rows `M`, per channel, summed in f64.
fn apply(rows: &[StepWeights], knots: &[f32], out: &mut [f32]) {
    let nu = out.len() / rows.len();
    for (row, values) in rows.iter().zip(out.chunks_exact_mut(nu)) {
        for (ch, v) in values.iter_mut().enumerate() {
            let at = |j: u32| f64::from(knots[j as usize * nu + ch]);
            *v = row.iter().map(|&(j, w)| f64::from(w) * at(j)).sum::<f64>() as f32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Interpolation;

    const SCHEMES: [Interpolation; 3] = [
        Interpolation::ZeroOrderHold,
        Interpolation::Linear,
        Interpolation::CatmullRom,
    ];

    fn spline(count: usize, interpolation: Interpolation, horizon: usize) -> SplineNominal {
        let knots = NoiseKnots {
            count,
            interpolation,
            nominal: true,
        };
        SplineNominal::new(knots, horizon).unwrap()
    }

    /// `len` pseudo-random values in [-1, 1).
    fn values(len: usize, seed: u64) -> Vec<f32> {
        let mut state = seed;
        (0..len)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((state >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
            })
            .collect()
    }

    #[test]
    fn projection_recovers_the_knots_of_a_spline() {
        let nu = 2;
        for scheme in SCHEMES {
            for (n, horizon) in [(2, 10), (5, 40), (8, 8), (6, 25)] {
                let s = spline(n, scheme, horizon);
                let knots = values(n * nu, (n * horizon) as u64);
                let mut nominal = vec![0.0; horizon * nu];
                s.expand(&knots, &mut nominal);
                let mut back = vec![0.0; n * nu];
                s.project(&nominal, &mut back);
                for (a, b) in knots.iter().zip(&back) {
                    assert!((a - b).abs() < 1e-5, "{scheme:?} {n}/{horizon}: {knots:?} vs {back:?}");
                }
            }
        }
    }

    #[test]
    fn projection_is_the_least_squares_fit() {
        // Linear on 2 knots over 3 steps: W = [[1, 0], [1/2, 1/2], [0, 1]]; for u = (0, 1, 0)
        // the normal equations give k = (1/3, 1/3) (hand-computed).
        let s = spline(2, Interpolation::Linear, 3);
        let mut knots = [0.0; 2];
        s.project(&[0.0, 1.0, 0.0], &mut knots);
        for k in knots {
            assert!((k - 1.0 / 3.0).abs() < 1e-7, "{knots:?}");
        }
    }

    #[test]
    fn linear_shift_resamples_one_step_later_by_hand() {
        // 3 knots over 5 steps sit at steps 0, 2, 4: one step later is halfway to the next
        // knot, and the last is held. Two channels, time-major.
        let s = spline(3, Interpolation::Linear, 5);
        let mut knots = [1.0, 0.0, 3.0, -4.0, 2.0, 4.0];
        s.shift(&mut knots, &mut [0.0; 6]);
        assert_eq!(knots, [2.0, -2.0, 2.5, 0.0, 2.0, 4.0]);
    }

    #[test]
    fn shift_advances_polynomials_the_scheme_reproduces() {
        let (n, horizon) = (6, 26);
        let line = |t: f64| 1.5 + 0.25 * t;
        let quadratic = |t: f64| 1.0 + 0.1 * t - 0.01 * t * t;
        let cases: [(Interpolation, &dyn Fn(f64) -> f64); 3] = [
            (Interpolation::Linear, &line),
            (Interpolation::CatmullRom, &line),
            (Interpolation::CatmullRom, &quadratic),
        ];
        for (scheme, p) in cases {
            let k = NoiseKnots {
                count: n,
                interpolation: scheme,
                nominal: true,
            };
            let s = SplineNominal::new(k, horizon).unwrap();
            let tau: Vec<f64> = (0..n).map(|j| k.position(j, horizon)).collect();
            let mut knots: Vec<f32> = tau.iter().map(|&t| p(t) as f32).collect();
            s.shift(&mut knots, &mut vec![0.0; n]);
            // Catmull-Rom's repeated end knots bend its first and last segments.
            let exact = if scheme == Interpolation::Linear {
                0..n - 1
            } else {
                1..n - 2
            };
            for j in exact {
                let want = p(tau[j] + 1.0);
                assert!(
                    (f64::from(knots[j]) - want).abs() < 1e-5,
                    "{scheme:?} knot {j}: {}",
                    knots[j]
                );
            }
            assert_eq!(knots[n - 1], p(tau[n - 1]) as f32, "{scheme:?}: the end is held");
        }
    }

    #[test]
    fn zero_order_hold_shifts_each_hold_to_its_shifted_mean() {
        // 3 knots over 4 steps hold steps [0, 1], [2], [3]. Shifted, the steps are
        // (1, 2, 3, 3): hold 0's mean is 1.5, hold 1 takes knot 2, the last is kept.
        let s = spline(3, Interpolation::ZeroOrderHold, 4);
        let mut knots = [1.0, 2.0, 3.0];
        s.shift(&mut knots, &mut [0.0; 3]);
        assert_eq!(knots, [1.5, 3.0, 3.0]);
        // 2 knots over 8 steps, holds of 4: knot 0 becomes (3 * 1 + 5) / 4.
        let s = spline(2, Interpolation::ZeroOrderHold, 8);
        let mut knots = [1.0, 5.0];
        s.shift(&mut knots, &mut [0.0; 2]);
        assert_eq!(knots, [2.0, 5.0]);
    }

    #[test]
    fn zero_order_hold_shift_is_the_least_squares_fit_of_the_shifted_steps() {
        let (n, t) = (5, 23);
        let s = spline(n, Interpolation::ZeroOrderHold, t);
        let knots: Vec<f32> = (0..n).map(|j| (j * j) as f32 - 2.0).collect();
        let mut steps = vec![0.0; t];
        s.expand(&knots, &mut steps);
        steps.copy_within(1.., 0);
        let mut fitted = vec![0.0; n];
        s.project(&steps, &mut fitted);
        let mut shifted = knots.clone();
        s.shift(&mut shifted, &mut vec![0.0; n]);
        for (a, b) in shifted.iter().zip(&fitted) {
            assert!((a - b).abs() < 1e-5, "{shifted:?} vs {fitted:?}");
        }
    }
}
