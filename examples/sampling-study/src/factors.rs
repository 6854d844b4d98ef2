//! The study's variants: per-step white-noise MPPI (a problem's own settings with every
//! sampling field reset) plus one or two factors, each a set of `[mppi]` fields from a TOML
//! file (the built-in `factors.toml`, or the user's).

use mppi::{ConfigError, MppiConfig, UpdateRuleSpec};
use mppi::{NoiseSettings, UpdateSettings};
use serde::Deserialize;

/// The built-in factors (`examples/sampling-study/factors.toml`).
pub const BUILT_IN: &str = include_str!("../factors.toml");

/// One change to the baseline.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Factor {
    /// Short name used in tables and on the command line.
    pub key: String,
    /// What it is, in words.
    pub name: String,
    /// `[mppi]` fields it sets.
    pub set: toml::Table,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FactorFile {
    factor: Vec<Factor>,
}

/// Parses a factor file; keys must be unique and each factor must set something.
pub fn parse(text: &str, source_name: &str) -> Result<Vec<Factor>, ConfigError> {
    let file: FactorFile = toml::from_str(text).map_err(|e| ConfigError::Parse {
        source_name: source_name.into(),
        message: e.to_string(),
    })?;
    for (i, f) in file.factor.iter().enumerate() {
        if f.set.is_empty() {
            return Err(ConfigError::invalid("factor.set", &f.key, "sets no field"));
        }
        if file.factor[..i].iter().any(|g| g.key == f.key) {
            return Err(ConfigError::invalid("factor.key", &f.key, "is repeated"));
        }
    }
    Ok(file.factor)
}

/// `config` as per-step white-noise MPPI: no AR(1), log-normal or coloured noise, no knots,
/// no smoothing, a fixed temperature and the MPPI update; every other setting (samples,
/// horizon, temperature, noise sigma, shift, control cost, ...) is the problem's own.
pub fn white(config: &MppiConfig) -> MppiConfig {
    MppiConfig {
        noise: NoiseSettings {
            time_correlation: 0.0,
            log_normal_sigma: 0.0,
            colour_exponent: 0.0,
            knots: None,
            ..config.noise.clone()
        },
        update: UpdateSettings {
            smoothing: None,
            adaptive_temperature: None,
            rule: UpdateRuleSpec::Mppi,
            ..config.update
        },
        ..config.clone()
    }
}

/// `base` with every factor's fields set in turn, validated; two factors setting the same
/// field are an error, as is a combination the config refuses (e.g. coloured and AR(1) noise).
pub fn apply(base: &MppiConfig, factors: &[&Factor]) -> Result<MppiConfig, ConfigError> {
    let toml::Value::Table(mut table) = toml::Value::try_from(base).expect("configs serialise") else {
        unreachable!("a config serialises to a table");
    };
    let mut set = Vec::new();
    for f in factors {
        for (field, value) in &f.set {
            if set.contains(field) {
                return Err(ConfigError::invalid(field, &f.key, "is set by two factors"));
            }
            set.push(field.clone());
            table.insert(field.clone(), value.clone());
        }
    }
    let keys: Vec<&str> = factors.iter().map(|f| f.key.as_str()).collect();
    let config: MppiConfig = table.try_into().map_err(|e: toml::de::Error| ConfigError::Parse {
        source_name: format!("factors {}", keys.join(" + ")),
        message: e.to_string(),
    })?;
    config.validate()?;
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn built_in_factors_apply_to_the_paper_preset() {
        let factors = parse(BUILT_IN, "factors.toml").unwrap();
        assert!(factors.len() >= 10);
        let base = white(&MppiConfig::paper());
        for f in &factors {
            let config = apply(&base, &[f]).unwrap();
            assert_ne!(config, base, "{} changes nothing", f.key);
        }
    }

    #[test]
    fn white_resets_the_library_default_sampling() {
        let default = MppiConfig::for_bounds(&[-1.0], &[1.0]);
        let w = white(&default);
        assert_eq!(w.noise.time_correlation, 0.0);
        assert!(w.update.smoothing.is_none());
        assert_eq!((w.samples, w.shift_nominal), (default.samples, default.shift_nominal));
    }

    #[test]
    fn a_factor_sets_exactly_its_fields() {
        let factors = parse(BUILT_IN, "factors.toml").unwrap();
        let ar1 = factors.iter().find(|f| f.key == "ar1").unwrap();
        let config = apply(&MppiConfig::paper(), &[ar1]).unwrap();
        assert_eq!(config, {
            let base = MppiConfig::paper();
            MppiConfig {
                noise: NoiseSettings {
                    time_correlation: 0.5,
                    ..base.noise
                },
                ..base
            }
        });
    }

    #[test]
    fn conflicting_factors_are_refused() {
        let factors = parse(BUILT_IN, "factors.toml").unwrap();
        let by = |k: &str| factors.iter().find(|f| f.key == k).unwrap();
        let base = MppiConfig::paper();
        let e = apply(&base, &[by("cem"), by("predictive")]).unwrap_err().to_string();
        assert!(e.contains("update_rule"), "{e}");
        let e = apply(&base, &[by("pink"), by("ar1")]).unwrap_err().to_string();
        assert!(e.contains("noise_colour_exponent"), "{e}");
    }

    #[test]
    fn bad_factor_files_name_the_problem() {
        let e = parse("[[factor]]\nkey = \"a\"\nname = \"a\"\nset = {}\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("sets no field"), "{e}");
        let twice = "[[factor]]\nkey = \"a\"\nname = \"a\"\nset = { seed = 1 }\n".repeat(2);
        assert!(parse(&twice, "f.toml").unwrap_err().to_string().contains("repeated"));
        let e = apply(
            &MppiConfig::paper(),
            &[&Factor {
                key: "typo".into(),
                name: "typo".into(),
                set: toml::from_str("noise_sigmaa = 1.0").unwrap(),
            }],
        )
        .unwrap_err();
        assert!(e.to_string().contains("noise_sigmaa"), "{e}");
    }
}
