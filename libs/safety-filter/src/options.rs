//! The safety-filter benchmark's options (`safety-filter`, and Python's `run_safety_filter`):
//! one struct that the command line and Python's keyword arguments both read, its [`Default`]
//! the command line's; and the filter config they name.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use clap::{Args, ValueEnum};
use mppi::ConfigError;
use mppi_harness::lists::reject_duplicates;
use mppi_social::cli::RunArgs;
use serde::{Deserialize, Serialize};

use crate::SafetyFilterConfig;
use crate::benchmark::Variant;

/// With or without the filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterMode {
    /// The planner's command as it is.
    Unfiltered,
    /// The command through the safety filter.
    Filtered,
}

impl FilterMode {
    /// `unfiltered` or `filtered`.
    pub fn as_str(self) -> &'static str {
        match self {
            FilterMode::Unfiltered => "unfiltered",
            FilterMode::Filtered => "filtered",
        }
    }
}

/// The benchmark's filter, methods and modes, and the run over them. Python names the
/// overrides (`--set`) `filter`, a dict of fields.
#[derive(Debug, Clone, PartialEq, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct FilterRunArgs {
    /// The run: config, scenes, seeds, threads, shard.
    #[command(flatten)]
    #[serde(flatten)]
    pub run: RunArgs,
    /// Safety filter config (TOML); default: the built-in parameters (`--print-filter-config`).
    #[arg(long)]
    pub filter_config: Option<PathBuf>,
    /// Override one filter field, e.g. `--set alpha=3` (repeatable; after --filter-config).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    #[serde(rename = "filter", with = "overrides")]
    pub overrides: Vec<FilterOverride>,
    /// Methods of the benchmark config, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "vanilla,pgif")]
    pub methods: Vec<String>,
    /// Modes, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "unfiltered,filtered")]
    pub modes: Vec<FilterMode>,
}

impl Default for FilterRunArgs {
    /// The command line's defaults.
    fn default() -> Self {
        Self {
            run: RunArgs::default(),
            filter_config: None,
            overrides: Vec::new(),
            methods: vec!["vanilla".into(), "pgif".into()],
            modes: vec![FilterMode::Unfiltered, FilterMode::Filtered],
        }
    }
}

impl FilterRunArgs {
    /// The filter config: `--filter-config` or the built-in parameters, then the overrides,
    /// validated.
    pub fn filter(&self) -> Result<SafetyFilterConfig, ConfigError> {
        load_filter_config(self.filter_config.as_deref(), &self.overrides)
    }

    /// Every method without and with the filter as `--modes` says, none of either twice.
    pub fn variants(&self) -> Result<Vec<Variant>, String> {
        reject_duplicates("--methods", &self.methods)?;
        reject_duplicates("--modes", &self.modes.iter().map(|m| m.as_str()).collect::<Vec<_>>())?;
        let filtered: Vec<bool> = self.modes.iter().map(|m| *m == FilterMode::Filtered).collect();
        Ok(Variant::grid(&self.methods, &filtered))
    }
}

/// One filter field set to a value (`--set FIELD=VALUE`, the value in TOML).
#[derive(Debug, Clone, PartialEq)]
pub struct FilterOverride {
    /// The field, e.g. `alpha`.
    pub field: String,
    /// Its value.
    pub value: toml::Value,
}

impl FromStr for FilterOverride {
    type Err = String;

    /// Parses `FIELD=VALUE`, e.g. `alpha=3` (VALUE in TOML: `3`, `0.5`, `"text"`, `[1, 2]`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (field, value) = s
            .split_once('=')
            .ok_or_else(|| format!("--set {s}: expected FIELD=VALUE"))?;
        let value = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .map_err(|e| format!("--set {s}: {e}"))?
            .remove("v")
            .expect("parsed");
        Ok(Self {
            field: field.trim().to_string(),
            value,
        })
    }
}

/// The overrides as a map of fields (Python's `filter` dict).
mod overrides {
    use serde::{Deserialize, Deserializer, Serializer};

    use super::FilterOverride;

    pub fn serialize<S: Serializer>(overrides: &[FilterOverride], s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(overrides.iter().map(|o| (&o.field, &o.value)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<FilterOverride>, D::Error> {
        let fields = toml::Table::deserialize(d)?;
        Ok(fields
            .into_iter()
            .map(|(field, value)| FilterOverride { field, value })
            .collect())
    }
}

/// The filter config of `path` (TOML), or the built-in parameters, with `overrides` in place
/// of their fields, validated.
pub fn load_filter_config(
    path: Option<&Path>,
    overrides: &[FilterOverride],
) -> Result<SafetyFilterConfig, ConfigError> {
    let parse = |source_name: &str, message: String| ConfigError::Parse {
        source_name: source_name.into(),
        message,
    };
    let (source, mut table) = match path {
        Some(path) => {
            let name = path.display().to_string();
            let text = mppi::files::read_config(path)?;
            let table = toml::from_str::<toml::Table>(&text).map_err(|e| parse(&name, e.to_string()))?;
            (name, table)
        }
        None => {
            let paper = toml::Table::try_from(SafetyFilterConfig::paper()).expect("the built-in config serialises");
            ("the built-in filter config".into(), paper)
        }
    };
    for o in overrides {
        table.insert(o.field.clone(), o.value.clone());
    }
    let config: SafetyFilterConfig = table
        .try_into()
        .map_err(|e: toml::de::Error| parse(&source, e.to_string()))?;
    config.validate()?;
    Ok(config)
}
