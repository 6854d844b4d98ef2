//! The sampling distribution's settings as one value, which checks itself and derives the
//! noise's shape.

use crate::error::{ConfigError, ensure};
use crate::sampling::{Draws, NoiseGenerator, NoiseKnots, NoiseShape, SplineNominal};

/// How the perturbations are drawn ([`MppiConfig::noise`]): Gaussian with `sigma` per channel
/// unless the other fields say otherwise. See [`crate::sampling`] for each option.
///
/// In a config table these are the top-level keys `noise_sigma`, `noise_covariance`,
/// `noise_time_correlation`, `noise_log_normal_sigma`, `noise_colour_exponent`, `noise_knots`
/// and `noise_generator`, and errors name those keys.
///
/// [`MppiConfig::noise`]: crate::MppiConfig::noise
///
/// ```
/// use mppi::NoiseSettings;
/// let pink = NoiseSettings { colour_exponent: 1.0, ..NoiseSettings::white(vec![0.5]) };
/// assert!(pink.check(1, 40).is_ok());
/// let both = NoiseSettings { time_correlation: 0.5, ..pink };
/// assert_eq!(both.check(1, 40).unwrap_err().field(), Some("noise_colour_exponent"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseSettings {
    /// Standard deviation of the Gaussian noise per control channel.
    pub sigma: Vec<f32>,
    /// Full channel covariance of the noise (overrides `sigma`, which must then hold the
    /// square roots of its diagonal); factorised with the core's own Cholesky in f64
    /// (`mppi/src/math/linalg.rs`; tested bit for bit against faer's).
    pub covariance: Option<Vec<Vec<f32>>>,
    /// AR(1) coefficient rho in [0, 1) of the noise along the horizon (0: white).
    pub time_correlation: f32,
    /// Spread `s` in [0, 1] of the log-normal factor of normal-log-normal (log-MPPI) noise,
    /// which keeps the covariance and fattens the tails (0: normal).
    pub log_normal_sigma: f32,
    /// Exponent beta in [0, 2] of coloured 1/f^beta noise along the horizon (0: white; 1:
    /// pink); not with `time_correlation`.
    pub colour_exponent: f32,
    /// Draw the noise on knots and interpolate it to the steps (zero-order hold, linear or
    /// Catmull-Rom), and with `nominal` the nominal too; `None`: a draw per step. Not with
    /// `colour_exponent`.
    pub knots: Option<NoiseKnots>,
    /// How counters become normals: standard (the default) or fast, about half the hash
    /// rounds and a lower-degree transform (normals within 2e-5 of exact).
    pub generator: NoiseGenerator,
}

impl NoiseSettings {
    /// White Gaussian noise of `sigma` per channel, drawn per step by the standard generator.
    pub fn white(sigma: Vec<f32>) -> Self {
        Self {
            sigma,
            covariance: None,
            time_correlation: 0.0,
            log_normal_sigma: 0.0,
            colour_exponent: 0.0,
            knots: None,
            generator: NoiseGenerator::Standard,
        }
    }

    /// Checks the settings for `channels` controls over a nominal of `horizon` controls,
    /// naming the first bad key.
    pub fn check(&self, channels: usize, horizon: usize) -> Result<(), ConfigError> {
        self.shape(channels, horizon).map(drop)
    }

    /// Checks the settings (as [`NoiseSettings::check`]) and derives the noise's shape (the
    /// covariance's factor and inverse, the draws) and, on knots, the nominal's spline.
    pub(crate) fn shape(
        &self,
        channels: usize,
        horizon: usize,
    ) -> Result<(NoiseShape, Option<SplineNominal>), ConfigError> {
        crate::error::ensure_dim("noise_sigma (control channels)", channels, self.sigma.len())?;
        for (j, s) in self.sigma.iter().enumerate() {
            ensure(
                s.is_finite() && *s >= 0.0,
                &format!("noise_sigma[{j}]"),
                s,
                "must be finite and >= 0",
            )?;
        }
        ensure(
            self.colour_exponent == 0.0 || self.time_correlation == 0.0,
            "noise_colour_exponent",
            self.colour_exponent,
            "cannot be combined with noise_time_correlation",
        )?;
        let draws = Draws::new(self.log_normal_sigma, self.colour_exponent, self.knots, horizon)?;
        let spline = self
            .knots
            .filter(|k| k.nominal)
            .map(|k| SplineNominal::new(k, horizon))
            .transpose()?;
        let shape = NoiseShape::new(&self.sigma, self.covariance.as_deref(), self.time_correlation)?.with_draws(draws);
        Ok((shape, spline))
    }

    /// Whether every channel has noise (sigma > 0), as the control cost's Sigma^-1 needs.
    pub(crate) fn on_every_channel(&self) -> bool {
        self.sigma.iter().all(|s| *s > 0.0)
    }
}
