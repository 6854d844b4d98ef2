//! What the planner may see of a recording at time `t`: annotated positions at or before `t`
//! and nothing later.
//!
//! An [`Observation`] holds only slices of each track cut at the last annotation at or before
//! `t` (found by binary search when it is built); it keeps no reference to the recording, so
//! no method can reach a later annotation.
//!
//! ```
//! use mppi_ethucy::{observation::Observation, parse};
//! let data = parse("0 1 0 0\n10 1 0.4 0\n20 1 0.8 0\n", "inline", 0.4).unwrap();
//! let seen = Observation::at(&data, 0.5, 8);
//! // The annotation at 0.8 s is not visible at 0.5 s.
//! assert_eq!(seen.tracks()[0].times(), [0.0, 0.4]);
//! ```

use crate::Dataset;

/// One pedestrian's observed history: its latest annotations at or before the observation
/// time, oldest first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservedTrack<'a> {
    index: usize,
    frames: &'a [usize],
    times: &'a [f32],
    positions: &'a [[f32; 2]],
}

impl<'a> ObservedTrack<'a> {
    /// The pedestrian's index in [`Dataset::pedestrians`].
    pub fn index(&self) -> usize {
        self.index
    }

    /// Indices into [`Dataset::frames`] of the observed annotations.
    pub fn frames(&self) -> &'a [usize] {
        self.frames
    }

    /// Times (s) of the observed annotations.
    pub fn times(&self) -> &'a [f32] {
        self.times
    }

    /// Observed positions (m).
    pub fn positions(&self) -> &'a [[f32; 2]] {
        self.positions
    }

    /// The history as a predictor input (track id: the pedestrian index).
    pub fn track(&self) -> mppi_predictors::Track<'a> {
        mppi_predictors::Track {
            id: self.index,
            times: self.times,
            positions: self.positions,
        }
    }
}

/// The recording as a sensor sees it at time `time`: the pedestrians annotated in the latest
/// annotated frame at or before `time`, each with at most `history` of its latest
/// annotations (all at or before that frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Observation<'a> {
    time: f64,
    frame: Option<usize>,
    tracks: Vec<ObservedTrack<'a>>,
}

impl<'a> Observation<'a> {
    /// What is observable of `data` at `time` (s, on the recording's clock), keeping at most
    /// `history` annotations per pedestrian (at least one).
    pub fn at(data: &'a Dataset, time: f64, history: usize) -> Self {
        let seen = data.frame_times.partition_point(|&t| t <= time);
        let Some(frame) = seen.checked_sub(1) else {
            return Self {
                time,
                frame: None,
                tracks: Vec::new(),
            };
        };
        let tracks = data
            .pedestrians
            .iter()
            .enumerate()
            .filter_map(|(index, p)| {
                let end = p.frames.partition_point(|&f| f <= frame);
                // Only pedestrians in the latest frame: one who has left is not seen.
                (end > 0 && p.frames[end - 1] == frame).then(|| {
                    let start = end - history.max(1).min(end);
                    ObservedTrack {
                        index,
                        frames: &p.frames[start..end],
                        times: &p.times[start..end],
                        positions: &p.positions[start..end],
                    }
                })
            })
            .collect();
        Self {
            time,
            frame: Some(frame),
            tracks,
        }
    }

    /// The observation time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Index into [`Dataset::frames`] of the latest annotated frame at or before the time;
    /// `None` before the first frame.
    pub fn frame(&self) -> Option<usize> {
        self.frame
    }

    /// The observed pedestrians, in order of index.
    pub fn tracks(&self) -> &[ObservedTrack<'a>] {
        &self.tracks
    }
}
