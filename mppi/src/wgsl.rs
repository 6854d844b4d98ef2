//! WGSL forms of parts, so that a GPU backend can assemble one rollout kernel from them.
//!
//! The core has no GPU dependency: a part only states its WGSL source and writes the numbers
//! its source reads. A backend (e.g. `mppi-wgpu`) concatenates the sources into one compute
//! kernel, one invocation per rollout, mirroring [`crate::RolloutJob::evaluate`].
//!
//! # The contract
//!
//! The assembled kernel defines, before any part's source:
//! - `alias State = array<f32, NX>;` and `alias Control = array<f32, NU>;` for the model's
//!   dimensions;
//! - `var<storage, read> data: array<f32>;`, holding every part's data; a part's data starts at
//!   index `base`, which its functions receive;
//! - the math twin ([`MATH`]: `mppi_exp`, `mppi_ln`, `mppi_sincos` returning `(sin, cos)`,
//!   `mppi_sincos_turns`, `mppi_clip`) and the noise twin ([`NOISE`]).
//!
//! A dynamics model with prefix `p` defines `fn p_step(base: u32, x: State, u: Control, dt: f32)
//! -> State`. A cost term with prefix `p` defines the four accumulator functions of
//! [`crate::Cost`]:
//!
//! ```text
//! fn p_initial(base: u32) -> f32
//! fn p_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32
//! fn p_terminal(base: u32, x: State, acc: f32) -> f32
//! fn p_finish(base: u32, acc: f32) -> f32
//! ```
//!
//! Parts of one type share a prefix and a source (included once); each instance writes its own
//! data. Costs write theirs after [`crate::Cost::prepare`], every solve, so per-solve data (such
//! as pedestrian predictions) reaches the GPU the same way parameters do. Use the math twin for
//! every transcendental function: WGSL's built-in `sin`, `cos` and `exp` are accurate to about
//! 5e-4 only, which would move rollouts enough to change the winning sample.
//!
//! ```
//! use mppi::wgsl::WgslCode;
//! // A cost that sums x^2 over the rollout, weighted by data[base].
//! let squared_x = WgslCode::new(
//!     "squared_x",
//!     "
//! fn squared_x_initial(base: u32) -> f32 { return 0.0; }
//! fn squared_x_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
//!     return acc + x[0] * x[0];
//! }
//! fn squared_x_terminal(base: u32, x: State, acc: f32) -> f32 { return acc; }
//! fn squared_x_finish(base: u32, acc: f32) -> f32 { return data[base] * acc; }
//! ",
//! );
//! assert!(squared_x.is_identifier());
//! ```

use std::borrow::Cow;

/// The WGSL twin of [`crate::math`].
pub const MATH: &str = include_str!("math.wgsl");

/// The WGSL twin of [`crate::noise`] (needs [`MATH`]).
pub const NOISE: &str = include_str!("noise.wgsl");

/// The WGSL source of a part and the prefix of its functions (see the module docs).
///
/// A wrapper part (one that delegates to another, e.g. a scaled cost) generates its source
/// and lists the wrapped part's code in `requires`, so that a kernel holding both the wrapper
/// and a plain instance of the wrapped type includes the wrapped functions once.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct WgslCode {
    /// Prefix of the part's functions: a WGSL identifier, the same for every part of a type.
    pub prefix: Cow<'static, str>,
    /// The part's functions.
    pub source: Cow<'static, str>,
    /// Parts whose functions `source` calls; included before it, once per prefix.
    pub requires: Vec<WgslCode>,
}

impl WgslCode {
    /// Code with a fixed prefix and source and no dependencies (the usual case:
    /// `WgslCode::new("unicycle", include_str!("unicycle.wgsl"))`).
    pub fn new(prefix: &'static str, source: &'static str) -> Self {
        Self {
            prefix: Cow::Borrowed(prefix),
            source: Cow::Borrowed(source),
            requires: Vec::new(),
        }
    }

    /// True when the prefix is a plain identifier (ASCII letter or `_`, then letters, digits,
    /// `_`) that cannot collide with the kernel's own `mppi_` names.
    pub fn is_identifier(&self) -> bool {
        let mut chars = self.prefix.chars();
        chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
            && !self.prefix.starts_with("mppi")
    }
}
