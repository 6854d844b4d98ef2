//! Every kernel the built-in parts can assemble is valid WGSL (naga), and parts without a WGSL
//! form are named in the error. No device needed.

use mppi::{ConfigError, FnCost, FnDynamics, Problem};
use mppi_costs::{
    AgentClearanceConfig, ControlEffort, ControlRate, ControlTracking, FixedObstacles, GoalDistance, PathDeviation,
    PathForm, PgifConfig, StateLimits, StateTracking, TerminalGoal,
};
use mppi_dynamics::{CartPole, DoubleIntegrator, KinematicBicycle, Pendulum, Unicycle, WithControlChange};
use mppi_wgpu::{Kernel, kernel::validate};

fn every_cost(problem: Problem) -> Problem {
    problem
        .with_cost(GoalDistance {
            goal: [1.0, 2.0],
            weight: 1.0,
        })
        .with_cost(TerminalGoal {
            goal: [1.0, 2.0],
            weight: 1.0,
        })
        .with_cost(PathDeviation {
            path: vec![[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]],
            weight: 1.0,
            form: PathForm::Norm,
            extend_ends: true,
        })
        .with_cost(PgifConfig::default().build().unwrap())
        .with_cost(AgentClearanceConfig::paper().build().unwrap())
        .with_cost(ControlEffort {
            weights: vec![1.0, 2.0],
        })
        // A second term of the same type shares the source.
        .with_cost(GoalDistance {
            goal: [3.0, 2.0],
            weight: 2.0,
        })
}

/// The state-generic terms, for a model with `nx` states and `nu` controls, and the fixed
/// obstacles (every shape) for planar models.
fn generic_costs(problem: Problem, nx: usize, nu: usize) -> Problem {
    let problem = problem
        .with_cost(StateTracking {
            reference: vec![vec![1.0; nx], vec![2.0; nx]],
            weights: vec![1.0; nx],
            terminal_weights: vec![3.0; nx],
        })
        .with_cost(StateTracking::to_state(vec![0.5; nx], vec![1.0; nx]))
        .with_cost(ControlTracking {
            target: vec![0.5; nu],
            weights: vec![1.0; nu],
        })
        .with_cost(StateLimits {
            min: vec![-1.0; nx],
            max: vec![f32::INFINITY; nx],
            weight: 2.0,
        });
    if nx < 4 {
        return problem;
    }
    problem.with_cost(FixedObstacles {
        discs: vec![[1.0, 1.0, 0.5]],
        segments: vec![[[0.0, -1.0], [3.0, -1.0]]],
        polygons: vec![
            vec![[2.0, 0.0], [3.0, 0.0], [3.0, 1.0]],
            vec![[5.0, 0.0], [6.0, 0.0], [6.0, 1.0], [5.0, 1.0]],
        ],
        ..FixedObstacles::new(10.0, 0.3)
    })
}

#[test]
fn new_models_and_costs_assemble_into_valid_kernels() {
    for (name, problem) in [
        ("double integrator", generic_costs(Problem::new(DoubleIntegrator), 4, 2)),
        ("pendulum", generic_costs(Problem::new(Pendulum::default()), 2, 1)),
        ("cart-pole", generic_costs(Problem::new(CartPole::default()), 4, 1)),
        ("unicycle", generic_costs(Problem::new(Unicycle), 3, 2)),
        (
            "bicycle with control change",
            generic_costs(
                Problem::new(WithControlChange::new(KinematicBicycle::new(1.0).unwrap())),
                8,
                2,
            )
            .with_cost(ControlRate {
                weights: vec![1.0, 2.0],
            })
            .with_cost(ControlEffort {
                weights: vec![1.0, 1.0],
            }),
        ),
    ] {
        for horizon in [1, 40] {
            let kernel = Kernel::assemble(&problem, horizon).unwrap();
            if let Err(e) = validate(kernel.source()) {
                panic!("{name}, horizon {horizon}: {e}\n{}", kernel.source());
            }
        }
    }
}

#[test]
fn built_in_parts_assemble_into_valid_kernels() {
    for (name, problem) in [
        ("unicycle", every_cost(Problem::new(Unicycle))),
        ("bicycle", every_cost(Problem::new(KinematicBicycle::new(1.0).unwrap()))),
        ("no costs", Problem::new(Unicycle)),
    ] {
        for horizon in [1, 40] {
            let kernel = Kernel::assemble(&problem, horizon).unwrap();
            if let Err(e) = validate(kernel.source()) {
                panic!("{name}, horizon {horizon}: {e}\n{}", kernel.source());
            }
        }
    }
}

#[test]
fn validation_reports_bad_wgsl() {
    let err = validate("fn main() { let x: f32 = undefined_name; }").unwrap_err();
    assert!(err.contains("undefined_name"), "{err}");
}

fn backend_message(e: ConfigError) -> String {
    match e {
        ConfigError::Backend { backend, message } => {
            assert_eq!(backend, "wgpu");
            message
        }
        other => panic!("expected a backend error, got {other}"),
    }
}

#[test]
fn parts_without_wgsl_are_named() {
    let closure = FnDynamics::new("my model", 3, 2, |_x: &mut [f32], _u: &[f32], _dt| {}).unwrap();
    let message = backend_message(Kernel::assemble(&Problem::new(closure), 10).unwrap_err());
    assert!(message.contains("dynamics \"my model\" has no WGSL form"), "{message}");
    let problem = Problem::new(Unicycle).with_cost(FnCost::new("my cost", |_x: &[f32], _u: &[f32], _t| 0.0));
    let message = backend_message(Kernel::assemble(&problem, 10).unwrap_err());
    assert!(message.contains("cost \"my cost\" has no WGSL form"), "{message}");
}
