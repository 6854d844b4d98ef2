//! The rollout kernel shared by every CPU backend: sample, integrate and cost one chunk.

use crate::config::RolloutPoints;
use crate::math::clip;
use crate::problem::Problem;
use crate::problem::{Batch, BatchMut};
use crate::sampling::{Generator, NoiseKey, NoiseLayout, with_generator};
use crate::sampling::{MAX_CHANNELS, NoiseShape};

/// The noise of one solve around its nominal.
#[derive(Debug, Clone, Copy)]
pub struct Sampling<'a> {
    /// The solve's key.
    pub key: NoiseKey,
    /// Where each draw lives in the counter space.
    pub layout: NoiseLayout,
    /// Covariance and time correlation of the noise.
    pub shape: &'a NoiseShape,
    /// Per-channel scale of the shaped noise (the CEM spread; ones otherwise).
    pub spread: &'a [f32],
    /// Rollout 0 is the nominal itself, without noise (predictive sampling).
    pub nominal_first: bool,
}

/// Everything needed to evaluate rollouts of one solve. Read-only, shared across threads.
#[derive(Clone, Copy)]
pub struct RolloutJob<'a> {
    /// Dynamics and costs (already prepared for this solve).
    pub problem: &'a Problem,
    /// Current state.
    pub state: &'a [f32],
    /// Nominal controls, time-major (`horizon * channels`).
    pub nominal: &'a [f32],
    /// The command applied last, before the first of the horizon's controls: the controls of
    /// "the step before" the first step (see [`Batch::previous`]), clipped to the bounds.
    pub previous_command: &'a [f32],
    /// Noise around the nominal; `None` evaluates the nominal itself.
    pub sampling: Option<Sampling<'a>>,
    /// Control-cost gradient `gamma Sigma^-1 u_t` per step (time-major), if the term is on.
    pub control_cost: Option<&'a [f32]>,
    /// Lower control bounds.
    pub control_min: &'a [f32],
    /// Upper control bounds.
    pub control_max: &'a [f32],
    /// Number of controls and of costed points.
    pub horizon: usize,
    /// Which states are costed.
    pub points: RolloutPoints,
    /// Time step (s).
    pub dt: f32,
}

/// Scratch buffers of one chunk; owned by a backend and reused across solves.
#[derive(Debug, Clone)]
pub struct Workspace {
    capacity: usize,
    state: Vec<f32>,
    control: Vec<f32>,
    /// The controls of the step before; swapped with `control` after each step.
    previous: Vec<f32>,
    /// AR(1) state of the noise per channel.
    noise: Vec<f32>,
    acc: Vec<f32>,
    control_cost: Vec<f32>,
    /// 0 while a rollout's states and controls are finite, NaN once one is not.
    finite: Vec<f32>,
    /// The clipped controls of every step, `[t][channel][rollout]`, when kept.
    history: Vec<f32>,
}

impl Workspace {
    /// Buffers for chunks of up to `capacity` rollouts of `problem`.
    pub fn new(problem: &Problem, capacity: usize) -> Self {
        let d = problem.dynamics();
        Self {
            capacity,
            state: vec![0.0; d.state_dim() * capacity],
            control: vec![0.0; d.control_dim() * capacity],
            previous: vec![0.0; d.control_dim() * capacity],
            noise: vec![0.0; d.control_dim() * capacity],
            acc: vec![0.0; problem.costs().len() * capacity],
            control_cost: vec![0.0; capacity],
            finite: vec![0.0; capacity],
            history: Vec::new(),
        }
    }

    /// Buffers that also keep the clipped controls of `horizon` steps, so that the weighted
    /// update reads them instead of regenerating the noise.
    pub fn with_control_history(problem: &Problem, capacity: usize, horizon: usize) -> Self {
        let history = vec![0.0; horizon * problem.dynamics().control_dim() * capacity];
        Self {
            history,
            ..Self::new(problem, capacity)
        }
    }

    /// Adds `sum_j weights[j] u_j` over the `len` rollouts of the last chunk to `update`
    /// (time-major), rollouts in order; rollouts of weight 0 are skipped.
    pub fn accumulate_weighted(&self, weights: &[f32], update: &mut [f64]) {
        // Blocks of values kept in registers, rollouts inside: each value still sums its
        // rollouts in order, as independent chains rather than one chain through memory.
        const BLOCK: usize = 8;
        let (len, values) = (weights.len(), update.len());
        for first in (0..values).step_by(BLOCK) {
            let valid = BLOCK.min(values - first);
            let mut sums = [0.0f64; BLOCK];
            sums[..valid].copy_from_slice(&update[first..first + valid]);
            // Past the last value, re-read it; those sums are dropped. Rows as slices of the
            // weights' length, so that indexing them by a weight's index needs no bounds check.
            let rows: [&[f32]; BLOCK] = std::array::from_fn(|i| {
                let start = (first + i).min(values - 1) * len;
                &self.history[start..start + len]
            });
            for (j, &w) in weights.iter().enumerate() {
                if w > 0.0 {
                    let w = f64::from(w);
                    for (sum, row) in sums.iter_mut().zip(rows) {
                        *sum += w * f64::from(row[j]);
                    }
                }
            }
            update[first..first + valid].copy_from_slice(&sums[..valid]);
        }
    }

    /// The state buffer and the two control buffers (a step's and the step's before), the memory every [`Batch`] the kernel gives the parts
    /// points into (a chunk of `len` rollouts uses their first `dim * len` values). They keep
    /// their addresses for the workspace's life, so a backend that lends views of the batches
    /// can tell its own memory from another's.
    pub fn batch_buffers(&self) -> [&[f32]; 3] {
        [&self.state, &self.control, &self.previous]
    }

    /// Largest chunk these buffers hold.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Finished value of cost term `term` for rollout `k` of the last chunk of `len` rollouts.
    pub fn term(&self, term: usize, k: usize, len: usize) -> f32 {
        self.acc[term * len + k]
    }

    /// The control-cost term of rollout `k` of the last chunk.
    pub fn control_cost(&self, k: usize) -> f32 {
        self.control_cost[k]
    }
}

impl RolloutJob<'_> {
    /// Writes the clipped controls of step `t` for rollouts `first..first + n`; channels `2j`
    /// and `2j + 1` share one Box-Muller pair.
    #[inline]
    fn fill_controls(&self, first: usize, t: usize, control: &mut [f32], last_noise: &mut [f32], n: usize) {
        let nu = self.control_min.len();
        let mean = &self.nominal[t * nu..(t + 1) * nu];
        let Some(s) = self.sampling else {
            for (ch, column) in control.chunks_exact_mut(n).enumerate() {
                column.fill(clip(mean[ch], self.control_min[ch], self.control_max[ch]));
            }
            return;
        };
        let white = s.shape.is_white_diagonal();
        // The generator is chosen here, once per step and chunk, not per draw.
        if s.shape.draws().is_plain() {
            with_generator!(s.key.generator(), G => self.fill_normals::<G>(s, first, t, control, n));
        } else {
            with_generator!(s.key.generator(), G => fill_draws::<G>(s, first, t, control, n));
        }
        if !white {
            s.shape.shape_columns(t, control, last_noise, n);
            for (ch, column) in control.chunks_exact_mut(n).enumerate() {
                let (m, g, lo, hi) = (mean[ch], s.spread[ch], self.control_min[ch], self.control_max[ch]);
                crate::math::vectorized(
                    #[inline(always)]
                    || column.iter_mut().for_each(|u| *u = clip(m + g * *u, lo, hi)),
                );
            }
        }
        if s.nominal_first && first == 0 {
            for (ch, column) in control.chunks_exact_mut(n).enumerate() {
                column[0] = clip(mean[ch], self.control_min[ch], self.control_max[ch]);
            }
        }
    }

    /// Plain normals of step `t` into `control` with `G`, the key's generator: for white
    /// diagonal noise the clipped controls right away (the fast path), otherwise the raw
    /// normals, shaped by the caller.
    #[inline(always)]
    fn fill_normals<G: Generator>(&self, s: Sampling<'_>, first: usize, t: usize, control: &mut [f32], n: usize) {
        let nu = self.control_min.len();
        let mean = &self.nominal[t * nu..(t + 1) * nu];
        let white = s.shape.is_white_diagonal();
        // Mean, scale and bounds of a channel: raw normals unless white.
        let params = |ch: usize| {
            if white {
                (
                    mean[ch],
                    s.shape.sigma(ch) * s.spread[ch],
                    self.control_min[ch],
                    self.control_max[ch],
                )
            } else {
                (0.0, 1.0, f32::NEG_INFINITY, f32::INFINITY)
            }
        };
        for (pair, columns) in control.chunks_mut(2 * n).enumerate() {
            let (c0, c1) = (2 * pair, 2 * pair + 1);
            let (first_column, second_column) = columns.split_at_mut(n);
            let base = s.layout.counter(first as u32, t as u32, c0 as u32);
            let stride = s.layout.rollout_stride();
            let (m0, s0, lo0, hi0) = params(c0);
            if second_column.is_empty() {
                crate::math::vectorized(
                    #[inline(always)]
                    || {
                        for (j, u0) in first_column.iter_mut().enumerate() {
                            let (z0, _) = G::normal_pair(s.key, base.wrapping_add(j as u32 * stride));
                            *u0 = clip(m0 + s0 * z0, lo0, hi0);
                        }
                    },
                );
            } else {
                let (m1, s1, lo1, hi1) = params(c1);
                crate::math::vectorized(
                    #[inline(always)]
                    || {
                        for (j, (u0, u1)) in first_column.iter_mut().zip(second_column.iter_mut()).enumerate() {
                            let (z0, z1) = G::normal_pair(s.key, base.wrapping_add(j as u32 * stride));
                            *u0 = clip(m0 + s0 * z0, lo0, hi0);
                            *u1 = clip(m1 + s1 * z1, lo1, hi1);
                        }
                    },
                );
            }
        }
    }

    /// Writes the clipped controls of rollout `k` (time-major, `horizon * channels`) into `out`
    /// (for the weighted update); the same numbers as the chunked kernel.
    pub fn rollout_controls(&self, k: usize, out: &mut [f32]) {
        let nu = self.control_min.len();
        let mut z = [0.0f32; MAX_CHANNELS];
        let mut last_noise = [0.0f32; MAX_CHANNELS];
        let sampling = self.sampling.filter(|s| !(s.nominal_first && k == 0));
        for (t, step) in out.chunks_exact_mut(nu).enumerate() {
            let mean = &self.nominal[t * nu..(t + 1) * nu];
            let Some(s) = sampling else {
                for (ch, u) in step.iter_mut().enumerate() {
                    *u = clip(mean[ch], self.control_min[ch], self.control_max[ch]);
                }
                continue;
            };
            for pair in (0..nu).step_by(2) {
                let (z0, z1) = s.shape.draw_pair(s.key, s.layout, k as u32, t as u32, pair as u32);
                z[pair] = z0;
                if pair + 1 < nu {
                    z[pair + 1] = z1;
                }
            }
            if s.shape.is_white_diagonal() {
                for (ch, u) in step.iter_mut().enumerate() {
                    *u = clip(
                        mean[ch] + s.shape.sigma(ch) * s.spread[ch] * z[ch],
                        self.control_min[ch],
                        self.control_max[ch],
                    );
                }
            } else {
                s.shape.shape(t, &mut z[..nu], &mut last_noise[..nu]);
                for (ch, u) in step.iter_mut().enumerate() {
                    *u = clip(
                        mean[ch] + s.spread[ch] * z[ch],
                        self.control_min[ch],
                        self.control_max[ch],
                    );
                }
            }
        }
    }

    /// Adds the control-cost term of step `t` to `acc`: `sum_ch g_ch (u_ch - mean_ch)`.
    #[inline]
    fn accumulate_control_cost(&self, t: usize, control: &[f32], acc: &mut [f32], n: usize) {
        let Some(gradient) = self.control_cost else { return };
        let nu = self.control_min.len();
        for (ch, column) in control.chunks_exact(n).enumerate() {
            let (g, m) = (gradient[t * nu + ch], self.nominal[t * nu + ch]);
            for (a, u) in acc.iter_mut().zip(column) {
                *a += g * (u - m);
            }
        }
    }

    /// Evaluates rollouts `first..first + costs.len()` into `costs`, calling `observe(point,
    /// states)` at every costed point. Per-term values stay in `ws` (see [`Workspace::term`]).
    ///
    /// A rollout with a non-finite state or control at any step gets cost NaN, whatever its
    /// cost terms made of it (a min over the horizon ignores NaN), so the weights exclude it.
    ///
    /// Each rollout's arithmetic is independent of the chunk it is in, so results are
    /// bit-identical for any chunking.
    pub fn evaluate_observed(
        &self,
        first: usize,
        ws: &mut Workspace,
        costs: &mut [f32],
        mut observe: impl FnMut(usize, &Batch<'_>),
    ) {
        let n = costs.len();
        assert!(
            n > 0 && n <= ws.capacity,
            "chunk of {n} rollouts exceeds workspace of {}",
            ws.capacity
        );
        let dynamics = self.problem.dynamics();
        let terms = self.problem.costs();
        let (nx, nu) = (dynamics.state_dim(), dynamics.control_dim());
        let state = &mut ws.state[..nx * n];
        for (column, &x0) in state.chunks_exact_mut(n).zip(self.state) {
            column.fill(x0);
        }
        let finite = &mut ws.finite[..n];
        finite.fill(0.0);
        flag_non_finite(state, finite);
        // Two control buffers trade places after each step, so the step before's stay readable.
        let (mut control, mut previous) = (&mut ws.control[..nu * n], &mut ws.previous[..nu * n]);
        for (ch, column) in previous.chunks_exact_mut(n).enumerate() {
            column.fill(clip(
                self.previous_command[ch],
                self.control_min[ch],
                self.control_max[ch],
            ));
        }
        let last_noise = &mut ws.noise[..nu * n];
        let control_cost = &mut ws.control_cost[..n];
        control_cost.fill(0.0);
        let acc = &mut ws.acc[..terms.len() * n];
        for (column, term) in acc.chunks_exact_mut(n).zip(terms) {
            column.fill(term.initial());
        }
        let cost_point = |t: usize,
                          state: &[f32],
                          [control, previous]: [&[f32]; 2],
                          acc: &mut [f32],
                          observe: &mut dyn FnMut(usize, &Batch<'_>)| {
            let xs = Batch::new(state, n);
            let us = Batch::new(control, n).with_previous(Batch::new(previous, n));
            observe(t, &xs);
            for (term, a) in terms.iter().zip(acc.chunks_exact_mut(n)) {
                term.running(t, &xs, &us, a);
            }
        };
        let keep = !ws.history.is_empty();
        for t in 0..self.horizon {
            self.fill_controls(first, t, control, last_noise, n);
            flag_non_finite(control, finite);
            if keep {
                ws.history[t * nu * n..(t + 1) * nu * n].copy_from_slice(control);
            }
            self.accumulate_control_cost(t, control, control_cost, n);
            match self.points {
                RolloutPoints::FromCurrent => {
                    cost_point(t, state, [control, previous], acc, &mut observe);
                    if t + 1 < self.horizon {
                        dynamics.step(&mut BatchMut::new(state, n), &Batch::new(control, n), self.dt);
                        flag_non_finite(state, finite);
                    }
                }
                RolloutPoints::AfterEachControl => {
                    dynamics.step(&mut BatchMut::new(state, n), &Batch::new(control, n), self.dt);
                    flag_non_finite(state, finite);
                    cost_point(t, state, [control, previous], acc, &mut observe);
                }
            }
            std::mem::swap(&mut control, &mut previous);
        }
        let final_state = Batch::new(state, n);
        for (term, a) in terms.iter().zip(acc.chunks_exact_mut(n)) {
            term.terminal(&final_state, a);
            term.finish(a);
        }
        costs.fill(0.0);
        for a in acc.chunks_exact(n) {
            for (c, v) in costs.iter_mut().zip(a) {
                *c += v;
            }
        }
        if self.control_cost.is_some() {
            for (c, v) in costs.iter_mut().zip(control_cost.iter()) {
                *c += v;
            }
        }
        for (c, f) in costs.iter_mut().zip(finite.iter()) {
            if f.is_nan() {
                *c = f32::NAN;
            }
        }
    }

    /// [`RolloutJob::evaluate_observed`] without an observer: the hot path.
    pub fn evaluate(&self, first: usize, ws: &mut Workspace, costs: &mut [f32]) {
        self.evaluate_observed(first, ws, costs, |_, _| {});
    }
}

/// The raw draws of step `t` (log-normal factors, FIR taps or knots) for rollouts
/// `first..first + n` into `control` with `G`, the key's generator, shaped by the caller. Each
/// term's pairs are added to every rollout's column in one vectorised pass, in
/// [`crate::sampling::Draws::pair`]'s order, so the sums are its bit for bit.
fn fill_draws<G: Generator>(s: Sampling<'_>, first: usize, t: usize, control: &mut [f32], n: usize) {
    let draws = s.shape.draws();
    for (pair, columns) in control.chunks_mut(2 * n).enumerate() {
        let at = |step: u32| s.layout.counter(first as u32, step, 2 * pair as u32);
        let Some(terms) = draws.terms(t as u32) else {
            add_pairs::<G>(s, at(t as u32), None, columns, n);
            continue;
        };
        columns.fill(0.0);
        for (step, w) in terms {
            add_pairs::<G>(s, at(step), Some(w), columns, n);
        }
        if let Some(scale) = draws.scale(t as u32) {
            columns.iter_mut().for_each(|u| *u *= scale);
        }
    }
}

/// The pairs of rollouts `0..n` from counter `base` (one rollout stride apart) into the two
/// columns of `columns` (one for the last of an odd number of channels): stored, or with a
/// weight `w`, added as `w * pair`.
#[inline(always)]
fn add_pairs<G: Generator>(s: Sampling<'_>, base: u32, w: Option<f32>, columns: &mut [f32], n: usize) {
    let (draws, stride) = (s.shape.draws(), s.layout.rollout_stride());
    let (c0, c1) = columns.split_at_mut(n);
    // A closure is not inlined into the vectorised function for sure; this fn is.
    #[inline(always)]
    fn pair_of<G: Generator>(draws: &crate::sampling::Draws, s: &Sampling<'_>, counter: u32) -> (f32, f32) {
        draws.at_with::<G>(s.key, counter)
    }
    let pair = |j: usize| pair_of::<G>(draws, &s, base.wrapping_add(j as u32 * stride));
    crate::math::vectorized(
        #[inline(always)]
        || match (w, c1.is_empty()) {
            (None, true) => c0.iter_mut().enumerate().for_each(|(j, u0)| *u0 = pair(j).0),
            (None, false) => c0.iter_mut().zip(c1.iter_mut()).enumerate().for_each(|(j, (u0, u1))| {
                (*u0, *u1) = pair(j);
            }),
            (Some(w), true) => c0.iter_mut().enumerate().for_each(|(j, u0)| *u0 += w * pair(j).0),
            (Some(w), false) => c0.iter_mut().zip(c1.iter_mut()).enumerate().for_each(|(j, (u0, u1))| {
                let (x, y) = pair(j);
                *u0 += w * x;
                *u1 += w * y;
            }),
        },
    );
}

/// Makes `flags[k]` NaN where a value of rollout `k` in `columns` (column-major, one column
/// of `flags.len()` rollouts per component) is not finite: `v - v` is 0 for a finite `v` and
/// NaN otherwise, so the check has no branch and vectorises. Finite values leave `flags` 0.
#[inline]
#[allow(clippy::eq_op, reason = "v - v is the finiteness test")]
fn flag_non_finite(columns: &[f32], flags: &mut [f32]) {
    // One dispatch for all the columns: this runs twice per step and chunk.
    crate::math::vectorized(
        #[inline(always)]
        || {
            for column in columns.chunks_exact(flags.len()) {
                for (f, &v) in flags.iter_mut().zip(column) {
                    *f += v - v;
                }
            }
        },
    );
}

#[cfg(test)]
mod tests {
    use std::sync::{Arc, Mutex};

    use super::*;
    use crate::NoiseSettings;
    use crate::config::MppiConfig;
    use crate::sampling::NoiseGenerator;
    use crate::sampling::{Interpolation, NoiseKnots};
    use crate::{FnCost, FnDynamics};

    /// The controls the kernel applies equal those the update regenerates, for every noise
    /// shape (white, time-correlated, correlated channels, normal-log-normal, coloured, on
    /// knots), with and without a CEM spread and the unperturbed nominal as rollout 0, with
    /// either generator.
    #[test]
    fn kernel_and_regenerated_controls_agree() {
        let seen = Arc::new(Mutex::new(vec![0.0f32; 0]));
        let record = seen.clone();
        let model = FnDynamics::new("three", 1, 3, |x: &mut [f32], u: &[f32], dt| {
            x[0] += (u[0] + u[1] + u[2]) * dt
        })
        .unwrap();
        let cost = FnCost::new("record", move |_x: &[f32], u: &[f32], _t| {
            record.lock().unwrap().extend_from_slice(u);
            0.0
        });
        let problem = Problem::new(model).with_cost(cost);
        let base = MppiConfig {
            samples: 1,
            horizon: 6,
            ..MppiConfig::for_bounds(&[-1.0; 3], &[1.0; 3])
        };
        let covariance = vec![vec![0.2, 0.05, 0.0], vec![0.05, 0.3, 0.1], vec![0.0, 0.1, 0.25]];
        let configs = [
            MppiConfig {
                noise: NoiseSettings {
                    time_correlation: 0.0,
                    ..base.noise.clone()
                },
                ..base.clone()
            },
            base.clone(),
            MppiConfig {
                noise: NoiseSettings {
                    covariance: Some(covariance.clone()),
                    sigma: vec![0.2f32.sqrt(), 0.3f32.sqrt(), 0.5],
                    ..base.noise.clone()
                },
                ..base.clone()
            },
            MppiConfig {
                noise: NoiseSettings {
                    log_normal_sigma: 0.4,
                    time_correlation: 0.0,
                    ..base.noise.clone()
                },
                ..base.clone()
            },
            MppiConfig {
                noise: NoiseSettings {
                    log_normal_sigma: 0.4,
                    ..base.noise.clone()
                },
                ..base.clone()
            },
            MppiConfig {
                noise: NoiseSettings {
                    colour_exponent: 1.0,
                    time_correlation: 0.0,
                    ..base.noise.clone()
                },
                ..base.clone()
            },
            MppiConfig {
                noise: NoiseSettings {
                    knots: Some(NoiseKnots {
                        count: 3,
                        interpolation: Interpolation::ZeroOrderHold,
                        nominal: false,
                    }),
                    time_correlation: 0.0,
                    ..base.noise.clone()
                },
                ..base.clone()
            },
            MppiConfig {
                noise: NoiseSettings {
                    knots: Some(NoiseKnots {
                        count: 4,
                        interpolation: Interpolation::CatmullRom,
                        nominal: false,
                    }),
                    log_normal_sigma: 0.3,
                    covariance: Some(covariance.clone()),
                    sigma: vec![0.2f32.sqrt(), 0.3f32.sqrt(), 0.5],
                    ..base.noise.clone()
                },
                ..base.clone()
            },
            MppiConfig {
                noise: NoiseSettings {
                    colour_exponent: 1.5,
                    log_normal_sigma: 0.3,
                    time_correlation: 0.0,
                    covariance: Some(covariance),
                    sigma: vec![0.2f32.sqrt(), 0.3f32.sqrt(), 0.5],
                    ..base.noise.clone()
                },
                ..base.clone()
            },
        ];
        let nominal: Vec<f32> = (0..18).map(|i| 0.1 * (i as f32).sin()).collect();
        let generators = [NoiseGenerator::Standard, NoiseGenerator::Fast];
        for (config, generator) in configs.iter().flat_map(|c| generators.map(|g| (c, g))) {
            let shape = config.sampling_plan().unwrap().shape;
            for (spread, nominal_first) in [([1.0; 3], false), ([0.5, 2.0, 0.25], true)] {
                let job = RolloutJob {
                    problem: &problem,
                    state: &[0.0],
                    nominal: &nominal,
                    previous_command: &[0.0; 3],
                    sampling: Some(Sampling {
                        key: NoiseKey::new(3, 1).with_generator(generator),
                        layout: NoiseLayout::new(4, 6, 3).unwrap(),
                        shape: &shape,
                        spread: &spread,
                        nominal_first,
                    }),
                    control_cost: None,
                    control_min: &config.control_min,
                    control_max: &config.control_max,
                    horizon: 6,
                    points: config.quirks.rollout_points,
                    dt: 0.1,
                };
                let mut ws = Workspace::new(&problem, 4);
                for k in 0..4 {
                    seen.lock().unwrap().clear();
                    job.evaluate(k, &mut ws, &mut [0.0]);
                    let mut regenerated = vec![0.0; 18];
                    job.rollout_controls(k, &mut regenerated);
                    assert_eq!(*seen.lock().unwrap(), regenerated, "rollout {k}");
                    assert_eq!(k == 0 && nominal_first, regenerated == nominal, "rollout {k}");
                }
            }
        }
    }

    /// Linear knots: each step's noise is the interpolation of the draws at the two knots
    /// around it, clipped after interpolation.
    #[test]
    fn knotted_noise_interpolates_the_knot_draws_and_is_clipped_after() {
        let model = FnDynamics::new("one", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
        let problem = Problem::new(model);
        let config = {
            let base = MppiConfig::for_bounds(&[-1.0], &[1.0]);
            MppiConfig {
                horizon: 7,
                noise: NoiseSettings {
                    sigma: vec![2.0],
                    time_correlation: 0.0,
                    knots: Some(NoiseKnots {
                        count: 3,
                        interpolation: Interpolation::Linear,
                        nominal: false,
                    }),
                    ..base.noise
                },
                ..base
            }
        };
        let shape = config.sampling_plan().unwrap().shape;
        let (key, layout) = (NoiseKey::new(2, 3), NoiseLayout::new(8, 7, 1).unwrap());
        let job = RolloutJob {
            problem: &problem,
            state: &[0.0],
            nominal: &[0.1; 7],
            previous_command: &[0.0; 1],
            sampling: Some(Sampling {
                key,
                layout,
                shape: &shape,
                spread: &[1.0],
                nominal_first: false,
            }),
            control_cost: None,
            control_min: &config.control_min,
            control_max: &config.control_max,
            horizon: 7,
            points: config.quirks.rollout_points,
            dt: 0.1,
        };
        let mut clipped = 0;
        for k in 0..8u32 {
            let mut got = [0.0; 7];
            job.rollout_controls(k as usize, &mut got);
            // Knots at steps 0, 3 and 6.
            let d: Vec<f32> = (0..3).map(|j| key.normal_pair(layout.counter(k, j, 0)).0).collect();
            for (t, u) in got.iter().enumerate() {
                let (i, f) = ((t / 3).min(1), (t as f32 / 3.0 - (t / 3).min(1) as f32));
                let want = 0.1 + 2.0 * ((1.0 - f) * d[i] + f * d[i + 1]);
                assert!(
                    (u - want.clamp(-1.0, 1.0)).abs() < 1e-5,
                    "rollout {k} step {t}: {u} vs {want}"
                );
                clipped += usize::from(want.abs() > 1.0);
            }
        }
        assert!(
            clipped > 0,
            "some interpolated controls left the bounds and were clipped"
        );
    }

    /// The CEM spread scales each channel's noise about the nominal.
    #[test]
    fn the_spread_scales_each_channel_of_the_noise() {
        let model = FnDynamics::new("two", 1, 2, |x: &mut [f32], u: &[f32], dt| x[0] += (u[0] + u[1]) * dt).unwrap();
        let problem = Problem::new(model);
        let config = {
            let base = MppiConfig::for_bounds(&[-100.0; 2], &[100.0; 2]);
            MppiConfig {
                horizon: 3,
                noise: NoiseSettings {
                    sigma: vec![1.0, 1.0],
                    ..base.noise
                },
                ..base
            }
        };
        let shape = config.sampling_plan().unwrap().shape;
        let controls = |spread: &[f32]| {
            let job = RolloutJob {
                problem: &problem,
                state: &[0.0],
                nominal: &[0.5; 6],
                previous_command: &[0.0; 2],
                sampling: Some(Sampling {
                    key: NoiseKey::new(1, 0),
                    layout: NoiseLayout::new(1, 3, 2).unwrap(),
                    shape: &shape,
                    spread,
                    nominal_first: false,
                }),
                control_cost: None,
                control_min: &config.control_min,
                control_max: &config.control_max,
                horizon: 3,
                points: config.quirks.rollout_points,
                dt: 0.1,
            };
            let mut out = [0.0; 6];
            job.rollout_controls(0, &mut out);
            out
        };
        let (one, scaled) = (controls(&[1.0, 1.0]), controls(&[3.0, 0.0]));
        for (i, (a, b)) in one.iter().zip(scaled).enumerate() {
            let want = if i % 2 == 0 { 0.5 + 3.0 * (a - 0.5) } else { 0.5 };
            assert!(
                (b - want).abs() <= 4e-6 * want.abs().max(1.0),
                "value {i}: {b} vs {want}"
            );
        }
    }

    /// Every batch the kernel gives the parts lies in [`Workspace::batch_buffers`]: states in
    /// the first, a step's controls and the step before's in the other two, whatever the
    /// chunk's length.
    #[test]
    fn batches_lie_in_the_batch_buffers() {
        type Ranges = Vec<[std::ops::Range<usize>; 3]>;
        fn range(b: &Batch<'_>) -> std::ops::Range<usize> {
            let s = b.as_slice().as_ptr_range();
            s.start as usize..s.end as usize
        }
        struct Record(Arc<Mutex<Ranges>>);
        impl crate::Cost for Record {
            fn name(&self) -> &str {
                "record"
            }
            fn running(&self, _point: usize, state: &Batch<'_>, control: &Batch<'_>, _acc: &mut [f32]) {
                let previous = control.previous().expect("a step's controls know the step before's");
                self.0
                    .lock()
                    .unwrap()
                    .push([range(state), range(control), range(&previous)]);
            }
        }
        let seen = Arc::new(Mutex::new(Ranges::new()));
        let model = FnDynamics::new("two", 2, 1, |x: &mut [f32], u: &[f32], dt| x[0] += (x[1] + u[0]) * dt).unwrap();
        let problem = Problem::new(model).with_cost(Record(seen.clone()));
        let config = MppiConfig {
            samples: 5,
            horizon: 3,
            ..MppiConfig::for_bounds(&[-1.0], &[1.0])
        };
        let job = RolloutJob {
            problem: &problem,
            state: &[0.5, -0.5],
            nominal: &[0.0; 3],
            previous_command: &[0.0; 1],
            sampling: None,
            control_cost: None,
            control_min: &config.control_min,
            control_max: &config.control_max,
            horizon: 3,
            points: config.quirks.rollout_points,
            dt: 0.1,
        };
        let mut ws = Workspace::new(&problem, 5);
        let buffers: Vec<_> = ws.batch_buffers().iter().map(|b| range(&Batch::new(b, 5))).collect();
        assert_eq!(buffers[0].len(), 2 * 5 * 4, "two components of five rollouts, in bytes");
        for n in [5, 2] {
            seen.lock().unwrap().clear();
            job.evaluate(0, &mut ws, &mut vec![0.0; n]);
            let seen = seen.lock().unwrap();
            assert_eq!(seen.len(), 3, "one running call per point");
            // The two control buffers trade places after each step.
            for (t, [state, control, previous]) in seen.iter().enumerate() {
                assert_eq!((state.start, state.len()), (buffers[0].start, 2 * n * 4));
                assert_eq!((control.start, control.len()), (buffers[1 + t % 2].start, n * 4));
                assert_eq!((previous.start, previous.len()), (buffers[2 - t % 2].start, n * 4));
            }
        }
    }
}
