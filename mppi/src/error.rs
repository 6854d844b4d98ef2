//! Typed errors: configuration errors name the field and the bad value; solve errors say why
//! a solve could not produce an update.

use std::fmt::{self, Debug, Display};
use std::sync::Arc;

/// A configuration that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A field holds a value outside its domain.
    #[error("invalid {field} = {value}: {reason}")]
    Invalid {
        /// Dotted path of the field, e.g. `mppi.temperature`.
        field: String,
        /// The offending value as written.
        value: String,
        /// What the value must satisfy.
        reason: String,
    },
    /// Two parts disagree on a dimension.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    Dimension {
        /// Which part and which dimension.
        what: String,
        /// The dimension required.
        expected: usize,
        /// The dimension found.
        got: usize,
    },
    /// A config file could not be read or parsed (unknown kind, misspelt field, bad syntax).
    #[error("config {source_name}: {message}")]
    Parse {
        /// File name or other description of the input.
        source_name: String,
        /// The parser's message, which names the unknown kind or field.
        message: String,
    },
    /// The config's buffers would not fit the memory limit (or a device's limits).
    #[error("{what} needs {bytes} bytes, over the limit of {limit}: lower it, or raise mppi.memory_limit_bytes")]
    TooLarge {
        /// What is too large, naming the sizes.
        what: String,
        /// Bytes needed (estimated; `u64::MAX` when that overflows).
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// The config's buffers fit the memory limit, but the machine could not give them (a
    /// limit raised above the machine's memory).
    #[error("{what} needs {bytes} bytes, which could not be allocated: lower it, or mppi.memory_limit_bytes")]
    AllocationFailed {
        /// What is too large, naming the sizes.
        what: String,
        /// Bytes needed (estimated; `u64::MAX` when that overflows).
        bytes: u64,
    },
    /// A backend cannot run this problem (a part without the backend's form, no device).
    #[error("backend {backend}: {message}")]
    Backend {
        /// The backend's name.
        backend: String,
        /// What it cannot do, naming the part or what was tried.
        message: String,
    },
    /// A backend's own error (e.g. a GPU that gave no device), kept whole as the source.
    #[error("backend {backend}: {source}")]
    BackendFailed {
        /// The backend's name.
        backend: String,
        /// The backend's error ([`BackendError::get`] to downcast it).
        source: BackendError,
    },
}

impl ConfigError {
    /// An [`ConfigError::Invalid`] error.
    pub fn invalid(field: impl Into<String>, value: impl Debug, reason: impl Into<String>) -> Self {
        Self::Invalid {
            field: field.into(),
            value: format!("{value:?}"),
            reason: reason.into(),
        }
    }

    /// A [`ConfigError::Backend`] error for a backend left out of this build by its cargo
    /// feature (named like the backend), saying how to get it.
    pub fn backend_not_built(backend: &str) -> Self {
        Self::Backend {
            backend: backend.into(),
            message: format!("this build has no {backend} backend: rebuild with `--features {backend}`"),
        }
    }

    /// The field an [`ConfigError::Invalid`] error names, if any.
    pub fn field(&self) -> Option<&str> {
        match self {
            Self::Invalid { field, .. } => Some(field),
            _ => None,
        }
    }
}

/// Fails with [`ConfigError::Invalid`] unless `ok`.
pub fn ensure(ok: bool, field: &str, value: impl Debug, reason: &str) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::invalid(field, value, reason))
    }
}

/// Fails unless `value` is finite.
pub fn ensure_finite(field: &str, value: f32) -> Result<(), ConfigError> {
    ensure(value.is_finite(), field, value, "must be finite")
}

/// Fails unless `value` is finite and strictly positive.
pub fn ensure_positive(field: &str, value: f32) -> Result<(), ConfigError> {
    ensure(value.is_finite() && value > 0.0, field, value, "must be finite and > 0")
}

/// Fails unless `value` is finite and non-negative.
pub fn ensure_non_negative(field: &str, value: f32) -> Result<(), ConfigError> {
    ensure(
        value.is_finite() && value >= 0.0,
        field,
        value,
        "must be finite and >= 0",
    )
}

/// Fails unless `got == expected`.
pub fn ensure_dim(what: &str, expected: usize, got: usize) -> Result<(), ConfigError> {
    if expected == got {
        Ok(())
    } else {
        Err(ConfigError::Dimension {
            what: what.into(),
            expected,
            got,
        })
    }
}

/// A solve that produced no update; the controller keeps its previous nominal.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// Every rollout had a non-finite state, control or cost.
    #[error("all {samples} rollouts are non-finite; the previous nominal is kept")]
    AllNonFinite {
        /// Number of rollouts evaluated.
        samples: usize,
    },
    /// The updated nominal's own rollout has a non-finite state or cost (the dynamics or a
    /// cost is not finite where the weighted sequence goes).
    #[error("the updated nominal's rollout is non-finite (cost {cost}); the previous nominal is kept")]
    NonFiniteNominal {
        /// The nominal's cost as evaluated.
        cost: f32,
    },
    /// The context's state has the wrong length or is not finite.
    #[error("bad current state: {0}")]
    State(String),
    /// Another input of the solve (its time, an agent's position or prediction) is not finite
    /// or inconsistent.
    #[error("bad solve input {input}: {message}")]
    Input {
        /// The input, e.g. `time` or `agents.predicted[2][5]`.
        input: String,
        /// What is wrong.
        message: String,
    },
    /// A cost could not use the solve's context (e.g. predictions of the wrong length).
    #[error("cost {cost}: {message}")]
    Context {
        /// The cost's name.
        cost: String,
        /// What is wrong.
        message: String,
    },
    /// The backend failed to evaluate the rollouts (e.g. a GPU device was lost).
    #[error("backend {backend}: {message}")]
    Backend {
        /// The backend's name.
        backend: String,
        /// What failed.
        message: String,
    },
    /// A backend's own error (e.g. a lost GPU device), kept whole as the source.
    #[error("backend {backend}: {source}")]
    BackendFailed {
        /// The backend's name.
        backend: String,
        /// The backend's error ([`BackendError::get`] to downcast it).
        source: BackendError,
    },
}

/// A backend's own error inside [`ConfigError::BackendFailed`] or
/// [`SolveError::BackendFailed`], shared so that those stay `Clone`; two are equal when they
/// say the same.
///
/// ```
/// use std::error::Error;
/// #[derive(Debug, thiserror::Error)]
/// #[error("device lost")]
/// struct DeviceLost;
/// let e = mppi::SolveError::BackendFailed { backend: "gpu".into(), source: mppi::error::BackendError::new(DeviceLost) };
/// assert_eq!(e.to_string(), "backend gpu: device lost");
/// let source = e.source().unwrap().downcast_ref::<mppi::error::BackendError>().unwrap();
/// assert!(source.get().downcast_ref::<DeviceLost>().is_some());
/// ```
#[derive(Clone)]
pub struct BackendError(Arc<dyn std::error::Error + Send + Sync>);

impl BackendError {
    /// Wraps a backend's error.
    pub fn new(error: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self(Arc::new(error))
    }

    /// The backend's error, to downcast to its type.
    pub fn get(&self) -> &(dyn std::error::Error + Send + Sync + 'static) {
        &*self.0
    }
}

impl Debug for BackendError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Debug::fmt(&*self.0, f)
    }
}

impl Display for BackendError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        Display::fmt(&*self.0, f)
    }
}

impl std::error::Error for BackendError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

impl PartialEq for BackendError {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0) || self.0.to_string() == other.0.to_string()
    }
}

impl SolveError {
    /// True when the solve ran but found no finite update ([`SolveError::AllNonFinite`],
    /// [`SolveError::NonFiniteNominal`]): a closed loop may keep executing its previous plan.
    pub fn is_non_finite(&self) -> bool {
        matches!(self, Self::AllNonFinite { .. } | Self::NonFiniteNominal { .. })
    }
}
