//! The paper's solve written plainly: one rollout at a time, libm math, no chunking.
//!
//! It draws the same counter-based noise words as the optimised path (the Box-Muller transform
//! here uses libm), integrates the unicycle, and sums the paper's goal, terminal, path and PGIF
//! terms with the paper's weights, then weighs and updates as the paper preset does.

use mppi::sampling::{NoiseKey, NoiseLayout, half_open_unit, open_unit};
use mppi::{AgentPredictions, MppiConfig};

const GOAL: [f32; 2] = [14.0, 0.0];

/// Box-Muller with libm.
fn normal_pair(key: NoiseKey, counter: u32) -> (f32, f32) {
    let (a, b) = key.words(counter);
    let r = (-2.0 * open_unit(a).ln()).sqrt();
    let theta = std::f32::consts::TAU * half_open_unit(b);
    (r * theta.cos(), r * theta.sin())
}

/// Clipped control `(t, ch)` of rollout `k`.
fn control(c: &MppiConfig, key: NoiseKey, layout: NoiseLayout, nominal: &[f32], k: usize, t: usize, ch: usize) -> f32 {
    let (z0, z1) = normal_pair(key, layout.counter(k as u32, t as u32, ch as u32));
    let z = if ch % 2 == 1 { z1 } else { z0 };
    (nominal[t * 2 + ch] + c.noise.sigma[ch] * z).clamp(c.control_min[ch], c.control_max[ch])
}

/// The paper's PGIF kernel with libm.
fn pgif(x: f32, y: f32, agents: &AgentPredictions, t: usize) -> f32 {
    let mut sum = 0.0;
    for i in 0..agents.len() {
        let a = agents.at(i, t);
        let s = a.velocity[0].hypot(a.velocity[1]) + 1e-6;
        let (ux, uy) = (a.velocity[0] / s, a.velocity[1] / s);
        let (dx, dy) = (x - a.position[0], y - a.position[1]);
        let along = dx * ux + dy * uy;
        let across = -dx * uy + dy * ux;
        let sp = if along >= 0.0 { 1.2 + 0.5 * s } else { 0.5 };
        sum += (-0.5 * ((along / sp).powi(2) + (across / 0.6).powi(2))).exp();
    }
    sum
}

/// Cost of every rollout of solve `solve_index` from `state` around `nominal` (paper preset:
/// points from the current state, predictions one step ahead already in `agents`).
pub fn rollout_costs(
    c: &MppiConfig,
    state: [f32; 3],
    nominal: &[f32],
    solve_index: u64,
    agents: &AgentPredictions,
    out: &mut [f32],
) {
    let key = NoiseKey::new(c.seed, solve_index);
    let layout = NoiseLayout::new(c.samples, c.horizon, 2).expect("valid layout");
    for (k, cost) in out.iter_mut().enumerate() {
        let [mut x, mut y, mut psi] = state;
        let (mut goal, mut path, mut human) = (f32::INFINITY, 0.0f32, 0.0f32);
        for t in 0..c.horizon {
            goal = goal.min((x - GOAL[0]).hypot(y - GOAL[1]));
            path += y * y;
            human += pgif(x, y, agents, t);
            if t + 1 < c.horizon {
                let (v, w) = (
                    control(c, key, layout, nominal, k, t, 0),
                    control(c, key, layout, nominal, k, t, 1),
                );
                psi += w * c.dt;
                x += v * psi.cos() * c.dt;
                y += v * psi.sin() * c.dt;
            }
        }
        let terminal = (x - GOAL[0]).powi(2) + (y - GOAL[1]).powi(2);
        *cost = 1000.0 * goal + 1000.0 * terminal + 5000.0 * path.sqrt() + 1e6 * human;
    }
}

/// One full solve: costs, softmin weights, and the new nominal `clip(sum w u / divisor)`.
pub fn solve(
    c: &MppiConfig,
    state: [f32; 3],
    nominal: &mut [f32],
    solve_index: u64,
    agents: &AgentPredictions,
    costs: &mut [f32],
) {
    rollout_costs(c, state, nominal, solve_index, agents, costs);
    let min = costs.iter().copied().fold(f32::INFINITY, f32::min);
    let weights: Vec<f64> = costs
        .iter()
        .map(|&s| (-f64::from(s - min) / f64::from(c.temperature)).exp())
        .collect();
    let total: f64 = weights.iter().sum();
    let key = NoiseKey::new(c.seed, solve_index);
    let layout = NoiseLayout::new(c.samples, c.horizon, 2).expect("valid layout");
    let mut update = vec![0.0f64; nominal.len()];
    for (k, w) in weights.iter().enumerate() {
        for (i, u) in update.iter_mut().enumerate() {
            *u += w / total * f64::from(control(c, key, layout, nominal, k, i / 2, i % 2));
        }
    }
    for (i, (n, u)) in nominal.iter_mut().zip(update).enumerate() {
        *n = ((u / f64::from(c.quirks.update_divisor)) as f32).clamp(c.control_min[i % 2], c.control_max[i % 2]);
    }
}
