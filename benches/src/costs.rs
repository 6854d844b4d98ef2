//! Built-in cost terms of `mppi-costs` (the state- and control-generic ones, the discs and
//! polygons of `FixedObstacles`, `PathDeviation`, `AgentClearance` and `TerminalGoal`) written
//! again in the lane form, as a user would write them from the docs ([`RealCost`] run by
//! [`LaneCost`]): the reference the `costs` bench sets each built-in beside. `GoalDistance` (a
//! minimum over the horizon) and `Costmap` (a lookup per rollout) have no lane form: a
//! `RealCost` sums its points and has no gather.
//!
//! A lane-form cost returns each point's sum and its wrapper adds it to the accumulator, where
//! the built-ins add each component's share in turn, so the two round differently (the
//! built-ins' own unit tests check their formulas); the bench compares their speed.

use mppi::{AgentPredictions, AgentState, Cost, LaneCost, Real, RealCost, SolveContext};
use mppi_costs::{AgentClearanceConfig, ControlEffort, ControlTracking, FixedObstacles, PathDeviation, PathForm};
use mppi_costs::{StateLimits, StateTracking, TerminalGoal};

/// The state the bench's rollouts have: (x, y, heading, speed).
pub const STATE_DIM: usize = 4;
/// Their controls.
pub const CONTROL_DIM: usize = 2;

const TARGET: [f32; 4] = [1.0, 2.0, 0.0, 0.5];
const WEIGHTS: [f32; 4] = [1.0, 1.0, 0.1, 0.1];
const CONTROL_WEIGHTS: [f32; 2] = [0.5, 2.0];
const CONTROL_TARGET: [f32; 2] = [0.2, -0.1];
const MIN: [f32; 4] = [-1.0, -1.0, f32::NEG_INFINITY, 0.0];
const MAX: [f32; 4] = [1.0, 1.0, f32::INFINITY, 0.8];

/// [`StateTracking`] to (1, 2, 0, 0.5), weights (1, 1, 0.1, 0.1), the heading an angle.
#[derive(Debug, Clone, Copy)]
pub struct LaneTracking;

impl RealCost for LaneTracking {
    fn name(&self) -> &str {
        "state tracking (lane form)"
    }
    #[inline(always)]
    fn running<R: Real>(&self, x: &[R], _u: &[R], _point: usize) -> R {
        let mut sum = R::from(0.0);
        for (i, (&r, &w)) in TARGET.iter().zip(&WEIGHTS).enumerate() {
            let mut e = x[i] - r;
            if i == 2 {
                e = e - ((e * 0.159_154_94 + 0.5).floor() * 6.283_185_5);
            }
            sum += e * e * w;
        }
        sum
    }
}

/// [`ControlEffort`].
#[derive(Debug, Clone, Copy)]
pub struct LaneEffort;

impl RealCost for LaneEffort {
    fn name(&self) -> &str {
        "control effort (lane form)"
    }
    #[inline(always)]
    fn running<R: Real>(&self, _x: &[R], u: &[R], _point: usize) -> R {
        u[0] * u[0] * CONTROL_WEIGHTS[0] + u[1] * u[1] * CONTROL_WEIGHTS[1]
    }
}

/// [`ControlTracking`] to (0.2, -0.1), weights (0.5, 2).
#[derive(Debug, Clone, Copy)]
pub struct LaneControlTracking;

impl RealCost for LaneControlTracking {
    fn name(&self) -> &str {
        "control tracking (lane form)"
    }
    #[inline(always)]
    fn running<R: Real>(&self, _x: &[R], u: &[R], _point: usize) -> R {
        let (a, b) = (u[0] - CONTROL_TARGET[0], u[1] - CONTROL_TARGET[1]);
        a * a * CONTROL_WEIGHTS[0] + b * b * CONTROL_WEIGHTS[1]
    }
}

/// [`StateLimits`]: x and y within +-1, the speed within [0, 0.8], weight 10.
#[derive(Debug, Clone, Copy)]
pub struct LaneLimits;

impl RealCost for LaneLimits {
    fn name(&self) -> &str {
        "state limits (lane form)"
    }
    #[inline(always)]
    fn running<R: Real>(&self, x: &[R], _u: &[R], _point: usize) -> R {
        let mut sum = R::from(0.0);
        for (i, (&lo, &hi)) in MIN.iter().zip(&MAX).enumerate() {
            let (over, under) = ((x[i] - hi).max(R::from(0.0)), (R::from(lo) - x[i]).max(R::from(0.0)));
            sum += over * over + under * under;
        }
        sum * 10.0
    }
}

/// Discs `[x, y, r]` of the [`FixedObstacles`] row, margin 0.2, weight 100.
const DISCS: [[f32; 3]; 3] = [[0.5, 0.5, 0.3], [-1.0, 1.0, 0.5], [1.5, -0.5, 0.4]];

/// [`FixedObstacles`] with three discs: `100 sum_i max(0, 0.2 - d_i)^2`.
#[derive(Debug, Clone, Copy)]
pub struct LaneDiscs;

impl RealCost for LaneDiscs {
    fn name(&self) -> &str {
        "fixed obstacles (lane form)"
    }
    #[inline(always)]
    fn running<R: Real>(&self, x: &[R], _u: &[R], _point: usize) -> R {
        let mut sum = R::from(0.0);
        for [cx, cy, r] in DISCS {
            let (dx, dy) = (x[0] - cx, x[1] - cy);
            let h = (R::from(0.2) - ((dx * dx + dy * dy).sqrt() - r)).max(R::from(0.0));
            sum += h * h;
        }
        sum * 100.0
    }
}

/// Convex polygons of the [`FixedObstacles`] row (a square and a triangle), margin 0.2,
/// weight 100.
const POLYGONS: [&[[f32; 2]]; 2] = [
    &[[0.5, 0.5], [1.0, 0.5], [1.0, 1.0], [0.5, 1.0]],
    &[[-1.5, -1.0], [-0.5, -1.0], [-1.0, 0.0]],
];

/// `max(0, margin - d)^2` of a signed distance `d`.
#[inline(always)]
fn penalty<R: Real>(d: R) -> R {
    let h = (R::from(0.2) - d).max(R::from(0.0));
    h * h
}

/// Distance from (x, y) to the segment from `a` to `b`.
#[inline(always)]
fn segment_distance<R: Real>(x: R, y: R, a: [f32; 2], b: [f32; 2]) -> R {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (px, py) = (x - a[0], y - a[1]);
    let t = ((px * dx + py * dy) * (1.0 / (dx * dx + dy * dy))).clamp(0.0, 1.0);
    let (ex, ey) = (px - t * dx, py - t * dy);
    (ex * ex + ey * ey).sqrt()
}

/// [`FixedObstacles`] with the two polygons: `100 sum_i max(0, 0.2 - d_i)^2`, `d_i` negative
/// inside.
#[derive(Debug, Clone, Copy)]
pub struct LanePolygons;

impl RealCost for LanePolygons {
    fn name(&self) -> &str {
        "fixed polygons (lane form)"
    }
    #[inline(always)]
    fn running<R: Real>(&self, x: &[R], _u: &[R], _point: usize) -> R {
        let mut sum = R::from(0.0);
        for vertices in POLYGONS {
            let (mut distance, mut low, mut high) =
                (R::from(f32::INFINITY), R::from(f32::INFINITY), R::from(-f32::INFINITY));
            for (i, &a) in vertices.iter().enumerate() {
                let b = vertices[(i + 1) % vertices.len()];
                distance = distance.min(segment_distance(x[0], x[1], a, b));
                let cross = (x[1] - a[1]) * (b[0] - a[0]) - (x[0] - a[0]) * (b[1] - a[1]);
                (low, high) = (low.min(cross), high.max(cross));
            }
            let zero = R::from(0.0);
            let inside = low.ge(zero) | high.le(zero);
            sum += penalty(R::select(inside, -distance, distance));
        }
        sum * 100.0
    }
}

/// The path of the [`PathDeviation`] row, its ends not extended, the sum of squares, weight 2.
const PATH: [[f32; 2]; 4] = [[-2.0, -1.0], [0.0, 0.0], [1.0, 2.0], [3.0, 2.5]];

/// [`PathDeviation`]: `2 sum_t min_s d_s(p_t)^2`.
#[derive(Debug, Clone, Copy)]
pub struct LanePath;

impl RealCost for LanePath {
    fn name(&self) -> &str {
        "path deviation (lane form)"
    }
    #[inline(always)]
    fn running<R: Real>(&self, x: &[R], _u: &[R], _point: usize) -> R {
        let mut best = R::from(f32::INFINITY);
        for s in 0..PATH.len() - 1 {
            let d = segment_distance(x[0], x[1], PATH[s], PATH[s + 1]);
            best = best.min(d * d);
        }
        best * 2.0
    }
}

/// Positions of the agents of the [`AgentClearance`](mppi_costs::AgentClearance) row; its
/// radius 0.9 m and weight 50.
const AGENTS: [[f32; 2]; 5] = [[0.5, 0.5], [-1.0, 1.0], [1.5, -0.5], [0.0, -1.5], [2.0, 2.0]];

/// [`AgentClearance`](mppi_costs::AgentClearance): `50 sum_i max(0, 0.81 - |p - h_i|^2)`.
#[derive(Debug, Clone, Copy)]
pub struct LaneAgents;

impl RealCost for LaneAgents {
    fn name(&self) -> &str {
        "agent clearance (lane form)"
    }
    #[inline(always)]
    fn running<R: Real>(&self, x: &[R], _u: &[R], _point: usize) -> R {
        let mut sum = R::from(0.0);
        for [hx, hy] in AGENTS {
            let (dx, dy) = (x[0] - hx, x[1] - hy);
            sum += (R::from(0.81) - (dx * dx + dy * dy)).max(R::from(0.0));
        }
        sum * 50.0
    }
}

/// The built-in [`AgentClearance`](mppi_costs::AgentClearance) prepared with [`AGENTS`]
/// standing still.
fn agent_clearance() -> Box<dyn Cost> {
    let mut cost = AgentClearanceConfig {
        weight: 50.0,
        radius: 0.9,
    }
    .build()
    .expect("valid parameters");
    let current: Vec<AgentState> = AGENTS
        .iter()
        .map(|&position| AgentState {
            position,
            velocity: [0.0, 0.0],
        })
        .collect();
    let mut agents = AgentPredictions::new();
    agents.reset(&[0.0], &current);
    cost.prepare(&SolveContext::new(0.0, &[0.0; STATE_DIM]).with_agents(&agents), 1)
        .expect("finite agents");
    Box::new(cost)
}

/// [`TerminalGoal`] at (1, 2), weight 10.
#[derive(Debug, Clone, Copy)]
pub struct LaneTerminal;

impl RealCost for LaneTerminal {
    fn name(&self) -> &str {
        "terminal goal (lane form)"
    }
    #[inline(always)]
    fn running<R: Real>(&self, _x: &[R], _u: &[R], _point: usize) -> R {
        R::from(0.0)
    }
    #[inline(always)]
    fn terminal<R: Real>(&self, x: &[R]) -> R {
        let (dx, dy) = (x[0] - 1.0, x[1] - 2.0);
        (dx * dx + dy * dy) * 10.0
    }
}

/// A built-in cost term and its lane-form copy, by name.
pub struct CostPair {
    /// The term's `kind`.
    pub name: &'static str,
    /// The built-in.
    pub built_in: Box<dyn Cost>,
    /// The lane-form copy.
    pub lane: Box<dyn Cost>,
}

/// The built-in terms of the bench beside their lane-form copies.
pub fn cost_pairs() -> Vec<CostPair> {
    vec![
        CostPair {
            name: "state_tracking",
            built_in: Box::new(StateTracking::to_state(TARGET.to_vec(), WEIGHTS.to_vec()).with_angles(vec![2])),
            lane: Box::new(LaneCost::new(LaneTracking)),
        },
        CostPair {
            name: "control_effort",
            built_in: Box::new(ControlEffort {
                weights: CONTROL_WEIGHTS.to_vec(),
            }),
            lane: Box::new(LaneCost::new(LaneEffort)),
        },
        CostPair {
            name: "control_tracking",
            built_in: Box::new(ControlTracking {
                target: CONTROL_TARGET.to_vec(),
                weights: CONTROL_WEIGHTS.to_vec(),
            }),
            lane: Box::new(LaneCost::new(LaneControlTracking)),
        },
        CostPair {
            name: "state_limits",
            built_in: Box::new(StateLimits {
                min: MIN.to_vec(),
                max: MAX.to_vec(),
                weight: 10.0,
            }),
            lane: Box::new(LaneCost::new(LaneLimits)),
        },
        CostPair {
            name: "fixed_obstacles",
            built_in: Box::new({
                let mut discs = FixedObstacles::new(100.0, 0.2);
                discs.discs = DISCS.to_vec();
                discs
            }),
            lane: Box::new(LaneCost::new(LaneDiscs)),
        },
        CostPair {
            name: "fixed_polygons",
            built_in: Box::new({
                let mut polygons = FixedObstacles::new(100.0, 0.2);
                polygons.polygons = POLYGONS.iter().map(|p| p.to_vec()).collect();
                polygons
            }),
            lane: Box::new(LaneCost::new(LanePolygons)),
        },
        CostPair {
            name: "path_deviation",
            built_in: Box::new(PathDeviation {
                path: PATH.to_vec(),
                weight: 2.0,
                form: PathForm::SumOfSquares,
                extend_ends: false,
            }),
            lane: Box::new(LaneCost::new(LanePath)),
        },
        CostPair {
            name: "agent_clearance",
            built_in: agent_clearance(),
            lane: Box::new(LaneCost::new(LaneAgents)),
        },
        CostPair {
            name: "terminal_goal",
            built_in: Box::new(TerminalGoal {
                goal: [1.0, 2.0],
                weight: 10.0,
            }),
            lane: Box::new(LaneCost::new(LaneTerminal)),
        },
    ]
}
