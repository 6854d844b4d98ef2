//! The controller's configuration, its two presets, its builder and its validation.
//!
//! [`MppiConfig`] groups its settings by what they shape: the sampling distribution
//! ([`NoiseSettings`]), the update ([`UpdateSettings`]) and the reference code's departures
//! from textbook MPPI ([`ReferenceQuirks`]); each group checks itself, and
//! [`MppiBuilder::build`] returns only a checked config. A config table (TOML, JSON, a Python
//! dict) lists every key flat (`noise_sigma`, `update_rule`, `update_divisor`, ...), as
//! docs/configuration.md shows, and errors name the keys as a table writes them.

mod base;
mod builder;
mod flat;
mod noise;
mod quirks;
mod table;
mod update_settings;

pub use base::ConfigBase;
pub use builder::MppiBuilder;
pub use noise::NoiseSettings;
pub use quirks::{ReferenceQuirks, RolloutPoints};
pub use update_settings::{AdaptiveTemperature, SavitzkyGolay, UpdateSettings};

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, ensure, ensure_positive};
use crate::sampling::NoiseLayout;
use crate::sampling::{NoiseShape, SplineNominal};

/// MPPI settings. Start from [`MppiConfig::paper`] or [`MppiConfig::for_bounds`] and adjust
/// fields, or use [`MppiBuilder`]; [`MppiConfig::validate`] (called by the controller and by
/// the builder) rejects bad values by the key a config table names them with.
///
/// The update is the weighted average of the clipped samples,
/// `u* = clip(sum_k w_k clip(U + eps_k) / update_divisor)`, which equals the textbook
/// `U + sum_k w_k eps_k` with `eps_k` the clipped perturbation when `update_divisor = 1`; the
/// weights `w_k` are the softmin's unless the update rule chooses CEM or predictive sampling.
///
/// ```
/// let paper = mppi::MppiConfig::paper();
/// assert_eq!((paper.samples, paper.horizon), (512, 40));
/// assert!(paper.validate().is_ok());
/// let mut bad = paper.clone();
/// bad.temperature = 0.0;
/// assert_eq!(bad.validate().unwrap_err().field(), Some("temperature"));
/// bad = paper.clone();
/// bad.noise.sigma[1] = -1.0;
/// assert_eq!(bad.validate().unwrap_err().field(), Some("noise_sigma[1]"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "flat::FlatConfig", into = "flat::FlatConfig")]
pub struct MppiConfig {
    /// Number of sampled rollouts K.
    pub samples: usize,
    /// Number of controls in the nominal sequence T (and of costed points).
    pub horizon: usize,
    /// Time step (s).
    pub dt: f32,
    /// Temperature lambda of the softmin weights `exp(-(S - min S) / lambda)`.
    pub temperature: f32,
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
    /// How the perturbations are drawn.
    pub noise: NoiseSettings,
    /// How rollout costs become the next nominal.
    pub update: UpdateSettings,
    /// The paper's reference code's departures from textbook MPPI.
    pub quirks: ReferenceQuirks,
    /// MPPI iterations per solve (each samples around the previous iteration's update).
    pub iterations: usize,
    /// Wall-clock budget of a solve (ms): iterations stop once it is spent, and the report
    /// says so. Results then depend on timing, so leave it unset where determinism matters.
    pub time_budget_ms: Option<f32>,
    /// Most bytes the controller may allocate (see [`crate::controller::solve_bytes`]); `None`:
    /// min(8 GiB, half the machine's memory). A larger config is an error when the controller
    /// is built.
    pub memory_limit_bytes: Option<u64>,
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
            noise: NoiseSettings::white(vec![60f32.sqrt(), 40f32.sqrt()]),
            control_min: vec![1e-6, -1.5],
            control_max: vec![2.0, 1.5],
            initial_control: Some(vec![0.0, 0.0]),
            shift_nominal: false,
            quirks: ReferenceQuirks::paper(),
            ..Self::field_defaults()
        }
    }

    /// What an omitted key gets in a table without `base`: no initial control (the value
    /// nearest zero), seed 0, the warm-start shift, textbook rollout points, no prediction
    /// lead, divisor 1, white noise of the standard generator (no covariance, correlation,
    /// log-normal, colour or knots), no control cost, no smoothing, no adaptive temperature,
    /// MPPI's update rule, one iteration, no time budget, the default memory limit. The
    /// keys without a default (K, T, dt, lambda, sigma and the bounds) are empty here.
    fn field_defaults() -> Self {
        Self {
            samples: 0,
            horizon: 0,
            dt: 0.0,
            temperature: 0.0,
            control_min: Vec::new(),
            control_max: Vec::new(),
            initial_control: None,
            seed: 0,
            shift_nominal: true,
            noise: NoiseSettings::white(Vec::new()),
            update: UpdateSettings::default(),
            quirks: ReferenceQuirks::default(),
            iterations: 1,
            time_budget_ms: None,
            memory_limit_bytes: None,
        }
    }

    /// The library default for controls bounded by `control_min` and `control_max`: K = 512,
    /// T = 40, dt = 0.1, lambda = 1, noise sigma a quarter of each control range, shifted warm
    /// start, textbook rollout points, control cost weight gamma = 0.1 (fixed, not scaled with
    /// lambda), mildly time-correlated noise (rho = 0.5) and Savitzky-Golay smoothing (window
    /// 9, order 3). Adaptive temperature, covariance and iterations are off: turn them on per
    /// problem.
    pub fn for_bounds(control_min: &[f32], control_max: &[f32]) -> Self {
        let sigma = control_min
            .iter()
            .zip(control_max)
            .map(|(lo, hi)| 0.25 * (hi - lo))
            .collect();
        Self {
            samples: 512,
            horizon: 40,
            dt: 0.1,
            temperature: 1.0,
            control_min: control_min.to_vec(),
            control_max: control_max.to_vec(),
            noise: NoiseSettings {
                time_correlation: 0.5,
                ..NoiseSettings::white(sigma)
            },
            update: UpdateSettings {
                control_cost_weight: 0.1,
                smoothing: Some(SavitzkyGolay { window: 9, order: 3 }),
                ..UpdateSettings::default()
            },
            ..Self::field_defaults()
        }
    }

    /// This config as a builder's start.
    pub fn into_builder(self) -> MppiBuilder {
        MppiBuilder::from(self)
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
            ("noise_sigma", Some(&self.noise.sigma)),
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
        self.check_solve()?;
        self.check_bounds()?;
        self.quirks.check(self.horizon)?;
        let (shape, spline) = self.noise.shape(self.control_dim(), self.horizon)?;
        self.update.check(self.noise.on_every_channel())?;
        self.update.rule.build().check(self)?;
        let layout = NoiseLayout::new(self.samples, self.horizon, self.control_dim()).ok_or_else(|| {
            ConfigError::invalid(
                "samples",
                (self.samples, self.horizon),
                "samples * horizon * ceil(channels / 2) must fit the 2^32 noise counters",
            )
        })?;
        Ok(SamplingPlan { layout, shape, spline })
    }

    /// The sizes, the step, the temperature and the iterations.
    fn check_solve(&self) -> Result<(), ConfigError> {
        ensure(self.samples > 0, "samples", self.samples, "must be at least 1")?;
        ensure(self.horizon > 0, "horizon", self.horizon, "must be at least 1")?;
        ensure_positive("dt", self.dt)?;
        ensure_positive("temperature", self.temperature)?;
        ensure(
            self.iterations >= 1,
            "iterations",
            self.iterations,
            "must be at least 1",
        )?;
        self.time_budget_ms
            .map_or(Ok(()), |b| ensure_positive("time_budget_ms", b))
    }

    /// The control bounds and the initial control, against each other.
    fn check_bounds(&self) -> Result<(), ConfigError> {
        let nu = self.control_dim();
        ensure(nu > 0, "control_min", &self.control_min, "needs at least one channel")?;
        crate::error::ensure_dim("control_max (control channels)", nu, self.control_max.len())?;
        for (j, (lo, hi)) in self.control_min.iter().zip(&self.control_max).enumerate() {
            ensure(lo.is_finite(), &format!("control_min[{j}]"), lo, "must be finite")?;
            ensure(hi.is_finite(), &format!("control_max[{j}]"), hi, "must be finite")?;
            ensure(
                lo <= hi,
                &format!("control_min[{j}]"),
                (lo, hi),
                "must not exceed control_max",
            )?;
        }
        if let Some(u) = &self.initial_control {
            crate::error::ensure_dim("initial_control (control channels)", nu, u.len())?;
            ensure(u.iter().all(|v| v.is_finite()), "initial_control", u, "must be finite")?;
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
    use crate::sampling::{NoiseGenerator, NoiseKnots};
    use crate::update::UpdateRuleSpec;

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
        assert_eq!(field_of(|c| c.noise.sigma[1] = -1.0), "noise_sigma[1]");
        assert_eq!(field_of(|c| c.control_min[0] = 3.0), "control_min[0]");
        assert_eq!(field_of(|c| c.control_max[1] = f32::INFINITY), "control_max[1]");
        assert_eq!(field_of(|c| c.noise.sigma.push(1.0)), "noise_sigma (control channels)");
        assert_eq!(
            field_of(|c| c.initial_control = Some(vec![0.0])),
            "initial_control (control channels)"
        );
        assert_eq!(field_of(|c| c.samples = usize::MAX / 4), "samples");
        assert_eq!(
            field_of(|c| c.update.rule = UpdateRuleSpec::PredictiveSampling),
            "update_divisor"
        );
        assert_eq!(field_of(|c| c.noise.log_normal_sigma = 2.0), "noise_log_normal_sigma");
        assert_eq!(field_of(|c| c.noise.colour_exponent = -1.0), "noise_colour_exponent");
        assert_eq!(
            field_of(|c| (c.noise.colour_exponent, c.noise.time_correlation) = (1.0, 0.5)),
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
        c.noise.sigma.pop();
        let err = c.check_channels(2, "unicycle").unwrap_err().to_string();
        assert!(err.contains("noise_sigma"), "{err}");
        assert!(MppiConfig::paper().check_channels(2, "unicycle").is_ok());
    }

    #[test]
    fn presets_are_valid_and_round_trip() {
        let sampling = {
            let base = MppiConfig::for_bounds(&[-1.0], &[1.0]);
            MppiConfig {
                update: UpdateSettings {
                    rule: UpdateRuleSpec::Cem(crate::update::Cem {
                        elite_fraction: 0.2,
                        spread_floor: 0.1,
                    }),
                    ..base.update
                },
                noise: NoiseSettings {
                    log_normal_sigma: 0.3,
                    knots: Some(NoiseKnots {
                        count: 5,
                        interpolation: crate::sampling::Interpolation::CatmullRom,
                        nominal: false,
                    }),
                    ..base.noise
                },
                ..base
            }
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
            (
                fields.update.smoothing,
                fields.update.control_cost_weight,
                fields.shift_nominal
            ),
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
    fn a_flat_table_reads_into_the_groups_and_writes_back_flat() {
        let text = "samples = 64\nhorizon = 8\ndt = 0.05\ntemperature = 0.5\ncontrol_min = [-1.0]\ncontrol_max = [1.0]\n\
            noise_sigma = [0.3]\nnoise_time_correlation = 0.4\nnoise_generator = \"fast\"\n\
            control_cost_weight = 0.2\nsmoothing = { window = 5, order = 2 }\nupdate_rule = \"predictive_sampling\"\n\
            rollout_points = \"from_current\"\nprediction_lead_steps = 1";
        let read: MppiConfig = toml::from_str(text).unwrap();
        let grouped = MppiConfig {
            samples: 64,
            horizon: 8,
            dt: 0.05,
            temperature: 0.5,
            control_min: vec![-1.0],
            control_max: vec![1.0],
            initial_control: None,
            seed: 0,
            shift_nominal: true,
            noise: NoiseSettings {
                time_correlation: 0.4,
                generator: NoiseGenerator::Fast,
                ..NoiseSettings::white(vec![0.3])
            },
            update: UpdateSettings {
                rule: UpdateRuleSpec::PredictiveSampling,
                control_cost_weight: 0.2,
                smoothing: Some(SavitzkyGolay { window: 5, order: 2 }),
                adaptive_temperature: None,
            },
            quirks: ReferenceQuirks {
                rollout_points: RolloutPoints::FromCurrent,
                prediction_lead_steps: 1,
                update_divisor: 1.0,
            },
            iterations: 1,
            time_budget_ms: None,
            memory_limit_bytes: None,
        };
        assert_eq!(read, grouped);
        // Reading checks types only; the builder checks values (predictive sampling refuses
        // smoothing).
        assert_eq!(grouped.into_builder().build().unwrap_err().field(), Some("smoothing"));
        // Written back, the keys are the table's flat ones, in the historical order.
        let written = toml::to_string(&read).unwrap();
        let keys: Vec<&str> = written
            .lines()
            .filter_map(|l| l.split_once(" = ").map(|(k, _)| k))
            .collect();
        assert_eq!(
            keys[..6],
            ["samples", "horizon", "dt", "temperature", "noise_sigma", "control_min"]
        );
        assert!(
            written.contains("noise_time_correlation = 0.4")
                && written.contains("update_rule = \"predictive_sampling\"")
        );
        assert_eq!(toml::from_str::<MppiConfig>(&written).unwrap(), read);
    }

    #[test]
    fn each_group_checks_itself_and_names_the_table_key() {
        let field = |e: ConfigError| e.field().map(str::to_string);
        let noise = NoiseSettings::white(vec![0.5, f32::NAN]);
        assert_eq!(
            field(noise.check(2, 10).unwrap_err()).as_deref(),
            Some("noise_sigma[1]")
        );
        let err = NoiseSettings::white(vec![0.5]).check(2, 10).unwrap_err().to_string();
        assert!(err.contains("noise_sigma (control channels)"), "{err}");
        let costly = UpdateSettings {
            control_cost_weight: 1.0,
            ..UpdateSettings::default()
        };
        assert!(costly.check(true).is_ok());
        assert_eq!(
            field(costly.check(false).unwrap_err()).as_deref(),
            Some("control_cost_weight")
        );
        let adaptive = AdaptiveTemperature {
            target_ess: 0.1,
            min: 2.0,
            max: 1.0,
        };
        assert_eq!(
            field(adaptive.check().unwrap_err()).as_deref(),
            Some("adaptive_temperature.max")
        );
        let quirks = ReferenceQuirks {
            update_divisor: 0.0,
            ..ReferenceQuirks::default()
        };
        assert_eq!(field(quirks.check(10).unwrap_err()).as_deref(), Some("update_divisor"));
        // The config's own check is its groups' checks.
        let config = MppiConfig {
            quirks,
            ..MppiConfig::paper()
        };
        assert_eq!(config.validate().unwrap_err().field(), Some("update_divisor"));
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
        let config = {
            let base = MppiConfig::for_bounds(&[-1.0], &[1.0]);
            MppiConfig {
                noise: NoiseSettings {
                    knots: Some(on),
                    ..base.noise
                },
                ..base
            }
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
            noise: NoiseSettings {
                generator: NoiseGenerator::Fast,
                ..paper.noise
            },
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
