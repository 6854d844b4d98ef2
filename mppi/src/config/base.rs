//! `base = "library_default"` or `base = "paper"` in a config table: the listed fields override
//! a preset, instead of each omitted field taking its own default.

use std::cell::RefCell;
use std::collections::BTreeMap;

use serde::de::{self, Deserialize, Deserializer, IntoDeserializer};
use serde::{Serialize, Serializer};

use crate::config::MppiConfig;
use crate::config::flat::FlatConfig;
use crate::config::table::Value;

/// The preset a config table starts from (its `base` key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConfigBase {
    /// [`MppiConfig::for_bounds`] of the table's `control_min` and `control_max` (both required).
    LibraryDefault,
    /// [`MppiConfig::paper`].
    Paper,
}

/// The fields a table without `base` must give (every other one has a default).
const REQUIRED: [&str; 7] = [
    "samples",
    "horizon",
    "dt",
    "temperature",
    "noise_sigma",
    "control_min",
    "control_max",
];

thread_local! {
    /// Where the table being read takes its omitted fields from.
    static START: RefCell<Option<FlatConfig>> = const { RefCell::new(None) };
}

impl ConfigBase {
    /// The preset, with the library default's bounds read from `table`.
    fn start<E: de::Error>(self, table: &BTreeMap<String, Value>) -> Result<FlatConfig, E> {
        match self {
            Self::Paper => Ok(MppiConfig::paper().into()),
            Self::LibraryDefault => {
                let bound = |name: &'static str| match table.get(name) {
                    Some(v) => {
                        Vec::<f32>::deserialize(v.clone().into_deserializer()).map_err(|e: E| field_error(name, e))
                    }
                    None => Err(E::custom(format_args!(
                        "missing field `{name}` (base = \"library_default\" sizes the noise from the control bounds)"
                    ))),
                };
                Ok(MppiConfig::for_bounds(&bound("control_min")?, &bound("control_max")?).into())
            }
        }
    }
}

/// `error` with the field it concerns, as a dotted path where the error names a field within.
pub(crate) fn field_error<E: de::Error>(field: &str, error: E) -> E {
    let message = error.to_string();
    match message.strip_prefix("field `").and_then(|rest| rest.split_once("`: ")) {
        Some((inner, rest)) => E::custom(format_args!("field `{field}.{inner}`: {rest}")),
        None => E::custom(format_args!("field `{field}`: {message}")),
    }
}

/// The omitted fields of the table being read (the derived reader's container default).
pub(crate) fn omitted_fields() -> FlatConfig {
    START.with(|s| s.borrow().clone()).expect("set while a table is read")
}

impl<'de> Deserialize<'de> for FlatConfig {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let Value::Map(mut table) = Value::deserialize(deserializer)? else {
            return Err(de::Error::custom("invalid type: expected a table of MPPI settings"));
        };
        let start = match table.remove("base") {
            Some(v) => ConfigBase::deserialize(v.into_deserializer()).map_err(|e| field_error("base", e))?,
            None => {
                // Read first, so a misspelt field is named as such rather than as missing.
                let missing = REQUIRED.iter().find(|name| !table.contains_key(**name));
                let config = read_over(MppiConfig::field_defaults().into(), table)?;
                return match missing {
                    Some(name) => Err(de::Error::missing_field(name)),
                    None => Ok(config),
                };
            }
        }
        .start(&table)?;
        read_over(start, table)
    }
}

/// The fields of `table` over `start`.
fn read_over<E: de::Error>(start: FlatConfig, table: BTreeMap<String, Value>) -> Result<FlatConfig, E> {
    let previous = START.replace(Some(start));
    // The derived reader (`serde(remote = "Self")` makes it an inherent function).
    let read = FlatConfig::deserialize(Value::Map(table).into_deserializer());
    START.set(previous);
    read
}

impl Serialize for FlatConfig {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        // The derived writer (an inherent function, see `read_over`).
        FlatConfig::serialize(self, serializer)
    }
}
