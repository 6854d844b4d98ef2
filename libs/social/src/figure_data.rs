//! What the episode figures show, as plain data: the cost field around the robot
//! ([`Heatmap`]), one planning step ([`PlanningSnapshot`]) and a whole episode
//! ([`EpisodeTrace`]); `mppi-social-figures` draws them.

use std::ops::Range;

use serde::{Deserialize, Serialize};

/// A scalar field sampled on a regular grid.
///
/// Cells tile `[x_min, x_max] x [y_min, y_max]`; `values[j * nx + i]` is the value at the
/// centre of cell `(i, j)`, so row 0 is the one at `y_min`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Heatmap {
    /// Left edge of the grid (m).
    pub x_min: f64,
    /// Right edge of the grid (m).
    pub x_max: f64,
    /// Bottom edge of the grid (m).
    pub y_min: f64,
    /// Top edge of the grid (m).
    pub y_max: f64,
    /// Cells per row.
    pub nx: usize,
    /// Number of rows.
    pub ny: usize,
    /// Row-major values, `ny` rows of `nx`.
    pub values: Vec<f64>,
}

impl Heatmap {
    /// Samples `f(x, y)` at every cell centre.
    pub fn from_fn(x: Range<f64>, y: Range<f64>, nx: usize, ny: usize, mut f: impl FnMut(f64, f64) -> f64) -> Self {
        let mut map = Heatmap {
            x_min: x.start,
            x_max: x.end,
            y_min: y.start,
            y_max: y.end,
            nx,
            ny,
            values: Vec::with_capacity(nx * ny),
        };
        for j in 0..ny {
            for i in 0..nx {
                let [cx, cy] = map.cell_centre(i, j);
                map.values.push(f(cx, cy));
            }
        }
        map
    }

    /// Centre of cell `(i, j)` (column `i`, row `j`).
    pub fn cell_centre(&self, i: usize, j: usize) -> [f64; 2] {
        let (dx, dy) = self.cell_size();
        [self.x_min + (i as f64 + 0.5) * dx, self.y_min + (j as f64 + 0.5) * dy]
    }

    /// Width and height of one cell (m).
    pub fn cell_size(&self) -> (f64, f64) {
        (
            (self.x_max - self.x_min) / self.nx as f64,
            (self.y_max - self.y_min) / self.ny as f64,
        )
    }
}

/// Everything one MPPI planning step shows: samples, plan, pedestrians and the cost field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanningSnapshot {
    /// Figure title.
    pub title: String,
    /// Robot pose `(x, y, heading)`.
    pub robot: [f64; 3],
    /// Goal position.
    pub goal: [f64; 2],
    /// Sampled rollout positions, one polyline per sample.
    pub rollouts: Vec<Vec<[f64; 2]>>,
    /// The trajectory of the chosen (updated nominal) controls.
    pub chosen: Vec<[f64; 2]>,
    /// Current pedestrian positions.
    pub pedestrians: Vec<[f64; 2]>,
    /// Current pedestrian velocities (m/s), parallel to `pedestrians`.
    pub pedestrian_velocities: Vec<[f64; 2]>,
    /// Predicted pedestrian paths, parallel to `pedestrians`.
    pub predictions: Vec<Vec<[f64; 2]>>,
    /// The social cost field around the robot.
    pub field: Heatmap,
}

/// A whole episode: robot and pedestrian positions at every step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeTrace {
    /// Figure title; the outcome is appended.
    pub title: String,
    /// Robot positions, one per step starting at t = 0.
    pub robot: Vec<[f64; 2]>,
    /// Each pedestrian's positions, on the same time grid as `robot`.
    pub pedestrians: Vec<Vec<[f64; 2]>>,
    /// Goal position.
    pub goal: [f64; 2],
    /// Outcome shown in the title, e.g. "success" or "collision at 4.3 s".
    pub outcome: String,
    /// Time between samples (s).
    pub dt: f64,
}
