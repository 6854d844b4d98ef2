//! The controller and its solve report as Python classes.

use mppi::{AgentPredictions, AgentState, Backend, Controller, MppiConfig, Problem, SolveContext};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyIndexError, PyValueError};
use pyo3::prelude::*;

use crate::arrays::{from_f32, to_f32, to_f32_shaped};
use crate::compiled::{Link, Sizing};
use crate::errors;
use crate::parts::{Context, PyCost, PyDynamics, PythonBackend, Shared};
use crate::spec::{self, BackendSpec};

type Core = Controller<Box<dyn Backend + Sync>>;

/// An MPPI controller over a problem of built-in parts (dicts, as in the TOML configs),
/// compiled parts and/or Python parts ([`PyDynamics`], [`PyCost`]).
#[pyclass(module = "mppi", name = "Controller")]
pub struct PyController {
    core: Core,
    /// Where the Python parts store their exceptions; `None` when no part calls Python (every
    /// part built-in or compiled), and the solve then runs without the GIL.
    python: Option<Shared>,
    /// The params links of the compiled parts: the model's and each cost term's.
    links: Links,
    /// What a compiled step's buffers are sized for.
    sizing: Sizing,
}

/// The params links of a problem's compiled parts, by slot.
#[derive(Default)]
struct Links {
    dynamics: Option<Link>,
    costs: Vec<Option<Link>>,
}

impl Links {
    /// Refreshes every compiled part's snapshot of its params (before a solve).
    fn sync(&self) {
        self.dynamics
            .iter()
            .chain(self.costs.iter().flatten())
            .for_each(Link::sync);
    }
}

/// Builds the problem from the Python arguments, giving Python parts `cx.shared`; returns it,
/// the compiled parts' links and whether any part calls Python.
fn problem(
    py: Python<'_>,
    dynamics: &Bound<'_, PyAny>,
    costs: &[Bound<'_, PyAny>],
    cx: &Context<'_>,
) -> PyResult<(Problem, Links, bool)> {
    let mut links = Links::default();
    let mut python = false;
    let model: Box<dyn mppi::Dynamics> = match dynamics.cast::<PyDynamics>() {
        Ok(d) => {
            let built = d.get().part(py, cx);
            python |= built.python;
            links.dynamics = built.link;
            built.part
        }
        Err(_) => spec::dynamics(dynamics)?,
    };
    let mut terms: Vec<Box<dyn mppi::Cost>> = Vec::new();
    for (i, c) in costs.iter().enumerate() {
        terms.push(match c.cast::<PyCost>() {
            Ok(c) => {
                let built = c.get().part(py, cx);
                python |= built.python;
                links.costs.push(built.link);
                built.part
            }
            Err(_) => {
                links.costs.push(None);
                spec::cost(c, &format!("costs[{i}]"))?
            }
        });
    }
    Ok((Problem::from_boxed(model, terms), links, python))
}

impl PyController {
    fn build(
        config: MppiConfig,
        (problem, links): (Problem, Links),
        backend: Box<dyn Backend + Sync>,
        python: Option<Shared>,
        sizing: Sizing,
    ) -> PyResult<Self> {
        let core = Controller::new(config, problem, backend).map_err(errors::config)?;
        Ok(Self {
            core,
            python,
            links,
            sizing,
        })
    }

    /// Runs `solve` on the core, the compiled parts' params refreshed first: without the GIL
    /// when no part calls Python; otherwise on this thread, re-raising a Python part's
    /// exception with the nominal as it was before.
    fn run(
        &mut self,
        py: Python<'_>,
        solve: impl FnOnce(&mut Core) -> Result<(), mppi::SolveError> + Send,
    ) -> PyResult<()> {
        self.links.sync();
        let Some(slot) = &self.python else {
            let core = &mut self.core;
            return py.detach(|| solve(core)).map_err(errors::solve);
        };
        let before = self.core.nominal().to_vec();
        let solved = solve(&mut self.core);
        if let Some(e) = slot.take() {
            // The controller restores the nominal itself when the evaluation fails, but not
            // when the exception came from its replays of the best rollout and the nominal.
            self.core.set_nominal(&before).map_err(errors::config)?;
            return Err(e);
        }
        solved.map_err(errors::solve)
    }

    fn state(&self, state: &Bound<'_, PyAny>) -> PyResult<Vec<f32>> {
        to_f32_shaped(state, "state", &[self.core.problem().dynamics().state_dim()])
    }

    /// The agents of a solve at `time` from `(n, 4)` current states and optional `(n, T, 4)`
    /// predictions (constant velocity when absent).
    fn agents(
        &self,
        time: f32,
        agents: &Bound<'_, PyAny>,
        predictions: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<AgentPredictions> {
        let (data, shape) = to_f32(agents, "agents")?;
        if shape.len() != 2 || shape[1] != 4 {
            return Err(PyValueError::new_err(format!(
                "agents: shape {shape:?}, expected (n, 4): x, y, vx, vy per agent"
            )));
        }
        let current: Vec<AgentState> = data
            .chunks_exact(4)
            .map(|s| AgentState::new(s[0], s[1], s[2], s[3]))
            .collect();
        let times: Vec<f32> = self.core.prediction_times(time).collect();
        let steps = times.len();
        let predicted = match predictions {
            Some(p) => to_f32_shaped(p, "predictions", &[current.len(), steps, 4])?,
            None => current
                .iter()
                .flat_map(|s| {
                    times.iter().flat_map(move |t| {
                        let dt = t - time;
                        [
                            s.position[0] + s.velocity[0] * dt,
                            s.position[1] + s.velocity[1] * dt,
                            s.velocity[0],
                            s.velocity[1],
                        ]
                    })
                })
                .collect(),
        };
        Ok(AgentPredictions::from_fn(&times, &current, |i, t| {
            let s = &predicted[(i * steps + t) * 4..][..4];
            AgentState::new(s[0], s[1], s[2], s[3])
        }))
    }

    fn report(&self, py: Python<'_>) -> PyResult<PySolveReport> {
        let (c, r) = (self.core.config(), self.core.report());
        let (t, nu, nx) = (c.horizon, c.control_dim(), self.core.problem().dynamics().state_dim());
        let points = r.trajectory.len() / nx.max(1);
        Ok(PySolveReport {
            command: PyArray1::from_slice(py, r.command()).unbind(),
            optimal: from_f32(py, &r.optimal, &[t, nu])?
                .cast_into::<PyArray2<f32>>()?
                .unbind(),
            trajectory: from_f32(py, &r.trajectory, &[points, nx])?
                .cast_into::<PyArray2<f32>>()?
                .unbind(),
            rollout_costs: PyArray1::from_slice(py, self.core.rollout_costs()).unbind(),
            weights: PyArray1::from_slice(py, self.core.weights()).unbind(),
            best_terms: PyArray1::from_slice(py, &r.best_terms).unbind(),
            cost_names: self.core.cost_names().map(str::to_string).collect(),
            effective_sample_size: r.effective_sample_size,
            degenerate: r.degenerate,
            min_cost: r.min_cost,
            mean_cost: r.mean_cost,
            nominal_cost: r.nominal_cost,
            control_cost: r.control_cost,
            temperature: r.temperature,
            non_finite: r.non_finite,
            best_rollout: r.best_rollout,
            iterations: r.iterations,
            deadline_hit: r.deadline_hit,
            solve_index: r.solve_index,
        })
    }

    /// What a new part of this controller needs: `shared` for a Python part, and the sizing
    /// of a compiled step's buffers.
    fn context<'a>(&self, shared: &'a Shared) -> Context<'a> {
        Context {
            shared,
            sizing: self.sizing,
        }
    }

    /// Refuses a Python part (`what`, named in the error) for a controller built without one:
    /// its backend may run rollouts on worker threads, which must not call Python.
    fn check_python(&self, python: bool, what: &str) -> PyResult<()> {
        if python && self.python.is_none() {
            return Err(PyValueError::new_err(format!(
                "a Python {what} needs a controller built with a Python part (its solves run on the calling thread); \
                 a compiled one fits any controller"
            )));
        }
        Ok(())
    }

    /// The index of cost term `which`: an index, or the name of the first term so named.
    fn cost_index(&self, which: &Bound<'_, PyAny>) -> PyResult<usize> {
        let count = self.core.problem().costs().len();
        if let Ok(name) = which.extract::<String>() {
            return self
                .core
                .cost_names()
                .position(|n| n == name)
                .ok_or_else(|| PyValueError::new_err(format!("no cost term named {name:?}")));
        }
        let index: usize = which.extract()?;
        if index >= count {
            return Err(PyIndexError::new_err(format!(
                "cost index {index}: the problem has {count} terms"
            )));
        }
        Ok(index)
    }
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (mppi, dynamics, costs = None, *, backend = None))]
    fn new(
        py: Python<'_>,
        mppi: &Bound<'_, PyAny>,
        dynamics: &Bound<'_, PyAny>,
        costs: Option<&Bound<'_, PyAny>>,
        backend: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let config: MppiConfig = spec::from_py(mppi, "mppi")?;
        let costs: Vec<Bound<'_, PyAny>> = match costs {
            Some(c) => c.try_iter()?.collect::<PyResult<_>>()?,
            None => Vec::new(),
        };
        let shared = Shared::default();
        let backend: Option<BackendSpec> = backend.map(|b| spec::from_py(b, "backend")).transpose()?;
        let spec = backend.unwrap_or_default();
        let calls_python = dynamics.cast::<PyDynamics>().is_ok_and(|d| d.get().calls_python())
            || costs
                .iter()
                .any(|c| c.cast::<PyCost>().is_ok_and(|c| c.get().calls_python()));
        let sizing = match calls_python {
            // The Python backend: all K rollouts as one chunk, on the calling thread.
            true => Sizing {
                threads: 1,
                chunk: config.samples.max(1),
            },
            false => spec.sizing(config.samples),
        };
        let cx = Context {
            shared: &shared,
            sizing,
        };
        let (problem, links, python) = problem(py, dynamics, &costs, &cx)?;
        debug_assert_eq!(python, calls_python);
        if !python {
            return Self::build(
                config,
                (problem, links),
                spec.build().map_err(errors::config)?,
                None,
                sizing,
            );
        }
        if matches!(backend, Some(BackendSpec::Rayon { .. } | BackendSpec::Spin { .. })) {
            return Err(PyValueError::new_err(
                "backend: Python callables run on the calling thread; give {\"kind\": \"serial\"} or no backend \
                 (compiled parts run on any backend)",
            ));
        }
        Self::build(
            config,
            (problem, links),
            Box::new(PythonBackend::new(shared.clone())),
            Some(shared),
            sizing,
        )
    }

    /// A controller from a TOML file with `[mppi]` and `[problem]` tables and an optional
    /// `backend` (the schema of `examples/config-run`, whose other tables are ignored);
    /// `backend` here overrides the file's.
    #[staticmethod]
    #[pyo3(signature = (path, *, backend = None))]
    fn from_toml(path: std::path::PathBuf, backend: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let file = spec::load(&path).map_err(errors::config)?;
        let backend = match backend {
            Some(b) => spec::from_py(b, "backend")?,
            None => file.backend.unwrap_or_default(),
        };
        let problem = file.problem.build().map_err(errors::config)?;
        let links = Links {
            dynamics: None,
            costs: (0..problem.costs().len()).map(|_| None).collect(),
        };
        let sizing = backend.sizing(file.mppi.samples);
        Self::build(
            file.mppi,
            (problem, links),
            backend.build().map_err(errors::config)?,
            None,
            sizing,
        )
    }

    /// Solves from `state` at the controller's own clock (0 after construction or `reset`,
    /// then `dt` later per call) with no agents; returns the control to apply, `(control_dim,)`.
    fn command<'py>(&mut self, py: Python<'py>, state: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let state = self.state(state)?;
        self.run(py, |core| core.command(&state).map(drop))?;
        Ok(PyArray1::from_slice(py, self.core.report().command()))
    }

    /// One solve from `state` at `time` (s), with the agents' current states `(n, 4)`
    /// `[x, y, vx, vy]` and optionally their predictions `(n, horizon, 4)` at
    /// `prediction_times(time)` (constant velocity when left out).
    #[pyo3(signature = (state, *, time = 0.0, agents = None, predictions = None))]
    fn solve(
        &mut self,
        py: Python<'_>,
        state: &Bound<'_, PyAny>,
        time: f32,
        agents: Option<&Bound<'_, PyAny>>,
        predictions: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PySolveReport> {
        let state = self.state(state)?;
        let agents = match agents {
            Some(a) => self.agents(time, a, predictions)?,
            None if predictions.is_some() => return Err(PyValueError::new_err("predictions: give agents too")),
            None => AgentPredictions::new(),
        };
        self.run(py, |core| {
            core.solve(&SolveContext::new(time, &state).with_agents(&agents))
                .map(drop)
        })?;
        self.report(py)
    }

    /// Back to the initial nominal and the clock at 0 (a new episode with the same seed).
    fn reset(&mut self) {
        self.core.reset();
    }

    /// Sets the noise seed and resets.
    fn reseed(&mut self, #[pyo3(from_py_with = crate::args::seed)] seed: u64) {
        self.core.reseed(seed);
    }

    /// The noise seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.core.config().seed
    }

    /// The nominal control sequence the next solve samples around, `(horizon, control_dim)`.
    #[getter]
    fn nominal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let c = self.core.config();
        from_f32(py, self.core.nominal(), &[c.horizon, c.control_dim()])
    }

    /// Replaces the nominal, `(horizon, control_dim)`.
    fn set_nominal(&mut self, nominal: &Bound<'_, PyAny>) -> PyResult<()> {
        let c = self.core.config();
        let data = to_f32_shaped(nominal, "nominal", &[c.horizon, c.control_dim()])?;
        self.core.set_nominal(&data).map_err(errors::config)
    }

    /// Tells the next solve the command applied last, `(control_dim,)`, when it is not the
    /// one the last solve returned (a filter changed it): a `control_rate` term prices the
    /// first step's change against it.
    fn set_applied_command(&mut self, command: &Bound<'_, PyAny>) -> PyResult<()> {
        let data = to_f32_shaped(command, "command", &[self.core.config().control_dim()])?;
        self.core.set_applied_command(&data).map_err(errors::config)
    }

    /// Replaces cost term `which` (its index or name) for the next solves with the built-in
    /// term `spec` describes (a dict as in the TOML configs), a compiled `Cost` or, in a
    /// controller built with a Python part, any `Cost`; a bad spec raises `ValueError` and
    /// leaves the term as it was.
    fn set_cost(&mut self, py: Python<'_>, which: &Bound<'_, PyAny>, spec: &Bound<'_, PyAny>) -> PyResult<()> {
        let index = self.cost_index(which)?;
        let shared = self.python.clone().unwrap_or_default();
        let (cost, link): (Box<dyn mppi::Cost>, _) = match spec.cast::<PyCost>() {
            Ok(c) => {
                let built = c.get().part(py, &self.context(&shared));
                self.check_python(built.python, "cost")?;
                (built.part, built.link)
            }
            Err(_) => (spec::cost(spec, &format!("costs[{index}]"))?, None),
        };
        self.core.replace_cost(index, cost).map_err(errors::config)?;
        self.links.costs[index] = link;
        Ok(())
    }

    /// Replaces the dynamics for the next solves with the built-in model `spec` describes (a
    /// dict as in the TOML configs), a compiled `Dynamics` or, in a controller built with a
    /// Python part, any `Dynamics`. The new model must keep `state_dim` and `control_dim`; a
    /// bad spec or other dimensions raise `ValueError` naming the field, and leave the model
    /// and the nominal as they were.
    fn set_dynamics(&mut self, py: Python<'_>, spec: &Bound<'_, PyAny>) -> PyResult<()> {
        let shared = self.python.clone().unwrap_or_default();
        let (model, link): (Box<dyn mppi::Dynamics>, _) = match spec.cast::<PyDynamics>() {
            Ok(d) => {
                let built = d.get().part(py, &self.context(&shared));
                self.check_python(built.python, "dynamics")?;
                (built.part, built.link)
            }
            Err(_) => (spec::dynamics(spec)?, None),
        };
        self.core.replace_dynamics(model).map_err(errors::config)?;
        self.links.dynamics = link;
        Ok(())
    }

    /// Names of the cost terms, in the order of `SolveReport.best_terms`.
    #[getter]
    fn cost_names(&self) -> Vec<String> {
        self.core.cost_names().map(str::to_string).collect()
    }

    /// Absolute times (s) at which a solve at `time` expects agent predictions, `(horizon,)`.
    fn prediction_times<'py>(&self, py: Python<'py>, time: f32) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_vec(py, self.core.prediction_times(time).collect())
    }

    /// Number of state components.
    #[getter]
    fn state_dim(&self) -> usize {
        self.core.problem().dynamics().state_dim()
    }

    /// Number of control components.
    #[getter]
    fn control_dim(&self) -> usize {
        self.core.config().control_dim()
    }

    /// Steps of the horizon.
    #[getter]
    fn horizon(&self) -> usize {
        self.core.config().horizon
    }

    /// Rollouts per solve.
    #[getter]
    fn samples(&self) -> usize {
        self.core.config().samples
    }

    /// Time step (s).
    #[getter]
    fn dt(&self) -> f32 {
        self.core.config().dt
    }

    /// The backend's name (`serial`, `rayon`, `spin`, or `python` when a part calls Python).
    #[getter]
    fn backend(&self) -> &str {
        self.core.backend().name()
    }
}

/// What one solve reports, as NumPy arrays (copies) and numbers.
#[pyclass(module = "mppi", name = "SolveReport", frozen)]
pub struct PySolveReport {
    /// The control to apply now, `(control_dim,)`.
    #[pyo3(get)]
    command: Py<PyArray1<f32>>,
    /// The updated control sequence, `(horizon, control_dim)`; its first row is the command.
    #[pyo3(get)]
    optimal: Py<PyArray2<f32>>,
    /// States at the costed points of the updated sequence, `(points, state_dim)`.
    #[pyo3(get)]
    trajectory: Py<PyArray2<f32>>,
    /// Every rollout's total cost in the last iteration, `(samples,)` (non-finite included).
    #[pyo3(get)]
    rollout_costs: Py<PyArray1<f32>>,
    /// Every rollout's normalised weight in the last iteration, `(samples,)`.
    #[pyo3(get)]
    weights: Py<PyArray1<f32>>,
    /// Each cost term of the lowest-cost rollout, `(terms,)`, named by `cost_names`.
    #[pyo3(get)]
    best_terms: Py<PyArray1<f32>>,
    /// Names of the cost terms.
    #[pyo3(get)]
    cost_names: Vec<String>,
    /// `1 / sum w^2` of the weights (1 to samples).
    #[pyo3(get)]
    effective_sample_size: f32,
    /// True when the effective sample size is below max(2, 1 % of the samples).
    #[pyo3(get)]
    degenerate: bool,
    /// Lowest finite rollout cost.
    #[pyo3(get)]
    min_cost: f32,
    /// Mean of the finite rollout costs.
    #[pyo3(get)]
    mean_cost: f32,
    /// Cost of the updated sequence from the current state.
    #[pyo3(get)]
    nominal_cost: f32,
    /// Control-cost term of the lowest-cost rollout.
    #[pyo3(get)]
    control_cost: f32,
    /// Temperature used for the weights.
    #[pyo3(get)]
    temperature: f32,
    /// Rollouts excluded for a non-finite state, control or cost.
    #[pyo3(get)]
    non_finite: usize,
    /// Index of the lowest-cost rollout.
    #[pyo3(get)]
    best_rollout: usize,
    /// MPPI iterations run.
    #[pyo3(get)]
    iterations: usize,
    /// True when the time budget stopped the solve early.
    #[pyo3(get)]
    deadline_hit: bool,
    /// Index of this solve since construction or reset.
    #[pyo3(get)]
    solve_index: u64,
}
