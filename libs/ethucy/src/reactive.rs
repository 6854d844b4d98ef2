//! The recorded pedestrians made reactive: each enters at its first annotation, leaves at its
//! last, and in between prefers the velocity that would bring it to its recorded position
//! `look_ahead` later (the last one near its end), adjusted by social-nav's ORCA
//! [`Crowd`] around the robot and the others.
//!
//! What the planner sees: the simulated positions, sampled every `stride` robot steps from
//! the episode's start (the recording's annotation rate: 0.4 s frames at a 0.1 s step give
//! 4), after the recorded annotations before the start (nobody reacts before the robot is
//! there). A pedestrian is observed once it has a sample and while it is in the crowd; the
//! recording after the start is never observed.

use mppi_social::crowd::{Crowd, CrowdConfig};
use mppi_social::driver::{PedestrianState, RobotMotion};

use crate::Dataset;
use crate::ground_truth::GroundTruth;

/// One pedestrian's observed samples, oldest first.
#[derive(Debug, Clone, Default)]
pub struct SimulatedTrack {
    /// Sample times (s, recording clock).
    pub times: Vec<f32>,
    /// Sampled positions (m).
    pub positions: Vec<[f32; 2]>,
}

/// The reactive pedestrians of one replay episode.
pub struct ReactiveReplay<'a> {
    truth: GroundTruth<'a>,
    crowd: Crowd,
    look_ahead: f64,
    stride: usize,
    steps: usize,
    time: f64,
    tracks: Vec<SimulatedTrack>,
}

impl<'a> ReactiveReplay<'a> {
    /// The pedestrians of `data` from `start` (s) on, under `config`, observed every `stride`
    /// steps (at least 1).
    pub fn new(data: &'a Dataset, config: &CrowdConfig, start: f64, stride: usize) -> Self {
        let truth = GroundTruth::new(data);
        let tracks = data
            .pedestrians
            .iter()
            .map(|p| {
                let before = p.times.partition_point(|&t| f64::from(t) < start);
                SimulatedTrack {
                    times: p.times[..before].to_vec(),
                    positions: p.positions[..before].to_vec(),
                }
            })
            .collect();
        let present = (0..data.pedestrians.len())
            .filter_map(|id| truth.state(id, start).map(|s| state(id, s)))
            .collect();
        let mut replay = Self {
            truth,
            crowd: Crowd::new(config, present),
            look_ahead: config.look_ahead,
            stride: stride.max(1),
            steps: 0,
            time: start,
            tracks,
        };
        replay.sample();
        replay
    }

    /// The pedestrians now, in index order.
    pub fn pedestrians(&self) -> &[PedestrianState] {
        self.crowd.pedestrians()
    }

    /// The observed tracks of the pedestrians now in the crowd that have a sample: index and
    /// the latest `history` samples (at least one).
    pub fn observed(&self, history: usize) -> impl Iterator<Item = (usize, &[f32], &[[f32; 2]])> {
        self.crowd.pedestrians().iter().filter_map(move |p| {
            let track = &self.tracks[p.id];
            let end = track.times.len();
            let start = end.saturating_sub(history.max(1));
            (end > 0).then(|| (p.id, &track.times[start..], &track.positions[start..]))
        })
    }

    /// Moves the crowd to `time` after the robot moved to `robot`: steps it, lets out those
    /// past their last annotation, lets in those whose first one came, and samples.
    pub fn advance(&mut self, time: f64, robot: &RobotMotion) {
        let (from, truth, look_ahead) = (self.time, self.truth, self.look_ahead);
        let last = |id: usize| truth.last_seen(id).unwrap_or(f64::NEG_INFINITY);
        self.crowd.step(robot, time - from, |p| {
            let target = truth
                .position(p.id, (from + look_ahead).min(last(p.id)))
                .unwrap_or(p.position);
            [
                (target[0] - p.position[0]) / look_ahead,
                (target[1] - p.position[1]) / look_ahead,
            ]
        });
        self.crowd.retain(|p| last(p.id) >= time);
        for id in 0..self.tracks.len() {
            let entered = truth.first_seen(id).is_some_and(|t| from < t && t <= time);
            if let (true, Some(s)) = (entered, truth.state(id, time)) {
                self.crowd.insert(state(id, s));
            }
        }
        self.time = time;
        self.steps += 1;
        if self.steps.is_multiple_of(self.stride) {
            self.sample();
        }
    }

    fn sample(&mut self) {
        for p in self.crowd.pedestrians() {
            let track = &mut self.tracks[p.id];
            track.times.push(self.time as f32);
            track.positions.push([p.position[0] as f32, p.position[1] as f32]);
        }
    }
}

fn state(id: usize, (position, velocity): ([f64; 2], [f64; 2])) -> PedestrianState {
    PedestrianState { id, position, velocity }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse;

    /// Pedestrian 1 walks along y = 0.05 from x = -3 to x = 3 at 1 m/s (0.4 s frames);
    /// pedestrian 2 stands far off from 2 s to 4 s.
    fn recording() -> Dataset {
        let mut text = String::new();
        for k in 0..=15 {
            text += &format!("{} 1 {} 0.05\n", 10 * k, -3.0 + 0.4 * f64::from(k));
        }
        for k in 5..=10 {
            text += &format!("{} 2 0 8\n", 10 * k);
        }
        parse(&text, "inline", 0.4).unwrap()
    }

    const STANDING: RobotMotion = RobotMotion {
        position: [0.0, 0.0],
        velocity: [0.0, 0.0],
    };

    /// Pedestrian 1's positions over 5 s around a robot standing at the origin, and the
    /// crowd's ids after each step.
    fn walk(config: &CrowdConfig) -> (Vec<[f64; 2]>, Vec<Vec<usize>>) {
        let data = recording();
        let mut replay = ReactiveReplay::new(&data, config, 0.0, 4);
        (1..=50)
            .map(|k| {
                replay.advance(0.1 * f64::from(k), &STANDING);
                let ids = replay.pedestrians().iter().map(|p| p.id).collect();
                let walker = replay.pedestrians().iter().find(|p| p.id == 0);
                (walker.map_or([f64::NAN; 2], |p| p.position), ids)
            })
            .unzip()
    }

    #[test]
    fn a_recorded_walker_steps_aside_for_a_robot_in_its_path_and_others_come_and_go() {
        let (path, ids) = walk(&CrowdConfig::reactive());
        let nearest = path.iter().map(|p| p[0].hypot(p[1])).fold(f64::INFINITY, f64::min);
        let aside = path.iter().map(|p| (p[1] - 0.05).abs()).fold(0.0, f64::max);
        assert!(
            nearest >= 0.55 - 1e-3 && aside > 0.3,
            "nearest {nearest}, aside {aside}"
        );
        // Past the robot, back on its recorded line within 0.3 m.
        assert!(path[49][0] > 1.0 && (path[49][1] - 0.05).abs() < 0.3, "{:?}", path[49]);
        // Pedestrian 2 (index 1) is in the crowd from 2 s to 4 s only.
        let has = |k: usize| ids[k].contains(&1);
        assert!(!has(18) && has(20) && has(39) && !has(41), "{ids:?}");
    }

    #[test]
    fn the_same_recording_gives_the_same_crowd() {
        assert_eq!(walk(&CrowdConfig::reactive()), walk(&CrowdConfig::reactive()));
    }
}
