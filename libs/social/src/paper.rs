//! The paper's published Table 1 (Mundane, "MPPI Planning with Gaussian Based Human Cost
//! Function for Social Navigation", HFR 2026), 100 seeded scenarios per level.

use serde::Serialize;

use crate::scenario::Level;

/// One published row: rates in percent, mean path over all episodes (m), ms per step (GPU).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperRow {
    /// Success rate (%).
    pub success: f64,
    /// Collision rate (%).
    pub collision: f64,
    /// Timeout rate (%).
    pub timeout: f64,
    /// Mean path length over all episodes, failures included (m).
    pub path_length: f64,
    /// Planning time per step (ms, JAX on an RTX 3050).
    pub ms_per_step: f64,
}

/// The published row for `method` ("vanilla" or "pgif") at `level`, if the paper has one.
pub fn published(method: &str, level: Level) -> Option<PaperRow> {
    let row = |success, collision, timeout, path_length, ms_per_step| PaperRow {
        success,
        collision,
        timeout,
        path_length,
        ms_per_step,
    };
    Some(match (method, level) {
        ("vanilla", Level::Easy) => row(78.0, 22.0, 0.0, 11.79, 3.52),
        ("vanilla", Level::Medium) => row(29.0, 71.0, 0.0, 7.76, 3.68),
        ("vanilla", Level::Hard) => row(18.0, 82.0, 0.0, 6.66, 3.84),
        ("pgif", Level::Easy) => row(93.0, 0.0, 7.0, 14.43, 3.06),
        ("pgif", Level::Medium) => row(78.0, 0.0, 22.0, 16.87, 3.23),
        ("pgif", Level::Hard) => row(41.0, 0.0, 59.0, 18.75, 3.42),
        _ => return None,
    })
}
