//! The controller's configuration, its two presets, and its validation.

mod base;
mod table;

pub use base::ConfigBase;

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, ensure, ensure_positive};
use crate::sampling::Draws;
use crate::sampling::NoiseKnots;
use crate::sampling::NoiseShape;
use crate::sampling::SplineNominal;
use crate::sampling::{NoiseGenerator, NoiseLayout};
use crate::update::UpdateRuleSpec;

/// Which rollout states are costed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RolloutPoints {
    /// The `horizon` states reached after each control (textbook MPPI).
    #[default]
    AfterEachControl,
    /// The current state and the next `horizon - 1` states: only `horizon - 1` transitions
    /// are integrated and the last control is never applied (the paper's reference code).
    FromCurrent,
}

impl RolloutPoints {
    /// Time of costed point `t` relative to the solve (s).
    pub fn offset(self, t: usize, dt: f32) -> f32 {
        match self {
            Self::AfterEachControl => (t + 1) as f32 * dt,
            Self::FromCurrent => t as f32 * dt,
        }
    }
}

/// MPPI settings. Build with [`MppiConfig::paper`] or [`MppiConfig::for_bounds`] and adjust
/// fields; [`MppiConfig::validate`] (called by the controller) rejects bad values by name.
///
/// The update is the weighted average of the clipped samples,
/// `u* = clip(sum_k w_k clip(U + eps_k) / update_divisor)`, which equals the textbook
/// `U + sum_k w_k eps_k` with `eps_k` the clipped perturbation when `update_divisor = 1`; the
/// weights `w_k` are the softmin's unless `update_rule` chooses CEM or predictive sampling.
///
/// ```
/// let paper = mppi::MppiConfig::paper();
/// assert_eq!((paper.samples, paper.horizon), (512, 40));
/// assert!(paper.validate().is_ok());
/// let mut bad = paper.clone();
/// bad.temperature = 0.0;
/// assert_eq!(bad.validate().unwrap_err().field(), Some("temperature"));
/// ```
// `remote = "Self"`: the derived reader and writer become inherent functions, which
// `config/base.rs` wraps to read a table's `base` first; omitted fields come from the base or
// from `MppiConfig::field_defaults`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields, default = "base::omitted_fields")]
pub struct MppiConfig {
    /// Number of sampled rollouts K.
    pub samples: usize,
    /// Number of controls in the nominal sequence T (and of costed points).
    pub horizon: usize,
    /// Time step (s).
    pub dt: f32,
    /// Temperature lambda of the softmin weights `exp(-(S - min S) / lambda)`.
    pub temperature: f32,
    /// Standard deviation of the Gaussian noise per control channel.
    pub noise_sigma: Vec<f32>,
    /// Lower control bound per channel.
    pub control_min: Vec<f32>,
    /// Upper control bound per channel.
    pub control_max: Vec<f32>,
    /// Initial nominal control per channel; `None`: the value nearest zero within the bounds.
    pub initial_control: Option<Vec<f32>>,
    /// Seed of the counter-based noise.
    pub seed: u64,
    /// Shift the nominal one step after each solve (warm start), repeating the last control.
    pub shift_nominal: bool,
    /// Which rollout states are costed.
    pub rollout_points: RolloutPoints,
    /// Predictions for costed point `t` are taken this many steps later than the point's own
    /// time (the paper's reference compares point t with the agent at (t + 1) dt).
    pub prediction_lead_steps: u32,
    /// Divisor of the weighted average (the reference divides by 1.0001).
    pub update_divisor: f32,
    /// Full channel covariance of the noise (overrides `noise_sigma`, which must then hold the
    /// square roots of its diagonal); factorised with the core's own
    /// Cholesky in f64 (`mppi/src/math/linalg.rs`; tested bit for bit against faer's). See [`crate::sampling`].
    pub noise_covariance: Option<Vec<Vec<f32>>>,
    /// AR(1) coefficient rho in [0, 1) of the noise along the horizon (0: white). See
    /// [`crate::sampling`].
    pub noise_time_correlation: f32,
    /// Spread `s` in [0, 1] of the log-normal factor of normal-log-normal (log-MPPI) noise, which
    /// keeps the covariance and fattens the tails (0: normal). See [`crate::sampling`].
    pub noise_log_normal_sigma: f32,
    /// Exponent beta in [0, 2] of coloured 1/f^beta noise along the horizon (0: white; 1: pink);
    /// not with `noise_time_correlation`. See [`crate::sampling`].
    pub noise_colour_exponent: f32,
    /// Draw the noise on knots and interpolate it to the steps (zero-order hold, linear or
    /// Catmull-Rom), and with `nominal` the nominal too; `None`: a draw per step. Not with
    /// `noise_colour_exponent`. See [`crate::sampling`] and [`crate::sampling`].
    pub noise_knots: Option<NoiseKnots>,
    /// How counters become normals: `"standard"` (the default) or `"fast"`, about half the
    /// hash rounds and a lower-degree transform (normals within 2e-5 of exact). See
    /// [`crate::sampling`].
    #[serde(skip_serializing_if = "NoiseGenerator::is_standard")]
    pub noise_generator: NoiseGenerator,
    /// Weight gamma of the information-theoretic control cost `gamma sum_t u_t' Sigma^-1 eps_t`
    /// (Williams et al., "Information-theoretic MPC", 2018), with `u_t` the nominal and `eps_t`
    /// the clipped perturbation. 0 disables it.
    pub control_cost_weight: f32,
    /// Savitzky-Golay smoothing of the updated nominal (see [`crate::update`]).
    pub smoothing: Option<SavitzkyGolay>,
    /// Choose the temperature each solve for a target effective sample size.
    pub adaptive_temperature: Option<AdaptiveTemperature>,
    /// How rollout costs become the update's weights: MPPI's softmin (the default), CEM's
    /// elites or predictive sampling's best rollout (see [`crate::update`]).
    pub update_rule: UpdateRuleSpec,
    /// MPPI iterations per solve (each samples around the previous iteration's update).
    pub iterations: usize,
    /// Wall-clock budget of a solve (ms): iterations stop once it is spent, and the report
    /// says so. Results then depend on timing, so leave it unset where determinism matters.
    pub time_budget_ms: Option<f32>,
    /// Most bytes the controller may allocate (see [`crate::controller::solve_bytes`]); `None`: min(8 GiB, half
    /// the machine's memory). A larger config is an error when the controller is built.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub memory_limit_bytes: Option<u64>,
}

/// Savitzky-Golay smoothing: a least-squares polynomial of degree `order` over `window`
/// consecutive controls, evaluated at the centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavitzkyGolay {
    /// Odd number of controls in the window (at least 3).
    pub window: usize,
    /// Polynomial degree (below `window`).
    pub order: usize,
}

/// Temperature chosen per solve so that the effective sample size `1 / sum w^2` of the
/// weights is `target_ess * samples`, by bisection on `ln lambda` within `[min, max]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveTemperature {
    /// Target effective sample size as a fraction of the samples, in (0, 1].
    pub target_ess: f32,
    /// Smallest temperature allowed.
    pub min: f32,
    /// Largest temperature allowed.
    pub max: f32,
}

impl MppiConfig {
    /// The paper's preset: the reference implementation's settings and quirks
    /// (K = 512, 40 points with 39 transitions, dt 0.1, lambda 1000, noise variances 60 and 40,
    /// no shift, predictions one step ahead, update divided by 1.0001, zero initial nominal),
    /// for the unicycle's controls (speed in [1e-6, 2] m/s, yaw rate in [-1.5, 1.5] rad/s).
    pub fn paper() -> Self {
        Self {
            samples: 512,
            horizon: 40,
            dt: 0.1,
            temperature: 1000.0,
            noise_sigma: vec![60f32.sqrt(), 40f32.sqrt()],
            control_min: vec![1e-6, -1.5],
            control_max: vec![2.0, 1.5],
            initial_control: Some(vec![0.0, 0.0]),
            shift_nominal: false,
            rollout_points: RolloutPoints::FromCurrent,
            prediction_lead_steps: 1,
            update_divisor: 1.0001,
            ..Self::field_defaults()
        }
    }

    /// What an omitted field gets in a table without `base`: no initial control (the value
    /// nearest zero), seed 0, the warm-start shift, textbook rollout points, no prediction
    /// lead, divisor 1, white noise of the standard generator (no covariance, correlation,
    /// log-normal, colour or knots), no control cost, no smoothing, no adaptive temperature,
    /// MPPI's update rule, one iteration, no time budget, the default memory limit. The
    /// fields without a default (K, T, dt, lambda, sigma and the bounds) are empty here.
    fn field_defaults() -> Self {
        Self {
            samples: 0,
            horizon: 0,
            dt: 0.0,
            temperature: 0.0,
            noise_sigma: Vec::new(),
            control_min: Vec::new(),
            control_max: Vec::new(),
            initial_control: None,
            seed: 0,
            shift_nominal: true,
            rollout_points: RolloutPoints::default(),
            prediction_lead_steps: 0,
            update_divisor: 1.0,
            noise_covariance: None,
            noise_time_correlation: 0.0,
            noise_log_normal_sigma: 0.0,
            noise_colour_exponent: 0.0,
            noise_knots: None,
            noise_generator: NoiseGenerator::Standard,
            control_cost_weight: 0.0,
            smoothing: None,
            adaptive_temperature: None,
            update_rule: UpdateRuleSpec::Mppi,
            iterations: 1,
            time_budget_ms: None,
            memory_limit_bytes: None,
        }
    }

    /// The library default for controls bounded by `control_min` and `control_max`: K = 512,
    /// T = 40, dt = 0.1, lambda = 1, noise sigma a quarter of each control range, shifted warm
    /// start, textbook rollout points, control cost weight gamma = 0.1 (fixed, not scaled with
    /// lambda), mildly time-correlated
    /// noise (rho = 0.5) and Savitzky-Golay smoothing (window 9, order 3). Adaptive
    /// temperature, covariance and iterations are off: turn them on per problem.
    pub fn for_bounds(control_min: &[f32], control_max: &[f32]) -> Self {
        Self {
            samples: 512,
            horizon: 40,
            dt: 0.1,
            temperature: 1.0,
            noise_sigma: control_min
                .iter()
                .zip(control_max)
                .map(|(lo, hi)| 0.25 * (hi - lo))
                .collect(),
            control_min: control_min.to_vec(),
            control_max: control_max.to_vec(),
            noise_time_correlation: 0.5,
            control_cost_weight: 0.1,
            smoothing: Some(SavitzkyGolay { window: 9, order: 3 }),
            ..Self::field_defaults()
        }
    }

    /// The sampling settings in one line, for run summaries.
    ///
    /// ```
    /// let line = mppi::MppiConfig::paper().summary();
    /// assert!(line.starts_with("K = 512, T = 40 (4.00 s at dt 0.1 s)"), "{line}");
    /// ```
    pub fn summary(&self) -> String {
        format!(
            "K = {}, T = {} ({:.2} s at dt {} s), lambda {}, seed {}",
            self.samples,
            self.horizon,
            self.horizon as f32 * self.dt,
            self.dt,
            self.temperature,
            self.seed
        )
    }

    /// Number of control channels.
    pub fn control_dim(&self) -> usize {
        self.control_min.len()
    }

    /// The initial nominal control per channel.
    pub fn initial_control(&self) -> Vec<f32> {
        match &self.initial_control {
            Some(u) => u.clone(),
            None => self
                .control_min
                .iter()
                .zip(&self.control_max)
                .map(|(lo, hi)| 0f32.clamp(*lo, *hi))
                .collect(),
        }
    }

    /// Checks that every per-channel field has `channels` entries (the control dimension of
    /// the model called `model`), naming the first that does not; [`MppiConfig::validate`]
    /// alone can only compare the fields with each other.
    pub fn check_channels(&self, channels: usize, model: &str) -> Result<(), ConfigError> {
        let fields = [
            ("control_min", Some(&self.control_min)),
            ("control_max", Some(&self.control_max)),
            ("noise_sigma", Some(&self.noise_sigma)),
            ("initial_control", self.initial_control.as_ref()),
        ];
        for (field, v) in fields {
            if let Some(v) = v {
                let what = format!("{field} vs the control channels of {model}");
                crate::error::ensure_dim(&what, channels, v.len())?;
            }
        }
        Ok(())
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.sampling_plan().map(drop)
    }

    /// Checks every field (the error names the first bad one) and derives, once, what the
    /// controller samples with: the noise counters' layout, the noise shape (the
    /// covariance's factor and inverse) and, on knots, the nominal's spline.
    pub fn sampling_plan(&self) -> Result<SamplingPlan, ConfigError> {
        self.check_fields()?;
        let nu = self.control_dim();
        ensure(
            self.noise_colour_exponent == 0.0 || self.noise_time_correlation == 0.0,
            "noise_colour_exponent",
            self.noise_colour_exponent,
            "cannot be combined with noise_time_correlation",
        )?;
        let draws = Draws::new(
            self.noise_log_normal_sigma,
            self.noise_colour_exponent,
            self.noise_knots,
            self.horizon,
        )?;
        let spline = self
            .noise_knots
            .filter(|k| k.nominal)
            .map(|k| SplineNominal::new(k, self.horizon))
            .transpose()?;
        let shape = NoiseShape::new(
            &self.noise_sigma,
            self.noise_covariance.as_deref(),
            self.noise_time_correlation,
        )?
        .with_draws(draws);
        let layout = NoiseLayout::new(self.samples, self.horizon, nu).ok_or_else(|| {
            ConfigError::invalid(
                "samples",
                (self.samples, self.horizon),
                "samples * horizon * ceil(channels / 2) must fit the 2^32 noise counters",
            )
        })?;
        Ok(SamplingPlan { layout, shape, spline })
    }

    fn check_fields(&self) -> Result<(), ConfigError> {
        ensure(self.samples > 0, "samples", self.samples, "must be at least 1")?;
        ensure(self.horizon > 0, "horizon", self.horizon, "must be at least 1")?;
        ensure(
            self.rollout_points != RolloutPoints::FromCurrent || self.horizon >= 2,
            "horizon",
            self.horizon,
            "must be at least 2 with rollout_points = from_current",
        )?;
        ensure_positive("dt", self.dt)?;
        ensure_positive("temperature", self.temperature)?;
        ensure_positive("update_divisor", self.update_divisor)?;
        let nu = self.control_dim();
        ensure(nu > 0, "control_min", &self.control_min, "needs at least one channel")?;
        for (field, v) in [("control_max", &self.control_max), ("noise_sigma", &self.noise_sigma)] {
            if v.len() != nu {
                return Err(ConfigError::Dimension {
                    what: format!("{field} (control channels)"),
                    expected: nu,
                    got: v.len(),
                });
            }
        }
        for (j, ((lo, hi), s)) in self
            .control_min
            .iter()
            .zip(&self.control_max)
            .zip(&self.noise_sigma)
            .enumerate()
        {
            ensure(lo.is_finite(), &format!("control_min[{j}]"), lo, "must be finite")?;
            ensure(hi.is_finite(), &format!("control_max[{j}]"), hi, "must be finite")?;
            ensure(
                lo <= hi,
                &format!("control_min[{j}]"),
                (lo, hi),
                "must not exceed control_max",
            )?;
            ensure(
                s.is_finite() && *s >= 0.0,
                &format!("noise_sigma[{j}]"),
                s,
                "must be finite and >= 0",
            )?;
        }
        if let Some(u) = &self.initial_control {
            if u.len() != nu {
                return Err(ConfigError::Dimension {
                    what: "initial_control (control channels)".into(),
                    expected: nu,
                    got: u.len(),
                });
            }
            ensure(u.iter().all(|v| v.is_finite()), "initial_control", u, "must be finite")?;
        }
        crate::error::ensure_non_negative("control_cost_weight", self.control_cost_weight)?;
        ensure(
            self.control_cost_weight == 0.0 || self.noise_sigma.iter().all(|s| *s > 0.0),
            "control_cost_weight",
            self.control_cost_weight,
            "needs noise on every channel (sigma > 0) for Sigma^-1",
        )?;
        if let Some(sg) = self.smoothing {
            ensure(
                sg.window >= 3 && sg.window % 2 == 1,
                "smoothing.window",
                sg.window,
                "must be odd and at least 3",
            )?;
            ensure(
                sg.order < sg.window,
                "smoothing.order",
                sg.order,
                "must be below the window",
            )?;
        }
        if let Some(a) = self.adaptive_temperature {
            ensure(
                a.target_ess > 0.0 && a.target_ess <= 1.0,
                "adaptive_temperature.target_ess",
                a.target_ess,
                "must be in (0, 1]",
            )?;
            ensure_positive("adaptive_temperature.min", a.min)?;
            ensure(
                a.max.is_finite() && a.max > a.min,
                "adaptive_temperature.max",
                a.max,
                "must be finite and above min",
            )?;
        }
        self.update_rule.build().check(self)?;
        ensure(
            self.iterations >= 1,
            "iterations",
            self.iterations,
            "must be at least 1",
        )?;
        if let Some(b) = self.time_budget_ms {
            ensure_positive("time_budget_ms", b)?;
        }
        Ok(())
    }
}

/// What a valid config derives for sampling ([`MppiConfig::sampling_plan`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SamplingPlan {
    /// How the noise counters of a solve are laid out over rollouts, steps and channels.
    pub layout: NoiseLayout,
    /// The noise's covariance across channels and correlation in time.
    pub shape: NoiseShape,
    /// The nominal's spline when it lives on the knots (`noise_knots.nominal`).
    pub spline: Option<SplineNominal>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(mutate: impl FnOnce(&mut MppiConfig)) -> String {
        let mut c = MppiConfig::paper();
        mutate(&mut c);
        match c.validate().unwrap_err() {
            ConfigError::Invalid { field, .. } => field,
            ConfigError::Dimension { what, .. } => what,
            other => panic!("unexpected {other}"),
        }
    }

    #[test]
    fn each_bad_value_names_its_field() {
        assert_eq!(field_of(|c| c.samples = 0), "samples");
        assert_eq!(field_of(|c| c.horizon = 0), "horizon");
        assert_eq!(field_of(|c| c.dt = 0.0), "dt");
        assert_eq!(field_of(|c| c.dt = -0.1), "dt");
        assert_eq!(field_of(|c| c.temperature = -1.0), "temperature");
        assert_eq!(field_of(|c| c.temperature = f32::NAN), "temperature");
        assert_eq!(field_of(|c| c.noise_sigma[1] = -1.0), "noise_sigma[1]");
        assert_eq!(field_of(|c| c.control_min[0] = 3.0), "control_min[0]");
        assert_eq!(field_of(|c| c.control_max[1] = f32::INFINITY), "control_max[1]");
        assert_eq!(field_of(|c| c.noise_sigma.push(1.0)), "noise_sigma (control channels)");
        assert_eq!(
            field_of(|c| c.initial_control = Some(vec![0.0])),
            "initial_control (control channels)"
        );
        assert_eq!(field_of(|c| c.samples = usize::MAX / 4), "samples");
        assert_eq!(
            field_of(|c| c.update_rule = UpdateRuleSpec::PredictiveSampling),
            "update_divisor"
        );
        assert_eq!(field_of(|c| c.noise_log_normal_sigma = 2.0), "noise_log_normal_sigma");
        assert_eq!(field_of(|c| c.noise_colour_exponent = -1.0), "noise_colour_exponent");
        assert_eq!(
            field_of(|c| (c.noise_colour_exponent, c.noise_time_correlation) = (1.0, 0.5)),
            "noise_colour_exponent"
        );
    }

    #[test]
    fn channel_counts_blame_the_field_that_differs_from_the_model() {
        let mut c = MppiConfig::paper();
        c.control_min.push(0.0);
        let err = c.check_channels(2, "unicycle").unwrap_err().to_string();
        assert!(err.contains("control_min vs the control channels of unicycle"), "{err}");
        assert!(err.contains("expected 2, got 3"), "{err}");
        c.control_min.pop();
        c.noise_sigma.pop();
        let err = c.check_channels(2, "unicycle").unwrap_err().to_string();
        assert!(err.contains("noise_sigma"), "{err}");
        assert!(MppiConfig::paper().check_channels(2, "unicycle").is_ok());
    }

    #[test]
    fn presets_are_valid_and_round_trip() {
        let sampling = MppiConfig {
            update_rule: UpdateRuleSpec::Cem(crate::update::Cem {
                elite_fraction: 0.2,
                spread_floor: 0.1,
            }),
            noise_log_normal_sigma: 0.3,
            noise_knots: Some(NoiseKnots {
                count: 5,
                interpolation: crate::sampling::Interpolation::CatmullRom,
                nominal: false,
            }),
            ..MppiConfig::for_bounds(&[-1.0], &[1.0])
        };
        for c in [MppiConfig::paper(), MppiConfig::for_bounds(&[-1.0], &[1.0]), sampling] {
            c.validate().unwrap();
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(serde_json::from_str::<MppiConfig>(&json).unwrap(), c);
            let text = toml::to_string(&c).unwrap();
            assert_eq!(toml::from_str::<MppiConfig>(&text).unwrap(), c, "{text}");
        }
    }

    #[test]
    fn a_base_gives_every_omitted_field() {
        let read = |text: &str| toml::from_str::<MppiConfig>(text).map_err(|e| e.to_string());
        let library =
            read("base = \"library_default\"\ncontrol_min = [-1.0, -2.0]\ncontrol_max = [1.0, 2.0]\ntemperature = 0.5")
                .unwrap();
        let expected = MppiConfig {
            temperature: 0.5,
            ..MppiConfig::for_bounds(&[-1.0, -2.0], &[1.0, 2.0])
        };
        assert_eq!(library, expected);
        let paper = read("base = \"paper\"\nsamples = 256").unwrap();
        assert_eq!(
            paper,
            MppiConfig {
                samples: 256,
                ..MppiConfig::paper()
            }
        );
        // The same from JSON, as Python dicts arrive.
        let json = r#"{"base": "paper", "samples": 256}"#;
        assert_eq!(serde_json::from_str::<MppiConfig>(json).unwrap(), paper);
        // Without a base each omitted field has its own default, and the required ones are required.
        let plain = "samples = 8\nhorizon = 4\ndt = 0.1\ntemperature = 1.0\nnoise_sigma = [0.5]\ncontrol_min = [-1.0]\ncontrol_max = [1.0]";
        let fields = read(plain).unwrap();
        assert_eq!(
            (fields.smoothing, fields.control_cost_weight, fields.shift_nominal),
            (None, 0.0, true)
        );
        assert!(read("horizon = 4").unwrap_err().contains("missing field `samples`"));
        let err = read("base = \"library_default\"\ncontrol_max = [1.0]").unwrap_err();
        assert!(err.contains("missing field `control_min`"), "{err}");
        let err = read("base = \"papr\"").unwrap_err();
        assert!(err.contains("field `base`") && err.contains("papr"), "{err}");
        let err = read(&plain.replace("dt = 0.1", "dt = \"fast\"")).unwrap_err();
        assert!(err.contains("field `dt`"), "{err}");
        let err = read("base = \"paper\"\nsmoothing = { window = 9, order = \"x\" }").unwrap_err();
        assert!(err.contains("field `smoothing.order`"), "{err}");
        let err = read("base = \"paper\"\nsample = 256").unwrap_err();
        assert!(err.contains("unknown field `sample`"), "{err}");
        // A written config reads back equal, and never names a base.
        let text = toml::to_string(&paper).unwrap();
        assert!(!text.contains("base"), "{text}");
        assert_eq!(read(&text).unwrap(), paper);
    }

    #[test]
    fn update_rules_read_from_toml() {
        #[derive(Deserialize)]
        struct Fragment {
            update_rule: UpdateRuleSpec,
        }
        let read = |rule: &str| toml::from_str::<Fragment>(&format!("update_rule = {rule}")).map(|f| f.update_rule);
        assert_eq!(read("\"mppi\"").unwrap(), UpdateRuleSpec::Mppi);
        assert_eq!(
            read("\"predictive_sampling\"").unwrap(),
            UpdateRuleSpec::PredictiveSampling
        );
        assert_eq!(
            read("{ cem = { elite_fraction = 0.1, spread_floor = 0.05 } }").unwrap(),
            UpdateRuleSpec::Cem(crate::update::Cem {
                elite_fraction: 0.1,
                spread_floor: 0.05
            })
        );
        let err = read("{ cem = { elite_fraction = 0.1, spred_floor = 0.05 } }")
            .unwrap_err()
            .to_string();
        assert!(err.contains("spred_floor"), "{err}");
    }

    #[test]
    fn noise_knots_read_from_toml_with_the_nominal_off_by_default() {
        #[derive(Deserialize)]
        struct Fragment {
            noise_knots: NoiseKnots,
        }
        let read = |knots: &str| toml::from_str::<Fragment>(&format!("noise_knots = {knots}")).map(|f| f.noise_knots);
        let on = read("{ count = 8, interpolation = \"linear\", nominal = true }").unwrap();
        let want = NoiseKnots {
            count: 8,
            interpolation: crate::sampling::Interpolation::Linear,
            nominal: true,
        };
        assert_eq!(on, want);
        let off = read("{ count = 8, interpolation = \"linear\" }").unwrap();
        assert!(!off.nominal);
        // Written only when on, so noise-only configs read as before.
        assert!(!toml::to_string(&off).unwrap().contains("nominal"));
        let config = MppiConfig {
            noise_knots: Some(on),
            ..MppiConfig::for_bounds(&[-1.0], &[1.0])
        };
        let text = toml::to_string(&config).unwrap();
        assert_eq!(toml::from_str::<MppiConfig>(&text).unwrap(), config, "{text}");
        assert!(read("{ count = 8, interpolation = \"linear\", nominl = true }").is_err());
    }

    #[test]
    fn the_noise_generator_reads_from_toml_and_is_written_only_when_fast() {
        let paper = MppiConfig::paper();
        assert!(!toml::to_string(&paper).unwrap().contains("noise_generator"));
        let fast = MppiConfig {
            noise_generator: NoiseGenerator::Fast,
            ..paper
        };
        let text = toml::to_string(&fast).unwrap();
        assert!(text.contains("noise_generator = \"fast\""), "{text}");
        assert_eq!(toml::from_str::<MppiConfig>(&text).unwrap(), fast);
        let standard = text.replace("\"fast\"", "\"standard\"");
        assert_eq!(toml::from_str::<MppiConfig>(&standard).unwrap(), MppiConfig::paper());
        assert!(toml::from_str::<MppiConfig>(&text.replace("\"fast\"", "\"quick\"")).is_err());
    }

    #[test]
    fn misspelt_field_is_rejected() {
        let mut v = serde_json::to_value(MppiConfig::paper()).unwrap();
        v.as_object_mut().unwrap().insert("temprature".into(), 1.0.into());
        let err = serde_json::from_value::<MppiConfig>(v).unwrap_err().to_string();
        assert!(err.contains("temprature"), "{err}");
    }

    #[test]
    fn default_initial_control_is_clipped_zero() {
        let c = MppiConfig::for_bounds(&[0.5, -1.0], &[2.0, 1.0]);
        assert_eq!(c.initial_control(), vec![0.5, 0.0]);
        assert_eq!(MppiConfig::paper().initial_control(), vec![0.0, 0.0]);
    }
}
