//! Quadratic control rate (smoothness), diagonal weights.

use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// `sum_t sum_j weights[j] (u_{t,j} - u_{t-1,j})^2`: penalises changes of the control from one
/// step to the next, the first against the command applied last.
///
/// The change is read from the rollout itself ([`Batch::previous`]): any model, its state as
/// it is. A solve's first step is priced against the command the last solve returned (the
/// initial control before the first solve); a caller that applied another one tells the
/// controller with `Controller::set_applied_command`. Outside a rollout (a batch without the
/// step before's controls) the term adds nothing.
///
/// Most of the term is paid by the sampling noise (about `2 sigma_j^2` per channel and point
/// for white noise), so a weight too high for the temperature makes the solves degenerate
/// (`SolveReport::degenerate`) and the commands rougher: keep `weights[j] * 2 sigma_j^2 *
/// horizon` within a few temperatures, or raise the temperature.
///
/// **With the library default's Savitzky-Golay smoothing on, this term adds little.** On the
/// cart-pole held upright from a 0.3 rad tilt by `StateTracking` (K = 512, T = 25 at 0.05 s,
/// lambda 10, sigma 2 N, 8 s, noise seeds 1 to 5; `cargo test --release -p mppi-tests --test
/// control_rate -- --nocapture`), the mean |du| of the executed commands is 1.55 N per step
/// with neither, 0.63 N with this term at weight 0.2, 0.25 N with Savitzky-Golay alone and
/// 0.24 N with both (-4 %). Use it where the smoothing is off (a noise that must stay white,
/// an update rule without it), or for changes inside the plan that the filter does not see.
/// ```
/// use mppi_costs::ControlRate;
/// let smooth = ControlRate { weights: vec![0.5, 2.0] };
/// # let _ = smooth;
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlRate {
    /// Weight per control channel.
    pub weights: Vec<f32>,
}

impl Cost for ControlRate {
    fn name(&self) -> &str {
        "control_rate"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weights("control_rate.weights", &self.weights)
    }

    fn check_dims(&self, _state_dim: usize, control_dim: usize) -> Result<(), ConfigError> {
        mppi::error::ensure_dim(
            "control_rate.weights (control channels)",
            control_dim,
            self.weights.len(),
        )
    }

    fn running(&self, _point: usize, _state: &Batch<'_>, control: &Batch<'_>, acc: &mut [f32]) {
        let Some(previous) = control.previous() else { return };
        for (j, &w) in self.weights.iter().enumerate() {
            let (now, before) = (control.column(j), previous.column(j));
            mppi::math::vectorized(
                #[inline(always)]
                || {
                    for ((a, &u), &v) in acc.iter_mut().zip(now).zip(before) {
                        let du = u - v;
                        *a += w * du * du;
                    }
                },
            );
        }
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for ControlRate {
    fn code(&self) -> WgslCode {
        WgslCode::new("control_rate", include_str!("control_rate.wgsl"))
    }

    fn write_data(&self, data: &mut WgslData) {
        data.extend(&self.weights);
    }
}

#[typetag::serde(name = "control_rate")]
impl CostSpec for ControlRate {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weighted_squared_changes_from_the_step_before() {
        let cost = ControlRate {
            weights: vec![2.0, 0.5],
        };
        cost.check_dims(1, 2).unwrap();
        // Two rollouts, controls (u0, u1) now (5, 3) and (1, -1), the step before (3, 1) and
        // (1, 1): 2 (2)^2 + 0.5 (2)^2 = 10; 0 + 0.5 (-2)^2 = 2.
        let (now, before) = ([5.0, 1.0, 3.0, -1.0], [3.0, 1.0, 1.0, 1.0]);
        let control = Batch::new(&now, 2).with_previous(Batch::new(&before, 2));
        let mut acc = [0.0; 2];
        cost.running(0, &Batch::new(&[9.0, 9.0], 2), &control, &mut acc);
        assert_eq!(acc, [10.0, 2.0]);
        // Without the step before (outside a rollout) the term adds nothing.
        cost.running(0, &Batch::new(&[9.0, 9.0], 2), &Batch::new(&now, 2), &mut acc);
        assert_eq!(acc, [10.0, 2.0]);
    }

    #[test]
    fn each_bad_parameter_is_named() {
        let bad = ControlRate {
            weights: vec![1.0, f32::NAN],
        };
        assert_eq!(bad.validate().unwrap_err().field(), Some("control_rate.weights[1]"));
        let cost = ControlRate { weights: vec![1.0] };
        let wrong = cost.check_dims(2, 2).unwrap_err().to_string();
        assert!(wrong.contains("control_rate.weights (control channels)"), "{wrong}");
        cost.check_dims(1, 1).unwrap();
    }
}
