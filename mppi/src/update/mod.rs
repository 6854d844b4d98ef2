//! Update rules: how a solve's rollout costs become weights, and so the next nominal.
//!
//! An update rule is an [`UpdateRule`]: a config chooses a built-in one ([`UpdateRuleSpec`]),
//! and a rule of one's own plugs in through
//! [`Controller::with_update_rule`](crate::Controller::with_update_rule). Every rule shares the
//! sampler and the backends; they differ only in the weights `w_k` of the
//! update `U' = sum_k w_k clip(U + eps_k)` (see [`crate::MppiConfig`]) and in what they carry to
//! the next iteration:
//!
//! - [`Mppi`] (the default): softmin weights `exp(-(S_k - min S) / lambda)`, normalised.
//! - [`Cem`]: the cross-entropy method. Weight `1 / E` on the `E = ceil(f K)` lowest
//!   finite costs (ties to the lower index), 0 elsewhere: the new mean is the elites' mean. The
//!   spread is refit too: per channel `s_ch = max(floor, std_ch / sigma_ch)`, with `std_ch` the
//!   elites' standard deviation about their mean pooled over the horizon and `sigma_ch` the
//!   configured noise; the next iteration samples `eps = s * e` (each channel of the shaped noise
//!   `e` scaled, so a covariance `Sigma` becomes `diag(s) Sigma diag(s)`). The spread persists
//!   across solves and [`crate::Controller::reset`] sets it back to 1.
//! - [`PredictiveSampling`]: rollout 0 is the nominal itself (no noise) and the
//!   lowest-cost rollout becomes the nominal (weight 1), so at a fixed state and without shift
//!   or control cost the nominal's cost never increases.
//!
//! The controller computes the softmin weights first (the report's statistics) and hands them
//! to the rule, which keeps or replaces them.
//!
//! # Savitzky-Golay smoothing
//!
//! Savitzky-Golay smoothing of the nominal control sequence.
//!
//! The smoothed value at step t is `sum_i c_i u_{t + i - m}` over a window of `2m + 1` controls,
//! with `c` the centre row of the least-squares projection onto polynomials of degree `order`
//! (A. Savitzky and M. Golay, Analytical Chemistry 36, 1964), computed by QR in f64. As in
//! Nav2's MPPI controller, the window reaches back into the controls already applied (the
//! sequence is padded in front with the last `m` commands) and the end is padded with the last
//! control.

mod cem;
mod mppi_rule;
mod predictive_sampling;
mod rule;
mod smoothing;
mod spec;
mod weights;

pub use cem::Cem;
pub use mppi_rule::Mppi;
pub use predictive_sampling::PredictiveSampling;
pub use rule::{SpreadFit, UpdateRule, effective_sample_size};
pub use smoothing::{Smoother, coefficients};
pub use spec::UpdateRuleSpec;
pub use weights::{WEIGHT_CUTOFF, WeightStats, weigh};
