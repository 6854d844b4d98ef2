//! Sampling: the counter-based noise, its raw draws, its shape across channels and time, noise
//! and the nominal on knots.
//!
//! - [`NoiseKey`]: a draw is a pure function of (seed, solve, rollout, step, channel), two
//!   generators ([`NoiseGenerator`]).
//! - [`Draws`]: standard normal, normal-log-normal or coloured (1/f^beta) raw draws.
//! - [`NoiseShape`]: per-channel sigma, a full covariance, AR(1) correlation in time.
//! - [`NoiseKnots`]: draws on `N` knots interpolated to the horizon; [`SplineNominal`]: the
//!   nominal on the same knots.
//!
//! # The generators
//!
//! Counter-based noise: every draw is a pure function of (seed, solve, rollout, step, channel).
//!
//! Because no draw depends on another, chunks of rollouts need no shared generator state,
//! results do not depend on how rollouts are split across threads, the weighted update can
//! regenerate any rollout's noise instead of storing it, and a GPU kernel computes the very
//! same 32-bit words.
//!
//! A counter addresses one pair of standard normals (a Box-Muller pair), so channels `2j` and
//! `2j + 1` of a step share one counter. Two generators map a key and a counter to the pair
//! ([`NoiseGenerator`], chosen by [`crate::NoiseSettings::generator`]; the key carries it,
//! [`NoiseKey::with_generator`], so every path draws the same numbers):
//!
//! - [`Standard`] (the default): each word is two keyed rounds of Wellons' `lowbias32`
//!   finaliser (a bijection of u32 with strong avalanche), `mix32(mix32(c ^ k0) ^ k1)` and the
//!   same of `c ^ k0 ^ 0xa511e9b3` (4 `mix32` per pair), then Box-Muller with
//!   [`crate::math::ln`] and [`crate::math::sincos_turns`] (errors near 2e-7).
//! - [`Fast`]: `a = mix32(c * 0x9e3779b9 ^ k0)`, `b = mix32(a ^ k1)` (2 `mix32` and a
//!   multiply per pair), then Box-Muller with [`crate::math::fast_ln`] (a degree-6 polynomial, no
//!   division) and [`crate::math::fast_sincos_turns`] (degrees 5 and 6): normals within 2e-5 of the
//!   exact transform of the same uniforms. On the paper's solve the counter hash was about a
//!   quarter of the time and `ln` (its division) about a sixth; this halves the one and drops
//!   the division. The counter is multiplied by an odd constant (2^32 / phi) before the single
//!   round because `mix32(c ^ k0)` alone leaves the top bits of counters a few rollouts apart
//!   dependent (chi-square 4688 on 256 cells at distance 160, against 255 expected); `b` is
//!   chained from `a` rather than hashed from `c ^ k1`, which would equal `a` at another
//!   counter and so repeat draws across the counter space. The tests find no correlation
//!   within pairs, along the counters or across rollouts and steps, and balanced bits
//!   (`noise::tests`).
//!
//! ```
//! use mppi::sampling::{NoiseGenerator, NoiseKey};
//! let key = NoiseKey::new(7, 0);
//! // The same address always gives the same normal.
//! assert_eq!(key.normal_pair(42), key.normal_pair(42));
//! let fast = key.with_generator(NoiseGenerator::Fast);
//! assert_ne!(fast.normal_pair(42), key.normal_pair(42));
//! ```
//!
//! # Raw draws
//!
//! The raw draws the noise is shaped from: standard normals, optionally normal-log-normal (heavy-tailed, log-MPPI), and coloured (1/f^beta in time) or interpolated from knots
//! ([`crate::sampling`]), before the channel factor `L`.
//!
//! - **Normal-log-normal** (as in MPPI-Generic's log-MPPI): each standard normal `z` is
//!   multiplied by an independent log-normal `y = exp(mu + s z')`, `z'` drawn at the same
//!   counter with a derived key ([`NoiseKey::log_normal`]). With `mu = -s^2`, `E[y^2] = 1`, so
//!   the draw keeps unit variance (the noise keeps its covariance `Sigma`) while its kurtosis
//!   grows to `3 exp(4 s^2)` and `E|z y| = sqrt(2 / pi) exp(-s^2 / 2)`.
//! - **Coloured**: a finite-impulse-response filter over the counter-based draws of earlier
//!   steps of the same rollout (no state, so any step is regenerated alone),
//!   `c_t = a_t sum_{i=0}^{t} h_i d_{t-i}`, with Kasdin's fractional-integration taps
//!   `h_0 = 1, h_i = h_{i-1} (i - 1 + beta / 2) / i` (spectrum `|2 sin(pi f)|^-beta`, about
//!   `f^-beta` at low frequency) and `a_t = 1 / sqrt(sum_{i<=t} h_i^2)`, so every step keeps
//!   unit variance. `beta = 0` is white; 1 is pink, 2 brown. It costs `t + 1` draws at step
//!   `t` (`T (T + 1) / 2` per rollout and channel).
//!
//! The kernel (`rollout.rs`), the update's regeneration and the WGSL twin perform the same
//! operations in the same order.
//!
//! # Noise on knots
//!
//! Noise on knots: each rollout's raw draws live on `N` knots spread over the horizon and are interpolated to the `T` control steps, so every sample is a smooth (or piecewise-constant)
//! curve. By default the nominal stays per step, so the warm-start shift, Savitzky-Golay
//! smoothing and the update keep their per-step meaning; with `nominal = true` it is a spline
//! through the same knots too (each iteration's per-step update projected onto them, the shift
//! the spline re-sampled one step later: see [`crate::sampling`]). Either way the
//! interpolated draws go through the channel factor, the AR(1) filter (per step), the spread,
//! and clipping after interpolation (so a cubic's overshoot is clipped), and the control cost
//! charges each step's clipped perturbation.
//!
//! Knot `j` sits at step `j (T - 1) / (N - 1)` for the linear and cubic schemes; step `t`'s
//! position is `s = t (N - 1) / (T - 1)`, in segment `i = min(floor(s), N - 2)` at `u = s - i`:
//!
//! - **zero-order hold**: knot `floor(t N / T)` (`N` equal holds, knot `j` at its hold's first
//!   step); reproduces constants.
//! - **linear**: `(1 - u) d_i + u d_(i+1)`; reproduces degree 1.
//! - **Catmull-Rom** (uniform, the cubic Hermite spline with tangents `(d_(i+1) - d_(i-1)) / 2`):
//!   weights `(-u^3 + 2u^2 - u) / 2`, `(3u^3 - 5u^2 + 2) / 2`, `(-3u^3 + 4u^2 + u) / 2`,
//!   `(u^3 - u^2) / 2` on knots `i - 1 .. i + 2`, the end knots repeated past the ends;
//!   interpolates the knots and reproduces degree 2 away from the end segments.
//!
//! The draws at knot `j` are those of counter step `j` of the rollout (see
//! [`crate::sampling::NoiseLayout`]); between knots the variance of an interpolated draw is
//! `sum w^2 <= 1`.
//!
//! # The noise shape
//!
//! The shape of the sampling noise: covariance across channels and correlation in time.
//!
//! Each step's noise is `e_t = L z_t` with `z_t` i.i.d. standard normals (or the
//! normal-log-normal or coloured draws of [`crate::sampling`]) and `L` the lower
//! Cholesky factor of the channel covariance `Sigma` (diagonal: `L = diag(sigma)`). With a time
//! correlation `rho`, the noise is a stationary AR(1) process per rollout,
//! `e_0 = L z_0`, `e_t = rho e_{t-1} + sqrt(1 - rho^2) L z_t`: covariance `Sigma` at every step,
//! autocorrelation `rho^|lag|`, a Lorentzian spectrum `S(f) ~ (1 - rho^2) / |1 - rho e^{-i 2 pi f}|^2`
//! (pink-ish low-pass noise; `rho = 0` is white).
//!
//! # The nominal on knots
//!
//! The nominal on knots (config `noise_knots.nominal = true`): the nominal is a spline through the same `N` knots as the noise, with the same interpolation ([`crate::sampling`]), as in the
//! spline planners of hydrax and mujoco_mpc.
//!
//! With `W` the `T x N` interpolation matrix (row `t`: step `t`'s weights), the controller keeps
//! the knots `k` (per channel) and the per-step nominal `clip(W k)` every rollout samples
//! around:
//!
//! - **update**: after each iteration's update (`update_divisor`, Savitzky-Golay smoothing and
//!   clipping, all per step) the nominal is projected onto the knots by least squares,
//!   `k = P u` with `P = (W^T W)^-1 W^T`, and re-expanded, `u = clip(W k)`. The interpolation
//!   is linear, so with the MPPI rule, no clip active, no smoothing and no AR(1) filter
//!   (`noise_time_correlation = 0`) every sample `W k + W e_j` is in the spline space and this
//!   is the knot-space update `k + sum_j w_j e_j` exactly.
//! - **warm-start shift** (`shift_nominal`): the spline re-sampled one step later at the knots,
//!   `k = S k`, row `j` of `S` holding the weights at `min(tau_j + 1, T - 1)` (`tau_j` the
//!   knot's position, [`NoiseKnots::position`]), so the last knot is held as the per-step shift
//!   holds the last control; then `u = clip(W k)`. A piecewise constant re-sampled at a point
//!   would not move until the shift crosses a hold, so zero-order hold takes the shifted steps'
//!   mean over each hold instead (their least-squares value): `((L - 1) k_j + k_(j+1)) / L` for
//!   a hold of `L` steps, the last hold kept.
//! - [`crate::Controller::set_nominal`] projects the given sequence the same way, and
//!   [`crate::Controller::reset`] sets every knot to the initial control (the per-step nominal
//!   is then exactly the initial control repeated).
//!
//! Everything else sees the per-step nominal and is unchanged: the noise, the control cost,
//! clipping after interpolation, the AR(1) filter, the CEM's spread and every backend.

mod draws;
mod knots;
mod noise;
mod shape;
mod spline_nominal;

pub use draws::Draws;
pub use knots::{Interpolation, NoiseKnots, StepWeights};
pub(crate) use noise::with_generator;
pub use noise::{
    Fast, Generator, NoiseGenerator, NoiseKey, NoiseLayout, NoiseStream, Standard, box_muller, half_open_unit, mix32,
    open_unit,
};
pub use shape::{MAX_CHANNELS, NoiseShape};
pub use spline_nominal::SplineNominal;
