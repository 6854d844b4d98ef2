//! Goal proximity as the reference codes it: the closest approach over the horizon.

use mppi::gpu::GpuForm;
use mppi::{Batch, ConfigError, Cost, CostSpec, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

mppi::wgsl_record! {
    /// `weight * min_t |p_t - goal|`: rewards rollouts that pass near the goal at any point.
    /// Its parameters are also the record its WGSL form reads (declared once, for both).
    #[derive(Serialize, Deserialize)]
    #[serde(deny_unknown_fields)]
    pub struct GoalDistance {
        /// Goal position (m).
        pub goal: [f32; 2],
        /// Weight of the term (reference: 1000).
        pub weight: f32,
    }
}

impl Cost for GoalDistance {
    fn name(&self) -> &str {
        "goal_distance"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weight("goal_distance", self.weight)?;
        crate::check_point("goal_distance.goal", self.goal)
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("goal_distance", state_dim)
    }

    fn initial(&self) -> f32 {
        f32::INFINITY
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        let [gx, gy] = self.goal;
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for ((a, &x), &y) in acc.iter_mut().zip(x).zip(y) {
                    let (dx, dy) = (x - gx, y - gy);
                    *a = a.min(mppi::math::sqrt(dx * dx + dy * dy));
                }
            },
        );
    }

    fn finish(&self, acc: &mut [f32]) {
        acc.iter_mut().for_each(|a| *a *= self.weight);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for GoalDistance {
    fn code(&self) -> WgslCode {
        WgslCode::new("goal_distance", include_str!("goal.wgsl")).with_record::<GoalDistance>()
    }

    /// The parameters, then the accumulator's start (+inf, which WGSL cannot write as a
    /// literal).
    fn write_data(&self, data: &mut WgslData) {
        data.push(*self);
        data.push(self.initial());
    }
}

#[typetag::serde(name = "goal_distance")]
impl CostSpec for GoalDistance {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        crate::validated(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_over_points() {
        let cost = GoalDistance {
            goal: [3.0, 4.0],
            weight: 10.0,
        };
        let mut acc = [cost.initial()];
        for p in [[0.0f32, 0.0], [3.0, 1.0], [6.0, 8.0]] {
            cost.running(
                0,
                &Batch::new(&[p[0], p[1], 0.0], 1),
                &Batch::new(&[0.0, 0.0], 1),
                &mut acc,
            );
        }
        cost.finish(&mut acc);
        assert_eq!(acc, [30.0]);
    }
}
