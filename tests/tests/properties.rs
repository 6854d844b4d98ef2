//! Property tests on the public API with a fixed seed (reproducible in CI): random valid
//! configs and problems never panic, give finite commands within the bounds or typed errors,
//! and are bit-identical across chunk sizes and thread counts.

mod common;

use common::fingerprint;
use mppi::{Controller, MppiConfig, Problem, RolloutPoints, SavitzkyGolay, SerialBackend, SolveContext, SolveError};
use mppi::{NoiseSettings, ReferenceQuirks, UpdateSettings};
use mppi_costs::{FixedObstacles, GoalDistance, TerminalGoal};
use mppi_cpu::RayonBackend;
use mppi_dynamics::Unicycle;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 200,
        rng_seed: RngSeed::Fixed(19),
        failure_persistence: None,
        ..Config::default()
    }
}

/// A valid config: sizes, noise shape, control cost, smoothing and rollout points at random.
fn configs() -> impl Strategy<Value = MppiConfig> {
    (
        (1usize..48, 2usize..12, 0.01f32..0.5, 1e-3f32..1e4),
        (0.01f32..3.0, 0.01f32..3.0, 0.0f32..0.95, 0.0f32..1.0),
        (any::<bool>(), any::<bool>(), any::<u64>()),
    )
        .prop_map(|(sizes, noise, switches)| {
            let (samples, horizon, dt, temperature) = sizes;
            let (s0, s1, rho, gamma) = noise;
            let (smooth, from_current, seed) = switches;
            {
                let base = MppiConfig::for_bounds(&[0.0, -1.5], &[2.0, 1.5]);
                MppiConfig {
                    samples,
                    horizon,
                    dt,
                    temperature,
                    seed,
                    noise: NoiseSettings {
                        sigma: vec![s0, s1],
                        time_correlation: rho,
                        ..base.noise
                    },
                    update: UpdateSettings {
                        control_cost_weight: gamma,
                        smoothing: (smooth && horizon >= 5).then_some(SavitzkyGolay { window: 5, order: 2 }),
                        ..base.update
                    },
                    quirks: ReferenceQuirks {
                        rollout_points: if from_current {
                            RolloutPoints::FromCurrent
                        } else {
                            RolloutPoints::AfterEachControl
                        },
                        ..base.quirks
                    },
                    ..base
                }
            }
        })
}

/// A unicycle towards `goal` around a disc at `obstacle`.
fn problem(goal: [f32; 2], obstacle: [f32; 2]) -> Problem {
    Problem::new(Unicycle)
        .with_cost(GoalDistance { goal, weight: 10.0 })
        .with_cost(TerminalGoal { goal, weight: 10.0 })
        .with_cost(FixedObstacles {
            discs: vec![[obstacle[0], obstacle[1], 0.5]],
            ..FixedObstacles::new(100.0, 0.2)
        })
}

fn point() -> impl Strategy<Value = [f32; 2]> {
    [-1e3f32..1e3, -1e3f32..1e3]
}

/// States from ordinary to huge (where costs overflow), and non-finite ones.
fn states() -> impl Strategy<Value = [f32; 3]> {
    let component = prop_oneof![
        8 => -20.0f32..20.0,
        1 => prop::num::f32::ANY,
    ];
    [component.clone(), component.clone(), component]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn solves_give_finite_commands_in_bounds_or_typed_errors(
        config in configs(),
        goal in point(),
        obstacle in point(),
        state in states(),
        solves in 1usize..4,
    ) {
        let (lo, hi) = (config.control_min.clone(), config.control_max.clone());
        let mut ctrl = Controller::new(config, problem(goal, obstacle), SerialBackend::default()).unwrap();
        for step in 0..solves {
            let nominal = ctrl.nominal().to_vec();
            match ctrl.solve(&SolveContext::new(step as f32 * 0.1, &state)) {
                Ok(report) => {
                    for (ch, u) in report.command().iter().enumerate() {
                        prop_assert!(u.is_finite() && *u >= lo[ch] && *u <= hi[ch], "command {u}");
                    }
                    prop_assert!(report.trajectory.iter().all(|v| v.is_finite()));
                    prop_assert!(report.nominal_cost.is_finite());
                }
                Err(e) => {
                    let finite = state.iter().all(|v| v.is_finite());
                    // A finite state fails only for want of a finite rollout.
                    let typed = if finite { e.is_non_finite() } else { matches!(e, SolveError::State(_)) };
                    prop_assert!(typed, "{e:?} for state {state:?}");
                    prop_assert_eq!(ctrl.nominal(), &nominal[..]);
                }
            }
        }
    }

    #[test]
    fn results_are_bit_identical_across_chunks_and_threads(
        config in configs(),
        goal in point(),
        chunk in 1usize..9,
        state in [-5.0f32..5.0, -5.0f32..5.0, -3.0f32..3.0],
    ) {
        let ctx = SolveContext::new(0.0, &state);
        let obstacle = [1.0, 0.5];
        let mut serial = Controller::new(config.clone(), problem(goal, obstacle), SerialBackend::new(chunk)).unwrap();
        let backend = RayonBackend::new(2, chunk).unwrap();
        let mut rayon = Controller::new(config.clone(), problem(goal, obstacle), backend).unwrap();
        let mut reference = Controller::new(config, problem(goal, obstacle), SerialBackend::default()).unwrap();
        let expected = reference.solve(&ctx).map(fingerprint);
        prop_assert_eq!(serial.solve(&ctx).map(fingerprint), expected.clone());
        prop_assert_eq!(rayon.solve(&ctx).map(fingerprint), expected);
    }
}
