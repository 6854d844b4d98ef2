//! Typed part handles: a goal or weight changed between solves gives the reports of a
//! controller built with it, bit for bit, on the CPU backends; bad values and foreign handles
//! are errors that leave the part as it was.

mod common;

use common::{goal_distance, path_deviation, terminal_goal};
use mppi::{Backend, Controller, FnCost, Handle, MppiConfig, Problem, SerialBackend, SolveContext};
use mppi_costs::{GoalDistance, TerminalGoal};
use mppi_cpu::RayonBackend;
use mppi_dynamics::{DoubleIntegrator, KinematicBicycle, Unicycle};

const STATE: [f32; 3] = [0.0, 0.0, 0.0];

/// The paper's navigation terms, with handles to the two goal terms.
fn navigation(goal: [f32; 2], weight: f32) -> (Problem, Handle<GoalDistance>, Handle<TerminalGoal>) {
    let mut problem = Problem::new(Unicycle);
    let distance = problem.add_cost(GoalDistance {
        goal,
        ..goal_distance()
    });
    let terminal = problem.add_cost(TerminalGoal { goal, weight });
    problem.push_cost(Box::new(path_deviation()));
    (problem, distance, terminal)
}

/// Each solve's rollout costs, weights, nominal and best terms, as bits.
fn solves<B: Backend>(controller: &mut Controller<B>, n: usize) -> Vec<Vec<u32>> {
    (0..n)
        .map(|i| {
            let report = controller.solve(&SolveContext::new(0.1 * i as f32, &STATE)).unwrap();
            let mut bits: Vec<u32> = report
                .optimal
                .iter()
                .chain(&report.best_terms)
                .map(|x| x.to_bits())
                .collect();
            bits.extend(
                controller
                    .rollout_costs()
                    .iter()
                    .chain(controller.weights())
                    .map(|x| x.to_bits()),
            );
            bits
        })
        .collect()
}

fn goal_and_weight_changes_match_a_rebuild<B: Backend>(mut backend: impl FnMut() -> B) {
    let (problem, distance, terminal) = navigation(common::GOAL, 1000.0);
    let mut changed = Controller::new(MppiConfig::paper(), problem, backend()).unwrap();
    let before = solves(&mut changed, 3);
    // Same nominal and draw index: both controllers start from a reset.
    changed.reset();
    changed.update_part(distance, |g| g.goal = [10.0, 3.0]).unwrap();
    changed
        .update_part(terminal, |g| {
            g.goal = [10.0, 3.0];
            g.weight = 250.0;
        })
        .unwrap();
    let (rebuilt, _, _) = navigation([10.0, 3.0], 250.0);
    let mut built = Controller::new(MppiConfig::paper(), rebuilt, backend()).unwrap();
    let after = solves(&mut changed, 3);
    assert_eq!(after, solves(&mut built, 3));
    assert_ne!(before, after, "the change must matter");
}

#[test]
fn goal_and_weight_changes_match_a_rebuild_on_the_serial_backend() {
    goal_and_weight_changes_match_a_rebuild(SerialBackend::default);
}

#[test]
fn goal_and_weight_changes_match_a_rebuild_on_the_rayon_backend() {
    goal_and_weight_changes_match_a_rebuild(|| RayonBackend::new(2, 64).unwrap());
}

#[test]
fn a_bad_value_names_its_field_and_leaves_the_part_unchanged() {
    let (problem, distance, terminal) = navigation(common::GOAL, 1000.0);
    let mut controller = Controller::new(MppiConfig::paper(), problem, SerialBackend::default()).unwrap();
    let err = controller.update_part(terminal, |g| g.weight = -1.0).unwrap_err();
    assert_eq!(err.field(), Some("terminal_goal.weight"));
    let err = controller
        .update_part(distance, |g| g.goal = [f32::NAN, 0.0])
        .unwrap_err();
    assert_eq!(err.field(), Some("goal_distance.goal"));
    assert_eq!(*controller.part(terminal).unwrap(), terminal_goal());
    assert_eq!(controller.part(distance).unwrap().goal, common::GOAL);
    // set_part returns what it replaced.
    let old = controller.set_part(
        terminal,
        TerminalGoal {
            goal: [1.0, 1.0],
            weight: 1.0,
        },
    );
    assert_eq!(old.unwrap(), terminal_goal());
}

#[test]
fn a_handle_of_another_problem_is_an_error() {
    let (_, distance, _) = navigation(common::GOAL, 1000.0);
    let (problem, ..) = navigation(common::GOAL, 1000.0);
    let mut controller = Controller::new(MppiConfig::paper(), problem, SerialBackend::default()).unwrap();
    let err = controller.update_part(distance, |g| g.weight = 1.0).unwrap_err();
    assert_eq!(err.field(), Some("handle"));
    assert!(err.to_string().contains("another problem"), "{err}");
}

#[test]
fn handles_are_found_by_name_and_type() {
    let (problem, distance, terminal) = navigation(common::GOAL, 1000.0);
    assert_eq!(problem.cost_handle::<GoalDistance>("goal_distance"), Some(distance));
    assert_eq!(problem.cost_handle::<TerminalGoal>("terminal_goal"), Some(terminal));
    assert_eq!(terminal.cost_index(), Some(1));
    // The right name with the wrong type, and a missing name, give none.
    assert_eq!(problem.cost_handle::<TerminalGoal>("goal_distance"), None);
    assert_eq!(problem.cost_handle::<GoalDistance>("pgif"), None);
    assert!(problem.dynamics_handle::<Unicycle>().is_some());
    assert!(problem.dynamics_handle::<KinematicBicycle>().is_none());
}

#[test]
fn a_model_changes_its_parameters_but_not_its_dimensions() {
    let problem = Problem::new(KinematicBicycle { wheelbase: 2.5 })
        .with_cost(FnCost::new("ahead", |x: &[f32], _u: &[f32], _t| -x[0]));
    let model = problem.dynamics_handle::<KinematicBicycle>().unwrap();
    assert_eq!(model.cost_index(), None);
    let config = MppiConfig::for_bounds(&[0.0, -0.5], &[2.0, 0.5]);
    let mut controller = Controller::new(config, problem, SerialBackend::default()).unwrap();
    controller.update_part(model, |m| m.wheelbase = 1.5).unwrap();
    assert_eq!(controller.part(model).unwrap().wheelbase, 1.5);
    let err = controller.update_part(model, |m| m.wheelbase = 0.0).unwrap_err();
    assert!(err.field().is_some_and(|f| f.contains("wheelbase")), "{err}");
    assert_eq!(controller.part(model).unwrap().wheelbase, 1.5);
    let state = [0.0f32; 4];
    assert!(controller.solve(&SolveContext::new(0.0, &state)).is_ok());
}

#[test]
fn a_model_is_replaced_by_one_of_another_type_with_the_same_dimensions() {
    let ahead = || FnCost::new("ahead", |x: &[f32], _u: &[f32], _t| -x[0]);
    let config = MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0]);
    let problem = Problem::new(KinematicBicycle { wheelbase: 2.5 }).with_cost(ahead());
    let model = problem.dynamics_handle::<KinematicBicycle>().unwrap();
    let mut replaced = Controller::new(config.clone(), problem, SerialBackend::default()).unwrap();
    let rebuilt = Problem::new(DoubleIntegrator).with_cost(ahead());
    let mut rebuilt = Controller::new(config, rebuilt, SerialBackend::default()).unwrap();
    // Three states instead of four: refused, naming the field, and the bicycle stays.
    let err = replaced.replace_dynamics(Box::new(Unicycle)).err().unwrap();
    assert_eq!(err.field(), Some("dynamics"), "{err}");
    let err = replaced
        .replace_dynamics(Box::new(KinematicBicycle { wheelbase: 0.0 }))
        .err()
        .unwrap();
    assert!(err.field().is_some_and(|f| f.contains("wheelbase")), "{err}");
    assert_eq!(replaced.part(model).unwrap().wheelbase, 2.5);
    let old = replaced.replace_dynamics(Box::new(DoubleIntegrator)).unwrap();
    assert_eq!(old.name(), "kinematic_bicycle");
    assert_eq!(replaced.problem().dynamics().name(), "double_integrator");
    // The bicycle's handle no longer names a bicycle: an error, not a panic.
    let err = replaced.part(model).unwrap_err();
    assert_eq!(err.field(), Some("handle"), "{err}");
    assert!(replaced.update_part(model, |m| m.wheelbase = 1.0).is_err());
    assert!(replaced.problem().dynamics_handle::<DoubleIntegrator>().is_some());
    // Solves as a controller built with the new model, bit for bit.
    let state = [0.1f32, -0.2, 0.3, 0.0];
    for i in 0..3 {
        let ctx = SolveContext::new(0.1 * i as f32, &state);
        let a = replaced.solve(&ctx).unwrap().optimal.clone();
        let b = rebuilt.solve(&ctx).unwrap().optimal.clone();
        assert_eq!(
            a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!(
            replaced.rollout_costs().iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            rebuilt.rollout_costs().iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn a_term_built_from_a_spec_is_replaced_by_index() {
    let spec: Box<dyn mppi::CostSpec> = Box::new(TerminalGoal {
        goal: [10.0, 3.0],
        weight: 250.0,
    });
    let (problem, ..) = navigation(common::GOAL, 1000.0);
    let mut replaced = Controller::new(MppiConfig::paper(), problem, SerialBackend::default()).unwrap();
    let old = replaced.replace_cost(1, spec.build().unwrap()).unwrap();
    assert_eq!(old.name(), "terminal_goal");
    let (problem, ..) = navigation(common::GOAL, 1000.0);
    let mut typed = Controller::new(MppiConfig::paper(), problem, SerialBackend::default()).unwrap();
    let handle = typed.problem().cost_handle::<TerminalGoal>("terminal_goal").unwrap();
    typed
        .update_part(handle, |g| {
            *g = TerminalGoal {
                goal: [10.0, 3.0],
                weight: 250.0,
            }
        })
        .unwrap();
    assert_eq!(solves(&mut replaced, 2), solves(&mut typed, 2));
    let bad = Box::new(TerminalGoal {
        goal: [0.0, 0.0],
        weight: -1.0,
    });
    assert_eq!(
        replaced.replace_cost(1, bad).err().unwrap().field(),
        Some("terminal_goal.weight")
    );
    assert_eq!(replaced.replace_cost(9, old).err().unwrap().field(), Some("cost index"));
}

/// The serial backend, counting the changes it is told of.
struct Counting(SerialBackend, std::sync::Arc<std::sync::atomic::AtomicUsize>);

impl Backend for Counting {
    fn name(&self) -> &str {
        "counting"
    }
    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), mppi::ConfigError> {
        self.0.prepare(problem, samples, horizon)
    }
    fn parts_changed(&mut self, _problem: &Problem) -> Result<(), mppi::ConfigError> {
        self.1.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Ok(())
    }
    fn evaluate(&mut self, job: &mppi::RolloutJob<'_>, costs: &mut [f32]) -> Result<(), mppi::SolveError> {
        self.0.evaluate(job, costs)
    }
}

#[test]
fn a_boxed_backend_is_told_of_every_change() {
    let told = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let backend: Box<dyn Backend> = Box::new(Counting(SerialBackend::default(), told.clone()));
    let (problem, distance, _) = navigation(common::GOAL, 1000.0);
    let mut controller = Controller::new(MppiConfig::paper(), problem, backend).unwrap();
    controller.update_part(distance, |g| g.weight = 10.0).unwrap();
    controller.replace_cost(1, Box::new(terminal_goal())).map(drop).unwrap();
    controller.replace_dynamics(Box::new(Unicycle)).map(drop).unwrap();
    // A rejected value never reaches the backend.
    assert!(controller.update_part(distance, |g| g.weight = -1.0).is_err());
    assert!(controller.replace_dynamics(Box::new(DoubleIntegrator)).is_err());
    assert_eq!(told.load(std::sync::atomic::Ordering::Relaxed), 3);
}

/// A lane-form integrator `x += gain u dt`; a gain that is not finite and > 0 is refused.
#[derive(Clone)]
struct Gained {
    gain: f32,
}

impl mppi::RealDynamics for Gained {
    fn name(&self) -> &str {
        "gained integrator"
    }
    fn state_dim(&self) -> usize {
        1
    }
    fn control_dim(&self) -> usize {
        1
    }
    fn validate(&self) -> Result<(), mppi::ConfigError> {
        mppi::error::ensure_positive("gained.gain", self.gain)
    }
    #[inline(always)]
    fn step<R: mppi::Real>(&self, x: &mut [R], u: &[R], dt: R) {
        x[0] += u[0] * dt * self.gain;
    }
}

/// A lane-form squared distance of the first state component to `goal`, which must be finite.
#[derive(Clone)]
struct ToGoal {
    goal: f32,
}

impl mppi::RealCost for ToGoal {
    fn name(&self) -> &str {
        "to goal"
    }
    fn validate(&self) -> Result<(), mppi::ConfigError> {
        mppi::error::ensure_finite("to_goal.goal", self.goal)
    }
    #[inline(always)]
    fn running<R: mppi::Real>(&self, x: &[R], _u: &[R], _point: usize) -> R {
        (x[0] - self.goal) * (x[0] - self.goal)
    }
}

/// Lane-form parts change through their handles as built-in ones do: a new goal reverses the
/// command; a bad goal or gain is refused and the part keeps its value.
#[test]
fn lane_form_parts_change_through_handles_and_refuse_bad_values() {
    use mppi::{LaneCost, LaneDynamics};
    let mut problem = Problem::new(LaneDynamics::new(Gained { gain: 1.0 }).unwrap());
    let goal = problem.add_cost(LaneCost::new(ToGoal { goal: 1.0 }));
    let model = problem.dynamics_handle::<LaneDynamics<Gained>>().unwrap();
    let config = MppiConfig {
        temperature: 0.1,
        ..MppiConfig::for_bounds(&[-1.0], &[1.0])
    };
    let mut controller = Controller::new(config, problem, SerialBackend::default()).unwrap();
    assert!(controller.command(&[0.0]).unwrap()[0] > 0.0);
    controller.update_part(goal, |c| c.model_mut().goal = -1.0).unwrap();
    let reversed = (0..10).map(|_| controller.command(&[0.0]).unwrap()[0]).last().unwrap();
    assert!(reversed < 0.0, "{reversed}");

    let refused = controller.update_part(goal, |c| c.model_mut().goal = f32::NAN);
    assert_eq!(refused.unwrap_err().field(), Some("to_goal.goal"));
    assert_eq!(controller.part(goal).unwrap().model().goal, -1.0);
    let refused = controller.update_part(model, |m| m.model_mut().gain = -2.0);
    assert_eq!(refused.unwrap_err().field(), Some("gained.gain"));
    assert_eq!(controller.part(model).unwrap().model().gain, 1.0);
    controller.update_part(model, |m| m.model_mut().gain = 2.0).unwrap();
    assert_eq!(controller.part(model).unwrap().model().gain, 2.0);
}
