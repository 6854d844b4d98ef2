//! Quadratic tracking of a target control, diagonal weights.

use mppi::error::ensure;
use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// `sum_t sum_j weights[j] (u_{t,j} - target[j])^2` over the controls applied at the costed
/// points ([`crate::ControlEffort`] is the case `target = 0`).
///
/// ```
/// use mppi_costs::ControlTracking;
/// // Hold a cruise speed of 1.2 m/s, turn as little as possible.
/// let cruise = ControlTracking { target: vec![1.2, 0.0], weights: vec![1.0, 0.2] };
/// # let _ = cruise;
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlTracking {
    /// Target control per channel.
    pub target: Vec<f32>,
    /// Weight per channel.
    pub weights: Vec<f32>,
}

impl Cost for ControlTracking {
    fn name(&self) -> &str {
        "control_tracking"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        ensure(
            self.target.iter().all(|v| v.is_finite()),
            "control_tracking.target",
            &self.target,
            "must be finite",
        )?;
        crate::check_weights("control_tracking.weights", &self.weights)
    }

    /// The target and the weights each against the model's control channels, so the error
    /// names the one that is off.
    fn check_dims(&self, _state_dim: usize, control_dim: usize) -> Result<(), ConfigError> {
        crate::check_lengths(
            "control channels",
            control_dim,
            [
                ("control_tracking.target", self.target.len()),
                ("control_tracking.weights", self.weights.len()),
            ],
        )
    }

    fn running(&self, _point: usize, _state: &Batch<'_>, control: &Batch<'_>, acc: &mut [f32]) {
        for (j, (&w, &r)) in self.weights.iter().zip(&self.target).enumerate() {
            mppi::math::vectorized(
                #[inline(always)]
                || {
                    for (a, &u) in acc.iter_mut().zip(control.column(j)) {
                        *a += w * (u - r) * (u - r);
                    }
                },
            );
        }
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for ControlTracking {
    fn code(&self) -> WgslCode {
        WgslCode::new("control_tracking", include_str!("control_tracking.wgsl"))
    }

    fn write_data(&self, data: &mut WgslData) {
        data.extend(&self.weights);
        data.extend(&self.target);
    }
}

#[typetag::serde(name = "control_tracking")]
impl CostSpec for ControlTracking {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_squares_around_the_target() {
        let cost = ControlTracking {
            target: vec![1.0, -1.0],
            weights: vec![2.0, 0.5],
        };
        let mut acc = [0.0, 0.0];
        // Rollout 0: u = (3, 1): 2 (2)^2 + 0.5 (2)^2 = 10; rollout 1: u = (1, -1): 0.
        cost.running(
            0,
            &Batch::new(&[0.0; 2], 2),
            &Batch::new(&[3.0, 1.0, 1.0, -1.0], 2),
            &mut acc,
        );
        assert_eq!(acc, [10.0, 0.0]);
    }

    #[test]
    fn each_bad_parameter_is_named() {
        let field = |c: ControlTracking| crate::test_util::named(&c, 3, 2);
        let good = ControlTracking {
            target: vec![0.0, 1.0],
            weights: vec![1.0, 1.0],
        };
        assert_eq!(
            field(ControlTracking {
                target: vec![0.0],
                ..good.clone()
            }),
            "control_tracking.target (control channels)"
        );
        assert_eq!(
            field(ControlTracking {
                weights: vec![1.0],
                ..good.clone()
            }),
            "control_tracking.weights (control channels)"
        );
        assert_eq!(
            field(ControlTracking {
                target: vec![0.0, f32::NAN],
                ..good.clone()
            }),
            "control_tracking.target"
        );
        assert_eq!(
            field(ControlTracking {
                weights: vec![-1.0, 1.0],
                ..good.clone()
            }),
            "control_tracking.weights[0]"
        );
        assert!(good.check_dims(3, 1).is_err());
    }
}
