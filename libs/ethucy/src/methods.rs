//! The compared planners: social-nav's benchmark configs and methods, retargeted to each
//! scenario's start and goal.

use mppi::ConfigError;
use mppi_safety_filter::SafetyFilterConfig;
use mppi_social::config::{BenchmarkConfig, MethodConfig};

/// The shipped library-default preset (`examples/social-nav/configs/library-default.toml`).
pub const LIBRARY_DEFAULT_TOML: &str = include_str!("../../../examples/social-nav/configs/library-default.toml");

/// A named benchmark config: its planner settings, episode rules and methods.
#[derive(Debug)]
pub struct NamedConfig {
    /// Name used in method labels (`paper`, `library-default`, a file stem).
    pub name: String,
    /// The config.
    pub config: BenchmarkConfig,
}

impl NamedConfig {
    /// The paper preset (`paper`) and the shipped library default (`library-default`).
    pub fn presets() -> Vec<Self> {
        vec![
            Self {
                name: "paper".into(),
                config: BenchmarkConfig::paper(),
            },
            Self {
                name: "library-default".into(),
                config: BenchmarkConfig::from_toml(LIBRARY_DEFAULT_TOML, "library-default.toml")
                    .expect("the shipped library-default config is valid"),
            },
        ]
    }
}

/// One compared planner: a method of a config, labelled `method@config`.
#[derive(Debug, Clone, Copy)]
pub struct ReplayMethod<'a> {
    /// The config: MPPI settings (`mppi.dt` is also the robot's step) and episode rules.
    pub config: &'a BenchmarkConfig,
    /// The method's costs.
    pub method: &'a MethodConfig,
    /// The config's name.
    pub config_name: &'a str,
    /// The safety filter applied to every command, if any.
    pub filter: Option<&'a SafetyFilterConfig>,
}

impl<'a> ReplayMethod<'a> {
    /// `method@config`, e.g. `pgif@paper`, with `+cbf` when filtered.
    pub fn label(&self) -> String {
        let filtered = if self.filter.is_some() { "+cbf" } else { "" };
        format!("{}@{}{filtered}", self.method.name, self.config_name)
    }

    /// This method with `filter` applied to every command.
    pub fn filtered(self, filter: &'a SafetyFilterConfig) -> Self {
        Self {
            filter: Some(filter),
            ..self
        }
    }
}

/// The methods of `configs` whose labels are in `labels`, in the order of `labels`; an
/// unknown label is an error listing the known ones.
pub fn select<'a>(configs: &'a [NamedConfig], labels: &[String]) -> Result<Vec<ReplayMethod<'a>>, ConfigError> {
    let all: Vec<ReplayMethod<'a>> = configs
        .iter()
        .flat_map(|c| {
            c.config.methods.iter().map(|method| ReplayMethod {
                config: &c.config,
                method,
                config_name: &c.name,
                filter: None,
            })
        })
        .collect();
    labels
        .iter()
        .map(|l| {
            all.iter().find(|m| &m.label() == l).copied().ok_or_else(|| {
                let known: Vec<String> = all.iter().map(ReplayMethod::label).collect();
                ConfigError::invalid("methods", l, format!("unknown method; known: {}", known.join(", ")))
            })
        })
        .collect()
}

/// `method` with every cost term that has a `goal` aimed at `goal`, and every one that has a
/// `path` following the straight line `start`-`goal` (the paper's configs are written for
/// the goal (14, 0) and the path (0, 0)-(15, 0)). Works on the serialised specs, so any cost
/// kind with those fields is retargeted.
pub fn retarget(method: &MethodConfig, start: [f64; 2], goal: [f64; 2]) -> Result<MethodConfig, ConfigError> {
    let to_error = |e: serde_json::Error| ConfigError::invalid("methods", &method.name, e.to_string());
    let mut value = serde_json::to_value(method).map_err(to_error)?;
    let costs = value
        .get_mut("costs")
        .and_then(|c| c.as_array_mut())
        .ok_or_else(|| ConfigError::invalid("methods.costs", &method.name, "not a list"))?;
    for cost in costs.iter_mut().filter_map(|c| c.as_object_mut()) {
        if let Some(g) = cost.get_mut("goal") {
            *g = serde_json::json!(goal);
        }
        if let Some(p) = cost.get_mut("path") {
            *p = serde_json::json!([start, goal]);
        }
    }
    serde_json::from_value(value).map_err(to_error)
}
