//! Compiled dynamics and costs: C functions over a chunk of rollouts, given from Python as a
//! `scipy.LowLevelCallable`, a `numba.cfunc` result or a ctypes function pointer, and the
//! `Send + Sync` core parts that call them without the GIL.
//!
//! The C signatures (component-major batches: component `c` of rollout `k` at `x[c * n + k]`):
//! - `void step(const float *x, const float *u, float *x_next, int64_t n, float dt, const float *params)`
//! - `void running(int64_t point, const float *x, const float *u, float *acc, int64_t n, const float *params)`
//! - `void terminal(const float *x, float *acc, int64_t n, const float *params)`
//!
//! A signature that the source declares (a ctypes prototype's `argtypes` and `restype`, which
//! numba's `.ctypes` also carries; a `LowLevelCallable`'s signature string) is checked against
//! these; a bare pointer (`ctypes.c_void_p`) declares nothing and is trusted. What a function
//! does with its pointers is its own: one that reads past `n` rollouts or crashes takes the
//! process with it.
//!
//! The parts touch no Python object during a solve: they hold the source object only to keep
//! its code alive (dropped through PyO3's deferred reference counting), the function pointer,
//! and a snapshot of the part's `params` that the controller refreshes before each solve
//! ([`Link::sync`]), so a change made from another thread during a solve takes effect at the
//! next one and every chunk of a solve reads the same values.

use std::ffi::c_long;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex, TryLockError};

use mppi::{Batch, BatchMut};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::parts::lock;

type StepFn = unsafe extern "C" fn(*const f32, *const f32, *mut f32, i64, f32, *const f32);
type RunningFn = unsafe extern "C" fn(i64, *const f32, *const f32, *mut f32, i64, *const f32);
type TerminalFn = unsafe extern "C" fn(*const f32, *mut f32, i64, *const f32);

/// Which of the three functions a compiled function is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A model's step.
    Step,
    /// A cost term's running cost.
    Running,
    /// A cost term's terminal cost.
    Terminal,
}

impl Role {
    /// The C declaration that the function must have, as the errors name it.
    pub fn declaration(self) -> &'static str {
        match self {
            Role::Step => {
                "void step(const float *x, const float *u, float *x_next, int64_t n, float dt, const float *params)"
            }
            Role::Running => {
                "void running(int64_t point, const float *x, const float *u, float *acc, int64_t n, const float *params)"
            }
            Role::Terminal => "void terminal(const float *x, float *acc, int64_t n, const float *params)",
        }
    }

    /// The argument types in canonical form (no `const`: neither ctypes nor numba carry it).
    fn arguments(self) -> &'static [&'static str] {
        const P: &str = "float *";
        match self {
            Role::Step => &[P, P, P, "int64_t", "float", P],
            Role::Running => &["int64_t", P, P, P, "int64_t", P],
            Role::Terminal => &[P, P, "int64_t", P],
        }
    }
}

/// A compiled function from Python: its address and the object that keeps its code alive.
pub struct Function {
    address: usize,
    source: Py<PyAny>,
    /// Where it came from: `numba.cfunc`, `LowLevelCallable`, `ctypes`, `ctypes.c_void_p`.
    pub kind: &'static str,
}

/// `obj` as a compiled function of role `role` when it is one (a `LowLevelCallable`, a numba
/// `cfunc` result, a ctypes function pointer or a bare `ctypes.c_void_p`), checked against the
/// signature it declares; `Ok(None)` for anything else (a Python callable). `what` names the
/// argument in errors (`Dynamics step`).
pub fn resolve(obj: &Bound<'_, PyAny>, role: Role, what: &str) -> PyResult<Option<Function>> {
    let py = obj.py();
    let ctypes = py.import("ctypes")?;
    let type_name: String = obj.get_type().name()?.extract()?;
    let wrong = |declared: String, kind: &str| {
        PyTypeError::new_err(format!(
            "{what}: a compiled function must be `{}`; the {kind} declares `{declared}`",
            role.declaration()
        ))
    };
    let (address, kind): (usize, &'static str) =
        if type_name == "LowLevelCallable" && obj.is_instance_of::<PyTuple>() && obj.hasattr("signature")? {
            let signature: String = obj.getattr("signature")?.extract()?;
            if !matches(&signature, role) {
                return Err(wrong(signature, "LowLevelCallable"));
            }
            if !obj.getattr("user_data")?.is_none() {
                return Err(PyTypeError::new_err(format!(
                    "{what}: a LowLevelCallable's user_data is not passed to the function; give none"
                )));
            }
            // The capsule is the tuple's first item (`LowLevelCallable.__getitem__` refuses).
            let capsule = obj.cast::<PyTuple>()?.get_item(0)?;
            (capsule_pointer(&capsule, what)?, "LowLevelCallable")
        } else if obj.hasattr("address")? && obj.hasattr("ctypes")? {
            // numba's cfunc result: `.address` is the pointer, `.ctypes` its prototype.
            let proto = obj.getattr("ctypes")?;
            if let Some(declared) = ctypes_declared(&ctypes, &proto)?
                && !declared_matches(&declared, role)
            {
                return Err(wrong(show(&declared), "numba cfunc"));
            }
            (obj.getattr("address")?.extract()?, "numba.cfunc")
        } else if obj.is_instance(&ctypes.getattr("_CFuncPtr")?)? {
            if let Some(declared) = ctypes_declared(&ctypes, obj)?
                && !declared_matches(&declared, role)
            {
                return Err(wrong(show(&declared), "ctypes prototype"));
            }
            let pointer = ctypes.call_method1("cast", (obj, ctypes.getattr("c_void_p")?))?;
            (
                pointer.getattr("value")?.extract::<Option<usize>>()?.unwrap_or(0),
                "ctypes",
            )
        } else if obj.is_instance(&ctypes.getattr("c_void_p")?)? {
            // A bare pointer declares nothing: trusted (documented).
            (
                obj.getattr("value")?.extract::<Option<usize>>()?.unwrap_or(0),
                "ctypes.c_void_p",
            )
        } else {
            return Ok(None);
        };
    if address == 0 {
        return Err(PyValueError::new_err(format!(
            "{what}: a compiled function at address 0 (null)"
        )));
    }
    Ok(Some(Function {
        address,
        source: obj.clone().unbind(),
        kind,
    }))
}

/// The pointer a `LowLevelCallable`'s capsule holds.
fn capsule_pointer(capsule: &Bound<'_, PyAny>, what: &str) -> PyResult<usize> {
    // SAFETY: `capsule` is a live object (we hold the GIL and a reference); the capsule
    // functions check its type themselves and return null with an exception set otherwise.
    let pointer = unsafe {
        let raw = capsule.as_ptr();
        let name = pyo3::ffi::PyCapsule_GetName(raw);
        if name.is_null() && !pyo3::ffi::PyErr_Occurred().is_null() {
            return Err(PyErr::fetch(capsule.py()));
        }
        pyo3::ffi::PyCapsule_GetPointer(raw, name)
    };
    if pointer.is_null() {
        return Err(PyErr::take(capsule.py())
            .unwrap_or_else(|| PyTypeError::new_err(format!("{what}: the LowLevelCallable holds a null pointer"))));
    }
    Ok(pointer as usize)
}

/// A ctypes prototype's declared `(return, arguments)` in canonical C names; `None` when it
/// declares no arguments (`argtypes` unset: a foreign function without a prototype).
fn ctypes_declared(ctypes: &Bound<'_, PyModule>, proto: &Bound<'_, PyAny>) -> PyResult<Option<(String, Vec<String>)>> {
    let argtypes = proto.getattr("argtypes")?;
    if argtypes.is_none() {
        return Ok(None);
    }
    let arguments = argtypes
        .try_iter()?
        .map(|t| ctype_name(ctypes, &t?))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(Some((ctype_name(ctypes, &proto.getattr("restype")?)?, arguments)))
}

/// A ctypes type's C name: `float *`, `int64_t`, `void`, ... (its class name when unknown).
fn ctype_name(ctypes: &Bound<'_, PyModule>, t: &Bound<'_, PyAny>) -> PyResult<String> {
    if t.is_none() {
        return Ok("void".into());
    }
    if t.hasattr("_type_")? {
        let inner = t.getattr("_type_")?;
        if let Ok(code) = inner.extract::<String>() {
            let size: usize = ctypes.call_method1("sizeof", (t,))?.extract()?;
            let name = match (code.as_str(), size) {
                ("f", _) => "float",
                ("d", _) => "double",
                ("q" | "l", 8) => "int64_t",
                ("i" | "l", 4) => "int32_t",
                ("h", _) => "int16_t",
                ("b", _) => "int8_t",
                ("Q" | "L", 8) => "uint64_t",
                ("I" | "L", 4) => "uint32_t",
                ("P", _) => "void *",
                ("z", _) => "char *",
                _ => return t.getattr("__name__")?.extract(),
            };
            return Ok(name.into());
        }
        // A pointer type: `_type_` is the pointee's class.
        return Ok(format!("{} *", ctype_name(ctypes, &inner)?));
    }
    t.getattr("__name__")?.extract()
}

fn declared_matches((ret, arguments): &(String, Vec<String>), role: Role) -> bool {
    ret == "void"
        && arguments
            .iter()
            .map(String::as_str)
            .eq(role.arguments().iter().copied())
}

fn show((ret, arguments): &(String, Vec<String>)) -> String {
    format!("{ret} ({})", arguments.join(", "))
}

/// A C type as written in a signature string, in canonical form: `const` dropped, the integer
/// spellings of 64 bits as `int64_t`, pointers as `T *`.
fn canonical(written: &str) -> String {
    let stars = written.matches('*').count();
    let words: Vec<&str> = written
        .split(|c: char| c.is_whitespace() || c == '*')
        .filter(|w| !w.is_empty() && *w != "const")
        .collect();
    let base = words.join(" ");
    let long_is_64 = std::mem::size_of::<c_long>() == 8;
    let base = match base.as_str() {
        "int64_t" | "long long" | "long long int" | "signed long long" | "npy_int64" => "int64_t".to_string(),
        "long" | "long int" | "signed long" if long_is_64 => "int64_t".to_string(),
        _ => base,
    };
    format!("{base}{}", " *".repeat(stars))
}

/// Whether a `LowLevelCallable`'s signature string (`void (float *, float *, ...)`) is the
/// one `role` needs.
fn matches(signature: &str, role: Role) -> bool {
    let Some((ret, rest)) = signature.split_once('(') else {
        return false;
    };
    let Some(arguments) = rest.trim_end().strip_suffix(')') else {
        return false;
    };
    let arguments: Vec<String> = arguments.split(',').map(canonical).collect();
    canonical(ret) == "void"
        && arguments
            .iter()
            .map(String::as_str)
            .eq(role.arguments().iter().copied())
}

/// A part's `params`: the values Python sets through the part's handle, and a snapshot per
/// core part that the controller refreshes before each solve.
pub type Source = Arc<Mutex<Vec<f32>>>;

/// The values a core part's functions read: `f32` bits in atomics, written only between
/// solves (by [`Link::sync`], under the controller's `&mut`), read by the C functions during
/// one (the backends' thread hand-offs order the writes before the reads).
type Snapshot = Arc<[AtomicU32]>;

/// A core part's params, tied to the Python part's: what the controller refreshes.
pub struct Link {
    source: Source,
    snapshot: Snapshot,
}

impl Link {
    /// A snapshot of `source` and the link that refreshes it.
    fn new(source: &Source) -> (Self, Snapshot) {
        let snapshot: Snapshot = lock(source).iter().map(|v| AtomicU32::new(v.to_bits())).collect();
        (
            Self {
                source: source.clone(),
                snapshot: snapshot.clone(),
            },
            snapshot,
        )
    }

    /// Copies the Python part's current params into the core part's snapshot.
    pub fn sync(&self) {
        for (s, v) in self.snapshot.iter().zip(lock(&self.source).iter()) {
            s.store(v.to_bits(), Ordering::Relaxed);
        }
    }
}

fn params_ptr(snapshot: &Snapshot) -> *const f32 {
    // `AtomicU32` has the size and alignment of `u32`, and so of `f32`.
    snapshot.as_ptr().cast()
}

/// Per-thread state buffers for the in-place step: one slot per thread that can step at once,
/// each sized for the largest chunk when the part is built, so a solve allocates nothing.
struct Scratch {
    slots: Box<[Mutex<Vec<f32>>]>,
}

impl Scratch {
    fn new(slots: usize, len: usize) -> Self {
        Self {
            slots: (0..slots.max(1)).map(|_| Mutex::new(vec![0.0; len])).collect(),
        }
    }

    /// Runs `f` on a free buffer of `len` values (grown if a chunk is larger than expected; a
    /// fresh one if every slot is taken, which the sizing rules out).
    fn with<R>(&self, len: usize, f: impl FnOnce(&mut [f32]) -> R) -> R {
        for slot in self.slots.iter() {
            let mut buffer = match slot.try_lock() {
                Ok(b) => b,
                Err(TryLockError::Poisoned(p)) => p.into_inner(),
                Err(TryLockError::WouldBlock) => continue,
            };
            if buffer.len() < len {
                buffer.resize(len, 0.0);
            }
            return f(&mut buffer[..len]);
        }
        f(&mut vec![0.0; len])
    }
}

/// How many threads may step at once and the largest chunk, for the scratch buffers.
#[derive(Debug, Clone, Copy)]
pub struct Sizing {
    /// Threads that may call a part at the same time.
    pub threads: usize,
    /// Rollouts in the largest chunk.
    pub chunk: usize,
}

/// A compiled model: the core's in-place step over a copy of the chunk's states.
pub struct CompiledDynamics {
    step: StepFn,
    state_dim: usize,
    control_dim: usize,
    name: String,
    params: Snapshot,
    scratch: Scratch,
    _source: Py<PyAny>,
}

impl CompiledDynamics {
    /// The core part for `function`, with `params` and buffers sized by `sizing`; returns it
    /// and the link the controller refreshes.
    pub fn new(
        py: Python<'_>,
        function: &Function,
        (state_dim, control_dim): (usize, usize),
        name: &str,
        params: &Source,
        sizing: Sizing,
    ) -> (Self, Link) {
        let (link, snapshot) = Link::new(params);
        // SAFETY: `resolve` checked the signature the source declares (or the caller vouched
        // for a bare pointer, as documented), and `_source` keeps the code alive.
        let step = unsafe { std::mem::transmute::<usize, StepFn>(function.address) };
        let part = Self {
            step,
            state_dim,
            control_dim,
            name: name.into(),
            params: snapshot,
            scratch: Scratch::new(sizing.threads, state_dim * sizing.chunk),
            _source: function.source.clone_ref(py),
        };
        (part, link)
    }
}

impl mppi::Dynamics for CompiledDynamics {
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
        let n = state.len();
        assert_eq!(control.len(), n, "a chunk's states and controls have the same rollouts");
        assert_eq!(control.dim(), self.control_dim);
        let next = state.as_mut_slice();
        assert_eq!(next.len(), n * self.state_dim);
        self.scratch.with(next.len(), |x| {
            x.copy_from_slice(next);
            // SAFETY: the signature was checked (or trusted, see `new`); `x` and `next` hold
            // `state_dim * n` values, `control` `control_dim * n`, the params their length.
            unsafe {
                (self.step)(
                    x.as_ptr(),
                    control.as_slice().as_ptr(),
                    next.as_mut_ptr(),
                    n as i64,
                    dt,
                    params_ptr(&self.params),
                )
            }
        });
    }
}

/// A compiled cost term: a plain sum (its accumulator starts at 0, and the functions apply the
/// term's weight themselves).
pub struct CompiledCost {
    running: Option<RunningFn>,
    terminal: Option<TerminalFn>,
    name: String,
    params: Snapshot,
    _sources: Vec<Py<PyAny>>,
}

impl CompiledCost {
    /// The core part for `running` and/or `terminal`, with `params`; returns it and the link
    /// the controller refreshes.
    pub fn new(
        py: Python<'_>,
        running: Option<&Function>,
        terminal: Option<&Function>,
        name: &str,
        params: &Source,
    ) -> (Self, Link) {
        let (link, snapshot) = Link::new(params);
        // SAFETY: as for `CompiledDynamics::new`.
        let part = Self {
            running: running.map(|f| unsafe { std::mem::transmute::<usize, RunningFn>(f.address) }),
            terminal: terminal.map(|f| unsafe { std::mem::transmute::<usize, TerminalFn>(f.address) }),
            name: name.into(),
            params: snapshot,
            _sources: running
                .iter()
                .chain(terminal.iter())
                .map(|f| f.source.clone_ref(py))
                .collect(),
        };
        (part, link)
    }
}

impl mppi::Cost for CompiledCost {
    fn name(&self) -> &str {
        &self.name
    }

    fn running(&self, point: usize, state: &Batch<'_>, control: &Batch<'_>, acc: &mut [f32]) {
        if let Some(f) = self.running {
            let n = acc.len();
            assert!(state.len() == n && control.len() == n, "one accumulator per rollout");
            // SAFETY: as for `CompiledDynamics::step`; `acc` holds `n` values.
            unsafe {
                f(
                    point as i64,
                    state.as_slice().as_ptr(),
                    control.as_slice().as_ptr(),
                    acc.as_mut_ptr(),
                    n as i64,
                    params_ptr(&self.params),
                )
            }
        }
    }

    fn terminal(&self, state: &Batch<'_>, acc: &mut [f32]) {
        if let Some(f) = self.terminal {
            let n = acc.len();
            assert_eq!(state.len(), n, "one accumulator per rollout");
            // SAFETY: as for `running`.
            unsafe {
                f(
                    state.as_slice().as_ptr(),
                    acc.as_mut_ptr(),
                    n as i64,
                    params_ptr(&self.params),
                )
            }
        }
    }
}
