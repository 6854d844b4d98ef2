//! Fixtures for the criterion benchmarks, and the scalar baseline they compare with.
//!
//! [`scalar`] is a plain implementation of the paper's solve (one rollout at a time, libm
//! math, no chunking, no SIMD): the reference point for the optimised path's speed and, in
//! the tests, for its numbers. [`pendulum`] is pytorch_mppi's README problem in three forms
//! (closures, lane form, hand-written batched), for the pendulum bench and the side-by-side
//! with pytorch_mppi. [`models`] and [`costs`] hold built-in models and cost terms written again in the lane form.
//! [`worker_cpu`] reads the spin backend's workers' CPU time for the paced benchmarks.

pub mod costs;
pub mod models;
pub mod pendulum;
pub mod scalar;
pub mod worker_cpu;

use mppi::NoiseSettings;
use mppi::{AgentPredictions, AgentState, Backend, Controller, MppiConfig, NoiseGenerator};
use mppi_costs::{Exponential, PgifConfig, StandingAgents};
use mppi_social::config::BenchmarkConfig;
use mppi_social::episode::motion_models;
use mppi_social::scenario::{Level, generate};

/// `n` pedestrians of the paper's hard scenes (seed 0 first, then further seeds).
pub fn pedestrians(n: usize) -> Vec<mppi_predictors::MotionModel> {
    (0..)
        .flat_map(|seed| motion_models(&generate(Level::Hard, seed)))
        .take(n)
        .collect()
}

/// Exact predictions of `models` at `times`, current states at time 0.
pub fn predictions(models: &[mppi_predictors::MotionModel], times: &[f32]) -> AgentPredictions {
    let current: Vec<AgentState> = models.iter().map(|m| m.agent_state(0.0)).collect();
    AgentPredictions::from_fn(times, &current, |i, t| models[i].agent_state(f64::from(times[t])))
}

/// A controller for the paper's PGIF problem (goal, terminal, path and PGIF costs) with
/// `samples` rollouts over `horizon` points, and predictions of `peds` pedestrians.
pub fn paper_controller<B: Backend>(
    samples: usize,
    horizon: usize,
    peds: usize,
    backend: B,
) -> (Controller<B>, AgentPredictions) {
    paper_controller_with(samples, horizon, peds, OptIns::default(), backend)
}

/// The opt-ins that change a solve's bits: the noise generator and the PGIF cost's
/// exponential (the default: the paper's standard ones).
#[derive(Debug, Clone, Copy, Default)]
pub struct OptIns {
    /// The noise generator (`noise_generator`).
    pub generator: NoiseGenerator,
    /// The PGIF cost's exponential (`exponential`).
    pub exponential: Exponential,
}

/// [`paper_controller`] with the `opt_ins`.
pub fn paper_controller_with<B: Backend>(
    samples: usize,
    horizon: usize,
    peds: usize,
    opt_ins: OptIns,
    backend: B,
) -> (Controller<B>, AgentPredictions) {
    let mut bench = BenchmarkConfig::paper();
    let config = MppiConfig {
        samples,
        horizon,
        noise: NoiseSettings {
            generator: opt_ins.generator,
            ..bench.mppi.noise.clone()
        },
        ..bench.mppi.clone()
    };
    let method = bench
        .methods
        .iter_mut()
        .find(|m| m.name == "pgif")
        .expect("paper methods");
    let pgif = method.costs.last_mut().expect("the PGIF term last");
    *pgif = Box::new(PgifConfig {
        exponential: opt_ins.exponential,
        ..PgifConfig::paper()
    });
    let problem = method.problem().expect("paper problem");
    let controller = Controller::new(config, problem, backend).expect("valid paper config");
    let times: Vec<f32> = controller.prediction_times(0.0).collect();
    let agents = predictions(&pedestrians(peds), &times);
    (controller, agents)
}

/// The paper's PGIF parameters, for benches that use the cost alone.
pub fn paper_pgif() -> mppi_costs::PgifConfig {
    mppi_costs::PgifConfig {
        standing: StandingAgents::Reference,
        ..mppi_costs::PgifConfig::paper()
    }
}
