//! The recorded pedestrians' largest speed, acceleration and velocity-estimate error (what
//! the passive-safety stage's bounds must cover, social-nav's [`PedestrianBounds`]), over a
//! part of each timeline (`ethucy --pedestrian-bounds`, with `--split tuning` the tuning
//! half).
//!
//! Recorded ([`recording_bounds`]): the truth is the replay's ([`crate::ground_truth`]): the
//! velocity over each segment between consecutive annotations is its slope; the acceleration
//! is the change of slope between consecutive segments over the time between their
//! midpoints; the estimate is the replay planner's, the predictor's velocity from the
//! annotations up to a segment's start (at most `history` of them), against that segment's
//! slope. Reactive ([`reactive_bounds`]): the simulated pedestrians every robot step, with
//! the robot parked out of everyone's reach (the planner is not run), against the
//! predictor's velocity from their samples.

use mppi::AgentState;
use mppi_predictors::{PredictError, Predictor};
use mppi_social::bounds::PedestrianBounds;
use mppi_social::crowd::CrowdConfig;
use mppi_social::driver::{PedestrianState, RobotMotion};

use crate::Dataset;
use crate::reactive::ReactiveReplay;

/// The bounds of `data`'s pedestrians over the segments that lie within the times `span` (s,
/// ends included), velocities estimated by `predictor` from at most `history` annotations.
pub fn recording_bounds(
    data: &Dataset,
    predictor: &dyn Predictor,
    history: usize,
    span: [f64; 2],
) -> Result<PedestrianBounds, PredictError> {
    let mut bounds = PedestrianBounds::default();
    for (index, p) in data.pedestrians.iter().enumerate() {
        let time = |k: usize| data.frame_times[p.frames[k]];
        let slope = |k: usize| {
            let span = time(k) - time(k - 1);
            let (a, b) = (p.positions[k - 1], p.positions[k]);
            [f64::from(b[0] - a[0]) / span, f64::from(b[1] - a[1]) / span]
        };
        let within = |k: usize| time(k - 1) >= span[0] && time(k) <= span[1];
        for k in (1..p.frames.len()).filter(|&k| within(k)) {
            let earlier = (k >= 2).then(|| (slope(k - 1), (time(k) - time(k - 2)) / 2.0));
            let track = p.track(index, k.saturating_sub(history.max(1))..k);
            let mut state = [AgentState::default()];
            predictor.predict(&track, &[time(k - 1) as f32], &mut state)?;
            let estimate = [f64::from(state[0].velocity[0]), f64::from(state[0].velocity[1])];
            bounds.add(slope(k), earlier, Some(estimate));
        }
    }
    Ok(bounds)
}

/// Where the robot is parked while [`reactive_bounds`] steps the crowd: out of reach.
const PARKED: RobotMotion = RobotMotion {
    position: [1e6, 1e6],
    velocity: [0.0, 0.0],
};

/// The bounds of `data`'s pedestrians made reactive under `crowd`, stepped every `dt` (s)
/// from `span[0]` (or the first frame) to `span[1]` (or the last), sampled every `stride`
/// steps as the replay samples them, velocities estimated by `predictor` from at most
/// `history` samples.
pub fn reactive_bounds(
    data: &Dataset,
    crowd: &CrowdConfig,
    span: [f64; 2],
    dt: f64,
    stride: usize,
    predictor: &dyn Predictor,
    history: usize,
) -> Result<PedestrianBounds, PredictError> {
    let times = &data.frame_times;
    let (start, end) = (span[0].max(times[0]), span[1].min(times[times.len() - 1]));
    let mut replay = ReactiveReplay::new(data, crowd, start, stride);
    let mut earlier: Vec<PedestrianState> = Vec::new();
    let mut bounds = PedestrianBounds::default();
    let steps = ((end - start) / dt).floor() as usize;
    for step in 0..=steps {
        let now = start + step as f64 * dt;
        let mut estimates = Vec::new();
        for (id, times, positions) in replay.observed(history) {
            let mut state = [AgentState::default()];
            predictor.predict(
                &mppi_predictors::Track { id, times, positions },
                &[now as f32],
                &mut state,
            )?;
            estimates.push((id, [f64::from(state[0].velocity[0]), f64::from(state[0].velocity[1])]));
        }
        for p in replay.pedestrians() {
            let before = earlier.iter().find(|e| e.id == p.id).map(|e| (e.velocity, dt));
            let estimate = estimates.iter().find(|e| e.0 == p.id).map(|e| e.1);
            bounds.add(p.velocity, before, estimate);
        }
        earlier.clear();
        earlier.extend_from_slice(replay.pedestrians());
        replay.advance(now + dt, &PARKED);
    }
    Ok(bounds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse;
    use mppi_predictors::ConstantVelocity;

    #[test]
    fn a_walker_that_speeds_up_gives_its_top_speed_its_jump_and_the_lagging_estimate() {
        // 0.4 s frames: 0.4 m per frame (1 m/s) for two segments, then 0.8 m (2 m/s).
        let data = parse("0 1 0 0\n10 1 0.4 0\n20 1 0.8 0\n30 1 1.6 0\n", "inline", 0.4).unwrap();
        let cv = ConstantVelocity { window: 1 };
        let b = recording_bounds(&data, &cv, 8, [f64::NEG_INFINITY, f64::INFINITY]).unwrap();
        assert_eq!(b.samples, 3);
        assert!((b.max_speed - 2.0).abs() < 1e-6, "{b:?}");
        // 1 m/s more over 0.4 s between the segments' midpoints.
        assert!((b.max_acceleration - 2.5).abs() < 1e-5, "{b:?}");
        // The first segment's estimate from one annotation is 0 (1 m/s off); the last is
        // estimated at 1 m/s against 2.
        assert!((b.max_velocity_error - 1.0).abs() < 1e-5, "{b:?}");
        // Up to 0.8 s: the first two segments only.
        let early = recording_bounds(&data, &cv, 8, [0.0, 0.8]).unwrap();
        assert_eq!(early.samples, 2);
        assert!(
            (early.max_speed - 1.0).abs() < 1e-6 && early.max_acceleration < 1e-5,
            "{early:?}"
        );
        // From 0.4 s: the last two, the second estimated from all annotations before it.
        let late = recording_bounds(&data, &cv, 8, [0.4, 2.0]).unwrap();
        assert_eq!((late.samples, late.max_velocity_error), (2, b.max_velocity_error));
    }

    #[test]
    fn a_reactive_walker_keeps_to_the_top_speed_and_is_seen_through_its_samples() {
        // 1 m/s along x for 2.4 s, then 3 m/s (above the crowd's 1.5 m/s top speed).
        let mut text = String::new();
        for k in 0..=6 {
            text += &format!("{} 1 {} 0\n", 10 * k, 0.4 * f64::from(k));
        }
        for k in 7..=12 {
            text += &format!("{} 1 {} 0\n", 10 * k, 2.4 + 1.2 * f64::from(k - 6));
        }
        let data = parse(&text, "inline", 0.4).unwrap();
        let crowd = CrowdConfig::reactive();
        let cv = ConstantVelocity { window: 1 };
        let whole = [f64::NEG_INFINITY, f64::INFINITY];
        let b = reactive_bounds(&data, &crowd, whole, 0.1, 4, &cv, 8).unwrap();
        assert!(b.samples > 40, "{b:?}");
        assert!(b.max_speed <= crowd.max_speed + 1e-6 && b.max_speed > 1.4, "{b:?}");
        assert!(b.max_acceleration > 0.0 && b.max_velocity_error > 0.0, "{b:?}");
    }
}
