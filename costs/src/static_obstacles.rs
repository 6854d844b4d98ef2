//! Pedestrians as static point obstacles at their current positions (the paper's baseline).

use mppi::error::{ConfigError, ensure_positive};
use mppi::{Batch, Cost, CostSpec, SolveContext, SolveError, WgslCode};
use serde::{Deserialize, Serialize};

/// Parameters of [`StaticObstacles`]: `weight sum_t sum_i max(0, radius^2 - |p_t - h_i|^2)`
/// with `h_i` each pedestrian's position at solve time (the reference: weight 1e6, radius 0.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StaticObstaclesConfig {
    /// Weight of the term.
    pub weight: f32,
    /// Radius (m) inside which the penalty is positive.
    pub radius: f32,
}

impl StaticObstaclesConfig {
    /// The reference's baseline: weight 1e6, radius 0.5 m.
    pub fn paper() -> Self {
        Self {
            weight: 1e6,
            radius: 0.5,
        }
    }

    /// Validates and builds the cost.
    pub fn build(&self) -> Result<StaticObstacles, ConfigError> {
        crate::check_weight("static_obstacles", self.weight)?;
        ensure_positive("static_obstacles.radius", self.radius)?;
        Ok(StaticObstacles {
            config: *self,
            obstacles: Vec::new(),
        })
    }
}

#[typetag::serde(name = "static_obstacles")]
impl CostSpec for StaticObstaclesConfig {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        Ok(Box::new(StaticObstaclesConfig::build(self)?))
    }
}

/// The static-obstacle cost (see [`StaticObstaclesConfig`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StaticObstacles {
    config: StaticObstaclesConfig,
    obstacles: Vec<[f32; 2]>,
}

impl Cost for StaticObstacles {
    fn name(&self) -> &str {
        "static_obstacles"
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("static_obstacles", state_dim)
    }

    fn prepare(&mut self, ctx: &SolveContext<'_>, _points: usize) -> Result<(), SolveError> {
        self.obstacles.clear();
        self.obstacles.extend(ctx.agents.current().iter().map(|a| a.position));
        Ok(())
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        let r2 = self.config.radius * self.config.radius;
        mppi::simd::vectorized(
            #[inline(always)]
            || {
                for &[hx, hy] in &self.obstacles {
                    for ((a, &x), &y) in acc.iter_mut().zip(x).zip(y) {
                        let (dx, dy) = (x - hx, y - hy);
                        *a += (r2 - (dx * dx + dy * dy)).max(0.0);
                    }
                }
            },
        );
    }

    fn finish(&self, acc: &mut [f32]) {
        acc.iter_mut().for_each(|a| *a *= self.config.weight);
    }

    fn wgsl(&self) -> Option<WgslCode> {
        Some(WgslCode::new("static_obstacles", include_str!("static_obstacles.wgsl")))
    }

    fn write_wgsl_data(&self, data: &mut Vec<f32>) {
        let r = self.config.radius;
        data.extend([self.obstacles.len() as f32, r * r, self.config.weight]);
        data.extend(self.obstacles.iter().flatten());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::running_at;
    use mppi::{AgentPredictions, AgentState};

    #[test]
    fn penalty_inside_the_radius_only() {
        let mut cost = StaticObstaclesConfig {
            weight: 2.0,
            radius: 0.5,
        }
        .build()
        .unwrap();
        let current = [AgentState::new(1.0, 1.0, 5.0, 0.0)];
        let agents = AgentPredictions::from_fn(&[0.1], &current, |_, _| AgentState::new(9.0, 9.0, 0.0, 0.0));
        cost.prepare(&SolveContext::new(0.0, &[0.0; 3]).with_agents(&agents), 1)
            .unwrap();
        let v = running_at(&cost, 0, &[[1.0, 1.0], [1.3, 1.0], [1.6, 1.0]]);
        // 2 (0.25 - 0), 2 (0.25 - 0.09), 0: current positions, not predictions.
        assert!(
            (v[0] - 0.5).abs() < 1e-6 && (v[1] - 0.32).abs() < 1e-6 && v[2] == 0.0,
            "{v:?}"
        );
    }
}
