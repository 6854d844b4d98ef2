//! Clearance from every pedestrian's predicted positions over the first points of the
//! horizon: the planner's side of a passive-safety stage.

use mppi::error::{ConfigError, ensure, ensure_positive};
use mppi::gpu::GpuForm;
use mppi::{Batch, Cost, CostSpec, SolveContext, SolveError, WgslCode, WgslData};
use serde::{Deserialize, Serialize};

/// Parameters of [`PredictedClearance`]:
/// `weight sum_{t < points} sum_i sum_m w_im max(0, radius^2 - |p_t - h_im(t)|^2)`, with
/// `h_im(t)` pedestrian `i`'s mode-`m` prediction at point `t` and `w_im` that mode's weight.
///
/// [`AgentClearanceConfig`](crate::AgentClearanceConfig) keeps clear of where the pedestrians
/// are now; this term keeps clear of where they are predicted to be at each point. With the
/// radius of a passive-safety stage's reachable set over one step (plus the collision
/// distance), the planner plans to stay out of the places where the stage would slow or stop
/// the robot, instead of learning of them from the stop (docs/crowds.md, "The planner keeps
/// out of the stage's sets").
///
/// ```
/// use mppi_costs::PredictedClearanceConfig;
/// // The stage's set over a 0.1 s step at 4.4 m/s, a 0.3 m margin, a 0.55 m collision distance.
/// let term = PredictedClearanceConfig { weight: 1e6, radius: 0.55 + 0.3 + 0.44, points: 10 };
/// assert!(term.build().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredictedClearanceConfig {
    /// Weight of the term.
    pub weight: f32,
    /// Radius (m) inside which the penalty is positive.
    pub radius: f32,
    /// How many rollout points from the first the term applies to (at least 1; past the
    /// horizon it applies to every point).
    pub points: usize,
}

impl PredictedClearanceConfig {
    /// Checks the parameters; errors name the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::check_weight("predicted_clearance", self.weight)?;
        ensure_positive("predicted_clearance.radius", self.radius)?;
        ensure(
            self.points >= 1,
            "predicted_clearance.points",
            self.points,
            "at least 1",
        )
    }

    /// Validates and builds the cost.
    pub fn build(&self) -> Result<PredictedClearance, ConfigError> {
        self.validate()?;
        Ok(PredictedClearance {
            config: *self,
            per_point: 0,
            active: 0,
            centres: Vec::new(),
        })
    }
}

#[typetag::serde(name = "predicted_clearance")]
impl CostSpec for PredictedClearanceConfig {
    fn build(&self) -> Result<Box<dyn Cost>, ConfigError> {
        Ok(Box::new(PredictedClearanceConfig::build(self)?))
    }
}

/// The predicted-clearance cost (see [`PredictedClearanceConfig`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PredictedClearance {
    config: PredictedClearanceConfig,
    /// Centres per point: pedestrians times modes.
    per_point: usize,
    /// Points the term applies to in this solve.
    active: usize,
    /// `(x, y, mode weight)` per point and centre, point-major.
    centres: Vec<[f32; 3]>,
}

impl Cost for PredictedClearance {
    fn name(&self) -> &str {
        "predicted_clearance"
    }

    fn validate(&self) -> Result<(), ConfigError> {
        self.config.validate()
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::check_planar("predicted_clearance", state_dim)
    }

    fn prepare(&mut self, ctx: &SolveContext<'_>, points: usize) -> Result<(), SolveError> {
        crate::check_predictions("predicted_clearance", ctx.agents, points)?;
        let agents = ctx.agents;
        self.per_point = agents.len() * agents.modes();
        self.active = self.config.points.min(points);
        self.centres.clear();
        for t in 0..self.active {
            for i in 0..agents.len() {
                for m in 0..agents.modes() {
                    let [x, y] = agents.at_mode(i, m, t).position;
                    self.centres.push([x, y, agents.weight(i, m)]);
                }
            }
        }
        Ok(())
    }

    fn running(&self, point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        if point >= self.active {
            return;
        }
        let [x, y] = state.columns();
        let r2 = self.config.radius * self.config.radius;
        let centres = &self.centres[point * self.per_point..(point + 1) * self.per_point];
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for &[hx, hy, w] in centres {
                    super::agent_clearance::add_clearance(acc, x, y, r2, [hx, hy], w);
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

impl GpuForm for PredictedClearance {
    fn code(&self) -> WgslCode {
        WgslCode::new("predicted_clearance", include_str!("predicted_clearance.wgsl"))
            .with_record::<PredictedClearanceHeader>()
    }

    fn write_data(&self, data: &mut WgslData) {
        let r = self.config.radius;
        data.push(PredictedClearanceHeader {
            per_point: self.per_point as u32,
            active_points: self.active as u32,
            radius_squared: r * r,
            weight: self.config.weight,
        });
        data.extend(&self.centres);
    }
}

mppi::wgsl_record! {
    /// What the WGSL form reads before the centres (`x, y, weight` per point and centre).
    struct PredictedClearanceHeader {
        per_point: u32,
        active_points: u32,
        radius_squared: f32,
        weight: f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{named, running_at};
    use mppi::{AgentPredictions, AgentState};

    /// One walker at (t, 0) at point t, with a second mode standing at the origin.
    fn walker() -> AgentPredictions {
        let current = [AgentState::new(0.0, 0.0, 1.0, 0.0)];
        let times = [0.0, 1.0, 2.0];
        let mut agents = AgentPredictions::from_fn(&times, &current, |_, t| AgentState::new(t as f32, 0.0, 1.0, 0.0));
        agents.set_modes(2);
        {
            let (states, weight) = agents.mode_mut(0, 0);
            *weight = 0.75;
            for (t, s) in states.iter_mut().enumerate() {
                *s = AgentState::new(t as f32, 0.0, 1.0, 0.0);
            }
        }
        let (states, weight) = agents.mode_mut(0, 1);
        *weight = 0.25;
        states.iter_mut().for_each(|s| *s = AgentState::new(0.0, 0.0, 0.0, 0.0));
        agents
    }

    fn prepared(points: usize) -> PredictedClearance {
        let mut cost = PredictedClearanceConfig {
            weight: 2.0,
            radius: 1.0,
            points,
        }
        .build()
        .unwrap();
        let agents = walker();
        cost.prepare(&SolveContext::new(0.0, &[0.0; 3]).with_agents(&agents), 3)
            .unwrap();
        cost
    }

    #[test]
    fn each_mode_s_prediction_at_the_point_times_its_weight() {
        let cost = prepared(3);
        // Point 1: the walking mode at (1, 0), the standing one at the origin.
        // (1.5, 0): 2 (0.75 (1 - 0.25) + 0.25 max(0, 1 - 2.25)) = 1.125;
        // (0.5, 0): 2 (0.75 (1 - 0.25) + 0.25 (1 - 0.25)) = 1.5; (1, 2): 0.
        let v = running_at(&cost, 1, &[[1.5, 0.0], [0.5, 0.0], [1.0, 2.0]]);
        assert!(
            (v[0] - 1.125).abs() < 1e-6 && (v[1] - 1.5).abs() < 1e-6 && v[2] == 0.0,
            "{v:?}"
        );
    }

    #[test]
    fn points_past_the_limit_cost_nothing() {
        let cost = prepared(2);
        assert!(running_at(&cost, 1, &[[1.0, 0.0]])[0] > 0.0);
        assert_eq!(running_at(&cost, 2, &[[2.0, 0.0], [0.0, 0.0]]), vec![0.0, 0.0]);
        // A limit past the horizon applies to every point.
        assert!(running_at(&prepared(100), 2, &[[2.0, 0.0]])[0] > 0.0);
    }

    #[test]
    fn bad_fields_are_named() {
        let base = PredictedClearanceConfig {
            weight: 1.0,
            radius: 1.0,
            points: 1,
        };
        for (bad, field) in [
            (
                PredictedClearanceConfig { weight: -1.0, ..base },
                "predicted_clearance.weight",
            ),
            (
                PredictedClearanceConfig { radius: 0.0, ..base },
                "predicted_clearance.radius",
            ),
            (
                PredictedClearanceConfig { points: 0, ..base },
                "predicted_clearance.points",
            ),
        ] {
            assert_eq!(bad.build().unwrap_err().field(), Some(field));
        }
        assert_eq!(named(&base.build().unwrap(), 1, 2), "predicted_clearance.state_dim");
    }
}
