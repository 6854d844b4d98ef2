//! Constant-turn-rate prediction: speed and turn rate estimated from the last observations.

use crate::{PredictError, Predictor, PredictorSpec, Track};
use mppi::error::ensure;
use mppi::{AgentState, ConfigError};
use serde::{Deserialize, Serialize};

/// Follows a circular arc at constant speed `v` and turn rate `ω` from the last observed
/// position (a constant turn rate and velocity model, CTRV).
///
/// Estimation from the last `window` intervals (chords) `i` of the track, with duration
/// `dt_i`, length `c_i`, heading `φ_i` and mid time `m_i`:
///
/// - turn rate `ω = Σ wrap(φ_{i+1} - φ_i) / (m_last - m_first)` (consecutive chords of a
///   circle traversed at a constant rate differ in heading by `ω (dt_i + dt_{i+1}) / 2`);
/// - speed `v = Σ c_i g(ω dt_i / 2) / Σ dt_i` with `g(u) = u / sin u` (a chord is shorter than
///   its arc by `sin u / u`);
/// - heading at the last point `θ0 = φ_last + ω dt_last / 2`.
///
/// Prediction at `τ = t - t_last`: `x = x0 + v/ω (sin(θ0 + ωτ) - sin θ0)`,
/// `y = y0 - v/ω (cos(θ0 + ωτ) - cos θ0)`, the straight line `x0 + v τ (cos θ0, sin θ0)` when
/// `|ω| < 1e-9`. Both are exact for tracks sampled from a circle or a line at constant speed.
///
/// With a chord slower than `min_speed` (m/s) in the window, or fewer than 3 observations, the
/// heading is not defined and the turn rate is zero (constant velocity from the last chord; a
/// single observation stands still).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantTurnRate {
    /// Number of observation intervals used (at least 2; default 7, the whole observation of
    /// the standard 8-frame protocol).
    pub window: usize,
    /// Chords slower than this (m/s) make the turn rate zero (default 0.2).
    pub min_speed: f32,
}

impl Default for ConstantTurnRate {
    fn default() -> Self {
        Self {
            window: 7,
            min_speed: 0.2,
        }
    }
}

/// Estimated motion: last time and position, speed, heading at the last point, turn rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnEstimate {
    /// Time of the last observation (s).
    pub t0: f64,
    /// Last observed position (m).
    pub position: [f64; 2],
    /// Speed along the arc (m/s).
    pub speed: f64,
    /// Heading at the last observation (rad).
    pub heading: f64,
    /// Turn rate (rad/s, counter-clockwise positive).
    pub turn_rate: f64,
}

/// Wraps an angle into (-π, π].
fn wrap(a: f64) -> f64 {
    a - std::f64::consts::TAU * (a / std::f64::consts::TAU).round()
}

/// `u / sin u`, 1 at 0; `u` clamped to |u| <= π/2.
fn arc_over_chord(u: f64) -> f64 {
    let u = u.abs().min(std::f64::consts::FRAC_PI_2);
    if u < 1e-6 { 1.0 + u * u / 6.0 } else { u / u.sin() }
}

impl ConstantTurnRate {
    /// Speed, heading and turn rate from the track's last `window` intervals.
    pub fn estimate(&self, track: &Track<'_>) -> Result<TurnEstimate, PredictError> {
        let n = track.validate()?;
        let p = |i: usize| [f64::from(track.positions[i][0]), f64::from(track.positions[i][1])];
        let t = |i: usize| f64::from(track.times[i]);
        let last = n - 1;
        let position = p(last);
        if n == 1 {
            return Ok(TurnEstimate {
                t0: t(last),
                position,
                speed: 0.0,
                heading: 0.0,
                turn_rate: 0.0,
            });
        }
        // Chords first..last-1, chord i from point i to point i + 1.
        let first = (last - 1).saturating_sub(self.window.max(2) - 1);
        let chord = |i: usize| {
            let (a, b) = (p(i), p(i + 1));
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            (dx.hypot(dy), dy.atan2(dx), t(i + 1) - t(i))
        };
        let chords: Vec<(f64, f64, f64)> = (first..last).map(chord).collect();
        let slow = chords.iter().any(|&(c, _, dt)| c < f64::from(self.min_speed) * dt);
        let turn_rate = if chords.len() < 2 || slow {
            0.0
        } else {
            let swept: f64 = chords.windows(2).map(|w| wrap(w[1].1 - w[0].1)).sum();
            let mid = |i: usize| 0.5 * (t(i) + t(i + 1));
            swept / (mid(last - 1) - mid(first))
        };
        let (length, duration) = chords.iter().fold((0.0, 0.0), |(l, d), &(c, _, dt)| {
            (l + c * arc_over_chord(turn_rate * dt / 2.0), d + dt)
        });
        let (_, phi, dt_last) = chords[chords.len() - 1];
        let speed = if slow && chords.len() >= 2 {
            // Constant velocity from the last chord.
            chords[chords.len() - 1].0 / dt_last
        } else {
            length / duration
        };
        Ok(TurnEstimate {
            t0: t(last),
            position,
            speed,
            heading: phi + turn_rate * dt_last / 2.0,
            turn_rate,
        })
    }
}

impl TurnEstimate {
    /// The predicted state at absolute time `t`.
    pub fn state_at(&self, t: f64) -> AgentState {
        let tau = t - self.t0;
        let (v, w, th) = (self.speed, self.turn_rate, self.heading);
        let th1 = th + w * tau;
        let (x, y) = if w.abs() < 1e-9 {
            (
                self.position[0] + v * tau * th.cos(),
                self.position[1] + v * tau * th.sin(),
            )
        } else {
            (
                self.position[0] + v / w * (th1.sin() - th.sin()),
                self.position[1] - v / w * (th1.cos() - th.cos()),
            )
        };
        AgentState::new(x as f32, y as f32, (v * th1.cos()) as f32, (v * th1.sin()) as f32)
    }
}

impl Predictor for ConstantTurnRate {
    fn name(&self) -> &str {
        "constant_turn_rate"
    }

    fn predict(&self, track: &Track<'_>, times: &[f32], out: &mut [AgentState]) -> Result<(), PredictError> {
        crate::check_output(track.id, times, out)?;
        let e = self.estimate(track)?;
        for (o, &t) in out.iter_mut().zip(times) {
            *o = e.state_at(f64::from(t));
        }
        Ok(())
    }
}

#[typetag::serde(name = "constant_turn_rate")]
impl PredictorSpec for ConstantTurnRate {
    fn build(&self) -> Result<Box<dyn Predictor>, ConfigError> {
        ensure(
            self.window >= 2,
            "constant_turn_rate.window",
            self.window,
            "must be at least 2",
        )?;
        mppi::error::ensure_non_negative("constant_turn_rate.min_speed", self.min_speed)?;
        Ok(Box::new(*self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arc(center: [f64; 2], radius: f64, omega: f64, theta0: f64, t: f64) -> [f64; 2] {
        let a = theta0 + omega * t;
        [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
    }

    #[test]
    fn circular_arc_is_extrapolated_exactly() {
        for (omega, window) in [(0.6, 2), (-0.9, 2), (0.6, 7), (-0.3, 4)] {
            let (c, r, th0) = ([2.0, -1.0], 3.0, 0.4);
            let times: Vec<f32> = (0..8).map(|i| i as f32 * 0.4).collect();
            let positions: Vec<[f32; 2]> = times
                .iter()
                .map(|&t| arc(c, r, omega, th0, f64::from(t)).map(|v| v as f32))
                .collect();
            let track = Track {
                id: 0,
                times: &times,
                positions: &positions,
            };
            let p = ConstantTurnRate {
                window,
                min_speed: 0.05,
            };
            let e = p.estimate(&track).unwrap();
            assert!((e.turn_rate - omega).abs() < 1e-4, "{e:?}");
            assert!((e.speed - r * omega.abs()).abs() < 1e-4, "{e:?}");
            let future: Vec<f32> = (8..20).map(|i| i as f32 * 0.4).collect();
            let mut out = vec![AgentState::default(); future.len()];
            p.predict(&track, &future, &mut out).unwrap();
            for (o, &t) in out.iter().zip(&future) {
                let q = arc(c, r, omega, th0, f64::from(t));
                let err = (f64::from(o.position[0]) - q[0]).hypot(f64::from(o.position[1]) - q[1]);
                assert!(err < 1e-4, "omega {omega} window {window} t {t}: error {err}");
                let speed = f64::from(o.velocity[0]).hypot(f64::from(o.velocity[1]));
                assert!((speed - r * omega.abs()).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn straight_line_is_extrapolated_exactly() {
        let times = [0.0, 0.4, 0.8, 1.2];
        let positions = [[0.0, 1.0], [0.4, 1.2], [0.8, 1.4], [1.2, 1.6]];
        let track = Track {
            id: 3,
            times: &times,
            positions: &positions,
        };
        let mut out = [AgentState::default(); 2];
        ConstantTurnRate::default()
            .predict(&track, &[1.6, 2.2], &mut out)
            .unwrap();
        for (o, t) in out.iter().zip([1.6f32, 2.2]) {
            assert!(
                (o.position[0] - t).abs() < 1e-5 && (o.position[1] - (1.0 + 0.5 * t)).abs() < 1e-5,
                "{o:?}"
            );
            assert!((o.velocity[0] - 1.0).abs() < 1e-5 && (o.velocity[1] - 0.5).abs() < 1e-5);
        }
    }

    #[test]
    fn degenerate_tracks_and_specs() {
        let mut out = [AgentState::default(); 1];
        let one = Track {
            id: 1,
            times: &[2.0],
            positions: &[[1.0, 2.0]],
        };
        ConstantTurnRate::default().predict(&one, &[5.0], &mut out).unwrap();
        assert_eq!(out[0], AgentState::new(1.0, 2.0, 0.0, 0.0));
        // Standing still, then a step: no heading for the first chord, constant velocity.
        let stop = Track {
            id: 2,
            times: &[0.0, 1.0, 2.0],
            positions: &[[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]],
        };
        ConstantTurnRate::default().predict(&stop, &[3.0], &mut out).unwrap();
        assert!((out[0].position[0] - 2.0).abs() < 1e-6 && out[0].position[1].abs() < 1e-6);
        let bad = Track {
            id: 7,
            times: &[1.0, 1.0],
            positions: &[[0.0, 0.0], [1.0, 0.0]],
        };
        assert_eq!(
            ConstantTurnRate::default().predict(&bad, &[5.0], &mut out),
            Err(PredictError::BadTimes { id: 7 })
        );
        assert!(ConstantTurnRate::default().build().is_ok());
        assert!(
            ConstantTurnRate {
                window: 1,
                min_speed: 0.0
            }
            .build()
            .is_err()
        );
        assert!(
            ConstantTurnRate {
                window: 2,
                min_speed: -1.0
            }
            .build()
            .is_err()
        );
    }
}
