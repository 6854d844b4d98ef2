//! The weighted update from stored controls equals the one that regenerates the noise.

use mppi::UpdateSettings;
use mppi::{
    Backend, ConfigError, Controller, MppiConfig, Problem, RolloutJob, SerialBackend, SolveContext, SolveError,
};

mod common;

/// A serial backend that keeps no controls, so the controller regenerates them.
struct Regenerating(SerialBackend);

impl Backend for Regenerating {
    fn name(&self) -> &str {
        "regenerating"
    }

    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError> {
        self.0.prepare(problem, samples, horizon)
    }

    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) -> Result<(), SolveError> {
        self.0.evaluate(job, costs)
    }
}

fn run<B: Backend>(config: MppiConfig, backend: B) -> Vec<Vec<u64>> {
    let mut ctrl = Controller::new(config, common::paper_problem(true), backend).unwrap();
    let mut state = [0.0f32, 0.0, 0.0];
    (0..6)
        .map(|_| {
            let agents = common::predictions(&ctrl, &common::three_pedestrians(), 0.0);
            let report = ctrl
                .solve(&SolveContext::new(0.0, &state).with_agents(&agents))
                .unwrap();
            state[0] += 0.1 * report.command()[0];
            common::fingerprint(report)
        })
        .collect()
}

#[test]
fn stored_and_regenerated_updates_are_bit_identical() {
    let adaptive = mppi::AdaptiveTemperature {
        target_ess: 0.2,
        min: 1e-3,
        max: 1e9,
    };
    let library = {
        let base = MppiConfig::for_bounds(&[1e-6, -1.5], &[2.0, 1.5]);
        MppiConfig {
            update: UpdateSettings {
                adaptive_temperature: Some(adaptive),
                ..base.update
            },
            ..base
        }
    };
    for config in [MppiConfig::paper(), library] {
        let stored = run(config.clone(), SerialBackend::new(7));
        let regenerated = run(config, Regenerating(SerialBackend::new(64)));
        assert_eq!(stored, regenerated);
    }
}
