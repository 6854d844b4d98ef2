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
            angles: vec![0],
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
        let fast = Kernel::assemble_for(&problem, 40, mppi::NoiseGenerator::Fast).unwrap();
        assert_ne!(
            fast,
            Kernel::assemble(&problem, 40).unwrap(),
            "the generator is part of the kernel"
        );
        assert!(fast.source().contains("return mppi_fast_normal_pair(key, counter);"));
        if let Err(e) = validate(fast.source()) {
            panic!("{name}, fast generator: {e}\n{}", fast.source());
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
fn parts_without_a_gpu_form_are_named() {
    let closure = FnDynamics::new("my model", 3, 2, |_x: &mut [f32], _u: &[f32], _dt| {}).unwrap();
    let message = backend_message(Kernel::assemble(&Problem::new(closure), 10).unwrap_err());
    assert!(message.contains("dynamics \"my model\" has no GPU form"), "{message}");
    let problem = Problem::new(Unicycle).with_cost(FnCost::new("my cost", |_x: &[f32], _u: &[f32], _t| 0.0));
    let message = backend_message(Kernel::assemble(&problem, 10).unwrap_err());
    assert!(message.contains("cost \"my cost\" has no GPU form"), "{message}");
}

/// Every record of `code` and of what it requires.
fn records(code: mppi::WgslCode, out: &mut Vec<mppi::gpu::RecordLayout>) {
    out.extend(code.records);
    for required in code.requires {
        records(required, out);
    }
}

#[test]
fn every_shipped_record_has_the_same_layout_in_rust_and_wgsl() {
    let mut all = Vec::new();
    for problem in [
        every_cost(Problem::new(Unicycle)),
        generic_costs(Problem::new(CartPole::default()), 4, 1),
        generic_costs(Problem::new(Pendulum::default()), 2, 1),
        Problem::new(WithControlChange::new(KinematicBicycle::new(1.0).unwrap())),
    ] {
        records(problem.dynamics().gpu().unwrap().code(), &mut all);
        for cost in problem.costs() {
            records(cost.gpu().unwrap().code(), &mut all);
        }
    }
    let mut names: Vec<_> = all.iter().map(|r| r.name).collect();
    names.sort_unstable();
    names.dedup();
    for expected in [
        "Field",
        "PgifHeader",
        "Segment",
        "CartPoleData",
        "FixedObstaclesHeader",
        "StateTrackingHeader",
    ] {
        assert!(names.contains(&expected), "{expected} missing from {names:?}");
    }
    for record in &all {
        mppi_wgpu::kernel::check_record(record).unwrap_or_else(|e| panic!("{e}"));
    }
}

mppi::wgsl_record! {
    /// A record that claims the name of the PGIF field record with another layout.
    struct Field {
        weight: f32,
    }
}

#[test]
fn two_records_of_one_name_are_refused() {
    let code = mppi::WgslCode::new(
        "impostor",
        "fn impostor_initial(base: u32) -> f32 { return 0.0f; }
fn impostor_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 { return acc; }
fn impostor_terminal(base: u32, x: State, acc: f32) -> f32 { return acc; }
fn impostor_finish(base: u32, acc: f32) -> f32 { return acc * Field_load(base).weight; }",
    )
    .with_record::<Field>();
    struct Impostor(mppi::WgslCode);
    impl mppi::Cost for Impostor {
        fn name(&self) -> &str {
            "impostor"
        }
        fn gpu(&self) -> Option<&dyn mppi::gpu::GpuForm> {
            Some(self)
        }
    }
    impl mppi::gpu::GpuForm for Impostor {
        fn code(&self) -> mppi::WgslCode {
            self.0.clone()
        }
    }
    let problem = Problem::new(Unicycle)
        .with_cost(PgifConfig::default().build().unwrap())
        .with_cost(Impostor(code));
    let message = backend_message(Kernel::assemble(&problem, 10).unwrap_err());
    assert!(
        message.contains("two different records are named \"Field\""),
        "{message}"
    );
}

#[test]
fn a_layout_that_wgsl_disagrees_with_is_named() {
    use mppi::gpu::{Member, RecordLayout};
    // As if Rust had put `b` after four bytes of padding.
    const PADDED: &[Member] = &[Member::of::<f32>("a", 0), Member::of::<f32>("b", 8)];
    const SHORT: &[Member] = &[Member::of::<f32>("a", 0), Member::of::<f32>("b", 4)];
    let padded = RecordLayout {
        name: "Padded",
        size: 12,
        members: PADDED,
    };
    let e = mppi_wgpu::kernel::check_record(&padded).unwrap_err();
    assert!(e.contains("member \"b\" is at byte 4 in WGSL but 8 in Rust"), "{e}");
    let short = RecordLayout {
        name: "Short",
        size: 12,
        members: SHORT,
    };
    let e = mppi_wgpu::kernel::check_record(&short).unwrap_err();
    assert!(e.contains("has 8 bytes in WGSL but 12 in Rust"), "{e}");
}
