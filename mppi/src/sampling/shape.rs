//! The shape of the sampling noise: covariance across channels and correlation in time.

use crate::error::{ConfigError, ensure};
use crate::math::linalg::{cholesky, inverse_from_cholesky};
use crate::sampling::Draws;
use crate::sampling::{NoiseKey, NoiseLayout};

/// Largest control dimension (stack buffers in the rollout kernel).
pub const MAX_CHANNELS: usize = 16;

/// The noise transform of a controller, derived from its config once.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseShape {
    channels: usize,
    /// Lower Cholesky factor, row-major `channels x channels`.
    factor: Vec<f32>,
    /// Inverse covariance, row-major (for the control-cost term).
    precision: Vec<f32>,
    diagonal: bool,
    rho: f32,
    innovation: f32,
    /// Normal-log-normal and coloured draws (see [`crate::sampling`]).
    draws: Draws,
}

impl NoiseShape {
    /// The shape of noise with per-channel standard deviations `sigma`, or the full channel
    /// `covariance` when given (factorised here), and time correlation `rho`; errors name the
    /// config field at fault.
    pub fn new(sigma: &[f32], covariance: Option<&[Vec<f32>]>, rho: f32) -> Result<Self, ConfigError> {
        let nu = sigma.len();
        ensure(nu <= MAX_CHANNELS, "control_min", nu, "at most 16 control channels")?;
        ensure(
            rho.is_finite() && (0.0..1.0).contains(&rho),
            "noise_time_correlation",
            rho,
            "must be in [0, 1)",
        )?;
        let (factor, precision, diagonal) = match covariance {
            None => {
                let factor = (0..nu * nu)
                    .map(|i| if i / nu == i % nu { sigma[i / nu] } else { 0.0 })
                    .collect();
                let precision = (0..nu * nu)
                    .map(|i| {
                        if i / nu == i % nu && sigma[i / nu] > 0.0 {
                            1.0 / (sigma[i / nu] * sigma[i / nu])
                        } else {
                            0.0
                        }
                    })
                    .collect();
                (factor, precision, true)
            }
            Some(cov) => {
                let (factor, precision) = factorise(cov, nu)?;
                (factor, precision, false)
            }
        };
        Ok(Self {
            channels: nu,
            factor,
            precision,
            diagonal,
            rho,
            innovation: (1.0 - rho * rho).sqrt(),
            draws: Draws::default(),
        })
    }

    /// The same shape over `draws` instead of plain standard normals.
    pub fn with_draws(self, draws: Draws) -> Self {
        Self { draws, ..self }
    }

    /// The draw stage.
    pub fn draws(&self) -> &Draws {
        &self.draws
    }

    /// The raw draws of channels `channel` and `channel + 1` of `step` of `rollout`, before
    /// [`NoiseShape::shape`].
    #[inline(always)]
    pub fn draw_pair(&self, key: NoiseKey, layout: NoiseLayout, rollout: u32, step: u32, channel: u32) -> (f32, f32) {
        self.draws.pair(key, layout, rollout, step, channel)
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// The lower Cholesky factor `L`, row-major `channels x channels` (zeros above the
    /// diagonal), for a GPU twin of [`NoiseShape::shape`].
    pub fn factor(&self) -> &[f32] {
        &self.factor
    }

    /// The time correlation `rho` and the innovation scale `sqrt(1 - rho^2)`.
    pub fn time_correlation(&self) -> (f32, f32) {
        (self.rho, self.innovation)
    }

    /// True for uncorrelated channels and white normal noise in time (the vectorised fast path).
    pub fn is_white_diagonal(&self) -> bool {
        self.diagonal && self.rho == 0.0 && self.draws.is_plain()
    }

    /// Standard deviation of channel `ch` (the diagonal factor).
    pub fn sigma(&self, ch: usize) -> f32 {
        self.factor[ch * self.channels + ch]
    }

    /// Inverse covariance entry `(i, j)` (zero rows for channels without noise).
    pub fn precision(&self, i: usize, j: usize) -> f32 {
        self.precision[i * self.channels + j]
    }

    /// Turns standard normals `z` of step `t` into the noise `e` in place, carrying the AR(1)
    /// state `last_noise` (one rollout). Performs exactly the operations of
    /// [`NoiseShape::shape_columns`], in the same order, so the update's regeneration agrees
    /// with the rollout kernel bit for bit.
    #[inline(always)]
    pub fn shape(&self, t: usize, z: &mut [f32], last_noise: &mut [f32]) {
        let nu = self.channels;
        // Rows from the last: row i reads z_j for j < i, not yet overwritten.
        for i in (0..nu).rev() {
            let mut e = self.factor[i * nu + i] * z[i];
            for (l, zj) in self.factor[i * nu..i * nu + i].iter().zip(&z[..i]) {
                e += l * zj;
            }
            z[i] = e;
        }
        if self.rho > 0.0 {
            for (e, p) in z.iter_mut().zip(last_noise.iter_mut()) {
                *e = self.correlate(t, *e, *p);
                *p = *e;
            }
        }
    }

    /// [`NoiseShape::shape`] for a chunk: `columns` holds one column of `n` normals per
    /// channel, `last_noise` the AR(1) state in the same layout. Vectorised over rollouts.
    #[inline(always)]
    pub fn shape_columns(&self, t: usize, columns: &mut [f32], last_noise: &mut [f32], n: usize) {
        let nu = self.channels;
        crate::math::vectorized(
            #[inline(always)]
            || {
                for i in (0..nu).rev() {
                    let (lower, rest) = columns.split_at_mut(i * n);
                    let column = &mut rest[..n];
                    let diagonal = self.factor[i * nu + i];
                    column.iter_mut().for_each(|e| *e *= diagonal);
                    for j in 0..i {
                        let l = self.factor[i * nu + j];
                        for (e, z) in column.iter_mut().zip(&lower[j * n..(j + 1) * n]) {
                            *e += l * z;
                        }
                    }
                }
                if self.rho > 0.0 {
                    for (e, p) in columns.iter_mut().zip(last_noise.iter_mut()) {
                        *e = self.correlate(t, *e, *p);
                        *p = *e;
                    }
                }
            },
        );
    }

    /// The AR(1) step: `e` itself at t = 0, then `rho last_noise + sqrt(1 - rho^2) e`.
    #[inline(always)]
    fn correlate(&self, t: usize, e: f32, last_noise: f32) -> f32 {
        if t > 0 {
            self.rho * last_noise + self.innovation * e
        } else {
            e
        }
    }
}

/// The lower Cholesky factor and the inverse of a channel covariance, as f32 row-major.
fn factorise(cov: &[Vec<f32>], nu: usize) -> Result<(Vec<f32>, Vec<f32>), ConfigError> {
    // The rows, then each row's length: a ragged matrix names the row that is off.
    crate::error::ensure_dim("noise_covariance rows (control channels)", nu, cov.len())?;
    for (i, row) in cov.iter().enumerate() {
        crate::error::ensure_dim(
            &format!("noise_covariance[{i}] entries (control channels)"),
            nu,
            row.len(),
        )?;
    }
    let symmetric = (0..nu).all(|i| (0..nu).all(|j| cov[i][j].is_finite() && cov[i][j] == cov[j][i]));
    ensure(symmetric, "noise_covariance", cov, "must be finite and symmetric")?;
    let a: Vec<f64> = cov.iter().flatten().map(|&v| f64::from(v)).collect();
    let l =
        cholesky(&a, nu).ok_or_else(|| ConfigError::invalid("noise_covariance", cov, "must be positive definite"))?;
    let inverse = inverse_from_cholesky(&l, nu);
    let to_f32 = |m: Vec<f64>| m.into_iter().map(|v| v as f32).collect();
    Ok((to_f32(l), to_f32(inverse)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::NoiseKey;

    fn shape_with(cov: Option<Vec<Vec<f32>>>, rho: f32) -> Result<NoiseShape, ConfigError> {
        NoiseShape::new(&[1.0, 1.0], cov.as_deref(), rho)
    }

    #[test]
    fn a_ragged_covariance_names_the_row_that_is_off() {
        let m = shape_with(Some(vec![vec![1.0, 0.0], vec![0.0]]), 0.0)
            .unwrap_err()
            .to_string();
        assert_eq!(
            m,
            "dimension mismatch in noise_covariance[1] entries (control channels): expected 2, got 1"
        );
        let m = shape_with(Some(vec![vec![1.0, 0.0]]), 0.0).unwrap_err().to_string();
        assert!(
            m.contains("noise_covariance rows (control channels): expected 2, got 1"),
            "{m}"
        );
    }

    #[test]
    fn correlated_channels_have_the_stated_covariance() {
        let cov = vec![vec![4.0, 1.2], vec![1.2, 1.0]];
        let shape = shape_with(Some(cov), 0.0).unwrap();
        let key = NoiseKey::new(1, 2);
        let n = 200_000;
        let (mut s00, mut s01, mut s11) = (0.0f64, 0.0f64, 0.0f64);
        for c in 0..n {
            let (a, b) = key.normal_pair(c);
            let mut z = [a, b];
            shape.shape(0, &mut z, &mut [0.0; 2]);
            s00 += (z[0] * z[0]) as f64;
            s01 += (z[0] * z[1]) as f64;
            s11 += (z[1] * z[1]) as f64;
        }
        let (c00, c01, c11) = (s00 / n as f64, s01 / n as f64, s11 / n as f64);
        assert!(
            (c00 - 4.0).abs() < 0.05 && (c01 - 1.2).abs() < 0.03 && (c11 - 1.0).abs() < 0.02,
            "{c00} {c01} {c11}"
        );
        // Precision times covariance is the identity.
        let p = |i, j| shape.precision(i, j) as f64;
        assert!((p(0, 0) * 4.0 + p(0, 1) * 1.2 - 1.0).abs() < 1e-6 && (p(1, 0) * 4.0 + p(1, 1) * 1.2).abs() < 1e-6);
    }

    #[test]
    fn time_correlation_has_the_stated_autocorrelation() {
        let rho = 0.8;
        let shape = shape_with(None, rho).unwrap();
        let sigma = shape.sigma(0) as f64;
        let key = NoiseKey::new(5, 0);
        let (steps, runs) = (40, 4000);
        let mut lag = [0.0f64; 3];
        let mut var = 0.0f64;
        for r in 0..runs {
            let mut prev = [0.0f32; 2];
            let mut series = Vec::with_capacity(steps);
            for t in 0..steps {
                let (a, b) = key.normal_pair((r * steps + t) as u32);
                let mut z = [a, b];
                shape.shape(t, &mut z, &mut prev);
                series.push(z[0] as f64);
            }
            var += series.iter().map(|e| e * e).sum::<f64>() / steps as f64;
            for (l, acc) in lag.iter_mut().enumerate() {
                *acc += series.windows(l + 1).map(|w| w[0] * w[l]).sum::<f64>() / (steps - l) as f64;
            }
        }
        let var = var / runs as f64;
        assert!((var / (sigma * sigma) - 1.0).abs() < 0.03, "stationary variance {var}");
        for (l, acc) in lag.iter().enumerate() {
            let r = acc / runs as f64 / var;
            assert!((r - rho.powi(l as i32) as f64).abs() < 0.03, "lag {l}: {r}");
        }
    }

    #[test]
    fn bad_covariances_are_rejected() {
        assert!(shape_with(Some(vec![vec![1.0, 2.0], vec![2.0, 1.0]]), 0.0).is_err());
        assert!(shape_with(Some(vec![vec![1.0, 0.5], vec![0.4, 1.0]]), 0.0).is_err());
        assert!(shape_with(Some(vec![vec![1.0]]), 0.0).is_err());
        assert_eq!(
            shape_with(None, 1.0).unwrap_err().field(),
            Some("noise_time_correlation")
        );
    }
}
