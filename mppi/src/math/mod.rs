//! Numerics: fast f32 transcendental functions with stated error bounds, numbers for models
//! written once over many rollouts per instruction ([`Real`], [`Lanes`]), and the run-time
//! choice of the widest vector instructions ([`vectorized`]).
//!
//! # Transcendental functions
//!
//! Fast, vectorisable f32 transcendental functions with stated error bounds.
//!
//! libm's `exp`, `ln`, `sin` and `cos` are opaque calls that stop a loop over rollouts from
//! vectorising. These versions are branch-free polynomials built only from `+`, `-`, `*`, `/`,
//! comparisons, selects and bit casts, so LLVM vectorises them and a WGSL twin computes the
//! same values. No fused multiply-add is used: results are bit-identical across SSE2, AVX2 and
//! AVX-512 code paths.
//!
//! Error bounds (checked by the tests against f64 `std`):
//! - [`exp`]: relative error below 3e-7 on [-87, 88]; 0 below -87.33, saturates above 88.
//! - [`ln`]: error below 2e-7 * max(1, |ln x|) on positive normal inputs.
//! - [`sin`], [`cos`]: absolute error below 3e-7 for |x| <= 1000.
//! - [`sincos_turns`]: absolute error below 3e-7 for any turn fraction.
//! - [`fast_exp`]: relative error below 5e-6 on [-87, 88]; 0 below -87.33, saturates above 88.
//! - [`fast_ln`]: relative error below 2e-6 on positive normal inputs (so its sign is kept).
//! - [`fast_sincos_turns`]: absolute error below 2e-6 for any turn fraction.
//!
//! The `fast_` forms are lower-degree fits for the fast noise generator
//! ([`crate::sampling::Fast`]) and opt-in cheaper costs (`fast_exp`: the PGIF cost's
//! `exponential = "fast"`): Chebyshev interpolants (near minimax) instead of Taylor series,
//! and no division in `fast_ln`.
//!
//! ```
//! let y = mppi::math::exp(1.0);
//! assert!((y - std::f32::consts::E).abs() < 1e-6);
//! ```
//!
//! # Lanes
//!
//! Numbers for models written once and run over many rollouts per instruction.
//!
//! [`Real`] is the arithmetic a model or cost needs (`+ - * /`, [`crate::math`]'s sin, cos,
//! exp and ln, sqrt, abs, floor, min/max, clamp, comparisons and select). It is implemented
//! for `f32` (one rollout) and for [`Lanes`] ([`LANES`] rollouts side by side). `Lanes` is a
//! plain array whose element loops the compiler vectorises with whatever instruction set the
//! surrounding code is compiled for, so inside [`crate::vectorize!`] it runs on AVX-512 or AVX2
//! as the CPU allows, chosen at run time.
//!
//! Every lane computes exactly what `f32` computes for the same inputs: the same IEEE
//! operations in the same order, no fused multiply-add, and min, max and clamp written as
//! compare-and-select (ties and NaN resolved the same way on every path). A rollout's result
//! therefore does not depend on whether it ran in a lane or alone.
//!
//! ```
//! use mppi::math::{LANES, Lanes, Real};
//! // One body for both number types.
//! fn damped<R: Real>(x: R) -> R {
//!     (x * 0.5).sin() * (-x).exp() + x.clamp(-1.0, 1.0)
//! }
//! let xs = Lanes(std::array::from_fn(|i| i as f32 * 0.25));
//! let wide = damped(xs);
//! for i in 0..LANES {
//!     assert_eq!(wide.0[i].to_bits(), damped(xs.0[i]).to_bits());
//! }
//! ```
//!
//! # Vector instructions
//!
//! Runtime selection of the widest vector instructions for hot loops.
//!
//! A default x86-64 build uses only SSE2, which cannot even multiply 32-bit integer vectors
//! (the noise hash). [`vectorized`] runs a closure inside a function compiled for AVX-512 or
//! AVX2 when the CPU has them, so the loops inlined into it use the wide registers. The
//! closure must be inlined into those functions: write `#[inline(always)] || { ... }`, or use
//! the [`crate::vectorize!`] macro, which does it for you. The arithmetic is the same IEEE f32 operations (no fused multiply-add is
//! generated without an explicit `mul_add`), so results are bit-identical on every path.
//!
//! ```
//! let mut xs = [1.0f32; 100];
//! mppi::vectorize!(xs.iter_mut().for_each(|x| *x = mppi::math::exp(*x)));
//! assert!((xs[0] - std::f32::consts::E).abs() < 1e-6);
//! ```

mod lanes;
pub(crate) mod linalg;
mod scalar;
mod simd;

pub use lanes::{LANES, LaneMask, Lanes, Real};
pub use scalar::{
    EXP_ZERO_BELOW, clip, cos, exp, fast_exp, fast_ln, fast_sincos_turns, ln, sin, sincos, sincos_turns, sqrt,
};
pub use simd::{Level, detected, level, vectorized};
