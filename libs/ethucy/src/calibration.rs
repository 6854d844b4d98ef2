//! The replay's calibration of the predictor's errors ([`mppi_predictors::conformal`]):
//! `ethucy --calibrate ALPHA --split tuning` prints the `[perception.calibration.replay]`
//! table of the recordings' tuning halves, `ethucy --coverage CONFIG --split report` the share
//! of that file's table's discs that hold the later annotation.
//!
//! The replay's predictor (constant velocity over `--cv-window` intervals of at most
//! `--history` annotations) predicts each recorded pedestrian from every annotation on, at the
//! next annotated frames up to the planner's look-ahead; the residual at step `k` (one step:
//! one frame, 0.4 s by the benchmark's convention) is the distance to the annotation `k`
//! frames later. The annotations are the replay's truth: it knows no other. Recorded
//! pedestrians only (the reactive replay's pedestrians depend on the robot's motion).

use mppi_predictors::{PredictError, Predictor, ResidualLog};

use crate::Dataset;

/// The residuals of `predictor` on `data`'s pedestrians for `steps` frames ahead, from at
/// most `history` annotations, predictions made and observed within the times `span` (s).
pub fn recording_residuals(
    data: &Dataset,
    predictor: &dyn Predictor,
    history: usize,
    steps: usize,
    span: [f64; 2],
) -> Result<ResidualLog, PredictError> {
    let mut all = ResidualLog::new(steps);
    let within = |frame: usize| {
        data.frame_times
            .get(frame)
            .is_some_and(|t| (span[0]..=span[1]).contains(t))
    };
    for (index, p) in data.pedestrians.iter().enumerate() {
        let mut log = ResidualLog::new(steps);
        for (k, &frame) in p.frames.iter().enumerate().filter(|(_, f)| within(**f)) {
            log.observed(frame, index, p.positions[k]);
            let ahead: Vec<f32> = (frame + 1..=frame + steps)
                .take_while(|&f| within(f))
                .map(|f| data.frame_times[f] as f32)
                .collect();
            let track = p.track(index, (k + 1).saturating_sub(history.max(1))..k + 1);
            let mut out = vec![mppi::AgentState::default(); ahead.len()];
            predictor.predict(&track, &ahead, &mut out)?;
            let positions: Vec<[f32; 2]> = out.iter().map(|s| s.position).collect();
            log.predicted(frame, index, &positions);
        }
        all.extend(&log);
    }
    Ok(all)
}

/// Frames of `frame_step` seconds within a look-ahead of `lookahead` seconds (at least 1).
pub fn steps_within(lookahead: f64, frame_step: f64) -> usize {
    ((lookahead / frame_step + 1e-9).floor() as usize).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mppi_predictors::ConstantVelocity;

    #[test]
    fn a_walker_that_turns_gives_residuals_only_after_the_turn() {
        // Frames 0..6, 1 s apart: east at 1 m/s to frame 3, then north.
        let text = "0 1 0 0\n1 1 1 0\n2 1 2 0\n3 1 3 0\n4 1 3 1\n5 1 3 2\n";
        let data = crate::parse(text, "t.txt", 1.0).unwrap();
        let cv = ConstantVelocity { window: 1 };
        let all = [f64::NEG_INFINITY, f64::INFINITY];
        let log = recording_residuals(&data, &cv, 8, 2, all).unwrap();
        // One ahead, by hand: from frame 0 (one annotation: standing) 1 m; from 1 and 2 exact;
        // from 3 (still east) sqrt 2 at the turn; from 4 (north since 3) exact.
        let r1 = &log.residuals()[0];
        assert_eq!(r1.len(), 5);
        assert!((r1[0] - 1.0).abs() < 1e-6 && r1[1] == 0.0 && r1[2] == 0.0, "{r1:?}");
        assert!((r1[3] - 2f64.sqrt()).abs() < 1e-6 && r1[4] == 0.0, "{r1:?}");
        // The first half only: frames up to t = 2.
        let half = recording_residuals(&data, &cv, 8, 2, [f64::NEG_INFINITY, 2.0]).unwrap();
        assert_eq!(half.residuals()[0].len(), 2);
        assert_eq!(half.residuals()[1].len(), 1);
        assert_eq!(steps_within(4.0, 0.4), 10);
    }
}
