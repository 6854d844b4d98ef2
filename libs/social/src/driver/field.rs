//! The pedestrian cost of one step over a grid of robot positions, the recording's heat map:
//! the solve's own prepared human terms evaluated at one costed point, so a viewer shows what
//! the planner would have paid for being at each place then. Only recordings ask for it, so
//! benchmark runs never evaluate it.

use mppi::{Batch, Problem};
use serde::{Deserialize, Serialize};

use crate::adaptive::Term;

/// The terms summed into the field: the human terms an adaptive weight can scale.
const TERMS: [Term; 2] = [Term::Pgif, Term::AgentClearance];

/// Where to evaluate a [`CostField`]: a square grid centred on the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldGrid {
    /// Cells per side.
    pub cells: usize,
    /// Cell size (m).
    pub cell: f32,
    /// Costed rollout point the terms are evaluated at (0: the first prediction time).
    pub point: usize,
}

impl Default for FieldGrid {
    /// 40 x 40 cells of 0.2 m at the first prediction time.
    fn default() -> Self {
        Self {
            cells: 40,
            cell: 0.2,
            point: 0,
        }
    }
}

/// The human cost of a robot at each cell centre, heading as the robot did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CostField {
    /// Costed rollout point the field was evaluated at.
    pub point: usize,
    /// Centre of the first cell (m).
    pub origin: [f32; 2],
    /// Cell size (m).
    pub cell: f32,
    /// Cells per side.
    pub cells: usize,
    /// Cost per cell, rows along y from `origin`, x within a row; `None` where non-finite.
    pub values: Vec<Option<f32>>,
}

impl FieldGrid {
    /// The sum of `problem`'s human terms, as prepared for the current solve, at this grid
    /// around `pose` (x, y, heading), other states and every control zero.
    pub fn evaluate(&self, problem: &Problem, pose: [f64; 3]) -> CostField {
        let n = self.cells.max(1);
        let half = (n as f32 - 1.0) / 2.0 * self.cell;
        let origin = [pose[0] as f32 - half, pose[1] as f32 - half];
        let model = problem.dynamics();
        let mut states = vec![0.0; model.state_dim() * n * n];
        for k in 0..n * n {
            states[k] = origin[0] + (k % n) as f32 * self.cell;
            states[n * n + k] = origin[1] + (k / n) as f32 * self.cell;
        }
        if model.state_dim() > 2 {
            states[2 * n * n..3 * n * n].fill(pose[2] as f32);
        }
        let controls = vec![0.0; model.control_dim() * n * n];
        let (state, control) = (Batch::new(&states, n * n), Batch::new(&controls, n * n));
        let mut total = vec![0.0f32; n * n];
        let human = problem
            .costs()
            .iter()
            .filter(|c| TERMS.iter().any(|t| t.cost_name() == c.name()));
        for cost in human {
            let mut acc = vec![cost.initial(); n * n];
            cost.running(self.point, &state, &control, &mut acc);
            cost.finish(&mut acc);
            total.iter_mut().zip(&acc).for_each(|(t, a)| *t += a);
        }
        CostField {
            point: self.point,
            origin,
            cell: self.cell,
            cells: n,
            values: total.into_iter().map(|v| v.is_finite().then_some(v)).collect(),
        }
    }
}
