//! The rollout kernel shared by every CPU backend: sample, integrate and cost one chunk.

use crate::batch::{Batch, BatchMut};
use crate::config::RolloutPoints;
use crate::math::clip;
use crate::noise::{NoiseKey, NoiseLayout};
use crate::problem::Problem;

/// The noise of one solve around its nominal.
#[derive(Debug, Clone, Copy)]
pub struct Sampling<'a> {
    /// The solve's key.
    pub key: NoiseKey,
    /// Where each draw lives in the counter space.
    pub layout: NoiseLayout,
    /// Standard deviation per channel.
    pub sigma: &'a [f32],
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
    /// Noise around the nominal; `None` evaluates the nominal itself.
    pub sampling: Option<Sampling<'a>>,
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
    acc: Vec<f32>,
}

impl Workspace {
    /// Buffers for chunks of up to `capacity` rollouts of `problem`.
    pub fn new(problem: &Problem, capacity: usize) -> Self {
        let d = problem.dynamics();
        Self {
            capacity,
            state: vec![0.0; d.state_dim() * capacity],
            control: vec![0.0; d.control_dim() * capacity],
            acc: vec![0.0; problem.costs().len() * capacity],
        }
    }

    /// Largest chunk these buffers hold.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Finished value of cost term `term` for rollout `k` of the last chunk of `len` rollouts.
    pub fn term(&self, term: usize, k: usize, len: usize) -> f32 {
        self.acc[term * len + k]
    }
}

impl RolloutJob<'_> {
    /// Writes the clipped controls of step `t` for rollouts `first..first + n`; channels `2j`
    /// and `2j + 1` share one Box-Muller pair.
    #[inline]
    fn fill_controls(&self, first: usize, t: usize, control: &mut [f32], n: usize) {
        let nu = self.control_min.len();
        let mean = &self.nominal[t * nu..(t + 1) * nu];
        let clip_channel = |ch: usize, u: f32| clip(u, self.control_min[ch], self.control_max[ch]);
        let Some(s) = self.sampling else {
            for (ch, column) in control.chunks_exact_mut(n).enumerate() {
                column.fill(clip_channel(ch, mean[ch]));
            }
            return;
        };
        for (pair, columns) in control.chunks_mut(2 * n).enumerate() {
            let (c0, c1) = (2 * pair, 2 * pair + 1);
            let (first_column, second_column) = columns.split_at_mut(n);
            let (m0, s0, lo0, hi0) = (mean[c0], s.sigma[c0], self.control_min[c0], self.control_max[c0]);
            let base = s.layout.counter(first as u32, t as u32, c0 as u32);
            let stride = s.layout.rollout_stride();
            if second_column.is_empty() {
                crate::simd::vectorized(
                    #[inline(always)]
                    || {
                        for (j, u0) in first_column.iter_mut().enumerate() {
                            let (z0, _) = s.key.normal_pair(base.wrapping_add(j as u32 * stride));
                            *u0 = clip(m0 + s0 * z0, lo0, hi0);
                        }
                    },
                );
            } else {
                let (m1, s1, lo1, hi1) = (mean[c1], s.sigma[c1], self.control_min[c1], self.control_max[c1]);
                crate::simd::vectorized(
                    #[inline(always)]
                    || {
                        for (j, (u0, u1)) in first_column.iter_mut().zip(second_column.iter_mut()).enumerate() {
                            let (z0, z1) = s.key.normal_pair(base.wrapping_add(j as u32 * stride));
                            *u0 = clip(m0 + s0 * z0, lo0, hi0);
                            *u1 = clip(m1 + s1 * z1, lo1, hi1);
                        }
                    },
                );
            }
        }
    }

    /// Writes the clipped controls of rollout `k` (time-major, `horizon * channels`) into `out`
    /// (for the weighted update).
    pub fn rollout_controls(&self, k: usize, out: &mut [f32]) {
        let nu = self.control_min.len();
        for (t, step) in out.chunks_exact_mut(nu).enumerate() {
            for pair in (0..nu).step_by(2) {
                let (z0, z1) = match self.sampling {
                    Some(s) => s.key.normal_pair(s.layout.counter(k as u32, t as u32, pair as u32)),
                    None => (0.0, 0.0),
                };
                let sigma = |ch: usize| self.sampling.map_or(0.0, |s| s.sigma[ch]);
                for (ch, z) in [(pair, z0), (pair + 1, z1)] {
                    if ch < nu {
                        let u = self.nominal[t * nu + ch] + sigma(ch) * z;
                        step[ch] = clip(u, self.control_min[ch], self.control_max[ch]);
                    }
                }
            }
        }
    }

    /// Evaluates rollouts `first..first + costs.len()` into `costs`, calling `observe(point,
    /// states)` at every costed point. Per-term values stay in `ws` (see [`Workspace::term`]).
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
        let control = &mut ws.control[..nu * n];
        let acc = &mut ws.acc[..terms.len() * n];
        for (column, term) in acc.chunks_exact_mut(n).zip(terms) {
            column.fill(term.initial());
        }
        let cost_point =
            |t: usize, state: &[f32], control: &[f32], acc: &mut [f32], observe: &mut dyn FnMut(usize, &Batch<'_>)| {
                let (xs, us) = (Batch::new(state, n), Batch::new(control, n));
                observe(t, &xs);
                for (term, a) in terms.iter().zip(acc.chunks_exact_mut(n)) {
                    term.running(t, &xs, &us, a);
                }
            };
        for t in 0..self.horizon {
            self.fill_controls(first, t, control, n);
            match self.points {
                RolloutPoints::FromCurrent => {
                    cost_point(t, state, control, acc, &mut observe);
                    if t + 1 < self.horizon {
                        dynamics.step(&mut BatchMut::new(state, n), &Batch::new(control, n), self.dt);
                    }
                }
                RolloutPoints::AfterEachControl => {
                    dynamics.step(&mut BatchMut::new(state, n), &Batch::new(control, n), self.dt);
                    cost_point(t, state, control, acc, &mut observe);
                }
            }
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
    }

    /// [`RolloutJob::evaluate_observed`] without an observer: the hot path.
    pub fn evaluate(&self, first: usize, ws: &mut Workspace, costs: &mut [f32]) {
        self.evaluate_observed(first, ws, costs, |_, _| {});
    }
}
