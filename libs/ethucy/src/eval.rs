//! The standard predictor protocol of the ETH/UCY benchmark.
//!
//! Windows of `observed + predicted` (8 + 12) consecutive unique frames, slid one frame at a
//! time; a pedestrian counts in a window only if present in every frame of it, and a window is
//! kept only if more than one pedestrian counts. Each counted pedestrian's first `observed`
//! positions go to the predictor, which predicts the remaining `predicted` frame times. ADE is
//! the mean Euclidean error over the predicted points, FDE the error at the last one; both are
//! averaged over all (window, pedestrian) pairs.

use std::path::Path;

use mppi::AgentState;
use mppi_predictors::metrics::displacement_errors;
use mppi_predictors::{CircularOrbit, ConstantTurnRate, ConstantVelocity, PredictError, Predictor};
use serde::{Deserialize, Serialize};

use crate::{Dataset, LoadError};

/// Observed and predicted frame counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Protocol {
    /// Observed frames (8).
    pub observed: usize,
    /// Predicted frames (12).
    pub predicted: usize,
}

impl Default for Protocol {
    fn default() -> Self {
        Self {
            observed: 8,
            predicted: 12,
        }
    }
}

impl Protocol {
    /// Frames per window.
    pub fn len(&self) -> usize {
        self.observed + self.predicted
    }

    /// True for a zero-length window.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One kept window: its first frame and the pedestrians that count in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Window {
    /// Index of the window's first frame in [`Dataset::frames`].
    pub start: usize,
    /// `(pedestrian index, index in its track of the window's first frame)`.
    pub pedestrians: Vec<(usize, usize)>,
}

/// The kept windows of `data`, in order of start frame; pedestrians in order of index.
pub fn windows(data: &Dataset, protocol: &Protocol) -> Vec<Window> {
    let len = protocol.len();
    let nf = data.frames.len();
    if len == 0 || nf < len {
        return Vec::new();
    }
    // Pedestrians present at each frame, with the index of that frame in their track.
    let mut at_frame: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nf];
    for (p, ped) in data.pedestrians.iter().enumerate() {
        for (j, &f) in ped.frames.iter().enumerate() {
            at_frame[f].push((p, j));
        }
    }
    (0..=nf - len)
        .filter_map(|start| {
            // Track frames are unique and increasing, so all `len` frames are present iff the
            // one `len - 1` further on in the track is `start + len - 1`.
            let pedestrians: Vec<(usize, usize)> = at_frame[start]
                .iter()
                .copied()
                .filter(|&(p, j)| data.pedestrians[p].frames.get(j + len - 1) == Some(&(start + len - 1)))
                .collect();
            (pedestrians.len() > 1).then_some(Window { start, pedestrians })
        })
        .collect()
}

/// Scores of one predictor on one dataset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// Kept windows.
    pub windows: usize,
    /// (window, pedestrian) pairs.
    pub pairs: usize,
    /// Mean ADE over the pairs (m); `None` with no pairs (nothing was measured).
    pub ade: Option<f64>,
    /// Mean FDE over the pairs (m); `None` with no pairs.
    pub fde: Option<f64>,
}

/// Evaluates `predictor` on the `windows` of `data` (from [`windows`] with the same protocol).
pub fn evaluate(
    data: &Dataset,
    windows: &[Window],
    protocol: &Protocol,
    predictor: &dyn Predictor,
) -> Result<Score, PredictError> {
    let (obs, len) = (protocol.observed, protocol.len());
    let mut out = vec![AgentState::default(); protocol.predicted];
    let mut predicted = vec![[0.0f32; 2]; protocol.predicted];
    let (mut pairs, mut ade, mut fde) = (0usize, 0.0f64, 0.0f64);
    for w in windows {
        for &(p, j) in &w.pedestrians {
            let ped = &data.pedestrians[p];
            let track = ped.track(p, j..j + obs);
            predictor.predict(&track, &ped.times[j + obs..j + len], &mut out)?;
            for (q, s) in predicted.iter_mut().zip(&out) {
                *q = s.position;
            }
            if let Some((a, f)) = displacement_errors(&predicted, &ped.positions[j + obs..j + len]) {
                pairs += 1;
                ade += a;
                fde += f;
            }
        }
    }
    Ok(Score {
        windows: windows.len(),
        pairs,
        ade: (pairs > 0).then(|| ade / pairs as f64),
        fde: (pairs > 0).then(|| fde / pairs as f64),
    })
}

/// The predictors the evaluation scores, each with its report name: constant velocity (last
/// step and mean over the observation), constant turn rate and circular orbit.
pub fn standard_predictors() -> [(&'static str, Box<dyn Predictor>); 4] {
    [
        (
            "cv_last (ConstantVelocity window 1)",
            Box::new(ConstantVelocity { window: 1 }),
        ),
        (
            "cv_mean (ConstantVelocity window 7)",
            Box::new(ConstantVelocity { window: 7 }),
        ),
        ("constant_turn_rate (default)", Box::new(ConstantTurnRate::default())),
        ("circular_orbit (default fit)", Box::new(CircularOrbit::default())),
    ]
}

/// One row of the evaluation's table: a predictor's score on a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The file name.
    pub file: String,
    /// The predictor's report name (see [`standard_predictors`]).
    pub predictor: String,
    /// Its score.
    #[serde(flatten)]
    pub score: Score,
}

/// Why [`evaluate_files`] stopped.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A file could not be loaded.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// A predictor failed on a window.
    #[error(transparent)]
    Predict(#[from] PredictError),
}

/// Scores every [`standard_predictors`] entry on each of `paths` (loaded with `frame_step`
/// seconds per frame) with `protocol`: rows by file, then predictor.
pub fn evaluate_files(paths: &[impl AsRef<Path>], frame_step: f64, protocol: &Protocol) -> Result<Vec<Row>, EvalError> {
    let predictors = standard_predictors();
    let mut rows = Vec::new();
    for path in paths {
        let data = crate::load(path, frame_step)?;
        let windows = windows(&data, protocol);
        for (name, p) in &predictors {
            rows.push(Row {
                file: data.file_name(),
                predictor: name.to_string(),
                score: evaluate(&data, &windows, protocol, p.as_ref())?,
            });
        }
    }
    Ok(rows)
}
