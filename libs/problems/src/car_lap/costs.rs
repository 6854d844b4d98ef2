//! The lap's cost terms, batched: each sees a chunk of rollouts as one slice per state
//! component and loops over it inside [`mppi::math::vectorized`].
//!
//! State components are the kinematic bicycle's `(x, y, psi, v)`.

use mppi::error::{ConfigError, ensure};
use mppi::{Batch, Cost, math};

use crate::car_lap::track::{Obstacle, Track};

fn check_state(name: &str, state_dim: usize, needed: usize) -> Result<(), ConfigError> {
    ensure(
        state_dim >= needed,
        &format!("{name}.state_dim"),
        state_dim,
        "needs the bicycle's state (x, y, psi, v)",
    )
}

/// Keeps the car on the track: per point, `weight * max(0, |e| - (limit - margin))^2`, plus
/// `crash` where `|e| > limit`, with `e` the lateral offset from the centreline and `limit`
/// the largest offset of the car's centre at which its body is still inside the edges.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackBoundary {
    /// The track.
    pub track: Track,
    /// Largest allowed |lateral offset| of the car's centre (m).
    pub limit: f32,
    /// Width of the band inside `limit` where the quadratic penalty starts (m).
    pub margin: f32,
    /// Weight of the quadratic penalty (per m^2 and point).
    pub weight: f32,
    /// Cost of each point beyond `limit`.
    pub crash: f32,
}

impl Cost for TrackBoundary {
    fn name(&self) -> &str {
        "track_boundary"
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        check_state("track_boundary", state_dim, 2)
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        let soft = self.limit - self.margin;
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for ((a, &x), &y) in acc.iter_mut().zip(x).zip(y) {
                    let e = self.track.lateral(x, y).abs();
                    let excess = (e - soft).max(0.0);
                    let crash = if e > self.limit { self.crash } else { 0.0 };
                    *a += self.weight * excess * excess + crash;
                }
            },
        );
    }
}

/// Rewards progress along the track: `-weight * sum_t v_t cos(psi_t - theta_t) dt`, with
/// `theta_t` the direction of travel at the nearest centreline point. The sum is the distance
/// the rollout covers along the centreline (m), so a faster and a better-aligned rollout
/// earns more, and driving the wrong way costs.
#[derive(Debug, Clone, PartialEq)]
pub struct Progress {
    /// The track.
    pub track: Track,
    /// Reward per metre of progress.
    pub weight: f32,
    /// The controller's time step (s).
    pub dt: f32,
}

impl Cost for Progress {
    fn name(&self) -> &str {
        "progress"
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        check_state("progress", state_dim, 4)
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y, psi, v] = state.columns();
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for (k, a) in acc.iter_mut().enumerate() {
                    let (_, tx, ty) = self.track.frame(x[k], y[k]);
                    let (s, c) = math::sincos(psi[k]);
                    *a += v[k] * (c * tx + s * ty);
                }
            },
        );
    }

    fn finish(&self, acc: &mut [f32]) {
        let scale = -self.weight * self.dt;
        acc.iter_mut().for_each(|a| *a *= scale);
    }
}

/// Keeps the car's body off static discs: per point and obstacle, with `g` the gap between the
/// car's disc (radius `robot_radius`) and the obstacle, `weight * max(0, margin - g)^2`, plus
/// `crash` where `g < 0` (contact).
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacles {
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Radius of the car's disc (m).
    pub robot_radius: f32,
    /// Gap below which the quadratic penalty starts (m).
    pub margin: f32,
    /// Weight of the quadratic penalty (per m^2 and point).
    pub weight: f32,
    /// Cost of each point in contact.
    pub crash: f32,
}

impl Cost for Obstacles {
    fn name(&self) -> &str {
        "obstacles"
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        check_state("obstacles", state_dim, 2)
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [x, y] = state.columns();
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for o in &self.obstacles {
                    let ([cx, cy], reach) = (o.centre, o.radius + self.robot_radius);
                    for ((a, &x), &y) in acc.iter_mut().zip(x).zip(y) {
                        let (dx, dy) = (x - cx, y - cy);
                        let gap = math::sqrt(dx * dx + dy * dy) - reach;
                        let short = (self.margin - gap).max(0.0);
                        let crash = if gap < 0.0 { self.crash } else { 0.0 };
                        *a += self.weight * short * short + crash;
                    }
                }
            },
        );
    }
}

/// Holds a target speed: `weight * sum_t (v_t - target)^2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedTracking {
    /// Target speed (m/s).
    pub target: f32,
    /// Weight per (m/s)^2 and point.
    pub weight: f32,
}

impl Cost for SpeedTracking {
    fn name(&self) -> &str {
        "speed"
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        check_state("speed", state_dim, 4)
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let v = state.column(3);
        mppi::math::vectorized(
            #[inline(always)]
            || {
                for (a, &v) in acc.iter_mut().zip(v) {
                    let e = v - self.target;
                    *a += self.weight * e * e;
                }
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Running cost of `cost` for single states `(x, y, psi, v)`, finished.
    fn at(cost: &dyn Cost, states: &[[f32; 4]]) -> Vec<f32> {
        let n = states.len();
        let data: Vec<f32> = (0..4).flat_map(|i| states.iter().map(move |s| s[i])).collect();
        let control = vec![0.0; 2 * n];
        let mut acc = vec![cost.initial(); n];
        cost.running(0, &Batch::new(&data, n), &Batch::new(&control, n), &mut acc);
        cost.finish(&mut acc);
        acc
    }

    fn track() -> Track {
        Track::new(5.0, 2.5, 3.5, 1.0)
    }

    #[test]
    fn boundary_is_zero_on_the_centreline_quadratic_in_the_band_and_crashes_beyond() {
        let cost = TrackBoundary {
            track: track(),
            limit: 0.8,
            margin: 0.3,
            weight: 10.0,
            crash: 1000.0,
        };
        // Bottom straight: y = -6 is the centreline, lateral offset = -6 - y.
        let v = at(
            &cost,
            &[[0.0, -6.0, 0.0, 0.0], [0.0, -6.7, 0.0, 0.0], [1.0, -5.1, 0.0, 0.0]],
        );
        assert_eq!(v[0], 0.0);
        assert!((v[1] - 10.0 * 0.2 * 0.2).abs() < 1e-4, "{v:?}");
        assert!((v[2] - (10.0 * 0.4 * 0.4 + 1000.0)).abs() < 1e-2, "{v:?}");
    }

    #[test]
    fn progress_is_the_speed_along_the_track() {
        let cost = Progress {
            track: track(),
            weight: 2.0,
            dt: 0.1,
        };
        let pi = std::f32::consts::PI;
        // Bottom straight heading +x, heading -x, and the right straight heading +y at 45 deg.
        let v = at(
            &cost,
            &[[0.0, -6.0, 0.0, 3.0], [0.0, -6.0, pi, 3.0], [8.5, 0.0, 0.25 * pi, 2.0]],
        );
        assert!((v[0] + 0.6).abs() < 1e-5, "{v:?}");
        assert!((v[1] - 0.6).abs() < 1e-5, "{v:?}");
        assert!((v[2] + 0.2 * 2.0 * (0.25 * pi).cos()).abs() < 1e-5, "{v:?}");
    }

    #[test]
    fn obstacles_penalise_the_margin_and_contact() {
        let cost = Obstacles {
            obstacles: vec![Obstacle {
                centre: [0.0, 0.0],
                radius: 0.3,
            }],
            robot_radius: 0.2,
            margin: 0.4,
            weight: 5.0,
            crash: 100.0,
        };
        let v = at(
            &cost,
            &[[2.0, 0.0, 0.0, 0.0], [0.0, 0.7, 0.0, 0.0], [0.4, 0.0, 0.0, 0.0]],
        );
        assert_eq!(v[0], 0.0);
        assert!((v[1] - 5.0 * 0.2 * 0.2).abs() < 1e-5, "{v:?}");
        assert!((v[2] - (5.0 * 0.5 * 0.5 + 100.0)).abs() < 1e-3, "{v:?}");
    }

    #[test]
    fn speed_tracking_is_quadratic() {
        let cost = SpeedTracking {
            target: 3.0,
            weight: 0.5,
        };
        assert_eq!(at(&cost, &[[0.0, 0.0, 0.0, 1.0], [0.0, 0.0, 0.0, 3.0]]), vec![2.0, 0.0]);
    }
}
