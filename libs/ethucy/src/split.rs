//! The fixed protocol's split of a recording's timeline: settings are chosen on the first
//! half (tuning), results reported on the second (report).
//!
//! The midpoint is halfway between the recording's first and last frame times. A scenario
//! window, from its start time to the end of its step limit, is in the tuning half when it
//! ends at or before the midpoint and in the report half when it starts at or after it; a
//! window that crosses the midpoint is in neither (excluded from both, so no reported episode
//! sees a moment of the tuning half, nor the reverse).

use serde::{Deserialize, Serialize};

use crate::Dataset;
use crate::scenarios::Scenario;

/// A half of the fixed protocol.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    /// The first half of the timeline: where settings are chosen.
    Tuning,
    /// The second half: where results are reported.
    Report,
}

/// The midpoint of `data`'s timeline (s): halfway between its first and last frame times.
pub fn midpoint(data: &Dataset) -> f64 {
    let times = &data.frame_times;
    (times[0] + times[times.len() - 1]) / 2.0
}

/// The half that `scenario` (with robot step `dt`, s) lies in; `None` when its window crosses
/// the midpoint.
pub fn split_of(data: &Dataset, scenario: &Scenario, dt: f64) -> Option<Split> {
    let mid = midpoint(data);
    let end = scenario.start_time + scenario.max_steps as f64 * dt;
    if end <= mid {
        Some(Split::Tuning)
    } else if scenario.start_time >= mid {
        Some(Split::Report)
    } else {
        None
    }
}
