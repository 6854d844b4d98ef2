//! A part's GPU form: what a GPU backend needs of a model or cost term, apart from its CPU
//! traits.

use crate::gpu::{DeviceData, WgslCode, WgslData};

/// The WGSL a part runs on a GPU and the data that code reads (the contract: [`crate::gpu`]).
///
/// A part with a GPU form implements this and returns itself from
/// [`Cost::gpu`](crate::Cost::gpu) or [`Dynamics::gpu`](crate::Dynamics::gpu); a CPU-only
/// part implements neither, and a GPU backend reports it by name when it is built. A wrapper
/// part returns itself only where the part it wraps has a form, and its [`GpuForm::code`] may
/// then rely on the wrapped part's.
///
/// ```
/// use mppi::gpu::{GpuForm, WgslCode, WgslData};
/// use mppi::{Batch, Cost};
/// mppi::wgsl_record! {
///     /// What the WGSL form below reads.
///     pub struct SquaredX { weight: f32 }
/// }
/// /// `weight * sum_t x_t^2`.
/// struct Squared { weight: f32 }
/// impl Cost for Squared {
///     fn name(&self) -> &str { "squared_x" }
///     fn running(&self, _: usize, x: &Batch<'_>, _: &Batch<'_>, acc: &mut [f32]) {
///         acc.iter_mut().zip(x.column(0)).for_each(|(a, x)| *a += x * x);
///     }
///     fn finish(&self, acc: &mut [f32]) { acc.iter_mut().for_each(|a| *a *= self.weight) }
///     fn gpu(&self) -> Option<&dyn GpuForm> { Some(self) }
/// }
/// impl GpuForm for Squared {
///     fn code(&self) -> WgslCode {
///         WgslCode::new("squared_x", "
/// fn squared_x_initial(base: u32) -> f32 { return 0.0; }
/// fn squared_x_running(base: u32, point: u32, x: State, u: Control, acc: f32) -> f32 { return acc + x[0] * x[0]; }
/// fn squared_x_terminal(base: u32, x: State, acc: f32) -> f32 { return acc; }
/// fn squared_x_finish(base: u32, acc: f32) -> f32 { return SquaredX_load(base).weight * acc; }
/// ").with_record::<SquaredX>()
///     }
///     fn write_data(&self, data: &mut WgslData) { data.push(SquaredX { weight: self.weight }) }
/// }
/// let cost = Squared { weight: 2.0 };
/// assert_eq!(cost.gpu().unwrap().code().prefix, "squared_x");
/// ```
pub trait GpuForm {
    /// The WGSL source and the prefix of its functions.
    fn code(&self) -> WgslCode;

    /// Appends the records the code reads to `data`; for a cost term called after
    /// [`Cost::prepare`](crate::Cost::prepare) in every solve, so per-solve data goes here too.
    fn write_data(&self, _data: &mut WgslData) {}

    /// Large data the code reads that stays on the device between solves (e.g. a map),
    /// uploaded again only when a new [`DeviceData`] replaces it.
    fn device_data(&self) -> Option<&DeviceData> {
        None
    }
}
