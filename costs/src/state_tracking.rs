//! Quadratic tracking of a target state or a reference trajectory, diagonal weights.

use mppi::error::{ensure, ensure_dim};
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// `sum_t sum_i weights[i] (x_{t,i} - r_{t,i})^2 + sum_i terminal_weights[i] (x_{T,i} - r_{last,i})^2`.
///
/// `reference` holds one state per costed point of a solve, the last held beyond its end: a
/// single row is a fixed target. An empty `terminal_weights` means no terminal term.
///
/// ```
/// use mppi_costs::StateTracking;
/// // To (5, 5) at rest, velocities weighted less, ten times more at the end of the horizon.
/// let goal = StateTracking::to_state(vec![5.0, 5.0, 0.0, 0.0], vec![1.0, 1.0, 0.1, 0.1]).with_terminal(10.0);
/// assert_eq!(goal.terminal_weights, [10.0, 10.0, 1.0, 1.0]);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateTracking {
    /// Reference states, one per costed point (the last one held).
    pub reference: Vec<Vec<f32>>,
    /// Running weight per state component.
    pub weights: Vec<f32>,
    /// Terminal weight per state component; empty: no terminal term.
    #[serde(default)]
    pub terminal_weights: Vec<f32>,
}

impl StateTracking {
    /// Running cost to the fixed `target`, no terminal term.
    pub fn to_state(target: Vec<f32>, weights: Vec<f32>) -> Self {
        Self {
            reference: vec![target],
            weights,
            terminal_weights: Vec::new(),
        }
    }

    /// Adds a terminal term of `factor` times the running weights.
    pub fn with_terminal(mut self, factor: f32) -> Self {
        self.terminal_weights = self.weights.iter().map(|w| factor * w).collect();
        self
    }

    fn row(&self, point: usize) -> &[f32] {
        &self.reference[point.min(self.reference.len() - 1)]
    }
}

/// Adds `sum_i weights[i] (x_i - r_i)^2` per rollout to `acc`.
fn add_weighted_squares(state: &Batch<'_>, reference: &[f32], weights: &[f32], acc: &mut [f32]) {
    for (i, (&r, &w)) in reference.iter().zip(weights).enumerate() {
        mppi::simd::vectorized(
            #[inline(always)]
            || {
                for (a, &x) in acc.iter_mut().zip(state.column(i)) {
                    *a += w * (x - r) * (x - r);
                }
            },
        );
    }
}

impl Cost for StateTracking {
    fn name(&self) -> &str {
        "state_tracking"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ensure(
            !self.reference.is_empty(),
            "state_tracking.reference",
            &self.reference,
            "needs at least one state",
        )?;
        for (t, row) in self.reference.iter().enumerate() {
            let field = format!("state_tracking.reference[{t}]");
            ensure_dim(&field, self.weights.len(), row.len())?;
            ensure(row.iter().all(|v| v.is_finite()), &field, row, "must be finite")?;
        }
        crate::check_weights("state_tracking.weights", &self.weights)?;
        crate::check_weights("state_tracking.terminal_weights", &self.terminal_weights)?;
        if !self.terminal_weights.is_empty() {
            ensure_dim(
                "state_tracking.terminal_weights",
                self.weights.len(),
                self.terminal_weights.len(),
            )?;
        }
        Ok(())
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        ensure_dim(
            "state_tracking.weights (state components)",
            state_dim,
            self.weights.len(),
        )
    }

    fn running(&self, point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        add_weighted_squares(state, self.row(point), &self.weights, acc);
    }

    fn terminal(&self, state: &Batch<'_>, acc: &mut [f32]) {
        if !self.terminal_weights.is_empty() {
            add_weighted_squares(state, self.row(usize::MAX), &self.terminal_weights, acc);
        }
    }

    fn wgsl(&self) -> Option<WgslCode> {
        Some(WgslCode::new("state_tracking", include_str!("state_tracking.wgsl")).with_record::<StateTrackingHeader>())
    }

    fn write_wgsl_data(&self, data: &mut WgslData) {
        data.push(StateTrackingHeader {
            rows: self.reference.len() as u32,
        });
        data.extend(&self.weights);
        if self.terminal_weights.is_empty() {
            self.weights.iter().for_each(|_| data.push(0.0f32));
        } else {
            data.extend(&self.terminal_weights);
        }
        for row in &self.reference {
            data.extend(row);
        }
    }
}

#[typetag::serde(name = "state_tracking")]
impl CostSpec for StateTracking {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads before the weights and the reference.
    struct StateTrackingHeader {
        rows: u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_squares_along_the_reference() {
        let cost = StateTracking {
            reference: vec![vec![1.0, 0.0], vec![2.0, 1.0]],
            weights: vec![2.0, 0.5],
            terminal_weights: vec![10.0, 0.0],
        };
        cost.validate().unwrap();
        // Two rollouts at (3, 3) and (1, 0).
        let state = [3.0, 1.0, 3.0, 0.0];
        let (x, u) = (Batch::new(&state, 2), Batch::new(&[0.0; 2], 2));
        let mut acc = [0.0; 2];
        cost.running(0, &x, &u, &mut acc);
        // Row 0: 2 (2)^2 + 0.5 (3)^2 = 12.5, and 0.
        assert_eq!(acc, [12.5, 0.0]);
        cost.running(7, &x, &u, &mut acc);
        // Row 1 held: 2 (1)^2 + 0.5 (2)^2 = 4; 2 (1)^2 + 0.5 (1)^2 = 2.5.
        assert_eq!(acc, [16.5, 2.5]);
        cost.terminal(&x, &mut acc);
        // 10 (1)^2 each.
        assert_eq!(acc, [26.5, 12.5]);
    }

    #[test]
    fn each_bad_parameter_is_named() {
        let field = |c: StateTracking| match c.validate().unwrap_err() {
            ConfigError::Invalid { field, .. } => field,
            ConfigError::Dimension { what, .. } => what,
            e => panic!("{e}"),
        };
        let good = StateTracking::to_state(vec![1.0, 2.0], vec![1.0, 1.0]).with_terminal(2.0);
        good.validate().unwrap();
        assert_eq!(
            field(StateTracking {
                reference: vec![],
                ..good.clone()
            }),
            "state_tracking.reference"
        );
        let short = StateTracking {
            reference: vec![vec![1.0, 2.0], vec![1.0]],
            ..good.clone()
        };
        assert_eq!(field(short), "state_tracking.reference[1]");
        let nan = StateTracking {
            reference: vec![vec![f32::NAN, 2.0]],
            ..good.clone()
        };
        assert_eq!(field(nan), "state_tracking.reference[0]");
        assert_eq!(
            field(StateTracking {
                weights: vec![1.0, -1.0],
                ..good.clone()
            }),
            "state_tracking.weights[1]"
        );
        let terminal = StateTracking {
            terminal_weights: vec![1.0],
            ..good.clone()
        };
        assert_eq!(field(terminal), "state_tracking.terminal_weights");
        assert!(good.check_dims(3, 1).is_err());
    }
}
