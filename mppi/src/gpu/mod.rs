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
//! - `var<storage, read> data: array<u32>;`, holding every part's data as 32-bit words; a
//!   part's data starts at word `base`, which its functions receive. A part declares its data
//!   as plain-data records ([`crate::wgsl_record!`], listed with [`WgslCode::with_record`]),
//!   for each of which the kernel defines the WGSL struct, `<Name>_WORDS` and
//!   `<Name>_load(at)`; `mppi_f32(at)` reads one `f32` (for arrays of scalars);
//! - `var<storage, read> device_data: array<f32>;` and `var<private> mppi_device_base: u32;`:
//!   a part with [`DeviceData`] (large data such as a map, from
//!   [`GpuForm::device_data`]) reads it at `device_data[mppi_device_base + i]`; the
//!   kernel sets `mppi_device_base` before it calls the part's functions;
//! - `var<private> mppi_previous_control: Control;`: in a cost's `p_running`, the clipped
//!   controls of the step before (at the first step, the command applied last), the twin of
//!   [`crate::Batch::previous`];
//! - the math twin ([`MATH`]: `mppi_exp`, `mppi_ln`, `mppi_sincos` returning `(sin, cos)`,
//!   `mppi_sincos_turns`, `mppi_clip`) and the noise twin ([`NOISE`]) with the solve's
//!   generator as `mppi_generator_pair(key, counter)` ([`noise_generator`]).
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
//! as pedestrian predictions) reaches the GPU the same way parameters do. That suits small
//! data; large data that rarely changes (a costmap's cells) is the part's [`DeviceData`],
//! which a backend uploads once and again only when the part holds a new one (after a change
//! through its [`crate::Handle`]). Use the math twin for
//! every transcendental function: WGSL's built-in `sin`, `cos` and `exp` are accurate to about
//! 5e-4 only, which would move rollouts enough to change the winning sample.
//!
//! ```
//! use mppi::gpu::{WgslCode, WgslData};
//! mppi::wgsl_record! {
//!     /// What the WGSL form of the cost below reads.
//!     pub struct SquaredX { weight: f32 }
//! }
//! // A cost that sums x^2 over the rollout, times its weight; its `GpuForm::write_data` would
//! // `data.push(SquaredX { weight })`.
//! let squared_x = WgslCode::new(
//!     "squared_x",
//!     "
//! fn squared_x_initial(base: u32) -> f32 { return 0.0; }
//! fn squared_x_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 {
//!     return acc + x[0] * x[0];
//! }
//! fn squared_x_terminal(base: u32, x: State, acc: f32) -> f32 { return acc; }
//! fn squared_x_finish(base: u32, acc: f32) -> f32 { return SquaredX_load(base).weight * acc; }
//! ",
//! )
//! .with_record::<SquaredX>();
//! assert!(squared_x.is_identifier());
//! let mut data = WgslData::default();
//! data.push(SquaredX { weight: 2.0 });
//! assert_eq!(data.words(), [2.0f32.to_bits()]);
//! ```
//!
//! # Plain-data records
//!
//! Plain-data records: the one source of a part's GPU data layout.
//!
//! A part declares the numbers its WGSL form reads as Rust structs with [`crate::wgsl_record!`]
//! and writes instances into its [`WgslData`]; the kernel assembler generates, from the same
//! declaration, the WGSL struct of the same name and members, `<Name>_WORDS` (its size in
//! 32-bit words) and `fn <Name>_load(at: u32) -> <Name>`, which reads one from the parts' data
//! at word `at`. Neither side counts indices by hand.
//!
//! Members are 4-byte scalars (`f32`, `u32`, `i32`) or fixed arrays of them, so WGSL's storage
//! layout and Rust's `repr(C)` layout agree member for member (the wgpu backend's tests check
//! this with naga's layouter against `offset_of!`).

mod form;
mod record;

pub use form::GpuForm;
pub use record::{Member, RecordLayout, Scalar, WgslData, WgslMember, WgslRecord, WgslWords};

use std::borrow::Cow;
use std::fmt;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::sampling::NoiseGenerator;

/// The WGSL twin of [`crate::math`].
pub const MATH: &str = include_str!("math.wgsl");

/// The WGSL twin of [`crate::sampling`], both generators (needs [`MATH`]).
pub const NOISE: &str = include_str!("noise.wgsl");

/// The WGSL that selects `generator` for a kernel when it is assembled (needs [`NOISE`]):
/// `mppi_generator_words(key, counter)` and `mppi_generator_pair(key, counter)`, the twins of
/// [`crate::sampling::Generator::words`] and [`crate::sampling::Generator::normal_pair`].
///
/// ```
/// use mppi::NoiseGenerator;
/// assert!(mppi::gpu::noise_generator(NoiseGenerator::Fast).contains("mppi_fast_normal_pair"));
/// ```
pub fn noise_generator(generator: NoiseGenerator) -> String {
    let prefix = match generator {
        NoiseGenerator::Standard => "mppi",
        NoiseGenerator::Fast => "mppi_fast",
    };
    format!(
        "fn mppi_generator_words(key: vec2<u32>, counter: u32) -> vec2<u32> {{\n    \
         return {prefix}_words(key, counter);\n}}\n\
         fn mppi_generator_pair(key: vec2<u32>, counter: u32) -> vec2<f32> {{\n    \
         return {prefix}_normal_pair(key, counter);\n}}\n"
    )
}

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
    /// The records `source` reads (see [`WgslCode::with_record`]).
    pub records: Vec<RecordLayout>,
}

impl WgslCode {
    /// Code with a fixed prefix and source and no dependencies (the usual case:
    /// `WgslCode::new("unicycle", include_str!("unicycle.wgsl"))`).
    pub fn new(prefix: &'static str, source: &'static str) -> Self {
        Self {
            prefix: Cow::Borrowed(prefix),
            source: Cow::Borrowed(source),
            requires: Vec::new(),
            records: Vec::new(),
        }
    }

    /// Declares that the source reads records of type `R`: the kernel then defines their WGSL
    /// struct, `R_WORDS` and `R_load(at)` (see [`crate::wgsl_record!`]).
    pub fn with_record<R: WgslRecord>(mut self) -> Self {
        self.records.push(R::LAYOUT);
        self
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

/// Identities of device data, so a backend knows what it has uploaded.
static NEXT_DEVICE_DATA: AtomicU64 = AtomicU64::new(0);

/// A part's large data for GPU backends, uploaded once and kept on the device (see the module
/// docs). It is immutable and each [`DeviceData::new`] has its own identity: a backend
/// uploads again exactly when a part returns data of another identity. Cloning shares the
/// words and the identity.
///
/// ```
/// use mppi::DeviceData;
/// let cells = DeviceData::new(vec![0.0, 1.0, 0.5]);
/// let same = cells.clone();
/// assert!(same.is(&cells) && same.words() == [0.0, 1.0, 0.5]);
/// assert!(!DeviceData::new(vec![0.0, 1.0, 0.5]).is(&cells));
/// ```
#[derive(Clone)]
pub struct DeviceData {
    id: u64,
    words: Arc<[f32]>,
}

impl DeviceData {
    /// Data of `words`, with a new identity.
    pub fn new(words: Vec<f32>) -> Self {
        Self {
            id: NEXT_DEVICE_DATA.fetch_add(1, Ordering::Relaxed),
            words: words.into(),
        }
    }

    /// The words, in the order the WGSL form reads them.
    pub fn words(&self) -> &[f32] {
        &self.words
    }

    /// True when `other` is this data (a clone of it), not merely equal words.
    pub fn is(&self, other: &DeviceData) -> bool {
        self.id == other.id
    }

    /// The identity, for a backend's record of what it uploaded.
    pub fn id(&self) -> u64 {
        self.id
    }
}

impl fmt::Debug for DeviceData {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("DeviceData")
            .field("id", &self.id)
            .field("words", &self.words.len())
            .finish()
    }
}
