//! More than one hypothesis per agent: constant velocity, constant turn rate and stopping, each
//! a mode of the predictions with a weight.
//!
//! [`Hypotheses`] fills every agent with the three modes of [`Mode`], in that order
//! ([`AgentPredictions::set_modes`]): mode 0 is the constant-velocity prediction, so a reader
//! of a single prediction ([`AgentPredictions::agent`], [`Predictor::predict`]) sees what
//! [`ConstantVelocity`] would give. The weights are fixed priors, or with a
//! [`ModeLikelihood`] the priors times each mode's likelihood on the track's latest
//! observations, normalised per agent.
//!
//! ```
//! use mppi::{AgentPredictions, AgentState};
//! use mppi_predictors::{Hypotheses, Predictor, Track};
//! let track = Track { id: 0, times: &[0.0, 1.0], positions: &[[0.0, 0.0], [1.0, 0.0]] };
//! let mut agents = AgentPredictions::new();
//! agents.reset(&[2.0], &[AgentState::default()]);
//! Hypotheses::default().predict_all(&[track], &mut agents).unwrap();
//! assert_eq!(agents.modes(), 3);
//! // Constant velocity, then the turn (none on a two-point track), then stopping at 1 m/s^2.
//! assert_eq!(agents.at_mode(0, 0, 0).position, [2.0, 0.0]);
//! assert_eq!(agents.at_mode(0, 1, 0).position, [2.0, 0.0]);
//! assert_eq!(agents.at_mode(0, 2, 0).position, [1.5, 0.0]);
//! ```

use crate::{ConstantTurnRate, ConstantVelocity, PredictError, Predictor, PredictorSpec, Track};
use mppi::error::{ensure, ensure_non_negative, ensure_positive};
use mppi::{AgentPredictions, AgentState, ConfigError};
use serde::{Deserialize, Serialize};

/// The modes of [`Hypotheses`], in their order in the predictions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// [`ConstantVelocity`] (mode 0).
    ConstantVelocity,
    /// [`ConstantTurnRate`] (mode 1).
    ConstantTurnRate,
    /// The constant-velocity estimate slowing at a constant deceleration to rest (mode 2).
    Stopping,
}

impl Mode {
    /// Every mode, in order.
    pub const ALL: [Self; 3] = [Self::ConstantVelocity, Self::ConstantTurnRate, Self::Stopping];
}

/// The prior weight of each mode (non-negative, summing to one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeWeights {
    /// Constant velocity.
    pub constant_velocity: f32,
    /// Constant turn rate.
    pub constant_turn_rate: f32,
    /// Stopping.
    pub stopping: f32,
}

impl ModeWeights {
    /// The weights in mode order.
    pub fn to_array(self) -> [f32; 3] {
        [self.constant_velocity, self.constant_turn_rate, self.stopping]
    }
}

impl Default for ModeWeights {
    /// Constant velocity 0.6, the others 0.2 each: the single-hypothesis predictor's mode
    /// keeps most of the weight (a prior, not fitted).
    fn default() -> Self {
        Self {
            constant_velocity: 0.6,
            constant_turn_rate: 0.2,
            stopping: 0.2,
        }
    }
}

/// Weights from each mode's recent error: the track without its last `lag` observations is
/// predicted at their times by each mode, and mode `m`'s weight is its prior times the
/// likelihood `exp(-E_m / (2 sigma^2))`, `E_m` the sum over those observations of the squared
/// distance between prediction and observation (an isotropic Gaussian error of spread
/// `sigma` per coordinate, independent between observations), normalised per agent. A track
/// with fewer than `lag + 2` observations keeps the priors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeLikelihood {
    /// Observations held out (at least 1).
    pub lag: usize,
    /// Standard deviation of a mode's error per coordinate (m, positive): at least the
    /// observation noise.
    pub sigma: f32,
}

/// Three hypotheses per agent ([`Mode`]): constant velocity, constant turn rate, and stopping
/// at `deceleration`, weighted by `weights` (and the [`ModeLikelihood`] when given).
///
/// The stopping mode starts from the constant-velocity estimate (position `p`, velocity `v`,
/// speed `s = |v|`, direction `u = v / s`, at the last observation's time) and slows at
/// `d = deceleration`: `tau` seconds later (tau > 0) its speed is `max(s - d tau, 0)` and its
/// position `p + u (s tau - d tau^2 / 2)` until rest at `tau = s / d`, then
/// `p + u s^2 / (2 d)`; before the last observation it is the constant-velocity line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Hypotheses {
    /// The constant-velocity mode, also the stopping mode's start.
    pub constant_velocity: ConstantVelocity,
    /// The constant-turn-rate mode.
    pub constant_turn_rate: ConstantTurnRate,
    /// The constant-turn-rate mode reads every `turn_stride`-th observation counted back from
    /// the last (at least 1; default 1, all): with noisy observations at a high rate, short
    /// chords make the headings, and so the turn rate, mostly noise.
    pub turn_stride: usize,
    /// The stopping mode's deceleration (m/s^2, positive; default 1, a pedestrian walking at
    /// 1.3 m/s stops in 1.3 s over 0.85 m).
    pub deceleration: f32,
    /// The prior weights.
    pub weights: ModeWeights,
    /// Weights updated from each mode's recent error (default: none, the priors).
    pub likelihood: Option<ModeLikelihood>,
}

impl Default for Hypotheses {
    fn default() -> Self {
        Self {
            constant_velocity: ConstantVelocity::default(),
            constant_turn_rate: ConstantTurnRate::default(),
            turn_stride: 1,
            deceleration: 1.0,
            weights: ModeWeights::default(),
            likelihood: None,
        }
    }
}

impl Hypotheses {
    /// Writes mode `mode`'s predicted state at each of `times` into `out`.
    pub fn predict_mode(
        &self,
        mode: Mode,
        track: &Track<'_>,
        times: &[f32],
        out: &mut [AgentState],
    ) -> Result<(), PredictError> {
        match mode {
            Mode::ConstantVelocity => self.constant_velocity.predict(track, times, out),
            Mode::ConstantTurnRate if self.turn_stride > 1 => {
                let n = track.validate()?;
                // Every stride-th observation counted back from the latest, in time order.
                let kept = || (0..n).rev().step_by(self.turn_stride).rev();
                let thinned_times: Vec<f32> = kept().map(|k| track.times[k]).collect();
                let thinned: Vec<[f32; 2]> = kept().map(|k| track.positions[k]).collect();
                let thinned_track = Track {
                    times: &thinned_times,
                    positions: &thinned,
                    ..*track
                };
                self.constant_turn_rate.predict(&thinned_track, times, out)
            }
            Mode::ConstantTurnRate => self.constant_turn_rate.predict(track, times, out),
            Mode::Stopping => {
                crate::check_output(track.id, times, out)?;
                let (t0, p, v) = self.constant_velocity.estimate(track)?;
                for (o, &t) in out.iter_mut().zip(times) {
                    *o = stopping(p, v, self.deceleration, t - t0);
                }
                Ok(())
            }
        }
    }

    /// The weight of each mode for `track`: the priors, times the likelihood when configured
    /// (see [`ModeLikelihood`]), normalised to sum to one.
    pub fn mode_weights(&self, track: &Track<'_>) -> Result<[f32; 3], PredictError> {
        let prior = self.weights.to_array();
        let Some(l) = self.likelihood else {
            return Ok(prior);
        };
        let n = track.validate()?;
        if n < l.lag + 2 {
            return Ok(prior);
        }
        let cut = n - l.lag;
        let past = Track {
            times: &track.times[..cut],
            positions: &track.positions[..cut],
            ..*track
        };
        let mut out = vec![AgentState::default(); l.lag];
        let mut log_w = [0.0f64; 3];
        for (lw, mode) in log_w.iter_mut().zip(Mode::ALL) {
            self.predict_mode(mode, &past, &track.times[cut..], &mut out)?;
            let error: f64 = out
                .iter()
                .zip(&track.positions[cut..])
                .map(|(o, q)| {
                    let (dx, dy) = (o.position[0] - q[0], o.position[1] - q[1]);
                    f64::from(dx * dx + dy * dy)
                })
                .sum();
            *lw = -error / (2.0 * f64::from(l.sigma).powi(2));
        }
        // Normalised in f64 from the largest log-likelihood, so no weight underflows to a
        // zero sum.
        let top = log_w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let raw: [f64; 3] = std::array::from_fn(|m| f64::from(prior[m]) * (log_w[m] - top).exp());
        let sum: f64 = raw.iter().sum();
        if sum > 0.0 {
            Ok([0, 1, 2].map(|m| (raw[m] / sum) as f32))
        } else {
            Ok(prior)
        }
    }
}

/// The stopping mode's state `tau` seconds after the estimate `(p, v)` at deceleration `d`.
fn stopping(p: [f32; 2], v: [f32; 2], d: f32, tau: f32) -> AgentState {
    let speed = v[0].hypot(v[1]);
    if tau <= 0.0 || speed == 0.0 {
        return AgentState::new(p[0] + v[0] * tau, p[1] + v[1] * tau, v[0], v[1]);
    }
    let u = [v[0] / speed, v[1] / speed];
    let moving = tau.min(speed / d);
    let travelled = speed * moving - 0.5 * d * moving * moving;
    let now = (speed - d * tau).max(0.0);
    AgentState::new(p[0] + u[0] * travelled, p[1] + u[1] * travelled, u[0] * now, u[1] * now)
}

impl Predictor for Hypotheses {
    fn name(&self) -> &str {
        "hypotheses"
    }

    /// The constant-velocity mode (mode 0).
    fn predict(&self, track: &Track<'_>, times: &[f32], out: &mut [AgentState]) -> Result<(), PredictError> {
        self.predict_mode(Mode::ConstantVelocity, track, times, out)
    }

    /// Every agent gets the three modes, in [`Mode`] order, with [`Hypotheses::mode_weights`].
    fn predict_all(&self, tracks: &[Track<'_>], agents: &mut AgentPredictions) -> Result<(), PredictError> {
        crate::predictor::check_tracks(tracks, agents)?;
        agents.set_modes(Mode::ALL.len());
        for (i, track) in tracks.iter().enumerate() {
            let weights = self.mode_weights(track)?;
            for (m, mode) in Mode::ALL.into_iter().enumerate() {
                let (times, out, weight) = agents.times_and_mode_mut(i, m);
                self.predict_mode(mode, track, times, out)?;
                *weight = weights[m];
            }
        }
        Ok(())
    }
}

#[typetag::serde(name = "hypotheses")]
impl PredictorSpec for Hypotheses {
    fn build(&self) -> Result<Box<dyn Predictor>, ConfigError> {
        self.constant_velocity.build()?;
        self.constant_turn_rate.build()?;
        ensure(
            self.turn_stride >= 1,
            "hypotheses.turn_stride",
            self.turn_stride,
            "must be at least 1",
        )?;
        ensure_positive("hypotheses.deceleration", self.deceleration)?;
        let w = self.weights.to_array();
        for (name, v) in ["constant_velocity", "constant_turn_rate", "stopping"].iter().zip(w) {
            ensure_non_negative(&format!("hypotheses.weights.{name}"), v)?;
        }
        let sum: f32 = w.iter().sum();
        ensure((sum - 1.0).abs() <= 1e-4, "hypotheses.weights", sum, "must sum to one")?;
        if let Some(l) = self.likelihood {
            ensure(l.lag >= 1, "hypotheses.likelihood.lag", l.lag, "must be at least 1")?;
            ensure_positive("hypotheses.likelihood.sigma", l.sigma)?;
        }
        Ok(Box::new(*self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A walker along +x at 1 m/s, observed at 0, 0.5, ..., 1.5 s.
    fn walker() -> (Vec<f32>, Vec<[f32; 2]>) {
        let times = vec![0.0, 0.5, 1.0, 1.5];
        let positions = times.iter().map(|&t| [t, 0.0]).collect();
        (times, positions)
    }

    #[test]
    fn the_modes_are_the_hand_computed_trajectories_with_the_prior_weights() {
        let (times, positions) = walker();
        let track = Track {
            id: 0,
            times: &times,
            positions: &positions,
        };
        let mut agents = AgentPredictions::new();
        agents.reset(&[2.0, 2.5, 3.5], &[AgentState::default()]);
        let h = Hypotheses {
            deceleration: 0.5,
            ..Hypotheses::default()
        };
        h.predict_all(&[track], &mut agents).unwrap();
        assert_eq!(agents.modes(), 3);
        let at = |m: usize| -> Vec<[f32; 2]> { agents.mode(0, m).0.iter().map(|s| s.position).collect() };
        // Constant velocity and the turn (a straight track: zero rate) at 1 m/s from x = 1.5.
        assert_eq!(at(0), [[2.0, 0.0], [2.5, 0.0], [3.5, 0.0]]);
        for (p, x) in at(1).iter().zip([2.0, 2.5, 3.5]) {
            assert!((p[0] - x).abs() < 1e-5 && p[1].abs() < 1e-5, "{p:?}");
        }
        // Stopping at 0.5 m/s^2 from 1 m/s: tau 0.5 s: 0.5 - 0.0625; tau 1: 1 - 0.25; at rest
        // after 2 s, 1 m on: x = 2.5 at tau 2.
        assert_eq!(at(2), [[1.5 + 0.4375, 0.0], [1.5 + 0.75, 0.0], [2.5, 0.0]]);
        let speeds: Vec<f32> = agents.mode(0, 2).0.iter().map(|s| s.velocity[0]).collect();
        assert_eq!(speeds, [0.75, 0.5, 0.0]);
        let weights: Vec<f32> = (0..3).map(|m| agents.weight(0, m)).collect();
        assert_eq!(weights, [0.6, 0.2, 0.2]);
        assert!((weights.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        agents.check_finite().unwrap();
        // A single prediction is the constant-velocity mode.
        let mut one = [AgentState::default(); 1];
        h.predict(&track, &[2.0], &mut one).unwrap();
        assert_eq!(one[0], agents.at(0, 0));
    }

    #[test]
    fn the_likelihood_weights_the_mode_that_explained_the_latest_observations() {
        // Walks at 1 m/s for 1 s, then stands still for the last two observations.
        let times = [0.0, 0.5, 1.0, 1.5, 2.0];
        let positions = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 0.0]];
        let track = Track {
            id: 3,
            times: &times,
            positions: &positions,
        };
        let h = Hypotheses {
            constant_velocity: ConstantVelocity { window: 2 },
            deceleration: 2.0,
            likelihood: Some(ModeLikelihood { lag: 2, sigma: 0.5 }),
            ..Hypotheses::default()
        };
        // Held out: 1.5 and 2.0 s. From x = 1 at 1 m/s, constant velocity predicts 1.5 and
        // 2.0 (E = 0.25 + 1); the turn the same (straight); stopping at 2 m/s^2 rests after
        // 0.5 s at 1.25 (E = 2 * 0.0625). Likelihoods exp(-E / 0.5).
        let w = h.mode_weights(&track).unwrap();
        let (cv, stop) = ((-1.25f64 / 0.5).exp(), (-0.125f64 / 0.5).exp());
        let raw = [0.6 * cv, 0.2 * cv, 0.2 * stop];
        let sum: f64 = raw.iter().sum();
        for (got, hand) in w.iter().zip(raw) {
            assert!((f64::from(*got) - hand / sum).abs() < 1e-4, "{w:?}");
        }
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(w[2] > 0.5, "{w:?}");
        // Too short a track for the held-out observations: the priors.
        let short = Track {
            times: &times[..3],
            positions: &positions[..3],
            ..track
        };
        assert_eq!(h.mode_weights(&short).unwrap(), [0.6, 0.2, 0.2]);
    }

    #[test]
    fn the_turn_mode_reads_every_stride_th_observation() {
        // On a circle of radius 2 at 0.5 rad/s, sampled every 0.2 s, with the observations
        // between every second one pushed off the circle: with stride 2 the turn mode sees the
        // circle only (observations 0.0, 0.4, 0.8, 1.2 s, counted back from the last).
        let on = |t: f32| [2.0 * (0.5 * t).cos(), 2.0 * (0.5 * t).sin()];
        let times: Vec<f32> = (0..7).map(|k| 0.2 * k as f32).collect();
        let positions: Vec<[f32; 2]> = times
            .iter()
            .enumerate()
            .map(|(k, &t)| if k % 2 == 1 { [on(t)[0] + 0.3, on(t)[1]] } else { on(t) })
            .collect();
        let track = Track {
            id: 0,
            times: &times,
            positions: &positions,
        };
        let h = Hypotheses {
            turn_stride: 2,
            ..Hypotheses::default()
        };
        let mut out = [AgentState::default(); 1];
        h.predict_mode(Mode::ConstantTurnRate, &track, &[2.0], &mut out)
            .unwrap();
        let hand = on(2.0);
        let err = (out[0].position[0] - hand[0]).hypot(out[0].position[1] - hand[1]);
        assert!(err < 1e-4, "{out:?} vs {hand:?}");
        let every = Hypotheses::default();
        every
            .predict_mode(Mode::ConstantTurnRate, &track, &[2.0], &mut out)
            .unwrap();
        assert!((out[0].position[0] - hand[0]).hypot(out[0].position[1] - hand[1]) > 0.05);
    }

    #[test]
    fn bad_specs_are_named() {
        assert!(Hypotheses::default().build().is_ok());
        let field = |h: Hypotheses| h.build().err().and_then(|e| e.field().map(str::to_owned));
        let bad = |f: &dyn Fn(&mut Hypotheses)| {
            let mut h = Hypotheses::default();
            f(&mut h);
            field(h)
        };
        assert_eq!(
            bad(&|h| h.deceleration = 0.0).as_deref(),
            Some("hypotheses.deceleration")
        );
        assert_eq!(
            bad(&|h| h.weights.stopping = 0.5).as_deref(),
            Some("hypotheses.weights")
        );
        assert_eq!(
            bad(&|h| h.weights.stopping = -0.2).as_deref(),
            Some("hypotheses.weights.stopping")
        );
        assert_eq!(
            bad(&|h| h.likelihood = Some(ModeLikelihood { lag: 0, sigma: 1.0 })).as_deref(),
            Some("hypotheses.likelihood.lag")
        );
        assert_eq!(
            bad(&|h| h.constant_velocity.window = 0).as_deref(),
            Some("constant_velocity.window")
        );
    }
}
