//! The core's backend conformance suite (`mppi::conformance`) on the CPU backends: the serial
//! backend with chunks of one rollout, the rayon backend on three threads with chunks of 7 and
//! the spin backend on 1 to 4 threads with chunks of 1, 7, 64 and more than K, bit for bit
//! against the serial backend's defaults.

mod common;

use common::paper_problem;
use mppi::conformance::{Case, Tolerance};
use mppi::{AgentState, MppiConfig, NoiseGenerator, Problem, SerialBackend};
use mppi::{NoiseSettings, UpdateSettings};
use mppi_costs::{FixedObstacles, StateTracking};
use mppi_cpu::{RayonBackend, SpinBackend};
use mppi_dynamics::{CartPole, DoubleIntegrator};

/// The paper's PGIF problem among walkers (also with the fast generator), a double integrator
/// past fixed obstacles with correlated, time-correlated noise (also with CEM, with coloured
/// normal-log-normal noise, with the same and the fast generator, on Catmull-Rom knots, with
/// the nominal on linear knots, and with white noise and predictive sampling), and a
/// cart-pole swing-up with the library default.
fn cases() -> Vec<Case> {
    let walkers = vec![
        AgentState::new(4.0, -3.0, 0.1, 0.9),
        AgentState::new(6.5, 2.5, 0.0, -1.0),
        AgentState::new(8.0, -0.5, 0.0, 0.0),
    ];
    let paper = Case::new(
        "pgif paper",
        MppiConfig::paper(),
        || paper_problem(true),
        &[0.0, 0.0, 0.0],
    )
    .with_agents(walkers.clone())
    .with_solves(6);
    let discs = || {
        let mut obstacles = FixedObstacles::new(1000.0, 0.2);
        obstacles.discs = vec![[1.2, 1.6, 0.5], [2.5, 2.5, 0.5]];
        let goal = StateTracking::to_state(vec![5.0, 5.0, 0.0, 0.0], vec![1.0, 1.0, 0.1, 0.1]);
        Problem::new(DoubleIntegrator).with_cost(goal).with_cost(obstacles)
    };
    let correlated = {
        let base = MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0]);
        MppiConfig {
            samples: 200,
            noise: NoiseSettings {
                covariance: Some(vec![vec![0.09, 0.03], vec![0.03, 0.16]]),
                sigma: vec![0.3, 0.4],
                time_correlation: 0.6,
                ..base.noise
            },
            ..base
        }
    };
    let upright =
        || Problem::new(CartPole::default()).with_cost(StateTracking::to_state(vec![0.0; 4], vec![0.5, 0.1, 5.0, 0.1]));
    let swing = MppiConfig {
        samples: 256,
        ..MppiConfig::for_bounds(&[-10.0], &[10.0])
    };
    let cem = MppiConfig {
        update: UpdateSettings {
            rule: mppi::UpdateRuleSpec::Cem(mppi::update::Cem {
                elite_fraction: 0.1,
                spread_floor: 0.05,
            }),
            ..correlated.update
        },
        ..correlated.clone()
    };
    let mut predictive = MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0]);
    predictive.samples = 100;
    (predictive.update.rule, predictive.update.smoothing) = (mppi::UpdateRuleSpec::PredictiveSampling, None);
    predictive.noise.time_correlation = 0.0;
    let coloured = MppiConfig {
        noise: NoiseSettings {
            colour_exponent: 1.0,
            log_normal_sigma: 0.4,
            time_correlation: 0.0,
            ..correlated.noise.clone()
        },
        ..correlated.clone()
    };
    let knotted = MppiConfig {
        noise: NoiseSettings {
            knots: Some(mppi::sampling::NoiseKnots {
                count: 6,
                interpolation: mppi::sampling::Interpolation::CatmullRom,
                nominal: false,
            }),
            ..correlated.noise.clone()
        },
        ..correlated.clone()
    };
    // The nominal on linear knots, shifted as a spline.
    let nominal_on_knots = MppiConfig {
        noise: NoiseSettings {
            knots: Some(mppi::sampling::NoiseKnots {
                count: 8,
                interpolation: mppi::sampling::Interpolation::Linear,
                nominal: true,
            }),
            ..correlated.noise.clone()
        },
        ..correlated.clone()
    };
    // The fast generator on the plain draws' path and on the non-plain one (log-normal keys,
    // FIR sums).
    let mut fast = MppiConfig::paper();
    fast.noise.generator = NoiseGenerator::Fast;
    let fast_paper = Case::new(
        "pgif paper, fast generator",
        fast,
        || paper_problem(true),
        &[0.0, 0.0, 0.0],
    )
    .with_agents(walkers.clone())
    .with_solves(6);
    let fast_coloured = MppiConfig {
        noise: NoiseSettings {
            generator: NoiseGenerator::Fast,
            ..coloured.noise.clone()
        },
        ..coloured.clone()
    };
    vec![
        paper,
        fast_paper,
        Case::new("coloured log-normal, fast generator", fast_coloured, discs, &[0.0; 4]),
        Case::new("catmull-rom knots", knotted, discs, &[0.0; 4]),
        Case::new("nominal on knots", nominal_on_knots, discs, &[0.0; 4]),
        Case::new("coloured log-normal", coloured, discs, &[0.0; 4]),
        Case::new("double integrator", correlated, discs, &[0.0; 4]),
        Case::new("cem", cem, discs, &[0.0; 4]),
        Case::new("predictive sampling", predictive, discs, &[0.0; 4]),
        Case::new("cart-pole", swing, upright, &[0.0, 0.0, std::f32::consts::PI, 0.0]),
    ]
}

mod serial_chunk_1 {
    use super::*;
    mppi::backend_conformance!(backend: || Some(SerialBackend::new(1)), cases: cases(), tolerance: Tolerance::EXACT);
}

mod rayon_3_threads_chunk_7 {
    use super::*;
    mppi::backend_conformance!(
        backend: || Some(RayonBackend::new(3, 7).unwrap()),
        cases: cases(),
        tolerance: Tolerance::EXACT,
    );
}

/// One module of the suite per (threads, chunk) of the spin backend.
macro_rules! spin_conformance {
    ($($name:ident: $threads:expr, $chunk:expr;)*) => {$(
        mod $name {
            use super::*;
            mppi::backend_conformance!(
                backend: || Some(SpinBackend::new($threads, $chunk).unwrap()),
                cases: cases(),
                tolerance: Tolerance::EXACT,
            );
        }
    )*};
}

spin_conformance! {
    spin_1_thread_chunk_64: 1, 64;
    spin_2_threads_chunk_64: 2, 64;
    spin_2_threads_chunk_1: 2, 1;
    spin_3_threads_chunk_7: 3, 7;
    spin_4_threads_chunk_1000: 4, 1000;
}
