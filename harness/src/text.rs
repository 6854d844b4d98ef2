//! Serde adapters for options that are written as their command-line text (`FromStr` and
//! `Display`): a shard `0/4` or a perception mode `cv-0.05` reads the same from a command
//! line, from Python and from a run's options in JSON.
//!
//! ```
//! # use serde::{Deserialize, Serialize};
//! #[derive(Serialize, Deserialize)]
//! struct Options {
//!     #[serde(with = "mppi_harness::text::list")]
//!     sizes: Vec<std::num::NonZeroU32>,
//! }
//! let options: Options = serde_json::from_str(r#"{"sizes": ["1", "4"]}"#).unwrap();
//! assert_eq!(serde_json::to_string(&options).unwrap(), r#"{"sizes":["1","4"]}"#);
//! assert!(serde_json::from_str::<Options>(r#"{"sizes": ["0"]}"#).is_err());
//! ```

use std::fmt::Display;
use std::str::FromStr;

use serde::de::Error;
use serde::{Deserialize, Deserializer, Serializer};

/// `text` parsed, its parser's message as the error.
fn parse<'de, T: FromStr<Err: Display>, D: Deserializer<'de>>(text: &str) -> Result<T, D::Error> {
    text.parse().map_err(D::Error::custom)
}

/// An optional value as its text, or null.
pub mod option {
    use super::*;

    /// `value`'s text, or none.
    pub fn serialize<T: Display, S: Serializer>(value: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
        match value {
            Some(v) => s.collect_str(v),
            None => s.serialize_none(),
        }
    }

    /// A text parsed, or none.
    pub fn deserialize<'de, T: FromStr<Err: Display>, D: Deserializer<'de>>(d: D) -> Result<Option<T>, D::Error> {
        Option::<String>::deserialize(d)?.map(|t| parse::<T, D>(&t)).transpose()
    }
}

/// A list of values as a list of their texts.
pub mod list {
    use super::*;

    /// Each value's text.
    pub fn serialize<T: Display, S: Serializer>(values: &[T], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(values.iter().map(ToString::to_string))
    }

    /// Each text parsed.
    pub fn deserialize<'de, T: FromStr<Err: Display>, D: Deserializer<'de>>(d: D) -> Result<Vec<T>, D::Error> {
        Vec::<String>::deserialize(d)?
            .iter()
            .map(|t| parse::<T, D>(t))
            .collect()
    }
}
