//! Circular-orbit prediction: fit a circle to the track and follow it.

use crate::{PredictError, Predictor, PredictorSpec, Track};
use mppi::error::ensure;
use mppi::{AgentState, ConfigError};
use serde::{Deserialize, Serialize};

use crate::ConstantVelocity;

/// Fits a circle (algebraic least squares, Kasa's method) to the last `window` observations
/// and extrapolates at the mean angular rate about its centre. Falls back to constant
/// velocity over the same window when the points are nearly collinear (radius above
/// `max_radius`) or too few (fewer than 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircularOrbit {
    /// Number of most recent observations fitted (at least 3).
    pub window: usize,
    /// Fits with a larger radius (m) are treated as straight lines.
    pub max_radius: f32,
}

impl Default for CircularOrbit {
    fn default() -> Self {
        Self {
            window: 8,
            max_radius: 50.0,
        }
    }
}

/// A fitted orbit: centre, radius, angular rate, and angle at time `t0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// Centre (m).
    pub center: [f64; 2],
    /// Radius (m).
    pub radius: f64,
    /// Angular rate (rad/s).
    pub omega: f64,
    /// Angle at `t0` (rad).
    pub theta0: f64,
    /// Time of the last observation (s).
    pub t0: f64,
}

impl CircularOrbit {
    /// The fitted orbit of the track's last `window` points, or `None` for a line.
    pub fn fit(&self, track: &Track<'_>) -> Result<Option<Orbit>, PredictError> {
        let n = track.validate()?;
        let first = n.saturating_sub(self.window.max(3));
        let pts = &track.positions[first..];
        let times = &track.times[first..];
        if pts.len() < 3 {
            return Ok(None);
        }
        // Centre the data for conditioning, then solve the 3x3 normal equations of
        // x^2 + y^2 = a x + b y + c.
        let m = pts.len() as f64;
        let (mx, my) = pts
            .iter()
            .fold((0.0, 0.0), |(sx, sy), p| (sx + p[0] as f64 / m, sy + p[1] as f64 / m));
        let mut ata = [[0.0f64; 3]; 3];
        let mut atb = [0.0f64; 3];
        for p in pts {
            let (x, y) = (p[0] as f64 - mx, p[1] as f64 - my);
            let row = [x, y, 1.0];
            for i in 0..3 {
                for j in 0..3 {
                    ata[i][j] += row[i] * row[j];
                }
                atb[i] += row[i] * (x * x + y * y);
            }
        }
        let Some([a, b, c]) = solve3(ata, atb) else {
            return Ok(None);
        };
        let (cx, cy) = (a / 2.0, b / 2.0);
        let radius = (c + cx * cx + cy * cy).sqrt();
        if !radius.is_finite() || radius > self.max_radius as f64 {
            return Ok(None);
        }
        let angle = |p: &[f32; 2]| (p[1] as f64 - my - cy).atan2(p[0] as f64 - mx - cx);
        let mut swept = 0.0;
        for w in pts.windows(2) {
            let mut d = angle(&w[1]) - angle(&w[0]);
            d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
            swept += d;
        }
        let span = (times[times.len() - 1] - times[0]) as f64;
        let last = pts[pts.len() - 1];
        Ok(Some(Orbit {
            center: [cx + mx, cy + my],
            radius,
            omega: swept / span,
            theta0: angle(&last),
            t0: times[times.len() - 1] as f64,
        }))
    }
}

/// Solves a 3x3 system by Cramer's rule; `None` when singular.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&a);
    let scale = a.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs())).powi(3);
    if d.abs() <= 1e-12 * scale {
        return None;
    }
    let mut x = [0.0; 3];
    for (col, xi) in x.iter_mut().enumerate() {
        let mut m = a;
        for (row, bi) in b.iter().enumerate() {
            m[row][col] = *bi;
        }
        *xi = det(&m) / d;
    }
    Some(x)
}

impl Predictor for CircularOrbit {
    fn name(&self) -> &str {
        "circular_orbit"
    }

    fn predict(&self, track: &Track<'_>, times: &[f32], out: &mut [AgentState]) -> Result<(), PredictError> {
        crate::check_output(track.id, times, out)?;
        let Some(o) = self.fit(track)? else {
            return ConstantVelocity {
                window: self.window.max(1) - 1,
            }
            .predict(track, times, out);
        };
        for (s, &t) in out.iter_mut().zip(times) {
            let (sn, cs) = (o.theta0 + o.omega * (t as f64 - o.t0)).sin_cos();
            *s = AgentState::new(
                (o.center[0] + o.radius * cs) as f32,
                (o.center[1] + o.radius * sn) as f32,
                (-o.radius * o.omega * sn) as f32,
                (o.radius * o.omega * cs) as f32,
            );
        }
        Ok(())
    }
}

#[typetag::serde(name = "circular_orbit")]
impl PredictorSpec for CircularOrbit {
    fn build(&self) -> Result<Box<dyn Predictor>, ConfigError> {
        ensure(
            self.window >= 3,
            "circular_orbit.window",
            self.window,
            "must be at least 3",
        )?;
        mppi::error::ensure_positive("circular_orbit.max_radius", self.max_radius)?;
        Ok(Box::new(*self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MotionModel;

    #[test]
    fn recovers_a_true_orbit() {
        let truth = MotionModel::Circular {
            center: [4.0, -1.0],
            radius: 1.6,
            omega: 0.6,
            theta0: 0.3,
        };
        let times: Vec<f32> = (0..8).map(|i| i as f32 * 0.4).collect();
        let positions: Vec<[f32; 2]> = times.iter().map(|&t| truth.agent_state(t as f64).position).collect();
        let track = Track {
            id: 0,
            times: &times,
            positions: &positions,
        };
        let orbit = CircularOrbit::default().fit(&track).unwrap().unwrap();
        assert!(
            (orbit.radius - 1.6).abs() < 1e-3 && (orbit.omega - 0.6).abs() < 1e-3,
            "{orbit:?}"
        );
        let mut out = [AgentState::default(); 1];
        CircularOrbit::default().predict(&track, &[6.0], &mut out).unwrap();
        let exact = truth.agent_state(6.0);
        let err = (out[0].position[0] - exact.position[0]).hypot(out[0].position[1] - exact.position[1]);
        assert!(err < 5e-3, "error {err}");
    }

    #[test]
    fn straight_track_falls_back_to_constant_velocity() {
        let times = [0.0, 1.0, 2.0, 3.0];
        let positions = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]];
        let track = Track {
            id: 0,
            times: &times,
            positions: &positions,
        };
        assert_eq!(CircularOrbit::default().fit(&track).unwrap(), None);
        let mut out = [AgentState::default(); 1];
        CircularOrbit::default().predict(&track, &[5.0], &mut out).unwrap();
        assert!((out[0].position[0] - 5.0).abs() < 1e-5 && out[0].position[1].abs() < 1e-6);
    }
}
