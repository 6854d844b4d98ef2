//! Squared distance of the final rollout state to the goal.

use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

mppi::wgsl_record! {
    /// `weight * |p_final - goal|^2`. Its parameters are also the record its WGSL form reads
    /// (declared once, for both).
    #[derive(Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct TerminalGoal {
        /// Goal position (m).
        pub goal: [f32; 2],
        /// Weight of the term (reference: 1000).
        pub weight: f32,
    }
}

impl Cost for TerminalGoal {
    fn name(&self) -> &str {
        "terminal_goal"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weight("terminal_goal", self.weight)?;
        crate::check_point("terminal_goal.goal", self.goal)
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("terminal_goal", state_dim)
    }

    fn terminal(&self, state: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        let [gx, gy] = self.goal;
        for ((a, &x), &y) in acc.iter_mut().zip(x).zip(y) {
            let (dx, dy) = (x - gx, y - gy);
            *a += self.weight * (dx * dx + dy * dy);
        }
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for TerminalGoal {
    fn code(&self) -> WgslCode {
        WgslCode::new("terminal_goal", include_str!("terminal.wgsl")).with_record::<TerminalGoal>()
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(*self);
    }
}

#[typetag::serde(name = "terminal_goal")]
impl CostSpec for TerminalGoal {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn squared_distance_of_the_final_state() {
        let cost = TerminalGoal {
            goal: [1.0, 1.0],
            weight: 2.0,
        };
        let mut acc = [0.0];
        cost.terminal(&Batch::new(&[4.0, 5.0, 0.0], 1), &mut acc);
        assert_eq!(acc, [50.0]);
    }

    #[test]
    fn struct_literals_are_checked_by_name() {
        let bad = TerminalGoal {
            goal: [1.0, 1.0],
            weight: -1.0,
        };
        assert_eq!(bad.validate().unwrap_err().field(), Some("terminal_goal.weight"));
        let bad = TerminalGoal {
            goal: [f32::NAN, 1.0],
            weight: 1.0,
        };
        assert_eq!(bad.validate().unwrap_err().field(), Some("terminal_goal.goal"));
    }
}
