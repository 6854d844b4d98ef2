//! Other agents as static point obstacles at their current positions (the paper's baseline),
//! and the retired kind `static_obstacles`.

use mppi::error::{ConfigError, ensure_positive};
use mppi::gpu::GpuForm;
use mppi::{Batch, Cost, CostSpec, SolveContext, SolveError, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// Parameters of [`AgentClearance`]: `weight sum_t sum_i max(0, radius^2 - |p_t - h_i|^2)`
/// with `h_i` each pedestrian's position at solve time (the reference: weight 1e6, radius 0.5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentClearanceConfig {
    /// Weight of the term.
    pub weight: f32,
    /// Radius (m) inside which the penalty is positive.
    pub radius: f32,
}

impl AgentClearanceConfig {
    /// The reference's baseline: weight 1e6, radius 0.5 m.
    pub fn paper() -> Self {
        Self {
            weight: 1e6,
            radius: 0.5,
        }
    }

    /// Checks the parameters; errors name the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weight("agent_clearance", self.weight)?;
        ensure_positive("agent_clearance.radius", self.radius)
    }

    /// Validates and builds the cost.
    pub fn build(&self) -> Result<AgentClearance, ConfigError> {
        self.validate()?;
        Ok(AgentClearance {
            config: *self,
            obstacles: Vec::new(),
        })
    }
}

#[typetag::serde(name = "agent_clearance")]
impl CostSpec for AgentClearanceConfig {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        Ok(Box::new(AgentClearanceConfig::build(self)?))
    }
}

/// The static-obstacle cost (see [`AgentClearanceConfig`]).
#[derive(Debug, Clone, PartialEq)]
pub struct AgentClearance {
    config: AgentClearanceConfig,
    obstacles: Vec<[f32; 2]>,
}

impl Cost for AgentClearance {
    fn name(&self) -> &str {
        "agent_clearance"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        self.config.validate()
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("agent_clearance", state_dim)
    }

    fn prepare(&mut self, ctx: &SolveContext<'_>, _points: usize) -> Result<(), SolveError> {
        self.obstacles.clear();
        self.obstacles.extend(ctx.agents.current().iter().map(|a| a.position));
        Ok(())
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        let r2 = self.config.radius * self.config.radius;
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for &[hx, hy] in &self.obstacles {
                    add_clearance(acc, x, y, r2, [hx, hy], 1.0);
                }
            },
        );
    }

    fn finish(&self, acc: &mut [f32]) {
        acc.iter_mut().for_each(|a| *a *= self.config.weight);
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for AgentClearance {
    fn code(&self) -> WgslCode {
        WgslCode::new("agent_clearance", include_str!("agent_clearance.wgsl")).with_record::<AgentClearanceHeader>()
    }

    fn write_data(&self, data: &mut WgslData) {
        let r = self.config.radius;
        data.push(AgentClearanceHeader {
            count: self.obstacles.len() as u32,
            radius_squared: r * r,
            weight: self.config.weight,
        });
        data.extend(&self.obstacles);
    }
}

/// Adds `weight max(0, r2 - |p - centre|^2)` to each rollout's `acc` (the clearance terms'
/// hinge; a weight of 1 leaves the hinge's bits as they are).
#[inline(always)]
pub(super) fn add_clearance(acc: &mut [f32], x: &[f32], y: &[f32], r2: f32, [hx, hy]: [f32; 2], weight: f32) {
    for ((a, &x), &y) in acc.iter_mut().zip(x).zip(y) {
        let (dx, dy) = (x - hx, y - hy);
        *a += weight * (r2 - (dx * dx + dy * dy)).max(0.0);
    }
}

/// The retired kind `static_obstacles`: reading it fails with a message naming its two
/// successors, because the old name read as fixed geometry while the term followed the other
/// agents (and `obstacles = [[x, y, r]]` beside it was silently ignored).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RetiredStaticObstacles;

/// What a config with `kind = "static_obstacles"` is told.
pub const STATIC_OBSTACLES_RETIRED: &str = "kind \"static_obstacles\" is retired: use \"agent_clearance\" \
     (same fields: other agents' current positions, the former meaning) or \"fixed_obstacles\" \
     (discs, segments and convex polygons of your own)";

impl<'de> Deserialize<'de> for RetiredStaticObstacles {
    fn deserialize<D: serde::Deserializer<'de>>(_: D) -> Result<Self, D::Error> {
        Err(serde::de::Error::custom(STATIC_OBSTACLES_RETIRED))
    }
}

#[typetag::serde(name = "static_obstacles")]
impl CostSpec for RetiredStaticObstacles {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        Err(ConfigError::invalid(
            "kind",
            "static_obstacles",
            STATIC_OBSTACLES_RETIRED,
        ))
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads before the obstacles' positions.
    struct AgentClearanceHeader {
        count: u32,
        radius_squared: f32,
        weight: f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::running_at;
    use mppi::{AgentPredictions, AgentState};

    #[test]
    fn penalty_inside_the_radius_only() {
        let mut cost = AgentClearanceConfig {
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

    #[test]
    fn struct_literal_and_config_reject_the_same_fields() {
        let bad = AgentClearanceConfig {
            weight: 1.0,
            radius: 0.0,
        };
        assert_eq!(bad.build().unwrap_err().field(), Some("agent_clearance.radius"));
        let bad = AgentClearanceConfig {
            weight: -1.0,
            radius: 0.5,
        };
        assert_eq!(bad.validate().unwrap_err().field(), Some("agent_clearance.weight"));
    }

    #[test]
    fn the_retired_kind_names_its_successors() {
        let err =
            serde_json::from_str::<Box<dyn CostSpec>>(r#"{"kind": "static_obstacles", "weight": 1, "radius": 0.5}"#)
                .unwrap_err()
                .to_string();
        assert!(
            err.contains("agent_clearance") && err.contains("fixed_obstacles"),
            "{err}"
        );
    }
}
