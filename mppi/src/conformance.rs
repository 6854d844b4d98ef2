//! The conformance suite every backend runs: the same checks for the serial, rayon and wgpu
//! backends, and for a third-party backend with one macro call. It is behind the core's
//! `conformance` feature, which a backend enables for its tests only
//! (`mppi = { version = "0.1", features = ["conformance"] }` in `[dev-dependencies]`).
//!
//! A [`Case`] is a config, a problem, a start state and optional walking agents. The
//! checks: [`agrees_with_serial`] (every rollout cost, the winning rollout and the nominal, solve
//! after solve, against [`SerialBackend`] within a [`Tolerance`]), [`weights_are_a_distribution`]
//! (non-negative, summing to one, the effective sample size in `[1, K]`, a finite command within
//! the bounds), [`is_deterministic`] (two fresh controllers, and one after `reset`, give the
//! same commands bit for bit), [`keeps_the_nominal_on_error`] (a bad state is an error and
//! leaves the nominal as it was) and [`part_changes_match_a_rebuild`] (a cost term changed
//! through its [`Handle`](crate::Handle), its device data included, gives the reports of a
//! controller built with the changed term, bit for bit).
//!
//! [`backend_conformance!`](crate::backend_conformance) writes one `#[test]` per check, each
//! running every case:
//!
//! ```
//! use mppi::conformance::{Case, Tolerance};
//! use mppi::{FnCost, FnDynamics, MppiConfig, Problem, SerialBackend};
//!
//! fn cases() -> Vec<Case> {
//!     let problem = || {
//!         let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
//!         Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _u: &[f32], _t| (x[0] - 1.0).powi(2)))
//!     };
//!     let config = MppiConfig { samples: 64, horizon: 10, ..MppiConfig::for_bounds(&[-1.0], &[1.0]) };
//!     vec![Case::new("integrator", config, problem, &[0.0])]
//! }
//!
//! // In a test file: `|| Some(backend)`, or `None` where the backend cannot run here (no device).
//! mppi::backend_conformance!(backend: || Some(SerialBackend::new(7)), cases: cases(), tolerance: Tolerance::EXACT);
//! # fn main() {
//! // Or one check at a time:
//! mppi::conformance::agrees_with_serial(SerialBackend::new(7), &cases()[0], Tolerance::EXACT);
//! # }
//! ```

use std::sync::Arc;

use crate::agents::{AgentPredictions, AgentState};
use crate::config::MppiConfig;
use crate::controller::Controller;
use crate::error::ConfigError;
use crate::gpu::GpuForm;
use crate::gpu::{DeviceData, WgslCode, WgslData};
use crate::kernel::{Backend, SerialBackend};
use crate::problem::Batch;
use crate::problem::Cost;
use crate::problem::Problem;
use crate::problem::SolveContext;
use crate::problem::step_single;

/// One problem the checks run: `solves` closed-loop solves from `start`, the state moved by the
/// serial controller's command, with `agents` (constant velocity) as the solve's agents.
#[derive(Clone)]
pub struct Case {
    /// Named in every failure.
    pub name: String,
    /// The controller's config.
    pub config: MppiConfig,
    /// Builds the problem (once per controller).
    pub problem: Arc<dyn Fn() -> Problem + Send + Sync>,
    /// The state of the first solve.
    pub start: Vec<f32>,
    /// Closed-loop solves per check.
    pub solves: usize,
    /// Agents at time 0, walking at their constant velocity; none by default.
    pub agents: Vec<AgentState>,
}

impl Case {
    /// A case of 4 solves without agents.
    pub fn new(
        name: &str,
        config: MppiConfig,
        problem: impl Fn() -> Problem + Send + Sync + 'static,
        start: &[f32],
    ) -> Self {
        Self {
            name: name.into(),
            config,
            problem: Arc::new(problem),
            start: start.to_vec(),
            solves: 4,
            agents: Vec::new(),
        }
    }

    /// The same case with `solves` solves.
    pub fn with_solves(mut self, solves: usize) -> Self {
        self.solves = solves;
        self
    }

    /// The same case among `agents`.
    pub fn with_agents(mut self, agents: Vec<AgentState>) -> Self {
        self.agents = agents;
        self
    }

    fn controller<B: Backend>(&self, backend: B) -> Controller<B> {
        Controller::new(self.config.clone(), (self.problem)(), backend)
            .unwrap_or_else(|e| panic!("{}: the controller cannot be built: {e}", self.name))
    }

    /// The agents' current states at `now` and their predictions at the controller's times.
    fn predictions<B: Backend>(&self, controller: &Controller<B>, now: f32) -> AgentPredictions {
        let at = |s: &AgentState, t: f32| {
            let [vx, vy] = s.velocity;
            AgentState::new(s.position[0] + vx * t, s.position[1] + vy * t, vx, vy)
        };
        let times: Vec<f32> = controller.prediction_times(now).collect();
        let current: Vec<AgentState> = self.agents.iter().map(|s| at(s, now)).collect();
        AgentPredictions::from_fn(&times, &current, |i, t| at(&self.agents[i], times[t]))
    }

    /// Solves from `state` at step `step`.
    fn solve<B: Backend>(&self, controller: &mut Controller<B>, step: usize, state: &[f32]) -> Vec<f32> {
        let now = step as f32 * self.config.dt;
        let agents = self.predictions(controller, now);
        match controller.solve(&SolveContext::new(now, state).with_agents(&agents)) {
            Ok(report) => report.command().to_vec(),
            Err(e) => panic!("{} solve {step}: {e}", self.name),
        }
    }

    /// Runs the closed loop on `controller`, calling `check` after each solve with the state it
    /// solved from.
    fn run<B: Backend>(&self, controller: &mut Controller<B>, mut check: impl FnMut(&[f32], &Controller<B>)) {
        let mut state = self.start.clone();
        for step in 0..self.solves {
            let command = self.solve(controller, step, &state);
            check(&state, controller);
            step_single(controller.problem().dynamics(), &mut state, &command, self.config.dt);
        }
    }
}

/// How far a backend may differ from [`SerialBackend`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Largest rollout-cost difference, relative to max(1, |serial cost|).
    pub cost: f64,
    /// Largest nominal-control difference.
    pub nominal: f32,
}

impl Tolerance {
    /// Bit for bit: what every CPU backend owes, for any chunk size and thread count.
    pub const EXACT: Self = Self {
        cost: 0.0,
        nominal: 0.0,
    };
    /// What a GPU owes: its own f32 rounding of the same operations.
    pub const GPU: Self = Self {
        cost: 1e-4,
        nominal: 1e-3,
    };
}

/// Rollout costs, the winning rollout (or a tie within tolerance) and the nominal agree with
/// [`SerialBackend`]'s at every solve; both solve from the states of the serial closed loop.
pub fn agrees_with_serial<B: Backend>(backend: B, case: &Case, tolerance: Tolerance) {
    let mut reference = case.controller(SerialBackend::default());
    let mut expected = Vec::new();
    case.run(&mut reference, |state, c| {
        expected.push((state.to_vec(), c.rollout_costs().to_vec(), c.nominal().to_vec()))
    });
    let mut tested = case.controller(backend);
    for (step, (state, costs, nominal)) in expected.iter().enumerate() {
        case.solve(&mut tested, step, state);
        let got = tested.rollout_costs();
        for (k, (a, b)) in costs.iter().zip(got).enumerate() {
            let rel = f64::from((a - b).abs()) / f64::from(a.abs()).max(1.0);
            assert!(
                rel <= tolerance.cost,
                "{} solve {step} rollout {k}: serial {a}, tested {b}",
                case.name
            );
        }
        let best = |v: &[f32]| (0..v.len()).min_by(|&i, &j| v[i].total_cmp(&v[j])).unwrap_or(0);
        let (bs, bt) = (best(costs), best(got));
        let tie = f64::from((costs[bt] - costs[bs]).abs()) <= tolerance.cost * f64::from(costs[bs].abs()).max(1.0);
        assert!(
            bs == bt || tie,
            "{} solve {step}: best rollout {bs} serially, {bt} tested",
            case.name
        );
        for (a, b) in nominal.iter().zip(tested.nominal()) {
            assert!(
                (a - b).abs() <= tolerance.nominal,
                "{} solve {step}: nominal {a} serially, {b} tested",
                case.name
            );
        }
    }
}

/// The weights are non-negative and sum to one, the effective sample size is in `[1, K]`, and
/// the command is finite and within the control bounds, at every solve.
pub fn weights_are_a_distribution<B: Backend>(backend: B, case: &Case) {
    let mut controller = case.controller(backend);
    let (min, max) = (case.config.control_min.clone(), case.config.control_max.clone());
    case.run(&mut controller, |_, c| {
        let weights = c.weights();
        let sum: f64 = weights.iter().map(|&w| f64::from(w)).sum();
        assert!(weights.iter().all(|&w| w >= 0.0), "{}: a negative weight", case.name);
        assert!((sum - 1.0).abs() < 1e-4, "{}: weights sum to {sum}", case.name);
        let ess = c.report().effective_sample_size;
        assert!(
            (1.0 - 1e-3..=weights.len() as f32 * 1.001).contains(&ess),
            "{}: ESS {ess}",
            case.name
        );
        for (j, u) in c.report().command().iter().enumerate() {
            assert!(
                u.is_finite() && (min[j]..=max[j]).contains(u),
                "{}: command {u} on channel {j}",
                case.name
            );
        }
    });
}

/// Two controllers built alike give the same commands bit for bit, and so does the first
/// again after [`Controller::reset`].
pub fn is_deterministic<B: Backend>(mut make: impl FnMut() -> B, case: &Case) {
    let commands = |controller: &mut Controller<B>| {
        let mut seen = Vec::new();
        case.run(controller, |_, c| seen.push(c.report().command().to_vec()));
        seen
    };
    let mut first = case.controller(make());
    let once = commands(&mut first);
    assert_eq!(
        once,
        commands(&mut case.controller(make())),
        "{}: a second controller differs",
        case.name
    );
    first.reset();
    assert_eq!(
        once,
        commands(&mut first),
        "{}: the controller differs after reset",
        case.name
    );
}

/// A state of the wrong length or with a NaN is an error, and the nominal is unchanged.
pub fn keeps_the_nominal_on_error<B: Backend>(backend: B, case: &Case) {
    let mut controller = case.controller(backend);
    case.solve(&mut controller, 0, &case.start);
    let nominal = controller.nominal().to_vec();
    let mut bad = case.start.clone();
    bad[0] = f32::NAN;
    let short = &case.start[..case.start.len() - 1];
    for state in [short, &bad[..]] {
        assert!(
            controller.solve(&SolveContext::new(0.1, state)).is_err(),
            "{}: {state:?} accepted",
            case.name
        );
        assert_eq!(
            controller.nominal(),
            &nominal[..],
            "{}: the nominal changed on an error",
            case.name
        );
    }
}

/// A cost term changed through its handle gives, for the same nominal and draw index (both
/// controllers just reset), the reports of a controller built with the changed term, bit for
/// bit; the term's target lives in device data, so a GPU backend must upload it again.
pub fn part_changes_match_a_rebuild<B: Backend>(mut make: impl FnMut() -> B, case: &Case) {
    let start = Target::new(&case.start, 1.0);
    let moved = Target::new(&case.start.iter().map(|x| x + 1.0).collect::<Vec<_>>(), 2.0);
    let controller = |target: Target, backend: B| {
        let mut problem = (case.problem)();
        let handle = problem.add_cost(target);
        let controller = Controller::new(case.config.clone(), problem, backend)
            .unwrap_or_else(|e| panic!("{}: the controller cannot be built: {e}", case.name));
        (controller, handle)
    };
    let reports = |controller: &mut Controller<B>| {
        let mut seen = Vec::new();
        case.run(controller, |_, c| {
            let r = c.report();
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            seen.push([
                bits(c.rollout_costs()),
                bits(c.weights()),
                bits(&r.optimal),
                bits(&r.best_terms),
            ]);
        });
        seen
    };
    let (mut changed, handle) = controller(start, make());
    reports(&mut changed);
    changed.reset();
    changed.set_part(handle, moved.clone()).expect("a valid target");
    let (mut built, _) = controller(moved, make());
    assert!(
        reports(&mut changed) == reports(&mut built),
        "{}: a term changed through its handle differs from one built so",
        case.name
    );
}

/// `weight * sum_i (x_i - target_i)^2` at every costed point, the target in device data.
#[derive(Clone)]
struct Target {
    target: DeviceData,
    weight: f32,
}

impl Target {
    fn new(target: &[f32], weight: f32) -> Self {
        Self {
            target: DeviceData::new(target.to_vec()),
            weight,
        }
    }
}

impl Cost for Target {
    fn name(&self) -> &str {
        "conformance target"
    }

    fn check_dims(&self, state_dim: usize, _control_dim: usize) -> Result<(), ConfigError> {
        crate::error::ensure_dim("conformance target", state_dim, self.target.words().len())
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        for (k, a) in acc.iter_mut().enumerate() {
            let mut sum = 0.0f32;
            for (i, &t) in self.target.words().iter().enumerate() {
                let d = state.get(i, k) - t;
                sum += d * d;
            }
            *a += self.weight * sum;
        }
    }

    fn gpu(&self) -> Option<&dyn GpuForm> {
        Some(self)
    }
}

impl GpuForm for Target {
    fn code(&self) -> WgslCode {
        WgslCode::new(
            "conformance_target",
            "
fn conformance_target_initial(base: u32) -> f32 { return 0.0f; }
fn conformance_target_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
    var sum = 0.0f;
    for (var i = 0u; i < NX; i++) {
        let d = x[i] - device_data[mppi_device_base + i];
        sum += d * d;
    }
    return acc + mppi_f32(base) * sum;
}
fn conformance_target_terminal(base: u32, x: State, acc: f32) -> f32 { return acc; }
fn conformance_target_finish(base: u32, acc: f32) -> f32 { return acc; }
",
        )
    }

    fn write_data(&self, data: &mut WgslData) {
        data.push(self.weight);
    }

    fn device_data(&self) -> Option<&DeviceData> {
        Some(&self.target)
    }
}

/// Writes one `#[test]` per check of [`crate::conformance`], each running every case.
///
/// `backend` is a closure returning `Some(backend)`, or `None` where the backend cannot run
/// here (the test then says so and passes); `cases` an expression giving the cases;
/// `tolerance` the [`Tolerance`] against [`SerialBackend`]. See the module docs.
#[macro_export]
macro_rules! backend_conformance {
    (backend: $make:expr, cases: $cases:expr, tolerance: $tolerance:expr $(,)?) => {
        /// Runs `check` on every case with a fresh backend, unless there is none here.
        fn conformance_each<B: $crate::Backend>(
            mut make: impl FnMut() -> Option<B>,
            check: impl Fn(&mut dyn FnMut() -> B, &$crate::conformance::Case),
        ) {
            if make().is_none() {
                eprintln!("skipping the conformance suite: no backend here");
                return;
            }
            for case in $cases {
                check(&mut || make().expect("the backend was available"), &case);
            }
        }

        #[test]
        fn conformance_agrees_with_the_serial_backend() {
            conformance_each($make, |make, case| {
                $crate::conformance::agrees_with_serial(make(), case, $tolerance)
            });
        }

        #[test]
        fn conformance_weights_are_a_distribution() {
            conformance_each($make, |make, case| {
                $crate::conformance::weights_are_a_distribution(make(), case)
            });
        }

        #[test]
        fn conformance_is_deterministic() {
            conformance_each($make, |make, case| {
                $crate::conformance::is_deterministic(&mut *make, case)
            });
        }

        #[test]
        fn conformance_part_changes_match_a_rebuild() {
            conformance_each($make, |make, case| {
                $crate::conformance::part_changes_match_a_rebuild(&mut *make, case)
            });
        }

        #[test]
        fn conformance_keeps_the_nominal_on_error() {
            conformance_each($make, |make, case| {
                $crate::conformance::keeps_the_nominal_on_error(make(), case)
            });
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{ConfigError, SolveError};
    use crate::kernel::RolloutJob;
    use crate::{FnCost, FnDynamics};

    fn case() -> Case {
        let problem = || {
            let model = FnDynamics::new("integrator", 1, 1, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
            Problem::new(model).with_cost(FnCost::new("to one", |x: &[f32], _u: &[f32], _t| (x[0] - 1.0).powi(2)))
        };
        let config = MppiConfig {
            samples: 32,
            horizon: 8,
            ..MppiConfig::for_bounds(&[-1.0], &[1.0])
        };
        Case::new("integrator", config, problem, &[0.0])
    }

    /// The serial backend with every cost raised by `offset` times the number of evaluations
    /// so far: wrong, and different at each call.
    struct Drifting {
        inner: SerialBackend,
        offset: f32,
        calls: f32,
    }

    impl Backend for Drifting {
        fn name(&self) -> &str {
            "drifting"
        }
        fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError> {
            self.inner.prepare(problem, samples, horizon)
        }
        fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) -> Result<(), SolveError> {
            self.inner.evaluate(job, costs)?;
            self.calls += 1.0;
            costs.iter_mut().for_each(|c| *c += self.offset * self.calls);
            Ok(())
        }
    }

    fn drifting(offset: f32) -> Drifting {
        Drifting {
            inner: SerialBackend::default(),
            offset,
            calls: 0.0,
        }
    }

    #[test]
    fn a_conforming_backend_passes_every_check() {
        let case = case();
        agrees_with_serial(SerialBackend::new(5), &case, Tolerance::EXACT);
        weights_are_a_distribution(SerialBackend::new(5), &case);
        is_deterministic(|| SerialBackend::new(5), &case);
        keeps_the_nominal_on_error(SerialBackend::new(5), &case);
        part_changes_match_a_rebuild(|| SerialBackend::new(5), &case);
    }

    #[test]
    #[should_panic(expected = "rollout 0: serial")]
    fn costs_off_by_a_little_fail_the_exact_check() {
        agrees_with_serial(drifting(1e-3), &case(), Tolerance::EXACT);
    }

    #[test]
    fn costs_off_by_a_little_pass_the_gpu_tolerance() {
        agrees_with_serial(drifting(1e-6), &case(), Tolerance::GPU);
    }

    #[test]
    #[should_panic(expected = "differs after reset")]
    fn a_backend_with_memory_is_not_deterministic() {
        // Offsets that grow with the calls change the weights' spread only through rounding,
        // so use a large one: the costs of later calls swamp the differences between rollouts.
        is_deterministic(|| drifting(1e3), &case());
    }
}
