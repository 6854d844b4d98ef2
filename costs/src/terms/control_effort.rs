//! Quadratic control effort.

use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// `sum_t sum_j weights[j] * u_j^2` over the controls applied at the costed points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlEffort {
    /// Weight per control channel.
    pub weights: Vec<f32>,
}

impl Cost for ControlEffort {
    fn name(&self) -> &str {
        "control_effort"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weights("control_effort.weights", &self.weights)
    }

    fn check_dims(&self, _state_dim: usize, control_dim: usize) -> Result<(), ConfigError> {
        mppi::error::ensure_dim("control_effort.weights", control_dim, self.weights.len())
    }

    fn running(&self, _point: usize, _state: &Batch<'_>, control: &Batch<'_>, acc: &mut [f32]) {
        for (j, &w) in self.weights.iter().enumerate() {
            for (a, &u) in acc.iter_mut().zip(control.column(j)) {
                *a += w * u * u;
            }
        }
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for ControlEffort {
    fn code(&self) -> WgslCode {
        WgslCode::new("control_effort", include_str!("control_effort.wgsl"))
    }

    fn write_data(&self, data: &mut WgslData) {
        data.extend(&self.weights);
    }
}

#[typetag::serde(name = "control_effort")]
impl CostSpec for ControlEffort {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_squares_per_channel() {
        let cost = ControlEffort {
            weights: vec![1.0, 0.5],
        };
        let mut acc = [0.0, 0.0];
        cost.running(
            0,
            &Batch::new(&[0.0; 6], 2),
            &Batch::new(&[1.0, 2.0, 2.0, 0.0], 2),
            &mut acc,
        );
        assert_eq!(acc, [3.0, 4.0]);
        assert!(cost.check_dims(3, 3).is_err());
    }
}
