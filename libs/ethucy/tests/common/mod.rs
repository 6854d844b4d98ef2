//! What the replay tests share: hand-made recordings and the crossing scenario they use.

use mppi_ethucy::scenarios::{Scenario, ScenarioKind};

/// Rows of a recording with one walker at `pos(t)` every 0.4 s for `frames` frames.
pub fn walker(id: usize, frames: usize, pos: impl Fn(f64) -> [f64; 2]) -> String {
    (0..frames)
        .map(|f| {
            let p = pos(f as f64 * 0.4);
            format!("{}\t{id}\t{}\t{}\n", f * 10, p[0], p[1])
        })
        .collect()
}

/// From (0, 0) to (10, 0) at time 0, across the walkers' line x = 5.
pub const CROSSING: Scenario = Scenario {
    kind: ScenarioKind::Crossing,
    window: 0,
    start_time: 0.0,
    start: [0.0, 0.0],
    goal: [10.0, 0.0],
    max_steps: 143,
};
