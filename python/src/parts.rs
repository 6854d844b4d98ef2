//! Dynamics and costs of one's own: the Python classes, which take a batched Python callable
//! or a compiled function (the parts of [`crate::compiled`]), and the backend that runs the
//! Python callables.
//!
//! Every callable gets a whole chunk of rollouts per call as `(K, dim)` arrays. The core's
//! batches are structure-of-arrays (component-major), so each argument is a Fortran-ordered
//! `(K, dim)` view of the batch itself, not a copy: the [`PythonBackend`] keeps its rollout
//! [`Workspace`] inside a Python object ([`Lent`]) that every view holds as its `base`, so a
//! callable that keeps its argument holds memory that lives as long as the view, never a
//! dangling pointer. The views are read-only (`writeable` is off, and the base exposes no
//! buffer through which it could be turned back on). Sound because:
//! - a view is made only of a batch that lies in the lent workspace's buffers (checked
//!   against [`Workspace::batch_buffers`]); batches from anywhere else, like the controller's
//!   one-rollout replays, are copied;
//! - a solve with Python parts holds the GIL throughout, so on the solving thread the core
//!   writes the buffers only between callables, never while Python code runs there.
//!
//! A kept view shows whatever the workspace holds when it is read: the states of a later step
//! or solve, not those of the call it was given to (documented in the stubs). Another thread
//! that reads a kept view while a solve runs, in a NumPy routine that released the GIL, races
//! with the solve's writes as it would with any NumPy array another thread writes: the views
//! are for the callables, and a copy is what to share.
//!
//! The core's part traits cannot fail, so the first exception a callable raises is stored in
//! the [`Shared`] state of the controller's Python parts; later calls are skipped, the
//! [`PythonBackend`] ends the evaluation with an error, and the controller re-raises the
//! exception (with its traceback) after restoring the nominal.

use std::ops::Range;
use std::sync::{Arc, Mutex, MutexGuard};

use mppi::{Backend, Batch, BatchMut, ConfigError, Problem, RolloutJob, SolveError, Workspace};
use numpy::ndarray::{ArrayView2, ShapeBuilder};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::{arrays, compiled};

/// A lock that a panic elsewhere must not make unusable: the value inside stays valid.
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The rollout workspace of a [`PythonBackend`], owned by Python so that the views lent to
/// callables keep it alive; never exposed as a class of the module.
#[pyclass(module = "mppi", name = "_Workspace", frozen)]
pub struct Lent {
    workspace: Mutex<Workspace>,
    /// Addresses of the workspace's batch buffers, fixed for its life.
    buffers: [Range<usize>; 3],
}

impl Lent {
    /// Whether `data` lies in one of the workspace's batch buffers.
    fn holds(&self, data: &[f32]) -> bool {
        let r = data.as_ptr_range();
        let (start, end) = (r.start as usize, r.end as usize);
        self.buffers.iter().any(|b| b.start <= start && end <= b.end)
    }
}

/// What a controller's Python parts share with its backend: the first exception a part
/// raised during the current solve, and the workspace whose batches they may view.
#[derive(Clone, Default)]
pub struct Shared {
    error: Arc<Mutex<Option<PyErr>>>,
    lent: Arc<Mutex<Option<Py<Lent>>>>,
}

impl Shared {
    fn is_set(&self) -> bool {
        lock(&self.error).is_some()
    }

    fn store(&self, e: PyErr) {
        lock(&self.error).get_or_insert(e);
    }

    /// Takes the stored exception, leaving the slot empty for the next solve.
    pub fn take(&self) -> Option<PyErr> {
        lock(&self.error).take()
    }

    /// The lent workspace, if `data` lies in it.
    fn owner_of(&self, py: Python<'_>, data: &[f32]) -> Option<Py<Lent>> {
        lock(&self.lent)
            .as_ref()
            .filter(|l| l.get().holds(data))
            .map(|l| l.clone_ref(py))
    }

    /// Runs `f` with the GIL unless an exception is already stored, storing the one it raises.
    fn call(&self, f: impl FnOnce(Python<'_>) -> PyResult<()>) {
        if !self.is_set()
            && let Err(e) = Python::attach(f)
        {
            self.store(e);
        }
    }
}

/// `batch` as a read-only `(K, dim)` NumPy array: a view of the lent workspace when the batch
/// lies in it, else a copy (see the module docs).
fn rollouts<'py>(py: Python<'py>, shared: &Shared, batch: &Batch<'_>) -> PyResult<Bound<'py, PyAny>> {
    let (data, shape) = (batch.as_slice(), (batch.len(), batch.dim()));
    let array = match shared.owner_of(py, data) {
        Some(owner) => {
            let view = ArrayView2::from_shape(shape.f(), data).map_err(|e| PyValueError::new_err(e.to_string()))?;
            // SAFETY: `data` lies in the buffers of the workspace `owner` holds, which keep
            // their addresses until the workspace drops, and the new array holds `owner` as its
            // base, so the memory outlives the array. The array is made read-only before Python
            // sees it, so Python never writes the buffers; the core writes them only between
            // callables, holding the GIL (see the module docs for readers on other threads).
            unsafe { PyArray2::borrow_from_array(&view, owner.into_bound(py).into_any()) }.into_any()
        }
        None => arrays::from_f32(py, data, &[shape.1, shape.0])?.getattr("T")?,
    };
    array.getattr("flags")?.setattr("writeable", false)?;
    Ok(array)
}

/// A callable's result as `f32` values of shape `expected`, named `what` in errors.
fn result(out: &Bound<'_, PyAny>, what: &str, expected: &[usize]) -> PyResult<numpy::ndarray::ArrayD<f32>> {
    let (data, shape) = arrays::to_f32(out, what)?;
    if shape != expected {
        return Err(PyValueError::new_err(format!(
            "{what} returned shape {shape:?}, expected {expected:?}"
        )));
    }
    numpy::ndarray::ArrayD::from_shape_vec(shape, data).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Dynamics of one's own: `step` is a batched Python callable (`step(x, u, dt)` gets the
/// states `(K, state_dim)` and controls `(K, control_dim)` of a chunk of rollouts and returns
/// the next states `(K, state_dim)`, as read-only float32 views of the controller's rollout
/// workspace, not copies: one kept after the call shows the values of later steps) or a
/// compiled function (`scipy.LowLevelCallable`, `numba.cfunc` result, ctypes function
/// pointer) of C signature `void step(const float *x, const float *u, float *x_next, int64_t
/// n, float dt, const float *params)`, which runs on any CPU backend without the GIL.
#[pyclass(module = "mppi", name = "Dynamics", frozen)]
pub struct PyDynamics {
    step: Part,
    state_dim: usize,
    control_dim: usize,
    name: String,
    params: compiled::Source,
}

/// A part's function: a Python callable or a compiled function.
enum Part {
    Python(Py<PyAny>),
    Compiled(compiled::Function),
}

impl Part {
    /// `obj` as a compiled function of `role` or a Python callable; `what` names it in errors.
    fn new(obj: &Bound<'_, PyAny>, role: compiled::Role, what: &str) -> PyResult<Self> {
        if let Some(f) = compiled::resolve(obj, role, what)? {
            return Ok(Self::Compiled(f));
        }
        if !obj.is_callable() {
            return Err(PyTypeError::new_err(format!(
                "{what}: expected a Python callable or a compiled function (scipy.LowLevelCallable, \
                 numba.cfunc, ctypes function pointer), got a {}",
                obj.get_type().name()?
            )));
        }
        Ok(Self::Python(obj.clone().unbind()))
    }

    fn compiled(&self) -> Option<&compiled::Function> {
        match self {
            Self::Compiled(f) => Some(f),
            Self::Python(_) => None,
        }
    }
}

/// A part's `params` from Python: a 1-D float32 copy, empty when `None`; refused for a
/// Python part (its callables keep their own state).
fn params(obj: Option<&Bound<'_, PyAny>>, compiled: bool, what: &str) -> PyResult<compiled::Source> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(compiled::Source::default());
    };
    if !compiled {
        return Err(PyValueError::new_err(format!(
            "{what}: params are passed to compiled functions only; a Python callable keeps its own values"
        )));
    }
    Ok(Arc::new(Mutex::new(params_values(obj, what, None)?)))
}

/// A copy of a part's params as a NumPy array.
fn params_array<'py>(py: Python<'py>, params: &compiled::Source) -> Bound<'py, PyArray1<f32>> {
    PyArray1::from_slice(py, &lock(params))
}

/// Replaces a part's params by `values`, as many as before (`what` names the part's type).
fn replace_params(params: &compiled::Source, values: &Bound<'_, PyAny>, what: &str) -> PyResult<()> {
    let len = lock(params).len();
    let values = params_values(values, what, Some(len))?;
    *lock(params) = values;
    Ok(())
}

/// `obj` as 1-D params (of `len` values when given).
fn params_values(obj: &Bound<'_, PyAny>, what: &str, len: Option<usize>) -> PyResult<Vec<f32>> {
    let (data, shape) = arrays::to_f32(obj, &format!("{what}.params"))?;
    if shape.len() > 1 {
        return Err(PyValueError::new_err(format!(
            "{what}.params: shape {shape:?}, expected a 1-D array"
        )));
    }
    if let Some(len) = len
        && data.len() != len
    {
        return Err(PyValueError::new_err(format!(
            "{what}.params: {} values, expected {len} (the length is fixed when the part is made)",
            data.len()
        )));
    }
    Ok(data)
}

#[pymethods]
impl PyDynamics {
    #[new]
    #[pyo3(signature = (step, *, state_dim, control_dim, params = None, name = "python dynamics"))]
    fn new(
        step: &Bound<'_, PyAny>,
        state_dim: usize,
        control_dim: usize,
        params: Option<&Bound<'_, PyAny>>,
        name: &str,
    ) -> PyResult<Self> {
        for (field, dim) in [("state_dim", state_dim), ("control_dim", control_dim)] {
            if dim == 0 {
                return Err(crate::errors::config(ConfigError::invalid(
                    field,
                    dim,
                    "must be at least 1",
                )));
            }
        }
        let step = Part::new(step, compiled::Role::Step, "Dynamics step")?;
        let params = self::params(params, step.compiled().is_some(), "Dynamics")?;
        Ok(Self {
            step,
            state_dim,
            control_dim,
            name: name.into(),
            params,
        })
    }

    /// Number of state components.
    #[getter]
    fn state_dim(&self) -> usize {
        self.state_dim
    }

    /// Number of control components.
    #[getter]
    fn control_dim(&self) -> usize {
        self.control_dim
    }

    /// The name in reports and errors.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// What the step is compiled from (`numba.cfunc`, `LowLevelCallable`, `ctypes`,
    /// `ctypes.c_void_p`), or None for a Python callable.
    #[getter]
    fn compiled(&self) -> Option<&'static str> {
        self.step.compiled().map(|f| f.kind)
    }

    /// A copy of the float32 values passed to a compiled step as `params` (empty for a
    /// Python part).
    #[getter]
    fn get_params<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        params_array(py, &self.params)
    }

    /// Sets the params (as many values as before) for the solves that start after this call,
    /// in every controller built with this part.
    #[setter]
    fn set_params(&self, values: &Bound<'_, PyAny>) -> PyResult<()> {
        replace_params(&self.params, values, "Dynamics")
    }
}

/// What a part's core form needs besides the part: the Python parts' shared state, and the
/// sizing of a compiled step's buffers.
pub struct Context<'a> {
    /// What the Python parts share with the [`PythonBackend`].
    pub shared: &'a Shared,
    /// Threads and largest chunk of the backend.
    pub sizing: compiled::Sizing,
}

/// A part in the core's form: the part, the link of its compiled params (None for a Python
/// part), and whether it calls Python (and so needs the [`PythonBackend`]).
pub struct Built<T: ?Sized> {
    /// The core's part.
    pub part: Box<T>,
    /// What the controller refreshes before each solve.
    pub link: Option<compiled::Link>,
    /// True for a Python part.
    pub python: bool,
}

impl PyDynamics {
    /// Whether the step is a Python callable.
    pub fn calls_python(&self) -> bool {
        self.step.compiled().is_none()
    }

    /// The core part running this model.
    pub fn part(&self, py: Python<'_>, cx: &Context<'_>) -> Built<dyn mppi::Dynamics> {
        match &self.step {
            Part::Python(step) => Built {
                part: Box::new(DynamicsPart {
                    step: step.clone_ref(py),
                    state_dim: self.state_dim,
                    control_dim: self.control_dim,
                    name: self.name.clone(),
                    shared: cx.shared.clone(),
                }),
                link: None,
                python: true,
            },
            Part::Compiled(f) => {
                let dims = (self.state_dim, self.control_dim);
                let (part, link) = compiled::CompiledDynamics::new(py, f, dims, &self.name, &self.params, cx.sizing);
                Built {
                    part: Box::new(part),
                    link: Some(link),
                    python: false,
                }
            }
        }
    }
}

/// The core's side of a [`PyDynamics`].
pub struct DynamicsPart {
    step: Py<PyAny>,
    state_dim: usize,
    control_dim: usize,
    name: String,
    shared: Shared,
}

impl mppi::Dynamics for DynamicsPart {
    fn name(&self) -> &str {
        &self.name
    }

    fn state_dim(&self) -> usize {
        self.state_dim
    }

    fn control_dim(&self) -> usize {
        self.control_dim
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        self.shared.call(|py| {
            let (k, nx) = (state.len(), self.state_dim);
            let out = self.step.call1(
                py,
                (
                    rollouts(py, &self.shared, &state.as_batch())?,
                    rollouts(py, &self.shared, control)?,
                    dt,
                ),
            )?;
            let next = result(out.bind(py), &format!("dynamics {:?} step", self.name), &[k, nx])?;
            let data = state.as_mut_slice();
            for ((r, i), v) in next.indexed_iter().map(|(ix, v)| ((ix[0], ix[1]), v)) {
                data[i * k + r] = *v;
            }
            Ok(())
        });
    }
}

/// A cost term of one's own: `running(x, u, point)` gets a chunk's states `(K, state_dim)`
/// and controls `(K, control_dim)` at a costed point and returns each rollout's cost `(K,)`;
/// `terminal(x)` gets the final states and returns `(K,)`. The term is the sum of both. Their
/// arguments are read-only views, as for `Dynamics`. Or both compiled functions, of C
/// signatures `void running(int64_t point, const float *x, const float *u, float *acc, int64_t
/// n, const float *params)` and `void terminal(const float *x, float *acc, int64_t n, const
/// float *params)`, each adding its rollouts' weighted costs to `acc`.
#[pyclass(module = "mppi", name = "Cost", frozen)]
pub struct PyCost {
    running: Option<Part>,
    terminal: Option<Part>,
    name: String,
    params: compiled::Source,
}

#[pymethods]
impl PyCost {
    #[new]
    #[pyo3(signature = (running = None, terminal = None, *, params = None, name = "python cost"))]
    fn new(
        running: Option<&Bound<'_, PyAny>>,
        terminal: Option<&Bound<'_, PyAny>>,
        params: Option<&Bound<'_, PyAny>>,
        name: &str,
    ) -> PyResult<Self> {
        let running = running
            .filter(|f| !f.is_none())
            .map(|f| Part::new(f, compiled::Role::Running, "Cost running"))
            .transpose()?;
        let terminal = terminal
            .filter(|f| !f.is_none())
            .map(|f| Part::new(f, compiled::Role::Terminal, "Cost terminal"))
            .transpose()?;
        let compiled = match (&running, &terminal) {
            (None, None) => {
                return Err(crate::errors::config(ConfigError::invalid(
                    "running",
                    "None",
                    "a cost needs a running or a terminal callable",
                )));
            }
            (Some(a), Some(b)) if a.compiled().is_some() != b.compiled().is_some() => {
                return Err(PyTypeError::new_err(
                    "Cost: running and terminal must both be compiled functions or both Python callables",
                ));
            }
            (Some(f), _) | (None, Some(f)) => f.compiled().is_some(),
        };
        let params = self::params(params, compiled, "Cost")?;
        Ok(Self {
            running,
            terminal,
            name: name.into(),
            params,
        })
    }

    /// The name in reports (`SolveReport.cost_names`).
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// What the functions are compiled from (`numba.cfunc`, `LowLevelCallable`, `ctypes`,
    /// `ctypes.c_void_p`), or None for Python callables.
    #[getter]
    fn compiled(&self) -> Option<&'static str> {
        self.running
            .iter()
            .chain(self.terminal.iter())
            .find_map(|f| f.compiled().map(|f| f.kind))
    }

    /// A copy of the float32 values passed to compiled functions as `params` (empty for a
    /// Python part).
    #[getter]
    fn get_params<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        params_array(py, &self.params)
    }

    /// Sets the params (as many values as before) for the solves that start after this call,
    /// in every controller built with this part.
    #[setter]
    fn set_params(&self, values: &Bound<'_, PyAny>) -> PyResult<()> {
        replace_params(&self.params, values, "Cost")
    }
}

impl PyCost {
    /// Whether the term's functions are Python callables.
    pub fn calls_python(&self) -> bool {
        self.compiled().is_none()
    }

    /// The core part running this term.
    pub fn part(&self, py: Python<'_>, cx: &Context<'_>) -> Built<dyn mppi::Cost> {
        let python = |f: &Option<Part>| match f {
            Some(Part::Python(f)) => Some(f.clone_ref(py)),
            _ => None,
        };
        if self.compiled().is_some() {
            let running = self.running.as_ref().and_then(Part::compiled);
            let terminal = self.terminal.as_ref().and_then(Part::compiled);
            let (part, link) = compiled::CompiledCost::new(py, running, terminal, &self.name, &self.params);
            return Built {
                part: Box::new(part),
                link: Some(link),
                python: false,
            };
        }
        Built {
            part: Box::new(CostPart {
                running: python(&self.running),
                terminal: python(&self.terminal),
                name: self.name.clone(),
                shared: cx.shared.clone(),
            }),
            link: None,
            python: true,
        }
    }
}

/// The core's side of a [`PyCost`].
pub struct CostPart {
    running: Option<Py<PyAny>>,
    terminal: Option<Py<PyAny>>,
    name: String,
    shared: Shared,
}

impl CostPart {
    /// Adds a callable's result `out`, a `(K,)` array, to `acc`.
    fn add(&self, out: &Bound<'_, PyAny>, which: &str, acc: &mut [f32]) -> PyResult<()> {
        let values = result(out, &format!("cost {:?} {which}", self.name), &[acc.len()])?;
        for (a, v) in acc.iter_mut().zip(values.iter()) {
            *a += v;
        }
        Ok(())
    }
}

impl mppi::Cost for CostPart {
    fn name(&self) -> &str {
        &self.name
    }

    fn running(&self, point: usize, state: &Batch<'_>, control: &Batch<'_>, acc: &mut [f32]) {
        if let Some(f) = &self.running {
            self.shared.call(|py| {
                let out = f.bind(py).call1((
                    rollouts(py, &self.shared, state)?,
                    rollouts(py, &self.shared, control)?,
                    point,
                ))?;
                self.add(&out, "running", acc)
            });
        }
    }

    fn terminal(&self, state: &Batch<'_>, acc: &mut [f32]) {
        if let Some(f) = &self.terminal {
            self.shared.call(|py| {
                let out = f.bind(py).call1((rollouts(py, &self.shared, state)?,))?;
                self.add(&out, "terminal", acc)
            });
        }
    }
}

/// The backend of a problem with Python parts: all K rollouts as one chunk, on the calling
/// thread, in a workspace lent to the parts (see the module docs); the evaluation fails when
/// a part stored an exception.
pub struct PythonBackend {
    shared: Shared,
}

impl PythonBackend {
    /// A backend for the parts sharing `shared`.
    pub fn new(shared: Shared) -> Self {
        Self { shared }
    }

    /// The lent workspace (set by `prepare`).
    fn lent(&self, py: Python<'_>) -> Result<Py<Lent>, SolveError> {
        lock(&self.shared.lent)
            .as_ref()
            .map(|l| l.clone_ref(py))
            .ok_or_else(|| SolveError::Backend {
                backend: "python".into(),
                message: "evaluated before prepare".into(),
            })
    }
}

impl Backend for PythonBackend {
    fn name(&self) -> &str {
        "python"
    }

    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError> {
        let workspace = Workspace::with_control_history(problem, samples.max(1), horizon);
        let buffers = workspace.batch_buffers().map(|b| {
            let r = b.as_ptr_range();
            r.start as usize..r.end as usize
        });
        let lent = Lent {
            workspace: Mutex::new(workspace),
            buffers,
        };
        // A new object each time: views of the old workspace keep it alive.
        let lent = Python::attach(|py| Py::new(py, lent)).map_err(|e| ConfigError::Backend {
            backend: "python".into(),
            message: format!("its workspace as a Python object: {e}"),
        })?;
        *lock(&self.shared.lent) = Some(lent);
        Ok(())
    }

    fn evaluate(&mut self, job: &RolloutJob<'_>, costs: &mut [f32]) -> Result<(), SolveError> {
        Python::attach(|py| {
            let lent = self.lent(py)?;
            job.evaluate(0, &mut lock(&lent.get().workspace), costs);
            Ok::<_, SolveError>(())
        })?;
        if self.shared.is_set() {
            return Err(SolveError::Backend {
                backend: "python".into(),
                message: "a Python part raised an exception".into(),
            });
        }
        Ok(())
    }

    fn accumulate_weighted(&self, weights: &[f32], update: &mut [f64]) -> bool {
        Python::attach(|py| match self.lent(py) {
            Ok(lent) => {
                lock(&lent.get().workspace).accumulate_weighted(weights, update);
                true
            }
            Err(_) => false,
        })
    }
}
